"""Two losses of the default neuro-fuzzy controller that docs/benchmark.md reports, and their measured causes.

docs/benchmark.md's honest account quotes these figures. Every run is
`fricomp bench`'s neuro-fuzzy case on the paper plant (the bench's friction models
and sensor, `presets.neurofuzzy_controller`, fricomp.protocol's 10 s of
self-commissioning then 20 s of learning on the scored reference's kind, then the
scored run from rest, learning still on), opened up so that a variant can change one
thing: how long it learns, on what, or what it learned.

1. **The triangle's maximum error** (``fricomp bench``: the default is worse than
   every baseline on the LuGre and Dahl triangles). Per friction model and controller:
   the maximum error, when it happens relative to the reference's zero crossing at
   t = 10 s, and the largest error within the reversal window (-0.1 s, +0.2 s around
   it). For the neuro-fuzzy controller, what happens there: its per-direction levels
   and viscous b, the first step of T2 at the reversal (the hold band or the switch
   of the direction input at rest), the step's size, the friction over the 10 ms after it
   (measured along the old direction of motion: > 0 means the friction is a stored
   bristle force that now pushes the shaft into the new direction), for how long up to
   the peak the friction pushes along the motion (F·w < 0 with |w| above the controller's sign
   dead band), and the shaft's speed at the peak; then the last change of T2 up to the peak (the one
   that sets the shaft off: the new level after the hold band) and the friction over the 10 ms after
   it. Then variants that change one thing (:data:`TRIANGLE_VARIANTS`): the hold band off, 200 s of
   learning, b set to the true B with the levels relearned, the levels set to ±F_c,
   ``reference_direction`` off.
2. **A 0.5 rad/s step after learning on the ±1 rad/s square wave** overshoots. Per
   variant: the learned b and levels before the scored run, the feedforward's excess
   at 0.5 rad/s (level + b·0.5 minus the steady torque the plant needs there, F(0.5)
   + B·0.5), and the overshoot of 0.5, 1 and 2 rad/s steps (:data:`STEP_VARIANTS`: longer
   learning on the same square wave, a learning phase of two amplitudes in either order,
   b set to B with the levels relearned or lowered by (B − b)·1 rad/s).

Several ``--seeds`` give the median (min–max); the timing is printed last.

    nice .venv/bin/python bench/bench_causes.py [--seeds 1 2 3 4 5] [--part triangle|step|both]
"""

from __future__ import annotations

import argparse
import copy
import time

import numpy as np

from fricomp import presets, protocol
from fricomp import reference as ref
from fricomp.bench import CONTROLLERS, make_controller, make_friction

PERIOD = presets.PERIOD
B = presets.paper_plant().damping  # the plant's linear damping, N·m·s/rad
FC = presets.paper_friction().coulomb  # every bench model's Coulomb level here, N·m
CROSSING = 10.0  # s: the scored triangle's zero crossing (1 rad/s, 0.05 Hz, 20 s, rising from 0)
WINDOW = (-0.1, 0.2)  # s around it: the reversal
FRICTIONS = ("coulomb", "stribeck", "lugre", "dahl")
# the step part's learning phases with two amplitudes, 10 s each (5 s a level), in either order
ONE_THEN_HALF = np.concatenate([ref.square(10.0, PERIOD, 1.0, 0.1), ref.square(10.0, PERIOD, 0.5, 0.1)])
HALF_THEN_ONE = np.concatenate([ref.square(10.0, PERIOD, 0.5, 0.1), ref.square(10.0, PERIOD, 1.0, 0.1)])


def _set(levels=None, lower_by=None, viscous=None):
    """A hook that changes what the controller learned: both levels to ±levels, or each |level| lowered
    by ``lower_by(b)``, and/or b to ``viscous``."""

    def hook(sim):
        p = copy.deepcopy(sim.get_params())
        w = p["nfn"]["weights"]
        b = p["commissioning"]["viscous"]
        if levels is not None:
            w = [float(np.sign(x)) * levels for x in w]
        if lower_by is not None:
            w = [x - float(np.sign(x)) * lower_by(b) for x in w]
        p["nfn"]["weights"] = w
        if viscous is not None:
            p["commissioning"]["viscous"] = viscous
        sim.set_params(p)

    return hook


