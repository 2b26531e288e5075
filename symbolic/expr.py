r"""A safe parser for the scenario files' expressions.

User text is never evaluated.  It is parsed with :func:`ast.parse` in
``eval`` mode and the tree is walked against a whitelist: integer and
decimal literals (taken as exact rationals from their source text, so
``0.1`` is ``1/10``), the names the caller declares, ``+ - * /``, unary
``+``/``-``, parentheses and ``**`` with an integer-literal exponent of
bounded size.  Anything else (calls, attributes, subscripts, comparisons,
``x**10**10``, names that are not declared) raises
:class:`~viewinv.errors.ScenarioError` with the place (``where``) and the
offending piece of text.  The sympy expression is built from the tree, node
by node; sympy's own parser (which calls :func:`eval`) is never used.  A
declared name may stand for a whole sympy expression (a scenario's
``[definitions]``): its tree is substituted for the name, never its text.

Why the limits are what they are
--------------------------------
Length alone is harmless: a model pasted from a computer algebra system has
thousands of syntax nodes, and building it costs time linear in its size
(sums and products are built as one n-ary node, not as nested pairs).  What
can blow up is what an expression *expands to*, so that is bounded from the
tree before anything is built:

* the total degree of numerator plus denominator (:data:`MAX_DEGREE`);
* the number of terms of the expanded numerator and of the expanded
  denominator (:data:`MAX_TERMS`), bounded without expanding: write every
  subexpression as :math:`N / D` with :math:`D = \prod_k f_k^{m_k}` a product
  of polynomial factors; then :math:`t(N_a N_b) \le t(N_a)\,t(N_b)`, a power
  of a sum of :math:`t` terms has at most :math:`\binom{n + t - 1}{n}`
  terms, a sum is put over the least common multiple of the two factor
  products (the same factor, written the same way, is counted once), and no
  polynomial of degree :math:`g` in :math:`k` variables has more than
  :math:`\binom{g + k}{k}` terms;
* the size of the numbers sympy computes eagerly, :math:`c^n` for a numeric
  coefficient :math:`c` (:data:`MAX_CONSTANT_BITS`), and of a literal
  (:data:`MAX_LITERAL_DIGITS`, :data:`MAX_LITERAL_EXPONENT`);
* the nesting depth (:data:`MAX_NESTING`; Python's own parser stops at 200
  nested parentheses) and, as a last resort, the time spent building
  (:data:`MAX_SECONDS`).

There is no limit on the number of syntax nodes: the character limit (that
of a scenario file) bounds memory, and no legal expression is refused for its
length alone.
"""

import ast
import math
import re
import sys
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass

import sympy
from sympy.printing.str import StrPrinter

from viewinv.errors import ScenarioError, TooLargeError

__all__ = [
    "MAX_CONSTANT_BITS",
    "MAX_DEGREE",
    "MAX_EXPONENT",
    "MAX_EXPRESSION_CHARS",
    "MAX_LITERAL_DIGITS",
    "MAX_LITERAL_EXPONENT",
    "MAX_NESTING",
    "MAX_SECONDS",
    "MAX_TERMS",
    "expansion_bound",
    "fold_rational",
    "parse_expression",
    "texts",
]

#: Longest expression text accepted, in characters (the scenario file limit, 256 KiB).
MAX_EXPRESSION_CHARS = 256 * 1024
#: Deepest nesting of parentheses and operators (chains such as ``a + b + c`` count once).
MAX_NESTING = 100
#: Largest absolute integer exponent accepted in ``a**n``.
MAX_EXPONENT = 64
#: Largest total degree (of numerator plus denominator, bounded from the tree
#: before anything is built): ``((x + 1)**64)**64`` is refused, not expanded.
MAX_DEGREE = 256
#: Most terms of the expanded numerator or denominator, bounded from the tree
#: without expanding: ``((x + y + z + 1)**16)**4`` (47 905 terms) is refused; a model written
#: out term by term within the file limit has fewer.
MAX_TERMS = 20_000
#: Most bits of the numbers that the powers ``c**n`` of numeric coefficients make in one
#: expression (sympy computes them at once; ``((9**64)**64)**64`` would have 10**5 digits).
MAX_CONSTANT_BITS = 65_536
#: Most digits in one numeric literal.
MAX_LITERAL_DIGITS = 1000
#: Largest absolute decimal exponent in a literal such as ``1e-3``.
MAX_LITERAL_EXPONENT = 300
#: Most seconds spent building one expression (a last resort: the bounds above
#: make building linear in the size of the text).
MAX_SECONDS = 30.0

