r"""The preset scenarios: the paper's cases and some from the literature, one entry each.

Each preset is one :class:`Preset` in :data:`ENTRIES`: its name, the number
of invariants it must have for ``d`` points (:attr:`Preset.formula`, written
once as text and read by :func:`count_formula`; :meth:`Preset.expected`
evaluates it), where that number comes
from, how its scenario is built (the same table a user writes in a TOML file,
through the same parser) and its known invariants as candidates, so that its
count comes out certified.  The registry :data:`PRESETS` and
:func:`get_preset` are derived from that one tuple, and so are the tests
(every preset's count is checked against its own formula) and
``viewinv count --list``, which prints the table of names, formulas and
descriptions.
"""

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache

import sympy

from viewinv.errors import ScenarioError

from .scenario import Scenario, scenario_from_dict

__all__ = [
    "ENTRIES",
    "PRESETS",
    "Preset",
    "cayley_rotation",
    "count_formula",
    "get_preset",
    "preset_names",
]


@dataclass(frozen=True)
class Preset:
    r"""A named scenario and the number of invariants it must have for ``d`` points.

    Parameters
    ----------
    name : str
        The name ``viewinv count NAME`` takes; also the scenario's name.
    formula : str
        The expected number of invariants for ``d`` points, as text:
        integer combinations of ``d`` and ``max(a, b)`` (``"2d"``,
        ``"max(2d - 3, 0)"``), read by :func:`count_formula`.
        :meth:`expected` evaluates it; the tests compare the engine's
        certified count with it for several ``d``.
    source : str
        Where the formula comes from: an equation or section of the paper, or
        a reference.
    build : callable of no arguments to dict
        The scenario as a table of the scenario-file format (``description``,
        ``coordinates``, ``points``, ``view``), without ``name`` and
        ``invariant``, which come from :attr:`name` and :attr:`candidates`.
    candidates : tuple of dict
        The known invariants, as ``[[invariant]]`` tables (``name``,
        ``catalog``, ``measured``); empty when there are none (a count of 0).
    """

    name: str
    formula: str
    source: str
    build: Callable[[], dict]
    candidates: tuple[dict, ...] = ()

    _count: Callable[[int], int] = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        # Read once; a formula that does not read is an error at import.
        object.__setattr__(self, "_count", count_formula(self.formula))

    def expected(self, d: int) -> int:
        """The number of invariants :attr:`formula` gives for ``d`` points."""
        return self._count(d)

    def table(self) -> dict:
        """The whole scenario table: :attr:`build`'s, with the name and the candidates."""
        data = {"name": self.name, **self.build()}
        if self.candidates:
            data["invariant"] = [dict(c) for c in self.candidates]
        return data


#: Tokens of a count formula: a coefficient (ASCII digits, ``d`` right after
#: it: ``2d``), ``d``, ``max`` or punctuation.
_FORMULA_TOKEN = re.compile(r"([0-9]{1,6})(d?)|(d)|(max)|([-+(),])")
#: Longest formula text and deepest nesting read (a formula is a short label).
_FORMULA_MAX_CHARS = 200
_FORMULA_MAX_DEPTH = 16


def _formula_tokens(text: str) -> list[tuple[str, str, int]]:
    """``(kind, text, position)`` tokens; kinds ``n`` (integer), ``nd`` (times d), ``d``, ``max``, ``p``."""
    tokens, at = [], 0
    while True:
        while at < len(text) and text[at] in " \t":
            at += 1
        if at == len(text):
            return tokens
        m = _FORMULA_TOKEN.match(text, at)
        if m is None:
            raise ScenarioError(f"preset formula {text!r} does not read at character {at}")
        if m.group(1) is not None:
            kind = "nd" if m.group(2) else "n"
            tokens.append((kind, m.group(1), at))
        else:
            kind = {3: "d", 4: "max", 5: "p"}[m.lastindex]
            tokens.append((kind, m.group(m.lastindex), at))
        at = m.end()


