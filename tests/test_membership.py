"""``--express`` on models counted on jets and on views of the catalog's shape.

Every answer is re-checked by another route: a derivation witness by applying
the derivation to the expression with sympy (its catalog motion solved from
the measurements' Jacobians at the witness point) and evaluating it there; a
measured form by evaluating it on the measurements of random rational
catalogs and unknowns, in Fractions; a two-view witness by computing both
views of its catalog by hand.
"""

import json
import random
from fractions import Fraction
from pathlib import Path

import pytest
import sympy

from viewinv.cli import main
from viewinv.symbolic import membership
from viewinv.symbolic.catalog_shape import identity_unknowns, point_derivations, view_witness
from viewinv.symbolic.expr import parse_expression
from viewinv.symbolic.generation import copy_expression
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.membership import express
from viewinv.symbolic.model import build_model, point_symbol, unexpanded_model
from viewinv.symbolic.scenario import load_scenario, measurement_symbol

CRATER = Path(__file__).resolve().parents[1] / "examples" / "crater-pairs.toml"
TRANSLATION = """\
name = "points of the plane under an unknown translation"
coordinates = ["x", "y"]
points = 2

[[view]]
unknowns = ["a", "b"]
measurements = ["x + a", "y + b"]
"""


@pytest.fixture(scope="module")
def crater():
    return find_invariants(load_scenario(CRATER), 2)


@pytest.fixture(scope="module")
def translation(tmp_path_factory):
    path = tmp_path_factory.mktemp("membership") / "translation.toml"
    path.write_text(TRANSLATION)
    return path, load_scenario(path)


def _expanded(expr):
    num, den = sympy.fraction(sympy.together(expr))
    return sympy.expand(num) / sympy.expand(den)


def _q(value) -> sympy.Rational:
    value = Fraction(value)
    return sympy.Rational(value.numerator, value.denominator)


def recheck_derivation(scenario, m, text, d):
    """The derivation of ``m``'s witness, applied to the expression by sympy at its point.

    On every point it acts on, the catalog motion is solved from the measurements' Jacobians
    there (over the coordinates not named free; the moved coordinate, for a local one, 1),
    checked to keep every measurement, and paired with the expression's gradient.
    """
    assert m.invariant is False and m.view_witness is None
    coords = scenario.coordinates
    names = {f"{c.name}_{i + 1}": point_symbol(c, i) for i in range(d) for c in coords}
    f = parse_expression(text, names, "test")
    (found, _) = point_derivations(f, unexpanded_model(scenario), m.points)
    assert (found.name, str(found.value)) == (m.derivation, m.derivation_value)
    view = scenario.views[found.view - 1]
    point = {sympy.Symbol(k): _q(v) for k, v in found.point}
    unknowns = {u: point[u] for u in view.unknowns}
    total = sympy.Integer(0)
    for s, i in enumerate(m.points):
        if found.on_point not in (None, i):
            continue
        at = {c: point[point_symbol(c, i - 1)] for c in coords} | unknowns
        jp = sympy.Matrix(
            [[sympy.diff(h, c).xreplace(at) for c in coords] for h in view.measurements]
        )
        if found.on_point is None:
            moved, shift = (
                {},
                sympy.Matrix(
                    [
                        sympy.diff(h, sympy.Symbol(found.direction)).xreplace(at)
                        for h in view.measurements
                    ]
                ),
            )
        else:
            moved = {sympy.Symbol(found.direction): sympy.Integer(1)}
            shift = jp[:, coords.index(sympy.Symbol(found.direction))]
        solved = [c for c in coords if c.name not in found.free[s] and c not in moved]
        sol = -jp[:, [coords.index(c) for c in solved]].LUsolve(shift)
        motion = {c: sympy.Integer(0) for c in coords} | moved | dict(zip(solved, sol, strict=True))
        vector = sympy.Matrix([motion[c] for c in coords])
        # the motion keeps every measurement there
        assert jp * vector + (shift if found.on_point is None else 0 * shift) == sympy.zeros(
            len(view.measurements), 1
        )
        total += sum(
            motion[c] * sympy.diff(f, point_symbol(c, i - 1)).xreplace(point) for c in coords
        )
    assert total != 0 and total == _q(m.derivation_value)


