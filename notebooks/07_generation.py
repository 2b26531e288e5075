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
# # Are these *all* the invariants? Generation of the invariant field
#
# `viewinv invariants` proves a set of invariants independent and as large as
# the certified count: a *transcendence basis* of the field $K$ of view
# invariants. Every invariant is then *algebraic* over the set, but not always
# a *rational function* of it (the paper's Sec. II.A). This notebook shows the
# two answers viewinv proves:
#
# * on the line (the paper's case), the clocking angles generate $K$: every
#   catalog coordinate is a rational function of them and of kept coordinates,
#   so $\mathbb{Q}(p)$ is purely transcendental over their field;
# * for a camera at a known place with an unknown attitude, the squared
#   cotangents of the angles between lines of sight do **not** generate: the
#   product $\cos a_{12} \cos a_{13} \cos a_{23}$ is an invariant outside their
#   field (its square is, its sign is not), and two catalogs show it; with it
#   added, generation is certified on a cross-section (a degree count against
#   the four rotations by $\pi$ about the axes);
#
# and a user's expression tested and rewritten in the generators.

# %%
from fractions import Fraction

import matplotlib.pyplot as plt

from viewinv.symbolic import get_preset
from viewinv.symbolic.invariants import find_invariants
from viewinv.symbolic.membership import express

# %% [markdown]
# ## The line: rational coordinates
#
# With $I_1[i] = x_i / y_i$ (the clocking angle of point $i$, Eq. 24), each
# $x_i$ is $I_1[i]\, y_i$: the catalog is a rational function of the set and of
# the kept coordinates $y_i, z_i$. That is the certificate of `generates: true`.

# %%
line = find_invariants(get_preset("line"), 3)
g = line.generation
print(g.generates, g.method)
for coordinate, expression in g.rewriting.solved:
    print(f"  {coordinate} = {expression}")
print("kept:", ", ".join(map(str, g.rewriting.kept)))

# %% [markdown]
# ## Unknown attitude: the squared cotangents do not generate
#
# The search finds $\cot^2 a_{ij}$ on the pairs (1,2), (1,3), (2,3). Their
# field misses the triangle product: its square
# $\prod \cos^2 a_{ij} = \prod \cot^2 a_{ij} / (1 + \cot^2 a_{ij})$ is a
# rational function of them that is not a square there (its irreducible
# factors have odd exponents), so it has no square root in their field.
# Flipping one point through the camera centre does **not** show it (a line of
# sight is a direction up to sign, so that catalog has the same image); two
# catalogs differing in the third point do.

# %%
d = 3
att = find_invariants(get_preset("fixed-camera-unknown-attitude"), d)
ga = att.generation
print("basis generates:", ga.basis_generates, "  whole set:", ga.generates)
(w,) = ga.witnesses
print("added:", w.invariant, "on", w.points, ":", w.catalog)
print("its square in the basis:", w.square)
print("catalog A:", w.catalog_a, "  catalog B:", w.catalog_b)
print("set values (equal at both):", [str(v) for v in w.set_values])
print(f"{w.invariant}: {w.value_a} at A, {w.value_b} at B")
print("reason:", ga.reason)


# %%
def dot(a, b):
    return sum(x * y for x, y in zip(a, b, strict=True))


def cos2(a, b):
    return Fraction(dot(a, b) ** 2, dot(a, a) * dot(b, b))


pairs = [(0, 1), (0, 2), (1, 2)]
fig, ax = plt.subplots(figsize=(5, 3))
for label, cat in (("A", w.catalog_a), ("B", w.catalog_b)):
    ax.plot(
        [f"cos² a{i + 1}{j + 1}" for i, j in pairs],
        [float(cos2(cat[i], cat[j])) for i, j in pairs],
        "o-" if label == "A" else "x--",
        label=f"catalog {label}",
    )
ax.set_title("the same squared cosines, opposite triangle products")
ax.legend()
plt.show()

