r"""The certificates' plain-text notation, typeset (for :mod:`viewinv.proofs.document`).

The claim modules write their prose once, in the plain ASCII notation that
``viewinv verify`` prints and the JSON carries: ``n <= d``, ``D_1``,
``d/dr``, ``x d/dx + y d/dy``, ``r x p``, ``Q(x, y, z)``, ``2^61 - 1``,
``tan(theta)``.  :func:`prose_segments` splits such a sentence into text and
mathematics, and turns the mathematics into LaTeX:
``n <= d`` becomes :math:`n \le d`, ``d/dr`` becomes :math:`\partial/\partial r`,
``r x p`` becomes :math:`r \times p`.  :func:`prose2tex` and
:func:`prose2markdown` join the segments for a LaTeX document (text escaped,
mathematics in ``$...$``) and for GitHub Markdown (``$...$`` math).

The rules, in the order they apply:

* a single letter is a symbol (``a`` only before a comma or another single
  letter, else it is the article), as is a letter with a subscript, a
  superscript or primes (``x_i``, ``n^T``, ``K^{-1}``, ``q''``; ``r_hat`` is
  :math:`\hat{r}`), a two-letter
  token that is not an English word (``fg``, ``KT``), a Greek name, one of
  :data:`FUNCTIONS` and ``Q(`` (the rationals);
* ``d/dz`` is a partial derivative, ``dJ/dr`` and ``d2J/dr2`` total ones,
  ``3x2`` a size, ``2d`` a product, ``2^61`` a power;
* ``x`` between two symbols (``r x p``, ``(q' - q) x (q'' - q)``, ``[l x]``)
  is the cross product and a free-standing ``.`` between them the dot product;
* ``Eq. 17``, ``Eqs. 17-20``, ``Sec. IV.C``, ``claim 1`` are references (text);
* a bracket whose content is mathematics is mathematics; a maximal run of
  symbols, operators and numbers with at least one symbol or operator is one
  formula.
"""

import re
from dataclasses import dataclass

__all__ = [
    "FUNCTIONS",
    "Segment",
    "prose2markdown",
    "prose2tex",
    "prose_segments",
    "tex_escape",
    "tex_verbatim",
]

GREEK = {
    "alpha", "beta", "gamma", "delta", "Delta", "epsilon", "eta", "theta", "kappa", "lambda",
    "Lambda", "mu", "pi", "rho", "sigma", "Sigma", "tau", "phi", "Phi", "psi", "omega", "Omega",
}  # fmt: skip
#: Names typeset as functions (``\tan``, ``\operatorname{atan2}``, ...); ``span`` only before ``(``.
FUNCTIONS = {
    "tan": r"\tan",
    "cos": r"\cos",
    "sin": r"\sin",
    "det": r"\det",
    "max": r"\max",
    "dim": r"\dim",
    "sum": r"\sum",
    "grad": r"\nabla",
    "atan2": r"\operatorname{atan2}",
    "diag": r"\operatorname{diag}",
    "span": r"\operatorname{span}",
}
_ENGLISH_2 = {
    "an", "as", "at", "be", "by", "do", "if", "in", "is", "it", "no", "of", "on", "or", "so",
    "to", "up", "we",
}  # fmt: skip

