"""Helpers shared by the experiments: the paper preset, simulation with progress, output writers.

The paper preset's values live in :mod:`fricomp.presets` (one place); the
shipped ``configs/paper.toml`` spells out the same scenario and a test keeps the
two equal. Everything an experiment writes goes through :func:`write_csv`,
:func:`write_columns`, :func:`write_json` and :func:`save_figure`, so files are
complete or absent (each is written to a temporary name and renamed).

Examples
--------
>>> from fricomp.experiments import common
>>> res = common.simulate(common.paper_plant(), common.paper_controller(),
...                       common.paper_step(duration=1.0))
>>> round(common.step_metrics(res)["overshoot"], 3)
0.0
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fricomp import plots, presets
from fricomp import reference as ref
from fricomp._io import atomic_write_text
from fricomp.controllers import Controller, PIController
from fricomp.friction import Friction, NoFriction
from fricomp.plant import Plant, Sensor
from fricomp.progress import Progress, run_chunked
from fricomp.result import Result
from fricomp.runtime import Simulation

__all__ = [
    "Experiment",
    "PERIOD",
    "STEP_AMPLITUDE",
    "paper_plant",
    "paper_friction",
    "paper_pi",
    "paper_controller",
    "paper_step",
    "simulate",
    "step_metrics",
    "write_csv",
    "write_columns",
    "write_json",
    "save_figure",
    "plots",
    "jsonable",
    "REQUIRED_COLUMNS",
]

PERIOD = presets.PERIOD  # s (1 kHz)
STEP_AMPLITUDE = presets.STEP_AMPLITUDE  # rad/s
STEP_DURATION = 10.0  # s, as configs/paper.toml
REQUIRED_COLUMNS = ("t", "reference", "velocity", "torque")


@dataclass(frozen=True)
class Experiment:
    """A named, registered experiment.

    Attributes
    ----------
    name : str
        What ``fricomp run NAME`` takes, e.g. ``"paper-fig5"``.
    description : str
        One line, shown by ``fricomp list``.
    output : str
        Where it writes, relative to the output root, e.g. ``"paper/fig5"``.
    run : callable
        ``run(out_dir: pathlib.Path, progress: Progress) -> dict``: writes its files
        into ``out_dir`` (which exists and is empty) and returns its metrics.
    """

    name: str
    description: str
    output: str
    run: Callable[[Path, Progress], dict]


def paper_friction() -> Friction:
    """Stribeck friction of the paper preset (F_c = 0.3, F_s = 0.5 N·m, w_s = 0.05 rad/s, delta = 2)."""
    return presets.paper_friction()


def paper_plant(friction: bool | Friction = True) -> Plant:
    """The eq. (13) motor; ``friction`` True (preset Stribeck), False (none) or a model.

    Examples
    --------
    >>> from fricomp.experiments.common import paper_plant
    >>> paper_plant(False).friction.name, paper_plant().friction.name
    ('none', 'stribeck')
    """
    if friction is True:
        return presets.paper_plant()
    return presets.paper_plant(friction=NoFriction() if friction is False else friction)


def paper_pi():
    """Kp = 4, Ki = 2, |T| <= 10 N·m, anti-windup."""
    return presets.paper_pi()


def paper_controller() -> Controller:
    """The PI controller with the paper's gains."""
    return PIController(pi=paper_pi())


def paper_step(
    duration: float = STEP_DURATION, amplitude: float = STEP_AMPLITUDE, period: float = PERIOD
) -> np.ndarray:
    """The step reference of Figs. 5-7: ``amplitude`` rad/s from t = 0."""
    return ref.step(duration=duration, period=period, amplitude=amplitude)


def simulate(
    plant: Plant,
    controller: Controller,
    reference,
    *,
    period: float = PERIOD,
    sensor: Sensor | None = None,
    load=None,
    progress: Progress | None = None,
) -> Result:
    """One closed-loop run from rest, in chunks that advance ``progress``."""
    sim = Simulation(plant, controller, sensor, period=period)
    return run_chunked(sim, reference, load, progress=progress)


def step_metrics(result: Result) -> dict:
    """``Result.metrics("step")`` without the fault list noise: RMS/IAE/ISE plus rise, overshoot, settling, e_ss."""
    return result.metrics("step")


def jsonable(value):
    """Numbers, arrays and dataclass-like values made JSON-safe; NaN and infinities become null."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return [jsonable(v) for v in value.tolist()]
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    return value


def write_json(path, data: dict) -> None:
    """``data`` as indented JSON (NaN/inf as null, so any JSON reader accepts it)."""
    atomic_write_text(Path(path), json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n")


def write_csv(result: Result, path, columns=None) -> None:
    """A run's signals (``Result.to_csv``; default every column, which includes REQUIRED_COLUMNS)."""
    result.to_csv(path, columns=columns)


def write_columns(path, columns: dict) -> None:
    """Named equal-length arrays as CSV with a header row, full float precision."""
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    lines = [",".join(names)] + [",".join(repr(float(x)) for x in row) for row in data]
    atomic_write_text(Path(path), "\n".join(lines) + "\n")


def save_figure(fig, path) -> None:
    """Write a matplotlib figure (PNG, 120 dpi) and close it."""
    plots.save(fig, path)
