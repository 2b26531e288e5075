"""Equivalences of a cross-section by chains of constant unknowns (symbolic/chains.py).

Crater pairs on the diagonal section: the 24 signed permutations of the axes (modulo the
overall sign), each re-checked, pairwise distinct and closed under composition at a rational
point (plain sympy); the swap of axes 1 and 3 as two constant homographies, against the model's
measurements on a general conic; wrong images and a degenerate stage refused; points on a line
under an unknown affine map: only the identity on x_1 = 0, x_2 = 1, and x -> +-x, +-2x on x_1 = 0.
"""

import random

import pytest
import sympy

from viewinv.errors import ViewinvError
from viewinv.symbolic.chains import ChainEquivalence, chain_equivalences, check_chain
from viewinv.symbolic.model import unexpanded_model
from viewinv.symbolic.scenario import load_scenario

CRATERS = "examples/crater-pairs.toml"
S = sympy.Symbol
HS = sympy.symbols("h1:9")
#: The diagonal section: conic 1 is Q = -I (-x^2 - y^2 = 1), conic 2 diagonal, conic 3 free.
FIXED = {S(k): v for k, v in dict(A_1=-1, B_1=0, C_1=-1, D_1=0, E_1=0, B_2=0, D_2=0, E_2=0).items()}
FREE = [S(n) for n in ("A_2", "C_2", "A_3", "B_3", "C_3", "D_3", "E_3")]
G1 = (1, 0, -1, 0, 1, 0, 0, 0)  # [[1, 0, -1], [0, 1, 0], [0, 0, 1]]
G2 = (0, 0, 1, 0, 1, 0, 1, 0)  # [[0, 0, 1], [0, 1, 0], [1, 0, 1]]


@pytest.fixture(scope="module")
def crater():
    return unexpanded_model(load_scenario(CRATERS))


@pytest.fixture(scope="module")
def found(crater):
    return chain_equivalences(crater, 3, FIXED, FREE)


def _stage(values):
    return tuple((h, sympy.Integer(v)) for h, v in zip(HS, values, strict=True))


def _at(eq, point):
    return tuple(sympy.sympify(e).xreplace(point) for _, e in eq.image)


def _random_point(rng):
    return {z: sympy.Rational(rng.randint(2, 40), rng.randint(1, 9)) for z in FREE}


def test_the_diagonal_section_has_the_24_signed_permutations(crater, found):
    assert len(found) == 24
    assert [e for _, e in found[0].image] == FREE  # the identity first
    assert all(check_chain(eq, crater, 3, FIXED, FREE) for eq in found)
    point = _random_point(random.Random(3))
    values = [_at(eq, point) for eq in found]
    assert len(set(values)) == 24  # pairwise distinct
    # 8 keep the axes 1, 2 (sign changes, and the swap of x and y), 16 move the third one.
    assert sum(len(eq.stages) == 1 for eq in found) == 8


def test_the_24_are_closed_under_composition_at_a_rational_point(found):
    point = _random_point(random.Random(7))
    values = {_at(eq, point): k for k, eq in enumerate(found)}
    for b in found:
        moved = dict(zip(FREE, _at(b, point), strict=True))
        for a in found:
            assert _at(a, moved) in values


def test_the_swap_of_axes_1_and_3_is_two_constant_homographies(crater, found):
    view = crater.scenario.views[0]
    a, b, c, d, e = crater.coordinates

    def seen(q, g):
        sub = {**dict(zip((a, b, c, d, e), q, strict=True)), **dict(zip(HS, g, strict=True))}
        return [sympy.cancel(m.xreplace(sub)) for m in view.measurements]

    swapped = seen(seen((a, b, c, d, e), G1), G2)
    expected = (1 / a, -e / a, -c / a, -d / a, -b / a)
    assert [sympy.cancel(x - y) for x, y in zip(swapped, expected, strict=True)] == [0] * 5
    on_section = {
        S(f"{x}_{i}"): y.xreplace({v: S(f"{v}_{i}") for v in (a, b, c, d, e)})
        for i in (2, 3)
        for x, y in zip("ABCDE", expected, strict=True)
    }
    eq = ChainEquivalence(0, (_stage(G1), _stage(G2)), tuple((z, on_section[z]) for z in FREE))
    assert check_chain(eq, crater, 3, FIXED, FREE)
    point = _random_point(random.Random(11))
    assert _at(eq, point) in {_at(f, point) for f in found}
    assert eq.to_json()["stages"][1] == {f"h{k + 1}": str(v) for k, v in enumerate(G2)}
    assert eq.to_json()["view"] == 1 and eq.to_json()["image"]["B_3"] == "-E_3/A_3"


