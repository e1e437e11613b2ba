"""The real-time loop rt/fricomp_rt on its simulated-motor port, and its safety stops.

Builds it with ``make -C rt all faults``, runs it for about 1 s at 1 kHz, and checks
the control (from the CSV log), the report and the option errors. No timing
thresholds are asserted: timing on a shared machine is not a property of the code,
so the runs that test the control switch the deadline-miss policy off.

Every stop reason of the safety supervisor is provoked with the fault-injecting port
(rt/port_faults.c, binary fricomp_rt_faults), which prints, when the loop closes it,
the last torque it was given: every stop must end on 0 N*m and a closed port.

With FRICOMP_RT_BUILD=build-asan (``make test`` does this after the plain run) the
same tests drive the binaries built under AddressSanitizer + UBSan (``make -C rt asan``).

Because the simulated port advances the plant by the nominal period, a run is
the core's offline closed loop with an encoder sensor, sample for sample; the
log is compared against ``fricomp.Simulation`` as an independent path through
the same core (the loop's own plumbing: counts, differentiation, order of calls).
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

import fricomp as fc
from fricomp import params as params_file
from fricomp import presets

ROOT = Path(__file__).resolve().parents[1]
RT = ROOT / "rt"
BUILD = os.environ.get("FRICOMP_RT_BUILD", "build")
EXE = RT / BUILD / "fricomp_rt"
FAULTS = RT / BUILD / "fricomp_rt_faults"
# the control tests must not depend on the machine's load: deadline-miss policy off
NO_DEADLINE_POLICY = ("--max-misses", 0, "--max-miss-ratio", 1)
CPR = 2**20
RATE = 1000.0

pytestmark = pytest.mark.skipif(
    shutil.which("make") is None or shutil.which("cc") is None, reason="needs make and a C compiler"
)


@pytest.fixture(scope="module")
def built():
    target = ["asan"] if BUILD == "build-asan" else ["all", "faults"]
    subprocess.run(["make", "-C", str(RT), "--quiet", *target], check=True, capture_output=True, text=True)
    assert EXE.exists() and FAULTS.exists()
    return EXE, FAULTS


@pytest.fixture(scope="module")
def exe(built):
    return built[0]


@pytest.fixture(scope="module")
def faults(built):
    return built[1]


# LeakSanitizer needs ptrace, which some containers forbid; the loop allocates nothing
SAN_ENV = {**os.environ, "ASAN_OPTIONS": "detect_leaks=0:abort_on_error=0", "UBSAN_OPTIONS": "print_stacktrace=1"}


def run(exe, *args, timeout=20, strict=False, **options):
    """The binary with args, then each keyword as its option (save_params=p: --save-params p); the
    deadline-miss policy is off unless strict."""
    head = [] if strict else list(NO_DEADLINE_POLICY)
    tail = [a for name, value in options.items() for a in (f"--{name.replace('_', '-')}", value)]
    proc = subprocess.run(
        [str(exe), *map(str, head + list(args) + tail)], capture_output=True, text=True, timeout=timeout, env=SAN_ENV
    )
    assert "runtime error" not in proc.stderr and "Sanitizer" not in proc.stderr, proc.stderr
    return proc


def read_log(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def offline(controller, seconds, amplitude=1.0):
    sim = fc.Simulation(
        presets.paper_plant(), controller, fc.Sensor(kind="encoder", counts_per_rev=CPR), period=1 / RATE
    )
    return sim.run(fc.reference.step(seconds, 1 / RATE, amplitude))


CONTROLLERS = {
    "pi": fc.PIController(pi=presets.paper_pi()),
    # the loop with --commission off --plausibility off: the paper preset without the protocol's floor (with
    # commissioning on, the loop is presets.neurofuzzy_controller: test_neurofuzzy_commissions_itself_like_the_core)
    "neurofuzzy": presets.paper_neurofuzzy_controller(jacobian_floor_fraction=None),
}
# what --controller neurofuzzy is with commissioning on (the default): the default preset, its (1, 1, 2) files load
DEFAULT_NF = presets.neurofuzzy_controller(1)
# the loop commissions a neuro-fuzzy controller by default; the runs compared with CONTROLLERS do not
NO_COMMISSIONING = {"pi": (), "neurofuzzy": ("--commission", "off", "--plausibility", "off")}


@pytest.fixture(scope="module", params=sorted(CONTROLLERS), ids=sorted(CONTROLLERS))
def step_run(request, exe, tmp_path_factory):
    log = tmp_path_factory.mktemp("rt") / f"{request.param}.csv"
    proc = run(
        exe,
        *NO_COMMISSIONING[request.param],
        rate=RATE,
        seconds=1,
        controller=request.param,
        reference="step",
        amplitude=1.0,
        cpr=CPR,
        log=log,
    )
    return request.param, proc, read_log(log)


def test_step_exits_0_and_logs_every_sample(step_run):
    name, proc, log = step_run
    assert proc.returncode == 0, proc.stderr
    assert log.size == 1000
    assert list(log.dtype.names) == [
        "t",
        "reference",
        "velocity",
        "torque",
        "t1",
        "t2",
        "latency_us",
        "compute_us",
        "phase",
    ]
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
    for line in (
        "timing [us]",
        "period ",
        "compute ",
        "latency ",
        "deadline misses: ",
        "controller faults: ",
        "scheduling: ",
        "memory: ",
    ):
        assert line in out, f"{line!r} missing from the report:\n{out}"
    assert "1000 of 1000 samples" in out
    if name == "neurofuzzy":
        assert "identified dw/dT" in out


def test_neurofuzzy_commissions_itself_like_the_core(exe, tmp_path):
    """By default the loop commissions a neuro-fuzzy controller: its own excitation first (the log's
    phase column), the phase in the report, and every torque equal to fc_sim's with the same settings."""
    log = tmp_path / "c.csv"
    proc = run(exe, controller="neurofuzzy", seconds=2.5, excite_time=1.5, learn_time=0.5, cpr=CPR, log=log)
    assert proc.returncode == 0, proc.stderr
    d = read_log(log)
    assert np.all(d["phase"][:1499] == int(fc.Phase.EXCITE))
    ctrl = presets.neurofuzzy_controller(1).replace(
        commission=fc.Commission(enable=True, excite_time=1.5, learn_time=0.5)
    )
    sim = fc.Simulation(presets.paper_plant(), ctrl, fc.Sensor(kind="encoder", counts_per_rev=CPR), period=1 / RATE)
    res = sim.run(fc.reference.step(2.5, 1 / RATE, 1.0))
    np.testing.assert_array_equal(d["torque"], res.torque)
    assert set(np.unique(d["phase"][1500:])) <= {int(fc.Phase.LEARN), int(fc.Phase.COMPENSATE), int(fc.Phase.FAILED)}
    m = re.search(r"^commissioning: on, phase FC_PHASE_(\w+) \((FC_COMMISSION_\w+)\)", proc.stdout, re.M)
    assert m, proc.stdout
    assert m.group(1) == sim.phase.name and m.group(1) == fc.Phase(int(d["phase"][-1])).name
    # with --params the loop starts compensating at once
    params = tmp_path / "p.json"
    sim.save_params(params)
    proc = run(exe, "--controller", "neurofuzzy", "--seconds", 0.05, "--params", params)
    assert "commissioning: on, phase FC_PHASE_COMPENSATE" in proc.stdout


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
    for part in (
        "warning",
        "--rate 100",
        "Kp = 4",
        "unstable",
        "1.539",
        "7.27 ms",
        "docs/control-rate.md",
        "11.65 ms",
        "Running anyway",
    ):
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


