"""Scenario files: a TOML description of one closed-loop run, checked strictly.

A scenario names the plant (with its friction model), the sensor, the controller,
the reference, the load, the sample rate and what to write. Every key is checked
before anything runs or is written: an unknown key at any level, a wrong type
(``true`` is not a number), a missing required value, a value out of range, or
``nan``/``inf`` anywhere except the fields documented as "``inf`` = no limit"
raises :class:`ConfigError`, whose message is one line naming the dotted key and
the offending value::

    plant.inertia: must be > 0, got -1.0

The shape (strict types, finiteness, unknown keys, nesting, defaults) is a
pydantic v2 schema built from the package's dataclasses, whose first
``ValidationError`` becomes that line. The limits of everything the C core runs
(the ranges below, ``breakaway >= coulomb``, the sizes of the networks) are the
C core's alone: its validators name the field they refuse and the message names
the TOML key. Python's own bounds are those of what it computes: the memory
budget, durations and rates, reference files and the reference parameters.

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
    # rest_samples, rest_sign_level, low_speed_velocity, viscous_rate, viscous_limit, hold_deadband,
    # reference_direction
    # (fricomp.NeuroFuzzyController, docs/learning.md)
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
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    create_model,
    model_validator,
)

from fricomp import friction as fr
from fricomp import marshal
from fricomp import reference as ref
from fricomp._c import CoreError, lib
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
from fricomp.protocol import EXCITATIONS
from fricomp.result import Result
from fricomp.runtime import Simulation
from fricomp.signals import COLUMNS, NEUROFUZZY_ONLY, SIGNALS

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
# fricomp.signals.SIGNALS plus t, reference and load as float64, the fault bits and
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
        key = key if len(key) <= 120 else key[:117] + "..."  # a key can be as long as the file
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
    names: dict[type, str] = {str: "a string", dict: "a table", list: "an array"}
    return names.get(type(value), type(value).__name__)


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
    columns: tuple | None = None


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
    reference_file : pathlib.Path or None
        The CSV file ``reference.file`` named (resolved), None for any other reference.
    """

    plant: Plant
    sensor: Sensor
    controller: Controller
    period: float
    reference: np.ndarray = field(repr=False, compare=False)
    load: np.ndarray | None = field(repr=False, compare=False)
    reference_kind: str = "step"
    output: Output = field(default_factory=Output)
    description: str = ""
    source: Path | None = None
    pretrain: Pretrain | None = None
    reference_file: Path | None = None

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

        assert isinstance(self.controller, NeuroFuzzyController)  # pretraining is only read for one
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


@dataclass(frozen=True)
class Pretrain:
    """NNI pre-training before a neuro-fuzzy run (fricomp.protocol.pretrained_simulation)."""

    duration: float = 10.0
    dither: float = 1.0
    excitation: str = "levels"
    amplitude: float = 1.5


# --------------------------------------------------------------------------- the schema
# pydantic checks the shape: strict types (no "1.0" for a number, no true for a
# number, no 2.5 for an integer), unknown keys, nesting and defaults, which are read
# from the dataclasses of fricomp.plant, fricomp.controllers and fricomp.friction. What spans several keys,
# or needs a file, the memory budget or the C core, the builders below check.


class _Bad(ValueError):
    """Raised inside a validator; ``sub`` extends the key path pydantic reports."""

    def __init__(self, sub: str, problem: str, value: Any = _MISSING):
        super().__init__(problem)
        self.sub, self.problem, self.value = sub, problem, value


_ONLY_FOR: dict[type, dict[str, str]] = {}  # keys a table refuses with a reason of its own


class _Table(BaseModel):
    """A TOML table: strict types, and an unknown key is named with the keys the table takes."""

    model_config = ConfigDict(strict=True, extra="forbid", frozen=True, defer_build=True)  # built on first use

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, data: Any) -> Any:
        if isinstance(data, dict):
            only = _ONLY_FOR.get(cls, {})
            for key, value in data.items():
                if key in only:
                    raise _Bad(key, only[key], value)
                if key not in cls.model_fields:
                    known = ", ".join(sorted(cls.model_fields))
                    raise _Bad(key, f"unknown key (expected one of: {known})" if known else "unknown key", value)
        return data


