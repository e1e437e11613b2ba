"""Inputs an outside checker mutates, each refused in one line that names the field and the value.

The classes of mutation the property tests (test_scenario_mutants, test_params_file) do not
draw: the sweeps' list and seed options, an empty or input-holding --out, FMU parameters given
twice, reference parameters that overflow, repeated output columns, numpy 0-d arrays (accepted
as numbers) and bools (refused) at the Python API, and what a user plant returns.
"""

from __future__ import annotations

import contextlib
import io
import math
from pathlib import Path

import numpy as np
import pytest

import fricomp as fc
from fricomp import cli, config, presets
from fricomp.marshal import FieldError

PAPER = config.CONFIG_DIR / "paper.toml"


def run_cli(*args) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        status = cli.main([str(a) for a in args])
    return status, err.getvalue()


def one_line_refusal(status: int, stderr: str, *words: str) -> None:
    assert status == cli.EXIT_USAGE, stderr
    assert stderr.startswith("fricomp: error: ") and stderr.count("\n") == 1, stderr
    for w in words:
        assert w in stderr, stderr


def short_scenario(tmp_path: Path, extra: str = "", reference: str = 'kind = "step"\namplitude = 1.0') -> Path:
    path = tmp_path / "s.toml"
    path.write_text(f"[reference]\n{reference}\n[simulation]\nduration = 0.05\n{extra}", encoding="utf-8")
    return path


# --------------------------------------------------------------------------- the sweeps' options


@pytest.mark.parametrize(
    "args, words",
    [
        (["--seed", "-1"], ["--seed", "-1"]),  # was a numpy traceback
        (["--family", "drives", "--seed", "-3"], ["--seed", "-3"]),
        (["--controllers", "pi,pi"], ["--controllers", "pi", "more than once"]),  # was a traceback
        (["--sensors", "ideal,ideal"], ["--sensors", "ideal", "more than once"]),
        (["--family", "drives", "--controllers", "pi,neurofuzzy,pi"], ["--controllers", "pi,neurofuzzy,pi"]),
        (["--scheduler", "nosuch"], ["scheduler", "nosuch"]),  # was a traceback (no port)
        (["--scheduler", "bogus://host:1"], ["scheduler", "bogus"]),
        (["--workers", "100000"], ["--workers", "100000"]),  # would fork 100000 processes
    ],
)
def test_sweep_options_are_refused_in_one_line_with_nothing_written(tmp_path, args, words):
    status, err = run_cli("montecarlo", *args, "--cases", "1", "--no-plots", "-q", "--out", tmp_path / "o")
    one_line_refusal(status, err, *words)
    assert not (tmp_path / "o").exists()


def test_a_pool_never_has_more_processes_than_cases(monkeypatch):
    from fricomp import sweep

    sizes = []

    class Pool:
        def __init__(self, max_workers, initializer):
            sizes.append(max_workers)
            raise RuntimeError("stop")

    monkeypatch.setattr(sweep.cf, "ProcessPoolExecutor", Pool)
    with pytest.raises(RuntimeError, match="stop"):
        list(sweep._iter_local(abs, [1, 2, 3], 64))
    assert sizes == [3]


# --------------------------------------------------------------------------- output paths


def test_an_empty_out_is_refused_not_the_current_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, err = run_cli("simulate", short_scenario(tmp_path), "--out", "", "-q")
    one_line_refusal(status, err, "--out", "''")
    assert not (tmp_path / "simulate").exists()


def test_an_output_directory_holding_the_reference_file_is_refused(tmp_path):
    target = tmp_path / "out" / "simulate" / "s"
    target.mkdir(parents=True)
    (target / "ref.csv").write_text("w\n" + "0.5\n" * 50)
    (target / "s.toml").write_text('[reference]\nkind = "array"\nfile = "ref.csv"\n')
    status, err = run_cli("simulate", target / "s.toml", "--out", tmp_path / "out", "-q")
    one_line_refusal(status, err, "--out", "ref.csv")
    assert (target / "ref.csv").read_text() == "w\n" + "0.5\n" * 50  # was deleted with the old result


def test_the_scenario_copy_in_the_output_can_be_run_again(tmp_path):
    status, err = run_cli("simulate", short_scenario(tmp_path), "--out", tmp_path / "out", "-q")
    assert status == 0, err
    again = tmp_path / "out" / "simulate" / "s" / "s.toml"
    status, err = run_cli("simulate", again, "--out", tmp_path / "out", "-q")
    assert status == 0, err
    assert again.exists()


def test_an_fmu_written_over_its_params_file_is_refused(tmp_path):
    rt = fc.ControllerRuntime(presets.neurofuzzy_controller())
    path = tmp_path / "trained.fmu"
    rt.save_params(path)
    before = path.read_bytes()
    status, err = run_cli("fmu", "controller", "--preset", "neurofuzzy", "--params", path, "--out", path, "-q")
    one_line_refusal(status, err, "--params", str(path))
    assert path.read_bytes() == before


