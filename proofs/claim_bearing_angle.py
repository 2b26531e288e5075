r"""Claim 3 (Eqs. 25-27): the same clocking angle from a bearing and from pixels.

A bearing of the point from the observer at :math:`r k` is
:math:`\ell = s (p - r k)` with an unknown scale :math:`s` (Eq. 4).  Then

* :math:`k \times \ell = s\,(k \times p)` (Eq. 25): the bearing's normal is
  the catalog normal times :math:`s`;
* :math:`-\ell^T i / \ell^T j = -x/y` (Eq. 26), the catalog angle of Eq. 24;
* with pixels :math:`\bar u \propto K T \ell` (Eq. 8) for the symbolic
  calibration :math:`K` of Eq. 7 and a rotation :math:`T`,
  :math:`-\bar u^T H^{-T} i / \bar u^T H^{-T} j = -x/y` with
  :math:`H^{-1} = T^T K^{-1}` (Eqs. 9, 27).

The rotation is Cayley-parametrised (rational in ``a, b, c``; checked to
satisfy :math:`T^T T = I` and :math:`\det T = 1`), so Eq. 27 is one identity
of rational functions in 13 symbols.  For a generic :math:`3 \times 3` matrix
:math:`T = [t_{mn}]` a second identity,
:math:`\bar u^T H^{-T} = \lambda\, \ell^T (T^T T)` with
:math:`\lambda = 1/(K T \ell)_3`, shows that :math:`T^T T = I` is the only
property of :math:`T` used.

Four-quadrant form.  :math:`\theta = \operatorname{atan2}(n^T j, n^T i)`
needs the pair :math:`(n^T j, n^T i)` up to a *positive* factor.  From a
bearing the factor is :math:`s` (positive for a bearing pointing from the
observer to the point); from pixels it is :math:`1/(T(p - r k))_3`, positive
exactly when the point is in front of the camera.  Both factors are computed
as exact identities.
"""

import time

import sympy

from .certificate import Certificate, illustrate
from .claim import Claim, without_max_points
from .claim_catalog_angle import eq24_tan_theta
from .exact import identity_check, vector_identity_check

__all__ = [
    "CLAIM",
    "bearing_angle_certificate",
    "calibration_matrix",
    "cayley_attitude",
    "numeric_illustration",
]

x, y, z, r, s = sympy.symbols("x y z r s")
a, b, c = sympy.symbols("a b c")
d_x, d_y, alpha, u_p, v_p = sympy.symbols("d_x d_y alpha u_p v_p")
k = sympy.Matrix([0, 0, 1])
e_i = sympy.Matrix([1, 0, 0])
e_j = sympy.Matrix([0, 1, 0])

STATEMENT = (
    "The clocking angle computed from a bearing (Eq. 26), and from pixels through H = KT with "
    "a symbolic calibration K and rotation T (Eq. 27), is the catalog angle -x/y of Eq. 24, "
    "and so is its four-quadrant form for a bearing of known sign."
)
METHOD = (
    "Exact identities of rational functions (python-flint reduction) in the point, the "
    "observer's r, the bearing's scale s, the five entries of K and Cayley parameters of T; "
    "a second identity with a generic matrix T isolates the use of T^T T = I."
)


def calibration_matrix() -> sympy.Matrix:
    """The calibration matrix of Eq. 7 with symbolic entries."""
    return sympy.Matrix([[d_x, alpha, u_p], [0, d_y, v_p], [0, 0, 1]])


def cayley_attitude() -> sympy.Matrix:
    """A rotation rational in ``a, b, c``: :math:`(I - A)^{-1}(I + A)`, :math:`A` skew.

    Written as the adjugate over the determinant, so every entry is a
    quotient of polynomials with the denominator :math:`1 + a^2 + b^2 + c^2`.
    """
    A = sympy.Matrix([[0, -c, b], [c, 0, -a], [-b, a, 0]])
    eye = sympy.eye(3)
    return (eye - A).adjugate() * (eye + A) / (eye - A).det()


def _dot(u: sympy.Matrix, v: sympy.Matrix) -> sympy.Expr:
    return (u.T * v)[0, 0]


