r"""Propose invariants by normalization: a cross-section of the orbits, then interpolation.

The idea (moving frames; Hubert and Kogan, JSC 42, 2007).  For a tuple of
:math:`k` points, the measurements :math:`m = h(p, u)` of one view move, as
the unknowns :math:`u` vary, on an *orbit* of dimension :math:`r` (the
generic rank of :math:`\partial h / \partial u`).  Fix :math:`r` of the
:math:`kM` measurement coordinates to constants :math:`c` (a cross-section
:math:`S`, chosen greedily so that the fixed rows of
:math:`\partial h / \partial u` have rank :math:`r`).  Where an orbit meets
:math:`S` once, the other coordinates of the meeting point are the values
of invariants: the *normalized coordinates* (for five coplanar points under
a homography, the first four sent to a frame, the fifth point's coordinates
are its two cross-ratios).

Samples without solving for the unknowns.  Camera models are
linear-fractional in the catalog coordinates, so :math:`h_J(p, u_0) = c`
is *linear* in part of :math:`p` once the denominators are cleared: for a
random :math:`u_0` and random other coordinates, one small linear solve
modulo a prime per sample puts :math:`h(p, u_0)` on :math:`S`.  Its free
coordinates are the invariants' values :math:`g`, and
:math:`m = h(p, u_1)` for a fresh random :math:`u_1` is a generic
measurement of the same orbit.  The measured form :math:`f = C/E` of each
normalized coordinate is then the null space of the *linear* conditions
:math:`C(m) - g\,E(m) = 0` over the samples, with :math:`C, E` spanned by
the monomials of a degree bound (per point and in total), widened until a
form is found: :math:`2n` unknowns for :math:`n` monomials, where the
wedge ansatz of :mod:`viewinv.symbolic.search` needs :math:`n(n-1)/2`.

Weights.  When the orbits contain the scaling of a measurement coordinate
(:func:`scalings`), the numerator and denominator of a form can be taken of
one weight (:func:`weight_classes`), so each degree bound is interpolated
one weight class at a time, on samples shared by every system.

What is not covered.  One view only (several views need the forms to agree
across views); the fixed measurements must be linear-fractional in the
coordinates solved for (the check is exact, on the measurements' terms);
and where an orbit meets the cross-section more than once, the normalized
values are algebraic rather than rational, so no rational form fits them
and nothing is proposed.  Everything proposed here is a proposal: the
caller proves each invariant exactly and keeps it by the exact Jacobian
rank.
"""

import functools
import itertools
import math
import time
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import flint
import numpy as np

from .model import OnePointModel
from .modular import (
    evaluate_terms,
    inverse_mod,
    lift_rationals,
    monomial_exponents,
    monomial_values,
    nmod_matrix,
    nullspace_mod,
    pivot_columns_mod,
    power_table,
    rref_mod,
)
from .rank import CompiledRational, EvaluationError

__all__ = [
    "CrossSection",
    "NormalizedForm",
    "choose_section",
    "degree_schedule",
    "measurements_independent",
    "monomial_count",
    "normalized_forms",
    "scalings",
    "tuple_bound",
    "weight_classes",
]

#: Primes of the interpolation (below 2**31); more are used when two do not lift the coefficients.
NORMALIZE_PRIMES = (2147483629, 2147483587, 2147483579, 2147483563)
#: Extra samples beyond the number of unknowns of each null space.
_EXTRA_SAMPLES = 24
#: Range of the random integers used as coordinates and unknowns.
_SAMPLE_RANGE = 2**20
#: Coefficients accepted from one prime when numerator and denominator stay below this.
_SMALL = 2**8
#: Samples on which a cross-section is tried before it is used.
_TRIAL_SAMPLES = 16


@dataclass(frozen=True)
class CrossSection:
    """Measurement coordinates of a ``k``-point tuple fixed to constants, and how to reach them.

    ``fixed`` lists ``(slot, measurement)`` pairs (0-based).  ``targets[s]``
    is slot ``s``'s point in homogeneous coordinates ``(t_1, ..., t_M, t_0)``:
    its fixed measurements are sent to ``m_j = t_j / t_0``, or, with
    ``t_0 = 0`` and a denominator shared by the slot's measurements, to the
    point at infinity in direction ``t`` (the conditions are linear in the
    numerators and the denominator either way).  ``solved[s]`` are the
    catalog coordinates of slot ``s`` solved for (as many as the slot's fixed
    measurements); ``normalized`` are the free measurement coordinates of the
    last slot, whose values are the invariants proposed; ``orbit`` is the
    orbit dimension :math:`r`.
    """

    k: int
    fixed: tuple[tuple[int, int], ...]
    targets: tuple[tuple[int, ...], ...]
    solved: tuple[tuple[int, ...], ...]
    normalized: tuple[tuple[int, int], ...]
    orbit: int


