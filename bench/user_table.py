"""Issue 7's opening table, redone as a new user would: a plant of their own, the controllers through ControllerRuntime.

The plant is simulated here in plain Python/numpy, independently of fricomp (no
fricomp import in the simulator part): J dw/dt = T - B w - T_f(w) - T_load with
Stribeck friction and stiction (asymmetric levels allowed), a first-order torque
lag, a transport delay, an encoder (quantised angle differenced over the period)
or an exact velocity, Gaussian measurement noise and a load step. fricomp is used
only as the controller, one sample at a time through ``fricomp.ControllerRuntime``:

* PI (the paper's Kp = 4, Ki = 2), Coulomb FF, LuGre observer, Friedland-Park with
  their nominal (paper-plant) parameters, as ``fricomp.bench.make_controller``
  builds them: scored from rest on the evaluation reference;
* ``presets.neurofuzzy_controller(seed)`` stepped with nothing else done: the
  user's reference runs from power-on (the controller ignores it while it excites
  the plant by itself), until the runtime reports COMPENSATE (or FAILED); then
  ``restart()``, the plant back at rest, and the same scored run as the others
  (learning still on, as in the project's protocol).

The scored run's metrics are fricomp.metrics' (stuck time per zero crossing with
the 0.01 rad/s threshold, RMS and maximum error), on the true velocity. The load
is applied in the scored run only, as fricomp.protocol does.

    .venv/bin/python bench/user_table.py                  # the issue's 7 cases x 5 seeds, Pool(2): ~2 min
    .venv/bin/python bench/user_table.py --cases all --crosscheck --doc docs/benchmark.md   # + 7 more, ~5 min
    .venv/bin/python bench/user_table.py --cases paper lag --seeds 1 2 --set delay=2 --show

Prints a markdown table per group of cases (median and range over the seeds, the
cut against PI, the RMS and maximum-error ratios to PI, the commissioning phase
reached and when), the issue's targets counted over the runs with every miss
listed, every controller's median stuck time, with ``--crosscheck`` the same jobs
through fricomp.protocol on fricomp's own plant, with ``--show`` every run, and with
``--doc`` writes the report into docs/benchmark.md's generated block ("Issue 7's
table, redone on an independent simulator"). It runs itself under ``nice``.
tests/test_user_table.py checks this simulator against a closed form and fricomp's
own plant, and one short case end to end.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass, field, replace

import numpy as np

PERIOD = 0.001  # s: the 1 kHz control period of the project's preset
TWO_PI = 2.0 * math.pi
MAX_EVENTS = 64  # stick/slip switches within one sub-step before the shaft is taken as at rest

# ---------------------------------------------------------------------------------------------
# The plant: written from the motor equation, nothing from fricomp.
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Side:
    """Stribeck friction of one direction: g(|w|) = F_c + (F_s - F_c) exp(-(|w|/w_s)^2) [N·m]."""

    coulomb: float = 0.3
    breakaway: float = 0.5
    stribeck_velocity: float = 0.05

    def level(self, speed: float) -> float:
        x = speed / self.stribeck_velocity
        return self.coulomb + (self.breakaway - self.coulomb) * math.exp(-x * x)


@dataclass(frozen=True)
class MotorSpec:
    """The user's drive; defaults: the paper's motor (eq. 13) and Stribeck friction, an exact velocity + noise."""

    inertia: float = 0.0143  # J [kg·m²]
    damping: float = 0.9385  # B [N·m·s/rad]
    forward: Side = field(default_factory=Side)  # friction for w > 0
    backward: Side = field(default_factory=Side)  # friction for w < 0
    torque_limit: float = 10.0  # the drive saturates the command [N·m]
    torque_lag: float = 0.0  # tau [s] of the current loop: tau dT/dt = T_c - T (0: none)
    delay: int = 0  # transport delay [control periods]
    counts_per_rev: float | None = None  # encoder counts/rev; None: the exact velocity is measured
    noise_std: float = 0.002  # Gaussian measurement noise [rad/s]
    substeps: int = 10  # integration sub-steps per control period


def check_spec(spec: MotorSpec) -> None:
    """Raise ValueError naming the first field of ``spec`` this simulator cannot run."""
    rules = [
        ("inertia", spec.inertia > 0, "must be > 0"),
        ("damping", spec.damping >= 0, "must be >= 0"),
        ("torque_limit", spec.torque_limit > 0, "must be > 0"),
        ("torque_lag", spec.torque_lag >= 0, "must be >= 0"),
        ("delay", isinstance(spec.delay, int) and spec.delay >= 0, "must be an integer >= 0"),
        ("counts_per_rev", spec.counts_per_rev is None or spec.counts_per_rev >= 1, "must be >= 1 (or none)"),
        ("noise_std", spec.noise_std >= 0, "must be >= 0"),
        ("substeps", isinstance(spec.substeps, int) and spec.substeps >= 1, "must be an integer >= 1"),
    ]
    for side in ("forward", "backward"):
        f = getattr(spec, side)
        rules += [
            (f"{side}.coulomb", f.coulomb >= 0, "must be >= 0"),
            (f"{side}.breakaway", f.breakaway >= f.coulomb, f"must be >= the Coulomb level ({f.coulomb:g})"),
            (f"{side}.stribeck_velocity", f.stribeck_velocity > 0, "must be > 0"),
        ]
    for name, ok, rule in rules:
        value = spec
        for part in name.split("."):
            value = getattr(value, part)
        if not ok or (isinstance(value, float) and math.isnan(value)):
            raise ValueError(f"motor.{name} = {value!r}: {rule}")


class Motor:
    """One drive, stepped one control period at a time: ``step(torque, load) -> measured velocity``.

    Integration: classical RK4 on (theta, w) over ``substeps`` sub-steps, the shaft
    torque of the lag taken in closed form at every stage (the command is held over
    the period, so T(t) = T_c + (T(0) - T_c) e^{-t/tau}). Stiction is event-based:
    a sub-step that would carry w through zero is cut at the crossing (bisection on
    the RK4 flow); at w = 0 the shaft sticks while -F_s^- <= T - T_load <= F_s^+ and
    otherwise breaks away in the direction of T - T_load, on that side's Stribeck
    branch. A stuck shaft breaks away at the instant T(t) - T_load leaves the static
    band (located in closed form: T(t) is monotone over a period).
    """

    def __init__(self, spec: MotorSpec, period: float = PERIOD, seed: int = 1):
        check_spec(spec)
        self.spec, self.period = spec, period
        self.rng = np.random.default_rng(seed)
        self.reset()

    def reset(self) -> float:
        """At rest, shaft unloaded, no command in flight; returns the first measurement."""
        self.velocity = 0.0  # w [rad/s], the true state (scored)
        self.position = 0.0  # theta [rad]
        self.shaft_torque = 0.0  # T after the lag [N·m]
        self.stuck = True
        self.in_flight = [0.0] * self.spec.delay
        self.count = 0
        self._noise, self._next = self.rng.standard_normal(4096), 0
        return self._measure(0)

    # --- measurement ---------------------------------------------------------------------
    def _gauss(self) -> float:
        if self._next == self._noise.size:
            self._noise, self._next = self.rng.standard_normal(4096), 0
        self._next += 1
        return float(self._noise[self._next - 1])

    def _measure(self, last_count: int) -> float:
        s = self.spec
        if s.counts_per_rev is None:
            w = self.velocity
        else:  # backward difference of the quantised angle
            w = (self.count - last_count) * TWO_PI / (s.counts_per_rev * self.period)
        return w + s.noise_std * self._gauss() if s.noise_std > 0 else w

    # --- dynamics --------------------------------------------------------------------------
    def _torque_at(self, t: float) -> float:
        """Shaft torque t seconds into the period."""
        if self._tau == 0.0:
            return self._applied
        return self._applied + (self._t0 - self._applied) * math.exp(-t / self._tau)

    def _accel(self, t: float, w: float, direction: int, load: float) -> float:
        side = self.spec.forward if direction > 0 else self.spec.backward
        friction = direction * side.level(abs(w))
        return (self._torque_at(t) - load - self.spec.damping * w - friction) / self.spec.inertia

    def _rk4(self, t: float, h: float, th: float, w: float, d: int, load: float) -> tuple[float, float]:
        a = self._accel
        k1 = a(t, w, d, load)
        w2 = w + 0.5 * h * k1
        k2 = a(t + 0.5 * h, w2, d, load)
        w3 = w + 0.5 * h * k2
        k3 = a(t + 0.5 * h, w3, d, load)
        w4 = w + h * k3
        k4 = a(t + h, w4, d, load)
        return th + h / 6.0 * (w + 2.0 * w2 + 2.0 * w3 + w4), w + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def _breakaway_time(self, t0: float, t1: float, load: float) -> float | None:
        """First instant in [t0, t1] at which T(t) - load leaves the static band, None if it stays inside."""
        s = self.spec
        lo, hi = -s.backward.breakaway, s.forward.breakaway
        u0, u1 = self._torque_at(t0) - load, self._torque_at(t1) - load
        if u0 > hi or u0 < lo:
            return t0
        if lo <= u1 <= hi:
            return None  # T(t) monotone over the period: inside at both ends, inside throughout
        edge = (hi if u1 > hi else lo) + load  # the shaft torque at the edge of the band
        ratio = (edge - self._applied) / (self._t0 - self._applied)  # in (0, 1]: edge lies between T(0) and T_c
        return min(t1, max(t0, -self._tau * math.log(max(ratio, 1e-300))))

    def _advance(self, t0: float, t1: float, load: float) -> None:
        """Integrate from t0 to t1 (one sub-step), with every stick/slip event inside it."""
        s = self.spec
        t = t0
        for _ in range(MAX_EVENTS):
            if t1 - t <= 1e-15:
                return
            if self.stuck:
                tb = self._breakaway_time(t, t1, load)
                if tb is None:
                    return
                self.stuck = False
                self.velocity = 0.0
                self._dir = 1 if self._torque_at(tb) - load > 0 else -1
                t = tb
                continue
            d = self._dir
            th, w = self._rk4(t, t1 - t, self.position, self.velocity, d, load)
            if w * d > 0:
                self.position, self.velocity = th, w
                return
            # w reaches 0 inside [t, t1]: bisect the RK4 flow for the crossing
            lo, hi = 0.0, t1 - t
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                if self._rk4(t, mid, self.position, self.velocity, d, load)[1] * d > 0:
                    lo = mid
                else:
                    hi = mid
                if hi - lo < 1e-12:
                    break
            self.position = self._rk4(t, hi, self.position, self.velocity, d, load)[0]
            self.velocity = 0.0
            t += hi
            u = self._torque_at(t) - load
            if -s.backward.breakaway <= u <= s.forward.breakaway:
                self.stuck = True
            else:
                self._dir = 1 if u > 0 else -1
        self.stuck, self.velocity = True, 0.0  # MAX_EVENTS stick/slip switches in one sub-step: it is at rest

    def step(self, command: float, load: float = 0.0) -> float:
        """Apply the torque command for one period under a load torque [N·m]; return the next measurement."""
        s = self.spec
        if not math.isfinite(command):
            raise ValueError(f"torque command: not finite ({command})")
        command = min(s.torque_limit, max(-s.torque_limit, command))
        if s.delay:
            self.in_flight.append(command)
            command = self.in_flight.pop(0)
        self._applied, self._tau, self._t0 = command, s.torque_lag, self.shaft_torque
        if not self.stuck:
            self._dir = 1 if self.velocity > 0 else -1
        h = self.period / s.substeps
        for i in range(s.substeps):
            self._advance(i * h, (i + 1) * h, load)
        self.shaft_torque = self._torque_at(self.period)
        last = self.count
        if s.counts_per_rev is not None:
            self.count = math.floor(self.position * s.counts_per_rev / TWO_PI)
        return self._measure(last)


# ---------------------------------------------------------------------------------------------
# The user's references and cases (plain numpy).
# ---------------------------------------------------------------------------------------------


def sine(duration: float, amplitude: float = 1.0, frequency: float = 0.25) -> np.ndarray:
    t = np.arange(int(round(duration / PERIOD))) * PERIOD
    return amplitude * np.sin(TWO_PI * frequency * t)


def triangle(duration: float, amplitude: float = 1.0, frequency: float = 0.05) -> np.ndarray:
    """Through zero at t = 0, rising."""
    t = np.arange(int(round(duration / PERIOD))) * PERIOD
    return amplitude * (1.0 - 4.0 * np.abs((t * frequency + 0.25) % 1.0 - 0.5))


PAPER = MotorSpec()
FC = PAPER.forward.coulomb
LOAD = 0.5 * FC  # a load step of half the Coulomb level (the issue's family goes up to that)
LOAD_TIME = 1.0  # s into the scored run: before its first zero crossing (2 s on the Fig. 8 sine)


def _reference(kind: str, frequency: float) -> np.ndarray:
    if kind == "triangle":
        return triangle(20.0)
    if kind == "hold":  # a reference held at 0 for 8 s: no crossing, the error is the shaft's every motion
        return np.zeros(int(round(8.0 / PERIOD)))
    return sine(math.ceil(8.0 * frequency - 1e-9) / frequency, frequency=frequency)


@dataclass(frozen=True)
class Case:
    label: str
    motor: MotorSpec
    reference: str = "sine"  # sine (1 rad/s; 0.25 Hz: the Fig. 8 sine, 8 s), triangle (1 rad/s, 0.05 Hz, 20 s), hold
    frequency: float = 0.25  # of the sine [Hz]; it runs a whole number of periods, at least 8 s
    load: float = 0.0  # [N·m] from LOAD_TIME on
    score: str = "mean"  # mean: stuck time per crossing; first: the first crossing's
    learned_on: tuple[str, float] | None = None  # (reference, frequency) run while commissioning; None: the scored one

    def evaluation(self) -> np.ndarray:
        return _reference(self.reference, self.frequency)

    def learning(self) -> np.ndarray:
        """The user's reference while the controller commissions itself (repeated as long as that takes)."""
        return self.evaluation() if self.learned_on is None else _reference(*self.learned_on)

    def load_signal(self, n: int) -> np.ndarray:
        return np.where(np.arange(n) * PERIOD >= LOAD_TIME, self.load, 0.0)


