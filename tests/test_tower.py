"""The tower certificate (symbolic/tower.py), re-checked by other routes.

The crater pairs at d = 3 with the further invariant I5: the tower's relations
at rational points of the section in plain sympy (the set's catalog forms
substituted, the auxiliaries as their Laurent monomials), every chain
equivalence keeping every member of the set at rational points, tampered
certificates refused, and the set without I5 refused with its reason.
"""

import dataclasses
import random

import pytest
import sympy
from test_generation_crater import trace_candidate

from viewinv.symbolic.generation import (
    copy_expressions,
    decide_generation,
    generator_symbol,
    tower_offers,
)
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.model import unexpanded_model
from viewinv.symbolic.scenario import load_scenario
from viewinv.symbolic.tower import TowerRelation, check_tower, diagonal_sections, find_tower

CRATERS = "examples/crater-pairs.toml"


@pytest.fixture(scope="module")
def crater3_with_i5():
    found3 = find_invariants(load_scenario(CRATERS), 3, further_seconds=0)
    model, cand = trace_candidate()
    g = decide_generation(
        model,
        3,
        found3.count.upper_bound,
        True,
        found3.invariants,
        found3.generation.basis,
        square_roots=False,
        further=(cand,),
    )
    return model, g, (*found3.invariants, *g.added)


def _find(model, invariants, d, target, copies, offered=()):
    """``find_tower`` on copies of ``invariants`` (their catalog forms as the members)."""
    expression = copy_expressions(invariants, model.coordinates)
    return find_tower(model, d, target, copies, expression, generator_symbol, offered=offered)


def _section_point(tower, rng):
    z = {s: sympy.Rational(rng.randint(2, 10**4), rng.randint(1, 97)) for s in tower.free}
    return {**{s: sympy.Integer(v) for s, v in tower.fixed}, **z}


def test_three_craters_generate_by_a_tower_of_degree_24(crater3_with_i5):
    model, g, _ = crater3_with_i5
    tower = g.tower
    assert g.generates is True and g.method == "tower"
    assert [r.degree for r in tower.relations] == [6, 1, 1, 1, 2, 2, 1]
    assert tower.degree_bound == 24 == len(tower.equivalences)
    assert check_tower(tower, model, 3)
    assert "I5" in {k.candidate for k in g.copies}
    json = g.to_json()["tower"]
    assert json["degree_bound"] == 24 and len(json["equivalences"]) == 24


def test_tower_relations_hold_at_rational_points_in_sympy(crater3_with_i5):
    _, g, _ = crater3_with_i5
    tower = g.tower
    rng = random.Random(5)
    leading = set()
    for _ in range(3):
        at = _section_point(tower, rng)
        values = {s: e.xreplace(at) for s, e in tower.generators}
        values.update({a.symbol: a.value.xreplace(values) for a in tower.auxiliaries})
        values.update(at)
        for rel in tower.relations:
            assert rel.polynomial.xreplace(values) == 0
            if rel.coefficients[-1].xreplace(values) != 0:
                leading.add(rel.coordinate)
    # a leading coefficient may vanish at a special point (A_2 = C_2), not at all three
    assert leading == set(tower.free)


def test_tower_equivalences_keep_every_member_at_rational_points(crater3_with_i5):
    _, g, _ = crater3_with_i5
    tower = g.tower
    rng = random.Random(7)
    at = _section_point(tower, rng)
    images = set()
    for eq in tower.equivalences:
        moved = {**at, **{z: e.xreplace(at) for z, e in eq.image}}
        images.add(tuple(moved[z] for z in tower.free))
        for _, e in tower.generators:
            assert e.xreplace(moved) == e.xreplace(at)
    assert len(images) == 24


