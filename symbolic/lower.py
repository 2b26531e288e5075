r"""Certified lower bounds from explicit invariants.

A candidate is a catalog expression ``g(p)`` and, for every view, an
expression ``f_v(m)`` in that view's measurements.  It is *proven*
invariant when substituting the measurement model into ``f_v`` and
subtracting ``g`` cancels to exactly zero for every view (sympy's
:func:`~sympy.cancel` puts a rational function in a canonical reduced form,
so a zero result is an identity in :math:`\mathbb{Q}(p, c)`): then ``g``
lies in :math:`K_2 \cap \bigcap_v K_1^{(v)}`.

The copies of the proven candidates over the points are algebraically
independent when their Jacobian with respect to the catalog coordinates has
full rank (Jacobian criterion, characteristic 0); its rank at one explicit
point modulo a prime is a lower bound of the generic rank.  So that rank is
a *certified lower bound* on the number of invariants (the paper's Sec. IV.C
argument for the clocking angles).
"""

import itertools
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache

import flint
import sympy

from viewinv.errors import ScenarioError

from .closure import EvaluationPoint
from .flintfield import flint_context, to_flint
from .infinitesimal import infinitesimal_proof
from .model import OnePointModel
from .rank import PRIME, CompiledRational, EvaluationError
from .scenario import Candidate, measurement_symbol, slot_symbol

__all__ = [
    "MAX_COPIES_CONSIDERED",
    "Copy",
    "InvarianceProof",
    "LowerBound",
    "copies_rank",
    "lower_bound",
    "proof_methods",
    "prove_invariance",
    "refuted_at_a_point",
]

_MAX_TRIES = 8


@dataclass(frozen=True)
class InvarianceProof:
    """The outcome of checking one candidate in one view.

    ``residual`` is ``cancel(f_v(model) - g)``; the candidate is invariant in
    the view exactly when it is ``0``.  A proof by ``method`` ``"infinitesimal"``
    shows that identity without computing the composition (its residual is ``0``).  ``substituted`` is ``f_v(model)``:
    when the proof holds it *is* the catalog form ``g`` (the residual is the
    zero rational function), and ``g`` is stored rather than the reduced
    composition converted back to sympy (which cost as much as the proof).
    """

    candidate: str
    view: int
    substituted: sympy.Expr
    residual: sympy.Expr
    #: ``"substitution"`` (the residual computed), or ``"infinitesimal"``: the same
    #: identity proven from the invariant's derivatives
    #: (:mod:`viewinv.symbolic.infinitesimal`).
    method: str = "substitution"

    @property
    def holds(self) -> bool:
        return self.residual == 0


@dataclass(frozen=True)
class LowerBound:
    """A certified lower bound: proven candidates and their Jacobian rank.

    ``value`` is the rank at ``point`` of the Jacobian of the kept ``copies``
    (each raised it, so their number is the rank); ``considered`` counts the
    point tuples tried per candidate; ``too_few_points`` names proven
    candidates that need more points than there are (they contribute
    nothing); ``capped`` those whose tuples were not all tried
    (:data:`MAX_COPIES_CONSIDERED`).
    """

    value: int
    proofs: tuple[InvarianceProof, ...]
    accepted: tuple[str, ...]
    rejected: tuple[str, ...]
    n_instances: int
    point: EvaluationPoint | None
    copies: tuple["Copy", ...] = ()
    considered: Mapping[str, int] = field(default_factory=dict)
    too_few_points: tuple[str, ...] = ()
    capped: tuple[str, ...] = ()
    candidates: tuple[Candidate, ...] = ()

    def copies_per_candidate(self) -> list[tuple[str, int, str]]:
        """``(name, number of kept copies, origin)`` per candidate with a copy, in order."""
        per: dict[str, int] = {}
        for c in self.copies:
            per[c.candidate] = per.get(c.candidate, 0) + 1
        origin = {c.name: c.origin for c in self.candidates}
        return [(name, n, origin.get(name, "file")) for name, n in per.items()]

    def describe(self) -> str:
        """Where the bound comes from, in one phrase."""
        if not self.copies:
            text = f"no independent copies of {len(self.accepted)} proven invariant(s)"
        else:
            parts = ", ".join(
                f"{n} of {name!r} ({origin})" for name, n, origin in self.copies_per_candidate()
            )
            text = (
                f"Jacobian rank of {len(self.copies)} copies of proven invariants ({parts}), "
                "kept greedily over tuples of distinct points"
            )
        if self.too_few_points:
            text += f"; {', '.join(map(repr, self.too_few_points))} need more points than there are"
        if self.capped:
            text += (
                f"; tuples of {', '.join(map(repr, self.capped))} tried only up to "
                f"{MAX_COPIES_CONSIDERED}"
            )
        return text

    def to_json(self) -> dict:
        return {
            "proven": list(self.accepted),
            "rejected": list(self.rejected),
            "copies": [{"invariant": c.candidate, "points": list(c.points)} for c in self.copies],
            "origins": {c.name: c.origin for c in self.candidates},
            "tuples_considered": dict(self.considered),
            "too_few_points": list(self.too_few_points),
            "capped": list(self.capped),
        }


