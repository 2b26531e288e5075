"""Speed of ``viewinv invariants``: every preset at d = 1..6 and the example files at d = 1..5.

Run:  python benchmarks/bench_invariants.py [--max-d 6]

Each row is a fresh Python process (``viewinv invariants ... --json``), so no
cache carries over (the engine caches models and search proposals within a
process).  Reported per row: the command's own seconds, the search's share
of them (the rest is the Lie-closure count and the Jacobian certificate),
whole-process wall time, the count and whether it is certified, and whether
the set generates the field of invariants (``generates``: true, false or null;
for the transcendence basis alone ``basis``, false when a witness shows what it
misses), with the certificate's method and the generation step's seconds.  A
summary per scenario follows (the table the README shows).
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
    print(
        "| scenario | d | count | certified | invariants | generates | basis | method | "
        "generation s | seconds | search share | wall s |"
    )
    print("|---|---:|---:|---|---:|---|---|---|---:|---:|---:|---:|")
    worst = 0.0
    summary: dict[str, list] = {}
    for target, d in rows:
        data = run(target, d)
        search = data["search"]["seconds"] if data["search"] else 0.0
        share = search / data["seconds"] if data["seconds"] else 0.0
        worst = max(worst, data["seconds"])
        g = data["generation"]
        print(
            f"| {target} | {d} | {data['count']} | {data['certified']} | "
            f"{len(data['invariants'])} | {_answer(g['answer'])} | {_answer(g['basis_generates'])} "
            f"| {g['method']} | {g['seconds']:.2f} | {data['seconds']:.2f} | {share:.0%} | "
            f"{data['wall']:.2f} |"
        )
        summary.setdefault(target, []).append((d, data, share))
    print(f"slowest row: {worst:.2f} s (target: 30 s each)")
    print()
    print(
        "| scenario | d | counts | all certified | generates (per d) | basis generates (per d) | "
        "slowest s | search share there | slowest wall s |"
    )
    print("|---|---|---|:---:|---|---|---:|---:|---:|")
    for target, items in summary.items():
        ds = [d for d, _, _ in items]
        slow = max(items, key=lambda t: t[1]["seconds"])
        print(
            f"| {target} | {ds[0]}..{ds[-1]} | {', '.join(str(t[1]['count']) for t in items)} | "
            f"{all(t[1]['certified'] for t in items)} | "
            f"{', '.join(_answer(t[1]['generation']['answer']) for t in items)} | "
            f"{', '.join(_answer(t[1]['generation']['basis_generates']) for t in items)} | "
            f"{slow[1]['seconds']:.2f} | {slow[2]:.0%} | {max(t[1]['wall'] for t in items):.2f} |"
        )


def _answer(value) -> str:
    return {True: "true", False: "false", None: "null"}[value]


if __name__ == "__main__":
    main()
