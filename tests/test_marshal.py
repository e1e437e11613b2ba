"""The table-driven marshalling (fricomp.marshal): every field reaches its C member, and a
wrong type or shape is refused by name, for every configuration class (not only the examples)."""

import dataclasses
import math

import numpy as np
import pytest

import fricomp as fc
from fricomp import friction as fr
from fricomp import marshal, presets
from fricomp._c import ffi, lib
from fricomp.baselines import CoulombFeedforward, FriedlandPark, LuGreObserver
from fricomp.marshal import FieldError

FRICTIONS = [fr.NoFriction(), fr.Coulomb(), fr.Stribeck(), fr.Asymmetric(), fr.LuGre(), fr.Dahl(), fr.TanhCoulomb()]
FRICTIONS.append(fr.Table())
CONTROLLERS = [
    fc.PIController(),
    fc.OracleController(),
    fc.NeuroFuzzyController(),
    presets.neurofuzzy_controller(),
    CoulombFeedforward(),
    LuGreObserver(),
    FriedlandPark(),
]
NOT_IN_C = {(fc.NeuroFuzzyController, "jacobian_floor_fraction")}  # a protocol setting (fricomp.protocol)


def _classes():
    out = [fc.Armature, fc.Plant, fc.Sensor, fc.PI, fc.NNI, fc.NFN, fc.Commission, fc.Plausibility]
    return out + [type(f) for f in FRICTIONS] + [type(c) for c in CONTROLLERS]


def _leaves(ctype, prefix=""):
    for name, f in ffi.typeof(ctype).fields:
        if f.type.kind == "struct":
            yield from _leaves(f.type.cname, prefix + name + ".")
        else:
            yield prefix + name


def _rows(table, prefix=""):
    """Every C leaf member a table writes, through nested tables."""
    for m in table.members:
        for c in m.members:
            t = marshal._member_type(ffi.typeof(table.ctype), c)
            if t.kind == "struct":
                sub = m.table
                if sub is None:
                    continue  # the nested object's own table: checked for its class
                yield from _rows(sub, prefix + c + ".")
            else:
                yield prefix + c


@pytest.mark.parametrize("cls", sorted(set(_classes()), key=lambda c: c.__name__), ids=lambda c: c.__name__)
def test_every_field_has_a_row(cls):
    rows = {m.attr.split(".")[0] for m in cls.C_TABLE.members}
    for f in dataclasses.fields(cls):
        if (cls, f.name) not in NOT_IN_C:
            assert f.name in rows, f"{cls.__name__}.{f.name} is not marshalled"


@pytest.mark.parametrize(
    "cls, ctype, prefix",
    [
        (fc.Armature, "fc_armature_config_t", ""),
        (fc.Sensor, "fc_sensor_config_t", ""),
        (fc.PI, "fc_pi_config_t", ""),
        (fc.NNI, "fc_nni_config_t", ""),
        (fc.NFN, "fc_nfn_config_t", ""),
        (fc.Commission, "fc_commission_config_t", ""),
        (fc.Plausibility, "fc_plausibility_config_t", ""),
        (CoulombFeedforward, "fc_coulomb_ff_config_t", "baseline.coulomb_ff."),
        (LuGreObserver, "fc_lugre_observer_config_t", "baseline.lugre."),
        (FriedlandPark, "fc_friedland_park_config_t", "baseline.friedland_park."),
    ],
    ids=lambda x: x.__name__ if isinstance(x, type) else None,
)
def test_every_c_member_is_written(cls, ctype, prefix):
    written = set(_rows(cls.C_TABLE))
    for leaf in _leaves(ctype):
        assert prefix + leaf in written, f"{ctype}.{leaf} is never written from {cls.__name__}"