@pytest.mark.parametrize(
    "args, option",
    [
        (["--rate", "abc"], "--rate"),
        (["--rate", "0"], "--rate"),
        (["--seconds", "-1"], "--seconds"),
        (["--controller", "lqr"], "--controller"),
        (["--reference", "square"], "--reference"),
        (["--cpr", "1.5"], "--cpr"),
        (["--frequency", "nan"], "--frequency"),
        (["--torque-limit", "0"], "--torque-limit"),
        # the controller's own limits: the C core's rule, by option
        (["--kp", "-1"], "--kp"),
        (["--ki", "-0.5"], "--ki"),
        (["--dither", "-1"], "--dither"),
        (["--excite-time", "0"], "--excite-time"),
        (["--learn-time", "-1"], "--learn-time"),
        (["--bogus", "1"], "--bogus"),
        (["--rate"], "--rate"),
        (["--params", "x.json"], "--params"),  # needs --controller neurofuzzy
        (["--rate", "2e6"], "--rate"),
        (["--max-velocity", "0"], "--max-velocity"),
        (["--max-misses", "1.5"], "--max-misses"),
        (["--max-misses", "-1"], "--max-misses"),
        (["--max-miss-ratio", "1.5"], "--max-miss-ratio"),
        (["--max-read-failures", "x"], "--max-read-failures"),
        (["--max-read-failure-ratio", "-0.1"], "--max-read-failure-ratio"),
        (["--safety-window", "0"], "--safety-window"),
        (["--safety-window", "2000"], "--safety-window"),  # 2e6 samples at 1 kHz: more than the window holds
        (["--stall-time", "-1"], "--stall-time"),
    ],
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_bad_option_is_one_line_and_exit_2(exe, args, option):
    proc = run(exe, *args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert option in lines[0]
    if len(args) > 1 and "unknown" not in lines[0]:
        assert f"'{args[1]}'" in lines[0]  # the value is named
    assert proc.stdout == ""


@pytest.mark.parametrize(
    "args, line",
    [
        # the last argument: not "missing value"
        (["--seconds", "1", "--bogus"], "fricomp_rt: --bogus: unknown option (see --help)"),
        (["--bogus"], "fricomp_rt: --bogus: unknown option (see --help)"),
        (["--seconds"], "fricomp_rt: --seconds: missing value"),
        # a forgotten value is not taken from the next option (a log file named "--seconds")
        (["--log", "--seconds", "1"], "fricomp_rt: --log: missing value"),
        # an option given twice: the last one silently won
        (["--rate", "10", "--rate", "20"], "fricomp_rt: --rate: given more than once ('10', then '20')"),
        (
            ["--device", "sim", "--seconds", "1", "--device", "sim:nofriction"],
            "fricomp_rt: --device: given more than once ('sim', then 'sim:nofriction')",
        ),
    ],
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_unknown_option_and_missing_value_are_told_apart(exe, args, line):
    proc = run(exe, *args)
    assert proc.returncode == 2 and proc.stderr.strip() == line and proc.stdout == ""


def test_controller_options_quote_the_core_rule(exe):
    """The controller's limits are the C core's: the refusal quotes fc_field_rule and the status."""
    proc = run(exe, "--kp", "-1")
    assert proc.returncode == 2
    assert proc.stderr.strip() == "fricomp_rt: --kp: invalid value '-1' (must be >= 0, FC_ERR_GAIN)"
    # an option the PI does not use is checked all the same
    proc = run(exe, "--controller", "pi", "--excite-time", "0")
    assert proc.returncode == 2 and "--excite-time: invalid value '0' (must be > 0, FC_ERR_LIMIT)" in proc.stderr


def test_params_round_trip_with_python(exe, tmp_path):
    """Parameters saved by Python load into the loop (--params), and the loop's --save-params loads into Python."""
    sim = fc.Simulation(presets.paper_plant(), DEFAULT_NF, period=1 / RATE)
    sim.run(fc.reference.step(0.5, 1 / RATE, 1.0))
    trained = tmp_path / "trained.json"
    sim.save_params(trained)
    out = tmp_path / "out.json"
    proc = run(exe, controller="neurofuzzy", seconds=0.01, learn="none", params=trained, save_params=out)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(out.read_text()) == json.loads(trained.read_text())  # frozen: the same numbers
    rt = fc.ControllerRuntime(DEFAULT_NF, period=1 / RATE)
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
    proc = run(
        exe, *NO_COMMISSIONING["neurofuzzy"], controller="neurofuzzy", seconds=0.3, cpr=CPR, params=path, log=log
    )
    assert proc.returncode == 0, proc.stderr
    sim = fc.Simulation(presets.paper_plant(), ctrl, fc.Sensor(kind="encoder", counts_per_rev=CPR), period=1 / RATE)
    sim.load_params(path)
    res = sim.run(fc.reference.step(0.3, 1 / RATE, 1.0))
    np.testing.assert_array_equal(read_log(log)["torque"], res.torque)


def test_params_carry_what_commissioning_found_into_the_loop(exe, tmp_path):
    """The default controller commissioned in Python (30 s), its /2 file loaded with --params into the
    loop's fresh controller: commissioning skipped, the torques those of a fresh Simulation loading the
    same file, and it keeps learning with the identified gain (--save-params: new weights, the same
    commissioning values)."""
    sensor = fc.Sensor(kind="encoder", counts_per_rev=CPR)
    teacher = fc.Simulation(presets.paper_plant(), DEFAULT_NF, sensor, period=1 / RATE)
    teacher.run(fc.reference.sine(32.0, 1 / RATE, 1.0, 0.25))
    assert teacher.phase == fc.Phase.COMPENSATE
    path, out, log = tmp_path / "p.json", tmp_path / "out.json", tmp_path / "p.csv"
    teacher.save_params(path)
    trained = params_file.read(path)
    assert trained["commissioning"]["plant_gain"] == teacher.identified_gain > 0
    proc = run(
        exe, controller="neurofuzzy", seconds=2, reference="sine", cpr=CPR, params=path, log=log, save_params=out
    )
    assert proc.returncode == 0, proc.stderr
    assert "commissioning: on, phase FC_PHASE_COMPENSATE" in proc.stdout
    c = trained["commissioning"]
    assert f"loaded: plant gain {c['plant_gain']:.6g} (rad/s)/(N*m), Kp {c['pi_kp']:.6g}" in proc.stdout
    d = read_log(log)
    assert np.all(d["phase"] == int(fc.Phase.COMPENSATE))
    sim = fc.Simulation(presets.paper_plant(), DEFAULT_NF, sensor, period=1 / RATE)
    sim.load_params(path)
    res = sim.run(d["reference"])
    np.testing.assert_array_equal(d["torque"], res.torque)
    saved = params_file.read(out)
    assert {**saved["commissioning"], "viscous": 0} == {**trained["commissioning"], "viscous": 0}
    assert saved["nfn"]["weights"] != trained["nfn"]["weights"]  # learned on in the loop
    assert saved == sim.get_params()
    # --kp, --ki, --jacobian-min given on the command line win over the file's values; the rest is the file's
    proc = run(
        exe,
        *("--controller", "neurofuzzy", "--seconds", 0.01, "--learn", "none", "--params", path),
        *("--kp", 3, "--jacobian-min", 0.01, "--save-params", out),
    )
    assert proc.returncode == 0, proc.stderr
    assert params_file.read(out)["commissioning"] == {
        **trained["commissioning"],
        "pi_kp": 3.0,
        "jacobian_floor": 0.01,
    }


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.update(format="other/1"), "format"),
        (lambda d: d["nni"].update(hidden=4), "nni"),
        (lambda d: d["nfn"]["weights"].pop(), "nfn.weights"),
        (lambda d: d["nfn"].update(terms=[3, 3, 3]), "nfn"),
        (lambda d: d["nni"]["w"].__setitem__(0, "x"), "nni.w[0]"),
    ],
    ids=["format", "hidden", "weights-short", "terms", "not-a-number"],
)
def test_bad_params_file_is_refused(exe, tmp_path, mutate, message):
    rt = fc.ControllerRuntime(DEFAULT_NF, period=1 / RATE)
    d = rt.get_params()
    mutate(d)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d))
    proc = run(exe, "--controller", "neurofuzzy", "--seconds", 0.01, "--params", path)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "--params" in proc.stderr and message in proc.stderr


