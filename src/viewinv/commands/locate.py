"""``viewinv locate --catalog CATALOG.csv --observations OBS.csv ...``: identify and locate.

Reads a catalog (columns ``id,x,y,z``) and one frame of bearings (columns
``bx,by,bz``, world frame, any positive scale) with :mod:`viewinv.applications.io_csv`
(columns found by name in any order, other columns ignored), matches the
bearings to catalog points by their clocking-angle invariants and finds the
observer's position along the line
(:func:`viewinv.numeric.identify.identify_and_locate`).

The line defaults to the z axis through the origin; positions are signed
distances along the unit line direction from the line origin, in the
catalog's length unit.  ``--sigma`` is the bearing noise in radians per
tangent axis, default 1e-4 (0.1 pixel of a 1000-pixel, 60-degree camera).

A fix is claimed only when its false-match probability (the chance that a
consistent set of its size arises in this catalog at this noise) is at most
``--max-false-match``, default 1e-3.  Catalog points on the line have no
invariant: they are skipped, and said so on stderr.

Exit status: 0 with a position, 1 when not located (fewer than
``--min-matches`` observations agree with the catalog, or the fix is too
likely to be a chance one; the result is still printed, the reason on
stderr), 2 for a bad option (one line on stderr naming it; the checks are the
argument types of :mod:`viewinv.commands._args`) or for unreadable or
malformed input (one line on stderr naming the file and line).
"""

import json
import math
import sys

import numpy as np

from viewinv.applications.io_csv import read_catalog_csv, read_observations_csv
from viewinv.numeric import (
    DEFAULT_BEARING_SIGMA,
    DEFAULT_MAX_FALSE_MATCH,
    GATE_SIGMAS,
    Line,
    identify_and_locate,
    prepare_catalog,
)

from ._args import direction, floats, positive_float, positive_int, prior, probability

__all__ = ["EXIT_NOT_LOCATED", "HELP", "add_arguments", "format_table", "result_to_json", "run"]

HELP = "identify observed bearings in a point catalog and locate the observer on its line"

EXIT_NOT_LOCATED = 1


