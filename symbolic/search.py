r"""Find view invariants: a degree-bounded ansatz in the measurements, then exact proofs.

What is searched.  For a tuple of :math:`k` points, an invariant is a rational
function :math:`f = C/E` of the measurements of the tuple such that
:math:`f(h(p, u))` does not depend on the unknowns :math:`u` (one view), or
such that the views' forms agree, :math:`f_1(h_1(p, u_1)) = f_2(h_2(p, u_2))`
(several views: Sec. III.C's :math:`K \cap K' \cap K''`).  Its catalog form is
:math:`g(p) = f(h(p, u))`, in :math:`K_2 \cap K_1` (Eqs. 11-12).

Why it is linear.  The condition :math:`C(a) E(b) = E(a) C(b)` for every pair
of measurement tuples :math:`(a, b)` of the same points (``a = h(p, u)``,
``b = h(p, u')``) is bilinear in the coefficients of :math:`C` and
:math:`E`, but linear in the antisymmetric tensor
:math:`\Phi = C \wedge E` (for two views, :math:`C_1 \otimes E_2 - E_1 \otimes C_2`).
So the space :math:`N` of all :math:`\Phi` over the monomials of bounded
degree that vanish at sampled pairs is a null space, computed exactly modulo
a prime with python-flint.  Every invariant of that degree gives a
rank-two element of :math:`N`, whose factors span the numerator and
denominator.  The factors are grouped into *classes* of elements whose
ratios are invariant (a second null space), and within a class the catalog
forms are reduced to the lowest degree (an echelon form over the rationals),
which gives the simplest representatives, e.g. ``x/y`` rather than
``x/(x - y)``.

Exactness.  Sampling and null spaces modulo primes only *propose*
candidates: coefficients are lifted from two primes by the Chinese remainder
theorem and rational reconstruction.  A candidate is output only after it is
*proven*: the measured form with the model substituted minus the catalog form
reduces to zero as a rational function in every view
(:func:`~viewinv.symbolic.lower.prove_invariance`; on a view of the catalog's
shape the same identity is proven infinitesimally where it can be,
:mod:`viewinv.symbolic.infinitesimal`), and its copies are kept
only when they raise the Jacobian rank at an explicit point
(:func:`~viewinv.symbolic.lower.lower_bound`).  A wrong proposal costs time,
never a wrong answer.

A second proposer.  The tensor has :math:`\binom{n}{2}` unknowns for
:math:`n` monomials, too many for invariants of five or more points; for
one view and ``k >= 3`` points the search also proposes by normalization
(:mod:`viewinv.symbolic.normalize`: a cross-section of the orbits, then a
linear interpolation with :math:`2n` unknowns), proven the same way.

Limits.  The search widens by points per invariant ``k`` (up to
``max_points``, default every point) and, for each ``k``, by degree; every
linear system is bounded by ``max_unknowns`` and the whole search by a
budget of CPU seconds, each reported with its flag when it stops the
search.  Invariants beyond these bounds are not found; the search then
says how far it went against the certified upper bound.  Whether
the invariants found *generate* the field of invariants is not decided here
(``generates`` is None): they are proven to be a transcendence basis when
their number meets the upper bound.
"""

import dataclasses
import itertools
import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction

import flint
import numpy as np
import sympy

from viewinv.errors import ViewinvError

from .flintfield import FlintRational, flint_context, ordered_generators, to_flint
from .lower import LowerBound, copies_rank, lower_bound, prove_invariance
from .model import OnePointModel
from .modular import (
    evaluate_rational,
    inverse_mod,
    lift_rationals,
    matmul_mod,
    monomial_exponents,
    monomial_values,
    nullspace_mod,
    pivot_columns_mod,
    rref_mod,
    span_mod,
)
from .normalize import (
    choose_section,
    measurements_independent,
    monomial_count,
    normalized_forms,
    tuple_bound,
)
from .rank import PRIME, CompiledRational, EvaluationError
from .relative import relative_proposals
from .scenario import Candidate, measurement_symbol, slot_symbol

__all__ = [
    "DEFAULT_MAX_DEGREE",
    "DEFAULT_MAX_POINTS",
    "DEFAULT_MAX_UNKNOWNS",
    "DEFAULT_SEARCH_SECONDS",
    "SEARCH_PRIMES",
    "WEDGE_DEGREE",
    "SearchResult",
    "SearchStep",
    "normalized_candidates",
    "rational_degree",
    "search_invariants",
    "wedge_proposals",
]

#: Default bound on the points one invariant involves: None, every point (up to ``d``).
DEFAULT_MAX_POINTS = None
#: Default bound on the degree of the measured numerator and denominator: None, no fixed bound
#: (the wedge ansatz stops at :data:`WEDGE_DEGREE`, the normalization widens until
#: ``max_unknowns`` or the time budget stops it).
DEFAULT_MAX_DEGREE = None
#: Degree of the wedge ansatz when no ``max_degree`` is given.
WEDGE_DEGREE = 4
#: Default largest number of unknown coefficients of one linear system (``--max-unknowns``).
DEFAULT_MAX_UNKNOWNS = 4000
#: Default time budget of the search in CPU seconds (``--search-seconds``), checked between steps.
DEFAULT_SEARCH_SECONDS = 20.0
#: The wedge is not set up when all monomials outnumber this many times sqrt(2 * max_unknowns).
_WEDGE_MONOMIALS = 4
#: The primes of the modular search (below 2**31, so that products fit in int64).
SEARCH_PRIMES = (2147483629, 2147483587)
#: Extra samples beyond the number of unknowns of each null space.
_EXTRA_SAMPLES = 24
#: Range of the random integers used as sample coordinates and unknowns.
_SAMPLE_RANGE = 2**20


