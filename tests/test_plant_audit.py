"""Findings of the audit on plants that are not fricomp's own (plain-Python plants, the protocol's any-plant path)."""

import math

import numpy as np
import pytest

import fricomp as fc
from fricomp import presets, protocol


class ScaledMotor:
    """J dw/dt = T - B w - F_c sgn(w) on s x the paper motor's J, B and Coulomb level (explicit Euler, 10 sub-steps).

    A drive with s x the torques of the paper's: it moves as the paper motor under s x the paper's PI.
    """

    def __init__(self, scale=1.0, period=0.001):
        self.J, self.B, self.Fc = 0.0143 * scale, 0.9385 * scale, 0.3 * scale
        self.period, self.steps = period, 0
        self.reset()

    def reset(self):
        self.velocity = 0.0

    def step(self, torque):
        self.steps += 1
        h = self.period / 10
        for _ in range(10):
            w = self.velocity
            if w == 0.0 and abs(torque) <= self.Fc:
                continue
            d = math.copysign(1.0, w) if w != 0.0 else math.copysign(1.0, torque)
            new = w + h * (torque - self.B * w - d * self.Fc) / self.J
            self.velocity = 0.0 if w != 0.0 and (new > 0) != (w > 0) else new
        return self.velocity


def _drive_pi(scale):
    return fc.PI(kp=4.0 * scale, ki=2.0 * scale, output_limit=10.0 * scale, anti_windup=True)


def test_compare_with_pi_compares_against_the_controllers_own_pi():
    """On a 100 N·m drive (the paper motor x 10, the PI x 10) the baseline is that drive's PI, not the paper's
    Kp = 4, |T| <= 10: against itself a PI cuts nothing. Before, the baseline was presets.paper_pi() whatever
    the controller: a 10 x too weak PI, whose RMS error (0.68 rad/s against 0.18 on the sine) made the
    default's cut look like 94 % instead of 78 %."""
    rows = protocol.compare_with_pi(lambda s: fc.PIController(pi=_drive_pi(10.0)), seeds=[1], plant=ScaledMotor(10))
    row = rows[0]
    for kind in ("sine", "step"):
        for key in ("rms_error", "max_error"):
            assert row[f"pi_{kind}"][key] == row[f"nf_{kind}"][key], (kind, key)
    assert row["rms_cut"] == 0.0 and row["stuck_cut"] == 0.0
    # the paper's controllers carry the paper's PI: their comparisons are unchanged
    assert presets.paper_neurofuzzy_controller(1).pi == presets.paper_pi() == presets.neurofuzzy_controller(1).pi


def test_compare_with_pi_refuses_a_user_plant_without_reset():
    """Each run must start at rest; a bare callable used to go on from the last run's state (the neuro-fuzzy
    step run started at -1 rad/s: maximum error 2.0 on a 1 rad/s step) and the row still said passed."""
    motor = ScaledMotor()
    with pytest.raises(TypeError, match=r"plant: .*reset\(\)"):
        protocol.compare_with_pi(lambda s: fc.PIController(), seeds=[1], plant=motor.step)
    assert motor.steps == 0  # refused before anything ran


def test_compare_with_pi_takes_the_period():
    """Every run at the given period: the 8 s sine and the 10 s step, for PI and the controller."""
    motor = ScaledMotor(period=0.004)
    rows = protocol.compare_with_pi(lambda s: fc.PIController(), seeds=[1], plant=motor, period=0.004)
    assert motor.steps == 2 * (2000 + 2500)
    assert rows[0]["pi_sine"]["stuck_time_per_crossing"] > 0.05  # 250 Hz: the PI sticks as at 1 kHz


class NeverStill:
    """A shaft that never comes near rest (a PI loop oscillating at the torque limit): nothing ever sticks."""

    def reset(self):
        self.velocity, self.k = 5.0, 0

    def step(self, torque):
        self.k += 1
        self.velocity = 5.0 if self.k % 2 == 0 else -5.0
        return self.velocity


def test_compare_with_pi_when_the_pi_never_sticks():
    """A PI with no stuck time has no dead zone to cut: the cut is NaN (not passed), not a ZeroDivisionError
    (measured on a light motor, J x 0.1 without lag, whose PI oscillates between the torque limits)."""
    plant = NeverStill()
    plant.reset()
    rows = protocol.compare_with_pi(lambda s: fc.PIController(), seeds=[1], plant=plant)
    assert rows[0]["pi_sine"]["stuck_time_per_crossing"] == 0.0
    assert np.isnan(rows[0]["stuck_cut"]) and rows[0]["passed"] is False
    assert protocol._cut(0.1, 0.0) == -np.inf and protocol._cut(0.05, 0.1) == pytest.approx(0.5)


