r"""Formal proofs in Coq: compile the development and audit what it rests on.

The Coq development in ``proofs/coq/`` (listed in its ``_CoqProject``)
proves the paper's core theorems: the invariant of Eqs. 22-27 (one point);
for every number of points d, the count of Eq. 20 with Sec. IV.C as
functional independence (``Count.v``: the gradient of every differentiable
invariant is in the span of the d clocking-angle gradients, which are
independent) and the orbit-space identification in the fibre sense
(``LineCount.v``); the three viewpoints of Sec. III.C for one point and for
d points; the bridge from pixels to whole lines of sight; the orbit space
for pixels of a camera of fixed attitude with every point in front; and the
DLT of Eqs. 32-35.  :data:`THEOREMS` says of each whether it is for every d.
:func:`run_formal` checks it the way a referee would:

1. :func:`scan_development` refuses any source that says ``Admitted``,
   ``admit``, ``Axiom``, ``Parameter`` (and their kin, see
   :data:`FORBIDDEN`), outside comments and strings;
2. every file is compiled by ``coqc`` (found on ``PATH``) in a temporary
   build directory, in the order of ``_CoqProject``, and timed;
3. ``Print Assumptions`` is run on each theorem of :data:`THEOREMS`; its
   output is parsed (:func:`parse_assumptions`) and every assumption must
   be one of :data:`ALLOWED_AXIOMS`, the axioms on which Coq's standard
   real numbers (library ``Reals``) are built.

Nothing is written into the source tree.  ``viewinv verify --formal``
prints one row per theorem; :func:`formal_markdown` lists the theorems in
the derivations document (statement, file, equations), without running Coq.
"""

import re
import shutil
import subprocess
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from viewinv.errors import ViewinvError

from .notation import prose2markdown, prose2tex, tex_escape, tex_verbatim

__all__ = [
    "ALLOWED_AXIOMS",
    "COQ_DIR",
    "FORBIDDEN",
    "INSTALL_HINT",
    "THEOREMS",
    "CoqNotFoundError",
    "FileResult",
    "Finding",
    "FormalError",
    "FormalRun",
    "FormalTheorem",
    "TheoremResult",
    "coq_version",
    "find_coqc",
    "formal_markdown",
    "formal_tex",
    "parse_assumptions",
    "project_files",
    "run_formal",
    "scan_development",
    "scan_source",
    "strip_comments",
]

#: The development's sources (a folder of the ``viewinv.proofs`` package).
COQ_DIR = Path(__file__).resolve().parent / "coq"

#: The logical name the development is compiled under (``-R . ViewInv``).
LOGICAL_ROOT = "ViewInv"

#: How to get ``coqc`` on Debian or Ubuntu (the package CI installs).
INSTALL_HINT = "apt-get install coq"

#: The only assumptions a main theorem may rest on: the axioms of Coq's
#: standard real numbers.  Since Coq 8.11 ``Reals`` builds R from
#: constructive Dedekind cuts plus the limited principle of omniscience
#: (``sig_forall_dec``) and a decidability axiom (``sig_not_dec``), in
#: ``Coq.Reals.ClassicalDedekindReals``, and uses functional extensionality
#: (``Coq.Logic.FunctionalExtensionality``).  ``Print Assumptions`` names
#: them without or with the ``Coq.`` prefix depending on the version; both
#: spellings are listed, nothing else is accepted.
ALLOWED_AXIOMS = frozenset(
    {
        "ClassicalDedekindReals.sig_forall_dec",
        "ClassicalDedekindReals.sig_not_dec",
        "FunctionalExtensionality.functional_extensionality_dep",
        "Coq.Reals.ClassicalDedekindReals.sig_forall_dec",
        "Coq.Reals.ClassicalDedekindReals.sig_not_dec",
        "Coq.Logic.FunctionalExtensionality.functional_extensionality_dep",
    }
)

