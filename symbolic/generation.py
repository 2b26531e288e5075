r"""Do the invariants found generate the whole field of view invariants?  Decided with a proof.

Let :math:`K = \mathbb{Q}(p) \cap \bigcap_v \mathbb{Q}(h_v(p, u_v))` be the field
of view invariants of ``d`` points (the paper's Eqs. 11-12), :math:`r` its
certified transcendence degree (``viewinv count``), and :math:`S` a set of
proven invariants (copies over the points) with :math:`r` independent among
them, so :math:`\mathbb{Q}(S) \subseteq K` and :math:`K` is algebraic over
:math:`\mathbb{Q}(S)`.  Three answers, each with its certificate:

``True``, trivially, when :math:`r = 0`: :math:`K` is algebraic over
:math:`\mathbb{Q}` inside :math:`\mathbb{Q}(p)`, and :math:`\mathbb{Q}` is
algebraically closed in a field of rational functions, so :math:`K = \mathbb{Q}`.

``True``, by *rational coordinates*: :math:`N - r` catalog coordinates
:math:`y` are kept, and each of the other :math:`r` coordinates is written as
a rational function of the invariants of :math:`S` and of :math:`y`, checked
by exact substitution (:class:`Rewriting`).  Then
:math:`\mathbb{Q}(p) = \mathbb{Q}(S)(y)`; counting transcendence degrees,
:math:`y` is algebraically independent over :math:`\mathbb{Q}(S)`, so
:math:`\mathbb{Q}(p)` is a purely transcendental extension of
:math:`\mathbb{Q}(S)`, in which :math:`\mathbb{Q}(S)` is algebraically closed.
:math:`K` is algebraic over :math:`\mathbb{Q}(S)` and inside
:math:`\mathbb{Q}(p)`, hence :math:`K = \mathbb{Q}(S)`.  The same substitution
rewrites any invariant in :math:`S` (:mod:`viewinv.symbolic.membership`).

``True``, by a *quadratic coordinate*, for an independent set: as above but
one coordinate :math:`w` is a root of a quadratic over :math:`\mathbb{Q}(S)(y)`
whose discriminant has an irreducible factor of odd exponent involving a kept
coordinate.  An element of :math:`\mathbb{Q}(p)` algebraic over
:math:`F = \mathbb{Q}(S)` but not in it would make
:math:`\mathbb{Q}(p) = F(y)(\sqrt{c})` with :math:`c \in F`, so the
discriminant over :math:`c` would be a square in :math:`F(y)`, which the odd
factor (free of :math:`c`'s variables) forbids.

``False``, by a *witness* (:class:`Witness`): a proven invariant :math:`J`
whose square (or cube) is a rational function :math:`R` of the basis (checked
by exact substitution) that is not a square (a cube) in the basis' field, nor
one times a product of the earlier witnesses' powers of the same exponent:
some irreducible factor has an exponent the power does not divide (linear
algebra over GF(2), GF(3) on the factors' exponents).  The basis is
algebraically independent, so its field :math:`F` is a rational function
field.  For squares, Kummer theory: :math:`J` is not in the field of the basis
and the square roots added before it.  For cubes the same holds over
:math:`F(\omega)` (:math:`\omega` a primitive cube root of unity), and the
classes stay independent there (a relation :math:`R^a = c^3` with
:math:`c \in F(\omega)` gives by the norm :math:`R^{2a} \in F^{*3}`, so
:math:`R^a \in F^{*3}`), so the :math:`n` cube roots have degree :math:`3^n`
over :math:`F`; the square roots' degree is a power of 2, prime to it, so no
witness lies in the field of the basis and of the others.  The missing
invariants are looked for as square roots of products of :math:`s`,
:math:`1 + s` and :math:`s/(1 + s)` over the copies on up to three points, and
as cube roots of products of the copies (a null space over GF(2), GF(3) of
their factors' exponents; on a model counted on jets only plain products of
copies, whose roots prove quickly), proven invariant like any other; a square
root is also shown by two integer catalogs (a small search) on which the set
agrees and :math:`J` does not (the other values of a cube root are not
rational in general, so none are sought).

``None`` otherwise, with the reason: neither certificate was reached.  For
``fixed-camera-unknown-attitude`` (d >= 3) no rational coordinates can exist:
they would give a rational configuration with prescribed squared cosines, and
for :math:`\cos^2 a_{12} = q` that needs :math:`(1 - q)/q` to be a sum of two
squares in :math:`\mathbb{Q}(q)`, which it is not (under an ordering with
:math:`q > 1` it is negative).
"""

import collections
import dataclasses
import functools
import itertools
import random
import time
from dataclasses import dataclass
from fractions import Fraction

import flint
import numpy as np
import sympy
from sympy.core.mul import _keep_coeff

from viewinv.errors import ViewinvError

from .copy_forms import copy_expression, copy_expressions
from .cross_section import CrossSection, cross_section_generation
from .fibre import FibreWitness, fibre_witness
from .flintfield import FlintRational, cleared_substitution, composed, flint_context, to_flint
from .lower import Copy, copies_largest_point_last, prove_invariance, refuted_at_a_point
from .model import OnePointModel, point_symbol
from .rank import residues_on_grid
from .scenario import Candidate, measurement_symbol, slot_symbol
from .tower import MAX_TOWER_POINTS, Tower, find_tower

__all__ = [
    "MAX_SQUARE_ROOT_POINTS",
    "Generation",
    "Rewriting",
    "Witness",
    "copy_expression",
    "decide_generation",
    "deferred_tower",
    "generator_symbol",
    "tower_reason",
]

#: Square-root invariants are looked for on tuples of at most this many points.
MAX_SQUARE_ROOT_POINTS = 3
#: The fixed points of a witness pair have integer coordinates in -WITNESS_RANGE..WITNESS_RANGE.
WITNESS_RANGE = 3
#: The moved point of a witness pair runs over the integer grid -_GRID.._GRID per coordinate.
_GRID = 3
#: The lifts of a root's exponents are all tried up to this many factors.
_MAX_LIFT_PARTS = 8
#: At most this many points of that grid are tried per draw (a seeded sample beyond).
_PAIR_GRID_POINTS = 2401
#: Proven roots of one exponent and number of points that add no class before the next are skipped.
_MAX_ROOT_TRIES = 3
#: Every combination of a null space's basis is tried when there are at most this many.
_MAX_SPAN = 1024
#: Else every sum of the null space's basis vectors is tried when it has at most this many.
_MAX_KERNEL_SPAN = 10

#: Rational catalogs tried for a non-zero determinant before the rational coordinates are given up.
_MAX_CATALOG_DRAWS = 20
#: Draws of the fixed points tried for a witness pair.
_PAIR_TRIES = 6
#: The reason's note for a tower certificate left for :func:`deferred_tower`.
_TOWER_DEFERRED = "not tried before the further invariants"
#: What introduces the tower's reason in an undecided answer's (after the cross-section's).
_TOWER_NOTE = "; tower certificate: "