@pytest.mark.parametrize(
    "args, words",
    [
        (["controller", "--set", "pi.kp=3", "--set", "pi.kp=4"], ["pi.kp", "more than once", "'4'"]),
        (["controller", "--set", "period=0.01", "--period", "0.002"], ["period", "0.002"]),
        (["plant", "--set", "plant.integration_period=0.01", "--period", "0.002"], ["plant.integration_period"]),
    ],
)
def test_an_fmu_parameter_given_twice_is_refused(tmp_path, args, words):
    status, err = run_cli("fmu", *args, "--out", tmp_path / "x.fmu", "-q")
    one_line_refusal(status, err, *words)
    assert not (tmp_path / "x.fmu").exists()


# --------------------------------------------------------------------------- scenario files


@pytest.mark.parametrize(
    "extra, reference, words",
    [
        ('[output]\ncolumns = ["t", "velocity", "t"]\n', None, ["output.columns[2]", '"t"', "more than once"]),
        ("", 'kind = "sine"\nfrequency = 1e308', ["reference", "frequency = 1e+308", "non-finite"]),
        ("", 'kind = "sine"\namplitude = 1.7e308\noffset = 1.7e308', ["reference", "non-finite"]),
        ("", 'kind = "array"\nfile = ""', ["reference.file", '""']),
        ("", 'kind = "array"\nfile = "r.csv"\ncolumn = -1', ["reference.column", "-1"]),
    ],
)
def test_scenario_values_are_refused_in_one_line(tmp_path, extra, reference, words):
    (tmp_path / "r.csv").write_text("a,b\n1,2\n")
    path = short_scenario(tmp_path, extra, **({"reference": reference} if reference else {}))
    status, err = run_cli("simulate", path, "--out", tmp_path / "o", "-q")  # no numpy warning on stderr either
    one_line_refusal(status, err, *words)
    assert not (tmp_path / "o").exists()


