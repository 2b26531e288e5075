"""Exact ranks: block structure, symbolic cross-check and the closure's bound."""

import functools
import random

import flint
import pytest
import sympy
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from viewinv.errors import ViewinvError
from viewinv.symbolic import (
    PRIME,
    Derivation,
    build_model,
    count_invariants,
    get_preset,
    lie_closure,
    scenario_from_dict,
    symbolic_rank,
)
from viewinv.symbolic.closure import EvaluationPoint, IncrementalRank, _Columns, columns_rank
from viewinv.symbolic.count import instance_derivations
from viewinv.symbolic.flintfield import FlintRational, flint_context, primitive_scale, to_flint
from viewinv.symbolic.model import GLOBAL, LOCAL
from viewinv.symbolic.rank import (
    CompiledRational,
    block_rank,
    dense_rank,
    flint_at,
    residues_on_grid,
)

residues = functools.partial(st.integers, min_value=0, max_value=6)
P_SMALL = 7  # a tiny prime makes rank drops (and so the reduction step) common


@st.composite
def block_matrices(draw):
    d = draw(st.integers(1, 4))
    n = draw(st.integers(1, 3))
    a = draw(st.integers(0, 3))
    b = draw(st.integers(0, 3))
    s = draw(st.integers(0, 2))
    locs = [[[draw(residues()) for _ in range(a)] for _ in range(n)] for _ in range(d)]
    globs = [[[draw(residues()) for _ in range(b)] for _ in range(n)] for _ in range(d)]
    shared = [[draw(residues()) for _ in range(b)] for _ in range(s)]
    return d, n, a, b, locs, globs, shared


def _assemble(d, n, a, b, locs, globs, shared):
    rows = []
    for i in range(d):
        for r in range(n):
            row = [0] * (a * d) + list(globs[i][r])
            row[i * a : (i + 1) * a] = locs[i][r]
            rows.append(row)
    rows.extend([0] * (a * d) + list(s) for s in shared)
    return rows


@settings(max_examples=200, deadline=None)
@given(block_matrices())
@example(
    (
        2,
        3,
        0,
        2,
        [[[], [], []], [[], [], []]],
        [[[1, 0], [0, 1], [0, 0]], [[1, 0], [0, 1], [0, 0]]],
        [],
    )
)
def test_block_rank_equals_dense_rank_of_assembled_matrix(data):
    d, n, a, b, locs, globs, shared = data
    rows = _assemble(*data)
    if not rows or not rows[0]:
        return
    loc_arg = locs if a else [[] for _ in range(d)]
    glob_arg = globs if b else [[[] for _ in range(n)] for _ in range(d)]
    assert block_rank(loc_arg, glob_arg, shared if b else [], P_SMALL) == dense_rank(rows, P_SMALL)


@st.composite
def template_columns(draw):
    """A sequence of evaluated templates, local or global, for ``d`` points (tiny prime)."""
    d = draw(st.integers(1, 4))
    n_p = draw(st.integers(1, 3))
    n_u = draw(st.integers(0, 2))
    out = []
    for _ in range(draw(st.integers(1, 9))):
        kind = draw(st.sampled_from([LOCAL, GLOBAL]))
        per_point = [[draw(residues()) for _ in range(n_p)] for _ in range(d)]
        shared = [draw(residues()) for _ in range(n_u)] if kind == GLOBAL else []
        out.append((kind, _Columns(per_point, shared)))
    return d, n_p, n_u, out


@settings(max_examples=300, deadline=None)
@given(template_columns())
def test_the_incremental_rank_keeps_exactly_the_templates_that_raise_the_block_rank(data):
    d, n_p, n_u, columns = data
    point = EvaluationPoint(P_SMALL, 0, tuple((0,) * n_p for _ in range(d)), (0,) * n_u)
    tracker = IncrementalRank(n_p, n_u, d, P_SMALL)
    kept = []
    for kind, col in columns:
        raised = columns_rank([*kept, (kind, col)], n_p, n_u, point) > tracker.rank
        assert tracker.add(kind, col) == raised
        if raised:
            kept.append((kind, col))
        assert tracker.rank == columns_rank(kept, n_p, n_u, point)


def test_symbolic_rank_over_fraction_field_matches_closure_for_small_d():
    """The exact rank over Q(x_1, ..., r) equals the evaluated rank (line, d = 1, 2)."""
    for d in (1, 2):
        result = count_invariants(get_preset("line"), d)
        variables, ders = instance_derivations(result)
        columns = [[coeffs.get(v, 0) for v in variables] for _, coeffs in ders]
        assert symbolic_rank(columns, variables) == result.closure.rank == 2 * d + 1


def test_symbolic_rank_sees_a_rank_drop_that_entries_hide():
    x, y = sympy.symbols("x y")
    # Columns (x, x**2) and (y, x*y) are dependent over Q(x, y): y*(x, x**2) = x*(y, x*y).
    assert symbolic_rank([[x, x**2], [y, x * y]], (x, y)) == 1


def test_compiled_rational_evaluates_exactly_mod_p():
    x, y = sympy.symbols("x y")
    f = CompiledRational.compile(sympy.Rational(1, 3) * x / (y - 2), (x, y))
    value = f.at((5, 7), PRIME)
    assert value * 3 * 5 % PRIME == 5  # 5/(3*5) * 3 * 5 = 5


