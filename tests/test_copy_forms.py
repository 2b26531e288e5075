"""Fast exact routes against their plain definitions.

Each route below replaces a slower one with the same value: the copies' forms on a section
composed in flint, the factored form of a root written without factoring again, vectorized
evaluation of polynomials modulo a prime, and the degree of a rational function in flint.
"""

import itertools

import flint
import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from viewinv.errors import ViewinvError
from viewinv.symbolic import get_preset
from viewinv.symbolic.copy_forms import CopyForms, copy_expression, section_form
from viewinv.symbolic.flintfield import flint_context, to_flint
from viewinv.symbolic.generation import _factor_form
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.lower import Copy
from viewinv.symbolic.model import point_symbol
from viewinv.symbolic.modular import evaluate_terms, nullspace_mod, power_table, rref_mod
from viewinv.symbolic.rank import EvaluationError
from viewinv.symbolic.scenario import Candidate, load_scenario, slot_symbol
from viewinv.symbolic.search import rational_degree
from viewinv.symbolic.tower import _content_free, _Factored

CRATERS = "examples/crater-pairs.toml"


@pytest.fixture(scope="module")
def crater3():
    """The crater pairs' invariants at three points (the search's, without the further step)."""
    scenario = load_scenario(CRATERS)
    found = find_invariants(scenario, 3, generate=False, further_seconds=0)
    return found.invariants, scenario.coordinates


def _plain(cand, points, coords, fixed, free):
    expr = copy_expression(cand, points, coords).xreplace(fixed)
    return to_flint(expr, flint_context(free), free)


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_a_copy_on_a_section_is_the_renamed_restricted_form(crater3, data):
    invariants, coords = crater3
    forms = CopyForms(tuple(invariants), coords)
    cand = data.draw(st.sampled_from(invariants))
    d = 4
    points = tuple(data.draw(st.permutations(range(1, d + 1)))[: cand.arity])
    copy = Copy(cand.name, points)
    every = [point_symbol(c, i) for i in range(d) for c in coords]
    fixed = {s: data.draw(st.integers(-3, 3)) for s in every if data.draw(st.booleans())}
    free = [s for s in every if s not in fixed]
    try:
        expected = _plain(cand, points, coords, fixed, free)
    except (ViewinvError, ZeroDivisionError):  # a pole of the copy on this section
        with pytest.raises(ViewinvError):
            forms.on_section(copy, fixed, free)
        return
    got = section_form(forms, copy, fixed, free)
    assert (got.num, got.den) == (expected.num, expected.den)
    # A plain callable takes the sympy route, to the same pair.
    plain = section_form(forms.__call__, copy, fixed, free)
    assert (plain.num, plain.den) == (expected.num, expected.den)


def test_a_copy_coordinate_neither_fixed_nor_free_is_refused():
    x, y = sympy.symbols("x y")
    cand = Candidate("I1", 1, slot_symbol(x, 0) / slot_symbol(y, 0), (), (1,), "test")
    forms = CopyForms((cand,), (x, y))
    with pytest.raises(ViewinvError, match="neither fixed nor free"):
        forms.on_section(Copy("I1", (1,)), {}, [point_symbol(x, 0)])
    with pytest.raises(ViewinvError, match="pole"):
        forms.on_section(Copy("I1", (1,)), {point_symbol(y, 0): 0}, [point_symbol(x, 0)])
    value = forms.on_section(Copy("I1", (1,)), {point_symbol(y, 0): 2}, [point_symbol(x, 0)])
    assert value.to_sympy([point_symbol(x, 0)]) == point_symbol(x, 0) / 2


# ----------------------------------------------------------------------------- factored form

_gens = sympy.symbols("a b c")


