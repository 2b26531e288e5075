"""The normalization proposer (symbolic/normalize.py): cross-sections, batched solves, forms."""

import time
from pathlib import Path

import flint
import numpy as np
import pytest

from viewinv.symbolic.lower import prove_invariance
from viewinv.symbolic.model import build_model
from viewinv.symbolic.normalize import (
    NORMALIZE_PRIMES,
    _solve_batch,
    choose_section,
    degree_schedule,
    monomial_count,
    normalized_forms,
    tuple_bound,
)
from viewinv.symbolic.scenario import load_scenario
from viewinv.symbolic.search import normalized_candidates

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
P = NORMALIZE_PRIMES[0]


def model_of(name):
    return build_model(load_scenario(EXAMPLES / name))


def test_batched_solves_agree_with_flint():
    rng = np.random.default_rng(3)
    a = rng.integers(0, P, size=(40, 3, 3), dtype=np.int64)
    a[0] = 0  # a singular system is flagged, not solved
    b = rng.integers(0, P, size=(40, 3), dtype=np.int64)
    x, ok = _solve_batch(a, b, P)
    assert not ok[0]
    for i in np.flatnonzero(ok):
        m = flint.nmod_mat(3, 3, a[i].ravel().tolist(), P)
        want = m.solve(flint.nmod_mat(3, 1, b[i].tolist(), P))
        assert [int(want[r, 0]) for r in range(3)] == x[i].tolist()


def test_monomial_counts_match_the_enumeration():
    from viewinv.symbolic.modular import monomial_exponents

    for k, M, e, t in [(1, 2, 3, 3), (3, 1, 2, 4), (5, 2, 2, 4), (2, 5, 1, 2)]:
        assert monomial_count(k, M, e, t) == len(monomial_exponents(k, M, e, t))


def test_the_degree_schedule_grows_and_stops_at_the_unknowns_limit():
    pairs = degree_schedule(5, 2, 10**6, 4000)
    sizes = [monomial_count(5, 2, *et) for et in pairs]
    assert sizes == sorted(sizes) and (2, 4) in pairs
    assert 2 * sizes[-1] > 4000  # the first bound too large ends the list
    assert all(e <= t <= 5 * e for e, t in pairs)


@pytest.mark.parametrize(
    ("name", "bounds"),
    [
        ("colinear-affine.toml", [0, 0, 1]),
        ("colinear-projective.toml", [0, 0, 0, 1]),
        ("coplanar-homography.toml", [0, 0, 0, 0, 2]),
    ],
)
def test_tuples_whose_measurements_the_unknowns_move_have_no_invariants(name, bounds):
    model = model_of(name)
    assert [tuple_bound(model, k) for k in range(1, len(bounds) + 1)] == bounds


def test_the_projective_frame_gives_the_classical_cross_ratio():
    model = model_of("colinear-projective.toml")
    section, why = choose_section(model, 4)
    assert why == ""
    # Points 1, 2, 3 sent to infinity, 0 and 1: the fourth point's coordinate is a cross-ratio.
    assert section.targets[:3] == ((1, 0), (0, 1), (1, 1)) and section.normalized == ((3, 0),)
    forms, limit, last, _ = normalized_forms(
        model, section, max_degree=4, max_unknowns=4000, deadline=time.process_time() + 60
    )
    assert limit == "" and last == (1, 2)
    (cand,) = normalized_candidates(model, 4, forms)
    assert all(p.holds for p in prove_invariance(cand, model))
    assert cand.text()[0] == "(x_1 - x_3)*(x_2 - x_4)/((x_1 - x_4)*(x_2 - x_3))"


def test_an_affine_model_falls_back_to_an_affine_frame():
    # a x + b has no denominator to send a point to infinity: 0 and 1 instead.
    section, _ = choose_section(model_of("colinear-affine.toml"), 3)
    assert section.targets[:2] == ((0, 1), (1, 1))


def test_the_limits_stop_the_widening_and_are_named():
    model = model_of("coplanar-homography.toml")
    section, _ = choose_section(model, 5)
    forms, limit, _, biggest = normalized_forms(
        model, section, max_degree=10, max_unknowns=600, deadline=time.process_time() + 60
    )
    assert forms == [] and biggest <= 600
    assert "more than --max-unknowns 600" in limit
    forms, limit, _, _ = normalized_forms(
        model, section, max_degree=10, max_unknowns=4000, deadline=time.process_time() - 1
    )
    assert forms == [] and limit == "the time budget --search-seconds ran out"
