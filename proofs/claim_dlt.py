r"""Claim 7 (Eqs. 28-35): the DLT position along the line, step by step.

Notation: bearing :math:`\ell`, point :math:`p`, :math:`k = [0, 0, 1]^T`,
:math:`S = [I_{2\times2}\ 0]` (Eq. 31), :math:`B = S^T S = \operatorname{diag}(1, 1, 0)`.
Per point :math:`i` the paper's forms of the numerator and denominator are

=========  ==========================================================  =====================================
Eq.        numerator term                                              denominator term
=========  ==========================================================  =====================================
33 (B)     :math:`(\ell \times k)^T B (\ell \times p)`                :math:`(\ell \times k)^T B (\ell \times k)`
33         :math:`(\ell \times k)^T (\ell \times p)`                  :math:`(\ell \times k)^T (\ell \times k)`
34         :math:`(k^T p)(\ell^T \ell) - (k^T \ell)(\ell^T p)`         :math:`\ell^T \ell - (k^T \ell)^2`
35         :math:`\ell^T (\ell k^T - k \ell^T) p`                      :math:`\ell^T B \ell`
=========  ==========================================================  =====================================

and :math:`r = \sum_i N_i / \sum_i D_i`.  Why per term suffices for every
:math:`d`: the four estimators are ratios of sums over the points of the same
per-point terms, so term-wise identities for a generic bearing and point
(symbols :math:`\ell_x, \ell_y, \ell_z, p_x, p_y, p_z`, no noise-free
assumption) make the sums, hence the ratios, equal for every :math:`d`.
Likewise the cost of Eq. 32 is :math:`J(r) = \sum_i J_i(r)` with
:math:`J_i = \lVert S(\ell_i \times p_i) - S(\ell_i \times k) r \rVert^2`, and the
term-wise identity :math:`J_i'(r) = 2(r D_i - N_i)` gives
:math:`J'(r) = 2(r \sum D_i - \sum N_i)`, zero exactly at Eq. 35, with
:math:`J'' = 2 \sum_i (\ell_{x,i}^2 + \ell_{y,i}^2) > 0` unless every bearing
is along the line: Eq. 35 is the unique minimiser.  For noise-free bearings
:math:`\ell_i = s_i (p_i - r_0 k)` the term-wise identity
:math:`N_i = r_0 D_i` gives :math:`r = r_0` exactly.  The full ratios are also
checked explicitly for d = 1..3 with independent symbols for every point.
"""

import itertools
import time
from collections.abc import Callable

import sympy

from .certificate import Certificate, Check, illustrate
from .claim import Claim
from .exact import identity_check, vector_identity_check
from .settings import DEFAULT_MAX_POINTS, validate_max_points

__all__ = [
    "CLAIM",
    "EXPLICIT_POINTS",
    "dlt_certificate",
    "eq33_b_terms",
    "eq33_terms",
    "eq34_terms",
    "eq35_terms",
    "estimator",
    "numeric_illustration",
]

#: Largest d at which the full ratios are checked with independent symbols per point.
EXPLICIT_POINTS = 3

k = sympy.Matrix([0, 0, 1])
S = sympy.Matrix([[1, 0, 0], [0, 1, 0]])  # Eq. 31
B = sympy.diag(1, 1, 0)
r, r0 = sympy.symbols("r r_0")

STATEMENT = (
    "Each step of the DLT derivation is an exact identity (Eq. 33 = Eq. 34 = Eq. 35), Eq. 35 "
    "minimises the stacked least-squares cost of Eq. 32, and it returns the true position "
    "exactly for noise-free bearings."
)
METHOD = (
    "Term-wise identities for a generic bearing and point (hence for every d), the full "
    "ratios for d = 1..3 with independent symbols, the derivative of the cost of Eq. 32 at "
    "Eq. 35, and the noise-free substitution, all by exact rational-function reduction."
)

Terms = Callable[[sympy.Matrix, sympy.Matrix], tuple[sympy.Expr, sympy.Expr]]


def _dot(a: sympy.Matrix, b: sympy.Matrix) -> sympy.Expr:
    return (a.T * b)[0, 0]


def eq33_b_terms(ell: sympy.Matrix, p: sympy.Matrix) -> tuple[sympy.Expr, sympy.Expr]:
    r"""Eq. 33, first form: :math:`((\ell\times k)^T B (\ell\times p),\ (\ell\times k)^T B (\ell\times k))`."""
    lk, lp = ell.cross(k), ell.cross(p)
    return (lk.T * B * lp)[0, 0], (lk.T * B * lk)[0, 0]


