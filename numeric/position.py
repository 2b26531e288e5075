r"""Observer position along the line from bearings to identified points (Sec. V).

Three estimators share one setting: unit bearings :math:`\ell_i` to known
points :math:`p_i`, both taken into the line frame (:class:`~viewinv.numeric.line.Line`),
where the observer is :math:`r = s k` and only the scalar :math:`s` is unknown.

* :func:`dlt_position`, the closed-form direct linear transform of Eq. (35),
  for one frame or many frames at once, optionally weighted.
* :func:`refine_position`, the maximum-likelihood estimate for isotropic
  angular noise: Gauss-Newton on the tangent-plane residuals of each bearing,
  with its standard deviation from the normal equations.
* :func:`position_crb`, the Cramer-Rao bound on the standard deviation of
  :math:`s`, against which both can be judged.

The measurement model for all three: the predicted unit direction
:math:`u_i(s) = (p_i - s k) / D_i`, :math:`D_i = \lVert p_i - s k \rVert`, and a
measured unit bearing :math:`\ell_i = u_i` perturbed by isotropic noise of
standard deviation :math:`\sigma_i` (radians) per axis of its tangent plane.
The DLT and the bound treat bearings as lines of sight, as Eq. (28) does: the
sign of :math:`\ell_i` plays no part.  The refinement uses it: bearings point
from the observer towards the points (as
:func:`~viewinv.numeric.camera.pixel2bearing` returns them).

Units: metres for positions, radians for noise and residuals.

:func:`line_frame`, :func:`line_frame_dlt` and :func:`line_frame_refine` work on checked
line-frame arrays; :mod:`viewinv.numeric.identify` shares them (they are not in ``__all__``).
"""

from dataclasses import dataclass

import numpy as np

from viewinv.errors import DegenerateGeometryError, ViewinvError

from ._validate import (
    EPS,
    as_finite,
    as_positive,
    as_vector_table,
    as_weights,
    broadcast_shape,
)
from .line import Z_AXIS, Line, as_line, orthonormal_basis

__all__ = [
    "DLT_DENOMINATOR_RTOL",
    "GN_MAX_ITERATIONS",
    "GN_STEP_FLOOR",
    "GN_STEP_TOL",
    "PositionEstimate",
    "dlt_position",
    "position_crb",
    "refine_position",
]

DLT_DENOMINATOR_RTOL = EPS
r"""Degeneracy threshold of Eq. (35): :math:`\sum w_i \ell_i^T B \ell_i \le \epsilon \sum w_i`.

For unit bearings :math:`\ell_i^T B \ell_i = \sin^2\beta_i`, with :math:`\beta_i`
the angle between bearing and line, so this says that the bearings are (in
weighted r.m.s.) within :math:`\sqrt{\epsilon} \approx 1.5\times10^{-8}` rad of the
line, where the stacked system (32) has no usable information on :math:`s`.
"""

GN_STEP_TOL = 2.0**20 * EPS
"""Gauss-Newton stops when the step is below this many standard deviations of :math:`s` (2.3e-10)."""

GN_STEP_FLOOR = 64.0 * EPS
r"""... or below this fraction of :math:`|s| + \max_i D_i`, the rounding floor of the residuals."""

GN_MAX_ITERATIONS = 50
"""Iteration cap; a frame still moving after it is reported with ``converged=False``."""

_MAX_HALVINGS = 40
_COST_RESOLUTION = 64.0 * EPS  # relative rounding of the cost, sum of squared residuals