def test_plant_and_neurofuzzy_members_are_all_written():
    written = {m for row in fc.Plant.C_TABLE.members for m in row.members}
    assert written == {name for name, _ in ffi.typeof("fc_plant_config_t").fields}
    nf = {m.split(".")[1] for row in fc.NeuroFuzzyController.C_TABLE.members for m in row.members if "." in m}
    assert nf == {name for name, _ in ffi.typeof("fc_nfc_config_t").fields}


def test_values_reach_their_c_members():
    """Hand-written expectations, independent of the tables."""
    c = fr.Coulomb(coulomb=0.7, viscous=0.01).c_config()
    assert (c.positive.coulomb, c.positive.breakaway, c.positive.viscous) == (0.7, 0.7, 0.01)
    d = fr.Dahl(coulomb=0.2, stiffness=50.0, exponent=1.5).c_config()
    assert (d.positive.breakaway, d.stiffness, d.dahl_exponent, d.model) == (0.2, 50.0, 1.5, lib.FC_FRICTION_DAHL)
    a = fr.Asymmetric(negative=fr.Stribeck(0.1, 0.2, 0.03, 1.5, 0.02)).c_config()
    n = a.negative
    assert (n.coulomb, n.breakaway, n.stribeck_velocity, n.stribeck_exponent, n.viscous) == (0.1, 0.2, 0.03, 1.5, 0.02)
    t = fr.Table(velocity=(0.0, 1.0), torque=(0.4, 0.2), viscous=0.05).c_config()
    assert (t.table_size, list(t.table_velocity)[:2], list(t.table_torque)[:2]) == (2, [0.0, 1.0], [0.4, 0.2])
    assert t.positive.viscous == 0.05
    lugre = LuGreObserver(model=fr.LuGre(exponent=3.0, stiffness=70.0), gain=0.5).c_config(0.002)
    assert (lugre.baseline.lugre.stribeck_exponent, lugre.baseline.lugre.stiffness) == (3.0, 70.0)
    assert (lugre.baseline.lugre.gain, lugre.period, lugre.kind) == (0.5, 0.002, lib.FC_CONTROLLER_LUGRE_OBSERVER)
    nfc = fc.NeuroFuzzyController(
        nfn=fc.NFN(terms=(2, 3, 2), centres=[(-1, 1), (-1, 0, 1), (-0.5, 0.5)], weights=[0.5] * 12),
        law="hybrid",
        learn_nni=False,
        sign_at_rest_from_error=np.bool_(True),
    ).c_config(0.001)
    nn = nfc.neurofuzzy
    assert list(nn.nfn.terms) == [2, 3, 2] and list(nn.nfn.centre[2])[:2] == [-0.5, 0.5]
    assert list(nn.nfn.width[1])[:3] == [1.0, 1.0, 1.0]  # fc_nfn_default_config's for 3 terms
    assert list(nn.nfn.weight)[:13] == [0.5] * 12 + [0.0]
    assert (nn.law, nn.learn_nni, nn.learn_nfn, nn.sign_at_rest_from_error) == (lib.FC_NFC_LAW_HYBRID, 0, 1, 1)
    p = ffi.new("fc_plant_config_t *")
    marshal.fill(fc.Plant(substeps=np.int64(7), armature=fc.Armature(mode="voltage")), p, "plant")
    assert (p.substeps, p.armature.mode, p.friction.model) == (7, lib.FC_ARMATURE_VOLTAGE, lib.FC_FRICTION_NONE)