def prove_invariance(candidate: Candidate, model: OnePointModel) -> tuple[InvarianceProof, ...]:
    """Check ``candidate`` in every view of the model by exact cancellation.

    The measurement model is substituted into the measured side and the
    catalog side subtracted, in reduced rational-function arithmetic
    (:mod:`viewinv.symbolic.flintfield`); the residual is exactly zero or
    it is not.  On a view of the catalog's shape with a Maurer-Cartan identity (as a group
    action has) the same identity is proven from the candidate's derivatives instead
    (:mod:`viewinv.symbolic.infinitesimal`; a substitution only when that fails).  The proof
    depends only on the candidate's forms and the
    scenario's views, so it is cached on them (the name is not part of it).
    """
    key = replace(candidate, name="", origin="")
    proofs = _proofs(key, model.scenario.views, model.coordinates)
    return tuple(replace(p, candidate=candidate.name) for p in proofs)


def proof_methods(candidate: Candidate, model: OnePointModel) -> tuple[str, ...]:
    """How a *proven* candidate was proven in each view: infinitesimally or by substitution.

    ``"infinitesimal"`` or ``"substitution"`` per view.

    The infinitesimal check is repeated (cheap, cached); a proven candidate it does not prove
    was proven by substitution.
    """
    key = replace(candidate, name="", origin="")
    return tuple(
        "infinitesimal" if infinitesimal_proof(key, view, v, model.coordinates) else "substitution"
        for v, view in enumerate(model.scenario.views)
    )


def refuted_at_a_point(candidate: Candidate, model: OnePointModel, seed: int = 0) -> bool:
    """Whether ``candidate`` fails at an explicit point of some view (cheap, before a proof).

    True only when ``f_v(h(p, u))`` and ``g(p)`` differ modulo :data:`PRIME` at
    integer ``p, u`` where every denominator is non-zero: then the identity
    :func:`prove_invariance` would check is false.  False proves nothing.
    """
    rng = random.Random(seed)
    n = len(model.coordinates)
    slots = [slot_symbol(c, s) for s in range(candidate.arity) for c in model.coordinates]
    try:
        catalog = CompiledRational.compile(candidate.catalog, slots)
        for view, f in zip(model.scenario.views, candidate.measured, strict=True):
            count = len(view.measurements)
            msyms = [
                measurement_symbol(j + 1, s) for s in range(candidate.arity) for j in range(count)
            ]
            measured = CompiledRational.compile(f, msyms)
            gens = (*model.coordinates, *view.unknowns)
            funcs = [CompiledRational.compile(m, gens) for m in view.measurements]
            point = [rng.randrange(1, 2**20) for _ in slots]
            u = [rng.randrange(1, 2**20) for _ in view.unknowns]
            values = [
                g.at(point[s * n : (s + 1) * n] + u) for s in range(candidate.arity) for g in funcs
            ]
            if measured.at(values) != catalog.at(point):
                return True
    except (EvaluationError, ZeroDivisionError):
        return False
    return False


