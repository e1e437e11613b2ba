"""Where the default neuro-fuzzy controller's gains come from, on the bench's paper preset.

docs/benchmark.md's "Where each controller wins and loses (honest account)" quotes
these figures. Each variant runs exactly `fricomp bench`'s neuro-fuzzy case (paper
plant and friction, the bench's sensor with 0.002 rad/s noise, fricomp.protocol's
phases and metrics) on the sine, the slow triangle and the step:

* ``default``: ``presets.neurofuzzy_controller`` (the `fricomp bench` row);
* ``frozen``: the same, but learning (NFN levels and the viscous b) switched off
  for the scored run: what the commissioning and learning phases left behind,
  without the adaptation that goes on while it is scored;
* ``no viscous``: ``viscous_rate=0`` (no learned feedforward b·w_d);
* ``no viscous, frozen``: both;
* ``no hold band``: ``hold_deadband=0``;
* ``paper``: ``presets.paper_neurofuzzy_controller`` (the paper's learning law,
  NFN (3, 3, 2), with the protocol's 10 s NNI pre-training and 20 s learning);
* ``PI, no friction``: the bench's PI on the paper plant without friction: the
  oracle's bound (exact cancellation of friction leaves the PI's own lag);
* ``PI, no friction, B = 0``: the same plant without its damping B either: what
  exact cancellation of friction *and* of the linear damping B·w would leave.

Printed: a Markdown table with the metrics of the bench's comparison table, the
learned viscous coefficient b [N·m·s/rad] after the sine case (the true damping is
B = 0.9385); then steps of other amplitudes than the learning phase's ±1 rad/s
square wave (``--step-amplitudes``, learning phase unchanged), for the default,
``no viscous``, ``paper`` and the bench's PI and oracle; with ``--frictions``, the
triangle stuck time on other friction models. Several ``--seeds`` give the median
(min–max).

    nice .venv/bin/python bench/bench_account.py [--seeds 1 2 3] [--frictions stribeck coulomb ...]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fricomp import friction as fr
from fricomp import presets, protocol
from fricomp import reference as ref
from fricomp.bench import make_controller, make_friction
from fricomp.controllers import PIController

VARIANTS = {  # name: (controller factory(seed), learning frozen in the scored run)
    "default": (lambda s: presets.neurofuzzy_controller(s), False),
    "frozen": (lambda s: presets.neurofuzzy_controller(s), True),
    "no viscous": (lambda s: presets.neurofuzzy_controller(s, viscous_rate=0.0), False),
    "no viscous, frozen": (lambda s: presets.neurofuzzy_controller(s, viscous_rate=0.0), True),
    "no hold band": (lambda s: presets.neurofuzzy_controller(s, hold_deadband=0.0), False),
    "paper": (lambda s: presets.paper_neurofuzzy_controller(s), False),
    "PI, no friction": (lambda s: PIController(pi=presets.paper_pi()), False),
    "PI, no friction, B = 0": (lambda s: PIController(pi=presets.paper_pi()), False),
}
# the reference rows' plants: (friction, damping) instead of the bench's
PLANTS = {"PI, no friction": (fr.Coulomb(coulomb=0.0), None), "PI, no friction, B = 0": (fr.Coulomb(coulomb=0.0), 0.0)}
COLUMNS = (  # (reference, metric, header)
    ("sine", "rms_error", "sine RMS [rad/s]"),
    ("sine", "max_error", "sine max [rad/s]"),
    ("sine", "stuck_time_per_crossing", "sine stuck [s]"),
    ("triangle", "rms_error", "triangle RMS [rad/s]"),
    ("triangle", "stuck_time_per_crossing", "triangle stuck [s]"),
    ("step", "rms_error", "step RMS [rad/s]"),
    ("step", "settling_time", "step settling 2 % [s]"),
    ("step", "overshoot", "step overshoot [%]"),
)


def _learned(params) -> dict:
    """The commissioning section of a params dict, with ``levels``: the NFN weights of a two-rule NFN."""
    params = params or {}
    out = dict(params.get("commissioning", {}))
    weights = params.get("nfn", {}).get("weights", [])
    if len(weights) == 2:  # the default's (1, 1, 2): one learned level per direction
        out["levels"] = weights
    return out


def run(controller, friction, kind: str, seed: int, frozen: bool, damping=None) -> tuple[dict, dict]:
    """One bench case; ``frozen``: protocol.run_case's self-commissioning path with learning off when scored.

    ``friction``: a bench model's name or a model; ``damping``: instead of the plant's B.
    Returns the metrics and what the controller ends with (:func:`_learned`: b as ``viscous``,
    the PI gains in force as ``pi_kp``, ``pi_ki``, ``levels``; empty for no neuro-fuzzy one).
    """
    plant = presets.paper_plant(make_friction(friction) if isinstance(friction, str) else friction)
    if damping is not None:
        plant = plant.replace(damping=damping)
    sensor = presets.paper_sensor(seed=seed)
    if not frozen:
        case = protocol.run_case(controller, plant, sensor, kind, keep_signals=False)
        return case.metrics, _learned(case.params)
    if not protocol.commissions(controller):
        raise ValueError("frozen: only for a self-commissioning controller")
    c = controller.commission
    n_excite, n_learn = (int(round(x / presets.PERIOD)) for x in (c.excite_time, c.learn_time))
    learning = protocol.learning_reference(kind, presets.PERIOD)
    sim = protocol.closed_loop(plant, controller, sensor, presets.PERIOD)
    sim.run(np.concatenate([np.zeros(n_excite), np.resize(learning, n_learn)]))
    sim.restart()
    sim.set_learning(nfn=False, nni=False)
    res = sim.run(protocol.evaluation_reference(kind, presets.PERIOD))
    return res.metrics("step" if kind == "step" else "sine"), _learned(sim.get_params())


def step_case(controller, amplitude: float, seed: int) -> dict:
    """The bench's step case with a step of ``amplitude`` scored, the learning phase left as it is."""
    case = protocol.run_case(
        controller,
        presets.paper_plant(make_friction("stribeck")),
        presets.paper_sensor(seed=seed),
        "step",
        evaluation=ref.step(10.0, presets.PERIOD, amplitude),
        learning=protocol.learning_reference("step", presets.PERIOD),
        keep_signals=False,
    )
    return case.metrics


