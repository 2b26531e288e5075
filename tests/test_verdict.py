"""Issue 18: a fix is claimed only when the data fit it and nothing else fits nearly as well."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from test_identify import simulate

from viewinv.applications.demos import run_train
from viewinv.applications.scenes import perturb_bearings, runway_scene, train_scene
from viewinv.cli import main
from viewinv.errors import ViewinvError
from viewinv.numeric import (
    DEFAULT_FIT_SIGNIFICANCE,
    FitTest,
    Line,
    chi_square_survival,
    fit_test,
    identify_and_locate,
    position_crb,
    prepare_catalog,
)
from viewinv.numeric import identify as identify_module
from viewinv.numeric.verdict import alias_probability, hypothesis_log_likelihood

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "train"
LIGHT_SPACING = 60.0  # m, runway_scene's default


def run_cli(capsys, *argv):
    try:
        code = main(["locate", *argv])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


# --------------------------------------------------------------------------- the statistics


@pytest.mark.parametrize("dof", [1, 2, 3, 4, 7, 20, 61])
def test_chi_square_survival_matches_a_monte_carlo_of_its_definition(dof):
    rng = np.random.default_rng(dof)
    samples = np.sum(rng.standard_normal((200_000, dof)) ** 2, axis=1)
    for x in np.quantile(samples, [0.5, 0.9, 0.99]):
        measured = float(np.mean(samples >= x))
        assert chi_square_survival(float(x), dof) == pytest.approx(measured, abs=3e-3)


def test_chi_square_survival_of_even_dof_is_a_finite_poisson_sum():
    x = 7.3
    assert chi_square_survival(x, 4) == pytest.approx(math.exp(-x / 2) * (1 + x / 2), rel=1e-14)
    assert chi_square_survival(0.0, 5) == 1.0 and chi_square_survival(1e4, 3) == 0.0


def test_fit_test_counts_two_components_a_bearing_less_the_position():
    residuals = np.array([[3e-4, 0.0], [0.0, 4e-4], [0.0, 0.0]])
    test = fit_test(residuals, np.full(3, 1e-4), 0.01)
    assert (test.chi_square, test.dof) == (pytest.approx(25.0), 5)
    assert test.p_value == pytest.approx(chi_square_survival(25.0, 5)) and not test.passed
    assert isinstance(test, FitTest) and "chi-square 25 on 5 dof" in str(test)


def test_likelihood_prefers_explained_bearings_and_the_alias_probability_follows():
    obs = np.array([0, 1])
    explained = hypothesis_log_likelihood(obs, np.array([0.0, 0.0]), np.full(2, 1e-4), 2, True)
    one_off = hypothesis_log_likelihood(obs, np.array([0.0, 1.0]), np.full(2, 1e-4), 2, True)
    assert explained - one_off == pytest.approx(math.log(4 * math.pi / (2 * math.pi * 1e-8)))
    assert alias_probability(1.0) == 0.5 and alias_probability(math.inf) == 0.0


# --------------------------------------------------------------------------- the two cases


def test_the_train_with_the_line_forgotten_is_not_located(capsys):
    """Issue 18, case 1: the default z axis for the train's files gave 5 wrong ids at P 2.6e-13."""
    args = ["--catalog", str(EXAMPLES / "catalog.csv")]
    args += ["--observations", str(EXAMPLES / "observations.csv"), "--sigma", "2e-4"]
    code, out, err = run_cli(capsys, *args)
    assert code == 1 and out.startswith("no position: the fix from 5 observations fails the ")
    assert "goodness-of-fit test: chi-square" in err and "a wrong line" in err
    assert "fit: chi-square" in out and "(failed at 0.0001)" in out
    code, out, _ = run_cli(capsys, *args, "--line-origin", "0,0,1.5", "--line-direction", "1,0,0")
    assert code == 0 and out.startswith("position 250.022 +/- 0.117 catalog units along the line")


def _write_runway(tmp_path, scene, digits):
    """The runway scene as CSV files, at full precision (``None``) or rounded to ``digits``."""
    shown = repr if digits is None else (lambda v: f"{v:.{digits}f}")
    cat = tmp_path / f"runway-{digits}.csv"
    rows = zip(scene.labels, scene.catalog.tolist(), strict=True)
    cat.write_text("id,x,y,z\n" + "".join(f"{i},{','.join(map(shown, p))}\n" for i, p in rows))
    obs = tmp_path / f"runway-obs-{digits}.csv"
    obs.write_text(
        "bx,by,bz\n" + "".join(f"{','.join(map(shown, b))}\n" for b in scene.bearings.tolist())
    )
    return str(cat), str(obs)


