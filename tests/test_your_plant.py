"""Any plant: docs/your-plant.md runs as written, and PlantLoop steps the controller exactly as the C loop does."""

import dataclasses
import pathlib
import re

import numpy as np
import pytest

import bench_scripts
import fricomp as fc
from fricomp import presets, protocol

DOC = pathlib.Path(__file__).resolve().parents[1] / "docs" / "your-plant.md"
BLOCKS = re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)
SELF_COMMISSIONING = hasattr(fc, "Phase") and protocol.commissions(presets.neurofuzzy_controller(1))


def _namespace():
    ns = {}
    exec(compile(BLOCKS[0], str(DOC), "exec"), ns)
    return ns


def test_the_doc_has_the_plant_the_runtime_and_the_protocol_examples():
    assert len(BLOCKS) == 3
    assert "ControllerRuntime(controller" in BLOCKS[1] and "presets.neurofuzzy_controller(seed=1)" in BLOCKS[1]
    assert "protocol.run_case" in BLOCKS[2]
    assert "import fricomp" not in BLOCKS[0]  # the plant is plain numpy


def _quoted_output(after: str) -> list[str]:
    """The indented output lines the page quotes right after the text ``after``."""
    text = DOC.read_text()
    tail = text[text.index(after) + len(after) :].split("\n\n")
    block = next(b for b in tail if b.startswith("    "))
    return [line[4:] for line in block.splitlines()]


@pytest.mark.skipif(not SELF_COMMISSIONING, reason="the default controller does not commission itself in this build")
def test_the_runtime_alone_ends_up_compensating_on_the_numpy_plant(capsys):
    ns = _namespace()
    exec(compile(BLOCKS[1], str(DOC), "exec"), ns)
    assert capsys.readouterr().out.splitlines() == _quoted_output("On this motor it prints")
    assert ns["rt"].phase == fc.Phase.COMPENSATE and not (ns["rt"].faults & fc.Fault.IDENTIFICATION)
    assert ns["rt"].identified_gain > 0
    assert ns["nf_stuck"] <= 0.2 * ns["pi_stuck"]  # the cut of >= 80 %, with nothing else done


def _closed_loop(motor, controller, reference, period):
    """Step ``controller`` through ControllerRuntime on the page's motor: (true velocity at each sample, runtime)."""
    return _closed_loop_with(fc.ControllerRuntime(controller, period), motor, reference)


def _closed_loop_with(rt, motor, reference):
    """Step the runtime ``rt`` on ``motor`` from its state: (true velocity at each sample, runtime)."""
    velocity, measured = np.empty_like(reference), 0.0
    for k, r in enumerate(reference):
        torque = rt.step(reference=r, measured=measured)
        velocity[k] = motor.velocity
        measured = motor.step(torque)
    return velocity, rt


@pytest.mark.parametrize("period", [0.01, 0.004])
def test_the_default_learns_as_fast_per_second_at_another_control_rate(period):
    """tuned_period: the default's per-sample settings were chosen at 1 kHz; at the paper's 100 Hz (and at
    250 Hz) the controller rescales them, so it learns as fast per second and waits as long at rest. The
    page's motor, stepped at that period (its lag 2 ms: stable Euler sub-steps of 1 ms), the Fig. 8 sine:
    measured 10 ms stuck per crossing (one sample) and 0.036 rad/s RMS at 100 Hz against 40 ms and 0.084
    per sample as given; PI sticks 170-180 ms."""
    ns = _namespace()
    t = np.arange(0.0, 60.0, period)
    reference = np.sin(2 * np.pi * 0.25 * t)
    last = t >= 52.0

    def run(controller):
        velocity, rt = _closed_loop(ns["NumpyMotor"](lag=0.002, period=period), controller, reference, period)
        stuck = float(np.mean(fc.metrics.stuck_times(t[last], reference[last], velocity[last])))
        return stuck, float(np.sqrt(np.mean((reference[last] - velocity[last]) ** 2))), rt

    pi_stuck, pi_rms, _ = run(fc.PIController(pi=presets.paper_pi()))
    stuck, rms, rt = run(presets.neurofuzzy_controller(1))
    per_sample_stuck, per_sample_rms, _ = run(presets.neurofuzzy_controller(1, tuned_period=0.0))
    assert rt.phase == fc.Phase.COMPENSATE
    assert stuck <= 0.1 * pi_stuck and rms <= 0.25 * pi_rms
    assert rms < 0.8 * per_sample_rms and stuck <= per_sample_stuck