@dataclass(frozen=True, eq=False)
class PositionEstimate:
    r"""Maximum-likelihood observer position (:func:`refine_position`).

    For a single frame the fields are scalars (``residuals`` is ``(N, 2)``);
    for a batch of frames with leading shape ``F`` they carry that shape.

    Attributes
    ----------
    position : float or numpy.ndarray, shape F
        :math:`\hat s`, metres along the line from its origin.
    point : numpy.ndarray, shape F + (3,)
        The observer :math:`o + \hat s k`, world frame, metres.
    sigma : float or numpy.ndarray, shape F
        Standard deviation of :math:`\hat s` from the Gauss-Newton normal
        equations, :math:`(J^T \Sigma^{-1} J)^{-1/2}`, metres.
    residuals : numpy.ndarray, shape F + (N, 2)
        Residuals :math:`\ell_i - u_i(\hat s)` in the tangent plane of each
        measured bearing (basis :func:`~viewinv.numeric.line.orthonormal_basis`),
        radians; their squared norm is :math:`\sin^2\angle(\ell_i, u_i)`.
    iterations : int or numpy.ndarray of int, shape F
        Gauss-Newton iterations taken.
    converged : bool or numpy.ndarray of bool, shape F
        Whether the step tolerance was met within :data:`GN_MAX_ITERATIONS`;
        false also for a frame whose cost keeps falling towards
        :math:`s \to \pm\infty` (noise larger than the angles of the bearings
        to the line), which is left where its information vanished.
    """

    position: float | np.ndarray
    point: np.ndarray
    sigma: float | np.ndarray
    residuals: np.ndarray
    iterations: int | np.ndarray
    converged: bool | np.ndarray


def dlt_position(bearings, points, line: Line = Z_AXIS, weights=None) -> float | np.ndarray:
    r"""Closed-form DLT position along the line (Eqs. 28-35).

    With unit line-frame bearings :math:`\ell_i`, line-frame points :math:`p_i`,
    :math:`k = [0, 0, 1]^T`, :math:`B = \operatorname{diag}(1, 1, 0)` and weights
    :math:`w_i` (all 1 by default) in the sums of Eq. (33):

    .. math::

        s = \frac{\sum_i w_i\, \ell_i^T (\ell_i k^T - k \ell_i^T) p_i}
                 {\sum_i w_i\, \ell_i^T B \ell_i}
          = \frac{\sum_i w_i \left[(\ell_x^2 + \ell_y^2)\, p_z
                 - \ell_z (\ell_x p_x + \ell_y p_y)\right]_i}
                 {\sum_i w_i (\ell_x^2 + \ell_y^2)_i},

    the least-squares solution of the stacked Eq. (32) with row pair :math:`i`
    scaled by :math:`\sqrt{w_i}`.  The second form is Eq. (35) with the
    :math:`\ell_z^2 p_z` terms cancelled by hand.  Bearings are scaled to unit
    length first, so the result does not depend on their arbitrary scale.

    Parameters
    ----------
    bearings : array_like, shape (N, 3) or F + (N, 3)
        World-frame bearings from the observer to the points, any non-zero
        length, either sign; a leading shape ``F`` is a batch of frames.
    points : array_like, shape (N, 3) or F + (N, 3)
        World-frame points, metres, broadcast against ``bearings``.
    line : Line
        The observer's line of motion.
    weights : array_like, broadcastable to F + (N,), optional
        Non-negative weights of the bearings.  :math:`w_i \propto 1/(\sigma_i D_i)^2`
        makes the DLT nearly as efficient as :func:`refine_position`.

    Returns
    -------
    float or numpy.ndarray, shape F
        :math:`s`, metres along the line from its origin.

    Raises
    ------
    viewinv.errors.DegenerateGeometryError
        No bearings, all weights zero, or the denominator at most
        :data:`DLT_DENOMINATOR_RTOL` times the sum of the weights (all
        bearings along the line).
    viewinv.errors.ViewinvError
        Bad shapes, non-finite values, zero bearings, negative weights.

    Examples
    --------
    >>> p = np.array([[3.0, 4.0, 10.0], [-2.0, 1.0, 0.0]])
    >>> round(dlt_position(p - [0.0, 0.0, 2.5], p), 12)
    2.5
    """
    return line_frame_dlt(*line_frame(bearings, points, line), weights)


