"""``viewinv count SCENARIO [--points D] [--json]``: the number of view invariants, certified."""

import json
import sys
from pathlib import Path

from viewinv.errors import ScenarioError
from viewinv.symbolic.count import count_invariants
from viewinv.symbolic.presets import PRESETS, get_preset
from viewinv.symbolic.scenario import load_scenario

HELP = "count the view invariants of a preset or a scenario file, with certified bounds"


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise ScenarioError(f"--points must be a positive integer, got {text!r}") from None
    if value < 1:
        raise ScenarioError(f"--points must be a positive integer, got {text!r}")
    return value


def add_arguments(parser) -> None:
    parser.add_argument(
        "scenario", nargs="?", help="a preset name (see --list) or a path to a .toml file"
    )
    parser.add_argument(
        "--points", "-d", metavar="D", help="number of points (default: the scenario's)"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--list", action="store_true", help="list the presets and exit")
    parser.add_argument(
        "--seed", type=int, default=0, help="seed of the evaluation points (default 0)"
    )
    parser.add_argument(
        "--certificate",
        action="store_true",
        help="with --json: include the evaluation point's values",
    )


def resolve(name: str):
    """A preset by name, or a scenario file by path."""
    if name in PRESETS:
        return get_preset(name)
    path = Path(name)
    if path.suffix.lower() == ".toml" or path.exists():
        return load_scenario(path)
    raise ScenarioError(f"{name!r} is neither a preset ({', '.join(PRESETS)}) nor a .toml file")


def _print_list() -> None:
    width = max(map(len, PRESETS))
    for name, preset in PRESETS.items():
        print(f"{name:<{width}}  {preset.formula:<15}  {get_preset(name).description}")


def run(args) -> int:
    if args.list:
        _print_list()
        return 0
    if not args.scenario:
        raise ScenarioError(
            "name a preset or a scenario file (viewinv count --list shows the presets)"
        )
    scenario = resolve(args.scenario)
    points = None if args.points is None else _positive_int(args.points)
    result = count_invariants(scenario, points, seed=args.seed)
    if args.json:
        json.dump(result.to_json(include_point=args.certificate), sys.stdout, indent=2)
        print()
        return 0
    c = result.closure
    lower = (
        "none (no candidate invariants)" if result.lower_bound is None else str(result.lower_bound)
    )
    lines = [
        f"scenario      {result.scenario}  ({scenario.source})",
        f"points        {result.points}   (variables N = {result.n_variables})",
        f"invariants    {result.count}   {'certified' if result.certified else 'NOT certified'}",
        f"upper bound   {result.upper_bound}   = N - rank {c.rank} of the Lie closure "
        f"(first-order rank {c.first_order_rank}; brackets used: {', '.join(c.brackets_needed) or 'none'})",
        f"lower bound   {lower}",
    ]
    if result.jacobian is not None:
        where = (
            f"at {result.jacobian.samples} sampled values of the unknowns"
            if scenario.unknowns
            else "of the views (no unknowns to sample)"
        )
        lines.append(
            f"cross-check   {result.jacobian.value}   (first-order: Jacobian kernels {where}; "
            "may be weaker than the closure)"
        )
    if result.determinant is not None:
        det = result.determinant
        text = (
            "identically 0: the views' derivations are dependent at every point"
            if det == 0
            else f"{det}; they span the point's directions except where it vanishes"
        )
        lines.append(f"determinant   of D, D', ... per point (Eq. 21) = {text}")
    for note in result.redundancy:
        lines.append(f"redundancy    {note.text()}")
    if result.lower is not None and result.lower.rejected:
        lines.append(
            f"rejected      {', '.join(result.lower.rejected)} (not invariant in some view, or constant)"
        )
    used = set().union(*(m.free_symbols for v in scenario.views for m in v.measurements))
    unused = [str(u) for u in scenario.unknowns if u not in used]
    if unused:
        lines.append(f"note          unknown(s) {', '.join(unused)} appear in no measurement")
    prime = "2**61 - 1" if c.point.prime == 2**61 - 1 else str(c.point.prime)
    lines += [
        f"method        {result.method}: exact ranks mod p = {prime} at the point drawn from seed "
        f"{c.point.seed}",
        f"certificate   {result.summary()}",
        f"seconds       {result.seconds:.3f}",
    ]
    print("\n".join(lines))
    return 0
