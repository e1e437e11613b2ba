"""Misbehaving sensors and timing after self-commissioning (bench/sensor_faults.py, docs/commissioning.md,
"Misbehaving sensors: measured").

The default controller commissions itself on the bench's plain-Python motor, is copied at t = 41 s
(a velocity peak of the Fig. 8 sine) with the motor, and each fault runs on the copy to 52 s; the PI
alone gets the same faults. These tests pin what holds now: the torque is finite and within the limit,
the faults that are caught are named, timing faults cost nothing, and what commissioning does with an
encoder too coarse or a wrong scale. The gap left (a dropout that reads 0 on a 2^14 encoder, whose
quantisation hides the stop) is an xfail.
"""

from __future__ import annotations

import pytest

import bench_scripts
import fricomp as fc

sf = bench_scripts.load("sensor_faults")
F = sf.Fault
Fault = fc.Fault


@pytest.fixture(scope="module")
def run():
    forks: dict = {}
    memo: dict = {}

    def go(fault, variant="paper"):
        key = (variant, repr(fault))
        if key not in memo:
            memo[key] = sf.run_case(variant, fault, forks)
        return memo[key]

    return go


EVERY_KIND = [
    F("zero", duration=0.1),
    F("zero", duration=1.0),
    F("nan", duration=0.1),
    F("hold", duration=0.5),
    F("sign"),
    F("scale", 0.5),
    F("bias", 0.2),
    F("drift", 0.02),
    F("latency", 3),
    F("jitter", 0.3),
    F("missed", period=0.05),
    F("spike", 5.0, period=0.1),
    F("spike", 20.0, period=1.0, state={"burst": 10}),
]


@pytest.mark.parametrize("fault", EVERY_KIND, ids=lambda f: f"{f.kind}-{f.value:g}-{f.duration}")
def test_the_torque_stays_finite_and_within_the_limit(run, fault):
    r = run(fault)
    for name in ("nf", "pi"):
        assert r[name]["finite"]
        assert r[name]["max_torque"] <= sf.LIMIT
    assert r["nf"]["phase"] == fc.Phase.COMPENSATE  # a fault after commissioning never restarts or fails it


def test_fault_free_reference(run):
    r = run(F())
    assert r["nf"]["faults"] == Fault(0)  # no false alarm in 11 s
    assert r["nf"]["rms"] < 0.3 * r["pi"]["rms"] and r["nf"]["stuck"] < 0.01 < r["pi"]["stuck"]


@pytest.mark.parametrize("n", [1, 2, 3])
def test_extra_latency_costs_nothing_and_raises_nothing(run, n):
    clean, r = run(F())["nf"], run(F("latency", n))["nf"]
    assert r["rms"] <= 1.1 * clean["rms"] and r["stuck"] == clean["stuck"]
    assert r["faults"] == Fault(0)


@pytest.mark.parametrize("fault", [F("jitter", 0.3), F("missed", period=0.05)], ids=["jitter30", "missed50ms"])
def test_timing_faults_cost_nothing_on_a_velocity_sensor_and_little_on_an_encoder(run, fault):
    clean, r = run(F())["nf"], run(fault)["nf"]
    assert r["rms"] <= 1.1 * clean["rms"] and r["faults"] == Fault(0)
    enc_clean, enc, enc_pi = run(F(), "enc 2^20")["nf"], run(fault, "enc 2^20")["nf"], run(fault, "enc 2^20")["pi"]
    # the encoder's velocity is the count difference over the assumed 1 ms: the jitter is in the reading
    assert enc_clean["rms"] < enc["rms"] < 2.0 * enc_clean["rms"] and enc["rms"] < 0.4 * enc_pi["rms"]


def test_a_short_nan_burst_is_stood_in_for_and_a_long_one_is_named(run):
    clean = run(F())["nf"]
    short, long_ = run(F("nan", duration=0.003)), run(F("nan", duration=0.1))
    assert short["nf"]["rms"] <= 1.02 * clean["rms"] and short["nf"]["max"] <= 1.05 * clean["max"]
    for r in (short, long_):
        assert Fault.NONFINITE_INPUT in r["nf"]["faults"]
        assert r["nf"]["rms"] < r["pi"]["rms"]
        assert r["nf"]["after"] <= 1.05 * clean["after"]  # nothing learned from it


