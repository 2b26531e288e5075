"""The Lie closure on jets (symbolic/jets.py, symbolic/series.py) and the choice of method and prime."""

import json
import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_search import check_exactly_with_fractions, random_camera

from viewinv.cli import main
from viewinv.errors import ViewinvError
from viewinv.symbolic import get_preset, load_scenario, scenario_from_dict
from viewinv.symbolic.count import JET_METHOD, METHOD, count_invariants, recheck_rank
from viewinv.symbolic.presets import PRESETS
from viewinv.symbolic.primes import JET_PRIMES, PRIMES, choose_prime
from viewinv.symbolic.series import SeriesRing

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
BENCHMARKS = ROOT / "benchmarks"
P = JET_PRIMES[0]


# -- the series ring ------------------------------------------------------------------
@pytest.mark.parametrize("prime", [P, PRIMES[0]])
def test_a_series_times_its_inverse_is_one(prime):
    ring = SeriesRing(2, 4, prime)
    rng = random.Random(1)
    a = ring.zeros(3)
    for b in range(3):
        for k in range(ring.size):
            a[b, k] = rng.randrange(1, prime)
    one = ring.mul(a, ring.inverse(a))
    assert [int(v) for v in one[:, 0]] == [1, 1, 1]
    assert not one[:, 1:].any()


def test_the_series_of_one_over_one_minus_x_has_every_coefficient_one():
    ring = SeriesRing(1, 6, P)
    x = ring.variable(0, [0])
    inv = ring.inverse(ring.sub(ring.constant([1]), x))
    assert [int(v) for v in inv[0]] == [1] * 7
    # d/dx 1/(1 - x) = 1/(1 - x)^2: coefficients 1, 2, 3, ... up to the truncation
    assert [int(v) for v in ring.derivative(inv, 0)[0]][:6] == [1, 2, 3, 4, 5, 6]


def test_inverting_a_series_whose_constant_term_is_a_multiple_of_the_prime_is_refused():
    from viewinv.symbolic.rank import EvaluationError

    ring = SeriesRing(1, 2, P)
    with pytest.raises(EvaluationError, match="vanishes"):
        ring.inverse(ring.variable(0, [P]))


# -- the same rank as the expanded closure --------------------------------------------
def _both(scenario, d):
    sym = count_invariants(scenario, d, method=METHOD, search=False, second_method=False)
    jet = count_invariants(scenario, d, method=JET_METHOD, search=False, second_method=False)
    return sym, jet


@pytest.mark.parametrize("name", sorted(PRESETS))
@pytest.mark.parametrize("d", [1, 2, 4])
def test_on_every_preset_the_jets_give_the_rank_of_the_expanded_closure(name, d):
    sym, jet = _both(get_preset(name), d)
    assert jet.method == JET_METHOD and sym.method == METHOD
    assert jet.closure.rank == sym.closure.rank
    assert jet.closure.first_order_rank == sym.closure.first_order_rank
    assert jet.certified == sym.certified


#: Examples whose expanded kernel does not finish in minutes (counted on jets only).
TOO_LARGE_TO_EXPAND = ("crater-pairs.toml",)


@pytest.mark.parametrize(
    "name",
    sorted(p.name for p in EXAMPLES.glob("*.toml") if p.name not in TOO_LARGE_TO_EXPAND),
)
@pytest.mark.parametrize("d", [1, 3])
def test_on_every_example_the_jets_give_the_rank_of_the_expanded_closure(name, d):
    scenario = load_scenario(EXAMPLES / name)
    try:
        sym, jet = _both(scenario, d)
    except ViewinvError as exc:  # redundant measurements (a stereo rig, two frames): not on jets
        assert "redundant" in str(exc)
        assert name in ("stereo-rig.toml", "line-two-frames-shared-focal.toml")
        return
    assert (jet.closure.rank, jet.lower_bound) == (sym.closure.rank, sym.lower_bound)


def test_the_jets_first_order_cross_check_equals_the_expanded_one():
    scenario = get_preset("fixed-camera-unknown-attitude")
    sym = count_invariants(scenario, 3, method=METHOD, search=False)
    jet = count_invariants(scenario, 3, method=JET_METHOD, search=False)
    assert jet.jacobian.value == sym.jacobian.value == 3


