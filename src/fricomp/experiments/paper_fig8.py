"""The paper's Fig. 8: sinusoidal and step reference, PI against the neuro-fuzzy controller.

The reference is a 1 rad/s, 0.25 Hz sine for 8 s, then a 1 rad/s step for 4 s
(fricomp.reference.sine_step). The NNI is pre-trained for 10 s, the NFN learns
online for 20 s on the same signal repeated, then both controllers are evaluated
from rest. The PI shows a dead zone where the reference crosses zero (the motor
sticks until the torque exceeds breakaway); the figure zooms on one crossing and
metrics.json gives the stuck time at every crossing (fricomp.metrics.stuck_times).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fricomp import metrics as fm
from fricomp import protocol
from fricomp.experiments import common
from fricomp.experiments._nf import finish, plot_learning_curve, protocol_summary, run_and_write

KIND = protocol.FIG8_KIND


def run(out_dir: Path, progress) -> dict:
    pi, nf, curve, jac = run_and_write(KIND, out_dir, progress, window=4.0)

    plt = common.plots.plt
    fig = plt.figure(figsize=(10, 8))
    grid = fig.add_gridspec(3, 2)
    for col, (name, case) in enumerate((("(a) PI", pi), ("(b) neuro-fuzzy", nf))):
        ax = fig.add_subplot(grid[0, col])
        r = case.result
        ax.plot(r.t, r.reference, "k--", lw=1, label="reference")
        ax.plot(r.t, r.velocity, color=f"C{col}", label="velocity")
        ax.set_title(f"{name}: stuck {case.metrics['stuck_time_per_crossing'] * 1000:.0f} ms per zero crossing")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("velocity [rad/s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    ax = fig.add_subplot(grid[1, :])
    t = pi.result.t
    zoom = (t > 1.6) & (t < 2.6)  # the crossing at t = 2 s
    ax.plot(t[zoom], pi.result.reference[zoom], "k--", lw=1, label="reference")
    ax.plot(t[zoom], pi.result.velocity[zoom], label="PI")
    ax.plot(t[zoom], nf.result.velocity[zoom], label="neuro-fuzzy")
    ax.axhspan(-fm.STUCK_THRESHOLD, fm.STUCK_THRESHOLD, color="0.85", label="|w| <= stuck threshold")
    ax.set_title("(c) zoom on the zero crossing at t = 2 s: the dead zone")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("velocity [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax = fig.add_subplot(grid[2, 0])
    st_pi, st_nf = pi.metrics["stuck_times"], nf.metrics["stuck_times"]
    idx = np.arange(len(st_pi))
    ax.bar(idx - 0.2, np.array(st_pi) * 1000, 0.4, label="PI")
    ax.bar(idx + 0.2, np.array(st_nf) * 1000, 0.4, label="neuro-fuzzy")
    ax.set_xlabel("zero crossing #")
    ax.set_ylabel("stuck time [ms]")
    ax.set_title("(d) dead zone at each crossing")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    plot_learning_curve(fig.add_subplot(grid[2, 1]), curve, "(e) learning curve")
    metrics = {
        "reference": "sine 1 rad/s 0.25 Hz for 8 s, then a 1 rad/s step for 4 s",
        "stuck_threshold_rad_s": fm.STUCK_THRESHOLD,
        "protocol": protocol_summary("the same signal, repeated"),
        "pi": pi.metrics,
        "neurofuzzy": nf.metrics,
        "stuck_time_reduction": 1 - nf.metrics["stuck_time_per_crossing"] / pi.metrics["stuck_time_per_crossing"],
        "rms_error_reduction": 1 - nf.metrics["rms_error"] / pi.metrics["rms_error"],
        "learning_curve": curve,
        "jacobian": jac,
    }
    return finish(fig, out_dir / "fig8.png", metrics)


EXPERIMENT = common.Experiment(
    name="paper-fig8",
    description="Fig. 8: sine-then-step reference, the PI dead zone at zero velocity and its reduction",
    output="paper/fig8",
    run=run,
)
