r"""Generation certified on a cross-section: a degree count against proven equivalences.

Used when no rational coordinates exist (``fixed-camera-unknown-attitude``
at d >= 3, the crater pairs at d = 2: the orbit of a generic catalog meets
every linear cross-section in several points).  It is Hubert and Kogan's
construction (J. Symbolic Comput. 42, 2007, Thm 3.3) made into a finite
exact check.  Let :math:`K` be
the field of view invariants, :math:`S` a set of proven invariants and
:math:`F = \mathbb{Q}(S) \subseteq K`.  The certificate has three parts, each
checked exactly:

1. *A cross-section* :math:`P`: some catalog coordinates fixed to 0 or 1, the
   others :math:`z` free, and one view :math:`v` such that the map
   :math:`\Phi(z, u_v) = h_v(\iota z, u_v)` is dominant onto the closure
   :math:`V` of the image of :math:`h_v` (over all catalogs and unknowns).
   *Views measured together* are one view here: a group of the file's views
   sharing unknowns defines the field through one measurement map (the
   scenario merges them, :mod:`viewinv.symbolic.scenario`: the measurements
   concatenated, the union of the unknowns, a shared unknown one symbol), and
   everything below is said of that map.  Dominance is checked by ranks: the
   Jacobian rank of :math:`\Phi` at an explicit point modulo a prime (a lower
   bound of its generic rank) equals the number of measurements (then
   :math:`V` is the whole space), or else an upper bound of the generic rank
   of :math:`h_v`: the number of catalog coordinates and unknowns minus the
   number of the view's kernel vectors (its kernel derivations, a basis of
   :math:`\ker J_p` on each point and one vector per admissible direction of
   the unknowns, each checked to kill every measurement exactly, independent
   by a rank at a point).  The measurements of views measured together are
   dependent (the two frames with one focal length: 4 per point for 3
   coordinates), so only the second test can pass for them.  The image of
   :math:`\Phi` lies in :math:`V` and both closures are irreducible of the
   same dimension, so they are equal.  Every :math:`f \in K` is
   :math:`F_v \circ h_v` with a rational :math:`F_v` whose denominator does
   not vanish on :math:`V`, hence not on the image of :math:`\Phi`: so
   :math:`\psi(f) = F_v \circ \Phi` is defined, the same for every choice of
   :math:`F_v` (two agree on :math:`V`), free of :math:`u_v` (its
   :math:`u_v`-derivatives are those of :math:`f`, restricted), and equal to
   :math:`f|_P` when :math:`f`'s denominator does not vanish on :math:`P` (as
   for the set's members, whose restrictions the relations use).
   :math:`\psi` is a ring homomorphism, so a field embedding of :math:`K`
   into :math:`E = \mathbb{Q}(z)`.
2. *Relations* (:class:`Relation`): every free coordinate :math:`w` is either
   a polynomial in the *algebraic* coordinates :math:`a_1 .. a_k` with
   coefficients rational in :math:`S`, or :math:`w^2` is a rational function
   of :math:`S`; each identity is checked on :math:`P` by exact substitution
   of the set's catalog forms.  So :math:`E = \psi F[a_1, .., a_k]` is spanned
   over :math:`\psi F` by the :math:`2^k` square-free monomials in the
   :math:`a_j`: :math:`[E : \psi F] \le 2^k`.
3. *Equivalences* (:class:`Equivalence`): :math:`2^k` distinct sign changes
   :math:`\sigma` of the coordinates preserving :math:`P` (the same on every
   point, composed with local ones of single points that keep that point's
   measurements with the unknowns unchanged), each with a
   rational map :math:`\tau` of the view's unknowns (invertible: Jacobian
   non-zero at a point) such that :math:`h_v(\sigma p, \tau(u)) = h_v(p, u)`
   identically (checked by exact substitution; for views measured together,
   every measurement of every frame, one :math:`\tau` of all their
   unknowns).  Then
   :math:`\psi f \circ \sigma = F_v(h_v(\sigma \iota z, \tau u)) = \psi f`:
   the :math:`2^k` distinct automorphisms of :math:`E` fix :math:`\psi K`, so
   :math:`[E : \psi K] \ge 2^k` (Dedekind's independence of characters).

Hence :math:`[\psi K : \psi F] = 1`, and :math:`K = F`.

How each part is found (nothing below is part of the proof, which is the
three checks).  The section: greedily (:func:`choose_section`); when that
one gives no certificate, up to :data:`MAX_SECTIONS` sections whose first
point is a 0/1 pattern (coordinates may be left free) keeping the most sign equivalences
(:func:`symmetric_sections`; for conics the unit circle
:math:`x^2 + y^2 = 1`, whose stabilizer contains :math:`\mathrm{diag}(\pm 1,
\pm 1, 1)`).  The relations: by linear algebra on the monomials of each
point's coordinates, else by elimination (a coordinate of even degree in
every equation solved for as its square).  The maps :math:`\tau`: among
the sign changes of the unknowns (:mod:`viewinv.symbolic.equivalences`, any
view of at most 8 unknowns: the homography of the crater pairs), else, in
views of at most :data:`MAX_SECTION_UNKNOWNS` unknowns, by a small exact
solve matched against the maps ``±u``, ``±1/u``, ``±u/w``.

The equivalences are automorphisms of :math:`E` defined over
:math:`\mathbb{Q}`, so they bound :math:`[E : \psi K]` from below only by
their number.  When the generic orbit meets the section in more points than
that (:math:`E / \psi K` not Galois), no relations can close the count.
That is why the crater pairs stay undecided from three conics on (an
argument, not checked by the tool): the stabilizer of a generic conic pair
is a Klein four-group (diagonal in the pair's self-polar triangle, whose
vertices need the roots of the pencil's cubic), so the orbit of three
conics meets a section that fixes the first two up to the 4 sign changes
in 16 points, and the 12 others are not rational maps of the section.

When part 2 needs more algebraic coordinates than there are equivalences,
a copy of a proven invariant is added (fewest points first), and the need is
shown by a *sign witness* (:class:`SignWitness`): a sign change
:math:`\delta` of free coordinates under which every invariant of the set,
restricted to :math:`P`, is unchanged (an identity, checked exactly) while
the added one changes; every element of :math:`\psi F` is then
:math:`\delta`-invariant and the added invariant is not in :math:`F`.  Two
rational catalogs on :math:`P`, :math:`z` and :math:`\delta z`, show it.
"""

import functools
import itertools
from dataclasses import dataclass
from fractions import Fraction

import flint
import numpy as np
import sympy

from .copy_forms import section_form
from .equivalences import local_sign_changes, sign_equivalences, sign_unknowns_map
from .flintfield import (
    FlintRational,
    cleared_substitution,
    coefficients_in,
    composed,
    flint_context,
    rational_rref,
    to_flint,
)
from .kernel import one_point_kernel
from .lower import Copy
from .model import OnePointModel, point_symbol
from .rank import PRIME, EvaluationError, dense_rank, flint_at