@dataclass(frozen=True)
class NormalizedForm:
    """The measured form found for one normalized coordinate.

    ``numerator`` and ``denominator`` are exact coefficients over the
    monomials ``exponents`` (rows over the ``k * M`` measurements,
    point-major); ``degree`` is the ``(per point, total)`` bound that found it.
    """

    coordinate: tuple[int, int]
    exponents: tuple[tuple[int, ...], ...]
    numerator: tuple[Fraction, ...]
    denominator: tuple[Fraction, ...]
    degree: tuple[int, int]


# --------------------------------------------------------------------------- evaluation


class _Measurements:
    """One view's measurements as term lists over (coordinates, unknowns), and their derivatives."""

    def __init__(self, model: OnePointModel):
        view = model.scenario.views[0]
        gens = (*model.coordinates, *view.unknowns)
        self.n = len(model.coordinates)
        self.a = len(view.unknowns)
        self.num, self.den = [], []
        for m in view.measurements:
            f = CompiledRational.compile(m, gens)
            self.num.append(f.value.terms("num"))
            self.den.append(f.value.terms("den"))
        self.top = max(max(e, default=0) for terms in (*self.num, *self.den) for e, _, _ in terms)

    @property
    def count(self) -> int:
        return len(self.num)

    def table(self, values: np.ndarray, p: int):
        return power_table(values % p, self.top, p)

    def parts(self, j: int, table, p: int) -> tuple[np.ndarray, np.ndarray]:
        return evaluate_terms(self.num[j], table, p), evaluate_terms(self.den[j], table, p)

    @cached_property
    def _derivatives(self) -> list[tuple[list, list]]:
        """Per measurement: the term lists of its numerator's and denominator's partials."""
        gens = range(self.n + self.a)
        return [
            ([_derivative(num, g) for g in gens], [_derivative(den, g) for g in gens])
            for num, den in zip(self.num, self.den, strict=True)
        ]

    def part_gradients(self, j: int, point: np.ndarray, p: int):
        """Numerator, denominator of ``m_j`` and their gradients over (coordinates, unknowns)."""
        table = self.table(point[None, :], p)
        num, den = (int(v[0]) for v in self.parts(j, table, p))
        dnum, dden = self._derivatives[j]
        dn = [int(evaluate_terms(t, table, p)[0]) for t in dnum]
        dd = [int(evaluate_terms(t, table, p)[0]) for t in dden]
        return num, den, np.array(dn, dtype=np.int64), np.array(dd, dtype=np.int64)

    def gradients(self, points: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray]:
        """``d m_j`` over (coordinates, unknowns) at each row of ``points``: ``(rows, M, n + a)``.

        Also the mask of the rows where every denominator is non-zero (their
        gradients are meaningless elsewhere).  One pass over each term list.
        """
        table = self.table(points, p)
        rows = points.shape[0]
        out = np.zeros((rows, self.count, self.n + self.a), dtype=np.int64)
        ok = np.ones(rows, dtype=bool)
        for j in range(self.count):
            num, den = self.parts(j, table, p)
            ok &= den != 0
            inv2 = inverse_mod(np.where(den != 0, den, 1), p) ** 2 % p
            for g, (tn, td) in enumerate(zip(*self._derivatives[j], strict=True)):
                dn, dd = evaluate_terms(tn, table, p), evaluate_terms(td, table, p)
                out[:, j, g] = (dn * den - num * dd) % p * inv2 % p
        return out, ok

    def gradient(self, j: int, point: np.ndarray, p: int) -> np.ndarray | None:
        """``d m_j`` over (coordinates, unknowns) at one point (None where the denominator is 0)."""
        num, den, dn, dd = self.part_gradients(j, point, p)
        if den == 0:
            return None
        return (dn * den - num * dd) % p * pow(den * den, -1, p) % p

    def shared_denominator(self, js) -> bool:
        """Whether the measurements ``js`` have one denominator (exactly, as reduced fractions)."""
        return len({tuple(sorted(self.den[j])) for j in js}) == 1

    def affine_in(self, j: int, coords: tuple[int, ...]) -> bool:
        """Whether measurement ``j``'s numerator and denominator are affine in ``coords`` jointly."""
        return all(
            sum(e[c] for c in coords) <= 1
            for terms in (self.num[j], self.den[j])
            for e, _, _ in terms
        )


#: View 1's measurements as term lists, per scenario (read-only once built).
_MEASUREMENTS: dict = {}