#: Words and commands refused in the sources (outside comments and strings):
#: unfinished proofs, new axioms, and switches that turn kernel checks off.
FORBIDDEN = (
    "Admitted",
    "admit",
    "Admit Obligations",
    "give_up",
    "Axiom",
    "Axioms",
    "Parameter",
    "Parameters",
    "Conjecture",
    "Unset Guard Checking",
    "Unset Positivity Checking",
    "Unset Universe Checking",
    "Declare ML Module",
)

_FORBIDDEN_RE = re.compile(
    r"(?<![\w'.])("
    + "|".join(re.escape(w).replace(r"\ ", r"\s+") for w in FORBIDDEN)
    + r")(?![\w'])"
)

_COQC_TIMEOUT = 900  # seconds for one file; a hung coqc is reported, not waited on forever


class FormalError(ViewinvError):
    """The Coq development or ``coqc``'s output is not what this module can check."""


class CoqNotFoundError(FormalError):
    """``coqc`` is not on ``PATH``."""


@dataclass(frozen=True)
class FormalTheorem:
    """A main theorem of the Coq development.

    Parameters
    ----------
    name : str
        The Coq name, e.g. ``"exactly_d_invariants"``.
    file : str
        The source file in ``proofs/coq/``, e.g. ``"LineCount.v"``.
    equations : str
        The paper's equations or section it formalises.
    statement : str
        The statement in words.
    """

    name: str
    file: str
    equations: str
    statement: str

    @property
    def module(self) -> str:
        return self.file.removesuffix(".v")

    @property
    def qualified(self) -> str:
        return f"{LOGICAL_ROOT}.{self.module}.{self.name}"


