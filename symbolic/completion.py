r"""Further proven invariants offered to the generation step: the search's candidates it did not need.

The search stops proving candidates once their copies reach the certified
count (:mod:`viewinv.symbolic.search`): a transcendence basis.  A basis need
not generate the field (two points of the plane under a rotation: the search
keeps :math:`x_1^2 + y_1^2` and :math:`x_1 x_2 + y_1 y_2`, the determinant
:math:`x_1 y_2 - x_2 y_1` is algebraic over them but not in their field).
When generation is not decided with the basis alone,
:func:`further_invariants` goes back to the wedge ansatz steps the search ran
(same points, degrees, seeds: cached) and the same degrees on one more point,
proves exactly every candidate they propose that the basis does not list, and
returns them; the generation step
(:mod:`viewinv.symbolic.generation`) may then add copies of them, each one's
need shown by a witness, and certify the larger set.  Nothing here is part of
a certificate: every invariant returned is proven like the search's own
(:func:`~viewinv.symbolic.lower.prove_invariance`), and the certificate is
the generation step's.

On models counted on jets the search's invariants are monomials in relative
invariants and there are no wedge candidates: :func:`further_relative_invariants`
looks for relative invariants beyond the search's (only when given time:
``--further-seconds``), proves the invariants built on them in a child process
with a wall-time limit, and returns them for the generation step to add when a
fibre witness (:mod:`viewinv.symbolic.fibre`) shows one outside the set's field.
"""

import dataclasses
import multiprocessing
import time
from dataclasses import dataclass

from .lower import prove_invariance
from .model import OnePointModel
from .normalize import tuple_bound
from .rank import EvaluationError
from .relative import further_relative_proposals
from .scenario import Candidate
from .search import WEDGE_DEGREE, SearchResult, relative_candidates, wedge_proposals

__all__ = [
    "MAX_FURTHER",
    "MAX_FURTHER_POINTS",
    "FurtherRelative",
    "further_invariants",
    "further_relative_invariants",
]

#: At most this many further invariants are proven and offered.
MAX_FURTHER = 8
#: The wedge ansatz is also run one point beyond the search's largest tuple, up to this many points.
MAX_FURTHER_POINTS = 3


def further_invariants(
    model: OnePointModel,
    search: SearchResult,
    *,
    points: int,
    max_degree: int | None,
    max_unknowns: int,
    seed: int,
) -> tuple[Candidate, ...]:
    """Proven invariants of the search's wedge steps that the basis does not already list.

    Parameters
    ----------
    model : OnePointModel
        The scenario's model (expanded: the proofs substitute its views).
    search : SearchResult
        The search that found the basis (its steps say which ansatz was run).
    points : int
        The number of points ``d``: one more point per tuple than the search went to is tried
        when ``d`` and :data:`MAX_FURTHER_POINTS` allow (the signed area of three points of
        the plane under a rigid motion, which the squared distances do not give).
    max_degree, max_unknowns, seed
        As given to the search (the same ansatz, hence the same cached candidates).

    Returns
    -------
    tuple of Candidate
        Named after the basis (``I3``, ...), origin ``"generation"``; at most
        :data:`MAX_FURTHER`, fewest points first.
    """
    wedge_degree = WEDGE_DEGREE if max_degree is None else max_degree
    have = {c.catalog for c in search.invariants}
    names = {c.name for c in search.invariants}
    number = len(search.invariants)
    out: list[Candidate] = []
    ran = {(s.points, s.degree) for s in search.steps if s.method == "wedge" and not s.note}
    if ran:
        k_max = max(k for k, _ in ran)
        if k_max < min(points, MAX_FURTHER_POINTS):
            top = max(deg for k, deg in ran if k == k_max)
            ran |= {(k_max + 1, deg) for deg in range(1, top + 1)}
    steps = sorted(ran)
    for k, degree in steps:
        for cand in wedge_proposals(model, k, degree, wedge_degree, seed + 101 * k, max_unknowns):
            if cand.catalog in have or -cand.catalog in have:
                continue
            have.add(cand.catalog)
            if not all(p.holds for p in prove_invariance(cand, model)):
                continue  # pragma: no cover - the ansatz's candidates hold (sampled at two primes)
            number = _next_number(names, number)
            out.append(dataclasses.replace(cand, name=f"I{number}", origin="generation"))
            if len(out) == MAX_FURTHER:
                return tuple(out)
    return tuple(out)


def _next_number(names: set[str], number: int) -> int:
    """The first ``n > number`` whose name ``I<n>`` is not in ``names``."""
    number += 1
    while f"I{number}" in names:
        number += 1
    return number


@dataclass(frozen=True)
class FurtherRelative:
    """What :func:`further_relative_invariants` found: proven invariants, and what it could not.

    ``proven`` are named after the basis (origin ``"generation"``); ``unproven`` the
    proposals whose exact proof did not finish within the time given, or failed (their
    catalog forms and which, as text); ``note`` says why nothing was proposed, when nothing
    was; ``seconds`` the wall time spent (search and proofs).
    """

    proven: tuple[Candidate, ...]
    unproven: tuple[str, ...]
    note: str
    seconds: float


#: What :func:`_prove_within` can answer.
PROVEN, REFUTED, OUT_OF_TIME, FAILED = "proven", "refuted", "out of time", "failed"