@dataclass(frozen=True)
class Witness:
    """Proof that ``invariant`` on ``points`` is not a rational function of the set before it.

    ``square`` is its ``power``-th power (2, or 3 for a cube root) written
    in the basis' generator symbols (checked by exact substitution);
    ``square_class`` lists the irreducible factors of ``square`` whose
    exponent ``power`` does not divide; its class (the exponents modulo
    ``power``) is not in the span of the earlier witnesses' classes, so
    ``square`` is not a ``power``-th power in the field the set generates
    (Kummer theory: the basis is algebraically independent, so its field is
    a rational function field; see the module).  When found,
    two integer catalogs ``catalog_a`` and ``catalog_b`` show it: the set
    takes the values ``set_values`` at both, the invariant ``value_a`` and
    ``value_b``.
    """

    invariant: str
    points: tuple[int, ...]
    catalog: str
    measured: tuple[str, ...]
    square: sympy.Expr
    square_class: tuple[str, ...]
    catalog_a: tuple | None = None
    catalog_b: tuple | None = None
    set_values: tuple[Fraction, ...] | None = None
    value_a: Fraction | None = None
    value_b: Fraction | None = None
    #: The root's exponent: ``square`` is ``J**power`` (2, or 3 for a cube root).
    power: int = 2

    def to_json(self) -> dict:
        pair = self.catalog_a is not None
        return {
            "invariant": self.invariant,
            "points": list(self.points),
            "catalog": self.catalog,
            "measured": list(self.measured),
            "power": self.power,
            "square": str(self.square),
            "square_class": list(self.square_class),
            "catalog_a": [list(p) for p in self.catalog_a] if pair else None,
            "catalog_b": [list(p) for p in self.catalog_b] if pair else None,
            "set_values": [str(v) for v in self.set_values] if pair else None,
            "value_a": str(self.value_a) if pair else None,
            "value_b": str(self.value_b) if pair else None,
        }


@dataclass(frozen=True)
class FibreNeed:
    """Proof that ``invariant`` on ``points`` is not a rational function of the set before it.

    ``fibre`` (:mod:`viewinv.symbolic.fibre`) holds two rational catalogs on
    which every copy of the set takes the same values and the invariant two
    different ones, checked exactly, and ``complete``: no rational function
    of the set, whatever its denominator, takes the invariant's values.
    """

    invariant: str
    points: tuple[int, ...]
    catalog: str
    measured: tuple[str, ...]
    fibre: FibreWitness

    def to_json(self) -> dict:
        return {
            "invariant": self.invariant,
            "points": list(self.points),
            "catalog": self.catalog,
            "measured": list(self.measured),
            "fibre": self.fibre.to_json(),
        }


@dataclass(frozen=True)
class Rewriting:
    """Rational coordinates: every catalog coordinate from the set and the ``kept`` ones.

    ``solved`` maps a coordinate (``x_2``) to its expression in the
    generator symbols (:func:`generator_symbol`, ``I1[1,2]``) and the kept
    coordinates; ``generators`` lists each symbol with its catalog form.
    ``quadratic`` is ``(w, discriminant)`` when one coordinate ``w`` is not
    solved but is a root of a quadratic over the set and the kept
    coordinates, whose discriminant has the irreducible factor ``odd_factor``
    (odd exponent, involving a kept coordinate).
    """

    kept: tuple[sympy.Symbol, ...]
    solved: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    generators: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    quadratic: tuple[sympy.Symbol, sympy.Expr] | None = None
    odd_factor: str | None = None

    def to_json(self) -> dict:
        return {
            "kept": [str(s) for s in self.kept],
            "solved": {str(c): str(e) for c, e in self.solved},
            "generators": {str(g): str(e) for g, e in self.generators},
            "quadratic": None
            if self.quadratic is None
            else {
                "coordinate": str(self.quadratic[0]),
                "discriminant": str(self.quadratic[1]),
                "odd_factor": self.odd_factor,
            },
        }


@dataclass(frozen=True)
class Generation:
    """Whether the set generates the field, and its certificate.

    ``generates`` is the answer for the whole set (the transcendence basis
    ``basis`` and the ``added`` invariants' copies, together ``copies``);
    ``basis_generates`` the answer for the basis alone: ``False`` when
    ``witnesses`` show what it misses (or the whole set does not generate),
    the set's answer when the set is the basis, and ``None`` (not decided)
    when copies beyond the basis were needed with no witness that the basis
    misses them.
    """

    generates: bool | None
    method: str
    reason: str
    basis: tuple[Copy, ...]
    copies: tuple[Copy, ...]
    added: tuple[Candidate, ...] = ()
    witnesses: tuple["Witness | FibreNeed", ...] = ()
    rewriting: Rewriting | None = None
    seconds: float = 0.0
    section: "CrossSection | None" = None
    tower: "Tower | None" = None

    @property
    def basis_generates(self) -> bool | None:
        if self.witnesses or self.generates is False:
            return False  # a witness, or the larger set already misses something
        if self.generates and set(self.copies) > set(self.basis):
            return None  # more copies were used and nothing shows the basis needs them
        return self.generates

    def to_json(self) -> dict:
        return {
            "answer": self.generates,
            "method": self.method,
            "reason": self.reason,
            "basis_generates": self.basis_generates,
            "witnesses": [w.to_json() for w in self.witnesses],
            "rewriting": None if self.rewriting is None else self.rewriting.to_json(),
            "cross_section": None if self.section is None else self.section.to_json(),
            "tower": None if self.tower is None else self.tower.to_json(),
            "seconds": round(self.seconds, 4),
        }


# --------------------------------------------------------------------------- copies


def generator_symbol(copy: Copy) -> sympy.Symbol:
    """The symbol naming one copy in rewritings: ``I1[1,2]`` for I1 on points 1 and 2."""
    return sympy.Symbol(f"{copy.candidate}[{','.join(map(str, copy.points))}]")


def _is_zero(expr) -> bool:
    """Whether a rational function is identically zero (reduced exactly by python-flint)."""
    gens = sorted(expr.free_symbols, key=str)
    if not gens:
        return expr == 0
    return to_flint(expr, flint_context(gens), gens).is_zero()


def _copies_exprs(copies, candidates, coordinates) -> list[sympy.Expr]:
    by_name = {c.name: c for c in candidates}
    return [copy_expression(by_name[k.candidate], k.points, coordinates) for k in copies]


# --------------------------------------------------------------------------- rational coordinates


def _det(rows: list[list]):
    """Determinant of a small square matrix of flint polynomials (Laplace expansion, n <= 3)."""
    if len(rows) == 1:
        return rows[0][0]
    total = None
    for j, entry in enumerate(rows[0]):
        if entry.is_zero():
            continue
        minor = _det([r[:j] + r[j + 1 :] for r in rows[1:]])
        term = entry * minor if j % 2 == 0 else -(entry * minor)
        total = term if total is None else total + term
    return rows[0][0] * 0 if total is None else total


@dataclass(frozen=True)
class _Determinant:
    """A Cramer determinant kept as its matrix of flint polynomials.

    Called at a point, the entries are evaluated and then the small determinant taken: the value
    of the expanded determinant there (evaluation is a ring map), without evaluating the
    expansion, which has hundreds of thousands of terms for the uncalibrated camera at six
    points.
    """

    rows: tuple

    def __call__(self, *point):
        return _det([[entry(*point) for entry in row] for row in self.rows])


def _solve_point(eqs, unknowns: list[str]) -> tuple[dict, _Determinant] | None:
    """The unique solution of ``eqs`` (flint polynomials = 0), when linear in ``unknowns``.

    Cramer's rule in python-flint's multivariate polynomials: ``{name: (num, den)}`` and the
    determinant as its matrix.
    """
    rows, rhs = [], []
    names = list(eqs[0].context().names())
    idx = [names.index(u) for u in unknowns]
    at_zero = dict.fromkeys(unknowns, 0)
    for eq in eqs:
        if any(sum(m[i] for i in idx) > 1 for m in eq.monoms()):
            return None
        rows.append([eq.derivative(u) for u in unknowns])
        rhs.append(-eq.subs(at_zero))
    det = _det(rows)
    if det.is_zero():
        return None
    solution = {
        u: (_det([[*r[:j], b, *r[j + 1 :]] for r, b in zip(rows, rhs, strict=True)]), det)
        for j, u in enumerate(unknowns)
    }
    return solution, _Determinant(tuple(map(tuple, rows)))