def count_formula(text: str) -> Callable[[int], int]:
    r"""Read a count formula such as ``"2d - 3"`` or ``"max(2d - 3, 0)"`` into a function of d.

    The grammar is small on purpose: sums and differences of terms, each an
    integer, ``d``, an integer times ``d`` written together (``2d``), a
    parenthesised formula, or ``max(a, b)``; ASCII digits, spaces between
    tokens.  Nothing is evaluated as Python.

    Examples
    --------
    >>> count_formula("max(2d - 3, 0)")(1), count_formula("max(2d - 3, 0)")(4)
    (0, 5)
    >>> count_formula("3d - 1")(2)
    5
    >>> count_formula("d**2")
    Traceback (most recent call last):
    ...
    viewinv.errors.ScenarioError: preset formula 'd**2' does not read at character 1
    """
    if not isinstance(text, str):
        raise ScenarioError(f"a preset formula must be text, got {text!r}")
    if len(text) > _FORMULA_MAX_CHARS:
        raise ScenarioError(
            f"preset formula has {len(text)} characters, more than the limit {_FORMULA_MAX_CHARS}"
        )
    tokens = _formula_tokens(text)
    pos = 0

    def fail():
        where = tokens[pos][2] if pos < len(tokens) else len(text)
        raise ScenarioError(f"preset formula {text!r} does not read at character {where}")

    def take(kind, value=None) -> bool:
        nonlocal pos
        if pos < len(tokens) and tokens[pos][0] == kind and value in (None, tokens[pos][1]):
            pos += 1
            return True
        return False

    def expect(value):
        if not take("p", value):
            fail()

    def term(depth):
        if depth > _FORMULA_MAX_DEPTH:
            raise ScenarioError(
                f"preset formula {text!r} nests deeper than the limit {_FORMULA_MAX_DEPTH}"
            )
        if take("n") or take("nd"):
            kind, digits, _ = tokens[pos - 1]
            n = int(digits)
            return (lambda d: n * d) if kind == "nd" else (lambda d: n)
        if take("d"):
            return lambda d: d
        if take("max"):
            expect("(")
            a = expr(depth + 1)
            expect(",")
            b = expr(depth + 1)
            expect(")")
            return lambda d: max(a(d), b(d))
        if take("p", "("):
            inner = expr(depth + 1)
            expect(")")
            return inner
        fail()

    def expr(depth):
        parts = [(-1 if take("p", "-") else 1, term(depth))]
        while pos < len(tokens) and tokens[pos][0] == "p" and tokens[pos][1] in "+-":
            sign = 1 if tokens[pos][1] == "+" else -1
            take("p")
            parts.append((sign, term(depth)))
        return lambda d: sum(sign * f(d) for sign, f in parts)

    result = expr(0)
    if pos != len(tokens):
        fail()
    return result


_XYZ = ["x", "y", "z"]

#: The clocking angle about the z axis: the invariant of Eqs. 24 and 27.
_CLOCKING = {
    "name": "clocking angle tan(theta) (Eqs. 24, 27)",
    "catalog": "-x/y",
    "measured": "-m1/m2",
}


def _camera_at(q: tuple[int, int, int]) -> dict:
    """A view from a calibrated camera of known attitude at the known position ``q`` (Eq. 21)."""
    a, b, c = q
    return {
        "unknowns": [],
        "measurements": [f"(x - ({a}))/(z - ({c}))", f"(y - ({b}))/(z - ({c}))"],
    }


def cayley_rotation(a, b, c) -> sympy.Matrix:
    r"""The rotation :math:`(I - A)^{-1}(I + A)` of the skew matrix of ``(a, b, c)``.

    A rational parametrisation of (almost all of) SO(3); used for an unknown
    attitude so that the measurement model stays rational.
    """
    A = sympy.Matrix([[0, -c, b], [c, 0, -a], [-b, a, 0]])
    eye = sympy.eye(3)
    return ((eye - A).adjugate() * (eye + A)) / (eye - A).det()


def _line() -> dict:
    return {
        "description": "calibrated camera of known attitude on a known line (the z axis); "
        "unknown: the position r along it",
        "coordinates": _XYZ,
        "points": 3,
        "view": [{"unknowns": ["r"], "measurements": ["x/(z - r)", "y/(z - r)"]}],
    }


def _free_observer() -> dict:
    return {
        "description": "calibrated camera of known attitude anywhere in 3-D; unknowns: its position",
        "coordinates": _XYZ,
        "points": 3,
        "view": [
            {"unknowns": ["a", "b", "c"], "measurements": ["(x - a)/(z - c)", "(y - b)/(z - c)"]}
        ],
    }


def _three_views() -> dict:
    return {
        "description": "three known viewpoints that are not colinear: (0,0,0), (1,0,2), (0,3,1)",
        "coordinates": _XYZ,
        "points": 3,
        "view": [_camera_at((0, 0, 0)), _camera_at((1, 0, 2)), _camera_at((0, 3, 1))],
    }


def _three_views_colinear() -> dict:
    return {
        "description": "three known viewpoints on the z axis: (0,0,0), (0,0,1), (0,0,3)",
        "coordinates": _XYZ,
        "points": 3,
        "view": [_camera_at((0, 0, 0)), _camera_at((0, 0, 1)), _camera_at((0, 0, 3))],
    }


def _two_views() -> dict:
    return {
        "description": "two known viewpoints off the axes: (0,0,0) and (1,1,1), always colinear",
        "coordinates": _XYZ,
        "points": 3,
        "view": [_camera_at((0, 0, 0)), _camera_at((1, 1, 1))],
    }


