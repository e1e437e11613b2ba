"""The default controller on motors drawn far wider than the drives family, simulated in plain numpy.

What a user gets who steps ``ControllerRuntime(presets.neurofuzzy_controller(seed))`` on a motor of
their own with nothing else done. The motor is ``bench/reversed_wiring.py``'s numpy one (wired right):
0.0143 x J kg·m², 0.9385 x B N·m·s/rad, Coulomb friction 0.3 N·m with a Stribeck peak to 0.45 N·m that
holds the shaft, a first-order torque lag and a delay of whole periods, read exactly or by an encoder
(the count difference over the 1 ms period) plus 2 mrad/s of noise. Per case, drawn from the case's
index: J x0.2-20 and B x0.05-10 (log-uniform), the sensor one of ideal, 2^12, 2^13, 2^14, 2^16, 2^18,
2^22 counts/rev, no lag or a lag of 0-15 ms (even odds), a delay of 0-5 periods. The drives family
stops at J x3, B x0.3-2, 2^14 counts, 5 ms and 2 periods.

Each case runs the Fig. 8 sine (1 rad/s, 0.25 Hz) for 60 s from rest under three controllers: the
default neuro-fuzzy one (it excites the plant for 10 s, ignoring the reference, learns for 20 s, then
compensates), the paper PI, and the PI retuned as that controller's commissioning retuned it (Kp, Ki x
its ``identification["pi_scale"]``). Scored on the true velocity over 40-60 s: RMS and maximum error,
stuck time per zero crossing (``fricomp.metrics``); a run whose torque sat at its limit for more than
1 s in all diverged, the family's rule. Printed: every case the neuro-fuzzy controller is worse than PI
or than the retuned PI by more than 5 % on a metric, or does not end in COMPENSATE, then the counts.

    .venv/bin/python bench/any_plant.py --cases 200        # about 6 min on 2 cores
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
from collections import Counter
from multiprocessing import Pool

import numpy as np

import fricomp as fc
from fricomp import metrics, presets
from fricomp import montecarlo as mc

_HERE = os.path.dirname(os.path.abspath(__file__))
if _HERE not in sys.path:  # bench/ is not a package; run as a script it is sys.path[0] already
    sys.path.append(_HERE)
from reversed_wiring import B0, J0, TS, Motor  # noqa: E402  (the numpy motor)

SENSORS = (0, 2**12, 2**13, 2**14, 2**16, 2**18, 2**22)
SAMPLES, SCORED = 60000, 40000  # 60 s in all, scored from 40 s
DIVERGED_TIME = 1.0  # s at the torque limit: the drives family's rule


def draw(i: int) -> dict:
    rng = np.random.default_rng([2026, int(i)])
    lag = float(rng.uniform(0, 0.015))
    return dict(
        inertia_factor=math.exp(rng.uniform(math.log(0.2), math.log(20))),
        damping_factor=math.exp(rng.uniform(math.log(0.05), math.log(10))),
        counts=int(SENSORS[rng.integers(len(SENSORS))]),
        lag=lag if rng.random() < 0.5 else 0.0,
        delay=int(rng.integers(0, 6)),
    )


def run(d: dict, controller, i: int) -> tuple[dict, fc.ControllerRuntime]:
    motor = Motor(J0 * d["inertia_factor"], B0 * d["damping_factor"], d["counts"], d["lag"], d["delay"], 1, seed=i)
    rt = fc.ControllerRuntime(controller, TS)
    t = np.arange(SAMPLES) * TS
    ref = np.sin(2 * np.pi * 0.25 * t)
    w, torque, measured = np.empty(SAMPLES), np.empty(SAMPLES), 0.0
    for k in range(SAMPLES):
        torque[k] = rt.step(reference=float(ref[k]), measured=measured)
        measured = motor.step(torque[k])
        w[k] = motor.w
    e = ref[SCORED:] - w[SCORED:]
    stuck = metrics.stuck_times(t[SCORED:], ref[SCORED:], w[SCORED:])
    limit = controller.pi.output_limit
    return dict(
        rms=float(np.sqrt(np.mean(e**2))),
        max=float(np.abs(e).max()),
        stuck=float(np.mean(stuck)) if stuck else 0.0,
        finite=bool(np.all(np.isfinite(torque))),
        diverged=bool(np.count_nonzero(np.abs(torque) >= 0.999 * limit) * TS > DIVERGED_TIME),
    ), rt


def worse(a: dict, b: dict) -> list[str]:
    return [m for m in ("stuck", "rms", "max") if a[m] > (1 + mc.WORSE_MARGIN) * b[m]]


def case(i: int) -> dict:
    d = draw(i)
    nf, rt = run(d, presets.neurofuzzy_controller(i + 1), i)
    scale = rt.identification.get("pi_scale", 1.0) if rt.phase == fc.Phase.COMPENSATE else 1.0
    scale = scale if np.isfinite(scale) and scale > 0 else 1.0
    pi0 = presets.paper_pi()
    pi, _ = run(d, fc.PIController(pi=pi0), i)
    retuned = pi
    if scale != 1.0:
        retuned, _ = run(d, fc.PIController(pi=dataclasses.replace(pi0, kp=pi0.kp * scale, ki=pi0.ki * scale)), i)
    return dict(
        i=i,
        draw=d,
        phase=rt.phase.name,
        reason=rt.commission_reason.name,
        scale=scale,
        nf=nf,
        pi=pi,
        retuned=retuned,
        worse=worse(nf, pi) if rt.phase == fc.Phase.COMPENSATE else [],
        worse_retuned=worse(nf, retuned) if rt.phase == fc.Phase.COMPENSATE else [],
    )


def describe(d: dict) -> str:
    sensor = f"2^{int(np.log2(d['counts']))}" if d["counts"] else "ideal"
    return (
        f"J×{d['inertia_factor']:.2f} B×{d['damping_factor']:.2f} {sensor} lag {1e3 * d['lag']:.1f} ms "
        f"delay {d['delay']}"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--only", type=int, nargs="+", metavar="I")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    indices = args.only if args.only else range(args.cases)
    with Pool(args.workers) as pool:
        rows = pool.map(case, indices, chunksize=1)
    for r in rows:
        if r["worse"] or r["worse_retuned"] or r["phase"] != "COMPENSATE":
            nf, pi, rt = r["nf"], r["pi"], r["retuned"]
            print(
                f"case {r['i']} ({describe(r['draw'])}): {r['phase']} ({r['reason']}); "
                f"NF / PI{' (diverged)' if pi['diverged'] else ''} / PI x{r['scale']:.2f}"
                f"{' (diverged)' if rt['diverged'] else ''}: stuck {1e3 * nf['stuck']:.1f} / {1e3 * pi['stuck']:.1f} / "
                f"{1e3 * rt['stuck']:.1f} ms, RMS {nf['rms']:.3f} / {pi['rms']:.3f} / {rt['rms']:.3f}, "
                f"max {nf['max']:.3f} / {pi['max']:.3f} / {rt['max']:.3f} rad/s"
                + (f"; worse than PI: {', '.join(r['worse'])}" if r["worse"] else "")
                + (f"; worse than PI x{r['scale']:.2f}: {', '.join(r['worse_retuned'])}" if r["worse_retuned"] else "")
            )
    n = len(rows)
    outcomes = Counter(f"{r['phase']} ({r['reason']})" for r in rows)
    w = [r for r in rows if r["worse"]]
    diverged = {who: sum(r[who]["diverged"] for r in rows) for who in ("nf", "pi", "retuned")}
    nonfinite = sum(not r["nf"]["finite"] for r in rows)
    cut = sum(r["nf"]["stuck"] <= 0.2 * r["pi"]["stuck"] for r in rows)
    print(
        f"{n} motors: " + ", ".join(f"{k} {v}" for k, v in outcomes.most_common()) + f"; non-finite torque in "
        f"{nonfinite}; neuro-fuzzy diverged in {diverged['nf']}, PI in {diverged['pi']}, the retuned PI in "
        f"{diverged['retuned']}"
    )
    misses = Counter(
        (f"2^{int(np.log2(r['draw']['counts']))}" if r["draw"]["counts"] else "ideal")
        + (", PI diverged" if r["pi"]["diverged"] else "")
        + ("" if r["phase"] == "COMPENSATE" else f", {r['reason']}")
        for r in rows
        if r["nf"]["stuck"] > 0.2 * r["pi"]["stuck"]
    )
    print(
        f"compensating and worse than PI by > 5 %: {len(w)} ({sum(r['pi']['diverged'] for r in w)} of them against a "
        f"PI that diverged); worse than the retuned PI: {sum(bool(r['worse_retuned']) for r in rows)}; stuck time "
        f"cut by >= 80 % against PI in {cut}/{n}; the misses: "
        + (", ".join(f"{k} {v}" for k, v in sorted(misses.items())) or "none")
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
