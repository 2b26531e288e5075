r"""Second method: first-order Jacobian ranks at sampled unknowns.

At a generic catalog point :math:`p`, an invariant :math:`g(p) = f(u(p, c))`
satisfies :math:`\nabla_p g = J_p^T \nabla f` and
:math:`0 = \partial g / \partial c = J_c^T \nabla f`, so

.. math:: \nabla_p g \in V(c) = \{ J_p^T l : J_c^T l = 0 \}

for every value of the unknowns :math:`c` and every view.  The orthogonal
complement of :math:`V(c)` is the projection on the catalog coordinates of
:math:`\ker [J_p \mid J_c]`, which is spanned by the kernel templates
evaluated at :math:`c`.  Stacking these projections over several sampled
:math:`c` gives

.. math:: n \le 3d - \operatorname{rank}\bigl[\pi_p \ker J(p, c_1), \dots, \pi_p \ker J(p, c_S)\bigr].

The bound uses first derivatives only.  It can be weaker than the Lie
closure (it sees the span of the kernels at finitely many :math:`c`, not
their brackets); it is reported beside the closure as a cross-check.
"""

import random
from dataclasses import dataclass

from viewinv.errors import ViewinvError

from .closure import EvaluationPoint, FlintTemplates, TemplateEvaluator
from .model import GLOBAL, OnePointModel
from .rank import PRIME, EvaluationError, block_rank, dense_rank

__all__ = ["JacobianBound", "jacobian_bound"]

_MAX_TRIES = 8


@dataclass(frozen=True)
class JacobianBound:
    """Upper bound from sampled Jacobian kernels, with its evaluation data."""

    value: int
    rank: int
    samples: int
    n_coordinates: int
    prime: int
    seed: int


def jacobian_bound(
    model: OnePointModel, d: int, *, samples: int | None = None, seed: int = 2, prime: int = PRIME
) -> JacobianBound:
    """The second method's upper bound for ``d`` points.

    Parameters
    ----------
    samples : int, optional
        How many values of the unknowns to sample; default ``len(unknowns) + 2``.
    """
    if not model.expanded:
        raise ViewinvError("the first-order bound needs the expanded kernel templates")
    n_c = len(model.unknowns)
    samples = samples if samples is not None else n_c + 2
    if n_c == 0:
        samples = 1
    kernel = [t for t in model.generators if t.origin.startswith("ker J")]
    n_p = len(model.coordinates)
    for attempt in range(_MAX_TRIES):
        rng = random.Random(seed + attempt)
        base = EvaluationPoint.draw(n_p, n_c, d, rng.randrange(2**32), prime)
        try:
            rank = _stacked_rank(model, kernel, base, samples, rng, prime)
        except EvaluationError:
            continue
        return JacobianBound(n_p * d - rank, rank, samples, n_p * d, prime, seed + attempt)
    raise EvaluationError(f"no point without a vanishing denominator in {_MAX_TRIES} draws")


def _stacked_rank(model, kernel, base, samples, rng, prime) -> int:
    """Rank of the p-parts of the kernel templates at ``samples`` values of the unknowns."""
    n_p = len(model.coordinates)
    d = base.d
    local_cols, global_cols = [], []
    flint = FlintTemplates(model)  # converted once, evaluated at every sample
    for _ in range(samples):
        c = tuple(rng.randrange(1, prime) for _ in model.unknowns)
        point = EvaluationPoint(prime, base.seed, base.coordinates, c)
        ev = TemplateEvaluator(model, point, flint)
        for t in kernel:
            cols = ev.columns(t)
            (global_cols if t.kind == GLOBAL else local_cols).append(cols.per_point)
    local_blocks = [[[col[i][r] for col in local_cols] for r in range(n_p)] for i in range(d)]
    global_blocks = [[[col[i][r] for col in global_cols] for r in range(n_p)] for i in range(d)]
    if not local_cols:
        local_blocks = [[] for _ in range(d)]
    if not global_cols:
        return sum(_local_rank(b, prime) for b in local_blocks)
    return block_rank(local_blocks, global_blocks, [], prime)


def _local_rank(block, prime) -> int:
    return dense_rank(block, prime) if block and block[0] else 0
