"""Validation shared by the numeric core and its applications: the one place a check is written.

Every public function of :mod:`viewinv.numeric` and
:mod:`viewinv.applications` checks its inputs once, at the edge, with the
helpers below, and then trusts them; every refusal is a
:class:`~viewinv.errors.ViewinvError` (a ``ValueError``).  Three kinds:

* arrays of 3-vectors (:func:`as_vectors`), matrices (:func:`as_matrix3`);
* arrays of numbers checked entry by entry (:func:`as_finite`,
  :func:`as_positive`, :func:`as_weights`), which name the first bad entry
  (``sigma[1] = 0``, or ``0.0 at bearing 1`` for one value per bearing);
* scalars and small tuples, each a pure ``*_problem`` function saying what
  is wrong (or None) and an ``as_*`` function raising it with the
  argument's name; the command line's argument types
  (``viewinv.commands._args``) reuse the ``*_problem`` functions.

For arrays of vectors the checks are written so that the common case costs
one pass over the data: a squared norm per row, then a minimum and a
maximum.  Only when that pass sees something suspicious (a non-finite or
zero norm, which may also be an overflow or an underflow of perfectly good
input) does a slow path look at the rows one by one and name the first bad
one.

Messages state the condition, the offending row and the value seen, e.g.
``"bearings[3] must be finite, got [nan, 1, 2]"``.
"""

import math
import reprlib
from collections.abc import Iterator, Mapping, Set
from numbers import Integral, Real

import numpy as np

from viewinv.errors import TooLargeError, ViewinvError