class CoggingMotor:
    """The paper motor with Stribeck friction and stiction, a 1 ms current-loop lag and a cogging torque
    A sin(n x) (position-dependent); or, with ``load``, a 10 Hz flexible coupling to a load of 3 x its inertia.

    Explicit Euler, 0.1 ms sub-steps; step(command) applies the command for 1 ms and returns the true velocity.
    """

    def __init__(self, cogging=0.6, n=8, flexible=False):
        self.A, self.n, self.flexible = cogging, n, flexible
        self.J = 0.0143 * (0.5 if flexible else 1.0)
        self.JL = 3 * self.J
        self.k = self.JL * (2 * math.pi * 10) ** 2
        self.reset()

    def reset(self):
        self.velocity = self.position = self.torque = self.wl = self.xl = 0.0

    def step(self, command):
        h = 1e-4
        for _ in range(10):
            self.torque += h / 0.001 * (command - self.torque)
            w = self.velocity
            ext = self.A * math.sin(self.n * self.position)
            if self.flexible:
                spring = self.k * (self.position - self.xl) + 0.05 * (w - self.wl)
                ext += spring
                self.wl += h * spring / self.JL
                self.xl += h * self.wl
            net = self.torque - ext
            if w == 0.0 and abs(net) <= 0.5:
                continue
            d = math.copysign(1.0, w) if w != 0.0 else math.copysign(1.0, net)
            friction = d * (0.3 + 0.2 * math.exp(-((w / 0.05) ** 2)))
            new = w + h * (net - 0.9385 * w - friction) / self.J
            self.velocity = 0.0 if w != 0.0 and (new > 0) != (w > 0) else new
            self.position += h * self.velocity
        return self.velocity


def _stepped(controller, motor, reference):
    rt, velocity, m = fc.ControllerRuntime(controller, 0.001), np.empty_like(reference), 0.0
    for k, r in enumerate(reference):
        u = rt.step(float(r), m)
        velocity[k] = motor.velocity
        m = motor.step(u)
    return velocity, rt


@pytest.mark.parametrize("flexible", [False, True], ids=["cogging", "flexible-load"])
def test_commissioning_does_not_retune_a_mode_the_pi_gain_does_not_move(flexible):
    """The final retune lowered Kp and Ki by 1/sqrt(2) steps while the fit's slowest mode lay beyond
    retune_radius (0.97) and each step moved it inward by anything at all. With a cogging torque (0.6 N·m,
    8 per turn) or a 10 Hz flexible load that mode is the disturbance's or the resonance's, not the PI
    loop's: 1/4 of Kp moved it 0.9908 -> 0.9888 (cogging), 0.9726 -> 0.9712 (flexible), and the retune went
    to the last step. Scored RMS then 0.253 rad/s (1.2 x PI's 0.212) and 0.123 (0.040 without the retune);
    now a step must move the mode by a tenth of 1 - retune_radius: no retune, 0.102 and 0.040."""
    t = np.arange(0.0, 38.0, 0.001)
    reference = np.sin(2 * np.pi * 0.25 * t)
    last = t >= 30.0
    velocity, rt = _stepped(presets.neurofuzzy_controller(1), CoggingMotor(flexible=flexible), reference)
    assert rt.phase == fc.Phase.COMPENSATE
    ident = rt.identification
    assert ident["loop_radius"] > 0.97 and ident["pi_scale"] == 1.0
    pi_velocity, _ = _stepped(fc.PIController(pi=presets.paper_pi()), CoggingMotor(flexible=flexible), reference)
    rms = float(np.sqrt(np.mean((reference[last] - velocity[last]) ** 2)))
    pi_rms = float(np.sqrt(np.mean((reference[last] - pi_velocity[last]) ** 2)))
    assert rms < 0.6 * pi_rms


class EncoderMotor:
    """The paper motor (Stribeck friction with stiction, 1 ms lag), measured by an encoder of ``counts`` per
    turn differenced over the period (0: the exact velocity); breakaway level ``fs``, Coulomb ``fc``."""

    def __init__(self, counts=0, period=0.001, fc=0.3, fs=0.5):
        self.counts, self.period, self.fc, self.fs = counts, period, fc, fs
        self.reset()

    def reset(self):
        self.velocity = self.position = self.torque = 0.0
        self.count = 0

    def step(self, command):
        n = max(1, round(self.period / 1e-4))
        h = self.period / n
        for _ in range(n):
            self.torque += h / 0.001 * (command - self.torque)
            w = self.velocity
            if w == 0.0 and abs(self.torque) <= self.fs:
                continue
            d = math.copysign(1.0, w) if w != 0.0 else math.copysign(1.0, self.torque)
            friction = d * (self.fc + (self.fs - self.fc) * math.exp(-((w / 0.05) ** 2)))
            new = w + h * (self.torque - 0.9385 * w - friction) / 0.0143
            self.velocity = 0.0 if w != 0.0 and (new > 0) != (w > 0) else new
            self.position += h * self.velocity
        if not self.counts:
            return self.velocity
        c = math.floor(self.position * self.counts / (2 * math.pi))
        measured = (c - self.count) * 2 * math.pi / self.counts / self.period
        self.count = c
        return measured


