"""Self-commissioning and measurement plausibility (csrc/fricomp/fc_commission.h), through ControllerRuntime.

The plant is written here in plain Python (not fricomp's C plant): the controller
is stepped on it sample by sample, as a user would on their own simulator or motor.
Phases, reasons and fault bits are read through the C getters and compared with the
C constants (lib.FC_*), never with numbers written here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import bench_scripts
import fricomp as fc
from fricomp import presets
from fricomp._c import ffi, lib

TS = 0.001


class Motor:
    """J dw/dt = s T_a - B w - F(w) - load, Stribeck friction with stiction (stick while
    |drive| <= F_s at w = 0), semi-implicit Euler with 5 sub-steps; an optional delay of
    whole periods; the measurement is w plus Gaussian noise, or a constant when stuck."""

    def __init__(
        self,
        J=0.0143,
        B=0.9385,
        Fc=0.3,
        Fs=0.5,
        ws=0.05,
        sign=1.0,
        delay=0,
        noise=0.002,
        seed=1,
        stuck_at=None,
        limit=10.0,
    ):
        self.J, self.B, self.Fc, self.Fs, self.ws, self.sign, self.limit = J, B, Fc, Fs, ws, sign, limit
        self.noise, self.stuck_at = noise, stuck_at
        self.queue = [0.0] * delay  # commands of the last `delay` periods, newest first
        self.w = 0.0
        self.rng = np.random.default_rng(seed)

    def measure(self) -> float:
        if self.stuck_at is not None:
            return self.stuck_at
        return self.w + self.noise * float(self.rng.standard_normal())

    def step(self, u: float) -> None:
        self.queue.insert(0, min(max(u, -self.limit), self.limit))
        drive = self.sign * self.queue.pop()
        h = TS / 5
        for _ in range(5):
            if self.w == 0.0 and abs(drive) <= self.Fs:
                continue
            if self.w == 0.0:
                f = math.copysign(self.Fs, drive)
            else:
                f = math.copysign(self.Fc + (self.Fs - self.Fc) * math.exp(-((self.w / self.ws) ** 2)), self.w)
            wn = (self.J * self.w + h * (drive - f)) / (self.J + h * self.B)
            if self.w != 0.0 and (wn > 0) != (self.w > 0) and abs(drive) <= self.Fs:
                wn = 0.0
            self.w = wn


def commissioning(seed=1, **changes):
    """The default controller with commissioning and plausibility on (whatever the preset says)."""
    settings = dict(commission=fc.Commission(enable=True), plausibility=fc.Plausibility(enable=True))
    return presets.neurofuzzy_controller(seed).replace(**{**settings, **changes})


def sine(k: int) -> float:
    return math.sin(2 * math.pi * 0.25 * k * TS)


def drive(rt, motor, n, start=0, garbage=None, record=None):
    """Step n samples of the 0.25 Hz sine; `garbage` = (k0, k1, value) replaces the measurement."""
    for k in range(start, start + n):
        y = motor.measure()
        if garbage is not None and garbage[0] <= k < garbage[1]:
            y = garbage[2]
        u = rt.step(sine(k), y)
        if record is not None:
            record.append((sine(k), motor.w, rt.t2))
        motor.step(u)
    return start + n


def phase(rt) -> int:
    return lib.fc_controller_phase(rt._controller_ptr())


def reason(rt) -> int:
    return lib.fc_controller_commission_reason(rt._controller_ptr())


@pytest.fixture(scope="module")
def commissioned():
    """A controller stepped 30 s on the paper motor from untrained, with its phases sampled."""
    rt = fc.ControllerRuntime(commissioning(1), TS)
    motor = Motor()
    seen = []
    k = 0
    t2_while_exciting = 0.0
    for _ in range(300):
        for _ in range(100):
            y = motor.measure()
            u = rt.step(sine(k), y)
            if phase(rt) == lib.FC_PHASE_EXCITE:
                t2_while_exciting = max(t2_while_exciting, abs(rt.t2))
            motor.step(u)
            k += 1
        seen.append((k, phase(rt), lib.fc_controller_commission_time_left(rt._controller_ptr())))
    return rt, motor, k, seen, t2_while_exciting


def test_default_config_has_no_machine():
    # the paper path: no commissioning, phase NONE, nothing identified
    for ctrl in (
        presets.paper_neurofuzzy_controller(1, jacobian_floor_fraction=None),
        fc.NeuroFuzzyController(),
        fc.PIController(),
    ):
        rt = fc.ControllerRuntime(ctrl, TS)
        assert phase(rt) == lib.FC_PHASE_NONE
        assert math.isnan(lib.fc_controller_identified_gain(rt._controller_ptr()))
    assert fc.Commission().enable is False and fc.Plausibility().enable is False


def test_dataclasses_match_the_c_structs():
    import dataclasses

    from fricomp.system import _c_fields

    assert tuple(f.name for f in dataclasses.fields(fc.Commission)) == _c_fields("fc_commission_config_t")
    assert tuple(f.name for f in dataclasses.fields(fc.Plausibility)) == _c_fields("fc_plausibility_config_t")
    c = lib.fc_commission_default_config()
    assert fc.Commission().excite_time == c.excite_time and fc.Commission().learn_time == c.learn_time


def test_phases_in_order_at_the_documented_times(commissioned):
    rt, _, _, seen, t2_while_exciting = commissioned
    phases = [p for _, p, _ in seen]
    # excitation for excite_time (10 s), learning to 30 s, then compensating
    assert {p for k, p, _ in seen if k < 10000} == {lib.FC_PHASE_EXCITE}
    assert {p for k, p, _ in seen if 10000 <= k < 30000} == {lib.FC_PHASE_LEARN}
    assert phases[-1] == lib.FC_PHASE_COMPENSATE
    assert t2_while_exciting == 0.0  # no compensation with a model not yet checked
    left = [t for k, _, t in seen]
    assert left[0] == pytest.approx(29.9, abs=1e-6) and left[-1] == 0.0
    assert all(a >= b for a, b in zip(left, left[1:]))
    assert reason(rt) == lib.FC_COMMISSION_OK
    ident = lib.fc_controller_identification(rt._controller_ptr())
    assert ident.valid == 1 and ident.peak_lag == 1
    # the paper motor's dw(k+1)/dT(k) under a zero-order hold: (1 - a) / B
    a = math.exp(-0.9385 * TS / 0.0143)
    assert ident.gain == pytest.approx((1 - a) / 0.9385, rel=0.25)
    assert lib.fc_controller_jacobian_floor(rt._controller_ptr()) == pytest.approx(0.8 * ident.gain)
    assert rt.faults & ~lib.FC_FAULT_SATURATED == 0


def test_commissioned_controller_compensates(commissioned):
    # after the 30 s of commissioning + learning: the dead zone against a PI on the same motor
    rt, motor, k, _, _ = commissioned
    rec = []
    drive(rt, motor, 4000, start=k, record=rec)
    pi_rt, pi_motor, pi_rec = fc.ControllerRuntime(fc.PIController(pi=presets.paper_pi()), TS), Motor(), []
    drive(pi_rt, pi_motor, k + 4000, record=pi_rec)

    def stuck(rec):
        r, w = np.array([x[0] for x in rec]), np.array([x[1] for x in rec])
        return np.count_nonzero((np.abs(r) > 0.01) & (np.abs(w) <= 0.01))

    assert stuck(rec) < 0.2 * stuck(pi_rec[-4000:])
    assert any(x[2] != 0 for x in rec)


def test_restart_keeps_and_set_params_skips(commissioned):
    rt = commissioned[0]
    c = rt._controller_ptr()
    gain, floor = lib.fc_controller_identified_gain(c), lib.fc_controller_jacobian_floor(c)
    params = rt.get_params()
    rt.restart()
    assert phase(rt) == lib.FC_PHASE_COMPENSATE
    assert lib.fc_controller_identified_gain(c) == gain and lib.fc_controller_jacobian_floor(c) == floor
    assert rt.get_params() == params
    # a fresh commissioning controller given trained parameters does not commission
    fresh = fc.ControllerRuntime(commissioning(2), TS)
    assert phase(fresh) == lib.FC_PHASE_EXCITE
    fresh.set_params(params)
    assert phase(fresh) == lib.FC_PHASE_COMPENSATE
    assert lib.fc_controller_commission_time_left(fresh._controller_ptr()) == 0.0


def test_recommission_and_reset_start_over():
    rt = fc.ControllerRuntime(commissioning(3), TS)
    motor = Motor()
    drive(rt, motor, 10500)
    assert phase(rt) == lib.FC_PHASE_LEARN
    params = rt.get_params()
    assert lib.fc_controller_recommission(rt._controller_ptr()) == lib.FC_OK
    assert phase(rt) == lib.FC_PHASE_EXCITE
    assert lib.fc_controller_commission_time_left(rt._controller_ptr()) == pytest.approx(30.0)
    assert math.isnan(lib.fc_controller_identified_gain(rt._controller_ptr()))
    after = rt.get_params()
    assert (after["nni"], after["nfn"]) == (params["nni"], params["nfn"])  # the weights are the starting point, kept
    # what the identification left goes: the configured gain, PI and floor (the learned viscous b stays)
    assert params["commissioning"]["plant_gain"] > 0 and params["commissioning"]["jacobian_floor"] is not None
    assert {**after["commissioning"], "viscous": 0} == {
        "plant_gain": 0.0,
        "pi_kp": rt.controller.pi.kp,
        "pi_ki": rt.controller.pi.ki,
        "jacobian_floor": None,
        "max_velocity_step": None,
        "viscous": 0,
        "latency": 0.0,  # the pace commissioning set (tuned_latency) goes with it
        "lag": 0.0,  # and the lead on the identified actuator lag (lag_lead)
    }
    rt.reset()  # back to the configuration: untrained, commissioning again
    assert phase(rt) == lib.FC_PHASE_EXCITE and rt.faults == 0
    assert rt.get_params() != params


UNIDENTIFIABLE = {
    "torque sign inverted": (dict(sign=-1.0), {}, "FC_COMMISSION_RUNAWAY"),
    "torque limit below breakaway": (dict(limit=0.4), dict(pi=fc.PI(output_limit=0.4)), "FC_COMMISSION_NOT_MOVING"),
    "sensor stuck at 0": (dict(stuck_at=0.0), {}, "FC_COMMISSION_NOT_MOVING"),
    "zero excitation": (
        {},
        dict(commission=fc.Commission(enable=True, excite_amplitude=0.0, excite_dither=0.0)),
        "FC_COMMISSION_NO_EXCITATION",
    ),
}


@pytest.mark.parametrize("motor_kw, ctrl_kw, expected", UNIDENTIFIABLE.values(), ids=UNIDENTIFIABLE.keys())
def test_unidentifiable_plant_stays_pi_with_a_named_fault(motor_kw, ctrl_kw, expected):
    rt = fc.ControllerRuntime(commissioning(1).replace(**ctrl_kw), TS)
    motor = Motor(**motor_kw)
    k = 0
    while phase(rt) == lib.FC_PHASE_EXCITE and k < 10001:
        k = drive(rt, motor, 1, start=k)
    assert phase(rt) == lib.FC_PHASE_FAILED
    assert reason(rt) == getattr(lib, expected)
    assert rt.faults & lib.FC_FAULT_IDENTIFICATION
    # ...and a PI from then on: no compensation, nothing learned
    params = rt.get_params()
    rec = []
    drive(rt, Motor(**motor_kw), 2000, record=rec)
    assert all(x[2] == 0.0 for x in rec)
    assert rt.get_params() == params
    assert phase(rt) == lib.FC_PHASE_FAILED


def test_garbage_measurements_are_flagged_and_not_learned():
    """Issue 9 item 4: 1 s of 1e6 rad/s readings after commissioning; within a few
    seconds the tracking error is back within 1.2 x PI's (on the same readings)."""
    k0, k1, n = 31000, 32000, 36000
    window = slice(33000, 36000)  # 1 s after the garbage ends, 3 s long

    def rms(rec):
        r, w = np.array([x[0] for x in rec]), np.array([x[1] for x in rec])
        return float(np.sqrt(np.mean((r[window] - w[window]) ** 2)))

    nf, nf_rec = fc.ControllerRuntime(commissioning(1), TS), []
    drive(nf, Motor(), n, garbage=(k0, k1, 1e6), record=nf_rec)
    pi, pi_rec = fc.ControllerRuntime(fc.PIController(pi=presets.paper_pi()), TS), []
    drive(pi, Motor(), n, garbage=(k0, k1, 1e6), record=pi_rec)
    assert rms(nf_rec) <= 1.2 * rms(pi_rec)
    assert nf.faults & lib.FC_FAULT_IMPLAUSIBLE_ACCELERATION  # the flag says why
    assert phase(nf) == lib.FC_PHASE_COMPENSATE
    # the first stand_in_time of it is replaced by the last plausible reading (T2 goes on with it); after
    # that the readings are believed, and get no compensation
    stand_in = round(fc.Plausibility().stand_in_time / TS)
    assert stand_in == 5
    assert all(x[2] == 0.0 for x in nf_rec[k0 + stand_in : k1])
    assert lib.fc_controller_plausibility_flags(nf._controller_ptr()) == 0  # the last sample was plausible


