"""Identify-and-locate: the invariant pipeline against the conventional hypothesise-and-validate search.

Targets (issue, item 6): for a frame of 20 bearings against a 10^5-point
catalog, median and 99th-percentile latency side by side with the
conventional invariant-free approach of Sec. VI.D, the invariant pipeline at
least 100x faster at equal or better success; and identification success and
false-match rate against catalog size and noise, next to the Poisson
prediction of the lookalikes in a window.

Scenes: N catalog points in a thick cylinder about the z axis (distance
50-500 from the line, z in +-1000, so the clocking angles are uniform on the
circle), the observer at a uniform position in +-500, a frame of 16 bearings
to random catalog points with isotropic angular noise sigma plus 4 spurious
detections in random directions, shuffled.  A frame is a *success* when it is
located within 5 reported sigmas of the truth and no real detection is
matched to a wrong point; the *false-match rate* is the fraction of reported
matches that are wrong (including spurious detections given a catalog id).

Conventional (Sec. VI.D, "randomly guess observation-to-catalog
correspondences, compute the camera location, and then validate using
residuals"): RANSAC over single (observation, catalog point) hypotheses
drawn uniformly at random (one correspondence fixes the one-dimensional
position), position by Eq. (35), a quick check against two other random
observations, then full validation of every observation against every
catalog point's predicted direction, with the same gates as the pipeline
(bearing noise and the hypothesis' position uncertainty); the first
hypothesis with at least half the observations as inliers is refined (DLT +
ML) and validated again with the refined position's sigma, and returned if it
keeps them.  Its budget per frame is ``--budget``
seconds (default 2 s, about 1000 times the pipeline's median).

Lookalikes: for each observation the window of the pipeline's range query
(half-width 5 sigma_theta) holds on average lambda = N * 2h / (2 pi) catalog
invariants other than its own (Poisson).  The table compares the measured
mean number of lookalikes per real detection and the fraction of real
detections with at least one (``1 - exp(-lambda)`` predicted) with the
prediction averaged over the same windows.

Run: ``python benchmarks/bench_identify.py [--frames 200] [--conventional-frames 10] [--budget 2]``.
"""

import argparse
import sys
import time

import numpy as np
from _common import machine

from viewinv.applications.scenes import perturb_bearings, random_unit_vectors
from viewinv.numeric import (
    GATE_SIGMAS,
    TWO_PI,
    Z_AXIS,
    angle_difference,
    catalog2invariant,
    dlt_position,
    identify_and_locate,
    invariant_windows,
    prepare_catalog,
    refine_position,
)

N_REAL, N_SPURIOUS = 16, 4


def make_catalog(n: int, rng) -> np.ndarray:
    rho = rng.uniform(50.0, 500.0, n)
    phi = rng.uniform(0.0, TWO_PI, n)
    z = rng.uniform(-1000.0, 1000.0, n)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)


def make_frame(catalog: np.ndarray, sigma: float, rng):
    position = float(rng.uniform(-500.0, 500.0))
    seen = rng.choice(len(catalog), N_REAL, replace=False)
    real = perturb_bearings(catalog[seen] - [0.0, 0.0, position], sigma, rng)
    bearings = np.concatenate([real, random_unit_vectors(N_SPURIOUS, rng)])
    truth = np.concatenate([seen, np.full(N_SPURIOUS, -1)])
    order = rng.permutation(len(bearings))
    return bearings[order], truth[order], position


def score(observations, catalog_index, position, sigma_hat, truth, true_position):
    """(success, wrong matches, matches)."""
    matched_truth = truth[observations]
    wrong = int(np.sum(matched_truth != catalog_index))
    wrong_real = int(np.sum((matched_truth >= 0) & (matched_truth != catalog_index)))
    located = np.isfinite(position)
    ok = bool(located and abs(position - true_position) <= 5 * sigma_hat and wrong_real == 0)
    return ok, wrong, len(observations)


# --------------------------------------------------------------------------- conventional


