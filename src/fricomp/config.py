"""Scenario files: a TOML description of one closed-loop run, checked strictly.

A scenario names the plant (with its friction model), the sensor, the controller,
the reference, the load, the sample rate and what to write. Every key is checked
before anything runs or is written: an unknown key at any level, a wrong type
(``true`` is not a number), a missing required value, a value out of range, or
``nan``/``inf`` anywhere except the fields documented as "``inf`` = no limit"
raises :class:`ConfigError`, whose message is one line naming the dotted key and
the offending value::

    plant.inertia: must be > 0, got -1.0

Schema (every key optional unless marked *required*; omitted values take the
defaults of the dataclasses in :mod:`fricomp.system` and :mod:`fricomp.friction`,
which are the paper's values, see ``configs/paper.toml``)::

    description = "free text, shown by `fricomp list`"

    [plant]                 # eq. (1): J dw/dt = -B w + T - T_f - T_d
    inertia = 0.0143        # J [kg·m²], > 0
    damping = 0.9385        # B [N·m·s/rad], >= 0
    torque_limit = 10.0     # [N·m], > 0; inf = no limit
    initial_velocity = 0.0  # [rad/s]
    torque_lag = 0.0        # [s], >= 0: first-order torque (current-loop) lag; 0 = none
    delay = 0               # [control periods], 0..8: computation/transport delay

    [plant.armature]        # omitted table = no armature circuit (not with torque_lag > 0)
    mode = "current_pi"     # current_pi (torque command -> current PI) | voltage (command in V)
    inductance = 2e-3       # L [H], > 0;  resistance = 1.0: R [Ohm], >= 0
    torque_constant = 0.5   # K_t [N·m/A], > 0;  emf_constant = 0.5: K_e [V·s/rad], >= 0
    voltage_limit = 48.0    # [V], > 0; inf = no limit
    current_kp = 6.283      # [V/A], >= 0;  current_ki = 3141.6: [V/(A·s)], >= 0

    [plant.friction]        # omitted table = no friction
    model = "stribeck"      # required: none coulomb stribeck asymmetric lugre dahl tanh table
    coulomb = 0.3           # model parameters, as the fields of fricomp.friction.<Model>
    ...                     # asymmetric: tables [plant.friction.positive] / [.negative]

    [sensor]
    kind = "ideal"          # ideal | encoder
    counts_per_rev = 4096   # 1..2^32
    noise_std = 0.0         # [rad/s], >= 0
    seed = 1

    [controller]            # omitted table = PI with the paper's gains
    kind = "pi"             # required: pi | neurofuzzy | oracle
    dither = 0.0            # [N·m], >= 0
    dither_seed = 1
    # neurofuzzy only: learn_nfn, learn_nni, jacobian_min (-inf = none),
    # jacobian_max (inf = none), sign_deadband, sign_at_rest_from_error, error_from_plant,
    # law (indirect | sign | normalised | feedback_error | hybrid), gain, normalise, rest_gain,
    # rest_samples, rest_sign_level, low_speed_velocity (fricomp.NeuroFuzzyController, docs/learning.md)
    [controller.pi]         # kp, ki (>= 0), output_limit (> 0, inf = none), anti_windup
    [controller.nfn]        # neurofuzzy only: the fields of fricomp.system.NFN
    [controller.nni]        # neurofuzzy only: the fields of fricomp.system.NNI
    [controller.pretrain]   # neurofuzzy only: NNI pre-training before the run (docs/learning.md)
    duration = 10.0         # [s], > 0, under PI with the NFN frozen
    excitation = "levels"   # levels (random velocity levels, held 0.5 s) | chirp (0.05 -> 2 Hz)
    amplitude = 1.5         # [rad/s], > 0, of the excitation reference
    dither = 1.0            # [N·m], >= 0: uniform torque dither that makes dw/dT identifiable
    jacobian_floor_fraction = 0.8   # > 0: NFN update uses max(J, fraction x identified J); 0 = none
    [controller.commission] # neurofuzzy only: self-commissioning in the C core (fricomp.Commission)
    enable = true           # excite 10 s, identify, check, learn 20 s, compensate; not with [controller.pretrain]
    ...                     # the fields of fricomp.Commission; ranges checked by the C core
    [controller.plausibility] # neurofuzzy only: measurement plausibility (fricomp.Plausibility)
    enable = true           # ...and the fields of fricomp.Plausibility

    [reference]
    kind = "step"           # required: step sine sine_step square triangle ramp array
    amplitude = 1.0         # parameters as in fricomp.reference.<kind>
    # array: values = [...] or file = "ref.csv" (relative to this file; one
    # column, or `column` = a header name or 0-based index)

    [simulation]
    duration = 10.0         # [s], > 0; required (array: optional, must match)
    period = 0.001          # [s], > 0 -- or rate_hz = 1000.0, not both
    substeps = 10           # RK4 sub-steps per period, 1..1000

    [load]                  # load torque T_d = torque for start <= t < stop
    torque = 0.0            # [N·m]
    start = 0.0             # [s], >= 0
    stop = inf              # [s], > start; inf = never removed

    [output]
    csv = true
    plot = true
    metrics = "auto"        # auto | tracking | step | sine (auto: by reference kind)
    columns = ["t", "reference", "velocity", "torque"]   # default: every column

Examples
--------
>>> from fricomp import config
>>> s = config.loads('''
... [plant.friction]
... model = "coulomb"
... coulomb = 0.2
... [reference]
... kind = "step"
... [simulation]
... duration = 1.0
... ''')
>>> s.plant.friction, s.samples, s.period
(Coulomb(coulomb=0.2, viscous=0.0), 1000, 0.001)
>>> try:
...     config.loads('[plant]\\ninertia = -1.0\\n[reference]\\nkind = "step"\\n[simulation]\\nduration = 1.0')
... except config.ConfigError as err:
...     print(err)
plant.inertia: must be > 0, got -1.0
"""

from __future__ import annotations

