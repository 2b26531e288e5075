"""Crater pairs: generation certified on a cross-section, re-checked by other routes.

The relations at rational points of the section, in exact rationals (sympy),
from the set's catalog forms; each equivalence as the conic law by hand
(``adj(H D)^T (D Q D) adj(H D) = adj(H)^T Q adj(H)`` for ``D = diag(s1, s2, 1)``,
symbolic matrices, not the tool's model) and at rational points of the
model's measurements; the equivalences' actions distinct on the free
coordinates; and the sign maps' search against the hand-derived group.
"""

import dataclasses
import random

import pytest
import sympy
from test_generation import recheck_equivalences_at_points, recheck_relations_at_points

from viewinv.symbolic.equivalences import sign_equivalences, sign_unknowns_map
from viewinv.symbolic.generation import copy_expression, generator_symbol
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.lower import proof_methods, prove_invariance
from viewinv.symbolic.model import point_symbol
from viewinv.symbolic.scenario import load_scenario

CRATERS = "examples/crater-pairs.toml"


@pytest.fixture(scope="module")
def crater2():
    return find_invariants(load_scenario(CRATERS), 2)


def conic(a, b, c, d, e):
    half = sympy.Rational(1, 2)
    return sympy.Matrix(
        [[a, half * b, half * d], [half * b, c, half * e], [half * d, half * e, -1]]
    )


def test_two_craters_generate_on_a_cross_section(crater2):
    g = crater2.generation
    assert (g.generates, g.method, g.basis_generates) == (True, "cross-section", True)
    sec = g.section
    assert sec.degree_bound == 4 == len(sec.equivalences)
    assert len(sec.free) == crater2.count.upper_bound == 2
    assert all(r.power == 2 for r in sec.relations)


def test_crater_relations_rechecked_at_rational_points(crater2):
    recheck_relations_at_points(crater2.generation.section, random.Random(5), trials=4)


def test_crater_equivalences_are_the_conic_law_by_hand(crater2):
    """Each equivalence's coordinate signs are ``D Q D`` and its map of the unknowns is ``H D``."""
    sec = crater2.generation.section
    actions = {
        tuple(dict(e.signs)[z.name.rpartition("_")[0]] for z in sec.free) for e in sec.equivalences
    }
    assert len(actions) == len(sec.equivalences)
    a, b, c, d, e = sympy.symbols("a b c d e")
    hs = sympy.symbols("h1:9")
    h = sympy.Matrix([[hs[0], hs[1], hs[2]], [hs[3], hs[4], hs[5]], [hs[6], hs[7], 1]])
    q = conic(a, b, c, d, e)
    image = h.adjugate().T * q * h.adjugate()
    for eq in sec.equivalences:
        signs = dict(eq.signs)
        s1, s2 = signs["D"], signs["E"]
        assert (signs["A"], signs["B"], signs["C"]) == (1, s1 * s2, 1)
        diag = sympy.diag(s1, s2, 1)
        moved = conic(a, s1 * s2 * b, c, s1 * d, s2 * e)
        assert (diag * q * diag - moved).expand() == sympy.zeros(3, 3)
        hd = h.xreplace({sympy.Symbol(str(u)): sympy.sympify(str(v)) for u, v in eq.unknowns})
        assert (hd - h * diag).expand() == sympy.zeros(3, 3)
        assert (hd.adjugate().T * moved * hd.adjugate() - image).expand() == sympy.zeros(3, 3)


def test_crater_equivalences_keep_the_measurements_at_rational_points(crater2):
    recheck_equivalences_at_points(crater2, random.Random(13), trials=2)


def test_sign_search_finds_exactly_the_diagonal_sign_group():
    """Of the 32 sign changes of (A, B, C, D, E), the four of ``D Q D`` (and no other) have one."""
    scenario = load_scenario(CRATERS)
    view, coords = scenario.views[0], scenario.coordinates
    expected = {(1, s1 * s2, 1, s1, s2) for s1 in (1, -1) for s2 in (1, -1)}
    assert set(sign_equivalences(view, coords, 0)) == expected
    assert sign_unknowns_map(view, coords, (-1, 1, 1, 1, 1), 0) is None


@pytest.fixture(scope="module")
def crater3():
    """Three conics without the further step: the basis, the roots, undecided."""
    return find_invariants(load_scenario(CRATERS), 3, further_seconds=0)