def cell(values) -> str:
    a = np.asarray(values, float)
    if a.size == 1:
        return f"{a[0]:.3g}"
    return f"{np.median(a):.3g} ({a.min():.3g}–{a.max():.3g})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--step-amplitudes", type=float, nargs="*", default=[0.5, 2.0], help="[rad/s]; none: skip")
    ap.add_argument("--frictions", nargs="+", default=[], help="also the triangle stuck time on these models")
    args = ap.parse_args()
    t0 = time.perf_counter()
    print(f"paper preset (Stribeck), seeds {' '.join(map(str, args.seeds))}\n")
    print(
        "| variant | "
        + " | ".join(h for _, _, h in COLUMNS)
        + " | learned b (sine) | learned levels -, + (sine) | Kp, Ki in force |"
    )
    print("|---|" + "---:|" * (len(COLUMNS) + 3))
    for name in args.variants:
        factory, frozen = VARIANTS[name]
        friction, damping = PLANTS.get(name, ("stribeck", None))
        values: dict[tuple[str, str], list[float]] = {}
        visc, neg, pos, gains = [], [], [], set()
        for seed in args.seeds:
            for kind in ("sine", "triangle", "step"):
                m, com = run(factory(seed), friction, kind, seed, frozen, damping)
                for k, v in m.items():
                    values.setdefault((kind, k), []).append(v)
                if kind == "sine":
                    visc.append(com.get("viscous", 0.0))
                    if "levels" in com:
                        neg.append(com["levels"][0])
                        pos.append(com["levels"][1])
                pi = factory(seed).pi
                gains.add((com.get("pi_kp", pi.kp), com.get("pi_ki", pi.ki)))
        kpki = "; ".join(f"{kp:.3g}, {ki:.3g}" for kp, ki in sorted(gains))
        levels = f"{cell(neg)}, {cell(pos)}" if neg else "—"
        metrics = " | ".join(cell(values[(r, k)]) for r, k, _ in COLUMNS)
        print(f"| {name} | {metrics} | {cell(visc)} | {levels} | {kpki} |")
    if args.step_amplitudes:
        print("\nsteps of another amplitude, after learning on the ±1 rad/s square wave\n")
        print("| controller | step [rad/s] | RMS [rad/s] | settling 2 % [s] | overshoot [%] | steady-state error [%] |")
        print("|---|---:|---:|---:|---:|---:|")
        others = {"PI": lambda s: make_controller("pi", s), "oracle (bound)": lambda s: make_controller("oracle", s)}
        for name, factory in [(v, VARIANTS[v][0]) for v in ("default", "no viscous", "paper")] + list(others.items()):
            for amp in args.step_amplitudes:
                ms = [step_case(factory(s), amp, s) for s in args.seeds]
                keys = ("rms_error", "settling_time", "overshoot", "steady_state_error")
                print(f"| {name} | {amp:g} | " + " | ".join(cell([m[k] for m in ms]) for k in keys) + " |")
    if args.frictions:
        print("\ntriangle stuck time per zero crossing [s]\n")
        print("| variant | " + " | ".join(args.frictions) + " |")
        print("|---|" + "---:|" * len(args.frictions))
        for name in args.variants:
            if name in PLANTS:
                continue
            factory, frozen = VARIANTS[name]
            row = [
                cell([run(factory(s), f, "triangle", s, frozen)[0]["stuck_time_per_crossing"] for s in args.seeds])
                for f in args.frictions
            ]
            print(f"| {name} | " + " | ".join(row) + " |")
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