_SCRIPT = r"(?:\{[^{}]*\}|[A-Za-z0-9]+)"
_TOKEN = re.compile(
    rf"""
    (?P<ref>(?:Eqs?\.|Sec\.|Fig\.|ref\.|claims?)[ ](?:[IVX]+(?:\.[A-Z])?|\d+)(?:(?:-|,[ ]|[ ]=[ ])\d+)*)
  | (?P<abbrev>i\.e\.|e\.g\.|\d-D\b)
  | (?P<deriv2>d2(?P<f2>[A-Za-z])/d(?P<v2>[A-Za-z])2)
  | (?P<derivf>d(?P<f1>[A-Z])/d(?P<v1>[a-z]))
  | (?P<deriv>d/d(?P<v>[A-Za-z](?:_{_SCRIPT})?))
  | (?P<size>\d+x\d+d?\b)
  | (?P<power>\d+\^\d+)
  | (?P<range>\d+-\d+)
  | (?P<numvar>\d+[a-z]\b)
  | (?P<number>\d+(?:\.\d+)?)
  | (?P<possessive>[A-Za-z]+'s\b)
  | (?P<hyphen>[A-Za-z]+(?:-[A-Za-z0-9]+)+)
  | (?P<ident>(?P<base>[A-Za-z]+\d*)(?P<sub>_{_SCRIPT})?(?P<sup>\^{_SCRIPT})?(?P<primes>'+(?![A-Za-z]))?)
  | (?P<op><=|>=|!=|\.\.\.|\.\.|[=+*/<>-])
  | (?P<open>[(\[])
  | (?P<close>[)\]](?:[_^]{_SCRIPT})*)
  | (?P<comma>,)
  | (?P<space>[ ]+)
  | (?P<other>.)
    """,
    re.VERBOSE,
)
_NBSP = "\u00a0"  # inside a reference (``Eq. 17``): a tie in LaTeX
_OPS = {
    "<": "<",
    ">": ">",
    "<=": r"\le",
    ">=": r"\ge",
    "!=": r"\ne",
    "...": r"\dots",
    "..": r",\dots,",
    "*": r"\cdot",
}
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
    "<": r"\textless{}",
    ">": r"\textgreater{}",
}

# Token kinds after classification.
_MATH, _OP, _NUM, _GAP, _TEXT = "math", "op", "num", "gap", "text"


@dataclass(frozen=True)
class Segment:
    """A piece of a sentence: plain text, or a formula in LaTeX (without ``$``)."""

    text: str
    math: bool


@dataclass
class _Tok:
    kind: str  # one of the kinds above, or "open"/"close" before grouping
    text: str  # the source text
    tex: str = ""  # the LaTeX of a math or op token


def tex_escape(text: str) -> str:
    """Plain text made safe for LaTeX text mode."""
    return "".join(_TEX_ESCAPES.get(ch, ch) for ch in text)


def tex_verbatim(text: str) -> str:
    r"""Code for LaTeX's typewriter type: escaped, with ``--`` kept as two hyphens.

    In running text ``--`` is an en dash, which a reader types as one
    character; ``-{}-`` prints the two hyphens of a flag such as ``--formal``.

    Examples
    --------
    >>> tex_verbatim("viewinv verify --formal")
    'viewinv verify -{}-formal'
    >>> tex_verbatim("dlt_exact")
    'dlt\\_exact'
    """
    return re.sub(r"-(?=-)", "-{}", tex_escape(text))


def _script(s: str) -> str:
    body = s[1:]
    return s[0] + (body if body.startswith("{") or len(body) == 1 else "{" + body + "}")


def _ident(m: re.Match, nxt: str) -> tuple[str, str]:
    base, sub, sup, primes = m["base"], m["sub"] or "", m["sup"] or "", m["primes"] or ""
    if sub == "_hat":  # r_hat, rho_hat: an estimate
        symbol = "\\" + base if base in GREEK else base
        return _MATH, rf"\hat{{{symbol}}}" + primes + (_script(sup) if sup else "")
    scripts = _script(sub) if sub else ""
    scripts += primes + (_script(sup) if sup else "")
    if base in GREEK:
        return _MATH, "\\" + base + scripts
    if base in FUNCTIONS and (base != "span" or nxt == "("):
        return _MATH, FUNCTIONS[base] + scripts
    if base == "Q" and nxt == "(":
        return _MATH, r"\mathbb{Q}" + scripts
    mathy = len(base) == 1 or (len(base) == 2 and base.lower() not in _ENGLISH_2)
    if scripts and (mathy or len(base) <= 3):
        return _MATH, base + scripts
    if mathy and base != "a":
        return _MATH, base
    return _TEXT, m[0]


