"""``fricomp bench``: every controller × friction model × reference, scored the same way.

Controllers (all with the paper's PI, Kp = 4, Ki = 2; docs/baselines.md):
``pi``, ``oracle`` (upper bound), ``coulomb_ff``, ``lugre_observer``,
``friedland_park``, ``neurofuzzy``. The baselines' nominal parameters are the
paper preset's friction (F_c = 0.3, F_s = 0.5, w_s = 0.05 N·m, rad/s): right for
the Stribeck plant, wrong by design for the others.

Friction models: ``coulomb`` (F_c = 0.3), ``stribeck`` (the paper preset),
``lugre`` (the preset's levels, σ0 = 100, σ1 = 0.3), ``dahl`` (F_c = 0.3,
σ0 = 100), ``asymmetric`` (0.3/0.5 forward, 0.2/0.35 backward).

References (:data:`fricomp.protocol.REFERENCE_KINDS`): the Fig. 8 sine, a
1 rad/s step, a slow triangle through zero, each run through
:func:`fricomp.protocol.run_case` (which gives the neuro-fuzzy controller its
pre-training and learning phase), on the paper plant with the paper sensor.

Outputs (``DIR/bench/``): ``table.md`` and ``results.csv`` (every metric of
every case), ``cases.jsonl`` (the raw sweep records), ``zero_crossings_<ref>.png``
(time responses zoomed at a zero crossing), ``step_response.png`` and
``bar_<metric>.png`` (one bar chart per metric). The sweep runs on all local
cores or on Dask (:mod:`fricomp.sweep`) and resumes after a kill.
"""

from __future__ import annotations

import csv
import io
import itertools
import math
from pathlib import Path

import numpy as np

from fricomp import friction as fr
from fricomp import marshal, presets, protocol
from fricomp._c import lib
from fricomp.baselines import CoulombFeedforward, FriedlandPark, LuGreObserver
from fricomp.controllers import NeuroFuzzyController, OracleController, PIController
from fricomp.errors import UsageError
from fricomp.sweep import (
    add_common_sweep_arguments,
    copy_records,
    run_cli_sweep,
    run_sweep,
    sweep_state_file,  # noqa: F401 (bench.sweep_state_file, as before it moved to sweep)
)

__all__ = [
    "CONTROLLERS",
    "FRICTIONS",
    "METRICS",
    "make_controller",
    "make_friction",
    "assess",
    "bench_specs",
    "bench_case",
    "run_bench",
    "write_outputs",
    "add_cli",
]

CONTROLLERS = ("pi", "oracle", "coulomb_ff", "lugre_observer", "friedland_park", "neurofuzzy")
LABELS = {
    "pi": "PI",
    "oracle": "oracle (bound)",
    "coulomb_ff": "Coulomb FF",
    "lugre_observer": "LuGre observer",
    "friedland_park": "Friedland–Park",
    "neurofuzzy": "neuro-fuzzy",
}
FRICTIONS = ("coulomb", "stribeck", "lugre", "dahl", "asymmetric")
METRICS = {  # name: (label, unit, references it applies to)
    "rms_error": ("RMS error", "rad/s", ("sine", "step", "triangle")),
    "max_error": ("max error", "rad/s", ("sine", "step", "triangle")),
    "iae": ("IAE", "rad", ("sine", "step", "triangle")),
    "stuck_time_per_crossing": ("stuck time per zero crossing", "s", ("sine", "triangle")),
    "rise_time": ("rise time", "s", ("step",)),
    "overshoot": ("overshoot", "%", ("step",)),
    "settling_time": ("settling time (2 %)", "s", ("step",)),
    "steady_state_error": ("steady-state error", "%", ("step",)),
}
SATURATION_LIMIT_TIME = 1.0  # s: saturated longer than this in total is a divergence


