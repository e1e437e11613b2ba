"""Sweeps: identical numbers on every backend, incremental results, resume after a kill."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

import fricomp as fc
from fricomp import bench, montecarlo, presets, protocol
from fricomp.cli import main
from fricomp.sweep import read_results, run_sweep

FAST = ("pi", "coulomb_ff", "friedland_park", "neurofuzzy")


def _specs(cases=3):
    return montecarlo.montecarlo_specs(cases=cases, seed=7, controllers=FAST)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    path = tmp_path_factory.mktemp("serial") / "cases.jsonl"
    return run_sweep(_specs(), montecarlo.montecarlo_case, path, workers=1, progress=False).results


def test_process_pool_gives_identical_numbers(serial, tmp_path):
    out = run_sweep(_specs(), montecarlo.montecarlo_case, tmp_path / "c.jsonl", workers=2, progress=False)
    assert out.computed == len(serial)
    assert out.results == serial  # exact equality, floats included


def test_dask_local_cluster_gives_identical_numbers(serial, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        with distributed.Client(cl) as client:
            out = run_sweep(
                _specs(), montecarlo.montecarlo_case, tmp_path / "d.jsonl", scheduler=client, progress=False
            )
    assert out.results == serial
    # and what went to disk reads back to the same numbers
    done = read_results(tmp_path / "d.jsonl")
    assert [done[s["id"]]["result"] for s in _specs()] == serial


def test_resume_after_torn_last_line(serial, tmp_path):
    path = tmp_path / "cases.jsonl"
    specs = _specs()
    run_sweep(specs, montecarlo.montecarlo_case, path, workers=1, progress=False)
    lines = path.read_bytes().splitlines(keepends=True)
    keep = 5
    path.write_bytes(b"".join(lines[:keep]) + lines[keep][: len(lines[keep]) // 2])  # killed mid-write
    out = run_sweep(specs, montecarlo.montecarlo_case, path, workers=2, progress=False)
    assert (out.reused, out.computed) == (keep, len(specs) - keep)
    assert out.results == serial
    ids = [json.loads(line)["id"] for line in path.read_text().splitlines()]
    assert sorted(ids) == sorted(s["id"] for s in specs)  # none lost, none duplicated
    again = run_sweep(specs, montecarlo.montecarlo_case, path, workers=2, progress=False)
    assert again.computed == 0 and again.results == serial


def test_duplicate_records_are_read_once_and_foreign_lines_refused(tmp_path):
    path = tmp_path / "cases.jsonl"
    rec = {"id": "a", "spec": {"id": "a", "x": 2}, "result": {"y": 4}}
    path.write_text(json.dumps(rec) + "\n" + json.dumps(rec) + "\n")
    assert list(read_results(path)) == ["a"]
    path.write_text("hello\n" + json.dumps(rec) + "\n")
    with pytest.raises(ValueError, match="not a sweep record"):
        read_results(path)


KILL_SCRIPT = """
import sys
from fricomp import montecarlo
from fricomp.sweep import run_sweep
specs = montecarlo.montecarlo_specs(cases=int(sys.argv[2]), seed=3, controllers=("pi", "neurofuzzy"))
run_sweep(specs, montecarlo.montecarlo_case, sys.argv[1], workers=1, progress=False)
"""


def test_killed_subprocess_sweep_resumes_without_loss_or_duplicates(tmp_path):
    path = tmp_path / "cases.jsonl"
    cases = 15
    proc = subprocess.Popen([sys.executable, "-c", KILL_SCRIPT, str(path), str(cases)])
    try:
        deadline = time.time() + 60
        while time.time() < deadline:
            if path.exists() and path.read_bytes().count(b"\n") >= 6:
                break
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    finished = read_results(path)
    specs = montecarlo.montecarlo_specs(cases=cases, seed=3, controllers=("pi", "neurofuzzy"))
    assert 6 <= len(finished) < len(specs), "the sweep was not killed half-way"
    out = run_sweep(specs, montecarlo.montecarlo_case, path, workers=2, progress=False)
    assert out.reused == len(finished) and out.computed == len(specs) - len(finished)
    ids = [json.loads(line)["id"] for line in path.read_text().splitlines()]
    assert len(ids) == len(set(ids)) == len(specs)
    # a resumed case is the same number a fresh run gives
    some = specs[0]
    assert out.results[0] == montecarlo.montecarlo_case(some)


def test_divergence_is_detected():
    # friction above the torque limit: the PI saturates for the whole run
    plant = fc.Plant(friction=fc.friction.Coulomb(coulomb=20.0))
    case = protocol.run_case(fc.PIController(), plant, None, "step")
    a = bench.assess(case, 10.0, presets.PERIOD)
    assert a["failed"] and a["saturated_time"] > 1.0 and not a["nonfinite"]
    ok = bench.assess(protocol.run_case(fc.PIController(), presets.paper_plant(), None, "step"), 10.0, presets.PERIOD)
    assert not ok["failed"] and ok["saturated_time"] < 1.0


def test_randomised_case_is_seeded_and_within_ranges():
    a = montecarlo.randomised_case("stribeck", 5, 3)
    b = montecarlo.randomised_case("stribeck", 5, 3)
    assert a["params"] == b["params"] and a["noise_seed"] == b["noise_seed"]
    p = a["params"]
    assert 0.7 * 0.0143 <= p["inertia"] <= 1.3 * 0.0143
    assert 0.7 * 0.9385 <= p["damping"] <= 1.3 * 0.9385
    assert 0.15 <= p["coulomb"] <= 0.45 and p["breakaway"] >= p["coulomb"]
    assert 0.025 <= p["stribeck_velocity"] <= 0.1
    for name in bench.FRICTIONS:
        montecarlo.randomised_case(name, 1, 0)  # every family can be drawn


def test_bench_small_writes_tables_and_plots(tmp_path):
    rows, out = bench.run_bench(
        tmp_path,
        workers=1,
        progress=False,
        controllers=("pi", "coulomb_ff"),
        frictions=("coulomb", "stribeck"),
        references=("sine", "step"),
    )
    assert out.computed == 8
    table = (tmp_path / "table.md").read_text()
    assert "Paper preset" in table and "| Coulomb FF |" in table
    csv_lines = (tmp_path / "results.csv").read_text().splitlines()
    assert len(csv_lines) == 9 and csv_lines[0].startswith("controller,friction,reference,rms_error")
    for name in ("zero_crossings_sine.png", "step_response.png", "bar_rms_error.png", "bar_settling_time.png"):
        assert (tmp_path / name).stat().st_size > 1000


def test_montecarlo_cli_writes_and_resumes(tmp_path, capsys):
    # an interrupted earlier run left 3 finished cases in the state file beside the target
    specs = montecarlo.montecarlo_specs(cases=2, seed=1, controllers=("pi", "coulomb_ff"))
    state = bench.sweep_state_file(tmp_path / "montecarlo")
    run_sweep(specs[:3], montecarlo.montecarlo_case, state, workers=1, progress=False)
    args = "montecarlo --cases 2 --controllers pi,coulomb_ff --workers 1 --no-plots".split() + ["--out", str(tmp_path)]
    assert main(args) == 0
    assert "5 cases computed, 3 resumed" in capsys.readouterr().out
    summary = (tmp_path / "montecarlo" / "summary.md").read_text()
    assert "| PI | 0/2 | 0/2 |" in summary
    assert len((tmp_path / "montecarlo" / "cases.jsonl").read_text().splitlines()) == 8
    assert not state.exists()  # the state file goes once the run is complete
    assert list(tmp_path.glob(".*")) == []


def test_state_file_of_other_code_is_not_resumed(tmp_path, capsys):
    target = tmp_path / "montecarlo"
    stale = tmp_path / ".montecarlo.0123456789abcdef.cases.jsonl"  # an interrupted run of other code
    specs = montecarlo.montecarlo_specs(cases=1, seed=1, controllers=("pi",))
    run_sweep(specs, montecarlo.montecarlo_case, stale, workers=1, progress=False)
    assert bench.sweep_state_file(target) != stale
    assert main(["montecarlo", "--cases", "1", "--controllers", "pi", "--out", str(tmp_path), "--no-plots"]) == 0
    assert "2 cases computed, 0 resumed" in capsys.readouterr().out
    assert not stale.exists()


@pytest.mark.parametrize(
    "argv,message",
    [
        (["bench", "--workers", "0"], "--workers: must be >= 1"),
        (["montecarlo", "--cases", "0"], "--cases: must be >= 1"),
        (["montecarlo", "--controllers", "pi,magic"], "--controllers: unknown magic"),
        (["montecarlo", "--friction", "glue"], "--friction: unknown 'glue'"),
        (["montecarlo", "--sensors", "eye"], "--sensors: unknown eye"),
    ],
)
def test_cli_errors_are_one_line_and_leave_no_output(tmp_path, capsys, argv, message):
    assert main(argv + ["--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("module", ["fricomp.sweep", "fricomp.baselines"])
def test_docstring_examples(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


def test_unreachable_scheduler_is_a_one_line_error_and_leaves_nothing(tmp_path, capsys, monkeypatch):
    pytest.importorskip("dask.distributed")
    from fricomp import sweep

    monkeypatch.setattr(sweep, "DASK_CONNECT_TIMEOUT", "1s")
    out = tmp_path / "a" / "b"
    assert main(["bench", "--scheduler", "tcp://127.0.0.1:1", "--out", str(out), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fricomp: error: --scheduler tcp://127.0.0.1:1") and err.count("\n") == 1
    assert not (tmp_path / "a").exists()