def _scaled(spec: MotorSpec, factor: float, velocity_factor: float = 1.0, backward: float = 1.0) -> MotorSpec:
    """Friction levels x factor (the backward side x backward more), Stribeck velocity x velocity_factor."""
    f = spec.forward
    fwd = Side(f.coulomb * factor, f.breakaway * factor, f.stribeck_velocity * velocity_factor)
    bwd = Side(fwd.coulomb * backward, fwd.breakaway * backward, fwd.stribeck_velocity)
    return replace(spec, forward=fwd, backward=bwd)


CASES = {  # issue 7's table, in its order
    "paper": Case("paper plant, Stribeck", PAPER),
    "asymmetric": Case("asymmetric friction, backward × 1.3 (0.39/0.65 N·m)", _scaled(PAPER, 1.0, backward=1.3)),
    "load_coarse": Case(
        "load step 0.15 N·m + coarse encoder (2^14 counts/rev)", replace(PAPER, counts_per_rev=2.0**14), load=LOAD
    ),
    "heavy": Case("J × 2.5, B × 0.5", replace(PAPER, inertia=2.5 * PAPER.inertia, damping=0.5 * PAPER.damping)),
    "lag": Case("first-order actuator lag, τ = 3 ms", replace(PAPER, torque_lag=0.003)),
    "triangle": Case("slow triangle, 0.05 Hz", PAPER, reference="triangle"),
    "fine_load": Case(
        "2^20 counts/rev encoder + load step 0.15 N·m: first crossing",
        replace(PAPER, counts_per_rev=2.0**20),
        load=LOAD,
        score="first",
    ),
}
ISSUE_CASES = tuple(CASES)
CASES.update(  # beyond the issue's table: the corners of its Monte Carlo family (--cases all)
    {
        "lag_delay": Case("lag 5 ms + delay 2 periods", replace(PAPER, torque_lag=0.005, delay=2)),
        "heavy_corner": Case(
            "J × 3, B × 0.3, lag 5 ms, delay 2, 2^14 encoder + 3 mrad/s, load −0.15 N·m, backward × 1.3",
            replace(
                _scaled(PAPER, 1.0, backward=1.3),
                inertia=3 * PAPER.inertia,
                damping=0.3 * PAPER.damping,
                torque_lag=0.005,
                delay=2,
                counts_per_rev=2.0**14,
                noise_std=0.003,
            ),
            load=-LOAD,
        ),
        "light_strong": Case(
            "J × 0.5, B × 2, friction × 1.5, w_s × 2",
            replace(_scaled(PAPER, 1.5, 2.0), inertia=0.5 * PAPER.inertia, damping=2 * PAPER.damping),
        ),
        "weak_backward": Case("friction × 0.5, w_s × 0.5, backward × 0.7", _scaled(PAPER, 0.5, 0.5, backward=0.7)),
        "slow_sine": Case("sine 0.05 Hz, 2^17 encoder", replace(PAPER, counts_per_rev=2.0**17), frequency=0.05),
        "fast_sine": Case("sine 0.5 Hz, lag 2 ms, delay 1", replace(PAPER, torque_lag=0.002, delay=1), frequency=0.5),
        "triangle_heavy": Case(
            "triangle 0.05 Hz, J × 2.5, 2^16 encoder",
            replace(PAPER, inertia=2.5 * PAPER.inertia, counts_per_rev=2.0**16),
            reference="triangle",
        ),
        "sine_to_triangle": Case(
            "learned on the Fig. 8 sine, scored on the 0.05 Hz triangle",
            PAPER,
            reference="triangle",
            learned_on=("sine", 0.25),
        ),
        "triangle_to_sine": Case(
            "learned on the 0.05 Hz triangle, scored on the Fig. 8 sine", PAPER, learned_on=("triangle", 0.05)
        ),
        "hold": Case(
            "learned on the Fig. 8 sine, then the reference held at 0 for 8 s", PAPER, "hold", learned_on=("sine", 0.25)
        ),
    }
)
CONTROLLERS = ("pi", "coulomb_ff", "lugre_observer", "friedland_park", "neurofuzzy")
BASELINES = ("coulomb_ff", "lugre_observer", "friedland_park")
LABELS = {"coulomb_ff": "Coulomb FF", "lugre_observer": "LuGre observer", "friedland_park": "Friedland–Park"}
COMMISSION_LIMIT = 120.0  # s of plant time: a controller still commissioning after this is reported as such