# Parsing long chains: a thread with this stack and recursion limit (the stack is only reserved;
# a chain of n terms needs about 1.5 kB of it per term).
_DEEP_RECURSION = 2 * MAX_EXPRESSION_CHARS
_DEEP_STACK_BYTES = 512 * 1024 * 1024

_CAP = 10**12  # term bounds are capped here (and shown as "more than" the limit)

_SUM = (ast.Add, ast.Sub)
_PRODUCT = (ast.Mult, ast.Div)


@dataclass(frozen=True)
class ExpansionBound:
    r"""Upper bounds on what an expression expands to, as :math:`N / D`.

    ``degree`` and ``terms`` bound the expanded numerator :math:`N`;
    ``factors`` maps a key naming a polynomial factor :math:`f` of the
    denominator :math:`D = \prod f^{m}` to ``(m, degree of f, terms of f)``;
    ``variables`` are the names of the symbols it depends on.
    """

    degree: int
    terms: int
    factors: Mapping
    variables: frozenset

    @property
    def denominator_degree(self) -> int:
        return sum(m * g for m, g, _ in self.factors.values())

    @property
    def denominator_terms(self) -> int:
        return _capped(self.denominator_degree, self.variables, _factor_terms(self.factors))

    @property
    def total_degree(self) -> int:
        return self.degree + self.denominator_degree


_CONSTANT = ExpansionBound(0, 1, {}, frozenset())


def _power_terms(terms: int, n: int) -> int:
    r"""Most terms of :math:`(a_1 + \dots + a_t)^n`: the monomials of degree ``n`` in ``t`` letters."""
    if n == 0 or terms <= 1:
        return 1
    if terms >= _CAP:
        return _CAP
    return min(math.comb(n + terms - 1, n), _CAP)


def _factor_terms(factors: Mapping, minus: Mapping | None = None) -> int:
    out = 1
    for key, (m, _, t) in factors.items():
        out = min(out * _power_terms(t, m - (minus or {}).get(key, (0,))[0]), _CAP)
    return out


def _capped(degree: int, variables: frozenset, terms: int) -> int:
    if terms <= 1 or degree >= _CAP:
        return min(terms, _CAP)
    return min(terms, math.comb(degree + len(variables), len(variables)), _CAP)


def _bound(degree: int, terms: int, factors: Mapping, variables: frozenset) -> ExpansionBound:
    if not variables:
        return _CONSTANT
    return ExpansionBound(degree, _capped(degree, variables, terms), factors, variables)


def _add(a: ExpansionBound, b: ExpansionBound) -> ExpansionBound:
    lcm = dict(a.factors)
    for key, value in b.factors.items():
        if key not in lcm or lcm[key][0] < value[0]:
            lcm[key] = value

    lcm_degree = sum(m * g for m, g, _ in lcm.values())

    def lift(x: ExpansionBound) -> tuple[int, int]:
        """Degree and terms of ``N_x * lcm / D_x``."""
        return (
            x.degree + lcm_degree - x.denominator_degree,
            x.terms * _factor_terms(lcm, x.factors),
        )

    (ga, ta), (gb, tb) = lift(a), lift(b)
    return _bound(max(ga, gb), ta + tb, lcm, a.variables | b.variables)


def _mul(a: ExpansionBound, b: ExpansionBound) -> ExpansionBound:
    factors = dict(a.factors)
    for key, (m, g, t) in b.factors.items():
        factors[key] = (factors.get(key, (0,))[0] + m, g, t)
    return _bound(a.degree + b.degree, a.terms * b.terms, factors, a.variables | b.variables)


def _invert(a: ExpansionBound, key) -> ExpansionBound:
    """:math:`D / N`: the numerator becomes one factor, named ``key``."""
    if not a.variables:
        return _CONSTANT
    return _bound(
        a.denominator_degree,
        _factor_terms(a.factors),
        {key: (1, a.degree, a.terms)},
        a.variables,
    )


def _pow(a: ExpansionBound, n: int, key) -> ExpansionBound:
    if n < 0:
        a, n = _invert(a, key), -n
    if n == 0 or not a.variables:
        return _CONSTANT
    factors = {k: (m * n, g, t) for k, (m, g, t) in a.factors.items()}
    return _bound(a.degree * n, _power_terms(a.terms, n), factors, a.variables)