THEOREMS: tuple[FormalTheorem, ...] = (
    FormalTheorem(
        "invariant_from_bearing",
        "Invariant.v",
        "Eqs. 22-26",
        "One point: for a camera on the z axis at any position r and any bearing scale s > 0, "
        "the four-quadrant clocking angle from the bearing equals the catalog's, the pair (n "
        ". i, n . j) of n = k x l is s times the catalog pair, and the tangent is -x/y.",
    ),
    FormalTheorem(
        "invariant_general_line",
        "Invariant.v",
        "Eqs. 22-26",
        "The same for a line through c along e_3, in an orthonormal frame (e_1, e_2, e_3) "
        "given as hypotheses.",
    ),
    FormalTheorem(
        "invariant_from_pixel",
        "Invariant.v",
        "Eq. 27",
        "With H = K T (K a calibration matrix, T^T T = I), H^{-1} applied to the pixel is the "
        "bearing over the depth; its tangent is -x/y, and its four-quadrant angle equals the "
        "catalog's exactly when the point is in front of the camera.",
    ),
    FormalTheorem(
        "clocks_view_invariant",
        "LineCount.v",
        "Eq. 24, Sec. IV.C",
        "For every d, the d clocking angles take equal values on generic catalogs that give "
        "equal bearings (up to positive scale) at some positions r, r' on the line.",
    ),
    FormalTheorem(
        "clocks_chain",
        "LineCount.v",
        "Eq. 20, Sec. IV.C",
        "For every d, two generic catalogs with the same clocking angles are joined by two "
        "equal-measurement steps (scale each point about a camera at D k, then about a camera "
        "at the origin).",
    ),
    FormalTheorem(
        "view_invariant_factors",
        "LineCount.v",
        "Eq. 20, Sec. IV.C",
        "For every d, every view invariant of generic catalogs in the fibre sense (any "
        "function equal on catalogs with equal measurements) is a function of the d clocking "
        "angles.",
    ),
    FormalTheorem(
        "clocks_onto",
        "LineCount.v",
        "Sec. IV.C",
        "For every d, every d-tuple of points of the unit circle is the tuple of clocking "
        "angles of a generic catalog.",
    ),
    FormalTheorem(
        "clocks_no_relation",
        "LineCount.v",
        "Sec. IV.C",
        "For every d, a property of d-tuples of angles that holds for the clocking angles of "
        "every generic catalog of d points holds on the whole product of d circles.",
    ),
    FormalTheorem(
        "exactly_d_invariants",
        "LineCount.v",
        "Eq. 20, Sec. IV.C",
        "For every d, the orbit space: the classes of generic catalogs with equal "
        "measurements are in bijection with the product of d circles through the clocking "
        "angles (they are fibre invariants, every fibre invariant factors through them, every "
        "value is taken). This identifies the classes; the count of independent invariants is "
        "`exactly_d_independent`.",
    ),
    FormalTheorem(
        "viewpoints_noncolinear",
        "Viewpoints.v",
        "Eq. 21, Sec. III.C",
        "One point: for three viewpoints that are not colinear, a function constant along the "
        "rays from each is constant on each open half-space bounded by their plane (an "
        "explicit chain of five ray steps).",
    ),
    FormalTheorem(
        "three_ordered_steps_not_enough",
        "Viewpoints.v",
        "Sec. III.C",
        "One ray step from each viewpoint in the order q, q', q'' does not join every pair of "
        "points on the same side (an explicit pair), hence the five-step chain.",
    ),
    FormalTheorem(
        "viewpoints_two_sides",
        "Viewpoints.v",
        "Sec. III.C",
        "One point, sharpness: the side of the plane is constant along every such ray and "
        "takes two values off the plane.",
    ),
    FormalTheorem(
        "viewpoints_noncolinear_lines",
        "Viewpoints.v",
        "Eq. 21, Sec. III.C",
        "One point: a function constant along the whole lines of sight of three non-colinear "
        "viewpoints is constant on all points off their plane.",
    ),
    FormalTheorem(
        "viewpoints_colinear",
        "Viewpoints.v",
        "Sec. III.C",
        "One point: for viewpoints on one line, the clocking angle about that line is kept "
        "along every ray from each of them.",
    ),
    FormalTheorem(
        "viewpoints_noncolinear_d",
        "Viewpoints.v",
        "Eq. 21, Sec. III.C",
        "For every d: for three non-colinear viewpoints, a function of all d points that is "
        "unchanged when each point moves along its own ray from any one viewpoint takes equal "
        "values on two catalogs whose corresponding points are on the same side of the plane.",
    ),
    FormalTheorem(
        "viewpoints_noncolinear_lines_d",
        "Viewpoints.v",
        "Eq. 21, Sec. III.C",
        "For every d: a function of all d points that is unchanged when each point moves "
        "along its own whole line of sight from any one of three non-colinear viewpoints is "
        "constant on all catalogs of d points off their plane.",
    ),
    FormalTheorem(
        "viewpoints_two_sides_d",
        "Viewpoints.v",
        "Sec. III.C",
        "For every d, sharpness: the d sides of the plane are kept along the rays of every "
        "viewpoint in the plane and separate two catalogs that differ in the side of one "
        "point.",
    ),
    FormalTheorem(
        "viewpoints_colinear_d",
        "Viewpoints.v",
        "Sec. III.C",
        "For every d: for viewpoints on one line, the d clocking angles about it are kept "
        "when each point moves along its own ray from any one of them.",
    ),
    FormalTheorem(
        "eq33_is_eq35",
        "DLT.v",
        "Eqs. 33-35",
        "For every d, the numerator and denominator of Eq. 33 equal those of Eq. 35 (the "
        "quadruple-product identities of Eq. 34).",
    ),
    FormalTheorem(
        "dlt_exact",
        "DLT.v",
        "Eq. 35",
        "For every d, from noise-free bearings of identified points Eq. 35 returns the true "
        "position whenever its denominator is non-zero.",
    ),
    FormalTheorem(
        "den35_pos",
        "DLT.v",
        "Eq. 35",
        "For every d, the denominator is positive as soon as one noise-free bearing is of a "
        "point off the line.",
    ),
    FormalTheorem(
        "dlt_unique_minimiser",
        "DLT.v",
        "Eqs. 32-33",
        "For any data and every d, when the denominator D of Eq. 33 is non-zero, the cost J of "
        "Eq. 32 is J(rho) = J(r_hat) + D (rho - r_hat)^2 and J(rho) = J(r_hat) only at "
        "rho = r_hat: Eq. 33 is its unique minimiser.",
    ),
    FormalTheorem(
        "dlt_closed_form",
        "DLT.v",
        "Eqs. 32-35",
        "For every d, when its denominator is non-zero, Eq. 35 is the unique minimiser of the "
        "cost of Eq. 32 and returns the true position from noise-free bearings.",
    ),
    FormalTheorem(
        "invariant_gradient_in_span",
        "Count.v",
        "Eqs. 17-20",
        "For every d, the upper bound: if f is a view invariant near a generic catalog P of d "
        "points (equal values on nearby generic catalogs with the same rays from some r, r') "
        "and has a gradient G at P (every directional derivative exists and is G . V), then G "
        "is a linear combination of the d clocking-angle gradients, the i-th being (k x "
        "p_i)/rho_i^2 at point i and zero elsewhere: the orbit directions of Eqs. 17-18 "
        "(scaling p_i about a camera on the line, translating it along the line) are "
        "orthogonal to G.",
    ),
    FormalTheorem(
        "clock_gradients_independent",
        "Count.v",
        "Eq. 20",
        "For every d, the lower bound: the d clocking-angle gradients are linearly "
        "independent at every generic catalog.",
    ),
    FormalTheorem(
        "tan_clock_gradient",
        "Count.v",
        "Eq. 24",
        "For every d, at a catalog whose i-th point has y_i != 0, the paper's invariant "
        "tan(theta_i) = -x_i/y_i has the gradient "
        "rho_i^2/y_i^2 times the i-th clocking-angle gradient.",
    ),
    FormalTheorem(
        "exactly_d_independent",
        "Count.v",
        "Eqs. 17-20, Sec. IV.C",
        "For every d, the paper's n = d as functional independence: at every generic catalog "
        "the gradient of every invariant differentiable there is in the span of the d "
        "clocking-angle gradients, which are linearly independent; where every y_i != 0, the "
        "d tangents tan(theta_i) are invariants near the catalog whose gradients are positive "
        "multiples of them, so the bound is attained.",
    ),
    FormalTheorem(
        "pixel_scale_invariant",
        "Bridge.v",
        "Eqs. 4, 27",
        "One point: a pixel is unchanged by any non-zero scale s of the bearing, positive or "
        "negative, where it is defined (the point is not at infinity).",
    ),
    FormalTheorem(
        "pixel_function_whole_lines",
        "Bridge.v",
        "Eqs. 24-27",
        "For every d, any function of the d pixels from a camera at c (in particular a "
        "rational invariant) takes the same value on catalogs whose points are on the same whole "
        "lines of sight from c, where the pixels are defined: it is a whole-line invariant.",
    ),
    FormalTheorem(
        "pixel_invariant_three_viewpoints",
        "Bridge.v",
        "Sec. III.C",
        "For every d, an invariant computed from the pixels at each of three non-colinear "
        "viewpoints (for each catalog, by a camera in which none of its points is at "
        "infinity) is constant on all catalogs of d points off their plane.",
    ),
    FormalTheorem(
        "pixel_function_line",
        "Bridge.v",
        "Eqs. 24-27, Sec. IV.C",
        "For every d, for a camera of known attitude on the line, a function of the d pixels "
        "takes equal values on catalogs whose bearings from r and r' are on the same lines of "
        "sight (equal measurements in particular), where the pixels are defined.",
    ),
    FormalTheorem(
        "pixel_clocks_invariant",
        "PixelCount.v",
        "Eqs. 24, 27, Sec. IV.C",
        "For every d, pixels of a camera of fixed attitude on the line, every point in front: "
        "equal pixels are the same rays, so the d clocking angles take equal values on generic "
        "catalogs with equal pixel measurements.",
    ),
    FormalTheorem(
        "pixel_chain",
        "PixelCount.v",
        "Eq. 20, Sec. IV.C",
        "For every d, two generic catalogs seen by that camera with the same clocking angles "
        "are joined by two equal-pixel steps, every point in front of the camera at every "
        "position used.",
    ),
    FormalTheorem(
        "pixel_invariant_factors",
        "PixelCount.v",
        "Eq. 20, Sec. IV.C",
        "For every d, every pixel invariant of generic catalogs seen by the camera is a "
        "function of the d clocking angles.",
    ),
    FormalTheorem(
        "pixel_range",
        "PixelCount.v",
        "Sec. IV.C",
        "For every d, the range of the d clocking angles of catalogs seen by the camera: the "
        "whole product of d circles when the optical axis is not orthogonal to the line, the "
        "product of d open half-circles when it is (looking across the line, the camera sees "
        "one half-space).",
    ),
)


