"""Multi-point candidates (``x_1``, ``m1_2``): parsing, proofs, copies over point tuples, examples."""

import json
from pathlib import Path

import pytest
import sympy

from viewinv.cli import main
from viewinv.errors import ScenarioError
from viewinv.symbolic.count import count_invariants
from viewinv.symbolic.lower import lower_bound
from viewinv.symbolic.model import build_model
from viewinv.symbolic.scenario import load_scenario, scenario_from_dict

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

#: Every scenario file in examples/ and the number of invariants it must have for d points.
EXAMPLE_COUNTS = {
    "line.toml": lambda d: d,
    "line-unknown-focal.toml": lambda d: d,
    "line-unknown-roll.toml": lambda d: d - 1,
    "line-tilted-definitions.toml": lambda d: d,
    "stereo-rig.toml": lambda d: 3 * d - 1,
    "plane-observer.toml": lambda d: 0,
    "ground-beacons.toml": lambda d: 2 * d - 1,
    "fixed-camera-unknown-attitude.toml": lambda d: max(2 * d - 3, 0),
    "line-two-frames-shared-focal.toml": lambda d: 3 * d - 1,
    "plane-rotation.toml": lambda d: 2 * d - 1,
    # No candidates in these files: the search finds the invariants (issue 16).
    "colinear-affine.toml": lambda d: max(d - 2, 0),
    "colinear-projective.toml": lambda d: max(d - 3, 0),
    "coplanar-homography.toml": lambda d: max(2 * d - 8, 0),
    "uncalibrated-camera.toml": lambda d: max(2 * d - 8, 0),
    # Found by relative invariants (symbolic/relative.py).
    "crater-pairs.toml": lambda d: max(5 * d - 8, 0),
}

ROLL_VIEW = {
    "unknowns": ["r", "t"],
    "measurements": [
        "((1 - t**2)*x - 2*t*y)/((1 + t**2)*(z - r))",
        "(2*t*x + (1 - t**2)*y)/((1 + t**2)*(z - r))",
    ],
}


def roll_scenario(catalog, measured, points=3):
    return scenario_from_dict(
        {
            "coordinates": ["x", "y", "z"],
            "points": points,
            "view": [ROLL_VIEW],
            "invariant": [{"name": "cand", "catalog": catalog, "measured": measured}],
        },
        "roll.toml",
    )


def test_every_example_file_has_an_expected_count():
    assert sorted(p.name for p in EXAMPLES.glob("*.toml")) == sorted(EXAMPLE_COUNTS)


@pytest.mark.parametrize("name", sorted(EXAMPLE_COUNTS))
@pytest.mark.parametrize("d", [1, 2, 3, 4, 5])
def test_example_files_are_certified_with_their_formula(name, d):
    scenario = load_scenario(EXAMPLES / name)
    # A file without candidates is certified by what the search finds.
    result = count_invariants(scenario, d, search=not scenario.candidates, second_method=False)
    assert result.count == EXAMPLE_COUNTS[name](d)
    assert result.certified, result.summary()


def test_a_two_point_candidate_is_parsed_into_slots():
    s = roll_scenario(
        "(x_1*y_2 - x_2*y_1)/(x_1*x_2 + y_1*y_2)",
        "(m1_1*m2_2 - m1_2*m2_1)/(m1_1*m1_2 + m2_1*m2_2)",
    )
    (cand,) = s.candidates
    assert cand.arity == 2 and cand.labels == (1, 2)
    assert {str(v) for v in cand.catalog.free_symbols} == {"x#0", "y#0", "x#1", "y#1"}
    assert cand.text()[0] == "(x_1*y_2 - x_2*y_1)/(x_1*x_2 + y_1*y_2)"


def test_suffixes_name_slots_not_fixed_points():
    # x_1 and x_3 make a two-point candidate applied to every pair.
    s = roll_scenario(
        "(x_1*y_3 - x_3*y_1)/(x_1*x_3 + y_1*y_3)", "(m1_1*m2_3 - m1_3*m2_1)/(m1_1*m1_3 + m2_1*m2_3)"
    )
    assert s.candidates[0].arity == 2 and s.candidates[0].labels == (1, 3)
    assert count_invariants(s, 4).certified


@pytest.mark.parametrize(
    ("catalog", "measured", "message"),
    [
        ("x_1 - x", "m1_1", "mixes one-point names (x) with point-suffixed ones (m1_1, x_1)"),
        ("x_1", "m1", "mixes one-point names (m1) with point-suffixed ones (x_1)"),
        ("x_0/y_0", "m1_1", "catalog: point suffixes are 1-based"),
        ("x_01", "m1_1", "catalog: point suffixes are 1-based"),
        ("x1/y1", "m1_1", "undeclared name 'x1'; coordinate x of point 1 is written x_1"),
        ("x_1", "m3_1", "measured (view 1): undeclared name"),
    ],
)
def test_bad_suffixes_are_clear_errors_naming_the_field(catalog, measured, message):
    with pytest.raises(ScenarioError, match=r"roll.toml: invariant 1") as err:
        roll_scenario(catalog, measured)
    assert message in str(err.value)


