r"""Identify observed points in a catalog and locate the observer on its line (Secs. IV-V, VI.C).

The pipeline, for one frame of bearings:

1. **Invariants** of the bearings, :math:`\theta_i` (Eq. 27), and their
   first-order standard deviations :math:`\sigma_{\theta,i} = \sigma / \sin\beta_i`
   (:func:`~viewinv.numeric.invariant.invariant_sigma`).
2. **Range queries** on the catalog's circular index (Sec. IV.C) with the
   noise-derived half-width :math:`h_i = n_\sigma \sqrt{\sigma_{\theta,i}^2 +
   \max_j \sigma_{\theta,j}^2}`, the second term from catalog position
   errors (:func:`invariant_windows`); each candidate pair :math:`(i, j)` is
   then gated on its own combined sigma.
3. **Consistency of the single-point positions** (the paper's suggestion in
   Sec. VI.C): each candidate pair gives a position :math:`s_{ij}` from
   Eq. (35) with one bearing, with standard deviation
   :math:`\sigma_{s,ij} = \sigma_{eq} D^2 / \rho` (the one-point Cramer-Rao
   bound).  The position covered by the intervals
   :math:`s_{ij} \pm n_\sigma \sigma_{s,ij}` of the most distinct observations
   wins (a sweep over the intervals' left ends); spurious detections and the
   wrong members of ambiguous windows (Fig. 3) fall outside it.
4. **Position** from the accepted matches: Eq. (35), then the maximum-
   likelihood refinement (:func:`~viewinv.numeric.position.refine_position`).
5. **Re-check** of every detection against the final position: the angle
   between each bearing and the predicted direction to each of its
   candidates, gated at :math:`n_\sigma` times the combined sigma (bearing
   noise, catalog error, position uncertainty).  One passing candidate is a
   match, several an ambiguity, none an unmatched detection.  A match whose
   single-point position disagrees with the fix of the others (its deleted
   residual beyond :math:`n_\sigma`: a lookalike close to the observer that
   pulled the fix towards itself) is dropped.  Steps 4-5 repeat until the
   matches stop changing.
6. **Goodness of fit** at the fix (:func:`~viewinv.numeric.verdict.fit_test`):
   the chi-square of the matches' normalised residuals on :math:`2K - 1`
   degrees of freedom; a fix whose p-value is below ``fit_significance``
   is not claimed (a wrong line, a sigma too small, an attitude bias, moved
   catalog points).  Detections just outside the fix's gates (near misses,
   :data:`NEAR_MISS_GATES`) are what such an error leaves; they count when
   chance lookalikes, measured on the catalog as in step 8, give as many
   with probability below :data:`NEAR_MISS_CHANCE`, and then raise the
   level to :data:`NEAR_MISS_SIGNIFICANCE`.  A fix from at most
   :data:`FEW_MATCHES` matches, whose residuals absorb a bias, is claimed
   only when the fit's p-value and the chance of its near misses, combined
   by Fisher's method, are at least :data:`FEW_MATCH_SIGNIFICANCE`.
   **Fault detection and exclusion** (:mod:`~viewinv.numeric.exclusion`),
   for a fix from more than :data:`FEW_MATCHES` + 1 matches: the largest
   deleted residual, Bonferroni over the matches, at the same level.  When
   it or the fit fails, the worst match is excluded and the others refitted;
   they are the fix, with the excluded observation reported, when that
   match also stands out from the others' own scatter (the outlier test
   with their scale, which an understated sigma or a bias does not pass) and
   the others pass both tests (a moved catalog point, or a lookalike that
   pulled the fix).  Otherwise a fix whose fit fails is refused, and one
   whose fit passes is kept as it is unless the others fail without the
   match that stands out (more than one match off).
7. **Alternatives**: the candidate pairs that disagree with the fix go
   through steps 3-5 again, which gives the best *alternative* consistent
   set (other catalog ids: a periodic layout's next tooth), and so on, up
   to :data:`MAX_ALTERNATIVES` while they stay within
   :data:`ALTERNATIVE_SEARCH_RATIO` of the fix.  Each hypothesis has the
   likelihood of all the frame's bearings
   (:func:`~viewinv.numeric.verdict.hypothesis_log_likelihood`); the fix is
   claimed only when its likelihood is at least ``min_likelihood_ratio``
   times the strongest alternative's, else the verdict is ``"ambiguous"``.
8. **False-match probability** of the fix, the probability that a
   consistent set of its size arises by chance in this catalog at these
   gates; the fix is claimed only when it is at most ``max_false_match``
   (default :data:`DEFAULT_MAX_FALSE_MATCH`), as star trackers accept a
   match (tetra3's ``match_threshold``, cedar-solve's mismatch
   probability).  The model is Poisson lookalikes, the one
   ``benchmarks/bench_identify.py`` checks from :math:`10^3` to :math:`10^6`
   entries: by chance, the :math:`N_{off}` indexed invariants put
   :math:`\lambda_i = N_{off} \min(1, 2 h_i / P)` entries in observation
   :math:`i`'s window, and an entry agrees with a position :math:`t` when,
   turned about the line into the bearing's half-plane, it is seen from
   :math:`t` within the re-check's gate of the bearing (its angle to the
   line, exact: the first-order gate of its single-point position is far
   too long for a bearing near the line at coarse noise).  The expected number
   :math:`\mu_i` of such lookalikes is measured on the catalog itself (the
   entries of a widened window turned about the line into the bearing's
   half-plane, :data:`BACKGROUND_CANDIDATES`), and
   :math:`q_i = 1 - e^{-\mu_i}`.  :math:`K` queried observations agree at one
   position by chance with :math:`T = P[\sum B(q_i) \ge K]`
   (Poisson-binomial, exact); the frame offers :math:`C` such positions, the
   :math:`\lambda_i / \mu_i` distinct gates the sharpest matched
   observation's lookalikes occupy along the line, so that
   :math:`P_{false} = 1 - e^{-C T}`.  With a prior, the chance that
   :math:`K` observations agree with the prior is a second bound, and the
   smaller is reported.  Ambiguous observations count as agreeing, with
   all their candidates taken as lookalikes (:math:`\mu_i` at least their
   number).  A fix from one match is at least as doubtful as
   :math:`1 - 1/H`, :math:`H` the candidate pairs that entered step 3: each
   of the others is a single-match fix as good.  Observations not queried
   (along the line, or with more than :data:`MAX_WINDOW_CANDIDATES` in their
   window) cannot match and do not count.  Limits: repeated detections are
   taken as independent, so a frame of many copies of one spurious bearing
   is judged too kindly; and the model is of a whole set arising by chance,
   not of one lookalike admitted into a true set, which only the deleted
   residual of step 5 guards against (``benchmarks/bench_false_match.py``
   measures both).  The alternatives of step 7 add the probability that
   one of them is the truth, :math:`\sum_a L_a / (L + \sum_a L_a)` with
   equal prior odds: :math:`P_{false} = P_c + P_a - P_c P_a`.

A prior position (tracking mode) drops the candidate pairs whose
single-point position disagrees with it before step 3.

Units: radians for angles and noise, the catalog's length unit for
positions; world frame.
"""

import functools
import itertools
import math
import types
from dataclasses import dataclass, field

import numpy as np

