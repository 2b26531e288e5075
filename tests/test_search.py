"""``viewinv invariants`` and the search: every printed invariant re-checked by an independent route."""

import dataclasses
import json
import random
from fractions import Fraction
from pathlib import Path

import flint
import numpy as np
import pytest
import sympy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_candidates import EXAMPLE_COUNTS

from viewinv.cli import main
from viewinv.errors import ViewinvError
from viewinv.symbolic.count import count_invariants
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.presets import PRESETS, get_preset
from viewinv.symbolic.scenario import (
    load_scenario,
    measurement_symbol,
    scenario_from_dict,
    slot_symbol,
)

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def fraction_value(expr, values):
    """``expr`` evaluated in fractions.Fraction by walking its tree (no sympy arithmetic)."""
    if expr.is_Symbol:
        return values[expr]
    if expr.is_Rational:
        return Fraction(int(expr.p), int(expr.q))
    if expr.is_Add:
        return sum((fraction_value(a, values) for a in expr.args), Fraction(0))
    if expr.is_Mul:
        out = Fraction(1)
        for a in expr.args:
            out *= fraction_value(a, values)
        return out
    if expr.is_Pow and expr.exp.is_Integer:
        return fraction_value(expr.base, values) ** int(expr.exp)
    raise AssertionError(f"not a rational expression: {expr}")


def check_exactly_with_fractions(scenario, cand, rng, trials=3):
    """Random rational points and unknowns: measured form of every view = catalog form."""
    coords = scenario.coordinates
    for _ in range(trials):
        point = {
            slot_symbol(c, s): Fraction(rng.randint(-40, 40), rng.randint(1, 9))
            for s in range(cand.arity)
            for c in coords
        }
        try:
            expected = fraction_value(cand.catalog, point)
        except ZeroDivisionError:
            continue
        for view, measured in zip(scenario.views, cand.measured, strict=True):
            unknowns = {u: Fraction(rng.randint(-40, 40), rng.randint(1, 9)) for u in view.unknowns}
            try:
                m = {}
                for s in range(cand.arity):
                    at = {c: point[slot_symbol(c, s)] for c in coords} | unknowns
                    for j, h in enumerate(view.measurements):
                        m[measurement_symbol(j + 1, s)] = fraction_value(h, at)
                got = fraction_value(measured, m)
            except ZeroDivisionError:
                continue
            assert got == expected, (cand.name, measured, cand.catalog)


def numeric_jacobian_rank(scenario, found, rng):
    """Rank of the copies' gradients at a random float point (numpy, floating point)."""
    d = found.points
    coords = scenario.coordinates
    variables = [sympy.Symbol(f"{c.name}_{i}") for i in range(d) for c in coords]
    by_name = {c.name: c for c in found.invariants}
    rows = []
    values = {v: rng.uniform(-3, 3) for v in variables}
    for copy in found.count.lower.copies:
        cand = by_name[copy.candidate]
        sub = {
            slot_symbol(c, s): sympy.Symbol(f"{c.name}_{i - 1}")
            for s, i in enumerate(copy.points)
            for c in coords
        }
        g = cand.catalog.xreplace(sub)
        rows.append([float(sympy.diff(g, v).evalf(subs=values)) for v in variables])
    return np.linalg.matrix_rank(np.array(rows)) if rows else 0


PRESET_POINTS = [(name, d) for name in PRESETS for d in range(1, 7)]


@pytest.mark.parametrize(("name", "d"), PRESET_POINTS)
def test_every_preset_gets_as_many_proven_independent_invariants_as_its_count(name, d):
    scenario = get_preset(name)
    found = find_invariants(scenario, d, generate=False)  # generation: tests/test_generation.py
    assert found.count.upper_bound == PRESETS[name].expected(d)
    assert found.certified
    if found.count.upper_bound:
        assert found.count.lower.value == found.count.upper_bound
        rng = random.Random(d)
        for cand in found.invariants:
            check_exactly_with_fractions(scenario, cand, rng)
        assert numeric_jacobian_rank(scenario, found, rng) == found.count.upper_bound


def test_line_gives_the_clocking_angle():
    (row,) = find_invariants(get_preset("line"), 4).rows()
    assert (row["catalog"], row["measured"], row["points"], row["degree"]) == (
        "x_1/y_1",
        ["m1_1/m2_1"],
        [1],
        1,
    )


def test_three_colinear_views_give_the_clocking_angle_about_their_line():
    (row,) = find_invariants(get_preset("three-views-colinear"), 3).rows()
    assert row["catalog"] == "x_1/y_1" and row["measured"] == ["m1_1/m2_1"] * 3