def line_frame_dlt(ell: np.ndarray, p: np.ndarray, weights=None) -> float | np.ndarray:
    """:func:`dlt_position` of unit line-frame bearings and line-frame points (:func:`line_frame`)."""
    lead = ell.shape[:-2]
    bx, by, bz = ell[..., 0], ell[..., 1], ell[..., 2]
    den = bx * bx + by * by  # l^T B l
    num = den * p[..., 2] - bz * (bx * p[..., 0] + by * p[..., 1])
    if weights is None:
        wsum = np.full(lead, float(ell.shape[-2]))
    else:
        w = as_weights(weights, "weights", ell.shape[:-1])
        wsum = w.sum(axis=-1)
        _raise_for_first(wsum == 0, lead, "all weights are zero{at}")
        num, den = w * num, w * den
    num, den = num.sum(axis=-1), den.sum(axis=-1)
    _raise_for_first(
        den <= DLT_DENOMINATOR_RTOL * wsum,
        lead,
        "the denominator of Eq. (35) is ~0{at}: sum of w l^T B l = {value:.3g} "
        f"<= {DLT_DENOMINATOR_RTOL:.3g} * sum of w (all bearings along the line)",
        den,
    )
    s = num / den
    return float(s) if s.ndim == 0 else s


def refine_position(bearings, points, line: Line, sigma, s0=None) -> PositionEstimate:
    r"""Maximum-likelihood position along the line: Gauss-Newton on angular residuals.

    Each unit bearing :math:`\ell_i` (line frame) is compared with the predicted
    direction :math:`u_i(s) = (p_i - s k)/D_i` through the residual
    :math:`e_i = \ell_i - u_i(s)`, whose tangent-plane part is the angular error
    and whose part along :math:`u_i` is of second order:

    .. math::

        C(s) = \sum_i \frac{\lVert \ell_i - u_i(s) \rVert^2}{\sigma_i^2}
             = \sum_i \frac{2 (1 - \cos\angle(\ell_i, u_i))}{\sigma_i^2}, \qquad
        \frac{\partial e_i}{\partial s} = \frac{k - u_i u_{iz}}{D_i} \perp u_i.

    :math:`C/2` is exactly the negative log-likelihood of von Mises-Fisher noise
    of concentration :math:`1/\sigma_i^2`, and to first order that of isotropic
    Gaussian noise of :math:`\sigma_i` per tangent axis.  Unlike a projection on a
    tangent plane it tells a bearing from its opposite, so the iteration cannot
    settle where the observer would have passed a point.  Gauss-Newton steps
    :math:`\Delta s = -(J^T \Sigma^{-1} e)/(J^T \Sigma^{-1} J)` are halved while
    they do not decrease :math:`C`; the reported
    :math:`\sigma_s = (J^T \Sigma^{-1} J)^{-1/2}` at the solution is, at the true
    position, exactly :func:`position_crb`.

    Parameters
    ----------
    bearings : array_like, shape (N, 3) or F + (N, 3)
        World-frame bearings from the observer towards the points, any
        non-zero length; a leading shape ``F`` is a batch of independent
        frames, solved together.
    points : array_like, shape (N, 3) or F + (N, 3)
        World-frame points, metres.
    line : Line
        The observer's line of motion.
    sigma : float or array_like, broadcastable to F + (N,)
        Bearing noise, radians per tangent axis, positive.
    s0 : float or array_like, shape F, optional
        Starting position; default :func:`dlt_position`.

    Returns
    -------
    PositionEstimate

    Raises
    ------
    viewinv.errors.DegenerateGeometryError
        As :func:`dlt_position`; or no information on :math:`s` (every point on
        the line), or the observer on a point.
    viewinv.errors.ViewinvError
        Bad shapes or values.

    Examples
    --------
    >>> p = np.array([[3.0, 4.0, 10.0], [-2.0, 1.0, 0.0], [0.0, -5.0, 4.0]])
    >>> est = refine_position(p - [0.0, 0.0, 2.5], p, Z_AXIS, sigma=1e-3)
    >>> round(est.position, 12), bool(est.converged)
    (2.5, True)
    """
    ell, p = line_frame(bearings, points, line)
    lead = ell.shape[:-2]
    sig = as_positive(sigma, "sigma", ell.shape[:-1])
    if s0 is None:
        s = np.asarray(line_frame_dlt(ell, p), dtype=np.float64)
    else:
        s = as_finite(s0, "s0")
        if broadcast_shape(s0=s.shape, bearings=lead) != lead:
            raise ViewinvError(
                f"s0 must be a scalar or broadcastable to the frames' shape {lead}, "
                f"got shape {s.shape}"
            )
    return line_frame_refine(ell, p, line, sig, s)


