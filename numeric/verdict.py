r"""Whether a fix may be claimed: goodness of fit at the fix, and its likelihood against an alternative.

Two checks that :func:`~viewinv.numeric.identify.identify_and_locate` makes
after the maximum-likelihood fix (Sec. V) of a consistent set of matches, the
ones star trackers make at their solution (a residual test, and the chance
of lookalikes):

* **Goodness of fit** (:func:`fit_test`).  At the fix :math:`\hat s`, the
  tangent-plane residuals :math:`e_i` of the :math:`K` matched bearings
  (:class:`~viewinv.numeric.position.PositionEstimate`), divided by their
  standard deviations :math:`\sigma_i` (bearing noise and catalog error),
  give

  .. math::

      X^2 = \sum_{i=1}^{K} \frac{\lVert e_i \rVert^2}{\sigma_i^2}
      \sim \chi^2_{2K - 1},

  two components per bearing less the one parameter fitted.  The fix fails
  when :math:`P[\chi^2_{2K-1} \ge X^2] <` the significance
  (:data:`DEFAULT_FIT_SIGNIFICANCE`).  The chi-square is chosen over a
  max-residual test because the causes it guards against (a wrong line, an
  attitude bias, a sigma too small) move *every* residual a little, which the
  sum sees sooner than the largest one; a single moved catalog point far
  off is dropped by the re-check's gate anyway, and one a few sigma off
  raises the sum as well.  The matches have passed gates of
  :math:`n_\sigma` sigma, so under the model the statistic is a little
  smaller than :math:`\chi^2_{2K-1}`: the test is conservative.

* **Likelihood of a hypothesis** (:func:`hypothesis_log_likelihood`): the
  log-likelihood of all :math:`M` bearings of the frame given an observer at
  :math:`t`.  Each bearing is either a noisy view of a catalog point, density
  :math:`(2\pi\sigma_{ij}^2)^{-1} e^{-z_{ij}^2/2}` (isotropic Gaussian in the
  tangent plane, :math:`z_{ij}` the angle to point :math:`j` over
  :math:`\sigma_{ij}`), or a detection the catalog does not explain, uniform
  over the sphere (:math:`1/4\pi`, or :math:`1/2\pi` for unsigned lines of
  sight); each bearing takes the better of its best candidate and the
  background (a profile likelihood), and a prior
  :math:`(s_0, \sigma_0)` adds :math:`-\tfrac12 ((t - s_0)/\sigma_0)^2`.  The
  ratio of two hypotheses' likelihoods, :math:`\Lambda = L(\hat s) / L(s')`,
  is what tells a fix from its best alternative (a periodic layout's next
  tooth); with equal prior odds, :math:`1/(1 + \Lambda)` is the probability
  that the alternative is the truth (:func:`alias_probability`).

Units: radians; positions in the catalog's length unit.
"""

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "DEFAULT_FIT_SIGNIFICANCE",
    "DEFAULT_MIN_LIKELIHOOD_RATIO",
    "FitTest",
    "alias_probability",
    "chi_square_survival",
    "fit_test",
    "hypothesis_log_likelihood",
]

DEFAULT_FIT_SIGNIFICANCE = 1e-4
r"""Default significance of the goodness-of-fit test: a fix whose :math:`X^2` has a p-value below it fails.

One honest fix in :math:`10^4` is refused; a wrong line, an attitude bias of
five sigma or a sigma understated threefold give p-values far below it once
a few bearings are matched (``benchmarks/bench_false_match.py``)."""

DEFAULT_MIN_LIKELIHOOD_RATIO = 1e3
r"""Default smallest likelihood ratio :math:`\Lambda` of a claimed fix over its best alternative.

At :math:`10^3` the alternative's probability :math:`1/(1 + \Lambda)` is at
most the default ``max_false_match`` of identify-and-locate, 1e-3."""


class SignificanceTest:
    """What a test's result shares: ``p_value`` and ``significance``, and whether it passed."""

    p_value: float
    significance: float

    @property
    def passed(self) -> bool:
        """True when the p-value is at least the significance."""
        return bool(self.p_value >= self.significance)


@dataclass(frozen=True)
class FitTest(SignificanceTest):
    r"""The goodness-of-fit test of one fix (:func:`fit_test`).

    Attributes
    ----------
    chi_square : float
        :math:`X^2`, the sum of squared normalised residuals.
    dof : int
        Degrees of freedom, :math:`2K - 1`.
    p_value : float
        :math:`P[\chi^2_{dof} \ge X^2]`.
    significance : float
        The level the p-value is compared with.
    """

    chi_square: float
    dof: int
    p_value: float
    significance: float

    def __str__(self) -> str:
        return f"chi-square {self.chi_square:.3g} on {self.dof} dof, p = {self.p_value:.2g}"


