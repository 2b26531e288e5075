r"""Claim 5 (Sec. III.C): three viewpoints leave invariants only when they are colinear.

For a camera of known attitude at :math:`q`, the derivation
:math:`D_i = (p_i - q) \cdot \nabla_{p_i}` (Eq. 21) kills the image of point
:math:`i`; three viewpoints :math:`q, q', q''` give :math:`D_i, D_i', D_i''`.
Their per-point determinant factors as

.. math:: \Delta = \det[p - q,\ p - q',\ p - q''] = (p - q) \cdot n, \qquad
          n = (q' - q) \times (q'' - q),

so :math:`\nabla_p \Delta = n`: :math:`\Delta` vanishes identically in the point
exactly when :math:`n = 0`, i.e. when the viewpoints are colinear; otherwise
only on their common plane.  Both facts are checked as exact identities,
with :func:`viewinv.symbolic.viewpoints.viewpoint_determinant` for
:math:`\Delta` and its factorisation.

Consequences for every :math:`d` (the derivations act on one point each, so
the rank over :math:`L` is :math:`d` times the per-point rank):

* non-colinear: the three derivations have rank 3 over the fraction field,
  so :math:`\partial_{x_i}, \partial_{y_i}, \partial_{z_i}` are in their span
  and there is no invariant;
* colinear (:math:`q' = q + s w`, :math:`q'' = q + t w`): they and their
  brackets have rank 2, leaving at most one invariant per point, and the
  clocking angle about the common line gives one: :math:`d` invariants.

The engine's certified counts of the presets ``three-views`` (0) and
``three-views-colinear`` (d) are checked for small d.
"""

import time

import sympy

from viewinv.symbolic.count import count_invariants, recheck_rank
from viewinv.symbolic.derivation import Derivation
from viewinv.symbolic.presets import PRESETS, get_preset
from viewinv.symbolic.rank import symbolic_rank
from viewinv.symbolic.viewpoints import viewpoint_determinant

from .certificate import Certificate, Check, Table
from .claim import Claim
from .exact import field_name, identity_check, vector_identity_check
from .settings import DEFAULT_MAX_POINTS, validate_max_points

__all__ = [
    "CLAIM",
    "ENGINE_POINTS",
    "colinear_viewpoints",
    "generic_viewpoints",
    "viewpoints_certificate",
]

#: Largest d at which the engine's counts of the two presets are checked.
ENGINE_POINTS = 5

x, y, z = sympy.symbols("x y z")
POINT = (x, y, z)

STATEMENT = (
    "For three camera positions q, q', q'' the derivations D_i, D_i', D_i'' (Eq. 21) have full "
    "rank unless the positions are colinear; colinear positions leave d invariants, "
    "non-colinear ones none."
)
METHOD = (
    "The determinant and its factorisation Delta = (p - q) . ((q' - q) x (q'' - q)) as exact "
    "polynomial identities; ranks over the fraction field for generic and for colinear "
    "symbolic viewpoints; the engine's certified counts of the two presets for small d."
)


def generic_viewpoints() -> tuple[tuple[sympy.Symbol, ...], ...]:
    r"""The paper's symbolic viewpoints :math:`(\alpha, \beta, \gamma)`, primed and double-primed."""
    return (
        sympy.symbols("alpha beta gamma"),
        sympy.symbols("alpha' beta' gamma'"),
        sympy.symbols("alpha'' beta'' gamma''"),
    )


def colinear_viewpoints() -> tuple[tuple[sympy.Expr, ...], ...]:
    """Three symbolic colinear viewpoints :math:`q, q + s w, q + t w`."""
    q = sympy.symbols("alpha beta gamma")
    w = sympy.symbols("w_1 w_2 w_3")
    s, t = sympy.symbols("s t")
    return (
        tuple(q),
        tuple(a + s * b for a, b in zip(q, w, strict=True)),
        tuple(a + t * b for a, b in zip(q, w, strict=True)),
    )


def _tex(expr) -> str:
    """LaTeX with the paper's primed Greek names for the viewpoint symbols."""
    names = {}
    for q in generic_viewpoints():
        for sym in q:
            base = sym.name.rstrip("'")
            names[sym] = "\\" + base + sym.name[len(base) :]
    return sympy.latex(expr, symbol_names=names)


