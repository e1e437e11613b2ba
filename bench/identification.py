"""Identifiability of the NNI's Jacobian: pre-training excitation against the sign and size learned.

For each (duration, dither) the NNI is pre-trained from 20 seeds under PI on the
random-level reference of fricomp.protocol, and the median dw-hat/dT(k-1) over the
last 20 % is compared with the plant's true sensitivity (1 - a)/B = 0.0677 at 1 kHz.

    .venv/bin/python bench/identification.py
"""

import numpy as np

from fricomp import presets, protocol
from fricomp.runtime import Simulation

SETTINGS = [(10.0, 0.0), (10.0, 0.5), (10.0, 1.0), (30.0, 1.0)]


def identified(duration, dither, seed):
    ctrl = presets.paper_neurofuzzy_controller(seed, dither=dither, learn_nfn=False)
    sim = Simulation(presets.paper_plant(), ctrl, presets.paper_sensor(seed), presets.PERIOD)
    excitation = protocol.pretrain_reference(presets.PERIOD, seed, duration=duration)
    return protocol.identified_jacobian(sim.run(excitation))


def main():
    print("| pre-training | dither [N·m] | min | median | max | wrong sign (of 20) |")
    print("|---|---|---|---|---|---|")
    for duration, dither in SETTINGS:
        j = np.array([identified(duration, dither, s) for s in range(1, 21)])
        print(
            f"| {duration:.0f} s | {dither:.1f} | {j.min():.4f} | {np.median(j):.4f} | {j.max():.4f} "
            f"| {int((j <= 0).sum())} |"
        )
    print("\ntrue dw(k)/dT(k-1) while moving: 0.0677 (rad/s)/(N·m)")


if __name__ == "__main__":
    main()
