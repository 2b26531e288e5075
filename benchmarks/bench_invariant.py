"""Speed of the clocking-angle invariants against a bare ``np.arctan2``.

Target (issue, item 3): :func:`catalog2invariant` and :func:`bearing2invariant`
within 1.5x of the time of a bare ``np.arctan2`` over the same arrays, i.e.
``np.arctan2(v[:, 0], v[:, 1])`` on the ``(N, 3)`` input, for large N.

Method: every repeat times all variants back to back on the same arrays, in
a rotating order, and the reported figure is the median over repeats of the
per-repeat ratio to the bare ``arctan2`` of that repeat; on a shared, noisy
machine this is far steadier than comparing two separately measured times.
The second baseline, ``arctan2`` on contiguous copies of the columns made
beforehand, is the speed of the vectorised ``atan2`` kernel alone.

Run: ``python benchmarks/bench_invariant.py [--sizes 3 4 5 6 7] [--seconds 1.0]``.
"""

import argparse
import time

import numpy as np
from _common import machine

from viewinv.numeric import Line, bearing2invariant, catalog2invariant

LINE = Line(origin=(10.0, -3.0, 2.0), direction=(0.3, -0.5, 0.8))


def _variants(points: np.ndarray, bearings: np.ndarray) -> dict:
    x, y = np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1])
    return {
        "bare np.arctan2(v[:, 0], v[:, 1])": lambda: np.arctan2(points[:, 0], points[:, 1]),
        "np.arctan2 on contiguous copies": lambda: np.arctan2(x, y),
        "catalog2invariant, z axis": lambda: catalog2invariant(points),
        "bearing2invariant, z axis": lambda: bearing2invariant(bearings),
        "bearing2invariant, z axis, unsigned": lambda: bearing2invariant(bearings, signed=False),
        "catalog2invariant, general line": lambda: catalog2invariant(points, LINE),
        "bearing2invariant, general line": lambda: bearing2invariant(bearings, LINE),
    }


def _time(f, number: int) -> float:
    t0 = time.perf_counter()
    for _ in range(number):
        f()
    return (time.perf_counter() - t0) / number


def measure(n: int, seconds: float, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
    """Median time per call and median ratio to the bare arctan2, for each variant."""
    points = rng.normal(scale=100.0, size=(n, 3))
    bearings = rng.normal(size=(n, 3))
    variants = _variants(points, bearings)
    names = list(variants)
    base = names[0]
    once = _time(variants[base], 1)
    number = max(1, int(0.01 / max(once, 1e-9)))  # about 10 ms per timing
    repeats = int(min(61, max(5, seconds / (len(names) * number * once))))
    times = {k: [] for k in names}
    for r in range(repeats):
        order = names[r % len(names) :] + names[: r % len(names)]
        for k in order:
            times[k].append(_time(variants[k], number))
    ref = np.array(times[base])
    return {
        k: (float(np.median(times[k])), float(np.median(np.array(times[k]) / ref))) for k in names
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[3, 4, 5, 6, 7], help="log10 of N")
    parser.add_argument("--seconds", type=float, default=2.0, help="rough time budget per size")
    args = parser.parse_args()
    rng = np.random.default_rng(20220101)
    results = {e: measure(10**e, args.seconds, rng) for e in args.sizes}
    names = list(next(iter(results.values())))
    print(f"Machine: {machine()}\n")
    print("Median over interleaved repeats of time / time of bare np.arctan2 (lower is better);")
    print("ns per element of the bare np.arctan2 in the last row.\n")
    print("| variant | " + " | ".join(f"N = 1e{e}" for e in args.sizes) + " |")
    print("|---|" + "---:|" * len(args.sizes))
    for k in names:
        print(f"| {k} | " + " | ".join(f"{results[e][k][1]:.2f}" for e in args.sizes) + " |")
    base = names[0]
    print(
        "| (bare np.arctan2, ns/element) | "
        + " | ".join(f"{results[e][base][0] / 10**e * 1e9:.2f}" for e in args.sizes)
        + " |"
    )


if __name__ == "__main__":
    main()
