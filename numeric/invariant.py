r"""The clocking-angle view invariant (Eqs. 22-27).

For an observer on the line (the z axis of the line frame, unit direction
:math:`k`), a point :math:`p` off the line and the line span a plane whose
normal :math:`n \propto k \times p` (Eq. 22) does not depend on where the
observer is.  Its clocking angle from the x axis,

.. math::

    \tan\theta = \frac{n^T j}{n^T i} = -\frac{x}{y}, \qquad
    \theta = \operatorname{atan2}(n_y, n_x) = \operatorname{atan2}(x, -y),

is the invariant (Eq. 24).  A bearing :math:`\ell \propto p - r` with
:math:`r = r k` gives the same normal, :math:`k \times \ell \propto k \times p`
(Eq. 25), hence the same angle (Eqs. 26-27).  Both sides here are literally
one function, :math:`\theta(v)` of a line-frame vector :math:`v` (the point
:math:`p` or the bearing :math:`\ell`), so in noise-free data they agree to
the rounding of the inputs.

Sign.  A bearing of known sign (from the observer towards the point) gives
:math:`\theta \in [0, 2\pi)`.  An unsigned line of sight
(:math:`\ell \sim -\ell`) only fixes the plane, :math:`\theta \bmod \pi \in [0, \pi)`:
``signed=False``.

On the line.  When :math:`v` is (nearly) parallel to :math:`k` the plane and
its angle are undefined.  :data:`ON_LINE_SIN` is the threshold on
:math:`\sin\beta = \lVert k \times v \rVert / \lVert v \rVert`, with
:math:`\beta` the angle between :math:`v` and the line; the caller chooses
NaN (``on_line="nan"``) or :class:`~viewinv.errors.DegenerateGeometryError`
(``on_line="raise"``).  The first-order uncertainty of the angle,
:math:`\sigma_\theta = \sigma / \sin\beta` (:func:`invariant_sigma`), grows as
the bearing nears the line.

Why this implementation.  :math:`\theta = \pi - \operatorname{atan2}(x, y)`
needs no negated copy of the data; validation (finite, non-zero) and the
on-line test share one quantity, :math:`d = x^2 + y^2 - c z^2`, whose
minimum is positive and maximum finite exactly when every row is finite and
off the line.  The work runs over cache-sized blocks with preallocated
buffers, and ``atan2`` runs on contiguous copies of the block's x and y
(twice as fast as on the strided columns of an ``(N, 3)`` array), which pays
for most of the checking.  Rows that fail the fast test are looked at again
one by one, with overflow-safe scaling, before anything is reported.
"""

import threading

import numpy as np

from viewinv.errors import DegenerateGeometryError, ViewinvError

from ._validate import (
    EPS,
    as_bool,
    as_choice,
    as_positive,
    as_real,
    as_vectors,
    broadcast_shape,
    coerce_real,
    coerce_vectors,
    format_vector,
    row_label,
)
from .camera import pixel2bearing, validate_attitude
from .line import Z_AXIS, Line, as_line

__all__ = [
    "ON_LINE_SIN",
    "angle_difference",
    "bearing2invariant",
    "catalog2invariant",
    "invariant_sigma",
    "pixel2invariant",
]

ON_LINE_SIN = 2.0**26 * EPS
r"""Default threshold on :math:`\sin\beta` below which a vector is "on the line": :math:`\sqrt{\epsilon}`.

About 1.49e-8.  The line-frame components of a vector carry rounding of
order :math:`\epsilon \lVert v \rVert`, so the computed angle is off by about
:math:`\epsilon / \sin\beta`; above the threshold at least half the float64
digits of :math:`\theta` are right.
"""

TWO_PI = 2.0 * np.pi
_ON_LINE_POLICIES = ("nan", "raise")
_min, _max = np.minimum.reduce, np.maximum.reduce
_SCRATCH = threading.local()
_BLOCK_ROWS = 12288  # 288 KiB of input, 96 KiB per column: the block stays in L2


