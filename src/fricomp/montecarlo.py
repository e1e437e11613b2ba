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
import itertools
from pathlib import Path

import numpy as np

from fricomp import friction as fr
from fricomp import presets, protocol
from fricomp.bench import (
    CONTROLLERS,
    FRICTIONS,
    LABELS,
    METRICS,
    assess,
    check_plant_options,
    json_metrics,
    make_controller,
    make_friction,
)
from fricomp.errors import UsageError
from fricomp.plant import Plant, Sensor
from fricomp.sweep import add_common_sweep_arguments, copy_records, run_cli_sweep, run_sweep

__all__ = [
    "SENSORS",
    "randomised_case",
    "montecarlo_specs",
    "montecarlo_case",
    "run_montecarlo",
    "add_cli",
    "ENCODER_COUNTS",
    "FAMILIES",
    "FAMILY_CONTROLLERS",
    "FAMILY_TARGETS",
    "family_draw",
    "family_plant",
    "family_sensor",
    "family_reference",
    "family_specs",
    "family_case",
    "family_verdicts",
    "family_markdown",
    "run_family",
    "update_doc",
]

SENSORS = ("ideal", "encoder")
ENCODER_COUNTS = 2**17  # counts/rev: a 17-bit servo encoder
ENCODER_NOISE = 0.002  # rad/s


def _scale_stribeck(s: fr.Stribeck, rng) -> fr.Stribeck:
    fc = s.coulomb * rng.uniform(0.5, 1.5)
    fs = max(s.breakaway * rng.uniform(0.5, 1.5), fc)
    ws = s.stribeck_velocity * float(np.exp(rng.uniform(np.log(0.5), np.log(2.0))))
    return fr.Stribeck(coulomb=fc, breakaway=fs, stribeck_velocity=ws, exponent=s.exponent, viscous=s.viscous)


def randomised_case(friction: str, seed: int, case: int, max_lag: float = 0.0, max_delay: int = 0) -> dict:
    """The drawn plant of case ``case``.

    Returns ``{"plant": Plant, "noise_seed": int, "controller_seed": int, "params": dict}``.

    ``max_lag`` [s] > 0 adds a torque lag uniform in [0, max_lag], ``max_delay`` > 0 a delay
    uniform in 0..max_delay periods; both are drawn after everything else, so the rest of
    the case is the same as without them.
    """
    rng = np.random.default_rng([int(seed), int(case)])
    nominal = presets.paper_plant()
    inertia = nominal.inertia * rng.uniform(0.7, 1.3)
    damping = nominal.damping * rng.uniform(0.7, 1.3)
    base = make_friction(friction)
    params = {"inertia": inertia, "damping": damping}
    f: fr.Friction
    if isinstance(base, fr.Asymmetric):
        f = fr.Asymmetric(positive=_scale_stribeck(base.positive, rng), negative=_scale_stribeck(base.negative, rng))
        params.update(
            coulomb=f.positive.coulomb,
            breakaway=f.positive.breakaway,
            stribeck_velocity=f.positive.stribeck_velocity,
            coulomb_negative=f.negative.coulomb,
            breakaway_negative=f.negative.breakaway,
        )
    elif isinstance(base, (fr.Stribeck, fr.LuGre)):
        s = _scale_stribeck(fr.Stribeck(base.coulomb, base.breakaway, base.stribeck_velocity, base.exponent), rng)
        f = (
            fr.Stribeck(s.coulomb, s.breakaway, s.stribeck_velocity, s.exponent, base.viscous)
            if isinstance(base, fr.Stribeck)
            else fr.LuGre(
                coulomb=s.coulomb,
                breakaway=s.breakaway,
                stribeck_velocity=s.stribeck_velocity,
                stiffness=base.stiffness,
                damping=base.damping,
                exponent=base.exponent,
                viscous=base.viscous,
            )
        )
        params.update(coulomb=s.coulomb, breakaway=s.breakaway, stribeck_velocity=s.stribeck_velocity)
    elif isinstance(base, fr.Coulomb):
        f = fr.Coulomb(coulomb=base.coulomb * rng.uniform(0.5, 1.5), viscous=base.viscous)
        params.update(coulomb=f.coulomb)
    elif isinstance(base, fr.Dahl):
        f = fr.Dahl(
            coulomb=base.coulomb * rng.uniform(0.5, 1.5),
            stiffness=base.stiffness,
            exponent=base.exponent,
            viscous=base.viscous,
        )
        params.update(coulomb=f.coulomb)
    else:  # pragma: no cover - make_friction knows only the models above
        raise ValueError(f"friction: cannot randomise {friction!r}")
    noise_seed, controller_seed = (int(x) for x in rng.integers(1, 2**31 - 1, size=2))
    torque_lag, delay = 0.0, 0
    if max_lag > 0:
        torque_lag = params["torque_lag"] = float(rng.uniform(0.0, max_lag))
    if max_delay > 0:
        delay = int(rng.integers(0, int(max_delay) + 1))
        params["delay"] = delay
    plant = Plant(
        inertia=inertia,
        damping=damping,
        torque_limit=nominal.torque_limit,
        substeps=nominal.substeps,
        friction=f,
        torque_lag=torque_lag,
        delay=delay,
    )
    return {"plant": plant, "noise_seed": noise_seed, "controller_seed": controller_seed, "params": params}


def _sensor(kind: str, noise_seed: int) -> Sensor:
    if kind == "ideal":
        return Sensor()
    if kind == "encoder":
        return Sensor(kind="encoder", counts_per_rev=float(ENCODER_COUNTS), noise_std=ENCODER_NOISE, seed=noise_seed)
    raise ValueError(f"sensor: unknown {kind!r} ({', '.join(SENSORS)})")


def montecarlo_specs(
    cases: int = 200,
    seed: int = 1,
    controllers=CONTROLLERS,
    friction: str = "stribeck",
    reference: str = "sine",
    sensors=SENSORS,
    max_lag: float = 0.0,
    max_delay: int = 0,
) -> list[dict]:
    """One spec per controller × sensor × case."""
    act = {}
    if max_lag > 0:
        act["max_lag"] = float(max_lag)
    if max_delay > 0:
        act["max_delay"] = int(max_delay)
    tag = "".join(f"/{k}{v:g}" for k, v in act.items())
    return [
        {
            "id": f"mc/{c}/{friction}/{reference}/{s}/s{seed}{tag}/{i}",
            "controller": c,
            "friction": friction,
            "reference": reference,
            "sensor": s,
            "seed": int(seed),
            "case": i,
            **act,
        }
        for i in range(int(cases))
        for s in sensors
        for c in controllers
    ]