# ---------------------------------------------------------------------------------------------
# The controller, as a user steps it: fricomp.ControllerRuntime only.
# ---------------------------------------------------------------------------------------------


def closed_loop(rt, motor: Motor, reference: np.ndarray, load: np.ndarray | None = None) -> np.ndarray:
    """Run from rest; returns the true velocity w(k) at each sample (before the command of sample k acts)."""
    measured = motor.reset()
    velocity = np.empty(reference.size)
    step, plant = rt.step, motor.step
    for k in range(reference.size):
        torque = step(float(reference[k]), measured)
        velocity[k] = motor.velocity
        measured = plant(torque, 0.0 if load is None else float(load[k]))
    return velocity


def commission(rt, motor: Motor, reference: np.ndarray, limit: float = COMMISSION_LIMIT) -> dict:
    """Step an untrained neuro-fuzzy runtime on the user's reference (repeated) until it says it compensates.

    ``reference`` is sampled at the motor's period; ``limit`` [s of plant time] bounds the run.
    """
    from fricomp import Phase

    measured = motor.reset()
    period = motor.period
    n_max = int(round(limit / period))
    learn_start = None
    k = 0
    while k < n_max:
        phase = rt.phase
        if phase in (Phase.COMPENSATE, Phase.FAILED):
            break
        if phase == Phase.LEARN and learn_start is None:
            learn_start = k * period
        measured = motor.step(rt.step(float(reference[k % reference.size]), measured))
        k += 1
    return {
        "phase": rt.phase.name,
        "time": k * period,
        "learn_start": learn_start,
        "identified_gain": rt.identified_gain,
        "faults": int(rt.faults),
        "reason": rt.commission_reason.name,
    }