def recheck_measured(scenario, m, text, d, trials=2):
    """The measured form, evaluated on h(p, u) at random rational p, u, equals the expression."""
    coords = scenario.coordinates
    names = {f"{c.name}_{i + 1}": point_symbol(c, i) for i in range(d) for c in coords}
    f = parse_expression(text, names, "test")
    rng = random.Random(5)
    for view, form in zip(scenario.views, m.measured, strict=True):
        meas = {
            f"m{j + 1}_{i}": measurement_symbol(j + 1, s)
            for s, i in enumerate(m.points)
            for j in range(len(view.measurements))
        }
        g = parse_expression(form, meas, "test")
        for _ in range(trials):
            p = {s: sympy.Rational(rng.randint(-20, 20), rng.randint(1, 5)) for s in names.values()}
            u = {a: sympy.Rational(rng.randint(-20, 20), rng.randint(1, 5)) for a in view.unknowns}
            values = {
                measurement_symbol(j + 1, s): h.xreplace(
                    {c: p[point_symbol(c, i - 1)] for c in coords} | u
                )
                for s, i in enumerate(m.points)
                for j, h in enumerate(view.measurements)
            }
            assert g.xreplace(values) == f.xreplace(p)


@pytest.mark.parametrize("text", ["A_1*C_1 - B_1**2/4", "A_1"])
def test_crater_non_invariants_are_refuted_by_a_derivation(crater, text):
    # The model is counted on jets: no templates, so the witness is a view's own derivation.
    assert not crater.count.model.generators
    m = express(text, crater.count.model, 2, crater.generation, max_degree=None)
    assert m.derivation.startswith("E_h") and m.to_json()["witness"]["kind"] == "derivation"
    recheck_derivation(crater.count.model.scenario, m, text, 2)


@pytest.mark.parametrize(
    ("copies", "rewritten"),
    [
        (lambda c12, c21: 1 / c12, "1/I1[1,2]"),
        (lambda c12, c21: c12 * c21, "I1[1,2]*I1[2,1]"),  # the two pair invariants' product
        (lambda c12, c21: _expanded(c12 * c21), "I1[1,2]*I1[2,1]"),  # and expanded
    ],
)
def test_crater_invariant_in_an_unusual_form_is_proven_and_rewritten(crater, copies, rewritten):
    # Written out in the catalog: the only possible measured form (the homography's identity
    # measures the conic itself) proves, and the cross-section rewrites it.
    (inv,) = crater.invariants
    coords = crater.count.model.coordinates
    text = str(copies(copy_expression(inv, (1, 2), coords), copy_expression(inv, (2, 1), coords)))
    m = express(text, crater.count.model, 2, crater.generation, max_degree=None)
    assert m.invariant is True and "only possible form" in m.reason and "cross-section" in m.reason
    assert m.rewritten == rewritten
    recheck_measured(crater.count.model.scenario, m, text, 2, trials=1)


def test_the_crater_view_measures_the_conic_at_the_identity():
    view = load_scenario(CRATER).views[0]
    identity, order = identity_unknowns(view, load_scenario(CRATER).coordinates)
    assert dict((str(a), int(x)) for a, x in identity) == {
        "h1": 1,
        "h2": 0,
        "h3": 0,
        "h4": 0,
        "h5": 1,
        "h6": 0,
        "h7": 0,
        "h8": 0,
    }
    assert order == (0, 1, 2, 3, 4)


@pytest.mark.parametrize("expanded", [True, False])
def test_translation_of_the_plane(translation, expanded):
    _, scenario = translation
    model = build_model(scenario) if expanded else unexpanded_model(scenario)
    m = express("x_1 - x_2", model, 2, None, max_degree=4)
    assert m.invariant is True and m.measured == ("m1_1 - m1_2",)
    recheck_measured(scenario, m, "x_1 - x_2", 2)
    m = express("x_1", model, 2, None, max_degree=4)
    assert m.invariant is False
    if not expanded:  # the view's own derivation E_a = d/da - d/dx: its value on x_1 is -1
        assert m.derivation == "E_a of view 1" and m.derivation_value == "-1"
        recheck_derivation(scenario, m, "x_1", 2)


