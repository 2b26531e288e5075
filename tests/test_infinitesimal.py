"""Infinitesimal invariance proofs (symbolic/infinitesimal.py), re-checked by other routes.

The group structure's identity at rational points with plain sympy; its fields against the
derivatives at the identity; a tampered structure refused; the proof's answer against the
substitution proof (symbolic/lower.py) on invariants and on non-invariants; a view of the
catalog's shape whose unknowns are not a group gets no structure, and its proofs substitute.
"""

import dataclasses
import random

import pytest
import sympy

from viewinv.symbolic.flintfield import flint_context, to_flint
from viewinv.symbolic.infinitesimal import (
    check_structure,
    group_structure,
    infinitesimal_proof,
)
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.lower import _proofs, proof_methods, prove_invariance
from viewinv.symbolic.model import unexpanded_model
from viewinv.symbolic.scenario import (
    Candidate,
    load_scenario,
    measurement_symbol,
    scenario_from_dict,
    slot_symbol,
)

CRATERS = "examples/crater-pairs.toml"


@pytest.fixture(scope="module")
def crater():
    scenario = load_scenario(CRATERS)
    model = unexpanded_model(scenario)
    view = scenario.views[0]
    return model, view, group_structure(view, model.coordinates)


def test_crater_homography_has_a_group_structure_rechecked_at_rational_points(crater):
    """d h/du = X(h) A(u) at rational points (sympy, exact), and X = d h/du at the identity."""
    model, view, s = crater
    assert s is not None and check_structure(s, view)
    coords, unknowns = model.coordinates, view.unknowns
    h = [view.measurements[s.order.index(c)] for c in range(len(coords))]
    at_identity = dict(s.identity)
    for c, e in enumerate(h):
        assert sympy.cancel(e.xreplace(at_identity) - coords[c]) == 0
        for g, u in enumerate(unknowns):
            assert sympy.cancel(sympy.diff(e, u).xreplace(at_identity) - s.fields[c][g]) == 0
    rng = random.Random(5)
    for _ in range(3):
        point = {c: sympy.Rational(rng.randint(-7, 7), rng.randint(1, 5)) for c in coords}
        u = {a: sympy.Rational(rng.randint(-7, 7), rng.randint(1, 5)) for a in unknowns}
        moved = {c: e.xreplace({**point, **u}) for c, e in zip(coords, h, strict=True)}
        for c, e in enumerate(h):
            for k, a in enumerate(unknowns):
                lhs = sympy.diff(e, a).xreplace({**point, **u})
                rhs = sum(
                    s.fields[c][g].xreplace(moved) * s.coefficients[g][k].xreplace(u)
                    for g in range(len(unknowns))
                )
                assert lhs == rhs


def test_a_tampered_structure_is_refused(crater):
    _, view, s = crater
    rows = [list(r) for r in s.coefficients]
    rows[0][0] = rows[0][0] + 1
    bad = dataclasses.replace(s, coefficients=tuple(map(tuple, rows)))
    assert not check_structure(bad, view)
    fields = [list(r) for r in s.fields]
    fields[0][0] = fields[0][0] * 2
    assert not check_structure(dataclasses.replace(s, fields=tuple(map(tuple, fields))), view)


def _catalog_candidate(expr, coords, arity, name="T"):
    """A candidate whose measured form is ``expr`` with each coordinate its measurement."""
    slots = {sympy.Symbol(f"{c}_{s + 1}"): slot_symbol(c, s) for s in range(arity) for c in coords}
    catalog = expr.xreplace(slots)
    to_meas = {
        slot_symbol(c, s): measurement_symbol(j + 1, s)
        for s in range(arity)
        for j, c in enumerate(coords)
    }
    return Candidate(name, arity, catalog, (catalog.xreplace(to_meas),))


def test_infinitesimal_and_substitution_proofs_agree_on_crater_pairs(crater):
    """The pair's invariants (found by the search) prove both ways; non-invariants prove neither."""
    model, view, _ = crater
    found = find_invariants(load_scenario(CRATERS), 2, generate=False)
    assert found.invariants
    for cand in found.invariants:
        assert infinitesimal_proof(cand, view, 0, model.coordinates) is True
        assert _proofs.__wrapped__(cand, (view,), model.coordinates)[0].holds
        assert proof_methods(cand, model) == ("infinitesimal",)
    coords = model.coordinates
    a1, b1, c1 = (sympy.Symbol(f"{n}_1") for n in "ABC")
    a2 = sympy.Symbol("A_2")
    for expr, arity in ((a1 * c1 - b1**2 / 4, 1), (a1 / a2, 2)):
        cand = _catalog_candidate(expr, coords, arity)
        assert infinitesimal_proof(cand, view, 0, coords) is False
        (proof,) = prove_invariance(cand, model)
        assert not proof.holds and proof.method == "substitution"


def test_a_measured_form_that_is_not_the_catalog_form_is_not_proven(crater):
    """On a view of the catalog's shape the only measured form is the catalog form itself."""
    model, view, _ = crater
    found = find_invariants(load_scenario(CRATERS), 2, generate=False)
    cand = found.invariants[0]
    wrong = dataclasses.replace(cand, measured=(cand.measured[0] + 1,))
    assert infinitesimal_proof(wrong, view, 0, model.coordinates) is False


def _scenario(measurements, unknowns):
    return scenario_from_dict(
        {
            "name": "test",
            "coordinates": ["x", "y"],
            "points": 2,
            "view": [{"unknowns": unknowns, "measurements": measurements}],
        },
        "test",
    )


