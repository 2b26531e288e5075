"""Scene simulators: what they lay out and what the sensor measures."""

import subprocess
import sys

import numpy as np
import pytest

from viewinv.applications.scenes import (
    AU_PER_PARSEC,
    interstellar_scene,
    perturb_bearings,
    runway_beacons,
    runway_lights,
    runway_scene,
    train_beacons,
    train_scene,
)
from viewinv.applications.stars import StarTable, select_stars
from viewinv.errors import ViewinvError
from viewinv.numeric import angle_difference, bearing2invariant, catalog2invariant

atol_angle = 1e-12  # rad: rounding of a clocking angle of metre-scale points
TINY_SIGMA = 1e-15  # rad: a "noise-free" sensor


def _stars(n=500, seed=0):
    rng = np.random.default_rng(seed)
    t = StarTable(
        hip=np.arange(1, n + 1),
        ra=rng.uniform(0, 2 * np.pi, n),
        dec=np.arcsin(rng.uniform(-1, 1, n)),
        parallax=rng.uniform(10.0, 700.0, n),
        parallax_error=np.ones(n),
        magnitude=rng.uniform(0.0, 9.0, n),
    )
    return select_stars(t)


SCENES = {
    "train": lambda **kw: train_scene(**kw),
    "runway": lambda **kw: runway_scene(**kw),
    "interstellar": lambda **kw: interstellar_scene(_stars(), **kw),
}


@pytest.mark.parametrize("name", SCENES)
def test_noise_free_bearings_point_at_their_catalog_points(name):
    sc = SCENES[name](sigma=TINY_SIGMA, seed=4)
    real = sc.truth >= 0
    to_point = sc.catalog[sc.truth[real]] - sc.observer
    to_point /= np.linalg.norm(to_point, axis=1, keepdims=True)
    np.testing.assert_allclose(sc.bearings[real], to_point, atol=1e-12)
    assert sc.name == name and sc.n_spurious == 2
    assert len(sc.truth) == len(sc.bearings) and real.sum() >= 2


@pytest.mark.parametrize("name", SCENES)
def test_same_seed_same_scene(name):
    a, b = SCENES[name](seed=11), SCENES[name](seed=11)
    assert a.position == b.position
    assert np.array_equal(a.bearings, b.bearings) and np.array_equal(a.truth, b.truth)


@pytest.mark.parametrize("name", SCENES)
def test_catalog_invariant_matches_measured_invariant_within_noise(name):
    sc = SCENES[name](seed=5)
    real = sc.truth >= 0
    measured = bearing2invariant(sc.bearings[real], sc.line)
    err = angle_difference(measured, sc.invariants()[sc.truth[real]])
    sin_beta = np.linalg.norm(np.cross(sc.bearings[real], sc.line.direction), axis=1)
    assert np.all(np.abs(err) < 6 * sc.sigma / sin_beta)


def test_train_beacons_have_well_separated_clocking_angles():
    line, cat, labels = train_beacons()
    theta = np.sort(catalog2invariant(cat, line))
    gaps = np.diff(np.concatenate([theta, theta[:1] + 2 * np.pi]))
    assert gaps.min() > np.deg2rad(4.0)
    assert len(set(labels)) == len(labels) == 40
    # on poles: beacons of one pole share the along-track position and the lateral offset
    s = line.position_of(cat)
    assert np.allclose(s[0::2], s[1::2]) and np.allclose(np.diff(s[0::2]), 40.0)
    assert (cat[:, 2] >= 0.8 - 1e-9).all() and (cat[:, 2] <= 12.0 + 1e-9).all()


def test_train_sees_only_beacons_ahead_within_range():
    sc = train_scene(position=250.0, seed=0)
    ahead = sc.line.position_of(sc.catalog[sc.truth[sc.truth >= 0]]) - 250.0
    assert ahead.min() >= 10.0 and ahead.max() <= 200.0


def test_runway_edge_lights_share_two_clocking_angles():
    sc = runway_scene(seed=0)
    theta = sc.invariants()
    lights = np.array(sc.kinds) == "edge light"
    left = np.array([lab.startswith("left") for lab in sc.labels])
    for row in (lights & left, lights & ~left):
        assert np.ptp(theta[row]) < atol_angle
    beacons = theta[~lights]
    gaps = np.abs(angle_difference(beacons[:, None], theta[lights][None, [0, -1]]))
    assert gaps.min() > np.deg2rad(5.0)
    assert np.abs(angle_difference(beacons[:, None], beacons[None, :]))[
        ~np.eye(len(beacons), dtype=bool)
    ].min() > np.deg2rad(2.0)


def test_runway_layout():
    lights, labels = runway_lights(length=3000.0, spacing=60.0)
    assert lights.shape == (102, 3) and labels[51] == "right edge light 1"
    beacons, _ = runway_beacons()
    assert (beacons[:, 2] > 1.0).all() and (beacons[:, 2] < 20.0).all()
    assert (np.abs(beacons[:, 1]) >= 40.0 - 1e-9).all()
    assert runway_beacons(n_beacons=0)[0].shape == (0, 3)
    only_lights = runway_scene(n_beacons=0, seed=1)
    assert set(only_lights.kinds) == {"edge light"}


def test_interstellar_probe_position_and_sensor_cut():
    stars = _stars()
    sc = interstellar_scene(stars, distance_au=2000.0, sensor_magnitude=4.0, seed=1)
    assert sc.position == 2000.0 / AU_PER_PARSEC and sc.unit == "pc"
    seen = sc.truth[sc.truth >= 0]
    assert len(seen) == int((stars.magnitude <= 4.0).sum())
    assert (stars.magnitude[seen] <= 4.0).all()
    assert sc.labels[0] == f"HIP {stars.hip[0]}"


def test_perturbation_has_the_stated_tangent_plane_spread():
    rng = np.random.default_rng(2)
    u = rng.standard_normal((40_000, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    ell = perturb_bearings(u, 2e-3, rng)
    np.testing.assert_allclose(np.linalg.norm(ell, axis=1), 1.0, atol=1e-15)
    angle = np.arccos(np.clip(np.einsum("ij,ij->i", u, ell), -1, 1))
    # the angle is Rayleigh: mean square 2 sigma^2; 40000 samples give ~1 % precision
    assert abs(np.mean(angle**2) / (2 * 2e-3**2) - 1) < 0.03
    np.testing.assert_allclose(perturb_bearings(u[:3], 0.0, rng), u[:3], rtol=0, atol=4e-16)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: train_scene(view=(50.0, 10.0)), "view must be (near, far) with 0 <= near < far"),
        (lambda: train_scene(sigma=0.0), "sigma must be finite and positive, got 0.0"),
        (lambda: train_scene(n_spurious=-1), "n_spurious must be an integer >= 0, got -1"),
        (lambda: train_beacons(n_poles=1), "n_poles must be an integer >= 2, got 1"),
        (lambda: runway_scene(position=np.nan), "position must be finite, got nan"),
        (lambda: interstellar_scene("stars"), "stars must be a StarCatalog, got str"),
        (
            lambda: perturb_bearings([[0, 0, 1.0]], -1.0, np.random.default_rng()),
            "sigma must be finite and non-negative, got -1.0",
        ),
    ],
)
def test_bad_arguments(call, message):
    with pytest.raises(ViewinvError) as err:
        call()
    assert str(err.value).startswith(message)


def test_numeric_core_imports_without_matplotlib():
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "import viewinv.applications.scenes, viewinv.applications.stars, viewinv.applications.hipparcos\n"
        "assert 'matplotlib.pyplot' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
