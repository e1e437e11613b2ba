"""The fricomp command line, run as a user would (a subprocess), plus its atomic-output machinery."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from fricomp import cli, config
from fricomp.config import ConfigError
from fricomp.experiments import EXPERIMENTS, Experiment

REQUIRED = {"t", "reference", "velocity", "torque"}


def fricomp(*args, cwd):
    env = dict(os.environ, COLUMNS="200")
    return subprocess.run(
        [sys.executable, "-m", "fricomp.cli", *map(str, args)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return repr(v)


def to_toml(data: dict, prefix: str = "") -> str:
    """Enough TOML for these tests: nested tables of scalars and arrays."""
    lines, tables = [], []
    for k, v in data.items():
        (tables if isinstance(v, dict) else lines).append((k, v))
    out = "".join(f"{k} = {toml_value(v)}\n" for k, v in lines)
    for k, v in tables:
        name = f"{prefix}.{k}" if prefix else k
        out += f"\n[{name}]\n" + to_toml(v, name)
    return out


GOOD = {
    "description": "test scenario",
    "plant": {"friction": {"model": "stribeck"}},
    "reference": {"kind": "step", "amplitude": 1.0},
    "simulation": {"duration": 0.5},
}

# (id, TOML text, key the one-line message must name)
BAD_FILES = [
    ("unknown-key", to_toml({**GOOD, "plant": {"inertai": 0.01}}), "plant.inertai"),
    ("bool-as-number", to_toml({**GOOD, "plant": {"damping": True}}), "plant.damping"),
    ("nan", to_toml({**GOOD, "plant": {"inertia": math.nan}}), "plant.inertia"),
    ("inf-duration", to_toml({**GOOD, "simulation": {"duration": math.inf}}), "simulation.duration"),
    ("zero-period", to_toml({**GOOD, "simulation": {"duration": 1.0, "period": 0.0}}), "simulation.period"),
    ("negative-inertia", to_toml({**GOOD, "plant": {"inertia": -1.0}}), "plant.inertia"),
    ("unknown-model", to_toml({**GOOD, "plant": {"friction": {"model": "stribek"}}}), "plant.friction.model"),
    ("missing-kind", to_toml({**GOOD, "reference": {"amplitude": 1.0}}), "reference.kind"),
    ("not-toml", "[plant\ninertia = ", "invalid TOML"),
]


@pytest.mark.parametrize("command", [[], ["run"], ["simulate"], ["list"]], ids=["fricomp", "run", "simulate", "list"])
def test_help(command, tmp_path):
    r = fricomp(*command, "--help", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("usage: fricomp") and "--out" in r.stdout
    assert r.stderr == ""


@pytest.mark.parametrize("text, key", [b[1:] for b in BAD_FILES], ids=[b[0] for b in BAD_FILES])
def test_bad_config_exits_2_with_one_line_and_no_output(text, key, tmp_path):
    (tmp_path / "bad.toml").write_text(text)
    r = fricomp("simulate", "bad.toml", "--out", "out", cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("fricomp: error: ") and key in lines[0]
    assert "Traceback" not in r.stderr and r.stdout == ""
    assert not (tmp_path / "out").exists()


def test_bad_config_leaves_previous_output_intact(tmp_path):
    previous = tmp_path / "out" / "simulate" / "bad"
    previous.mkdir(parents=True)
    (previous / "pi.csv").write_text("old result\n")
    (tmp_path / "bad.toml").write_text(BAD_FILES[0][1])
    r = fricomp("simulate", "bad.toml", "--out", "out", cwd=tmp_path)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1
    assert (previous / "pi.csv").read_text() == "old result\n"
    assert sorted(p.name for p in (tmp_path / "out" / "simulate").iterdir()) == ["bad"]


@pytest.mark.parametrize(
    "args, text",
    [
        (["bogus"], "invalid choice"),
        (["run"], "required"),
        (["run", "paper-fig99"], "paper-fig99"),
        (["simulate", "no-such.toml"], "no-such.toml"),
        (["simulate", "paper", "--speed", "2"], "--speed"),
        ([], "required"),
    ],
    ids=["unknown-command", "missing-name", "unknown-experiment", "missing-file", "unknown-option", "nothing"],
)
def test_usage_errors(args, text, tmp_path):
    r = fricomp(*args, cwd=tmp_path)
    assert r.returncode == 2
    assert len(r.stderr.splitlines()) == 1 and r.stderr.startswith("fricomp: error: ") and text in r.stderr
    assert "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def test_run_paper_fig5(tmp_path):
    r = fricomp("run", "paper-fig5", "--out", "tmp", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "tmp" / "paper" / "fig5"
    assert sorted(p.name for p in out.iterdir()) == [
        "fig5.png",
        "friction.csv",
        "metrics.json",
        "pi_friction.csv",
        "pi_no_friction.csv",
    ]
    assert (out / "fig5.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for name in ("pi_no_friction", "pi_friction"):
        header, rows = read_csv(out / f"{name}.csv")
        assert REQUIRED <= set(header) and len(rows) == 10_000
    header, rows = read_csv(out / "friction.csv")
    assert header == ["velocity", "torque"]
    curve = {float(v): float(t) for v, t in rows}
    assert max(curve.values()) == pytest.approx(0.5, abs=1e-3)  # breakaway just above w = 0
    assert curve[max(curve)] == pytest.approx(0.3, abs=1e-9)  # Coulomb level at 1 rad/s
    m = json.loads((out / "metrics.json").read_text())
    clean, rough = m["pi_no_friction"], m["pi_friction"]
    # the paper's claim: friction degrades the PI's step response
    assert rough["iae"] > 1.2 * clean["iae"]
    assert rough["rise_time"] > clean["rise_time"] + 0.3
    assert rough["settling_time"] > clean["settling_time"]
    assert m["degradation"]["velocity_at_1s"]["friction"] < m["degradation"]["velocity_at_1s"]["no_friction"]
    assert m["friction"] == {
        "model": "stribeck",
        "coulomb": 0.3,
        "breakaway": 0.5,
        "stribeck_velocity": 0.05,
        "exponent": 2.0,
        "viscous": 0.0,
    }


def test_simulate_shipped_config(tmp_path):
    r = fricomp("simulate", "encoder-noise", "--out", "o", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout == "" and r.stderr == ""
    out = tmp_path / "o" / "simulate" / "encoder-noise"
    assert sorted(p.name for p in out.iterdir()) == ["encoder-noise.toml", "metrics.json", "pi.csv", "response.png"]
    header, rows = read_csv(out / "pi.csv")
    assert header == ["t", "reference", "velocity", "measured", "torque", "friction", "load"]
    assert len(rows) == 10_000
    m = json.loads((out / "metrics.json").read_text())
    assert m["metrics_kind"] == "step" and m["samples"] == 10_000 and "rise_time" in m["metrics"]
    assert (out / "encoder-noise.toml").read_text() == config.resolve("encoder-noise").read_text()


def test_simulate_file_replaces_previous_output(tmp_path):
    (tmp_path / "mine.toml").write_text(to_toml(GOOD))
    old = tmp_path / "out" / "simulate" / "mine"
    old.mkdir(parents=True)
    (old / "stale.txt").write_text("from an older run")
    r = fricomp("simulate", "mine.toml", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"wrote {Path('out') / 'simulate' / 'mine'}"
    assert sorted(p.name for p in old.iterdir()) == ["metrics.json", "mine.toml", "pi.csv", "response.png"]
    assert sorted(p.name for p in old.parent.iterdir()) == ["mine"]


def test_list(tmp_path):
    r = fricomp("list", cwd=tmp_path)
    assert r.returncode == 0
    for name in list(EXPERIMENTS) + list(config.shipped_configs()):
        assert f"  {name} " in r.stdout


# --------------------------------------------------------------------------- in process: failures mid-run


def _failing(out_dir, progress):
    (out_dir / "half.csv").write_text("partial")
    raise ConfigError("simulation.duration", "failed half-way (test)")


def test_failed_run_leaves_no_partial_output_and_keeps_the_old(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(EXPERIMENTS, "boom", Experiment("boom", "fails", "deep/boom", _failing))
    assert cli.main(["--out", str(tmp_path / "fresh"), "run", "boom"]) == 2
    assert not (tmp_path / "fresh").exists()  # parents it created are removed again
    previous = tmp_path / "kept" / "deep" / "boom"
    previous.mkdir(parents=True)
    (previous / "result.csv").write_text("good")
    assert cli.main(["run", "boom", "--out", str(tmp_path / "kept"), "-q"]) == 2
    assert [p.name for p in previous.iterdir()] == ["result.csv"]
    assert [p.name for p in previous.parent.iterdir()] == ["boom"]
    err = capsys.readouterr().err.splitlines()
    assert err == ["fricomp: error: simulation.duration: failed half-way (test)"] * 2


def test_unexpected_error_still_cleans_up(tmp_path, monkeypatch):
    def crash(out_dir, progress):
        (out_dir / "x").write_text("partial")
        raise RuntimeError("bug")

    monkeypatch.setitem(EXPERIMENTS, "crash", Experiment("crash", "bug", "crash", crash))
    with pytest.raises(RuntimeError):
        cli.main(["run", "crash", "--out", str(tmp_path)])
    assert list(tmp_path.iterdir()) == []


def test_paper_runs_every_registered_figure(tmp_path, monkeypatch):
    calls = []

    def part(out_dir, progress):
        calls.append(out_dir.name)
        (out_dir / "done").write_text("ok")
        return {"ok": 1}

    for name in [n for n in EXPERIMENTS if n.startswith("paper-fig")]:
        monkeypatch.delitem(EXPERIMENTS, name)  # the real figures are tested on their own
    monkeypatch.setitem(EXPERIMENTS, "paper-fig8", Experiment("paper-fig8", "", "paper/fig8", part))
    monkeypatch.setitem(EXPERIMENTS, "paper-fig5", Experiment("paper-fig5", "", "paper/fig5", part))
    monkeypatch.setitem(EXPERIMENTS, "paper-fig10", Experiment("paper-fig10", "", "paper/fig10", part))
    assert cli.main(["run", "paper", "--out", str(tmp_path), "-q"]) == 0
    assert calls == ["fig5", "fig8", "fig10"]  # figure order, whatever the registration order
    for sub in calls:
        assert (tmp_path / "paper" / sub / "done").exists()
    assert json.loads((tmp_path / "paper" / "metrics.json").read_text())["fig8"] == {"ok": 1}


@pytest.mark.parametrize(
    "module",
    [
        "fricomp.config",
        "fricomp.cli",
        "fricomp.progress",
        "fricomp.experiments",
        "fricomp.experiments.common",
        "fricomp.experiments.paper_fig5",
    ],
)
def test_docstring_examples(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


@pytest.mark.parametrize(
    "argv, message",
    [
        (["bench", "--delay", "9"], "--delay: must be <= {max_delay}, got 9"),
        (["bench", "--delay", "-1"], "--delay: must be >= 0, got -1"),
        (["bench", "--torque-lag", "nan"], "--torque-lag: must be finite, got nan"),
        (["bench", "--torque-lag", "-0.5"], "--torque-lag: must be >= 0, got -0.5"),
        (["montecarlo", "--max-delay", "9"], "--max-delay: must be <= {max_delay}, got 9"),
        (["montecarlo", "--max-lag", "inf"], "--max-lag: must be finite, got inf"),
    ],
)
def test_actuator_options_are_checked_by_the_c_core(argv, message, tmp_path, capsys):
    """--delay, --torque-lag, --max-delay, --max-lag: refused by the C plant validator's rule (the C owns the
    bound FC_MAX_DELAY), one line naming the option, nothing written."""
    from fricomp._c import lib

    assert cli.main([*argv, "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err == f"fricomp: error: {message.format(max_delay=lib.FC_MAX_DELAY)}\n"
    assert not (tmp_path / "out").exists()


def test_actuator_options_at_the_c_bound_are_accepted():
    from fricomp._c import lib
    from fricomp.bench import check_plant_options

    check_plant_options(torque_lag=("--torque-lag", 0.01), delay=("--delay", lib.FC_MAX_DELAY))
    check_plant_options(torque_lag=("--max-lag", 0.0), delay=("--max-delay", 0))
