"""The circular index: every implementation returns exactly what brute force returns."""

import functools

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from viewinv.errors import TooLargeError, ViewinvError
from viewinv.numeric import index as index_module
from viewinv.numeric.index import (
    MAX_BOUND_PERIODS,
    TWO_PI,
    BruteForceIndex,
    CircularIndex,
    KVectorIndex,
    RangeQueryResult,
    brute_force_query,
    wrap_interval,
)

BELOW_TWO_PI = float(np.nextafter(TWO_PI, 0.0))

#: Every implementation, run against every case.  The coarse k-vector (one
#: bucket per twenty entries) forces long bucket scans and the binary-search
#: fallback; the fine one leaves most buckets empty.
IMPLEMENTATIONS = {
    "brute-force": BruteForceIndex,
    "sorted": CircularIndex,
    "k-vector": KVectorIndex,
    "k-vector-coarse": functools.partial(KVectorIndex, buckets_per_entry=0.05),
    "k-vector-fine": functools.partial(KVectorIndex, buckets_per_entry=8.0),
}

#: (name, values, period, lo, hi, expected positions in their documented order).
CASES = [
    ("inclusive-both-bounds", [6.0, 0.5, 1.0, 3.0], TWO_PI, 0.5, 1.0, [1, 2]),
    ("point-interval-on-entry", [6.0, 0.5, 1.0, 3.0], TWO_PI, 3.0, 3.0, [3]),
    ("point-interval-between", [6.0, 0.5, 1.0, 3.0], TWO_PI, 2.0, 2.0, []),
    ("wrap-across-two-pi", [6.0, 0.5, 1.0, 3.0], TWO_PI, 5.9, 6.9, [0, 1]),
    ("wrap-from-negative-lo", [6.0, 0.5, 1.0, 3.0], TWO_PI, -0.5, 0.5, [0, 1]),
    ("lo-one-period-up", [6.0, 0.5, 1.0, 3.0], TWO_PI, TWO_PI + 0.9, TWO_PI + 1.1, [2]),
    ("wider-than-circle", [6.0, 0.5, 1.0, 3.0], TWO_PI, -1.0, 6.0, [1, 2, 3, 0]),
    ("exactly-one-period", [6.0, 0.5, 1.0, 3.0], TWO_PI, 1.0, 1.0 + TWO_PI, [1, 2, 3, 0]),
    ("zero-and-top-of-circle", [0.0, BELOW_TWO_PI, 3.0], TWO_PI, BELOW_TWO_PI, TWO_PI, [1, 0]),
    ("hi-exactly-two-pi", [0.0, 1.0], TWO_PI, 6.0, TWO_PI, [0]),
    ("lo-zero-inclusive", [0.0, 1.0], TWO_PI, 0.0, 0.5, [0]),
    ("duplicates-in-position-order", [2.0, 1.0, 2.0, 2.0], TWO_PI, 2.0, 2.0, [0, 2, 3]),
    ("nan-bounds-are-no-interval", [0.0, 1.0], TWO_PI, np.nan, np.nan, []),
    ("infinite-width-is-everything", [1.0, 0.0], TWO_PI, -np.inf, 0.0, [1, 0]),
    ("empty-catalog", [], TWO_PI, 0.0, 1.0, []),
    ("empty-catalog-full-circle", [], TWO_PI, 0.0, 10.0, []),
    ("unsigned-period-pi", [0.1, 3.1, 1.5], np.pi, 3.0, 3.3, [1, 0]),
    # lo = 10.5 periods: b = hi - 10*P rounds just below 2*pi, so the entry just
    # below 2*pi is outside [a, b] while the wrap piece [0, c = 0] holds 0.0;
    # the two runs are not contiguous.
    (
        "split-runs-after-rounding",
        [0.0, 4.0, BELOW_TWO_PI],
        TWO_PI,
        10.5 * TWO_PI,
        11 * TWO_PI,
        [1, 0],
    ),
]


