"""The FMUs checked with a real importer (FMPy): validation, simulation, a closed loop of the
two FMUs against fricomp.Simulation, FMU state, and bad parameters."""

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,  # noqa: E402
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)
from fmpy.validation import validate_fmu  # noqa: E402

import fricomp as fc  # noqa: E402
from fricomp import fmu, presets, protocol  # noqa: E402
from fricomp import params as params_file  # noqa: E402
from fricomp.cli import main  # noqa: E402

TS = presets.PERIOD
# Both FMUs run the core's own per-sample code in the same order as fc_sim_run, so the
# closed loop reproduces fricomp.Simulation to the last bit; the stated tolerance is that.
MATCH_TOL = 1e-12  # rad/s and N·m


class Instance:
    """An FMU2Slave with a logger that keeps every message."""

    def __init__(self, path, name="fmu", guid=None):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages = []
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.slave = FMU2Slave(
            guid=guid or self.md.guid,
            unzipDirectory=extract(str(path)),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=self.callbacks)

    def _log(self, env, name, status, category, message):
        self.messages.append(message.decode())

    def init(self, **params):
        s = self.slave
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        for k, v in params.items():
            self.set(k, v)
        s.exitInitializationMode()
        return self

    def set(self, name, value):
        if isinstance(value, bool):
            self.slave.setBoolean([self.vr[name]], [value])
        elif isinstance(value, int):
            self.slave.setInteger([self.vr[name]], [value])
        else:
            self.slave.setReal([self.vr[name]], [float(value)])

    def get(self, *names):
        return self.slave.getReal([self.vr[n] for n in names])

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()


def closed_loop(cpath, ppath, reference):
    """The master loop: y(k) -> controller -> T(k) -> plant over [k Ts, (k+1) Ts)."""
    c = Instance(cpath, "controller").init()
    p = Instance(ppath, "plant").init()
    n = reference.size
    w, torque, t2 = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        w[k], y = p.get("velocity", "measured")
        c.slave.setReal([c.vr["reference"], c.vr["measured"]], [reference[k], y])
        c.slave.doStep(k * TS, TS)
        torque[k], t2[k] = c.get("torque", "t2")
        p.slave.setReal([p.vr["torque"]], [torque[k]])
        p.slave.doStep(k * TS, TS)
    c.close()
    p.close()
    return w, torque, t2


def inputs(**columns):
    """FMPy's input signal: every column (one sample per period) against time k Ts."""
    n = len(next(iter(columns.values())))
    dtype = [("time", float)] + [(name, float) for name in columns]
    return np.array(list(zip(np.arange(n) * TS, *columns.values())), dtype=dtype)


def simulate_per_period(path, signal, outputs):
    """FMPy's simulation of the FMU at `path` at one communication step a period, over the samples of `signal`;
    FMPy records the outputs after each step, so row k+1 is the state after input sample k."""
    n = signal.size
    return fmpy.simulate_fmu(
        str(path), stop_time=(n - 1) * TS, step_size=TS, output_interval=TS, input=signal, output=list(outputs)
    )


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    d = tmp_path_factory.mktemp("fmu")
    plant, sensor = presets.paper_plant(), presets.paper_sensor(seed=3)
    ctrl = (getattr(presets, "paper_neurofuzzy_controller", None) or presets.neurofuzzy_controller)(1)
    sim, _ = protocol.pretrained_simulation(ctrl, plant, sensor, TS)
    paths = {
        "plant": fmu.build_plant(d / "plant.fmu", plant, sensor),
        "pi": fmu.build_controller(d / "pi.fmu", "pi"),
        "nf": fmu.build_controller(d / "nf.fmu", sim.controller, params=sim.get_params()),
        "lugre_encoder": fmu.build_plant(
            d / "lugre.fmu", "lugre", sets=["sensor.kind=1", "sensor.counts_per_rev=4096"]
        ),
    }
    return paths, plant, sensor, sim