def _solve_in_blocks(eqs, unknowns: list[str]) -> tuple[dict, list] | None:
    """Solve ``eqs`` for ``len(eqs)`` of ``unknowns``, block by block (None if not found).

    All at once by :func:`_solve_point` when the equations are jointly linear
    in some choice of the unknowns; else a smallest block of equations linear
    in as many unknowns is solved first, substituted into the others (their
    numerators, :func:`~viewinv.symbolic.flintfield.cleared_substitution`), the
    rest solved the same way, and the block's solution back-substituted: a
    triangular system such as ``z_2 = I1[2]`` then ``x_1 z_2 (z_2 - 1) = I3 y_2
    (z_1 - 1)``.  Returns ``{name: FlintRational}`` (free of the solved
    unknowns) and every block's Cramer determinant (as its matrix,
    :class:`_Determinant`); where they are all non-zero
    each block's solution is the unique one, so the true coordinates are given
    back (:func:`rational_coordinates`).
    """
    for chosen in itertools.combinations(unknowns, len(eqs)):
        found = _solve_point(eqs, list(chosen))
        if found is not None:
            sol, det = found
            return {u: FlintRational.make(*nd) for u, nd in sol.items()}, [det]
    names = list(eqs[0].context().names())
    for size in range(1, len(eqs)):
        for rows in itertools.combinations(range(len(eqs)), size):
            block = [eqs[r] for r in rows]
            for chosen in itertools.combinations(unknowns, size):
                found = _solve_point(block, list(chosen))
                if found is None:
                    continue
                sol, det = found
                values = {u: FlintRational.make(*nd) for u, nd in sol.items()}
                rest = [e for r, e in enumerate(eqs) if r not in rows]
                for u, v in values.items():
                    rest = [cleared_substitution(e, names.index(u), v) for e in rest]
                if any(e.is_zero() for e in rest):
                    continue
                inner = _solve_in_blocks(rest, [u for u in unknowns if u not in chosen])
                if inner is None:
                    continue
                later, dets = inner
                try:
                    for u in chosen:
                        for w, v in later.items():
                            values[u] = composed(values[u], names.index(w), v)
                except ZeroDivisionError:  # the block's determinant vanishes on the later solution
                    continue
                return {**values, **later}, [det, *dets]
    return None


def _nonzero_at_catalog_values(determinants, exprs, coords, d: int) -> bool:
    """Whether every determinant is non-zero at a rational catalog, the generators at their values.

    A polynomial in the catalog coordinates and the generators that is non-zero
    at one catalog, with the generators replaced by their catalog forms, is
    not identically zero after that substitution.  The catalogs tried are
    small integers; one where a catalog form has a pole is skipped.  The
    determinants' variables are ``coords`` then one generator per expression.
    """
    ctx = flint_context(coords)
    forms = [to_flint(e, ctx, coords) for e in exprs]  # reduced: a pole is a zero denominator
    rng = random.Random(len(coords) * 1009 + d)
    for _ in range(_MAX_CATALOG_DRAWS):
        at = [flint.fmpq(rng.randint(-9, 9)) for _ in coords]
        dens = [f.den(*at) for f in forms]
        if any(den == 0 for den in dens):  # a pole: another catalog
            continue
        values = [f.num(*at) / den for f, den in zip(forms, dens, strict=True)]
        if all(det(*at, *values) != 0 for det in determinants):
            return True
    return False


def _quadratic(eq, own) -> tuple | None:
    """``(w, discriminant)`` for the first coordinate ``w`` of ``own`` in which ``eq`` is quadratic."""
    for w in own:
        poly = sympy.Poly(eq, w)
        if poly.degree() == 2:
            a, b, c = (poly.coeff_monomial(w**e) for e in (2, 1, 0))
            return w, sympy.expand(b**2 - 4 * a * c)
    return None


def _odd_factor(delta, kept) -> str | None:
    """An irreducible factor of ``delta`` with an odd exponent that involves a kept coordinate."""
    gens = sorted(delta.free_symbols, key=str)
    _, fs = _factors(delta, gens)
    names = {str(k) for k in kept}
    for g, e in fs.values():
        if e % 2 and names & {str(gens[v]) for m in g.monoms() for v, x in enumerate(m) if x}:
            return str(_to_sympy(g, gens))
    return None


def rational_coordinates(
    copies, exprs, coordinates, d, *, allow_quadratic: bool = False
) -> Rewriting | None:
    """Rational coordinates over the set, point by point (None if not found).

    The copies ending at point ``i`` (largest point) give equations in the
    coordinates of point ``i``; as many of them as there are copies are
    solved for, the others kept, all at once or block by block when the
    system is triangular (:func:`_solve_in_blocks`).  The result is exact:
    each block is linear in its solved coordinates and the true coordinates
    solve it once the generators take their catalog forms (the equations are
    the numerators of ``copy - generator``, and of the later equations with
    an earlier block's solution substituted), so Cramer's rule gives them back
    whenever every block's determinant is not identically zero there, which a
    non-zero value at one rational catalog shows
    (:func:`_nonzero_at_catalog_values`).  With ``allow_quadratic`` (for an
    algebraically independent set only), one equation may instead be
    quadratic in one coordinate ``w``: then ``w`` stays a symbol in the
    later solutions, and the discriminant must have an irreducible factor of
    odd exponent involving a kept coordinate (:class:`Rewriting` ``quadratic``).
    """
    gens = [generator_symbol(k) for k in copies]
    coords = [point_symbol(c, i) for i in range(d) for c in coordinates]
    symbols = coords + gens
    ctx = flint_context(symbols)
    flint_gens = [to_flint(g, ctx, symbols) for g in gens]
    solved_flint: dict = {}
    by_end: dict[int, list[int]] = {}
    for t, k in enumerate(copies):
        by_end.setdefault(max(k.points), []).append(t)
    solved: dict[sympy.Symbol, sympy.Expr] = {}
    kept: list[sympy.Symbol] = []
    determinants: list = []
    quadratic = None
    for i in range(1, d + 1):
        own = [point_symbol(c, i - 1) for c in coordinates]
        ts = by_end.get(i, [])
        if len(ts) > len(own):
            return None
        if not ts:
            kept += own
            continue
        try:
            eqs = [
                (to_flint(exprs[t], ctx, symbols, values=dict(solved_flint)) - flint_gens[t]).num
                for t in ts
            ]
        except ZeroDivisionError:  # an earlier solution makes a copy's denominator vanish
            return None
        found = _solve_in_blocks(eqs, [c.name for c in own])
        if found is None:
            if not (allow_quadratic and quadratic is None and len(ts) == 1):
                return None
            eq = FlintRational(eqs[0], ctx.constant(1)).to_sympy(symbols)
            quadratic = _quadratic(eq, own)
            if quadratic is None:
                return None
            kept += [c for c in own if c != quadratic[0]]
            continue
        sol, dets = found
        chosen = [c for c in own if c.name in sol]
        for c in chosen:
            solved_flint[c] = sol[c.name]
            solved[c] = solved_flint[c].to_sympy(symbols)
        determinants += dets
        kept += [c for c in own if c not in chosen]
    if not _nonzero_at_catalog_values(determinants, exprs, coords, d):
        return None
    odd = None
    if quadratic is not None:
        odd = _odd_factor(quadratic[1], kept)
        if odd is None:
            return None
    return Rewriting(
        tuple(kept), tuple(solved.items()), tuple(zip(gens, exprs, strict=True)), quadratic, odd
    )


# --------------------------------------------------------------------------- square roots


#: The elements whose products are tried as squares: s, 1 + s and s/(1 + s) for each copy s.
_TRANSFORMS = (lambda e: e, lambda e: 1 + e, lambda e: e / (1 + e))


