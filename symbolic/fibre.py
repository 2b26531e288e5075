"""Fibre witnesses: two rational catalogs that a set of invariants cannot tell apart.

Why.  A set of invariants generates the field of view invariants only if no
further invariant separates two catalogs that the set takes to the same
values (Sec. II.A: a field can be strictly larger than the one a
transcendence basis generates).  Two such catalogs, checked exactly, are a
witness that the further invariant (the *candidate*) is not a rational
function of the set.

How.  The set's invariants here are ratios of products of relative
invariants (:mod:`.relative`), so they agree at two catalogs as soon as every
irreducible factor of their numerators and denominators does.  The search
moves one point ``k`` and keeps the others: catalog ``a`` has ``z`` at point
``k``, catalog ``b`` has ``z + w``.  With the other points fixed to small
integers, a factor ``f`` of degree ``e`` in point ``k``'s coordinates gives the
condition ``f(z + w) = f(z)``:

* ``e = 1``: a linear condition on ``w`` alone (the linear part of ``f``);
  ``w`` is drawn from their common kernel;
* ``e = 2``: with ``w`` fixed, ``f(z + w) - f(z)`` is linear in ``z``: the
  conditions together give an affine family ``z0 + sum_i t_i v_i``;
* ``e = 3``: quadratic in ``z``, so in the ``t_i``; one such condition is
  solved in one ``t_i`` (the others drawn at random) when it is linear in it,
  or when the discriminant is a rational square.

Everything is exact (python-flint's ``fmpq_mpoly`` and ``fmpq``); the two
catalogs are accepted only after every expression of the set has been
evaluated at both (denominators non-zero, values equal) and the candidate's
two values found different.  Such a pair excludes every rational function of
the set defined at its common value; it excludes every one (``complete``) when
moreover the set's differential, on the tangent space of the variety of pairs
whose factors agree, has rank the transcendence degree (a bound is given, the
certified count; :func:`fibre_witness` says why), exact ranks at the pair.
The sufficient condition may find nothing (a set that is not a product of
relative invariants, a moved point with more than one quadratic condition or a
factor of degree above 3 in it, an unlucky random search): the answer is then
``None``, never an unchecked pair, and ``None`` proves nothing.
"""

import collections
import functools
import math
import operator
import random
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import flint
import sympy

from viewinv.errors import ViewinvError

from .expr import fold_rational
from .flintfield import FlintRational, flint_context, to_flint

__all__ = ["DEFAULT_MAX_TRIES", "FibreSearch", "FibreWitness", "fibre_search", "fibre_witness"]

#: Random attempts per moved point (new values of the other points, of ``w`` and of the ``t_i``).
DEFAULT_MAX_TRIES = 60
#: Random choices of the free parameters for the one quadratic condition, per attempt.
QUADRATIC_TRIES = 30
#: Checked witnesses gathered per moved point; a complete one of least height is returned.
SAMPLES = 16
#: The reference values (the conditions' general shape) are drawn from ``[-REFERENCE_HEIGHT, REFERENCE_HEIGHT]``.
REFERENCE_HEIGHT = 10**6
#: Random small integers are drawn from ``[-h, h]``, ``h`` growing from 1 to ``HEIGHT`` over the attempts.
HEIGHT = 3


