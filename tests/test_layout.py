"""The layout table (docs/layout.md), the installed packages and the layering contracts agree.

The contracts themselves are checked by import-linter (``.ci/lint-imports``,
run by CI); these tests make sure nothing escapes them: every package that
installs is named by a layer, and every top-level folder of the repository
is described in the layout table (and nothing else is).
"""

import re
import subprocess
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def _layout_folders() -> set[str]:
    text = (ROOT / "docs" / "layout.md").read_text()
    section = text.split("# Layout\n", 1)[1].split("\n# ", 1)[0]
    return set(re.findall(r"^\| `([^`]+)/` \|", section, flags=re.MULTILINE))


def _tracked_top_folders() -> set[str]:
    try:
        out = subprocess.run(
            ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: the tracked folders are unknown")
    return {p.split("/", 1)[0] for p in out.splitlines() if "/" in p} - {".ci"}


def test_readme_layout_table_lists_exactly_the_top_level_folders():
    # src/viewinv is listed by its full path; the tree has src/ at the top.
    listed = {f.split("/", 1)[0] for f in _layout_folders()}
    assert listed == _tracked_top_folders()


def test_every_installed_package_sits_in_a_layer():
    layers = next(
        c["layers"] for c in PYPROJECT["tool"]["importlinter"]["contracts"] if c["type"] == "layers"
    )
    named = {m.strip() for layer in layers for m in layer.split("|")}
    packages = set(PYPROJECT["tool"]["setuptools"]["packages"]) - {"viewinv"}
    top = {p for p in packages if p.count(".") == 1}
    assert top <= named, f"packages outside every layer: {sorted(top - named)}"
    assert "viewinv.errors" in named and "viewinv.cli" in named


def test_package_dirs_are_the_layout_folders():
    package_dir = PYPROJECT["tool"]["setuptools"]["package-dir"]
    assert {d.rstrip("/") for d in package_dir.values()} <= _layout_folders() | {"src/viewinv"}


def test_every_path_contributing_names_exists():
    text = (ROOT / "CONTRIBUTING.md").read_text()
    paths = set(re.findall(r"`((?:[\w.]+/)+[\w.*<>]*)`", text))
    assert len(paths) > 20, "the table of where each concept lives went missing"
    missing = []
    for path in sorted(paths):
        pattern = re.sub(r"<[^>]+>", "*", path).rstrip("/")
        if not list(ROOT.glob(pattern)):
            missing.append(path)
    assert not missing, f"CONTRIBUTING.md names paths that do not exist: {missing}"
