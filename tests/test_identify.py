"""Identify-and-locate recovers the truth on simulated scenes."""

import dataclasses
import functools

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from viewinv.applications.scenes import (
    perturb_bearings,
    random_unit_vectors,
    runway_scene,
    train_scene,
)
from viewinv.errors import ViewinvError
from viewinv.numeric import (
    INDEX_KINDS,
    Z_AXIS,
    Identification,
    Line,
    identify_and_locate,
    invariant_windows,
    prepare_catalog,
)
from viewinv.numeric import identify as identify_module

#: Position error allowed, in reported standard deviations (plus rounding).
POSITION_SIGMAS = 6.0


@dataclasses.dataclass(frozen=True)
class SimScene:
    catalog: np.ndarray
    line: Line
    position: float
    bearings: np.ndarray
    truth: np.ndarray  # catalog row of each bearing, -1 spurious
    sigma: float


def simulate(seed, *, n_catalog=500, n_seen=8, n_spurious=2, sigma=1e-4, line=Z_AXIS):
    """Catalog in a thick cylinder about the line, observer inside it, noisy bearings."""
    rng = np.random.default_rng(seed)
    rho = rng.uniform(20.0, 200.0, n_catalog)
    phi = rng.uniform(0.0, 2 * np.pi, n_catalog)
    z = rng.uniform(-500.0, 500.0, n_catalog)
    local = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)
    catalog = line.from_line_frame(local)
    position = float(rng.uniform(-300.0, 300.0))
    seen = rng.choice(n_catalog, n_seen, replace=False)
    measured = perturb_bearings(catalog[seen] - line.point_at(position), sigma, rng)
    bearings = np.concatenate([measured, random_unit_vectors(n_spurious, rng)])
    truth = np.concatenate([seen, np.full(n_spurious, -1)])
    order = rng.permutation(len(bearings))
    return SimScene(catalog, line, position, bearings[order], truth[order], sigma)


def assert_recovers_truth(result: Identification, scene, *, allow_spurious_matches=True):
    if _refused_as_few(result, scene):
        return
    assert result.located
    assert abs(result.position - scene.position) <= POSITION_SIGMAS * result.sigma + 1e-9
    truth = np.asarray(scene.truth)
    matched_truth = truth[result.observations]
    real = matched_truth >= 0
    # a real detection is never matched to the wrong point
    assert np.array_equal(matched_truth[real], result.catalog_index[real])
    if not allow_spurious_matches:
        assert real.all()
    assert np.allclose(result.point, scene.line.point_at(result.position))


def _refused_as_few(result: Identification, scene) -> bool:
    """A right fix from at most FEW_MATCHES matches refused by its combined test (issue 18).

    Such a fix is held to FEW_MATCH_SIGNIFICANCE (its fit and its near misses
    combined), so an honest one is refused about that often.
    """
    if result.located or "fails the combined test" not in result.reason:
        return False
    fix = result.hypotheses[0]
    assert fix.observations.size <= identify_module.FEW_MATCHES
    assert np.array_equal(np.asarray(scene.truth)[fix.observations], fix.catalog_index)
    return True


# --- property tests --------------------------------------------------------------

lines = st.sampled_from(
    [Z_AXIS, Line([5.0, -3.0, 2.0], [1.0, 2.0, 0.5]), Line([0.0, 0.0, 0.0], [0.0, 0.0, -1.0])]
)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_catalog=st.integers(20, 2000),
    n_seen=st.integers(2, 12),
    n_spurious=st.integers(0, 4),
    sigma=st.floats(1e-6, 1e-4),
    line=lines,
)
@example(seed=1, n_catalog=20, n_seen=2, n_spurious=4, sigma=1e-4, line=Z_AXIS)
@example(seed=2, n_catalog=2000, n_seen=12, n_spurious=0, sigma=1e-6, line=Z_AXIS)
def test_identify_and_locate_recovers_simulated_truth(
    seed, n_catalog, n_seen, n_spurious, sigma, line
):
    scene = simulate(
        seed, n_catalog=n_catalog, n_seen=n_seen, n_spurious=n_spurious, sigma=sigma, line=line
    )
    result = identify_and_locate(scene.bearings, scene.catalog, line, sigma=sigma)
    assert_recovers_truth(result, scene)
    real = scene.truth >= 0
    # at this density a spurious bearing meets a catalog direction with odds ~1e-4
    assert set(result.observations.tolist()) <= set(np.flatnonzero(real).tolist())
    assert np.all(np.isnan(result.residuals[result.unmatched]))
    assert np.all(result.residuals[result.observations] <= 5.0 * 1.1 * sigma)


