r"""Invariance proven infinitesimally, on views of the catalog's shape with a Maurer-Cartan identity.

The proof of :func:`~viewinv.symbolic.lower.prove_invariance` substitutes the
measurement model into the measured form.  On a projective model that
composition is large: a degree-6 relative invariant of three conics composed
with a homography expands to 183,060 terms.  This module proves the same
identity from derivatives of the invariant alone, once the view's unknowns
are shown to move the point as a group action does (the identity below).
Everything below is checked exactly.

**The view.**  It measures as many functions :math:`h(p, u)` of a point as
the point has coordinates, and at a rational value :math:`u_{id}` of the
unknowns it measures the point itself (up to the order of the measurements;
:func:`~viewinv.symbolic.catalog_shape.identity_unknowns`).  Write
:math:`\tilde h(p, u)` for the measurements put in the coordinates' order,
so :math:`\tilde h(p, u_{id}) = p`.

**Its structure** (:class:`GroupStructure`): the *fields*
:math:`X_l(q) = \partial \tilde h(q, u) / \partial u_l` at :math:`u = u_{id}`
(one vector of the point's coordinates per unknown), and a matrix
:math:`A(u)` of rational functions of the unknowns alone with

.. math:: \frac{\partial \tilde h(p, u)}{\partial u_k}
          = \sum_l X_l\bigl(\tilde h(p, u)\bigr)\, A_{lk}(u)

identically in one point's coordinates and the unknowns (checked by exact
substitution, :func:`check_structure`).  It is what a group action gives
(:math:`A` is its Maurer-Cartan form in the unknowns' chart); nothing else
about the unknowns is assumed.

**The proof** (:func:`infinitesimal_proof`).  Let :math:`f` be a catalog
form on ``k`` points and :math:`F` its measured form.  Check exactly

1. :math:`F` is :math:`f` with each coordinate replaced by the measurement
   equal to it at :math:`u_{id}` (the only possible measured form);
2. :math:`X_l f = \sum_i \sum_c X_{l,c}(p_i)\, \partial f / \partial p_{i,c}`
   is the zero rational function for every unknown ``l``.

Then :math:`G(p, u) = f(\tilde h(p_1, u), \ldots, \tilde h(p_k, u))` has, by
the chain rule and the identity above,
:math:`\partial G / \partial u_k = \sum_l A_{lk}(u)\,(X_l f)(\tilde h(p, u)) = 0`
for every ``k`` (the composition is defined: :math:`\tilde h(\cdot, u)` is
the identity at :math:`u_{id}`, so the map is dominant).  A rational function
whose derivatives in ``u`` all vanish lies in :math:`\mathbb{Q}(p)`
(characteristic 0), so :math:`G = G|_{u = u_{id}} = f(p)`: that is
:math:`F(h(p, u)) = f(p)`, the identity the substitution proof checks.

**How** :math:`A` **is found** (nothing rests on it: the identity is
checked).  Modulo two primes, at random unknowns, the identity's values at a
few random points are solved for :math:`A(u)` (linear algebra: the fields at
those points have full rank); each entry is then reconstructed as a quotient
of polynomials of increasing degrees (a null space of evaluations, at most
:data:`MAX_ANSATZ` coefficients), its coefficients lifted to rationals by
the Chinese remainder theorem.  When no entry reconstructs, or the identity
fails, the view has no structure here and proofs substitute as before.
"""

import functools
import itertools
import math
import random
from dataclasses import dataclass

import flint
import numpy as np
import sympy

from .catalog_shape import identity_unknowns, in_coordinate_order
from .flintfield import FlintRational, flint_context, to_flint
from .modular import (
    evaluate_rational,
    lift_rationals,
    matmul_mod,
    monomial_exponents,
    monomial_values,
    nullspace_mod,
)
from .primes import JET_PRIMES
from .rank import CompiledRational
from .scenario import Candidate, measurement_symbol, slot_symbol

__all__ = [
    "MAX_ANSATZ",
    "GroupStructure",
    "check_structure",
    "group_structure",
    "infinitesimal_proof",
]

