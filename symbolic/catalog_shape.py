r"""Membership on views of the catalog's shape, and kernel derivations at an exact point.

Two exact tools of :func:`viewinv.symbolic.membership.express` that need no
expanded kernel templates (so they work on a model counted on jets, whose
one-point kernel is too large to expand symbolically).

**Kernel derivations at a point.**  Let a view measure ``k <= n`` functions
:math:`h(p, u)` of a point's ``n`` coordinates (Eq. 11) and let
:math:`J_p, J_c` be their Jacobians by the point and by the ``m`` unknowns.
Where :math:`J_p` has full row rank ``k`` (generically, once it has at one
point) on some ``k`` pivot columns, for every unknown ``a`` the derivation

.. math:: E_a = \partial/\partial a + \sum_i \delta p_i \cdot \partial/\partial p_i,
   \qquad J_p(p_i, u) \, \delta p_i = -J_c(p_i, u) \, e_a

with :math:`\delta p_i` solved on the pivot columns and 0 on the others
(Cramer's rule on the pivot minor: rational in ``p, u``), and for every
free coordinate ``c`` of every point the local :math:`D_c` (1 on ``c``, the
pivot coordinates solved from :math:`J_p \delta p = 0`, no part on the
unknowns), kill every measurement of every point identically.  They span
the view's whole kernel (the ``d``-point Jacobian has full row rank ``dk``,
so its kernel has dimension ``dn + m - dk``, and they are that many,
independent), and the catalog part of :math:`E_a` is the infinitesimal
action of the unknowns.  So a non-zero value on ``f`` proves that ``f`` is
not a function of the view's measurements, hence not an invariant; it is
shown by the exact rational value at an explicit integer point (the
motions solved there in exact rationals, on the same pivots, which are the
values of the rational ones since the pivot minor is non-zero there, and
:math:`J_p \delta p_i + J_c e_a = 0` re-checked there).

**Views of the catalog's shape.**  When moreover some rational value
:math:`u_{id}` of the unknowns gives :math:`h(p, u_{id}) = p` identically
(up to the order of the measurements; checked exactly), a measured form
``F`` of an invariant ``f`` has :math:`F(h(p, u)) = f(p)` for every ``u``,
so :math:`F(p) = f(p)` at :math:`u = u_{id}`: the only possible measured form
is ``f`` with every coordinate replaced by its measurement.  The caller
proves it (:func:`~viewinv.symbolic.lower.prove_invariance`, exact); when it
does not prove, ``f`` is not invariant, and :func:`view_witness` shows two
views of one catalog (:math:`u_{id}` and another rational ``u``) on which
``F`` differs.  :math:`u_{id}` is searched among small-integer vectors
(entries 0 and 1, then -1, 0, 1), modulo a prime first and then exactly.
"""

import functools
import itertools
import random
from dataclasses import dataclass
from fractions import Fraction

import flint
import sympy

from .flintfield import FlintRational, flint_context, to_flint
from .model import point_symbol
from .rank import PRIME, CompiledRational, EvaluationError
from .scenario import measurement_symbol, slot_symbol

__all__ = [
    "VANISHING_POINTS",
    "PointDerivation",
    "ViewWitness",
    "catalog_form",
    "identity_unknowns",
    "in_coordinate_order",
    "point_derivations",
    "view_witness",
]

#: At most this many candidate vectors are tried for :math:`u_{id}`.
_MAX_IDENTITY_TRIES = 6561
#: Integer points tried (for a derivation's value, a view witness).
_POINT_TRIES = 8
#: Points where every derivation of a view is defined and vanishes on ``f`` before giving up.
VANISHING_POINTS = 3


def _fraction(value) -> Fraction:
    return Fraction(int(value.p), int(value.q))


def _evaluate(rational, values) -> Fraction | None:
    """A flint rational function's exact value at ``values`` (None where its denominator vanishes)."""
    args = [flint.fmpq(v.numerator, v.denominator) for v in values]
    den = rational.den(*args)
    if den == 0:
        return None
    return _fraction(rational.num(*args)) / _fraction(den)


def _rational_value(expr: sympy.Expr, point: dict) -> Fraction | None:
    value = expr.xreplace({s: sympy.Rational(v.numerator, v.denominator) for s, v in point.items()})
    if value.has(sympy.zoo, sympy.nan) or not value.is_Rational:
        return None
    return Fraction(int(value.p), int(value.q))


def _square(view, coords) -> bool:
    return len(view.measurements) == len(coords)