def expansion_bound(expr: sympy.Expr) -> ExpansionBound:
    """Bounds on what a sympy expression of the grammar (``+ * **`` with integer exponents) expands to.

    Used for declared names that stand for whole expressions (definitions).

    Examples
    --------
    >>> import sympy
    >>> x, y = sympy.symbols("x y")
    >>> b = expansion_bound((x + y + 1) ** 3 / (x - y))
    >>> b.degree, b.terms, b.denominator_degree, b.denominator_terms
    (3, 10, 1, 2)
    """
    if not expr.free_symbols:
        return _CONSTANT
    if expr.is_Symbol:
        return ExpansionBound(1, 1, {}, frozenset({expr.name}))
    if expr.is_Add or expr.is_Mul:
        parts = [expansion_bound(arg) for arg in expr.args]
        combine = _add if expr.is_Add else _mul
        out = parts[0]
        for part in parts[1:]:
            out = combine(out, part)
        return out
    if expr.is_Pow and expr.exp.is_Integer:
        return _pow(expansion_bound(expr.base), int(expr.exp), ("sympy", expr.base))
    raise ScenarioError(f"not an expression of the grammar: {expr}")


def parse_expression(
    text: str,
    names: Mapping[str, sympy.Expr],
    where: str,
    *,
    refused: Mapping[str, str] | None = None,
) -> sympy.Expr:
    r"""Parse ``text`` into a sympy expression over the declared ``names``.

    Parameters
    ----------
    text : str
        The expression, e.g. ``"x/(z - r)"``.
    names : mapping of str to sympy.Expr
        Every name the expression may use, and what it stands for (a symbol,
        an exact constant, or a whole expression, substituted as a tree).
    where : str
        Where the text came from, for messages, e.g.
        ``"line.toml: view 1, measurements[0]"``.
    refused : mapping of str to str, optional
        Names that exist but may not be used here, with the reason given
        when they are (e.g. a definition that uses an unknown, in a catalog
        expression).

    Returns
    -------
    sympy.Expr
        The expression, with exact rational coefficients.

    Raises
    ------
    ScenarioError
        If the text is not in the grammar or names something undeclared.
    TooLargeError
        If the tree is nested too deeply, or what it expands to is larger
        than the limits (degree, terms, numbers), or building it takes
        longer than :data:`MAX_SECONDS`.

    Examples
    --------
    >>> import sympy
    >>> x, r = sympy.symbols("x r")
    >>> parse_expression("0.5*x/(x - r)**2", {"x": x, "r": r}, "example")
    x/(2*(-r + x)**2)
    >>> parse_expression("q**2 + 1", {"q": x / r}, "example")
    1 + x**2/r**2
    """
    if not isinstance(text, str):
        raise ScenarioError(f"{where}: expected an expression in a string, got {text!r}")
    if len(text) > MAX_EXPRESSION_CHARS:
        raise TooLargeError(
            f"{where}: expression has {len(text)} characters, more than the limit "
            f"{MAX_EXPRESSION_CHARS}"
        )
    if not text.strip():
        raise ScenarioError(f"{where}: empty expression")
    tree = _parse_tree(text.strip(), where)
    depth = _nesting(tree.body)
    if depth > MAX_NESTING:
        raise TooLargeError(
            f"{where}: expression is nested {depth} levels deep, more than the limit {MAX_NESTING}"
        )
    builder = _Builder(text.strip(), names, where, refused or {})
    try:
        bound = builder.bound(tree.body)
    except RecursionError:
        raise TooLargeError(f"{where}: expression is nested too deeply to bound") from None
    if bound.total_degree > MAX_DEGREE:
        raise TooLargeError(
            f"{where}: expression may have degree up to {bound.total_degree}, more than the limit "
            f"{MAX_DEGREE}: {_short(text)}"
        )
    terms = max(bound.terms, bound.denominator_terms)
    if terms > MAX_TERMS:
        shown = f"{terms}" if terms < _CAP else f"more than {MAX_TERMS}"
        raise TooLargeError(
            f"{where}: expression may expand to {shown} terms, more than the limit {MAX_TERMS}: "
            f"{_short(text)}"
        )
    try:
        return builder.build(tree.body)
    except RecursionError:
        raise TooLargeError(f"{where}: expression is nested too deeply to build") from None


