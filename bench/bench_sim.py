"""Benchmark: simulated seconds per wall-clock second of the whole closed loop in C.

The paper scenario at the project preset: 1 kHz control, J = 0.0143, B = 0.9385,
Stribeck friction (F_c = 0.3, F_s = 0.5 N·m, w_s = 0.05 rad/s) with stiction,
10 RK4 sub-steps per period, ideal sensor; two references (SCENARIOS): the step
of Figs. 5-6 and the sine of Fig. 8. Each run
simulates SIM_SECONDS from rest through ``Simulation.run`` (one call into C, so
the figure includes the NumPy/cffi wrapping but no per-sample Python). The
median of REPEATS runs is reported, on one CPU core (the process is pinned to
one when the OS allows it).

Controllers: the PI alone, and the neuro-fuzzy controller with both networks
learning online (the configuration's defaults), if it builds.

    .venv/bin/python bench/bench_sim.py [--repeats 7] [--seconds 20]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

import fricomp as fc
from fricomp import presets

PERIOD = 0.001


def _current_cpu() -> int:
    """The CPU this process runs on now (field 39 of /proc/self/stat), so that two
    benchmarks started together are not both pinned to CPU 0."""
    with open("/proc/self/stat") as fh:
        return int(fh.read().rsplit(")", 1)[1].split()[36])


def pin_to_one_core() -> str:
    try:
        allowed = os.sched_getaffinity(0)
        try:
            cpu = _current_cpu()
        except (OSError, ValueError, IndexError):
            cpu = min(allowed)
        cpu = cpu if cpu in allowed else min(allowed)
        os.sched_setaffinity(0, {cpu})
        return f"pinned to CPU {cpu}"
    except (AttributeError, OSError):  # not Linux, or not allowed
        return "not pinned"


def paper_plant() -> fc.Plant:
    friction = fc.friction.Stribeck(coulomb=0.3, breakaway=0.5, stribeck_velocity=0.05, exponent=2.0)
    return fc.Plant(inertia=0.0143, damping=0.9385, torque_limit=10.0, substeps=10, friction=friction)


SCENARIOS = {
    # Figs. 5-6: a 1 rad/s step from rest; after the first milliseconds the shaft moves
    # faster than the Stribeck region, where the plant has an exact solution
    "step (Figs. 5-6)": lambda t: np.ones_like(t),
    # Fig. 8: the 0.25 Hz, 1 rad/s sine; every zero crossing goes through the
    # Stribeck region, integrated with 10 RK4 sub-steps and stick/slip events
    "sine (Fig. 8)": lambda t: np.sin(2 * np.pi * 0.25 * t),
}


def reference(seconds: float, scenario: str) -> np.ndarray:
    t = np.arange(int(round(seconds / PERIOD))) * PERIOD
    return SCENARIOS[scenario](t)


def measure(controller: fc.Controller, seconds: float, repeats: int, scenario: str) -> list[float]:
    """Simulated seconds per wall second of each repeat (learning starts afresh each time)."""
    sim = fc.Simulation(paper_plant(), controller, period=PERIOD)
    ref = reference(seconds, scenario)
    rates = []
    for _ in range(repeats):
        sim.reset()
        start = time.perf_counter()
        sim.run(ref)
        rates.append(seconds / (time.perf_counter() - start))
    return rates


def report(name: str, rates: list[float]) -> str:
    median = statistics.median(rates)
    per_sample_us = 1e6 * PERIOD / median
    return (
        f"{name:40s} {median:10.0f} x real time  ({per_sample_us:5.2f} µs per 1 ms sample; "
        f"range {min(rates):.0f}-{max(rates):.0f}, {len(rates)} repeats)"
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=7, help="runs per controller (median reported), >= 5")
    parser.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per run")
    args = parser.parse_args(argv)
    print(
        f"bench_sim: {args.seconds:g} s simulated per run, 1 kHz, Stribeck, 10 sub-steps; "
        f"{pin_to_one_core()}; {platform.python_implementation()} {platform.python_version()}, "
        f"{platform.machine()}, fc_real_t of {fc._c.lib.fc_real_size()} bytes"
    )
    for scenario in SCENARIOS:
        print(report(f"{scenario}, PI", measure(fc.PIController(), args.seconds, args.repeats, scenario)))
        try:
            # the preset with a fixed floor: the protocol would set it from pre-training
            nf = presets.neurofuzzy_controller(1, jacobian_min=0.045)
            rates = measure(nf, args.seconds, args.repeats, scenario)
        except Exception as exc:  # report, do not hide, a controller that does not build
            print(f"{scenario + ', neuro-fuzzy':32s} not run: {type(exc).__name__}: {exc}")
        else:
            print(report(f"{scenario}, neuro-fuzzy learning", rates))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
