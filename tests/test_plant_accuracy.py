"""The C core's plant against an independent high-accuracy reference.

For every friction model the C core (through ``fricomp.Simulation``, RK4 with the
default 10 sub-steps per 1 ms period, stick/slip decided at located zero
crossings) is compared with ``tests/plant_reference.py``: the same equations
written out again and integrated by scipy's DOP853 at rtol 1e-10 / atol 1e-12,
restarted every period (ZOH), stiction models piecewise with a terminal event at
w = 0 and the stick/slip decision taken in the test.

Open-loop torque profile (3.5 s): 0.55 sin(2π·1 t) + 0.35 sin(2π·9 t) for 3 s,
which makes the shaft stick and slip repeatedly (18-30 stops) with reversals and
zero crossings of the torque, then a ±1.5 N·m square wave at 4 Hz whose reversals
carry w through zero without sticking. Closed loop: the paper's PI (Kp = 4,
Ki = 2) on a 1 rad/s, 0.5 Hz sine for 4 s.

Measured max |w_C - w_ref| [rad/s] (double build, substeps = 10; regenerate with
``python tests/test_plant_accuracy.py``), and the tolerance asserted:

=========== ============ ============ ========== =================================
model       open loop    closed (PI)  tolerance  limited by
=========== ============ ============ ========== =================================
none        1.8e-11      --           1e-9       RK4, h^4
coulomb     2.1e-11      1.6e-13      1e-9       RK4, h^4
stribeck    1.9e-08      2.4e-11      2e-7       RK4 near w = 0 (negative slope)
asymmetric  3.5e-08      6.6e-11      3e-7       |w/w_s|^1.5 not smooth at w = 0
lugre       5.9e-07      1.6e-08      5e-6       |w| kink at w = 0 (order ~2)
dahl        9.4e-07      --           5e-6       |w| kink at w = 0 (order ~2)
dahl-alpha2 1.9e-06      --           1e-5       |w| kink at w = 0 (order ~2)
tanh        1.1e-08      --           1e-7       RK4, h^4
table       1.9e-06      4.4e-07      1e-5       RK4 across the table's kinks
=========== ============ ============ ========== =================================

The reference itself is good to about 1e-10 rad/s (rtol 1e-10 and 1e-12 runs agree
to 1.4e-10 for Stribeck, 6e-10 for the table). The set of samples at which the
shaft is stuck (w exactly 0) must be identical in both, which checks every
stick/slip decision. Position errors are recorded too and asserted with the same
numbers (they are 10-100x smaller).
"""

from __future__ import annotations

import functools
import sys

import numpy as np
import pytest

import fricomp as fc
import plant_reference as R
from fricomp import friction as F
from fricomp._c import lib

if lib.fc_real_size() != 8:  # pragma: no cover - the package is built in double
    pytest.skip("tolerances are for the double build; the float build is tested in tests/c", allow_module_level=True)

TS = 1e-3
SUBSTEPS = 10


def _torque_profile() -> np.ndarray:
    t = np.arange(3500) * TS
    stick_slip = 0.55 * np.sin(2 * np.pi * 1.0 * t) + 0.35 * np.sin(2 * np.pi * 9.0 * t)
    # phase offset so the square wave never sits exactly on a sample's sign change
    square = 1.5 * np.sign(np.sin(2 * np.pi * 4.0 * (t - 3.0) + 1e-9))
    return np.where(t < 3.0, stick_slip, square)


TORQUE = _torque_profile()
SINE_REFERENCE = np.sin(2 * np.pi * 0.5 * np.arange(4000) * TS)

ASYM_NEG = dict(coulomb=0.2, breakaway=0.35, stribeck_velocity=0.08, exponent=1.5, viscous=0.02)
TABLE_V, TABLE_T = (0.0, 0.05, 0.2, 1.0), (0.5, 0.35, 0.3, 0.3)

