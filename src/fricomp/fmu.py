"""FMI 2.0 co-simulation FMUs of the controller and of the plant, built from the C core.

An FMU is a zip with ``modelDescription.xml``, the binary for this platform and
its C sources. Both are generated here from one variable table per model
(:data:`CONTROLLER_VARIABLES`, :data:`PLANT_VARIABLES`): the table gives the XML
(names, units, descriptions, causality/variability, start values) and the C
header that maps each value reference to a member of the FMI layer's data
(``csrc/fmi/fc_fmu.c``). The binary is compiled by the system C compiler from
``csrc/fricomp/*.c`` plus that thin FMI layer: no Python at run time. The FMI
headers are the Modelica Association's FMI 2.0 headers (2-clause BSD), as FMPy
ships them, vendored in ``csrc/fmi/fmi2``.

The configuration the FMU is built with (a preset, ``set`` overrides, trained
neuro-fuzzy parameters) is baked in as the bytes of the core's config struct:
the parameters in the table are the start values an importer may change, every
other field keeps its built value. See docs/fmi.md.

Examples
--------
>>> import fricomp.fmu as fmu, tempfile, pathlib
>>> path = pathlib.Path(tempfile.mkdtemp()) / "plant.fmu"
>>> fmu.build_plant(path).name
'plant.fmu'
"""

from __future__ import annotations

import math
import os
import shlex
import subprocess
import sys
import sysconfig
import tempfile
import uuid
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np

import fricomp.baselines  # noqa: F401  (its controllers' tables name the baseline members)
from fricomp import marshal
from fricomp._c import CoreError, ffi, lib
from fricomp._c import validate as c_validate
from fricomp.codes import CommissionReason, Fault, Phase
from fricomp.controllers import Controller
from fricomp.plant import Plant, Sensor
from fricomp.signals import SIGNALS

__all__ = [
    "Variable",
    "CONTROLLER_VARIABLES",
    "PLANT_VARIABLES",
    "FmuError",
    "build_controller",
    "build_plant",
    "CONTROLLER_PRESETS",
    "controller_preset",
    "PLANT_FRICTIONS",
    "csrc_directory",
]

REPO = Path(__file__).resolve().parents[2]


class FmuError(ValueError):
    """A user error while building an FMU (bad option, missing compiler...), in one line."""


@dataclass(frozen=True)
class Variable:
    """One FMI variable: ``path`` is the member of ``fc_fmu_data_t`` (csrc/fmi/fc_fmu.c) that holds it."""

    name: str
    path: str
    type: str  # "real", "int", "uint", "enum", "bool"
    causality: str  # "parameter", "input", "output"
    unit: str = ""
    description: str = ""
    min: float | None = None
    max: float | None = None
    start: object = field(default=None, compare=False)  # inputs only; parameters read theirs from the config


# short names so that the variable tables below read as columns
P, I, O = "parameter", "input", "output"  # noqa: E741
R = "real"

# Units in FMI's notation, with their SI base-unit exponents.
UNITS = {
    "rad/s": {"s": -1, "rad": 1},
    "rad": {"rad": 1},
    "s": {"s": 1},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "kg.m2": {"kg": 1, "m": 2},
    "rad/(N.m.s)": {"kg": -1, "m": -2, "s": 1, "rad": 1},
    "N.m/(rad/s)": {"kg": 1, "m": 2, "s": -1, "rad": -1},
}

# The FMU names a configuration member by its C path in the FMI layer's data (``cfg.pi.kp``) under the first
# prefix that matches (``pi.kp``); the FMI type is the C member's (a real, an enum, a uint32_t seed, an int32_t
# that the marshalling table fills from a bool, else an integer) and an enum's range the C enum's. So each
# variable below is written once, by its C path, with what only the FMU says: unit, description, bounds.
_CONTROLLER_NAMES = (
    ("cfg.kind", "controller.kind"),
    ("cfg.neurofuzzy.commission.", "commission."),
    ("cfg.neurofuzzy.plausibility.", "plausibility."),
    ("cfg.neurofuzzy.", "neurofuzzy."),
    ("cfg.baseline.", ""),
    ("cfg.", ""),
)
_PLANT_NAMES = (
    ("cfg.friction.positive.", "friction."),
    ("cfg.friction.", "friction."),
    ("cfg.", "plant."),
    ("sensor_cfg.", "sensor."),
    ("integration_period", "plant.integration_period"),
)


def _fmi_type(cls: type, member: str) -> str:
    """The FMI type of the C member ``member`` that ``cls``'s table (or a subclass's) fills."""
    t = marshal.c_member_type(cls.C_TABLE.ctype, member)  # type: ignore[attr-defined]
    if t.kind == "enum":
        return "enum"
    if t.cname in ("double", "float"):
        return R
    if t.cname == "uint32_t":
        return "uint"
    row = marshal.row_for(cls, member)
    if row is None:
        raise ImportError(f"fmu: no configuration field fills {cls.C_TABLE.ctype}.{member}")  # type: ignore[attr-defined]
    return "bool" if row.kind == marshal.BOOL else "int"


def _codes(names: Mapping[str, int]) -> str:
    """``"0 PI, 1 NEUROFUZZY, ..."``: the codes of a C enum or flag set (``{name: value}``) in value order. The C
    core names every code; the descriptions only list them, so a code the core adds is listed too."""
    return ", ".join(f"{v} {k}" for k, v in sorted(names.items(), key=lambda kv: kv[1]))


def _enum_codes(elements: dict) -> dict:
    """A C enum's ``{value: "FC_CONTROLLER_PI"}`` as ``{"PI": value}``: the prefix all its names share cut off."""
    prefix = os.path.commonprefix(list(elements.values()))
    prefix = prefix[: prefix.rfind("_") + 1]
    return {name[len(prefix) :]: value for value, name in elements.items()}