def _finite_or(inf: bool, neg_inf: bool):
    def check(value: Any) -> Any:
        if isinstance(value, float) and not math.isfinite(value):
            if math.isnan(value):
                raise _Bad("", "must be finite", value)
            if not (inf if value > 0 else neg_inf):
                raise _Bad("", f"must be finite (or {'inf' if inf else '-inf'}, meaning no limit)", value)
        return value

    return check


def _num(
    *,
    gt: float | None = None,
    ge: float | None = None,
    le: float | None = None,
    inf: bool = False,
    neg_inf: bool = False,
) -> Any:
    """A float (an integer is taken); finite unless ``inf``/``neg_inf`` is allowed ("no limit")."""
    meta: list[Any] = [Field(gt=gt, ge=ge, le=le, allow_inf_nan=inf or neg_inf)]
    if inf or neg_inf:
        meta.append(BeforeValidator(_finite_or(inf, neg_inf)))
    return Annotated[(float, *meta)]


def _choice_check(what: str, names: Any) -> Any:
    names = tuple(names)

    def check(value: str) -> str:
        if value not in names:
            raise _Bad("", f"unknown {what} (expected one of: {', '.join(names)})", value)
        return value

    return check


def _choice(what: str, names: Any) -> Any:
    return Annotated[str, AfterValidator(_choice_check(what, names))]


REAL = Annotated[float, Field(allow_inf_nan=False)]
POS = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
NONNEG = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
REAL_INF = Annotated[float, Field(), BeforeValidator(_finite_or(True, False))]  # inf = no limit
COLUMN = Annotated[str, AfterValidator(_choice_check("column", COLUMNS))]


def _table(name: str, defaults: Any = None, *, tag: tuple[str, str] | None = None, **fields: Any) -> Any:
    """A table model of ``fields`` (key=type, or key=(type, default)).

    A plain type takes its default from the dataclass ``defaults``; where that default
    is None or a factory the key is optional and the dataclass fills it in. ``tag`` is
    the (key, value) that selects this table in a union (``kind = "pi"``).
    """
    known = {f.name: f.default for f in dataclasses.fields(defaults)} if defaults is not None else {}
    spec: dict[str, Any] = {tag[0]: (Literal[tag[1]], ...)} if tag else {}
    for key, tp in fields.items():
        default = known.get(key)
        if tp is None:  # a field the scenario sets elsewhere
            continue
        if isinstance(tp, tuple):
            spec[key] = tp
        elif default is None or default is dataclasses.MISSING:
            spec[key] = (tp | None, None)
        else:
            spec[key] = (tp, default)
    return create_model(name, __base__=_Table, **spec)


def _union(key: str, models: dict[str, Any]) -> Any:
    _UNIONS[key] = tuple(models)
    return Annotated[Union[tuple(models.values())], Field(discriminator=_TAGS[key])] | None  # noqa: UP007


_TAGS = {"plant.friction": "model", "controller": "kind", "reference": "kind"}
_UNIONS: dict[str, tuple[str, ...]] = {}  # where a table is chosen by its tag: pydantic's error paths name the tag


def _types(cls: type, **special: Any) -> dict[str, Any]:
    """Every field of ``cls`` typed from its default (bool, int, finite float, array of floats);
    ``special`` gives the others. The ranges are the C core's: it names the field it refuses."""
    types: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        default: Any = f.default
        if f.name in special:
            types[f.name] = special[f.name]
        elif isinstance(default, bool):
            types[f.name] = bool
        elif isinstance(default, int):
            types[f.name] = int
        elif isinstance(default, tuple):
            types[f.name] = Annotated[list[REAL], _INPUTS] if cls is NFN else list[REAL]
        else:
            types[f.name] = _num(inf=math.isinf(default) and default > 0, neg_inf=math.isinf(default) and default < 0)
    return types


