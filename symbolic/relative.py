r"""Propose invariants as monomials in relative invariants of the measurements.

The idea.  For one view, the unknowns move the measurements :math:`m` of a
tuple of :math:`k` points along *orbits*, whose tangent directions at
:math:`m = h(p, u)` are the columns of :math:`\partial h/\partial u`.  A
polynomial :math:`P(m)` is a *relative invariant* when its derivative along
every orbit direction :math:`v` is proportional to itself,
:math:`dP(v) = \mu_P(v)\,P(m)`; its *cofactor* :math:`\mu_P` is linear in
:math:`v`.  Cofactors add under products, so a monomial
:math:`\prod_j P_j^{e_j}` whose cofactors cancel, :math:`\sum_j e_j \mu_{P_j}
= 0`, is killed by every orbit direction: an (absolute) invariant, e.g. the
cross-ratio as a ratio of products of differences, or the conic-pair
invariants as ratios of :math:`\det Q_i` and :math:`\operatorname{tr}(\operatorname{adj}(Q_i) Q_j)`.
Three steps find them, each linear modulo a prime:

1. *Seeds from degeneracy loci.*  Where the orbits of a ``j``-point tuple are
   open in its measurement space, the locus where the orbit dimension drops
   is a union of orbits: a hypersurface of relative invariants (colinear
   triples of image points, degenerate conics).  Its points are found on
   random lines of the catalog: the determinant of a random projection of
   :math:`\partial h/\partial u` (denominators cleared) restricted to the
   line is a univariate polynomial (interpolated), whose roots common to
   two projections are checked by an exact rank; the measurements there,
   at several values of the unknowns, are points of the locus, and its
   equation is the null space of their monomial values (by increasing
   degree), factored over the rationals.
2. *Seeds by weights.*  For a rational weight vector :math:`w` over seeds
   with independent cofactors, the polynomials :math:`P` of cofactor
   :math:`\sum_b w_b \mu_{P_b}` are the null space of the *linear*
   conditions :math:`dP(v) - \mu_w(v) P(m) = 0` over sampled orbit
   directions (the ansatz has degree :math:`\sum_b w_b \deg P_b` per point,
   smallest first); a solution outside the products of known seeds is a
   new seed (:math:`\operatorname{tr}(\operatorname{adj}(Q_1) Q_2)` of
   weight :math:`(2/3, 1/3)` over the two determinants, the mixed
   coefficient of :math:`\det(s Q_1 + t Q_2 + u Q_3)` of weight
   :math:`(1/3, 1/3, 1/3)`).
3. *Relations.*  The integer null space of the seeds' cofactors, sampled,
   gives the exponent vectors of the invariant monomials; those involving
   every point of the tuple, beyond the relations of smaller tuples, are
   proposed.

What is not covered.  One view (the search's other proposers cover several);
a model whose orbits are nowhere open in the measurements of any tuple gives
no degeneracy seed, and the weight ansatz assumes the degree of a relative
invariant is linear in its weight, as for measurements that are a
dehomogenized linear representation (points, conics): elsewhere it may
find nothing.  Everything here only *proposes*: the caller proves each
invariant exactly in the view and keeps it by the exact Jacobian rank.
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
import sympy

from .model import OnePointModel
from .modular import (
    evaluate_terms,
    inverse_mod,
    lift_rationals,
    matmul_mod,
    monomial_exponents,
    monomial_values,
    nmod_matrix,
    nullspace_mod,
    pivot_columns_mod,
)
from .normalize import _derivative, _measurements_of, degree_schedule, monomial_count
from .rank import EvaluationError
from .scenario import measurement_symbol

__all__ = [
    "RelativeInvariant",
    "RelativeProposal",
    "further_relative_proposals",
    "relative_proposals",
]

#: Primes of the relative-invariant search (below 2**31); more when one does not lift.
RELATIVE_PRIMES = (2147483629, 2147483587, 2147483579)
#: Extra rows beyond the number of unknowns of each null space.
_EXTRA = 24
#: Range of the random integers used as coordinates and unknowns.
_SAMPLE_RANGE = 2**20
#: Values of the unknowns at which each point of a degeneracy locus is measured.
_PUSHES = 4
#: Largest denominator of a weight tried.
_WEIGHT_DENOMINATOR = 3
#: Largest weight (per seed) tried.
_WEIGHT_TOP = 2
#: Largest degree of a degeneracy locus' equation in all.
_LOCUS_DEGREE = 12
#: A weight's whole ansatz is enumerated (to count its Euler class) up to this many times
#: ``max_unknowns`` monomials.
_ENUMERATED = 40


@dataclass(frozen=True)
class RelativeInvariant:
    """A relative invariant of a ``k``-point tuple: a polynomial in its measurements.

    ``exponents`` are rows over the ``k * M`` measurements (point-major) and
    ``coefficients`` the exact ones; ``origin`` says how it was found
    (``"degeneracy of 1-point tuples"``, ``"weight 2/3, 1/3"``).
    """

    k: int
    exponents: tuple[tuple[int, ...], ...]
    coefficients: tuple[Fraction, ...]
    origin: str

    def slots(self) -> frozenset[int]:
        """The slots (0-based) whose measurements it involves."""
        return self._slots

    def degrees(self) -> tuple[int, ...]:
        """Its degree in each slot's measurements."""
        return self._degrees

    # Computed once per polynomial (the relations and their degrees ask for them often).
    @cached_property
    def _slots(self) -> frozenset[int]:
        M = len(self.exponents[0]) // self.k
        return frozenset(
            s for row in self.exponents for s in range(self.k) if any(row[s * M : (s + 1) * M])
        )

    @cached_property
    def _degrees(self) -> tuple[int, ...]:
        M = len(self.exponents[0]) // self.k
        return tuple(
            max(sum(row[s * M : (s + 1) * M]) for row in self.exponents) for s in range(self.k)
        )

    def on(self, slots: tuple[int, ...], k: int) -> "RelativeInvariant":
        """The same polynomial with its slot ``t`` put on slot ``slots[t]`` of a ``k``-tuple."""
        M = len(self.exponents[0]) // self.k
        rows = []
        for row in self.exponents:
            new = [0] * (k * M)
            for t, s in enumerate(slots):
                new[s * M : (s + 1) * M] = row[t * M : (t + 1) * M]
            rows.append(tuple(new))
        return RelativeInvariant(k, tuple(rows), self.coefficients, self.origin)

    def key(self) -> tuple:
        """A key equal for proportional polynomials (made monic in the sorted terms)."""
        return self._key

    @cached_property
    def _key(self) -> tuple:
        terms = sorted(zip(self.exponents, self.coefficients, strict=True))
        lead = terms[0][1]
        return tuple((e, c / lead) for e, c in terms)

    def to_sympy(self) -> sympy.Expr:
        """The polynomial in the slot measurements ``m{j}#{s}`` (built once)."""
        return self._sympy

    @cached_property
    def _sympy(self) -> sympy.Expr:
        M = len(self.exponents[0]) // self.k
        syms = [measurement_symbol(j + 1, s) for s in range(self.k) for j in range(M)]
        return sympy.Add(
            *(
                sympy.Rational(c.numerator, c.denominator)
                * sympy.Mul(*(x**e for x, e in zip(syms, row, strict=True) if e))
                for row, c in zip(self.exponents, self.coefficients, strict=True)
            )
        )


