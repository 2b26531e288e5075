"""Circular range queries over catalog invariants (Sec. IV.C, Fig. 3).

Identification asks, for each observed clocking angle θ (Eq. 27), for every
catalog entry whose invariant (Eq. 24) lies within a tolerance of θ: a 1-D
range query on a circle.  Three implementations answer it, with identical
results by construction:

* :class:`BruteForceIndex` scans every entry (the reference, O(N) a query);
* :class:`CircularIndex` keeps the invariants sorted and locates each bound
  with :func:`numpy.searchsorted` (O(log N) a bound);
* :class:`KVectorIndex` is Mortari's k-vector (refs. 27-29): a linear map
  from value to bucket and a precomputed table of cumulative bucket counts,
  so a bound costs O(1) plus a short scan of one bucket.

Why the k-vector: with queries in random order every step of a binary
search over 10^7 entries is a cache miss, and the steps depend on each
other, so a bound costs some twenty memory latencies; the k-vector needs
one memory read a bound (a 16-byte bucket record) in the common case, and
these reads are independent, so the hardware overlaps them across a batch.

Semantics (every implementation, exactly)
-----------------------------------------
Invariants are floats in ``[0, period)``.  A query is a closed interval
``[lo, hi]`` of the real line, understood modulo ``period``.  It is first
reduced by :func:`wrap_interval` to three floats ``(a, b, c)``:

* ``hi - lo >= period`` (the interval covers the circle): every entry, in
  ascending order;
* ``lo`` and ``hi`` both NaN (an observation without an invariant): no entry;
* ``hi < lo``, one bound NaN without the other, ``lo = inf`` or
  ``hi = -inf``: an error;
* otherwise ``n = 0`` if ``0 <= lo < period``, ``n = -1`` if
  ``-period <= lo < 0``, else ``n = floor(lo / period)`` moved by one if
  ``lo - n * period`` falls outside ``[0, period)``; then
  ``a = lo - n * period``, ``b = hi - n * period`` and
  ``c = hi - (n + 1) * period``, each one floating-point operation.

Entry ``v`` is returned iff ``a <= v <= b`` or ``v <= c``: **both bounds are
inclusive**.  For ``0 <= lo < period`` the shift is exactly zero, so ``a``
is ``lo`` and ``b`` is ``hi`` bit for bit; for ``-period <= lo < 0`` it is
exactly one period and ``c`` is ``hi`` bit for bit.  The candidates of one
query are returned as positions into the ``values`` given at construction,
counterclockwise from ``lo``: first the entries of ``[a, b]`` in ascending
order, then those of ``[0, c]`` not already listed, in ascending order; ties
in ascending position.  No position appears twice.
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from viewinv.errors import TooLargeError, ViewinvError

from ._validate import as_real, coerce_real, readonly

__all__ = [
    "MAX_BOUND_PERIODS",
    "TWO_PI",
    "BruteForceIndex",
    "CircularIndex",
    "KVectorIndex",
    "RangeQueryResult",
    "brute_force_query",
    "wrap_interval",
]

#: Period of the signed clocking angle (Eq. 24), in radians.
TWO_PI = 2.0 * np.pi

#: Finite query bounds must lie within this many periods of zero; farther out
#: ``floor(lo / period) * period`` no longer reduces ``lo`` to ``[0, period)``.
MAX_BOUND_PERIODS = 2**20

#: Queries a sorted index resolves per pass of ``query_batch``; a performance
#: knob only (large enough to amortise numpy's call overhead, small enough for
#: the temporaries to stay in cache).
QUERY_CHUNK = 65536

#: Entries the k-vector steps over inside one bucket before it falls back to a
#: binary search for that bound (buckets hold ~1 entry; only clusters of
#: equal or nearly equal invariants need more).
KVECTOR_SCAN_STEPS = 8


@dataclass(frozen=True)
class RangeQueryResult:
    """Candidates of a batch of range queries, in compressed-row form.

    Attributes
    ----------
    offsets : numpy.ndarray of intp, shape (Q + 1,)
        Query ``i`` owns ``indices[offsets[i]:offsets[i + 1]]``.
    indices : numpy.ndarray of intp, shape (offsets[-1],)
        Positions into the indexed ``values``, each query's run in ascending
        order of invariant (ties by position).

    Examples
    --------
    >>> r = CircularIndex([0.5, 1.0, 6.0]).query_batch([0.9, -0.5], [1.1, 0.6])
    >>> len(r), r[0].tolist(), r[1].tolist(), r.counts.tolist()
    (2, [1], [2, 0], [1, 2])
    """

    offsets: np.ndarray
    indices: np.ndarray

    def __len__(self) -> int:
        return len(self.offsets) - 1

    def __getitem__(self, i: int) -> np.ndarray:
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"query index must be in [-{n}, {n}), got {i}")
        i %= n
        return self.indices[self.offsets[i] : self.offsets[i + 1]]

    @property
    def counts(self) -> np.ndarray:
        """Number of candidates of each query, shape (Q,)."""
        return np.diff(self.offsets)

    def to_list(self) -> list[np.ndarray]:
        """The candidates as one array per query."""
        return np.split(self.indices, self.offsets[1:-1])


def _check_period(period) -> float:
    return as_real(period, "index period", positive=True)


def _as_values(values, period: float) -> np.ndarray:
    v = coerce_real(values, "index values")
    if v.ndim != 1:
        raise ViewinvError(f"index values must be a 1-D array, got shape {v.shape}")
    bad = np.flatnonzero(~((v >= 0.0) & (v < period)))
    if bad.size:
        k = int(bad[0])
        raise ViewinvError(
            f"index values must be finite and in [0, {period!r}), got {float(v[k])!r} at position {k}"
        )
    return readonly(v)


def _as_bounds(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    lo = coerce_real(lo, "query bounds")
    hi = coerce_real(hi, "query bounds")
    if lo.ndim > 1 or hi.ndim > 1:
        raise ViewinvError(
            f"query bounds must be scalars or 1-D arrays, got shapes {lo.shape} and {hi.shape}"
        )
    try:
        lo, hi = np.broadcast_arrays(np.atleast_1d(lo), np.atleast_1d(hi))
    except ValueError:
        raise ViewinvError(
            f"query bounds must have the same length, got {lo.size} and {hi.size}"
        ) from None
    return lo, hi


def _scalar_bounds(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = coerce_real(lo, "query bounds"), coerce_real(hi, "query bounds")
    if lo.ndim or hi.ndim:
        raise ViewinvError(
            f"query takes scalar bounds (use query_batch for arrays), "
            f"got shapes {lo.shape} and {hi.shape}"
        )
    return lo, hi


def wrap_interval(lo, hi, period: float = TWO_PI) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reduce closed intervals on the circle to pieces inside ``[0, period)``.

    An invariant ``v`` in ``[0, period)`` lies in ``[lo, hi]`` (modulo
    ``period``) iff ``a <= v <= b`` or ``v <= c``; see the module docstring
    for the exact rule.  Every index in this module queries through this
    function, which is what makes their answers identical.

    Parameters
    ----------
    lo, hi : float or array_like, shape (Q,)
        Interval bounds, radians (or units of ``period``).
    period : float
        Circumference of the circle, e.g. ``2*pi`` (signed clocking angle)
        or ``pi`` (unsigned).

    Returns
    -------
    a, b, c : numpy.ndarray, shape (Q,)
        Covering intervals (at least one period wide, ``lo = -inf`` or
        ``hi = inf`` included) come back as ``(-inf, inf, -inf)`` and empty
        ones (both bounds NaN: no interval) as ``(inf, -inf, -inf)``.
        Always ``b >= c``.

    Raises
    ------
    ViewinvError
        If ``hi < lo``, a finite bound is farther than
        :data:`MAX_BOUND_PERIODS` periods from zero, or a bound is
        malformed: one NaN without the other, ``lo = inf`` or ``hi = -inf``.

    Examples
    --------
    >>> a, b, c = wrap_interval([0.5, -0.25], [1.0, 0.25], period=2.0)
    >>> a.tolist(), b.tolist(), c.tolist()
    ([0.5, 1.75], [1.0, 2.25], [-1.0, 0.25])
    """
    period = _check_period(period)
    lo, hi = _as_bounds(lo, hi)
    a, b, c = _wrap(lo, hi, period, 0)
    return a.copy() if a is lo else a, b.copy() if b is hi else b, c