def catalog2invariant(
    points,
    line: Line = Z_AXIS,
    *,
    signed: bool = True,
    on_line: str = "nan",
    min_sin: float = ON_LINE_SIN,
) -> np.ndarray:
    r"""Clocking angle of catalog points about the line (Eqs. 22-24).

    In the line frame, with :math:`[x, y, z]^T = R (p - o)`,

    .. math::

        n \propto k \times p, \qquad
        \tan\theta = -\frac{x}{y}, \qquad
        \theta = \operatorname{atan2}(x, -y) \in [0, 2\pi).

    Parameters
    ----------
    points : array_like, shape (..., 3)
        Catalog points, world frame, metres.
    line : Line
        The observer's line of motion; default the z axis.
    signed : bool
        True: :math:`\theta \in [0, 2\pi)`, to match bearings of known sign.
        False: :math:`\theta \bmod \pi \in [0, \pi)`, to match unsigned lines of sight.
    on_line : {"nan", "raise"}
        What to do with a point on the line (:math:`\sin\beta \le` ``min_sin``,
        :math:`\beta` the angle of :math:`p - o` to the line, or :math:`p = o`).
    min_sin : float
        Threshold on :math:`\sin\beta`, default :data:`ON_LINE_SIN`.

    Returns
    -------
    numpy.ndarray, shape (...)
        Clocking angles, radians; NaN on the line when ``on_line="nan"``.

    Raises
    ------
    viewinv.errors.ViewinvError
        A non-finite point, a bad shape or argument.
    viewinv.errors.DegenerateGeometryError
        A point on the line when ``on_line="raise"``.

    Examples
    --------
    >>> catalog2invariant([[0.0, -1.0, 5.0], [1.0, 0.0, 0.0], [0.0, 0.0, 3.0]]).tolist()
    [0.0, 1.5707963267948966, nan]
    """
    v = coerce_vectors(points, "points")
    if as_line(line).is_z_axis:
        origin = rotation = None
    else:
        origin = line.origin
        rotation = None if line.is_along_z else line.rotation
    return _invariant(v, "points", origin, rotation, signed, on_line, min_sin, allow_zero=True)


def bearing2invariant(
    bearings,
    line: Line = Z_AXIS,
    *,
    signed: bool = True,
    on_line: str = "nan",
    min_sin: float = ON_LINE_SIN,
) -> np.ndarray:
    r"""Clocking angle of bearings about the line (Eqs. 25-27).

    In the line frame, with :math:`[\ell_x, \ell_y, \ell_z]^T = R \ell`,

    .. math::

        n \propto k \times \ell, \qquad
        \tan\theta = -\frac{\ell^T i}{\ell^T j}, \qquad
        \theta = \operatorname{atan2}(\ell_x, -\ell_y) \in [0, 2\pi).

    The same function as :func:`catalog2invariant`: for
    :math:`\ell \propto p - r(s)` the two agree for every observer position
    :math:`s` on the line.

    Parameters
    ----------
    bearings : array_like, shape (..., 3)
        Directions from the observer towards the points, world frame, any
        non-zero length.
    line : Line
        The observer's line of motion (only its direction matters here).
    signed : bool
        True: bearings of known sign, :math:`\theta \in [0, 2\pi)`.  False:
        unsigned lines of sight, :math:`\theta \bmod \pi \in [0, \pi)`.
    on_line : {"nan", "raise"}
        What to do with a bearing along the line (:math:`\sin\beta \le` ``min_sin``).
    min_sin : float
        Threshold on :math:`\sin\beta`, default :data:`ON_LINE_SIN`.

    Returns
    -------
    numpy.ndarray, shape (...)
        Clocking angles, radians; NaN along the line when ``on_line="nan"``.

    Raises
    ------
    viewinv.errors.ViewinvError
        A non-finite or zero bearing, a bad shape or argument.
    viewinv.errors.DegenerateGeometryError
        A bearing along the line when ``on_line="raise"``.

    Examples
    --------
    >>> p, r = np.array([3.0, 4.0, 7.0]), np.array([0.0, 0.0, -2.0])
    >>> float(bearing2invariant(p - r)) == float(catalog2invariant(p))
    True
    >>> float(bearing2invariant(r - p, signed=False)) == float(catalog2invariant(p, signed=False))
    True
    """
    v = coerce_vectors(bearings, "bearings")
    rotation = None if as_line(line).is_along_z else line.rotation
    return _invariant(v, "bearings", None, rotation, signed, on_line, min_sin, allow_zero=False)