@dataclass(frozen=True)
class Finding:
    """A forbidden word in a source: where, and which."""

    file: str
    line: int
    word: str

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.word!r}"


@dataclass(frozen=True)
class FileResult:
    """One ``coqc`` run: the file, its wall-clock seconds, and what went wrong if anything."""

    file: str
    seconds: float
    passed: bool
    message: str = ""


@dataclass(frozen=True)
class TheoremResult:
    """``Print Assumptions`` of one theorem and its audit."""

    theorem: FormalTheorem
    seconds: float
    axioms: tuple[str, ...]
    output: str
    error: str = ""

    @property
    def disallowed(self) -> tuple[str, ...]:
        """The assumptions that are not in :data:`ALLOWED_AXIOMS`."""
        return tuple(a for a in self.axioms if a not in ALLOWED_AXIOMS)

    @property
    def passed(self) -> bool:
        return not self.error and not self.disallowed

    @property
    def summary(self) -> str:
        if self.error:
            return self.error
        if self.disallowed:
            return "rests on " + ", ".join(self.disallowed)
        if not self.axioms:
            return "closed under the global context"
        return f"standard Reals axioms only ({len(self.axioms)})"

    def to_json(self, coq: str) -> dict:
        return {
            "name": self.theorem.name,
            "file": self.theorem.file,
            "equations": self.theorem.equations,
            "statement": self.theorem.statement,
            "passed": self.passed,
            "checked_by": coq,
            "seconds": round(self.seconds, 4),
            "axioms": list(self.axioms),
            "disallowed": list(self.disallowed),
            "print_assumptions": self.output,
            "error": self.error,
        }


