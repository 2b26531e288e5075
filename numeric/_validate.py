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

import math
from numbers import Integral, Real

import numpy as np

from viewinv.errors import TooLargeError, ViewinvError

__all__ = [
    "EPS",
    "as_integer",
    "as_matrix3",
    "as_positive",
    "as_probability",
    "as_real",
    "as_vectors",
    "as_weights",
    "coerce_real",
    "coerce_vectors",
    "first_bad_row",
    "format_vector",
    "integer_problem",
    "probability_problem",
    "real_problem",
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


# --------------------------------------------------------------------------- scalars
#
# Each check is a pure ``*_problem`` function, returning what is wrong with a
# value ("must be a positive integer, got 0") or None, and an ``as_*``
# function raising it with the argument's name.  The command line's argument
# types (viewinv.commands._args) reuse the ``*_problem`` functions, so a
# condition and its wording are written once.


def integer_problem(value, *, minimum: int | None = None, maximum: int | None = None) -> str | None:
    """What is wrong with ``value`` as an integer in ``[minimum, maximum]``, or None.

    Booleans are not integers here.

    Examples
    --------
    >>> integer_problem(0, minimum=1)
    'must be a positive integer, got 0'
    >>> integer_problem(1, minimum=2)
    'must be an integer >= 2, got 1'
    >>> integer_problem(500, minimum=1, maximum=400)
    '500 is more than the limit 400'
    >>> integer_problem(3, minimum=1) is None
    True
    """
    kind = "a positive integer" if minimum == 1 else "an integer"
    if minimum is not None and minimum != 1:
        kind += f" >= {minimum}"
    if isinstance(value, bool) or not isinstance(value, Integral):
        return f"must be {kind}, got {value!r}"
    if minimum is not None and value < minimum:
        return f"must be {kind}, got {value!r}"
    if maximum is not None and value > maximum:
        return f"{value!r} is more than the limit {maximum}"
    return None


def as_integer(value, name: str, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as an int in ``[minimum, maximum]``; :class:`~viewinv.errors.TooLargeError` above.

    Examples
    --------
    >>> as_integer(3, "n_poles", minimum=2)
    3
    >>> as_integer(1, "n_poles", minimum=2)
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: n_poles must be an integer >= 2, got 1
    """
    problem = integer_problem(value, minimum=minimum, maximum=maximum)
    if problem is None:
        return int(value)
    if problem.startswith("must"):
        raise ViewinvError(f"{name} {problem}")
    raise TooLargeError(f"{name} {problem}")


def real_problem(value, *, positive: bool = False) -> str | None:
    """What is wrong with ``value`` as a finite real number (``> 0`` with ``positive``), or None.

    Strings and booleans are not numbers here (a command line parses its text first).

    Examples
    --------
    >>> real_problem(float("nan"))
    'must be finite, got nan'
    >>> real_problem(0.0, positive=True)
    'must be finite and positive, got 0.0'
    >>> real_problem("1")
    "must be a number, got '1'"
    """
    if isinstance(value, bool) or not isinstance(value, Real):
        return f"must be a number, got {value!r}"
    v = float(value)
    if not math.isfinite(v) or (positive and not v > 0):
        return f"must be {'finite and positive' if positive else 'finite'}, got {value!r}"
    return None


def as_real(value, name: str, *, positive: bool = False) -> float:
    """``value`` as a finite float (``> 0`` with ``positive``), or a ViewinvError naming it.

    Examples
    --------
    >>> as_real(2, "sigma", positive=True)
    2.0
    >>> as_real(-1.0, "sigma", positive=True)
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: sigma must be finite and positive, got -1.0
    """
    problem = real_problem(value, positive=positive)
    if problem is not None:
        raise ViewinvError(f"{name} {problem}")
    return float(value)


def probability_problem(value) -> str | None:
    """What is wrong with ``value`` as a probability in (0, 1], or None.

    Examples
    --------
    >>> probability_problem(0.0)
    'must be a probability in (0, 1], got 0.0'
    >>> probability_problem(1e-3) is None
    True
    """
    if real_problem(value) is not None or not 0 < float(value) <= 1:
        return f"must be a probability in (0, 1], got {value!r}"
    return None


def as_probability(value, name: str) -> float:
    """``value`` as a probability in (0, 1], or a ViewinvError naming it."""
    problem = probability_problem(value)
    if problem is not None:
        raise ViewinvError(f"{name} {problem}")
    return float(value)
