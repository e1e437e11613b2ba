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
from fricomp.system import PIController, Plant, Sensor, Simulation

PERIOD = presets.PERIOD
LEARN_TIME = protocol.LEARNING_TIME


def _plant(inertia=1.0, damping=1.0, friction=None, **extra):
    nominal = presets.paper_plant()
    kw = dict(inertia=nominal.inertia * inertia, damping=nominal.damping * damping,
              torque_limit=nominal.torque_limit, substeps=nominal.substeps,
              friction=presets.paper_friction() if friction is None else friction)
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
    return fr.Asymmetric(positive=fr.Stribeck(p.coulomb * (1 + ratio), p.breakaway * (1 + ratio), p.stribeck_velocity),
                         negative=fr.Stribeck(p.coulomb * (1 - ratio), p.breakaway * (1 - ratio), p.stribeck_velocity))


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
    "encoder 2^14 + load 0.15": ("encoder", lambda: _plant(), 2 ** 14, "sine", 0.15),
    "encoder 2^20 + load 0.15": ("encoder", lambda: _plant(), 2 ** 20, "sine", 0.15),
    "lag 2 ms": ("lag", lambda: _plant(torque_lag=0.002), None, "sine", 0.0),
    "lag 5 ms": ("lag", lambda: _plant(torque_lag=0.005), None, "sine", 0.0),
    "delay 1": ("lag", lambda: _plant(delay=1), None, "sine", 0.0),
    "delay 2 + lag 5 ms": ("lag", lambda: _plant(torque_lag=0.005, delay=2), None, "sine", 0.0),
    "heavy J3 + lag 5 ms, triangle": ("lag", lambda: _plant(3.0, 1.0, torque_lag=0.005), None, "triangle", 0.0),
}

SEMI = dict(rate_weight=0.015 * 0.044, rate_centre=0.01 * 0.044, rate_width=0.012 * 0.044)


def _nfn_rates(scale, terms=presets.PAPER_NFN_TERMS, sign_width=None, **extra):
    from fricomp.system import NFN
    if sign_width is not None:
        widths = [[2.0 / (n - 1) if n > 1 else 1.0] * n for n in terms]
        widths[2] = [sign_width] * terms[2]
        extra["widths"] = widths
    return NFN(terms=terms, **{k: v * scale for k, v in SEMI.items()}, **extra)


def _nf(law, scale, **nfn):
    return lambda s: presets.paper_neurofuzzy_controller(s, jacobian_floor_fraction=None, law=law,
                                                         nfn=_nfn_rates(scale, **nfn))


# name: (controller factory seed -> NeuroFuzzyController, gain source)
VARIANTS = {
    "paper": lambda s: presets.paper_neurofuzzy_controller(s),
    "default": lambda s: presets.neurofuzzy_controller(s),
    "fixedJ": lambda s: presets.paper_neurofuzzy_controller(s, jacobian_floor_fraction=None, jacobian_min=0.044,
                                                            jacobian_max=0.044),
    "sign": lambda s: presets.paper_neurofuzzy_controller(s, jacobian_floor_fraction=None, law="sign",
                                                          nfn=_nfn_rates(1.0)),
    "sign x3": lambda s: presets.paper_neurofuzzy_controller(s, jacobian_floor_fraction=None, law="sign",
                                                             nfn=_nfn_rates(3.0)),
    "normalised": lambda s: presets.paper_neurofuzzy_controller(s, jacobian_floor_fraction=None, law="normalised",
                                                                nfn=_nfn_rates(0.055)),
    "fel": lambda s: presets.paper_neurofuzzy_controller(s, jacobian_floor_fraction=None, law="feedback_error",
                                                         nfn=_nfn_rates(0.25)),
    "fel x4": lambda s: presets.paper_neurofuzzy_controller(s, jacobian_floor_fraction=None,
                                                            law="feedback_error", nfn=_nfn_rates(1.0)),
}

for _x in (0.25, 1.0, 4.0):
    VARIANTS[f"hybrid x{_x:g}"] = (lambda x: lambda s: presets.paper_neurofuzzy_controller(
        s, jacobian_floor_fraction=None, law="hybrid", nfn=_nfn_rates(x)))(_x)