@pytest.mark.parametrize("digits", [None, 6])
def test_runway_edge_lights_alone_never_land_on_a_wrong_tooth_whatever_the_rounding(
    tmp_path, capsys, digits
):
    """Issue 18, case 2: a micrometre of rounding decided between the right and a wrong tooth."""
    scene = runway_scene(seed=0, n_beacons=0)
    cat, obs = _write_runway(tmp_path, scene, digits)
    args = ["--catalog", cat, "--observations", obs, "--sigma", repr(scene.sigma), "--json"]
    args += ["--line-origin", "0,0,4", "--line-direction", "1,0,0", "--unit", "m"]
    code, out, err = run_cli(capsys, *args)
    document = json.loads(out)
    assert code == 1 and document["verdict"] == "ambiguous" and document["position"] is None
    positions = [h["position"] for h in document["hypotheses"]]
    shifts = np.diff(positions) / LIGHT_SPACING
    assert abs(shifts[0]) >= 0.99 and abs(shifts[0] - round(shifts[0])) < 1.0 / LIGHT_SPACING
    assert document["likelihood_ratio"] < 1e3 and document["unit"] == "m"
    assert "ambiguous: the fix at" in err and "--min-likelihood-ratio = 1000" in err


@pytest.mark.parametrize("seed", range(6))
def test_runway_edge_lights_are_located_right_or_not_at_all(seed):
    scene = runway_scene(seed=seed, n_beacons=0)
    catalog = prepare_catalog(scene.catalog, scene.line)
    result = identify_and_locate(scene.bearings, catalog, sigma=scene.sigma)
    if result.located:
        assert abs(result.position - scene.position) <= 6 * result.sigma
    else:
        assert result.verdict == "ambiguous"


# --------------------------------------------------------------------------- traps


def _train_frame(seed, *, noise_factor=1.0, bias=0.0):
    scene = train_scene(seed=seed, n_spurious=0)
    truth = scene.truth
    true = scene.catalog[truth] - scene.observer
    rng = np.random.default_rng(seed)
    bearings = perturb_bearings(true, noise_factor * scene.sigma, rng)
    if bias:
        axis = np.array([0.0, 0.0, 1.0])
        k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0]])
        rotation = np.eye(3) + np.sin(bias) * k + (1 - np.cos(bias)) * (k @ k)
        bearings = bearings @ rotation.T
    return scene, bearings


@pytest.mark.parametrize("trap", [{"noise_factor": 3.0}, {"bias": 20 * 2e-4}])
def test_an_understated_sigma_or_an_attitude_bias_is_not_claimed(trap):
    refused = 0
    for seed in range(8):
        scene, bearings = _train_frame(seed, **trap)
        result = identify_and_locate(bearings, scene.catalog, scene.line, scene.sigma)
        if result.located:  # claimed only when it is right
            assert abs(result.position - scene.position) <= 6 * result.sigma
        else:
            refused += 1
            by_fit = result.fit is not None and not result.fit.passed
            assert not by_fit or "a sigma too small, an attitude bias" in result.reason
    assert refused >= 6


def test_moved_catalog_points_give_a_right_fix_or_a_reason_naming_the_causes():
    refused = 0
    for seed in range(4):
        for sigmas in (3.0, 4.0, 6.0):  # three points seen moved up by this many sigma
            scene, bearings = _train_frame(seed)
            catalog = np.array(scene.catalog)
            seen = scene.truth[:3]
            distance = np.linalg.norm(catalog[seen] - scene.observer, axis=1)
            catalog[seen, 2] += sigmas * scene.sigma * distance
            result = identify_and_locate(bearings, catalog, scene.line, scene.sigma)
            if result.located:
                assert abs(result.position - scene.position) <= 6 * result.sigma
            else:
                refused += 1
                assert "catalog points that have moved" in result.reason
    assert refused >= 3


def _with_near_misses(monkeypatch):
    """Record what ``_near_misses`` returns: (near misses, the chance of as many)."""
    seen = []
    original = identify_module._near_misses

    def spy(*args):
        seen.append(original(*args))
        return seen[-1]

    monkeypatch.setattr(identify_module, "_near_misses", spy)
    return seen


def test_near_misses_that_chance_explains_leave_the_fit_at_its_level(monkeypatch):
    """An honest frame: spurious detections among 3,000 points nearly agree by chance."""
    seen = _with_near_misses(monkeypatch)
    scene = simulate(24, n_catalog=3000, n_seen=8, n_spurious=6, sigma=3e-4)
    result = identify_and_locate(scene.bearings, scene.catalog, sigma=scene.sigma)
    near, chance = seen[-1]
    assert near >= 1 and chance >= identify_module.NEAR_MISS_CHANCE  # lookalikes explain them
    assert result.located and abs(result.position - scene.position) <= 6 * result.sigma
    assert result.fit.significance == DEFAULT_FIT_SIGNIFICANCE  # not raised by chance near misses