@dataclass(frozen=True)
class _Model:
    """How one FMU names its variables: ``prefixes`` (C path prefix -> name prefix, the first that matches) and
    the configuration class whose table fills each config struct of the FMI layer's data (``cfg``, ...)."""

    prefixes: tuple[tuple[str, str], ...]
    classes: dict

    def name(self, path: str) -> str:
        return next((new + path[len(old) :] for old, new in self.prefixes if path.startswith(old)), path)

    def param(self, path: str, unit: str = "", description: str = "", low=None, high=None) -> Variable:
        """A parameter: the member ``path`` of one of the core's config structs."""
        head, _, member = path.partition(".")
        cls = self.classes[head]
        kind = _fmi_type(cls, member)
        if kind == "enum":  # its range and the meaning of each value are the C enum's
            values = marshal.c_member_type(cls.C_TABLE.ctype, member).elements
            if low is None and high is None:
                low, high = min(values), max(values)
            description = f"{description}: {_codes(_enum_codes(values))}"
        return Variable(self.name(path), path, kind, P, unit, description, low, high)

    def layer(self, path: str, type: str, causality: str, unit: str = "", description: str = "", **kw) -> Variable:
        """A member of the FMI layer's data itself (an input, an output, a layer setting), not of a core config."""
        if causality == O and path in SIGNALS and type != R:  # pragma: no cover
            raise ImportError(f"fmu: {path} is a signal of the core, a real")
        return Variable(self.name(path), path, type, causality, unit, description, **kw)


_CONTROLLER = _Model(_CONTROLLER_NAMES, {"cfg": Controller})
_cv, _cl = _CONTROLLER.param, _CONTROLLER.layer

CONTROLLER_VARIABLES = (
    _cv("cfg.period", "s", "control period Ts: the FMU's fixed communication step size", 0),
    _cv("cfg.kind", "", "controller kind (ORACLE, which needs the true plant, is refused)"),
    _cv("cfg.pi.kp", "N.m/(rad/s)", "proportional gain Kp of T1 = Kp e + Ki integral(e)", 0),
    _cv("cfg.pi.ki", "N.m/rad", "integral gain Ki", 0),
    _cv("cfg.pi.output_limit", "N.m", "limit of the whole command |T|", 0),
    _cv("cfg.pi.anti_windup", "", "conditional integration while saturated"),
    _cv("cfg.dither", "N.m", "seeded uniform torque dither amplitude (identification)", 0),
    _cv("cfg.dither_seed", "", "dither seed", 0),
    _cv("cfg.neurofuzzy.learn_nfn", "", "the NFN learns online"),
    _cv("cfg.neurofuzzy.learn_nni", "", "the NNI learns online"),
    _cv("cfg.neurofuzzy.jacobian_min", "rad/(N.m.s)", "lower clamp of the NNI Jacobian in the NFN update (-inf: none)"),
    _cv("cfg.neurofuzzy.jacobian_max", "rad/(N.m.s)", "upper clamp of the NNI Jacobian in the NFN update (inf: none)"),
    _cv("cfg.neurofuzzy.sign_deadband", "rad/s", "sgn(w) = 0 while |w| <= this", 0),
    _cv("cfg.neurofuzzy.sign_at_rest_from_error", "", "at rest the NFN's direction input is sgn(e)"),
    _cv("cfg.neurofuzzy.error_from_plant", "", "NFN error w_d - w instead of the paper's w_d - w_hat"),
    _cv("cfg.neurofuzzy.nfn.rate_weight", "", "NFN learning rate eta_c", 0),
    _cv("cfg.neurofuzzy.nfn.rate_centre", "", "NFN learning rate eta_m", 0),
    _cv("cfg.neurofuzzy.nfn.rate_width", "", "NFN learning rate eta_sigma", 0),
    _cv("cfg.neurofuzzy.nfn.output_scale", "N.m", "T2 = output_scale sum(w phi)", 0),
    _cv("cfg.neurofuzzy.nfn.width_floor", "", "floor of the membership widths", 0),
    _cv("cfg.neurofuzzy.nfn.weight_limit", "", "projection |w_k| <= limit", 0),
    _cv("cfg.neurofuzzy.nfn.centre_limit", "", "projection |m_ij| <= limit", 0),
    _cv("cfg.neurofuzzy.nni.rate", "", "NNI learning rate eta", 0),
    _cv("cfg.neurofuzzy.nni.init_range", "", "initial NNI weights in +-range", 0),
    _cv("cfg.neurofuzzy.nni.seed", "", "NNI weight-initialisation seed", 0),
    _cv(
        "cfg.neurofuzzy.commission.enable",
        "",
        "an untrained neuro-fuzzy controller commissions itself (excite, identify, check, learn, compensate)",
    ),
    _cv("cfg.neurofuzzy.commission.excite_time", "s", "excitation + identification", 0),
    _cv("cfg.neurofuzzy.commission.excite_amplitude", "rad/s", "levels of the excitation's own reference in +-this", 0),
    _cv("cfg.neurofuzzy.commission.excite_dither", "N.m", "torque dither during the excitation", 0),
    _cv("cfg.neurofuzzy.commission.learn_time", "s", "learning phase before compensating", 0),
    _cv(
        "cfg.neurofuzzy.commission.floor_fraction",
        "",
        "Jacobian floor = this x identified gain on entering the learning phase (0: keep)",
        0,
    ),
    _cv("cfg.neurofuzzy.plausibility.enable", "", "check every measurement; implausible samples are not learned from"),
    _cv("cfg.neurofuzzy.plausibility.max_velocity", "rad/s", "plausible |w| bound (inf: none)", 0),
    _cv("cfg.baseline.coulomb_ff.coulomb", "N.m", "Coulomb feed-forward level F_c", 0),
    _cv("cfg.baseline.coulomb_ff.deadband", "rad/s", "T2 = 0 while |v| <= this", 0),
    _cv("cfg.baseline.lugre.coulomb", "N.m", "LuGre observer F_c", 0),
    _cv("cfg.baseline.lugre.breakaway", "N.m", "LuGre observer F_s", 0),
    _cv("cfg.baseline.lugre.stribeck_velocity", "rad/s", "LuGre observer w_s", 0),
    _cv("cfg.baseline.lugre.stiffness", "N.m/rad", "LuGre observer sigma_0", 0),
    _cv("cfg.baseline.lugre.damping", "N.m.s/rad", "LuGre observer sigma_1", 0),
    _cv("cfg.baseline.lugre.viscous", "N.m.s/rad", "LuGre observer sigma_2", 0),
    _cv("cfg.baseline.lugre.gain", "", "LuGre observer error gain k", 0),
    _cv("cfg.baseline.friedland_park.gain", "", "Friedland-Park gain k", 0),
    _cv("cfg.baseline.friedland_park.exponent", "", "Friedland-Park exponent mu", 0),
    _cv("cfg.baseline.friedland_park.inertia", "kg.m2", "nominal J", 0),
    _cv("cfg.baseline.friedland_park.damping", "N.m.s/rad", "nominal B", 0),
    _cl(
        "use_trained_params",
        "bool",
        P,
        "",
        "load the neuro-fuzzy parameters baked in at build time (false when none were given)",
    ),
    _cl("reference", R, I, "rad/s", "velocity reference w_d", start=0.0),
    _cl("measured", R, I, "rad/s", "measured velocity w", start=0.0),
    _cl("feedforward", R, I, "N.m", "external torque added to T1 + T2 before saturation", start=0.0),
    _cl("learning", "bool", I, "", "online learning allowed (and-ed with the learn_* parameters)", start=True),
    _cl("torque", R, O, "N.m", "torque command T = sat(T1 + T2 + feedforward)"),
    _cl("t1", R, O, "N.m", "PI part T1"),
    _cl("t2", R, O, "N.m", "compensation torque T2"),
    _cl("nni_output", R, O, "rad/s", "NNI velocity estimate w_hat (neuro-fuzzy only)"),
    _cl("jacobian", R, O, "rad/(N.m.s)", "NNI Jacobian dw_hat/dT (neuro-fuzzy only)"),
    _cl("faults", "int", O, "", f"sticky fault bits (fricomp.Fault): {_codes(Fault.__members__)}"),
    _cl("phase", "int", O, "", f"self-commissioning phase (fricomp.Phase): {_codes(Phase.__members__)}"),
    _cl(
        "commission_reason",
        "int",
        O,
        "",
        f"why commissioning failed (fricomp.CommissionReason): {_codes(CommissionReason.__members__)}",
    ),
)

