r"""Exact comparisons that become :class:`~viewinv.proofs.certificate.Check` entries.

Why flint.  An identity :math:`f = g` of rational functions is proven by
reducing :math:`f - g` to a canonical quotient of coprime polynomials and
seeing a zero numerator.  :mod:`viewinv.symbolic.flintfield` does this with
python-flint's multivariate gcd, which stays fast on the camera-model
expressions (a symbolic calibration matrix times a Cayley rotation) where
:func:`sympy.cancel` can take minutes.  No evaluation and no floating point
is involved: a check passes exactly when the residual is the zero
polynomial.

Ranks over the fraction field use
:func:`viewinv.symbolic.rank.symbolic_rank` (sympy's ``DomainMatrix`` over
:math:`\mathbb{Q}(\ldots)`), derivations are compared with ``==`` on the
canonical sparse form of :class:`viewinv.symbolic.derivation.Derivation`.
"""

from collections.abc import Sequence

import sympy

from viewinv.errors import ClaimError
from viewinv.symbolic.derivation import Derivation
from viewinv.symbolic.flintfield import flint_context, to_flint
from viewinv.symbolic.rank import symbolic_rank

from .certificate import Check

__all__ = [
    "derivation_check",
    "field_name",
    "identity_check",
    "rank_check",
    "reduced",
    "residual",
    "value_check",
    "vector_identity_check",
]


def _symbols(*exprs) -> tuple[sympy.Symbol, ...]:
    free = set()
    for e in exprs:
        free |= sympy.sympify(e).free_symbols
    return tuple(sorted(free, key=lambda s: s.name))


def reduced(expr: sympy.Expr) -> sympy.Expr:
    """``expr`` as a reduced quotient of polynomials (canonical up to the ordering of terms)."""
    symbols = _symbols(expr)
    if not symbols:
        return sympy.cancel(sympy.sympify(expr))
    return to_flint(expr, flint_context(symbols), symbols).to_sympy(symbols)


def residual(lhs: sympy.Expr, rhs: sympy.Expr) -> sympy.Expr:
    """``lhs - rhs`` reduced exactly; it is ``0`` exactly when ``lhs = rhs`` as rational functions.

    Examples
    --------
    >>> x, y = sympy.symbols("x y")
    >>> residual((x**2 - y**2) / (x - y), x + y)
    0
    """
    diff = sympy.sympify(lhs) - sympy.sympify(rhs)
    symbols = _symbols(diff)
    if not symbols:
        return sympy.Rational(diff)
    red = to_flint(diff, flint_context(symbols), symbols)
    return sympy.Integer(0) if red.is_zero() else red.to_sympy(symbols)


def field_name(symbols: Sequence[sympy.Symbol]) -> str:
    """``"Q(x, y, z, r)"``: the fraction field over which a rank was computed."""
    return "Q(" + ", ".join(str(s) for s in symbols) + ")"


def _marked(formula: str, ok: bool, residuals) -> str:
    """A displayed formula, with the computed residual appended when the check failed."""
    if ok or not formula:
        return formula
    shown = ",\\ ".join(sympy.latex(r) for r in residuals)
    return rf"{formula} \quad \text{{FAILS: residual }} {shown}"


def identity_check(
    name: str, equation: str, lhs: sympy.Expr, rhs: sympy.Expr, *, latex: str | None = None
) -> Check:
    """A :class:`Check` that ``lhs = rhs`` holds identically (zero reduced residual).

    Examples
    --------
    >>> x, y = sympy.symbols("x y")
    >>> identity_check("difference of squares", "-", (x**2 - y**2) / (x - y), x + y).passed
    True
    >>> identity_check("wrong", "-", (x**2 - y**2) / (x - y), x - y).evidence
    'residual 2*y (not 0)'
    """
    res = residual(lhs, rhs)
    ok = res == 0
    text = "residual 0" if ok else f"residual {res} (not 0)"
    formula = latex if latex is not None else f"{sympy.latex(lhs)} = {sympy.latex(rhs)}"
    return Check(name, equation, ok, text, _marked(formula, ok, [res]))


def vector_identity_check(
    name: str,
    equation: str,
    lhs: Sequence[sympy.Expr],
    rhs: Sequence[sympy.Expr],
    *,
    latex: str | None = None,
) -> Check:
    """A :class:`Check` that two vectors of rational functions agree in every component."""
    lhs, rhs = list(lhs), list(rhs)
    if len(lhs) != len(rhs):
        raise ClaimError(
            f"{name}: both sides must have the same number of components, "
            f"got vectors of lengths {len(lhs)} and {len(rhs)}"
        )
    res = [residual(a, b) for a, b in zip(lhs, rhs, strict=True)]
    ok = all(r == 0 for r in res)
    text = (
        f"residual 0 in all {len(res)} components"
        if ok
        else "residuals " + ", ".join(str(r) for r in res) + " (not all 0)"
    )
    formula = (
        latex
        if latex is not None
        else f"{sympy.latex(sympy.Matrix(lhs))} = {sympy.latex(sympy.Matrix(rhs))}"
    )
    return Check(name, equation, ok, text, _marked(formula, ok, res))


def derivation_check(
    name: str, equation: str, computed: Derivation, expected: Derivation, label: str
) -> Check:
    r"""A :class:`Check` that a computed derivation equals the expected one (exact ``==``).

    ``label`` is the LaTeX of what was computed, e.g. ``r"[D, \partial_r]"``.
    """
    ok = computed == expected
    text = f"computed {computed}" + ("" if ok else f", expected {expected}")
    return Check(name, equation, ok, text, f"{label} = {computed.latex()}")


def rank_check(
    name: str,
    equation: str,
    columns: Sequence[Sequence[sympy.Expr]],
    gens: Sequence[sympy.Symbol],
    expected: int,
    *,
    latex: str = "",
) -> Check:
    """A :class:`Check` that a matrix (given by columns) has rank ``expected`` over ``Q(gens)``.

    ``latex``, if given, displays the rank being taken; `` = <computed rank>`` is appended.
    """
    rank = symbolic_rank(columns, gens)
    rows = len(columns[0]) if columns else 0
    text = f"rank {rank} (expected {expected}) of a {rows}x{len(columns)} matrix over {field_name(gens)}"
    return Check(name, equation, rank == expected, text, f"{latex} = {rank}" if latex else "")


def value_check(name: str, equation: str, computed, expected, *, what: str = "") -> Check:
    """A :class:`Check` that an exact value (an integer, a tuple, a bool) equals the expected one."""
    ok = computed == expected
    label = f"{what} " if what else ""
    text = f"{label}{computed!r}" + ("" if ok else f", expected {expected!r}")
    return Check(name, equation, ok, text)