def _image_coordinates(coords_values, h):
    """A conic's five coordinates seen through ``h``, by the conic law written here by hand."""
    q = conic(*coords_values)
    image = h.adjugate().T * q * h.adjugate()
    scale = -image[2, 2]
    return (
        image[0, 0] / scale,
        2 * image[0, 1] / scale,
        image[1, 1] / scale,
        2 * image[0, 2] / scale,
        2 * image[1, 2] / scale,
    )


def _random_homography(rng):
    """A homography with small rational entries (h33 = 1)."""
    hs = [sympy.Rational(rng.randint(-5, 5) or 1, rng.randint(1, 3)) for _ in range(8)]
    return sympy.Matrix([hs[0:3], hs[3:6], [hs[6], hs[7], 1]])


def _random_catalog(rng, d=3):
    """``d`` conics with small rational coordinates."""
    return [
        tuple(sympy.Rational(rng.randint(-6, 6), rng.randint(1, 4)) for _ in range(5))
        for _ in range(d)
    ]


def _at(catalog, coords):
    """The substitution of a catalog (one tuple of coordinates per point) for its symbols."""
    return {
        point_symbol(c, i): v for i, p in enumerate(catalog) for c, v in zip(coords, p, strict=True)
    }


def test_three_craters_basis_misses_a_square_root_and_a_cube_root(crater3):
    """The basis does not generate: two roots it misses, each re-checked by other routes.

    Each added invariant is kept by a homography (the conic law by hand, at rational catalogs);
    its power is the witness's rational function of the basis (exact evaluation); and that
    function is not a square (a cube) in the basis' field: some symbol's exponent in its
    factorization (sympy's) is not divisible by the power, the basis being independent.
    """
    g = crater3.generation
    assert g.basis_generates is False and g.generates is None and "not proven" in g.reason
    assert sorted(w.power for w in g.witnesses) == [2, 3]
    coords = crater3.count.model.coordinates
    by_name = {c.name: c for c in (*crater3.invariants, *g.added)}
    basis_forms = {
        generator_symbol(k): copy_expression(by_name[k.candidate], k.points, coords)
        for k in g.basis
    }
    rng = random.Random(17)
    h = _random_homography(rng)
    for w in g.witnesses:
        value = copy_expression(by_name[w.invariant], w.points, coords)
        num, den = sympy.fraction(sympy.together(w.square))
        factors = [*sympy.factor_list(num)[1], *sympy.factor_list(den)[1]]
        assert all(f.is_Symbol for f, _ in factors)  # a monomial in the basis symbols
        assert any(e % w.power for _, e in factors)
        for _ in range(2):
            catalog = _random_catalog(rng)
            at = _at(catalog, coords)
            seen = _at([_image_coordinates(p, h) for p in catalog], coords)
            j = value.xreplace(at)
            assert value.xreplace(seen) == j
            basis_at = {s: e.xreplace(at) for s, e in basis_forms.items()}
            assert w.square.xreplace(basis_at) == j**w.power


def trace_candidate():
    """The crater model (on jets) and the further relative invariant of three conics, as I5."""
    from viewinv.symbolic.model import unexpanded_model
    from viewinv.symbolic.relative import further_relative_proposals, relative_proposals
    from viewinv.symbolic.search import relative_candidates

    model = unexpanded_model(load_scenario(CRATERS))
    relative_proposals(model, 2, 2, max_unknowns=4000, deadline=1e9)
    found = further_relative_proposals(model, 3, 7, max_unknowns=4000, deadline=1e9)
    (cand,) = relative_candidates(model, 3, found.forms)[:1]
    return model, dataclasses.replace(cand, name="I5", origin="generation")