@pytest.mark.parametrize("impl", IMPLEMENTATIONS.values(), ids=IMPLEMENTATIONS.keys())
@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_index_cases(impl, case):
    _, values, period, lo, hi, expected = case
    idx = impl(values, period)
    assert idx.query(lo, hi).tolist() == expected
    batch = idx.query_batch([lo, lo], [hi, hi])
    assert [r.tolist() for r in batch.to_list()] == [expected, expected]
    assert batch.counts.tolist() == [len(expected)] * 2


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_brute_force_query_function_matches_cases(case):
    _, values, period, lo, hi, expected = case
    assert brute_force_query(values, lo, hi, period).tolist() == expected


def test_split_runs_case_really_splits():
    _, b, c = wrap_interval(10.5 * TWO_PI, 11 * TWO_PI)
    assert b[0] < BELOW_TWO_PI and c[0] == 0.0


# --- property tests -----------------------------------------------------------

angles = functools.partial(st.floats, min_value=0.0, max_value=BELOW_TWO_PI)
catalog_values = st.lists(
    st.one_of(angles(), st.sampled_from([0.0, BELOW_TWO_PI, np.pi, 1.0])), max_size=60
)
bounds = st.floats(min_value=-3 * TWO_PI, max_value=3 * TWO_PI)
widths = st.one_of(
    st.floats(min_value=0.0, max_value=1.5 * TWO_PI),
    st.sampled_from([0.0, TWO_PI, float(np.nextafter(TWO_PI, 0.0)), 1e-12]),
)


def _intervals(values, draw_lo, draw_w, snap):
    """Bounds, half of them snapped onto catalog values (exact boundaries)."""
    lo, w = np.array(draw_lo, dtype=float), np.array(draw_w, dtype=float)
    if values and snap:
        lo[::2] = np.resize(values, lo[::2].size)
    return lo, lo + w


@settings(max_examples=150, deadline=None)
@given(
    values=catalog_values,
    lo=st.lists(bounds, min_size=1, max_size=12),
    w=st.lists(widths, min_size=12, max_size=12),
    snap=st.booleans(),
)
@example(values=[0.0, 0.0, BELOW_TWO_PI], lo=[0.0], w=[0.0] * 12, snap=False)
@example(values=[0.0, BELOW_TWO_PI], lo=[BELOW_TWO_PI], w=[TWO_PI - BELOW_TWO_PI] * 12, snap=False)
@example(values=[1.0, 1.0, 1.0], lo=[-TWO_PI + 1.0], w=[0.0] * 12, snap=False)
@example(values=[np.pi], lo=[-np.pi], w=[TWO_PI] * 12, snap=False)
@example(values=[], lo=[0.0], w=[TWO_PI] * 12, snap=False)
@example(values=[3.0] * 40, lo=[3.0, 2.9], w=[0.0, 0.2] + [0.0] * 10, snap=False)
def test_every_index_equals_brute_force(values, lo, w, snap):
    lo, hi = _intervals(values, lo, w[: len(lo)], snap)
    reference = BruteForceIndex(values).query_batch(lo, hi)
    for name, impl in IMPLEMENTATIONS.items():
        idx = impl(values)
        got = idx.query_batch(lo, hi)
        assert np.array_equal(got.offsets, reference.offsets), name
        assert np.array_equal(got.indices, reference.indices), name
        assert np.array_equal(idx.count_batch(lo, hi), reference.counts), name


@settings(max_examples=100, deadline=None)
@given(values=catalog_values, lo=bounds, w=st.floats(min_value=0.0, max_value=1.5 * TWO_PI))
def test_brute_force_matches_circular_arc_definition(values, lo, w):
    """Away from rounding distance of a bound, membership is the arc's."""
    v = np.array(values, dtype=float)
    got = set(brute_force_query(v, lo, lo + w).tolist())
    offset = np.mod(v - lo, TWO_PI)  # counterclockwise distance from lo
    inside = (offset <= w) | (w >= TWO_PI)
    clear = (np.abs(offset - w) > 1e-9) & (np.abs(offset) > 1e-9) & (np.abs(offset - TWO_PI) > 1e-9)
    assert {i for i in np.flatnonzero(inside & clear)} <= got
    assert not got & set(np.flatnonzero(~inside & clear).tolist())


