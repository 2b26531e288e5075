"""Identify observed points in a catalog and locate the observer on its line (Secs. IV-V, VI.C).

The pipeline, for one frame of bearings:

1. **Invariants** of the bearings, :math:`\\theta_i` (Eq. 27), and their
   first-order standard deviations :math:`\\sigma_{\\theta,i} = \\sigma / \\sin\\beta_i`
   (:func:`~viewinv.numeric.invariant.invariant_sigma`).
2. **Range queries** on the catalog's circular index (Sec. IV.C) with the
   noise-derived half-width :math:`h_i = n_\\sigma \\sqrt{\\sigma_{\\theta,i}^2 +
   \\max_j \\sigma_{\\theta,j}^2}`, the second term from catalog position
   errors (:func:`invariant_windows`); each candidate pair :math:`(i, j)` is
   then gated on its own combined sigma.
3. **Consistency of the single-point positions** (the paper's suggestion in
   Sec. VI.C): each candidate pair gives a position :math:`s_{ij}` from
   Eq. (35) with one bearing, with standard deviation
   :math:`\\sigma_{s,ij} = \\sigma_{eq} D^2 / \\rho` (the one-point Cramer-Rao
   bound).  The position covered by the intervals
   :math:`s_{ij} \\pm n_\\sigma \\sigma_{s,ij}` of the most distinct observations
   wins (a sweep over the intervals' left ends); spurious detections and the
   wrong members of ambiguous windows (Fig. 3) fall outside it.
4. **Position** from the accepted matches: Eq. (35), then the maximum-
   likelihood refinement (:func:`~viewinv.numeric.position.refine_position`).
5. **Re-check** of every detection against the final position: the angle
   between each bearing and the predicted direction to each of its
   candidates, gated at :math:`n_\\sigma` times the combined sigma (bearing
   noise, catalog error, position uncertainty).  One passing candidate is a
   match, several an ambiguity, none an unmatched detection; steps 4-5 repeat
   until the matches stop changing.

A prior position (tracking mode) drops the candidate pairs whose
single-point position disagrees with it before step 3.

Units: radians for angles and noise, the catalog's length unit for
positions; world frame.
"""

import itertools
import types
from dataclasses import dataclass

import numpy as np

from viewinv.errors import DegenerateGeometryError, ViewinvError

from ._validate import as_vectors, coerce_real
from .index import TWO_PI, BruteForceIndex, CircularIndex, KVectorIndex
from .invariant import ON_LINE_SIN, angle_difference, bearing2invariant, catalog2invariant
from .line import Z_AXIS, Line
from .position import dlt_position, refine_position

__all__ = [
    "DEFAULT_BEARING_SIGMA",
    "GATE_SIGMAS",
    "INDEX_KINDS",
    "MAX_WINDOW_CANDIDATES",
    "Catalog",
    "Identification",
    "identify_and_locate",
    "invariant_windows",
    "prepare_catalog",
]

DEFAULT_BEARING_SIGMA = 1e-4
"""Default bearing noise, radians per tangent axis: 0.1 pixel of a 1000-pixel, 60-degree camera."""

GATE_SIGMAS = 5.0
"""Half-width of every gate in standard deviations.

A true 1-D invariant falls outside with probability 5.7e-7, a true 2-D
bearing residual (Rayleigh) with :math:`e^{-n^2/2}` = 3.7e-6.
"""

MAX_WINDOW_CANDIDATES = 1000.0
"""Observations whose window would hold more catalog entries than this on average
(:math:`N \\cdot 2h / P`) are not queried: a bearing that close to the line says
almost nothing about which point it sees."""

_MIN_SIN_BETA = 4.0 * ON_LINE_SIN
"""Bearings within this sine of the line get no invariant window (Eq. 35 needs :math:`\\sin\\beta > 0`)."""

_MAX_REFITS = 4

