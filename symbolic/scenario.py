r"""Scenarios: points, views (unknowns and measurements) and candidate invariants.

A scenario says what one catalog point looks like (its coordinates), what
each view measures of every point and which unknowns (observer or camera
parameters, shared by all points of that view) the measurements depend on.
The invariants of interest are the functions of the catalog that can be
computed from the measurements of every view alone: the field
:math:`K = K_2 \cap \bigcap_v K_1^{(v)}` of the paper's Eqs. 11-12 (one
:math:`K_1` per view for discrete viewpoints, Sec. III.C).

Unknowns belong to their view: the same name in two views denotes two
independent unknowns (the second view's copy is primed, ``r'``), as two
images taken from two places.

File format (TOML), exactly as the project documents it::

    name = "line motion, calibrated camera, known attitude"
    coordinates = ["x", "y", "z"]
    points = 3

    [constants]
    # f = 2

    [definitions]        # named sub-expressions, in order; substituted as parsed trees
    # h = "z - r"

    [[view]]
    unknowns = ["r"]
    measurements = ["x/(z - r)", "y/(z - r)"]

    [[invariant]]
    catalog = "x/y"
    measured = "m1/m2"

    [[invariant]]                  # a two-point candidate
    catalog = "x_1*y_2 - x_2*y_1"
    measured = "..."               # in m1_1, m2_1, m1_2, m2_2

``measured`` is written in the point's measurements ``m1, m2, ...``; a string
is checked against every view, a list gives one expression per view.  A
multi-point candidate writes catalog coordinate ``c`` of point ``k`` as
``c_k`` and measurement ``j`` of point ``k`` as ``mj_k`` (1-based ``k``, at
most the scenario's ``points``); it is a pattern, applied to tuples of
distinct points (:meth:`Candidate.point_tuples`).  Unsuffixed names make a
one-point candidate; the two styles do not mix.
A definition may use constants, coordinates, the unknowns of the views
(in a view, its own copy) and earlier definitions; a measurement may use the
definitions whose unknowns its view has, a ``catalog`` those of constants
and coordinates only (``u_2`` is definition ``u`` of point 2 in a multi-point
candidate), a ``measured`` those of constants only.
"""

import itertools
import keyword
import math
import re
import tomllib
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import sympy

from viewinv.errors import ScenarioError, TooLargeError

from .expr import parse_expression

__all__ = [
    "LIMITS",
    "Candidate",
    "Scenario",
    "View",
    "check_candidate_points",
    "load_scenario",
    "measurement_symbol",
    "scenario_from_dict",
    "slot_symbol",
]

#: Size limits checked before any algebra is done.
LIMITS = {
    "file_bytes": 256 * 1024,
    "coordinates": 12,
    "views": 12,
    "unknowns": 16,
    "measurements": 12,
    "invariants": 32,
    "points": 5000,
    "definitions": 64,
}

_IDENT = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_TOP_KEYS = {
    "name",
    "description",
    "coordinates",
    "points",
    "constants",
    "definitions",
    "view",
    "invariant",
    "shared",
}
_MEASUREMENT_NAME = re.compile(r"^m\d+(_\d+)?$")
_VIEW_KEYS = {"unknowns", "measurements"}
_INVARIANT_KEYS = {"catalog", "measured", "name"}


def slot_symbol(coordinate: sympy.Symbol, slot: int) -> sympy.Symbol:
    """The copy of a coordinate for slot ``slot`` of a multi-point candidate."""
    return sympy.Symbol(f"{coordinate.name}#{slot}")


def measurement_symbol(j: int, slot: int = 0) -> sympy.Symbol:
    """Measurement ``m{j}`` (1-based) of slot ``slot``."""
    return sympy.Symbol(f"m{j}#{slot}")


@dataclass(frozen=True)
class View:
    """One view: its unknowns and what it measures of each point.

    ``measurements`` are expressions in the scenario's coordinates and this
    view's ``unknowns`` (constants already substituted).
    """

    unknowns: tuple[sympy.Symbol, ...]
    measurements: tuple[sympy.Expr, ...]