@dataclass(frozen=True)
class FibreWitness:
    """Two catalogs on which every expression of the set agrees and the candidate does not.

    ``catalog_a`` and ``catalog_b`` (one tuple of coordinates per point) differ
    only at ``moved_point`` (1-based); the set takes ``set_values`` (one per
    expression, in the order given) at both, the candidate ``value_a`` and
    ``value_b``, all checked by exact evaluation.

    ``tangent_rank`` is the rank, at the pair, of the set's differential on
    the tangent space of the pairs whose factors all agree (None when that
    variety is not smooth there, or a factor vanishes at ``catalog_a``);
    ``complete`` when it reaches ``transcendence_bound``: the witness then
    excludes every rational function of the set, not only those defined at
    the common value (see :func:`fibre_witness`).
    """

    moved_point: int
    catalog_a: tuple[tuple[Fraction, ...], ...]
    catalog_b: tuple[tuple[Fraction, ...], ...]
    set_values: tuple[Fraction, ...]
    value_a: Fraction
    value_b: Fraction
    tangent_rank: int | None
    transcendence_bound: int

    @property
    def complete(self) -> bool:
        return self.tangent_rank is not None and self.tangent_rank >= self.transcendence_bound

    def to_json(self) -> dict:
        return {
            "moved_point": self.moved_point,
            "catalog_a": [[str(v) for v in p] for p in self.catalog_a],
            "catalog_b": [[str(v) for v in p] for p in self.catalog_b],
            "set_values": [str(v) for v in self.set_values],
            "value_a": str(self.value_a),
            "value_b": str(self.value_b),
            "tangent_rank": self.tangent_rank,
            "transcendence_bound": self.transcendence_bound,
            "complete": self.complete,
        }


@dataclass(frozen=True)
class FibreSearch:
    """The witness found (or None) and, per moved point given up, why."""

    witness: FibreWitness | None
    reasons: tuple[str, ...]


@dataclass(frozen=True)
class _Prepared:
    """The expressions as given, the distinct irreducible factors of the set's, the points' symbols."""

    set_exprs: tuple[sympy.Expr, ...]
    candidate: sympy.Expr
    factors: tuple  # monic irreducible fmpq_mpoly, distinct
    exponents: tuple  # per expression: ((factor index, signed exponent), ...)
    gradients: tuple  # per factor: its derivative by each generator
    blocks: tuple[range, ...]  # generator indices of each point
    symbols: tuple[sympy.Symbol, ...]
    bound: int  # an upper bound for the transcendence degree of the set's field


def fibre_witness(
    set_exprs: Sequence[sympy.Expr],
    candidate: sympy.Expr,
    point_symbols: Sequence[Sequence[sympy.Symbol]],
    *,
    seed: int = 0,
    max_tries: int = DEFAULT_MAX_TRIES,
    transcendence_bound: int | None = None,
) -> FibreWitness | None:
    r"""Two rational catalogs on which the set agrees and ``candidate`` differs, or None.

    What it proves: if the candidate :math:`c` were a rational function
    :math:`R = N / D` of the set :math:`s = (s_1, \dots, s_m)`, the identity
    :math:`c \, D(s) = N(s)` would hold at every catalog where both sides are
    defined, so :math:`c(a) = R(s(a)) = R(s(b)) = c(b)` wherever :math:`D`
    does not vanish at the common value :math:`s(a) = s(b)`.  The witness's
    catalogs have equal set values and different candidate values, so no
    :math:`R` defined at :math:`s(a)` exists (Sec. II.A).

    When the witness is ``complete`` the proof holds for every :math:`R`:
    the pairs whose factors agree form a variety :math:`X`, smooth at the
    witness (its equations' Jacobian has full row rank there), and the set's
    differential on its tangent space has rank ``transcendence_bound``.
    Then :math:`s` maps the component of :math:`X` through the witness onto
    a dense subset of the set's image (of dimension at most the bound), so
    :math:`D(s(a)) \ne 0` on a dense open part of that component, where
    :math:`c(a) = c(b)` would follow; :math:`c(a) - c(b)` is regular at the
    witness, so it would vanish there too, and it does not.

    Catalogs on a special locus are avoided: the conditions at the values
    drawn must have the shape they have at random values of large height.
    Every value is checked by exact evaluation (python-flint rationals) before
    returning; among the witnesses found, a complete one of least height is
    returned.

    Parameters
    ----------
    set_exprs : sequence of sympy.Expr
        Rational expressions in the catalog symbols (the copies of a set of
        proven invariants of ``d`` points).
    candidate : sympy.Expr
        Another rational expression in the same symbols.
    point_symbols : sequence of sequences of sympy.Symbol
        Point ``i``'s coordinates, for ``i = 1..d``; every free symbol of the
        expressions is among them.
    seed : int
        Seed of the random small integers (the search is deterministic).
    max_tries : int
        Random attempts per moved point.
    transcendence_bound : int, optional
        An upper bound for the transcendence degree of the field the set
        generates (the certified count of invariants is one); by default the
        number of expressions.  Only the ``complete`` flag depends on it.

    Returns
    -------
    FibreWitness or None
        None when the search finds nothing within its limits: the set's
        factors of degree at most 3 in the moved point, at most one independent
        quadratic condition left by those of degree 3, ``max_tries`` attempts
        per moved point.
        None proves nothing.

    Examples
    --------
    >>> x1, y1, x2, y2 = sympy.symbols("x_1 y_1 x_2 y_2")
    >>> w = fibre_witness([x1 * y2 - x2 * y1], x1 * x2, ((x1, y1), (x2, y2)))
    >>> w.set_values[0] == (w.catalog_a[0][0] * w.catalog_a[1][1]
    ...                     - w.catalog_a[1][0] * w.catalog_a[0][1])
    True
    >>> w.value_a != w.value_b, w.moved_point, w.complete
    (True, 2, True)
    """
    return fibre_search(
        set_exprs,
        candidate,
        point_symbols,
        seed=seed,
        max_tries=max_tries,
        transcendence_bound=transcendence_bound,
    ).witness


