"""``viewinv locate --catalog CATALOG.csv --observations OBS.csv ...``: identify and locate.

Reads a catalog (columns ``id,x,y,z``) and bearings (columns ``bx,by,bz``,
world frame, any positive scale) with :mod:`viewinv.applications.io_csv`
(columns found by name in any order, other columns ignored), matches the
bearings to catalog points by their clocking-angle invariants and finds the
observer's position along the line
(:func:`viewinv.numeric.identify.identify_and_locate`).

Real sensors: with ``--pixels`` the observations are pixel coordinates
(columns ``u,v``), turned into bearings through the calibration ``K`` and the
attitude ``T`` (Eqs. 6-9, :func:`viewinv.numeric.camera.pixel2bearing`),
given in a small TOML file (``--camera``,
:mod:`viewinv.applications.io_camera`) or as flags (``--K``, ``--T``, nine
numbers row by row); a bad ``K`` or a ``T`` that is not a rotation is one
line naming the file or the flag.  A ``frame`` column splits the file into
a sequence of frames (ascending, each frame's rows together), located one
after another in tracking mode: each fix ``(s, sigma)`` is the prior of the
next frame, ``(s, sqrt(sigma^2 + (n --motion)^2))`` for a frame ``n`` frame
numbers later; one output row per frame (a JSON list with ``--json``).

The line defaults to the z axis through the origin; positions are signed
distances along the unit line direction from the line origin, in the
catalog's length unit, which the output names (``--unit``, default
"catalog units": the catalog has no unit field).  ``--sigma`` is the
bearing noise in radians per tangent axis, default 1e-4 (0.1 pixel of a
1000-pixel, 60-degree camera).

A fix is claimed only when its residuals fit the stated noise (a chi-square
test at ``--fit-significance``), it beats the best alternative set of
matches by ``--min-likelihood-ratio`` (otherwise it is *ambiguous*, and
both are shown), and its false-match probability is at most
``--max-false-match``, default 1e-3.  Catalog points on the line have no
invariant: they are skipped, and said so on stderr.

Exit status: 0 with a position (every frame located), 1 when not located
(a frame not located; the result is still printed, the reason on stderr), 2
for a bad option (one line on stderr naming it; the checks are the argument
types of :mod:`viewinv.commands._args`) or for unreadable or malformed input
(one line on stderr naming the file and line).
"""

import json
import math
import sys

import numpy as np

from viewinv.applications.io_camera import read_camera_toml
from viewinv.applications.io_csv import read_catalog_csv, read_frames_csv
from viewinv.errors import ViewinvError
from viewinv.numeric import (
    DEFAULT_BEARING_SIGMA,
    DEFAULT_FIT_SIGNIFICANCE,
    DEFAULT_MAX_FALSE_MATCH,
    DEFAULT_MIN_LIKELIHOOD_RATIO,
    GATE_SIGMAS,
    Line,
    identify_and_locate,
    pixel2bearing,
    prepare_catalog,
    validate_attitude,
    validate_calibration,
)

from ._args import (
    direction,
    floats,
    likelihood_ratio,
    positive_float,
    positive_int,
    prior,
    probability,
)

__all__ = [
    "DEFAULT_UNIT",
    "EXIT_NOT_LOCATED",
    "HELP",
    "add_arguments",
    "format_frames",
    "format_table",
    "result_to_json",
    "run",
]

HELP = "identify observed bearings in a point catalog and locate the observer on its line"

EXIT_NOT_LOCATED = 1