@st.composite
def _polynomials(draw):
    terms = draw(
        st.lists(
            st.tuples(st.integers(-4, 4), *(st.integers(0, 2) for _ in _gens)),
            min_size=1,
            max_size=4,
        )
    )
    return sympy.Add(
        *(
            sympy.Rational(c, 3) * sympy.Mul(*(g**e for g, e in zip(_gens, es, strict=True)))
            for c, *es in terms
        )
    )


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(_polynomials(), st.integers(-2, 3)), min_size=1, max_size=3),
    st.fractions(max_denominator=12).filter(bool),
)
def test_the_factored_form_is_what_sympy_factor_writes(parts, constant):
    # Factor with flint (as the root search does), then write the product both ways.  Flint's
    # order of the generators is not sympy's (c first): its monic factors can have a negative
    # leading coefficient in sympy's order.
    order = (_gens[2], _gens[0], _gens[1])
    ctx = flint_context(order)
    const = sympy.Rational(constant.numerator, constant.denominator)
    powers: dict = {}
    for poly, e in parts:
        value = to_flint(poly, ctx, order)
        if value.is_zero() or e == 0:
            continue
        c, factors = value.num.factor()
        const *= sympy.Rational(int(c.p), int(c.q)) ** e
        for g, k in factors:
            key = str(g)
            powers[key] = (g, powers.get(key, (g, 0))[1] + int(k) * e)
    listed = [
        (sympy.Poly.from_dict(g.to_dict(), *order).as_expr(), e) for g, e in powers.values() if e
    ]
    expected = sympy.factor(const * sympy.Mul(*(g**e for g, e in listed)))
    assert _factor_form(const, listed) == expected


def test_the_factored_form_of_zero_is_zero():
    x = sympy.Symbol("x")
    assert _factor_form(0, [(x, 1)]) == 0 == sympy.factor(0 * x)
    assert _factor_form(sympy.Rational(-3, 2), []) == sympy.Rational(-3, 2)


# ----------------------------------------------------------------------------- modular evaluation


def _term_by_term(terms, table, p):
    total = np.zeros(table[0].shape[0], dtype=np.int64)
    for exps, cp, cq in terms:
        acc = np.full(total.shape, cp * pow(cq, -1, p) % p, dtype=np.int64)
        for g, e in enumerate(exps):
            if e:
                acc = acc * table[e][:, g] % p
        total = (total + acc) % p
    return total


@settings(max_examples=60, deadline=None)
@given(data=st.data(), block=st.sampled_from([1, 7, 1 << 20]))
def test_vectorized_evaluation_is_term_by_term(data, block, monkeypatch_module):
    p = 2147483629
    n_gens = data.draw(st.integers(0, 4))
    n_rows = data.draw(st.integers(1, 9))
    top = data.draw(st.integers(0, 3))
    terms = data.draw(
        st.lists(
            st.tuples(
                st.tuples(*(st.integers(0, top) for _ in range(n_gens))),
                st.integers(-(10**30), 10**30),
                st.integers(1, 10**6),
            ),
            max_size=12,
        )
    )
    values = np.array(
        data.draw(
            st.lists(
                st.lists(st.integers(0, p - 1), min_size=n_gens, max_size=n_gens),
                min_size=n_rows,
                max_size=n_rows,
            )
        ),
        dtype=np.int64,
    ).reshape(n_rows, n_gens)
    table = power_table(values, top, p)
    monkeypatch_module.setattr("viewinv.symbolic.modular._TERM_BLOCK", block)
    assert np.array_equal(evaluate_terms(terms, table, p), _term_by_term(terms, table, p))


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as mp:
        yield mp


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 7), st.integers(1, 7), st.integers(0, 3), st.data())
def test_null_spaces_and_echelon_forms_read_from_flint_in_bulk(nrows, ncols, repeats, data):
    p = 101
    rows = [data.draw(st.lists(st.integers(0, p - 1), min_size=ncols, max_size=ncols))]
    for _ in range(nrows - 1):
        rows.append(
            rows[0]
            if data.draw(st.integers(0, 3)) < repeats
            else data.draw(st.lists(st.integers(0, p - 1), min_size=ncols, max_size=ncols))
        )
    a = np.array(rows, dtype=np.int64)
    matrix = flint.nmod_mat(rows, p)
    reduced, rank = matrix.rref()
    expected = [[int(reduced[r, c]) for c in range(ncols)] for r in range(rank)]
    got, pivots = rref_mod(a, p)
    assert got.tolist() == expected
    assert pivots == [next(c for c in range(ncols) if row[c]) for row in expected]
    null = nullspace_mod(a, p)
    assert null.shape == (ncols - rank, ncols)
    assert not (a @ null.T % p).any()
    assert null.shape[0] == 0 or rref_mod(null, p)[0].tolist() == null.tolist()


def test_a_coefficient_denominator_divisible_by_the_prime_is_refused():
    table = power_table(np.array([[2]], dtype=np.int64), 1, 7)
    with pytest.raises(EvaluationError, match="vanishes mod 7"):
        evaluate_terms([((1,), 1, 14)], table, 7)


