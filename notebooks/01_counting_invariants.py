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
# # Counting view invariants with Lie brackets
#
# A *view invariant* is a quantity that can be computed both from the catalog
# (the 3-D points) and from one image alone, whatever the observer's position.
# Sec. III.B of the paper counts them without writing any down: a function of
# the image that does not depend on the observer is killed by every
# derivation that fixes the image and by every derivation that fixes the
# catalog, and by all their Lie brackets. The more independent derivations
# we find, the fewer invariants can exist (Eqs. 15-20):
#
# $$ n \le \underbrace{(3d + 1)}_{\text{variables}} - \operatorname{rank}(\text{Lie algebra}). $$
#
# This notebook builds those derivations with viewinv's own symbolic engine,
# brackets them, and tabulates the count for the line and for observers that
# are *not* on a line.

# %%
import os

import matplotlib.pyplot as plt
import sympy

from viewinv.symbolic import (
    Derivation,
    build_model,
    count_invariants,
    d_by,
    get_preset,
    lie_closure,
    viewpoint_determinant,
)

FAST = os.environ.get("VIEWINV_FAST") == "1"
MAX_POINTS = 3 if FAST else 6

# %% [markdown]
# ## The derivations of Eq. (17), by hand
#
# One point $p = (x, y, z)$, the observer at $r$ on the $z$ axis. The image
# coordinates are $u = x/(z - r)$ and $v = y/(z - r)$ (Eq. 4 with a unit
# camera). $D$ scales $p - r k$ about the observer, so it leaves the image
# unchanged; $d/dr$ leaves the catalog unchanged.

# %%
x, y, z, r = sympy.symbols("x y z r")
D = Derivation({x: x, y: y, z: z - r}, name="D")
d_dr = d_by(r)
u, v = x / (z - r), y / (z - r)
print("D(u) =", D(u), "  D(v) =", D(v))
print("d/dr(x, y, z) =", [d_dr(c) for c in (x, y, z)])

# %% [markdown]
# Neither alone says much, but their bracket is a new derivation, $d/dz$, and
# subtracting it from $D$ leaves the pure scaling $x\,d/dx + y\,d/dy$: the
# $2d + 1$ derivations of Eq. (18).

# %%
bracket = D.bracket(d_dr)
scaling = D - bracket.scale(z - r)
print("[D, d/dr] =", bracket)
print("D - (z - r)[D, d/dr] =", scaling)

# %% [markdown]
# Whatever survives all of them can depend on $x$ and $y$ only through their
# ratio, and not on $z$ or $r$: that is the clocking angle, $\tan\theta = -x/y$
# (Eq. 24), one invariant per point.

# %%
tan_theta = -x / y
killed = {str(der): der(tan_theta) for der in (D, d_dr, bracket, scaling)}
print(killed)
assert all(value == 0 for value in killed.values())

# %% [markdown]
# ## The same, automatically: the Lie closure
#
# `build_model` turns the `line` preset (observer on the $z$ axis, unknown
# $r$) into one-point templates; `lie_closure` brackets them until the rank
# stops growing and computes that rank exactly, modulo a large prime, at an
# explicit point. Each step shows whether the new derivation raised the rank.

# %%
model = build_model(get_preset("line"))
closure = lie_closure(model, 3)
for step in closure.steps:
    print(f"{step.name:<22} rank {step.rank_after}   {'kept' if step.kept else 'dependent'}")
print(
    "variables:",
    closure.n_variables,
    " rank:",
    closure.rank,
    " => at most",
    closure.n_variables - closure.rank,
    "invariants for d = 3",
)

# %% [markdown]
# ## A rank table: the line against observers off a line
#
# `count_invariants` runs the closure and also proves a lower bound from the
# clocking angle, so each count is *certified* when the bounds meet. The
# presets: on a line (the paper's case); three known viewpoints on a line;
# three known viewpoints that are not colinear; a free observer.

# %%
presets = ["line", "three-views-colinear", "three-views", "free-observer"]
table = {}
print(f"{'scenario':<22}{'d':>3}{'vars':>6}{'1st-order':>11}{'closure':>9}{'count':>7}  certified")
for name in presets:
    for d in range(1, MAX_POINTS + 1):
        res = count_invariants(get_preset(name), points=d, second_method=False)
        table[name, d] = res
        c = res.closure
        print(
            f"{name:<22}{d:>3}{c.n_variables:>6}{c.first_order_rank:>11}{c.rank:>9}"
            f"{res.count:>7}  {res.certified}"
        )

# %%
fig, ax = plt.subplots(figsize=(5.5, 3.5))
ds = list(range(1, MAX_POINTS + 1))
for i, (name, marker) in enumerate(zip(presets, "osv^", strict=True)):
    shift = 0.08 * (i % 2) - 0.04  # the curves coincide in pairs; nudge them apart
    ax.plot(
        [d + shift for d in ds],
        [table[name, d].count for d in ds],
        marker=marker,
        ls="-" if i % 2 == 0 else "--",
        label=name,
    )
ax.set_xlabel("points d")
ax.set_ylabel("view invariants (certified)")
ax.set_title("Only colinear viewpoints leave invariants")
ax.legend()
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Finding the invariant, not only counting it
#
# The count says *how many* invariants there are.  `find_invariants` (the
# command `viewinv invariants`) also says *which*: it searches rational
# functions of the measurements whose value does not depend on the observer's
# position, proves each one exactly (the measured form with the camera model
# substituted minus the catalog form reduces to zero) and checks that their
# copies are independent.  For the line it finds the paper's clocking angle,
# Eq. 24 from the catalog and Eq. 27 from the image, with no hint given.