@settings(max_examples=10, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1))
def test_identification_is_the_same_for_every_index_kind(seed):
    scene = simulate(seed, n_catalog=3000, sigma=3e-4)
    results = [
        identify_and_locate(scene.bearings, prepare_catalog(scene.catalog, index=kind), sigma=3e-4)
        for kind in INDEX_KINDS
    ]
    for r in results[1:]:
        assert np.array_equal(r.observations, results[0].observations)
        assert np.array_equal(r.catalog_index, results[0].catalog_index)
        assert r.position == results[0].position and r.candidates == results[0].candidates


# --- scenes of the paper's applications ------------------------------------------------


@pytest.mark.parametrize("make", [train_scene, runway_scene], ids=["train", "runway"])
@pytest.mark.parametrize("seed", range(4))
def test_application_scenes(make, seed):
    scene = make(seed=seed)
    result = identify_and_locate(scene.bearings, scene.catalog, scene.line, sigma=scene.sigma)
    assert_recovers_truth(result, scene, allow_spurious_matches=False)
    assert set(result.unmatched.tolist()) >= set(np.flatnonzero(scene.spurious).tolist())


def test_runway_edge_lights_share_planes_but_are_told_apart_or_flagged():
    scene = runway_scene(seed=0)
    result = identify_and_locate(scene.bearings, scene.catalog, scene.line, sigma=scene.sigma)
    assert result.ambiguous  # lights nearly in line with the observer
    for obs, rows in result.ambiguous.items():
        assert len(rows) >= 2 and scene.truth[obs] in rows
        assert obs not in result.observations
    kinds = {scene.kinds[r] for r in result.catalog_index}
    assert "edge light" in kinds and "beacon" in kinds


# --- ambiguity (Fig. 3) -----------------------------------------------------------


def _frame(points, observer, extra=()):
    pts = np.asarray(points, dtype=float)
    bearings = np.concatenate([pts - observer, np.reshape(extra, (-1, 3))])
    return bearings


ANCHORS = [[30.0, 40.0, 10.0], [-50.0, 20.0, -30.0], [10.0, -60.0, 80.0], [-25.0, -35.0, 5.0]]


def test_coplanar_catalog_points_are_told_apart_by_position():
    """Same clocking angle (Fig. 3), different elevation: the position decides."""
    catalog = np.array([[10.0, 0.0, 50.0], [10.0, 0.0, -80.0], *ANCHORS])
    observer = np.array([0.0, 0.0, 0.0])
    bearings = _frame(catalog[[0, 2, 3, 4, 5]], observer)
    result = identify_and_locate(bearings, catalog, sigma=1e-6)
    assert result.matches == {0: 0, 1: 2, 2: 3, 3: 4, 4: 5}
    assert not result.ambiguous and abs(result.position) < 1e-6


def test_points_in_line_with_the_observer_are_reported_ambiguous():
    catalog = np.array(
        [[10.0, 0.0, 50.0], [20.0, 0.0, 100.0], *ANCHORS]
    )  # 0, 1 and the origin collinear
    bearings = _frame(catalog[[0, 2, 3, 4, 5]], np.zeros(3))
    result = identify_and_locate(bearings, catalog, sigma=1e-6)
    assert dict(result.ambiguous) == {0: (0, 1)} or dict(result.ambiguous) == {0: (1, 0)}
    assert 0 not in result.observations and 0 not in result.unmatched
    assert np.isnan(result.residuals[0])
    assert result.matches == {1: 2, 2: 3, 3: 4, 4: 5}


# --- tracking mode ------------------------------------------------------------------------


