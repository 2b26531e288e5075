"""Validation shared by the numeric core.

Every public function of :mod:`viewinv.numeric` checks its inputs once, at
the edge, with the helpers below, and then trusts them.  The checks are
written so that the common case costs one pass over the data: a squared norm
per row, then a minimum and a maximum.  Only when that pass sees something
suspicious (a non-finite or zero norm, which may also be an overflow or an
underflow of perfectly good input) does a slow path look at the rows one by
one and name the first bad one.

Messages state the condition, the offending row and the value seen, e.g.
``"bearings[3] must be finite, got [nan, 1, 2]"``.
"""

import numpy as np

from viewinv.errors import ViewinvError

__all__ = [
    "EPS",
    "as_matrix3",
    "as_positive",
    "as_vectors",
    "as_weights",
    "coerce_real",
    "coerce_vectors",
    "first_bad_row",
    "format_vector",
    "row_label",
]

EPS = float(np.finfo(np.float64).eps)
"""Machine epsilon of float64, :math:`2^{-52}`; every tolerance is a multiple of it."""


def format_vector(v) -> str:
    """Format a short vector for an error message: ``[0, 0, 0]``.

    Examples
    --------
    >>> format_vector([0.0, 1.5, float("nan")])
    '[0, 1.5, nan]'
    """
    return "[" + ", ".join(f"{float(c):g}" for c in np.ravel(v)) + "]"


def row_label(name: str, flat_index: int, shape: tuple[int, ...]) -> str:
    """Name row ``flat_index`` of an array of ``shape`` ``(..., 3)``: ``points[2, 5]``.

    Examples
    --------
    >>> row_label("bearings", 7, (2, 5, 3))
    'bearings[1, 2]'
    >>> row_label("bearing", 0, (3,))
    'bearing'
    """
    lead = shape[:-1]
    if not lead:
        return name
    index = np.unravel_index(flat_index, lead)
    return f"{name}[{', '.join(str(int(i)) for i in index)}]"


def coerce_real(a, name: str) -> np.ndarray:
    """``a`` as a float64 array, refusing complex, boolean and non-numeric input."""
    arr = np.asarray(a)
    if arr.dtype.kind not in "iuf":
        raise ViewinvError(f"{name} must be an array of real numbers, got dtype {arr.dtype}")
    return arr.astype(np.float64, copy=False)


def coerce_vectors(a, name: str) -> np.ndarray:
    """``a`` as a float64 array of shape ``(..., 3)``; no check of the values."""
    v = coerce_real(a, name)
    if v.ndim == 0 or v.shape[-1] != 3:
        raise ViewinvError(f"{name} must have shape (..., 3), got shape {v.shape}")
    return v


def first_bad_row(v: np.ndarray, name: str, *, allow_zero: bool) -> None:
    """Raise for the first non-finite (or, unless ``allow_zero``, all-zero) row of ``v``.

    The slow path behind :func:`as_vectors`; returns quietly when every row is
    fine (the fast pass was fooled by an overflow or underflow of the squared
    norm).
    """
    flat = v.reshape(-1, 3)
    finite = np.isfinite(flat).all(axis=-1)
    if not finite.all():
        i = int(np.flatnonzero(~finite)[0])
        raise ViewinvError(
            f"{row_label(name, i, v.shape)} must be finite, got {format_vector(flat[i])}"
        )
    if not allow_zero:
        zero = ~(flat != 0).any(axis=-1)
        if zero.any():
            i = int(np.flatnonzero(zero)[0])
            raise ViewinvError(
                f"{row_label(name, i, v.shape)} must be non-zero, got {format_vector(flat[i])}"
            )


def as_vectors(a, name: str, *, allow_zero: bool = False) -> np.ndarray:
    """Validate an array of 3-vectors.

    Parameters
    ----------
    a : array_like, shape (..., 3)
        Vectors (metres for points, any scale for bearings).
    name : str
        Name of the argument, used in error messages.
    allow_zero : bool
        Accept all-zero rows (points may sit at the origin; bearings may not).

    Returns
    -------
    numpy.ndarray, float64, shape (..., 3)
        ``a`` itself when it already is float64 (no copy).

    Raises
    ------
    viewinv.errors.ViewinvError
        Wrong shape or dtype; a row with a NaN or infinity; a zero row when
        ``allow_zero`` is false.  The message names the row and its value.

    Examples
    --------
    >>> as_vectors([[1, 2, 3]], "points").dtype
    dtype('float64')
    >>> as_vectors([[1, 2, 3], [0, 0, 0]], "bearings")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: bearings[1] must be non-zero, got [0, 0, 0]
    """
    v = coerce_vectors(a, name)
    if v.size == 0:
        return v
    q = np.einsum("...i,...i->...", v, v)
    # NaN fails both comparisons; inf fails the second; a zero row the first.
    if not (q.max() < np.inf) or (not allow_zero and not q.min() > 0):
        first_bad_row(v, name, allow_zero=allow_zero)
    return v


def _entry(name: str, index: tuple) -> str:
    """``name[i, j]``, or just ``name`` for a scalar."""
    return f"{name}[{', '.join(str(int(k)) for k in index)}]" if index else name


def as_matrix3(a, name: str) -> np.ndarray:
    """Validate a finite 3x3 matrix; the message names the first bad entry."""
    m = coerce_real(a, name)
    if m.shape != (3, 3):
        raise ViewinvError(f"{name} must have shape (3, 3), got shape {m.shape}")
    bad = ~np.isfinite(m)
    if bad.any():
        i, j = (int(k) for k in np.argwhere(bad)[0])
        raise ViewinvError(f"{name} must be finite, got {name}[{i}, {j}] = {m[i, j]:g}")
    return m


def as_positive(a, name: str, shape: tuple[int, ...]) -> np.ndarray:
    """Validate finite, strictly positive values broadcastable to ``shape``."""
    return _as_sign_checked(a, name, shape, allow_zero=False)


def as_weights(a, name: str, shape: tuple[int, ...]) -> np.ndarray:
    """Validate finite, non-negative weights broadcastable to ``shape``."""
    return _as_sign_checked(a, name, shape, allow_zero=True)


def _as_sign_checked(a, name: str, shape: tuple[int, ...], *, allow_zero: bool) -> np.ndarray:
    """Broadcast to ``shape`` and require finite values ``> 0`` (``>= 0`` with ``allow_zero``)."""
    x = coerce_real(a, name)
    try:
        x = np.broadcast_to(x, shape)
    except ValueError:
        raise ViewinvError(
            f"{name} must be broadcastable to shape {shape}, got shape {x.shape}"
        ) from None
    ok = np.isfinite(x) & ((x >= 0) if allow_zero else (x > 0))
    if not ok.all():
        i = np.unravel_index(int(np.flatnonzero(~ok)[0]), shape)
        what = "non-negative" if allow_zero else "positive"
        raise ViewinvError(f"{name} must be finite and {what}, got {_entry(name, i)} = {x[i]:g}")
    return x