from viewinv.errors import DegenerateGeometryError, ViewinvError

from ._validate import (
    as_bool,
    as_choice,
    as_integer,
    as_positive,
    as_prior,
    as_probability,
    as_ratio,
    as_real,
    as_vector_table,
    as_weights,
    readonly,
)
from .exclusion import (
    OutlierTest,
    deleted_residuals,
    outlier_test,
    studentized_outlier_p_value,
)
from .index import TWO_PI, BruteForceIndex, CircularIndex, KVectorIndex
from .invariant import ON_LINE_SIN, angle_difference, bearing2invariant, catalog2invariant
from .line import Z_AXIS, Line
from .position import dlt_position, line_frame, line_frame_dlt, line_frame_refine
from .verdict import (
    DEFAULT_FIT_SIGNIFICANCE,
    DEFAULT_MIN_LIKELIHOOD_RATIO,
    FitTest,
    chi_square_survival,
    fit_test,
    hypothesis_log_likelihood,
)

__all__ = [
    "DEFAULT_BEARING_SIGMA",
    "DEFAULT_FIT_SIGNIFICANCE",
    "DEFAULT_MAX_FALSE_MATCH",
    "DEFAULT_MIN_LIKELIHOOD_RATIO",
    "GATE_SIGMAS",
    "INDEX_KINDS",
    "MAX_WINDOW_CANDIDATES",
    "VERDICTS",
    "Catalog",
    "Hypothesis",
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
r"""Observations whose window would hold more catalog entries than this on average
(:math:`N \cdot 2h / P`) are not queried: a bearing that close to the line says
almost nothing about which point it sees."""

DEFAULT_MAX_FALSE_MATCH = 1e-3
"""Default largest false-match probability of a claimed fix (tetra3's ``match_threshold`` default)."""

BACKGROUND_CANDIDATES = 256
"""Catalog entries step 8 samples around each observed invariant to measure the lookalike density.

The window is widened from :math:`h_i` until it holds this many entries on
average (or the whole circle), so that the density of single-point
positions along the line is measured on enough entries."""

BACKGROUND_SMOOTHING = 16.0
"""Step 8 also counts entries within this many times the position gate and divides by it.

A locally uniform density of lookalike positions is measured on sixteen
times as many entries; the larger of the two estimates is used."""

FEW_MATCHES = 4
r"""A fix from at most this many matches has little power to reveal a systematic error.

With :math:`K \le 4` bearings the residuals have at most 7 degrees of
freedom and a bias (a wrong line, an attitude bias) is mostly absorbed into
the fitted position.  What such a trap leaves behind is two pieces of weak
evidence: residuals somewhat large, and true detections that the bias has
pushed just outside the gates (near misses, :data:`NEAR_MISS_GATES`).  So
the fit's p-value :math:`p_1` and the probability :math:`p_2` that chance
lookalikes give as many near misses (:func:`_near_misses`; 1 without any)
are combined by Fisher's method, :math:`P = P[\chi^2_4 \ge -2 \ln(p_1 p_2)]
= p_1 p_2 (1 - \ln(p_1 p_2))` (:func:`_fisher_combination`), and the fix is
claimed only when :math:`P \ge` :data:`FEW_MATCH_SIGNIFICANCE`.  Under the
model both are (conservatively) uniform and independent, so an honest fix
is refused with probability at most that level; one test per fix, not a
test per piece of evidence.
"""

FEW_MATCH_SIGNIFICANCE = 0.03
"""Level of the combined test of a fix from at most :data:`FEW_MATCHES` matches.

Chosen on ``benchmarks/bench_false_match.py`` (docs/locate.md): 0.05 refuses
more honest fixes from 2-4 true detections, 0.01 admits more wrong fixes in
the trap frames."""

MAX_ALTERNATIVES = 8
"""Most alternatives step 7 looks for (the teeth of a periodic layout's comb)."""

ALTERNATIVE_SEARCH_RATIO = 1e6
"""Step 7 stops looking for more alternatives once one is this many times less likely than the fix."""

NEAR_MISS_SIGNIFICANCE = 0.01
"""Significance of the goodness-of-fit test of a fix that other detections nearly agree with.

A detection just outside the gates of a fix whose residuals are already
large is what a systematic error leaves; the level is raised only when
chance lookalikes (a spurious detection, a point missing from the catalog)
would give as many near misses with probability below
:data:`NEAR_MISS_CHANCE`."""

NEAR_MISS_GATES = 10.0
"""An unmatched detection whose single-point position is within this many gates of the fix nearly agrees."""

NEAR_MISS_CHANCE = 0.01
"""Near misses count only when chance lookalikes give as many with less than this probability.

In a dense catalog a spurious detection often has a lookalike within
:data:`NEAR_MISS_GATES` gates of any position; counted as a sign of a
systematic error, it refused honest fixes."""

_MIN_SIN_BETA = 4.0 * ON_LINE_SIN
r"""Bearings within this sine of the line get no invariant window (Eq. 35 needs :math:`\sin\beta > 0`)."""

_MAX_REFITS = 4

INDEX_KINDS = {"k-vector": KVectorIndex, "sorted": CircularIndex, "brute-force": BruteForceIndex}
"""Index implementations :func:`prepare_catalog` can build, by name."""


@dataclass(frozen=True, eq=False)
class Catalog:
    r"""A point catalog prepared for identification: invariants and their index, built once.

    Attributes
    ----------
    points : numpy.ndarray, shape (N, 3)
        Catalog points, world frame (read-only).
    ids : numpy.ndarray, shape (N,)
        Identifier of each point (read-only), unique.
    line : Line
        The observer's line of motion the invariants are taken about.
    signed : bool
        Invariants in :math:`[0, 2\pi)` (bearings of known sign) or in
        :math:`[0, \pi)` (unsigned lines of sight).
    invariants : numpy.ndarray, shape (N,)
        Clocking angles (Eq. 24), radians; NaN for points on the line.
    invariant_sigma : numpy.ndarray, shape (N,)
        Standard deviation of each invariant from the catalog position error,
        :math:`\sigma_p / \rho`, radians (0 for an exact catalog; NaN for
        points on the line).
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
        r"""Period of the invariants: :math:`2\pi` signed, :math:`\pi` unsigned."""
        return TWO_PI if self.signed else np.pi


VERDICTS = ("located", "ambiguous", "not located")
"""The verdicts of :attr:`Identification.verdict`."""


@dataclass(frozen=True, eq=False)
class Hypothesis:
    """One consistent set of matches and its fix: the claimed one, or its best alternative.

    Attributes
    ----------
    position : float
        Maximum-likelihood position along the line, length unit.
    sigma : float
        Its standard deviation, length unit.
    observations : numpy.ndarray of intp, shape (K,)
        Matched observations, ascending.
    catalog_index : numpy.ndarray of intp, shape (K,)
        The catalog row each of them sees.
    catalog_ids : tuple, length K
        The catalog id each of them sees.
    log_likelihood : float
        Log-likelihood of all the frame's bearings with the observer at
        ``position`` (:func:`~viewinv.numeric.verdict.hypothesis_log_likelihood`).
    """

    position: float
    sigma: float
    observations: np.ndarray
    catalog_index: np.ndarray
    catalog_ids: tuple
    log_likelihood: float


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
    false_match_probability : float
        Probability that the fix is false (step 8 of the module docstring):
        that a consistent set of its size arises by chance in this catalog at
        these gates, or that its best alternative is the truth; for a frame not
        located, that of the fix refused for it, or NaN when no consistent set
        was found.
    reason : str
        Why the frame is not located (empty when it is).
    verdict : str
        One of :data:`VERDICTS`: ``"located"``; ``"ambiguous"`` when an
        alternative set of matches fits nearly as well (``hypotheses`` holds
        both); ``"not located"`` otherwise.
    fit : FitTest or None
        The goodness-of-fit test at the fix (step 6), also for a fix refused;
        None when no fix was fitted.
    hypotheses : tuple of Hypothesis
        The fix's consistent set first and its best alternative second (when
        one was found); empty when no fix was fitted.
    likelihood_ratio : float
        Likelihood of the fix over that of its best alternative (step 7);
        inf when there is no alternative, NaN when no fix was fitted.
    outlier : OutlierTest or None
        The outlier test of the fix as first fitted (step 6,
        :mod:`~viewinv.numeric.exclusion`), before any exclusion; None for a
        fix from at most ``FEW_MATCHES + 1`` matches or none.
    excluded : mapping of int to int
        The observation excluded from the fix (step 6: its match did not fit
        the others, a moved catalog point or a wrong match) and the catalog
        row it was matched to; empty when none was.  ``fit`` is then the fit
        of the others.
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
    false_match_probability: float
    reason: str
    verdict: str = "not located"
    fit: FitTest | None = None
    hypotheses: tuple = ()
    likelihood_ratio: float = float("nan")
    outlier: OutlierTest | None = None
    excluded: types.MappingProxyType = field(default_factory=lambda: types.MappingProxyType({}))

    @property
    def located(self) -> bool:
        """True when a position was found."""
        return bool(np.isfinite(self.position))

    @property
    def matches(self) -> dict:
        """Observation index to catalog id."""
        return dict(zip(self.observations.tolist(), self.catalog_ids, strict=True))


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
    p = as_vector_table(points, "catalog points", allow_zero=True)
    n = p.shape[0]
    as_choice(index, "index", sorted(INDEX_KINDS))
    signed = as_bool(signed, "signed")
    ids = np.arange(n) if ids is None else np.asarray(ids)
    if ids.shape != (n,):
        raise ViewinvError(
            f"catalog ids must have one entry per point ({n}), got shape {ids.shape}"
        )
    _check_unique(ids)
    sig_p = as_weights(point_sigma, "point_sigma", (n,), per="point", at="row")
    theta = catalog2invariant(p, line, signed=signed)
    q = line.to_line_frame(p)
    rho = np.hypot(q[:, 0], q[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        theta_sigma = np.where(np.isnan(theta), np.nan, np.where(sig_p > 0, sig_p / rho, 0.0))
    off = np.flatnonzero(np.isfinite(theta))
    indexed = off[np.argsort(theta[off], kind="stable")]
    idx = INDEX_KINDS[index](theta[indexed], TWO_PI if signed else np.pi)
    return Catalog(
        points=readonly(p),
        ids=readonly(ids),
        line=line,
        signed=bool(signed),
        invariants=readonly(theta),
        invariant_sigma=readonly(theta_sigma),
        point_sigma=readonly(sig_p),
        distance_to_line=readonly(rho),
        index=idx,
        indexed=readonly(indexed.astype(np.intp)),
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
    r"""Observed invariants and the half-widths of their range queries (steps 1-2).

    .. math::

        h_i = n_\sigma \sqrt{\left(\frac{\sigma}{\sin\beta_i}\right)^2
              + \max_j \sigma_{\theta,j}^2}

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
    if not isinstance(catalog, Catalog):
        raise ViewinvError(
            f"catalog must be a Catalog (prepare_catalog), got {type(catalog).__name__}"
        )
    ell = _as_bearings(bearings)
    sig = _as_sigma(sigma, ell.shape[0])
    n_sigma = as_real(n_sigma, "n_sigma", positive=True)
    theta, sin_beta = _invariants(ell, catalog)
    return theta, _half_widths(sig, sin_beta, catalog, n_sigma)


def _as_bearings(bearings) -> np.ndarray:
    return as_vector_table(bearings, "bearings", rows="M")


def _as_sigma(sigma, m: int) -> np.ndarray:
    return as_positive(sigma, "sigma", (m,), per="bearing", at="bearing")


def _invariants(ell: np.ndarray, catalog: Catalog) -> tuple[np.ndarray, np.ndarray]:
    r"""Clocking angles (NaN near the line) and :math:`\sin\beta` of bearings."""
    theta = bearing2invariant(ell, catalog.line, signed=catalog.signed)
    v = catalog.line.vectors_to_line_frame(ell)
    sin_beta = np.hypot(v[:, 0], v[:, 1]) / np.linalg.norm(v, axis=1)
    theta = np.where(sin_beta > _MIN_SIN_BETA, theta, np.nan)
    return theta, sin_beta


def _half_widths(sig, sin_beta, catalog: Catalog, n_sigma: float) -> np.ndarray:
    # points on the line have NaN (no invariant), which fmax passes over
    cat_sigma = float(np.fmax.reduce(catalog.invariant_sigma)) if catalog.indexed.size else 0.0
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
    max_false_match: float = DEFAULT_MAX_FALSE_MATCH,
    fit_significance: float = DEFAULT_FIT_SIGNIFICANCE,
    min_likelihood_ratio: float = DEFAULT_MIN_LIKELIHOOD_RATIO,
) -> Identification:
    """Match bearings to catalog points by their invariants and locate the observer.

    See the module docstring for the eight steps.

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
    max_false_match : float
        Largest false-match probability (step 8) of a fix that is claimed,
        in (0, 1]; default :data:`DEFAULT_MAX_FALSE_MATCH`.  A fix above it is
        reported not located, with its probability and the reason.
    fit_significance : float
        Significance of the goodness-of-fit test at the fix (step 6), in
        (0, 1]; default :data:`~viewinv.numeric.verdict.DEFAULT_FIT_SIGNIFICANCE`.
        A fix that fails it is reported not located, with the statistic.
    min_likelihood_ratio : float
        Smallest likelihood ratio of a claimed fix over its best alternative
        (step 7), at least 1; default
        :data:`~viewinv.numeric.verdict.DEFAULT_MIN_LIKELIHOOD_RATIO`.  Below
        it the verdict is ``"ambiguous"``, with both hypotheses.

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
    catalog = _as_catalog(catalog, line, catalog_ids, as_bool(signed, "signed"))
    n_sigma = as_real(n_sigma, "n_sigma", positive=True)
    min_matches = as_integer(min_matches, "min_matches", minimum=1)
    max_false_match = as_probability(max_false_match, "max_false_match")
    fit_significance = as_probability(fit_significance, "fit_significance")
    min_likelihood_ratio = as_ratio(min_likelihood_ratio, "min_likelihood_ratio")
    prior = None if prior is None else as_prior(prior, "prior")
    ell = _as_bearings(bearings)
    m = ell.shape[0]
    sig = _as_sigma(sigma, m)
    ell = ell / np.linalg.norm(ell, axis=1, keepdims=True)

    windows = _windows(ell, sig, catalog, n_sigma)
    pairs = _candidate_pairs(windows, catalog)
    n_candidates = pairs[0].size
    obs, rows = _gate_invariants(*pairs, catalog, n_sigma)
    s, s_sigma = _single_point_positions(ell, sig, catalog, obs, rows)
    if prior is not None:
        keep = np.abs(s - prior[0]) <= n_sigma * np.hypot(s_sigma, prior[1])
        obs, rows, s, s_sigma = obs[keep], rows[keep], s[keep], s_sigma[keep]
    chosen = _consensus(obs, s, s_sigma, n_sigma)
    agreeing = np.unique(obs[chosen]).size
    if agreeing < min_matches:
        return _not_located(m, n_candidates, _too_few(m, agreeing, min_matches, prior))
    match_obs, match_rows = _one_to_one(
        obs[chosen], rows[chosen], np.abs(s[chosen] - np.median(s[chosen])) / s_sigma[chosen]
    )
    settled = _settle(ell, sig, catalog, obs, rows, match_obs, match_rows, n_sigma, min_matches)
    if isinstance(settled, str):
        return _not_located(m, n_candidates, settled)
    estimate, match_obs, match_rows, ambiguous = settled
    best = _hypothesis(ell, sig, catalog, obs, rows, estimate, match_obs, match_rows, prior)
    few = match_obs.size <= FEW_MATCHES
    near, by_chance = _near_misses(
        ell, sig, catalog, windows, obs, s, s_sigma, estimate, n_sigma, match_obs, ambiguous
    )
    systematic = near if by_chance < NEAR_MISS_CHANCE else 0  # as many by chance: no sign
    level = max(fit_significance, NEAR_MISS_SIGNIFICANCE if systematic and not few else 0.0)
    fit = _goodness_of_fit(sig, catalog, match_obs, match_rows, estimate, level)
    outlier = None
    if match_obs.size - 1 >= max(FEW_MATCHES + 1, min_matches):
        outlier = _outlier(ell, sig, catalog, windows, match_obs, match_rows, level)
    refused = functools.partial(_not_located, m, n_candidates, fit=fit, outlier=outlier)
    excluded = {}
    if not fit.passed and (outlier is None or outlier.passed):
        return refused(_misfit(fit, match_obs.size, systematic), hypotheses=(best,))
    exclusion = None
    if outlier is not None and not (fit.passed and outlier.passed):
        exclusion = _exclude_worst(
            ell, sig, catalog, windows, match_obs, match_rows, outlier, level
        )
    if isinstance(exclusion, _Unconfirmed) and fit.passed:
        exclusion = None  # the fit passes and no match stands out from the others: as it is
    if isinstance(exclusion, str):
        why = _misfit(fit, match_obs.size, systematic) if not fit.passed else _outlying(outlier)
        return refused(f"{why}; {exclusion}", hypotheses=(best,))
    if exclusion is not None:
        worst = outlier.worst
        excluded = {int(match_obs[worst]): int(match_rows[worst])}
        estimate, match_obs, match_rows, fit = exclusion
        best = _hypothesis(ell, sig, catalog, obs, rows, estimate, match_obs, match_rows, prior)
        refused = functools.partial(_not_located, m, n_candidates, fit=fit, outlier=outlier)
    combined = _fisher_combination(fit.p_value, by_chance)
    if few and combined < FEW_MATCH_SIGNIFICANCE:
        why = _few_misfit(match_obs.size, fit, near, by_chance, combined)
        return refused(why, hypotheses=(best,))
    alternatives = _alternatives(ell, sig, catalog, obs, rows, s, s_sigma, best, n_sigma, prior)
    hypotheses = (best, *alternatives[:1])
    ratio = _likelihood_ratio(hypotheses)
    chance = _false_match_probability(
        ell, sig, catalog, windows, match_obs, match_rows, ambiguous, estimate, n_sigma, prior
    )
    if match_obs.size == 1:  # every other candidate pair is a single-match fix just as good
        chance = max(chance, 1.0 - 1.0 / obs.size)
    alias = _alias_probability(best, alternatives)
    chance = chance + alias - chance * alias  # either, written so that tiny ones keep their digits
    refused = functools.partial(refused, chance=chance, hypotheses=hypotheses, ratio=ratio)
    if not ratio >= min_likelihood_ratio:
        return refused(_ambiguity(hypotheses, ratio, min_likelihood_ratio), verdict="ambiguous")
    if not chance <= max_false_match:
        return refused(
            f"the false-match probability of the fix from {match_obs.size} observations, "
            f"{chance:.2g}, exceeds max_false_match = {max_false_match:g}: a consistent set "
            "of that size is too likely to arise by chance in this catalog at this noise"
        )
    residuals = np.full(m, np.nan)
    residuals[match_obs] = _bearing_angles(ell[match_obs], catalog, match_rows, estimate.point)
    taken = np.zeros(m, dtype=bool)
    taken[match_obs] = True
    taken[list(ambiguous)] = True
    taken[list(excluded)] = True
    return Identification(
        observations=readonly(match_obs),
        catalog_index=readonly(match_rows),
        catalog_ids=tuple(catalog.ids[match_rows].tolist()),
        unmatched=readonly(np.flatnonzero(~taken)),
        ambiguous=types.MappingProxyType(ambiguous),
        position=float(estimate.position),
        point=readonly(estimate.point),
        sigma=float(estimate.sigma),
        residuals=readonly(residuals),
        converged=bool(estimate.converged),
        candidates=int(n_candidates),
        false_match_probability=float(chance),
        reason="",
        verdict="located",
        fit=fit,
        hypotheses=hypotheses,
        likelihood_ratio=ratio,
        outlier=outlier,
        excluded=types.MappingProxyType(excluded),
    )


def _as_catalog(catalog, line, catalog_ids, signed) -> Catalog:
    """A Catalog as given (checked against ``line`` and ``catalog_ids``) or prepared from points."""
    if not isinstance(catalog, Catalog):
        return prepare_catalog(
            catalog, Z_AXIS if line is None else line, catalog_ids, signed=signed
        )
    if catalog_ids is not None:
        raise ViewinvError("catalog_ids are taken from the Catalog; pass raw points to give ids")
    if line is not None and line != catalog.line:
        raise ViewinvError(f"line must be the catalog's line {catalog.line!r}, got {line!r}")
    return catalog


def _too_few(m: int, agreeing: int, min_matches: int, prior) -> str:
    """Why fewer than ``min_matches`` observations agree, with the way out for a single one."""
    if m < min_matches:
        why = f"{m} observation{'' if m == 1 else 's'}, fewer than min_matches = {min_matches}"
        if m == 1:
            why += (
                ": one bearing meets some catalog point from some position along the line "
                "whatever the catalog, so a single match is only a fix when accepted on purpose "
                "(min_matches = 1), best with a prior"
            )
        return why
    return (
        f"{agreeing} of {m} observations agree on a position, fewer than "
        f"min_matches = {min_matches}" + ("" if prior is None else " (within the prior)")
    )


def _settle(ell, sig, catalog, obs, rows, match_obs, match_rows, n_sigma, min_matches):
    """Steps 4-5 until the matches stop changing: ``(estimate, obs, rows, ambiguous)`` or why not."""
    degenerate = "the matched catalog points give no information on the position"
    for _ in range(_MAX_REFITS):
        estimate = _fit(ell[match_obs], sig[match_obs], catalog, match_rows)
        if estimate is None:
            return degenerate
        new_obs, new_rows, ambiguous = _recheck(ell, sig, catalog, obs, rows, estimate, n_sigma)
        new_obs, new_rows = _drop_worst_deleted(ell, sig, catalog, new_obs, new_rows, n_sigma)
        if new_obs.size < min_matches:
            return (
                f"{new_obs.size} observations pass the re-check at the fitted position, "
                f"fewer than min_matches = {min_matches}"
            )
        if np.array_equal(new_obs, match_obs) and np.array_equal(new_rows, match_rows):
            return estimate, match_obs, match_rows, ambiguous
        match_obs, match_rows = new_obs, new_rows
    estimate = _fit(ell[match_obs], sig[match_obs], catalog, match_rows)
    return degenerate if estimate is None else (estimate, match_obs, match_rows, ambiguous)


def _goodness_of_fit(sig, catalog: Catalog, obs, rows, estimate, significance) -> FitTest:
    """Step 6: the chi-square of the fix's residuals against bearing noise and catalog error."""
    distance = _distances(catalog, rows, estimate.position)
    sig_eq = np.hypot(sig[obs], catalog.point_sigma[rows] / distance)
    return fit_test(estimate.residuals, sig_eq, significance)


