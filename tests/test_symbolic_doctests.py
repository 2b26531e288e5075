"""The examples in the symbolic engine's docstrings run and give what they show."""

import doctest
import importlib

import pytest

MODULES = [
    "viewinv.symbolic.expr",
    "viewinv.symbolic.derivation",
    "viewinv.symbolic.count",
    "viewinv.symbolic.viewpoints",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    failures, tried = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert tried > 0 and failures == 0
