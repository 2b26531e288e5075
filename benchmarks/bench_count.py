"""Speed of ``viewinv count``: seconds against d, and against naive baselines.

Run:  python benchmarks/bench_count.py [--naive-limit 60] [--only many-unknowns|line|large]

Every measurement runs in a fresh Python process, so no cache (sympy's, or
the engine's model cache) carries over between rows.  Reported:

* ``viewinv count line --points d`` for d = 1, 10, 100, 1000: the engine's
  own ``seconds`` (scenario to certificate) and the whole command's wall time
  (interpreter start and imports included);
* ``viewinv count fixed-camera-unknown-attitude --points 10``;
* the naive approach, side by side: build the same closure matrix with
  symbolic entries and call ``sympy.Matrix.rank`` on it, for d = 1, 2, ...
  until one run exceeds the limit; the ratio is taken at the largest d the
  naive rank finishes;
* many unknowns (issue 8): ``viewinv count`` on the 8-unknown uncalibrated
  fixed camera (``benchmarks/uncalibrated-camera.toml``) and the 8-unknown
  plane homography (``benchmarks/plane-homography.toml``) for d = 1..6, and
  the unknown-attitude preset for d = 1..10, each beside a naive first-order
  bound computed in its own fresh process in the same run: sympy derivatives
  of the measurements, the full Jacobian of d points over points and
  unknowns evaluated at a random point by exact substitution, reduced mod
  2**61 - 1, and ``rank J - rank J_c`` (the dimension of the measurements'
  image minus that of the unknowns' orbit).  The naive bound is timed from
  the loaded scenario to its value; the ratio is engine seconds / naive
  seconds (with the search, and without it: ``--no-search``, the closure, the
  cross-check and the candidates only);
* large models (issue 16): ``viewinv count FILE --points d --no-search`` on
  the coplanar conics through a homography (``examples/crater-pairs.toml``,
  d = 1..6) and the small dense model (``benchmarks/dense-small.toml``,
  d = 1..4), with the closure's method and the degree of its series.
"""

import argparse
import json
import os
import platform
import subprocess
import sys

import numpy
import sympy
from _common import viewinv_json

NAIVE = r"""
import sys, time, json
import sympy
from viewinv.symbolic import count_invariants, get_preset
from viewinv.symbolic.count import instance_derivations
d = int(sys.argv[1])
result = count_invariants(get_preset("line"), d, second_method=False)
variables, ders = instance_derivations(result)
M = sympy.Matrix([[coeffs.get(v, 0) for _, coeffs in ders] for v in variables])
start = time.perf_counter()
rank = M.rank()
print(json.dumps({"rank": int(rank), "seconds": time.perf_counter() - start}))
"""


FIRST_ORDER = r"""
import json, random, sys, time
import flint, sympy
from viewinv.commands.count import resolve
P = 2**61 - 1
scenario = resolve(sys.argv[1])
d = int(sys.argv[2])
start = time.perf_counter()
(view,) = scenario.views
gens = scenario.coordinates + view.unknowns
derivs = [[sympy.diff(m, v) for v in gens] for m in view.measurements]
rng = random.Random(7)
c = {a: sympy.Integer(rng.randrange(1, P)) for a in view.unknowns}
n, k = len(scenario.coordinates), len(view.unknowns)
rows = []
for i in range(d):
    values = dict(c)
    values.update({x: sympy.Integer(rng.randrange(1, P)) for x in scenario.coordinates})
    for row in derivs:
        vals = [sympy.Rational(e.xreplace(values)) for e in row]
        vals = [int(v.p) * pow(int(v.q), -1, P) % P for v in vals]
        full = [0] * (n * d + k)
        full[n * i : n * i + n] = vals[:n]
        full[n * d :] = vals[n:]
        rows.append(full)
def rank(rs, cols):
    if not rs or not cols:
        return 0
    return flint.nmod_mat(len(rs), len(cols), [r[j] for r in rs for j in cols], P).rank()
bound = rank(rows, range(n * d + k)) - rank(rows, range(n * d, n * d + k))
print(json.dumps({"bound": bound, "seconds": time.perf_counter() - start}))
"""


def _first_order(target: str, d: int) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", FIRST_ORDER, target, str(d)],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return json.loads(out)


