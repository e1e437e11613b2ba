"""Scenario files: every rejected input names its key; good files build the right objects."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

import fricomp as fc
from fricomp import config, presets
from fricomp.config import ConfigError
from fricomp.friction import Asymmetric, Coulomb, LuGre, NoFriction, Stribeck, Table
from fricomp.progress import Progress, run_chunked

NAN, INF = math.nan, math.inf

BASE = {
    "plant": {
        "inertia": 0.0143,
        "damping": 0.9385,
        "torque_limit": 10.0,
        "friction": {"model": "stribeck", "coulomb": 0.3, "breakaway": 0.5, "stribeck_velocity": 0.05},
    },
    "sensor": {"kind": "ideal"},
    "controller": {"kind": "pi", "pi": {"kp": 4.0, "ki": 2.0}},
    "reference": {"kind": "step", "amplitude": 1.0},
    "simulation": {"duration": 0.5, "period": 0.001},
}
NEUROFUZZY = {"kind": "neurofuzzy", "nfn": {"terms": [3, 3, 2]}, "nni": {"hidden": 5}}


def build(*changes):
    """BASE with changes applied: (dotted key, value) sets, (dotted key, DELETE) removes."""
    data = copy.deepcopy(BASE)
    for key, value in changes:
        *parents, last = key.split(".")
        node = data
        for p in parents:
            node = node.setdefault(p, {})
        if value is DELETE:
            del node[last]
        else:
            node[last] = copy.deepcopy(value)
    return data


DELETE = object()

# (id, changes, key that must appear in the message)
BAD = [
    # unknown keys, every level
    ("unknown-top", [("bogus", 1)], "bogus"),
    ("unknown-plant", [("plant.inertai", 0.01)], "plant.inertai"),
    ("unknown-friction", [("plant.friction.stiction", 0.4)], "plant.friction.stiction"),
    ("unknown-pi", [("controller.pi.kd", 0.1)], "controller.pi.kd"),
    ("unknown-nni", [("controller", NEUROFUZZY), ("controller.nni.hiden", 5)], "controller.nni.hiden"),
    ("unknown-simulation", [("simulation.dt", 0.001)], "simulation.dt"),
    ("unknown-reference-param", [("reference.frequency", 1.0)], "reference.frequency"),
    (
        "unknown-asymmetric-side",
        [("plant.friction", {"model": "asymmetric", "positive": {"coulom": 0.1}})],
        "plant.friction.positive.coulom",
    ),
    ("unknown-section", [("plot", {"dpi": 100})], "plot"),
    # wrong types
    ("string-as-number", [("plant.inertia", "0.0143")], "plant.inertia"),
    ("bool-as-number", [("plant.damping", True)], "plant.damping"),
    ("bool-as-integer", [("simulation.substeps", True)], "simulation.substeps"),
    ("float-as-integer", [("simulation.substeps", 2.5)], "simulation.substeps"),
    ("int-as-bool", [("controller.pi.anti_windup", 1)], "controller.pi.anti_windup"),
    ("number-as-table", [("plant", 3)], "plant"),
    ("number-as-string", [("reference.kind", 1)], "reference.kind"),
    ("scalar-as-array", [("controller", NEUROFUZZY), ("controller.nfn.terms", 3)], "controller.nfn.terms"),
    (
        "bool-in-array",
        [("controller", NEUROFUZZY), ("controller.nfn.input_scale", [1.0, True, 1.0])],
        "controller.nfn.input_scale[1]",
    ),
    # missing required values
    ("missing-reference-kind", [("reference.kind", DELETE)], "reference.kind"),
    ("missing-reference", [("reference", DELETE)], "reference"),
    ("missing-duration", [("simulation.duration", DELETE)], "simulation.duration"),
    ("missing-friction-model", [("plant.friction.model", DELETE)], "plant.friction.model"),
    ("missing-controller-kind", [("controller.kind", DELETE)], "controller.kind"),
    # time steps and durations
    ("zero-period", [("simulation.period", 0.0)], "simulation.period"),
    ("negative-period", [("simulation.period", -0.001)], "simulation.period"),
    ("zero-rate", [("simulation.period", DELETE), ("simulation.rate_hz", 0)], "simulation.rate_hz"),
    ("period-and-rate", [("simulation.rate_hz", 1000.0)], "simulation.rate_hz"),
    ("zero-duration", [("simulation.duration", 0)], "simulation.duration"),
    ("negative-duration", [("simulation.duration", -1.0)], "simulation.duration"),
    ("duration-below-period", [("simulation.duration", 0.0005)], "simulation.duration"),
    ("huge-sample-count", [("simulation.duration", 1e6), ("simulation.period", 1e-6)], "simulation.duration"),
    ("zero-substeps", [("simulation.substeps", 0)], "simulation.substeps"),
    ("too-many-substeps", [("simulation.substeps", 1001)], "simulation.substeps"),
    # plant
    ("zero-inertia", [("plant.inertia", 0.0)], "plant.inertia"),
    ("negative-inertia", [("plant.inertia", -1.0)], "plant.inertia"),
    ("negative-damping", [("plant.damping", -0.1)], "plant.damping"),
    ("zero-torque-limit", [("plant.torque_limit", 0.0)], "plant.torque_limit"),
    ("negative-inf-torque-limit", [("plant.torque_limit", -INF)], "plant.torque_limit"),
    # NaN and infinity
    ("nan-inertia", [("plant.inertia", NAN)], "plant.inertia"),
    ("nan-amplitude", [("reference.amplitude", NAN)], "reference.amplitude"),
    ("nan-kp", [("controller.pi.kp", NAN)], "controller.pi.kp"),
    ("nan-coulomb", [("plant.friction.coulomb", NAN)], "plant.friction.coulomb"),
    (
        "nan-in-array",
        [("controller", NEUROFUZZY), ("controller.nfn.input_scale", [1.0, NAN, 1.0])],
        "controller.nfn.input_scale[1]",
    ),
    ("nan-load", [("load", {"torque": NAN})], "load.torque"),
    ("nan-in-values", [("reference", {"kind": "array", "values": [0.0, 1.0, NAN]})], "reference.values[2]"),
    ("inf-damping", [("plant.damping", INF)], "plant.damping"),
    ("inf-duration", [("simulation.duration", INF)], "simulation.duration"),
    ("inf-period", [("simulation.period", INF)], "simulation.period"),
    ("inf-frequency", [("reference", {"kind": "sine", "frequency": INF})], "reference.frequency"),
    ("inf-kp", [("controller.pi.kp", INF)], "controller.pi.kp"),
    ("inf-noise", [("sensor.noise_std", INF)], "sensor.noise_std"),
    ("inf-jacobian-min", [("controller", NEUROFUZZY), ("controller.jacobian_min", INF)], "controller.jacobian_min"),
    # unknown names
    ("unknown-friction-model", [("plant.friction.model", "stribek")], "plant.friction.model"),
    ("unknown-controller-kind", [("controller.kind", "pid")], "controller.kind"),
    ("unknown-reference-kind", [("reference.kind", "chirp")], "reference.kind"),
    ("unknown-sensor-kind", [("sensor.kind", "resolver")], "sensor.kind"),
    ("unknown-metric-set", [("output", {"metrics": "bode"})], "output.metrics"),
    ("unknown-column", [("output", {"columns": ["t", "speed"]})], "output.columns[1]"),
    # ranges and consistency
    ("breakaway-below-coulomb", [("plant.friction.breakaway", 0.2)], "plant.friction.breakaway"),
    ("lugre-zero-coulomb", [("plant.friction", {"model": "lugre", "coulomb": 0.0})], "plant.friction.coulomb"),
    (
        "table-not-increasing",
        [("plant.friction", {"model": "table", "velocity": [0.0, 0.2, 0.1], "torque": [0.5, 0.3, 0.3]})],
        "plant.friction.velocity",
    ),
    (
        "table-length-mismatch",
        [("plant.friction", {"model": "table", "velocity": [0.0, 0.2], "torque": [0.5]})],
        "plant.friction.torque",
    ),
    ("negative-gain", [("controller.pi.ki", -2.0)], "controller.pi.ki"),
    ("nfn-for-pi", [("controller.nfn", {"terms": [3, 3, 2]})], "controller.nfn"),
    (
        "neurofuzzy-key-for-oracle",
        [("controller.kind", "oracle"), ("controller.learn_nfn", False)],
        "controller.learn_nfn",
    ),
    ("nfn-terms-length", [("controller", NEUROFUZZY), ("controller.nfn.terms", [3, 3])], "controller.nfn.terms"),
    (
        "nfn-terms-too-many",
        [("controller", NEUROFUZZY), ("controller.nfn.terms", [6, 3, 2])],
        "controller.nfn.terms[0]",
    ),
    (
        "nfn-weights-count",
        [("controller", NEUROFUZZY), ("controller.nfn.weights", [0.0] * 17)],
        "controller.nfn.weights",
    ),
    (
        "nfn-centres-shape",
        [("controller", NEUROFUZZY), ("controller.nfn.centres", [[0.0], [0.0], [0.0]])],
        "controller.nfn.centres[0]",
    ),
    (
        "jacobian-order",
        [("controller", NEUROFUZZY), ("controller.jacobian_min", 1.0), ("controller.jacobian_max", 0.5)],
        "controller.jacobian_min",  # the C core's check names the first of the pair
    ),
    ("negative-seed", [("sensor.seed", -1)], "sensor.seed"),
    ("load-stop-before-start", [("load", {"torque": 0.1, "start": 1.0, "stop": 0.5})], "load.stop"),
    ("negative-step-start", [("reference.start", -1.0)], "reference.start"),
    ("array-values-and-file", [("reference", {"kind": "array", "values": [1.0], "file": "r.csv"})], "reference.values"),
    ("array-empty", [("reference", {"kind": "array", "values": []})], "reference.values"),
    ("array-duration-mismatch", [("reference", {"kind": "array", "values": [1.0] * 10})], "simulation.duration"),
    ("array-file-missing", [("reference", {"kind": "array", "file": "no-such-file.csv"})], "reference.file"),
    ("step-to-zero", [("reference.amplitude", 0.0)], "reference"),
    ("neurofuzzy-column-for-pi", [("output", {"columns": ["t", "jacobian"]})], "output.columns[1]"),
    # the core's own check on a value the scenario does not hold (the default widths, below the floor):
    # the core names the array, config.py the element
    (
        "core-rejects",
        [("controller", NEUROFUZZY), ("controller.nfn.terms", [5, 3, 2]), ("controller.nfn.width_floor", 0.9)],
        "controller.nfn.widths[0][0]",
    ),
]


@pytest.mark.parametrize("changes, key", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_config_names_the_key(changes, key, tmp_path):
    with pytest.raises(ConfigError) as info:
        config.from_dict(build(*changes), base_dir=tmp_path)
    message = str(info.value)
    assert message.startswith(key + ":"), message
    assert info.value.key == key
    assert "\n" not in message


@pytest.mark.parametrize(
    "changes, shown",
    [
        ([("plant.inertia", -1.0)], "got -1.0"),
        ([("plant.inertia", NAN)], "got nan"),
        ([("plant.damping", INF)], "got inf"),
        ([("plant.damping", True)], "got true"),
        ([("plant.friction.model", "stribek")], 'got "stribek"'),
        ([("plant.inertai", 0.01)], "got 0.01"),
    ],
    ids=["negative", "nan", "inf", "bool", "string", "unknown-key"],
)
def test_message_shows_the_offending_value(changes, shown):
    with pytest.raises(ConfigError, match=shown):
        config.from_dict(build(*changes))


def test_message_format():
    with pytest.raises(ConfigError) as info:
        config.from_dict(build(("plant.inertia", -1.0)))
    assert str(info.value) == "plant.inertia: must be > 0, got -1.0"


@pytest.mark.parametrize(
    "text, key",
    [
        ("[plant]\ninertia = nan\n", "plant.inertia"),
        ("[plant]\ndamping = -inf\n", "plant.damping"),
        ("[plant]\ninertia = true\n", "plant.inertia"),
        ('[plant.friction]\nmodel = "coulomb"\ncoulomb = +inf\n', "plant.friction.coulomb"),
    ],
    ids=["nan", "neg-inf", "bool", "pos-inf"],
)
def test_toml_literals_rejected(text, key):
    tail = '[reference]\nkind = "step"\n[simulation]\nduration = 1.0\n'
    with pytest.raises(ConfigError, match=f"^{key}:"):
        config.loads(text + tail)


def test_invalid_toml_is_one_line():
    with pytest.raises(ConfigError) as info:
        config.loads("[plant\ninertia = 1")
    assert "invalid TOML" in str(info.value) and "\n" not in str(info.value)


def test_missing_file_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        config.load(tmp_path / "absent.toml")


# --------------------------------------------------------------------------- good configs


def test_paper_config_is_the_preset():
    s = config.load("paper")
    assert s.plant == presets.paper_plant()
    assert s.controller == fc.PIController(pi=presets.paper_pi())
    assert s.period == presets.PERIOD
    assert s.sensor == fc.Sensor()
    np.testing.assert_array_equal(s.reference, fc.reference.step(10.0, presets.PERIOD, presets.STEP_AMPLITUDE))
    assert s.load is None and s.metrics_kind == "step"


def test_defaults_when_tables_are_omitted():
    s = config.from_dict({"reference": {"kind": "sine"}, "simulation": {"duration": 2.0}})
    assert s.plant == fc.Plant() and s.plant.friction == NoFriction()
    assert isinstance(s.controller, fc.PIController) and s.controller.pi == fc.PI()
    assert s.period == 0.001 and s.samples == 2000 and s.metrics_kind == "sine"


@pytest.mark.parametrize(
    "table, expected",
    [
        ({"model": "none"}, NoFriction()),
        ({"model": "coulomb", "coulomb": 0.2, "viscous": 0.01}, Coulomb(0.2, 0.01)),
        (
            {"model": "stribeck", "coulomb": 0.25, "breakaway": 0.4, "stribeck_velocity": 0.1, "exponent": 1},
            Stribeck(0.25, 0.4, 0.1, 1.0),
        ),
        ({"model": "lugre", "stiffness": 50}, LuGre(stiffness=50.0)),
        (
            {"model": "asymmetric", "negative": {"coulomb": 0.1, "breakaway": 0.2}},
            Asymmetric(negative=Stribeck(0.1, 0.2)),
        ),
        (
            {"model": "table", "velocity": [0, 0.1, 1], "torque": [0.5, 0.3, 0.3]},
            Table((0.0, 0.1, 1.0), (0.5, 0.3, 0.3)),
        ),
    ],
    ids=["none", "coulomb", "stribeck", "lugre", "asymmetric", "table"],
)
def test_friction_models(table, expected):
    assert config.from_dict(build(("plant.friction", table))).plant.friction == expected


def test_neurofuzzy_controller():
    s = config.from_dict(
        build(
            (
                "controller",
                {
                    "kind": "neurofuzzy",
                    "dither": 0.1,
                    "jacobian_min": -INF,
                    "jacobian_max": INF,
                    "learn_nni": False,
                    "pi": {"kp": 3, "output_limit": INF},
                    "nfn": {"terms": [2, 2, 2], "centres": [[-1, 1], [-1, 1], [-1, 1]], "weights": [0.0] * 8},
                    "nni": {"hidden": 7, "seed": 3, "use_bias": True},
                },
            )
        )
    )
    c = s.controller
    assert isinstance(c, fc.NeuroFuzzyController)
    assert c.pi == fc.PI(kp=3.0, output_limit=INF) and c.dither == 0.1 and not c.learn_nni
    assert tuple(c.nfn.terms) == (2, 2, 2) and c.nfn.centres == ((-1.0, 1.0),) * 3
    assert c.nni == fc.NNI(hidden=7, seed=3, use_bias=True)
    assert c.jacobian_min == -INF and c.jacobian_max == INF


def test_oracle_and_sensor_and_rate():
    s = config.from_dict(
        build(
            ("controller", {"kind": "oracle"}),
            ("simulation.period", DELETE),
            ("simulation.rate_hz", 2000),
            ("sensor", {"kind": "encoder", "counts_per_rev": 1024, "noise_std": 0.01, "seed": 9}),
        )
    )
    assert isinstance(s.controller, fc.OracleController)
    assert s.period == 0.0005 and s.samples == 1000
    assert s.sensor == fc.Sensor("encoder", 1024.0, 0.01, 9)


@pytest.mark.parametrize(
    "kind, params, function",
    [
        (
            "sine",
            {"amplitude": 0.5, "frequency": 1.0, "phase": 0.1},
            lambda d, p: fc.reference.sine(d, p, 0.5, 1.0, 0.1),
        ),
        ("sine_step", {"step_time": 0.2}, lambda d, p: fc.reference.sine_step(d, p, step_time=0.2)),
        ("square", {"frequency": 2.0}, lambda d, p: fc.reference.square(d, p, frequency=2.0)),
        ("triangle", {}, lambda d, p: fc.reference.triangle(d, p)),
        ("ramp", {"slope": 2.0, "start": 0.1}, lambda d, p: fc.reference.ramp(d, p, 2.0, 0.1)),
        ("step", {"amplitude": -1.0, "start": 0.1}, lambda d, p: fc.reference.step(d, p, -1.0, 0.1)),
    ],
    ids=["sine", "sine_step", "square", "triangle", "ramp", "step"],
)
def test_reference_kinds(kind, params, function):
    s = config.from_dict(build(("reference", {"kind": kind, **params})))
    np.testing.assert_array_equal(s.reference, function(0.5, 0.001))


def test_array_reference_from_values_and_csv(tmp_path):
    s = config.from_dict(
        build(("reference", {"kind": "array", "values": [0.0, 1.0, 1.0]}), ("simulation.duration", DELETE))
    )
    np.testing.assert_array_equal(s.reference, [0.0, 1.0, 1.0])
    (tmp_path / "ref.csv").write_text("t,w\n0,0.0\n0.001,0.5\n0.002,1.0\n")
    s = config.from_dict(
        build(("reference", {"kind": "array", "file": "ref.csv", "column": "w"}), ("simulation.duration", 0.003)),
        base_dir=tmp_path,
    )
    np.testing.assert_array_equal(s.reference, [0.0, 0.5, 1.0])
    (tmp_path / "one.csv").write_text("0.0\n0.25\n")
    s = config.from_dict(
        build(("reference", {"kind": "array", "file": "one.csv"}), ("simulation.duration", DELETE)), base_dir=tmp_path
    )
    np.testing.assert_array_equal(s.reference, [0.0, 0.25])
    (tmp_path / "bad.csv").write_text("w\n0.0\nfast\n")
    with pytest.raises(ConfigError, match=r"^reference\.file: line 3"):
        config.from_dict(
            build(("reference", {"kind": "array", "file": "bad.csv", "column": "w"}), ("simulation.duration", DELETE)),
            base_dir=tmp_path,
        )


def test_load_window():
    s = config.from_dict(build(("load", {"torque": 0.2, "start": 0.1, "stop": 0.3})))
    t = np.arange(s.samples) * s.period
    np.testing.assert_array_equal(s.load, np.where((t >= 0.1 - 1e-12) & (t < 0.3 - 1e-12), 0.2, 0.0))


@pytest.mark.parametrize("name", sorted(config.shipped_configs()))
def test_every_shipped_config_loads_and_simulates(name):
    s = config.load(name)
    assert s.description
    res = s.run()
    assert res.t.size == s.samples
    assert np.all(np.isfinite(res.velocity))
    m = s.metrics(res)
    assert math.isfinite(m["rms_error"]) and m["faults"] == 0


def test_chunked_run_equals_one_run():
    s = config.load("neurofuzzy-sine")
    whole = s.simulation().run(s.reference[:3000])
    with Progress() as bar:
        parts = run_chunked(s.simulation(), s.reference[:3000], progress=bar, chunk=777)
    assert bar.n == bar.total == 3000
    for k in ("t", "velocity", "torque", "t2", "jacobian", "faults"):
        np.testing.assert_array_equal(getattr(parts, k), getattr(whole, k), err_msg=k)


def test_neurofuzzy_learning_law_keys():
    s = config.from_dict(
        build(
            (
                "controller",
                {
                    "kind": "neurofuzzy",
                    "law": "hybrid",
                    "gain": 0.05,
                    "normalise": 0.5,
                    "rest_gain": 40.0,
                    "rest_samples": 20,
                    "rest_sign_level": 2.0,
                    "low_speed_velocity": 0.1,
                },
            )
        )
    )
    c = s.controller
    assert (c.law, c.gain, c.normalise, c.rest_gain, c.rest_samples, c.rest_sign_level, c.low_speed_velocity) == (
        "hybrid",
        0.05,
        0.5,
        40.0,
        20,
        2.0,
        0.1,
    )
    with pytest.raises(config.ConfigError, match="controller.law"):
        config.from_dict(build(("controller", {"kind": "neurofuzzy", "law": "newton"})))
    with pytest.raises(config.ConfigError, match="controller.rest_gain"):
        config.from_dict(build(("controller", {"kind": "neurofuzzy", "rest_gain": -1.0})))
    with pytest.raises(config.ConfigError, match="controller.law"):
        config.from_dict(build(("controller", {"kind": "pi", "law": "hybrid"})))


# --------------------------------------------------------------------------- the schema (pydantic) and its messages


@pytest.mark.parametrize(
    "changes, message",
    [
        (
            [("plant.inertai", 0.01)],
            "plant.inertai: unknown key (expected one of: armature, damping, delay, friction, inertia, "
            "initial_velocity, torque_lag, torque_limit), got 0.01",
        ),
        (
            [("controller", NEUROFUZZY), ("controller.nfn.terms", [3, 3])],
            "controller.nfn.terms: must have 3 elements, has 2, got [3, 3]",
        ),
        ([("reference.kind", 1)], "reference.kind: must be a string, not an integer, got 1"),
        (
            [("reference.kind", "chirp")],
            "reference.kind: unknown reference kind (expected one of: step, sine, sine_step, square, triangle, "
            'ramp, array), got "chirp"',
        ),
        ([("reference", DELETE)], "reference: missing required table"),
        ([("plant.friction.model", DELETE)], "plant.friction.model: missing required value"),
        ([("plant.friction", 3)], "plant.friction: must be a table, got 3"),
        ([("controller.pi", [])], "controller.pi: must be a table, got []"),
        (
            [("controller.nni", {"hidden": 5})],
            'controller.nni: only for controller.kind = "neurofuzzy", not "pi", got a table {hidden}',
        ),
        ([("simulation.substeps", 2.5)], "simulation.substeps: must be an integer, not a float, got 2.5"),
        ([("sensor.seed", 2**32)], "sensor.seed: out of the range of the C core's uint32_t, got 4294967296"),
        ([("plant.torque_limit", -INF)], "plant.torque_limit: must be finite (or inf, meaning no limit), got -inf"),
        ([("plant.torque_limit", NAN)], "plant.torque_limit: must be finite, got nan"),
        ([("controller.pi.output_limit", 0)], "controller.pi.output_limit: must be > 0, got 0.0"),
        ([("output", {"columns": ["t", 3]})], "output.columns[1]: must be a string, not an integer, got 3"),
        ([("description", ["a"])], 'description: must be a string, not an array, got ["a"]'),
    ],
)
def test_schema_messages(changes, message):
    with pytest.raises(ConfigError) as info:
        config.from_dict(build(*changes))
    assert str(info.value) == message


def test_empty_tables_take_the_dataclass_defaults():
    s = config.from_dict(
        {
            "plant": {"armature": {}},
            "sensor": {},
            "controller": {
                "kind": "neurofuzzy",
                "pi": {},
                "nfn": {},
                "nni": {},
                "commission": {},
                "plausibility": {},
            },
            "reference": {"kind": "step"},
            "simulation": {"duration": 0.1},
            "load": {},
            "output": {},
        }
    )
    assert s.plant == fc.Plant(armature=fc.Armature()) and s.sensor == fc.Sensor()
    assert s.controller == fc.NeuroFuzzyController() and s.pretrain is None
    assert s.output == config.Output() and not s.load.any()
    for name, cls in fc.friction.MODELS.items():
        assert config.from_dict(build(("plant.friction", {"model": name}))).plant.friction == cls()


HOSTILE = [None, True, 0, -1, 2**63, 0.5, -0.0, NAN, INF, -INF, "1.0", "", [], [1.0], [[1.0]], {}, {"x": 1}]


def _leaves(node, path=()):
    for key, value in node.items():
        yield path + (key,)
        if isinstance(value, dict):
            yield from _leaves(value, path + (key,))


@pytest.mark.parametrize("name", sorted(config.shipped_configs()))
def test_every_rejection_is_ours_not_pydantics(name, tmp_path):
    """Every key of a shipped config set to each hostile value: a ConfigError in our words, or a scenario."""
    import tomllib

    base = tomllib.loads(config.shipped_configs()[name].read_text())
    for path in _leaves(base):
        for value in HOSTILE:
            data = copy.deepcopy(base)
            node = data
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = copy.deepcopy(value)
            try:
                config.from_dict(data, base_dir=tmp_path, memory_budget=2**24)
            except ConfigError as err:
                text = str(err)
                assert "\n" not in text and "Input should" not in text and "pydantic" not in text, text
                assert text.startswith(err.key + ":") and err.key.split(".")[0].split("[")[0] in data, text


@pytest.mark.parametrize(
    "changes, message",
    [
        ([("plant.friction.coulomb", 3)], "plant.friction.breakaway: must be >= coulomb (3), got 0.5"),
        (
            [("controller", NEUROFUZZY), ("controller.nfn.terms", [2, 2, 7])],
            "controller.nfn.terms[2]: must be <= 5, got 7",
        ),
        (
            [("controller", NEUROFUZZY), ("controller.nfn.input_scale", [1, 1, -1])],
            "controller.nfn.input_scale[2]: must be > 0, got -1.0",
        ),
        (
            [("controller", NEUROFUZZY), ("controller.nfn.widths", [[1, 1, 0.01], [1, 1, 1], [1, 1]])],
            "controller.nfn.widths[0][2]: must be >= width_floor (0.05), got 0.01",
        ),
        (
            [("controller", NEUROFUZZY), ("controller.jacobian_min", 2), ("controller.jacobian_max", 1)],
            "controller.jacobian_min: must be <= jacobian_max (1), got 2.0",
        ),
        ([("simulation.substeps", 0)], "simulation.substeps: must be >= 1, got 0"),
        ([("plant.delay", -1)], "plant.delay: must be >= 0, got -1"),
        ([("sensor.noise_std", -0.5)], "sensor.noise_std: must be >= 0, got -0.5"),
        (
            [("plant.inertia", 1e-12), ("simulation.period", DELETE), ("simulation.rate_hz", 1000.0)],
            "simulation.rate_hz: too long for the plant integrator with 1000 RK4 sub-steps, got 1000.0",
        ),
    ],
)
def test_the_c_cores_limits_name_the_toml_key(changes, message):
    """The limits are the C core's: its validators name the field, config.py the key (and the element)."""
    with pytest.raises(ConfigError) as info:
        config.from_dict(build(*changes))
    assert str(info.value) == message
