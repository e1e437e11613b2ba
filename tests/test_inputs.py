"""Bounded, checked inputs: reference files, the memory budget, divergence, sweep left-overs.

Every case ends as a one-line error that names the key (and the file and line)
or as a finite run; nothing may hang, fill the memory or write a NaN.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from fricomp import _io, bench, cli, config, montecarlo
from fricomp.cli import main
from fricomp.config import ConfigError
from fricomp.sweep import run_sweep

ARRAY = {"reference": {"kind": "array", "file": "ref.csv"}}


def _array_scenario(tmp_path, content: bytes | None = None, name: str = "ref.csv", **kw):
    if content is not None:
        (tmp_path / name).write_bytes(content)
    return config.from_dict({"reference": {"kind": "array", "file": name}}, base_dir=tmp_path, **kw)


# --------------------------------------------------------------------------- reference files


def test_a_fifo_is_refused_at_once(tmp_path):
    os.mkfifo(tmp_path / "ref.csv")
    start = time.monotonic()
    with pytest.raises(ConfigError, match=r"^reference\.file: is not a regular file"):
        _array_scenario(tmp_path)
    assert time.monotonic() - start < 5  # no writer ever comes: reading would hang for good


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/null"])
def test_a_device_is_refused_before_it_is_read(tmp_path, device):
    with pytest.raises(ConfigError, match=r"^reference\.file: is not a regular file"):
        _array_scenario(tmp_path, name=device)


def test_a_directory_is_refused(tmp_path):
    (tmp_path / "d").mkdir()
    with pytest.raises(ConfigError, match=r"^reference\.file: is a directory"):
        _array_scenario(tmp_path, name="d")


def test_not_utf8_names_the_file_and_line(tmp_path):
    with pytest.raises(ConfigError) as err:
        _array_scenario(tmp_path, b"0.0\n0.5\n\xff\xfe1.0\n")
    assert str(err.value) == "reference.file: line 3 of ref.csv: not UTF-8 text (byte 0xff)"


def test_a_nul_byte_names_the_line(tmp_path):
    with pytest.raises(ConfigError, match=r"^reference\.file: line 2 of ref\.csv: not a number"):
        _array_scenario(tmp_path, b"0.0\n0.\x005\n")


def test_a_field_beyond_the_csv_limit_names_the_line(tmp_path):
    with pytest.raises(ConfigError, match=r"^reference\.file: line 2 of ref\.csv: not CSV"):
        _array_scenario(tmp_path, b'0.0\n"' + b"1" * 200_000 + b'"\n')


def test_a_utf8_bom_is_fine(tmp_path):
    s = _array_scenario(tmp_path, "\ufeffw\n0.0\n1.0\n".encode())
    np.testing.assert_array_equal(s.reference, [0.0, 1.0])


def test_a_file_over_the_size_limit_is_refused_unread(tmp_path, monkeypatch):
    monkeypatch.setattr(config, "REFERENCE_FILE_MAX", 1000)
    with pytest.raises(ConfigError, match=r"^reference\.file: is larger than"):
        _array_scenario(tmp_path, b"0.5\n" * 300)


def test_more_values_than_the_budget_holds_are_refused_while_reading(tmp_path):
    budget = 100 * config.BYTES_PER_SAMPLE
    _array_scenario(tmp_path, b"0.5\n" * 100, memory_budget=budget)
    with pytest.raises(ConfigError, match=r"^reference\.file: needs about .* above the memory budget"):
        _array_scenario(tmp_path, b"0.5\n" * 101, memory_budget=budget)


def test_the_config_file_itself_must_be_utf8(tmp_path, capsys):
    (tmp_path / "bad.toml").write_bytes(b'description = "\xff"\n')
    assert main(["simulate", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not UTF-8 text" in err and "Traceback" not in err


# --------------------------------------------------------------------------- the memory budget


def _scenario(**sections):
    base = {"reference": {"kind": "step"}, "simulation": {"duration": 1.0}}
    for k, v in sections.items():
        base[k] = {**base.get(k, {}), **v}
    return base


def test_a_run_above_the_budget_is_refused_before_anything_is_allocated():
    with pytest.raises(ConfigError) as err:
        config.from_dict(_scenario(simulation={"duration": 1e6, "period": 1e-4}))
    assert err.value.key == "simulation.duration"
    assert "above the memory budget of 2 GiB (raise it with --memory-budget)" in str(err.value)


def test_the_budget_can_be_raised():
    data = _scenario(simulation={"duration": 2e4})  # 2e7 samples: 4.3 GiB
    with pytest.raises(ConfigError, match="memory budget"):
        config.from_dict(data, memory_budget=2**30)
    assert config.BYTES_PER_SAMPLE * 2e7 > 2**30
    # validation alone is cheap with a budget that admits it (the reference is 8 bytes a sample)
    s = config.from_dict({**data, "simulation": {"duration": 200.0}}, memory_budget=2**30)
    assert s.samples == 200_000


def test_pretraining_counts_against_the_budget():
    data = _scenario(controller={"kind": "neurofuzzy", "pretrain": {"duration": 1e6}})
    with pytest.raises(ConfigError) as err:
        config.from_dict(data)
    assert err.value.key == "controller.pretrain.duration"


@pytest.mark.parametrize("excitation", ["levels", "chirp"])
def test_pretraining_shorter_than_a_period_is_refused(excitation):
    data = _scenario(controller={"kind": "neurofuzzy", "pretrain": {"duration": 1e-4, "excitation": excitation}})
    with pytest.raises(ConfigError, match=r"^controller\.pretrain\.duration: must be at least one period"):
        config.from_dict(data)


def test_pretraining_at_a_slow_period_runs(tmp_path, capsys):
    """A period of 1 s used to divide by zero in the excitation (0.5 s levels): now one sample a level."""
    data = _scenario(
        controller={"kind": "neurofuzzy", "pretrain": {"duration": 3.0}}, simulation={"duration": 5.0, "period": 1.0}
    )
    s = config.from_dict(data)
    res = s.run()
    assert res.t.size == 5
    assert res.first_nonfinite() is None


def test_the_cli_memory_budget_option(tmp_path, capsys):
    toml = tmp_path / "long.toml"
    toml.write_text('[reference]\nkind = "step"\n[simulation]\nduration = 20000.0\n')
    assert main(["simulate", str(toml), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "long.toml: simulation.duration: needs about" in err and err.count("\n") == 1
    assert main(["simulate", str(toml), "--memory-budget", "nan", "--out", str(tmp_path / "o")]) == 2
    assert "--memory-budget" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_substeps_limit_is_the_cores():
    from fricomp._c import lib

    config.from_dict(_scenario(simulation={"substeps": lib.FC_MAX_SUBSTEPS}))
    with pytest.raises(ConfigError, match=rf"^simulation\.substeps: must be <= {lib.FC_MAX_SUBSTEPS}"):
        config.from_dict(_scenario(simulation={"substeps": lib.FC_MAX_SUBSTEPS + 1}))


# --------------------------------------------------------------------------- divergence


DIVERGING = {
    "huge-amplitude": '[reference]\nkind = "sine"\namplitude = 1e308\n[simulation]\nduration = 1.0\n',
    "huge-load": '[reference]\nkind = "step"\n[load]\ntorque = 1e308\n[simulation]\nduration = 1.0\n'
    "[plant]\ntorque_limit = inf\n",
}


def _simulate_in_a_child(tmp_path, name: str, scenario: str):
    """``fricomp simulate NAME.toml --out o`` in tmp_path, in a fresh interpreter where a RuntimeWarning is an error."""
    (tmp_path / f"{name}.toml").write_text(scenario)
    return subprocess.run(
        [sys.executable, "-W", "error::RuntimeWarning", "-m", "fricomp.cli", "simulate", f"{name}.toml", "--out", "o"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.parametrize("name", list(DIVERGING))
def test_a_diverging_run_is_exit_3_with_one_line_and_nothing_written(tmp_path, name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy RuntimeWarning may precede the one line
        r = _simulate_in_a_child(tmp_path, "d", DIVERGING[name])
    assert r.returncode == cli.EXIT_DIVERGED, r.stderr
    assert r.stderr.startswith("fricomp: error: d.toml: the simulation diverged: ") and r.stderr.count("\n") == 1
    assert "is not finite from t = " in r.stderr or "ran away at t = " in r.stderr
    assert not (tmp_path / "o" / "simulate" / "d").exists()
    assert list((tmp_path / "o" / "simulate").glob(".*")) == [] if (tmp_path / "o" / "simulate").exists() else True


def test_first_nonfinite_names_the_earliest_signal():
    import fricomp as fc

    res = fc.Simulation(fc.Plant(), fc.PIController()).run(np.ones(20))
    assert res.first_nonfinite() is None
    res.friction[7] = np.inf
    res.torque[9] = np.nan
    assert res.first_nonfinite() == ("friction", 7)


# --------------------------------------------------------------------------- sweeps


def test_a_corrupt_state_file_is_one_line_that_says_how_to_start_fresh(tmp_path, capsys):
    target = tmp_path / "montecarlo"
    state = bench.sweep_state_file(target)
    specs = montecarlo.montecarlo_specs(cases=1, seed=1, controllers=("pi",))
    run_sweep(specs, montecarlo.montecarlo_case, state, workers=1, progress=False)
    with open(state, "a") as fh:
        fh.write("{not json\n" + state.read_text().splitlines()[0] + "\n")
    args = ["montecarlo", "--cases", "1", "--controllers", "pi", "--out", str(tmp_path), "--no-plots", "--workers", "1"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "is not a sweep record" in err and "--fresh" in err
    assert not target.exists() and state.exists()  # the earlier results are not thrown away
    assert main(args + ["--fresh"]) == 0
    assert (target / "summary.md").exists()


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_left_overs_of_a_killed_run_are_cleaned_up_and_a_live_run_is_not_touched(tmp_path):
    target = tmp_path / "res"
    dead = _dead_pid()
    stale = tmp_path / f".res.{dead}.abcd1234.partial"
    stale.mkdir()
    (stale / "half.csv").write_text("1,2\n")
    live = tmp_path / f".res.{os.getppid()}.efgh5678.partial"  # another run still at work
    live.mkdir()
    with cli.output_directory(target) as tmp:
        (tmp / "x.txt").write_text("done")
    assert not stale.exists() and live.exists()
    assert (target / "x.txt").read_text() == "done"


def test_a_previous_result_moved_aside_by_a_killed_replace_is_restored(tmp_path):
    target = tmp_path / "res"
    old = tmp_path / f".res.{_dead_pid()}.abcd1234.old"  # killed between the two renames
    old.mkdir()
    (old / "x.txt").write_text("previous")
    with pytest.raises(RuntimeError):
        with cli.output_directory(target):
            raise RuntimeError("this run fails too")
    assert (target / "x.txt").read_text() == "previous" and not old.exists()


def test_pool_workers_end_when_the_main_process_is_killed(tmp_path):
    pids = tmp_path / "pids"
    script = textwrap.dedent(f"""
        import os, time
        from fricomp.sweep import run_sweep
        import tests_helper_sleep as h
        run_sweep([{{"id": str(i)}} for i in range(8)], h.sleepy, {str(tmp_path / "c.jsonl")!r},
                  workers=2, progress=False)
    """)
    (tmp_path / "tests_helper_sleep.py").write_text(
        textwrap.dedent(f"""
        import os, time
        def sleepy(spec):
            with open({str(pids)!r}, "a") as fh:
                fh.write(f"{{os.getpid()}}\\n")
            time.sleep(60)
            return {{}}
    """)
    )
    main_proc = subprocess.Popen(
        [sys.executable, "-c", script], cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(tmp_path))
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not pids.exists() or len(pids.read_text().split()) < 2):
        time.sleep(0.1)
    workers = [int(p) for p in pids.read_text().split()]
    assert len(workers) == 2
    main_proc.send_signal(signal.SIGKILL)
    main_proc.wait()
    deadline = time.monotonic() + 10
    alive = workers
    while alive and time.monotonic() < deadline:
        time.sleep(0.1)
        alive = [p for p in workers if _io._pid_alive(p) and not _is_zombie(p)]
    assert alive == [], "pool workers outlived the killed main process"


def _is_zombie(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] == "Z"
    except OSError:
        return True


# --------------------------------------------------------------------------- logs


def test_progress_is_plain_lines_when_stderr_is_not_a_terminal(monkeypatch):
    import io

    from fricomp import progress

    monkeypatch.setattr(progress, "PLAIN_EVERY", 0.0)
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    with progress.Progress("run", enabled=True, delay=0.0) as bar:
        bar.total = 10
        for _ in range(3):
            bar.update(2)
    text = err.getvalue()
    assert "\r" not in text and "\x1b" not in text
    assert text.splitlines() == ["run: 2/10 samples", "run: 4/10 samples", "run: 6/10 samples"]


def test_the_version_is_written_once():
    import importlib.metadata

    import fricomp

    assert importlib.metadata.version("fricomp") == fricomp.__version__
    text = (Path(__file__).parents[1] / "pyproject.toml").read_text()
    assert 'dynamic = ["version"]' in text and fricomp.__version__ not in text


def test_metrics_of_huge_but_finite_errors_stay_finite_or_stop_the_cli(tmp_path):
    from fricomp import metrics

    m = metrics.tracking(np.full(10, 1.3e154), np.zeros(10), 0.001)
    assert m["rms_error"] == pytest.approx(1.3e154) and np.isfinite(m["ise"])
    assert metrics.tracking(np.ones(3), np.zeros(3), 0.1)["iae"] == 3 * 0.1  # plain formulas below 1e150
    r = _simulate_in_a_child(
        tmp_path, "h", '[reference]\nkind = "step"\namplitude = 1e160\n[simulation]\nduration = 5.0\n'
    )
    assert r.returncode == cli.EXIT_DIVERGED, r.stderr
    assert "metric ise is infinite" in r.stderr and r.stderr.count("\n") == 1
