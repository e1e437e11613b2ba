"""``fricomp montecarlo``: robustness over randomised, seeded plants and frictions.

Case i of seed S draws, from ``numpy.random.default_rng([S, i])`` (so the draw
is the same for every controller and both sensors: the comparison is paired):

* J and B: the paper's values × U(0.7, 1.3) each (±30 %);
* every friction level (F_c, F_s, on each side for the asymmetric model): × U(0.5, 1.5)
  each (±50 %), then F_s = max(F_s, F_c);
* the Stribeck velocity w_s: × a log-uniform factor in [0.5, 2];
* a seed for the sensor noise and for the neuro-fuzzy controller's initial weights.

Each case runs with two sensors: ``ideal`` (exact velocity, no noise) and
``encoder`` (a 2^17 counts/rev encoder differentiated over the 1 ms period,
0.048 rad/s resolution, plus 0.002 rad/s Gaussian noise). The controllers keep
their nominal (paper-preset) parameters: the question is how they cope with a
plant that is not the one they were designed for.

A case *fails* (divergence) on any non-finite signal, on the core switching a
compensator off after a non-finite state, or when the torque sits at its limit
for more than 1 s in total over the case's phases (:func:`fricomp.bench.assess`).

Outputs (``DIR/montecarlo/``): ``cases.csv`` (every case, with its drawn
parameters), ``summary.md`` (failure counts, medians and quartiles),
``boxplot_<metric>.png``, ``cases.jsonl``.
"""
from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from fricomp import friction as fr
from fricomp import presets, protocol
from fricomp.bench import (CONTROLLERS, LABELS, METRICS, _clean, add_common_sweep_arguments, assess,
                           make_controller, make_friction, run_cli_sweep)
from fricomp.system import Plant, Sensor

__all__ = ["SENSORS", "randomised_case", "montecarlo_specs", "montecarlo_case", "run_montecarlo", "add_cli",
           "ENCODER_COUNTS"]

SENSORS = ("ideal", "encoder")
ENCODER_COUNTS = 2 ** 17   # counts/rev: a 17-bit servo encoder
ENCODER_NOISE = 0.002      # rad/s


def _scale_stribeck(s: fr.Stribeck, rng) -> fr.Stribeck:
    fc = s.coulomb * rng.uniform(0.5, 1.5)
    fs = max(s.breakaway * rng.uniform(0.5, 1.5), fc)
    ws = s.stribeck_velocity * float(np.exp(rng.uniform(np.log(0.5), np.log(2.0))))
    return fr.Stribeck(coulomb=fc, breakaway=fs, stribeck_velocity=ws, exponent=s.exponent, viscous=s.viscous)


def randomised_case(friction: str, seed: int, case: int) -> dict:
    """The drawn plant of case ``case``: ``{"plant": Plant, "noise_seed": int, "controller_seed": int, "params": dict}``."""
    rng = np.random.default_rng([int(seed), int(case)])
    nominal = presets.paper_plant()
    inertia = nominal.inertia * rng.uniform(0.7, 1.3)
    damping = nominal.damping * rng.uniform(0.7, 1.3)
    base = make_friction(friction)
    params = {"inertia": inertia, "damping": damping}
    if isinstance(base, fr.Asymmetric):
        f = fr.Asymmetric(positive=_scale_stribeck(base.positive, rng), negative=_scale_stribeck(base.negative, rng))
        params.update(coulomb=f.positive.coulomb, breakaway=f.positive.breakaway,
                      stribeck_velocity=f.positive.stribeck_velocity, coulomb_negative=f.negative.coulomb,
                      breakaway_negative=f.negative.breakaway)
    elif isinstance(base, (fr.Stribeck, fr.LuGre)):
        s = _scale_stribeck(fr.Stribeck(base.coulomb, base.breakaway, base.stribeck_velocity, base.exponent), rng)
        f = (fr.Stribeck(s.coulomb, s.breakaway, s.stribeck_velocity, s.exponent, base.viscous)
             if isinstance(base, fr.Stribeck) else
             fr.LuGre(coulomb=s.coulomb, breakaway=s.breakaway, stribeck_velocity=s.stribeck_velocity,
                      stiffness=base.stiffness, damping=base.damping, exponent=base.exponent, viscous=base.viscous))
        params.update(coulomb=s.coulomb, breakaway=s.breakaway, stribeck_velocity=s.stribeck_velocity)
    elif isinstance(base, fr.Coulomb):
        f = fr.Coulomb(coulomb=base.coulomb * rng.uniform(0.5, 1.5), viscous=base.viscous)
        params.update(coulomb=f.coulomb)
    elif isinstance(base, fr.Dahl):
        f = fr.Dahl(coulomb=base.coulomb * rng.uniform(0.5, 1.5), stiffness=base.stiffness, exponent=base.exponent,
                    viscous=base.viscous)
        params.update(coulomb=f.coulomb)
    else:  # pragma: no cover - make_friction knows only the models above
        raise ValueError(f"friction: cannot randomise {friction!r}")
    noise_seed, controller_seed = (int(x) for x in rng.integers(1, 2 ** 31 - 1, size=2))
    plant = Plant(inertia=inertia, damping=damping, torque_limit=nominal.torque_limit, substeps=nominal.substeps,
                  friction=f)
    return {"plant": plant, "noise_seed": noise_seed, "controller_seed": controller_seed, "params": params}