def eq33_terms(ell: sympy.Matrix, p: sympy.Matrix) -> tuple[sympy.Expr, sympy.Expr]:
    """Eq. 33, second form: without :math:`B`."""
    lk, lp = ell.cross(k), ell.cross(p)
    return _dot(lk, lp), _dot(lk, lk)


def eq34_terms(ell: sympy.Matrix, p: sympy.Matrix) -> tuple[sympy.Expr, sympy.Expr]:
    """Eq. 34: the quadruple-product form."""
    return (
        _dot(k, p) * _dot(ell, ell) - _dot(k, ell) * _dot(ell, p),
        _dot(ell, ell) - _dot(k, ell) ** 2,
    )


def eq35_terms(ell: sympy.Matrix, p: sympy.Matrix) -> tuple[sympy.Expr, sympy.Expr]:
    r"""Eq. 35: :math:`(\ell^T(\ell k^T - k \ell^T) p,\ \ell^T B \ell)`.

    Examples
    --------
    A noise-free bearing from :math:`r_0 = 2` to :math:`p = (3, 4, 10)`:

    >>> eq35_terms(sympy.Matrix([3, 4, 8]), sympy.Matrix([3, 4, 10]))
    (50, 25)
    """
    return (ell.T * (ell * k.T - k * ell.T) * p)[0, 0], (ell.T * B * ell)[0, 0]


#: The forms of Eqs. 33-35: (name, equation, LaTeX of the numerator and denominator terms, terms).
FORMS: tuple[tuple[str, str, str, str, Terms], ...] = (
    (
        "Eq. 33 (with B)",
        "33",
        r"(\ell\times k)^T B (\ell\times p)",
        r"(\ell\times k)^T B (\ell\times k)",
        eq33_b_terms,
    ),
    (
        "Eq. 33",
        "33",
        r"(\ell\times k)^T (\ell\times p)",
        r"(\ell\times k)^T (\ell\times k)",
        eq33_terms,
    ),
    (
        "Eq. 34",
        "34",
        r"(k^T p)(\ell^T \ell) - (k^T \ell)(\ell^T p)",
        r"\ell^T \ell - (k^T \ell)^2",
        eq34_terms,
    ),
    ("Eq. 35", "35", r"\ell^T (\ell k^T - k \ell^T) p", r"\ell^T B \ell", eq35_terms),
)


def _forms(eq35: Terms):
    return [*FORMS[:-1], (*FORMS[-1][:-1], eq35)]


def estimator(terms: Terms, bearings, points) -> sympy.Expr:
    r""":math:`r = \sum_i N_i / \sum_i D_i` for the per-point terms ``terms``."""
    pairs = [terms(ell, p) for ell, p in zip(bearings, points, strict=True)]
    return sympy.Add(*(n for n, _ in pairs)) / sympy.Add(*(d for _, d in pairs))


def _generic(i: int | None = None) -> tuple[sympy.Matrix, sympy.Matrix]:
    tag = "" if i is None else str(i)
    ell = sympy.Matrix(sympy.symbols(f"ell_x{tag} ell_y{tag} ell_z{tag}"))
    p = sympy.Matrix(sympy.symbols(f"p_x{tag} p_y{tag} p_z{tag}"))
    return ell, p


def _noise_free(p: sympy.Matrix, scale: sympy.Symbol) -> sympy.Matrix:
    return scale * (p - r0 * k)


def _cost(bearings, points, at: sympy.Expr) -> sympy.Expr:
    """The stacked least-squares cost of Eq. 32 at ``r = at``."""
    total = sympy.Integer(0)
    for ell, p in zip(bearings, points, strict=True):
        res = S * ell.cross(p) - S * ell.cross(k) * at
        total += _dot(res, res)
    return total


