"""The default neuro-fuzzy controller at any control rate and any torque scale, on an independent simulator.

The plant is bench/user_table.py's plain-numpy motor (``Motor``/``MotorSpec``, nothing from
fricomp): the paper's motor (eq. 13) with Stribeck friction and stiction, a 2 ms current-loop
lag (first order), the exact velocity plus 0.002 rad/s of Gaussian noise. Its sub-step is
0.1 ms at every control rate (10 sub-steps at 1 kHz, as user_table.py; 200 at 50 Hz, 1 at
10 kHz). The controllers are stepped through ``fricomp.ControllerRuntime(controller, period)``
only, as a user would:

* PI: the paper's Kp = 4, Ki = 2, 10 N·m (``presets.paper_pi()``), from rest on the scored run;
* default: ``presets.neurofuzzy_controller(seed)``, untrained; it commissions itself on the
  user's reference (repeated) until it reports COMPENSATE or FAILED (at most 60 s of plant
  time), then ``restart()``, the plant back at rest, and the same scored run as PI (learning on);
* the default with the setting under study off: ``tuned_period=0.0`` (table a: its per-sample
  settings as chosen at 1 kHz; with ``--rate-off tuned_latency``, ``tuned_latency=0.0``: the
  1 kHz pace per second whatever the loop's latency) or ``tuned_torque_limit=0.0`` (table b: its
  torque-valued settings as chosen for 10 N·m), the same way.

(a) control rates 50 Hz ... 10 kHz (``--rates``) on that motor, with no transport delay and,
    with ``--delays 0 1`` (the default), with a 1-period delay (a torque command applied one
    period late: at 50 Hz that is 20 ms) at the rates up to 1 kHz (``--delayed-rates``; above,
    one period is a fraction of the lag);
(b) torque scales s (``--scales``): inertia, damping, friction levels, torque limit, the load
    and the PI's gains and output limit all x s, at 1 kHz, no delay, with a load step of
    0.15 s N·m (half the Coulomb level) 1 s into the scored run. The velocities are the
    nominal drive's if the controller is scale-invariant.

The reference is the Fig. 8 sine (1 rad/s, 0.25 Hz), scored for 8 s; the metrics are
fricomp.metrics' on the true velocity: stuck time per zero crossing (0.01 rad/s threshold),
RMS and maximum error. Each cell is the median over seeds 1..N (``--seeds N``; the seed seeds
the noise and the controller). "phase" is where the runtime is after the scored run, with how
many seeds got there, the plant time commissioning took (median) and the PI gain factor the
commissioning's retune chose (1: the configured gains kept).

    .venv/bin/python bench/drive_scale.py              # both tables, 3 seeds, 162 runs: 124 s with --workers 1
    .venv/bin/python bench/drive_scale.py --rates 100 1000 --scales --seeds 1   # one table, a few rows
    .venv/bin/python bench/drive_scale.py --lag 0 --rates 50 100 --scales      # the paper motor without the lag

It runs itself under ``nice``. tests/test_drive_scale.py runs a tiny version end to end.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import replace

import numpy as np

_HERE = os.path.dirname(os.path.abspath(__file__))
if _HERE not in sys.path:  # bench/ is not a package; run as a script it is sys.path[0] already
    sys.path.append(_HERE)
import user_table as ut  # noqa: E402  (the independent simulator)

RATES = (50, 100, 250, 500, 1000, 2000, 5000, 10000)  # Hz
SCALES = (0.01, 0.1, 1.0, 10.0, 100.0)
SUBSTEP = 1e-4  # s: the simulator's sub-step at every rate (user_table.py's at 1 kHz)
LAG = 0.002  # s: the current loop's time constant
SCORED = 8.0  # s of the Fig. 8 sine scored
FREQUENCY = 0.25  # Hz
COMMISSION_LIMIT = 60.0  # s of plant time; the default needs 30
LOAD_TIME = 1.0  # s into the scored run (table b)
CONTROLLERS = {"pi": "PI", "default": "default", "off": "setting off"}
# the setting the third column turns off, per table ("latency": table a with --rate-off tuned_latency)
OFF = {"rate": "tuned_period", "latency": "tuned_latency", "scale": "tuned_torque_limit"}


def motor_spec(period: float, scale: float = 1.0, delay: int = 0, lag: float = LAG) -> ut.MotorSpec:
    """The paper motor with a current-loop lag [s], its torques x ``scale``, sub-stepped at SUBSTEP."""
    p = ut.PAPER
    side = ut.Side(p.forward.coulomb * scale, p.forward.breakaway * scale, p.forward.stribeck_velocity)
    return replace(
        p,
        inertia=p.inertia * scale,
        damping=p.damping * scale,
        forward=side,
        backward=side,
        torque_limit=p.torque_limit * scale,
        torque_lag=lag,
        delay=delay,
        substeps=max(1, round(period / SUBSTEP)),
    )


def make_controller(kind: str, table: str, seed: int, scale: float):
    import fricomp as fc
    from fricomp import presets

    base = presets.paper_pi()
    pi = replace(base, kp=base.kp * scale, ki=base.ki * scale, output_limit=base.output_limit * scale)
    if kind == "pi":
        return fc.PIController(pi=pi)
    changes = {OFF[table]: 0.0} if kind == "off" else {}
    return presets.neurofuzzy_controller(seed, pi=pi, **changes)


def run_job(job: tuple) -> dict:
    """``(table, rate [Hz], scale, delay, lag [s], controller, seed)`` -> the scored run's metrics."""
    import fricomp as fc
    from fricomp import metrics

    table, rate, scale, delay, lag, kind, seed = job
    period = 1.0 / rate
    start = time.perf_counter()
    motor = ut.Motor(motor_spec(period, scale, delay, lag), period, seed=1000 + seed)
    rt = fc.ControllerRuntime(make_controller(kind, table, seed, scale), period)
    n = int(round(SCORED / period))
    t = np.arange(n) * period
    reference = np.sin(2 * math.pi * FREQUENCY * t)
    load = np.where(t >= LOAD_TIME, 0.5 * ut.FC * scale, 0.0) if table == "scale" else None
    out = {"table": table, "rate": rate, "scale": scale, "delay": delay, "controller": kind, "seed": seed}
    if kind != "pi":
        c = ut.commission(rt, motor, reference, limit=COMMISSION_LIMIT)
        ident = rt.identification or {}
        out.update(commission_time=c["time"], reason=c["reason"], pi_scale=float(ident.get("pi_scale", math.nan)))
        rt.restart()  # a new run: what was identified, retuned and learned is kept
    velocity = ut.closed_loop(rt, motor, reference, load)
    stuck = metrics.stuck_times(t, reference, velocity)
    m = metrics.tracking(reference, velocity, period)
    out.update(
        stuck=float(np.mean(stuck)) if stuck else 0.0,
        rms=m["rms_error"],
        max=m["max_error"],
        phase=rt.phase.name if kind != "pi" else "",
        finite=bool(np.all(np.isfinite(velocity))),
        seconds=time.perf_counter() - start,
    )
    return out


