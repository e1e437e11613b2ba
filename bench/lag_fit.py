"""How well commissioning fits the actuator lag (identification["lag"]) over the drives family.

For each case of ``fricomp montecarlo --family drives`` (``montecarlo.family_draw``: the same plant, sensor
and controller seed), runs the default neuro-fuzzy controller through its excitation only (10 s) and
compares the lag it identified with the case's true first-order current-loop lag τ. Printed per sensor
class: for the cases with τ > 1 ms, the 10 / 50 / 90 % quantiles of identified / τ and the share found
as 0; for the cases with τ < 0.5 ms (no lag to speak of), the 90 % quantile and the largest lag found.
The lead on it is ``lag_lead`` × lag / period (docs/learning.md, eighth and ninth rounds).

    .venv/bin/python bench/lag_fit.py --seeds 1 2 3 4 5 6     # about 10 s on 2 cores
"""

from __future__ import annotations

import argparse
import math
import sys
from multiprocessing import Pool

import numpy as np

from fricomp import montecarlo as mc
from fricomp import presets, protocol

CLASSES = {
    "ideal sensor": lambda bits: bits == 0,
    "2^14-2^15 encoders": lambda bits: bits in (14, 15),
    "2^16-2^20 encoders": lambda bits: bits >= 16,
}


def identified(spec: tuple[int, int]) -> dict:
    """The true lag, the sensor and the identified lag of one family case."""
    seed, case = spec
    p = mc.family_draw(seed, case)
    controller = mc._family_controller("neurofuzzy", p["controller_seed"])
    sim = protocol.closed_loop(mc.family_plant(p), controller, mc.family_sensor(p), presets.PERIOD)
    sim.run(np.zeros(int(round((controller.commission.excite_time + 0.01) / presets.PERIOD))))
    ident = sim.identification or {}
    lag = ident.get("lag")
    return {
        "seed": seed,
        "case": case,
        "tau": p["torque_lag"],
        "bits": p["encoder_bits"],
        "lag": float(lag) if lag is not None and math.isfinite(lag) else None,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6])
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    specs = [(s, c) for s in args.seeds for c in range(args.cases)]
    with Pool(args.workers) as pool:
        rows = pool.map(identified, specs, chunksize=8)
    unfinished = [(r["seed"], r["case"]) for r in rows if r["lag"] is None]
    print("| sensor | cases | τ > 1 ms: identified / τ, 10 / 50 / 90 % | found 0 | τ < 0.5 ms: 90 % / largest [ms] |")
    print("|---|---:|---|---:|---|")
    for name, member in CLASSES.items():
        sub = [r for r in rows if member(r["bits"]) and r["lag"] is not None]
        lagged = np.array([r["lag"] / r["tau"] for r in sub if r["tau"] > 1e-3])
        lagless = np.array([r["lag"] for r in sub if r["tau"] < 0.5e-3])
        q = np.quantile(lagged, [0.1, 0.5, 0.9]) if lagged.size else [float("nan")] * 3
        small = f"{1e3 * np.quantile(lagless, 0.9):.2f} / {1e3 * lagless.max():.2f}" if lagless.size else "–"
        zero = 100 * float(np.mean(lagged == 0)) if lagged.size else float("nan")
        print(f"| {name} | {len(sub)} | {q[0]:.2f} / {q[1]:.2f} / {q[2]:.2f} | {zero:.0f} % | {small} |")
    if unfinished:
        print(f"\nstill exciting after its excitation time (a retried commissioning), left out: {unfinished}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