__all__ = [
    "EPS",
    "SEED_KINDS",
    "as_bool",
    "as_choice",
    "as_finite",
    "as_generator",
    "as_integer",
    "as_interval",
    "as_matrix3",
    "as_pair",
    "as_positive",
    "as_prior",
    "as_probability",
    "as_ratio",
    "as_real",
    "as_seed",
    "as_vector_table",
    "as_vectors",
    "as_weights",
    "bool_problem",
    "broadcast_shape",
    "choice_problem",
    "coerce_real",
    "coerce_vectors",
    "direction_problem",
    "entry_label",
    "first_bad_entry",
    "first_bad_row",
    "format_vector",
    "generator_problem",
    "integer_error",
    "integer_problem",
    "interval_problem",
    "pair_problem",
    "prior_problem",
    "probability_problem",
    "ratio_problem",
    "readonly",
    "real_problem",
    "refuse",
    "row_label",
    "seed_problem",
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
    """``a`` as a float64 array, refusing complex, boolean, ragged and non-numeric input.

    Examples
    --------
    >>> coerce_real([[1], [1, 2], 0], "direction")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: direction must be an array of real numbers of one shape, got [[1], [1, 2], 0]
    """
    try:
        arr = np.asarray(a)
    except (ValueError, TypeError):  # ragged nesting, or an object numpy cannot convert
        raise ViewinvError(
            f"{name} must be an array of real numbers of one shape, got {reprlib.repr(a)}"
        ) from None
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


def as_vector_table(
    a, name: str, *, allow_zero: bool = False, rows: str = "N", stacked: bool = False
) -> np.ndarray:
    """Validate a table of 3-vectors, shape ``(N, 3)`` (``(..., N, 3)`` with ``stacked``).

    :func:`as_vectors` and then the number of dimensions; ``rows`` names the
    table's length in the message.

    Examples
    --------
    >>> as_vector_table([1.0, 0.0, 0.0], "bearings", rows="M")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: bearings must have shape (M, 3), got shape (3,)
    >>> as_vector_table(np.ones((2, 4, 3)), "points", stacked=True).shape
    (2, 4, 3)
    """
    v = as_vectors(a, name, allow_zero=allow_zero)
    if (v.ndim < 2) if stacked else (v.ndim != 2):
        expected = f"(..., {rows}, 3)" if stacked else f"({rows}, 3)"
        raise ViewinvError(f"{name} must have shape {expected}, got shape {v.shape}")
    return v


def entry_label(name: str, index: tuple) -> str:
    """Name one entry of an array: ``name[i, j]``, or just ``name`` for a scalar.

    Examples
    --------
    >>> entry_label("K", (1, 0)), entry_label("sigma", ())
    ('K[1, 0]', 'sigma')
    """
    return f"{name}[{', '.join(str(int(k)) for k in index)}]" if index else name


def first_bad_entry(x: np.ndarray, ok: np.ndarray, name: str) -> str | None:
    """``name[i, j] = value`` of the first entry of ``x`` where ``ok`` is false, or None.

    Examples
    --------
    >>> x = np.array([[1.0, 2.0], [3.0, -4.0]])
    >>> first_bad_entry(x, x > 0, "w")
    'w[1, 1] = -4'
    >>> first_bad_entry(x, np.isfinite(x), "w") is None
    True
    """
    if ok.all():
        return None
    i = np.unravel_index(int(np.flatnonzero(~ok)[0]), x.shape)
    return f"{entry_label(name, i)} = {x[i]:g}"


def readonly(a, dtype=None) -> np.ndarray:
    """A read-only copy of ``a`` (as ``dtype`` if given), for the arrays of a frozen result.

    Examples
    --------
    >>> r = readonly([1, 2], np.float64)
    >>> r.dtype, r.flags.writeable
    (dtype('float64'), False)
    """
    a = np.array(a, dtype=dtype)
    a.flags.writeable = False
    return a


def as_matrix3(a, name: str) -> np.ndarray:
    """Validate a finite 3x3 matrix; the message names the first bad entry."""
    m = coerce_real(a, name)
    if m.shape != (3, 3):
        raise ViewinvError(f"{name} must have shape (3, 3), got shape {m.shape}")
    bad = first_bad_entry(m, np.isfinite(m), name)
    if bad is not None:
        raise ViewinvError(f"{name} must be finite, got {bad}")
    return m


def as_finite(a, name: str) -> np.ndarray:
    """Validate an array of finite real numbers, any shape; the message names the first bad entry.

    Examples
    --------
    >>> as_finite([0.5, float("inf")], "s0")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: s0 must be finite, got s0[1] = inf
    """
    x = coerce_real(a, name)
    return _as_checked(x, name, x.shape, sign=None)


def as_positive(
    a, name: str, shape: tuple[int, ...], *, per: str | None = None, at: str | None = None
) -> np.ndarray:
    """Validate finite, strictly positive values broadcastable to ``shape``.

    With ``per`` (and ``at``), ``shape`` is ``(n,)`` and the messages speak of
    "a scalar or one value per {per}" and "at {at} k" (see :func:`as_weights`).

    Examples
    --------
    >>> as_positive([1e-4, 0.0], "sigma", (2,), per="bearing", at="bearing")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: sigma must be finite and positive, got 0.0 at bearing 1
    """
    return _as_checked(a, name, shape, sign="positive", per=per, at=at)


def as_weights(
    a, name: str, shape: tuple[int, ...], *, per: str | None = None, at: str | None = None
) -> np.ndarray:
    """Validate finite, non-negative weights broadcastable to ``shape``.

    Parameters
    ----------
    a : array_like
        The values: a scalar, or an array broadcastable to ``shape``.
    name : str
        Name of the argument, used in error messages.
    shape : tuple of int
        The shape the values are broadcast to.
    per, at : str, optional
        For one value per entry of a table (``shape == (n,)``): what an entry
        is ("point") and how a bad one is named ("row"); without them the
        message names the bad entry as an index, ``weights[1] = -1``.

    Examples
    --------
    >>> as_weights([1.0, -1.0], "weights", (2,))
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: weights must be finite and non-negative, got weights[1] = -1
    >>> as_weights(-1.0, "point_sigma", (4,), per="point", at="row")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: point_sigma must be finite and non-negative, got -1.0 at row 0
    >>> as_weights([0.1, 0.2], "point_sigma", (4,), per="point", at="row")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: point_sigma must be a scalar or one value per point (4), got shape (2,)
    """
    return _as_checked(a, name, shape, sign="non-negative", per=per, at=at)


def _as_checked(
    a, name: str, shape: tuple[int, ...], *, sign: str | None, per=None, at=None
) -> np.ndarray:
    """Broadcast to ``shape``; require finite values, ``> 0`` or ``>= 0`` as ``sign`` says.

    The one check behind :func:`as_finite`, :func:`as_positive` and
    :func:`as_weights`.  A bad value is named as an entry (``sigma[1] = 0``),
    as itself for a scalar argument (``-1.0``), or ``at {at} k`` with ``at``.
    """
    x = coerce_real(a, name)
    given = x.ndim
    try:
        x = np.broadcast_to(x, shape)
    except ValueError:
        expected = (
            f"broadcastable to shape {shape}"
            if per is None
            else f"a scalar or one value per {per} ({shape[0]})"
        )
        raise ViewinvError(f"{name} must be {expected}, got shape {x.shape}") from None
    ok = np.isfinite(x)
    if sign is not None:
        ok &= (x > 0) if sign == "positive" else (x >= 0)
    if ok.all():
        return x
    what = "finite" if sign is None else f"finite and {sign}"
    k = int(np.flatnonzero(~ok)[0])
    if at is not None:
        seen = f"{float(x.flat[k])!r} at {at} {k}"
    elif given == 0:
        seen = repr(float(x.flat[k]))
    else:
        seen = first_bad_entry(x, ok, name)
    raise ViewinvError(f"{name} must be {what}, got {seen}")


# --------------------------------------------------------------------------- scalars
#
# Each check is a pure ``*_problem`` function, returning what is wrong with a
# value ("must be a positive integer, got 0") or None, and an ``as_*``
# function raising it with the argument's name (:func:`refuse`).  The command
# line's argument types (viewinv.commands._args) reuse the ``*_problem``
# functions, so a condition and its wording are written once.


def refuse(name: str, problem: str | None) -> None:
    """Raise a ViewinvError ``"{name} {problem}"`` when a ``*_problem`` check found one.

    Examples
    --------
    >>> refuse("sigma", None)
    >>> refuse("sigma", real_problem(0.0, positive=True))
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: sigma must be finite and positive, got 0.0
    """
    if problem is not None:
        raise ViewinvError(f"{name} {problem}")


def _scalar(value):
    """A 0-d numpy array as its scalar; anything else as it is."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        return value[()]
    return value


def _shown(value) -> str:
    """``repr`` of a value for a message, numpy scalars and 0-d arrays as the Python value they hold.

    An integer longer than 40 characters is cut in the middle (:data:`_MESSAGE_REPR`).

    Examples
    --------
    >>> _shown(np.array(1)), _shown(np.float64(0.5)), _shown((10**60, 1.0))
    ('1', '0.5', '(100000000000000000...0000000000000000000, 1.0)')
    """
    value = _scalar(value)
    return _MESSAGE_REPR.repr(value.item() if isinstance(value, np.generic) else value)


def _message_repr() -> reprlib.Repr:
    """A ``repr`` that cuts long integers (``10**400``) and nothing else; sets and dicts it sorts."""
    r = reprlib.Repr()
    for kind in ("level", "tuple", "list", "array", "dict", "set", "frozenset", "deque"):
        setattr(r, f"max{kind}", 10**6)
    r.maxstring = r.maxother = 10**6
    r.maxlong = 40
    return r


_MESSAGE_REPR = _message_repr()
"""How :func:`_shown` writes values: ``repr``, with integers beyond 40 characters cut."""


def _items(value) -> tuple | None:
    """The entries of an ordered collection as a tuple, or None for anything else.

    Sets and mappings have no reliable order, and a string is text, so none
    of them is a pair or a triple of numbers here.
    """
    if isinstance(value, str | bytes | Set | Mapping):
        return None
    try:
        return tuple(value)
    except TypeError:  # not iterable (a number, a 0-d array)
        return None


def _once(value):
    """An iterator as the tuple of what it yields (so it is read once); anything else as it is."""
    return tuple(value) if isinstance(value, Iterator) else value


def _unordered(value) -> str:
    """Why a set or a mapping is no pair, to end a refusal (``" (a set has no order)"``); else ``""``."""
    if isinstance(value, Set):
        return f" (a {type(value).__name__} has no order)"
    if isinstance(value, Mapping):
        return f" (a {type(value).__name__} is a mapping, not a sequence)"
    return ""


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
    value = _scalar(value)
    kind = "a positive integer" if minimum == 1 else "an integer"
    if minimum is not None and minimum != 1:
        kind += f" >= {minimum}"
    if isinstance(value, bool | np.bool_) or not isinstance(value, Integral):
        return f"must be {kind}, got {_shown(value)}"
    if minimum is not None and value < minimum:
        return f"must be {kind}, got {_shown(value)}"
    if maximum is not None and value > maximum:
        return f"{_shown(value)} is more than the limit {maximum}"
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
    if problem is not None:
        raise integer_error(name, problem)
    return int(value)


def integer_error(name: str, problem: str) -> ViewinvError:
    """The error for an :func:`integer_problem`: :class:`~viewinv.errors.TooLargeError` above the limit.

    Examples
    --------
    >>> integer_error("max_points", "500 is more than the limit 400")
    TooLargeError('max_points 500 is more than the limit 400')
    """
    kind = ViewinvError if problem.startswith("must") else TooLargeError
    return kind(f"{name} {problem}")


def real_problem(value, *, positive: bool = False, non_negative: bool = False) -> str | None:
    """What is wrong with ``value`` as a finite real number, or None.

    With ``positive`` the number must be ``> 0``, with ``non_negative``
    ``>= 0``.  Strings and booleans are not numbers here (a command line
    parses its text first); numpy scalars and 0-d arrays are.

    Examples
    --------
    >>> real_problem(float("nan"))
    'must be finite, got nan'
    >>> real_problem(0.0, positive=True)
    'must be finite and positive, got 0.0'
    >>> real_problem(-1, non_negative=True)
    'must be finite and non-negative, got -1'
    >>> real_problem("1")
    "must be a number, got '1'"
    >>> real_problem(10**400)
    'must be finite, got an integer of 401 digits'
    """
    value = _scalar(value)
    if isinstance(value, bool | np.bool_) or not isinstance(value, Real):
        return f"must be a number, got {_shown(value)}"
    what = "finite and positive" if positive else "finite and non-negative" if non_negative else ""
    try:
        v = float(value)
    except OverflowError:  # an int (or a Fraction) beyond the float range
        seen = (
            f"an integer of {len(str(abs(value)))} digits"
            if isinstance(value, int)
            else f"a {type(value).__name__} beyond the float range"
        )
        return f"must be {what or 'finite'}, got {seen}"
    if not math.isfinite(v) or (positive and not v > 0) or (non_negative and not v >= 0):
        return f"must be {what or 'finite'}, got {_shown(value)}"
    return None


def as_real(value, name: str, *, positive: bool = False, non_negative: bool = False) -> float:
    """``value`` as a finite float (``> 0`` with ``positive``, ``>= 0`` with ``non_negative``).

    Raises a ViewinvError naming the argument otherwise.

    Examples
    --------
    >>> as_real(2, "sigma", positive=True)
    2.0
    >>> as_real(-1.0, "sigma", positive=True)
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: sigma must be finite and positive, got -1.0
    """
    refuse(name, real_problem(value, positive=positive, non_negative=non_negative))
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
        return f"must be a probability in (0, 1], got {_shown(value)}"
    return None


def as_probability(value, name: str) -> float:
    """``value`` as a probability in (0, 1], or a ViewinvError naming it.

    Examples
    --------
    >>> as_probability(1.5, "max_false_match")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: max_false_match must be a probability in (0, 1], got 1.5
    """
    refuse(name, probability_problem(value))
    return float(value)


def ratio_problem(value) -> str | None:
    """What is wrong with ``value`` as a likelihood ratio threshold, a finite number >= 1, or None.

    Examples
    --------
    >>> ratio_problem(0.5)
    'must be a finite number >= 1, got 0.5'
    >>> ratio_problem(1e3) is None
    True
    """
    if real_problem(value) is not None or not float(value) >= 1:
        return f"must be a finite number >= 1, got {_shown(value)}"
    return None


def as_ratio(value, name: str) -> float:
    """``value`` as a finite number >= 1, or a ViewinvError naming it."""
    refuse(name, ratio_problem(value))
    return float(value)


def interval_problem(value, *, low: str = "near", high: str = "far") -> str | None:
    """What is wrong with ``value`` as a pair of finite numbers ``0 <= low < high``, or None.

    ``low`` and ``high`` name the two ends in the message.

    Examples
    --------
    >>> interval_problem((50.0, 10.0))
    'must be (near, far) with 0 <= near < far, got (50.0, 10.0)'
    >>> interval_problem((0.8, 12.0), low="low", high="high") is None
    True
    >>> interval_problem({1.0, 2.0})
    'must be (near, far) with 0 <= near < far, got {1.0, 2.0} (a set has no order)'
    """
    refused = f"must be ({low}, {high}) with 0 <= {low} < {high}, got {_shown(value)}"
    pair = _items(value)
    if pair is None or len(pair) != 2:
        return refused + _unordered(value)
    a, b = pair
    if real_problem(a) is not None or real_problem(b) is not None or not 0 <= a < b:
        return refused
    return None


def as_interval(value, name: str, *, low: str = "near", high: str = "far") -> tuple[float, float]:
    """``value`` as ``(low, high)`` floats with ``0 <= low < high``, or a ViewinvError naming it.

    Examples
    --------
    >>> as_interval([10, 200], "view")
    (10.0, 200.0)
    >>> as_interval((1.0, 2.0, 3.0), "heights", low="low", high="high")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: heights must be (low, high) with 0 <= low < high, got (1.0, 2.0, 3.0)
    """
    value = _once(value)
    refuse(name, interval_problem(value, low=low, high=high))
    a, b = value
    return float(a), float(b)


def prior_problem(value) -> str | None:
    """What is wrong with ``value`` as a prior ``(position, sigma)``, or None.

    A prior is a finite position and a finite positive standard deviation
    (identification's tracking mode, :func:`viewinv.numeric.identify_and_locate`).

    Examples
    --------
    >>> prior_problem(5.0)
    'must be a pair (position, sigma), got 5.0'
    >>> prior_problem((1.0, 0.0))
    'must be a finite position and a finite positive sigma, got (1.0, 0.0)'
    """
    pair = _items(value)
    if pair is None or len(pair) != 2:
        return f"must be a pair (position, sigma), got {_shown(value)}{_unordered(value)}"
    position, sigma = pair
    if real_problem(position) is not None or real_problem(sigma, positive=True) is not None:
        return f"must be a finite position and a finite positive sigma, got {_shown(value)}"
    return None


def as_prior(value, name: str = "prior") -> tuple[float, float]:
    """``value`` as a ``(position, sigma)`` pair of floats, or a ViewinvError naming it."""
    value = _once(value)
    refuse(name, prior_problem(value))
    position, sigma = value
    return float(position), float(sigma)


def choice_problem(value, choices) -> str | None:
    """What is wrong with ``value`` as one of the names ``choices``, or None.

    Examples
    --------
    >>> choice_problem("tree", ["k-vector", "sorted"])
    "must be one of ['k-vector', 'sorted'], got 'tree'"
    """
    if isinstance(value, str) and value in choices:
        return None
    return f"must be one of {choices!r}, got {_shown(value)}"


def as_choice(value, name: str, choices) -> str:
    """``value`` if it is one of the names ``choices``, or a ViewinvError naming it."""
    refuse(name, choice_problem(value, choices))
    return value


def bool_problem(value) -> str | None:
    """What is wrong with ``value`` as a flag (``True`` or ``False``), or None.

    Python and numpy booleans are flags, and so are the integers 0 and 1
    (Python or numpy, or 0-d arrays of them), which callers have long passed
    as ``signed=1``; ``"no"``, ``2``, ``1.0`` and ``None`` are not.

    Examples
    --------
    >>> bool_problem("no")
    "must be True or False, got 'no'"
    >>> bool_problem(np.array(2))
    'must be True or False, got 2'
    >>> bool_problem(np.bool_(False)) is None and bool_problem(1) is None
    True
    """
    value = _scalar(value)
    if isinstance(value, bool | np.bool_) or (isinstance(value, Integral) and value in (0, 1)):
        return None
    return f"must be True or False, got {_shown(value)}"


def as_bool(value, name: str) -> bool:
    """``value`` as a bool, or a ViewinvError naming it (see :func:`bool_problem`).

    Examples
    --------
    >>> as_bool(1, "signed")
    True
    >>> as_bool(-1, "signed")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: signed must be True or False, got -1
    """
    refuse(name, bool_problem(value))
    return bool(_scalar(value))


SEED_KINDS = (np.random.Generator, np.random.SeedSequence, np.random.BitGenerator)
"""The numpy objects a seed may be besides an integer or None (``numpy.random.default_rng`` takes them)."""


def seed_problem(value) -> str | None:
    """What is wrong with ``value`` as a random seed, or None.

    A seed is what ``numpy.random.default_rng`` takes that means one thing
    here: None (fresh entropy), an integer >= 0 (Python or numpy, not a
    bool), or a ``numpy.random`` ``Generator``, ``SeedSequence`` or
    ``BitGenerator``.  A negative integer is told "must be an integer >= 0",
    the message the command line's ``--seed`` gives too; anything else
    (a bool, a float, a string, an array of integers) gets the full list.

    Examples
    --------
    >>> seed_problem(-1)
    'must be an integer >= 0, got -1'
    >>> seed_problem(1.5)
    'must be an integer >= 0, a numpy Generator, SeedSequence or BitGenerator, or None, got 1.5'
    >>> all(seed_problem(s) is None for s in (None, np.int64(7), np.random.SeedSequence(1)))
    True
    """
    if value is None or isinstance(value, SEED_KINDS):
        return None
    problem = integer_problem(value, minimum=0)
    if problem is None or (isinstance(value, Integral) and not isinstance(value, bool | np.bool_)):
        return problem
    return (
        "must be an integer >= 0, a numpy Generator, SeedSequence or BitGenerator, or None, "
        f"got {_shown(value)}"
    )


def as_seed(value, name: str = "seed"):
    """``value`` as a seed for ``numpy.random.default_rng``, or a ViewinvError naming it.

    Returns
    -------
    int, numpy.random.Generator, numpy.random.SeedSequence, numpy.random.BitGenerator or None
        An integer as a Python int; the numpy objects and None unchanged.

    Examples
    --------
    >>> as_seed(np.int64(3)), as_seed(None)
    (3, None)
    >>> as_seed(True)
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: seed must be an integer >= 0, a numpy Generator, SeedSequence or BitGenerator, or None, got True
    """
    refuse(name, seed_problem(value))
    return value if value is None or isinstance(value, SEED_KINDS) else int(value)


def generator_problem(value) -> str | None:
    """What is wrong with ``value`` as a random number generator, or None.

    A ``numpy.random.Generator``, or the legacy ``numpy.random.RandomState``:
    the functions taking an ``rng`` (:func:`viewinv.applications.scenes.random_unit_vectors`,
    :func:`~viewinv.applications.scenes.perturb_bearings`) call only
    ``standard_normal(size)``, which both provide with the same meaning.

    Examples
    --------
    >>> generator_problem(0)
    'must be a numpy.random.Generator (numpy.random.default_rng(seed)) or RandomState, got int'
    >>> generator_problem(np.random.RandomState(0)) is None
    True
    """
    if isinstance(value, np.random.Generator | np.random.RandomState):
        return None
    return (
        "must be a numpy.random.Generator (numpy.random.default_rng(seed)) or RandomState, "
        f"got {type(value).__name__}"
    )


def as_generator(value, name: str = "rng"):
    """``value`` if it is a ``numpy.random.Generator`` or ``RandomState``, or a ViewinvError naming it."""
    refuse(name, generator_problem(value))
    return value


def pair_problem(value, *, positive: bool = False) -> str | None:
    """What is wrong with ``value`` as a pair of finite (``positive``: and > 0) numbers, or None.

    Examples
    --------
    >>> pair_problem((1.0,))
    'must be a pair of finite numbers, got (1.0,)'
    >>> pair_problem((4.0, 0.0), positive=True)
    'must be a pair of finite positive numbers, got (4.0, 0.0)'
    >>> pair_problem([-0.5, 2]) is None
    True
    >>> pair_problem({"a": 1, "b": 2})
    "must be a pair of finite numbers, got {'a': 1, 'b': 2} (a dict is a mapping, not a sequence)"
    """
    refused = (
        f"must be a pair of finite {'positive ' if positive else ''}numbers, got {_shown(value)}"
    )
    pair = _items(value)
    if pair is None or len(pair) != 2:
        return refused + _unordered(value)
    if any(real_problem(v, positive=positive) is not None for v in pair):
        return refused
    return None


def as_pair(value, name: str, *, positive: bool = False) -> tuple[float, float]:
    """``value`` as two floats (see :func:`pair_problem`), or a ViewinvError naming it.

    Examples
    --------
    >>> as_pair((4, 4.5), "pole_offsets", positive=True)
    (4.0, 4.5)
    >>> as_pair((1,), "pole_offsets", positive=True)
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: pole_offsets must be a pair of finite positive numbers, got (1,)
    >>> as_pair(iter([1, 2]), "lateral")  # an iterator is read once
    (1.0, 2.0)
    """
    value = _once(value)
    refuse(name, pair_problem(value, positive=positive))
    a, b = value
    return float(a), float(b)


def direction_problem(value) -> str | None:
    """What is wrong with ``value`` as a direction: three finite numbers, not all zero; or None.

    The check of :class:`~viewinv.numeric.line.Line` (``line direction must
    be non-zero``) and of the command line's ``--line-direction``.

    Examples
    --------
    >>> direction_problem((0.0, 0.0, 0.0))
    'must be non-zero, got [0, 0, 0]'
    >>> direction_problem((1.0, float("nan"), 0.0))
    'must be three finite numbers, got [1, nan, 0]'
    >>> direction_problem([0, 0, 2]) is None
    True
    """
    try:
        v = coerce_real(value, "direction")
    except ViewinvError:
        return f"must be three finite numbers, got {_shown(value)}"
    if v.shape != (3,):
        return f"must be three finite numbers, got shape {v.shape}"
    if not np.isfinite(v).all():
        return f"must be three finite numbers, got {format_vector(v)}"
    if not (v != 0).any():
        return f"must be non-zero, got {format_vector(v)}"
    return None


def broadcast_shape(**shapes: tuple[int, ...]) -> tuple[int, ...]:
    """The shape the named arrays' ``shapes`` broadcast to, or a ViewinvError naming them all.

    Examples
    --------
    >>> broadcast_shape(ra=(2,), dec=(1,))
    (2,)
    >>> broadcast_shape(ra=(2,), dec=(3,))
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: ra and dec must have broadcastable shapes, got (2,) and (3,)
    """
    try:
        return np.broadcast_shapes(*shapes.values())
    except ValueError:
        names = " and ".join(shapes)
        seen = " and ".join(str(tuple(shape)) for shape in shapes.values())
        raise ViewinvError(f"{names} must have broadcastable shapes, got {seen}") from None
