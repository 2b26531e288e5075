"""Exceptions shared by every part of viewinv.

All are subclasses of :class:`ValueError`, so ``except ValueError`` keeps
working for callers that do not care about the finer kinds.  Messages state
the condition that failed and the value seen.
"""

__all__ = [
    "ClaimError",
    "DegenerateGeometryError",
    "InputFileError",
    "OptionalDependencyError",
    "ScenarioError",
    "TooLargeError",
    "ViewinvError",
]


class ViewinvError(ValueError):
    """Base class of every error viewinv raises on purpose."""


class ScenarioError(ViewinvError):
    """A scenario (TOML file or preset) is malformed or outside the grammar."""


class TooLargeError(ViewinvError):
    """An input is refused up front because it would take too long or too much memory."""


class InputFileError(ViewinvError):
    """A data file (catalog, observations) is missing or malformed."""


class DegenerateGeometryError(ViewinvError):
    """The geometry has no well-defined answer (point on the line, parallel bearings, ...)."""


class ClaimError(ViewinvError):
    """A claim of :mod:`viewinv.proofs`, its certificate or the collection of claims is malformed."""


class OptionalDependencyError(ViewinvError):
    """An optional package that a feature needs is not installed (matplotlib for figures)."""
