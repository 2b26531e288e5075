r"""Claim 4 (Sec. IV.C): the d clocking angles are algebraically independent, so n = d.

The invariants are :math:`\tan\theta_i = -x_i/y_i` (Eq. 24), computed from
the image as :math:`-u_i/v_i` (Eq. 26 with :math:`u = x/(z - r)`,
:math:`v = y/(z - r)`).  In characteristic 0, rational functions are
algebraically independent exactly when their Jacobian has full rank
(the Jacobian criterion).

For every d at once: the copy :math:`\tan\theta_i` involves point
:math:`i` only, so the :math:`d \times 3d` Jacobian is block diagonal with
:math:`d` copies of the one-point gradient :math:`(-1/y, x/y^2, 0)`, whose
rank over :math:`\mathbb{Q}(x, y, z)` is checked to be 1; the Jacobian has
rank :math:`d`, so :math:`n \ge d`.  With claim 1's :math:`n \le d`
(Eq. 20), :math:`n = d`.

For each :math:`d = 1, \dots, D` separately: the full dense Jacobian (no block
assumption) at an explicit point modulo :math:`p = 2^{61} - 1` has rank
:math:`d` (a lower bound of the generic rank, equal to the number of rows,
hence exact); and :func:`viewinv.symbolic.count.count_invariants` proves the
candidate invariant by exact cancellation and certifies the count ``d``
(its lower bound equal to its Lie-closure upper bound).
"""

import time

import sympy

from viewinv.symbolic.closure import EvaluationPoint
from viewinv.symbolic.count import count_invariants
from viewinv.symbolic.rank import PRIME, CompiledRational, dense_rank
from viewinv.symbolic.scenario import scenario_from_dict

from .certificate import Certificate, Check, Table
from .claim import Claim
from .claim_catalog_angle import eq24_tan_theta
from .exact import identity_check, rank_check
from .settings import DEFAULT_MAX_POINTS, validate_max_points

__all__ = ["CLAIM", "eq26_image_formula", "independence_certificate", "jacobian_rank"]

x, y, z, r = sympy.symbols("x y z r")
u, v = sympy.symbols("u v")
POINT = (x, y, z)

STATEMENT = (
    "The d clocking angles tan(theta_i) = -x_i/y_i are invariants and algebraically independent "
    "(Jacobian rank d), so with Eq. 20 there are exactly d fundamental invariants."
)
METHOD = (
    "Invariance by exact cancellation; independence by the rank of the one-point gradient over "
    "Q(x, y, z) and the block structure (all d), and for d = 1..D by the dense Jacobian rank at "
    "an explicit point mod 2^61 - 1 and the engine's certified count."
)


def eq26_image_formula() -> sympy.Expr:
    """Eq. 26 in the image coordinates ``u, v`` of a camera of known attitude: ``-u/v``."""
    return -u / v


def jacobian_rank(catalog: sympy.Expr, d: int, seed: int, prime: int = PRIME) -> int:
    """Rank mod ``prime`` of the dense ``d x 3d`` Jacobian of the d copies of ``catalog``.

    Examples
    --------
    >>> jacobian_rank(eq24_tan_theta(), 3, seed=0)
    3
    """
    grads = [CompiledRational.compile(sympy.diff(catalog, c), POINT) for c in POINT]
    point = EvaluationPoint.draw(3, 0, d, seed, prime)
    rows = []
    for i in range(d):
        row = [0] * (3 * d)
        for m, g in enumerate(grads):
            row[3 * i + m] = g.at(point.coordinates[i], prime)
        rows.append(row)
    return dense_rank(rows, prime)


def _scenario(catalog: sympy.Expr, measured: sympy.Expr):
    return scenario_from_dict(
        {
            "name": "line",
            "coordinates": ["x", "y", "z"],
            "view": [{"unknowns": ["r"], "measurements": ["x/(z - r)", "y/(z - r)"]}],
            "invariant": [
                {
                    "name": "clocking angle",
                    "catalog": str(catalog),
                    "measured": str(
                        measured.xreplace({u: sympy.Symbol("m1"), v: sympy.Symbol("m2")})
                    ),
                }
            ],
        },
        "proofs:claim 4",
    )


