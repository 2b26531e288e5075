"""The numeric core stays pure numpy (its docstring examples run in test_doctests.py)."""

import subprocess
import sys


def test_numeric_core_imports_neither_scipy_nor_matplotlib_nor_sympy():
    code = (
        "import sys, viewinv.numeric; "
        "print(sorted(m for m in ('scipy', 'matplotlib', 'sympy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
