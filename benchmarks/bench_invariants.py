"""Speed of ``viewinv invariants``: every preset at d = 1..6 and the example files at d = 1..5.

Run:  python benchmarks/bench_invariants.py [--max-d 6] [--only TEXT]

Each row is a fresh Python process (``viewinv invariants ... --json``), so no
cache carries over (the engine caches models and search proposals within a
process).  Reported per row: the command's own seconds, the search's share
of them (the rest is the Lie-closure count and the Jacobian certificate),
whole-process wall time and CPU time (which a loaded machine inflates
less), the count and whether it is certified, and for ``viewinv invariants``
whether the set generates the field of invariants (``generates``: true, false
or null; for the transcendence basis alone ``basis``, false when a witness
shows what it misses), with the certificate's method and the generation
step's seconds.  A summary per scenario follows (the table the README shows).  The
projective examples (issue 16: no candidates in the files) run at d = 1..6,
with ``viewinv count`` as well as ``viewinv invariants`` (both search), the crater pairs
among them;
``--only TEXT`` keeps the rows whose scenario contains TEXT.
"""

import argparse
import os
import resource
from pathlib import Path

from _common import machine, viewinv_json

from viewinv.symbolic.presets import PRESETS

ROOT = Path(__file__).resolve().parent.parent


#: Examples without candidates, found by the search (issue 16), benchmarked at d = 1..6.
PROJECTIVE = (
    "colinear-affine.toml",
    "colinear-projective.toml",
    "coplanar-homography.toml",
    "uncalibrated-camera.toml",
    "crater-pairs.toml",
)


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(command: str, target: str, d: int) -> dict:
    """One command in a fresh process: its JSON, wall seconds and CPU seconds (user + system).

    ``command`` ``"count --no-search"`` runs the count alone.
    """
    before = _children_cpu()
    words = command.split()
    data, wall = viewinv_json(words[0], target, "--points", str(d), *words[1:], cwd=ROOT)
    data["wall"], data["cpu"] = wall, _children_cpu() - before
    return data


def _summary(command: str, data: dict) -> tuple[int, int]:
    """The count and the number of invariants found, from either command's JSON."""
    if command == "invariants":
        return data["count"], len(data["invariants"])
    found = data["search"]["found"] if data["search"] else []
    return data["upper_bound"], len(found)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-d", type=int, default=6)
    parser.add_argument("--only", default="", help="keep the rows whose scenario contains this")
    args = parser.parse_args()
    rows = [("invariants", p, d) for p in PRESETS for d in range(1, args.max_d + 1)]
    for f in sorted((ROOT / "examples").glob("*.toml")):
        projective = f.name in PROJECTIVE
        top = args.max_d if projective else min(5, args.max_d)
        for d in range(1, top + 1):
            for command in ("invariants", "count") if projective else ("invariants",):
                rows.append((command, f"examples/{f.name}", d))
    rows = [r for r in rows if args.only in r[1]]
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f} at the start")
    print(
        "| command | scenario | d | count | certified | invariants | generates | basis | method "
        "| generation s | seconds | search share | wall s | cpu s |"
    )
    print("|---|---|---:|---:|---|---:|---|---|---|---:|---:|---:|---:|---:|")
    worst = worst_cpu = 0.0
    summary: dict[tuple[str, str], list] = {}
    for command, target, d in rows:
        data = run(command, target, d)
        search = data["search"]["seconds"] if data["search"] else 0.0
        share = search / data["seconds"] if data["seconds"] else 0.0
        worst, worst_cpu = max(worst, data["wall"]), max(worst_cpu, data["cpu"])
        count, found = _summary(command, data)
        g = data.get("generation") or {}
        print(
            f"| {command} | {target} | {d} | {count} | {data['certified']} | {found} | "
            f"{_answer(g, 'answer')} | {_answer(g, 'basis_generates')} | {g.get('method', '-')} | "
            f"{_seconds(g)} | {data['seconds']:.2f} | {share:.0%} | {data['wall']:.2f} | "
            f"{data['cpu']:.2f} |",
            flush=True,
        )
        summary.setdefault((command, target), []).append((d, count, data, share))
    print(f"slowest row: {worst:.2f} s wall, {worst_cpu:.2f} s CPU (target: 30 s each)")
    print(f"load average {os.getloadavg()[0]:.1f} at the end")
    print()
    print(
        "| command | scenario | d | counts | all certified | generates (per d) "
        "| basis generates (per d) | slowest s | search share there | slowest wall s |"
    )
    print("|---|---|---|---|:---:|---|---|---:|---:|---:|")
    for (command, target), items in summary.items():
        slow = max(items, key=lambda t: t[2]["seconds"])
        gens = [t[2].get("generation") or {} for t in items]
        print(
            f"| {command} | {target} | {items[0][0]}..{items[-1][0]} | "
            f"{', '.join(str(t[1]) for t in items)} | {all(t[2]['certified'] for t in items)} | "
            f"{', '.join(_answer(g, 'answer') for g in gens)} | "
            f"{', '.join(_answer(g, 'basis_generates') for g in gens)} | "
            f"{slow[2]['seconds']:.2f} | {slow[3]:.0%} | {max(t[2]['wall'] for t in items):.2f} |"
        )


def _answer(generation: dict, key: str) -> str:
    """true, false or null from a generation record; '-' where the command gives none."""
    if key not in generation:
        return "-"
    return {True: "true", False: "false", None: "null"}[generation[key]]


def _seconds(generation: dict) -> str:
    return f"{generation['seconds']:.2f}" if "seconds" in generation else "-"


if __name__ == "__main__":
    main()