def _measurements_of(model: OnePointModel) -> _Measurements:
    """:class:`_Measurements` of the model, built once per scenario (every proposer reads it)."""
    key = model.scenario
    if key not in _MEASUREMENTS:
        if len(_MEASUREMENTS) >= 64:
            _MEASUREMENTS.pop(next(iter(_MEASUREMENTS)))
        _MEASUREMENTS[key] = _Measurements(model)
    return _MEASUREMENTS[key]


def _derivative(terms, g: int):
    out = []
    for e, cp, cq in terms:
        if e[g]:
            f = list(e)
            f[g] -= 1
            out.append((tuple(f), cp * e[g], cq))
    return tuple(out)


def _rank(rows: list[np.ndarray], p: int) -> int:
    if not rows:
        return 0
    return len(pivot_columns_mod(np.array(rows, dtype=np.int64) % p, p))


# --------------------------------------------------------------------------- the cross-section


def _frames(M: int, k: int, rng):
    """Target points ``(t_1, ..., t_M, t_0)`` for ``k`` slots, the projective frame first.

    First the standard frame of projective space (the points at infinity of
    the axes, the origin, the unit point: the normalized coordinates are then
    ratios of brackets, of low degree), then an affine one (0, e_1, ..., e_M,
    1, -1, ...), then random small integers.
    """
    unit = [tuple(int(i == t) for i in range(M + 1)) for t in range(M + 1)]
    projective = [*unit, (1,) * (M + 1)]
    affine = [(0,) * M + (1,)] + [(*(int(i == t) for i in range(M)), 1) for t in range(M)]
    affine += [(c,) * M + (1,) for c in (1, -1, 2, -2)]
    for frame in (projective, affine):
        extra = [(*(int(v) for v in rng.integers(-9, 10, size=M)), 1) for _ in range(k)]
        yield (frame + extra)[:k]
    for _ in range(4):
        yield [(*(int(v) for v in rng.integers(-9, 10, size=M)), 1) for _ in range(k)]


def _jacobians(meas: _Measurements, k: int, rng, p: int):
    """Rows d m_(s, j) / d u and the per-slot blocks d m_j / d p_s at a random point, mod ``p``."""
    for _ in range(8):
        u = rng.integers(1, _SAMPLE_RANGE, size=meas.a, dtype=np.int64)
        xs = [rng.integers(1, _SAMPLE_RANGE, size=meas.n, dtype=np.int64) for _s in range(k)]
        grads, ok = meas.gradients(np.stack([np.concatenate([x, u]) for x in xs]), p)
        if ok.all():
            ju = [grads[s, j, meas.n :] for s in range(k) for j in range(meas.count)]
            jp = [[grads[s, j, : meas.n] for j in range(meas.count)] for s in range(k)]
            return ju, jp
    raise EvaluationError("the measurements' denominators kept vanishing at random points")


def _full_rows(meas, k, ju, jp):
    rows = []
    for s in range(k):
        for j in range(meas.count):
            row = np.zeros(k * meas.n + meas.a, dtype=np.int64)
            row[s * meas.n : (s + 1) * meas.n] = jp[s][j]
            row[k * meas.n :] = ju[s * meas.count + j]
            rows.append(row)
    return rows


def _measurement_rank(meas, k, seed, p=NORMALIZE_PRIMES[0]) -> int:
    """Rank of the ``k`` points' measurements over coordinates and unknowns, at a random point."""
    rng = np.random.default_rng((seed + 7919 * k) % 2**63)
    ju, jp = _jacobians(meas, k, rng, p)
    return _rank(_full_rows(meas, k, ju, jp), p)


#: ``(rank over coordinates and unknowns, rank over the unknowns)`` per (scenario, k, seed, p).
_TUPLE_RANKS: dict = {}


def _tuple_ranks(model: OnePointModel, k: int, seed: int, p: int) -> tuple[int, int]:
    key = (model.scenario, k, seed, p)
    if key not in _TUPLE_RANKS:
        if len(_TUPLE_RANKS) >= 256:
            _TUPLE_RANKS.pop(next(iter(_TUPLE_RANKS)))
        meas = _measurements_of(model)
        rng = np.random.default_rng((seed + 7919 * k) % 2**63)
        ju, jp = _jacobians(meas, k, rng, p)
        _TUPLE_RANKS[key] = (_rank(_full_rows(meas, k, ju, jp), p), _rank(ju, p))
    return _TUPLE_RANKS[key]


def tuple_bound(model: OnePointModel, k: int, seed: int = 0, p: int = NORMALIZE_PRIMES[0]) -> int:
    """An upper bound on the invariants of ``k`` points seen in view 1, at a random point.

    The dimension of the measurements of ``k`` points (the rank of their
    Jacobian over coordinates and unknowns) minus the orbit dimension (over
    the unknowns alone).  0 means that no invariant of ``k`` points exists:
    the unknowns move every measurement independently.  A rank at a random
    point is a lower bound of the generic rank, so a wrong 0 needs an
    unlucky point; the search only uses it to skip work.
    """
    full, orbit = _tuple_ranks(model, k, seed, p)
    return full - orbit


