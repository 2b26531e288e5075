"""Camera model: pixels <-> world-frame bearings through K and T (numeric/camera.py, Eqs. 5-9)."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from strategies import calibration_matrices, finite

from viewinv.errors import ViewinvError
from viewinv.numeric import (
    ATTITUDE_ATOL,
    bearing2pixel,
    pixel2bearing,
    validate_attitude,
    validate_calibration,
)
from viewinv.numeric._validate import EPS

atol_bearing = 1e-13  # rad: bearing round trips through K, T (pixels up to ~1e4)
atol_pixel = 1e-9  # pixels: pixel round trips

quaternions = st.tuples(*[finite(-1, 1)] * 4).filter(lambda q: np.linalg.norm(q) > 0.1)
calibrations = calibration_matrices((100, 5000), 5)
# camera-frame directions within 60 degrees of the optical axis
camera_directions = st.tuples(finite(-1.7, 1.7), finite(-1.7, 1.7), finite(0.1, 10)).map(np.array)
fast = settings(max_examples=80, deadline=None)


def rotation_from_quaternion(q) -> np.ndarray:
    """Attitude from a (not necessarily unit) quaternion [w, x, y, z]."""
    w, x, y, z = np.asarray(q) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


attitudes = quaternions.map(rotation_from_quaternion)


@fast
@given(calibrations, attitudes, st.lists(camera_directions, min_size=1, max_size=5))
@example(np.diag([800.0, 800.0, 1.0]), np.eye(3), [np.array([0.0, 0.0, 1.0])])
def test_bearing_to_pixel_to_bearing_is_the_identity_in_front(K, T, cam):
    ell = np.array(cam) @ T  # world-frame bearings, in front of the camera by construction
    uv, in_front = bearing2pixel(ell, K, T)
    assert in_front.all()
    back = pixel2bearing(uv, K, T)
    unit = ell / np.linalg.norm(ell, axis=-1, keepdims=True)
    assert np.allclose(back, unit, rtol=0, atol=atol_bearing)
    assert np.allclose(np.linalg.norm(back, axis=-1), 1.0, rtol=0, atol=4 * EPS)


@fast
@given(calibrations, attitudes, st.lists(camera_directions, min_size=1, max_size=5))
def test_pixels_follow_the_homography_of_eq_8(K, T, cam):
    ell = np.array(cam) @ T
    uv, _ = bearing2pixel(ell, K, T)
    u_bar = ell @ (K @ T).T  # H l with H = K T
    assert np.allclose(uv, u_bar[:, :2] / u_bar[:, 2:], rtol=0, atol=atol_pixel)
    assert np.allclose(bearing2pixel(pixel2bearing(uv, K, T), K, T)[0], uv, rtol=0, atol=atol_pixel)


@fast
@given(calibrations, attitudes, st.lists(camera_directions, min_size=1, max_size=5))
def test_points_behind_the_camera_are_reported_not_flipped(K, T, cam):
    ell = np.array(cam) @ T
    uv, in_front = bearing2pixel(-ell, K, T)
    assert not in_front.any()
    assert np.isnan(uv).all()  # never the pixel of the opposite direction
    # pixel2bearing always returns the direction in front of the camera
    uv, _ = bearing2pixel(ell, K, T)
    assert ((pixel2bearing(uv, K, T) @ T.T)[:, 2] > 0).all()


def test_principal_point_is_the_optical_axis_and_sideways_bearings_are_masked():
    K = [[800.0, 0.5, 320.0], [0.0, 790.0, 240.0], [0.0, 0.0, 1.0]]
    T = rotation_from_quaternion([1.0, 0.2, -0.1, 0.3])
    assert np.allclose(pixel2bearing([320.0, 240.0], K, T), T[2], rtol=0, atol=4 * EPS)
    uv, in_front = bearing2pixel(np.stack([T[2], -T[2]]), K, T)
    assert in_front.tolist() == [True, False]  # along the optical axis, behind
    assert np.allclose(uv[0], [320.0, 240.0], atol=atol_pixel)
    assert np.isnan(uv[1]).all()
    uv, in_front = bearing2pixel([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]], K, np.eye(3))
    assert in_front.tolist() == [False, False]  # in the camera's z = 0 plane
    assert np.isnan(uv).all()


def test_batched_shapes_are_kept():
    K = np.diag([500.0, 500.0, 1.0])
    uv = np.zeros((2, 4, 2))
    assert pixel2bearing(uv, K, np.eye(3)).shape == (2, 4, 3)
    uv2, mask = bearing2pixel(np.ones((2, 4, 3)), K, np.eye(3))
    assert uv2.shape == (2, 4, 2) and mask.shape == (2, 4)


@pytest.mark.parametrize(
    ("K", "message"),
    [
        (
            [[800, 0, 320], [0.5, 800, 240], [0, 0, 1]],
            r"K must be upper triangular \(Eq\. 7\), got K\[1, 0\] = 0\.5",
        ),
        (
            [[800, 0, 320], [0, 800, 240], [0, 1e-3, 1]],
            r"K must be upper triangular \(Eq\. 7\), got K\[2, 1\] = 0\.001",
        ),
        ([[800, 0, 320], [0, 800, 240], [0, 0, 2]], r"K\[2, 2\] must be 1 \(Eq\. 7\), got 2\.0"),
        ([[-800, 0, 320], [0, 800, 240], [0, 0, 1]], r"K\[0, 0\] = d_x must be positive, got -800"),
        ([[800, 0, 320], [0, 0, 240], [0, 0, 1]], r"K\[1, 1\] = d_y must be positive, got 0"),
        ([[800, 0, np.nan], [0, 800, 240], [0, 0, 1]], r"K must be finite, got K\[0, 2\] = nan"),
        ([[800, 0], [0, 800]], r"K must have shape \(3, 3\), got shape \(2, 2\)"),
    ],
)
def test_bad_calibration_is_refused_with_the_entry_seen(K, message):
    with pytest.raises(ViewinvError, match=message):
        validate_calibration(K)
    with pytest.raises(ViewinvError, match=message):
        pixel2bearing([0.0, 0.0], K, np.eye(3))


def test_attitude_tolerance_is_the_stated_one():
    T = rotation_from_quaternion([0.3, -0.2, 0.9, 0.1])
    inside = T * (1 + 0.4 * ATTITUDE_ATOL)  # T^T T - I about 0.8 atol
    outside = T * (1 + 0.6 * ATTITUDE_ATOL)  # about 1.2 atol
    assert validate_attitude(inside) is not None
    with pytest.raises(
        ViewinvError, match=r"T must be a rotation \(max \|T\^T T - I\| <= atol = 9\.09e-13\)"
    ):
        validate_attitude(outside)
    assert validate_attitude(outside, atol=2 * ATTITUDE_ATOL) is not None


@pytest.mark.parametrize(
    ("T", "message"),
    [
        (np.diag([1.0, 1.0, -1.0]), r"T must be a proper rotation \(det T = \+1\), got det T = -1"),
        (1.01 * np.eye(3), r"T must be a rotation .* got max \|T\^T T - I\| = 0\.0201"),
        (np.ones((3, 3)), r"T must be a rotation"),
        (np.eye(4), r"T must have shape \(3, 3\), got shape \(4, 4\)"),
    ],
)
def test_non_rotation_attitude_is_refused(T, message):
    with pytest.raises(ViewinvError, match=message):
        validate_attitude(T)
    with pytest.raises(ViewinvError, match=message):
        bearing2pixel([0.0, 0.0, 1.0], np.diag([800.0, 800.0, 1.0]), T)


def test_bad_pixels_and_bearings_name_the_row():
    K, T = np.diag([800.0, 800.0, 1.0]), np.eye(3)
    with pytest.raises(ViewinvError, match=r"uv\[1\] must be finite, got \[nan, 3\]"):
        pixel2bearing([[1.0, 2.0], [np.nan, 3.0]], K, T)
    with pytest.raises(ViewinvError, match=r"uv must have shape \(\.\.\., 2\), got shape \(3,\)"):
        pixel2bearing([1.0, 2.0, 3.0], K, T)
    with pytest.raises(ViewinvError, match=r"bearings\[0, 1\] must be non-zero, got \[0, 0, 0\]"):
        bearing2pixel(np.array([[[1.0, 0, 1], [0, 0, 0]]]), K, T)
    with pytest.raises(ViewinvError, match=r"bearings\[2\] must be finite, got \[1, inf, 1\]"):
        bearing2pixel([[1, 0, 1], [0, 1, 1], [1, np.inf, 1]], K, T)
