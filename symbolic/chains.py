r"""Equivalences of a cross-section by chains of constant unknowns.

A *cross-section* of ``d`` points fixes some of their catalog coordinates to
integers (``fixed``) and leaves the others free (``free``, written :math:`z`).
An *equivalence by a chain of constant unknowns* is a rational map
:math:`\sigma` of the free coordinates obtained as follows.  Take a view
whose measurements of a point are the point itself at a rational value
:math:`u_{id}` of its unknowns
(:func:`~viewinv.symbolic.catalog_shape.identity_unknowns`), and write
:math:`h(q, u)` for its measurements put in the coordinates' order, so that
:math:`h(q, u_{id}) = q` and :math:`h(\cdot, u)` maps a point to a point.
For constant rational vectors :math:`g_1, \ldots, g_k` of the unknowns
(the *stages*, ``k`` = 1 or 2 here) apply the composite
:math:`q \mapsto h(\cdots h(q, g_1) \cdots, g_k)` to every point of the
section.  When the fixed coordinates come out as their fixed values
identically in :math:`z`, and the free ones as rational functions
:math:`\sigma(z)`, the chain maps the section into itself.

**What it proves.**  Every invariant :math:`f` of the view satisfies
:math:`f(h(q_1, u), \ldots, h(q_d, u)) = f(q_1, \ldots, q_d)` identically in
the points and the unknowns, hence at every constant :math:`u = g` at which
the point map :math:`h(\cdot, g)` is dominant (then the composition is a
rational function, and the identity specialises).  Applied stage by stage,
:math:`f` is unchanged by the composite, and restricted to the section (the
composite maps it dominantly onto itself, so :math:`f \circ \sigma` is defined
there) :math:`f(\sigma z) = f(z)`.  So invariants of the section are
invariants of the group the :math:`\sigma` generate: a constraint a
generation certificate must respect, and a symmetry outside the unknowns'
chart (the homography's :math:`h_{33} = 1`) reached as a product of two
points inside it.

**How it is checked** (:func:`check_chain`, exact).  (a) The view has
:math:`u_{id}`.  (b) Each stage's point map is the view's measurements with
the stage's constants substituted, reduced in python-flint
(:mod:`viewinv.symbolic.flintfield`); the composite of every point of the
section is computed in the free coordinates and compared with the claimed
image, canonical forms, no evaluation.  (c) At one rational point of the
section (a few tried) each stage's point map is defined and its ``n x n``
Jacobian determinant is non-zero at every point it is applied to (dominant:
a non-zero minor at a point is a non-zero rational function), and the
composite's Jacobian on the free coordinates is non-zero (the section is
mapped dominantly onto itself); exact rationals.

**How candidates are found** (:func:`chain_equivalences`, a filter only: the
proof is :func:`check_chain`).  One stage: every vector of
:data:`ENTRIES` (``{-1, 0, 1}``) for the unknowns.  Two stages: :math:`g_1`
is :math:`u_{id}` with one entry changed by +1 or -1 (an *elementary*
change), :math:`g_2` any vector of :data:`ENTRIES`.  All :math:`g_2` of one
:math:`g_1` are evaluated at once in float64 (numpy, the measurements
lambdified with the unknowns as arrays) at two random integer points of the
section; candidates whose fixed coordinates come out at their values (relative
tolerance :data:`FILTER_TOLERANCE`) are grouped by their rounded image of the
first point, and a few of each group are checked exactly until one passes.
When :math:`3^m` exceeds :data:`MAX_CANDIDATES` (``m`` unknowns) the
vectors of :data:`ENTRIES` are not enumerated: only :math:`u_{id}` itself is
tried (the identity) and no two-stage chain.  Two equivalences are the same
when their images are the same rational functions (canonical forms).
"""

import functools
import itertools
from dataclasses import dataclass

import flint
import numpy as np
import sympy

from viewinv.errors import ViewinvError

from .catalog_shape import identity_unknowns, in_coordinate_order
from .flintfield import FlintRational, flint_context, to_flint
from .model import point_symbol

__all__ = [
    "ENTRIES",
    "FILTER_TOLERANCE",
    "MAX_CANDIDATES",
    "ChainEquivalence",
    "chain_equivalences",
    "check_chain",
    "extended_equivalences",
]

