# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # An aircraft on a runway
#
# Sec. VI.B and Fig. 5: during the take-off or landing roll an aircraft
# keeps to the centreline, a known line, and would like to know how much
# runway is left. The obvious landmarks are the edge lights, but they are
# useless here: a row of lights lies on a line parallel to the centreline,
# so each row and the line of motion span *one* plane, and every light in a
# row has the same clocking angle. A few beacons off those planes fix it.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np

from viewinv.applications.scenes import runway_scene
from viewinv.applications.scoring import score_identification
from viewinv.commands._terminal import DelayedProgress  # progress on a terminal only
from viewinv.numeric import catalog2invariant, dlt_position, position_crb
from viewinv.numeric.identify import identify_and_locate, invariant_windows, prepare_catalog

FAST = os.environ.get("VIEWINV_FAST") == "1"
N_FRAMES = 12 if FAST else 120
SPACING = 60.0  # m between edge lights
LENGTH = 3000.0  # m of runway

# %% [markdown]
# ## One clocking angle per row of lights

# %%
scene = runway_scene(seed=0)
theta = catalog2invariant(scene.catalog, scene.line)
kinds = np.array(scene.kinds)
lights = kinds == "edge light"
distinct_lights = np.unique(theta[lights].round(9))
print(
    f"{lights.sum()} edge lights, {len(distinct_lights)} distinct clocking angles: "
    f"{np.degrees(distinct_lights).round(3)} deg"
)
print(
    f"{(~lights).sum()} beacons, clocking angles {np.degrees(np.sort(theta[~lights])).round(1)} deg"
)

fig = plt.figure(figsize=(10, 3.8))
ax = fig.add_subplot(1, 2, 1)
ax.scatter(*scene.catalog[lights, :2].T, s=5, c="0.5", label="edge lights")
ax.scatter(*scene.catalog[~lights, :2].T, s=60, marker="*", c="C0", label="beacons")
ax.set_xlabel("along the runway [m]")
ax.set_ylabel("across [m]")
ax.set_title("Runway layout")
ax.legend(fontsize=8)
ax = fig.add_subplot(1, 2, 2)
edges = np.arange(0.0, 360.5, 0.5)
ax.hist(np.degrees(theta[lights]), bins=edges, color="0.5", label="edge lights")
ax.hist(np.degrees(theta[~lights]), bins=edges, color="C0", label="beacons")
ax.set_yscale("log")
ax.set_xlim(0, 360)
ax.set_xlabel("clocking angle [deg] (0.5-degree bins)")
ax.set_ylabel("catalog points")
ax.set_title(f"{lights.sum() // 2} lights share each grey angle")
ax.legend(fontsize=8)
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Edge lights alone: every light matches the whole row
#
# The range query of each observed light returns every light of its row.
# The paper's way out of ambiguous matches (Sec. VI.C) is to compute a
# position for each hypothesis with Eq. (35) and look for agreement; here,
# for every (bearing, candidate light) pair, the position along the runway
# that a single bearing implies:

# %%
only = runway_scene(seed=0, n_beacons=0)
only_cat = prepare_catalog(only.catalog, only.line)


def single_point_positions(sc, cat):
    """Eq. (35) with one bearing, for every candidate pair of the range queries."""
    th, h = invariant_windows(sc.bearings, cat, sc.sigma)
    found = cat.index.query_batch(th - h, th + h)
    obs = np.repeat(np.arange(len(sc.bearings)), found.counts)
    rows = cat.indexed[found.indices]
    s = dlt_position(sc.bearings[obs][:, None, :], cat.points[rows][:, None, :], sc.line)
    return obs, rows, np.atleast_1d(s), found.counts


obs, rows, s_pairs, counts = single_point_positions(only, only_cat)
print(f"candidates per observed light: median {np.median(counts[only.truth >= 0]):.0f}")

fig, ax = plt.subplots(figsize=(8, 3))
bins = np.arange(-1500, 4500, 5.0)
ax.hist(s_pairs, bins=bins, color="0.5")
ax.axvline(only.position, color="k", lw=1, label=f"truth {only.position:.1f} m")
ax.set_xlabel("position along the runway implied by one (bearing, light) pair [m]")
ax.set_ylabel("pairs")
ax.set_title(f"Lights alone: equally good hypotheses every {SPACING:g} m")
ax.legend()
fig.tight_layout()
plt.show()

# %% [markdown]
# The hypotheses pile up in a comb with one tooth per light spacing, all
# about as tall: moving the aircraft by one spacing maps every light onto
# its neighbour along exactly the same bearing. Identification would have to
# pick one tooth, and nothing in the data says which: it used to pick one, a
# confident, self-consistent and wrong fix. Now it looks for the best
# *alternative* set of matches as well, and claims a fix only when it is
# far more likely than that alternative.

# %%
res_only = identify_and_locate(only.bearings, only_cat, sigma=only.sigma)
teeth = [(h.position - only.position) / SPACING for h in res_only.hypotheses]
print(
    f"lights only: {res_only.verdict}; the fix and its best alternative are "
    f"{teeth[0]:+.2f} and {teeth[1]:+.2f} spacings from the truth, "
    f"likelihood ratio {res_only.likelihood_ratio:.3g}"
)

