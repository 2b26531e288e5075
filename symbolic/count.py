r"""Count the view invariants of a scenario, with certified bounds.

For ``d`` points, with :math:`N = \operatorname{trdeg}(L/\mathbb{Q})` variables:

* **upper bound** :math:`N - R`, with :math:`R` the rank at an explicit point
  (mod a recorded prime) of the Lie closure of the kernel derivations
  (Eqs. 16-20): certified whatever the point.  The closure runs on expanded
  rational templates (:data:`METHOD`, :mod:`viewinv.symbolic.closure`) when
  they are small, else on their Taylor series at the point
  (:data:`JET_METHOD`, :mod:`viewinv.symbolic.jets`): a view with more than
  :data:`EXPANDED_UNKNOWNS` unknowns, a one-point Jacobian above
  :data:`JACOBIAN_TERMS` terms, or a bracket above :data:`BRACKET_TERMS`
  (views with redundant measurements always expand);
* **lower bound**: the number of independent copies of the scenario's
  proven candidate invariants (:mod:`viewinv.symbolic.lower`);
* **second method**: the first-order Jacobian bound at sampled unknowns
  (:mod:`viewinv.symbolic.jacobian`), reported as a cross-check.

``count`` is the closure's value.  It is *certified* when the lower bound
meets it (an upper bound of 0 certifies itself).
"""

import time
from collections.abc import Callable
from dataclasses import dataclass

import flint
import sympy

from viewinv.errors import ScenarioError, TooLargeError, ViewinvError

from .closure import Closure, TemplatesTooLarge, lie_closure
from .jacobian import JacobianBound, jacobian_bound
from .jets import JetClosure, JetsNotApplicable, jet_closure, jet_first_order_bound
from .kernel import jacobian_terms
from .lower import LowerBound, lower_bound
from .model import GLOBAL, OnePointModel, build_model, point_symbol, unexpanded_model
from .primes import JET_PRIMES, PRIMES, PrimeChoice, choose_prime, prime_text
from .rank import dense_rank
from .scenario import LIMITS, Scenario, check_candidate_points
from .search import (
    DEFAULT_MAX_DEGREE,
    DEFAULT_MAX_POINTS,
    DEFAULT_MAX_UNKNOWNS,
    DEFAULT_SEARCH_SECONDS,
    SearchResult,
    search_invariants,
)
from .viewpoints import view_determinant

__all__ = [
    "BRACKET_TERMS",
    "EXPANDED_UNKNOWNS",
    "JACOBIAN_TERMS",
    "JET_METHOD",
    "METHOD",
    "InvariantCount",
    "RedundancyNote",
    "count_invariants",
    "recheck_rank",
]

#: The closure on expanded rational templates (:mod:`viewinv.symbolic.closure`).
METHOD = "lie-closure"
#: The closure on Taylor series of the templates at the point (:mod:`viewinv.symbolic.jets`).
JET_METHOD = "lie-closure-jets"
#: Most terms of a view's one-point Jacobian (denominators cleared) for the expanded kernel.
#: The presets and examples have at most 670; the conic through a homography has 10563, and
#: its fraction-free elimination does not finish in minutes.
JACOBIAN_TERMS = 1000
#: Most unknowns of a view for the expanded kernel: one particular solution and one family of
#: brackets per unknown.  With 8 (a homography, an uncalibrated camera) the expanded closure
#: costs 4 to 8 times the jets; with at most 3 (every preset) both take well under a second.
EXPANDED_UNKNOWNS = 4
#: Most terms of one bracket on the expanded path: the presets' largest has 37; the small
#: dense benchmark's first has 801, and they grow about fourfold per round (6704 in the second).
BRACKET_TERMS = 500


@dataclass(frozen=True)
class RedundancyNote:
    """A view with dependent measurements, and whether its templates are its whole kernel.

    ``complete`` is True when the one-point templates are shown to span the
    view's kernel derivations for this number of points (see
    :mod:`viewinv.symbolic.model`); when False the upper bound is still
    certified but may not be tight.
    """

    view: int
    measurements: int
    rank: int
    unknowns: int
    constrained: int
    complete: bool

    def text(self) -> str:
        dependent = self.measurements - self.rank
        head = (
            f"view {self.view}: {self.measurements} measurements of rank {self.rank} in the point "
            f"({dependent} redundant); kernel from the full Jacobian [J_p | J_c]"
        )
        if self.constrained == 0:
            return f"{head}; the redundant rows put no condition on the unknowns"
        tail = (
            f"the redundant rows leave {self.unknowns - self.constrained} of {self.unknowns} "
            "unknown directions"
        )
        if self.complete:
            return f"{head}; {tail} (templates complete for these points)"
        return (
            f"{head}; {tail}; for these points the kernel may be larger than its one-point "
            "templates: the upper bound is certified but may not be tight"
        )

    def to_json(self) -> dict:
        return {
            "view": self.view,
            "measurements": self.measurements,
            "rank": self.rank,
            "redundant": self.measurements - self.rank,
            "constrained_unknown_directions": self.constrained,
            "complete": self.complete,
        }