@dataclass(frozen=True)
class RelativeProposal:
    """What :func:`relative_proposals` found for ``k``-point tuples.

    ``forms`` are the measured forms proposed (products of powers of seeds,
    sympy expressions in the slot measurements ``m{j}#{s}``); ``seeds`` every
    relative invariant known on the tuple (those of smaller tuples on its
    slots included); ``unknowns`` the largest linear system set up; ``note``
    why it stopped short (empty when it found as many invariants as
    ``bound``).
    """

    k: int
    forms: tuple[sympy.Expr, ...]
    seeds: tuple[RelativeInvariant, ...]
    unknowns: int
    note: str

    def degree(self) -> tuple[int, int]:
        """The largest degree of a seed in one point's measurements, and in all."""
        per_point = max((max(s.degrees()) for s in self.seeds), default=0)
        return per_point, max((sum(s.degrees()) for s in self.seeds), default=0)


# --------------------------------------------------------------------------- evaluation


class _Orbits:
    """Measurements of ``k``-point tuples and their orbit directions, mod a prime."""

    def __init__(self, model: OnePointModel):
        self.meas = _measurements_of(model)
        n, a = self.meas.n, self.meas.a
        self.dnum = [[_derivative(t, n + g) for g in range(a)] for t in self.meas.num]
        self.dden = [[_derivative(t, n + g) for g in range(a)] for t in self.meas.den]
        # Degree in the catalog coordinates of each measurement's numerator and denominator.
        self.cdeg = [
            max((sum(e[:n]) for e, _, _ in terms), default=0)
            for terms in (*self.meas.num, *self.meas.den)
        ]

    @property
    def M(self) -> int:
        return self.meas.count

    def row_degree(self, j: int) -> int:
        """Catalog degree of the cleared row ``E_j^2 dm_j/du`` (``dN E - N dE``)."""
        return self.cdeg[j] + self.cdeg[self.M + j]

    def at(self, pts: np.ndarray, u: np.ndarray, p: int, cleared: bool = False):
        """``m`` (S x kM), ``dm/du`` (S x kM x a) and the rows where every denominator is non-zero.

        ``pts`` is S x k x n.  With ``cleared`` the rows of the derivative are
        multiplied by the squared denominators (polynomials in the catalog).
        The ``k`` slots are evaluated together, as ``S * k`` rows (one pass
        over each term list), and every denominator is inverted in one batch.
        """
        meas, M, a = self.meas, self.M, self.meas.a
        size, k, n = pts.shape
        rows = np.concatenate([pts.reshape(size * k, n), np.repeat(u, k, axis=0)], axis=1)
        table = meas.table(rows, p)
        parts = [meas.parts(j, table, p) for j in range(M)]
        num = np.stack([q[0] for q in parts], axis=1)  # (S k) x M
        den = np.stack([q[1] for q in parts], axis=1)
        good = den != 0
        inv = inverse_mod(np.where(good, den, 1), p)
        scale = np.ones_like(den) if cleared else inv * inv % p
        jac = np.empty((size * k, M, a), dtype=np.int64)
        for j in range(M):
            for g in range(a):
                dn = evaluate_terms(self.dnum[j][g], table, p)
                dd = evaluate_terms(self.dden[j][g], table, p)
                jac[:, j, g] = (dn * den[:, j] - num[:, j] * dd) % p * scale[:, j] % p
        m = (num * inv % p).reshape(size, k * M)
        ok = good.reshape(size, k * M).all(axis=1)
        return m, jac.reshape(size, k * M, a), ok

    def samples(self, k: int, count: int, p: int, rng):
        """``count`` random tuples: measurements and orbit directions (no zero measurement)."""
        n, a = self.meas.n, self.meas.a
        for _ in range(6):
            size = count + count // 4 + 8
            pts = rng.integers(1, _SAMPLE_RANGE, size=(size, k, n), dtype=np.int64)
            u = rng.integers(1, _SAMPLE_RANGE, size=(size, a), dtype=np.int64)
            m, jac, ok = self.at(pts, u, p)
            ok &= (m != 0).all(axis=1)
            if ok.sum() >= count:
                keep = np.flatnonzero(ok)[:count]
                return m[keep], jac[keep]
        raise EvaluationError("the measurements' denominators kept vanishing at random points")


def _rank(matrix: np.ndarray, p: int) -> int:
    return len(pivot_columns_mod(matrix % p, p))


def _orbit_rank(orbits: _Orbits, k: int, p: int, rng) -> int:
    """The generic dimension of the orbits of ``k``-point tuples (rank at random tuples)."""
    _, jac = orbits.samples(k, 3, p, rng)
    return max(_rank(j, p) for j in jac)


