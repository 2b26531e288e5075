r"""Claim 2 (Eqs. 22-24): the clocking angle from the catalog depends only on the point.

With the observer at :math:`\mathbf r = r k` on the z axis, the plane through
the line and the point :math:`p = [x, y, z]^T` has the normal
:math:`n \propto \mathbf r \times p \propto k \times p` (Eq. 22), and

.. math:: \tan\theta = \frac{n^T j}{n^T i}
          = \frac{(\mathbf r \times p)^T j}{(\mathbf r \times p)^T i}
          = \frac{(k \times p)^T j}{(k \times p)^T i}
          = -\frac{p^T i}{p^T j} = -\frac{x}{y}   \qquad (23, 24).

Each equality of the chain is checked as an identity of rational functions
(the observer's :math:`r` cancels in the first one), the normal is checked
to be perpendicular to the line and to contain every line of sight
:math:`p - r k`, and the result is checked to be killed by
:math:`\partial_r` and by every derivation of Eq. 18, so it lies in the
invariant field of claim 1.  The four-quadrant form takes
:math:`(n^T j, n^T i) = (x, -y)`, i.e. :math:`\theta = \operatorname{atan2}(x, -y)`.
"""

import time

import sympy

from .certificate import Certificate
from .claim import Claim, without_max_points
from .exact import identity_check, reduced, value_check, vector_identity_check

__all__ = ["CLAIM", "catalog_angle_certificate", "eq24_tan_theta"]

x, y, z, r = sympy.symbols("x y z r")
k = sympy.Matrix([0, 0, 1])
e_i = sympy.Matrix([1, 0, 0])
e_j = sympy.Matrix([0, 1, 0])

STATEMENT = (
    "The clocking angle of the plane through the observer's line and a catalog point, "
    "tan(theta) = -x/y, depends only on the point and not on the observer's position r."
)
METHOD = (
    "Every step of Eqs. 22-24 is an exact identity of rational functions in Q(x, y, z, r) "
    "(python-flint reduction); the result is killed by d/dr and by the derivations of Eq. 18."
)


def eq24_tan_theta() -> sympy.Expr:
    r"""Eq. 24 in the point's coordinates: :math:`\tan\theta = -x/y`.

    Examples
    --------
    >>> eq24_tan_theta()
    -x/y
    """
    return -x / y


def _dot(a: sympy.Matrix, b: sympy.Matrix) -> sympy.Expr:
    return (a.T * b)[0, 0]


def _frac(num: sympy.Expr, den: sympy.Expr) -> str:
    """LaTeX of an unreduced quotient (sympy would cancel it on construction)."""
    return rf"\frac{{{sympy.latex(num)}}}{{{sympy.latex(den)}}}"


def catalog_angle_certificate(*, tan_theta: sympy.Expr | None = None) -> Certificate:
    r"""Certify claim 2.

    Parameters
    ----------
    tan_theta : sympy.Expr, optional
        The catalog formula for :math:`\tan\theta` in ``x, y, z``; default Eq. 24.
        Any other input is checked the same way (and should fail).
    """
    start = time.perf_counter()
    formula = eq24_tan_theta() if tan_theta is None else sympy.sympify(tan_theta)
    p = sympy.Matrix([x, y, z])
    observer = r * k
    n_r = observer.cross(p)
    n_k = k.cross(p)
    via_r = _dot(n_r, e_j) / _dot(n_r, e_i)
    via_k = _dot(n_k, e_j) / _dot(n_k, e_i)
    triple = -_dot(p, e_i) / _dot(p, e_j)
    checks = [
        vector_identity_check(
            "r x p = r (k x p): the plane's normal does not depend on r up to scale",
            "Eq. 22",
            list(n_r),
            list(r * n_k),
            latex=rf"\mathbf r \times p = {sympy.latex(n_r.T)}^T = r\,(k \times p)",
        ),
        identity_check(
            "the normal is perpendicular to the line: n^T k = 0",
            "Eqs. 22-23",
            _dot(n_k, k),
            0,
            latex=rf"(k \times p)^T k = {sympy.latex(_dot(n_k, k))}",
        ),
        identity_check(
            "every line of sight p - r k lies in the plane: n^T (p - r k) = 0",
            "Eq. 22, Fig. 2",
            _dot(n_k, p - observer),
            0,
            latex=rf"(k \times p)^T (p - r k) = {sympy.latex(sympy.expand(_dot(n_k, p - observer)))}",
        ),
        identity_check(
            "(r x p)^T j / (r x p)^T i = (k x p)^T j / (k x p)^T i",
            "Eq. 24",
            via_r,
            via_k,
            latex=rf"\frac{{(\mathbf r \times p)^T j}}{{(\mathbf r \times p)^T i}} = "
            rf"{_frac(n_r[1], n_r[0])} = {_frac(n_k[1], n_k[0])}",
        ),
        identity_check(
            "(k x p)^T j / (k x p)^T i = -p^T i / p^T j (triple product)",
            "Eq. 24",
            via_k,
            triple,
            latex=rf"\frac{{(k \times p)^T j}}{{(k \times p)^T i}} = {_frac(n_k[1], n_k[0])} = "
            rf"-\frac{{p^T i}}{{p^T j}} = -{_frac(p[0], p[1])}",
        ),
        identity_check(
            "-p^T i / p^T j = the catalog formula",
            "Eq. 24",
            triple,
            formula,
            latex=rf"\tan\theta_i = {sympy.latex(formula)}",
        ),
        identity_check(
            "d/dr of the angle computed with the observer at r k is 0",
            "Eq. 24",
            sympy.diff(via_r, r),
            0,
            latex=r"\frac{\partial}{\partial r} \frac{(\mathbf r \times p)^T j}"
            r"{(\mathbf r \times p)^T i} = 0",
        ),
        value_check(
            "the formula involves the point's coordinates only",
            "Eq. 24",
            tuple(sorted(str(s) for s in formula.free_symbols - {x, y, z})),
            (),
            what="symbols other than x, y, z:",
        ),
    ]
    X_of = x * sympy.diff(formula, x) + y * sympy.diff(formula, y)
    for name, tex, der in (
        ("d/dz", r"\partial_z", sympy.diff(formula, z)),
        ("X = x d/dx + y d/dy", "X", X_of),
        ("D (Eq. 17)", "D", X_of + (z - r) * sympy.diff(formula, z)),
    ):
        checks.append(
            identity_check(
                f"{name} kills the formula (it lies in the invariant field)",
                "Eqs. 17-18",
                der,
                0,
                latex=rf"{tex}\left({sympy.latex(formula)}\right) = {sympy.latex(reduced(der))}",
            )
        )
    checks.append(
        vector_identity_check(
            "four-quadrant form: (n^T j, n^T i) = (x, -y), theta = atan2(x, -y)",
            "Eqs. 23-24",
            [_dot(n_k, e_j), _dot(n_k, e_i)],
            [x, -y],
            latex=r"(n^T j,\ n^T i) = (x,\ -y),\quad \theta = \operatorname{atan2}(x, -y)",
        )
    )
    n_ok = sum(c.passed for c in checks)
    return CLAIM.certificate(
        statement=STATEMENT,
        method=METHOD,
        checks=tuple(checks),
        summary=f"tan(theta) = {formula}; {n_ok}/{len(checks)} exact identities (r cancels)",
        seconds=time.perf_counter() - start,
    )


CLAIM = Claim(
    2,
    "catalog-angle",
    "catalog clocking angle",
    "Eqs. 22-24",
    run=without_max_points(catalog_angle_certificate),
)
