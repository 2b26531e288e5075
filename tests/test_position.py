"""Position along the line: DLT (Eq. 35), maximum-likelihood refinement, Cramer-Rao bound."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from strategies import finite, lines

from viewinv.errors import DegenerateGeometryError, ViewinvError
from viewinv.numeric import (
    Z_AXIS,
    Line,
    PositionEstimate,
    dlt_position,
    position_crb,
    refine_position,
)
from viewinv.numeric._validate import EPS

rounding_ulps = 4  # position error budget, in eps times scale times condition number
cost_rounding_ulps = 16  # rounding of the angular cost, in eps times its conditioning
rtol_fd = 1e-6  # finite-difference Fisher information vs the closed form
rtol_sigma = 1e-9  # Gauss-Newton sigma at the truth vs the CRB

# catalog points in line-frame cylindrical coordinates, kept off the line
cylindrical = st.tuples(finite(0.5, 100), finite(0, 2 * np.pi), finite(-100, 100))
point_sets = st.lists(cylindrical, min_size=1, max_size=8)
positions = finite(-200, 200)
# per-bearing scale: bearings have arbitrary length and sign
scales = st.lists(finite(1e-3, 1e3) | finite(-1e3, -1e-3), min_size=8, max_size=8)
seeds = st.integers(0, 2**32 - 1)
fast = settings(max_examples=60, deadline=None)


def world_points(line: Line, cyl) -> np.ndarray:
    c = np.array(cyl, dtype=float).reshape(-1, 3)
    q = np.stack([c[:, 0] * np.cos(c[:, 1]), c[:, 0] * np.sin(c[:, 1]), c[:, 2]], axis=-1)
    return line.from_line_frame(q)


def position_tolerance(points, line: Line, s) -> float:
    """Rounding of world-frame inputs, amplified by the geometry (max D / rho)."""
    r = line.point_at(np.asarray(s))
    D = np.linalg.norm(points - r[..., np.newaxis, :], axis=-1)
    cond = float(np.max(D / line.distance(points)))
    scale = float(np.abs(points).max() + np.abs(line.origin).max() + np.abs(s).max() + 1.0)
    return rounding_ulps * EPS * scale * cond


def noisy(bearings, sigma, rng) -> np.ndarray:
    """Unit bearings plus isotropic tangent-plane Gaussian noise (projection of a 3-D normal)."""
    u = bearings / np.linalg.norm(bearings, axis=-1, keepdims=True)
    n = rng.normal(scale=sigma, size=u.shape)
    n -= np.sum(n * u, axis=-1, keepdims=True) * u
    return u + n


def stacked_eq32(bearings, points, line: Line, weights=None):
    """The stacked system (32), A r = b, in the line frame, rows scaled by sqrt(w)."""
    ell = line.vectors_to_line_frame(bearings)
    ell = ell / np.linalg.norm(ell, axis=-1, keepdims=True)
    p = line.to_line_frame(points)
    k = np.array([0.0, 0.0, 1.0])
    A = np.cross(ell, k)[:, :2]
    b = np.cross(ell, p)[:, :2]
    if weights is not None:
        A, b = A * np.sqrt(weights)[:, None], b * np.sqrt(weights)[:, None]
    return A.reshape(-1, 1), b.reshape(-1)


def unit(v) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def angular_cost(bearings, points, line: Line, s, sigma) -> float:
    """sum |l - u|^2 / sigma^2 = sum 2 (1 - cos angle) / sigma^2, the cost ML minimises."""
    return float(np.sum((unit(bearings) - unit(points - line.point_at(s))) ** 2) / sigma**2)


def sin2_cost(bearings, points, line: Line, s, sigma) -> float:
    """sum sin^2(angle between bearing and predicted direction) / sigma^2."""
    cross = np.cross(unit(bearings), unit(points - line.point_at(s)))
    return float(np.sum(cross**2) / sigma**2)


@fast
@given(lines, point_sets, positions, scales)
@example(Z_AXIS, [(1.0, 0.0, 5.0)], 0.0, [1.0] * 8)  # d = 1
@example(Z_AXIS, [(1.0, 0.0, 5.0)], 5.0, [-1.0] * 8)  # observer level with the point
@example(Line([0, 0, 0], [1, 0, 0]), [(0.5, 1.0, 100.0), (0.5, 4.0, -100.0)], 200.0, [1e-3] * 8)
def test_dlt_is_exact_in_noise_free_data_for_every_d(line, cyl, s, lam):
    p = world_points(line, cyl)
    bearings = (p - line.point_at(s)) * np.array(lam[: len(p)])[:, None]
    assert dlt_position(bearings, p, line) == pytest.approx(s, abs=position_tolerance(p, line, s))


@fast
@given(lines, point_sets, positions, seeds, finite(1e-4, 0.1))
def test_dlt_agrees_with_generic_least_squares_on_noisy_data(line, cyl, s, seed, sigma):
    rng = np.random.default_rng(seed)
    p = world_points(line, cyl)
    bearings = noisy(p - line.point_at(s), sigma, rng) * rng.choice([-1.0, 1.0], size=(len(p), 1))
    A, b = stacked_eq32(bearings, p, line)
    (reference,), *_ = np.linalg.lstsq(A, b, rcond=None)
    tol = position_tolerance(p, line, s) * (1 + abs(reference - s))
    assert dlt_position(bearings, p, line) == pytest.approx(reference, abs=tol)
    w = rng.uniform(0.1, 10.0, size=len(p))
    A, b = stacked_eq32(bearings, p, line, w)
    (reference,), *_ = np.linalg.lstsq(A, b, rcond=None)
    assert dlt_position(bearings, p, line, weights=w) == pytest.approx(reference, abs=tol)


@fast
@given(lines, point_sets, positions, seeds)
def test_weights_scale_free_and_zero_weight_drops_a_bearing(line, cyl, s, seed):
    rng = np.random.default_rng(seed)
    p = world_points(line, cyl)
    bearings = noisy(p - line.point_at(s), 1e-2, rng)
    tol = position_tolerance(p, line, s) * (1 + abs(s))
    s0 = dlt_position(bearings, p, line)
    assert dlt_position(bearings, p, line, weights=np.full(len(p), 3.0)) == pytest.approx(
        s0, abs=tol
    )
    if len(p) > 1:
        w = np.ones(len(p))
        w[0] = 0.0
        dropped = dlt_position(bearings[1:], p[1:], line)
        assert dlt_position(bearings, p, line, weights=w) == pytest.approx(dropped, abs=tol)


def test_batched_dlt_equals_frame_by_frame():
    rng = np.random.default_rng(7)
    line = Line([1.0, -2.0, 0.5], [0.2, 0.3, 0.9])
    p = world_points(
        line, np.c_[rng.uniform(1, 20, 6), rng.uniform(0, 6, 6), rng.uniform(-20, 20, 6)]
    )
    s = rng.uniform(-30, 30, size=(4, 5))
    bearings = noisy(p - line.point_at(s)[..., None, :], 1e-3, rng)  # (4, 5, 6, 3)
    w = rng.uniform(0.5, 2, size=(4, 5, 6))
    batched = dlt_position(bearings, p, line)
    weighted = dlt_position(bearings, np.broadcast_to(p, bearings.shape), line, weights=w)
    assert batched.shape == weighted.shape == (4, 5)
    for i in np.ndindex(4, 5):
        assert batched[i] == pytest.approx(dlt_position(bearings[i], p, line), rel=4 * EPS)
        assert weighted[i] == pytest.approx(dlt_position(bearings[i], p, line, w[i]), rel=4 * EPS)


def test_dlt_degenerate_and_bad_input_are_named():
    p = np.array([[1.0, 0.0, 5.0], [0.0, 2.0, -3.0]])
    along = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -2.0]])
    with pytest.raises(
        DegenerateGeometryError,
        match=r"denominator of Eq\. \(35\) is ~0: .* \(all bearings along the line\)",
    ):
        dlt_position(along, p)
    batch = np.stack([p - [0, 0, 1.0], along])
    with pytest.raises(
        DegenerateGeometryError, match=r"denominator of Eq\. \(35\) is ~0 in frame 1"
    ):
        dlt_position(batch, p)
    with pytest.raises(DegenerateGeometryError, match=r"needs at least one bearing, got 0"):
        dlt_position(np.zeros((0, 3)), np.zeros((0, 3)))
    with pytest.raises(DegenerateGeometryError, match=r"all weights are zero"):
        dlt_position(p, p, weights=[0.0, 0.0])
    with pytest.raises(
        ViewinvError, match=r"weights must be finite and non-negative, got weights\[1\] = -1"
    ):
        dlt_position(p, p, weights=[1.0, -1.0])
    with pytest.raises(ViewinvError, match=r"must pair up, got 2 bearings and 1 points"):
        dlt_position(p, p[:1])
    with pytest.raises(ViewinvError, match=r"bearings\[1\] must be non-zero, got \[0, 0, 0\]"):
        dlt_position([[1.0, 0, 0], [0, 0, 0]], p)
    with pytest.raises(ViewinvError, match=r"points\[0\] must be finite, got \[nan, 0, 5\]"):
        dlt_position(p, [[np.nan, 0, 5], [0, 2, -3]])
    with pytest.raises(
        ViewinvError, match=r"bearings must have shape \(\.\.\., N, 3\), got shape \(3,\)"
    ):
        dlt_position([1.0, 0, 0], p)


@fast
@given(lines, point_sets, positions, seeds, finite(1e-4, 3e-2))
@example(
    Z_AXIS, [(0.5, 0.0, 19.0)], 0.0, 8, 0.015625
)  # noise ~ angle to the line: optimum at infinity
def test_refinement_never_increases_the_angular_cost_and_is_stationary(line, cyl, s, seed, sigma):
    rng = np.random.default_rng(seed)
    p = world_points(line, cyl)
    bearings = noisy(p - line.point_at(s), sigma, rng)
    s_dlt = dlt_position(bearings, p, line)
    est = refine_position(bearings, p, line, sigma)
    c_ml = angular_cost(bearings, p, line, est.position, sigma)
    c_dlt = angular_cost(bearings, p, line, s_dlt, sigma)
    # rounding of |l - u|^2: |l - u| (about sigma sqrt(c / N)) times the rounding of u, which is
    # eps times the world-frame scale over the distance to the point, over sigma^2, per term
    D = np.linalg.norm(p - line.point_at(s), axis=-1).min()
    scale = np.abs(p).max() + np.abs(line.origin).max() + abs(s)
    tol = cost_rounding_ulps * EPS * (1 + scale / D) * np.sqrt(len(p) * c_dlt) / sigma
    assert c_ml <= c_dlt + tol
    sin_beta = line.distance(p) / np.linalg.norm(p - line.point_at(s), axis=-1)
    if sigma < 0.1 * sin_beta.max():  # a well-posed frame must converge
        assert est.converged
    if est.converged:
        h = 0.01 * est.sigma  # cost rises by about (h / sigma_s)^2 = 1e-4 on either side
        for side in (-h, h):
            assert angular_cost(bearings, p, line, est.position + side, sigma) >= c_ml - tol
        assert np.allclose(est.point, line.point_at(est.position))
        assert est.residuals.shape == (len(p), 2)
        c_sin2 = sin2_cost(bearings, p, line, est.position, sigma)
        assert np.sum(est.residuals**2) / sigma**2 == pytest.approx(c_sin2, abs=tol)


@fast
@given(lines, point_sets, positions, finite(1e-6, 1e-1))
@example(Z_AXIS, [(1.0, 0.0, 5.0)], 0.0, 1e-3)  # d = 1
# start beyond a point the observer has not reached: a sign-blind residual has a false minimum
@example(Z_AXIS, [(1.24, 2.55, 61.08), (55.5, 2.33, -54.0), (28.6, 4.37, 59.9)], 59.3, 1e-3)
def test_refinement_is_exact_in_noise_free_data_and_its_sigma_is_the_crb(line, cyl, s, sigma):
    p = world_points(line, cyl)
    est = refine_position(p - line.point_at(s), p, line, sigma, s0=s + 3.0)
    assert est.converged
    assert est.position == pytest.approx(s, abs=position_tolerance(p, line, s))
    assert est.sigma == pytest.approx(position_crb(p, s, sigma, line), rel=rtol_sigma)


def test_refined_sigma_is_consistent_with_the_actual_error():
    # deterministic Monte Carlo (fixed seed): 4000 frames, the mean of a chi^2_1 has std 0.022
    rng = np.random.default_rng(20220511)
    line = Line([3.0, 1.0, -2.0], [1.0, -1.0, 2.0])
    p = world_points(
        line, np.c_[rng.uniform(2, 30, 5), rng.uniform(0, 6.3, 5), rng.uniform(-40, 40, 5)]
    )
    s, sigma, frames = 7.5, 2e-3, 4000
    bearings = noisy(np.broadcast_to(p - line.point_at(s), (frames, 5, 3)), sigma, rng)
    est = refine_position(bearings, p, line, sigma)
    assert isinstance(est, PositionEstimate) and est.position.shape == (frames,)
    assert est.converged.all()
    crb = position_crb(p, s, sigma, line)
    err = est.position - s
    assert np.mean((err / est.sigma) ** 2) == pytest.approx(1.0, abs=0.1)
    assert np.sqrt(np.mean(err**2)) / crb < 1.1
    assert abs(np.mean(err)) < 0.1 * crb
    # frame by frame gives the same answers
    for i in range(3):
        one = refine_position(bearings[i], p, line, sigma)
        assert one.position == pytest.approx(est.position[i], abs=1e-12 * (1 + abs(s)))
        assert isinstance(one.converged, bool) and isinstance(one.iterations, int)


@fast
@given(lines, point_sets, positions, finite(1e-5, 1e-1))
@example(Z_AXIS, [(10.0, 0.0, 0.0)], 0.0, 1e-3)
def test_crb_matches_finite_difference_fisher_information(line, cyl, s, sigma):
    p = world_points(line, cyl)
    k = line.direction

    def u(t):
        m = p - line.point_at(t)
        return m / np.linalg.norm(m, axis=-1, keepdims=True)

    D = np.linalg.norm(p - line.point_at(s), axis=-1).min()
    h = 1e-5 * D
    du = (u(s + h) - u(s - h)) / (2 * h)
    fisher = np.sum(du**2) / sigma**2
    crb = position_crb(p, s, sigma, line)
    assert crb > 0
    assert crb == pytest.approx(fisher**-0.5, rel=rtol_fd)
    assert position_crb(p, s, 2 * sigma, line) == 2 * crb  # exact: a power of two
    # an extra point never hurts
    extra = line.point_at(s + 1.0) + np.cross(k, [1.0, 2.0, 3.0])
    assert position_crb(np.vstack([p, extra]), s, sigma, line) <= crb


def test_crb_and_refinement_degenerate_cases_are_named():
    on_line = Z_AXIS.point_at(np.array([1.0, 5.0]))
    with pytest.raises(
        DegenerateGeometryError, match=r"no information on the position: every point is on the line"
    ):
        position_crb(on_line, 0.0, 1e-3)
    with pytest.raises(DegenerateGeometryError, match=r"the observer coincides with a point"):
        position_crb([[0.0, 0.0, 2.0], [1.0, 0.0, 0.0]], 2.0, 1e-3)
    with pytest.raises(DegenerateGeometryError, match=r"needs at least one point, got 0"):
        position_crb(np.zeros((0, 3)), 0.0, 1e-3)
    with pytest.raises(
        ViewinvError, match=r"sigma must be finite and positive, got sigma\[1\] = 0"
    ):
        position_crb([[1.0, 0, 0], [0, 1.0, 0]], 0.0, [1e-3, 0.0])
    with pytest.raises(DegenerateGeometryError, match=r"denominator of Eq\. \(35\)"):
        refine_position(on_line - [0, 0, 3.0], on_line, Z_AXIS, 1e-3)
    with pytest.raises(DegenerateGeometryError, match=r"every point is on the line"):
        refine_position(on_line - [0, 0, 3.0], on_line, Z_AXIS, 1e-3, s0=0.0)
    with pytest.raises(ViewinvError, match=r"s0 must be finite"):
        refine_position([[1.0, 0, 0]], [[1.0, 0, 0]], Z_AXIS, 1e-3, s0=np.nan)


def test_per_bearing_sigma_weights_the_refinement():
    p = np.array([[5.0, 0.0, 0.0], [0.0, 5.0, 10.0], [-3.0, -3.0, -8.0]])
    sig = np.array([1e-3, 1e-3, 1e-1])
    s = 1.0
    est = refine_position(p - [0, 0, s], p, Z_AXIS, sig)
    assert est.sigma == pytest.approx(position_crb(p, s, sig), rel=rtol_sigma)
    assert est.sigma < position_crb(p, s, 1e-1)
