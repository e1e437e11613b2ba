"""The second input audit: entry points mutated as a hurried user or a corrupted file would, each
refused in one line naming the field and the value (or, where the runtime's convention is to go
on, going on with finite numbers). The first audit's cases are in test_input_audit.py.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import fricomp as fc
from fricomp import cli, config, fmu, presets, protocol
from fricomp.marshal import FieldError
from test_input_audit import one_line_refusal, run_cli

# --------------------------------------------------------------------------- a user plant that returns NaN


class _Motor:
    """J dw/dt = -B w + T (explicit Euler, 1 kHz); step ``nan_at`` (and, ``forever``, every later one)
    measures NaN; ``true_velocity``: the plant exposes its state as ``velocity``."""

    def __init__(self, nan_at: int, forever: bool = False):
        self.nan_at, self.forever = nan_at, forever
        self.reset()

    def reset(self):
        self.v, self.k = 0.0, 0

    def step(self, torque):
        self.k += 1
        self.v += 0.001 * (torque - 0.9385 * self.v) / 0.0143
        if self.k == self.nan_at or (self.forever and self.k > self.nan_at):
            return float("nan")
        return self.v


class _MotorWithState(_Motor):
    @property
    def velocity(self):
        return self.v if not (self.forever and self.k >= self.nan_at) else float("nan")


@pytest.mark.parametrize("forever", [False, True])
def test_run_case_on_a_plant_that_measures_nan_names_the_sample(forever):
    """run_case scored NaN metrics silently when the plant's measurement (the scored velocity of a plant
    without a ``velocity``) became NaN mid-run."""
    with pytest.raises(
        FieldError,
        match=r"^plant: step\(torque\) returned a non-finite measurement at sample 500 "
        r"\(t = 0\.5 s\) of the scored run.*got nan$",
    ):
        protocol.run_case(fc.PIController(), _Motor(500, forever), kind="step")


def test_the_phase_before_the_scored_run_is_named():
    with pytest.raises(FieldError, match=r"^plant: .* at sample 300 \(t = 0\.3 s\) of the pre-training run"):
        protocol.run_case(presets.paper_neurofuzzy_controller(1), _Motor(300), kind="sine")
    with pytest.raises(FieldError, match=r"^plant: .* at sample 300 .* of the pre-training run"):
        protocol.pretrained_simulation(presets.paper_neurofuzzy_controller(1), _Motor(300))
    with pytest.raises(FieldError, match=r"^plant: .* at sample 200 .* of the commissioning run"):
        protocol.run_case(presets.neurofuzzy_controller(1), _Motor(200), kind="step")
    with pytest.raises(FieldError, match=r"of the scored run"):
        protocol.compare_with_pi(presets.paper_neurofuzzy_controller, seeds=[1], plant=_Motor(700))


def test_a_nan_measurement_of_a_plant_with_a_true_velocity_is_the_controllers_fault_to_handle():
    """As ControllerRuntime.step: a NaN measurement is a measurement fault (0 N·m, counted), the run goes on
    and the metrics, on the plant's finite velocity, are finite; a NaN true velocity is named."""
    case = protocol.run_case(fc.PIController(), _MotorWithState(500), kind="step")
    assert np.isnan(case.result.measured[500]) and case.result.torque[500] == 0.0
    assert case.metrics["faults"] != 0 and all(np.isfinite(v) for v in case.metrics.values())
    with pytest.raises(FieldError, match=r"^plant\.velocity: is not finite at sample 500 .* scored run.*got nan$"):
        protocol.run_case(fc.PIController(), _MotorWithState(500, forever=True), kind="step")


# --------------------------------------------------------------------------- fricomp fmu


@pytest.mark.parametrize("model, words", [("controller", ["preset", "''"]), ("plant", ["friction", "''"])])
def test_fmu_empty_preset_is_refused_not_the_default(tmp_path, model, words):
    """--preset '' built the default (pi, or the Stribeck plant) as if no preset were given."""
    one_line_refusal(*run_cli("--out", tmp_path / "x.fmu", "fmu", model, "--preset", ""), *words)
    assert not (tmp_path / "x.fmu").exists()