# %% [markdown]
# ## The triangle completes them: generation on a cross-section
#
# On the cross-section $b_1 = (0, 0, 1)$, $b_2 = (0, y_2, 1)$,
# $b_3 = (x_3, y_3, 1)$, every free coordinate is a polynomial in $y_2$ and
# $x_3$ over the set's field, and $y_2^2$, $x_3^2$ are in it: the degree of
# $\mathbb{Q}(z)$ over the set's field is at most 4. Four sign changes of the
# coordinates (rotations by $\pi$ about the axes, with a map of the Cayley
# parameters that keeps every measurement, proven exactly) fix every invariant
# there, so the degree over the invariants is at least 4: the set generates.
# The same relations rewrite $\cos^2 a_{23}$ in the set.

# %%
sec = ga.section
print(ga.generates, ga.method, "degree bound", sec.degree_bound)
for r in sec.relations:
    print(f"  {r.coordinate}{'**2' if r.power == 2 else ''} = {str(r.value)[:70]}...")
for e in sec.equivalences:
    print("  signs", dict(e.signs), "unknowns", dict(e.unknowns))
cos23 = "(x_2*x_3 + y_2*y_3 + z_2*z_3)**2/((x_2**2 + y_2**2 + z_2**2)*(x_3**2 + y_3**2 + z_3**2))"
m23 = express(cos23, att.count.model, d, ga, max_degree=4)
print("cos^2 a23 in the set:", m23.rewritten)
assert ga.generates is True and sec.degree_bound == len(sec.equivalences) == 4
assert m23.rewritten is not None

# %% [markdown]
# ## Your own set-up: the search's basis can miss an invariant
#
# Points of a plane seen under an unknown rotation (the Cayley parameter $c$
# makes the measurements rational; the same file is
# `examples/plane-rotation.toml`). The search reaches the count $2d - 1$ with
# the squared lengths and the dot products. They do not generate: a reflection
# keeps them and changes the sign of the determinant $x_1 y_2 - x_2 y_1$, which
# the search's own ansatz had proposed and not needed. viewinv proves it,
# shows the sign change on a cross-section that keeps the set and changes the
# determinant, adds it, and certifies the larger set.

# %%
import tomllib

from viewinv.symbolic.scenario import scenario_from_dict

ROTATION = """
name = "points of a plane under an unknown rotation"
coordinates = ["x", "y"]
points = 2

[[view]]
unknowns = ["c"]
measurements = ["((1 - c**2)*x - 2*c*y)/(1 + c**2)", "(2*c*x + (1 - c**2)*y)/(1 + c**2)"]
"""
plane = scenario_from_dict(tomllib.loads(ROTATION), "the notebook's set-up")
rot = find_invariants(plane, 2)
gr = rot.generation
print("basis:", [c.catalog for c in rot.invariants])
print("basis generates:", gr.basis_generates, "  whole set:", gr.generates, f"({gr.method})")
for wr in gr.witnesses:
    print("added:", wr.invariant, "on", wr.points, ":", wr.catalog, "; sign change of", wr.signs)
    print("   catalogs", wr.catalog_a, "and", wr.catalog_b, ":", wr.value_a, "vs", wr.value_b)
assert gr.generates is True and gr.basis_generates is False

# %% [markdown]
# ## A user's expression: invariant? measured how? written how?
#
# `viewinv invariants line --express EXPR` does this from the command line.

# %%
for text in ["x_1/y_1", "(x_1*y_2 - x_2*y_1)/(y_1*y_2)", "x_1"]:
    m = express(text, line.count.model, 3, g, max_degree=4)
    print(f"{text:<32} invariant: {m.invariant}; measured {m.measured}; in the set: {m.rewritten}")
    if m.invariant is False:
        print("   witness:", m.reason, dict(m.point), "->", m.derivation_value)

# %%
two = express("(x_1*y_2 - x_2*y_1)/(y_1*y_2)", line.count.model, 3, g, max_degree=4)
assert g.generates is True and two.rewritten == "I1[1] - I1[2]"
assert ga.basis_generates is False and w.value_a == -w.value_b != 0
assert all(
    cos2(w.catalog_a[i], w.catalog_a[j]) == cos2(w.catalog_b[i], w.catalog_b[j]) for i, j in pairs
)
print("line: generated by the clocking angles; unknown attitude: the cotangents miss a sign")