def _instances():
    """(label, object, how to hand it to the core, its path there)."""
    plant, pi = presets.paper_plant(), fc.PIController()

    def in_plant(obj):
        return fc.Simulation(dataclasses.replace(plant, friction=obj), pi)

    out = [
        ("plant", plant, lambda obj: fc.Simulation(obj, pi), "plant"),
        ("armature", fc.Armature(), lambda obj: fc.Simulation(fc.Plant(armature=obj), pi), "plant.armature"),
        ("sensor", fc.Sensor(), lambda obj: fc.Simulation(plant, pi, obj), "sensor"),
    ]
    out += [(f"friction-{f.name}", f, in_plant, "plant.friction") for f in FRICTIONS]
    out += [
        (f"controller-{c.name}", c, lambda obj: fc.ControllerRuntime(obj, 0.001), "controller") for c in CONTROLLERS
    ]
    nf = fc.NeuroFuzzyController()

    def in_nf(part):
        return lambda obj: fc.ControllerRuntime(dataclasses.replace(nf, **{part: obj}), 0.001)

    for part in ("nfn", "nni", "pi", "commission", "plausibility"):
        out.append((f"nf-{part}", getattr(nf, part), in_nf(part), f"controller.{part}"))
    return out


def _mutations(obj):
    """(attr, bad value, expected problem) for every scalar row of obj's table."""
    table = type(obj).C_TABLE
    ctype = ffi.typeof(table.ctype)
    for m in table.members:
        if m.attr in ("model_id", "kind_id") or "." in m.attr or m.length:
            continue
        t = marshal._member_type(ctype, m.members[0])
        if t.kind == "struct":
            continue
        if m.kind == marshal.BOOL:
            yield m.attr, "yes", "must be True or False"
            yield m.attr, 2, "must be True or False"
        elif m.choices is not None:
            yield m.attr, "no-such-name", "unknown "
            yield m.attr, 1, "unknown "
        elif t.kind == "array":
            yield m.attr, 1.0, "must be a sequence"
            yield m.attr, "abc", "must be a sequence"
        elif t.cname in ("double", "float"):
            yield m.attr, "0.5", "must be a number"
            yield m.attr, None, "must be a number"
            yield m.attr, True, "must be a number"
            yield m.attr, 1j, "must be a number"
        else:
            yield m.attr, 2.5, "must be an integer"
            yield m.attr, 3.0, "must be an integer"
            yield m.attr, "3", "must be an integer"
            yield m.attr, 2**40, "out of the range of the C core's"


CASES = [
    pytest.param(obj, make, path, attr, bad, problem, id=f"{label}.{attr}={bad!r}")
    for label, obj, make, path in _instances()
    for attr, bad, problem in _mutations(obj)
]


@pytest.mark.parametrize("obj, make, path, attr, bad, problem", CASES)
def test_a_wrong_type_names_the_field_and_value(obj, make, path, attr, bad, problem):
    mutated = dataclasses.replace(obj, **{attr: bad})
    with pytest.raises(FieldError) as err:
        make(mutated)
    msg = str(err.value)
    assert err.value.field == f"{path}.{attr}", msg
    assert msg.startswith(f"{path}.{attr}: {problem}") and "\n" not in msg, msg
    assert msg.endswith(f"got {bad!r}"), msg
    assert isinstance(err.value, fc.CoreError) and err.value.status is None


def test_no_silent_truncation():
    """The issue's example and its family: an integer field never takes a fractional value."""
    for bad in (2.5, 2.0, np.float64(3.0), "10"):
        with pytest.raises(FieldError, match=r"^plant\.substeps: must be an integer"):
            fc.Simulation(fc.Plant(substeps=bad), fc.PIController())
    with pytest.raises(FieldError, match=r"^sensor\.seed: out of the range of the C core's uint32_t, got 4294967296$"):
        fc.Simulation(fc.Plant(), fc.PIController(), fc.Sensor(seed=2**32))
    fc.Simulation(fc.Plant(substeps=np.int32(12)), fc.PIController(), fc.Sensor(seed=2**32 - 1))