def line_frame_refine(
    ell: np.ndarray, p: np.ndarray, line: Line, sig: np.ndarray, s
) -> PositionEstimate:
    """:func:`refine_position` of checked line-frame arrays (:func:`line_frame`) from ``s``."""
    lead = ell.shape[:-2]
    s = np.array(np.broadcast_to(s, lead), dtype=np.float64)
    inv_var = 1.0 / (sig * sig)

    def model(s):
        m = p.copy()
        m[..., 2] -= s[..., np.newaxis]
        D = np.linalg.norm(m, axis=-1)
        _raise_for_first(
            (D == 0).any(axis=-1), lead, "the observer coincides with a catalog point{at}"
        )
        u = m / D[..., np.newaxis]
        return ell - u, u, D

    def cost(e):
        return np.einsum("...nj,...nj,...n->...", e, e, inv_var)

    def jacobian(u, D):  # de/ds = -du/ds = (k - u u_z) / D, perpendicular to u
        J = -u * u[..., 2:3]
        J[..., 2] += 1.0
        J /= D[..., np.newaxis]
        return J, np.einsum("...nj,...nj,...n->...", J, J, inv_var)

    _raise_for_first(
        (p[..., 0] == 0).all(axis=-1) & (p[..., 1] == 0).all(axis=-1),
        lead,
        "no information on the position{at}: every point is on the line",
    )
    iterations = np.zeros(lead, dtype=int)
    active = np.ones(lead, dtype=bool)
    converged = np.zeros(lead, dtype=bool)
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        e, u, D = model(s)
        for _ in range(GN_MAX_ITERATIONS):
            J, H = jacobian(u, D)
            step = -np.einsum("...nj,...nj,...n->...", J, e, inv_var) / H
            # a frame running off to infinity (no finite optimum) stops, unconverged
            active &= np.isfinite(step) & (H > 0)
            step = np.where(active, step, 0.0)
            c0 = cost(e)
            negligible = np.maximum(
                GN_STEP_TOL / np.sqrt(H), GN_STEP_FLOOR * (np.abs(s) + D.max(axis=-1))
            )
            # A step changes the cost by about H step^2; below this size that change
            # is lost in the rounding of the cost, so the step is taken as it is.
            unresolved = np.sqrt(_COST_RESOLUTION * (1.0 + c0) / H)
            for _ in range(_MAX_HALVINGS):
                e_new, u_new, D_new = model(s + step)
                worse = (cost(e_new) > c0) & (np.abs(step) > unresolved)
                if not worse.any():
                    break
                step = np.where(worse, 0.5 * step, step)
            else:
                step = np.where(worse, 0.0, step)  # no descent left: at the minimum
                e_new, u_new, D_new = model(s + step)
            s = s + step
            e, u, D = e_new, u_new, D_new
            iterations += active
            done = active & (np.abs(step) <= negligible)
            converged |= done
            active &= ~done
            if not active.any():
                break
        _, H = jacobian(u, D)
        sigma_s = 1.0 / np.sqrt(H)
    t1, t2 = orthonormal_basis(ell)
    tangent = np.stack([np.einsum("...i,...i->...", t, e) for t in (t1, t2)], axis=-1)
    point = line.point_at(s)
    if not lead:
        return PositionEstimate(
            float(s), point, float(sigma_s), tangent, int(iterations), bool(converged)
        )
    return PositionEstimate(s, point, sigma_s, tangent, iterations, converged)


