"""What a reference previewed by the loop's latency would give the default controller on the drives family.

An upper bound, not a controller: each case of ``fricomp montecarlo --family drives`` (seed, index) runs the
default neuro-fuzzy controller's commissioning and learning as the family does, reads the latency it
identified (``identification["latency"]``), and then scores a run in which the controller is given the
reference ``n = round(factor x latency / period)`` samples ahead, the true future one (no extrapolation
could do better on the family's references), while the stuck time, RMS and maximum error are measured
against the reference itself. PI and the fixed baselines are the family's own runs. Printed per factor: the
cases cutting PI's stuck time by 80 %, no worse than the best baseline, worse than PI by more than 5 %, and
the failing cases (index, neuro-fuzzy and PI stuck time [ms], n). docs/learning.md, tenth round, quotes it
for seed 1 case 134, whose PI oscillates.

    .venv/bin/python bench/preview_reference.py --seed 1 --factors 0 1 1.5    # about 35 s on 2 cores
"""

from __future__ import annotations

import argparse
import sys
from multiprocessing import Pool

import numpy as np

from fricomp import metrics, presets, protocol
from fricomp import montecarlo as mc

SEED = 1
FACTORS: list[float] = [0.0]
EXTRAPOLATE = False


def _minmod_slope(r: np.ndarray) -> np.ndarray:
    """The reference's slope per sample from its past only: the smaller of its last two steps when they agree
    in sign, else 0 (a step, a corner: no extrapolation)."""
    d1 = np.diff(r, prepend=r[0])
    d2 = np.concatenate([[0.0], d1[:-1]])
    return np.where(d1 * d2 > 0, np.sign(d1) * np.minimum(np.abs(d1), np.abs(d2)), 0.0)


def _case(index: int):
    p = mc.family_draw(SEED, index, "drives")
    controller = presets.neurofuzzy_controller(p["controller_seed"])
    period, c = presets.PERIOD, controller.commission
    evaluation, load = mc.family_reference(p)
    excite, learn = int(round(c.excite_time / period)), int(round(c.learn_time / period))
    runs = []
    for factor in FACTORS:
        sim = protocol.closed_loop(mc.family_plant(p), controller, mc.family_sensor(p), period)
        sim.run(np.concatenate([np.zeros(excite), np.resize(evaluation, learn)]))
        latency = sim.identification["latency"]
        n = int(round(factor * latency / period)) if np.isfinite(latency) else 0
        sim.restart()
        if EXTRAPOLATE:
            ahead = evaluation + n * _minmod_slope(evaluation)
        else:
            ahead = np.concatenate([evaluation, np.resize(evaluation, n)])[n : n + evaluation.size]
        r = sim.run(ahead, load)
        stuck = metrics.stuck_times(r.t, evaluation, r.velocity)
        e = evaluation - r.velocity
        runs.append((float(np.mean(stuck)) if stuck else 0.0, float(np.sqrt(np.mean(e**2))), float(np.abs(e).max()), n))
    fixed = {
        name: mc.family_case({"family": "drives", "seed": SEED, "case": index, "controller": name})
        for name in mc.FAMILY_CONTROLLERS[:-1]
    }
    return index, fixed, runs


def main(argv=None) -> int:
    global SEED, FACTORS, EXTRAPOLATE
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--only", type=int, nargs="+", metavar="I")
    ap.add_argument("--factors", type=float, nargs="+", default=[0.0, 1.0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument(
        "--extrapolate", action="store_true", help="the reference extrapolated from its last two steps, not the future"
    )
    args = ap.parse_args(argv)
    SEED, FACTORS, EXTRAPOLATE = args.seed, args.factors, args.extrapolate
    cases = args.only if args.only else list(range(args.cases))
    with Pool(args.workers) as pool:
        rows = pool.map(_case, cases)
    for j, factor in enumerate(FACTORS):
        cut = beat = worse = 0
        failing = []
        for index, fixed, runs in rows:
            stuck, rms, most, n = runs[j]
            pi = fixed["pi"]
            best = min(fixed[b]["stuck_time_per_crossing"] for b in mc.FAMILY_BASELINES)
            ok_cut = stuck <= (1 - mc.STUCK_CUT) * pi["stuck_time_per_crossing"]
            ok_best = stuck <= best
            bad = (
                stuck > (1 + mc.WORSE_MARGIN) * pi["stuck_time_per_crossing"]
                or rms > (1 + mc.WORSE_MARGIN) * pi["rms_error"]
                or most > (1 + mc.WORSE_MARGIN) * pi["max_error"]
            )
            cut, beat, worse = cut + ok_cut, beat + ok_best, worse + bad
            if not (ok_cut and ok_best) or bad:
                failing.append(
                    f"{index} ({1e3 * stuck:.1f} / {1e3 * pi['stuck_time_per_crossing']:.0f} ms, n {n}"
                    + (", worse than PI)" if bad else ")")
                )
        print(
            f"factor {factor:g}: cut {cut}, <= best {beat}, worse than PI {worse} of {len(rows)}; failing: "
            + (", ".join(failing) or "none")
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
