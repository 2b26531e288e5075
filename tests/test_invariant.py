"""The clocking-angle invariant (numeric/invariant.py, Eqs. 22-27)."""

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from strategies import calibration_matrices, finite, lines, unit_vectors

import viewinv.numeric.invariant as invariant_module
from viewinv.errors import DegenerateGeometryError, ViewinvError
from viewinv.numeric import (
    ON_LINE_SIN,
    Z_AXIS,
    Line,
    angle_difference,
    bearing2invariant,
    bearing2pixel,
    catalog2invariant,
    invariant_sigma,
    orthonormal_basis,
    pixel2invariant,
)
from viewinv.numeric._validate import EPS

ulp_2pi = np.spacing(2 * np.pi)  # rad, one ulp of the largest angle
atol_angle_ulps = 4 * ulp_2pi  # rad: "a few ulp"
rounding_ulps = 4  # world-frame rounding budget, in eps times the condition number
atol_pixel_angle_per_cond = 256 * EPS  # rad per unit condition number, through K and T
rtol_sigma = 1e-6  # analytic vs finite-difference sigma

angles = finite(0, 2 * np.pi, exclude_max=True)
# a catalog point in line-frame cylindrical coordinates (rho, phi, z)
cylindrical = st.tuples(finite(1e-3, 100), angles, finite(-100, 100))
positions = finite(-1000, 1000)
calibrations = calibration_matrices((200, 4000), 3)
# camera attitude relative to the look-at attitude: roll, tilt of the point off axis, azimuth
camera_offsets = st.tuples(angles, finite(0, 0.6), angles)
fast = settings(max_examples=100, deadline=None)


def safe_norm(v) -> float:
    """Euclidean norm without underflow of the squares."""
    m = float(np.abs(v).max())
    return m * float(np.linalg.norm(np.asarray(v) / m)) if m > 0 else 0.0


def point_from_cylindrical(line: Line, rho: float, phi: float, z: float) -> np.ndarray:
    return line.from_line_frame([rho * np.cos(phi), rho * np.sin(phi), z])


def expected_angle(rho: float, phi: float) -> float:
    """Clocking angle of a line-frame point at azimuth phi: n = k x p points to phi + pi/2."""
    return (phi + np.pi / 2) % (2 * np.pi)


def agreement_tolerance(p, line: Line, s: float) -> float:
    """Rounding of world-frame inputs, amplified by 1/sin of the angle to the line."""
    rho = float(line.distance(p))
    scale = np.abs(p).max() + np.abs(line.origin).max() + abs(s) + 1.0
    return rounding_ulps * EPS * scale / rho + atol_angle_ulps


def rotation(axis: int, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i] = R[j, j] = c
    R[i, j], R[j, i] = -s, s
    return R


def looking_at(direction, offsets) -> np.ndarray:
    """An attitude T (world to camera) that sees ``direction`` off axis by the given tilt."""
    roll, tilt, azimuth = offsets
    u = direction / np.linalg.norm(direction)
    e1, e2 = orthonormal_basis(u)
    T_look = np.stack([e1, e2, u])  # T_look u = [0, 0, 1]
    return rotation(2, azimuth) @ rotation(0, tilt) @ rotation(2, roll) @ T_look


@fast
@given(lines, cylindrical, positions, positions)
@example(Z_AXIS, (1.0, 3 * np.pi / 2, 0.0), 5.0, -5.0)  # theta = 0: n along +x
@example(Z_AXIS, (1.0, np.pi / 2, 0.0), 5.0, -5.0)  # theta = pi
@example(Z_AXIS, (1.0, 3 * np.pi / 2 - 1e-17, 2.0), 0.0, 1.0)  # theta just below 2 pi
@example(Z_AXIS, (1e-3, 1.0, 100.0), -1000.0, 1000.0)  # nearly along the line
@example(Line([50.0, -20.0, 3.0], [0.0, 0.0, -1.0]), (2.0, 0.0, 0.0), 3.0, 99.0)
def test_invariant_is_independent_of_observer_position(line, cyl, s1, s2):
    p = point_from_cylindrical(line, *cyl)
    theta_catalog = catalog2invariant(p, line)
    assert angle_difference(theta_catalog, expected_angle(*cyl[:2])) == pytest.approx(
        0.0, abs=agreement_tolerance(p, line, 0.0)
    )
    for s in (s1, s2):
        bearing = p - line.point_at(s)
        tol = agreement_tolerance(p, line, s)
        assert abs(angle_difference(bearing2invariant(bearing, line), theta_catalog)) <= tol
        unsigned = bearing2invariant(-bearing, line, signed=False)
        unsigned_catalog = catalog2invariant(p, line, signed=False)
        assert abs(angle_difference(unsigned, unsigned_catalog, np.pi)) <= tol


