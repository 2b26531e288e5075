r"""Equivalences by sign changes: maps of a view's unknowns found without a solve.

An equivalence of the cross-section certificate (:mod:`viewinv.symbolic.cross_section`)
is a sign change :math:`\sigma` of the catalog coordinates with a map
:math:`\tau` of a view's unknowns such that :math:`h(\sigma p, \tau(u)) = h(p, u)`
identically.  For a view of many unknowns (the homography's 8) the small
exact solve of the cross-section is out of reach, but the maps needed are
often sign changes themselves: for coplanar conics :math:`Q \mapsto D Q D`
with :math:`D = \mathrm{diag}(s_1, s_2, 1)` is undone by :math:`H \mapsto H D`
(:math:`\mathrm{adj}(H D) = \det D \, D^{-1} \mathrm{adj}(H)`, and the image
conic :math:`\mathrm{adj}(H)^T Q \, \mathrm{adj}(H)` is unchanged), a sign
change of the entries of :math:`H`.  Every sign vector :math:`t` of the
unknowns is tried: first at one integer point (the measurements compared in
exact rationals, a filter), then the survivor is proven by the identity
:math:`N(\sigma p, t u) D(p, u) - N(p, u) D(\sigma p, t u) = 0` of the reduced
numerator and denominator polynomials (a sign change of variables negates the
terms of odd degree in them: exact, no evaluation).  A sign change is its own
inverse, so :math:`\tau` is invertible (its Jacobian is :math:`\pm 1`).
"""

import functools
import itertools

import flint
import numpy as np

from .flintfield import flint_context, to_flint

__all__ = ["MAX_SIGN_UNKNOWNS", "local_sign_changes", "sign_equivalences", "sign_unknowns_map"]

#: Sign changes of the unknowns are tried in views of at most this many unknowns (2**n of them).
MAX_SIGN_UNKNOWNS = 8
#: Random integer coordinates of the filter's point: 1.._RANGE with a random sign.
_RANGE = 9


def _flip(poly, flipped: frozenset[int]):
    """``poly`` with the generators of index in ``flipped`` replaced by their negatives."""
    ctx = poly.context()
    return ctx.from_dict(
        {m: (-c if sum(int(m[j]) for j in flipped) % 2 else c) for m, c in poly.to_dict().items()}
    )


def _value(value, point) -> flint.fmpq | None:
    den = value.den(*point)
    return None if den == 0 else value.num(*point) / den


def _kept(compiled, flipped: frozenset[int]) -> bool:
    """Whether negating the generators ``flipped`` keeps every measurement: filtered, then exact."""
    values, args, plain = compiled
    at = [-a if j in flipped else a for j, a in enumerate(args)]
    if not all(_value(v, at) == p for v, p in zip(values, plain, strict=True)):
        return False
    return all(
        (_flip(v.num, flipped) * v.den - v.num * _flip(v.den, flipped)).is_zero() for v in values
    )


@functools.lru_cache(maxsize=16)
def _compiled(view, coords, seed) -> tuple | None:
    """The view's measurements in flint, the filter's point and their values there."""
    gens = [*coords, *view.unknowns]
    ctx = flint_context(gens)
    values = [to_flint(h, ctx, gens) for h in view.measurements]
    rng = np.random.default_rng((seed + 5) % 2**63)
    point = [int(rng.integers(1, _RANGE + 1)) * int(rng.choice((-1, 1))) for _ in gens]
    args = [flint.fmpq(v) for v in point]
    plain = [_value(v, args) for v in values]
    return None if None in plain else (values, args, plain)


def sign_unknowns_map(view, coords, signs, seed) -> tuple | None:
    """``tau = t * u`` (a sign vector ``t``) with ``h(signs * p, tau(u)) = h(p, u)``, proven.

    Parameters
    ----------
    view : View
        The view (its ``unknowns`` and ``measurements`` in the coordinate names).
    coords : sequence of sympy.Symbol
        The catalog coordinates, in the order of ``signs``.
    signs : sequence of int
        The coordinates' sign change, ``1`` or ``-1`` each.
    seed : int
        Seed of the filter's point.

    Returns
    -------
    The pairs ``(u, t_u * u)`` of the first sign vector that keeps every
    measurement identically, or None (none does, or the view has more than
    :data:`MAX_SIGN_UNKNOWNS` unknowns).
    """
    return _sign_unknowns_map(view, tuple(coords), tuple(signs), seed)


@functools.lru_cache(maxsize=1024)
def _sign_unknowns_map(view, coords: tuple, signs: tuple, seed) -> tuple | None:
    """:func:`sign_unknowns_map`, cached (the sections tried ask for the same sign changes)."""
    us = list(view.unknowns)
    if len(us) > MAX_SIGN_UNKNOWNS:
        return None
    compiled = _compiled(view, coords, seed)
    if compiled is None:
        return None
    moved = frozenset(j for j, s in enumerate(signs) if s == -1)
    n = len(coords)
    for t in itertools.product((1, -1), repeat=len(us)):
        flipped = moved | {n + j for j, s in enumerate(t) if s == -1}
        if _kept(compiled, flipped):
            return tuple((u, s * u) for u, s in zip(us, t, strict=True))
    return None


def sign_equivalences(view, coords, seed) -> tuple[tuple[int, ...], ...]:
    """The coordinates' sign changes that a sign change of the view's unknowns undoes (proven)."""
    return tuple(
        signs
        for signs in itertools.product((1, -1), repeat=len(coords))
        if sign_unknowns_map(view, coords, signs, seed) is not None
    )


@functools.lru_cache(maxsize=16)
def local_sign_changes(view, coords, seed) -> tuple[tuple[int, ...], ...]:
    """Sign changes of one point's coordinates that keep every measurement, the unknowns unchanged.

    Filtered at a rational point, then proven: each measurement with those
    coordinates negated equals itself (numerator and denominator, exactly).
    """
    compiled = _compiled(view, tuple(coords), seed)
    if compiled is None:
        return ()
    out = []
    for signs in itertools.product((1, -1), repeat=len(coords)):
        if all(s == 1 for s in signs):
            continue
        if _kept(compiled, frozenset(j for j, s in enumerate(signs) if s == -1)):
            out.append(signs)
    return tuple(out)
