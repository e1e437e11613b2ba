"""Trained parameters carry what commissioning found (issue 7, section 3: loading skips commissioning).

The default controller, ``presets.neurofuzzy_controller(seed)``, commissions itself on a plant of
the drives family; its parameters are saved (format /2) and loaded into a FRESH controller of the
same preset. The loaded one must be the trained one: sample for sample the same torques as the
original after ``restart()`` on the same reference and plant state, and it keeps learning (the
hybrid law needs the identified gain). A /1 file (weights only) loaded the same way gives the
controller as it was before this section existed: the configured PI, gain 0, no learning.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import fricomp as fc
from fricomp import params, presets

P = presets.PERIOD
PLANTS = {
    # light, 3 ms current-loop lag and 2 periods of delay: commissioning retunes the PI (Kp, Ki x 0.71)
    "light-lag3ms-delay2": (
        lambda: fc.Plant(inertia=0.5 * 0.0143, friction=presets.paper_friction(), torque_lag=0.003, delay=2),
        lambda: presets.paper_sensor(1),
    ),
    # the paper's inertia, 3 ms lag, 1 period of delay, a 2^16 counts/rev encoder with noise
    "lag3ms-delay1-encoder": (
        lambda: fc.Plant(friction=presets.paper_friction(), torque_lag=0.003, delay=1),
        lambda: fc.Sensor(kind="encoder", counts_per_rev=2**16, noise_std=0.001, seed=3),
    ),
}
SEED = 2


def _weights(d: dict) -> np.ndarray:
    return np.array(d["nfn"]["weights"])


@pytest.fixture(scope="module", params=sorted(PLANTS))
def trained(request, tmp_path_factory):
    """A controller that commissioned itself (10 s excitation, 20 s learning) and compensates, its file."""
    plant, sensor = PLANTS[request.param]
    sim = fc.Simulation(plant(), presets.neurofuzzy_controller(SEED), sensor(), P)
    sim.run(fc.reference.sine(32.0, P, 1.0, 0.25))
    assert sim.phase == fc.Phase.COMPENSATE, sim.commission_reason
    path = tmp_path_factory.mktemp("params") / f"{request.param}.json"
    sim.save_params(path)
    return request.param, sim, path


def fresh(name: str) -> fc.Simulation:
    plant, sensor = PLANTS[name]
    return fc.Simulation(plant(), presets.neurofuzzy_controller(SEED), sensor(), P)


def test_the_file_holds_what_commissioning_left(trained):
    name, sim, path = trained
    text = json.loads(path.read_text())
    assert text["format"] == params.FORMAT == "fricomp-neurofuzzy-params/2"
    c = text["commissioning"]
    ident = sim.identification
    assert c["plant_gain"] == sim.identified_gain > 0
    cfg = presets.neurofuzzy_controller(SEED).pi
    assert c["pi_kp"] == pytest.approx(cfg.kp * ident["pi_scale"], rel=1e-12)
    assert c["pi_ki"] == pytest.approx(cfg.ki * ident["pi_scale"], rel=1e-12)
    assert c["jacobian_floor"] == sim.jacobian_floor > 0
    assert c["max_velocity_step"] == ident["max_velocity_step"] > 0
    if name.startswith("light"):
        assert ident["pi_scale"] < 1  # the retune this file must carry


def test_loaded_into_a_fresh_controller_it_is_the_trained_one(trained):
    name, sim, path = trained
    loaded = fresh(name)
    loaded.load_params(path)
    assert loaded.phase == fc.Phase.COMPENSATE  # commissioning skipped
    assert loaded.get_params() == params.read(path)
    before = loaded.get_params()
    sim.restart()  # a new run: plant at rest, what was identified and learned kept
    ref = fc.reference.sine(8.0, P, 1.0, 0.25)
    original, again = sim.run(ref), loaded.run(ref)
    np.testing.assert_array_equal(again.torque, original.torque)
    np.testing.assert_array_equal(again.t2, original.t2)
    assert np.any(again.t2 != 0)  # it compensates
    after = loaded.get_params()
    assert np.any(_weights(after) != _weights(before))  # and it keeps learning
    a, b = dict(after["commissioning"]), dict(before["commissioning"])
    assert a.pop("viscous") != b.pop("viscous")  # the viscous feedforward learns too
    assert a == b  # what commissioning left stays


def test_a_runtime_loading_the_file_gives_the_simulations_torques(trained):
    """ControllerRuntime.load_params (rt/, FMU and gym load the same struct): fed a closed loop's
    references and measurements, it commands the torques the Simulation loading the file did."""
    name, _, path = trained
    sim = fresh(name)
    sim.load_params(path)
    res = sim.run(fc.reference.sine(3.0, P, 1.0, 0.25))
    rt = fc.ControllerRuntime(presets.neurofuzzy_controller(SEED), P)
    rt.load_params(path)
    torque = np.array([rt.step(r, m) for r, m in zip(res.reference, res.measured)])
    np.testing.assert_array_equal(torque, res.torque)


def test_a_file_of_format_1_keeps_the_controllers_own_values(trained, tmp_path):
    """What loading meant before format /2: the weights only; the fresh controller runs the configured
    PI and gain 0 (not identified), so the hybrid law never learns: not the controller trained."""
    name, sim, path = trained
    old = tmp_path / "old.json"
    params.write(old, params.without_commissioning(params.read(path)))
    assert json.loads(old.read_text())["format"] == "fricomp-neurofuzzy-params/1"
    loaded = fresh(name)
    own = loaded.get_params()["commissioning"]
    loaded.load_params(old)
    assert loaded.phase == fc.Phase.COMPENSATE
    assert loaded.get_params()["commissioning"] == own
    assert own["plant_gain"] == 0 and own["jacobian_floor"] is None and own["max_velocity_step"] is None
    before = loaded.get_params()
    res = loaded.run(fc.reference.sine(4.0, P, 1.0, 0.25))
    assert np.array_equal(_weights(loaded.get_params()), _weights(before))  # learns nothing
    sim.restart()
    assert not np.array_equal(res.torque, sim.run(fc.reference.sine(4.0, P, 1.0, 0.25)).torque)


def test_reset_and_recommission_go_back_to_the_configuration(trained):
    name, _, path = trained
    loaded = fresh(name)
    own = loaded.get_params()["commissioning"]
    loaded.load_params(path)
    loaded.recommission()
    assert loaded.phase == fc.Phase.EXCITE
    kept = params.read(path)["commissioning"]["viscous"]  # learned, kept as the weights are
    assert loaded.get_params()["commissioning"] == {**own, "viscous": kept}
    loaded.load_params(path)
    loaded.reset()
    assert loaded.get_params()["commissioning"] == own