def make_controller(name: str, seed: int = 1):
    """The bench's controller ``name`` (see :data:`CONTROLLERS`) with the paper PI.

    ``seed`` seeds the neuro-fuzzy one.
    """
    pi = presets.paper_pi()
    if name == "pi":
        return PIController(pi=pi)
    if name == "oracle":
        return OracleController(pi=pi)
    if name == "coulomb_ff":
        return CoulombFeedforward(pi=pi, coulomb=presets.paper_friction().coulomb)
    if name == "lugre_observer":
        p = presets.paper_friction()
        return LuGreObserver(
            pi=pi,
            model=fr.LuGre(
                coulomb=p.coulomb, breakaway=p.breakaway, stribeck_velocity=p.stribeck_velocity, exponent=p.exponent
            ),
        )
    if name == "friedland_park":
        plant = presets.paper_plant()
        return FriedlandPark(pi=pi, inertia=plant.inertia, damping=plant.damping)
    if name == "neurofuzzy":
        factory = getattr(presets, "neurofuzzy_controller", None)
        return factory(seed) if factory is not None else NeuroFuzzyController(pi=pi)
    raise ValueError(f"controller: unknown {name!r} ({', '.join(CONTROLLERS)})")


# the columns of the paper-preset comparison table: (reference, metric)
PAPER_PRESET_COLUMNS = (
    ("sine", "rms_error"),
    ("sine", "max_error"),
    ("sine", "stuck_time_per_crossing"),
    ("triangle", "rms_error"),
    ("triangle", "stuck_time_per_crossing"),
    ("step", "rms_error"),
    ("step", "settling_time"),
    ("step", "overshoot"),
)


def make_friction(name: str):
    """The bench's friction model ``name`` (see :data:`FRICTIONS`)."""
    if name == "coulomb":
        return fr.Coulomb(coulomb=0.3)
    if name == "stribeck":
        return presets.paper_friction()
    if name == "lugre":
        return fr.LuGre(coulomb=0.3, breakaway=0.5, stribeck_velocity=0.05, stiffness=100.0, damping=0.3)
    if name == "dahl":
        return fr.Dahl(coulomb=0.3, stiffness=100.0)
    if name == "asymmetric":
        return fr.Asymmetric(positive=fr.Stribeck(0.3, 0.5, 0.05), negative=fr.Stribeck(0.2, 0.35, 0.05))
    raise ValueError(f"friction: unknown {name!r} ({', '.join(FRICTIONS)})")


def assess(case: protocol.CaseResult, torque_limit: float, period: float) -> dict:
    """Divergence checks over every phase of a case (pre-training, learning, evaluation).

    Returns ``saturated_time`` [s] (|T| at the limit, in total), ``nonfinite``
    (any NaN/Inf in a signal), ``compensator_off`` (the core switched T2 off after
    a non-finite state), ``plant_diverged`` (the plant's state ran away or became
    non-finite: ``Result.diverged``) and ``failed`` (any of these, or saturated for
    more than 1 s).
    """
    saturated = 0
    nonfinite = False
    off = False
    diverged = False
    for res in (case.pretrain, case.learning, case.result):
        if res is None:
            continue
        diverged = diverged or bool(getattr(res, "diverged", False))  # the plant's FC_PLANT_FAULT_*
        for name in ("velocity", "measured", "torque", "t1", "t2"):
            if not np.all(np.isfinite(getattr(res, name))):
                nonfinite = True
        saturated += int(np.count_nonzero(np.abs(res.torque) >= torque_limit * (1 - 1e-12)))
        if res.faults.size and (int(np.bitwise_or.reduce(res.faults)) & 2):  # FC_FAULT_NONFINITE_STATE
            off = True
    saturated_time = saturated * period
    return {
        "saturated_time": saturated_time,
        "nonfinite": nonfinite,
        "compensator_off": off,
        "plant_diverged": diverged,
        "failed": bool(nonfinite or off or diverged or saturated_time > SATURATION_LIMIT_TIME),
    }


def json_metrics(metrics: dict) -> dict:
    """The metrics as JSON-ready Python numbers (lists of floats, bools, ints, floats)."""
    out: dict[str, list[float] | bool | int | float] = {}
    for k, v in metrics.items():
        if isinstance(v, (list, tuple)):
            out[k] = [float(x) for x in v]
        elif isinstance(v, (bool, np.bool_)):
            out[k] = bool(v)
        elif isinstance(v, (int, np.integer)):
            out[k] = int(v)
        else:
            out[k] = float(v)
    return out