def _spiky_run(rt, spikes, value, n=36000, k0=31000):
    """The sine after commissioning, with `spikes` = [(first sample, length), ...] of `value` readings;
    returns the maximum tracking error and |T| over 31-36 s."""
    motor, err, torque = Motor(), 0.0, 0.0
    bad = set()
    for first, length in spikes:
        bad.update(range(first, first + length))
    for k in range(n):
        y = value if k in bad else motor.measure()
        u = rt.step(sine(k), y)
        if k >= k0:
            err, torque = max(err, abs(sine(k) - motor.w)), max(torque, abs(u))
        motor.step(u)
    return err, torque


SPIKES = [(31500 + 1000 * i, 1 + i % 5) for i in range(4)]  # 1-4 samples, once a second


@pytest.mark.parametrize("value", [50.0, -1e6, float("nan"), float("inf")])
def test_a_spike_or_dropout_of_a_few_samples_is_stood_in_for(value):
    """A spike or a missing reading of 1-4 samples (within stand_in_time) does not reach the PI:
    the tracking error and the torque are those of the run without it, within 2 %; with the stand-in
    off, a spike puts the command at the torque limit and a dropout cuts the torque to 0."""
    clean_err, clean_torque = _spiky_run(fc.ControllerRuntime(commissioning(1), TS), [], 0.0)
    rt = fc.ControllerRuntime(commissioning(1), TS)
    err, torque = _spiky_run(rt, SPIKES, value)
    assert err <= 1.02 * clean_err and torque <= 1.02 * clean_torque
    assert phase(rt) == lib.FC_PHASE_COMPENSATE
    bit = lib.FC_FAULT_IMPLAUSIBLE_ACCELERATION if np.isfinite(value) else lib.FC_FAULT_NONFINITE_INPUT
    assert rt.faults & bit  # said, though handled
    off = fc.ControllerRuntime(commissioning(1, plausibility=fc.Plausibility(enable=True, stand_in_time=0.0)), TS)
    off_err, off_torque = _spiky_run(off, SPIKES, value)
    assert off_err > 1.5 * clean_err
    if np.isfinite(value):
        assert off_torque == pytest.approx(presets.paper_pi().output_limit)