def chi_square_survival(x: float, dof: int) -> float:
    r"""Upper tail :math:`P[\chi^2_{dof} \ge x]` for a positive integer ``dof``.

    The regularised upper incomplete gamma function :math:`Q(dof/2, x/2)` by
    its finite series: for even :math:`dof = 2k`,
    :math:`e^{-y} \sum_{j<k} y^j / j!`; for odd :math:`dof = 2k + 1`,
    :math:`\operatorname{erfc}\sqrt y + e^{-y} \sum_{j<k} y^{j+1/2}/\Gamma(j + 3/2)`,
    :math:`y = x/2`, each term summed in logarithms so that tails far below
    1e-300 stay finite (they round to 0).

    Examples
    --------
    >>> round(chi_square_survival(3.841458820694124, 1), 12)  # the 95% point
    0.05
    >>> round(chi_square_survival(2.0, 2), 12) == round(math.exp(-1.0), 12)
    True
    """
    if x <= 0.0:
        return 1.0
    y = 0.5 * x
    k, odd = divmod(int(dof), 2)
    total = math.erfc(math.sqrt(y)) if odd else 0.0
    for j in range(k):
        a = j + 0.5 if odd else float(j)
        log_term = a * math.log(y) - y - math.lgamma(a + 1.0)
        total += math.exp(log_term)
    return min(1.0, total)


def fit_test(residuals, sigma, significance: float = DEFAULT_FIT_SIGNIFICANCE) -> FitTest:
    r"""The chi-square test of a fix's residuals against their stated noise (module docstring).

    Parameters
    ----------
    residuals : numpy.ndarray, shape (K, 2)
        Tangent-plane residuals of the matched bearings at the fix, radians
        (:attr:`~viewinv.numeric.position.PositionEstimate.residuals`).
    sigma : numpy.ndarray, shape (K,)
        Their standard deviations per axis, radians, positive.
    significance : float
        Level of the test, in (0, 1].

    Returns
    -------
    FitTest

    Examples
    --------
    >>> t = fit_test(np.array([[1e-4, 0.0], [0.0, -1e-4]]), np.array([1e-4, 1e-4]))
    >>> t.chi_square, t.dof, t.passed
    (2.0, 3, True)
    """
    e = np.asarray(residuals, dtype=np.float64).reshape(-1, 2)
    s = np.asarray(sigma, dtype=np.float64).reshape(-1)
    chi2 = float(np.sum((e / s[:, np.newaxis]) ** 2))
    dof = max(1, 2 * e.shape[0] - 1)
    return FitTest(chi2, dof, chi_square_survival(chi2, dof), float(significance))


def hypothesis_log_likelihood(
    obs, angle, spread, m: int, signed: bool, prior=None, t: float = 0.0
) -> float:
    r"""Log-likelihood of a frame's ``m`` bearings given the observer at ``t`` (module docstring).

    Parameters
    ----------
    obs : numpy.ndarray of int, shape (P,)
        Observation of each candidate pair, grouped (the pairs of one
        observation consecutive).
    angle : numpy.ndarray, shape (P,)
        Angle between each pair's bearing and the direction from ``t`` to its
        catalog point, radians.
    spread : numpy.ndarray, shape (P,)
        Standard deviation of that angle per tangent axis, radians.
    m : int
        Bearings in the frame; those with no pair take the background.
    signed : bool
        Bearings of known sign (background :math:`1/4\pi`) or lines of sight
        (:math:`1/2\pi`).
    prior : (float, float), optional
        Prior position and standard deviation.
    t : float
        The hypothesis's position (only the prior term uses it).

    Returns
    -------
    float
        Natural logarithm.

    Examples
    --------
    >>> obs = np.array([0, 0, 1])
    >>> ll = hypothesis_log_likelihood(obs, np.array([1e-4, 1.0, 0.0]), np.full(3, 1e-4), 3, True)
    >>> round(ll - 3 * math.log(1 / (4 * math.pi)), 3)  # two bearings explained, one not
    37.728
    """
    log_background = -math.log(4.0 * math.pi if signed else 2.0 * math.pi)
    total = m * log_background
    if obs.size:
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            density = -0.5 * (angle / spread) ** 2 - np.log(2.0 * np.pi * spread**2)
        density = np.where(np.isfinite(density), density, -np.inf)
        starts = np.flatnonzero(np.concatenate(([True], obs[1:] != obs[:-1])))
        best = np.maximum.reduceat(density, starts)
        total += float(np.sum(np.maximum(best, log_background) - log_background))
    if prior is not None:
        total -= 0.5 * ((t - prior[0]) / prior[1]) ** 2
    return total


def alias_probability(likelihood_ratio: float) -> float:
    r"""Probability :math:`1/(1 + \Lambda)` that the alternative is the truth, with equal prior odds.

    Examples
    --------
    >>> alias_probability(999.0), alias_probability(float("inf"))
    (0.001, 0.0)
    """
    if not likelihood_ratio < math.inf:
        return 0.0
    return 1.0 / (1.0 + max(0.0, likelihood_ratio))
