"""The safe parser: exact literals, declared names only, nothing outside the grammar."""

import pytest
import sympy
from hypothesis import example, given, settings
from hypothesis import strategies as st

from viewinv.errors import ScenarioError, TooLargeError, ViewinvError
from viewinv.symbolic import expr as expr_module
from viewinv.symbolic import parse_expression
from viewinv.symbolic.expr import MAX_EXPRESSION_CHARS, expansion_bound, texts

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
        parse("+".join(["x"] * (MAX_EXPRESSION_CHARS // 2 + 1)))


def test_length_alone_is_not_refused():
    # 4000 terms, 44 000 syntax nodes: CPython's own parser stops near 3000 terms at its default
    # recursion limit; the long chain is parsed again with room and built as one sum.
    text = " + ".join(f"x**{k % 5}*y**{k % 7}*z**{k % 3}" for k in range(4000))
    expr = parse(text)
    assert expr.is_Add and len(expr.args) == 5 * 7 * 3  # like terms collected, nothing expanded
    assert expr.subs({x: 1, y: 1, z: 1}) == 4000


@pytest.mark.parametrize(
    ("text", "message"),
    [
        # what an expression expands to is bounded, not its length
        ("(x + y + z + 1)**200", "exponent '200' is larger than the limit 64"),
        ("(x + y + z + 1)**64", "may expand to 47905 terms, more than the limit 20000"),
        ("((x + y + z + 1)**50)**4", "may expand to 1373701 terms, more than the limit 20000"),
        ("*".join(f"(x + y + z + r + {k})" for k in range(40)), "terms, more than the limit 20000"),
        ("((x + y)**8)**8*((z + r)**8)**4", "terms, more than the limit 20000"),
        ("(x + y)**64*(z + r)**64*(x + r)**64*(y + z)**64", "terms, more than the limit 20000"),
        ("(((x + 1)**64)**64)**64", "may have degree up to 262144, more than the limit 256"),
        # numbers: literals, and the powers sympy would compute at once
        ("((((9**64)**64)**64)**64)", "make numbers of 844480 bits, more than the limit 65536"),
        ("x*" + "9" * 1001, "has 1001 digits, more than the limit 1000"),
        ("1e99999999999*x", "number '1e99999999999' has a decimal exponent beyond"),
        # nesting
        ("(x + " * 101 + "x" + ")" * 101, "nested 102 levels deep, more than the limit 100"),
        ("(x*" * 101 + "x" + ")" * 101, "nested 102 levels deep"),
        ("(x + " * 250 + "x" + ")" * 250, "too many nested parentheses"),
    ],
)
def test_hostile_inputs_are_refused_before_any_algebra(text, message):
    with pytest.raises((TooLargeError, ScenarioError), match=r"^test\.toml: ") as info:
        parse(text)
    assert message in str(info.value)


def test_the_time_bound_refuses_a_slow_build(monkeypatch):
    monkeypatch.setattr(expr_module, "MAX_SECONDS", -1.0)
    with pytest.raises(TooLargeError, match=r"building the expression took more than -1 s"):
        parse("x + y")


def test_a_name_may_stand_for_a_tree_and_its_size_counts():
    q = (x + y + z + 1) ** 16  # 969 terms when expanded; q**4 has 47 905
    assert parse_expression("q*x", {"q": q, "x": x}, "w") == q * x
    with pytest.raises(TooLargeError, match="may have degree up to 320"):
        parse_expression("q**20", {"q": q}, "w")
    with pytest.raises(TooLargeError, match="terms, more than the limit 20000"):
        parse_expression("q**4", {"q": q}, "w")
    with pytest.raises(ScenarioError, match="w: not here, because: 'q'"):
        parse_expression("x + q", {"x": x}, "w", refused={"q": "not here, because"})


def test_sums_over_one_denominator_are_bounded_by_its_degree_once():
    # 200 terms over the same denominator: degree 2 + 1, not 200 times the denominator
    text = " + ".join(f"{k}*x**2/(z - r)" for k in range(1, 201))
    assert expansion_bound(parse(text)).total_degree <= 3 + 1
    assert parse(text) == sympy.Integer(20100) * x**2 / (z - r)


def _polynomial_terms(e):
    return len(sympy.Poly(sympy.expand(e), x, y, z, r).terms()) if e != 0 else 0


small_expressions = st.recursive(
    st.sampled_from(["x", "y", "z", "r", "1", "2", "0.5"]),
    lambda inner: st.one_of(
        st.tuples(inner, st.sampled_from([" + ", " - ", "*"]), inner).map(
            lambda t: f"({t[0]}{t[1]}{t[2]})"
        ),
        st.tuples(inner, st.integers(0, 4)).map(lambda t: f"({t[0]})**{t[1]}"),
    ),
    max_leaves=12,
)


@settings(max_examples=150, deadline=None)
@given(small_expressions, st.sampled_from(["", "/(x - y)", "/(x + 1)**2", "/((x - y)*(z + 2))"]))
def test_the_expansion_bound_is_an_upper_bound(text, divisor):
    bound = bound_of(text + divisor)
    value = parse(text + divisor)
    numerator, denominator = sympy.fraction(sympy.cancel(sympy.together(value)))
    degree = sympy.Poly(numerator, x, y, z, r).total_degree() if numerator != 0 else 0
    degree += sympy.Poly(denominator, x, y, z, r).total_degree()
    assert degree <= bound.total_degree
    if not divisor:
        assert _polynomial_terms(value) <= bound.terms


hostile_expressions = st.recursive(
    st.sampled_from(["x", "y", "z", "r", "1", "9", "0.5", "1e300"]),
    lambda inner: st.one_of(
        st.lists(inner, min_size=2, max_size=6).map(lambda t: "(" + " + ".join(t) + ")"),
        st.lists(inner, min_size=2, max_size=6).map(lambda t: "*".join(t)),
        st.tuples(inner, inner).map(lambda t: f"{t[0]}/({t[1]})"),
        st.tuples(inner, st.integers(-64, 64)).map(lambda t: f"({t[0]})**{t[1]}"),
    ),
    max_leaves=40,
)


def bound_of(text):
    import ast

    tree = ast.parse(text, mode="eval")
    return expr_module._Builder(text, NAMES, "w", {}).bound(tree.body)


ALPHABET = "xyzrw0123456789.+-*/()_ ,[]'\":=<>%@!~^&|ij"


@settings(max_examples=400, deadline=None)
@given(st.one_of(st.text(alphabet=ALPHABET, max_size=30), hostile_expressions))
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


def test_nested_powers_of_legal_size_are_built():
    assert parse("(x**2)**3") == x**6
    assert parse("2**64*x") == 2**64 * x  # a constant base adds no degree


def test_count_refuses_a_modulus_that_is_not_a_large_prime():
    from viewinv.symbolic import count_invariants, get_preset

    for bad in (6, 2**61, 2**64 - 1, 3):
        with pytest.raises(ViewinvError, match="prime must be a prime larger than 2\\*\\*31"):
            count_invariants(get_preset("line"), 2, prime=bad)


def test_texts_are_sympys_str_with_shared_parts_printed_once():
    x, y, z = sympy.symbols("x y z")
    shared = (x + 2 * y) ** 3 * (z - sympy.Rational(1, 3)) + x * y
    exprs = [shared / (x - y), -shared * z**2 + 1, sympy.Integer(0), x, shared**2 - shared]
    assert texts(exprs) == [str(e) for e in exprs]
    assert texts([]) == []
    # A Float prints in full at the top only: its text is not shared across levels.
    floats = [x + sympy.Float(1.5), sympy.Float(1.5), x * sympy.Float(1.5) + 1]
    assert texts(floats) == [str(e) for e in floats]