_INPUTS = Field(min_length=lib.FC_NFN_INPUTS, max_length=lib.FC_NFN_INPUTS)
_SIDE = _table("friction_side", fr.Stribeck, **_types(fr.Stribeck))  # of fr.Asymmetric
_FRICTION = _union(
    "plant.friction",
    {
        n: _table(f"friction_{n}", c, tag=("model", n), **_types(c, positive=_SIDE, negative=_SIDE))
        for n, c in fr.MODELS.items()
    },
)
_ARMATURE = _table(
    "armature", Armature, **_types(Armature, mode=_choice("armature mode", Armature.MODES), voltage_limit=REAL_INF)
)
_PLANT = _table(
    "plant",
    Plant,
    **_types(Plant, torque_limit=REAL_INF, friction=(_FRICTION, None), armature=_ARMATURE, substeps=None),
)
_SENSOR = _table("sensor", Sensor, **_types(Sensor, kind=_choice("sensor kind", Sensor.KINDS)))
_PI = _table("pi", PI, **_types(PI, output_limit=REAL_INF))
_NNI = _table("nni", NNI, **_types(NNI))
_NFN = _table(
    "nfn",
    NFN,
    **_types(
        NFN,
        terms=Annotated[list[int], _INPUTS],
        centres=Annotated[list[list[REAL]], _INPUTS],
        widths=Annotated[list[list[REAL]], _INPUTS],
        weights=list[REAL],
    ),
)
_PRETRAIN = _table(
    "pretrain",
    Pretrain,
    duration=POS,
    dither=NONNEG,
    excitation=_choice("excitation kind", EXCITATIONS),
    amplitude=POS,
    jacobian_floor_fraction=(NONNEG, 0.8),
)
_COMMON = dict(pi=_PI, dither=REAL, dither_seed=int)
_NEUROFUZZY = _table(
    "neurofuzzy",
    NeuroFuzzyController,
    tag=("kind", "neurofuzzy"),
    **_types(
        NeuroFuzzyController,
        **_COMMON,
        law=_choice("learning law", LEARNING_LAWS),
        nfn=_NFN,
        nni=_NNI,
        commission=_table("commission", Commission, **_types(Commission)),
        plausibility=_table("plausibility", Plausibility, **_types(Plausibility)),
        jacobian_floor_fraction=None,  # [controller.pretrain]'s
    ),
    pretrain=(_PRETRAIN | None, None),
)
_CONTROLLERS: dict[str, Any] = {}
for _kind, _cls in CONTROLLERS.items():
    if _cls is NeuroFuzzyController:
        _CONTROLLERS[_kind] = _NEUROFUZZY
        continue
    _CONTROLLERS[_kind] = _table(f"controller_{_kind}", _cls, tag=("kind", _kind), **_COMMON)
    _ONLY_FOR[_CONTROLLERS[_kind]] = {
        k: f'only for controller.kind = "neurofuzzy", not "{_kind}"'
        for k in _NEUROFUZZY.model_fields
        if k not in _COMMON and k != "kind"
    }


def _reference_parameters(kind: str) -> dict[str, Any]:
    """The parameters of ``fricomp.reference.<kind>`` with their types, from its signature."""
    fields: dict[str, Any] = {}
    for name, p in inspect.signature(getattr(ref, kind)).parameters.items():
        if name in ("duration", "period"):
            continue
        tp = _num(ge=0.0 if name in _NON_NEGATIVE else None, gt=0.0 if name in _POSITIVE else None)
        fields[name] = (tp | None, None) if p.default is None else (tp, float(p.default))
    return fields


# reference parameters that are times or rates (a sign error there is a typo, not a design)
_NON_NEGATIVE = {"start", "step_time"}
_POSITIVE = {"frequency"}


