"""Relative invariants (symbolic/relative.py): seeds checked against hand-derived forms, proofs."""

from pathlib import Path

import pytest
import sympy

from viewinv.symbolic.lower import prove_invariance
from viewinv.symbolic.model import build_model, unexpanded_model
from viewinv.symbolic.presets import get_preset
from viewinv.symbolic.relative import relative_proposals
from viewinv.symbolic.scenario import load_scenario, measurement_symbol
from viewinv.symbolic.search import relative_candidates

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def conic(slot):
    """Q = [[A, B/2, D/2], [B/2, C, E/2], [D/2, E/2, -1]] of the measured conic in ``slot``."""
    a, b, c, d, e = (measurement_symbol(j + 1, slot) for j in range(5))
    half = sympy.Rational(1, 2)
    return sympy.Matrix(
        [[a, half * b, half * d], [half * b, c, half * e], [half * d, half * e, -1]]
    )


def proportional(f, g) -> bool:
    ratio = sympy.cancel(sympy.expand(f) / sympy.expand(g))
    return ratio.is_number and ratio != 0


@pytest.fixture(scope="module")
def crater():
    return unexpanded_model(load_scenario(EXAMPLES / "crater-pairs.toml"))


def test_the_seeds_of_conics_are_the_determinant_and_the_mixed_traces(crater):
    found = relative_proposals(crater, 2, 2, max_unknowns=4000, deadline=1e9)
    seeds = [s.to_sympy() for s in found.seeds]
    q1, q2 = conic(0), conic(1)
    by_hand = [q1.det(), q2.det(), (q1.adjugate() * q2).trace(), (q2.adjugate() * q1).trace()]
    for expected in by_hand:
        assert sum(proportional(s, expected) for s in seeds) == 1, expected
    assert len(seeds) == 4
    assert [s.origin for s in found.seeds][:2] == ["degeneracy of 1-point tuples"] * 2
    assert all(s.origin.startswith("weight ") for s in found.seeds[2:])


def test_three_conics_add_the_mixed_coefficient_of_the_pencil(crater):
    found = relative_proposals(crater, 3, 7, max_unknowns=4000, deadline=1e9)
    s, t, u = sympy.symbols("s t u")
    q = [conic(i) for i in range(3)]
    mixed = sympy.Poly((s * q[0] + t * q[1] + u * q[2]).det(), s, t, u).coeff_monomial(s * t * u)
    (triple,) = [x for x in found.seeds if len(x.slots()) == 3]
    assert triple.degrees() == (1, 1, 1) and proportional(triple.to_sympy(), mixed)
    assert len(found.forms) == 1 and found.note == ""


def test_the_proposals_are_proven_invariants(crater):
    found = relative_proposals(crater, 2, 2, max_unknowns=4000, deadline=1e9)
    cands = relative_candidates(crater, 2, found.forms)
    assert len(cands) == 2
    for cand in cands:
        assert all(p.holds for p in prove_invariance(cand, crater))


def test_five_points_of_a_homography_give_ratios_of_brackets():
    model = build_model(load_scenario(EXAMPLES / "coplanar-homography.toml"))
    found = relative_proposals(model, 5, 2, max_unknowns=4000, deadline=1e9)
    (x1, y1), (x2, y2), (x3, y3) = (
        (measurement_symbol(1, s), measurement_symbol(2, s)) for s in range(3)
    )
    bracket = sympy.Matrix([[x1, y1, 1], [x2, y2, 1], [x3, y3, 1]]).det()
    assert any(proportional(s.to_sympy(), bracket) for s in found.seeds)
    assert len(found.seeds) == 10  # one bracket per triple of the five points
    cands = relative_candidates(model, 5, found.forms)
    # Monomial relations among brackets outnumber the 2 independent invariants (the Plucker
    # relations are not monomial): the search keeps 2 by the Jacobian rank.
    assert len(cands) >= 2
    for cand in cands:
        assert all(p.holds for p in prove_invariance(cand, model))


def test_a_model_without_degeneracy_locus_proposes_nothing_and_says_so():
    found = relative_proposals(
        build_model(get_preset("line")), 2, 2, max_unknowns=4000, deadline=1e9
    )
    assert found.forms == () and found.note == "no relative invariants (no degeneracy locus)"