_PLANT = _Model(_PLANT_NAMES, {"cfg": Plant, "sensor_cfg": Sensor})
_PLANT_FAULTS = {k: v for k, v in marshal.c_constants("FC_PLANT_FAULT_").items() if v}
_pv, _pl = _PLANT.param, _PLANT.layer


PLANT_VARIABLES = (
    _pv("cfg.inertia", "kg.m2", "J", 0),
    _pv("cfg.damping", "N.m.s/rad", "viscous coefficient B", 0),
    _pv("cfg.torque_limit", "N.m", "actuator saturation T_max (inf: none)", 0),
    _pv("cfg.substeps", "", "RK4 sub-steps per integration period", 1, lib.FC_MAX_SUBSTEPS),
    _pv("cfg.initial_velocity", "rad/s", "w(0)"),
    _pl(
        "integration_period",
        R,
        P,
        "s",
        "longest plant step inside a communication step (a step of h runs ceil(h/this) equal pieces)",
        min=0,
    ),
    _pv("cfg.torque_lag", "s", "first-order torque (current-loop) lag tau, 0: none", 0),
    _pv("cfg.delay", "", "transport delay in integration periods (pieces)", 0, lib.FC_MAX_DELAY),
    _pv("cfg.friction.model", "", "friction model"),
    _pv("cfg.friction.positive.coulomb", "N.m", "F_c (w > 0 side for asymmetric)", 0),
    _pv("cfg.friction.positive.breakaway", "N.m", "F_s", 0),
    _pv("cfg.friction.positive.stribeck_velocity", "rad/s", "w_s", 0),
    _pv("cfg.friction.positive.stribeck_exponent", "", "delta", 0),
    _pv("cfg.friction.positive.viscous", "N.m.s/rad", "F_v, added to B", 0),
    _pv("cfg.friction.negative.coulomb", "N.m", "asymmetric: F_c for w < 0", 0),
    _pv("cfg.friction.negative.breakaway", "N.m", "asymmetric: F_s for w < 0", 0),
    _pv("cfg.friction.negative.stribeck_velocity", "rad/s", "asymmetric: w_s for w < 0", 0),
    _pv("cfg.friction.negative.stribeck_exponent", "", "asymmetric: delta for w < 0", 0),
    _pv("cfg.friction.negative.viscous", "N.m.s/rad", "asymmetric: F_v for w < 0", 0),
    _pv("cfg.friction.stiffness", "N.m/rad", "LuGre/Dahl sigma_0", 0),
    _pv("cfg.friction.damping", "N.m.s/rad", "LuGre sigma_1", 0),
    _pv("cfg.friction.dahl_exponent", "", "Dahl alpha", 1),
    _pv("cfg.friction.tanh_velocity", "rad/s", "tanh epsilon", 0),
    _pv("sensor_cfg.kind", "", "sensor (ENCODER: differentiated counts)"),
    _pv("sensor_cfg.counts_per_rev", "", "encoder counts per revolution", 1),
    _pv("sensor_cfg.noise_std", "rad/s", "std of Gaussian velocity noise", 0),
    _pv("sensor_cfg.seed", "", "noise seed", 0),
    _pl("torque", R, I, "N.m", "commanded torque T (saturated at the limit)", start=0.0),
    _pl("load", R, I, "N.m", "load torque T_d", start=0.0),
    _pl("velocity", R, O, "rad/s", "true velocity w"),
    _pl("position", R, O, "rad", "position theta"),
    _pl("measured", R, O, "rad/s", "sensor output (ideal or encoder, with noise)"),
    _pl("friction", R, O, "N.m", "friction torque T_f at the end of the step"),
    _pl("applied_torque", R, O, "N.m", "torque applied after saturation"),
    _pl("stuck", "int", O, "", "1 while stiction holds the shaft at rest"),
    _pl("plant_faults", "int", O, "", f"sticky plant fault bits: {_codes(_PLANT_FAULTS)}"),
)

