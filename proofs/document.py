"""The derivations document, rendered from certificates (``viewinv derive``).

Two renderings of the same content: Markdown with LaTeX math
(:func:`render_markdown`) and a standalone LaTeX article
(:func:`render_tex`).  Both are pure functions of the certificates' exact
fields: timings and the floating-point illustrations are left out, so the
text is the same on every run with the same settings (the drift test
regenerates it and compares with the committed ``docs/`` copy).
"""

from collections.abc import Sequence

from .certificate import Certificate, Check, Table
from .formal import formal_markdown, formal_tex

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


def _intro(max_points: int) -> list[list[tuple[str, bool]]]:
    """The opening paragraphs, as segments ``(text, is_code)``."""
    return [
        [
            ("Every formula, rank and table below was computed by ", False),
            (f"viewinv derive --max-points {max_points}", True),
            (" with the claim modules of ", False),
            ("viewinv.proofs", True),
            (" (the same computation as ", False),
            ("viewinv verify", True),
            (f"); equation numbers refer to {_PAPER}.", False),
        ],
        [
            (
                "Identities are exact (rational functions reduced with python-flint), ranks are "
                "over the fraction field or at explicit integer points modulo the recorded prime, "
                "and nothing here is edited by hand: regenerate it instead.",
                False,
            )
        ],
    ]


# -- Markdown -------------------------------------------------------------


def _md_check(check: Check) -> list[str]:
    mark = "passed" if check.passed else "FAILED"
    lines = [f"- **{check.name}** ({check.equation}; {mark}): `{check.evidence}`"]
    if check.latex:
        lines += ["", "  $$", f"  {check.latex}", "  $$"]
    return lines


def _md_table(table: Table) -> list[str]:
    lines = [f"**{table.title}**", ""]
    lines.append("| " + " | ".join(table.columns) + " |")
    lines.append("|" + "|".join("---" for _ in table.columns) + "|")
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in table.rows]
    return lines


def _md_certificate(cert: Certificate) -> list[str]:
    lines = [
        f"## Claim {cert.number}: {cert.title} ({cert.equations})",
        "",
        f"**Claim.** {cert.claim}",
        "",
        f"**Method.** {cert.method}",
        "",
    ]
    if cert.argument:
        lines += ["**Argument.**", ""]
        for k, paragraph in enumerate(cert.argument, 1):
            lines += [f"{k}. {paragraph}"]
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
        lines += ["".join(f"`{t}`" if code else t for t, code in paragraph), ""]
    lines += ["| claim | equations | result |", "|---|---|---|"]
    lines += [
        f"| {c.number}. {c.title} | {c.equations} | {'passed' if c.passed else 'FAILED'} |"
        for c in certificates
    ]
    lines.append("")
    for cert in certificates:
        lines += _md_certificate(cert)
    lines += formal_markdown()
    return "\n".join(lines).rstrip() + "\n"


# -- LaTeX ----------------------------------------------------------------

_TEX_ESCAPES = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
}


def _tex_text(text: str) -> str:
    """Plain text made safe for LaTeX."""
    return "".join(_TEX_ESCAPES.get(ch, ch) for ch in text)


def _tex_table(table: Table) -> list[str]:
    spec = "l" * len(table.columns)
    lines = [
        rf"\begin{{longtable}}{{{spec}}}",
        rf"\caption{{{_tex_text(table.title)}}}\\",
        r"\hline",
        " & ".join(_tex_text(c) for c in table.columns) + r" \\",
        r"\hline",
        r"\endhead",
    ]
    lines += [" & ".join(_tex_text(_cell(v)) for v in row) + r" \\" for row in table.rows]
    lines += [r"\hline", r"\end{longtable}"]
    return lines


def _tex_certificate(cert: Certificate) -> list[str]:
    lines = [
        rf"\section*{{Claim {cert.number}: {_tex_text(cert.title)} ({_tex_text(cert.equations)})}}",
        rf"\textbf{{Claim.}} {_tex_text(cert.claim)}",
        "",
        rf"\textbf{{Method.}} {_tex_text(cert.method)}",
        "",
    ]
    if cert.argument:
        lines += [r"\textbf{Argument.}", r"\begin{enumerate}"]
        lines += [rf"\item {_tex_text(p)}" for p in cert.argument]
        lines += [r"\end{enumerate}"]
    lines += [r"\textbf{Checks.}", r"\begin{itemize}"]
    for check in cert.checks:
        mark = "passed" if check.passed else "FAILED"
        lines.append(
            rf"\item \textbf{{{_tex_text(check.name)}}} ({_tex_text(check.equation)}; {mark}): "
            rf"\texttt{{{_tex_text(check.evidence)}}}"
        )
        if check.latex:
            lines += [r"\[", check.latex, r"\]"]
    lines.append(r"\end{itemize}")
    for table in cert.tables:
        lines += _tex_table(table)
    verdict = "passed" if cert.passed else "FAILED"
    lines += [
        rf"\textbf{{Result:}} {verdict} ({sum(c.passed for c in cert.checks)}/{len(cert.checks)} checks).",
        "",
    ]
    return lines


def render_tex(certificates: Sequence[Certificate], max_points: int) -> str:
    """The derivations as a standalone LaTeX article (amsmath, longtable)."""
    lines = [
        r"\documentclass[10pt]{article}",
        r"\usepackage[margin=2cm]{geometry}",
        r"\usepackage{amsmath,amssymb}",
        r"\allowdisplaybreaks",
        r"\usepackage{longtable}",
        rf"\title{{{_tex_text(_TITLE)}}}",
        r"\date{}",
        r"\begin{document}",
        r"\maketitle",
    ]
    for paragraph in _intro(max_points):
        text = "".join(
            rf"\texttt{{{_tex_text(t)}}}" if code else _tex_text(t) for t, code in paragraph
        )
        lines += [text, ""]
    for cert in certificates:
        lines += _tex_certificate(cert)
    lines += formal_tex(_tex_text)
    lines.append(r"\end{document}")
    return "\n".join(lines) + "\n"