class _Delayed:
    """The page's motor with its torque command applied ``periods`` periods late (a transport delay)."""

    def __init__(self, motor, periods=1):
        self.motor, self.queue = motor, [0.0] * periods

    @property
    def velocity(self):
        return self.motor.velocity

    def step(self, torque):
        self.queue.append(torque)
        return self.motor.step(self.queue.pop(0))


def test_a_pi_loop_that_runs_away_both_ways_is_commissioned_again_with_gentler_gains():
    """At 50 Hz with a period of delay (20 ms late) the paper's PI oscillates between the torque limits; under
    commissioning's excitation it runs away in both directions within the first second. The controller then starts
    the excitation again a retune step (1/sqrt(2)) lower, until the loop holds, and commissions as on any plant;
    before, it ended FAILED (RUNAWAY) at 1 s and stayed that unstable PI. Measured on this motor: 3 retries
    (PI x 0.35), COMPENSATE after 33 s of plant time, RMS 0.14 rad/s against PI's 5.7."""
    ns = _namespace()
    period = 0.02
    t = np.arange(0.0, 60.0, period)
    reference = np.sin(2 * np.pi * 0.25 * t)
    last = t >= 52.0

    def run(controller):
        motor = _Delayed(ns["NumpyMotor"](lag=0.002, period=period))
        velocity, rt = _closed_loop(motor, controller, reference, period)
        return float(np.sqrt(np.mean((reference[last] - velocity[last]) ** 2))), rt

    pi_rms, _ = run(fc.PIController(pi=presets.paper_pi()))
    rms, rt = run(presets.neurofuzzy_controller(1))
    ident = rt.identification
    assert pi_rms > 1.0  # the configured PI alone is unstable here
    assert rt.phase == fc.Phase.COMPENSATE and not (rt.faults & fc.Fault.IDENTIFICATION)
    assert 1 <= ident["retries"] <= 4 and 0.249 <= ident["pi_scale"] <= 2 ** (-ident["retries"] / 2) + 1e-9
    assert ident["horizon"] >= 6  # the fit's torque lags: the delayed response is inside the horizon
    assert rms < 0.1 * pi_rms
    # with the retune off nothing is retried: FAILED (RUNAWAY), the configured PI, as unstable as before
    default = presets.neurofuzzy_controller(1)
    off_rms, off = run(default.replace(commission=dataclasses.replace(default.commission, retune_radius=0.0)))
    assert off.phase == fc.Phase.FAILED and off.commission_reason.name == "RUNAWAY"
    assert off.identification["retries"] == 0 and off_rms > 1.0


@pytest.mark.parametrize(
    ("inertia", "damping", "lag", "delay"),
    [(0.0043, 0.2, 0.002, 3), (0.0036, 0.3, 0.001, 4), (0.0043, 0.3, 0.004, 2)],
)
def test_a_pi_loop_that_oscillates_under_the_excitation_bangs_the_torque_limits_for_under_a_second(
    inertia, damping, lag, delay
):
    """A light motor (J x0.25-0.3, B x0.2-0.3) with 2-4 ms of delay at 1 kHz: the paper's PI alone oscillates
    between the torque limits. Commissioning now checks the loop every 0.25 s of the excitation, not from its first
    second on, and starts the excitation again as soon as a run-away both ways holds, so the command sits at the
    limits for less than half a second in all. Measured on these motors: 0.36, 0.45 and 0.22 s; before, 1.10 s,
    9.8 s (it ended FAILED after 3 retries and stayed that unstable PI) and 0.55 s."""
    ns = _namespace()
    period = 0.001
    t = np.arange(0.0, 12.0, period)
    reference = np.sin(2 * np.pi * 0.25 * t)

    def motor():
        return _Delayed(ns["NumpyMotor"](J=inertia, B=damping, lag=lag, period=period), delay)

    pi_velocity, _ = _closed_loop(motor(), fc.PIController(pi=presets.paper_pi()), reference[:4000], period)
    assert np.sqrt(np.mean((reference[:4000] - pi_velocity) ** 2)) > 2.0  # PI alone: unstable

    rt, plant, measured = fc.ControllerRuntime(presets.neurofuzzy_controller(1), period), motor(), 0.0
    torque = np.empty_like(reference)
    for k, r in enumerate(reference):
        torque[k] = rt.step(reference=r, measured=measured)
        measured = plant.step(torque[k])
    saturated = np.flatnonzero(np.abs(torque) >= rt.controller.pi.output_limit * (1 - 1e-12))
    assert rt.phase == fc.Phase.LEARN and not (rt.faults & fc.Fault.IDENTIFICATION)
    assert saturated.size * period < 0.6 and saturated[-1] * period < 1.5