def measurements_independent(model: OnePointModel, k: int, seed: int = 0) -> bool:
    """Whether the measurements of ``k`` points in view 1 are algebraically independent.

    True when their Jacobian over coordinates and unknowns has full row rank
    at a random point (a rank at a point is a lower bound of the generic
    rank, so True is certain): then no polynomial vanishes on them, and every
    monomial in them is independent of the others.
    """
    count = len(model.scenario.views[0].measurements)
    return _tuple_ranks(model, k, seed, NORMALIZE_PRIMES[0])[0] == k * count


def choose_section(
    model: OnePointModel, k: int, seed: int = 0, p: int = NORMALIZE_PRIMES[0]
) -> tuple[CrossSection | None, str]:
    r"""A cross-section for ``k``-point tuples of view 1, or ``None`` and why not.

    Measurement coordinates are fixed greedily, slot by slot, each one when
    it raises the rank of the fixed rows of :math:`\partial h/\partial u` and
    its slot's fixed measurements stay solvable, linearly, for as many of
    the slot's coordinates.  Every slot but the last must take part, so that
    the last slot's free coordinates are invariants of all ``k`` points.
    """
    meas = _measurements_of(model)
    rng = np.random.default_rng((seed + 104729 * k) % 2**63)
    ju, jp = _jacobians(meas, k, rng, p)
    r = _rank(ju, p)
    chosen: list[tuple[int, int]] = []
    solved: list[tuple[int, ...]] = []
    rows: list[np.ndarray] = []
    for s in range(k):
        mine: list[int] = []
        coords: tuple[int, ...] = ()
        for j in range(meas.count):
            if len(rows) == r:
                break
            row = ju[s * meas.count + j]
            if _rank([*rows, row], p) == len(rows):
                continue
            found = _solvable(meas, jp[s], [*mine, j], p)
            if found is None:
                continue
            mine.append(j)
            coords = found
            rows.append(row)
            chosen.append((s, j))
        solved.append(coords)
        if s < k - 1 and not mine:
            # The orbit is cut before the last point: the last point's free coordinates are
            # invariants of fewer than k points (found with fewer points per invariant).
            return None, ""
    if len(rows) < r:
        return None, (
            "the measurements are not linear-fractional in the catalog coordinates solved for, "
            "so no cross-section by fixed measurements is reached"
        )
    last = [(k - 1, j) for j in range(meas.count) if (k - 1, j) not in chosen]
    if not last:
        return None, ""
    for frame in _frames(meas.count, k, rng):
        targets = tuple(frame[s] if any(t == s for t, _ in chosen) else () for s in range(k))
        if any(
            t and t[-1] == 0 and not meas.shared_denominator([j for u, j in chosen if u == s])
            for s, t in enumerate(targets)
        ):
            continue
        section = CrossSection(k, tuple(chosen), targets, tuple(solved), tuple(last), r)
        try:
            pts, u0, _, _ = _samples(
                meas, section, _TRIAL_SAMPLES, p, np.random.default_rng(seed + len(frame))
            )
        except EvaluationError:
            continue
        if all(_transversal(meas, section, pts[t], u0[t], p) for t in range(2)):
            return section, ""
    return None, "no constants of the cross-section gave solvable normalizations"


def _conditions(section: CrossSection, s: int):
    """Slot ``s``'s conditions as pairs ``(i, c_i, pi, c_pi)``: ``c_pi X_i - c_i X_pi = 0``.

    ``X_j`` is measurement ``j``'s numerator and ``X_0`` (written ``None``)
    the denominator; ``m_j = t_j/t_0`` when ``t_0 != 0`` (with each
    measurement's own denominator), else the ratios of the numerators to the
    pivot's (and the shared denominator) are fixed.
    """
    js = [j for t, j in section.fixed if t == s]
    t = section.targets[s]
    if t[-1] != 0:
        return [(j, t[j], None, t[-1]) for j in js]
    pivot = next(j for j in js if t[j] != 0)
    return [(None, 0, pivot, t[pivot])] + [(j, t[j], pivot, t[pivot]) for j in js if j != pivot]


def _condition_gradient(meas, cond, point, p) -> np.ndarray:
    """The gradient of ``c_pi X_i - c_i X_pi`` of :func:`_conditions` at one point."""
    i, ci, pi, cpi = cond
    if pi is None:
        _, _, dn, dd = meas.part_gradients(i, point, p)
        return (cpi * dn - ci * dd) % p
    _, _, dn_p, dd_p = meas.part_gradients(pi, point, p)
    dx_i = dd_p if i is None else meas.part_gradients(i, point, p)[2]
    return (cpi * dx_i - ci * dn_p) % p