def test_translation_two_view_witness(translation, monkeypatch):
    # With no derivation witness, the catalog-shaped route refutes x_1 by two views of one
    # catalog: u_id = (0, 0) gives x_1, another (a, b) gives x_1 + a.
    _, scenario = translation
    monkeypatch.setattr(membership, "point_derivations", lambda *a, **k: (None, 0))
    m = express("x_1", unexpanded_model(scenario), 2, None, max_degree=4)
    w = m.view_witness
    assert m.invariant is False and "does not prove" in m.reason
    catalog, other = dict(w.catalog), dict(w.other)
    assert dict(w.identity) == {"a": 0, "b": 0}
    assert w.value_identity == catalog["x_1"] != w.value_other == catalog["x_1"] + other["a"]
    assert m.to_json()["witness"]["kind"] == "two views"
    assert f"view 1 gives {w.value_identity}" in m.witness_text()


def test_view_witness_of_a_measured_form_that_is_not_invariant(translation):
    _, scenario = translation
    x1 = point_symbol(scenario.coordinates[0], 0)
    w = view_witness(
        x1,
        measurement_symbol(1, 0),
        scenario.views[0],
        0,
        scenario.coordinates,
        (1,),
        (((sympy.Symbol("a"), 0), (sympy.Symbol("b"), 0))),
    )
    assert w.value_other - w.value_identity == dict(w.other)["a"] != 0


def test_not_decided_text_says_what_was_checked(translation):
    _, scenario = translation
    text = membership._killed_text(unexpanded_model(scenario), 2, 0)
    assert "every kernel derivation kills" not in text and "no kernel derivation" in text
    text = membership._killed_text(unexpanded_model(scenario), 2, 2)
    assert "evidence, not a proof" in text
    assert "every kernel derivation kills" in membership._killed_text(build_model(scenario), 2, 0)


def test_translation_cli_json(translation, capsys):
    path, _ = translation
    assert main(["invariants", str(path), "-d", "2", "--json", "--express", "y_1 - y_2"]) == 0
    data = json.loads(capsys.readouterr().out)["express"]
    assert data["invariant"] is True and data["measured"] == ["m2_1 - m2_2"]


UNCALIBRATED = CRATER.parent / "uncalibrated-camera.toml"
SCALED_RATIO = """\
name = "one measurement x/y + a of a point of the plane"
coordinates = ["x", "y"]
points = 1

[[view]]
unknowns = ["a"]
measurements = ["x/y + a"]
"""


@pytest.mark.parametrize(
    "text",
    [
        "x_1/z_1",
        # the squared sine of the angle between two lines of sight: a calibration changes it
        "((x_1*y_2 - x_2*y_1)**2 + (y_1*z_2 - y_2*z_1)**2 + (z_1*x_2 - z_2*x_1)**2)"
        "/((x_1**2 + y_1**2 + z_1**2)*(x_2**2 + y_2**2 + z_2**2))",
    ],
)
def test_uncalibrated_camera_fewer_measurements_than_coordinates(text):
    # Counted on jets, 2 measurements of 3 coordinates: E_a solves the motion of x, y (z free).
    scenario = load_scenario(UNCALIBRATED)
    m = express(text, unexpanded_model(scenario), 2, None, max_degree=2)
    assert m.invariant is False and m.derivation.startswith("E_")
    recheck_derivation(scenario, m, text, 2)


def test_a_local_derivation_refutes_what_every_unknown_keeps(tmp_path):
    # y_1: E_a moves x only (x/y + a kept: dx = -y); D_y = d/dy + (x/y) d/dx keeps x/y and
    # sends y_1 to 1.
    path = tmp_path / "ratio.toml"
    path.write_text(SCALED_RATIO)
    scenario = load_scenario(path)
    m = express("y_1", unexpanded_model(scenario), 1, None, max_degree=2)
    assert m.derivation == "D_y on point 1 of view 1" and m.derivation_value == "1"
    recheck_derivation(scenario, m, "y_1", 1)
