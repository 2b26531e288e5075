r"""Derivations of a field of rational functions, kept sparse.

A derivation of :math:`L = \mathbb{Q}(v_1, \dots, v_N)` is
:math:`D = \sum_k a_k \, \partial/\partial v_k` with :math:`a_k \in L`; it is
stored as a mapping ``variable -> coefficient`` holding only the non-zero
coefficients, each in the canonical form of :func:`sympy.cancel` (a reduced
quotient of expanded polynomials), so that two equal derivations compare
equal and a zero coefficient is recognised exactly.

The Lie bracket (used in the paper from Eq. 17 to Eq. 18) is

.. math:: [X, Y] = \sum_k \bigl(X(Y_k) - Y(X_k)\bigr) \, \partial/\partial v_k .
"""

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import sympy

from viewinv.errors import ViewinvError

from .flintfield import canonical, flint_context, ordered_generators, to_flint

__all__ = ["Derivation", "d_by"]


def _flint_values(coefficient_maps, extra=()):
    """Coefficient maps as flint rational functions over one shared context.

    Returns ``(gens, ctx, cache, [values, ...])``, or None when some
    coefficient is not a rational function (sympy is used then).
    """
    free = set(extra)
    for coefficients in coefficient_maps:
        for var, c in coefficients.items():
            free |= {var} | sympy.sympify(c).free_symbols
    gens = ordered_generators(free)
    ctx = flint_context(gens)
    cache: dict = {}
    try:
        values = [
            {v: to_flint(c, ctx, gens, cache) for v, c in m.items()} for m in coefficient_maps
        ]
    except ValueError:
        return None
    return gens, ctx, cache, values


def _apply(values, gens, f):
    """sum_k X_k * df/dv_k in flint arithmetic."""
    index = {g: i for i, g in enumerate(gens)}
    total = None
    for var, coeff in values.items():
        term = coeff * f.derivative(index[var])
        total = term if total is None else total + term
    return total


