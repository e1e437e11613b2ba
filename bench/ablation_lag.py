"""The learning laws on a plant with an actuator lag and a command delay, written in plain numpy.

The motor of docs/your-plant.md (J dw/dt = T - B w - T_f(w), Stribeck friction with
stiction, 10 Euler sub-steps per 1 ms period) with a first-order torque lag and a
delay of whole periods on the command, stepped through fricomp.PlantLoop by
protocol.run_case (Fig. 8 sine). Until fricomp's Plant has these axes, this is the
check of lag and delay for docs/learning.md. Prints per plant: PI's stuck time per
crossing, RMS and max error, the best fixed baseline's stuck time, and each
variant's stuck time [ms], RMS and max error [rad/s]. About 1 min.

    nice .venv/bin/python bench/ablation_lag.py [variant ...]   (names of bench/ablation_family.py)
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ablation_family as af  # noqa: E402
from fricomp import presets, protocol  # noqa: E402
from fricomp.bench import make_controller  # noqa: E402
from fricomp.controllers import PIController  # noqa: E402


class Motor:
    """Stribeck friction with stiction, a first-order torque lag [s] and a command delay [periods]."""

    def __init__(self, J=0.0143, B=0.9385, Fc=0.3, Fs=0.5, ws=0.05, lag=0.0, delay=0, seed=1):
        self.J, self.B, self.Fc, self.Fs, self.ws, self.lag, self.delay = J, B, Fc, Fs, ws, lag, delay
        self.rng = np.random.default_rng(seed)
        self.reset()

    def reset(self):
        self.velocity, self.torque = 0.0, 0.0
        self.fifo = [0.0] * self.delay

    def step(self, command):
        if self.delay:
            self.fifo.append(command)
            command = self.fifo.pop(0)
        h = 1e-4
        for _ in range(10):
            self.torque = command if self.lag == 0 else self.torque + h / self.lag * (command - self.torque)
            w = self.velocity
            if w == 0.0 and abs(self.torque) <= self.Fs:
                continue  # static friction holds the shaft
            d = np.sign(w) if w != 0.0 else np.sign(self.torque)
            f = d * (self.Fc + (self.Fs - self.Fc) * np.exp(-((w / self.ws) ** 2)))
            new = w + h * (self.torque - self.B * w - f) / self.J
            self.velocity = 0.0 if w != 0.0 and np.sign(new) != np.sign(w) else new  # sticks at the crossing
        return self.velocity + 0.002 * self.rng.standard_normal()


PLANTS = [
    dict(lag=0.002),
    dict(lag=0.005),
    dict(delay=1),
    dict(delay=2),
    dict(lag=0.005, delay=2),
    dict(lag=0.005, delay=2, J=0.0143 * 3),
    dict(lag=0.005, delay=2, J=0.0143 * 0.5, B=0.9385 * 0.3),
]
BASELINES = ("coulomb_ff", "lugre_observer", "friedland_park")


def controller(name):
    if name == "pi":
        return PIController(pi=presets.paper_pi())
    if name in BASELINES:
        return make_controller(name, 1)
    return af.VARIANTS[name](1)


def row_for(cfg, names):
    row = {}
    for name in ("pi",) + BASELINES + tuple(names):
        m = protocol.run_case(controller(name), Motor(**cfg), None, "sine", keep_signals=False).metrics
        row[name] = (m["stuck_time_per_crossing"], m["rms_error"], m["max_error"])
    best = min(row[b][0] for b in BASELINES)
    pi = row["pi"]
    cells = " | ".join(f"{n} {1e3 * row[n][0]:.1f} ms {row[n][1]:.3f} {row[n][2]:.2f}" for n in names)
    print(
        f"{cfg} PI {1e3 * pi[0]:.0f} ms rms {pi[1]:.3f} max {pi[2]:.2f} | best fixed {1e3 * best:.0f} ms | {cells}",
        flush=True,
    )


def main(names):
    for cfg in PLANTS:
        row_for(cfg, names)


if __name__ == "__main__":
    main(sys.argv[1:] or ["default", "paper law, commissioned"])