def _transversal(meas, section, pts, u0, p) -> bool:
    """Whether the conditions move with all ``r`` orbit directions at a normalized sample."""
    rows = [
        _condition_gradient(meas, cond, np.concatenate([pts[s], u0]), p)[meas.n :]
        for s in range(section.k)
        if section.targets[s]
        for cond in _conditions(section, s)
    ]
    return _rank(rows, p) == section.orbit


def _solvable(meas: _Measurements, block, js: list[int], p: int) -> tuple[int, ...] | None:
    """Coordinates of a slot, as many as ``js``, in which those measurements are affine and solvable."""
    for coords in itertools.combinations(range(meas.n), len(js)):
        if not all(meas.affine_in(j, coords) for j in js):
            continue
        minor = [[int(block[j][c]) for c in coords] for j in js]
        if _rank([np.array(r, dtype=np.int64) for r in minor], p) == len(js):
            return coords
    return None


# --------------------------------------------------------------------------- samples


def _solve_batch(a: np.ndarray, b: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray]:
    """Solve ``a[i] x = b[i]`` mod ``p`` for each sample ``i`` (small systems, Gaussian elimination)."""
    a, b = a.copy() % p, b.copy() % p
    count, q, _ = a.shape
    ok = np.ones(count, dtype=bool)
    rows = np.arange(count)
    for col in range(q):
        # Pivot: the first row at or below ``col`` with a non-zero entry.
        nonzero = a[:, col:, col] != 0
        has = nonzero.any(axis=1)
        ok &= has
        piv = col + np.argmax(nonzero, axis=1)
        a[rows, col], a[rows, piv] = a[rows, piv].copy(), a[rows, col].copy()
        b[rows, col], b[rows, piv] = b[rows, piv].copy(), b[rows, col].copy()
        inv = inverse_mod(np.where(has, a[:, col, col], 1), p)
        a[:, col] = a[:, col] * inv[:, None] % p
        b[:, col] = b[:, col] * inv % p
        for other in range(q):
            if other != col:
                f = a[:, other, col].copy()
                a[:, other] = (a[:, other] - f[:, None] * a[:, col]) % p
                b[:, other] = (b[:, other] - f * b[:, col]) % p
    return b, ok


def _condition_value(meas, cond, table, p) -> np.ndarray:
    """``c_pi X_i - c_i X_pi`` of :func:`_conditions` at each row of ``table``."""
    i, ci, pi, cpi = cond
    if pi is None:
        num, den = meas.parts(i, table, p)
        return (cpi * num - ci * den) % p
    num_p, den_p = meas.parts(pi, table, p)
    x_i = den_p if i is None else meas.parts(i, table, p)[0]
    return (cpi * x_i - ci * num_p) % p


def _samples(meas: _Measurements, section: CrossSection, count: int, p: int, rng):
    """``count`` samples: points, ``u_0``, measurements ``m = h(p, u_1)`` (count x kM), values.

    Each sample's points are put on the cross-section at a random ``u_0``
    (one linear solve per slot), the normalized coordinates read there, and
    the same points measured at a fresh ``u_1``.
    """
    n, a, M, k = meas.n, meas.a, meas.count, section.k
    out_p, out_u, out_m, out_g, have = [], [], [], [], 0
    for _ in range(6):
        size = count - have + (count - have) // 4 + 8
        u0 = rng.integers(1, _SAMPLE_RANGE, size=(size, a), dtype=np.int64)
        u1 = rng.integers(1, _SAMPLE_RANGE, size=(size, a), dtype=np.int64)
        pts = rng.integers(1, _SAMPLE_RANGE, size=(size, k, n), dtype=np.int64)
        ok = np.ones(size, dtype=bool)
        for s in range(k):
            coords = section.solved[s]
            if not section.targets[s]:
                continue
            conds = _conditions(section, s)
            q = len(conds)
            mat = np.zeros((size, q, q), dtype=np.int64)
            rhs = np.zeros((size, q), dtype=np.int64)
            base = pts[:, s].copy()
            base[:, list(coords)] = 0
            tables = [meas.table(np.concatenate([base, u0], axis=1), p)]
            for c in coords:
                unit = base.copy()
                unit[:, c] = 1
                tables.append(meas.table(np.concatenate([unit, u0], axis=1), p))
            for row, cond in enumerate(conds):
                # The condition is affine in the solved coordinates: its value at 0 and at e_i.
                vals = [_condition_value(meas, cond, t, p) for t in tables]
                rhs[:, row] = (-vals[0]) % p
                for i in range(q):
                    mat[:, row, i] = (vals[i + 1] - vals[0]) % p
            x, good = _solve_batch(mat, rhs, p)
            ok &= good
            pts[:, s, list(coords)] = x
        values, meas1 = [], []
        for s in range(k):
            at0 = meas.table(np.concatenate([pts[:, s] % p, u0], axis=1), p)
            at1 = meas.table(np.concatenate([pts[:, s] % p, u1], axis=1), p)
            for j in range(M):
                num0, den0 = meas.parts(j, at0, p)
                num1, den1 = meas.parts(j, at1, p)
                ok &= den1 != 0
                if (s, j) in section.normalized:
                    ok &= den0 != 0
                meas1.append(num1 * inverse_mod(np.where(den1 != 0, den1, 1), p) % p)
                if (s, j) in section.normalized:
                    values.append(num0 * inverse_mod(np.where(den0 != 0, den0, 1), p) % p)
                elif (
                    s == k - 1 and (s, j) not in section.fixed
                ):  # pragma: no cover - by construction
                    raise EvaluationError("a free coordinate outside the normalized ones")
        keep = np.flatnonzero(ok)
        out_p.append(pts[keep] % p)
        out_u.append(u0[keep])
        out_m.append(np.stack(meas1, axis=1)[keep])
        out_g.append(np.stack(values, axis=1)[keep])
        have += keep.size
        if have >= count:
            return tuple(np.concatenate(x)[:count] for x in (out_p, out_u, out_m, out_g))
    raise EvaluationError(
        "the normalization kept failing (singular systems or vanishing denominators)"
    )