def test_a_loop_that_answers_late_is_learned_at_a_slower_pace_and_the_pace_is_saved():
    """tuned_latency: at the paper's 100 Hz with 2 periods of delay the motor answers a torque 30 ms late
    (commissioning's identified latency); the learning law, paced for answers within 10 ms, is paced as if
    tuned at 3 ms instead of 1 ms. Measured on this motor (seeds 1, 2): max error 0.37-0.39 rad/s against
    0.49-0.50 unpaced (tuned_latency = 0), RMS the same (0.121 against 0.117-0.119), 10 ms stuck per crossing
    either way; PI alone is unstable here (RMS 4.4). The pace is part of the trained parameters: a fresh
    controller loading them controls the motor exactly as the trained one."""
    ns = _namespace()
    period = 0.01
    t = np.arange(0.0, 40.0, period)
    reference = np.sin(2 * np.pi * 0.25 * t)
    last = t >= 32.0

    def motor():
        return _Delayed(ns["NumpyMotor"](lag=0.002, period=period), periods=2)

    def run(controller):
        velocity, rt = _closed_loop(motor(), controller, reference, period)
        e = reference[last] - velocity[last]
        return float(np.sqrt(np.mean(e**2))), float(np.max(np.abs(e))), rt

    pi_rms, _, _ = run(fc.PIController(pi=presets.paper_pi()))
    rms, peak, rt = run(presets.neurofuzzy_controller(1))
    off_rms, off_peak, off = run(presets.neurofuzzy_controller(1, tuned_latency=0.0))
    assert rt.phase == off.phase == fc.Phase.COMPENSATE
    assert rt.identification["latency"] == pytest.approx(3 * period)  # the sample and 2 periods of delay
    assert rt.get_params()["commissioning"]["latency"] == pytest.approx(3 * period)
    assert pi_rms > 1.0 and rms < 0.1 * pi_rms
    assert peak < 0.8 * off_peak and rms < 1.05 * off_rms
    # the pace travels with the parameters: loaded into a fresh controller, the same torques on the same motor
    trained = rt.get_params()
    fresh = fc.ControllerRuntime(presets.neurofuzzy_controller(1), period)
    fresh.set_params(trained)
    rt.restart()
    (a, _), (b, _) = _closed_loop_with(rt, motor(), reference[:800]), _closed_loop_with(fresh, motor(), reference[:800])
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("lag", [0.0, 0.004])
def test_a_current_loop_lag_is_identified_and_led_on_the_numpy_plant(lag):
    """lag_lead: commissioning fits the lag between command and torque that the dither shows
    (identification["lag"]) on the doc's numpy motor, written apart from fricomp's plant: none without a current
    loop, within 0.8-1.25 x it with one (4 ms: 3.25; the family's spread, docs/learning.md tenth round); the lead
    on T1 is lag_lead x lag / period, travels with the parameters, and the loop it leads tracks the sine."""
    ns = _namespace()
    period = 0.001
    t = np.arange(0.0, 36.0, period)
    reference = np.sin(2 * np.pi * 0.25 * t)
    # lag = 1e-4 is its Euler sub-step: the torque is the command, no lag
    motor = ns["NumpyMotor"](lag=lag if lag > 0 else 1e-4)
    velocity, rt = _closed_loop(motor, presets.neurofuzzy_controller(1), reference, period)
    assert rt.phase == fc.Phase.COMPENSATE
    found = rt.identification["lag"]
    if lag == 0:
        assert found <= 0.5e-3
    else:
        assert 0.8 * lag <= found <= 1.25 * lag
    assert rt.get_params()["commissioning"]["lag"] == found
    e = reference[t >= 32.0] - velocity[t >= 32.0]
    assert float(np.sqrt(np.mean(e**2))) < 0.05


