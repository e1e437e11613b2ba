"""Ablation of the default neuro-fuzzy controller on the drives family (fricomp montecarlo --family drives).

Every case runs exactly as ``fricomp montecarlo --family drives`` runs it
(``montecarlo.family_case``: the same draw, protocol and divergence check), PI, the
three fixed baselines and the PI retuned by commissioning once, then each named variant
of the default preset (``presets.neurofuzzy_controller``, i.e. the C core's
fc_controller_recommended_config) in its place; the verdicts are
``montecarlo.family_verdicts``'s. Printed per variant: the counts of cases meeting each
target of issue 7 (cut >= 80 % against PI, stuck time <= the best fixed baseline, worse
than PI by > 5 % on stuck/RMS/max, diverged), how many of the cases worse than PI are
against a PI that diverged, and how many are worse than the retuned PI by > 5 %; with
``--show`` every failing case.

    nice .venv/bin/python bench/ablation_drives.py --seed 2 --cases 200 --variants default "rest 10 Kp after 20 ms"

Tune on one seed, report another: docs/learning.md chose on seed 2 and reports seed 1.
"""

from __future__ import annotations

import argparse
import sys
from multiprocessing import Pool

from fricomp import montecarlo as mc
from fricomp import presets
from fricomp.controllers import Commission

KP = presets.paper_pi().kp


def _v(**changes):
    return lambda seed: presets.neurofuzzy_controller(seed, **changes)


def _nfn(**changes):
    """The default NFN with some fields changed."""
    import dataclasses

    return dataclasses.replace(presets.neurofuzzy_controller(1).nfn, **changes)


# name: seed -> controller; each differs from the default only as named
VARIANTS = {
    "default": _v(),
    # the pace for a late loop (tuned_latency, 10 ms): none of the family's loops is that late, so off changes
    # nothing; a shorter one slows the learning on the family's lagged and delayed drives
    "tuned_latency off": _v(tuned_latency=0.0),
    "tuned_latency 5 ms": _v(tuned_latency=0.005),
    "tuned_latency 3 ms": _v(tuned_latency=0.003),
    # the viscous feedforward b * w_d (docs/learning.md): off is the previous default
    "no viscous feedforward (the previous default)": _v(viscous_rate=0.0),
    "no hold at rest (hold_deadband 0)": _v(hold_deadband=0.0),
    "direction sgn(w) against the reference too (the previous default)": _v(reference_direction=False),
    "hold_deadband 1e-3": _v(hold_deadband=1e-3),
    "hold_deadband 1e-4": _v(hold_deadband=1e-4),
    # the sixth round (docs/learning.md): a wait at every reversal, T2 = 0 while |w_d| is within the band
    "hold_deadband 0.02": _v(hold_deadband=0.02),
    "hold_deadband 0.04": _v(hold_deadband=0.04),
    "hold_deadband 0.08": _v(hold_deadband=0.08),
    "NFN centres and widths learned (the previous default)": _v(nfn=_nfn(rate_centre=2.2e-4, rate_width=2.64e-4)),
    # the second round's separate rules for breaking away / low speed, rerun with today's rest teaching
    "breakaway rules (1,1,4), rest input 2": _v(
        rest_sign_level=2.0,
        nfn=_nfn(terms=(1, 1, 4), centres=[[0.0], [0.0], [-2.0, -1.0, 1.0, 2.0]], widths=[[1.0], [1.0], [0.5] * 4]),
    ),
    "low-speed rules v 0.1 (1,1,4) w 1, rest input 2": _v(
        rest_sign_level=2.0,
        low_speed_velocity=0.1,
        nfn=_nfn(terms=(1, 1, 4), centres=[[0.0], [0.0], [-2.0, -1.0, 1.0, 2.0]], widths=[[1.0], [1.0], [1.0] * 4]),
    ),
    # the eighth round's lead on the identified actuator lag (docs/learning.md): off, and other fractions (the
    # ninth round measured them again on its fit of the lag)
    "no lag lead (the default before it)": _v(lag_lead=0.0),
    "lag lead 0.25": _v(lag_lead=0.25),
    "lag lead 0.35": _v(lag_lead=0.35),
    "lag lead 0.75": _v(lag_lead=0.75),
    "viscous rate 5e-5": _v(viscous_rate=5e-5),
    "viscous rate 2e-4": _v(viscous_rate=2e-4),
    "viscous rate 3e-4": _v(viscous_rate=3e-4),
    "viscous rate 1e-3": _v(viscous_rate=1e-3),
    "rest 10 Kp after 20 ms (the default before that)": _v(rest_gain=10 * KP, rest_samples=20),
    "rest 10 Kp after 20 ms, no retune": _v(
        rest_gain=10 * KP, rest_samples=20, commission=Commission(enable=True, retune_radius=0.0)
    ),
    "no retune": _v(commission=Commission(enable=True, retune_radius=0.0)),
    "rest 30 Kp after 20 ms": _v(rest_gain=30 * KP, rest_samples=20),
    "rest 50 Kp after 20 ms": _v(rest_gain=50 * KP, rest_samples=20),
    "rest 100 Kp after 20 ms": _v(rest_gain=100 * KP, rest_samples=20),
    "rest 200 Kp after 10 ms": _v(rest_gain=200 * KP, rest_samples=10),
    # the default's own rest settings, spelled out: for a core of another commit (docs/learning.md)
    "rest 100 Kp after 10 ms": _v(rest_gain=100 * KP, rest_samples=10),
    "rest 100 Kp after 5 ms": _v(rest_gain=100 * KP, rest_samples=5),
    "rest 100 Kp after 3 ms": _v(rest_gain=100 * KP, rest_samples=3),
    "rest 100 Kp after 40 ms": _v(rest_gain=100 * KP, rest_samples=40),
    "learning 60 s (rest 10 Kp after 20 ms)": _v(
        rest_gain=10 * KP, rest_samples=20, commission=Commission(enable=True, learn_time=60.0)
    ),
    "NFN rates x2 (rest 10 Kp after 20 ms)": _v(
        rest_gain=10 * KP,
        rest_samples=20,
        nfn=_nfn(
            rate_weight=2 * presets.DEFAULT_RATE_WEIGHT,
            rate_centre=2 * 2.2e-4,  # the default's centre and width rates when this was measured
            rate_width=2 * 2.64e-4,
        ),
    ),
    "at-rest dead band 0.05 rad/s (rest 10 Kp after 20 ms)": _v(rest_gain=10 * KP, rest_samples=20, sign_deadband=0.05),
    "breakaway rules (1,1,4), rest input 2 (rest 10 Kp after 20 ms)": _v(
        rest_gain=10 * KP,
        rest_samples=20,
        rest_sign_level=2.0,
        nfn=_nfn(terms=(1, 1, 4), centres=[[0.0], [0.0], [-2.0, -1.0, 1.0, 2.0]], widths=[[1.0], [1.0], [0.5] * 4]),
    ),
    "low-speed rules v 0.1 (1,1,4) w 1, rest input 2 (rest 10 Kp after 20 ms)": _v(
        rest_gain=10 * KP,
        rest_samples=20,
        rest_sign_level=2.0,
        low_speed_velocity=0.1,
        nfn=_nfn(terms=(1, 1, 4), centres=[[0.0], [0.0], [-2.0, -1.0, 1.0, 2.0]], widths=[[1.0], [1.0], [1.0] * 4]),
    ),
}

