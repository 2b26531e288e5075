"""Four crater conics: generation certified by a tower, the fourth conic resolved linearly.

The whole pipeline with ``--further-seconds 60`` (about 20 s): the basis
holds pairs only, its cube roots on triples are added, the further step's
triple invariants are proven, the square root of a product with them that the
set misses is added with its class, and the tower closes on the diagonal
section with 12 relations of degrees 6, 1, 1, 1, 2, 2, 1, 1, 1, 1, 1, 1
against the 24 chains.  Re-checked here: the certificate by ``check_tower``
again, the fourth conic's relations at a rational point in sympy from the
set's catalog forms, every added invariant's proof, and the witnesses' classes.
"""

import random

import pytest
from test_tower import _section_point

from viewinv.symbolic.generation import copy_expressions, generator_symbol, tower_offers
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.lower import Copy, prove_invariance
from viewinv.symbolic.model import unexpanded_model
from viewinv.symbolic.scenario import load_scenario
from viewinv.symbolic.tower import check_tower

CRATERS = "examples/crater-pairs.toml"


@pytest.fixture(scope="module")
def crater4():
    return find_invariants(load_scenario(CRATERS), 4, further_seconds=60)


def test_four_craters_generate_by_a_tower(crater4):
    g = crater4.generation
    assert crater4.certified and crater4.count.upper_bound == 12
    assert g.generates is True and g.method == "tower" and g.basis_generates is False
    tower = g.tower
    assert [r.degree for r in tower.relations] == [6, 1, 1, 1, 2, 2, 1, 1, 1, 1, 1, 1]
    assert tower.degree_bound == 24 == len(tower.equivalences)
    model = unexpanded_model(load_scenario(CRATERS))
    assert check_tower(tower, model, 4)
    # the basis (12 pairs) is kept and marked; every member of the tower is a copy of the set
    assert len(g.basis) == 12 and all(k in g.copies for k in g.basis)
    assert {s for s, _ in tower.generators} == {generator_symbol(k) for k in g.copies}


def test_four_craters_added_invariants_are_proven_and_the_roots_witnessed(crater4):
    g = crater4.generation
    model = unexpanded_model(load_scenario(CRATERS))
    for cand in g.added:
        assert all(p.holds for p in prove_invariance(cand, model)), cand.name
    powers = sorted({w.power for w in g.witnesses if hasattr(w, "power")})
    assert powers == [2, 3]  # the cube roots on triples, and the square root through I3
    assert any(getattr(w, "power", 0) == 2 and w.points == (1, 2, 3) for w in g.witnesses)


def test_the_fourth_conic_relations_hold_at_a_rational_point(crater4):
    g = crater4.generation
    tower = g.tower
    at = _section_point(tower, random.Random(3))
    coords = unexpanded_model(load_scenario(CRATERS)).coordinates
    expression = copy_expressions((*crater4.invariants, *g.added), coords)
    values = {generator_symbol(k): expression(k).xreplace(at) for k in g.copies}
    values.update({a.symbol: a.value.xreplace(values) for a in tower.auxiliaries})
    values.update(at)
    fourth = [r for r in tower.relations if str(r.coordinate).endswith("_4")]
    assert len(fourth) == 5
    for rel in fourth:
        assert rel.polynomial.xreplace(values) == 0
        assert rel.coefficients[1].xreplace(values) != 0


def test_tower_offers_are_the_first_points_and_each_later_point_with_them(crater4):
    invariants = (*crater4.invariants, *crater4.generation.added)
    offers = tower_offers(invariants, 5, ())
    assert Copy("I1", (4, 1)) in offers and Copy("I1", (1, 5)) in offers
    assert Copy("I1", (2, 1)) not in offers and Copy("I1", (4, 5)) not in offers
    assert all(len(set(k.points) - {1, 2, 3}) == 1 for k in offers)
    assert len(offers) == len(set(offers))
    assert tower_offers(invariants, 5, offers) == ()


def test_the_set_without_the_further_invariants_is_tried_too(crater4):
    """No witness shows I3 and I4 needed: the tower is tried on the set without them as well."""
    g = crater4.generation
    assert {c.name for c in g.added} >= {"I3", "I4"}
    assert not any(getattr(w, "invariant", None) in ("I3", "I4") for w in g.witnesses)
    reason = g.reason
    assert "I3, I4 joined with no witness of need" in reason
    assert "on the set without them the tower certificate does not certify" in reason
    assert "point 3's coordinates are not resolved within a degree of 24" in reason
    assert reason.endswith("that they are needed is not shown)")