def test_the_euler_weights_of_conics_are_the_diagonal_scalings(crater):
    """``diag(t1, t2, 1)`` scales A, B, C, D, E by t1^-2, (t1 t2)^-1, t2^-2, t1^-1, t2^-1."""
    from viewinv.symbolic.relative import _euler_weights, _Orbits

    omega = sympy.Matrix(_euler_weights(_Orbits(crater), 3, 0).tolist())
    by_hand = sympy.Matrix([[-2, -1, 0, -1, 0], [0, -1, -2, 0, -1]])
    assert omega.rank() == 2 == sympy.Matrix.vstack(omega, by_hand).rank()


def test_three_conics_further_seed_is_a_trace_of_adjugates_not_in_the_pencils(crater):
    """The further seed of three conics: tr(adj(Q_k) Q_j adj(Q_i) Q_j), new over the seeds.

    Exact linear algebra on the coefficients (sympy): the seed lies in the span of the three
    traces (j the middle conic) and the products of known seeds of its weight, and not in the
    span of the products alone.
    """
    from viewinv.symbolic.relative import further_relative_proposals

    relative_proposals(crater, 2, 2, max_unknowns=4000, deadline=1e9)  # as the search runs
    base = relative_proposals(crater, 3, 7, max_unknowns=4000, deadline=1e9)
    found = further_relative_proposals(crater, 3, 7, max_unknowns=4000, deadline=1e9)
    assert found.note == "" and found.forms
    (new,) = found.seeds[len(base.seeds) :]
    assert new.degrees() == (2, 2, 2) and new.origin == "weight 2/3, 2/3, 2/3"
    q = [conic(i) for i in range(3)]
    s, t, u = sympy.symbols("s t u")
    net = sympy.Poly((s * q[0] + t * q[1] + u * q[2]).det(), s, t, u)
    products = [
        net.coeff_monomial(s * t * u) ** 2,
        net.coeff_monomial(s**2 * t) * net.coeff_monomial(u**2 * t),
        net.coeff_monomial(s**2 * u) * net.coeff_monomial(t**2 * u),
        net.coeff_monomial(t**2 * s) * net.coeff_monomial(u**2 * s),
    ]
    traces = [
        (q[k].adjugate() * q[j] * q[i].adjugate() * q[j]).trace()
        for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1))
    ]
    symbols = sorted(set().union(*(e.free_symbols for e in traces)), key=str)

    def rank(polys):
        rows = [sympy.Poly(sympy.expand(p), *symbols).as_dict() for p in polys]
        monos = sorted({m for r in rows for m in r})
        return sympy.Matrix([[r.get(m, 0) for m in monos] for r in rows]).rank()

    seed = new.to_sympy()
    assert rank([*products, seed]) == rank(products) + 1
    assert rank([*products, *traces, seed]) == rank([*products, *traces])


def test_ansatz_exponents_and_class_sizes_match_the_plain_enumeration():
    """The numpy-sorted exponents and the convolved class sizes against the product enumerated."""
    import itertools

    import numpy as np

    from viewinv.symbolic import relative

    for k, m, degrees in [(2, 5, (2, 2)), (3, 5, (2, 1, 2)), (1, 3, (3,)), (2, 2, (0, 3))]:
        per_slot = [
            [e for e in itertools.product(range(d + 1), repeat=m) if sum(e) <= d] for d in degrees
        ]
        plain = sorted(
            (sum(combo, ()) for combo in itertools.product(*per_slot)),
            key=lambda e: (sum(e), tuple(-x for x in e)),
        )
        assert relative._exponents_within(k, m, degrees) == plain
        omega = ((1,) + (0,) * (m - 1), (0, 1) + (0,) * (m - 2))
        weights = np.array(plain) @ np.tile(np.array(omega), (1, k)).T
        keys, counts = np.unique(weights, axis=0, return_counts=True)
        expected = {tuple(int(x) for x in key): int(c) for key, c in zip(keys, counts, strict=True)}
        assert relative._class_sizes(k, m, degrees, omega) == expected