def _match(values: list[int], coordinate_values: list[int]) -> tuple[int, ...] | None:
    """The coordinate each measurement equals (a permutation), or None."""
    order = []
    for v in values:
        hits = [c for c, w in enumerate(coordinate_values) if w == v]
        if len(hits) != 1:
            return None
        order.append(hits[0])
    return tuple(order) if sorted(order) == list(range(len(order))) else None


def _candidate_levels(m: int):
    """The vectors of 0s and 1s, then those with a -1 (each level only within the limit)."""
    if 2**m <= _MAX_IDENTITY_TRIES:
        yield itertools.product((0, 1), repeat=m)
    if 3**m <= _MAX_IDENTITY_TRIES:
        yield (u for u in itertools.product((0, 1, -1), repeat=m) if -1 in u)


def in_coordinate_order(view, order) -> list[sympy.Expr]:
    """A view's measurements reordered by ``order`` (of :func:`identity_unknowns`): the one equal to coordinate ``c`` at the identity in place ``c``."""
    out = [None] * len(order)
    for j, c in enumerate(order):
        out[c] = view.measurements[j]
    return out


@functools.lru_cache(maxsize=32)
def identity_unknowns(view, coords, *, seed: int = 0, prime: int = PRIME):
    """A rational value of the unknowns at which the view measures the point itself.

    Returns ``(u_id, order)`` with ``u_id`` a tuple of ``(unknown, Integer)``
    and ``order[j]`` the coordinate that measurement ``j`` equals there
    (checked exactly: the measurement with ``u_id`` substituted, minus that
    coordinate, cancels to 0), or None (not of the catalog's shape, or no
    small-integer ``u_id``).
    """
    if not _square(view, coords):
        return None
    gens = (*coords, *view.unknowns)
    compiled = [CompiledRational.compile(m, gens) for m in view.measurements]
    rng = random.Random(seed)
    p = [rng.randrange(1, prime) for _ in coords]
    for level in _candidate_levels(len(view.unknowns)):
        found = []
        for u in level:
            try:
                values = [f.at(p + [x % prime for x in u], prime) for f in compiled]
            except EvaluationError:
                continue
            order = _match(values, p)
            if order is not None:
                found.append((order != tuple(range(len(order))), u, order))
        for _, u, order in sorted(found):  # the measurements in the coordinates' order first
            sub = {a: sympy.Integer(x) for a, x in zip(view.unknowns, u, strict=True)}
            if all(
                sympy.cancel(m.xreplace(sub) - coords[c]) == 0
                for m, c in zip(view.measurements, order, strict=True)
            ):
                return tuple(sub.items()), order
    return None


def _factored(expr: sympy.Expr) -> sympy.Expr:
    """``expr`` as a product of powers of its irreducible factors (flint; the same function).

    The measurement model is substituted factor by factor when the form is
    proven, much faster than into an expanded numerator.
    """
    gens = sorted(expr.free_symbols, key=str)
    if not gens:
        return expr
    ctx = flint_context(gens)
    value = to_flint(expr, ctx, gens)
    one = ctx.constant(1)
    out = sympy.Integer(1)
    for poly, sign in ((value.num, 1), (value.den, -1)):
        content, factors = poly.factor()
        out *= sympy.Rational(int(content.p), int(content.q)) ** sign
        for factor, k in factors:
            out *= FlintRational(factor, one).to_sympy(gens) ** (sign * k)
    return out


def catalog_form(catalog: sympy.Expr, coords, arity: int, order) -> sympy.Expr:
    """``catalog`` (in slot symbols) with every coordinate replaced by the measurement equal to it.

    Factored (:func:`_factored`): the same rational function.
    """
    catalog = _factored(catalog)
    to_measurement = {
        slot_symbol(coords[c], s): measurement_symbol(j + 1, s)
        for s in range(arity)
        for j, c in enumerate(order)
    }
    return catalog.xreplace(to_measurement)


