"""Execute every teaching notebook (the jupytext ``.py`` sources in notebooks/), small sizes.

Each notebook is read with jupytext and run cell by cell in a fresh
``python3`` kernel by nbclient, with ``VIEWINV_FAST=1`` (small sizes) and
the non-interactive Agg backend; a cell that raises, including a notebook's
closing ``assert``, fails the test.
"""

import ast
from pathlib import Path

import pytest

jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("matplotlib")

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("[0-9]*.py"))
CELL_TIMEOUT = 120  # seconds for one cell; the whole suite of notebooks takes well under a minute

REQUIRED_TOPICS = (
    "counting_invariants",
    "clocking_angle",
    "train",
    "runway",
    "interstellar",
    "ambiguity",
    "generation",
)


def test_every_topic_has_a_notebook():
    stems = [p.stem for p in NOTEBOOKS]
    for topic in REQUIRED_TOPICS:
        assert any(topic in s for s in stems), f"no notebook on {topic} in {stems}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_ends_with_an_assert(path):
    notebook = jupytext.read(path)
    code = [c for c in notebook.cells if c.cell_type == "code"]
    last = ast.parse(code[-1].source)
    assert any(isinstance(node, ast.Assert) for node in last.body), path.name


@pytest.mark.notebooks
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs(path, monkeypatch):
    monkeypatch.setenv("VIEWINV_FAST", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    notebook = jupytext.read(path)
    client = nbclient.NotebookClient(
        notebook,
        kernel_name="python3",
        timeout=CELL_TIMEOUT,
        resources={"metadata": {"path": str(NOTEBOOK_DIR)}},
    )
    client.execute()
    outputs = [o for c in notebook.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
