"""Benchmark: what building a simulation or a controller runtime costs in Python.

Every ``Simulation(...)`` and ``ControllerRuntime(...)`` copies the configuration
objects into the C core's structs (fricomp.marshal: one table per struct) and lets the C
core validate them; sweeps, Monte Carlo studies and gym episodes build thousands. This
prints the median time of one construction (no run) for the PI and the paper's
neuro-fuzzy controller, and of ``Controller.c_config`` alone, over REPEATS batches.
Only public API is used, so the same script measures an older fricomp.

    .venv/bin/python bench/bench_marshal.py [--repeats 7] [--number 300]
"""

from __future__ import annotations

import argparse
import statistics
import time

import fricomp as fc
from fricomp import presets


def _median_us(make, number: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            make()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times) * 1e6


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--number", type=int, default=300)
    args = ap.parse_args(argv)
    plant = presets.paper_plant()
    sensor = presets.paper_sensor()
    cases = {
        "pi": fc.PIController(pi=presets.paper_pi()),
        "neurofuzzy (paper)": presets.paper_neurofuzzy_controller(1),
    }
    print(f"fricomp {fc.__version__}: median of {args.repeats} x {args.number} constructions, microseconds each")
    for name, controller in cases.items():
        sim = _median_us(lambda c=controller: fc.Simulation(plant, c, sensor), args.number, args.repeats)
        rt = _median_us(lambda c=controller: fc.ControllerRuntime(c, 0.001), args.number, args.repeats)
        cfg = _median_us(lambda c=controller: c.c_config(0.001), args.number, args.repeats)
        print(f"  {name:20s} Simulation {sim:7.1f} us   ControllerRuntime {rt:7.1f} us   c_config {cfg:7.1f} us")


if __name__ == "__main__":
    main()