def test_nan_in_params_file_is_refused(exe, tmp_path):
    rt = fc.ControllerRuntime(DEFAULT_NF, period=1 / RATE)
    d = rt.get_params()
    d["nni"]["bo"] = math.nan
    path = tmp_path / "nan.json"
    path.write_text(json.dumps(d))  # json.dumps writes NaN, which is not JSON (save_params refuses it)
    proc = run(exe, "--controller", "neurofuzzy", "--seconds", 0.01, "--params", path)
    assert proc.returncode == 2 and "not JSON: invalid text 'NaN" in proc.stderr


# ----------------------------------------------------------------- safety stops
# Each test provokes one stop with the fault-injecting port and checks: the exit
# status of its class, the named reason in the report, the time it tripped where
# the schedule makes that exact, the tripping sample commanded 0 N*m (log), and the
# port saw 0 N*m last and was closed (its close line).

EXIT = {
    "completed": 0,
    "port": 1,
    "usage": 2,
    "startup-rate": 3,
    "over-speed": 4,
    "deadline": 5,
    "encoder": 6,
    "stall": 7,
    "output": 8,
}
CLOSED = re.compile(
    r"^port_faults: closed: reads (\d+) \(failed (\d+), frozen (\d+), glitched (\d+), "
    r"delayed (\d+)\), writes (\d+) \(failed (\d+)\), heartbeats (\d+) \(failed (\d+)\), "
    r"last torque (\S+) N\*m$",
    re.M,
)


