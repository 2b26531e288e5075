"""``viewinv derive [--out DIR] [--tex] [--max-points D]``: the derivations document.

Runs every claim (:func:`viewinv.proofs.run_all`) and writes
``derivations.md`` (Markdown with LaTeX math) and, with ``--tex``, a
standalone ``derivations.tex``, rendered by :mod:`viewinv.proofs.document`
from the certificates.  The text has no timings and no dates, so
regenerating it with the same settings gives the same bytes; the committed
copy lives in ``docs/``.  Exits 1 (after writing) if a claim failed.
"""

import sys
from pathlib import Path

from viewinv.proofs import DEFAULT_MAX_POINTS, run_all
from viewinv.proofs.document import render_markdown, render_tex

from .verify import EXIT_FAILED, parse_max_points

__all__ = ["HELP", "MARKDOWN_NAME", "TEX_NAME", "add_arguments", "run", "write_documents"]

HELP = "write the derivations (Markdown with LaTeX, optionally .tex) from the computation"

MARKDOWN_NAME = "derivations.md"
TEX_NAME = "derivations.tex"


def add_arguments(parser) -> None:
    parser.add_argument(
        "--out", metavar="DIR", default=".", help="directory to write into (default: current)"
    )
    parser.add_argument("--tex", action="store_true", help=f"also write {TEX_NAME}")
    parser.add_argument(
        "--max-points",
        metavar="D",
        default=str(DEFAULT_MAX_POINTS),
        help=f"claim 1's largest d (default {DEFAULT_MAX_POINTS}, as for verify and docs/)",
    )


def write_documents(out: Path, max_points: int, tex: bool) -> tuple[list[Path], bool]:
    """Compute, render and write; returns the paths written and whether every claim passed."""
    result = run_all(max_points)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / MARKDOWN_NAME]
    written[0].write_text(render_markdown(result.certificates, max_points), encoding="utf-8")
    if tex:
        written.append(out / TEX_NAME)
        written[1].write_text(render_tex(result.certificates, max_points), encoding="utf-8")
    return written, result.passed


def run(args) -> int:
    max_points = parse_max_points(args.max_points)
    written, passed = write_documents(Path(args.out), max_points, args.tex)
    for path in written:
        print(path)
    if not passed:
        print("viewinv derive: some claims FAILED; see the document", file=sys.stderr)
        return EXIT_FAILED
    return 0
