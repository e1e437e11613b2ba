"""The baseline compensators: each improves on the PI where it should, bad configs are refused."""

import math

import numpy as np
import pytest

import fricomp as fc
from fricomp import presets, protocol
from fricomp.baselines import CoulombFeedforward, FriedlandPark, LuGreObserver, estimate


def _run(controller, friction, kind="sine", sensor=None):
    sensor = sensor if sensor is not None else presets.paper_sensor()
    return protocol.run_case(controller, presets.paper_plant(friction), sensor, kind).metrics


@pytest.mark.parametrize("kind", ["sine", "triangle"])
def test_coulomb_ff_true_level_beats_pi_on_coulomb(kind):
    f = fc.friction.Coulomb(coulomb=0.3)
    pi, ff = _run(fc.PIController(), f, kind), _run(CoulombFeedforward(coulomb=0.3), f, kind)
    assert ff["rms_error"] < 0.8 * pi["rms_error"]
    assert ff["stuck_time_per_crossing"] < 0.5 * pi["stuck_time_per_crossing"]


def test_coulomb_ff_wrong_level_is_worse_than_true_level():
    f = fc.friction.Coulomb(coulomb=0.3)
    right = _run(CoulombFeedforward(coulomb=0.3), f, "triangle")
    low = _run(CoulombFeedforward(coulomb=0.1), f, "triangle")
    assert right["stuck_time_per_crossing"] < low["stuck_time_per_crossing"]


def test_coulomb_ff_measured_sign_also_beats_pi():
    f = fc.friction.Coulomb(coulomb=0.3)
    meas = _run(CoulombFeedforward(coulomb=0.3, sign_source="measured", deadband=0.005), f, "triangle")
    pi = _run(fc.PIController(), f, "triangle")
    assert meas["stuck_time_per_crossing"] < 0.5 * pi["stuck_time_per_crossing"]


def test_lugre_observer_true_parameters_beats_pi_on_lugre():
    f = fc.friction.LuGre()
    pi, obs = _run(fc.PIController(), f, "triangle"), _run(LuGreObserver(model=f), f, "triangle")
    assert obs["rms_error"] < 0.8 * pi["rms_error"]
    assert obs["stuck_time_per_crossing"] < 0.2 * pi["stuck_time_per_crossing"]


def test_lugre_observer_without_injection_matches_oracle():
    """k = 0 with the true parameters and an ideal sensor is the model itself: close to the oracle."""
    f = fc.friction.LuGre()
    obs = _run(LuGreObserver(model=f, gain=0.0), f, "sine", fc.Sensor())
    oracle = _run(fc.OracleController(), f, "sine", fc.Sensor())
    assert obs["rms_error"] == pytest.approx(oracle["rms_error"], rel=0.02)


@pytest.mark.parametrize("level", [0.15, 0.3, 0.45])
def test_friedland_park_estimate_converges_to_coulomb_level(level):
    sim = fc.Simulation(
        presets.paper_plant(fc.friction.Coulomb(coulomb=level)), FriedlandPark(), presets.paper_sensor()
    )
    res = sim.run(fc.reference.sine(8.0, sim.period, 1.0, 0.25))
    assert estimate(sim) == pytest.approx(level, rel=0.05)
    pi = fc.Simulation(
        presets.paper_plant(fc.friction.Coulomb(coulomb=level)), fc.PIController(), presets.paper_sensor()
    ).run(fc.reference.sine(8.0, sim.period, 1.0, 0.25))
    assert res.metrics()["rms_error"] < pi.metrics()["rms_error"]


def test_friedland_park_estimate_is_never_negative_with_encoder():
    sensor = fc.Sensor(kind="encoder", counts_per_rev=4096, noise_std=0.002)
    sim = fc.Simulation(presets.paper_plant(), FriedlandPark(), sensor)
    res = sim.run(fc.reference.sine(4.0, sim.period, 1.0, 0.25))
    assert 0.0 <= estimate(sim) <= 10.0
    assert np.all(np.isfinite(res.torque))


BAD = [
    (CoulombFeedforward(coulomb=-0.1), "FC_ERR_LIMIT"),
    (CoulombFeedforward(coulomb=math.nan), "FC_ERR_NONFINITE"),
    (CoulombFeedforward(deadband=-1.0), "FC_ERR_LIMIT"),
    (LuGreObserver(model=fc.friction.LuGre(coulomb=0.0)), "FC_ERR_FRICTION_PARAM"),
    (LuGreObserver(model=fc.friction.LuGre(stiffness=-1.0)), "FC_ERR_FRICTION_PARAM"),
    (LuGreObserver(gain=-1.0), "FC_ERR_GAIN"),
    (FriedlandPark(gain=0.0), "FC_ERR_GAIN"),
    (FriedlandPark(exponent=-1.0), "FC_ERR_GAIN"),
    (FriedlandPark(inertia=0.0), "FC_ERR_INERTIA"),
    (FriedlandPark(damping=-0.1), "FC_ERR_DAMPING"),
    (FriedlandPark(initial_estimate=20.0), "FC_ERR_LIMIT"),
    (FriedlandPark(velocity_floor=0.0), "FC_ERR_LIMIT"),
    (FriedlandPark(gain=math.inf), "FC_ERR_NONFINITE"),
]


@pytest.mark.parametrize("controller,status", BAD, ids=[f"{c.name}-{s}-{i}" for i, (c, s) in enumerate(BAD)])
def test_bad_configs_are_rejected_by_the_core(controller, status):
    with pytest.raises(fc.CoreError, match=status):
        fc.Simulation(presets.paper_plant(), controller)
    with pytest.raises(fc.CoreError, match=status):
        fc.ControllerRuntime(controller, 0.001)


@pytest.mark.parametrize(
    "controller, message",
    [
        (
            CoulombFeedforward(sign_source="sideways"),
            "controller.sign_source: unknown sign source (reference, measured), got 'sideways'",
        ),
        (
            LuGreObserver(velocity_source="psychic"),
            "controller.velocity_source: unknown velocity source (reference, measured), got 'psychic'",
        ),
        (
            LuGreObserver(model=fc.friction.LuGre(coulomb="0.3")),
            "controller.model.coulomb: must be a number, got '0.3'",
        ),
        (FriedlandPark(dither_seed=2.5), "controller.dither_seed: must be an integer, got 2.5"),
    ],
)
def test_wrong_names_and_types_name_the_field(controller, message):
    for make in (
        lambda: fc.Simulation(presets.paper_plant(), controller),
        lambda: fc.ControllerRuntime(controller, 0.001),
    ):
        with pytest.raises(fc.CoreError) as err:  # a FieldError, which is a CoreError
            make()
        assert str(err.value) == message


@pytest.mark.parametrize("controller", [CoulombFeedforward(), LuGreObserver(), FriedlandPark()], ids=lambda c: c.name)
def test_non_finite_measurement_gives_finite_torque(controller):
    rt = fc.ControllerRuntime(controller, 0.001)
    for meas in [0.0, 1e300, -1e300, math.nan, math.inf, 1.0, 1e-300]:
        assert math.isfinite(rt.step(1.0, meas))


def test_exported_from_package():
    assert fc.CoulombFeedforward is CoulombFeedforward
    assert {"CoulombFeedforward", "LuGreObserver", "FriedlandPark"} <= set(fc.__all__)