@dataclass(frozen=True)
class Candidate:
    """A candidate invariant, for a certified lower bound.

    Parameters
    ----------
    name : str
        A label, e.g. ``"clocking angle (Eq. 24)"``.
    arity : int
        How many points it involves (1 for the paper's clocking angle).
    catalog : sympy.Expr
        In the slot symbols :func:`slot_symbol` ``(c, s)`` of the coordinates.
    measured : tuple of sympy.Expr
        One per view, in the measurement symbols :func:`measurement_symbol`.
    labels : tuple of int
        The 1-based point suffixes the candidate was written with, one per
        slot (``(1, 2)`` for ``x_1 - x_2``); ``(1,)`` for a one-point candidate.
    origin : str
        Where it came from: ``"file"`` (a scenario's ``[[invariant]]``),
        ``"preset"`` or ``"search"`` (:mod:`viewinv.symbolic.search`).

    Notes
    -----
    Its copies are the candidate applied to tuples of distinct points
    (:meth:`point_tuples`); :mod:`viewinv.symbolic.lower` keeps those that
    raise the Jacobian rank.
    """

    name: str
    arity: int
    catalog: sympy.Expr
    measured: tuple[sympy.Expr, ...]
    labels: tuple[int, ...] = ()
    origin: str = "file"

    def point_tuples(self, d: int) -> Iterator[tuple[int, ...]]:
        """Every tuple of ``arity`` distinct 0-based points out of ``d``, in a fixed order.

        First the increasing tuples in lexicographic order (``(0, 1), (0, 2), ...,
        (1, 2), ...``), then, for a multi-point candidate, the other orderings
        of each (a candidate need not be symmetric in its points).  Nothing
        for ``d < arity``.
        """
        k = self.arity
        yield from itertools.combinations(range(d), k)
        if k > 1:
            for combo in itertools.combinations(range(d), k):
                for perm in itertools.permutations(combo):
                    if perm != combo:
                        yield perm

    def n_tuples(self, d: int) -> int:
        """How many tuples :meth:`point_tuples` yields: d! / (d - arity)!."""
        return math.perm(d, self.arity) if d >= self.arity else 0

    def text(self) -> tuple[str, list[str]]:
        """The catalog and measured forms in the file syntax (``x_1``, ``m1_2``)."""
        labels = self.labels or tuple(range(1, self.arity + 1))
        exprs = (self.catalog, *self.measured)
        names = {}
        for sym in set().union(*(e.free_symbols for e in exprs)):
            base, sep, slot = sym.name.partition("#")
            if sep:
                names[sym] = sympy.Symbol(f"{base}_{labels[int(slot)]}")
        return str(self.catalog.xreplace(names)), [str(m.xreplace(names)) for m in self.measured]


@dataclass(frozen=True)
class Scenario:
    """A measurement model whose view invariants are to be counted."""

    name: str
    coordinates: tuple[sympy.Symbol, ...]
    views: tuple[View, ...]
    candidates: tuple[Candidate, ...] = ()
    points: int = 3
    source: str = ""
    description: str = field(default="", compare=False)
    shared: tuple[str, ...] = ()
    #: The file's views (1-based) measured together as each of ``views``, when unknowns are shared.
    groups: tuple[tuple[int, ...], ...] = ()

    @property
    def unknowns(self) -> tuple[sympy.Symbol, ...]:
        return tuple(u for v in self.views for u in v.unknowns)


def load_scenario(path: str | Path, *, progress: Callable[[str], None] | None = None) -> Scenario:
    """Read and validate a scenario file (TOML).

    ``progress``, if given, is called with what is being parsed (for a
    progress line on a terminal; a large model takes seconds to build).

    Raises
    ------
    ScenarioError
        Naming the file, the field and the offending text.
    """
    path = Path(path)
    where = str(path)
    if path.is_dir():
        raise ScenarioError(f"{where}: is a directory, not a scenario file")
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise ScenarioError(f"{where}: cannot read scenario file ({exc.strerror})") from None
    if size > LIMITS["file_bytes"]:
        raise TooLargeError(
            f"{where}: file has {size} bytes, more than the limit {LIMITS['file_bytes']}"
        )
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ScenarioError(f"{where}: cannot read scenario file ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{where}: not a UTF-8 text file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{where}: not valid TOML: {exc}") from None
    return scenario_from_dict(data, where, default_name=path.stem, progress=progress)


