"""The two causes docs/benchmark.md's honest account gives for the default's losses, still true (bench/bench_causes.py).

The doc says (seed 1 here, seeds 1-5 there): the default's maximum error on the LuGre and Dahl
triangles is a lunge of the shaft into the new direction just after the reference's zero crossing,
where T2 changes by about twice a learned level that carries the damping b has not learned, and the
bristle friction keeps the old direction's sign and pushes along, where on Coulomb and Stribeck
friction the shaft waits at rest for the new level and the friction resists it (with
reference_direction: without it, on Stribeck friction, the shaft set off backwards before the
crossing); and a 0.5 rad/s step after the ±1 rad/s square wave overshoots because the levels carry
(B - b)·1 rad/s: with b = B and the levels lowered by that, the overshoot is within PI + 5 pp. If the
default changes so that one of these stops holding, the doc's explanation is stale: this fails.
"""

from __future__ import annotations

import numpy as np
import pytest

import bench_scripts
from fricomp import presets
from fricomp import reference as ref
from fricomp.bench import make_friction

bc = bench_scripts.load("bench_causes")

DEADBAND = presets.neurofuzzy_controller(1).sign_deadband


def _at_reversal(friction: str):
    res, learned = bc.nf_run(friction, "triangle", 1)
    neg, pos, b = bc._levels(learned)
    return bc.peaks(res), bc.reversal(res, DEADBAND, 0.5 * min(abs(neg), abs(pos))), (neg, pos, b)


@pytest.mark.parametrize("friction", ["lugre", "dahl"])
def test_bristle_friction_pushes_the_lunge_at_the_reversal(friction):
    peak, rev, (neg, pos, b) = _at_reversal(friction)
    # the run's maximum error is at the reversal, within 30 ms after the crossing, the shaft ahead
    assert peak["max"] == pytest.approx(peak["reversal"])
    assert 0 < peak["at"] < 0.03
    assert rev["w_at_peak"] < -0.1 and peak["max"] > 0.13
    # T2 changes by about two levels; each level is F_c plus the unlearned damping at the mean speed
    assert rev["t2_step"] == pytest.approx(abs(neg) + abs(pos), rel=0.1)
    predicted = make_friction(friction).coulomb + (bc.B - b) * 0.5
    assert abs(pos) == pytest.approx(predicted, abs=0.05) and abs(neg) == pytest.approx(predicted, abs=0.05)
    # the friction keeps the old direction's sign after T2 changes: it pushes along the new motion
    assert rev["friction_old_direction"] > 0.15
    assert rev["aiding"] >= 0.01
    # it has set the shaft off into the new direction before the new level comes in, after the hold band
    assert 0 < rev["lunge_at"] < 0.01 and rev["w_at_lunge"] < -0.05
    assert rev["friction_after_lunge"] > 0.05


@pytest.mark.parametrize("friction", ["coulomb", "stribeck"])
def test_coulomb_and_stribeck_friction_resist_the_new_level(friction):
    peak, rev, _ = _at_reversal(friction)
    # the shaft is at rest through the hold band; the new level comes in after the crossing and the
    # friction, at the new direction's kinetic level from the first sample of motion, resists the lunge
    assert 0 < rev["lunge_at"] < 0.01 and abs(rev["w_at_lunge"]) <= 0.02
    assert 0 < peak["at"] < 0.05
    assert rev["friction_after_lunge"] < -0.2
    assert peak["reversal"] < 0.11


def test_without_reference_direction_the_stribeck_shaft_set_off_backwards_before_the_crossing():
    # the direction input flips at rest about 20 ms before the crossing; the old default's T2 (sgn(w)) then
    # drove the shaft on backwards against the still positive reference until the hold band, the default's
    # (sgn(w_d) while the shaft moves against the reference) brakes it
    _, rev, _ = _at_reversal("stribeck")
    assert -0.03 < rev["switch_at"] < 0 and rev["before_crossing"] < 0.03
    res, learned = bc.nf_run("stribeck", "triangle", 1, changes=dict(reference_direction=False))
    neg, pos, _ = bc._levels(learned)
    old = bc.reversal(res, DEADBAND, 0.5 * min(abs(neg), abs(pos)))
    assert old["switch_at"] == pytest.approx(rev["switch_at"])
    assert old["before_crossing"] > 0.07
    before = (res.t >= bc.CROSSING + old["switch_at"]) & (res.t < bc.CROSSING)
    assert np.all(res.reference[before] > 0) and res.velocity[before].min() < -0.07


def test_the_step_overshoot_is_the_levels_share_of_the_damping():
    step = ref.step(10.0, bc.PERIOD, 0.5)
    default, learned = bc.nf_run("stribeck", "step", 1, evaluation=step)
    _, pos, b = bc._levels(learned)
    assert b < 0.6 * bc.B  # b has learned about half of B on the square wave
    assert pos == pytest.approx(bc.FC + (bc.B - b) * 1.0, abs=0.05)  # the level carries the rest at 1 rad/s
    assert default.metrics("step")["overshoot"] > 5.0
    fixed, _ = bc.nf_run("stribeck", "step", 1, evaluation=step, **bc.STEP_VARIANTS[bc.B_LOWERED])
    assert fixed.metrics("step")["overshoot"] < 3.0
