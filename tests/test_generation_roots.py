"""The linear algebra of root witnesses, against independent routes (brute force, sympy's GF(p))."""

import itertools
import random

import pytest
import sympy
from sympy import GF
from sympy.polys.matrices import DomainMatrix

from viewinv.symbolic.generation import (
    _combine,
    _factors,
    _in_span,
    _kernel_mod,
    _lowest_lift,
    _root_degree,
    _span,
    _square_class,
)


@pytest.mark.parametrize("p", [2, 3, 5])
def test_kernel_mod_is_the_left_null_space_over_gf_p(p):
    rng = random.Random(p)
    for _ in range(300):
        n, m = rng.randint(1, 6), rng.randint(1, 6)
        rows = [[rng.randint(-4, 4) for _ in range(m)] for _ in range(n)]
        kernel = _kernel_mod(rows, p)
        for v in kernel:
            assert all(sum(v[i] * rows[i][c] for i in range(n)) % p == 0 for c in range(m))
        rank = DomainMatrix([[GF(p)(x) for x in r] for r in rows], (n, m), GF(p)).rank()
        assert len(kernel) == n - rank
        if kernel:
            as_matrix = DomainMatrix(
                [[GF(p)(x) for x in r] for r in kernel], (len(kernel), n), GF(p)
            )
            assert as_matrix.rank() == len(kernel)


@pytest.mark.parametrize("p", [2, 3])
def test_in_span_against_brute_force(p):
    rng = random.Random(10 + p)
    keys = "abcd"
    for _ in range(500):
        vectors = [
            {k: v for k in keys if (v := rng.randint(0, p - 1)) and rng.random() < 0.6}
            for _ in range(rng.randint(0, 3))
        ]
        target = {k: v for k in keys if (v := rng.randint(0, p - 1)) and rng.random() < 0.6}
        brute = any(
            all(
                (sum(c * v.get(k, 0) for c, v in zip(cs, vectors, strict=True)) - target.get(k, 0))
                % p
                == 0
                for k in keys
            )
            for cs in itertools.product(range(p), repeat=len(vectors))
        )
        assert _in_span(vectors, target, p) == brute


def test_classes_of_constants_and_monomials():
    t1, t2 = sympy.symbols("t1 t2")
    gens = [t1, t2]
    assert _square_class(sympy.Rational(-8, 27), gens, 3) == {}  # -8/27 = (-2/3)^3
    assert _square_class(sympy.Rational(-8, 27), gens, 2) == {"-1": 1, "2": 1, "3": 1}
    assert _square_class(sympy.Rational(4, 9) * t1**3, gens, 3) == {"2": 2, "3": 1}
    assert _square_class(-(t1**2), gens, 2) == {"-1": 1}
    assert _square_class(2 * t1**3 / t2**3, gens, 3) == {"2": 1}
    assert _square_class(t1 / t2**2, gens, 3) == {"t1": 1, "t2": 1}  # t2**-2 = t2 mod cubes


def test_span_over_gf3_includes_combinations_with_coefficient_two():
    basis = [[1, 0, 2], [0, 1, 1]]
    combos = set(_span(basis, 3))
    assert (1, 2, 1) in combos  # v1 + 2 v2 (mod 3)
    assert all(any(c) for c in combos) and len(combos) == 4  # v1, v2, v1 + v2, v1 + 2 v2


def test_lowest_lift_keeps_the_class_and_never_raises_the_degree():
    x, y = sympy.symbols("x y")
    gens = [x, y]
    elements = [x**2 * y, x, y**2, x * y]
    factored = [_factors(e, gens) for e in elements]
    rng = random.Random(4)
    for _ in range(100):
        combo = tuple(rng.randint(0, 2) for _ in elements)
        if not any(combo):
            continue
        lifted = _lowest_lift(factored, combo, 3)
        assert all((a - b) % 3 == 0 for a, b in zip(lifted, combo, strict=True))
        assert all((a == 0) == (b == 0) for a, b in zip(lifted, combo, strict=True))
        assert _root_degree(_combine(factored, lifted), 3) <= _root_degree(
            _combine(factored, combo), 3
        )
