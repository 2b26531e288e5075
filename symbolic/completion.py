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
"""

import dataclasses

from .lower import prove_invariance
from .model import OnePointModel
from .scenario import Candidate
from .search import WEDGE_DEGREE, SearchResult, wedge_proposals

__all__ = ["MAX_FURTHER", "MAX_FURTHER_POINTS", "further_invariants"]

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
            number += 1
            while f"I{number}" in names:
                number += 1  # pragma: no cover - the basis is named I1 .. In
            out.append(dataclasses.replace(cand, name=f"I{number}", origin="generation"))
            if len(out) == MAX_FURTHER:
                return tuple(out)
    return tuple(out)