def independence_certificate(
    max_points: int = DEFAULT_MAX_POINTS,
    *,
    catalog: sympy.Expr | None = None,
    measured: sympy.Expr | None = None,
    seed: int = 1,
) -> Certificate:
    """Certify claim 4 for d = 1..max_points and, by the block structure, for all d.

    Parameters
    ----------
    catalog : sympy.Expr, optional
        The invariant in ``x, y, z``; default Eq. 24.
    measured : sympy.Expr, optional
        The same in the image coordinates ``u, v``; default Eq. 26.
    """
    start = time.perf_counter()
    max_points = validate_max_points(max_points)
    g = eq24_tan_theta() if catalog is None else sympy.sympify(catalog)
    f = eq26_image_formula() if measured is None else sympy.sympify(measured)
    image = {u: x / (z - r), v: y / (z - r)}
    grad = [sympy.diff(g, c) for c in POINT]
    checks = [
        identity_check(
            "the image formula equals the catalog formula for every r",
            "Eqs. 24, 26",
            f.xreplace(image),
            g,
            latex=rf"{sympy.latex(f)}\Big|_{{u = \frac{{x}}{{z - r}},\ v = \frac{{y}}{{z - r}}}} "
            rf"= {sympy.latex(g)}",
        ),
        rank_check(
            "one-point gradient has rank 1 over Q(x, y, z)",
            "Sec. IV.C",
            [[e] for e in grad],
            POINT,
            1,
            latex=rf"\nabla_p \tan\theta = {sympy.latex(sympy.Matrix([grad]))},\quad"
            r" \operatorname{rank}_{\mathbb{Q}(x,y,z)} \nabla_p \tan\theta",
        ),
    ]
    scenario = _scenario(g, f)
    rows, n_ok = [], 0
    for d in range(1, max_points + 1):
        dense = jacobian_rank(g, d, seed + d)
        result = count_invariants(scenario, d, seed=0, second_method=False)
        ok = dense == d and result.lower_bound == d and result.upper_bound == d and result.certified
        n_ok += ok
        rows.append(
            (d, dense, result.lower_bound, result.upper_bound, result.count, result.certified)
        )
    checks.append(
        Check(
            f"Jacobian rank d and certified count d for each d = 1..{max_points}",
            "Sec. IV.C, Eq. 20",
            n_ok == max_points,
            f"{n_ok}/{max_points} values of d: dense Jacobian rank d mod p = {PRIME}, engine lower "
            "bound = upper bound = d",
        )
    )
    table = Table(
        f"Claim 4: independence of the clocking angles for d = 1..{max_points}",
        ("d", "dense Jacobian rank", "lower bound", "upper bound", "count", "certified"),
        tuple(rows),
    )
    return CLAIM.certificate(
        statement=STATEMENT,
        method=METHOD,
        checks=tuple(checks),
        summary=f"gradient rank 1 per point (all d); d = 1..{max_points}: {n_ok}/{max_points} "
        "Jacobian ranks d, counts d certified",
        seconds=time.perf_counter() - start,
        tables=(table,),
        argument=(
            "tan(theta_i) involves point i only, so the d x 3d Jacobian of the d angles is block "
            "diagonal with d copies of the one-point gradient (-1/y, x/y^2, 0), of rank 1 over "
            "Q(x, y, z): rank d for every d, so the d angles are algebraically independent "
            "(Jacobian criterion) and n >= d.",
            "With n <= d (claim 1, Eq. 20), n = d: each point carries exactly one invariant.",
        ),
    )


CLAIM = Claim(
    4,
    "independence",
    "d independent invariants, n = d",
    "Sec. IV.C, Eq. 20",
    run=independence_certificate,
)