__all__ = [
    "MAX_ELIMINATION_TERMS",
    "MAX_SECTIONS",
    "MAX_SECTION_POINTS",
    "MAX_SECTION_UNKNOWNS",
    "CrossSection",
    "Equivalence",
    "Relation",
    "SignWitness",
    "cross_section_generation",
    "rewrite_on_section",
]

#: The certificate is tried up to this many points: the relations' coefficients (rational
#: functions of the set) grow with d (about 20 s of CPU time at d = 6 on the unknown attitude).
MAX_SECTION_POINTS = 6
#: The ansatz solve for an equivalence's map of the unknowns (when no sign change of them does)
#: is run only in views with at most this many unknowns (a small solve).
MAX_SECTION_UNKNOWNS = 3
#: At most this many equivalences are kept on a section (the local sign changes multiply them).
MAX_EQUIVALENCES = 256
#: When the greedy section gives no certificate, at most this many symmetric sections are tried.
MAX_SECTIONS = 2
#: The elimination gives up on a point when a substitution yields more terms than this (six
#: conics: one of 47 110 terms took 8 s to reduce, and the point was not resolved).
MAX_ELIMINATION_TERMS = 20_000
#: Random integer coordinates of the points used for ranks and witnesses: -_RANGE.._RANGE.
_RANGE = 9
#: Draws of a rational point of the cross-section tried for a witness pair.
_POINT_TRIES = 20


@dataclass(frozen=True)
class Equivalence:
    """A sign change of the coordinates and the unknowns' map that keeps every measurement.

    ``signs`` apply to every point; ``local`` names point coordinates (``x_2``) negated on top of
    them: a view whose measurements of one point do not change when that point's coordinates
    change sign (a line of sight is a direction up to sign) has such an equivalence on each point
    alone, with the unknowns unchanged.
    """

    signs: tuple[tuple[str, int], ...]
    unknowns: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    local: tuple[str, ...] = ()

    def sign_of(self, symbol: sympy.Symbol) -> int:
        """The sign this equivalence gives the point coordinate ``symbol`` (``x_2``)."""
        flip = -1 if symbol.name in self.local else 1
        return dict(self.signs)[symbol.name.rpartition("_")[0]] * flip

    def to_json(self) -> dict:
        return {
            "signs": dict(self.signs),
            "local": list(self.local),
            "unknowns": {str(u): str(e) for u, e in self.unknowns},
        }


@dataclass(frozen=True)
class Relation:
    """``coordinate**power = value`` on the cross-section (value in generator symbols)."""

    coordinate: sympy.Symbol
    power: int
    value: sympy.Expr

    def to_json(self) -> dict:
        return {"coordinate": str(self.coordinate), "power": self.power, "value": str(self.value)}


@dataclass(frozen=True)
class CrossSection:
    """The certificate of :func:`cross_section_generation` (see the module's argument)."""

    fixed: tuple[tuple[sympy.Symbol, int], ...]
    free: tuple[sympy.Symbol, ...]
    view: int
    relations: tuple[Relation, ...]
    equivalences: tuple[Equivalence, ...]
    generators: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    #: The Jacobian rank of (section, unknowns) -> the view's measurements, and their number
    #: (fewer when the view's measurements are dependent, as for views measured together).
    image_rank: int = 0
    measurements: int = 0

    @property
    def algebraic(self) -> tuple[sympy.Symbol, ...]:
        return tuple(r.coordinate for r in self.relations if r.power == 2)

    @property
    def degree_bound(self) -> int:
        """2**k, the bound of the degree of Q(z) over the set's field that the relations prove."""
        return 2 ** len(self.algebraic)

    def to_json(self) -> dict:
        return {
            "fixed": {str(s): v for s, v in self.fixed},
            "free": [str(s) for s in self.free],
            "view": self.view + 1,
            "image_rank": self.image_rank,
            "measurements": self.measurements,
            "relations": [r.to_json() for r in self.relations],
            "algebraic": [str(s) for s in self.algebraic],
            "degree_bound": self.degree_bound,
            "equivalences": [e.to_json() for e in self.equivalences],
        }


@dataclass(frozen=True)
class SignWitness:
    """``invariant`` on ``points`` is outside the field of the set before it.

    The sign change of the free coordinates ``signs`` keeps every invariant of
    the set on the cross-section (identities checked exactly) and changes it;
    ``catalog_a`` and ``catalog_b`` (a point of the cross-section and its
    image) show it: the set takes ``set_values`` at both, the invariant
    ``value_a`` and ``value_b``.
    """

    invariant: str
    points: tuple[int, ...]
    catalog: str
    measured: tuple[str, ...]
    signs: tuple[str, ...]
    catalog_a: tuple
    catalog_b: tuple
    set_values: tuple[Fraction, ...]
    value_a: Fraction
    value_b: Fraction

    def to_json(self) -> dict:
        return {
            "invariant": self.invariant,
            "points": list(self.points),
            "catalog": self.catalog,
            "measured": list(self.measured),
            "sign_change": list(self.signs),
            "catalog_a": [list(p) for p in self.catalog_a],
            "catalog_b": [list(p) for p in self.catalog_b],
            "set_values": [str(v) for v in self.set_values],
            "value_a": str(self.value_a),
            "value_b": str(self.value_b),
        }


# --------------------------------------------------------------------------- the section


def _all_symbols(coords, d):
    return [point_symbol(c, i) for i in range(d) for c in coords]


def _values_at(symbols, fixed: dict, rng) -> list[int]:
    return [fixed.get(s, int(rng.integers(-_RANGE, _RANGE + 1)) or 1) for s in symbols]


def _jacobian_rank(derivs, columns, point) -> int | None:
    """Rank mod the prime of the Jacobian (rows: functions; the chosen columns) at ``point``."""
    try:
        rows = [[flint_at(row[j], point) for j in columns] for row in derivs]
    except (EvaluationError, ZeroDivisionError):
        return None
    return dense_rank(rows, PRIME)


@functools.lru_cache(maxsize=4)
def _set_derivatives(exprs: tuple, coords: tuple, d: int):
    """The catalog symbols and, per copy, its numerator, denominator and their derivatives."""
    symbols = _all_symbols(coords, d)
    ctx = flint_context(symbols)
    out = []
    for e in exprs:
        v = to_flint(e, ctx, symbols)
        n = len(symbols)
        out.append(
            (
                v.num,
                v.den,
                [v.num.derivative(j) for j in range(n)],
                [v.den.derivative(j) for j in range(n)],
            )
        )
    return symbols, out