_family_controller = mc._family_controller


def _controller(name: str, seed: int):
    if name.startswith("variant:"):
        return VARIANTS[name[len("variant:") :]](seed)
    return _family_controller(name, seed)


mc._family_controller = _controller  # the sweep's own runner, with the variants as controllers


def _job(spec):
    return spec, mc.family_case(spec)


def _print_ratios(vs) -> None:
    """How close the cases come to "worse than PI": the tail of neuro-fuzzy / PI per metric."""
    import numpy as np

    for label, nf, pi in (("stuck", "nf_stuck", "pi_stuck"), ("RMS", "nf_rms", "pi_rms"), ("max", "nf_max", "pi_max")):
        pairs = [(x[nf] / x[pi], x["case"]) for x in vs if x[pi] and np.isfinite(x[nf])]
        r = np.array([p[0] for p in pairs])
        q = " / ".join(f"{v:.2f}" for v in np.quantile(r, [0.5, 0.9, 0.95, 0.99, 1.0]))
        top = ", ".join(f"{c} ({v:.2f})" for v, c in sorted(pairs, reverse=True)[:5])
        print(
            f"    {label} NF/PI: median / 90 / 95 / 99 % / max {q}; > 1: {int(np.sum(r > 1))}, "
            f"> {1 + mc.WORSE_MARGIN:.2f}: {int(np.sum(r > 1 + mc.WORSE_MARGIN))}; highest: {top}"
        )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=2, help="family seed (default 2: the tuning set)")
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--only", type=int, nargs="+", metavar="I", help="only these case indices")
    ap.add_argument("--variants", nargs="+", default=["default"], choices=list(VARIANTS), metavar="NAME")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--show", action="store_true", help="list every failing case per variant")
    ap.add_argument(
        "--ratios", action="store_true", help="per variant: quantiles of neuro-fuzzy / PI on stuck, RMS and max error"
    )
    args = ap.parse_args(argv)
    cases = args.only if args.only else range(args.cases)
    fixed = mc.FAMILY_CONTROLLERS[:-1]  # PI, the baselines and the PI retuned by commissioning
    specs = [
        {"family": "drives", "seed": args.seed, "case": i, "controller": c}
        for i in cases
        for c in list(fixed) + ["variant:" + v for v in args.variants]
    ]
    with Pool(args.workers) as pool:
        rows = pool.map(_job, specs, chunksize=1)
    print(
        "| variant | cases | cut >= 80 % | <= best fixed | worse than PI > 5 % | diverged | all targets "
        "| of the worse, PI diverged | worse than the retuned PI > 5 % |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    failing = {}
    for v in args.variants:
        mine = [
            ({**s, "controller": "neurofuzzy"} if s["controller"] == "variant:" + v else s, r)
            for s, r in rows
            if s["controller"] in fixed or s["controller"] == "variant:" + v
        ]
        vs = mc.family_verdicts(mine)
        print(
            f"| {v} | {len(vs)} | {sum(x['cut_ok'] for x in vs)} | {sum(x['beats_baselines'] for x in vs)} | "
            f"{sum(bool(x['worse_than_pi']) for x in vs)} | {sum(x['diverged'] for x in vs)} | "
            f"{sum(not x['failed'] for x in vs)} | "
            f"{sum(bool(x['worse_than_pi']) and 'pi' in x['baselines_diverged'] for x in vs)} | "
            f"{sum(bool(x['retuned']['worse']) for x in vs if 'retuned' in x)} |",
            flush=True,
        )
        failing[v] = [x for x in vs if x["failed"]]
        if args.ratios:
            _print_ratios(vs)
    if args.show:
        for v, xs in failing.items():
            print(f"\n{v}: {len(xs)} failing")
            for x in xs:
                print(
                    f"  case {x['case']} ({mc.describe_case(x['params'])}): PI {1e3 * x['pi_stuck']:.0f} ms, "
                    f"NF {1e3 * x['nf_stuck']:.1f} ms; {'; '.join(x['reasons'])}"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