import array
import csv
import dataclasses
import inspect
import io
import json
import math
import os
import stat
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from fricomp import friction as fr
from fricomp import reference as ref
from fricomp._c import CoreError, ffi, lib, status_name
from fricomp.result import Result
from fricomp.controllers import (
    LEARNING_LAWS,
    NFN,
    NNI,
    PI,
    Commission,
    Controller,
    NeuroFuzzyController,
    OracleController,
    PIController,
    Plausibility,
)
from fricomp.plant import Armature, Plant, Sensor
from fricomp.runtime import SIGNALS, Simulation

__all__ = [
    "ConfigError",
    "Scenario",
    "Output",
    "load",
    "loads",
    "from_dict",
    "resolve",
    "shipped_configs",
    "CONFIG_DIR",
    "core_error_message",
    "DEFAULT_MEMORY_BUDGET",
    "BYTES_PER_SAMPLE",
    "REFERENCE_FILE_MAX",
]

CONFIG_DIR = Path(__file__).with_name("configs")
"""Directory of the shipped example scenarios (package data)."""

DEFAULT_PERIOD = 0.001  # s; the project's 1 kHz (docs/control-rate.md)
DEFAULT_MEMORY_BUDGET = 2 * 2**30
"""Bytes a scenario may hold in memory (2 GiB): every duration, rate and sample count
is checked against it before anything is allocated; ``fricomp simulate
--memory-budget GIB`` raises it."""
# What one simulated sample costs while a run is held: every signal of
# fricomp.system.SIGNALS plus t, reference and load as float64, the fault bits and
# the commissioning phase (4 bytes each), twice over while
# fricomp.progress.run_chunked joins its chunks.
BYTES_PER_SAMPLE = 2 * ((len(SIGNALS) + 3) * 8 + 4 + 4)
REFERENCE_FILE_MAX = 256 * 2**20
"""Largest reference CSV read [bytes]; its value count is also held to the memory budget."""

CONTROLLERS: dict[str, type[Controller]] = {
    "pi": PIController,
    "neurofuzzy": NeuroFuzzyController,
    "oracle": OracleController,
}
REFERENCE_KINDS = ("step", "sine", "sine_step", "square", "triangle", "ramp", "array")
METRIC_KINDS = ("auto", "tracking", "step", "sine")
COLUMNS = ("t", "reference", "velocity", "measured", "torque", "t1", "t2", "friction", "load", "nni_output", "jacobian")

_MISSING = object()


class ConfigError(ValueError):
    """A scenario is invalid. ``str(err)`` is one line, ``key: problem, got value``.

    Parameters
    ----------
    key : str
        Dotted key, e.g. ``plant.friction.coulomb``.
    problem : str
        What is wrong, e.g. ``must be > 0``.
    value : object, optional
        The offending value, shown in TOML notation.
    """

    def __init__(self, key: str, problem: str, value: Any = _MISSING):
        self.key = key
        self.problem = problem
        self.value = None if value is _MISSING else value
        text = f"{key}: {problem}" if value is _MISSING else f"{key}: {problem}, got {_show(value)}"
        super().__init__(" ".join(text.split()))  # one line whatever the value holds