@settings(max_examples=60, deadline=None)
@given(values=catalog_values, lo=bounds, w=widths)
def test_candidates_are_listed_counterclockwise_from_lo(values, lo, w):
    got = brute_force_query(values, lo, lo + w)
    assert len(set(got.tolist())) == got.size
    if got.size and (lo + w) - lo < TWO_PI:  # a covering interval lists from 0 instead
        offset = np.mod(np.asarray(values)[got] - lo, TWO_PI)
        near_lo = np.minimum(offset, TWO_PI - offset) < 1e-9
        assert np.all(np.diff(offset[~near_lo]) >= 0)


@settings(max_examples=60, deadline=None)
@given(values=catalog_values, lo=bounds, w=widths)
def test_single_query_equals_batch_of_one(values, lo, w):
    for impl in IMPLEMENTATIONS.values():
        idx = impl(values)
        assert np.array_equal(idx.query(lo, lo + w), idx.query_batch([lo], [lo + w])[0])


# --- wrap_interval --------------------------------------------------------------


@given(lo=angles(), w=st.floats(min_value=0.0, max_value=0.99 * TWO_PI))
def test_wrap_interval_keeps_bounds_in_first_period_bit_for_bit(lo, w):
    (a,), (b,), (c,) = wrap_interval(lo, lo + w)
    assert a == lo and b == lo + w and c == (lo + w) - TWO_PI


@given(lo=st.floats(min_value=-TWO_PI, max_value=-1e-300), w=st.floats(0.0, 0.99 * TWO_PI))
def test_wrap_interval_keeps_hi_for_lo_just_below_zero(lo, w):
    (a,), _, (c,) = wrap_interval(lo, lo + w)
    assert c == lo + w and 0.0 <= a <= TWO_PI


@given(lo=st.floats(min_value=-1e4, max_value=1e4), w=st.floats(0.0, 0.99 * TWO_PI))
def test_wrap_interval_reduces_lo_into_one_period(lo, w):
    (a,), (b,), (c,) = wrap_interval(lo, lo + w)
    assert 0.0 <= a <= TWO_PI
    assert b >= c


def test_wrap_interval_marks_covering_and_empty_intervals():
    a, b, c = wrap_interval([0.0, np.nan, -np.inf, 1.0], [TWO_PI, np.nan, np.inf, np.inf])
    assert a.tolist() == [-np.inf, np.inf, -np.inf, -np.inf]
    assert b.tolist() == [np.inf, -np.inf, np.inf, np.inf]
    assert c.tolist() == [-np.inf] * 4


def test_wrap_interval_does_not_alias_its_inputs():
    lo, hi = np.array([1.0]), np.array([2.0])
    a, b, _ = wrap_interval(lo, hi)
    a[0] = b[0] = 5.0
    assert lo[0] == 1.0 and hi[0] == 2.0


# --- k-vector specifics ------------------------------------------------------------


def test_kvector_exact_on_heavily_duplicated_catalog():
    rng = np.random.default_rng(5)
    values = np.concatenate([np.full(500, 2.0), rng.uniform(0, TWO_PI, 200), np.full(50, 0.0)])
    lo = np.concatenate([[2.0, 2.0, 0.0, np.nextafter(2.0, 0)], rng.uniform(-1, 7, 200)])
    hi = np.concatenate([[2.0, 2.5, 0.0, 2.0], lo[4:] + rng.exponential(0.3, 200)])
    reference = BruteForceIndex(values).query_batch(lo, hi)
    for bpe in (0.01, 1.0, 3.0):
        got = KVectorIndex(values, buckets_per_entry=bpe).query_batch(lo, hi)
        assert np.array_equal(got.offsets, reference.offsets)
        assert np.array_equal(got.indices, reference.indices)
    assert reference[0].size == 500


def test_kvector_exact_on_subnormal_spread():
    tiny = 5e-324  # the smallest subnormal: M / span overflows
    values = [0.0, tiny, tiny, 2 * tiny]
    lo = [0.0, tiny, 2 * tiny, -1.0]
    hi = [0.0, tiny, 1.0, 0.0]
    reference = BruteForceIndex(values).query_batch(lo, hi)
    got = KVectorIndex(values).query_batch(lo, hi)
    assert np.array_equal(got.indices, reference.indices)
    assert [r.tolist() for r in got.to_list()] == [[0], [1, 2], [3], [0]]


def test_kvector_exact_on_single_valued_catalog():
    idx = KVectorIndex([1.5] * 7)
    assert idx.query(1.5, 1.5).tolist() == list(range(7))
    assert idx.query(np.nextafter(1.5, 2.0), 2.0).tolist() == []


