"""What the shared argument checks cost: next to the inline checks they replaced, and per frame.

The validation layer (``numeric/_validate.py``) replaced inline expressions
such as ``np.isfinite(n_sigma) and n_sigma > 0``.  This script times, in one
run and side by side, each shared check against the expression it replaced,
and the checks of one :func:`~viewinv.numeric.identify_and_locate` call
against the call itself on a small frame (a train scene, 40 beacons), where a
fixed cost per call would show most.

Run: ``python benchmarks/bench_validate.py [--repeat 20000]``.
"""

import argparse
import timeit

import numpy as np
from _common import machine

from viewinv.applications.scenes import train_scene
from viewinv.numeric import identify_and_locate, prepare_catalog
from viewinv.numeric._validate import (
    as_bool,
    as_integer,
    as_positive,
    as_prior,
    as_probability,
    as_real,
)

SIGMAS = np.full(8, 2e-4)


def _inline_positive(x):
    return np.isfinite(x) and x > 0


def _inline_count(x):
    return not (isinstance(x, bool) or not isinstance(x, (int, np.integer)) or x < 1)


def _inline_probability(x):
    return np.isfinite(x) and 0 < x <= 1


def _inline_per_entry(a):
    x = np.broadcast_to(np.asarray(a, dtype=np.float64), (8,))
    return np.flatnonzero(~(np.isfinite(x) & (x > 0))).size == 0


def _inline_prior(p):
    value, spread = (float(x) for x in p)
    return np.isfinite(value) and np.isfinite(spread) and spread > 0


PAIRS = [
    ("positive scalar", lambda: as_real(5.0, "n_sigma", positive=True), lambda: _inline_positive(5.0)),
    ("count", lambda: as_integer(2, "min_matches", minimum=1), lambda: _inline_count(2)),
    ("probability", lambda: as_probability(1e-3, "p"), lambda: _inline_probability(1e-3)),
    ("prior", lambda: as_prior((3.0, 1.0)), lambda: _inline_prior((3.0, 1.0))),
    ("flag", lambda: as_bool(True, "signed"), lambda: isinstance(True, bool)),
    (
        "sigma per bearing (8)",
        lambda: as_positive(SIGMAS, "sigma", (8,), per="bearing", at="bearing"),
        lambda: _inline_per_entry(SIGMAS),
    ),
]  # fmt: skip


def _per_call(f, repeat: int) -> float:
    """Best of five of the mean seconds per call over ``repeat`` calls."""
    return min(timeit.repeat(f, number=repeat, repeat=5)) / repeat


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20000)
    args = parser.parse_args()
    print(machine())
    print()
    print("| check | shared us | inline us | ratio |")
    print("|---|---:|---:|---:|")
    shared_total = 0.0
    for name, shared, inline in PAIRS:
        t_shared, t_inline = _per_call(shared, args.repeat), _per_call(inline, args.repeat)
        shared_total += t_shared
        print(
            f"| {name} | {1e6 * t_shared:.2f} | {1e6 * t_inline:.2f} | {t_shared / t_inline:.1f}x |"
        )
    scene = train_scene(position=300.0, seed=1)
    catalog = prepare_catalog(scene.catalog, scene.line)
    frame = lambda: identify_and_locate(scene.bearings, catalog, sigma=scene.sigma)  # noqa: E731
    t_frame = _per_call(frame, max(1, args.repeat // 100))
    print()
    print(
        f"identify_and_locate, train frame of {len(scene.bearings)} bearings: "
        f"{1e6 * t_frame:.0f} us; the checks above together {1e6 * shared_total:.1f} us "
        f"({100 * shared_total / t_frame:.2f} % of the frame)"
    )


if __name__ == "__main__":
    main()