def _orthogonality_checks(T: sympy.Matrix) -> list:
    gram = T.T * T
    return [
        vector_identity_check(
            "T is orthogonal: T^T T = I",
            "Eq. 5",
            list(gram),
            list(sympy.eye(3)),
            latex=r"T^T T = I \quad (T = (I - A)^{-1}(I + A),\ A = [(a, b, c)\times])",
        ),
        identity_check(
            "T is a rotation: det T = 1", "Eq. 5", T.det(method="berkowitz"), 1, latex=r"\det T = 1"
        ),
    ]


def _pixel_checks(T: sympy.Matrix, ell: sympy.Matrix, formula: sympy.Expr) -> list:
    K = calibration_matrix()
    K_inv = K.adjugate() / K.det()
    KTl = K * T * ell
    u_bar = KTl / KTl[2]  # Eq. 8, normalised so that its third entry is 1
    H_inv = T.T * K_inv  # Eq. 9
    back = H_inv * u_bar
    row = u_bar.T * H_inv.T
    pixel_tan = -row[0, 0] / row[0, 1]
    Tl = T * ell
    return [
        vector_identity_check(
            "K^{-1} (adjugate over determinant) inverts K",
            "Eq. 7",
            list(K * K_inv),
            list(sympy.eye(3)),
            latex=rf"K = {sympy.latex(K)},\quad K K^{{-1}} = I",
        ),
        identity_check(
            "(K T l)_3 = (T l)_3: the last row of K is [0, 0, 1]",
            "Eqs. 7-8",
            KTl[2],
            Tl[2],
            latex=r"(K T \ell)_3 = (T \ell)_3",
        ),
        vector_identity_check(
            "H^{-1} u = l / (T l)_3: pixels give the bearing back up to its depth",
            "Eqs. 8-9",
            list(back),
            list(ell / Tl[2]),
            latex=r"H^{-1} \bar u = T^T K^{-1} \bar u = \frac{\ell}{(T \ell)_3}",
        ),
        identity_check(
            "-u^T H^{-T} i / u^T H^{-T} j = the catalog formula (symbolic K, Cayley T)",
            "Eq. 27",
            pixel_tan,
            formula,
            latex=rf"-\frac{{\bar u^T H^{{-T}} i}}{{\bar u^T H^{{-T}} j}} = {sympy.latex(formula)}",
        ),
        vector_identity_check(
            "four-quadrant from pixels: k x H^{-1}u = (k x p) / (T (p - r k))_3",
            "Eqs. 9, 23, 27",
            list(k.cross(back)),
            list(k.cross(sympy.Matrix([x, y, z])) / (T * (sympy.Matrix([x, y, z]) - r * k))[2]),
            latex=r"k \times H^{-1}\bar u = \frac{k \times p}{\left(T (p - r k)\right)_3}"
            r"\quad(\text{positive factor iff the point is in front of the camera})",
        ),
    ]


def _generic_attitude_check(ell: sympy.Matrix) -> object:
    t = sympy.Matrix(3, 3, sympy.symbols("t_11 t_12 t_13 t_21 t_22 t_23 t_31 t_32 t_33"))
    K = calibration_matrix()
    K_inv = K.adjugate() / K.det()
    KTl = K * t * ell
    u_bar = KTl / KTl[2]
    row = u_bar.T * (t.T * K_inv).T  # u^T H^{-T} with the paper's H^{-1} = T^T K^{-1}
    expected = (ell.T * (t.T * t)) / KTl[2]
    return vector_identity_check(
        "generic T: u^T H^{-T} = l^T (T^T T) / (K T l)_3, so only T^T T = I is used",
        "Eqs. 8-9, 27",
        list(row),
        list(expected),
        latex=r"\bar u^T H^{-T} = \frac{\ell^T\, T^T T}{(K T \ell)_3}"
        r"\quad (T = [t_{mn}]\ \text{generic})",
    )