def _slot_map(k_from: tuple[int, ...], coordinates, n_meas: int) -> dict:
    out = {slot_symbol(c, s): slot_symbol(c, t) for s, t in enumerate(k_from) for c in coordinates}
    out.update(
        {
            measurement_symbol(j + 1, s): measurement_symbol(j + 1, t)
            for s, t in enumerate(k_from)
            for j in range(n_meas)
        }
    )
    return out


def _factors(expr, gens) -> tuple[sympy.Rational, dict]:
    """Constant and irreducible factors (key -> (flint poly, exponent)) of ``expr``.

    Exponents of the denominator's factors are negative; factoring is flint's
    (exact, over the rationals); the key is the factor's sympy text, the same
    whatever the order of ``gens``.
    """
    const, out = _factored(sympy.sympify(expr), tuple(gens))
    return const, dict(out)


@functools.lru_cache(maxsize=4096)
def _factored(expr, gens) -> tuple[sympy.Rational, tuple]:
    """:func:`_factors` (its items), cached: the root passes factor the same copies again."""
    value = to_flint(expr, flint_context(gens), gens)
    out: dict = {}
    const = sympy.Integer(1)
    for part, sign in ((value.num, 1), (value.den, -1)):
        c, fs = part.factor()
        const *= sympy.Rational(int(c.p), int(c.q)) ** sign
        for g, e in fs:
            key = str(_to_sympy(g, gens))
            out[key] = (g, out.get(key, (g, 0))[1] + sign * int(e))
    return const, tuple(out.items())


def _combine(factored, combo) -> tuple[sympy.Rational, dict]:
    """The product of the factored elements, each to the power of its entry in ``combo``."""
    const = sympy.Integer(1)
    out: dict = {}
    for (c, fs), bit in zip(factored, combo, strict=True):
        if not bit:
            continue
        const *= c**bit
        for key, (g, e) in fs.items():
            out[key] = (g, out.get(key, (g, 0))[1] + bit * e)
    return const, out


def _span(basis: list[list[int]], power: int) -> list[tuple[int, ...]]:
    """Non-zero combinations of the null space's ``basis`` over GF(``power``), fewest vectors first.

    Every coefficient (the first non-zero one 1: a root and its powers prime to ``power`` have
    the same class) while there are at most :data:`_MAX_SPAN` combinations, else coefficients 1
    only (the sums of subsets) up to :data:`_MAX_KERNEL_SPAN` vectors, else the basis itself.
    """
    n = len(basis)
    if power**n <= _MAX_SPAN:
        others = range(1, power)
    elif n <= _MAX_KERNEL_SPAN:
        others = (1,)
    else:
        return [tuple(v) for v in basis]
    out = []
    for size in range(1, n + 1):
        for chosen in itertools.combinations(range(n), size):
            for rest in itertools.product(others, repeat=size - 1):
                coefficients = (1, *rest)
                out.append(
                    tuple(
                        sum(c * basis[i][j] for c, i in zip(coefficients, chosen, strict=True))
                        % power
                        for j in range(len(basis[0]))
                    )
                )
    return out


def _root_degree(product, power: int) -> int:
    """The degree of the ``power``-th root of a factored product (numerator or denominator)."""
    return max(
        sum(g.total_degree() * e for g, e in product[1].values() if e > 0) // power,
        sum(-g.total_degree() * e for g, e in product[1].values() if e < 0) // power,
    )


def _lowest_lift(factored, combo, power: int) -> tuple[int, ...]:
    """``combo`` (exponents mod ``power``) lifted to the product whose root has the lowest degree.

    Each non-zero exponent ``r`` is lifted to ``r`` or ``r - power`` (the roots differ by a
    product of copies, so the class is the same); all lifts are tried up to
    :data:`_MAX_LIFT_PARTS` non-zero entries, else the balanced one.
    """
    where = [i for i, e in enumerate(combo) if e]
    if len(where) > _MAX_LIFT_PARTS:
        return tuple(e - power if 2 * e > power else e for e in combo)
    # The degrees only (integers): each element's factors as (key, degree, exponent).
    parts = {
        i: [(key, g.total_degree(), e) for key, (g, e) in factored[i][1].items()] for i in where
    }
    best = None
    for shifts in itertools.product((0, 1), repeat=len(where)):
        lifted = list(combo)
        for i, shift in zip(where, shifts, strict=True):
            lifted[i] -= shift * power
        exponents: dict = {}
        degrees: dict = {}
        for i in where:
            for key, degree, e in parts[i]:
                exponents[key] = exponents.get(key, 0) + lifted[i] * e
                degrees[key] = degree
        up = sum(degrees[key] * e for key, e in exponents.items() if e > 0) // power
        down = sum(-degrees[key] * e for key, e in exponents.items() if e < 0) // power
        key = (max(up, down), sum(map(abs, lifted)))
        if best is None or key < best[0]:
            best = (key, tuple(lifted))
    return best[1]


