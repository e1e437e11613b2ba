"""Reference signals w_d(k) [rad/s], sampled at the control period.

Every function returns a 1-D float array of ``round(duration / period)`` samples,
sample k at t = k·period.

Examples
--------
>>> from fricomp import reference
>>> r = reference.sine(duration=4.0, period=0.001, amplitude=1.0, frequency=0.25)
>>> r.shape, round(float(r.max()), 3)
((4000,), 1.0)
"""

from __future__ import annotations

import numpy as np

__all__ = ["times", "step", "sine", "sine_step", "square", "triangle", "ramp", "from_array"]


MAX_SAMPLES = 10**9
"""Samples a reference may hold (8 GB of float64): beyond, numpy's size error or an OverflowError."""


def _positive(name: str, value) -> float:
    # None and text raised numpy's "ufunc 'isfinite' not supported"; True was 1
    if isinstance(value, (bool, np.bool_, str, bytes)) or value is None:
        raise ValueError(f"{name}: must be a positive number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a positive number, got {value!r}") from None
    if not (np.isfinite(x) and x > 0):
        raise ValueError(f"{name}: must be a positive number, got {value!r}")
    return x


def times(duration: float, period: float) -> np.ndarray:
    """Sample times k·period for k = 0 .. round(duration/period) - 1 [s] (at most :data:`MAX_SAMPLES`)."""
    duration, period = _positive("duration", duration), _positive("period", period)
    n = duration / period
    if not n < MAX_SAMPLES + 0.5:
        raise ValueError(
            f"duration / period: {duration:g} s / {period:g} s is {n:.3g} samples, more than {MAX_SAMPLES:.0e}"
        )
    return np.arange(int(round(n))) * period


def step(
    duration: float, period: float, amplitude: float = 1.0, start: float = 0.0, initial: float = 0.0
) -> np.ndarray:
    """``initial`` before ``start`` [s], ``amplitude`` from then on."""
    t = times(duration, period)
    return np.where(t >= start - 1e-12, amplitude, initial).astype(float)


def sine(
    duration: float,
    period: float,
    amplitude: float = 1.0,
    frequency: float = 0.25,
    phase: float = 0.0,
    offset: float = 0.0,
) -> np.ndarray:
    """offset + amplitude·sin(2π f t + phase)."""
    t = times(duration, period)
    return offset + amplitude * np.sin(2 * np.pi * frequency * t + phase)


def sine_step(
    duration: float,
    period: float,
    amplitude: float = 1.0,
    frequency: float = 0.25,
    step_time: float | None = None,
    step_amplitude: float | None = None,
) -> np.ndarray:
    """The sinusoidal-then-step reference of the paper's Fig. 8.

    A sine of ``amplitude`` and ``frequency`` until ``step_time`` (default: half
    of ``duration``, rounded down to a whole number of sine periods), then a
    constant ``step_amplitude`` (default ``amplitude``).
    """
    t = times(duration, period)
    if step_time is None:
        step_time = np.floor(duration / 2 * frequency) / frequency
    level = amplitude if step_amplitude is None else step_amplitude
    return np.where(t < step_time, amplitude * np.sin(2 * np.pi * frequency * t), level)


def square(duration: float, period: float, amplitude: float = 1.0, frequency: float = 0.25) -> np.ndarray:
    """+amplitude for the first half of each period, -amplitude for the second."""
    t = times(duration, period)
    return np.where((t * frequency) % 1.0 < 0.5, amplitude, -amplitude).astype(float)


def triangle(duration: float, period: float, amplitude: float = 1.0, frequency: float = 0.1) -> np.ndarray:
    """Symmetric triangle through zero, starting at 0 and rising."""
    t = times(duration, period)
    phase = (t * frequency + 0.25) % 1.0
    return amplitude * (4 * np.abs(phase - 0.5) - 1) * -1


def ramp(duration: float, period: float, slope: float = 1.0, start: float = 0.0) -> np.ndarray:
    """0 before ``start``, then slope·(t - start)."""
    t = times(duration, period)
    return np.where(t >= start, slope * (t - start), 0.0)


def from_array(values) -> np.ndarray:
    """An arbitrary reference, checked: 1-D, finite."""
    a = np.asarray(values, dtype=float)
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
        raise ValueError("reference: must be a non-empty 1-D array of finite values")
    return a
