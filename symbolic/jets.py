r"""The Lie closure on jets: templates as truncated Taylor series at the point, modulo a prime.

Why.  :mod:`viewinv.symbolic.closure` expands every template and bracket as
a rational function.  For large measurement models (a conic seen through
an unknown homography: five coordinates, eight unknowns) the one-point
kernel alone does not finish, and for small dense ones the brackets grow
with every round.  The certificate needs neither expansion: only the
*values* of the templates at one explicit point modulo a prime.  A bracket's
value needs the first derivatives of its arguments there, a bracket of
brackets second derivatives, and so on; so every template is carried as its
Taylor series at the point, truncated at the degree the brackets still need
(:mod:`viewinv.symbolic.series`).

The templates are the same as the symbolic engine's (:mod:`viewinv.symbolic.model`),
computed from the series of the measurements at each catalog point
:math:`(p_i, c)` instead of as rational functions:

* the Jacobian :math:`[J_p \mid J_c]` of a view's measurements, as series;
* pivot columns :math:`P` of :math:`J_p` (those of its reduced echelon form
  at the first point, checked invertible at every point), the other
  coordinates free;
* **local** templates, one per free coordinate :math:`f`: 1 on :math:`f`,
  0 on the other free ones, :math:`-J_P^{-1} J_f` on the pivots (a basis of
  :math:`\ker J_p`, Eq. 17);
* **global** templates :math:`E_a`: 1 on the unknown :math:`a` and
  :math:`-J_P^{-1} J_c e_a` on the pivots;
* :math:`\partial/\partial a` for every unknown (:math:`\mathrm{Der}_{K_2}`);
* brackets :math:`[X, Y]_k = \sum_j X_j \, \partial_j Y_k - Y_j \, \partial_j X_k`
  on the series; each level loses one degree of the truncation, which is
  raised (and the series recomputed) when a deeper bracket is asked for.

Soundness.  Each template is a rational field that kills its view's
measurements (or the catalog); its series coefficients modulo the prime are
the reductions of the true rational coefficients, because every division
checks that its divisor's constant term is not 0 modulo the prime (else
the point is redrawn).  The rank modulo the prime of the values of such
fields at the point is at most their rank over :math:`\mathbb{Q}` there,
hence at most the generic rank of the Lie algebra: :math:`N - \text{rank}`
is a certified upper bound, as on the symbolic path (the block structure
and the stopping rule are those of :mod:`viewinv.symbolic.closure`).
The pivot choice may differ from one catalog point to the next; every
column is still the value of a field of the algebra.

Scope.  Every view's measurements must be independent functions of the
point (rank of :math:`J_p` equal to their number); views with redundant
measurements are left to the symbolic engine (:class:`JetsNotApplicable`).
"""

import functools
import random
from dataclasses import dataclass, field

import flint
import numpy as np
import sympy

from viewinv.errors import ViewinvError

from .closure import (
    Closure,
    ClosureStep,
    EvaluationPoint,
    IncrementalRank,
    _Columns,
    bracket_rounds,
    columns_rank,
)
from .expr import fold_rational
from .jacobian import JacobianBound
from .model import GLOBAL, LOCAL, view_label
from .rank import EvaluationError
from .scenario import Scenario
from .series import SeriesRing

__all__ = ["JetClosure", "JetField", "JetsNotApplicable", "jet_closure", "jet_first_order_bound"]

_MAX_TRIES = 8


class JetsNotApplicable(ViewinvError):
    """The model is outside the jet engine's scope (redundant measurements, not rational)."""


@dataclass(frozen=True, eq=False)
class JetField:
    """A template of the jet closure: where it comes from, not its expansion.

    ``recipe`` is ``("generator", k)`` or ``("bracket", a, b)``; ``depth`` is
    0 for a generator and one more than its deeper argument for a bracket
    (the number of derivatives its value needs).
    """

    name: str
    kind: str
    origin: str
    depth: int
    recipe: tuple = field(repr=False)


@dataclass(frozen=True)
class JetClosure(Closure):
    r"""The closed set of templates of the jet engine and its certified rank.

    As :class:`~viewinv.symbolic.closure.Closure` (``basis`` holds
    :class:`JetField` s); ``order`` is the truncation degree of the
    generators' series that the deepest bracket needed.
    """

    order: int = 1


