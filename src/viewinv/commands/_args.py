"""Argument types of the commands: argparse ``type=`` callables built on the core's checks.

Each type parses the text (``int`` or ``float``), then asks the same check
the library applies to a Python argument (:mod:`viewinv.numeric._validate`,
:mod:`viewinv.proofs.settings`) what is wrong with the value, so a condition
and its wording are written once.  A refusal is an
:class:`argparse.ArgumentTypeError`; the ``viewinv`` parser prints it as one
line, ``viewinv verify: error: argument --max-points: must be a positive
integer, got '0'``, and exits with status 2.
"""

import argparse
from collections.abc import Callable

from viewinv.applications.plotting import figure_path_problem
from viewinv.numeric._validate import (
    direction_problem,
    integer_problem,
    prior_problem,
    probability_problem,
    ratio_problem,
    real_problem,
    seed_problem,
)
from viewinv.proofs.settings import max_points_problem

__all__ = [
    "direction",
    "figure_path",
    "finite_float",
    "floats",
    "integer",
    "likelihood_ratio",
    "max_points",
    "positive_float",
    "positive_int",
    "prior",
    "probability",
    "seed",
]


def _typed(text: str, parse: Callable, what: str, problem: Callable):
    """``parse(text)``, then ``problem(value)``; either failing is an ArgumentTypeError."""
    try:
        value = parse(text)
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}") from None
    return _checked(text, value, problem)


def _checked(text: str, value, problem: Callable):
    """``value`` (parsed from ``text``) if ``problem(value)`` is None, else an ArgumentTypeError."""
    reason = problem(value)
    if reason is not None:
        raise argparse.ArgumentTypeError(_as_typed(reason, repr(value), repr(text)))
    return value


def _as_typed(reason: str, seen: str, typed: str) -> str:
    """The check's reason naming the text the user typed instead of the parsed value."""
    if reason.endswith(f"got {seen}"):
        return reason[: len(reason) - len(seen)] + typed
    if reason.startswith(seen):
        return typed + reason[len(seen) :]
    return reason


def integer(text: str) -> int:
    """Any integer, negative ones included (seeds of the symbolic commands).

    Examples
    --------
    >>> integer("-500")
    -500
    >>> integer("x")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be an integer, got 'x'
    """
    return _typed(text, int, "an integer", integer_problem)


def positive_int(text: str) -> int:
    """An integer >= 1.

    Examples
    --------
    >>> positive_int("3")
    3
    >>> positive_int("0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a positive integer, got '0'
    """
    return _typed(text, int, "a positive integer", lambda v: integer_problem(v, minimum=1))


def max_points(text: str) -> int:
    """Claim 1's largest d: a positive integer up to the limit of :mod:`viewinv.proofs.settings`.

    Examples
    --------
    >>> max_points("100000")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: '100000' is more than the limit 400
    """
    return _typed(text, int, "a positive integer", max_points_problem)


def finite_float(text: str) -> float:
    """A finite number.

    Examples
    --------
    >>> finite_float("inf")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be finite, got 'inf'
    """
    return _typed(text, float, "a number", real_problem)


def positive_float(text: str) -> float:
    """A finite number > 0.

    Examples
    --------
    >>> positive_float("0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be finite and positive, got '0'
    """
    return _typed(text, float, "a number", lambda v: real_problem(v, positive=True))


def non_negative_float(text: str) -> float:
    """A finite number >= 0.

    Examples
    --------
    >>> non_negative_float("-1")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be finite and non-negative, got '-1'
    """
    return _typed(text, float, "a number", lambda v: real_problem(v, non_negative=True))


def probability(text: str) -> float:
    """A probability in (0, 1].

    Examples
    --------
    >>> probability("2")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a probability in (0, 1], got '2'
    """
    return _typed(text, float, "a probability in (0, 1]", probability_problem)


def likelihood_ratio(text: str) -> float:
    """A likelihood-ratio threshold: a finite number >= 1.

    Examples
    --------
    >>> likelihood_ratio("0.5")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a finite number >= 1, got '0.5'
    """
    return _typed(text, float, "a finite number >= 1", ratio_problem)


def floats(count: int) -> Callable[[str], tuple[float, ...]]:
    """A type for ``count`` comma-separated finite numbers (``X,Y,Z`` for three).

    Examples
    --------
    >>> floats(3)("0,0,1")
    (0.0, 0.0, 1.0)
    >>> floats(3)("0,0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be 3 finite numbers X,Y,Z, got '0,0'
    """
    shape = "X,Y,Z" if count == 3 else ",".join(["N"] * count)
    what = f"{count} finite numbers {shape}"

    def parse(text: str) -> tuple[float, ...]:
        return tuple(float(p) for p in text.split(","))

    def problem(values) -> str | None:
        bad = len(values) != count or any(real_problem(v) is not None for v in values)
        return f"must be {what}, got {values!r}" if bad else None

    def convert(text: str) -> tuple[float, ...]:
        return _typed(text, parse, what, problem)

    convert.__name__ = f"floats({count})"
    return convert


def prior(text: str) -> tuple[float, float]:
    """Tracking mode's ``S,SIGMA``: a finite position and a finite positive standard deviation.

    Text that is not two numbers gets :func:`floats`' message.

    Examples
    --------
    >>> prior("5,0.5")
    (5.0, 0.5)
    >>> prior("5,-1")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a finite position and a finite positive sigma, got '5,-1'
    """
    return _checked(text, floats(2)(text), prior_problem)


def seed(text: str) -> int:
    """A random seed: an integer >= 0 (the simulators' ``seed`` check; text is never a Generator).

    Examples
    --------
    >>> seed("-1")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be an integer >= 0, got '-1'
    """
    return _typed(text, int, "an integer >= 0", seed_problem)


def direction(text: str) -> tuple[float, float, float]:
    """A direction ``X,Y,Z``: three finite numbers, not all zero (the check of a ``Line``).

    Text that is not three finite numbers gets :func:`floats`' message.

    Examples
    --------
    >>> direction("0,0,2")
    (0.0, 0.0, 2.0)
    >>> direction("0,0,0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be non-zero, got [0, 0, 0]
    >>> direction("1,nan,0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be 3 finite numbers X,Y,Z, got '1,nan,0'
    """
    return _checked(text, floats(3)(text), direction_problem)


def figure_path(text: str) -> str:
    """Where to save a figure: a known suffix, in an existing directory (the plotting check).

    Examples
    --------
    >>> figure_path("x.gif")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must end in .png, .svg or .pdf, got 'x.gif'
    """
    return _typed(text, str, "a figure path", figure_path_problem)