def _parse_tree(text: str, where: str) -> ast.Expression:
    """:func:`ast.parse`, with room for the long sums a computer algebra system writes.

    CPython builds ``a + b + c + ...`` as a left-nested tree and stops at its
    recursion limit (about 5000 terms by default); such text is parsed again
    in a thread with a larger stack and limit (:data:`_DEEP_RECURSION`).
    """
    try:
        return ast.parse(text, mode="eval")
    except RecursionError:
        pass
    except SyntaxError as exc:
        raise ScenarioError(
            f"{where}: not a valid expression: {_short(text)} ({exc.msg})"
        ) from None
    except (ValueError, MemoryError):
        raise ScenarioError(f"{where}: not a valid expression: {_short(text)}") from None
    outcome: dict = {}

    def work() -> None:
        old = sys.getrecursionlimit()
        sys.setrecursionlimit(_DEEP_RECURSION)
        try:
            outcome["tree"] = ast.parse(text, mode="eval")
        except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
            outcome["error"] = exc
        finally:
            sys.setrecursionlimit(old)

    old_size = threading.stack_size(_DEEP_STACK_BYTES)
    try:
        thread = threading.Thread(target=work, name="viewinv-parse")
        thread.start()
        thread.join()
    finally:
        threading.stack_size(old_size)
    if "tree" in outcome:
        return outcome["tree"]
    exc = outcome.get("error")
    if isinstance(exc, SyntaxError):
        raise ScenarioError(
            f"{where}: not a valid expression: {_short(text)} ({exc.msg})"
        ) from None
    if isinstance(exc, RecursionError | MemoryError):
        raise TooLargeError(
            f"{where}: expression is nested too deeply for Python's parser: {_short(text)}"
        ) from None
    raise ScenarioError(f"{where}: not a valid expression: {_short(text)}") from None


def _short(text: str, width: int = 120) -> str:
    text = text.strip()
    return (
        repr(text) if len(text) <= width else repr(text[:width]) + f" ... ({len(text)} characters)"
    )


def _chain(node: ast.AST, ops: tuple) -> list[tuple[type | None, ast.AST]]:
    """The operands of a left-associated chain ``a + b - c`` as ``[(None, a), (Add, b), (Sub, c)]``."""
    out = []
    while isinstance(node, ast.BinOp) and isinstance(node.op, ops):
        out.append((type(node.op), node.right))
        node = node.left
    out.append((None, node))
    return out[::-1]