def test_tampered_towers_are_refused(crater3_with_i5):
    model, g, _ = crater3_with_i5
    tower = g.tower
    rel = tower.relations[2]
    wrong = TowerRelation(rel.coordinate, (rel.coefficients[0] + 1, *rel.coefficients[1:]))
    relations = (*tower.relations[:2], wrong, *tower.relations[3:])
    assert not check_tower(dataclasses.replace(tower, relations=relations), model, 3)
    assert not check_tower(
        dataclasses.replace(tower, equivalences=tower.equivalences[:-1]), model, 3
    )
    a = tower.auxiliaries[0]
    bumped = dataclasses.replace(a, constant=a.constant * 2)
    auxiliaries = (bumped, *tower.auxiliaries[1:])
    assert not check_tower(dataclasses.replace(tower, auxiliaries=auxiliaries), model, 3)
    # a plain Python integer as the constant: checked (refused here), not raised
    other = next(x for x in tower.auxiliaries if x.constant != 7)
    plain = dataclasses.replace(other, constant=7)
    swapped = tuple(plain if x is other else x for x in tower.auxiliaries)
    assert check_tower(dataclasses.replace(tower, auxiliaries=swapped), model, 3) is False
    lower = TowerRelation(rel.coordinate, rel.coefficients[:-1])
    relations = (*tower.relations[:2], lower, *tower.relations[3:])
    assert not check_tower(dataclasses.replace(tower, relations=relations), model, 3)
    # a coordinate with the section's name but another symbol (assumptions): refused, not raised
    first = tower.relations[0]
    renamed = TowerRelation(sympy.Symbol(first.coordinate.name, positive=True), first.coefficients)
    relations = (renamed, *tower.relations[1:])
    assert check_tower(dataclasses.replace(tower, relations=relations), model, 3) is False


def test_the_set_without_i5_has_no_tower(crater3_with_i5):
    model, g, invariants = crater3_with_i5
    copies = [k for k in g.copies if k.candidate != "I5"]
    tower, why = _find(model, invariants, 3, 7, copies)
    assert tower is None and "point 3" in why and "24" in why


def test_diagonal_sections_of_the_crater_pairs():
    model = unexpanded_model(load_scenario(CRATERS))
    sections = list(diagonal_sections(model, 3, 7))
    assert len(sections) == 4
    for _, fixed, free in sections:
        assert {str(s) for s in free} == {"A_2", "C_2", "A_3", "B_3", "C_3", "D_3", "E_3"}
        assert {str(s): v for s, v in fixed.items() if str(s)[0] in "BDE"} == {
            "B_1": 0,
            "D_1": 0,
            "E_1": 0,
            "B_2": 0,
            "D_2": 0,
            "E_2": 0,
        }
    assert list(diagonal_sections(model, 3, 8)) == []


def test_forged_towers_are_refused(crater3_with_i5):
    """Forgeries a second reader built: each accepted before the checks named here existed."""
    from viewinv.symbolic.tower import Auxiliary

    model, g, _ = crater3_with_i5
    tower = g.tower
    free = list(tower.free)
    # auxiliaries that are the coordinates themselves (a constant that is not a rational number)
    forged_aux = tuple(Auxiliary(sympy.Symbol(f"H{k}"), z, ()) for k, z in enumerate(free))
    forged_rel = tuple(
        TowerRelation(z, (-a.symbol, sympy.Integer(1)))
        for z, a in zip(free, forged_aux, strict=True)
    )
    forged = dataclasses.replace(
        tower, auxiliaries=forged_aux, relations=forged_rel, equivalences=tower.equivalences[:1]
    )
    assert not check_tower(forged, model, 3)
    assert not check_tower(dataclasses.replace(forged, generators=()), model, 3)
    # the identity 24 times: its pairs reordered, or its images written in other forms
    identity = tower.equivalences[0]
    reordered = [
        dataclasses.replace(identity, image=tuple(identity.image[k:] + identity.image[:k]))
        for k in range(7)
    ]
    padded = dataclasses.replace(tower, equivalences=tuple(reordered * 4)[:24])
    assert not check_tower(padded, model, 3)
    rewritten = [
        dataclasses.replace(
            identity, image=tuple((z, (z**2 + k * z) / (z + k)) for z, _ in identity.image)
        )
        for k in range(1, 25)
    ]
    assert not check_tower(dataclasses.replace(tower, equivalences=tuple(rewritten)), model, 3)
    # generators that are the free coordinates themselves
    trivial = dataclasses.replace(
        tower,
        generators=tuple((z, z) for z in free),
        auxiliaries=(),
        relations=tuple(TowerRelation(z, (-z, sympy.Integer(1))) for z in free),
    )
    assert not check_tower(trivial, model, 3)
    # a fixed value that is not an integer, and an exponent that is not one
    half = tuple((s, sympy.Rational(-1, 2) if str(s) == "A_1" else v) for s, v in tower.fixed)
    assert not check_tower(dataclasses.replace(tower, fixed=half), model, 3)
    a = tower.auxiliaries[0]
    halved = dataclasses.replace(a, exponents=((a.exponents[0][0], sympy.Rational(1, 2)),))
    bad = dataclasses.replace(tower, auxiliaries=(halved, *tower.auxiliaries[1:]))
    assert not check_tower(bad, model, 3)


