"""Steps per second of fricomp's Gymnasium environments, side by side on this machine.

Compared:

* ``fricomp/FrictionCompensation-v0``: one env, one C call per step (``fc_env_step``);
* ``FrictionCompensationVectorEnv``: N plants, one C call per step of all N (``fc_env_step_many``);
* a pure-Python step loop: the same kind of environment written in Python/NumPy scalars
  (paper plant, Stribeck friction regularised by tanh so it needs no event handling,
  10 RK4 sub-steps per 1 ms period, the paper PI) -- a speed reference only, its
  dynamics are simpler than the core's;
* gym-electric-motor's DC motor speed-control environment (``Cont-SC-PermExDc-v0``,
  its own default set-up), if it is installed (``pip install gym-electric-motor``).

Every figure is a median of ``--repeats`` runs of ``--steps`` steps with a fixed action
(no agent cost). Usage: ``python bench/bench_gym.py [--steps N] [--repeats R]``.
"""

from __future__ import annotations

import argparse
import math
import platform
import statistics
import time

import numpy as np


class PythonFrictionEnv:
    """The pure-Python reference: Gymnasium-style reset/step, every sample in Python."""

    J, B, FC, FS, WS, EPS = 0.0143, 0.9385, 0.3, 0.5, 0.05, 1e-3
    KP, KI, LIMIT, TS, SUBSTEPS = 4.0, 2.0, 10.0, 0.001, 10

    def __init__(self, reference):
        self.reference = reference

    def reset(self):
        self.k, self.w, self.integral = 0, 0.0, 0.0
        return np.array([self.reference[0], 0.0, self.reference[0], 0.0, 0.0, 0.0], np.float32)

    def _dw(self, w, t):
        f = (self.FC + (self.FS - self.FC) * math.exp(-((w / self.WS) ** 2))) * math.tanh(w / self.EPS)
        return (t - self.B * w - f) / self.J

    def step(self, action):
        r = self.reference[self.k]
        e = r - self.w
        self.integral += self.TS * e
        t = max(-self.LIMIT, min(self.LIMIT, self.KP * e + self.KI * self.integral + float(action[0])))
        h = self.TS / self.SUBSTEPS
        w = self.w
        for _ in range(self.SUBSTEPS):
            k1 = self._dw(w, t)
            k2 = self._dw(w + 0.5 * h * k1, t)
            k3 = self._dw(w + 0.5 * h * k2, t)
            k4 = self._dw(w + h * k3, t)
            w += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        self.w = w
        self.k += 1
        truncated = self.k >= len(self.reference)
        rn = self.reference[min(self.k, len(self.reference) - 1)]
        obs = np.array([rn, w, rn - w, self.integral, w, t], np.float32)
        return obs, -((rn - w) ** 2), False, truncated, {"velocity": w}


def _rate(make, steps: int, repeats: int, batch: int = 1) -> float:
    rates = []
    for _ in range(repeats):
        env, action, reset = make()
        reset()
        start = time.perf_counter()
        for _ in range(steps):
            out = env.step(action)
            if batch == 1 and (out[2] or out[3]):
                reset()
        rates.append(steps * batch / (time.perf_counter() - start))
    return statistics.median(rates)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)

    import fricomp.gym as fg
    from fricomp import protocol

    rows = []
    a1 = np.zeros(1, np.float32)

    def fricomp_env(**kw):
        def make():
            env = fg.FrictionCompensationEnv(reference="sine", **kw)
            return env, a1, lambda: env.reset(seed=1)

        return make

    rows.append(
        ("fricomp FrictionCompensation-v0 (T2 added to the PI)", _rate(fricomp_env(), args.steps, args.repeats))
    )
    rows.append(
        ("fricomp FrictionTorque-v0 (whole torque)", _rate(fricomp_env(mode="torque"), args.steps, args.repeats))
    )
    for n in (16, 256):

        def make_vec(n=n):
            venv = fg.FrictionCompensationVectorEnv(n, reference="sine")
            return venv, np.zeros((n, 1), np.float32), lambda: venv.reset(seed=1)

        rows.append(
            (
                f"fricomp vector env, {n} plants per C call",
                _rate(make_vec, max(1, args.steps // n * 4), args.repeats, batch=n),
            )
        )
    ref = protocol.evaluation_reference("sine")

    def make_py():
        env = PythonFrictionEnv(ref)
        return env, a1, env.reset

    rows.append(("pure-Python step loop (same kind of env)", _rate(make_py, max(1, args.steps // 10), args.repeats)))
    try:
        import gym_electric_motor as gem

        def make_gem():
            env = gem.make("Cont-SC-PermExDc-v0")
            return env, env.action_space.sample() * 0, lambda: env.reset(seed=1)

        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            from importlib.metadata import version

            rows.append(
                (
                    f"gym-electric-motor {version('gym-electric-motor')} Cont-SC-PermExDc-v0 (its default 0.1 ms step)",
                    _rate(make_gem, max(1, args.steps // 20), args.repeats),
                )
            )
    except ImportError as exc:
        rows.append((f"gym-electric-motor not installed ({exc})", float("nan")))

    base = rows[0][1]
    print(
        f"# env steps per second ({platform.processor() or platform.machine()}, Python "
        f"{platform.python_version()}; median of {args.repeats}; `python bench/bench_gym.py`)"
    )
    print("| environment | steps/s | vs fricomp single env |")
    print("| --- | ---: | ---: |")
    for name, rate in rows:
        rel = f"{rate / base:.3g}x" if math.isfinite(rate) else "-"
        print(f"| {name} | {rate:,.0f} | {rel} |" if math.isfinite(rate) else f"| {name} | - | - |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
