r"""The invariants themselves: a certified count and a proven set of invariants reaching it.

:func:`find_invariants` is what ``viewinv invariants`` prints.  It counts with
the Lie closure (the certified upper bound, :mod:`viewinv.symbolic.count`),
ignores the scenario's own candidates, and searches
(:mod:`viewinv.symbolic.search`).  Every invariant it returns is proven by
exact cancellation in every view, and the set is independent: the Jacobian
rank of its copies at an explicit point modulo a prime equals their number.
When that number meets the upper bound the count is certified and the set is
a transcendence basis of the field of view invariants.  Whether it also
*generates* that field is decided by :mod:`viewinv.symbolic.generation`
(``generates`` True or False with a certificate, None with the reason); when
it does not, the invariants it misses are added and ``invariants`` and
``copies`` describe the larger set, the transcendence basis marked.
"""

import dataclasses
import time
from dataclasses import dataclass

from .completion import further_invariants, further_relative_invariants
from .count import JET_METHOD, InvariantCount, count_invariants
from .generation import Generation, decide_generation, deferred_tower, tower_reason
from .lower import proof_methods
from .model import build_model, unexpanded_model
from .scenario import Candidate, Scenario
from .search import (
    DEFAULT_MAX_DEGREE,
    DEFAULT_MAX_POINTS,
    DEFAULT_MAX_UNKNOWNS,
    DEFAULT_SEARCH_SECONDS,
    rational_degree,
)

__all__ = ["DEFAULT_FURTHER_SECONDS", "FoundInvariants", "find_invariants"]

METHOD = (
    "degree-bounded ansatz in the measurements (wedge tensor, or normalization by a "
    "cross-section), exact proof, Jacobian rank"
)


@dataclass(frozen=True)
class FoundInvariants:
    """The result of :func:`find_invariants`."""

    scenario: str
    points: int
    count: InvariantCount
    invariants: tuple[Candidate, ...]
    seconds: float
    generation: Generation | None = None
    #: ``(name, per view "substitution" or "infinitesimal")``: how each invariant was proven.
    proof_methods: tuple[tuple[str, tuple[str, ...]], ...] = ()

    @property
    def certified(self) -> bool:
        return self.count.certified

    @property
    def generates(self) -> bool | None:
        """Whether the set generates the field of view invariants (None: not decided)."""
        return None if self.generation is None else self.generation.generates

    @property
    def all_invariants(self) -> tuple[Candidate, ...]:
        """The transcendence basis's invariants, then those added to generate."""
        added = () if self.generation is None else self.generation.added
        return (*self.invariants, *added)

    @property
    def copies(self) -> tuple:
        """The copies of the set: those of the generating set when invariants were added."""
        if self.generation is not None and self.generation.copies:
            return self.generation.copies
        return () if self.count.lower is None else self.count.lower.copies

    @property
    def basis(self) -> frozenset:
        """The copies forming the certified transcendence basis."""
        return frozenset(() if self.count.lower is None else self.count.lower.copies)

    def rows(self) -> list[dict]:
        out = []
        for cand in self.all_invariants:
            catalog, measured = cand.text()
            out.append(
                {
                    "name": cand.name,
                    "points": list(cand.labels),
                    "catalog": catalog,
                    "measured": measured,
                    "degree": rational_degree(cand.catalog),
                    "proof": list(dict(self.proof_methods).get(cand.name, ())),
                }
            )
        return out

    def to_json(self) -> dict:
        c = self.count
        search = c.search
        return {
            "scenario": self.scenario,
            "points": self.points,
            "count": c.upper_bound,
            "certified": self.certified,
            "generates": self.generates,
            "generation": None if self.generation is None else self.generation.to_json(),
            "invariants": self.rows(),
            "copies": [
                {"invariant": k.candidate, "points": list(k.points), "basis": k in self.basis}
                for k in self.copies
            ],
            "lower_bound": c.lower_bound if c.lower_bound is not None else 0,
            "upper_bound": c.upper_bound,
            "method": METHOD,
            "search": None
            if search is None
            else {
                "reached": search.reached,
                "limit": search.limit,
                "reach": search.reach(),
                "steps": [dataclasses.asdict(s) for s in search.steps],
                "seconds": round(search.seconds, 4),
            },
            "seconds": round(self.seconds, 4),
        }


