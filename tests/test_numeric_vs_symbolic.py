"""The numeric core against the symbolic engine's line preset (Eqs. 4, 20, 24, 27).

* The numeric clocking angle equals the preset's invariant expressions
  (catalog ``-x/y`` and measured ``-m1/m2``), lambdified, at random points.
* The float64 Jacobian ranks of the preset's own measurement model
  ``x/(z - r), y/(z - r)`` for d points give the symbolic engine's count: the
  second-method bound (projected kernels of the Jacobian at sampled r) from
  above, the Jacobian of the d numeric invariants from below.
"""

import functools

import numpy as np
import pytest
import sympy
from hypothesis import example, given, settings
from hypothesis import strategies as st

from viewinv.numeric import angle_difference, catalog2invariant, pixel2invariant
from viewinv.numeric._validate import EPS
from viewinv.symbolic import count_invariants, get_preset
from viewinv.symbolic.scenario import measurement_symbol, slot_symbol

rank_rtol = 2.0**20 * EPS  # singular values below this fraction of the largest count as zero
tan_ulps = 16  # tan(theta) vs the lambdified expression, in eps times (1 + tan^2)
atol_angle = 64 * EPS  # rad

finite = functools.partial(st.floats, allow_nan=False, allow_infinity=False)
# points kept off the line (rho >= 0.5) and observers kept off their planes z = r
cylindrical = st.tuples(finite(0.5, 20), finite(0, 2 * np.pi), finite(-20, 20))
# three observer positions at least 1 apart (nearly equal ones sample the same kernel)
observers = st.builds(
    lambda a, g1, g2: [a, a + g1, a + g1 + g2], finite(-50, 0), finite(1, 25), finite(1, 25)
)
fast = settings(max_examples=40, deadline=None)

SCENARIO = get_preset("line")
(X, Y, Z), (VIEW,), (CLOCKING,) = SCENARIO.coordinates, SCENARIO.views, SCENARIO.candidates
(R,) = VIEW.unknowns
catalog_expr = sympy.lambdify([slot_symbol(c, 0) for c in (X, Y, Z)], CLOCKING.catalog, "numpy")
measured_expr = sympy.lambdify(
    [measurement_symbol(1, 0), measurement_symbol(2, 0)], CLOCKING.measured[0], "numpy"
)
measurements = sympy.lambdify([X, Y, Z, R], list(VIEW.measurements), "numpy")
jacobian = sympy.lambdify(
    [X, Y, Z, R], sympy.Matrix(VIEW.measurements).jacobian([X, Y, Z, R]), "numpy"
)


@functools.cache
def symbolic_count(d: int):
    return count_invariants(SCENARIO, d)


def numeric_rank(a: np.ndarray) -> int:
    s = np.linalg.svd(a, compute_uv=False)
    return int(np.sum(s > rank_rtol * s[0]))


def cartesian(cyl) -> np.ndarray:
    c = np.array(cyl, dtype=float).reshape(-1, 3)
    return np.stack([c[:, 0] * np.cos(c[:, 1]), c[:, 0] * np.sin(c[:, 1]), c[:, 2]], axis=-1)


def measurement_jacobian(p: np.ndarray, r: float) -> np.ndarray:
    """d(m_1, m_2 of every point) / d(x_1, y_1, z_1, ..., z_d, r), shape (2d, 3d + 1)."""
    d = len(p)
    J = np.zeros((2 * d, 3 * d + 1))
    for i, (x, y, z) in enumerate(p):
        Ji = np.array(jacobian(x, y, z, r), dtype=float)  # (2, 4): x, y, z, r
        J[2 * i : 2 * i + 2, 3 * i : 3 * i + 3] = Ji[:, :3]
        J[2 * i : 2 * i + 2, -1] = Ji[:, 3]
    return J