def _square_root(factored, gens, power: int = 2, sign: int = 1) -> sympy.Expr | None:
    """``sign`` times the ``power``-th root of a factored product, if it is a perfect power in Q(gens).

    Written as :func:`sympy.factor` writes it (:func:`_factor_form`).
    """
    const, fs = factored
    if (power % 2 == 0 and const <= 0) or any(e % power for _, e in fs.values()):
        return None
    root_c = sympy.sign(const) * sympy.root(abs(const), power)
    if not root_c.is_Rational:
        return None
    return _factor_form(
        sign * root_c, [(_to_sympy(g, gens), e // power) for g, e in fs.values() if e]
    )


def _factor_form(const, powers) -> sympy.Expr:
    """``const`` times the product of ``g ** e`` over ``powers``, as :func:`sympy.factor` writes it.

    Each ``g`` is irreducible over Q and no two are associate (a factorization's), so factoring
    again only normalizes each: an integer primitive polynomial with a positive leading
    coefficient in sympy's order of its symbols, the rest joining the constant.  That is done
    here without the factorization (a test compares the two).
    """
    coeff = sympy.Rational(const)
    if coeff == 0:
        return sympy.Integer(0)
    parts = []
    for g, e in powers:
        den, poly = sympy.Poly(g).clear_denoms(convert=True)
        content, prim = poly.primitive()
        if prim.LC() < 0:
            content, prim = -content, -prim
        coeff *= (sympy.Rational(content) / den) ** e
        parts.append(prim.as_expr() ** e)
    return _keep_coeff(coeff, sympy.Mul(*parts))


def _to_sympy(poly, gens) -> sympy.Expr:
    """A flint polynomial over ``gens`` as a sympy expression (cached: factors recur)."""
    key = (str(poly), poly.context().names(), tuple(gens))
    found = _SYMPY_FORMS.get(key)
    if found is None:
        if len(_SYMPY_FORMS) >= _MAX_SYMPY_FORMS:
            _SYMPY_FORMS.clear()
        one = poly.context().constant(1)
        found = _SYMPY_FORMS[key] = FlintRational(poly, one).to_sympy(gens)
    return found


#: Sympy forms of flint polynomials, by their text, context names and target symbols.
_SYMPY_FORMS: dict = {}
_MAX_SYMPY_FORMS = 8192


def _kernel_mod(rows: list[list[int]], e: int = 2) -> list[list[int]]:
    """A basis of the left null space over GF(e) of ``rows`` (combinations giving 0; e prime)."""
    n = len(rows)
    m = len(rows[0]) if rows else 0
    aug = [[v % e for v in row] + [int(i == j) for j in range(n)] for i, row in enumerate(rows)]
    r = 0
    for c in range(m):
        piv = next((i for i in range(r, n) if aug[i][c]), None)
        if piv is None:
            continue
        aug[r], aug[piv] = aug[piv], aug[r]
        inv = pow(aug[r][c], -1, e)
        aug[r] = [(a * inv) % e for a in aug[r]]
        for i in range(n):
            if i != r and aug[i][c]:
                f = aug[i][c]
                aug[i] = [(a - f * b) % e for a, b in zip(aug[i], aug[r], strict=True)]
        r += 1
    return [row[m:] for row in aug[r:]]


def _square_root_candidates(
    model: OnePointModel, patterns, k: int, prefix: str, power: int = 2, transforms=None
):
    """Proven k-point invariants that are ``power``-th roots of products over the patterns' copies.

    Yields them one by one, lowest degree first (each proven before it is yielded).

    The products are of ``transforms`` of the copies (for squares ``s``,
    ``1 + s`` and ``s/(1 + s)``; for cubes the copies themselves), the
    copies on ordered tuples of the ``k`` slots (an invariant need not be
    symmetric); the exponents are a null space over GF(``power``) of their
    irreducible factors' exponents.
    """
    transforms = _TRANSFORMS if transforms is None else transforms
    coords = model.coordinates
    views = model.scenario.views
    n_meas = [len(v.measurements) for v in views]
    slots = [slot_symbol(c, s) for s in range(k) for c in coords]
    elements = []
    for cand in patterns:
        if cand.arity > k:
            continue
        seen = set()
        for tup in itertools.permutations(range(k), cand.arity):
            cat = cand.catalog.xreplace(_slot_map(tup, coords, 0))
            if cat in seen or -cat in seen:
                continue  # a (skew-)symmetric invariant: this order is the same copy, up to sign
            seen.add(cat)
            meas = [
                m.xreplace(_slot_map(tup, coords, n))
                for m, n in zip(cand.measured, n_meas, strict=True)
            ]
            for kind, f in enumerate(transforms):
                elements.append((f(cat), [f(m) for m in meas], (cand.name, tup, kind)))
    factored = [_factors(cat, slots) for cat, _, _ in elements]
    keys = sorted({f for _, fs in factored for f in fs})
    rows = [[fs[f][1] if f in fs else 0 for f in keys] for _, fs in factored]
    measured_factored = [
        [
            _factors(m[v], [measurement_symbol(j + 1, s) for s in range(k) for j in range(n)])
            for _, m, _ in elements
        ]
        for v, n in enumerate(n_meas)
    ]
    basis = _kernel_mod(rows, power)
    combos = _span(basis, power)
    # Over the copies themselves, each class's representative of lowest degree (every exponent r
    # or r - power: the roots differ by a product of copies); with the transforms s, 1 + s and
    # s/(1 + s), the null space's 0/1 vectors as they come (the product of cosines over a triangle
    # for an unknown attitude, not a lower-degree quotient of it by a cosine squared).
    if len(transforms) == 1:
        combos = [_lowest_lift(factored, c, power) for c in combos]
    sigma = {}
    for _, _, (name, tup, _kind) in elements:
        sigma.setdefault((name, tup), sympy.Symbol(f"s{len(sigma)}"))
    proposals = []
    for combo in combos:
        if not any(combo):
            continue
        parts = tuple((*e[2], bit) for e, bit in zip(elements, combo, strict=True) if bit)
        # Trivial when the product is already a power in the copies' own field.
        in_copies = sympy.Mul(
            *(transforms[kind](sigma[(n, t)]) ** bit for n, t, kind, bit in parts)
        )
        if not _square_class(in_copies, list(sigma.values()), power):
            continue
        product = _combine(factored, combo)
        if any(e % power for _, e in product[1].values()):
            continue
        degree = _root_degree(product, power)
        proposals.append((degree, len(parts), combo, parts, product))
    proposals.sort(key=lambda t: t[:2])
    for *_, combo, _parts, product in proposals:
        cat = _square_root(product, slots, power)
        if cat is None or not cat.free_symbols:
            continue
        used = {s.name.partition("#")[2] for s in cat.free_symbols}
        if len(used) != k:
            continue
        forms = []
        for v in range(len(views)):
            msyms = [measurement_symbol(j + 1, s) for s in range(k) for j in range(n_meas[v])]
            product_v = _combine(measured_factored[v], combo)
            form = _square_root(product_v, msyms, power)
            if form is None:
                break
            forms.append((form, product_v, msyms))
        else:
            for sign in (1, -1):
                cand = Candidate(
                    f"{prefix}1",
                    k,
                    cat,
                    tuple(
                        form if sign == 1 else _square_root(p, m, power, sign)
                        for form, p, m in forms
                    ),
                    tuple(range(1, k + 1)),
                    "generation",
                )
                if refuted_at_a_point(cand, model):
                    continue
                if all(p.holds for p in prove_invariance(cand, model)):
                    yield cand, _parts
                    break


def _rational_point(d, n_coords, seed) -> list[list[int]]:
    rng = np.random.default_rng(seed % 2**63)
    return [
        [int(v) for v in rng.integers(-WITNESS_RANGE, WITNESS_RANGE + 1, size=n_coords)]
        for _ in range(d)
    ]


def _evaluate(value, point) -> Fraction | None:
    """A flint rational function at the integer catalog ``point`` (flattened), exactly."""
    args = [flint.fmpq(v) for row in point for v in row]
    den = value.den(*args)
    if den == 0:
        return None
    q = value.num(*args) / den
    return Fraction(int(q.p), int(q.q))


def _square_class(expr, gens, power: int = 2) -> dict:
    """The class of a rational function modulo ``power``-th powers: exponents mod ``power``.

    Keys are its irreducible factors (and the constant's primes, and -1 for
    squares) whose exponent ``power`` does not divide; values the exponents
    modulo ``power``.
    """
    const, fs = _factors(expr, gens)
    out = {key: e % power for key, (_, e) in fs.items() if e % power}
    if const < 0 and power == 2:
        out["-1"] = 1
    primes: dict = {}
    for part, sign in ((const.p, 1), (const.q, -1)):
        for prime, e in sympy.factorint(abs(part)).items():
            primes[prime] = primes.get(prime, 0) + sign * e
    out.update({str(q): e % power for q, e in primes.items() if e % power})
    return out


def _in_span(vectors: list[dict], vector: dict, power: int = 2) -> bool:
    """Whether ``vector`` (exponents over GF(power)) is a combination of ``vectors``."""
    keys = sorted({k for v in [*vectors, vector] for k in v})
    rows = [[v.get(k, 0) for k in keys] for v in vectors]
    target = [vector.get(k, 0) for k in keys]
    rank = len(vectors) - len(_kernel_mod(rows, power)) if rows else 0
    with_target = len(vectors) + 1 - len(_kernel_mod([*rows, target], power))
    return with_target == rank


def _square_in_set(parts, tup, basis_index, gens_by_copy, transforms=None):
    """``J^e`` on the copy ``tup`` as a rational function of the basis symbols (None if outside)."""
    transforms = _TRANSFORMS if transforms is None else transforms
    factors = []
    for name, sub, kind, exponent in parts:
        copy = Copy(name, tuple(tup[s] + 1 for s in sub))
        if copy not in basis_index:
            return None
        factors.append(transforms[kind](gens_by_copy[copy]) ** exponent)
    return sympy.Mul(*factors)


def _pair(cand, points, copies, everything, coords, d, seed) -> tuple | None:
    """Two integer catalogs differing in one point: the set equal there, ``cand`` not.

    A small search: the other points are drawn (seeded), the last point of
    ``points`` runs over a grid; values are compared modulo a prime first and
    every pair kept is then checked exactly.
    """
    moved = points[-1] - 1
    # Only the copies on the moved point can change; the others are equal at both catalogs.
    movers = [k for k in copies if moved + 1 in k.points]
    exprs = _copies_exprs(movers, everything, coords)
    new = copy_expression(cand, points, coords)
    gens = [point_symbol(c, i) for i in range(d) for c in coords]
    ctx = flint_context(gens)
    exact = [to_flint(e, ctx, gens) for e in [*exprs, new]]
    grid = list(itertools.product(range(-_GRID, _GRID + 1), repeat=len(coords)))
    if len(grid) > _PAIR_GRID_POINTS:
        # Many coordinates per point: a seeded sample of the grid (the pair only illustrates).
        grid = random.Random(seed).sample(grid, _PAIR_GRID_POINTS)
    # Points that share the values of every mover share those of each: the movers, smallest
    # first, keep only the points whose values so far are shared (the same groups, in the
    # same grid order).
    order = sorted(range(len(movers)), key=lambda t: len(exact[t].num) + len(exact[t].den))
    for attempt in range(_PAIR_TRIES):
        base = _rational_point(d, len(coords), seed + attempt)
        groups: dict = {}
        fixed = [None if i == moved else v for i, row in enumerate(base) for v in row]
        shared = [(q, ()) for q in grid]
        for t in [*order, len(movers)]:
            values = residues_on_grid([exact[t]], fixed, [q for q, _ in shared])
            shared = [(q, (*key, *v)) for (q, key), v in zip(shared, values, strict=True) if v]
            if t < len(movers):
                seen = collections.Counter(key for _, key in shared)
                shared = [(q, key) for q, key in shared if seen[key] > 1]
        for q, values in shared:  # the movers' values (in their order here), then cand's
            point = [list(row) for row in base]
            point[moved] = list(q)
            groups.setdefault(values[:-1], []).append((values[-1], point))
        for members in groups.values():
            for (ja, pa), (jb, pb) in itertools.combinations(members, 2):
                if ja == jb:
                    continue
                va = [_evaluate(e, pa) for e in exact]
                vb = [_evaluate(e, pb) for e in exact]
                if None in va or None in vb or va[:-1] != vb[:-1] or va[-1] == vb[-1]:
                    continue
                every = [to_flint(e, ctx, gens) for e in _copies_exprs(copies, everything, coords)]
                values_a = tuple(_evaluate(e, pa) for e in every)
                if None in values_a or values_a != tuple(_evaluate(e, pb) for e in every):
                    continue
                return tuple(map(tuple, pa)), tuple(map(tuple, pb)), values_a, va[-1], vb[-1]
    return None


@dataclass(frozen=True)
class _BasisContext:
    """The basis as the root witnesses use it: its copies, their symbols and catalog forms."""

    index: frozenset
    symbols: dict
    gens: tuple
    exprs: tuple


def _basis_context(copies, exprs) -> _BasisContext:
    """The context of ``copies`` with their catalog forms ``exprs``."""
    symbols = {k: generator_symbol(k) for k in copies}
    return _BasisContext(frozenset(copies), symbols, tuple(symbols.values()), tuple(exprs))


def _add_root_copies(
    cand, parts, power, transforms, d, basis: _BasisContext, classes, found, earlier, coords, seed
) -> bool:
    """Copies of the root ``cand`` on the ``d`` points whose class is new: witnesses appended.

    A copy is kept when its ``power``-th power, written in the basis
    symbols, is not in the span (over GF(power)) of the earlier witnesses'
    classes; its identity ``J**power = R(basis)`` is checked by exact
    substitution.  Two integer catalogs are looked for only for square roots
    (the other values of a cube root are not rational in general).  Returns
    whether any copy was kept (``found``, the lists of all copies and of
    witnesses, and ``classes`` extended).
    """
    all_copies, witnesses = found
    gens, exprs = basis.gens, basis.exprs
    used = False
    k = cand.arity
    for tup in itertools.combinations(range(d), k):
        square = _square_in_set(parts, tup, basis.index, basis.symbols, transforms)
        if square is None:
            continue
        cls = _square_class(square, gens, power)
        if not cls or _in_span(classes, cls, power):
            continue
        points = tuple(i + 1 for i in tup)
        value = copy_expression(cand, points, coords)
        if not _is_zero(square.xreplace(dict(zip(gens, exprs, strict=True))) - value**power):
            continue  # pragma: no cover - the root is exact by construction
        pair = None
        if power == 2:
            pair = _pair(cand, points, all_copies, [*earlier, cand], coords, d, seed)
        classes.append(cls)
        catalog, measured = Candidate(
            cand.name, k, cand.catalog, cand.measured, points, cand.origin
        ).text()
        witnesses.append(
            Witness(
                cand.name,
                points,
                catalog,
                tuple(measured),
                square,
                tuple(sorted(cls)),
                *(pair if pair is not None else (None,) * 5),
                power=power,
            )
        )
        all_copies.append(Copy(cand.name, points))
        used = True
    return used


# --------------------------------------------------------------------------- the decision


def decide_generation(
    model: OnePointModel,
    d: int,
    target: int,
    certified: bool,
    invariants: tuple[Candidate, ...],
    copies: tuple[Copy, ...],
    *,
    seed: int = 0,
    square_roots: bool = True,
    further: tuple[Candidate, ...] = (),
    earlier: Generation | None = None,
    tower: bool = True,
) -> Generation:
    """Whether the copies of ``invariants`` generate the field of view invariants of ``d`` points.

    Parameters
    ----------
    model : OnePointModel
        The scenario's model.
    d : int
        Number of points.
    target : int
        The certified transcendence degree (the count's upper bound).
    certified : bool
        Whether ``copies`` are ``target`` independent proven invariants.
    invariants, copies
        The proven invariants (patterns) and their independent copies.
    seed : int
        Seed of the witness catalogs.
    square_roots : bool
        Whether square roots of ``1 + s`` and ``s/(1 + s)`` are tried too (their exact proofs
        compose the measured forms with the model, too large for a model counted on jets);
        square and cube roots of products of the copies themselves are always tried.
    further : tuple of Candidate
        Further proven invariants (:mod:`viewinv.symbolic.completion`), not used to choose the
        basis or the roots: after the roots, each is added when a complete fibre witness
        (:mod:`viewinv.symbolic.fibre`) shows it outside the set's field; the others are
        offered to the cross-section, which adds a copy of one with a sign witness of its need.
    earlier : Generation, optional
        The undecided answer of this call without ``further`` (same model, points, invariants,
        basis, seed and ``square_roots``): its roots, witnesses and copies are taken instead of
        searched again (the search is deterministic: it would find the same ones), unless a
        further invariant has the name of one of them (the roots are then searched again,
        named around the further invariants).
    tower : bool
        Whether the tower certificate is tried.  A first pass that further invariants may
        follow leaves it out (the reason says so); :func:`deferred_tower` tries it afterwards
        on that pass's set.

    Examples
    --------
    >>> from viewinv.symbolic.invariants import find_invariants
    >>> from viewinv.symbolic.presets import get_preset
    >>> g = find_invariants(get_preset("line"), 2).generation
    >>> g.generates, g.method, g.rewriting.solved
    (True, 'rational coordinates', ((x_1, I1[1]*y_1), (x_2, I1[2]*y_2)))
    """
    start = time.perf_counter()

    def done(*args, **kwargs):
        return Generation(*args, **kwargs, seconds=time.perf_counter() - start)

    coords = model.coordinates
    if not certified:
        return done(
            None,
            "none",
            "the count is not certified (the search did not reach the upper bound)",
            copies,
            copies,
        )
    if target == 0:
        return done(
            True,
            "trivial",
            "no invariants: the field is algebraic over Q inside Q(p), so it is Q",
            (),
            (),
        )
    if earlier is not None and {c.name for c in earlier.added} & {c.name for c in further}:
        earlier = None  # a further invariant named as one of its roots: the roots searched again
    if earlier is not None:
        if (
            earlier.generates is not None
            or earlier.basis != tuple(copies)
            or not all(isinstance(w, Witness) for w in earlier.witnesses)
        ):
            raise ViewinvError("earlier must be an undecided answer on the same basis")
        return _decided_from_roots(
            model, d, target, invariants, copies, seed, square_roots, further, done, earlier, tower
        )
    exprs = _copies_exprs(copies, invariants, coords)
    rewriting = rational_coordinates(copies, exprs, coords, d, allow_quadratic=True)
    if rewriting is None or rewriting.quadratic is not None:
        # The count's copies may put a point where its coordinates are not solvable linearly
        # (two brackets on it): other independent copies of the same invariants, each with its
        # largest point last, generate a field just as certified when they give coordinates.
        other = copies_largest_point_last(model, d, invariants, target)
        if other is not None and other != tuple(copies):
            found = rational_coordinates(other, _copies_exprs(other, invariants, coords), coords, d)
            if found is not None:
                copies, rewriting = other, found
    if rewriting is not None and rewriting.quadratic is None:
        return done(
            True,
            "rational coordinates",
            "each catalog coordinate is a rational function of the set and of kept coordinates",
            copies,
            copies,
            rewriting=rewriting,
        )
    if rewriting is not None:
        return done(
            True,
            "quadratic coordinate",
            f"each catalog coordinate but {rewriting.quadratic[0]} is a rational function of the "
            f"set and of kept coordinates; {rewriting.quadratic[0]} is a root of a quadratic "
            f"whose discriminant has the factor {rewriting.odd_factor} with an odd exponent, so "
            "no algebraic extension of the set's field lies in Q(p)",
            copies,
            copies,
            rewriting=rewriting,
        )
    return _decided_from_roots(
        model, d, target, invariants, copies, seed, square_roots, further, done, None, tower
    )


def _root_transforms(square_roots: bool) -> tuple:
    """The roots' passes: (power, transforms of the copies) for squares, then cubes.

    Squares of s, 1 + s and s/(1 + s); cubes of plain products; on a model counted on jets only
    plain products (a root of 1 + s composes into proofs too large there).
    """
    plain = (_TRANSFORMS[0],)
    return ((2, _TRANSFORMS if square_roots else plain), (3, plain))


def _decided_from_roots(
    model, d, target, invariants, copies, seed, square_roots, further, done, earlier, tower
) -> Generation:
    """:func:`decide_generation` once the basis is not birational: roots, further, certificates.

    The roots are searched, or taken from the ``earlier`` answer (with their classes).
    """
    coords = model.coordinates
    exprs = _copies_exprs(copies, invariants, coords)

    def section_or_undecided(why: str) -> Generation:
        """The cross-section's certificate, else undecided: ``why`` and the section's reason."""
        section = _on_section(
            model, d, target, copies, (*invariants, *further), (), seed, done, tower=tower
        )
        if not isinstance(section, str):
            return section
        return done(None, "none", f"{why}cross-section certificate: {section}", copies, copies)

    # Not birational: roots the basis misses, each proven new by its class modulo powers.
    passes = _root_transforms(square_roots)
    context = _basis_context(copies, exprs)
    names = {c.name for c in (*invariants, *further)}
    classes: dict[int, list[dict]] = {2: [], 3: []}
    if earlier is None:
        added: list[Candidate] = []
        witnesses: list[Witness] = []
        all_copies = list(copies)
        _root_passes(
            model,
            invariants,
            passes,
            d,
            context,
            classes,
            (all_copies, witnesses),
            added,
            names,
            seed,
        )
    else:
        added, witnesses, all_copies = (
            list(earlier.added),
            list(earlier.witnesses),
            list(earlier.copies),
        )
        for w in witnesses:
            classes[w.power].append(_square_class(w.square, context.gens, w.power))
        names |= {c.name for c in added}
    if not added:
        why = "no rational coordinates over the set were found, no "
        if not square_roots:
            why += "root of a product of copies (square or cube; the model is counted on jets: "
            why += "roots of 1 + s are not tried, their proofs are too large) "
        else:
            why += "square or cube root "
        return section_or_undecided(
            f"{why}on up to {MAX_SQUARE_ROOT_POINTS} points that the set misses, and no "
        )
    everything = (*invariants, *added)
    exprs = _copies_exprs(all_copies, everything, coords)
    rewriting = rational_coordinates(tuple(all_copies), exprs, coords, d)
    shown = ""
    if rewriting is None and further:
        # Further invariants (completion), each added when two catalogs show that it is new.
        needs = _fibre_needs(further, all_copies, everything, coords, d, target, seed)
        if needs:
            named = {n.invariant for n in needs}
            added += [c for c in further if c.name in named]
            witnesses += needs
            everything = (*invariants, *added)
            further = tuple(c for c in further if c.name not in named)
            exprs = _copies_exprs(all_copies, everything, coords)
            rewriting = rational_coordinates(tuple(all_copies), exprs, coords, d)
            shown = (
                f", and {len(needs)} further invariant(s) outside their field too (two rational "
                "catalogs each)"
            )
    if rewriting is None and further:
        # The further invariants no witness showed needed, with the roots of products with them
        # that the set misses (four conics: the basis has pairs only, and the square root that
        # the triple invariant gives at d = 3 is reached only through the further one).
        left = tuple(c for c in further if c.arity <= d)
        extended = [*all_copies, *(Copy(c.name, tuple(range(1, c.arity + 1))) for c in left)]
        patterns = (*everything, *left)
        wider = _basis_context(extended, _copies_exprs(extended, patterns, coords))
        roots: list[Candidate] = []
        more: list[Witness] = []
        _root_passes(
            model,
            patterns,
            passes,
            d,
            wider,
            {power: list(found) for power, found in classes.items()},
            (extended, more),
            roots,
            names | {c.name for c in left},
            seed,
        )
        if roots:
            added += [*left, *roots]
            witnesses += more
            all_copies = extended
            further = ()
            everything = (*invariants, *added)
            exprs = _copies_exprs(all_copies, everything, coords)
            rewriting = rational_coordinates(tuple(all_copies), exprs, coords, d)
            shown += (
                f", and {', '.join(c.name for c in left)} (proven, no witness of need) with the "
                f"root(s) {', '.join(c.name for c in roots)} of products with them that the set "
                "misses"
            )
    common = dict(
        basis=copies, copies=tuple(all_copies), added=tuple(added), witnesses=tuple(witnesses)
    )
    if rewriting is not None:
        return done(
            True,
            "rational coordinates",
            "the transcendence basis does not generate (witnesses); with the invariants added, "
            "each catalog coordinate is a rational function of the set and of kept coordinates",
            rewriting=rewriting,
            **common,
        )
    section = _on_section(
        model,
        d,
        target,
        tuple(all_copies),
        (*everything, *further),
        tuple(witnesses),
        seed,
        done,
        copies,
        tower=tower,
    )
    if not isinstance(section, str):
        return section
    return done(
        None,
        "none",
        "the transcendence basis does not generate (witnesses); the roots it misses are "
        f"added{shown}, but generation of the larger set is not proven: no rational coordinates "
        f"over it were found, and no cross-section certificate: {section}",
        **common,
    )


def _root_passes(model, patterns, passes, d, context, classes, found, added, names, seed) -> None:
    """Roots of products of the patterns' copies that the set misses, added in place.

    For each power and number of points, the first proven root whose copies add a class
    (:func:`_add_root_copies`) is appended to ``added`` (named after ``names``, which it
    joins); ``found`` (all copies, witnesses) and ``classes`` are extended.
    """
    coords = model.coordinates
    for power, transforms in passes:
        for k in range(2, min(MAX_SQUARE_ROOT_POINTS, d) + 1):
            proposals = _square_root_candidates(model, patterns, k, "J", power, transforms)
            for tried, (pattern, parts) in enumerate(proposals):
                if tried == _MAX_ROOT_TRIES:
                    break  # proven roots that add no class: the next ones are not proven
                name = next(
                    f"I{n}" for n in itertools.count(len(patterns) + 1) if f"I{n}" not in names
                )
                cand = Candidate(
                    name, k, pattern.catalog, pattern.measured, pattern.labels, "generation"
                )
                if _add_root_copies(
                    cand,
                    parts,
                    power,
                    transforms,
                    d,
                    context,
                    classes[power],
                    found,
                    [*patterns, *added],
                    coords,
                    seed,
                ):
                    names.add(name)
                    added.append(cand)
                    break


def _fibre_needs(further, all_copies, invariants, coords, d, target, seed) -> list[FibreNeed]:
    """Further invariants outside the set's field, each shown by a complete fibre witness.

    Each ``further`` candidate (on points ``1 .. k``) is tried against the set grown by
    the ones already shown; ``all_copies`` is extended in place.
    """
    symbols = tuple(tuple(point_symbol(c, i) for c in coords) for i in range(d))
    names = {c.name for c in invariants}
    exprs = _copies_exprs(all_copies, invariants, coords)
    needs = []
    for cand in further:
        if cand.arity > d or cand.name in names:
            continue  # a name of the set would make the set contain the candidate
        points = tuple(range(1, cand.arity + 1))
        value = copy_expression(cand, points, coords)
        witness = fibre_witness(exprs, value, symbols, seed=seed, transcendence_bound=target)
        if witness is None or not witness.complete:
            continue
        names.add(cand.name)
        exprs.append(value)
        catalog, measured = Candidate(
            cand.name, cand.arity, cand.catalog, cand.measured, points, cand.origin
        ).text()
        needs.append(FibreNeed(cand.name, points, catalog, tuple(measured), witness))
        all_copies.append(Copy(cand.name, points))
    return needs


def _added(invariants, copies, basis) -> tuple[Candidate, ...]:
    """The invariants with a copy in ``copies`` and none in the ``basis``."""
    used = {k.candidate for k in copies}
    return tuple(
        c for c in invariants if c.name in used and not any(k.candidate == c.name for k in basis)
    )


def tower_offers(invariants, d: int, copies, base: int = MAX_TOWER_POINTS) -> tuple[Copy, ...]:
    """Copies of the invariants the tower certificate may use, beyond ``copies``.

    Each invariant on every ordered tuple of one point after the first ``base`` with points of
    those (a later point is resolved linearly over the first ones,
    :mod:`viewinv.symbolic.tower_linear`); for each later point, fewest points first.
    """
    have = set(copies)
    out = []
    for k in range(base + 1, d + 1):
        for cand in sorted(invariants, key=lambda c: c.arity):
            for points in itertools.permutations([*range(1, base + 1), k], cand.arity):
                copy = Copy(cand.name, points)
                if k in points and copy not in have:
                    have.add(copy)
                    out.append(copy)
    return tuple(out)


def deferred_tower(
    model: OnePointModel,
    d: int,
    target: int,
    invariants: tuple[Candidate, ...],
    earlier: Generation,
    *,
    seed: int = 0,
) -> Generation:
    """The tower certificate on the set of an answer decided without it (``tower=False``).

    ``invariants`` are those :func:`decide_generation` was given; the answer's roots are
    among its ``added``.  The tower's answer when it certifies, else ``earlier`` with the
    tower's reason in place of the note that it was not tried; ``earlier`` itself when it is
    decided or its tower was tried.
    """
    if earlier.generates is not None or _TOWER_DEFERRED not in earlier.reason:
        return earlier
    start = time.perf_counter()

    def done(*args, **kwargs):
        return Generation(*args, **kwargs, seconds=time.perf_counter() - start)

    everything = (*invariants, *(c for c in earlier.added if c not in invariants))
    tower = _tower_on(
        model, d, target, earlier.copies, everything, earlier.witnesses, seed, done, earlier.basis
    )
    if isinstance(tower, str):
        return dataclasses.replace(
            earlier,
            reason=earlier.reason.replace(_TOWER_DEFERRED, tower),
            seconds=earlier.seconds + time.perf_counter() - start,
        )
    return dataclasses.replace(tower, seconds=earlier.seconds + tower.seconds)


def _tower_on(model, d, target, copies, invariants, witnesses, seed, done, basis=None):
    """The tower certificate (:mod:`viewinv.symbolic.tower`), or why not (str)."""
    # With copies of the set's invariants on tuples of each later point offered (those the
    # tower uses join the set).
    expression = copy_expressions(invariants, model.coordinates)
    offered = tower_offers(invariants, d, copies)
    tower, why = find_tower(
        model,
        d,
        target,
        copies,
        expression,
        generator_symbol,
        seed=seed,
        offered=offered,
    )
    if tower is None:
        return why
    basis = copies if basis is None else basis
    members = {g for g, _ in tower.generators}
    copies = (*copies, *(k for k in offered if generator_symbol(k) in members))
    return done(
        True,
        "tower",
        f"on a cross-section ({len(tower.free)} free coordinates) the coordinates satisfy a "
        f"tower of relations over the set's field of degrees "
        f"{', '.join(str(r.degree) for r in tower.relations)} (product "
        f"{tower.degree_bound}), and {len(tower.equivalences)} distinct chains of the view "
        "with constant unknowns map the section onto itself and fix every invariant: the "
        "degree over the invariants is at least as large, so the set generates",
        basis,
        tuple(copies),
        added=_added(invariants, copies, basis),
        witnesses=witnesses,
        tower=tower,
    )


def _on_section(
    model, d, target, copies, invariants, witnesses, seed, done, basis=None, *, tower=True
):
    """The cross-section certificate (:mod:`viewinv.symbolic.cross_section`), or why not (str).

    Then the tower's (``tower``; else the reason says it was not tried).
    """
    expression = copy_expressions(invariants, model.coordinates)
    section, all_copies, more, reason = cross_section_generation(
        model,
        d,
        target,
        copies,
        expression,
        generator_symbol,
        invariants,
        seed=seed,
    )
    if section is None:
        if not tower:
            return f"{reason}{_TOWER_NOTE}{_TOWER_DEFERRED}"
        found = _tower_on(model, d, target, copies, invariants, witnesses, seed, done, basis)
        return f"{reason}{_TOWER_NOTE}{found}" if isinstance(found, str) else found
    basis = copies if basis is None else basis
    return done(
        True,
        "cross-section",
        f"on a cross-section ({len(section.free)} free coordinates) every coordinate is a "
        f"polynomial in {len(section.algebraic)} algebraic one(s) over the set's field, so its "
        f"degree over the set's field is at most {section.degree_bound}, and "
        f"{len(section.equivalences)} proven equivalences fix every invariant there: the degree "
        "over the invariants is at least as large, so the set generates",
        basis,
        all_copies,
        added=_added(invariants, all_copies, basis),
        witnesses=(*witnesses, *more),
        section=section,
    )


def tower_reason(answer: Generation) -> str:
    """Why the tower certificate did not certify, from an undecided answer's reason.

    The reason ends with the cross-section's and then the tower's (:func:`_on_section`).
    """
    return answer.reason.rpartition(_TOWER_NOTE)[2]