def test_fmpy_validation_reports_no_problem(built):
    paths = built[0]
    for name, path in paths.items():
        assert validate_fmu(str(path)) == [], name
        md = read_model_description(str(path), validate=True)
        assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    md = read_model_description(str(paths["pi"]))
    assert md.coSimulation.canHandleVariableCommunicationStepSize is False
    assert float(md.defaultExperiment.stepSize) == TS
    units = {v.name: v.unit for v in md.modelVariables}
    assert units["torque"] == "N.m" and units["reference"] == "rad/s" and units["pi.ki"] == "N.m/rad"
    starts = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    assert float(starts["pi.kp"]) == presets.paper_pi().kp and float(starts["period"]) == TS
    md = read_model_description(str(paths["plant"]))
    starts = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    assert float(starts["plant.inertia"]) == presets.paper_plant().inertia
    assert float(starts["friction.breakaway"]) == presets.paper_friction().breakaway


def test_fmpy_simulates_the_plant_as_the_core_does(built):
    paths, plant, sensor, _ = built
    n = 600
    torque = np.where(np.arange(n) < 300, 2.0, -0.4)
    signal = inputs(torque=torque, load=np.zeros(n))
    out = simulate_per_period(paths["plant"], signal, ["velocity", "measured", "friction"])
    ref = fc.Simulation(plant, fc.PIController(), sensor, TS).run_open_loop(torque)
    np.testing.assert_allclose(out["velocity"][1:n], ref.velocity[1:n], rtol=0, atol=MATCH_TOL)
    assert out["velocity"][299] > 1.5  # (2 - F_c) / B = 1.81 rad/s after 20 time constants
    # any communication step works: 2.5 ms steps (3 pieces of 0.83 ms) stay close to the 1 ms run
    coarse = fmpy.simulate_fmu(
        str(paths["plant"]),
        stop_time=0.25,
        step_size=0.0025,
        output_interval=0.0025,
        input=signal[:260],
        output=["velocity"],
    )
    i = np.arange(2, coarse.size, 2)  # every 5 ms, where both runs have a sample
    np.testing.assert_allclose(coarse["velocity"][i], ref.velocity[(i * 5) // 2], atol=2e-3)


def test_fmpy_simulates_the_controller_as_the_runtime_does(built):
    paths = built[0]
    n = 50
    signal = inputs(reference=np.ones(n), measured=np.linspace(0, 0.5, n))
    out = simulate_per_period(paths["pi"], signal, ["torque", "t1"])
    rt = fc.ControllerRuntime(fc.PIController(pi=presets.paper_pi()), TS)
    expected = [rt.step(1.0, m) for m in signal["measured"][: n - 1]]
    np.testing.assert_allclose(out["torque"][1:], expected, atol=MATCH_TOL)


@pytest.mark.parametrize("which", ["pi", "nf"])
def test_closed_loop_of_the_two_fmus_matches_the_simulation(built, which):
    paths, plant, sensor, sim = built
    reference = protocol.evaluation_reference("sine")[:2500]
    w, torque, t2 = closed_loop(paths[which], paths["plant"], reference)
    if which == "pi":
        res = fc.Simulation(plant, fc.PIController(pi=presets.paper_pi()), sensor, TS).run(reference)
    else:
        res = sim.run(reference)  # the pre-trained NF, learning online as in the FMU
        assert np.max(np.abs(res.t2)) > 0.1  # the compensator is really acting
    assert np.max(np.abs(w - res.velocity)) <= MATCH_TOL
    assert np.max(np.abs(torque - res.torque)) <= MATCH_TOL
    assert np.max(np.abs(t2 - res.t2)) <= MATCH_TOL


def test_fmu_state_get_set_and_serialize(built):
    c = Instance(built[0]["nf"], "c").init()
    s = c.slave

    def run(k0, n):
        out = []
        for k in range(k0, k0 + n):
            s.setReal([c.vr["reference"], c.vr["measured"]], [np.sin(k * 0.01), 0.5 * np.sin(k * 0.01 - 0.2)])
            s.doStep(k * TS, TS)
            out.append(c.get("torque")[0])
        return out

    run(0, 200)
    state = s.getFMUstate()
    blob = s.serializeFMUstate(state)
    first = run(200, 200)
    s.setFMUstate(state)
    assert run(200, 200) == first
    restored = s.deSerializeFMUstate(blob)
    s.setFMUstate(restored)
    assert run(200, 200) == first
    s.freeFMUstate(state)
    s.freeFMUstate(restored)
    c.close()


@pytest.mark.parametrize("which", ["nf", "plant"])
def test_a_corrupted_serialized_state_is_refused_not_stepped(built, which):
    # a state holds indices and counters the core trusts: bytes changed after serialisation
    # (here 5 % of the body, with a good header) made the controller FMU's doStep segfault
    c = Instance(built[0][which], "c").init()
    s = c.slave
    blob = np.frombuffer(s.serializeFMUstate(s.getFMUstate()), dtype=np.uint8).copy()
    rng = np.random.default_rng(3)
    hit = rng.random(len(blob)) < 0.05
    hit[:16] = False  # keep the header: the corruption is in the body
    blob[hit] = rng.integers(0, 256, int(hit.sum()), dtype=np.uint8)
    with pytest.raises(FMICallException):
        s.deSerializeFMUstate(blob.tobytes())
    assert any("changed after fmi2SerializeFMUstate" in m for m in c.messages), c.messages
    s.setFMUstate(s.deSerializeFMUstate(s.serializeFMUstate(s.getFMUstate())))  # an intact one still loads
    c.close()


def test_bad_parameters_fail_initialisation_with_a_message_naming_them(built):
    paths = built[0]
    p = Instance(paths["plant"], "p")
    with pytest.raises(FMICallException):
        p.init(**{"plant.inertia": -0.01})
    assert any("plant.inertia" in m and "FC_ERR_INERTIA" in m for m in p.messages), p.messages
    # the C core's validator names the member and its rule (fc_field_rule)
    assert any("plant.inertia = -0.01 rejected by the C core (FC_ERR_INERTIA: must be > 0)" in m for m in p.messages)
    p.slave.freeInstance()

    p = Instance(paths["plant"], "p")
    p.slave.setupExperiment(startTime=0.0)
    p.slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        p.set("friction.coulomb", float("nan"))
    assert any("friction.coulomb" in m and "nan" in m for m in p.messages), p.messages
    p.set("friction.breakaway", 0.1)  # below F_c = 0.3: the core rejects it at exit
    with pytest.raises(FMICallException):
        p.slave.exitInitializationMode()
    assert any("friction.breakaway" in m and "FC_ERR_FRICTION_PARAM" in m for m in p.messages), p.messages
    p.slave.freeInstance()

    c = Instance(paths["pi"], "c")
    with pytest.raises(FMICallException):
        c.init(**{"pi.kp": -4.0})
    assert any("pi.kp" in m for m in c.messages)
    c.slave.freeInstance()

    c = Instance(paths["pi"], "c")
    with pytest.raises(FMICallException):
        c.init(**{"use_trained_params": True})  # none were baked into the PI FMU
    assert any("use_trained_params" in m for m in c.messages)
    c.slave.freeInstance()


def test_controller_refuses_a_wrong_step_a_nonfinite_input_and_late_parameters(built):
    c = Instance(built[0]["pi"], "c").init()
    with pytest.raises(FMICallException):
        c.slave.doStep(0.0, 2 * TS)
    assert any("communicationStepSize" in m and "fixed period" in m for m in c.messages), c.messages
    with pytest.raises(FMICallException):
        c.set("measured", float("inf"))
    assert any("measured" in m and "not a finite number" in m for m in c.messages)
    with pytest.raises(FMICallException):
        c.set("pi.kp", 1.0)
    assert any("pi.kp is a fixed parameter" in m for m in c.messages)
    c.slave.doStep(0.0, TS)  # the instance is still usable
    c.close()


def test_instantiate_refuses_a_wrong_guid(built):
    with pytest.raises(Exception, match="instantiate"):
        Instance(built[0]["pi"], "c", guid="{00000000-0000-0000-0000-000000000000}")


def test_cli_builds_both_fmus_and_rejects_bad_options_in_one_line(tmp_path, capsys):
    out = tmp_path / "c.fmu"
    assert main(["--quiet", "fmu", "controller", "--out", str(out), "--set", "pi.kp=3"]) == 0
    md = read_model_description(str(out))
    assert float(next(v.start for v in md.modelVariables if v.name == "pi.kp")) == 3.0
    assert main(["--quiet", "fmu", "plant", "--out", str(tmp_path), "--preset", "coulomb"]) == 0
    assert validate_fmu(str(tmp_path / "fricomp_plant.fmu")) == []
    capsys.readouterr()
    bad = tmp_path / "bad.fmu"
    for argv, word in (
        (["plant", "--set", "plant.inertia=-1"], "plant.inertia"),
        (["plant", "--set", "plant.inertia=nan"], "plant.inertia"),
        (["controller", "--set", "controller.kind=2"], "oracle"),
        (["controller", "--preset", "nope"], "preset"),
        (["plant", "--set", "sensor.noise=1"], "sensor.noise"),
    ):
        assert main(["fmu", *argv, "--out", str(bad)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and word in err and "Traceback" not in err, err
        assert not bad.exists()


def test_docs_list_every_variable_and_their_example_runs(tmp_path, monkeypatch):
    import pathlib
    import re

    doc = (pathlib.Path(__file__).resolve().parents[1] / "docs" / "fmi.md").read_text()
    variables = fmu.CONTROLLER_VARIABLES + fmu.PLANT_VARIABLES
    listed = re.findall(r"^\| `([^`]+)` \|", doc.split("## Variables")[1], re.M)
    assert listed == [v.name for v in variables]
    # each row as modelDescription.xml says it (the codes of an enum or flag output come from the C core)
    for v in variables:
        row = f"| `{v.name}` | {v.causality} | {fmu._FMI_TYPE[v.type]} | {v.unit} | {v.description} |"
        assert row in doc, row
    fmu.build_plant(tmp_path / "fricomp_plant.fmu")
    monkeypatch.chdir(tmp_path)
    for code in re.findall(r"```python\n(.*?)```", doc, re.S):
        exec(compile(code, "docs/fmi.md", "exec"), {})


def test_self_commissioning_phase_is_an_output(tmp_path):
    path = fmu.build_controller(tmp_path / "sc.fmu", "paper_neurofuzzy", sets=["commission.enable=true"])
    c = Instance(path, "c").init()
    phases = set()
    for k in range(20):
        c.slave.setReal([c.vr["reference"], c.vr["measured"]], [1.0, 0.0])
        c.slave.doStep(k * TS, TS)
        phases.add(c.slave.getInteger([c.vr["phase"]])[0])
    assert phases == {1}  # FC_PHASE_EXCITE: identifying on its own excitation
    c.close()
    c = Instance(built_pi := fmu.build_controller(tmp_path / "pi.fmu", "pi"), "c").init()
    c.slave.doStep(0.0, TS)
    assert c.slave.getInteger([c.vr["phase"]])[0] == 0 and built_pi.exists()
    c.close()


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_fmi_cross_check_rules(tmp_path, built):
    """The FMI cross-check's own checks (FMPy's fmpy.cross_check, used for the Modelica
    Association's fmi-cross-check repository): the vendor-repository layout with an input
    file and a reference result produced by fricomp itself, then the importer's result
    validated against that reference."""
    import csv

    from fmpy.cross_check import validate_result
    from fmpy.cross_check.validate_vendor_repo import read_csv, validate_test_fmu
    from fmpy.util import read_ref_opt_file

    paths, plant, sensor, _ = built
    n = 500
    t = np.arange(n) * TS
    torque = 2.0 * np.sin(2 * np.pi * 2.0 * t)
    ref = fc.Simulation(plant, fc.PIController(), sensor, TS).run_open_loop(torque)
    reference_in = np.where(t < 0.25, 1.0, -0.5)
    rt = fc.ControllerRuntime(fc.PIController(pi=presets.paper_pi()), TS)
    ctrl_torque = [0.0] + [rt.step(r, 0.2) for r in reference_in[:-1]]
    cases = {
        "fricomp_plant": (paths["plant"], {"torque": torque, "load": np.zeros(n)}, {"velocity": ref.velocity}),
        "fricomp_controller": (
            paths["pi"],
            {"reference": reference_in, "measured": np.full(n, 0.2)},
            {"torque": np.array(ctrl_torque)},
        ),
    }
    for name, (path, inputs, outputs) in cases.items():
        d = tmp_path / "fmus" / "2.0" / "cs" / "linux64" / "fricomp" / fc.__version__ / name
        d.mkdir(parents=True)
        (d / f"{name}.fmu").write_bytes(path.read_bytes())
        (d / f"{name}_ref.opt").write_text(f"StartTime,0.0\nStopTime,{(n - 1) * TS!r}\nStepSize,{TS!r}\nRelTol,1e-6\n")
        for suffix, cols in (("_in.csv", inputs), ("_ref.csv", outputs)):
            with open(d / f"{name}{suffix}", "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(["time", *cols])
                w.writerows(np.column_stack([t, *cols.values()]).tolist())
        assert validate_test_fmu(str(d)) == [], name
        opts = read_ref_opt_file(str(d / f"{name}_ref.opt"))
        result = fmpy.simulate_fmu(
            str(d / f"{name}.fmu"),
            stop_time=opts["StopTime"],
            step_size=opts["StepSize"],
            output_interval=opts["StepSize"],
            input=read_csv(str(d / f"{name}_in.csv")),
            output=list(outputs),
        )
        reference = read_csv(str(d / f"{name}_ref.csv"))
        assert validate_result(result, reference, opts["StartTime"], opts["StopTime"]) is None, name
        wrong = reference.copy()
        wrong[list(outputs)[0]] *= -1  # the check can fail (its band is wide: 10 % of the range)
        assert validate_result(result, wrong, opts["StartTime"], opts["StopTime"]) is not None, name


def test_plant_fmu_with_actuator_lag_and_delay_matches_the_core(tmp_path):
    plant = dataclasses_replace(presets.paper_plant(), torque_lag=0.003, delay=2)
    path = fmu.build_plant(tmp_path / "lag.fmu", sets=["plant.torque_lag=0.003", "plant.delay=2"])
    n = 300
    torque = np.where(np.arange(n) < 150, 1.5, -1.0)
    out = simulate_per_period(path, inputs(torque=torque, load=np.zeros(n)), ["velocity", "plant_faults"])
    ref = fc.Simulation(plant, fc.PIController()).run_open_loop(torque)
    np.testing.assert_allclose(out["velocity"][1:n], ref.velocity[1:n], rtol=0, atol=MATCH_TOL)
    assert ref.velocity[2] == 0 and ref.velocity[4] > 0  # the delay is really there
    assert not out["plant_faults"].any()


def dataclasses_replace(obj, **changes):
    import dataclasses

    return dataclasses.replace(obj, **changes)


def test_get_and_set_of_every_type_check_before_they_store(built):
    """The Real, Integer and Boolean accessors: values round-trip, a wrong type, an output, a negative unsigned or a
    non-number is refused with the variable's name, and a refused call stores none of its values."""
    p = Instance(built[0]["plant"], "p")
    s, vr = p.slave, p.vr
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setInteger([vr["sensor.seed"], vr["plant.substeps"]], [7, 12])
    s.setReal([vr["plant.inertia"]], [0.02])
    assert s.getInteger([vr["sensor.seed"], vr["plant.substeps"]]) == [7, 12]
    assert s.getReal([vr["plant.inertia"]]) == [0.02]
    refusals = [
        (lambda: s.setInteger([vr["plant.substeps"], vr["sensor.seed"]], [3, -1]), "sensor.seed = -1", "must be >= 0"),
        (lambda: s.setReal([vr["plant.inertia"], vr["plant.damping"]], [0.5, float("nan")]), "plant.damping", "finite"),
        (lambda: s.setReal([vr["plant.substeps"]], [2.0]), "plant.substeps", "is a Integer variable"),
        (lambda: s.getBoolean([vr["plant.inertia"]]), "plant.inertia", "is a Real variable"),
        (lambda: s.setReal([vr["velocity"]], [1.0]), "velocity", "is an output"),
        (lambda: s.setString([vr["plant.inertia"]], ["x"]), "fmi2SetString", "no String variables"),
    ]
    for call, name, why in refusals:
        with pytest.raises(FMICallException):
            call()
        assert name in p.messages[-1] and why in p.messages[-1], p.messages[-1]
    # the refused calls changed nothing, not even the values before the refused one
    assert s.getInteger([vr["plant.substeps"], vr["sensor.seed"]]) == [12, 7]
    assert s.getReal([vr["plant.inertia"]]) == [0.02]
    s.exitInitializationMode()
    # the status queries: the one kind each answers, a named refusal of the others
    s.doStep(0.0, presets.PERIOD)
    assert s.getRealStatus(2) == pytest.approx(presets.PERIOD)  # fmi2LastSuccessfulTime
    assert s.getBooleanStatus(3) is False  # fmi2Terminated
    for call, why in [
        (lambda: s.getRealStatus(3), "fmi2GetRealStatus: only fmi2LastSuccessfulTime is provided"),
        (lambda: s.getIntegerStatus(2), "fmi2GetIntegerStatus: not provided by this FMU"),
    ]:
        with pytest.raises(FMICallException):
            call()
        assert p.messages[-1] == why
    p.close()


def test_variables_are_named_and_typed_from_the_c_paths():
    """The FMU's names are its interface (importers set them): derived from the C path by the naming rules, they
    must stay what they were; the type and an enum's range come from the C member and the marshalling table."""
    from fricomp._c import lib

    var = {v.name: v for v in fmu.CONTROLLER_VARIABLES + fmu.PLANT_VARIABLES if v.causality == "parameter"}
    expected = {
        "controller.kind": ("cfg.kind", "enum", 0, 5),
        "period": ("cfg.period", "real", 0, None),
        "pi.anti_windup": ("cfg.pi.anti_windup", "bool", None, None),
        "dither_seed": ("cfg.dither_seed", "uint", 0, None),
        "neurofuzzy.nfn.rate_weight": ("cfg.neurofuzzy.nfn.rate_weight", "real", 0, None),
        "commission.enable": ("cfg.neurofuzzy.commission.enable", "bool", None, None),
        "plausibility.max_velocity": ("cfg.neurofuzzy.plausibility.max_velocity", "real", 0, None),
        "lugre.stribeck_velocity": ("cfg.baseline.lugre.stribeck_velocity", "real", 0, None),
        "plant.substeps": ("cfg.substeps", "int", 1, lib.FC_MAX_SUBSTEPS),
        "plant.delay": ("cfg.delay", "int", 0, lib.FC_MAX_DELAY),
        "plant.integration_period": ("integration_period", "real", 0, None),
        "friction.model": ("cfg.friction.model", "enum", 0, lib.FC_FRICTION_TABLE),
        "friction.coulomb": ("cfg.friction.positive.coulomb", "real", 0, None),
        "friction.negative.viscous": ("cfg.friction.negative.viscous", "real", 0, None),
        "friction.dahl_exponent": ("cfg.friction.dahl_exponent", "real", 1, None),
        "sensor.kind": ("sensor_cfg.kind", "enum", 0, 1),
        "sensor.seed": ("sensor_cfg.seed", "uint", 0, None),
    }
    assert {n: (var[n].path, var[n].type, var[n].min, var[n].max) for n in expected} == expected
    assert len({v.name for v in fmu.CONTROLLER_VARIABLES}) == len(fmu.CONTROLLER_VARIABLES)
    assert len({v.name for v in fmu.PLANT_VARIABLES}) == len(fmu.PLANT_VARIABLES)


def test_every_config_parameter_is_a_configuration_field():
    """An FMU parameter of a core config struct is a member the Python configuration fills too (by its table),
    so the FMU exposes nothing the API cannot set; the control period is c_config's argument."""
    from fricomp import marshal
    from fricomp.baselines import LuGreObserver

    classes = {"cfg": fc.Controller}
    for v in fmu.CONTROLLER_VARIABLES:
        if v.causality == "parameter" and v.path.startswith("cfg.") and v.path != "cfg.period":
            assert marshal.row_for(classes["cfg"], v.path[4:]) is not None, v.name
    for v in fmu.PLANT_VARIABLES:
        head, _, member = v.path.partition(".")
        if v.causality == "parameter" and member:
            assert marshal.row_for({"cfg": fc.Plant, "sensor_cfg": fc.Sensor}[head], member) is not None, v.name
    assert marshal.row_for(fc.Controller, "baseline.lugre.stribeck_exponent").attr == "model.exponent"
    assert marshal.row_for(LuGreObserver, "baseline.lugre.gain").attr == "gain"
    assert marshal.row_for(fc.Controller, "neurofuzzy.commission.enable").kind == marshal.BOOL
    assert marshal.row_for(fc.Plant, "friction.negative.stribeck_exponent").attr == "exponent"
    assert marshal.row_for(fc.Controller, "period") is None and marshal.row_for(fc.Plant, "nothing") is None


def test_a_controller_fmu_at_another_rate_and_torque_limit_is_the_runtime(tmp_path):
    """The default controller's FMU built at 100 Hz for a drive with twice the torques (PI gains and limit x 2):
    it initialises from its period and output limit as ControllerRuntime does, so tuned_period and
    tuned_torque_limit rescale its settings there too. Closed loop on a numpy motor (J, B, Coulomb x 2) through
    commissioning into learning: the FMU's torques are the runtime's, and not those of the settings unscaled."""
    import dataclasses

    period, s = 0.01, 2.0
    base = presets.paper_pi()
    pi = dataclasses.replace(base, kp=base.kp * s, ki=base.ki * s, output_limit=base.output_limit * s)
    ctrl = presets.neurofuzzy_controller(1, pi=pi)
    path = fmu.build_controller(tmp_path / "nf100.fmu", ctrl, period=period)
    n = 1300  # 13 s: 10 s of excitation, 3 of learning
    reference = np.sin(2 * np.pi * 0.25 * period * np.arange(n))

    def loop(step):
        w, torque = 0.0, np.empty(n)
        rng = np.random.default_rng(5)
        for k in range(n):
            torque[k] = step(k, reference[k], w + 0.002 * rng.standard_normal())
            accel = (torque[k] - s * 0.9385 * w - s * 0.3 * np.sign(w)) / (s * 0.0143)
            for _ in range(20):  # Euler sub-steps of 0.5 ms
                w_next = w + 0.0005 * accel
                w = 0.0 if w != 0 and np.sign(w_next) != np.sign(w) else w_next
                accel = (torque[k] - s * 0.9385 * w - s * 0.3 * np.sign(w)) / (s * 0.0143)
        return torque

    c = Instance(path, "controller").init()

    def fmu_step(k, r, y):
        c.slave.setReal([c.vr["reference"], c.vr["measured"]], [r, y])
        c.slave.doStep(k * period, period)
        return c.get("torque")[0]

    from_fmu = loop(fmu_step)
    c.close()
    rt = fc.ControllerRuntime(ctrl, period)
    from_runtime = loop(lambda k, r, y: rt.step(r, y))
    assert rt.phase == fc.Phase.LEARN
    np.testing.assert_array_equal(from_fmu, from_runtime)
    for unscaled in (dict(tuned_period=0.0), dict(tuned_torque_limit=0.0)):
        other = fc.ControllerRuntime(ctrl.replace(**unscaled), period)
        assert np.max(np.abs(loop(lambda k, r, y, o=other: o.step(r, y)) - from_runtime)) > 1e-3, unscaled


def test_a_controller_fmu_with_a_commissioned_file_is_the_trained_controller(built, tmp_path):
    """The default controller commissioned on the paper plant (30 s), its /2 file baked into a controller
    FMU: the FMU runs like a fresh Simulation loading the same file, with the identified gain (its hybrid
    law learns on) and the PI and floor the file carries, not the FMU's start values (the same weights
    as a /1 file give other torques)."""
    paths, plant, sensor, _ = built
    ctrl = presets.neurofuzzy_controller(1)
    teacher = fc.Simulation(plant, ctrl, sensor, TS)
    teacher.run(fc.reference.sine(32.0, TS, 1.0, 0.25))
    assert teacher.phase == fc.Phase.COMPENSATE
    trained = teacher.get_params()
    assert trained["commissioning"]["plant_gain"] > 0
    path = fmu.build_controller(tmp_path / "commissioned.fmu", ctrl, params=trained)
    reference = protocol.evaluation_reference("sine")[:2500]
    w, torque, t2 = closed_loop(path, paths["plant"], reference)
    sim = fc.Simulation(plant, ctrl, sensor, TS)
    sim.set_params(trained)
    res = sim.run(reference)
    assert sim.get_params()["nfn"]["weights"] != trained["nfn"]["weights"]  # it learned on
    assert np.max(np.abs(torque - res.torque)) <= MATCH_TOL
    assert np.max(np.abs(t2 - res.t2)) <= MATCH_TOL
    assert np.max(np.abs(w - res.velocity)) <= MATCH_TOL
    sim = fc.Simulation(plant, ctrl, sensor, TS)
    sim.set_params(params_file.without_commissioning(trained))
    assert np.max(np.abs(sim.run(reference).torque - res.torque)) > 1e-3


@pytest.mark.parametrize(
    "build, message",
    [
        (dict(kind="plant", sets=["plant.inertia=-1"]), "plant.inertia: must be > 0 (FC_ERR_INERTIA), got -1.0"),
        (dict(kind="plant", sets=["plant.delay=9"]), "plant.delay: must be <= 8 (FC_ERR_ACTUATOR), got 9"),
        (dict(kind="plant", sets=["sensor.counts_per_rev=0"]), "sensor.counts_per_rev: must be >= 1 (FC_ERR_SENSOR)"),
        (dict(kind="plant", sets=["friction.model=4", "friction.stiffness=1e12"]), "friction.stiffness: too stiff"),
        (
            dict(kind="plant", integration_period=0.0),
            "plant.integration_period: rejected by the C core (FC_ERR_PERIOD)",
        ),
        (dict(kind="plant", plant=fc.Plant(inertia=-2.0)), "plant.inertia: must be > 0 (FC_ERR_INERTIA), got -2.0"),
        (dict(kind="controller", sets=["pi.kp=-1"]), "pi.kp: must be >= 0 (FC_ERR_GAIN), got -1.0"),
        (dict(kind="controller", sets=["period=0"]), "period: must be > 0 (FC_ERR_PERIOD), got 0.0"),
        (dict(kind="controller", period=float("nan")), "period: must be finite (FC_ERR_NONFINITE), got nan"),
        (
            dict(
                kind="controller",
                controller=fc.NeuroFuzzyController(nfn=fc.NFN(widths=((1, 1, 0.01), (1,) * 3, (1, 1)))),
            ),
            "controller.nfn.widths[0][2]: must be >= width_floor (0.05) (FC_ERR_LIMIT), got 0.01",
        ),
        (
            dict(kind="controller", controller="neurofuzzy", sets=["neurofuzzy.nfn.width_floor=5"]),
            "controller.neurofuzzy.nfn.width: must be >= width_floor (FC_ERR_LIMIT) with neurofuzzy.nfn.width_floor = ",
        ),
    ],
)
def test_a_build_the_c_core_refuses_names_the_variable(build, message, tmp_path):
    """Before compiling, the C core's validators check what the FMU would run: the message is the C rule and
    names the FMU variable (or the configuration field the caller gave), nothing is written."""
    out = tmp_path / "bad.fmu"
    kind = build.pop("kind")
    with pytest.raises(fmu.FmuError) as err:
        (fmu.build_plant if kind == "plant" else fmu.build_controller)(out, **build)
    assert str(err.value).startswith(message) and "\n" not in str(err.value)
    assert not out.exists()
