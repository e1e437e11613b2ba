"""ControllerRuntime / Simulation expose the controller's state through the C getters; faults are named flags."""

import math

import numpy as np
import pytest

import fricomp as fc
from fricomp import presets
from fricomp._c import lib


def test_fault_flags_are_the_c_constants():
    names = {n[len("FC_FAULT_") :]: getattr(lib, n) for n in dir(lib) if n.startswith("FC_FAULT_")}
    assert {f.name: f.value for f in fc.Fault} == {k: v for k, v in names.items() if v}
    assert fc.Fault.SATURATED | fc.Fault.NONFINITE_INPUT == lib.FC_FAULT_SATURATED | lib.FC_FAULT_NONFINITE_INPUT


def test_runtime_faults_are_named():
    rt = fc.ControllerRuntime(fc.PIController())
    assert rt.faults == fc.Fault(0) and not rt.faults
    rt.step(reference=float("nan"), measured=0.0)
    rt.step(reference=100.0, measured=0.0)  # saturates
    assert fc.Fault.NONFINITE_INPUT in rt.faults and fc.Fault.SATURATED in rt.faults
    assert isinstance(rt.faults, fc.Fault) and int(rt.faults) == lib.fc_controller_faults(rt._controller_ptr())
    rt.clear_faults()
    assert rt.faults == 0


def test_runtime_state_matches_the_simulation_signals():
    ctrl = presets.paper_neurofuzzy_controller(2, jacobian_floor_fraction=None)
    r = fc.reference.sine(1.0, 0.001)
    res = fc.Simulation(fc.Plant(), ctrl).run(r)
    rt = fc.ControllerRuntime(ctrl)
    for k in range(r.size):  # the same controller fed the simulation's measurements
        torque = rt.step(r[k], res.measured[k])
        assert torque == res.torque[k] and rt.torque == torque
        assert (rt.t1, rt.t2, rt.nni_output, rt.jacobian) == (res.t1[k], res.t2[k], res.nni_output[k], res.jacobian[k])
    assert rt.phase == fc.Phase.NONE and rt.commission_reason == fc.CommissionReason.OK
    assert rt.jacobian_floor == ctrl.jacobian_min  # the paper path: what was configured
    assert math.isnan(rt.identified_gain) and rt.identification["valid"] is False


def test_pi_has_no_identifier():
    rt = fc.ControllerRuntime(fc.PIController())
    rt.step(1.0, 0.0)
    assert rt.phase == fc.Phase.NONE and rt.nni_output == 0 and rt.jacobian == 0 and rt.identification is None
    with pytest.raises(fc.CoreError, match="recommission"):
        rt.recommission()


def test_phase_enum_is_the_c_enum():
    assert [p.name for p in fc.Phase] == ["NONE", "EXCITE", "LEARN", "COMPENSATE", "FAILED"]
    assert [p.value for p in fc.Phase] == [getattr(lib, f"FC_PHASE_{p.name}") for p in fc.Phase]
    assert fc.CommissionReason.GAIN_SIGN == lib.FC_COMMISSION_GAIN_SIGN


def test_an_unset_jacobian_floor_is_said_not_silently_ignored(recwarn):
    with pytest.warns(UserWarning, match="jacobian_floor_fraction is applied by fricomp.protocol"):
        fc.ControllerRuntime(presets.paper_neurofuzzy_controller(1))
    recwarn.clear()
    fc.ControllerRuntime(presets.paper_neurofuzzy_controller(1, jacobian_min=0.05))  # a floor is set
    fc.ControllerRuntime(presets.paper_neurofuzzy_controller(1, learn_nfn=False))  # the floor does not matter
    assert not [w for w in recwarn if "jacobian_floor_fraction" in str(w.message)]


def test_the_oracle_takes_its_t2_from_the_loop_not_from_the_controller():
    """The controller does not know the plant: the simulation passes the true friction as a
    feed-forward, a runtime fed the same feed-forward reproduces every torque bit for bit."""
    r = fc.reference.triangle(2.0, 0.001)
    res = fc.Simulation(fc.Plant(friction=fc.friction.Stribeck()), fc.OracleController()).run(r)
    assert np.any(res.t2 != 0)
    rt = fc.ControllerRuntime(fc.OracleController())
    for k in range(r.size):
        t1 = rt.pi_preview(r[k], res.measured[k])
        assert rt.step(r[k], res.measured[k], feedforward=res.t2[k]) == res.torque[k]
        assert rt.t1 == t1 == res.t1[k] and rt.t2 == res.t2[k]
    assert rt.faults & ~fc.Fault.SATURATED == 0


def test_an_oracle_without_a_feedforward_is_refused_not_a_pi():
    rt = fc.ControllerRuntime(fc.OracleController())
    with pytest.raises(ValueError, match="feedforward: the oracle"):
        rt.step(1.0, 0.0)
    assert lib.fc_controller_step(rt._controller_ptr(), 1.0, 0.0) == 0.0  # the C core refuses too
    assert fc.Fault.NO_FEEDFORWARD in rt.faults
    with pytest.raises(ValueError, match="feedforward: only the oracle"):
        fc.ControllerRuntime(fc.PIController()).step(1.0, 0.0, feedforward=0.5)


class _FrictionlessMotor:
    """J dw/dt = -B w + T, explicit Euler; no friction, so exact cancellation adds nothing."""

    def __init__(self):
        self.velocity, self.seen = 0.0, []

    def step(self, torque):
        self.velocity += 0.001 * (torque - 0.9385 * self.velocity) / 0.0143
        return self.velocity

    def oracle_feedforward(self, pi_torque):
        self.seen.append(pi_torque)
        return 0.0


def test_plant_loop_asks_the_plant_for_the_oracle_feedforward():
    r = fc.reference.sine(1.0, 0.001)
    motor = _FrictionlessMotor()
    oracle = fc.PlantLoop(motor, fc.OracleController()).run(r)
    pi = fc.PlantLoop(_FrictionlessMotor(), fc.PIController()).run(r)
    np.testing.assert_array_equal(oracle.torque, pi.torque)  # true friction 0: the oracle is the PI
    np.testing.assert_array_equal(np.array(motor.seen), oracle.t1)  # it saw the PI part of each sample
    with pytest.raises(TypeError, match="controller: the oracle needs the plant's true friction"):
        fc.PlantLoop(lambda torque: 0.0, fc.OracleController())
