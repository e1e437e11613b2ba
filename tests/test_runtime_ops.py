"""ControllerRuntime / Simulation expose the controller's state through the C getters; faults are named flags."""

import math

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
