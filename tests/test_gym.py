"""The Gymnasium environments: the checker, seeding, equality with fricomp.Simulation and with
`fricomp bench`'s metrics, the vector environment, options, and the documented example."""

import doctest
import pathlib
import re
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import fricomp as fc  # noqa: E402
import fricomp.gym as fg  # noqa: E402
from fricomp import bench, presets, protocol  # noqa: E402

DOC = pathlib.Path(__file__).resolve().parents[1] / "docs" / "gym.md"


def rollout(env, actions, seed):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, r, term, trunc, info = env.step(np.array([a], np.float32))
        out.append(np.append(obs, [r, info["velocity"]]))
    return out


@pytest.mark.parametrize("env_id", [fg.ENV_ID, fg.TORQUE_ENV_ID])
def test_passes_the_gymnasium_checker(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make(env_id, reference="step")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # advice on unbounded observations / unnormalised actions
        check_env(env.unwrapped)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs) and obs.shape == (len(fg.OBSERVATION),)


def test_seeding_is_reproducible_and_seeds_differ():
    actions = np.random.default_rng(5).uniform(-1, 1, 300)
    a = rollout(fg.FrictionCompensationEnv(reference=("sine", "step"), randomize={"inertia": (0.8, 1.2)}), actions, 7)
    b = rollout(fg.FrictionCompensationEnv(reference=("sine", "step"), randomize={"inertia": (0.8, 1.2)}), actions, 7)
    c = rollout(fg.FrictionCompensationEnv(reference=("sine", "step"), randomize={"inertia": (0.8, 1.2)}), actions, 8)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(np.array_equal(x, y) for x, y in zip(a[1:], c[1:]))


def test_zero_action_is_the_simulation_and_the_action_adds_to_the_pi():
    sensor = presets.paper_sensor(seed=4)
    env = fg.FrictionCompensationEnv(sensor=sensor, reseed_sensor=False, reference="sine")
    ref = protocol.evaluation_reference("sine")[:1500]
    res = fc.Simulation(presets.paper_plant(), fc.PIController(pi=presets.paper_pi()), sensor).run(ref)
    obs, info = env.reset(seed=0)
    w = [info["velocity"]]
    for k in range(ref.size - 1):
        assert obs[1] == np.float32(res.measured[k]) and obs[0] == np.float32(ref[k])
        obs, _, _, _, info = env.step(np.zeros(1, np.float32))
        w.append(info["velocity"])
    assert np.array_equal(np.array(w), res.velocity)
    # an action is added to T1 before the saturation: +0.3 N·m shows in the first torque
    env.reset(seed=0)
    _, _, _, _, info0 = env.step(np.zeros(1, np.float32))
    env.reset(seed=0)
    _, _, _, _, info1 = env.step(np.array([0.3], np.float32))
    assert info1["torque"] == pytest.approx(info0["torque"] + 0.3, abs=1e-6)


def test_whole_torque_mode_is_the_open_loop_plant():
    env = fg.FrictionCompensationEnv(mode="torque", sensor="ideal", reference="step")
    torque = np.where(np.arange(400) < 200, 1.5, -1.5)
    res = fc.Simulation(presets.paper_plant(), fc.PIController()).run_open_loop(torque)
    env.reset(seed=0)
    w = [env.step(np.array([t], np.float32))[4]["velocity"] for t in torque]
    np.testing.assert_allclose(w[:-1], res.velocity[1:], atol=1e-6)  # float32 actions: 1.5 is exact
    assert env.action_space.high[0] == presets.paper_plant().torque_limit


def test_reward_is_the_documented_one():
    env = fg.FrictionCompensationEnv(reference="step", dead_zone_weight=2.0, action_weight=0.5, reward_scale=3.0)
    obs, _ = env.reset(seed=0)
    _, r, _, _, info = env.step(np.array([0.1], np.float32))
    e = 1.0 - info["velocity"]  # the step reference is 1 rad/s from t = 0
    stuck = abs(info["velocity"]) <= 0.01
    assert r == pytest.approx(-3.0 * e * e - 2.0 * stuck - 0.5 * float(np.float32(0.1)) ** 2)