def _sensor(kind: str, noise_seed: int) -> Sensor:
    if kind == "ideal":
        return Sensor()
    if kind == "encoder":
        return Sensor(kind="encoder", counts_per_rev=float(ENCODER_COUNTS), noise_std=ENCODER_NOISE, seed=noise_seed)
    raise ValueError(f"sensor: unknown {kind!r} ({', '.join(SENSORS)})")


def montecarlo_specs(cases: int = 200, seed: int = 1, controllers=CONTROLLERS, friction: str = "stribeck",
                     reference: str = "sine", sensors=SENSORS) -> list[dict]:
    """One spec per controller × sensor × case."""
    return [{"id": f"mc/{c}/{friction}/{reference}/{s}/s{seed}/{i}", "controller": c, "friction": friction,
             "reference": reference, "sensor": s, "seed": int(seed), "case": i}
            for i in range(int(cases)) for s in sensors for c in controllers]


def montecarlo_case(spec: dict) -> dict:
    """Run one Monte Carlo spec: metrics, divergence checks and the drawn parameters (JSON-ready)."""
    draw = randomised_case(spec["friction"], spec["seed"], spec["case"])
    plant = draw["plant"]
    controller = make_controller(spec["controller"], draw["controller_seed"])
    case = protocol.run_case(controller, plant, _sensor(spec["sensor"], draw["noise_seed"]), spec["reference"],
                             keep_signals=True)
    out = _clean({k: v for k, v in case.metrics.items() if k != "stuck_times"})
    limit = min(plant.torque_limit, controller.pi.output_limit)
    out.update(assess(case, limit, presets.PERIOD))
    out.update({f"param_{k}": float(v) for k, v in draw["params"].items()})
    return out


def run_montecarlo(out_dir, *, cases: int = 200, seed: int = 1, controllers=CONTROLLERS, friction="stribeck",
                   reference="sine", sensors=SENSORS, workers=None, scheduler=None, progress=True, state_file=None,
                   plots: bool = True, command: str = "fricomp montecarlo"):
    """Run the Monte Carlo sweep and write its outputs into ``out_dir`` (which must exist)."""
    from fricomp.bench import _copy_records
    from fricomp.sweep import run_sweep

    out_dir = Path(out_dir)
    specs = montecarlo_specs(cases, seed, controllers, friction, reference, sensors)
    state = Path(state_file) if state_file is not None else out_dir / "cases.jsonl"
    outcome = run_sweep(specs, montecarlo_case, state, workers=workers, scheduler=scheduler, progress=progress,
                        description="montecarlo")
    rows = list(zip(specs, outcome.results))
    write_outputs(out_dir, rows, plots=plots, command=command)
    if state != out_dir / "cases.jsonl":
        _copy_records(state, out_dir / "cases.jsonl", {s["id"] for s in specs})
    return rows, outcome


