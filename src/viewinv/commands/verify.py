"""``viewinv verify [--json] [--max-points D]``: machine-check every claim of the paper.

Runs :func:`viewinv.proofs.run_all` and prints one row per claim (claim,
equations, result, seconds, evidence in short), then the checks that failed,
if any.  A plain-text progress bar goes to stderr while the claims run, only
when stderr is a terminal and ``--json`` is not given.  The exit status is 0
when every claim passed and 1 otherwise; a bad ``--max-points`` exits 2.
"""

import json
import sys
import time

from viewinv import __version__
from viewinv.errors import TooLargeError, ViewinvError
from viewinv.proofs import CLAIMS, DEFAULT_MAX_POINTS, MAX_POINTS_LIMIT, Run, run_all

__all__ = ["EXIT_FAILED", "HELP", "add_arguments", "format_table", "parse_max_points", "run"]

HELP = "machine-check every claim of the paper and print a table of certificates"

#: Exit status when at least one claim fails.
EXIT_FAILED = 1

_BAR_WIDTH = 24


def parse_max_points(text: str) -> int:
    """``--max-points`` as a positive integer, or a :class:`ViewinvError` naming the value.

    Examples
    --------
    >>> parse_max_points("7")
    7
    """
    try:
        value = int(text)
    except (TypeError, ValueError):
        raise ViewinvError(f"--max-points must be a positive integer, got {text!r}") from None
    if value < 1:
        raise ViewinvError(f"--max-points must be a positive integer, got {text!r}")
    if value > MAX_POINTS_LIMIT:
        raise TooLargeError(f"--max-points {value} is more than the limit {MAX_POINTS_LIMIT}")
    return value


def add_arguments(parser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--max-points",
        metavar="D",
        default=str(DEFAULT_MAX_POINTS),
        help=f"check claim 1 for d = 1..D points, one by one (default {DEFAULT_MAX_POINTS})",
    )


class _Progress:
    """A one-line progress bar on a terminal stream; silent otherwise."""

    def __init__(self, stream, enabled: bool):
        self.stream = stream
        self.enabled = enabled
        self.start = time.perf_counter()
        self.width = 0

    def __call__(self, done: int, total: int, claim) -> None:
        if not self.enabled:
            return
        filled = round(_BAR_WIDTH * done / total)
        bar = "#" * filled + "-" * (_BAR_WIDTH - filled)
        label = f"claim {claim.number} ({claim.key})" if claim is not None else "done"
        line = f"verify [{bar}] {done}/{total} {label}  {time.perf_counter() - self.start:.1f} s"
        self.stream.write("\r" + line.ljust(self.width))
        self.width = len(line)
        if claim is None:
            self.stream.write("\r" + " " * self.width + "\r")
        self.stream.flush()


def format_table(result: Run) -> str:
    """The human-readable report of a run: the table, then any failed checks."""
    header = ("#", "claim", "equations", "result", "seconds", "evidence")
    rows = [
        (
            str(c.number),
            c.title,
            c.equations,
            "PASS" if c.passed else "FAIL",
            f"{c.seconds:.2f}",
            c.summary,
        )
        for c in result.certificates
    ]
    widths = [max(len(h), *(len(r[k]) for r in rows)) for k, h in enumerate(header[:-1])]

    def line(cells) -> str:
        fixed = [
            cells[0].rjust(widths[0]),
            cells[1].ljust(widths[1]),
            cells[2].ljust(widths[2]),
            cells[3].ljust(widths[3]),
            cells[4].rjust(widths[4]),
        ]
        return "  ".join([*fixed, cells[5]]).rstrip()

    out = [
        f"viewinv {__version__}: the claims of McKee, Derksen and Christian (JGCD 2022), "
        f"max points {result.max_points}",
        "",
        line(header),
        *(line(r) for r in rows),
        "",
    ]
    failed = [c for c in result.certificates if not c.passed]
    for cert in failed:
        for check in cert.failed:
            out.append(
                f"claim {cert.number} FAILED: {check.name} ({check.equation}): {check.evidence}"
            )
    n = len(result.certificates)
    if failed:
        out.append(f"{len(failed)} of {n} claims FAILED ({result.seconds:.1f} s)")
    else:
        out.append(f"all {n} claims passed ({result.seconds:.1f} s)")
    illustrations = [c for c in result.certificates if c.illustration]
    if illustrations:
        out.append("")
        out.append("floating-point illustrations (not evidence):")
        out += [f"  claim {c.number}: {c.illustration}" for c in illustrations]
    return "\n".join(out)


def run(args) -> int:
    max_points = parse_max_points(args.max_points)
    progress = _Progress(sys.stderr, enabled=not args.json and sys.stderr.isatty())
    result = run_all(max_points, progress=progress)
    if args.json:
        payload = {"viewinv": __version__, "claims_registered": len(CLAIMS), **result.to_json()}
        json.dump(payload, sys.stdout, indent=2)
        print()
    else:
        print(format_table(result))
    return 0 if result.passed else EXIT_FAILED