def _fixed_camera() -> dict:
    return {
        "description": "calibrated camera of known position and attitude: every measurement is invariant",
        "coordinates": _XYZ,
        "points": 3,
        "view": [{"unknowns": [], "measurements": ["x/z", "y/z"]}],
    }


def _fixed_camera_unknown_attitude() -> dict:
    a, b, c, x, y, z = sympy.symbols("a b c x y z")
    # The determinant cancels in the ratios; keep the polynomial numerators.
    A = sympy.Matrix([[0, -c, b], [c, 0, -a], [-b, a, 0]])
    eye = sympy.eye(3)
    Rp = sympy.expand((eye - A).adjugate() * (eye + A) * sympy.Matrix([x, y, z]))
    return {
        "description": "calibrated camera at a known position (the origin), unknown attitude "
        "(Cayley parameters a, b, c); invariants: the angles between lines of sight",
        "coordinates": _XYZ,
        "points": 3,
        "view": [
            {
                "unknowns": ["a", "b", "c"],
                "measurements": [f"({Rp[0]})/({Rp[2]})", f"({Rp[1]})/({Rp[2]})"],
            }
        ],
    }


#: Every preset, in the order ``viewinv count --list`` shows them.
ENTRIES: tuple[Preset, ...] = (
    Preset(
        "line",
        "d",
        "the paper, Eq. 20 and Sec. IV.C",
        _line,
        (_CLOCKING,),
    ),
    Preset("free-observer", "0", "the paper, Sec. III.C", _free_observer),
    Preset("three-views", "0", "the paper, Sec. III.C", _three_views),
    Preset(
        "three-views-colinear",
        "d",
        "the paper, Sec. III.C",
        _three_views_colinear,
        (_CLOCKING,),
    ),
    Preset(
        # Two viewpoints always lie on a line, so Sec. III.C's converse applies:
        # the derivations of Eq. 21 for q and q' differ by the constant field
        # (q' - q) . grad, and with it span 2 directions per point, closed
        # under brackets; 3d - 2d = d invariants, the clocking angle about the
        # line through q = 0 and q' = (1, 1, 1), which the normal
        # (p - q) x (q' - q) = (y - z, z - x, x - y) of the plane through the
        # line and the point gives from either view.
        "two-views",
        "d",
        "the paper, Sec. III.C (Eq. 21): two viewpoints are colinear",
        _two_views,
        (
            {
                "name": "clocking angle about the line through the viewpoints",
                "catalog": "(y - z)/(z - x)",
                "measured": "(m2 - 1)/(1 - m1)",
            },
        ),
    ),
    Preset(
        "fixed-camera",
        "2d",
        "known position and attitude",
        _fixed_camera,
        (
            {"name": "image x", "catalog": "x/z", "measured": "m1"},
            {"name": "image y", "catalog": "y/z", "measured": "m2"},
        ),
    ),
    Preset(
        "fixed-camera-unknown-attitude",
        "max(2d - 3, 0)",
        "Christian & Crassidis 2021 (paper ref. 10)",
        _fixed_camera_unknown_attitude,
        (
            {
                "name": "squared cosine of the angle between two lines of sight",
                "catalog": "(x_1*x_2 + y_1*y_2 + z_1*z_2)**2"
                "/((x_1**2 + y_1**2 + z_1**2)*(x_2**2 + y_2**2 + z_2**2))",
                "measured": "(m1_1*m1_2 + m2_1*m2_2 + 1)**2"
                "/((m1_1**2 + m2_1**2 + 1)*(m1_2**2 + m2_2**2 + 1))",
            },
        ),
    ),
)


def _registry(entries: tuple[Preset, ...]) -> dict[str, Preset]:
    """The entries by name; a repeated name is an error, not a silent overwrite."""
    registry: dict[str, Preset] = {}
    for entry in entries:
        if entry.name in registry:
            raise ScenarioError(f"preset name {entry.name!r} is used twice")
        registry[entry.name] = entry
    return registry


#: The presets by name, from :data:`ENTRIES`.
PRESETS: dict[str, Preset] = _registry(ENTRIES)


def preset_names() -> tuple[str, ...]:
    """The names of the presets, in the order of :data:`ENTRIES`."""
    return tuple(PRESETS)


@cache
def get_preset(name: str) -> Scenario:
    """The preset scenario ``name`` (see :data:`PRESETS`), parsed like a scenario file.

    Examples
    --------
    >>> get_preset("line").candidates[0].name
    'clocking angle tan(theta) (Eqs. 24, 27)'
    >>> get_preset("lines")
    Traceback (most recent call last):
    ...
    viewinv.errors.ScenarioError: unknown preset 'lines'; presets: line, free-observer, ...
    """
    if name not in PRESETS:
        raise ScenarioError(f"unknown preset {name!r}; presets: {', '.join(PRESETS)}")
    return scenario_from_dict(PRESETS[name].table(), f"preset:{name}")