def closed(proc):
    m = CLOSED.search(proc.stderr)
    assert m, f"the port was not closed:\n{proc.stderr}"
    g = m.groups()
    return dict(
        reads=int(g[0]),
        read_failed=int(g[1]),
        frozen=int(g[2]),
        glitched=int(g[3]),
        delayed=int(g[4]),
        writes=int(g[5]),
        write_failed=int(g[6]),
        beats=int(g[7]),
        beat_failed=int(g[8]),
        last_torque=float(g[9]),
    )


def stop_of(proc):
    m = re.search(r"^stop: ([a-z-]+): (.*)$", proc.stdout, re.M)
    assert m, proc.stdout + proc.stderr
    assert re.search(rf"^exit status: {proc.returncode}$", proc.stdout, re.M)
    return m.group(1), m.group(2)


def stopped(faults, tmp_path, device, *args, reason, code, strict=False, seconds=1):
    """Runs the faults port; asserts the stop, 0 N*m at the end and a closed port; returns (proc, log, port)."""
    log = tmp_path / "stop.csv"
    proc = run(faults, "--seconds", seconds, "--device", device, "--log", log, *args, strict=strict)
    name, detail = stop_of(proc)
    assert (name, proc.returncode) == (reason, code), proc.stdout + proc.stderr
    port = closed(proc)
    assert port["last_torque"] == 0.0
    assert "final command: 0 N*m written" in proc.stdout
    d = read_log(log)
    if reason not in ("completed", "write-failed", "heartbeat-failed"):
        assert d["torque"][-1] == 0.0  # the supervisor's trip: that very sample commanded 0 N*m
    return proc, d, port, detail


def trip_time(detail):
    return float(re.search(r"at t = (\S+) s", detail).group(1))


def test_completed_run_beats_every_sample_and_ends_on_zero(faults, tmp_path):
    proc, d, port, _ = stopped(faults, tmp_path, "faults", seconds=0.2, reason="completed", code=0)
    assert d.size == 200 and port["beats"] == 200 and port["writes"] == 201 and port["reads"] == 201
    assert "heartbeat: 200 beats" in proc.stdout


def test_port_without_heartbeat_is_reported(exe):
    proc = run(exe, "--seconds", 0.05)
    assert proc.returncode == 0 and "heartbeat: none" in proc.stdout


def test_overspeed_trip_on_a_run_away_shaft(faults, tmp_path):
    """A swapped motor lead: the PI's torque accelerates the shaft away from the reference."""
    proc, d, port, detail = stopped(
        faults, tmp_path, "faults:torque_sign=-1", reason="over-speed", code=EXIT["over-speed"]
    )
    assert "--max-velocity 4 rad/s" in detail  # the default: 2 |amplitude| + 2
    assert d.size < 200 and d["velocity"][-2] < 0  # it ran the wrong way, and was caught within 0.2 s
    assert float(re.search(r"\|w\| = (\S+) rad/s", detail).group(1)) > 4


def test_overspeed_trip_honours_the_option(faults, tmp_path):
    slow = stopped(faults, tmp_path, "faults:torque_sign=-1", "--max-velocity", 1, reason="over-speed", code=4)
    fast = stopped(faults, tmp_path, "faults:torque_sign=-1", "--max-velocity", 8, reason="over-speed", code=4)
    assert slow[1].size < fast[1].size


def test_overspeed_trip_on_a_glitching_count(faults, tmp_path):
    """One bad frame of +100000 counts (2^20 cpr): 120 rad/s over the 5 ms window, at sample 199 exactly."""
    proc, d, port, detail = stopped(faults, tmp_path, "faults:glitch=at:200+1", reason="over-speed", code=4)
    assert port["glitched"] == 1 and d.size == 200 and trip_time(detail) == pytest.approx(0.199)


def test_no_trip_below_the_limit(faults, tmp_path):
    """A small glitch (100 counts: 0.12 rad/s over the window) is not a run-away."""
    stopped(faults, tmp_path, "faults:glitch=every:50,glitch_counts=100", seconds=0.3, reason="completed", code=0)


