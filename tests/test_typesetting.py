"""The derivations document is typeset: flags keep their two hyphens, and prose carries no
unset mathematics (``^``, ``_hat``, Greek names spelt in ASCII) outside math mode.

The committed ``docs/`` copies are what ``viewinv derive`` writes (tests/test_derive_drift.py),
so checking them checks the renderer; the checker itself is tested on bad samples first."""

import re
from pathlib import Path

import pytest

from viewinv.cli import build_parser
from viewinv.commands.derive import MARKDOWN_NAME, TEX_NAME
from viewinv.proofs.formal import formal_markdown, formal_tex

DOCS = Path(__file__).resolve().parent.parent / "docs"

GREEK_WORDS = re.compile(
    r"\b(alpha|beta|gamma|delta|epsilon|eta|theta|kappa|lambda|mu|nu|xi|pi|rho|sigma|tau|"
    r"phi|chi|psi|omega|Gamma|Delta|Theta|Lambda|Sigma|Phi|Psi|Omega)\b"
)
_FLAG_WORD = r"[a-z][a-z]*(?:-[a-z]+)*"


def _strip_braced(text: str, command: str) -> str:
    """``text`` without every ``command{...}`` (nested braces allowed)."""
    out, k = [], 0
    while (start := text.find(command + "{", k)) != -1:
        out.append(text[k:start])
        depth, j = 0, start + len(command)
        while j < len(text):
            depth += {"{": 1, "}": -1}.get(text[j], 0) if text[j - 1] != "\\" else 0
            j += 1
            if depth == 0:
                break
        k = j
    return "".join(out) + text[k:]


def tex_prose(tex: str) -> str:
    """The text-mode prose of a LaTeX document: no preamble, maths or typewriter code."""
    body = tex.split(r"\begin{document}", 1)[-1]
    body = re.sub(
        r"\\\[.*?\\\]|\\begin\{(gather\*|align\*|equation\*?)\}.*?\\end\{\1\}",
        " ",
        body,
        flags=re.S,
    )
    body = re.sub(r"(?<!\\)\$[^$]*(?<!\\)\$", " ", body)
    return _strip_braced(body, r"\texttt")


def markdown_prose(md: str) -> str:
    """The prose of a Markdown document: no code spans or maths."""
    md = re.sub(r"\$\$.*?\$\$", " ", md, flags=re.S)
    md = re.sub(r"`[^`]*`", " ", md)
    return re.sub(r"\$[^$\n]*\$", " ", md)


def tex_problems(tex: str) -> list[str]:
    """What is printed wrongly in a LaTeX document (empty when all is well)."""
    problems = []
    if m := re.search(rf"(?<!\{{\}})--{_FLAG_WORD}", tex):
        problems.append(f"flag printed with an en dash: {m[0]!r}")
    if m := re.search(rf"\$-+\${_FLAG_WORD}", tex):
        problems.append(f"flag printed as minus signs: {m[0]!r}")
    problems += _prose_problems(tex_prose(tex), single_dash=True)
    return problems


def markdown_problems(md: str) -> list[str]:
    """The same for a Markdown document (flags belong in code spans)."""
    problems = []
    prose = markdown_prose(md)
    if m := re.search(rf"(?<![\w-])--{_FLAG_WORD}", prose):
        problems.append(f"flag outside code: {m[0]!r}")
    return problems + _prose_problems(prose, single_dash=False)


def _prose_problems(prose: str, *, single_dash: bool) -> list[str]:
    problems = []
    if m := re.search(r"\^|\\textasciicircum", prose):
        problems.append(f"a caret in prose: {prose[max(0, m.start() - 30) : m.end() + 10]!r}")
    if m := re.search(r"\\?_hat\b", prose):
        problems.append(f"_hat in prose: {prose[max(0, m.start() - 30) : m.end()]!r}")
    if m := GREEK_WORDS.search(prose):
        problems.append(f"Greek in ASCII in prose: {m[0]!r}")
    return problems


def long_options() -> set[str]:
    """Every long option of every ``viewinv`` command, without its hyphens."""
    parser = build_parser()
    actions = list(parser._actions)
    for action in parser._actions:
        for sub in getattr(action, "choices", None) or {}:
            if isinstance(action.choices, dict):
                actions += action.choices[sub]._actions
    return {o[2:] for a in actions for o in a.option_strings if o.startswith("--")}


def one_dash_flags(text: str, options: set[str]) -> list[str]:
    """Options printed with a single hyphen (``-max-points``), in any part of the text."""
    names = "|".join(sorted(map(re.escape, options), key=len, reverse=True))
    return re.findall(rf"(?<![-{{}}\w])-(?:{names})\b", text)


# -- the checker can fail -------------------------------------------------


@pytest.mark.parametrize(
    ("tex", "problem"),
    [
        (r"\begin{document} viewinv verify $--$formal", "minus signs"),
        (r"\begin{document} \texttt{viewinv derive --max-points 50}", "en dash"),
        (r"\begin{document} with H\textasciicircum{}-1 applied", "caret"),
        (r"\begin{document} cost(r\_hat) is", "_hat"),
        (r"\begin{document} a point (cos theta, sin theta)", "Greek"),
    ],
)
def test_the_tex_checker_finds_each_problem(tex, problem):
    assert any(problem in p for p in tex_problems(tex)), tex_problems(tex)


def test_the_checkers_accept_typeset_text_and_find_one_dash_flags():
    good = r"\begin{document} \texttt{viewinv verify -{}-formal}, $\hat{r}$, $\theta$ and $H^{-1}$"
    assert tex_problems(good) == []
    options = long_options()
    assert {"formal", "max-points", "tex"} <= options
    assert one_dash_flags(r"\texttt{viewinv derive -max-points 50}", options) == ["-max-points"]
    assert one_dash_flags(r"\texttt{viewinv derive -{}-max-points 50} = -d/dz", options) == []
    assert markdown_problems("run `viewinv verify --formal`; $\\rho^2$") == []
    assert markdown_problems("run viewinv verify --formal") != []
    assert markdown_problems("H^-1 and r_hat and rho") != []


# -- the documents --------------------------------------------------------


def test_the_committed_tex_is_typeset():
    tex = (DOCS / TEX_NAME).read_text(encoding="utf-8")
    assert tex_problems(tex) == []
    assert one_dash_flags(tex, long_options()) == []
    assert r"\texttt{viewinv derive -{}-max-points" in tex


def test_the_committed_markdown_is_typeset():
    md = (DOCS / MARKDOWN_NAME).read_text(encoding="utf-8")
    assert markdown_problems(md) == []
    assert one_dash_flags(md, long_options()) == []


def test_the_formal_section_names_theorems_and_files_in_code():
    tex = "\n".join(formal_tex())
    assert r"\texttt{dlt\_exact}" in tex and r"\texttt{proofs/coq/DLT.v}" in tex
    assert r"\texttt{viewinv verify -{}-formal}" in tex and "$H^{-1}$" in tex
    assert tex_problems(r"\begin{document}" + tex) == []
    md = "\n".join(formal_markdown())
    assert "| `dlt_exact` |" in md and "`viewinv verify --formal`" in md
    assert markdown_problems(md) == []