def fibre_search(
    set_exprs: Sequence[sympy.Expr],
    candidate: sympy.Expr,
    point_symbols: Sequence[Sequence[sympy.Symbol]],
    *,
    seed: int = 0,
    max_tries: int = DEFAULT_MAX_TRIES,
    transcendence_bound: int | None = None,
) -> FibreSearch:
    """:func:`fibre_witness`, with the reason each moved point was given up."""
    points = tuple(tuple(p) for p in point_symbols)
    exprs = tuple(sympy.sympify(e) for e in set_exprs)
    bound = len(exprs) if transcendence_bound is None else transcendence_bound
    prep = _prepare(exprs, sympy.sympify(candidate), points, bound)
    rng = random.Random(seed)
    reasons: list[str] = []
    for k in reversed(range(len(points))):
        found, reason = _move_point(prep, k, rng, max_tries)
        if found is not None:
            return FibreSearch(found, tuple(reasons))
        reasons.append(f"point {k + 1}: {reason}")
    return FibreSearch(None, tuple(reasons))


# --------------------------------------------------------------------------- preparation


@functools.lru_cache(maxsize=512)
def _reduced(expr: sympy.Expr, symbols: tuple) -> FlintRational:
    return to_flint(expr, flint_context(symbols), symbols)


@functools.lru_cache(maxsize=512)
def _irreducible(expr: sympy.Expr, symbols: tuple) -> tuple:
    """``((f, e), ...)``: the monic irreducible factors of ``expr``, exponents negative below."""
    value = _reduced(expr, symbols)
    out = []
    for poly, sign in ((value.num, 1), (value.den, -1)):
        for f, e in poly.factor()[1]:
            out.append((f / f.leading_coefficient(), sign * int(e)))
    return tuple(out)


def _prepare(set_exprs: tuple, candidate: sympy.Expr, points: tuple, bound: int) -> _Prepared:
    symbols = tuple(s for p in points for s in p)
    for e in (*set_exprs, candidate):
        _check_rational(e, frozenset(symbols))
    factors: list = []
    exponents = []
    for e in set_exprs:
        row = []
        for f, power in _irreducible(e, symbols):
            index = next((i for i, g in enumerate(factors) if f == g), None)
            if index is None:
                index = len(factors)
                factors.append(f)
            row.append((index, power))
        exponents.append(tuple(row))
    gradients = tuple(tuple(f.derivative(i) for i in range(len(symbols))) for f in factors)
    starts = [0]
    for p in points:
        starts.append(starts[-1] + len(p))
    blocks = tuple(range(starts[i], starts[i + 1]) for i in range(len(points)))
    return _Prepared(
        set_exprs, candidate, tuple(factors), tuple(exponents), gradients, blocks, symbols, bound
    )