@dataclass(frozen=True)
class InvariantCount:
    """The number of view invariants of a scenario for ``points`` points, and its evidence."""

    scenario: str
    points: int
    n_variables: int
    count: int
    upper_bound: int
    lower_bound: int | None
    certified: bool
    method: str
    closure: Closure | JetClosure
    lower: LowerBound | None
    jacobian: JacobianBound | None
    model: OnePointModel
    seconds: float
    determinant: sympy.Expr | None = None
    search: SearchResult | None = None
    redundancy: tuple[RedundancyNote, ...] = ()
    method_note: str = ""
    prime_note: str = ""

    def summary(self) -> str:
        """What certifies the count, in one sentence."""
        c = self.closure
        up = (
            f"upper bound {self.upper_bound} = {self.n_variables} variables - rank {c.rank} of the "
            f"Lie closure at an explicit point mod {prime_text(c.point.prime)} (seed {c.point.seed})"
        )
        if self.lower is None or self.lower_bound is None:
            low = "no candidate invariants given or found, so no lower bound"
        else:
            low = f"lower bound {self.lower_bound} = {self.lower.describe()}"
        if self.upper_bound == 0:
            verdict = "certified (an upper bound of 0 needs no lower bound)"
        elif self.certified:
            verdict = "certified (the bounds meet)"
        elif self.lower_bound is None:
            verdict = "not certified (no lower bound)"
        else:
            verdict = "not certified (the bounds differ)"
        return f"{verdict}: {up}; {low}"

    def to_json(self, *, include_point: bool = False) -> dict:
        """A JSON-ready dict (the ``--json`` output of ``viewinv count``)."""
        c = self.closure
        out = {
            "scenario": self.scenario,
            "points": self.points,
            "count": self.count,
            "upper_bound": self.upper_bound,
            "lower_bound": self.lower_bound,
            "certified": self.certified,
            "method": self.method,
            "method_note": self.method_note,
            "seconds": round(self.seconds, 4),
            "variables": self.n_variables,
            "closure": {
                "rank": c.rank,
                "first_order_rank": c.first_order_rank,
                "rounds": c.rounds,
                "closed": c.closed,
                "prime": c.point.prime,
                "prime_note": self.prime_note,
                "seed": c.point.seed,
                "series_order": c.order if isinstance(c, JetClosure) else None,
                "basis": [
                    {
                        "name": t.name,
                        "kind": t.kind,
                        "derivation": None if isinstance(c, JetClosure) else str(t.derivation),
                    }
                    for t in c.basis
                ],
                "brackets_needed": list(c.brackets_needed),
            },
            "jacobian_bound": None if self.jacobian is None else self.jacobian.value,
            "determinant": None if self.determinant is None else str(self.determinant),
            "redundancy": [note.to_json() for note in self.redundancy],
            "invariants": None if self.lower is None else self.lower.to_json(),
            "search": None
            if self.search is None
            else {
                "reached": self.search.reached,
                "limit": self.search.limit,
                "reach": self.search.reach(),
                "found": [
                    {"name": c.name, "catalog": c.text()[0], "measured": c.text()[1]}
                    for c in self.search.invariants
                ],
                "seconds": round(self.search.seconds, 4),
            },
        }
        if include_point:
            out["closure"]["point"] = {
                "coordinates": [list(v) for v in c.point.coordinates],
                "unknowns": list(c.point.unknowns),
            }
        return out