_CAUSES = (
    "a wrong line (origin or direction), a sigma too small, an attitude bias of the "
    "bearings, or catalog points that have moved"
)


def _outlier(ell, sig, catalog: Catalog, windows, match_obs, match_rows, level) -> OutlierTest:
    """Step 6's outlier test of a fix's matches (:func:`~viewinv.numeric.exclusion.outlier_test`)."""
    s, s_sigma = _single_point_positions(ell, sig, catalog, match_obs, match_rows)
    diff = angle_difference(
        windows.theta[match_obs], catalog.invariants[match_rows], catalog.period
    )
    cross = diff / np.hypot(windows.obs_sigma[match_obs], catalog.invariant_sigma[match_rows])
    return outlier_test(deleted_residuals(s, s_sigma, cross), level)


def _exclude_worst(ell, sig, catalog: Catalog, windows, match_obs, match_rows, outlier, level):
    """Step 6's exclusion: the fix of the others, ``(estimate, obs, rows, fit)``, or why not.

    The match with the largest deleted residual is left out and the others
    refitted; they are a fix only when they pass the goodness-of-fit test and
    the outlier test at the same level (one exclusion, not a search).
    """
    keep = np.arange(match_obs.size) != outlier.worst
    obs_k, rows_k = match_obs[keep], match_rows[keep]
    who = f"observation {int(match_obs[outlier.worst])}"
    estimate = _fit(ell[obs_k], sig[obs_k], catalog, rows_k)
    if estimate is None:
        return f"without {who} the others give no information on the position"
    fit = _goodness_of_fit(sig, catalog, obs_k, rows_k, estimate, level)
    studentized = studentized_outlier_p_value(outlier, fit.chi_square, fit.dof)
    if not studentized < level:
        return _Unconfirmed(
            f"{who} (its deleted residual the largest, {outlier.statistic:.3g} sigma) does not "
            f"stand out from the scatter of the others (p = {studentized:.2g} with their own "
            "scale, Bonferroni over the matches): every residual is large, not one"
        )
    if not fit.passed:
        return (
            f"without {who} (its deleted residual the largest) the others fail it too, "
            f"{fit}: more than one match is off"
        )
    again = _outlier(ell, sig, catalog, windows, obs_k, rows_k, level)
    if not again.passed:
        return f"without {who} another match stands out ({again}): more than one match is off"
    return estimate, obs_k, rows_k, fit


