"""How long the default neuro-fuzzy controller drives a shaft that moves against its reference.

`reference_direction` (docs/learning.md): while the shaft moves against the reference, T2's
direction input is sgn(w_d) instead of sgn(w). This runs ``fricomp bench``'s neuro-fuzzy case
(the paper plant, each bench friction model, the preset's sensor, the protocol's 10 s of
commissioning and 20 s of learning, then the scored run) with the default and with the option
off (the default before it), and prints per friction model and reference: the scored samples
in which the shaft moved the wrong way (|w| > 0.01 rad/s against a reference outside the hold
band, i.e. |w_d| > 1 mrad/s) per seed, and the medians over the seeds of the maximum error,
the RMS error and the stuck time per crossing.

    .venv/bin/python bench/wrong_way.py [--seeds 1 2 3 4 5]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from fricomp import bench, presets, protocol

FRICTIONS = ("coulomb", "stribeck", "lugre", "dahl")
REFERENCES = ("triangle", "sine")
MOVING = 0.01  # rad/s: the stuck threshold of fricomp.metrics, here "the shaft moves"
HELD = 1e-3  # rad/s: the preset's hold band; within it the reference asks for no direction


def wrong_way_samples(result) -> int:
    w, wd = result.velocity, result.reference
    return int(np.count_nonzero((np.sign(w) != np.sign(wd)) & (np.abs(w) > MOVING) & (np.abs(wd) > HELD)))


def run(friction: str, kind: str, seed: int, reference_direction: bool) -> tuple[int, dict]:
    plant = presets.paper_plant(bench.make_friction(friction))
    controller = presets.neurofuzzy_controller(seed, reference_direction=reference_direction)
    case = protocol.run_case(controller, plant, presets.paper_sensor(seed=seed), kind, keep_signals=False)
    return wrong_way_samples(case.result), case.metrics


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    args = ap.parse_args(argv)
    start = time.perf_counter()
    print("| friction | reference | controller | wrong-way samples per seed [ms] | max error | RMS | stuck [ms] |")
    print("|---|---|---|---|---:|---:|---:|")
    for friction in FRICTIONS:
        for kind in REFERENCES:
            for label, on in (("default", True), ("reference_direction off", False)):
                runs = [run(friction, kind, s, on) for s in args.seeds]
                med = {k: float(np.median([m[k] for _, m in runs])) for k in ("max_error", "rms_error")}
                stuck = 1e3 * float(np.median([m["stuck_time_per_crossing"] for _, m in runs]))
                print(
                    f"| {friction} | {kind} | {label} | {', '.join(str(n) for n, _ in runs)} | "
                    f"{med['max_error']:.4f} | {med['rms_error']:.4f} | {stuck:.1f} |",
                    flush=True,
                )
    print(f"({time.perf_counter() - start:.0f} s; 1 ms a sample)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