def _wrap(lo: np.ndarray, hi: np.ndarray, period: float, first: int):
    """:func:`wrap_interval` on validated 1-D bounds; ``first`` numbers the queries in messages."""
    with np.errstate(invalid="ignore"):
        width = hi - lo
    if width.size and np.fmin.reduce(width) < 0.0:
        k = int(np.flatnonzero(width < 0.0)[0])
        raise ViewinvError(
            f"interval upper bound must not be below its lower bound, "
            f"got lo={float(lo[k])!r}, hi={float(hi[k])!r} at query {first + k}"
        )
    # The common case, 0 <= lo < period, needs no shift (n = 0): a is lo, b is hi.
    c = hi - period
    if lo.size and (np.fmin.reduce(lo) < 0.0 or np.fmax.reduce(lo) >= period):
        shifted = np.flatnonzero((lo < 0.0) | (lo >= period))
    else:  # NaN bounds are not shifted either (they give empty intervals below)
        shifted = np.zeros(0, dtype=np.intp)
    nonfinite = covering = False
    if width.size:
        with np.errstate(over="ignore", invalid="ignore"):
            nonfinite = not np.isfinite(np.add.reduce(width))  # NaN or infinite widths
        covering = nonfinite or np.fmax.reduce(width) >= period
    a, b = (lo.copy(), hi.copy()) if shifted.size or covering else (lo, hi)
    if shifted.size:
        lo_s, hi_s = lo[shifted], hi[shifted]
        with np.errstate(invalid="ignore"):
            reducible = np.isfinite(lo_s) & (hi_s - lo_s < period)
        too_far = np.flatnonzero(reducible & (np.abs(lo_s) > MAX_BOUND_PERIODS * period))
        if too_far.size:
            k = int(shifted[too_far[0]])
            raise ViewinvError(
                f"interval bounds must lie within {MAX_BOUND_PERIODS} periods of 0, "
                f"got lo={float(lo[k])!r} at query {first + k}"
            )
        lo_s = np.where(reducible, lo_s, 0.0)
        hi_s = np.where(reducible, hi_s, 0.0)
        a[shifted], b[shifted], c[shifted] = _shift_by_periods(lo_s, hi_s, period)
    if covering:
        with np.errstate(invalid="ignore"):
            full = np.flatnonzero(width >= period)
        a[full], b[full], c[full] = -np.inf, np.inf, -np.inf
    if nonfinite:
        _refuse_malformed_bounds(lo, hi, first)
        empty = np.flatnonzero(np.isnan(width))
        a[empty], b[empty], c[empty] = np.inf, -np.inf, -np.inf
    return a, b, c