def test_fmu_out_that_is_a_directory_or_under_a_file_is_refused_by_its_name_before_compiling(tmp_path):
    """--out DIR.fmu (an existing directory) compiled the FMU, then failed naming the temporary file."""
    (tmp_path / "d.fmu").mkdir()
    one_line_refusal(*run_cli("--out", tmp_path / "d.fmu", "fmu", "plant"), f"out: {tmp_path / 'd.fmu'} is a directory")
    assert list((tmp_path / "d.fmu").iterdir()) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["d.fmu"]
    (tmp_path / "f.txt").write_text("mine\n")
    one_line_refusal(*run_cli("--out", tmp_path / "f.txt", "fmu", "plant"), f"{tmp_path / 'f.txt'} is not a directory")
    assert (tmp_path / "f.txt").read_text() == "mine\n"


# --------------------------------------------------------------------------- repeated options


@pytest.mark.parametrize(
    "args, words",
    [
        (["fmu", "plant", "--period", "0.001", "--period", "0.002"], ["--period", "given more than once", "0.002"]),
        (["fmu", "controller", "--preset", "pi", "--preset", "neurofuzzy"], ["--preset", "'pi', then 'neurofuzzy'"]),
        (["simulate", "--memory-budget", "1", "--memory-budget", "2", "paper"], ["--memory-budget", "more than once"]),
        (["montecarlo", "--seed", "1", "--seed", "2"], ["--seed", "(1, then 2)"]),
        (["bench", "--workers", "1", "--workers", "2"], ["--workers", "more than once"]),
        (["list", "--out", "a", "--out", "b"], ["--out", "'a', then 'b'"]),
    ],
    ids=lambda v: " ".join(v) if isinstance(v, list) and v and v[0] != "--period" else None,
)
def test_an_option_given_twice_is_refused_not_the_last_one_winning(tmp_path, args, words):
    one_line_refusal(*run_cli("--out", tmp_path / "o", *args), *words)  # a regression writes into tmp_path
    assert list(tmp_path.iterdir()) == []


def test_out_before_and_after_the_subcommand_still_overrides():
    """The documented override: --out after the subcommand wins over the one before it (two levels)."""
    args = cli._build_parser().parse_args(["--out", "a", "-q", "fmu", "plant", "--out", "b.fmu", "-q"])
    assert args.out == "b.fmu" and args.quiet


# --------------------------------------------------------------------------- Python API