def montecarlo_case(spec: dict) -> dict:
    """Run one Monte Carlo spec: metrics, divergence checks and the drawn parameters (JSON-ready)."""
    draw = randomised_case(
        spec["friction"], spec["seed"], spec["case"], spec.get("max_lag", 0.0), spec.get("max_delay", 0)
    )
    plant = draw["plant"]
    controller = make_controller(spec["controller"], draw["controller_seed"])
    case = protocol.run_case(
        controller, plant, _sensor(spec["sensor"], draw["noise_seed"]), spec["reference"], keep_signals=True
    )
    out = json_metrics({k: v for k, v in case.metrics.items() if k != "stuck_times"})
    limit = min(plant.torque_limit, controller.pi.output_limit)
    out.update(assess(case, limit, presets.PERIOD))
    out.update({f"param_{k}": float(v) for k, v in draw["params"].items()})
    return out


def run_montecarlo(
    out_dir,
    *,
    cases: int = 200,
    seed: int = 1,
    controllers=CONTROLLERS,
    friction="stribeck",
    reference="sine",
    sensors=SENSORS,
    workers=None,
    scheduler=None,
    progress=True,
    state_file=None,
    plots: bool = True,
    command: str = "fricomp montecarlo",
    max_lag: float = 0.0,
    max_delay: int = 0,
):
    """Run the Monte Carlo sweep and write its outputs into ``out_dir`` (which must exist)."""
    out_dir = Path(out_dir)
    specs = montecarlo_specs(cases, seed, controllers, friction, reference, sensors, max_lag, max_delay)
    state = Path(state_file) if state_file is not None else out_dir / "cases.jsonl"
    outcome = run_sweep(
        specs, montecarlo_case, state, workers=workers, scheduler=scheduler, progress=progress, description="montecarlo"
    )
    rows = list(zip(specs, outcome.results, strict=True))
    write_outputs(out_dir, rows, plots=plots, command=command)
    if state != out_dir / "cases.jsonl":
        copy_records(state, out_dir / "cases.jsonl", {s["id"] for s in specs})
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
    p(
        f"Produced by `{command}`: {n_cases} randomised plants (seed {spec0.get('seed')}, "
        f"{spec0.get('friction')} friction, {spec0.get('reference')} reference); J, B ±30 %, friction levels ±50 %, "
        "w_s ×0.5–2; sensors: ideal, and a 2^17 counts/rev encoder + 0.002 rad/s noise.\n\n"
    )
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
                cells.append(
                    "–" if v.size == 0 else "{:.3g} ({:.3g}–{:.3g})".format(np.median(v), *np.percentile(v, [25, 75]))
                )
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
            w.writerow(
                [s["controller"], s["sensor"], s["case"], s["seed"], s["friction"], s["reference"]]
                + [r.get(k, "") for k in keys]
            )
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
        for ax, x in zip(axes[0], sensors, strict=True):
            data = []
            for c in ctrls:
                v = np.array([r.get(m, np.nan) for s, r in rows if s["controller"] == c and s["sensor"] == x], float)
                data.append(v[np.isfinite(v)])
            ax.boxplot(data, showfliers=True)
            ax.set_xticks(np.arange(1, len(ctrls) + 1), [LABELS[c] for c in ctrls], rotation=30, ha="right", fontsize=8)
            ax.set_title(f"{label}, {x} sensor", fontsize=9)
            ax.grid(True, axis="y", alpha=0.3)
        axes[0, 0].set_ylabel(f"{label} [{unit}]")
        fig.tight_layout()
        plots.save(fig, Path(out_dir) / f"boxplot_{m}.png")


# --------------------------------------------------------------------------- the "drives" family (issue 7)
#
# ``fricomp montecarlo --family drives``: plants that are not the paper's, the way
# a user's drive differs from it, and the controllers at their NOMINAL settings
# (tuned for the paper plant). Each case i of seed S draws every axis below from
# ``default_rng([S, i, FAMILY_STREAM])``, always all of them in the same order, so
# a case's plant does not change when an axis is unused or added at the end.

FAMILIES = ("drives",)
FAMILY_STREAM = 7  # the issue number: keeps the family's draw apart from the plain Monte Carlo's
FAMILY_CONTROLLERS = ("pi", "coulomb_ff", "lugre_observer", "friedland_park", "pi_retuned", "neurofuzzy")
FAMILY_OPTIONAL = ("neurofuzzy_paper", "neurofuzzy_commissioning", "oracle")
FAMILY_BASELINES = ("coulomb_ff", "lugre_observer", "friedland_park")
FAMILY_LABELS = dict(
    LABELS,
    neurofuzzy_paper="neuro-fuzzy (paper config)",
    neurofuzzy_commissioning="neuro-fuzzy (paper config, commissioning in C)",
    pi_retuned="PI retuned by commissioning",
)
FAMILY_REFERENCES = ("fig8", "sine", "triangle")
IDEAL_FRACTION = 0.25  # of the cases measure the velocity exactly; the others through an encoder
ENCODER_BITS = (14, 20)  # counts/rev 2^14 .. 2^20
ENCODER_NOISE_MAX = 0.003  # rad/s, uniform 0 .. this on top of the encoder
LOAD_MAX = 0.5  # load step up to this fraction of F_c (either sign)
LAG_MAX = 0.005  # s, first-order actuator lag
DELAY_MAX = 2  # control periods
STUCK_CUT = 0.80  # the NF must cut PI's stuck time per crossing by this much ...
WORSE_MARGIN = 0.05  # ... and never be worse than PI by more than this (stuck, RMS, max)
RUN_KEYS = (
    "stuck_time_per_crossing",
    "rms_error",
    "max_error",
    "failed",
    "error",
    "phase",
    "learning_time",
    "identified_gain",
    "pi_scale",
)  # what a case keeps of each controller's run
LEARNING_BUDGET = 30.0  # s of plant time for identification + learning (the target)
FAMILY_TARGETS = {"stuck_cut": 0.95, "beats_baselines": 0.90, "worse_than_pi": 0, "diverged": 0}
"""The issue's targets: fraction of cases with the cut, fraction no worse than the best baseline, counts."""


def _loguniform(rng, lo: float, hi: float) -> float:
    return float(np.exp(rng.uniform(np.log(lo), np.log(hi))))


def _plant_fields() -> set:
    import dataclasses

    return {f.name for f in dataclasses.fields(Plant)}


def actuator_axes_available() -> dict:
    """Which actuator axes this build's :class:`Plant` has (``torque_lag``, ``delay``); absent ones run at 0."""
    fields = _plant_fields()
    return {"torque_lag": "torque_lag" in fields, "delay": "delay" in fields}