def _column(value: Any) -> Any:
    if value is not None and (
        isinstance(value, bool) or not isinstance(value, (str, int)) or (isinstance(value, int) and value < 0)
    ):  # a negative index would count from the right: not a 0-based index
        raise _Bad("", "must be a header name or a 0-based index", value)
    return value


_REFERENCES = {k: _table(f"reference_{k}", tag=("kind", k), **_reference_parameters(k)) for k in REFERENCE_KINDS[:-1]}
_REFERENCES["array"] = _table(
    "reference_array",
    tag=("kind", "array"),
    values=(list[REAL] | None, None),
    file=(str | None, None),
    column=(Annotated[Any, BeforeValidator(_column)], None),
)
_SIMULATION = _table(
    "simulation",
    period=(POS, DEFAULT_PERIOD),
    rate_hz=(POS | None, None),
    duration=(POS | None, None),
    substeps=(int, Plant.substeps),  # the plant's, checked by the C core
)
_LOAD = _table("load", torque=(REAL, 0.0), start=(NONNEG, 0.0), stop=(_num(inf=True), math.inf))
_OUTPUT = _table(
    "output",
    Output,
    csv=bool,
    plot=bool,
    metrics=_choice("metric set", METRIC_KINDS),
    columns=list[COLUMN],
)
_SCENARIO = _table(
    "scenario",
    description=(str, ""),
    simulation=(_SIMULATION | None, None),  # in the order from_dict builds the sections
    plant=(_PLANT | None, None),
    sensor=(_SENSOR | None, None),
    controller=(_union("controller", _CONTROLLERS), None),
    reference=(_union("reference", _REFERENCES), None),
    load=(_LOAD | None, None),
    output=(_OUTPUT | None, None),
)


def _type_problem(kind: str, value: Any) -> str:
    return f"must be {kind}, not {_type_name(value)}"


def _number(x: Any) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 2**53 else f"{x:g}"


def _join(key: str, sub: str) -> str:
    return key + sub if not key or not sub or sub.startswith("[") else f"{key}.{sub}"


def _config_error(exc: ValidationError) -> ConfigError:
    """pydantic's first error as the one-line ``key: problem, got value``."""
    err = exc.errors(include_url=False)[0]
    key, tagged = "", set()
    for item in err["loc"]:
        if key in _UNIONS and key not in tagged:  # the tag pydantic puts in a union member's path
            tagged.add(key)
            continue
        key = _join(key, f"[{item}]" if isinstance(item, int) else str(item))
    kind, value, ctx = err["type"], err["input"], err.get("ctx", {})
    if isinstance(ctx.get("error"), _Bad):
        bad = ctx["error"]
        return ConfigError(_join(key, bad.sub), bad.problem, bad.value)
    if kind in ("union_tag_not_found", "union_tag_invalid"):
        tag = _TAGS[key]
        if kind == "union_tag_not_found":
            return ConfigError(f"{key}.{tag}", "missing required value")
        what = {"plant.friction": "friction model"}.get(key, key + " kind")
        value = value[tag]
        if not isinstance(value, str):
            return ConfigError(f"{key}.{tag}", _type_problem("a string", value), value)
        return ConfigError(f"{key}.{tag}", f"unknown {what} (expected one of: {', '.join(_UNIONS[key])})", value)
    problems = {
        "missing": "missing required value",
        "float_type": _type_problem("a number", value),
        "int_type": _type_problem("an integer", value),
        "bool_type": _type_problem("true or false", value),
        "string_type": _type_problem("a string", value),
        "list_type": _type_problem("an array", value),
        "model_type": "must be a table",
        "model_attributes_type": "must be a table",
        "finite_number": "must be finite",
        "greater_than": f"must be > {_number(ctx.get('gt', 0))}",
        "greater_than_equal": f"must be >= {_number(ctx.get('ge', 0))}",
        "less_than_equal": f"must be <= {_number(ctx.get('le', 0))}",
        "too_short": f"must have {ctx.get('min_length')} elements, has {ctx.get('actual_length')}",
        "too_long": f"must have {ctx.get('max_length')} elements, has {ctx.get('actual_length')}",
    }
    if kind == "missing":
        return ConfigError(key, problems[kind])
    return ConfigError(key, problems.get(kind, err["msg"]), value)