def test_batches_larger_than_a_chunk_are_stitched(monkeypatch):
    monkeypatch.setattr(index_module, "QUERY_CHUNK", 7)
    rng = np.random.default_rng(2)
    values = rng.uniform(0, TWO_PI, 300)
    lo = rng.uniform(-TWO_PI, TWO_PI, 50)
    hi = lo + rng.exponential(0.05, 50)
    reference = BruteForceIndex(values).query_batch(lo, hi)
    for impl in (CircularIndex, KVectorIndex):
        got = impl(values).query_batch(lo, hi)
        assert np.array_equal(got.offsets, reference.offsets)
        assert np.array_equal(got.indices, reference.indices)


def test_presorted_values_need_no_order_array():
    values = np.sort(np.random.default_rng(3).uniform(0, TWO_PI, 100))
    shuffled = values[::-1].copy()
    assert CircularIndex(values).nbytes == values.nbytes
    assert CircularIndex(shuffled).nbytes > values.nbytes
    assert (
        CircularIndex(values).query(1.0, 2.0).tolist()
        == brute_force_query(values, 1.0, 2.0).tolist()
    )


def test_empty_batch():
    for impl in IMPLEMENTATIONS.values():
        r = impl([1.0, 2.0]).query_batch([], [])
        assert len(r) == 0 and r.offsets.tolist() == [0] and r.indices.size == 0
        assert impl([1.0, 2.0]).count_batch([], []).tolist() == []


def test_counts_of_split_runs_add_both_pieces():
    values = [0.0, 4.0, BELOW_TWO_PI]
    for impl in IMPLEMENTATIONS.values():
        assert impl(values).count_batch([10.5 * TWO_PI, 1.0], [11 * TWO_PI, 7.0]).tolist() == [2, 3]


def test_results_are_intp_positions():
    for impl in IMPLEMENTATIONS.values():
        r = impl([3.0, 1.0]).query_batch([0.0], [4.0])
        assert r.indices.dtype == np.intp and r.offsets.dtype == np.intp


def test_index_values_are_read_only_copies():
    values = np.array([1.0, 2.0])
    for impl in IMPLEMENTATIONS.values():
        idx = impl(values)
        values[0] = 3.0
        assert idx.values[0] == 1.0
        values[0] = 1.0
        with pytest.raises(ValueError, match="read-only"):
            idx.values[0] = 0.5
        assert len(idx) == 2 and idx.nbytes >= 16


# --- errors ---------------------------------------------------------------------


@pytest.mark.parametrize("impl", IMPLEMENTATIONS.values(), ids=IMPLEMENTATIONS.keys())
def test_reversed_interval_is_refused(impl):
    idx = impl([1.0])
    with pytest.raises(
        ViewinvError, match=r"must not be below its lower bound, got lo=2.0, hi=1.0 at query 1"
    ):
        idx.query_batch([0.0, 2.0], [1.0, 1.0])


#: Bounds that are no interval: one NaN without the other, lo = inf, hi = -inf.
MALFORMED_BOUNDS = [
    (np.nan, 1.0, "lo=nan, hi=1.0"),
    (0.5, np.nan, "lo=0.5, hi=nan"),
    (np.inf, np.inf, "lo=inf, hi=inf"),
    (-np.inf, -np.inf, "lo=-inf, hi=-inf"),
]


@pytest.mark.parametrize("impl", IMPLEMENTATIONS.values(), ids=IMPLEMENTATIONS.keys())
@pytest.mark.parametrize(("lo", "hi", "seen"), MALFORMED_BOUNDS)
def test_malformed_bounds_are_refused_by_every_query(impl, lo, hi, seen):
    idx = impl([0.0, 1.0])
    refused = (
        f"interval bounds must be numbers with lo < inf and hi > -inf, or both NaN .* got {seen}"
    )
    with pytest.raises(ViewinvError, match=refused + " at query 0$"):
        idx.query(lo, hi)
    with pytest.raises(ViewinvError, match=refused + " at query 1$"):
        idx.query_batch([0.0, lo], [1.0, hi])
    with pytest.raises(ViewinvError, match=refused + " at query 1$"):
        idx.count_batch([0.0, lo], [1.0, hi])
    with pytest.raises(ViewinvError, match=refused + " at query 0$"):
        brute_force_query([0.0, 1.0], lo, hi)
    with pytest.raises(ViewinvError, match=refused + " at query 0$"):
        wrap_interval(lo, hi)