def test_a_long_dropout_ends_in_zero_torque_and_the_excitation_is_never_stood_in_for():
    rt = fc.ControllerRuntime(commissioning(1), TS)
    motor = Motor()
    drive(rt, motor, 31000)
    torques = []
    for k in range(31000, 31020):  # 20 ms without a reading: 5 stood in for, then 0 N·m
        torques.append(rt.step(sine(k), float("nan")))
        motor.step(torques[-1])
    assert all(t != 0.0 for t in torques[:5]) and all(t == 0.0 for t in torques[5:])
    assert rt.step(sine(31020), motor.measure()) != 0.0  # a reading again: controlled again
    fresh = fc.ControllerRuntime(commissioning(1), TS)
    drive(fresh, Motor(), 1000)
    assert phase(fresh) == lib.FC_PHASE_EXCITE
    progress = fresh.commission_progress
    assert fresh.step(sine(1000), float("nan")) == 0.0  # the excitation pauses: every sample is measured
    assert fresh.commission_progress == progress


@pytest.mark.parametrize("value", [1e300, -1e300, 1e30, 1e6])
@pytest.mark.parametrize("k0, length", [(500, 1), (3000, 3), (8000, 20)])
def test_a_huge_reading_during_the_excitation_is_not_learned(value, k0, length):
    """A huge but finite reading while the controller excites the plant (before any bound is identified)
    stays out of the NNI's learning as it stays out of the fit: the controller commissions and compensates
    as without it. A 1e300 reading learned by the NNI made its weights non-finite, which switched the
    compensation off for good (NONFINITE_STATE, the PI's error)."""
    clean_err, _ = _spiky_run(fc.ControllerRuntime(commissioning(1), TS), [], 0.0)
    rt = fc.ControllerRuntime(commissioning(1), TS)
    err, _ = _spiky_run(rt, [(k0, length)], value)
    assert phase(rt) == lib.FC_PHASE_COMPENSATE
    assert not rt.faults & (lib.FC_FAULT_NONFINITE_STATE | lib.FC_FAULT_IDENTIFICATION)
    assert err <= 1.05 * clean_err


