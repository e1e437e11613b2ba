"""Misbehaving sensors and timing after self-commissioning: the default controller against PI.

A DC motor written here in plain Python (the paper's J, B, Stribeck friction with
stiction; variants with a 2 ms current-loop lag and with an encoder whose velocity is
the count difference over the assumed 1 ms period) is stepped at 1 kHz through
``fricomp.ControllerRuntime`` on the Fig. 8 sine (1 rad/s, 0.25 Hz). The default
controller (``presets.neurofuzzy_controller``) commissions itself for 30 s; at
t = FORK (41 s, a velocity peak) the controller and the motor (its noise generator
included) are copied, and each case runs the copy to 52 s with a fault injected
from FORK on; the PI alone (``presets.paper_pi``), run to FORK on the same motor, gets
the same faults. Cases marked "start" have the fault from t = 0 (commissioning sees
it). Per case and controller: the largest |torque| (and whether every torque was
finite), the RMS and max tracking error and the mean stuck time per zero crossing over
FORK..52 s, the RMS 5..10 s after a transient fault ended (the learned state, against
the fault-free run's in the same window), the fault flags raised after FORK (before
it, for "start" cases), phase and reason.

    .venv/bin/python bench/sensor_faults.py            # the table (about 2-3 minutes)
    .venv/bin/python bench/sensor_faults.py --quick    # a few cases
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

import fricomp as fc
from fricomp import presets
from fricomp._c import ffi

TS = 0.001
FORK = 41.0  # s: the faults start here, at a velocity peak of the sine
END = 52.0
LIMIT = 10.0  # the paper PI's torque limit [N·m]
TWO_PI = 2.0 * math.pi


def reference(k: int) -> float:
    return math.sin(TWO_PI * 0.25 * k * TS)


class Motor:
    """J dw/dt = T_m - B w - T_f(w), Stribeck friction with stiction, 10 semi-implicit sub-steps a period.

    ``lag``: first-order current loop T_m -> T [s]; ``counts``: an incremental encoder of that many
    counts/rev whose velocity is the count difference over TS (0: a velocity sensor with
    ``noise`` rad/s of Gaussian noise); ``scale``: the reading's gain (a wrong counts/rev).
    """

    def __init__(self, J=0.0143, B=0.94, Fc=0.3, Fs=0.5, ws=0.05, lag=0.0, counts=0, noise=0.002, scale=1.0, seed=1):
        self.J, self.B, self.Fc, self.Fs, self.ws, self.lag = J, B, Fc, Fs, ws, lag
        self.counts, self.noise, self.scale = counts, noise, scale
        self.rng = np.random.default_rng(seed)
        self.w = self.pos = self.tq = 0.0
        self.last_count = 0

    def set_counts(self, counts: int) -> None:
        self.counts = counts
        self.last_count = math.floor(self.pos * counts / TWO_PI) if counts else 0

    def advance(self, u: float, dt: float) -> None:
        h = dt / 10
        a = 1.0 - math.exp(-h / self.lag) if self.lag > 0 else 1.0
        J, B, Fc, Fs, ws = self.J, self.B, self.Fc, self.Fs, self.ws
        w, pos, tq = self.w, self.pos, self.tq
        for _ in range(10):
            tq += a * (u - tq)
            if w == 0.0 and abs(tq) <= Fs:
                continue  # static friction holds the shaft
            f = math.copysign(Fs, tq) if w == 0.0 else math.copysign(Fc + (Fs - Fc) * math.exp(-((w / ws) ** 2)), w)
            wn = (J * w + h * (tq - f)) / (J + h * B)
            if w != 0.0 and (wn > 0.0) != (w > 0.0):
                wn = 0.0  # sticks at the crossing; the next sub-step decides the breakaway
            pos += 0.5 * (w + wn) * h
            w = wn
        self.w, self.pos, self.tq = w, pos, tq

    def read(self) -> float:
        if self.counts:
            c = math.floor(self.pos * self.counts / TWO_PI)
            m = (c - self.last_count) * TWO_PI / self.counts / TS
            self.last_count = c
        else:
            m = self.w + self.noise * float(self.rng.standard_normal())
        return self.scale * m


@dataclass
class Fault:
    """What goes wrong from FORK (or from t = 0 with ``start``) for ``duration`` s (None: to the end)."""

    kind: str = "none"
    value: float = 0.0
    duration: float | None = None
    period: float = 0.0  # s, for periodic faults
    start: bool = False
    seed: int = 7
    state: dict = field(default_factory=dict)

    def active(self, t: float) -> bool:
        return self.duration is None or t < self.duration

    def end(self) -> float | None:
        """The time the fault ends, after FORK [s]; None when persistent."""
        return None if self.duration is None else FORK + self.duration


def clone_runtime(rt: fc.ControllerRuntime) -> fc.ControllerRuntime:
    """A copy of a runtime's C state (fc_controller_t holds no pointers: a struct copy is a full copy)."""
    new = object.__new__(fc.ControllerRuntime)
    new.controller, new.period = rt.controller, rt.period
    new._c = ffi.new("fc_controller_t *")
    new._c[0] = rt._c[0]
    return new