def _check_rational(expr: sympy.Expr, symbols: frozenset) -> None:
    """Raise unless ``expr`` is a rational expression in ``symbols`` (sums, products, integer powers)."""
    for e in sympy.preorder_traversal(expr):
        if e.is_Symbol and e not in symbols:
            raise ViewinvError(f"symbol {e} is not among the points' coordinates {tuple(symbols)}")
        rational = e.is_Symbol or e.is_Rational or e.is_Add or e.is_Mul
        if not (rational or (e.is_Pow and e.exp.is_Integer)):
            raise ViewinvError(f"not a rational function: {e}")


def _block_degree(poly, block: range) -> int:
    """The total degree of ``poly`` in the generators ``block``."""
    return max((sum(m[i] for i in block) for m in poly.monoms()), default=0)


# --------------------------------------------------------------------------- one moved point


def _move_point(prep: _Prepared, k: int, rng: random.Random, max_tries: int):
    """``(witness, None)``, or ``(None, why point k was given up)``.

    The conditions at the small values drawn must have the shape they have
    at a reference of large random values (as many factors of each degree,
    the same dimensions of the move's kernel and of the family): a witness on
    a special locus (where more pairs agree than in general) is not kept.
    """
    block = prep.blocks[k]
    if not prep.candidate.free_symbols & {prep.symbols[i] for i in block}:
        return None, "the candidate does not involve it"
    moving = [f for f in prep.factors if _block_degree(f, block) > 0]
    top = max((_block_degree(f, block) for f in moving), default=0)
    if top > 3:
        return None, f"a factor of the set has degree {top} > 3 in it"
    reference = _conditions(prep, k, moving, rng, REFERENCE_HEIGHT)
    if reference.w is None:
        return None, "the linear conditions on the move w leave only w = 0"
    failed: collections.Counter = collections.Counter()
    found: list[FibreWitness] = []
    for attempt in range(max_tries):
        h = 1 + HEIGHT * attempt // max_tries  # small values first
        cond = _conditions(prep, k, moving, rng, h)
        if cond.shape != reference.shape:
            failed["with conditions of a special shape"] += 1
            continue
        if cond.family is None:
            failed["with inconsistent linear conditions on z"] += 1
            continue
        z0, directions = cond.family
        z = _solve_quadratics(cond.cubics, z0, directions, rng, h)
        if isinstance(z, str):
            if z.startswith("give up"):
                return None, z.removeprefix("give up: ")
            failed[z] += 1
            continue
        a = _catalog(prep, k, cond.others, z)
        b = _catalog(prep, k, cond.others, [zi + wi for zi, wi in zip(z, cond.w, strict=True)])
        witness = _checked(prep, k, a, b)
        if witness is None:
            failed["rejected by the exact check (the candidate equal, or a value undefined)"] += 1
            continue
        found.append(witness)
        if len(found) == SAMPLES:
            break
    if found:
        return min(found, key=lambda w: (not w.complete, _height(w))), None
    tally = "; ".join(f"{n} {what}" for what, n in failed.most_common())
    return None, f"no witness in {max_tries} random attempts: {tally}"


@dataclass(frozen=True)
class _Conditions:
    """The conditions for moving point ``k`` with the other points at ``others``.

    ``w`` is the move (None when the linear conditions leave only 0),
    ``family`` the affine family ``(z0, directions)`` of the quadratic
    factors' conditions (None when inconsistent), ``cubics`` the differences
    ``f(z + w) - f(z)`` of the cubic factors; ``shape`` counts them.
    """

    others: dict
    w: list | None
    family: tuple | None
    cubics: list
    shape: tuple


