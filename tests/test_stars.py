"""Stars as 3-D points: parallax to position, and the counted selection of usable stars."""

import numpy as np
import pytest

from viewinv.applications.stars import (
    DROP_REASONS,
    StarTable,
    parallax2position,
    radec2unit,
    select_stars,
)
from viewinv.errors import ViewinvError

atol_pc = 1e-12  # parsecs; far below any catalogue's precision


def _table(parallax, error, magnitude=None, n=None):
    n = len(parallax)
    rng = np.random.default_rng(0)
    return StarTable(
        hip=np.arange(1, n + 1),
        ra=rng.uniform(0, 2 * np.pi, n),
        dec=rng.uniform(-np.pi / 2, np.pi / 2, n),
        parallax=parallax,
        parallax_error=error,
        magnitude=np.full(n, 5.0) if magnitude is None else magnitude,
    )


def test_position_distance_is_the_inverse_parallax():
    rng = np.random.default_rng(1)
    ra, dec = rng.uniform(0, 2 * np.pi, 50), rng.uniform(-1.5, 1.5, 50)
    plx = rng.uniform(1.0, 800.0, 50)
    p = parallax2position(ra, dec, plx)
    np.testing.assert_allclose(np.linalg.norm(p, axis=-1), 1000.0 / plx, rtol=4e-16, atol=0)
    np.testing.assert_allclose(
        p / np.linalg.norm(p, axis=-1, keepdims=True), radec2unit(ra, dec), atol=atol_pc
    )


def test_radec_axes():
    u = radec2unit([0.0, np.pi / 2, 0.0], [0.0, 0.0, np.pi / 2])
    np.testing.assert_allclose(u, np.eye(3), atol=1e-16)


@pytest.mark.parametrize("bad", [0.0, -3.5, np.nan, np.inf])
def test_parallax_without_a_distance_is_refused_not_sent_to_infinity(bad):
    with pytest.raises(ViewinvError) as err:
        parallax2position([0.1, 0.2], [0.0, 0.0], [10.0, bad])
    assert str(err.value) == (
        "parallax must be finite and positive (a star with no distance), "
        f"got parallax[1] = {bad:g} mas"
    )


def test_every_star_is_counted_once_under_its_first_reason():
    #            kept  <=0   <=0(+faint)  snr 4  snr 4(+faint)  faint  far
    plx = np.array([100.0, 0.0, -2.0, 4.0, 4.0, 50.0, 2.0])
    err = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.1])
    mag = np.array([5.0, 5.0, 12.0, 5.0, 12.0, 12.0, 5.0])
    cat = select_stars(_table(plx, err, mag), max_magnitude=8.0, max_distance=100.0)
    assert cat.hip.tolist() == [1]
    assert cat.dropped == {
        DROP_REASONS[0]: 2,
        DROP_REASONS[1]: 2,
        DROP_REASONS[2]: 1,
        DROP_REASONS[3]: 1,
    }
    assert cat.n_input == 7 == len(cat) + cat.n_dropped
    assert cat.cuts == {"min_parallax_snr": 5.0, "max_magnitude": 8.0, "max_distance": 100.0}


def test_snr_cut_is_inclusive_and_nan_error_is_dropped():
    cat = select_stars(_table(np.array([5.0, 5.0]), np.array([1.0, np.nan])))
    assert cat.hip.tolist() == [1]
    assert cat.dropped[DROP_REASONS[1]] == 1


def test_no_cut_keeps_everything_with_a_good_parallax():
    cat = select_stars(_table(np.array([10.0, 20.0]), np.array([1.0, 1.0])))
    assert len(cat) == 2 and cat.n_dropped == 0
    assert set(cat.dropped) == set(DROP_REASONS)
    np.testing.assert_allclose(cat.distance, [100.0, 50.0], rtol=0, atol=atol_pc)


def test_brighter_than_adds_to_the_magnitude_count():
    cat = select_stars(_table(np.array([10.0, 20.0, 30.0]), np.ones(3), np.array([3.0, 6.0, 9.0])))
    bright = cat.brighter_than(6.0)
    assert bright.hip.tolist() == [1, 2]
    assert bright.dropped[DROP_REASONS[2]] == 1
    assert bright.cuts["max_magnitude"] == 6.0
    assert bright.n_input == 3 == len(bright) + bright.n_dropped


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"min_parallax_snr": 0}, "min_parallax_snr must be finite and positive, got 0"),
        ({"max_magnitude": np.nan}, "max_magnitude must be finite, got nan"),
        ({"max_distance": -1.0}, "max_distance must be finite and positive, got -1.0"),
        ({"max_magnitude": "bright"}, "max_magnitude must be a number, got 'bright'"),
    ],
)
def test_bad_thresholds(kwargs, message):
    with pytest.raises(ViewinvError) as err:
        select_stars(_table(np.array([10.0]), np.array([1.0])), **kwargs)
    assert str(err.value) == message


def test_table_columns_must_agree():
    with pytest.raises(ViewinvError) as err:
        StarTable(
            hip=[1, 2],
            ra=[0.0],
            dec=[0.0, 0.0],
            parallax=[1.0, 1.0],
            parallax_error=[1.0, 1.0],
            magnitude=[1.0, 1.0],
        )
    assert str(err.value) == "star table columns must have one length, got ra of 1 against 2"