def test_a_jet_count_has_no_expanded_templates_to_recheck():
    result = count_invariants(get_preset("line"), 2, method=JET_METHOD, search=False)
    with pytest.raises(ViewinvError, match="no expanded templates"):
        recheck_rank(result)
    assert result.to_json()["closure"]["basis"][0]["derivation"] is None
    assert result.to_json()["closure"]["series_order"] == result.closure.order


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_camera(), st.integers(1, 3))
def test_on_random_rational_models_the_jets_bound_equals_the_expanded_one_and_holds(model, d):
    try:
        scenario = scenario_from_dict(model, "random.toml")
        sym = count_invariants(scenario, d, method=METHOD, max_degree=2, second_method=False)
        jet = count_invariants(scenario, d, method=JET_METHOD, max_degree=2, second_method=False)
    except Exception as exc:  # refused models are fine: they must be ViewinvErrors
        assert isinstance(exc, ViewinvError | ZeroDivisionError), exc
        return
    assert jet.upper_bound == sym.upper_bound
    found = 0 if jet.lower is None else jet.lower.value
    assert found <= jet.upper_bound
    if jet.search is not None:
        rng = random.Random(0)
        for cand in jet.search.invariants:
            check_exactly_with_fractions(scenario, cand, rng)


# -- chosen by size -------------------------------------------------------------------
@pytest.mark.parametrize(("d", "count"), [(1, 0), (2, 2), (3, 7)])
def test_coplanar_conics_through_a_homography_are_counted_on_jets(d, count):
    scenario = load_scenario(EXAMPLES / "crater-pairs.toml")
    result = count_invariants(scenario, d, search=False)
    assert result.method == JET_METHOD
    assert result.method_note == "view 1 has 8 unknowns, more than 4"
    assert result.upper_bound == count == max(5 * d - 8, 0)
    assert result.jacobian.value == count  # the first-order cross-check, from degree-0 jets


@pytest.mark.parametrize("d", [1, 2, 3, 4])
def test_the_small_dense_model_moves_to_jets_when_its_brackets_grow(d):
    result = count_invariants(load_scenario(BENCHMARKS / "dense-small.toml"), d, search=False)
    assert result.count == 0 and result.certified
    if d >= 2:
        assert result.method == JET_METHOD and "terms, more than" in result.method_note


def test_presets_stay_on_the_expanded_closure():
    for name in PRESETS:
        assert count_invariants(get_preset(name), 2, search=False).method == METHOD


def test_the_method_is_in_the_json_and_the_plain_output(capsys):
    assert main(["count", str(EXAMPLES / "crater-pairs.toml"), "-d", "1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["method"] == JET_METHOD and data["closure"]["prime"] == P
    assert main(["count", str(EXAMPLES / "crater-pairs.toml"), "-d", "1", "--no-search"]) == 0
    out = capsys.readouterr().out
    assert (
        "method        lie-closure-jets (view 1 has 8 unknowns, more than 4): templates as "
        "Taylor series at the point, truncated at degree 1; exact ranks mod p = 3037000493 at "
        "the point drawn from seed 0"
    ) in out


# -- the certificate prime ------------------------------------------------------------
MERSENNE = 2**61 - 1


def prime_scenario():
    den = f"{MERSENNE}*z - r"
    return scenario_from_dict(
        {
            "coordinates": ["x", "y", "z"],
            "view": [{"unknowns": ["r"], "measurements": [f"x/({den})", f"y/({den})"]}],
            "invariant": [{"catalog": "x/y", "measured": "m1/m2"}],
        },
        "prime.toml",
    )


def test_a_coefficient_divisible_by_the_prime_moves_the_count_to_another_prime():
    result = count_invariants(prime_scenario(), 3)
    assert result.count == 3 and result.certified
    assert result.closure.point.prime == PRIMES[1]
    assert result.prime_note == (
        f"modulo {PRIMES[1]}, not 2**61 - 1: the model's coefficient {MERSENNE} is divisible by "
        "2**61 - 1"
    )


def test_the_prime_and_its_reason_are_printed(capsys, tmp_path):
    path = tmp_path / "prime.toml"
    den = f"{MERSENNE}*z - r"
    path.write_text(
        'coordinates = ["x", "y", "z"]\n[[view]]\nunknowns = ["r"]\n'
        f'measurements = ["x/({den})", "y/({den})"]\n'
    )
    assert main(["count", str(path), "-d", "3", "--no-search"]) == 0
    out = capsys.readouterr().out
    assert f"exact ranks mod p = {PRIMES[1]} (modulo {PRIMES[1]}, not 2**61 - 1" in out
    assert "upper bound   3 " in out


def test_when_every_recorded_prime_meets_the_model_it_says_so():
    scenario = scenario_from_dict(
        {
            "coordinates": ["x"],
            "view": [{"measurements": [f"{PRIMES[0] * PRIMES[1] * PRIMES[2]}*x"]}],
        },
        "all.toml",
    )
    with pytest.raises(ViewinvError, match="every recorded prime divides a coefficient"):
        choose_prime(scenario, PRIMES)