@dataclass(frozen=True)
class SearchStep:
    """One ansatz tried: ``points`` per invariant, monomial degree ``degree`` per point.

    ``unknowns`` is the size of the largest linear system set up (the tensor
    of the wedge ansatz, or the numerator and denominator coefficients of the
    normalization); ``proposed`` and ``proven`` count the candidates it gave
    and those proven (only those that raised the bound are proven, until it is
    met); ``method`` is ``"wedge"`` or ``"normalization"`` and
    ``total`` the bound on the total degree (the last one tried).
    """

    points: int
    degree: int
    unknowns: int
    proposed: int
    proven: int
    seconds: float
    note: str = ""
    method: str = "wedge"
    total: int = 0


@dataclass(frozen=True)
class SearchResult:
    """Invariants found, proven and independent, and how the search went.

    ``invariants`` are the proven candidates kept by the Jacobian test (in
    the order of :attr:`lower` copies' first use); ``lower`` is the certified
    lower bound of their copies; ``reached`` says whether it meets ``target``.
    """

    invariants: tuple[Candidate, ...]
    lower: LowerBound | None
    target: int
    reached: bool
    steps: tuple[SearchStep, ...]
    seconds: float
    limit: str = ""

    @property
    def value(self) -> int:
        return 0 if self.lower is None else self.lower.value

    def reach(self) -> dict:
        """How far the search went: largest points per invariant, degrees, methods, system size."""
        return {
            "points": max((s.points for s in self.steps), default=0),
            "degree": max((s.degree for s in self.steps), default=0),
            "total_degree": max((s.total for s in self.steps), default=0),
            "methods": list(dict.fromkeys(s.method for s in self.steps)),
            "unknowns": max((s.unknowns for s in self.steps), default=0),
        }

    def reach_text(self) -> str:
        """:meth:`reach` as one phrase."""
        r = self.reach()
        if not self.steps:
            return "no ansatz was needed"
        return (
            f"went up to {r['points']}-point invariants, degree {r['degree']} per point and "
            f"{r['total_degree']} in all, by {' and '.join(r['methods'])}, "
            f"largest system {r['unknowns']} unknowns, in {self.seconds:.1f} s"
        )


# --------------------------------------------------------------------------- the ansatz


class _Sampler:
    """Measurements of ``k`` points in the views, mod a prime, at random integer points."""

    def __init__(self, model: OnePointModel, k: int, seed: int):
        self.model = model
        self.k = k
        self.rng = np.random.default_rng(seed % 2**63)  # numpy seeds are non-negative
        coords = model.coordinates
        self.compiled = [
            [CompiledRational.compile(m, coords + view.unknowns) for m in view.measurements]
            for view in model.scenario.views
        ]

    def draw(self, views: Sequence[int], count: int, p: int, extra=None):
        """``count`` samples: points, then each listed view's measurements (own unknowns each).

        Returns ``(points, [measurements, ...])`` with points ``count x k*n``
        and measurements ``count x k*M`` (point-major); rows where some
        denominator vanishes mod ``p`` are dropped.  ``extra`` (a compiled
        function of the points) is evaluated too and appended as a column.
        """
        n = len(self.model.coordinates)
        size = count + count // 4 + 8
        for _ in range(4):
            pts = self.rng.integers(1, _SAMPLE_RANGE, size=(size, self.k * n), dtype=np.int64)
            ok = np.ones(size, dtype=bool)
            out = []
            for v in views:
                a = len(self.model.scenario.views[v].unknowns)
                unknowns = self.rng.integers(1, _SAMPLE_RANGE, size=(size, a), dtype=np.int64)
                cols = []
                for s in range(self.k):
                    gens = np.concatenate([pts[:, s * n : (s + 1) * n], unknowns], axis=1)
                    for f in self.compiled[v]:
                        value, good = evaluate_rational(f, gens, p)
                        cols.append(value)
                        ok &= good
                out.append(np.stack(cols, axis=1))
            if extra is not None:
                value, good = evaluate_rational(extra, pts, p)
                out.append(value[:, None])
                ok &= good
            if ok.sum() >= count:
                keep = np.flatnonzero(ok)[:count]
                return pts[keep], [m[keep] for m in out]
        raise EvaluationError("too many samples with a vanishing denominator")


@dataclass(frozen=True)
class _Classes:
    """Modular result of one ansatz: the normal monomials and the classes found."""

    normal: tuple[int, ...]  # indices into the monomial list
    classes: tuple[np.ndarray, ...]  # each: rows over the normal monomials (reduced echelon)
    unknowns: int


def _normal_monomials(sampler, v, exps, p) -> list[int]:
    """Monomials independent as functions on the measurement variety (lowest degree first)."""
    _, (vals,) = sampler.draw([v], exps.shape[0] + _EXTRA_SAMPLES, p)
    return pivot_columns_mod(monomial_values(vals, exps, p), p)


def _pair_values(sampler, v, w, exps_v, exps_w, count, p):
    """Monomial values at ``count`` pairs of measurement tuples of the same points."""
    _, (a, b) = sampler.draw([v, w], count, p)
    return monomial_values(a, exps_v, p), monomial_values(b, exps_w, p)