@dataclass(frozen=True)
class FormalRun:
    """The outcome of :func:`run_formal`."""

    coq_version: str
    files: tuple[FileResult, ...]
    theorems: tuple[TheoremResult, ...]
    findings: tuple[Finding, ...]
    seconds: float

    @property
    def checked_by(self) -> str:
        return f"Coq {self.coq_version}"

    @property
    def passed(self) -> bool:
        return (
            not self.findings
            and bool(self.files)
            and all(f.passed for f in self.files)
            and bool(self.theorems)
            and all(t.passed for t in self.theorems)
        )

    def to_json(self) -> dict:
        """The ``formal`` object of ``viewinv verify --formal --json``."""
        return {
            "passed": self.passed,
            "checked_by": self.checked_by,
            "coq_version": self.coq_version,
            "seconds": round(self.seconds, 4),
            "allowed_axioms": sorted(ALLOWED_AXIOMS),
            "forbidden_words": list(FORBIDDEN),
            "findings": [str(f) for f in self.findings],
            "files": [
                {
                    "file": f.file,
                    "seconds": round(f.seconds, 4),
                    "passed": f.passed,
                    "message": f.message,
                }
                for f in self.files
            ],
            "theorems": [t.to_json(self.checked_by) for t in self.theorems],
        }


# -- the source scanner (no coqc needed) ----------------------------------