@pytest.mark.parametrize(
    "nfn, field, problem",
    [
        (fc.NFN(terms=(3, 3)), "controller.nfn.terms", "must have 3 values"),
        (fc.NFN(terms=(3, 3, 2.0)), "controller.nfn.terms[2]", "must be an integer"),
        (fc.NFN(input_scale=(1.0, 1.0, 1.0, 1.0)), "controller.nfn.input_scale", "must have 3 values"),
        (fc.NFN(centres=[(-1, 0, 1), (-1, 0, 1)]), "controller.nfn.centres", "must have 3 values"),
        (fc.NFN(centres=[(-1, 0, 1), (-1, 1), (-1, 1)]), "controller.nfn.centres[1]", "must have 3 values"),
        (fc.NFN(widths=[(1, 1, 1), (1, 1, 1), (1, "1")]), "controller.nfn.widths[2][1]", "must be a number"),
        (fc.NFN(weights=[0.0] * 17), "controller.nfn.weights", "must have 18 values"),
        (fc.NFN(weights=[0.0] * 19), "controller.nfn.weights", "must have 18 values"),
    ],
)
def test_array_shapes_name_the_element(nfn, field, problem):
    with pytest.raises(FieldError) as err:
        fc.ControllerRuntime(fc.NeuroFuzzyController(nfn=nfn), 0.001)
    assert err.value.field == field and str(err.value).startswith(f"{field}: {problem}, got ")


def test_table_lengths():
    plant = presets.paper_plant
    with pytest.raises(FieldError, match=r"^plant\.friction\.torque: must have 2 values, got \(0\.5, 0\.4, 0\.3\)$"):
        fc.Simulation(plant(fr.Table(velocity=(0.0, 1.0), torque=(0.5, 0.4, 0.3))), fc.PIController())
    n = lib.FC_TABLE_MAX + 1  # more points than the C table holds: refused by the C core, by its size
    too_long = fr.Table(velocity=tuple(float(i) for i in range(n)), torque=(0.3,) * n)
    with pytest.raises(fc.CoreError, match="FC_ERR_TABLE"):
        fc.Simulation(plant(too_long), fc.PIController())


def test_field_error_is_one_line_and_short():
    err = FieldError("controller.nfn.weights", "must have 18 values", list(range(1000)))
    assert "\n" not in str(err) and len(str(err)) < 200
    assert str(FieldError("x", "must be a number", np.float64(math.nan))) == "x: must be a number, got nan"


needs_validators = pytest.mark.skipif(not hasattr(lib, "fc_sim_validate"), reason="core without field validators")


def _resolve(root: dict, field: str):
    """The object at a Python path such as ``controller.nfn.widths[1]``."""
    head, *rest = field.replace("]", "").replace("[", ".").split(".")
    obj = root[head]
    for part in rest:
        obj = obj[int(part)] if part.isdigit() else getattr(obj, part)
    return obj


@needs_validators
@pytest.mark.parametrize(
    "plant, controller, sensor, field",
    [
        (fc.Plant(inertia=0.0), fc.PIController(), None, "plant.inertia"),
        (fc.Plant(substeps=0), fc.PIController(), None, "plant.substeps"),
        (fc.Plant(friction=fr.Coulomb(coulomb=-1.0)), fc.PIController(), None, "plant.friction.coulomb"),
        (fc.Plant(friction=fr.Stribeck(0.5, 0.3)), fc.PIController(), None, "plant.friction.breakaway"),
        (fc.Plant(friction=fr.LuGre(coulomb=0.3, stiffness=1e14)), fc.PIController(), None, "plant.friction.stiffness"),
        (fc.Plant(armature=fc.Armature(inductance=0.0)), fc.PIController(), None, "plant.armature.inductance"),
        (fc.Plant(), fc.PIController(), fc.Sensor(kind="encoder", counts_per_rev=2.0**33), "sensor.counts_per_rev"),
        (fc.Plant(), fc.PIController(pi=fc.PI(output_limit=-1.0)), None, "controller.pi.output_limit"),
        (fc.Plant(), fc.NeuroFuzzyController(nfn=fc.NFN(terms=(3, 9, 2))), None, "controller.nfn.terms[1]"),
        (fc.Plant(), fc.NeuroFuzzyController(nni=fc.NNI(hidden=0)), None, "controller.nni.hidden"),
        (fc.Plant(), LuGreObserver(model=fr.LuGre(stiffness=-1.0)), None, "controller.model.stiffness"),
        (fc.Plant(), FriedlandPark(inertia=0.0), None, "controller.inertia"),
        (fc.Plant(), CoulombFeedforward(deadband=-1.0), None, "controller.deadband"),
    ],
)
def test_c_rejections_name_the_python_field(plant, controller, sensor, field):
    with pytest.raises(FieldError) as err:
        fc.Simulation(plant, controller, sensor)
    e = err.value
    assert e.field == field and e.status.startswith("FC_ERR_"), str(e)
    assert str(e).startswith(f"{field}: ") and f"({e.status})" in str(e) and "\n" not in str(e)
    root = {"plant": plant, "sensor": sensor, "controller": controller}
    assert _resolve(root, field) == e.value or (isinstance(e.value, float) and math.isnan(e.value))


