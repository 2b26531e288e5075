r"""The recorded primes of the certificates, and the choice of one that the model does not meet.

Why.  A rank modulo :math:`p` at an explicit point is a lower bound of the
generic rank whatever :math:`p` (the certificate never depends on luck), but
it is *tight* only if reducing the model modulo :math:`p` keeps its shape.
A coefficient divisible by :math:`p` vanishes modulo :math:`p`: in
``x/(2305843009213693951*z - r)`` the coefficient is :math:`2^{61} - 1`
itself, so modulo that prime the measurement no longer depends on ``z`` and
the bounds loosen (upper 5, lower 3 at d = 3, where the count is 3).  Such a
model is computed modulo the next recorded prime instead, and the result
says which prime was used and why.

The coefficients checked are the numbers written in the measurements and
the candidates (numerators and denominators), and the coefficients of the
measurements expanded as reduced quotients of polynomials (a sum of
written numbers can meet the prime too).
"""

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import flint
import sympy

from viewinv.errors import ViewinvError

from .flintfield import flint_context, ordered_generators, to_flint
from .rank import PRIME
from .scenario import Scenario
from .series import INT64_PRIME_LIMIT

__all__ = ["JET_PRIMES", "PRIMES", "PrimeChoice", "choose_prime", "prime_text"]

#: The certificate primes of the symbolic engine, tried in order (2**61 - 1 first).
PRIMES = (PRIME, 2305843009213693921, 2305843009213693907)


def _primes_below(limit: int, count: int) -> tuple[int, ...]:
    out = []
    n = limit - 1
    while len(out) < count:
        if flint.fmpz(n).is_prime():
            out.append(n)
        n -= 1
    return tuple(out)


#: The primes of the jet engine, tried in order: the three largest whose products of residues
#: fit in 64-bit integers (p**2 < 2**63), so that the series arithmetic runs in numpy int64:
#: 3037000493, 3037000453, 3037000429 (computed, not written, so that no test strategy picks
#: them up as an integer of interest).
JET_PRIMES = _primes_below(INT64_PRIME_LIMIT, 3)


def prime_text(p: int) -> str:
    """``2**61 - 1`` for the default prime, the number otherwise."""
    return "2**61 - 1" if p == PRIME else str(p)


@dataclass(frozen=True)
class PrimeChoice:
    """The prime used and, when it is not the first one asked for, why."""

    prime: int
    note: str = ""


def _coefficients(exprs: Iterable[sympy.Expr]) -> set[int]:
    """Numerators and denominators of the numbers in ``exprs``, and of their expanded forms."""
    out: set[int] = set()
    for e in exprs:
        e = sympy.sympify(e)
        for a in e.atoms(sympy.Rational):
            out.update((abs(int(a.p)), int(a.q)))
        gens = ordered_generators(e.free_symbols)
        try:
            value = to_flint(e, flint_context(gens), gens)
        except (ViewinvError, ZeroDivisionError):  # not rational, or a zero denominator:
            continue  # the written numbers above still count; the candidate is rejected later
        for poly in (value.num, value.den):
            for c in poly.coeffs():
                out.update((abs(int(c.p)), int(c.q)))
    out.discard(0)
    return out


def _model_expressions(scenario: Scenario) -> list[sympy.Expr]:
    exprs = [m for v in scenario.views for m in v.measurements]
    for c in scenario.candidates:
        exprs += [c.catalog, *c.measured]
    return exprs


def choose_prime(scenario: Scenario, primes: Sequence[int]) -> PrimeChoice:
    """The first of ``primes`` that divides none of the model's coefficients.

    Raises
    ------
    ViewinvError
        When every one of ``primes`` divides some coefficient.
    """
    coefficients = _coefficients(_model_expressions(scenario))
    met = {}
    for p in primes:
        hits = sorted(c for c in coefficients if c % p == 0)
        if not hits:
            if p == primes[0]:
                return PrimeChoice(p)
            first = primes[0]
            return PrimeChoice(
                p,
                f"modulo {prime_text(p)}, not {prime_text(first)}: the model's coefficient "
                f"{met[first][0]} is divisible by {prime_text(first)}",
            )
        met[p] = hits
    raise ViewinvError(
        "every recorded prime divides a coefficient of the model: "
        + "; ".join(f"{prime_text(p)} divides {hits[0]}" for p, hits in met.items())
    )
