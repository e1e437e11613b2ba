"""Ablation of the NFN learning law on a small family of plants that are not the paper's.

Hand-built members of the issue-7 family (inertia, damping, friction level and
shape, asymmetry, encoder, load step, slow references; actuator lag and delay when
the plant has them), each run with PI, the three fixed baselines at their nominal
(paper-preset) parameters, and every learning-law variant. A neuro-fuzzy variant
runs the project protocol: NNI pre-training (10 s, 1 N·m dither), LEARN_TIME s of
online learning on the evaluation signal repeated, then the evaluation from rest
with learning on. Printed per case: stuck time per crossing, RMS and max error;
then per variant the counts against the issue's targets:

* cut80: stuck time per crossing cut >= 80 % against PI;
* <=best: no more stuck time than the best of Coulomb FF, LuGre observer, Friedland-Park;
* worse: worse than PI by > 5 % on stuck time, RMS or max error (target: 0);
* diverged: a non-finite signal or the compensator switched off (target: 0).

    nice .venv/bin/python bench/ablation_family.py [--seeds 1 2] [--variants paper sign ...] [--cases ...]
"""

from __future__ import annotations

import argparse
import inspect
import sys

import numpy as np

from fricomp import friction as fr
from fricomp import presets, protocol
from fricomp import reference as ref
from fricomp.bench import make_controller
from fricomp.controllers import PIController
from fricomp.plant import Plant, Sensor

PERIOD = presets.PERIOD
LEARN_TIME = protocol.LEARNING_TIME


def _plant(inertia=1.0, damping=1.0, friction=None, **extra):
    nominal = presets.paper_plant()
    kw = dict(
        inertia=nominal.inertia * inertia,
        damping=nominal.damping * damping,
        torque_limit=nominal.torque_limit,
        substeps=nominal.substeps,
        friction=presets.paper_friction() if friction is None else friction,
    )
    supported = inspect.signature(Plant).parameters
    for k, v in extra.items():
        if k not in supported:
            return None  # the plant feature is not in this build yet
        kw[k] = v
    return Plant(**kw)


def _stribeck(level=1.0, ws=1.0):
    p = presets.paper_friction()
    return fr.Stribeck(p.coulomb * level, p.breakaway * level, p.stribeck_velocity * ws, p.exponent)


def _asym(ratio):
    p = presets.paper_friction()
    return fr.Asymmetric(
        positive=fr.Stribeck(p.coulomb * (1 + ratio), p.breakaway * (1 + ratio), p.stribeck_velocity),
        negative=fr.Stribeck(p.coulomb * (1 - ratio), p.breakaway * (1 - ratio), p.stribeck_velocity),
    )


REFS = {  # name: (evaluation duration [s], generator)
    "sine": (8.0, lambda d: ref.sine(d, PERIOD, 1.0, 0.25)),
    "sine0.05": (20.0, lambda d: ref.sine(d, PERIOD, 1.0, 0.05)),
    "sine0.5": (8.0, lambda d: ref.sine(d, PERIOD, 1.0, 0.5)),
    "triangle": (20.0, lambda d: ref.triangle(d, PERIOD, 1.0, 0.05)),
}

