"""The committed derivations in docs/ are what ``viewinv derive`` generates today."""

from pathlib import Path

import pytest

from viewinv.cli import main
from viewinv.commands.derive import MARKDOWN_NAME, TEX_NAME
from viewinv.proofs import DEFAULT_MAX_POINTS, run_all
from viewinv.proofs.document import render_markdown

DOCS = Path(__file__).resolve().parent.parent / "docs"
REGENERATE = "viewinv derive --out docs --tex"


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    out = tmp_path_factory.mktemp("derive")
    assert main(["derive", "--out", str(out), "--tex"]) == 0
    return out


@pytest.mark.parametrize("name", [MARKDOWN_NAME, TEX_NAME])
def test_committed_derivations_match_a_fresh_run(regenerated, name):
    fresh = (regenerated / name).read_text(encoding="utf-8")
    committed = (DOCS / name).read_text(encoding="utf-8")
    assert fresh == committed, f"docs/{name} is out of date: run `{REGENERATE}`"


def test_document_depends_on_the_settings(regenerated):
    # The drift test can fail: other settings give another text.

    committed = (DOCS / MARKDOWN_NAME).read_text(encoding="utf-8")
    assert f"viewinv derive --max-points {DEFAULT_MAX_POINTS}" in committed
    assert render_markdown(run_all(2).certificates, 2) != committed


def test_derive_writes_only_markdown_without_tex(tmp_path, capsys):
    assert main(["derive", "--out", str(tmp_path), "--max-points", "1"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [MARKDOWN_NAME]
    assert capsys.readouterr().out.strip() == str(tmp_path / MARKDOWN_NAME)
