"""Beyond the drives family: the default neuro-fuzzy controller against PI on wider ranges.

The drives family (``fricomp montecarlo --family drives``) draws J x0.5-3, B x0.3-2,
friction x0.5-1.5, lag 0-5 ms, delay 0-2. This draw takes each case of the family
(same seed stream) and widens those axes to J x0.2-10, B x0.1-5, friction levels
x0.2-3, lag 0-10 ms, delay 0-4 periods, to look for failure modes the family does not
reach. Each case runs PI and ``presets.neurofuzzy_controller`` exactly as the family
does (``fricomp.protocol.run_case``); printed: every case where the neuro-fuzzy
controller is worse than PI by more than 5 % on RMS or maximum error, diverged
(``fricomp.bench.assess``), or did not end commissioning in COMPENSATE (with its reason),
then the count.

    .venv/bin/python bench/beyond_family.py --cases 300
    .venv/bin/python bench/beyond_family.py --only 38 --excite-dither 0.5   # one case, another dither
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from multiprocessing import Pool

import numpy as np

from fricomp import montecarlo as mc
from fricomp import protocol
from fricomp.bench import assess
from fricomp.montecarlo import _loguniform

MARGIN = mc.WORSE_MARGIN
WIDE_STREAM = 99
# the axes redrawn; every other axis is the family's own draw
WIDENED = ("inertia_factor", "damping_factor", "coulomb_factor", "breakaway_factor", "torque_lag", "delay")


def draw(seed: int, i: int) -> dict:
    """Case i of the family (seed), its plant axes widened (docs/learning.md quotes cases 91 and 95 of seed 7)."""
    p = mc.family_draw(seed, i, "drives")
    rng = np.random.default_rng([WIDE_STREAM, int(i)])  # the widened axes: the same for every --seed
    p["inertia_factor"] = _loguniform(rng, 0.2, 10.0)
    p["damping_factor"] = _loguniform(rng, 0.1, 5.0)
    p["coulomb_factor"] = float(rng.uniform(0.2, 3.0))
    p["breakaway_factor"] = float(rng.uniform(0.2, 3.0))
    p["torque_lag"] = float(rng.uniform(0.0, 0.010))
    p["delay"] = int(rng.integers(0, 5))
    return p


def _controller(name: str, seed: int, excite_dither: float | None):
    """The family's controller; the neuro-fuzzy one with another excitation dither if given."""
    controller = mc._family_controller(name, seed)
    if excite_dither is None or name != "neurofuzzy":
        return controller
    commission = dataclasses.replace(controller.commission, excite_dither=excite_dither)
    return dataclasses.replace(controller, commission=commission)


def _job(args):
    seed, i, name, excite_dither = args
    p = draw(seed, i)
    evaluation, load = mc.family_reference(p)
    case = protocol.run_case(
        _controller(name, p["controller_seed"], excite_dither),
        mc.family_plant(p),
        mc.family_sensor(p),
        "sine",
        evaluation=evaluation,
        load=load,
    )
    m = case.metrics
    return (i, name), {
        "rms": m["rms_error"],
        "max": m["max_error"],
        "stuck": m["stuck_time_per_crossing"],
        "phase": (case.commissioning or {}).get("phase"),
        "reason": (case.commissioning or {}).get("reason"),
        "gain": (case.commissioning or {}).get("identified_gain"),
        "failed": assess(case, 10.0, 0.001)["failed"],
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=300)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", type=int, nargs="+", metavar="I", help="only these case indices")
    ap.add_argument(
        "--excite-dither", type=float, metavar="N·m", help="the neuro-fuzzy controller's commissioning dither"
    )
    args = ap.parse_args(argv)
    cases = args.only if args.only else list(range(args.cases))
    jobs = [(args.seed, i, c, args.excite_dither) for i in cases for c in ("pi", "neurofuzzy")]
    if args.workers > 1:
        with Pool(args.workers) as pool:
            res = dict(pool.map(_job, jobs, chunksize=4))
    else:
        res = dict(map(_job, jobs))
    flagged = failed_commissioning = 0
    for i in cases:
        pi, nf = res[(i, "pi")], res[(i, "neurofuzzy")]
        rms, mx = nf["rms"] / pi["rms"], nf["max"] / pi["max"]
        flag = rms > 1 + MARGIN or mx > 1 + MARGIN or nf["failed"] or nf["phase"] != "COMPENSATE"
        flagged += flag
        failed_commissioning += nf["phase"] != "COMPENSATE"
        if flag or args.only:  # the cases asked for by --only are printed whether flagged or not
            phase = nf["phase"] if nf["phase"] == "COMPENSATE" else f"{nf['phase']} ({nf['reason']})"
            print(
                f"{i}: {mc.describe_case(draw(args.seed, i))} | {phase}, RMS x{rms:.2f}, max x{mx:.2f}, "
                f"stuck PI {1e3 * pi['stuck']:.0f} ms NF {1e3 * nf['stuck']:.0f} ms, diverged {nf['failed']}, "
                f"PI RMS {pi['rms']:.3f} rad/s, NF RMS {nf['rms']:.3f} rad/s, "
                f"identified gain {nf['gain']:.3g} (rad/s)/(N·m)"
            )
    print(
        f"{flagged} of {len(cases)} cases flagged ({failed_commissioning} not in COMPENSATE: "
        "the controller stays PI and raises Fault.IDENTIFICATION)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