def _show(value: Any) -> str:
    """A value as TOML would spell it, kept short (messages stay on one line)."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, float):
        text = {math.inf: "inf", -math.inf: "-inf"}.get(value, "nan" if math.isnan(value) else repr(value))
    elif isinstance(value, str):
        text = json.dumps(value, ensure_ascii=False)
    elif isinstance(value, dict):
        text = "a table {" + ", ".join(list(value)[:5]) + ("..." if len(value) > 5 else "") + "}"
    elif isinstance(value, (list, tuple)):
        text = "[" + ", ".join(_show(v) for v in list(value)[:6]) + (", ...]" if len(value) > 6 else "]")
    else:
        text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a float"
    return {str: "a string", dict: "a table", list: "an array"}.get(type(value), type(value).__name__)


class _Table:
    """One TOML table being read: every key taken is checked; ``finish`` rejects the rest."""

    def __init__(self, data: Any, path: str):
        if not isinstance(data, dict):
            raise ConfigError(path, "must be a table", data)
        self.data = data
        self.path = path
        self.taken: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def has(self, name: str) -> bool:
        return name in self.data

    def raw(self, name: str, default: Any = _MISSING) -> Any:
        """The value as parsed, or ``default`` when absent (required when no default)."""
        self.taken.add(name)
        if name in self.data:
            return self.data[name]
        if default is _MISSING:
            raise ConfigError(self.key(name), "missing required value")
        return default

    def number(
        self,
        name: str,
        default: Any = _MISSING,
        *,
        gt: float | None = None,
        ge: float | None = None,
        allow_inf: bool = False,
        allow_neg_inf: bool = False,
    ) -> float:
        """A float; ints are accepted, booleans, NaN and infinities (unless allowed) are not."""
        if not self.has(name):
            return self.raw(name, default)
        return _check_number(
            self.key(name), self.raw(name), gt=gt, ge=ge, allow_inf=allow_inf, allow_neg_inf=allow_neg_inf
        )

    def integer(self, name: str, default: Any = _MISSING, *, ge: int | None = None, le: int | None = None) -> int:
        if not self.has(name):
            return self.raw(name, default)
        return _check_integer(self.key(name), self.raw(name), ge=ge, le=le)

    def boolean(self, name: str, default: Any = _MISSING) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise ConfigError(self.key(name), f"must be true or false, not {_type_name(value)}", value)
        return value

    def string(self, name: str, default: Any = _MISSING, choices: tuple | None = None, what: str = "") -> str:
        value = self.raw(name, default)
        if not isinstance(value, str):
            raise ConfigError(self.key(name), f"must be a string, not {_type_name(value)}", value)
        if choices is not None and value not in choices:
            raise ConfigError(
                self.key(name), f"unknown {what or 'value'} (expected one of: {', '.join(choices)})", value
            )
        return value

    def array(self, name: str, default: Any = _MISSING, *, length: int | None = None) -> Any:
        if not self.has(name):
            return self.raw(name, default)
        value = self.raw(name)
        if not isinstance(value, list):
            raise ConfigError(self.key(name), f"must be an array, not {_type_name(value)}", value)
        if length is not None and len(value) != length:
            raise ConfigError(self.key(name), f"must have {length} elements, has {len(value)}", value)
        return value

    def numbers(self, name: str, default: Any = _MISSING, *, length: int | None = None, **limits) -> Any:
        if not self.has(name):
            return self.raw(name, default)
        value = self.array(name, length=length)
        return tuple(_check_number(f"{self.key(name)}[{i}]", v, **limits) for i, v in enumerate(value))

    def integers(self, name: str, default: Any = _MISSING, *, length: int | None = None, **limits) -> Any:
        if not self.has(name):
            return self.raw(name, default)
        value = self.array(name, length=length)
        return tuple(_check_integer(f"{self.key(name)}[{i}]", v, **limits) for i, v in enumerate(value))

    def table(self, name: str) -> Optional["_Table"]:
        """The sub-table ``name``, or None when absent."""
        if name not in self.data:
            self.taken.add(name)
            return None
        return _Table(self.raw(name), self.key(name))

    def forbid(self, names, reason: str) -> None:
        """Reject any of ``names`` that is present (keys that do not apply to the chosen kind)."""
        for name in names:
            if name in self.data:
                raise ConfigError(self.key(name), reason, self.data[name])

    def finish(self) -> None:
        unknown = [k for k in self.data if k not in self.taken]
        if unknown:
            known = sorted(self.taken)
            hint = f" (expected one of: {', '.join(known)})" if known else " (this table takes no keys)"
            raise ConfigError(self.key(unknown[0]), "unknown key" + hint, self.data[unknown[0]])


def _check_number(
    key: str,
    value: Any,
    *,
    gt: float | None = None,
    ge: float | None = None,
    allow_inf: bool = False,
    allow_neg_inf: bool = False,
) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(key, f"must be a number, not {_type_name(value)}", value)
    x = float(value)
    if math.isnan(x):
        raise ConfigError(key, "must be finite", x)
    if math.isinf(x) and not ((allow_inf and x > 0) or (allow_neg_inf and x < 0)):
        allowed = "inf" if allow_inf else "-inf" if allow_neg_inf else ""
        raise ConfigError(key, "must be finite" + (f" (or {allowed}, meaning no limit)" if allowed else ""), x)
    if gt is not None and not x > gt:
        raise ConfigError(key, f"must be > {gt:g}", value)
    if ge is not None and not x >= ge:
        raise ConfigError(key, f"must be >= {ge:g}", value)
    return x


def _check_integer(key: str, value: Any, *, ge: int | None = None, le: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(key, f"must be an integer, not {_type_name(value)}", value)
    if ge is not None and value < ge:
        raise ConfigError(key, f"must be >= {ge}", value)
    if le is not None and value > le:
        raise ConfigError(key, f"must be <= {le}", value)
    return value


def _gib(nbytes: float) -> str:
    return f"{nbytes / 2**30:.3g} GiB"


def _check_budget(key: str, samples: float, value: Any, budget: int) -> None:
    """Refuse, before any allocation, a run whose signals would not fit in ``budget`` bytes."""
    need = samples * BYTES_PER_SAMPLE
    if need > budget:
        raise ConfigError(
            key,
            f"needs about {_gib(need)} for {samples:.4g} samples, above the memory budget of "
            f"{_gib(budget)} (raise it with --memory-budget)",
            value,
        )


# --------------------------------------------------------------------------- the scenario


@dataclass(frozen=True)
class Output:
    """What ``fricomp simulate`` writes: the CSV (optionally only some columns), the plot, which metrics."""

    csv: bool = True
    plot: bool = True
    metrics: str = "auto"
    columns: Optional[tuple] = None


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: the package objects plus the sampled reference and load.

    Attributes
    ----------
    plant : fricomp.Plant
    sensor : fricomp.Sensor
    controller : fricomp.Controller
    period : float
        Control period Ts [s].
    reference : numpy.ndarray
        w_d(k) [rad/s], one value per period.
    load : numpy.ndarray or None
        T_d(k) [N·m], or None for no load.
    reference_kind : str
    output : Output
    description : str
    source : pathlib.Path or None
        The file the scenario was read from.
    """

    plant: Plant
    sensor: Sensor
    controller: Controller
    period: float
    reference: np.ndarray = field(repr=False, compare=False)
    load: Optional[np.ndarray] = field(repr=False, compare=False)
    reference_kind: str = "step"
    output: Output = field(default_factory=Output)
    description: str = ""
    source: Optional[Path] = None
    pretrain: Optional["Pretrain"] = None

    @property
    def samples(self) -> int:
        return int(self.reference.size)

    @property
    def duration(self) -> float:
        return self.samples * self.period

    @property
    def metrics_kind(self) -> str:
        """The metric set of :meth:`fricomp.Result.metrics` this scenario is scored with."""
        if self.output.metrics != "auto":
            return self.output.metrics
        return {"step": "step", "sine": "sine", "sine_step": "sine", "square": "sine", "triangle": "sine"}.get(
            self.reference_kind, "tracking"
        )

    def simulation(self) -> Simulation:
        """A fresh closed loop of this scenario's plant, controller and sensor.

        With ``[controller.pretrain]`` the NNI is first pre-trained (and the
        Jacobian floor set) by :func:`fricomp.protocol.pretrained_simulation`.
        """
        if self.pretrain is None:
            return Simulation(self.plant, self.controller, self.sensor, period=self.period)
        from fricomp import protocol

        excitation = protocol.pretrain_reference(
            self.period,
            self.controller.nni.seed,
            duration=self.pretrain.duration,
            kind=self.pretrain.excitation,
            amplitude=self.pretrain.amplitude,
        )
        try:
            sim, _ = protocol.pretrained_simulation(
                self.controller,
                self.plant,
                self.sensor,
                self.period,
                excitation=excitation,
                dither=self.pretrain.dither,
            )
        except protocol.PretrainingError as exc:
            raise ConfigError("controller.pretrain", str(exc)) from None
        return sim

    def run(self, progress=None, chunk: int | None = None) -> Result:
        """Simulate the whole scenario from rest (in chunks, so a progress bar can move).

        Examples
        --------
        >>> from fricomp import config
        >>> res = config.load("paper").run()
        >>> res.t.size, round(float(res.velocity[-1]), 2)
        (10000, 1.0)
        """
        from fricomp.progress import run_chunked

        return run_chunked(self.simulation(), self.reference, self.load, progress=progress, chunk=chunk)

    def metrics(self, result: Result) -> dict:
        """The metrics of a run of this scenario (``metrics_kind``)."""
        return result.metrics(self.metrics_kind)


