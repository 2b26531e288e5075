"""Every example of README.md and of the documentation pages runs, with sybil, as shown.

The documents are README.md and every Markdown page of the site under docs/
(``docs/**/*.md``, not the build or the generated pages); the same rules hold
for all of them.  What is run, block by block (fenced code blocks, by their
language):

* ```` ```python ````: run as it stands in a fresh namespace (so each block is
  self-contained, as a reader pastes it), from the repository root.  When a
  ```` ```text ```` block follows it directly, that block is the expected
  output: what the code prints is compared with it.
* ```` ```console ````: each ``$ command`` line (a trailing backslash continues
  it on the next line) is run from the repository root with this interpreter
  (``viewinv ...`` as ``python -m viewinv ...``), must exit 0, and what it
  prints (stdout then stderr) is compared with the lines under it.
* ```` ```toml ````: loaded as a scenario file of ``viewinv count``.
* ```` ```bash ````: installation and interactive commands (pip, jupyter, a
  synopsis); shown, not run.  A ``$ `` prompt in a bash or text block is an
  error: write it as ``console`` so that it is run.
* ```` ```{directive} ````: a MyST directive of the site (a table of contents,
  an included file, an API entry); built by Sphinx, not run here.

Expected output is compared line by line, exactly (trailing spaces ignored),
except for two elision markers, and only where they are written:

* a line that is exactly ``...`` stands for any number of lines (also none);
* ``<...>`` inside a line stands for any text within that line (timings).
"""

import contextlib
import difflib
import io
import os
import re
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from sybil import Region, Sybil
from sybil.parsers.markdown import CodeBlockParser
from sybil.parsers.markdown.lexers import FencedCodeBlockLexer

from viewinv.symbolic.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
#: The documents whose examples run: the README and the site's own Markdown pages.
DOCUMENT_PATHS = [
    README,
    *sorted(p for p in DOCS.rglob("*.md") if not p.relative_to(DOCS).parts[0].startswith("_")),
]

#: A line of expected output standing for any number of lines.
ELIDED_LINES = "..."
#: Inside a line of expected output, any text up to the rest of the line.
ELIDED_TEXT = "<...>"
#: Languages of the README's fenced blocks, and whether they are run.
LANGUAGES = {"python": True, "console": True, "toml": True, "text": False, "bash": False}
#: A MyST directive (```{toctree}, ```{include}, ...): Sphinx builds it, it is not run.
DIRECTIVE = re.compile(r"^\{[a-z][a-z-]*\}(?:\s|$)")
#: Seconds any one console command may take before the test fails.
COMMAND_TIMEOUT = 600


def output_pattern(expected: str) -> re.Pattern:
    """The regular expression of an expected output with its elision markers."""
    parts = []
    for line in expected.rstrip("\n").split("\n"):
        line = line.rstrip()
        if line == ELIDED_LINES:
            parts.append(r"(?:[^\n]*\n)*?")
        else:
            pieces = (re.escape(piece) for piece in line.split(ELIDED_TEXT))
            parts.append("[^\n]*?".join(pieces) + r"\n")
    return re.compile("".join(parts))


def _normalised(text: str) -> str:
    lines = [line.rstrip() for line in text.rstrip("\n").split("\n")]
    return "\n".join(lines) + "\n"


def mismatch(expected: str, actual: str) -> str | None:
    """``None`` when ``actual`` matches ``expected``; else a diff, for the failure message."""
    actual = _normalised(actual)
    if output_pattern(expected).fullmatch(actual):
        return None
    diff = difflib.unified_diff(
        _normalised(expected).splitlines(),
        actual.splitlines(),
        "document (expected)",
        "printed",
        lineterm="",
    )
    return "output differs from the document:\n" + "\n".join(diff)


def console_session(source: str) -> list[tuple[str, str]]:
    """``(command, expected output)`` pairs of a console block."""
    session: list[tuple[list[str], list[str]]] = []
    continued = False
    for line in source.rstrip("\n").split("\n"):
        if continued:
            session[-1][0].append(line.strip())
        elif line.startswith("$ "):
            session.append(([line[2:]], []))
        elif session:
            session[-1][1].append(line)
        else:
            raise ValueError(f"console block does not start with a '$ ' prompt: {line!r}")
        continued = line.endswith("\\")
    return [
        (" ".join(part.rstrip("\\").strip() for part in cmd), "\n".join(out))
        for cmd, out in session
    ]


def _argv(command: str) -> list[str]:
    argv = shlex.split(command)
    if argv[0] == "viewinv":
        return [sys.executable, "-m", "viewinv", *argv[1:]]
    if argv[0] == "python":
        return [sys.executable, *argv[1:]]
    return argv


def evaluate_console(example) -> str | None:
    for command, expected in console_session(example.parsed):
        done = subprocess.run(
            _argv(command),
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=COMMAND_TIMEOUT,
            env={**os.environ, "MPLBACKEND": "Agg"},
        )
        if done.returncode != 0:
            return f"`{command}` exited {done.returncode}:\n{done.stdout}{done.stderr}"
        problem = mismatch(expected, done.stdout + done.stderr)
        if problem:
            return f"`{command}`: {problem}"
    return None