def test_unknown_attitude_gives_an_angle_between_lines_of_sight():
    # The transcendence basis; the triangle product added to generate comes after it.
    row, added = find_invariants(get_preset("fixed-camera-unknown-attitude"), 4).rows()
    assert row["points"] == [1, 2] and row["degree"] == 4
    assert row["catalog"].startswith("(x_1*x_2 + y_1*y_2 + z_1*z_2)**2/")
    assert added["points"] == [1, 2, 3] and added["degree"] == 6


@pytest.mark.parametrize(
    ("name", "d"),
    [(name, d) for d in [1, 2, 3, 4, 5] for name in sorted(EXAMPLE_COUNTS)],
)
def test_every_example_is_certified_with_its_candidates_removed(name, d):
    scenario = dataclasses.replace(load_scenario(EXAMPLES / name), candidates=())
    result = count_invariants(scenario, d)
    assert result.count == EXAMPLE_COUNTS[name](d)
    assert result.certified, result.summary()
    rng = random.Random(d)
    for cand in () if result.search is None else result.search.invariants:
        check_exactly_with_fractions(scenario, cand, rng)


@pytest.mark.parametrize("name", list(PRESETS))
def test_every_preset_candidate_holds_exactly_in_fractions(name):
    scenario = get_preset(name)
    rng = random.Random(0)
    for cand in scenario.candidates:
        check_exactly_with_fractions(scenario, cand, rng, trials=5)