def make_controller(name: str, seed: int):
    from fricomp import presets
    from fricomp.bench import make_controller as bench_controller

    return presets.neurofuzzy_controller(seed) if name == "neurofuzzy" else bench_controller(name, seed)


def run_one(job: tuple) -> dict:
    """One controller on one case and seed (the seed seeds the measurement noise and the neuro-fuzzy controller).

    ``job`` is ``(case name, controller, seed)``, optionally with the :class:`Case` itself
    last (a case changed by ``--set``); otherwise the case is ``CASES[name]``.
    """
    import fricomp as fc
    from fricomp import metrics

    case_name, controller, seed = job[:3]
    case = job[3] if len(job) > 3 else CASES[case_name]
    start = time.perf_counter()
    motor = Motor(case.motor, PERIOD, seed=1000 + seed)
    rt = fc.ControllerRuntime(make_controller(controller, seed), PERIOD)
    reference = case.evaluation()
    out: dict = {"case": case_name, "controller": controller, "seed": seed}
    if controller == "neurofuzzy":
        out["commissioning"] = commission(rt, motor, case.learning())
        rt.restart()  # a new run: what was identified and learned is kept
    velocity = closed_loop(rt, motor, reference, case.load_signal(reference.size))
    t = np.arange(reference.size) * PERIOD
    stuck = metrics.stuck_times(t, reference, velocity)
    m = metrics.tracking(reference, velocity, PERIOD)
    out.update(
        stuck=(float(np.mean(stuck)) if stuck else 0.0) if case.score == "mean" else (stuck[0] if stuck else 0.0),
        stuck_mean=float(np.mean(stuck)) if stuck else 0.0,
        stuck_times=stuck,
        rms=m["rms_error"],
        max=m["max_error"],
        faults=int(rt.faults),
        finite=bool(np.all(np.isfinite(velocity))),
        seconds=time.perf_counter() - start,
    )
    return out