# name: (class, plant factory, sensor kind/counts, reference, load step [N·m] at half the evaluation)
CASES = {
    "nominal": ("reference", lambda: _plant(), None, "sine", 0.0),
    "heavy J2.5 B0.5": ("inertia", lambda: _plant(2.5, 0.5), None, "sine", 0.0),
    "heavy J3 B2": ("inertia", lambda: _plant(3.0, 2.0), None, "sine", 0.0),
    "light J0.5 B0.3": ("inertia", lambda: _plant(0.5, 0.3), None, "sine", 0.0),
    "friction x1.5 ws x2": ("friction", lambda: _plant(friction=_stribeck(1.5, 2.0)), None, "sine", 0.0),
    "friction x0.5 ws x0.5": ("friction", lambda: _plant(friction=_stribeck(0.5, 0.5)), None, "sine", 0.0),
    "asymmetric +-30%": ("friction", lambda: _plant(friction=_asym(0.3)), None, "sine", 0.0),
    "triangle 0.05 Hz": ("reference", lambda: _plant(), None, "triangle", 0.0),
    "triangle heavy J2.5 B0.5": ("reference", lambda: _plant(2.5, 0.5), None, "triangle", 0.0),
    "sine 0.05 Hz": ("reference", lambda: _plant(), None, "sine0.05", 0.0),
    "sine 0.5 Hz": ("reference", lambda: _plant(), None, "sine0.5", 0.0),
    "encoder 2^14 + load 0.15": ("encoder", lambda: _plant(), 2**14, "sine", 0.15),
    "encoder 2^20 + load 0.15": ("encoder", lambda: _plant(), 2**20, "sine", 0.15),
    "lag 2 ms": ("lag", lambda: _plant(torque_lag=0.002), None, "sine", 0.0),
    "lag 5 ms": ("lag", lambda: _plant(torque_lag=0.005), None, "sine", 0.0),
    "delay 1": ("lag", lambda: _plant(delay=1), None, "sine", 0.0),
    "delay 2 + lag 5 ms": ("lag", lambda: _plant(torque_lag=0.005, delay=2), None, "sine", 0.0),
    "heavy J3 + lag 5 ms, triangle": ("lag", lambda: _plant(3.0, 1.0, torque_lag=0.005), None, "triangle", 0.0),
}


def _default(
    rate=1.0,
    sign_width=None,
    terms=presets.PAPER_NFN_TERMS,
    sign_centres=None,
    input_scale=(1, 1, 1),
    weight_limit=100.0,
    **changes,
):
    """The default preset (self-commissioning) with a (3, 3, 2) NFN of unit scales (the first default, before
    the grid (1, 1, 2) of scales 3 was chosen), rates scaled by ``rate``, and the other changes named."""
    changes.setdefault("rest_gain", 0.0)
    changes.setdefault("rest_samples", 0)
    return _variant(rate, sign_width, terms, sign_centres, input_scale, weight_limit, **changes)


def _variant(rate, sign_width, terms, sign_centres, input_scale, weight_limit, **changes):
    """The default preset (self-commissioning) with its NFN rates scaled by ``rate`` and other changes."""
    from fricomp.controllers import NFN

    sign_width = presets.DEFAULT_SIGN_WIDTH if sign_width is None else sign_width
    widths = [[2.0 / (n - 1) if n > 1 else 1.0] * n for n in terms]
    widths[2] = [sign_width] * terms[2]
    centres = None
    if sign_centres is not None:
        centres = [list(np.linspace(-1, 1, n)) if n > 1 else [0.0] for n in terms]
        centres[2] = list(sign_centres)
    nfn = NFN(
        terms=terms,
        widths=widths,
        centres=centres,
        input_scale=input_scale,
        weight_limit=weight_limit,
        rate_weight=presets.DEFAULT_RATE_WEIGHT * rate,
        rate_centre=ROUND_RATE_CENTRE * rate,
        rate_width=ROUND_RATE_WIDTH * rate,
    )
    return lambda s: presets.neurofuzzy_controller(s, nfn=nfn, **changes)


# the centre and width rates every row of this round was measured with (the default learned the terms'
# centres and widths then; it keeps them fixed since: docs/learning.md, third round)
ROUND_RATE_CENTRE, ROUND_RATE_WIDTH = 2.2e-4, 2.64e-4

# the paper's effective rate: eta times the Jacobian floor it runs at on the paper plant (0.8 x 0.055)
_PAPER_EFFECTIVE = 0.015 * 0.044 / presets.DEFAULT_RATE_WEIGHT
_NOMINAL_GAIN = 0.066  # the commissioning's identified gain on the paper plant [(rad/s)/(N·m)]