def _tokens(text: str) -> list[_Tok]:
    out: list[_Tok] = []
    for m in _TOKEN.finditer(text):
        kind, s = m.lastgroup, m[0]
        nxt = text[m.end() : m.end() + 1]
        if kind in ("ref", "range"):
            out.append(_Tok(_TEXT, re.sub(r"(\d)-(\d)", r"\1--\2", s).replace(" ", _NBSP, 1)))
        elif kind in ("abbrev", "possessive", "other"):
            out.append(_Tok(_TEXT, s))
        elif kind == "deriv2":
            out.append(_Tok(_MATH, s, rf"\mathrm{{d}}^2 {m['f2']}/\mathrm{{d}}{m['v2']}^2"))
        elif kind == "derivf":
            out.append(_Tok(_MATH, s, rf"\mathrm{{d}}{m['f1']}/\mathrm{{d}}{m['v1']}"))
        elif kind == "deriv":
            out.append(_Tok(_MATH, s, rf"\partial/\partial {_script_all(m['v'])}"))
        elif kind == "size":
            rows, cols = s.split("x")
            out.append(_Tok(_MATH, s, rf"{rows} \times {cols}"))
        elif kind == "power":
            b, e = s.split("^")
            out.append(_Tok(_MATH, s, f"{b}^{{{e}}}"))
        elif kind == "numvar":
            out.append(_Tok(_MATH, s, s))
        elif kind == "number":
            out.append(_Tok(_NUM, s, s))
        elif kind == "hyphen":
            head, rest = s.split("-", 1)
            if len(head) == 1 and head != "a":
                out += [_Tok(_MATH, head, head), _Tok(_TEXT, "-" + rest)]
            else:
                out.append(_Tok(_TEXT, s))
        elif kind == "ident":
            k, tex = _ident(m, nxt)
            out.append(_Tok(k, s, tex))
        elif kind == "op":
            out.append(_Tok(_OP, s, _OPS.get(s, s)))
        elif kind == "open":
            out.append(_Tok(kind, s, s))
        elif kind == "close":
            scripts = re.findall(rf"[_^]{_SCRIPT}", s[1:])
            out.append(_Tok(kind, s, s[0] + "".join(map(_script, scripts))))
        elif kind == "comma":
            out.append(_Tok(_GAP, s, ","))
        else:  # space
            out.append(_Tok(_GAP, " ", " "))
    return _contextual(out)


def _script_all(v: str) -> str:
    if "_" not in v:
        return v
    base, sub = v.split("_", 1)
    return base + _script("_" + sub)


def _neighbour(toks: list[_Tok], k: int, step: int) -> _Tok | None:
    k += step
    while 0 <= k < len(toks) and toks[k].text == " ":
        k += step
    return toks[k] if 0 <= k < len(toks) else None


def _is_operand_end(t: _Tok | None) -> bool:
    return t is not None and (t.kind == _MATH or t.text in (")", "]") or t.text.endswith("'"))


def _contextual(toks: list[_Tok]) -> list[_Tok]:
    """The article ``a`` as a symbol, ``x`` and ``.`` as products, by their neighbours."""
    for k, t in enumerate(toks):
        before, after = _neighbour(toks, k, -1), _neighbour(toks, k, +1)
        if after is None:
            continue
        left = k > 0 and toks[k - 1].text == " "
        spaced = left and k < len(toks) - 1 and toks[k + 1].text == " "
        single = after.kind == _MATH and len(after.text) == 1 and after.text.isalpha()
        starts_operand = spaced and (after.kind in (_MATH, _NUM) or after.text in ("(", "["))
        if t.text == "a" and t.kind == _TEXT:
            if after.text == "," or single or (before is not None and before.text == "("):
                t.kind, t.tex = _MATH, "a"
        elif t.text == "x" and t.kind == _MATH and left and _is_operand_end(before):
            if starts_operand or after.text == "]":  # r x p, (q' - q) x (q'' - q), [l x]
                t.kind, t.tex = _OP, r"\times"
        elif t.text == "." and _is_operand_end(before) and starts_operand:
            t.kind, t.tex = _OP, r"\cdot"
    return toks


def _group(toks: list[_Tok]) -> list[_Tok]:
    """Brackets whose content is mathematics become one math token; the rest stay."""
    out: list[_Tok] = []
    stack: list[int] = []
    for t in toks:
        if t.kind == "open":
            stack.append(len(out))
            out.append(t)
        elif t.kind == "close" and stack:
            start = stack.pop()
            inner = out[start + 1 :]
            kinds = {u.kind for u in inner}
            applied = start > 0 and out[start - 1].kind == _MATH  # f(...), with no space
            if (kinds & {_MATH, _OP} or applied or t.text != t.tex) and kinds <= {
                _MATH,
                _OP,
                _NUM,
                _GAP,
            }:
                tex = out[start].text + _math_tex(inner) + t.tex
                out[start:] = [_Tok(_MATH, "".join(u.text for u in out[start:]) + t.text, tex)]
            else:
                out.append(_Tok(_TEXT, t.text))
        else:
            out.append(t)
    return [_Tok(_TEXT, t.text) if t.kind in ("open", "close") else t for t in out]