# --------------------------------------------------------------------------- sections


def _friction_params(t: _Table, cls: type) -> dict:
    """Reads the parameters of one friction model; the limits are those of fc_friction.h."""
    d = {f.name: f.default for f in dataclasses.fields(cls)}
    p: dict[str, Any] = {}
    if "coulomb" in d:
        positive = cls in (fr.LuGre, fr.Dahl)  # these divide by F_c
        p["coulomb"] = t.number("coulomb", d["coulomb"], **({"gt": 0.0} if positive else {"ge": 0.0}))
    if "breakaway" in d:
        p["breakaway"] = t.number("breakaway", d["breakaway"], ge=0.0)
        if p["breakaway"] < p["coulomb"]:
            raise ConfigError(t.key("breakaway"), f"must be >= coulomb ({p['coulomb']:g})", p["breakaway"])
    if "stribeck_velocity" in d:
        p["stribeck_velocity"] = t.number("stribeck_velocity", d["stribeck_velocity"], gt=0.0)
    if "stiffness" in d:
        p["stiffness"] = t.number("stiffness", d["stiffness"], gt=0.0)
    if "damping" in d:
        p["damping"] = t.number("damping", d["damping"], ge=0.0)
    if "exponent" in d:
        p["exponent"] = t.number("exponent", d["exponent"], **({"ge": 1.0} if cls is fr.Dahl else {"gt": 0.0}))
    if "velocity_scale" in d:
        p["velocity_scale"] = t.number("velocity_scale", d["velocity_scale"], gt=0.0)
    if "viscous" in d:
        p["viscous"] = t.number("viscous", d["viscous"], ge=0.0)
    if cls is fr.Table:
        velocity = t.numbers("velocity", d["velocity"], ge=0.0)
        torque = t.numbers("torque", d["torque"], ge=0.0)
        if not 2 <= len(velocity) <= lib.FC_TABLE_MAX:
            raise ConfigError(t.key("velocity"), f"must have 2..{lib.FC_TABLE_MAX} points", list(velocity))
        if velocity[0] != 0.0 or any(b <= a for a, b in zip(velocity, velocity[1:])):
            raise ConfigError(t.key("velocity"), "must start at 0 and increase strictly", list(velocity))
        if len(torque) != len(velocity):
            raise ConfigError(t.key("torque"), f"must have as many points as velocity ({len(velocity)})", list(torque))
        p["velocity"], p["torque"] = velocity, torque
    return p


def _friction(t: Optional[_Table]) -> fr.Friction:
    if t is None:
        return fr.NoFriction()
    model = t.string("model", choices=tuple(fr.MODELS), what="friction model")
    cls = fr.MODELS[model]
    if cls is fr.Asymmetric:
        sides = {}
        defaults = {f.name: f.default_factory() for f in dataclasses.fields(fr.Asymmetric)}
        for side in ("positive", "negative"):
            sub = t.table(side)
            if sub is None:
                sides[side] = defaults[side]
            else:
                sides[side] = fr.Stribeck(**_friction_params(sub, fr.Stribeck))
                sub.finish()
        model_obj = fr.Asymmetric(**sides)
    else:
        model_obj = cls(**_friction_params(t, cls))
    t.finish()
    return model_obj


def _armature(t: Optional[_Table]) -> Optional[Armature]:
    if t is None:
        return None
    d = Armature()
    arm = Armature(
        mode=t.string("mode", d.mode, choices=tuple(Armature.MODES), what="armature mode"),
        inductance=t.number("inductance", d.inductance, gt=0.0),
        resistance=t.number("resistance", d.resistance, ge=0.0),
        torque_constant=t.number("torque_constant", d.torque_constant, gt=0.0),
        emf_constant=t.number("emf_constant", d.emf_constant, ge=0.0),
        voltage_limit=t.number("voltage_limit", d.voltage_limit, gt=0.0, allow_inf=True),
        current_kp=t.number("current_kp", d.current_kp, ge=0.0),
        current_ki=t.number("current_ki", d.current_ki, ge=0.0),
    )
    t.finish()
    return arm


def _plant(t: Optional[_Table], substeps: int) -> Plant:
    d = Plant()
    if t is None:
        return dataclasses.replace(d, substeps=substeps)
    plant = Plant(
        inertia=t.number("inertia", d.inertia, gt=0.0),
        damping=t.number("damping", d.damping, ge=0.0),
        torque_limit=t.number("torque_limit", d.torque_limit, gt=0.0, allow_inf=True),
        initial_velocity=t.number("initial_velocity", d.initial_velocity),
        substeps=substeps,
        friction=_friction(t.table("friction")),
        torque_lag=t.number("torque_lag", d.torque_lag, ge=0.0),
        delay=t.integer("delay", d.delay, ge=0, le=lib.FC_MAX_DELAY),
        armature=_armature(t.table("armature")),
    )
    if plant.armature is not None and plant.torque_lag > 0:
        raise ConfigError(
            t.key("torque_lag"), "must be 0 with [plant.armature] (the circuit is the current loop)", plant.torque_lag
        )
    t.finish()
    return plant


def _sensor(t: Optional[_Table]) -> Sensor:
    d = Sensor()
    if t is None:
        return d
    sensor = Sensor(
        kind=t.string("kind", d.kind, choices=tuple(Sensor.KINDS), what="sensor kind"),
        counts_per_rev=t.number("counts_per_rev", d.counts_per_rev, ge=1.0),
        noise_std=t.number("noise_std", d.noise_std, ge=0.0),
        seed=t.integer("seed", d.seed, ge=0, le=2**32 - 1),
    )
    if sensor.counts_per_rev > lib.FC_MAX_COUNTS_PER_REV:  # the C core's bound (fc_types.h)
        raise ConfigError(
            t.key("counts_per_rev"), f"must be <= {lib.FC_MAX_COUNTS_PER_REV} (2^32)", sensor.counts_per_rev
        )
    t.finish()
    return sensor