@needs_validators
def test_the_period_is_named_as_the_caller_gave_it():
    with pytest.raises(FieldError) as err:
        fc.Simulation(fc.Plant(), fc.PIController(), period=0.0)
    assert str(err.value) == "period: must be > 0 (FC_ERR_PERIOD), got 0.0"
    assert (err.value.field, err.value.problem, err.value.status) == ("period", "must be > 0", "FC_ERR_PERIOD")
    with pytest.raises(FieldError, match=r"^period: must be > 0 \(FC_ERR_PERIOD\), got -1\.0$"):
        fc.ControllerRuntime(fc.PIController(), period=-1.0)
    stiff = fc.Plant(friction=fr.LuGre(stiffness=1e12))
    fc.Simulation(stiff, fc.PIController(), period=1e-6)  # fine at 1 MHz, too stiff at 1 kHz:
    with pytest.raises(FieldError, match=r"^plant\.friction\.stiffness: too stiff .*\(FC_ERR_STIFF\)"):
        fc.Simulation(stiff, fc.PIController(), period=1e-3)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: fc.Simulation(fc.Plant(friction="stribeck"), fc.PIController()), "plant.friction: must be a Friction"),
        (lambda: fc.Simulation(fc.Plant(armature=5), fc.PIController()), "plant.armature: must be an Armature or None"),
        (
            lambda: fc.ControllerRuntime(fc.NeuroFuzzyController(nfn={"terms": (3, 3, 2)})),
            "controller.nfn: must be a NFN",
        ),
        (lambda: fc.ControllerRuntime(LuGreObserver(model=fr.Coulomb())), "controller.model: must be a LuGre"),
        (lambda: fc.Simulation("plant", fc.PIController()), "plant: must be a Plant"),
        (lambda: fc.Simulation(fc.Plant(), fc.PIController(), fc.Plant()), "sensor: must be a Sensor or None"),
        (lambda: fc.Simulation(fc.Plant(), fc.Sensor()), "controller: must be a Controller"),
    ],
)
def test_a_nested_object_of_the_wrong_kind_is_named(make, message):
    with pytest.raises(FieldError) as err:
        make()
    assert str(err.value).startswith(message + ", got ") and "\n" not in str(err.value)


@needs_validators
@pytest.mark.parametrize(
    "controller, message",
    [
        (
            fc.NeuroFuzzyController(nfn=fc.NFN(widths=[(0.5, 0.01, 1), (1, 1, 1), (1, 1)])),
            "controller.nfn.widths[0][1]: must be >= width_floor (0.05) (FC_ERR_LIMIT), got 0.01",
        ),
        (
            fc.NeuroFuzzyController(commission=fc.Commission(gain_min=5.0, gain_max=1.0)),
            "controller.commission.gain_max: must be > gain_min (5) (FC_ERR_LIMIT), got 1.0",
        ),
        (
            LuGreObserver(model=fr.LuGre(coulomb=0.5, breakaway=0.3)),
            "controller.model.breakaway: must be >= coulomb (0.5) (FC_ERR_FRICTION_PARAM), got 0.3",
        ),
    ],
)
def test_a_rule_names_the_element_and_the_bound(controller, message):
    """The C core names an array without its index and a bound by its field: the message gives both."""
    with pytest.raises(FieldError) as err:
        fc.Simulation(fc.Plant(), controller)
    assert str(err.value) == message


