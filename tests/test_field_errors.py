"""Every configuration field the C core checks is named when it is wrong.

Walks every leaf of ``fc_sim_config_t`` through cffi's view of the core's headers (so a
field added to a struct is walked without editing this file), puts bad values into it
under each controller kind, friction model and actuator that uses it, and checks that
``fc_sim_validate`` names exactly that field -- or, for a value that only breaks a
relation, the partner field the rule is stated on -- with a rule, and that
``fc_sim_init`` returns the same status. A leaf no bad value reaches must be listed
in ``UNCHECKED`` with the reason.
"""

from __future__ import annotations

import math

import pytest

from fricomp._c import ffi, lib, validate

BAD_REALS = (math.nan, math.inf, -math.inf, -1.0, 0.0, 0.5, 1e30, -1e30, 1e-30)
BAD_INTS = (-1, 0, 2, 7, 99, 2**31 - 1, -(2**31))

# leaves no value can make invalid: seeds, on/off switches read as "non-zero", signed
# clamps whose infinities mean "none", and the initial velocity (any finite value)
UNCHECKED = {
    "sensor.seed": "any seed is valid",
    "controller.dither_seed": "any seed is valid",
    "controller.neurofuzzy.nni.seed": "any seed is valid",
    "controller.neurofuzzy.nni.use_bias": "0 or non-zero",
    "controller.neurofuzzy.learn_nfn": "0 or non-zero",
    "controller.neurofuzzy.learn_nni": "0 or non-zero",
    "controller.neurofuzzy.sign_at_rest_from_error": "0 or non-zero",
    "controller.neurofuzzy.error_from_plant": "0 or non-zero",
    "controller.neurofuzzy.reference_direction": "0 or non-zero",
    "controller.pi.anti_windup": "0 or non-zero",
}

# a value that breaks a relation is reported on the member whose rule states it
PARTNERS = {
    "plant.friction.positive.coulomb": {"plant.friction.positive.breakaway"},
    "plant.friction.negative.coulomb": {"plant.friction.negative.breakaway"},
    "controller.neurofuzzy.jacobian_max": {"controller.neurofuzzy.jacobian_min"},
    "controller.neurofuzzy.commission.gain_min": {"controller.neurofuzzy.commission.gain_max"},
    "controller.neurofuzzy.nfn.width_floor": {"controller.neurofuzzy.nfn.width"},
    "controller.neurofuzzy.nfn.centre_limit": {"controller.neurofuzzy.nfn.centre"},
    "controller.neurofuzzy.nfn.weight_limit": {"controller.neurofuzzy.nfn.weight"},
    "controller.baseline.lugre.coulomb": {"controller.baseline.lugre.breakaway"},
    "controller.baseline.friedland_park.estimate_limit": {"controller.baseline.friedland_park.initial_estimate"},
    "controller.neurofuzzy.nfn.terms": {"controller.neurofuzzy.nfn.width", "controller.neurofuzzy.nfn.centre"},
    "plant.friction.table_size": {"plant.friction.table_velocity"},
}

# FC_ERR_STIFF is a relation of all the members in the plant's stiffness bound (fc_plant.h,
# "Stiffness"): the core names the member whose term dominates it, or the period
STIFF_NAMES = {
    "plant.friction.stiffness",
    "plant.friction.tanh_velocity",
    "plant.armature.inductance",
    "controller.period",
}


def _leaves(ctype, path=""):
    """(path, element path for cffi, kind) of every scalar leaf; arrays by their first element."""
    for name, field in ctype.fields:
        t = field.type
        p = f"{path}{name}"
        access = [name]
        while t.kind == "array":
            access.append(0)
            t = t.item
        if t.kind == "struct":
            for sub, sub_access, kind in _leaves(t, p + "."):
                yield sub, access + sub_access, kind
        else:
            yield p, access, ("real" if t.cname in ("double", "float") else t.kind + ":" + t.cname)


def _set(cfg, access, value):
    obj = cfg
    for step in access[:-1]:
        obj = obj[step] if isinstance(step, int) else getattr(obj, step)
    last = access[-1]
    if isinstance(last, int):
        obj[last] = value
    else:
        setattr(obj, last, value)


def _contexts():
    """Valid configurations under which each member is checked."""

    def base():
        return ffi.new("fc_sim_config_t *", lib.fc_sim_default_config())

    out = [("pi", base())]
    for model in range(lib.FC_FRICTION_NONE, lib.FC_FRICTION_TABLE + 1):
        c = base()
        f = c.plant.friction
        f.model = model
        f.positive.coulomb, f.positive.breakaway = 0.3, 0.5
        f.negative.coulomb, f.negative.breakaway = 0.3, 0.5
        out.append((f"friction model {model}", c))
    for mode in (lib.FC_ARMATURE_CURRENT_PI, lib.FC_ARMATURE_VOLTAGE):
        c = base()
        c.plant.armature.mode = mode
        out.append((f"armature {mode}", c))
    for kind in range(lib.FC_CONTROLLER_PI, lib.FC_CONTROLLER_FRIEDLAND_PARK + 1):
        c = base()
        c.controller.kind = kind
        out.append((f"controller kind {kind}", c))
    c = base()
    c.sensor.kind = lib.FC_SENSOR_ENCODER
    out.append(("encoder", c))
    for _, c in out:
        assert lib.fc_sim_validate(c, ffi.NULL) == lib.FC_OK
    return out


LEAVES = list(_leaves(ffi.typeof("fc_sim_config_t")))


def test_the_walk_sees_every_struct():
    paths = {p for p, _, _ in LEAVES}
    assert len(paths) > 120
    for p in (
        "plant.friction.negative.stribeck_exponent",
        "plant.armature.current_ki",
        "controller.neurofuzzy.nfn.width",
        "controller.neurofuzzy.plausibility.hold_samples",
        "controller.baseline.friedland_park.velocity_floor",
        "sensor.counts_per_rev",
    ):
        assert p in paths
    assert set(UNCHECKED) <= paths and set(PARTNERS) <= paths


@pytest.mark.parametrize("path, access, kind", LEAVES, ids=[p for p, _, _ in LEAVES])
def test_every_field_is_named(path, access, kind):
    if kind.startswith("primitive:uint"):
        assert path in UNCHECKED  # an unsigned seed cannot be out of range
        return
    values = BAD_REALS if kind == "real" else BAD_INTS
    named = []
    for what, good in _contexts():
        for value in values:
            cfg = ffi.new("fc_sim_config_t *", good[0])
            try:
                _set(cfg, access, value)
            except OverflowError:
                continue  # not representable in this member (a negative value in an unsigned enum)
            report = validate(lib.fc_sim_validate, cfg)
            if report.status == lib.FC_OK:
                continue
            allowed = {path} | PARTNERS.get(path, set())
            if report.status == lib.FC_ERR_STIFF:
                allowed |= STIFF_NAMES
            assert report.field in allowed, (what, value, report)
            assert report.rule and report.rule.split()[0] in ("must", "unknown", "too"), report
            sim = ffi.new("fc_sim_t *")
            assert lib.fc_sim_init(sim, cfg) == report.status, (what, value)
            named.append(report.field)
    if path in UNCHECKED:
        assert path not in named, f"{path} is checked after all: take it off UNCHECKED"
    else:
        assert path in named, f"no bad value of {path} was named under any context"