def _pi(t: Optional[_Table]) -> PI:
    d = PI()
    if t is None:
        return d
    pi = PI(
        kp=t.number("kp", d.kp, ge=0.0),
        ki=t.number("ki", d.ki, ge=0.0),
        output_limit=t.number("output_limit", d.output_limit, gt=0.0, allow_inf=True),
        anti_windup=t.boolean("anti_windup", d.anti_windup),
    )
    t.finish()
    return pi


def _nni(t: Optional[_Table]) -> NNI:
    d = NNI()
    if t is None:
        return d
    nni = NNI(
        hidden=t.integer("hidden", d.hidden, ge=1, le=lib.FC_NNI_MAX_HIDDEN),
        rate=t.number("rate", d.rate, ge=0.0),
        use_bias=t.boolean("use_bias", d.use_bias),
        torque_scale=t.number("torque_scale", d.torque_scale, gt=0.0),
        velocity_scale=t.number("velocity_scale", d.velocity_scale, gt=0.0),
        init_range=t.number("init_range", d.init_range, ge=0.0),
        seed=t.integer("seed", d.seed, ge=0, le=2**32 - 1),
    )
    t.finish()
    return nni


def _nfn(t: Optional[_Table]) -> NFN:
    d = NFN()
    if t is None:
        return d
    n_in = lib.FC_NFN_INPUTS
    terms = t.integers("terms", tuple(d.terms), length=n_in, ge=1, le=lib.FC_NFN_MAX_TERMS)
    width_floor = t.number("width_floor", d.width_floor, gt=0.0)

    def per_term(name: str, **limits):
        rows = t.array(name, None, length=n_in)
        if rows is None:
            return None
        out = []
        for i, row in enumerate(rows):
            key = f"{t.key(name)}[{i}]"
            if not isinstance(row, list) or len(row) != terms[i]:
                raise ConfigError(key, f"must be an array of {terms[i]} numbers (terms[{i}])", row)
            out.append(tuple(_check_number(f"{key}[{j}]", v, **limits) for j, v in enumerate(row)))
        return tuple(out)

    rules = int(np.prod(terms))
    weights = t.numbers("weights", None)
    if weights is not None and len(weights) != rules:
        raise ConfigError(t.key("weights"), f"must have one value per rule ({rules})", list(weights))
    nfn = NFN(
        terms=terms,
        input_scale=t.numbers("input_scale", tuple(d.input_scale), length=n_in, gt=0.0),
        output_scale=t.number("output_scale", d.output_scale, gt=0.0),
        centres=per_term("centres"),
        widths=per_term("widths", gt=width_floor),
        weights=weights,
        rate_weight=t.number("rate_weight", d.rate_weight, ge=0.0),
        rate_centre=t.number("rate_centre", d.rate_centre, ge=0.0),
        rate_width=t.number("rate_width", d.rate_width, ge=0.0),
        width_floor=width_floor,
        weight_limit=t.number("weight_limit", d.weight_limit, gt=0.0),
        centre_limit=t.number("centre_limit", d.centre_limit, gt=0.0),
    )
    t.finish()
    return nfn


_NEUROFUZZY_KEYS = (
    "learn_nfn",
    "learn_nni",
    "jacobian_min",
    "jacobian_max",
    "sign_deadband",
    "sign_at_rest_from_error",
    "error_from_plant",
    "law",
    "gain",
    "normalise",
    "rest_gain",
    "rest_samples",
    "rest_sign_level",
    "low_speed_velocity",
    "nfn",
    "nni",
    "pretrain",
    "commission",
    "plausibility",
)


def _core_table(t: Optional[_Table], cls, ctype: str, default_fn, validate_fn):
    """A table of the fields of ``cls`` (Commission, Plausibility), each range checked by the C core.

    The fields are applied one at a time onto the core's defaults and the core's
    validator runs after each, so the first value it refuses is the one named.
    """
    if t is None:
        return cls()
    d = cls()
    cfg = ffi.new(f"{ctype} *", default_fn())
    values = {}
    for f in dataclasses.fields(cls):
        default = getattr(d, f.name)
        if isinstance(default, bool):
            value = t.boolean(f.name, default)
        elif isinstance(default, int):
            value = t.integer(f.name, default, ge=-(2**31), le=2**31 - 1)  # int32_t in C
        else:
            value = t.number(f.name, default, allow_inf=math.isinf(default))
        setattr(cfg, f.name, int(value) if isinstance(value, bool) else value)
        st = validate_fn(cfg)
        if st != lib.FC_OK:
            raise ConfigError(
                t.key(f.name),
                f"out of range (the C core refuses it: {status_name(st)}; see {ctype} in csrc/fricomp/fc_commission.h)",
                value,
            )
        values[f.name] = value
    t.finish()
    return cls(**values)


@dataclass(frozen=True)
class Pretrain:
    """NNI pre-training before a neuro-fuzzy run (fricomp.protocol.pretrained_simulation)."""

    duration: float = 10.0
    dither: float = 1.0
    excitation: str = "levels"
    amplitude: float = 1.5


def _pretrain(t: Optional[_Table]) -> tuple[Optional[Pretrain], Optional[float]]:
    from fricomp.protocol import EXCITATIONS

    if t is None:
        return None, None
    p = Pretrain(
        duration=t.number("duration", Pretrain.duration, gt=0.0),
        dither=t.number("dither", Pretrain.dither, ge=0.0),
        excitation=t.string("excitation", Pretrain.excitation, choices=EXCITATIONS, what="excitation kind"),
        amplitude=t.number("amplitude", Pretrain.amplitude, gt=0.0),
    )
    fraction = t.number("jacobian_floor_fraction", 0.8, ge=0.0)
    t.finish()
    return p, (fraction if fraction > 0 else None)