def test_numpy_arrays_fill_as_sequences():
    """terms, centres and weights given as numpy arrays fill the same struct as tuples do."""
    centres = [(-1.0, 0.0, 1.0), (-0.5, 0.0, 0.5), (-1.0, 1.0)]
    as_tuples = fc.NFN(terms=(3, 3, 2), centres=centres, weights=[0.1] * 18)
    as_arrays = fc.NFN(terms=np.array([3, 3, 2]), centres=[np.array(c) for c in centres], weights=np.full(18, 0.1))
    a = fc.NeuroFuzzyController(nfn=as_tuples).c_config(0.001)
    b = fc.NeuroFuzzyController(nfn=as_arrays).c_config(0.001)
    na, nb = a.neurofuzzy.nfn, b.neurofuzzy.nfn
    for name in ("terms", "input_scale", "centre", "width", "weight"):
        va, vb = getattr(na, name), getattr(nb, name)
        rows = [list(r) for r in va] if ffi.typeof(va).item.kind == "array" else [list(va)]
        assert rows == ([list(r) for r in vb] if ffi.typeof(vb).item.kind == "array" else [list(vb)]), name
    assert list(b.neurofuzzy.nfn.centre[1])[:3] == [-0.5, 0.0, 0.5]


# ----------------------------------------------------------------------------- read: the reverse of fill

READ_BACK = [
    fc.Plant(),
    fc.Plant(friction=fr.LuGre(stiffness=70.0), armature=fc.Armature(mode="voltage"), delay=2, torque_lag=0.0),
    fc.Sensor(kind="encoder", counts_per_rev=4096, noise_std=0.01, seed=9),
    fc.NFN(terms=(2, 3, 2), centres=((-1.0, 1.0), (-1.0, 0.0, 1.0), (-0.5, 0.5)), weights=(0.5,) * 12),
    fc.NeuroFuzzyController(
        nfn=fc.NFN(terms=(1, 2, 3), widths=((0.7,), (1.0, 2.0), (0.5, 0.5, 0.5))), law="sign", rest_samples=4
    ),
    LuGreObserver(model=fr.LuGre(exponent=3.0, stiffness=70.0), gain=0.5, velocity_source="reference"),
    fr.Asymmetric(negative=fr.Stribeck(0.1, 0.2, 0.03, 1.5, 0.02)),
    fr.Table(velocity=(0.0, 0.1, 1.0), torque=(0.5, 0.3, 0.3), viscous=0.01),
    *FRICTIONS,
    *CONTROLLERS,
]


@pytest.mark.parametrize("obj", READ_BACK, ids=lambda o: type(o).__name__)
def test_read_gives_back_what_fill_wrote(obj):
    """read(type, new(obj)) == obj for every class with a table, nested and dotted rows, arrays and enums."""
    assert marshal.read(type(obj), marshal.new(obj, "x"), "x") == obj


@pytest.mark.parametrize("obj", [*CONTROLLERS, *FRICTIONS], ids=lambda o: type(o).__name__)
def test_read_picks_the_class_from_the_c_kind(obj):
    base = fc.Controller if isinstance(obj, fc.Controller) else fr.Friction
    got = marshal.read(base, marshal.new(obj, "x"), "x")
    assert type(got) is type(obj) and got == obj