def _prove_within(candidate: Candidate, model: OnePointModel, seconds: float) -> str:
    """``prove_invariance`` in a forked child, given ``seconds`` of wall time.

    Returns :data:`PROVEN` or :data:`REFUTED` (the child's exact answer, the only thing that
    crosses the pipe), :data:`OUT_OF_TIME`, or :data:`FAILED` when the child raised or died
    (no answer is trusted then).  The child is killed and reaped in every case.  Where forking
    is not available (not on Linux) the proof runs here, without a limit.
    """
    try:
        ctx = multiprocessing.get_context("fork")
    except ValueError:  # pragma: no cover - no fork on this platform
        return PROVEN if all(p.holds for p in prove_invariance(candidate, model)) else REFUTED
    recv, send = ctx.Pipe(duplex=False)

    def child():  # pragma: no cover - runs in the forked process
        try:
            holds = all(p.holds for p in prove_invariance(candidate, model))
        except BaseException:  # any failure means no answer
            send.send(FAILED)
        else:
            send.send(PROVEN if holds else REFUTED)
        send.close()

    proc = ctx.Process(target=child, daemon=True)
    try:
        proc.start()
        send.close()
        if not recv.poll(max(seconds, 0.0)):
            return OUT_OF_TIME
        try:
            answer = recv.recv()
        except EOFError:
            return FAILED
        return answer if answer in (PROVEN, REFUTED, FAILED) else FAILED
    finally:
        proc.kill()
        proc.join()
        recv.close()


def further_relative_invariants(
    model: OnePointModel,
    search: SearchResult,
    *,
    points: int,
    max_unknowns: int,
    seed: int,
    seconds: float,
    reserved: frozenset[str] = frozenset(),
) -> FurtherRelative:
    r"""Invariants built on relative invariants the search did not need, proven within ``seconds``.

    For models counted on jets the search's invariants are monomials in relative invariants
    (:mod:`viewinv.symbolic.relative`); their field can be smaller than the field of
    invariants although it has its transcendence degree (three conics: every invariant the
    search finds is a function of the coefficients of :math:`\det(s Q_1 + t Q_2 + u Q_3)`,
    and ``tr(adj(Q_3) Q_2 adj(Q_1) Q_2)`` is not).  The weights are tried again on the
    largest tuple the relative step ran on and on one point more (up to
    :data:`MAX_FURTHER_POINTS`; :func:`~viewinv.symbolic.relative.further_relative_proposals`),
    and each proposal is
    proven exactly (:func:`~viewinv.symbolic.lower.prove_invariance`) in a child process
    given what is left of ``seconds``: a proof that does not finish in time is reported,
    not used.  Names are the next free ``I<n>`` after the search's, avoiding ``reserved``
    (the generation step's roots).

    Parameters
    ----------
    model : OnePointModel
        The model the search ran on (unexpanded for a model counted on jets).
    search : SearchResult
        The search that found the basis (its relative steps say which tuples were tried).
    points : int
        The number of points ``d``.
    max_unknowns, seed
        As given to the search.
    seconds : float
        CPU seconds for the further search, then wall seconds for the proofs (what is left).
    reserved : frozenset of str
        Names not to use.

    Returns
    -------
    FurtherRelative
        The proven invariants, the proposals not proven in time (or whose proof failed), and
        why nothing was proposed when nothing was.
    """
    start = time.perf_counter()
    ran = [s.points for s in search.steps if s.method == "relative"]
    if not ran:
        return FurtherRelative((), (), "the search ran no relative-invariant step", 0.0)
    top = max(ran)
    # The largest tuple the relative step ran on, and one point more (as the wedge's further
    # candidates): four conics need only pairs for the count, the further seed has three.
    sizes = [k for k in (top, top + 1) if k <= points and (k == top or k <= MAX_FURTHER_POINTS)]
    cands, notes = [], []
    deadline = time.process_time() + seconds
    for k in sizes:
        try:
            found = further_relative_proposals(
                model,
                k,
                tuple_bound(model, k, seed),
                max_unknowns=max_unknowns,
                deadline=deadline,
                seed=seed,
                with_base=k > top,
            )
            more = relative_candidates(model, k, found.forms)
        except EvaluationError as exc:
            notes.append(f"{k} points: {exc}")
            continue
        if not more:
            notes.append(f"{k} points: {found.note or 'no new form'}")
        cands += more
    if not cands:
        return FurtherRelative((), (), "; ".join(notes), time.perf_counter() - start)
    names = {c.name for c in search.invariants} | set(reserved)
    number = len(search.invariants)
    proven, unproven = [], []
    for cand in cands[:MAX_FURTHER]:
        left = seconds - (time.perf_counter() - start)
        answer = _prove_within(cand, model, left) if left > 0 else OUT_OF_TIME
        if answer in (OUT_OF_TIME, FAILED):
            unproven.append(f"{cand.catalog} ({answer})")
            continue
        if answer == REFUTED:
            continue  # pragma: no cover - the proposals are relative invariants (sampled)
        number = _next_number(names, number)
        names.add(f"I{number}")
        proven.append(dataclasses.replace(cand, name=f"I{number}", origin="generation"))
    return FurtherRelative(tuple(proven), tuple(unproven), "", time.perf_counter() - start)