@pytest.mark.parametrize("name", ["pi", "coulomb_ff", "lugre_observer", "neurofuzzy"])
def test_builtin_compensators_score_as_in_fricomp_bench(name):
    m = fg.evaluate_builtin(name, "sine")
    ref = protocol.run_case(
        bench.make_controller(name, 1), presets.paper_plant(), presets.paper_sensor(1), "sine"
    ).metrics
    for key in ("rms_error", "max_error", "iae", "stuck_time_per_crossing", "faults"):
        assert m[key] == pytest.approx(ref[key], rel=1e-12, abs=1e-15), key


def test_builtin_neurofuzzy_at_another_control_period_scores_as_run_case():
    """evaluate_builtin(period=...) prepares the controller at the environment's period (it refused before: its
    controller_from was prepared at 1 ms), so the default's tuned_period applies; at 250 Hz it scores as
    run_case at that period, and better than with the per-sample settings as chosen at 1 kHz."""
    period = 0.004
    m = fg.evaluate_builtin("neurofuzzy", "sine", period=period)
    ctrl = bench.make_controller("neurofuzzy", 1)
    plant, sensor = presets.paper_plant(), presets.paper_sensor(1)
    ref = protocol.run_case(ctrl, plant, sensor, "sine", period=period).metrics
    for key in ("rms_error", "max_error", "stuck_time_per_crossing"):
        assert m[key] == pytest.approx(ref[key], rel=1e-12, abs=1e-15), key
    per_sample = protocol.run_case(ctrl.replace(tuned_period=0.0), plant, sensor, "sine", period=period).metrics
    assert m["rms_error"] < 0.8 * per_sample["rms_error"]  # measured 0.041 against 0.063 rad/s
    with pytest.raises(fg.EnvOptionError, match="period: -1 must be finite and > 0"):
        fg.builtin_controller("neurofuzzy", period=-1)


def test_controller_from_a_prepared_simulation_scores_as_run_case():
    """The paper's (pre-trained) neuro-fuzzy controller, prepared outside the environment."""
    ctrl = presets.paper_neurofuzzy_controller(1)
    plant, sensor = presets.paper_plant(), presets.paper_sensor(1)
    sim, _ = protocol.pretrained_simulation(ctrl, plant, sensor, presets.PERIOD)
    sim.run(protocol.learning_reference("step"))
    sim.restart()
    env = fg.FrictionCompensationEnv(controller_from=sim, sensor=sensor, reseed_sensor=False, reference="step")
    m = fg.evaluate(env)
    ref = protocol.run_case(ctrl, plant, sensor, "step").metrics
    for key in ("rms_error", "overshoot", "steady_state_error", "faults"):
        assert m[key] == pytest.approx(ref[key], rel=1e-12, abs=1e-15), key
    with pytest.raises(fg.EnvOptionError, match="controller_from"):
        fg.FrictionCompensationEnv(controller_from=ctrl)


def test_an_agent_is_scored_like_the_builtins():
    env = fg.FrictionCompensationEnv(reference="step", sensor=presets.paper_sensor(1), reseed_sensor=False)
    pi = fg.evaluate(env)
    ff = fg.evaluate(env, lambda obs: np.array([0.3 * np.sign(obs[0])], np.float32))  # a hand-made Coulomb FF
    assert set(pi) >= {"rms_error", "rise_time", "overshoot", "steady_state_error"}
    assert ff["steady_state_error"] < pi["steady_state_error"]


def test_vector_env_steps_every_plant_in_one_call_and_autoresets():
    ref = protocol.evaluation_reference("sine")[:60]
    venv = gymnasium.make_vec(
        fg.ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", reference=ref, reseed_sensor=False
    )
    single = fg.FrictionCompensationEnv(reference=ref, reseed_sensor=False)
    obs, _ = venv.reset(seed=1)
    s_obs, _ = single.reset(seed=1)
    assert obs.shape == (3, len(fg.OBSERVATION)) and np.array_equal(obs[0], s_obs)
    actions = np.linspace(-0.5, 0.5, 3 * 60).reshape(60, 3, 1).astype(np.float32)
    for k in range(60):
        obs, reward, term, trunc, info = venv.step(actions[k])
        s_obs, s_r, _, s_trunc, _ = single.step(actions[k][0])
        assert np.array_equal(obs[0], s_obs) and reward[0] == pytest.approx(s_r, rel=1e-12)
        assert trunc.tolist() == [s_trunc] * 3
    assert trunc.all()
    obs, reward, term, trunc, _ = venv.step(actions[0])  # NEXT_STEP autoreset: reset obs, reward 0
    assert np.array_equal(obs[0], single.reset(seed=1)[0]) and not trunc.any() and np.all(reward == 0)
    venv.close()