# (C model, the same numbers for the reference, velocity tolerance [rad/s])
CASES = {
    "none": (F.NoFriction(), R.RefModel("none"), 1e-9),
    "coulomb": (F.Coulomb(coulomb=0.3, viscous=0.1), R.RefModel("coulomb", R.Side(coulomb=0.3, viscous=0.1)), 1e-9),
    "stribeck": (
        F.Stribeck(coulomb=0.3, breakaway=0.5, stribeck_velocity=0.05, exponent=2.0, viscous=0.05),
        R.RefModel("stribeck", R.Side(0.3, 0.5, 0.05, 2.0, 0.05)),
        2e-7,
    ),
    "asymmetric": (
        F.Asymmetric(positive=F.Stribeck(0.3, 0.5, 0.05), negative=F.Stribeck(**ASYM_NEG)),
        R.RefModel("asymmetric", R.Side(0.3, 0.5, 0.05), R.Side(**ASYM_NEG)),
        3e-7,
    ),
    "lugre": (
        F.LuGre(coulomb=0.3, breakaway=0.5, stribeck_velocity=0.05, stiffness=100.0, damping=0.3),
        R.RefModel("lugre", R.Side(0.3, 0.5, 0.05), stiffness=100.0, damping=0.3),
        5e-6,
    ),
    "dahl": (
        F.Dahl(coulomb=0.3, stiffness=100.0, exponent=1.0),
        R.RefModel("dahl", R.Side(coulomb=0.3), stiffness=100.0, dahl_exponent=1.0),
        5e-6,
    ),
    # alpha = 2 takes the core's pow() branch of the Dahl shape function
    "dahl-alpha2": (
        F.Dahl(coulomb=0.3, stiffness=100.0, exponent=2.0),
        R.RefModel("dahl", R.Side(coulomb=0.3), stiffness=100.0, dahl_exponent=2.0),
        1e-5,
    ),
    "tanh": (
        F.TanhCoulomb(coulomb=0.3, velocity_scale=0.05),
        R.RefModel("tanh", R.Side(coulomb=0.3), tanh_velocity=0.05),
        1e-7,
    ),
    "table": (
        F.Table(velocity=TABLE_V, torque=TABLE_T),
        R.RefModel("table", table_velocity=TABLE_V, table_torque=TABLE_T),
        1e-5,
    ),
}
CLOSED_LOOP = ("coulomb", "stribeck", "asymmetric", "table", "lugre")


@functools.cache
def reference_open_loop(name: str):
    return R.simulate_open_loop(CASES[name][1], TORQUE, TS)


@functools.cache
def reference_closed_loop(name: str):
    return R.simulate_pi(CASES[name][1], SINE_REFERENCE, TS)


def core_open_loop(name: str, substeps: int = SUBSTEPS):
    sim = fc.Simulation(fc.Plant(friction=CASES[name][0], substeps=substeps), fc.PIController(), period=TS)
    return sim.run_open_loop(TORQUE)


def core_closed_loop(name: str):
    sim = fc.Simulation(fc.Plant(friction=CASES[name][0], substeps=SUBSTEPS), fc.PIController(), period=TS)
    return sim.run(SINE_REFERENCE)


def _stops(w: np.ndarray) -> int:
    return int(np.sum((w[1:] == 0) & (w[:-1] != 0)))


@pytest.mark.parametrize("name", list(CASES), ids=list(CASES))
def test_open_loop_matches_reference(name):
    _, model, tol = CASES[name]
    w_ref, th_ref = reference_open_loop(name)
    res = core_open_loop(name)
    err_w = np.max(np.abs(res.velocity - w_ref))
    err_th = np.max(np.abs(res.position - th_ref))
    print(f"\n{name}: open loop max|dw| = {err_w:.2e} rad/s, max|dtheta| = {err_th:.2e} rad (tol {tol:g})")
    np.testing.assert_allclose(res.velocity, w_ref, rtol=0, atol=tol)
    np.testing.assert_allclose(res.position, th_ref, rtol=0, atol=tol)
    if model.stiction:
        # the profile must exercise what it claims to: repeated stops, reversals through zero
        assert _stops(w_ref) >= 12
        assert np.sum(np.diff(np.sign(w_ref[w_ref != 0])) != 0) >= 5
        # every stick/slip decision is the same: w is exactly 0 on the same samples
        np.testing.assert_array_equal(res.velocity == 0, w_ref == 0)


@pytest.mark.parametrize("name", CLOSED_LOOP, ids=CLOSED_LOOP)
def test_closed_loop_pi_matches_reference(name):
    _, model, tol = CASES[name]
    w_ref, torque_ref = reference_closed_loop(name)
    res = core_closed_loop(name)
    err_w = np.max(np.abs(res.velocity - w_ref))
    print(f"\n{name}: closed loop max|dw| = {err_w:.2e} rad/s")
    np.testing.assert_allclose(res.velocity, w_ref, rtol=0, atol=tol)
    # the torque is Kp e + Ki I, so its error is about Kp times the velocity error
    np.testing.assert_allclose(res.torque, torque_ref, rtol=0, atol=5 * tol)
    if model.stiction:
        assert np.sum(w_ref == 0) > 100  # the PI's deadzone at the sine's zero crossings
        np.testing.assert_array_equal(res.velocity == 0, w_ref == 0)


