r"""Truncated multivariate power series modulo a prime, at several base points at once.

Why.  The Lie closure needs a template's value at a point and, for each
bracket, its first derivatives there; a bracket of brackets needs second
derivatives, and so on.  When a template is too large to expand as a
rational function (:mod:`viewinv.symbolic.jets`), its Taylor series at the
point, truncated at total degree ``order``, carries exactly that
information: the series of a sum, product or quotient of rational
functions is the truncated sum, product or quotient of their series, and
the coefficients of degree :math:`\le t` of :math:`\partial f/\partial v_j`
are read from those of degree :math:`\le t + 1` of :math:`f`.  Every
coefficient is the reduction modulo the prime of the true rational Taylor
coefficient, provided no division by a multiple of the prime occurs: each
inversion checks its constant term and raises
:class:`~viewinv.symbolic.rank.EvaluationError` otherwise.

Layout.  A series is an integer array of shape ``(B, M)``: ``B`` base points
(the catalog points of a count, evaluated side by side) and the ``M``
monomials of degree :math:`\le` ``order`` in ``n_vars`` variables, in
graded order (constant first).  Coefficients are in ``[0, p)``; with
:math:`p^2 < 2^{63}` they are ``int64`` and every product is reduced at
once, otherwise Python integers (``dtype=object``), slower but exact for
any prime.
"""

import functools
import itertools
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .rank import EvaluationError

__all__ = ["INT64_PRIME_LIMIT", "SeriesRing"]

#: Largest modulus whose products of residues fit in int64 (p**2 < 2**63): 3037000499.
INT64_PRIME_LIMIT = math.isqrt(2**63 - 1)


def exponents_to_degree(n_vars: int, order: int) -> list[tuple[int, ...]]:
    """Exponent vectors of total degree <= order, by degree then lexicographically (descending).

    The multisets of each degree, not the ``(order + 1)**n_vars`` box filtered; shared with
    :mod:`viewinv.symbolic.modular`.
    """
    out = []
    for deg in range(order + 1):
        for combo in itertools.combinations_with_replacement(range(n_vars), deg):
            exps = [0] * n_vars
            for j in combo:
                exps[j] += 1
            out.append(tuple(exps))
    return out


class _Tables:
    """The index tables of series in ``n_vars`` variables to degree ``order`` (any prime).

    Built once per ``(n_vars, order)`` (:func:`_tables`) and shared by every
    ring of that shape: the jets build a ring per point drawn and per order.
    """

    def __init__(self, n_vars: int, order: int):
        self.n_vars, self.order = n_vars, order
        self.monomials = tuple(exponents_to_degree(n_vars, order))
        self.index = {m: k for k, m in enumerate(self.monomials)}
        degree = [sum(m) for m in self.monomials]
        # Graded order: the monomials of degree <= t are a prefix of the list.
        self.prefix = [sum(1 for g in degree if g <= t) for t in range(order + 1)]
        self.restricted: dict[int, tuple] = {}

    @cached_property
    def product(self):
        """Pairs (i, j) of monomials with deg i + deg j <= order, grouped by the product's index."""
        index, prefix = self.index, self.prefix
        triples = []
        for i, a in enumerate(self.monomials):
            for j in range(prefix[self.order - sum(a)]):
                b = self.monomials[j]
                triples.append((index[tuple(x + y for x, y in zip(a, b, strict=True))], i, j))
        triples.sort()
        target = np.array([t[0] for t in triples])
        left = np.array([t[1] for t in triples])
        right = np.array([t[2] for t in triples])
        starts = np.flatnonzero(np.r_[True, target[1:] != target[:-1]])
        return left, right, starts, target[starts]

    def product_to(self, degree: int):
        """:attr:`product` restricted to products of degree <= ``degree``.

        The triples are sorted by their product's index, and the monomials of
        degree <= ``degree`` come first, so the restriction is a prefix.
        """
        if degree >= self.order:
            return self.product
        if degree not in self.restricted:
            left, right, starts, targets = self.product
            n = int(np.searchsorted(targets, self.prefix[degree]))  # groups kept
            cut = int(starts[n]) if n < len(starts) else len(left)
            self.restricted[degree] = (left[:cut], right[:cut], starts[:n], targets[:n])
        return self.restricted[degree]

    @cached_property
    def derivative(self):
        """For each variable j: the source index of alpha + e_j and the factor alpha_j + 1."""
        out = []
        for j in range(self.n_vars):
            targets, sources, factors = [], [], []
            for k, m in enumerate(self.monomials):
                if sum(m) < self.order:
                    up = list(m)
                    up[j] += 1
                    targets.append(k)
                    sources.append(self.index[tuple(up)])
                    factors.append(m[j] + 1)
            out.append((np.array(targets), np.array(sources), np.array(factors)))
        return out