def count_invariants(
    scenario: Scenario,
    points: int | None = None,
    *,
    seed: int = 0,
    prime: int | None = None,
    second_method: bool = True,
    search: bool = True,
    max_points: int | None = DEFAULT_MAX_POINTS,
    max_degree: int | None = DEFAULT_MAX_DEGREE,
    max_unknowns: int = DEFAULT_MAX_UNKNOWNS,
    search_seconds: float = DEFAULT_SEARCH_SECONDS,
    method: str | None = None,
    progress: Callable[[str], None] | None = None,
) -> InvariantCount:
    """Count the view invariants of ``scenario`` for ``points`` points.

    Parameters
    ----------
    scenario : Scenario
        From :func:`~viewinv.symbolic.scenario.load_scenario` or a preset.
    points : int, optional
        Number of points ``d``; default the scenario's own.
    seed : int
        Seed of the explicit evaluation points (recorded in the result).
    prime : int, optional
        Modulus of the exact evaluations (recorded in the result).  Default:
        the first recorded prime that divides no coefficient of the model
        (:mod:`viewinv.symbolic.primes`): 2**61 - 1 on the expanded path,
        3037000493 on jets (its residues multiply in 64-bit integers).
    second_method : bool
        Also compute the first-order Jacobian bound at sampled unknowns.
    search : bool
        When the scenario's candidates do not reach the upper bound, look for
        more with :func:`~viewinv.symbolic.search.search_invariants` (bounded
        by ``max_points`` points per invariant, degree ``max_degree``,
        ``max_unknowns`` coefficients per linear system and a budget of
        ``search_seconds``).
    method : str, optional
        :data:`METHOD` or :data:`JET_METHOD` to force one closure; default
        chosen by size (see the module docstring).
    progress : callable, optional
        Called with the name of each stage as it starts (the command line
        shows it on a terminal); it does not change the result.

    Examples
    --------
    >>> from viewinv.symbolic.presets import get_preset
    >>> result = count_invariants(get_preset("line"), points=4)
    >>> result.count, result.upper_bound, result.lower_bound, result.certified
    (4, 4, 4, True)
    >>> result.method
    'lie-closure'
    """
    d = scenario.points if points is None else points
    if isinstance(d, bool) or not isinstance(d, int) or d < 1:
        raise ScenarioError(f"the number of points must be a positive integer, got {d!r}")
    if d > LIMITS["points"]:
        raise TooLargeError(f"{d} points is more than the limit {LIMITS['points']}")
    if prime is not None and not (
        isinstance(prime, int) and prime > 2**31 and flint.fmpz(prime).is_prime()
    ):
        raise ViewinvError(f"prime must be a prime larger than 2**31, got {prime!r}")
    check_candidate_points(scenario, d)
    if method not in (None, METHOD, JET_METHOD):
        raise ViewinvError(f"method must be {METHOD!r} or {JET_METHOD!r}, got {method!r}")
    report = progress or (lambda stage: None)
    start = time.perf_counter()
    report("kernel derivations of the measurements")
    chosen, note = (method, "asked for") if method else _choose_method(scenario)
    closure = None
    if chosen == METHOD:
        choice = _prime_choice(scenario, prime, PRIMES)
        model = build_model(scenario)
        report(f"Lie closure for {d} point(s)")
        try:
            closure = lie_closure(
                model,
                d,
                seed=seed,
                prime=choice.prime,
                max_terms=None if method else BRACKET_TERMS,
            )
        except TemplatesTooLarge as exc:
            chosen, note = JET_METHOD, f"{exc} (expanded templates grow)"
    if chosen == JET_METHOD:
        choice = _prime_choice(scenario, prime, JET_PRIMES)
        report(f"Lie closure on jets for {d} point(s)")
        try:
            closure = jet_closure(scenario, d, seed=seed, prime=choice.prime)
            model = unexpanded_model(scenario)
        except JetsNotApplicable as exc:
            if method:
                raise
            chosen, note = METHOD, f"{note}, but {exc}: expanded anyway"
            choice = _prime_choice(scenario, prime, PRIMES)
            model = build_model(scenario)
            closure = lie_closure(model, d, seed=seed, prime=choice.prime)
    p = choice.prime
    upper = closure.n_variables - closure.rank
    lower = None
    if scenario.candidates:
        report("lower bound from the candidates")
        lower = lower_bound(model, d, target=upper, seed=seed + 1, prime=p)
    found = None
    if search and upper > (0 if lower is None else lower.value):
        found = search_invariants(
            model,
            d,
            upper,
            max_points=max_points,
            max_degree=max_degree,
            max_unknowns=max_unknowns,
            search_seconds=search_seconds,
            seed=seed,
            prime=p,
            progress=progress,
            reserved=frozenset(c.name for c in scenario.candidates),
        )
        if found.invariants:
            lower = lower_bound(
                model,
                d,
                candidates=(*scenario.candidates, *found.invariants),
                target=upper,
                seed=seed + 1,
                prime=p,
            )
    jac = None
    if second_method:
        report("first-order cross-check")
        if model.expanded:
            jac = jacobian_bound(model, d, seed=seed + 2, prime=p)
        else:
            n_c = len(scenario.unknowns)
            jac = jet_first_order_bound(
                scenario, d, seed=seed + 2, prime=p, samples=n_c + 2 if n_c else 1
            )
    lower_value = None if lower is None else lower.value
    redundancy = tuple(
        RedundancyNote(
            r.view,
            r.measurements,
            r.rank,
            len(r.unknowns),
            r.constrained,
            r.complete(model.coordinates, d, seed=seed + 3, prime=p),
        )
        for r in model.redundancy
    )
    certified = upper == 0 or (lower_value is not None and lower_value == upper)
    return InvariantCount(
        scenario=scenario.name,
        points=d,
        n_variables=closure.n_variables,
        count=upper,
        upper_bound=upper,
        lower_bound=lower_value,
        certified=certified,
        method=chosen,
        closure=closure,
        lower=lower,
        jacobian=jac,
        model=model,
        seconds=time.perf_counter() - start,
        determinant=view_determinant(model) if model.expanded else None,
        search=found,
        redundancy=redundancy,
        method_note=note,
        prime_note=choice.note,
    )