# --------------------------------------------------------------------------- weights


def scalings(meas: _Measurements, k: int, seed: int = 0, p: int = NORMALIZE_PRIMES[0]):
    r"""Scalings of the measurements that the unknowns' orbits contain, as weight rows.

    The field :math:`E_j = \sum_s m_{j,s}\,\partial/\partial m_{j,s}` (measurement
    ``j`` of every point scaled at once, as a focal length or a homography's
    first row scales it) is tangent to the orbits when it lies in the span
    of the columns of :math:`\partial h/\partial u`; tested by an exact rank
    at a random point (a lower bound of the generic rank: a tangent field is
    never missed, and a wrong "tangent" needs an unlucky point).  Returns
    one row of weights over the ``M`` measurements per tangent scaling:
    ``e_j`` for each tangent :math:`E_j`, else ``(1, ..., 1)`` when only their
    sum (all measurements scaled together) is tangent; none when neither.
    """
    rng = np.random.default_rng((seed + 6007 * k) % 2**63)
    for _ in range(8):
        u = rng.integers(1, _SAMPLE_RANGE, size=meas.a, dtype=np.int64)
        ju, value = [], []
        for _s in range(k):
            x = np.concatenate([rng.integers(1, _SAMPLE_RANGE, size=meas.n, dtype=np.int64), u])
            for j in range(meas.count):
                num, den, dn, dd = meas.part_gradients(j, x, p)
                if den == 0:
                    break
                inv = pow(den, -1, p)
                value.append(num * inv % p)
                ju.append(((dn * den - num * dd) % p * inv % p * inv % p)[meas.n :])
            else:
                continue
            break
        else:
            break
    else:
        raise EvaluationError("the measurements' denominators kept vanishing at random points")
    rank = _rank(ju, p)

    def tangent(js) -> bool:
        field = [value[r] if r % meas.count in js else 0 for r in range(len(ju))]
        rows = [np.append(row, f) for row, f in zip(ju, field, strict=True)]
        return _rank(rows, p) == rank

    own = [j for j in range(meas.count) if tangent({j})]
    if own:
        return tuple(tuple(int(i == j) for i in range(meas.count)) for j in own)
    if tangent(set(range(meas.count))):
        return ((1,) * meas.count,)
    return ()


def weight_classes(exps, M: int, scaled) -> list[list[tuple[int, ...]]]:
    r"""Monomials grouped by their weights under the tangent scalings, largest group first.

    If :math:`C/E` is invariant and the orbits contain the scaling
    :math:`m \mapsto t^w m`, then :math:`C(t^w m) E(m) = E(t^w m) C(m)` for every
    :math:`t`, so each weight component satisfies :math:`C_\lambda E = C E_\lambda`:
    :math:`C_\lambda / E_\lambda` is the same invariant for any weight :math:`\lambda`
    with :math:`E_\lambda \ne 0`.  A form within a degree bound therefore exists
    in one weight class of its monomials, and each class is a far smaller
    linear system (the multi-homogeneous ansatz).
    """
    if not scaled:
        return [list(exps)]
    classes: dict[tuple[int, ...], list] = {}
    for e in exps:
        key = tuple(sum(w[i % M] * x for i, x in enumerate(e)) for w in scaled)
        classes.setdefault(key, []).append(e)
    # Largest first: for the projective groups the invariants sit in the balanced weights, the
    # largest classes (every class of a bound is tried before the next bound, whatever the order).
    return sorted(classes.values(), key=len, reverse=True)