def _series_of(expr, ring: SeriesRing, index: dict, base, cache: dict):
    """The series of a rational sympy expression at the base points (walking its tree once)."""

    def symbol(s):
        if s not in index:
            raise ViewinvError(f"symbol {s} is not among the model's symbols")
        j = index[s]
        return ring.variable(j, [b[j] for b in base])

    def rational(q):
        p = ring.prime
        if int(q.q) % p == 0:
            raise EvaluationError(f"the coefficient {q} has a denominator divisible by {p}")
        return ring.constant([int(q.p) * pow(int(q.q), -1, p)] * len(base))

    return fold_rational(
        expr,
        symbol=symbol,
        rational=rational,
        add=lambda parts: functools.reduce(ring.add, parts),
        mul=lambda parts: functools.reduce(ring.mul, parts),
        power=ring.power,
        cache=cache,
        otherwise=lambda e: JetsNotApplicable(f"not a rational function: {e}"),
    )


def _pivots(matrix: list[list[int]], p: int) -> list[int]:
    """Pivot columns of the reduced row echelon form of an integer matrix mod ``p``."""
    rows, cols = len(matrix), len(matrix[0])
    reduced, rank = flint.nmod_mat(rows, cols, [v for r in matrix for v in r], p).rref()
    out = []
    for r in range(rank):
        out.append(next(c for c in range(cols) if int(reduced[r, c]) != 0))
    return out


def _solve(ring: SeriesRing, A: list[list], rhs: list[list]) -> list[list]:
    """Solve ``A X = rhs`` over the series ring (Gauss-Jordan; pivots invertible at every point)."""
    k = len(A)
    A = [list(row) for row in A]
    rhs = [list(row) for row in rhs]
    for c in range(k):
        r = next((r for r in range(c, k) if all(int(v) for v in A[r][c][:, 0])), None)
        if r is None:
            raise EvaluationError("the pivot block of J_p is singular at a catalog point")
        A[c], A[r] = A[r], A[c]
        rhs[c], rhs[r] = rhs[r], rhs[c]
        inv = ring.inverse(A[c][c])
        A[c] = [ring.mul(inv, e) for e in A[c]]
        rhs[c] = [ring.mul(inv, e) for e in rhs[c]]
        for i in range(k):
            if i != c:
                f = A[i][c]
                A[i] = [ring.sub(x, ring.mul(f, y)) for x, y in zip(A[i], A[c], strict=True)]
                rhs[i] = [ring.sub(x, ring.mul(f, y)) for x, y in zip(rhs[i], rhs[c], strict=True)]
    return rhs