# name: seed -> controller. "paper" runs the protocol's external pre-training; the others commission
# themselves in C (fc_commission.h) and differ from the default preset only as named.
VARIANTS = {
    "paper": lambda s: presets.paper_neurofuzzy_controller(s),
    "paper law, commissioned": lambda s: presets.paper_neurofuzzy_controller(
        s, commission=presets.neurofuzzy_controller(s).commission
    ),
    "(b) sign": _default(_PAPER_EFFECTIVE, law="sign"),
    "(b) sign x3": _default(3 * _PAPER_EFFECTIVE, law="sign"),
    "(b) normalised": _default(_PAPER_EFFECTIVE * _NOMINAL_GAIN, law="normalised"),
    "(b) normalised x3": _default(3 * _PAPER_EFFECTIVE * _NOMINAL_GAIN, law="normalised"),
    "(c) feedback-error (3,3,2)": _default(law="feedback_error"),
    "default": lambda s: presets.neurofuzzy_controller(s),
    "default, rest teaching Kp e": lambda s: presets.neurofuzzy_controller(s, rest_gain=0.0),
    "default, feedback-error (T1 at rest too)": lambda s: presets.neurofuzzy_controller(s, law="feedback_error"),
    "(d) hybrid (3,3,2)": _default(),
    "(d) hybrid (3,3,2) x0.5": _default(0.5),
    "(d) hybrid (3,3,2) x2": _default(2.0),
    "(d) hybrid (3,3,2), sgn width 2 (paper layout)": _default(sign_width=2.0),
    "(d) hybrid (1,1,2), unit scales": _default(terms=(1, 1, 2)),
    "(d) hybrid (3,3,2), NLMS 0.5": _default(normalise=0.5),
    "(d) hybrid (3,3,2), dead band 0.015": _default(sign_deadband=0.015),
    "(d) hybrid (3,3,2), rest gain 3 Kp": _default(rest_gain=12.0),
    "(d) hybrid (3,3,2), rest gain 10 Kp": _default(rest_gain=40.0),
    "rest gain 3 Kp after 20 ms": _default(rest_gain=12.0, rest_samples=20),
    "rest gain 10 Kp after 20 ms": _default(rest_gain=40.0, rest_samples=20),
    "rest gain 10 Kp after 50 ms": _default(rest_gain=40.0, rest_samples=50),
    "default, NFN (1,1,2) x0.5": _default(0.5, terms=(1, 1, 2)),
    "(d) hybrid (1,1,2), e/I scale 3": _default(terms=(1, 1, 2), input_scale=(3, 3, 1)),
    "default, NFN (1,3,2)": _default(terms=(1, 3, 2)),
    "(1,1,2) e/I 3, rest 10 Kp after 20 ms": _default(
        terms=(1, 1, 2), input_scale=(3, 3, 1), rest_gain=40.0, rest_samples=20
    ),
    "(1,1,2) e/I 3, rest 10 Kp after 20 ms, |w| <= 2": _default(
        terms=(1, 1, 2), input_scale=(3, 3, 1), rest_gain=40.0, rest_samples=20, weight_limit=2.0
    ),
    "(1,1,2) e/I 3, x2": _default(2.0, terms=(1, 1, 2), input_scale=(3, 3, 1)),
    "(1,1,2) e/I 3, x0.5": _default(0.5, terms=(1, 1, 2), input_scale=(3, 3, 1)),
    "e scale 0.2": _default(input_scale=(0.2, 1, 1)),
    "(d) hybrid (3,3,2), e scale 0.1": _default(input_scale=(0.1, 1, 1)),
    "e scale 0.05": _default(input_scale=(0.05, 1, 1)),
    "e scale 0.1, I scale 0.3": _default(input_scale=(0.1, 0.3, 1)),
    "e scale 0.1, x2": _default(2.0, input_scale=(0.1, 1, 1)),
    "low-speed rules v0.1 (3,3,4)": _default(
        terms=(3, 3, 4), sign_centres=(-2, -1, 1, 2), sign_width=0.5, rest_sign_level=2.0, low_speed_velocity=0.1
    ),
    "low-speed rules v0.2 (3,3,4)": _default(
        terms=(3, 3, 4), sign_centres=(-2, -1, 1, 2), sign_width=0.5, rest_sign_level=2.0, low_speed_velocity=0.2
    ),
    "low-speed rules v0.2 (3,3,4) w0.7": _default(
        terms=(3, 3, 4), sign_centres=(-2, -1, 1, 2), sign_width=0.7, rest_sign_level=2.0, low_speed_velocity=0.2
    ),
    "low-speed rules v0.3 (3,3,4)": _default(
        terms=(3, 3, 4), sign_centres=(-2, -1, 1, 2), sign_width=0.5, rest_sign_level=2.0, low_speed_velocity=0.3
    ),
    "low-speed rules v0.2 (3,3,4) e0.1": _default(
        terms=(3, 3, 4),
        sign_centres=(-2, -1, 1, 2),
        sign_width=0.5,
        rest_sign_level=2.0,
        low_speed_velocity=0.2,
        input_scale=(0.1, 1, 1),
    ),
    "shared low-speed rules (3,3,4) w0.7 rest 1.5": _default(
        terms=(3, 3, 4), sign_centres=(-2, -1, 1, 2), sign_width=0.7, rest_sign_level=1.5, low_speed_velocity=0.1
    ),
    "shared low-speed rules (3,3,4) w1 rest 2": _default(
        terms=(3, 3, 4), sign_centres=(-2, -1, 1, 2), sign_width=1.0, rest_sign_level=2, low_speed_velocity=0.1
    ),
    "breakaway rules (3,3,4)": _default(
        terms=(3, 3, 4), sign_centres=(-2, -1, 1, 2), sign_width=0.5, rest_sign_level=2.0
    ),
    "breakaway rules (3,3,4) x2": _default(
        2.0, terms=(3, 3, 4), sign_centres=(-2, -1, 1, 2), sign_width=0.5, rest_sign_level=2.0
    ),
    "breakaway rules (3,1,4)": _default(
        terms=(3, 1, 4), sign_centres=(-2, -1, 1, 2), sign_width=0.5, rest_sign_level=2.0
    ),
}