@pytest.mark.parametrize("w0", [0.8, -0.8], ids=["coast-positive", "coast-negative"])
def test_coasting_from_initial_velocity_sticks_like_reference(w0):
    """A shaft started at w(0) != 0 under zero torque stops (in 18 ms) and sticks; then the profile."""
    friction, model, tol = CASES["stribeck"]
    torque = np.concatenate([np.zeros(300), TORQUE[:1000]])
    w_ref, th_ref = R.simulate_open_loop(model, torque, TS, w0=w0)
    res = fc.Simulation(fc.Plant(friction=friction, initial_velocity=w0), fc.PIController(), period=TS).run_open_loop(
        torque
    )
    assert res.velocity[0] == w0 and np.all(w_ref[30:300] == 0)
    np.testing.assert_allclose(res.velocity, w_ref, rtol=0, atol=tol)  # measured 6.7e-10
    np.testing.assert_allclose(res.position, th_ref, rtol=0, atol=tol)
    np.testing.assert_array_equal(res.velocity == 0, w_ref == 0)


CONVERGENCE = [
    # smooth right-hand sides: RK4 is 4th order, halving h cuts the error ~16x
    # (measured ratios 15.5-18.3 for none and tanh)
    ("tanh", (2, 4, 8, 16), 12.0),
    # LuGre's and Dahl's |w| is not differentiable at w = 0 and the core does not cut
    # steps there, so the error depends on where a crossing falls inside a step and is
    # not monotone in h (lugre: 7.5e-7 at 8 sub-steps, 7.0e-7 at 16); quadrupling the
    # sub-steps still cut it by 5.7-39x in every measured case
    ("lugre", (2, 8, 32, 128), 3.0),
    ("dahl", (2, 8, 32, 128), 3.0),
]


@pytest.mark.parametrize("name, substeps, min_ratio", CONVERGENCE, ids=[c[0] for c in CONVERGENCE])
def test_error_shrinks_with_substeps(name, substeps, min_ratio):
    w_ref, _ = reference_open_loop(name)
    errors = [np.max(np.abs(core_open_loop(name, substeps=n).velocity - w_ref)) for n in substeps]
    print(f"\n{name}: errors at substeps {substeps}: " + ", ".join(f"{e:.2e}" for e in errors))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(ratios > min_ratio), ratios


@pytest.mark.parametrize("substeps", [1, 10], ids=lambda n: f"substeps={n}")
def test_linear_plant_is_solved_exactly(substeps):
    """Without friction eq. (1) is linear; the core's fast path uses its exact solution
    over each period, so the error is round-off whatever the sub-step count."""
    w_ref, th_ref = reference_open_loop("none")
    res = core_open_loop("none", substeps=substeps)
    assert np.max(np.abs(res.velocity - w_ref)) < 1e-12
    assert np.max(np.abs(res.position - th_ref)) < 1e-12


def measure() -> list[tuple[str, float, float, float | None]]:
    """(model, open-loop max|dw|, open-loop max|dtheta|, closed-loop max|dw| or None)."""
    rows = []
    for name in CASES:
        w_ref, th_ref = reference_open_loop(name)
        res = core_open_loop(name)
        closed = None
        if name in CLOSED_LOOP:
            closed = float(np.max(np.abs(core_closed_loop(name).velocity - reference_closed_loop(name)[0])))
        rows.append(
            (name, float(np.max(np.abs(res.velocity - w_ref))), float(np.max(np.abs(res.position - th_ref))), closed)
        )
    return rows


# --------------------------------------------------------------------------- actuator dynamics
#
# The same comparison through a torque lag, a transport delay and the armature circuit
# (tests/plant_reference.py: the lag and the circuit are ODE states integrated by DOP853
# with the mechanics, a stuck shaft breaks away at an event where T(t) - T_d reaches the
# breakaway level; the C core uses the lag's closed form and bisection). Profile: the first
# 1.2 s of TORQUE (stick-slip) and 0.3 s of its square wave through zero (the stiff
# 20 µs lag: the first 0.6 s); closed loop: the first 2.5 s of the PI sine. Measured max
# |w_C - w_ref| [rad/s] (double, substeps = 10; regenerate with
# ``python tests/test_plant_accuracy.py``) in ACT_CASES' comments; tolerances 2-100x that.
# (A voltage-limited current PI is not compared here: its saturation switching makes
# DOP853 at rtol 1e-10 crawl; tests/test_actuator.py checks the limit's effect.)