def test_three_craters_set_with_roots_misses_a_trace_invariant_shown_by_two_catalogs(crater3):
    """The further relative invariant of three conics, added with a complete fibre witness.

    The candidate comes from the further relative search (the seed it is built on is the
    trace of adjugates, test_relative.py), proven infinitesimally (the homography's
    Maurer-Cartan identity, symbolic/infinitesimal.py); its invariance is re-checked by the
    conic law by hand at rational catalogs and a rational homography, and the
    witness's two catalogs are re-evaluated with plain sympy: every copy of the set before it
    equal, the candidate different.
    """
    from viewinv.symbolic.generation import FibreNeed, decide_generation

    model, cand = trace_candidate()
    g0 = crater3.generation
    args = (model, 3, crater3.count.upper_bound, True, crater3.invariants, g0.basis)
    g = decide_generation(*args, square_roots=False, further=(cand,))
    # With I5 the set generates: the tower on the diagonal section (tests/test_tower.py).
    assert g.generates is True and g.method == "tower" and g.basis_generates is False
    # The first answer's roots reused (as the pipeline does): the same answer.
    again = decide_generation(*args, square_roots=False, further=(cand,), earlier=g0)
    assert (again.generates, again.method, again.reason) == (g.generates, g.method, g.reason)
    assert (again.copies, again.added, again.witnesses) == (g.copies, g.added, g.witnesses)
    (need,) = [w for w in g.witnesses if isinstance(w, FibreNeed)]
    assert need.invariant == "I5" and need.fibre.complete and "I5" in {c.name for c in g.added}
    from viewinv.commands.invariants import generation_lines

    lines = generation_lines(g)
    (said,) = [i for i, line in enumerate(lines) if line.startswith("not generated I5 on (1,2,3)")]
    assert "two rational catalogs" in lines[said] and lines[said + 1].startswith("  catalogs    (")
    assert all(p.holds for p in prove_invariance(cand, model))
    assert proof_methods(cand, model) == ("infinitesimal",)
    coords = model.coordinates
    value = copy_expression(cand, (1, 2, 3), coords)
    rng = random.Random(3)
    h = _random_homography(rng)
    for _ in range(2):
        catalog = _random_catalog(rng)
        at = _at(catalog, coords)
        seen = _at([_image_coordinates(p, h) for p in catalog], coords)
        assert value.xreplace(seen) == value.xreplace(at)
    by_name = {c.name: c for c in (*crater3.invariants, *g.added)}
    f = need.fibre
    sides = []
    for catalog in (f.catalog_a, f.catalog_b):
        pts = [tuple(sympy.Rational(v.numerator, v.denominator) for v in p) for p in catalog]
        at = _at(pts, coords)
        before = [k for k in g.copies if k.candidate != "I5"]
        sides.append(
            (
                [
                    copy_expression(by_name[k.candidate], k.points, coords).xreplace(at)
                    for k in before
                ],
                value.xreplace(at),
            )
        )
    assert sides[0][0] == sides[1][0]
    assert sides[0][1] != sides[1][1]
    assert (sides[0][1], sides[1][1]) == (f.value_a, f.value_b)


def test_three_craters_set_with_roots_spans_the_pencil_monomials(crater3):
    """The computable part of the argument on docs/invariants.md (three conics).

    Every copy of the basis and of the roots is a monomial in the ten coefficients of
    det(s Q1 + t Q2 + u Q3) (sympy's factorization matched to them by hand, up to constants), and
    the nine exponent vectors span a saturated lattice of rank 7 (Smith form all ones): the set
    generates exactly the field of the monomials invariant under the scalings of s, t, u.
    """
    from sympy.matrices.normalforms import smith_normal_form

    g = crater3.generation
    coords = crater3.count.model.coordinates
    q = [conic(*(point_symbol(c, i) for c in coords)) for i in range(3)]
    s, t, u = sympy.symbols("s t u")
    net = sympy.Poly((s * q[0] + t * q[1] + u * q[2]).det(), s, t, u)
    coefficients = [sympy.expand(c) for c in net.coeffs()]
    assert len(coefficients) == 10
    by_name = {c.name: c for c in (*crater3.invariants, *g.added)}
    rows = []
    for k in g.copies:
        expr = copy_expression(by_name[k.candidate], k.points, coords)
        num, den = sympy.fraction(sympy.together(expr))
        row = [0] * 10
        for part, sign in ((num, 1), (den, -1)):
            for factor, e in sympy.factor_list(part)[1]:
                (hit,) = [i for i, c in enumerate(coefficients) if proportional(factor, c)]
                row[hit] += sign * e
        rows.append(row)
    lattice = sympy.Matrix(rows)
    assert len(rows) == 9 and lattice.rank() == 7
    snf = smith_normal_form(lattice, domain=sympy.ZZ)
    assert [snf[i, i] for i in range(7)] == [1] * 7