def _conditions(prep: _Prepared, k: int, moving: list, rng: random.Random, h: int) -> _Conditions:
    block = prep.blocks[k]
    n = len(block)
    zctx = flint.fmpq_mpoly_ctx.get(tuple(f"z{i}" for i in range(n)), "lex")
    zs = zctx.gens()
    others = {
        i: flint.fmpq(rng.randint(-h, h)) for j, b in enumerate(prep.blocks) if j != k for i in b
    }
    args = [
        zctx.constant(others[i]) if i in others else zs[i - block.start]
        for i in range(prep.blocks[-1].stop)
    ]
    by_degree: dict[int, list] = {1: [], 2: [], 3: []}
    for f in moving:
        g = f.compose(*args, ctx=zctx)
        if g.total_degree() >= 1:
            by_degree[g.total_degree()].append(g)
    counts = tuple(len(by_degree[e]) for e in (1, 2, 3))
    kernel = _kernel([_linear_part(g, n) for g in by_degree[1]], n)
    if not kernel:
        return _Conditions(others, None, None, [], (*counts, 0))
    w = _combination(kernel, rng, h)
    shifted = [zs[i] + w[i] for i in range(n)]
    diffs = {e: [g.compose(*shifted, ctx=zctx) - g for g in by_degree[e]] for e in (2, 3)}
    family = _affine_solution([_affine_row(d, n) for d in diffs[2]], n)
    dim = -1 if family is None else len(family[1])
    return _Conditions(others, w, family, diffs[3], (*counts, len(kernel), dim))


def _linear_part(g, n: int) -> list:
    """The coefficients of ``z_0 .. z_{n-1}`` in ``g``."""
    row = [flint.fmpq(0)] * n
    for m, c in g.to_dict().items():
        if sum(m) == 1:
            row[m.index(1)] = c
    return row


def _affine_row(h, n: int) -> list:
    """``[c_0, .., c_{n-1}, -c]`` for ``h = sum_i c_i z_i + c`` (degree <= 1)."""
    row = _linear_part(h, n)
    return [*row, -h.to_dict().get((0,) * n, flint.fmpq(0))]


def _rref(rows: list, ncols: int):
    """Reduced row echelon form over Q and its pivot columns."""
    mat = flint.fmpq_mat(len(rows), ncols, [v for r in rows for v in r])
    red, rank = mat.rref()
    pivots = []
    for r in range(rank):
        pivots.append(next(c for c in range(ncols) if red[r, c] != 0))
    return red, pivots


