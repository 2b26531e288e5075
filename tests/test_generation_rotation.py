"""Points of the plane under an unknown rotation: the basis does not generate; the determinant is added.

Re-checked by other routes: the witness's two catalogs by hand (squared
lengths, dot and cross products in exact fractions); the relations at
rational points of the section; the half turn's map of the unknowns at
rational points; the added invariant against the rotation written as a
matrix; and a user's expression rewritten in the set, substituted back.
"""

import random
from fractions import Fraction

import pytest
import sympy
from test_generation import recheck_equivalences_at_points, recheck_relations_at_points

from viewinv.symbolic.completion import further_invariants
from viewinv.symbolic.generation import copy_expression
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.membership import express
from viewinv.symbolic.model import point_symbol
from viewinv.symbolic.scenario import load_scenario

ROTATION = "examples/plane-rotation.toml"


def dot(a, b):
    return Fraction(a[0]) * b[0] + Fraction(a[1]) * b[1]


def det(a, b):
    return Fraction(a[0]) * b[1] - Fraction(a[1]) * b[0]


@pytest.fixture(scope="module", params=[2, 3])
def rotation(request):
    return find_invariants(load_scenario(ROTATION), request.param)


def test_lengths_and_dots_do_not_generate_and_the_determinant_is_added(rotation):
    g = rotation.generation
    d = rotation.points
    assert rotation.count.certified and rotation.count.upper_bound == 2 * d - 1
    assert (g.generates, g.method, g.basis_generates) == (True, "cross-section", False)
    names = {k.candidate for k in g.basis}
    added = [c for c in g.added if c.name not in names]
    assert added and g.witnesses and len(g.copies) > len(g.basis)
    first = g.witnesses[0]
    assert first.catalog == "x_1*y_2 - x_2*y_1"


def test_the_witness_catalogs_by_hand(rotation):
    g = rotation.generation
    d = rotation.points
    w = g.witnesses[0]
    a, b = w.catalog_a, w.catalog_b
    for i in range(d):
        assert dot(a[i], a[i]) == dot(b[i], b[i])
        for j in range(i + 1, d):
            if (i, j) == (0, 1) or any(k.points == (i + 1, j + 1) for k in g.basis):
                assert dot(a[i], a[j]) == dot(b[i], b[j])
    assert det(a[0], a[1]) == w.value_a != w.value_b == det(b[0], b[1])


def test_the_relations_and_the_half_turn_rechecked(rotation):
    sec = rotation.generation.section
    assert sec.degree_bound <= len(sec.equivalences) == 2
    rng = random.Random(7)
    recheck_relations_at_points(sec, rng, trials=3)
    recheck_equivalences_at_points(rotation, rng, trials=3)


def test_the_added_invariant_is_kept_by_a_rotation_and_changed_by_a_reflection(rotation):
    """The added invariant's catalog form, under a rotation matrix (by hand) and a reflection."""
    g = rotation.generation
    (w, *_) = g.witnesses
    coords = rotation.count.model.coordinates
    by_name = {c.name: c for c in (*rotation.invariants, *g.added)}
    added = copy_expression(by_name[w.invariant], w.points, coords)
    c = sympy.Rational(2, 7)
    rot = sympy.Matrix([[1 - c**2, -2 * c], [2 * c, 1 - c**2]]) / (1 + c**2)
    rng = random.Random(3)
    for _ in range(3):
        pts = [
            sympy.Matrix([rng.randint(-9, 9), rng.randint(-9, 9)]) for _ in range(rotation.points)
        ]
        at = {point_symbol(s, i): p[j] for i, p in enumerate(pts) for j, s in enumerate(coords)}
        turned = {
            point_symbol(s, i): (rot * p)[j]
            for i, p in enumerate(pts)
            for j, s in enumerate(coords)
        }
        mirrored = {
            point_symbol(s, i): p[j] * (1 if j == 0 else -1)
            for i, p in enumerate(pts)
            for j, s in enumerate(coords)
        }
        value = added.xreplace(at)
        assert added.xreplace(turned) == value
        # The reflection keeps every copy of the basis and changes the added one.
        for k in g.basis:
            form = copy_expression(by_name[k.candidate], k.points, coords)
            assert form.xreplace(mirrored) == form.xreplace(at)
        assert added.xreplace(mirrored) == -value


def test_further_invariants_are_the_search_candidates_it_did_not_need():
    found = find_invariants(load_scenario(ROTATION), 2)
    further = further_invariants(
        found.count.model, found.count.search, points=2, max_degree=None, max_unknowns=4000, seed=0
    )
    catalogs = [c.catalog for c in further]
    assert len(further) == 1 and further[0].name == "I3"
    assert {str(c) for c in catalogs} == {str(found.generation.added[0].catalog)}


