"""One registry entry per claim: its number, key, title, the paper's equations and how to run it.

Each ``claim_*`` module of :mod:`viewinv.proofs` defines exactly one
:class:`Claim` (by convention ``CLAIM``, at the end of the module) and builds
its certificates with :meth:`Claim.certificate`, which copies the entry's
number, key, title and equations into the :class:`~.certificate.Certificate`;
so each of them is written once, in the entry.

:func:`collect_claims` checks a set of claim modules and returns their
claims in order: every module defines exactly one :class:`Claim`, the
numbers are 1..N without gaps and the keys are unique.  Anything else is a
:class:`~viewinv.errors.ClaimError` naming the modules involved, raised when
:mod:`viewinv.proofs` is imported, so a broken registry cannot reach
``viewinv verify``.
"""

import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from types import ModuleType

from viewinv.errors import ClaimError
from viewinv.numeric._validate import integer_problem

from .certificate import Certificate, Check, Table
from .settings import validate_max_points

__all__ = ["KEY_PATTERN", "Claim", "collect_claims", "module_claim", "without_max_points"]

#: A claim's key: lower-case words joined by hyphens, e.g. ``lie-algebra``.
KEY_PATTERN = re.compile(r"[a-z0-9]+(?:-[a-z0-9]+)*")


@dataclass(frozen=True)
class Claim:
    """A claim of the paper as :mod:`viewinv.proofs` registers it.

    Parameters
    ----------
    number : int
        Its place in :data:`viewinv.proofs.CLAIMS`, from 1.
    key : str
        A short stable identifier, e.g. ``"lie-algebra"`` (:data:`KEY_PATTERN`).
    title : str
        A few words for tables.
    equations : str
        The equations or sections of the paper it covers, e.g. ``"Eqs. 17-20"``.
    run : callable
        ``run(max_points) -> Certificate``: certify the claim, checking per-d
        instances for d = 1..max_points where the claim has them.

    Examples
    --------
    >>> Claim(0, "k", "t", "Eq. 1", print)
    Traceback (most recent call last):
    ...
    viewinv.errors.ClaimError: claim 'k': number must be a positive integer, got 0
    """

    number: int
    key: str
    title: str
    equations: str
    run: Callable[[int], Certificate]

    def __post_init__(self):
        problem = _entry_problem(self)
        if problem is not None:
            raise ClaimError(f"claim {self.key!r}: {problem}")

    def certificate(
        self,
        *,
        statement: str,
        method: str,
        checks: Iterable[Check],
        summary: str,
        seconds: float,
        tables: Iterable[Table] = (),
        argument: Iterable[str] = (),
        illustration: str = "",
    ) -> Certificate:
        """The certificate of this claim: number, key, title and equations from the entry.

        Parameters
        ----------
        statement : str
            The claim in one sentence (the certificate's ``claim``).
        method, checks, summary, seconds, tables, argument, illustration
            As in :class:`~.certificate.Certificate`.
        """
        return Certificate(
            number=self.number,
            key=self.key,
            title=self.title,
            claim=statement,
            equations=self.equations,
            method=method,
            checks=tuple(checks),
            summary=summary,
            seconds=seconds,
            tables=tuple(tables),
            argument=tuple(argument),
            illustration=illustration,
        )


def _entry_problem(claim: Claim) -> str | None:
    """What is wrong with one entry's fields, or None."""
    problem = integer_problem(claim.number, minimum=1)
    if problem is not None:
        return f"number {problem}"
    if not isinstance(claim.key, str) or not KEY_PATTERN.fullmatch(claim.key):
        return f"key must be lower-case words joined by hyphens, got {claim.key!r}"
    for name in ("title", "equations"):
        value = getattr(claim, name)
        if not isinstance(value, str) or not value.strip():
            return f"{name} must be a non-empty string, got {value!r}"
    if not callable(claim.run):
        return f"run must be callable, got {claim.run!r}"
    return None


def without_max_points(certify: Callable[[], Certificate]) -> Callable[[int], Certificate]:
    """``run`` for a claim with no per-d instances: check ``max_points``, then certify.

    Examples
    --------
    >>> without_max_points(lambda: None)(0)
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: max_points must be a positive integer, got 0
    """

    def run(max_points: int) -> Certificate:
        validate_max_points(max_points)
        return certify()

    run.__module__, run.__name__, run.__qualname__ = (
        certify.__module__,
        certify.__name__,
        certify.__qualname__,
    )
    run.__doc__ = certify.__doc__
    return run


def module_claim(module: ModuleType) -> Claim:
    """The one :class:`Claim` a claim module defines, or a ClaimError saying why not."""
    found = [name for name, value in vars(module).items() if isinstance(value, Claim)]
    if len(found) != 1:
        listed = ", ".join(found) if found else "none"
        raise ClaimError(
            f"claim module {module.__name__} must define exactly one Claim, found "
            f"{len(found)} ({listed})"
        )
    return getattr(module, found[0])


def collect_claims(modules: Iterable[ModuleType]) -> tuple[Claim, ...]:
    """The claims of ``modules``, in order of number, after checking the registry is sound.

    Parameters
    ----------
    modules : iterable of module
        The claim modules, each defining exactly one :class:`Claim`.

    Raises
    ------
    ClaimError
        When a module defines no Claim or several, when the numbers are not
        1..N without gaps (N the number of modules), or when a key is used
        twice.
    """
    owners = {module.__name__: module_claim(module) for module in modules}
    by_number: dict[int, list[str]] = {}
    by_key: dict[str, list[str]] = {}
    for name, claim in owners.items():
        by_number.setdefault(claim.number, []).append(name)
        by_key.setdefault(claim.key, []).append(name)
    for label, groups in (("number", by_number), ("key", by_key)):
        for value, names in groups.items():
            if len(names) > 1:
                raise ClaimError(
                    f"claim {label} {value!r} is defined by {len(names)} modules: "
                    f"{', '.join(sorted(names))}"
                )
    expected = list(range(1, len(owners) + 1))
    if sorted(by_number) != expected:
        missing = sorted(set(expected) - set(by_number))
        raise ClaimError(
            f"claim numbers must be 1..{len(owners)} without gaps, got {sorted(by_number)} "
            f"(missing {missing})"
        )
    return tuple(sorted(owners.values(), key=lambda c: c.number))