@lru_cache(maxsize=512)
def _proofs(candidate: Candidate, views, coordinates) -> tuple[InvarianceProof, ...]:
    proofs = []
    for v, (view, f) in enumerate(zip(views, candidate.measured, strict=True)):
        if infinitesimal_proof(candidate, view, v, coordinates):
            proofs.append(
                InvarianceProof(
                    candidate.name, v + 1, candidate.catalog, sympy.Integer(0), "infinitesimal"
                )
            )
            continue
        slots = [slot_symbol(c, s) for s in range(candidate.arity) for c in coordinates]
        gens = (*slots, *view.unknowns)
        ctx = flint_context(gens)
        measured_at = {}
        for s in range(candidate.arity):
            to_slot = {c: slot_symbol(c, s) for c in coordinates}
            for j, m in enumerate(view.measurements):
                measured_at[measurement_symbol(j + 1, s)] = to_flint(m.xreplace(to_slot), ctx, gens)
        try:
            substituted = to_flint(f, ctx, gens, values=measured_at)
            residual = substituted - to_flint(candidate.catalog, ctx, gens)
        except ZeroDivisionError:
            # A denominator is identically zero (on the model, or in the catalog form): the
            # candidate is not a function there, so it is not proven; nan marks the residual.
            proofs.append(InvarianceProof(candidate.name, v + 1, sympy.nan, sympy.nan))
            continue
        if residual.is_zero():
            proofs.append(
                InvarianceProof(candidate.name, v + 1, candidate.catalog, sympy.Integer(0))
            )
            continue
        proofs.append(
            InvarianceProof(
                candidate.name, v + 1, substituted.to_sympy(gens), residual.to_sympy(gens)
            )
        )
    return tuple(proofs)


#: Most copies of one candidate considered (tuples of points tried) before the search stops.
MAX_COPIES_CONSIDERED = 20000


@dataclass(frozen=True)
class Copy:
    """One copy of a proven candidate: the candidate's name and its 1-based points."""

    candidate: str
    points: tuple[int, ...]


def _gradients(cand: Candidate, model: OnePointModel) -> tuple["_Partial", ...]:
    return _catalog_gradients(cand.catalog, cand.arity, tuple(model.coordinates))


@lru_cache(maxsize=512)
def _catalog_gradients(catalog, arity: int, coordinates) -> tuple["_Partial", ...]:
    """The catalog form's partial derivatives over its slots, for evaluation mod p.

    The form is converted to flint once; each partial derivative is evaluated
    by the quotient rule from the values of ``N, D, dN, dD`` at the point
    (exact polynomial derivatives, no gcd: reducing ``N' D - N D'`` over
    ``D**2`` cost more than sympy's derivatives on large catalog forms).
    Cached on the form, since the search, its renumbering and the count ask
    for the same candidates.
    """
    slots = tuple(slot_symbol(c, s) for s in range(arity) for c in coordinates)
    value = CompiledRational.compile(catalog, slots).value
    return tuple(
        _Partial(value.num, value.den, value.num.derivative(i), value.den.derivative(i))
        for i in range(len(slots))
    )


@dataclass(frozen=True)
class _Partial:
    """One partial ``d(N/D)/dv = (N' D - N D')/D**2``: its four polynomials (:func:`_gradient_at`)."""

    num: object
    den: object
    dnum: object
    dden: object


def _gradient_at(grads: Sequence[_Partial], values, p: int = PRIME) -> list[int]:
    """Every partial of one catalog form at ``values`` mod ``p``: ``N`` and ``D`` evaluated once.

    The partials of a form share its numerator and denominator
    (:func:`_catalog_gradients`), so only their derivatives differ.
    """
    if not grads:
        return []
    args = [flint.fmpq(int(v)) for v in values]
    n, d = _mod(grads[0].num(*args), p), _mod(grads[0].den(*args), p)
    if d == 0:
        raise EvaluationError(f"denominator vanishes mod {p} at the chosen point")
    inv = pow(d * d, -1, p)
    return [(_mod(g.dnum(*args), p) * d - n * _mod(g.dden(*args), p)) * inv % p for g in grads]


def _mod(value, p: int) -> int:
    """An exact rational reduced mod ``p`` (EvaluationError when its denominator vanishes)."""
    if int(value.q) % p == 0:
        raise EvaluationError(f"a coefficient's denominator vanishes mod {p}")
    return int(value.p) * pow(int(value.q), -1, p) % p


def _row(grads, tup, point, n_p, d, prime) -> list[int]:
    """The gradient of one copy over all ``n_p * d`` catalog coordinates, mod ``prime``."""
    values = tuple(v for i in tup for v in point.coordinates[i])
    gradient = _gradient_at(grads, values, prime)
    row = [0] * (n_p * d)
    for s, i in enumerate(tup):
        row[i * n_p : (i + 1) * n_p] = gradient[s * n_p : (s + 1) * n_p]
    return row


