"""Machine-checked claims of McKee, Derksen and Christian (JGCD 2022), one module each.

=====  =================================  ====================  =========================================
claim  module                             equations             what is certified
=====  =================================  ====================  =========================================
1      :mod:`.claim_lie_algebra`          Eqs. 17-20            rank 2d + 1 of the Lie algebra, n <= d
2      :mod:`.claim_catalog_angle`        Eqs. 22-24            the catalog angle does not depend on r
3      :mod:`.claim_bearing_angle`        Eqs. 25-27            the same angle from bearings and pixels
4      :mod:`.claim_independence`         Sec. IV.C             the d angles are independent: n = d
5      :mod:`.claim_viewpoints`           Eq. 21, Sec. III.C    three viewpoints: colinear or nothing
6      :mod:`.claim_nonlinear_paths`      Sec. III.C            no invariants off a line
7      :mod:`.claim_dlt`                  Eqs. 28-35            the DLT chain and its optimality
8      :mod:`.claim_literature`           Sec. I, ref. 10       2d and 2d - 3 for a fixed camera
=====  =================================  ====================  =========================================

Each module's function returns a :class:`~.certificate.Certificate` whose
``passed`` is computed from exact checks only.  :func:`run_all` runs them in
order; ``viewinv verify`` prints the result and ``viewinv derive`` renders
it as a document (:mod:`.document`).
"""

import time
from collections.abc import Callable
from dataclasses import dataclass

from .certificate import Certificate, Check, Table
from .claim_bearing_angle import bearing_angle_certificate
from .claim_catalog_angle import catalog_angle_certificate
from .claim_dlt import dlt_certificate
from .claim_independence import independence_certificate
from .claim_lie_algebra import lie_algebra_certificate
from .claim_literature import literature_certificate
from .claim_nonlinear_paths import nonlinear_paths_certificate
from .claim_viewpoints import viewpoints_certificate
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


@dataclass(frozen=True)
class Claim:
    """A registered claim: its number, key, the paper's equations and how to certify it."""

    number: int
    key: str
    equations: str
    certify: Callable[[int], Certificate]

    def run(self, max_points: int = DEFAULT_MAX_POINTS) -> Certificate:
        return self.certify(max_points)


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


def _ignore_points(function: Callable[[], Certificate]) -> Callable[[int], Certificate]:
    def certify(max_points: int) -> Certificate:
        validate_max_points(max_points)
        return function()

    return certify


CLAIMS: tuple[Claim, ...] = (
    Claim(1, "lie-algebra", "Eqs. 17-20", lie_algebra_certificate),
    Claim(2, "catalog-angle", "Eqs. 22-24", _ignore_points(catalog_angle_certificate)),
    Claim(3, "bearing-angle", "Eqs. 25-27", _ignore_points(bearing_angle_certificate)),
    Claim(4, "independence", "Sec. IV.C, Eq. 20", independence_certificate),
    Claim(5, "viewpoints", "Eq. 21, Sec. III.C", viewpoints_certificate),
    Claim(6, "nonlinear-paths", "Sec. III.C", nonlinear_paths_certificate),
    Claim(7, "dlt", "Eqs. 28-35", dlt_certificate),
    Claim(8, "literature", "Sec. I, ref. 10", literature_certificate),
)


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