#: Time for further relative invariants when generation is undecided on a model counted on
#: jets (``--further-seconds``; CPU seconds for their search, wall seconds for their proofs).
#: The step takes about 2 to 5 s for three to five conics; 0 turns it off.
DEFAULT_FURTHER_SECONDS = 60.0


def find_invariants(
    scenario: Scenario,
    points: int | None = None,
    *,
    max_points: int | None = DEFAULT_MAX_POINTS,
    max_degree: int | None = DEFAULT_MAX_DEGREE,
    max_unknowns: int = DEFAULT_MAX_UNKNOWNS,
    search_seconds: float = DEFAULT_SEARCH_SECONDS,
    seed: int = 0,
    progress=None,
    generate: bool = True,
    further_seconds: float = DEFAULT_FURTHER_SECONDS,
) -> FoundInvariants:
    """Certified count and proven invariants of ``scenario`` for ``points`` points.

    Examples
    --------
    >>> from viewinv.symbolic.presets import get_preset
    >>> found = find_invariants(get_preset("line"), 3)
    >>> found.certified, [(r["catalog"], r["measured"]) for r in found.rows()]
    (True, [('x_1/y_1', ['m1_1/m2_1'])])
    """
    start = time.perf_counter()
    bare = dataclasses.replace(scenario, candidates=())
    count = count_invariants(
        bare,
        points,
        seed=seed,
        second_method=False,
        search=True,
        max_points=max_points,
        max_degree=max_degree,
        max_unknowns=max_unknowns,
        search_seconds=search_seconds,
        progress=progress,
    )
    found = () if count.search is None else count.search.invariants
    generation = None
    if generate:
        if progress is not None:
            progress("deciding whether the invariants generate the field")
        # Generation needs the scenario's symbols only: the expanded kernel is built when the
        # count built it (cached), not for a model counted on jets (too large to expand).
        model = unexpanded_model(bare) if count.method == JET_METHOD else build_model(bare)
        # On jets with the further step on, the tower waits for the further invariants (it
        # costs most when it fails, and on the first set alone it fails at three conics on).
        defer = count.method == JET_METHOD and further_seconds > 0
        generation = decide_generation(
            model,
            count.points,
            count.upper_bound,
            count.certified,
            found,
            () if count.lower is None else count.lower.copies,
            seed=seed,
            square_roots=count.method != JET_METHOD,
            tower=not defer,
        )
        undecided = generation.generates is None and count.certified and count.search is not None
        if undecided and count.method != JET_METHOD:
            generation = _with_further(
                model, count, found, generation, max_degree, max_unknowns, seed
            )
        elif undecided:
            if progress is not None and further_seconds > 0:
                progress("further relative invariants (--further-seconds)")
            generation = _with_further_relative(
                model, count, found, generation, max_unknowns, seed, further_seconds
            )
        if defer:
            generation = _tower_after(model, count, found, generation, seed)
    added = () if generation is None else generation.added
    views = unexpanded_model(bare)  # the proofs' views and coordinates
    methods = tuple((c.name, proof_methods(c, views)) for c in (*found, *added))
    return FoundInvariants(
        scenario.name,
        count.points,
        count,
        found,
        time.perf_counter() - start,
        generation,
        methods,
    )


def _decided_again(model, count, found, generation, seed, further) -> Generation:
    """Generation decided again on the first answer's basis, ``further`` invariants offered.

    The first answer's roots are reused (:func:`decide_generation`'s ``earlier``).
    """
    return decide_generation(
        model,
        count.points,
        count.upper_bound,
        count.certified,
        found,
        generation.basis,
        seed=seed,
        square_roots=count.method != JET_METHOD,
        further=further,
        earlier=generation,
    )