def test_prior_picks_the_candidate_consistent_with_it():
    """One bearing, two coplanar candidates: only a prior can tell which."""
    catalog = np.array([[10.0, 0.0, 50.0], [10.0, 0.0, -80.0], [50.0, 50.0, 0.0]])
    truth_s = 20.0
    bearing = catalog[[1]] - [0.0, 0.0, truth_s]
    # From s = 150 the same bearing points at candidate 0: the frame alone cannot decide.
    assert np.allclose(np.cross(catalog[0] - [0.0, 0.0, 150.0], bearing[0]), 0.0)
    near = identify_and_locate(bearing, catalog, sigma=1e-6, prior=(19.0, 2.0), min_matches=1)
    assert near.matches == {0: 1} and abs(near.position - truth_s) < 1e-4
    other = identify_and_locate(bearing, catalog, sigma=1e-6, prior=(151.0, 2.0), min_matches=1)
    assert other.matches == {0: 0} and abs(other.position - 150.0) < 1e-4
    far = identify_and_locate(bearing, catalog, sigma=1e-6, prior=(400.0, 1.0), min_matches=1)
    assert not far.located


def test_prior_leaves_a_good_frame_unchanged():
    scene = simulate(11, n_catalog=800, sigma=1e-4)
    free = identify_and_locate(scene.bearings, scene.catalog, sigma=1e-4)
    tracked = identify_and_locate(
        scene.bearings, scene.catalog, sigma=1e-4, prior=(scene.position + 0.5, 1.0)
    )
    assert tracked.matches == free.matches
    assert tracked.position == pytest.approx(free.position, abs=1e-9)


def test_prior_rescues_a_frame_dense_with_lookalikes():
    """With a prior, candidate pairs far from it never enter the consensus.

    The one match left is right, but in 20,000 points at 5e-4 rad a lookalike
    near the prior is likely, and the false-match probability says so: the fix
    is claimed only when the caller accepts that risk.
    """
    scene = simulate(4, n_catalog=20000, n_seen=3, n_spurious=6, sigma=5e-4)
    kwargs = {"sigma": 5e-4, "prior": (scene.position, 0.2), "min_matches": 1}
    tracked = identify_and_locate(scene.bearings, scene.catalog, max_false_match=1.0, **kwargs)
    assert_recovers_truth(tracked, scene)
    assert tracked.false_match_probability > 0.1
    refused = identify_and_locate(scene.bearings, scene.catalog, **kwargs)
    assert not refused.located and refused.reason.startswith("the false-match probability")
    assert refused.false_match_probability == tracked.false_match_probability


# --- degenerate frames ------------------------------------------------------------


def test_only_spurious_detections_are_not_located():
    scene = simulate(3, n_catalog=50, n_seen=0, n_spurious=6, sigma=1e-5)
    result = identify_and_locate(scene.bearings, scene.catalog, sigma=1e-5)
    assert not result.located and np.isnan(result.position) and np.isnan(result.sigma)
    assert result.unmatched.tolist() == list(range(6)) and result.matches == {}
    assert np.all(np.isnan(result.point)) and np.all(np.isnan(result.residuals))


def test_too_few_consistent_detections_are_not_located():
    scene = simulate(5, n_catalog=200, n_seen=2, n_spurious=0, sigma=1e-5)
    assert identify_and_locate(scene.bearings, scene.catalog, sigma=1e-5).located
    assert not identify_and_locate(scene.bearings, scene.catalog, sigma=1e-5, min_matches=3).located


def test_bearing_along_the_line_is_unmatched():
    scene = simulate(6, n_catalog=300, n_seen=5, n_spurious=0, sigma=1e-5)
    bearings = np.concatenate([scene.bearings, [[0.0, 0.0, 1.0]]])
    result = identify_and_locate(bearings, scene.catalog, sigma=1e-5)
    assert 5 in result.unmatched and len(result.observations) == 5


def test_catalog_points_on_the_line_are_not_indexed():
    catalog = prepare_catalog([[0.0, 0.0, 5.0], *ANCHORS])
    assert catalog.indexed.tolist() == sorted(range(1, 5), key=lambda r: catalog.invariants[r])
    assert np.isnan(catalog.invariants[0])


