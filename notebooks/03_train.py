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
# # A train on a straight track
#
# Sec. VI.A and Fig. 4 of the paper: a train on a straight stretch of track
# is an observer on a known line. Beacons on poles beside the track are a
# catalog of 3-D points; a forward camera measures bearings to those ahead.
# Each beacon is recognised by its clocking angle alone, and the identified
# beacons then give the distance travelled along the track (Eq. 35 and its
# maximum-likelihood refinement).
#
# The one design rule is that no two beacons may share a line-of-sight
# plane. Seen along the track, a beacon at lateral offset $d$ and height $h$
# sits on the ray at elevation $\operatorname{atan2}(h - h_c, d)$ from the
# camera axis; `train_beacons` picks the heights so that these elevations are
# evenly spread and neighbouring elevations land on distant poles.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np

from viewinv.applications.scenes import train_beacons, train_scene
from viewinv.applications.scoring import score_identification
from viewinv.commands._terminal import DelayedProgress  # progress on a terminal only
from viewinv.numeric import catalog2invariant, position_crb
from viewinv.numeric.identify import identify_and_locate, prepare_catalog

FAST = os.environ.get("VIEWINV_FAST") == "1"
N_POSITIONS = 6 if FAST else 25
N_TRIALS = 20 if FAST else 200

# %% [markdown]
# ## The beacons and their clocking angles

# %%
line, catalog, labels = train_beacons()
theta = catalog2invariant(catalog, line)
gaps = np.diff(np.sort(np.concatenate([theta, theta[:1] + 2 * np.pi])))
print(
    f"{len(catalog)} beacons on {len(catalog) // 2} poles; "
    f"closest clocking angles {np.degrees(np.sort(gaps)[0]):.2f} deg apart"
)

fig = plt.figure(figsize=(10, 3.8))
ax = fig.add_subplot(1, 2, 1)
along = line.position_of(catalog)
for pole in np.unique(along.round(6)):
    ax.plot([pole, pole], [0, 12.5], color="0.85", lw=2, zorder=0)
colour = dict(c=np.degrees(theta), cmap="twilight", vmin=0.0, vmax=360.0, s=25)
dots = ax.scatter(along, catalog[:, 2], zorder=2, **colour)
fig.colorbar(dots, ax=ax, label="clocking angle θ [deg]", ticks=range(0, 361, 90))
ax.set_xlabel("along the track [m]")
ax.set_ylabel("height above the rails [m]")
ax.set_title("Beacons on poles (colour: clocking angle)")
ax = fig.add_subplot(1, 2, 2, projection="polar")
ax.scatter(theta, np.ones_like(theta), **colour)
ax.set_yticks([])
ax.set_title("Their clocking angles θ (polar, deg): all apart")
fig.tight_layout()
plt.show()

# %% [markdown]
# The angles fill two sectors, one per side of the track (a pole can only
# reach so high and so low), with no two closer than a few degrees.
#
# ## One frame
#
# The train is somewhere on the first 600 m; it sees the beacons 10-200 m
# ahead with 0.2 mrad of bearing noise, plus two spurious detections.

# %%
scene = train_scene(seed=1)
cat = prepare_catalog(scene.catalog, scene.line, ids=list(scene.labels))
result = identify_and_locate(scene.bearings, cat, sigma=scene.sigma)
seen = scene.truth[scene.truth >= 0]
crb = position_crb(scene.catalog[seen], scene.position, scene.sigma, scene.line)

matches = result.matches
print(f"{'bearing':>7}  {'truth':<18}{'identified as':<18}{'residual [mrad]':>15}")
for i, t in enumerate(scene.truth):
    truth = scene.labels[t] if t >= 0 else "(spurious)"
    got = matches.get(i, "unmatched")
    res = result.residuals[i] * 1e3
    print(f"{i:>7}  {truth:<18}{got:<18}{'' if np.isnan(res) else f'{res:.3f}':>15}")
print(
    f"\nposition: truth {scene.position:.3f} m, estimate {result.position:.3f} "
    f"± {result.sigma:.3f} m, Cramér-Rao bound {crb:.3f} m"
)

# %% [markdown]
# ## Error against the Cramér-Rao bound
#
# At each position along the track, many frames with fresh noise (and
# fresh spurious detections): how often is every beacon named right, and how
# does the spread of the position estimate compare with the bound
# `position_crb`, $\big(\sum_i \rho_i^2 / (\sigma^2 D_i^4)\big)^{-1/2}$?

# %%
positions = np.linspace(60.0, 600.0, N_POSITIONS)
rms, all_right, z_scores, located = [], [], [], []
progress = DelayedProgress("03_train")
for k, s in enumerate(positions):
    errors = []
    for trial in range(N_TRIALS):
        progress(f"position {k + 1}/{len(positions)}, frame {trial + 1}/{N_TRIALS}")
        sc = train_scene(position=s, seed=1000 * int(s) + trial)
        res = identify_and_locate(sc.bearings, cat, sigma=sc.sigma)
        score = score_identification(sc, res)
        all_right.append(score.correct == score.real and score.wrong == 0)
        located.append(res.located)
        if (
            res.located
        ):  # a frame not located claims no position (its residuals or ratio refused it)
            errors.append(res.position - s)
    seen = sc.truth[sc.truth >= 0]  # the same beacons are in view in every trial at s
    crb_s = position_crb(sc.catalog[seen], s, sc.sigma, sc.line)
    rms.append(np.sqrt(np.mean(np.square(errors))))
    z_scores.extend(np.asarray(errors) / crb_s)
progress.close()

dense = np.linspace(60.0, 600.0, 600)
dense_bound = []
for s in dense:
    sc = train_scene(position=s, n_spurious=0)
    dense_bound.append(position_crb(sc.catalog[sc.truth], s, sc.sigma, sc.line))

fig, ax = plt.subplots(figsize=(6, 3.6))
ax.semilogy(dense, dense_bound, "k-", lw=1, label="Cramér-Rao bound")
ax.semilogy(positions, rms, "C0o", label=f"r.m.s. error, {N_TRIALS} frames")
ax.set_xlabel("train position along the track [m]")
ax.set_ylabel("position error [m]")
ax.set_title("The fix attains the bound")
ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, frameon=False)  # below the data
fig.tight_layout()
plt.show()

# %% [markdown]
# The bound jumps as beacons enter and leave the field of view: a beacon
# close to the train, seen well off the line, is worth far more than a
# distant one ($\rho/D^2$). The estimator sits on the bound everywhere.

# %%
z_rms = float(np.sqrt(np.mean(np.square(z_scores))))
print(
    f"frames with every beacon right: {np.mean(all_right):.3f}; "
    f"located: {np.mean(located):.3f}; r.m.s. of error / bound over the located: {z_rms:.3f}"
)
assert np.mean(all_right) >= 0.99
assert np.mean(located) >= 0.99
assert 0.8 < z_rms < 1.2
assert abs(result.position - scene.position) < 5 * result.sigma