_FMI_TYPE = {"real": "Real", "int": "Integer", "uint": "Integer", "enum": "Integer", "bool": "Boolean"}
_C_TYPE = {"real": "FMU_REAL", "int": "FMU_INT32", "uint": "FMU_UINT32", "enum": "FMU_ENUM", "bool": "FMU_BOOL"}
_C_CAUSALITY = {P: "FMU_PARAMETER", I: "FMU_INPUT", O: "FMU_OUTPUT"}


def csrc_directory() -> Path:
    """The C sources the FMU binary is compiled from (a source checkout's ``csrc/``)."""
    d = REPO / "csrc"
    if not (d / "fricomp" / "fricomp.h").is_file() or not (d / "fmi" / "fc_fmu.c").is_file():
        raise FmuError(f"fmu: the C sources are not found at {d}; build FMUs from a source checkout of fricomp")
    return d


# --------------------------------------------------------------------------- the configuration


class _Data:
    """The build-time values of the variables: the core's config structs (cffi) plus the FMI layer's scalars."""

    def __init__(self, structs: dict, scalars: dict):
        self.structs = structs
        self.scalars = scalars

    def _locate(self, path: str):
        head, _, rest = path.partition(".")
        if head in self.structs:
            obj = self.structs[head][0]
            parts = rest.split(".")
            for p in parts[:-1]:
                obj = getattr(obj, p)
            return obj, parts[-1]
        return None, path

    def get(self, var: Variable):
        obj, name = self._locate(var.path)
        value = getattr(obj, name) if obj is not None else self.scalars[name]
        if var.type == "bool":
            return bool(value)
        return float(value) if var.type == "real" else int(value)

    def set(self, var: Variable, value) -> None:
        obj, name = self._locate(var.path)
        if obj is None:
            self.scalars[name] = value
        else:
            setattr(obj, name, int(value) if var.type == "bool" else value)


def _parse_value(var: Variable, text: str):
    t = str(text).strip()
    if var.type == "bool":
        low = t.lower()
        if low in ("1", "true", "yes", "on"):
            return True
        if low in ("0", "false", "no", "off"):
            return False
        raise FmuError(f"set: {var.name} = {text!r} is not a Boolean (true/false)")
    if var.type == "real":
        try:
            v = float(t)
        except ValueError:
            raise FmuError(f"set: {var.name} = {text!r} is not a number") from None
        if math.isnan(v):
            raise FmuError(f"set: {var.name} = {text!r} is not a number")
        return v
    try:
        v = int(t)
    except ValueError:
        raise FmuError(f"set: {var.name} = {text!r} is not an integer") from None
    if var.type == "uint" and not 0 <= v < 2**32:
        raise FmuError(f"set: {var.name} = {text!r} must be in 0..4294967295")
    if var.type != "uint" and not -(2**31) <= v < 2**31:
        raise FmuError(f"set: {var.name} = {text!r} does not fit a 32-bit integer")
    return v


def _apply_sets(data: _Data, variables, sets) -> list:
    """Apply ``sets`` (mapping or "name=value" strings) to the parameters; returns [(var, value)]."""
    by_name = {v.name: v for v in variables if v.causality == P}
    _check_sets(sets)
    items = sets.items() if isinstance(sets, Mapping) else [_split_set(s) for s in (sets or ())]
    done = []
    seen = set()
    for name, text in items:
        var = by_name.get(name)
        if var is None:
            raise FmuError(f"set: unknown parameter {name!r} (known: {', '.join(by_name)})")
        if name in seen:  # which of the two was meant? neither silently
            raise FmuError(f"set: {name} is given more than once, got {text!r} again")
        seen.add(name)
        value = _parse_value(var, text) if isinstance(text, str) else _given_value(var, text)
        if isinstance(value, float) and math.isnan(value):
            raise FmuError(f"set: {name} = nan is not a number")
        data.set(var, value)
        done.append((var, value))
    return done


def _check_sets(sets) -> None:
    # a string was iterated by character ("'p' is not NAME=VALUE"), a number raised TypeError
    if sets is not None and (isinstance(sets, (str, bytes)) or not isinstance(sets, (Mapping, list, tuple))):
        raise FmuError(f"set: must be a mapping or a list of 'NAME=VALUE' strings, got {sets!r}"[:200])


