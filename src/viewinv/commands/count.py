"""``viewinv count SCENARIO [--points D] [--json]``: the number of view invariants, certified."""

import json
import sys
from pathlib import Path

from viewinv.errors import ScenarioError
from viewinv.symbolic.count import JET_METHOD, count_invariants
from viewinv.symbolic.presets import PRESETS, get_preset
from viewinv.symbolic.primes import prime_text
from viewinv.symbolic.scenario import load_scenario
from viewinv.symbolic.search import DEFAULT_MAX_UNKNOWNS, DEFAULT_SEARCH_SECONDS, WEDGE_DEGREE

from ._args import integer, positive_float, positive_int
from ._terminal import DelayedProgress

HELP = "count the view invariants of a preset or a scenario file, with certified bounds"


def add_arguments(parser) -> None:
    parser.add_argument(
        "scenario", nargs="?", help="a preset name (see --list) or a path to a .toml file"
    )
    add_points_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--list", action="store_true", help="list the presets and exit")
    add_seed_argument(parser, "seed of the evaluation points (default 0)")
    add_search_arguments(parser)
    parser.add_argument(
        "--no-search",
        action="store_true",
        help="do not search for invariants when the candidates do not reach the upper bound",
    )
    parser.add_argument(
        "--certificate",
        action="store_true",
        help="also print the evaluation point's values (in the JSON: closure.point)",
    )


def add_points_argument(parser) -> None:
    """``--points D`` (shared with ``viewinv invariants``); absent, the scenario's own."""
    parser.add_argument(
        "--points",
        "-d",
        metavar="D",
        type=positive_int,
        help="number of points (default: the scenario's)",
    )


def add_seed_argument(parser, help_text: str) -> None:
    """``--seed N`` (shared with ``viewinv invariants``): any integer, negative ones too."""
    parser.add_argument("--seed", metavar="N", type=integer, default=0, help=help_text)


def add_search_arguments(parser) -> None:
    """The options bounding the invariant search (shared with ``viewinv invariants``)."""
    parser.add_argument(
        "--max-points-per-invariant",
        metavar="K",
        type=positive_int,
        default=None,
        help="search: most points one invariant involves (default: every point)",
    )
    parser.add_argument(
        "--max-degree",
        metavar="N",
        type=positive_int,
        default=None,
        help="search: largest degree of the measured numerator and denominator (default: "
        f"{WEDGE_DEGREE} for the wedge ansatz, no fixed bound for the normalization)",
    )
    parser.add_argument(
        "--max-unknowns",
        metavar="U",
        type=positive_int,
        default=DEFAULT_MAX_UNKNOWNS,
        help="search: largest number of unknown coefficients of one linear system "
        f"(default {DEFAULT_MAX_UNKNOWNS})",
    )
    parser.add_argument(
        "--search-seconds",
        metavar="S",
        type=positive_float,
        default=DEFAULT_SEARCH_SECONDS,
        help="search: time budget in CPU seconds, checked between steps "
        f"(default {DEFAULT_SEARCH_SECONDS:g})",
    )


def search_options(args) -> dict:
    """The search bounds of :func:`add_search_arguments` as keyword arguments of the engine."""
    return {
        "max_points": args.max_points_per_invariant,
        "max_degree": args.max_degree,
        "max_unknowns": args.max_unknowns,
        "search_seconds": args.search_seconds,
    }


def search_limit_text(search, upper: int) -> str:
    """How far an unfinished search went, which limit stopped it and which flag to raise."""
    return f"reached {search.value} of {upper}; {search.reach_text()}" + (
        f"; stopped by {search.limit}" if search.limit else ""
    )


def lower_text(result) -> str:
    """The lower-bound line: its value and where each invariant came from."""
    if result.lower_bound is None:
        searched = result.search is not None
        return "none (no candidate invariants" + (
            ", none found by the search)" if searched else ")"
        )
    parts = ", ".join(
        f"{n} x {name} ({origin})" for name, n, origin in result.lower.copies_per_candidate()
    )
    return f"{result.lower_bound}" + (f"   = copies of {parts}" if parts else "")


