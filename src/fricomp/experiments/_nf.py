"""Shared by paper-fig6 and paper-fig8: run PI and neuro-fuzzy on one protocol case and write the outputs."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fricomp import presets, protocol
from fricomp.controllers import PIController
from fricomp.experiments import common
from fricomp.runtime import Simulation
from fricomp.signals import COLUMNS, NEUROFUZZY_ONLY

__all__ = [
    "run_pair",
    "write_pair",
    "run_and_write",
    "finish",
    "jacobian_figure",
    "learning_curve",
    "plot_learning_curve",
    "protocol_summary",
]


def run_pair(kind: str, progress, seed: int = 1):
    """PI and the neuro-fuzzy controller (same PI gains) on the paper preset for reference `kind`."""
    plant, sensor = presets.paper_plant(), presets.paper_sensor(seed)
    pi = protocol.run_case(PIController(pi=presets.paper_pi()), plant, sensor, kind, progress=progress)
    nf = protocol.run_case(
        presets.paper_neurofuzzy_controller(seed), plant, sensor, kind, true_jacobian=True, progress=progress
    )
    return pi, nf


def run_and_write(kind: str, out_dir: Path, progress, window: float):
    """What both figures start with: :func:`run_pair` on `kind`, its CSVs (:func:`write_pair`), the learning
    curve in windows of `window` s and jacobian.png; returns ``(pi, nf, curve, jacobian_stats)``."""
    pi, nf = run_pair(kind, progress)
    write_pair(out_dir, pi, nf)
    return pi, nf, learning_curve(nf, window=window), jacobian_figure(nf, out_dir / "jacobian.png")


def finish(fig, figure_path: Path, metrics: dict) -> dict:
    """What both figures end with: the figure laid out and saved, `metrics` into metrics.json beside it."""
    fig.tight_layout()
    common.save_figure(fig, figure_path)
    common.write_json(figure_path.parent / "metrics.json", metrics)
    return metrics


def _window_rms(error, n):
    blocks = error.size // n
    return np.sqrt(np.mean(error[: blocks * n].reshape(blocks, n) ** 2, axis=1))


def learning_curve(case, window: float, seed: int = 1) -> dict:
    """RMS tracking error in consecutive windows of the learning phase, beside PI on the same signal.

    Also the NNI's one-step prediction error per second of pre-training.
    """
    learn = case.learning
    n = int(round(window / learn.period))
    rms = _window_rms(learn.error, n)
    pi_run = Simulation(
        presets.paper_plant(), PIController(pi=presets.paper_pi()), presets.paper_sensor(seed), learn.period
    ).run(learn.reference)
    pi_rms = _window_rms(pi_run.error, n)
    blocks = rms.size
    pre = case.pretrain
    m = int(round(1.0 / pre.period))
    nni_err = (pre.measured - pre.nni_output)[2:]
    pb = nni_err.size // m
    nni_rms = np.sqrt(np.mean(nni_err[: pb * m].reshape(pb, m) ** 2, axis=1))
    return {
        "window_end": ((np.arange(blocks) + 1) * window).tolist(),
        "rms_error": rms.tolist(),
        "pi_rms_error": pi_rms.tolist(),
        "nni_window_end": (np.arange(pb) + 1).tolist(),
        "nni_rms_error": nni_rms.tolist(),
    }


def jacobian_figure(case, path: Path) -> dict:
    """The NNI's dw-hat/dT over pre-training, learning and evaluation against the plant's true sensitivity."""
    plt = common.plots.plt
    segs = [("pre-training", case.pretrain), ("learning", case.learning), ("evaluation", case.result)]
    fig, ax = plt.subplots(figsize=(9, 3.6))
    t0 = 0.0
    stats: dict[str, dict[str, float] | float] = {}
    for name, r in segs:
        t = t0 + r.t
        ax.plot(t, r.true_jacobian, color="0.6", lw=0.6, label="plant (true)" if name == "pre-training" else None)
        ax.plot(t, r.jacobian, lw=1.0, label=f"NNI, {name}")
        moving = r.true_jacobian > 0
        stats[name] = {
            "nni_median": float(np.median(r.jacobian[2:])),
            "true_median_moving": float(np.median(r.true_jacobian[moving])) if moving.any() else 0.0,
            "stuck_fraction": float(1 - moving.mean()),
        }
        ax.axvline(t0, color="k", lw=0.5)
        t0 = t[-1] + r.period
    floor = presets.JACOBIAN_FLOOR_FRACTION * protocol.identified_jacobian(case.pretrain)
    ax.axhline(floor, color="r", ls=":", lw=1, label=f"floor used by the NFN update ({floor:.3f})")
    ax.set_xlabel("time [s] (pre-training | learning | evaluation)")
    ax.set_ylabel("dw/dT(k-1) [(rad/s)/(N·m)]")
    ax.set_ylim(-0.05, 0.12)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower left", ncol=2)
    ax.set_title("Identifier Jacobian against the simulator's true sensitivity (0 while stuck)")
    common.save_figure(fig, path)
    stats["floor"] = floor
    return stats


def write_pair(out_dir: Path, pi, nf) -> None:
    common.write_csv(
        pi.result,
        out_dir / "pi.csv",
        columns=[c for c in COLUMNS if c not in ("load", *NEUROFUZZY_ONLY)],
    )
    common.write_csv(
        nf.result,
        out_dir / "nf.csv",
        columns=[c for c in COLUMNS if c != "load"] + ["true_jacobian"],
    )
    common.write_csv(
        nf.learning,
        out_dir / "nf_learning.csv",
        columns=["t", "reference", "velocity", "torque", "t1", "t2", "nni_output", "jacobian"],
    )
    common.write_json(out_dir / "nf_params.json", nf.params)


def plot_learning_curve(ax, curve: dict, title: str) -> None:
    """The learning curve of :func:`learning_curve` against PI on the same signal."""
    window = curve["window_end"][0]
    ax.plot(curve["window_end"], curve["pi_rms_error"], "s--", label="PI on the same signal")
    ax.plot(curve["window_end"], curve["rms_error"], "o-", label="neuro-fuzzy, learning online")
    ax.set_xlabel("learning time [s]")
    ax.set_ylabel(f"RMS error per {window:g} s [rad/s]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)


def protocol_summary(learning_reference: str) -> dict:
    """The protocol settings written into metrics.json."""
    return {
        "pretrain_s": protocol.PRETRAIN_TIME,
        "pretrain_dither_Nm": protocol.PRETRAIN_DITHER,
        "learning_s": protocol.LEARNING_TIME,
        "learning_reference": learning_reference,
        "jacobian_floor_fraction": presets.JACOBIAN_FLOOR_FRACTION,
    }