def failure_counts(rows) -> dict:
    """``{(controller, sensor): (failures, cases)}``."""
    counts: dict = {}
    for s, r in rows:
        f, n = counts.get((s["controller"], s["sensor"]), (0, 0))
        counts[(s["controller"], s["sensor"])] = (f + int(bool(r.get("failed"))), n + 1)
    return counts


def _metric_names(rows):
    ref = rows[0][0]["reference"] if rows else "sine"
    return [m for m, (_, _, applies) in METRICS.items() if ref in applies]


def summary_markdown(rows, command: str) -> str:
    buf = io.StringIO()
    p = buf.write
    ctrls = [c for c in CONTROLLERS if any(s["controller"] == c for s, _ in rows)]
    sensors = [x for x in SENSORS if any(s["sensor"] == x for s, _ in rows)]
    n_cases = len({s["case"] for s, _ in rows})
    spec0 = rows[0][0] if rows else {}
    p(f"Produced by `{command}`: {n_cases} randomised plants (seed {spec0.get('seed')}, "
      f"{spec0.get('friction')} friction, {spec0.get('reference')} reference); J, B ±30 %, friction levels ±50 %, "
      "w_s ×0.5–2; sensors: ideal, and a 2^17 counts/rev encoder + 0.002 rad/s noise.\n\n")
    counts = failure_counts(rows)
    p("### Failures (divergence: non-finite signal, compensator switched off, or saturated > 1 s)\n\n")
    p("| controller | " + " | ".join(sensors) + " |\n|---|" + "---:|" * len(sensors) + "\n")
    for c in ctrls:
        p(f"| {LABELS[c]} | " + " | ".join("{}/{}".format(*counts.get((c, x), (0, 0))) for x in sensors) + " |\n")
    p("\n")
    for m in _metric_names(rows):
        label, unit, _ = METRICS[m]
        p(f"### {label} [{unit}]: median (25 %–75 %)\n\n")
        p("| controller | " + " | ".join(sensors) + " |\n|---|" + "---:|" * len(sensors) + "\n")
        for c in ctrls:
            cells = []
            for x in sensors:
                v = np.array([r.get(m, np.nan) for s, r in rows if s["controller"] == c and s["sensor"] == x], float)
                v = v[np.isfinite(v)]
                cells.append("–" if v.size == 0 else "{:.3g} ({:.3g}–{:.3g})".format(
                    np.median(v), *np.percentile(v, [25, 75])))
            p(f"| {LABELS[c]} | " + " | ".join(cells) + " |\n")
        p("\n")
    return buf.getvalue()


