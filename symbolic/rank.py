r"""Exact ranks: at an explicit point modulo a recorded prime, and over the fraction field.

Why evaluation at a point.  The rank of a matrix :math:`M(v)` of rational
functions at one point :math:`a` (where no denominator vanishes) is at most
its generic rank: a non-zero minor at :math:`a` is a minor that is not the
zero rational function.  Reducing modulo a prime :math:`p` can only lose
rank further (a minor non-zero mod :math:`p` is non-zero over
:math:`\mathbb{Z}_{(p)}`).  So the rank of :math:`M(a) \bmod p`, computed
exactly with python-flint's ``nmod_mat``, is a *certified lower bound* of the
generic rank, whatever the point and the prime; a random point makes it equal
to the generic rank with overwhelming probability (Schwartz-Zippel).  No
floating point and no zero-testing of symbolic entries is involved (sympy's
``Matrix.rank`` on symbolic entries can return a wrong rank).

Why a block structure.  The matrices of the engine have one block of rows per
catalog point plus the rows of the shared unknowns; columns are either
*local* (non-zero in one point's rows only) or *global*.  With
:math:`W_i` a basis of the left null space of point :math:`i`'s local block,

.. math:: \operatorname{rank} = \sum_i \operatorname{rank}(L_i)
          + \operatorname{rank}\begin{bmatrix} W_1 G_1 \\ \vdots \\ W_d G_d \\ G_c \end{bmatrix},

which is exact (it is column reduction of the globals modulo the span of the
locals) and costs :math:`O(d)` small products instead of one dense
:math:`3d \times 3d` elimination.  :func:`dense_rank` of the assembled
matrix is kept as the cross-check.

For small sizes :func:`symbolic_rank` computes the rank over the field
:math:`\mathbb{Q}(v_1, \dots, v_N)` itself, with sympy's ``DomainMatrix``
(exact arithmetic in the fraction field, no heuristic zero tests).
"""

from collections.abc import Sequence
from dataclasses import dataclass

import flint
import sympy
from sympy.polys.domains import QQ
from sympy.polys.matrices import DomainMatrix

from viewinv.errors import ViewinvError

from .flintfield import FlintRational, flint_context, to_flint

__all__ = [
    "PRIME",
    "CompiledRational",
    "EvaluationError",
    "block_rank",
    "dense_rank",
    "flint_at",
    "residues_on_grid",
    "symbolic_rank",
]

#: The default prime of every certificate: the Mersenne prime 2**61 - 1.
PRIME = 2**61 - 1


class EvaluationError(ZeroDivisionError):
    """A denominator vanishes modulo the prime at the chosen point."""


def flint_at(value: FlintRational, values: Sequence[int], p: int = PRIME) -> int:
    """A flint rational function's value at ``values`` modulo ``p``, exactly.

    The numerator and denominator are evaluated in exact rational arithmetic
    (flint) and then reduced; the same residue as reducing term by term.
    """
    args = [flint.fmpq(int(v)) for v in values]
    num, den = value.num(*args), value.den(*args)
    if int(num.q) % p == 0 or int(den.q) % p == 0:
        raise EvaluationError(f"a coefficient's denominator vanishes mod {p}")
    den_mod = int(den.p) * pow(int(den.q), -1, p) % p
    if den_mod == 0:
        raise EvaluationError(f"denominator vanishes mod {p} at the chosen point")
    num_mod = int(num.p) * pow(int(num.q), -1, p) % p
    return num_mod * pow(den_mod, -1, p) % p


def residues_on_grid(
    values: Sequence[FlintRational],
    fixed: Sequence[int | None],
    points: Sequence[Sequence[int]],
    p: int = PRIME,
) -> list[tuple[int, ...] | None]:
    """Each function's value modulo ``p`` at every point of a grid, exactly.

    ``fixed`` gives one integer per generator, or ``None`` for the generators
    that run over ``points`` (each point one integer per ``None``, in order).
    The fixed generators are substituted once (flint's partial evaluation),
    so a point costs an evaluation in the free ones only; each residue is the
    exact value at the full point reduced modulo ``p`` (that of :func:`flint_at`
    but where ``p`` divides both values, which :func:`flint_at` refuses).  A
    point where a denominator vanishes, or the value's reduced denominator
    modulo ``p``, gives ``None``.
    """
    if not values:
        return [() for _ in points]
    names = values[0].num.context().names()
    if len(fixed) != len(names):
        raise ViewinvError(f"expected {len(names)} generator values, got {len(fixed)}")
    given = {n: int(v) for n, v in zip(names, fixed, strict=True) if v is not None}
    free = [i for i, v in enumerate(fixed) if v is None]
    parts = [(f.num.subs(given), f.den.subs(given)) for f in values]
    args = [flint.fmpq(0)] * len(names)
    out: list[tuple[int, ...] | None] = []
    for point in points:
        for i, v in zip(free, point, strict=True):
            args[i] = flint.fmpq(int(v))
        residues = []
        for num, den in parts:
            den_value = den(*args)
            if den_value == 0:
                break
            q = num(*args) / den_value
            den_mod = int(q.q) % p
            if den_mod == 0:
                break
            residues.append(int(q.p) * pow(den_mod, -1, p) % p)
        out.append(tuple(residues) if len(residues) == len(parts) else None)
    return out