class _Unconfirmed(str):
    """Why no exclusion was made: the worst match does not stand out from the others' scatter."""


def _outlying(outlier: OutlierTest) -> str:
    """Why a fix one of whose matches stands out is not claimed as it is."""
    return (
        f"one match does not fit the others: {outlier} < {outlier.significance:g} "
        "(Bonferroni over the matches): a catalog point that has moved or a wrong match"
    )


def _misfit(fit: FitTest, k: int, near: int) -> str:
    """Why a fix that fails its goodness-of-fit test is not claimed."""
    level = f"fit_significance = {fit.significance:g}"
    if near:
        level = (
            f"{fit.significance:g} ({near} other detection{'' if near == 1 else 's'} nearly agree, "
            "more than chance explains)"
        )
    return (
        f"the fix from {k} observations fails the goodness-of-fit test: {fit} < "
        f"{level}; its residuals are too large for the stated noise: {_CAUSES}"
    )


def _few_misfit(k: int, fit: FitTest, near: int, by_chance: float, combined: float) -> str:
    """Why a fix from at most :data:`FEW_MATCHES` matches that fails the combined test is not claimed."""
    evidence = f"its fit ({fit})"
    if near:
        evidence += (
            f" and {near} other detection{'' if near == 1 else 's'} nearly agreeing with it "
            f"(within {NEAR_MISS_GATES:g} gates; as many by chance with p = {by_chance:.2g})"
        )
    return (
        f"the fix from {k} observation{'' if k == 1 else 's'} (at most {FEW_MATCHES} matches, "
        f"where a systematic error is absorbed into the position) fails the combined test: "
        f"{evidence} give p = {combined:.2g} by Fisher's method, < {FEW_MATCH_SIGNIFICANCE:g}: "
        f"{_CAUSES}"
    )