def test_the_default_controls_a_drive_with_other_torques_exactly_as_the_nominal_one():
    """tuned_torque_limit: the default's torque-valued settings were chosen for the PI's 10 N·m limit; on a
    drive with s x the torques (inertia, damping, friction, gains and limit x s) the controller rescales them,
    so it commissions, learns and compensates exactly as on the nominal drive. With s a power of 2 every
    product is exact: the velocities are bit for bit the nominal run's. Unscaled, T2's weight bound of 2 N·m
    capped the compensation of 10 x the page's motor (friction 3.6 N·m) at 45 % of PI's stuck time."""

    ns = _namespace()
    period, pi = 0.001, presets.paper_pi()
    t = np.arange(0.0, 34.0, period)
    reference = np.sin(2 * np.pi * 0.25 * t)

    def run(s):
        motor = ns["NumpyMotor"](J=0.0215 * s, B=0.9 * s, Fc=0.36 * s, Fs=0.55 * s)
        scaled = dataclasses.replace(pi, kp=pi.kp * s, ki=pi.ki * s, output_limit=pi.output_limit * s)
        return _closed_loop(motor, presets.neurofuzzy_controller(1, pi=scaled), reference, period)

    nominal, rt = run(1.0)
    assert rt.phase == fc.Phase.COMPENSATE
    for s in (1 / 64, 64.0):
        velocity, scaled = run(s)
        assert scaled.phase == fc.Phase.COMPENSATE and scaled.identified_gain == rt.identified_gain / s
        np.testing.assert_array_equal(velocity, nominal)


def test_the_protocol_runs_on_the_numpy_plant(capsys):
    ns = _namespace()
    ns.update(fc=fc, presets=presets)
    exec(compile(BLOCKS[2], str(DOC), "exec"), ns)
    printed = capsys.readouterr().out.strip()
    assert f"It prints `{printed}`." in DOC.read_text()  # the page quotes what it prints
    pi, nf = ns["pi"], ns["nf"]
    assert pi.metrics["stuck_time_per_crossing"] > 0.1  # the numpy plant sticks like a real one under PI
    assert nf.metrics["stuck_time_per_crossing"] < pi.metrics["stuck_time_per_crossing"]
    assert np.all(np.isnan(nf.result.friction)) and nf.result.first_nonfinite() is None


class LinearMotor:
    """The exact zero-order-hold discretisation of J dw/dt = -B w + T (independent of the C plant)."""

    def __init__(self, plant=fc.Plant(), period=0.001):
        self.a = np.exp(-plant.damping / plant.inertia * period)
        self.b = (1 - self.a) / plant.damping
        self.B, self.tau, self.period = plant.damping, plant.inertia / plant.damping, period
        self.reset()

    def reset(self):
        self.velocity = self.position = 0.0

    def step(self, torque):
        final = torque / self.B  # w -> final exponentially: integrate that exactly for the position
        self.position += final * self.period + (self.velocity - final) * self.tau * (1 - self.a)
        self.velocity = self.a * self.velocity + self.b * torque
        return self.velocity


@pytest.mark.parametrize(
    "controller",
    [fc.PIController(), presets.paper_neurofuzzy_controller(3, jacobian_floor_fraction=None)],
    ids=["pi", "neurofuzzy"],
)
def test_plant_loop_matches_the_c_simulation_on_the_same_plant(controller):
    r = fc.reference.sine(3.0, 0.001, 1.0, 0.5)
    sim = fc.Simulation(fc.Plant(substeps=50), controller).run(r)
    loop = fc.PlantLoop(LinearMotor(), controller).run(r)
    # RK4 with 50 sub-steps against the exact solution: the same loop to integration accuracy
    for name in ("velocity", "measured", "torque", "t1", "t2", "nni_output", "jacobian"):
        np.testing.assert_allclose(getattr(loop, name), getattr(sim, name), rtol=0, atol=1e-7, err_msg=name)
    np.testing.assert_allclose(loop.position, sim.position, rtol=0, atol=1e-7)
    bare = fc.PlantLoop(LinearMotor().step, controller).run(r)  # no position: the integral of the velocity
    np.testing.assert_allclose(bare.position, sim.position, rtol=0, atol=1e-3)


