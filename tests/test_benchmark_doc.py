"""docs/benchmark.md's and README's `fricomp bench` tables are what `fricomp bench` gives now.

The neuro-fuzzy row was once left at an older default's figures (triangle stuck 1.23 s where
the default gives 0.005 s); this reruns the bench's cases behind the tables (every controller
on the paper preset's three references, and the sine and the triangle on every friction
model: 66 cases, about 3 s) so that a change of the default, of a baseline or of the plant
shows up here until the tables are regenerated.
"""

from __future__ import annotations

import pathlib

import pytest

from fricomp.bench import CONTROLLERS, FRICTIONS, LABELS, PAPER_PRESET_COLUMNS, bench_case, bench_specs

ROOT = pathlib.Path(__file__).resolve().parents[1]
# the comparison table's columns: (reference, metric), as fricomp bench writes them
DOC_COLUMNS = list(PAPER_PRESET_COLUMNS)
README_COLUMNS = [DOC_COLUMNS[i] for i in (0, 2, 4, 5, 6)]
# docs/benchmark.md's stuck-time table: the sine, then the triangle, on every friction model
STUCK_COLUMNS = [(r, f) for r in ("sine", "triangle") for f in FRICTIONS]
DOC_NAMES = {**LABELS, "neurofuzzy": "neuro-fuzzy"}
README_NAMES = {
    **LABELS,
    "oracle": "oracle (upper bound on cancellation)",
    "coulomb_ff": "Coulomb feedforward",
    "neurofuzzy": "neuro-fuzzy (default)",
}


@pytest.fixture(scope="module")
def measured():
    """{(controller, friction, reference): metrics} of the cases the tables quote."""
    specs = [s for s in bench_specs() if s["friction"] == "stribeck" or s["reference"] != "step"]
    return {(s["controller"], s["friction"], s["reference"]): bench_case(s) for s in specs}


def _row(text: str, heading: str, name: str) -> list[float]:
    section = text.split(heading, 1)[1]
    line = next(line for line in section.splitlines() if line.startswith(f"| {name} |"))
    return [float(c) for c in line.strip("|").split("|")[1:]]


def _check(values, expected, keys):
    assert len(values) == len(expected)
    for value, want, key in zip(values, expected, keys, strict=True):
        # the tables print 3 significant digits
        assert value == pytest.approx(want, rel=6e-3, abs=6e-4), key


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_benchmark_doc_comparison_row_is_the_current_bench(measured, controller):
    text = (ROOT / "docs" / "benchmark.md").read_text(encoding="utf-8")
    values = _row(text, "### Comparison table (paper preset", DOC_NAMES[controller])
    expected = [measured[(controller, "stribeck", r)][m] for r, m in DOC_COLUMNS]
    _check(values, expected, DOC_COLUMNS)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_benchmark_doc_stuck_time_row_is_the_current_bench(measured, controller):
    text = (ROOT / "docs" / "benchmark.md").read_text(encoding="utf-8")
    values = _row(text, "Stuck time per zero crossing [s] on every friction model", DOC_NAMES[controller])
    expected = [measured[(controller, f, r)]["stuck_time_per_crossing"] for r, f in STUCK_COLUMNS]
    _check(values, expected, STUCK_COLUMNS)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_readme_row_is_the_current_bench(measured, controller):
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    values = _row(text, "## Baselines and the benchmark", README_NAMES[controller])
    expected = [measured[(controller, "stribeck", r)][m] for r, m in README_COLUMNS]
    _check(values, expected, README_COLUMNS)
