"""``viewinv invariants SCENARIO [--points D] [--json]``: the view invariants themselves, proven."""

import json
import sys

from viewinv.symbolic.generation import FibreNeed
from viewinv.symbolic.invariants import DEFAULT_FURTHER_SECONDS, find_invariants
from viewinv.symbolic.membership import express, parse_catalog
from viewinv.symbolic.primes import prime_text

from ._args import non_negative_float
from ._terminal import DelayedProgress
from .count import (
    add_points_argument,
    add_search_arguments,
    add_seed_argument,
    resolve,
    search_limit_text,
    search_options,
)

HELP = "find the view invariants of a preset or a scenario file: catalog and measured forms, proven"


def add_arguments(parser) -> None:
    parser.add_argument("scenario", help="a preset name (viewinv count --list) or a .toml file")
    add_points_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_seed_argument(parser, "seed of the samples and evaluation points (default 0)")
    add_search_arguments(parser)
    parser.add_argument(
        "--further-seconds",
        metavar="S",
        type=non_negative_float,
        default=DEFAULT_FURTHER_SECONDS,
        help="generation, on models counted on jets, when the set found is not decided "
        "(elsewhere not used): time for further invariants on relative invariants the search "
        "did not need (CPU seconds for their search, wall seconds for their exact proofs; "
        f"default {DEFAULT_FURTHER_SECONDS:g}; 0: not looked for)",
    )
    parser.add_argument(
        "--express",
        metavar="EXPR",
        help="also decide whether EXPR (catalog coordinates with point suffixes, e.g. 'x_1/y_1') "
        "is a view invariant: its measured form and its expression in the set, proven",
    )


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


def _short(items: list[str], shown: int = 3) -> str:
    return ", ".join(items[:shown]) + (f", ... ({len(items)} in all)" if len(items) > shown else "")


def _points(catalog) -> str:
    """A catalog of exact coordinates as ``(x, y, ...), ...`` (fractions as ``p/q``)."""
    return ", ".join("(" + ", ".join(str(v) for v in p) + ")" for p in catalog)


def _signs(equivalence) -> str:
    text = "(" + ", ".join(("-" if s < 0 else "") + c for c, s in equivalence.signs) + ")"
    if equivalence.local:
        text += " and -" + ", -".join(equivalence.local)
    return text


def generation_lines(g) -> list[str]:
    """The ``generates`` lines: the answer, its certificate or its reason."""
    if g is None:
        return ["generates     not decided (not asked)"]
    lines = []
    for w in g.witnesses:
        where = ",".join(map(str, w.points))
        if isinstance(w, FibreNeed):
            f = w.fibre
            lines.append(
                f"not generated {w.invariant} on ({where}) is a proven invariant outside the field "
                f"of the set before it: two rational catalogs, differing at point {f.moved_point}, "
                "on which every copy of the set agrees and it does not (the set's differential "
                f"on the pairs has rank {f.tangent_rank}, the count: no denominator is left out)"
            )
            lines.append(
                f"  catalogs    {_points(f.catalog_a)} and {_points(f.catalog_b)}: the set "
                f"equal, {w.invariant} = {f.value_a} and {f.value_b}"
            )
            continue
        if not hasattr(w, "square"):
            lines.append(
                f"not generated {w.invariant} on ({where}) is a proven invariant outside the field "
                f"of the set before it: changing the sign of {', '.join(w.signs)} on the "
                "cross-section keeps every invariant of the set and changes it"
            )
            lines.append(
                f"  catalogs    {list(map(list, w.catalog_a))} and {list(map(list, w.catalog_b))}: "
                f"the set equal, {w.invariant} = {w.value_a} and {w.value_b}"
            )
            continue
        what, factors = (
            ("square", "odd factors")
            if w.power == 2
            else ("cube", "factors of exponent prime to 3")
        )
        lines.append(
            f"not generated {w.invariant} on ({where}) is a proven invariant outside the field of "
            f"the set before it: its {what} {w.square} is not a {what} there ({factors}: "
            f"{_short(list(w.square_class))})"
        )
        if w.catalog_a is not None:
            lines.append(
                f"  catalogs    {list(map(list, w.catalog_a))} and {list(map(list, w.catalog_b))}: "
                f"the set equal, {w.invariant} = {w.value_a} and {w.value_b}"
            )
    if g.generates is True and g.method == "trivial":
        lines.append("generates     yes, trivially: no invariants, the field is Q")
    elif g.generates is True and g.method == "cross-section":
        sec = g.section
        fixed = ", ".join(f"{c} = {v}" for c, v in sec.fixed)
        lines.append(
            f"generates     yes, on the cross-section {fixed}: "
            + _short(
                [
                    f"{r.coordinate}{'**2' if r.power == 2 else ''} = {r.value}"
                    for r in sec.relations
                ],
                1,
            )
            + f" (checked by exact substitution), so Q(z) has degree <= {sec.degree_bound} over "
            f"the set's field; {len(sec.equivalences)} sign changes of the coordinates "
            f"({_short([_signs(e) for e in sec.equivalences], 4)}), "
            "each with a map of the unknowns keeping every measurement (exact), fix every "
            "invariant there, so the set generates"
        )
    elif g.generates is True and g.method == "tower":
        tw = g.tower
        fixed = ", ".join(f"{c} = {v}" for c, v in tw.fixed)
        lines.append(
            f"generates     yes, on the cross-section {fixed}: a tower of relations over the "
            "set's field, "
            + _short([f"{r.coordinate} of degree {r.degree}" for r in tw.relations], 8)
            + f", with {len(tw.auxiliaries)} Laurent monomials of the set as coefficients "
            f"(checked by exact substitution), so Q(z) has degree <= {tw.degree_bound} over the "
            f"set's field; {len(tw.equivalences)} distinct chains of the view with constant "
            "unknowns map the section onto itself (exact) and fix every invariant there, so the "
            "set generates"
        )
    elif g.generates is True and g.method == "quadratic coordinate":
        lines.append(f"generates     yes: {g.reason}")
    elif g.generates is True:
        solved = [f"{c} = {e}" for c, e in g.rewriting.solved]
        kept = [str(k) for k in g.rewriting.kept]
        lines.append(
            "generates     yes: rational coordinates "
            + _short(solved)
            + " (kept: "
            + _short(kept)
            + "), exact (Cramer's rule on equations the catalog satisfies, its determinant "
            "non-zero at a rational catalog), so Q(p) is purely transcendental "
            "over the set's field and no invariant is outside it"
        )
    else:
        lines.append(f"generates     not decided: {g.reason}")
    return lines


