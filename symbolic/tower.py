r"""Generation certified by a tower of relations on a cross-section, against chains of views.

The cross-section certificate (:mod:`viewinv.symbolic.cross_section`) bounds
the degree of a section's field over the set's field by square roots only,
against sign changes.  Where the generic orbit meets a section in more
points, related by maps that are not sign changes (the crater pairs from
three conics on: the section on which the first two conics are diagonal,
:math:`Q_1 = -I` and :math:`Q_2 = \mathrm{diag}(A_2, C_2, -1)`, meets an
orbit in the 24 signed permutations of the axes), this certificate bounds
the degree by a *tower* of relations of any degree, and the equivalences are
chains of the view with constant unknowns
(:mod:`viewinv.symbolic.chains`).  Let :math:`K` be the field of view
invariants, :math:`F = \mathbb{Q}(S)` the set's field, :math:`P` the section
(some coordinates fixed to integers, the others :math:`z` free) and
:math:`E = \mathbb{Q}(z)`.  The certificate has four parts, each checked
exactly (:func:`check_tower`; the set's members are copies of proven invariants, which the
caller passes):

1. *A view measuring the catalog itself* at some unknowns :math:`u_{id}`,
   whose map of the section and its unknowns has full rank onto the
   measurements (a Jacobian rank at a point modulo a prime, a lower bound of
   the generic rank).  So every :math:`f \in K` equals its measured form
   :math:`F_v` and :math:`f(h(p, u)) = f(p)` identically; :math:`f`
   restricts to :math:`P` (its reduced denominator does not vanish there,
   since :math:`F_v \circ h` is defined on the section with generic unknowns),
   and restriction is a field embedding of :math:`K` into :math:`E`.
2. *Auxiliary invariants* :math:`G_k = c_k \prod_j s_j^{e_{kj}}`, Laurent
   monomials of the set's members :math:`s_j`, with a non-zero rational
   :math:`c_k` and integer exponents (checked): elements of :math:`F`.
3. *A tower* (:class:`TowerRelation`): the free coordinates in an order
   :math:`w_1, .., w_n`, each with a polynomial :math:`\sum_k c_k w_j^k` of
   degree :math:`e_j` whose coefficients are rational functions of the set,
   the auxiliaries and :math:`w_1 .. w_{j-1}` (polynomials, or quotients
   defined on :math:`P`: a denominator that vanishes there refuses the
   certificate); it vanishes on :math:`P` and its leading coefficient does
   not (both by exact substitution of the set's catalog forms restricted to
   :math:`P`).  So :math:`[E : F|_P] \le \prod_j
   e_j`.
4. *Equivalences*: at least :math:`\prod_j e_j` chains with distinct images (canonical forms)
   :math:`\sigma` (:class:`~viewinv.symbolic.chains.ChainEquivalence`), each
   a dominant rational self-map of :math:`P` with :math:`f \circ \sigma = f`
   for every :math:`f \in K`; they are distinct field embeddings of :math:`E`
   fixing :math:`K|_P`, so :math:`[E : K|_P] \ge \prod_j e_j` (Dedekind).

With :math:`F|_P \subseteq K|_P`: :math:`K|_P = F|_P`, hence :math:`K = F`.

How the tower is found (nothing below is part of the proof).  The set's
members restricted to :math:`P` are factored into irreducible polynomials of
:math:`z`; their exponents span a lattice.  Point by point, an integer
Hermite normal form gives the Laurent monomials of the set whose factors
involve no later point: each is an auxiliary :math:`G` with an equation
:math:`\prod \pi^{r} = G` in the point's coordinates.  Those equations are
solved by exact linear algebra over the rational functions of the earlier
coordinates and the auxiliaries: a row that is a polynomial in one open
coordinate is its relation (degree 1: substituted; higher: kept, and the
other equations reduced by it); when no row is, the equations are multiplied
by monomials of the open coordinates (a Macaulay matrix) up to
:data:`MAX_MULTIPLIER_DEGREE`.  A point whose linear factors have their ratios
in the set's field is resolved by Cramer's rule first
(:mod:`viewinv.symbolic.tower_linear`; the relations' coefficients are then
rational functions of the auxiliaries and the earlier coordinates, which the
argument above allows as well); points after :data:`MAX_TOWER_POINTS` must be.
"""

import functools
import itertools
import math
from dataclasses import dataclass

import flint
import numpy as np
import sympy

from viewinv.errors import ViewinvError

from .catalog_shape import identity_unknowns
from .chains import ChainEquivalence, chain_equivalences, check_chain, extended_equivalences
from .copy_forms import section_form
from .cross_section import dominant_view
from .equivalences import sign_equivalences
from .expr import fold_rational, texts
from .flintfield import (
    FlintRational,
    coefficients_in,
    composed,
    flint_context,
    primitive,
    rational_rref,
    to_flint,
)
from .model import OnePointModel, point_symbol
from .series import exponents_to_degree
from .tower_linear import linear_point

