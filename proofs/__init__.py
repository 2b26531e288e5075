"""Machine-checked claims of McKee, Derksen and Christian (JGCD 2022), one module each.

Each ``claim_*`` module defines exactly one :class:`~.claim.Claim` (number,
key, title, the paper's equations and ``run``) and returns a
:class:`~.certificate.Certificate` whose ``passed`` is computed from exact
checks only.  :data:`CLAIMS` holds them in order of number; :func:`run_all`
runs them; ``viewinv verify`` prints the result and ``viewinv derive``
renders it as a document (:mod:`.document`).

The claim modules are found by name (:mod:`pkgutil`, every module whose name
starts with ``claim_``) rather than listed here: adding a claim is one new
module, with nothing to copy into this package.  A list would have to be
kept in step with the modules by hand, which is what this registry replaces;
:func:`~.claim.collect_claims` checks at import that each module defines one
Claim, that the numbers are 1..N without gaps and that the keys are unique,
so a missing or doubled claim is an error, never a silent gap.  The table
below is generated from :data:`CLAIMS` when the package is imported.

"""

import importlib
import pkgutil
import time
from collections.abc import Callable
from dataclasses import dataclass

from .certificate import Certificate, Check, Table
from .claim import Claim, collect_claims, module_claim
from .settings import DEFAULT_MAX_POINTS, MAX_POINTS_LIMIT, validate_max_points

__all__ = [
    "CLAIMS",
    "DEFAULT_MAX_POINTS",
    "MAX_POINTS_LIMIT",
    "Certificate",
    "Check",
    "Claim",
    "Run",
    "Table",
    "run_all",
]

#: The prefix that makes a module of this package a claim module.
CLAIM_MODULE_PREFIX = "claim_"


def _claim_modules() -> list:
    """Every ``claim_*`` module of this package, imported, in order of name."""
    names = sorted(
        m.name
        for m in pkgutil.iter_modules(__path__)
        if not m.ispkg and m.name.startswith(CLAIM_MODULE_PREFIX)
    )
    return [importlib.import_module(f"{__name__}.{name}") for name in names]


_CLAIM_MODULES = _claim_modules()
#: Every claim, in order of number (1..N), one per ``claim_*`` module.
#: Every claim of the paper, in order of number (one per ``claim_*`` module).
CLAIMS: tuple[Claim, ...] = collect_claims(_CLAIM_MODULES)


def _claims_table(modules: list) -> str:
    """The reST table of the claims of ``modules`` for this package's docstring."""
    entries = sorted(((module_claim(m), m.__name__) for m in modules), key=lambda e: e[0].number)
    rows = [("claim", "module", "equations", "title")] + [
        (str(c.number), f":mod:`{name}`", c.equations, c.title) for c, name in entries
    ]
    widths = [max(len(row[k]) for row in rows) for k in range(4)]
    rule = "  ".join("=" * w for w in widths)

    def line(row) -> str:
        return "  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip()

    return "\n".join([rule, line(rows[0]), rule, *(line(r) for r in rows[1:]), rule, ""])


if __doc__:  # None under python -OO
    __doc__ += _claims_table(_CLAIM_MODULES)


@dataclass(frozen=True)
class Run:
    """The certificates of one run of every claim, and the settings it used."""

    certificates: tuple[Certificate, ...]
    max_points: int
    seconds: float

    @property
    def passed(self) -> bool:
        return bool(self.certificates) and all(c.passed for c in self.certificates)

    def to_json(self) -> dict:
        """The JSON object of ``viewinv verify --json``."""
        return {
            "passed": self.passed,
            "max_points": self.max_points,
            "seconds": round(self.seconds, 4),
            "claims": [c.to_json() for c in self.certificates],
        }


def run_all(
    max_points: int = DEFAULT_MAX_POINTS,
    *,
    progress: Callable[[int, int, Claim | None], None] | None = None,
) -> Run:
    """Certify every claim of :data:`CLAIMS`, in order.

    Parameters
    ----------
    max_points : int
        The largest number of points checked one by one (claim 1 checks every
        d up to it; claims that run full engine counts stop earlier, see
        their modules).
    progress : callable, optional
        Called as ``progress(done, total, claim)`` before each claim and as
        ``progress(total, total, None)`` at the end.
    """
    validate_max_points(max_points)
    start = time.perf_counter()
    certificates = []
    for done, claim in enumerate(CLAIMS):
        if progress is not None:
            progress(done, len(CLAIMS), claim)
        certificates.append(claim.run(max_points))
    if progress is not None:
        progress(len(CLAIMS), len(CLAIMS), None)
    return Run(tuple(certificates), max_points, time.perf_counter() - start)