def _controller(t: Optional[_Table]) -> tuple[Controller, Optional[Pretrain]]:
    if t is None:
        return PIController(), None
    kind = t.string("kind", choices=tuple(CONTROLLERS), what="controller kind")
    common = dict(
        pi=_pi(t.table("pi")),
        dither=t.number("dither", 0.0, ge=0.0),
        dither_seed=t.integer("dither_seed", 1, ge=0, le=2**32 - 1),
    )
    if kind != "neurofuzzy":
        t.forbid(_NEUROFUZZY_KEYS, f'only for controller.kind = "neurofuzzy", not "{kind}"')
        t.finish()
        return CONTROLLERS[kind](**common), None
    d = NeuroFuzzyController()
    jmin = t.number("jacobian_min", d.jacobian_min, allow_neg_inf=True)
    jmax = t.number("jacobian_max", d.jacobian_max, allow_inf=True)
    if jmin > jmax:
        raise ConfigError(t.key("jacobian_max"), f"must be >= jacobian_min ({jmin:g})", jmax)
    c = NeuroFuzzyController(
        **common,
        nfn=_nfn(t.table("nfn")),
        nni=_nni(t.table("nni")),
        learn_nfn=t.boolean("learn_nfn", d.learn_nfn),
        learn_nni=t.boolean("learn_nni", d.learn_nni),
        jacobian_min=jmin,
        jacobian_max=jmax,
        sign_deadband=t.number("sign_deadband", d.sign_deadband, ge=0.0),
        sign_at_rest_from_error=t.boolean("sign_at_rest_from_error", d.sign_at_rest_from_error),
        error_from_plant=t.boolean("error_from_plant", d.error_from_plant),
        law=t.string("law", d.law, choices=LEARNING_LAWS, what="learning law"),
        gain=t.number("gain", d.gain),
        normalise=t.number("normalise", d.normalise, ge=0.0),
        rest_gain=t.number("rest_gain", d.rest_gain, ge=0.0),
        rest_samples=t.integer("rest_samples", d.rest_samples, ge=0, le=2**31 - 1),
        rest_sign_level=t.number("rest_sign_level", d.rest_sign_level, gt=0.0),
        low_speed_velocity=t.number("low_speed_velocity", d.low_speed_velocity, ge=0.0),
    )
    commission = _core_table(
        t.table("commission"),
        Commission,
        "fc_commission_config_t",
        lib.fc_commission_default_config,
        lib.fc_commission_validate,
    )
    plausibility = _core_table(
        t.table("plausibility"),
        Plausibility,
        "fc_plausibility_config_t",
        lib.fc_plausibility_default_config,
        lib.fc_plausibility_validate,
    )
    pretrain, fraction = _pretrain(t.table("pretrain"))
    if commission.enable and pretrain is not None:
        raise ConfigError(
            t.key("pretrain"),
            "not with controller.commission.enable = true (the controller identifies the plant itself)",
            t.data["pretrain"],
        )
    t.finish()
    return c.replace(jacobian_floor_fraction=fraction, commission=commission, plausibility=plausibility), pretrain


def _reference_parameters(kind: str) -> dict:
    """Parameter names and defaults of ``fricomp.reference.<kind>``, from its signature."""
    sig = inspect.signature(getattr(ref, kind))
    return {n: p.default for n, p in sig.parameters.items() if n not in ("duration", "period")}


# reference parameters that are times or rates (a sign error there is a typo, not a design)
_NON_NEGATIVE = {"start", "step_time"}
_POSITIVE = {"frequency"}


def _reference(
    t: _Table, period: float, duration: Optional[float], base_dir: Optional[Path], duration_key: str, max_samples: int
) -> tuple[np.ndarray, str]:
    kind = t.string("kind", choices=REFERENCE_KINDS, what="reference kind")
    if kind == "array":
        values = _reference_array(t, base_dir, max_samples)
        t.finish()
        if duration is not None and abs(duration / period - values.size) > 0.5:
            raise ConfigError(
                duration_key,
                f"does not match the {values.size} reference values at period "
                f"{period:g} s ({values.size * period:g} s)",
                duration,
            )
        return values, kind
    params = {}
    for name, default in _reference_parameters(kind).items():
        if default is None:  # optional, computed by the function when absent
            if t.has(name):
                params[name] = t.number(name, ge=0.0 if name in _NON_NEGATIVE else None)
            else:
                t.raw(name, None)
        else:
            params[name] = t.number(
                name, float(default), ge=0.0 if name in _NON_NEGATIVE else None, gt=0.0 if name in _POSITIVE else None
            )
    t.finish()
    if duration is None:
        raise ConfigError(duration_key, "missing required value")
    return getattr(ref, kind)(duration=duration, period=period, **params), kind


def _reference_array(t: _Table, base_dir: Optional[Path], max_samples: int) -> np.ndarray:
    if t.has("values") == t.has("file"):
        raise ConfigError(t.key("values"), 'give exactly one of "values" or "file" for kind = "array"')
    if t.has("values"):
        t.forbid(("column",), 'only with "file"')
        values = np.array(t.numbers("values"), dtype=float)
        if values.size == 0:
            raise ConfigError(t.key("values"), "must not be empty", [])
        if values.size > max_samples:
            _check_budget(t.key("values"), values.size, f"{values.size} values", max_samples * BYTES_PER_SAMPLE)
        return values
    name = t.string("file")
    column = t.raw("column", None)
    if column is not None and (isinstance(column, bool) or not isinstance(column, (str, int))):
        raise ConfigError(t.key("column"), "must be a header name or a 0-based index", column)
    path = Path(name).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    return _read_reference_csv(path, column, t.key("file"), t.key("column"), name, max_samples)


def _read_text_file(path: Path, key: str, shown: str, limit: int) -> str:
    """A regular file's text, at most ``limit`` bytes, strict UTF-8 (a BOM is allowed).

    A FIFO, a device (``/dev/zero``) or a directory is refused before it is read,
    so a name in a scenario can neither hang the run nor fill the memory.
    """
    try:
        # O_NONBLOCK: should the name turn into a FIFO between the check and the
        # read, open() still returns at once instead of waiting for a writer
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise ConfigError(key, f"cannot read ({exc.strerror or exc})", shown) from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise ConfigError(key, "is a directory" if stat.S_ISDIR(mode) else "is not a regular file", shown)
    with os.fdopen(fd, "rb") as fh:
        try:
            data = fh.read(limit + 1)
        except OSError as exc:
            raise ConfigError(key, f"cannot read ({exc.strerror or exc})", shown) from None
    if len(data) > limit:
        raise ConfigError(key, f"is larger than {limit // 2**20} MiB", shown)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ConfigError(key, f"line {line} of {shown}: not UTF-8 text (byte 0x{data[exc.start]:02x})") from None