def _fisher_combination(p1: float, p2: float) -> float:
    r"""Fisher's combination of two independent p-values: :math:`P[\chi^2_4 \ge -2 \ln(p_1 p_2)]`.

    Examples
    --------
    >>> _fisher_combination(1.0, 1.0), round(_fisher_combination(0.1, 1.0), 6)
    (1.0, 0.330259)
    """
    product = p1 * p2
    if not product > 0.0:
        return 0.0
    return chi_square_survival(-2.0 * math.log(product), 4)


def _near_misses(
    ell, sig, catalog, windows, obs, s, s_sigma, estimate, n_sigma, match_obs, ambiguous
):
    r"""Observations that nearly agree with the fix, when more do than chance explains.

    A pair is a near miss when its single-point position is within
    :data:`NEAR_MISS_GATES` gates of the fix but outside one, and an
    observation neither matched nor ambiguous with such a pair nearly agrees.
    By chance (a spurious detection, a point missing from the catalog) each
    queried observation that is neither has :math:`\nu_i` lookalikes in that
    band, measured on the catalog as the false-match probability measures
    them (:func:`_lookalikes_near` with the gate widened
    :data:`NEAR_MISS_GATES` times, the band a box rather than the re-check's
    disc); :math:`n` near misses are a sign of a systematic error only when
    :math:`P[\sum_i B(1 - e^{-\nu_i}) \ge n] <` :data:`NEAR_MISS_CHANCE`.
    Returns :math:`n` and that probability (1 when :math:`n = 0`).
    """
    off = np.abs(s - estimate.position) / (n_sigma * np.hypot(s_sigma, estimate.sigma))
    near = np.unique(obs[(off > 1.0) & (off <= NEAR_MISS_GATES)])
    taken = np.union1d(match_obs, np.fromiter(ambiguous, dtype=np.intp, count=len(ambiguous)))
    near = np.setdiff1d(near, taken)
    if not near.size:
        return 0, 1.0
    others = np.setdiff1d(np.flatnonzero(windows.queried), taken)
    own = np.full(ell.shape[0], -1, dtype=np.intp)
    nu = _lookalikes_near(
        ell,
        sig,
        catalog,
        windows,
        others,
        own,
        estimate.position,
        estimate.sigma,
        NEAR_MISS_GATES * n_sigma,
    )
    chance = _poisson_binomial_tail(-np.expm1(-nu / (0.25 * np.pi)), int(near.size))
    return int(near.size), chance


