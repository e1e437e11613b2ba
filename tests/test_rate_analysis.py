"""The control-rate analysis (fricomp.analysis, docs/control-rate.md), checked two ways:
against the characteristic polynomial written out here, and against the C core's
closed-loop simulation (PI, no friction, ideal sensor)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fricomp as fc
from fricomp import analysis

J, B, KP, KI = 0.0143, 0.9385, 4.0, 2.0


def characteristic_roots(ts: float) -> np.ndarray:
    """Roots of (z - 1)(z - a) + b[(Kp + Ki Ts) z - Kp] = 0, the loop written out by hand."""
    a = math.exp(-B * ts / J)
    b = (1 - a) / B
    return np.roots([1.0, -(1 + a) + b * (KP + KI * ts), a - b * KP])


def test_stability_boundary_between_5_and_9_ms():
    boundary = analysis.largest_stable_period()
    assert 0.005 < boundary < 0.009
    # the hand-written polynomial agrees about where the boundary is
    assert np.max(np.abs(characteristic_roots(boundary - 1e-5))) < 1
    assert np.max(np.abs(characteristic_roots(boundary + 1e-5))) > 1
    # and P control alone loses stability at nearly the same period (a - Kp b = -1)
    assert analysis.p_only_boundary() == pytest.approx(boundary, abs=1e-4)


@pytest.mark.parametrize(
    "ts, stable",
    [(0.0001, True), (0.001, True), (0.005, True), (0.007, True), (0.0075, False), (0.010, False), (0.020, False)],
    ids=["0.1ms", "1ms", "5ms", "7ms", "7.5ms", "10ms", "20ms"],
)
def test_poles_against_hand_written_polynomial(ts, stable):
    r = analysis.loop_at(ts)
    assert r.stable is stable
    np.testing.assert_allclose(
        np.sort_complex(np.array(r.poles)), np.sort_complex(characteristic_roots(ts)), rtol=0, atol=1e-9
    )


def test_paper_rate_is_unstable_and_preset_rate_has_margin():
    at_100hz, at_1khz = analysis.loop_at(0.010), analysis.loop_at(0.001)
    assert at_100hz.p_only_pole == pytest.approx(-1.532, abs=1e-3)  # a - Kp b
    assert at_100hz.max_pole == pytest.approx(1.5385, abs=1e-3)
    assert at_100hz.gain_margin < 1
    assert at_1khz.gain_margin > 5  # about 17 dB
    assert at_1khz.phase_margin > 60  # about 95 degrees


def test_continuous_loop_has_a_slow_pole():
    slow, fast = sorted(analysis.continuous_poles().real, reverse=True)
    assert slow == pytest.approx(-KI / (B + KP), rel=0.01)  # -0.405 rad/s: I acts in seconds
    assert fast == pytest.approx(-(B + KP) / J, rel=0.01)  # -345 rad/s


def closed_loop(period: float, n: int, limit: float = 10.0):
    plant = fc.Plant(torque_limit=limit, substeps=10)
    controller = fc.PIController(pi=fc.PI(kp=KP, ki=KI, output_limit=limit))
    return fc.Simulation(plant, controller, period=period).run(np.ones(n))


def test_core_at_1ms_follows_the_discrete_model():
    """At 1 kHz the C loop's step response is the ZOH model's, to integration accuracy."""
    import control

    res = closed_loop(0.001, 3000)
    plant, pi = analysis._discrete_loop(0.001, KP, KI, J, B)
    # w(k) from w_d(k): the loop has no extra delay, T(k) acts on w(k+1)
    model = control.feedback(pi * plant, 1)
    expected = control.forced_response(model, T=np.arange(3000) * 0.001, U=np.ones(3000)).outputs
    np.testing.assert_allclose(res.velocity, expected, rtol=0, atol=1e-9)
    assert np.max(np.abs(res.torque)) < 10  # never saturated
    assert abs(res.velocity[-1] - 1.0) < 0.3


def test_core_at_10ms_diverges_at_the_predicted_rate():
    """Without limits the error grows by |fast pole| = 1.5385 per sample, until the core
    stops the plant as a runaway (|w| > FC_MAX_SPEED)."""
    from fricomp._c import lib

    res = closed_loop(0.010, 120, limit=math.inf)
    assert res.diverged and res.divergence_signal == "velocity"
    error = np.abs(1.0 - res.velocity[: res.divergence_sample])
    assert lib.FC_MAX_SPEED / 2 < error[-1] <= lib.FC_MAX_SPEED + 1
    growth = error[-8:] / error[-9:-1]
    np.testing.assert_allclose(growth, analysis.loop_at(0.010).max_pole, rtol=1e-3)


def test_core_at_10ms_saturates():
    """With the 10 N·m limit the paper's rate ends in a bang-bang oscillation, not tracking."""
    res = closed_loop(0.010, 300)
    late = res.window(start=1.0)
    assert np.mean(np.abs(late.torque) == 10.0) > 0.9
    assert np.all(np.sign(late.torque[1:]) != np.sign(late.torque[:-1]))  # alternates every sample
    assert np.max(np.abs(late.reference - late.velocity)) > 1.0


@pytest.mark.parametrize("ts, grows", [(0.007, False), (0.0075, True)], ids=["7ms", "7.5ms"])
def test_core_brackets_the_boundary(ts, grows):
    res = closed_loop(ts, 1500, limit=math.inf)
    late_error = np.max(np.abs(1.0 - res.velocity[-100:]))
    assert bool(late_error > 1e3) == grows


def test_encoder_measurement_moves_the_boundary_past_100_hz():
    """With the paper's differentiated encoder (mean velocity of the period) the loop is
    stable up to ~11.65 ms; the sampled-velocity loop is not beyond ~7.27 ms."""
    from fricomp.analysis import encoder_loop_radius, largest_stable_period_encoder

    boundary = largest_stable_period_encoder()
    assert 0.0110 < boundary < 0.0125
    assert encoder_loop_radius(0.001) == pytest.approx(analysis.loop_at(0.001).max_pole, abs=1e-4)  # same slow pole
    assert encoder_loop_radius(0.010) < 1 < analysis.loop_at(0.010).max_pole


@pytest.mark.parametrize("period, bounded", [(0.010, True), (0.013, False)], ids=["10ms", "13ms"])
def test_core_with_a_fine_encoder_agrees(period, bounded):
    """The C core's loop with a 2^30 counts/rev encoder: bounded at 10 ms, diverging at 13 ms."""
    plant = fc.Plant(friction=fc.friction.NoFriction(), torque_limit=float("inf"))
    ctrl = fc.PIController(pi=fc.PI(output_limit=float("inf")))
    sim = fc.Simulation(plant, ctrl, fc.Sensor(kind="encoder", counts_per_rev=2.0**30), period=period)
    res = sim.run(fc.reference.step(8.0, period, 1.0))
    tail = np.abs(res.velocity[-100:] - 1.0).max()
    assert (tail < 0.05) if bounded else (tail > 10.0)