def test_deadline_misses_in_a_row(faults, tmp_path):
    """The first read takes 30 ms at 1 kHz: samples 1..28 start more than a period late, the 20th in a row stops
    at t = 0.020 s (the ratio is off, so only this rule can trip). On the port's simulated clock (clock=sim) only
    the injected delay takes time, so the machine's own stalls cannot add or move a miss."""
    proc, d, port, detail = stopped(
        faults,
        tmp_path,
        "faults:delay=at:1+1,delay_us=30000,clock=sim",
        "--max-misses",
        20,
        "--max-miss-ratio",
        1,
        reason="deadline-misses",
        code=EXIT["deadline"],
        strict=True,
    )
    assert port["delayed"] == 1 and "20 samples in a row" in detail
    assert trip_time(detail) == pytest.approx(0.020) and d.size == 21
    # sample k starts 30 - k ms late: exactly the 30 ms read delay, nothing of the machine's load
    np.testing.assert_allclose(d["latency_us"][1:], 1000 * (30 - np.arange(1, 21)), atol=1e-9)
    assert "clock: the port's (fc_port_clock)" in proc.stdout


def test_deadline_miss_ratio(faults, tmp_path):
    """Every 20th read takes 2.5 ms: the next sample starts 1.5 ms late (a miss), the one after 0.5 ms (not one);
    0.02 over 0.2 s trips at the 5th miss, sample 99 (the rule of misses in a row is off, so only the ratio can
    trip). On the port's simulated clock (clock=sim) only the injected delays take time: the machine's load can
    neither refuse the start (the start-up check) nor add a miss."""
    proc, d, port, detail = stopped(
        faults,
        tmp_path,
        "faults:delay=every:20,delay_us=2500,clock=sim",
        "--max-misses",
        0,
        "--max-miss-ratio",
        0.02,
        "--safety-window",
        0.2,
        reason="deadline-miss-ratio",
        code=EXIT["deadline"],
        strict=True,
    )
    assert "5 of the last 200 samples" in detail and trip_time(detail) == pytest.approx(0.099)
    assert d.size == 100 and port["delayed"] == 5
    late = np.flatnonzero(d["latency_us"] > 1000)
    np.testing.assert_array_equal(late, [19, 39, 59, 79, 99])
    np.testing.assert_allclose(d["latency_us"][late], 1500, atol=1e-9)
    assert "deadline misses: 5 of 100 samples" in proc.stdout


def test_deadline_miss_ratio_on_the_real_clock(faults, tmp_path):
    """The same delays slept for real (no clock=sim): the ratio trips, at the 5th miss at the latest (the machine's
    own stalls can only add misses); a start-up refusal on a loaded machine is reported, not failed on."""
    log = tmp_path / "real.csv"
    args = ["--max-misses", 0, "--max-miss-ratio", 0.02, "--safety-window", 0.2]
    proc = run(
        faults, "--seconds", 1, "--device", "faults:delay=every:20,delay_us=2500", "--log", log, *args, strict=True
    )
    if proc.returncode == EXIT["startup-rate"]:
        pytest.skip("this machine is too loaded to keep 1 kHz right now: " + proc.stderr.strip())
    name, detail = stop_of(proc)
    assert (name, proc.returncode) == ("deadline-miss-ratio", EXIT["deadline"]), proc.stdout + proc.stderr
    assert trip_time(detail) <= 0.099 + 1e-9 and read_log(log).size <= 100


def test_read_failures_in_a_row(faults, tmp_path):
    """Reads 100..102 fail (samples 99..101): the third in a row stops at t = 0.101 s."""
    proc, d, port, detail = stopped(
        faults, tmp_path, "faults:read_fail=at:100+3", reason="read-failures", code=EXIT["encoder"]
    )
    assert trip_time(detail) == pytest.approx(0.101) and port["read_failed"] == 3 and d.size == 102
    assert np.all(np.isnan(d["velocity"][-3:])) and np.all(d["torque"][-3:] == 0)


def test_a_fault_window_to_the_end_of_int64_does_not_overflow(faults, tmp_path):
    """at:K+M computed K + M, which overflowed (undefined behaviour; in practice no read ever failed)."""
    stopped(faults, tmp_path, f"faults:read_fail=at:100+{2**63 - 1}", reason="read-failures", code=EXIT["encoder"])


@pytest.mark.parametrize(
    "device, words",
    [
        (f"faults:glitch=every:1,glitch_counts={2**63 - 1}", "glitch_counts: an integer, |G| <= 1e15"),
        (f"faults:delay=every:1,delay_us={2**63 - 1},clock=sim", "delay_us: an integer 0..1e7"),
        ("faults:scale=1e308", "scale=1e308: must be a number > 0 and <= 1e300"),  # the torque limit became inf
    ],
)
def test_device_values_that_overflowed_are_refused(faults, device, words):
    """A glitch of 2^63 - 1 counts and a delay of 2^63 - 1 us overflowed int64 (undefined behaviour), a scale
    of 1e308 made the simulated motor's torque limit inf ("no limit")."""
    proc = run(faults, "--seconds", 0.1, "--device", device)
    assert proc.returncode == EXIT["usage"] and words in proc.stderr and "--device refused by the port" in proc.stderr


