"""Scoring an identification against a simulated scene's truth (Sec. VI benchmarks and demos).

A :class:`~viewinv.applications.scenes.Scene` records, for each bearing, the
catalog row it belongs to (``-1`` for a spurious detection);
:func:`score_identification` counts how many of the matches an
identification claims are right, wrong, ambiguous or left unmatched.
"""

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .scenes import Scene

__all__ = ["IdentificationScore", "score_identification"]


@dataclass(frozen=True)
class IdentificationScore:
    """An identification of a scene's bearings, scored against the truth.

    Attributes
    ----------
    bearings, real, spurious : int
        Bearings in the scene, of them real detections and spurious ones.
    matched, correct, wrong : int
        Bearings matched to one catalog point; of them to the right one and
        to a wrong one (a spurious detection matched to anything is wrong).
    ambiguous, ambiguous_with_truth : int
        Bearings left with several candidates; of them, those whose
        candidates include the right point.
    unmatched, spurious_rejected : int
        Bearings matched to nothing; of the spurious detections, those
        left unmatched.
    """

    bearings: int
    real: int
    spurious: int
    matched: int
    correct: int
    wrong: int
    ambiguous: int
    ambiguous_with_truth: int
    unmatched: int
    spurious_rejected: int


def score_identification(scene: "Scene", identification) -> IdentificationScore:
    """Score an identification of ``scene.bearings`` against ``scene.truth``.

    Parameters
    ----------
    scene : Scene
    identification
        Anything with the attributes of
        :class:`~viewinv.numeric.identify.Identification`: ``observations``
        and ``catalog_index`` (matched bearings and their catalog rows),
        ``ambiguous`` (bearing to candidate rows) and ``unmatched``.

    Returns
    -------
    IdentificationScore

    Examples
    --------
    >>> import types
    >>> from viewinv.applications.scenes import train_scene
    >>> sc = train_scene(position=300.0, seed=1)
    >>> real = np.flatnonzero(sc.truth >= 0)
    >>> perfect = types.SimpleNamespace(observations=real, catalog_index=sc.truth[real],
    ...     ambiguous={}, unmatched=np.flatnonzero(sc.truth < 0))
    >>> score = score_identification(sc, perfect)
    >>> score.correct == score.real, score.wrong, score.spurious_rejected
    (True, 0, 2)
    """
    truth = scene.truth
    obs = np.asarray(identification.observations, dtype=np.intp)
    rows = np.asarray(identification.catalog_index, dtype=np.intp)
    correct = int(np.sum(truth[obs] == rows)) if obs.size else 0
    ambiguous = dict(identification.ambiguous)
    with_truth = sum(1 for o, cands in ambiguous.items() if truth[o] in cands)
    unmatched = np.asarray(identification.unmatched, dtype=np.intp)
    return IdentificationScore(
        bearings=int(truth.size),
        real=int(np.sum(truth >= 0)),
        spurious=int(np.sum(truth < 0)),
        matched=int(obs.size),
        correct=correct,
        wrong=int(obs.size) - correct,
        ambiguous=len(ambiguous),
        ambiguous_with_truth=int(with_truth),
        unmatched=int(unmatched.size),
        spurious_rejected=int(np.sum(truth[unmatched] < 0)) if unmatched.size else 0,
    )