def pixel2invariant(
    uv,
    K,
    T,
    line: Line = Z_AXIS,
    *,
    signed: bool = True,
    on_line: str = "nan",
    min_sin: float = ON_LINE_SIN,
) -> np.ndarray:
    r"""Clocking angle straight from pixel coordinates (Eq. 27 with Eq. 9).

    .. math::

        \tan\theta = -\frac{\bar u^T H^{-T} i}{\bar u^T H^{-T} j}, \qquad
        H^{-1} = T^T K^{-1},

    evaluated as :func:`bearing2invariant` of :func:`~viewinv.numeric.camera.pixel2bearing`
    (bearings in front of the camera, so ``signed=True`` is meaningful), with the
    rotation into the line frame folded into :math:`T`.

    Parameters
    ----------
    uv : array_like, shape (..., 2)
        Pixel coordinates, pixels.
    K : array_like, shape (3, 3)
        Calibration matrix (Eq. 7).
    T : array_like, shape (3, 3)
        World-to-camera rotation (Eq. 5).
    line : Line
        The observer's line of motion.
    signed, on_line, min_sin
        As for :func:`bearing2invariant`.

    Returns
    -------
    numpy.ndarray, shape (...)
        Clocking angles, radians.

    Examples
    --------
    >>> K = [[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]]
    >>> round(float(pixel2invariant([1120.0, 240.0], K, np.eye(3))), 12)  # bearing [1, 0, 1]
    1.570796326795
    """
    if as_line(line).is_along_z:
        return bearing2invariant(
            pixel2bearing(uv, K, T), line, signed=signed, on_line=on_line, min_sin=min_sin
        )
    # Fold the line frame into the attitude: R T^T K^{-1} u = (T R^T)^T K^{-1} u gives
    # line-frame bearings without a second pass over the data.
    T_line = validate_attitude(T) @ line.rotation.T
    return bearing2invariant(
        pixel2bearing(uv, K, T_line), Z_AXIS, signed=signed, on_line=on_line, min_sin=min_sin
    )


def invariant_sigma(bearings, sigma, line: Line = Z_AXIS) -> np.ndarray:
    r"""First-order standard deviation of the clocking angle from bearing noise.

    For a unit bearing :math:`\ell` perturbed by isotropic noise of standard
    deviation :math:`\sigma` (radians, per axis of its tangent plane),
    :math:`\theta` changes only with the component of the perturbation
    perpendicular to the plane of :math:`k` and :math:`\ell`, with gradient
    :math:`\lVert\nabla\theta\rVert = 1/\sin\beta`:

    .. math::

        \sigma_\theta = \frac{\sigma}{\sin\beta}, \qquad
        \sin\beta = \frac{\lVert k \times \ell \rVert}{\lVert \ell \rVert}.

    The same for signed and unsigned angles.  Infinite for a bearing exactly
    along the line.

    Parameters
    ----------
    bearings : array_like, shape (..., 3)
        World-frame bearings, any non-zero length.
    sigma : float or array_like, broadcastable to shape (...)
        Bearing noise, radians, positive.
    line : Line
        The observer's line of motion (only its direction matters).

    Returns
    -------
    numpy.ndarray, shape (...)
        :math:`\sigma_\theta`, radians.

    Examples
    --------
    >>> invariant_sigma([[1.0, 0.0, 0.0], [1.0, 0.0, 1.0]], 1e-3).round(12).tolist()
    [0.001, 0.001414213562]
    """
    ell = as_vectors(bearings, "bearings")
    s = as_positive(sigma, "sigma", ell.shape[:-1])
    xy = ell if as_line(line).is_along_z else ell @ line.rotation.T
    rho = np.hypot(xy[..., 0], xy[..., 1])
    norm = np.linalg.norm(ell, axis=-1)
    out = np.full(rho.shape, np.inf)
    np.divide(s * norm, rho, out=out, where=rho > 0)
    return out[()]


