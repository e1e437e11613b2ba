"""How well commissioning fits the actuator lag (identification["lag"]) over the drives family.

For each case of ``fricomp montecarlo --family drives`` (``montecarlo.family_draw``: the same plant, sensor
and controller seed), runs the default neuro-fuzzy controller through its excitation only (10 s) and
compares the lag it identified with the case's true first-order current-loop lag τ. Printed per sensor
class: for the cases with τ > 1 ms, the 10 / 50 / 90 % quantiles of identified / τ and the share found
as 0; for the cases with τ < 0.5 ms (no lag to speak of), the 90 % quantile and the largest lag found.
The lead on it is ``lag_lead`` × lag / period (docs/learning.md, eighth to tenth rounds).

``--reference W S`` fits instead, in Python, the same open-loop response the C core deconvolved from its
dither's correlations (read from the controller's state), with the same grid of lags, decays, delays and
readings but the model's response simulated in 64 substeps a period: over the delay and W samples after it
(W 0: all 16 lags), keeping the shortest lag within S × one increment's variance of the best. It is how the
tenth round chose W and S without rebuilding the core (``--reference 10 2`` is the core's fit; it agrees
with it to the lag in most cases and within 0.5 ms in the others: the core simulates 8 substeps for 3
periods and recurs after them), and a check of the C fit another way.

    .venv/bin/python bench/lag_fit.py --seeds 1 2 3 4 5 6     # about 10 s on 2 cores
    .venv/bin/python bench/lag_fit.py --seeds 1 2 3 4 5 6 --reference 0 4   # the ninth round's fit, 80 s
"""

from __future__ import annotations

import argparse
import math
import sys
from multiprocessing import Pool

import numpy as np

from fricomp import montecarlo as mc
from fricomp import presets, protocol

CLASSES = {
    "ideal sensor": lambda bits: bits == 0,
    "2^14-2^15 encoders": lambda bits: bits in (14, 15),
    "2^16-2^20 encoders": lambda bits: bits >= 16,
}


LAGS, GRID, DELAYS = 16, 40, 5  # the core's FC_LAG_LAGS, FC_LAG_STEPS, FC_LAG_DELAYS
DECAYS = (0, 8, 16, 24, 32, 40, 50, 60, 70, 80, 95, 110, 125, 140, 160, 180, 205, 235, 270, 320)  # [1/s]
REFERENCE: tuple[int, float] | None = None  # --reference W S


def pulse_response(tau: float, decay: float, substeps: int = 64) -> np.ndarray:
    """[reading][i], i = 0..LAGS: the speed's response to a one-period unit torque pulse through a first-order lag
    of tau periods and a decay of decay x period per period, at each period's end (0) and as its mean (1)."""
    h, torque, w, dt = np.zeros((2, LAGS + 1)), 0.0, 0.0, 1.0 / substeps
    for i in range(1, LAGS + 1):
        u, total = (1.0 if i == 1 else 0.0), 0.0
        for _ in range(substeps):
            torque = u if tau == 0 else torque + (u - torque) * (1 - math.exp(-dt / tau))
            w += dt * (torque - decay * w)
            total += w
        h[0, i], h[1, i] = w, total / substeps
    return h


_MODELS: dict = {}


def reference_fit(g, noise: float, window: int, select: float, period: float) -> float:
    """The lag [s] of the grid that the response g(1..LAGS) shows (see the module's doc)."""
    if not _MODELS:
        _MODELS.update({(t, q): pulse_response(t / 4, q * period) for t in range(GRID + 1) for q in DECAYS})
    g = np.asarray(g, float)
    sse = np.full(GRID + 1, np.inf)
    for (t, _), h in _MODELS.items():
        for v in range(2):
            for d in range(DELAYS):
                n = min(LAGS, d + window) if window > 0 else LAGS
                model = np.zeros(LAGS + 1)
                model[1 + d :] = h[v, 1 : LAGS + 1 - d]
                gw, hw = g[1 : n + 1], model[1 : n + 1]
                if hw @ hw > 0:
                    sse[t] = min(sse[t], gw @ gw - (hw @ gw) ** 2 / (hw @ hw))
    return float(np.flatnonzero(sse <= sse.min() + select * noise)[0]) / 4 * period


def identified(spec: tuple[int, int]) -> dict:
    """The true lag, the sensor and the identified lag of one family case."""
    seed, case = spec
    p = mc.family_draw(seed, case)
    controller = mc._family_controller("neurofuzzy", p["controller_seed"])
    sim = protocol.closed_loop(mc.family_plant(p), controller, mc.family_sensor(p), presets.PERIOD)
    sim.run(np.zeros(int(round((controller.commission.excite_time + 0.01) / presets.PERIOD))))
    ident = sim.identification or {}
    lag = ident.get("lag")
    if REFERENCE is not None and lag is not None and math.isfinite(lag):
        comm = sim._controller_ptr().nfc.comm  # the core's dither response and its increments' variance
        noise = comm.dw2 / comm.lag_n / comm.d2 if comm.lag_n and comm.d2 > 0 else math.nan
        g = [comm.lag_g[i] for i in range(LAGS + 1)]
        lag = reference_fit(g, noise, *REFERENCE, presets.PERIOD) if math.isfinite(noise) else None
    return {
        "seed": seed,
        "case": case,
        "tau": p["torque_lag"],
        "bits": p["encoder_bits"],
        "lag": float(lag) if lag is not None and math.isfinite(lag) else None,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6])
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument(
        "--reference",
        nargs=2,
        type=float,
        metavar=("W", "S"),
        help="the Python reference fit over the delay + W samples (0: all), threshold S x one increment's variance",
    )
    args = ap.parse_args(argv)
    global REFERENCE
    REFERENCE = (int(args.reference[0]), args.reference[1]) if args.reference else None
    specs = [(s, c) for s in args.seeds for c in range(args.cases)]
    with Pool(args.workers) as pool:
        rows = pool.map(identified, specs, chunksize=8)
    unfinished = [(r["seed"], r["case"]) for r in rows if r["lag"] is None]
    print("| sensor | cases | τ > 1 ms: identified / τ, 10 / 50 / 90 % | found 0 | τ < 0.5 ms: 90 % / largest [ms] |")
    print("|---|---:|---|---:|---|")
    for name, member in CLASSES.items():
        sub = [r for r in rows if member(r["bits"]) and r["lag"] is not None]
        lagged = np.array([r["lag"] / r["tau"] for r in sub if r["tau"] > 1e-3])
        lagless = np.array([r["lag"] for r in sub if r["tau"] < 0.5e-3])
        q = np.quantile(lagged, [0.1, 0.5, 0.9]) if lagged.size else [float("nan")] * 3
        small = f"{1e3 * np.quantile(lagless, 0.9):.2f} / {1e3 * lagless.max():.2f}" if lagless.size else "–"
        zero = 100 * float(np.mean(lagged == 0)) if lagged.size else float("nan")
        print(f"| {name} | {len(sub)} | {q[0]:.2f} / {q[1]:.2f} / {q[2]:.2f} | {zero:.0f} % | {small} |")
    if unfinished:
        print(f"\nstill exciting after its excitation time (a retried commissioning), left out: {unfinished}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