def bearing_angle_certificate(*, attitude: sympy.Matrix | None = None) -> Certificate:
    """Certify claim 3.

    Parameters
    ----------
    attitude : sympy.Matrix, optional
        The camera attitude :math:`T` (3x3, entries rational in any symbols
        other than the point's); default :func:`cayley_attitude`.  A matrix
        that is not a rotation is checked the same way (and should fail).
    """
    start = time.perf_counter()
    T = cayley_attitude() if attitude is None else sympy.Matrix(attitude)
    formula = eq24_tan_theta()
    p = sympy.Matrix([x, y, z])
    ell = s * (p - r * k)  # Eq. 4 with its unknown scale
    n_bearing = k.cross(ell)
    n_catalog = k.cross(p)
    checks = [
        vector_identity_check(
            "k x l = s (k x p): the bearing's normal is the catalog normal times s",
            "Eq. 25",
            list(n_bearing),
            list(s * n_catalog),
            latex=r"k \times \ell = k \times s(p - r k) = s\,(k \times p)",
        ),
        identity_check(
            "-l^T i / l^T j = the catalog formula",
            "Eq. 26",
            -_dot(ell, e_i) / _dot(ell, e_j),
            formula,
            latex=rf"-\frac{{\ell^T i}}{{\ell^T j}} = -\frac{{{sympy.latex(ell[0])}}}"
            rf"{{{sympy.latex(ell[1])}}} = {sympy.latex(formula)}",
        ),
        vector_identity_check(
            "four-quadrant from a bearing: (n^T j, n^T i) = s (x, -y)",
            "Eqs. 23, 26",
            [_dot(n_bearing, e_j), _dot(n_bearing, e_i)],
            [s * _dot(n_catalog, e_j), s * _dot(n_catalog, e_i)],
            latex=r"\bigl((k\times\ell)^T j,\ (k\times\ell)^T i\bigr) = s\,(x,\ -y),"
            r"\quad s > 0 \Rightarrow \operatorname{atan2}\ \text{agrees}",
        ),
        *_orthogonality_checks(T),
        *_pixel_checks(T, ell, formula),
        _generic_attitude_check(ell),
    ]
    n_ok = sum(ch.passed for ch in checks)
    illustration = illustrate(numeric_illustration)
    return CLAIM.certificate(
        statement=STATEMENT,
        method=METHOD,
        checks=tuple(checks),
        summary=f"bearing, pixels (symbolic K, Cayley T) and four-quadrant: {n_ok}/{len(checks)} "
        "exact identities",
        seconds=time.perf_counter() - start,
        illustration=illustration,
    )


def numeric_illustration(seed: int = 0) -> str:
    """Floating-point illustration with :mod:`viewinv.numeric` (not part of any pass/fail).

    Five random points are imaged from three positions on the line by a
    rotated camera (the Cayley attitude at ``a, b, c = 0.1, -0.2, 0.3``); the
    angles from the pixels (``pixel2invariant``) are compared with the
    catalog angles (``catalog2invariant``).
    """
    import numpy as np

    from viewinv.numeric import bearing2pixel, catalog2invariant, pixel2invariant

    rng = np.random.default_rng(seed)
    points = rng.normal(size=(5, 3)) * 10 + [0.0, 0.0, 60.0]
    K = np.array([[800.0, 0.5, 320.0], [0.0, 790.0, 240.0], [0.0, 0.0, 1.0]])
    T = np.array(cayley_attitude().subs({a: 0.1, b: -0.2, c: 0.3}).evalf(), dtype=float)
    catalog = catalog2invariant(points)
    worst = 0.0
    for position in (-5.0, 0.0, 7.5):
        uv, _ = bearing2pixel(points - [0.0, 0.0, position], K, T)
        worst = max(worst, float(np.abs(pixel2invariant(uv, K, T) - catalog).max()))
    return (
        f"max |pixel2invariant - catalog2invariant| = {worst:.1e} rad "
        "(5 points, 3 positions, rotated camera)"
    )


CLAIM = Claim(
    3,
    "bearing-angle",
    "bearing and pixel clocking angle",
    "Eqs. 25-27",
    run=without_max_points(bearing_angle_certificate),
)