def angle_difference(a, b, period: float = TWO_PI) -> np.ndarray:
    r"""Difference of angles wrapped to :math:`[-P/2, P/2)`.

    .. math::

        \Delta = (a - b) - P \operatorname{round}\left(\frac{a - b}{P}\right),

    exact for :math:`|a - b| < P/2`.  NaN in, NaN out.

    Parameters
    ----------
    a, b : array_like
        Angles, radians (broadcast together).
    period : float
        :math:`P`, radians: :math:`2\pi` for signed clocking angles, :math:`\pi`
        for unsigned ones.

    Returns
    -------
    numpy.ndarray
        :math:`\Delta`, radians.

    Examples
    --------
    >>> round(float(angle_difference(0.1, 2 * np.pi - 0.1)), 12)
    0.2
    >>> float(angle_difference(np.pi, 0.0))
    -3.141592653589793
    """
    period = as_real(period, "period", positive=True)
    a, b = coerce_real(a, "a"), coerce_real(b, "b")
    broadcast_shape(a=a.shape, b=b.shape)
    d = np.subtract(a, b)
    half = 0.5 * period
    r = d - period * np.round(d / period)
    r = np.where(r >= half, r - period, r)
    r = np.where(r < -half, r + period, r)
    return r[()]


def _invariant(
    v: np.ndarray,
    name: str,
    origin: np.ndarray | None,
    rotation: np.ndarray | None,
    signed: bool,
    on_line: str,
    min_sin: float,
    *,
    allow_zero: bool,
) -> np.ndarray:
    """Check the options, run the block kernel, apply the on-line policy."""
    as_choice(on_line, "on_line", _ON_LINE_POLICIES)
    signed = as_bool(signed, "signed")
    if not 0.0 <= as_real(min_sin, "min_sin") < 1.0:
        raise ViewinvError(f"min_sin must be in [0, 1), got {min_sin!r}")
    flat = v.reshape(-1, 3)
    theta, on = _clocking_angle_blocks(
        flat, name, v.shape, origin, rotation, signed, min_sin, allow_zero
    )
    if on.size:
        if on_line == "raise":
            i = int(on[0])
            raise DegenerateGeometryError(
                f"{row_label(name, i, v.shape)} = {format_vector(flat[i])} is on the line "
                f"(sin of its angle to the line <= min_sin = {min_sin:.3g}): "
                "its clocking angle (Eq. 24) is undefined"
            )
        theta[on] = np.nan
    return theta.reshape(v.shape[:-1])[()]


def _scratch() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """This thread's work buffers for one block, allocated once and reused.

    A fresh allocation of a few hundred KiB is mapped anew by the C library
    and page-faults on first touch at every call, which costs as much as the
    ``atan2`` for mid-sized inputs.
    """
    bufs = getattr(_SCRATCH, "bufs", None)
    if bufs is None:
        bufs = (
            np.empty((3, _BLOCK_ROWS)),  # line-frame x, y, z, one row each
            np.empty((3, _BLOCK_ROWS)),  # points minus the line origin
            np.empty(3 * _BLOCK_ROWS),  # squares
            np.empty(_BLOCK_ROWS),  # d = x^2 + y^2 - c z^2
        )
        _SCRATCH.bufs = bufs
    return bufs


