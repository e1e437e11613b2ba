"""The paper's Fig. 6: step response with friction, PI against the neuro-fuzzy controller.

Protocol (fricomp.protocol): the NNI is pre-trained for 10 s under PI with a
1 N·m dither, the NFN learns online for 20 s on a ±1 rad/s square wave, then both
controllers (same PI gains, the paper's fairness rule) are evaluated on a 1 rad/s
step from rest, learning still on. Writes fig6.png (responses, torques, learning
curve), jacobian.png (the NNI's dw/dT against the simulator's true sensitivity),
pi.csv, nf.csv, nf_learning.csv, nf_params.json and metrics.json.
"""

from __future__ import annotations

from pathlib import Path

from fricomp.experiments import common
from fricomp.experiments._nf import finish, plot_learning_curve, protocol_summary, run_and_write

KIND = "step"


def run(out_dir: Path, progress) -> dict:
    pi, nf, curve, jac = run_and_write(KIND, out_dir, progress, window=5.0)

    plt = common.plots.plt
    fig, axes = plt.subplots(3, 1, figsize=(8, 9))
    ax = axes[0]
    ax.plot(pi.result.t, pi.result.reference, "k--", lw=1, label="reference")
    ax.plot(pi.result.t, pi.result.velocity, label="PI")
    ax.plot(nf.result.t, nf.result.velocity, label="neuro-fuzzy (PI + NFN)")
    ax.set_ylabel("velocity [rad/s]")
    ax.set_title("(a) step response with nonlinear friction (after 10 s identification + 20 s learning)")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax = axes[1]
    ax.plot(pi.result.t, pi.result.torque, label="PI: T = T1")
    ax.plot(nf.result.t, nf.result.t1, label="neuro-fuzzy: T1 (PI part)")
    ax.plot(nf.result.t, nf.result.t2, label="neuro-fuzzy: T2 (NFN)")
    ax.set_ylabel("torque [N·m]")
    ax.set_xlabel("time [s]")
    ax.set_title("(b) torque")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    plot_learning_curve(axes[2], curve, "(c) learning curve (square wave ±1 rad/s)")
    metrics = {
        "reference": "step 1 rad/s, 10 s, from rest",
        "protocol": protocol_summary("square wave ±1 rad/s, 0.1 Hz"),
        "pi": pi.metrics,
        "neurofuzzy": nf.metrics,
        "learning_curve": curve,
        "jacobian": jac,
    }
    return finish(fig, out_dir / "fig6.png", metrics)


EXPERIMENT = common.Experiment(
    name="paper-fig6",
    description="Fig. 6: step response with friction, PI vs neuro-fuzzy, with the learning curve",
    output="paper/fig6",
    run=run,
)