def jobs_for(args) -> list[tuple]:
    jobs = [
        (_rate_table(args), rate, 1.0, delay, args.lag, kind, seed)
        for delay in args.delays
        for rate in _rates(args, delay)
        for kind in CONTROLLERS
        for seed in range(1, args.seeds + 1)
    ]
    jobs += [
        ("scale", 1000, scale, 0, args.lag, kind, seed)
        for scale in args.scales
        for kind in CONTROLLERS
        for seed in range(1, args.seeds + 1)
    ]
    # the expensive ones (commissioning, high rates) first, so a pool ends evenly
    return sorted(jobs, key=lambda j: (j[5] == "pi", -j[1]))


def _rate_table(args) -> str:
    return next(t for t, setting in OFF.items() if setting == args.rate_off)


def _rates(args, delay: int) -> list[float]:
    """The rates of the row set with ``delay``: all of --rates without a delay, --delayed-rates of them with one."""
    return args.rates if delay == 0 else [r for r in args.rates if r in args.delayed_rates]


def _rate(hz: float) -> str:
    return f"{hz / 1000:g} kHz" if hz >= 1000 else f"{hz:g} Hz"


def _cells(runs: list[dict]) -> list[str]:
    med = {k: float(np.median([r[k] for r in runs])) for k in ("stuck", "rms", "max")}
    cells = [f"{1000 * med['stuck']:.1f}", f"{med['rms']:.3f}", f"{med['max']:.3f}"]
    if runs[0]["controller"] == "pi":
        return [*cells, "–"]
    phases: dict = {}
    for r in runs:
        phases[r["phase"]] = phases.get(r["phase"], 0) + 1
    where = ", ".join(f"{p} {k}/{len(runs)}" for p, k in phases.items())
    failed = sorted({r["reason"] for r in runs if r["phase"] == "FAILED"})
    where += f" ({', '.join(failed)})" if failed else ""
    when = float(np.median([r["commission_time"] for r in runs]))
    retune = float(np.median([r["pi_scale"] for r in runs]))
    return [*cells, f"{where} at {when:.1f} s, PI × {retune:.2f}"]