@dataclass(frozen=True)
class Derivation:
    r"""A derivation :math:`\sum_k a_k \partial/\partial v_k`, sparse and canonical.

    Parameters
    ----------
    coefficients : mapping of sympy.Symbol to sympy.Expr
        The coefficient of each :math:`\partial/\partial v`; zeros are dropped.
    name : str, optional
        A label for reports, e.g. ``"D_1"`` or ``"[D_1, d/dr]"``.

    Examples
    --------
    >>> import sympy
    >>> x, y, z, r = sympy.symbols("x y z r")
    >>> D = Derivation({x: x, y: y, z: z - r}, name="D")
    >>> D(x / (z - r))
    0
    >>> D.bracket(d_by(r))
    Derivation(d/dz)
    """

    coefficients: Mapping[sympy.Symbol, sympy.Expr]
    name: str = field(default="", compare=False)

    def __post_init__(self):
        canon = {}
        for var, coeff in self.coefficients.items():
            if not isinstance(var, sympy.Symbol):
                raise ViewinvError(f"derivation variables must be sympy Symbols, got {var!r}")
            c = canonical(coeff)
            if c != 0:
                canon[var] = c
        ordered = dict(sorted(canon.items(), key=lambda kv: kv[0].name))
        object.__setattr__(self, "coefficients", ordered)

    # -- algebra -------------------------------------------------------
    def __call__(self, expr: sympy.Expr) -> sympy.Expr:
        """Apply the derivation to an expression; the result is canonical."""
        expr = sympy.sympify(expr)
        free = expr.free_symbols
        if not (free & set(self.coefficients)):
            return sympy.Integer(0)
        packed = _flint_values([self.coefficients], free)
        if packed is not None:
            gens, ctx, cache, (values,) = packed
            try:
                f = to_flint(expr, ctx, gens, cache)
            except ValueError:
                pass
            else:
                return _apply(values, gens, f).to_sympy(gens)
        total = sympy.Integer(0)
        for var, coeff in self.coefficients.items():
            if var in free:
                total += coeff * sympy.diff(expr, var)
        return sympy.cancel(total)

    def bracket(self, other: "Derivation", name: str = "") -> "Derivation":
        """The Lie bracket ``[self, other]``, in exact rational-function arithmetic."""
        variables = set(self.coefficients) | set(other.coefficients)
        label = name or (f"[{self.name}, {other.name}]" if self.name and other.name else "")
        packed = _flint_values([self.coefficients, other.coefficients])
        if packed is None:
            coeffs = {
                v: self(other.coefficients.get(v, 0)) - other(self.coefficients.get(v, 0))
                for v in variables
            }
            return Derivation(coeffs, name=label)
        gens, ctx, cache, (a, b) = packed
        zero = to_flint(sympy.Integer(0), ctx, gens, cache)
        coeffs = {}
        for v in variables:
            ab = _apply(a, gens, b.get(v, zero)) if a else zero
            ba = _apply(b, gens, a.get(v, zero)) if b else zero
            coeffs[v] = (ab - ba).to_sympy(gens)
        return Derivation(coeffs, name=label)

    def __add__(self, other: "Derivation") -> "Derivation":
        variables = set(self.coefficients) | set(other.coefficients)
        return Derivation(
            {v: self.coefficients.get(v, 0) + other.coefficients.get(v, 0) for v in variables}
        )

    def __neg__(self) -> "Derivation":
        return self.scale(-1)

    def __sub__(self, other: "Derivation") -> "Derivation":
        return self + (-other)

    def scale(self, factor: sympy.Expr, name: str = "") -> "Derivation":
        """Multiply by an element of the field (an L-linear operation)."""
        return Derivation({v: factor * c for v, c in self.coefficients.items()}, name=name)

    def renamed(self, name: str) -> "Derivation":
        return Derivation(self.coefficients, name=name)

    def substitute(
        self, mapping: Mapping[sympy.Symbol, sympy.Symbol], name: str = ""
    ) -> "Derivation":
        """Rename variables (in both the ``d/dv`` and the coefficients)."""
        return Derivation(
            {
                mapping.get(v, v): sympy.sympify(c).xreplace(mapping)
                for v, c in self.coefficients.items()
            },
            name=name or self.name,
        )

    # -- queries -------------------------------------------------------
    @property
    def is_zero(self) -> bool:
        return not self.coefficients

    @property
    def variables(self) -> tuple[sympy.Symbol, ...]:
        return tuple(self.coefficients)

    def coefficient(self, var: sympy.Symbol) -> sympy.Expr:
        return self.coefficients.get(var, sympy.Integer(0))

    def column(self, variables: Iterable[sympy.Symbol]) -> list[sympy.Expr]:
        """Coefficients in the order of ``variables`` (zeros included)."""
        return [self.coefficient(v) for v in variables]

    # -- display -------------------------------------------------------
    def __str__(self) -> str:
        if self.is_zero:
            return "0"
        terms = []
        for var, coeff in self.coefficients.items():
            if coeff == 1:
                terms.append(f"d/d{var}")
            elif coeff == -1:
                terms.append(f"-d/d{var}")
            elif coeff.is_Add:
                terms.append(f"({coeff})*d/d{var}")
            else:
                terms.append(f"{coeff}*d/d{var}")
        return " + ".join(terms).replace("+ -", "- ")

    def __repr__(self) -> str:
        return f"Derivation({self})"

    def latex(self) -> str:
        r"""LaTeX, in the paper's notation ``x_1 \frac{\partial}{\partial x_1} + ...``."""
        if self.is_zero:
            return "0"
        parts = []
        for var, coeff in self.coefficients.items():
            op = rf"\frac{{\partial}}{{\partial {sympy.latex(var)}}}"
            if coeff == 1:
                parts.append(op)
            elif coeff == -1:
                parts.append("-" + op)
            elif coeff.is_Add:
                parts.append(rf"\left({sympy.latex(coeff)}\right) {op}")
            else:
                parts.append(rf"{sympy.latex(coeff)} \, {op}")
        out = " + ".join(parts)
        return out.replace("+ -", "- ").replace("-  ", "- ")


def d_by(var: sympy.Symbol, name: str = "") -> Derivation:
    """The coordinate derivation ``d/dvar``."""
    return Derivation({var: 1}, name=name or f"d/d{var}")
