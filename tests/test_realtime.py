"""The real-time loop rt/fricomp_rt on its simulated-motor port.

Builds it with ``make -C rt``, runs it for about 1 s at 1 kHz, and checks the
control (from the CSV log), the report and the option errors. No timing
thresholds are asserted: timing on a shared machine is not a property of the code.

Because the simulated port advances the plant by the nominal period, a run is
the core's offline closed loop with an encoder sensor, sample for sample; the
log is compared against ``fricomp.Simulation`` as an independent path through
the same core (the loop's own plumbing: counts, differentiation, order of calls).
"""
from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import fricomp as fc
from fricomp import presets

ROOT = Path(__file__).resolve().parents[1]
RT = ROOT / "rt"
EXE = RT / "build" / "fricomp_rt"
CPR = 2 ** 20
RATE = 1000.0

pytestmark = pytest.mark.skipif(shutil.which("make") is None or shutil.which("cc") is None,
                                reason="needs make and a C compiler")


@pytest.fixture(scope="module")
def exe():
    subprocess.run(["make", "-C", str(RT), "--quiet"], check=True, capture_output=True, text=True)
    assert EXE.exists()
    return EXE


def run(exe, *args, timeout=20):
    return subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, timeout=timeout)


def read_log(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def offline(controller, seconds, amplitude=1.0):
    sim = fc.Simulation(presets.paper_plant(), controller, fc.Sensor(kind="encoder", counts_per_rev=CPR),
                        period=1 / RATE)
    return sim.run(fc.reference.step(seconds, 1 / RATE, amplitude))


CONTROLLERS = {
    "pi": fc.PIController(pi=presets.paper_pi()),
    # the C loop has no pre-training of its own: the preset without the protocol's floor
    "neurofuzzy": presets.neurofuzzy_controller(jacobian_floor_fraction=None),
}


@pytest.fixture(scope="module", params=sorted(CONTROLLERS), ids=sorted(CONTROLLERS))
def step_run(request, exe, tmp_path_factory):
    log = tmp_path_factory.mktemp("rt") / f"{request.param}.csv"
    proc = run(exe, "--rate", RATE, "--seconds", 1, "--controller", request.param, "--reference", "step",
               "--amplitude", 1.0, "--cpr", CPR, "--log", log)
    return request.param, proc, read_log(log)


def test_step_exits_0_and_logs_every_sample(step_run):
    name, proc, log = step_run
    assert proc.returncode == 0, proc.stderr
    assert log.size == 1000
    assert list(log.dtype.names) == ["t", "reference", "velocity", "torque", "t1", "t2", "latency_us", "compute_us"]
    np.testing.assert_allclose(log["t"], np.arange(1000) / RATE, atol=1e-9)


def test_step_velocity_approaches_the_reference(step_run):
    name, proc, log = step_run
    assert np.all(np.isfinite(log["torque"])) and np.all(np.abs(log["torque"]) <= 10.0)
    np.testing.assert_array_equal(log["reference"], 1.0)
    tail = log["velocity"][-100:]
    assert 0.75 < tail.mean() < 1.05, f"{name}: mean velocity over the last 0.1 s {tail.mean():.3f}"
    assert abs(1.0 - log["velocity"][-1]) < abs(1.0 - log["velocity"][10])


def test_step_equals_the_offline_simulation(step_run):
    """The loop on the simulated port is fc_sim with an encoder: equal to the last bit (17-digit CSV)."""
    name, proc, log = step_run
    res = offline(CONTROLLERS[name], 1.0)
    np.testing.assert_array_equal(log["velocity"], res.measured)
    np.testing.assert_array_equal(log["torque"], res.torque)
    np.testing.assert_array_equal(log["t2"], res.t2)


def test_the_timing_report_is_printed(step_run):
    name, proc, log = step_run
    out = proc.stdout
    for line in ("timing [us]", "period ", "compute ", "latency ", "deadline misses: ", "controller faults: ",
                 "scheduling: ", "memory: "):
        assert line in out, f"{line!r} missing from the report:\n{out}"
    assert "1000 of 1000 samples" in out
    if name == "neurofuzzy":
        assert "identified dw/dT" in out


def test_sine_reference(exe, tmp_path):
    log = tmp_path / "sine.csv"
    proc = run(exe, "--seconds", 0.5, "--reference", "sine", "--amplitude", 2, "--frequency", 1, "--log", log)
    assert proc.returncode == 0, proc.stderr
    d = read_log(log)
    np.testing.assert_allclose(d["reference"], 2 * np.sin(2 * np.pi * d["t"]), atol=1e-12)


def test_rate_100_warns_and_still_runs(exe, tmp_path):
    """The paper's 100 Hz with Kp = 4 (docs/control-rate.md): warned, not refused.

    The warning states both analyses: unstable with the sampled velocity (pole
    -1.539), and, for the velocity this loop measures (encoder differentiated over
    the period), stable below 11.65 ms but lightly damped: the log rings.
    """
    log = tmp_path / "r100.csv"
    proc = run(exe, "--rate", 100, "--seconds", 1, "--log", log)
    assert proc.returncode == 0, proc.stderr
    warning = proc.stderr.strip()
    assert len(warning.splitlines()) == 1
    for part in ("warning", "--rate 100", "Kp = 4", "unstable", "1.539", "7.27 ms", "docs/control-rate.md",
                 "11.65 ms", "Running anyway"):
        assert part in warning, part
    d = read_log(log)
    assert d.size == 100 and np.all(np.isfinite(d["velocity"]))
    fast = read_log_of(exe, tmp_path, 1000)
    assert d["velocity"].max() > 1.2 > fast["velocity"].max()  # overshoot and ringing at 100 Hz, none at 1 kHz
    assert np.count_nonzero(np.diff(np.sign(np.diff(d["velocity"][:50])))) > 20
    for rate in (1000, 150):
        assert "warning" not in run(exe, "--rate", rate, "--seconds", 0.05).stderr
    assert "unstable here too" in run(exe, "--rate", 80, "--seconds", 0.05).stderr


def read_log_of(exe, tmp_path, rate):
    log = tmp_path / f"r{rate}.csv"
    assert run(exe, "--rate", rate, "--seconds", 1, "--log", log).returncode == 0
    return read_log(log)


@pytest.mark.parametrize("args, option", [
    (["--rate", "abc"], "--rate"),
    (["--rate", "0"], "--rate"),
    (["--seconds", "-1"], "--seconds"),
    (["--controller", "lqr"], "--controller"),
    (["--reference", "square"], "--reference"),
    (["--cpr", "1.5"], "--cpr"),
    (["--frequency", "nan"], "--frequency"),
    (["--torque-limit", "0"], "--torque-limit"),
    (["--bogus", "1"], "--bogus"),
    (["--rate"], "--rate"),
    (["--params", "x.json"], "--params"),  # needs --controller neurofuzzy
], ids=lambda v: " ".join(v) if isinstance(v, list) else None)
def test_bad_option_is_one_line_and_exit_2(exe, args, option):
    proc = run(exe, *args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert option in lines[0]
    if len(args) > 1 and "unknown" not in lines[0]:
        assert f"'{args[1]}'" in lines[0]  # the value is named
    assert proc.stdout == ""


def test_params_round_trip_with_python(exe, tmp_path):
    """Parameters saved by Python load into the loop (--params), and the loop's --save-params loads into Python."""
    sim = fc.Simulation(presets.paper_plant(), CONTROLLERS["neurofuzzy"], period=1 / RATE)
    sim.run(fc.reference.step(0.5, 1 / RATE, 1.0))
    trained = tmp_path / "trained.json"
    sim.save_params(trained)
    out = tmp_path / "out.json"
    proc = run(exe, "--controller", "neurofuzzy", "--seconds", 0.01, "--learn", "none", "--params", trained,
               "--save-params", out)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(out.read_text()) == json.loads(trained.read_text())  # frozen: the same numbers
    rt = fc.ControllerRuntime(CONTROLLERS["neurofuzzy"], period=1 / RATE)
    rt.load_params(out)
    assert rt.get_params() == sim.get_params()


def test_params_loaded_drive_the_loop_like_python(exe, tmp_path):
    """With --params the loop starts from the trained networks, exactly as Simulation.set_params does."""
    ctrl = CONTROLLERS["neurofuzzy"]
    teacher = fc.Simulation(presets.paper_plant(), ctrl, period=1 / RATE)
    teacher.run(fc.reference.step(0.5, 1 / RATE, 1.0))
    path = tmp_path / "p.json"
    teacher.save_params(path)
    log = tmp_path / "p.csv"
    proc = run(exe, "--controller", "neurofuzzy", "--seconds", 0.3, "--cpr", CPR, "--params", path, "--log", log)
    assert proc.returncode == 0, proc.stderr
    sim = fc.Simulation(presets.paper_plant(), ctrl, fc.Sensor(kind="encoder", counts_per_rev=CPR), period=1 / RATE)
    sim.load_params(path)
    res = sim.run(fc.reference.step(0.3, 1 / RATE, 1.0))
    np.testing.assert_array_equal(read_log(log)["torque"], res.torque)


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d.update(format="other/1"), "format"),
    (lambda d: d["nni"].update(hidden=4), "nni"),
    (lambda d: d["nfn"]["weights"].pop(), "nfn.weights"),
    (lambda d: d["nfn"].update(terms=[3, 3, 3]), "nfn"),
    (lambda d: d["nni"]["w"].__setitem__(0, "x"), "nni.w[0]"),
], ids=["format", "hidden", "weights-short", "terms", "not-a-number"])
def test_bad_params_file_is_refused(exe, tmp_path, mutate, message):
    rt = fc.ControllerRuntime(CONTROLLERS["neurofuzzy"], period=1 / RATE)
    d = rt.get_params()
    mutate(d)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d))
    proc = run(exe, "--controller", "neurofuzzy", "--seconds", 0.01, "--params", path)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "--params" in proc.stderr and message in proc.stderr


def test_nan_in_params_file_is_refused(exe, tmp_path):
    rt = fc.ControllerRuntime(CONTROLLERS["neurofuzzy"], period=1 / RATE)
    d = rt.get_params()
    d["nni"]["bo"] = math.nan
    path = tmp_path / "nan.json"
    path.write_text(json.dumps(d))  # Python writes NaN, which is not JSON
    proc = run(exe, "--controller", "neurofuzzy", "--seconds", 0.01, "--params", path)
    assert proc.returncode == 2 and "nni.bo" in proc.stderr