def test_plant_loop_takes_a_callable_continues_and_restarts():
    motor = LinearMotor()
    loop = fc.PlantLoop(motor.step, fc.PIController())  # a bare callable: no reset, no velocity
    a = loop.run(np.ones(500))
    b = loop.run(np.ones(500))
    assert loop.time == pytest.approx(1.0) and b.t[0] == pytest.approx(0.5)
    np.testing.assert_array_equal(a.velocity, a.measured)  # scored on the measurement
    assert b.measured[0] > a.measured[-1]  # it went on from where it was
    obj = fc.PlantLoop(LinearMotor(), fc.PIController())
    first = obj.run(np.ones(300))
    obj.restart()
    np.testing.assert_array_equal(obj.run(np.ones(300)).velocity, first.velocity)  # at rest again, same run


def test_user_plant_errors_name_the_argument():
    with pytest.raises(TypeError, match="plant: needs a step"):
        fc.PlantLoop(object(), fc.PIController())
    with pytest.raises(ValueError, match="sensor: a plant of your own"):
        protocol.run_case(fc.PIController(), LinearMotor(), fc.Sensor(), "sine")
    with pytest.raises(ValueError, match="load: a user plant"):
        protocol.run_case(fc.PIController(), LinearMotor(), kind="sine", load=0.1)
    with pytest.raises(ValueError, match="reference: must be a 1-D"):
        fc.PlantLoop(LinearMotor(), fc.PIController()).run([[1.0]])


def test_compare_with_pi_on_a_user_plant():
    rows = protocol.compare_with_pi(presets.paper_neurofuzzy_controller, seeds=[1], plant=LinearMotor())
    c_pi = protocol.run_case(fc.PIController(pi=presets.paper_pi()), fc.Plant(substeps=50), None, "sine").metrics
    for key in ("stuck_time_per_crossing", "rms_error", "max_error"):  # the same PI case as on the C plant
        assert rows[0]["pi_sine"][key] == pytest.approx(c_pi[key], rel=1e-6, abs=1e-9), key
    assert set(rows[0]) >= {"stuck_cut", "rms_cut", "passed"}


def _commissioning(seed=1):
    return presets.paper_neurofuzzy_controller(
        seed, jacobian_floor_fraction=None, commission=fc.Commission(enable=True)
    )


def test_protocol_lets_a_self_commissioning_controller_identify_by_itself():
    ns = _namespace()
    case = protocol.run_case(_commissioning(), ns["NumpyMotor"](), kind="sine")
    c = case.commissioning
    assert c["phase"] == "COMPENSATE" and c["reason"] == "OK" and c["time"] == pytest.approx(30.0)
    # the phases as recorded per sample: excitation, then learning on the reference, then compensation
    assert c["learn_start"] == pytest.approx(10.0, abs=0.002)
    assert c["compensate_start"] == pytest.approx(30.0, abs=0.002)
    assert list(np.unique(case.learning.phase)) == [fc.Phase.EXCITE, fc.Phase.LEARN, fc.Phase.COMPENSATE]
    assert np.count_nonzero(case.learning.phase == fc.Phase.COMPENSATE) <= 2  # phase after each sample: the end
    assert np.all(case.result.phase == fc.Phase.COMPENSATE)
    assert case.pretrain is None and case.learning.t.size == 30000  # no Python pre-training: one run in C
    assert 0 < c["identified_gain"] < 1 / ns["NumpyMotor"]().B  # positive, below the static gain 1/B
    pi = protocol.run_case(fc.PIController(pi=presets.paper_pi()), ns["NumpyMotor"](), kind="sine")
    assert case.metrics["stuck_time_per_crossing"] < 0.5 * pi.metrics["stuck_time_per_crossing"]


class InvertedMotor(LinearMotor):
    """A plant wired the wrong way round: positive torque drives it backwards."""

    def step(self, torque):
        return super().step(-torque)