def test_a_locked_rotor_is_named_and_nothing_is_learned_from_it():
    """A shaft held at rest (a jammed load) under the PI's growing torque: once the torque one way exceeds
    stall_factor x the largest it broke away under, for stall_time, FROZEN_MEASUREMENT, T2 = 0 and no
    learning; freed, the controller tracks as before. With the check off the rest teaching pumps the
    levels: its error after the release is larger."""

    def locked_run(controller):
        rt, motor = fc.ControllerRuntime(controller, TS), Motor()
        drive(rt, motor, 32000)  # commissioned; at 32 s the sine starts its rise from 0
        assert phase(rt) == lib.FC_PHASE_COMPENSATE and not rt.faults & lib.FC_FAULT_FROZEN_MEASUREMENT
        t2_after_flag, flagged_at = [], None
        for k in range(32000, 32300):  # 0.3 s locked, the reference rising to 0.9 rad/s
            rt.step(sine(k), motor.measure())  # the torque moves nothing: the shaft is held
            motor.w = 0.0
            if flagged_at is None and lib.fc_controller_plausibility_flags(rt._controller_ptr()):
                flagged_at = k - 32000
            if flagged_at is not None:
                t2_after_flag.append(rt.t2)
        rec: list = []
        drive(rt, motor, 5000, start=32300, record=rec)
        err = np.array([r - w for r, w, _ in rec[2000:]])  # 2-5 s after the release
        return rt, flagged_at, t2_after_flag, float(np.sqrt(np.mean(err**2)))

    rt, flagged_at, t2s, err = locked_run(commissioning(1))
    assert rt.faults & lib.FC_FAULT_FROZEN_MEASUREMENT
    assert flagged_at is not None and flagged_at < 100
    # T2 withheld while it lasts: it lapses only while the PI alone is below the breakaway torque (the torque
    # without T2 is then one friction could hold), for stall_time at a time
    assert sum(t != 0.0 for t in t2s) <= 0.1 * len(t2s)
    off_rt, off_flagged, _, off_err = locked_run(
        commissioning(1, plausibility=fc.Plausibility(enable=True, stall_factor=0.0))
    )
    assert off_flagged is None or not off_rt.faults & lib.FC_FAULT_FROZEN_MEASUREMENT
    assert err < 0.8 * off_err


def test_plausibility_off_learns_the_garbage():
    # the same run without the checks: the failure issue 9 describes (not a requirement, the contrast), with
    # the paper's learning law, whose error e_c = w_d - w-hat goes through the NNI the garbage ruins (the
    # default's feedback-error law does not use the NNI's output and rides it out even without the checks)
    paper = presets.paper_neurofuzzy_controller(
        1, commission=fc.Commission(enable=True), plausibility=fc.Plausibility(enable=False)
    )
    nf, rec = fc.ControllerRuntime(paper, TS), []
    drive(nf, Motor(), 36000, garbage=(31000, 32000, 1e6), record=rec)
    err = np.array([x[0] - x[1] for x in rec[33000:36000]])
    assert float(np.sqrt(np.mean(err**2))) > 1.0
    assert nf.faults & lib.FC_FAULT_IMPLAUSIBLE_ACCELERATION == 0


def test_frozen_and_sign_flags():
    # a reading frozen at 0.7 rad/s while the PI works on it, then a sign-flipped sensor
    rt = fc.ControllerRuntime(commissioning(1), TS)
    motor = Motor()
    drive(rt, motor, 30000)
    rt.clear_faults()
    drive(rt, motor, 300, start=30000, garbage=(30000, 30300, 0.7))
    assert rt.faults & lib.FC_FAULT_FROZEN_MEASUREMENT
    assert not rt.faults & lib.FC_FAULT_IMPLAUSIBLE_ACCELERATION
    rt.restart()
    rt.clear_faults()
    motor = Motor()
    params = rt.get_params()
    for _ in range(1000):
        u = rt.step(1.0, -motor.measure())
        motor.step(u)
    assert rt.faults & lib.FC_FAULT_SIGN_INCONSISTENT
    # the NFN did not learn on the inconsistent samples after the flag (weights move little)
    w0, w1 = np.array(params["nfn"]["weights"]), np.array(rt.get_params()["nfn"]["weights"])
    assert np.max(np.abs(w1 - w0)) < 0.5 * max(1.0, np.max(np.abs(w0)))


FAMILY = {
    "J x3, B x0.3": dict(J=3 * 0.0143, B=0.3 * 0.9385),
    "J x0.5, B x2, friction x1.5": dict(J=0.5 * 0.0143, B=2 * 0.9385, Fc=0.45, Fs=0.75),
    "delay 2 periods, friction x0.5": dict(delay=2, Fc=0.15, Fs=0.25),
}