BASELINES = ("coulomb_ff", "lugre_observer", "friedland_park")


def _load(n, level):
    if level == 0:
        return None
    out = np.zeros(n)
    out[n // 2 :] = level
    return out


def _score(ctrl, plant, sensor, evaluation, load):
    try:
        case = protocol.run_case(ctrl, plant, sensor, "sine", evaluation=evaluation, load=load, keep_signals=False)
    except protocol.PretrainingError:
        return {"stuck": np.nan, "rms": np.nan, "max": np.nan, "bad": True}
    m = case.metrics
    return {
        "stuck": m["stuck_time_per_crossing"],
        "rms": m["rms_error"],
        "max": m["max_error"],
        "bad": not np.all(np.isfinite(case.result.torque)) or bool(m["faults"] & 2),
    }


def run_case(name, variants, seed):
    """A hand-built case of CASES, every controller through protocol.run_case (None: no such plant feature)."""
    cls, make_plant, counts, refname, load = CASES[name]
    plant = make_plant()
    if plant is None:
        return None
    sensor = (
        Sensor(noise_std=0.0, seed=seed)
        if counts is None
        else Sensor(kind="encoder", counts_per_rev=counts, noise_std=0.002, seed=seed)
    )
    duration, gen = REFS[refname]
    evaluation = gen(duration)
    load_arr = _load(evaluation.size, load)
    out = {"case": name, "class": cls, "seed": seed}
    out["pi"] = _score(PIController(pi=presets.paper_pi()), plant, sensor, evaluation, load_arr)
    for b in BASELINES:
        out[b] = _score(make_controller(b, seed), plant, sensor, evaluation, load_arr)
    for v in variants:
        out[v] = _score(VARIANTS[v](seed), plant, sensor, evaluation, load_arr)
    return out


def run_family_case(i, variants, seed=1):
    """Case ``i`` of ``fricomp montecarlo --family drives --seed seed``, every controller through protocol.run_case."""
    from fricomp import montecarlo as mc

    p = mc.family_draw(seed, i)
    plant, evaluation_load = mc.family_plant(p), mc.family_reference(p)
    evaluation, load = evaluation_load
    out = {"case": f"family {seed}/{i}", "class": mc._reference_class(p), "seed": p["controller_seed"], "params": p}

    def score(ctrl):
        return _score(ctrl, plant, mc.family_sensor(p), evaluation, load)

    out["pi"] = score(PIController(pi=presets.paper_pi()))
    for b in BASELINES:
        out[b] = score(make_controller(b, p["controller_seed"]))
    for v in variants:
        out[v] = score(VARIANTS[v](p["controller_seed"]))
    return out


def verdict(row, v):
    pi, nf = row["pi"], row[v]
    best = min(row[b]["stuck"] for b in BASELINES)
    cut = 1 - nf["stuck"] / pi["stuck"] if pi["stuck"] > 0 else (1.0 if nf["stuck"] == 0 else -np.inf)
    worse = any(nf[k] > 1.05 * pi[k] + 1e-12 for k in ("stuck", "rms", "max")) or not np.isfinite(nf["rms"])
    return {"cut": cut, "cut80": cut >= 0.8, "best": nf["stuck"] <= best + 1e-12, "worse": worse, "bad": nf["bad"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument(
        "--variants",
        nargs="+",
        default=["paper", "default"],
        choices=list(VARIANTS),
        metavar="NAME",
        help="of: " + "; ".join(VARIANTS),
    )
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument(
        "--family",
        type=int,
        default=0,
        metavar="N",
        help="instead: the first N cases of fricomp montecarlo --family drives --seed 1",
    )
    ap.add_argument("--only", type=int, nargs="+", metavar="I", help="with --family: only these case indices")
    ap.add_argument("--quiet", action="store_true", help="only the summary (and the failing rows)")
    args = ap.parse_args(argv)
    rows = []
    head = (
        "| case | seed | PI stuck [ms] | best fixed [ms] | "
        + " | ".join(f"{v} stuck/rms/max" for v in args.variants)
        + " |"
    )
    print(head)
    print("|" + "---|" * (4 + len(args.variants)))
    picked = args.only if args.only else range(args.family)
    jobs = (
        [(run_family_case, i, None) for i in picked]
        if args.family or args.only
        else [(run_case, name, seed) for name in args.cases for seed in args.seeds]
    )
    for fn, a, b in jobs:
        row = fn(a, args.variants) if b is None else fn(a, args.variants, b)
        if row is not None:
            rows.append(row)
            best = min(row[b]["stuck"] for b in BASELINES)
            cells, failing = [], False
            for v in args.variants:
                r, vd = row[v], verdict(row, v)
                flag = (
                    ("" if vd["cut80"] else "c")
                    + ("" if vd["best"] else "b")
                    + ("W" if vd["worse"] else "")
                    + ("D" if vd["bad"] else "")
                )
                failing |= bool(flag)
                cells.append(f"{1e3 * r['stuck']:.1f}/{r['rms']:.3f}/{r['max']:.2f} {flag}")
            if failing or not args.quiet:
                print(
                    f"| {row['case']} {row['class']} | {row['seed']} | {1e3 * row['pi']['stuck']:.0f} | "
                    f"{1e3 * best:.0f} | " + " | ".join(cells) + " |",
                    flush=True,
                )
    print()
    print("| variant | cases | cut >= 80 % | <= best fixed | worse than PI > 5 % | diverged | all targets |")
    print("|---|---|---|---|---|---|---|")
    for v in args.variants:
        vs = [verdict(r, v) for r in rows]
        ok = sum(x["cut80"] and x["best"] and not x["worse"] and not x["bad"] for x in vs)
        print(
            f"| {v} | {len(vs)} | {sum(x['cut80'] for x in vs)} | {sum(x['best'] for x in vs)} | "
            f"{sum(x['worse'] for x in vs)} | {sum(x['bad'] for x in vs)} | {ok} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