def test_reversed_interval_is_numbered_across_chunks(monkeypatch):
    monkeypatch.setattr(index_module, "QUERY_CHUNK", 2)
    with pytest.raises(ViewinvError, match=r"at query 3$"):
        CircularIndex([1.0]).query_batch([0.0, 0.0, 0.0, 2.0], [1.0, 1.0, 1.0, 1.0])


@pytest.mark.parametrize("impl", IMPLEMENTATIONS.values(), ids=IMPLEMENTATIONS.keys())
@pytest.mark.parametrize(
    ("values", "message"),
    [
        ([1.0, TWO_PI], r"in \[0, 6.283185307179586\), got 6.283185307179586 at position 1"),
        ([-0.5], r"got -0.5 at position 0"),
        ([0.1, np.nan], r"got nan at position 1"),
        ([[1.0]], r"must be a 1-D array, got shape \(1, 1\)"),
    ],
)
def test_bad_index_values_are_refused(impl, values, message):
    with pytest.raises(ViewinvError, match=message):
        impl(values)


@pytest.mark.parametrize("period", [0.0, -1.0, np.inf, np.nan])
def test_bad_period_is_refused(period):
    with pytest.raises(ViewinvError, match="index period must be finite and positive, got"):
        CircularIndex([], period)


def test_far_bounds_are_refused():
    far = 2.0 * MAX_BOUND_PERIODS * TWO_PI
    with pytest.raises(
        ViewinvError, match=f"within {MAX_BOUND_PERIODS} periods of 0, got lo={far!r} at query 0"
    ):
        CircularIndex([1.0]).query(far, far + 1.0)
    # a covering interval needs no reduction, however far out
    assert CircularIndex([1.0]).query(far, far + 10.0).tolist() == [0]


def test_query_takes_scalars_only():
    with pytest.raises(ViewinvError, match=r"query takes scalar bounds \(use query_batch"):
        CircularIndex([1.0]).query([0.0], [1.0])
    with pytest.raises(ViewinvError, match=r"query bounds must have the same length, got 2 and 3"):
        CircularIndex([1.0]).query_batch([0.0, 1.0], [1.0, 2.0, 3.0])
    with pytest.raises(ViewinvError, match=r"scalars or 1-D arrays, got shapes \(1, 1\)"):
        CircularIndex([1.0]).query_batch([[0.0]], [1.0])


@pytest.mark.parametrize("bpe", [0.0, -1.0, np.nan])
def test_bad_bucket_density_is_refused(bpe):
    with pytest.raises(ViewinvError, match="buckets_per_entry must be finite and positive, got"):
        KVectorIndex([1.0], buckets_per_entry=bpe)


def test_too_many_buckets_is_refused():
    with pytest.raises(TooLargeError, match="holds at most 2147483646 buckets, got"):
        KVectorIndex([1.0, 2.0], buckets_per_entry=2.0**31)


def test_result_rows_are_bounds_checked():
    r = RangeQueryResult(np.array([0, 1, 3]), np.array([4, 5, 6]))
    assert r[-1].tolist() == [5, 6]
    with pytest.raises(IndexError, match=r"query index must be in \[-2, 2\), got 2"):
        r[2]


@pytest.mark.parametrize("impl", [CircularIndex, KVectorIndex])
def test_overlapping_pieces_are_merged_without_duplicates(impl):
    """Pieces [a, b] and [0, c] overlapping (a rounding guard): no position twice.

    wrap_interval never produced c >= a in a search, so the pieces are fed directly.
    """
    values = np.array([0.5, 1.5, 3.0])
    idx = impl(values)
    for a, b, c in [(1.0, 10.0, 2.0), (1.0, 2.0, 1.8)]:
        pieces = np.array([a]), np.array([b]), np.array([c])
        got = idx._assemble(*idx._runs(*pieces))
        assert got.indices.tolist() == index_module._scan(values, a, b, c).tolist()
    assert got.indices.tolist() == [1, 0]