def family_draw(seed: int, case: int, family: str = "drives") -> dict:
    """The drawn parameters of case ``case`` (JSON-ready; factors are relative to the paper preset)."""
    if family not in FAMILIES:
        raise ValueError(f"family: unknown {family!r} ({', '.join(FAMILIES)})")
    rng = np.random.default_rng([int(seed), int(case), FAMILY_STREAM])
    p: dict[str, float | str] = {
        "inertia_factor": _loguniform(rng, 0.5, 3.0),
        "damping_factor": _loguniform(rng, 0.3, 2.0),
        "coulomb_factor": float(rng.uniform(0.5, 1.5)),
        "breakaway_factor": float(rng.uniform(0.5, 1.5)),
        "stribeck_velocity_factor": _loguniform(rng, 0.5, 2.0),
        "asymmetry": float(rng.uniform(-0.3, 0.3)),
        "torque_lag": float(rng.uniform(0.0, LAG_MAX)),
        "delay": int(rng.integers(0, DELAY_MAX + 1)),
    }
    ideal = bool(rng.random() < IDEAL_FRACTION)
    bits = int(rng.integers(ENCODER_BITS[0], ENCODER_BITS[1] + 1))
    noise = float(rng.uniform(0.0, ENCODER_NOISE_MAX))
    p["encoder_bits"] = 0 if ideal else bits
    p["noise_std"] = 0.0 if ideal else noise
    p["load_factor"] = float(rng.uniform(-LOAD_MAX, LOAD_MAX))
    p["load_time_fraction"] = float(rng.uniform(0.25, 0.75))
    kind = FAMILY_REFERENCES[int(rng.integers(0, len(FAMILY_REFERENCES)))]
    freq = _loguniform(rng, 0.05, 0.5)
    p["reference"] = kind
    p["frequency"] = {"fig8": presets.SINE_FREQUENCY, "sine": freq, "triangle": 0.05}[kind]
    p["noise_seed"], p["controller_seed"] = (int(x) for x in rng.integers(1, 2**31 - 1, size=2))
    available = actuator_axes_available()
    for axis in ("torque_lag", "delay"):
        if not available[axis]:
            p[axis] = 0 if axis == "delay" else 0.0
    return p


def family_plant(p: dict) -> Plant:
    """The plant of drawn parameters ``p``: asymmetric Stribeck friction, the actuator axes this build has."""
    nominal = presets.paper_plant()
    base = presets.paper_friction()
    fc = base.coulomb * p["coulomb_factor"]
    fs = max(base.breakaway * p["breakaway_factor"], fc)
    ws = base.stribeck_velocity * p["stribeck_velocity_factor"]
    a = 1.0 + p["asymmetry"]
    friction = fr.Asymmetric(
        positive=fr.Stribeck(fc, fs, ws, base.exponent), negative=fr.Stribeck(fc * a, fs * a, ws, base.exponent)
    )
    extra = {}
    fields = _plant_fields()
    if "torque_lag" in fields:
        extra["torque_lag"] = p["torque_lag"]
    if "delay" in fields:
        extra["delay"] = int(p["delay"])
    return Plant(
        inertia=nominal.inertia * p["inertia_factor"],
        damping=nominal.damping * p["damping_factor"],
        torque_limit=nominal.torque_limit,
        substeps=nominal.substeps,
        friction=friction,
        **extra,
    )


def family_sensor(p: dict) -> Sensor:
    if p["encoder_bits"] == 0:
        return Sensor()
    return Sensor(
        kind="encoder", counts_per_rev=float(2 ** p["encoder_bits"]), noise_std=p["noise_std"], seed=p["noise_seed"]
    )


def family_reference(p: dict, period: float = presets.PERIOD) -> tuple[np.ndarray, np.ndarray]:
    """``(evaluation reference, load torque)`` of case ``p``.

    fig8: the protocol's Fig. 8 sine (1 rad/s, 0.25 Hz, 8 s); sine: 1 rad/s at the
    drawn frequency over a whole number of periods, at least 8 s; triangle: the
    protocol's ±1 rad/s, 0.05 Hz triangle (20 s). The load steps from 0 to
    ``load_factor`` · F_c at ``load_time_fraction`` of the run.
    """
    from fricomp import reference as ref

    kind = p["reference"]
    if kind == "fig8":
        evaluation = protocol.evaluation_reference("sine", period)
    elif kind == "triangle":
        evaluation = protocol.evaluation_reference("triangle", period)
    elif kind == "sine":
        f = p["frequency"]
        evaluation = ref.sine(np.ceil(8.0 * f) / f, period, 1.0, f)
    else:
        raise ValueError(f"reference: unknown family kind {kind!r} ({', '.join(FAMILY_REFERENCES)})")
    t = np.arange(evaluation.size) * period
    level = p["load_factor"] * presets.paper_friction().coulomb * p["coulomb_factor"]
    load = np.where(t >= p["load_time_fraction"] * t[-1], level, 0.0)
    return evaluation, load


def retuned_pi(plant, sensor, seed: int, period: float = presets.PERIOD):
    """The PI the default controller's commissioning leaves on this drive: the paper PI with Kp and Ki × the
    ``pi_scale`` its excitation chose (``fc_commission.h``, the retune of a marginal loop; 1 on most drives).

    Not a compensator: the family runs it beside PI so that a case whose nominal PI diverges (the family's
    rule) can also be read against a PI that does not. Returns ``(controller, pi_scale)``; the scale is 1
    when commissioning did not get as far as choosing one.
    """
    import dataclasses

    from fricomp.controllers import PIController

    nf = presets.neurofuzzy_controller(seed)
    sim = protocol.closed_loop(plant, nf, sensor, period)
    sim.run(np.zeros(int(round(nf.commission.excite_time / period))))
    scale = float(sim.identification.get("pi_scale", np.nan))
    scale = scale if np.isfinite(scale) and scale > 0 else 1.0
    pi = presets.paper_pi()
    return PIController(pi=dataclasses.replace(pi, kp=pi.kp * scale, ki=pi.ki * scale)), scale


def _family_controller(name: str, seed: int):
    if name == "neurofuzzy_paper":
        return presets.paper_neurofuzzy_controller(seed)
    if name == "neurofuzzy_commissioning":  # ablation: the paper's learning law, identified by the C machine
        from fricomp.controllers import Commission

        return presets.paper_neurofuzzy_controller(
            seed, jacobian_floor_fraction=None, commission=Commission(enable=True)
        )
    return make_controller(name, seed)


def family_specs(cases: int = 200, seed: int = 1, controllers=FAMILY_CONTROLLERS, family: str = "drives") -> list:
    """One spec per case × controller (a case is a pure function of family, seed and index)."""
    return [
        {"id": f"family/{family}/{c}/s{seed}/{i}", "family": family, "controller": c, "seed": int(seed), "case": i}
        for i in range(int(cases))
        for c in controllers
    ]