def test_montecarlo_family_draws_a_plant_per_episode():
    env = fg.FrictionCompensationEnv(family="montecarlo", reference="step", randomize={"friction": (0.5, 0.5)})
    _, a = env.reset(seed=1)
    _, b = env.reset(seed=2)
    assert a["plant"].inertia != b["plant"].inertia
    nominal = presets.paper_plant().inertia
    assert 0.7 * nominal <= a["plant"].inertia <= 1.3 * nominal
    assert a["friction_scale"] == 0.5 and a["plant"].friction.coulomb == pytest.approx(0.5 * a["coulomb"])


@pytest.mark.parametrize(
    "options, word",
    [
        ({"mode": "speed"}, "mode"),
        ({"reference": "square"}, "reference"),
        ({"friction": "glue"}, "friction"),
        ({"sensor": "camera"}, "sensor"),
        ({"controller": "oracle"}, "controller"),
        ({"period": 0}, "period"),
        ({"period": float("nan")}, "period"),
        ({"randomize": {"mass": (1, 2)}}, "randomize"),
        ({"randomize": {"inertia": (2, 1)}}, "randomize.inertia"),
        ({"family": "wide"}, "family"),
        ({"dead_zone_weight": -1}, "dead_zone_weight"),
        ({"plant": fc.Plant(inertia=-1.0)}, "plant.inertia: must be > 0 (FC_ERR_INERTIA), got -1.0"),
        ({"controller_params": {"nni": {}}}, "controller_params"),
        ({"load": "heavy"}, "load"),
    ],
)
def test_bad_options_fail_at_construction_in_one_line(options, word):
    with pytest.raises(fg.EnvOptionError) as err:
        fg.FrictionCompensationEnv(**options)
    assert word in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(fg.EnvOptionError, match="num_envs"):
        fg.FrictionCompensationVectorEnv(num_envs=0)


def test_docstring_example_and_the_documented_example_run():
    assert doctest.testmod(fg, optionflags=doctest.ELLIPSIS).failed == 0
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)
    assert blocks, "docs/gym.md has no example"
    for code in blocks:
        exec(compile(code, str(DOC), "exec"), {})


def test_an_action_of_the_wrong_size_and_reset_options_are_refused_in_one_line():
    # an action of 2 values was stepped with its first, one of none raised IndexError; reset options were
    # silently ignored (a reference given there did not change the episode)
    env = fg.FrictionCompensationEnv(reference="step")
    env.reset(seed=1)
    for bad in ([0.0, 1.0], [], "x"):
        with pytest.raises(ValueError, match="^action: ") as err:
            env.step(bad)
        assert "\n" not in str(err.value)
    with pytest.raises(fg.EnvOptionError, match=r"^options: reset\(\) takes none.*reference"):
        env.reset(seed=1, options={"reference": "sine"})
    env.reset(seed=1, options={})  # none given: as before
    with pytest.raises(fg.EnvOptionError, match="^action: must be finite"):  # a NaN action made the reward NaN
        env.step(np.array([np.nan], np.float32))
    obs, *_ = env.step(np.array([0.5], np.float32))  # the episode goes on after a refused action
    assert np.all(np.isfinite(obs))
    venv = fg.FrictionCompensationVectorEnv(num_envs=3)
    with pytest.raises(fg.EnvOptionError, match=r"^options: reset\(\) takes none"):
        venv.reset(seed=1, options={"family": "montecarlo"})
    venv.reset(seed=1)
    with pytest.raises(ValueError, match="^action: must be 3 numbers"):
        venv.step(np.zeros(2))