__all__ = [
    "MAX_MULTIPLIER_DEGREE",
    "MAX_TERMS",
    "MAX_TOWER_POINTS",
    "Auxiliary",
    "Tower",
    "TowerRelation",
    "check_tower",
    "diagonal_sections",
    "find_tower",
]

#: The equations of a point are multiplied by monomials of at most this degree in its open
#: coordinates when no row of their linear algebra is a relation of one coordinate.
MAX_MULTIPLIER_DEGREE = 4
#: Points after this many must be resolved linearly (:mod:`viewinv.symbolic.tower_linear`):
#: the general elimination ran for more than three minutes on the fourth conic (measured).
MAX_TOWER_POINTS = 3
#: Columns of a Macaulay matrix beyond which a multiplier degree is not tried.
_MAX_COLUMNS = 400
#: Elimination steps per point before giving up.
_MAX_STEPS = 60
#: A point is given up when one of its equations grows beyond this many terms (the
#: certificates found have at most a few dozen; a growing elimination is not converging).
MAX_TERMS = 2000


@dataclass(frozen=True)
class Auxiliary:
    """``symbol = constant * prod(member**exponent)``: a Laurent monomial of the set's members."""

    symbol: sympy.Symbol
    constant: sympy.Rational
    exponents: tuple[tuple[sympy.Symbol, int], ...]

    @property
    def value(self) -> sympy.Expr:
        return self.constant * sympy.Mul(*(s**e for s, e in self.exponents))

    def to_json(self) -> dict:
        return {"symbol": str(self.symbol), "value": str(self.value)}


@dataclass(frozen=True)
class TowerRelation:
    """``sum(coefficients[k] * coordinate**k) = 0`` on the section."""

    coordinate: sympy.Symbol
    coefficients: tuple[sympy.Expr, ...]

    @property
    def degree(self) -> int:
        return len(self.coefficients) - 1

    @property
    def polynomial(self) -> sympy.Expr:
        return sympy.Add(*(c * self.coordinate**k for k, c in enumerate(self.coefficients)))

    def to_json(self, polynomial: str | None = None) -> dict:
        """The relation; ``polynomial`` is its polynomial's text when already printed."""
        return {
            "coordinate": str(self.coordinate),
            "degree": self.degree,
            "polynomial": str(self.polynomial) if polynomial is None else polynomial,
        }


@dataclass(frozen=True)
class Tower:
    """The certificate of :func:`find_tower` (see the module's argument)."""

    fixed: tuple[tuple[sympy.Symbol, int], ...]
    free: tuple[sympy.Symbol, ...]
    view: int
    auxiliaries: tuple[Auxiliary, ...]
    relations: tuple[TowerRelation, ...]
    equivalences: tuple[ChainEquivalence, ...]
    generators: tuple[tuple[sympy.Symbol, sympy.Expr], ...]

    @property
    def degree_bound(self) -> int:
        """The product of the relations' degrees: a bound of the section's degree over the set."""
        return math.prod(r.degree for r in self.relations)

    def to_json(self) -> dict:
        polynomials = texts(r.polynomial for r in self.relations)
        return {
            "fixed": {str(s): v for s, v in self.fixed},
            "free": [str(s) for s in self.free],
            "view": self.view + 1,
            "auxiliaries": [a.to_json() for a in self.auxiliaries],
            "relations": [
                r.to_json(text) for r, text in zip(self.relations, polynomials, strict=True)
            ],
            "degree_bound": self.degree_bound,
            "equivalences": [e.to_json() for e in self.equivalences],
        }


# --------------------------------------------------------------------------- the lattice


def _point_of(symbol: sympy.Symbol) -> int:
    return int(symbol.name.rpartition("_")[2])


def _monic(poly):
    """``poly`` divided by its leading coefficient: one representative of each factor."""
    return poly * (1 / poly.leading_coefficient())


def _factor_table(values):
    """The restricted members as ``constant * prod(factor**exponent)``.

    Returns ``(factors, rows, constants)``: the distinct monic irreducible
    factors (flint polynomials of the free coordinates), one exponent row per
    member and its rational constant.
    """
    factors: list = []
    rows, constants = [], []
    for value in values:
        row: dict[int, int] = {}
        constant = flint.fmpq(1)
        for poly, sign in ((value.num, 1), (value.den, -1)):
            content, parts = poly.factor()
            constant *= content**sign
            for p, e in parts:
                lead = p.leading_coefficient()
                q = _monic(p)
                constant *= lead ** (sign * int(e))
                k = next((i for i, f in enumerate(factors) if f == q), None)
                if k is None:
                    factors.append(q)
                    k = len(factors) - 1
                row[k] = row.get(k, 0) + sign * int(e)
        rows.append(row)
        constants.append(constant)
    return factors, rows, constants


