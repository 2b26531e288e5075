"""The preset scenarios: the paper's cases and two from the literature.

Each preset is written in the same scenario format a user would write (and
goes through the same parser), with its known invariants as candidates so
that its count comes out certified, and the formula the count must match.

==============================  =====================  ==========================================
name                            invariants for d pts   source
==============================  =====================  ==========================================
``line``                        d                      the paper, Secs. III.B and IV.C
``free-observer``               0                      observer anywhere in 3-D (Sec. III.C)
``three-views``                 0                      three non-colinear viewpoints (Sec. III.C)
``three-views-colinear``        d                      three colinear viewpoints (Sec. III.C)
``fixed-camera``                2d                     known position and attitude
``fixed-camera-unknown-attitude``  max(2d - 3, 0)      Christian & Crassidis 2021 (paper ref. 10)
==============================  =====================  ==========================================
"""

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import sympy

from viewinv.errors import ScenarioError

from .scenario import Scenario, scenario_from_dict

__all__ = ["PRESETS", "Preset", "cayley_rotation", "get_preset", "preset_names"]

_XYZ = ["x", "y", "z"]
_CLOCKING = {
    "name": "clocking angle tan(theta) (Eqs. 24, 27)",
    "catalog": "-x/y",
    "measured": "-m1/m2",
}


def _camera_at(q: tuple[int, int, int]) -> dict:
    a, b, c = q
    return {
        "unknowns": [],
        "measurements": [f"(x - ({a}))/(z - ({c}))", f"(y - ({b}))/(z - ({c}))"],
    }


def cayley_rotation(a, b, c) -> sympy.Matrix:
    """The rotation :math:`(I - A)^{-1}(I + A)` of the skew matrix of ``(a, b, c)``.

    A rational parametrisation of (almost all of) SO(3); used for an unknown
    attitude so that the measurement model stays rational.
    """
    A = sympy.Matrix([[0, -c, b], [c, 0, -a], [-b, a, 0]])
    eye = sympy.eye(3)
    return ((eye - A).adjugate() * (eye + A)) / (eye - A).det()


def _unknown_attitude_dict() -> dict:
    a, b, c, x, y, z = sympy.symbols("a b c x y z")
    # The determinant cancels in the ratios; keep the polynomial numerators.
    A = sympy.Matrix([[0, -c, b], [c, 0, -a], [-b, a, 0]])
    eye = sympy.eye(3)
    Rp = sympy.expand((eye - A).adjugate() * (eye + A) * sympy.Matrix([x, y, z]))
    return {
        "name": "fixed-camera-unknown-attitude",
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
        "invariant": [
            {
                "name": "squared cosine of the angle between two lines of sight",
                "catalog": "(x_1*x_2 + y_1*y_2 + z_1*z_2)**2"
                "/((x_1**2 + y_1**2 + z_1**2)*(x_2**2 + y_2**2 + z_2**2))",
                "measured": "(m1_1*m1_2 + m2_1*m2_2 + 1)**2"
                "/((m1_1**2 + m2_1**2 + 1)*(m1_2**2 + m2_2**2 + 1))",
            }
        ],
    }


_DICTS: dict[str, Callable[[], dict]] = {
    "line": lambda: {
        "name": "line",
        "description": "calibrated camera of known attitude on a known line (the z axis); "
        "unknown: the position r along it",
        "coordinates": _XYZ,
        "points": 3,
        "view": [{"unknowns": ["r"], "measurements": ["x/(z - r)", "y/(z - r)"]}],
        "invariant": [_CLOCKING],
    },
    "free-observer": lambda: {
        "name": "free-observer",
        "description": "calibrated camera of known attitude anywhere in 3-D; unknowns: its position",
        "coordinates": _XYZ,
        "points": 3,
        "view": [
            {"unknowns": ["a", "b", "c"], "measurements": ["(x - a)/(z - c)", "(y - b)/(z - c)"]}
        ],
    },
    "three-views": lambda: {
        "name": "three-views",
        "description": "three known viewpoints that are not colinear: (0,0,0), (1,0,2), (0,3,1)",
        "coordinates": _XYZ,
        "points": 3,
        "view": [_camera_at((0, 0, 0)), _camera_at((1, 0, 2)), _camera_at((0, 3, 1))],
    },
    "three-views-colinear": lambda: {
        "name": "three-views-colinear",
        "description": "three known viewpoints on the z axis: (0,0,0), (0,0,1), (0,0,3)",
        "coordinates": _XYZ,
        "points": 3,
        "view": [_camera_at((0, 0, 0)), _camera_at((0, 0, 1)), _camera_at((0, 0, 3))],
        "invariant": [_CLOCKING],
    },
    "fixed-camera": lambda: {
        "name": "fixed-camera",
        "description": "calibrated camera of known position and attitude: every measurement is invariant",
        "coordinates": _XYZ,
        "points": 3,
        "view": [{"unknowns": [], "measurements": ["x/z", "y/z"]}],
        "invariant": [
            {"name": "image x", "catalog": "x/z", "measured": "m1"},
            {"name": "image y", "catalog": "y/z", "measured": "m2"},
        ],
    },
    "fixed-camera-unknown-attitude": _unknown_attitude_dict,
}


@dataclass(frozen=True)
class Preset:
    """A named scenario and the number of invariants it must have for ``d`` points."""

    name: str
    formula: str
    expected: Callable[[int], int]
    source: str


PRESETS: dict[str, Preset] = {
    p.name: p
    for p in (
        Preset("line", "d", lambda d: d, "the paper, Eq. 20 and Sec. IV.C"),
        Preset("free-observer", "0", lambda d: 0, "the paper, Sec. III.C"),
        Preset("three-views", "0", lambda d: 0, "the paper, Sec. III.C"),
        Preset("three-views-colinear", "d", lambda d: d, "the paper, Sec. III.C"),
        Preset("fixed-camera", "2d", lambda d: 2 * d, "known position and attitude"),
        Preset(
            "fixed-camera-unknown-attitude",
            "max(2d - 3, 0)",
            lambda d: max(2 * d - 3, 0),
            "Christian & Crassidis 2021 (paper ref. 10)",
        ),
    )
}


def preset_names() -> tuple[str, ...]:
    return tuple(PRESETS)


@cache
def get_preset(name: str) -> Scenario:
    """The preset scenario ``name`` (see :data:`PRESETS`)."""
    if name not in _DICTS:
        raise ScenarioError(f"unknown preset {name!r}; presets: {', '.join(PRESETS)}")
    return scenario_from_dict(_DICTS[name](), f"preset:{name}")
