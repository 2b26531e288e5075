r"""Is a catalog expression a view invariant, how is it measured, and how is it written in the set?

:func:`express` answers for an expression ``f`` written by the user in the
scenario's coordinate names with point suffixes (``x_1/y_1``), parsed by the
safe parser (:func:`~viewinv.symbolic.expr.parse_expression`, never
evaluated):

* **not invariant**, with a witness: a kernel derivation of some view that
  kills every measurement of every point, hence every function of the
  measurements, but not ``f``.  Either a template of the model
  (:mod:`viewinv.symbolic.model`), its value on ``f`` a non-zero rational
  function (reduced exactly by python-flint) shown non-zero at an explicit
  integer point; or, for a view with at most as many measurements as
  coordinates (always tried after the templates, and the only derivations
  of a model counted on jets, which has no templates), its derivations
  :math:`E_a` (:math:`\partial/\partial a` plus the catalog motion
  :math:`J_p \delta p = -J_c e_a`) and the local :math:`D_c`, with the
  exact rational value on ``f`` at an explicit integer point
  (:mod:`viewinv.symbolic.catalog_shape`).  Or two views of one catalog on
  which the only possible measured form differs (below);
* **invariant**, proven: a measured form in each view, with the measurement
  model substituted minus ``f`` reducing to exactly zero
  (:func:`~viewinv.symbolic.lower.prove_invariance`).  In a view that
  measures the catalog itself at a rational value of its unknowns (the
  catalog's shape, :func:`~viewinv.symbolic.catalog_shape.identity_unknowns`)
  the only possible form is ``f`` in the measurements, proposed and proven
  (or refuted by two views); in any other view it is found by the linear
  ansatz of :mod:`viewinv.symbolic.search`.  When the set's generation is
  certified by rational coordinates (:mod:`viewinv.symbolic.generation`),
  ``f`` is rewritten in the set by substituting them, checked by
  substituting the set's catalog forms back; when it is certified on a
  cross-section (:mod:`viewinv.symbolic.cross_section`), ``f`` restricted to
  it and reduced by its relations, checked the same way;
* **not decided** otherwise (no measured form was found within
  ``--max-degree``), with the reason and exactly what was checked of the
  kernel derivations: "every kernel derivation kills it" (so it is algebraic
  over the invariant field) only when the model's templates, which span
  every view's kernel, were each checked exactly.
"""

from dataclasses import dataclass

import numpy as np
import sympy

from .catalog_shape import (
    VANISHING_POINTS,
    ViewWitness,
    catalog_form,
    identity_unknowns,
    point_derivations,
    view_witness,
)
from .cross_section import rewrite_on_section
from .expr import parse_expression
from .generation import Generation, _is_zero
from .lower import prove_invariance
from .model import OnePointModel, point_symbol
from .scenario import Candidate, slot_symbol
from .search import WEDGE_DEGREE, measured_in_view

__all__ = ["Membership", "express", "parse_catalog"]

#: Integer points tried to show a derivation's value non-zero.
_POINT_TRIES = 32


@dataclass(frozen=True)
class Membership:
    """The answer of :func:`express` for one expression.

    ``invariant`` is True (proven: ``measured`` holds in every view), False
    (``derivation`` does not kill it: ``derivation_value`` at ``point``) or
    None (``reason``).  ``rewritten`` is the expression in the set's
    generator symbols (``I1[1]``) when generation is certified.
    """

    expression: str
    points: tuple[int, ...]
    invariant: bool | None
    reason: str
    measured: tuple[str, ...] = ()
    derivation: str = ""
    point: tuple | None = None
    derivation_value: str = ""
    rewritten: str | None = None
    view_witness: ViewWitness | None = None

    def witness_text(self) -> str:
        """The witness of a False answer, in words: where the derivation or the views differ."""
        w = self.view_witness
        if w is None:
            at = ", ".join(f"{k} = {v}" for k, v in self.point)
            return f"its value at {at} is {self.derivation_value}"
        return (
            f"at the catalog {_assignment(w.catalog)}, view {w.view} gives {w.value_identity} "
            f"(= the expression) with {_assignment(w.identity)} and {w.value_other} with "
            f"{_assignment(w.other)}"
        )

    def _witness_json(self) -> dict:
        w = self.view_witness
        if w is None:
            return {
                "kind": "derivation",
                "derivation": self.derivation,
                "point": {k: str(v) for k, v in self.point},
                "value": self.derivation_value,
            }
        return {
            "kind": "two views",
            "view": w.view,
            "catalog": {k: str(v) for k, v in w.catalog},
            "unknowns": [{k: v for k, v in w.identity}, {k: v for k, v in w.other}],
            "values": [str(w.value_identity), str(w.value_other)],
        }

    def to_json(self) -> dict:
        return {
            "expression": self.expression,
            "points": list(self.points),
            "invariant": self.invariant,
            "reason": self.reason,
            "measured": list(self.measured),
            "witness": None if self.invariant is not False else self._witness_json(),
            "rewritten": self.rewritten,
        }