# ---------------------------------------------------------------------------------------------
# The same cases through the project's protocol on fricomp's own plant (--crosscheck): the
# comparison the issue states ("the same numbers within a few %"), and what the test checks
# the simulator above against. Nothing above uses this.
# ---------------------------------------------------------------------------------------------


def fricomp_plant(spec: MotorSpec):
    """fricomp's :class:`~fricomp.Plant` for ``spec`` (asymmetric Stribeck, exponent 2)."""
    import fricomp as fc
    from fricomp import friction as fr

    def side(s: Side):
        return fr.Stribeck(s.coulomb, s.breakaway, s.stribeck_velocity, 2.0)

    return fc.Plant(
        inertia=spec.inertia,
        damping=spec.damping,
        torque_limit=spec.torque_limit,
        substeps=spec.substeps,
        friction=fr.Asymmetric(positive=side(spec.forward), negative=side(spec.backward)),
        torque_lag=spec.torque_lag,
        delay=spec.delay,
    )


def fricomp_sensor(spec: MotorSpec, seed: int):
    import fricomp as fc

    if spec.counts_per_rev is None:
        return fc.Sensor(noise_std=spec.noise_std, seed=seed)
    return fc.Sensor(kind="encoder", counts_per_rev=spec.counts_per_rev, noise_std=spec.noise_std, seed=seed)


def run_protocol(job: tuple) -> dict:
    """One job of :func:`run_one` through ``fricomp.protocol.run_case`` on fricomp's own plant and sensor."""
    from fricomp import protocol

    case_name, controller, seed = job[:3]
    case = job[3] if len(job) > 3 else CASES[case_name]
    reference = case.evaluation()
    res = protocol.run_case(
        make_controller(controller, seed),
        fricomp_plant(case.motor),
        fricomp_sensor(case.motor, 1000 + seed),
        "sine",
        evaluation=reference,
        learning=case.learning(),
        load=case.load_signal(reference.size),
        keep_signals=False,
    )
    stuck = res.metrics["stuck_times"]
    mean = float(np.mean(stuck)) if stuck else 0.0
    return {
        "case": case_name,
        "controller": controller,
        "seed": seed,
        "stuck": mean if case.score == "mean" else (stuck[0] if stuck else 0.0),
        "rms": res.metrics["rms_error"],
        "max": res.metrics["max_error"],
    }


# ---------------------------------------------------------------------------------------------
# The table.
# ---------------------------------------------------------------------------------------------


def _ms(x: float) -> str:
    return f"{1000 * x:.1f}" if 1000 * x < 10 else f"{1000 * x:.0f}"


def _pct(x: float) -> str:
    return f"{x:+.0f}".replace("-", "−")