def family_case(spec: dict) -> dict:
    """Run one controller on one drawn plant: metrics, divergence checks, the drawn parameters (JSON-ready)."""
    p = family_draw(spec["seed"], spec["case"], spec["family"])
    plant = family_plant(p)
    pi_scale = None
    if spec["controller"] == "pi_retuned":
        controller, pi_scale = retuned_pi(plant, family_sensor(p), p["controller_seed"])
    else:
        controller = _family_controller(spec["controller"], p["controller_seed"])
    evaluation, load = family_reference(p)
    try:
        case = protocol.run_case(
            controller, plant, family_sensor(p), "sine", evaluation=evaluation, load=load, keep_signals=True
        )
    except protocol.PretrainingError as exc:  # the controller refused to compensate: a failed case, not a crash
        # None, not NaN: JSON has no NaN, and NaN != NaN would make identical sweeps compare unequal
        return {
            "rms_error": None,
            "max_error": None,
            "stuck_time_per_crossing": None,
            "crossings": 0,
            "failed": False,
            "error": str(exc),
        }
    out = json_metrics({k: v for k, v in case.metrics.items() if k != "stuck_times"})
    out["crossings"] = len(case.metrics.get("stuck_times", []))
    if pi_scale is not None:
        out["pi_scale"] = pi_scale
    # plant time spent identifying and learning before the scored run
    out["learning_time"] = sum(r.t.size for r in (case.pretrain, case.learning) if r is not None) * presets.PERIOD
    if case.commissioning is not None:
        out["phase"] = case.commissioning["phase"]
        out["commission_reason"] = case.commissioning["reason"]
        g = case.commissioning["identified_gain"]
        out["identified_gain"] = float(g) if np.isfinite(g) else None
    out.update(assess(case, min(plant.torque_limit, controller.pi.output_limit), presets.PERIOD))
    return out


def family_verdicts(rows, judge: str = "neurofuzzy") -> list[dict]:
    """Per case: the criteria of the issue from the paired runs of one drawn plant.

    A case *fails* when the neuro-fuzzy controller (a) cuts PI's stuck time per
    crossing by less than STUCK_CUT, (b) sticks longer than the best of the fixed
    baselines run, (c) is worse than PI by more than WORSE_MARGIN on stuck time,
    RMS or maximum error, or (d) diverged. Cases without both PI and the
    neuro-fuzzy run are skipped. ``judge`` names the controller the criteria are
    applied to (another neuro-fuzzy configuration of the sweep, for an ablation).
    """
    by: dict = {}
    for s, r in rows:
        by.setdefault((s["family"], s["seed"], s["case"]), {})[s["controller"]] = r
    out = []
    for (family, seed, i), runs in sorted(by.items()):
        if "pi" not in runs or judge not in runs:
            continue
        pi, nf = runs["pi"], {k: (float("nan") if v is None else v) for k, v in runs[judge].items()}
        st_pi, st_nf = pi["stuck_time_per_crossing"], nf["stuck_time_per_crossing"]
        cut = _cut(st_nf, st_pi)
        base = {c: runs[c]["stuck_time_per_crossing"] for c in FAMILY_BASELINES if c in runs and c != judge}
        best = min(base, key=lambda c: base[c]) if base else None
        worse = _worse(nf, pi)
        retuned = runs.get("pi_retuned") if judge != "pi_retuned" else None
        v = {
            "family": family,
            "seed": seed,
            "case": i,
            "params": family_draw(seed, i, family),
            "pi_stuck": st_pi,
            "nf_stuck": st_nf,
            "stuck_cut": float(cut),
            "best_baseline": best,
            "best_baseline_stuck": base[best] if best else float("nan"),
            "pi_rms": pi["rms_error"],
            "nf_rms": nf["rms_error"],
            "pi_max": pi["max_error"],
            "nf_max": nf["max_error"],
            "worse_than_pi": worse,
            "diverged": bool(nf.get("failed")),
            "judge": judge,
            "baselines_diverged": [c for c in runs if c != judge and runs[c].get("failed")],
            "controllers": {c: {k: runs[c][k] for k in RUN_KEYS if k in runs[c]} for c in runs},
        }
        if retuned is not None:
            st_rt = retuned["stuck_time_per_crossing"]
            v["retuned"] = {
                "pi_scale": retuned.get("pi_scale"),
                "stuck": st_rt,
                "cut": _cut(st_nf, st_rt),
                "worse": _worse(nf, retuned),
                "diverged": bool(retuned.get("failed")),
            }
        v["cut_ok"] = bool(cut >= STUCK_CUT)
        v["beats_baselines"] = bool(best is None or st_nf <= base[best])
        reasons = []
        if not v["cut_ok"]:
            reasons.append(f"cut {_pct(cut)} < {_pct(STUCK_CUT)}")
        if best is not None and not v["beats_baselines"]:
            reasons.append(f"stuck > {FAMILY_LABELS[best]}")
        if worse:
            # counted as the issue asks; a PI that diverged itself (the family's rule) is said beside it
            note = ""
            if "pi" in v["baselines_diverged"]:
                note = " (PI diverged"
                if "retuned" in v:
                    rt = v["retuned"]
                    note += (
                        f"; the PI retuned ×{rt['pi_scale']:.2f} sticks {_ms(rt['stuck'])} ms, cut {_pct(rt['cut'])}"
                        + (", worse than it: " + ", ".join(rt["worse"]) if rt["worse"] else "")
                    )
                note += ")"
            reasons.append("worse than PI: " + ", ".join(worse) + note)
        if v["diverged"]:
            reasons.append("diverged")
        if nf.get("error"):
            v["cut_ok"] = v["beats_baselines"] = False
            reasons = [f"no compensation: {nf['error']}"]
        elif nf.get("phase") not in (None, "COMPENSATE"):
            reasons.append(f"commissioning ended in {nf['phase']} ({nf.get('commission_reason')})")
        v["reasons"] = reasons
        v["failed"] = bool(reasons)
        out.append(v)
    return out


def _cut(stuck: float, ref_stuck: float) -> float:
    """The fraction of ``ref_stuck`` a stuck time of ``stuck`` cuts (1 when neither sticks, -inf against 0)."""
    return float((1 - stuck / ref_stuck) if ref_stuck > 0 else (1.0 if stuck == 0 else -np.inf))


def _worse(nf: dict, ref: dict) -> list[str]:
    """The metrics on which run ``nf`` is worse than run ``ref`` by more than WORSE_MARGIN."""
    return [
        m
        for m, key in (("stuck", "stuck_time_per_crossing"), ("RMS", "rms_error"), ("max", "max_error"))
        if nf[key] > (1 + WORSE_MARGIN) * ref[key]
    ]


def _pct(x: float) -> str:
    if np.isnan(x):
        return "–"
    return "−∞" if not np.isfinite(x) else f"{100 * x:.0f} %"


def _ratio(a: float, b: float) -> str:
    return f"{a / b:.2f}" if np.isfinite(a) and b > 0 else "–"


def _ms(x: float) -> str:
    if x is None or not np.isfinite(x):
        return "–"
    return f"{1000 * x:.0f}" if 1000 * x >= 100 else f"{1000 * x:.3g}"