# name: keywords of nf_run. "b = B": b set to the true damping after commissioning and learning, b's own
# learning off (viscous_rate = 0), then 20 s more of learning for the levels to settle on it.
TRIANGLE_VARIANTS = {
    "default": {},
    "no hold band": dict(changes=dict(hold_deadband=0.0)),
    "learning 200 s": dict(learn=200.0),
    "b = B, levels relearned 20 s": dict(changes=dict(viscous_rate=0.0), hook=_set(viscous=B), relearn=20.0),
    "levels set to ±F_c, frozen": dict(hook=_set(levels=FC), frozen=True),
    # the default before reference_direction: sgn(w), not sgn(w_d), while the shaft moves against the reference
    "reference_direction off": dict(changes=dict(reference_direction=False)),
}
B_LOWERED = "b = B, levels lowered by (B − b)·1 rad/s, frozen"
STEP_VARIANTS = {
    "default": {},
    "learning 60 s": dict(learn=60.0),
    "learning 200 s": dict(learn=200.0),
    "learning 600 s": dict(learn=600.0),
    "learning on ±1 then ±0.5 rad/s (20 s)": dict(learning=ONE_THEN_HALF),
    "learning on ±0.5 then ±1 rad/s (20 s)": dict(learning=HALF_THEN_ONE),
    "b = B, levels relearned 20 s": dict(changes=dict(viscous_rate=0.0), hook=_set(viscous=B), relearn=20.0),
    B_LOWERED: dict(hook=_set(lower_by=lambda b: (B - b) * 1.0, viscous=B), frozen=True),
}


def nf_run(friction, kind, seed, *, evaluation=None, learn=20.0, learning=None, changes=None, hook=None,
           relearn=0.0, frozen=False):  # fmt: skip
    """protocol.run_case's self-commissioning path for the default, with one thing changed.

    ``learn`` [s] of learning on ``learning`` (default: the kind's protocol.learning_reference, repeated)
    after the 10 s of commissioning; then ``hook(sim)`` and ``relearn`` [s] more of the same learning;
    then the scored run from rest (learning frozen if ``frozen``). Returns the scored Result and the
    params the controller had before it.
    """
    ctrl = presets.neurofuzzy_controller(seed, **(changes or {}))
    sim = protocol.closed_loop(
        presets.paper_plant(make_friction(friction)), ctrl, presets.paper_sensor(seed=seed), PERIOD
    )
    lr = protocol.learning_reference(kind, PERIOD) if learning is None else learning
    n_excite = int(round(ctrl.commission.excite_time / PERIOD))
    sim.run(np.concatenate([np.zeros(n_excite), np.resize(lr, int(round(learn / PERIOD)))]))
    if hook is not None:
        hook(sim)
    if relearn:
        sim.run(np.resize(lr, int(round(relearn / PERIOD))))
    learned = sim.get_params()
    sim.restart()
    if frozen:
        sim.set_learning(nfn=False, nni=False)
    res = sim.run(protocol.evaluation_reference(kind, PERIOD) if evaluation is None else evaluation)
    return res, learned


def _levels(params) -> tuple[float, float, float]:
    w = params["nfn"]["weights"]
    return float(w[0]), float(w[1]), float(params["commissioning"]["viscous"])


def peaks(res) -> dict:
    """Maximum |e| and when (relative to the crossing), and the maximum |e| within the reversal window."""
    e = np.abs(res.reference - res.velocity)
    k = int(np.argmax(e))
    win = (res.t >= CROSSING + WINDOW[0]) & (res.t <= CROSSING + WINDOW[1])
    return {"max": float(e[k]), "at": float(res.t[k] - CROSSING), "reversal": float(e[win].max())}


def reversal(res, deadband: float, step: float) -> dict:
    """What T2 and the friction do at the reversal of the scored triangle (the neuro-fuzzy controller).

    The first change of T2 in the window by more than ``step`` [N·m] from one sample to the next (the hold
    band, or the direction input switching at rest): its time relative to the crossing, w_d and w then;
    the peak |e| in the window, when, and w there; T2 just before that first change minus T2 at the peak
    (the step the shaft sees); the friction's mean over the 10 ms after the change along the old direction
    (the sign of T2 before it: > 0, the friction still holds the old direction's sign and pushes the shaft
    into the new one); and for how long, from the change to the peak, the friction pushes along the
    motion (F·w < 0 with |w| above ``deadband``, the controller's sign dead band). The same for the last
    change by more than ``step`` up to the peak, the one that sets the shaft off towards it ("lunge_*"):
    the first change and this one differ where T2 changes more than once (the hold band, then the new
    level; or, on Stribeck friction, the direction input flipping at rest before the crossing). And the
    largest |e| from the first change to the crossing ("before_crossing": a shaft that sets off into the
    new direction while the reference still asks for the old one).
    """
    t, t2, f, w = res.t, res.t2, res.friction, res.velocity
    win = np.flatnonzero((t >= CROSSING + WINDOW[0]) & (t <= CROSSING + WINDOW[1]))
    changes = win[1:][np.abs(np.diff(t2[win])) > step]
    k = int(changes[0])
    e = np.abs(res.reference - w)
    p = int(win[np.argmax(e[win])])
    j = int(changes[changes <= p][-1]) if np.any(changes <= p) else k
    old = float(np.sign(t2[k - 1]))
    ten = int(round(0.01 / PERIOD))
    span = np.arange(k, max(p, k) + 1)
    aiding = (f[span] * w[span] < 0) & (np.abs(w[span]) > deadband)
    return {
        "switch_at": float(t[k] - CROSSING),
        "wd_at_switch": float(res.reference[k]),
        "w_at_switch": float(w[k]),
        "t2_step": float(t2[k - 1] - t2[p]),
        "friction_old_direction": float(old * np.mean(f[k : k + ten])),
        "lunge_at": float(t[j] - CROSSING),
        "wd_at_lunge": float(res.reference[j]),
        "w_at_lunge": float(w[j]),
        "friction_after_lunge": float(old * np.mean(f[j : j + ten])),
        "before_crossing": float(e[k : int(np.searchsorted(t, CROSSING))].max(initial=0.0)),
        "aiding": float(np.count_nonzero(aiding) * PERIOD),
        "peak": float(e[p]),
        "peak_at": float(t[p] - CROSSING),
        "w_at_peak": float(w[p]),
    }


