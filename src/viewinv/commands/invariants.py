"""``viewinv invariants SCENARIO [--points D] [--json]``: the view invariants themselves, proven."""

import json
import sys

from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.primes import prime_text

from ._terminal import DelayedProgress
from .count import (
    add_points_argument,
    add_search_arguments,
    add_seed_argument,
    resolve,
    search_options,
)

HELP = "find the view invariants of a preset or a scenario file: catalog and measured forms, proven"


def add_arguments(parser) -> None:
    parser.add_argument("scenario", help="a preset name (viewinv count --list) or a .toml file")
    add_points_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_seed_argument(parser, "seed of the samples and evaluation points (default 0)")
    add_search_arguments(parser)


def _table(rows: list[dict]) -> list[str]:
    headers = ("name", "points", "degree", "catalog", "measured")
    cells = [
        (
            r["name"],
            ",".join(map(str, r["points"])),
            str(r["degree"]),
            r["catalog"],
            " | ".join(r["measured"]),
        )
        for r in rows
    ]
    widths = [max(len(h), *(len(c[k]) for c in cells)) for k, h in enumerate(headers)]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    return [fmt.format(*headers).rstrip()] + [fmt.format(*c).rstrip() for c in cells]


def run(args) -> int:
    progress = DelayedProgress("invariants", enabled=False if args.json else None)
    try:
        scenario = resolve(args.scenario, progress=progress)
        found = find_invariants(
            scenario, args.points, seed=args.seed, progress=progress, **search_options(args)
        )
    finally:
        progress.close()
    if args.json:
        json.dump(found.to_json(), sys.stdout, indent=2)
        print()
        return 0
    c = found.count
    status = "certified" if found.certified else "NOT certified"
    lines = [
        f"scenario      {found.scenario}  ({scenario.source})",
        f"points        {found.points}",
        f"count         {c.upper_bound}   {status}: upper bound N - rank = {c.n_variables} - "
        f"{c.closure.rank} (Lie closure), {len(found.invariants)} invariant(s) below, "
        f"{0 if c.lower is None else c.lower.value} independent copies",
    ]
    if found.invariants:
        lines.append("")
        lines += _table(found.rows())
        lines.append("")
        per: dict[str, list[str]] = {}
        for k in c.lower.copies:
            per.setdefault(k.candidate, []).append("(" + ",".join(map(str, k.points)) + ")")
        for name, tuples in per.items():
            lines.append(f"copies        {name} on {' '.join(tuples)}")
    elif c.upper_bound == 0:
        lines.append("invariants    none: the upper bound is 0")
    if scenario.candidates:
        lines.append(
            f"note          the file's {len(scenario.candidates)} [[invariant]] candidate(s) are "
            "not used here (the search starts from nothing); viewinv count uses them"
        )
    if c.search is not None and not c.search.reached:
        why = f" ({c.search.limit})" if c.search.limit else ""
        lines.append(
            f"limit         the search reached {c.search.value} of {c.upper_bound} within "
            f"--max-points-per-invariant {args.max_points_per_invariant} and --max-degree "
            f"{args.max_degree}{why}; the count stays an upper bound"
        )
    lines += [
        "proof         each invariant: measured form with the model substituted minus catalog form "
        "= 0 exactly, in every view; the set: Jacobian rank over the catalog coordinates at an "
        f"explicit point mod {prime_text(c.closure.point.prime)} = its number of copies",
        "generates     not decided (a transcendence basis of the invariant field when certified)",
        f"seconds       {found.seconds:.3f}",
    ]
    print("\n".join(lines))
    return 0