def _set_rank(derivs, columns, point) -> int | None:
    """Rank mod the prime of the set's Jacobian (the chosen columns) at ``point``, or None.

    Each entry is the quotient rule ``(num' den - num den') / den**2`` at the
    point, in exact rationals and then reduced mod the prime (None where a
    denominator vanishes).
    """
    args = [flint.fmpq(int(v)) for v in point]
    rows = []
    for num, den, dnums, ddens in derivs:
        n, dv = num(*args), den(*args)
        if dv == 0:
            return None
        row = []
        for j in columns:
            q = (dnums[j](*args) * dv - n * ddens[j](*args)) / (dv * dv)
            if int(q.q) % PRIME == 0:
                return None
            row.append(int(q.p) * pow(int(q.q), -1, PRIME) % PRIME)
        rows.append(row)
    return dense_rank(rows, PRIME)


def _greedy(symbols, derivs, start: dict, tries, target, rng) -> dict | None:
    """``start`` and then each ``(symbol, value)`` of ``tries`` kept while the rank stays ``target``."""
    fixed = dict(start)
    for s, v in tries:
        if len(symbols) - len(fixed) == target:
            break
        if s in fixed:
            continue
        trial = {**fixed, s: v}
        columns = [j for j, t in enumerate(symbols) if t not in trial]
        if _set_rank(derivs, columns, _values_at(symbols, trial, rng)) == target:
            fixed = trial
    if len(symbols) - len(fixed) != target:
        return None
    return fixed


def choose_section(exprs, coords, d, target, seed) -> dict | None:
    """Fix coordinates to 0 or 1, greedily, while the set's Jacobian keeps rank ``target``."""
    symbols, derivs = _set_derivatives(tuple(exprs), tuple(coords), d)
    rng = np.random.default_rng(seed % 2**63)
    tries = [(point_symbol(coords[-1], i), 1) for i in range(d)]
    tries += [(s, 0) for s in symbols] + [(s, 1) for s in symbols]
    return _greedy(symbols, derivs, {}, tries, target, rng)


def symmetric_sections(exprs, coords, d, target, signs, seed, *, partial=True):
    """Sections keeping sign symmetries: the first point fixed to a 0/1 pattern, zeros first after.

    ``signs`` are the coordinates' sign changes known to be equivalences;
    the first point's patterns (each coordinate 0, 1 or left free, at least
    one fixed; with ``partial`` False, none free) come in the order of how
    many of them keep it (a coordinate fixed to 1 cannot change sign), then
    fewest left free, then fewest ones: for points of the plane under a
    rotation, ``y_1 = 0`` with ``x_1`` free keeps the half turn.  Each
    pattern must keep the set's Jacobian rank (a degenerate first point
    does not); the other points' coordinates are then fixed greedily, to 0
    before 1.  Yields the sections (dicts) one by one.
    """
    symbols, derivs = _set_derivatives(tuple(exprs), tuple(coords), d)
    rng = np.random.default_rng((seed + 4) % 2**63)

    def kept(pattern):
        return sum(
            all(s == 1 or v in (0, None) for s, v in zip(g, pattern, strict=True)) for g in signs
        )

    def key(pattern):
        free = sum(v is None for v in pattern)
        return (-kept(pattern), free, sum(v or 0 for v in pattern), str(pattern))

    patterns = sorted(
        (
            p
            for p in itertools.product((0, 1, None) if partial else (0, 1), repeat=len(coords))
            if any(v is not None for v in p)
        ),
        key=key,
    )
    rest = [s for s in symbols if s.name.rpartition("_")[2] != "1"]
    tries = [(s, 0) for s in rest] + [(s, 1) for s in rest]
    for pattern in patterns:
        start = {
            point_symbol(c, 0): v for c, v in zip(coords, pattern, strict=True) if v is not None
        }
        if len(symbols) - len(start) < target:
            continue  # the pattern fixes too many coordinates
        columns = [j for j, t in enumerate(symbols) if t not in start]
        if _set_rank(derivs, columns, _values_at(symbols, start, rng)) != target:
            continue
        fixed = _greedy(symbols, derivs, start, tries, target, rng)
        if fixed is not None:
            yield fixed


def _kernel_vectors(view, coords, d, gens, ctx) -> list[list[FlintRational]]:
    r"""Proven kernel vectors of the ``d``-point Jacobian of ``view`` over ``gens`` (p, then u).

    The view's kernel derivations (:func:`~viewinv.symbolic.kernel.one_point_kernel`):
    a basis of :math:`\ker J_p` on each point alone, and one vector per
    admissible direction of the unknowns, the same on every point.  Each is
    checked by the caller to kill every measurement exactly.
    """
    kernel = one_point_kernel(view.measurements, coords, view.unknowns)
    zero = to_flint(sympy.Integer(0), ctx, gens)
    vectors = []
    for i in range(d):
        sub = {c: point_symbol(c, i) for c in coords}
        for vec in kernel.local:
            out = [zero] * len(gens)
            for c, e in zip(coords, vec, strict=True):
                out[gens.index(sub[c])] = to_flint(e.xreplace(sub), ctx, gens)
            vectors.append(out)
    for _, coeffs in kernel.globals_:
        out = [zero] * len(gens)
        for s, e in coeffs.items():
            if s in view.unknowns:
                out[gens.index(s)] = to_flint(e, ctx, gens)
            else:
                for i in range(d):
                    sub = {c: point_symbol(c, i) for c in coords}
                    out[gens.index(sub[s])] = to_flint(e.xreplace(sub), ctx, gens)
        vectors.append(out)
    return vectors


def _image_rank_bound(view, coords, d, gens, ctx, derivs, seed) -> int | None:
    """An upper bound of the generic rank of the view's ``d``-point Jacobian (None if not proven).

    ``len(gens)`` minus the number of proven kernel vectors: each kills every
    measurement (``derivs``: rows of partial derivatives) exactly, and they are
    linearly independent (rank at a point modulo a prime = their number, a
    lower bound of their generic rank).
    """
    vectors = _kernel_vectors(view, coords, d, gens, ctx)
    for row in derivs:
        for vec in vectors:
            total = None
            for a, b in zip(row, vec, strict=True):
                if a.is_zero() or b.is_zero():
                    continue
                total = a * b if total is None else total + a * b
            if total is not None and not total.is_zero():
                return None  # pragma: no cover - the kernel is exact algebra
    point = _values_at(gens, {}, np.random.default_rng((seed + 4) % 2**63))
    if vectors and _jacobian_rank(vectors, range(len(gens)), point) != len(vectors):
        return None
    return len(gens) - len(vectors)


def dominant_view(model: OnePointModel, d, fixed, seed) -> tuple[int, int, int] | None:
    """A view whose measurements of the ``d`` points are dominant from (section, unknowns).

    Dominant onto the closure of the view's image: the map's Jacobian rank at
    a point of the section (a lower bound of its generic rank) equals the
    number of measurements, or else an upper bound of the generic rank of the
    view's map over all catalogs and unknowns (:func:`_image_rank_bound`).  A
    group of the file's views sharing unknowns is one view here (the
    scenario merges them: measurements concatenated, the union of their
    unknowns), whose measurements are dependent.  Returns ``(view, rank,
    number of measurements)``.  Cached per section: the cross-section's and
    the tower's searches and the tower's check ask about the same sections.
    """
    section = tuple(sorted(fixed.items(), key=lambda kv: kv[0].name))
    return _dominant_view(model.scenario, model.coordinates, d, section, seed)