def _given_value(var: Variable, value):
    """A value of a ``sets`` mapping that is not text: a bool only for a Boolean (True was pi.kp = 1)."""
    if isinstance(value, (bool, np.bool_)) != (var.type == "bool"):
        need = "a Boolean (true/false)" if var.type == "bool" else "a number"
        raise FmuError(f"set: {var.name} = {value!r} is not {need}")
    if var.type == "bool":
        return bool(value)
    if var.type == "real" and isinstance(value, (int, float, np.integer, np.floating)):
        return _parse_value(var, repr(float(value)))
    if var.type != "real" and isinstance(value, (int, np.integer)):
        return _parse_value(var, str(int(value)))
    raise FmuError(f"set: {var.name} = {value!r} is not {'a number' if var.type == 'real' else 'an integer'}"[:200])


def _real_argument(value, name: str) -> float:
    """``period`` / ``integration_period``: a number (float() took "0.001" and True)."""
    try:
        return marshal.real(value, name)
    except marshal.FieldError as exc:
        raise FmuError(str(exc)) from None


def _refuse_both(value, argument: str, sets, name: str) -> None:
    """An argument and a ``sets`` entry for the same parameter: refused, as neither would win visibly."""
    names = sets.keys() if isinstance(sets, Mapping) else [str(s).partition("=")[0].strip() for s in (sets or ())]
    if value is not None and name in names:
        raise FmuError(f"set: {name} is also given as {argument} = {value!r}; give one of them")


def _split_set(item: str):
    name, eq, value = str(item).partition("=")
    if not eq or not name.strip():
        raise FmuError(f"set: {item!r} is not NAME=VALUE")
    return name.strip(), value


# --------------------------------------------------------------------------- presets

CONTROLLER_PRESETS = ("pi", "paper_neurofuzzy", "neurofuzzy", "coulomb_ff", "lugre_observer", "friedland_park")
PLANT_FRICTIONS = ("none", "coulomb", "stribeck", "lugre", "dahl", "asymmetric")


def controller_preset(name: str, seed: int = 1):
    """The controller of preset ``name`` (see :data:`CONTROLLER_PRESETS`), all with the paper PI.

    ``paper_neurofuzzy`` is the paper's configuration (``presets.paper_neurofuzzy_controller``
    where it exists, else today's ``presets.neurofuzzy_controller``); the others are
    ``fricomp bench``'s controllers (:func:`fricomp.bench.make_controller`).
    """
    from fricomp import bench, presets

    if name == "paper_neurofuzzy":
        factory = getattr(presets, "paper_neurofuzzy_controller", None) or presets.neurofuzzy_controller
        return factory(seed)
    if name not in CONTROLLER_PRESETS:
        raise FmuError(f"preset: unknown controller preset {name!r} ({', '.join(CONTROLLER_PRESETS)})")
    return bench.make_controller(name, seed)


# --------------------------------------------------------------------------- generation


def _fmt_real(x: float) -> str:
    if math.isinf(x):
        return "INF" if x > 0 else "-INF"
    return repr(float(x))


def _start_attr(var: Variable, value) -> str:
    if var.type == "bool":
        return "true" if value else "false"
    if var.type == "real":
        return _fmt_real(value)
    return str(int(value))