@pytest.mark.parametrize("motor_kw", FAMILY.values(), ids=FAMILY.keys())
def test_family_members_identified(motor_kw):
    rt = fc.ControllerRuntime(commissioning(4), TS)
    drive(rt, Motor(**motor_kw), 10001)
    assert phase(rt) == lib.FC_PHASE_LEARN, lib.fc_commission_reason_name(reason(rt))
    ident = lib.fc_controller_identification(rt._controller_ptr())
    # the response's first sample after the delay, or the next when it decays by < 1 % a sample (J x3, B x0.3)
    assert ident.peak_lag in (1 + motor_kw.get("delay", 0), 2 + motor_kw.get("delay", 0))
    # the first non-zero sample of the response, (1 - a) / B with a = exp(-B Ts / J)
    J, B = motor_kw.get("J", 0.0143), motor_kw.get("B", 0.9385)
    assert ident.gain == pytest.approx((1 - math.exp(-B * TS / J)) / B, rel=0.25)


def test_the_default_preset_commissions_itself_with_nothing_else_done():
    """Issue 7: ControllerRuntime(presets.neurofuzzy_controller(seed)) stepped on a user's plant ends compensating."""
    rt, motor, rec = fc.ControllerRuntime(presets.neurofuzzy_controller(5), TS), Motor(seed=5), []
    assert phase(rt) == lib.FC_PHASE_EXCITE
    drive(rt, motor, 34000, record=rec)
    assert phase(rt) == lib.FC_PHASE_COMPENSATE and not rt.faults & lib.FC_FAULT_IDENTIFICATION
    pi_rt, pi_rec = fc.ControllerRuntime(fc.PIController(pi=presets.paper_pi()), TS), []
    drive(pi_rt, Motor(seed=5), 34000, record=pi_rec)

    def stuck(rec):
        r, w = np.array([x[0] for x in rec[30000:]]), np.array([x[1] for x in rec[30000:]])
        return np.count_nonzero((np.abs(r) > 0.01) & (np.abs(w) <= 0.01))

    assert stuck(rec) < 0.5 * stuck(pi_rec)


SCENARIO = """
[controller]
kind = "neurofuzzy"
{tables}
[reference]
kind = "step"
[simulation]
duration = 0.5
"""


def test_scenario_tables_reach_the_controller():
    from fricomp import config

    sc = config.loads(
        SCENARIO.format(
            tables="[controller.commission]\nenable = true\nexcite_time = 2.5\n"
            "[controller.plausibility]\nenable = true\nmax_velocity = inf\n"
        )
    )
    assert sc.controller.commission == fc.Commission(enable=True, excite_time=2.5)
    assert sc.controller.plausibility == fc.Plausibility(enable=True)
    rt = fc.ControllerRuntime(sc.controller, TS)
    assert phase(rt) == lib.FC_PHASE_EXCITE
    assert lib.fc_controller_commission_time_left(rt._controller_ptr()) == pytest.approx(22.5)


@pytest.mark.parametrize(
    "tables, key, value",
    [
        ("[controller.commission]\nexcite_time = -1", "controller.commission.excite_time", "-1"),
        ("[controller.commission]\ngain_max = 1e-4", "controller.commission.gain_max", "0.0001"),
        ("[controller.commission]\nenable = 1", "controller.commission.enable", "1"),
        ("[controller.commission]\nrunaway_factor = inf", "controller.commission.runaway_factor", "inf"),
        ("[controller.commission]\nbogus = 2", "controller.commission.bogus", "2"),
        ("[controller.plausibility]\nmax_acceleration = 0", "controller.plausibility.max_acceleration", "0"),
        (
            "[controller.plausibility]\nhold_samples = 99999999999",
            "controller.plausibility.hold_samples",
            "99999999999",
        ),
        ("[controller.commission]\nenable = true\n[controller.pretrain]\nduration = 1", "controller.pretrain", ""),
    ],
    ids=["negative-time", "gain-bounds", "enable-int", "inf", "unknown", "acceleration", "int32", "with-pretrain"],
)
def test_scenario_errors_are_one_line_naming_key_and_value(tables, key, value):
    from fricomp import config

    with pytest.raises(config.ConfigError) as err:
        config.loads(SCENARIO.format(tables=tables))
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(key + ":") and value in msg


def test_pi_scenario_refuses_commission_table():
    from fricomp import config

    with pytest.raises(config.ConfigError, match=r"^controller\.commission: only for"):
        config.loads(SCENARIO.replace('"neurofuzzy"', '"pi"').format(tables="[controller.commission]\nenable = true"))


def test_the_default_preset_checks_plausibility_and_the_paper_preset_does_not():
    assert presets.neurofuzzy_controller(1).plausibility.enable is True
    assert presets.neurofuzzy_controller(1).commission.enable is True
    assert presets.paper_neurofuzzy_controller(1).plausibility.enable is False
    assert presets.paper_neurofuzzy_controller(1).commission.enable is False


def _struct_items(cdata, prefix=""):
    """(path, value) of every scalar in a C struct, arrays included, in declaration order."""
    from fricomp._c import ffi

    if not isinstance(cdata, ffi.CData):
        yield prefix, cdata
        return
    t = ffi.typeof(cdata)
    if t.kind == "struct":
        for name, _ in t.fields:
            yield from _struct_items(getattr(cdata, name), f"{prefix}.{name}")
    elif t.kind == "array":
        for i in range(t.length):
            yield from _struct_items(cdata[i], f"{prefix}[{i}]")
    else:
        yield prefix, cdata