INDEX_KINDS = {"k-vector": KVectorIndex, "sorted": CircularIndex, "brute-force": BruteForceIndex}
"""Index implementations :func:`prepare_catalog` can build, by name."""


@dataclass(frozen=True, eq=False)
class Catalog:
    """A point catalog prepared for identification: invariants and their index, built once.

    Attributes
    ----------
    points : numpy.ndarray, shape (N, 3)
        Catalog points, world frame (read-only).
    ids : numpy.ndarray, shape (N,)
        Identifier of each point (read-only), unique.
    line : Line
        The observer's line of motion the invariants are taken about.
    signed : bool
        Invariants in :math:`[0, 2\\pi)` (bearings of known sign) or in
        :math:`[0, \\pi)` (unsigned lines of sight).
    invariants : numpy.ndarray, shape (N,)
        Clocking angles (Eq. 24), radians; NaN for points on the line.
    invariant_sigma : numpy.ndarray, shape (N,)
        Standard deviation of each invariant from the catalog position error,
        :math:`\\sigma_p / \\rho`, radians (0 for an exact catalog).
    point_sigma : numpy.ndarray, shape (N,)
        Catalog position error, length unit per axis.
    distance_to_line : numpy.ndarray, shape (N,)
        :math:`\rho`, distance of each point from the line, length unit.
    index : KVectorIndex or CircularIndex or BruteForceIndex
        Index over the invariants of the points off the line, in ascending
        order of invariant.
    indexed : numpy.ndarray of intp, shape (N_off,)
        Catalog row of each index entry.
    """

    points: np.ndarray
    ids: np.ndarray
    line: Line
    signed: bool
    invariants: np.ndarray
    invariant_sigma: np.ndarray
    point_sigma: np.ndarray
    distance_to_line: np.ndarray
    index: object
    indexed: np.ndarray

    def __len__(self) -> int:
        return self.points.shape[0]

    @property
    def period(self) -> float:
        """Period of the invariants: :math:`2\\pi` signed, :math:`\\pi` unsigned."""
        return TWO_PI if self.signed else np.pi


@dataclass(frozen=True, eq=False)
class Identification:
    """Result of :func:`identify_and_locate` for one frame.

    Attributes
    ----------
    observations : numpy.ndarray of intp, shape (K,)
        Matched observations (rows of ``bearings``), ascending.
    catalog_index : numpy.ndarray of intp, shape (K,)
        The catalog row each of them sees.
    catalog_ids : tuple, length K
        The catalog id each of them sees.
    unmatched : numpy.ndarray of intp
        Observations consistent with no catalog point (spurious detections,
        points missing from the catalog, bearings along the line).
    ambiguous : mapping of int to tuple of int
        Observations consistent with several catalog points at the final
        position, with those catalog rows (best first); not used for the fix.
    position : float
        Observer position along the line, length unit from the line's
        origin; NaN when fewer than ``min_matches`` observations agree.
    point : numpy.ndarray, shape (3,)
        The observer, world frame (NaN when not located).
    sigma : float
        Standard deviation of ``position`` (NaN when not located).
    residuals : numpy.ndarray, shape (M,)
        Angle between each bearing and the direction to its matched point
        from ``point``, radians; NaN for observations not matched.
    converged : bool
        Whether the maximum-likelihood refinement converged.
    candidates : int
        Candidate pairs the range queries returned (before any gate).
    """

    observations: np.ndarray
    catalog_index: np.ndarray
    catalog_ids: tuple
    unmatched: np.ndarray
    ambiguous: types.MappingProxyType
    position: float
    point: np.ndarray
    sigma: float
    residuals: np.ndarray
    converged: bool
    candidates: int

    @property
    def located(self) -> bool:
        """True when a position was found."""
        return bool(np.isfinite(self.position))

    @property
    def matches(self) -> dict:
        """Observation index to catalog id."""
        return dict(zip(self.observations.tolist(), self.catalog_ids, strict=True))


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.flags.writeable = False
    return a