def test_single_large_spikes_are_caught_while_pi_saturates(run):
    clean = run(F())["nf"]
    for fault in (F("spike", 50.0, period=0.1), F("spike", 20.0, period=1.0, state={"burst": 2})):
        r = run(fault)
        assert Fault.IMPLAUSIBLE_ACCELERATION in r["nf"]["faults"] and Fault.SATURATED not in r["nf"]["faults"]
        assert r["nf"]["rms"] <= 1.02 * clean["rms"]
        assert r["pi"]["max_torque"] == sf.LIMIT


def test_spike_bursts_longer_than_the_stand_in_reach_the_pi(run):
    # 10 samples outlast stand_in_time: believed, as the design says; the flag is raised
    r = run(F("spike", 20.0, period=1.0, state={"burst": 10}))
    assert Fault.IMPLAUSIBLE_ACCELERATION in r["nf"]["faults"]
    assert Fault.SATURATED in r["nf"]["faults"]
    assert r["nf"]["rms"] > 3 * run(F())["nf"]["rms"]


def test_a_sign_flip_is_named_and_the_controller_recovers_when_it_ends(run):
    clean = run(F())["nf"]
    for fault in (F("sign"), F("sign", duration=0.5)):
        assert Fault.SIGN_INCONSISTENT in run(fault)["nf"]["faults"]
    assert run(F("sign", duration=0.5))["nf"]["after"] <= 1.05 * clean["after"]


def test_a_held_reading_for_up_to_100_ms_costs_nothing(run):
    clean = run(F())["nf"]
    for d in (0.02, 0.1):
        assert run(F("hold", duration=d))["nf"]["rms"] <= 1.02 * clean["rms"]


def test_a_temporary_bias_or_scale_leaves_no_lasting_harm(run):
    clean = run(F())["nf"]
    for fault in (F("bias", 0.2, duration=2.0), F("scale", 2.0, duration=2.0), F("scale", 0.5, duration=2.0)):
        assert run(fault)["nf"]["after"] <= 1.1 * clean["after"]
    assert run(F("bias", 0.05))["nf"]["rms"] < run(F("bias", 0.05))["pi"]["rms"]


def test_commissioning_identifies_the_scale_it_sees(run):
    clean = run(F())["nf"]["gain"]
    for s in (2.0, 0.5):
        r = run(F("scale", s, start=True))["nf"]
        assert r["phase"] == fc.Phase.COMPENSATE
        assert r["gain"] == pytest.approx(s * clean, rel=0.15)


@pytest.mark.parametrize("counts", [2**10, 2**12])
def test_an_encoder_too_coarse_for_1_khz_fails_commissioning_by_name_and_stays_a_pi(run, counts):
    r = run(F("counts", counts, start=True), "enc 2^20")
    nf, pi = r["nf"], r["pi"]
    assert nf["phase"] == fc.Phase.FAILED and Fault.IDENTIFICATION in nf["faults"]
    # 2^10: NOT_MOVING; 2^12 (1.5 rad/s a count per sample): NOT_MOVING on seeds 2 and 3, GAIN_UNCERTAIN on 1
    assert nf["reason"] in (fc.CommissionReason.NOT_MOVING, fc.CommissionReason.GAIN_UNCERTAIN)
    if counts == 2**10:
        assert nf["reason"] == fc.CommissionReason.NOT_MOVING
    assert nf["rms"] == pytest.approx(pi["rms"], rel=0.6)  # a PI (after any retune), not worse


@pytest.mark.parametrize("variant", ["paper", "enc 2^20", "enc 2^14"])
def test_a_reading_stuck_at_0_under_a_large_torque_is_caught_after_10_ms(run, variant):
    # the shaft reads rest under more than 3 x the torque it broke away under: FROZEN_MEASUREMENT, T2
    # withheld and nothing learned (stall_factor); with it off the rest teaching pumped the levels to their
    # limit and the neuro-fuzzy controller ended 1.4-1.7 x worse than PI (docs/commissioning.md)
    clean = run(F(), variant)["nf"]
    forks: dict = {}
    for duration in (0.1, 1.0):
        if variant == "enc 2^14" and duration < 1.0:
            continue  # not in the table
        r = run(F("zero", duration=duration), variant)
        assert Fault.FROZEN_MEASUREMENT in r["nf"]["faults"]
        assert r["nf"]["rms"] < r["pi"]["rms"] and r["nf"]["max"] < r["pi"]["max"]
        off = sf.run_case(variant, F("zero", duration=duration), forks, plausibility={"stall_factor": 0.0})["nf"]
        assert off["rms"] > r["pi"]["rms"] > r["nf"]["rms"]
        if duration < 1.0:
            assert r["nf"]["after"] <= 1.05 * clean["after"] < off["after"]