#: At most this many coefficients (numerator and denominator) in the ansatz of an entry of A.
MAX_ANSATZ = 700
#: Ansatz sizes fitted first, on that many samples (and the extra ones).
_FIRST_TIER = 240
#: Evaluations beyond the ansatz's size, so that a spurious quotient is not fitted.
_EXTRA_SAMPLES = 16
#: Pairs of (numerator, denominator) total degrees tried in order, the lowest first.
_DEGREES = tuple(
    sorted(
        ((a, b) for a in range(7) for b in range(7) if a <= b + 2),
        key=lambda ab: (ab[0] + ab[1], ab[1]),
    )
)


@dataclass(frozen=True)
class GroupStructure:
    """A view's infinitesimal action and the identity that makes it a group's (module docstring).

    ``fields[c][l]`` is the coordinate ``c`` of :math:`X_l` (in the coordinates),
    ``coefficients[l][k]`` the entry :math:`A_{lk}` (in the unknowns), ``order[j]``
    the coordinate that measurement ``j`` equals at ``identity``.
    """

    coordinates: tuple[sympy.Symbol, ...]
    unknowns: tuple[sympy.Symbol, ...]
    identity: tuple[tuple[sympy.Symbol, sympy.Integer], ...]
    order: tuple[int, ...]
    fields: tuple[tuple[sympy.Expr, ...], ...]
    coefficients: tuple[tuple[sympy.Expr, ...], ...]

    def to_json(self) -> dict:
        return {
            "identity": {str(u): int(v) for u, v in self.identity},
            "fields": [[str(e) for e in row] for row in self.fields],
            "coefficients": [[str(e) for e in row] for row in self.coefficients],
        }


@functools.lru_cache(maxsize=32)
def group_structure(view, coords, *, seed: int = 0) -> GroupStructure | None:
    """The view's :class:`GroupStructure`, checked exactly, or None (none found).

    None when the view is not of the catalog's shape, when the fields do not
    have full rank at a few points (the unknowns do not act freely there),
    when some entry of :math:`A` does not reconstruct within :data:`MAX_ANSATZ`,
    or when the identity fails.
    """
    identity = identity_unknowns(view, coords)
    if identity is None:
        return None
    ident, order = identity
    coords, unknowns = tuple(coords), tuple(view.unknowns)
    gens = (*coords, *unknowns)
    ctx = flint_context(gens)
    h = [to_flint(e, ctx, gens) for e in in_coordinate_order(view, order)]
    jac = [[e.derivative(len(coords) + k) for k in range(len(unknowns))] for e in h]
    names = ctx.names()
    at_identity = {names[len(coords) + k]: int(v) for k, (_, v) in enumerate(ident)}
    fields = [[_at(e, at_identity).to_sympy(gens) for e in row] for row in jac]
    coefficients = _coefficients(h, jac, fields, coords, unknowns, seed)
    if coefficients is None:
        return None
    structure = GroupStructure(
        coords,
        unknowns,
        tuple(ident),
        tuple(order),
        tuple(map(tuple, fields)),
        tuple(map(tuple, coefficients)),
    )
    return structure if check_structure(structure, view) else None


def _at(value: FlintRational, values: dict) -> FlintRational:
    """``value`` with some generators (by name) replaced by integers."""
    return FlintRational.make(value.num.subs(values), value.den.subs(values))