def simulate(rt, motor, fault: Fault, k0: int, k1: int, m0: float):
    """Steps k0..k1-1; the fault's clock starts at k0. Returns (velocity, torque, last measurement)."""
    n = k1 - k0
    vel, tor = np.empty(n), np.empty(n)
    rng = np.random.default_rng(fault.seed)
    kind, value, period = fault.kind, fault.value, fault.period
    buf: list[float] = []
    m, u = m0, rt.torque
    pstep = max(1, round(period / TS)) if period else 0
    for i in range(n):
        k = k0 + i
        tf = i * TS
        on = kind != "none" and fault.active(tf)
        y = m
        dt = TS
        missed = False
        if on:
            if kind == "zero":
                y = 0.0
            elif kind == "nan":
                y = math.nan
            elif kind == "hold":
                if "held" not in fault.state:
                    fault.state["held"] = m
                y = fault.state["held"]
            elif kind == "sign":
                y = -m
            elif kind == "scale":
                y = value * m
            elif kind == "bias":
                y = m + value
            elif kind == "drift":
                y = m + value * tf  # value: rad/s per s
            elif kind == "latency":
                buf.append(m)
                y = buf.pop(0) if len(buf) > value else buf[0]
            elif kind == "jitter":
                dt = TS * (1.0 + value * (2.0 * float(rng.random()) - 1.0))
            elif kind == "missed":
                missed = i > 0 and i % pstep == 0
            elif kind == "spike":  # value rad/s for `burst` samples every `period`
                burst = int(fault.state.get("burst", 1))
                if i % pstep < burst:
                    y = m + value
            elif kind == "counts" and i == 0:
                motor.set_counts(int(value))
        if not missed:
            u = rt.step(reference(k), y)
        vel[i], tor[i] = motor.w, u
        motor.advance(u, dt)
        if not missed:
            m = motor.read()
    return vel, tor, m


VARIANTS = {
    "paper": {},
    "lag 2 ms": {"lag": 0.002},
    "enc 2^14": {"counts": 2**14},
    "enc 2^20": {"counts": 2**20},
}


def base(variant: str, controller, seed: int, fault: Fault | None = None):
    """Runs to FORK (with a "start" fault from t = 0); returns (runtime, motor, measurement, faults)."""
    motor = Motor(seed=seed, **VARIANTS[variant])
    rt = fc.ControllerRuntime(controller, TS)
    f = fault if fault is not None and fault.start else Fault()
    if f.kind == "scale":
        motor.scale = f.value
    elif f.kind == "counts":
        motor.set_counts(int(f.value))
    # a spike "start" fault is the link's, not the motor's: it runs through commissioning as well
    _, _, m = simulate(rt, motor, f if f.kind == "spike" else Fault(), 0, round(FORK / TS), 0.0)
    return rt, motor, m, rt.faults


def score(vel, tor, fault: Fault):
    k0 = round(FORK / TS)
    t = (k0 + np.arange(len(vel))) * TS
    ref = np.sin(TWO_PI * 0.25 * t)
    e = ref - vel
    out = {
        "finite": bool(np.all(np.isfinite(tor))),
        "max_torque": float(np.max(np.abs(tor))),
        "rms": float(np.sqrt(np.mean(e**2))),
        "max": float(np.max(np.abs(e))),
        "stuck": float(np.mean(fc.metrics.stuck_times(t, ref, vel))),
        "max_speed": float(np.max(np.abs(vel))),
    }
    end = fault.end()
    a, b = (end + 5.0, end + 10.0) if end is not None and end + 10.0 <= END + 1e-9 else (END - 5.0, END)
    sel = (t >= a) & (t < b)
    out["after"] = float(np.sqrt(np.mean(e[sel] ** 2)))
    out["after_window"] = (a, b)
    return out


def flag_names(f) -> str:
    return (getattr(f, "name", None) or "-").replace("|", ",") if int(f) else "-"