#: Names the candidate syntax gives a meaning: measurements (m1, m1_2) and point suffixes (x_2).
_RESERVED = re.compile(r"^(m[0-9]+(_[0-9]+)?|.*_[0-9]+)$")


def _check_not_reserved(name: str, here: str) -> None:
    if _RESERVED.match(name):
        raise ScenarioError(
            f"{here}: {name!r} is reserved: m1, m2, ... name measurements and a suffix _k names "
            "point k in candidates (x_2); choose another name"
        )


def _identifiers(value, where: str, field_name: str, *, allow_empty: bool) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ScenarioError(f"{where}: {field_name} must be a list of names, got {value!r}")
    if not value and not allow_empty:
        raise ScenarioError(f"{where}: {field_name} must not be empty")
    for v in value:
        if not _IDENT.match(v) or keyword.iskeyword(v):
            raise ScenarioError(
                f"{where}: {field_name}: {v!r} is not a valid name (letters, digits, _; "
                "starting with a letter)"
            )
        _check_not_reserved(v, f"{where}: {field_name}")
    dup = sorted({v for v in value if value.count(v) > 1})
    if dup:
        raise ScenarioError(f"{where}: {field_name}: repeated name(s) {dup}")
    return value


def _check_limit(count: int, key: str, where: str, what: str) -> None:
    if count > LIMITS[key]:
        raise TooLargeError(f"{where}: {count} {what}, more than the limit {LIMITS[key]}")


def _check_keys(table: Mapping, allowed: set[str], where: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise ScenarioError(f"{where}: unknown field(s) {extra} (allowed: {sorted(allowed)})")


def _constants(raw, where: str) -> dict[str, sympy.Rational]:
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where}: [constants] must be a table of name = number")
    out = {}
    for name, value in raw.items():
        here = f"{where}: constants.{name}"
        if not _IDENT.match(name) or keyword.iskeyword(name):
            raise ScenarioError(f"{here}: {name!r} is not a valid name")
        _check_not_reserved(name, here)
        if isinstance(value, bool):
            raise ScenarioError(f"{here}: expected a number, got {value!r}")
        if isinstance(value, int):
            out[name] = sympy.Integer(value)
        elif isinstance(value, float):
            if value != value or value in (float("inf"), float("-inf")):
                raise ScenarioError(f"{here}: expected a finite number, got {value!r}")
            out[name] = sympy.Rational(repr(value))
        elif isinstance(value, str):
            out[name] = parse_expression(value, {}, here)
        else:
            raise ScenarioError(f"{here}: expected a number, got {value!r}")
    return out


def _view_unknowns(raw, here: str, coord_names, constants) -> list[str]:
    """Validate a [[view]] table's keys and unknowns; its unknowns' names."""
    if not isinstance(raw, dict):
        raise ScenarioError(f"{here}: must be a table")
    _check_keys(raw, _VIEW_KEYS, here)
    unknown_names = _identifiers(raw.get("unknowns", []), here, "unknowns", allow_empty=True)
    _check_limit(len(unknown_names), "unknowns", here, "unknowns")
    clash = sorted(set(unknown_names) & (set(coord_names) | set(constants)))
    if clash:
        raise ScenarioError(f"{here}: unknowns {clash} are also coordinates or constants")
    return unknown_names


