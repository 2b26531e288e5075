"""Certificates: what a machine-checked claim of the paper carries.

A :class:`Certificate` is the outcome of one claim of :mod:`viewinv.proofs`
(built by :meth:`.claim.Claim.certificate`, which takes the claim's number,
key, title and equations from its registry entry): the claim in one
sentence, the equations of the paper it covers, how it was checked, and
the exact evidence, as a tuple of :class:`Check` (each an exact comparison
that came out true or false) and of :class:`Table` (rank tables and the
like).  ``passed`` is not an input: it is computed from the checks, so a
certificate cannot claim more than its evidence shows.  A certificate with
no checks does not pass.

Everything in a certificate except ``seconds`` is deterministic (the
evaluation points are drawn from recorded seeds), so the derivations
document rendered from certificates (:mod:`viewinv.proofs.document`) is
reproducible text.
"""

from collections.abc import Callable
from dataclasses import dataclass, field

from viewinv.errors import ClaimError, ViewinvError

__all__ = ["Certificate", "Check", "Table", "illustrate"]


@dataclass(frozen=True)
class Check:
    """One exact comparison inside a claim.

    Parameters
    ----------
    name : str
        What is compared, in words or symbols, e.g. ``"[D, d/dr] = d/dz"``.
    equation : str
        The paper's equation(s) or section it checks, e.g. ``"Eq. 18"``.
    passed : bool
        The outcome of the exact comparison (``==`` on canonical forms, an
        exact rank, an exact zero residual; never a float tolerance).
    evidence : str
        The computed result in plain text, e.g. ``"residual 0"`` or
        ``"rank 3 over Q(x, y, z, r)"``.
    latex : str
        The computed identity as a LaTeX formula (no ``$``), for the
        derivations document; may be empty.
    """

    name: str
    equation: str
    passed: bool
    evidence: str
    latex: str = ""

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "equation": self.equation,
            "passed": self.passed,
            "evidence": self.evidence,
        }


@dataclass(frozen=True)
class Table:
    """A small table of exact values (ranks, counts) computed by a claim.

    Every row has one entry per column, or :class:`~viewinv.errors.ClaimError`.
    """

    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[object, ...], ...]

    def __post_init__(self):
        for row in self.rows:
            if len(row) != len(self.columns):
                raise ClaimError(
                    f"table {self.title!r}: a row has {len(row)} entries for "
                    f"{len(self.columns)} columns: {row!r}"
                )

    def to_json(self) -> dict:
        return {
            "title": self.title,
            "columns": list(self.columns),
            "rows": [list(r) for r in self.rows],
        }


@dataclass(frozen=True)
class Certificate:
    """A machine-checked claim of the paper and its exact evidence.

    Parameters
    ----------
    number : int
        The claim's number in :data:`viewinv.proofs.CLAIMS` (1..N).
    key : str
        A short stable identifier, e.g. ``"lie-algebra"``.
    title : str
        A few words for tables.
    claim : str
        The claim in one sentence.
    equations : str
        The equations or sections of the paper it covers, e.g. ``"Eqs. 17-20"``.
    method : str
        How the evidence is computed, in one or two sentences.
    checks : tuple of Check
        The exact comparisons; the certificate passes when there is at least
        one and all passed.
    summary : str
        The evidence in short (one line), built from the computed values.
    seconds : float
        Wall-clock time of the computation (the only non-deterministic field).
    tables : tuple of Table
        Rank tables and the like.
    argument : tuple of str
        The written argument the checks support (paragraphs), e.g. the
        structural all-d argument of claim 1.
    illustration : str
        A floating-point illustration (e.g. with :mod:`viewinv.numeric`); it
        is never evidence and plays no part in ``passed``.
    """

    number: int
    key: str
    title: str
    claim: str
    equations: str
    method: str
    checks: tuple[Check, ...]
    summary: str
    seconds: float
    tables: tuple[Table, ...] = ()
    argument: tuple[str, ...] = ()
    illustration: str = ""
    passed: bool = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "checks", tuple(self.checks))
        object.__setattr__(self, "tables", tuple(self.tables))
        object.__setattr__(self, "argument", tuple(self.argument))
        object.__setattr__(self, "passed", bool(self.checks) and all(c.passed for c in self.checks))

    @property
    def failed(self) -> tuple[Check, ...]:
        """The checks that did not pass."""
        return tuple(c for c in self.checks if not c.passed)

    def to_json(self) -> dict:
        """A JSON-ready dict (one entry of ``viewinv verify --json``)."""
        return {
            "number": self.number,
            "key": self.key,
            "title": self.title,
            "claim": self.claim,
            "equations": self.equations,
            "method": self.method,
            "passed": self.passed,
            "summary": self.summary,
            "seconds": round(self.seconds, 4),
            "checks": [c.to_json() for c in self.checks],
            "tables": [t.to_json() for t in self.tables],
            "argument": list(self.argument),
            "illustration": self.illustration,
        }


def illustrate(make: Callable[[], str]) -> str:
    """Run a floating-point illustration; if :mod:`viewinv.numeric` cannot provide it, say why.

    An illustration is never evidence, so a missing or refusing numeric
    function is reported in its text instead of failing the claim.
    """
    try:
        return make()
    except (ImportError, ViewinvError) as exc:
        return f"numeric illustration unavailable: {type(exc).__name__}: {exc}"