def neurofuzzy(seed: int, plausibility: dict | None = None):
    """The default controller, with fields of its ``Plausibility`` changed (``--plausibility``)."""
    ctrl = presets.neurofuzzy_controller(seed)
    if plausibility:
        ctrl = ctrl.replace(plausibility=dataclasses.replace(ctrl.plausibility, **plausibility))
    return ctrl


def run_case(variant: str, fault: Fault, forks: dict, seed: int = 1, plausibility: dict | None = None) -> dict:
    """NF and PI on one fault. ``forks`` caches each (variant, controller) base at FORK."""
    res = {}
    for name, make in (
        ("nf", lambda: neurofuzzy(seed, plausibility)),
        ("pi", lambda: fc.PIController(pi=presets.paper_pi())),
    ):
        key = (
            variant,
            name,
            seed,
            (fault.kind, fault.value) if fault.start else None,
            tuple(sorted((plausibility or {}).items())),
        )
        if key not in forks:
            forks[key] = base(variant, make(), seed, fault)
        rt0, motor0, m0, faults0 = forks[key]
        rt, motor = clone_runtime(rt0), copy.deepcopy(motor0)
        f = copy.deepcopy(fault)
        f.state = dict(fault.state)
        # a "start" scale or resolution is the motor's own since t = 0; a start spike goes on after FORK
        run_fault = Fault() if fault.start and fault.kind != "spike" else f
        vel, tor, _ = simulate(rt, motor, run_fault, round(FORK / TS), round(END / TS), m0)
        r = score(vel, tor, fault)
        new = rt.faults if fault.start else fc.Fault(int(rt.faults) & ~int(faults0))
        r.update(faults=new, phase=rt.phase, reason=rt.commission_reason, gain=rt.identified_gain)
        res[name] = r
    return res