class JetAlgebra:
    """Generators and brackets of a scenario as series at the points of an :class:`EvaluationPoint`.

    ``order`` is the depth of bracket the series support; :meth:`components`
    recomputes them at a larger order when a deeper bracket asks for it.
    """

    def __init__(self, scenario: Scenario, point: EvaluationPoint, order: int = 1, base=None):
        self.scenario = scenario
        self.point = point
        self.coordinates = scenario.coordinates
        self.unknowns = scenario.unknowns
        self.symbols = self.coordinates + self.unknowns
        self.n_p = len(self.coordinates)
        # The base points (coordinates, then unknowns): the point's catalog points by default;
        # the first-order bound passes every (point, sampled unknowns) pair at once.
        if base is None:
            base = [coords + point.unknowns for coords in point.coordinates]
        self.base = [tuple(b) for b in base]
        self.generators = self._generator_fields()
        self._columns: dict[int, tuple[JetField, _Columns]] = {}
        self._set_order(order)

    def _generator_fields(self) -> list[JetField]:
        out: list[JetField] = []
        n_views = len(self.scenario.views)
        for v, view in enumerate(self.scenario.views):
            n_local = self.n_p - len(view.measurements)
            if n_local < 0:
                raise JetsNotApplicable(
                    f"view {v + 1} has more measurements than coordinates (redundant)"
                )
            label = view_label(v, n_views)
            origin = f"ker J (view {v + 1})"
            for j in range(n_local):
                name = f"D{label}" if n_local == 1 else f"D{label}_{chr(ord('a') + j)}"
                out.append(JetField(name, LOCAL, origin, 0, ("generator", len(out), v, "local", j)))
            for a in view.unknowns:
                out.append(JetField(f"E_{a}", GLOBAL, origin, 0, ("generator", len(out), v, a)))
        for a in self.unknowns:
            out.append(JetField(f"d/d{a}", GLOBAL, "Der over K2", 0, ("d/d", len(out), a)))
        return out

    # -- series --------------------------------------------------------
    def _set_order(self, order: int) -> None:
        self.order = order
        # One degree more than the templates need: the Jacobian is a derivative.
        self.ring = SeriesRing(len(self.symbols), order + 1, self.point.prime)
        self._memo: dict[int, tuple[JetField, np.ndarray]] = {}
        self._gradients: dict[int, tuple[JetField, np.ndarray]] = {}
        self._view_fields = [self._view_series(v) for v in range(len(self.scenario.views))]

    def _view_series(self, v: int) -> tuple[list, list]:
        """Components of view ``v``'s local templates and of its E_a (over every symbol)."""
        ring, view = self.ring, self.scenario.views[v]
        index = {s: k for k, s in enumerate(self.symbols)}
        cache: dict = {}
        u = [_series_of(sympy.sympify(m), ring, index, self.base, cache) for m in view.measurements]
        J = [[ring.derivative(ui, j) for j in range(len(self.symbols))] for ui in u]
        p = self.point.prime
        first = [[int(J[r][j][0, 0]) for j in range(self.n_p)] for r in range(len(u))]
        pivots = _pivots(first, p)
        if len(pivots) < len(u):
            raise JetsNotApplicable(
                f"view {v + 1}: its measurements are not independent functions of the point at "
                "the evaluation point (redundant measurements)"
            )
        free = [j for j in range(self.n_p) if j not in pivots]
        unknown_columns = [index[a] for a in view.unknowns]
        A = [[J[r][j] for j in pivots] for r in range(len(u))]
        rhs = [[ring.neg(J[r][j]) for j in free + unknown_columns] for r in range(len(u))]
        X = _solve(ring, A, rhs)
        fields = []
        for col, var in enumerate(free + unknown_columns):
            comps = self._zero_field()
            comps[var, :, 0] = 1
            for t, c in enumerate(pivots):
                comps[c] = X[t][col]
            fields.append(comps)
        return fields[: len(free)], fields[len(free) :]

    def _zero_field(self) -> np.ndarray:
        return np.zeros((len(self.symbols), len(self.base), self.ring.size), dtype=self.ring.dtype)

    def components(self, f: JetField) -> np.ndarray:
        """The series of ``f``'s coefficients, ``(symbols, points, monomials)``.

        Valid to degree ``order - depth``; coefficients above are 0 or not known.
        """
        if f.depth > self.order:
            self._set_order(f.depth + 1)
        key = id(f)
        if key not in self._memo:
            self._memo[key] = (f, self._compute(f))
        return self._memo[key][1]

    def _gradient(self, f: JetField) -> np.ndarray:
        """``d f_k / d v_j`` as ``(k, j, points, monomials)``, once per field (every bracket uses it)."""
        comps = self.components(f)
        key = id(f)
        if key not in self._gradients:
            self._gradients[key] = (f, self.ring.gradient(comps))
        return self._gradients[key][1]

    def _compute(self, f: JetField) -> np.ndarray:
        kind = f.recipe[0]
        if kind == "bracket":
            return self._bracket(f.recipe[1], f.recipe[2], self.order - f.depth)
        if kind == "d/d":
            comps = self._zero_field()
            comps[self.symbols.index(f.recipe[2]), :, 0] = 1
            return comps
        _, _, v, what, *rest = f.recipe
        locals_, globals_ = self._view_fields[v]
        if what == "local":
            return locals_[rest[0]]
        return globals_[self.scenario.views[v].unknowns.index(what)]

    def _bracket(self, a: JetField, b: JetField, degree: int) -> np.ndarray:
        r""":math:`[X, Y]_k = \sum_j X_j \partial_j Y_k - Y_j \partial_j X_k` on the series.

        Only the coefficients of degree <= ``degree`` (those the bracket's depth
        leaves valid) are computed; every ``(k, j)`` product at once.
        """
        ring, p = self.ring, self.point.prime
        X, Y = self.components(a), self.components(b)
        if degree == 0:
            # Values only: d_j Y_k at the point is Y_k's coefficient of v_j (monomial 1 + j).
            n = len(self.symbols)
            out = np.zeros_like(X)
            forward = (Y[:, :, 1 : 1 + n] * X[:, :, 0].T[None] % p).sum(axis=2)
            backward = (X[:, :, 1 : 1 + n] * Y[:, :, 0].T[None] % p).sum(axis=2)
            out[:, :, 0] = (forward - backward) % p
            return out
        forward = ring.mul(X[None], self._gradient(b), degree)  # X_j d_j Y_k: (k, j, B, M)
        backward = ring.mul(Y[None], self._gradient(a), degree)
        return (forward.sum(axis=1) - backward.sum(axis=1)) % p

    def columns(self, f: JetField) -> _Columns:
        """The template's values at every catalog point (degree 0 of its series), cached.

        A value does not depend on the truncation, so the cache outlives a change of order.
        """
        key = id(f)
        if key not in self._columns:
            comps = self.components(f)[:, :, 0]
            per_point = [[int(v) for v in comps[: self.n_p, i]] for i in range(len(self.base))]
            # Coefficients on the unknowns depend on the unknowns only: equal at every point.
            shared = [int(v) for v in comps[self.n_p :, 0]] if f.kind == GLOBAL else []
            self._columns[key] = (f, _Columns(per_point, shared))
        return self._columns[key][1]