def _read_reference_csv(path: Path, column, file_key: str, column_key: str, shown: str, max_samples: int) -> np.ndarray:
    text = _read_text_file(path, file_key, shown, REFERENCE_FILE_MAX)
    reader = csv.reader(io.StringIO(text, newline=""))
    header = None
    index = None
    values = array.array("d")  # 8 bytes a value, however many lines the file has
    try:
        for row in reader:
            if not row or not any(c.strip() for c in row):
                continue
            line = reader.line_num
            if index is None:  # the first non-empty row: a header, or the first values
                try:
                    float(row[0])
                except ValueError:
                    header = [c.strip() for c in row]
                    index = _reference_column(column, header, len(row), column_key, shown)
                    continue
                index = _reference_column(column, header, len(row), column_key, shown)
            try:
                x = float(row[index])
            except (ValueError, IndexError):
                raise ConfigError(
                    file_key,
                    f"line {line} of {shown}: not a number in column {index}",
                    row[index] if index < len(row) else "",
                ) from None
            if not math.isfinite(x):
                raise ConfigError(file_key, f"line {line} of {shown}: must be finite", x)
            if len(values) >= max_samples:
                _check_budget(file_key, len(values) + 1, shown, max_samples * BYTES_PER_SAMPLE)
            values.append(x)
    except csv.Error as exc:
        raise ConfigError(file_key, f"line {reader.line_num} of {shown}: not CSV ({exc})") from None
    if not values:
        raise ConfigError(file_key, "holds no values", shown)
    return np.frombuffer(values, dtype=float).copy()


def _reference_column(column, header, width: int, column_key: str, shown: str) -> int:
    """The 0-based column to read, from ``column`` (None, a header name or an index)."""
    if column is None:
        if width != 1:
            raise ConfigError(column_key, f"missing: the file has {width} columns", shown)
        return 0
    if isinstance(column, str):
        if header is None or column not in header:
            raise ConfigError(
                column_key,
                f"no such column in {shown}" + (f" ({', '.join(header)})" if header else " (it has no header)"),
                column,
            )
        return header.index(column)
    return column


def _load(t: Optional[_Table], period: float, samples: int) -> Optional[np.ndarray]:
    if t is None:
        return None
    torque = t.number("torque", 0.0)
    start = t.number("start", 0.0, ge=0.0)
    stop = t.number("stop", math.inf, allow_inf=True)
    if not stop > start:
        raise ConfigError(t.key("stop"), f"must be > start ({start:g})", stop)
    t.finish()
    time = np.arange(samples) * period
    return np.where((time >= start - 1e-12) & (time < stop - 1e-12), torque, 0.0)


def _output(t: Optional[_Table]) -> Output:
    if t is None:
        return Output()
    out = Output(
        csv=t.boolean("csv", True),
        plot=t.boolean("plot", True),
        metrics=t.string("metrics", "auto", choices=METRIC_KINDS, what="metric set"),
    )
    columns = t.array("columns", None)
    if columns == []:
        raise ConfigError(t.key("columns"), "must name at least one column (omit it for every column)", columns)
    if columns is not None:
        for i, c in enumerate(columns):
            if not isinstance(c, str) or c not in COLUMNS:
                raise ConfigError(
                    f"{t.key('columns')}[{i}]", f"unknown column (expected one of: {', '.join(COLUMNS)})", c
                )
        out = dataclasses.replace(out, columns=tuple(columns))
    t.finish()
    return out


def _simulation(t: Optional[_Table]) -> tuple[float, Optional[float], int]:
    if t is None:
        return DEFAULT_PERIOD, None, Plant().substeps
    if t.has("period") and t.has("rate_hz"):
        raise ConfigError(t.key("rate_hz"), "give period or rate_hz, not both", t.data["rate_hz"])
    if t.has("rate_hz"):
        t.taken.add("period")
        period = 1.0 / t.number("rate_hz", gt=0.0)
    else:
        t.taken.add("rate_hz")
        period = t.number("period", DEFAULT_PERIOD, gt=0.0)
    duration = t.number("duration", None, gt=0.0)
    substeps = t.integer("substeps", Plant().substeps, ge=1, le=lib.FC_MAX_SUBSTEPS)
    t.finish()
    if duration is not None and duration < period:
        raise ConfigError(t.key("duration"), f"must be at least one period ({period:g} s)", duration)
    return period, duration, substeps


def _plant_status(plant: Plant, pcfg, period: float) -> int:
    """fc_plant_init, then whether the plant can be integrated at this period (FC_ERR_STIFF)."""
    p = ffi.new("fc_plant_t *")
    status = lib.fc_plant_init(p, pcfg)
    if status == lib.FC_OK and lib.fc_plant_check_period(p, period) == lib.FC_ERR_STIFF:
        # name the setting that makes it stiff: the bristles, the circuit, or else the period itself
        if hasattr(plant.friction, "stiffness"):
            key, value = "plant.friction.stiffness", plant.friction.stiffness
        elif plant.armature is not None:
            key, value = "plant.armature.inductance", plant.armature.inductance
        else:
            key, value = "simulation.period", period
        raise ConfigError(
            key,
            f"too stiff for the plant integrator at period {period:g} s even with "
            f"{lib.FC_MAX_SUBSTEPS} RK4 sub-steps (FC_ERR_STIFF)",
            value,
        )
    return status