@dataclass(frozen=True)
class PointDerivation:
    r"""A kernel derivation of one view not killing ``f``, at an explicit point.

    ``direction`` is the unknown ``a`` of :math:`E_a` (``on_point`` None) or,
    for a local derivation (a vector of :math:`\ker J_p` acting on point
    ``on_point`` alone), the coordinate moved with coefficient 1.  ``free``
    names the coordinates of each point whose coefficient is 0 (the others
    are solved); ``point`` gives the used points' coordinates and the view's
    unknowns (integers); ``value`` is the derivation of ``f`` there (exact,
    non-zero).
    """

    view: int  # 1-based
    direction: str
    on_point: int | None
    free: tuple[tuple[str, ...], ...]
    point: tuple[tuple[str, Fraction], ...]
    value: Fraction

    @property
    def name(self) -> str:
        if self.on_point is None:
            return f"E_{self.direction} of view {self.view}"
        return f"D_{self.direction} on point {self.on_point} of view {self.view}"

    def description(self) -> str:
        """What the derivation is, in words (the reason of a False answer)."""
        zero = sorted({c for free in self.free for c in free})
        fixed = f", the motion of {', '.join(zero)} 0" if zero else ""
        if self.on_point is None:
            return (
                f"d/d{self.direction} plus, on every point, the catalog motion dp with "
                f"J_p dp = -J_c e_{self.direction}{fixed}: it keeps every measurement"
            )
        return (
            f"d/d{self.direction} on point {self.on_point} plus the motion of its other "
            f"coordinates in ker J_p{fixed}: it keeps every measurement"
        )


def _jacobians(view, coords):
    gens = (*coords, *view.unknowns)
    ctx = flint_context(gens)
    funcs = [to_flint(m, ctx, gens) for m in view.measurements]
    return [[f.derivative(i) for i in range(len(gens))] for f in funcs]


def _column(matrix, j):
    """Minus column ``j`` of ``matrix``, as a one-column matrix."""
    return flint.fmpq_mat([[-matrix[i, j]] for i in range(matrix.nrows())])


def _directions(blocks, n_unknowns):
    """The view's kernel vectors at the point: ``(direction, point slot or None, motions)``.

    ``motions[s]`` is the motion of slot ``s``'s coordinates (or None: 0).
    First one per unknown (:math:`E_a`), then one per free coordinate of each point.
    """
    for a in range(n_unknowns):
        yield a, None, [_motion(jp, _column(jc, a), pivots) for jp, jc, pivots in blocks]
    for s, (jp, _, pivots) in enumerate(blocks):
        for c in range(jp.ncols()):
            if c not in pivots:
                motion = _motion(jp, _column(jp, c), pivots)
                motion[c] = Fraction(1)
                yield c, s, [motion if t == s else None for t in range(len(blocks))]


def point_derivations(f, model, used, *, seed: int = 0):
    """A :class:`PointDerivation` for ``f``, or None; and how many derivations vanished on ``f``.

    Tries every view with at most as many measurements as coordinates whose
    :math:`J_p` has full row rank at the drawn point (then the derivations
    below are values of kernel derivations, rational by Cramer's rule on the
    pivot minor), every unknown and every free coordinate, at up to
    :data:`_POINT_TRIES` integer points, until :data:`VANISHING_POINTS`
    points where all of a view's derivations are defined and vanish on ``f``.
    The count returned with None (the derivations that vanished so, at that
    many points) says what was checked: evidence, not a proof, that they
    kill ``f``.
    """
    coords = model.coordinates
    n = len(coords)
    rng = random.Random(seed)
    symbols = [point_symbol(c, i - 1) for i in used for c in coords]
    f_flint = to_flint(f, flint_context(symbols), symbols)
    grad = [f_flint.derivative(j) for j in range(len(symbols))]
    checked = 0
    for v, view in enumerate(model.scenario.views):
        if len(view.measurements) > n:
            continue
        jac = _jacobians(view, coords)
        vanished, count = 0, 0
        for _ in range(_POINT_TRIES):
            p = [Fraction(rng.randint(-9, 9)) for _ in symbols]
            u = [Fraction(rng.randint(-9, 9)) for _ in view.unknowns]
            df = [_evaluate(g, p) for g in grad]
            blocks = [_blocks(jac, p[s * n : (s + 1) * n] + u, n) for s in range(len(used))]
            if None in df or None in blocks:
                continue
            count = 0
            for direction, slot, motions in _directions(blocks, len(view.unknowns)):
                count += 1
                value = sum(
                    (
                        g * dp
                        for s, motion in enumerate(motions)
                        if motion is not None
                        for g, dp in zip(df[s * n : (s + 1) * n], motion, strict=True)
                    ),
                    Fraction(0),
                )
                if value != 0:
                    shown = tuple((str(s), x) for s, x in zip(symbols, p, strict=True))
                    shown += tuple((str(s), x) for s, x in zip(view.unknowns, u, strict=True))
                    free = tuple(
                        tuple(
                            str(coords[c])
                            for c in range(n)
                            if c not in pivots and (slot is None or c != direction)
                        )
                        if slot in (None, t)
                        else ()
                        for t, (_, _, pivots) in enumerate(blocks)
                    )
                    return PointDerivation(
                        v + 1,
                        str(view.unknowns[direction] if slot is None else coords[direction]),
                        None if slot is None else used[slot],
                        free,
                        shown,
                        value,
                    ), checked
            vanished += 1  # every derivation of this view vanishes at a point where all are defined
            if vanished == VANISHING_POINTS:
                break
        checked += count if vanished else 0
    return None, checked


