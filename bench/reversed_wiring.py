"""Commissioning on motors wired the wrong way round, and the same motors wired right: what it names, and when.

The default controller (``presets.neurofuzzy_controller``) commissions itself through
``ControllerRuntime`` on a motor written here in plain numpy, 0.0143 x J_factor kg·m²,
0.9385 x B_factor N·m·s/rad, Coulomb friction 0.3 N·m with a Stribeck peak to 0.45 N·m
that holds the shaft, an optional first-order torque lag and delay of whole periods, read
exactly or by an encoder (the count difference over the period) plus 2 mrad/s of noise. The
torque goes in with sign -1 (wired the wrong way round) and +1. Printed: the phase and
reason each ends the excitation in and when, then per sign the count of each outcome.

The grid: J x 0.5, 1, 3, 8.6; ideal, 2^14, 2^16 counts/rev; lag 0 or 5 ms; delay 0 or 2; B
x 10, 20, 40 (heavily damped, so that a reversed loop's speed stays below the run-away
bound; at the paper's B it runs away, RUNAWAY, within the first second). docs/commissioning.md
quotes it: GAIN_SIGN needs the torque's work on the shaft to agree with the fit's sign.

    .venv/bin/python bench/reversed_wiring.py [--quick]
"""

from __future__ import annotations

import argparse
import itertools
import sys
from collections import Counter

import numpy as np

import fricomp as fc
from fricomp import presets

TS = 0.001
J0, B0 = 0.0143, 0.9385  # the paper's plant


class Motor:
    """J dw/dt = T_a - B w - friction; T_a = sign x the command through `delay` periods and a first-order lag."""

    def __init__(self, inertia, damping, counts, lag, delay, sign, seed=1):
        self.J, self.B, self.lag, self.sign = inertia, damping, lag, sign
        self.q = 2 * np.pi / counts if counts else 0.0
        self.w = self.position = self.applied = self.count = 0.0
        self.queue = [0.0] * delay
        self.rng = np.random.default_rng(seed)

    def step(self, torque: float) -> float:
        self.queue.append(self.sign * torque)
        command, h = self.queue.pop(0), TS / 10
        for _ in range(10):
            self.applied += (command - self.applied) * (h / self.lag if self.lag > h else 1.0)
            drive = self.applied - self.B * self.w
            if self.w == 0 and abs(drive) <= 0.45:
                continue  # stuck: the Stribeck peak holds it
            friction = np.sign(self.w or drive) * (0.3 + 0.15 * np.exp(-((self.w / 0.05) ** 2)))
            w = self.w + h * (drive - friction) / self.J
            self.w = 0.0 if self.w != 0 and np.sign(w) != np.sign(self.w) else w  # friction stops, never reverses
            self.position += h * self.w
        measured = self.w
        if self.q:
            count = np.floor(self.position / self.q)
            measured, self.count = (count - self.count) * self.q / TS, count
        return measured + 0.002 * float(self.rng.standard_normal())


def commission(motor, seed: int = 1) -> tuple[str, str, float]:
    """Steps the default controller on the motor until the excitation ends: (phase, reason, seconds)."""
    rt, measured, k = fc.ControllerRuntime(presets.neurofuzzy_controller(seed), TS), 0.0, 0
    while k < 11000 and rt.phase in (fc.Phase.NONE, fc.Phase.EXCITE):
        measured = motor.step(rt.step(reference=0.0, measured=measured))
        k += 1
    return rt.phase.name, rt.commission_reason.name, k * TS


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="J x 1 and 8.6, B x 20 only")
    args = ap.parse_args(argv)
    inertias, dampings = ((1, 8.6), (20,)) if args.quick else ((0.5, 1, 3, 8.6), (10, 20, 40))
    outcomes: dict[int, Counter] = {-1: Counter(), 1: Counter()}
    for jf, counts, lag, delay, bf, sign in itertools.product(
        inertias, (0, 2**14, 2**16), (0.0, 0.005), (0, 2), dampings, (-1, 1)
    ):
        phase, reason, t = commission(Motor(J0 * jf, B0 * bf, counts, lag, delay, sign))
        outcomes[sign][f"{phase} ({reason})" + (f" at {t:.1f} s" if sign < 0 else "")] += 1
        enc = f"2^{int(np.log2(counts))}" if counts else "ideal"
        print(
            f"J×{jf} B×{bf} {enc} lag {1e3 * lag:.0f} ms delay {delay}, sign {sign:+d}: {phase} {reason} at {t:.2f} s"
        )
    for sign, label in ((-1, "wired the wrong way round"), (1, "wired right")):
        total = sum(outcomes[sign].values())
        print(f"{label} ({total}): " + ", ".join(f"{n} {what}" for what, n in outcomes[sign].most_common()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
