"""The numeric core stays pure numpy, and its docstring examples hold."""

import doctest
import subprocess
import sys

import pytest

import viewinv.numeric._validate
import viewinv.numeric.camera
import viewinv.numeric.invariant
import viewinv.numeric.line
import viewinv.numeric.position

MODULES = [
    viewinv.numeric._validate,
    viewinv.numeric.camera,
    viewinv.numeric.invariant,
    viewinv.numeric.line,
    viewinv.numeric.position,
]


@pytest.mark.parametrize("module", MODULES, ids=lambda m: m.__name__)
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0


def test_numeric_core_imports_neither_scipy_nor_matplotlib_nor_sympy():
    code = (
        "import sys, viewinv.numeric; "
        "print(sorted(m for m in ('scipy', 'matplotlib', 'sympy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