def test_read_keeps_implicit_defaults_implicit():
    """A field None by default stays None where the C holds what fill writes for None (default layout, no armature)."""
    nfn = marshal.read(fc.NFN, fc.NFN(terms=(3, 3, 2)).c_default())
    assert (nfn.centres, nfn.widths, nfn.weights) == (None, None, None)
    assert marshal.read(fc.Plant, marshal.new(fc.Plant(), "plant")).armature is None
    moved = fc.NFN(terms=(3, 3, 2)).c_default()
    moved.centre[1][2] = 0.9
    assert marshal.read(fc.NFN, moved).centres == ((-1.0, 0.0, 1.0), (-1.0, 0.0, 0.9), (-1.0, 1.0))


def test_read_refuses_what_no_object_holds():
    cfg = marshal.new(fr.Coulomb(coulomb=0.3), "f")
    cfg.positive.breakaway = 0.4  # a Coulomb's level is also its breakaway level
    with pytest.raises(ValueError, match=r"^f\.coulomb: one field fills positive\.coulomb = 0\.3, positive\.br"):
        marshal.read(fr.Coulomb, cfg, "f")
    ctrl = presets.neurofuzzy_controller(1).c_config(0.001)
    ctrl.neurofuzzy.law = 99
    with pytest.raises(ValueError, match=r"^controller\.law: 99 is no learning law"):
        marshal.read(fc.NeuroFuzzyController, ctrl, "controller")
    with pytest.raises(ValueError, match="no PIController holds"):
        marshal.read(fc.PIController, presets.neurofuzzy_controller(1).c_config(0.001), "controller")


def _c_leaves(cdata, prefix=""):
    t = ffi.typeof(cdata)
    for name, f in t.fields:
        value = getattr(cdata, name)
        if f.type.kind == "struct":
            yield from _c_leaves(value, f"{prefix}{name}.")
        elif f.type.kind == "array":
            yield from ((f"{prefix}{name}", i) for i in range(f.type.length) if f.type.item.kind != "array")
            if f.type.item.kind == "array":
                yield from ((f"{prefix}{name}", i, j) for i in range(f.type.length) for j in range(f.type.item.length))
        else:
            yield (f"{prefix}{name}",)


def _slot(cfg, leaf):
    *head, name = leaf[0].split(".")
    for part in head:
        cfg = getattr(cfg, part)
    return (getattr(cfg, name), leaf[1:]) if len(leaf) > 1 else (cfg, name)


def _get_leaf(cfg, leaf):
    owner, key = _slot(cfg, leaf)
    if isinstance(key, str):
        return getattr(owner, key)
    for k in key[:-1]:
        owner = owner[k]
    return owner[key[-1]]


def _set_leaf(cfg, leaf, value):
    owner, key = _slot(cfg, leaf)
    if isinstance(key, str):
        setattr(owner, key, value)
        return
    for k in key[:-1]:
        owner = owner[k]
    owner[key[-1]] = value


def _mutated(value, ctype):
    if ctype.kind == "enum":
        others = sorted(v for v in ctype.elements if v != value and v >= 0)
        return others[0] if others else value
    if isinstance(value, float):
        return value * 1.5 + 0.25 if math.isfinite(value) else 0.75
    return 1 - value if value in (0, 1) else value - 1  # another valid enum value (law, mode) too


def _leaf_type(cfg, leaf):
    t = ffi.typeof(cfg)
    for part in leaf[0].split("."):
        t = dict(t.fields)[part].type
    while t.kind == "array":
        t = t.item
    return t


