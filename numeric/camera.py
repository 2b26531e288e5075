r"""Calibrated pinhole camera: pixels to world-frame bearings and back (Eqs. 5-9).

The camera looks along its own +z axis.  A world-frame direction
:math:`\ell` is rotated into the camera frame by the attitude
:math:`T \in SO(3)` (Eq. 5), pierces the camera's :math:`z = 1` plane at
:math:`\bar x = T\ell / (T\ell)_z` and lands on pixel
:math:`\bar u = K \bar x` (Eqs. 6-8), with the calibration matrix of Eq. (7)

.. math::

    K = \begin{bmatrix} d_x & \alpha & u_p \\ 0 & d_y & v_p \\ 0 & 0 & 1 \end{bmatrix}.

The inverse homography is :math:`H^{-1} = T^T K^{-1}` (Eq. 9), with
:math:`K^{-1}` written out analytically.

Pixels are a projective measurement: a direction and its opposite land on
the same pixel.  :func:`pixel2bearing` returns the direction in front of the
camera (:math:`(T\ell)_z > 0`); :func:`bearing2pixel` reports bearings that
are behind the camera in its ``in_front`` mask and gives them NaN pixels,
rather than silently projecting the opposite direction.

Units: pixels for ``uv`` and for the entries of :math:`K` (``d_x``, ``d_y``
are focal length over pixel pitch); bearings are unitless, world frame.
"""

import numpy as np

from viewinv.errors import ViewinvError

from ._validate import (
    EPS,
    as_matrix3,
    as_vectors,
    coerce_real,
    first_bad_entry,
    format_vector,
    row_label,
)

__all__ = [
    "ATTITUDE_ATOL",
    "CALIBRATION_SCALE_TOL",
    "bearing2pixel",
    "pixel2bearing",
    "validate_attitude",
    "validate_calibration",
]

ATTITUDE_ATOL = 2.0**12 * EPS
r"""Largest accepted :math:`\max_{ij} |(T^T T - I)_{ij}|` for an attitude (about 9.1e-13).

Rotation matrices built from quaternions or Euler angles in float64 are
orthogonal to a few ulp; this leaves room for products of a few hundred of
them.  :math:`T` is used as given (not re-orthonormalised), so a deviation of
``atol`` perturbs bearings by about ``atol`` radians.
"""

CALIBRATION_SCALE_TOL = 4.0 * EPS
"""Largest accepted :math:`|K_{33} - 1|`; Eq. (7) fixes the homogeneous scale of K."""


def validate_calibration(K) -> np.ndarray:
    r"""Check a camera calibration matrix against Eq. (7).

    .. math::

        K = \begin{bmatrix} d_x & \alpha & u_p \\ 0 & d_y & v_p \\ 0 & 0 & 1 \end{bmatrix},
        \qquad d_x > 0,\; d_y > 0.

    Parameters
    ----------
    K : array_like, shape (3, 3)
        Calibration matrix, pixels.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        ``K`` as float64.

    Raises
    ------
    viewinv.errors.ViewinvError
        Not finite 3x3; a non-zero entry below the diagonal (exact zeros are
        required: Eq. (7) has them by construction); :math:`|K_{33} - 1|` above
        :data:`CALIBRATION_SCALE_TOL`; a focal term not positive.

    Examples
    --------
    >>> validate_calibration([[800, 0, 320], [0, 800, 240], [0, 0, 1]]).shape
    (3, 3)
    >>> validate_calibration([[800, 0, 320], [1, 800, 240], [0, 0, 1]])
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: K must be upper triangular (Eq. 7), got K[1, 0] = 1
    """
    K = as_matrix3(K, "K")
    below = first_bad_entry(K, np.triu(np.ones((3, 3), bool)) | (K == 0), "K")
    if below is not None:
        raise ViewinvError(f"K must be upper triangular (Eq. 7), got {below}")
    if abs(K[2, 2] - 1.0) > CALIBRATION_SCALE_TOL:
        raise ViewinvError(f"K[2, 2] must be 1 (Eq. 7), got {float(K[2, 2])!r}")
    for i, sym in ((0, "d_x"), (1, "d_y")):
        if not K[i, i] > 0:
            raise ViewinvError(f"K[{i}, {i}] = {sym} must be positive, got {K[i, i]:g}")
    return K


def validate_attitude(T, atol: float = ATTITUDE_ATOL) -> np.ndarray:
    r"""Check that an attitude matrix is a rotation, :math:`T \in SO(3)`.

    .. math::

        \max_{ij} \left|(T^T T - I)_{ij}\right| \le \mathrm{atol}, \qquad \det T > 0.

    Parameters
    ----------
    T : array_like, shape (3, 3)
        Rotation from the world frame into the camera frame (Eq. 5).
    atol : float
        Tolerance on orthogonality, default :data:`ATTITUDE_ATOL`.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        ``T`` as float64 (not re-orthonormalised).

    Raises
    ------
    viewinv.errors.ViewinvError
        Not finite 3x3, not orthogonal within ``atol``, or a reflection.

    Examples
    --------
    >>> validate_attitude(np.eye(3)).shape
    (3, 3)
    >>> validate_attitude(np.diag([1.0, 1.0, -1.0]))
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: T must be a proper rotation (det T = +1), got det T = -1
    """
    T = as_matrix3(T, "T")
    deviation = float(np.max(np.abs(T.T @ T - np.eye(3))))
    if not deviation <= atol:
        raise ViewinvError(
            f"T must be a rotation (max |T^T T - I| <= atol = {atol:.3g}), "
            f"got max |T^T T - I| = {deviation:.3g}"
        )
    det = float(np.linalg.det(T))
    if not det > 0:
        raise ViewinvError(f"T must be a proper rotation (det T = +1), got det T = {det:.6g}")
    return T