def _reference_class(p):
    if p["reference"] == "sine":
        return "sine 0.05–0.15 Hz" if p["frequency"] < 0.15 else "sine 0.15–0.5 Hz"
    return {"fig8": "Fig. 8 sine (0.25 Hz)", "triangle": "triangle 0.05 Hz"}[p["reference"]]


def _bins(edges, fmt):
    """A classifier value -> label over consecutive [lo, hi) bins (the last closed)."""
    labels = [fmt(lo, hi) for lo, hi in itertools.pairwise(edges)]

    def classify(x):
        for hi, label in zip(edges[1:], labels, strict=True):
            if x < hi:
                return label
        return labels[-1]

    return classify, labels


def _factor_axis(name, key, edges):
    classify, labels = _bins(edges, lambda lo, hi: f"×{lo:g}–{hi:g}")
    return name, (lambda p: classify(p[key])), labels


def family_classes():
    """The family member classes of the per-class table: ``[(axis, classify(params) -> label, labels)]``."""
    asym, asym_labels = _bins([0, 0.1, 0.2, 0.3], lambda lo, hi: f"{100 * lo:.0f}–{100 * hi:.0f} %")
    lag, lag_labels = _bins([0, 0.001, 0.003, LAG_MAX], lambda lo, hi: f"{1000 * lo:g}–{1000 * hi:g} ms")
    load, load_labels = _bins([0, 0.17, 0.34, LOAD_MAX], lambda lo, hi: f"{lo:g}–{hi:g} F_c")

    def sensor(p):
        b = p["encoder_bits"]
        return "ideal" if b == 0 else "2^14–2^15" if b <= 15 else "2^16–2^17" if b <= 17 else "2^18–2^20"

    return [
        _factor_axis("inertia J", "inertia_factor", [0.5, 1.0, 2.0, 3.0]),
        _factor_axis("damping B", "damping_factor", [0.3, 0.6, 1.2, 2.0]),
        _factor_axis("Coulomb level F_c", "coulomb_factor", [0.5, 0.83, 1.17, 1.5]),
        _factor_axis("Stribeck velocity w_s", "stribeck_velocity_factor", [0.5, 1.0, 2.0]),
        ("asymmetry, F(−)/F(+) − 1 either way", lambda p: asym(abs(p["asymmetry"])), asym_labels),
        ("actuator lag τ", lambda p: lag(p["torque_lag"]), lag_labels),
        (
            "delay",
            lambda p: f"{p['delay']} period{'s' if p['delay'] != 1 else ''}",
            [f"{d} period{'s' if d != 1 else ''}" for d in range(DELAY_MAX + 1)],
        ),
        ("sensor (counts/rev)", sensor, ["ideal", "2^14–2^15", "2^16–2^17", "2^18–2^20"]),
        ("load step T_d, either sign", lambda p: load(abs(p["load_factor"])), load_labels),
        (
            "reference",
            _reference_class,
            ["Fig. 8 sine (0.25 Hz)", "sine 0.05–0.15 Hz", "sine 0.15–0.5 Hz", "triangle 0.05 Hz"],
        ),
    ]


def describe_case(p: dict) -> str:
    """A one-line account of drawn parameters, for the failure list."""
    sensor = "ideal" if p["encoder_bits"] == 0 else f"2^{p['encoder_bits']} + {1000 * p['noise_std']:.1f} mrad/s"
    ref = {"fig8": "Fig. 8 sine", "triangle": "triangle 0.05 Hz"}.get(p["reference"], f"sine {p['frequency']:.3g} Hz")
    return (
        f"J×{p['inertia_factor']:.2f} B×{p['damping_factor']:.2f} F_c×{p['coulomb_factor']:.2f} "
        f"F_s×{p['breakaway_factor']:.2f} w_s×{p['stribeck_velocity_factor']:.2f} "
        f"asym {100 * p['asymmetry']:+.0f} % τ {1000 * p['torque_lag']:.1f} ms delay {p['delay']} "
        f"{sensor}, load {p['load_factor']:+.2f} F_c, {ref}"
    )


def _nanmedian(x) -> float:
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return float(np.median(x)) if x.size else float("nan")


def _g(x: float) -> str:
    return f"{x:.0f}" if abs(x) >= 100 else f"{x:.3g}"


def _share(vs, key) -> str:
    n = len(vs)
    k = sum(1 for v in vs if v[key])
    return f"{k}/{n} ({100 * k / n:.0f} %)" if n else "–"


def _retuned_note(verdicts) -> str:
    """Beside the count of cases worse than a PI that diverged: how many are worse than the retuned PI too."""
    vs = [v for v in verdicts if v["worse_than_pi"] and "pi" in v["baselines_diverged"] and "retuned" in v]
    if not vs:
        return ""
    return f"; worse than the PI retuned by commissioning in {sum(bool(v['retuned']['worse']) for v in vs)} of them"


def _retuned_paragraph(verdicts, judge_label: str) -> str:
    """The same criteria against the PI the commissioning retunes (``retuned_pi``), when the sweep ran it."""
    vs = [v for v in verdicts if "retuned" in v]
    if not vs:
        return ""
    scaled = sum(1 for v in vs if (v["retuned"]["pi_scale"] or 1.0) < 1.0)
    pi_div = sum("pi" in v["baselines_diverged"] for v in vs)
    rt_div = sum(v["retuned"]["diverged"] for v in vs)
    cut = sum(v["retuned"]["cut"] >= STUCK_CUT for v in vs)
    worse = [v["case"] for v in vs if v["retuned"]["worse"]]
    return (
        f"Against the PI retuned by commissioning (the paper PI with Kp and Ki × the scale the {judge_label} "
        f"controller's commissioning chose on the drive, run as a plain PI; scaled below 1 on {scaled} of "
        f"{len(vs)} drives), which diverged in {rt_div} cases where the nominal PI diverged in {pi_div}: the "
        f"{judge_label} controller cuts its stuck time by ≥ {_pct(STUCK_CUT)} in {cut}/{len(vs)} cases and is "
        f"worse than it by > {_pct(WORSE_MARGIN)} in {len(worse)}"
        + (f" (case{'s' if len(worse) > 1 else ''} {', '.join(map(str, worse))})" if worse else "")
        + ". The issue's criteria above are against the nominal PI.\n\n"
    )