def _eq21(q, name: str) -> Derivation:
    return Derivation({c: c - a for c, a in zip(POINT, q, strict=True)}, name)


def _gens(viewpoints) -> tuple[sympy.Symbol, ...]:
    free = set(POINT)
    for q in viewpoints:
        for e in q:
            free |= sympy.sympify(e).free_symbols
    rest = sorted(free - set(POINT), key=lambda s: s.name)
    return (*POINT, *rest)


def _closure_rank(viewpoints) -> tuple[int, int]:
    """Ranks over the fraction field of (D, D', D'') and of them with their brackets."""
    ders = [_eq21(q, n) for q, n in zip(viewpoints, ("D", "D'", "D''"), strict=True)]
    brackets = [ders[0].bracket(ders[1]), ders[0].bracket(ders[2]), ders[1].bracket(ders[2])]
    gens = _gens(viewpoints)
    first = symbolic_rank([t.column(POINT) for t in ders], gens)
    closed = symbolic_rank([t.column(POINT) for t in (*ders, *brackets)], gens)
    return first, closed


def _determinant_checks(viewpoints) -> list[Check]:
    det = viewpoint_determinant(*viewpoints)
    q = sympy.Matrix(det.viewpoints[0])
    n = sympy.Matrix(det.normal)
    p = sympy.Matrix(POINT)
    grad = [sympy.diff(det.determinant, c) for c in POINT]
    return [
        identity_check(
            "Delta = det[p - q, p - q', p - q''] = (p - q) . ((q' - q) x (q'' - q))",
            "Eq. 21, Sec. III.C",
            det.determinant,
            ((p - q).T * n)[0, 0],
            latex=r"\Delta = \det[p - q,\ p - q',\ p - q''] = (p - q)\cdot n,\quad "
            rf"n = (q' - q)\times(q'' - q) = {_tex(sympy.Matrix(det.normal))}",
        ),
        vector_identity_check(
            "grad_p Delta = n: Delta vanishes identically in p iff n = 0 (colinear)",
            "Sec. III.C",
            grad,
            list(n),
            latex=r"\nabla_p \Delta = (q' - q)\times(q'' - q)",
        ),
    ]


def _colinear_checks() -> list[Check]:
    q, q1, q2 = colinear_viewpoints()
    det = viewpoint_determinant(q, q1, q2)
    return [
        vector_identity_check(
            "colinear q, q + s w, q + t w: n = 0",
            "Sec. III.C",
            list(det.normal),
            [0, 0, 0],
            latex=rf"(q' - q)\times(q'' - q) = (s w)\times(t w) = {_tex(sympy.Matrix(det.normal))}",
        ),
        identity_check(
            "colinear viewpoints: Delta = 0 for every point",
            "Sec. III.C",
            det.determinant,
            0,
            latex=rf"\Delta(q,\ q + s w,\ q + t w) = {sympy.latex(det.factored)}",
        ),
    ]


def _example_factorisations() -> list[Check]:
    a, b, c = sympy.symbols("a b c")
    plane = viewpoint_determinant((0, 0, 0), (a, 0, 0), (b, c, 0))
    preset = viewpoint_determinant((0, 0, 0), (1, 0, 2), (0, 3, 1))
    return [
        identity_check(
            "viewpoints 0, (a, 0, 0), (b, c, 0): Delta factors as a c z",
            "Sec. III.C",
            plane.factored,
            a * c * z,
            latex=rf"\Delta\bigl(0,\ (a,0,0),\ (b,c,0)\bigr) = {sympy.latex(plane.factored)}"
            r"\quad(\text{zero iff } q' = q,\ \text{colinear, or } p \text{ in their plane})",
        ),
        identity_check(
            "preset three-views (0,0,0), (1,0,2), (0,3,1): Delta = -6x - y + 3z (their plane)",
            "Sec. III.C",
            preset.factored,
            -6 * x - y + 3 * z,
            latex=rf"\Delta\bigl((0,0,0),\ (1,0,2),\ (0,3,1)\bigr) = {sympy.latex(preset.factored)}",
        ),
    ]