def conventional(bearings, catalog, sigma, budget_s, rng, n_sigma=GATE_SIGMAS):
    """RANSAC over single correspondences; returns (observations, rows, position, sigma, hypotheses).

    Each hypothesis (observation i, catalog point j) gives the position s by
    Eq. (35) and its one-point sigma; every catalog point's predicted
    direction from there gates the observations at n_sigma times the bearing
    noise combined with the position uncertainty projected on that point.  A
    hypothesis with at least half the observations as inliers (one catalog
    point each) is refined by DLT + ML on them and re-validated with the
    refined (tight) sigma, as locally optimised RANSAC does; it is accepted if
    it keeps half the observations.
    """
    m = len(bearings)
    ell = bearings / np.linalg.norm(bearings, axis=1, keepdims=True)
    rho2 = catalog[:, 0] ** 2 + catalog[:, 1] ** 2
    rho = np.sqrt(rho2)
    z = catalog[:, 2]
    # l . (p - s k) = l . p - s l_z: the catalog-bearing products once per frame
    projections = ell @ catalog.T  # (m, n)
    need = max(2, m // 2)
    deadline = time.perf_counter() + budget_s
    hypotheses = 0

    def inliers(s, s_sigma, subset):
        dist = np.sqrt(rho2 + (z - s) ** 2)
        gate = n_sigma * np.hypot(sigma, s_sigma * rho / dist**2)
        # cos(angle) >= cos(gate), with cos(gate) = 1 - gate^2 / 2 to far below the noise
        dots = (projections[subset] - s * ell[subset, 2:3]) / dist  # (len(subset), n)
        return (dots >= 1.0 - 0.5 * gate * gate).T, dots.T

    while time.perf_counter() < deadline:
        i, j = int(rng.integers(m)), int(rng.integers(len(catalog)))
        hypotheses += 1
        s = dlt_position(ell[i : i + 1], catalog[j : j + 1])
        s_sigma = sigma * float(np.sum((catalog[j] - [0.0, 0.0, s]) ** 2)) / rho[j]
        others = rng.choice(np.delete(np.arange(m), i), 2, replace=False)
        quick, _ = inliers(s, s_sigma, others)
        if not quick.any(axis=0).any():
            continue
        for _ in range(2):  # validate, then refit on the inliers and validate again
            ok, dots = inliers(s, s_sigma, np.arange(m))
            obs = np.flatnonzero(ok.any(axis=0))
            if obs.size < need:
                break
            rows = np.argmax(np.where(ok, dots, -2.0), axis=0)[obs]
            if np.unique(rows).size < obs.size:
                break
            s0 = dlt_position(ell[obs], catalog[rows])
            est = refine_position(ell[obs], catalog[rows], Z_AXIS, sigma, s0=s0)
            s, s_sigma = est.position, est.sigma
        else:
            return obs, rows, est.position, est.sigma, hypotheses
    return np.zeros(0, int), np.zeros(0, int), float("nan"), float("nan"), hypotheses


# --------------------------------------------------------------------------- tables


def latency_table(n: int, frames: int, conv_frames: int, budget: float, sigma: float, rng) -> None:
    catalog_points = make_catalog(n, rng)
    t0 = time.perf_counter()
    catalog = prepare_catalog(catalog_points)
    build = time.perf_counter() - t0
    scenes = [make_frame(catalog_points, sigma, rng) for _ in range(frames)]
    rows = {"invariant pipeline (k-vector index)": [], "conventional RANSAC (Sec. VI.D)": []}
    hyps = []
    for k, (bearings, truth, s_true) in enumerate(scenes):
        t = time.perf_counter()
        r = identify_and_locate(bearings, catalog, sigma=sigma)
        dt = time.perf_counter() - t
        rows["invariant pipeline (k-vector index)"].append(
            (dt, *score(r.observations, r.catalog_index, r.position, r.sigma, truth, s_true))
        )
        if k < conv_frames:  # side by side on the same frames
            t = time.perf_counter()
            obs, cat_rows, s_hat, sig_hat, h = conventional(
                bearings, catalog_points, sigma, budget, rng
            )
            dt = time.perf_counter() - t
            rows["conventional RANSAC (Sec. VI.D)"].append(
                (dt, *score(obs, cat_rows, s_hat, sig_hat, truth, s_true))
            )
            hyps.append(h)
    print(
        f"\nCatalog N = {n:,}, sigma = {sigma:g} rad, frames of {N_REAL} real + {N_SPURIOUS} spurious"
    )
    print(
        f"bearings; index built once in {build * 1e3:.0f} ms; conventional budget {budget:g} s a frame "
        f"({np.mean(hyps):,.0f} hypotheses a frame on average).\n"
    )
    print("| method | frames | median latency | p99 latency | success | false-match rate |")
    print("|:---|---:|---:|---:|---:|---:|")
    medians = {}
    for name, rs in rows.items():
        a = np.array(rs, dtype=float)
        lat = a[:, 0]
        medians[name] = np.median(lat)
        fm = a[:, 2].sum() / max(1.0, a[:, 3].sum())
        print(
            f"| {name} | {len(rs)} | {_ms(np.median(lat))} | {_ms(np.percentile(lat, 99))} | "
            f"{a[:, 1].mean():.1%} | {fm:.2%} |"
        )
    inv, conv = medians.values()
    print(
        f"\nMedian latency ratio, conventional / invariant: {conv / inv:,.0f}x "
        "(the conventional figure is bounded by its budget)."
    )


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:,.2f} ms" if seconds < 10 else f"{seconds:,.1f} s"