@pytest.mark.parametrize("seed", [1, 2, 123456789])
def test_default_preset_is_the_c_recommended_config(seed):
    """presets.neurofuzzy_controller writes exactly fc_controller_recommended_config into the core: one fact,
    which rt/ and firmware use too; the core's default config stays the paper's."""
    from fricomp._c import ffi

    rec = ffi.new("fc_controller_config_t *", lib.fc_controller_recommended_config(seed))
    mine = presets.neurofuzzy_controller(seed).c_config(float(rec.period))
    got, want = dict(_struct_items(mine[0])), dict(_struct_items(rec[0]))
    assert got.keys() == want.keys()
    differ = {
        k: (got[k], want[k]) for k in want if not (got[k] == want[k] or (got[k] != got[k] and want[k] != want[k]))
    }
    assert differ == {}
    paper = lib.fc_controller_default_config()
    assert paper.kind == lib.FC_CONTROLLER_PI and paper.neurofuzzy.law == lib.FC_NFC_LAW_INDIRECT
    assert paper.neurofuzzy.commission.enable == 0 and tuple(paper.neurofuzzy.nfn.terms) == presets.PAPER_NFN_TERMS


def _arx_loop_poles(comm, kp):
    """Closed-loop poles of the fitted ARX (difference form) under u = -kp w, by numpy's polynomial roots: an
    independent check of the core's power iteration (fc_commission_loop_radius)."""
    th = [comm.theta[i] for i in range(10)]  # c1, c2, b1..b6, f, d (FC_ARX_PARAMS; headers defines are not exported)
    g = kp * comm.y_scale / comm.u_scale
    # y(k+1) = (1 + c1 + c2) y(k) - c2 y(k-1) - g sum_i b_i y(k+1-i)
    ch = np.zeros(6 + 2)
    ch[0], ch[1], ch[2] = 1.0, -(1 + th[0] + th[1]), th[1]
    ch[1 : 1 + 6] += g * np.array(th[2 : 2 + 6])
    return np.roots(ch)


# (J, B factors, lag [s], delay): the paper plant, a heavy lagged one, and a light one with lag and delay whose
# PI loop oscillates (family seed 1 case 134, where the PI alone saturates for seconds)
MARGINAL = dict(inertia=0.55, damping=0.44, torque_lag=0.0038, delay=2)


@pytest.mark.parametrize(
    "plant_kw", [dict(inertia=1.0, damping=1.0), dict(inertia=2.5, damping=0.5, torque_lag=0.004, delay=1), MARGINAL]
)
def test_loop_radius_matches_the_roots(plant_kw):
    from fricomp._c import ffi

    nominal = presets.paper_plant()
    plant = nominal.replace(
        inertia=nominal.inertia * plant_kw["inertia"],
        damping=nominal.damping * plant_kw["damping"],
        torque_lag=plant_kw.get("torque_lag", 0.0),
        delay=plant_kw.get("delay", 0),
    )
    sim = fc.Simulation(
        plant,
        commissioning(2, commission=fc.Commission(enable=True, retune_radius=0.0)),
        fc.Sensor(noise_std=0.002, seed=3),
        TS,
    )
    sim.run(np.zeros(10000))
    comm = sim._controller_ptr().nfc.comm
    for kp in (4.0, 2.0, 1.0):
        want = max(abs(_arx_loop_poles(comm, kp)))
        assert lib.fc_commission_loop_radius(ffi.addressof(comm), kp) == pytest.approx(want, abs=0.01)
    # retune off: nothing changed, nothing reported beyond NaN
    assert sim.identification["pi_scale"] == 1.0 and math.isnan(sim.identification["loop_radius"])


def test_a_marginal_pi_loop_is_retuned_during_the_excitation():
    """A light plant with a current-loop lag and 2 periods of delay: its PI loop is close to oscillating.
    The commissioning sees it in the fit, lowers Kp and Ki until the identified loop's slowest pole is within
    retune_radius, says so in the identification, and the excitation no longer saturates; reset restores the gains."""
    nominal = presets.paper_plant()
    plant = nominal.replace(
        inertia=nominal.inertia * MARGINAL["inertia"],
        damping=nominal.damping * MARGINAL["damping"],
        torque_lag=MARGINAL["torque_lag"],
        delay=MARGINAL["delay"],
    )
    sensor = fc.Sensor(kind="encoder", counts_per_rev=2.0**15, noise_std=0.002, seed=5)
    off = presets.neurofuzzy_controller(7, commission=fc.Commission(enable=True, retune_radius=0.0))
    oscillating = fc.Simulation(plant, off, sensor, TS).run(np.zeros(10000))
    # without the retune: its own excitation drives the loop into a limit cycle at the torque limit
    assert np.mean(np.abs(oscillating.torque[3000:]) >= 10.0 - 1e-9) > 0.1
    ctrl = presets.neurofuzzy_controller(7)
    sim = fc.Simulation(plant, ctrl, sensor, TS)
    excite = sim.run(np.zeros(10000))
    ident = sim.identification
    assert ident["valid"] and ident["loop_radius"] > ctrl.commission.retune_radius
    assert ident["pi_scale"] < 1 and ident["retuned_radius"] <= ctrl.commission.retune_radius
    cfg = sim._controller_ptr().pi.cfg
    assert cfg.kp == pytest.approx(4.0 * ident["pi_scale"]) and cfg.ki == pytest.approx(2.0 * ident["pi_scale"])
    # saturated in the first second or two at most, not in the rest of the excitation
    assert np.mean(np.abs(excite.torque[3000:]) >= 10.0 - 1e-9) == 0
    learn = sim.run(np.resize(0.5 * np.sin(2 * np.pi * 0.25 * np.arange(4000) * TS), 20000))
    assert sim.phase == fc.Phase.COMPENSATE and np.all(np.abs(learn.torque) < 10.0)
    sim.reset()
    assert sim._controller_ptr().pi.cfg.kp == 4.0 and sim.identification["pi_scale"] == 1.0