def _rank_checks(viewpoints) -> list[Check]:
    gens = _gens(viewpoints)
    first, closed = _closure_rank(viewpoints)
    col = colinear_viewpoints()
    col_first, col_closed = _closure_rank(col)
    return [
        Check(
            "generic viewpoints: D, D', D'' have rank 3 (no invariant)",
            "Eq. 21, Sec. III.C",
            first == 3,
            f"rank {first} (with brackets {closed}) over {field_name(gens)}",
            rf"\operatorname{{rank}}(D_i, D_i', D_i'') = {first}",
        ),
        Check(
            "colinear viewpoints: D, D', D'' and their brackets have rank 2 (one invariant per point)",
            "Eq. 21, Sec. III.C",
            (col_first, col_closed) == (2, 2),
            f"rank {col_first}, with brackets {col_closed}, over {field_name(_gens(col))}",
            r"\operatorname{rank}(D_i, D_i', D_i'') = "
            rf"{col_first},\ \operatorname{{rank}}(\ldots, [D_i, D_i'], [D_i, D_i''], [D_i', D_i'']) = {col_closed}",
        ),
    ]


def _engine_table(max_points: int) -> tuple[Table, int, int]:
    rows, n_ok = [], 0
    top = min(max_points, ENGINE_POINTS)
    for name in ("three-views", "three-views-colinear"):
        expected = PRESETS[name].expected
        for d in range(1, top + 1):
            res = count_invariants(get_preset(name), d, second_method=False)
            dense = recheck_rank(res)
            ok = res.count == expected(d) and res.certified and dense == res.closure.rank
            n_ok += ok
            rows.append((name, d, expected(d), res.count, res.closure.rank, dense, res.certified))
    table = Table(
        f"Claim 5: engine counts for three viewpoints, d = 1..{top}",
        ("preset", "d", "expected", "count", "closure rank", "dense re-check", "certified"),
        tuple(rows),
    )
    return table, n_ok, len(rows)


def viewpoints_certificate(max_points: int = DEFAULT_MAX_POINTS, *, viewpoints=None) -> Certificate:
    """Certify claim 5.

    Parameters
    ----------
    max_points : int
        The engine's counts are checked for d = 1..min(max_points, ENGINE_POINTS).
    viewpoints : three triples of sympy expressions, optional
        The viewpoints that must give full rank; default the paper's symbolic
        :math:`q, q', q''`.  Colinear ones are checked the same way (and fail).
    """
    start = time.perf_counter()
    max_points = validate_max_points(max_points)
    vp = generic_viewpoints() if viewpoints is None else tuple(tuple(q) for q in viewpoints)
    checks = [
        *_determinant_checks(vp),
        *_colinear_checks(),
        *_example_factorisations(),
        *_rank_checks(vp),
    ]
    table, n_ok, n_rows = _engine_table(max_points)
    checks.append(
        Check(
            "engine: three-views has 0 invariants, three-views-colinear has d",
            "Sec. III.C",
            n_ok == n_rows,
            f"{n_ok}/{n_rows} certified counts as expected, closure ranks re-checked densely",
        )
    )
    exact = sum(ch.passed for ch in checks[:-1])
    return CLAIM.certificate(
        statement=STATEMENT,
        method=METHOD,
        checks=tuple(checks),
        summary=f"Delta = (p - q).((q'-q)x(q''-q)); {exact}/{len(checks) - 1} exact checks; "
        f"engine {n_ok}/{n_rows} counts",
        seconds=time.perf_counter() - start,
        tables=(table,),
        argument=(
            "Delta = (p - q) . n with n = (q' - q) x (q'' - q), so grad_p Delta = n: Delta is "
            "identically zero in the point exactly when n = 0, i.e. when the viewpoints are "
            "colinear, and otherwise vanishes only on their common plane.",
            "The derivations act on one point each, so for d points the rank over L is d times "
            "the per-point rank: 3d (no invariant) for non-colinear viewpoints; for colinear ones "
            "2d with brackets included, so at most d invariants, and the d clocking angles about "
            "the common line (claims 2-4) give exactly d.",
        ),
    )


CLAIM = Claim(
    5,
    "viewpoints",
    "three viewpoints: colinear or none",
    "Eq. 21, Sec. III.C",
    run=viewpoints_certificate,
)
