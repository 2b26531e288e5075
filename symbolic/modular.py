r"""Modular linear algebra and evaluation shared by the invariant searches.

Matrices are numpy ``int64`` arrays with entries below a prime ``p < 2**31``
(so that a product of two entries fits in 64 bits); echelon forms and null
spaces are computed by python-flint's ``nmod_mat``.  Rational functions
compiled by :class:`~viewinv.symbolic.rank.CompiledRational` are evaluated at
many points at once (one row per point).  Results modulo primes are lifted
back to the rationals by the Chinese remainder theorem and rational
reconstruction (:func:`lift_rationals`), which only *proposes*: every
invariant found this way is proven exactly afterwards.
"""

import functools
import math
from collections.abc import Sequence
from fractions import Fraction

import flint
import numpy as np

from viewinv.errors import TooLargeError

from .rank import CompiledRational, EvaluationError
from .series import exponents_to_degree

__all__ = [
    "PowerTable",
    "evaluate_rational",
    "evaluate_terms",
    "inverse_mod",
    "lift_rationals",
    "matmul_mod",
    "monomial_exponents",
    "monomial_values",
    "nmod_matrix",
    "nullspace_mod",
    "pivot_columns_mod",
    "pivots_of",
    "power_table",
    "reconstruct_rational",
    "rref_mod",
    "span_mod",
]


def nmod_matrix(rows: np.ndarray, p: int):
    """``rows`` as a flint ``nmod_mat`` modulo ``p``.

    Built through an ``fmpz_mat`` of nested lists, which python-flint converts faster than
    the ``nmod_mat`` constructor does a flat list (a third less time at 600 x 600).
    """
    nrows, ncols = rows.shape
    if nrows == 0 or ncols == 0:
        return flint.nmod_mat(nrows, ncols, p)
    return flint.nmod_mat(flint.fmpz_mat((rows % p).tolist()), p)


def _to_numpy(matrix, nrows: int, ncols: int) -> np.ndarray:
    """The top-left ``nrows`` x ``ncols`` block of a flint ``nmod_mat`` as an ``int64`` array.

    All entries in one call when the block is most of the matrix, else entry by entry (reading
    an entry costs about as much as one of ``entries()``).
    """
    if nrows == 0 or ncols == 0:
        return np.zeros((nrows, ncols), dtype=np.int64)
    rows, cols = matrix.nrows(), matrix.ncols()
    if 2 * nrows * ncols < rows * cols:
        return np.array(
            [[int(matrix[r, c]) for c in range(ncols)] for r in range(nrows)], dtype=np.int64
        ).reshape(nrows, ncols)
    entries = np.fromiter(map(int, matrix.entries()), dtype=np.int64, count=rows * cols)
    return entries.reshape(rows, cols)[:nrows, :ncols]


def pivots_of(reduced, rank: int, ncols: int) -> list[int]:
    """Pivot columns of a reduced echelon form, reading O(rank + ncols) entries."""
    pivots, c = [], 0
    for r in range(rank):
        while c < ncols and not int(reduced[r, c]):
            c += 1
        pivots.append(c)
        c += 1
    return pivots


def rref_mod(rows: np.ndarray, p: int) -> tuple[np.ndarray, list[int]]:
    """Reduced row echelon form mod ``p`` (flint) and its pivot columns (for small matrices)."""
    nrows, ncols = rows.shape
    if nrows == 0 or ncols == 0:
        return np.zeros((0, ncols), dtype=np.int64), []
    reduced, rank = nmod_matrix(rows, p).rref()
    return _to_numpy(reduced, rank, ncols), pivots_of(reduced, rank, ncols)


def pivot_columns_mod(rows: np.ndarray, p: int) -> list[int]:
    """The pivot columns only (a maximal independent set of columns, leftmost first)."""
    if rows.shape[0] == 0 or rows.shape[1] == 0:
        return []
    reduced, rank = nmod_matrix(rows, p).rref()
    return pivots_of(reduced, rank, rows.shape[1])