def test_unsigned_lines_of_sight():
    scene = simulate(7, n_catalog=400, sigma=1e-5)
    flips = np.where(np.random.default_rng(0).random(len(scene.bearings)) < 0.5, -1.0, 1.0)
    result = identify_and_locate(
        scene.bearings * flips[:, None], scene.catalog, sigma=1e-5, signed=False
    )
    assert_recovers_truth(result, scene)
    assert len(result.observations) >= 6


def test_catalog_errors_widen_the_gates():
    scene = simulate(8, n_catalog=300, n_seen=10, n_spurious=0, sigma=1e-5)
    rng = np.random.default_rng(1)
    rough = scene.catalog + rng.normal(0.0, 0.05, scene.catalog.shape)  # 5 cm catalog error
    exact_gates = identify_and_locate(scene.bearings, rough, sigma=1e-5)
    catalog = prepare_catalog(rough, point_sigma=0.05)
    wide_gates = identify_and_locate(scene.bearings, catalog, sigma=1e-5)
    assert len(wide_gates.observations) == 10 > len(exact_gates.observations)
    assert_recovers_truth(wide_gates, scene)


def test_prepared_catalog_and_raw_points_agree_and_ids_are_reported():
    scene = simulate(9, n_catalog=300)
    ids = [f"P{i}" for i in range(300)]
    raw = identify_and_locate(scene.bearings, scene.catalog, sigma=1e-4, catalog_ids=ids)
    prepared = identify_and_locate(
        scene.bearings, prepare_catalog(scene.catalog, ids=ids), sigma=1e-4
    )
    assert raw.matches == prepared.matches
    assert raw.matches == {int(o): f"P{scene.truth[o]}" for o in raw.observations}


def test_result_is_frozen():
    scene = simulate(10, n_catalog=100)
    result = identify_and_locate(scene.bearings, scene.catalog, sigma=1e-4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.position = 0.0
    with pytest.raises(TypeError):
        result.ambiguous[0] = (1, 2)
    with pytest.raises(ValueError, match="read-only"):
        result.residuals[0] = 0.0


def test_invariant_windows_follow_the_bearing_noise():
    catalog = prepare_catalog([[1.0, 0.0, 0.0]], point_sigma=0.0)
    theta, h = invariant_windows([[1.0, 0.0, 1.0], [0.0, 0.0, 1.0]], catalog, 1e-3, n_sigma=3.0)
    assert h[0] == pytest.approx(3.0 * 1e-3 * np.sqrt(2.0), rel=1e-12)
    assert np.isnan(theta[1]) and np.isnan(h[1])
    rough = prepare_catalog([[2.0, 0.0, 0.0]], point_sigma=0.02)  # 0.01 rad invariant error
    _, h2 = invariant_windows([[1.0, 0.0, 0.0]], rough, 1e-3, n_sigma=1.0)
    assert h2[0] == pytest.approx(np.hypot(1e-3, 0.01), rel=1e-12)


# --- errors ------------------------------------------------------------------------

good = functools.partial(identify_and_locate, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], ANCHORS)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"sigma": 0.0}, r"sigma must be finite and positive, got 0.0 at bearing 0"),
        ({"sigma": [1e-4, np.nan]}, r"sigma must be finite and positive, got nan at bearing 1"),
        ({"sigma": [1e-4] * 3}, r"one value per bearing \(2\), got shape \(3,\)"),
        ({"prior": 5.0}, r"prior must be a pair \(position, sigma\), got 5.0"),
        ({"prior": (1.0, 0.0)}, r"finite positive sigma, got \(1.0, 0.0\)"),
        ({"n_sigma": -1.0}, r"n_sigma must be finite and positive, got -1.0"),
        ({"min_matches": 0}, r"min_matches must be a positive integer, got 0"),
        ({"min_matches": True}, r"min_matches must be a positive integer, got True"),
    ],
)
def test_bad_arguments_are_refused(kwargs, message):
    with pytest.raises(ViewinvError, match=message):
        good(**kwargs)


def test_bad_bearings_are_refused():
    with pytest.raises(ViewinvError, match=r"bearings\[1\] must be non-zero, got \[0, 0, 0\]"):
        identify_and_locate([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]], ANCHORS)
    with pytest.raises(ViewinvError, match=r"bearings must have shape \(M, 3\), got shape \(3,\)"):
        identify_and_locate([1.0, 0.0, 0.0], ANCHORS)