@fast
@given(st.tuples(finite(-1e3, 1e3), finite(-1e3, 1e3), finite(-1e3, 1e3)), positions)
@example((0.0, -1.0, 0.0), 0.0)  # theta = 0 exactly
@example((-0.0, -1.0, 7.0), 3.0)  # signed zero: 0, not 2 pi
@example((-1e-20, -1.0, 0.0), 1.0)  # rounds to 2 pi: reported as 0
@example((0.0, 1.0, 0.0), -2.0)  # theta = pi
@example((4e-5, 0.0, 1e3), 0.0)  # sin(beta) = 4e-8, a few times the threshold
@example((0.0, 5e-324, 2e-311), 0.0)  # subnormal, nearly along the line
def test_catalog_and_bearing_agree_to_a_few_ulp_on_the_z_axis(p, s):
    p = np.array(p)
    assume(np.hypot(p[0], p[1]) > 2 * ON_LINE_SIN * (safe_norm(p) + abs(s)))
    bearing = p - [0.0, 0.0, s]
    theta = catalog2invariant(p)
    # the same function of the same x, y: bit for bit
    assert bearing2invariant(bearing) == theta
    assert catalog2invariant(p, signed=False) == bearing2invariant(bearing, signed=False)
    # a unit bearing differs only by the rounding of the normalisation
    unit = bearing / safe_norm(bearing)
    assert abs(angle_difference(bearing2invariant(unit), theta)) <= atol_angle_ulps
    assert 0.0 <= theta < 2 * np.pi


@fast
@given(lines, cylindrical, positions, positions, calibrations, camera_offsets, camera_offsets)
@example(Z_AXIS, (10.0, 0.0, 5.0), 0.0, 50.0, np.diag([800.0, 800.0, 1.0]), (0, 0, 0), (0, 0.5, 1))
def test_invariant_from_pixels_is_independent_of_observer_position_and_attitude(
    line, cyl, s1, s2, K, offsets1, offsets2
):
    p = point_from_cylindrical(line, *cyl)
    theta = catalog2invariant(p, line)
    for s, offsets in ((s1, offsets1), (s2, offsets2)):
        bearing = p - line.point_at(s)
        T = looking_at(bearing, offsets)
        uv, in_front = bearing2pixel(bearing, K, T)
        assert in_front
        sin_beta = float(line.distance(p)) / np.linalg.norm(bearing)
        cond = 1.0 / sin_beta + float(np.abs(uv).max()) / min(K[0, 0], K[1, 1])
        tol = agreement_tolerance(p, line, s) + atol_pixel_angle_per_cond * cond
        assert abs(angle_difference(pixel2invariant(uv, K, T, line), theta)) <= tol
        theta_u = pixel2invariant(uv, K, T, line, signed=False)
        assert abs(angle_difference(theta_u, theta, np.pi)) <= tol


@fast
@given(
    st.lists(
        st.tuples(finite(-1e6, 1e6), finite(-1e6, 1e6), finite(-1e6, 1e6)), min_size=1, max_size=20
    )
)
@example([(-0.0, -1.0, 0.0), (0.0, 1.0, 0.0), (1e-300, -1e-300, 0.0), (-1e-20, -1.0, 0.0)])
@example([(1e300, 1e300, -1e300), (0.0, 0.0, 5.0)])
def test_signed_angles_are_in_0_2pi_and_unsigned_in_0_pi_and_agree_modulo_pi(rows):
    v = np.array(rows)
    signed = catalog2invariant(v)
    unsigned = catalog2invariant(v, signed=False)
    on = np.isnan(signed)
    assert (np.isnan(unsigned) == on).all()
    assert ((signed[~on] >= 0) & (signed[~on] < 2 * np.pi)).all()
    assert ((unsigned[~on] >= 0) & (unsigned[~on] < np.pi)).all()
    assert np.all(np.abs(angle_difference(unsigned[~on], signed[~on], np.pi)) <= atol_angle_ulps)


