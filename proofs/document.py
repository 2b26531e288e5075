"""The derivations document, rendered from certificates (``viewinv derive``).

Two renderings of the same content: Markdown with LaTeX math
(:func:`render_markdown`, GitHub's ``$...$`` and ``$$...$$``) and a standalone
LaTeX article (:func:`render_tex`).  The certificates' prose is plain text in
the notation ``viewinv verify`` prints (``n <= d``, ``D_1``, ``d/dr``);
:mod:`viewinv.proofs.notation` typesets its mathematics for both.  Both are pure functions of the certificates' exact
fields: timings and the floating-point illustrations are left out, so the
text is the same on every run with the same settings (the drift test
regenerates it and compares with the committed ``docs/`` copy).
"""

import re
from collections.abc import Sequence

from .certificate import Certificate, Check, Table
from .formal import formal_markdown, formal_tex
from .notation import prose2markdown, prose2tex, tex_escape, tex_verbatim

__all__ = ["render_markdown", "render_tex"]

_TITLE = "Derivations of the view invariants for an observer on a line"
_PAPER = (
    'McKee, Derksen and Christian, "View Invariants for Three-Dimensional Points with '
    'Constrained Observer Motion", J. Guidance, Control, and Dynamics (2022), '
    "doi:10.2514/1.G006793"
)


def _cell(value) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    return str(value)


def _intro(max_points: int) -> list[list[tuple[str, str]]]:
    """The opening paragraphs, as segments ``(text, kind)``: prose, code or a citation."""
    return [
        [
            ("Every formula, rank and table below was computed by ", "prose"),
            (f"viewinv derive --max-points {max_points}", "code"),
            (" with the claim modules of ", "prose"),
            ("viewinv.proofs", "code"),
            (" (the same computation as ", "prose"),
            ("viewinv verify", "code"),
            ("); equation numbers refer to ", "prose"),
            (_PAPER, "cite"),
            (".", "prose"),
        ],
        [
            (
                "Identities are exact (rational functions reduced with python-flint), ranks are "
                "over the fraction field or at explicit integer points modulo the recorded prime, "
                "and nothing here is edited by hand: regenerate it instead.",
                "prose",
            )
        ],
    ]


# -- Markdown -------------------------------------------------------------


def _md_check(check: Check) -> list[str]:
    mark = "passed" if check.passed else "FAILED"
    lines = [f"- **{prose2markdown(check.name)}** ({check.equation}; {mark}): `{check.evidence}`"]
    if check.latex:
        lines += ["", "  $$", f"  {check.latex}", "  $$"]
    return lines


def _md_table(table: Table) -> list[str]:
    lines = [f"**{prose2markdown(table.title)}**", ""]
    lines.append("| " + " | ".join(prose2markdown(c) for c in table.columns) + " |")
    lines.append("|" + "|".join("---" for _ in table.columns) + "|")
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in table.rows]
    return lines


def _md_certificate(cert: Certificate) -> list[str]:
    lines = [
        f"## Claim {cert.number}: {prose2markdown(cert.title)} ({cert.equations})",
        "",
        f"**Claim.** {prose2markdown(cert.claim)}",
        "",
        f"**Method.** {prose2markdown(cert.method)}",
        "",
    ]
    if cert.argument:
        lines += ["**Argument.**", ""]
        for k, paragraph in enumerate(cert.argument, 1):
            lines += [f"{k}. {prose2markdown(paragraph)}"]
        lines.append("")
    lines += ["**Checks.**", ""]
    for check in cert.checks:
        lines += _md_check(check)
    lines.append("")
    for table in cert.tables:
        lines += [*_md_table(table), ""]
    verdict = "passed" if cert.passed else "FAILED"
    lines += [
        f"**Result:** {verdict} ({sum(c.passed for c in cert.checks)}/{len(cert.checks)} checks).",
        "",
    ]
    return lines


def render_markdown(certificates: Sequence[Certificate], max_points: int) -> str:
    """The derivations as Markdown with ``$$ ... $$`` LaTeX math."""
    lines = [f"# {_TITLE}", ""]
    for paragraph in _intro(max_points):
        lines += ["".join(f"`{t}`" if kind == "code" else t for t, kind in paragraph), ""]
    lines += ["| claim | equations | result |", "|---|---|---|"]
    lines += [
        f"| {c.number}. {prose2markdown(c.title)} | {c.equations} | {'passed' if c.passed else 'FAILED'} |"
        for c in certificates
    ]
    lines.append("")
    for cert in certificates:
        lines += _md_certificate(cert)
    lines += formal_markdown()
    return "\n".join(lines).rstrip() + "\n"


# -- LaTeX ----------------------------------------------------------------

#: Packages of texlive-latex-base and texlive-latex-recommended only.
_TEX_PREAMBLE = (
    r"\documentclass[10pt]{article}",
    r"\usepackage[T1]{fontenc}",
    r"\usepackage{lmodern}",
    r"\usepackage[margin=2.5cm]{geometry}",
    r"\usepackage{amsmath,amssymb}",
    r"\usepackage{booktabs,longtable}",
    r"\usepackage{microtype}",
    r"\allowdisplaybreaks",
    r"\frenchspacing",
    r"\setlength{\emergencystretch}{2em}",
    r"\setlength{\LTcapwidth}{\textwidth}",
)