def _spread(values, fmt, unit: str = "") -> str:
    """``median unit (min–max)`` over the seeds (just the value for one seed)."""
    v = np.asarray(values, float)
    if v.size == 1 or fmt(v.min()) == fmt(v.max()):
        return fmt(v[0]) + unit
    dash = " … " if v.min() < 0 else "–"
    return f"{fmt(np.median(v))}{unit} ({fmt(v.min())}{dash}{fmt(v.max())})"


def _by_case(rows: list[dict]) -> dict:
    by: dict = {}
    for r in rows:
        by.setdefault(r["case"], {}).setdefault(r["controller"], {})[r["seed"]] = r
    return by


def verdicts(rows: list[dict], names) -> str:
    """The issue's per-run targets, counted over case x seed (the neuro-fuzzy run against the same seed's others)."""
    by = _by_case(rows)
    n = cut = beats = worse = unfinished = 0
    failures = []
    for name in names:
        runs = by.get(name, {})
        for seed, nf in sorted(runs.get("neurofuzzy", {}).items()):
            pi = runs["pi"][seed]
            n += 1
            ok_cut = nf["stuck"] <= 0.2 * pi["stuck"]  # (where PI never sticks: met only by never sticking either)
            fixed = [runs[b][seed]["stuck"] for b in BASELINES if b in runs]
            ok_best = not fixed or nf["stuck"] <= min(fixed)
            worse_by = [k for k in ("stuck", "rms", "max") if nf[k] > 1.05 * pi[k]]
            done = nf["commissioning"]["phase"] == "COMPENSATE"
            cut, beats, worse, unfinished = (
                cut + ok_cut,
                beats + ok_best,
                worse + bool(worse_by),
                unfinished + (not done),
            )
            if not (ok_cut and ok_best and not worse_by and done):
                why = [w for w, bad in (("cut < 80 %", not ok_cut), ("> best fixed", not ok_best)) if bad]
                why += [f"worse than PI on {', '.join(worse_by)}"] if worse_by else []
                why += [f"phase {nf['commissioning']['phase']}"] if not done else []
                failures.append(f"{name} seed {seed}: {'; '.join(why)}")
    text = (
        f"neuro-fuzzy runs: {n}; cut >= 80 % against PI: {cut}/{n}; stuck <= the best fixed baseline: {beats}/{n}; "
        f"worse than PI by > 5 % (stuck, RMS or max): {worse}; not compensating after commissioning: {unfinished}"
    )
    return text + "".join(f"\n- {f}" for f in failures)