def _refuse_malformed_bounds(lo: np.ndarray, hi: np.ndarray, first: int) -> None:
    """Raise for the first query with one NaN bound, ``lo = inf`` or ``hi = -inf``.

    Both bounds NaN is an observation without an invariant (no interval, no
    candidates); ``lo = -inf`` or ``hi = inf`` an interval covering the circle.
    """
    lo_nan, hi_nan = np.isnan(lo), np.isnan(hi)
    bad = np.flatnonzero((lo_nan != hi_nan) | (lo == np.inf) | (hi == -np.inf))
    if bad.size:
        k = int(bad[0])
        raise ViewinvError(
            "interval bounds must be numbers with lo < inf and hi > -inf, or both NaN "
            f"(no interval), got lo={float(lo[k])!r}, hi={float(hi[k])!r} at query {first + k}"
        )


def _shift_by_periods(lo, hi, period: float):
    """``(a, b, c)`` for finite bounds with ``lo`` outside ``[0, period)``."""
    n = np.floor(lo / period)
    a = lo - n * period
    n = np.where((lo < 0.0) & (lo >= -period), -1.0, n - (a < 0.0) + (a >= period))
    return lo - n * period, hi - n * period, hi - (n + 1.0) * period


def brute_force_query(values, lo: float, hi: float, period: float = TWO_PI) -> np.ndarray:
    """Positions of the ``values`` inside ``[lo, hi]`` modulo ``period``, by a full scan.

    The reference every index is tested against; O(N).

    Examples
    --------
    >>> brute_force_query([0.1, 3.0, 6.2], 6.0, 6.5).tolist()
    [2, 0]
    """
    period = _check_period(period)
    v = _as_values(values, period)
    (a,), (b,), (c,) = wrap_interval(*_scalar_bounds(lo, hi), period)
    return _scan(v, a, b, c)