def nullspace_mod(rows: np.ndarray, p: int) -> np.ndarray:
    """A canonical basis (rows, reduced echelon form) of the right null space mod ``p``."""
    ncols = rows.shape[1]
    if rows.shape[0] == 0:
        return np.eye(ncols, dtype=np.int64)
    basis, nullity = nmod_matrix(rows, p).nullspace()
    if nullity == 0:
        return np.zeros((0, ncols), dtype=np.int64)
    vectors = _to_numpy(basis, ncols, nullity).T
    return rref_mod(np.ascontiguousarray(vectors), p)[0]


def matmul_mod(a: np.ndarray, b: np.ndarray, p: int) -> np.ndarray:
    """``a @ b`` mod ``p`` for entries below 2**31, without int64 overflow.

    ``a`` is split into 16-bit halves, so each partial product is below 2**47
    and a sum of up to 2**16 of them stays below 2**63.
    """
    if a.shape[-1] > 2**16:  # pragma: no cover - far beyond the searches' sizes
        raise TooLargeError("inner dimension too large for the split product")
    lo, hi = a & 0xFFFF, a >> 16
    return ((hi @ b % p) * 0x10000 + lo @ b) % p


def span_mod(vectors: np.ndarray, p: int) -> np.ndarray:
    """A canonical basis (reduced echelon rows) of the span of ``vectors`` mod ``p``."""
    return rref_mod(vectors, p)[0]