def express_lines(m) -> list[str]:
    """The ``express`` lines of ``--express``: the answer and its proof or witness."""
    head = f"express       {m.expression}: "
    if m.invariant is True:
        lines = [head + "a view invariant, " + m.reason]
        lines.append(f"  measured    {' | '.join(m.measured)}")
        if m.rewritten is not None:
            lines.append(f"  in the set  {m.rewritten}")
        return lines
    if m.invariant is False:
        return [head + f"NOT a view invariant: {m.reason}; {m.witness_text()}"]
    return [head + f"not decided: {m.reason}"]


def proof_text(methods) -> str:
    """How the invariants were proven, in one phrase (by substitution, or infinitesimally).

    ``methods`` pairs each name with its per-view methods; with several views the views
    proven infinitesimally are named.
    """
    substitution = (
        "measured form with the model substituted minus catalog form = 0 exactly, in every view"
    )
    by = []
    for name, per_view in methods:
        views = [v + 1 for v, m in enumerate(per_view) if m == "infinitesimal"]
        if views:
            where = "" if len(per_view) == 1 else f" (view {', '.join(map(str, views))})"
            by.append(name + where)
    if not by:
        return substitution
    shown = ", ".join(by) if len(by) <= 6 else ", ".join(by[:6]) + f", ... ({len(by)} in all)"
    return (
        f"{substitution}; {shown} infinitesimally instead (the view measures the catalog itself "
        "at some unknowns and d h/du = X(h) A(u), as for a group action, checked exactly; the "
        "measured form is the catalog form in the measurements and every field X kills it, "
        "exactly: symbolic/infinitesimal.py)"
    )


def run(args) -> int:
    progress = DelayedProgress("invariants", enabled=False if args.json else None)
    try:
        scenario = resolve(args.scenario, progress=progress)
        if args.express is not None:  # refuse a bad expression before any work
            parse_catalog(args.express, scenario.coordinates, args.points or scenario.points)
        found = find_invariants(
            scenario,
            args.points,
            seed=args.seed,
            progress=progress,
            further_seconds=args.further_seconds,
            **search_options(args),
        )
        membership = None
        if args.express is not None:
            progress("deciding the expression")
            membership = express(
                args.express,
                found.count.model,
                found.points,
                found.generation,
                max_degree=args.max_degree,
                seed=args.seed,
            )
    finally:
        progress.close()
    if args.json:
        data = found.to_json()
        if membership is not None:
            data["express"] = membership.to_json()
        json.dump(data, sys.stdout, indent=2)
        print()
        return 0
    c = found.count
    status = "certified" if found.certified else "NOT certified"
    lines = [
        f"scenario      {found.scenario}  ({scenario.source})",
        f"points        {found.points}",
        f"count         {c.upper_bound}   {status}: upper bound N - rank = {c.n_variables} - "
        f"{c.closure.rank} (Lie closure), {len(found.all_invariants)} invariant(s) below, "
        f"{0 if c.lower is None else c.lower.value} independent copies",
    ]
    if found.invariants:
        lines.append("")
        lines += _table(found.rows())
        lines.append("")
        per: dict[str, list[str]] = {}
        for k in found.copies:
            per.setdefault(k.candidate, []).append("(" + ",".join(map(str, k.points)) + ")")
        added = {a.name for a in found.all_invariants[len(found.invariants) :]}
        for name, tuples in per.items():
            note = "   (added to generate; the others are the transcendence basis)"
            lines.append(
                f"copies        {name} on {' '.join(tuples)}{note if name in added else ''}"
            )
    elif c.upper_bound == 0:
        lines.append("invariants    none: the upper bound is 0")
    if scenario.candidates:
        lines.append(
            f"note          the file's {len(scenario.candidates)} [[invariant]] candidate(s) are "
            "not used here (the search starts from nothing); viewinv count uses them"
        )
    if c.search is not None and not c.search.reached:
        lines.append(
            f"limit         the search {search_limit_text(c.search, c.upper_bound)}; "
            "the count stays an upper bound"
        )
    elif c.search is not None and c.search.steps:
        lines.append(f"search        {c.search.reach_text()}")
    lines += [
        f"proof         each invariant: {proof_text(found.proof_methods)}; the set: Jacobian rank "
        "over the catalog coordinates at an explicit point mod "
        f"{prime_text(c.closure.point.prime)} = its number of copies",
        *generation_lines(found.generation),
        *([] if membership is None else express_lines(membership)),
        f"seconds       {found.seconds:.3f}",
    ]
    print("\n".join(lines))
    return 0
