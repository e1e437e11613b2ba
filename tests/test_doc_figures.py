"""Figures the README and docs/learning.md quote, against the command they name (the project rule: no
figure a command does not reproduce).

- README, "What `make demo` shows": the Fig. 5 and Fig. 6 tables and the Fig. 8 sentence are
  `fricomp run paper`'s metrics.json (about 4 s).
- README, "The measured result": the 20-seed table is what `bench/bench_neurofuzzy.py` prints (about 1 s).
- docs/learning.md, "Identification needs excitation": the table is what `bench/identification.py`
  prints (about 1 s).

A figure is compared at the precision it is printed with: within half a unit of its last digit.
"""

from __future__ import annotations

import json
import pathlib
import re

import pytest

import bench_scripts
from fricomp import cli, presets, protocol

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
LEARNING = (ROOT / "docs" / "learning.md").read_text(encoding="utf-8")


def _as_printed(cell: str, value: float) -> None:
    """``cell`` (a printed number) is ``value`` rounded to the digits ``cell`` shows."""
    decimals = len(cell.split(".")[1]) if "." in cell else 0
    assert abs(float(cell) - value) <= 0.5 * 10.0**-decimals + 1e-9, (cell, value)


def _table(text: str, header: str) -> dict[str, list[str]]:
    """The Markdown table whose header line starts with ``header``: {first cell: the other cells}."""
    lines = text.split(header, 1)[1].split("\n\n", 1)[0].splitlines()[2:]  # past the header and the rule
    return {cells[0]: cells[1:] for cells in ([c.strip() for c in line.strip("|").split("|")] for line in lines)}


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    """metrics.json of `fricomp run paper` (what `make demo` runs)."""
    out = tmp_path_factory.mktemp("demo")
    assert cli.main(["run", "paper", "--out", str(out), "-q"]) == 0
    return json.loads((out / "paper" / "metrics.json").read_text())


@pytest.mark.parametrize(
    "header, figure, rows, columns",
    [
        (
            "| PI step, 10 s | no friction | with friction |",
            "fig5",
            [("IAE [rad]", "iae"), ("rise time 10–90 % [s]", "rise_time"), ("settling time 2 % [s]", "settling_time")],
            ("pi_no_friction", "pi_friction"),
        ),
        (
            "| step with friction, seed 1 | PI | neuro-fuzzy |",
            "fig6",
            [
                ("RMS error [rad/s]", "rms_error"),
                ("settling time 2 % [s]", "settling_time"),
                ("steady-state error [%]", "steady_state_error"),
                ("overshoot [%]", "overshoot"),
            ],
            ("pi", "neurofuzzy"),
        ),
    ],
    ids=["fig5", "fig6"],
)
def test_readme_figure_tables_are_make_demo(paper, header, figure, rows, columns):
    table = _table(README, header)
    m = paper[figure]
    for label, metric in rows:
        for printed, run in zip(table[label], columns, strict=True):
            _as_printed(printed, m[run][metric])


def test_readme_fig8_sentence_is_make_demo(paper):
    found = re.search(
        r"cuts\s+it from (\S+) ms to (\S+) ms per crossing \(seed 1, −(\S+) %\) and the RMS error by (\S+) %", README
    )
    assert found, "the README's Fig. 8 sentence is not where the test looks"
    pi_ms, nf_ms, cut, rms_cut = found.groups()
    m = paper["fig8"]
    _as_printed(pi_ms, 1e3 * m["pi"]["stuck_time_per_crossing"])
    _as_printed(nf_ms, 1e3 * m["neurofuzzy"]["stuck_time_per_crossing"])
    _as_printed(cut, 100 * m["stuck_time_reduction"])
    _as_printed(rms_cut, 100 * m["rms_error_reduction"])


def test_readme_twenty_seed_table_is_bench_neurofuzzy():
    bench = bench_scripts.load("bench_neurofuzzy")
    rows = protocol.compare_with_pi(presets.paper_neurofuzzy_controller, range(1, 21))
    section = README.split("## The measured result", 1)[1]
    assert bench.table(rows) in section
    assert f"**{sum(r['passed'] for r in rows)}/20 seeds meet every target**" in section


def test_learning_identification_table_is_bench_identification(capsys):
    identification = bench_scripts.load("identification")
    identification.main()
    printed = [line for line in capsys.readouterr().out.splitlines() if line.startswith("|")]
    assert len(printed) == 2 + len(identification.SETTINGS)  # the header, the rule, a row per setting
    section = LEARNING.split("### Identification needs excitation", 1)[1]
    block = next(b for b in section.split("\n\n") if b.startswith("|"))  # the section's first table
    documented = block.splitlines()
    assert documented == printed


def test_baselines_measured_sign_figures():
    """docs/baselines.md, (c): on the Coulomb triangle the measured sign with a 5 mrad/s dead band
    sticks slightly less than the reference sign (0.39 against 0.42 s per crossing)."""
    from fricomp.baselines import CoulombFeedforward
    from fricomp.bench import make_friction

    def stuck(controller):
        plant = presets.paper_plant(make_friction("coulomb"))
        return protocol.run_case(controller, plant, presets.paper_sensor(1), "triangle").metrics[
            "stuck_time_per_crossing"
        ]

    reference = stuck(CoulombFeedforward(pi=presets.paper_pi(), coulomb=0.3))
    measured = stuck(CoulombFeedforward(pi=presets.paper_pi(), coulomb=0.3, sign_source="measured", deadband=0.005))
    text = (ROOT / "docs" / "baselines.md").read_text(encoding="utf-8")
    found = re.search(r"sticks slightly \*less\* \((\S+) s vs (\S+) s per crossing on\s+Coulomb friction", text)
    assert found, "docs/baselines.md's sentence is not where the test looks"
    assert measured < reference
    _as_printed(found.group(1), measured)
    _as_printed(found.group(2), reference)


def test_firmware_ram_figure_is_the_struct_size():
    """docs/firmware.md's RAM of one controller in double is sizeof(fc_controller_t) of this (double) build:
    the figures of bench/bench_footprint.py drift with every field the core adds, this one shows it here."""
    from fricomp._core import ffi

    text = (ROOT / "docs" / "firmware.md").read_text(encoding="utf-8")
    found = re.search(r"RAM is one `fc_controller_t`: \*\*([\d ]+) B\*\* in float and ([\d ]+) B in double", text)
    assert found, "docs/firmware.md's RAM sentence is not where the test looks"
    assert ffi.sizeof("fc_real_t") == 8  # the package builds the core in double
    assert int(found.group(2).replace(" ", "")) == ffi.sizeof("fc_controller_t")
