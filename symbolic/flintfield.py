"""Exact rational-function arithmetic in python-flint's multivariate polynomials.

Why.  Proving an identity :math:`f(u(p, c)) = g(p)` needs the composition
reduced to a canonical form; sympy's expression-level :func:`~sympy.cancel`
does this but can take minutes on the rotation-parametrised measurement
models (the unknown-attitude preset).  Here every value is a pair
``(numerator, denominator)`` of ``fmpq_mpoly`` kept coprime by flint's
multivariate gcd after each operation, so the representation is canonical
(up to a unit, fixed by a monic denominator) and the zero test is exact:
a rational function is zero exactly when its reduced numerator is the zero
polynomial.  No evaluation at points and no floating point is involved.
"""

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import flint
import sympy

from viewinv.errors import ViewinvError

__all__ = [
    "FlintRational",
    "canonical",
    "cleared_substitution",
    "coefficients_in",
    "composed",
    "flint_context",
    "ordered_generators",
    "primitive",
    "primitive_scale",
    "rational_rref",
    "to_flint",
]


def flint_context(symbols: Sequence[sympy.Symbol]):
    """A flint context over Q with one generator per symbol (names kept)."""
    names = tuple(s.name for s in symbols) or ("_",)
    return flint.fmpq_mpoly_ctx.get(names, "lex")


def ordered_generators(symbols) -> tuple[sympy.Symbol, ...]:
    """Symbols in the order used for canonical forms: by name, descending.

    Descending puts ``z`` before ``r``, so that ``z - r`` (not ``r - z``) has
    the positive leading coefficient, as the paper writes it (Eq. 17).
    """
    return tuple(sorted(set(symbols), key=lambda s: s.name, reverse=True))


def canonical(expr: sympy.Expr) -> sympy.Expr:
    """The reduced form of a rational expression, via flint; sympy's cancel otherwise."""
    expr = sympy.sympify(expr)
    gens = ordered_generators(expr.free_symbols)
    try:
        value = to_flint(expr, flint_context(gens), gens)
    except ValueError:
        return sympy.cancel(expr)
    return value.to_sympy(gens)


def primitive_scale(polys: Sequence) -> flint.fmpq:
    """The rational that makes the polynomials' coefficients coprime integers.

    Its sign makes the leading coefficient of the first non-zero polynomial
    positive (leading in the context's monomial order).
    """
    coeffs = [c for p in polys for c in p.coeffs()]
    if not coeffs:
        return flint.fmpq(1)
    # For coefficients p_i / q_i in lowest terms the content is gcd(p_i) / lcm(q_i).
    scale = flint.fmpq(math.lcm(*(int(c.q) for c in coeffs)), math.gcd(*(int(c.p) for c in coeffs)))
    lead = next(p for p in polys if not p.is_zero())
    return -scale if lead.leading_coefficient() < 0 else scale


def primitive(poly):
    """``poly`` scaled to a primitive integer polynomial with a positive leading coefficient."""
    if poly.is_one():
        return poly
    scale = primitive_scale([poly])
    return poly if scale == 1 else poly * scale