def test_a_few_match_fix_beside_near_misses_chance_cannot_explain_is_refused(monkeypatch):
    """A line offset 20 sigma: two matches fit (p = 0.64), two true detections just outside."""
    seen = _with_near_misses(monkeypatch)
    scene = simulate(19, n_catalog=500, n_seen=8, n_spurious=0, sigma=1e-4)
    given = Line([0.0, 20 * 1e-4 * 200, 0.0], [0.0, 0.0, 1.0])
    result = identify_and_locate(scene.bearings, scene.catalog, line=given, sigma=scene.sigma)
    near, chance = seen[-1]
    assert near >= 2 and chance < identify_module.NEAR_MISS_CHANCE
    fix = result.hypotheses[0]
    assert fix.observations.size <= identify_module.FEW_MATCHES and result.fit.passed
    assert not result.located and "fails the combined test" in result.reason
    assert "a wrong line (origin or direction)" in result.reason
    wrong_ids = np.asarray(scene.truth)[fix.observations] != fix.catalog_index
    assert wrong_ids.any() or abs(fix.position - scene.position) > 6 * fix.sigma  # a wrong fix


def test_fisher_combination_is_the_chi_square_tail_on_four_dof():
    combine = identify_module._fisher_combination
    for p1, p2 in [(0.5, 0.5), (0.03, 1.0), (1e-3, 0.2)]:
        x = p1 * p2
        assert combine(p1, p2) == pytest.approx(x * (1.0 - math.log(x)), rel=1e-12)
    assert combine(0.0, 0.5) == 0.0 and combine(1.0, 1.0) == 1.0


def test_fit_significance_and_min_likelihood_ratio_are_checked():
    scene, bearings = _train_frame(0)
    with pytest.raises(ViewinvError, match=r"fit_significance must be a probability in \(0, 1\]"):
        identify_and_locate(bearings, scene.catalog, scene.line, fit_significance=0.0)
    with pytest.raises(ViewinvError, match="min_likelihood_ratio must be a finite number >= 1"):
        identify_and_locate(bearings, scene.catalog, scene.line, min_likelihood_ratio=0.5)
    result = identify_and_locate(bearings, scene.catalog, scene.line, scene.sigma)
    assert result.fit.significance == DEFAULT_FIT_SIGNIFICANCE and result.fit.passed


# --------------------------------------------------------------------------- accuracy kept


def test_the_train_still_reaches_the_cramer_rao_bound():
    """Hidden scenes (the demo's scene at random positions): RMSE over the CRB at most 1.05."""
    z = []
    for seed in range(150):
        run = run_train(seed)
        fix = run.fixes[0]
        assert fix.result.located and fix.score.wrong == 0
        z.append(fix.error / fix.crb)
    assert float(np.sqrt(np.mean(np.square(z)))) <= 1.05


def test_crb_is_the_bound_the_train_is_judged_against():
    scene = train_scene(seed=2)
    seen = scene.truth[scene.truth >= 0]
    crb = position_crb(scene.catalog[seen], scene.position, scene.sigma, scene.line)
    assert crb == run_train(2).fixes[0].crb and isinstance(scene.line, Line)


# --------------------------------------------------------------------------- fault exclusion


def _moved_nearest(seed: int, sigmas: float):
    """A train frame whose nearest beacon seen is moved sideways by ``sigmas`` at its distance.

    The nearest point dominates the fix and pulls it towards itself, so that
    its own residual at the fix stays small; its deleted residual does not.
    """
    scene, bearings = _train_frame(seed)
    catalog = np.array(scene.catalog)
    seen = scene.truth[scene.truth >= 0]
    distance = np.linalg.norm(catalog[seen] - scene.observer, axis=1)
    moved = int(seen[np.argmin(distance)])
    catalog[moved, 1] += sigmas * scene.sigma * distance.min()
    return scene, bearings, catalog, moved