class _Factored:
    """Exact rational functions of a section as ``constant * prod(factor ** exponent)``.

    The check's coefficients are sums of products of auxiliaries, members and powers of
    factors of earlier coordinates, whose factors cancel before anything is multiplied out:
    exponents add in a product, and a sum is taken over the least common multiple of its
    terms' denominators, its numerator then divided by each factor of that while the division
    is exact.  A value is ``(constant, {factor index: exponent})`` (constant 0: zero).  The
    factors are monic polynomials (distinct); none need be irreducible for the values to be
    exact (a factor left over only leaves a value less reduced), so a sum is zero exactly when
    its numerator is the zero polynomial.
    """

    ZERO = (flint.fmpq(0), {})

    def __init__(self, ctx, factors=()):
        self.ctx = ctx
        self.factors: list = []
        self._buckets: dict = {}
        self._powers: dict = {}
        for f in factors:
            self._index(f)

    def _index(self, monic) -> int:
        key = (int(monic.total_degree()), len(monic))
        for k in self._buckets.get(key, ()):
            if self.factors[k] == monic:
                return k
        self.factors.append(monic)
        self._buckets.setdefault(key, []).append(len(self.factors) - 1)
        return len(self.factors) - 1

    def of_poly(self, poly) -> tuple:
        """A polynomial: its leading coefficient times its monic form (one factor)."""
        if poly.is_zero():
            return self.ZERO
        if poly.is_constant():
            return poly.leading_coefficient(), {}
        lead = poly.leading_coefficient()
        return lead, {self._index(_monic(poly)): 1}

    def of_rational(self, value: FlintRational) -> tuple:
        """A rational function, by flint's factorizations of its numerator and denominator."""
        if value.is_zero():
            return self.ZERO
        constant, exps = flint.fmpq(1), {}
        for poly, sign in ((value.num, 1), (value.den, -1)):
            content, parts = poly.factor()
            constant *= content**sign
            for p, e in parts:
                c, ks = self.of_poly(p)
                constant *= c ** (sign * int(e))
                for k in ks:
                    exps[k] = exps.get(k, 0) + sign * int(e)
        return constant, exps

    @staticmethod
    def product(a, b) -> tuple:
        if a[0] == 0 or b[0] == 0:
            return _Factored.ZERO
        exps = dict(a[1])
        for k, e in b[1].items():
            exps[k] = exps.get(k, 0) + e
        return a[0] * b[0], {k: e for k, e in exps.items() if e}

    @staticmethod
    def power(a, n: int) -> tuple:
        if a[0] == 0:
            if n < 0:
                raise ZeroDivisionError("a negative power of zero")
            return a if n else (flint.fmpq(1), {})
        return a[0] ** n, {k: e * n for k, e in a[1].items() if e * n}

    def _power_of(self, k: int, e: int):
        if (k, e) not in self._powers:
            self._powers[k, e] = self.factors[k] ** e
        return self._powers[k, e]

    def total(self, terms) -> tuple:
        """The sum of ``terms``, over the least common multiple of their denominators."""
        terms = [t for t in terms if t[0] != 0]
        if not terms:
            return self.ZERO
        common: dict = {}
        for _, exps in terms:
            for k, e in exps.items():
                if e < 0:
                    common[k] = max(common.get(k, 0), -e)
        num = self.ctx.constant(0)
        for constant, exps in terms:
            term = self.ctx.constant(constant)
            for k in {*exps, *common}:
                e = exps.get(k, 0) + common.get(k, 0)
                if e:
                    term *= self._power_of(k, e)
            num += term
        if num.is_zero():
            return self.ZERO
        for k in common:
            while common[k]:
                quotient, remainder = divmod(num, self.factors[k])
                if not remainder.is_zero():
                    break
                num, common[k] = quotient, common[k] - 1
        return self.product(self.of_poly(num), (flint.fmpq(1), {k: -e for k, e in common.items()}))

    def rational(self, value) -> FlintRational:
        """A factored value multiplied out (reduced)."""
        constant, exps = value
        num, den = self.ctx.constant(constant), self.ctx.constant(1)
        for k, e in exps.items():
            if e > 0:
                num *= self._power_of(k, e)
            else:
                den *= self._power_of(k, -e)
        return FlintRational.make(num, den)

    def walk(self, expr, values: dict, cache: dict) -> tuple:
        """A rational sympy expression in the symbols of ``values`` (their factored values)."""

        def symbol(s):
            if s not in values:
                raise ViewinvError(f"symbol {s} has no value")
            return values[s]

        return fold_rational(
            expr,
            symbol=symbol,
            rational=lambda q: (flint.fmpq(int(q.p), int(q.q)), {}) if q != 0 else self.ZERO,
            add=self.total,
            mul=lambda parts: functools.reduce(self.product, parts, (flint.fmpq(1), {})),
            power=self.power,
            cache=cache,
            otherwise=lambda e: ViewinvError(f"not a rational function: {e}"),
        )


def _levels(factors, free) -> list[int]:
    """The last point each factor involves."""
    out = []
    for f in factors:
        used = [j for j, e in enumerate(f.degrees()) if int(e) > 0]
        out.append(max(_point_of(free[j]) for j in used))
    return out