def _definitions(raw, where: str, coords, constants, unknown_names) -> dict[str, sympy.Expr]:
    """The ``[definitions]`` table: named sub-expressions, in the order written.

    Each value is parsed with the same safe parser, over the constants, the
    coordinates, the unknowns of every view (unprimed: a view's copy is
    substituted where the definition is used) and the definitions above it;
    a name is replaced by the parsed tree of its definition, never by its text.

    Returns
    -------
    dict of str to sympy.Expr
        In the scenario's coordinates and the unknowns' unprimed symbols.
    """
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise ScenarioError(f'{where}: [definitions] must be a table of name = "expression"')
    _check_limit(len(raw), "definitions", where, "definitions")
    coord_names = [c.name for c in coords]
    base = {**constants, **{c.name: c for c in coords}}
    base.update({u: sympy.Symbol(u) for u in unknown_names})
    order = list(raw)
    out: dict[str, sympy.Expr] = {}
    for k, (name, text) in enumerate(raw.items()):
        here = f"{where}: definitions.{name}"
        _check_definition_name(name, here, coord_names, constants, unknown_names)
        refused = {name: "a definition cannot use itself (no recursion)"}
        refused.update(
            {
                later: f"definition {later!r} comes later in [definitions] (they are read in "
                "order: move it above)"
                for later in order[k + 1 :]
            }
        )
        out[name] = parse_expression(text, {**base, **out}, here, refused=refused)
    return out


def _check_definition_name(name, here, coord_names, constants, unknown_names) -> None:
    if not _IDENT.match(name) or keyword.iskeyword(name):
        raise ScenarioError(
            f"{here}: {name!r} is not a valid name (letters, digits, _; starting with a letter)"
        )
    if name in coord_names:
        raise ScenarioError(f"{here}: {name!r} is also a coordinate")
    if name in constants:
        raise ScenarioError(f"{here}: {name!r} is also a constant")
    if name in unknown_names:
        raise ScenarioError(f"{here}: {name!r} is also an unknown of a view")
    if _MEASUREMENT_NAME.match(name):
        raise ScenarioError(f"{here}: {name!r} is reserved: m1, m2, ... name the measurements")
    suffixed = re.match(r"^(.*)_\d+$", name)
    if suffixed and suffixed.group(1) in coord_names:
        raise ScenarioError(
            f"{here}: {name!r} is reserved: {suffixed.group(1)}_1, {suffixed.group(1)}_2, ... "
            "name the coordinates of the points of a candidate"
        )


_CATALOG_CONTEXT = (
    "a catalog expression (a function of the points alone: coordinates and constants)"
)
_MEASURED_CONTEXT = "a measured expression (m1, m2, ... and constants only)"


def _usable(definitions: Mapping[str, sympy.Expr], allowed: set, context: str):
    """Split ``definitions`` into those using only ``allowed`` symbols and refusal messages."""
    usable, refused = {}, {}
    for name, expr in definitions.items():
        extra = sorted(str(s) for s in expr.free_symbols - allowed)
        if extra:
            refused[name] = (
                f"definition {name!r} uses {', '.join(extra)}, not available in {context}"
            )
        else:
            usable[name] = expr
    return usable, refused


def _prime(symbol_name: str, view_index: int, n_views: int) -> sympy.Symbol:
    return sympy.Symbol(symbol_name + "'" * view_index if n_views > 1 else symbol_name)