def test_one_moved_catalog_point_is_excluded_named_and_the_fix_is_right(capsys, tmp_path):
    scene, bearings, catalog, moved = _moved_nearest(1, 6.0)
    result = identify_and_locate(bearings, catalog, scene.line, scene.sigma)
    assert result.located and abs(result.position - scene.position) <= 6 * result.sigma
    ((observation, row),) = result.excluded.items()
    assert row == moved and scene.truth[observation] == moved
    assert observation not in result.observations and observation not in result.unmatched
    assert not result.outlier.passed and result.outlier.statistic > 4.5 and result.fit.passed
    # kept in (a level too low to see it), the moved point pulls the fix 3.6 sigma off
    kept = identify_and_locate(bearings, catalog, scene.line, scene.sigma, fit_significance=1e-12)
    assert kept.located and not kept.excluded and moved in kept.catalog_index
    assert abs(kept.position - scene.position) > 3 * kept.sigma
    assert abs(result.position - scene.position) < 0.5 * abs(kept.position - scene.position)
    # the command line names it, the JSON carries it
    cat, obs = tmp_path / "cat.csv", tmp_path / "obs.csv"
    cat.write_text(
        "id,x,y,z\n"
        + "".join(f"P{i},{x!r},{y!r},{z!r}\n" for i, (x, y, z) in enumerate(catalog.tolist()))
    )
    obs.write_text("bx,by,bz\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in bearings.tolist()))
    o, d = scene.line.origin, scene.line.direction
    args = ["--catalog", str(cat), "--observations", str(obs), "--sigma", repr(scene.sigma)]
    args += ["--line-origin", ",".join(map(repr, o.tolist()))]
    args += ["--line-direction", ",".join(map(repr, d.tolist()))]
    code, out, _ = run_cli(capsys, *args)
    assert code == 0 and f"excluded: observation {observation} (P{moved}), largest deleted" in out
    code, out, _ = run_cli(capsys, *args, "--json")
    document = json.loads(out)
    assert document["excluded"] == [{"observation": observation, "id": f"P{moved}"}]
    assert document["outlier"]["passed"] is False and document["verdict"] == "located"


def test_an_attitude_bias_is_not_explained_away_by_excluding_one_match():
    """A bias of 4 sigma over 16 bearings: the worst match stands out in stated sigma, not from the others."""
    axis, bias = np.array([1.0, 0.0, 0.0]), 4e-4
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0]])
    rotation = np.eye(3) + np.sin(bias) * k + (1 - np.cos(bias)) * (k @ k)
    tried = 0
    for seed in range(8):
        scene = simulate(seed, n_catalog=500, n_seen=16, n_spurious=0, sigma=1e-4)
        bearings = scene.bearings @ rotation.T
        result = identify_and_locate(bearings, scene.catalog, sigma=scene.sigma)
        assert not result.located and not result.excluded and not result.fit.passed
        assert not result.outlier.passed or "fails the goodness-of-fit test" in result.reason
        tried += "does not stand out from the scatter of the others" in result.reason
    assert tried >= 5


def test_an_understated_sigma_is_not_explained_away_by_excluding_one_match():
    refused = 0
    for seed in range(8):
        scene, bearings = _train_frame(seed, noise_factor=3.0)
        result = identify_and_locate(bearings, scene.catalog, scene.line, scene.sigma)
        assert not result.excluded
        if result.located:
            assert abs(result.position - scene.position) <= 6 * result.sigma
        refused += not result.located and "every residual is large, not one" in result.reason
    assert refused >= 2


def test_the_deleted_residual_tests_every_match_against_the_fix_of_the_others():
    from viewinv.numeric.exclusion import deleted_residuals, outlier_test

    rng = np.random.default_rng(3)
    s_sigma = rng.uniform(0.5, 2.0, 12)
    s = s_sigma * rng.standard_normal(12)
    z = deleted_residuals(s, s_sigma, np.zeros(12))
    for j in range(12):  # the others' weighted mean and its variance, by hand
        w = np.delete(1.0 / s_sigma**2, j)
        mean = np.sum(w * np.delete(s, j)) / w.sum()
        assert z[j] == pytest.approx(abs(s[j] - mean) / math.sqrt(s_sigma[j] ** 2 + 1 / w.sum()))
    assert deleted_residuals(s, s_sigma, np.full(12, 3.0)) == pytest.approx(np.hypot(z, 3.0))
    test = outlier_test(np.array([1.0, np.nan, 4.0]), 0.05)
    assert (test.worst, test.matches) == (2, 3)
    assert test.p_value == pytest.approx(3 * math.exp(-8.0)) and not test.passed
    assert outlier_test(np.zeros(5), 1e-4).p_value == 1.0


def test_the_demo_report_names_an_excluded_match():
    from viewinv.applications import demos

    scene, bearings, catalog, moved = _moved_nearest(1, 6.0)
    result = identify_and_locate(bearings, catalog, scene.line, scene.sigma)
    ((observation, _),) = result.excluded.items()
    run = run_train(0)
    fix = dataclasses.replace(run.fixes[0], result=result)
    report = demos.format_table(dataclasses.replace(run, fixes=(fix,)))
    assert f"excluded observation {observation} (catalog row {moved}): largest deleted" in report
    document = demos.run_to_json(dataclasses.replace(run, fixes=(fix,)))
    assert document["fixes"][0]["excluded"] == [{"observation": observation, "catalog_row": moved}]
    assert demos.run_to_json(run)["fixes"][0]["excluded"] == []