def _point_monomials(rows, levels, i: int):
    """Integer combinations of the members whose factors involve no point after ``i``.

    Returns ``(exponents of the factors, exponents of the members)`` pairs
    spanning them (rows of a Hermite normal form), only those with a factor of
    point ``i``.
    """
    n, m = len(levels), len(rows)
    order = (
        [k for k in range(n) if levels[k] > i]
        + [k for k in range(n) if levels[k] == i]
        + [k for k in range(n) if levels[k] < i]
    )
    future = sum(1 for k in range(n) if levels[k] > i)
    current = sum(1 for k in range(n) if levels[k] == i)
    table = [[rows[j].get(k, 0) for k in order] + [int(j == t) for t in range(m)] for j in range(m)]
    hnf = flint.fmpz_mat(table).hnf().tolist()
    kept = [
        [int(x) for x in row]
        for row in hnf
        if not any(row[:future]) and any(row[future : future + current])
    ]
    if not kept:
        return []
    # Short vectors of the point's part: equations with few factors (LLL, the point's factors
    # weighted above the earlier points' and the members' exponents).
    weight = 1 + sum(abs(x) for row in kept for x in row)
    scaled = [
        [x * weight if future <= t < future + current else x for t, x in enumerate(row)]
        for row in kept
    ]
    reduced = flint.fmpz_mat(scaled).lll().tolist()
    out = []
    for row in reduced:
        row = [int(x) for x in row]
        row = [x // weight if future <= t < future + current else x for t, x in enumerate(row)]
        factor_exps = {order[t]: row[t] for t in range(n) if row[t]}
        out.append((factor_exps, row[n:]))
    return out


# --------------------------------------------------------------------------- the solver


def _multipliers(open_, degree, ctx):
    """The monomials of the open coordinates of total degree <= ``degree``."""
    gens = ctx.gens()
    out = []
    for exps in exponents_to_degree(len(open_), degree):
        m = ctx.constant(1)
        for j, e in zip(open_, exps, strict=True):
            m *= gens[j] ** e
        out.append(m)
    return out


def _univariate_row(eqs, open_, ctx, degree):
    """A relation of one open coordinate in the span of ``eqs`` times multipliers, or None.

    Returns ``(index, coefficients)`` (FlintRational, constant term first) of
    the lowest degree found.
    """
    rows = [e * m for e in eqs for m in _multipliers(open_, degree, ctx)]
    parts = [coefficients_in(r, open_) for r in rows]
    monos = sorted({k for p in parts for k in p}, key=lambda k: (-sum(k), tuple(-x for x in k)))
    if len(monos) > _MAX_COLUMNS:
        return None
    one = ctx.constant(1)
    zero = FlintRational(ctx.constant(0), one)
    best = None
    for t, x in enumerate(open_):
        pure = [k for k in monos if all(e == 0 for s, e in enumerate(k) if s != t)]
        others = [k for k in monos if k not in pure]
        cols = others + sorted(pure, key=lambda k: -k[t])
        matrix = [[FlintRational(p[k], one) if k in p else zero for k in cols] for p in parts]
        for row in rational_rref(matrix):
            used = [k for k, v in zip(cols, row, strict=True) if not v.is_zero()]
            if not used or any(k in others for k in used):
                continue
            top = max(k[t] for k in used)
            if top == 0 or (best is not None and top >= len(best[1]) - 1):
                continue
            coeffs = [zero] * (top + 1)
            for k, v in zip(cols, row, strict=True):
                if k in pure and not v.is_zero():
                    coeffs[k[t]] = v
            best = (x, coeffs)
    return best


class _Probe:
    """A rational point of the section and the auxiliaries' values there (a filter only)."""

    def __init__(self, point, aux_values):
        self.args = [*point, *aux_values]

    def at(self, poly) -> flint.fmpq:
        return poly(*self.args)


def _x_parts(poly, x, ctx) -> dict:
    """``{k: coefficient of x**k}`` of ``poly``."""
    return {k[0]: v for k, v in coefficients_in(poly, [x]).items()}


def _prem(f, g, x, ctx):
    """The pseudo-remainder of ``f`` by ``g`` in ``x`` (a polynomial combination of both)."""
    gp = _x_parts(g, x, ctx)
    dg = max(gp)
    lead = gp[dg]
    xg = ctx.gens()[x]
    while not f.is_zero() and int(f.degrees()[x]) >= dg:
        fp = _x_parts(f, x, ctx)
        df = max(fp)
        f = lead * f - fp[df] * xg ** (df - dg) * g
    return f


def _without_content(poly, x, ctx, probe):
    """``poly`` divided by the gcd of its coefficients in ``x`` when that is non-zero at the probe."""
    parts = list(_x_parts(poly, x, ctx).values())
    g = parts[0]
    for p in parts[1:]:
        g = g.gcd(p)
    if g.is_constant() or probe.at(g) == 0:
        return poly
    return poly / g


def _vanishing_part(poly, x, ctx, probe):
    """The product of ``poly``'s irreducible factors in ``x`` that vanish at the probe, or None."""
    _, parts = poly.factor()
    out = ctx.constant(1)
    kept = False
    for f, e in parts:
        if int(f.degrees()[x]) and probe.at(f) == 0:
            out *= f ** int(e) if int(e) == 1 else f
            kept = True
    return out if kept else None


def _accepted(coeffs, x, ctx, probe):
    """The relation's coefficients as polynomials, spurious factors removed, or None."""
    polys = _cleared(coeffs, ctx)
    xg = ctx.gens()[x]
    poly = ctx.constant(0)
    for k, c in enumerate(polys):
        poly += c * xg**k
    if len(polys) > 2:
        poly = _vanishing_part(poly, x, ctx, probe)
        if poly is None:
            return None
    parts = _x_parts(poly, x, ctx)
    top = max(parts)
    if top == 0 or probe.at(parts[top]) == 0:
        return None
    return [parts.get(k, ctx.constant(0)) for k in range(top + 1)]


def _linear_equation(eqs, open_, ctx, probe):
    """An equation of degree 1 in some open coordinate, its coefficient non-zero at the probe."""
    best = None
    for e in eqs:
        for x in open_:
            if int(e.degrees()[x]) != 1:
                continue
            parts = _x_parts(e, x, ctx)
            if probe.at(parts[1]) == 0:
                continue
            size = len(parts[1].to_dict()) + len(parts.get(0, ctx.constant(0)).to_dict())
            if best is None or size < best[0]:
                best = (size, x, [parts.get(0, ctx.constant(0)), parts[1]])
    return None if best is None else best[1:]


def _reduce_degree(eqs, open_, ctx, probe):
    """Replace one equation by its pseudo-remainder by another, in the open coordinate of least degree."""
    options = []
    for x in open_:
        having = sorted((int(e.degrees()[x]), t) for t, e in enumerate(eqs) if int(e.degrees()[x]))
        if len(having) >= 2:
            options.append((having[0][0], having[1][0], x, having[1][1], having[0][1]))
    if not options:
        return None
    _, _, x, t_high, t_low = min(options)
    r = _prem(eqs[t_high], eqs[t_low], x, ctx)
    eqs = [e for t, e in enumerate(eqs) if t != t_high]
    if not r.is_zero():
        eqs.append(_without_content(r, x, ctx, probe))
    return eqs


def _substituted(eqs, x, polys, open_, ctx, probe):
    """The equations with ``x = -polys[0] / polys[1]``: reduced numerators, content removed."""
    value = FlintRational.make(-polys[0], polys[1])
    out = []
    for e in eqs:
        if not int(e.degrees()[x]):
            out.append(e)
            continue
        e = composed(FlintRational(e, ctx.constant(1)), x, value).num
        if e.is_zero() or not any(int(e.degrees()[j]) for j in open_):
            continue
        out.append(_content_free(e, open_, ctx, probe))
    return out


def _content_free(poly, open_, ctx, probe):
    """``poly`` divided by its factors free of the open coordinates that are non-zero at the probe.

    Primitive with a positive leading coefficient (the product of the irreducible factors kept,
    each so normalized by flint's factorization).  The factors free of the open
    coordinates are those of its content, the gcd of its coefficients as a polynomial in them
    (Gauss's lemma): only the content is factored, not the whole polynomial.
    """
    content = None
    for part in coefficients_in(poly, open_).values():
        content = part if content is None else content.gcd(part)
        if content.is_constant():
            break
    out = poly if content.is_constant() else poly / content
    out = primitive(out)
    if not content.is_constant():
        for f, e in content.factor()[1]:
            if probe.at(f) == 0:
                out *= f ** int(e)
    return out


def _solve_point(eqs, own, ctx, probe, bound=None):
    """Relations ``(index, coefficient polynomials)`` of one point's coordinates, or None.

    In tower order: each relation's coefficients involve only coordinates before it.  None
    as soon as the degrees multiply beyond ``bound``.
    """
    open_ = [j for j in own if any(int(e.degrees()[j]) for e in eqs)]
    if len(open_) != len(own):
        return None
    found, eliminated = [], []
    for _ in range(_MAX_STEPS):
        if not open_:
            break
        eqs = [e for e in eqs if any(int(e.degrees()[j]) for j in open_)]
        if not eqs or max(len(e.to_dict()) for e in eqs) > MAX_TERMS:
            return None
        row = _univariate_row(eqs, open_, ctx, 0)
        if row is not None:
            x, coeffs = row
            polys = _accepted(coeffs, x, ctx, probe)
            if polys is not None:
                found.append((x, polys))
                if bound is not None and math.prod(len(p) - 1 for _, p in found) > bound:
                    return None
                open_.remove(x)
                continue  # x is closed: a coefficient of the later relations, not substituted
        linear = _linear_equation(eqs, open_, ctx, probe)
        if linear is not None:
            x, polys = linear
            eliminated.append((x, polys))
            open_.remove(x)
            eqs = _substituted(eqs, x, polys, open_, ctx, probe)
            continue
        eqs = _reduce_degree(eqs, open_, ctx, probe)
        if eqs is None:
            return None
    if open_:
        return None
    return found + eliminated[::-1]


def _cleared(coeffs, ctx):
    """The coefficients times their common denominator: polynomials."""
    common = ctx.constant(1)
    for c in coeffs:
        common = common * (c.den / common.gcd(c.den))
    return [c.num * (common / c.den) for c in coeffs]


def _relations_on(restricted, gen_symbols, free, seed=0, bound=None, first=None):
    """Auxiliaries and tower relations of the set restricted to a section, or why not (str).

    ``bound``: the search stops once the relations' degrees multiply beyond it.  ``first``:
    the auxiliaries and relations of the first :data:`MAX_TOWER_POINTS` points, found on the
    section of those points alone (by the members among them, which are members here too):
    taken as they are, and only the later points are solved, linearly over them.
    """
    factors, rows, constants = _factor_table(restricted)
    rng = np.random.default_rng((seed + 11) % 2**63)
    point = [flint.fmpq(int(rng.integers(2, 10**6))) for _ in free]
    member_values = [v.num(*point) / v.den(*point) for v in restricted]
    levels = _levels(factors, free)
    points = sorted({_point_of(z) for z in free})
    found = []
    for i in points if first is None else ():  # the general solver's equations
        for factor_exps, ys in _point_monomials(rows, levels, i):
            constant = flint.fmpq(1)
            for c, y in zip(constants, ys, strict=True):
                constant *= c**y
            found.append((i, factor_exps, ys, 1 / constant))
    aux_symbols = [sympy.Symbol(f"G{k + 1}") for k in range(len(found))]
    gens = [*free, *aux_symbols]
    ctx = flint_context(gens)
    auxiliaries = [
        Auxiliary(
            g,
            sympy.Rational(int(constant.p), int(constant.q)),
            tuple((s, int(y)) for s, y in zip(gen_symbols, ys, strict=True) if y),
        )
        for (_, _, ys, constant), g in zip(found, aux_symbols, strict=True)
    ]
    # The auxiliaries' values at the probe point and their equations, for a point the general
    # solver needs only (a later point resolved linearly uses neither: at six conics, building
    # them all took most of the search).
    aux_values = [flint.fmpq(1)] * len(found)
    lifted = []  # the factors in the context with the auxiliaries, when first needed

    def equations_of(i):
        if not lifted:
            lifted.extend(f.compose(*ctx.gens()[: len(free)], ctx=ctx) for f in factors)
        out = []
        for t, (point_i, factor_exps, ys, constant) in enumerate(found):
            if point_i != i:
                continue
            value = constant
            for v, y in zip(member_values, ys, strict=True):
                value *= v**y
            aux_values[t] = value
            top, bottom = ctx.constant(1), ctx.constant(1)
            for k, e in factor_exps.items():
                if e > 0:
                    top *= lifted[k] ** e
                else:
                    bottom *= lifted[k] ** (-e)
            out.append(top - ctx.gens()[len(free) + t] * bottom)
        return out

    relations = []
    if first is not None:
        auxiliaries, relations = list(first[0]), list(first[1])
    table = (factors, rows, constants, levels)
    for i in points:
        if first is not None and i <= MAX_TOWER_POINTS:
            continue
        own = [j for j, z in enumerate(free) if _point_of(z) == i]
        linear = linear_point(
            i,
            own,
            table,
            free,
            gen_symbols,
            point,
            member_values,
            1 + max((int(a.symbol.name[1:]) for a in auxiliaries), default=0),
            MAX_TOWER_POINTS,
        )
        if linear is not None:
            more, solved = linear
            auxiliaries += [Auxiliary(*a) for a in more]
            relations += [TowerRelation(free[j], coeffs) for j, coeffs in solved]
            continue
        if i > MAX_TOWER_POINTS:
            return f"point {i}'s coordinates are not resolved linearly over the earlier points"
        degree = math.prod(r.degree for r in relations)
        equations = equations_of(i)
        probe = _Probe(point, aux_values)  # the values of this point's auxiliaries filled in
        solved = _solve_point(
            equations, own, ctx, probe, None if bound is None else bound // degree
        )
        if solved is None:
            return f"point {i}'s coordinates are not resolved" + (
                "" if bound is None else f" within a degree of {bound}"
            )
        for j, polys in solved:
            relations.append(
                TowerRelation(
                    free[j], tuple(FlintRational(p, ctx.constant(1)).to_sympy(gens) for p in polys)
                )
            )
    used = set().union(*(c.free_symbols for r in relations for c in r.coefficients))
    return tuple(a for a in auxiliaries if a.symbol in used), tuple(relations)


# --------------------------------------------------------------------------- sections


def _catalog_view(model) -> int | None:
    """The first view that measures the catalog itself at some unknowns."""
    coords = model.coordinates
    for v, view in enumerate(model.scenario.views):
        if identity_unknowns(view, coords) is not None:
            return v
    return None


def diagonal_sections(model, d: int, target: int, seed: int = 0):
    """Sections on which the first two points sit on the fixed locus of sign changes.

    The view's sign changes of the coordinates (undone by sign changes of its
    unknowns, :func:`~viewinv.symbolic.equivalences.sign_equivalences`) flip
    some coordinates (``B, D, E`` of a conic); on those sections the flipped
    coordinates of points 1 and 2 are 0, the others of point 1 are ``+1`` or
    ``-1`` (every choice) and of point 2 free, the later points free: for
    conics, the first conic ``±x^2 ± y^2 = 1`` and the second diagonal.
    Only sections with ``target`` free coordinates are given.
    """
    v = _catalog_view(model)
    if v is None or d < 2:
        return
    coords = model.coordinates
    signs = sign_equivalences(model.scenario.views[v], coords, seed)
    odd = {j for s in signs for j, x in enumerate(s) if x == -1}
    if not odd:
        return
    even = [j for j in range(len(coords)) if j not in odd]
    for values in itertools.product((1, -1), repeat=len(even)):
        fixed = {point_symbol(coords[j], 0): 0 for j in odd}
        fixed.update({point_symbol(coords[j], 0): x for j, x in zip(even, values, strict=True)})
        fixed.update({point_symbol(coords[j], 1): 0 for j in odd})
        free = [
            point_symbol(c, i) for i in range(d) for c in coords if point_symbol(c, i) not in fixed
        ]
        if len(free) == target:
            yield v, fixed, free


# --------------------------------------------------------------------------- certificate


@functools.lru_cache(maxsize=16)
def _equivalences(model, d, fixed, free, seed):
    return chain_equivalences(model, d, dict(fixed), list(free), seed=seed)


def find_tower(
    model: OnePointModel, d: int, target: int, copies, expression, symbol, *, seed=0, offered=()
):
    """A tower certificate that the copies generate, or ``(None, reason)``.

    Parameters are those of
    :func:`~viewinv.symbolic.cross_section.cross_section_generation`;
    ``offered`` are further copies of proven invariants the search may use
    (their auxiliaries' members): those used are added to the tower's
    generators after ``copies``, the others left out.  Beyond
    :data:`MAX_TOWER_POINTS` points, the first points are solved alone first (on the copies
    among them): a failure there costs no more than at ``d = 3``.  Returns ``(Tower or None,
    reason)``.
    """
    given = len(copies)
    copies = [*copies, *offered]
    symbols = [symbol(k) for k in copies]
    base = min(d, MAX_TOWER_POINTS)
    reasons = []
    # Sections ranked, and the degree bounded, by the chains of the first points (the same
    # maps on every later point: the full chains are computed only for a section whose first
    # points are resolved).
    options = [
        (len(eqs), v, fixed, free, first, eqs)
        for v, fixed, free in diagonal_sections(model, d, target, seed)
        for first in [[z for z in free if _point_of(z) <= base]]
        for eqs in [_equivalences(model, base, tuple(fixed.items()), tuple(first), seed)]
    ]
    if not options:
        return None, "no section on the fixed locus of the view's sign changes"
    most = max(o[0] for o in options)
    own = [t for t in range(given) if max(copies[t].points) <= base]
    for n_eq, v, fixed, free, first, first_chains in options:
        if n_eq < max(most, 2):
            continue  # the sections with the most equivalences only
        if dominant_view(model, d, fixed, seed) is None:
            reasons.append(f"{n_eq} chain equivalences, but the view is not dominant there")
            continue
        solved = None
        if d > base:
            # The first points alone, on the set's copies among them (a smaller section): their
            # relations, which the full search below takes, solving the later points over them.
            restricted = [section_form(expression, copies[t], fixed, first) for t in own]
            try:
                solved = _relations_on(restricted, [symbols[t] for t in own], first, seed, n_eq)
            except ZeroDivisionError:  # a factor zero at the search's random probe point
                solved = "the search's probe point met a pole"
            if isinstance(solved, str):
                reasons.append(f"{n_eq} chain equivalences, {solved}")
                continue
        if d > base:  # the first points' chains, on every point (the same maps)
            equivalences = extended_equivalences(model, d, fixed, free, first_chains, seed=seed)
        else:
            equivalences = first_chains  # the first points are all the points
        if len(equivalences) < n_eq:
            reasons.append(f"{len(equivalences)} chain equivalences on {d} points, not {n_eq}")
            continue
        restricted = [section_form(expression, k, fixed, free) for k in copies]
        try:
            found = _relations_on(restricted, symbols, free, seed, bound=n_eq, first=solved)
        except ZeroDivisionError:  # a factor zero at the search's random probe point
            found = "the search's probe point met a pole"
        if isinstance(found, str):
            reasons.append(f"{n_eq} chain equivalences, {found}")
            continue
        auxiliaries, relations = found
        named = {s for a in auxiliaries for s, _ in a.exponents}
        kept = [t for t in range(len(copies)) if t < given or symbols[t] in named]
        tower = Tower(
            tuple(fixed.items()),
            tuple(free),
            v,
            auxiliaries,
            relations,
            tuple(equivalences),
            tuple((symbols[t], expression(copies[t])) for t in kept),
        )
        if not check_tower(tower, model, d, seed=seed):
            reasons.append(
                f"{n_eq} chain equivalences, the tower did not check"
            )  # pragma: no cover
            continue
        return tower, ""
    return None, "on the diagonal sections: " + "; ".join(reasons)


def check_tower(tower: Tower, model: OnePointModel, d: int, *, seed: int = 0) -> bool:
    """Every part of the certificate, exactly (see the module's argument); False when one fails.

    The set's members (``generators``) are taken as given: the caller passes copies of proven
    invariants.  A malformed certificate (a non-rational term, a non-integer exponent or fixed
    value, a pole) is refused, not raised.
    """
    try:
        return _check_tower(tower, model, d, seed)
    except (ViewinvError, ZeroDivisionError):
        return False


def _canonical_image(eq: ChainEquivalence, ctx, free) -> tuple | None:
    """The equivalence's image of every free coordinate in canonical form, in ``free``'s order."""
    image = dict(eq.image)
    if set(image) != set(free):
        return None
    out = []
    for z in free:
        value = to_flint(sympy.sympify(image[z]), ctx, free)
        out.append((str(value.num), str(value.den)))
    return tuple(out)


def _check_tower(tower: Tower, model: OnePointModel, d: int, seed: int) -> bool:
    fixed = dict(tower.fixed)
    free = list(tower.free)
    if not all(sympy.sympify(v).is_Integer for v in fixed.values()):
        return False
    view = model.scenario.views[tower.view]
    if identity_unknowns(view, model.coordinates) is None:
        return False
    dominant = dominant_view(model, d, fixed, seed)
    if dominant is None or dominant[0] != tower.view or dominant[1] != dominant[2]:
        return False
    order = [r.coordinate for r in tower.relations]
    if sorted(map(str, order)) != sorted(map(str, free)) or len(set(order)) != len(order):
        return False
    gens = {g for g, _ in tower.generators}
    aux = {a.symbol for a in tower.auxiliaries}
    if aux & gens or aux & set(free) or gens & set(free) or len(aux) != len(tower.auxiliaries):
        return False
    for a in tower.auxiliaries:
        if not sympy.sympify(a.constant).is_Rational or a.constant == 0:
            return False
        if not all(s in gens and isinstance(e, int) for s, e in a.exponents):
            return False
    ctx = flint_context(free)
    used = sorted({s for a in tower.auxiliaries for s, _ in a.exponents}, key=str)
    given = dict(tower.generators)
    values = {g: to_flint(given[g].xreplace(fixed), ctx, free) for g in used}
    # Each auxiliary from the members' irreducible factors (exact; a product of the members'
    # rational functions themselves would grow before it cancels).
    factors, rows, constants = _factor_table([values[g] for g in used])
    # Every value factored over the members' factors (exact; a product of the members'
    # rational functions themselves would grow before it cancels).
    field = _Factored(ctx, factors)
    known = {g: (constants[k], dict(rows[k])) for k, g in enumerate(used)}
    for a in tower.auxiliaries:
        given_constant = sympy.Rational(a.constant)
        value = (flint.fmpq(int(given_constant.p), int(given_constant.q)), {})
        for s, e in a.exponents:
            value = field.product(value, field.power(known[s], e))
        known[a.symbol] = value
    symbols = [[c.free_symbols for c in r.coefficients] for r in tower.relations]  # walked once
    named = set().union(*(s for row in symbols for s in row))
    for g in sorted(named & gens - set(known), key=str):
        known[g] = field.of_rational(to_flint(given[g].xreplace(fixed), ctx, free))
    for z, x in zip(free, ctx.gens(), strict=True):
        known[z] = field.of_poly(x)
    cache: dict = {}  # the coefficients' common parts converted once
    for j, rel in enumerate(tower.relations):
        allowed = gens | aux | set(order[:j])
        if rel.degree < 1 or not all(s <= allowed for s in symbols[j]):
            return False
        w = known.get(rel.coordinate)
        if w is None:  # a coordinate of the section's name but not its symbol
            return False
        terms = []
        for k, c in enumerate(rel.coefficients):
            term = field.walk(c, known, cache)
            if k == rel.degree and term[0] == 0:
                return False
            terms.append(field.product(term, field.power(w, k)))
        if field.total(terms)[0] != 0:
            return False
    if len(tower.equivalences) < tower.degree_bound:
        return False
    images = {_canonical_image(e, ctx, free) for e in tower.equivalences}
    if None in images or len(images) != len(tower.equivalences):
        return False  # the same map twice (distinct maps: distinct canonical images)
    return all(check_chain(e, model, d, fixed, free, seed=seed) for e in tower.equivalences)