ACT_TORQUE = np.concatenate([TORQUE[:1200], TORQUE[3000:3300]])
ACT_SINE = SINE_REFERENCE[:2500]
ACT_SAMPLES = {"lag20us-stribeck": 600}
ARM = dict(inductance=2e-3, resistance=1.0, torque_constant=0.5, emf_constant=0.5, voltage_limit=48.0)


def _act(kind, tau=0.0, delay=0, **arm):
    """(Plant keyword arguments, reference actuator) for one actuator."""
    ref = R.RefActuator(kind=kind, tau=tau, delay=delay, **{**ARM, **arm})
    kw = dict(torque_lag=tau, delay=delay)
    if kind in ("current_pi", "voltage"):
        kw["armature"] = fc.Armature(mode=kind, current_kp=ref.kp, current_ki=ref.ki, **{**ARM, **arm})
    return kw, ref


# name: (friction case, actuator, command scale, tolerance [rad/s])
ACT_CASES = {
    "lag2ms-none": ("none", _act("lag", 2e-3), 1.0, 1e-9),  # measured 2.3e-12 (exact fast path)
    "lag2ms-coulomb": ("coulomb", _act("lag", 2e-3), 1.0, 1e-8),  # measured 1.6e-10
    "lag2ms-stribeck": ("stribeck", _act("lag", 2e-3), 1.0, 2e-7),  # measured 1.9e-08 / closed 4.7e-11
    "lag5ms-asymmetric": ("asymmetric", _act("lag", 5e-3), 1.0, 3e-7),  # measured 4.2e-08
    "lag2ms-lugre": ("lugre", _act("lag", 2e-3), 1.0, 5e-6),  # measured 2.5e-07 / closed 1.2e-08
    "lag2ms-tanh": ("tanh", _act("lag", 2e-3), 1.0, 1e-7),  # measured 8.4e-09
    "lag2ms-table": ("table", _act("lag", 2e-3), 1.0, 2e-5),  # measured 7.3e-06
    "lag20us-stribeck": ("stribeck", _act("lag", 2e-5), 1.0, 2e-7),  # measured 6.2e-10 (tau < sub-step)
    "delay2-stribeck": ("stribeck", _act("ideal", 0.0, 2), 1.0, 2e-7),  # measured 1.9e-08 / closed 4.6e-11
    "lag3ms-delay1-stribeck": ("stribeck", _act("lag", 3e-3, 1), 1.0, 2e-7),  # measured 1.4e-08 / closed 1.8e-11
    "armature-pi-none": ("none", _act("current_pi"), 1.0, 2e-7),  # measured 4.4e-08
    "armature-pi-stribeck": ("stribeck", _act("current_pi"), 1.0, 1e-6),  # measured 4.4e-08 / closed 3.6e-10
    "armature-pi-lugre": ("lugre", _act("current_pi"), 1.0, 5e-6),  # measured 1.3e-07
    "armature-voltage-stribeck": ("stribeck", _act("voltage", delay=1), 2.0, 1e-6),  # measured 1.3e-08
}
ACT_CLOSED_LOOP = (
    "lag2ms-stribeck",
    "lag3ms-delay1-stribeck",
    "lag2ms-lugre",
    "armature-pi-stribeck",
    "delay2-stribeck",
)


def _act_plant(name, substeps=SUBSTEPS):
    friction_case, (kw, _), _, _ = ACT_CASES[name]
    return fc.Plant(friction=CASES[friction_case][0], substeps=substeps, **kw)


def _act_torque(name: str) -> np.ndarray:
    return ACT_TORQUE[: ACT_SAMPLES.get(name, ACT_TORQUE.size)]


@functools.cache
def reference_act_open_loop(name: str):
    friction_case, (_, act), scale, _ = ACT_CASES[name]
    return R.simulate_open_loop_actuator(CASES[friction_case][1], act, scale * _act_torque(name), TS)


@functools.cache
def reference_act_closed_loop(name: str):
    friction_case, (_, act), _, _ = ACT_CASES[name]
    return R.simulate_pi_actuator(CASES[friction_case][1], act, ACT_SINE, TS)


def core_act_open_loop(name: str):
    scale = ACT_CASES[name][2]
    return fc.Simulation(_act_plant(name), fc.PIController(), period=TS).run_open_loop(scale * _act_torque(name))