def strip_comments(text: str) -> str:
    """The Coq source with comments (nested) and strings blanked, newlines kept.

    Examples
    --------
    >>> strip_comments('Qed. (* admit (* nested *) *) "Axiom" x').split()
    ['Qed.', 'x']
    """
    out = []
    depth = 0
    i = 0
    in_string = False
    while i < len(text):
        two = text[i : i + 2]
        ch = text[i]
        if in_string:
            if two == '""':
                out.append("  ")
                i += 2
                continue
            if ch == '"':
                in_string = False
            out.append("\n" if ch == "\n" else " ")
        elif two == "(*":
            depth += 1
            out.append("  ")
            i += 2
            continue
        elif depth and two == "*)":
            depth -= 1
            out.append("  ")
            i += 2
            continue
        elif depth:
            out.append("\n" if ch == "\n" else " ")
        elif ch == '"':
            in_string = True
            out.append(" ")
        else:
            out.append(ch)
        i += 1
    return "".join(out)


def scan_source(text: str, file: str = "<source>") -> tuple[Finding, ...]:
    """The forbidden words (:data:`FORBIDDEN`) of one Coq source, outside comments and strings.

    Examples
    --------
    >>> [f.word for f in scan_source("Lemma a : True. Proof. admit. Admitted.")]
    ['admit', 'Admitted']
    >>> scan_source("(* an Axiom in a comment *) Lemma admitted_not : True. Proof. exact I. Qed.")
    ()
    """
    code = strip_comments(text)
    return tuple(
        Finding(file, code.count("\n", 0, m.start()) + 1, re.sub(r"\s+", " ", m.group(1)))
        for m in _FORBIDDEN_RE.finditer(code)
    )


def project_files(directory: Path = COQ_DIR) -> tuple[str, ...]:
    """The ``.v`` files of ``_CoqProject``, in compilation order.

    Raises :class:`FormalError` if the project file is missing, does not map
    the folder to :data:`LOGICAL_ROOT`, lists no file, or lists a file that
    does not exist.
    """
    project = directory / "_CoqProject"
    if not project.is_file():
        raise FormalError(f"no _CoqProject in {directory}")
    words = project.read_text(encoding="utf-8").split()
    if "-R" not in words or words[words.index("-R") + 1 : words.index("-R") + 3] != [
        ".",
        LOGICAL_ROOT,
    ]:
        raise FormalError(f"{project} must map the folder with '-R . {LOGICAL_ROOT}'")
    files = tuple(w for w in words if w.endswith(".v"))
    if not files:
        raise FormalError(f"{project} lists no .v file")
    for name in files:
        if "/" in name or not (directory / name).is_file():
            raise FormalError(f"{project} lists {name!r}, which is not a file of {directory}")
    return files


def scan_development(directory: Path = COQ_DIR) -> tuple[Finding, ...]:
    """:func:`scan_source` over every ``.v`` file of the folder (listed or not)."""
    findings: list[Finding] = []
    for path in sorted(directory.glob("*.v")):
        findings += scan_source(path.read_text(encoding="utf-8"), path.name)
    return tuple(findings)


# -- Print Assumptions ----------------------------------------------------

_HEADERS = ("Axioms:", "Section Variables:", "Opaque constants:", "Transparent constants:")
_CLOSED = "Closed under the global context"


def parse_assumptions(output: str) -> tuple[str, ...]:
    r"""The assumptions named in the output of ``Print Assumptions``.

    Every name under every heading counts (axioms, section variables, opaque
    or transparent constants); :class:`FormalError` if the text has another
    shape, so an unexpected output is never read as "no assumptions".

    Examples
    --------
    >>> parse_assumptions("Closed under the global context")
    ()
    >>> parse_assumptions("Axioms:\nA.b : forall P : Prop,\n  P\nC.d\n  : nat")
    ('A.b', 'C.d')
    """
    text = output.strip()
    if text == _CLOSED:
        return ()
    lines = text.splitlines()
    if not lines or lines[0].strip() not in _HEADERS:
        raise FormalError(f"unexpected Print Assumptions output: {text[:200]!r}")
    names = []
    for line in lines:
        if not line.strip() or line[0].isspace():
            continue  # a continuation of the previous name's type
        if line.strip() in _HEADERS:
            continue
        name = line.split(" : ", 1)[0].strip()
        if not re.fullmatch(r"[A-Za-z_][\w'.]*", name):
            raise FormalError(f"unexpected line in Print Assumptions output: {line!r}")
        names.append(name)
    return tuple(names)