def bench_specs(
    controllers=CONTROLLERS,
    frictions=FRICTIONS,
    references=protocol.REFERENCE_KINDS,
    seed: int = 1,
    torque_lag: float = 0.0,
    delay: int = 0,
) -> list[dict]:
    """One spec per controller × friction × reference (ids are readable and unique).

    ``torque_lag`` [s] and ``delay`` [periods] put the paper plant behind that actuator
    (see :class:`fricomp.Plant`); the ids then end in ``/lag<s>``, ``/delay<n>``.
    """
    act = {k: v for k, v in (("torque_lag", float(torque_lag)), ("delay", int(delay))) if v}
    tag = "".join(f"/{'lag' if k == 'torque_lag' else k}{v:g}" for k, v in act.items())
    return [
        {"id": f"{c}/{f}/{r}/s{seed}{tag}", "controller": c, "friction": f, "reference": r, "seed": int(seed), **act}
        for r in references
        for f in frictions
        for c in controllers
    ]


def _run_spec(spec: dict, keep_signals: bool = True) -> protocol.CaseResult:
    plant = presets.paper_plant(make_friction(spec["friction"])).replace(
        torque_lag=spec.get("torque_lag", 0.0), delay=spec.get("delay", 0)
    )
    return protocol.run_case(
        make_controller(spec["controller"], spec["seed"]),
        plant,
        presets.paper_sensor(seed=spec["seed"]),
        spec["reference"],
        keep_signals=keep_signals,
    )


def bench_case(spec: dict) -> dict:
    """Run one bench spec and return its metrics and divergence checks (JSON-ready)."""
    case = _run_spec(spec)
    plant = presets.paper_plant()
    out = json_metrics(case.metrics)
    out.update(assess(case, min(plant.torque_limit, presets.paper_pi().output_limit), presets.PERIOD))
    return out


def run_bench(
    out_dir,
    *,
    workers=None,
    scheduler=None,
    progress=True,
    controllers=CONTROLLERS,
    frictions=FRICTIONS,
    references=protocol.REFERENCE_KINDS,
    seed: int = 1,
    state_file=None,
    plots: bool = True,
    torque_lag: float = 0.0,
    delay: int = 0,
):
    """Run the bench sweep and write every output into ``out_dir`` (which must exist).

    ``state_file`` is the resumable results file (default ``out_dir/cases.jsonl``).
    Returns the list of ``(spec, result)``.
    """
    out_dir = Path(out_dir)
    specs = bench_specs(controllers, frictions, references, seed, torque_lag, delay)
    state = Path(state_file) if state_file is not None else out_dir / "cases.jsonl"
    outcome = run_sweep(
        specs, bench_case, state, workers=workers, scheduler=scheduler, progress=progress, description="bench"
    )
    rows = list(zip(specs, outcome.results, strict=True))
    write_outputs(out_dir, rows, plots=plots)
    if state != out_dir / "cases.jsonl":
        copy_records(state, out_dir / "cases.jsonl", {s["id"] for s in specs})
    return rows, outcome


# --------------------------------------------------------------------------- outputs

CSV_COLUMNS = [
    "controller",
    "friction",
    "reference",
    "rms_error",
    "max_error",
    "iae",
    "ise",
    "stuck_time_per_crossing",
    "rise_time",
    "overshoot",
    "settling_time",
    "steady_state_error",
    "saturated_time",
    "nonfinite",
    "compensator_off",
    "failed",
]


def _fmt(v) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    v = float(v)
    if math.isnan(v):
        return "n/a"
    if v == 0:
        return "0"
    return f"{v:.3g}" if abs(v) >= 1e-3 else f"{v:.2e}"


def write_csv(path, rows) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for spec, res in rows:
            w.writerow(
                [spec["controller"], spec["friction"], spec["reference"]] + [res.get(k, "") for k in CSV_COLUMNS[3:]]
            )