# --------------------------------------------------------------------------- the builders
# from the validated tables to the package's objects, with the checks that span keys


def _values(table: Any, *skip: str) -> dict[str, Any]:
    """A table's values as the dataclass takes them: arrays as tuples, unset optionals left out."""

    def tup(v: Any) -> Any:
        return tuple(tup(x) for x in v) if isinstance(v, list) else v

    return {k: tup(v) for k, v in table if v is not None and k not in skip}


def _friction(t: Any) -> fr.Friction:
    if t is None:
        return fr.NoFriction()
    cls = fr.MODELS[t.model]
    if cls is fr.Asymmetric:
        sides = {k: fr.Stribeck(**_values(v)) for k in ("positive", "negative") if (v := getattr(t, k)) is not None}
        return fr.Asymmetric(**sides)
    return cls(**_values(t, "model"))


def _plant(t: Any, substeps: int) -> Plant:
    if t is None:
        return Plant(substeps=substeps)
    arm = None if t.armature is None else Armature(**_values(t.armature))
    return Plant(**_values(t, "friction", "armature"), substeps=substeps, friction=_friction(t.friction), armature=arm)


def _controller(t: Any) -> tuple[Controller, Pretrain | None]:
    if t is None:
        return PIController(), None
    pi = PI() if t.pi is None else PI(**_values(t.pi))
    if t.kind != "neurofuzzy":
        return CONTROLLERS[t.kind](**_values(t, "kind", "pi"), pi=pi), None
    commission = Commission() if t.commission is None else Commission(**_values(t.commission))
    plausibility = Plausibility() if t.plausibility is None else Plausibility(**_values(t.plausibility))
    pretrain, fraction = None, None
    if t.pretrain is not None:
        if commission.enable:
            raise ConfigError(
                "controller.pretrain",
                "not with controller.commission.enable = true (the controller identifies the plant itself)",
                dict(t.pretrain),
            )
        pretrain = Pretrain(**_values(t.pretrain, "jacobian_floor_fraction"))
        fraction = t.pretrain.jacobian_floor_fraction or None
    c = NeuroFuzzyController(
        **_values(t, "kind", "pi", "nfn", "nni", "pretrain", "commission", "plausibility"),
        pi=pi,
        nfn=NFN() if t.nfn is None else NFN(**_values(t.nfn)),
        nni=NNI() if t.nni is None else NNI(**_values(t.nni)),
        commission=commission,
        plausibility=plausibility,
        jacobian_floor_fraction=fraction,
    )
    return c, pretrain


def _reference_path(t: Any, base_dir: Path | None) -> Path | None:
    """The file ``reference.file`` names, relative to the scenario's directory; None for any other reference."""
    if t.kind != "array" or not t.file:
        return None
    path = Path(t.file).expanduser()
    return base_dir / path if not path.is_absolute() and base_dir is not None else path


