r"""Read a camera file of ``viewinv locate --pixels``: the calibration K and the attitude T.

A small TOML file with two 3x3 matrices, row by row (Eqs. 5-7)::

    # pixels; K = [[d_x, alpha, u_p], [0, d_y, v_p], [0, 0, 1]] (Eq. 7)
    K = [[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]]
    # world frame to camera frame, a rotation (Eq. 5)
    T = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]

Both are checked as :func:`~viewinv.numeric.camera.pixel2bearing` checks them
(:func:`~viewinv.numeric.camera.validate_calibration`,
:func:`~viewinv.numeric.camera.validate_attitude`); every problem raises
:class:`~viewinv.errors.InputFileError` naming the file (and the line, for
TOML syntax).
"""

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from viewinv.errors import InputFileError, ViewinvError
from viewinv.numeric.camera import validate_attitude, validate_calibration

from ._files import unreadable

__all__ = ["CAMERA_KEYS", "Camera", "read_camera_toml"]

CAMERA_KEYS = ("K", "T")
"""The keys a camera file must have (others are refused, so that a typo is not ignored)."""


@dataclass(frozen=True, eq=False)
class Camera:
    """A calibrated camera of fixed attitude: ``K`` (Eq. 7) and ``T`` (Eq. 5), both checked.

    Attributes
    ----------
    K : numpy.ndarray, shape (3, 3)
        Calibration matrix, pixels.
    T : numpy.ndarray, shape (3, 3)
        Rotation from the world frame into the camera frame.
    """

    K: np.ndarray
    T: np.ndarray


def read_camera_toml(path) -> Camera:
    """Read and check a camera file (module docstring).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Camera

    Raises
    ------
    viewinv.errors.InputFileError
        Missing or unreadable file, bad TOML, a missing or unknown key, a
        matrix that is not 3x3 numbers, a K not of the form of Eq. (7), a T
        that is not a rotation.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{path}: not UTF-8 text: {exc.reason}") from None
    except OSError as exc:
        raise unreadable(path, exc, "the camera file with K and T") from None
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputFileError(f"{path}: not a TOML file: {exc}") from None
    unknown = sorted(set(document) - set(CAMERA_KEYS))
    if unknown:
        raise InputFileError(f"{path}: unknown key {unknown[0]!r} (a camera file has K and T)")
    matrices = []
    for key, check in zip(CAMERA_KEYS, (validate_calibration, validate_attitude), strict=True):
        if key not in document:
            raise InputFileError(f"{path}: missing key {key} (a 3x3 matrix, row by row)")
        matrices.append(_matrix(path, key, document[key], check))
    return Camera(*matrices)


def _matrix(path: Path, key: str, value, check) -> np.ndarray:
    """``value`` as a checked 3x3 matrix, or an InputFileError naming the file and the key."""
    rows = value if isinstance(value, list) else None
    if (
        rows is None
        or len(rows) != 3
        or not all(isinstance(r, list) and len(r) == 3 for r in rows)
        or not all(isinstance(x, int | float) and not isinstance(x, bool) for r in rows for x in r)
    ):
        raise InputFileError(f"{path}: {key} must be a 3x3 matrix of numbers, row by row")
    try:
        matrix = check(np.array(rows, dtype=np.float64))
    except ViewinvError as exc:
        raise InputFileError(f"{path}: {exc}") from None
    matrix.flags.writeable = False
    return matrix
