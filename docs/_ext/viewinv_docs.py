"""Pages of the documentation site that are made while it is built.

* the teaching notebooks: each ``notebooks/[0-9]*.py`` (jupytext percent
  format, the source) is copied to ``_generated/notebooks/`` with one note
  cell saying at which size it ran (full size, or small with
  ``VIEWINV_FAST=1``); myst-nb executes the copies;
* ``_generated/coq-theorems.md``: the Coq theorems as
  :func:`viewinv.proofs.formal.run_formal` checks them (the ``formal`` object
  of ``viewinv verify --formal --json``);
* the constants re-exported by ``viewinv.numeric``, ``.symbolic`` and ``.proofs``
  get the docstring written under them where they are defined (autodoc
  would show the docstring of ``float`` or ``dict``);
* ``_generated/derivations.md``: the committed ``derivations.md`` included,
  with its PDF compiled here by pdflatex from ``derivations.tex``, or the
  ``.tex`` linked when pdflatex is not on ``PATH`` (the page says which).

Under ``CI=true`` a missing ``coqc`` or ``pdflatex`` fails the build instead.
"""

import importlib
import os
import pkgutil
import shutil
import subprocess
import tempfile
from functools import cache
from pathlib import Path

import jupytext
from nbformat.v4 import new_markdown_cell
from sphinx.errors import ExtensionError
from sphinx.pycode import ModuleAnalyzer
from sphinx.util import logging

from viewinv.proofs import formal

logger = logging.getLogger(__name__)

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"
NOTEBOOKS = ROOT / "notebooks"
#: The notebooks on the site: the same glob as tests/test_notebooks.py.
NOTEBOOK_GLOB = "[0-9]*.py"
PDFLATEX_TIMEOUT = 300  # seconds for one pdflatex pass

#: The note cell at the top of each executed notebook, by the size it ran at.
SIZE_NOTE = {
    True: (
        "Executed while this site was built, with `VIEWINV_FAST=1`: small sizes (fewer trials, "
        "positions or catalog cuts), as in the test suite."
    ),
    False: (
        "Executed at full size while this site was built (the test suite runs it with "
        "`VIEWINV_FAST=1`, small sizes)."
    ),
}


def note_cell(name: str) -> str:
    """The note cell of notebook ``name``: the size it ran at, and how to run it yourself."""
    fast = os.environ.get("VIEWINV_FAST") == "1"
    return (
        f"```{{note}}\n{SIZE_NOTE[fast]} To run it yourself: `python notebooks/{name}` "
        "(progress is shown on a terminal), or open it in JupyterLab.\n```"
    )


def _in_ci() -> bool:
    return os.environ.get("CI", "").lower() == "true"


def _write(path: Path, text: str) -> None:
    """Write ``text`` unless the file already holds it (Sphinx re-reads changed files only)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")


def copy_notebooks(target: Path = GENERATED / "notebooks") -> list[Path]:
    """Copy every teaching notebook with its note cell; returns the copies."""
    sources = sorted(NOTEBOOKS.glob(NOTEBOOK_GLOB))
    if target.is_dir():
        for stale in set(target.glob("*.py")) - {target / p.name for p in sources}:
            stale.unlink()
    copies = []
    for source in sources:
        notebook = jupytext.read(source)
        notebook.cells.insert(1, new_markdown_cell(note_cell(source.name)))
        copy = target / source.name
        _write(copy, jupytext.writes(notebook, fmt="py:percent"))
        copies.append(copy)
    return copies


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _verdict(theorem: dict) -> str:
    """One theorem's result as the table shows it: passed and on what, or why not."""
    if theorem["error"]:
        return f"FAILED: {_cell(theorem['error'])}"
    if theorem["disallowed"]:
        return "FAILED: rests on " + ", ".join(f"`{a}`" for a in theorem["disallowed"])
    if not theorem["axioms"]:
        return "passed, no axiom"
    return f"passed, {len(theorem['axioms'])} of the accepted axioms"


def coq_page(run: formal.FormalRun | None) -> str:
    """The Markdown page of the Coq theorems, from a formal run (``None``: coqc absent)."""
    lines = ["# Coq theorems, as checked", ""]
    if run is None:
        lines += [
            "`coqc` was not on `PATH` when this site was built, so the Coq development was "
            "**not checked** here and no theorem is listed as proven. Install Coq "
            f"(`{formal.INSTALL_HINT}`) and rebuild; CI does. The declared theorems are "
            "listed, unchecked, at the end of [the derivations](derivations.md).",
            "",
        ]
        return "\n".join(lines)
    data = run.to_json()
    theorems = data["theorems"]
    passed = sum(t["passed"] for t in theorems)
    verdict = "all passed" if data["passed"] else "**FAILED**"
    lines += [
        "Generated while this site was built from what `viewinv verify --formal --json` "
        "reports (its `formal` object, computed by `viewinv.proofs.formal.run_formal`): "
        f"{data['checked_by']} compiled the {len(data['files'])} files of `proofs/coq/` "
        f"in {data['seconds']:.0f} s and `Print Assumptions` audited each theorem: "
        f"{passed} of {len(theorems)} theorems passed, {verdict}. "
        "[Formal proofs (Coq)](../formal.md) says what is proven and how it differs from the "
        "computer-algebra claims.",
        "",
        "| theorem | statement | equations | checked |",
        "|---|---|---|---|",
    ]
    for t in theorems:
        lines.append(
            f"| `{t['name']}` (`{t['file']}`) | {_cell(t['statement'])} "
            f"| {_cell(t['equations'])} | {_verdict(t)} |"
        )
    lines += ["", "The only axioms accepted (Coq's real numbers are built on them):", ""]
    lines += [f"* `{a}`" for a in data["allowed_axioms"]]
    lines += ["", "| file | compiled | seconds |", "|---|---|---:|"]
    lines += [
        f"| `proofs/coq/{f['file']}` | {'yes' if f['passed'] else 'NO: ' + _cell(f['message'])} "
        f"| {f['seconds']:.1f} |"
        for f in data["files"]
    ]
    if data["findings"]:
        lines += ["", "Forbidden words found (the check fails):", ""]
        lines += [f"* `{_cell(f)}`" for f in data["findings"]]
    lines.append("")
    return "\n".join(lines)