def markdown_table(rows, command: str = "fricomp bench") -> str:
    """The Markdown report: the paper-preset summary, then one table per reference and metric."""
    by = {(s["controller"], s["friction"], s["reference"]): r for s, r in rows}
    ctrls = [c for c in CONTROLLERS if any(k[0] == c for k in by)]
    fricts = [f for f in FRICTIONS if any(k[1] == f for k in by)]
    refs = [r for r in protocol.REFERENCE_KINDS if any(k[2] == r for k in by)]
    buf = io.StringIO()
    p = buf.write
    p(
        f"Produced by `{command}`. Paper plant (J = 0.0143, B = 0.9385), PI Kp = 4, Ki = 2 for every "
        "controller, 1 kHz, ideal velocity + 0.002 rad/s noise. Metrics on the true velocity (fricomp.metrics).\n\n"
    )
    if "stribeck" in fricts:
        cols = [c for c in PAPER_PRESET_COLUMNS if c[0] in refs]
        p("### Paper preset (Stribeck friction with stiction)\n\n")
        p("| controller | " + " | ".join(f"{r} {METRICS[m][0]} [{METRICS[m][1]}]" for r, m in cols) + " |\n")
        p("|---|" + "---:|" * len(cols) + "\n")
        for c in ctrls:
            vals = [by.get((c, "stribeck", r), {}).get(m) for r, m in cols]
            p(f"| {LABELS[c]} | " + " | ".join(_fmt(v) for v in vals) + " |\n")
        p("\n")
    failures = [(s, r) for s, r in rows if r.get("failed")]
    p(
        f"Divergences (non-finite signal, compensator switched off, or saturated > 1 s): {len(failures)} of "
        f"{len(rows)} cases" + ("." if not failures else ": " + ", ".join(s["id"] for s, _ in failures)) + "\n\n"
    )
    for ref in refs:
        for m, (label, unit, applies) in METRICS.items():
            if ref not in applies:
                continue
            p(f"### {ref}: {label} [{unit}]\n\n")
            p("| controller | " + " | ".join(fricts) + " |\n")
            p("|---|" + "---:|" * len(fricts) + "\n")
            for c in ctrls:
                p(f"| {LABELS[c]} | " + " | ".join(_fmt(by.get((c, f, ref), {}).get(m)) for f in fricts) + " |\n")
            p("\n")
    return buf.getvalue()


def _zoom_window(t, reference):
    """A window around the second zero crossing of the reference (first if only one)."""
    s = np.sign(reference)
    nz = np.flatnonzero(s != 0)
    cross = [int(b) for a, b in itertools.pairwise(nz) if s[a] != s[b]]
    if not cross:
        return t[0], t[-1]
    i = cross[1] if len(cross) > 1 else cross[0]
    gap = (t[cross[1]] - t[cross[0]]) if len(cross) > 1 else (t[-1] - t[0]) / 4
    return t[i] - 0.05 * gap, t[i] + 0.25 * gap


def plot_outputs(out_dir, rows) -> None:
    from fricomp import plots

    plt = plots.plt
    by = {(s["controller"], s["friction"], s["reference"]): (s, r) for s, r in rows}
    ctrls = [c for c in CONTROLLERS if any(k[0] == c for k in by)]
    fricts = [f for f in FRICTIONS if any(k[1] == f for k in by)]
    refs = [r for r in protocol.REFERENCE_KINDS if any(k[2] == r for k in by)]
    # time responses, rerun locally (each case is a pure function of its spec)
    for ref in refs:
        fig, axes = plt.subplots(len(fricts), 1, figsize=(8, 2.3 * len(fricts)), squeeze=False)
        for ax, f in zip(axes[:, 0], fricts, strict=True):
            first = True
            for c in ctrls:
                if (c, f, ref) not in by:
                    continue
                res = _run_spec(by[(c, f, ref)][0], keep_signals=False).result
                if ref == "step":
                    lo, hi = 0.0, 1.0
                else:
                    lo, hi = _zoom_window(res.t, res.reference)
                w = res.window(lo, hi)
                if first:
                    ax.plot(w.t, w.reference, "k--", lw=1, label="reference")
                    first = False
                ax.plot(w.t, w.velocity, lw=1.1, label=LABELS[c])
            ax.set_title(f"{ref}, {f} friction", fontsize=9)
            ax.set_ylabel("w [rad/s]")
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel("time [s]")
        axes[0, 0].legend(fontsize=7, ncol=4, loc="best")
        fig.tight_layout()
        plots.save(fig, Path(out_dir) / ("step_response.png" if ref == "step" else f"zero_crossings_{ref}.png"))
    # one bar chart per metric: groups = friction models, bars = controllers, a panel per reference
    for m, (label, unit, applies) in METRICS.items():
        mrefs = [r for r in refs if r in applies]
        if not mrefs:
            continue
        fig, axes = plt.subplots(1, len(mrefs), figsize=(5.5 * len(mrefs), 3.6), squeeze=False)
        width = 0.8 / max(1, len(ctrls))
        for ax, ref in zip(axes[0], mrefs, strict=True):
            x = np.arange(len(fricts))
            for j, c in enumerate(ctrls):
                vals = [by.get((c, f, ref), (None, {}))[1].get(m, np.nan) for f in fricts]
                ax.bar(x + (j - (len(ctrls) - 1) / 2) * width, np.asarray(vals, float), width, label=LABELS[c])
            ax.set_xticks(x, fricts, fontsize=8)
            ax.set_title(f"{ref}: {label}", fontsize=9)
            ax.set_ylabel(f"{label} [{unit}]", fontsize=8)
            ax.grid(True, axis="y", alpha=0.3)
        axes[0, 0].legend(fontsize=7)
        fig.tight_layout()
        plots.save(fig, Path(out_dir) / f"bar_{m}.png")