@pytest.fixture(scope="module")
def crater4_tower(crater3_with_i5):
    """Four conics: the d = 3 set, and copies of its invariants on tuples with point 4 offered."""
    model, g, invariants = crater3_with_i5
    offered = tower_offers(invariants, 4, g.copies)
    assert offered and all(4 in k.points for k in offered)
    tower, why = _find(model, invariants, 4, 12, g.copies, offered)
    return model, g, tower, why


def test_a_fourth_conic_is_resolved_linearly_over_the_first_three(crater4_tower):
    _, g, tower, why = crater4_tower
    assert tower is not None, why
    assert [r.degree for r in tower.relations] == [6, 1, 1, 1, 2, 2, 1, 1, 1, 1, 1, 1]
    assert tower.degree_bound == 24 == len(tower.equivalences)
    # the set's own copies, then only the offered copies the auxiliaries use
    members = [g_ for g_, _ in tower.generators]
    assert members[: len(g.copies)] == [generator_symbol(k) for k in g.copies]
    used = {s for a in tower.auxiliaries for s, _ in a.exponents}
    assert set(members[len(g.copies) :]) <= used
    point4 = [r for r in tower.relations if str(r.coordinate).endswith("_4")]
    assert len(point4) == 5
    # each coefficient of point 4 uses no coordinate of point 4 (Cramer's rule, not a chain)
    for r in point4:
        assert not any(str(s).endswith("_4") for c in r.coefficients for s in c.free_symbols)


def test_the_fourth_conic_relations_hold_at_a_rational_point_in_sympy(crater4_tower):
    _, _, tower, _ = crater4_tower
    at = _section_point(tower, random.Random(11))
    values = {s: e.xreplace(at) for s, e in tower.generators}
    values.update({a.symbol: a.value.xreplace(values) for a in tower.auxiliaries})
    values.update(at)
    for rel in tower.relations[7:]:
        assert rel.polynomial.xreplace(values) == 0
        assert rel.coefficients[-1].xreplace(values) != 0


def test_a_tampered_fourth_conic_relation_is_refused(crater4_tower):
    model, _, tower, _ = crater4_tower
    assert check_tower(tower, model, 4)
    k = len(tower.relations) - 1
    rel = tower.relations[k]
    wrong = TowerRelation(rel.coordinate, (rel.coefficients[0] + 1, rel.coefficients[1]))
    assert not check_tower(
        dataclasses.replace(tower, relations=(*tower.relations[:k], wrong)), model, 4
    )


def test_without_copies_on_the_fourth_conic_it_is_not_resolved(crater3_with_i5):
    model, g, invariants = crater3_with_i5
    tower, why = _find(model, invariants, 4, 12, g.copies)
    assert tower is None and "point 4" in why
