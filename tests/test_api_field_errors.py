"""Every error through the Python API names the field: a walk of every configuration field.

For each configuration class (plant with every friction model and the armature, sensor,
every controller kind), every numeric field its C table fills -- found through the
tables, so a new field is walked without editing this file -- gets bad values, and a
Simulation is built. Each rejection must be a one-line :class:`fricomp.marshal.FieldError`
``<field>: <problem>, got <value>`` naming a field of the object the caller built, and
each field must be named by at least one of its bad values (the C core owns the limits:
tests/test_field_errors.py walks its structs the same way). The CLI: a scenario file with
a bad value exits 2 with the TOML key on one line.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import subprocess
import sys

import pytest

import fricomp as fc
from fricomp import baselines, marshal
from fricomp import friction as fr
from fricomp.controllers import NFN, NeuroFuzzyController, OracleController, PIController
from fricomp.plant import Armature, Plant, Sensor

BAD_REALS = (math.nan, math.inf, -math.inf, -1.0, 0.0, 1e30, -1e30, 1e-30)
BAD_INTS = (-1, 0, 99, 2**31 - 1)

# fields no value makes invalid (any finite start, any seed)
UNCHECKED = {"sensor.seed", "controller.dither_seed", "controller.nni.seed"}


def _leaves(obj, path):
    """(path, attribute path from the root, kind) of every numeric field the tables fill."""
    for m in marshal.table_of(obj).members:
        if m.kind == marshal.BOOL or m.choices is not None or m.length:
            continue  # bools, names and lengths: type checks (tests/test_marshal.py)
        *owner, last = m.attr.split(".")
        if last not in {f.name for f in dataclasses.fields(marshal._get(obj, ".".join(owner)) if owner else obj)}:
            continue  # a class constant (the kind, the model), not a field the caller sets
        value = marshal._get(obj, m.attr)
        where = f"{path}.{m.attr}"
        if value is None:
            continue
        if getattr(type(value), "C_TABLE", None) is not None:
            yield from _leaves(value, where)
        elif isinstance(value, (list, tuple)) and value:
            index = [0]
            first = value[0]
            while isinstance(first, (list, tuple)):
                index.append(0)
                first = first[0]
            yield where, index
        elif isinstance(value, numbers.Real) and not isinstance(value, bool):
            yield where, None


def _replace(obj, attr: str, value, index):
    head, _, rest = attr.partition(".")
    current = getattr(obj, head)
    if rest:
        new = _replace(current, rest, value, index)
    elif index:
        new = _set_item(current, index, value)
    else:
        new = value
    return dataclasses.replace(obj, **{head: new})


def _set_item(seq, index, value):
    items = list(seq)
    items[index[0]] = _set_item(items[index[0]], index[1:], value) if index[1:] else value
    return type(seq)(items) if isinstance(seq, tuple) else items


def _cases():
    plants = [Plant()]
    plants += [Plant(friction=cls()) for cls in fr.MODELS.values() if cls is not fr.NoFriction]
    plants += [Plant(armature=Armature()), Plant(armature=Armature(mode="voltage"))]
    # the NFN's arrays spelled out (by default the C core lays them out)
    nfn = NFN(
        centres=((-1.0, 0.0, 1.0),) * 2 + ((-1.0, 1.0),), widths=((1.0,) * 3,) * 2 + ((2.0, 2.0),), weights=(0.0,) * 18
    )
    controllers = [PIController(), NeuroFuzzyController(), NeuroFuzzyController(nfn=nfn), OracleController()]
    controllers += [cls() for cls in baselines.BASELINES.values()]
    out = [("plant", p, {"plant": p, "controller": PIController()}) for p in plants]
    out += [("sensor", Sensor(kind="encoder"), {"plant": Plant(), "controller": PIController()})]
    out += [("controller", c, {"plant": Plant(), "controller": c}) for c in controllers]
    return out


def _build(kwargs):
    return fc.Simulation(kwargs["plant"], kwargs["controller"], kwargs.get("sensor"))


WALK = [(root, obj, base, path, index) for root, obj, base in _cases() for path, index in _leaves(obj, root)]


def test_the_walk_covers_every_class():
    paths = {p for _, _, _, p, _ in WALK}
    for p in (
        "plant.inertia",
        "plant.friction.stiffness",
        "plant.friction.negative.breakaway",
        "plant.armature.current_ki",
        "sensor.counts_per_rev",
        "controller.nfn.widths",
        "controller.commission.gain_max",
        "controller.plausibility.hold_samples",
        "controller.model.stiffness",
        "controller.velocity_floor",
    ):
        assert p in paths, p
    for _, _, base, _, _ in WALK:
        _build(base)  # every starting point is valid


@pytest.mark.parametrize(
    "root, obj, base, path, index", WALK, ids=[f"{type(o).__name__}:{p}" for _, o, _, p, _ in WALK]
)
def test_every_field_is_named(root, obj, base, path, index):
    current = marshal._get(obj, path[len(root) + 1 :])
    for i in index or ():
        current = current[i]
    values = BAD_INTS if isinstance(current, int) else BAD_REALS
    named = []
    for value in values:
        changed = _replace(obj, path[len(root) + 1 :], value, index)
        kwargs = dict(base, **{root: changed})
        try:
            _build(kwargs)
        except marshal.FieldError as err:
            text = str(err)
            assert "\n" not in text and text.startswith(f"{err.field}: "), text
            assert err.field.split(".")[0] in ("plant", "sensor", "controller", "period"), text
            assert " got " in text, text
            named.append(err.field.split("[")[0])
        # any other exception (a bare CoreError without a field, a TypeError...) fails the test
    if path not in UNCHECKED:  # (a seed is named only for a value out of its uint32_t)
        assert path in named, f"no bad value of {path} was named: {sorted(set(named))}"


@pytest.mark.parametrize(
    "toml, key",
    [
        ("[plant]\ninertia = -1.0", "plant.inertia"),
        ('[sensor]\nkind = "encoder"\ncounts_per_rev = 1e300', "sensor.counts_per_rev"),
        (
            '[plant.friction]\nmodel = "lugre"\ncoulomb = 0.3\nbreakaway = 0.5\nstiffness = 1e14',
            "plant.friction.stiffness",
        ),
        ('[controller]\nkind = "neurofuzzy"\n[controller.nfn]\nterms = [6, 3, 2]', "controller.nfn.terms"),
    ],
)
def test_cli_names_the_toml_key(tmp_path, toml, key):
    bad = tmp_path / "bad.toml"
    bad.write_text(toml + '\n[reference]\nkind = "step"\n[simulation]\nduration = 0.1\n')
    run = subprocess.run(
        [sys.executable, "-m", "fricomp", "--out", str(tmp_path / "out"), "simulate", str(bad)],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 2, run.stderr
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and key in lines[0] and " got " in lines[0], run.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").rglob("*.csv"))


@pytest.mark.parametrize("period", ["0.001", True, None, [0.001]])
@pytest.mark.parametrize("make", ["runtime", "loop", "simulation"])
def test_a_period_that_is_not_a_number_is_named(make, period):
    # "0.001" and True were accepted (rt.period stayed the string), None and a list raised a bare TypeError
    build = {
        "runtime": lambda: fc.ControllerRuntime(fc.PIController(), period),
        "loop": lambda: fc.PlantLoop(lambda torque: 0.0, fc.PIController(), period),
        "simulation": lambda: fc.Simulation(fc.Plant(), fc.PIController(), period=period),
    }[make]
    with pytest.raises(marshal.FieldError, match=r"^period: must be a number, got "):
        build()