def _log_likelihood(ell, sig, catalog: Catalog, obs, rows, t: float, prior) -> float:
    """Step 7: log-likelihood of every bearing of the frame with the observer at ``t``."""
    angle = _bearing_angles(ell[obs], catalog, rows, catalog.line.point_at(t))
    spread = np.hypot(sig[obs], catalog.point_sigma[rows] / _distances(catalog, rows, t))
    return hypothesis_log_likelihood(obs, angle, spread, ell.shape[0], catalog.signed, prior, t)


def _hypothesis(ell, sig, catalog: Catalog, obs, rows, estimate, match_obs, match_rows, prior):
    """A :class:`Hypothesis` of the fix ``estimate`` from its matches, over all candidate pairs."""
    return Hypothesis(
        position=float(estimate.position),
        sigma=float(estimate.sigma),
        observations=readonly(match_obs),
        catalog_index=readonly(match_rows),
        catalog_ids=tuple(catalog.ids[match_rows].tolist()),
        log_likelihood=_log_likelihood(ell, sig, catalog, obs, rows, estimate.position, prior),
    )


def _alternatives(ell, sig, catalog: Catalog, obs, rows, s, s_sigma, best, n_sigma, prior):
    """Step 7: the alternatives to the fix ``best``, strongest first (at most :data:`MAX_ALTERNATIVES`).

    Each is the best consistent set among the pairs that disagree with the
    fix and with every alternative found before it (:func:`_alternative`);
    the search goes on while the last one found is within
    :data:`ALTERNATIVE_SEARCH_RATIO` of the fix (a comb of equally good
    positions, which one alternative would undercount).
    """
    found = []
    for _ in range(MAX_ALTERNATIVES):
        other = _alternative(
            ell, sig, catalog, obs, rows, s, s_sigma, (best, *found), n_sigma, prior
        )
        if other is None:
            break
        found.append(other)
        if best.log_likelihood - other.log_likelihood > math.log(ALTERNATIVE_SEARCH_RATIO):
            break
    return sorted(found, key=lambda h: -h.log_likelihood)


def _alias_probability(best, alternatives) -> float:
    r"""Probability that one of the alternatives is the truth, with equal prior odds.

    :math:`\sum_a L_a / (L_{fix} + \sum_a L_a)`; with one alternative
    :func:`~viewinv.numeric.verdict.alias_probability` of the ratio.
    """
    if not alternatives:
        return 0.0
    with np.errstate(over="ignore"):
        others = sum(
            math.exp(min(700.0, a.log_likelihood - best.log_likelihood)) for a in alternatives
        )
    return others / (1.0 + others)


def _alternative(ell, sig, catalog: Catalog, obs, rows, s, s_sigma, taken, n_sigma, prior):
    r"""The best consistent set among the pairs that disagree with every hypothesis ``taken``.

    The candidate pairs whose single-point position is outside the gate of
    each hypothesis, :math:`|s_{ij} - \hat s| > n_\sigma \sqrt{\sigma_{s,ij}^2 +
    \sigma_{\hat s}^2}`, go through steps 3-5 again (a single observation
    may make one); the fix they settle on, if it is itself outside their
    gates, is an alternative; None if there is none.
    """
    far = np.ones(obs.size, dtype=bool)
    for h in taken:
        far &= np.abs(s - h.position) > n_sigma * np.hypot(s_sigma, h.sigma)
    a_obs, a_rows, a_s, a_sigma = obs[far], rows[far], s[far], s_sigma[far]
    chosen = _consensus(a_obs, a_s, a_sigma, n_sigma)
    if not chosen.size:
        return None
    score = np.abs(a_s[chosen] - np.median(a_s[chosen])) / a_sigma[chosen]
    match_obs, match_rows = _one_to_one(a_obs[chosen], a_rows[chosen], score)
    settled = _settle(ell, sig, catalog, a_obs, a_rows, match_obs, match_rows, n_sigma, 1)
    if isinstance(settled, str):
        return None
    other, match_obs, match_rows, _ = settled
    for h in taken:
        if abs(other.position - h.position) <= n_sigma * math.hypot(other.sigma, h.sigma):
            return None  # the same position: no alternative to its claim
    return _hypothesis(ell, sig, catalog, obs, rows, other, match_obs, match_rows, prior)


def _likelihood_ratio(hypotheses: tuple) -> float:
    """Likelihood of the first hypothesis over the second's; inf without a second."""
    if len(hypotheses) < 2:
        return math.inf
    with np.errstate(over="ignore"):
        return float(np.exp(hypotheses[0].log_likelihood - hypotheses[1].log_likelihood))


def _ambiguity(hypotheses: tuple, ratio: float, min_ratio: float) -> str:
    """Why an ambiguous fix is not claimed: both positions, their matches and the ratio."""
    best, other = hypotheses
    return (
        f"ambiguous: the fix at {best.position:.6g} +/- {best.sigma:.3g} from "
        f"{best.observations.size} observations and an alternative at {other.position:.6g} +/- "
        f"{other.sigma:.3g} from {other.observations.size} (other catalog points) fit nearly "
        f"as well: likelihood ratio {ratio:.3g} < min_likelihood_ratio = {min_ratio:g}"
    )


def _drop_worst_deleted(ell, sig, catalog: Catalog, obs, rows, n_sigma: float):
    r"""Drop the match least consistent with the fix of the others, if it fails their gate.

    A lookalike close to the observer passes the re-check's gate of a fix it
    has itself pulled towards it.  Its *deleted* residual does not: with
    single-point positions :math:`s_j \pm \sigma_j` (Eq. 35, one point) and
    :math:`w_j = 1/\sigma_j^2`, the fix of the others is
    :math:`\bar s_{-j} = \sum_{k \ne j} w_k s_k / \sum_{k \ne j} w_k` with
    variance :math:`1/\sum_{k \ne j} w_k`, and match :math:`j` is kept when
    :math:`|s_j - \bar s_{-j}| \le n_\sigma \sqrt{\sigma_j^2 + 1/\sum_{k \ne j} w_k}`.
    The worst failing match goes; the refit decides about the others.
    """
    if obs.size < 3:
        return obs, rows
    s, s_sigma = _single_point_positions(ell, sig, catalog, obs, rows)
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        w = 1.0 / s_sigma**2
        rest = w.sum() - w
        mean = (np.sum(w * s) - w * s) / rest
        z = np.abs(s - mean) / np.sqrt(s_sigma**2 + 1.0 / rest)
    worst = int(np.argmax(np.where(np.isfinite(z), z, -1.0)))
    if not z[worst] > n_sigma:
        return obs, rows
    keep = np.arange(obs.size) != worst
    return obs[keep], rows[keep]