def test_a_wrong_image_is_refused(crater, found):
    eq = found[-1]
    image = list(eq.image)
    image[0], image[1] = (image[0][0], image[1][1]), (image[1][0], image[0][1])
    assert not check_chain(ChainEquivalence(0, eq.stages, tuple(image)), crater, 3, FIXED, FREE)
    # the right image, but on another section: the swap of x and y does not keep conic 1
    swap = next(f for f in found if f.image[0][1] == S("C_2"))
    assert check_chain(swap, crater, 3, FIXED, FREE)
    assert not check_chain(swap, crater, 3, {**FIXED, S("A_1"): -2}, FREE)
    # an incomplete stage, and a view that does not exist
    short = ChainEquivalence(0, (eq.stages[0][:-1],), eq.image)
    assert not check_chain(short, crater, 3, FIXED, FREE)
    assert not check_chain(ChainEquivalence(1, eq.stages, eq.image), crater, 3, FIXED, FREE)


def test_a_section_that_is_not_a_partition_is_an_error(crater):
    with pytest.raises(ViewinvError):
        chain_equivalences(crater, 3, FIXED, FREE[:-1])
    with pytest.raises(ViewinvError):
        check_chain(ChainEquivalence(0, (), ()), crater, 2, FIXED, FREE)


def _line(tmp_path):
    path = tmp_path / "affine.toml"
    path.write_text(
        'name = "points on a line, unknown affine map"\ncoordinates = ["x"]\npoints = 3\n'
        '[[view]]\nunknowns = ["a", "b"]\nmeasurements = ["a*x + b"]\n'
    )
    return unexpanded_model(load_scenario(path))


def test_points_on_a_line_under_an_affine_map(tmp_path):
    model = _line(tmp_path)
    x1, x2, x3 = sympy.symbols("x_1 x_2 x_3")
    only = chain_equivalences(model, 3, {x1: 0, x2: 1}, [x3])
    assert [eq.image for eq in only] == [((x3, x3),)]
    assert only[0].stages == (((S("a"), 1), (S("b"), 0)),)
    assert [eq.image for eq in chain_equivalences(model, 2, {x1: 0, x2: 1}, [])] == [()]
    flips = chain_equivalences(model, 3, {x1: 0}, [x2, x3])
    # x -> a x with a = 1, -1 (one stage), 2, -2 (u_id changed to a = 2, then a = 1 or -1)
    images = [tuple(e for _, e in eq.image) for eq in flips]
    assert images[:2] == [(x2, x3), (-x2, -x3)]
    assert set(images[2:]) == {(2 * x2, 2 * x3), (-2 * x2, -2 * x3)}
    assert [len(eq.stages) for eq in flips] == [1, 1, 2, 2]


def test_a_stage_with_a_zero_jacobian_is_refused(tmp_path):
    model = _line(tmp_path)
    x1, x2 = sympy.symbols("x_1 x_2")
    a, b = S("a"), S("b")
    # x -> 0 keeps x_1 = 0 and maps x_2 to the constant 0: (b) holds, (c) does not.
    collapse = ChainEquivalence(0, (((a, sympy.Integer(0)), (b, sympy.Integer(0))),), ((x2, 0),))
    assert not check_chain(collapse, model, 2, {x1: 0}, [x2])
    # the same after a regular first stage
    regular = ((a, sympy.Integer(2)), (b, sympy.Integer(0)))
    after = ChainEquivalence(0, (regular, collapse.stages[0]), ((x2, 0),))
    assert not check_chain(after, model, 2, {x1: 0}, [x2])
    doubled = ChainEquivalence(0, (regular,), ((x2, 2 * x2),))
    assert check_chain(doubled, model, 2, {x1: 0}, [x2])