def family_markdown(rows, command: str, judge: str = "neurofuzzy") -> str:
    """The summary: targets, per-controller medians, the per-class table and every failing case."""
    verdicts = family_verdicts(rows, judge)
    buf = io.StringIO()
    p = buf.write
    n = len(verdicts)
    spec0 = rows[0][0] if rows else {}
    ctrls = [c for c in FAMILY_CONTROLLERS + FAMILY_OPTIONAL if any(s["controller"] == c for s, _ in rows)]
    avail = actuator_axes_available()
    p(
        f"Produced by `{command}`: {n} drawn drives (family `{spec0.get('family')}`, seed {spec0.get('seed')}); "
        "J ×0.5–3 and B ×0.3–2 (log-uniform), F_c and F_s ×0.5–1.5 (F_s ≥ F_c), w_s ×0.5–2, the negative "
        "direction's levels ±30 % of the positive's, first-order actuator lag 0–5 ms, delay 0–2 periods, "
        f"an ideal sensor in {_pct(IDEAL_FRACTION)} of the cases and otherwise an encoder of 2^14–2^20 counts/rev "
        f"differentiated over the period plus 0–{1000 * ENCODER_NOISE_MAX:g} mrad/s noise, a load step of up to "
        "±F_c/2 during the scored run; references: the Fig. 8 sine, a sine of 0.05–0.5 Hz (log-uniform), the "
        "0.05 Hz triangle (a third each). Every controller at its nominal (paper preset) parameters, the PI "
        "retuned by commissioning apart (below).\n\n"
    )
    missing = [a for a, ok in avail.items() if not ok]
    if missing:
        p(f"**Not in this build**: `Plant` has no {' / '.join(missing)}; those axes ran at 0.\n\n")
    if not verdicts:
        p("No case has both PI and the neuro-fuzzy controller: no criteria to report.\n\n")
    else:
        cut = sum(v["cut_ok"] for v in verdicts)
        beat = sum(v["beats_baselines"] for v in verdicts)
        worse = sum(bool(v["worse_than_pi"]) for v in verdicts)
        worse_diverged = sum(bool(v["worse_than_pi"]) and "pi" in v["baselines_diverged"] for v in verdicts)
        div = sum(v["diverged"] for v in verdicts)
        t = FAMILY_TARGETS
        p(
            f"### Targets ({FAMILY_LABELS[judge]}, per case)\n\n"
            "| criterion | target | measured | met |\n|---|---:|---:|:---:|\n"
        )
        p(
            f"| stuck time per crossing cut by ≥ {_pct(STUCK_CUT)} against PI | ≥ {_pct(t['stuck_cut'])} of cases | "
            f"{cut}/{n} ({100 * cut / n:.1f} %) | {'yes' if cut / n >= t['stuck_cut'] else '**no**'} |\n"
        )
        p(
            f"| stuck time ≤ the best of {', '.join(FAMILY_LABELS[c] for c in FAMILY_BASELINES)} | "
            f"≥ {_pct(t['beats_baselines'])} of cases | {beat}/{n} ({100 * beat / n:.1f} %) | "
            f"{'yes' if beat / n >= t['beats_baselines'] else '**no**'} |\n"
        )
        p(
            f"| worse than PI by > {_pct(WORSE_MARGIN)} on stuck time, RMS or max error | 0 cases | {worse}"
            + (f" (PI itself diverged in {worse_diverged}{_retuned_note(verdicts)})" if worse_diverged else "")
            + f" | {'yes' if worse == 0 else '**no**'} |\n"
        )
        p(f"| diverged | 0 cases | {div} | {'yes' if div == 0 else '**no**'} |\n")
        lt = [v["controllers"][judge].get("learning_time") for v in verdicts]
        lt = [x for x in lt if x is not None]
        if lt:
            p(
                f"| identification + learning, plant time before the scored run | ≤ {LEARNING_BUDGET:g} s | "
                f"{min(lt):g}–{max(lt):g} s | {'yes' if max(lt) <= LEARNING_BUDGET + 1e-9 else '**no**'} |\n"
            )
        p("\n")
        p(_retuned_paragraph(verdicts, FAMILY_LABELS[judge]))
        phases = [v["controllers"][judge].get("phase") for v in verdicts]
        if any(phases):
            p(
                "Commissioning of the neuro-fuzzy controller ended in: "
                + ", ".join(f"{name} {phases.count(name)}" for name in sorted({x for x in phases if x}))
                + ".\n\n"
            )
        refused = sum(1 for v in verdicts if v["controllers"][judge].get("error"))
        if refused:
            p(
                f"In {refused} of those cases the neuro-fuzzy controller refused to compensate (identification "
                "failed its check); they count as failing the first two criteria.\n\n"
            )
        bdiv = sorted({c for v in verdicts for c in v["baselines_diverged"]})
        p(
            f"Failing cases (any criterion): {sum(v['failed'] for v in verdicts)}/{n}. Other controllers that "
            f"diverged somewhere: {', '.join(bdiv) if bdiv else 'none'}.\n\n"
        )
    p(
        "### Per controller: median (25 %–75 %) over the cases\n\n| controller | stuck / crossing [ms] | RMS [rad/s] | "
        "max error [rad/s] | diverged |\n|---|---:|---:|---:|---:|\n"
    )
    for c in ctrls:
        rs = [r for s, r in rows if s["controller"] == c]
        cells = []
        for key, scale in (("stuck_time_per_crossing", 1000.0), ("rms_error", 1.0), ("max_error", 1.0)):
            x = np.array([np.nan if r.get(key) is None else r[key] for r in rs], float) * scale
            x = x[np.isfinite(x)]
            q1, q3 = np.percentile(x, [25, 75]) if x.size else (0, 0)
            cells.append("–" if x.size == 0 else f"{_g(np.median(x))} ({_g(q1)}–{_g(q3)})")
        p(f"| {FAMILY_LABELS[c]} | " + " | ".join(cells) + f" | {sum(bool(r.get('failed')) for r in rs)}/{len(rs)} |\n")
    p("\n")
    if verdicts:
        p(
            "### Per family member class\n\nEach axis splits the same cases; stuck times are medians over the class "
            "[ms].\n\n| axis | class | cases | cut ≥ " + _pct(STUCK_CUT) + " | ≤ best baseline | worse than PI | "
            "diverged | "
            "PI stuck | best baseline stuck | NF stuck |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n"
        )
        for axis, classify, labels in family_classes():
            groups: dict[str, list[dict]] = {label: [] for label in labels}
            for v in verdicts:
                groups.setdefault(classify(v["params"]), []).append(v)
            for label, vs in groups.items():
                if not vs:
                    continue
                med = [_nanmedian([v[k] for v in vs]) for k in ("pi_stuck", "best_baseline_stuck", "nf_stuck")]
                p(
                    f"| {axis} | {label} | {len(vs)} | {_share(vs, 'cut_ok')} | {_share(vs, 'beats_baselines')} | "
                    f"{sum(bool(v['worse_than_pi']) for v in vs)} | {sum(v['diverged'] for v in vs)} | "
                    + " | ".join(_ms(x) for x in med)
                    + " |\n"
                )
        p("\n")
        failed = [v for v in verdicts if v["failed"]]
        p(f"### Failing cases ({len(failed)} of {n}), every one\n\n")
        if failed:
            p(
                "Stuck times per crossing [ms]; NF/PI: the neuro-fuzzy RMS and max error over PI's.\n\n"
                "| case | drawn drive | PI stuck | best baseline stuck | NF stuck | cut | NF/PI RMS | NF/PI max | "
                "failed on |\n|---:|---|---:|---:|---:|---:|---:|---:|---|\n"
            )
            for v in failed:
                best = (
                    f"{_ms(v['best_baseline_stuck'])} ({FAMILY_LABELS[v['best_baseline']]})"
                    if v["best_baseline"]
                    else "–"
                )
                p(
                    f"| {v['case']} | {describe_case(v['params'])} | {_ms(v['pi_stuck'])} | {best} | "
                    f"{_ms(v['nf_stuck'])} | {_pct(v['stuck_cut'])} | {_ratio(v['nf_rms'], v['pi_rms'])} | "
                    f"{_ratio(v['nf_max'], v['pi_max'])} | {'; '.join(v['reasons'])} |\n"
                )
        else:
            p("None.\n")
        p("\n")
    return buf.getvalue()