def _classes_mod(model, k, exps_all, degree, total, p, seed, max_unknowns) -> _Classes | None:
    """The classes of measured forms with invariant ratios, modulo ``p``.

    ``exps_all`` are view 1's monomials; with several views, view 2's are made
    for its own number of measurements.
    """
    views = model.scenario.views
    n_all = exps_all.shape[0]
    # Independent measurements make every monomial normal: too large, known without sampling.
    too_many = n_all * (n_all - 1) // 2 > max_unknowns
    if len(views) == 1 and too_many and measurements_independent(model, k, seed):
        return None
    sampler = _Sampler(model, k, seed)
    normal = _normal_monomials(sampler, 0, exps_all, p)
    exps = exps_all[normal]
    n = len(normal)
    two_views = len(views) > 1
    if two_views:
        exps_all_w = np.array(
            monomial_exponents(k, len(views[1].measurements), degree, total), dtype=np.int64
        )
        normal_w = _normal_monomials(sampler, 1, exps_all_w, p)
        exps_w = exps_all_w[normal_w]
        n_unknowns = n * len(normal_w)
    else:
        exps_w = exps
        n_unknowns = n * (n - 1) // 2
    if n_unknowns == 0:
        return _Classes(tuple(normal), (), 0)
    if n_unknowns > max_unknowns:
        return None
    wa, wb = _pair_values(
        sampler, 0, 1 if two_views else 0, exps, exps_w, n_unknowns + _EXTRA_SAMPLES, p
    )
    if two_views:
        rows = (wa[:, :, None] * wb[:, None, :] % p).reshape(wa.shape[0], -1)
    else:
        i, j = np.triu_indices(n, 1)
        rows = (wa[:, i] * wb[:, j] - wa[:, j] * wb[:, i]) % p
    null = nullspace_mod(rows, p)
    if null.shape[0] == 0:
        return _Classes(tuple(normal), (), n_unknowns)
    # Null vectors as matrices; their column spaces hold the numerators and denominators.
    if two_views:
        mats = null.reshape(null.shape[0], n, len(normal_w))
    else:
        mats = np.zeros((null.shape[0], n, n), dtype=np.int64)
        mats[:, i, j] = null
        mats[:, j, i] = (-null) % p
    bases = []  # candidate class representatives b0, in a canonical order
    for m in mats:
        cols = span_mod(m.T % p, p)
        if cols.shape[0] == 2:
            bases.append(cols[0])
    # U = the sum of the column spaces: that of three random combinations, generically.
    rng = np.random.default_rng(seed % 2**63)
    weights = rng.integers(0, p, size=(3, mats.shape[0]), dtype=np.int64)
    combos = matmul_mod(weights, mats.reshape(mats.shape[0], -1) % p, p).reshape(3, *mats.shape[1:])
    span_u = span_mod(np.concatenate([c.T for c in combos]) % p, p)
    bases.extend(span_u)
    return _Classes(tuple(normal), tuple(_classes_of(sampler, bases, span_u, exps, p)), n_unknowns)


def _classes_of(sampler, bases, span_u, exps, p) -> list[np.ndarray]:
    """Group elements of U (rows of ``span_u``) whose ratios are invariant within view 1."""
    dim = span_u.shape[0]
    if dim < 2:
        return []
    count = dim + _EXTRA_SAMPLES
    wa, wb = _pair_values(sampler, 0, 0, exps, exps, count, p)
    ua = matmul_mod(wa, span_u.T.copy(), p)  # values of U's basis at a (S x dim)
    ub = matmul_mod(wb, span_u.T.copy(), p)
    classes: list[np.ndarray] = []
    for b0 in bases:
        coords = _coordinates(b0, span_u, p)
        if coords is None:
            continue
        if any(_contains(c, b0, p) for c in classes):
            continue
        a0 = matmul_mod(ua, coords, p)
        b0v = matmul_mod(ub, coords, p)
        if not (a0.all() and b0v.all()):
            continue
        ra = ua * inverse_mod(a0, p)[:, None] % p
        rb = ub * inverse_mod(b0v, p)[:, None] % p
        alpha = nullspace_mod((ra - rb) % p, p)
        if alpha.shape[0] >= 2:
            classes.append(span_mod(matmul_mod(alpha, span_u, p), p))
    return classes


def _coordinates(vector, basis, p):
    """Coordinates of ``vector`` in the reduced echelon ``basis`` (None if outside the span)."""
    _, pivots = rref_mod(basis, p)
    coords = np.array([vector[c] for c in pivots], dtype=np.int64) % p
    if not np.array_equal(matmul_mod(coords[None, :], basis, p)[0], vector % p):
        return None
    return coords


def _contains(space, vector, p) -> bool:
    return rref_mod(np.vstack([space, vector[None, :]]) % p, p)[0].shape[0] == space.shape[0]


# --------------------------------------------------------------------------- exact stage


def _slot_measurements(k: int, n_meas: int) -> list[sympy.Symbol]:
    return [measurement_symbol(j + 1, s) for s in range(k) for j in range(n_meas)]


def _poly(vector, exps, symbols) -> sympy.Expr:
    return sympy.Add(
        *(
            sympy.Rational(c.numerator, c.denominator)
            * sympy.Mul(*(s**e for s, e in zip(symbols, row, strict=True)))
            for c, row in zip(vector, exps, strict=True)
            if c
        )
    )