def cell(values, fmt: str = ".3g") -> str:
    a = np.asarray(values, float)
    if a.size == 1:
        return format(a[0], fmt)
    return f"{format(np.median(a), fmt)} ({format(a.min(), fmt)}–{format(a.max(), fmt)})"


def triangle_part(seeds) -> None:
    deadband = presets.neurofuzzy_controller(1).sign_deadband
    print("## The slow triangle: where each controller's maximum error happens\n")
    print("max |e| [rad/s], when [s after the zero crossing at 10 s]; max |e| within −0.1…+0.2 s of the crossing\n")
    print("| controller | " + " | ".join(FRICTIONS) + " |")
    print("|---|" + "---|" * len(FRICTIONS))
    for c in CONTROLLERS:
        row = []
        for fname in FRICTIONS:
            ps = []
            for s in seeds:
                if c == "neurofuzzy":
                    res, _ = nf_run(fname, "triangle", s)
                else:
                    plant = presets.paper_plant(make_friction(fname))
                    sensor = presets.paper_sensor(seed=s)
                    res = protocol.run_case(make_controller(c, s), plant, sensor, "triangle").result
                ps.append(peaks(res))
            row.append(
                f"{cell([p['max'] for p in ps])} at {cell([p['at'] for p in ps], '+.3f')}; "
                f"reversal {cell([p['reversal'] for p in ps])}"
            )
        print(f"| {c} | " + " | ".join(row) + " |", flush=True)

    print("\n## The neuro-fuzzy controller at the reversal (default)\n")
    keys = (
        ("levels −, + [N·m]", None),
        ("b [N·m·s/rad]", None),
        ("F_c + (B − b)·mean|w_d| [N·m]", None),
        ("first change of T2: when [s], w_d, w [rad/s]", None),
        ("T2 before the change minus T2 at the peak [N·m]", "t2_step"),
        ("friction over the 10 ms after the change, along the old direction [N·m]", "friction_old_direction"),
        ("friction pushing along the motion, change to peak [s]", "aiding"),
        ("last change of T2 up to the peak (sets the shaft off): when [s], w_d, w [rad/s]", None),
        ("friction over the 10 ms after that last change, along the old direction [N·m]", "friction_after_lunge"),
        ("peak |e| [rad/s], when [s], w there [rad/s]", None),
    )
    rows: dict[str, list[str]] = {k: [] for k, _ in keys}
    mean_speed = float(np.mean(np.abs(protocol.learning_reference("triangle", PERIOD))))
    for fname in FRICTIONS:
        rs, ls = [], []
        for s in seeds:
            res, learned = nf_run(fname, "triangle", s)
            ls.append(_levels(learned))
            rs.append(reversal(res, deadband, 0.5 * min(abs(ls[-1][0]), abs(ls[-1][1]))))
        neg, pos, b = (np.array(x) for x in zip(*ls, strict=True))
        coulomb = make_friction(fname).coulomb
        rows["levels −, + [N·m]"].append(f"{cell(neg)}, {cell(pos)}")
        rows["b [N·m·s/rad]"].append(cell(b))
        rows["F_c + (B − b)·mean|w_d| [N·m]"].append(cell(coulomb + (B - b) * mean_speed))
        rows["first change of T2: when [s], w_d, w [rad/s]"].append(
            f"{cell([r['switch_at'] for r in rs], '+.3f')}, {cell([r['wd_at_switch'] for r in rs], '+.4f')}, "
            f"{cell([r['w_at_switch'] for r in rs], '+.3f')}"
        )
        rows["last change of T2 up to the peak (sets the shaft off): when [s], w_d, w [rad/s]"].append(
            f"{cell([r['lunge_at'] for r in rs], '+.3f')}, {cell([r['wd_at_lunge'] for r in rs], '+.4f')}, "
            f"{cell([r['w_at_lunge'] for r in rs], '+.3f')}"
        )
        for k, key in keys:
            if key is not None:
                rows[k].append(cell([r[key] for r in rs]))
        rows["peak |e| [rad/s], when [s], w there [rad/s]"].append(
            f"{cell([r['peak'] for r in rs])}, {cell([r['peak_at'] for r in rs], '+.3f')}, "
            f"{cell([r['w_at_peak'] for r in rs], '+.3f')}"
        )
    print("| at the reversal | " + " | ".join(FRICTIONS) + " |")
    print("|---|" + "---|" * len(FRICTIONS))
    for k, _ in keys:
        print(f"| {k} | " + " | ".join(rows[k]) + " |")

    print(
        "\n## Variants: the triangle's max |e| [rad/s] and when [s after the crossing] (max |e| in the reversal"
        " window), the first change of T2 [s], max |e| from it to the crossing [rad/s],"
        " stuck time per crossing [s], |level| [N·m]\n"
    )
    print("| variant | " + " | ".join(FRICTIONS) + " |")
    print("|---|" + "---|" * len(FRICTIONS))
    for name, kw in TRIANGLE_VARIANTS.items():
        row = []
        for fname in FRICTIONS:
            ps, stuck, lv, sw, pre = [], [], [], [], []
            for s in seeds:
                res, learned = nf_run(fname, "triangle", s, **kw)
                ps.append(peaks(res))
                stuck.append(res.metrics("sine")["stuck_time_per_crossing"])
                lv.append(_levels(learned))
                rv = reversal(res, deadband, 0.5 * min(abs(lv[-1][0]), abs(lv[-1][1])))
                sw.append(rv["switch_at"])
                pre.append(rv["before_crossing"])
            row.append(
                f"{cell([p['max'] for p in ps])} at {cell([p['at'] for p in ps], '+.3f')} "
                f"({cell([p['reversal'] for p in ps])}), "
                f"change at {cell(sw, '+.3f')}, before the crossing {cell(pre)}, "
                f"stuck {cell(stuck)}, ±{cell([(abs(a) + abs(b)) / 2 for a, b, _ in lv])}"
            )
        print(f"| {name} | " + " | ".join(row) + " |", flush=True)