#: The entries of the candidate vectors of the unknowns (one stage, and the second of two).
ENTRIES = (-1, 0, 1)
#: At most this many vectors of :data:`ENTRIES` per stage (``3**m``); beyond, no enumeration.
MAX_CANDIDATES = 10**4
#: Relative tolerance of the float filter on the fixed coordinates.
FILTER_TOLERANCE = 1e-8
#: Significant digits of the filter's rounded images (the grouping of candidates).
_KEY_DIGITS = 8
#: Candidates of one group checked exactly before the group is given up.
_EXACT_TRIES = 4
#: Rational points of the section tried for the Jacobians of :func:`check_chain`.
_POINT_TRIES = 8
#: Draws of start points for an elementary change of the unknowns that sends one to a pole.
_REDRAWS = 4
#: Random integer coordinates: 1.._RANGE with a random sign.
_RANGE = 9


@dataclass(frozen=True)
class ChainEquivalence:
    """An equivalence of a cross-section by a chain of constant unknowns (module docstring).

    Attributes
    ----------
    view : int
        The view, 0-based.
    stages : tuple of tuple of (sympy.Symbol, sympy.Rational)
        The constant unknowns of each stage, applied in order: every unknown
        of the view with its value.
    image : tuple of (sympy.Symbol, sympy.Expr)
        Each free coordinate with its image, a rational function of the free
        coordinates.
    """

    view: int
    stages: tuple[tuple[tuple[sympy.Symbol, sympy.Rational], ...], ...]
    image: tuple[tuple[sympy.Symbol, sympy.Expr], ...]

    def to_json(self) -> dict:
        """``{"view": 1-based, "stages": [{unknown: value}, ...], "image": {coordinate: expr}}``."""
        return {
            "view": self.view + 1,
            "stages": [{str(u): str(v) for u, v in stage} for stage in self.stages],
            "image": {str(z): str(e) for z, e in self.image},
        }


def _section(model, d: int, fixed: dict, free) -> tuple[sympy.Symbol, ...]:
    """The coordinates of points 1..d in order, after checking that fixed and free partition them."""
    symbols = tuple(point_symbol(c, i) for i in range(d) for c in model.coordinates)
    free = list(free)
    if len(set(free)) != len(free) or set(free) & set(fixed):
        raise ViewinvError("the free coordinates must be distinct and not fixed")
    if set(free) | set(fixed) != set(symbols):
        raise ViewinvError(f"fixed and free must be exactly the coordinates of points 1..{d}")
    return symbols


@functools.lru_cache(maxsize=512)
def _stage_map(view, coords: tuple, order: tuple, stage: tuple):
    """The point map ``q -> h(q, g)`` of one stage: (flint in ``coords``, sympy), or None.

    None when a measurement is not a rational function of the point there
    (a denominator vanishing identically at those unknowns).
    """
    sub = dict(stage)
    ctx = flint_context(coords)
    try:
        values = tuple(
            to_flint(e.xreplace(sub), ctx, coords) for e in in_coordinate_order(view, order)
        )
    except (ViewinvError, ZeroDivisionError, TypeError):
        return None
    return values, tuple(v.to_sympy(coords) for v in values)


def _identity(model, view_index: int):
    views = model.scenario.views
    if not 0 <= view_index < len(views):
        return None
    return identity_unknowns(views[view_index], tuple(model.coordinates))


def _composite(model, view_index, order, stages, d, fixed, free):
    """Every point of the section through the stages: flint rationals in ``free``, or None."""
    coords = tuple(model.coordinates)
    view = model.scenario.views[view_index]
    ctx = flint_context(free)
    one = ctx.constant(1)
    gens = dict(zip(free, ctx.gens(), strict=False))
    points = []
    for i in range(d):
        point = []
        for c in coords:
            s = point_symbol(c, i)
            if s in fixed:
                point.append(FlintRational(ctx.constant(flint.fmpq(int(fixed[s]))), one))
            else:
                point.append(FlintRational(gens[s], one))
        points.append(point)
    for stage in stages:
        maps = _stage_map(view, coords, tuple(order), tuple(stage))
        if maps is None:
            return None
        try:
            points = [
                [to_flint(e, ctx, free, values=dict(zip(coords, p, strict=True))) for e in maps[1]]
                for p in points
            ]
        except ZeroDivisionError:
            return None
    return points


def _value(value: FlintRational, args) -> flint.fmpq | None:
    den = value.den(*args)
    return None if den == 0 else value.num(*args) / den