def core_act_closed_loop(name: str):
    return fc.Simulation(_act_plant(name), fc.PIController(), period=TS).run(ACT_SINE)


@pytest.mark.parametrize("name", list(ACT_CASES), ids=list(ACT_CASES))
def test_actuator_open_loop_matches_reference(name):
    friction_case, _, _, tol = ACT_CASES[name]
    w_ref, th_ref = reference_act_open_loop(name)
    res = core_act_open_loop(name)
    assert not res.diverged
    err_w = np.max(np.abs(res.velocity - w_ref))
    print(f"\n{name}: open loop max|dw| = {err_w:.2e} rad/s (tol {tol:g})")
    np.testing.assert_allclose(res.velocity, w_ref, rtol=0, atol=tol)
    np.testing.assert_allclose(res.position, th_ref, rtol=0, atol=tol)
    if CASES[friction_case][1].stiction:
        assert _stops(w_ref) >= 3  # still sticks and slips through the actuator
        np.testing.assert_array_equal(res.velocity == 0, w_ref == 0)


@pytest.mark.parametrize("name", ACT_CLOSED_LOOP, ids=ACT_CLOSED_LOOP)
def test_actuator_closed_loop_pi_matches_reference(name):
    friction_case, _, _, tol = ACT_CASES[name]
    w_ref, torque_ref = reference_act_closed_loop(name)
    res = core_act_closed_loop(name)
    err_w = np.max(np.abs(res.velocity - w_ref))
    print(f"\n{name}: closed loop max|dw| = {err_w:.2e} rad/s (tol {tol:g})")
    np.testing.assert_allclose(res.velocity, w_ref, rtol=0, atol=tol)
    np.testing.assert_allclose(res.torque, torque_ref, rtol=0, atol=5 * tol)
    if CASES[friction_case][1].stiction:
        assert np.sum(w_ref == 0) > 50
        np.testing.assert_array_equal(res.velocity == 0, w_ref == 0)


def test_delay_shifts_the_response_by_whole_periods():
    """With the ideal actuator a delay of n periods is the undelayed run shifted by n samples."""
    plant = fc.Plant(friction=CASES["stribeck"][0])
    base = fc.Simulation(plant, fc.PIController(), period=TS).run_open_loop(TORQUE).velocity
    for n in (1, 3, lib.FC_MAX_DELAY):
        w = fc.Simulation(plant.replace(delay=n), fc.PIController(), period=TS).run_open_loop(TORQUE).velocity
        assert np.all(w[: n + 1] == 0)
        np.testing.assert_array_equal(w[n:], base[:-n])


def test_zero_lag_and_delay_are_the_ideal_plant_bit_for_bit():
    for name in ("stribeck", "lugre", "table"):
        a = core_open_loop(name).velocity
        b = (
            fc.Simulation(
                fc.Plant(friction=CASES[name][0], torque_lag=0.0, delay=0, substeps=SUBSTEPS),
                fc.PIController(),
                period=TS,
            )
            .run_open_loop(TORQUE)
            .velocity
        )
        np.testing.assert_array_equal(a, b)


def measure_actuator() -> list[tuple[str, float, float | None]]:
    rows = []
    for name in ACT_CASES:
        ew = float(np.max(np.abs(core_act_open_loop(name).velocity - reference_act_open_loop(name)[0])))
        ec = None
        if name in ACT_CLOSED_LOOP:
            ec = float(np.max(np.abs(core_act_closed_loop(name).velocity - reference_act_closed_loop(name)[0])))
        rows.append((name, ew, ec))
    return rows


if __name__ == "__main__":
    print(f"{'model':11s} {'open dw':>10s} {'open dth':>10s} {'closed dw':>10s} {'tol':>8s}  stops")
    for name, ew, eth, ec in measure():
        stops = _stops(reference_open_loop(name)[0])
        closed = f"{ec:10.1e}" if ec is not None else f"{'--':>10s}"
        print(f"{name:11s} {ew:10.1e} {eth:10.1e} {closed} {CASES[name][2]:8.0e}  {stops}")
    print(f"\n{'actuator case':26s} {'open dw':>10s} {'closed dw':>10s} {'tol':>8s}")
    for name, ew, ec in measure_actuator():
        closed = f"{ec:10.1e}" if ec is not None else f"{'--':>10s}"
        print(f"{name:26s} {ew:10.1e} {closed} {ACT_CASES[name][3]:8.0e}")
    sys.exit(0)