def _inverse_calibration(K: np.ndarray) -> np.ndarray:
    """:math:`K^{-1}` in closed form for the upper-triangular K of Eq. (7)."""
    dx, alpha, up = K[0]
    dy, vp = K[1, 1], K[1, 2]
    return np.array(
        [
            [1.0 / dx, -alpha / (dx * dy), (alpha * vp - dy * up) / (dx * dy)],
            [0.0, 1.0 / dy, -vp / dy],
            [0.0, 0.0, 1.0],
        ]
    )


def pixel2bearing(uv, K, T) -> np.ndarray:
    r"""Unit world-frame bearings from pixel coordinates (Eq. 9).

    .. math::

        \ell \propto H^{-1} \bar u = T^T K^{-1} [u, v, 1]^T

    scaled to unit length.  The bearing is the one in front of the camera:
    :math:`(T \ell)_z > 0`.

    Parameters
    ----------
    uv : array_like, shape (..., 2)
        Pixel coordinates :math:`[u, v]`, pixels.
    K : array_like, shape (3, 3)
        Calibration matrix (Eq. 7), checked by :func:`validate_calibration`.
    T : array_like, shape (3, 3)
        World-to-camera rotation (Eq. 5), checked by :func:`validate_attitude`.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Unit bearings, world frame.

    Raises
    ------
    viewinv.errors.ViewinvError
        Bad ``K``, ``T`` or ``uv`` (wrong shape, non-finite).

    Examples
    --------
    >>> K = [[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]]
    >>> pixel2bearing([320.0, 240.0], K, np.eye(3)).tolist()
    [0.0, 0.0, 1.0]
    """
    K = validate_calibration(K)
    T = validate_attitude(T)
    uv = coerce_real(uv, "uv")
    if uv.ndim == 0 or uv.shape[-1] != 2:
        raise ViewinvError(f"uv must have shape (..., 2), got shape {uv.shape}")
    finite = np.isfinite(uv).all(axis=-1)
    if not finite.all():
        i = int(np.flatnonzero(~finite.ravel())[0])
        raise ViewinvError(
            f"{row_label('uv', i, uv.shape)} must be finite, "
            f"got {format_vector(uv.reshape(-1, 2)[i])}"
        )
    Kinv = _inverse_calibration(K)
    # x_bar = K^{-1} [u, v, 1]^T (Eq. 6 inverted), third component 1.
    x_bar = np.stack(
        [
            Kinv[0, 0] * uv[..., 0] + Kinv[0, 1] * uv[..., 1] + Kinv[0, 2],
            Kinv[1, 1] * uv[..., 1] + Kinv[1, 2],
            np.ones(uv.shape[:-1]),
        ],
        axis=-1,
    )
    bearing = x_bar @ T  # row-vector form of T^T x_bar (Eq. 9)
    return bearing / np.linalg.norm(bearing, axis=-1, keepdims=True)


def bearing2pixel(bearings, K, T) -> tuple[np.ndarray, np.ndarray]:
    r"""Pixel coordinates of world-frame bearings (Eq. 8), with a mask of those in front.

    .. math::

        \bar u \propto K T \ell, \qquad
        \text{in front} \iff (T \ell)_z > 0.

    Parameters
    ----------
    bearings : array_like, shape (..., 3)
        World-frame directions, any non-zero length; the sign matters.
    K : array_like, shape (3, 3)
        Calibration matrix (Eq. 7).
    T : array_like, shape (3, 3)
        World-to-camera rotation (Eq. 5).

    Returns
    -------
    uv : numpy.ndarray, shape (..., 2)
        Pixel coordinates, pixels; NaN where the bearing is not in front.
    in_front : numpy.ndarray of bool, shape (...)
        False for bearings behind the camera or in its :math:`z = 0` plane;
        they are never flipped onto the pixel of the opposite direction.

    Raises
    ------
    viewinv.errors.ViewinvError
        Bad ``K``, ``T``, or a non-finite or zero bearing.

    Examples
    --------
    >>> K = [[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]]
    >>> uv, ok = bearing2pixel([[0.0, 0.0, 2.0], [0.0, 0.0, -1.0]], K, np.eye(3))
    >>> uv.tolist(), ok.tolist()
    ([[320.0, 240.0], [nan, nan]], [True, False])
    """
    K = validate_calibration(K)
    T = validate_attitude(T)
    ell = as_vectors(bearings, "bearings")
    c = ell @ T.T  # camera frame (Eq. 5)
    cz = c[..., 2]
    in_front = cz > 0
    x = np.divide(c[..., 0], cz, out=np.full(cz.shape, np.nan), where=in_front)
    y = np.divide(c[..., 1], cz, out=np.full(cz.shape, np.nan), where=in_front)
    uv = np.stack([K[0, 0] * x + K[0, 1] * y + K[0, 2], K[1, 1] * y + K[1, 2]], axis=-1)
    return uv, in_front
