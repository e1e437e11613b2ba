"""The scripts under bench/ as modules, for the tests that check what they print or compute.

bench/ is not a package (its scripts run as ``python bench/x.py``), so a test loads one by path.
The module is registered in ``sys.modules`` under its name: dataclasses resolve their module by
name, and a multiprocessing pool pickles its jobs by module name (forked workers).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parent.parent / "bench"


def load(name: str):
    """``bench/<name>.py`` as the module ``name`` (loaded once)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