@dataclass(frozen=True)
class FlintRational:
    """A reduced quotient of two ``fmpq_mpoly`` with a monic denominator."""

    num: object
    den: object

    @classmethod
    def make(cls, num, den) -> "FlintRational":
        """Reduce: coprime, denominator a primitive integer polynomial with positive leading coefficient.

        That fixes the pair uniquely, so equal functions give equal pairs.
        """
        if den.is_zero():
            raise ZeroDivisionError("division by the zero rational function")
        g = num.gcd(den)
        if not g.is_one():
            num, den = num / g, den / g
        scale = primitive_scale([den])
        if scale != 1:
            num, den = num * scale, den * scale
        return cls(num, den)

    def derivative(self, i: int) -> "FlintRational":
        """Partial derivative by generator ``i``."""
        dn, dd = self.num.derivative(i), self.den.derivative(i)
        if dd.is_zero():
            return FlintRational.make(dn, self.den)
        return FlintRational.make(dn * self.den - self.num * dd, self.den * self.den)

    def __add__(self, other: "FlintRational") -> "FlintRational":
        if self.den.is_one() and other.den.is_one():
            return FlintRational(self.num + other.num, self.den)
        if self.num.is_zero():
            return other
        if other.num.is_zero():
            return self
        # Both reduced, with canonical denominators b = g b', d = g d' (g their gcd, primitive):
        # a/b + c/d = (a d' + c b') / (b' d' g), and the numerator is prime to b' d', so only
        # its gcd h with g cancels (Henrici); b', d' and g/h are primitive with positive
        # leading coefficients, so the denominator is canonical.
        g = primitive(self.den.gcd(other.den))
        b, d = (self.den, other.den) if g.is_one() else (self.den / g, other.den / g)
        num = self.num * d + other.num * b
        if num.is_zero():
            return FlintRational(num, num.context().constant(1))
        if g.is_one():
            return FlintRational(num, b * d)
        h = primitive(num.gcd(g))
        if not h.is_one():
            num, g = num / h, g / h
        return FlintRational(num, b * d * g)

    def __neg__(self) -> "FlintRational":
        return FlintRational(-self.num, self.den)

    def __sub__(self, other: "FlintRational") -> "FlintRational":
        return self + (-other)

    def __mul__(self, other: "FlintRational") -> "FlintRational":
        if self.den.is_one() and other.den.is_one():
            return FlintRational(self.num * other.num, self.den)
        if self.num.is_zero() or other.num.is_zero():
            return FlintRational(self.num.context().constant(0), self.num.context().constant(1))
        # Both reduced, with canonical denominators.  Cross-cancelled by the gcds' primitive forms,
        # the product is reduced and its denominator a product of primitive integer polynomials
        # with positive leading coefficients, so canonical (Gauss's lemma): no gcd of the whole
        # product and no rescaling of it.
        g1 = primitive(self.num.gcd(other.den))
        g2 = primitive(other.num.gcd(self.den))
        return FlintRational((self.num / g1) * (other.num / g2), (self.den / g2) * (other.den / g1))

    def inverse(self) -> "FlintRational":
        return FlintRational.make(self.den, self.num)

    def __pow__(self, n: int) -> "FlintRational":
        if n < 0:
            return self.inverse() ** (-n)
        return FlintRational(self.num**n, self.den**n)

    def is_zero(self) -> bool:
        return self.num.is_zero()

    def to_sympy(self, symbols: Sequence[sympy.Symbol]) -> sympy.Expr:
        symbols = tuple(symbols)

        def poly(p):
            terms = p.to_dict().items()
            if not symbols:  # the placeholder generator "_" of an empty context
                return sympy.Add(*(sympy.Rational(int(c.p), int(c.q)) for _, c in terms))
            # Built as one sum of products (canonical in sympy: the expression Poly.as_expr
            # gives, without the dense intermediate).
            return sympy.Add(
                *(
                    sympy.Rational(int(c.p), int(c.q))
                    * sympy.Mul(*(s**e for s, e in zip(symbols, m, strict=True) if e))
                    for m, c in terms
                )
            )

        if self.den.is_one():
            return poly(self.num)
        return poly(self.num) / poly(self.den)

    def terms(self, which: str):
        """``((exponents, numerator, denominator), ...)`` of the numerator or denominator."""
        return self._terms[which]

    @functools.cached_property
    def _terms(self) -> dict:
        # Cached: the searches evaluate the same compiled functions at many points.
        return {
            which: tuple(
                (tuple(int(e) for e in m), int(c.p), int(c.q)) for m, c in p.to_dict().items()
            )
            for which, p in (("num", self.num), ("den", self.den))
        }


def coefficients_in(poly, indices) -> dict:
    """``{exponents of the generators indices: coefficient polynomial}`` of ``poly``."""
    ctx = poly.context()
    out: dict = {}
    for m, c in poly.to_dict().items():
        key = tuple(int(m[j]) for j in indices)
        mono = [int(e) for e in m]
        for j in indices:
            mono[j] = 0
        out.setdefault(key, {})[tuple(mono)] = c
    return {k: ctx.from_dict(v) for k, v in out.items()}


def rational_rref(rows: list[list["FlintRational"]]) -> list[list["FlintRational"]]:
    """Reduced row echelon form over rational functions, no pivot in the last column.

    The non-zero rows only; a row left with only its last entry is dropped (the caller's
    equations treat some generators as independent: such a row is a relation among them).
    """
    rows = [list(r) for r in rows]
    n_cols = len(rows[0]) if rows else 0
    r = 0
    for c in range(n_cols - 1):
        piv = next((i for i in range(r, len(rows)) if not rows[i][c].is_zero()), None)
        if piv is None:
            continue
        rows[r], rows[piv] = rows[piv], rows[r]
        inv = rows[r][c].inverse()
        rows[r] = [x * inv for x in rows[r]]
        for i in range(len(rows)):
            if i != r and not rows[i][c].is_zero():
                f = rows[i][c]
                rows[i] = [x - f * y for x, y in zip(rows[i], rows[r], strict=True)]
        r += 1
    return rows[:r]


def cleared_substitution(poly, j: int, value: FlintRational):
    """``poly`` with generator ``j`` replaced by ``value``, times ``value.den**degree`` (a polynomial).

    ``degree`` is the degree of ``poly`` in generator ``j``, so the result
    is a polynomial (in the same context) that vanishes where the
    substituted ``poly`` does, away from the zeros of ``value.den``.
    """
    ctx = poly.context()
    parts: dict = {}
    for m, c in poly.to_dict().items():
        mono = list(m)
        k = int(mono[j])
        mono[j] = 0
        parts.setdefault(k, {})[tuple(mono)] = c
    top = max(parts) if parts else 0
    num = ctx.constant(0)
    for k, terms in parts.items():
        num += ctx.from_dict(terms) * value.num**k * value.den ** (top - k)
    return num