def _det(rows) -> flint.fmpq:
    return flint.fmpq_mat(len(rows), len(rows), [x for row in rows for x in row]).det()


def _random_values(symbols, fixed, rng) -> list[int]:
    return [
        int(fixed[s]) if s in fixed else int(rng.integers(1, _RANGE + 1)) * int(rng.choice((-1, 1)))
        for s in symbols
    ]


def _dominant_at(model, view_index, order, stages, composite, d, free, values) -> bool | None:
    """(c) of :func:`check_chain` at one point: True, False (a zero Jacobian), None (undefined)."""
    coords = tuple(model.coordinates)
    view = model.scenario.views[view_index]
    n = len(coords)
    points = [[flint.fmpq(v) for v in values[i * n : (i + 1) * n]] for i in range(d)]
    for stage in stages:
        maps, _ = _stage_map(view, coords, tuple(order), tuple(stage))
        jac = [[h.derivative(k) for k in range(n)] for h in maps]
        moved = []
        for q in points:
            image = [_value(h, q) for h in maps]
            rows = [[_value(x, q) for x in row] for row in jac]
            if None in image or any(None in row for row in rows):
                return None
            if _det(rows) == 0:
                return False
            moved.append(image)
        points = moved
    symbols = [point_symbol(c, i) for i in range(d) for c in coords]
    z = [flint.fmpq(values[symbols.index(s)]) for s in free]
    index = {s: (i, c) for i in range(d) for c, s in enumerate(symbols[i * n : (i + 1) * n])}
    rows = []
    for s in free:
        i, c = index[s]
        row = [_value(composite[i][c].derivative(k), z) for k in range(len(free))]
        if None in row:
            return None
        rows.append(row)
    return not rows or _det(rows) != 0


def check_chain(
    eq: ChainEquivalence, model, d: int, fixed: dict, free: list, *, seed: int = 0
) -> bool:
    """Whether ``eq`` is an equivalence of the section by a chain of constant unknowns (exact).

    Parameters
    ----------
    eq : ChainEquivalence
        The claimed equivalence.
    model : OnePointModel
        The model (its scenario's views and its coordinates).
    d : int
        The number of points of the section.
    fixed : dict of sympy.Symbol to int
        The fixed coordinates of points 1..d and their values.
    free : list of sympy.Symbol
        The other coordinates of points 1..d.
    seed : int
        Seed of the rational points tried for (c).

    Returns
    -------
    bool
        True when (a) the view has an identity value of its unknowns
        (:func:`~viewinv.symbolic.catalog_shape.identity_unknowns`); (b) every
        stage gives every unknown of the view a rational value, and the
        composite of the stages (exact, flint) maps every fixed coordinate to
        its value and every free one to its image in ``eq.image``, identically
        in the free coordinates; (c) at one rational point of the section
        each stage's point map is defined with a non-zero ``n x n`` Jacobian
        determinant at every point, and the composite's Jacobian on the free
        coordinates is non-zero.  False otherwise (not proven).

    Raises
    ------
    ViewinvError
        When ``fixed`` and ``free`` do not partition the coordinates of points 1..d.
    """
    _section(model, d, fixed, free)
    free = list(free)
    identity = _identity(model, eq.view)
    if identity is None or not eq.stages:
        return False
    _, order = identity
    unknowns = model.scenario.views[eq.view].unknowns
    stages = []
    for stage in eq.stages:
        names = [u for u, _ in stage]
        if sorted(names, key=str) != sorted(unknowns, key=str) or len(set(names)) != len(names):
            return False
        values = [sympy.sympify(v) for _, v in stage]
        if not all(v.is_Rational for v in values):
            return False
        stages.append(tuple(zip(names, values, strict=True)))
    image = dict(eq.image)
    if set(image) != set(free) or len(eq.image) != len(free):
        return False
    return _composite_checks(eq, model, d, fixed, free, seed, order, stages, None)


