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
# # Ambiguity against catalog size and noise
#
# Each point has one invariant, a clocking angle on a circle of $2\pi$
# (Sec. IV.C). Identification is a range query: every catalog angle within a
# tolerance of the measured one is a candidate. If the tolerance is wide
# compared with the spacing of catalog angles, several come back (the idea
# of Fig. 3) and the point cannot be named from its invariant alone.
#
# For catalog angles spread uniformly, the chance that a query of half-width
# $w = k\sigma_\theta$ returns exactly the right point is
#
# $$ P = \underbrace{\operatorname{erf}\!\left(k/\sqrt 2\right)}_{\text{truth inside}}
#        \cdot \underbrace{\left(1 - \frac{2w}{2\pi}\right)^{N-1}}_{\text{no other inside}}
#        \approx \operatorname{erf}\!\left(k/\sqrt 2\right) e^{-N w / \pi}, $$
#
# with $\sigma_\theta = \sigma/\sin\beta$ from the bearing noise $\sigma$
# (`invariant_sigma`). Below, a Monte Carlo run through viewinv's own
# invariant functions and circular index is set against this prediction.

# %%
import math
import os

import matplotlib.pyplot as plt
import numpy as np

from viewinv.applications.scenes import perturb_bearings
from viewinv.commands._terminal import DelayedProgress  # progress on a terminal only
from viewinv.numeric import Z_AXIS, bearing2invariant, catalog2invariant, invariant_sigma
from viewinv.numeric.index import CircularIndex

FAST = os.environ.get("VIEWINV_FAST") == "1"
SIZES = np.unique(np.logspace(1, 4 if FAST else 5, 7 if FAST else 13).astype(int))
SIGMAS = [1e-4, 1e-3, 1e-2]  # bearing noise, rad
TRIALS = 150 if FAST else 1000  # observed points per (N, sigma)
K_SIGMA = 3.0  # query half-width in standard deviations
rng = np.random.default_rng(3)

# %% [markdown]
# A synthetic catalog: points scattered in a thick cylindrical shell around
# the line, beside the observer, so their clocking angles are uniform on the
# circle and their bearings are far from the line.


# %%
def random_catalog(n, rng):
    rho = rng.uniform(20.0, 100.0, n)
    phi = rng.uniform(0.0, 2 * np.pi, n)
    z = rng.uniform(-50.0, 50.0, n)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)


def trial(n, sigma, rng):
    """Monte Carlo success rate, predicted rate and mean candidates, for size n and noise sigma.

    Small catalogs are drawn afresh every few observations, so that the
    rate is an average over catalogs, not the luck of one draw.
    """
    per_catalog = int(np.clip(n // 10, 1, TRIALS))
    hits, predicted, candidates = [], [], []
    while len(hits) < TRIALS:
        catalog = random_catalog(n, rng)
        index = CircularIndex(catalog2invariant(catalog, Z_AXIS))
        observed = rng.choice(n, size=per_catalog, replace=False)
        bearings = perturb_bearings(catalog[observed], sigma, rng)  # observer at r = 0
        theta = bearing2invariant(bearings, Z_AXIS)
        w = K_SIGMA * invariant_sigma(bearings, sigma, Z_AXIS)
        found = index.query_batch(theta - w, theta + w)
        first = np.full(per_catalog, -1)
        some = found.counts > 0
        first[some] = found.indices[found.offsets[:-1][some]]
        hits.extend((found.counts == 1) & (first == observed))
        inside = math.erf(K_SIGMA / math.sqrt(2))
        predicted.extend(inside * (1 - np.minimum(w / np.pi, 1)) ** (n - 1))
        candidates.extend(found.counts)
    return np.mean(hits), np.mean(predicted), np.mean(candidates)


results = {}
progress = DelayedProgress("06_ambiguity")
for j, sigma in enumerate(SIGMAS):
    for k, n in enumerate(SIZES):
        progress(f"sigma {j + 1}/{len(SIGMAS)}, catalog size {k + 1}/{len(SIZES)} (N = {n})")
        results[sigma, n] = trial(int(n), sigma, rng)
    progress.close()  # clears the progress line before the row is printed
    print(f"sigma = {sigma:g} rad: success", " ".join(f"{results[sigma, n][0]:.2f}" for n in SIZES))

# %%
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8))
for j, sigma in enumerate(SIGMAS):
    mc = [results[sigma, n][0] for n in SIZES]
    pred = [results[sigma, n][1] for n in SIZES]
    ax1.semilogx(SIZES, pred, f"C{j}-", label=f"prediction, σ = {sigma:g} rad")
    ax1.semilogx(SIZES, mc, f"C{j}o", ms=4)
    ax2.loglog(
        SIZES, [results[sigma, n][2] for n in SIZES], f"C{j}o-", ms=4, label=f"σ = {sigma:g} rad"
    )
ax1.set_xlabel("catalog size N")
ax1.set_ylabel("unique correct match (fraction)")
ax1.set_title(f"Success rate (dots: Monte Carlo, ±{K_SIGMA:g}σ query)")
ax1.legend(fontsize=8)
ax2.axhline(1.0, color="k", lw=0.8)
ax2.set_xlabel("catalog size N")
ax2.set_ylabel("candidates per query")
ax2.set_title("Candidates returned by the range query")
ax2.legend(fontsize=8)
fig.tight_layout()
plt.show()

# %% [markdown]
# The curves fall off once $N w/\pi$ approaches one, i.e. once the query is
# as wide as the average gap $2\pi/N$ between catalog angles; before that
# they sit at $\operatorname{erf}(3/\sqrt 2) \approx 0.997$, the price of
# the truncated tolerance. Every tenfold drop in noise buys a tenfold larger
# catalog at the same success rate: design (train beacons, runway masts) or
# selection (a magnitude cut on stars) has to keep $N \sigma_\theta$ small.
#
# How many catalog angles fall inside one query, drawn to scale for a
# measurement with $\sigma_\theta = 10^{-3}$ rad:

# %%
fig, ax = plt.subplots(figsize=(8, 2.2))
theta0, w0 = 1.0, K_SIGMA * 1e-3
for row, n in enumerate([1_000, 10_000, 100_000]):
    cat = np.sort(rng.uniform(0, 2 * np.pi, n))
    near = cat[np.abs(cat - theta0) < 4 * w0]
    inside = np.abs(near - theta0) <= w0
    ax.plot(near[~inside], np.full((~inside).sum(), row), "|", color="0.5", ms=12)
    ax.plot(near[inside], np.full(inside.sum(), row), "|", color="C3", ms=12)
    ax.text(theta0 + 4.1 * w0, row, f"N = {n:,}: {inside.sum()} inside", va="center", fontsize=8)
ax.axvspan(theta0 - w0, theta0 + w0, color="C0", alpha=0.15)
ax.axvline(theta0, color="C0")
ax.set_yticks([])
ax.set_ylim(-0.6, 2.6)
ax.set_xlim(theta0 - 4 * w0, theta0 + 7 * w0)
ax.set_xlabel("clocking angle [rad]")
ax.set_title("Catalog angles near a measurement; shaded: the ±3σ query")
fig.tight_layout()
plt.show()

# %%
worst = 0.0
for mc, pred, _ in results.values():
    se = np.sqrt(max(pred * (1 - pred), 1e-4) / TRIALS)
    worst = max(worst, abs(mc - pred) / se)
print(f"largest |Monte Carlo - prediction| = {worst:.2f} standard errors")
assert worst < 4.5
assert results[SIGMAS[0], SIZES[0]][0] > 0.97 and results[SIGMAS[-1], SIZES[-1]][0] < 0.2
