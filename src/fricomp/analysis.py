"""Stability of the sampled PI velocity loop against the control period (docs/control-rate.md).

The plant is eq. (13), G(s) = 1/(J s + B) with J = 0.0143, B = 0.9385, driven through a
zero-order hold: T(k) is computed from w(k) and held over [k Ts, (k+1) Ts), so

    G(z) = b / (z - a),   a = exp(-B Ts / J),   b = (1 - a) / B.

The PI is the core's (fc_pi.h): I(k) = I(k-1) + Ts e(k) (backward Euler, Ki in N·m/rad),
T1 = Kp e + Ki I, i.e. C(z) = Kp + Ki Ts z / (z - 1). The closed-loop characteristic
polynomial is (z - 1)(z - a) + b [(Kp + Ki Ts) z - Kp].

Run ``python -m fricomp.analysis [--plot docs/img/control-rate.png]`` for the table.

Examples
--------
>>> from fricomp.analysis import loop_at, largest_stable_period
>>> loop_at(0.001).stable, loop_at(0.010).stable
(True, False)
>>> round(loop_at(0.010).p_only_pole, 2)
-1.53
>>> 0.005 < largest_stable_period() < 0.009
True
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "LoopAnalysis",
    "loop_at",
    "sweep",
    "largest_stable_period",
    "continuous_poles",
    "encoder_loop_radius",
    "largest_stable_period_encoder",
    "main",
]

J = 0.0143  # [kg·m²], eq. (13)
B = 0.9385  # [N·m·s/rad], eq. (13)
KP = 4.0  # [N·m/(rad/s)], the paper's gain
KI = 2.0  # [N·m/rad], with I the time integral of e


@dataclass(frozen=True)
class LoopAnalysis:
    """The sampled PI loop at one control period (all from python-control)."""

    period: float  # Ts [s]
    a: float  # plant pole exp(-B Ts / J)
    b: float  # plant input gain (1 - a) / B [(rad/s)/(N·m)]
    poles: tuple  # closed-loop poles (complex)
    max_pole: float  # spectral radius; < 1 is stable
    p_only_pole: float  # closed-loop pole a - Kp b with Ki = 0
    gain_margin: float  # [-], inf if the phase never crosses -180°
    phase_margin: float  # [deg]
    stable: bool


def _discrete_loop(period: float, kp: float, ki: float, inertia: float, damping: float):
    import control

    plant = control.tf([1.0], [inertia, damping]).sample(period, method="zoh")
    # C(z) = Kp + Ki Ts z/(z - 1) = ((Kp + Ki Ts) z - Kp) / (z - 1)
    pi = control.tf([kp + ki * period, -kp], [1.0, -1.0], period)
    return plant, pi


def _margins(loop, period: float) -> tuple[float, float]:
    """Gain margin [-] and phase margin [deg] of a discrete loop from its frequency response.

    Evaluated on a dense grid up to the Nyquist frequency pi/Ts, which is included
    exactly: this loop's phase reaches -180° there (L(-1) < 0), where a generic
    crossover search is unreliable.
    """
    nyquist = math.pi / period
    omega = np.concatenate([np.geomspace(1e-4, nyquist, 20000, endpoint=False), [nyquist]])
    response = np.asarray(loop(np.exp(1j * omega * period)), dtype=complex).ravel()
    magnitude = np.abs(response)
    phase = np.unwrap(np.angle(response))
    # phase crossovers: phase through -180° (mod 360°), or exactly -180° at Nyquist
    gm = math.inf
    wrapped = (phase + math.pi) / (2 * math.pi)
    for k in np.nonzero(np.diff(np.floor(wrapped)) != 0)[0]:
        gm = min(gm, 1.0 / magnitude[k + 1])
    if response[-1].real < 0 and abs(response[-1].imag) <= 1e-9 * magnitude[-1]:
        gm = min(gm, 1.0 / magnitude[-1])
    # gain crossovers: |L| through 1; the margin is the smallest distance of the phase from -180°
    pm = math.inf
    for k in np.nonzero(np.diff(np.sign(magnitude - 1.0)) != 0)[0]:
        pm = min(pm, math.degrees((phase[k + 1] + math.pi) % (2 * math.pi)))
    return gm, pm


def loop_at(period: float, kp: float = KP, ki: float = KI, inertia: float = J, damping: float = B) -> LoopAnalysis:
    """Closed-loop poles and margins of the PI loop sampled at ``period`` [s]."""
    import control

    plant, pi = _discrete_loop(period, kp, ki, inertia, damping)
    loop = pi * plant
    closed = control.feedback(loop, 1)
    poles = tuple(sorted((complex(p) for p in control.poles(closed)), key=lambda p: -p.real))
    gm, pm = _margins(loop, period)
    a = math.exp(-damping * period / inertia)
    b = (1.0 - a) / damping
    radius = max(abs(p) for p in poles)
    return LoopAnalysis(
        period=period,
        a=a,
        b=b,
        poles=poles,
        max_pole=radius,
        p_only_pole=a - kp * b,
        gain_margin=gm,
        phase_margin=pm,
        stable=radius < 1.0,
    )


def sweep(periods, **kw) -> list[LoopAnalysis]:
    """:func:`loop_at` for every period in ``periods`` [s]."""
    return [loop_at(float(p), **kw) for p in periods]


def largest_stable_period(
    kp: float = KP,
    ki: float = KI,
    inertia: float = J,
    damping: float = B,
    lo: float = 1e-4,
    hi: float = 0.02,
    tol: float = 1e-7,
) -> float:
    """The control period [s] at which the spectral radius reaches 1 (bisection).

    The radius grows monotonically with Ts over [lo, hi] for these gains (the
    dominant pole moves from near +1 along the real axis through -1).
    """
    if loop_at(lo, kp, ki, inertia, damping).max_pole >= 1 or loop_at(hi, kp, ki, inertia, damping).max_pole < 1:
        raise ValueError("largest_stable_period: no stability boundary inside [lo, hi]")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if loop_at(mid, kp, ki, inertia, damping).max_pole < 1:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def encoder_loop_radius(period: float, kp: float = KP, ki: float = KI, inertia: float = J, damping: float = B) -> float:
    """Spectral radius of the loop when the velocity is a differentiated encoder.

    The paper's measurement, y(k) = (theta(k) - theta(k-1))/Ts, is the *mean*
    velocity of the previous period, not the sample w(k). With the ZOH plant
    w(k+1) = a w + b T and theta(k+1) - theta(k) = c_w w + c_T T, where
    c_w = tau (1 - a), c_T = (Ts - tau (1 - a))/B, tau = J/B, the loop has the
    state [w, I, y]; this returns the largest |eigenvalue| of its matrix
    (infinitely fine quantisation).

    Examples
    --------
    >>> from fricomp.analysis import encoder_loop_radius
    >>> encoder_loop_radius(0.010) < 1      # the paper's 100 Hz: stable with this measurement
    True
    """
    a = math.exp(-damping * period / inertia)
    b = (1 - a) / damping
    tau = inertia / damping
    cw, ct = tau * (1 - a), (period - tau * (1 - a)) / damping
    g = kp + ki * period  # T = Kp e + Ki (I + Ts e), e = -y at zero reference
    m = np.array([[a, b * ki, -b * g], [0.0, 1.0, -period], [cw / period, ct * ki / period, -ct * g / period]])
    return float(np.max(np.abs(np.linalg.eigvals(m))))


def largest_stable_period_encoder(kp: float = KP, ki: float = KI, lo: float = 1e-3, hi: float = 0.05) -> float:
    """The period [s] where :func:`encoder_loop_radius` reaches 1 (about 11.65 ms for the paper's gains)."""
    from scipy.optimize import brentq

    return float(brentq(lambda ts: encoder_loop_radius(ts, kp, ki) - 1.0, lo, hi, xtol=1e-9))


def p_only_boundary(kp: float = KP, inertia: float = J, damping: float = B) -> float:
    """Ts [s] where a - Kp b = -1 for P control alone: a = (Kp - B)/(Kp + B)."""
    return -inertia / damping * math.log((kp - damping) / (kp + damping))


def continuous_poles(kp: float = KP, ki: float = KI, inertia: float = J, damping: float = B) -> np.ndarray:
    """Poles of the continuous-time loop, J s² + (B + Kp) s + Ki = 0 [rad/s]."""
    import control

    closed = control.feedback(control.tf([kp, ki], [1.0, 0.0]) * control.tf([1.0], [inertia, damping]), 1)
    return np.sort(np.real_if_close(control.poles(closed)))


TABLE_PERIODS_MS = (0.1, 0.2, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 7.5, 8.0, 10.0, 15.0, 20.0)


def table(periods_ms=TABLE_PERIODS_MS) -> str:
    """A Markdown table of the sweep."""
    rows = [
        "| Ts [ms] | a | b | slow pole | fast pole | a - Kp·b (P only) | gain margin [dB] "
        "| phase margin [°] | stable |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|:---:|",
    ]
    for r in sweep(np.asarray(periods_ms) * 1e-3):
        gm = "inf" if not np.isfinite(r.gain_margin) else f"{20 * math.log10(r.gain_margin):+.1f}"
        pm = "none" if not np.isfinite(r.phase_margin) else f"{r.phase_margin:.1f}"
        slow, fast = r.poles[0], r.poles[-1]
        rows.append(
            f"| {r.period * 1e3:g} | {r.a:.4f} | {r.b:.4f} | {slow.real:.5f} | {fast.real:+.4f} "
            f"| {r.p_only_pole:+.4f} | {gm} | {pm} | {'yes' if r.stable else '**no**'} |"
        )
    return "\n".join(rows)


def plot(path: str) -> None:
    """Spectral radius and gain margin against Ts, written to ``path`` (PNG)."""
    from fricomp.plots import plt

    periods = np.geomspace(1e-4, 2e-2, 120)
    results = sweep(periods)
    boundary = largest_stable_period()
    slow = np.array([r.poles[0].real for r in results])
    fast = np.array([r.poles[-1].real for r in results])
    gm_db = np.array([20 * np.log10(r.gain_margin) if np.isfinite(r.gain_margin) else np.nan for r in results])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.0, 4.6), sharex=True, constrained_layout=True)
    # both closed-loop poles are real here; the slow one (the integrator's) stays near +1,
    # the fast one walks through 0 and leaves the unit circle at -1
    ax1.semilogx(periods * 1e3, slow, color="C0", label="slow pole (≈ 1 - 0.405 Ts)")
    ax1.semilogx(periods * 1e3, fast, color="C1", label="fast pole (≈ a - Kp b)")
    ax1.axhspan(-1.0, 1.0, color="C2", alpha=0.08)
    ax1.axhline(-1.0, color="k", lw=0.8)
    ax1.axhline(1.0, color="k", lw=0.8)
    ax1.set_ylabel("closed-loop pole (real)")
    ax1.set_ylim(-3.0, 1.3)
    ax1.legend(loc="lower left", fontsize=8)
    ax1.set_title(
        f"PI Kp = {KP:g}, Ki = {KI:g} on 1/({J} s + {B}), ZOH: stable for Ts < {boundary * 1e3:.2f} ms", fontsize=9
    )
    ax2.semilogx(periods * 1e3, gm_db, color="C3")
    ax2.axhline(0.0, color="k", lw=0.8)
    ax2.set_ylabel("gain margin [dB]")
    ax2.set_xlabel("control period Ts [ms]")
    for ax in (ax1, ax2):
        ax.axvline(boundary * 1e3, color="C3", ls="--", lw=0.8)
        ax.axvline(1.0, color="C2", ls=":", lw=1.0)
        ax.axvline(10.0, color="C3", ls=":", lw=1.0)
        ax.grid(True, which="both", alpha=0.3)
    ax1.annotate(" 1 kHz (preset)", (1.0, 0.0), fontsize=8, color="C2")
    ax1.annotate("100 Hz (paper) ", (10.0, 0.0), fontsize=8, color="C3", ha="right")
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--plot", metavar="PNG", help="also write the plot to this file")
    args = parser.parse_args(argv)
    print(table())
    boundary = largest_stable_period()
    slow, fast = continuous_poles()[::-1]
    print()
    print(f"largest stable Ts (PI): {boundary * 1e3:.3f} ms;  P only (a - Kp b = -1): {p_only_boundary() * 1e3:.3f} ms")
    print(
        f"at 10 ms: closed-loop poles {', '.join(f'{p:.3f}' for p in loop_at(0.010).poles)}; "
        f"P only a - Kp b = {loop_at(0.010).p_only_pole:.3f}"
    )
    print(f"at 1 ms: closed-loop poles {', '.join(f'{p:.4f}' for p in loop_at(0.001).poles)}")
    print(
        f"continuous time: poles {slow.real:.4f} and {fast.real:.2f} rad/s "
        f"(Ki/(B + Kp) = {KI / (B + KP):.4f}, (B + Kp)/J = {(B + KP) / J:.1f})"
    )
    if args.plot:
        plot(args.plot)
        print(f"plot written to {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