@fast
@given(st.lists(unit_vectors, min_size=1, max_size=10), lines, st.integers(-600, 600))
def test_scaling_a_bearing_keeps_its_angle_and_flipping_it_adds_pi(rows, line, k):
    ell = np.array(rows)
    assume((np.linalg.norm(np.cross(ell, line.direction), axis=-1) > 1e-6).all())
    theta = bearing2invariant(ell, line)
    scaled = ell * 2.0**k  # a power of two: exactly the same line-frame ratios
    assert np.array_equal(bearing2invariant(scaled, line), theta)
    flipped = bearing2invariant(-ell, line)
    assert np.all(np.abs(angle_difference(flipped, theta + np.pi)) <= atol_angle_ulps)
    # an unsigned line of sight does not see the flip at all
    unsigned = bearing2invariant(ell, line, signed=False)
    assert np.array_equal(bearing2invariant(-ell, line, signed=False), unsigned)


def test_points_on_the_line_are_masked_or_raise():
    t = ON_LINE_SIN
    v = np.array(
        [
            [0.0, 0.0, 3.0],  # on the line
            [0.0, 0.0, 0.0],  # at the origin of the line: on it
            [0.5 * t, 0.0, 1.0],  # sin(beta) below the threshold
            [2.0 * t, 0.0, 1.0],  # above it
            [1.0, 1.0, 0.0],
        ]
    )
    theta = catalog2invariant(v)
    assert np.isnan(theta[:3]).all() and np.isfinite(theta[3:]).all()
    with pytest.raises(DegenerateGeometryError, match=r"points\[0\] = \[0, 0, 3\] is on the line"):
        catalog2invariant(v, on_line="raise")
    with pytest.raises(
        DegenerateGeometryError,
        match=r"bearings\[0\] = \[7.45058e-09, 0, 1\] is on the line .*min_sin = 1\.49e-08",
    ):
        bearing2invariant(v[2:], on_line="raise")
    assert np.isfinite(bearing2invariant(v[2:], min_sin=0.0)).all()  # only exact zeros of k x v
    assert np.isnan(bearing2invariant(v[3:], min_sin=0.9)[0])
    # on a general line, the distance to the line decides
    line = Line([1.0, 2.0, 3.0], [1.0, 1.0, 0.0])
    assert np.isnan(catalog2invariant(line.point_at([0.0, 5.0, -7.0]), line)).all()
    assert np.isnan(bearing2invariant([[2.0, 2.0, 0.0]], line)).all()


def test_bad_input_names_the_row_and_value():
    with pytest.raises(ViewinvError, match=r"points\[2\] must be finite, got \[nan, 1, 2\]"):
        catalog2invariant([[1, 2, 3], [4, 5, 6], [np.nan, 1, 2]])
    with pytest.raises(ViewinvError, match=r"bearings\[0, 1\] must be finite, got \[1, -inf, 0\]"):
        bearing2invariant([[[1, 2, 3], [1, -np.inf, 0]]])
    with pytest.raises(ViewinvError, match=r"bearings\[1\] must be non-zero, got \[0, 0, 0\]"):
        bearing2invariant([[1, 2, 3], [0, 0, 0]])
    with pytest.raises(
        ViewinvError, match=r"points must have shape \(\.\.\., 3\), got shape \(4, 2\)"
    ):
        catalog2invariant(np.zeros((4, 2)))
    with pytest.raises(
        ViewinvError, match=r"on_line must be one of \('nan', 'raise'\), got 'mask'"
    ):
        catalog2invariant([1, 2, 3], on_line="mask")
    with pytest.raises(ViewinvError, match=r"min_sin must be in \[0, 1\), got 1\.5"):
        catalog2invariant([1, 2, 3], min_sin=1.5)
    with pytest.raises(
        ViewinvError, match=r"points\[0\] = \[1e\+308, 0, 0\] overflows in the line frame"
    ):
        catalog2invariant([[1e308, 0, 0]], Line([-1e308, 0, 0], [0, 0, 1]))
    with pytest.raises(
        ViewinvError, match=r"bearings\[1\] = \[1\.5e\+308, 1\.5e\+308, 1\.5e\+308\] overflows"
    ):
        bearing2invariant([[1, 0, 0], [1.5e308] * 3], Line([0, 0, 0], [1, 1, 1]))


