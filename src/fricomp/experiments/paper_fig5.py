"""The paper's Fig. 5: (a) the PI step response with and without friction, (b) the friction curve.

Paper preset (:mod:`fricomp.presets`): the eq. (13) motor, PI Kp = 4, Ki = 2 at
1 kHz, a 1 rad/s step for 10 s; friction is the Stribeck model F_c = 0.3 N·m,
F_s = 0.5 N·m, w_s = 0.05 rad/s, delta = 2. The same PI runs on the plant
without friction and with it. The paper's claim is qualitative ("performance is
degraded by the nonlinear friction"); ``metrics.json`` puts numbers on it.

Writes ``fig5.png``, ``pi_no_friction.csv``, ``pi_friction.csv`` (every signal
of ``Result.to_csv``), ``friction.csv`` (velocity, torque) and ``metrics.json``.

Examples
--------
>>> import tempfile, pathlib
>>> from fricomp.experiments import paper_fig5
>>> from fricomp.progress import Progress
>>> with tempfile.TemporaryDirectory() as d:
...     m = paper_fig5.run(pathlib.Path(d), Progress())
>>> m["pi_friction"]["iae"] > m["pi_no_friction"]["iae"]
True
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fricomp.experiments import common
from fricomp.experiments.common import Experiment
from fricomp.progress import Progress

__all__ = ["run", "friction_curve", "EXPERIMENT", "CURVE_RANGE"]

CURVE_RANGE = 1.0  # rad/s: the curve of panel (b) spans ±CURVE_RANGE
CURVE_POINTS = 801  # per sign; dense near zero where the Stribeck dip is


def friction_curve(friction, limit: float = CURVE_RANGE, points: int = CURVE_POINTS):
    """Steady friction T_f(w) on ±``limit`` rad/s, excluding w = 0 (where it is set by stiction).

    The grid is geometric towards zero on each side so the Stribeck region
    (a few w_s) is resolved. Returns (velocity, torque), velocity increasing.

    Examples
    --------
    >>> from fricomp.friction import Stribeck
    >>> w, tf = friction_curve(Stribeck(0.3, 0.5, 0.05), points=50)
    >>> round(float(tf[np.argmin(abs(w - 1e-4))]), 3), round(float(tf[-1]), 3)
    (0.5, 0.3)
    """
    positive = np.geomspace(1e-4 * limit, limit, points)
    velocity = np.concatenate([-positive[::-1], positive])
    return velocity, np.asarray(friction.steady(velocity), dtype=float)


def _plot(no_friction, with_friction, friction, velocity, torque, path: Path) -> None:
    plt = common.plots.plt
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [1.25, 1]})

    ax_a.plot(no_friction.t, no_friction.reference, "k--", lw=1, label="reference $\\omega_d$")
    ax_a.plot(no_friction.t, no_friction.velocity, color="C0", lw=1.5, label="PI, without friction")
    ax_a.plot(with_friction.t, with_friction.velocity, color="C3", lw=1.5, label="PI, with Stribeck friction")
    ax_a.set(
        xlabel="time [s]",
        ylabel="velocity $\\omega$ [rad/s]",
        xlim=(0, no_friction.t.size * no_friction.period),
        ylim=(0, 1.1),
        title="(a) PI step response, Kp = 4, Ki = 2",
    )
    ax_a.grid(True, alpha=0.3)
    ax_a.legend(loc="lower right", fontsize=8)
    # The proportional jump takes ~10 ms; the inset shows it, the main axes the slow integral part.
    ins = ax_a.inset_axes([0.38, 0.32, 0.34, 0.34])
    early = no_friction.t <= 0.05
    ins.plot(no_friction.t[early] * 1e3, no_friction.velocity[early], color="C0", lw=1.2)
    ins.plot(with_friction.t[early] * 1e3, with_friction.velocity[early], color="C3", lw=1.2)
    ins.set_xlabel("time [ms]", fontsize=7)
    ins.tick_params(labelsize=7)
    ins.grid(True, alpha=0.3)

    neg, pos = velocity < 0, velocity > 0
    for side in (neg, pos):
        ax_b.plot(velocity[side], torque[side], color="C3", lw=1.6)
    fs, fc = friction.breakaway, friction.coulomb
    ax_b.plot([0, 0], [-fs, fs], color="C3", lw=3, alpha=0.45, solid_capstyle="butt")
    for level, name in ((fs, "$F_s$"), (fc, "$F_c$")):
        for sign in (1, -1):
            ax_b.axhline(sign * level, color="0.5", ls=":", lw=0.9)
        ax_b.annotate(
            f"{name} = {level:g} N·m",
            (CURVE_RANGE, level),
            xytext=(-4, 3),
            textcoords="offset points",
            ha="right",
            fontsize=8,
        )
    ax_b.annotate(
        "stiction at rest:\n$|T - T_d| \\leq F_s$",
        (0, -fs * 0.6),
        xytext=(0.12, -0.2),
        fontsize=8,
        arrowprops={"arrowstyle": "->", "lw": 0.8},
    )
    ax_b.annotate(
        f"Stribeck dip, $\\omega_s$ = {friction.stribeck_velocity:g} rad/s",
        (friction.stribeck_velocity, float(friction.steady(friction.stribeck_velocity))),
        xytext=(0.2, 0.42),
        fontsize=8,
        arrowprops={"arrowstyle": "->", "lw": 0.8},
    )
    ax_b.axhline(0, color="k", lw=0.6)
    ax_b.axvline(0, color="k", lw=0.6)
    ax_b.set(
        xlabel="velocity $\\omega$ [rad/s]",
        ylabel="friction torque $T_f$ [N·m]",
        xlim=(-CURVE_RANGE, CURVE_RANGE),
        ylim=(-1.35 * fs, 1.35 * fs),
        title="(b) nonlinear friction $T_f(\\omega)$ (Stribeck)",
    )
    ax_b.grid(True, alpha=0.3)
    fig.tight_layout()
    common.save_figure(fig, path)


def run(out_dir: Path, progress: Progress) -> dict:
    """Simulate both runs and write the figure, CSVs and metrics into ``out_dir``.

    Returns
    -------
    dict
        ``pi_no_friction`` and ``pi_friction`` (step metrics), ``degradation``
        (with-friction minus without, and IAE ratio), ``friction`` and ``preset``.
    """
    out_dir = Path(out_dir)
    friction = common.paper_friction()
    controller = common.paper_controller()
    reference = common.paper_step()
    runs = {}
    for name, plant in (("pi_no_friction", common.paper_plant(False)), ("pi_friction", common.paper_plant(True))):
        res = common.simulate(plant, controller, reference, period=common.PERIOD, progress=progress)
        common.write_csv(res, out_dir / f"{name}.csv")
        runs[name] = res
    velocity, torque = friction_curve(friction)
    common.write_columns(out_dir / "friction.csv", {"velocity": velocity, "torque": torque})
    _plot(runs["pi_no_friction"], runs["pi_friction"], friction, velocity, torque, out_dir / "fig5.png")

    metrics = {name: common.step_metrics(res) for name, res in runs.items()}
    a, b = metrics["pi_no_friction"], metrics["pi_friction"]
    metrics["degradation"] = {
        "iae_ratio": b["iae"] / a["iae"],
        "rise_time_increase": b["rise_time"] - a["rise_time"],
        "settling_time_increase": b["settling_time"] - a["settling_time"],
        "velocity_at_1s": {
            "no_friction": float(np.interp(1.0, runs["pi_no_friction"].t, runs["pi_no_friction"].velocity)),
            "friction": float(np.interp(1.0, runs["pi_friction"].t, runs["pi_friction"].velocity)),
        },
    }
    metrics["friction"] = friction.to_dict()
    plant = common.paper_plant()
    metrics["preset"] = {
        "inertia": plant.inertia,
        "damping": plant.damping,
        "torque_limit": plant.torque_limit,
        "kp": controller.pi.kp,
        "ki": controller.pi.ki,
        "period": common.PERIOD,
        "step_amplitude": common.STEP_AMPLITUDE,
        "duration": reference.size * common.PERIOD,
    }
    common.write_json(out_dir / "metrics.json", metrics)
    return metrics


EXPERIMENT = Experiment(
    name="paper-fig5",
    output="paper/fig5",
    run=run,
    description="Fig. 5: PI step response with/without Stribeck friction, and the friction curve",
)
