"""False fixes and honest success of identify-and-locate under the false-match probability.

Targets (issue 10, item 2): over at least 10^4 random frames, the rate of
reported fixes off by more than 6 reported sigmas stays at or below what the
threshold predicts (``max_false_match``, default 1e-3, and the sum of the
reported false-match probabilities), while at least 99% of honest frames (6
or more true detections, noise at most 1e-3 rad) are located within 6 sigma.

Frames (:func:`random_frame`, the space of the issue's fuzz run): a random
line; a catalog of 1 to 5000 points (log-uniform count) about it, laid out
in a thick cylinder, close to the line, or in a tight cluster, with some
clocking angles repeated, a few points on or within 1e-9 of the line and
sometimes many rows at one repeated position; the observer anywhere along
+-1000; 0 to 50 detections, of which a random number are true (noisy) and
the rest spurious, plus repeated and antipodal copies; noise log-uniform in
1e-7..1 rad, scalar or per bearing; a prior in 30% of the frames;
``min_matches`` 1..5; signed or unsigned bearings.

Honest frames (:func:`honest_frame`): a cylinder catalog of 100 to 5000
points, k true detections with noise log-uniform in 1e-7..1e-3 rad plus 0
to k spurious ones, no prior, ``min_matches`` 2.  A frame is a success when
it is located within 6 reported sigmas of the truth.

The calibration table runs the same random frames with ``max_false_match=1``
(every fix claimed) and sorts the fixes by their false-match probability:
within each bin, the fraction of wrong fixes should not exceed the mean
probability reported for them.

Trap frames (issue 18, :func:`trap_frame`, :data:`TRAP_KINDS`): scenes that
mislead, with 6 to 20 true detections; the target is at most 0.2% confident
false fixes (located, more than 6 reported sigmas off).  The calibration
also runs periodic-layout frames.

Run: ``python benchmarks/bench_false_match.py [--frames 10000] [--honest 10000] [--traps 7000]
[--seed 0]``.
"""

import argparse
import itertools
import sys
import time

import numpy as np
from _common import machine

from viewinv.applications.scenes import perturb_bearings, random_unit_vectors
from viewinv.errors import ViewinvError
from viewinv.numeric import DEFAULT_MAX_FALSE_MATCH, Line, identify_and_locate

OFF_SIGMAS = 6.0
"""A fix farther than this many reported sigmas from the truth is wrong."""

TRUE_COUNTS = (1, 2, 3, 4, 5, 6, 8, 10, 15, 20)
"""Numbers of true detections in the honest-frame table."""


def _line(rng) -> Line:
    return Line(rng.uniform(-100.0, 100.0, 3), random_unit_vectors(1, rng)[0])


def _catalog(n: int, layout: str, line: Line, rng) -> np.ndarray:
    """``n`` points about ``line``: ``cylinder``, ``near`` the line or a ``cluster``."""
    if layout == "cylinder":
        rho, z = rng.uniform(1.0, 500.0, n), rng.uniform(-1000.0, 1000.0, n)
    elif layout == "near":
        rho, z = np.abs(rng.normal(0.0, 10.0, n)), rng.normal(0.0, 50.0, n)
    else:
        centre = rng.uniform([1.0, -1000.0], [500.0, 1000.0])
        rho, z = np.abs(rng.normal(centre[0], 1.0, n)) + 1e-3, rng.normal(centre[1], 1.0, n)
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)