def many_unknowns() -> None:
    """The issue-8 table: many unknowns, beside the naive first-order bound."""
    here = os.path.dirname(os.path.abspath(__file__))
    models = [
        ("uncalibrated camera (8 unknowns)", os.path.join(here, "uncalibrated-camera.toml"), 6),
        ("plane homography (8 unknowns)", os.path.join(here, "plane-homography.toml"), 6),
        ("fixed-camera-unknown-attitude (3)", "fixed-camera-unknown-attitude", 10),
    ]
    print(
        "| model | d | count | certified | method | engine s | command wall s | naive bound | "
        "naive s | ratio | engine s, --no-search | ratio, --no-search |"
    )
    print("|---|---:|---:|:---:|---|---:|---:|---:|---:|---:|---:|---:|")
    for label, target, top in models:
        for d in range(1, top + 1):
            secs, wall, data = _count(target, d)
            bare, _, _ = _count(target, d, "--no-search")
            naive = _first_order(target, d)
            print(
                f"| {label} | {d} | {data['count']} | {data['certified']} | {data['method']} | "
                f"{secs:.3f} | {wall:.2f} | {naive['bound']} | {naive['seconds']:.3f} | "
                f"{secs / naive['seconds']:.2g}x | {bare:.3f} | {bare / naive['seconds']:.2g}x |"
            )
    _, wall, _ = _count("fixed-camera", 1)
    print(
        f"\nstart-up: `viewinv count fixed-camera --points 1` (a trivial model) takes {wall:.2f} s "
        "of command wall time in the same run (interpreter and imports)"
    )


def large_models() -> None:
    """Issue 16: models whose templates are too large to expand, counted on jets (``--no-search``)."""
    here = os.path.dirname(os.path.abspath(__file__))
    models = [
        (
            "crater pairs (5 coordinates, 8 unknowns)",
            os.path.join(here, "..", "examples", "crater-pairs.toml"),
            6,
        ),
        ("small dense model (1 unknown)", os.path.join(here, "dense-small.toml"), 4),
    ]
    print(
        "| model | d | upper bound | certified | method | series degree | engine s | "
        "command wall s |"
    )
    print("|---|---:|---:|:---:|---|---:|---:|---:|")
    for label, target, top in models:
        for d in range(1, top + 1):
            secs, wall, data = _count(target, d, "--no-search")
            print(
                f"| {label} | {d} | {data['upper_bound']} | {data['certified']} | "
                f"{data['method']} | {data['closure']['series_order']} | {secs:.3f} | {wall:.2f} |"
            )


def _count(preset: str, d: int, *extra: str) -> tuple[float, float, dict]:
    data, wall = viewinv_json("count", preset, "--points", str(d), *extra)
    return data["seconds"], wall, data


def _naive(d: int, limit: float) -> dict | None:
    try:
        out = subprocess.run(
            [sys.executable, "-c", NAIVE, str(d)],
            check=True,
            capture_output=True,
            text=True,
            timeout=limit + 30,  # building the matrix is not timed; the rank is
        ).stdout
    except subprocess.TimeoutExpired:
        return None
    data = json.loads(out)
    return data if data["seconds"] <= limit else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--naive-limit", type=float, default=60.0, help="seconds (default 60)")
    parser.add_argument(
        "--only", choices=("line", "many-unknowns", "large"), help="run one of the tables"
    )
    args = parser.parse_args()

    print(
        f"machine: {platform.platform()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"sympy {sympy.__version__}, numpy {numpy.__version__}"
    )
    print(
        "command: python benchmarks/bench_count.py"
        + (f" --only {args.only}" if args.only else "")
        + "\n"
    )
    if args.only in (None, "large"):
        large_models()
        print()
    if args.only in (None, "many-unknowns"):
        many_unknowns()
        print()
    if args.only in ("many-unknowns", "large"):
        return

    print("| scenario | d | count | certified | engine s | command wall s |")
    print("|---|---:|---:|:---:|---:|---:|")
    engine_at = {}
    for d in (1, 10, 100, 1000):
        secs, wall, data = _count("line", d)
        engine_at[d] = secs
        print(f"| line | {d} | {data['count']} | {data['certified']} | {secs:.3f} | {wall:.2f} |")
    secs, wall, data = _count("fixed-camera-unknown-attitude", 10)
    print(
        f"| fixed-camera-unknown-attitude | 10 | {data['count']} | {data['certified']} | {secs:.3f} | {wall:.2f} |"
    )

    print(
        f"\nnaive: sympy Matrix.rank on the symbolic line closure matrix (limit {args.naive_limit:.0f} s)\n"
    )
    print("| d | matrix | naive rank s | rank | engine s (same d) | ratio |")
    print("|---:|---|---:|---:|---:|---:|")

    def row(d: int) -> bool:
        naive = _naive(d, args.naive_limit)
        if naive is None:
            print(f"| {d} | {3 * d + 1} rows | > {args.naive_limit:.0f} | - | | |")
            return False
        secs, _, _ = _count("line", d)
        print(
            f"| {d} | {3 * d + 1} rows | {naive['seconds']:.3f} | {naive['rank']} | {secs:.3f} | "
            f"{naive['seconds'] / secs:.2g}x |"
        )
        return True

    ok, d = 0, 1
    while row(d):
        ok, d = d, d + 1 if d < 4 else d * 2
    # Narrow down the largest d the naive rank finishes within the limit (two bisection steps).
    bad = d
    for _ in range(2):
        mid = (ok + bad) // 2
        if mid in (ok, bad):
            break
        if row(mid):
            ok = mid
        else:
            bad = mid
    print(f"\nlargest d the naive rank finished within {args.naive_limit:.0f} s: {ok}")


if __name__ == "__main__":
    main()