def _nesting(root: ast.AST) -> int:
    """Nesting depth, chains and unary signs counted once (iterative: no recursion limit)."""
    deepest, stack = 0, [(root, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        while isinstance(node, ast.UnaryOp):
            node = node.operand
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            stack.append((node.left, depth + 1))
        elif isinstance(node, ast.BinOp) and isinstance(node.op, _SUM + _PRODUCT):
            ops = _SUM if isinstance(node.op, _SUM) else _PRODUCT
            stack.extend((operand, depth + 1) for _, operand in _chain(node, ops))
    return deepest


class _Builder:
    def __init__(
        self, source: str, names: Mapping[str, sympy.Expr], where: str, refused: Mapping[str, str]
    ):
        self.source = source
        self.encoded = source.encode("utf-8")
        self.line_starts = [0]
        for line in self.encoded.splitlines(keepends=True):
            self.line_starts.append(self.line_starts[-1] + len(line))
        self.names = names
        self.where = where
        self.refused = refused
        self.name_bounds: dict[str, ExpansionBound] = {}
        self.deadline = time.monotonic() + MAX_SECONDS
        self.constant_bits = 0  # bits of the numbers computed by powers so far
        self.literals: dict[int, sympy.Rational] = {}  # id(node) -> value, checked once

    def _segment(self, node: ast.AST) -> str:
        """The text of ``node`` (as :func:`ast.get_source_segment`, without splitting the source each time)."""
        if getattr(node, "end_lineno", None) is None:
            return type(node).__name__
        start = self.line_starts[node.lineno - 1] + node.col_offset
        end = self.line_starts[node.end_lineno - 1] + node.end_col_offset
        return self.encoded[start:end].decode("utf-8", errors="replace")

    def _key(self, node: ast.AST) -> tuple[str, str]:
        """Names the polynomial a subtree's numerator is: equal text (up to spaces), equal polynomial."""
        return ("text", "".join(self._segment(node).split()))

    def _fail(self, node: ast.AST, why: str) -> ScenarioError:
        segment = self._segment(node)
        shown = repr(segment) if len(segment) <= 120 else _short(segment)
        return ScenarioError(f"{self.where}: {why}: {shown}")

    def _value(self, node: ast.Name) -> sympy.Expr:
        if node.id in self.names:
            return self.names[node.id]
        if node.id in self.refused:
            raise self._fail(node, self.refused[node.id])
        declared = ", ".join(sorted(self.names)) or "none"
        raise self._fail(node, f"undeclared name (declared: {declared})")

    def _tick(self) -> None:
        if time.monotonic() > self.deadline:
            raise TooLargeError(
                f"{self.where}: building the expression took more than {MAX_SECONDS:g} s"
            )

    def bound(self, node: ast.AST) -> ExpansionBound:
        """Bounds on what ``node`` expands to, from the tree alone (nothing is built).

        Refuses what is outside the grammar with the same messages as :meth:`build`.
        """
        while isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            node = node.operand
        if isinstance(node, ast.Constant):
            self._literal(node)  # validates the literal (and its size) without building on it
            return _CONSTANT
        if isinstance(node, ast.Name):
            return self._name_bound(node)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            return _pow(self.bound(node.left), self._exponent(node.right), self._key(node.left))
        if isinstance(node, ast.BinOp) and isinstance(node.op, _SUM):
            out = None
            for _, operand in _chain(node, _SUM):
                part = self.bound(operand)
                out = part if out is None else _add(out, part)
            return out
        if isinstance(node, ast.BinOp) and isinstance(node.op, _PRODUCT):
            out = None
            for op, operand in _chain(node, _PRODUCT):
                part = self.bound(operand)
                if op is ast.Div:
                    part = _invert(part, self._key(operand))
                out = part if out is None else _mul(out, part)
            return out
        return self.build(node)  # not in the grammar: raises with the message of build

    def _name_bound(self, node: ast.Name) -> ExpansionBound:
        value = self._value(node)
        if node.id not in self.name_bounds:
            if not getattr(value, "free_symbols", True):
                self.name_bounds[node.id] = _CONSTANT
            elif getattr(value, "is_Symbol", False):
                self.name_bounds[node.id] = ExpansionBound(1, 1, {}, frozenset({value.name}))
            else:
                try:
                    self.name_bounds[node.id] = expansion_bound(value)
                except RecursionError:
                    raise TooLargeError(
                        f"{self.where}: {node.id!r} stands for an expression nested too deeply"
                    ) from None
        return self.name_bounds[node.id]

    def build(self, node: ast.AST) -> sympy.Expr:
        self._tick()
        if isinstance(node, ast.Constant):
            return self._literal(node)
        if isinstance(node, ast.Name):
            return self._value(node)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            sign = 1
            while isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
                sign = -sign if isinstance(node.op, ast.USub) else sign
                node = node.operand
            operand = self.build(node)
            return -operand if sign < 0 else operand
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, ast.Pow):
                return self._power(node)
            if isinstance(node.op, _SUM):
                terms = [
                    -self.build(x) if op is ast.Sub else self.build(x)
                    for op, x in _chain(node, _SUM)
                ]
                return sympy.Add(*terms)
            if isinstance(node.op, _PRODUCT):
                return sympy.Mul(*(self._factor(op, x) for op, x in _chain(node, _PRODUCT)))
            raise self._fail(node, "operator not allowed (use + - * / and **)")
        if isinstance(node, ast.Call):
            raise self._fail(node, "function calls are not allowed")
        raise self._fail(node, "not allowed in an expression")

    def _factor(self, op, node: ast.AST) -> sympy.Expr:
        value = self.build(node)
        if op is not ast.Div:
            return value
        if value == 0:
            raise self._fail(node, "division by zero")
        return 1 / value

    def _power(self, node: ast.BinOp) -> sympy.Expr:
        n = self._exponent(node.right)
        base = self.build(node.left)
        coefficient = base.as_coeff_Mul()[0] if base.is_Mul or base.is_Number else sympy.S.One
        if coefficient.is_Rational and abs(coefficient) != 1:
            # sympy computes coefficient**n at once; sums and products of numbers only add
            # sizes, so this budget bounds every number the expression makes.
            self.constant_bits += (coefficient.p.bit_length() + coefficient.q.bit_length()) * abs(n)
            if self.constant_bits > MAX_CONSTANT_BITS:
                raise TooLargeError(
                    f"{self.where}: the powers of numbers up to {self._segment(node)[:120]!r} "
                    f"make numbers of {self.constant_bits} bits, more than the limit "
                    f"{MAX_CONSTANT_BITS}"
                )
        if n < 0 and base == 0:
            raise self._fail(node, "division by zero")
        return base**n

    def _literal(self, node: ast.Constant) -> sympy.Rational:
        if id(node) not in self.literals:
            self.literals[id(node)] = self._new_literal(node)
        return self.literals[id(node)]

    def _new_literal(self, node: ast.Constant) -> sympy.Rational:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self._fail(node, "only integer and decimal numbers are allowed")
        # Exact from the source text: 0.1 is 1/10, not the nearest double.
        text = self._segment(node).replace("_", "")
        digits = sum(ch.isdigit() for ch in re.split(r"[eE]", text)[0])
        if digits > MAX_LITERAL_DIGITS:
            raise TooLargeError(
                f"{self.where}: number {text[:40]!r}... has {digits} digits, more than the limit "
                f"{MAX_LITERAL_DIGITS}"
            )
        exponent = re.search(r"[eE]([+-]?\d+)$", text)
        if exponent and abs(int(exponent.group(1))) > MAX_LITERAL_EXPONENT:
            raise TooLargeError(
                f"{self.where}: number {text!r} has a decimal exponent beyond the limit "
                f"{MAX_LITERAL_EXPONENT}"
            )
        try:
            return sympy.Rational(text)
        except (TypeError, ValueError):
            raise self._fail(node, "not an exact decimal number") from None

    def _exponent(self, node: ast.AST) -> int:
        sign = 1
        inner = node
        if isinstance(inner, ast.UnaryOp) and isinstance(inner.op, ast.USub | ast.UAdd):
            sign = -1 if isinstance(inner.op, ast.USub) else 1
            inner = inner.operand
        if not (
            isinstance(inner, ast.Constant)
            and isinstance(inner.value, int)
            and not isinstance(inner.value, bool)
        ):
            raise self._fail(node, "exponent must be an integer literal")
        if inner.value > MAX_EXPONENT:
            raise TooLargeError(
                f"{self.where}: exponent {self._segment(node)!r} is larger than the limit "
                f"{MAX_EXPONENT}"
            )
        return sign * inner.value


# --------------------------------------------------------------------------- the other way: text


class _SharedPrinter(StrPrinter):
    """sympy's ``str``, each distinct subexpression printed once (a node's text is a function
    of the node: the same text as ``str``)."""

    def __init__(self):
        super().__init__()
        self._texts: dict = {}

    def _print(self, expr, **kwargs):
        if kwargs or getattr(expr, "is_Atom", False):
            # Atoms are cheap, and a Float's text depends on its nesting level (full precision
            # at the top only): only compound nodes are shared.
            return super()._print(expr, **kwargs)
        try:
            return self._texts[expr]
        except KeyError:
            text = self._texts[expr] = super()._print(expr)
            return text
        except TypeError:  # not hashable
            return super()._print(expr)


def fold_rational(expr, *, symbol, rational, add, mul, power, cache: dict, otherwise):
    """The value of a rational sympy expression, folded bottom up, each distinct node once.

    ``symbol(s)`` and ``rational(q)`` give the leaves' values; ``add(values)`` and
    ``mul(values)`` a sum's and a product's from its arguments' values; ``power(value, n)``
    an integer power's.  Any other node raises ``otherwise(node)`` (an exception).  ``cache``
    maps nodes to values and is filled (pass one across calls to share subexpressions).
    """

    def walk(e):
        if e in cache:
            return cache[e]
        if e.is_Symbol:
            out = symbol(e)
        elif e.is_Rational:
            out = rational(e)
        elif e.is_Add:
            out = add([walk(a) for a in e.args])
        elif e.is_Mul:
            out = mul([walk(a) for a in e.args])
        elif e.is_Pow and e.exp.is_Integer:
            out = power(walk(e.base), int(e.exp))
        else:
            raise otherwise(e)
        cache[e] = out
        return out

    return walk(expr)


def texts(exprs) -> list[str]:
    """``[str(e) for e in exprs]``, with the subexpressions they share printed once.

    The certificates' large rational functions repeat their factors (a later conic's relations
    share one Cramer determinant): printed this way, five conics' tower takes a tenth of the time.
    """
    printer = _SharedPrinter()
    return [printer.doprint(e) for e in exprs]
