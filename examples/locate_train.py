"""A train on a straight track identifies its beacons and locates itself (Sec. VI.A).

Run:  python examples/locate_train.py [OUTDIR]
With OUTDIR, also writes catalog.csv and observations.csv for `viewinv locate`, and
frames.csv (three frames 6 m apart, a frame column) and pixels.csv with camera.toml
(the first frame as pixels of a camera looking along the track, K and T).
"""

import sys
from pathlib import Path

import numpy as np

from viewinv.numeric import Line, bearing2pixel, identify_and_locate, position_crb

rng = np.random.default_rng(7)
track = Line(origin=[0.0, 0.0, 1.5], direction=[1.0, 0.0, 0.0])  # camera 1.5 m up, along x

# Beacons on poles 4 m to either side of the track, at heights chosen so that
# no two share a clocking angle (the plane through the track and the beacon).
n = 12
along = np.linspace(100.0, 1200.0, n)
side = np.where(np.arange(n) % 2 == 0, 4.0, -4.0)
height = 2.0 + 0.5 * np.arange(n)
catalog = np.column_stack([along, side, height])
ids = [f"B{k:02d}" for k in range(n)]

# One frame at s = 250 m: unit bearings to the beacons ahead, 0.2 mrad of noise,
# plus two spurious detections.
s_true, sigma = 250.0, 2e-4
observer = track.point_at(s_true)
ahead = catalog[along > s_true]
ell = ahead - observer
ell /= np.linalg.norm(ell, axis=1, keepdims=True)
ell += sigma * rng.standard_normal(ell.shape)
spurious = rng.standard_normal((2, 3))
bearings = np.vstack([ell, spurious])

fix = identify_and_locate(bearings, catalog, track, sigma, catalog_ids=ids)
crb = position_crb(ahead, s_true, sigma, track)
print(f"position {fix.position:.3f} m +/- {fix.sigma:.3f} (truth {s_true}, CRB {crb:.3f})")
print("matches ", dict(zip(fix.observations.tolist(), fix.catalog_ids, strict=True)))
print("unmatched", fix.unmatched.tolist())

if len(sys.argv) > 1:
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    rows = [f"{i},{x!r},{y!r},{z!r}" for i, (x, y, z) in zip(ids, catalog.tolist(), strict=True)]
    (out / "catalog.csv").write_text("id,x,y,z\n" + "\n".join(rows) + "\n")
    obs = [f"{x!r},{y!r},{z!r}" for x, y, z in bearings.tolist()]
    (out / "observations.csv").write_text("bx,by,bz\n" + "\n".join(obs) + "\n")
    frames = []
    for frame, s in enumerate((250.0, 256.0, 262.0), start=1):
        seen = catalog[along > s] - track.point_at(s)
        seen /= np.linalg.norm(seen, axis=1, keepdims=True)
        seen += sigma * rng.standard_normal(seen.shape)
        frames += [f"{frame},{x!r},{y!r},{z!r}" for x, y, z in seen.tolist()]
    (out / "frames.csv").write_text("frame,bx,by,bz\n" + "\n".join(frames) + "\n")
    # A camera looking along the track: camera x right (-y), y down (-z), z ahead (+x).
    K = np.array([[1000.0, 0.0, 960.0], [0.0, 1000.0, 540.0], [0.0, 0.0, 1.0]])
    T = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
    uv, in_front = bearing2pixel(bearings, K, T)
    pixels = [f"{u:.4f},{v:.4f}" for u, v in uv[in_front].tolist()]
    (out / "pixels.csv").write_text("u,v\n" + "\n".join(pixels) + "\n")
    (out / "camera.toml").write_text(
        "# calibration (Eq. 7), pixels, and the world-to-camera rotation (Eq. 5), row by row\n"
        f"K = {K.tolist()}\nT = {T.tolist()}\n"
    )

assert abs(fix.position - s_true) < 5 * fix.sigma
assert sorted(fix.unmatched.tolist()) == [len(ahead), len(ahead) + 1]
assert list(fix.catalog_ids) == [i for i, a in zip(ids, along, strict=True) if a > s_true]
