"""Fibre witnesses (symbolic/fibre.py), each re-checked by an independent route.

The crater rims at d = 3: the set the search proves (nine copies) does not
give ``J / T123**2``, with ``J = tr(adj(Q3) Q2 adj(Q1) Q2)`` and ``T123`` the
mixed coefficient of ``det(s Q1 + t Q2 + u Q3)``, written here from the
conic matrices.  A witness is re-checked with plain sympy: the catalog forms
by Rational substitution, the candidate through the 3x3 matrices at the two
catalogs (``Matrix.adjugate``, ``trace``, ``det``); its completeness (the
set's differential on the tangent space of the pairs reaches the count) by
sympy's factors, derivatives and exact rational ranks.  Candidates in the
field, and sets without the factor structure, give None.
"""

import pytest
import sympy

from viewinv.errors import ViewinvError
from viewinv.symbolic.fibre import FibreWitness, fibre_search, fibre_witness
from viewinv.symbolic.generation import copy_expression
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.model import point_symbol
from viewinv.symbolic.scenario import load_scenario

CRATERS = "examples/crater-pairs.toml"
HALF = sympy.Rational(1, 2)


def conic(a, b, c, d, e):
    return sympy.Matrix(
        [[a, HALF * b, HALF * d], [HALF * b, c, HALF * e], [HALF * d, HALF * e, -1]]
    )


def j_over_t_squared(q1, q2, q3):
    """``tr(adj(Q3) Q2 adj(Q1) Q2) / T123**2``, from three conic matrices."""
    s, t, u = sympy.symbols("s t u")
    t123 = sympy.Poly((s * q1 + t * q2 + u * q3).det(), s, t, u).coeff_monomial(s * t * u)
    return (q3.adjugate() * q2 * q1.adjugate() * q2).trace() / t123**2


@pytest.fixture(scope="module")
def crater3():
    found = find_invariants(load_scenario(CRATERS), 3, further_seconds=0)  # the roots only
    coords = found.count.model.coordinates
    by_name = {c.name: c for c in found.all_invariants}
    exprs = [copy_expression(by_name[k.candidate], k.points, coords) for k in found.copies]
    points = tuple(tuple(point_symbol(c, i) for c in coords) for i in range(3))
    assert found.count.certified
    return exprs, points, found.count.upper_bound


def _rational(v):
    return sympy.Rational(v.numerator, v.denominator)


def recheck(witness: FibreWitness, exprs, points, candidate_at) -> None:
    """The witness by plain sympy: each copy's value at both catalogs, the candidate's two."""
    assert witness.catalog_a != witness.catalog_b
    moved = witness.moved_point - 1
    for i, (pa, pb) in enumerate(zip(witness.catalog_a, witness.catalog_b, strict=True)):
        assert (pa == pb) == (i != moved)
    at = [
        {
            s: _rational(v)
            for p, vals in zip(points, cat, strict=True)
            for s, v in zip(p, vals, strict=True)
        }
        for cat in (witness.catalog_a, witness.catalog_b)
    ]
    for expr, value in zip(exprs, witness.set_values, strict=True):
        num, den = sympy.fraction(sympy.together(expr))
        for sub in at:
            assert den.xreplace(sub) != 0
            assert num.xreplace(sub) / den.xreplace(sub) == _rational(value)
    values = [
        candidate_at([[_rational(v) for v in p] for p in cat])
        for cat in (witness.catalog_a, witness.catalog_b)
    ]
    assert values == [_rational(witness.value_a), _rational(witness.value_b)]
    assert values[0] != values[1]


def crater_candidate_at(catalog):
    return j_over_t_squared(*(conic(*p) for p in catalog[:3]))


def recheck_tangent_rank(witness: FibreWitness, exprs, points) -> int:
    """The rank of the set's differential on the tangent space of the pairs, by plain sympy.

    The factors by sympy's ``factor_list``; the pairs' equations
    ``f(a) - f(a with point k from b_k)`` for those moving with point ``k``,
    their Jacobian (of full row rank: the variety is smooth there) and its
    null space; the set's Jacobian at ``a`` by ``diff``; exact rational
    matrices throughout.
    """
    factors: list = []
    for expr in exprs:
        for part in sympy.fraction(sympy.together(expr)):
            for f, _ in sympy.factor_list(part)[1]:
                if not any(sympy.expand(f - g) == 0 or sympy.expand(f + g) == 0 for g in factors):
                    factors.append(f)
    k = witness.moved_point - 1
    b_k = sympy.symbols(f"b0:{len(points[k])}")
    symbols = [s for p in points for s in p]
    at_a = {
        s: _rational(v)
        for p, vals in zip(points, witness.catalog_a, strict=True)
        for s, v in zip(p, vals, strict=True)
    }
    at_pair = {**at_a, **{b: _rational(v) for b, v in zip(b_k, witness.catalog_b[k], strict=True)}}
    moved = [f for f in factors if f.free_symbols & set(points[k])]
    equations = [f - f.xreplace(dict(zip(points[k], b_k, strict=True))) for f in moved]
    jacobian = sympy.Matrix(
        [[sympy.diff(e, v).xreplace(at_pair) for v in (*symbols, *b_k)] for e in equations]
    )
    assert jacobian.rank() == len(equations)
    tangent = sympy.Matrix.hstack(*jacobian.nullspace())[: len(symbols), :]
    differential = sympy.Matrix([[sympy.diff(e, v).xreplace(at_a) for v in symbols] for e in exprs])
    return (differential * tangent).rank()