# --------------------------------------------------------------------------- interpolation


@functools.lru_cache(maxsize=4096)
def monomial_count(k: int, M: int, per_point: int, total: int) -> int:
    """Number of monomials over ``k`` points of ``M`` measurements, degree <= per_point each, <= total."""
    one = [math.comb(i + M - 1, M - 1) for i in range(per_point + 1)]
    poly = [1]
    for _ in range(k):
        new = [0] * (len(poly) + per_point)
        for i, c in enumerate(poly):
            for t, w in enumerate(one):
                new[i + t] += c * w
        poly = new
    return sum(poly[: total + 1])


def degree_schedule(k: int, M: int, max_degree: int, max_unknowns: int) -> list[tuple[int, int]]:
    """``(per point, total)`` bounds by increasing number of monomials, up to ``max_unknowns``.

    Each pair is a distinct set of monomials (per point <= total <= ``k``
    times per point); the first pair too large for ``max_unknowns``
    (``2 n`` unknowns for ``n`` monomials) ends the list, so that the caller
    can say which limit stopped it.
    """
    pairs, t = [], 1
    while t <= max_degree:
        sizes = [(e, t) for e in range(-(-t // k), t + 1)]
        if 2 * monomial_count(k, M, *sizes[0]) > max_unknowns:
            pairs.append(sizes[0])
            break
        pairs += sizes
        t += 1
    return sorted(pairs, key=lambda et: (monomial_count(k, M, *et), et[1], et[0]))


class _SamplePool:
    """Normalized samples per prime, drawn once and shared by every system of the widening.

    A system of ``n`` monomials takes the first ``2 n + 24`` samples; the pool
    grows (fresh draws) when a larger one asks.  Samples are independent of
    the monomials, so sharing them across degree bounds and weight classes
    changes nothing but the cost (drawing was most of it once the systems
    were split by weight).
    """

    def __init__(self, meas: _Measurements, section: CrossSection, seed: int):
        self.meas, self.section, self.seed = meas, section, seed
        self.drawn: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def take(self, p: int, count: int) -> tuple[np.ndarray, np.ndarray]:
        m, g = self.drawn.get(p, (None, None))
        have = 0 if m is None else m.shape[0]
        if have < count:
            more = max(count - have, have)  # at least double, so that few draws are needed
            rng = np.random.default_rng((self.seed + 31 * have + p) % 2**63)
            _, _, m2, g2 = _samples(self.meas, self.section, more, p, rng)
            m = m2 if m is None else np.concatenate([m, m2])
            g = g2 if g is None else np.concatenate([g, g2])
            self.drawn[p] = (m, g)
        return m[:count], g[:count]


def _system(pool: _SamplePool, exps, p, independent):
    """Sampled measurement monomials (the independent ones) and normalized values, mod ``p``.

    With ``independent`` measurements (the tuple's measurement map has full
    rank) every monomial is independent and the pivot search is skipped.
    The first ``n`` samples' monomial matrix :math:`W_1` is inverted once
    (flint) for :func:`_form_mod`'s elimination.
    """
    n = len(exps)
    m, g = pool.take(p, 2 * n + _EXTRA_SAMPLES)
    w = monomial_values(m, np.array(exps, dtype=np.int64), p)
    if independent:
        normal = tuple(range(n))
    else:
        normal = tuple(pivot_columns_mod(w[: n + _EXTRA_SAMPLES], p))
        w = w[:, list(normal)]
    n = w.shape[1]
    try:
        w1inv = nmod_matrix(w[:n], p).inv()
    except ZeroDivisionError:
        return normal, w, g, None
    w1, w2 = nmod_matrix(w[:n], p), nmod_matrix(w[n:], p)
    return normal, w, g, (w1inv, w2 * w1inv, w1, w2)


def _diagonal(values: np.ndarray, p: int):
    """The diagonal matrix of ``values`` as an ``nmod_mat`` (n entries set, not n**2 converted)."""
    out = flint.nmod_mat(len(values), len(values), p)
    for i, v in enumerate(values.tolist()):
        out[i, i] = v
    return out


def _form_mod(system, index, p):
    r"""The first (canonical) null vector of :math:`C(m) - g\,E(m)`, mod ``p``; or None.

    The samples' equations are :math:`W C = G W E` (:math:`G` the diagonal
    of the values).  With :math:`W_1` (the first ``n`` rows) invertible,
    :math:`C = W_1^{-1} G_1 W_1 E`, and :math:`E` is the null space of
    :math:`W_2 W_1^{-1} G_1 W_1 - G_2 W_2`: ``n`` columns rather than ``2n``.
    The vector is normalized by the reduced echelon form of the :math:`E` part.
    """
    _, w, g, fast = system
    n = w.shape[1]
    values = g[:, index : index + 1]
    if fast is None:
        rows = np.concatenate([w, (-w * values) % p], axis=1)
        null = nullspace_mod(rows, p)
        usable = [row for row in null if row[n:].any() and row[:n].any()]
        return usable[0] if usable else None
    w1inv, k, w1, w2 = fast
    # G W as diagonal products in flint: converting each scaled copy cost more than the algebra.
    gw1 = _diagonal(values[:n, 0], p) * w1
    reduced = k * gw1 - _diagonal(values[n:, 0], p) * w2
    basis, nullity = reduced.nullspace()
    if nullity == 0:
        return None
    vectors = np.array(
        [[int(basis[r, c]) for r in range(n)] for c in range(nullity)], dtype=np.int64
    )
    for e in rref_mod(vectors, p)[0]:
        c = w1inv * (gw1 * nmod_matrix(e[:, None], p))
        cv = np.array([int(c[r, 0]) for r in range(n)], dtype=np.int64)
        if cv.any():
            return np.concatenate([cv, e])
    return None


def normalized_forms(
    model: OnePointModel,
    section: CrossSection,
    *,
    max_degree: int,
    max_unknowns: int,
    deadline: float,
    seed: int = 0,
    progress=None,
) -> tuple[list[NormalizedForm], str, tuple[int, int], int]:
    """Measured forms of the normalized coordinates of ``section``, by widening degree bounds.

    Returns the forms found, the limit that stopped the widening (empty when
    every coordinate got a form), the last ``(per point, total)`` bound tried
    and the largest number of unknowns set up.  ``deadline`` is a
    :func:`time.process_time` value checked before each bound.
    """
    meas = _measurements_of(model)
    M, k = meas.count, section.k
    independent = _measurement_rank(meas, k, seed) == k * M
    scaled = scalings(meas, k, seed)
    pool = _SamplePool(meas, section, seed)
    todo = list(range(len(section.normalized)))
    found: list[NormalizedForm] = []
    tried: set[tuple] = set()  # classes already tried: a wider bound often repeats them
    last, biggest, limit = (0, 0), 0, ""
    for per_point, total in degree_schedule(k, M, max_degree, max_unknowns):
        if not todo:
            break
        n = monomial_count(k, M, per_point, total)
        if 2 * n > max_unknowns:
            limit = (
                f"the next bound needs {2 * n} unknowns, more than --max-unknowns {max_unknowns}"
            )
            break
        if time.process_time() > deadline:
            limit = "the time budget --search-seconds ran out"
            break
        if progress is not None:
            progress(f"normalizing {k}-point tuples, degree {per_point} per point, {total} in all")
        last = (per_point, total)
        for exps in weight_classes(monomial_exponents(k, M, per_point, total), M, scaled):
            if not todo:
                break
            if len(exps) < 2 or tuple(exps) in tried:
                continue  # one monomial has no non-constant ratio; a failed class fails again
            tried.add(tuple(exps))
            biggest = max(biggest, 2 * len(exps))
            systems: dict[int, tuple] = {}

            def system(p, exps=exps, systems=systems):
                if p not in systems:
                    systems[p] = _system(pool, exps, p, independent)
                return systems[p]

            for index in list(todo):
                form = _lifted_form(system, index)
                if form is not None:
                    normal, num, den = form
                    found.append(
                        NormalizedForm(
                            section.normalized[index],
                            tuple(exps[c] for c in normal),
                            tuple(num),
                            tuple(den),
                            (per_point, total),
                        )
                    )
                    todo.remove(index)
    else:
        if todo:
            limit = f"no form within --max-degree {max_degree}"
    return found, limit, last, biggest


def _lifted_form(system, index):
    """A form modulo primes, lifted to the rationals (more primes while the lift fails).

    One prime suffices when every coefficient comes back as a fraction of
    integers below :data:`_SMALL` (far inside the reconstruction bound, so a
    chance residue is very unlikely to look like that); the proof that
    follows is exact either way.
    """
    images, normal = [], None
    for t, p in enumerate(NORMALIZE_PRIMES):
        this = system(p)[0]
        vector = _form_mod(system(p), index, p)
        if vector is None or (normal is not None and this != normal):
            return None
        normal = this
        images.append(vector[None, :])
        lifted = lift_rationals(images, NORMALIZE_PRIMES[: t + 1])
        if lifted is None:
            continue
        if t == 0 and any(max(abs(c.numerator), c.denominator) > _SMALL for c in lifted[0]):
            continue
        half = len(normal)
        return normal, lifted[0][:half], lifted[0][half:]
    return None