# -- running coqc ---------------------------------------------------------


def find_coqc() -> str:
    """The path of ``coqc`` on ``PATH``, or :class:`CoqNotFoundError` saying how to install it."""
    path = shutil.which("coqc")
    if path is None:
        raise CoqNotFoundError(
            f"coqc (the Coq proof assistant) is not on PATH; install it with `{INSTALL_HINT}` "
            "(Debian/Ubuntu) to run the formal proofs"
        )
    return path


def coq_version(coqc: str) -> str:
    """The version ``coqc --version`` reports, e.g. ``"8.16.1"``."""
    done = subprocess.run([coqc, "--version"], capture_output=True, text=True, timeout=60)
    match = re.search(r"version\s+(\S+)", done.stdout)
    if done.returncode != 0 or match is None:
        raise FormalError(f"cannot read the version of {coqc}: {done.stdout or done.stderr!r}")
    return match.group(1)


def _short(text: str, limit: int = 400) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _compile(coqc: str, build: Path, name: str) -> FileResult:
    start = time.perf_counter()
    try:
        done = subprocess.run(
            [coqc, "-q", "-R", ".", LOGICAL_ROOT, name],
            cwd=build,
            capture_output=True,
            text=True,
            timeout=_COQC_TIMEOUT,
        )
    except subprocess.TimeoutExpired:
        return FileResult(
            name, time.perf_counter() - start, False, f"timed out ({_COQC_TIMEOUT} s)"
        )
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        return FileResult(name, seconds, False, _short(done.stderr or done.stdout))
    return FileResult(name, seconds, True)


def _assumptions_script(modules: Sequence[str], theorems: Sequence[FormalTheorem]) -> str:
    lines = [f"From {LOGICAL_ROOT} Require Import {' '.join(modules)}."]
    lines += [
        f'Redirect "assumptions_{k}" Print Assumptions {t.qualified}.'
        for k, t in enumerate(theorems)
    ]
    return "\n".join(lines) + "\n"


def run_formal(
    directory: Path = COQ_DIR,
    theorems: Sequence[FormalTheorem] = THEOREMS,
    *,
    coqc: str | None = None,
) -> FormalRun:
    """Scan, compile and audit the Coq development.

    Parameters
    ----------
    directory : Path
        The folder with ``_CoqProject`` and the ``.v`` files (default: the
        installed development).
    theorems : sequence of FormalTheorem
        The theorems whose assumptions are printed and audited.
    coqc : str, optional
        The ``coqc`` to use; found on ``PATH`` by default
        (:class:`CoqNotFoundError` if absent).

    Returns
    -------
    FormalRun
        Passed when no forbidden word was found, every file compiled and
        every theorem rests only on :data:`ALLOWED_AXIOMS`.
    """
    coqc = coqc or find_coqc()
    version = coq_version(coqc)
    files = project_files(directory)
    findings = scan_development(directory)
    start = time.perf_counter()
    results: list[FileResult] = []
    audits: list[TheoremResult] = []
    with tempfile.TemporaryDirectory(prefix="viewinv-coq-") as tmp:
        build = Path(tmp)
        for name in files:
            shutil.copyfile(directory / name, build / name)
        for name in files:
            if results and not results[-1].passed:
                results.append(FileResult(name, 0.0, False, "not compiled: an earlier file failed"))
                continue
            results.append(_compile(coqc, build, name))
        seconds = {r.file: r.seconds for r in results}
        if all(r.passed for r in results):
            script = "ViewinvAssumptions.v"
            modules = [f.removesuffix(".v") for f in files]
            (build / script).write_text(_assumptions_script(modules, theorems), encoding="utf-8")
            audit = _compile(coqc, build, script)
            for k, theorem in enumerate(theorems):
                audits.append(_audit(build / f"assumptions_{k}.out", theorem, seconds, audit))
        else:
            audits = [
                TheoremResult(
                    t, seconds.get(t.file, 0.0), (), "", "not checked: compilation failed"
                )
                for t in theorems
            ]
    return FormalRun(version, tuple(results), tuple(audits), findings, time.perf_counter() - start)