def check_coq() -> formal.FormalRun | None:
    """Run the formal check, or ``None`` when coqc is absent (an error under CI)."""
    try:
        run = formal.run_formal()
    except formal.CoqNotFoundError:
        if _in_ci():
            raise ExtensionError(
                f"coqc is not on PATH: CI builds the Coq theorems page ({formal.INSTALL_HINT})"
            ) from None
        logger.info("coqc not found: the Coq theorems page says they were not checked")
        return None
    if not run.passed:
        logger.warning("the Coq development did not pass `viewinv verify --formal`")
    return run


DERIVATIONS_INTRO = (
    "Generated by `viewinv derive --out docs --tex` from the claim modules of `viewinv.proofs` "
    "(the same computation as `viewinv verify`) and committed as `docs/derivations.md` and "
    "`docs/derivations.tex`; a test fails if the committed copy drifts from what the code "
    "computes. This page includes the Markdown as it is committed."
)


def derivations_download(target: Path = GENERATED) -> str:
    """Compile derivations.tex to a PDF in ``target`` when pdflatex exists; says which was done."""
    pdflatex = shutil.which("pdflatex")
    if pdflatex is None:
        if _in_ci():
            raise ExtensionError("pdflatex is not on PATH: CI links the compiled derivations")
        return (
            "`pdflatex` was not on `PATH` when this site was built, so no PDF was made: "
            "{download}`derivations.tex <../derivations.tex>` is the LaTeX source "
            "(`viewinv derive --pdf` compiles it)."
        )
    target.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="viewinv-docs-tex-") as tmp:
        shutil.copyfile(DOCS / "derivations.tex", Path(tmp) / "derivations.tex")
        for _ in range(2):
            subprocess.run(
                [pdflatex, "-interaction=nonstopmode", "-halt-on-error", "derivations.tex"],
                cwd=tmp,
                capture_output=True,
                check=True,
                timeout=PDFLATEX_TIMEOUT,
            )
        shutil.copyfile(Path(tmp) / "derivations.pdf", target / "derivations.pdf")
    return (
        "The same derivations typeset: {download}`derivations.pdf <derivations.pdf>`, compiled "
        "with pdflatex from the committed `docs/derivations.tex` while this site was built."
    )


def derivations_page(download: str) -> str:
    """The derivations page: what it is, the PDF (or the .tex), and the committed Markdown."""
    return (
        f"# Derivations\n\n{DERIVATIONS_INTRO}\n\n{download}\n\n"
        "```{include} ../derivations.md\n:heading-offset: 1\n```\n"
    )


@cache
def attribute_docs(package: str) -> dict[str, list[str]]:
    """The attribute docstrings (``#:`` or a string under the assignment) of a package's modules."""
    found: dict[str, list[str]] = {}
    root = importlib.import_module(package)
    modules = [package] + [m.name for m in pkgutil.iter_modules(root.__path__, package + ".")]
    for module in modules:
        for (scope, name), lines in ModuleAnalyzer.for_module(module).find_attr_docs().items():
            if not scope:
                found.setdefault(name, lines)
    return found


def constant_docstring(app, what, name, obj, options, lines) -> None:
    """``autodoc-process-docstring``: a re-exported constant's own docstring, not its type's."""
    package, _, attribute = name.rpartition(".")
    if what == "data" and package in ("viewinv.numeric", "viewinv.symbolic", "viewinv.proofs"):
        doc = attribute_docs(package).get(attribute)
        if doc is None:
            logger.warning(f"{name}: no docstring where it is defined")
            return
        lines[:] = list(doc)


def generate(app) -> None:
    """``builder-inited``: write every generated page before Sphinx reads the sources."""
    copy_notebooks()
    _write(GENERATED / "coq-theorems.md", coq_page(check_coq()))
    _write(GENERATED / "derivations.md", derivations_page(derivations_download()))


def setup(app):
    app.connect("builder-inited", generate)
    app.connect("autodoc-process-docstring", constant_docstring)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
