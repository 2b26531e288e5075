"""Kernel derivations from the full one-point Jacobian: dependent measurements, flint algebra."""

import json
from pathlib import Path

import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from viewinv.cli import main
from viewinv.symbolic import build_model, count_invariants, get_preset, scenario_from_dict
from viewinv.symbolic.closure import FlintTemplates
from viewinv.symbolic.count import recheck_rank
from viewinv.symbolic.derivation import Derivation
from viewinv.symbolic.kernel import one_point_kernel
from viewinv.symbolic.model import GLOBAL, LOCAL

ROOT = Path(__file__).resolve().parents[1]
x, y, z, r, s = sympy.symbols("x y z r s")


def _scenario(coordinates, unknowns, measurements, points=3):
    return scenario_from_dict(
        {
            "coordinates": coordinates,
            "points": points,
            "view": [{"unknowns": unknowns, "measurements": measurements}],
        },
        "test",
    )


@pytest.mark.parametrize("d", [1, 2, 3, 4, 5])
def test_stereo_rig_counts_3d_minus_1_and_notes_the_redundancy(capsys, d):
    path = str(ROOT / "examples" / "stereo-rig.toml")
    assert main(["count", path, "--points", str(d), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["upper_bound"] == 3 * d - 1
    # x and y of every point, and the depth differences z_1 - z_j (a two-point candidate)
    assert data["lower_bound"] == 3 * d - 1
    assert data["certified"]
    assert data["redundancy"] == [
        {
            "view": 1,
            "measurements": 4,
            "rank": 3,
            "redundant": 1,
            "constrained_unknown_directions": 0,
            "complete": True,
        }
    ]
    assert data["invariants"]["rejected"] == []


def test_stereo_rig_plain_output_has_a_redundancy_line(capsys):
    assert main(["count", str(ROOT / "examples" / "stereo-rig.toml"), "--points", "2"]) == 0
    out = capsys.readouterr().out
    line = next(t for t in out.splitlines() if t.startswith("redundancy"))
    assert "view 1: 4 measurements of rank 3 in the point (1 redundant)" in line
    assert "[J_p | J_c]" in line


def test_stereo_rig_kernel_is_one_global_template_moving_z_with_r():
    model = build_model(
        _scenario(
            ["x", "y", "z"], ["r"], ["x/(z - r)", "y/(z - r)", "(x - 1)/(z - r)", "y/(z - r)"]
        )
    )
    kernel = [t for t in model.generators if t.origin.startswith("ker J")]
    assert [(t.name, t.kind) for t in kernel] == [("E_r", GLOBAL)]
    assert kernel[0].derivation.coefficients == {r: 1, z: 1}


def test_repeated_measurement_without_unknowns_counts_the_coordinate():
    # x and 2*x: rank 1 in (x, y); the invariants are the x_i.
    sc = _scenario(["x", "y"], [], ["x", "2*x"])
    for d in (1, 3):
        result = count_invariants(sc, d)
        assert result.upper_bound == d
        assert [n.rank for n in result.redundancy] == [1]


def test_redundant_row_that_constrains_an_unknown_everywhere():
    # x + r and 2*(x + r) + s: the dependent row pins s (no global template moves it);
    # K1 = Q(x_i + r, s), so only the differences x_i - x_1 survive: d - 1.
    sc = _scenario(["x", "y"], ["r", "s"], ["x + r", "2*x + 2*r + s"])
    model = build_model(sc)
    names = [t.name for t in model.generators if t.origin.startswith("ker J")]
    assert names == ["D", "E_r"]
    for d in (1, 2, 4):
        result = count_invariants(sc, d)
        assert result.upper_bound == d - 1
        (note,) = result.redundancy
        assert (note.constrained, note.complete) == (1, True)


def test_measurement_of_the_unknowns_alone_is_accepted():
    # An odometer reading r beside the camera on the line changes nothing: r is not
    # a function of the catalog, and the clocking angles stay the only invariants.
    sc = _scenario(["x", "y", "z"], ["r"], ["x/(z - r)", "y/(z - r)", "r"])
    for d in (1, 2, 4):
        result = count_invariants(sc, d)
        assert result.upper_bound == d
    # A view that measures the unknowns only sees nothing of the point.
    result = count_invariants(_scenario(["x"], ["r"], ["r"]), 2)
    assert result.upper_bound == 0


def test_point_dependent_condition_is_reported_incomplete_for_few_points(capsys):
    # x + r and s*x: W J_c = (-s, x) depends on the point.  For one point the kernel has
    # x d/dr + s d/ds - x d/dx, which no one-point template describes: the bound 1 is
    # certified (true count 0) and flagged; from two points on the templates are complete.
    sc = _scenario(["x"], ["r", "s"], ["x + r", "s*x"])
    one = count_invariants(sc, 1)
    assert one.upper_bound == 1 and not one.redundancy[0].complete
    assert "may not be tight" in one.redundancy[0].text()
    two = count_invariants(sc, 2)
    assert two.upper_bound == 2 and two.redundancy[0].complete
    # x_1 - x_2 and x_1 / x_2 are measured, so the 2 is the true count.


def test_templates_of_the_presets_are_unchanged_in_name_kind_and_order():
    model = build_model(get_preset("line"))
    assert [(t.name, t.kind) for t in model.generators] == [
        ("D", LOCAL),
        ("E_r", GLOBAL),
        ("d/dr", GLOBAL),
    ]
    D = model.generators[0].derivation
    assert D.coefficients == {x: x, y: y, z: z - r}
    assert model.redundancy == ()


coefficient = st.integers(-3, 3)


@st.composite
def small_models(draw):
    """Linear-fractional measurements of (x, y, z) with unknowns r, s; rows possibly repeated."""
    gens = [x, y, z, r, s, sympy.Integer(1)]
    k = draw(st.integers(1, 4))
    rows = []
    for _ in range(k):
        if rows and draw(st.booleans()):
            rows.append(draw(st.sampled_from(rows)) * draw(st.sampled_from([1, 2, -1])))
            continue
        num = sum(draw(coefficient) * g for g in gens)
        den = sum(draw(coefficient) * g for g in gens) or sympy.Integer(1)
        rows.append(num / den)
    return rows


def _rank_at(rows, values):
    subs = [[e.subs(values) for e in row] for row in rows]
    if any(not e.is_finite for row in subs for e in row):
        return 0  # a pole: this point says nothing
    return sympy.Matrix(subs).rank()


big = st.integers(10**5, 10**7)


@settings(max_examples=25, deadline=None)
@given(small_models(), st.lists(st.lists(big, min_size=5, max_size=5), min_size=2, max_size=2))
def test_flint_kernel_rank_and_templates(measurements, points):
    coords, unknowns = (x, y, z), (r, s)
    Jp = [[sympy.diff(m, v) for v in coords] for m in measurements]
    kernel = one_point_kernel(measurements, coords, unknowns)
    # n - rank independent vectors killing J_p: the generic rank is at most kernel.rank;
    # a rank at a point is at most the generic rank, and equal to it at almost every point.
    ranks = [_rank_at(Jp, dict(zip(coords + unknowns, p, strict=True))) for p in points]
    assert max(ranks) == kernel.rank
    assert len(kernel.local) == 3 - kernel.rank
    assert len(kernel.globals_) == 2 - kernel.n_constrained
    # Exact checks through the Derivation class (its own flint code path).
    for vec in kernel.local:
        D = Derivation(dict(zip(coords, vec, strict=True)))
        assert all(D(m) == 0 for m in measurements)
    for _, coeffs in kernel.globals_:
        E = Derivation(coeffs)
        assert all(E(m) == 0 for m in measurements)


@pytest.mark.parametrize(
    "scenario",
    [
        get_preset("fixed-camera-unknown-attitude"),
        _scenario(
            ["x", "y", "z"],
            ["r", "t"],
            [
                "((1 - t**2)*x - 2*t*y)/((1 + t**2)*(z - r))",
                "(2*t*x + (1 - t**2)*y)/((1 + t**2)*(z - r))",
            ],
        ),
    ],
)
def test_flint_brackets_equal_the_derivation_brackets(scenario):
    model = build_model(scenario)
    flint = FlintTemplates(model)
    gens = model.generators
    for i, a in enumerate(gens):
        for b in gens[i + 1 :]:
            forms = flint.bracket(flint.forms(a), flint.forms(b))
            assert flint.derivation(forms, "") == a.derivation.bracket(b.derivation)


def test_global_template_with_coefficients_in_the_unknowns_is_certified_and_rechecks():
    # The product r*s is measured: only the direction s d/ds - r d/dr (times anything in
    # Q(r, s)) keeps it, so the global template has non-constant coefficients on r, s.
    sc = _scenario(["x", "y", "z"], ["r", "s"], ["x/(z - r)", "y/(z - r)", "r*s"])
    model = build_model(sc)
    (E,) = [t for t in model.generators if t.kind == GLOBAL and t.origin.startswith("ker J")]
    assert E.name == "E_s" and E.derivation.coefficient(r) == -r / s
    result = count_invariants(sc, 3)
    assert result.upper_bound == 3  # the clocking angles again
    assert recheck_rank(result) == result.closure.rank
    assert result.redundancy[0].complete