def _model_description(
    name: str, variables, data: _Data, guid: str, description: str, *, fixed_step: float | None, sources
) -> str:
    units = sorted({v.unit for v in variables if v.unit})
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="{guid}"',
        f"  description={quoteattr(description)}",
        f'  generationTool="fricomp {_version()}" variableNamingConvention="structured"',
        '  numberOfEventIndicators="0">',
        f'  <CoSimulation modelIdentifier="{name}" needsExecutionTool="false"',
        f'    canHandleVariableCommunicationStepSize="{"false" if fixed_step else "true"}"',
        '    canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"',
        '    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"',
        '    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false">',
        "    <SourceFiles>",
    ]
    lines += [f'      <File name="{s}"/>' for s in sources]
    lines += ["    </SourceFiles>", "  </CoSimulation>", "  <UnitDefinitions>"]
    for u in units:
        base = " ".join(f'{k}="{e}"' for k, e in UNITS[u].items())
        lines.append(f"    <Unit name={quoteattr(u)}><BaseUnit {base}/></Unit>")
    lines += [
        "  </UnitDefinitions>",
        "  <LogCategories>",
        '    <Category name="logStatusError" description="errors, each naming the variable at fault"/>',
        "  </LogCategories>",
    ]
    step = fixed_step if fixed_step else 0.001
    lines.append(f'  <DefaultExperiment startTime="0" stopTime="1" stepSize="{_fmt_real(step)}"/>')
    lines.append("  <ModelVariables>")
    outputs = []
    for vr, var in enumerate(variables):
        fmi_type = _FMI_TYPE[var.type]
        if var.causality == O:
            outputs.append(vr + 1)
            variability = "continuous" if var.type == "real" else "discrete"
            attrs = f'causality="output" variability="{variability}" initial="calculated"'
            start = ""
        elif var.causality == I:
            variability = "continuous" if var.type == "real" else "discrete"
            attrs = f'causality="input" variability="{variability}"'
            start = f' start="{_start_attr(var, var.start)}"'
        else:
            attrs = 'causality="parameter" variability="fixed" initial="exact"'
            start = f' start="{_start_attr(var, data.get(var))}"'
        extra = ""
        if var.unit and fmi_type == "Real":
            extra += f" unit={quoteattr(var.unit)}"
        if fmi_type != "Boolean":
            if var.min is not None:
                extra += f' min="{_fmt_real(var.min) if fmi_type == "Real" else int(var.min)}"'
            if var.max is not None:
                extra += f' max="{_fmt_real(var.max) if fmi_type == "Real" else int(var.max)}"'
        lines.append(
            f'    <ScalarVariable name="{var.name}" valueReference="{vr}" '
            f"description={quoteattr(var.description)} {attrs}>"
        )
        lines.append(f"      <{fmi_type}{start}{extra}/>")
        lines.append("    </ScalarVariable>")
    lines += ["  </ModelVariables>", "  <ModelStructure>", "    <Outputs>"]
    lines += [f'      <Unknown index="{i}"/>' for i in outputs]
    lines += ["    </Outputs>", "    <InitialUnknowns>"]
    lines += [f'      <Unknown index="{i}"/>' for i in outputs]
    lines += ["    </InitialUnknowns>", "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def _c_bytes(name: str, buf: bytes) -> str:
    body = ",".join(str(b) for b in buf)
    return f"static const unsigned char {name}[{len(buf)}] = {{{body}}};\n"


def _model_header(kind: str, variables, guid: str, blobs: dict, defines: dict) -> str:
    out = [f"/* generated by fricomp.fmu for the {kind} FMU: do not edit */", f'#define FMU_GUID "{guid}"']
    out += [f"#define {k} {v}" for k, v in defines.items()]
    for name, (ctype, buf) in blobs.items():
        out.append(_c_bytes(name, buf))
        out.append(f"typedef char {name.lower()}_size_check[(sizeof({ctype}) == {len(buf)}) ? 1 : -1];")
    out.append("static const fmu_var_t FMU_VARS[] = {")
    for vr, v in enumerate(variables):
        out.append(
            f"    {{{vr}u, {_C_TYPE[v.type]}, offsetof(fc_fmu_data_t, {v.path}), "
            f'{_C_CAUSALITY[v.causality]}, "{v.name}", "{v.path}"}},'
        )
    out.append("};")
    return "\n".join(out) + "\n"


def _version() -> str:
    from fricomp import __version__

    return __version__


def _platform() -> tuple[str, str]:
    bits = "64" if sys.maxsize > 2**32 else "32"
    if sys.platform.startswith("linux"):
        return f"linux{bits}", ".so"
    if sys.platform == "darwin":
        return f"darwin{bits}", ".dylib"
    if sys.platform.startswith("win"):
        return f"win{bits}", ".dll"
    raise FmuError(f"fmu: no FMI platform name for {sys.platform!r}")


_CFLAGS = ["-std=c99", "-O2", "-fPIC", "-fvisibility=hidden"]
_object_cache: dict = {}


def _compiler() -> list:
    return shlex.split(os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc")


def _run_cc(cmd, cwd=None) -> None:
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
    except OSError as exc:
        raise FmuError(f"fmu: cannot run the C compiler {cmd[0]!r}: {exc.strerror or exc}") from None
    if proc.returncode != 0:
        first = (proc.stderr.strip().splitlines() or ["(no message)"])[0]
        raise FmuError(f"fmu: compiling the FMU failed: {first}")


def _core_objects(core_sources, include_dir: Path) -> list:
    """The core compiled once per process and source state (most of a build's time), then reused."""
    import atexit
    import hashlib
    import shutil

    cc = _compiler()
    key = hashlib.sha256(
        "\0".join(cc + _CFLAGS).encode() + b"".join(p.read_bytes() for p in sorted((include_dir).glob("*.[ch]")))
    ).hexdigest()
    objs = _object_cache.get(key)
    if objs and all(o.is_file() for o in objs):
        return objs
    d = Path(tempfile.mkdtemp(prefix="fricomp-fmu-core-"))
    atexit.register(shutil.rmtree, d, True)
    _run_cc(cc + _CFLAGS + ["-c", f"-I{include_dir}"] + [str(s) for s in core_sources], cwd=d)
    objs = [d / (Path(s).stem + ".o") for s in core_sources]
    _object_cache[key] = objs
    return objs


def _compile(layer: Path, core_sources, include_dirs, output: Path) -> None:
    objs = _core_objects(core_sources, include_dirs[1])
    cmd = _compiler() + _CFLAGS + ["-shared"] + [f"-I{d}" for d in include_dirs]
    _run_cc(cmd + [str(layer)] + [str(o) for o in objs] + ["-o", str(output), "-lm"])


def _build(
    out,
    kind: str,
    name: str,
    variables,
    data: _Data,
    blobs: dict,
    defines: dict,
    description: str,
    fixed_step: float | None,
) -> Path:
    if not isinstance(out, (str, os.PathLike)) or str(out) == "":  # Path(None) was a TypeError
        raise FmuError(f"out: must be a path to a .fmu file, got {out!r}")
    out = Path(out)
    # refused before the compiler runs, by the path the caller gave (not the temporary file beside it)
    if out.is_dir():
        raise FmuError(f"out: {out} is a directory, not a .fmu file")
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise FmuError(f"out: {parent} is not a directory, so {out} cannot be written")
            break
    csrc = csrc_directory()
    core = sorted((csrc / "fricomp").glob("*.[ch]"))
    fmi_headers = sorted((csrc / "fmi" / "fmi2").glob("*.h"))
    layer = csrc / "fmi" / "fc_fmu.c"
    source_names = [f"fricomp/{p.name}" for p in core if p.suffix == ".c"] + ["fc_fmu.c"]
    # the GUID identifies this exact build: the description (without it) and the baked bytes
    draft = _model_description(
        name, variables, data, "{guid}", description, fixed_step=fixed_step, sources=source_names
    )
    digest = draft + "".join(buf.hex() for _, buf in blobs.values()) + str(defines)
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, "fricomp:" + digest)) + "}"
    xml = draft.replace('guid="{guid}"', f'guid="{guid}"')
    header = _model_header(kind, variables, guid, blobs, defines)
    kind_header = f"/* generated by fricomp.fmu */\n#define FC_FMU_{kind.upper()} 1\n"
    plat, ext = _platform()
    with tempfile.TemporaryDirectory(prefix="fricomp-fmu-") as tmpdir:
        tmp = Path(tmpdir)
        (tmp / "fc_fmu_model.h").write_text(header)
        (tmp / "fc_fmu_kind.h").write_text(kind_header)
        binary = tmp / f"{name}{ext}"
        _compile(
            layer, [p for p in core if p.suffix == ".c"], [tmp, csrc / "fricomp", csrc / "fmi" / "fmi2", csrc], binary
        )
        out.parent.mkdir(parents=True, exist_ok=True)
        fd, partial = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".partial", dir=out.parent)
        os.close(fd)
        try:
            with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as zf:
                zf.writestr("modelDescription.xml", xml)
                zf.write(binary, f"binaries/{plat}/{name}{ext}")
                for p in core:
                    zf.write(p, f"sources/fricomp/{p.name}")
                for p in fmi_headers:
                    zf.write(p, f"sources/{p.name}")
                zf.write(layer, "sources/fc_fmu.c")
                zf.writestr("sources/fc_fmu_model.h", header)
                zf.writestr("sources/fc_fmu_kind.h", kind_header)
                zf.writestr("documentation/index.html", _documentation(name, variables, data, description))
            os.chmod(partial, 0o644)
            os.replace(partial, out)  # never a half-written FMU
        except BaseException:
            os.unlink(partial)
            raise
    return out