def _math_tex(toks: list[_Tok]) -> str:
    """The LaTeX of a run of math tokens: a thin space between juxtaposed symbols."""
    parts = []
    for k, t in enumerate(toks):
        if t.text == " ":
            prev, nxt = _neighbour(toks, k, -1), _neighbour(toks, k, +1)
            juxtaposed = prev is not None and nxt is not None and prev.kind == nxt.kind == _MATH
            if juxtaposed and not (parts and parts[-1].endswith(" ")):
                parts.append(r"\, ")
            elif not juxtaposed:
                parts.append(" ")
        else:
            parts.append(t.tex)
    return "".join(parts).replace(r"\, \, ", r"\, ").strip()


def prose_segments(text: str) -> list[Segment]:
    """Split a sentence of the plain notation into text and LaTeX formulas."""
    toks = _group(_tokens(text))
    segments: list[Segment] = []
    k = 0
    while k < len(toks):
        if toks[k].kind == _TEXT:
            segments.append(Segment(toks[k].text, False))
            k += 1
            continue
        end = k
        while end < len(toks) and toks[end].kind != _TEXT:
            end += 1
        run = toks[k:end]
        kinds = [t.kind for t in run]
        if _MATH in kinds or _OP in kinds:
            first = next(i for i, t in enumerate(run) if t.kind != _GAP)
            last = len(run) - next(i for i, t in enumerate(reversed(run)) if t.kind != _GAP)
            segments.append(Segment("".join(t.text for t in run[:first]), False))
            for statement in _statements(run[first:last]):
                segments.append(Segment(_math_tex(statement), True))
                segments.append(Segment(", ", False))
            segments.pop()
            segments.append(Segment("".join(t.text for t in run[last:]), False))
        else:
            segments.append(Segment("".join(t.text for t in run), False))
        k = end
    return _merged(segments)


_RELATIONS = {"=", "<=", ">=", "!=", "<", ">"}


def _statements(run: list[_Tok]) -> list[list[_Tok]]:
    """A run split at the commas that separate two statements (``a = b, c = d``)."""
    pieces: list[list[_Tok]] = [[]]
    for t in run:
        if t.text == ",":
            pieces.append([])
        else:
            pieces[-1].append(t)
    out = [pieces[0]]
    for piece in pieces[1:]:
        starts_statement = any(t.text in _RELATIONS for t in piece)
        if starts_statement and any(t.kind == _OP for t in out[-1]):
            while piece and piece[0].kind == _GAP:
                piece = piece[1:]
            out.append(piece)
        else:
            out[-1] += [_Tok(_GAP, ",", ","), *piece]
    return out


def _merged(segments: list[Segment]) -> list[Segment]:
    out: list[Segment] = []
    for s in segments:
        if not s.text:
            continue
        if out and out[-1].math == s.math and not s.math:
            out[-1] = Segment(out[-1].text + s.text, False)
        else:
            out.append(s)
    return out


def prose2tex(text: str) -> str:
    """A sentence of the plain notation as LaTeX: text escaped, formulas in ``$...$``."""
    out = []
    quoted = False  # a quotation may enclose a formula: "for every $d$"
    for s in prose_segments(text):
        if s.math:
            out.append(f"${s.text}$")
            continue
        pieces = tex_escape(s.text).replace("\u00a0", "~").split('"')
        for k, piece in enumerate(pieces):
            if k:
                out.append("''" if quoted else "``")
                quoted = not quoted
            out.append(piece)
    return "".join(out)


def prose2markdown(text: str) -> str:
    """A sentence of the plain notation as GitHub Markdown, formulas in ``$...$``."""
    return "".join(
        f"${s.text}$" if s.math else re.sub(r"(\d)--(\d)", r"\1-\2", s.text.replace("\u00a0", " "))
        for s in prose_segments(text)
    )