def write_family_outputs(out_dir, rows, command: str, judge: str = "neurofuzzy") -> None:
    """``summary.md``, ``cases.csv`` (one row per case: drawn parameters, every controller, the verdicts)."""
    out_dir = Path(out_dir)
    verdicts = family_verdicts(rows, judge)
    (out_dir / "summary.md").write_text(family_markdown(rows, command, judge), encoding="utf-8")
    if not verdicts:
        return
    pkeys = list(verdicts[0]["params"])
    ctrls = [c for c in FAMILY_CONTROLLERS + FAMILY_OPTIONAL if c in verdicts[0]["controllers"]]
    mkeys = tuple(k for k in RUN_KEYS if k != "error")
    with open(out_dir / "cases.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(
            ["case", "seed"]
            + pkeys
            + [f"{c}_{k}" for c in ctrls for k in mkeys]
            + [
                "stuck_cut",
                "best_baseline",
                "cut_ok",
                "beats_baselines",
                "worse_than_pi",
                "diverged",
                "failed",
                "reasons",
            ]
        )
        for v in verdicts:
            w.writerow(
                [v["case"], v["seed"]]
                + [v["params"][k] for k in pkeys]
                + [v["controllers"].get(c, {}).get(k, "") for c in ctrls for k in mkeys]
                + [
                    v["stuck_cut"],
                    v["best_baseline"] or "",
                    v["cut_ok"],
                    v["beats_baselines"],
                    ";".join(v["worse_than_pi"]),
                    v["diverged"],
                    v["failed"],
                    "; ".join(v["reasons"]),
                ]
            )


DOC_BEGIN = "<!-- fricomp montecarlo --family {family}: begin (generated, do not edit by hand) -->"
DOC_END = "<!-- fricomp montecarlo --family {family}: end -->"


def update_doc(path, family: str, markdown: str) -> None:
    """Replace the generated block of ``family`` in the Markdown file ``path`` (its markers must be there)."""
    from fricomp._io import atomic_write_text

    path = Path(path)
    text = path.read_text(encoding="utf-8")
    begin, end = DOC_BEGIN.format(family=family), DOC_END.format(family=family)
    i, j = text.find(begin), text.find(end)
    if i < 0 or j < i:
        raise ValueError(f"{path}: no generated block for family {family!r} (the lines {begin!r} ... {end!r})")
    atomic_write_text(path, text[: i + len(begin)] + "\n\n" + markdown.rstrip() + "\n\n" + text[j:])


def run_family(
    out_dir,
    *,
    family: str = "drives",
    cases: int = 200,
    seed: int = 1,
    controllers=FAMILY_CONTROLLERS,
    workers=None,
    scheduler=None,
    progress=True,
    state_file=None,
    command: str | None = None,
    judge: str = "neurofuzzy",
):
    """Run the family sweep and write its outputs into ``out_dir`` (which must exist)."""
    out_dir = Path(out_dir)
    command = command or f"fricomp montecarlo --family {family} --cases {cases} --seed {seed}"
    specs = family_specs(cases, seed, controllers, family)
    state = Path(state_file) if state_file is not None else out_dir / "cases.jsonl"
    outcome = run_sweep(
        specs,
        family_case,
        state,
        workers=workers,
        scheduler=scheduler,
        progress=progress,
        description=f"family {family}",
    )
    rows = list(zip(specs, outcome.results, strict=True))
    write_family_outputs(out_dir, rows, command, judge)
    if state != out_dir / "cases.jsonl":
        copy_records(state, out_dir / "cases.jsonl", {s["id"] for s in specs})
    return rows, outcome


# --------------------------------------------------------------------------- CLI


def _refuse_repeats(option: str, names) -> None:
    twice = sorted({x for x in names if names.count(x) > 1})
    if twice:
        raise UsageError(f"{option}: {', '.join(twice)} listed more than once, got {','.join(names)}")


def _cmd_family(args) -> int:
    if args.family not in FAMILIES:
        raise UsageError(f"--family: unknown {args.family!r} (known: {', '.join(FAMILIES)})")
    given = [f"--{k}" for k in ("friction", "reference", "sensors") if getattr(args, k) is not None]
    if given:
        raise UsageError(f"{given[0]}: not with --family (the family draws it per case)")
    known = FAMILY_CONTROLLERS + FAMILY_OPTIONAL
    controllers = FAMILY_CONTROLLERS if args.controllers is None else tuple(x for x in args.controllers.split(",") if x)
    bad = [c for c in controllers if c not in known]
    if bad or not controllers:
        raise UsageError(f"--controllers: unknown {', '.join(bad) or '(none)'} (known: {', '.join(known)})")
    _refuse_repeats("--controllers", controllers)
    judge = args.judge or "neurofuzzy"
    if judge not in controllers:
        raise UsageError(f"--judge: {judge!r} is not among the controllers run ({','.join(controllers)})")
    doc = None
    if args.doc is not None:  # checked whole before the run: after it, a bad file was a traceback
        doc = Path(args.doc)
        begin, end = DOC_BEGIN.format(family=args.family), DOC_END.format(family=args.family)
        if not doc.is_file():
            raise UsageError(f"--doc: {doc} is not a file")
        try:
            text = doc.read_text(encoding="utf-8")
        except OSError as exc:
            raise UsageError(f"--doc: {doc}: {exc.strerror or exc}") from None
        except UnicodeDecodeError as exc:
            raise UsageError(f"--doc: {doc} is not UTF-8 text (byte {exc.start})") from None
        i, j = text.find(begin), text.find(end)
        if i < 0 or j < i:
            raise UsageError(f"--doc: {doc} has no generated block for family {args.family!r} ({begin} ... {end})")
    target = Path(args.out) / f"family-{args.family}"
    command = f"fricomp montecarlo --family {args.family} --cases {args.cases} --seed {args.seed}"
    if args.controllers is not None:
        command += f" --controllers {','.join(controllers)}"
    if args.judge is not None:
        command += f" --judge {judge}"

    def body(tmp, state):
        _, outcome = run_family(
            tmp,
            family=args.family,
            cases=args.cases,
            seed=args.seed,
            controllers=controllers,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.quiet,
            state_file=state,
            command=command,
            judge=judge,
        )
        return outcome

    rc = run_cli_sweep(args, target, body, f"family-{args.family}")
    if doc is not None:
        update_doc(doc, args.family, (target / "summary.md").read_text(encoding="utf-8"))
        if not args.quiet:
            print(f"updated {doc}")
    return rc