def _documentation(name, variables, data: _Data, description: str) -> str:
    rows = []
    for v in variables:
        start = data.get(v) if v.causality == P else (v.start if v.causality == I else "")
        rows.append(
            f"<tr><td>{escape(v.name)}</td><td>{v.causality}</td><td>{_FMI_TYPE[v.type]}</td>"
            f"<td>{escape(v.unit)}</td><td>{escape(str(start))}</td><td>{escape(v.description)}</td></tr>"
        )
    return (
        f"<html><head><meta charset='utf-8'><title>{name}</title></head><body><h1>{name}</h1>"
        f"<p>{escape(description)}</p><p>Built by fricomp {_version()} from its C core; see docs/fmi.md.</p>"
        "<table border='1'><tr><th>name</th><th>causality</th><th>type</th><th>unit</th><th>start</th>"
        f"<th>description</th></tr>{''.join(rows)}</table></body></html>\n"
    )


def _validate(fn, data: _Data, struct: str, variables, done, obj, path: str, *args, unnamed: tuple = ()) -> None:
    """Run the C core's validator ``fn`` on the config struct ``struct`` of ``data`` (with ``args``): a refusal
    is an FmuError with the C core's rule, named by the FMU variable of the member the core names; a member
    that is no variable is named by the configuration object's field (:func:`fricomp.marshal.raise_for`)
    while no ``set`` (``done``) changed the struct, else by its C path with the sets; no member: ``unnamed``
    (name, value)."""
    report = c_validate(fn, data.structs[struct], *args)
    if report.status == lib.FC_OK:
        return
    status = CoreError(path, report.status).status
    var = next((v for v in variables if report.field and v.path == f"{struct}.{report.field}"), None)
    if var is not None:
        raise FmuError(f"{var.name}: {report.rule} ({status}), got {data.get(var)!r}")
    if not report.field:
        name, value = unnamed or (path, None)
        raise FmuError(f"{name}: rejected by the C core ({status})" + (f", got {value!r}" if unnamed else ""))
    if not done:
        try:
            marshal.raise_for(report.status, report.field, obj, path, data.structs[struct], rule=report.rule)
        except CoreError as err:
            raise FmuError(str(err)) from None
    sets = ", ".join(f"{v.name} = {val}" for v, val in done)
    raise FmuError(f"{path}.{report.field}: {report.rule} ({status}) with {sets}")


def _check_core(what: str, init, done) -> None:
    """Raise FmuError naming the ``set`` item the C core rejects (or the preset, if none was set)."""
    status = init()
    if status == lib.FC_OK:
        return
    err = CoreError(what, status)
    names = ", ".join(f"{v.name} = {val}" for v, val in done)
    raise FmuError(f"{what}: rejected by the C core ({err.status})" + (f" with {names}" if names else ""))


