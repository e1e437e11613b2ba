"""Issue 9 item 4: 1 s of 1e6 rad/s readings after self-commissioning, with and without plausibility.

The default controller, commissioning itself (fricomp.Commission(enable=True)) on a
motor written here in plain Python (paper J, B, Stribeck friction with stiction,
0.002 rad/s noise), is stepped through ControllerRuntime on the 0.25 Hz sine for
31 s; then the measurement reads 1e6 rad/s for 1 s; the RMS tracking error after
it is compared with a PI's that saw the same readings, per window, for 3 seeds, for
the default controller and for the paper's law (paper preset + commissioning).

    .venv/bin/python bench/commission_garbage.py
"""

import math

import numpy as np

import fricomp as fc
from fricomp import presets

TS = 0.001
GARBAGE = (31000, 32000)  # samples: t = 31 s .. 32 s
WINDOWS = ((32.0, 33.0), (33.0, 36.0), (36.0, 40.0))


class Motor:
    def __init__(self, seed):
        self.w = 0.0
        self.rng = np.random.default_rng(seed)

    def measure(self):
        return self.w + 0.002 * float(self.rng.standard_normal())

    def step(self, u, J=0.0143, B=0.9385, Fc=0.3, Fs=0.5, ws=0.05):
        u = min(max(u, -10.0), 10.0)
        h = TS / 10
        for _ in range(10):
            if self.w == 0.0 and abs(u) <= Fs:
                continue
            f = (
                math.copysign(Fs, u)
                if self.w == 0.0
                else math.copysign(Fc + (Fs - Fc) * math.exp(-((self.w / ws) ** 2)), self.w)
            )
            wn = (J * self.w + h * (u - f)) / (J + h * B)
            if self.w != 0.0 and (wn > 0) != (self.w > 0) and abs(u) <= Fs:
                wn = 0.0
            self.w = wn


def run(controller, seed, n=40000):
    """The tracking error of every sample, the runtime, and what a controller with one level per direction
    (the default's NFN (1, 1, 2)) had learned: its levels and viscous b before the garbage, at its end and
    at the end of the run (empty for PI and the paper's NFN)."""
    rt, motor = fc.ControllerRuntime(controller, TS), Motor(seed)
    err = np.empty(n)
    learned = []
    for k in range(n):
        if k in (GARBAGE[0], GARBAGE[1], n - 1) and hasattr(controller, "nfn"):
            p = rt.get_params()
            if len(p["nfn"]["weights"]) == 2:
                learned.append((*p["nfn"]["weights"], p["commissioning"]["viscous"]))
        r = math.sin(2 * math.pi * 0.25 * k * TS)
        y = 1e6 if GARBAGE[0] <= k < GARBAGE[1] else motor.measure()
        err[k] = r - motor.w
        motor.step(rt.step(r, y))
    return err, rt, learned


def rms(err, a, b):
    return float(np.sqrt(np.mean(err[int(a / TS) : int(b / TS)] ** 2)))


LAWS = {"default": presets.neurofuzzy_controller, "paper law": presets.paper_neurofuzzy_controller}


def main():
    print(
        "| seed | controller | plausibility | "
        + " | ".join(f"RMS {a:g}-{b:g} s / PI's" for a, b in WINDOWS)
        + " | faults | levels −, + and b: before, after the garbage, at 40 s |"
    )
    print("|---|---|---|" + "---|" * len(WINDOWS) + "---|---|")
    for seed in range(1, 4):
        pi_err, _, _ = run(fc.PIController(pi=presets.paper_pi()), seed)
        for (law, make), on in ((lw, on) for lw in LAWS.items() for on in (True, False)):
            ctrl = make(seed).replace(commission=fc.Commission(enable=True), plausibility=fc.Plausibility(enable=on))
            err, rt, learned = run(ctrl, seed)
            ratios = " | ".join(f"{rms(err, a, b) / rms(pi_err, a, b):.2f}" for a, b in WINDOWS)
            names = getattr(rt.faults, "name", None) or str(int(rt.faults))
            lv = "; ".join(", ".join(f"{x:.2f}" for x in s) for s in learned) or "—"
            print(f"| {seed} | {law} | {'on' if on else 'off'} | {ratios} | {names.replace('|', ', ')} | {lv} |")


if __name__ == "__main__":
    main()