def _catalog_ratio(model, k, numerator, denominator):
    """Catalog form of numerator/denominator (measured, view 1) if free of the unknowns."""
    view = model.scenario.views[0]
    slots = [slot_symbol(c, s) for s in range(k) for c in model.coordinates]
    gens = (*slots, *view.unknowns)
    ctx = flint_context(gens)
    values = {}
    for s in range(k):
        to_slot = {c: slot_symbol(c, s) for c in model.coordinates}
        for j, m in enumerate(view.measurements):
            values[measurement_symbol(j + 1, s)] = to_flint(m.xreplace(to_slot), ctx, gens)
    num = to_flint(numerator, ctx, gens, values=dict(values))
    den = to_flint(denominator, ctx, gens, values=dict(values))
    if den.is_zero():
        return None
    ratio = num * den.inverse()
    value = ratio.to_sympy(gens)
    if value.free_symbols & set(view.unknowns):
        return None
    return value, slots


def _simplest(model, k, elements, mexps, msyms) -> list[tuple[sympy.Expr, sympy.Expr]]:
    """Invariant ratios of a class, reduced to the catalog forms of lowest degree.

    ``elements`` are the class's measured polynomials (exact); their ratios to
    the first are invariants.  Their catalog forms over a common denominator
    are polynomials; an echelon form ordered by decreasing degree puts the
    lowest-degree combinations last.  Returns ``(catalog, measured)`` pairs.
    """
    polys = [_poly(e, mexps, msyms) for e in elements]
    ratios = []
    for q in polys:
        r = _catalog_ratio(model, k, q, polys[0])
        if r is None:
            return []
        ratios.append(r[0])
    slots = r[1]
    common = sympy.lcm([sympy.fraction(sympy.together(x))[1] for x in ratios])
    numerators = [sympy.Poly(sympy.cancel(x * common), *slots) for x in ratios]
    # Decreasing degree; among equal degrees x before y before z, so x/y rather than y/x.
    monos = sorted(
        {m for q in numerators for m in q.monoms()}, key=lambda m: (-sum(m), tuple(-e for e in m))
    )
    matrix = sympy.Matrix([[q.coeff_monomial(m) for m in monos] for q in numerators])
    # Echelon form of the numerators, tracking the combinations of the class elements.
    aug = matrix.row_join(sympy.eye(len(polys)))
    ech, piv = aug.rref()
    rows = [ech.row(r) for r in range(len(piv)) if piv[r] < len(monos)]
    if not rows:
        return []
    size = len(monos)
    pool = [(sympy.Matrix([row[:size]]), sympy.Matrix([row[size:]])) for row in rows]
    pool += [
        (pool[i][0] + sign * pool[j][0], pool[i][1] + sign * pool[j][1])
        for i, j in itertools.combinations(range(len(rows)), 2)
        for sign in (1, -1)
    ]

    def degree(vec):
        return max(sum(monos[c]) for c in range(size) if vec[c])

    def terms(vec):
        return sum(1 for v in vec if v)

    pool = [(cat, comb) for cat, comb in pool if any(cat)]
    # The sparsest basis of the span (lowest degree first, then fewest terms) ...
    basis: list = []
    for e in sorted(pool, key=lambda e: (degree(e[0]), terms(e[0]))):
        if len(basis) == len(rows):
            break
        if sympy.Matrix.vstack(*(c[1] for c in [*basis, e])).rank() == len(basis) + 1:
            basis.append(e)
    # ... and as the denominator its element of lowest degree with the most terms, so that
    # the numerators are the sparse ones (x/y, x_1 - x_2, cos^2 rather than 1/cos^2).
    low = min(degree(e[0]) for e in basis)
    den = max(
        (e for e in basis if degree(e[0]) == low), key=lambda e: (terms(e[0]), basis.index(e))
    )
    chosen = [den] + [e for e in basis if e is not den]

    def catalog(vec):
        return sum(
            vec[c] * sympy.Mul(*(s**x for s, x in zip(slots, monos[c], strict=True)))
            for c in range(size)
            if vec[c]
        )

    def measured(comb):
        return sum(c * q for c, q in zip(comb, polys, strict=True))

    out = []
    for cat, comb in chosen[1:]:
        out.append(
            (
                sympy.factor(sympy.cancel(catalog(cat) / catalog(den[0]))),
                sympy.factor(sympy.cancel(measured(comb) / measured(den[1]))),
            )
        )
    return out


def _lift_classes(results: Sequence[_Classes], primes) -> list[list[list[Fraction]]] | None:
    """Exact class bases from their images modulo ``primes`` (None if they disagree)."""
    first = results[0]
    for r in results[1:]:
        if r.normal != first.normal or [c.shape for c in r.classes] != [
            c.shape for c in first.classes
        ]:
            return None
    out = []
    for t in range(len(first.classes)):
        lifted = lift_rationals([r.classes[t] for r in results], primes)
        if lifted is None:
            return None
        out.append(lifted)
    return out


def measured_in_view(
    model, k, v, catalog, max_degree, seed, max_unknowns=DEFAULT_MAX_UNKNOWNS
) -> sympy.Expr | None:
    """A measured form C/E of ``catalog`` in view ``v``: the null space of C(m) - g E(m)."""
    view = model.scenario.views[v]
    n_meas = len(view.measurements)
    slots = [slot_symbol(c, s) for s in range(k) for c in model.coordinates]
    g = CompiledRational.compile(catalog, slots)
    msyms = _slot_measurements(k, n_meas)
    for degree in range(1, max_degree + 1):
        exps_all = np.array(
            monomial_exponents(k, n_meas, degree, min(max_degree, k * degree)), dtype=np.int64
        )
        images = []
        for p in SEARCH_PRIMES:
            sampler = _Sampler(model, k, seed + 17 * degree)
            normal = _normal_monomials(sampler, v, exps_all, p)
            exps = exps_all[normal]
            n = len(normal)
            if 2 * n > max_unknowns:
                return None

            _, (meas, gvals) = sampler.draw([v], 2 * n + _EXTRA_SAMPLES, p, extra=g)
            vals = np.concatenate([meas, gvals], axis=1)
            w = monomial_values(vals[:, :-1], exps, p)
            rows = np.concatenate([w, (-w * vals[:, -1:]) % p], axis=1)
            null = nullspace_mod(rows, p)
            usable = [row for row in null if row[n:].any()]
            images.append((tuple(normal), usable[:1]))
        if not images[0][1]:
            continue
        if images[0][0] != images[1][0] or len(images[1][1]) != 1:
            return None
        lifted = lift_rationals([np.array(images[0][1]), np.array(images[1][1])], SEARCH_PRIMES)
        if lifted is None:
            return None
        exps = exps_all[list(images[0][0])]
        num = _poly(lifted[0][: len(exps)], exps, msyms)
        den = _poly(lifted[0][len(exps) :], exps, msyms)
        return sympy.cancel(num / den)
    return None