for _law in ("sign", "fel", "hybrid"):
    for _x in (0.25, 0.5, 1.0, 2.0, 3.0):
        for _t in ((3, 3, 2), (3, 1, 2), (1, 1, 2)):
            VARIANTS[f"{_law} x{_x:g} {''.join(map(str, _t))}n"] = _nf(
                {"fel": "feedback_error"}.get(_law, _law), _x, terms=_t, sign_width=1.0)

BASELINES = ("coulomb_ff", "lugre_observer", "friedland_park")


def _load(n, level):
    if level == 0:
        return None
    out = np.zeros(n)
    out[n // 2:] = level
    return out


def run_case(name, variants, seed):
    cls, make_plant, counts, refname, load = CASES[name]
    plant = make_plant()
    if plant is None:
        return None
    sensor = (Sensor(noise_std=0.0, seed=seed) if counts is None else
              Sensor(kind="encoder", counts_per_rev=counts, noise_std=0.002, seed=seed))
    duration, gen = REFS[refname]
    evaluation = gen(duration)
    n_learn = int(round(LEARN_TIME / PERIOD))
    learning = np.resize(evaluation, n_learn)
    out = {"case": name, "class": cls, "seed": seed}

    def score(res):
        m = res.metrics("sine")
        bad = not np.all(np.isfinite(res.torque)) or bool(m["faults"] & 2)
        return {"stuck": m["stuck_time_per_crossing"], "rms": m["rms_error"], "max": m["max_error"], "bad": bad}

    out["pi"] = score(Simulation(plant, PIController(pi=presets.paper_pi()), sensor, PERIOD)
                      .run(evaluation, _load(evaluation.size, load)))
    for b in BASELINES:
        out[b] = score(Simulation(plant, make_controller(b, seed), sensor, PERIOD)
                       .run(evaluation, _load(evaluation.size, load)))
    for v in variants:
        ctrl = VARIANTS[v](seed)
        try:
            sim, pre = protocol.pretrained_simulation(ctrl, plant, sensor, PERIOD,
                                                      excitation=protocol.pretrain_reference(PERIOD, seed))
        except protocol.PretrainingError:
            out[v] = {"stuck": np.nan, "rms": np.nan, "max": np.nan, "bad": True}
            continue
        if ctrl.law != "indirect":
            params = sim.get_params()
            sim = Simulation(plant, ctrl.replace(gain=protocol.identified_jacobian(pre)), sensor, PERIOD)
            sim.set_params(params)
        sim.run(learning, _load(learning.size, load))
        sim.restart()
        out[v] = score(sim.run(evaluation, _load(evaluation.size, load)))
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
    ap.add_argument("--variants", nargs="+", default=["paper", "sign", "normalised", "fel"], choices=list(VARIANTS))
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    args = ap.parse_args(argv)
    rows = []
    head = "| case | seed | PI stuck [ms] | best fixed [ms] | " + " | ".join(
        f"{v} stuck/rms/max" for v in args.variants) + " |"
    print(head)
    print("|" + "---|" * (4 + len(args.variants)))
    for name in args.cases:
        for seed in args.seeds:
            row = run_case(name, args.variants, seed)
            if row is None:
                continue
            rows.append(row)
            best = min(row[b]["stuck"] for b in BASELINES)
            cells = []
            for v in args.variants:
                r, vd = row[v], verdict(row, v)
                flag = ("" if vd["cut80"] else "c") + ("" if vd["best"] else "b") + ("W" if vd["worse"] else "") + \
                       ("D" if vd["bad"] else "")
                cells.append(f"{1e3 * r['stuck']:.1f}/{r['rms']:.3f}/{r['max']:.2f} {flag}")
            print(f"| {name} | {seed} | {1e3 * row['pi']['stuck']:.0f} | {1e3 * best:.0f} | " + " | ".join(cells)
                  + " |", flush=True)
    print()
    print("| variant | cases | cut >= 80 % | <= best fixed | worse than PI > 5 % | diverged |")
    print("|---|---|---|---|---|---|")
    for v in args.variants:
        vs = [verdict(r, v) for r in rows]
        print(f"| {v} | {len(vs)} | {sum(x['cut80'] for x in vs)} | {sum(x['best'] for x in vs)} | "
              f"{sum(x['worse'] for x in vs)} | {sum(x['bad'] for x in vs)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
