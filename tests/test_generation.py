"""Generation of the invariant field and ``--express``: every certificate re-checked another way.

A rewriting (rational coordinates) is re-checked by evaluating it in
fractions.Fraction at random rational catalogs; a witness by computing the
dot products and the squared cotangents of its two catalogs by hand, in
Fractions; the invariants added by checking their measured forms with random
rotations (check_exactly_with_fractions); membership answers against cases
derived by hand.
"""

import dataclasses
import json
import random
from fractions import Fraction

import pytest
import sympy
from test_search import check_exactly_with_fractions, fraction_value

from viewinv.cli import main
from viewinv.symbolic.cross_section import Relation, check_relations, cross_section_generation
from viewinv.symbolic.expr import parse_expression
from viewinv.symbolic.generation import copy_expression, copy_expressions, generator_symbol
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.lower import Copy
from viewinv.symbolic.membership import express
from viewinv.symbolic.model import build_model, point_symbol
from viewinv.symbolic.presets import get_preset
from viewinv.symbolic.scenario import Candidate, load_scenario, measurement_symbol, slot_symbol

FLAGSHIP = "fixed-camera-unknown-attitude"


def dot(a, b):
    return sum(x * y for x, y in zip(a, b, strict=True))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def cot2(a, b):
    """The squared cotangent of the angle between two lines of sight, by hand."""
    c = cross(a, b)
    return Fraction(dot(a, b) ** 2, dot(c, c))


def triangle(a, b, c):
    """cos(a12) cos(a23) cos(a31) as a rational function of the bearings, by hand."""
    return Fraction(dot(a, b) * dot(b, c) * dot(c, a), dot(a, a) * dot(b, b) * dot(c, c))


def recheck_rewriting(found, rng, trials=3):
    """Each solved coordinate, evaluated in Fractions from the set's values, is the coordinate."""
    g = found.generation
    coords = found.count.model.coordinates
    names = {c.name: c for c in found.all_invariants}
    for _ in range(trials):
        point = {
            point_symbol(c, i): Fraction(rng.randint(-30, 30) or 1, rng.randint(1, 7))
            for i in range(found.points)
            for c in coords
        }
        values = dict(point)
        try:
            for symbol, _expr in g.rewriting.generators:
                name, _, pts = symbol.name.partition("[")
                points = tuple(int(v) for v in pts.rstrip("]").split(","))
                values[symbol] = fraction_value(copy_expression(names[name], points, coords), point)
            for coordinate, expression in g.rewriting.solved:
                assert fraction_value(expression, values) == point[coordinate]
        except ZeroDivisionError:
            continue


@pytest.mark.parametrize(
    ("name", "d"),
    [("line", 3), ("two-views", 2), ("three-views-colinear", 2), ("fixed-camera", 2)],
)
def test_line_family_generates_with_rational_coordinates(name, d):
    found = find_invariants(get_preset(name), d)
    g = found.generation
    assert g.generates is True and g.method == "rational coordinates" and not g.witnesses
    assert len(g.rewriting.solved) == found.count.upper_bound
    recheck_rewriting(found, random.Random(d))


@pytest.mark.parametrize(
    ("path", "d"),
    [
        ("ground-beacons.toml", 3),
        ("line-unknown-roll.toml", 3),
        ("stereo-rig.toml", 2),
        # The count's copies of the five-point invariant put point 5 in two brackets of one copy:
        # generation re-picks copies with each tuple's largest point last.
        ("coplanar-homography.toml", 5),
        ("coplanar-homography.toml", 6),
    ],
)
def test_examples_generate_with_rational_coordinates(path, d):
    found = find_invariants(load_scenario(f"examples/{path}"), d)
    assert found.generates is True
    recheck_rewriting(found, random.Random(7))


@pytest.mark.parametrize("name", ["free-observer", "three-views"])
def test_zero_invariant_models_generate_trivially(name):
    g = find_invariants(get_preset(name), 2).generation
    assert (g.generates, g.method, g.copies) == (True, "trivial", ())


@pytest.fixture(scope="module")
def flagship():
    return find_invariants(get_preset(FLAGSHIP), 3)