@dataclass(frozen=True)
class CompiledRational:
    """A rational function compiled for exact evaluation modulo a prime.

    ``value`` is the reduced quotient of two flint polynomials over ``gens``
    (:class:`~viewinv.symbolic.flintfield.FlintRational`), kept exact until
    its value at a point is reduced mod the prime.
    """

    gens: tuple[sympy.Symbol, ...]
    value: FlintRational

    @classmethod
    def compile(cls, expr: sympy.Expr, gens: Sequence[sympy.Symbol]) -> "CompiledRational":
        gens = tuple(gens)
        expr = sympy.sympify(expr)
        extra = expr.free_symbols - set(gens)
        if extra:
            raise ViewinvError(
                f"expression {expr} has symbols {sorted(map(str, extra))} outside {gens}"
            )
        return cls(gens, to_flint(expr, flint_context(gens), gens))

    def at(self, values: Sequence[int], p: int = PRIME) -> int:
        """Value at ``values`` (one integer per generator) modulo ``p``."""
        if len(values) != len(self.gens):
            raise ViewinvError(f"expected {len(self.gens)} values, got {len(values)}")
        # A context without generators has the placeholder "_" (flint_context).
        return flint_at(self.value, values if self.gens else (0,), p)


def dense_rank(rows: Sequence[Sequence[int]], p: int = PRIME) -> int:
    """Rank modulo ``p`` of a matrix given as rows of integers."""
    nrows = len(rows)
    if nrows == 0:
        return 0
    ncols = len(rows[0])
    if ncols == 0:
        return 0
    flat = [int(v) % p for row in rows for v in row]
    return flint.nmod_mat(nrows, ncols, flat, p).rank()


def _mat(rows, ncols, p):
    return flint.nmod_mat(len(rows), ncols, [int(v) % p for row in rows for v in row], p)


def block_rank(
    local_blocks: Sequence[Sequence[Sequence[int]]],
    global_blocks: Sequence[Sequence[Sequence[int]]],
    global_shared: Sequence[Sequence[int]],
    p: int = PRIME,
) -> int:
    """Rank modulo ``p`` of a matrix with one row block per point.

    Parameters
    ----------
    local_blocks : sequence over points of (n_rows_i x a) integer matrices
        Point ``i``'s local columns (zero outside its rows); ``a`` may be 0.
    global_blocks : sequence over points of (n_rows_i x b) integer matrices
        The global columns restricted to point ``i``'s rows.
    global_shared : (n_shared x b) integer matrix
        The global columns restricted to the shared rows (the unknowns).
    p : int
        The prime.
    """
    if len(local_blocks) != len(global_blocks):
        raise ViewinvError("local and global blocks must cover the same points")
    b = (
        len(global_shared[0])
        if global_shared
        else (len(global_blocks[0][0]) if global_blocks and global_blocks[0] else 0)
    )
    total = 0
    reduced_rows: list[list[int]] = []
    for loc, glob in zip(local_blocks, global_blocks, strict=True):
        n = len(loc) if loc else len(glob)
        a = len(loc[0]) if loc and loc[0] else 0
        if a == 0:
            reduced_rows.extend(list(r) for r in glob)
            continue
        L = _mat(loc, a, p)
        X, nullity = L.transpose().nullspace()
        total += n - nullity
        if b == 0 or nullity == 0:
            continue
        # Columns 0..nullity-1 of X span the left null space of L.
        W = flint.nmod_mat(nullity, n, [int(X[r, c]) for c in range(nullity) for r in range(n)], p)
        WG = W * _mat(glob, b, p)
        reduced_rows.extend([int(WG[r, c]) for c in range(b)] for r in range(nullity))
    reduced_rows.extend(list(r) for r in global_shared)
    if b and reduced_rows:
        total += dense_rank(reduced_rows, p)
    return total


def symbolic_rank(columns: Sequence[Sequence[sympy.Expr]], gens: Sequence[sympy.Symbol]) -> int:
    r"""Rank over the fraction field :math:`\mathbb{Q}(\text{gens})`, exactly.

    Meant as a cross-check for small matrices; the cost grows quickly.
    """
    if not columns:
        return 0
    field = QQ.frac_field(*gens) if gens else QQ
    rows = [list(r) for r in zip(*columns, strict=True)]
    dm = DomainMatrix.from_list_sympy(len(rows), len(columns), rows).convert_to(field)
    return dm.rank()
