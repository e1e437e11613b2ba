"""The plant's actuator options and divergence reporting at the Python level.

The trajectories themselves are checked against the independent reference in
tests/test_plant_accuracy.py; here: the linear models of Plant.transfer_function /
discrete against the simulated plant, the divergence facts on Result, the TOML keys,
the Monte Carlo and bench options, and the limits the C core owns.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import fricomp as fc
from fricomp import bench, config, montecarlo
from fricomp._c import CoreError, lib

TS = 1e-3


def _open_loop_step(plant: fc.Plant, n: int = 300, level: float = 1.0) -> np.ndarray:
    return fc.Simulation(plant, fc.PIController(), period=TS).run_open_loop(np.full(n, level)).velocity


@pytest.mark.parametrize(
    "plant, tol",
    [
        (fc.Plant(torque_lag=0.004), 1e-12),  # exact fast path: round-off
        (fc.Plant(torque_lag=0.004, delay=3), 1e-12),
        (fc.Plant(armature=fc.Armature()), 1e-7),  # RK4 on the circuit
        (fc.Plant(armature=fc.Armature(mode="voltage"), delay=1), 1e-7),
    ],
    ids=["lag", "lag+delay", "armature-current-pi", "armature-voltage+delay"],
)
def test_discrete_model_matches_the_simulated_linear_plant(plant, tol):
    """Without friction and below the limits the plant is linear: its ZOH model
    (``Plant.discrete``, delay as z^-n) must give the simulated step response."""
    import control

    n = 300
    w = _open_loop_step(plant, n, 1.0 if plant.armature is None or plant.armature.mode != "voltage" else 5.0)
    u = np.full(n, 1.0 if plant.armature is None or plant.armature.mode != "voltage" else 5.0)
    _, y = control.forced_response(plant.discrete(TS), T=np.arange(n) * TS, U=u)
    assert np.max(np.abs(w)) > 0.5
    np.testing.assert_allclose(w, y, rtol=0, atol=tol)


def test_transfer_function_dc_gain_and_order():
    p = fc.Plant(torque_lag=0.002)
    assert p.state_space().nstates == 2
    assert float(p.transfer_function().dcgain()) == pytest.approx(1 / p.damping, rel=1e-9)
    a = fc.Armature()
    # current loop with integral action: i = i_ref in steady state, so the DC gain is 1/B as well
    assert float(fc.Plant(armature=a).transfer_function().dcgain()) == pytest.approx(1 / p.damping, rel=1e-6)
    # voltage drive: w/V = K_t / (R B + K_t K_e)
    g = float(fc.Plant(armature=fc.Armature(mode="voltage")).transfer_function().dcgain())
    assert g == pytest.approx(a.torque_constant / (a.resistance * p.damping + a.torque_constant * a.emf_constant))
    assert fc.Plant().transfer_function().den[0][0].tolist() == [p.inertia, p.damping]  # unchanged ideal model


def test_armature_defaults_are_the_cores():
    c = lib.fc_plant_default_config().armature
    a = fc.Armature()
    for name, field in (
        ("inductance", "inductance"),
        ("resistance", "resistance"),
        ("torque_constant", "torque_constant"),
        ("emf_constant", "emf_constant"),
        ("voltage_limit", "voltage_limit"),
        ("current_kp", "current_kp"),
        ("current_ki", "current_ki"),
    ):
        assert getattr(a, name) == pytest.approx(getattr(c, field), rel=1e-12), name


def test_voltage_limit_bounds_the_current():
    """1 V across 1 Ω at stall gives at most 1 A: 0.5 N·m whatever the torque command."""
    plant = fc.Plant(armature=fc.Armature(voltage_limit=1.0), friction=fc.friction.Coulomb(coulomb=0.6))
    res = fc.Simulation(plant, fc.PIController(), period=TS).run_open_loop(np.full(200, 5.0))
    assert np.all(res.velocity == 0)  # 0.5 N·m never breaks the 0.6 N·m Coulomb friction away
    assert np.max(np.abs(res.friction)) <= 0.5 + 1e-9


def test_a_runaway_is_reported_with_signal_and_time():
    plant = fc.Plant(torque_limit=math.inf, damping=0.0)
    ctrl = fc.PIController(pi=fc.PI(kp=1e3, ki=0.0, output_limit=math.inf))
    sim = fc.Simulation(plant, ctrl, period=TS)
    ok = sim.run(np.zeros(100))
    assert not ok.diverged and ok.divergence_time is None and ok.divergence_sample is None
    res = sim.run(np.full(500, 1e6))  # 1e9 N·m on 14 g·m² with no damping: beyond FC_MAX_SPEED at once
    assert res.diverged and res.plant_faults == lib.FC_PLANT_FAULT_RUNAWAY
    assert res.divergence_signal == "velocity"
    # the first period of this run diverged: the state at t = 0.101 s is the held one
    assert res.divergence_time == pytest.approx(0.101) and res.divergence_sample == 1
    assert res.first_nonfinite() == ("velocity", 1)
    for name in ("velocity", "position", "torque", "friction"):
        assert np.all(np.isfinite(getattr(res, name))), name
    assert np.all(res.velocity[1:] == res.velocity[1])  # held at its last finite state
    assert res.window(0.2, 0.3).diverged
    sim.restart()
    assert not sim.run(np.zeros(10)).diverged


def test_stiff_bristles_are_refused():
    lugre = fc.friction.LuGre(coulomb=0.3, breakaway=0.5, stiffness=1e14)
    with pytest.raises(CoreError, match="FC_ERR_STIFF"):
        fc.Simulation(fc.Plant(friction=lugre), fc.PIController(), period=TS)
    fc.Simulation(fc.Plant(friction=lugre), fc.PIController(), period=1e-7)  # fine at 10 MHz


def _scenario(plant_toml: str):
    return config.loads(plant_toml + '\n[reference]\nkind = "step"\n[simulation]\nduration = 0.5')


def test_toml_keys():
    s = _scenario("[plant]\ntorque_lag = 0.002\ndelay = 2")
    assert s.plant.torque_lag == 0.002 and s.plant.delay == 2 and s.plant.armature is None
    s = _scenario('[plant.armature]\nmode = "voltage"\nvoltage_limit = inf\ninductance = 1e-3')
    assert s.plant.armature == fc.Armature(mode="voltage", voltage_limit=math.inf, inductance=1e-3)
    assert not s.simulation().run(s.reference).diverged


@pytest.mark.parametrize(
    "text, message",
    [
        ("[plant]\ntorque_lag = -0.001", "plant.torque_lag: must be >= 0, got -0.001"),
        ("[plant]\ntorque_lag = nan", "plant.torque_lag: must be finite, got nan"),
        ("[plant]\ndelay = 9", f"plant.delay: must be <= {lib.FC_MAX_DELAY}, got 9"),
        ("[plant]\ndelay = 1.0", "plant.delay: must be an integer, not a float, got 1.0"),
        ('[plant.armature]\nmode = "pwm"', "plant.armature.mode: unknown armature mode"),
        ("[plant.armature]\ntorque_constant = 0.0", "plant.armature.torque_constant: must be > 0, got 0.0"),
        ("[plant.armature]\ncurrent_ki = -1.0", "plant.armature.current_ki: must be >= 0, got -1.0"),
        ("[plant.armature]\nfoo = 1", "plant.armature.foo: unknown key"),
        (
            "[plant]\ntorque_lag = 0.001\n[plant.armature]",
            "plant.torque_lag: must be 0 with the armature circuit, got 0.001",
        ),
        ('[sensor]\nkind = "encoder"\ncounts_per_rev = 1e300', "sensor.counts_per_rev: must be <= 4294967296"),
        (
            '[plant.friction]\nmodel = "lugre"\ncoulomb = 0.3\nbreakaway = 0.5\nstiffness = 1e14',
            "plant.friction.stiffness: too stiff for the plant integrator at this period even with "
            f"{lib.FC_MAX_SUBSTEPS} RK4 sub-steps, got 100000000000000.0",
        ),
    ],
)
def test_toml_rejections_are_one_line(text, message):
    with pytest.raises(config.ConfigError) as err:
        _scenario(text)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_encoder_bound_comes_from_the_core():
    assert lib.FC_MAX_COUNTS_PER_REV == 2**32
    fc.Simulation(fc.Plant(), fc.PIController(), fc.Sensor(kind="encoder", counts_per_rev=2.0**32))
    with pytest.raises(CoreError, match="FC_ERR_SENSOR"):
        fc.Simulation(fc.Plant(), fc.PIController(), fc.Sensor(kind="encoder", counts_per_rev=2.0**33))


def test_montecarlo_actuator_draws():
    base = montecarlo.randomised_case("stribeck", 1, 7)
    drawn = montecarlo.randomised_case("stribeck", 1, 7, max_lag=0.005, max_delay=2)
    assert base["plant"].torque_lag == 0 and base["plant"].delay == 0
    # the rest of the case is the one drawn without the actuator
    assert drawn["plant"].replace(torque_lag=0.0, delay=0) == base["plant"]
    lags = [montecarlo.randomised_case("stribeck", 1, i, max_lag=0.005, max_delay=2)["plant"] for i in range(40)]
    assert all(0 <= p.torque_lag <= 0.005 for p in lags) and {p.delay for p in lags} == {0, 1, 2}
    specs = montecarlo.montecarlo_specs(2, 1, ("pi",), max_lag=0.005, max_delay=2)
    assert all("/max_lag0.005/max_delay2/" in s["id"] for s in specs)
    assert montecarlo.montecarlo_specs(2, 1, ("pi",))[0]["id"] == "mc/pi/stribeck/sine/ideal/s1/0"


def test_bench_plant_variant():
    specs = bench.bench_specs(("pi",), ("stribeck",), ("sine",), torque_lag=0.002, delay=1)
    assert specs[0]["id"] == "pi/stribeck/sine/s1/lag0.002/delay1"
    assert bench.bench_specs(("pi",), ("stribeck",), ("sine",))[0]["id"] == "pi/stribeck/sine/s1"
    case = bench._run_spec(specs[0], keep_signals=False)
    assert case.metrics["rms_error"] > 0