def test_basis_generates_is_not_claimed_for_a_basis_that_needed_more_copies(flagship):
    # Without its witness, a set larger than the basis says nothing about the basis alone.
    g = flagship.generation
    assert set(g.copies) > set(g.basis) and g.witnesses
    assert dataclasses.replace(g, witnesses=()).basis_generates is None
    assert dataclasses.replace(g, witnesses=(), copies=g.basis).basis_generates is True
    assert dataclasses.replace(g, witnesses=(), generates=False).basis_generates is False


def test_flagship_basis_does_not_generate_and_the_witness_holds_by_hand(flagship):
    g = flagship.generation
    assert g.basis_generates is False and (g.generates, g.method) == (True, "cross-section")
    assert [k.points for k in g.basis] == [(1, 2), (1, 3), (2, 3)]
    (w,) = g.witnesses
    assert w.points == (1, 2, 3)
    # The added invariant is the triangle product of cosines, proven in every view.
    (added,) = g.added
    check_exactly_with_fractions(get_preset(FLAGSHIP), added, random.Random(3))
    # Its two catalogs, by hand: the squared cotangents agree, the triangle product does not.
    a, b = w.catalog_a, w.catalog_b
    for i, j in [(0, 1), (0, 2), (1, 2)]:
        assert cot2(a[i], a[j]) == cot2(b[i], b[j])
    assert triangle(*a) == w.value_a and triangle(*b) == w.value_b and w.value_a != w.value_b
    # Its square in the basis (the witness's square class): cot^2/(1 + cot^2) = cos^2.
    rng = random.Random(5)
    for _ in range(3):
        p = [
            tuple(Fraction(rng.randint(-9, 9), rng.randint(1, 4)) for _ in range(3))
            for _ in range(3)
        ]
        cos2 = [cot2(p[i], p[j]) / (1 + cot2(p[i], p[j])) for i, j in [(0, 1), (0, 2), (1, 2)]]
        assert triangle(*p) ** 2 == cos2[0] * cos2[1] * cos2[2]


def test_flipping_a_point_through_the_camera_changes_no_invariant(flagship):
    # Why the witness is not p3 -> -p3: that catalog has the same image in every view (a line of
    # sight is a direction up to sign), so every view invariant, the triangle product too, agrees.
    a = flagship.generation.witnesses[0].catalog_a
    flipped = (a[0], a[1], tuple(-v for v in a[2]))
    assert triangle(*a) == triangle(*flipped)