def _integer_vector(v: list) -> list:
    """``v`` scaled to coprime integers (a direction: the scale is immaterial)."""
    lcm = math.lcm(*(int(c.q) for c in v))
    ints = [int(c * lcm) for c in v]
    g = math.gcd(*ints) or 1
    return [flint.fmpq(c // g) for c in ints]


def _kernel(rows: list, n: int) -> list:
    """Integer basis of ``{w : row . w = 0 for every row}`` (all of Q^n when no rows)."""
    if not rows:
        return [[flint.fmpq(int(i == j)) for j in range(n)] for i in range(n)]
    red, pivots = _rref(rows, n)
    basis = []
    for f in (c for c in range(n) if c not in pivots):
        v = [flint.fmpq(0)] * n
        v[f] = flint.fmpq(1)
        for r, p in enumerate(pivots):
            v[p] = -red[r, f]
        basis.append(_integer_vector(v))
    return basis


def _affine_solution(rows: list, n: int):
    """``(z0, directions)`` with ``{z0 + sum t_i v_i}`` the solutions of the rows, or None."""
    if not rows:
        return [flint.fmpq(0)] * n, _kernel([], n)
    red, pivots = _rref(rows, n + 1)
    if n in pivots:
        return None
    z0 = [flint.fmpq(0)] * n
    for r, p in enumerate(pivots):
        z0[p] = red[r, n]
    return z0, _kernel([[red[r, c] for c in range(n)] for r in range(len(pivots))], n)


def _combination(vectors: list, rng: random.Random, h: int) -> list:
    """A random non-zero combination of ``vectors`` with integer coefficients in ``[-h, h]``."""
    while True:
        coeffs = [rng.randint(-h, h) for _ in vectors]
        out = [
            sum((c * v[i] for c, v in zip(coeffs, vectors, strict=True)), flint.fmpq(0))
            for i in range(len(vectors[0]))
        ]
        if any(x != 0 for x in out):
            return out


def _solve_quadratics(quadratics: list, z0: list, directions: list, rng: random.Random, h: int):
    """A point of the family where every quadratic condition holds, or why not (a string).

    A string starting with ``give up`` means the moved point is given up.
    """
    n, m = len(z0), len(directions)
    if m == 0:
        if all(cond(*z0) == 0 for cond in quadratics):
            return z0
        return "with a one-point family where a quadratic condition fails"
    tctx = flint.fmpq_mpoly_ctx.get(tuple(f"t{i}" for i in range(m)), "lex")
    ts = tctx.gens()
    along = [
        tctx.constant(z0[i]) + sum((ts[j] * directions[j][i] for j in range(m)), tctx.constant(0))
        for i in range(n)
    ]
    remaining: list = []
    for cond in quadratics:
        q = cond.compose(*along, ctx=tctx)
        if q.is_zero():
            continue
        if q.is_constant():
            return "with a quadratic condition that is a non-zero constant on the family"
        if not any(_proportional(q, r) for r in remaining):
            remaining.append(q)
    if len(remaining) > 1:
        return f"give up: {len(remaining)} quadratic conditions remain, not multiples of one another (one is solved)"
    if not remaining:
        t = [flint.fmpq(rng.randint(-h, h)) for _ in range(m)]
        return _point(z0, directions, t)
    t = _root(remaining[0], m, rng, h)
    return (
        "with no rational root of the quadratic condition found"
        if t is None
        else _point(z0, directions, t)
    )


def _proportional(p, q) -> bool:
    return p * q.leading_coefficient() == q * p.leading_coefficient()


def _point(z0: list, directions: list, t: list) -> list:
    return [
        z0[i] + sum((tj * v[i] for tj, v in zip(t, directions, strict=True)), flint.fmpq(0))
        for i in range(len(z0))
    ]


def _root(q, m: int, rng: random.Random, h: int) -> list | None:
    """``t`` with ``q(t) = 0``: all but one ``t_j`` random, that one a rational root.

    The ``t_j`` in which ``q`` is linear come first (always a rational root
    when its coefficient is non-zero); otherwise a root needs a discriminant
    that is a rational square.
    """
    degrees = q.degrees()
    order = sorted((j for j in range(m) if degrees[j] > 0), key=lambda j: degrees[j])
    uctx = flint.fmpq_mpoly_ctx.get(("u",), "lex")
    (u,) = uctx.gens()
    for attempt in range(QUADRATIC_TRIES):
        j = order[attempt % len(order)] if degrees[order[0]] == 2 else order[0]
        t = [flint.fmpq(rng.randint(-h, h)) for _ in range(m)]
        p = q.compose(*[u if i == j else uctx.constant(t[i]) for i in range(m)], ctx=uctx)
        coeffs = {mono[0]: c for mono, c in p.to_dict().items()}
        c2, c1, c0 = (coeffs.get(e, flint.fmpq(0)) for e in (2, 1, 0))
        if c2 == 0:
            if c1 == 0:
                continue
            t[j] = -c0 / c1
            return t
        disc = c1 * c1 - 4 * c2 * c0
        s = _rational_sqrt(disc)
        if s is None:
            continue
        t[j] = (-c1 + rng.choice((1, -1)) * s) / (2 * c2)
        return t
    return None


def _rational_sqrt(x) -> "flint.fmpq | None":
    if x < 0:
        return None
    p, q = int(x.p), int(x.q)
    rp, rq = math.isqrt(p), math.isqrt(q)
    return flint.fmpq(rp, rq) if rp * rp == p and rq * rq == q else None


# --------------------------------------------------------------------------- the exact check


def _catalog(prep: _Prepared, k: int, others: dict, z: list) -> list:
    """All coordinates in generator order: ``others``, with point ``k``'s from ``z``."""
    start = prep.blocks[k].start
    total = prep.blocks[-1].stop
    return [others[i] if i in others else z[i - start] for i in range(total)]


class _Undefined(ArithmeticError):
    """A denominator of the expression vanishes at the point."""


def _evaluate(expr: sympy.Expr, at: dict):
    """``expr`` at the rational point ``at`` (symbol to fmpq), walking its tree; None where undefined.

    Every denominator met on the way must be non-zero, so a defined value is
    the value of the rational function the expression writes.
    """

    def power(base, n):
        if n < 0 and base == 0:
            raise _Undefined
        return base**n if n >= 0 else (1 / base) ** (-n)

    try:
        return fold_rational(
            expr,
            symbol=at.__getitem__,
            rational=lambda q: flint.fmpq(int(q.p), int(q.q)),
            add=lambda parts: sum(parts, flint.fmpq(0)),
            mul=lambda parts: functools.reduce(operator.mul, parts, flint.fmpq(1)),
            power=power,
            cache={},
            otherwise=lambda e: ViewinvError(f"not a rational function: {e}"),
        )
    except _Undefined:
        return None


def _height(w: FibreWitness) -> int:
    """The largest numerator or denominator (in absolute value) of the two catalogs."""
    return max(
        max(abs(v.numerator), v.denominator)
        for cat in (w.catalog_a, w.catalog_b)
        for p in cat
        for v in p
    )


def _fraction(q) -> Fraction:
    return Fraction(int(q.p), int(q.q))


def _checked(prep: _Prepared, k: int, a: list, b: list) -> FibreWitness | None:
    """The witness, when every set value is defined and equal at ``a`` and ``b`` and the candidate's differ."""
    at_a, at_b = dict(zip(prep.symbols, a, strict=True)), dict(zip(prep.symbols, b, strict=True))
    values = []
    for e in prep.set_exprs:
        va, vb = _evaluate(e, at_a), _evaluate(e, at_b)
        if va is None or vb is None or va != vb:
            return None
        values.append(_fraction(va))
    ca, cb = _evaluate(prep.candidate, at_a), _evaluate(prep.candidate, at_b)
    if ca is None or cb is None or ca == cb:
        return None

    def points(at):
        return tuple(tuple(_fraction(at[i]) for i in block) for block in prep.blocks)

    return FibreWitness(
        k + 1,
        points(a),
        points(b),
        tuple(values),
        _fraction(ca),
        _fraction(cb),
        _tangent_rank(prep, k, a, b),
        prep.bound,
    )


def _tangent_rank(prep: _Prepared, k: int, a: list, b: list) -> int | None:
    r"""The rank of :math:`d(s \circ \mathrm{pr}_a)` on the tangent space at ``(a, b)`` of the pairs.

    The pairs are :math:`X = \{(a, b_k) : f(a) = f(a|_{k \leftarrow b_k})\}`
    for the factors :math:`f` moving with point ``k``.  When the equations'
    Jacobian has full row rank at the pair, :math:`X` is smooth there and its
    tangent space is that Jacobian's kernel; the set's differential at ``a``
    (from the factors' logarithmic derivatives, every factor non-zero at
    ``a``) restricted to it has the returned rank.  None otherwise.
    """
    block = prep.blocks[k]
    total = len(a)
    at_a = [[d(*a) for d in grads] for grads in prep.gradients]
    values = [f(*a) for f in prep.factors]
    if any(v == 0 for v in values):
        return None
    rows = []
    for i, f in enumerate(prep.factors):
        if _block_degree(f, block) == 0:
            continue
        if f(*b) != values[i]:
            return None  # not a point of X (the construction makes it one; checked, not assumed)
        at_b = [d(*b) for d in prep.gradients[i]]
        row = [at_a[i][j] if j in block else at_a[i][j] - at_b[j] for j in range(total)]
        rows.append(row + [-at_b[j] for j in block])
    if rows and _rank(rows, total + len(block)) < len(rows):
        return None
    tangent = _kernel(rows, total + len(block))
    log_rows = [
        [sum((e * at_a[i][j] / values[i] for i, e in exps), flint.fmpq(0)) for j in range(total)]
        for exps in prep.exponents
    ]
    image = [
        [sum((r[j] * v[j] for j in range(total)), flint.fmpq(0)) for v in tangent] for r in log_rows
    ]
    if not image or not tangent:
        return 0
    return _rank(image, len(tangent))


def _rank(rows: list, ncols: int) -> int:
    return int(flint.fmpq_mat(len(rows), ncols, [v for r in rows for v in r]).rank())