def _not_located(
    m: int,
    n_candidates: int,
    reason: str,
    chance=np.nan,
    *,
    verdict: str = "not located",
    fit: FitTest | None = None,
    hypotheses: tuple = (),
    ratio: float = np.nan,
    outlier: OutlierTest | None = None,
) -> Identification:
    nan3 = np.full(3, np.nan)
    empty = np.zeros(0, dtype=np.intp)
    return Identification(
        observations=readonly(empty),
        catalog_index=readonly(empty),
        catalog_ids=(),
        unmatched=readonly(np.arange(m)),
        ambiguous=types.MappingProxyType({}),
        position=float("nan"),
        point=readonly(nan3),
        sigma=float("nan"),
        residuals=readonly(np.full(m, np.nan)),
        converged=False,
        candidates=int(n_candidates),
        false_match_probability=float(chance),
        reason=reason,
        verdict=verdict,
        fit=fit,
        hypotheses=hypotheses,
        likelihood_ratio=float(ratio),
        outlier=outlier,
    )


@dataclass(frozen=True, eq=False)
class _Windows:
    """Step 2's range queries of one frame: which observations are queried, and how wide."""

    theta: np.ndarray  # observed invariants, NaN near the line
    half_width: np.ndarray  # h_i, NaN where not queried
    obs_sigma: np.ndarray  # sigma / sin(beta)
    queried: np.ndarray  # bool: a finite invariant and a window of at most MAX_WINDOW_CANDIDATES


def _windows(ell, sig, catalog: Catalog, n_sigma: float) -> _Windows:
    theta, sin_beta = _invariants(ell, catalog)
    h = _half_widths(sig, sin_beta, catalog, n_sigma)
    with np.errstate(invalid="ignore"):
        expected = len(catalog.indexed) * 2.0 * h / catalog.period
        queried = np.isfinite(theta) & (expected <= MAX_WINDOW_CANDIDATES)
    with np.errstate(divide="ignore"):
        obs_sigma = sig / sin_beta
    return _Windows(theta, np.where(queried, h, np.nan), obs_sigma, queried)


def _candidate_pairs(windows: _Windows, catalog: Catalog):
    """Step 2: range queries; returns (obs, catalog row, observed theta, observed sigma_theta)."""
    theta, h = windows.theta, windows.half_width
    result = catalog.index.query_batch(theta - h, theta + h)  # NaN bounds: no candidates
    obs = np.repeat(np.arange(theta.size), result.counts)
    rows = catalog.indexed[result.indices]
    return obs, rows, theta[obs], windows.obs_sigma[obs]


def _gate_invariants(obs, rows, theta, obs_sigma, catalog: Catalog, n_sigma: float):
    """Each pair on its own combined sigma (the query used the catalog's largest)."""
    diff = angle_difference(theta, catalog.invariants[rows], catalog.period)
    keep = np.abs(diff) <= n_sigma * np.hypot(obs_sigma, catalog.invariant_sigma[rows])
    return obs[keep], rows[keep]