def proportional(f, g) -> bool:
    ratio = sympy.cancel(sympy.expand(f) / sympy.expand(g))
    return ratio.is_number and ratio != 0


def test_a_further_proof_out_of_time_or_failing_is_not_trusted(monkeypatch):
    """The child's answer is the only thing used: a slow proof is out of time, a crash failed."""
    import multiprocessing
    import time

    from viewinv.symbolic import completion
    from viewinv.symbolic.lower import InvarianceProof

    found = find_invariants(load_scenario(CRATERS), 2, generate=False)
    model, cand = found.count.model, found.invariants[0]

    def slow(candidate, model):
        time.sleep(30)
        return ()

    def crash(candidate, model):
        raise MemoryError("no room")

    def holds(candidate, model):
        return (InvarianceProof(candidate.name, 1, sympy.Integer(0), sympy.Integer(0)),)

    def fails(candidate, model):
        return (InvarianceProof(candidate.name, 1, sympy.Integer(0), sympy.Integer(1)),)

    for proof, answer in (
        (slow, completion.OUT_OF_TIME),
        (crash, completion.FAILED),
        (holds, completion.PROVEN),
        (fails, completion.REFUTED),
    ):
        monkeypatch.setattr(completion, "prove_invariance", proof)
        assert completion._prove_within(cand, model, 1.0) == answer
        assert not multiprocessing.active_children()  # the child is killed and reaped


def test_the_swap_of_axes_1_and_3_is_two_constant_homographies_in_the_chart():
    """docs/invariants.md: an equivalence outside the chart h33 = 1 as h(h(z, g1), g2)."""
    view = load_scenario(CRATERS).views[0]
    a, b, c, d, e = sympy.symbols("A B C D E")
    hs = sympy.symbols("h1:9")

    def seen(q, g):
        sub = {**dict(zip((a, b, c, d, e), q, strict=True)), **dict(zip(hs, g, strict=True))}
        return [sympy.cancel(m.xreplace(sub)) for m in view.measurements]

    g1 = (1, 0, -1, 0, 1, 0, 0, 0)  # [[1, 0, -1], [0, 1, 0], [0, 0, 1]]
    g2 = (0, 0, 1, 0, 1, 0, 1, 0)  # [[0, 0, 1], [0, 1, 0], [1, 0, 1]]
    swapped = seen(seen((a, b, c, d, e), g1), g2)
    assert [
        sympy.cancel(x - y)
        for x, y in zip(swapped, (1 / a, -e / a, -c / a, -d / a, -b / a), strict=True)
    ] == [0] * 5


def test_a_deferred_tower_gives_the_answer_of_the_tower_tried_at_once(crater3):
    """``tower=False`` then :func:`deferred_tower`: the first pass's answer and reason, exactly."""
    from viewinv.symbolic.generation import decide_generation, deferred_tower
    from viewinv.symbolic.model import unexpanded_model

    g0 = crater3.generation
    model = unexpanded_model(load_scenario(CRATERS))  # the pipeline's model on jets
    args = (model, 3, crater3.count.upper_bound, True, crater3.invariants, g0.basis)
    first = decide_generation(*args, square_roots=False, tower=False)
    assert (
        first.generates is None
        and "tower certificate: not tried before the further" in first.reason
    )
    later = deferred_tower(model, 3, crater3.count.upper_bound, crater3.invariants, first)
    assert (later.generates, later.method) == (g0.generates, g0.method)
    # The pipeline's answer adds that the further step was off (--further-seconds 0).
    assert g0.reason.startswith(f"{later.reason}; further invariants on relative invariants")
    assert (later.copies, later.added, later.witnesses) == (g0.copies, g0.added, g0.witnesses)
    assert deferred_tower(model, 3, crater3.count.upper_bound, crater3.invariants, later) is later


def test_three_craters_by_default_generate_with_the_further_invariant():
    """The default pipeline (the further step on): a tower over the basis, the roots and I5."""
    from viewinv.symbolic.generation import FibreNeed

    found = find_invariants(load_scenario(CRATERS), 3)
    g = found.generation
    assert (g.generates, g.method, g.basis_generates) == (True, "tower", False)
    names = {c.name for c in g.added}
    (need,) = [w for w in g.witnesses if isinstance(w, FibreNeed)]
    assert need.fibre.complete and need.invariant in names and len(names) == 3
    assert "not tried" not in g.reason