def _excite(motor, period=0.001, seconds=10.05):
    """The default stepped through its excitation (it ignores the reference) on ``motor``: the runtime and the
    fraction of samples in which the true shaft moved faster than 0.05 rad/s."""
    rt, moving, m, n = fc.ControllerRuntime(presets.neurofuzzy_controller(1), period), 0, 0.0, round(seconds / period)
    for _ in range(n):
        m = motor.step(rt.step(0.0, m))
        moving += abs(motor.velocity) > 0.05
    return rt, moving / n


@pytest.mark.parametrize(
    ("counts", "period", "phase"),
    [(2**12, 0.001, fc.Phase.FAILED), (2**12, 0.01, fc.Phase.LEARN)],
    ids=["1kHz", "100Hz"],
)
def test_an_encoder_too_coarse_for_the_rate_reads_as_not_moving(counts, period, phase):
    """docs/commissioning.md, limits: NOT_MOVING is about the measured speed. 2^12 counts at 1 kHz are
    1.5 rad/s a count per sample: the shaft moves in most of the excitation, the reading is mostly 0."""
    rt, moving = _excite(EncoderMotor(counts, period), period)
    assert rt.phase == phase
    if phase == fc.Phase.FAILED:
        assert rt.commission_reason == fc.CommissionReason.NOT_MOVING and moving > 0.8


def test_a_breakaway_the_excitations_pi_does_not_reach_is_not_moving():
    """docs/commissioning.md, limits: breakaway 8 N·m under a 10 N·m limit; the excitation's PI (Kp 4,
    ±1.5 rad/s levels, ±1 N·m dither) never breaks the shaft away."""
    rt, moving = _excite(EncoderMotor(fc=6.0, fs=8.0))
    assert rt.phase == fc.Phase.FAILED and rt.commission_reason == fc.CommissionReason.NOT_MOVING
    assert moving < 0.3


class LightMotor:
    """The paper motor with a tenth of its inertia, Stribeck friction, no lag, exact velocity plus 2 mrad/s of noise.

    Explicit Euler, 10 sub-steps per 1 ms; the shaft stops for a sub-step at each zero crossing. The paper's PI
    (Kp = 4) is unstable on it at 1 kHz (Kp Ts / J = 2.8 > 2): it bangs between the torque limits at up to 4 rad/s.
    """

    def __init__(self):
        self.J, self.B, self.Fc, self.Fs, self.ws = 0.00143, 0.9385, 0.3, 0.5, 0.05
        self.rng = np.random.default_rng(1)
        self.velocity = 0.0

    def step(self, torque):
        h = 1e-4
        for _ in range(10):
            w = self.velocity
            if w == 0.0 and abs(torque) <= self.Fs:
                continue
            d = np.sign(w) if w != 0.0 else np.sign(torque)
            friction = d * (self.Fc + (self.Fs - self.Fc) * np.exp(-((w / self.ws) ** 2)))
            new = w + h * (torque - self.B * w - friction) / self.J
            self.velocity = 0.0 if w != 0.0 and np.sign(new) != np.sign(w) else new
        return self.velocity + 0.002 * self.rng.standard_normal()


def test_a_pi_banging_between_the_torque_limits_is_retried_with_gentler_gains():
    """The audit's J x 0.1 motor: under the excitation the configured PI banged between the torque limits (within
    the run-away speed, so no run-away tripped) and the fit read the loop as stable (modulus 0.96: the torque follows
    sgn(w), the Coulomb term's regressor). Commissioning said OK with the configured gains, and the torque sat at
    a limit 24 s of the 30 of commissioning. Now two retune windows of it start the excitation again a step lower."""
    motor, rt = LightMotor(), fc.ControllerRuntime(presets.neurofuzzy_controller(1), 0.001)
    measured, saturated, k = 0.0, 0, 0
    while rt.phase == fc.Phase.EXCITE and k < 13000:
        torque = rt.step(0.0, measured)
        saturated += abs(torque) >= 10.0 - 1e-9
        measured = motor.step(torque)
        k += 1
    ident = rt.identification
    assert rt.phase == fc.Phase.LEARN and rt.commission_reason == fc.CommissionReason.OK
    assert ident["retries"] >= 1 and ident["pi_scale"] < 1
    assert saturated * 0.001 < 0.6 * ident["retries"]  # each attempt given up after two 0.25 s windows
    assert k * 0.001 <= 10.0 + 0.6 * ident["retries"]
