r"""Exact one-point kernel algebra, fraction-free, in python-flint polynomials.

The kernel derivations of a view (:mod:`viewinv.symbolic.model`) need, for
the one-point Jacobian :math:`[J_p \mid J_c]` of its measurements, the rank
of :math:`J_p`, a basis of :math:`\ker J_p`, the conditions that the
dependent rows put on the unknowns, and particular solutions of
:math:`J_p \, \delta p = -J_c \, e`.  All of it is computed here without
solving over a fraction field:

* every row is multiplied by the lcm of its denominators (this changes
  neither the kernel nor which right-hand sides are solvable), so the
  entries are ``fmpq_mpoly`` polynomials;
* fraction-free Gaussian elimination (Bareiss) brings the rows to echelon
  form, pivoting on the coordinate columns only.  Every entry it produces is
  a minor of the input divided exactly by the previous pivot (Sylvester's
  identity); flint refuses an inexact division, so an algebra slip cannot
  pass silently.  A pivot is a non-zero *polynomial*, so the rank is the
  exact generic rank, not a rank at a point;
* the rows left without a pivot carry, on the unknowns' columns, the
  condition :math:`W J_c \, e = 0` (:math:`W` spanning the left null space
  of :math:`J_p`);
* solutions come from back substitution on the triangular pivot block, in
  reduced rational-function arithmetic (:class:`FlintRational`).

Everything is exact; the results are checked once more by the caller, which
applies every template to every measurement (an independent code path).
"""

import functools
from dataclasses import dataclass

import sympy

from .flintfield import FlintRational, flint_context, primitive_scale, to_flint

__all__ = ["OnePointKernel", "jacobian_terms", "one_point_kernel"]


@dataclass(frozen=True)
class OnePointKernel:
    r"""The one-point kernel data of one view, in sympy expressions.

    Attributes
    ----------
    n_measurements, rank : int
        The number of measurements :math:`k` and the generic rank of :math:`J_p`.
    local : tuple of tuples
        A basis of :math:`\ker J_p`, one vector over the coordinates each,
        scaled to coprime integer polynomials (first non-zero entry with a
        positive leading coefficient).
    globals_ : tuple of (sympy.Symbol, dict)
        One per basis vector :math:`e` of the admissible unknown directions
        :math:`U`: the free unknown it is named after (its coefficient is 1)
        and the coefficients of :math:`e \cdot \partial/\partial c + \delta p`.
    constraints : tuple of tuples
        The rows of :math:`W J_c` (one per dependent measurement), over the
        unknowns' columns; empty when the rows of :math:`J_p` are independent.
    n_constrained : int
        :math:`m - \dim U`: how many independent conditions the dependent
        rows put on the unknowns' directions, for every point at once.
    """

    n_measurements: int
    rank: int
    local: tuple[tuple[sympy.Expr, ...], ...]
    globals_: tuple[tuple[sympy.Symbol, dict], ...]
    constraints: tuple[tuple[sympy.Expr, ...], ...]
    n_constrained: int


def _poly_lcm(a, b):
    return a * (b / a.gcd(b))


def _polynomial_row(row: list[FlintRational], one) -> list:
    """The row times the lcm of its denominators, divided by the gcd of its entries."""
    den = functools.reduce(_poly_lcm, (e.den for e in row if not e.is_zero()), one)
    out = [e.num * (den / e.den) for e in row]
    nonzero = [e for e in out if not e.is_zero()]
    if nonzero:
        g = functools.reduce(lambda a, b: a.gcd(b), nonzero)
        if not g.is_one():
            out = [e / g for e in out]
    return out


def _echelon(rows: list[list], n_pivot_columns: int, one) -> tuple[list[list], list[int]]:
    """Fraction-free (Bareiss) row echelon form, pivots among the first columns.

    Returns the eliminated rows (rows ``len(pivots):`` are zero on the
    pivoting columns) and the pivot columns, leftmost first (the pivots of
    the reduced row echelon form).
    """
    A = [list(r) for r in rows]
    k = len(A)
    prev = one
    pivots: list[int] = []
    for col in range(n_pivot_columns):
        r = len(pivots)
        if r == k:
            break
        i = next((i for i in range(r, k) if not A[i][col].is_zero()), None)
        if i is None:
            continue
        A[r], A[i] = A[i], A[r]
        piv = A[r][col]
        for i in range(r + 1, k):
            a = A[i][col]
            A[i] = [(piv * x - a * y) / prev for x, y in zip(A[i], A[r], strict=True)]
        prev = piv
        pivots.append(col)
    return A, pivots


def _rational(poly, one) -> FlintRational:
    return FlintRational.make(poly, one)


def _back_substitute(A, pivots, rhs: list[FlintRational], one) -> list[FlintRational]:
    """Solve the triangular pivot block: ``sum_s A[t][pivots[s]] x_s = rhs_t``."""
    x: list[FlintRational] = [None] * len(pivots)  # type: ignore[list-item]
    for t in reversed(range(len(pivots))):
        acc = rhs[t]
        for s in range(t + 1, len(pivots)):
            entry = A[t][pivots[s]]
            if not entry.is_zero():
                acc = acc - _rational(entry, one) * x[s]
        x[t] = acc * _rational(A[t][pivots[t]], one).inverse()
    return x


