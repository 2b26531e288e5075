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
# # The clocking angle
#
# An observer on a line sees a point $p$ along bearings that change as it
# moves, but every one of those bearings lies in the same plane: the plane
# through the line and $p$ (the idea of Fig. 2). The plane's normal,
# $n \propto k \times p$ (Eq. 22), is perpendicular to the line, so one angle
# fixes it: the *clocking angle* $\theta$ (Eqs. 23-24). The catalog gives it
# from $p$, an image gives it from a bearing $\ell$ (Eqs. 25-27), and the two
# agree wherever the observer is. Here we check that with a simulated camera,
# from pixels.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np

from viewinv.numeric import (
    Z_AXIS,
    bearing2pixel,
    catalog2invariant,
    invariant_sigma,
    pixel2bearing,
    pixel2invariant,
)

FAST = os.environ.get("VIEWINV_FAST") == "1"
N_POSITIONS = 25 if FAST else 200
rng = np.random.default_rng(7)

# %% [markdown]
# ## One point, many viewpoints
#
# The observer moves along the $z$ axis from $r = 0$ to $r = 30$ m; the
# point is at $p = (6, -4, 45)$ m. Every bearing $p - r k$ is perpendicular to
# $n = k \times p$.

# %%
p = np.array([6.0, -4.0, 45.0])
k = Z_AXIS.direction
r = np.linspace(0.0, 30.0, 6)
observers = r[:, None] * k
bearings = p - observers
n = np.cross(k, p)
print(
    "n =",
    n,
    " max |n . bearing| / |bearing| =",
    np.max(np.abs(bearings @ n) / np.linalg.norm(bearings, axis=1)),
)

fig = plt.figure(figsize=(5.5, 4.5))
ax = fig.add_subplot(projection="3d")
ax.plot([0, 0], [0, 0], [-2, 50], "k-", lw=2, label="line of motion")
for o in observers:
    ax.plot(*np.stack([o, p]).T, "C0-", lw=0.8)
ax.scatter(*observers.T, color="k", s=12, label="observer")
ax.scatter(*p, color="C3", s=40, label="point p")
s_grid, t_grid = np.meshgrid(np.linspace(-2, 50, 2), np.linspace(0, 1.2, 2))
plane_dir = np.array([p[0], p[1], 0.0])
ax.plot_surface(t_grid * plane_dir[0], t_grid * plane_dir[1], s_grid, alpha=0.2, color="C0")
ax.quiver(0, 0, 20, *(3 * n / np.linalg.norm(n)), color="C2", label="normal n")
ax.set_xlim(-1, 7)
ax.set_ylim(-5, 3)
ax.view_init(elev=18, azim=25)
ax.set_xlabel("x [m]")
ax.set_ylabel("y [m]")
ax.set_zlabel("z [m]")
ax.set_title("Every bearing to p lies in one plane through the line", fontsize=10)
ax.legend(loc="upper left", fontsize=7)
plt.show()

# %% [markdown]
# ## From pixels
#
# A calibrated camera ($K$ of Eq. 7, 1000-pixel focal length) of known
# attitude $T$ rides along the line, pitched and yawed away from it. We
# project three points to pixels (Eq. 8), add half a pixel of noise, and
# compute $\theta$ straight from the pixels with `pixel2invariant` (Eq. 27,
# via Eq. 9).