def resolve(name: str, progress=None):
    """A preset by name, or a scenario file by path."""
    if name in PRESETS:
        return get_preset(name)
    path = Path(name)
    if path.suffix.lower() == ".toml" or path.exists():
        return load_scenario(path, progress=progress)
    raise ScenarioError(f"{name!r} is neither a preset ({', '.join(PRESETS)}) nor a .toml file")


def _print_list() -> None:
    width = max(map(len, PRESETS))
    for name, preset in PRESETS.items():
        print(f"{name:<{width}}  {preset.formula:<15}  {get_preset(name).description}")


def _point_lines(result) -> list[str]:
    """The evaluation point of the certificate, one line per catalog point (``--certificate``)."""
    point, model = result.closure.point, result.model
    names = ", ".join(c.name for c in model.coordinates)
    unknowns = (
        ", ".join(f"{u} = {v}" for u, v in zip(model.unknowns, point.unknowns, strict=True))
        or "none"
    )
    lines = [f"point         values mod p, drawn from seed {point.seed}; unknowns: {unknowns}"]
    lines += [
        f"  point {i:<5} ({names}) = ({', '.join(map(str, values))})"
        for i, values in enumerate(point.coordinates, 1)
    ]
    return lines


def shared_lines(scenario) -> list[str]:
    """One line per group of views that share unknowns (measured together as one view)."""
    lines = []
    if not scenario.shared:
        return lines
    for view, group in zip(scenario.views, scenario.groups, strict=True):
        names = [u for u in scenario.shared if any(s.name == u for s in view.unknowns)]
        if len(group) > 1:
            lines.append(
                f"shared        {', '.join(names)}: views {', '.join(map(str, group))} of the "
                "file are measured together (one view of the count)"
            )
    return lines


def method_text(result) -> str:
    """The ``method`` line: which closure ran and why, the prime and why, the point's seed."""
    c = result.closure
    how = result.method + (f" ({result.method_note})" if result.method_note else "")
    if result.method == JET_METHOD:
        how += f": templates as Taylor series at the point, truncated at degree {c.order};"
    else:
        how += ":"
    why = f" ({result.prime_note})" if result.prime_note else ""
    return (
        f"{how} exact ranks mod p = {prime_text(c.point.prime)}{why} at the point drawn from "
        f"seed {c.point.seed}"
    )


def run(args) -> int:
    if args.list:
        _print_list()
        return 0
    if not args.scenario:
        raise ScenarioError(
            "name a preset or a scenario file (viewinv count --list shows the presets)"
        )
    progress = DelayedProgress("count", enabled=None if not args.json else False)
    try:
        scenario = resolve(args.scenario, progress=progress)
        result = count_invariants(
            scenario,
            args.points,
            seed=args.seed,
            search=not args.no_search,
            progress=progress,
            **search_options(args),
        )
    finally:
        progress.close()
    if args.json:
        json.dump(result.to_json(include_point=args.certificate), sys.stdout, indent=2)
        print()
        return 0
    c = result.closure
    lines = [
        f"scenario      {result.scenario}  ({scenario.source})",
        f"points        {result.points}   (variables N = {result.n_variables})",
        *shared_lines(scenario),
        f"invariants    {result.count}   {'certified' if result.certified else 'NOT certified'}",
        f"upper bound   {result.upper_bound}   = N - rank {c.rank} of the Lie closure "
        f"(first-order rank {c.first_order_rank}; brackets used: {', '.join(c.brackets_needed) or 'none'})",
        f"lower bound   {lower_text(result)}",
    ]
    if result.search is not None:
        for cand in result.search.invariants:
            catalog, measured = cand.text()
            lines.append(
                f"found         {cand.name} = {catalog}   (measured: {'; '.join(measured)})"
            )
        if not result.search.reached:
            lines.append(f"search        {search_limit_text(result.search, result.upper_bound)}")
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
    lines += [
        f"method        {method_text(result)}",
        f"certificate   {result.summary()}",
    ]
    if args.certificate:
        lines += _point_lines(result)
    lines.append(f"seconds       {result.seconds:.3f}")
    print("\n".join(lines))
    return 0