def test_simulation_and_runtimes_refuse_a_missing_plant_or_controller():
    """Simulation(plant, None) ran a default PI until run() failed with AttributeError; Simulation(None, c)
    simulated the default plant with sim.plant None; ControllerRuntime(None) was an AttributeError."""
    from fricomp.runtime import ControllerRuntime, PlantLoop, Simulation

    for make, field in (
        (lambda: Simulation(fc.Plant(), None), "controller"),
        (lambda: Simulation(None, fc.PIController()), "plant"),
        (lambda: ControllerRuntime(None), "controller"),
        (lambda: ControllerRuntime("pi"), "controller"),
        (lambda: PlantLoop(lambda t: 0.0, None), "controller"),
    ):
        with pytest.raises(FieldError, match=f"^{field}: must be a"):
            make()
    with pytest.raises(FieldError, match=r"^reference: must be numbers, not None, got None$"):  # "got [nan]"
        Simulation(fc.Plant(), fc.PIController()).run(None)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: fc.reference.step(1.0, None), "period: must be a positive number, got None"),  # numpy's ufunc error
        (lambda: fc.reference.sine("8", 0.001), "duration: must be a positive number, got '8'"),
        (lambda: fc.reference.sine(True, 0.001), "duration: must be a positive number, got True"),
        (lambda: fc.reference.step(1.0, 1e-300), "1e+300 samples, more than 1e+09"),  # numpy's size error
        (lambda: fc.reference.sine(1e308, 0.001), "inf samples, more than 1e+09"),  # OverflowError
        (lambda: protocol.evaluation_reference("sine", "0.001"), "period: must be a positive number, got '0.001'"),
    ],
    ids=["period-None", "duration-text", "duration-bool", "period-tiny", "duration-huge", "protocol"],
)
def test_reference_functions_refuse_what_numpy_failed_on(call, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        call()


def test_metrics_of_no_samples_or_a_step_time_outside_the_run_are_named():
    """res.metrics('step', step_time=nan) and the metrics of a window beyond the run were IndexErrors."""
    res = fc.Simulation(fc.Plant(), fc.PIController()).run(fc.reference.step(0.1, 0.001))
    for t in (float("nan"), 1e9):
        with pytest.raises(ValueError, match=r"^step_time: must be a time within the samples \(up to 0\.099 s\)"):
            res.metrics("step", step_time=t)
    with pytest.raises(ValueError, match="^metrics: the result holds no samples"):
        res.window(1e9).metrics("step")
    with pytest.raises(ValueError, match="^kind: unknown metric set 'bogus'"):
        res.window(1e9).metrics("bogus")
    assert "rise_time" in res.metrics("step", step_time=0.0)


# --------------------------------------------------------------------------- fricomp montecarlo --doc


def test_montecarlo_doc_that_is_not_utf8_or_lacks_the_end_marker_is_refused_before_the_run(tmp_path):
    """--doc with bytes that are not UTF-8 was a UnicodeDecodeError traceback; a file with the begin marker
    but no end marker ran the whole family and then failed with a ValueError traceback."""
    from fricomp import montecarlo

    begin = montecarlo.DOC_BEGIN.format(family="drives")
    cases = {
        "bin.md": (b"\xff\xfe" + begin.encode(), "is not UTF-8 text"),
        "noend.md": ((begin + "\nno end\n").encode(), "has no generated block for family 'drives'"),
    }
    for name, (data, words) in cases.items():
        (tmp_path / name).write_bytes(data)
        out = tmp_path / "out"
        one_line_refusal(
            *run_cli("--out", out, "montecarlo", "--family", "drives", "--doc", tmp_path / name, "--cases", 1), words
        )
        assert not out.exists() and (tmp_path / name).read_bytes() == data
    one_line_refusal(
        *run_cli("--out", tmp_path / "o", "montecarlo", "--family", "drives", "--doc", tmp_path), "not a file"
    )


@pytest.mark.parametrize("extra", [[], ["--family", "drives"]])
def test_montecarlo_cases_beyond_the_maximum_are_refused_before_drawing(tmp_path, extra):
    """--cases 99999999999 drew specifications until the memory ran out (gigabytes in a minute)."""
    one_line_refusal(
        *run_cli("--out", tmp_path, "montecarlo", *extra, "--cases", 99999999999), "--cases: must be <= 100000"
    )
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- reference files


@pytest.mark.parametrize(
    "csv_text, column, message",
    [
        ("w,w\n0,1\n1,2\n", '"w"', 'reference.column: names 2 columns of ref.csv, got "w"'),  # read the first, silently
        (
            "t,w\n0,1\n1,2\n",
            "5",
            "reference.column: beyond the 2 columns of ref.csv, got 5",
        ),  # "not a number ... got ''"
        # a first value that is no number and no name was taken as a header and dropped, silently
        (
            "1..0\n2\n3\n",
            None,
            'reference.file: line 1 of ref.csv: not a number in column 0 (nor a header), got "1..0"',
        ),
        ("\u22121\n2\n", None, "reference.file: line 1 of ref.csv: not a number in column 0 (nor a header)"),
    ],
    ids=["repeated-header", "column-beyond", "bad-first-value", "unicode-minus"],
)
def test_reference_files_that_were_read_silently_wrong_are_refused(tmp_path, csv_text, column, message):
    (tmp_path / "ref.csv").write_text(csv_text, encoding="utf-8")
    extra = f"column = {column}\n" if column else ""
    (tmp_path / "s.toml").write_text(
        f'[reference]\nkind = "array"\nfile = "ref.csv"\n{extra}[simulation]\nperiod = 0.001\n', encoding="utf-8"
    )
    with pytest.raises(config.ConfigError) as err:
        config.load(tmp_path / "s.toml")
    assert str(err.value) == message or str(err.value).startswith(message)
    (tmp_path / "ref.csv").write_text("w\n1\n2\n", encoding="utf-8")  # a header of a name is still a header
    if column is None:
        assert config.load(tmp_path / "s.toml").samples == 2


@pytest.mark.parametrize(
    "build, message",
    [
        (lambda out: fmu.build_controller(out, period="0.001"), "period: must be a number, got '0.001'"),  # float()
        (lambda out: fmu.build_controller(out, period=True), "period: must be a number, got True"),  # 1 s
        (lambda out: fmu.build_controller(out, sets={"pi.kp": True}), "set: pi.kp = True is not a number"),  # kp 1
        (lambda out: fmu.build_controller(out, sets={"pi.anti_windup": 0}), "set: pi.anti_windup = 0 is not a Boolean"),
        (lambda out: fmu.build_controller(out, sets={"dither_seed": 3.5}), "set: dither_seed = 3.5 is not an integer"),
        # a string was iterated by character ("'p' is not NAME=VALUE"), a number was a TypeError
        (lambda out: fmu.build_controller(out, sets="pi.kp=3"), "set: must be a mapping or a list of 'NAME=VALUE'"),
        (lambda out: fmu.build_plant(out, sets=3), "set: must be a mapping or a list of 'NAME=VALUE'"),
        (lambda out: fmu.build_controller(out, ""), "preset: unknown controller preset ''"),  # built pi
        (lambda out: fmu.build_plant(out, sensor="ideal"), "sensor: expected a fricomp Sensor, got str"),  # TypeError
        (lambda out: fmu.build_plant(out, integration_period="1e-3"), "integration_period: must be a number"),
        (lambda out: fmu.build_plant(None), "out: must be a path to a .fmu file, got None"),  # TypeError
    ],
    ids=[
        "period-text",
        "period-bool",
        "set-bool-real",
        "set-int-bool",
        "set-float-int",
        "sets-text",
        "sets-number",
        "preset-empty",
        "sensor-text",
        "integration-period-text",
        "out-none",
    ],
)
def test_fmu_build_arguments_of_the_wrong_type_are_refused_before_compiling(tmp_path, build, message):
    out = tmp_path / "x.fmu"
    with pytest.raises(fmu.FmuError, match="^" + re.escape(message)):
        build(out if "None" not in message else None)
    assert list(tmp_path.iterdir()) == []


class _Returns:
    """A user plant whose step() returns ``out`` and whose ``velocity``/``reset()`` give ``velocity``/``first``."""

    def __init__(self, out=0.0, **attrs):
        self.out = out
        for k, v in attrs.items():
            setattr(self, k, v)

    def step(self, torque):
        return self.out


@pytest.mark.parametrize(
    "plant, message",
    [
        (_Returns(True), "plant: step(torque) must return the measured velocity as one number, got True"),  # 1.0
        (_Returns("0.5"), "plant: step(torque) must return the measured velocity as one number, got '0.5'"),  # 0.5
        (_Returns(velocity="0"), "plant.velocity: must be one number, got '0'"),  # float("0")
        (_Returns(velocity=np.array([0.0])), "plant.velocity: must be one number, got [0.0]"),  # TypeError
        (_Returns(position=True), "plant.position: must be one number, got True"),
    ],
    ids=["step-bool", "step-text", "velocity-text", "velocity-array", "position-bool"],
)
def test_what_a_user_plant_gives_is_a_number_not_a_bool_or_text(plant, message):
    with pytest.raises(FieldError, match="^" + re.escape(message)):
        fc.PlantLoop(plant, fc.PIController()).run([1.0] * 3)


def test_user_plant_reset_and_initial_measurement_are_numbers():
    """reset() returning text was a bare ValueError of float(); initial_measurement='1' was float()ed."""
    plant = _Returns()
    plant.reset = lambda: "x"
    with pytest.raises(FieldError, match=r"^plant: reset\(\) must return the first measurement or None, got 'x'"):
        fc.PlantLoop(plant, fc.PIController()).restart()
    with pytest.raises(FieldError, match="^initial_measurement: must be a number, got '1'"):
        fc.PlantLoop(_Returns(), fc.PIController(), initial_measurement="1")
    loop = fc.PlantLoop(_Returns(np.float64(0.25), velocity=np.float64(0.25)), fc.PIController())
    assert loop.run([1.0] * 3).measured[-1] == 0.25  # numpy scalars are numbers


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: config.load(None), "config: must be a file name or the name of a shipped config, got None"),
        (lambda: config.load(b"paper"), "config: must be a file name or the name of a shipped config"),
        (lambda: config.loads(b"x = 1"), "config: must be TOML text (a str), not bytes"),
        (lambda: config.from_dict([1]), "config: must be a table"),  # ": must be a table" named no key
        (lambda: config.from_dict({"plant": {1: 2}}), "plant: keys must be strings, got the key 1"),  # TypeError
        (lambda: config.load("paper", memory_budget=-1), "memory_budget: must be a positive number of bytes, got -1"),
        (lambda: config.load("paper", memory_budget="1"), "memory_budget: must be a positive number of bytes"),
        (lambda: config.load("paper", memory_budget=float("nan")), "memory_budget: must be a positive number"),
    ],
    ids=[
        "load-None",
        "load-bytes",
        "loads-bytes",
        "from-list",
        "int-key",
        "budget-negative",
        "budget-text",
        "budget-nan",
    ],
)
def test_config_api_arguments_of_the_wrong_type_are_config_errors(call, message):
    with pytest.raises(config.ConfigError, match="^" + re.escape(message)):
        call()
