"""Copies of proven invariants: their catalog forms, and their exact forms on a section.

A copy ``I[i, j, ..]`` of an invariant is its catalog form with slot ``s``'s
coordinates renamed to point ``i_s``'s (:func:`copy_expression`).  The
generation certificates restrict many copies to one cross-section (some
coordinates fixed to integers, the others free) and reduce them in flint.
Renaming and then converting a sympy expression walks its tree once per copy;
:class:`CopyForms` converts each invariant once, in its slot symbols, and
composes the numerator and denominator with the section's images of the slots
(a free coordinate or a fixed integer), then reduces.  The reduced pair is
canonical (:class:`~viewinv.symbolic.flintfield.FlintRational`), so it is the
same pair as the conversion of the renamed, restricted expression: a property
test compares the two.
"""

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import flint
import sympy

from viewinv.errors import ViewinvError

from .flintfield import FlintRational, flint_context, to_flint
from .lower import Copy
from .model import point_symbol
from .scenario import Candidate, slot_symbol

__all__ = ["CopyForms", "copy_expression", "copy_expressions", "restricted_form", "section_form"]


def copy_expression(cand: Candidate, points: tuple[int, ...], coordinates) -> sympy.Expr:
    """The catalog form of ``cand`` on the 1-based ``points``, in ``x_1, y_2, ...``."""
    return _copy_expression(cand.catalog, tuple(points), tuple(coordinates))


@functools.lru_cache(maxsize=4096)
def _copy_expression(catalog, points, coordinates) -> sympy.Expr:
    # Cached: the root passes, the certificates and the witnesses rename the same copies.
    return catalog.xreplace(
        {
            slot_symbol(c, s): point_symbol(c, i - 1)
            for s, i in enumerate(points)
            for c in coordinates
        }
    )


@dataclass(frozen=True)
class CopyForms:
    """``copy -> catalog form`` for copies of ``invariants`` (the certificates' ``expression``).

    Calling it gives the sympy form (:func:`copy_expression`); :meth:`on_section` the
    reduced flint form on a section, composed from the invariant's own form.
    """

    invariants: tuple[Candidate, ...]
    coordinates: tuple[sympy.Symbol, ...]

    @functools.cached_property
    def _by_name(self) -> dict[str, Candidate]:
        return {c.name: c for c in self.invariants}

    def _candidate(self, copy: Copy) -> Candidate:
        return self._by_name[copy.candidate]

    def __call__(self, copy: Copy) -> sympy.Expr:
        return copy_expression(self._candidate(copy), copy.points, self.coordinates)

    def on_section(
        self, copy: Copy, fixed: Mapping[sympy.Symbol, object], free: Sequence[sympy.Symbol]
    ) -> FlintRational:
        """The copy's catalog form with ``fixed`` substituted, over ``free`` (reduced, exact).

        Raises :class:`~viewinv.errors.ViewinvError` when one of the copy's coordinates is
        neither fixed nor free, or when the section is a pole of the copy.
        """
        cand = self._candidate(copy)
        form = _slot_form(cand.catalog, cand.arity, self.coordinates)
        if form is None:  # not a rational function of its slots: the sympy route says why
            return restricted_form(self(copy), fixed, free)
        ctx = flint_context(free)
        gens = ctx.gens()
        index = {z: j for j, z in enumerate(free)}
        images = []
        for s in range(cand.arity):
            for c in self.coordinates:
                z = point_symbol(c, copy.points[s] - 1)
                if z in fixed:
                    value = sympy.Rational(fixed[z])
                    images.append(ctx.constant(flint.fmpq(int(value.p), int(value.q))))
                elif z in index:
                    images.append(gens[index[z]])
                else:
                    raise ViewinvError(f"{z} of the copy {copy} is neither fixed nor free")
        num, den = form.num.compose(*images, ctx=ctx), form.den.compose(*images, ctx=ctx)
        if den.is_zero():
            raise ViewinvError(f"the section is a pole of the copy {copy}")
        return FlintRational.make(num, den)


@functools.lru_cache(maxsize=256)
def _slot_form(catalog, arity: int, coordinates) -> FlintRational | None:
    """The catalog form over its slot symbols (slot by slot, the coordinates in order)."""
    slots = [slot_symbol(c, s) for s in range(arity) for c in coordinates]
    try:
        return to_flint(catalog, flint_context(slots), slots)
    except ViewinvError:
        return None


def copy_expressions(invariants, coordinates) -> CopyForms:
    """``copy -> catalog form`` for copies of ``invariants`` (the certificates' ``expression``)."""
    return CopyForms(tuple(invariants), tuple(coordinates))


def section_form(expression, copy: Copy, fixed, free) -> FlintRational:
    """``expression(copy)`` with ``fixed`` substituted, as a flint rational function of ``free``.

    Composed by :meth:`CopyForms.on_section` when ``expression`` is one, else converted.
    """
    if isinstance(expression, CopyForms):
        return expression.on_section(copy, fixed, free)
    return restricted_form(expression(copy), fixed, free)


def restricted_form(expr: sympy.Expr, fixed, free) -> FlintRational:
    """``expr`` with ``fixed`` substituted, converted to a flint rational function of ``free``."""
    return to_flint(expr.xreplace(dict(fixed)), flint_context(free), free)