@pytest.mark.parametrize("device", ["sim:bogus", "sim:scale=-1", "faults:bogus=1", "faults:lag=-0.1"])
def test_a_device_string_the_port_refuses_is_a_usage_error(exe, faults, device):
    """A --device the port refuses is the user's error, as any invalid option: exit 2, one line from the port naming
    the item and one from the loop. It used to be exit 1, the status of a drive that did not open."""
    proc = run(exe if device.startswith("sim") else faults, "--seconds", 0.1, "--device", device)
    assert proc.returncode == EXIT["usage"], proc.stderr
    assert "--device" in proc.stderr and "refused by the port" in proc.stderr


def test_a_port_that_fails_to_open_is_still_a_port_failure(faults):
    """The drive itself not opening (here on purpose) stays exit 1."""
    proc = run(faults, "--seconds", 0.1, "--device", "faults:open_fail=1")
    assert proc.returncode == EXIT["port"] and "the port did not open" in proc.stderr


def test_intermittent_read_failures_stop_on_the_ratio(faults, tmp_path):
    """A read failing every other sample (never 2 in a row): 11 failures in the 1 s window trip the 1 % ratio."""
    proc, d, port, detail = stopped(
        faults, tmp_path, "faults:read_fail=every:2", reason="read-failure-ratio", code=EXIT["encoder"]
    )
    assert trip_time(detail) == pytest.approx(0.020) and port["read_failed"] == 11


def test_random_read_failures_stop_on_the_ratio(faults, tmp_path):
    stopped(
        faults,
        tmp_path,
        "faults:read_fail=ratio:0.05,seed=3",
        "--max-read-failures",
        0,
        reason="read-failure-ratio",
        code=EXIT["encoder"],
    )


def test_rare_read_failures_do_not_stop(faults, tmp_path):
    """0.5 % of the reads failing (below the 1 % default): the run completes, each a 0 N*m sample."""
    proc, d, port, _ = stopped(faults, tmp_path, "faults:read_fail=every:200", seconds=0.6, reason="completed", code=0)
    assert port["read_failed"] == 3 and "encoder read failures: 3" in proc.stdout


def test_stall_frozen_encoder(faults, tmp_path):
    """The count frozen from the start, the torque at the limit (error 5 rad/s): stall after 0.1 s."""
    proc, d, port, detail = stopped(
        faults,
        tmp_path,
        "faults:freeze=at:1",
        "--amplitude",
        5,
        "--stall-time",
        0.1,
        reason="stall",
        code=EXIT["stall"],
    )
    assert trip_time(detail) == pytest.approx(0.100) and np.all(d["velocity"] == 0)


def test_saturated_but_moving_is_no_stall(faults, tmp_path):
    """A 20 rad/s step, beyond the motor's 10.6 rad/s at 10 N*m: the torque sits at the limit all along, but the
    shaft moves, so no stall."""
    proc, d, port, _ = stopped(
        faults, tmp_path, "faults", "--amplitude", 20, "--stall-time", 0.1, seconds=0.3, reason="completed", code=0
    )
    assert np.count_nonzero(np.abs(d["torque"]) == 10) == 300


def test_torque_write_failure(faults, tmp_path):
    """Write 30 and every later one fails: stop at sample 30; the final 0 N*m fails too and the report says so."""
    proc, d, port, detail = stopped(
        faults, tmp_path, "faults:write_fail=at:30", reason="write-failed", code=EXIT["port"]
    )
    assert trip_time(detail) == pytest.approx(0.030) and "FAILED" in proc.stdout and port["write_failed"] == 2


def test_heartbeat_failure(faults, tmp_path):
    proc, d, port, detail = stopped(
        faults, tmp_path, "faults:heartbeat_fail=at:40", reason="heartbeat-failed", code=EXIT["port"]
    )
    assert trip_time(detail) == pytest.approx(0.040) and port["beats"] == 41


@pytest.mark.parametrize(
    "device, stop",
    [
        ("faults:open_fail=1", "port-open"),
        ("faults:read_fail=at:0+1", "port-no-reading"),
        ("faults:freeze=sometimes", "port-open"),
        ("faults:clock=maybe", "port-open"),
    ],
)
def test_port_failures_before_the_loop(faults, device, stop):
    proc = run(faults, "--seconds", 0.1, "--device", device)
    # a --device the port refuses is the user's error (exit 2); a drive that does not open or read, the port's
    refused = "=sometimes" in device or "=maybe" in device
    assert proc.returncode == EXIT["usage" if refused else "port"] and f"stop {stop}" in proc.stderr
    if stop == "port-no-reading":
        assert closed(proc)["last_torque"] == 0.0


def _sine_metrics(log, since):
    """RMS and max error [rad/s] of the encoder velocity after ``since`` s, and the stuck time per crossing [s]."""
    m = log["t"] >= since
    e = log["reference"][m] - log["velocity"][m]
    stuck = fc.metrics.stuck_times(log["t"][m], log["reference"][m], log["velocity"][m])
    return float(np.sqrt(np.mean(e**2))), float(np.max(np.abs(e))), float(np.mean(stuck)) if stuck else 0.0