# %%
from viewinv.symbolic.invariants import find_invariants

found = find_invariants(get_preset("line"), 4)
for row in found.rows():
    print(f"{row['name']}: catalog {row['catalog']}   measured {row['measured'][0]}")
print("count", found.count.upper_bound, "certified:", found.certified)
assert [(r["catalog"], r["measured"]) for r in found.rows()] == [("x_1/y_1", ["m1_1/m2_1"])]
assert found.certified

# %% [markdown]
# ## Projective models: the cross-ratio from nothing
#
# Beyond the paper, view-invariant research uses projective models.  Four
# points on a line seen through an unknown projective map of the line,
# $m = (a x + b)/(c x + 1)$, have one invariant, the cross-ratio; no single
# point and no pair or triple has one.  The count says so (the bound is
# $\max(d - 3, 0)$), and the search, given no candidate, widens to four
# points per invariant by itself and finds the cross-ratio.

# %%
import time

from viewinv.symbolic import scenario_from_dict

projective_line = scenario_from_dict(
    {
        "name": "colinear points, unknown projective map of their line",
        "coordinates": ["x"],
        "view": [{"unknowns": ["a", "b", "c"], "measurements": ["(a*x + b)/(c*x + 1)"]}],
    },
    "projective-line.toml",
)
found = find_invariants(projective_line, 5)
for row in found.rows():
    print(f"{row['name']} on points {row['points']}: catalog {row['catalog']}")
print("count", found.count.upper_bound, "certified:", found.certified)
print("search:", found.count.search.reach_text())
assert found.certified and found.count.upper_bound == 2
assert found.rows()[0]["points"] == [1, 2, 3, 4]

# %% [markdown]
# The second proposer, *normalization*, shows where the cross-ratio comes
# from.  Fixing the first three points to $\infty$, $0$ and $1$ (the
# standard projective frame: one linear solve per sample, since the model is
# linear-fractional in $x$) uses up the three unknowns; the fourth point's
# coordinate there is an invariant, and its measured form is found by a
# *linear* interpolation, then proven exactly like every other candidate.

# %%
from viewinv.symbolic.lower import prove_invariance
from viewinv.symbolic.normalize import choose_section, normalized_forms
from viewinv.symbolic.search import normalized_candidates

model = build_model(projective_line)
section, _ = choose_section(model, 4)
print("frame of points 1-3 (t_1 : t_0):", section.targets[:3])
forms, limit, degree, unknowns = normalized_forms(
    model, section, max_degree=4, max_unknowns=4000, deadline=time.process_time() + 60
)
(cross_ratio,) = normalized_candidates(model, 4, forms)
print("normalized 4th point:", cross_ratio.text()[0], " degree (per point, total):", degree)
print("proven:", all(p.holds for p in prove_invariance(cross_ratio, model)))
assert all(p.holds for p in prove_invariance(cross_ratio, model))

# %% [markdown]
# Five coplanar points through an unknown homography (8 unknowns) work the
# same way, with two cross-ratios per fifth point; the full run (not the fast
# one used by the tests) finds them, as ratios of products of 3x3 brackets.

# %%
if not FAST:
    homography = scenario_from_dict(
        {
            "name": "coplanar points, unknown homography",
            "coordinates": ["x", "y"],
            "view": [
                {
                    "unknowns": ["h11", "h12", "h13", "h21", "h22", "h23", "h31", "h32"],
                    "measurements": [
                        "(h11*x + h12*y + h13)/(h31*x + h32*y + 1)",
                        "(h21*x + h22*y + h23)/(h31*x + h32*y + 1)",
                    ],
                }
            ],
        },
        "homography.toml",
    )
    plane = find_invariants(homography, 5)
    print(plane.rows()[0]["catalog"])
    print("count", plane.count.upper_bound, "certified:", plane.certified)
    assert plane.certified and plane.count.upper_bound == 2

# %% [markdown]
# ## Why non-colinear viewpoints kill everything (Sec. III.C)
#
# From three viewpoints $q, q', q''$ each point gets three scalings, one about
# each viewpoint. They span all of $d/dx, d/dy, d/dz$ exactly where the
# determinant of $p - q, p - q', p - q''$ is non-zero. viewinv factors it as
# $(p - q)\cdot\big((q' - q) \times (q'' - q)\big)$, which vanishes identically
# only when the viewpoints are colinear.

# %%
general = viewpoint_determinant()
print("identity det = (p - q).((q' - q) x (q'' - q)) holds:", general.identity_holds)
for label, views in [
    ("the preset's three views", ((0, 0, 0), (1, 0, 2), (0, 3, 1))),
    ("three views on the z axis", ((0, 0, 0), (0, 0, 1), (0, 0, 3))),
]:
    det = viewpoint_determinant(*views)
    print(f"{label:<27} det = {det.factored}   identically zero: {det.vanishes_identically}")
colinear = viewpoint_determinant((0, 0, 0), (0, 0, 1), (0, 0, 3))

# %%
for d in ds:
    assert table["line", d].count == d and table["line", d].certified
    assert table["three-views-colinear", d].count == d
    assert table["three-views", d].count == 0 and table["free-observer", d].count == 0
assert general.identity_holds and colinear.vanishes_identically
assert not general.vanishes_identically
print("line: d invariants; off a line: none -- as in Eq. (20) and Sec. III.C")