def test_a_well_damped_loop_is_not_retuned():
    sim = fc.Simulation(presets.paper_plant(), presets.neurofuzzy_controller(3), presets.paper_sensor(3), TS)
    sim.run(np.zeros(10000))
    ident = sim.identification
    assert ident["valid"] and 0 < ident["loop_radius"] < 0.9 and ident["pi_scale"] == 1.0
    assert sim._controller_ptr().pi.cfg.kp == 4.0


def test_a_slow_heavy_loop_is_not_retuned_slower():
    """A heavy inertia's slowest mode is a real pole near 1: beyond retune_radius, but a lower Kp moves it
    closer to 1, so the retune takes no step (it went to 1/4 of the gains before, bench/beyond_family.py 91)."""
    import dataclasses

    nominal = presets.paper_plant()
    plant = dataclasses.replace(nominal, inertia=12 * nominal.inertia, damping=0.15 * nominal.damping, torque_lag=0.005)
    sim = fc.Simulation(plant, presets.neurofuzzy_controller(3), presets.paper_sensor(3), TS)
    sim.run(np.zeros(10000))
    ident = sim.identification
    assert ident["valid"] and ident["loop_radius"] > 0.97  # beyond the radius: the old rule would have retuned
    assert ident["pi_scale"] == 1.0 and sim._controller_ptr().pi.cfg.kp == 4.0
    # the step the old rule took: it moves the slowest mode outward on this fit
    comm = ffi.addressof(sim._controller_ptr().nfc.comm)
    assert lib.fc_commission_loop_radius(comm, 4.0 / 2**0.5) >= ident["loop_radius"]


def test_noise_at_rest_does_not_grow_the_learned_levels():
    """A reference held at 0 with the shaft at rest: the measurement is sensor noise around 0, within the at-rest
    dead band. The strong rest teaching of the default (100 Kp e after 10 ms stuck) must not learn from it (it
    would grow both directions' levels to the weight bound: torque chatter at standstill)."""
    rt = fc.ControllerRuntime(presets.neurofuzzy_controller(5), TS)
    motor = Motor()
    drive(rt, motor, 30000)  # commissioned on the 0.25 Hz sine
    assert rt.phase == fc.Phase.COMPENSATE
    before = np.array(rt.get_params()["nfn"]["weights"])
    rng = np.random.default_rng(3)
    x = 0.0
    for _ in range(10000):  # 10 s at rest: slowly varying sensor noise (AR(1), 50 ms), within the 5 mrad/s dead band
        x = 0.98 * x + 0.2 * rng.normal(0.0, 0.002)
        rt.step(0.0, float(np.clip(x, -0.0049, 0.0049)))
    after = np.array(rt.get_params()["nfn"]["weights"])
    assert np.max(np.abs(after - before)) < 0.05


def test_the_default_learns_a_viscous_feedforward_and_the_paper_preset_does_not():
    """The default's T2 = NFN + b·w_d: b grows from 0 towards the motor's B while it moves, stays
    within [0, viscous_limit]; reset forgets it; the paper configuration has none (b stays 0)."""
    ctrl = presets.neurofuzzy_controller(5)
    assert ctrl.viscous_rate > 0 and ctrl.viscous_limit > 0
    rt, motor = fc.ControllerRuntime(ctrl, TS), Motor(seed=5)
    drive(rt, motor, 34000)
    assert phase(rt) == lib.FC_PHASE_COMPENSATE
    # b only learns after the 10 s excitation: it has the share of B the NFN's levels did not take
    assert 0.05 * motor.B < rt.viscous < 1.5 * motor.B, rt.viscous
    rt.reset()
    assert rt.viscous == 0.0
    paper = fc.ControllerRuntime(presets.paper_neurofuzzy_controller(5), TS)
    drive(paper, Motor(seed=5), 5000)
    assert paper.viscous == 0.0


@pytest.mark.parametrize("field,value", [("viscous_rate", -1.0), ("viscous_limit", float("nan"))])
def test_viscous_settings_are_checked_by_the_core(field, value):
    with pytest.raises(fc.marshal.FieldError, match=rf"^controller\.{field}: must"):
        fc.ControllerRuntime(presets.neurofuzzy_controller(1, **{field: value}), TS)


def test_a_reference_held_at_rest_gets_no_compensation_and_teaches_nothing():
    """hold_deadband: with the reference at 0 the default's T2 is 0 whatever the (noisy) measurement says,
    so it cannot kick a shaft the PI holds still; nothing is learned; with the reference moving T2 is back."""
    ctrl = presets.neurofuzzy_controller(4)
    assert ctrl.hold_deadband > 0
    rt, motor = fc.ControllerRuntime(ctrl, TS), Motor(seed=4)
    drive(rt, motor, 31000)
    assert phase(rt) == lib.FC_PHASE_COMPENSATE
    before = rt.get_params()
    rng = np.random.default_rng(4)
    t2 = []
    for w in 0.02 * rng.standard_normal(3000):  # noise ten times the sensor's, beyond sign_deadband too
        rt.step(0.0, float(w))
        t2.append(rt.t2)
    assert max(abs(x) for x in t2) == 0.0
    assert rt.get_params()["nfn"] == before["nfn"]
    rt.step(0.5, 0.0)
    assert abs(rt.t2) > 0.05  # a moving reference: compensation again
    # off: the paper-style at-rest direction follows the noise
    free = fc.ControllerRuntime(presets.neurofuzzy_controller(4, hold_deadband=0.0), TS)
    free.set_params(before)
    kicks = []
    for w in 0.02 * rng.standard_normal(300):
        free.step(0.0, float(w))
        kicks.append(abs(free.t2))
    assert max(kicks) > 0.1