def test_a_simulated_drive_with_8_x_the_torques_moves_as_the_nominal_one(faults, tmp_path):
    """port_sim's scale item (J, B, the friction levels and the torque limit x 8), with --torque-limit, --kp and
    --ki x 8: the default neuro-fuzzy controller (tuned_torque_limit) commissions, learns and compensates exactly as
    on the nominal drive, through the whole loop (counts -> velocity -> controller -> torque): the same encoder
    velocities bit for bit and 8 x the torques, over 31 s on the port's simulated clock, a 2 ms current-loop lag."""
    logs = {}
    for s in (1, 8):
        log = tmp_path / f"scale{s}.csv"
        proc = run(
            faults,
            *("--controller", "neurofuzzy", "--reference", "sine", "--seconds", 31, "--log", log),
            *("--device", f"faults:clock=sim,scale={s},lag=0.002"),
            *("--torque-limit", 10 * s, "--kp", 4 * s, "--ki", 2 * s),
        )
        assert proc.returncode == 0, proc.stderr
        assert "phase FC_PHASE_COMPENSATE (FC_COMMISSION_OK)" in proc.stdout
        logs[s] = read_log(log)
    np.testing.assert_array_equal(logs[8]["velocity"], logs[1]["velocity"])
    np.testing.assert_array_equal(logs[8]["torque"], 8 * logs[1]["torque"])
    rms, _, stuck = _sine_metrics(logs[1], 23.0)
    assert rms < 0.1 and stuck < 0.02  # compensating (PI alone sticks about 160 ms per crossing)


def test_a_delayed_simulated_drive_at_50_hz_commissions_after_restarts(faults, tmp_path):
    """--rate 50 on a motor with a 2 ms lag and a period of delay (port_sim's lag and delay items): the paper's PI
    oscillates between the torque limits. With the over-speed trip raised the controller's commissioning sees the
    loop run away both ways, starts its excitation again with gentler gains (the report: PI gains x 0.25 after 3
    restarts and a last retune step) and compensates: measured 0.16 rad/s RMS over the last 8 s against PI's 6.0.
    With the default trip (5 rad/s here) the loop's safety stops the run first, 0.16 s in: over-speed, exit 4, 0 N·m
    written."""
    device = ("--device", "faults:clock=sim,torque_delay=1,lag=0.002")
    common = ("--rate", 50, "--reference", "sine", "--seconds", 45, *device)
    out = {}
    for name in ("pi", "neurofuzzy"):
        log = tmp_path / f"{name}.csv"
        proc = run(faults, *common, "--controller", name, "--max-velocity", 100, "--log", log)
        assert proc.returncode == 0, proc.stderr
        out[name] = proc, _sine_metrics(read_log(log), 37.0)
    proc, (rms, _, _) = out["neurofuzzy"]
    m = re.search(r"phase FC_PHASE_(\w+) .*PI gains x ([0-9.]+) \((\d+) excitations started again", proc.stdout)
    assert m, proc.stdout
    assert m.group(1) == "COMPENSATE" and 0.249 <= float(m.group(2)) < 1 and int(m.group(3)) >= 1
    pi_rms = out["pi"][1][0]
    assert pi_rms > 1.0 and rms < 0.1 * pi_rms
    tripped = run(faults, *common, "--controller", "neurofuzzy")
    assert tripped.returncode == EXIT["over-speed"] and "stop: over-speed" in tripped.stdout
    assert closed(tripped)["last_torque"] == 0.0


@pytest.mark.parametrize(
    "device, message",
    [
        ("sim:scale=-1", "scale=-1: must be a number > 0"),
        ("sim:delay=1.5", "delay=1.5: must be an integer in [0, 8] periods"),
        ("sim:lag=x", "lag=x: must be a time constant >= 0 [s]"),
        ("sim:friction=2", "friction=2: must be 0 or 1"),
        ("sim:torque=3", "torque=3: not an item of the simulated motor"),
        ("simulated", "simulated: expected sim or sim:item,..."),
        # an item given twice kept the last one silently
        ("sim:scale=1,scale=2", "scale: given more than once"),
        ("sim:nofriction,friction=1", "friction: given more than once"),
    ],
)
def test_bad_simulated_motor_items_are_one_line(exe, device, message):
    proc = run(exe, "--seconds", 0.01, "--device", device)
    assert proc.returncode == EXIT["usage"] and "stop port-open" in proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.startswith("port_sim:")]
    assert len(lines) == 1 and message in lines[0], proc.stderr


@pytest.mark.parametrize("device", ["faults:clock=sim,lag=0.001,lag=0.002", "faults:seed=1,read_fail=never,seed=2"])
def test_a_fault_port_key_given_twice_is_refused(faults, device):
    proc = run(faults, "--seconds", 0.01, "--device", device)
    assert proc.returncode == EXIT["usage"] and "stop port-open" in proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.startswith("port_faults: --device")]
    assert len(lines) == 1 and "given more than once" in lines[0], proc.stderr


def test_startup_check_refuses_a_rate_it_cannot_keep(faults):
    """1 MHz: no timer wakes within a 1 us period. Refused before the port opens (no close line: it was never
    opened), in one line with the measured figures."""
    proc = run(faults, "--rate", 1000000, "--seconds", 1, "--controller", "neurofuzzy", strict=True)
    assert proc.returncode == EXIT["startup-rate"], proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "--rate 1e+06: refused" in lines[0] and "stop startup-rate" in lines[0]
    assert "controller step" in lines[0] and proc.stdout == "" and "port_faults" not in proc.stderr