def lookalike_table(sizes, sigmas, frames: int, rng) -> None:
    print(
        "\nIdentification against catalog size and noise (invariant pipeline), "
        f"{frames} frames each.\n"
    )
    print(
        "| N | sigma (rad) | predicted lookalikes / window | measured | "
        "predicted P(>=1) | measured | success | false-match rate | median latency |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for n in sizes:
        points = make_catalog(n, rng)
        catalog = prepare_catalog(points)
        theta_cat = catalog2invariant(points)
        for sigma in sigmas:
            lam_pred, lam_meas, any_pred, any_meas, ok, wrong, total, lat = (
                [],
                [],
                [],
                [],
                0,
                0,
                0,
                [],
            )
            for _ in range(frames):
                bearings, truth, s_true = make_frame(points, sigma, rng)
                theta, h = invariant_windows(bearings, catalog, sigma)
                real = truth >= 0
                counts = catalog.index.count_batch(theta[real] - h[real], theta[real] + h[real])
                own = np.abs(angle_difference(theta[real], theta_cat[truth[real]])) <= h[real]
                lam = len(catalog.indexed) * 2 * h[real] / TWO_PI
                lam_pred.extend(lam)
                lam_meas.extend(counts - own)
                any_pred.extend(1 - np.exp(-lam))
                any_meas.extend(counts - own >= 1)
                t = time.perf_counter()
                r = identify_and_locate(bearings, catalog, sigma=sigma)
                lat.append(time.perf_counter() - t)
                good, w, tot = score(
                    r.observations, r.catalog_index, r.position, r.sigma, truth, s_true
                )
                ok += good
                wrong += w
                total += tot
            print(
                f"| 10^{round(np.log10(n))} | {sigma:g} | {np.mean(lam_pred):.3g} | "
                f"{np.mean(lam_meas):.3g} | {np.mean(any_pred):.3f} | {np.mean(any_meas):.3f} | "
                f"{ok / frames:.1%} | {wrong / max(1, total):.2%} | {_ms(np.median(lat))} |"
            )
            sys.stdout.flush()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=200, help="frames for the invariant pipeline")
    parser.add_argument(
        "--conventional-frames", type=int, default=10, help="of those, also conventional"
    )
    parser.add_argument("--budget", type=float, default=2.0, help="conventional seconds a frame")
    parser.add_argument("--sigma", type=float, default=1e-4, help="bearing noise, rad")
    parser.add_argument(
        "--small-sizes",
        type=int,
        nargs="*",
        default=[3, 4],
        help="log10 N of extra side-by-side runs (conventional's combinatorics)",
    )
    parser.add_argument("--stat-sizes", type=int, nargs="+", default=[3, 4, 5, 6])
    parser.add_argument("--stat-sigmas", type=float, nargs="+", default=[1e-5, 1e-4, 1e-3])
    parser.add_argument("--stat-frames", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    print("Identify-and-locate: invariant pipeline vs conventional hypothesise-and-validate.\n")
    print(f"Machine: {machine()}")
    print(f"Command: python benchmarks/bench_identify.py {' '.join(sys.argv[1:])}".rstrip())
    latency_table(10**5, args.frames, args.conventional_frames, args.budget, args.sigma, rng)
    for e in args.small_sizes:
        latency_table(
            10**e, args.conventional_frames, args.conventional_frames, args.budget, args.sigma, rng
        )
    lookalike_table([10**e for e in args.stat_sizes], args.stat_sigmas, args.stat_frames, rng)


if __name__ == "__main__":
    main()