def _single_point_positions(ell, sig, catalog: Catalog, obs, rows):
    r"""Step 3: position from each pair alone (Eq. 35, d = 1) and its one-point CRB.

    The bound is :func:`~viewinv.numeric.position.position_crb` for one point,
    :math:`\sigma_{eq} D^2 / \rho`, with the catalog error folded into the
    bearing noise as :math:`\sigma_{eq}^2 = \sigma^2 + (\sigma_p / D)^2`.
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
    starts = _run_starts(obs)  # pairs come grouped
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
    bounds = np.concatenate(([0], np.flatnonzero(o[1:] != o[:-1]) + 1, [o.size]))
    reach = np.empty_like(b)  # running maximum of the upper ends within each observation
    for g0, g1 in itertools.pairwise(bounds):
        np.maximum.accumulate(b[g0:g1], out=reach[g0:g1])
    new_run = np.concatenate(([True], (o[1:] != o[:-1]) | (a[1:] > reach[:-1])))
    first = np.flatnonzero(new_run)
    last = np.append(first[1:], o.size) - 1
    return a[first], reach[last]


def _closest_per_observation(obs, s, s_sigma, lo, hi, t) -> np.ndarray:
    """For each observation, its pair whose interval holds ``t`` and is closest to it."""
    z = np.where((lo <= t) & (t <= hi), np.abs(s - t) / s_sigma, np.inf)
    order = np.lexsort((z, obs))
    first = order[_run_starts(obs[order])]
    return first[np.isfinite(z[first])]


def _run_starts(keys: np.ndarray) -> np.ndarray:
    """Index of the first element of each run of equal consecutive ``keys``; none for no keys."""
    if not keys.size:
        return np.zeros(0, dtype=np.intp)
    return np.flatnonzero(np.concatenate(([True], keys[1:] != keys[:-1])))


def _one_to_one(obs, rows, score) -> tuple[np.ndarray, np.ndarray]:
    """Keep, for each catalog row claimed by several observations, the best-scoring one."""
    order = np.lexsort((score, rows))
    keep = order[_run_starts(rows[order])]
    keep = keep[np.argsort(obs[keep], kind="stable")]
    return obs[keep].astype(np.intp), rows[keep].astype(np.intp)


def _fit(ell, sig, catalog: Catalog, rows):
    """Step 4: Eq. (35) then the ML refinement, from matched pairs; None if degenerate."""
    points = catalog.points[rows]
    try:
        local, local_points = line_frame(ell, points, catalog.line)  # once for both
        s0 = line_frame_dlt(local, local_points)
        if not catalog.signed:  # unsigned lines of sight: point each bearing at its point
            towards = np.einsum("ij,ij->i", ell, points - catalog.line.point_at(s0))
            local = np.where(towards[:, np.newaxis] < 0, -local, local)
        sig_eq = np.hypot(sig, catalog.point_sigma[rows] / _distances(catalog, rows, s0))
        estimate = line_frame_refine(local, local_points, catalog.line, sig_eq, s0)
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
    cross = np.linalg.norm(_cross(ell, d), axis=-1)
    dot = np.einsum("ij,ij->i", ell, d)
    if not catalog.signed:
        dot = np.abs(dot)
    return np.arctan2(cross, dot)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of two (K, 3) arrays, as :func:`numpy.cross` computes it, cheaper."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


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
    first = _run_starts(obs_ok)
    counts = np.diff(np.append(first, obs_ok.size))
    single = first[counts == 1]
    ambiguous = {
        int(obs_ok[f]): tuple(int(r) for r in rows_ok[f : f + c])
        for f, c in zip(first[counts > 1], counts[counts > 1], strict=True)
    }
    match_obs, match_rows = _one_to_one(obs_ok[single], rows_ok[single], z[single])
    return match_obs, match_rows, ambiguous


def _false_match_probability(
    ell,
    sig,
    catalog: Catalog,
    windows: _Windows,
    match_obs,
    match_rows,
    ambiguous,
    estimate,
    n_sigma,
    prior,
) -> float:
    r"""Step 8: probability that a consistent set of this fix's size arises by chance.

    With :math:`K` observations agreeing at :math:`\hat s \pm \sigma_{\hat s}`
    (``estimate``; the matches and the ambiguous observations), each queried observation agrees with a position by chance with
    :math:`q_i = 1 - e^{-\mu_i}` (:func:`_lookalikes_near` at :math:`\hat s`,
    :math:`\sigma_{\hat s}`: the re-check's gate).  The frame offers
    :math:`C` distinct positions for a fix that sharp: a matched observation
    puts its :math:`\lambda_i` lookalikes at :math:`\lambda_i / \mu_i` distinct
    gates along the line, and the sharpest one counts,

    .. math::

        C = \max\Big(1, \max_{i\ matched} \frac{\lambda_i}{\mu_i}\Big), \qquad
        P_{false} = 1 - \exp\Big(-C\, P\Big[\sum_i B(q_i) \ge K\Big]\Big),

    the tail of the Poisson-binomial distribution exact.  With a prior
    :math:`(s_0, \sigma_0)` the chance that :math:`K` queried observations agree
    with it, :math:`P[\sum_i B(q_i(s_0, \sigma_0)) \ge K]`, bounds the same
    event and the smaller of the two is returned.
    """
    queried = np.flatnonzero(windows.queried)
    own = np.full(ell.shape[0], -1, dtype=np.intp)
    own[match_obs] = match_rows
    own[list(ambiguous)] = [rows[0] for rows in ambiguous.values()]
    agreeing = match_obs.size + len(ambiguous)  # an ambiguous observation agrees too
    mu = _lookalikes_near(
        ell, sig, catalog, windows, queried, own, estimate.position, estimate.sigma, n_sigma
    )
    # an ambiguous observation agrees, but its candidates are lookalikes seen in its own window
    seen = np.zeros(ell.shape[0])
    seen[list(ambiguous)] = [len(rows) for rows in ambiguous.values()]
    mu = np.maximum(mu, seen[queried])
    lam = len(catalog.indexed) * np.minimum(1.0, 2.0 * windows.half_width[queried] / catalog.period)
    matched = np.isin(queried, match_obs)
    cells = max(1.0, float(np.max(lam[matched] / mu[matched], initial=1.0)))
    tail = _poisson_binomial_tail(-np.expm1(-mu), agreeing)
    chance = float(-np.expm1(-cells * tail))
    if prior is not None:
        mu = _lookalikes_near(ell, sig, catalog, windows, queried, own, prior[0], prior[1], n_sigma)
        mu = np.maximum(mu, seen[queried])
        chance = min(chance, _poisson_binomial_tail(-np.expm1(-mu), agreeing))
    return chance


def _lookalikes_near(ell, sig, catalog: Catalog, windows, queried, own, t, t_sigma, n_sigma):
    r"""Expected catalog entries in each queried window consistent with position ``t`` by chance.

    Entry :math:`j` (line frame :math:`\rho_j, z_j`) turned about the line into
    the half-plane of bearing :math:`i` (angle :math:`\beta_i` to the line,
    :math:`\pi - \beta_i` for an unsigned bearing on the other side) is seen
    from :math:`t` at the angle :math:`\beta_j(t) = \operatorname{atan2}(\rho_j,
    z_j - t)` to the line, at distance :math:`D_j`; it is consistent when
    :math:`|\beta_j(t) - \beta_i| \le n_\sigma \sqrt{\sigma^2 + (\sigma_p / D_j)^2
    + (\sigma_t \rho_j / D_j^2)^2}`, the re-check's gate (step 5).  This is the
    single-point position's gate :math:`|s_{ij} - t| \le n_\sigma
    \sqrt{\sigma_{s,ij}^2 + \sigma_t^2}` (Eq. 35 with one point) without its
    first-order approximation, which fails when :math:`n_\sigma \sigma` is not
    small against :math:`\beta_i` (a bearing near the line at coarse noise: the
    first-order gate then spans a stretch of the line far too long, and counted
    seven times the lookalikes actually in the gates of the honest frames of
    ``benchmarks/bench_false_match.py``).
    Counted over a window widened to :math:`w_i` (:data:`BACKGROUND_CANDIDATES`)
    and scaled by :math:`\min(1, h_i / w_i)`; the count is the larger of the
    count in the gate and (count in :data:`BACKGROUND_SMOOTHING` gates + 1) /
    :data:`BACKGROUND_SMOOTHING`.  Each observation's own match is left out:
    only the background of lookalikes is measured.
    """
    n_off = len(catalog.indexed)
    if not (n_off and queried.size):
        return np.zeros(queried.size)
    theta, h = windows.theta[queried], windows.half_width[queried]
    lam = n_off * 2.0 * h / catalog.period
    wide = np.minimum(0.5 * catalog.period, h * np.maximum(1.0, BACKGROUND_CANDIDATES / lam))
    crowded = catalog.index.count_batch(theta - wide, theta + wide) > 4 * BACKGROUND_CANDIDATES
    wide = np.where(crowded, h, wide)  # clustered invariants: the window itself only
    result = catalog.index.query_batch(theta - wide, theta + wide)
    which = np.repeat(np.arange(queried.size), result.counts)
    obs, rows = queried[which], catalog.indexed[result.indices]
    v = catalog.line.vectors_to_line_frame(ell[obs])
    q = catalog.line.to_line_frame(catalog.points[rows])
    sin_beta = np.hypot(v[:, 0], v[:, 1])
    rho = catalog.distance_to_line[rows]
    side = 1.0 if catalog.signed else np.where(v[:, 0] * q[:, 0] + v[:, 1] * q[:, 1] < 0, -1.0, 1.0)
    beta = np.arctan2(sin_beta, side * v[:, 2])  # the bearing's angle to the line
    ahead = q[:, 2] - t
    distance = np.maximum(np.hypot(rho, ahead), np.finfo(float).tiny)
    with np.errstate(over="ignore", invalid="ignore"):
        spread = np.sqrt(
            sig[obs] ** 2
            + (catalog.point_sigma[rows] / distance) ** 2
            + (t_sigma * rho / distance**2) ** 2
        )
        off = np.abs(np.arctan2(rho, ahead) - beta)  # the entry's angle to the line from t
        gate = n_sigma * spread
        background = rows != own[obs]
        near = background & (off <= gate)
        around = background & (off <= BACKGROUND_SMOOTHING * gate)
    count = np.bincount(which, near, minlength=queried.size)
    smoothed = (np.bincount(which, around, minlength=queried.size) + 1.0) / BACKGROUND_SMOOTHING
    # the re-check's gate is a disc in the bearing's tangent plane: pi/4 of the box counted
    return 0.25 * np.pi * np.maximum(count, smoothed) * np.minimum(1.0, h / wide)


def _poisson_binomial_tail(q: np.ndarray, k: int) -> float:
    """Probability of at least ``k`` successes in independent trials of probabilities ``q``.

    Exact, by the recurrence over trials on the count truncated at ``k`` (the
    last state absorbs), with no subtraction, so tiny tails keep their digits.
    """
    if k <= 0:
        return 1.0
    if k > q.size:
        return 0.0
    dist = np.zeros(k + 1)
    dist[0] = 1.0
    for p in q:
        step = dist[:-1] * p
        dist[:-1] *= 1.0 - p
        dist[1:] += step
    return float(dist[k])