def write_outputs(out_dir, rows, plots: bool = True, command: str = "fricomp bench") -> None:
    out_dir = Path(out_dir)
    write_csv(out_dir / "results.csv", rows)
    (out_dir / "table.md").write_text(markdown_table(rows, command), encoding="utf-8")
    if plots:
        plot_outputs(out_dir, rows)


# --------------------------------------------------------------------------- CLI


def check_plant_options(**options: tuple[str, object]) -> None:
    """Command-line options that set :class:`fricomp.Plant` fields (``field=(option, value)``), checked by the
    C core's plant validator on the paper plant (the C owns the limits): a refused value is a
    :class:`UsageError` naming the option with the C core's rule (``--delay: must be <= 8, got 9``)."""
    plant = presets.paper_plant().replace(**{f: v for f, (_, v) in options.items()})
    try:
        marshal.validate(lib.fc_plant_validate, marshal.new(plant, "plant"), plant, "plant")
    except marshal.FieldError as err:
        option = next((o for f, (o, _) in options.items() if err.field == f"plant.{f}"), err.field)
        raise UsageError(f"{option}: {err.problem}, got {err.value}") from None


def _cmd_bench(args) -> int:
    check_plant_options(torque_lag=("--torque-lag", args.torque_lag), delay=("--delay", args.delay))
    target = Path(args.out) / "bench"

    def body(tmp, state):
        _, outcome = run_bench(
            tmp,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.quiet,
            state_file=state,
            plots=not args.no_plots,
            torque_lag=args.torque_lag,
            delay=args.delay,
        )
        return outcome

    return run_cli_sweep(args, target, body, "bench")


def add_cli(subparsers, parents=()) -> None:
    """Register ``fricomp bench`` on the CLI's subparsers."""
    p = subparsers.add_parser(
        "bench",
        parents=list(parents),
        help="compare every controller on every friction model and reference",
        description="Run every controller (PI, oracle, Coulomb FF, LuGre observer, Friedland-Park, neuro-fuzzy) "
        "on every friction model (Coulomb, Stribeck, LuGre, Dahl, asymmetric) and reference (sine, step, "
        "triangle) into DIR/bench/: table.md, results.csv, cases.jsonl and plots. An interrupted run resumes "
        "where it stopped (DIR/.bench.*.cases.jsonl).",
    )
    add_common_sweep_arguments(p)
    p.add_argument("--no-plots", action="store_true", help="tables only")
    p.add_argument(
        "--torque-lag",
        type=float,
        default=0.0,
        metavar="SECONDS",
        help="plant variant: a first-order torque lag of SECONDS (default 0: the paper's ideal actuator)",
    )
    p.add_argument(
        "--delay",
        type=int,
        default=0,
        metavar="N",
        help="plant variant: a transport delay of N control periods (default 0)",
    )
    p.set_defaults(handler=_cmd_bench)
