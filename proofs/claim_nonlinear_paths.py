r"""Claim 6 (Sec. III.C): an observer off a line has no invariants.

Four observer paths, each as a scenario of :mod:`viewinv.symbolic` (a
calibrated camera of known attitude at :math:`c(t)` measures
:math:`((x - c_1)/(z - c_3),\ (y - c_2)/(z - c_3))` of every point):

* a circle, rationally parametrised: :math:`c(t) = ((1 - t^2)/(1 + t^2),\ 2t/(1 + t^2),\ 0)`;
* a parabola: :math:`c(t) = (t, t^2, 0)`;
* a plane: :math:`c(a, b) = (a, b, 0)`;
* free in 3-D: :math:`c(a, b, c) = (a, b, c)` (the preset ``free-observer``).

Two exact pieces of evidence for each.  First, three positions on the path
with independent parameters have the normal
:math:`n = (c' - c) \times (c'' - c)`, factored here; it is not the zero
rational function, so generic triples of positions are not colinear and
claim 5 leaves no invariant.  Second, the engine's Lie closure has full rank
:math:`N` for d = 1..5, an upper bound of 0 invariants, which certifies
itself.  The line :math:`c(r) = (0, 0, r)` is run the same way as the
contrast: its normal is identically 0 and it has d invariants.
"""

import time
from collections.abc import Mapping

import sympy

from viewinv.symbolic.count import count_invariants, recheck_rank
from viewinv.symbolic.scenario import scenario_from_dict

from .certificate import Certificate, Check, Table
from .claim import Claim
from .exact import residual
from .settings import DEFAULT_MAX_POINTS, validate_max_points

__all__ = [
    "CLAIM",
    "CLOCKING",
    "CONTRAST",
    "ENGINE_POINTS",
    "PATHS",
    "nonlinear_paths_certificate",
    "path_scenario",
]

#: Largest d at which the engine's counts are checked.
ENGINE_POINTS = 5

#: The non-linear paths: name -> (unknowns, camera position as expressions in them).
PATHS: dict[str, tuple[tuple[str, ...], tuple[str, str, str]]] = {
    "circle": (("t",), ("(1 - t**2)/(1 + t**2)", "2*t/(1 + t**2)", "0")),
    "parabola": (("t",), ("t", "t**2", "0")),
    "plane": (("a", "b"), ("a", "b", "0")),
    "free": (("a", "b", "c"), ("a", "b", "c")),
}
#: The line, run the same way: it must have d invariants.
CONTRAST = {"line": (("r",), ("0", "0", "r"))}

STATEMENT = (
    "An observer on a circle, on a parabola, on a plane, or free in 3-D has no view "
    "invariants: only the line has them."
)
METHOD = (
    "For each path: the exact normal (c' - c) x (c'' - c) of three positions is a non-zero "
    "rational function (factored), and the engine's Lie closure has full rank N for "
    "d = 1..5 (upper bound 0, self-certifying); the line is the contrast with d invariants."
)


#: The clocking angle of Eqs. 24 and 26, the line's known invariant (its lower bound).
CLOCKING = {"name": "clocking angle", "catalog": "-x/y", "measured": "-m1/m2"}


def path_scenario(name: str, unknowns, position, invariants=()) -> object:
    """The scenario of a calibrated camera of known attitude at ``position`` (strings in ``unknowns``)."""
    c1, c2, c3 = position
    return scenario_from_dict(
        {
            "name": name,
            "coordinates": ["x", "y", "z"],
            "view": [
                {
                    "unknowns": list(unknowns),
                    "measurements": [f"(x - ({c1}))/(z - ({c3}))", f"(y - ({c2}))/(z - ({c3}))"],
                }
            ],
            "invariant": list(invariants),
        },
        f"proofs:path {name}",
    )


def _normal(unknowns, position) -> sympy.Matrix:
    """(c' - c) x (c'' - c) for three positions with independent (primed) parameters."""
    syms = [sympy.Symbol(u) for u in unknowns]
    c = sympy.Matrix([sympy.sympify(e, locals={u.name: u for u in syms}) for e in position])
    primed = [c.xreplace({u: sympy.Symbol(u.name + "'" * k) for u in syms}) for k in (1, 2)]
    n = (primed[0] - c).cross(primed[1] - c)
    return n.applyfunc(sympy.factor)


def _normal_check(name: str, n: sympy.Matrix, colinear: bool) -> Check:
    zero = all(residual(e, 0) == 0 for e in n)
    return Check(
        f"{name}: three positions are {'colinear' if colinear else 'not colinear'} "
        f"((c' - c) x (c'' - c) {'= 0' if colinear else '!= 0'})",
        "Sec. III.C",
        zero == colinear,
        "normal " + ", ".join(str(e) for e in n),
        rf"\text{{{name}}}:\ (c' - c)\times(c'' - c) = {sympy.latex(n)}",
    )


def nonlinear_paths_certificate(
    max_points: int = DEFAULT_MAX_POINTS,
    *,
    paths: Mapping[str, tuple] | None = None,
) -> Certificate:
    """Certify claim 6.

    Parameters
    ----------
    max_points : int
        The engine's counts are checked for d = 1..min(max_points, ENGINE_POINTS).
    paths : mapping, optional
        Paths that must have no invariants, as in :data:`PATHS` (the default).
        A straight path is checked the same way (and fails).
    """
    start = time.perf_counter()
    max_points = validate_max_points(max_points)
    chosen = dict(PATHS if paths is None else paths)
    top = min(max_points, ENGINE_POINTS)
    checks, rows = [], []
    for name, (unknowns, position), expected in [
        *((n, p, lambda d: 0) for n, p in chosen.items()),
        *((n, p, lambda d: d) for n, p in CONTRAST.items()),
    ]:
        checks.append(_normal_check(name, _normal(unknowns, position), expected(1) != 0))
        scenario = path_scenario(name, unknowns, position, (CLOCKING,) if expected(1) else ())
        n_ok = 0
        for d in range(1, top + 1):
            res = count_invariants(scenario, d, second_method=False)
            dense = recheck_rank(res)
            ok = res.upper_bound == expected(d) and dense == res.closure.rank
            if expected(d):  # a positive count also needs the lower bound
                ok = ok and res.certified
            n_ok += ok
            rows.append(
                (name, d, res.n_variables, res.closure.rank, dense, res.upper_bound, expected(d))
            )
        checks.append(
            Check(
                f"{name}: engine count {'d' if expected(1) else '0'} for d = 1..{top}",
                "Sec. III.C",
                n_ok == top,
                f"{n_ok}/{top} values of d with the expected upper bound; closure ranks "
                "re-checked densely",
            )
        )
    table = Table(
        f"Claim 6: engine counts for observer paths, d = 1..{top}",
        ("path", "d", "N", "closure rank", "dense re-check", "invariants", "expected"),
        tuple(rows),
    )
    n_pass = sum(c.passed for c in checks)
    return CLAIM.certificate(
        statement=STATEMENT,
        method=METHOD,
        checks=tuple(checks),
        summary=f"{', '.join(chosen)}: 0 invariants; line: d; {n_pass}/{len(checks)} checks",
        seconds=time.perf_counter() - start,
        tables=(table,),
    )


CLAIM = Claim(
    6, "nonlinear-paths", "no invariants off a line", "Sec. III.C", run=nonlinear_paths_certificate
)