def add_arguments(parser) -> None:
    parser.add_argument(
        "--catalog",
        metavar="CATALOG.csv",
        required=True,
        help="catalog with columns id,x,y,z (any order; other columns such as mag are ignored)",
    )
    parser.add_argument(
        "--observations",
        metavar="OBS.csv",
        required=True,
        help="world-frame bearings with columns bx,by,bz (any order; other columns ignored)",
    )
    parser.add_argument(
        "--line-origin",
        metavar="X,Y,Z",
        type=floats(3),
        default=(0.0, 0.0, 0.0),
        help="a point of the line (default 0,0,0)",
    )
    parser.add_argument(
        "--line-direction",
        metavar="X,Y,Z",
        type=direction,
        default=(0.0, 0.0, 1.0),
        help="direction of increasing position (default 0,0,1)",
    )
    parser.add_argument(
        "--sigma",
        metavar="RAD",
        type=positive_float,
        default=DEFAULT_BEARING_SIGMA,
        help=f"bearing noise, radians per axis (default {DEFAULT_BEARING_SIGMA:g})",
    )
    parser.add_argument(
        "--prior",
        metavar="S,SIGMA",
        type=prior,
        help="tracking mode: prior position along the line and its standard deviation",
    )
    parser.add_argument(
        "--min-matches",
        metavar="K",
        type=positive_int,
        default=2,
        help="fewest agreeing observations that make a fix (default 2; 1 accepts a single "
        "match, best with --prior)",
    )
    parser.add_argument(
        "--max-false-match",
        metavar="P",
        type=probability,
        default=DEFAULT_MAX_FALSE_MATCH,
        help="largest false-match probability of a claimed fix, in (0, 1] "
        f"(default {DEFAULT_MAX_FALSE_MATCH:g})",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _number(x: float):
    return float(x) if math.isfinite(x) else None


def result_to_json(result, catalog_ids, line: Line, sigma: float, on_line=None) -> dict:
    """The result as a JSON-ready dict (NaN becomes null).

    ``on_line``, if given, is ``(count, first id, first file line)`` of the
    catalog points skipped on the line.
    """
    return {
        "located": result.located,
        "reason": result.reason,
        "false_match_probability": _number(result.false_match_probability),
        "position": _number(result.position),
        "point": [_number(v) for v in result.point],
        "sigma": _number(result.sigma),
        "converged": result.converged,
        "matches": [
            {"observation": int(o), "id": catalog_ids[r], "residual": _number(result.residuals[o])}
            for o, r in zip(result.observations, result.catalog_index, strict=True)
        ],
        "unmatched": [int(o) for o in result.unmatched],
        "ambiguous": [
            {"observation": int(o), "ids": [catalog_ids[r] for r in rows]}
            for o, rows in sorted(result.ambiguous.items())
        ],
        "candidates": result.candidates,
        "line": {"origin": line.origin.tolist(), "direction": line.direction.tolist()},
        "bearing_sigma": sigma,
        "catalog_on_line": None
        if not on_line
        else {"count": on_line[0], "first_id": on_line[1], "first_line": on_line[2]},
    }


def format_table(result, catalog_ids, n_observations: int) -> str:
    """A short human-readable report."""
    lines = []
    if result.located:
        x, y, z = result.point
        lines.append(
            f"position {result.position:.6g} +/- {result.sigma:.3g} along the line "
            f"(point {x:.6g}, {y:.6g}, {z:.6g})"
        )
    else:
        lines.append(f"no position: {_option_names(result.reason)}")
    lines.append(
        f"{len(result.observations)} of {n_observations} observations matched, "
        f"{len(result.unmatched)} unmatched, {len(result.ambiguous)} ambiguous"
    )
    if math.isfinite(result.false_match_probability):
        lines.append(f"false-match probability {result.false_match_probability:.2g}")
    if len(result.observations):
        ids = [str(catalog_ids[r]) for r in result.catalog_index]
        width = max(2, *map(len, ids))
        lines.append("")
        lines.append(f"{'observation':>11}  {'id':<{width}}  residual (rad)")
        for o, ident in zip(result.observations, ids, strict=True):
            lines.append(f"{int(o):>11}  {ident:<{width}}  {result.residuals[o]:.3g}")
    if len(result.unmatched):
        lines.append("")
        lines.append("unmatched: " + ", ".join(str(int(o)) for o in result.unmatched))
    for o, rows in sorted(result.ambiguous.items()):
        lines.append(f"ambiguous: {o} -> " + " | ".join(str(catalog_ids[r]) for r in rows))
    return "\n".join(lines)


def _points_on_line(catalog, table) -> tuple | None:
    """``(count, first id, first file line)`` of the catalog points on the line, or None."""
    on = np.flatnonzero(np.isnan(catalog.invariants))
    if not on.size:
        return None
    first = int(on[0])
    return int(on.size), table.ids[first], table.lines[first]


def _not_located_message(result, n_observations: int, min_matches: int) -> str:
    """The stderr line of a frame not located, with the way out for a single observation."""
    if n_observations == 1 and min_matches > 1:
        return (
            "viewinv locate: no position: 1 observation, and a fix needs "
            f"{min_matches} that agree: a single bearing meets some catalog point from "
            "some position along the line whatever the catalog, so one match cannot be "
            "checked; give --min-matches 1 to accept it (with --prior S,SIGMA to rule out "
            "lookalikes)"
        )
    return f"viewinv locate: no position: {_option_names(result.reason)}"


def _option_names(reason: str) -> str:
    """The API's reason in the command line's words (its options for its parameters)."""
    for name in ("min_matches", "max_false_match"):
        reason = reason.replace(name, "--" + name.replace("_", "-"))
    return reason


def run(args) -> int:
    sigma, min_matches, max_false_match = args.sigma, args.min_matches, args.max_false_match
    line = Line(np.array(args.line_origin), np.array(args.line_direction))
    table = read_catalog_csv(args.catalog)
    bearings = read_observations_csv(args.observations)
    catalog = prepare_catalog(table.points, line, np.arange(len(table.ids)))
    on_line = _points_on_line(catalog, table)
    if on_line:
        count, ident, where = on_line
        print(
            f"viewinv locate: skipped {count} catalog point{'' if count == 1 else 's'} on the "
            f"line, which have no invariant (first: id {ident}, {args.catalog}:{where})",
            file=sys.stderr,
        )
    result = identify_and_locate(
        bearings,
        catalog,
        sigma=sigma,
        prior=args.prior,
        min_matches=min_matches,
        n_sigma=GATE_SIGMAS,
        max_false_match=max_false_match,
    )
    if args.json:
        document = result_to_json(result, table.ids, line, sigma, on_line)
        document["max_false_match"] = max_false_match
        print(json.dumps(document, allow_nan=False))
    else:
        print(format_table(result, table.ids, len(bearings)))
    if not result.located:
        print(_not_located_message(result, len(bearings), min_matches), file=sys.stderr)
        return EXIT_NOT_LOCATED
    return 0