def parse_catalog(text: str, coordinates, d: int) -> sympy.Expr:
    """``text`` in the coordinates of ``d`` points (``x_1 .. z_d``), by the safe parser."""
    names = {f"{c.name}_{i + 1}": point_symbol(c, i) for i in range(d) for c in coordinates}
    return parse_expression(text, names, "--express")


def _assignment(pairs) -> str:
    return ", ".join(f"{k} = {v}" for k, v in pairs)


def _killed_text(model: OnePointModel, d: int, checked: int) -> str:
    """What was checked of the kernel derivations that all kill the expression."""
    if model.generators and all(r.complete(model.coordinates, d) for r in model.redundancy):
        return (
            f"every kernel derivation kills it (the model's {len(model.generators)} templates, "
            "which span every view's kernel, exactly), so it is algebraic over the field of "
            "invariants"
        )
    if model.generators:
        return (
            f"the model's {len(model.generators)} kernel templates kill it (exactly), but they "
            f"are not shown to span the kernel at {d} points"
        )
    if checked:
        return (
            f"no kernel templates (the model is counted on jets); the {checked} kernel "
            "derivations, at a point, of the views with at most as many measurements as "
            f"coordinates vanish on it at {VANISHING_POINTS} integer points each (evidence, "
            "not a proof)"
        )
    return (
        "no kernel derivation was checked (the model is counted on jets and no view has at most "
        "as many measurements as coordinates, with J_p of full rank at a drawn point)"
    )


def _derivation_witness(f, model, d, seed):
    """A kernel derivation not killing ``f``, its value and a point where it is non-zero."""
    coords = model.coordinates
    used = sorted({i for i in range(d) for c in coords if point_symbol(c, i) in f.free_symbols})
    rng = np.random.default_rng(seed % 2**63)
    for template in model.generators:
        groups = [[i] for i in used] if template.kind == "local" else [used]
        for group in groups:
            value = sympy.Add(
                *(
                    template.derivation.coefficient(c).xreplace(
                        {x: point_symbol(x, j) for x in coords}
                    )
                    * sympy.diff(f, point_symbol(c, j))
                    for j in group
                    for c in coords
                )
            )
            if value == 0 or _is_zero(value):
                continue
            label = template.name
            if template.kind == "local":
                label += f" on point {group[0] + 1}"
            found = _nonzero_at(value, rng)
            if found is not None:
                return label, *found
    return None


def _nonzero_at(value, rng):
    """An integer point where the non-zero rational function ``value`` is defined and non-zero."""
    gens = sorted(value.free_symbols, key=str)
    num, den = sympy.fraction(sympy.together(value))
    for _ in range(_POINT_TRIES):
        point = {g: sympy.Integer(int(rng.integers(-9, 10))) for g in gens}
        n, m = num.xreplace(point), den.xreplace(point)
        if m != 0 and n != 0:
            return tuple((str(g), point[g]) for g in gens), str(sympy.Rational(n, m))
    return None