@pytest.mark.parametrize("seed", [3, 4])
def test_the_default_brakes_a_shaft_moving_against_the_reference(seed):
    """reference_direction: with T2's direction taken from the shaft (sgn(w)) everywhere, a learned level
    above the friction and the PI's counter-torque drives a shaft that set off the wrong way on, for
    0.1-0.25 s (the paper plant with Coulomb friction, the bench's triangle, seeds 3 and 4: a start from rest
    and the reversal at 10 s); with the reference's direction while moving against it, only the loop's lag
    remains (a few ms)."""
    wrong_way = bench_scripts.load("wrong_way")  # bench/wrong_way.py: the bench's case and the count
    assert presets.neurofuzzy_controller(seed).reference_direction
    assert wrong_way.run("coulomb", "triangle", seed, reference_direction=True)[0] <= 5
    assert wrong_way.run("coulomb", "triangle", seed, reference_direction=False)[0] > 100


def test_the_wrong_way_script_runs(capsys):
    """bench/wrong_way.py (docs/learning.md): one seed, every friction model and reference, both controllers."""
    mod = bench_scripts.load("wrong_way")
    assert mod.main(["--seeds", "3"]) == 0
    rows = [r for r in capsys.readouterr().out.splitlines() if r.startswith("| ") and "---" not in r]
    assert len(rows) == 1 + 4 * 2 * 2
    off = next(r for r in rows if r.startswith("| coulomb | triangle | reference_direction off"))
    assert int(off.split("|")[4]) > 100


def test_the_reversed_wiring_script_names_every_reversed_motor_and_no_right_one(capsys):
    """bench/reversed_wiring.py --quick (docs/commissioning.md): its own numpy motors, J x 1 and 8.6, heavily
    damped, ideal and 2^14 and 2^16 encoders, with and without a lag and a delay. Wired the wrong way round each
    stops on the early sign check with GAIN_SIGN; wired right none is called reversed."""
    mod = bench_scripts.load("reversed_wiring")
    assert mod.main(["--quick"]) == 0
    out = capsys.readouterr().out
    assert "wired the wrong way round (24): 24 FAILED (GAIN_SIGN) at 1.5 s" in out
    assert "wired right (24): 24 LEARN (OK)" in out
    # and the fault is raised, the controller left a PI
    motor = mod.Motor(mod.J0 * 8.6, mod.B0 * 20, 2**14, 0.005, 2, sign=-1)
    rt, measured = fc.ControllerRuntime(presets.neurofuzzy_controller(1), mod.TS), 0.0
    for _ in range(3000):
        measured = motor.step(rt.step(reference=0.0, measured=measured))
    assert rt.phase == fc.Phase.FAILED and fc.Fault.IDENTIFICATION in rt.faults and rt.t2 == 0


def _half_rise_sample(inertia, damping, lag, delay, period, horizon):
    """The first i at which the exact zero-order-hold impulse response dw(k+i)/dT(k) of the linear motor
    (J dw/dt = T_a - B w, lag T_a' = (T - T_a) / lag, the command `delay` periods late) reaches half its peak
    over the horizon: what commissioning's `latency` estimates from its ARX fit, computed here from the plant."""
    from scipy.linalg import expm

    if lag > 0:
        a, b = np.array([[-damping / inertia, 1 / inertia], [0, -1 / lag]]), np.array([[0.0], [1 / lag]])
    else:
        a, b = np.array([[-damping / inertia]]), np.array([[1 / inertia]])
    n = a.shape[0]
    m = expm(np.block([[a, b], [np.zeros((1, n + 1))]]) * period)
    ad, bd = m[:n, :n], m[:n, n:]
    x, h = np.zeros((n, 1)), []
    for k in range(horizon):
        x = ad @ x + bd * (1.0 if k == delay else 0.0)
        h.append(x[0, 0])
    h = np.array(h)
    return int(np.argmax(h >= 0.5 * h.max())) + 1


@pytest.mark.parametrize(
    "period, delay, lag",
    [(0.001, 0, 0.002), (0.001, 2, 0.005), (0.001, 1, 0.0), (0.002, 0, 0.008), (0.004, 2, 0.0)]
    + [(0.01, 0, 0.002), (0.01, 1, 0.002), (0.01, 2, 0.002), (0.02, 1, 0.002)],
)
def test_the_identified_latency_is_the_plants_half_rise_sample(period, delay, lag):
    """identification["latency"] (the pace of tuned_latency) against the exact discretisation of the paper motor's
    linear part, on fricomp's plant with Stribeck friction and 2 mrad/s of noise; at 50 Hz with a period of delay
    after the excitation's restarts."""
    nominal = presets.paper_plant()
    sim = fc.Simulation(
        nominal.replace(torque_lag=lag, delay=delay), presets.neurofuzzy_controller(3), presets.paper_sensor(3), period
    )
    sim.run(np.zeros(int(round(16 / period))))
    ident = sim.identification
    assert sim.phase == fc.Phase.LEARN and ident["valid"]
    want = _half_rise_sample(nominal.inertia, nominal.damping, lag, delay, period, ident["horizon"])
    assert ident["latency"] == pytest.approx(want * period)