def _step_checks() -> list[Check]:
    """Eqs. 28-31 for one generic point and a noise-free bearing."""
    ell, p = _generic()
    s = sympy.Symbol("s")
    clean = _noise_free(p, s)
    return [
        vector_identity_check(
            "noise-free l = s (p - r_0 k): [l x](p - r_0 k) = 0 = [l x] l",
            "Eq. 28",
            list(clean.cross(p - r0 * k)),
            list(clean.cross(clean)),
            latex=r"[\ell\times]\ell = [\ell\times](p - r_0 k) = 0",
        ),
        vector_identity_check(
            "l x p = (l x k) r_0 for a noise-free bearing",
            "Eq. 29",
            list(clean.cross(p)),
            list(clean.cross(k) * r0),
            latex=r"\ell \times p = (\ell \times k)\, r_0",
        ),
        identity_check(
            "the z-component of l x k is 0 for every bearing",
            "Eq. 30",
            ell.cross(k)[2],
            0,
            latex=rf"(\ell \times k)_3 = {sympy.latex(ell.cross(k)[2])}",
        ),
        identity_check(
            "the z-component of l x p is 0 for a noise-free bearing (S drops 0 = 0)",
            "Eq. 30",
            clean.cross(p)[2],
            0,
            latex=r"(\ell \times p)_3 = 0",
        ),
        vector_identity_check(
            "S^T S = B = diag(1, 1, 0)",
            "Eqs. 31, 33",
            list(S.T * S),
            list(B),
            latex=rf"S = {sympy.latex(S)},\quad S^T S = B = {sympy.latex(B)}",
        ),
    ]


def _chain_checks(eq35: Terms) -> list[Check]:
    """Term-wise Eq. 33 (B) = Eq. 33 = Eq. 34 = Eq. 35, numerators and denominators."""
    ell, p = _generic()
    forms = _forms(eq35)
    checks = []
    for part, slot in (("numerator", 0), ("denominator", 1)):
        for a, b in itertools.pairwise(forms):
            va, vb = a[4](ell, p)[slot], b[4](ell, p)[slot]
            ea, eb = sympy.expand(va), sympy.expand(vb)
            middle = sympy.latex(ea) if ea == eb else rf"{sympy.latex(ea)} \ne {sympy.latex(eb)}"
            checks.append(
                identity_check(
                    f"{part} term: {a[0]} = {b[0]}",
                    f"Eq. {a[1]}" if a[1] == b[1] else f"Eqs. {a[1]}, {b[1]}",
                    va,
                    vb,
                    latex=f"{a[2 + slot]} = {middle} = {b[2 + slot]}",
                )
            )
    return checks


def _ratio_checks(eq35: Terms, d_max: int) -> list[Check]:
    """For d = 1..d_max with independent symbols: the ratios agree, minimise Eq. 32, and are exact."""
    checks = []
    forms = _forms(eq35)
    for d in range(1, d_max + 1):
        pts = [_generic(i + 1) for i in range(d)]
        bearings, points = [e for e, _ in pts], [p for _, p in pts]
        r35 = estimator(eq35, bearings, points)
        for name, *_, terms in forms[:-1]:
            checks.append(
                identity_check(
                    f"d = {d}: {name} ratio = Eq. 35 ratio",
                    "Eqs. 33-35",
                    estimator(terms, bearings, points),
                    r35,
                    latex="",
                )
            )
        J = _cost(bearings, points, r)
        checks.append(
            identity_check(
                f"d = {d}: dJ/dr = 0 at Eq. 35 (stationary point of the cost of Eq. 32)",
                "Eqs. 32, 35",
                sympy.diff(J, r).xreplace({r: r35}),
                0,
                latex="",
            )
        )
        checks.append(
            identity_check(
                f"d = {d}: d2J/dr2 = 2 sum (l_x^2 + l_y^2) >= 0 (convex cost)",
                "Eq. 32",
                sympy.diff(J, r, 2),
                2 * sum(e[0] ** 2 + e[1] ** 2 for e in bearings),
                latex="",
            )
        )
        scales = sympy.symbols(f"s_1:{d + 1}")
        clean = [_noise_free(p, s) for p, s in zip(points, scales, strict=True)]
        checks.append(
            identity_check(
                f"d = {d}: Eq. 35 returns r_0 for noise-free bearings s_i (p_i - r_0 k)",
                "Eq. 35",
                estimator(eq35, clean, points),
                r0,
                latex="",
            )
        )
    return checks