@pytest.mark.parametrize(("freeze", "value"), [(0.0, 0.3), (3.0, 0.3), (7.5, -1.0)])
def test_a_reading_frozen_during_the_excitation_stops_it_with_a_named_reason(freeze, value):
    """A sensor stuck at a non-zero reading while commissioning excites the motor: the excitation stops 0.5 s into the
    freeze (10 x frozen_time with the command moving), FAILED with CommissionReason.IMPLAUSIBLE and the
    FROZEN_MEASUREMENT fault. Before, it drove the motor blind to the end of its 10 s and said RUNAWAY (NONFINITE for
    the late freeze)."""
    ns = _namespace()
    motor, rt, measured, k = ns["NumpyMotor"](), fc.ControllerRuntime(presets.neurofuzzy_controller(1), 0.001), 0.0, 0
    while k < 11000 and rt.phase in (fc.Phase.NONE, fc.Phase.EXCITE):
        velocity = motor.step(rt.step(reference=0.0, measured=measured))
        measured = value if k * 0.001 >= freeze else velocity
        k += 1
    assert rt.phase == fc.Phase.FAILED and rt.commission_reason == fc.CommissionReason.IMPLAUSIBLE
    assert rt.faults & fc.Fault.FROZEN_MEASUREMENT and rt.faults & fc.Fault.IDENTIFICATION
    assert freeze + 0.5 < k * 0.001 < freeze + 0.8


def test_a_plant_that_cannot_be_identified_ends_in_pi_with_a_named_fault():
    loop = fc.PlantLoop(InvertedMotor(), _commissioning())
    res = loop.run(np.zeros(15000))
    assert res.phase[0] == fc.Phase.EXCITE and res.phase[-1] == fc.Phase.FAILED and res.phase_start("LEARN") is None
    assert loop.phase == fc.Phase.FAILED and fc.Fault.IDENTIFICATION in loop.faults
    assert loop.commission_reason in (fc.CommissionReason.RUNAWAY, fc.CommissionReason.GAIN_SIGN)
    after = loop.run(fc.reference.sine(4.0, 0.001))
    assert np.all(after.t2 == 0)  # it does not compensate with a model it does not trust
    assert res.first_nonfinite() is None and np.all(np.isfinite(after.torque))


def test_motors_far_beyond_the_family_compensate_or_stay_the_pi(capsys):
    """bench/any_plant.py (docs/learning.md, "Any plant"): its numpy motor far outside the drives family, stepped
    through ControllerRuntime with nothing else done. Case 0 (J x3.8, 2.7 ms lag, 2 periods of delay) compensates
    and cuts PI's stuck time; case 48 (J x0.43, B x0.07, 3.4 ms lag, 3 periods) has a PI that diverges, the
    commissioning retunes it, and the neuro-fuzzy controller is no worse than that retuned PI; case 1 (J x12.8,
    2^12 counts/rev: one count a sample is 1.5 rad/s) is too coarse to see move and stays the PI, its runs the
    PI's within 1 %."""
    mod = bench_scripts.load("any_plant")
    ok, retuned, coarse = (mod.case(i) for i in (0, 48, 1))
    for r in (ok, retuned, coarse):
        assert r["nf"]["finite"] and not r["nf"]["diverged"]
    assert ok["phase"] == "COMPENSATE" and not ok["worse"] and ok["nf"]["stuck"] <= 0.2 * ok["pi"]["stuck"]
    assert retuned["phase"] == "COMPENSATE" and retuned["pi"]["diverged"] and not retuned["retuned"]["diverged"]
    assert (
        retuned["scale"] < 1 and not retuned["worse_retuned"] and retuned["nf"]["rms"] < 0.5 * retuned["retuned"]["rms"]
    )
    assert (coarse["phase"], coarse["reason"]) == ("FAILED", "NOT_MOVING")
    for m in ("rms", "max"):
        assert coarse["nf"][m] == pytest.approx(coarse["pi"][m], rel=0.01)
    assert mod.main(["--only", "1", "--workers", "1"]) == 0
    assert "case 1 (J×12.77 B×2.37 2^12 lag 0.0 ms delay 4): FAILED (NOT_MOVING)" in capsys.readouterr().out