# %%
def rotation(axis, angle):
    """Rotation matrix about a unit axis (Rodrigues)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    A = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * A + (1 - np.cos(angle)) * A @ A


K = np.array([[1000.0, 0.0, 640.0], [0.0, 1000.0, 480.0], [0.0, 0.0, 1.0]])
T = rotation([1, 0, 0], np.deg2rad(8)) @ rotation([0, 1, 0], np.deg2rad(-12))
SIGMA_PX = 0.5
points = np.array([[6.0, -4.0, 45.0], [-5.0, -3.0, 60.0], [2.0, 7.0, 80.0]])
theta_catalog = catalog2invariant(points)  # Eq. (24), from the catalog alone

r = np.linspace(0.0, 30.0, N_POSITIONS)
true_bearings = points[None, :, :] - r[:, None, None] * k  # (positions, points, 3)
uv, in_front = bearing2pixel(true_bearings, K, T)
assert in_front.all()
uv_noisy = uv + rng.normal(0.0, SIGMA_PX, uv.shape)
theta_exact = pixel2invariant(uv, K, T)  # noise-free pixels
theta_noisy = pixel2invariant(uv_noisy, K, T)
# First-order spread of theta: sigma_px times the pixel gradient of Eq. (27), by central
# differences, and the bearing-noise rule sigma / sin(beta) for comparison.
h = 1e-3  # px
grad = np.stack(
    [
        (pixel2invariant(uv + h * e, K, T) - pixel2invariant(uv - h * e, K, T)) / (2 * h)
        for e in np.eye(2)
    ],
    axis=-1,
)
sigma_theta = SIGMA_PX * np.linalg.norm(grad, axis=-1)
sigma_rule = invariant_sigma(pixel2bearing(uv, K, T), SIGMA_PX / K[0, 0])
ratio = sigma_theta / sigma_rule
print(f"sigma_theta from pixels / (sigma / sin beta): {ratio.min():.2f} .. {ratio.max():.2f}")

print("catalog clocking angles [deg]:", np.degrees(theta_catalog).round(3))
print(
    "max |theta(pixels) - theta(catalog)|, noise-free:",
    np.abs(theta_exact - theta_catalog).max(),
    "rad",
)

# %%
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8))
for j in range(len(points)):
    ax1.plot(uv[:, j, 0], uv[:, j, 1], f"C{j}-", label=f"point {j + 1}")
    ax1.plot(*uv[0, j], f"C{j}o")
ax1.set_xlim(0, 1280)
ax1.set_ylim(960, 0)
ax1.set_xlabel("u [px]")
ax1.set_ylabel("v [px]")
ax1.set_title("Image tracks as the camera advances (dot: r = 0)")
ax1.legend(fontsize=8)
for j in range(len(points)):
    err = 1e3 * np.angle(np.exp(1j * (theta_noisy[:, j] - theta_catalog[j])))
    offset = 12.0 * j
    ax2.fill_between(
        r,
        offset - 1e3 * sigma_theta[:, j],
        offset + 1e3 * sigma_theta[:, j],
        color=f"C{j}",
        alpha=0.2,
    )
    ax2.plot(r, offset + err, f"C{j}.", ms=3, label=f"point {j + 1} (+{offset:g})")
    ax2.axhline(offset, color=f"C{j}", lw=1)
ax2.set_xlabel("observer position r [m]")
ax2.set_ylabel("θ(pixels) − θ(catalog) [mrad]")
ax2.set_title("Clocking angle from noisy pixels (band: ±1σ)")
ax2.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the data
fig.tight_layout()
plt.show()

# %% [markdown]
# The pixel tracks sweep across the image, yet $\theta$ computed from each
# pixel stays on the line computed from the catalog. Its scatter is close to
# $\sigma_\theta = \sigma / \sin\beta$ (`invariant_sigma`), with $\beta$ the
# angle between the bearing and the line and $\sigma$ the angular size of the
# pixel noise (a little smaller off the image centre, where a pixel subtends
# less): points nearly dead ahead give noisier angles, and their band widens
# as they recede.
#
# With the camera looking straight along the line ($T = I$), $\theta$ is
# just the polar angle of the pixel about the focus of expansion, plus 90°:
# image points stream radially away from it, which is why their direction
# from it never changes.

# %%
uv_ahead, _ = bearing2pixel(true_bearings, K, np.eye(3))
polar = np.arctan2(uv_ahead[..., 1] - K[1, 2], uv_ahead[..., 0] - K[0, 2])
foe_check = np.abs(np.angle(np.exp(1j * (polar + np.pi / 2 - theta_catalog)))).max()
print("forward camera: max |polar angle + 90 deg - theta| =", foe_check, "rad")

# %%
z_scores = (np.angle(np.exp(1j * (theta_noisy - theta_catalog)))) / sigma_theta
rms = np.sqrt(np.mean(z_scores**2))
print(f"normalised errors: mean {z_scores.mean():.3f}, r.m.s. {rms:.3f}")
assert np.abs(theta_exact - theta_catalog).max() < 1e-9
assert foe_check < 1e-9
assert 0.7 < rms < 1.3