def step_part(seeds) -> None:
    amplitudes = (0.5, 1.0, 2.0)
    friction = make_friction("stribeck")
    need = friction.steady(0.5) + B * 0.5  # the steady torque at 0.5 rad/s
    print("\n## Steps of 0.5, 1 and 2 rad/s after learning on the step's ±1 rad/s square wave (Stribeck)\n")
    print(f"B = {B:.4g} N·m·s/rad; the plant needs F(0.5) + B·0.5 = {need:.3f} N·m at 0.5 rad/s\n")
    print(
        "| variant | learned b [N·m·s/rad] | levels −, + [N·m] | feedforward excess at 0.5 rad/s [N·m] | "
        + " | ".join(f"overshoot {a:g} rad/s [%]" for a in amplitudes)
        + " |"
    )
    print("|---|---:|---:|---:|" + "---:|" * len(amplitudes))
    for name, kw in STEP_VARIANTS.items():
        over = {a: [] for a in amplitudes}
        ls = []
        for s in seeds:
            for a in amplitudes:
                res, learned = nf_run("stribeck", "step", s, evaluation=ref.step(10.0, PERIOD, a), **kw)
                over[a].append(res.metrics("step")["overshoot"])
            ls.append(_levels(learned))
        neg, pos, b = (np.array(x) for x in zip(*ls, strict=True))
        excess = pos + b * 0.5 - need
        print(
            f"| {name} | {cell(b)} | {cell(neg)}, {cell(pos)} | {cell(excess, '+.3f')} | "
            + " | ".join(cell(over[a]) for a in amplitudes)
            + " |",
            flush=True,
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--part", choices=("triangle", "step", "both"), default="both")
    args = ap.parse_args()
    t0 = time.perf_counter()
    print(f"paper plant, seeds {' '.join(map(str, args.seeds))}\n")
    if args.part in ("triangle", "both"):
        triangle_part(args.seeds)
    if args.part in ("step", "both"):
        step_part(args.seeds)
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