def composed(value: FlintRational, j: int, v: FlintRational) -> FlintRational:
    """``value`` with generator ``j`` replaced by the rational function ``v``, reduced."""
    out = []
    for poly in (value.num, value.den):
        top = int(poly.degrees()[j])
        out.append(FlintRational.make(cleared_substitution(poly, j, v), v.den**top))
    return out[0] * out[1].inverse()


def _sum(parts: Sequence[FlintRational]) -> FlintRational:
    """The sum of ``parts`` reduced once, over the least common multiple of their denominators.

    Adding term by term would reduce (a multivariate gcd) after every term; the
    result is the same canonical pair either way.
    """
    if len(parts) == 1:
        return parts[0]
    dens: list = []
    for part in parts:
        if not any(part.den == d for d in dens):
            dens.append(part.den)
    common = dens[0]
    for d in dens[1:]:
        common = common * (d / common.gcd(d))
    num = parts[0].num * (common / parts[0].den)
    for part in parts[1:]:
        num += part.num * (common / part.den)
    if common.is_one():
        return FlintRational(num, common)
    return FlintRational.make(num, common)


def to_flint(
    expr: sympy.Expr,
    ctx,
    symbols: Sequence[sympy.Symbol],
    cache: dict | None = None,
    *,
    values: Mapping[sympy.Symbol, FlintRational] | None = None,
) -> FlintRational:
    """Convert a rational sympy expression over ``symbols`` (walking its tree).

    ``values`` substitutes flint rational functions for some symbols (which
    then need not be among ``symbols``): the composition ``f(u(p, c))``.
    """
    cache = {} if cache is None else cache
    if values:
        cache.update(values)
    index = {s: k for k, s in enumerate(symbols)}
    gens = ctx.gens()
    one = ctx.constant(1)

    def walk(e) -> FlintRational:
        if e in cache:
            return cache[e]
        if e.is_Symbol:
            if e not in index:
                raise ViewinvError(f"symbol {e} is not among {tuple(symbols)}")
            out = FlintRational(gens[index[e]], one)
        elif e.is_Rational:
            out = FlintRational(ctx.constant(flint.fmpq(int(e.p), int(e.q))), one)
        elif e.is_Add and values and (composed := _composed_sum(e, cache, values)) is not None:
            out = composed
        elif e.is_Add:
            out = _sum([walk(a) for a in e.args])
        elif e.is_Mul:
            out = walk(e.args[0])
            for a in e.args[1:]:
                out = out * walk(a)
        elif e.is_Pow and e.exp.is_Integer:
            out = walk(e.base) ** int(e.exp)
        else:
            raise ViewinvError(f"not a rational function: {e}")
        cache[e] = out
        return out

    return walk(sympy.sympify(expr))


def _composed_sum(expr: sympy.Expr, cache: dict, values: Mapping) -> FlintRational | None:
    r"""A polynomial in substituted symbols, composed over one denominator per group.

    With the symbols grouped by the denominator :math:`D_g` of their values
    (:math:`m_i = N_i / D_g`, e.g. the measurements of one point),
    :math:`P(m) = P^h(N, D) / \prod_g D_g^{e_g}`, where :math:`e_g` is
    :math:`P`'s degree in group :math:`g` and :math:`P^h` its
    multi-homogenization: polynomial products only, then one reduction,
    instead of a gcd after every term (the proofs of projective invariants,
    sums of products of measurements with different denominators, spend
    nearly all their time in those gcds).  None when ``expr`` is not a
    polynomial in symbols that all have values (the caller walks it then).
    """
    symbols = sorted(expr.free_symbols, key=lambda s: s.name)
    if not symbols or any(s not in values for s in symbols) or not expr.is_polynomial(*symbols):
        return None
    groups: list = []  # [denominator, [indices of symbols]]
    for i, s in enumerate(symbols):
        den = cache[s].den
        for g in groups:
            if g[0] == den:
                g[1].append(i)
                break
        else:
            groups.append([den, [i]])
    poly = sympy.Poly(expr, *symbols)
    terms = poly.terms()
    top = [max(sum(m[i] for i in g[1]) for m, _ in terms) for g in groups]
    powers: dict = {}

    def power(key, base, n):
        if (key, n) not in powers:
            powers[key, n] = base**n
        return powers[key, n]

    num = None
    for monomial, coeff in terms:
        term = cache[symbols[0]].den.context().constant(flint.fmpq(int(coeff.p), int(coeff.q)))
        for i, e in enumerate(monomial):
            if e:
                term *= power(("n", i), cache[symbols[i]].num, e)
        for t, g in enumerate(groups):
            rest = top[t] - sum(monomial[i] for i in g[1])
            if rest:
                term *= power(("d", t), g[0], rest)
        num = term if num is None else num + term
    den = None
    for t, g in enumerate(groups):
        if top[t]:
            factor = power(("d", t), g[0], top[t])
            den = factor if den is None else den * factor
    if den is None:
        den = num.context().constant(1)
    return FlintRational.make(num, den)