def express(
    text: str,
    model: OnePointModel,
    d: int,
    generation: Generation | None,
    *,
    max_degree: int | None,
    seed: int = 0,
) -> Membership:
    """Decide whether ``text`` is a view invariant of ``d`` points, its measured form and rewriting.

    Examples
    --------
    >>> from viewinv.symbolic.invariants import find_invariants
    >>> from viewinv.symbolic.model import build_model
    >>> from viewinv.symbolic.presets import get_preset
    >>> found = find_invariants(get_preset("line"), 2)
    >>> model = build_model(get_preset("line"))
    >>> m = express("(x_1/y_1)**2", model, 2, found.generation, max_degree=4)
    >>> m.invariant, m.measured, m.rewritten
    (True, ('m1_1**2/m2_1**2',), 'I1[1]**2')
    >>> express("x_1", model, 2, found.generation, max_degree=4).invariant
    False
    """
    f = parse_catalog(text, model.coordinates, d)
    coords = model.coordinates
    used = tuple(
        i + 1 for i in range(d) if any(point_symbol(c, i) in f.free_symbols for c in coords)
    )
    shown = str(f)
    if not used:
        return Membership(
            shown, (), True, "a constant", (shown,) * len(model.scenario.views), rewritten=shown
        )
    max_degree = WEDGE_DEGREE if max_degree is None else max_degree
    witness = _derivation_witness(f, model, d, seed)
    if witness is not None:
        name, point, value = witness
        return Membership(
            shown,
            used,
            False,
            f"the kernel derivation {name} kills every measurement but not this expression",
            derivation=name,
            point=point,
            derivation_value=value,
        )
    at_point, checked = point_derivations(f, model, used, seed=seed)
    if at_point is not None:
        return Membership(
            shown,
            used,
            False,
            f"the kernel derivation {at_point.name} ({at_point.description()}) does not kill "
            "this expression",
            derivation=at_point.name,
            point=tuple((k, str(v)) for k, v in at_point.point),
            derivation_value=str(at_point.value),
        )
    to_slot = {
        point_symbol(c, i - 1): slot_symbol(c, s) for s, i in enumerate(used) for c in coords
    }
    catalog = f.xreplace(to_slot)
    k = len(used)
    forms, identities = [], []
    for v, view in enumerate(model.scenario.views):
        identity = identity_unknowns(view, coords, seed=seed + v)
        identities.append(identity)
        if identity is not None:
            forms.append(catalog_form(catalog, coords, k, identity[1]))
            continue
        form = measured_in_view(model, k, v, catalog, max_degree, seed + 7 * v)
        if form is None:
            return Membership(
                shown,
                used,
                None,
                f"{_killed_text(model, d, checked)}, but no measured form of degree <= "
                f"{max_degree} was found in view {v + 1} (--max-degree)",
            )
        forms.append(form)
    cand = Candidate("expression", k, catalog, tuple(forms), used, "express")
    proofs = prove_invariance(cand, model)
    for v, proof in enumerate(proofs):
        if proof.holds or identities[v] is None:
            continue
        found = view_witness(
            f, forms[v], model.scenario.views[v], v, coords, used, identities[v][0], seed=seed
        )
        reason = (
            f"view {v + 1} measures the catalog itself at {_assignment(identities[v][0])}, so "
            "its only possible measured form is the expression with each coordinate replaced by "
            "its measurement; that form does not prove (exact)"
        )
        if found is None:  # pragma: no cover - a non-zero residual is non-zero at most points
            return Membership(
                shown, used, None, reason + ", and no two views showing it were found"
            )
        return Membership(shown, used, False, reason, view_witness=found)
    if not all(p.holds for p in proofs):  # pragma: no cover - ansatz slip
        return Membership(shown, used, None, "the measured form found did not prove exactly")
    measured = tuple(cand.text()[1])
    rewritten = None
    reason = "proven: measured form with the model substituted minus the expression = 0 exactly"
    infinitesimal = [p.view for p in proofs if p.method == "infinitesimal"]
    if infinitesimal:
        views = ", ".join(map(str, infinitesimal))
        reason += (
            f" (in view(s) {views} infinitesimally: the view's Maurer-Cartan identity checked and "
            "every field at the identity killing the expression, symbolic/infinitesimal.py)"
        )
    if any(i is not None for i in identities):
        reason += (
            " (the expression in the measurements, the only possible form in a view that measures "
            "the catalog itself at some unknowns)"
        )
    rewriting = None if generation is None else generation.rewriting
    if rewriting is not None:
        g = sympy.factor(sympy.cancel(f.xreplace(dict(rewriting.solved))))
        values = dict(rewriting.generators)
        if g.free_symbols <= set(values) and _is_zero(g.xreplace(values) - f):
            rewritten = str(g)
            reason += "; rewritten in the set by its rational coordinates, checked by substitution"
        else:
            reason += (
                "; not rewritten: one coordinate of the certificate is not rational in the set"
            )
    elif generation is not None and generation.section is not None:
        g = rewrite_on_section(f, generation.section)
        if g is not None:
            rewritten = str(sympy.factor(g))
            reason += (
                "; rewritten in the set by the cross-section's relations, checked by substitution"
            )
        else:
            reason += "; not rewritten: the cross-section's relations left an algebraic coordinate"
    elif generation is not None and generation.tower is not None:
        reason += (
            "; not rewritten: the set's generation is certified by a tower of algebraic "
            "relations, and rewriting on a tower is not implemented"
        )
    elif generation is not None:
        reason += "; not rewritten: the set's generation is not certified by rational coordinates"
    return Membership(shown, used, True, reason, measured, rewritten=rewritten)