@fast
@given(st.lists(cylindrical, min_size=1, max_size=6), observers)
@example([(1.0, 3 * np.pi / 2, 0.0)], [-1.0, 5.0, 1.0])  # theta = 0: tan = 0
@example([(1.0, np.pi / 2 + 1e-9, 2.0)], [-1.0, 0.0, 1.0])  # theta just above pi
@example([(1.0, 1e-9, 2.0)], [-1.0, 0.0, 1.0])  # y -> 0: tan -> infinity
@example([(1.0, 1.1125369292536007e-308, 0.0)], [-34.5])  # y subnormal: tan near overflow
def test_numeric_invariant_is_tan_inverse_of_the_symbolic_expressions(cyl, rs):
    p = cartesian(cyl)
    theta = catalog2invariant(p)
    with np.errstate(divide="ignore", over="ignore"):  # y = 0 exactly: tan = -x/0
        tan_sym = catalog_expr(p[:, 0], p[:, 1], p[:, 2])
        tol = tan_ulps * EPS * (1 + tan_sym**2)
    finite_tan = np.abs(tan_sym) < 1e6
    assert np.all(np.abs(np.tan(theta) - tan_sym)[finite_tan] <= tol[finite_tan])
    # near tan -> infinity compare the angles instead: atan(tan) = theta modulo pi
    assert np.all(np.abs(angle_difference(np.arctan(tan_sym), theta, np.pi)) <= atol_angle)
    for r in rs:
        if np.min(np.abs(p[:, 2] - r)) < 0.5:
            continue  # observer level with a point: the model's pole
        m1, m2 = measurements(p[:, 0], p[:, 1], p[:, 2], r)
        with np.errstate(divide="ignore", over="ignore"):
            tan_measured = measured_expr(m1, m2)  # the same for every r: a view invariant
        # near tan -> infinity y (and m2) can be subnormal, with fewer significant bits:
        # compare the ratio where it is moderate and the angles everywhere
        assert tan_measured[finite_tan] == pytest.approx(tan_sym[finite_tan], rel=tan_ulps * EPS)
        assert np.all(np.abs(angle_difference(np.arctan(tan_measured), theta, np.pi)) <= atol_angle)
        # m1, m2 are the pixel coordinates of a camera with K = T = I: Eq. (27) from pixels
        uv = np.stack([m1, m2], axis=-1)
        from_pixels = pixel2invariant(uv, np.eye(3), np.eye(3), signed=False)
        assert np.all(np.abs(angle_difference(from_pixels, theta, np.pi)) <= 1e4 * atol_angle)


@pytest.mark.parametrize("d", [1, 2, 3, 4])
@fast
@given(data=st.data())
def test_numeric_jacobian_ranks_agree_with_the_symbolic_count(d, data):
    cyl = data.draw(st.lists(cylindrical, min_size=d, max_size=d))
    rs = data.draw(observers)
    p = cartesian(cyl)
    symbolic = symbolic_count(d)
    assert symbolic.count == d  # the paper's Eq. (20) with Sec. IV.C
    projected = []
    for r in rs:
        if np.min(np.abs(p[:, 2] - r)) < 0.5:
            continue  # observer level with a point: the model's pole
        J = measurement_jacobian(p, r)
        assert numeric_rank(J) == 2 * d
        _, _, vt = np.linalg.svd(J)
        kernel = vt[2 * d :]  # d + 1 derivations that keep every measurement fixed
        assert np.allclose(J @ kernel.T, 0, atol=rank_rtol * np.abs(J).max())
        projected.append(kernel[:, :-1])  # their action on the catalog coordinates
    if len(projected) < 2:
        return
    stacked = np.vstack(projected)
    rank = numeric_rank(stacked)
    assert rank == symbolic.jacobian.rank
    assert 3 * d - rank == symbolic.count  # the second method's bound is the count
    # lower bound: the d numeric invariants are independent, and each gradient is
    # orthogonal to every projected kernel (it is a view invariant at first order)
    h = 1e-6
    grads = np.zeros((d, 3 * d))
    for j in range(3 * d):
        dp = np.zeros(3 * d)
        dp[j] = h
        up, down = (p + s * dp.reshape(d, 3) for s in (1, -1))
        grads[:, j] = angle_difference(catalog2invariant(up), catalog2invariant(down)) / (2 * h)
    assert numeric_rank(grads) == symbolic.count
    assert np.allclose(grads @ stacked.T, 0, atol=1e-6 * np.abs(grads).max())
