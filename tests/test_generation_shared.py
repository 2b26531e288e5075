"""Generation when views are measured together (a shared unknown), each certificate re-checked.

``examples/line-two-frames-shared-focal.toml``: two frames on the line at z = 0 and z = 1 by one
camera of unknown focal length f.  By hand, the field is the catalog up to a common scale of
(x, y): z_1, z_2, x_1/y_1, x_2/y_2 and the two-point invariant give x_1 = I2[1] y_1, z_1 = I1[1],
z_2 = I1[2], then y_2 from I3 (whose equation is quadratic in z_2, so point 2's system is
solved block by block), then x_2 = I2[2] y_2, with y_1 kept.  The rewriting is re-checked by
exact substitution in sympy (not flint) and in Fractions; the cross-section certificate of the
two frames as one measurement map by a rank in exact rationals and the kernel vector by hand.
"""

import random
from fractions import Fraction

import flint
import pytest
import sympy
from test_generation import recheck_rewriting
from test_search import check_exactly_with_fractions

from viewinv.symbolic.cross_section import check_relations, cross_section_generation, dominant_view
from viewinv.symbolic.generation import (
    _det,
    _solve_in_blocks,
    _solve_point,
    copy_expression,
    generator_symbol,
)
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.scenario import load_scenario

SHARED = "examples/line-two-frames-shared-focal.toml"


def _off_the_poles(rng):
    """A rational that is not an integer: never on the frames' planes z = 0 and z = 1."""
    return sympy.Rational(3 * rng.randint(-5, 5) + 1, 3)


@pytest.fixture(scope="module", params=[2, 3])
def shared(request):
    return find_invariants(load_scenario(SHARED), request.param)


def test_the_shared_focal_example_generates_by_rational_coordinates(shared):
    d, g = shared.points, shared.generation
    assert (g.generates, g.basis_generates, g.method) == (True, True, "rational coordinates")
    assert shared.count.certified and shared.count.upper_bound == 3 * d - 1
    assert [str(s) for s in g.rewriting.kept] == ["y_1"]
    solved = {str(c): e for c, e in g.rewriting.solved}
    assert len(solved) == 3 * d - 1
    assert (str(solved["x_1"]), str(solved["z_1"]), str(solved["z_2"])) == (
        "I2[1]*y_1",
        "I1[1]",
        "I1[2]",
    )
    # Exact substitution, by sympy: every solved coordinate with the generators replaced by
    # their catalog forms cancels to the coordinate itself.
    forms = dict(g.rewriting.generators)
    for c, e in g.rewriting.solved:
        assert e.free_symbols <= set(forms) | set(g.rewriting.kept)
        assert sympy.cancel(e.xreplace(forms) - c) == 0
    recheck_rewriting(shared, random.Random(17))
    # The generators are invariants of the two frames measured together (random rational
    # catalogs and focal lengths, in Fractions).
    for cand in shared.invariants:
        check_exactly_with_fractions(shared.count.model.scenario, cand, random.Random(3))


def test_views_measured_together_are_one_map_on_the_cross_section():
    """The two frames as one map: 4 dependent measurements per point, dominant onto its image."""
    found = find_invariants(load_scenario(SHARED), 2)
    model = found.count.model
    (view,) = model.scenario.views
    f = sympy.Symbol("f")
    assert len(view.measurements) == 4 and view.unknowns == (f,)
    by_name = {c.name: c for c in found.invariants}

    def expression(k):
        return copy_expression(by_name[k.candidate], k.points, model.coordinates)

    section, copies, witnesses, reason = cross_section_generation(
        model, 2, 5, found.generation.copies, expression, generator_symbol, found.invariants
    )
    assert section is not None, reason
    assert (section.view, section.image_rank, section.measurements) == (0, 6, 8)
    assert section.degree_bound == 1 and check_relations(section)
    assert tuple(copies) == tuple(found.generation.copies) and not witnesses
    # By hand: the map (section, f) -> the 8 measurements has rank 6 (exact rationals at a
    # rational point), and x d/dx + y d/dy - f d/df on every point kills every measurement, so
    # the map of all catalogs and f (7 variables) has rank at most 6: dominant onto its image.
    coords = model.coordinates
    pts = [{c: sympy.Symbol(f"{c}_{i}") for c in coords} for i in (1, 2)]
    meas = [h.xreplace(p) for p in pts for h in view.measurements]
    variables = [*section.free, f]
    rng = random.Random(5)
    at = {**dict(section.fixed), f: sympy.Rational(7, 3)}
    at.update({z: _off_the_poles(rng) for z in section.free})
    jac = sympy.Matrix([[sympy.diff(m, v).xreplace(at) for v in variables] for m in meas])
    assert jac.rank() == 6 < len(meas)
    x, y = sympy.Symbol("x"), sympy.Symbol("y")
    for h in view.measurements:
        assert sympy.cancel(x * sympy.diff(h, x) + y * sympy.diff(h, y) - f * sympy.diff(h, f)) == 0
    # The relations, at rational points of the section (Fractions through sympy numbers).
    for _ in range(3):
        z = {**dict(section.fixed)}
        z.update({s: _off_the_poles(rng) for s in section.free})
        values = {g: e.xreplace(z) for g, e in section.generators}
        for rel in section.relations:
            assert rel.value.xreplace(values) == z[rel.coordinate] ** rel.power


def test_a_section_that_loses_the_image_rank_is_refused():
    """Fixing z_1 as well leaves 5 variables for an image of dimension 6: not dominant."""
    found = find_invariants(load_scenario(SHARED), 2, generate=False)
    model = found.count.model
    assert dominant_view(model, 2, {sympy.Symbol("x_1"): 1}, 0) == (0, 6, 8)
    fixed = {sympy.Symbol("x_1"): 1, sympy.Symbol("z_1"): Fraction(2)}
    assert dominant_view(model, 2, fixed, 0) is None


def test_block_solve_needs_a_triangular_system():
    """z = a then x z**2 = b y: solved block by block; x y = a, x + y = b (a quadratic): refused."""
    names = ["x", "y", "z", "a", "b"]
    ctx = flint.fmpq_mpoly_ctx.get(names, "lex")
    x, y, z, a, b = ctx.gens()
    assert _solve_point([z - a, x * z**2 - b * y], ["x", "z"]) is None  # not jointly linear
    solved, dets = _solve_in_blocks([z - a, x * z**2 - b * y], ["x", "y", "z"])
    assert sorted(solved) == ["x", "z"] and len(dets) == 2
    # Each determinant, kept as its matrix, has the expanded determinant's value at a point.
    point = [flint.fmpq(v) for v in (2, -3, 5, 7, -1)]
    for det in dets:
        assert det(*point) == _det([list(row) for row in det.rows])(*point) != 0
    sx, sz = solved["x"], solved["z"]
    # By substitution: x = b y / a**2 and z = a.
    assert sx.num * a**2 == b * y * sx.den and sz.num == a * sz.den
    assert _solve_in_blocks([x * y - a, x + y - b], ["x", "y"]) is None