def position_crb(points, position, sigma, line: Line = Z_AXIS) -> float | np.ndarray:
    r"""Cramer-Rao bound on the standard deviation of the position along the line.

    For the measurement model of this module (isotropic angular noise
    :math:`\sigma_i` on unit bearings), :math:`\partial u_i/\partial s =
    -(k - u_i u_{iz})/D_i` lies in the tangent plane and has squared norm
    :math:`\sin^2\beta_i / D_i^2 = \rho_i^2 / D_i^4`, with :math:`\rho_i` the
    distance of :math:`p_i` from the line.  The Fisher information and the bound:

    .. math::

        I(s) = \sum_i \frac{\rho_i^2}{\sigma_i^2 D_i^4}, \qquad
        \operatorname{std}(\hat s) \ge I(s)^{-1/2}.

    Parameters
    ----------
    points : array_like, shape (N, 3) or F + (N, 3)
        World-frame points, metres.
    position : float or array_like, shape F
        True position :math:`s` of the observer along the line, metres.
    sigma : float or array_like, broadcastable to F + (N,)
        Bearing noise, radians per tangent axis, positive.
    line : Line
        The observer's line of motion.

    Returns
    -------
    float or numpy.ndarray, shape F
        :math:`I(s)^{-1/2}`, metres.

    Raises
    ------
    viewinv.errors.DegenerateGeometryError
        No points, every point on the line (:math:`I = 0`), or the observer on
        a point.

    Examples
    --------
    >>> round(position_crb([[10.0, 0.0, 0.0]], 0.0, 1e-3), 12)  # sigma D^2 / rho
    0.01
    """
    p = as_vector_table(points, "points", allow_zero=True, stacked=True)
    if p.shape[-2] == 0:
        raise DegenerateGeometryError("the Cramer-Rao bound needs at least one point, got 0")
    s = as_finite(position, "position")
    lead = broadcast_shape(points=p.shape[:-2], position=s.shape)
    q = np.broadcast_to(as_line(line).to_line_frame(p), (*lead, *p.shape[-2:]))
    sig = as_positive(sigma, "sigma", q.shape[:-1])
    rho2 = q[..., 0] ** 2 + q[..., 1] ** 2
    D2 = rho2 + (q[..., 2] - s[..., np.newaxis]) ** 2
    _raise_for_first((D2 == 0).any(axis=-1), lead, "the observer coincides with a point{at}")
    info = (rho2 / (sig * sig * D2 * D2)).sum(axis=-1)
    _raise_for_first(
        info <= 0, lead, "no information on the position{at}: every point is on the line"
    )
    crb = 1.0 / np.sqrt(info)
    return float(crb) if crb.ndim == 0 else crb


def line_frame(bearings, points, line: Line) -> tuple[np.ndarray, np.ndarray]:
    """Unit line-frame bearings and line-frame points, broadcast to one shape ``F + (N, 3)``."""
    ell = as_vector_table(bearings, "bearings", stacked=True)
    p = as_vector_table(points, "points", allow_zero=True, stacked=True)
    if ell.shape[-2] != p.shape[-2]:
        raise ViewinvError(
            f"bearings and points must pair up, got {ell.shape[-2]} bearings and "
            f"{p.shape[-2]} points"
        )
    if ell.shape[-2] == 0:
        raise DegenerateGeometryError("the position needs at least one bearing, got 0")
    try:
        lead = np.broadcast_shapes(ell.shape[:-2], p.shape[:-2])
    except ValueError:
        raise ViewinvError(
            f"bearings and points must broadcast, got shapes {ell.shape} and {p.shape}"
        ) from None
    ell = as_line(line).vectors_to_line_frame(ell)
    ell = ell / np.linalg.norm(ell, axis=-1, keepdims=True)
    p = line.to_line_frame(p)
    shape = (*lead, *ell.shape[-2:])
    return np.broadcast_to(ell, shape), np.broadcast_to(p, shape)


def _raise_for_first(bad: np.ndarray, lead: tuple[int, ...], message: str, values=None) -> None:
    """Raise DegenerateGeometryError for the first frame where ``bad`` holds.

    ``message`` may contain ``{at}`` (replaced by " in frame (i, j)" for
    batches, nothing for one frame) and ``{value}`` (that frame's value).
    """
    bad = np.asarray(bad)
    if not bad.any():
        return
    index = np.unravel_index(int(np.flatnonzero(bad)[0]), lead) if lead else ()
    if not lead:
        at = ""
    elif len(lead) == 1:
        at = f" in frame {int(index[0])}"
    else:
        at = f" in frame ({', '.join(str(int(i)) for i in index)})"
    value = float(np.asarray(values)[index]) if values is not None else None
    raise DegenerateGeometryError(message.format(at=at, value=value))