@functools.lru_cache(maxsize=64)
def _dominant_view(scenario, coords, d, section, seed) -> tuple[int, int, int] | None:
    fixed = dict(section)
    rng = np.random.default_rng((seed + 1) % 2**63)
    for v, view in enumerate(scenario.views):
        gens, ctx, derivs = _view_jacobian(view, coords, d)
        columns = [j for j, s in enumerate(gens) if s not in fixed]
        point = _values_at(gens, fixed, rng)
        rank = _jacobian_rank(derivs, columns, point)
        if rank is None:
            continue
        if rank == len(derivs) or rank == _image_rank_bound(
            view, coords, d, gens, ctx, derivs, seed
        ):
            return v, rank, len(derivs)
    return None


@functools.lru_cache(maxsize=16)
def _view_jacobian(view, coords, d) -> tuple[list, object, list[list[FlintRational]]]:
    """The generators (points, then the view's unknowns), their context and the view's Jacobian.

    One row of partial derivatives per measurement of each of the ``d`` points.
    """
    gens = [*_all_symbols(coords, d), *view.unknowns]
    ctx = flint_context(gens)
    funcs = []
    for i in range(d):
        sub = {c: point_symbol(c, i) for c in coords}
        funcs += [to_flint(m.xreplace(sub), ctx, gens) for m in view.measurements]
    return gens, ctx, [[f.derivative(j) for j in range(len(gens))] for f in funcs]


# --------------------------------------------------------------------------- equivalences


def _ansatz(unknowns):
    """Candidate components of the unknowns' map: ``±u``, ``±1/u``, ``±u/w``."""
    out = []
    for s in (1, -1):
        out += [s * u for u in unknowns] + [s / u for u in unknowns]
        out += [s * u / w for u in unknowns for w in unknowns if u != w]
    return out


def _rational_solutions(eqs, unknowns) -> list[dict]:
    basis = sympy.groebner(eqs, *unknowns, order="lex")
    if list(basis) == [1]:
        return []
    sols = sympy.solve(list(basis), list(unknowns), dict=True)
    return [s for s in sols if all(sympy.sympify(s.get(u, u)).is_Rational for u in unknowns)]


def _unknowns_map(view, coords, signs, seed) -> tuple | None:
    """``tau`` with ``h(signs * p, tau(u)) = h(p, u)``, proven by exact substitution (None if not found).

    Found at one rational value of the unknowns (a zero-dimensional solve),
    matched against the ansatz :func:`_ansatz` and then checked exactly, with
    its Jacobian non-zero at a point (so the map is dominant).
    """
    us = view.unknowns
    rng = np.random.default_rng((seed + 2) % 2**63)
    u0 = {u: sympy.Rational(int(rng.integers(1, 12)), int(rng.integers(1, 12))) for u in us}
    new = sympy.symbols(f"_w0:{len(us)}")
    n = len(coords)
    points = [tuple(int(i == j) for j in range(n)) for i in range(n)]
    points.append(tuple(range(1, n + 1)))
    eqs = []
    for b in points:
        flipped = {c: sympy.Integer(s * x) for c, s, x in zip(coords, signs, b, strict=True)}
        plain = {c: sympy.Integer(x) for c, x in zip(coords, b, strict=True)}
        for h in view.measurements:
            rhs = h.xreplace(plain).xreplace(u0)
            if not rhs.is_finite:
                continue
            num, den = sympy.fraction(
                sympy.together(h.xreplace(flipped).xreplace(dict(zip(us, new, strict=True))))
            )
            eqs.append(sympy.expand(num - rhs * den))
    candidates = _ansatz(us)
    gens = [*coords, *us]
    ctx = flint_context(gens)
    flipped_syms = {c: s * c for c, s in zip(coords, signs, strict=True)}
    for sol in _rational_solutions(eqs, new):
        options = [[e for e in candidates if e.xreplace(u0) == sol[w]] for w in new]
        for combo in itertools.product(*options):
            tau = dict(zip(us, combo, strict=True))
            if all(
                (
                    to_flint(h.xreplace(flipped_syms).xreplace(tau), ctx, gens)
                    - to_flint(h, ctx, gens)
                ).is_zero()
                for h in view.measurements
            ):
                jac = sympy.Matrix([[sympy.diff(e, u) for u in us] for e in combo])
                if jac.xreplace(u0).det() != 0:
                    return tuple(zip(us, combo, strict=True))
    return None


def _equivalences(model, fixed, free, view, d, seed) -> list[Equivalence]:
    """Sign changes of the coordinate names that keep the section, distinct on it, proven."""
    coords = model.coordinates
    nonzero = {s.name.rpartition("_")[0] for s, v in fixed.items() if v != 0}
    out, seen = [], set()
    for signs in itertools.product((1, -1), repeat=len(coords)):
        if any(s == -1 and c.name in nonzero for c, s in zip(coords, signs, strict=True)):
            continue
        by_name = {c.name: s for c, s in zip(coords, signs, strict=True)}
        action = tuple(by_name[z.name.rpartition("_")[0]] for z in free)
        if action in seen:
            continue
        v = model.scenario.views[view]
        if all(s == 1 for s in signs):
            tau = tuple((u, u) for u in v.unknowns)
        else:
            tau = sign_unknowns_map(v, coords, signs, seed)
            if tau is None and len(v.unknowns) <= MAX_SECTION_UNKNOWNS:
                tau = _unknowns_map(v, coords, signs, seed)
            if tau is None:
                continue
        seen.add(action)
        out.append(Equivalence(tuple(by_name.items()), tau))
    return _with_local_flips(out, seen, model, fixed, free, view, d)


def _with_local_flips(out, seen, model, fixed, free, view, d) -> list[Equivalence]:
    """``out`` closed under the view's local sign changes on single points (within the section).

    A local change of point ``i`` negates some of its coordinates and keeps every measurement with
    the same unknowns, so composed with an equivalence it is one (the unknowns' map unchanged).
    A coordinate fixed to a non-zero value cannot change sign.  The closure is capped at
    :data:`MAX_EQUIVALENCES` distinct actions on the free coordinates.
    """
    coords = model.coordinates
    flips = local_sign_changes(model.scenario.views[view], tuple(coords), 0)
    if not flips:
        return out
    generators = []
    for i in range(d):
        for signs in flips:
            moved = [point_symbol(c, i) for c, s in zip(coords, signs, strict=True) if s == -1]
            if any(fixed.get(z, 0) != 0 for z in moved):
                continue
            generators.append(frozenset(z.name for z in moved))
    out = list(out)
    for names in generators:
        for e in list(out):
            if len(out) >= MAX_EQUIVALENCES:
                return out
            local = tuple(sorted(set(e.local) ^ names))
            moved = Equivalence(e.signs, e.unknowns, local)
            action = tuple(moved.sign_of(z) for z in free)
            if action in seen:
                continue
            seen.add(action)
            out.append(moved)
    return out