def render(rows: list[dict], args) -> str:
    head = "| stuck / crossing [ms] | RMS [rad/s] | max error [rad/s] | phase, commissioning ended at, PI retune |"
    out = []
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["table"], r["rate"], r["scale"], r["delay"], r["controller"]), []).append(r)
    if args.rates:
        out.append(
            f"(a) Control rate: the paper motor, {1000 * args.lag:g} ms current-loop lag, the Fig. 8 sine, "
            f"{SCORED:g} s scored; medians over seeds 1..{args.seeds}; 'setting off': {args.rate_off} = 0.\n"
        )
        out.append("| rate | delay [periods] | controller " + head)
        out.append("|---|---:|---|---:|---:|---:|---|")
        for delay in args.delays:
            for rate in _rates(args, delay):
                for kind, label in CONTROLLERS.items():
                    runs = groups[(_rate_table(args), rate, 1.0, delay, kind)]
                    out.append(f"| {_rate(rate)} | {delay} | {label} | " + " | ".join(_cells(runs)) + " |")
        out.append("")
    if args.scales:
        out.append(
            f"(b) Torque scale s (J, B, friction, torque limit, load, PI gains and limit × s): 1 kHz, "
            f"{1000 * args.lag:g} ms lag, a load step of 0.15 s N·m at {LOAD_TIME:g} s, the Fig. 8 sine; medians over "
            f"seeds 1..{args.seeds}; 'setting off': tuned_torque_limit = 0.\n"
        )
        out.append("| s | controller " + head)
        out.append("|---:|---|---:|---:|---:|---|")
        for scale in args.scales:
            for kind, label in CONTROLLERS.items():
                runs = groups[("scale", 1000, scale, 0, kind)]
                out.append(f"| {scale:g} | {label} | " + " | ".join(_cells(runs)) + " |")
        out.append("")
    return "\n".join(out)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        self.exit(2, f"{self.prog}: error: {message}\n")


def _positive(kind):
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: not a number") from None
        if not (value > 0 and math.isfinite(value)):
            raise argparse.ArgumentTypeError(f"{text!r}: must be > 0")
        return value

    return parse


def _delay(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: not an integer") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: must be >= 0")
    return value


def main(argv=None) -> int:
    ap = _Parser(prog="drive_scale.py", description=__doc__.splitlines()[0])
    ap.add_argument("--rates", nargs="*", type=_positive(float), default=list(RATES), metavar="HZ")
    ap.add_argument("--delays", nargs="+", type=_delay, default=[0, 1], metavar="PERIODS")
    ap.add_argument(
        "--delayed-rates",
        nargs="*",
        type=_positive(float),
        default=[r for r in RATES if r <= 1000],
        metavar="HZ",
        help="the rates of --rates a non-zero delay runs at (default <= 1 kHz: above, one period is << the lag)",
    )
    ap.add_argument("--scales", nargs="*", type=_positive(float), default=list(SCALES), metavar="S")
    ap.add_argument(
        "--rate-off",
        choices=("tuned_period", "tuned_latency"),
        default="tuned_period",
        help="the setting table (a)'s third column turns off (default tuned_period)",
    )
    ap.add_argument("--lag", type=float, default=LAG, metavar="S", help=f"current-loop lag [s] (default {LAG:g})")
    ap.add_argument("--seeds", type=_positive(int), default=3, metavar="N", help="seeds 1..N (default 3)")
    ap.add_argument("--workers", type=_positive(int), default=2, help="processes (default 2)")
    args = ap.parse_args(argv)
    if not (args.lag >= 0 and math.isfinite(args.lag)):
        ap.error(f"--lag {args.lag!r}: must be >= 0")
    if not args.rates and not args.scales:
        ap.error("--rates, --scales: both empty, nothing to run")
    import fricomp as fc

    for rate in args.rates:  # the C core owns the period's limits: ask it before any run
        try:
            fc.ControllerRuntime(make_controller("default", "rate", 1, 1.0), 1.0 / rate)
        except ValueError as err:
            ap.error(f"--rates {rate:g}: {err}")
    start = time.perf_counter()
    jobs = jobs_for(args)
    rows = ut.map_jobs(run_job, jobs, args.workers)
    wall = time.perf_counter() - start
    bad = [r for r in rows if not r["finite"]]
    if bad:
        print(f"drive_scale: non-finite velocity in {len(bad)} runs (first: {bad[0]})", file=sys.stderr)
        return 1
    print(render(rows, args))
    print(f"({len(rows)} runs in {wall:.0f} s on {args.workers} worker{'s' if args.workers > 1 else ''})")
    return 0


if __name__ == "__main__":
    if hasattr(os, "nice") and os.environ.get("USER_TABLE_NO_NICE") is None:
        os.nice(5)
    sys.exit(main())
