"""The line of motion and its frame (numeric/line.py)."""

import dataclasses
import functools

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from viewinv.errors import ViewinvError
from viewinv.numeric import Z_AXIS, Line, orthonormal_basis
from viewinv.numeric._validate import EPS

atol_unit = 8 * EPS  # orthonormality of the frame, unitless
rtol_length = 16 * EPS  # round trips through the frame, relative to the coordinates

finite = functools.partial(st.floats, allow_nan=False, allow_infinity=False)
vectors = st.tuples(finite(-1e3, 1e3), finite(-1e3, 1e3), finite(-1e3, 1e3)).map(np.array)
directions = vectors.filter(lambda v: np.abs(v).max() > 1e-3)
lines = st.builds(Line, vectors, directions)
fast = settings(max_examples=80, deadline=None)


@fast
@given(directions)
@example(np.array([0.0, 0.0, 1.0]))
@example(np.array([0.0, 0.0, -1.0]))
@example(np.array([1e-9, -1e-9, -1.0]))  # near the branch switch of Duff et al.
@example(np.array([0.0, 0.0, -0.0 + 1e-300]))
@example(np.array([88.0, 90.0, 1.1125369292536007e-308]))  # a subnormal component
def test_frame_is_a_proper_rotation_with_the_direction_as_third_row(d):
    line = Line([0.0, 0.0, 0.0], d)
    R = line.rotation
    assert np.allclose(R @ R.T, np.eye(3), rtol=0, atol=atol_unit)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=atol_unit)
    assert (R[2] == line.direction).all()
    u = d / np.abs(d).max()  # the test's own norm must not underflow either
    # Relative to the vector's length: a subnormal component carries fewer digits of its own.
    n = np.linalg.norm(u)
    assert np.linalg.norm(line.direction * n - u) <= rtol_length * n


@fast
@given(st.lists(directions, min_size=1, max_size=5))
def test_orthonormal_basis_completes_each_row_to_a_right_handed_frame(ds):
    n = np.array(ds) / np.linalg.norm(ds, axis=-1, keepdims=True)
    e1, e2 = orthonormal_basis(n)
    assert np.allclose(np.cross(e1, e2), n, rtol=0, atol=atol_unit)
    assert np.allclose(np.einsum("ij,ij->i", e1, n), 0, atol=atol_unit)
    assert np.allclose(np.linalg.norm(e1, axis=-1), 1, atol=atol_unit)


def test_z_axis_frame_is_the_world_frame_bit_for_bit():
    p = np.array([[1.5, -2.25, 3.0], [-0.0, 1e-300, -7e200]])
    assert Z_AXIS.is_z_axis and Z_AXIS.is_along_z
    assert (Z_AXIS.rotation == np.eye(3)).all()
    assert np.array_equal(Z_AXIS.to_line_frame(p), p)
    assert np.array_equal(Z_AXIS.from_line_frame(p), p)
    assert Line([0, 0, 0], [0, 0, 4.0]) == Z_AXIS


@fast
@given(lines, finite(-1e3, 1e3))
@example(Z_AXIS, 0.0)
@example(Line([5.0, 0.0, 0.0], [0.0, 0.0, -1.0]), 2.0)
def test_the_observer_maps_to_the_z_axis_of_the_line_frame(line, s):
    q = line.to_line_frame(line.point_at(s))
    scale = np.abs(line.origin).max() + abs(s) + 1.0
    assert np.allclose(q, [0.0, 0.0, s], rtol=0, atol=rtol_length * scale)
    assert line.position_of(line.point_at(s)) == pytest.approx(s, abs=rtol_length * scale)


@fast
@given(lines, st.lists(vectors, min_size=1, max_size=6))
def test_line_frame_round_trip_and_distances(line, pts):
    p = np.array(pts)
    q = line.to_line_frame(p)
    scale = np.abs(p).max() + np.abs(line.origin).max() + 1.0
    assert np.allclose(line.from_line_frame(q), p, rtol=0, atol=4 * rtol_length * scale)
    # distance from the line and position along it are those of the line frame
    foot = line.point_at(line.position_of(p))
    assert np.allclose(
        line.distance(p), np.linalg.norm(p - foot, axis=-1), atol=4 * rtol_length * scale
    )
    v = line.vectors_to_line_frame(p)
    assert np.allclose(line.vectors_from_line_frame(v), p, rtol=0, atol=4 * rtol_length * scale)


def test_zero_direction_is_refused_with_the_value_seen():
    with pytest.raises(ViewinvError, match=r"^line direction must be non-zero, got \[0, 0, 0\]$"):
        Line([1.0, 2.0, 3.0], [0.0, 0.0, 0.0])


@pytest.mark.parametrize(
    ("origin", "direction", "message"),
    [
        ([0, 0, 0], [np.nan, 0, 1], r"line direction must be finite, got \[nan, 0, 1\]"),
        ([np.inf, 0, 0], [0, 0, 1], r"line origin must be finite, got \[inf, 0, 0\]"),
        ([0, 0], [0, 0, 1], r"line origin must have shape \(\.\.\., 3\), got shape \(2,\)"),
        ([0, 0, 0], [[0, 0, 1]], r"line direction must have shape \(3,\), got shape \(1, 3\)"),
        ([0, 0, 0], [0, 1j, 1], r"line direction must be an array of real numbers"),
    ],
)
def test_bad_line_arguments_are_named(origin, direction, message):
    with pytest.raises(ViewinvError, match=message):
        Line(origin, direction)


def test_line_is_frozen_and_hashable():
    line = Line([1, 2, 3], [0, 3, 4])
    assert line.direction.tolist() == [0.0, 0.6, 0.8]
    with pytest.raises(dataclasses.FrozenInstanceError):
        line.origin = np.zeros(3)
    with pytest.raises(ValueError, match="read-only"):
        line.origin[0] = 5.0
    assert line == Line([1, 2, 3], [0, 6, 8])
    assert line != Line([1, 2, 3], [0, -3, -4])
    assert len({line, Line([1, 2, 3], [0, 6, 8])}) == 1
    assert repr(line) == "Line(origin=[1, 2, 3], direction=[0, 0.6, 0.8])"


def test_tiny_and_huge_directions_normalise():
    for scale in (1e-300, 1e300):
        line = Line([0, 0, 0], [scale, 0, 0])
        assert line.direction.tolist() == [1.0, 0.0, 0.0]
