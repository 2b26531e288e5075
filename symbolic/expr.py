"""A safe parser for the scenario files' expressions.

User text is never evaluated.  It is parsed with :func:`ast.parse` in
``eval`` mode and the tree is walked against a whitelist: integer and
decimal literals (taken as exact rationals from their source text, so
``0.1`` is ``1/10``), the names the caller declares, ``+ - * /``, unary
``+``/``-``, parentheses and ``**`` with an integer-literal exponent of
bounded size.  Anything else (calls, attributes, subscripts, comparisons,
``x**10**10``, names that are not declared) raises
:class:`~viewinv.errors.ScenarioError` with the place (``where``) and the
offending piece of text.  The sympy expression is built from the tree, node
by node; sympy's own parser (which calls :func:`eval`) is never used.
"""

import ast
import re
from collections.abc import Mapping

import sympy

from viewinv.errors import ScenarioError, TooLargeError

__all__ = [
    "MAX_DEGREE",
    "MAX_EXPONENT",
    "MAX_EXPRESSION_CHARS",
    "MAX_EXPRESSION_NODES",
    "MAX_LITERAL_EXPONENT",
    "parse_expression",
]

#: Longest expression text accepted, in characters.
MAX_EXPRESSION_CHARS = 2000
#: Most syntax-tree nodes accepted in one expression.
MAX_EXPRESSION_NODES = 400
#: Largest absolute integer exponent accepted in ``a**n``.
MAX_EXPONENT = 64
#: Largest total degree (of numerator plus denominator, bounded from the tree
#: before anything is built): ``((x + 1)**64)**64`` is refused, not expanded.
MAX_DEGREE = 256
#: Largest absolute decimal exponent in a literal such as ``1e-3``.
MAX_LITERAL_EXPONENT = 300

_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
}


def parse_expression(text: str, names: Mapping[str, sympy.Expr], where: str) -> sympy.Expr:
    """Parse ``text`` into a sympy expression over the declared ``names``.

    Parameters
    ----------
    text : str
        The expression, e.g. ``"x/(z - r)"``.
    names : mapping of str to sympy.Expr
        Every name the expression may use, and what it stands for (a symbol
        or an exact constant).
    where : str
        Where the text came from, for messages, e.g.
        ``"line.toml: view 1, measurements[0]"``.

    Returns
    -------
    sympy.Expr
        The expression, with exact rational coefficients.

    Raises
    ------
    ScenarioError
        If the text is not in the grammar or names something undeclared.
    TooLargeError
        If the text or its tree is larger than the stated limits.

    Examples
    --------
    >>> import sympy
    >>> x, r = sympy.symbols("x r")
    >>> parse_expression("0.5*x/(x - r)**2", {"x": x, "r": r}, "example")
    x/(2*(-r + x)**2)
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
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ScenarioError(f"{where}: not a valid expression: {text!r} ({exc.msg})") from None
    except (ValueError, RecursionError, MemoryError):
        raise ScenarioError(f"{where}: not a valid expression: {text!r}") from None
    count = sum(1 for _ in ast.walk(tree))
    if count > MAX_EXPRESSION_NODES:
        raise TooLargeError(
            f"{where}: expression has {count} syntax nodes, more than the limit "
            f"{MAX_EXPRESSION_NODES}"
        )
    builder = _Builder(text.strip(), names, where)
    degree = builder.degree(tree.body)
    if degree > MAX_DEGREE:
        raise TooLargeError(
            f"{where}: expression may have degree up to {degree}, more than the limit {MAX_DEGREE}: "
            f"{text.strip()!r}"
        )
    return builder.build(tree.body)


class _Builder:
    def __init__(self, source: str, names: Mapping[str, sympy.Expr], where: str):
        self.source = source
        self.names = names
        self.where = where

    def _segment(self, node: ast.AST) -> str:
        return ast.get_source_segment(self.source, node) or type(node).__name__

    def _fail(self, node: ast.AST, why: str) -> ScenarioError:
        return ScenarioError(f"{self.where}: {why}: {self._segment(node)!r}")

    def degree(self, node: ast.AST) -> int:
        """An upper bound of the total degree (numerator plus denominator), from the tree alone.

        Refuses what is outside the grammar with the same messages as :meth:`build`.
        """
        if isinstance(node, ast.Constant):
            self._literal(node)  # validates the literal (and its size) without building on it
            return 0
        if isinstance(node, ast.Name):
            value = self.names.get(node.id)
            return 0 if value is not None and not getattr(value, "free_symbols", True) else 1
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            return self.degree(node.operand)
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, ast.Pow):
                return abs(self._exponent(node.right)) * self.degree(node.left)
            return self.degree(node.left) + self.degree(node.right)
        return self.build(node)  # not in the grammar: raises with the message of build

    def build(self, node: ast.AST) -> sympy.Expr:
        if isinstance(node, ast.Constant):
            return self._literal(node)
        if isinstance(node, ast.Name):
            if node.id not in self.names:
                declared = ", ".join(sorted(self.names)) or "none"
                raise self._fail(node, f"undeclared name (declared: {declared})")
            return self.names[node.id]
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            operand = self.build(node.operand)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, ast.Pow):
                return self.build(node.left) ** self._exponent(node.right)
            op = _BINARY.get(type(node.op))
            if op is None:
                raise self._fail(node, "operator not allowed (use + - * / and **)")
            left, right = self.build(node.left), self.build(node.right)
            if isinstance(node.op, ast.Div) and right == 0:
                raise self._fail(node, "division by zero")
            return op(left, right)
        if isinstance(node, ast.Call):
            raise self._fail(node, "function calls are not allowed")
        raise self._fail(node, "not allowed in an expression")

    def _literal(self, node: ast.Constant) -> sympy.Rational:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self._fail(node, "only integer and decimal numbers are allowed")
        # Exact from the source text: 0.1 is 1/10, not the nearest double.
        text = self._segment(node).replace("_", "")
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