def cases(quick: bool = False):
    """(variant, label, Fault) rows."""
    P = "paper"
    rows = [(P, "fault-free", Fault())]
    for d in (0.001, 0.01, 0.1):
        rows.append((P, f"reads 0 for {d * 1e3:g} ms", Fault("zero", duration=d)))
    rows.append((P, "frozen at 0 for 1 s", Fault("zero", duration=1.0)))
    for d in (0.003, 0.02, 0.1):
        rows.append((P, f"NaN for {d * 1e3:g} ms", Fault("nan", duration=d)))
    for d in (0.02, 0.1, 0.5):
        rows.append((P, f"frozen at last value {d * 1e3:g} ms", Fault("hold", duration=d)))
    rows.append((P, "sign flipped for 0.5 s", Fault("sign", duration=0.5)))
    rows.append((P, "sign flipped to the end", Fault("sign")))
    for s in (2.0, 0.5):
        rows.append((P, f"scale x{s:g} to the end", Fault("scale", s)))
        rows.append((P, f"scale x{s:g} for 2 s", Fault("scale", s, duration=2.0)))
        rows.append((P, f"scale x{s:g} from the start", Fault("scale", s, start=True)))
    for b in (0.01, 0.05, 0.2):
        rows.append((P, f"bias {b:g} rad/s to the end", Fault("bias", b)))
    rows.append((P, "bias 0.2 rad/s for 2 s", Fault("bias", 0.2, duration=2.0)))
    rows.append((P, "bias drifting 0.02 rad/s/s", Fault("drift", 0.02)))
    for n in (1, 2, 3):
        rows.append((P, f"+{n} sample latency to the end", Fault("latency", n)))
    rows.append((P, "+3 sample latency for 2 s", Fault("latency", 3, duration=2.0)))
    for j in (0.1, 0.3):
        rows.append((P, f"period jitter +-{j * 100:g} %", Fault("jitter", j)))
    for p in (0.5, 0.05):
        rows.append((P, f"missed tick every {p * 1e3:g} ms", Fault("missed", period=p)))
    rows.append((P, "+50 rad/s spike every 100 ms", Fault("spike", 50.0, period=0.1)))
    rows.append((P, "+5 rad/s spike every 100 ms", Fault("spike", 5.0, period=0.1)))
    for n in (2, 5, 10):
        rows.append((P, f"{n}-sample +20 rad/s burst every 1 s", Fault("spike", 20.0, period=1.0, state={"burst": n})))
    for v in (1e300, 1e30):  # before any bound is identified (a float's exponent hit: 1e30 and beyond)
        rows.append((P, f"{v:g} rad/s spike every 1 s from the start", Fault("spike", v, period=1.0, start=True)))
    L = "lag 2 ms"
    rows += [
        (L, "fault-free", Fault()),
        (L, "reads 0 for 10 ms", Fault("zero", duration=0.01)),
        (L, "NaN for 20 ms", Fault("nan", duration=0.02)),
        (L, "+2 sample latency to the end", Fault("latency", 2)),
        (L, "period jitter +-30 %", Fault("jitter", 0.3)),
        (L, "bias 0.05 rad/s to the end", Fault("bias", 0.05)),
        (L, "5-sample +20 rad/s burst every 1 s", Fault("spike", 20.0, period=1.0, state={"burst": 5})),
    ]
    E, E14 = "enc 2^20", "enc 2^14"
    rows += [
        (E, "fault-free", Fault()),
        (E, "encoder 2^14 from FORK", Fault("counts", 2**14)),
        (E, "encoder 2^12 from FORK", Fault("counts", 2**12)),
        (E, "period jitter +-30 %", Fault("jitter", 0.3)),
        (E, "missed tick every 50 ms", Fault("missed", period=0.05)),
        (E, "scale x2 to the end", Fault("scale", 2.0)),
        (E, "reads 0 for 10 ms", Fault("zero", duration=0.01)),
        (E, "reads 0 for 100 ms", Fault("zero", duration=0.1)),
        (E, "frozen at 0 for 1 s", Fault("zero", duration=1.0)),
        (E14, "fault-free", Fault()),
        (E14, "period jitter +-30 %", Fault("jitter", 0.3)),
        (E14, "+2 sample latency to the end", Fault("latency", 2)),
        (E14, "reads 0 for 10 ms", Fault("zero", duration=0.01)),
        (E14, "frozen at 0 for 1 s", Fault("zero", duration=1.0)),
        (E, "encoder 2^12 from the start", Fault("counts", 2**12, start=True)),
        (E, "encoder 2^10 from the start", Fault("counts", 2**10, start=True)),
    ]
    if quick:
        keep = {"fault-free", "reads 0 for 10 ms", "NaN for 20 ms", "sign flipped to the end"}
        rows = [r for r in rows if r[0] == P and r[1] in keep]
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a few cases on the paper motor")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument(
        "--plausibility",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="a field of the controller's fricomp.Plausibility (accel_margin=2, frozen_torque_fraction=0.05)",
    )
    args = ap.parse_args(argv)
    plaus = {k: float(v) for k, v in (a.split("=", 1) for a in args.plausibility)}
    forks: dict = {}
    clean: dict = {}
    print(
        "| plant | fault | max \\|T\\| NF / PI | RMS NF / PI / NF fault-free | max err NF / PI | "
        "stuck ms NF / PI | RMS after NF / fault-free | NF flags (phase, reason) | PI flags |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for variant, label, fault in cases(args.quick):
        r = run_case(variant, fault, forks, args.seed, plaus)
        nf, pi = r["nf"], r["pi"]
        if fault.kind == "none":
            clean[variant] = r
        ref = clean.get(variant, r)["nf"]
        # the fault-free RMS in this case's own after-window
        a, b = nf["after_window"]
        same = ref["after_window"] == (a, b)
        ff_after = ref["after"] if same else _window_rms(variant, a, b, forks, args.seed, plaus)
        fin = "" if nf["finite"] and pi["finite"] else " NONFINITE"
        ph = f"{nf['phase'].name}" + (f", {nf['reason'].name}" if int(nf["reason"]) else "")
        print(
            f"| {variant} | {label} | {nf['max_torque']:.2f} / {pi['max_torque']:.2f}{fin} | "
            f"{nf['rms']:.3f} / {pi['rms']:.3f} / {ref['rms']:.3f} | {nf['max']:.2f} / {pi['max']:.2f} | "
            f"{1e3 * nf['stuck']:.0f} / {1e3 * pi['stuck']:.0f} | {nf['after']:.3f} / {ff_after:.3f} | "
            f"{flag_names(nf['faults'])} ({ph}) | {flag_names(pi['faults'])} |",
            flush=True,
        )


def _window_rms(variant, a, b, forks, seed, plaus):
    """The fault-free NF run's RMS over [a, b) (recomputed from a fresh fork)."""
    rt0, motor0, m0, _ = forks[(variant, "nf", seed, None, tuple(sorted(plaus.items())))]
    vel, _, _ = simulate(clone_runtime(rt0), copy.deepcopy(motor0), Fault(), round(FORK / TS), round(END / TS), m0)
    t = (round(FORK / TS) + np.arange(len(vel))) * TS
    e = np.sin(TWO_PI * 0.25 * t) - vel
    sel = (t >= a) & (t < b)
    return float(np.sqrt(np.mean(e[sel] ** 2)))


if __name__ == "__main__":
    main()