def _reference(t: Any, period: float, duration: float | None, base_dir: Path | None, max_samples: int) -> np.ndarray:
    if t.kind != "array":
        if duration is None:
            raise ConfigError("simulation.duration", "missing required value")
        parameters = _values(t, "kind")
        with np.errstate(all="ignore"):  # huge finite parameters can overflow: refused below, not warned about
            values = getattr(ref, t.kind)(duration=duration, period=period, **parameters)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            given = ", ".join(f"{k} = {v:g}" for k, v in parameters.items() if isinstance(v, (int, float)))
            raise ConfigError(
                "reference", f"{t.kind} with {given} gives a non-finite w_d from t = {bad[0] * period:g} s"
            )
        return values
    if (t.values is None) == (t.file is None):
        raise ConfigError("reference.values", 'give exactly one of "values" or "file" for kind = "array"')
    if t.values is not None:
        if t.column is not None:
            raise ConfigError("reference.column", 'only with "file"', t.column)
        values = np.array(t.values, dtype=float)
        if values.size == 0:
            raise ConfigError("reference.values", "must not be empty", [])
        if values.size > max_samples:
            _check_budget("reference.values", values.size, f"{values.size} values", max_samples * BYTES_PER_SAMPLE)
    else:
        if not t.file:  # Path("") is the scenario's own directory
            raise ConfigError("reference.file", "must name a file", t.file)
        path = _reference_path(t, base_dir)
        assert path is not None
        values = _read_reference_csv(path, t.column, "reference.file", "reference.column", t.file, max_samples)
    if duration is not None and abs(duration / period - values.size) > 0.5:
        raise ConfigError(
            "simulation.duration",
            f"does not match the {values.size} reference values at period {period:g} s ({values.size * period:g} s)",
            duration,
        )
    return values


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
                    if not any(ch.isalpha() for c in row for ch in c):
                        # no name in it: a first value that is not a number ("1..0", "−1"), which a header
                        # row would have dropped silently
                        raise ConfigError(
                            file_key, f"line {line} of {shown}: not a number in column 0 (nor a header)", row[0]
                        ) from None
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
        if header.count(column) > 1:  # the first of them was read, silently
            raise ConfigError(column_key, f"names {header.count(column)} columns of {shown}", column)
        return header.index(column)
    if column >= width:  # was "not a number in column 5, got ''" on the first line
        raise ConfigError(column_key, f"beyond the {width} column{'s' if width > 1 else ''} of {shown}", column)
    return column


# --------------------------------------------------------------------------- the C core


# Python fields whose TOML key is elsewhere in the scenario
_TOML_KEYS = {
    "plant.substeps": "simulation.substeps",
    "controller.period": "simulation.period",
    "period": "simulation.period",  # a Simulation names its period argument so (marshal: Simulation.C_TABLE)
    "controller.jacobian_floor_fraction": "controller.pretrain.jacobian_floor_fraction",
}


def _core_check(plant: Plant, sensor: Sensor, controller: Controller, period: float, rate_hz: float | None) -> None:
    """The C core validates the whole loop (it owns every limit); its verdict names the TOML key."""
    try:
        Simulation(plant, controller, sensor, period=period)
    except marshal.FieldError as exc:
        # the field, the element of an array and a sibling bound's value come from marshal.raise_for
        key, value = _TOML_KEYS.get(exc.field, exc.field), exc.value
        if key == "simulation.period" and rate_hz is not None:  # the scenario gave the rate
            key, value = "simulation.rate_hz", rate_hz
        raise ConfigError(key, exc.problem, value) from None
    except CoreError as exc:
        raise ConfigError("simulation", f"rejected by the C core ({exc.status})") from None


def core_error_message(err: CoreError) -> str:
    """One line for a :class:`fricomp.CoreError` met outside scenario loading."""
    return " ".join(str(err).split())


# --------------------------------------------------------------------------- entry points


