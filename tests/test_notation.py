"""The certificates' plain notation typeset: mathematics in math mode, text escaped."""

import re
import shutil
from pathlib import Path

import pytest

from viewinv.cli import main
from viewinv.commands.derive import PDF_NAME, TEX_NAME, build_pdf, overfull_boxes
from viewinv.proofs.notation import prose2markdown, prose2tex, prose_segments

DOCS = Path(__file__).resolve().parents[1] / "docs"

#: (plain text as the claim modules write it, its LaTeX)
CASES = [
    ("n <= d", r"$n \le d$"),
    ("d >= 1", r"$d \ge 1$"),
    ("D_1, ..., D_d", r"$D_1, \dots, D_d$"),
    ("killed by d/dz", r"killed by $\partial/\partial z$"),
    ("columns (d/dz_i, X_i)", r"columns $(\partial/\partial z_i, X_i)$"),
    ("D = x d/dx + y d/dy", r"$D = x\, \partial/\partial x + y\, \partial/\partial y$"),
    ("r x p = r (k x p)", r"$r \times p = r\, (k \times p)$"),
    ("(r x p)^T j", r"$(r \times p)^T\, j$"),
    ("(K T l)_3 = (T l)_3", r"$(K\, T\, l)_3 = (T\, l)_3$"),
    ("rank over Q(x, y, z)", r"rank over $\mathbb{Q}(x, y, z)$"),
    ("modulo 2^61 - 1.", r"modulo $2^{61} - 1$."),
    ("tan(theta) = -x/y", r"$\tan(\theta) = -x/y$"),
    ("the 3x2 block B of rank 2", r"the $3 \times 2$ block $B$ of rank 2"),
    ("of a 4x3 matrix", r"of a $4 \times 3$ matrix"),
    ("factors as a c z", r"factors as $a\, c\, z$"),
    ("(Eqs. 17-20)", r"(Eqs.~17--20)"),
    ("(claim 1, Eq. 20)", r"(claim~1, Eq.~20)"),
    ("Sec. IV.C", r"Sec.~IV.C"),
    ("the engine's L-span", r"the engine's $L$-span"),
    ("q, q', q''", r"$q, q', q''$"),
    ("J_i'(r) = 2 (r D_i - N_i)", r"$J_i'(r) = 2 (r\, D_i - N_i)$"),
    ("d2J/dr2 >= 0", r"$\mathrm{d}^2 J/\mathrm{d}r^2 \ge 0$"),
    ("(p - q) . n", r"$(p - q) \cdot n$"),
    ("grad_p Delta = n", r"$\nabla_p\, \Delta = n$"),
    ("rank 2d+1, n <= d", r"rank $2d+1$, $n \le d$"),
    ("S^T S = diag(1, 1, 0)", r"$S^T\, S = \operatorname{diag}(1, 1, 0)$"),
    ("100% & #1 {x}", r"100\% \& \#1 \{$x$\}"),
]


@pytest.mark.parametrize(("plain", "tex"), CASES)
def test_plain_notation_becomes_latex(plain, tex):
    assert prose2tex(plain) == tex


def test_markdown_uses_the_same_math_with_plain_spaces():
    assert prose2markdown("n <= d (Eq. 20)") == r"$n \le d$ (Eq. 20)"


def test_segments_give_back_the_words_and_the_formulas():
    segments = prose_segments("the plane's normal does not depend on r, for every d >= 1.")
    assert [(s.text, s.math) for s in segments] == [
        ("the plane's normal does not depend on ", False),
        ("r", True),
        (", for every ", False),
        (r"d \ge 1", True),
        (".", False),
    ]


def _text_outside_math(tex: str) -> str:
    body = tex.split(r"\begin{document}", 1)[1]
    body = re.sub(r"\\\[.*?\\\]|\\begin\{gather\*\}.*?\\end\{gather\*\}", "", body, flags=re.S)
    body = re.sub(r"\$[^$]*\$", "", body)
    return re.sub(r"\\texttt\{(?:[^{}]|\{\})*\}", "", body)


def test_committed_tex_has_no_raw_text_mathematics():
    tex = (DOCS / TEX_NAME).read_text(encoding="utf-8")
    text = _text_outside_math(tex)
    for raw in ("<", ">", "_", "^", "d/d"):
        assert raw not in text.replace(r"\_", "").replace(r"\textasciicircum{}", ""), raw
    assert r"$n \le d$" in tex and r"$D_1" in tex and r"\partial/\partial z" in tex
    assert r"\begin{longtable}" in tex and r"\toprule" in tex


LOG = """Overfull \\hbox (15.90073pt too wide) detected at line 360
Underfull \\hbox (badness 10000) in paragraph at lines 77--78
Overfull \\vbox (2.5pt too high) has occurred while \\output is active
"""


def test_overfull_boxes_are_read_from_the_log():
    assert overfull_boxes(LOG) == [15.90073, 2.5]


def test_pdf_without_pdflatex_says_so_and_exits_2(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    code = main(["derive", "--out", str(tmp_path), "--max-points", "1", "--pdf"])
    err = capsys.readouterr().err
    assert code == 2
    assert "pdflatex is not on the PATH" in err and "texlive-latex-base" in err
    assert (tmp_path / TEX_NAME).exists() and not (tmp_path / PDF_NAME).exists()


PDFLATEX = shutil.which("pdflatex")
#: The widest overfull box accepted in the typeset derivations (pt).
MAX_OVERFULL_PT = 10.0


@pytest.mark.skipif(PDFLATEX is None, reason="pdflatex is not installed (CI installs it)")
def test_committed_tex_compiles_without_wide_overfull_boxes(tmp_path):
    pdf, overfull = build_pdf(DOCS / TEX_NAME, tmp_path, PDFLATEX)
    assert pdf.read_bytes().startswith(b"%PDF")
    assert [w for w in overfull if w > MAX_OVERFULL_PT] == []