@pytest.mark.parametrize("seed", [1, 2, 123456789])
def test_every_member_of_the_recommended_config_reads_back(seed):
    """Each member of fc_controller_recommended_config(seed) changed alone survives read and c_config: a C field
    the tables do not carry (a new one without its row) fails here, by name."""
    base = lib.fc_controller_recommended_config(seed)
    skip = {"kind", "period", "neurofuzzy.nfn.terms"}  # the class, c_config's argument, the layout (below)
    skip |= {n for n, f in ffi.typeof("fc_controller_config_t").fields if n == "baseline"}  # another kind's
    lost, checked = [], 0
    for leaf in _c_leaves(base):
        if leaf[0] in skip or leaf[0].split(".")[0] in skip:
            continue
        cfg = ffi.new("fc_controller_config_t *", base)
        t = _leaf_type(cfg[0], leaf)
        _set_leaf(cfg[0], leaf, _mutated(_get_leaf(cfg[0], leaf), t))
        obj = marshal.read(fc.NeuroFuzzyController, cfg, "controller")
        back = obj.c_config(float(cfg.period))
        if not marshal._same(marshal._leaves(back[0]), marshal._leaves(cfg[0])):
            lost.append(leaf)
        checked += 1
    # cells beyond the layout (centre[0][5] with 1 term) are not the object's: fill leaves the default there
    used = [leaf for leaf in lost if not _beyond_layout(base, leaf)]
    assert used == [] and checked > 60


def _beyond_layout(cfg, leaf):
    terms = list(cfg.neurofuzzy.nfn.terms)
    name = leaf[0]
    if name in ("neurofuzzy.nfn.centre", "neurofuzzy.nfn.width"):
        return leaf[2] >= terms[leaf[1]]
    if name == "neurofuzzy.nfn.weight":
        return leaf[1] >= int(np.prod(terms))
    return False


def test_the_default_preset_is_read_through_the_tables():
    """presets.neurofuzzy_controller holds nothing the tables do not: the same object as reading the C config."""
    for seed in (1, 5, 2**32 - 1):
        rec = lib.fc_controller_recommended_config(seed)
        assert presets.neurofuzzy_controller(seed) == marshal.read(fc.Controller, rec, "controller")
        assert presets.neurofuzzy_controller(seed).nni.seed == rec.neurofuzzy.nni.seed


def _slow_new(obj, path, table=None):
    """marshal.new through the checking path alone (every row by _fill_row), for the generated writer to match."""
    table = table or obj.C_TABLE
    cfg = ffi.new(table.ctype + " *", table.default(obj)) if table.default else ffi.new(table.ctype + " *")
    for i in range(len(table.plan)):
        marshal._fill_row(obj, cfg[0], path, table, i)
    return cfg


@pytest.mark.parametrize(
    "obj",
    [
        *READ_BACK,
        fc.PI(kp=4, ki=np.float64(2.0), anti_windup=np.bool_(False)),  # not the fast types: the checking path
        fc.NNI(hidden=np.int64(7), use_bias=1, seed=2**32 - 1),
        fc.Plant(inertia=1, substeps=np.int32(3), delay=1, friction=fr.Coulomb(coulomb=1)),
    ],
    ids=lambda o: type(o).__name__,
)
def test_generated_writer_writes_what_the_checking_path_writes(obj):
    """The straight assignments a table's writer makes for float/int/bool values give the same C struct as the
    checking path (conversions, shapes, nested defaults) row by row, member for member."""
    fast, slow = marshal.new(obj, "x"), _slow_new(obj, "x")
    assert marshal._same(marshal._leaves(fast[0]), marshal._leaves(slow[0]))


def test_generated_writer_still_refuses_out_of_range_integers():
    with pytest.raises(FieldError, match=r"^sensor\.seed: out of the range of the C core's uint32_t"):
        marshal.new(fc.Sensor(seed=2**32), "sensor")
    with pytest.raises(FieldError, match=r"^sensor\.seed: out of the range"):
        marshal.new(fc.Sensor(seed=-1), "sensor")
    with pytest.raises(FieldError, match=r"^plant\.substeps: must be an integer, got 2\.5"):
        marshal.new(fc.Plant(substeps=2.5), "plant")
    with pytest.raises(FieldError, match=r"^pi\.anti_windup: must be True or False, got 2"):
        marshal.new(fc.PI(anti_windup=2), "pi")