def test_three_craters_set_does_not_give_j(crater3):
    exprs, points, count = crater3
    assert (len(exprs), count) == (9, 7)
    candidate = j_over_t_squared(*(conic(*p) for p in points))
    witness = fibre_witness(exprs, candidate, points, transcendence_bound=count)
    assert witness is not None and witness.moved_point == 3
    recheck(witness, exprs, points, crater_candidate_at)
    assert witness.complete and witness.tangent_rank == count
    assert recheck_tangent_rank(witness, exprs, points) == count
    data = witness.to_json()
    assert data["value_a"] != data["value_b"] and len(data["catalog_a"]) == 3
    assert (data["complete"], data["transcendence_bound"]) == (True, 7)


def test_without_the_count_the_witness_is_not_complete(crater3):
    """Nine expressions of transcendence degree 7: the default bound (9) is not reached."""
    exprs, points, _ = crater3
    candidate = j_over_t_squared(*(conic(*p) for p in points))
    witness = fibre_witness(exprs, candidate, points)
    assert witness is not None and witness.tangent_rank == 7 and not witness.complete


def test_the_hand_witness_passes_the_independent_check(crater3):
    """The coordinator's pair (point 3 from (p, q, r) = (1, 1, 6) and (2, 3, 5)) passes the same check."""
    exprs, points, _ = crater3

    def point3(p, q, r):
        return (sympy.Rational(-27, 11), 2 * p, 3, 2 * q, 2 * r)

    fixed = ((-1, 0, -1, 0, 0), (sympy.Rational(13, 11), 0, 2, 0, 0))
    a, b = (*fixed, point3(1, 1, 6)), (*fixed, point3(2, 3, 5))
    subs = [
        {
            s: sympy.Rational(v)
            for p, vals in zip(points, cat, strict=True)
            for s, v in zip(p, vals, strict=True)
        }
        for cat in (a, b)
    ]
    for expr in exprs:
        assert expr.xreplace(subs[0]) == expr.xreplace(subs[1])
    assert crater_candidate_at(a) != crater_candidate_at(b)


def test_candidates_in_the_field_give_none(crater3):
    exprs, points, _ = crater3
    for candidate in (exprs[0], exprs[0] * exprs[6] / exprs[7], exprs[8] ** 2 + exprs[1]):
        search = fibre_search(exprs, candidate, points, max_tries=20)
        assert search.witness is None
        assert len(search.reasons) == 3


x1, y1, x2, y2 = sympy.symbols("x_1 y_1 x_2 y_2")
PLANE = ((x1, y1), (x2, y2))


def test_no_factor_structure_gives_none_with_reasons():
    """A factor of degree 4 in every point: each point is given up, and says why."""
    search = fibre_search([x1**4 + y1 + x2**4 * y2 + 1], x1, PLANE)
    assert search.witness is None
    assert search.reasons == (
        "point 2: the candidate does not involve it",
        "point 1: a factor of the set has degree 4 > 3 in it",
    )


def test_two_quadratic_conditions_are_beyond_the_search():
    """Two cubic factors in the one point: two quadratic conditions, the limit says so."""
    x, y, z = sympy.symbols("x_1 y_1 z_1")
    search = fibre_search([x**3 + y * z + 1, y**3 + x * z + 2], x, ((x, y, z),))
    assert search.witness is None
    assert search.reasons == (
        "point 1: 2 quadratic conditions remain, not multiples of one another (one is solved)",
    )


def test_a_factor_equal_only_by_accident_is_not_a_witness():
    """``x_1`` is ``(x_1 y_1) / y_1``: the factors ``x_1`` and ``y_1`` pin the move to 0."""
    search = fibre_search([x1 * y1, y1], x1, PLANE)
    assert search.witness is None
    assert "only w = 0" in search.reasons[-1]


def test_a_linear_set_misses_a_second_coordinate():
    """The set ``{x_1 + y_1}`` does not give ``x_1``: a move along ``(1, -1)``."""
    witness = fibre_witness([x1 + y1], x1, PLANE)
    assert witness is not None and witness.complete  # one expression, rank 1

    def at(cat):
        return cat[0][0]

    recheck(witness, [x1 + y1], PLANE, at)


def test_every_witness_of_several_seeds_passes_the_independent_check(crater3):
    exprs, points, count = crater3
    candidate = j_over_t_squared(*(conic(*p) for p in points))
    found = [
        fibre_witness(exprs, candidate, points, seed=seed, max_tries=20, transcendence_bound=count)
        for seed in range(1, 6)
    ]
    witnesses = [w for w in found if w is not None]
    assert len(witnesses) >= 3  # the search is random; most seeds find one
    for witness in witnesses:
        recheck(witness, exprs, points, crater_candidate_at)
        assert witness.tangent_rank is None or witness.tangent_rank <= count


def test_an_expression_that_is_not_rational_is_refused():
    with pytest.raises(ViewinvError, match=r"not a rational function: sqrt\(x_1\)"):
        fibre_search([x1 + y1], sympy.sqrt(x1), PLANE)
    with pytest.raises(ViewinvError, match="symbol z is not among the points' coordinates"):
        fibre_search([x1 + sympy.Symbol("z")], x1, PLANE)