def write_outputs(out_dir, rows, plots: bool = True, command: str = "fricomp montecarlo") -> None:
    out_dir = Path(out_dir)
    keys = []
    for _, r in rows:
        for k in r:
            if k not in keys:
                keys.append(k)
    with open(out_dir / "cases.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["controller", "sensor", "case", "seed", "friction", "reference"] + keys)
        for s, r in rows:
            w.writerow([s["controller"], s["sensor"], s["case"], s["seed"], s["friction"], s["reference"]] +
                       [r.get(k, "") for k in keys])
    (out_dir / "summary.md").write_text(summary_markdown(rows, command), encoding="utf-8")
    if plots:
        plot_boxplots(out_dir, rows)


def plot_boxplots(out_dir, rows) -> None:
    from fricomp import plots

    plt = plots.plt
    ctrls = [c for c in CONTROLLERS if any(s["controller"] == c for s, _ in rows)]
    sensors = [x for x in SENSORS if any(s["sensor"] == x for s, _ in rows)]
    for m in _metric_names(rows):
        label, unit, _ = METRICS[m]
        fig, axes = plt.subplots(1, len(sensors), figsize=(5.5 * len(sensors), 3.8), squeeze=False, sharey=True)
        for ax, x in zip(axes[0], sensors):
            data = []
            for c in ctrls:
                v = np.array([r.get(m, np.nan) for s, r in rows if s["controller"] == c and s["sensor"] == x], float)
                data.append(v[np.isfinite(v)])
            ax.boxplot(data, showfliers=True)
            ax.set_xticks(np.arange(1, len(ctrls) + 1), [LABELS[c] for c in ctrls], rotation=30, ha="right",
                          fontsize=8)
            ax.set_title(f"{label}, {x} sensor", fontsize=9)
            ax.grid(True, axis="y", alpha=0.3)
        axes[0, 0].set_ylabel(f"{label} [{unit}]")
        fig.tight_layout()
        plots.save(fig, Path(out_dir) / f"boxplot_{m}.png")


# --------------------------------------------------------------------------- CLI


def _cmd_montecarlo(args) -> int:
    from fricomp.bench import FRICTIONS
    from fricomp.cli import UsageError

    if args.cases < 1:
        raise UsageError(f"--cases: must be >= 1, got {args.cases}")
    controllers = tuple(x for x in args.controllers.split(",") if x)
    bad = [c for c in controllers if c not in CONTROLLERS]
    if bad or not controllers:
        raise UsageError(f"--controllers: unknown {', '.join(bad) or '(none)'} (known: {', '.join(CONTROLLERS)})")
    sensors = tuple(x for x in args.sensors.split(",") if x)
    bad = [x for x in sensors if x not in SENSORS]
    if bad or not sensors:
        raise UsageError(f"--sensors: unknown {', '.join(bad) or '(none)'} (known: {', '.join(SENSORS)})")
    if args.friction not in FRICTIONS:
        raise UsageError(f"--friction: unknown {args.friction!r} (known: {', '.join(FRICTIONS)})")
    if args.reference not in protocol.REFERENCE_KINDS:
        raise UsageError(f"--reference: unknown {args.reference!r} (known: {', '.join(protocol.REFERENCE_KINDS)})")
    target = Path(args.out) / "montecarlo"
    command = (f"fricomp montecarlo --cases {args.cases} --seed {args.seed} --friction {args.friction} "
               f"--reference {args.reference} --controllers {','.join(controllers)} --sensors {','.join(sensors)}")

    def body(tmp, state):
        _, outcome = run_montecarlo(tmp, cases=args.cases, seed=args.seed, controllers=controllers,
                                    friction=args.friction, reference=args.reference, sensors=sensors,
                                    workers=args.workers, scheduler=args.scheduler, progress=not args.quiet,
                                    state_file=state, plots=not args.no_plots, command=command)
        return outcome

    return run_cli_sweep(args, target, body, "montecarlo")


def add_cli(subparsers, parents=()) -> None:
    """Register ``fricomp montecarlo`` on the CLI's subparsers."""
    p = subparsers.add_parser(
        "montecarlo", parents=list(parents), help="robustness over randomised plants and frictions",
        description="Run N randomised, seeded plants (J, B ±30 %, friction levels ±50 %, Stribeck velocity "
        "×0.5-2) per controller, with an ideal sensor and with an encoder + noise, into DIR/montecarlo/: "
        "summary.md (failure counts, medians), cases.csv, boxplots. An interrupted run resumes where it stopped "
        "(DIR/.montecarlo.*.cases.jsonl).")
    p.add_argument("--cases", type=int, default=200, metavar="N", help="randomised plants (default 200)")
    p.add_argument("--seed", type=int, default=1, metavar="S", help="seed of the draw (default 1)")
    p.add_argument("--controllers", default=",".join(CONTROLLERS), metavar="LIST",
                   help=f"comma-separated (default: all: {','.join(CONTROLLERS)})")
    p.add_argument("--friction", default="stribeck", metavar="MODEL",
                   help="friction family to randomise (default stribeck, the paper preset)")
    p.add_argument("--reference", default="sine", metavar="KIND", help="sine (default), step or triangle")
    p.add_argument("--sensors", default=",".join(SENSORS), metavar="LIST", help="ideal,encoder (default both)")
    add_common_sweep_arguments(p)
    p.add_argument("--no-plots", action="store_true", help="tables only")
    p.set_defaults(handler=_cmd_montecarlo)
