"""Symbolic engine: how many view invariants a measurement model has, certified.

The pieces, in the order of the paper's argument (Sec. III.B):

* :mod:`.scenario` and :mod:`.expr`: the model (points, views, unknowns,
  measurements, candidate invariants), from a TOML file through a safe parser;
* :mod:`.derivation`: sparse derivations and Lie brackets (Eqs. 17-18);
* :mod:`.model`: the kernel derivations of the measurements and of the
  catalog, as one-point templates;
* :mod:`.closure`: the Lie closure and its rank at an explicit point
  modulo a recorded prime (the upper bound of Eqs. 19-20);
* :mod:`.jets` and :mod:`.series`: the same closure on the templates'
  Taylor series at the point, for models too large to expand;
  :mod:`.primes`: the recorded primes and the choice among them;
* :mod:`.lower`: explicit invariants proven by exact cancellation and
  independent by a Jacobian rank (the lower bound, Sec. IV.C);
* :mod:`.jacobian`: the first-order cross-check at sampled unknowns;
* :mod:`.count`: all of it together (:func:`count_invariants`);
* :mod:`.presets` and :mod:`.viewpoints`: the paper's cases and Sec. III.C's
  determinant.
"""

from .closure import Closure, EvaluationPoint, lie_closure
from .count import InvariantCount, count_invariants, recheck_rank
from .derivation import Derivation, d_by
from .expr import parse_expression
from .model import OnePointModel, Template, build_model, point_symbol
from .presets import PRESETS, get_preset, preset_names
from .rank import PRIME, block_rank, dense_rank, symbolic_rank
from .scenario import Candidate, Scenario, View, load_scenario, scenario_from_dict
from .viewpoints import ViewpointDeterminant, viewpoint_determinant

__all__ = [
    "PRESETS",
    "PRIME",
    "Candidate",
    "Closure",
    "Derivation",
    "EvaluationPoint",
    "InvariantCount",
    "OnePointModel",
    "Scenario",
    "Template",
    "View",
    "ViewpointDeterminant",
    "block_rank",
    "build_model",
    "count_invariants",
    "d_by",
    "dense_rank",
    "get_preset",
    "lie_closure",
    "load_scenario",
    "parse_expression",
    "point_symbol",
    "preset_names",
    "recheck_rank",
    "scenario_from_dict",
    "symbolic_rank",
    "viewpoint_determinant",
]