def _scan(v: np.ndarray, a: float, b: float, c: float) -> np.ndarray:
    first = (v >= a) & (v <= b)
    hit = np.flatnonzero(first | (v <= c))
    return hit[np.lexsort((hit, v[hit], ~first[hit]))].astype(np.intp)


def _concatenate_ranges(starts: np.ndarray, lengths: np.ndarray, offsets=None) -> np.ndarray:
    """``concatenate([arange(s, s + n) for s, n in zip(starts, lengths)])``, vectorised.

    ``offsets``, if given, is ``[0, cumsum(lengths)]`` already computed.
    """
    if offsets is None:
        offsets = np.zeros(lengths.size + 1, dtype=np.intp)
        np.cumsum(lengths, out=offsets[1:])
    total = int(offsets[-1])
    return np.arange(total, dtype=np.intp) + np.repeat(starts - offsets[:-1], lengths)


def _concatenate_results(parts: list[RangeQueryResult]) -> RangeQueryResult:
    if len(parts) == 1:
        return parts[0]
    if not parts:
        return RangeQueryResult(np.zeros(1, dtype=np.intp), np.zeros(0, dtype=np.intp))
    shift = np.cumsum([0] + [p.indices.size for p in parts[:-1]])
    offsets = np.concatenate(
        [parts[0].offsets[:1]] + [p.offsets[1:] + d for p, d in zip(parts, shift, strict=True)]
    )
    return RangeQueryResult(offsets, np.concatenate([p.indices for p in parts]))


def _position_dtype(n: int) -> type:
    return np.int32 if n < np.iinfo(np.int32).max else np.intp


class BruteForceIndex:
    """Range queries by scanning every entry: the reference implementation.

    Same interface and answers as :class:`CircularIndex`, at O(N) a query.

    Parameters
    ----------
    values : array_like, shape (N,)
        Invariants in ``[0, period)``.
    period : float
        Circumference of the circle.
    """

    __slots__ = ("_values", "period")

    def __init__(self, values, period: float = TWO_PI):
        self.period = _check_period(period)
        self._values = _as_values(values, self.period)

    @property
    def values(self) -> np.ndarray:
        """The indexed invariants, in the order given (read-only)."""
        return self._values

    def __len__(self) -> int:
        return self._values.size

    @property
    def nbytes(self) -> int:
        """Memory held by the index, bytes."""
        return self._values.nbytes

    def query(self, lo: float, hi: float) -> np.ndarray:
        """Positions of the entries in ``[lo, hi]`` (see :meth:`CircularIndex.query`)."""
        (a,), (b,), (c,) = wrap_interval(*_scalar_bounds(lo, hi), self.period)
        return _scan(self._values, a, b, c)

    def query_batch(self, lo, hi) -> RangeQueryResult:
        """Candidates of many intervals (see :meth:`CircularIndex.query_batch`)."""
        a, b, c = wrap_interval(lo, hi, self.period)
        runs = [_scan(self._values, *abc) for abc in zip(a, b, c, strict=True)]
        offsets = np.zeros(len(runs) + 1, dtype=np.intp)
        np.cumsum([r.size for r in runs], out=offsets[1:])
        indices = np.concatenate(runs) if runs else np.zeros(0, dtype=np.intp)
        return RangeQueryResult(offsets, indices)

    def count_batch(self, lo, hi) -> np.ndarray:
        """Number of entries in each interval (see :meth:`CircularIndex.count_batch`)."""
        return self.query_batch(lo, hi).counts