@functools.lru_cache(maxsize=32)
def _tables(n_vars: int, order: int) -> _Tables:
    return _Tables(n_vars, order)


@dataclass(frozen=True)
class SeriesRing:
    """Series in ``n_vars`` variables truncated at total degree ``order``, modulo ``prime``."""

    n_vars: int
    order: int
    prime: int
    monomials: tuple[tuple[int, ...], ...] = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "monomials", _tables(self.n_vars, self.order).monomials)

    @property
    def size(self) -> int:
        return len(self.monomials)

    @property
    def dtype(self):
        return np.int64 if self.prime < INT64_PRIME_LIMIT else object

    @property
    def _product_table(self):
        return _tables(self.n_vars, self.order).product

    def _product_table_to(self, degree: int):
        return _tables(self.n_vars, self.order).product_to(degree)

    @property
    def _derivative_tables(self):
        return _tables(self.n_vars, self.order).derivative

    # -- construction --------------------------------------------------
    def zeros(self, batch: int) -> np.ndarray:
        return np.zeros((batch, self.size), dtype=self.dtype)

    def constant(self, values) -> np.ndarray:
        """The constant series with the given value at each base point."""
        values = [int(v) % self.prime for v in values]
        out = self.zeros(len(values))
        out[:, 0] = values
        return out

    def variable(self, j: int, base) -> np.ndarray:
        """Variable ``j`` expanded at the base points: ``base + v_j``."""
        out = self.constant(base)
        if self.order >= 1:
            out[:, 1 + j] = 1
        return out

    # -- arithmetic ----------------------------------------------------
    def add(self, a, b):
        return (a + b) % self.prime

    def sub(self, a, b):
        return (a - b) % self.prime

    def neg(self, a):
        return (-a) % self.prime

    def scale(self, a, factor: int):
        return a * (int(factor) % self.prime) % self.prime

    def mul(self, a, b, degree: int | None = None):
        """``a * b``; with ``degree``, only its coefficients of degree <= ``degree`` (others 0).

        ``a`` and ``b`` may carry leading axes (``(..., B, M)``, broadcast together).
        """
        left, right, starts, targets = (
            self._product_table if degree is None else self._product_table_to(degree)
        )
        products = a[..., left] * b[..., right] % self.prime
        out = np.zeros((*products.shape[:-1], self.size), dtype=self.dtype)
        if len(starts):
            out[..., targets] = np.add.reduceat(products, starts, axis=-1) % self.prime
        return out

    def inverse(self, a):
        """``1 / a``, by Newton's iteration from the inverse of the constant term.

        Raises
        ------
        EvaluationError
            When the constant term is 0 mod the prime at some base point.
        """
        p = self.prime
        heads = [int(v) for v in a[:, 0]]
        if any(h % p == 0 for h in heads):
            raise EvaluationError(f"a denominator vanishes mod {p} at the chosen point")
        b = self.constant([pow(h, -1, p) for h in heads])
        two = self.constant([2] * a.shape[0])
        reached = 0
        while reached < self.order:  # each step doubles the number of correct degrees
            b = self.mul(b, self.sub(two, self.mul(a, b)))
            reached = 2 * reached + 1
        return b

    def power(self, a, n: int):
        """``a ** n`` for an integer ``n`` (negative through :meth:`inverse`)."""
        if n < 0:
            return self.power(self.inverse(a), -n)
        result = self.constant([1] * a.shape[0])
        base = a
        while n:
            if n & 1:
                result = self.mul(result, base)
            n >>= 1
            if n:
                base = self.mul(base, base)
        return result

    def derivative(self, a, j: int):
        r""":math:`\partial a / \partial v_j`; its top-degree coefficients are 0 (not known)."""
        targets, sources, factors = self._derivative_tables[j]
        out = np.zeros(a.shape, dtype=self.dtype)
        out[..., targets] = a[..., sources] * factors % self.prime
        return out

    def gradient(self, a):
        r"""Every :math:`\partial a / \partial v_j`, along a new axis before the last two.

        ``a`` of shape ``(..., B, M)`` gives ``(..., n_vars, B, M)``.
        """
        return np.stack([self.derivative(a, j) for j in range(self.n_vars)], axis=-3)

    def is_constant_in(self, a, variables) -> bool:
        """Whether no monomial involving ``variables`` has a non-zero coefficient."""
        cols = [k for k, m in enumerate(self.monomials) if any(m[j] for j in variables)]
        return not np.any(a[:, cols] % self.prime)
