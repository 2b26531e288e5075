"""Claim 8 (Sec. I, ref. 10): the engine reproduces two counts from the literature.

* A calibrated camera of known position and attitude: every image coordinate
  is itself invariant, :math:`2d` invariants.
* A calibrated camera of known position and unknown attitude (Christian and
  Crassidis 2021, the paper's ref. 10): :math:`2d - 3` invariants (the
  angles between lines of sight), 0 for a single point.

Both are presets of :mod:`viewinv.symbolic`; the engine's count is an upper
bound from the Lie closure and a lower bound from proven candidate
invariants; here they must meet the formula for d = 1..4 (the
unknown-attitude model is the slowest of the engine's presets), and the
closure rank is re-checked with the dense evaluation of
:func:`~viewinv.symbolic.count.recheck_rank`.
"""

import time
from collections.abc import Callable, Mapping

from viewinv.symbolic.count import count_invariants, recheck_rank
from viewinv.symbolic.presets import PRESETS, get_preset

from .certificate import Certificate, Check, Table
from .claim import Claim
from .settings import DEFAULT_MAX_POINTS, validate_max_points

__all__ = ["CLAIM", "ENGINE_POINTS", "LITERATURE", "literature_certificate"]

#: Largest d at which the counts are checked.
ENGINE_POINTS = 4

#: The presets and where their formulas come from.
LITERATURE = {
    "fixed-camera": "known position and attitude: each image coordinate is invariant",
    "fixed-camera-unknown-attitude": "Christian and Crassidis 2021 (ref. 10)",
}

STATEMENT = (
    "The engine reproduces the literature: a fixed calibrated camera of known attitude has 2d "
    "invariants, and of unknown attitude 2d - 3."
)
METHOD = (
    "The engine's certified counts (Lie-closure upper bound equal to the Jacobian rank of "
    "proven invariants) for d = 1..4, against the formulas; closure ranks re-checked densely."
)


def _formula_text(name: str, expected) -> str:
    if expected is not None and name in expected:
        return "= the given formula"
    return PRESETS[name].formula


def literature_certificate(
    max_points: int = DEFAULT_MAX_POINTS,
    *,
    expected: Mapping[str, Callable[[int], int]] | None = None,
) -> Certificate:
    """Certify claim 8.

    Parameters
    ----------
    max_points : int
        Counts are checked for d = 1..min(max_points, ENGINE_POINTS).
    expected : mapping of preset name to a function of d, optional
        The formulas; default the presets' own (2d and max(2d - 3, 0)).  Wrong
        formulas are checked the same way (and fail).
    """
    start = time.perf_counter()
    max_points = validate_max_points(max_points)
    formulas = {name: PRESETS[name].expected for name in LITERATURE}
    if expected is not None:
        formulas.update(expected)
    top = min(max_points, ENGINE_POINTS)
    rows, checks = [], []
    for name, formula in formulas.items():
        n_ok = 0
        for d in range(1, top + 1):
            res = count_invariants(get_preset(name), d, second_method=False)
            dense = recheck_rank(res)
            ok = res.count == formula(d) and res.certified and dense == res.closure.rank
            n_ok += ok
            rows.append(
                (
                    name,
                    d,
                    formula(d),
                    res.count,
                    res.upper_bound,
                    res.lower_bound,
                    res.closure.rank,
                    dense,
                    res.certified,
                )
            )
        checks.append(
            Check(
                f"{name}: certified count {_formula_text(name, expected)} for d = 1..{top}",
                "Sec. I, ref. 10",
                n_ok == top,
                f"{n_ok}/{top} values of d certified equal to the formula ({LITERATURE.get(name, name)})",
            )
        )
    table = Table(
        f"Claim 8: literature cross-checks, d = 1..{top}",
        (
            "preset",
            "d",
            "formula",
            "count",
            "upper bound",
            "lower bound",
            "closure rank",
            "dense re-check",
            "certified",
        ),
        tuple(rows),
    )
    n_pass = sum(c.passed for c in checks)
    return CLAIM.certificate(
        statement=STATEMENT,
        method=METHOD,
        checks=tuple(checks),
        summary=f"fixed camera 2d, unknown attitude 2d - 3 for d = 1..{top}: {n_pass}/{len(checks)}",
        seconds=time.perf_counter() - start,
        tables=(table,),
    )


CLAIM = Claim(
    8, "literature", "literature: 2d and 2d - 3", "Sec. I, ref. 10", run=literature_certificate
)