def python_with_output(document) -> list[Region]:
    """Regions of ```python blocks, each with the ```text block right after it, if any."""
    blocks = [
        r
        for r in FencedCodeBlockLexer(".+", mapping={"language": "language", "source": "source"})(
            document
        )
        if r.lexemes["language"] in ("python", "text")
    ]
    regions = []
    for k, block in enumerate(blocks):
        if block.lexemes["language"] != "python":
            continue
        output = blocks[k + 1] if k + 1 < len(blocks) else None
        follows = output is not None and output.lexemes["language"] == "text"
        if follows and document.text[block.end : output.start].strip():
            follows = False
        end = output.end if follows else block.end
        expected = str(output.lexemes["source"]) if follows else None
        source = str(block.lexemes["source"])
        line = document.text.count("\n", 0, block.start) + 2
        regions.append(
            Region(block.start, end, (source, expected, line, document.path), evaluate_python)
        )
    return regions


def evaluate_python(example) -> str | None:
    source, expected, line, path = example.parsed
    code = compile("\n" * (line - 1) + source, str(path), "exec")
    printed = io.StringIO()
    cwd = Path.cwd()
    try:
        os.chdir(ROOT)
        with contextlib.redirect_stdout(printed):
            exec(code, {"__name__": "__readme__"})
    finally:
        os.chdir(cwd)
    return None if expected is None else mismatch(expected, printed.getvalue())


def evaluate_toml(example) -> str | None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "readme.toml"
        path.write_text(str(example.parsed), encoding="utf-8")
        load_scenario(path)
    return None


SYBIL = Sybil(
    parsers=[
        python_with_output,
        CodeBlockParser("console", evaluate_console),
        CodeBlockParser("toml", evaluate_toml),
    ]
)
DOCUMENTS = {path.relative_to(ROOT).as_posix(): SYBIL.parse(path) for path in DOCUMENT_PATHS}
EXAMPLES = [(name, example) for name, document in DOCUMENTS.items() for example in document]


@pytest.mark.parametrize(
    "example", [e for _, e in EXAMPLES], ids=[f"{name} line {e.line}" for name, e in EXAMPLES]
)
def test_readme_example(example):
    example.evaluate()


def _fenced_blocks(document) -> list[tuple[int, str, str]]:
    lexer = FencedCodeBlockLexer(".*", mapping={"language": "language", "source": "source"})
    return [
        (
            document.text.count("\n", 0, r.start) + 1,
            r.lexemes["language"],
            str(r.lexemes["source"]),
        )
        for r in lexer(document)
    ]


def _runs(language: str) -> bool:
    """Whether a block of ``language`` is run (KeyError for an unknown one)."""
    return False if DIRECTIVE.match(language) else LANGUAGES[language]


def test_the_readme_and_the_site_pages_are_read():
    assert "README.md" in DOCUMENTS
    for page in ("getting-started", "verify", "count", "invariants", "locate", "demo"):
        assert f"docs/{page}.md" in DOCUMENTS


@pytest.mark.parametrize("name", list(DOCUMENTS))
def test_every_block_is_of_a_known_kind_and_every_runnable_one_is_run(name):
    document = DOCUMENTS[name]
    blocks = _fenced_blocks(document)
    unknown = [
        (line, lang)
        for line, lang, _ in blocks
        if lang not in LANGUAGES and not DIRECTIVE.match(lang)
    ]
    assert unknown == [], f"{name}: blocks of unknown language (add them to LANGUAGES): {unknown}"
    prompts = [
        line
        for line, lang, source in blocks
        if not _runs(lang) and any(s.startswith("$ ") for s in source.splitlines())
    ]
    assert prompts == [], f"{name}: shell prompts outside console blocks, never run: {prompts}"
    runnable = [line for line, lang, _ in blocks if _runs(lang)]
    assert [e.line for e in document] == runnable


def test_the_readme_has_examples():
    assert _fenced_blocks(DOCUMENTS["README.md"]), "no fenced blocks found in README.md"


@pytest.mark.parametrize("name", list(DOCUMENTS))
def test_text_blocks_are_outputs_of_python_blocks(name):
    blocks = _fenced_blocks(DOCUMENTS[name])
    orphans = [
        line
        for k, (line, lang, _) in enumerate(blocks)
        if lang == "text" and (k == 0 or blocks[k - 1][1] != "python")
    ]
    assert orphans == [], f"text blocks that are not a python block's output: lines {orphans}"


# -- the comparison itself can fail ----------------------------------------

SHOWN = "invariants    4   certified\nseconds       <...>\n"


@pytest.mark.parametrize(
    ("expected", "actual", "matches"),
    [
        (SHOWN, "invariants    4   certified\nseconds       0.070\n", True),
        (SHOWN, "invariants    4   certified  \nseconds       12.5\n", True),
        (SHOWN, "invariants    5   certified\nseconds       0.070\n", False),
        (SHOWN, "invariants    4   certified\n", False),
        (SHOWN, "invariants    4   certified\nseconds       1\nextra\n", False),
        ("a\n...\nz\n", "a\nz\n", True),
        ("a\n...\nz\n", "a\nb\nc\nz\n", True),
        ("a\n...\nz\n", "a\nb\nc\n", False),
        ("a <...> c\n", "a b\nc\n", False),
        ("x = 1\n", "x = 2\n", False),
        ("x = 1\n", "x = 1\n\n\n", True),
    ],
)
def test_output_comparison(expected, actual, matches):
    assert (mismatch(expected, actual) is None) is matches


def test_console_session_splits_commands_and_outputs():
    block = "$ viewinv locate --a 1 \\\n      --b 2\nout 1\n...\n$ viewinv count line\nout 2\n"
    assert console_session(block) == [
        ("viewinv locate --a 1 --b 2", "out 1\n..."),
        ("viewinv count line", "out 2"),
    ]