def test_invariants_json_has_the_documented_keys(capsys):
    assert main(["invariants", "line", "-d", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) >= {
        "scenario",
        "points",
        "count",
        "certified",
        "generates",
        "invariants",
        "method",
        "seconds",
    }
    assert data["generates"] is True and data["certified"] is True and data["count"] == 3
    assert data["invariants"] == [
        {
            "name": "I1",
            "points": [1],
            "catalog": "x_1/y_1",
            "measured": ["m1_1/m2_1"],
            "degree": 1,
            "proof": ["substitution"],
        }
    ]


def test_invariants_plain_output_is_a_table(capsys):
    assert main(["invariants", "examples/ground-beacons.toml", "-d", "3"]) == 0
    out = capsys.readouterr().out
    assert "count         5   certified" in out
    assert "I1    1       1       y_1" in out and "x_1 - x_2" in out
    assert "copies        I2 on (1,2) (1,3)" in out


def test_a_search_that_cannot_reach_the_bound_says_so(capsys):
    # The roll invariant needs two points; with one point per invariant it is not found.
    code = main(
        [
            "invariants",
            "examples/line-unknown-roll.toml",
            "-d",
            "3",
            "--max-points-per-invariant",
            "1",
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    assert "count         2   NOT certified" in out
    assert "limit         the search reached 0 of 2" in out


PROJECTIVE = [
    "colinear-affine.toml",
    "colinear-projective.toml",
    "coplanar-homography.toml",
    "uncalibrated-camera.toml",
]


@pytest.mark.parametrize("name", PROJECTIVE)
def test_projective_examples_are_found_from_nothing_at_six_points(name):
    scenario = load_scenario(EXAMPLES / name)
    assert not scenario.candidates
    found = find_invariants(scenario, 6)
    assert found.certified and found.count.upper_bound == EXAMPLE_COUNTS[name](6)
    rng = random.Random(6)
    for cand in found.invariants:
        check_exactly_with_fractions(scenario, cand, rng)


def test_the_five_point_invariant_of_a_homography_is_a_ratio_of_brackets():
    (row,) = find_invariants(load_scenario(EXAMPLES / "coplanar-homography.toml"), 5).rows()
    assert row["points"] == [1, 2, 3, 4, 5] and row["degree"] == 4
    bracket = "(m1_1*m2_2 - m1_1*m2_4 - m1_2*m2_1 + m1_2*m2_4 + m1_4*m2_1 - m1_4*m2_2)"
    assert row["measured"][0].startswith(bracket)


def test_the_search_budget_and_the_size_limit_are_named_when_they_stop_it(capsys):
    camera = str(EXAMPLES / "uncalibrated-camera.toml")
    # A budget that no step fits in (the search's caches can make a whole warm search take
    # less than a millisecond of CPU).
    assert main(["invariants", camera, "-d", "5", "--search-seconds", "1e-9"]) == 0
    out = capsys.readouterr().out
    assert "count         2   NOT certified" in out
    assert "stopped by the time budget --search-seconds 1e-09 ran out" in out
    assert main(["count", camera, "-d", "5", "--max-unknowns", "10", "--json"]) == 0
    search = json.loads(capsys.readouterr().out)["search"]
    assert not search["reached"] and "more than --max-unknowns 10" in search["limit"]
    assert search["reach"]["points"] == 5 and search["reach"]["unknowns"] <= 10
    assert search["reach"]["methods"] == ["wedge", "relative", "normalization"]
    assert "a degeneracy locus needs more than --max-unknowns 10 unknowns" in search["limit"]


@pytest.mark.parametrize(
    "option", ["--max-degree", "--max-points-per-invariant", "--points/-d", "--max-unknowns"]
)
@pytest.mark.parametrize("command", ["invariants", "count"])
def test_bad_search_options_are_one_line_errors(capsys, command, option):
    with pytest.raises(SystemExit) as exit_:
        main([command, "line", option.split("/")[0], "0"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err == (
        f"viewinv {command}: error: argument {option}: must be a positive integer, got '0'\n"
    )


# Random rational models: a projective camera whose matrix has random integer entries, some of
# which are unknowns.  Whatever the search finds must be proven and can never exceed the bound.
ENTRY = st.integers(-3, 3)


@st.composite
def random_camera(draw):
    entries = [draw(ENTRY) for _ in range(12)]
    unknown = draw(st.lists(st.integers(0, 11), min_size=0, max_size=8, unique=True))
    cells = [f"u{k}" if k in unknown else f"({v})" for k, v in enumerate(entries)]
    rows = [
        f"{cells[4 * r]}*x + {cells[4 * r + 1]}*y + {cells[4 * r + 2]}*z + {cells[4 * r + 3]}"
        for r in range(3)
    ]
    return {
        "coordinates": ["x", "y", "z"],
        "view": [
            {
                "unknowns": [f"u{k}" for k in sorted(unknown)],
                "measurements": [f"({rows[0]})/({rows[2]})", f"({rows[1]})/({rows[2]})"],
            }
        ],
    }


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_camera(), st.integers(1, 5))
def test_on_random_rational_models_the_search_is_proven_and_never_exceeds_the_bound(model, d):
    # d up to 5 reaches the normalization (k >= 3 points per invariant, one view).
    try:
        scenario = scenario_from_dict(model, "random.toml")
        result = count_invariants(
            scenario, d, max_degree=2, max_unknowns=1200, search_seconds=5, second_method=False
        )
    except Exception as exc:  # refused models are fine: they must be ViewinvErrors
        from viewinv.errors import ViewinvError

        assert isinstance(exc, ViewinvError | ZeroDivisionError), exc
        return
    found = 0 if result.lower is None else result.lower.value
    assert found <= result.upper_bound
    if result.search is not None:
        rng = random.Random(0)
        for cand in result.search.invariants:
            check_exactly_with_fractions(scenario, cand, rng)
        assert result.search.reached == (found >= result.upper_bound)


# Random projective models: a fixed random integer camera P, then an unknown homography H of
# its image (8 unknowns, h33 = 1).  They take the new paths every time: the closure on jets (more
# than 4 unknowns), the search's normalization with weight classes (H contains the scalings of
# each image coordinate) for five-point invariants.  With P of rank 3 the invariants are the
# projective invariants of the images, max(2d - 8, 0), and they must be found and certified.
# (A P of lower rank images a line or a point: the random cameras above cover such models.)
@st.composite
def random_projective_model(draw):
    P = [[draw(ENTRY) for _ in range(4)] for _ in range(3)]
    a = [f"(({r[0]})*x + ({r[1]})*y + ({r[2]})*z + ({r[3]}))" for r in P]
    den = f"(h31*{a[0]} + h32*{a[1]} + {a[2]})"
    model = {
        "coordinates": ["x", "y", "z"],
        "view": [
            {
                "unknowns": ["h11", "h12", "h13", "h21", "h22", "h23", "h31", "h32"],
                "measurements": [
                    f"(h11*{a[0]} + h12*{a[1]} + h13*{a[2]})/{den}",
                    f"(h21*{a[0]} + h22*{a[1]} + h23*{a[2]})/{den}",
                ],
            }
        ],
    }
    return model, P


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    random_projective_model().filter(lambda model: flint.fmpz_mat(model[1]).rank() == 3),
    st.integers(5, 6),
)
def test_random_projective_models_jets_and_k_point_proposers_meet_the_bound(model, d):
    data, _ = model
    try:
        scenario = scenario_from_dict(data, "projective.toml")
        result = count_invariants(scenario, d, second_method=False)
    except ViewinvError:  # e.g. a measurement that is constant for this P
        return
    assert result.method == "lie-closure-jets"
    found = 0 if result.lower is None else result.lower.value
    assert found <= result.upper_bound
    rng = random.Random(0)
    for cand in result.search.invariants if result.search else ():
        check_exactly_with_fractions(scenario, cand, rng)
    assert result.upper_bound == 2 * d - 8 and result.certified
    assert {"relative", "normalization"} & set(result.search.reach()["methods"])  # k >= 5 points


# Regressions from an independent review: inputs of the documented shape that once ended in a
# traceback or in misleading text.
LINE_VIEW = {"unknowns": ["r"], "measurements": ["x/(z - r)", "y/(z - r)"]}


def line_scenario(**extra):
    data = {"coordinates": ["x", "y", "z"], "points": 3, "view": [LINE_VIEW], **extra}
    return scenario_from_dict(data, "review.toml")


def test_views_with_different_numbers_of_measurements_are_searched():
    first = {"unknowns": ["r"], "measurements": ["x/(z - r)", "y/(z - r)", "x*y/(z - r)**2"]}
    scenario = scenario_from_dict(
        {"coordinates": ["x", "y", "z"], "view": [first, LINE_VIEW]}, "two.toml"
    )
    for views in (scenario.views, scenario.views[::-1]):
        result = count_invariants(dataclasses.replace(scenario, views=views), 3)
        assert result.count == 3 and result.certified


@pytest.mark.parametrize("command", ["invariants", "count"])
def test_a_negative_seed_is_fine(capsys, command):
    assert main([command, "line", "-d", "2", "--seed", "-500", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["certified"] is True


@pytest.mark.parametrize("command", ["invariants", "count"])
def test_a_seed_that_is_not_an_integer_is_a_one_line_error(capsys, command):
    with pytest.raises(SystemExit) as exit_:
        main([command, "line", "--seed", "1.5"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err == f"viewinv {command}: error: argument --seed: must be an integer, got '1.5'\n"


@pytest.mark.parametrize(
    ("catalog", "measured"),
    [
        ("x/y", "m1/(m3 - m1 - m2)"),  # zero on the model: m3 = m1 + m2
        ("x/y + 1/((x + y)**2 - x**2 - 2*x*y - y**2)", "m1/m2"),  # zero once expanded
    ],
)
def test_a_candidate_with_an_identically_zero_denominator_is_rejected(catalog, measured):
    view = {"unknowns": ["r"], "measurements": ["x/(z - r)", "y/(z - r)", "(x + y)/(z - r)"]}
    scenario = scenario_from_dict(
        {
            "coordinates": ["x", "y", "z"],
            "view": [view],
            "invariant": [{"catalog": catalog, "measured": measured}],
        },
        "review.toml",
    )
    result = count_invariants(scenario, 3, search=False)
    assert result.lower.rejected == ("invariant 1",) and result.lower_bound == 0


def test_repeated_candidate_names_and_reserved_names_are_refused():
    same = {"name": "same", "catalog": "x/y", "measured": "m1/m2"}
    with pytest.raises(ViewinvError, match="names must differ"):
        line_scenario(invariant=[same, same])
    for field in ("coordinates", "constants"):
        data = {"coordinates": ["x", "y", "z"], "view": [LINE_VIEW]}
        if field == "coordinates":
            data["coordinates"] = ["x", "x_1", "z"]
        else:
            data["constants"] = {"m1": 2}
        with pytest.raises(ViewinvError, match="is reserved"):
            scenario_from_dict(data, "reserved.toml")


def test_search_names_skip_the_file_candidates_names():
    scenario = line_scenario(
        invariant=[{"name": "I1", "catalog": "x/z", "measured": "m1/m2 * 0 + m1"}]
    )
    result = count_invariants(scenario, 2)
    assert [c.name for c in result.search.invariants] == ["I2"]
    assert result.certified


def test_a_number_valued_definition_is_a_constant_in_a_multi_point_candidate():
    scenario = scenario_from_dict(
        {
            "coordinates": ["x", "y", "z"],
            "definitions": {"k": "2", "u": "x/y"},
            "view": [LINE_VIEW],
            "invariant": [{"catalog": "k*u_2", "measured": "k*m1_2/m2_2"}],
        },
        "defs.toml",
    )
    assert scenario.candidates[0].arity == 1
    assert count_invariants(scenario, 3, search=False).certified
