"""Tracking metrics, each defined on the true velocity w and the reference w_d.

Definitions (e = w_d - w, sums over the samples of the evaluated window, Ts the period):

* ``rms_error``  sqrt(mean(e²)) [rad/s]; ``max_error`` max|e| [rad/s]
* ``iae`` Σ|e|·Ts [rad]; ``ise`` Σe²·Ts [rad²/s]
* step metrics, for a step from 0 to r at ``step_time``:
  ``rise_time`` time from 10 % to 90 % of r [s];
  ``overshoot`` max(0, max(w·sgn r) - |r|)/|r|·100 [%];
  ``settling_time`` time after the step of the last sample outside r ± 2 % [s];
  ``steady_state_error`` |mean(e)| over the last 10 % of the window / |r|·100 [%]
* ``stuck_time`` (the paper's dead zone, Fig. 8): around every zero crossing of
  w_d, the time during which the reference asks for motion, |w_d| > threshold,
  while the motor does not move, |w| <= threshold (threshold 0.01 rad/s by
  default). The window of a crossing reaches half-way to its neighbours.
  Reported as the mean over crossings (``stuck_time_per_crossing`` [s]) and the list.
"""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["tracking", "step_response", "stuck_times", "STUCK_THRESHOLD", "SETTLING_BAND"]

STUCK_THRESHOLD = 0.01  # rad/s
SETTLING_BAND = 0.02  # fraction of the step size


def tracking(reference, velocity, period: float) -> dict:
    """RMS, maximum, IAE and ISE of e = reference - velocity."""
    e = np.asarray(reference, float) - np.asarray(velocity, float)
    peak = float(np.max(np.abs(e))) if e.size else 0.0
    # Beyond 1e150 rad/s (a diverged or absurd run) e² would overflow: e/peak keeps the
    # squares in range, so the RMS stays finite and only a sum truly beyond the float
    # range is inf. Below, the plain formulas (and their last bits) are kept.
    scale = peak if 1e150 < peak < np.inf else 1.0
    with np.errstate(over="ignore", invalid="ignore"):
        unit = e / scale
        mean_square = float(np.mean(unit**2)) if e.size else float("nan")
        return {
            "rms_error": scale * float(np.sqrt(mean_square)),
            "max_error": peak,
            "iae": float(np.sum(np.abs(unit)) * period) * scale,
            "ise": float(np.float64(np.sum(unit**2) * period) * scale * scale),
        }


def step_response(t, reference, velocity, step_time: float | None = None) -> dict:
    """Rise time, overshoot, settling time and steady-state error of a step.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 5, 0.001)
    >>> m = step_response(t, np.ones_like(t), 1 - np.exp(-t / 0.5))
    >>> round(m["rise_time"], 2), m["overshoot"]     # 0.5 s · ln 9
    (1.1, 0.0)
    """
    t = np.asarray(t, float)
    r_arr = np.asarray(reference, float)
    y = np.asarray(velocity, float)
    if t.size == 0:
        raise ValueError("step_response: no samples")
    if step_time is None:
        changes = np.flatnonzero(np.diff(r_arr) != 0)
        step_time = t[changes[0] + 1] if changes.size else t[0]
    after = t >= step_time
    if not after.any():  # nan, or after the last sample: was an IndexError
        raise ValueError(f"step_time: must be a time within the samples (up to {t[-1]:g} s), got {step_time!r}")
    r = float(r_arr[after][-1])
    if r == 0:
        raise ValueError("step_response: the final reference is 0; no step to measure")
    s = np.sign(r)
    ta, ya = t[after], y[after] * s
    size = abs(r)

    def first_cross(level):
        idx = np.flatnonzero(ya >= level)
        return ta[idx[0]] if idx.size else np.nan

    rise = first_cross(0.9 * size) - first_cross(0.1 * size)
    outside = np.flatnonzero(np.abs(ya - size) > SETTLING_BAND * size)
    if outside.size == 0:
        settling = 0.0
    elif outside[-1] == ya.size - 1:
        settling = float("nan")  # never settled inside the window
    else:
        settling = float(ta[outside[-1] + 1] - step_time)
    tail = max(1, int(0.1 * ya.size))
    return {
        "rise_time": float(rise),
        "overshoot": float(max(0.0, ya.max() - size) / size * 100),
        "settling_time": settling,
        "steady_state_error": float(abs(np.mean(size - ya[-tail:])) / size * 100),
    }


def stuck_times(t, reference, velocity, threshold: float = STUCK_THRESHOLD) -> list[float]:
    """Stuck time [s] at each zero crossing of the reference (see module doc)."""
    t = np.asarray(t, float)
    r = np.asarray(reference, float)
    y = np.asarray(velocity, float)
    period = t[1] - t[0] if t.size > 1 else 1.0
    sr = np.sign(r)
    nz = np.flatnonzero(sr != 0)
    if nz.size < 2:
        return []
    crossings = [int(b) for a, b in itertools.pairwise(nz) if sr[a] != sr[b]]
    if not crossings:
        return []
    stuck = (np.abs(r) > threshold) & (np.abs(y) <= threshold)
    # each crossing's window reaches half-way to its neighbours; the outer ones as far
    # out as the inner half-gap, so a start from rest is not counted as a crossing
    mids = [(a + b) // 2 for a, b in itertools.pairwise(crossings)]
    first = max(0, crossings[0] - (mids[0] - crossings[0])) if mids else 0
    last = min(t.size, crossings[-1] + (crossings[-1] - mids[-1])) if mids else t.size
    bounds = [first] + mids + [last]
    return [float(np.count_nonzero(stuck[bounds[i] : bounds[i + 1]]) * period) for i in range(len(crossings))]