def _prime_choice(scenario: Scenario, prime: int | None, recorded) -> PrimeChoice:
    if prime is not None:
        return PrimeChoice(prime, "asked for")
    return choose_prime(scenario, recorded)


def _choose_method(scenario: Scenario) -> tuple[str, str]:
    """The closure to run, by the size of the one-point Jacobians, and why."""
    for view in scenario.views:
        if len(view.measurements) > len(scenario.coordinates):
            return METHOD, ""  # redundant measurements: only the expanded kernel handles them
    for v, view in enumerate(scenario.views):
        if len(view.unknowns) > EXPANDED_UNKNOWNS:
            return JET_METHOD, (
                f"view {v + 1} has {len(view.unknowns)} unknowns, more than {EXPANDED_UNKNOWNS}"
            )
        terms = jacobian_terms(view.measurements, scenario.coordinates, view.unknowns)
        if terms > JACOBIAN_TERMS:
            return JET_METHOD, (
                f"view {v + 1}'s one-point Jacobian has {terms} terms, more than {JACOBIAN_TERMS}"
            )
    return METHOD, ""


def instance_derivations(result: InvariantCount):
    """All copies of the closure's basis for ``result.points`` points, as plain derivations.

    Local templates give one derivation per point; global ones a single
    derivation summed over the points.  Returns ``(variables, derivations)``.
    """
    model, d = result.model, result.points
    if not model.expanded:
        raise ViewinvError(
            f"the count ran on jets ({JET_METHOD}): it has no expanded templates to copy"
        )
    variables = [point_symbol(c, i) for i in range(d) for c in model.coordinates] + list(
        model.unknowns
    )
    ders = []
    for t in result.closure.basis:
        if t.kind == GLOBAL:
            total = {}
            for i in range(d):
                sub = {c: point_symbol(c, i) for c in model.coordinates}
                for var in model.coordinates:
                    total[sub[var]] = t.derivation.coefficient(var).xreplace(sub)
            for a in model.unknowns:
                total[a] = t.derivation.coefficient(a)
            ders.append((t.name, total))
        else:
            for i in range(d):
                sub = {c: point_symbol(c, i) for c in model.coordinates}
                ders.append(
                    (
                        f"{t.name}_{i + 1}",
                        {
                            sub[v]: t.derivation.coefficient(v).xreplace(sub)
                            for v in model.coordinates
                        },
                    )
                )
    return variables, ders


def _mod(value: sympy.Rational, p: int) -> int:
    value = sympy.Rational(value)
    if value.q % p == 0:
        raise ZeroDivisionError("denominator vanishes mod p")
    return value.p * pow(value.q, -1, p) % p


def recheck_rank(result: InvariantCount) -> int:
    r"""Re-derive the closure's rank from the recorded point, independently.

    Substitutes the recorded integers into every copy of every basis
    derivation with sympy (not the compiled evaluator), reduces modulo the
    recorded prime, assembles the full dense :math:`N \times M` matrix and
    computes its rank with flint.  Meant for moderate sizes (tests, referees).
    """
    variables, ders = instance_derivations(result)
    values = result.closure.point.assignment(result.model)
    p = result.closure.point.prime
    subs = {v: sympy.Integer(values[v]) for v in variables}
    rows = [[0] * len(ders) for _ in variables]
    index = {v: k for k, v in enumerate(variables)}
    for j, (_, coeffs) in enumerate(ders):
        for var, coeff in coeffs.items():
            rows[index[var]][j] = _mod(sympy.sympify(coeff).xreplace(subs), p)
    return dense_rank(rows, p)