@pytest.mark.parametrize("mode", ["add", "torque"])
def test_a_huge_finite_action_has_a_finite_reward(mode):
    """An action of 1e308 made the action penalty -inf: it is taken within the action space (the
    torque is the same as with the space's largest action, the plant saturates it)."""
    big = fg.FrictionCompensationEnv(reference="step", sensor="ideal", mode=mode, action_weight=1.0)
    edge = fg.FrictionCompensationEnv(reference="step", sensor="ideal", mode=mode, action_weight=1.0)
    lim = big.action_space.high[0]
    for env in (big, edge):
        env.reset(seed=1)
    for a in (1e308, -1e308, np.finfo(np.float64).max):
        _, r_big, _, _, info_big = big.step(np.array([a]))
        _, r_edge, _, _, info_edge = edge.step(np.array([np.sign(a) * lim]))
        assert np.isfinite(r_big)
        if mode == "torque":  # the same torque: the same reward
            assert info_big["torque"] == info_edge["torque"] and r_big == r_edge
    # inside the space the penalty is a² as before
    inside = fg.FrictionCompensationEnv(reference="step", sensor="ideal", action_weight=2.0)
    none = fg.FrictionCompensationEnv(reference="step", sensor="ideal")
    inside.reset(seed=1), none.reset(seed=1)
    assert inside.step(np.array([3.0]))[1] == pytest.approx(none.step(np.array([3.0]))[1] - 2.0 * 9.0)
    # the vector environment alike, and a reward beyond the float range is saturated, not -inf
    venv = fg.FrictionCompensationVectorEnv(num_envs=2, action_weight=1.0)
    venv.reset(seed=1)
    assert np.all(np.isfinite(venv.step(np.array([1e308, -1e308]))[1]))
    huge = fg.FrictionCompensationEnv(reference="step", reward_scale=1e308)
    huge.reset(seed=1)
    for _ in range(50):
        assert np.isfinite(huge.step(np.array([0.0]))[1])


def test_stepping_past_the_end_or_before_reset_is_a_runtime_error():
    """After the last sample step() raised IndexError from the reference; the vector env stepped
    never-initialised plants before reset() and returned zeros."""
    env = fg.FrictionCompensationEnv(reference=np.array([1.0, 1.0, 1.0]))
    env.reset(seed=1)
    assert [env.step(np.zeros(1))[3] for _ in range(3)] == [False, False, True]
    with pytest.raises(RuntimeError, match=r"^step\(\) after the episode ended \(truncated after 3 steps\)"):
        env.step(np.zeros(1))
    env.reset(seed=1)
    env.step(np.zeros(1))  # a new episode steps again
    venv = fg.FrictionCompensationVectorEnv(num_envs=2)
    with pytest.raises(RuntimeError, match=r"^step\(\) before reset\(\)"):
        venv.step(np.zeros(2))


@pytest.mark.parametrize(
    "seed, message",
    [
        ([1], "seed: a list must hold num_envs = 2 seeds, got 1"),  # IndexError
        ([1, 2, 3], "seed: a list must hold num_envs = 2 seeds, got 3"),  # the third silently dropped
        (-1, "seed: -1 must be an integer >= 0"),  # numpy's "expected non-negative integer"
        ("a", "seed: 'a' must be an integer >= 0"),  # int('a')'s ValueError
        (1.5, "seed: 1.5 must be an integer >= 0"),  # int(1.5) = 1, silently
        ([1, True], "seed: True must be an integer >= 0"),
    ],
)
def test_vector_env_seeds_are_checked(seed, message):
    venv = fg.FrictionCompensationVectorEnv(num_envs=2)
    with pytest.raises(fg.EnvOptionError, match="^" + re.escape(message)):
        venv.reset(seed=seed)
    obs, _ = venv.reset(seed=[np.int64(1), 2])  # numpy integers are integers
    assert obs.shape == (2, 6)


@pytest.mark.parametrize(
    "options, message",
    [
        ({"period": 10.0}, "period: 10.0 gives the 8 s 'sine' reference 1 samples (it needs 2 to 1e+08)"),  # IndexError
        ({"period": 1e-300}, "period: 1e-300 gives the 8 s 'sine' reference 8e+300 samples"),  # numpy's size error
        # a kind drawn only at a later reset: refused at construction too
        ({"reference": ("triangle", "sine"), "period": 6.0}, "period: 6.0 gives the 8 s 'sine' reference 1 samples"),
        ({"reference": np.array([True, False])}, "reference: an array must hold numbers, not bool"),  # read as 1, 0
        ({"reference": np.array([1e308, -1e308])}, "reference: |w_d| must be <= 100000 rad/s"),  # float32 overflow
        ({"reseed_sensor": "no"}, "reseed_sensor: 'no' is not True or False"),  # bool("no") is True
    ],
    ids=["period-10", "period-1e-300", "a-later-kind", "bool-array", "1e308", "reseed-text"],
)
def test_env_options_that_failed_later_or_were_misread_are_refused(options, message):
    with pytest.raises(fg.EnvOptionError, match=re.escape(message)):
        fg.FrictionCompensationEnv(**options)
