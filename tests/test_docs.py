"""The documentation site's sources: the API pages cover ``__all__``, the generated pages say what was done.

The site itself is built by ``sphinx-build -W -b html docs docs/_build/html``
(CI does, warnings as errors) and opened in a browser by
``tests/test_docs_browser.py``; these tests need neither Sphinx nor a browser.
"""

import importlib
import re
import sys
from pathlib import Path

import pytest

from viewinv.proofs import formal

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
AUTODOC = re.compile(r"^\.\. auto(?:function|class|data):: (viewinv[\w.]*)\.(\w+)$", re.MULTILINE)


@pytest.fixture
def viewinv_docs():
    """The site's extension (docs/_ext/viewinv_docs.py); it needs Sphinx, the [docs] extra."""
    pytest.importorskip("sphinx", reason="needs Sphinx (the [docs] extra)")
    sys.path.insert(0, str(DOCS / "_ext"))
    try:
        return importlib.import_module("viewinv_docs")
    finally:
        sys.path.remove(str(DOCS / "_ext"))


API_PAGES = {
    "numeric.md": ["viewinv.numeric"],
    "symbolic.md": ["viewinv.symbolic"],
    "proofs.md": ["viewinv.proofs", "viewinv.proofs.formal"],
}


@pytest.mark.parametrize("page", list(API_PAGES))
def test_the_api_page_documents_exactly_all_of_its_modules(page):
    entries = AUTODOC.findall((DOCS / "api" / page).read_text(encoding="utf-8"))
    expected = [
        (module, name)
        for module in API_PAGES[page]
        for name in importlib.import_module(module).__all__
    ]
    assert entries == expected


def test_every_api_page_is_checked():
    assert sorted(p.name for p in (DOCS / "api").glob("*.md")) == sorted([*API_PAGES, "index.md"])


def test_every_page_is_in_a_table_of_contents():
    index = (DOCS / "index.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"^([\w/-]+)$", index, re.MULTILINE))
    pages = {p.relative_to(DOCS).with_suffix("").as_posix() for p in DOCS.glob("*.md")}
    pages -= {"index", "derivations"}  # derivations.md is included by the generated page
    assert pages <= listed, pages - listed
    assert {"_generated/derivations", "_generated/coq-theorems", "api/index"} <= listed


def test_every_notebook_is_copied_with_a_note(viewinv_docs, tmp_path, monkeypatch):
    monkeypatch.delenv("VIEWINV_FAST", raising=False)
    copies = viewinv_docs.copy_notebooks(tmp_path)
    sources = sorted((ROOT / "notebooks").glob("[0-9]*.py"))
    assert [c.name for c in copies] == [s.name for s in sources]
    notebook = viewinv_docs.jupytext.read(copies[0])
    assert notebook.cells[1].source.startswith("```{note}\nExecuted at full size")
    source = viewinv_docs.jupytext.read(sources[0])
    cells = [(c.cell_type, c.source) for c in notebook.cells]
    assert cells[:1] + cells[2:] == [(c.cell_type, c.source) for c in source.cells]
    monkeypatch.setenv("VIEWINV_FAST", "1")
    assert "with `VIEWINV_FAST=1`" in viewinv_docs.note_cell(sources[0].name)


def _run(passed: bool) -> formal.FormalRun:
    theorem = formal.THEOREMS[0]
    axioms = ("ClassicalDedekindReals.sig_not_dec",) if passed else ("Classical_Prop.classic",)
    return formal.FormalRun(
        coq_version="8.20.1",
        files=(formal.FileResult(theorem.file, 1.5, True),),
        theorems=(formal.TheoremResult(theorem, 1.5, axioms, "Axioms: ..."),),
        findings=(),
        seconds=2.0,
    )


def test_the_coq_page_is_the_formal_runs_result(viewinv_docs):
    page = viewinv_docs.coq_page(_run(passed=True))
    name = formal.THEOREMS[0].name
    assert "Coq 8.20.1 compiled the 1 files" in page
    assert "1 of 1 theorems passed, all passed" in page
    assert re.search(rf"^\| `{name}` \(`.*\| passed, 1 of the accepted axioms \|$", page, re.M)
    failed = viewinv_docs.coq_page(_run(passed=False))
    assert "0 of 1 theorems passed, **FAILED**" in failed
    assert "| FAILED: rests on `Classical_Prop.classic` |" in failed


def test_without_coqc_the_coq_page_says_nothing_was_checked(viewinv_docs):
    page = viewinv_docs.coq_page(None)
    assert "**not checked**" in page
    assert "passed" not in page


def test_without_coqc_the_build_fails_under_ci(viewinv_docs, monkeypatch):
    def absent():
        raise formal.CoqNotFoundError("coqc not found")

    monkeypatch.setattr(viewinv_docs.formal, "run_formal", absent)
    monkeypatch.setenv("CI", "false")
    assert viewinv_docs.check_coq() is None
    monkeypatch.setenv("CI", "true")
    with pytest.raises(viewinv_docs.ExtensionError, match="coqc is not on PATH"):
        viewinv_docs.check_coq()


def test_without_pdflatex_the_derivations_page_links_the_tex(viewinv_docs, monkeypatch, tmp_path):
    monkeypatch.setattr(viewinv_docs.shutil, "which", lambda name: None)
    monkeypatch.setenv("CI", "false")
    text = viewinv_docs.derivations_download(tmp_path)
    assert "no PDF was made" in text
    assert "{download}`derivations.tex <../derivations.tex>`" in text
    page = viewinv_docs.derivations_page(text)
    assert page.startswith("# Derivations\n")
    assert "```{include} ../derivations.md\n:heading-offset: 1\n```" in page
    monkeypatch.setenv("CI", "true")
    with pytest.raises(viewinv_docs.ExtensionError, match="pdflatex"):
        viewinv_docs.derivations_download(tmp_path)