def _euler_weights(orbits: _Orbits, k: int, seed: int) -> np.ndarray:
    r"""Integer weights ``w`` of the measurements whose Euler field lies along the orbits.

    The rows span the integer vectors ``w`` (one weight per measurement, the same in every
    slot) such that :math:`\sum_{s, j} w_j m_{j,s} \partial/\partial m_{j,s}` is in the span
    of the orbit directions at sampled ``k``-point tuples (the conics' diagonal scalings
    ``diag(t_1, t_2, 1)``: ``A`` of weight ``(-2, 0)``, ``D`` of ``(-1, 0)``, ...).  Such a
    field multiplies a relative invariant by its cofactor there, so a relative invariant of
    cofactor :math:`\sum_b w_b \mu_b` over weighted-homogeneous seeds is weighted-homogeneous
    of weight :math:`\sum_b w_b\,\mathrm{wt}(P_b)`: only its monomials of that weight are
    set up (a proposal filter; the caller proves what it proposes).  ``(0, M)`` when the
    samples admit none, or the two primes disagree.
    """
    M = orbits.M
    images = []
    for p in RELATIVE_PRIMES[:2]:
        rng = np.random.default_rng((seed + 5003 * k + p) % 2**63)
        m, jac = orbits.samples(k, max(4, M), p, rng)
        rows = []
        for sample in range(m.shape[0]):
            left = nullspace_mod(jac[sample].T.copy(), p)  # n with n @ jac = 0
            for n in left:
                # sum_j w_j sum_s n[s, j] m[s, j] = 0
                rows.append((n.reshape(k, M) * m[sample].reshape(k, M) % p).sum(axis=0) % p)
        null = nullspace_mod(np.array(rows, dtype=np.int64).reshape(-1, M), p)
        images.append(null)
    if images[0].shape != images[1].shape or images[0].shape[0] in (0, M):
        return np.zeros((0, M), dtype=np.int64)
    lifted = lift_rationals(images, RELATIVE_PRIMES[:2])
    if lifted is None:
        return np.zeros((0, M), dtype=np.int64)
    out = [[int(c * math.lcm(*(x.denominator for x in row))) for c in row] for row in lifted]
    return np.array(out, dtype=np.int64)


def _seed_weights(seeds, omega: np.ndarray, k: int) -> list[tuple[int, ...]] | None:
    """Each seed's weight under ``omega`` (None when some seed is not weighted-homogeneous)."""
    full = np.tile(omega, (1, k))  # r x kM
    out = []
    for s in seeds:
        w = {tuple(int(x) for x in full @ np.array(e, dtype=np.int64)) for e in s.exponents}
        if len(w) != 1:
            return None
        out.append(w.pop())
    return out


# --------------------------------------------------------------------------- polynomials mod p


def _residues(values, p: int) -> np.ndarray:
    """Fractions mod ``p``."""
    return np.array([c.numerator * pow(c.denominator, -1, p) % p for c in values], dtype=np.int64)


def _values(seed: RelativeInvariant, m: np.ndarray, p: int) -> np.ndarray:
    """A polynomial's value at each row of ``m``, mod ``p``."""
    exps = np.array(seed.exponents, dtype=np.int64)
    return matmul_mod(monomial_values(m, exps, p), _residues(seed.coefficients, p)[:, None], p)[
        :, 0
    ]


def _log_derivatives(exps: np.ndarray, m: np.ndarray, jac: np.ndarray, p: int) -> np.ndarray:
    """``sum_l e_l v_l / m_l`` for each sample, orbit direction and exponent row: S x a x W."""
    ratio = jac * inverse_mod(m, p)[:, :, None] % p  # S x kM x a
    size, _, a = ratio.shape
    flat = np.transpose(ratio, (0, 2, 1)).reshape(size * a, -1)
    return matmul_mod(flat, exps.T.copy() % p, p).reshape(size, a, -1)


def _cofactors(seeds, m, jac, p) -> np.ndarray:
    """The seeds' cofactors ``dP(v)/P`` at each sample and orbit direction: (S * a) x seeds."""
    cols = []
    for seed in seeds:
        exps = np.array(seed.exponents, dtype=np.int64)
        coeffs = _residues(seed.coefficients, p)
        mono = monomial_values(m, exps, p)  # S x W
        value = matmul_mod(mono, coeffs[:, None], p)[:, 0]
        if not value.all():
            raise EvaluationError("a seed vanished at a random sample")
        logd = _log_derivatives(exps, m, jac, p)  # S x a x W
        weighted = mono[:, None, :] * coeffs[None, None, :] % p
        deriv = (logd * weighted % p).sum(axis=2) % p  # S x a
        cols.append((deriv * inverse_mod(value, p)[:, None] % p).reshape(-1))
    return np.stack(cols, axis=1)


def _lifted(solve):
    """A canonical vector mod each prime lifted to the rationals (more primes while it fails).

    One prime suffices when every coefficient comes back as a fraction of integers
    below 2**8 (far inside the reconstruction bound).
    """
    images = []
    for t, p in enumerate(RELATIVE_PRIMES):
        vector = solve(p)
        if vector is None or (images and images[0].shape != vector.shape):
            return None
        images.append(vector[None, :])
        lifted = lift_rationals(images, RELATIVE_PRIMES[: t + 1])
        if lifted is None:
            continue
        if t > 0 or all(max(abs(c.numerator), c.denominator) <= 2**8 for c in lifted[0]):
            return lifted[0]
    return None


# --------------------------------------------------------------------------- degeneracy loci


def _det_batch(mats: np.ndarray, p: int) -> np.ndarray:
    """Determinants mod ``p`` of a batch of square matrices (Gaussian elimination).

    Division-free: eliminating below a pivot scales each lower row by the
    pivot, which multiplies the determinant by it; the scales are collected
    and divided out once at the end (one inversion per batch, not per column).
    """
    a = mats.copy() % p
    count, q, _ = a.shape
    det = np.ones(count, dtype=np.int64)
    scale = np.ones(count, dtype=np.int64)
    rows = np.arange(count)
    for col in range(q):
        nonzero = a[:, col:, col] != 0
        has = nonzero.any(axis=1)
        piv = col + np.argmax(nonzero, axis=1)
        swap = piv != col
        a[rows, col], a[rows, piv] = a[rows, piv].copy(), a[rows, col].copy()
        det = np.where(swap, (-det) % p, det)
        pivot = np.where(has, a[:, col, col], 0)
        det = det * pivot % p
        lift = np.where(has, pivot, 1)
        for other in range(col + 1, q):
            f = a[:, other, col]
            a[:, other] = (a[:, other] * lift[:, None] - f[:, None] * a[:, col]) % p
            scale = scale * lift % p
    return det * inverse_mod(scale, p) % p


def _interpolation_inverse(count: int, p: int):
    """The inverse of the Vandermonde matrix at ``t = 0, ..., count - 1``, mod ``p``."""
    rows = np.array([[pow(t, e, p) for e in range(count)] for t in range(count)], dtype=np.int64)
    inv = nmod_matrix(rows, p).inv()
    return np.array([[int(inv[r, c]) for c in range(count)] for r in range(count)], dtype=np.int64)