def _with_further_relative(
    model, count, found, generation, max_unknowns, seed, seconds
) -> Generation:
    """Generation decided again with further relative invariants (models counted on jets).

    Only with ``seconds > 0`` (``--further-seconds``, on by default): the search of the further
    relative invariants and their proofs (three to five conics: 2 to 5 s, the proof
    infinitesimal; where the proof must substitute, it composes a large measured form with the
    model), then generation decided again with them.  The first answer is kept, its reason
    extended, when they do not decide it.
    """
    if seconds <= 0:
        return dataclasses.replace(
            generation,
            reason=f"{generation.reason}; further invariants on relative invariants the search "
            "did not need were not looked for (--further-seconds 0)",
        )
    more = further_relative_invariants(
        model,
        count.search,
        points=count.points,
        max_unknowns=max_unknowns,
        seed=seed,
        seconds=seconds,
        reserved=frozenset(c.name for c in generation.added),
    )
    said = []
    if more.unproven:
        said.append(
            f"{len(more.unproven)} further invariant(s) proposed but not proven within "
            f"--further-seconds {seconds:g} (out of time, or the proof failed)"
        )
    if not more.proven:
        said.append(more.note or "no further invariant proven")
        first = _tower_after(model, count, found, generation, seed)
        return dataclasses.replace(
            first,
            reason=f"{first.reason}; further relative invariants: {'; '.join(said)}",
            seconds=first.seconds + more.seconds,
        )
    again = _decided_again(model, count, found, generation, seed, more.proven)
    spent = generation.seconds + more.seconds + again.seconds
    if again.generates is None:
        # The first set with the tower after all (a superset's tower did not certify either).
        first, spent = _first_set(model, count, found, generation, seed, spent)
        if first.generates is not None:
            return _not_needed(first, more.proven, spent)
    kept = {c.name for c in again.added}
    left = [c.name for c in more.proven if c.name not in kept]
    if left:
        said.append(
            f"further proven invariant(s) {', '.join(left)} not added: no complete fibre witness "
            "shows them outside the set's field (they may lie in it)"
        )
    shown = {w.invariant for w in again.witnesses}
    unshown = [c.name for c in more.proven if c.name in kept and c.name not in shown]
    witnessed = sorted(shown & {c.name for c in more.proven})
    if again.generates and unshown and witnessed:
        said.append(
            f"{', '.join(unshown)} joined with no witness of need; the set with "
            f"{', '.join(witnessed)} (shown needed) but without them was not tried"
        )
    elif again.generates and unshown:
        # No witness shows them needed: the set without them is tried too (its tower, deferred
        # until now); when it certifies, that smaller set is the answer.
        first, spent = _first_set(model, count, found, generation, seed, spent)
        if first.generates is not None:
            return _not_needed(first, more.proven, spent)
        said.append(
            f"{', '.join(unshown)} joined with no witness of need; on the set without them "
            f"the tower certificate does not certify ({tower_reason(first)}): that they are "
            "needed is not shown"
        )
    extra = f" ({'; '.join(said)})" if said else ""
    return dataclasses.replace(again, reason=f"{again.reason}{extra}", seconds=spent)


def _first_set(model, count, found, generation, seed, spent) -> tuple[Generation, float]:
    """The first answer with its deferred tower tried, and the seconds spent with it."""
    first = _tower_after(model, count, found, generation, seed)
    return first, spent + first.seconds - generation.seconds


def _not_needed(first: Generation, proven, spent: float) -> Generation:
    """The first set's answer, the further invariants ``proven`` noted as not needed."""
    names = ", ".join(c.name for c in proven)
    return dataclasses.replace(
        first,
        reason=f"{first.reason} (further invariant(s) {names} proven, not needed)",
        seconds=spent,
    )


def _tower_after(model, count, found, generation, seed) -> Generation:
    """``generation`` with its deferred tower certificate tried (:func:`deferred_tower`)."""
    return deferred_tower(model, count.points, count.upper_bound, found, generation, seed=seed)


def _with_further(model, count, found, generation, max_degree, max_unknowns, seed) -> Generation:
    """Generation decided again with the search's further proven invariants offered.

    Used when the basis alone left it undecided (:mod:`viewinv.symbolic.completion`);
    the first answer is kept, its reason extended, when they do not decide it either.
    """
    further = further_invariants(
        model,
        count.search,
        points=count.points,
        max_degree=max_degree,
        max_unknowns=max_unknowns,
        seed=seed,
    )
    if not further:
        return generation
    again = _decided_again(model, count, found, generation, seed, further)
    seconds = generation.seconds + again.seconds
    if again.generates is not None:
        return dataclasses.replace(again, seconds=seconds)
    return dataclasses.replace(
        generation,
        reason=f"{generation.reason}; with {len(further)} further proven invariant(s) of the "
        f"search's ansatz offered, not decided either: {again.reason}",
        seconds=seconds,
    )