MAX_CASES = 100_000
"""``--cases`` at most: every case's specification is drawn before the run (0.4-9 kB each, per
controller and sensor), so 1e11 cases filled gigabytes of memory in a minute and never ran."""


def _cmd_montecarlo(args) -> int:
    if args.cases < 1:
        raise UsageError(f"--cases: must be >= 1, got {args.cases}")
    if args.cases > MAX_CASES:
        raise UsageError(f"--cases: must be <= {MAX_CASES}, got {args.cases}")
    if args.seed < 0:  # numpy's SeedSequence takes non-negative integers only
        raise UsageError(f"--seed: must be >= 0, got {args.seed}")
    if args.family is not None:
        return _cmd_family(args)
    if args.doc is not None or args.judge is not None:
        raise UsageError(f"{'--doc' if args.doc is not None else '--judge'}: only with --family")
    args.controllers = ",".join(CONTROLLERS) if args.controllers is None else args.controllers
    args.sensors = ",".join(SENSORS) if args.sensors is None else args.sensors
    args.friction = "stribeck" if args.friction is None else args.friction
    args.reference = "sine" if args.reference is None else args.reference
    controllers = tuple(x for x in args.controllers.split(",") if x)
    bad = [c for c in controllers if c not in CONTROLLERS]
    if bad or not controllers:
        raise UsageError(f"--controllers: unknown {', '.join(bad) or '(none)'} (known: {', '.join(CONTROLLERS)})")
    _refuse_repeats("--controllers", controllers)
    sensors = tuple(x for x in args.sensors.split(",") if x)
    bad = [x for x in sensors if x not in SENSORS]
    if bad or not sensors:
        raise UsageError(f"--sensors: unknown {', '.join(bad) or '(none)'} (known: {', '.join(SENSORS)})")
    _refuse_repeats("--sensors", sensors)
    if args.friction not in FRICTIONS:
        raise UsageError(f"--friction: unknown {args.friction!r} (known: {', '.join(FRICTIONS)})")
    if args.reference not in protocol.REFERENCE_KINDS:
        raise UsageError(f"--reference: unknown {args.reference!r} (known: {', '.join(protocol.REFERENCE_KINDS)})")
    # the cases draw 0..max: a plant at the maximum is what the C core must accept
    check_plant_options(torque_lag=("--max-lag", args.max_lag), delay=("--max-delay", args.max_delay))
    target = Path(args.out) / "montecarlo"
    command = (
        f"fricomp montecarlo --cases {args.cases} --seed {args.seed} --friction {args.friction} "
        f"--reference {args.reference} --controllers {','.join(controllers)} --sensors {','.join(sensors)}"
    )
    command += f" --max-lag {args.max_lag:g}" if args.max_lag else ""
    command += f" --max-delay {args.max_delay}" if args.max_delay else ""

    def body(tmp, state):
        _, outcome = run_montecarlo(
            tmp,
            cases=args.cases,
            seed=args.seed,
            controllers=controllers,
            friction=args.friction,
            reference=args.reference,
            sensors=sensors,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.quiet,
            state_file=state,
            plots=not args.no_plots,
            command=command,
            max_lag=args.max_lag,
            max_delay=args.max_delay,
        )
        return outcome

    return run_cli_sweep(args, target, body, "montecarlo")


def add_cli(subparsers, parents=()) -> None:
    """Register ``fricomp montecarlo`` on the CLI's subparsers."""
    p = subparsers.add_parser(
        "montecarlo",
        parents=list(parents),
        help="robustness over randomised plants and frictions",
        description="Run N randomised, seeded plants (J, B ±30 %, friction levels ±50 %, Stribeck velocity "
        "×0.5-2) per controller, with an ideal sensor and with an encoder + noise, into DIR/montecarlo/: "
        "summary.md (failure counts, medians), cases.csv, boxplots. An interrupted run resumes where it stopped "
        "(DIR/.montecarlo.*.cases.jsonl).",
    )
    p.add_argument(
        "--cases", type=int, default=200, metavar="N", help=f"randomised plants (default 200, at most {MAX_CASES})"
    )
    p.add_argument("--seed", type=int, default=1, metavar="S", help="seed of the draw (default 1)")
    p.add_argument(
        "--family",
        default=None,
        metavar="NAME",
        help="a family of drawn drives instead: 'drives' (J x0.5-3, B x0.3-2, friction +-50 %%, "
        "asymmetry, actuator lag, delay, encoders, load steps, sines and a triangle) into "
        "DIR/family-NAME/: summary.md with the targets, the per-class table and every failing case",
    )
    p.add_argument(
        "--doc",
        default=None,
        metavar="FILE",
        help="with --family: also replace the family's generated block in FILE (docs/benchmark.md)",
    )
    p.add_argument(
        "--judge",
        default=None,
        metavar="NAME",
        help="with --family: the controller the criteria are applied to (default neurofuzzy)",
    )
    p.add_argument(
        "--controllers",
        default=None,
        metavar="LIST",
        help=f"comma-separated (default: all: {','.join(CONTROLLERS)}; with --family: "
        f"{','.join(FAMILY_CONTROLLERS)}, optional {','.join(FAMILY_OPTIONAL)})",
    )
    p.add_argument(
        "--friction",
        default=None,
        metavar="MODEL",
        help="friction family to randomise (default stribeck, the paper preset)",
    )
    p.add_argument("--reference", default=None, metavar="KIND", help="sine (default), step or triangle")
    p.add_argument("--sensors", default=None, metavar="LIST", help="ideal,encoder (default both)")
    p.add_argument(
        "--max-lag",
        type=float,
        default=0.0,
        metavar="SECONDS",
        help="add a torque lag uniform in [0, SECONDS] to every plant (default 0: none)",
    )
    p.add_argument(
        "--max-delay",
        type=int,
        default=0,
        metavar="N",
        help="add a transport delay uniform in 0..N control periods (default 0: none)",
    )
    add_common_sweep_arguments(p)
    p.add_argument("--no-plots", action="store_true", help="tables only")
    p.set_defaults(handler=_cmd_montecarlo)