def _locus_points(orbits: _Orbits, j: int, r: int, known, needed: int, p: int, rng):
    """Measurements of ``j``-point tuples where the orbit dimension drops below ``r``.

    Returns an array (points x jM), possibly short of ``needed`` rows.  Points
    where a known seed vanishes (a locus already explained) are dropped.
    """
    n, a, M = orbits.meas.n, orbits.meas.a, orbits.M
    rows = j * M
    full = r == rows
    degrees = sorted((orbits.row_degree(i % M) for i in range(rows)), reverse=True)
    bound = sum(degrees[:r]) if full else r * degrees[0]
    count = bound + 1
    vinv = _interpolation_inverse(count, p)
    projections = []
    for _ in range(2):
        left = (
            np.eye(rows, dtype=np.int64)
            if full
            else rng.integers(0, p, size=(r, rows), dtype=np.int64)
        )
        right = rng.integers(0, p, size=(a, r), dtype=np.int64)
        projections.append((left, right))
    out: list[np.ndarray] = []
    have = 0
    for _ in range(12):
        lines = max(8, (needed - have) // _PUSHES + 4)
        base = rng.integers(1, _SAMPLE_RANGE, size=(lines, j * n), dtype=np.int64)
        step = rng.integers(1, _SAMPLE_RANGE, size=(lines, j * n), dtype=np.int64)
        u0 = rng.integers(1, _SAMPLE_RANGE, size=(lines, a), dtype=np.int64)
        ts = np.arange(count, dtype=np.int64)
        pts = (base[:, None, :] + ts[None, :, None] * step[:, None, :]) % p
        _, jac, _ = orbits.at(
            pts.reshape(lines * count, j, n), np.repeat(u0, count, axis=0), p, cleared=True
        )
        polys = []
        for left, right in projections:
            proj = _matmul_batch(left, jac, right, p, full)
            dets = _det_batch(proj, p).reshape(lines, count)
            polys.append(matmul_mod(dets, vinv.T.copy(), p))
        found_pts, found_u = [], []
        for line in range(lines):
            f = flint.nmod_poly(polys[0][line].tolist(), p)
            g = flint.nmod_poly(polys[1][line].tolist(), p)
            if f.is_zero() or g.is_zero():
                continue
            common = f.gcd(g)
            if common.degree() < 1:
                continue
            for root, _ in common.roots():
                t = int(root)
                found_pts.append((base[line] + t * step[line]) % p)
                found_u.append(u0[line])
        if found_pts:
            cand = np.array(found_pts, dtype=np.int64).reshape(-1, j, n)
            u_at = np.array(found_u, dtype=np.int64)
            m_at, jac, ok = orbits.at(cand, u_at, p)
            if known:
                # A relative invariant vanishes on whole orbits: a point where a known seed
                # vanishes lies on a locus already explained, and so do its pushes.
                ok &= np.stack([_values(s, m_at, p) for s in known], axis=1).all(axis=1)
            keep = [i for i in range(cand.shape[0]) if ok[i] and _rank(jac[i], p) < r]
            if keep:
                # Every kept point measured at _PUSHES values of the unknowns (its own first).
                pushed = np.repeat(cand[keep], _PUSHES, axis=0)
                us = rng.integers(1, _SAMPLE_RANGE, size=(len(keep), _PUSHES, a), dtype=np.int64)
                us[:, 0] = u_at[keep]
                m, _, good = orbits.at(pushed, us.reshape(-1, a), p)
                m = m[good]
                if known:
                    vals = np.stack([_values(s, m, p) for s in known], axis=1)
                    m = m[vals.all(axis=1)]
                if m.shape[0]:
                    out.append(m)
                    have += m.shape[0]
        if have >= needed or not out:
            # Enough points, or none on this batch of lines: no locus is met by random lines.
            break
    if not out:
        return np.zeros((0, j * M), dtype=np.int64)
    return np.concatenate(out)


def _matmul_batch(left, jac, right, p, full):
    """``left @ jac[i] @ right`` mod ``p`` for each matrix of the batch (``left`` is I if full)."""
    size, rows, a = jac.shape
    flat = jac.reshape(size * rows, a) % p
    times_right = matmul_mod(flat, right % p, p).reshape(size, rows, -1)
    if full:
        return times_right
    r = left.shape[0]
    moved = np.transpose(times_right, (1, 0, 2)).reshape(rows, -1)
    return np.transpose(matmul_mod(left % p, moved, p).reshape(r, size, -1), (1, 0, 2))


def _locus_seeds(orbits, j, known, max_unknowns, deadline, seed):
    """Irreducible relative invariants of ``j``-point tuples from their degeneracy locus.

    Returns the seeds and the largest interpolation set up (its number of monomials; -1
    when the next one needed more than ``max_unknowns``).
    """
    M = orbits.M
    r = _orbit_rank(orbits, j, RELATIVE_PRIMES[0], np.random.default_rng((seed + 7717 * j) % 2**63))
    if r == 0 or (r == orbits.meas.a and r < j * M):
        # Full column rank on more rows: dropping it is of codimension >= 2, not a hypersurface.
        return [], 0
    pools: dict[int, list] = {}

    def points(p, needed):
        rng, have = pools.setdefault(p, [np.random.default_rng((seed + 31 * j + p) % 2**63), None])
        count = 0 if have is None else have.shape[0]
        if count < needed and (have is None or count):
            more = _locus_points(orbits, j, r, known, needed - count, p, rng)
            have = more if have is None else np.concatenate([have, more])
            pools[p][1] = have
        return have

    biggest = 0
    # The schedule counts 2 unknowns per monomial (numerator and denominator): here one.
    for per_point, total in degree_schedule(j, M, _LOCUS_DEGREE, 2 * max_unknowns):
        size = monomial_count(j, M, per_point, total)
        if size > max_unknowns:
            return [], -1
        if time.process_time() > deadline:
            break
        biggest = max(biggest, size)
        exps = np.array(monomial_exponents(j, M, per_point, total), dtype=np.int64)

        def solve(p, exps=exps, size=size):
            pts = points(p, size + _EXTRA)
            if pts.shape[0] < size + _EXTRA:
                return None
            return nullspace_mod(monomial_values(pts, exps, p), p)

        null = solve(RELATIVE_PRIMES[0])
        if null is None or null.shape[0] > 1:
            # Too few points on the locus, or not one hypersurface of this degree.
            return [], biggest
        if null.shape[0] == 0:
            continue
        lifted = _lifted(
            lambda p, solve=solve: None if (v := solve(p)) is None or v.shape[0] != 1 else v[0]
        )
        if lifted is None:
            return [], biggest
        poly = RelativeInvariant(
            j,
            tuple(tuple(int(x) for x in e) for e, c in zip(exps, lifted, strict=True) if c),
            tuple(c for c in lifted if c),
            f"degeneracy of {j}-point tuples",
        )
        return _irreducible(poly), biggest
    return [], biggest


def _irreducible(poly: RelativeInvariant) -> list[RelativeInvariant]:
    """The non-constant irreducible factors of ``poly`` (flint), as relative invariants."""
    nvars = len(poly.exponents[0])
    ctx = flint.fmpq_mpoly_ctx.get(tuple(f"x{i}" for i in range(nvars)), "lex")
    f = ctx.from_dict(
        {
            e: flint.fmpq(c.numerator, c.denominator)
            for e, c in zip(poly.exponents, poly.coefficients, strict=True)
        }
    )
    _, factors = f.factor()
    out = []
    for g, _ in factors:
        if g.is_constant():
            continue
        terms = g.to_dict()
        out.append(
            RelativeInvariant(
                poly.k,
                tuple(tuple(int(x) for x in e) for e in terms),
                tuple(Fraction(int(c.p), int(c.q)) for c in terms.values()),
                poly.origin,
            )
        )
    return out


# --------------------------------------------------------------------------- weights


def _exponents_within(k: int, M: int, degrees: tuple[int, ...]) -> list[tuple[int, ...]]:
    """Exponents over ``k * M`` measurements of degree <= ``degrees[s]`` in slot ``s``.

    Ordered by total degree, then lexicographically with the larger exponents first.
    """
    return [tuple(int(x) for x in row) for row in _exponent_array(M, degrees)]


def _slot_exponents(M: int, d: int) -> np.ndarray:
    rows = monomial_exponents(1, M, d, d)
    return np.array(rows, dtype=np.int64).reshape(len(rows), M)


def _exponent_array(M: int, degrees: tuple[int, ...]) -> np.ndarray:
    """:func:`_exponents_within` as an array (the product of the slots', sorted by numpy)."""
    out = np.zeros((1, 0), dtype=np.int64)
    for d in degrees:
        slot = _slot_exponents(M, d)
        out = np.hstack([np.repeat(out, slot.shape[0], axis=0), np.tile(slot, (out.shape[0], 1))])
    if out.shape[1] == 0:
        return out
    # Sort keys, last one primary: the total degree, then each exponent descending in order.
    keys = [-out[:, j] for j in range(out.shape[1] - 1, -1, -1)] + [out.sum(axis=1)]
    return out[np.lexsort(keys)]


def _size_within(M: int, degrees: tuple[int, ...]) -> int:
    return math.prod(math.comb(d + M, M) for d in degrees)


def _ansatz(k: int, M: int, degrees: tuple[int, ...], omega: tuple) -> tuple:
    """The exponents within ``degrees`` and, per row of ``omega``, their weights (arrays)."""
    exps = _exponent_array(M, degrees)
    if not omega:
        return exps, np.zeros((exps.shape[0], 0), dtype=np.int64)
    return exps, exps @ np.tile(np.array(omega, dtype=np.int64), (1, k)).T


@functools.lru_cache(maxsize=256)
def _class_sizes(k: int, M: int, degrees: tuple[int, ...], omega: tuple) -> dict:
    """How many exponents within ``degrees`` have each Euler weight vector (kept: small).

    The weight of a product is the sum of the slots' weights, so the counts are the slots'
    weight histograms convolved (not the product enumerated).
    """
    counts: dict[tuple[int, ...], int] = {(0,) * len(omega): 1}
    w = np.array(omega, dtype=np.int64).reshape(len(omega), M)
    for d in degrees:
        slot = _slot_exponents(M, d) @ w.T
        keys, sizes = np.unique(slot, axis=0, return_counts=True)
        here = {tuple(int(x) for x in key): int(c) for key, c in zip(keys, sizes, strict=True)}
        grown: dict[tuple[int, ...], int] = {}
        for a, ca in counts.items():
            for b, cb in here.items():
                key = tuple(x + y for x, y in zip(a, b, strict=True))
                grown[key] = grown.get(key, 0) + ca * cb
        counts = grown
    return counts


def _target(w, basis, seed_wts) -> tuple[int, ...] | None:
    """The Euler weight of a relative invariant of weight ``w`` over the ``basis`` seeds."""
    total = [
        sum((wb * seed_wts[b][i] for wb, b in zip(w, basis, strict=True)), Fraction(0))
        for i in range(len(seed_wts[0]))
    ]
    if any(x.denominator != 1 for x in total):
        return None
    return tuple(int(x) for x in total)


def _weights(seeds, basis: list[int], k: int, M: int, max_unknowns: int, euler=None, skipped=None):
    """Weight vectors over the ``basis`` seeds and their degrees, smallest ansatz first.

    The degree of a relative invariant of weight ``w`` is taken as
    ``sum_b w_b deg(P_b)`` per slot; it must be a positive integer in every
    slot (an invariant of all ``k`` points).  With ``euler`` (the Euler
    weights and the seeds' weights, :func:`_euler_weights`) the size counts
    only the monomials of the weight the invariant must have; the weights whose whole
    ansatz has more than :data:`_ENUMERATED` times ``max_unknowns`` monomials are not
    enumerated, and appended to ``skipped``.
    """
    steps = sorted(
        {
            Fraction(i, q)
            for q in range(1, _WEIGHT_DENOMINATOR + 1)
            for i in range(_WEIGHT_TOP * q + 1)
        }
    )
    if len(steps) ** len(basis) > 200000:
        return []
    omega, seed_wts = euler if euler is not None else ((), None)
    skipped = [] if skipped is None else skipped
    degs = [seeds[b].degrees() for b in basis]
    out = []
    for w in itertools.product(steps, repeat=len(basis)):
        deg = [
            sum((wb * d[s] for wb, d in zip(w, degs, strict=True)), Fraction(0)) for s in range(k)
        ]
        if any(x.denominator != 1 or x < 1 for x in deg):
            continue
        degrees = tuple(int(x) for x in deg)
        target = _target(w, basis, seed_wts) if omega else ()
        if target is None:
            continue
        if omega:
            if _size_within(M, degrees) > _ENUMERATED * max_unknowns:
                skipped.append(w)  # not enumerated: beyond what a weight class brings down
                continue
            size = _class_sizes(k, M, degrees, omega).get(target, 0)
            if size == 0:
                continue
        else:
            size = _size_within(M, degrees)
        if size <= max_unknowns:
            out.append((size, degrees, w))
    return sorted(out, key=lambda t: (t[0], t[1], t[2]))


def _products(seeds, degrees, cof, target, p) -> list[tuple[int, ...]]:
    """Exponent vectors of products of ``seeds`` within ``degrees`` whose cofactor is ``target``."""
    k = len(degrees)
    degs = [s.degrees() for s in seeds]
    out = []

    def walk(i, used, vec, acc):
        if i == len(seeds):
            if np.array_equal(acc % p, target % p):
                out.append(tuple(vec))
            return
        e = 0
        while all(used[s] + e * degs[i][s] <= degrees[s] for s in range(k)):
            walk(
                i + 1,
                [used[s] + e * degs[i][s] for s in range(k)],
                [*vec, e],
                (acc + e * cof[:, i]) % p,
            )
            e += 1
            if not any(degs[i]):
                break

    walk(0, [0] * k, [], np.zeros(cof.shape[0], dtype=np.int64))
    return [v for v in out if any(v)]


def _poly_vector(poly: RelativeInvariant, exps, p) -> np.ndarray:
    index = {tuple(e): i for i, e in enumerate(exps)}
    vec = np.zeros(len(exps), dtype=np.int64)
    for e, c in zip(poly.exponents, poly.coefficients, strict=True):
        vec[index[e]] = c.numerator * pow(c.denominator, -1, p) % p
    return vec


def _product(seeds, vector) -> RelativeInvariant:
    """The expanded product of ``seeds`` to the powers ``vector`` (flint)."""
    k = seeds[0].k
    nvars = len(seeds[0].exponents[0])
    ctx = flint.fmpq_mpoly_ctx.get(tuple(f"x{i}" for i in range(nvars)), "lex")
    out = ctx.constant(1)
    for s, e in zip(seeds, vector, strict=True):
        if e:
            out *= _to_mpoly(s, ctx) ** e
    terms = out.to_dict()
    return RelativeInvariant(
        k,
        tuple(tuple(int(x) for x in e) for e in terms),
        tuple(Fraction(int(c.p), int(c.q)) for c in terms.values()),
        "product",
    )


def _to_mpoly(poly: RelativeInvariant, ctx):
    return ctx.from_dict(
        {
            e: flint.fmpq(c.numerator, c.denominator)
            for e, c in zip(poly.exponents, poly.coefficients, strict=True)
        }
    )


def _weight_seeds(orbits, k, seeds, w, basis, degrees, seed, euler=None) -> list[RelativeInvariant]:
    """New relative invariants of cofactor ``sum_b w_b mu_b`` within ``degrees`` (not products).

    With ``euler`` only the monomials of the invariant's Euler weight are set up.
    """
    M, a = orbits.M, orbits.meas.a
    omega, seed_wts = euler if euler is not None else ((), None)
    exps, weights = _ansatz(k, M, degrees, omega)
    if omega:
        exps = exps[(weights == np.array(_target(w, basis, seed_wts))).all(axis=1)]
    size = exps.shape[0]
    # The ansatz is already homogeneous for the Euler weights: along their fields every monomial
    # satisfies the condition, so each sample gives a - len(omega) independent rows at most.
    count = -(-(size + _EXTRA) // max(1, a - len(omega)))

    def solve(p):
        rng = np.random.default_rng((seed + 131 * size + p) % 2**63)
        m, jac = orbits.samples(k, count, p, rng)
        cof = _cofactors(seeds, m, jac, p)
        wmod = _residues(w, p)
        mu = matmul_mod(cof[:, basis], wmod[:, None], p)[:, 0].reshape(count, a)
        logd = _log_derivatives(exps, m, jac, p)  # S x a x W
        mono = monomial_values(m, exps, p)
        rows = (mono[:, None, :] * ((logd - mu[:, :, None]) % p) % p).reshape(count * a, size)
        return nullspace_mod(rows, p), cof, mu.reshape(-1)

    null, cof, target = solve(RELATIVE_PRIMES[0])
    if null.shape[0] == 0:
        return []
    p0 = RELATIVE_PRIMES[0]
    known = [_product(seeds, v) for v in _products(seeds, degrees, cof, target, p0)]
    known_rows = [_poly_vector(q, [tuple(e) for e in exps], p0) for q in known]
    if null.shape[0] <= len(known_rows):
        return []
    images = [null]
    lifted = None
    for t, p in enumerate(RELATIVE_PRIMES[1:], start=2):
        other = solve(p)[0]
        if other.shape != null.shape:
            return []
        images.append(other)
        lifted = lift_rationals(images, RELATIVE_PRIMES[:t])
        if lifted is not None:
            break
    if lifted is None:
        return []
    span = np.array(known_rows, dtype=np.int64).reshape(-1, size)
    new = []
    for vec in lifted:
        poly = RelativeInvariant(
            k,
            tuple(tuple(int(x) for x in e) for e, c in zip(exps, vec, strict=True) if c),
            tuple(c for c in vec if c),
            "weight " + ", ".join(str(x) for x in w),
        )
        row = _poly_vector(poly, [tuple(e) for e in exps], p0)
        grown = np.vstack([span, row[None, :]])
        if _rank(grown, p0) > _rank(span, p0) if span.shape[0] else row.any():
            span = grown
            new.append(poly)
    keys = {s.key() for s in seeds}
    out = []
    for poly in new:
        for f in _irreducible(poly):
            if f.key() not in keys and len(f.slots()) == k:
                keys.add(f.key())
                out.append(RelativeInvariant(k, f.exponents, f.coefficients, poly.origin))
    return out


# --------------------------------------------------------------------------- relations


def _relation_lattice(cof_images, primes) -> list[tuple[int, ...]] | None:
    """A reduced (LLL) basis of the integer vectors ``e`` with ``cof @ e = 0`` (saturated)."""
    nulls = [nullspace_mod(c, p) for c, p in zip(cof_images, primes, strict=True)]
    if any(n.shape != nulls[0].shape for n in nulls):
        return None
    n = cof_images[0].shape[1]
    if nulls[0].shape[0] == 0:
        return []
    lifted = lift_rationals(nulls, primes)
    if lifted is None:
        return None
    # The orthogonal complement over Q (integer rows), then its kernel over Z by a Hermite form.
    scale = [math.lcm(*(c.denominator for c in row)) for row in lifted]
    rows = flint.fmpz_mat([[int(c * s) for c in row] for row, s in zip(lifted, scale, strict=True)])
    comp, nullity = rows.nullspace()
    complement = [[int(comp[i, j]) for i in range(n)] for j in range(nullity)]
    rho = len(complement)
    if rho == 0:
        basis = [[int(i == j) for j in range(n)] for i in range(n)]
    else:
        aug = flint.fmpz_mat(
            [
                [complement[r][i] for r in range(rho)] + [int(i == j) for j in range(n)]
                for i in range(n)
            ]
        ).hnf()
        basis = [
            [int(aug[i, rho + j]) for j in range(n)]
            for i in range(n)
            if all(int(aug[i, c]) == 0 for c in range(rho))
        ]
    if not basis:
        return []
    reduced = flint.fmpz_mat(basis).lll()
    return [tuple(int(reduced[i, j]) for j in range(n)) for i in range(reduced.nrows())]


def _degree_of(vector, seeds) -> tuple[int, int]:
    tot = [sum(s.degrees()) for s in seeds]
    pos = sum(e * t for e, t in zip(vector, tot, strict=True) if e > 0)
    neg = sum(-e * t for e, t in zip(vector, tot, strict=True) if e < 0)
    return max(pos, neg), sum(1 for e in vector if e)


def _new_relations(lattice, seeds, k, cof, p) -> list[tuple[int, ...]]:
    """Relations involving every slot, independent of those of smaller tuples (lowest first).

    The relations of smaller tuples are those among the seeds of each ``k - 1`` of the slots
    (the null space of their cofactors); a relation is new when it raises the rank above them.
    """
    n = len(seeds)
    sub = [np.zeros((0, n), dtype=np.int64)]
    for slots in itertools.combinations(range(k), k - 1):
        cols = [i for i in range(n) if seeds[i].slots() <= set(slots)]
        if not cols:
            continue
        null = nullspace_mod(cof[:, cols], p)
        embedded = np.zeros((null.shape[0], n), dtype=np.int64)
        embedded[:, cols] = null
        sub.append(embedded)
    return _beyond(np.concatenate(sub), lattice, seeds, p)


def _beyond(span: np.ndarray, vectors, seeds, p) -> list[tuple[int, ...]]:
    """The ``vectors`` (lowest degree first) each raising the rank of ``span`` mod ``p``."""
    rank = _rank(span, p) if span.shape[0] else 0
    chosen = []
    for v in sorted(vectors, key=lambda v: _degree_of(v, seeds)):
        grown = np.vstack([span, np.array(v, dtype=np.int64)[None, :] % p])
        if _rank(grown, p) > rank:
            span, rank = grown, rank + 1
            chosen.append(v)
    return chosen


def _improve(chosen, lattice, seeds):
    """Lower the degree of each chosen relation by adding or subtracting lattice vectors."""
    out = []
    for v in chosen:
        best = tuple(v)
        improved = True
        while improved:
            improved = False
            for b in lattice:
                for sign in (1, -1):
                    w = tuple(x + sign * y for x, y in zip(best, b, strict=True))
                    if any(w) and _degree_of(w, seeds) < _degree_of(best, seeds):
                        best, improved = w, True
        out.append(best)
    return out


# --------------------------------------------------------------------------- the proposer


#: Seeds found per (scenario, points, seed, max_unknowns): those involving every point.
_SEEDS: dict = {}
_SIZES: dict = {}


def _known_on(scenario, k: int, seed: int, max_unknowns: int) -> list[RelativeInvariant]:
    """The seeds of smaller tuples put on the slots of a ``k``-tuple (each injective map)."""
    out, keys = [], set()
    for j in range(1, k):
        for s in _SEEDS.get((scenario, j, seed, max_unknowns), ()):
            for slots in itertools.permutations(range(k), j):
                moved = s.on(slots, k)
                if moved.key() not in keys:
                    keys.add(moved.key())
                    out.append(moved)
    return out


def _seeds_of(model, orbits, j, max_unknowns, deadline, seed) -> int:
    """Degeneracy seeds of ``j``-point tuples, computed once per scenario and kept.

    Returns the size of the interpolation that found them (-1: limited by ``max_unknowns``).
    """
    key = (model.scenario, j, seed, max_unknowns)
    if key not in _SEEDS:
        known = _known_on(model.scenario, j, seed, max_unknowns)
        found, size = _locus_seeds(orbits, j, known, max_unknowns, deadline, seed)
        _SEEDS[key] = tuple(f for f in found if len(f.slots()) == j)
        _SIZES[key] = size
    return _SIZES[key]


def relative_proposals(
    model: OnePointModel,
    k: int,
    bound: int,
    *,
    max_unknowns: int,
    deadline: float,
    seed: int = 0,
) -> RelativeProposal:
    """Invariants of ``k``-point tuples of view 1 as monomials in relative invariants.

    Seeds are computed for tuples of 1, ..., ``k`` points (degeneracy loci,
    kept per scenario), then weights are tried for ``k`` points while the
    relations among the seeds give fewer than ``bound`` independent
    invariants (the certified bound for ``k`` points), within
    ``max_unknowns`` per linear system and until ``deadline`` (a
    :func:`time.process_time` value).

    Examples
    --------
    >>> from viewinv.symbolic.model import build_model
    >>> from viewinv.symbolic.scenario import scenario_from_dict
    >>> line = scenario_from_dict({"coordinates": ["x"], "view": [{"unknowns": ["a", "b"],
    ...     "measurements": ["a*x + b"]}]}, "affine.toml")
    >>> found = relative_proposals(build_model(line), 3, 1, max_unknowns=4000, deadline=1e9)
    >>> [str(f) for f in found.forms]  # ratios of distances (dependent: the search keeps one)
    ['(m1#0 - m1#1)/(m1#1 - m1#2)', '(m1#0 - m1#2)/(m1#1 - m1#2)']
    """
    orbits = _Orbits(model)
    M = orbits.M
    sizes = [_seeds_of(model, orbits, j, max_unknowns, deadline, seed) for j in range(1, k + 1)]
    biggest = max(sizes)
    key = (model.scenario, k, seed, max_unknowns)
    seeds = _known_on(model.scenario, k, seed, max_unknowns) + list(_SEEDS[key])
    note = ""
    if not seeds and -1 in sizes:
        note = f"a degeneracy locus needs more than --max-unknowns {max_unknowns} unknowns"
        return RelativeProposal(k, (), (), biggest, note)
    tried: set = set()
    memo: dict = {}
    while True:
        if not seeds:
            return RelativeProposal(
                k, (), (), biggest, "no relative invariants (no degeneracy locus)"
            )
        lattice = _lattice(orbits, k, seeds, seed, memo)
        if lattice is None:
            return RelativeProposal(
                k, (), tuple(seeds), biggest, "the primes disagree on the relations"
            )
        if len(lattice) >= bound or time.process_time() > deadline:
            if len(lattice) < bound:
                note = "the time budget --search-seconds ran out"
            break
        cof = _lattice_cofactors(orbits, k, seeds, seed, RELATIVE_PRIMES[0], memo)
        basis = pivot_columns_mod(cof, RELATIVE_PRIMES[0])
        grown = False
        for size, degrees, w in _weights(seeds, basis, k, M, max_unknowns):
            if (degrees, w, len(seeds)) in tried:
                continue
            tried.add((degrees, w, len(seeds)))
            if time.process_time() > deadline:
                break
            biggest = max(biggest, size)
            new = _weight_seeds(orbits, k, seeds, w, basis, degrees, seed)
            if new:
                seeds += new
                _SEEDS[key] += tuple(new)
                grown = True
                break
        if not grown:
            note = note or f"no new relative invariant within --max-unknowns {max_unknowns}"
            break
    p0 = RELATIVE_PRIMES[0]
    cof = _lattice_cofactors(orbits, k, seeds, seed, p0, memo)
    chosen = _improve(_new_relations(lattice, seeds, k, cof, p0), lattice, seeds)
    return RelativeProposal(k, _monomials(seeds, chosen), tuple(seeds), biggest, note)


def _monomials(seeds, vectors) -> tuple[sympy.Expr, ...]:
    """The measured forms ``prod_b P_b**e_b`` of the exponent ``vectors`` over ``seeds``."""
    forms = []
    for vector in vectors:
        num = sympy.Mul(*(s.to_sympy() ** e for s, e in zip(seeds, vector, strict=True) if e > 0))
        den = sympy.Mul(*(s.to_sympy() ** -e for s, e in zip(seeds, vector, strict=True) if e < 0))
        forms.append(num / den)
    return tuple(forms)


def further_relative_proposals(
    model: OnePointModel,
    k: int,
    bound: int,
    *,
    max_unknowns: int,
    deadline: float,
    seed: int = 0,
    with_base: bool = False,
) -> RelativeProposal:
    r"""Invariants of ``k``-point tuples built on relative invariants beyond the search's seeds.

    The search (:func:`relative_proposals`) stops adding seeds once their
    relations reach ``bound``; a transcendence basis of monomials in them may
    miss invariants (three conics: ``tr(adj(Q_3) Q_2 adj(Q_1) Q_2)`` has the
    weight of the squared mixed coefficient of :math:`\det(s Q_1 + t Q_2 +
    u Q_3)` but is not a polynomial in the seeds).  Here the weights are tried
    again, each ansatz restricted to the Euler weight the invariant must have
    (:func:`_euler_weights`: 21**3 monomials become a few hundred for three
    conics), until one gives seeds that are not products of known ones; the
    relations involving them and every slot, beyond the lattice of the known
    seeds, lowest degree first, are the ``forms``.  Nothing is proven here.
    The seeds found are not added to the search's cache (a later search is
    not changed by this call).

    Parameters
    ----------
    model, k, bound, max_unknowns, deadline, seed
        As for :func:`relative_proposals` (``bound`` the certified bound for ``k`` points:
        the search's seeds are those it reached the bound with).
    with_base : bool
        Also return the forms :func:`relative_proposals` gives for ``k`` points, first (for a
        tuple size the search did not run: four conics reach their count with pairs, and the
        invariants of three conics are then not proven).

    Returns
    -------
    RelativeProposal
        ``forms`` the proposals built on the new seeds, ``seeds`` the known ones then the
        new ones, ``note`` why nothing was found (the limit that stopped it).
    """
    base = relative_proposals(
        model, k, bound, max_unknowns=max_unknowns, deadline=deadline, seed=seed
    )
    seeds = list(base.seeds)
    if not seeds:
        return RelativeProposal(k, (), (), base.unknowns, base.note or "no seeds")
    first = base.forms if with_base else ()
    orbits = _Orbits(model)
    M = orbits.M
    omega = _euler_weights(orbits, k, seed)
    seed_wts = _seed_weights(seeds, omega, k) if omega.shape[0] else None
    euler = (tuple(map(tuple, omega.tolist())), seed_wts) if seed_wts is not None else None
    memo: dict = {}
    p0 = RELATIVE_PRIMES[0]
    old = _lattice(orbits, k, seeds, seed, memo)
    if old is None:
        return RelativeProposal(k, first, tuple(seeds), base.unknowns, "the primes disagree")
    cof = _lattice_cofactors(orbits, k, seeds, seed, p0, memo)
    basis = pivot_columns_mod(cof, p0)
    biggest, new, skipped = base.unknowns, [], []
    for size, degrees, w in _weights(seeds, basis, k, M, max_unknowns, euler, skipped):
        if time.process_time() > deadline:
            break
        biggest = max(biggest, size)
        new = _weight_seeds(orbits, k, seeds, w, basis, degrees, seed, euler)
        if new:
            break
    if not new:
        note = f"no further relative invariant within {max_unknowns} unknowns per system"
        if skipped:
            note += f" ({len(skipped)} weight(s) of larger ansatz not tried)"
        return RelativeProposal(k, first, tuple(seeds), biggest, "" if first else note)
    everything = seeds + new
    lattice = _lattice(orbits, k, everything, seed, memo)
    if lattice is None:
        return RelativeProposal(k, first, tuple(everything), biggest, "the primes disagree")
    n_old = len(seeds)
    span = np.array([[*v, *([0] * len(new))] for v in old], dtype=np.int64).reshape(
        -1, len(everything)
    )
    chosen = _beyond(span, [v for v in lattice if any(v[n_old:])], everything, p0)
    chosen = [v for v in _improve(chosen, lattice, everything) if any(v[n_old:])]
    forms = first + _monomials(everything, chosen)
    return RelativeProposal(k, forms, tuple(everything), biggest, "")


def _lattice_cofactors(orbits, k, seeds, seed, p, memo=None):
    """The seeds' cofactors at samples drawn for ``(k, seed, p)``; ``memo`` keeps them per count.

    The seeds only grow, so the cofactors of the same number of seeds at the same prime are
    the same samples' (the lattice and the relations ask for them again).
    """
    key = (len(seeds), p)
    if memo is not None and key in memo:
        return memo[key]
    rng = np.random.default_rng((seed + 977 * k + p) % 2**63)
    count = -(-(len(seeds) + _EXTRA) // orbits.meas.a)
    m, jac = orbits.samples(k, count, p, rng)
    out = _cofactors(seeds, m, jac, p)
    if memo is not None:
        memo[key] = out
    return out


def _lattice(orbits, k, seeds, seed, memo=None):
    primes = RELATIVE_PRIMES[:2]
    images = [_lattice_cofactors(orbits, k, seeds, seed, p, memo) for p in primes]
    return _relation_lattice(images, primes)