@pytest.mark.parametrize("variant", ["paper", "lag 2 ms", "enc 2^20"])
@pytest.mark.parametrize("duration", [0.001, 0.005, 0.01])
def test_a_dropout_that_reads_0_is_caught_at_its_first_sample(run, variant, duration):
    # a sudden stop the NNI's prediction cannot explain (residual_factor): the last plausible reading stands in
    # for stand_in_time, so the torque holds; before it the PI and T2 pushed on the 0 and the neuro-fuzzy
    # controller's largest error was 1.5-1.6 x PI's (10 ms: 2.04 against 1.34 on the paper motor)
    clean = run(F(), variant)["nf"]
    r = run(F("zero", duration=duration), variant)
    nf, pi = r["nf"], r["pi"]
    assert Fault.IMPLAUSIBLE_ACCELERATION in nf["faults"] and Fault.FROZEN_MEASUREMENT not in nf["faults"]
    assert nf["max"] < 0.7 * pi["max"] and nf["rms"] <= 1.1 * clean["rms"]
    if duration <= 0.005:  # bridged: the stand-ins last as long as the dropout
        assert nf["max"] <= 1.05 * clean["max"] and nf["max_torque"] <= 1.05 * clean["max_torque"]
    if duration >= 0.005:
        off = sf.run_case(variant, F("zero", duration=duration), {}, plausibility={"residual_factor": 0.0})["nf"]
        assert off["max"] > 1.5 * nf["max"]


def test_a_dropout_that_reads_0_beyond_the_stand_ins_is_no_worse_than_pi(run):
    # 20 ms: the stand-ins end after 5 ms, the 0 is believed (the PI pushes on it as PI alone does) and the
    # stall check names it; the neuro-fuzzy controller ends within a few % of PI's largest error
    r = run(F("zero", duration=0.02))
    assert Fault.FROZEN_MEASUREMENT in r["nf"]["faults"]
    assert r["nf"]["max"] <= 1.05 * r["pi"]["max"] and r["nf"]["rms"] < r["pi"]["rms"]


@pytest.mark.xfail(strict=True, reason="on a 2^14 encoder a count is 0.38 rad/s a sample: the stop is within the noise")
def test_a_dropout_that_reads_0_on_a_coarse_encoder_is_caught(run):
    r = run(F("zero", duration=0.01), "enc 2^14")
    assert r["nf"]["faults"] != Fault(0) and r["nf"]["max"] <= r["pi"]["max"]


def test_spikes_below_the_old_bound_are_caught_and_reached_the_pi_with_it(run):
    # the default accel_margin 2 (bound 2.7 rad/s a sample here): the +5 rad/s spikes and the 5-sample
    # bursts are stood in for, as the larger ones are; with the old default 4 (5.2 rad/s) they got through
    clean = run(F())["nf"]
    assert fc.Plausibility().accel_margin == 2.0
    forks: dict = {}
    for fault in (F("spike", 5.0, period=0.1), F("spike", 20.0, period=1.0, state={"burst": 5})):
        nf = run(fault)["nf"]
        assert nf["rms"] <= 1.05 * clean["rms"] and nf["max_torque"] < 2.0
        assert Fault.IMPLAUSIBLE_ACCELERATION in nf["faults"] and Fault.SATURATED not in nf["faults"]
        old = sf.run_case("paper", fault, forks, plausibility={"accel_margin": 4.0})["nf"]
        assert Fault.SATURATED in old["faults"] and old["rms"] > 3 * clean["rms"]


@pytest.mark.parametrize("value", [1e300, 1e30])
def test_a_huge_reading_every_second_from_the_start_is_harmless(run, value):
    # through the excitation (no bound identified yet) and after: nothing non-finite is learned
    r = run(F("spike", value, period=1.0, start=True))
    clean = run(F())
    assert r["nf"]["phase"] == fc.Phase.COMPENSATE
    assert not r["nf"]["faults"] & (Fault.NONFINITE_STATE | Fault.IDENTIFICATION)
    assert r["nf"]["rms"] <= 1.05 * clean["nf"]["rms"]