def _kernel_vectors(A, pivots, columns: range, one) -> list[tuple[int, list[FlintRational]]]:
    """Basis of the kernel of the pivot rows on ``columns``: 1 at a free column, 0 at the others."""
    zero = _rational(one * 0, one)
    out = []
    for f in columns:
        if f in pivots:
            continue
        sol = _back_substitute(
            A, pivots, [_rational(-A[t][f], one) for t in range(len(pivots))], one
        )
        vec = [zero] * len(columns)
        vec[f - columns.start] = _rational(one, one)
        for t, c in enumerate(pivots):
            vec[c - columns.start] = sol[t]
        out.append((f, vec))
    return out


def _primitive(vec: list[FlintRational], one) -> list:
    """Scale a vector of rational functions to coprime integer polynomials (sign fixed)."""
    polys = _polynomial_row(vec, one)
    scale = primitive_scale(polys)
    return [p * scale for p in polys]


def _coefficient_rows(constraints, n: int, m: int, ctx) -> list[list]:
    r"""Split each condition row by monomials in the point's coordinates.

    A direction :math:`e \in \mathbb{Q}(c)^m` satisfies a row
    :math:`\sum_\alpha p^\alpha R_\alpha(c)` identically in :math:`p`
    exactly when :math:`R_\alpha \cdot e = 0` for every :math:`\alpha`.
    """
    out = []
    for row in constraints:
        groups: dict[tuple, list[dict]] = {}
        for j, entry in enumerate(row):
            for exps, coeff in entry.to_dict().items():
                key = tuple(exps[:n])
                vec = groups.setdefault(key, [{} for _ in range(m)])
                vec[j][(0,) * n + tuple(exps[n:])] = coeff
        out.extend([ctx.from_dict(d) for d in vec] for vec in groups.values())
    return out


def _jacobian_rows(measurements, coordinates, unknowns):
    """The one-point Jacobian's rows, denominators cleared (see the module docstring)."""
    gens = tuple(coordinates) + tuple(unknowns)
    ctx = flint_context(gens)
    one = ctx.constant(1)
    cache: dict = {}
    jac = []
    for u in measurements:
        f = to_flint(u, ctx, gens, cache)
        jac.append(_polynomial_row([f.derivative(i) for i in range(len(gens))], one))
    return jac, ctx, one


def jacobian_terms(measurements, coordinates, unknowns) -> int:
    """How many terms the rows of one view's one-point Jacobian have (denominators cleared).

    The size that the fraction-free elimination starts from: its entries
    grow as minors of these rows, so :func:`viewinv.symbolic.count.count_invariants`
    reads it to choose between expanding the kernel and the jet engine.
    """
    jac, _, _ = _jacobian_rows(measurements, coordinates, unknowns)
    return sum(len(e) for row in jac for e in row)


def one_point_kernel(
    measurements, coordinates: tuple[sympy.Symbol, ...], unknowns: tuple[sympy.Symbol, ...]
) -> OnePointKernel:
    r"""Rank, :math:`\ker J_p`, admissible unknown directions and their particular solutions.

    Parameters
    ----------
    measurements : sequence of sympy.Expr
        One view's measurements of one point (rational in ``coordinates`` and ``unknowns``).
    coordinates, unknowns : tuple of sympy.Symbol
        The point's coordinates :math:`p` and the view's unknowns :math:`c`.
    """
    gens = tuple(coordinates) + tuple(unknowns)
    n, m = len(coordinates), len(unknowns)
    jac, ctx, one = _jacobian_rows(measurements, coordinates, unknowns)
    A, pivots = _echelon(jac, n, one)
    rank = len(pivots)
    local = [_primitive(vec, one) for _, vec in _kernel_vectors(A, pivots, range(n), one)]
    conditions = [row[n:] for row in A[rank:] if any(not e.is_zero() for e in row[n:])]
    if conditions:
        R = [r for r in _coefficient_rows(conditions, n, m, ctx) if any(not e.is_zero() for e in r)]
        B, c_pivots = _echelon(R, m, one)
        directions = _kernel_vectors(B, c_pivots, range(m), one)
    else:
        c_pivots = []
        unit = _rational(one, one)
        zero = _rational(one * 0, one)
        directions = [(a, [unit if b == a else zero for b in range(m)]) for a in range(m)]
    globals_ = []
    for a, e in directions:
        rhs = []
        for t in range(rank):
            total = _rational(one * 0, one)
            for b in range(m):
                if not e[b].is_zero() and not A[t][n + b].is_zero():
                    total = total - _rational(A[t][n + b], one) * e[b]
            rhs.append(total)
        sol = _back_substitute(A, pivots, rhs, one)
        coeffs = {unknowns[b]: e[b].to_sympy(gens) for b in range(m) if not e[b].is_zero()}
        for t, c in enumerate(pivots):
            if not sol[t].is_zero():
                coeffs[coordinates[c]] = sol[t].to_sympy(gens)
        globals_.append((unknowns[a], coeffs))
    return OnePointKernel(
        n_measurements=len(measurements),
        rank=rank,
        local=tuple(tuple(FlintRational(p, one).to_sympy(gens) for p in vec) for vec in local),
        globals_=tuple(globals_),
        constraints=tuple(
            tuple(FlintRational(e, one).to_sympy(gens) for e in row) for row in conditions
        ),
        n_constrained=len(c_pivots),
    )
