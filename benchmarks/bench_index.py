"""Batched circular range queries: k-vector and sorted search against np.searchsorted and brute force.

Target (issue, item 4): at 10^7 entries, with queries in random order, the
k-vector's batched queries at least 30x faster than ``np.searchsorted``,
returning exactly the brute-force answer.

Set-up: N invariants uniform on [0, 2 pi) in random order; Q query centres
uniform on the circle (so some intervals cross 0 / 2 pi), half-width
``lam * pi / N``, i.e. ``lam`` expected entries per query (1: the window is
as wide as the catalog spacing, Fig. 3; 0.1: a well-separated catalog).
Variants, all on the same queries:

* ``np.searchsorted``: the two bare binary searches of the bounds on the
  sorted invariants (no wrap-around, no candidate list): the baseline;
* ``CircularIndex.query_batch``: sorted search, full answer (CSR rows of
  catalog positions, wrap-around, inclusive bounds);
* ``count_batch``: the same searches, returning only the number of entries
  of each interval (exact), i.e. the range query without the list;
* ``KVectorIndex.query_batch``: Mortari's k-vector, the same full answer;
  "entries stored sorted" is an index over invariants given in ascending
  order, as :func:`prepare_catalog` stores a catalog, which needs no
  position-to-entry table (positions are the answer);
* ``BruteForceIndex.query_batch``: a scan per query (small N only).

Every repeat times all variants back to back in a rotating order; figures
are medians over repeats, and ratios are medians of per-repeat ratios to
``np.searchsorted`` of the same repeat, which is what a shared, noisy
machine can measure.  Answers are checked equal (k-vector == sorted, and ==
brute force where it runs) before timing.

Run: ``python benchmarks/bench_index.py [--sizes 3 4 5 6 7] [--queries 200000] [--lam 1 0.1]``.
"""

import argparse
import sys
import time

import numpy as np
from _common import machine

from viewinv.numeric import TWO_PI, BruteForceIndex, CircularIndex, KVectorIndex

BRUTE_FORCE_MAX_WORK = 2e8  # entries x queries scanned by brute force in one timing


def _time(f) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def measure(n: int, q: int, lam: float, repeats: int, rng) -> list[tuple]:
    """Rows (variant, ns per query, ratio to np.searchsorted, bytes per entry, candidates per query)."""
    values = rng.uniform(0.0, TWO_PI, n)
    centre = rng.uniform(0.0, TWO_PI, q)
    half = lam * np.pi / n
    lo, hi = centre - half, centre + half
    sorted_index = CircularIndex(values)
    kvector = KVectorIndex(values)
    s = np.sort(values)
    presorted = KVectorIndex(s)  # as prepare_catalog stores a catalog: no order array
    variants = {
        "np.searchsorted (2 bounds, baseline)": (
            lambda: (np.searchsorted(s, lo, "left"), np.searchsorted(s, hi, "right")),
            s.nbytes,
        ),
        "CircularIndex.count_batch (sorted)": (
            lambda: sorted_index.count_batch(lo, hi),
            sorted_index.nbytes,
        ),
        "KVectorIndex.count_batch (k-vector)": (
            lambda: kvector.count_batch(lo, hi),
            kvector.nbytes,
        ),
        "CircularIndex.query_batch (sorted)": (
            lambda: sorted_index.query_batch(lo, hi),
            sorted_index.nbytes,
        ),
        "KVectorIndex.query_batch (k-vector)": (
            lambda: kvector.query_batch(lo, hi),
            kvector.nbytes,
        ),
        "KVectorIndex.query_batch, entries stored sorted": (
            lambda: presorted.query_batch(lo, hi),
            presorted.nbytes,
        ),
    }
    reference = sorted_index.query_batch(lo, hi)
    got = kvector.query_batch(lo, hi)
    assert np.array_equal(got.offsets, reference.offsets), "k-vector != sorted"
    assert np.array_equal(got.indices, reference.indices), "k-vector != sorted"
    assert np.array_equal(kvector.count_batch(lo, hi), reference.counts), "counts != sorted"
    assert np.array_equal(sorted_index.count_batch(lo, hi), reference.counts), "counts != sorted"
    q_brute = int(min(q, BRUTE_FORCE_MAX_WORK / n))
    if q_brute >= 100:
        brute = BruteForceIndex(values)
        lo_b, hi_b = lo[:q_brute], hi[:q_brute]
        expected = brute.query_batch(lo_b, hi_b)
        for idx in (sorted_index, kvector):
            got = idx.query_batch(lo_b, hi_b)
            assert np.array_equal(got.offsets, expected.offsets), "index != brute force"
            assert np.array_equal(got.indices, expected.indices), "index != brute force"
        variants["BruteForceIndex.query_batch (scan)"] = (
            lambda: brute.query_batch(lo_b, hi_b),
            brute.nbytes,
        )
    counts = {name: (q_brute if name.startswith("Brute") else q) for name in variants}
    names = list(variants)
    times = {k: [] for k in names}
    for r in range(repeats):
        for k in names[r % len(names) :] + names[: r % len(names)]:
            times[k].append(_time(variants[k][0]) / counts[k])
    base = np.array(times[names[0]])
    rows = []
    for k in names:
        t = np.array(times[k])
        rows.append((k, 1e9 * float(np.median(t)), float(np.median(base / t)), variants[k][1] / n))
    return rows, float(reference.counts.mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[3, 4, 5, 6, 7], help="log10 of N")
    parser.add_argument("--queries", type=int, default=200_000, help="queries per batch")
    parser.add_argument(
        "--lam", type=float, nargs="+", default=[1.0, 0.1], help="entries per window"
    )
    parser.add_argument("--repeats", type=int, default=7, help="timings per variant")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    print("Batched circular range queries, queries in random order, exact answers checked.\n")
    print(f"Machine: {machine()}")
    print(f"Command: python benchmarks/bench_index.py {' '.join(sys.argv[1:])}".rstrip())
    print(f"Queries per batch: {args.queries}; repeats: {args.repeats}; medians over repeats.\n")
    print(
        "| N | entries per window | variant | ns / query | speed-up vs np.searchsorted | bytes / entry |"
    )
    print("|---:|---:|:---|---:|---:|---:|")
    for e in args.sizes:
        n = 10**e
        for lam in args.lam:
            rows, per_query = measure(n, args.queries, lam, args.repeats, rng)
            for name, ns, ratio, bpe in rows:
                print(
                    f"| 10^{e} | {per_query:.2f} | {name} | {ns:,.0f} | {ratio:.1f}x | {bpe:.0f} |"
                )
            sys.stdout.flush()


if __name__ == "__main__":
    main()