DEFAULT_UNIT = "catalog units"
"""How the output names the length unit of positions when ``--unit`` is not given."""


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
        help="world-frame bearings with columns bx,by,bz (any order; other columns ignored), "
        "or pixels u,v with --pixels; an optional frame column makes a sequence of frames",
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
        "--unit",
        metavar="NAME",
        default=None,
        help=f"name of the catalog's length unit in the output (default {DEFAULT_UNIT!r})",
    )
    parser.add_argument(
        "--pixels",
        action="store_true",
        help="the observations are pixel coordinates u,v, turned into bearings by K and T "
        "(Eqs. 6-9; --camera, or --K and --T)",
    )
    parser.add_argument(
        "--camera",
        metavar="CAMERA.toml",
        help="with --pixels: a file with K = [[...], [...], [...]] and T = [[...], ...]",
    )
    parser.add_argument(
        "--K",
        metavar="9 NUMBERS",
        type=floats(9),
        help="with --pixels: the calibration matrix (Eq. 7), row by row",
    )
    parser.add_argument(
        "--T",
        metavar="9 NUMBERS",
        type=floats(9),
        help="with --pixels: the world-to-camera rotation (Eq. 5), row by row",
    )
    parser.add_argument(
        "--prior",
        metavar="S,SIGMA",
        type=prior,
        help="tracking mode: prior position along the line and its standard deviation "
        "(of the first frame of a sequence)",
    )
    parser.add_argument(
        "--motion",
        metavar="S",
        type=positive_float,
        help="with a frame column: standard deviation of the motion from one frame number to "
        "the next, catalog units; each fix is then the prior of the next frame",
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
    parser.add_argument(
        "--fit-significance",
        metavar="P",
        type=probability,
        default=DEFAULT_FIT_SIGNIFICANCE,
        help="significance of the chi-square test of the residuals at the fix, in (0, 1] "
        f"(default {DEFAULT_FIT_SIGNIFICANCE:g})",
    )
    parser.add_argument(
        "--min-likelihood-ratio",
        metavar="R",
        type=likelihood_ratio,
        default=DEFAULT_MIN_LIKELIHOOD_RATIO,
        help="smallest likelihood ratio of a claimed fix over its best alternative, >= 1 "
        f"(default {DEFAULT_MIN_LIKELIHOOD_RATIO:g})",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object (or a list)")


def _number(x: float):
    return float(x) if math.isfinite(x) else None


def result_to_json(
    result, catalog_ids, line: Line, sigma: float, on_line=None, unit: str | None = None
) -> dict:
    """The result as a JSON-ready dict (NaN and inf become null).

    ``on_line``, if given, is ``(count, first id, first file line)`` of the
    catalog points skipped on the line.
    """
    fit = result.fit
    return {
        "located": result.located,
        "verdict": result.verdict,
        "reason": result.reason,
        "false_match_probability": _number(result.false_match_probability),
        "position": _number(result.position),
        "point": [_number(v) for v in result.point],
        "sigma": _number(result.sigma),
        "unit": unit,
        "converged": result.converged,
        "fit": None
        if fit is None
        else {
            "chi_square": _number(fit.chi_square),
            "dof": fit.dof,
            "p_value": _number(fit.p_value),
            "significance": fit.significance,
            "passed": fit.passed,
        },
        "outlier": _outlier_json(result.outlier),
        "excluded": [
            {"observation": int(o), "id": catalog_ids[r]}
            for o, r in sorted(result.excluded.items())
        ],
        "likelihood_ratio": _number(result.likelihood_ratio),
        "hypotheses": [
            {
                "position": _number(h.position),
                "sigma": _number(h.sigma),
                "ids": [catalog_ids[r] for r in h.catalog_index],
                "observations": [int(o) for o in h.observations],
                "log_likelihood": _number(h.log_likelihood),
            }
            for h in result.hypotheses
        ],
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


def _exclusion_texts(result, catalog_ids) -> list[str]:
    """The match excluded from the fix (it did not fit the others) and its outlier test."""
    return [
        f"observation {o} ({catalog_ids[r]}), {result.outlier}: a moved catalog point or a "
        "wrong match; the fix is from the others"
        for o, r in sorted(result.excluded.items())
    ]


def _outlier_json(outlier):
    if outlier is None:
        return None
    return {
        "statistic": _number(outlier.statistic),
        "matches": outlier.matches,
        "p_value": _number(outlier.p_value),
        "significance": outlier.significance,
        "passed": outlier.passed,
    }


def _ratio_text(ratio: float) -> str:
    return "none" if ratio == math.inf else f"{ratio:.3g}"


def _verdict_lines(result, catalog_ids, unit: str) -> list[str]:
    """The fit statistic, the best alternative and the likelihood ratio, when a fix was fitted."""
    lines = []
    if result.fit is not None:
        lines.append(
            f"fit: {result.fit} ({'passed' if result.fit.passed else 'failed'} at "
            f"{result.fit.significance:g})"
        )
    lines += [f"excluded: {text}" for text in _exclusion_texts(result, catalog_ids)]
    if len(result.hypotheses) > 1:
        lines.append(
            f"likelihood ratio to the best alternative {_ratio_text(result.likelihood_ratio)}"
        )
        for label, h in zip(("fix", "alternative"), result.hypotheses, strict=True):
            ids = ", ".join(str(catalog_ids[r]) for r in h.catalog_index)
            lines.append(
                f"  {label:<11} {h.position:.6g} +/- {h.sigma:.3g} {unit}, "
                f"{h.observations.size} matched: {ids}"
            )
    elif result.likelihood_ratio == math.inf:
        lines.append("no alternative set of matches")
    return lines


def format_table(result, catalog_ids, n_observations: int, unit: str = DEFAULT_UNIT) -> str:
    """A short human-readable report of one frame."""
    lines = []
    if result.located:
        x, y, z = result.point
        lines.append(
            f"position {result.position:.6g} +/- {result.sigma:.3g} {unit} along the line "
            f"(point {x:.6g}, {y:.6g}, {z:.6g})"
        )
    else:
        lines.append(
            f"{'ambiguous' if result.verdict == 'ambiguous' else 'no position'}: "
            f"{_option_names(result.reason)}"
        )
    lines.append(
        f"{len(result.observations)} of {n_observations} observations matched, "
        f"{len(result.unmatched)} unmatched, {len(result.ambiguous)} ambiguous"
    )
    if math.isfinite(result.false_match_probability):
        lines.append(f"false-match probability {result.false_match_probability:.2g}")
    lines += _verdict_lines(result, catalog_ids, unit)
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


def format_frames(frames, results, counts, unit: str = DEFAULT_UNIT) -> str:
    """One row per frame of a sequence: verdict, position, sigma, matches, probability, fit."""
    head = (
        f"{'frame':>6}  {'verdict':<11}  {'position':>12}  {'sigma':>9}  {'matched':>8}  "
        f"{'P_false':>8}  {'fit p':>8}  {'ratio':>8}"
    )
    lines = [f"positions in {unit} along the line; {len(frames)} frames", "", head]
    for frame, r, m in zip(frames, results, counts, strict=True):
        position = f"{r.position:.6g}" if r.located else "-"
        sigma = f"{r.sigma:.3g}" if r.located else "-"
        chance = (
            f"{r.false_match_probability:.2g}" if math.isfinite(r.false_match_probability) else "-"
        )
        fit = "-" if r.fit is None else f"{r.fit.p_value:.2g}"
        ratio = "-" if not r.hypotheses else _ratio_text(r.likelihood_ratio)
        lines.append(
            f"{frame:>6}  {r.verdict:<11}  {position:>12}  {sigma:>9}  "
            f"{f'{len(r.observations)}/{m}':>8}  {chance:>8}  {fit:>8}  {ratio:>8}"
        )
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
            "no position: 1 observation, and a fix needs "
            f"{min_matches} that agree: a single bearing meets some catalog point from "
            "some position along the line whatever the catalog, so one match cannot be "
            "checked; give --min-matches 1 to accept it (with --prior S,SIGMA to rule out "
            "lookalikes)"
        )
    return f"no position: {_option_names(result.reason)}"


def _option_names(reason: str) -> str:
    """The API's reason in the command line's words (its options for its parameters)."""
    for name in ("min_matches", "max_false_match", "fit_significance", "min_likelihood_ratio"):
        reason = reason.replace(name, "--" + name.replace("_", "-"))
    return reason


def _camera(args):
    """``(K, T)`` from ``--camera`` or ``--K`` and ``--T`` (checked), or None without ``--pixels``."""
    given = [name for name, v in (("--camera", args.camera), ("--K", args.K), ("--T", args.T)) if v]
    if not args.pixels:
        if given:
            raise ViewinvError(f"{given[0]} applies to --pixels observations only")
        return None
    if args.camera is not None:
        if args.K is not None or args.T is not None:
            raise ViewinvError(
                "give the camera either as --camera FILE or as --K and --T, not both"
            )
        camera = read_camera_toml(args.camera)
        return camera.K, camera.T
    if args.K is None or args.T is None:
        raise ViewinvError("--pixels needs the camera: --camera FILE, or both --K and --T")
    matrices = []
    for flag, values, check in (
        ("--K", args.K, validate_calibration),
        ("--T", args.T, validate_attitude),
    ):
        try:
            matrices.append(check(np.reshape(values, (3, 3))))
        except ViewinvError as exc:
            raise ViewinvError(f"{flag}: {exc}") from None
    return tuple(matrices)


def _bearings(table, f: int, camera) -> np.ndarray:
    """World-frame bearings of frame ``f`` of the observations table (pixels through K and T)."""
    values = table.frame(f)
    return values if camera is None else pixel2bearing(values, *camera)


def _priors(args, frames):
    """A generator of each frame's prior: ``--prior`` first, then the last fix widened by motion."""
    last = None if args.prior is None else (frames[0], *args.prior)
    for frame in frames:
        if last is None:
            result = yield None
        else:
            f0, s, sigma = last
            spread = (frame - f0) * (args.motion or 0.0)
            result = yield (s, math.hypot(sigma, spread))
        if result is not None and result.located:
            last = (frame, result.position, result.sigma)


def run(args) -> int:
    sigma, min_matches, max_false_match = args.sigma, args.min_matches, args.max_false_match
    unit = args.unit or DEFAULT_UNIT
    line = Line(np.array(args.line_origin), np.array(args.line_direction))
    camera = _camera(args)
    table = read_catalog_csv(args.catalog)
    observations = read_frames_csv(args.observations, pixels=args.pixels)
    n_frames = len(observations.frames)
    if n_frames > 1 and args.motion is None:
        raise ViewinvError(
            f"{args.observations} has {n_frames} frames (a frame column): give --motion S, the "
            "standard deviation of the motion from one frame number to the next in catalog "
            "units, so that each fix can be the prior of the next frame"
        )
    catalog = prepare_catalog(table.points, line, np.arange(len(table.ids)))
    on_line = _points_on_line(catalog, table)
    if on_line:
        count, ident, where = on_line
        print(
            f"viewinv locate: skipped {count} catalog point{'' if count == 1 else 's'} on the "
            f"line, which have no invariant (first: id {ident}, {args.catalog}:{where})",
            file=sys.stderr,
        )
    priors = _priors(args, observations.frames)
    given = next(priors)
    results, counts = [], []
    for f in range(n_frames):
        bearings = _bearings(observations, f, camera)
        result = identify_and_locate(
            bearings,
            catalog,
            sigma=sigma,
            prior=given,
            min_matches=min_matches,
            n_sigma=GATE_SIGMAS,
            max_false_match=max_false_match,
            fit_significance=args.fit_significance,
            min_likelihood_ratio=args.min_likelihood_ratio,
        )
        results.append(result)
        counts.append(len(bearings))
        if f + 1 < n_frames:
            given = priors.send(result)
    documents = []
    for frame, result in zip(observations.frames, results, strict=True):
        document = result_to_json(result, table.ids, line, sigma, on_line, args.unit)
        document["max_false_match"] = max_false_match
        if observations.has_frames:
            document = {"frame": frame, **document}
        documents.append(document)
    if args.json:
        print(json.dumps(documents if observations.has_frames else documents[0], allow_nan=False))
    elif observations.has_frames:
        print(format_frames(observations.frames, results, counts, unit))
    else:
        print(format_table(results[0], table.ids, counts[0], unit))
    for frame, result, m in zip(observations.frames, results, counts, strict=True):
        if not result.located:
            where = f"frame {frame}: " if observations.has_frames else ""
            message = _not_located_message(result, m, min_matches)
            print(f"viewinv locate: {where}{message}", file=sys.stderr)
    return 0 if all(r.located for r in results) else EXIT_NOT_LOCATED