def _least_squares_checks(eq35: Terms) -> list[Check]:
    """Term-wise: J_i'(r) = 2 (r D_i - N_i); normal-equation entries; noise-free N_i = r_0 D_i."""
    ell, p = _generic()
    N, D = eq35(ell, p)
    J = _cost([ell], [p], r)
    A, b = S * ell.cross(k), S * ell.cross(p)  # the point's rows of Eq. 32: b = A r
    s = sympy.Symbol("s")
    n_clean, d_clean = eq35(_noise_free(p, s), p)
    return [
        identity_check(
            "term-wise derivative of the cost: J_i'(r) = 2 (r D_i - N_i)",
            "Eqs. 32, 35",
            sympy.diff(J, r),
            2 * (r * D - N),
            latex=r"\frac{d}{dr}\bigl\lVert S(\ell\times p) - S(\ell\times k)\,r\bigr\rVert^2"
            r" = 2\,(r D_i - N_i)",
        ),
        identity_check(
            "normal equation: A^T b = N_i (A = S(l x k), b = S(l x p))",
            "Eqs. 32-33",
            _dot(A, b),
            N,
            latex=r"\bigl(S(\ell\times k)\bigr)^T S(\ell\times p) = N_i",
        ),
        identity_check(
            "normal equation: A^T A = D_i = l_x^2 + l_y^2",
            "Eqs. 32-33",
            _dot(A, A),
            D,
            latex=rf"\bigl(S(\ell\times k)\bigr)^T S(\ell\times k) = D_i = {sympy.latex(D)}",
        ),
        identity_check(
            "noise-free term-wise: N_i = r_0 D_i",
            "Eq. 35",
            n_clean,
            r0 * d_clean,
            latex=r"\ell_i = s_i (p_i - r_0 k) \Rightarrow N_i = r_0 D_i \Rightarrow r = r_0",
        ),
    ]


def numeric_illustration(seed: int = 0) -> str:
    """Floating-point illustration with :func:`viewinv.numeric.dlt_position` (never evidence)."""
    import numpy as np

    from viewinv.numeric import dlt_position

    rng = np.random.default_rng(seed)
    points = rng.normal(size=(6, 3)) * 20.0
    worst = 0.0
    for truth in (-12.5, 0.0, 3.25):
        bearings = points - [0.0, 0.0, truth]
        worst = max(worst, abs(float(dlt_position(bearings, points)) - truth))
    return (
        f"max |dlt_position - r_0| = {worst:.1e} m for noise-free bearings (6 points, 3 positions)"
    )


def dlt_certificate(
    max_points: int = DEFAULT_MAX_POINTS, *, eq35: Terms | None = None
) -> Certificate:
    """Certify claim 7.

    Parameters
    ----------
    max_points : int
        The full ratios are checked for d = 1..min(max_points, EXPLICIT_POINTS).
    eq35 : callable, optional
        ``(bearing, point) -> (numerator term, denominator term)`` of the
        final estimator; default :func:`eq35_terms`.  Any other input is
        checked the same way (and should fail).
    """
    start = time.perf_counter()
    max_points = validate_max_points(max_points)
    final = eq35_terms if eq35 is None else eq35
    d_max = min(max_points, EXPLICIT_POINTS)
    checks = [
        *_step_checks(),
        *_chain_checks(final),
        *_least_squares_checks(final),
        *_ratio_checks(final, d_max),
    ]
    n_ok = sum(c.passed for c in checks)
    illustration = illustrate(numeric_illustration)
    return CLAIM.certificate(
        statement=STATEMENT,
        method=METHOD,
        checks=tuple(checks),
        summary=f"term-wise chain (all d) and ratios for d = 1..{d_max}: {n_ok}/{len(checks)} "
        "exact identities",
        seconds=time.perf_counter() - start,
        argument=(
            "The estimators of Eqs. 33-35 are ratios of sums over the points of per-point terms; "
            "the term-wise identities (generic bearing and point) make the sums and the ratios "
            "equal for every d.",
            "The cost of Eq. 32 is J(r) = sum_i J_i(r) with J_i'(r) = 2 (r D_i - N_i) term-wise, "
            "so J'(r) = 0 exactly at r = sum N_i / sum D_i (Eq. 35), and J'' = 2 sum "
            "(l_x^2 + l_y^2) > 0 unless every bearing lies along the line: the unique minimiser.",
            "For noise-free bearings l_i = s_i (p_i - r_0 k), N_i = r_0 D_i term-wise, so "
            "Eq. 35 returns r_0 exactly.",
        ),
        illustration=illustration,
    )


CLAIM = Claim(7, "dlt", "DLT position, Eqs. 33 = 34 = 35", "Eqs. 28-35", run=dlt_certificate)