# ----------------------------------------------------------------------------- factored values


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(_polynomials().filter(lambda p: p != 0), st.integers(-2, 2)),
        min_size=1,
        max_size=4,
    ),
    st.data(),
)
def test_factored_values_are_the_rational_functions(parts, data):
    # A sum of products of powers, with factors shared between terms, walked both ways.
    ctx = flint_context(_gens)
    terms = []
    for poly, e in parts:
        other = data.draw(st.sampled_from([p for p, _ in parts]))
        terms.append(
            data.draw(st.integers(-3, 3)) * poly**e * other ** data.draw(st.integers(0, 2))
        )
    expr = sympy.Add(*terms)
    field = _Factored(ctx)
    values = {g: field.of_poly(x) for g, x in zip(_gens, ctx.gens(), strict=True)}
    try:
        expected = to_flint(expr, ctx, _gens)
    except ZeroDivisionError:
        with pytest.raises(ZeroDivisionError):
            field.walk(expr, values, {})
        return
    value = field.walk(expr, values, {})
    assert (value[0] == 0) == expected.is_zero()
    got = field.rational(value)
    assert (got.num, got.den) == (expected.num, expected.den)
    # Factored by flint, the same function.
    again = field.rational(field.of_rational(expected))
    assert (again.num, again.den) == (expected.num, expected.den)


class _Probe:
    """A probe point of the tower's solver: zero on polynomials divisible by ``a - 1``."""

    def at(self, f):
        return f(flint.fmpq(1), flint.fmpq(2), flint.fmpq(3))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(_polynomials(), st.integers(1, 2)), min_size=1, max_size=4), st.data())
def test_content_free_factors_only_the_content(parts, data):
    # The definition: keep the irreducible factors that involve an open coordinate or vanish at
    # the probe, from a factorization of the whole polynomial.
    ctx = flint_context(_gens)
    poly = ctx.constant(data.draw(st.integers(1, 5)))
    for p, e in parts:
        value = to_flint(p, ctx, _gens).num
        if not value.is_zero():
            poly *= value**e
    poly *= (ctx.gens()[0] - 1) ** data.draw(st.integers(0, 1))  # a content factor at the probe
    open_ = data.draw(st.sampled_from([[1], [2], [1, 2]]))
    assume_open = any(int(poly.degrees()[j]) for j in open_)
    if not assume_open:
        return
    expected = ctx.constant(1)
    for f, e in poly.factor()[1]:
        if any(int(f.degrees()[j]) for j in open_) or _Probe().at(f) == 0:
            expected *= f ** int(e)
    assert _content_free(poly, open_, ctx, _Probe()) == expected


# ----------------------------------------------------------------------------- degrees


@pytest.mark.parametrize(
    ("text", "degree"),
    [
        ("x/y", 1),
        ("(x**2 - y**2)/(x - y)", 1),  # reduced first: x + y
        ("x**3*y + 1", 4),
        ("1/(x**2*y**3 + x)", 5),
        ("7", 0),
        ("0", 0),
    ],
)
def test_rational_degree_of_the_reduced_form(text, degree):
    assert rational_degree(sympy.sympify(text)) == degree


def test_rational_degree_of_a_non_rational_expression_falls_back_to_sympy():
    x = sympy.Symbol("x")
    with pytest.raises(sympy.PolynomialError):
        rational_degree(sympy.sqrt(x) + x)


def test_rational_degree_matches_sympys_on_the_line_invariants():
    found = find_invariants(get_preset("line"), 2, generate=False)
    for cand in found.invariants:
        num, den = sympy.fraction(sympy.cancel(sympy.together(cand.catalog)))
        gens = sorted(cand.catalog.free_symbols, key=str)
        expected = max(sympy.Poly(num, *gens).total_degree(), sympy.Poly(den, *gens).total_degree())
        assert rational_degree(cand.catalog) == expected


def test_the_slot_forms_are_built_once_per_invariant():
    x = sympy.Symbol("x")
    cand = Candidate("I1", 2, slot_symbol(x, 0) - slot_symbol(x, 1), (), (1, 2), "test")
    forms = CopyForms((cand,), (x,))
    free = [point_symbol(x, i) for i in range(3)]
    for points in itertools.permutations(range(1, 4), 2):
        value = forms.on_section(Copy("I1", points), {}, free)
        assert value.to_sympy(free) == free[points[0] - 1] - free[points[1] - 1]