def _tex_text(text: str) -> str:
    """Plain text made safe for LaTeX (code: no mathematics is looked for)."""
    return tex_escape(text)


def _tex_code(text: str) -> str:
    """Computed output in typewriter type, breakable after commas and semicolons."""
    escaped = tex_verbatim(text)
    for sep in (", ", "; "):
        escaped = escaped.replace(sep, sep.rstrip() + r"\allowbreak{} ")
    return rf"\texttt{{{escaped}}}"


def _tex_cell(value) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    text = str(value)
    return _tex_code(text) if "-" in text or "_" in text else prose2tex(text)


def _tex_header(column: str) -> str:
    """A column heading: mathematics typeset, two lines when it has several words."""
    words = re.split(r"(?<!Eq\.) ", column)
    if len(words) < 2 or any(c in column for c in "=+"):
        return prose2tex(column)
    cut = (len(words) + 1) // 2
    top, bottom = (prose2tex(" ".join(w)) for w in (words[:cut], words[cut:]))
    return rf"\begin{{tabular}}[b]{{@{{}}c@{{}}}}{top}\\{bottom}\end{{tabular}}"


def _tex_table(table: Table) -> list[str]:
    numeric = [
        all(isinstance(row[k], int) and not isinstance(row[k], bool) for row in table.rows)
        for k in range(len(table.columns))
    ]
    spec = "".join("r" if n else "l" for n in numeric)
    head = " & ".join(_tex_header(c) for c in table.columns) + r" \\"
    lines = [
        r"{\small",
        r"\setlength{\tabcolsep}{5pt}",
        rf"\begin{{longtable}}{{{spec}}}",
        rf"\caption{{{prose2tex(table.title)}}}\\",
        r"\toprule",
        head,
        r"\midrule",
        r"\endfirsthead",
        r"\toprule",
        head,
        r"\midrule",
        r"\endhead",
        r"\bottomrule",
        r"\endlastfoot",
    ]
    lines += [" & ".join(_tex_cell(v) for v in row) + r" \\" for row in table.rows]
    lines += [r"\end{longtable}", r"}"]
    return lines


#: Characters of LaTeX beyond which a display is set one formula a line.
_LONG_DISPLAY = 300


def _tex_display(latex: str) -> list[str]:
    r"""A display; a long one with several formulas (``a,\quad b``) one formula a line."""
    parts = re.split(r",\\q?quad\s*", latex)
    if len(latex) <= _LONG_DISPLAY or len(parts) == 1:
        return [r"\[", latex, r"\]"]
    return [r"\begin{gather*}", (r",\\" + "\n").join(parts), r"\end{gather*}"]


def _tex_certificate(cert: Certificate) -> list[str]:
    lines = [
        rf"\section*{{Claim {cert.number}: {prose2tex(cert.title)} ({prose2tex(cert.equations)})}}",
        rf"\paragraph{{Claim.}} {prose2tex(cert.claim)}",
        "",
        rf"\paragraph{{Method.}} {prose2tex(cert.method)}",
        "",
    ]
    if cert.argument:
        lines += [r"\paragraph{Argument.}", r"\begin{enumerate}"]
        lines += [rf"\item {prose2tex(p)}" for p in cert.argument]
        lines += [r"\end{enumerate}"]
    lines += [r"\paragraph{Checks.}", r"\begin{itemize}"]
    for check in cert.checks:
        mark = "passed" if check.passed else r"\textbf{FAILED}"
        lines.append(
            rf"\item \textbf{{{prose2tex(check.name)}}} ({prose2tex(check.equation)}; {mark}): "
            + _tex_code(check.evidence)
        )
        if check.latex:
            lines += _tex_display(check.latex)
    lines.append(r"\end{itemize}")
    for table in cert.tables:
        lines += _tex_table(table)
    verdict = "passed" if cert.passed else "FAILED"
    lines += [
        rf"\paragraph{{Result:}} {verdict} ({sum(c.passed for c in cert.checks)}/{len(cert.checks)} checks).",
        "",
    ]
    return lines


def _tex_intro(text: str, kind: str) -> str:
    """One segment of the opening: code in typewriter, a citation as plain text (no maths)."""
    if kind == "code":
        return _tex_code(text)
    if kind == "cite":
        return re.sub(r'"([^"]*)"', r"``\1''", tex_escape(text))
    return prose2tex(text)


def render_tex(certificates: Sequence[Certificate], max_points: int) -> str:
    """The derivations as a standalone LaTeX article (amsmath, booktabs, longtable)."""
    lines = [
        *_TEX_PREAMBLE,
        rf"\title{{{_tex_text(_TITLE)}}}",
        r"\author{}",
        r"\date{}",
        r"\begin{document}",
        r"\maketitle",
    ]
    for paragraph in _intro(max_points):
        text = "".join(_tex_intro(t, kind) for t, kind in paragraph)
        lines += [text, ""]
    for cert in certificates:
        lines += _tex_certificate(cert)
    lines += formal_tex()
    lines.append(r"\end{document}")
    return "\n".join(lines) + "\n"
