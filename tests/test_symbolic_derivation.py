"""Lie brackets: antisymmetry, Jacobi identity and the commutator, on random polynomial fields."""

import functools

import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from viewinv.symbolic import Derivation, d_by

X, Y, Z = sympy.symbols("x y z")
VARS = (X, Y, Z)
MONOMIALS = [sympy.Integer(1), X, Y, Z, X * Y, Y * Z, X * Z, X**2, Y**2, Z**2]

small_ints = functools.partial(st.integers, min_value=-3, max_value=3)


@st.composite
def polynomials(draw):
    coeffs = draw(st.lists(small_ints(), min_size=len(MONOMIALS), max_size=len(MONOMIALS)))
    return sum((c * m for c, m in zip(coeffs, MONOMIALS, strict=True)), sympy.Integer(0))


@st.composite
def derivations(draw):
    return Derivation({v: draw(polynomials()) for v in VARS})


fast = settings(max_examples=25, deadline=None)


@fast
@given(derivations(), derivations())
def test_bracket_is_antisymmetric(a, b):
    assert a.bracket(b) == -b.bracket(a)


@fast
@given(derivations(), derivations(), derivations())
def test_bracket_satisfies_jacobi_identity(a, b, c):
    total = a.bracket(b.bracket(c)) + b.bracket(c.bracket(a)) + c.bracket(a.bracket(b))
    assert total.is_zero


@fast
@given(derivations(), derivations(), polynomials())
def test_bracket_is_the_commutator(a, b, f):
    assert a.bracket(b)(f) == sympy.cancel(a(b(f)) - b(a(f)))


@fast
@given(derivations(), polynomials(), polynomials())
def test_derivation_obeys_leibniz_rule(a, f, g):
    assert a(f * g) == sympy.cancel(f * a(g) + g * a(f))


def test_paper_bracket_D_with_d_dr_is_d_dz():
    x, y, z, r = sympy.symbols("x y z r")
    D = Derivation({x: x, y: y, z: z - r}, name="D")
    assert D.bracket(d_by(r)) == d_by(z)  # Eq. 18: [D_i, d/dr] = d/dz_i
    assert D - d_by(z).scale(z - r) == Derivation({x: x, y: y})


def test_zero_coefficients_are_dropped_and_printing_is_stable():
    x, y = sympy.symbols("x y")
    D = Derivation({x: x - x, y: 2 * y})
    assert D.variables == (y,)
    assert str(D) == "2*y*d/dy"
    assert D.latex() == r"2 y \, \frac{\partial}{\partial y}"