def _core_check(plant: Plant, sensor: Sensor, controller: Controller, period: float) -> None:
    """Let the C core validate each part, so a core rejection still names the section."""
    fcfg = plant.friction.c_config()
    parts = [("plant.friction", lambda: lib.fc_friction_validate(fcfg))]
    pcfg = ffi.new("fc_plant_config_t *", lib.fc_plant_default_config())
    plant.fill(pcfg)
    parts.append(("plant", lambda: _plant_status(plant, pcfg, period)))
    scfg = ffi.new("fc_sensor_config_t *", lib.fc_sensor_default_config())
    sensor.fill(scfg)
    parts.append(("sensor", lambda: lib.fc_sensor_init(ffi.new("fc_sensor_t *"), scfg, 0.0)))
    ccfg = controller.c_config(period)
    parts.append(("controller", lambda: lib.fc_controller_init(ffi.new("fc_controller_t *"), ccfg)))
    for key, init in parts:
        status = init()
        if status != lib.FC_OK:
            raise ConfigError(key, f"rejected by the C core ({status_name(status)})")


def core_error_message(err: CoreError) -> str:
    """One line for a :class:`fricomp.CoreError` met outside scenario loading."""
    return " ".join(str(err).split())


# --------------------------------------------------------------------------- entry points


def from_dict(
    data: dict, base_dir: Optional[Path] = None, source: Optional[Path] = None, *, memory_budget: Optional[int] = None
) -> Scenario:
    """Validate a parsed TOML document and build the scenario.

    Parameters
    ----------
    data : dict
        As returned by ``tomllib.load``.
    base_dir : pathlib.Path, optional
        Where relative file names (``reference.file``) are looked up; default the working directory.
    source : pathlib.Path, optional
        Recorded in :attr:`Scenario.source`.
    memory_budget : int, optional
        Bytes the run may hold (default :data:`DEFAULT_MEMORY_BUDGET`); checked before any allocation.

    Raises
    ------
    ConfigError

    Examples
    --------
    >>> from fricomp import config
    >>> s = config.from_dict({"reference": {"kind": "array", "values": [0.0, 1.0, 1.0]},
    ...                       "simulation": {"rate_hz": 100.0}})
    >>> s.period, s.samples, s.controller.name
    (0.01, 3, 'pi')
    """
    top = _Table(data, "")
    description = top.string("description", "")
    period, duration, substeps = _simulation(top.table("simulation"))
    plant = _plant(top.table("plant"), substeps)
    sensor = _sensor(top.table("sensor"))
    controller, pretrain = _controller(top.table("controller"))
    budget = DEFAULT_MEMORY_BUDGET if memory_budget is None else memory_budget
    pre_samples = 0.0
    if pretrain is not None:
        if pretrain.duration < period:
            raise ConfigError(
                "controller.pretrain.duration", f"must be at least one period ({period:g} s)", pretrain.duration
            )
        pre_samples = pretrain.duration / period
        _check_budget("controller.pretrain.duration", pre_samples, pretrain.duration, budget)
    if duration is not None:
        _check_budget("simulation.duration", duration / period + pre_samples, duration, budget)
    rt = top.table("reference")
    if rt is None:
        raise ConfigError("reference", "missing required table")
    max_samples = int(budget // BYTES_PER_SAMPLE - pre_samples)
    reference, kind = _reference(rt, period, duration, base_dir, "simulation.duration", max_samples)
    load = _load(top.table("load"), period, reference.size)
    output = _output(top.table("output"))
    top.finish()
    if output.columns is not None and controller.name != "neurofuzzy":
        for i, c in enumerate(output.columns):
            if c in ("nni_output", "jacobian"):
                raise ConfigError(
                    f"output.columns[{i}]", f'only for controller.kind = "neurofuzzy", not "{controller.name}"', c
                )
    _core_check(plant, sensor, controller, period)
    scenario = Scenario(
        plant=plant,
        sensor=sensor,
        controller=controller,
        period=period,
        reference=reference,
        load=load,
        reference_kind=kind,
        output=output,
        description=description,
        source=source,
        pretrain=pretrain,
    )
    if scenario.metrics_kind == "step" and reference[-1] == 0.0:
        raise ConfigError(
            "output.metrics" if output.metrics == "step" else "reference",
            "step metrics need a non-zero final reference value",
            float(reference[-1]),
        )
    return scenario


def loads(
    text: str, base_dir: Optional[Path] = None, source: Optional[Path] = None, *, memory_budget: Optional[int] = None
) -> Scenario:
    """Parse TOML text into a :class:`Scenario` (see the module docstring for the schema)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(str(source) if source else "toml", f"invalid TOML: {exc}") from None
    return from_dict(data, base_dir=base_dir, source=source, memory_budget=memory_budget)


def shipped_configs() -> dict[str, Path]:
    """The example scenarios shipped in ``fricomp/configs``, by name (file stem).

    Examples
    --------
    >>> from fricomp import config
    >>> "paper" in config.shipped_configs()
    True
    """
    return {p.stem: p for p in sorted(CONFIG_DIR.glob("*.toml"))}


def resolve(name_or_path) -> Path:
    """A scenario file: an existing path, else the name of a shipped config (with or without ``.toml``).

    Raises
    ------
    ConfigError
        Neither a readable file nor a shipped name.
    """
    path = Path(name_or_path).expanduser()
    if path.is_file():
        return path
    shipped = shipped_configs()
    stem = path.name[:-5] if path.name.endswith(".toml") else path.name
    if path.parent == Path(".") and stem in shipped:
        return shipped[stem]
    if path.exists():
        raise ConfigError("config", "not a file", str(name_or_path))
    raise ConfigError("config", f"no such file or shipped config (shipped: {', '.join(shipped)})", str(name_or_path))


def load(name_or_path, *, memory_budget: Optional[int] = None) -> Scenario:
    """Read and validate a scenario file (a path, or a shipped name such as ``"paper"``).

    Raises
    ------
    ConfigError
        The file is missing, is not valid TOML, or any value is invalid.

    Examples
    --------
    >>> from fricomp import config
    >>> s = config.load("paper")
    >>> s.plant.inertia, s.plant.friction.name, s.controller.pi.kp, s.period
    (0.0143, 'stribeck', 4.0, 0.001)
    """
    path = resolve(name_or_path)
    text = _read_text_file(path, "config", str(path), REFERENCE_FILE_MAX)
    return loads(text, base_dir=path.parent, source=path, memory_budget=memory_budget)
