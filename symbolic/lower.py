"""Certified lower bounds from explicit invariants.

A candidate is a catalog expression ``g(p)`` and, for every view, an
expression ``f_v(m)`` in that view's measurements.  It is *proven*
invariant when substituting the measurement model into ``f_v`` and
subtracting ``g`` cancels to exactly zero for every view (sympy's
:func:`~sympy.cancel` puts a rational function in a canonical reduced form,
so a zero result is an identity in :math:`\\mathbb{Q}(p, c)`): then ``g``
lies in :math:`K_2 \\cap \\bigcap_v K_1^{(v)}`.

The copies of the proven candidates over the points are algebraically
independent when their Jacobian with respect to the catalog coordinates has
full rank (Jacobian criterion, characteristic 0); its rank at one explicit
point modulo a prime is a lower bound of the generic rank.  So that rank is
a *certified lower bound* on the number of invariants (the paper's Sec. IV.C
argument for the clocking angles).
"""

from dataclasses import dataclass

import sympy

from .closure import EvaluationPoint
from .flintfield import flint_context, to_flint
from .model import OnePointModel, point_symbol
from .rank import PRIME, CompiledRational, EvaluationError, dense_rank
from .scenario import Candidate, measurement_symbol, slot_symbol

__all__ = ["InvarianceProof", "LowerBound", "lower_bound", "prove_invariance"]

_MAX_TRIES = 8


@dataclass(frozen=True)
class InvarianceProof:
    """The outcome of checking one candidate in one view.

    ``residual`` is ``cancel(f_v(model) - g)``; the candidate is invariant in
    the view exactly when it is ``0``.
    """

    candidate: str
    view: int
    substituted: sympy.Expr
    residual: sympy.Expr

    @property
    def holds(self) -> bool:
        return self.residual == 0


@dataclass(frozen=True)
class LowerBound:
    """A certified lower bound: proven candidates and their Jacobian rank."""

    value: int
    proofs: tuple[InvarianceProof, ...]
    accepted: tuple[str, ...]
    rejected: tuple[str, ...]
    n_instances: int
    point: EvaluationPoint | None


def prove_invariance(candidate: Candidate, model: OnePointModel) -> tuple[InvarianceProof, ...]:
    """Check ``candidate`` in every view of the model by exact cancellation.

    The measurement model is substituted into the measured side and the
    catalog side subtracted, in reduced rational-function arithmetic
    (:mod:`viewinv.symbolic.flintfield`); the residual is exactly zero or
    it is not.
    """
    proofs = []
    for v, (view, f) in enumerate(zip(model.scenario.views, candidate.measured, strict=True)):
        slots = [slot_symbol(c, s) for s in range(candidate.arity) for c in model.coordinates]
        gens = (*slots, *view.unknowns)
        ctx = flint_context(gens)
        measured_at = {}
        for s in range(candidate.arity):
            to_slot = {c: slot_symbol(c, s) for c in model.coordinates}
            for j, m in enumerate(view.measurements):
                measured_at[measurement_symbol(j + 1, s)] = to_flint(m.xreplace(to_slot), ctx, gens)
        substituted = to_flint(f, ctx, gens, values=measured_at)
        residual = substituted - to_flint(candidate.catalog, ctx, gens)
        proofs.append(
            InvarianceProof(
                candidate.name,
                v + 1,
                substituted.to_sympy(gens),
                sympy.Integer(0) if residual.is_zero() else residual.to_sympy(gens),
            )
        )
    return tuple(proofs)


def _instances(candidates, model, d):
    """Catalog expressions of every copy, in the instantiated point symbols."""
    out = []
    for cand in candidates:
        for tup in cand.point_tuples(d):
            mapping = {
                slot_symbol(c, s): point_symbol(c, i)
                for s, i in enumerate(tup)
                for c in model.coordinates
            }
            out.append((cand, tup, mapping))
    return out


def lower_bound(model: OnePointModel, d: int, *, seed: int = 1, prime: int = PRIME) -> LowerBound:
    """Prove the scenario's candidates invariant and bound their number of independent copies."""
    proofs: list[InvarianceProof] = []
    accepted, rejected = [], []
    for cand in model.scenario.candidates:
        ps = prove_invariance(cand, model)
        proofs.extend(ps)
        # A constant is trivially invariant and independent of nothing: it does not count.
        trivial = not cand.catalog.free_symbols
        (accepted if all(p.holds for p in ps) and not trivial else rejected).append(cand)
    if not accepted:
        return LowerBound(0, tuple(proofs), (), tuple(c.name for c in rejected), 0, None)

    gens_by_arity = {}
    for cand in accepted:
        slots = tuple(slot_symbol(c, s) for s in range(cand.arity) for c in model.coordinates)
        grads = [CompiledRational.compile(sympy.diff(cand.catalog, v), slots) for v in slots]
        gens_by_arity[cand.name] = grads
    n_p = len(model.coordinates)
    instances = _instances(accepted, model, d)
    for attempt in range(_MAX_TRIES):
        point = EvaluationPoint.draw(n_p, 0, d, seed + attempt, prime)
        try:
            value = _jacobian_rank(instances, gens_by_arity, point, n_p, d, prime)
        except EvaluationError:
            continue
        break
    else:
        raise EvaluationError(f"no point without a vanishing denominator in {_MAX_TRIES} draws")
    return LowerBound(
        value,
        tuple(proofs),
        tuple(c.name for c in accepted),
        tuple(c.name for c in rejected),
        len(instances),
        point,
    )


def _jacobian_rank(instances, grads, point, n_p, d, prime) -> int:
    if all(len(tup) == 1 for _, tup, _ in instances):
        # Block diagonal: each copy depends on one point only.
        by_point: dict[int, list[list[int]]] = {}
        for cand, (i,), _ in instances:
            row = [g.at(point.coordinates[i], prime) for g in grads[cand.name]]
            by_point.setdefault(i, []).append(row)
        return sum(dense_rank(rows, prime) for rows in by_point.values())
    rows = []
    for cand, tup, _ in instances:
        values = tuple(v for i in tup for v in point.coordinates[i])
        row = [0] * (n_p * d)
        for s, i in enumerate(tup):
            for k in range(n_p):
                row[i * n_p + k] = grads[cand.name][s * n_p + k].at(values, prime)
        rows.append(row)
    return dense_rank(rows, prime)
