"""Small constitutive-law and modulus expressions: checked, rewritten to code, counted in operations.

An expression is ordinary Python arithmetic, e.g. ``"k*q + kl*(q - q0 if q > q0 else 0.0)"``: numbers, names,
``+ - * / **``, comparisons, ``and``/``or``, ``a if cond else b`` (piecewise laws) and the functions in
:data:`FUNCTIONS`. Names are resolved by the caller (parameters become literals, signals become variables).
"""

from __future__ import annotations

import ast
import textwrap
from collections.abc import Callable

from .errors import GraphError

FUNCTIONS: dict[str, str] = {
    "abs": "abs",
    "min": "min",
    "max": "max",
    "sqrt": "math.sqrt",
    "exp": "math.exp",
    "log": "math.log",
    "sin": "math.sin",
    "cos": "math.cos",
    "tan": "math.tan",
    "atan": "math.atan",
    "atan2": "math.atan2",
    "tanh": "math.tanh",
    "copysign": "math.copysign",
}

_ALLOWED = (
    ast.Expression, ast.BinOp, ast.UnaryOp, ast.Compare, ast.IfExp, ast.BoolOp, ast.Call, ast.Name,
    ast.Constant, ast.Load, ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.USub, ast.UAdd, ast.Lt,
    ast.LtE, ast.Gt, ast.GtE, ast.Eq, ast.NotEq, ast.And, ast.Or,
)  # fmt: skip


def rewrite(text: str, resolve: Callable[[str], str | None], where: str) -> str:
    """Return ``text`` as Python source with every free name replaced by ``resolve(name)``.

    ``where`` names the element for error messages; an unknown name, function or construct raises
    :class:`GraphError`.
    """
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as err:
        raise GraphError(f"{where}: cannot parse expression {text!r}: {err.msg}") from None
    for node in ast.walk(tree):
        if not isinstance(node, _ALLOWED):
            raise GraphError(f"{where}: {type(node).__name__} is not allowed in expression {text!r}")
        if isinstance(node, ast.Constant) and not isinstance(node.value, int | float):
            raise GraphError(f"{where}: constant {node.value!r} in {text!r} is not a number")
        if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS):
            name = ast.unparse(node.func)
            raise GraphError(f"{where}: unknown function {name!r} in {text!r} (known: {', '.join(FUNCTIONS)})")

    class _Names(ast.NodeTransformer):
        def visit_Call(self, node: ast.Call) -> ast.AST:
            node.args = [self.visit(a) for a in node.args]
            node.func = ast.Name(FUNCTIONS[node.func.id], ast.Load())
            return node

        def visit_Name(self, node: ast.Name) -> ast.AST:
            code = resolve(node.id)
            if code is None:
                raise GraphError(f"{where}: unknown name {node.id!r} in expression {text!r}")
            return ast.parse(f"({code})", mode="eval").body

    return ast.unparse(_Names().visit(tree).body)


def count_ops(source: str) -> int:
    """Arithmetic operations in Python ``source``: binary and unary operators, comparisons, function calls."""
    ops = 0
    for node in ast.walk(ast.parse(textwrap.dedent(source))):
        if isinstance(node, ast.BinOp | ast.Call):
            ops += 1
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            ops += not isinstance(node.operand, ast.Constant)  # a negative literal costs nothing
        elif isinstance(node, ast.Compare):
            ops += len(node.ops)
        elif isinstance(node, ast.BoolOp):
            ops += len(node.values) - 1
    return ops
