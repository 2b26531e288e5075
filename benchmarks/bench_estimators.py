"""Accuracy of the position estimators against the Cramer-Rao bound, by Monte Carlo.

Target (issue, item 5): over at least 10^4 trials, RMSE / sqrt(CRB) for the
DLT (Eq. 35) and for the maximum-likelihood refinement (target <= 1.05 for the
refined one), the bias, and whether the reported sigma matches the actual
error (normalised estimation error squared, NEES, near 1).

Each row is one geometry (fixed points, observer at s = 0 on a tilted line)
and one noise level.  Every trial draws fresh bearing noise: isotropic
Gaussian in the tangent plane of each true unit bearing, sigma per axis.  All
trials of a row are solved in one batched call per estimator.  "DLT, weighted"
is the DLT re-run once with weights 1 / (sigma D_i)^2, D_i the distances from
the first DLT estimate.

Statistical resolution: with T trials the relative standard error of an RMSE
is about 1 / sqrt(2 T) (0.7 % for T = 10^4), that of a mean NEES sqrt(2 / T)
(1.4 %), and a bias is resolved to about CRB / sqrt(T) (0.01 CRB).

Run: ``python benchmarks/bench_estimators.py [--trials 10000] [--seed 1]``.
"""

import argparse
import time

import numpy as np
from _common import machine

from viewinv.numeric import Line, dlt_position, position_crb, refine_position

LINE = Line(origin=(100.0, -40.0, 2.0), direction=(0.6, 0.8, 0.05))


def scene(d: int, rng: np.random.Generator) -> np.ndarray:
    """d points 5-60 m from the line, within 150 m of the observer along it (world frame)."""
    rho = rng.uniform(5.0, 60.0, d)
    phi = rng.uniform(0.0, 2 * np.pi, d)
    z = rng.uniform(-150.0, 150.0, d)
    return LINE.from_line_frame(np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1))


def noisy_bearings(points: np.ndarray, s: float, sigma: float, trials: int, rng) -> np.ndarray:
    """(trials, d, 3) unit bearings plus isotropic tangent-plane noise of sigma per axis."""
    u = points - LINE.point_at(s)
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    n = rng.normal(scale=sigma, size=(trials, *u.shape))
    n -= np.sum(n * u, axis=-1, keepdims=True) * u
    return u + n


def stats(estimate: np.ndarray, s: float, crb: float) -> tuple[float, float]:
    err = estimate - s
    return float(np.sqrt(np.mean(err**2)) / crb), float(np.mean(err) / crb)


def run_row(d: int, sigma: float, trials: int, rng) -> dict:
    points = scene(d, rng)
    s = 0.0
    crb = position_crb(points, s, sigma, LINE)
    bearings = noisy_bearings(points, s, sigma, trials, rng)
    t0 = time.perf_counter()
    s_dlt = dlt_position(bearings, points, LINE)
    t_dlt = time.perf_counter() - t0
    D = np.linalg.norm(points - LINE.point_at(s_dlt)[:, np.newaxis, :], axis=-1)
    s_wdlt = dlt_position(bearings, points, LINE, weights=1.0 / (sigma * D) ** 2)
    t0 = time.perf_counter()
    est = refine_position(bearings, points, LINE, sigma)
    t_ml = time.perf_counter() - t0
    err = est.position - s
    return {
        "d": d,
        "sigma": sigma,
        "crb": crb,
        "dlt": stats(s_dlt, s, crb),
        "wdlt": stats(s_wdlt, s, crb),
        "ml": stats(est.position, s, crb),
        "nees": float(np.mean((err / est.sigma) ** 2)),
        "sigma_ratio": float(np.median(est.sigma) / crb),
        "converged": float(np.mean(est.converged)),
        "iterations": float(np.mean(est.iterations)),
        "t_dlt": t_dlt / trials,
        "t_ml": t_ml / trials,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    rows = [run_row(d, sigma, args.trials, rng) for d in (1, 3, 10) for sigma in (1e-4, 1e-3, 1e-2)]
    print(f"Machine: {machine()}")
    print(f"Trials per row: {args.trials}, seed {args.seed}; observer at s = 0, {LINE}\n")
    print(
        "| d | sigma (rad) | CRB (m) | RMSE/CRB DLT | RMSE/CRB DLT weighted | RMSE/CRB refined "
        "| bias/CRB DLT | bias/CRB refined | NEES refined | median sigma/CRB | converged "
        "| GN iterations | us/trial DLT | us/trial refined |"
    )
    print("|" + "---:|" * 14)
    for r in rows:
        print(
            f"| {r['d']} | {r['sigma']:.0e} | {r['crb']:.3g} | {r['dlt'][0]:.3f} "
            f"| {r['wdlt'][0]:.3f} | {r['ml'][0]:.3f} | {r['dlt'][1]:+.3f} | {r['ml'][1]:+.3f} "
            f"| {r['nees']:.3f} | {r['sigma_ratio']:.3f} | {r['converged']:.4f} "
            f"| {r['iterations']:.1f} | {r['t_dlt'] * 1e6:.2f} | {r['t_ml'] * 1e6:.1f} |"
        )


if __name__ == "__main__":
    main()
