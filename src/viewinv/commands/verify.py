"""``viewinv verify [--json] [--max-points D] [--formal]``: machine-check every claim of the paper.

Runs :func:`viewinv.proofs.run_all` and prints one row per claim (claim,
equations, result, seconds, evidence in short), then the checks that failed,
if any.  A plain-text progress bar goes to stderr while the claims run, only
when stderr is a terminal and ``--json`` is not given.  With ``--formal`` it
also compiles the Coq development (:func:`viewinv.proofs.formal.run_formal`)
and adds one row per formal theorem (Coq version, seconds, what
``Print Assumptions`` found; its full output is in the ``formal`` object of
``--json``).  The exit status is 0 when every claim (and every formal
theorem) passed and 1 otherwise; a bad ``--max-points``, or ``--formal``
without ``coqc`` on ``PATH``, exits 2 with one line on stderr.
"""

import json
import sys
import time

from viewinv import __version__
from viewinv.proofs import CLAIMS, DEFAULT_MAX_POINTS, Run, run_all
from viewinv.proofs.formal import FormalRun, find_coqc, run_formal

from ._args import max_points

__all__ = [
    "EXIT_FAILED",
    "HELP",
    "add_arguments",
    "format_formal",
    "format_table",
    "run",
]

HELP = "machine-check every claim of the paper and print a table of certificates"

#: Exit status when at least one claim fails.
EXIT_FAILED = 1

_BAR_WIDTH = 24


def add_arguments(parser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--max-points",
        metavar="D",
        type=max_points,
        default=DEFAULT_MAX_POINTS,
        help=f"check claim 1 for d = 1..D points, one by one (default {DEFAULT_MAX_POINTS})",
    )
    parser.add_argument(
        "--formal",
        action="store_true",
        help="also check the Coq proofs in proofs/coq/ (needs coqc: apt-get install coq)",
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


_HEADER = ("#", "claim", "equations", "result", "seconds", "evidence")


def _format_rows(header: tuple[str, ...], rows: list[tuple[str, ...]]) -> list[str]:
    """Aligned lines: the first column right-aligned, the seconds too, the last left free."""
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

    return [line(header), *(line(r) for r in rows)]


def format_table(result: Run) -> str:
    """The human-readable report of a run: the table, then any failed checks."""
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
    out = [
        f"viewinv {__version__}: the claims of McKee, Derksen and Christian (JGCD 2022), "
        f"max points {result.max_points}",
        "",
        *_format_rows(_HEADER, rows),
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


def format_formal(formal: FormalRun) -> str:
    """The formal proofs' part of the report: one row per theorem, then what failed."""
    rows = [
        (
            f"F{k}",
            t.theorem.name,
            t.theorem.equations,
            "PASS" if t.passed else "FAIL",
            f"{t.seconds:.2f}",
            f"checked by {formal.checked_by} ({t.theorem.file}); {t.summary}",
        )
        for k, t in enumerate(formal.theorems, 1)
    ]
    header = ("#", "formal theorem", "equations", "result", "seconds", "evidence")
    out = [
        f"formal proofs in proofs/coq/, {formal.checked_by} "
        "(seconds: the time coqc took for the theorem's file):",
        "",
        *_format_rows(header, rows),
        "",
    ]
    out += [f"formal FAILED: forbidden word at {f}" for f in formal.findings]
    out += [f"formal FAILED: {f.file}: {f.message}" for f in formal.files if not f.passed]
    out += [
        f"formal FAILED: {t.theorem.name}: {t.summary}" for t in formal.theorems if not t.passed
    ]
    n = len(formal.theorems)
    verdict = "passed" if formal.passed else "FAILED"
    out.append(
        f"formal proofs {verdict}: {sum(t.passed for t in formal.theorems)} of {n} theorems, "
        f"{len(formal.files)} files compiled by {formal.checked_by} ({formal.seconds:.1f} s)"
    )
    return "\n".join(out)


def run(args) -> int:
    coqc = find_coqc() if args.formal else None  # before the long run: says how to install it
    progress = _Progress(sys.stderr, enabled=not args.json and sys.stderr.isatty())
    result = run_all(args.max_points, progress=progress)
    formal = run_formal(coqc=coqc) if coqc is not None else None
    if args.json:
        payload = {"viewinv": __version__, "claims_registered": len(CLAIMS), **result.to_json()}
        if formal is not None:
            payload["formal"] = formal.to_json()
        json.dump(payload, sys.stdout, indent=2)
        print()
    else:
        print(format_table(result))
        if formal is not None:
            print()
            print(format_formal(formal))
    passed = result.passed and (formal is None or formal.passed)
    return 0 if passed else EXIT_FAILED