def _composite_checks(eq, model, d, fixed, free, seed, order, stages, composite) -> bool:
    """(b) and (c) of :func:`check_chain` for well-formed stages; ``composite`` computed if None.

    :func:`chain_equivalences` passes the composite it built the image from (the same
    function of the same stages: computing it again would only repeat it).
    """
    symbols = _section(model, d, fixed, free)
    image = dict(eq.image)
    if composite is None:
        composite = _composite(model, eq.view, order, stages, d, fixed, free)
    if composite is None:
        return False
    ctx = flint_context(free)
    n = len(model.coordinates)
    for k, s in enumerate(symbols):
        value = composite[k // n][k % n]
        try:
            target = to_flint(sympy.sympify(image[s]) if s in image else fixed[s], ctx, free)
        except (ViewinvError, ZeroDivisionError, TypeError):
            return False
        if not (value - target).is_zero():
            return False
    rng = np.random.default_rng((seed + 11) % 2**63)
    for _ in range(_POINT_TRIES):
        values = _random_values(symbols, fixed, rng)
        verdict = _dominant_at(model, eq.view, order, stages, composite, d, free, values)
        if verdict:
            return True
    return False


@functools.lru_cache(maxsize=16)
def _lambdified(view, coords: tuple, order: tuple):
    """The measurements in the coordinates' order as one numpy function of (coordinates, unknowns)."""
    return sympy.lambdify((*coords, *view.unknowns), in_coordinate_order(view, order), "numpy")


@functools.lru_cache(maxsize=16)
def _vectors(m: int) -> np.ndarray:
    return np.array(list(itertools.product(ENTRIES, repeat=m)), np.float64).reshape(-1, m)


def _moved(function, points: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Every point (d x n) through every vector ``g`` (N x m): an (N, d, n) float array.

    One call on broadcast arrays (points down, vectors across): elementwise, the same
    values as one call per point.
    """
    out = np.empty((g.shape[0], *points.shape))
    with np.errstate(all="ignore"):
        values = function(*points.T[:, :, None], *g.T[:, None, :])
        for c, v in enumerate(values):
            out[:, :, c] = np.broadcast_to(
                np.asarray(v, np.float64), points.shape[:1] + g.shape[:1]
            ).T
    return out


def _kept(images: np.ndarray, fixed_at: list, fixed_values: np.ndarray) -> np.ndarray:
    """Which candidates (rows) keep the fixed coordinates at their values, within the tolerance."""
    flat = images.reshape(images.shape[0], -1)
    finite = np.all(np.isfinite(flat), axis=1)
    scale = 1 + np.max(np.abs(np.where(np.isfinite(flat), flat, 0)), axis=1)
    if not fixed_at:
        return finite
    close = np.abs(flat[:, fixed_at] - fixed_values) <= FILTER_TOLERANCE * scale[:, None]
    return finite & np.all(close, axis=1)


def _key(row: np.ndarray) -> tuple:
    return tuple(float(f"{x:.{_KEY_DIGITS}g}") + 0.0 for x in row)


def _stage(unknowns, values) -> tuple:
    return tuple((u, sympy.Integer(round(float(v)))) for u, v in zip(unknowns, values, strict=True))


def _candidates(model, view_index, d, fixed, free, rng):
    """Filtered chains of one view: {rounded image: [stages, ...]} in the order found."""
    coords = tuple(model.coordinates)
    view = model.scenario.views[view_index]
    identity = identity_unknowns(view, coords)
    if identity is None:
        return {}
    ident, order = identity
    unknowns = view.unknowns
    m, n = len(unknowns), len(coords)
    function = _lambdified(view, coords, tuple(order))
    symbols = [point_symbol(c, i) for i in range(d) for c in coords]
    fixed_at = [k for k, s in enumerate(symbols) if s in fixed]
    free_at = [symbols.index(s) for s in free]
    fixed_values = np.array([float(fixed[symbols[k]]) for k in fixed_at])
    starts = [
        np.array(_random_values(symbols, fixed, rng), np.float64).reshape(d, n) for _ in range(2)
    ]
    u_id = np.array([float(v) for _, v in ident])
    groups: dict = {}

    def add(prefix, points, vectors):
        images = [_moved(function, p, vectors) for p in points]
        keep = _kept(images[0], fixed_at, fixed_values) & _kept(images[1], fixed_at, fixed_values)
        flat = images[0].reshape(images[0].shape[0], -1)
        for r in np.flatnonzero(keep):
            group = groups.setdefault(_key(flat[r, free_at]), [])
            if len(group) < _EXACT_TRIES:
                group.append((*prefix, _stage(unknowns, vectors[r])))

    add((), starts, u_id.reshape(1, m))
    if len(ENTRIES) ** m > MAX_CANDIDATES:
        return groups
    vectors = _vectors(m)
    add((), starts, vectors)
    for k, step in itertools.product(range(m), (1, -1)):
        g1 = u_id.copy()
        g1[k] += step
        # A start point at a pole of this change: other start points (five conics, seed 0, lost
        # 8 of the 24 chains with the first ones).
        these = starts
        for _ in range(_REDRAWS):
            first = [_moved(function, p, g1.reshape(1, m))[0] for p in these]
            if all(np.all(np.isfinite(p)) for p in first):
                add((_stage(unknowns, g1),), first, vectors)
                break
            these = [
                np.array(_random_values(symbols, fixed, rng), np.float64).reshape(d, n)
                for _ in range(2)
            ]
    return groups


def chain_equivalences(
    model, d: int, fixed: dict, free: list, *, seed: int = 0, limit: int = 256
) -> tuple[ChainEquivalence, ...]:
    """The distinct equivalences of a section by chains of constant unknowns found (module docstring).

    Parameters
    ----------
    model : OnePointModel
        The model; every view with an identity value of its unknowns is searched.
    d : int
        The number of points of the section.
    fixed : dict of sympy.Symbol to int
        The fixed coordinates of points 1..d and their values.
    free : list of sympy.Symbol
        The other coordinates of points 1..d (the order of each image).
    seed : int
        Seed of the filter's random points.
    limit : int
        At most this many equivalences.

    Returns
    -------
    tuple of ChainEquivalence
        Each passing :func:`check_chain`, pairwise distinct (different
        images), the identity first (:math:`u_{id}` of the first such view).
        One-stage chains of vectors of :data:`ENTRIES`, then two-stage chains
        (an elementary change of :math:`u_{id}`, then a vector of
        :data:`ENTRIES`); neither is enumerated for a view of ``m`` unknowns
        with ``3**m`` above :data:`MAX_CANDIDATES`.  Found, not all: a
        section may have equivalences of other shapes.

    Raises
    ------
    ViewinvError
        When ``fixed`` and ``free`` do not partition the coordinates of points 1..d.
    """
    _section(model, d, fixed, free)
    free = list(free)
    rng = np.random.default_rng(seed % 2**63)
    found: list[ChainEquivalence] = []
    seen: set = set()
    for v in range(len(model.scenario.views)):
        identity = _identity(model, v)
        if identity is None:
            continue
        _, order = identity
        for group in _candidates(model, v, d, fixed, free, rng).values():
            if len(found) >= limit:
                return tuple(found)
            for stages in group:
                composite = _composite(model, v, order, stages, d, fixed, free)
                if composite is None:
                    continue
                image = _image(model, composite, d, free)
                key = tuple(str(e) for _, e in image)
                if key in seen:
                    break
                eq = ChainEquivalence(v, tuple(stages), image)
                if _composite_checks(eq, model, d, fixed, free, seed, order, stages, composite):
                    seen.add(key)
                    found.append(eq)
                    break
    return tuple(found)


def _image(model, composite, d: int, free) -> tuple:
    """``((free coordinate, its image), ...)``: the composite's values, in sympy."""
    index = {point_symbol(c, i): (i, k) for i in range(d) for k, c in enumerate(model.coordinates)}
    return tuple((s, composite[index[s][0]][index[s][1]].to_sympy(free)) for s in free)


def extended_equivalences(
    model, d: int, fixed: dict, free: list, base, *, seed: int = 0
) -> tuple[ChainEquivalence, ...]:
    """The chains of ``base`` (equivalences of a section of fewer points) on this section.

    A chain of constant unknowns moves every point by the same map, so on a section with more
    points (the same fixed coordinates, the later points free) the base's chains are
    equivalences again, distinct when they are distinct on the base (the base's last point is
    free: equal maps there are equal maps).  Each is imaged and checked here exactly
    (:func:`check_chain`'s (b) and (c)); those that fail are left out.
    """
    _section(model, d, fixed, free)
    free = list(free)
    found = []
    for eq in base:
        identity = _identity(model, eq.view)
        if identity is None:
            continue
        _, order = identity
        stages = [tuple(stage) for stage in eq.stages]
        composite = _composite(model, eq.view, order, stages, d, fixed, free)
        if composite is None:
            continue
        moved = ChainEquivalence(eq.view, eq.stages, _image(model, composite, d, free))
        if _composite_checks(moved, model, d, fixed, free, seed, order, stages, composite):
            found.append(moved)
    return tuple(found)