def test_a_group_of_the_plane_is_found_and_its_invariant_proven_both_ways():
    """Rotations and translations of the plane (a rigid motion, tangent half-angle chart)."""
    scenario = _scenario(
        [
            "((1 - t**2)*x - 2*t*y)/(1 + t**2) + a",
            "(2*t*x + (1 - t**2)*y)/(1 + t**2) + b",
        ],
        ["t", "a", "b"],
    )
    model = unexpanded_model(scenario)
    view = scenario.views[0]
    s = group_structure(view, model.coordinates)
    assert s is not None and check_structure(s, view)
    x1, y1, x2, y2 = sympy.symbols("x_1 y_1 x_2 y_2")
    distance = _catalog_candidate((x1 - x2) ** 2 + (y1 - y2) ** 2, model.coordinates, 2)
    assert infinitesimal_proof(distance, view, 0, model.coordinates) is True
    assert _proofs.__wrapped__(distance, (view,), model.coordinates)[0].holds
    not_invariant = _catalog_candidate(x1**2 + y1**2, model.coordinates, 1)
    assert infinitesimal_proof(not_invariant, view, 0, model.coordinates) is False
    assert not _proofs.__wrapped__(not_invariant, (view,), model.coordinates)[0].holds


def test_unknowns_that_are_not_a_group_give_no_structure_and_proofs_substitute():
    """x + u**2 measures x at u = 0, but its derivative there is 0: no structure, no shortcut."""
    scenario = _scenario(["x + u**2", "y"], ["u"])
    model = unexpanded_model(scenario)
    view = scenario.views[0]
    assert group_structure(view, model.coordinates) is None
    x1, y1 = sympy.symbols("x_1 y_1")
    cand = _catalog_candidate(y1, model.coordinates, 1)
    assert infinitesimal_proof(cand, view, 0, model.coordinates) is None
    (proof,) = prove_invariance(cand, model)
    assert proof.holds and proof.method == "substitution"
    moved = _catalog_candidate(x1, model.coordinates, 1)
    (proof,) = prove_invariance(moved, model)
    assert not proof.holds


def test_a_view_not_of_the_catalogs_shape_has_no_structure():
    scenario = _scenario(["x/y"], ["u"])
    view = scenario.views[0]
    assert group_structure(view, unexpanded_model(scenario).coordinates) is None


def test_a_structure_whose_coefficients_involve_the_point_is_refused():
    """A hand-made structure for x + u x**2 with A depending on x would pass the derivative
    identity (X = x**2, A = 1/(1 + u x)**2) and prove 1/x_1 - 1/x_2, which is not invariant:
    the check requires A free of the coordinates and the fields free of the unknowns."""
    import viewinv.symbolic.infinitesimal as infinitesimal

    scenario = scenario_from_dict(
        {
            "name": "t",
            "coordinates": ["x"],
            "points": 2,
            "view": [{"unknowns": ["u"], "measurements": ["x + u*x**2"]}],
        },
        "test",
    )
    view = scenario.views[0]
    coords = unexpanded_model(scenario).coordinates
    x, u = sympy.symbols("x u")
    fake = infinitesimal.GroupStructure(
        coords,
        view.unknowns,
        ((u, sympy.Integer(0)),),
        (0,),
        ((x**2,),),
        ((1 / (1 + u * x) ** 2,),),
    )
    assert not check_structure(fake, view)
    assert group_structure(view, coords) is None


def test_a_measured_form_with_other_symbols_is_left_to_the_substitution():
    """A measured form that uses a catalog coordinate (not a measurement) is not this check's."""
    scenario = _scenario(["x + a", "y + b"], ["a", "b"])
    model = unexpanded_model(scenario)
    view = scenario.views[0]
    x = model.coordinates[0]
    catalog = slot_symbol(x, 0) - slot_symbol(x, 1)
    odd = Candidate("T", 2, catalog, (measurement_symbol(1, 0) - slot_symbol(x, 1),))
    assert infinitesimal_proof(odd, view, 0, model.coordinates) is None
    assert not _proofs.__wrapped__(odd, (view,), model.coordinates)[0].holds


def test_a_users_crater_invariant_is_proven_infinitesimally_and_rewritten(crater):
    """``--express`` on two conics: an unusual form of the pair invariant, proven by the
    infinitesimal route (said in the reason), rewritten in the set, the rewriting re-checked."""
    from viewinv.symbolic.generation import copy_expression, generator_symbol
    from viewinv.symbolic.membership import express

    model, _, _ = crater
    found = find_invariants(load_scenario(CRATERS), 2)
    cand = found.invariants[0]
    pair = copy_expression(cand, (1, 2), model.coordinates)
    m = express(f"1/({pair}) + 2", model, 2, found.generation, max_degree=None)
    assert m.invariant is True and "infinitesimally" in m.reason
    text, forms = m.rewritten, {}
    for n, k in enumerate(c for c in found.generation.copies if c.candidate == cand.name):
        text = text.replace(str(generator_symbol(k)), f"g{n}")
        forms[sympy.Symbol(f"g{n}")] = copy_expression(cand, k.points, model.coordinates)
    rewritten = sympy.sympify(text, locals={str(s): s for s in forms})
    symbols = sorted((1 / pair).free_symbols, key=str)
    ctx = flint_context(symbols)
    back = to_flint(
        rewritten, ctx, symbols, values={g: to_flint(e, ctx, symbols) for g, e in forms.items()}
    )
    assert (back - to_flint(1 / pair + 2, ctx, symbols)).is_zero()