def _sampled(h, jac, fields, coords, unknowns, seed, p, n_samples):
    """``A(u)`` modulo ``p`` at ``n_samples`` random ``u``: (unknowns' values, entries), or None."""
    n, m = len(coords), len(unknowns)
    gens = (*coords, *unknowns)
    rng = random.Random(seed * 7919 + p)
    n_points = -(-m // n) + 1
    points = [[rng.randrange(1, p) for _ in coords] for _ in range(n_points)]
    us = np.array([[rng.randrange(1, p) for _ in unknowns] for _ in range(n_samples)], np.int64)
    ch = [CompiledRational(gens, e) for e in h]
    cj = [[CompiledRational(gens, e) for e in row] for row in jac]
    cx = [[CompiledRational.compile(e, coords) for e in row] for row in fields]
    # Rows per sample: for each point and coordinate, the fields at h(p, u) and the derivatives.
    lhs = np.zeros((n_samples, n_points * n, m), np.int64)
    rhs = np.zeros((n_samples, n_points * n, m), np.int64)
    ok = np.ones(n_samples, bool)
    for t, point in enumerate(points):
        pu = np.hstack([np.tile(np.array(point, np.int64), (n_samples, 1)), us])
        q = np.zeros((n_samples, n), np.int64)
        for c in range(n):
            q[:, c], good = evaluate_rational(ch[c], pu, p)
            ok &= good
        for c in range(n):
            for k in range(m):
                rhs[:, t * n + c, k], good = evaluate_rational(cj[c][k], pu, p)
                ok &= good
                lhs[:, t * n + c, k], good = evaluate_rational(cx[c][k], q, p)
                ok &= good
    values, entries = [], []
    for s in np.flatnonzero(ok):
        rows = np.hstack([lhs[s], rhs[s]]).tolist()
        reduced, rank = flint.nmod_mat(rows, p).rref()
        if rank != m or any(int(reduced[r, r]) != 1 for r in range(m)):
            return None  # the fields do not have full rank at these points (or pivots shifted)
        values.append(us[s])
        entries.append([[int(reduced[g, m + k]) for k in range(m)] for g in range(m)])
    if len(values) < n_samples // 2:
        return None  # pragma: no cover - denominators vanish at most random unknowns
    return np.array(values, np.int64), np.array(entries, np.int64)


@functools.lru_cache(maxsize=16)
def _exponents(m: int, degree: int) -> np.ndarray:
    """Exponent rows of the monomials of total degree <= ``degree``, by degree (a prefix each)."""
    rows = monomial_exponents(1, m, degree, degree)
    return np.array(rows, np.int64).reshape(len(rows), m)


def _size(m: int, a: int, b: int) -> int:
    return math.comb(m + a, a) + math.comb(m + b, b)


def _null_vector(rows: np.ndarray, p: int, n_num: int) -> np.ndarray | None:
    """A null vector of ``rows`` normalised by its first denominator coefficient, or None."""
    basis = nullspace_mod(rows, p)
    if basis.shape[0] == 0:
        return None
    vector = basis[-1]  # reduced echelon: canonical, so the same vector modulo every prime
    lead = next((int(x) for x in vector[n_num:] if x), 0)
    return vector * pow(lead, -1, p) % p if lead else None


class _Samples:
    """``A(u)`` modulo each prime at random ``u``, with the monomials' values there."""

    def __init__(self, sampled, primes, m: int, top: int):
        self.primes = primes
        self.entries = [e for _, e in sampled]
        self.tables = [
            monomial_values(v, _exponents(m, top), p)
            for (v, _), p in zip(sampled, primes, strict=True)
        ]

    def fit(self, g: int, k: int, a: int, b: int, m: int, den=None) -> list | None:
        """Coefficients of entry ``(g, k)`` modulo each prime, or None.

        Numerator and denominator, or with ``den`` (a denominator's coefficients modulo each
        prime) the numerator's alone.
        """
        n_num, n_den = math.comb(m + a, a), math.comb(m + b, b)
        n_rows = n_num + (1 if den is not None else n_den) + _EXTRA_SAMPLES
        vectors = []
        for i, (table, entries, p) in enumerate(
            zip(self.tables, self.entries, self.primes, strict=True)
        ):
            if table.shape[0] < n_rows:
                return None
            entry = entries[:n_rows, g, k].reshape(-1, 1)
            if den is None:
                right = table[:n_rows, :n_den]
            else:
                right = matmul_mod(table[:n_rows, :n_den], den[i].reshape(-1, 1), p)
            rows = np.hstack([table[:n_rows, :n_num], (p - entry) % p * right % p])
            vector = _null_vector(rows, p, n_num)
            if vector is None:
                return None
            vectors.append(vector[:n_num] if den is not None else vector)
        return vectors


def _coefficients(h, jac, fields, coords, unknowns, seed):
    """The entries of A as sympy rational functions of the unknowns, or None.

    Low degrees are fitted on few samples first; the samples are drawn again, enough for
    every ansatz within :data:`MAX_ANSATZ`, only when some entry needs more.
    """
    m = len(unknowns)
    if m == 0:
        return []  # nothing moves the point: the identity alone
    primes = JET_PRIMES[:2]
    pairs = [(a, b) for a, b in _DEGREES if _size(m, a, b) <= MAX_ANSATZ]
    if not pairs:
        return None
    small = [(a, b) for a, b in pairs if _size(m, a, b) <= _FIRST_TIER]
    for tier in (small, pairs) if small and small != pairs else (pairs,):
        top = max(max(a, b) for a, b in tier)
        n_samples = max(_size(m, a, b) for a, b in tier) + _EXTRA_SAMPLES
        sampled = [_sampled(h, jac, fields, coords, unknowns, seed, p, n_samples) for p in primes]
        if any(s is None for s in sampled):
            return None
        samples = _Samples(sampled, primes, m, top)
        out = _entries(samples, tier, m, unknowns)
        if out is not None:
            return out
    return None


def _entries(samples: _Samples, pairs, m: int, unknowns) -> list | None:
    """Every entry of A reconstructed with the degree pairs ``pairs`` (lowest first), or None.

    A denominator found for one entry is tried first for the next ones (the entries of a
    Maurer-Cartan form share one), which needs the numerator's coefficients only.
    """
    out = [[sympy.Integer(0)] * m for _ in range(m)]
    known: list[tuple[int, list, list]] = []  # degree, coefficients mod each prime, lifted
    for g, k in itertools.product(range(m), range(m)):
        if not any(entries[:, g, k].any() for entries in samples.entries):
            continue
        tries = [
            (a, b, den, lifted_den)
            for b, den, lifted_den in known
            for a in sorted({a for a, bb in pairs if bb == b})
        ]
        tries += [(a, b, None, None) for a, b in pairs]
        for a, b, den, den_coefs in tries:
            vectors = samples.fit(g, k, a, b, m, den)
            if vectors is None:
                continue
            lifted = lift_rationals([v.reshape(-1, 1) for v in vectors], samples.primes)
            if lifted is None:
                continue
            coefs = [row[0] for row in lifted]
            n_num = math.comb(m + a, a)
            if den is None:
                den_coefs = coefs[n_num:]
                known.append((b, [v[n_num:] for v in vectors], den_coefs))
            num = _polynomial(coefs[:n_num], _exponents(m, a), unknowns)
            out[g][k] = sympy.cancel(num / _polynomial(den_coefs, _exponents(m, b), unknowns))
            break
        else:
            return None
    return out


def _polynomial(coefs, exps, symbols) -> sympy.Expr:
    return sympy.Add(
        *(
            sympy.Rational(c.numerator, c.denominator)
            * sympy.Mul(*(s ** int(e) for s, e in zip(symbols, row, strict=True)))
            for c, row in zip(coefs, exps, strict=True)
            if c
        )
    )


def check_structure(structure: GroupStructure, view) -> bool:
    r"""Whether both identities of the structure hold, by exact substitution.

    :math:`\tilde h(p, u_{id}) = p`, and
    :math:`\partial_u \tilde h(p, u) = X(\tilde h(p, u)) A(u)` for one point.
    """
    coords, unknowns = structure.coordinates, structure.unknowns
    if sorted(structure.order) != list(range(len(coords))) or len(view.measurements) != len(coords):
        return False  # the measurements are not the coordinates in some order
    if any(e.free_symbols - set(coords) for row in structure.fields for e in row) or any(
        e.free_symbols - set(unknowns) for row in structure.coefficients for e in row
    ):
        return False  # the fields must be of the point alone, A of the unknowns alone
    gens = (*coords, *unknowns)
    ctx = flint_context(gens)
    h = in_coordinate_order(view, structure.order)
    moved = {c: to_flint(e, ctx, gens) for c, e in zip(coords, h, strict=True)}
    at_identity = dict(structure.identity)
    if any(
        not (to_flint(e.xreplace(at_identity), ctx, gens) - to_flint(c, ctx, gens)).is_zero()
        for c, e in zip(coords, h, strict=True)
    ):
        return False  # not the identity at u_id
    fields = [[to_flint(e, ctx, gens, values=moved) for e in row] for row in structure.fields]
    coefs = [[to_flint(e, ctx, gens) for e in row] for row in structure.coefficients]
    for c in range(len(coords)):
        for k in range(len(unknowns)):
            total = moved[coords[c]].derivative(len(coords) + k)
            for g in range(len(unknowns)):
                if not fields[c][g].is_zero() and not coefs[g][k].is_zero():
                    total = total - fields[c][g] * coefs[g][k]
            if not total.is_zero():
                return False
    return True


@functools.lru_cache(maxsize=512)
def infinitesimal_proof(candidate: Candidate, view, v: int, coords) -> bool | None:
    """Whether the module's two checks prove ``candidate`` in view ``v``; None without a structure.

    False means a check failed (the measured form is not the catalog form in the
    measurements, or some :math:`X_l f` is not zero), which the caller may confirm
    by substitution.
    """
    structure = group_structure(view, tuple(coords))
    if structure is None:
        return None
    coords = tuple(coords)
    k = candidate.arity
    slots = [slot_symbol(c, s) for s in range(k) for c in coords]
    ctx = flint_context(slots)
    to_slot = {
        measurement_symbol(j + 1, s): slot_symbol(coords[c], s)
        for s in range(k)
        for j, c in enumerate(structure.order)
    }
    measured = candidate.measured[v]
    if not candidate.catalog.free_symbols <= set(slots) or not measured.free_symbols <= set(
        to_slot
    ):
        return None  # symbols beyond this view's measurements (or the slots): not this check's
    try:
        f = to_flint(candidate.catalog, ctx, slots)
        if not (to_flint(measured.xreplace(to_slot), ctx, slots) - f).is_zero():
            return False
    except ZeroDivisionError:
        return False
    # X_l f / f = sum of e * X_l(phi) / phi over f's irreducible factors phi**e: small quotients
    # (a relative invariant's factor divides its own derivative) instead of f's whole numerator.
    one = ctx.constant(1)
    factors = [
        (phi, sign * e) for poly, sign in ((f.num, 1), (f.den, -1)) for phi, e in poly.factor()[1]
    ]
    fields = _slot_fields(structure, k)
    for g in range(len(structure.unknowns)):
        total = FlintRational(ctx.constant(0), one)
        for phi, e in factors:
            moved = FlintRational(ctx.constant(0), one)
            for j, x in enumerate(fields[g]):
                if x is not None and int(phi.degrees()[j]):
                    moved = moved + x * FlintRational(phi.derivative(j), one)
            if not moved.is_zero():
                total = total + moved * FlintRational.make(ctx.constant(e), phi)
        if not total.is_zero():
            return False
    return True


@functools.lru_cache(maxsize=32)
def _slot_fields(structure: GroupStructure, k: int) -> tuple:
    """``[l][j]``: the field :math:`X_l` on the ``k`` slots' coordinates (flint; None for 0)."""
    coords = structure.coordinates
    slots = [slot_symbol(c, s) for s in range(k) for c in coords]
    ctx = flint_context(slots)
    out = []
    for g in range(len(structure.unknowns)):
        row = []
        for s in range(k):
            at_slot = {c: slot_symbol(c, s) for c in coords}
            for c in range(len(coords)):
                x = structure.fields[c][g]
                row.append(None if x == 0 else to_flint(x.xreplace(at_slot), ctx, slots))
        out.append(tuple(row))
    return tuple(out)
