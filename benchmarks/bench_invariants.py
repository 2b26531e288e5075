"""Speed of ``viewinv invariants``: every preset at d = 1..6 and the example files at d = 1..5.

Run:  python benchmarks/bench_invariants.py [--max-d 6]

Each row is a fresh Python process (``viewinv invariants ... --json``), so no
cache carries over (the engine caches models and search proposals within a
process).  Reported per row: the command's own seconds, the search's share
of them (the rest is the Lie-closure count and the Jacobian certificate),
whole-process wall time, the count and whether it is certified.
"""

import argparse
from pathlib import Path

from _common import machine, viewinv_json

from viewinv.symbolic.presets import PRESETS

ROOT = Path(__file__).resolve().parent.parent


def run(target: str, d: int) -> dict:
    data, wall = viewinv_json("invariants", target, "--points", str(d), cwd=ROOT)
    data["wall"] = wall
    return data


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-d", type=int, default=6)
    args = parser.parse_args()
    rows = [(p, d) for p in PRESETS for d in range(1, args.max_d + 1)]
    rows += [
        (f"examples/{f.name}", d)
        for f in sorted((ROOT / "examples").glob("*.toml"))
        for d in range(1, min(5, args.max_d) + 1)
    ]
    print(f"machine: {machine()}")
    print("| scenario | d | count | certified | invariants | seconds | search share | wall s |")
    print("|---|---:|---:|---|---:|---:|---:|---:|")
    worst = 0.0
    for target, d in rows:
        data = run(target, d)
        search = data["search"]["seconds"] if data["search"] else 0.0
        share = search / data["seconds"] if data["seconds"] else 0.0
        worst = max(worst, data["seconds"])
        print(
            f"| {target} | {d} | {data['count']} | {data['certified']} | "
            f"{len(data['invariants'])} | {data['seconds']:.2f} | {share:.0%} | {data['wall']:.2f} |"
        )
    print(f"slowest row: {worst:.2f} s (target: 10 s each)")


if __name__ == "__main__":
    main()