def scenario_from_dict(
    data: Mapping,
    where: str,
    *,
    default_name: str = "scenario",
    progress: Callable[[str], None] | None = None,
) -> Scenario:
    """Validate a parsed TOML document (or an equal dict) into a :class:`Scenario`."""
    report = progress or (lambda stage: None)
    if not isinstance(data, Mapping):
        raise ScenarioError(f"{where}: expected a table at the top level")
    _check_keys(data, _TOP_KEYS, where)
    name = data.get("name", default_name)
    if not isinstance(name, str):
        raise ScenarioError(f"{where}: name must be a string, got {name!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ScenarioError(f"{where}: description must be a string, got {description!r}")

    if "coordinates" not in data:
        raise ScenarioError(
            f'{where}: missing field \'coordinates\' (e.g. coordinates = ["x", "y", "z"])'
        )
    coord_names = _identifiers(data["coordinates"], where, "coordinates", allow_empty=False)
    _check_limit(len(coord_names), "coordinates", where, "coordinates")
    coords = tuple(sympy.Symbol(c) for c in coord_names)

    points = data.get("points", 3)
    if isinstance(points, bool) or not isinstance(points, int) or points < 1:
        raise ScenarioError(f"{where}: points must be a positive integer, got {points!r}")
    _check_limit(points, "points", where, "points")

    constants = _constants(data.get("constants"), where)
    clash = sorted(set(constants) & set(coord_names))
    if clash:
        raise ScenarioError(f"{where}: constants {clash} are also coordinates")

    raw_views = data.get("view")
    if not isinstance(raw_views, list) or not raw_views:
        raise ScenarioError(f"{where}: at least one [[view]] with measurements is needed")
    _check_limit(len(raw_views), "views", where, "views")
    view_unknowns = [
        _view_unknowns(raw, f"{where}: view {v + 1}", coord_names, constants)
        for v, raw in enumerate(raw_views)
    ]
    report("parsing [definitions]")
    definitions = _definitions(
        data.get("definitions"), where, coords, constants, [u for us in view_unknowns for u in us]
    )
    shared = _shared(data.get("shared", []), where, view_unknowns, coord_names, constants)
    views = []
    for v, (raw, unknown_names) in enumerate(zip(raw_views, view_unknowns, strict=True)):
        here = f"{where}: view {v + 1}"
        prime = {
            sympy.Symbol(u): sympy.Symbol(u) if u in shared else _prime(u, v, len(raw_views))
            for u in unknown_names
        }
        unknowns = tuple(prime.values())
        raw_meas = raw.get("measurements")
        if not isinstance(raw_meas, list) or not raw_meas:
            raise ScenarioError(
                f"{here}: measurements must be a non-empty list of expressions, got {raw_meas!r}"
            )
        _check_limit(len(raw_meas), "measurements", here, "measurements")
        usable, refused = _usable(
            definitions,
            set(coords) | set(prime),
            f"view {v + 1} (its unknowns: {', '.join(unknown_names) or 'none'})",
        )
        names = {**constants, **dict(zip(coord_names, coords, strict=True))}
        names.update({d: e.xreplace(prime) for d, e in usable.items()})
        names.update(dict(zip(unknown_names, unknowns, strict=True)))
        meas = []
        for j, m in enumerate(raw_meas):
            report(f"parsing view {v + 1}, measurement {j + 1} of {len(raw_meas)}")
            meas.append(parse_expression(m, names, f"{here}, measurements[{j}]", refused=refused))
        meas = tuple(meas)
        for j, m in enumerate(meas):
            if not m.free_symbols:
                raise ScenarioError(
                    f"{here}, measurements[{j}]: {raw_meas[j]!r} is a constant: it depends on "
                    "neither the point's coordinates nor the unknowns"
                )
        views.append(View(unknowns, meas))
    groups = _view_groups(view_unknowns, shared)
    views = [_merged(views, group, where) for group in groups]

    candidates = tuple(
        _candidate(raw, i, where, coords, coord_names, constants, views, definitions)
        for i, raw in enumerate(_list_of_tables(data.get("invariant", []), where, "invariant"))
    )
    _check_limit(len(candidates), "invariants", where, "invariants")
    names = [c.name for c in candidates]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ScenarioError(
            f"{where}: [[invariant]] names must differ (they label the copies), repeated: {repeated}"
        )
    return Scenario(
        name,
        coords,
        tuple(views),
        candidates,
        points,
        where,
        description,
        tuple(shared),
        tuple(tuple(v + 1 for v in g) for g in groups) if shared else (),
    )


def _shared(raw, where: str, view_unknowns, coord_names, constants) -> list[str]:
    """The ``shared`` list: unknowns that take one value in every view that lists them."""
    names = _identifiers(raw, where, "shared", allow_empty=True)
    for name in names:
        here = f"{where}: shared: {name!r}"
        if name in coord_names or name in constants:
            what = "a coordinate" if name in coord_names else "a constant"
            raise ScenarioError(f"{here} is {what}; only unknowns of views can be shared")
        having = [v + 1 for v, us in enumerate(view_unknowns) if name in us]
        if not having:
            raise ScenarioError(
                f"{here} is not an unknown of any view (list it in the unknowns of the views "
                "that share it)"
            )
        if len(having) == 1:
            raise ScenarioError(
                f"{here} is an unknown of view {having[0]} only; a shared unknown takes one "
                "value in several views, so list it in the unknowns of at least two"
            )
    return names


def _view_groups(view_unknowns, shared) -> list[list[int]]:
    """Views linked by shared unknowns (connected components), in the order of their first view."""
    groups: list[list[int]] = []
    for v, names in enumerate(view_unknowns):
        linked = [
            g for g in groups if any(set(names) & set(view_unknowns[w]) & set(shared) for w in g)
        ]
        merged = sorted({v, *(w for g in linked for w in g)})
        groups = [g for g in groups if g not in linked] + [merged]
    return sorted(groups)


def _merged(views: list[View], group: list[int], where: str) -> View:
    """One view measuring what the views of ``group`` measure, with the union of their unknowns."""
    if len(group) == 1:
        return views[group[0]]
    unknowns = tuple(dict.fromkeys(u for v in group for u in views[v].unknowns))
    measurements = tuple(m for v in group for m in views[v].measurements)
    here = f"{where}: views {', '.join(str(v + 1) for v in group)} (sharing unknowns)"
    _check_limit(len(unknowns), "unknowns", here, "unknowns")
    _check_limit(len(measurements), "measurements", here, "measurements")
    return View(unknowns, measurements)


def _list_of_tables(raw, where, key):
    if not isinstance(raw, list) or not all(isinstance(t, dict) for t in raw):
        raise ScenarioError(f"{where}: [[{key}]] must be an array of tables")
    return raw


_IDENTIFIER = re.compile(r"(?<![A-Za-z0-9_.])[A-Za-z_][A-Za-z0-9_]*")
_MEASUREMENT = re.compile(r"^m([0-9]+)(?:_([0-9]+))?$")


def _point_suffix(text: str, here: str, field_name: str, points: int) -> int:
    """The 1-based point number of a suffix such as the ``2`` of ``x_2``."""
    if text.startswith("0"):
        raise ScenarioError(
            f"{here}, {field_name}: point suffixes are 1-based numbers without leading zeros, "
            f"got _{text}"
        )
    k = int(text)
    if k > points:
        raise TooLargeError(
            f"{here}, {field_name}: _{k} refers to point {k}, more than the limit {points}"
        )
    return k


def check_candidate_points(scenario: "Scenario", d: int) -> None:
    """Refuse a candidate whose point suffixes go beyond the ``d`` points being counted.

    The suffixes are checked here, with the number of points actually used,
    not against the file's ``points`` (which a caller may override).  A
    candidate written with suffixes 1..k (``k`` its number of points) is
    accepted for fewer points (it then has no copies, and the count says so);
    a larger suffix (``x_1/y_3``) names a point that must exist.
    """
    for i, cand in enumerate(scenario.candidates):
        top = max(cand.labels)
        if top > d and top > cand.arity:
            label = f"invariant {i + 1}"
            if cand.name != label:
                label += f" ({cand.name!r})"
            raise ScenarioError(
                f"{scenario.source}: {label}: _{top} refers to point {top}, but the count is for "
                f"{d} point(s)"
            )


def _candidate_names(texts, coord_names, constants, points, here):
    """Classify the names a candidate uses: one-point (``x``, ``m1``) or suffixed (``x_1``, ``m1_2``).

    Returns the sorted point suffixes (empty for a one-point candidate).
    Refuses a mix of the two styles, suffix 0 and suffixes beyond ``points``,
    and hints at the syntax for names such as ``x1``.
    """
    coordinate_set = set(coord_names)
    plain: set[str] = set()
    suffixed: set[str] = set()
    labels: set[int] = set()
    for field_name, text in texts:
        if not isinstance(text, str):
            raise ScenarioError(
                f"{here}, {field_name}: expected an expression in a string, got {text!r}"
            )
        for name in _IDENTIFIER.findall(text):
            if name in constants:
                continue
            if name in coordinate_set:
                plain.add(name)
                continue
            m = _MEASUREMENT.match(name)
            if m and m.group(2) is None:
                plain.add(name)
                continue
            if m:
                suffixed.add(name)
                labels.add(_point_suffix(m.group(2), here, field_name, points))
                continue
            base, sep, tail = name.rpartition("_")
            if sep and base in coordinate_set and tail.isdigit():
                suffixed.add(name)
                labels.add(_point_suffix(tail, here, field_name, points))
                continue
            glued = re.match(r"^([A-Za-z_][A-Za-z_]*?)([0-9]+)$", name)
            if glued and glued.group(1) in coordinate_set:
                raise ScenarioError(
                    f"{here}, {field_name}: undeclared name {name!r}; coordinate "
                    f"{glued.group(1)} of point {glued.group(2)} is written "
                    f"{glued.group(1)}_{glued.group(2)} (1-based point suffix)"
                )
    if plain and suffixed:
        raise ScenarioError(
            f"{here}: mixes one-point names ({', '.join(sorted(plain))}) with point-suffixed "
            f"ones ({', '.join(sorted(suffixed))}); a multi-point candidate writes every "
            "coordinate and measurement with its point suffix (x_1, m1_2)"
        )
    return tuple(sorted(labels))


def _candidate(raw, i, where, coords, coord_names, constants, views, definitions=None) -> Candidate:
    here = f"{where}: invariant {i + 1}"
    _check_keys(raw, _INVARIANT_KEYS, here)
    if "catalog" not in raw or "measured" not in raw:
        raise ScenarioError(f"{here}: needs both 'catalog' and 'measured'")
    definitions = definitions or {}
    measured_raw = raw["measured"]
    if isinstance(measured_raw, str):
        measured_raw = [measured_raw] * len(views)
    elif not (isinstance(measured_raw, list) and len(measured_raw) == len(views)):
        raise ScenarioError(
            f"{here}, measured: expected one expression, or a list of {len(views)} (one per view), "
            f"got {raw['measured']!r}"
        )
    texts = [("catalog", raw["catalog"])] + [
        (f"measured (view {v + 1})", t) for v, t in enumerate(measured_raw)
    ]
    usable, refused = _usable(definitions, set(coords), _CATALOG_CONTEXT)
    # Definitions of numbers act as constants; the others are per point, like coordinates:
    # u, or u_1, u_2 in a multi-point candidate.
    constants = {**constants, **{n: e for n, e in usable.items() if not e.free_symbols}}
    usable = {n: e for n, e in usable.items() if e.free_symbols}
    per_point = [*coord_names, *usable]
    labels = _candidate_names(texts, per_point, constants, LIMITS["points"], here)
    slot_of = {label: s for s, label in enumerate(labels)} if labels else {1: 0}

    def per_point_names(suffix) -> dict:
        out = {}
        for label, s in slot_of.items():
            to_slot = {c: slot_symbol(c, s) for c in coords}
            key = (lambda n, label=label: f"{n}_{label}") if suffix else (lambda n: n)
            out.update({key(c): to_slot[sym] for c, sym in zip(coord_names, coords, strict=True)})
            out.update({key(n): e.xreplace(to_slot) for n, e in usable.items()})
        return out

    catalog = parse_expression(
        raw["catalog"],
        {**constants, **per_point_names(bool(labels))},
        f"{here}, catalog",
        refused=refused,
    )
    numbers, refused_measured = _usable(definitions, set(), _MEASURED_CONTEXT)
    measured = []
    for v, (text, view) in enumerate(zip(measured_raw, views, strict=True)):
        n_meas = range(1, len(view.measurements) + 1)
        if labels:
            mnames = {
                f"m{j}_{label}": measurement_symbol(j, s)
                for label, s in slot_of.items()
                for j in n_meas
            }
        else:
            mnames = {f"m{j}": measurement_symbol(j) for j in n_meas}
        measured.append(
            parse_expression(
                text,
                {**constants, **numbers, **mnames},
                f"{here}, measured (view {v + 1})",
                refused=refused_measured,
            )
        )
    name = raw.get("name", f"invariant {i + 1}")
    if not isinstance(name, str):
        raise ScenarioError(f"{here}: name must be a string")
    arity = max(1, len(labels))
    origin = "preset" if where.startswith("preset:") else "file"
    return Candidate(name, arity, catalog, tuple(measured), labels or (1,), origin)