def test_a_users_expression_is_rewritten_in_the_generating_set():
    found = find_invariants(load_scenario(ROTATION), 2)
    m = express(
        "(x_1*y_2 - x_2*y_1)**2 + x_1*x_2 + y_1*y_2",
        found.count.model,
        2,
        found.generation,
        max_degree=4,
    )
    assert m.invariant is True and "cross-section" in m.reason
    # The rewriting by hand: I1 = |p|^2, I2 = p1.p2, I3 = det(p1, p2), at rational catalogs.
    rng = random.Random(9)
    for _ in range(3):
        p = [tuple(Fraction(rng.randint(-9, 9), rng.randint(1, 4)) for _ in range(2)) for _ in "ab"]
        values = {"I2[1,2]": dot(p[0], p[1]), "I3[1,2]": det(p[0], p[1])}
        values.update({f"I1[{i + 1}]": dot(p[i], p[i]) for i in range(2)})
        rewritten = m.rewritten
        names = sorted(values, key=len, reverse=True)
        for n, name in enumerate(names):
            rewritten = rewritten.replace(name, f"v{n}")
        at = {sympy.Symbol(f"v{n}"): values[name] for n, name in enumerate(names)}
        assert sympy.sympify(rewritten).xreplace(at) == det(*p) ** 2 + dot(*p)


SIMILARITY = """name = "plane similarity"
coordinates = ["x", "y"]
points = 2
[[view]]
unknowns = ["a", "b"]
measurements = ["a*x - b*y", "b*x + a*y"]
"""

RIGID = """name = "plane rigid motion"
coordinates = ["x", "y"]
points = 3
[[view]]
unknowns = ["c", "t", "s"]
measurements = ["((1 - c**2)*x - 2*c*y)/(1 + c**2) + t", "(2*c*x + (1 - c**2)*y)/(1 + c**2) + s"]
"""


@pytest.mark.parametrize(("text", "d"), [(SIMILARITY, 2), (SIMILARITY, 3), (RIGID, 3), (RIGID, 4)])
def test_other_plane_groups_complete_their_basis_with_sign_witnesses(tmp_path, text, d):
    """A similarity (the imaginary part of z1/z2 added) and a rigid motion (the signed area added).

    Each sign witness re-checked at its two catalogs by exact evaluation: every copy of the basis
    equal, the witnessed invariant different; for the rigid motion, by hand, the squared
    distances equal and the signed area of (1,2,3) of opposite signs.
    """
    path = tmp_path / "group.toml"
    path.write_text(text)
    found = find_invariants(load_scenario(path), d)
    g = found.generation
    assert (g.generates, g.method, g.basis_generates) == (True, "cross-section", False)
    coords = found.count.model.coordinates
    by_name = {c.name: c for c in (*found.invariants, *g.added)}
    for w in g.witnesses:
        form = copy_expression(by_name[w.invariant], w.points, coords)

        def at(catalog):
            return {
                point_symbol(c, i): v
                for i, p in enumerate(catalog)
                for c, v in zip(coords, p, strict=True)
            }

        a, b = at(w.catalog_a), at(w.catalog_b)
        assert form.xreplace(a) == w.value_a != w.value_b == form.xreplace(b)
        for k in g.basis:
            basis_form = copy_expression(by_name[k.candidate], k.points, coords)
            assert basis_form.xreplace(a) == basis_form.xreplace(b)
    if text is RIGID:
        w = next(w for w in g.witnesses if w.points == (1, 2, 3))

        def area(p):
            return (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (
                p[1][1] - p[0][1]
            )

        def dist2(p, i, j):
            return (p[i][0] - p[j][0]) ** 2 + (p[i][1] - p[j][1]) ** 2

        for i, j in [(0, 1), (0, 2), (1, 2)]:
            assert dist2(w.catalog_a, i, j) == dist2(w.catalog_b, i, j)
        assert area(w.catalog_a) == -area(w.catalog_b) != 0


SQUARES = """name = "squares measured up to a scale"
coordinates = ["x"]
points = 2
[[view]]
unknowns = ["a"]
measurements = ["a*x**2"]
"""


@pytest.mark.parametrize("d", [2, 3])
def test_local_sign_changes_are_equivalences(tmp_path, d):
    """Each point's sign alone keeps ``a x**2``: d - 1 local changes (x_1 = 1 is fixed), 2**(d-1)
    equivalences against the degree 2**(d-1) of x_k**2 = 1/I1[1,k]: the ratios of squares
    generate. Re-checked: each equivalence keeps the measurements at rational points, point by
    point, with the signs it gives that point."""
    path = tmp_path / "squares.toml"
    path.write_text(SQUARES)
    found = find_invariants(load_scenario(path), d)
    g = found.generation
    assert (g.generates, g.method, g.basis_generates) == (True, "cross-section", True)
    sec = g.section
    assert len(sec.equivalences) == sec.degree_bound == 2 ** (d - 1)
    assert {len(e.local) for e in sec.equivalences} == set(range(d))
    recheck_equivalences_at_points(found, random.Random(2), trials=2)
    recheck_relations_at_points(sec, random.Random(3), trials=2)