def test_residues_on_a_grid_are_the_values_at_the_full_points():
    """The fixed generators substituted once: each residue that of :func:`flint_at`, poles None."""
    x, y, z = sympy.symbols("x y z")
    gens = (x, y, z)
    ctx = flint_context(gens)
    values = [to_flint(e, ctx, gens) for e in (x * y / (z - 1), (x + z) ** 2 / 7, y / (x - z))]
    grid = [(a, b) for a in range(-2, 3) for b in range(-2, 3)]
    got = residues_on_grid(values, [None, 3, None], grid)
    for (a, b), residues in zip(grid, got, strict=True):
        if b == 1 or a == b:  # z - 1 or x - z vanishes
            assert residues is None
        else:
            assert residues == tuple(flint_at(v, (a, 3, b)) for v in values)
    assert residues_on_grid([], [None], [(1,)]) == [()]
    with pytest.raises(ViewinvError, match="expected 3 generator values, got 2"):
        residues_on_grid(values, [None, 3], grid)


polynomials = st.lists(
    st.tuples(st.integers(-6, 6), st.integers(1, 4), st.integers(0, 2), st.integers(0, 2)),
    min_size=1,
    max_size=4,
)


@settings(max_examples=200, deadline=None)
@given(st.lists(polynomials, min_size=6, max_size=6))
def test_flint_sums_and_products_are_the_canonical_pairs(parts):
    """Henrici's sum and the cross-cancelled product: the pair ``make`` reduces from scratch."""
    x, y = sympy.symbols("x y")
    gens = (x, y)
    ctx = flint_context(gens)
    f, g, h, k, c, e = (sum(sympy.Rational(p, q) * x**i * y**j for p, q, i, j in t) for t in parts)
    assume(0 not in (g, k, c, e))
    a = to_flint(f / (g * c**2), ctx, gens)
    b = to_flint(h / (k * c * e), ctx, gens)
    for got, num, den in (
        (a + b, a.num * b.den + b.num * a.den, a.den * b.den),
        (a - b, a.num * b.den - b.num * a.den, a.den * b.den),
        (a * b, a.num * b.num, a.den * b.den),
    ):
        want = FlintRational.make(num, den)
        assert (got.num, got.den) == (want.num, want.den)


def test_the_primitive_scale_makes_coprime_integers_with_a_positive_lead():
    x, y = sympy.symbols("x y")
    ctx = flint_context((x, y))
    poly = to_flint(-sympy.Rational(3, 2) * x + sympy.Rational(9, 4) * y, ctx, (x, y)).num
    assert primitive_scale([poly]) == flint.fmpq(-4, 3)  # -2 x ... becomes 2 x - 3 y
    assert primitive_scale([poly * 6]) == flint.fmpq(-2, 9)  # -9 x + 27/2 y
    assert primitive_scale([ctx.constant(0)]) == 1


def test_a_sum_cancels_the_common_factor_of_its_denominators():
    """1/(x y) - 1/(x (x + y)) = 1/(y (x + y)): the numerator x cancels against the shared x."""
    x, y = sympy.symbols("x y")
    ctx = flint_context((x, y))
    got = to_flint(1 / (x * y), ctx, (x, y)) - to_flint(1 / (x * (x + y)), ctx, (x, y))
    assert sympy.expand(got.to_sympy((x, y)).as_numer_denom()[1]) == sympy.expand(y * (x + y))
    assert (got.num, got.den) == (ctx.constant(1), to_flint(y * (x + y), ctx, (x, y)).num)


def _random_polynomial_scenario(rng: random.Random) -> dict:
    """One view, one unknown, two polynomial-ratio measurements of a 3-coordinate point."""
    terms = ["x", "y", "z", "x*y", "y*z", "x*z", "c*x", "c*y", "c*z", "c", "1"]

    def poly():
        chosen = rng.sample(terms, 3)
        return " + ".join(f"{rng.randint(1, 3)}*{t}" for t in chosen)

    return {
        "coordinates": ["x", "y", "z"],
        "view": [
            {
                "unknowns": ["c"],
                "measurements": [f"({poly()})/({poly()})", f"({poly()})/({poly()})"],
            }
        ],
    }


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 3))
def test_closure_never_ranks_below_first_order_span(seed, d):
    try:
        scenario = scenario_from_dict(_random_polynomial_scenario(random.Random(seed)), "random")
        model = build_model(scenario)
    except ValueError:
        assume(False)  # dependent measurements: refused with a message, tested elsewhere
    closure = lie_closure(model, d)
    assert closure.first_order_rank <= closure.rank <= closure.n_variables


def _misuses():
    """Calls of the engine's building blocks with wrong arguments, and the message each gives."""
    x, y = sympy.symbols("x y")
    return [
        (lambda: Derivation({sympy.Integer(2): x}), "derivation variables must be sympy Symbols"),
        (lambda: CompiledRational.compile(x + y, [x]), "has symbols ['y'] outside (x,)"),
        (lambda: CompiledRational.compile(x, [x]).at([1, 2]), "expected 1 values, got 2"),
        (lambda: block_rank([[[1]]], [], [[1]]), "must cover the same points"),
        (lambda: to_flint(sympy.sin(x), flint_context((x,)), (x,)), "not a rational function"),
        (lambda: to_flint(y, flint_context((x,)), (x,)), "symbol y is not among (x,)"),
    ]


@pytest.mark.parametrize("k", range(len(_misuses())))
def test_misused_building_blocks_raise_viewinv_errors_naming_the_problem(k):
    call, message = _misuses()[k]
    with pytest.raises(ViewinvError) as info:
        call()
    assert message in str(info.value)
