"""``viewinv derive [--out DIR] [--tex] [--pdf] [--max-points D]``: the derivations document.

Runs every claim (:func:`viewinv.proofs.run_all`) and writes
``derivations.md`` (Markdown with LaTeX math) and, with ``--tex``, a
standalone ``derivations.tex``, rendered by :mod:`viewinv.proofs.document`
from the certificates; ``--pdf`` also compiles it with ``pdflatex`` (two
passes, in a temporary directory) into ``derivations.pdf``, and says so
plainly, with exit status 2, when ``pdflatex`` is not on the PATH.  The text has no timings and no dates, so
regenerating it with the same settings gives the same bytes; the committed
copy lives in ``docs/``.  Exits 1 (after writing) if a claim failed.
"""

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from viewinv.proofs import DEFAULT_MAX_POINTS, run_all
from viewinv.proofs.document import render_markdown, render_tex

from ._args import max_points
from .verify import EXIT_FAILED

__all__ = [
    "HELP",
    "MARKDOWN_NAME",
    "PDF_NAME",
    "TEX_NAME",
    "add_arguments",
    "build_pdf",
    "overfull_boxes",
    "run",
    "write_documents",
]

HELP = "write the derivations (Markdown with LaTeX, optionally .tex) from the computation"

MARKDOWN_NAME = "derivations.md"
TEX_NAME = "derivations.tex"
PDF_NAME = "derivations.pdf"
#: How the TeX Live the documents need is installed on Debian and Ubuntu.
TEX_PACKAGES = "texlive-latex-base texlive-latex-recommended"
#: Seconds one pdflatex pass may take.
PDFLATEX_TIMEOUT = 300
EXIT_NO_PDFLATEX = 2


def add_arguments(parser) -> None:
    parser.add_argument(
        "--out", metavar="DIR", default=".", help="directory to write into (default: current)"
    )
    parser.add_argument("--tex", action="store_true", help=f"also write {TEX_NAME}")
    parser.add_argument(
        "--pdf",
        action="store_true",
        help=f"also write {TEX_NAME} and compile it into {PDF_NAME} (needs pdflatex on the PATH)",
    )
    parser.add_argument(
        "--max-points",
        metavar="D",
        type=max_points,
        default=DEFAULT_MAX_POINTS,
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


def overfull_boxes(log: str) -> list[float]:
    """The widths in pt of the overfull boxes a pdflatex log reports."""
    return [float(w) for w in re.findall(r"^Overfull \\[hv]box \(([0-9.]+)pt too", log, re.M)]


def build_pdf(tex: Path, out: Path, pdflatex: str) -> tuple[Path, list[float]]:
    """Compile ``tex`` with ``pdflatex`` (two passes) into ``out``; returns it and its overfull boxes.

    Raises ``RuntimeError`` with the log's first error line when pdflatex fails.
    """
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(tex, Path(tmp) / tex.name)
        for _ in range(2):  # the second pass settles the longtable column widths
            try:
                done = subprocess.run(
                    [pdflatex, "-interaction=nonstopmode", "-halt-on-error", tex.name],
                    cwd=tmp,
                    capture_output=True,
                    text=True,
                    timeout=PDFLATEX_TIMEOUT,
                )
            except subprocess.TimeoutExpired:
                raise RuntimeError(f"no result in {PDFLATEX_TIMEOUT} s") from None
            log_path = Path(tmp) / tex.with_suffix(".log").name
            log = log_path.read_text(errors="replace") if log_path.exists() else done.stdout
            if done.returncode != 0:
                errors = [line for line in log.splitlines() if line.startswith("!")]
                raise RuntimeError(errors[0] if errors else f"pdflatex exited {done.returncode}")
        pdf = out / tex.with_suffix(".pdf").name
        shutil.copy(Path(tmp) / pdf.name, pdf)
    return pdf, overfull_boxes(log)


def run(args) -> int:
    pdflatex = shutil.which("pdflatex") if args.pdf else None
    written, passed = write_documents(Path(args.out), args.max_points, args.tex or args.pdf)
    for path in written:
        print(path)
    if args.pdf and pdflatex is None:
        print(
            f"viewinv derive: no PDF: pdflatex is not on the PATH (wrote {TEX_NAME}; on Debian "
            f"or Ubuntu: apt-get install {TEX_PACKAGES})",
            file=sys.stderr,
        )
        return EXIT_NO_PDFLATEX
    if args.pdf:
        try:
            pdf, overfull = build_pdf(written[1], Path(args.out), pdflatex)
        except RuntimeError as exc:
            print(f"viewinv derive: pdflatex failed on {written[1]}: {exc}", file=sys.stderr)
            return EXIT_FAILED
        print(pdf)
        if overfull:
            print(
                f"viewinv derive: {len(overfull)} overfull box(es) in {PDF_NAME}, widest "
                f"{max(overfull):.1f}pt",
                file=sys.stderr,
            )
    if not passed:
        print("viewinv derive: some claims FAILED; see the document", file=sys.stderr)
        return EXIT_FAILED
    return 0