def test_catalog_and_line_must_agree():
    catalog = prepare_catalog(ANCHORS)
    with pytest.raises(
        ViewinvError, match=r"line must be the catalog's line Line\(origin=\[0, 0, 0\]"
    ):
        identify_and_locate([[1.0, 0.0, 0.0]], catalog, Line([1, 0, 0], [0, 0, 1]))
    with pytest.raises(ViewinvError, match="catalog_ids are taken from the Catalog"):
        identify_and_locate([[1.0, 0.0, 0.0]], catalog, catalog_ids=[1, 2, 3, 4])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"ids": [1, 2, 3]}, r"one entry per point \(4\), got shape \(3,\)"),
        ({"ids": ["a", "b", "a", "c"]}, r"catalog ids must be unique, got 'a' at rows 0 and 2"),
        ({"point_sigma": -1.0}, r"point_sigma must be finite and non-negative, got -1.0 at row 0"),
        ({"point_sigma": [0.1, 0.2]}, r"one value per point \(4\), got shape \(2,\)"),
        (
            {"index": "tree"},
            r"index must be one of \['brute-force', 'k-vector', 'sorted'\], got 'tree'",
        ),
    ],
)
def test_bad_catalogs_are_refused(kwargs, message):
    with pytest.raises(ViewinvError, match=message):
        prepare_catalog(ANCHORS, **kwargs)


def test_catalog_points_must_be_a_table():
    with pytest.raises(
        ViewinvError, match=r"catalog points must have shape \(N, 3\), got shape \(3,\)"
    ):
        prepare_catalog([1.0, 2.0, 3.0])


# --- the whole pipeline never fails on a finite input (issue 10) --------------------------

log_uniform = functools.partial(st.floats, allow_nan=False, allow_infinity=False)


