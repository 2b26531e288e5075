r"""When do three viewpoints leave invariants?  The factored determinant of Sec. III.C.

For a camera of known attitude at :math:`q`, the derivation killing the
point's image is :math:`D_i = (p_i - q) \cdot \nabla_{p_i}` (Eq. 21).  Three
viewpoints :math:`q, q', q''` give three such derivations on each point; they
span all of :math:`\partial/\partial x_i, \partial/\partial y_i,
\partial/\partial z_i` (so no invariant survives) exactly where

.. math:: \Delta = \det [\, p - q,\; p - q',\; p - q'' \,] \ne 0 .

:math:`\Delta` is affine in :math:`p`:
:math:`\Delta = (p - q) \cdot \bigl((q' - q) \times (q'' - q)\bigr)`,
six times the signed volume of the tetrahedron :math:`p, q, q', q''`.  It
vanishes identically in :math:`p` if and only if
:math:`(q' - q) \times (q'' - q) = 0`, i.e. the three viewpoints are
colinear; otherwise it vanishes only for points in their common plane.

:func:`view_determinant` is the same kind of determinant for the views of a
scenario's one-point model (whatever its derivations), as reported by
:func:`viewinv.symbolic.count.count_invariants`.
"""

from dataclasses import dataclass

import sympy

from .model import LOCAL, OnePointModel

__all__ = ["ViewpointDeterminant", "view_determinant", "viewpoint_determinant"]


@dataclass(frozen=True)
class ViewpointDeterminant:
    r"""The per-point determinant of the three derivations, and its factorisation.

    ``normal`` is :math:`(q' - q) \times (q'' - q)`; ``identity_holds`` records
    that :math:`\Delta - (p - q) \cdot \text{normal}` expanded to exactly 0.
    """

    determinant: sympy.Expr
    factored: sympy.Expr
    normal: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    identity_holds: bool
    point: tuple[sympy.Symbol, sympy.Symbol, sympy.Symbol]
    viewpoints: tuple[tuple[sympy.Expr, ...], ...]

    @property
    def vanishes_identically(self) -> bool:
        """True when every point is left with an invariant: colinear viewpoints."""
        return all(sympy.expand(n) == 0 for n in self.normal)


def viewpoint_determinant(q=None, q1=None, q2=None, point=None) -> ViewpointDeterminant:
    r"""The determinant of :math:`D_i, D_i', D_i''` (Eq. 21) for three viewpoints.

    Parameters
    ----------
    q, q1, q2 : sequences of 3 sympy expressions, optional
        The viewpoints; symbolic :math:`(\alpha, \beta, \gamma)`,
        :math:`(\alpha', \beta', \gamma')`, :math:`(\alpha'', \beta'', \gamma'')`
        by default, as in the paper.
    point : three sympy symbols, optional
        The point's coordinates, default ``x, y, z``.

    Examples
    --------
    >>> r = viewpoint_determinant((0, 0, 0), (0, 0, 1), (0, 0, 3))
    >>> r.determinant, r.vanishes_identically
    (0, True)
    >>> viewpoint_determinant((0, 0, 0), (1, 0, 2), (0, 3, 1)).factored
    -6*x - y + 3*z
    """
    x, y, z = point or sympy.symbols("x y z")
    if q is None:
        q = sympy.symbols("alpha beta gamma")
    if q1 is None:
        q1 = sympy.symbols("alpha' beta' gamma'")
    if q2 is None:
        q2 = sympy.symbols("alpha'' beta'' gamma''")
    p = sympy.Matrix([x, y, z])
    Q = [sympy.Matrix([sympy.sympify(c) for c in v]) for v in (q, q1, q2)]
    M = sympy.Matrix.hstack(p - Q[0], p - Q[1], p - Q[2])
    det = sympy.expand(M.det(method="berkowitz"))
    normal = (Q[1] - Q[0]).cross(Q[2] - Q[0])
    identity = sympy.expand(det - (p - Q[0]).dot(normal)) == 0
    return ViewpointDeterminant(
        determinant=det,
        factored=sympy.factor(det),
        normal=tuple(sympy.expand(n) for n in normal),
        identity_holds=identity,
        point=(x, y, z),
        viewpoints=tuple(tuple(sympy.sympify(c) for c in v) for v in (q, q1, q2)),
    )


def view_determinant(model: OnePointModel) -> sympy.Expr | None:
    """The factored per-point determinant of the views' derivations (Sec. III.C, Eq. 21).

    Defined when every view leaves exactly one local derivation and there are
    as many views as coordinates (three views of a 3-D point): the
    derivations then span the point's tangent space exactly where this
    determinant is non-zero.  It is identically 0 when they never do (e.g.
    colinear viewpoints); otherwise its zero set is where the rank drops.
    """
    n = len(model.coordinates)
    locals_ = [t for t in model.generators if t.kind == LOCAL]
    if len(model.scenario.views) != n or len(locals_) != n:
        return None
    rows = [t.derivation.column(model.coordinates) for t in locals_]
    return sympy.factor(sympy.Matrix(rows).det(method="berkowitz"))