def reconstruct_rational(residue: int, modulus: int) -> Fraction | None:
    """The fraction n/d with |n|, d <= sqrt(modulus/2) congruent to ``residue``, if any."""
    bound = math.isqrt(modulus // 2)
    r0, r1 = modulus, residue % modulus
    s0, s1 = 0, 1
    while r1 > bound:
        q = r0 // r1
        r0, r1 = r1, r0 - q * r1
        s0, s1 = s1, s0 - q * s1
    if s1 == 0 or abs(s1) > bound or math.gcd(r1, abs(s1)) != 1:
        return None
    return Fraction(r1, s1)


def lift_rationals(
    vectors: Sequence[np.ndarray], primes: Sequence[int]
) -> list[list[Fraction]] | None:
    """Rational vectors from their images modulo several primes (CRT, then reconstruction)."""
    modulus = math.prod(primes)
    out = []
    for rows in zip(*vectors, strict=True):
        lifted = []
        for values in zip(*rows, strict=True):
            residue = 0
            for v, p in zip(values, primes, strict=True):
                m = modulus // p
                residue += int(v) * m * pow(m, -1, p)
            value = reconstruct_rational(residue % modulus, modulus)
            if value is None:
                return None
            lifted.append(value)
        out.append(lifted)
    return out


class PowerTable(list):
    """``[values**0, values**1, ..., values**top]`` mod ``p``, and the same stacked by generator.

    :attr:`by_generator` (generators x (top + 1) x rows) is built once, on first use: each
    term's power of a generator is then a contiguous row (:func:`evaluate_terms`).
    """

    @functools.cached_property
    def by_generator(self) -> np.ndarray:
        return np.ascontiguousarray(np.stack(self).transpose(2, 0, 1))


def power_table(values: np.ndarray, top: int, p: int) -> PowerTable:
    """``[values**0, values**1, ..., values**top]`` mod ``p`` (elementwise)."""
    table = PowerTable([np.ones_like(values)])
    for _ in range(top):
        table.append(table[-1] * values % p)
    return table


def evaluate_terms(terms, table, p) -> np.ndarray:
    """A polynomial given by ``(exponents, numerator, denominator)`` terms, at each row of ``table``.

    Vectorized over the terms: one product per generator of every term's power at every row
    (in blocks of at most :data:`_TERM_BLOCK` entries), then one sum per row; the residues are
    those of summing term by term.  The exponents and the coefficients' residues are prepared
    once per term tuple and prime (the searches evaluate the same polynomials many times).
    """
    n_rows = table[0].shape[0]
    total = np.zeros(n_rows, dtype=np.int64)
    if not terms:
        return total
    exps, coefficients = _prepared(terms, p) if isinstance(terms, tuple) else _prepare(terms, p)
    if not isinstance(table, PowerTable):
        table = PowerTable(table)
    powers = table.by_generator
    step = max(1, _TERM_BLOCK // max(1, n_rows))
    for start in range(0, len(coefficients), step):
        block = exps[start : start + step]
        acc = np.repeat(coefficients[start : start + step, None], n_rows, axis=1)
        for g in np.flatnonzero(block.any(axis=0)):
            acc = acc * powers[g][block[:, g]] % p
        # Each entry is below p, and p**2 < 2**63 (the jet primes too): a product fits in 64
        # bits, and so does a block's sum of at most 2**20 entries.
        total = (total + acc.sum(axis=0)) % p
    return total


def _prepare(terms, p) -> tuple[np.ndarray, np.ndarray]:
    """The terms' exponents (terms x generators) and coefficients modulo ``p``."""
    coefficients = []
    for _, cp, cq in terms:
        if cq % p == 0:
            raise EvaluationError(f"a coefficient's denominator {cq} vanishes mod {p}")
        coefficients.append(cp * pow(cq, -1, p) % p)
    exps = np.array([e for e, _, _ in terms], dtype=np.intp).reshape(len(terms), -1)
    return exps, np.array(coefficients, dtype=np.int64)


_prepared = functools.lru_cache(maxsize=4096)(_prepare)


#: Entries (terms x rows) of one block of :func:`evaluate_terms`.
_TERM_BLOCK = 1 << 20


#: Below this many entries :func:`inverse_mod` inverts one by one (Fermat's 62 array
#: operations cost more than that many Python inversions).
_SMALL_INVERSE = 32


def inverse_mod(values: np.ndarray, p: int) -> np.ndarray:
    """Elementwise inverse mod ``p`` (Fermat), for non-zero entries below 2**31."""
    if values.size < _SMALL_INVERSE:
        flat = [pow(int(v), p - 2, p) for v in (values % p).ravel()]
        return np.array(flat, dtype=values.dtype).reshape(values.shape)
    out = np.ones_like(values)
    base, e = values % p, p - 2
    while e:
        if e & 1:
            out = out * base % p
        base = base * base % p
        e >>= 1
    return out


def evaluate_rational(
    f: CompiledRational, values: np.ndarray, p: int
) -> tuple[np.ndarray, np.ndarray]:
    """``f`` at each row of ``values`` mod ``p``, and the mask of rows with a non-zero denominator."""
    num_terms, den_terms = f.value.terms("num"), f.value.terms("den")
    top = max((max(e, default=0) for e, _, _ in (*num_terms, *den_terms)), default=0)
    table = power_table(values % p, top, p)
    den = evaluate_terms(den_terms, table, p)
    ok = den != 0
    return evaluate_terms(num_terms, table, p) * inverse_mod(np.where(ok, den, 1), p) % p, ok


def monomial_values(values: np.ndarray, exps: np.ndarray, p: int) -> np.ndarray:
    """``values`` (S x n) raised to each exponent row of ``exps`` (W x n): S x W, mod ``p``."""
    top = int(exps.max()) if exps.size else 0
    powers = power_table(values % p, top, p)
    out = np.ones((values.shape[0], exps.shape[0]), dtype=np.int64)
    for j in range(exps.shape[1]):
        for e in range(1, top + 1):
            cols = exps[:, j] == e
            if cols.any():
                out[:, cols] = out[:, cols] * powers[e][:, j : j + 1] % p
    return out


def monomial_exponents(k: int, n_meas: int, degree: int, total: int) -> list[tuple[int, ...]]:
    """Exponents over ``k * n_meas`` measurements: per point <= degree, in all <= total.

    Ordered by total degree, then lexicographically (the constant first).
    """
    return list(_monomial_exponents(k, n_meas, degree, total))


@functools.lru_cache(maxsize=64)
def _monomial_exponents(
    k: int, n_meas: int, degree: int, total: int
) -> tuple[tuple[int, ...], ...]:
    per_point = exponents_to_degree(n_meas, degree)
    # Point by point, pruned by the total degree left (the full product is far larger).
    partial: list[tuple[tuple[int, ...], int]] = [((), 0)]
    for _ in range(k):
        partial = [
            (head + e, used + sum(e))
            for head, used in partial
            for e in per_point
            if used + sum(e) <= total
        ]
    out = [head for head, _ in partial]
    return tuple(sorted(out, key=lambda e: (sum(e), tuple(-x for x in e))))
