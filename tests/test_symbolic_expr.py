"""The safe parser: exact literals, declared names only, nothing outside the grammar."""

import pytest
import sympy
from hypothesis import example, given, settings
from hypothesis import strategies as st

from viewinv.errors import ScenarioError, TooLargeError
from viewinv.symbolic import parse_expression

x, y, z, r = sympy.symbols("x y z r")
NAMES = {"x": x, "y": y, "z": z, "r": r}


def parse(text):
    return parse_expression(text, NAMES, "test.toml: view 1, measurements[0]")


def test_decimals_are_exact_rationals():
    assert parse("0.1*x") == sympy.Rational(1, 10) * x
    assert parse("1e-3") == sympy.Rational(1, 1000)
    assert parse("x/(z - r)") == x / (z - r)
    assert parse("x**-2") == x**-2
    assert parse("-(x + 1_000)") == -(x + 1000)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("sin(x)", "function calls are not allowed: 'sin(x)'"),
        ("sqrt(x)", "function calls are not allowed"),
        ("__import__('os').system('true')", "function calls are not allowed"),
        ("x.real", "not allowed in an expression: 'x.real'"),
        ("x[0]", "not allowed in an expression"),
        ("w + 1", "undeclared name (declared: r, x, y, z): 'w'"),
        ("x**10**10", "exponent must be an integer literal: '10**10'"),
        ("x**0.5", "exponent must be an integer literal: '0.5'"),
        ("x**y", "exponent must be an integer literal: 'y'"),
        ("x if y else z", "not allowed in an expression"),
        ("lambda: 1", "not allowed in an expression"),
        ("x < y", "not allowed in an expression"),
        ("x // y", "operator not allowed"),
        ("x % y", "operator not allowed"),
        ("'x'", "only integer and decimal numbers are allowed"),
        ("True", "only integer and decimal numbers are allowed"),
        ("1j", "only integer and decimal numbers are allowed"),
        ("x/0", "division by zero"),
        ("", "empty expression"),
        ("x +", "not a valid expression"),
        ("(x := 1)", "not allowed in an expression"),
        ("[x for x in y]", "not allowed in an expression"),
    ],
)
def test_rejects_text_outside_the_grammar_with_place_and_text(text, message):
    with pytest.raises(ScenarioError, match=r"^test\.toml: view 1, measurements\[0\]: ") as info:
        parse(text)
    assert message in str(info.value)


def test_huge_inputs_are_refused_up_front():
    with pytest.raises(TooLargeError, match="exponent '1000' is larger than the limit 64"):
        parse("x**1000")
    with pytest.raises(TooLargeError, match="characters, more than the limit"):
        parse("+".join(["x"] * 2000))
    with pytest.raises(TooLargeError, match="syntax nodes"):
        parse("+".join(["x"] * 300))


ALPHABET = "xyzrw0123456789.+-*/()_ ,[]'\":=<>%@!~^&|ij"


@settings(max_examples=400, deadline=None)
@given(st.text(alphabet=ALPHABET, max_size=30))
@example("x**10**10")
@example("().__class__")
@example("x(1)")
def test_any_text_either_parses_to_declared_symbols_or_is_refused(text):
    try:
        expr = parse(text)
    except (ScenarioError, TooLargeError) as exc:
        assert str(exc).startswith("test.toml: view 1, measurements[0]: ")
        return
    assert isinstance(expr, sympy.Expr)
    assert expr.free_symbols <= set(NAMES.values())
    assert not expr.atoms(sympy.Function)
    assert all(a.is_Rational for a in expr.atoms(sympy.Number))


def test_nested_powers_and_huge_literals_are_refused_before_any_algebra():
    with pytest.raises(
        TooLargeError, match=r"may have degree up to 262144, more than the limit 256"
    ):
        parse("(((x+1)**64)**64)**64")
    with pytest.raises(
        TooLargeError, match=r"number '1e99999999999' has a decimal exponent beyond"
    ):
        parse("1e99999999999*x")
    assert parse("(x**2)**3") == x**6
    assert parse("2**64*x") == 2**64 * x  # a constant base adds no degree


def test_count_refuses_a_modulus_that_is_not_a_large_prime():
    from viewinv.symbolic import count_invariants, get_preset

    for bad in (6, 2**61, 2**64 - 1, 3):
        with pytest.raises(ValueError, match="prime must be a prime larger than 2\\*\\*31"):
            count_invariants(get_preset("line"), 2, prime=bad)