def _new_pivots(kept: list[list[int]], rows: list[list[int]], prime: int) -> list[int]:
    """Indices of ``rows`` that raise the rank of ``kept``, taken greedily in order.

    The pivot columns of the reduced echelon form of the matrix whose columns
    are ``kept`` then ``rows`` are its lexicographically first basis; ``kept``
    is independent, so its columns are all pivots and the others are new.
    """
    cols = kept + rows
    n = len(cols[0])
    m = len(cols)
    mat = flint.nmod_mat(n, m, [cols[j][i] % prime for i in range(n) for j in range(m)], prime)
    reduced, rank = mat.rref()
    pivots = []
    for r in range(rank):
        for c in range(m):
            if int(reduced[r, c]):
                pivots.append(c)
                break
    return [c - len(kept) for c in pivots if c >= len(kept)]


def _one_point_copies(cands, grads, model, d, point, prime):
    """Copies of the one-point candidates, point by point (the Jacobian is block diagonal).

    Copies on different points act on disjoint coordinates, so keeping, at
    each point, the copies that raise that point's block rank keeps a basis
    of the whole span.
    """
    n_p = len(model.coordinates)
    kept_rows: list[list[int]] = []
    kept: list[Copy] = []
    for i in range(d):
        values = point.coordinates[i]
        block = [_gradient_at(grads[id(c)], values, prime) for c in cands]
        for j in _new_pivots([], block, prime) if block else []:
            row = [0] * (n_p * d)
            row[i * n_p : (i + 1) * n_p] = block[j]
            kept_rows.append(row)
            kept.append(Copy(cands[j].name, (i + 1,)))
    return kept_rows, kept


def _greedy_copies(accepted, grads, model, d, point, prime, target, last_is_largest=False):
    """Copies of the accepted candidates kept greedily while they raise the Jacobian rank.

    Returns the kept copies, the number of tuples considered per candidate and
    the candidates whose search stopped at :data:`MAX_COPIES_CONSIDERED`.  With
    ``last_is_largest``, only tuples whose largest point comes last are tried, by
    increasing last point.
    """
    n_p = len(model.coordinates)
    full = n_p * d if target is None else min(target, n_p * d)
    singles = [c for c in accepted if c.arity == 1]
    kept_rows, kept = _one_point_copies(singles, grads, model, d, point, prime)
    considered: dict[str, int] = {c.name: d for c in singles}
    capped: list[str] = []
    for cand in (c for c in accepted if c.arity > 1):
        considered[cand.name] = 0
        tuples = cand.point_tuples(d)
        if last_is_largest:  # by last point, so that the copies ending at each point come together
            tuples = iter(sorted((t for t in tuples if t[-1] == max(t)), key=lambda t: t[-1]))
        chunk_size = max(8, full - len(kept_rows))
        while len(kept_rows) < full:
            budget = MAX_COPIES_CONSIDERED - considered[cand.name]
            chunk = list(itertools.islice(tuples, min(chunk_size, budget)))
            if not chunk:
                if budget <= 0 and next(tuples, None) is not None:
                    capped.append(cand.name)
                break
            considered[cand.name] += len(chunk)
            rows = [_row(grads[id(cand)], tup, point, n_p, d, prime) for tup in chunk]
            for j in _new_pivots(kept_rows, rows, prime):
                if len(kept_rows) >= full:
                    break
                kept_rows.append(rows[j])
                kept.append(Copy(cand.name, tuple(i + 1 for i in chunk[j])))
            chunk_size *= 2
    return tuple(kept), considered, tuple(capped)