@st.composite
def frames(draw):
    """A frame of the fuzz space: catalog, bearings and arguments, all finite and well shaped."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.integers(1, 5000))
    line = draw(lines)
    rho = rng.uniform(0.0, 500.0, n) * draw(st.sampled_from([1.0, 1e-3]))
    phi = rng.uniform(0.0, 2 * np.pi, n)
    z = rng.uniform(-1000.0, 1000.0, n)
    local = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)
    on = rng.choice(n, draw(st.integers(0, min(n, 3))), replace=False)
    local[on, :2] = draw(st.sampled_from([0.0, 1e-9])) * rng.standard_normal((on.size, 2))
    if draw(st.booleans()):  # repeated positions
        local[rng.choice(n, draw(st.integers(1, n)))] = local[0]
    points = line.from_line_frame(local)
    position = draw(log_uniform(-1000.0, 1000.0))
    m = draw(st.integers(0, 50))
    n_true = draw(st.integers(0, min(n, m)))
    noise = 10.0 ** draw(log_uniform(-7.0, 0.0))
    true = points[rng.choice(n, n_true, replace=False)] - line.point_at(position)
    true = true[np.linalg.norm(true, axis=1) > 0]
    real = perturb_bearings(true, noise, rng) if len(true) else np.zeros((0, 3))
    bearings = np.concatenate([real, random_unit_vectors(m - len(true), rng)])
    copies = rng.choice(len(bearings), draw(st.integers(0, 3))) if len(bearings) else []
    bearings = np.concatenate(
        [bearings, bearings[copies], -bearings[copies]]
    )  # repeated, antipodal
    if draw(st.booleans()):
        bearings = np.concatenate([bearings, [line.direction]])  # along the line
    per_bearing = draw(st.booleans())
    sigma = noise * 10.0 ** rng.uniform(-1, 1, len(bearings)) if per_bearing else noise
    kwargs = {
        "sigma": sigma,
        "min_matches": draw(st.integers(1, 5)),
        "signed": draw(st.booleans()),
        "line": line,
    }
    if draw(st.booleans()):
        kwargs["prior"] = (
            position + draw(log_uniform(-10.0, 10.0)),
            10.0 ** draw(log_uniform(-3, 3)),
        )
    return bearings[rng.permutation(len(bearings))], points, kwargs


@settings(max_examples=60, deadline=None)
@given(frame=frames())
@example(  # the crash of issue 10: sigma 0.3 on a 6-point catalog emptied the re-check
    frame=(
        np.array(ANCHORS[:3]) - [0.0, 0.0, 3.0],
        np.array([[0.0, 0.0, 7.0], [1.0, 1.0, 1.0], *ANCHORS]),
        {"sigma": 0.3, "min_matches": 2, "signed": True, "line": Z_AXIS},
    )
)
def test_identify_and_locate_returns_a_result_for_every_finite_frame(frame):
    bearings, points, kwargs = frame
    result = identify_and_locate(bearings, points, **kwargs)
    assert result.located == (result.reason == "")
    if result.located:
        assert result.false_match_probability <= 1e-3
        assert len(result.observations) >= kwargs["min_matches"]
        assert np.isfinite(result.sigma) and np.allclose(
            result.point, kwargs["line"].point_at(result.position)
        )
    else:
        assert np.isnan(result.position) and result.matches == {}


# --- false-match probability --------------------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(q=st.lists(st.floats(0.0, 1.0), max_size=8), k=st.integers(-1, 9))
def test_poisson_binomial_tail_equals_enumeration(q, k):
    import itertools

    expected = sum(
        np.prod([p if hit else 1.0 - p for p, hit in zip(q, hits, strict=True)])
        for hits in itertools.product([False, True], repeat=len(q))
        if sum(hits) >= k
    )
    got = identify_module._poisson_binomial_tail(np.array(q), k)
    assert got == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_many_true_detections_make_a_confident_fix():
    scene = simulate(12, n_catalog=2000, n_seen=12, n_spurious=3, sigma=1e-4)
    result = identify_and_locate(scene.bearings, scene.catalog, sigma=1e-4)
    assert_recovers_truth(result, scene)
    assert 0.0 <= result.false_match_probability < 1e-9 and result.reason == ""


def test_a_chance_fix_among_spurious_detections_is_refused():
    """Only spurious bearings in a dense catalog at coarse noise: some set of them agrees by
    chance, and its residuals (the goodness of fit of issue 18) say that it is no fix."""
    scene = simulate(13, n_catalog=5000, n_seen=0, n_spurious=40, sigma=3e-3)
    refused = identify_and_locate(scene.bearings, scene.catalog, sigma=3e-3)
    assert refused.hypotheses  # a consistent set exists ...
    assert not refused.located and "fails the goodness-of-fit test" in refused.reason
    assert refused.hypotheses[0].observations.size >= 2 and refused.fit.p_value < 1e-6


def test_a_single_bearing_says_why_it_is_not_a_fix():
    scene = simulate(14, n_catalog=300, n_seen=1, n_spurious=0, sigma=1e-5)
    result = identify_and_locate(scene.bearings, scene.catalog, sigma=1e-5)
    assert not result.located and np.isnan(result.false_match_probability)
    assert result.reason.startswith("1 observation, fewer than min_matches = 2: one bearing")


@pytest.mark.parametrize("value", [0.0, 1.5, np.nan])
def test_max_false_match_must_be_a_probability(value):
    with pytest.raises(
        ViewinvError, match=r"max_false_match must be a probability in \(0, 1\], got"
    ):
        good(max_false_match=value)


def _lookalikes_and_count(rng, n_catalog=5000, n_seen=20, sigma=2e-3):
    """Step 8's expected lookalikes of one frame, and the catalog points actually in the gates.

    The bearings see random points of a cylinder catalog from a random position; both figures
    leave each bearing's own point out, as step 8 does for a match.
    """
    rho, z = rng.uniform(1.0, 500.0, n_catalog), rng.uniform(-1000.0, 1000.0, n_catalog)
    phi = rng.uniform(0.0, 2.0 * np.pi, n_catalog)
    points = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)
    catalog = prepare_catalog(points, Z_AXIS)
    t = float(rng.uniform(-1000.0, 1000.0))
    seen = rng.choice(n_catalog, n_seen, replace=False)
    ell = points[seen] - Z_AXIS.point_at(t)
    ell /= np.linalg.norm(ell, axis=1, keepdims=True)
    sig = np.full(n_seen, sigma)
    windows = identify_module._windows(ell, sig, catalog, identify_module.GATE_SIGMAS)
    queried = np.flatnonzero(windows.queried)
    own = np.full(n_seen, -1, dtype=np.intp)
    own[queried] = seen[queried]
    mu = identify_module._lookalikes_near(
        ell, sig, catalog, windows, queried, own, t, 0.0, identify_module.GATE_SIGMAS
    )
    to_points = points - Z_AXIS.point_at(t)
    to_points /= np.linalg.norm(to_points, axis=1, keepdims=True)
    angle = np.arccos(np.clip(ell[queried] @ to_points.T, -1.0, 1.0))
    inside = angle <= identify_module.GATE_SIGMAS * sigma
    inside[np.arange(queried.size), seen[queried]] = False
    return float(mu.sum()), int(inside.sum())


def test_expected_lookalikes_match_the_catalog_in_the_re_check_gates():
    """Step 8's lookalike count is that of the catalog points in the re-check's gates.

    At a coarse noise (2e-3 rad) bearings towards far points near the line have gates that the
    first-order single-point position (Eq. 35) maps to a stretch of the line far too long: counted
    that way, the expected lookalikes were twice the catalog's here (7 times on the honest frames
    of benchmarks/bench_false_match.py), which refused honest fixes.  Counted on the entry's angle
    from the position itself, the two agree.
    """
    rng = np.random.default_rng(18)
    expected = counted = 0.0
    for _ in range(150):
        mu, inside = _lookalikes_and_count(rng)
        expected, counted = expected + mu, counted + inside
    assert counted > 300  # enough for a 15% test: the Poisson spread is about 5%
    assert counted / expected == pytest.approx(1.0, rel=0.15)


def test_a_point_off_the_gate_of_a_bearing_near_the_line_is_no_lookalike():
    """A bearing 0.01 rad from the line at 1e-3 rad noise: a point 1.9 gates off in angle lies
    within the first-order gate of Eq. (35)'s single-point position, but is no lookalike."""
    beta, sigma = 0.01, 1e-3
    bearing = np.array([[np.sin(beta), 0.0, np.cos(beta)]])
    sig = np.array([sigma])

    def lookalikes(z):
        catalog = prepare_catalog([[100.0, 0.0, z]], Z_AXIS)
        windows = identify_module._windows(bearing, sig, catalog, 5.0)
        own = np.full(1, -1, dtype=np.intp)
        return identify_module._lookalikes_near(
            bearing, sig, catalog, windows, np.array([0]), own, 0.0, 0.0, 5.0
        )[0]

    in_gate, off_gate = 100.0 / np.tan(beta), 5100.0  # angles 0.01 and 0.0196 rad from t = 0
    assert abs(np.arctan2(100.0, off_gate) - beta) > 1.9 * 5.0 * sigma
    assert abs(off_gate - 100.0 / np.tan(beta)) < 5.0 * sigma * 100.0 / np.sin(beta) ** 2
    assert lookalikes(in_gate) == pytest.approx(16.0 / 2.0 * lookalikes(off_gate))


def test_an_honest_frame_with_bearings_near_the_line_is_located():
    """Six true bearings at 8e-4 rad noise in a 3000-point cylinder catalog, four of them 0.035 to
    0.087 rad from the line: counted to first order, their lookalikes made the false-match
    probability 0.055 and the fix was refused; counted exactly, it is 3.9e-4 and the fix is
    claimed, every id right."""
    rng = np.random.default_rng(180)
    n = 3000
    rho, z = rng.uniform(1.0, 500.0, n), rng.uniform(-1000.0, 1000.0, n)
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    points = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)
    seen = rng.choice(n, 6, replace=False)
    bearings = perturb_bearings(points[seen], 8e-4, rng)  # the observer at the origin
    result = identify_and_locate(bearings, points, sigma=8e-4)
    assert result.located and result.false_match_probability < 1e-3
    assert result.matches == dict(enumerate(seen.tolist()))
    assert abs(result.position) < POSITION_SIGMAS * result.sigma