def _pivots(jp) -> tuple[int, ...] | None:
    """Columns of ``jp`` on which it has full row rank (greedy, leftmost), or None."""
    pivots: list[int] = []
    for c in range(jp.ncols()):
        trial = [*pivots, c]
        sub = flint.fmpq_mat([[jp[i, j] for j in trial] for i in range(jp.nrows())])
        if sub.rank() == len(trial):
            pivots = trial
    return tuple(pivots) if len(pivots) == jp.nrows() else None


def _blocks(jac, values, n):
    """``(J_p, J_c, pivots)`` at ``values`` (flint matrices), or None (undefined, or low rank)."""
    rows = [[_evaluate(e, values) for e in row] for row in jac]
    if any(x is None for row in rows for x in row):
        return None
    to_q = [[flint.fmpq(x.numerator, x.denominator) for x in row] for row in rows]
    k = len(to_q)
    jp = flint.fmpq_mat(k, n, [x for row in to_q for x in row[:n]])
    pivots = _pivots(jp)
    if pivots is None:
        return None
    m = len(to_q[0]) - n
    return jp, flint.fmpq_mat(k, m, [x for row in to_q for x in row[n:]]), pivots


def _motion(jp, rhs, pivots) -> list[Fraction]:
    r"""The motion :math:`\delta p` with :math:`J_p \delta p` = ``rhs``, 0 off the pivots (re-checked)."""
    k, n = jp.nrows(), jp.ncols()
    block = flint.fmpq_mat([[jp[i, j] for j in pivots] for i in range(k)])
    solved = block.solve(rhs)
    motion = [Fraction(0)] * n
    for t, c in enumerate(pivots):
        motion[c] = _fraction(solved[t, 0])
    residual = [
        sum((_fraction(jp[i, j]) * motion[j] for j in range(n)), Fraction(0)) - _fraction(rhs[i, 0])
        for i in range(k)
    ]
    if any(r != 0 for r in residual):  # pragma: no cover - exact solve
        raise AssertionError("the catalog motion does not keep the measurements")
    return motion


@dataclass(frozen=True)
class ViewWitness:
    """Two views of one catalog on which the only possible measured form ``F`` differs.

    ``identity`` is :math:`u_{id}` (there ``F`` is the expression, ``value_identity``),
    ``other`` another integer value of the unknowns (``value_other``); ``catalog``
    the points' integer coordinates.
    """

    view: int  # 1-based
    catalog: tuple[tuple[str, Fraction], ...]
    identity: tuple[tuple[str, int], ...]
    other: tuple[tuple[str, int], ...]
    value_identity: Fraction
    value_other: Fraction


def view_witness(f, form, view, v, coords, used, identity, *, seed: int = 0):
    """A :class:`ViewWitness` for the measured form ``form`` of ``f`` (None if none was found)."""
    gens = (*coords, *view.unknowns)
    ctx = flint_context(gens)
    funcs = [to_flint(m, ctx, gens) for m in view.measurements]
    rng = random.Random(seed)
    u_id = [Fraction(int(x)) for _, x in identity]
    for _ in range(_POINT_TRIES):
        point = {point_symbol(c, i - 1): Fraction(rng.randint(-9, 9)) for i in used for c in coords}
        u = [Fraction(rng.randint(-9, 9)) for _ in view.unknowns]
        values = []
        for unknowns in (u_id, u):
            measured = {}
            for s, i in enumerate(used):
                p = [point[point_symbol(c, i - 1)] for c in coords]
                for j, g in enumerate(funcs):
                    measured[measurement_symbol(j + 1, s)] = _evaluate(g, p + unknowns)
            values.append(None if None in measured.values() else _rational_value(form, measured))
        a, b = values
        if a is not None and b is not None and a != b:
            if a != _rational_value(f, point):  # pragma: no cover - u_id is checked exactly
                raise AssertionError("the measured form at u_id is not the expression")
            return ViewWitness(
                v + 1,
                tuple((str(s), x) for s, x in point.items()),
                tuple((str(s), int(x)) for s, x in identity),
                tuple((str(s), int(x)) for s, x in zip(view.unknowns, u, strict=True)),
                a,
                b,
            )
    return None
