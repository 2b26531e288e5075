"""Settings shared by the claim modules: how many points the per-d checks go up to.

Claim 1 and the claims that count or check something for d = 1..D points
take ``max_points`` (D); its default and its limit live here, once, with the
check every claim and the command line use.
"""

from viewinv.numeric._validate import integer_error, integer_problem

__all__ = ["DEFAULT_MAX_POINTS", "MAX_POINTS_LIMIT", "max_points_problem", "validate_max_points"]

#: Default largest number of points checked one by one (the issue asks for at least 50).
DEFAULT_MAX_POINTS = 50
#: Largest accepted ``max_points``; each d is a full Lie closure, so the cost grows with d^2.
MAX_POINTS_LIMIT = 400


def max_points_problem(max_points) -> str | None:
    """What is wrong with ``max_points`` (a positive integer up to :data:`MAX_POINTS_LIMIT`), or None.

    The one statement of the bounds, for :func:`validate_max_points` and the
    command line's ``--max-points``.

    Examples
    --------
    >>> max_points_problem(0)
    'must be a positive integer, got 0'
    >>> max_points_problem(401)
    '401 is more than the limit 400'
    """
    return integer_problem(max_points, minimum=1, maximum=MAX_POINTS_LIMIT)


def validate_max_points(max_points) -> int:
    """``max_points`` as a positive int up to :data:`MAX_POINTS_LIMIT`, or an error saying why not.

    Raises :class:`~viewinv.errors.ViewinvError` for a non-integer or a value
    below 1, :class:`~viewinv.errors.TooLargeError` above the limit.

    Examples
    --------
    >>> validate_max_points(7)
    7
    >>> validate_max_points(10_000)
    Traceback (most recent call last):
    ...
    viewinv.errors.TooLargeError: max_points 10000 is more than the limit 400
    """
    problem = max_points_problem(max_points)
    if problem is not None:
        raise integer_error("max_points", problem)
    return int(max_points)