def test_invalid_toml_names_the_file_once(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[plant\ninertia = 1")
    status, err = run_cli("simulate", path, "--out", tmp_path / "o", "-q")
    one_line_refusal(status, err, "invalid TOML")
    assert err.count(str(path)) == 1, err


def test_a_huge_unknown_key_gives_a_short_line(tmp_path):
    path = short_scenario(tmp_path, "[plant]\n" + "k" * 100_000 + " = 1\n")
    status, err = run_cli("simulate", path, "--out", tmp_path / "o", "-q")
    one_line_refusal(status, err, "plant.kkk", "unknown key")
    assert len(err) < 1000


# --------------------------------------------------------------------------- the Python API


def test_numpy_0d_arrays_are_numbers():
    plant = fc.Plant(inertia=np.array(0.02), friction=fc.friction.Stribeck(coulomb=np.array(0.3)))
    sim = fc.Simulation(plant, fc.PIController(), sensor=fc.Sensor(kind="encoder", counts_per_rev=np.array(4096)))
    ref = fc.Simulation(fc.Plant(inertia=0.02, friction=fc.friction.Stribeck(coulomb=0.3)), fc.PIController(),
                        sensor=fc.Sensor(kind="encoder", counts_per_rev=4096))  # fmt: skip
    r = np.ones(50)
    assert np.array_equal(sim.run(r).velocity, ref.run(r).velocity)
    rt = fc.ControllerRuntime(fc.PIController(), period=np.array(0.001))
    assert rt.step(np.array(1.0), np.float32(0.0)) == fc.ControllerRuntime(fc.PIController()).step(1.0, 0.0)
    assert presets.neurofuzzy_controller(seed=np.array(3)) == presets.neurofuzzy_controller(seed=3)


@pytest.mark.parametrize("value", [True, "0.001", None])
@pytest.mark.parametrize("make", ["runtime", "simulation", "loop"])
def test_a_period_that_is_not_a_number_is_refused(make, value):
    build = {
        "runtime": lambda: fc.ControllerRuntime(fc.PIController(), period=value),
        "simulation": lambda: fc.Simulation(fc.Plant(), fc.PIController(), period=value),
        "loop": lambda: fc.PlantLoop(lambda u: 0.0, fc.PIController(), period=value),
    }[make]
    with pytest.raises(FieldError, match=r"^period: must be a number, got "):
        build()


@pytest.mark.parametrize("value", [True, np.bool_(False), "1.0", None, np.array([1.0])])
def test_a_step_sample_that_is_not_a_number_is_refused(value):
    rt = fc.ControllerRuntime(fc.PIController())
    with pytest.raises(FieldError, match=r"^reference: must be a number"):
        rt.step(value, 0.0)
    with pytest.raises(FieldError, match=r"^measured: must be a number"):
        rt.step(0.0, value)


@pytest.mark.parametrize("seed", [True, -1, 2**32, 1.5, "1"])
def test_the_recommended_controllers_seed_is_checked_not_wrapped(seed):
    with pytest.raises(FieldError, match=r"^seed: "):
        presets.neurofuzzy_controller(seed=seed)


@pytest.mark.parametrize(
    "reference, load, where",
    [
        ([], None, "reference: must hold at least one sample"),  # was an IndexError
        ([True, False], None, "reference: must be numbers"),
        (np.ones(3, dtype=complex), None, "reference: must be numbers"),  # was a ComplexWarning, then run
        (["1.0"], None, "reference: must be numbers"),
        (np.ones(10), np.full(10, math.nan), "load: must be a number or a 1-D array of 10 finite values"),
        (np.ones(10), math.inf, "load: "),
        (np.ones(10), np.ones(3), "load: must be a number or a 1-D array of 10"),  # was numpy's broadcast error
    ],
)
def test_simulation_arrays_are_checked(reference, load, where):
    sim = fc.Simulation(fc.Plant(), fc.PIController())
    with pytest.raises(FieldError) as info:
        sim.run(reference, load=load)
    assert str(info.value).startswith(where) and "\n" not in str(info.value)


def test_a_constant_load_is_still_a_number():
    sim = fc.Simulation(fc.Plant(), fc.PIController())
    a = sim.run(np.ones(20), load=0.1)
    sim.reset()
    b = sim.run(np.ones(20), load=np.full(20, 0.1))
    assert np.array_equal(a.velocity, b.velocity)


@pytest.mark.parametrize("returned", [None, np.array([1.0, 2.0]), "fast"])
def test_a_user_plant_that_returns_no_number_is_named(returned):
    loop = fc.PlantLoop(lambda u: returned, fc.PIController())
    with pytest.raises(FieldError, match=r"^plant: step\(torque\) must return the measured velocity"):
        loop.run(np.ones(5))


# --------------------------------------------------------------------------- parameter sets


@pytest.mark.parametrize(
    "name, words",
    [
        (".", "cannot write: is a directory"),  # was IsADirectoryError naming the temporary file
        ("no/such/dir/p.json", "no/such/dir/p.json: cannot write: No such file or directory"),
        ("", "cannot write: the file name is empty"),
        (None, "cannot write: the file name must be a path, got None"),  # was os.stat's TypeError
    ],
)
def test_save_params_names_the_file_it_cannot_write(tmp_path, monkeypatch, name, words):
    monkeypatch.chdir(tmp_path)
    rt = fc.ControllerRuntime(presets.neurofuzzy_controller())
    with pytest.raises(fc.ParamsError) as info:
        rt.save_params(name)
    assert words in str(info.value) and ".tmp" not in str(info.value)
    assert list(tmp_path.iterdir()) == []  # no temporary file left anywhere
    assert list(tmp_path.parent.glob(f"{tmp_path.name}*.tmp")) == []


@pytest.mark.parametrize("name", [None, 3.5])
def test_load_params_of_a_name_that_is_not_a_path_is_a_params_error(name):
    rt = fc.ControllerRuntime(presets.neurofuzzy_controller())
    with pytest.raises(fc.ParamsError, match="cannot open: the file name must be a path"):
        rt.load_params(name)  # was os.open's TypeError


def test_a_parameter_set_holding_numpy_values_loads():
    rt = fc.ControllerRuntime(presets.neurofuzzy_controller())
    d = rt.get_params()
    d["nfn"]["weights"] = np.array(d["nfn"]["weights"]) + 0.25
    d["commissioning"]["pi_kp"] = np.array(3.5)
    d["nni"]["hidden"] = np.int64(d["nni"]["hidden"])
    rt.set_params(d)
    back = rt.get_params()
    assert back["nfn"]["weights"] == d["nfn"]["weights"].tolist() and back["commissioning"]["pi_kp"] == 3.5
    d["nni"]["use_bias"] = np.array([True])  # an array where a boolean belongs is still refused
    with pytest.raises(fc.ParamsError, match=r"^nni.use_bias: "):
        rt.set_params(d)


# --------------------------------------------------------------------------- the Gymnasium environments


BAD_ACTIONS = [None, "x", np.array([True]), np.array([0.1, 0.2]), np.array([math.nan]), [math.inf]]


@pytest.mark.parametrize("action", BAD_ACTIONS)
def test_an_env_action_that_is_not_one_finite_number_is_refused(action):
    from fricomp import gym as fg

    env = fg.FrictionCompensationEnv()
    env.reset(seed=1)
    with pytest.raises(fg.EnvOptionError, match=r"^action: must be"):  # None was NaN, [0.1, 0.2] was 0.1
        env.step(action)
    env.step(np.array([0.1], dtype=np.float32))  # the env still runs
    vec = fg.FrictionCompensationVectorEnv(num_envs=2)
    vec.reset(seed=1)
    with pytest.raises(fg.EnvOptionError, match=r"^action: must be"):
        vec.step(np.array([math.nan, 0.0]))


def test_env_options_are_numbers_and_reset_takes_none():
    from fricomp import gym as fg

    for value in (True, "0.001"):
        with pytest.raises(fg.EnvOptionError, match=r"^period: .* is not a number"):
            fg.FrictionCompensationEnv(period=value)
    with pytest.raises(fg.EnvOptionError, match=r"^options: "):  # was silently ignored
        fg.FrictionCompensationEnv().reset(seed=1, options={"friction": "lugre"})