def test_blocks_are_seamless(monkeypatch):
    monkeypatch.setattr(invariant_module, "_BLOCK_ROWS", 7)
    monkeypatch.setattr(invariant_module._SCRATCH, "bufs", None)
    rng = np.random.default_rng(5)
    v = rng.normal(size=(30, 3))
    v[[3, 6, 7, 20]] = [[0, 0, 1], [0, 0, -2], [1e-300, 0, 0], [0, 0, 0]]
    line = Line([0.1, 0.2, 0.3], [0.0, 1.0, 1.0])
    for ln in (Z_AXIS, line):
        for signed in (True, False):
            whole = catalog2invariant(v, ln, signed=signed)
            rows = np.array([catalog2invariant(r, ln, signed=signed) for r in v])
            assert np.array_equal(whole, rows, equal_nan=True)
    v[22] = np.nan
    with pytest.raises(ViewinvError, match=r"points\[22\] must be finite"):
        catalog2invariant(v)
    monkeypatch.setattr(invariant_module._SCRATCH, "bufs", None)


def test_shapes_follow_the_input():
    assert np.ndim(catalog2invariant([1.0, 2.0, 3.0])) == 0
    assert catalog2invariant(np.ones((2, 5, 3))).shape == (2, 5)
    assert bearing2invariant(np.ones((0, 3))).shape == (0,)


@fast
@given(unit_vectors, lines, finite(1e-6, 1e-2))
@example(np.array([1.0, 0.0, 0.0]), Z_AXIS, 1e-3)
@example(np.array([1e-4, 0.0, 1.0]) / np.hypot(1e-4, 1.0), Z_AXIS, 1e-6)  # nearly along the line
def test_invariant_sigma_is_sigma_times_the_gradient_norm(ell, line, sigma):
    sin_beta = float(np.linalg.norm(np.cross(line.direction, ell)))
    assume(sin_beta > 1e-4)
    # finite differences of theta along an orthonormal basis of the tangent plane of ell
    e1, e2 = orthonormal_basis(ell)
    h = 1e-7 * sin_beta
    grad = [
        angle_difference(bearing2invariant(ell + h * e, line), bearing2invariant(ell - h * e, line))
        / (2 * h)
        for e in (e1, e2)
    ]
    expected = sigma * float(np.hypot(*grad))
    assert invariant_sigma(ell, sigma, line) == pytest.approx(expected, rel=rtol_sigma)
    # Two ways of computing sin(beta) agree to about eps / sin(beta) (cancellation near the line).
    rtol_formula = max(1e-12, 64 * np.finfo(float).eps / sin_beta)
    assert invariant_sigma(ell, sigma, line) == pytest.approx(sigma / sin_beta, rel=rtol_formula)


def test_invariant_sigma_grows_towards_the_line_and_matches_monte_carlo():
    betas = np.array([1.0, 0.1, 1e-3])
    ell = np.stack([np.sin(betas), np.zeros(3), np.cos(betas)], axis=-1)
    s = invariant_sigma(ell, 1e-4)
    assert np.all(np.diff(s) > 0)
    assert s == pytest.approx(1e-4 / np.sin(betas), rel=1e-12)
    assert invariant_sigma([0.0, 0.0, 1.0], 1e-4) == np.inf
    # Monte Carlo with isotropic tangent-plane noise (fixed seed: deterministic)
    rng = np.random.default_rng(2022)
    e1, e2 = orthonormal_basis(ell[1])
    noise = rng.normal(scale=1e-4, size=(20000, 2))
    samples = ell[1] + noise[:, :1] * e1 + noise[:, 1:] * e2
    spread = np.std(angle_difference(bearing2invariant(samples), bearing2invariant(ell[1])))
    assert spread == pytest.approx(s[1], rel=0.05)  # 20000 samples: std error 0.5 %


@fast
@given(finite(-50, 50), finite(-50, 50), st.sampled_from([2 * np.pi, np.pi]))
@example(np.pi, 0.0, 2 * np.pi)  # exactly half a period: -P/2
@example(-np.pi, 0.0, 2 * np.pi)
@example(0.0, np.nextafter(2 * np.pi, 0), 2 * np.pi)
@example(1e-300, 0.0, np.pi)
def test_angle_difference_is_wrapped_to_the_half_open_period(a, b, period):
    d = angle_difference(a, b, period)
    assert -period / 2 <= d < period / 2
    k = (a - b - d) / period
    assert k == pytest.approx(round(k), abs=1e-12)
    if abs(a - b) < period / 2:
        assert d == a - b  # exact


def test_angle_difference_passes_nan_and_checks_period():
    assert np.isnan(angle_difference(np.nan, 1.0))
    with pytest.raises(ViewinvError, match=r"period must be finite and positive, got 0"):
        angle_difference(1.0, 2.0, 0)