def _audit(
    out: Path, theorem: FormalTheorem, seconds: dict[str, float], audit: FileResult
) -> TheoremResult:
    spent = seconds.get(theorem.file, 0.0)
    if theorem.file not in seconds:
        return TheoremResult(theorem, spent, (), "", f"{theorem.file} is not in _CoqProject")
    if not out.is_file():
        reason = audit.message or "no output"
        return TheoremResult(theorem, spent, (), "", f"Print Assumptions failed: {reason}")
    output = out.read_text(encoding="utf-8").strip()
    try:
        axioms = parse_assumptions(output)
    except FormalError as exc:
        return TheoremResult(theorem, spent, (), output, str(exc))
    return TheoremResult(theorem, spent, axioms, output)


# -- the derivations document ---------------------------------------------

_SECTION_TITLE = "Formal proofs (Coq)"
#: The section's opening paragraph, in the certificates' plain notation; code in backticks.
_SECTION_INTRO = (
    "The theorems below are proved in Coq over its standard real numbers (files in "
    "`proofs/coq/`, standard library only); a clocking angle is represented by its point "
    "(cos(theta), sin(theta)) of the unit circle. `viewinv verify --formal` compiles them "
    "with `coqc` and accepts only the axioms of Coq's Reals library in `Print Assumptions`. "
    '"For every d" is said of the statements about catalogs of d points (lists, induction) '
    'and only of them; "one point" marks those about a single point. Two notions of invariant '
    "appear. The fibre one (equal values on catalogs with equal measurements) is that of "
    "`LineCount.v`, `PixelCount.v`, `Viewpoints.v` and `Bridge.v`. Functional independence (gradients at a "
    "generic catalog) is that of `Count.v`, the paper's count n = d of Eq. 20. The "
    "certificates above check the paper's algebraic form: rational functions in the kernel "
    "of derivations."
)


def _code_split(text: str) -> list[tuple[str, bool]]:
    """``text`` as segments ``(piece, is_code)``, code between backticks.

    Examples
    --------
    >>> _code_split("see `Count.v` here")
    [('see ', False), ('Count.v', True), (' here', False)]
    """
    return [(piece, k % 2 == 1) for k, piece in enumerate(text.split("`")) if piece]


def _markdown(text: str) -> str:
    return "".join(f"`{t}`" if code else prose2markdown(t) for t, code in _code_split(text))


def _tex(text: str) -> str:
    return "".join(
        rf"\texttt{{{tex_verbatim(t)}}}" if code else prose2tex(t) for t, code in _code_split(text)
    )


def formal_markdown(theorems: Sequence[FormalTheorem] = THEOREMS) -> list[str]:
    """The derivations document's section listing the formal theorems (Markdown lines)."""
    lines = [f"## {_SECTION_TITLE}", "", _markdown(_SECTION_INTRO), ""]
    lines += ["| theorem | statement | file | equations |", "|---|---|---|---|"]
    lines += [
        f"| `{t.name}` | {_markdown(t.statement)} | `proofs/coq/{t.file}` | "
        f"{prose2markdown(t.equations)} |"
        for t in theorems
    ]
    lines.append("")
    return lines


def formal_tex(theorems: Sequence[FormalTheorem] = THEOREMS) -> list[str]:
    """The same section as LaTeX lines: names and files in typewriter type, formulas in maths."""
    lines = [rf"\section*{{{tex_escape(_SECTION_TITLE)}}}", _tex(_SECTION_INTRO), ""]
    lines += [r"\begin{itemize}"]
    lines += [
        rf"\item \texttt{{{tex_verbatim(t.name)}}} ({prose2tex(t.equations)}; "
        rf"\texttt{{{tex_verbatim('proofs/coq/' + t.file)}}}): " + _tex(t.statement)
        for t in theorems
    ]
    lines += [r"\end{itemize}", ""]
    return lines
