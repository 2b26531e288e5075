"""``[definitions]``: named sub-expressions, substituted as parsed trees, with clear refusals."""

import pytest
import sympy

from viewinv.errors import ScenarioError, TooLargeError
from viewinv.symbolic import count_invariants, scenario_from_dict

HEAD = {"coordinates": ["x", "y", "z"], "points": 3}
ROLL = {
    "unknowns": ["r", "t"],
    "measurements": [
        "((1 - t**2)*x - 2*t*y)/((1 + t**2)*(z - r))",
        "(2*t*x + (1 - t**2)*y)/((1 + t**2)*(z - r))",
    ],
}
ROLL_DEFINITIONS = {
    "cos_roll": "(1 - t**2)/(1 + t**2)",
    "sin_roll": "2*t/(1 + t**2)",
    "u": "(cos_roll*x - sin_roll*y)/(z - r)",
    "v": "(sin_roll*x + cos_roll*y)/(z - r)",
}


def load(**fields):
    return scenario_from_dict({**HEAD, **fields}, "d.toml")


def test_definitions_give_the_same_measurements_as_writing_them_out():
    written = load(view=[ROLL])
    defined = load(
        definitions=ROLL_DEFINITIONS, view=[{"unknowns": ["r", "t"], "measurements": ["u", "v"]}]
    )
    for a, b in zip(written.views[0].measurements, defined.views[0].measurements, strict=True):
        assert sympy.cancel(a - b) == 0
    assert count_invariants(defined, 4).count == count_invariants(written, 4).count == 3


def test_an_unknown_in_a_definition_is_each_views_own_copy():
    scenario = load(
        definitions={"q": "x/(z - r)"},
        view=[
            {"unknowns": ["r"], "measurements": ["q", "y/(z - r)"]},
            {"unknowns": ["r"], "measurements": ["q", "y/(z - r)"]},
        ],
    )
    x, z = sympy.symbols("x z")
    r, r1 = sympy.Symbol("r"), sympy.Symbol("r'")
    assert scenario.views[0].measurements[0] == x / (z - r)
    assert scenario.views[1].measurements[0] == x / (z - r1)


def test_definitions_in_candidates_catalog_and_measured():
    scenario = load(
        constants={"k": -1},
        definitions={"ratio": "x/y", "sign": "k", "h": "z - r"},
        view=[{"unknowns": ["r"], "measurements": ["x/h", "y/h"]}],
        invariant=[{"catalog": "sign*ratio", "measured": "sign*m1/m2"}],
    )
    result = count_invariants(scenario, 3)
    assert (result.count, result.lower_bound, result.certified) == (3, 3, True)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        (
            {"definitions": {"a": "b + 1", "b": "x"}},
            "d.toml: definitions.a: definition 'b' comes later in [definitions] (they are read "
            "in order: move it above): 'b'",
        ),
        (
            {"definitions": {"a": "a + x"}},
            "d.toml: definitions.a: a definition cannot use itself (no recursion): 'a'",
        ),
        ({"definitions": {"x": "y"}}, "d.toml: definitions.x: 'x' is also a coordinate"),
        (
            {"constants": {"k": 2}, "definitions": {"k": "y"}},
            "d.toml: definitions.k: 'k' is also a constant",
        ),
        ({"definitions": {"r": "y"}}, "d.toml: definitions.r: 'r' is also an unknown of a view"),
        (
            {"definitions": {"m2": "y"}},
            "d.toml: definitions.m2: 'm2' is reserved: m1, m2, ... name the measurements",
        ),
        (
            {"definitions": {"x_1": "y"}},
            "d.toml: definitions.x_1: 'x_1' is reserved: x_1, x_2, ... name the coordinates",
        ),
        ({"definitions": {"q": "sin(x)"}}, "d.toml: definitions.q: function calls are not allowed"),
        ({"definitions": {"q": "w"}}, "d.toml: definitions.q: undeclared name (declared:"),
        ({"definitions": {"q": 2}}, "d.toml: definitions.q: expected an expression in a string"),
        ({"definitions": ["q"]}, 'd.toml: [definitions] must be a table of name = "expression"'),
        (
            {"definitions": {"q": "x*f"}},
            "d.toml: definitions.q: undeclared name (declared: r, x, y, z): 'f'",
        ),
    ],
)
def test_bad_definitions_name_the_file_the_field_and_the_text(fields, message):
    with pytest.raises(ScenarioError) as info:
        load(view=[{"unknowns": ["r"], "measurements": ["x/(z - r)"]}], **fields)
    assert message in str(info.value)


def test_a_definition_is_refused_where_its_names_mean_nothing():
    views = [
        {"unknowns": ["r", "f"], "measurements": ["f*x/(z - r)", "f*y/(z - r)"]},
        {"unknowns": ["r"], "measurements": ["q", "y/(z - r)"]},
    ]
    with pytest.raises(ScenarioError) as info:
        load(definitions={"q": "f*x/(z - r)"}, view=views)
    assert str(info.value) == (
        "d.toml: view 2, measurements[0]: definition 'q' uses f, not available in view 2 "
        "(its unknowns: r): 'q'"
    )
    one_view = [views[0]]
    with pytest.raises(ScenarioError, match=r"invariant 1, catalog: definition 'q' uses f, r, not"):
        load(
            definitions={"q": "f*x/(z - r)"},
            view=one_view,
            invariant=[{"catalog": "q", "measured": "m1"}],
        )
    with pytest.raises(ScenarioError, match=r"measured \(view 1\): definition 'p' uses x, y, not"):
        load(definitions={"p": "x/y"}, view=one_view, invariant=[{"catalog": "p", "measured": "p"}])


def test_the_expansion_bounds_see_through_definitions():
    # q has degree 64; q**4 is refused although the text 'q**4' is tiny
    with pytest.raises(
        TooLargeError, match=r"definitions\.p: expression may have degree up to 258, more than"
    ):
        load(
            definitions={"q": "(x + y + 1)**64", "p": "q**4 + 1/(x - y)"},
            view=[{"measurements": ["x"]}],
        )


def test_the_tilted_camera_example_is_certified_with_d_invariants():
    from pathlib import Path

    from viewinv.symbolic import load_scenario

    path = Path(__file__).resolve().parents[1] / "examples" / "line-tilted-definitions.toml"
    scenario = load_scenario(path)
    for d in range(1, 6):
        result = count_invariants(scenario, d)
        assert (result.count, result.lower_bound, result.certified) == (d, d, True)