def build_controller(
    out, controller=None, *, period: float | None = None, params=None, sets=None, description: str | None = None
) -> Path:
    """Build the controller FMU into ``out`` (a ``.fmu`` path).

    Parameters
    ----------
    out : path
    controller : fricomp.Controller or str, default "pi"
        A controller object or a preset name (:data:`CONTROLLER_PRESETS`).
    period : float, default presets.PERIOD
        The control period: the FMU's fixed communication step [s].
    params : dict or path, optional
        Trained neuro-fuzzy parameters (``Simulation.get_params()`` or a file of
        ``save_params``), baked into the FMU and loaded at initialisation while the
        ``use_trained_params`` parameter is true.
    sets : mapping or list of "name=value", optional
        Start values of FMU parameters (:data:`CONTROLLER_VARIABLES`).
    """
    from fricomp import params as params_file
    from fricomp import presets
    from fricomp.controllers import Controller

    if controller is None or isinstance(controller, str):
        controller = controller_preset("pi" if controller is None else controller)  # "" is no preset name
    if not isinstance(controller, Controller):
        raise FmuError(f"controller: expected a fricomp Controller or a preset name, got {type(controller).__name__}")
    _check_sets(sets)
    _refuse_both(period, "period", sets, "period")
    period = presets.PERIOD if period is None else _real_argument(period, "period")
    cfg = controller.c_config(period)
    p_bytes = None
    if params is not None:
        try:  # the file format of fricomp.params (a file is named in the message)
            params = params if isinstance(params, dict) else params_file.read(params)
            p = params_file.to_c(params)
        except params_file.ParamsError as exc:
            raise FmuError(f"params: {exc}") from None
        p_bytes = bytes(ffi.buffer(p))
    data = _Data({"cfg": cfg}, {"use_trained_params": params is not None})
    done = _apply_sets(data, CONTROLLER_VARIABLES, sets)
    if int(cfg.kind) == lib.FC_CONTROLLER_ORACLE:
        raise FmuError("controller.kind: 2 (oracle) needs the true plant and cannot run in a controller FMU")
    if data.scalars["use_trained_params"] and p_bytes is None:
        raise FmuError("use_trained_params: true, but no trained parameters were given (params)")
    _validate(lib.fc_controller_validate, data, "cfg", CONTROLLER_VARIABLES, done, controller, "controller")
    c = ffi.new("fc_controller_t *")

    def init():
        st = lib.fc_controller_init(c, cfg)
        if st == lib.FC_OK and p_bytes is not None and data.scalars["use_trained_params"]:
            try:  # names the value the configured controller refuses (its sizes and limits)
                params_file.check_against(c, params)
            except params_file.ParamsError as exc:
                raise FmuError(f"params: {exc}") from None
            st = lib.fc_controller_set_params(c, ffi.from_buffer("fc_nfc_params_t *", p_bytes))
        return st

    _check_core("controller", init, done)
    blobs = {"FMU_CONFIG_BYTES": ("fc_controller_config_t", bytes(ffi.buffer(cfg)))}
    if p_bytes is not None:
        blobs["FMU_PARAMS_BYTES"] = ("fc_nfc_params_t", p_bytes)
    defines = {"FMU_HAS_PARAMS": 1 if p_bytes is not None else 0}
    text = description or (
        f"fricomp {controller.name} velocity controller (PI + friction compensation) at "
        f"Ts = {period:g} s, from fricomp's C core"
    )
    return _build(
        out,
        "controller",
        "fricomp_controller",
        CONTROLLER_VARIABLES,
        data,
        blobs,
        defines,
        text,
        fixed_step=float(cfg.period),
    )


def build_plant(
    out, plant=None, sensor=None, *, integration_period: float | None = None, sets=None, description: str | None = None
) -> Path:
    """Build the plant FMU into ``out`` (a ``.fmu`` path).

    Parameters
    ----------
    out : path
    plant : fricomp.Plant or str, default the paper plant
        A plant, or a friction name (:data:`PLANT_FRICTIONS`) for the paper plant with
        that friction (``fricomp bench``'s models).
    sensor : fricomp.Sensor, default ideal without noise
    integration_period : float, default presets.PERIOD
        The longest plant step inside one communication step [s]; a step of that
        size reproduces ``fricomp.Simulation`` at the same period exactly.
    sets : mapping or list of "name=value", optional
        Start values of FMU parameters (:data:`PLANT_VARIABLES`).
    """
    from fricomp import bench, presets
    from fricomp.friction import NoFriction
    from fricomp.plant import Plant, Sensor

    if plant is None or isinstance(plant, str):
        name = "stribeck" if plant is None else plant  # "" is no friction name, not the default
        if name not in PLANT_FRICTIONS:
            raise FmuError(f"friction: unknown {name!r} ({', '.join(PLANT_FRICTIONS)})")
        plant = presets.paper_plant(NoFriction() if name == "none" else bench.make_friction(name))
    if not isinstance(plant, Plant):
        raise FmuError(f"plant: expected a fricomp Plant or a friction name, got {type(plant).__name__}")
    sensor = sensor if sensor is not None else Sensor()
    if not isinstance(sensor, Sensor):  # was TypeError "str has no C table"
        raise FmuError(f"sensor: expected a fricomp Sensor, got {type(sensor).__name__}")
    cfg = ffi.new("fc_plant_config_t *", lib.fc_plant_default_config())
    marshal.fill(plant, cfg, "plant")
    scfg = ffi.new("fc_sensor_config_t *", lib.fc_sensor_default_config())
    marshal.fill(sensor, scfg, "sensor")
    _check_sets(sets)
    _refuse_both(integration_period, "integration_period", sets, "plant.integration_period")
    ip = presets.PERIOD if integration_period is None else _real_argument(integration_period, "integration_period")
    data = _Data({"cfg": cfg, "sensor_cfg": scfg}, {"integration_period": ip})
    done = _apply_sets(data, PLANT_VARIABLES, sets)
    ip = data.scalars["integration_period"]
    # the plant at its longest step (a shorter piece is less stiff); the core names no member for the period
    period = ("plant.integration_period", ip)
    _validate(lib.fc_plant_validate_period, data, "cfg", PLANT_VARIABLES, done, plant, "plant", ip, unnamed=period)
    _validate(lib.fc_sensor_validate, data, "sensor_cfg", PLANT_VARIABLES, done, sensor, "sensor")
    pl = ffi.new("fc_plant_t *")
    se = ffi.new("fc_sensor_t *")

    def init():
        st = lib.fc_plant_init(pl, cfg)
        return lib.fc_sensor_init(se, scfg, 0.0) if st == lib.FC_OK else st

    _check_core("plant", init, done)
    blobs = {
        "FMU_CONFIG_BYTES": ("fc_plant_config_t", bytes(ffi.buffer(cfg))),
        "FMU_SENSOR_BYTES": ("fc_sensor_config_t", bytes(ffi.buffer(scfg))),
    }
    defines = {"FMU_INTEGRATION_PERIOD": _fmt_real(ip)}
    text = description or (
        f"fricomp DC motor J dw/dt = -B w + T - T_f - T_d with {plant.friction.name or 'no'} "
        "friction and a velocity sensor, from fricomp's C core"
    )
    return _build(out, "plant", "fricomp_plant", PLANT_VARIABLES, data, blobs, defines, text, fixed_step=None)