def table(rows: list[dict], seeds, names=None) -> str:
    by = _by_case(rows)
    lines = [
        "| case | PI stuck / crossing | best fixed baseline | neuro-fuzzy | cut vs PI | RMS / PI | max / PI "
        "| commissioning |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in CASES if names is None else names:
        case, runs = CASES[name], by.get(name)
        if not runs or "pi" not in runs:
            continue
        s = [x for x in seeds if x in runs["pi"]]
        pi = np.array([runs["pi"][x]["stuck"] for x in s])
        cells = [case.label, _spread(pi, _ms, " ms")]
        fixed = {b: np.median([runs[b][x]["stuck"] for x in s]) for b in BASELINES if b in runs}
        if fixed and np.any(pi > 0):
            best = min(fixed, key=fixed.get)
            cells.append(f"{_ms(fixed[best])} ms ({LABELS[best]})")
        else:
            cells.append("–")
        nf = runs.get("neurofuzzy")
        if nf:
            stuck = np.array([nf[x]["stuck"] for x in s])

            def ratio(key, nf=nf, pi_runs=runs["pi"], s=s):
                """To PI; where PI's error is 0 (a shaft held at rest), both values [rad/s]."""
                a, b = (np.array([r[x][key] for x in s]) for r in (nf, pi_runs))
                if np.all(b > 0):
                    return _spread(a / b, lambda v: f"{v:.2f}")
                return f"{_spread(a, lambda v: f'{v:.3g}')} rad/s (PI {_spread(b, lambda v: f'{v:.3g}')})"

            phases: dict = {}
            for x in s:
                c = nf[x]["commissioning"]
                phases.setdefault(c["phase"], []).append(c["time"])
            comm = ", ".join(
                f"{p} {len(ts)}/{len(s)} at {_spread(ts, lambda v: f'{v:.1f}')} s" for p, ts in phases.items()
            )
            cells += [
                _spread(stuck, _ms, " ms"),
                _spread(-100 * (1 - stuck / pi), _pct, " %") if np.all(pi > 0) else "– (PI never sticks)",
                ratio("rms"),
                ratio("max"),
                comm,
            ]
        else:
            cells += ["–"] * 5
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def per_controller(rows: list[dict], seeds) -> str:
    """Median stuck time [ms] of every controller per case (the baselines' detail)."""
    by: dict = {}
    for r in rows:
        by.setdefault(r["case"], {}).setdefault(r["controller"], []).append(r["stuck"])
    head = ["PI", *(LABELS[b] for b in BASELINES), "neuro-fuzzy"]
    lines = ["| case | " + " | ".join(head) + " |", "|---" * (len(head) + 1) + "|"]
    for name, case in CASES.items():
        if name not in by:
            continue
        lines.append(
            f"| {case.label} | "
            + " | ".join(_ms(np.median(by[name][c])) if c in by[name] else "–" for c in CONTROLLERS)
            + " |"
        )
    return "\n".join(lines)


def crosscheck(mine: list[dict], theirs: list[dict]) -> str:
    """Medians of PI and neuro-fuzzy on this simulator and on fricomp's plant (the protocol), per case."""

    def med(rows, case, ctrl, key):
        v = [r[key] for r in rows if r["case"] == case and r["controller"] == ctrl]
        return float(np.median(v)) if v else float("nan")

    lines = [
        "| case | PI stuck: this simulator, fricomp plant | neuro-fuzzy stuck: this, fricomp | "
        "neuro-fuzzy RMS [rad/s]: this, fricomp |",
        "|---|---|---|---|",
    ]
    for name, case in CASES.items():
        cells = []
        for ctrl, key, fmt in (
            ("pi", "stuck", _ms),
            ("neurofuzzy", "stuck", _ms),
            ("neurofuzzy", "rms", "{:.3f}".format),
        ):
            a, b = med(mine, name, ctrl, key), med(theirs, name, ctrl, key)
            unit = " ms" if key == "stuck" else ""
            cells.append("–" if np.isnan(a) or np.isnan(b) else f"{fmt(a)}{unit}, {fmt(b)}{unit}")
        if any(c != "–" for c in cells):
            lines.append(f"| {case.label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def map_jobs(fn, jobs, workers: int) -> list:
    """``[fn(j) for j in jobs]``, in ``workers`` processes when more than one (in completion order then);
    bench/drive_scale.py runs its jobs through it too."""
    if workers <= 1:
        return [fn(j) for j in jobs]
    from multiprocessing import Pool

    with Pool(workers) as pool:
        return list(pool.imap_unordered(fn, jobs, chunksize=1))


SETTABLE = {  # --set FIELD=VALUE: the drive's scalar fields and the case's load, and how each parses
    "inertia": float,
    "damping": float,
    "torque_limit": float,
    "torque_lag": float,
    "delay": int,
    "counts_per_rev": lambda v: None if v.lower() in ("none", "ideal") else float(v),
    "noise_std": float,
    "substeps": int,
    "load": float,
}
GROUPS = {"issue": ISSUE_CASES, "extra": tuple(c for c in CASES if c not in ISSUE_CASES), "all": tuple(CASES)}


def apply_settings(case: Case, settings: list[str]) -> Case:
    """``case`` with ``FIELD=VALUE`` settings applied (ValueError naming the field and value otherwise)."""
    motor, load = case.motor, case.load
    for item in settings:
        name, sep, text = item.partition("=")
        if not sep or name not in SETTABLE:
            raise ValueError(f"--set {item!r}: expected FIELD=VALUE with FIELD one of {', '.join(SETTABLE)}")
        try:
            value = SETTABLE[name](text)
        except ValueError:
            raise ValueError(f"--set {name} = {text!r}: not a number") from None
        if name == "load":
            load = value
        else:
            motor = replace(motor, **{name: value})
    check_spec(motor)
    return replace(case, motor=motor, load=load)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump: the message names the option and the value
        self.exit(2, f"{self.prog}: error: {message}\n")


def main(argv=None) -> int:
    ap = _Parser(prog="user_table.py", description=__doc__.splitlines()[0])
    ap.add_argument(
        "--cases",
        nargs="+",
        default=["issue"],
        choices=[*CASES, *GROUPS],
        metavar="CASE",
        help=f"cases or groups ({', '.join(GROUPS)}; default issue: its 7 cases): {', '.join(CASES)}",
    )
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help=f"change every selected case's drive ({', '.join(SETTABLE)}), e.g. --set delay=2",
    )
    ap.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    ap.add_argument("--controllers", nargs="+", default=list(CONTROLLERS), choices=CONTROLLERS)
    ap.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    ap.add_argument("--show", action="store_true", help="print every run too")
    ap.add_argument(
        "--crosscheck", action="store_true", help="also run every job through fricomp.protocol on fricomp's own plant"
    )
    ap.add_argument("--json", metavar="PATH", help="write every run's record to PATH")
    ap.add_argument("--doc", metavar="MD", help="also write the report into MD's generated block (docs/benchmark.md)")
    args = ap.parse_args(argv)
    if "pi" not in args.controllers:
        ap.error("--controllers: PI is the reference every cut is taken against; include pi")
    names = list(dict.fromkeys(n for c in args.cases for n in GROUPS.get(c, (c,))))
    try:
        cases = {n: apply_settings(CASES[n], args.set) for n in names}
        if args.doc:
            write_doc(args.doc, None)  # refuse a file without the block now, not after the runs
    except (OSError, ValueError) as err:
        ap.error(str(err))
    # the neuro-fuzzy runs (30 s of commissioning each) first, so the pool ends evenly
    jobs = [(c, k, s, cases[c]) for c in names for k in args.controllers for s in args.seeds]
    jobs.sort(key=lambda j: (j[1] != "neurofuzzy", j[3].reference != "triangle"))
    start = time.perf_counter()
    rows = map_jobs(run_one, jobs, args.workers)
    wall = time.perf_counter() - start
    bad = [r for r in rows if not r["finite"]]
    if bad:  # before anything is written
        print(f"user_table: non-finite velocity in {len(bad)} runs (first: {bad[0]['case']})", file=sys.stderr)
        return 1
    theirs = (
        map_jobs(run_protocol, [j for j in jobs if j[1] in ("pi", "neurofuzzy")], args.workers)
        if args.crosscheck
        else None
    )
    report = render(rows, names, args, theirs, wall)
    if args.doc:
        try:
            write_doc(args.doc, report)
        except (OSError, ValueError) as err:
            print(f"user_table: {err}", file=sys.stderr)
            return 1
    print(report)
    if args.show:
        print("\n| case | controller | seed | stuck [ms] | mean stuck [ms] | RMS | max | faults | commissioning |")
        print("|---|---|---|---|---|---|---|---|---|")
        order = list(CASES)
        for r in sorted(rows, key=lambda r: (order.index(r["case"]), CONTROLLERS.index(r["controller"]), r["seed"])):
            c = r.get("commissioning")
            comm = f"{c['phase']} at {c['time']:.1f} s, gain {c['identified_gain']:.3g}, {c['reason']}" if c else ""
            print(
                f"| {r['case']} | {r['controller']} | {r['seed']} | {_ms(r['stuck'])} | {_ms(r['stuck_mean'])} | "
                f"{r['rms']:.3f} | {r['max']:.3f} | {r['faults']} | {comm} |"
            )
    if args.json:
        import json

        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


def _commit() -> str:
    import subprocess

    here = os.path.dirname(os.path.abspath(__file__))
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown commit"
    return f"commit {head}" + (" plus uncommitted changes" if dirty else "")


def render(rows: list[dict], names: list[str], args, theirs, wall: float) -> str:
    """The markdown report: per group the table and the targets counted, every controller's medians, the crosscheck."""
    import datetime

    import fricomp

    command = (
        "bench/user_table.py"
        + "".join(
            f" {flag} {' '.join(map(str, v))}"
            for flag, v, default in (
                ("--cases", args.cases, ["issue"]),
                ("--seeds", args.seeds, [1, 2, 3, 4, 5]),
                ("--controllers", args.controllers, list(CONTROLLERS)),
            )
            if list(v) != default
        )
        + "".join(f" --set {x}" for x in args.set)
        + (" --crosscheck" if args.crosscheck else "")
    )
    when = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    out = [
        f"Produced by `{command}` on {when}, {_commit()} (fricomp {fricomp.__version__}); seeds "
        f"{' '.join(map(str, args.seeds))}: median (range) over the seeds"
        + (f"; every drive changed by {', '.join(args.set)}" if args.set else "")
        + f". {len(rows)} runs in {wall:.0f} s on {args.workers} worker{'s' if args.workers > 1 else ''}.\n"
    ]
    for title, group in (("The issue's cases", ISSUE_CASES), ("Beyond the issue's table", GROUPS["extra"])):
        chosen = [n for n in names if n in group]
        if chosen:
            out.append(f"{title}:\n\n{table(rows, args.seeds, chosen)}\n\n{verdicts(rows, chosen)}\n")
    out.append("Median stuck time per crossing [ms] of every controller (first crossing where the case says so):\n")
    out.append(per_controller(rows, args.seeds))
    if theirs is not None:
        out.append("\nThe same jobs through `fricomp.protocol.run_case` on fricomp's own plant and sensor (medians):\n")
        out.append(crosscheck(rows, theirs))
    return "\n".join(out)


DOC_BEGIN = "<!-- bench/user_table.py: begin (generated, do not edit by hand) -->"
DOC_END = "<!-- bench/user_table.py: end -->"


def write_doc(path: str, report: str | None) -> None:
    """Replace the block between DOC_BEGIN and DOC_END of ``path`` by ``report`` (atomically); None: only check."""
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except OSError as err:
        raise ValueError(f"--doc {path}: {err.strerror}") from None
    if text.count(DOC_BEGIN) != 1 or text.count(DOC_END) != 1 or text.index(DOC_BEGIN) > text.index(DOC_END):
        raise ValueError(f"--doc {path}: needs exactly one {DOC_BEGIN} ... {DOC_END} block")
    if report is None:
        return
    head, rest = text.split(DOC_BEGIN)
    tail = rest.split(DOC_END)[1]
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(f"{head}{DOC_BEGIN}\n\n{report}\n\n{DOC_END}{tail}")
    os.replace(tmp, path)


if __name__ == "__main__":
    if hasattr(os, "nice") and os.environ.get("USER_TABLE_NO_NICE") is None:
        os.nice(5)
    sys.exit(main())