def rational_degree(expr: sympy.Expr) -> int:
    """Total degree of a rational function: the larger of its reduced numerator's and denominator's.

    Reduced in flint (:func:`~viewinv.symbolic.flintfield.to_flint`); sympy's
    cancel only for an expression flint does not take.
    """
    gens = ordered_generators(expr.free_symbols)
    if not gens:
        return 0
    try:
        value = to_flint(expr, flint_context(gens), gens)
    except (ViewinvError, ZeroDivisionError):
        num, den = sympy.fraction(sympy.cancel(sympy.together(expr)))
        return max(sympy.Poly(num, *gens).total_degree(), sympy.Poly(den, *gens).total_degree())
    return max(int(value.num.total_degree()), int(value.den.total_degree()), 0)


#: Proposals per (scenario, points, degree, max degree, seed): they do not depend on d.
_PROPOSALS: dict = {}
_PROPOSALS_KEPT = 256


def _propose(model, k, degree, max_degree, seed, max_unknowns) -> tuple[list[Candidate], int, str]:
    """Candidates of ``k`` points with measured monomials of degree <= ``degree`` per point.

    Cached per scenario: the ansatz for ``k`` points is the same whatever the
    number of points ``d`` the copies are later applied to.
    """
    key = (model.scenario, k, degree, max_degree, seed, max_unknowns)
    if key not in _PROPOSALS:
        if len(_PROPOSALS) >= _PROPOSALS_KEPT:
            _PROPOSALS.pop(next(iter(_PROPOSALS)))
        _PROPOSALS[key] = _propose_uncached(model, k, degree, max_degree, seed, max_unknowns)
    cands, unknowns, note = _PROPOSALS[key]
    return list(cands), unknowns, note


def wedge_proposals(
    model: OnePointModel, k: int, degree: int, max_degree: int, seed: int, max_unknowns: int
) -> list[Candidate]:
    """The wedge ansatz's candidates of ``k`` points (unproven), as the search proposes them.

    The same call as one step of the search (cached), with every candidate
    kept, not only those that raised the bound: what
    :mod:`viewinv.symbolic.completion` offers when the basis may not generate.
    """
    return _propose(model, k, degree, max_degree, seed, max_unknowns)[0]


def _propose_uncached(
    model, k, degree, max_degree, seed, max_unknowns
) -> tuple[list[Candidate], int, str]:
    views = model.scenario.views
    n_meas = len(views[0].measurements)
    total = min(max_degree, k * degree)
    exps_all = np.array(monomial_exponents(k, n_meas, degree, total), dtype=np.int64)
    results = []
    for p in SEARCH_PRIMES:
        r = _classes_mod(model, k, exps_all, degree, total, p, seed, max_unknowns)
        if r is None:
            return [], 0, f"more than --max-unknowns {max_unknowns} unknowns"
        results.append(r)
    if not results[0].classes:
        return [], results[0].unknowns, ""
    classes = _lift_classes(results, SEARCH_PRIMES)
    if classes is None:
        return [], results[0].unknowns, "the two primes disagree"
    mexps = exps_all[list(results[0].normal)]
    msyms = _slot_measurements(k, n_meas)
    out = []
    for elements in classes:
        for catalog, measured in _simplest(model, k, elements, mexps, msyms):
            forms = [measured]
            for v in range(1, len(views)):
                form = measured_in_view(model, k, v, catalog, max_degree, seed + v, max_unknowns)
                if form is None:
                    break
                forms.append(form)
            else:
                out.append((catalog, tuple(forms)))
    cands = []
    seen = set()
    for catalog, forms in sorted(out, key=lambda cf: (rational_degree(cf[0]), len(str(cf[0])))):
        if catalog in seen or -catalog in seen:
            continue
        seen.add(catalog)
        cands.append(Candidate("", k, catalog, forms, tuple(range(1, k + 1)), "search"))
    return cands, results[0].unknowns, ""


def _factored(value, symbols) -> sympy.Expr:
    """A flint rational function as a sympy product of its irreducible factors (flint's)."""

    def product(poly):
        content, factors = poly.factor()
        out = sympy.Rational(int(content.p), int(content.q))
        for f, e in factors:
            out *= FlintRational(f, f.context().constant(1)).to_sympy(symbols) ** int(e)
        return out

    return product(value.num) / product(value.den)