@pytest.mark.parametrize(("catalog", "measured", "top"), [("x_4", "m1_1", 4), ("x_1", "m1_9", 9)])
def test_a_suffix_beyond_the_points_counted_is_refused_by_the_count(catalog, measured, top):
    s = roll_scenario(catalog, measured)
    with pytest.raises(ScenarioError) as err:
        count_invariants(s, 3)
    assert str(err.value) == (
        f"roll.toml: invariant 1 ('cand'): _{top} refers to point {top}, but the count is for "
        "3 point(s)"
    )


def test_the_number_of_points_counted_overrides_the_file_for_suffixes(tmp_path, capsys):
    # points = 2 in the file, a candidate on points 1 and 3: fine with --points 3.
    path = tmp_path / "roll.toml"
    path.write_text(
        'coordinates = ["x", "y", "z"]\npoints = 2\n[[view]]\nunknowns = ["r", "t"]\n'
        f"measurements = {json.dumps(ROLL_VIEW['measurements'])}\n" + "[[invariant]]\n"
        'catalog = "(x_1*y_3 - x_3*y_1)/(x_1*x_3 + y_1*y_3)"\n'
        'measured = "(m1_1*m2_3 - m1_3*m2_1)/(m1_1*m1_3 + m2_1*m2_3)"\n'
    )
    assert main(["count", str(path), "--points", "3", "--no-search"]) == 0
    assert "invariants    2   certified" in capsys.readouterr().out
    assert main(["count", str(path), "--no-search"]) == 2
    assert capsys.readouterr().err.endswith(
        "roll.toml: invariant 1: _3 refers to point 3, but the count is for 2 point(s)\n"
    )


def test_a_wrong_two_point_candidate_is_rejected_not_counted():
    s = roll_scenario("x_1/y_1 - x_2/y_2", "m1_1/m2_1 - m1_2/m2_2")  # not roll-invariant
    result = count_invariants(s, 3, search=False)
    assert result.lower.rejected == ("cand",) and result.lower_bound == 0
    assert not result.certified


def test_with_fewer_points_than_it_needs_a_candidate_contributes_nothing_and_says_so():
    s = roll_scenario(
        "(x_1*y_2 - x_2*y_1)/(x_1*x_2 + y_1*y_2)",
        "(m1_1*m2_2 - m1_2*m2_1)/(m1_1*m1_2 + m2_1*m2_2)",
    )
    result = count_invariants(s, 1)
    assert result.lower.too_few_points == ("cand",)
    assert "need more points than there are" in result.summary()
    assert result.count == 0 and result.certified


def test_copies_are_kept_greedily_and_stop_at_the_target():
    s = roll_scenario(
        "(x_1*y_2 - x_2*y_1)/(x_1*x_2 + y_1*y_2)",
        "(m1_1*m2_2 - m1_2*m2_1)/(m1_1*m1_2 + m2_1*m2_2)",
    )
    model = build_model(s)
    full = lower_bound(model, 5)  # no target: every tuple is tried
    assert full.value == 4 and full.considered["cand"] == 20
    early = lower_bound(model, 5, target=4)
    assert early.value == 4 and early.considered["cand"] < 20
    assert [c.points for c in early.copies] == [(1, 2), (1, 3), (1, 4), (1, 5)]


def test_a_non_symmetric_candidate_gets_its_other_orderings_too():
    # x_1 + 2*x_2 on (1, 2) and on (2, 1) are independent; on one pair only, rank 1.
    s = scenario_from_dict(
        {
            "coordinates": ["x", "y"],
            "points": 2,
            "view": [{"unknowns": [], "measurements": ["x", "y"]}],
            "invariant": [{"name": "lin", "catalog": "x_1 + 2*x_2", "measured": "m1_1 + 2*m1_2"}],
        },
        "fixed.toml",
    )
    result = lower_bound(build_model(s), 2)
    assert result.value == 2
    assert [c.points for c in result.copies] == [(1, 2), (2, 1)]


def test_one_point_candidates_may_be_written_with_suffix_1():
    s = scenario_from_dict(
        {
            "coordinates": ["x", "y", "z"],
            "view": [{"unknowns": ["r"], "measurements": ["x/(z - r)", "y/(z - r)"]}],
            "invariant": [{"catalog": "-x_1/y_1", "measured": "-m1_1/m2_1"}],
        },
        "line.toml",
    )
    assert s.candidates[0].arity == 1
    assert s.candidates[0].catalog == -sympy.Symbol("x#0") / sympy.Symbol("y#0")
    assert count_invariants(s, 6).certified
