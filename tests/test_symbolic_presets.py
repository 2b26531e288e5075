"""Every preset gives its formula for d = 1..8, certified; certificates re-check."""

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from viewinv.errors import ScenarioError
from viewinv.symbolic import PRESETS, count_invariants, get_preset, preset_names, recheck_rank
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.presets import ENTRIES, _registry, count_formula

CASES = [(name, d) for name in PRESETS for d in range(1, 9)]


@pytest.mark.parametrize(("name", "d"), CASES)
def test_preset_count_matches_its_formula_and_is_certified(name, d):
    result = count_invariants(get_preset(name), d)
    assert result.count == PRESETS[name].expected(d)
    assert result.certified
    assert result.upper_bound == result.count
    if result.lower_bound is not None:
        assert result.lower_bound <= result.upper_bound
        assert result.lower_bound == result.count or result.upper_bound == 0
    # The second method is an upper bound too: never below the certified count.
    assert result.jacobian.value >= result.count
    assert result.closure.first_order_rank <= result.closure.rank <= result.n_variables


@pytest.mark.parametrize(("name", "d"), [(name, d) for name in PRESETS for d in (1, 2, 3)])
def test_certificate_rank_rechecks_from_recorded_point(name, d):
    result = count_invariants(get_preset(name), d)
    assert recheck_rank(result) == result.closure.rank


def test_line_closure_needs_exactly_the_bracket_of_eq_18():
    result = count_invariants(get_preset("line"), 5)
    assert result.closure.brackets_needed == ("[D, d/dr]",)
    assert result.closure.rank == 2 * 5 + 1  # Eq. 19
    assert result.n_variables == 3 * 5 + 1  # trdeg(L/C), Eq. 10


def test_line_generator_is_eq_17():
    import sympy

    x, y, z, r = sympy.symbols("x y z r")
    result = count_invariants(get_preset("line"), 1)
    D = next(t.derivation for t in result.model.generators if t.name == "D")
    assert dict(D.coefficients) == {x: x, y: y, z: z - r}


def test_jacobian_method_can_be_weaker_and_is_reported_separately():
    # Free observer: both methods give 0 here; the JSON keeps them apart.
    result = count_invariants(get_preset("free-observer"), 3)
    data = result.to_json()
    assert data["count"] == 0 and data["jacobian_bound"] == 0
    assert data["method"] == "lie-closure"
    assert data["lower_bound"] is None and data["certified"] is True


@settings(max_examples=20, deadline=None)
@given(
    st.sampled_from(list(PRESETS)),
    st.integers(1, 4),
    st.integers(0, 2**32),
)
def test_any_certificate_rechecks_from_its_recorded_point(name, d, seed):
    result = count_invariants(get_preset(name), d, seed=seed, second_method=False)
    assert result.closure.point.seed >= seed  # the recorded seed is the one that was used
    assert recheck_rank(result) == result.closure.rank
    assert result.count == PRESETS[name].expected(d)


def test_the_registry_is_the_list_of_entries_by_name():
    assert tuple(PRESETS) == preset_names() == tuple(p.name for p in ENTRIES)
    assert all(PRESETS[p.name] is p for p in ENTRIES)
    with pytest.raises(ScenarioError, match="preset name 'line' is used twice"):
        _registry((PRESETS["line"], PRESETS["line"]))
    with pytest.raises(ScenarioError, match="unknown preset 'nope'; presets: line, "):
        get_preset("nope")


@pytest.mark.parametrize("name", list(PRESETS))
def test_each_entry_builds_its_scenario_with_its_candidates(name):
    preset, scenario = PRESETS[name], get_preset(name)
    assert scenario.name == name and scenario.source == f"preset:{name}"
    assert [c.name for c in scenario.candidates] == [c["name"] for c in preset.candidates]
    assert preset.source and preset.formula and scenario.description
    # A preset with invariants certifies its count from its own candidates, no search needed.
    for d in (1, 2, 3, 4):
        result = count_invariants(get_preset(name), d, search=False, second_method=False)
        assert result.certified and result.count == preset.expected(d)
        assert bool(preset.candidates) == (result.lower_bound is not None)


@pytest.mark.parametrize("d", [1, 2, 3, 5, 8])
def test_two_views_have_d_invariants_the_clocking_angle_about_their_line(d):
    # Sec. III.C: two viewpoints always lie on a line, so the count is the line's d.
    result = count_invariants(get_preset("two-views"), d)
    assert (result.count, result.lower_bound, result.certified) == (d, d, True)
    assert result.closure.rank == 2 * d and result.n_variables == 3 * d
    # The search alone finds a one-point invariant of degree 1 seen the same from both views.
    found = find_invariants(get_preset("two-views"), d)
    assert found.certified and len(found.invariants) == 1
    (row,) = found.rows()
    assert row["points"] == [1] and row["degree"] == 1


@pytest.mark.parametrize(
    ("text", "values"),
    [
        ("0", [0, 0, 0]),
        ("d", [1, 2, 3]),
        ("2d", [2, 4, 6]),
        ("3d - 1", [2, 5, 8]),
        ("max(2d - 3, 0)", [0, 1, 3]),
        ("-d + (2d + 1)", [2, 3, 4]),
    ],
)
def test_count_formula_reads_the_preset_grammar(text, values):
    assert [count_formula(text)(d) for d in (1, 2, 3)] == values


@pytest.mark.parametrize(
    ("text", "at"),
    [
        ("", 0),
        ("2x", 1),
        ("d**2", 1),
        ("max(d)", 5),
        ("d +", 3),
        ("(d", 2),
        ("d d", 2),
        ("d #", 2),
        ("2 d", 2),  # a coefficient is written against its d
        ("\u0663d", 0),  # digits are ASCII
        ("\uff13d", 0),
        ("__import__", 0),
    ],
)
def test_count_formula_refuses_what_is_outside_the_grammar(text, at):
    with pytest.raises(ScenarioError) as info:
        count_formula(text)
    assert str(info.value) == f"preset formula {text!r} does not read at character {at}"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (None, "a preset formula must be text, got None"),
        (b"d", "a preset formula must be text, got b'd'"),
        ("9" * 4301 + "d", "preset formula has 4302 characters, more than the limit 200"),
        ("(" * 40 + "d" + ")" * 40, "nests deeper than the limit 16"),
    ],
)
def test_count_formula_refuses_other_input_with_a_scenario_error(text, message):
    with pytest.raises(ScenarioError, match=re.escape(message)):
        count_formula(text)