def _degrade(local: np.ndarray, rng) -> np.ndarray:
    """Repeated clocking angles, points on (or within 1e-9 of) the line, repeated positions."""
    n = len(local)
    if rng.random() < 0.3:  # many points share a few clocking angles
        rho, z = np.hypot(local[:, 0], local[:, 1]), local[:, 2]
        phi = rng.choice(rng.uniform(0.0, 2.0 * np.pi, max(1, n // 10)), n)
        local = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)
    on = rng.choice(n, min(n, int(rng.integers(0, 4))), replace=False)
    local[on, :2] = rng.choice([0.0, 1e-9]) * rng.standard_normal((on.size, 2))
    if rng.random() < 0.3 and n > 1:
        local[rng.choice(n, int(rng.integers(1, n)))] = local[rng.integers(n)]
    return local


def _bearings(points, line, position, n_true, n_spurious, sigma, rng):
    """Bearings to ``n_true`` random points from ``position``, each with its noise ``sigma``.

    ``sigma`` has one entry per detection, true ones first; spurious detections
    follow.  Returns the shuffled bearings, their sigmas and the number of true ones.
    """
    seen = rng.choice(len(points), n_true, replace=False)
    true = points[seen] - line.point_at(position)
    keep = np.linalg.norm(true, axis=1) > 0  # an observer on a point sees nothing of it
    sigma = np.concatenate([sigma[:n_true][keep], sigma[n_true:]])
    real = perturb_bearings(true[keep], sigma[: keep.sum()], rng)
    b = np.concatenate([real.reshape(-1, 3), random_unit_vectors(n_spurious, rng)])
    order = rng.permutation(len(b))
    return b[order], sigma[order], int(keep.sum())


def random_frame(rng):
    """One frame of the issue's space: ``(bearings, points, position, kwargs, n_true)``."""
    line = _line(rng)
    n = int(np.exp(rng.uniform(0.0, np.log(5000.0))))
    layout = rng.choice(["cylinder", "cylinder", "near", "cluster"])
    local = _degrade(_catalog(n, layout, line, rng), rng)
    points = line.from_line_frame(local)
    position = float(rng.uniform(-1000.0, 1000.0))
    n_obs = int(rng.integers(0, 51))
    n_true = int(rng.integers(0, min(n, n_obs) + 1))
    sigma = np.full(n_obs, 10.0 ** rng.uniform(-7.0, 0.0))
    per_bearing = rng.random() < 0.4
    if per_bearing:
        sigma *= 10.0 ** rng.uniform(-0.5, 0.5, n_obs)
    b, sigma, n_true = _bearings(points, line, position, n_true, n_obs - n_true, sigma, rng)
    for flip in (1.0, -1.0):  # repeated, then antipodal detections
        if len(b) and rng.random() < 0.3:
            copies = rng.choice(len(b), int(rng.integers(1, 4)))
            b, sigma = np.concatenate([b, flip * b[copies]]), np.concatenate([sigma, sigma[copies]])
    signed = bool(rng.random() < 0.7)
    if not signed:
        b = b * rng.choice([-1.0, 1.0], (len(b), 1))
    kwargs = {
        "line": line,
        "signed": signed,
        "sigma": sigma if per_bearing or not len(b) else float(sigma[0]),
        "min_matches": int(rng.integers(1, 6)),
    }
    if rng.random() < 0.3:
        spread = 10.0 ** rng.uniform(-2.0, 2.0)
        kwargs["prior"] = (position + spread * rng.standard_normal(), spread)
    return b, points, position, kwargs, n_true


def honest_frame(n_true: int, rng):
    """A frame with ``n_true`` true detections, noise <= 1e-3, up to as many spurious ones."""
    line = _line(rng)
    n = int(np.exp(rng.uniform(np.log(100.0), np.log(5000.0))))
    points = line.from_line_frame(_catalog(n, "cylinder", line, rng))
    position = float(rng.uniform(-1000.0, 1000.0))
    sigma = 10.0 ** rng.uniform(-7.0, -3.0)
    n_spurious = int(rng.integers(0, n_true + 1))
    b, _, _ = _bearings(
        points, line, position, n_true, n_spurious, np.full(n_true + n_spurious, sigma), rng
    )
    signed = bool(rng.random() < 0.7)
    if not signed:
        b = b * rng.choice([-1.0, 1.0], (len(b), 1))
    return b, points, position, {"line": line, "signed": signed, "sigma": sigma}


TRAP_KINDS = (
    "line offset",
    "line tilt",
    "periodic",
    "periodic, end in view",
    "attitude bias",
    "moved points",
    "sigma understated 3x",
)
"""The trap frames of issue 18: scenes that mislead the identification, one generator each."""


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix of ``angle`` radians about the unit ``axis`` (Rodrigues)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def _periodic_catalog(line: Line, rng, end_in_view: bool):
    """Rows of equally spaced points parallel to the line (runway edge lights) and the observer.

    Returns ``(points, position, far)``: the observer sees the points between
    ``near`` and ``far`` ahead; with ``end_in_view`` the last row point is in view.
    """
    spacing = rng.uniform(10.0, 100.0)
    n_rows = int(rng.integers(1, 5))
    z = np.arange(-1000.0, 1000.0 + 0.5 * spacing, spacing)
    rows = []
    for _ in range(n_rows):
        rho, phi = rng.uniform(3.0, 60.0), rng.uniform(0.0, 2.0 * np.pi)
        rows.append(
            np.stack(
                [np.full_like(z, rho * np.cos(phi)), np.full_like(z, rho * np.sin(phi)), z], -1
            )
        )
    n_beacons = int(rng.choice([0, 0, 0, 1, 2, 3]))  # sometimes a few off-row points
    beacons = np.stack(
        [*(rng.uniform(-60.0, 60.0, (2, n_beacons))), rng.uniform(-1000.0, 1000.0, n_beacons)], -1
    )
    local = np.concatenate([*rows, beacons])
    near, far = rng.uniform(5.0, 30.0), rng.uniform(200.0, 800.0)
    position = (
        1000.0 - rng.uniform(near, far) if end_in_view else rng.uniform(-1000.0, 1000.0 - far)
    )
    return line.from_line_frame(local), float(position), near, far


def trap_frame(kind: str, rng):
    """One trap frame of ``kind`` (:data:`TRAP_KINDS`): ``(bearings, points, position, kwargs)``.

    The base is an honest frame (:func:`honest_frame`'s catalogs, 6 to 20 true
    detections, noise 1e-7..1e-3 rad, 0..k spurious), then the trap: the line
    given offset (or tilted) by 3-30 bearing sigmas at the catalog's typical
    distance; a periodic catalog (rows of equally spaced points parallel to the
    line, the comb of the runway; every point in view detected, at most 40)
    with or without its end in view; the bearings rotated by an attitude
    bias of 5-30 sigma about a random axis; one or two of the points seen
    moved in the catalog by 3-30 sigma at their distance; or the noise three
    times the sigma stated.
    """
    line = _line(rng)
    sigma = 10.0 ** rng.uniform(-7.0, -3.0)
    k = int(rng.integers(6, 21))
    n_spurious = int(rng.integers(0, k + 1))
    if kind.startswith("periodic"):
        points, position, near, far = _periodic_catalog(line, rng, kind.endswith("in view"))
        ahead = line.position_of(points) - position
        visible = np.flatnonzero((ahead >= near) & (ahead <= far))
        visible = rng.permutation(visible)[:40]
        true = points[visible] - line.point_at(position)
        real = perturb_bearings(true, sigma, rng)
        b = np.concatenate([real.reshape(-1, 3), random_unit_vectors(n_spurious, rng)])
        return b[rng.permutation(len(b))], points, position, {"line": line, "sigma": sigma}
    n = int(np.exp(rng.uniform(np.log(100.0), np.log(5000.0))))
    points = line.from_line_frame(_catalog(n, "cylinder", line, rng))
    position = float(rng.uniform(-1000.0, 1000.0))
    noise = 3.0 * sigma if kind == "sigma understated 3x" else sigma
    seen = rng.choice(n, k, replace=False)
    true = points[seen] - line.point_at(position)
    real = perturb_bearings(true, noise, rng)
    if kind == "attitude bias":
        angle = rng.uniform(5.0, 30.0) * sigma
        real = real @ _rotation(random_unit_vectors(1, rng)[0], angle).T
    b = np.concatenate([real, random_unit_vectors(n_spurious, rng)])
    catalog = points.copy()
    if kind == "moved points":
        moved = seen[: int(rng.integers(1, 3))]
        distance = np.linalg.norm(true[: moved.size], axis=1)
        step = rng.uniform(3.0, 30.0, moved.size) * sigma * distance
        catalog[moved] += step[:, np.newaxis] * random_unit_vectors(moved.size, rng)
    given = line
    scale = float(np.median(np.linalg.norm(true, axis=1)))
    if kind == "line offset":
        offset = rng.uniform(3.0, 30.0) * sigma * scale
        sideways = np.cross(line.direction, random_unit_vectors(1, rng)[0])
        given = Line(line.origin + offset * sideways / np.linalg.norm(sideways), line.direction)
    elif kind == "line tilt":
        angle = rng.uniform(3.0, 30.0) * sigma
        axis = np.cross(line.direction, random_unit_vectors(1, rng)[0])
        tilted = _rotation(axis / np.linalg.norm(axis), angle) @ line.direction
        given = Line(line.origin, tilted)  # about the origin: wrong at the observer too
    truth = given.position_of(line.point_at(position))
    return b[rng.permutation(len(b))], catalog, float(truth), {"line": given, "sigma": sigma}


def _outcomes(count: int, make) -> tuple[int, int, int]:
    """Frames located within 6 sigma, not located and located wrongly, of ``count`` from ``make()``."""
    ok = missed = wrong = 0
    for _ in range(count):
        bearings, points, position, kwargs = make()
        r = identify_and_locate(bearings, points, **kwargs)
        if not r.located:
            missed += 1
        elif _wrong(r, position):
            wrong += 1
        else:
            ok += 1
    return ok, missed, wrong


def trap_table(count: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    per = max(1, count // len(TRAP_KINDS))
    print(
        f"\nTrap frames: {per:,} of each kind (6-20 true detections, noise 1e-7..1e-3 rad, "
        "0..k spurious), default thresholds; a confident false fix is one located more than "
        "6 reported sigmas from the truth.\n"
    )
    print("| trap | frames | located within 6 sigma | not located | confident false fixes |")
    print("|:---|---:|---:|---:|---:|")
    total = false = 0
    for kind in TRAP_KINDS:
        ok, missed, wrong = _outcomes(per, lambda kind=kind: trap_frame(kind, rng))
        total, false = total + per, false + wrong
        print(
            f"| {kind} | {per:,} | {ok / per:.2%} | {missed / per:.2%} | {wrong} ({wrong / per:.2%}) |"
        )
        sys.stdout.flush()
    print(
        f"\nConfident false fixes over all {total:,} trap frames: {false} = {false / total:.2%} "
        "(target <= 0.2%)."
    )


def _wrong(result, position: float) -> bool:
    return bool(abs(result.position - position) > OFF_SIGMAS * result.sigma)


EVERY_FIX = {"max_false_match": 1.0, "min_likelihood_ratio": 1.0}
"""The calibration's thresholds: every fix that fits its noise is claimed, ambiguous or not."""


def random_frames(count: int, rng, thresholds: dict):
    """``(false-match probability, wrong)`` of each located frame, and the frame count."""
    fixes = []
    errors = 0
    for _ in range(count):
        bearings, points, position, kwargs, _ = random_frame(rng)
        try:
            r = identify_and_locate(bearings, points, **thresholds, **kwargs)
        except ViewinvError:
            errors += 1
            continue
        if r.located:
            fixes.append((r.false_match_probability, _wrong(r, position)))
    return np.array(fixes, dtype=float).reshape(-1, 2), errors


def false_fix_table(count: int, seed: int) -> None:
    t0 = time.perf_counter()
    fixes, errors = random_frames(count, np.random.default_rng(seed), {})
    wrong = int(fixes[:, 1].sum())
    print(
        f"\nRandom frames: {count:,} ({time.perf_counter() - t0:.0f} s), "
        f"max_false_match = {DEFAULT_MAX_FALSE_MATCH:g}; "
        f"{errors} raised ViewinvError (bad input by construction: none expected).\n"
    )
    print(
        "| fixes reported | off by > 6 sigma | rate | sum of reported P_false | threshold bound |"
    )
    print("|---:|---:|---:|---:|---:|")
    n = len(fixes)
    print(
        f"| {n:,} | {wrong} | {wrong / max(n, 1):.2e} | {fixes[:, 0].sum():.3g} | "
        f"{DEFAULT_MAX_FALSE_MATCH * n:.3g} ({DEFAULT_MAX_FALSE_MATCH:g} a fix) |"
    )


def periodic_frames(count: int, rng, thresholds: dict):
    """``(false-match probability, wrong)`` of each located periodic trap frame."""
    fixes = []
    for k in range(count):
        kind = TRAP_KINDS[2 + k % 2]  # periodic, with or without its end in view
        bearings, points, position, kwargs = trap_frame(kind, rng)
        r = identify_and_locate(bearings, points, **thresholds, **kwargs)
        if r.located:
            fixes.append((r.false_match_probability, _wrong(r, position)))
    return np.array(fixes, dtype=float).reshape(-1, 2)


def calibration_table(count: int, seed: int) -> None:
    fixes, _ = random_frames(count, np.random.default_rng(seed), EVERY_FIX)
    print(
        f"\nCalibration: the same {count:,} frames with max_false_match = 1 and "
        "min_likelihood_ratio = 1 (every fix that passes its goodness of fit claimed), "
        "fixes sorted by their false-match probability.\n"
    )
    _calibration_rows(fixes)
    periodic = max(1, count // 5)
    fixes = periodic_frames(periodic, np.random.default_rng(seed + 2), EVERY_FIX)
    print(
        f"\nCalibration on {periodic:,} periodic-layout frames (the trap frames' rows of equally "
        "spaced points, half with the end in view), the same thresholds.\n"
    )
    _calibration_rows(fixes)


def _calibration_rows(fixes) -> None:
    print("| P_false | fixes | off by > 6 sigma | measured rate | mean P_false |")
    print("|:---|---:|---:|---:|---:|")
    edges = [0.0, 1e-9, 1e-6, 1e-3, 1e-2, 0.1, 0.5, 1.0 + 1e-12]
    for lo, hi in itertools.pairwise(edges):
        inside = fixes[(fixes[:, 0] >= lo) & (fixes[:, 0] < hi)]
        if not len(inside):
            continue
        label = f"[{lo:g}, {min(hi, 1.0):g}{']' if hi > 1 else ')'}"
        print(
            f"| {label} | {len(inside):,} | {int(inside[:, 1].sum())} | "
            f"{inside[:, 1].mean():.2e} | {inside[:, 0].mean():.2e} |"
        )


def honest_table(count: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    per = max(1, count // sum(k >= 6 for k in TRUE_COUNTS))
    print(
        "\nHonest frames: k true detections (noise 1e-7..1e-3 rad), 0..k spurious, "
        f"cylinder catalogs of 100-5000 points; {per:,} frames for each k >= 6, "
        f"{per // 4:,} below.\n"
    )
    print("| true detections | frames | located within 6 sigma | not located | located wrongly |")
    print("|---:|---:|---:|---:|---:|")
    honest_ok = honest_n = 0
    for k in TRUE_COUNTS:
        frames = per if k >= 6 else per // 4
        ok, missed, wrong = _outcomes(frames, lambda k=k: honest_frame(k, rng))
        if k >= 6:
            honest_ok, honest_n = honest_ok + ok, honest_n + frames
        print(
            f"| {k} | {frames:,} | {ok / frames:.2%} | {missed / frames:.2%} | {wrong / frames:.2%} |"
        )
        sys.stdout.flush()
    print(
        f"\nHonest frames with >= 6 true detections: {honest_ok / honest_n:.2%} located (target >= 99%)."
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10000, help="random frames")
    parser.add_argument("--honest", type=int, default=10000, help="honest frames with k >= 6")
    parser.add_argument("--traps", type=int, default=7000, help="trap frames, all kinds")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print("False fixes and honest success under the false-match probability.\n")
    print(f"Machine: {machine()}")
    print(f"Command: python benchmarks/bench_false_match.py {' '.join(sys.argv[1:])}".rstrip())
    false_fix_table(args.frames, args.seed)
    calibration_table(args.frames, args.seed)
    honest_table(args.honest, args.seed + 1)
    trap_table(args.traps, args.seed + 5)


if __name__ == "__main__":
    main()
