"""Speed of ``viewinv count``: seconds against d, and against the naive symbolic rank.

Run:  python benchmarks/bench_count.py [--naive-limit 60]

Every measurement runs in a fresh Python process, so no cache (sympy's, or
the engine's model cache) carries over between rows.  Reported:

* ``viewinv count line --points d`` for d = 1, 10, 100, 1000: the engine's
  own ``seconds`` (scenario to certificate) and the whole command's wall time
  (interpreter start and imports included);
* ``viewinv count fixed-camera-unknown-attitude --points 10``;
* the naive approach, side by side: build the same closure matrix with
  symbolic entries and call ``sympy.Matrix.rank`` on it, for d = 1, 2, ...
  until one run exceeds the limit; the ratio is taken at the largest d the
  naive rank finishes.
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import time

import numpy
import sympy

NAIVE = r"""
import sys, time, json
import sympy
from viewinv.symbolic import count_invariants, get_preset
from viewinv.symbolic.count import instance_derivations
d = int(sys.argv[1])
result = count_invariants(get_preset("line"), d, second_method=False)
variables, ders = instance_derivations(result)
M = sympy.Matrix([[coeffs.get(v, 0) for _, coeffs in ders] for v in variables])
start = time.perf_counter()
rank = M.rank()
print(json.dumps({"rank": int(rank), "seconds": time.perf_counter() - start}))
"""


def _count(preset: str, d: int) -> tuple[float, float, dict]:
    start = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", "viewinv", "count", preset, "--points", str(d), "--json"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    wall = time.perf_counter() - start
    data = json.loads(out)
    return data["seconds"], wall, data


def _naive(d: int, limit: float) -> dict | None:
    try:
        out = subprocess.run(
            [sys.executable, "-c", NAIVE, str(d)],
            check=True,
            capture_output=True,
            text=True,
            timeout=limit + 30,  # building the matrix is not timed; the rank is
        ).stdout
    except subprocess.TimeoutExpired:
        return None
    data = json.loads(out)
    return data if data["seconds"] <= limit else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--naive-limit", type=float, default=60.0, help="seconds (default 60)")
    args = parser.parse_args()

    print(
        f"machine: {platform.platform()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"sympy {sympy.__version__}, numpy {numpy.__version__}"
    )
    print("command: python benchmarks/bench_count.py\n")

    print("| scenario | d | count | certified | engine s | command wall s |")
    print("|---|---:|---:|:---:|---:|---:|")
    engine_at = {}
    for d in (1, 10, 100, 1000):
        secs, wall, data = _count("line", d)
        engine_at[d] = secs
        print(f"| line | {d} | {data['count']} | {data['certified']} | {secs:.3f} | {wall:.2f} |")
    secs, wall, data = _count("fixed-camera-unknown-attitude", 10)
    print(
        f"| fixed-camera-unknown-attitude | 10 | {data['count']} | {data['certified']} | {secs:.3f} | {wall:.2f} |"
    )

    print(
        f"\nnaive: sympy Matrix.rank on the symbolic line closure matrix (limit {args.naive_limit:.0f} s)\n"
    )
    print("| d | matrix | naive rank s | rank | engine s (same d) | ratio |")
    print("|---:|---|---:|---:|---:|---:|")

    def row(d: int) -> bool:
        naive = _naive(d, args.naive_limit)
        if naive is None:
            print(f"| {d} | {3 * d + 1} rows | > {args.naive_limit:.0f} | - | | |")
            return False
        secs, _, _ = _count("line", d)
        print(
            f"| {d} | {3 * d + 1} rows | {naive['seconds']:.3f} | {naive['rank']} | {secs:.3f} | "
            f"{naive['seconds'] / secs:.2g}x |"
        )
        return True

    ok, d = 0, 1
    while row(d):
        ok, d = d, d + 1 if d < 4 else d * 2
    # Narrow down the largest d the naive rank finishes within the limit (two bisection steps).
    bad = d
    for _ in range(2):
        mid = (ok + bad) // 2
        if mid in (ok, bad):
            break
        if row(mid):
            ok = mid
        else:
            bad = mid
    print(f"\nlargest d the naive rank finished within {args.naive_limit:.0f} s: {ok}")


if __name__ == "__main__":
    main()