def lower_bound(
    model: OnePointModel,
    d: int,
    *,
    candidates: Sequence[Candidate] | None = None,
    target: int | None = None,
    seed: int = 1,
    prime: int = PRIME,
) -> LowerBound:
    """Prove candidates invariant and bound the number of independent copies.

    Parameters
    ----------
    model : OnePointModel
        The scenario's model.
    d : int
        Number of points.
    candidates : sequence of Candidate, optional
        Default: the scenario's own.
    target : int, optional
        Stop adding copies once their Jacobian rank reaches it (the upper
        bound: more copies cannot be independent).
    seed, prime : int
        The Jacobian is evaluated at a point drawn from ``seed`` modulo ``prime``.

    Notes
    -----
    Copies are applied to tuples of distinct points in the order of
    :meth:`~viewinv.symbolic.scenario.Candidate.point_tuples` (increasing
    tuples first) and kept greedily when they raise the rank at the point.
    The rank of any family of copies is a lower bound of the number of
    invariants, so the greedy choice is sound; it only affects tightness.
    """
    candidates = model.scenario.candidates if candidates is None else tuple(candidates)
    proofs: list[InvarianceProof] = []
    accepted, rejected = [], []
    for cand in candidates:
        ps = prove_invariance(cand, model)
        proofs.extend(ps)
        # A constant is trivially invariant and independent of nothing: it does not count.
        trivial = not cand.catalog.free_symbols
        (accepted if all(p.holds for p in ps) and not trivial else rejected).append(cand)
    too_few = tuple(c.name for c in accepted if c.arity > d)
    usable = sorted((c for c in accepted if c.arity <= d), key=lambda c: c.arity)
    names = (tuple(c.name for c in accepted), tuple(c.name for c in rejected))
    if not usable or target == 0:
        return LowerBound(0, tuple(proofs), *names, 0, None, (), {}, too_few, (), tuple(candidates))
    chosen = _chosen_copies(usable, model, d, seed, prime, target)
    if chosen is None:
        raise ScenarioError(
            f"the candidates' Jacobian has a denominator vanishing mod {prime} at {_MAX_TRIES} "
            "drawn points (a coefficient divisible by the prime?); no lower bound can be computed"
        )
    point, (copies, considered, capped) = chosen
    return LowerBound(
        len(copies),
        tuple(proofs),
        *names,
        len(copies),
        point,
        copies,
        considered,
        too_few,
        capped,
        tuple(candidates),
    )


def copies_rank(
    model: OnePointModel,
    d: int,
    candidates: Sequence[Candidate],
    target: int | None = None,
    *,
    seed: int = 1,
    prime: int = PRIME,
) -> int | None:
    """The number of copies :func:`lower_bound` would keep of ``candidates``, without proofs.

    The same greedy choice at the same point (drawn from ``seed`` modulo
    ``prime``), on the catalog forms as given: a cheap test of whether a new
    candidate would raise the bound, before its exact proof.  Not a
    certificate (nothing is proven).  None when every drawn point meets a
    vanishing denominator.
    """
    usable = sorted((c for c in candidates if c.arity <= d), key=lambda c: c.arity)
    if not usable or target == 0:
        return 0
    chosen = _chosen_copies(usable, model, d, seed, prime, target)
    return None if chosen is None else len(chosen[1][0])


def copies_largest_point_last(
    model: OnePointModel,
    d: int,
    candidates: Sequence[Candidate],
    target: int,
    *,
    seed: int = 1,
    prime: int = PRIME,
) -> tuple[Copy, ...] | None:
    """``target`` independent copies of proven ``candidates`` whose largest point comes last.

    The same greedy choice as :func:`lower_bound` (Jacobian rank at a point
    drawn from ``seed`` modulo ``prime``), over the tuples that end with their
    largest point only: a set of copies that a point-by-point solve for the
    coordinates of each copy's last point can use (for example the two
    cross-ratios of five points, each in the frame of the first four).  The
    candidates must already be proven invariant.  ``None`` when fewer than
    ``target`` independent copies are found that way.

    Examples
    --------
    >>> from viewinv.symbolic.invariants import find_invariants
    >>> from viewinv.symbolic.model import build_model
    >>> from viewinv.symbolic.presets import get_preset
    >>> found = find_invariants(get_preset("line"), 2, generate=False)
    >>> copies_largest_point_last(build_model(get_preset("line")), 2, found.invariants, 2)
    (Copy(candidate='I1', points=(1,)), Copy(candidate='I1', points=(2,)))
    """
    usable = sorted((c for c in candidates if c.arity <= d), key=lambda c: c.arity)
    chosen = _chosen_copies(usable, model, d, seed, prime, target, last_is_largest=True)
    if chosen is None or len(chosen[1][0]) != target:
        return None
    return chosen[1][0]


def _chosen_copies(usable, model, d, seed, prime, target, last_is_largest=False):
    """``(point, _greedy_copies(...))`` at the first drawn point without a vanishing denominator.

    None when every one of :data:`_MAX_TRIES` points has one.
    """
    grads = {id(cand): _gradients(cand, model) for cand in usable}
    n_p = len(model.coordinates)
    for attempt in range(_MAX_TRIES):
        point = EvaluationPoint.draw(n_p, 0, d, seed + attempt, prime)
        try:
            return point, _greedy_copies(
                usable, grads, model, d, point, prime, target, last_is_largest
            )
        except EvaluationError:
            continue
    return None
