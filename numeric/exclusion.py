r"""Fault detection and exclusion: the one match of a fix that does not fit the others.

A star tracker whose solution fails its residual test, or one of whose
stars stands out, drops that star and solves again from the others (fault
detection and exclusion, as in receiver autonomous integrity monitoring).
Here the fault is a catalog point that has moved (a stale survey) or a
detection matched to the wrong point; a wrong line, an attitude bias or a
sigma too small move every residual, so that excluding one does not make
the others fit and the fix is still refused.

The **deleted residual** of match :math:`j` of a fix from :math:`K` matches
has two components in the tangent plane of its bearing:

* along the line, from the single-point positions :math:`s_k \pm \sigma_k`
  (Eq. 35 with one point) and :math:`w_k = 1 / \sigma_k^2`: match :math:`j`
  against the fix of the others,

  .. math::

      z_{a,j} = \frac{s_j - \bar s_{-j}}{\sqrt{\sigma_j^2 + 1 / \sum_{k \ne j} w_k}},
      \qquad \bar s_{-j} = \frac{\sum_{k \ne j} w_k s_k}{\sum_{k \ne j} w_k};

* across it, from the invariants (Eqs. 24 and 27), which do not depend on
  the observer's position, so that nothing is fitted to them:
  :math:`z_{c,j} = \Delta\theta_j / \sqrt{\sigma_{\theta,j}^2 + \sigma_{\theta,cat}^2}`.

Under the model :math:`z_j^2 = z_{a,j}^2 + z_{c,j}^2 \sim \chi^2_2`, so
:math:`P[\chi^2_2 \ge z_j^2] = e^{-z_j^2/2}`; the largest of the :math:`K`,
with the Bonferroni correction for having looked at all of them,

.. math::

    p = \min\Big(1, K e^{-\max_j z_j^2 / 2}\Big),

is the p-value of the **outlier test** (:func:`outlier_test`).  A single
outlier is seen sooner by it than by the chi-square of all the residuals
(:func:`~viewinv.numeric.verdict.fit_test`), which spreads one large term
over :math:`2K - 1` degrees of freedom; a moved point that dominates the
fix (a point close to the observer) pulls the fix towards itself, so that
its own residual at the fix is small, but not its deleted residual.

Units: radians and the catalog's length unit in; the statistics are
dimensionless.
"""

from dataclasses import dataclass

import numpy as np

from .verdict import SignificanceTest, chi_square_survival

__all__ = ["OutlierTest", "deleted_residuals", "outlier_test", "studentized_outlier_p_value"]


@dataclass(frozen=True)
class OutlierTest(SignificanceTest):
    r"""The outlier test of one fix (:func:`outlier_test`).

    Attributes
    ----------
    worst : int
        Position, among the fix's matches, of the one with the largest deleted residual.
    statistic : float
        Its deleted residual :math:`z_j`, in standard deviations.
    matches : int
        :math:`K`, the matches tested.
    p_value : float
        :math:`\min(1, K e^{-z_j^2/2})`.
    significance : float
        The level the p-value is compared with; ``passed`` when no match
        stands out, the p-value at least that.
    """

    worst: int
    statistic: float
    matches: int
    p_value: float
    significance: float

    def __str__(self) -> str:
        return (
            f"largest deleted residual {self.statistic:.3g} sigma of {self.matches} matches, "
            f"p = {self.p_value:.2g}"
        )


def deleted_residuals(s, s_sigma, cross) -> np.ndarray:
    r"""Deleted residuals :math:`z_j` of a fix's matches (module docstring), in standard deviations.

    Parameters
    ----------
    s, s_sigma : numpy.ndarray, shape (K,)
        Single-point position of each match and its standard deviation
        (length unit), :math:`K \ge 2`.
    cross : numpy.ndarray, shape (K,)
        Normalised invariant residual :math:`z_{c,j}` of each match.

    Returns
    -------
    numpy.ndarray, shape (K,)
        :math:`\sqrt{z_{a,j}^2 + z_{c,j}^2}`; NaN where a single-point position
        is not finite.

    Examples
    --------
    >>> z = deleted_residuals(np.array([0.0, 0.0, 0.0, 6.0]), np.ones(4), np.zeros(4))
    >>> z.round(3).tolist()  # the fourth against the mean of the others, 0 +/- 1/sqrt(3)
    [1.732, 1.732, 1.732, 5.196]
    """
    s = np.asarray(s, dtype=np.float64)
    s_sigma = np.asarray(s_sigma, dtype=np.float64)
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        w = 1.0 / s_sigma**2
        rest = w.sum() - w
        mean = (np.sum(w * s) - w * s) / rest
        along = (s - mean) / np.sqrt(s_sigma**2 + 1.0 / rest)
    return np.hypot(along, np.asarray(cross, dtype=np.float64))


def outlier_test(z, significance: float) -> OutlierTest:
    r"""The largest deleted residual against :math:`\chi^2_2`, Bonferroni over the matches.

    Parameters
    ----------
    z : numpy.ndarray, shape (K,)
        Deleted residuals (:func:`deleted_residuals`); NaN entries are not
        candidates.
    significance : float
        Level of the test, in (0, 1].

    Returns
    -------
    OutlierTest

    Examples
    --------
    >>> t = outlier_test(np.array([1.0, 6.0, 0.5]), 1e-4)
    >>> t.worst, f"{t.p_value:.4g}", t.passed  # 3 exp(-18)
    (1, '4.569e-08', False)
    """
    z = np.asarray(z, dtype=np.float64)
    finite = np.where(np.isfinite(z), z, -1.0)
    worst = int(np.argmax(finite))
    statistic = float(max(0.0, finite[worst]))
    p_value = min(1.0, z.size * chi_square_survival(statistic**2, 2))
    return OutlierTest(worst, statistic, int(z.size), p_value, float(significance))


def studentized_outlier_p_value(test: OutlierTest, rest_chi_square: float, rest_dof: int) -> float:
    r"""The outlier's p-value with the noise scale estimated from the other matches, Bonferroni.

    An understated sigma makes every deleted residual large in stated units;
    what singles out one bad match is that it stands out from the scatter of
    the others.  With :math:`X^2_{-j}` on :math:`n` degrees of freedom the
    chi-square of the fix of the others (their scale
    :math:`\hat c^2 = X^2_{-j} / n`), :math:`F = (z_j^2 / 2) / \hat c^2 \sim F_{2, n}`
    (externally studentized), whose tail is
    :math:`(1 + 2F/n)^{-n/2} = (1 + z_j^2 / X^2_{-j})^{-n/2}`; times :math:`K`.

    Examples
    --------
    >>> t = outlier_test(np.array([1.0, 6.0, 0.5]), 1e-4)
    >>> round(studentized_outlier_p_value(t, 3.0, 3), 4)  # 3 (1 + 36/3)^(-3/2)
    0.064
    """
    if not rest_chi_square > 0.0:
        return 0.0 if test.statistic > 0.0 else 1.0
    tail = (1.0 + test.statistic**2 / rest_chi_square) ** (-0.5 * rest_dof)
    return min(1.0, test.matches * tail)
