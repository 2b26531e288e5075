"""Every preset gives its formula for d = 1..8, certified; certificates re-check."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from viewinv.symbolic import PRESETS, count_invariants, get_preset, recheck_rank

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
    st.sampled_from(["line", "free-observer", "three-views-colinear", "fixed-camera"]),
    st.integers(1, 4),
    st.integers(0, 2**32),
)
def test_any_certificate_rechecks_from_its_recorded_point(name, d, seed):
    result = count_invariants(get_preset(name), d, seed=seed, second_method=False)
    assert result.closure.point.seed >= seed  # the recorded seed is the one that was used
    assert recheck_rank(result) == result.closure.rank
    assert result.count == PRESETS[name].expected(d)