def test_flagship_json_marks_the_basis(capsys):
    assert main(["invariants", FLAGSHIP, "-d", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["generates"] is True and data["generation"]["basis_generates"] is False
    assert data["generation"]["cross_section"]["degree_bound"] == 4
    assert [c["basis"] for c in data["copies"]] == [True, True, True, False]
    assert [r["points"] for r in data["invariants"]] == [[1, 2], [1, 2, 3]]
    assert (
        data["generation"]["witnesses"][0]["value_a"]
        != data["generation"]["witnesses"][0]["value_b"]
    )


@pytest.fixture(scope="module")
def line2():
    return find_invariants(get_preset("line"), 2)


def _parse(text, names):
    return parse_expression(text, names, "test")


def _measured_candidate(m, text):
    """The membership's answer as a Candidate in slot symbols, read back from its text."""
    k = len(m.points)
    cat_names = {
        f"{c}_{i}": slot_symbol(sympy.Symbol(c), s) for s, i in enumerate(m.points) for c in "xyz"
    }
    meas_names = {
        f"m{j}_{i}": measurement_symbol(j, s) for s, i in enumerate(m.points) for j in (1, 2)
    }
    forms = tuple(_parse(f, meas_names) for f in m.measured)
    return Candidate("expr", k, _parse(text, cat_names), forms, m.points)


@pytest.mark.parametrize(
    ("text", "rewritten"),
    [
        ("x_1/y_1", "I1[1]"),  # the clocking angle (Eq. 24)
        ("x_1**2/y_1**2", "I1[1]**2"),  # its square
        ("(x_1*y_2 - x_2*y_1)/(y_1*y_2)", "I1[1] - I1[2]"),  # two points, an unusual form
        ("(y_2 + x_2)/(y_2 - x_2)", "-(I1[2] + 1)/(I1[2] - 1)"),
    ],
)
def test_express_invariants_of_the_line(line2, text, rewritten):
    m = express(text, line2.count.model, 2, line2.generation, max_degree=4)
    assert m.invariant is True and m.rewritten == rewritten
    check_exactly_with_fractions(get_preset("line"), _measured_candidate(m, text), random.Random(1))
    # The rewriting, by hand: I1[i] = x_i/y_i.
    g = {"g1": sympy.Symbol("g1"), "g2": sympy.Symbol("g2")}
    in_set = _parse(m.rewritten.replace("I1[1]", "g1").replace("I1[2]", "g2"), g)
    xyz = {f"{c}_{i}": sympy.Symbol(f"{c}_{i}") for c in "xyz" for i in (1, 2)}
    f = _parse(text, xyz)
    rng = random.Random(2)
    for _ in range(3):
        v = {xyz[n]: Fraction(rng.randint(1, 20), rng.randint(1, 5)) for n in xyz}
        at = {g["g1"]: v[xyz["x_1"]] / v[xyz["y_1"]], g["g2"]: v[xyz["x_2"]] / v[xyz["y_2"]]}
        assert fraction_value(in_set, at) == fraction_value(f, v)


def test_express_refutes_a_non_invariant_with_a_derivation(line2):
    # x_1 is not invariant: the line's kernel derivation D = x d/dx + y d/dy + (z - r) d/dz of
    # point 1 kills its measurements x/(z - r), y/(z - r) but sends x_1 to x_1, non-zero.
    m = express("x_1", line2.count.model, 2, line2.generation, max_degree=4)
    assert m.invariant is False and m.derivation == "D on point 1"
    point = dict(m.point)
    assert Fraction(m.derivation_value) == point["x_1"] != 0


def _cos2(p, q):
    return Fraction(sum(a * b for a, b in zip(p, q, strict=True))) ** 2 / (
        sum(a * a for a in p) * sum(b * b for b in q)
    )


@pytest.mark.parametrize(
    "text",
    [
        "(x_1*x_2 + y_1*y_2 + z_1*z_2)**2/((x_1**2 + y_1**2 + z_1**2)*(x_2**2 + y_2**2 + z_2**2))",
        # cos^2 a23, which the set has only through the triangle product and cos^2 a12, a13.
        "(x_2*x_3 + y_2*y_3 + z_2*z_3)**2/((x_2**2 + y_2**2 + z_2**2)*(x_3**2 + y_3**2 + z_3**2))",
    ],
)
def test_express_on_the_flagship_rewrites_on_the_cross_section(flagship, text):
    m = express(text, flagship.count.model, 3, flagship.generation, max_degree=4)
    assert m.invariant is True and "cross-section" in m.reason
    check_exactly_with_fractions(
        get_preset(FLAGSHIP), _measured_candidate(m, text), random.Random(4)
    )
    # The rewriting, by Fractions at random catalogs: I1 = cot^2 = cos^2/(1 - cos^2), I2 = triangle.
    rng = random.Random(8)
    for _ in range(3):
        p = [
            tuple(Fraction(rng.randint(-9, 9) or 1, rng.randint(1, 4)) for _ in range(3))
            for _ in range(3)
        ]
        values = {}
        for i, j in [(1, 2), (1, 3), (2, 3)]:
            c = _cos2(p[i - 1], p[j - 1])
            values[sympy.Symbol(f"I1[{i},{j}]")] = c / (1 - c)
        values[sympy.Symbol("I2[1,2,3]")] = triangle(*p)
        i, j = (1, 2) if "x_1" in text else (2, 3)
        rewritten = m.rewritten
        for n, name in enumerate(values):
            rewritten = rewritten.replace(str(name), f"v{n}")
        at = {sympy.Symbol(f"v{n}"): v for n, v in enumerate(values.values())}
        assert sympy.sympify(rewritten).xreplace(at) == _cos2(p[i - 1], p[j - 1])


@pytest.fixture(scope="module")
def flagship4():
    return find_invariants(get_preset(FLAGSHIP), 4)


def test_flagship_at_four_points_adds_cos2_a34_and_generates(flagship4):
    g = flagship4.generation
    assert (g.generates, g.method, g.basis_generates) == (True, "cross-section", False)
    added = [k for k in g.copies if k not in g.basis]
    assert added == [Copy("I2", (1, 2, 3)), Copy("I2", (1, 2, 4)), Copy("I1", (3, 4))]
    # The sign witness by hand: the set agrees at its two catalogs, cot^2 a34 does not.
    (w,) = [w for w in g.witnesses if not hasattr(w, "square")]
    a, b = w.catalog_a, w.catalog_b
    for k in g.copies[:-1]:
        pts = [p - 1 for p in k.points]
        if k.candidate == "I1":
            assert cot2(a[pts[0]], a[pts[1]]) == cot2(b[pts[0]], b[pts[1]])
        else:
            assert triangle(*(a[t] for t in pts)) == triangle(*(b[t] for t in pts))
    assert cot2(a[2], a[3]) == w.value_a != w.value_b == cot2(b[2], b[3])
    assert g.section.degree_bound == 4 == len(g.section.equivalences)


def test_express_cli_json_and_bad_expressions(capsys):
    assert main(["invariants", "line", "-d", "2", "--json", "--express", "x_1/y_1"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["express"]["invariant"] is True and data["express"]["rewritten"] == "I1[1]"
    for bad, why in [
        ("x_1 +", "not a valid expression"),
        ("x_3", "undeclared name"),
        ("f(x_1)", "calls"),
    ]:
        assert main(["invariants", "line", "-d", "2", "--express", bad]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "--express" in err and why in err, err


def test_flagship_two_points_generates_by_a_quadratic_coordinate():
    found = find_invariants(get_preset(FLAGSHIP), 2)
    g = found.generation
    assert (g.generates, g.method) == (True, "quadratic coordinate")
    w, delta = g.rewriting.quadratic
    assert str(w) == "x_2" and g.rewriting.odd_factor == "x_1**2 + y_1**2 + z_1**2"
    # Another route: sympy's factorisation (not flint's) has that factor with an odd exponent.
    (s,) = [sym for sym, _ in g.rewriting.generators]
    _, factors = sympy.factor_list(delta)
    odd = [f for f, e in factors if e % 2]
    assert sympy.Symbol("x_1") ** 2 + sympy.Symbol("y_1") ** 2 + sympy.Symbol("z_1") ** 2 in odd
    # The discriminant at a rational catalog, with the squared cotangent by hand, is a rational
    # square (x_2 is a rational root of the quadratic there).
    rng = random.Random(9)
    for _ in range(3):
        a = tuple(Fraction(rng.randint(1, 9)) for _ in range(3))
        b = tuple(Fraction(rng.randint(1, 9)) for _ in range(3))
        values = dict(zip(sympy.symbols("x_1 y_1 z_1 x_2 y_2 z_2"), (*a, *b), strict=True))
        values[s] = cot2(a, b)
        value = fraction_value(delta, values)
        root = sympy.sqrt(sympy.Rational(value.numerator, value.denominator))
        assert root.is_Rational


def test_flagship_cross_section_certificate_rechecked_with_fractions(flagship):
    """Each relation at rational points of the section; each equivalence at rational points."""
    sec = flagship.generation.section
    assert sec.degree_bound <= len(sec.equivalences) == 4
    actions = {
        tuple(dict(e.signs)[z.name.rpartition("_")[0]] for z in sec.free) for e in sec.equivalences
    }
    assert len(actions) == len(sec.equivalences)
    rng = random.Random(11)
    recheck_relations_at_points(sec, rng, trials=3)
    recheck_equivalences_at_points(flagship, rng, trials=3)


def recheck_relations_at_points(sec, rng, trials):
    """Each relation ``w**e = value`` at rational points of the section (exact substitution)."""
    fixed = dict(sec.fixed)
    for _ in range(trials):
        at = {
            **fixed,
            **{z: sympy.Rational(rng.randint(-9, 9) or 1, rng.randint(1, 5)) for z in sec.free},
        }
        gens = {g: sympy.sympify(e).xreplace(at) for g, e in sec.generators}
        for rel in sec.relations:
            assert rel.value.xreplace(gens).xreplace(at) == at[rel.coordinate] ** rel.power


def recheck_equivalences_at_points(found, rng, trials):
    """Each equivalence keeps the view's measurements at rational points (exact substitution)."""
    sec = found.generation.section
    view = found.count.model.scenario.views[sec.view]
    coords = found.count.model.coordinates
    d = found.points
    for e in sec.equivalences:
        for i in range(1, d + 1):
            # The signs on point i: the equivalence's own, with its local changes of that point.
            signs = {c: e.sign_of(sympy.Symbol(f"{c.name}_{i}")) for c in coords}
            for _ in range(trials):
                b = {c: sympy.Rational(rng.randint(-9, 9), rng.randint(1, 5)) for c in coords}
                u = {s: sympy.Rational(rng.randint(1, 9), rng.randint(1, 5)) for s in view.unknowns}
                flipped = {c: signs[c] * b[c] for c in coords}
                tau = {s: v.xreplace(u) for s, v in e.unknowns}
                for h in view.measurements:
                    assert h.xreplace(flipped).xreplace(tau) == h.xreplace(b).xreplace(u)


def test_cross_section_check_refuses_relations_of_the_wrong_shape(flagship):
    """A relation w = w holds on the section but proves no degree bound: the check refuses it."""
    sec = flagship.generation.section
    assert check_relations(sec)
    first, *rest = sec.relations
    tautology = Relation(first.coordinate, 1, first.coordinate)
    assert not check_relations(dataclasses.replace(sec, relations=(tautology, *rest)))
    assert not check_relations(dataclasses.replace(sec, relations=tuple(rest)))  # one missing


def test_cross_section_accepts_a_measurement_that_is_a_bare_coordinate(tmp_path):
    # h = x: substituting a point for x gives a number, which must stay a sympy number.
    path = tmp_path / "bare.toml"
    path.write_text(
        'coordinates = ["x", "y"]\npoints = 1\n[[view]]\nunknowns = ["u"]\n'
        'measurements = ["x", "y*u"]\n[[invariant]]\nname = "sq"\ncatalog = "x**2"\n'
        'measured = "m1**2"\n'
    )
    scenario = load_scenario(path)
    model = build_model(scenario)
    section, _, _, reason = cross_section_generation(
        model,
        1,
        1,
        [Copy("sq", (1,))],
        copy_expressions(scenario.candidates, model.coordinates),
        generator_symbol,
        scenario.candidates,
    )
    assert section is None and "not resolved" in reason


def test_a_point_solved_by_linear_algebra_and_one_square():
    """``x^2 + x y = a``, ``x y = b``: ``x^2 = a - b`` (one square root), ``y = b x / (a - b)``.

    The monomial linear algebra of the cross-section solves it; the elimination (tried after)
    must not be what answers first.
    """
    from viewinv.symbolic import cross_section as cs

    x, y, a, b = sympy.symbols("x y a b")
    field = cs._Field([x, y, a, b])
    gx, gy, ga, gb = field.ctx.gens()
    solved = cs._resolve_point([gx**2 + gx * gy - ga, gx * gy - gb], [0, 1], {}, field, 1)
    assert solved is not None
    relations = {(j, power): value.to_sympy(field.gens) for j, power, value in solved[0]}
    assert set(relations) == {(0, 2), (1, 1)}
    assert sympy.simplify(relations[0, 2] - (a - b)) == 0
    assert sympy.simplify(relations[1, 1] - b * x / (a - b)) == 0
    assert cs._resolve_point([gx**2 + gx * gy - ga, gx * gy - gb], [0, 1], {}, field, 0) is None


def test_the_elimination_gives_up_beyond_its_term_cap(monkeypatch):
    """A substitution with more terms than MAX_ELIMINATION_TERMS: the point is not resolved."""
    from viewinv.symbolic import cross_section as cs
    from viewinv.symbolic.flintfield import FlintRational

    x, y, a = sympy.symbols("x y a")
    field = cs._Field([x, y, a])
    gx, gy, ga = field.ctx.gens()
    earlier = {1: FlintRational(ga + 1, field.one)}  # y, solved before: a + 1
    # x = y^6 becomes x = (a + 1)^6: eight terms.
    solved = cs._resolve_by_elimination([gx - gy**6], [0], earlier, field, 0)
    assert solved is not None and solved[0][0][2].to_sympy(field.gens) == sympy.expand((a + 1) ** 6)
    monkeypatch.setattr(cs, "MAX_ELIMINATION_TERMS", 7)
    assert cs._resolve_by_elimination([gx - gy**6], [0], earlier, field, 0) is None
