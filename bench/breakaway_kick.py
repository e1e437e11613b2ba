"""Where the drives family's cases worse than PI on the maximum error come from: the kick after a breakaway.

For each family seed (``fricomp montecarlo --family drives``, ``montecarlo.family_case``: the same
draw and protocol), runs PI and the default neuro-fuzzy controller on every case, takes the cases
whose neuro-fuzzy maximum error exceeds PI's by more than the family's margin (5 %), and reruns
them with their signals to print, per case:

* the reference, the loop's latency L = actuator lag + delay, the inertia J;
* the kick a breakaway at once would give through that latency, (F_s - F_c) L / J per direction
  [rad/s]: the Stribeck excess accelerating the shaft until a torque change can reach it;
* PI's and the neuro-fuzzy maximum error, where the latter occurs (s after the last zero crossing
  of the reference, or after the start of the scored run from rest), the shaft's direction there,
  and the learned level |T2| just before it against that direction's F_s and F_c.

A level above F_s adds (level - F_s) to the Stribeck excess; a level far above it is the viscous
share the level carries (docs/learning.md).

    nice .venv/bin/python bench/breakaway_kick.py --seeds 1 2 3 4 5 6     # about 1 min on 2 cores
    nice .venv/bin/python bench/breakaway_kick.py --seeds 1 2 3 4 5 6 --lag-lead 0   # before the lead

``--lag-lead`` runs the neuro-fuzzy controller with another ``lag_lead`` (the lead on the identified
actuator lag, docs/learning.md): 0 is the controller the fifth round measured.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from multiprocessing import Pool

import numpy as np

from fricomp import montecarlo as mc
from fricomp import presets, protocol

_family_controller = mc._family_controller
LAG_LEAD = None  # --lag-lead: the neuro-fuzzy controller's lag_lead instead of the default's


def _controller(name: str, seed: int):
    controller = _family_controller(name, seed)
    if LAG_LEAD is None or name != "neurofuzzy":
        return controller
    return dataclasses.replace(controller, lag_lead=LAG_LEAD)


def _job(spec):
    return spec, mc.family_case(spec)


def with_lag_lead(lag_lead: float | None) -> None:
    """Runs the cases below with the neuro-fuzzy controller's lag_lead set to this (None: the default)."""
    global LAG_LEAD
    LAG_LEAD = lag_lead
    mc._family_controller = _controller if lag_lead is not None else _family_controller


def worse_on_max(seed: int, cases: int, workers: int) -> list[int]:
    """Indices of the cases whose neuro-fuzzy maximum error is more than the margin above PI's."""
    specs = [
        {"family": "drives", "seed": seed, "case": i, "controller": c}
        for i in range(cases)
        for c in ("pi", "neurofuzzy")
    ]
    with Pool(workers) as pool:
        rows = pool.map(_job, specs, chunksize=4)
    return [v["case"] for v in mc.family_verdicts(rows) if "max" in v["worse_than_pi"]]


def anatomy(seed: int, case: int) -> dict:
    """The kick estimate and where the neuro-fuzzy maximum error happens, for one case."""
    p = mc.family_draw(seed, case)
    plant = mc.family_plant(p)
    evaluation, load = mc.family_reference(p)
    latency = p["torque_lag"] + p["delay"] * presets.PERIOD
    f = plant.friction
    out = {"seed": seed, "case": case, "reference": p["reference"], "latency": latency, "inertia": plant.inertia}
    out["kick"] = {
        d: (s.breakaway - s.coulomb) * latency / plant.inertia for d, s in (("+", f.positive), ("-", f.negative))
    }
    for name in ("pi", "neurofuzzy"):
        controller = mc._family_controller(name, p["controller_seed"])
        run = protocol.run_case(controller, plant, mc.family_sensor(p), "sine", evaluation=evaluation, load=load)
        out[name] = run.metrics["max_error"]
        if name == "neurofuzzy":
            r = run.result
            i = int(np.argmax(np.abs(r.reference - r.velocity)))
            nz = np.flatnonzero(np.sign(r.reference[: i + 1]))  # a crossing may pass through an exact 0
            flips = nz[1:][np.sign(r.reference[nz[1:]]) != np.sign(r.reference[nz[:-1]])]
            start = int(flips[-1]) if flips.size else 0
            side = "+" if r.velocity[i] > 0 else "-"
            s = f.positive if side == "+" else f.negative
            out["at"] = (i - start) * presets.PERIOD
            out["after"] = "crossing" if flips.size else "start"
            out["direction"] = side
            # the level T2 held while the kick built up: a few latencies before the maximum
            j = max(start, i - max(1, int(round(2 * latency / presets.PERIOD))))
            out["level"], out["breakaway"], out["coulomb"] = abs(float(r.t2[j])), s.breakaway, s.coulomb
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--lag-lead", type=float, metavar="F", help="the neuro-fuzzy controller's lag_lead (0: none)")
    args = ap.parse_args(argv)
    with_lag_lead(args.lag_lead)
    print(
        "| seed | case | reference | L [ms] | J [kg·m²] | kick + / − [rad/s] | PI max | NF max | NF/PI "
        "| NF max at [s] | level / F_s / F_c [N·m] |"
    )
    print("|---:|---:|---|---:|---:|---|---:|---:|---:|---|---|")
    for seed in args.seeds:
        for case in worse_on_max(seed, args.cases, args.workers):
            a = anatomy(seed, case)
            print(
                f"| {seed} | {case} | {a['reference']} | {1e3 * a['latency']:.1f} | {a['inertia']:.4f} "
                f"| {a['kick']['+']:.3f} / {a['kick']['-']:.3f} | {a['pi']:.3f} | {a['neurofuzzy']:.3f} "
                f"| {a['neurofuzzy'] / a['pi']:.2f} | {a['at']:.3f} after the {a['after']} ({a['direction']}) "
                f"| {a['level']:.2f} / {a['breakaway']:.2f} / {a['coulomb']:.2f} |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