def test_startup_check_at_50_khz_follows_its_measurement(faults):
    """The issue's --rate 50000: refused on this project's machines (a wake-up takes about 20 us, the whole
    period). A machine whose timer keeps it may run it: then its own figures must show that it can."""
    proc = run(faults, "--rate", 50000, "--seconds", 0.02, "--controller", "neurofuzzy", strict=True)
    if proc.returncode == EXIT["startup-rate"]:
        assert "--rate 50000: refused" in proc.stderr and "port_faults" not in proc.stderr
        return
    m = re.search(
        r"controller step (\S+) us .*wake-up latency median (\S+) us, max \S+ us, (\d+) later than Ts", proc.stdout
    )
    step, wake, late = float(m.group(1)), float(m.group(2)), int(m.group(3))
    trial = int(re.search(r"trial (\d+) samples", proc.stdout).group(1))
    assert step + wake <= 20 and late <= 0.05 * trial


def test_startup_check_is_reported(exe):
    proc = run(exe, "--seconds", 0.05)
    m = re.search(r"^start-up check: controller step (\S+) us \(median.*: rate kept$", proc.stdout, re.M)
    assert m and 0 < float(m.group(1)) < 500


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_stops_with_128_plus_n(faults, sig):
    proc = subprocess.Popen(
        [str(faults), *map(str, NO_DEADLINE_POLICY), "--seconds", "10", "--device", "faults"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=SAN_ENV,
    )
    time.sleep(0.4)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=10)
    assert proc.returncode == 128 + sig
    assert re.search(rf"^stop: signal: {signal.Signals(sig).name} at t = ", out, re.M), out
    assert CLOSED.search(err) and float(CLOSED.search(err).group(10)) == 0.0


def test_unwritable_log_is_exit_8(exe, tmp_path):
    # a log that cannot be written at the end of the run: a name the file system takes, but not
    # the temporary name beside it (7 characters longer than NAME_MAX = 255)
    log = tmp_path / ("a" * 246 + ".csv")
    proc = run(exe, "--seconds", 0.02, "--log", log)
    assert proc.returncode == EXIT["output"] and "--log" in proc.stderr
    assert list(tmp_path.iterdir()) == []
    # one that cannot be written at all is refused before the run (it was exit 8 after it)
    proc = run(exe, "--seconds", 0.02, "--log", tmp_path / "no" / "such" / "dir.csv")
    assert proc.returncode == EXIT["usage"] and "--log" in proc.stderr and proc.stdout == ""


def test_overspeed_window_grows_on_a_coarse_encoder(exe):
    """512 cpr at 1 kHz: one count in 5 ms is 2.45 rad/s, so the window grows until a count is at most a
    quarter of the limit (4 rad/s): 4 x 2 pi / (512 x 4 x 1 ms) = 12.3 -> 13 ms; the step runs to the end."""
    proc = run(exe, "--seconds", 0.5, "--cpr", 512)
    assert proc.returncode == 0, proc.stdout
    assert "--max-velocity 4 rad/s (over 13 ms)" in proc.stdout
    assert "--max-velocity 4 rad/s (over 5 ms)" in run(exe, "--seconds", 0.05).stdout


def test_the_tripping_sample_is_not_learned(faults, tmp_path):
    """A glitch trips at sample 199: the networks saved are those of a clean run of exactly 199 samples."""
    tripped, clean = tmp_path / "tripped.json", tmp_path / "clean.json"
    proc = run(
        faults,
        "--controller",
        "neurofuzzy",
        "--seconds",
        1,
        "--device",
        "faults:glitch=at:200+1",
        "--save-params",
        tripped,
    )
    assert proc.returncode == EXIT["over-speed"] and "at t = 0.199 s" in proc.stdout
    assert run(faults, "--controller", "neurofuzzy", "--seconds", 0.199, "--save-params", clean).returncode == 0
    assert json.loads(tripped.read_text()) == json.loads(clean.read_text())


# --------------------------------------------------------------------------- outputs checked before the motor turns


def _trained(tmp_path):
    path = tmp_path / "trained.json"
    fc.ControllerRuntime(presets.neurofuzzy_controller()).save_params(path)
    return path


@pytest.mark.parametrize(
    "log, save, why",
    [
        ("trained.json", None, "is the --params file: the log would overwrite it"),  # the params were lost
        ("link.json", None, "is the --params file"),  # the same file by another name
        ("out.json", "out.json", "is also the --save-params file"),
        ("", None, "must name a file"),
        (".", None, "is a directory"),
        ("no/such/dir/log.csv", None, "cannot write in no/such/dir"),  # was found only after the run
    ],
)
def test_outputs_that_cannot_be_written_are_refused_at_start(exe, tmp_path, log, save, why):
    params = _trained(tmp_path)
    (tmp_path / "link.json").symlink_to(params)
    before = params.read_bytes()
    args = ["--controller", "neurofuzzy", "--seconds", 0.05, "--priority", 0, "--params", params, "--log", log]
    args += ["--save-params", save] if save else []
    proc = subprocess.run(
        [str(exe), *map(str, args)], capture_output=True, text=True, timeout=20, env=SAN_ENV, cwd=tmp_path
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == "" and proc.stderr.count("\n") == 1 and why in proc.stderr, proc.stderr
    assert params.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.json", "trained.json"]


def test_the_log_is_written_whole_or_not_at_all(exe, tmp_path):
    old = tmp_path / "log.csv"
    old.write_text("an earlier log\n")
    proc = run(exe, "--seconds", 0.05, "--priority", 0, log=old)
    assert proc.returncode == 0, proc.stderr
    assert read_log(old).size == 50
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.csv"]  # no temporary file left beside it
