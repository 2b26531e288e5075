"""Scenarios: points, views (unknowns and measurements) and candidate invariants.

A scenario says what one catalog point looks like (its coordinates), what
each view measures of every point and which unknowns (observer or camera
parameters, shared by all points of that view) the measurements depend on.
The invariants of interest are the functions of the catalog that can be
computed from the measurements of every view alone: the field
:math:`K = K_2 \\cap \\bigcap_v K_1^{(v)}` of the paper's Eqs. 11-12 (one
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

    [[view]]
    unknowns = ["r"]
    measurements = ["x/(z - r)", "y/(z - r)"]

    [[invariant]]
    catalog = "x/y"
    measured = "m1/m2"

``measured`` is written in the point's measurements ``m1, m2, ...``; a string
is checked against every view, a list gives one expression per view.
"""

import keyword
import re
import tomllib
from collections.abc import Mapping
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
}

_IDENT = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_TOP_KEYS = {"name", "description", "coordinates", "points", "constants", "view", "invariant"}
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
    instances : str
        Which tuples of points it is applied to: ``"each"`` (every point;
        arity 1) or ``"chain"`` (arity 2: (1,2), then (1,k), (2,k) for k >= 3).
    """

    name: str
    arity: int
    catalog: sympy.Expr
    measured: tuple[sympy.Expr, ...]
    instances: str = "each"

    def point_tuples(self, d: int) -> list[tuple[int, ...]]:
        """The 0-based point tuples the candidate is applied to for ``d`` points."""
        if self.instances == "each":
            return [(i,) for i in range(d)]
        if self.instances == "chain":
            if d < 2:
                return []
            return [(0, 1)] + [t for k in range(2, d) for t in ((0, k), (1, k))]
        raise ValueError(f"unknown instance rule {self.instances!r}")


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

    @property
    def unknowns(self) -> tuple[sympy.Symbol, ...]:
        return tuple(u for v in self.views for u in v.unknowns)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file (TOML).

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
    return scenario_from_dict(data, where, default_name=path.stem)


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


def _prime(symbol_name: str, view_index: int, n_views: int) -> sympy.Symbol:
    return sympy.Symbol(symbol_name + "'" * view_index if n_views > 1 else symbol_name)


def scenario_from_dict(data: Mapping, where: str, *, default_name: str = "scenario") -> Scenario:
    """Validate a parsed TOML document (or an equal dict) into a :class:`Scenario`."""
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
    views = []
    for v, raw in enumerate(raw_views):
        here = f"{where}: view {v + 1}"
        if not isinstance(raw, dict):
            raise ScenarioError(f"{here}: must be a table")
        _check_keys(raw, _VIEW_KEYS, here)
        unknown_names = _identifiers(raw.get("unknowns", []), here, "unknowns", allow_empty=True)
        _check_limit(len(unknown_names), "unknowns", here, "unknowns")
        clash = sorted(set(unknown_names) & (set(coord_names) | set(constants)))
        if clash:
            raise ScenarioError(f"{here}: unknowns {clash} are also coordinates or constants")
        unknowns = tuple(_prime(u, v, len(raw_views)) for u in unknown_names)
        raw_meas = raw.get("measurements")
        if not isinstance(raw_meas, list) or not raw_meas:
            raise ScenarioError(
                f"{here}: measurements must be a non-empty list of expressions, got {raw_meas!r}"
            )
        _check_limit(len(raw_meas), "measurements", here, "measurements")
        names = {**constants, **dict(zip(coord_names, coords, strict=True))}
        names.update(dict(zip(unknown_names, unknowns, strict=True)))
        meas = tuple(
            parse_expression(m, names, f"{here}, measurements[{j}]") for j, m in enumerate(raw_meas)
        )
        for j, m in enumerate(meas):
            if not m.free_symbols:
                raise ScenarioError(
                    f"{here}, measurements[{j}]: {raw_meas[j]!r} is a constant: it depends on "
                    "neither the point's coordinates nor the unknowns"
                )
        views.append(View(unknowns, meas))

    candidates = tuple(
        _candidate(raw, i, where, coords, coord_names, constants, views)
        for i, raw in enumerate(_list_of_tables(data.get("invariant", []), where, "invariant"))
    )
    _check_limit(len(candidates), "invariants", where, "invariants")
    return Scenario(name, coords, tuple(views), candidates, points, where, description)


def _list_of_tables(raw, where, key):
    if not isinstance(raw, list) or not all(isinstance(t, dict) for t in raw):
        raise ScenarioError(f"{where}: [[{key}]] must be an array of tables")
    return raw


def _candidate(raw, i, where, coords, coord_names, constants, views) -> Candidate:
    here = f"{where}: invariant {i + 1}"
    _check_keys(raw, _INVARIANT_KEYS, here)
    if "catalog" not in raw or "measured" not in raw:
        raise ScenarioError(f"{here}: needs both 'catalog' and 'measured'")
    slot0 = {c: slot_symbol(s, 0) for c, s in zip(coord_names, coords, strict=True)}
    catalog = parse_expression(raw["catalog"], {**constants, **slot0}, f"{here}, catalog")
    measured_raw = raw["measured"]
    if isinstance(measured_raw, str):
        measured_raw = [measured_raw] * len(views)
    elif not (isinstance(measured_raw, list) and len(measured_raw) == len(views)):
        raise ScenarioError(
            f"{here}, measured: expected one expression, or a list of {len(views)} (one per view), "
            f"got {raw['measured']!r}"
        )
    measured = []
    for v, (text, view) in enumerate(zip(measured_raw, views, strict=True)):
        mnames = {f"m{j + 1}": measurement_symbol(j + 1) for j in range(len(view.measurements))}
        measured.append(
            parse_expression(text, {**constants, **mnames}, f"{here}, measured (view {v + 1})")
        )
    name = raw.get("name", f"invariant {i + 1}")
    if not isinstance(name, str):
        raise ScenarioError(f"{here}: name must be a string")
    return Candidate(name, 1, catalog, tuple(measured), "each")