def _draw(scenario: Scenario, d: int, seed: int, prime: int, order: int = 1):
    for attempt in range(_MAX_TRIES):
        point = EvaluationPoint.draw(
            len(scenario.coordinates), len(scenario.unknowns), d, seed + attempt, prime
        )
        try:
            return JetAlgebra(scenario, point, order)
        except EvaluationError:
            continue
    raise EvaluationError(f"no point without a vanishing denominator in {_MAX_TRIES} draws")


def jet_closure(scenario: Scenario, d: int, *, seed: int = 0, prime: int) -> JetClosure:
    """The Lie closure of the scenario's kernel derivations on jets, ranked at one point.

    Parameters
    ----------
    scenario : Scenario
        Every view with independent measurements (else :class:`JetsNotApplicable`).
    d : int
        Number of points.
    seed, prime : int
        The evaluation point is drawn from ``seed``; everything is modulo ``prime``.

    Examples
    --------
    >>> from viewinv.symbolic.presets import get_preset
    >>> c = jet_closure(get_preset("line"), 3, prime=3037000493)
    >>> c.n_variables - c.rank, c.brackets_needed
    (3, ('[D, d/dr]',))
    """
    jets = _draw(scenario, d, seed, prime)
    n_p, n_u = len(scenario.coordinates), len(scenario.unknowns)
    steps: list[ClosureStep] = []
    basis: list[JetField] = []
    rank = 0

    def rank_of(fields, extra=()):
        return columns_rank(
            [(f.kind, jets.columns(f)) for f in fields] + list(extra), n_p, n_u, jets.point
        )

    tracker = IncrementalRank(n_p, n_u, d, jets.point.prime)

    def consider(name: str, kind: str, origin: str, f: JetField) -> bool:
        nonlocal rank
        kept = tracker.add(f.kind, jets.columns(f))
        if kept:
            basis.append(f)
            rank = tracker.rank
        steps.append(ClosureStep(name, kind, origin, rank, kept))
        return kept

    for g in jets.generators:
        consider(g.name, g.kind, g.origin, g)
    kept_generators = list(basis)

    def bracket(a: JetField, b: JetField) -> JetField:
        kind = GLOBAL if a.kind == GLOBAL and b.kind == GLOBAL else LOCAL
        name = f"[{a.name}, {b.name}]"
        return JetField(name, kind, name, max(a.depth, b.depth) + 1, ("bracket", a, b))

    n_vars = len(scenario.unknowns) + d * n_p
    rounds, needed, closed = bracket_rounds(basis, n_vars, lambda: rank, bracket, consider)
    rank = rank_of(basis)
    first_order = rank_of(kept_generators)
    return JetClosure(
        tuple(basis),
        tuple(steps),
        rank,
        first_order,
        rounds,
        jets.point,
        n_vars,
        tuple(needed),
        closed,
        order=jets.order,
    )


def jet_first_order_bound(
    scenario: Scenario, d: int, *, seed: int, prime: int, samples: int
) -> JacobianBound:
    """The second method's bound (:mod:`viewinv.symbolic.jacobian`) from jets of degree 0.

    The coordinate parts of the kernel templates at ``samples`` values of
    the unknowns, stacked, exactly as :func:`~viewinv.symbolic.jacobian.jacobian_bound`
    does with the symbolic templates.
    """
    n_p, n_c = len(scenario.coordinates), len(scenario.unknowns)
    for attempt in range(_MAX_TRIES):
        rng = random.Random(seed + attempt)
        base = EvaluationPoint.draw(n_p, n_c, d, rng.randrange(2**32), prime)
        values = [tuple(rng.randrange(1, prime) for _ in range(n_c)) for _ in range(samples)]
        try:
            # Every sample's catalog points in one batch of base points (sample-major).
            jets = JetAlgebra(
                scenario,
                base,
                0,
                base=[coords + c for c in values for coords in base.coordinates],
            )
            kernel = [f for f in jets.generators if f.origin.startswith("ker J")]
            columns = [
                (f.kind, _Columns(jets.columns(f).per_point[s * d : (s + 1) * d], []))
                for s in range(samples)
                for f in kernel
            ]
        except EvaluationError:
            continue
        rank = columns_rank(columns, n_p, 0, base)
        return JacobianBound(n_p * d - rank, rank, samples, n_p * d, prime, seed + attempt)
    raise EvaluationError(f"no point without a vanishing denominator in {_MAX_TRIES} draws")
