"""The further relative invariants of ``viewinv invariants --further-seconds``: crater pairs.

Run:  python benchmarks/bench_further.py [--points 3 4] [--seconds 60]

Each row is a fresh process (``viewinv invariants examples/crater-pairs.toml --points D
--further-seconds S --json``): its wall and CPU seconds, the generation answer for the set and
for the basis, the certificate's method, the number of copies in the set, the invariants added to the
basis, and for each fibre witness its moved point,
the rank of the set's differential on the pairs against the certified count, and whether it is
complete; the reason's tail says what the further step did when it added nothing.  The further
invariant's proof is infinitesimal (symbolic/infinitesimal.py); composing its 180-term
polynomial of degree 6 with the homography, as a substitution proof does, took about 400 s.
"""

import argparse
import resource
from pathlib import Path

from _common import machine, viewinv_json

ROOT = Path(__file__).resolve().parent.parent
TARGET = "examples/crater-pairs.toml"


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def row(d: int, seconds: float) -> str:
    before = _children_cpu()
    data, wall = viewinv_json(
        "invariants", TARGET, "--points", str(d), "--further-seconds", f"{seconds:g}", cwd=ROOT
    )
    cpu = _children_cpu() - before
    gen = data["generation"]
    added = [c["invariant"] for c in data["copies"] if not c.get("basis")]
    fibres = [
        f"{w['invariant']}: point {w['fibre']['moved_point']}, rank "
        f"{w['fibre']['tangent_rank']}/{w['fibre']['transcendence_bound']}"
        for w in gen["witnesses"]
        if "fibre" in w
    ]
    reason = gen["reason"]
    tail = "added with a complete fibre witness" if fibres else ""
    for marker in ("further proven invariant(s)", "further relative invariants: "):
        if marker in reason:
            tail = reason[reason.rfind(marker) :]
            # The further step's notes close the reason's last parenthesis.
            tail = tail[:-1] if tail.count(")") > tail.count("(") else tail
            break
    return (
        f"| {d} | {wall:.1f} | {cpu:.1f} | {gen['answer']} | {gen['method']} | "
        f"{gen['basis_generates']} | {len(data['copies'])} | "
        f"{', '.join(dict.fromkeys(added)) or '-'} | {'; '.join(fibres) or '-'} | {tail or '-'} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, nargs="+", default=[3, 4])
    parser.add_argument("--seconds", type=float, default=60.0)
    args = parser.parse_args()
    print(machine())
    print(f"command: viewinv invariants {TARGET} --points D --further-seconds {args.seconds:g}")
    print()
    print(
        "| d | wall s | cpu s | generates | method | basis | copies | added | fibre witnesses "
        "| further step |"
    )
    print("|---|---:|---:|---|---|---|---:|---|---|---|")
    for d in args.points:
        print(row(d, args.seconds), flush=True)


if __name__ == "__main__":
    main()