def normalized_candidates(model, k, forms) -> list[Candidate]:
    """Candidates from the measured forms of :func:`~viewinv.symbolic.normalize.normalized_forms`.

    The measured form is factored first (flint), so that its catalog form is
    composed factor by factor rather than from the expanded polynomials.
    """
    n_meas = len(model.scenario.views[0].measurements)
    msyms = _slot_measurements(k, n_meas)
    slots = [slot_symbol(c, s) for s in range(k) for c in model.coordinates]
    ctx = flint_context(msyms)
    cands = []
    for form in forms:
        num = _flint_poly(form.numerator, form.exponents, ctx)
        den = _flint_poly(form.denominator, form.exponents, ctx)
        measured = _factored(num * den.inverse(), msyms)
        catalog = _catalog_at(model, k, measured, slots)
        if catalog is None:
            continue
        cands.append(Candidate("", k, catalog, (measured,), tuple(range(1, k + 1)), "search"))
    return cands


def _flint_poly(coefficients, exponents, ctx) -> FlintRational:
    """The polynomial with these coefficients over these monomials, built in flint directly."""
    terms = {
        tuple(e): flint.fmpq(c.numerator, c.denominator)
        for c, e in zip(coefficients, exponents, strict=True)
        if c
    }
    return FlintRational(ctx.from_dict(terms), ctx.constant(1))