# %% [markdown]
# Two teeth of the comb, each as good as the other (and as the true one):
# the frame is *ambiguous*, not located. Now the same frame with the eight
# beacons, each on its own plane:

# %%
cat = prepare_catalog(scene.catalog, scene.line, ids=list(scene.labels))
res = identify_and_locate(scene.bearings, cat, sigma=scene.sigma)
score = score_identification(scene, res)
seen = scene.truth[scene.truth >= 0]
crb = position_crb(scene.catalog[seen], scene.position, scene.sigma, scene.line)
obs_b, rows_b, s_b, _ = single_point_positions(scene, cat)
beacon_pairs = ~lights[rows_b]
print(
    f"with beacons: estimate {res.position:.3f} ± {res.sigma:.3f} m (bound {crb:.3f} m), "
    f"truth {scene.position:.3f} m; runway remaining {LENGTH - res.position:.2f} m"
)
print(
    f"matched {score.matched} ({score.correct} correct), ambiguous {score.ambiguous}, "
    f"unmatched {score.unmatched} ({score.spurious_rejected} of {score.spurious} spurious)"
)

fig, ax = plt.subplots(figsize=(8, 3))
ax.hist(s_b[~beacon_pairs], bins=bins, color="0.75", label="edge-light pairs")
top = ax.get_ylim()[1]
ax.plot(
    s_b[beacon_pairs],
    np.full(beacon_pairs.sum(), 0.9 * top),
    "v",
    color="C0",
    ms=9,
    label="beacon pairs (one per beacon)",
)
ax.axvline(scene.position, color="k", lw=1, label="truth")
ax.set_xlim(scene.position - 700, scene.position + 700)
ax.set_xlabel("position implied by one (bearing, catalog point) pair [m]")
ax.set_ylabel("pairs")
ax.set_title("Beacons: only one tooth of the comb agrees with them")
ax.legend(fontsize=8)
fig.tight_layout()
plt.show()

# %% [markdown]
# Each beacon's range query returns the beacon alone, so its single-point
# position is one spike, and they all land on the true tooth. Once the fix
# is known, the predicted direction of each candidate light tells the near
# lights apart as well; only the far ones, whose neighbours are closer in
# angle than the noise, stay ambiguous (and are not used).
#
# ## Along the roll
#
# Frames at random points of the first 2000 m, with and without beacons:

# %%
err_beacons, z_beacons, err_lights, verdicts, alternatives = [], [], [], [], []
progress = DelayedProgress("04_runway")
for k in range(N_FRAMES):
    progress(f"frame {k + 1}/{N_FRAMES}")
    sc = runway_scene(seed=100 + k)
    r = identify_and_locate(sc.bearings, cat, sigma=sc.sigma)
    err_beacons.append(r.position - sc.position)
    z_beacons.append((r.position - sc.position) / r.sigma)
    lo = runway_scene(seed=100 + k, n_beacons=0)
    r = identify_and_locate(lo.bearings, only_cat, sigma=lo.sigma)
    err_lights.append(r.position - lo.position)  # NaN when not located
    verdicts.append(r.verdict)
    alternatives += [h.position - lo.position for h in r.hypotheses]
progress.close()
err_lights = np.array(err_lights)
alias = np.array(alternatives) / SPACING

fig, ax = plt.subplots(figsize=(6, 3.4))
ax.plot(np.arange(N_FRAMES), err_beacons, "C2s", ms=5, label="with beacons: the fix")
ax.plot(np.arange(N_FRAMES), err_lights, "C3o", ms=5, label="lights only: a fix claimed")
ax.set_xlabel("frame")
ax.set_ylabel("position error [m]")
ax.set_title("Lights alone: ambiguous, never a wrong tooth")
ax.legend()
fig.tight_layout()
plt.show()

# %%
print(
    f"with beacons: max |error| {np.max(np.abs(err_beacons)):.3f} m, "
    f"max |error|/sigma {np.max(np.abs(z_beacons)):.2f}"
)
print(
    f"lights only: {verdicts.count('ambiguous')} of {N_FRAMES} frames ambiguous, "
    f"{verdicts.count('located')} located; the competing hypotheses in spacings from the "
    f"truth (first 12) {np.round(alias[:12]).astype(int).tolist()}"
)
assert len(distinct_lights) == 2
assert score.wrong == 0 and abs(res.position - scene.position) < 5 * res.sigma
assert np.max(np.abs(z_beacons)) < 5
assert np.all(np.abs(alias - np.round(alias)) * SPACING < 1.0)  # lights only: teeth of the comb
assert np.any(np.abs(alias) > 0.5)  # and not always the right one ...
claimed = np.isfinite(err_lights)
assert np.all(np.abs(err_lights[claimed]) < 1.0)  # ... but a fix claimed is never a wrong tooth
assert verdicts.count("ambiguous") >= N_FRAMES // 2