def prepare_catalog(
    points,
    line: Line = Z_AXIS,
    ids=None,
    *,
    signed: bool = True,
    point_sigma=0.0,
    index: str = "k-vector",
) -> Catalog:
    """Compute the invariants of a catalog (Eq. 24) and index them, once.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        Catalog points, world frame.
    line : Line
        The observer's line of motion.
    ids : sequence, length N, optional
        Unique identifiers; default ``0 .. N-1``.
    signed : bool
        Match bearings of known sign (default) or unsigned lines of sight.
    point_sigma : float or array_like, shape (N,)
        Catalog position error, length unit per axis, non-negative.
    index : {"k-vector", "sorted", "brute-force"}
        Index implementation (:data:`INDEX_KINDS`); all give the same answers.

    Returns
    -------
    Catalog

    Raises
    ------
    viewinv.errors.ViewinvError
        Bad points, ids of the wrong length or repeated, a negative or
        non-finite ``point_sigma``, an unknown index kind.

    Examples
    --------
    >>> cat = prepare_catalog([[1.0, 0.0, 5.0], [0.0, 0.0, 2.0]], ids=["a", "b"])
    >>> cat.invariants.round(6).tolist(), cat.indexed.tolist()
    ([1.570796, nan], [0])
    """
    p = as_vectors(points, "catalog points", allow_zero=True)
    if p.ndim != 2:
        raise ViewinvError(f"catalog points must have shape (N, 3), got shape {p.shape}")
    n = p.shape[0]
    if index not in INDEX_KINDS:
        raise ViewinvError(f"index must be one of {sorted(INDEX_KINDS)}, got {index!r}")
    ids = np.arange(n) if ids is None else np.asarray(ids)
    if ids.shape != (n,):
        raise ViewinvError(
            f"catalog ids must have one entry per point ({n}), got shape {ids.shape}"
        )
    _check_unique(ids)
    sig_p = _per_entry(point_sigma, "point_sigma", n, per="point", at="row", allow_zero=True)
    theta = catalog2invariant(p, line, signed=signed)
    q = line.to_line_frame(p)
    rho = np.hypot(q[:, 0], q[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        theta_sigma = np.where(sig_p > 0, sig_p / rho, 0.0)
    off = np.flatnonzero(np.isfinite(theta))
    indexed = off[np.argsort(theta[off], kind="stable")]
    idx = INDEX_KINDS[index](theta[indexed], TWO_PI if signed else np.pi)
    return Catalog(
        points=_readonly(p),
        ids=_readonly(ids),
        line=line,
        signed=bool(signed),
        invariants=_readonly(theta),
        invariant_sigma=_readonly(theta_sigma),
        point_sigma=_readonly(sig_p),
        distance_to_line=_readonly(rho),
        index=idx,
        indexed=_readonly(indexed.astype(np.intp)),
    )


def _check_unique(ids: np.ndarray) -> None:
    if ids.size < 2:
        return
    order = np.argsort(ids, kind="stable")
    same = np.flatnonzero(ids[order][1:] == ids[order][:-1])
    if same.size:
        i, j = int(order[same[0]]), int(order[same[0] + 1])
        raise ViewinvError(f"catalog ids must be unique, got {ids[i].item()!r} at rows {i} and {j}")


def invariant_windows(bearings, catalog: Catalog, sigma, n_sigma: float = GATE_SIGMAS):
    """Observed invariants and the half-widths of their range queries (steps 1-2).

    .. math::

        h_i = n_\\sigma \\sqrt{\\left(\\frac{\\sigma}{\\sin\\beta_i}\\right)^2
              + \\max_j \\sigma_{\\theta,j}^2}

    Parameters
    ----------
    bearings : array_like, shape (M, 3)
        World-frame bearings, any non-zero length.
    catalog : Catalog
        The prepared catalog (its line and sign convention).
    sigma : float or array_like, shape (M,)
        Bearing noise, radians per tangent axis, positive.
    n_sigma : float
        Gate half-width in standard deviations.

    Returns
    -------
    theta, half_width : numpy.ndarray, shape (M,)
        Radians; NaN for bearings within ``4 * ON_LINE_SIN`` of the line.

    Examples
    --------
    >>> cat = prepare_catalog([[1.0, 0.0, 0.0]])
    >>> theta, h = invariant_windows([[1.0, 0.0, 1.0]], cat, 1e-3)
    >>> round(float(theta[0]), 6), round(float(h[0]), 9)
    (1.570796, 0.007071068)
    """
    ell = _as_bearings(bearings)
    sig = _as_sigma(sigma, ell.shape[0])
    theta, sin_beta = _invariants(ell, catalog)
    return theta, _half_widths(sig, sin_beta, catalog, n_sigma)


def _as_bearings(bearings) -> np.ndarray:
    ell = as_vectors(bearings, "bearings")
    if ell.ndim != 2:
        raise ViewinvError(f"bearings must have shape (M, 3), got shape {ell.shape}")
    return ell


def _as_sigma(sigma, m: int) -> np.ndarray:
    return _per_entry(sigma, "sigma", m, per="bearing", at="bearing", allow_zero=False)


def _per_entry(a, name: str, n: int, *, per: str, at: str, allow_zero: bool) -> np.ndarray:
    """A scalar or one finite value per entry, ``> 0`` (``>= 0`` with ``allow_zero``)."""
    x = coerce_real(a, name)
    try:
        x = np.broadcast_to(x, (n,))
    except ValueError:
        raise ViewinvError(
            f"{name} must be a scalar or one value per {per} ({n}), got shape {x.shape}"
        ) from None
    bad = np.flatnonzero(~(np.isfinite(x) & ((x >= 0) if allow_zero else (x > 0))))
    if bad.size:
        k = int(bad[0])
        what = "non-negative" if allow_zero else "positive"
        raise ViewinvError(f"{name} must be finite and {what}, got {float(x[k])!r} at {at} {k}")
    return x


def _invariants(ell: np.ndarray, catalog: Catalog) -> tuple[np.ndarray, np.ndarray]:
    """Clocking angles (NaN near the line) and :math:`\\sin\\beta` of bearings."""
    theta = bearing2invariant(ell, catalog.line, signed=catalog.signed)
    v = catalog.line.vectors_to_line_frame(ell)
    sin_beta = np.hypot(v[:, 0], v[:, 1]) / np.linalg.norm(v, axis=1)
    theta = np.where(sin_beta > _MIN_SIN_BETA, theta, np.nan)
    return theta, sin_beta


def _half_widths(sig, sin_beta, catalog: Catalog, n_sigma: float) -> np.ndarray:
    cat_sigma = float(catalog.invariant_sigma.max()) if len(catalog) else 0.0
    with np.errstate(divide="ignore"):
        obs_sigma = sig / sin_beta
    h = n_sigma * np.hypot(obs_sigma, cat_sigma)
    return np.where(sin_beta > _MIN_SIN_BETA, h, np.nan)


def identify_and_locate(
    bearings,
    catalog,
    line: Line | None = None,
    sigma=DEFAULT_BEARING_SIGMA,
    *,
    catalog_ids=None,
    prior=None,
    n_sigma: float = GATE_SIGMAS,
    min_matches: int = 2,
    signed: bool = True,
) -> Identification:
    """Match bearings to catalog points by their invariants and locate the observer.

    See the module docstring for the five steps.

    Parameters
    ----------
    bearings : array_like, shape (M, 3)
        World-frame bearings from the observer towards the detections, any
        non-zero length, in any order; spurious detections allowed.
    catalog : Catalog or array_like, shape (N, 3)
        A :func:`prepare_catalog` result (fast for repeated frames), or
        catalog points, world frame, to be prepared here.
    line : Line, optional
        The observer's line of motion; default the catalog's (or the z axis
        for raw points).  Must be the catalog's line if given with a Catalog.
    sigma : float or array_like, shape (M,)
        Bearing noise, radians per tangent axis; default
        :data:`DEFAULT_BEARING_SIGMA`.
    catalog_ids : sequence, length N, optional
        Ids for raw catalog points (a Catalog carries its own).
    prior : (float, float), optional
        Tracking mode: prior position along the line and its standard
        deviation, length unit.  Candidate pairs whose single-point position
        is more than ``n_sigma`` combined sigmas from it are dropped.
    n_sigma : float
        Half-width of every gate in standard deviations (:data:`GATE_SIGMAS`).
    min_matches : int
        Fewest consistent observations that count as a fix; with fewer the
        result is not located.  One suffices with a tight prior.
    signed : bool
        For raw catalog points: bearings of known sign (default) or unsigned.

    Returns
    -------
    Identification

    Raises
    ------
    viewinv.errors.ViewinvError
        Bad bearings, sigma, prior, gate or catalog arguments.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> pts = rng.uniform(-50, 50, (200, 3))
    >>> observer = np.array([0.0, 0.0, 12.5])
    >>> seen = [5, 17, 42, 99]
    >>> result = identify_and_locate(pts[seen] - observer, pts, sigma=1e-6)
    >>> result.matches == {0: 5, 1: 17, 2: 42, 3: 99}, round(result.position, 3)
    (True, 12.5)
    """
    if not isinstance(catalog, Catalog):
        catalog = prepare_catalog(
            catalog, Z_AXIS if line is None else line, catalog_ids, signed=signed
        )
    else:
        if catalog_ids is not None:
            raise ViewinvError(
                "catalog_ids are taken from the Catalog; pass raw points to give ids"
            )
        if line is not None and line != catalog.line:
            raise ViewinvError(f"line must be the catalog's line {catalog.line!r}, got {line!r}")
    if not (np.isfinite(n_sigma) and n_sigma > 0):
        raise ViewinvError(f"n_sigma must be finite and positive, got {n_sigma!r}")
    if (
        isinstance(min_matches, bool)
        or not isinstance(min_matches, (int, np.integer))
        or min_matches < 1
    ):
        raise ViewinvError(f"min_matches must be an integer >= 1, got {min_matches!r}")
    prior = _as_prior(prior)
    ell = _as_bearings(bearings)
    m = ell.shape[0]
    sig = _as_sigma(sigma, m)
    ell = ell / np.linalg.norm(ell, axis=1, keepdims=True)

    pairs = _candidate_pairs(ell, sig, catalog, n_sigma)
    n_candidates = pairs[0].size
    obs, rows = _gate_invariants(*pairs, catalog, n_sigma)
    s, s_sigma = _single_point_positions(ell, sig, catalog, obs, rows)
    if prior is not None:
        keep = np.abs(s - prior[0]) <= n_sigma * np.hypot(s_sigma, prior[1])
        obs, rows, s, s_sigma = obs[keep], rows[keep], s[keep], s_sigma[keep]
    chosen = _consensus(obs, s, s_sigma, n_sigma)
    if np.unique(obs[chosen]).size < min_matches:
        return _not_located(m, n_candidates)
    match_obs, match_rows = _one_to_one(
        obs[chosen], rows[chosen], np.abs(s[chosen] - np.median(s[chosen])) / s_sigma[chosen]
    )
    settled = _settle(ell, sig, catalog, obs, rows, match_obs, match_rows, n_sigma, min_matches)
    if settled is None:
        return _not_located(m, n_candidates)
    estimate, match_obs, match_rows, ambiguous = settled
    residuals = np.full(m, np.nan)
    residuals[match_obs] = _bearing_angles(ell[match_obs], catalog, match_rows, estimate.point)
    taken = np.zeros(m, dtype=bool)
    taken[match_obs] = True
    taken[list(ambiguous)] = True
    return Identification(
        observations=_readonly(match_obs),
        catalog_index=_readonly(match_rows),
        catalog_ids=tuple(catalog.ids[match_rows].tolist()),
        unmatched=_readonly(np.flatnonzero(~taken)),
        ambiguous=types.MappingProxyType(ambiguous),
        position=float(estimate.position),
        point=_readonly(estimate.point),
        sigma=float(estimate.sigma),
        residuals=_readonly(residuals),
        converged=bool(estimate.converged),
        candidates=int(n_candidates),
    )


def _settle(ell, sig, catalog, obs, rows, match_obs, match_rows, n_sigma, min_matches):
    """Steps 4-5 until the matches stop changing: ``(estimate, obs, rows, ambiguous)`` or None."""
    for _ in range(_MAX_REFITS):
        estimate = _fit(ell[match_obs], sig[match_obs], catalog, match_rows)
        if estimate is None:
            return None
        new_obs, new_rows, ambiguous = _recheck(ell, sig, catalog, obs, rows, estimate, n_sigma)
        if new_obs.size < min_matches:
            return None
        if np.array_equal(new_obs, match_obs) and np.array_equal(new_rows, match_rows):
            return estimate, match_obs, match_rows, ambiguous
        match_obs, match_rows = new_obs, new_rows
    estimate = _fit(ell[match_obs], sig[match_obs], catalog, match_rows)
    return None if estimate is None else (estimate, match_obs, match_rows, ambiguous)


def _as_prior(prior):
    if prior is None:
        return None
    try:
        value, spread = (float(x) for x in prior)
    except (TypeError, ValueError):
        raise ViewinvError(f"prior must be a pair (position, sigma), got {prior!r}") from None
    if not (np.isfinite(value) and np.isfinite(spread) and spread > 0):
        raise ViewinvError(
            f"prior must be a finite position and a finite positive sigma, got {prior!r}"
        )
    return value, spread


def _not_located(m: int, n_candidates: int) -> Identification:
    nan3 = np.full(3, np.nan)
    empty = np.zeros(0, dtype=np.intp)
    return Identification(
        observations=_readonly(empty),
        catalog_index=_readonly(empty),
        catalog_ids=(),
        unmatched=_readonly(np.arange(m)),
        ambiguous=types.MappingProxyType({}),
        position=float("nan"),
        point=_readonly(nan3),
        sigma=float("nan"),
        residuals=_readonly(np.full(m, np.nan)),
        converged=False,
        candidates=int(n_candidates),
    )


def _candidate_pairs(ell, sig, catalog: Catalog, n_sigma: float):
    """Step 2: range queries; returns (obs, catalog row, observed theta, observed sigma_theta)."""
    theta, sin_beta = _invariants(ell, catalog)
    h = _half_widths(sig, sin_beta, catalog, n_sigma)
    expected = len(catalog.indexed) * 2.0 * h / catalog.period
    usable = np.isfinite(theta) & (expected <= MAX_WINDOW_CANDIDATES)
    lo = np.where(usable, theta - h, np.nan)
    hi = np.where(usable, theta + h, np.nan)
    result = catalog.index.query_batch(lo, hi)
    obs = np.repeat(np.arange(ell.shape[0]), result.counts)
    rows = catalog.indexed[result.indices]
    with np.errstate(divide="ignore"):
        obs_sigma = sig / sin_beta
    return obs, rows, theta[obs], obs_sigma[obs]


def _gate_invariants(obs, rows, theta, obs_sigma, catalog: Catalog, n_sigma: float):
    """Each pair on its own combined sigma (the query used the catalog's largest)."""
    diff = angle_difference(theta, catalog.invariants[rows], catalog.period)
    keep = np.abs(diff) <= n_sigma * np.hypot(obs_sigma, catalog.invariant_sigma[rows])
    return obs[keep], rows[keep]


def _single_point_positions(ell, sig, catalog: Catalog, obs, rows):
    """Step 3: position from each pair alone (Eq. 35, d = 1) and its one-point CRB.

    The bound is :func:`~viewinv.numeric.position.position_crb` for one point,
    :math:`\\sigma_{eq} D^2 / \rho`, with the catalog error folded into the
    bearing noise as :math:`\\sigma_{eq}^2 = \\sigma^2 + (\\sigma_p / D)^2`.
    """
    if not obs.size:
        return np.zeros(0), np.zeros(0)
    p = catalog.points[rows]
    s = np.atleast_1d(dlt_position(ell[obs][:, np.newaxis, :], p[:, np.newaxis, :], catalog.line))
    distance = _distances(catalog, rows, s)
    sig_eq = np.hypot(sig[obs], catalog.point_sigma[rows] / distance)
    return s, sig_eq * distance**2 / catalog.distance_to_line[rows]


def _consensus(obs, s, s_sigma, n_sigma: float) -> np.ndarray:
    r"""Pairs agreeing on the position covered by the intervals of the most observations.

    Each observation's intervals :math:`s \pm n_\sigma \sigma_s` are merged into
    disjoint runs, so that it counts once wherever it is; a sweep over the
    runs' ends finds the stretches of largest coverage, and of those the one
    whose midpoint has the smallest sum over observations of the best squared
    normalised distance wins.  The chosen pairs (at most one per
    observation) are then picked again around their weighted mean.
    O(P log P) for P pairs.  Returns pair indices.
    """
    if not obs.size:
        return np.zeros(0, dtype=np.intp)
    lo, hi = s - n_sigma * s_sigma, s + n_sigma * s_sigma
    run_lo, run_hi = _merge_per_observation(obs, lo, hi)
    ends = np.concatenate([run_lo, run_hi])
    step = np.concatenate([np.ones(run_lo.size, np.intp), -np.ones(run_hi.size, np.intp)])
    order = np.lexsort((-step, ends))  # at a tie, open before closing: closed intervals
    coverage = np.cumsum(step[order])
    top = np.flatnonzero(coverage == coverage.max())
    midpoints = 0.5 * (ends[order][top] + ends[order][top + 1])
    starts = np.flatnonzero(np.r_[True, obs[1:] != obs[:-1]])  # pairs come grouped
    t = midpoints[:, np.newaxis]
    z2 = np.where((lo <= t) & (t <= hi), ((s - t) / s_sigma) ** 2, np.inf)
    per_obs = np.minimum.reduceat(z2, starts, axis=1)
    chi2 = np.where(np.isfinite(per_obs), per_obs, 0.0).sum(axis=1)
    best = float(midpoints[int(np.argmin(chi2))])
    chosen = _closest_per_observation(obs, s, s_sigma, lo, hi, best)
    w = 1.0 / s_sigma[chosen] ** 2
    centre = float(np.sum(w * s[chosen]) / np.sum(w))
    again = _closest_per_observation(obs, s, s_sigma, lo, hi, centre)
    return again if again.size >= chosen.size else chosen


def _merge_per_observation(obs, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """Union of each observation's intervals as disjoint runs (all observations together)."""
    order = np.lexsort((lo, obs))
    o, a, b = obs[order], lo[order], hi[order]
    bounds = np.r_[0, np.flatnonzero(o[1:] != o[:-1]) + 1, o.size]
    reach = np.empty_like(b)  # running maximum of the upper ends within each observation
    for g0, g1 in itertools.pairwise(bounds):
        np.maximum.accumulate(b[g0:g1], out=reach[g0:g1])
    new_run = np.r_[True, (o[1:] != o[:-1]) | (a[1:] > reach[:-1])]
    first = np.flatnonzero(new_run)
    last = np.r_[first[1:], o.size] - 1
    return a[first], reach[last]


def _closest_per_observation(obs, s, s_sigma, lo, hi, t) -> np.ndarray:
    """For each observation, its pair whose interval holds ``t`` and is closest to it."""
    z = np.where((lo <= t) & (t <= hi), np.abs(s - t) / s_sigma, np.inf)
    order = np.lexsort((z, obs))
    first = order[np.flatnonzero(np.r_[True, obs[order][1:] != obs[order][:-1]])]
    return first[np.isfinite(z[first])]


def _one_to_one(obs, rows, score) -> tuple[np.ndarray, np.ndarray]:
    """Keep, for each catalog row claimed by several observations, the best-scoring one."""
    order = np.lexsort((score, rows))
    keep = order[np.flatnonzero(np.r_[True, rows[order][1:] != rows[order][:-1]])]
    keep = keep[np.argsort(obs[keep], kind="stable")]
    return obs[keep].astype(np.intp), rows[keep].astype(np.intp)


def _fit(ell, sig, catalog: Catalog, rows):
    """Step 4: Eq. (35) then the ML refinement, from matched pairs; None if degenerate."""
    points = catalog.points[rows]
    try:
        s0 = dlt_position(ell, points, catalog.line)
        if not catalog.signed:  # unsigned lines of sight: point each bearing at its point
            towards = np.einsum("ij,ij->i", ell, points - catalog.line.point_at(s0))
            ell = np.where(towards[:, np.newaxis] < 0, -ell, ell)
        sig_eq = np.hypot(sig, catalog.point_sigma[rows] / _distances(catalog, rows, s0))
        estimate = refine_position(ell, points, catalog.line, sig_eq, s0=s0)
    except DegenerateGeometryError:
        return None
    if not np.isfinite(estimate.position) or not np.isfinite(estimate.sigma):
        return None
    return estimate


def _distances(catalog: Catalog, rows, s) -> np.ndarray:
    """Distance from the observer at ``s`` (one or one per row) to each catalog row."""
    d = np.linalg.norm(catalog.points[rows] - catalog.line.point_at(s), axis=-1)
    return np.maximum(d, np.finfo(float).tiny)


def _bearing_angles(ell, catalog: Catalog, rows, observer) -> np.ndarray:
    """Angle between each bearing and the direction from ``observer`` to its catalog point."""
    d = catalog.points[rows] - observer
    cross = np.linalg.norm(np.cross(ell, d), axis=-1)
    dot = np.einsum("ij,ij->i", ell, d)
    if not catalog.signed:
        dot = np.abs(dot)
    return np.arctan2(cross, dot)


def _recheck(ell, sig, catalog: Catalog, obs, rows, estimate, n_sigma: float):
    """Step 5: gate every candidate pair on its bearing residual at the fitted position."""
    angle = _bearing_angles(ell[obs], catalog, rows, estimate.point)
    distance = _distances(catalog, rows, estimate.position)
    rho = catalog.distance_to_line[rows]
    spread = np.sqrt(
        sig[obs] ** 2
        + (catalog.point_sigma[rows] / distance) ** 2
        + (estimate.sigma * rho / distance**2) ** 2
    )
    ok = angle <= n_sigma * spread
    obs_ok, rows_ok, z = obs[ok], rows[ok], (angle / spread)[ok]
    order = np.lexsort((z, obs_ok))
    obs_ok, rows_ok, z = obs_ok[order], rows_ok[order], z[order]
    first = np.flatnonzero(np.r_[True, obs_ok[1:] != obs_ok[:-1]]) if obs_ok.size else obs_ok
    counts = np.diff(np.r_[first, obs_ok.size])
    single = first[counts == 1]
    ambiguous = {
        int(obs_ok[f]): tuple(int(r) for r in rows_ok[f : f + c])
        for f, c in zip(first[counts > 1], counts[counts > 1], strict=True)
    }
    match_obs, match_rows = _one_to_one(obs_ok[single], rows_ok[single], z[single])
    return match_obs, match_rows, ambiguous