def _clocking_angle_blocks(
    flat: np.ndarray,
    name: str,
    shape: tuple[int, ...],
    origin: np.ndarray | None,
    rotation: np.ndarray | None,
    signed: bool,
    min_sin: float,
    allow_zero: bool,
) -> tuple[np.ndarray, np.ndarray]:
    r"""The clocking angle of each row of ``flat``, block by block.

    Signed, :math:`\theta = \pi - \operatorname{atan2}(x, y) \in [0, 2\pi)`;
    unsigned, :math:`\theta \bmod \pi = \pi/2 + \arctan(y/x) \in [0, \pi)`
    (both sides of the identity have tangent :math:`-x/y`).  Per block of
    rows: the test quantity :math:`d = x^2 + y^2 - c z^2` as one elementwise
    square and one matrix-vector product; the line-frame :math:`x, y` laid out
    contiguously (a copy on the z axis, a 3x3 matrix product otherwise), so
    that the inverse tangent runs at full vector speed; three reductions.

    Returns the angles and the flat indices of rows on the line.  Invariant on
    return: every row not listed is finite, off the line, and has
    :math:`0 \le \theta <` period.
    """
    m = flat.shape[0]
    theta = np.empty(m)
    on_line: list[np.ndarray] = []
    # rho^2 <= c z^2  <=>  sin(beta) <= min_sin, with c = t^2 / (1 - t^2).
    c = min_sin * min_sin / (1.0 - min_sin * min_sin)
    w = np.array([1.0, 1.0, -c])
    period = TWO_PI if signed else np.pi
    simple = origin is None and rotation is None
    origin_column = None if origin is None else origin[:, np.newaxis]
    cols_buf, moved_buf, sq_buf, d_buf = _scratch()
    n_views = -1
    # y / x at x = 0 when unsigned; squares of huge rows (the slow path sorts them out)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for i0 in range(0, m, _BLOCK_ROWS):
            n = min(_BLOCK_ROWS, m - i0)
            if n != n_views:  # views of the buffers for blocks of n rows
                n_views = n
                cols, moved, d = cols_buf[:, :n], moved_buf[:, :n], d_buf[:n]
                sq = sq_buf[: 3 * n].reshape((n, 3) if simple else (3, n))
                x, y, xy = cols[0], cols[1], cols[:2]
            blk = flat[i0 : i0 + n]
            if simple:
                np.multiply(blk, blk, out=sq)
                np.matmul(sq, w, out=d)
                np.copyto(xy, blk[:, :2].T)
            else:
                if rotation is None:
                    np.subtract(blk.T, origin_column, out=cols)
                elif origin is None:
                    np.matmul(rotation, blk.T, out=cols)
                else:  # subtract the origin before rotating: no cancellation against R o
                    np.subtract(blk.T, origin_column, out=moved)
                    np.matmul(rotation, moved, out=cols)
                np.multiply(cols, cols, out=sq)
                np.matmul(w, sq, out=d)
            th = theta[i0 : i0 + n]
            if signed:
                np.arctan2(x, y, out=th)
                np.subtract(np.pi, th, out=th)  # atan2(x, -y) = pi - atan2(x, y)
            else:
                np.divide(y, x, out=th)
                np.arctan(th, out=th)
                np.add(th, 0.5 * np.pi, out=th)
            # NaN fails both tests, a zero or on-line row the first, an infinity one of them.
            if not (_min(d) > 0 and _max(d) < np.inf):
                bad = np.flatnonzero(~((d > 0) & (d < np.inf)))
                on = _check_rows(flat, bad + i0, name, shape, origin, rotation, c, allow_zero)
                if on.size:
                    on_line.append(on)
            # Rounded up to the period: that is angle 0.  Written as "not <" so that a NaN
            # (a row on the line, masked later) does not hide another row's wrap.
            if not (_max(th) < period):
                th[th >= period] = 0.0
    on = np.concatenate(on_line) if on_line else np.empty(0, dtype=np.intp)
    return theta, on


def _check_rows(
    flat: np.ndarray,
    rows: np.ndarray,
    name: str,
    shape: tuple[int, ...],
    origin: np.ndarray | None,
    rotation: np.ndarray | None,
    c: float,
    allow_zero: bool,
) -> np.ndarray:
    """Slow path for the rows the fast test flagged: raise for bad input, return on-line rows.

    ``rows`` are flat indices into ``flat``, the caller's vectors.  The
    line-frame coordinates are recomputed for them and rescaled by their
    largest component, which makes the on-line test immune to overflow and
    underflow of the squares.
    """
    given = flat[rows]
    finite = np.isfinite(given).all(axis=1)
    if not finite.all():
        j = int(np.flatnonzero(~finite)[0])
        raise ViewinvError(
            f"{row_label(name, int(rows[j]), shape)} must be finite, got {format_vector(given[j])}"
        )
    zero = ~(given != 0).any(axis=1)
    if zero.any() and not allow_zero:
        j = int(np.flatnonzero(zero)[0])
        raise ViewinvError(
            f"{row_label(name, int(rows[j]), shape)} must be non-zero, got {format_vector(given[j])}"
        )
    q = given if origin is None else given - origin
    if rotation is not None:
        q = q @ rotation.T
    if not np.isfinite(q).all():
        j = int(np.flatnonzero(~np.isfinite(q).all(axis=1))[0])
        raise ViewinvError(
            f"{row_label(name, int(rows[j]), shape)} = {format_vector(given[j])} "
            "overflows in the line frame"
        )
    scale = np.max(np.abs(q), axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = q / scale
    rho2 = u[:, 0] * u[:, 0] + u[:, 1] * u[:, 1]
    on = (scale[:, 0] == 0) | (rho2 <= c * u[:, 2] * u[:, 2])
    return rows[on]
