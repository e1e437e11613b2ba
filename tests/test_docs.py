"""The documented API: every docstring example runs, every public name is documented."""

import doctest
import importlib
import inspect

import pytest

import fricomp

MODULES_WITH_EXAMPLES = [
    "fricomp.system",
    "fricomp.runtime",
    "fricomp.plant",
    "fricomp.friction",
    "fricomp.reference",
    "fricomp.metrics",
    "fricomp.analysis",
    "fricomp._io",
]


@pytest.mark.parametrize("module", MODULES_WITH_EXAMPLES)
def test_docstring_examples_run(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


@pytest.mark.parametrize("name", sorted(fricomp.__all__))
def test_public_names_are_documented(name):
    obj = getattr(fricomp, name)
    if inspect.ismodule(obj) or inspect.isclass(obj) or inspect.isfunction(obj):
        assert inspect.getdoc(obj), f"fricomp.{name} has no docstring"
    if inspect.isclass(obj):
        for attr, member in vars(obj).items():
            if not attr.startswith("_") and inspect.isfunction(member):
                # getdoc through the class, so an override inherits its base's documentation
                assert inspect.getdoc(getattr(obj, attr)), f"fricomp.{name}.{attr} has no docstring"