class _SortedIndex(ABC):
    """Sorted invariants; subclasses count the entries below a bound."""

    __slots__ = ("_order", "_sorted", "_values", "period")

    def __init__(self, values, period: float):
        self.period = _check_period(period)
        self._values = _as_values(values, self.period)
        v = self._values
        if np.all(v[1:] >= v[:-1]):  # already sorted: positions are sorted positions
            self._order = None
            self._sorted = v
        else:
            self._order = np.argsort(v, kind="stable").astype(_position_dtype(v.size))
            self._sorted = v[self._order]
            self._order.setflags(write=False)
            self._sorted.setflags(write=False)

    def _sorted_nbytes(self) -> int:
        """Bytes of the values, and of the sorted copy and order unless already sorted."""
        if self._order is None:
            return self._values.nbytes
        return self._values.nbytes + self._sorted.nbytes + self._order.nbytes

    @property
    def values(self) -> np.ndarray:
        """The indexed invariants, in the order given (read-only)."""
        return self._values

    def __len__(self) -> int:
        return self._values.size

    @abstractmethod
    def _count_lt(self, x: np.ndarray) -> np.ndarray:
        """Number of entries ``< x`` for each ``x`` (exact), intp."""

    @abstractmethod
    def _count_le(self, x: np.ndarray) -> np.ndarray:
        """Number of entries ``<= x`` for each ``x`` (exact), intp."""

    def _bounds(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(count_lt(a), count_le(b))``, exact."""
        return self._count_lt(a), self._count_le(b)

    def query(self, lo: float, hi: float) -> np.ndarray:
        """Positions of the entries in ``[lo, hi]`` modulo the period.

        Parameters
        ----------
        lo, hi : float
            Closed interval, radians; may extend past 0 or the period.

        Returns
        -------
        numpy.ndarray of intp
            Positions into :attr:`values`, counterclockwise from ``lo``.
        """
        return self.query_batch(*_scalar_bounds(lo, hi)).indices

    def query_batch(self, lo, hi) -> RangeQueryResult:
        """Candidates of many intervals at once, vectorised.

        Parameters
        ----------
        lo, hi : array_like, shape (Q,)
            Closed intervals, radians.  A query whose two bounds are NaN
            gives no candidates (an observation without an invariant); one
            NaN bound, ``lo = inf`` or ``hi = -inf`` is refused; an interval
            at least one period wide gives every entry.

        Returns
        -------
        RangeQueryResult
            Compressed rows: query ``i``'s positions are ``result[i]``.
        """
        lo, hi = _as_bounds(lo, hi)
        step = QUERY_CHUNK
        parts = [
            self._assemble(*self._runs(*_wrap(lo[i : i + step], hi[i : i + step], self.period, i)))
            for i in range(0, lo.size, step)
        ]
        return _concatenate_results(parts)

    def _runs(self, a, b, c):
        """Each query's answer as runs of sorted positions.

        The first run is ``[start, stop)``.  Wrap-around queries (``c`` at or
        above the smallest entry) add ``[0, min(count_le(c), start))``; when
        the first run reaches the end of the sorted array the two are one
        run in the doubled sorted order, positions ``N .. 2N-1`` standing for
        ``0 .. N-1``.
        """
        n = len(self)
        start, stop = self._bounds(a, b)
        length = np.maximum(stop - start, 0)
        wraps = np.flatnonzero(c >= self._sorted[0]) if n else np.zeros(0, dtype=np.intp)
        if not wraps.size:
            return start, length, None
        extra = np.minimum(self._count_le(c[wraps]), start[wraps])
        if np.all(start[wraps] + length[wraps] == n):
            length[wraps] += extra
            return start, length, ()
        return start, length, (wraps, extra)

    def _assemble(self, start, length, second) -> RangeQueryResult:
        """Compressed rows from the runs of :meth:`_runs` (``second``: none, merged, split)."""
        n = len(self)
        offsets = np.zeros(start.size + 1, dtype=np.intp)
        if not second:
            np.cumsum(length, out=offsets[1:])
            positions = _concatenate_ranges(start, length, offsets)
        else:
            wraps, extra = second
            length2 = np.zeros_like(length)
            length2[wraps] = extra
            np.cumsum(length + length2, out=offsets[1:])
            starts = np.stack([start, np.full_like(start, n)], axis=-1).ravel()
            positions = _concatenate_ranges(starts, np.stack([length, length2], axis=-1).ravel())
        # positions n .. 2n-1 of the doubled sorted order stand for 0 .. n-1
        if self._order is not None:
            positions = np.take(self._order, positions, mode="wrap").astype(np.intp)
        elif second is not None:
            positions = np.where(positions >= n, positions - n, positions)
        return RangeQueryResult(offsets, positions)

    def count_batch(self, lo, hi) -> np.ndarray:
        """Number of entries in each interval, without listing them.

        Parameters
        ----------
        lo, hi : array_like, shape (Q,)
            Closed intervals, radians (as for :meth:`query_batch`).

        Returns
        -------
        numpy.ndarray of intp, shape (Q,)
            ``query_batch(lo, hi).counts``, exactly, at the cost of the search alone.
        """
        lo, hi = _as_bounds(lo, hi)
        step = QUERY_CHUNK
        counts = [
            _run_lengths(*self._runs(*_wrap(lo[i : i + step], hi[i : i + step], self.period, i)))
            for i in range(0, lo.size, step)
        ]
        return np.concatenate(counts) if counts else np.zeros(0, dtype=np.intp)


def _run_lengths(start, length, second) -> np.ndarray:
    if second:
        wraps, extra = second
        length = length.copy()
        length[wraps] += extra
    return length.astype(np.intp, copy=False)


class CircularIndex(_SortedIndex):
    """Sorted invariants with binary-search range queries that wrap across 0 / period.

    Parameters
    ----------
    values : array_like, shape (N,)
        Invariants in ``[0, period)``, e.g. the clocking angles of a catalog
        (Eq. 24).  May be empty; duplicates are allowed.
    period : float
        Circumference of the circle: ``2*pi`` for the signed clocking angle,
        ``pi`` for the unsigned one.

    Notes
    -----
    Bounds are inclusive and intervals are reduced by :func:`wrap_interval`;
    the answers equal :class:`BruteForceIndex`'s exactly, order included.

    Examples
    --------
    >>> idx = CircularIndex([6.0, 0.5, 1.0, 3.0])
    >>> idx.query(0.5, 1.0).tolist()      # both bounds inclusive
    [1, 2]
    >>> idx.query(5.9, 6.9).tolist()      # wraps across 2*pi
    [0, 1]
    >>> idx.query(-1.0, 6.0).tolist()     # wider than the circle
    [1, 2, 3, 0]
    """

    __slots__ = ()

    def __init__(self, values, period: float = TWO_PI):
        super().__init__(values, period)

    @property
    def nbytes(self) -> int:
        """Memory held by the index (values, sorted copy, order), bytes."""
        return self._sorted_nbytes()

    def _count_lt(self, x: np.ndarray) -> np.ndarray:
        return np.searchsorted(self._sorted, x, side="left")

    def _count_le(self, x: np.ndarray) -> np.ndarray:
        return np.searchsorted(self._sorted, x, side="right")


class KVectorIndex(_SortedIndex):
    """Mortari's k-vector over circular invariants: O(1) a bound plus a short scan.

    The value axis is cut into ``M = ceil(buckets_per_entry * N)`` equal
    buckets by the linear map
    ``j(x) = trunc(clip((x - v_min) * M / (v_max - v_min), 0, M))`` and
    ``K[j]`` counts the entries in buckets below ``j`` (refs. 27-29).
    Entries and queries go through the same floating-point map, which is
    monotone, so every entry of a lower bucket is below the query and every
    entry of a higher bucket above it: the number of entries below ``x`` is
    ``K[j(x)]`` plus the entries of bucket ``j(x)`` alone that are below
    ``x``.

    Each bucket's record holds ``K[j]``, its entry count and its first
    entry's value side by side, so one memory read settles a bound whenever
    the bucket holds at most one entry (or its first entry is not below the
    bound); the others (about ``1 / (3 * buckets_per_entry**2)`` of the
    bounds for uniform invariants) step through the sorted values, and after
    :data:`KVECTOR_SCAN_STEPS` steps (clustered or duplicated invariants)
    finish with a binary search.  The answer is exact whatever the
    distribution.  Batches are processed in chunks of :data:`QUERY_CHUNK`
    queries, with each query's two bounds side by side.

    Parameters
    ----------
    values : array_like, shape (N,)
        Invariants in ``[0, period)``; at most ``2**31 - 2`` of them.
    period : float
        Circumference of the circle.
    buckets_per_entry : float
        Table size relative to ``N``: more buckets mean fewer bounds that
        need a scan and more memory (16 bytes a bucket).

    Raises
    ------
    TooLargeError
        For more than ``2**31 - 2`` entries (the table holds 32-bit counts).

    Examples
    --------
    >>> idx = KVectorIndex([6.0, 0.5, 1.0, 3.0])
    >>> idx.query(0.5, 1.0).tolist(), idx.query(5.9, 6.9).tolist()
    ([1, 2], [0, 1])
    """

    __slots__ = ("_padded", "_records", "_scale", "_v0", "n_buckets")

    def __init__(self, values, period: float = TWO_PI, *, buckets_per_entry: float = 2.0):
        bpe = as_real(buckets_per_entry, "buckets_per_entry", positive=True)
        size = np.shape(values)[0] if np.ndim(values) else 0
        if size > KVECTOR_MAX_ENTRIES:
            raise TooLargeError(
                f"a k-vector index holds at most {KVECTOR_MAX_ENTRIES} entries, got {size}"
            )
        super().__init__(values, period)
        n = len(self)
        self.n_buckets = max(1, int(np.ceil(bpe * n)))
        if self.n_buckets > KVECTOR_MAX_ENTRIES:
            raise TooLargeError(
                f"a k-vector table holds at most {KVECTOR_MAX_ENTRIES} buckets, "
                f"got {self.n_buckets} ({bpe!r} a entry for {n} entries)"
            )
        self._v0 = float(self._sorted[0]) if n else 0.0
        span = float(self._sorted[-1]) - self._v0 if n else 0.0
        scale = self.n_buckets / span if span > 0.0 else np.inf
        # a span so small that the map overflows (subnormal spacing) falls back to the period
        self._scale = scale if np.isfinite(scale) else self.n_buckets / self.period
        # NaN after the last entry: "value < x" and "value <= x" are false there.
        self._padded = np.append(self._sorted, np.nan)
        self._padded.setflags(write=False)
        self._sorted = self._padded[:-1]
        if self._order is None:  # already sorted: the values are the sorted copy
            self._values = self._sorted
        k = np.searchsorted(self._bucket(self._sorted), np.arange(self.n_buckets + 2))
        self._records = _kvector_records(self._padded, k)
        self._records.setflags(write=False)

    @property
    def nbytes(self) -> int:
        """Memory held by the index (values, sorted copy, order, bucket records), bytes."""
        if self._order is None:
            return self._padded.nbytes + self._records.nbytes
        return self._values.nbytes + self._order.nbytes + self._padded.nbytes + self._records.nbytes

    def _bucket(self, x: np.ndarray) -> np.ndarray:
        with np.errstate(invalid="ignore", over="ignore"):
            z = (x - self._v0) * self._scale
        return np.clip(z, 0.0, float(self.n_buckets)).astype(np.intp)

    def _first_guess(self, x: np.ndarray, inclusive: np.ndarray | bool):
        """``K[j] + (head below x)`` and whether the bucket may hold more entries below ``x``."""
        rec = self._records[self._bucket(x)]
        head = rec.real
        meta = rec.view(np.int32).reshape(-1, 4)  # int32 columns 2, 3: K[j] and n_j
        if inclusive is True:
            below = head <= x
        elif inclusive is False:
            below = head < x
        else:  # interleaved (a, b) pairs: strict for a, inclusive for b
            below = np.empty(x.shape, dtype=bool)
            np.less(head[0::2], x[0::2], out=below[0::2])
            np.less_equal(head[1::2], x[1::2], out=below[1::2])
        pos = meta[:, 2].astype(np.intp)
        pos += below
        more = np.flatnonzero(below & (meta[:, 3] > 1))
        return pos, more

    def _finish(self, pos: np.ndarray, x: np.ndarray, more: np.ndarray, inclusive: bool):
        """Step ``pos[more]`` past the remaining entries below ``x[more]`` (in place)."""
        below = np.less_equal if inclusive else np.less
        p = pos[more]
        xm = x[more]
        for _ in range(KVECTOR_SCAN_STEPS):
            go = np.flatnonzero(below(np.take(self._padded, p), xm))
            if not go.size:
                break
            p[go] += 1
        else:
            go = np.flatnonzero(below(np.take(self._padded, p), xm))
            if go.size:
                side = "right" if inclusive else "left"
                p[go] = np.searchsorted(self._sorted, xm[go], side=side)
        pos[more] = p

    def _count_lt(self, x: np.ndarray) -> np.ndarray:
        pos, more = self._first_guess(x, False)
        self._finish(pos, x, more, inclusive=False)
        return pos

    def _count_le(self, x: np.ndarray) -> np.ndarray:
        pos, more = self._first_guess(x, True)
        self._finish(pos, x, more, inclusive=True)
        return pos

    def _bounds(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # Each query's two bounds side by side: their records usually share a cache line.
        x = np.stack([a, b], axis=-1).ravel()
        pos, more = self._first_guess(x, None)
        odd = (more & 1).astype(bool)
        self._finish(pos, x, more[~odd], inclusive=False)
        self._finish(pos, x, more[odd], inclusive=True)
        return pos[0::2], pos[1::2]


#: Most entries (and buckets) a :class:`KVectorIndex` holds: its counts are 32-bit.
KVECTOR_MAX_ENTRIES = 2**31 - 2


def _kvector_records(padded: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Bucket records ``(value of entry K[j], (K[j], n_j) as two int32)``, 16 bytes each.

    ``k`` has ``M + 2`` cumulative counts; the result has ``M + 1`` records
    as a complex128 array, so that one fancy-index read fetches a record.
    """
    meta = np.stack([k[:-1], np.diff(k)], axis=-1).astype(np.int32)
    records = np.empty((k.size - 1, 2), dtype=np.float64)
    records[:, 0] = padded[k[:-1]]
    records[:, 1] = meta.view(np.float64).reshape(-1)
    return records.view(np.complex128).reshape(-1)