def _catalog_at(model, k, measured, slots) -> sympy.Expr | None:
    """The catalog form of ``measured`` composed with the model at fixed integer unknowns.

    For an invariant the composition does not depend on the unknowns, so any
    values give the catalog form, with far smaller intermediate expressions
    than symbolic unknowns; whether it *is* invariant is then proven exactly
    (:func:`~viewinv.symbolic.lower.prove_invariance`, with the unknowns
    symbolic).  Values where a denominator vanishes are skipped.
    """
    view = model.scenario.views[0]
    ctx = flint_context(slots)
    for values in ((2, 3, 5, 7, 11, 13, 17, 19), (3, -2, 7, 4, -5, 9, 6, -8), (1, 4, -3, 8, 2, -7)):
        fixed = {
            u: sympy.Integer(values[t % len(values)] + t // len(values))
            for t, u in enumerate(view.unknowns)
        }
        measurements = [m.xreplace(fixed) for m in view.measurements]  # once, not per slot
        at = {}
        try:
            for s in range(k):
                to_slot = {c: slot_symbol(c, s) for c in model.coordinates}
                for j, m in enumerate(measurements):
                    at[measurement_symbol(j + 1, s)] = to_flint(m.xreplace(to_slot), ctx, slots)
            value = to_flint(measured, ctx, slots, values=at)
        except ZeroDivisionError:
            continue
        if value.is_zero():
            continue
        return _factored(value, slots)
    return None


#: Normalization proposals that ran to completion, per (scenario, points, bounds, seed).
_NORMALIZED: dict = {}


def _propose_normalized(model, k, max_degree, max_unknowns, deadline, seed, progress):
    """Candidates of ``k`` points by a cross-section (:mod:`viewinv.symbolic.normalize`).

    Returns the candidates, the largest system set up, a note (why it
    stopped or was not available) and the last ``(per point, total)`` degree.
    """
    key = (model.scenario, k, max_degree, max_unknowns, seed)
    if key in _NORMALIZED:
        cands, unknowns, note, last = _NORMALIZED[key]
        return list(cands), unknowns, note, last
    section, why = choose_section(model, k, seed)
    if section is None:
        return [], 0, why, (0, 0)
    forms, note, last, unknowns = normalized_forms(
        model,
        section,
        max_degree=max_degree,
        max_unknowns=max_unknowns,
        deadline=deadline,
        seed=seed,
        progress=progress,
    )
    cands = normalized_candidates(model, k, forms)
    if "--search-seconds" not in note:
        if len(_NORMALIZED) >= _PROPOSALS_KEPT:
            _NORMALIZED.pop(next(iter(_NORMALIZED)))
        _NORMALIZED[key] = (tuple(cands), unknowns, note, last)
    return cands, unknowns, note, last


def _uses_every_slot(cand: Candidate) -> bool:
    used = {sym.name.partition("#")[2] for sym in cand.catalog.free_symbols}
    return len(used) == cand.arity


class _Search:
    """The running state of :func:`search_invariants`: invariants found, steps, limits met."""

    def __init__(self, model, d, target, seed, prime):
        self.model, self.d, self.target, self.seed, self.prime = model, d, target, seed, prime
        self.found: list[Candidate] = []
        self.lower: LowerBound | None = None
        self.steps: list[SearchStep] = []
        self.limits: list[str] = []

    @property
    def reached(self) -> bool:
        return self.lower is not None and self.lower.value >= self.target

    def add(self, k, proposals, step, proposed: int | None = None) -> None:
        """Prove the proposals that raise the bound, keep them, and record the step.

        ``proposals`` may be lazy (each catalog form composed when reached).  A
        proposal is proven only when its copies would raise the Jacobian rank of
        those found (:func:`~viewinv.symbolic.lower.copies_rank`, the same greedy
        choice as the lower bound): one that does not would never be kept.  The
        proposals stop being read once the target is reached.  ``proposed`` is
        their number (default ``len(proposals)``).
        """
        total = len(proposals) if proposed is None else proposed
        proven = 0
        for cand in proposals:
            if not (cand.catalog.free_symbols and _uses_every_slot(cand)):
                continue
            named = Candidate(
                f"search {len(self.found) + 1}",
                k,
                cand.catalog,
                cand.measured,
                cand.labels,
                "search",
            )
            if self.lower is not None:
                rank = copies_rank(
                    self.model,
                    self.d,
                    (*self.found, named),
                    self.target,
                    seed=self.seed + 1,
                    prime=self.prime,
                )
                if rank is not None and rank <= self.lower.value:
                    continue
            if not all(p.holds for p in prove_invariance(named, self.model)):
                continue
            self.found.append(named)
            proven += 1
            self.lower = lower_bound(
                self.model,
                self.d,
                candidates=self.found,
                target=self.target,
                seed=self.seed + 1,
                prime=self.prime,
            )
            if self.reached:
                break  # before a lazy proposal composes its next catalog form
        self.steps.append(dataclasses.replace(step, proposed=total, proven=proven))


def search_invariants(
    model: OnePointModel,
    d: int,
    target: int,
    *,
    max_points: int | None = DEFAULT_MAX_POINTS,
    max_degree: int | None = DEFAULT_MAX_DEGREE,
    max_unknowns: int = DEFAULT_MAX_UNKNOWNS,
    search_seconds: float = DEFAULT_SEARCH_SECONDS,
    seed: int = 0,
    prime: int = PRIME,
    progress: Callable[[str], None] | None = None,
    reserved: frozenset[str] = frozenset(),
) -> SearchResult:
    """Find ``target`` independent invariants of ``d`` points, proven exactly.

    The search widens by itself: by points per invariant ``k = 1, 2, ...``
    (a tuple whose measurements the unknowns move independently is skipped
    at once), and for each ``k`` by degree: first the wedge ansatz (degree
    per point up to ``max_degree``, or :data:`WEDGE_DEGREE`), then, for one
    view, the normalization of :mod:`viewinv.symbolic.normalize` (degree
    bounds widened until ``max_degree``, ``max_unknowns`` or the budget).
    It stops when the bound is met or when ``search_seconds`` have passed
    (checked between steps).

    Parameters
    ----------
    model : OnePointModel
        The scenario's model (:func:`~viewinv.symbolic.model.build_model`).
    d : int
        Number of points.
    target : int
        The certified upper bound (the search stops when it is met).
    max_points : int, optional
        Most points one invariant may involve (``--max-points-per-invariant``);
        default every point.
    max_degree : int, optional
        Largest degree of the measured numerator and denominator (``--max-degree``);
        default no fixed bound.
    max_unknowns : int
        Largest number of unknown coefficients of one linear system (``--max-unknowns``).
    search_seconds : float
        Time budget (``--search-seconds``), in CPU seconds of this process (so
        that a loaded machine does not cut the search short), checked
        between steps.
    seed : int
        Seed of the samples and of the Jacobian's evaluation point.
    prime : int
        Modulus of the certified Jacobian rank.
    progress : callable, optional
        Called with a short text before each ansatz.
    reserved : frozenset of str
        Names already taken (the scenario's candidates); the invariants found
        are named I1, I2, ... skipping them.

    Examples
    --------
    >>> from viewinv.symbolic.model import build_model
    >>> from viewinv.symbolic.presets import get_preset
    >>> found = search_invariants(build_model(get_preset("line")), 3, 3)
    >>> found.reached, [c.text() for c in found.invariants]
    (True, [('x_1/y_1', ['m1_1/m2_1'])])
    """
    start = time.perf_counter()
    deadline = time.process_time() + search_seconds
    if target <= 0:
        return SearchResult((), None, target, True, (), time.perf_counter() - start)
    state = _Search(model, d, target, seed, prime)
    top = d if max_points is None else min(max_points, d)
    wedge_degree = WEDGE_DEGREE if max_degree is None else max_degree
    one_view = len(model.scenario.views) == 1
    out_of_time = False
    for k in range(1, top + 1):
        if time.process_time() > deadline:
            out_of_time = True
            break
        try:
            k_bound = tuple_bound(model, k, seed)
        except EvaluationError:
            k_bound = None
        if k_bound == 0:
            continue
        out_of_time = _wedge(state, k, k_bound, wedge_degree, max_unknowns, deadline, progress)
        if state.reached or out_of_time:
            break
        if one_view and k >= 2 and k_bound:
            out_of_time = _relative(state, k, k_bound, max_unknowns, deadline, progress)
            if state.reached or out_of_time:
                break
        if one_view and k >= 3:
            out_of_time = _normalize(state, k, max_degree, max_unknowns, deadline, progress)
            if state.reached or out_of_time:
                break
    used = set() if state.lower is None else {c.candidate for c in state.lower.copies}
    kept = tuple(c for c in state.found if c.name in used)
    # Renumber the kept invariants 1, 2, ... in order.
    free_names = (f"I{n}" for n in itertools.count(1) if f"I{n}" not in reserved)
    renamed = {c.name: next(free_names) for c in kept}
    kept = tuple(
        Candidate(renamed[c.name], c.arity, c.catalog, c.measured, c.labels, c.origin) for c in kept
    )
    lower = state.lower
    if kept:
        lower = lower_bound(model, d, candidates=kept, target=target, seed=seed + 1, prime=prime)
    reached = lower is not None and lower.value >= target
    limits = list(dict.fromkeys(state.limits))
    if not reached:
        if out_of_time:
            limits.append(f"the time budget --search-seconds {search_seconds:g} ran out")
        elif top < d:
            limits.append(f"--max-points-per-invariant {top} (of {d} points)")
        if len(model.scenario.views) > 2:
            limits.append(
                "with three or more views the search proposes what views 1 and 2 share and "
                "keeps what the other views also measure, so invariants needing other "
                "combinations can be missed (the order of the views matters)"
            )
    return SearchResult(
        kept,
        lower,
        target,
        reached,
        tuple(state.steps),
        time.perf_counter() - start,
        "; ".join(limits) if not reached else "",
    )


def _saturated(state, k: int, k_bound: int | None) -> bool:
    """Whether the invariants found already give ``k_bound`` independent ones on ``k`` points.

    ``k_bound`` is the certified upper bound for ``k`` points (:func:`tuple_bound`): then every
    further invariant of ``k`` points is algebraic over those found, and a higher degree of the
    same ``k`` cannot raise the lower bound for ``d`` points.
    """
    if k_bound is None or not state.found:
        return False
    found = lower_bound(
        state.model,
        k,
        candidates=tuple(state.found),
        target=k_bound,
        seed=state.seed + 1,
        prime=state.prime,
    )
    return found.value >= k_bound


def _wedge(state, k, k_bound, wedge_degree, max_unknowns, deadline, progress) -> bool:
    """The wedge ansatz for ``k`` points, by degree per point; True if the budget ran out.

    The degrees stop early when the invariants of ``k`` points are all found (:func:`_saturated`).
    """
    previous = None
    tested = None
    for degree in range(1, wedge_degree + 1):
        total = min(wedge_degree, k * degree)
        if previous == (min(degree, total), total):
            continue
        previous = (min(degree, total), total)
        if time.process_time() > deadline:
            return True
        n_meas = len(state.model.scenario.views[0].measurements)
        if monomial_count(k, n_meas, degree, total) > _WEDGE_MONOMIALS * math.isqrt(
            2 * max_unknowns
        ):
            # Even the independent monomials' search would be too large to set up (the tensor
            # needs about sqrt(2 U) of them): the enumeration itself is not started.
            note = f"more than --max-unknowns {max_unknowns} unknowns"
            state.steps.append(SearchStep(k, degree, 0, 0, 0, 0.0, note, "wedge", total))
            state.limits.append(f"{k}-point wedge ansatz of degree {degree}: {note}")
            break
        if progress is not None:
            progress(f"searching {k}-point invariants, degree {degree} per point")
        t0 = time.perf_counter()
        try:
            proposals, unknowns, note = _propose(
                state.model, k, degree, wedge_degree, state.seed + 101 * k, max_unknowns
            )
        except EvaluationError:
            proposals, unknowns, note = [], 0, "the samples kept hitting vanishing denominators"
        step = SearchStep(k, degree, unknowns, 0, 0, 0.0, note, "wedge", total)
        state.add(k, proposals, step)
        state.steps[-1] = dataclasses.replace(state.steps[-1], seconds=time.perf_counter() - t0)
        if note:
            state.limits.append(f"{k}-point wedge ansatz of degree {degree}: {note}")
            break
        if state.reached:
            break
        # Saturation can only change when something new was proven since the last test.
        if len(state.found) != tested:
            tested = len(state.found)
            if _saturated(state, k, k_bound):
                break
    return False


def _relative(state, k, k_bound, max_unknowns, deadline, progress) -> bool:
    """Relative invariants for ``k`` points (:mod:`viewinv.symbolic.relative`); True if out of time."""
    if progress is not None:
        progress(f"relative invariants of {k}-point tuples")
    t0 = time.perf_counter()
    try:
        found = relative_proposals(
            state.model, k, k_bound, max_unknowns=max_unknowns, deadline=deadline, seed=state.seed
        )
        note, unknowns = found.note, found.unknowns
        proposals = _relative_candidates(state.model, k, found.forms)
    except EvaluationError as exc:
        found, proposals, unknowns, note = None, [], 0, str(exc)
    per_point, total = found.degree() if found is not None else (0, 0)
    step = SearchStep(k, per_point, unknowns, 0, 0, 0.0, note, "relative", total)
    state.add(k, proposals, step, proposed=0 if found is None else len(found.forms))
    state.steps[-1] = dataclasses.replace(state.steps[-1], seconds=time.perf_counter() - t0)
    out_of_time = "--search-seconds" in note
    if note and not out_of_time:
        state.limits.append(f"{k}-point relative invariants: {note}")
    return out_of_time


def relative_candidates(model, k, forms) -> list[Candidate]:
    """Candidates from measured forms of :func:`~viewinv.symbolic.relative.relative_proposals`."""
    return list(_relative_candidates(model, k, forms))


def _relative_candidates(model, k, forms) -> Iterator[Candidate]:
    """:func:`relative_candidates` one at a time: each catalog form composed when it is asked for."""
    slots = [slot_symbol(c, s) for s in range(k) for c in model.coordinates]
    for measured in forms:
        catalog = _catalog_at(model, k, measured, slots)
        if catalog is not None:
            yield Candidate("", k, catalog, (measured,), tuple(range(1, k + 1)), "search")


def _normalize(state, k, max_degree, max_unknowns, deadline, progress) -> bool:
    """The normalization for ``k`` points; True if the budget ran out."""
    t0 = time.perf_counter()
    try:
        proposals, unknowns, note, (per_point, total) = _propose_normalized(
            state.model,
            k,
            max_degree if max_degree is not None else 10**6,
            max_unknowns,
            deadline,
            state.seed + 101 * k,
            progress,
        )
    except EvaluationError as exc:
        proposals, unknowns, note, per_point, total = [], 0, str(exc), 0, 0
    step = SearchStep(k, per_point, unknowns, 0, 0, 0.0, note, "normalization", total)
    state.add(k, proposals, step)
    state.steps[-1] = dataclasses.replace(state.steps[-1], seconds=time.perf_counter() - t0)
    out_of_time = "--search-seconds" in note
    if note and not out_of_time:
        state.limits.append(f"{k}-point normalization: {note}")
    return out_of_time