# --------------------------------------------------------------------------- relations


class _Overgrown(Exception):
    """A substitution of the elimination beyond :data:`MAX_ELIMINATION_TERMS` terms."""


class _Field:
    """Arithmetic over the set's symbols and the section's coordinates, in python-flint.

    ``algebraic`` lists ``(index, b)``: the coordinate of that generator index
    is algebraic with square ``b`` (a rational function of the set's symbols).
    The set's symbols are treated as independent; the relations found are
    checked afterwards by exact substitution, so nothing rests on that.
    """

    def __init__(self, gens, algebraic=()):
        self.gens = list(gens)
        self.ctx = flint_context(self.gens)
        self.one = self.ctx.constant(1)
        self.algebraic = list(algebraic)

    def copy(self) -> "_Field":
        out = _Field.__new__(_Field)
        out.gens, out.ctx, out.one, out.algebraic = (
            self.gens,
            self.ctx,
            self.one,
            list(self.algebraic),
        )
        return out

    def of(self, expr) -> FlintRational:
        return to_flint(expr, self.ctx, self.gens)

    def reduce_poly(self, poly) -> FlintRational:
        """``poly`` with ``a**2 -> b`` for every algebraic coordinate ``a``."""
        value = FlintRational(poly, self.one)
        for j, b in self.algebraic:
            if int(value.num.degrees()[j]) < 2:
                continue
            parts: dict = {}
            for m, c in value.num.to_dict().items():
                mono = list(m)
                k = int(mono[j])
                mono[j] = k % 2
                parts.setdefault(k // 2, {})[tuple(mono)] = c
            if not parts or max(parts) == 0:
                continue
            top = max(parts)
            num = self.ctx.constant(0)
            for k, terms in parts.items():
                num += self.ctx.from_dict(terms) * b.num**k * b.den ** (top - k)
            value = FlintRational.make(num, value.den * b.den**top)
        return value

    def normal(self, value: FlintRational) -> FlintRational:
        """``value`` with its denominator free of the algebraic coordinates (conjugates)."""
        value = self.reduce_poly(value.num) * self.reduce_poly(value.den).inverse()
        for j, _ in reversed(self.algebraic):
            if int(value.den.degrees()[j]) == 0:
                continue
            conj = _negate(value.den, j, self.ctx)
            num = self.reduce_poly(value.num * conj)
            den = self.reduce_poly(value.den * conj)
            value = num * den.inverse()
        return value

    def substitute(self, poly, j, value: FlintRational, cap: int | None = None):
        """The numerator of ``poly`` with generator ``j`` replaced by ``value``, reduced.

        With ``cap``, :class:`_Overgrown` when the substitution has more terms than that.
        """
        cleared = self._substitute(poly, j, value)
        if cap is not None and len(cleared) > cap:
            raise _Overgrown
        return self.reduce_poly(cleared).num

    def _substitute(self, poly, j, value: FlintRational):
        """``poly`` with generator ``j`` replaced by ``value``, times ``value.den**degree``."""
        return cleared_substitution(poly, j, value)

    def compose(self, value: FlintRational, j, v: FlintRational) -> FlintRational:
        """``value`` with generator ``j`` replaced by ``v`` (a rational function), reduced."""
        return composed(value, j, v)

    def coefficients(self, poly, open_) -> dict:
        """``{exponents in open_: coefficient polynomial}`` of ``poly``."""
        return coefficients_in(poly, open_)


def _negate(poly, j, ctx):
    """``poly`` with generator ``j`` replaced by its negative."""
    return ctx.from_dict({m: (-c if int(m[j]) % 2 else c) for m, c in poly.to_dict().items()})


def _rref(rows, one):
    """Row echelon form over the rational functions, no pivot in the last (constant) column.

    The set's symbols are treated as independent; a row left with only a
    constant is a relation among the set (true on the set, not in free
    symbols) and is dropped rather than used to eliminate.
    """
    return rational_rref([[FlintRational(x, one) for x in r] for r in rows])


def _resolve_point(eqs, own, nf, field, budget) -> tuple | None:
    """Solve one point's free coordinates: linear ones first, else one squared (within budget).

    ``eqs`` are flint polynomials, ``own`` generator indices, ``nf`` the
    values of the coordinates solved so far.  Returns the relations (index,
    power, value), the new ``nf`` and the new field, or None.
    """
    nf, field = dict(nf), field.copy()
    eqs = [field.reduce_poly(e).num for e in eqs]
    for j, v in nf.items():
        eqs = [field.substitute(e, j, v) for e in eqs]
    eqs = [e for e in eqs if not e.is_zero()]
    open_ = list(own)
    relations = []
    zero_key = None
    while open_:
        if not eqs:
            return None
        zero_key = (0,) * len(open_)
        coeffs = [field.coefficients(e, open_) for e in eqs]
        monos = sorted(
            {m for c in coeffs for m in c} | {zero_key},
            key=lambda m: (-sum(m), tuple(-x for x in m)),
        )
        zero = field.ctx.constant(0)
        reduced = _rref([[c.get(m, zero) for m in monos] for c in coeffs], field.one)
        step = None
        for power in (1, 2):
            for row in reduced:
                used = [m for m, x in zip(monos, row, strict=True) if not x.is_zero() and sum(m)]
                if len(used) != 1 or sorted(used[0]) != [0] * (len(open_) - 1) + [power]:
                    continue
                if power == 2 and len(field.algebraic) >= budget:
                    return None
                j = open_[used[0].index(power)]
                value = field.normal(-row[monos.index(zero_key)])
                if power == 2 and any(
                    int(value.num.degrees()[t]) or int(value.den.degrees()[t])
                    for t in [*own, *(a for a, _ in field.algebraic)]
                ):
                    return None
                step = (j, power, value)
                break
            if step is not None:
                break
        if step is None:
            return None
        j, power, value = step
        relations.append(step)
        open_.remove(j)
        if power == 1:
            nf[j] = value
        else:
            field.algebraic.append((j, value))
        if not open_:
            break  # the point is solved: its equations are not needed any more
        if power == 1:
            eqs = [field.substitute(e, j, value) for e in eqs]
        else:
            eqs = [field.reduce_poly(e).num for e in eqs]
        eqs = [e for e in eqs if not e.is_zero()]
    return relations, nf, field


def _halve(poly, j, ctx):
    """``poly`` (even in generator ``j``) as a polynomial in ``j``'s square: exponents halved."""
    return ctx.from_dict(
        {
            tuple(e // 2 if t == j else e for t, e in enumerate(map(int, m))): c
            for m, c in poly.to_dict().items()
        }
    )


def _elimination_step(eqs, open_, field):
    """An equation of degree 1 in an open coordinate, solved for it (coefficient free first)."""
    steps = []
    for e in eqs:
        for j in open_:
            if int(e.degrees()[j]) != 1:
                continue
            coef = e.derivative(j)
            rest = e - coef * field.ctx.gens()[j]
            bound = any(int(coef.degrees()[t]) for t in open_)
            steps.append((bound, j, FlintRational.make(-rest, coef)))
    return min(steps, key=lambda s: s[0])[1:] if steps else None


def _resolve_by_elimination(eqs, own, nf, field, budget) -> tuple | None:
    """Solve one point's free coordinates by elimination, each in turn from an equation of degree 1.

    A coordinate ``w`` of even degree in every equation is solved for as
    ``w**2`` (its exponents halved): a square relation, within ``budget``
    algebraic coordinates, whose value must be in the set alone.  The values
    are back-substituted, so each is in the set's symbols and the algebraic
    coordinates of earlier points.  Nothing rests on the elimination (a
    factor it introduces is harmless): the relations are checked afterwards
    by exact substitution (:func:`check_relations`).  Returns what
    :func:`_resolve_point` returns, or None (also when a substitution would exceed
    :data:`MAX_ELIMINATION_TERMS` terms).
    """
    nf, field = dict(nf), field.copy()
    try:
        return _eliminated(eqs, own, nf, field, budget)
    except _Overgrown:
        return None


def _eliminated(eqs, own, nf, field, budget) -> tuple | None:
    """The body of :func:`_resolve_by_elimination` (on copies of ``nf`` and ``field``)."""
    eqs = [field.reduce_poly(e).num for e in eqs]
    for j, v in nf.items():
        eqs = [field.substitute(e, j, v, MAX_ELIMINATION_TERMS) for e in eqs]
    eqs = [e for e in eqs if not e.is_zero()]
    halved = [
        j
        for j in own
        if any(int(m[j]) for e in eqs for m in e.monoms())
        and all(int(m[j]) % 2 == 0 for e in eqs for m in e.monoms())
    ]
    if len(field.algebraic) + len(halved) > budget:
        return None
    for j in halved:
        eqs = [_halve(e, j, field.ctx) for e in eqs]
    open_, steps = list(own), []
    while open_:
        step = _elimination_step(eqs, open_, field)
        if step is None:
            return None
        j, value = step
        steps.append(step)
        open_.remove(j)
        cut = (field.substitute(e, j, value, MAX_ELIMINATION_TERMS) for e in eqs)
        eqs = [e for e in cut if not e.is_zero()]
    final: dict = {}
    try:
        for j, value in reversed(steps):
            for t, v in final.items():
                value = field.compose(value, t, v)
            final[j] = field.normal(value)
    except ZeroDivisionError:
        return None
    relations = []
    earlier = [a for a, _ in field.algebraic]
    for j in own:
        value = final[j]
        if j in halved:
            if any(
                int(value.num.degrees()[t]) or int(value.den.degrees()[t]) for t in [*own, *earlier]
            ):
                return None
            relations.append((j, 2, value))
            field.algebraic.append((j, value))
        else:
            relations.append((j, 1, value))
            nf[j] = value
    return relations, nf, field


def _resolve(eqs, own, nf, field, budget) -> tuple | None:
    """One point's relations: by linear algebra on monomials first, else by elimination."""
    solved = _resolve_point(eqs, own, nf, field, budget)
    if solved is None:
        solved = _resolve_by_elimination(eqs, own, nf, field, budget)
    return solved


def _equation(expr, symbol, fixed, field):
    """``num - symbol * den`` of the copy's catalog form ``expr`` restricted to the section."""
    value = field.of(expr.xreplace(fixed))
    return value.num - field.of(symbol).num * value.den


def _sign_witness(restricted, new_value, free, first_point, fixed, coords, d, seed):
    """A sign change of free coordinates of points >= ``first_point`` keeping the set, not ``new``."""
    ctx = new_value.num.context()
    gens = ctx.gens()
    movable = [j for j, z in enumerate(free) if int(z.name.rpartition("_")[2]) >= first_point]
    rng = np.random.default_rng((seed + 3) % 2**63)
    point = [int(rng.integers(-_RANGE, _RANGE + 1)) or 1 for _ in free]
    for n in range(1, len(movable) + 1):
        for chosen in itertools.combinations(movable, n):
            flipped = [point[j] * (-1 if j in chosen else 1) for j in range(len(free))]
            try:
                same = all(flint_at(v, point) == flint_at(v, flipped) for v in restricted)
                differs = flint_at(new_value, point) != flint_at(new_value, flipped)
            except (EvaluationError, ZeroDivisionError):
                continue
            if not (same and differs):
                continue
            sub = [
                FlintRational(-g if j in chosen else g, ctx.constant(1)) for j, g in enumerate(gens)
            ]
            if not all((_compose(v, sub) - v).is_zero() for v in restricted):
                continue
            if (_compose(new_value, sub) - new_value).is_zero():
                continue
            pair = _witness_pair(restricted, new_value, chosen, free, fixed, coords, d, rng)
            if pair is not None:
                return tuple(str(free[j]) for j in chosen), *pair
    return None


def _compose(value, sub):
    """``value`` with its generators replaced by the flint rational functions ``sub``."""

    def ev(poly):
        out = None
        for m, c in poly.to_dict().items():
            term = FlintRational(poly.context().constant(c), poly.context().constant(1))
            for g, e in zip(sub, m, strict=True):
                if e:
                    term = term * g ** int(e)
            out = term if out is None else out + term
        return out if out is not None else FlintRational(poly, poly.context().constant(1))

    return ev(value.num) * ev(value.den).inverse()


def _exact(value, point) -> Fraction | None:
    args = [flint.fmpq(Fraction(v).numerator, Fraction(v).denominator) for v in point]
    den = value.den(*args)
    if den == 0:
        return None
    q = value.num(*args) / den
    return Fraction(int(q.p), int(q.q))


def _witness_pair(restricted, new_value, chosen, free, fixed, coords, d, rng):
    """Two rational catalogs on the section, ``z`` and its sign change: the set equal, ``new`` not."""
    for _ in range(_POINT_TRIES):
        z = [int(rng.integers(-3, 4)) or 1 for _ in free]
        zb = [v * (-1 if j in chosen else 1) for j, v in enumerate(z)]
        va = [_exact(v, z) for v in restricted]
        vb = [_exact(v, zb) for v in restricted]
        ja, jb = _exact(new_value, z), _exact(new_value, zb)
        if None in va or None in vb or ja is None or jb is None or va != vb or ja == jb:
            continue

        def catalog(values):
            at = {**fixed, **dict(zip(free, values, strict=True))}
            return tuple(tuple(at[point_symbol(c, i)] for c in coords) for i in range(d))

        return catalog(z), catalog(zb), tuple(va), ja, jb
    return None


def cross_section_generation(
    model: OnePointModel,
    d: int,
    target: int,
    copies,
    expression,
    symbol,
    patterns,
    *,
    seed: int = 0,
):
    """Certify generation on a cross-section, adding copies of ``patterns`` where needed.

    Parameters
    ----------
    model, d, target
        The scenario's model, the number of points, the certified count.
    copies : sequence of Copy
        The set so far.
    expression, symbol : callable
        A copy's catalog form in ``x_1 ..`` and its generator symbol.
    patterns : sequence of Candidate
        Proven invariants whose further copies may be added.

    Returns
    -------
    ``(CrossSection or None, the copies (the set and those added), sign witnesses, reason)``.
    """
    coords = model.coordinates
    copies = list(copies)
    if d > MAX_SECTION_POINTS:
        return (
            None,
            tuple(copies),
            (),
            f"the cross-section certificate is tried up to {MAX_SECTION_POINTS} points only "
            "(its relations grow too large beyond)",
        )
    exprs = [expression(k) for k in copies]
    fixed = choose_section(exprs, coords, d, target, seed)
    if fixed is None:
        return None, (), (), "no cross-section keeps the set's Jacobian rank"
    found = _certify_on(fixed, model, d, copies, expression, symbol, patterns, seed)
    if found[0] is not None:
        return found
    signs = {g for view in model.scenario.views for g in sign_equivalences(view, coords, seed)}
    # A first-point coordinate left free is resolved by copies ending at point 1 only: with no
    # one-point invariant among the patterns, only full first-point patterns can give a certificate.
    partial = any(c.arity == 1 for c in patterns)
    others = symmetric_sections(exprs, coords, d, target, sorted(signs), seed, partial=partial)
    tried = 0
    for other in itertools.islice((f for f in others if f != fixed), MAX_SECTIONS):
        tried += 1
        again = _certify_on(other, model, d, copies, expression, symbol, patterns, seed)
        if again[0] is not None:
            return again
    if not tried:
        return found
    return (
        *found[:3],
        f"{found[3]}; and {tried} further section(s), the first point fixed to a 0/1 pattern "
        "(some coordinates may be free) that keeps sign changes, gave no certificate either",
    )


def _certify_on(fixed, model, d, copies, expression, symbol, patterns, seed):
    """:func:`cross_section_generation` on the section ``fixed`` (same result)."""
    coords = model.coordinates
    copies = list(copies)
    exprs = [expression(k) for k in copies]
    free = [s for s in _all_symbols(coords, d) if s not in fixed]
    dominant = dominant_view(model, d, fixed, seed)
    if dominant is None:
        return (
            None,
            (),
            (),
            "no view maps the cross-section and its unknowns onto its measurements (nor onto "
            "the closure of their image, by the rank its proven kernel leaves)",
        )
    view, image_rank, n_measurements = dominant
    equivalences = _equivalences(model, fixed, free, view, d, seed)
    budget = len(equivalences).bit_length() - 1
    every = {k: symbol(k) for k in copies}
    for cand in patterns:
        for tup in itertools.combinations(range(1, d + 1), cand.arity):
            every.setdefault(Copy(cand.name, tup), symbol(Copy(cand.name, tup)))
    field = _Field([*free, *every.values()])
    probe = _Probe(free, fixed, expression, {s: k for k, s in every.items()}, seed)
    restricted = [probe.restricted(symbol(k)) for k in copies]
    index = {z: j for j, z in enumerate(free)}
    nf: dict = {}
    relations: list[Relation] = []
    witnesses: list[SignWitness] = []
    names = {c.name: c for c in patterns}
    for i in range(1, d + 1):
        own = [index[z] for z in free if z.name.rpartition("_")[2] == str(i)]
        if not own:
            continue
        eqs = [
            _equation(e, symbol(k), fixed, field)
            for k, e in zip(copies, exprs, strict=True)
            if max(k.points) == i
        ]
        solved = _resolve(eqs, own, nf, field, budget)
        if solved is not None and not probe.holds(solved[0], solved[2]):
            solved = None  # false relations (a dependent copy): try one more copy instead
        if solved is None:
            extra = _extra_copy(
                i, copies, patterns, expression, symbol, fixed, eqs, own, nf, field, budget, probe
            )
            if extra is None:
                return (
                    None,
                    tuple(copies),
                    tuple(witnesses),
                    f"on the cross-section, point {i}'s coordinates are not resolved within "
                    f"{budget} square root(s) ({len(equivalences)} proven equivalences), even "
                    "with one more copy of a proven invariant",
                )
            copy, solved = extra
            value = probe.restricted(symbol(copy))
            found = _sign_witness(restricted, value, free, i, fixed, coords, d, seed)
            if found is not None:
                signs, a, b, set_values, ja, jb = found
                cand = names[copy.candidate]
                catalog, measured = type(cand)(
                    cand.name, cand.arity, cand.catalog, cand.measured, copy.points, cand.origin
                ).text()
                witnesses.append(
                    SignWitness(
                        copy.candidate,
                        copy.points,
                        catalog,
                        tuple(measured),
                        signs,
                        a,
                        b,
                        set_values,
                        ja,
                        jb,
                    )
                )
            copies.append(copy)
            exprs.append(expression(copy))
            restricted.append(value)
        rels, nf, field = solved
        relations += [
            Relation(field.gens[j], power, v.to_sympy(field.gens)) for j, power, v in rels
        ]
    generators = tuple((symbol(k), e) for k, e in zip(copies, exprs, strict=True))
    section = CrossSection(
        tuple(fixed.items()),
        tuple(free),
        view,
        tuple(relations),
        tuple(equivalences),
        generators,
        image_rank,
        n_measurements,
    )
    if not check_relations(section):
        return (
            None,
            tuple(copies),
            tuple(witnesses),
            "the relations did not check",
        )  # pragma: no cover
    if section.degree_bound > len(equivalences):
        return None, tuple(copies), tuple(witnesses), "fewer equivalences than the degree bound"
    return section, tuple(copies), tuple(witnesses), ""


def _extra_copy(i, copies, patterns, expression, symbol, fixed, eqs, own, nf, field, budget, probe):
    """The first further copy (fewest points, pattern order) ending at point ``i`` that resolves it.

    Relations that fail at the probe's point are not a resolution (the set's symbols are treated
    as independent while solving, so a copy dependent on the others can give false ones).
    """
    have = set(copies)
    for cand in sorted(patterns, key=lambda c: c.arity):
        for rest in itertools.combinations(range(1, i), cand.arity - 1):
            copy = Copy(cand.name, (*rest, i))
            if copy in have:
                continue
            eq = _equation(expression(copy), symbol(copy), fixed, field)
            solved = _resolve([*eqs, eq], own, nf, field, budget)
            if solved is not None and probe.holds(solved[0], solved[2]):
                return copy, solved
    return None


class _Probe:
    """One rational point of the section and the set's values there: a quick filter of relations.

    It also keeps each copy's form restricted to the section (:meth:`restricted`), which the
    certificate uses as well.  Nothing rests on the filter: the relations kept are checked exactly at the end
    (:func:`check_relations`); it only drops false ones early, so that
    another copy can be tried.  An evaluation that hits a pole says nothing
    (the relations pass).
    """

    def __init__(self, free, fixed, expression, copy_of, seed):
        rng = np.random.default_rng((seed + 5) % 2**63)
        self.point = [Fraction(int(rng.integers(-_RANGE, _RANGE + 1)) or 1) for _ in free]
        self.free, self.fixed, self.expression, self.copy_of = free, fixed, expression, copy_of
        self.forms: dict = {}
        self.values: dict = {}

    def restricted(self, symbol) -> FlintRational:
        """The catalog form of the copy named ``symbol``, restricted to the section (cached)."""
        if symbol not in self.forms:
            copy = self.copy_of[symbol]
            self.forms[symbol] = section_form(self.expression, copy, self.fixed, self.free)
        return self.forms[symbol]

    def _value(self, symbol) -> Fraction | None:
        if symbol not in self.values:
            self.values[symbol] = _exact(self.restricted(symbol), self.point)
        return self.values[symbol]

    def holds(self, relations, field) -> bool:
        """Whether each ``(index, power, value)`` holds at the point (True when undecidable)."""
        n = len(self.free)
        for j, power, value in relations:
            args = list(self.point)
            for t in range(n, len(field.gens)):
                used = int(value.num.degrees()[t]) > 0 or int(value.den.degrees()[t]) > 0
                v = self._value(field.gens[t]) if used else Fraction(0)
                if v is None:
                    return True
                args.append(v)
            got = _exact(value, args)
            if got is not None and got != self.point[j] ** power:
                return False
        return True


def _at_set(poly, field, n_free, values):
    """``poly`` (in the free coordinates and the set's symbols) at the set's catalog forms.

    ``values[t]`` is the flint rational function (in the free coordinates) of
    the set's symbol ``t``; each symbol's powers are cleared with its
    denominator (homogenized), then one polynomial composition.  Returns the
    numerator and denominator polynomials.
    """
    names = [*map(str, field.gens[:n_free])]
    syms = field.gens[n_free:]
    # The zero polynomial has degree -1 in every generator: it needs no clearing.
    tops = [max(int(e), 0) for e in poly.degrees()[n_free:]]
    hom_names = (*names, *(str(s) for s in syms), *(f"_d{t}" for t in range(len(syms))))
    hom_ctx = flint.fmpq_mpoly_ctx.get(hom_names, "lex")
    terms = {}
    for m, c in poly.to_dict().items():
        m = [int(e) for e in m]
        terms[tuple(m + [top - e for top, e in zip(tops, m[n_free:], strict=True)])] = c
    hom = hom_ctx.from_dict(terms)
    free_ctx = values[0].num.context() if values else flint_context(field.gens[:n_free])
    gens = list(free_ctx.gens())
    args = [*gens, *(v.num for v in values), *(v.den for v in values)]
    num = hom.compose(*args, ctx=free_ctx)
    den = free_ctx.constant(1)
    for v, top in zip(values, tops, strict=True):
        if top:
            den *= v.den**top
    return num, den


def check_relations(section: CrossSection) -> bool:
    """Each relation ``w**e = value`` holds on the section: exact substitution of the set.

    The value's numerator and denominator (polynomials in the set's symbols
    and the algebraic coordinates) are composed with the set's catalog forms
    restricted to the section (python-flint), and ``num - w**e den`` must be
    the zero polynomial; a denominator vanishing there fails the check.  The
    relations must also have the shape the degree bound needs: one per free
    coordinate, a square's value in the set alone, a linear one's value in the
    set and the algebraic (squared) coordinates.
    """
    free = list(section.free)
    gens = {g for g, _ in section.generators}
    algebraic = set(section.algebraic)
    if sorted(map(str, (r.coordinate for r in section.relations))) != sorted(map(str, free)):
        return False
    for rel in section.relations:
        allowed = gens if rel.power == 2 else gens | algebraic
        if rel.power not in (1, 2) or not rel.value.free_symbols <= allowed:
            return False
    field = _Field([*free, *(g for g, _ in section.generators)])
    ctx = flint_context(free)
    fixed = dict(section.fixed)
    values = [to_flint(e.xreplace(fixed), ctx, free) for _, e in section.generators]
    n = len(free)
    for rel in section.relations:
        value = field.of(rel.value)
        num, num_den = _at_set(value.num, field, n, values)
        den, den_den = _at_set(value.den, field, n, values)
        if den.is_zero():
            return False
        w = ctx.gens()[free.index(rel.coordinate)]
        if not (num * den_den - w**rel.power * den * num_den).is_zero():
            return False
    return True


def rewrite_on_section(f, section: CrossSection) -> sympy.Expr | None:
    """An invariant ``f`` (catalog form) as a rational function of the set, via the section.

    On the section, ``f`` is reduced by the relations to a polynomial in the
    algebraic coordinates over the set's field; its constant part ``R`` is a
    candidate, returned only when ``R`` with the set's catalog forms
    substituted cancels to ``f`` exactly (in all catalog coordinates).
    """
    field = _Field([*section.free, *(g for g, _ in section.generators)])
    index = {z: j for j, z in enumerate(section.free)}
    g = field.of(f.xreplace(dict(section.fixed)))
    for rel in section.relations:
        if rel.power == 2:
            field.algebraic.append((index[rel.coordinate], field.of(rel.value)))
    # Later solved coordinates may use earlier ones' algebraic coordinates only.
    for rel in reversed(section.relations):
        if rel.power == 1:
            g = field.compose(g, index[rel.coordinate], field.of(rel.value))
    value = field.normal(g)
    algebraic = [j for j, _ in field.algebraic]
    constant = {
        m: c for m, c in value.num.to_dict().items() if not any(int(m[j]) for j in algebraic)
    }
    value = FlintRational(
        field.ctx.from_dict(constant) if constant else field.ctx.constant(0), value.den
    )
    reduced = value.to_sympy(field.gens)
    if reduced.free_symbols & set(section.free):
        return None
    gens = sorted(
        f.free_symbols | {s for _, e in section.generators for s in e.free_symbols}, key=str
    )
    ctx = flint_context(gens)
    values = {s: to_flint(e, ctx, gens) for s, e in section.generators}
    try:
        back = to_flint(reduced, ctx, gens, values=values)
    except ZeroDivisionError:
        return None
    if not (back - to_flint(f, ctx, gens)).is_zero():
        return None
    return reduced