def from_dict(
    data: dict, base_dir: Path | None = None, source: Path | None = None, *, memory_budget: int | None = None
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
    if not isinstance(data, dict):  # the message named no key (": must be a table")
        raise ConfigError("config", "must be a table (a dict of the scenario's tables)", data)
    _check_keys(data)
    try:
        top = _SCENARIO.model_validate(data)
    except ValidationError as exc:
        raise _config_error(exc) from None
    period, duration, substeps = DEFAULT_PERIOD, None, Plant.substeps
    if top.simulation is not None:
        sim = top.simulation
        if sim.rate_hz is not None and "period" in sim.model_fields_set:
            raise ConfigError("simulation.rate_hz", "give period or rate_hz, not both", sim.rate_hz)
        period = sim.period if sim.rate_hz is None else 1.0 / sim.rate_hz
        duration, substeps = sim.duration, sim.substeps
        if duration is not None and duration < period:
            raise ConfigError("simulation.duration", f"must be at least one period ({period:g} s)", duration)
    plant = _plant(top.plant, substeps)
    sensor = Sensor() if top.sensor is None else Sensor(**_values(top.sensor))
    controller, pretrain = _controller(top.controller)
    budget = DEFAULT_MEMORY_BUDGET if memory_budget is None else _memory_budget(memory_budget)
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
    if top.reference is None:
        raise ConfigError("reference", "missing required table")
    max_samples = int(budget // BYTES_PER_SAMPLE - pre_samples)
    reference = _reference(top.reference, period, duration, base_dir, max_samples)
    kind = top.reference.kind
    load = None
    if top.load is not None:
        if not top.load.stop > top.load.start:
            raise ConfigError("load.stop", f"must be > start ({top.load.start:g})", top.load.stop)
        time = np.arange(reference.size) * period
        window = (time >= top.load.start - 1e-12) & (time < top.load.stop - 1e-12)
        load = np.where(window, top.load.torque, 0.0)
    output = Output() if top.output is None else Output(**_values(top.output))
    if output.columns == ():
        raise ConfigError("output.columns", "must name at least one column (omit it for every column)", [])
    columns = output.columns or ()
    for i, c in enumerate(columns):
        if c in columns[:i]:  # the CSV would hold two columns of one name
            raise ConfigError(f"output.columns[{i}]", "listed more than once", c)
        if c in NEUROFUZZY_ONLY and controller.name != "neurofuzzy":
            raise ConfigError(
                f"output.columns[{i}]", f'only for controller.kind = "neurofuzzy", not "{controller.name}"', c
            )
    _core_check(plant, sensor, controller, period, None if top.simulation is None else top.simulation.rate_hz)
    scenario = Scenario(
        plant=plant,
        sensor=sensor,
        controller=controller,
        period=period,
        reference=reference,
        load=load,
        reference_kind=kind,
        output=output,
        description=top.description,
        source=source,
        pretrain=pretrain,
        reference_file=_reference_path(top.reference, base_dir),
    )
    if scenario.metrics_kind == "step" and reference[-1] == 0.0:
        raise ConfigError(
            "output.metrics" if output.metrics == "step" else "reference",
            "step metrics need a non-zero final reference value",
            float(reference[-1]),
        )
    return scenario


def loads(
    text: str, base_dir: Path | None = None, source: Path | None = None, *, memory_budget: int | None = None
) -> Scenario:
    """Parse TOML text into a :class:`Scenario` (see the module docstring for the schema)."""
    if not isinstance(text, str):  # bytes and None failed inside tomllib
        raise ConfigError("config", f"must be TOML text (a str), not {type(text).__name__}")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        # "config" (as for a file that cannot be read): the message names the file once
        raise ConfigError("config", f"{source}: invalid TOML: {exc}" if source else f"invalid TOML: {exc}") from None
    return from_dict(data, base_dir=base_dir, source=source, memory_budget=memory_budget)


def _memory_budget(value) -> int:
    # -1 gave "above the memory budget of -9.31e-10 GiB", "1" a TypeError, nan a ValueError
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
    if not ok or not (math.isfinite(value) and value > 0):
        raise ConfigError("memory_budget", "must be a positive number of bytes", value)
    return int(min(value, 2**62))


def _check_keys(data, where: str = "") -> None:
    """Every key of a document is a string (an int key of a hand-built dict was a TypeError in the message)."""
    if isinstance(data, dict):
        for key, value in data.items():
            if not isinstance(key, str):
                raise ConfigError(where or "config", f"keys must be strings, got the key {key!r}")
            _check_keys(value, f"{where}.{key}" if where else key)
    elif isinstance(data, list):
        for i, value in enumerate(data):
            _check_keys(value, f"{where}[{i}]")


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
    if not isinstance(name_or_path, (str, os.PathLike)):  # None, bytes, a number: TypeErrors in Path()
        raise ConfigError("config", "must be a file name or the name of a shipped config", name_or_path)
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


def load(name_or_path, *, memory_budget: int | None = None) -> Scenario:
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
