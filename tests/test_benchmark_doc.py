"""docs/benchmark.md's and README's neuro-fuzzy comparison row is what `fricomp bench` gives for the default now.

The row was once left at an older default's figures (triangle stuck 1.23 s where the
default gives 0.005 s); this reruns the three paper-preset cases of that row (about
1 s) so that a change of the default shows up here until the tables are regenerated.
"""

from __future__ import annotations

import pathlib

import pytest

from fricomp.bench import PAPER_PRESET_COLUMNS, bench_case, bench_specs

ROOT = pathlib.Path(__file__).resolve().parents[1]
# the comparison table's columns: (reference, metric), as fricomp bench writes them
DOC_COLUMNS = list(PAPER_PRESET_COLUMNS)
README_COLUMNS = [DOC_COLUMNS[i] for i in (0, 2, 4, 5, 6)]


@pytest.fixture(scope="module")
def measured():
    specs = bench_specs(controllers=("neurofuzzy",), frictions=("stribeck",))
    return {(s["reference"], k): v for s in specs for k, v in bench_case(s).items()}


def _row(text: str, heading: str, name: str) -> list[float]:
    section = text.split(heading, 1)[1]
    line = next(line for line in section.splitlines() if line.startswith(f"| {name} |"))
    return [float(c) for c in line.strip("|").split("|")[1:]]


def _check(values, columns, measured):
    assert len(values) == len(columns)
    for value, key in zip(values, columns, strict=True):
        # the tables print 3 significant digits
        assert value == pytest.approx(measured[key], rel=6e-3, abs=6e-4), key


def test_benchmark_doc_row_is_the_current_default(measured):
    text = (ROOT / "docs" / "benchmark.md").read_text(encoding="utf-8")
    _check(_row(text, "### Comparison table (paper preset", "neuro-fuzzy"), DOC_COLUMNS, measured)


def test_readme_row_is_the_current_default(measured):
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    _check(_row(text, "## Baselines and the benchmark", "neuro-fuzzy (default)"), README_COLUMNS, measured)
