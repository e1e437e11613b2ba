"""bench/user_table.py: its independent plant simulator agrees with fricomp's plant, and one case end to end.

The simulator there is written without fricomp; here it is checked against a closed
form (friction-free, with the lag: a different method from either simulator), against
fricomp's C plant open loop (the same torque sequence through stick-slip, lag, delay,
load and an encoder: both ways, any disagreement fails), and closed loop (PI's stuck
time through ControllerRuntime on it against fricomp.protocol on fricomp's plant).
Then the issue's own claim on one case: the default neuro-fuzzy controller, stepped
with nothing else done, commissions itself and ends compensating.
"""

from __future__ import annotations

import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

import bench_scripts
import fricomp as fc

ut = bench_scripts.load("user_table")


def test_simulator_runs_without_fricomp():
    """The point of the bench: its plant needs nothing of fricomp (fricomp made unimportable, the motor still runs)."""
    code = (
        "import sys; sys.modules['fricomp'] = None; sys.path.insert(0, sys.argv[1]); import user_table as ut; "
        "m = ut.Motor(ut.CASES['lag'].motor); m.reset(); [m.step(1.0) for _ in range(100)]; "
        "assert 0.5 < m.velocity < 1.1, m.velocity; assert 'fricomp' not in {k.split('.')[0] for k in sys.modules "
        "if sys.modules[k] is not None}"
    )
    subprocess.run([sys.executable, "-c", code, str(bench_scripts.BENCH)], check=True)


def _drive(spec, torque, load=0.0):
    """Velocity w(k), position and measurement m(k) of the user_table motor under an open-loop torque sequence."""
    motor = ut.Motor(replace(spec, noise_std=0.0))
    m = motor.reset()
    out = np.empty((3, torque.size))
    for k, u in enumerate(torque):
        out[:, k] = motor.velocity, motor.position, m
        m = motor.step(float(u), load)
    return out


def _fricomp(spec, torque, load=0.0):
    sim = fc.Simulation(ut.fricomp_plant(spec), fc.PIController(), ut.fricomp_sensor(replace(spec, noise_std=0.0), 1))
    res = sim.run_open_loop(torque, np.full(torque.size, load))
    return np.vstack([res.velocity, res.position, res.measured])


def test_friction_free_lag_matches_the_closed_form():
    """w for a torque step through a first-order lag: J w' = T - B w, tau T' = T0 - T (not RK4, not fricomp)."""
    spec = ut.MotorSpec(forward=ut.Side(0.0, 0.0), backward=ut.Side(0.0, 0.0), torque_lag=0.004)
    n, t0 = 300, 0.5
    w = _drive(spec, np.full(n, t0))[0]
    t = np.arange(n) * ut.PERIOD
    a, tau = (
        spec.damping / spec.inertia,
        spec.torque_lag,
    )  # w = T0/B (1 - (a e^{-t/tau} - (1/tau) e^{-a t})/(a - 1/tau))
    exact = t0 / spec.damping * (1 - (a * np.exp(-t / tau) - np.exp(-a * t) / tau) / (a - 1 / tau))
    np.testing.assert_allclose(w, exact, atol=1e-9)


def test_stiction_holds_below_the_breakaway_level_and_breaks_away_above():
    spec = replace(ut.PAPER, backward=ut.Side(0.39, 0.65, 0.05), noise_std=0.0)
    for torque, moves in ((0.49, 0), (0.51, 1), (-0.64, 0), (-0.66, -1)):
        motor = ut.Motor(spec)
        motor.reset()
        for _ in range(50):
            motor.step(torque)
        assert np.sign(motor.velocity) == moves, torque
    motor = ut.Motor(spec)  # a load inside the band does not move it either: T - T_load is what counts
    motor.reset()
    for _ in range(50):
        motor.step(0.6, load=0.2)
    assert motor.velocity == 0.0


TORQUE = 0.9 * np.sin(2 * np.pi * 0.5 * np.arange(4000) * 1e-3) + 0.2 * np.sin(2 * np.pi * 3.1 * np.arange(4000) * 1e-3)


@pytest.mark.parametrize(
    "name, spec, load",
    [
        ("paper, stick-slip", ut.PAPER, 0.0),
        ("asymmetric + load", replace(ut.PAPER, backward=ut.Side(0.39, 0.65, 0.05)), 0.15),
        ("lag 3 ms + delay 2", replace(ut.PAPER, torque_lag=0.003, delay=2), 0.0),
        ("heavy, encoder 2^14", replace(ut.CASES["heavy"].motor, counts_per_rev=2.0**14), -0.1),
    ],
    ids=lambda x: x if isinstance(x, str) else "",
)
def test_open_loop_agrees_with_fricomp_plant(name, spec, load):
    """The same torque sequence through both simulators: velocity, position, measurement and the sticking samples."""
    mine, theirs = _drive(spec, TORQUE, load), _fricomp(spec, TORQUE, load)
    assert np.count_nonzero(mine[0] == 0.0) > 500  # the sequence sticks and slips many times
    np.testing.assert_allclose(mine[0], theirs[0], atol=1e-8)
    np.testing.assert_allclose(mine[1], theirs[1], atol=1e-9)
    np.testing.assert_array_equal(mine[0] == 0.0, theirs[0] == 0.0)
    if spec.counts_per_rev is not None:  # counts agree but where the angle is within rounding of a count edge
        edge = 2 * math.pi / spec.counts_per_rev / ut.PERIOD
        assert np.mean(np.abs(mine[2] - theirs[2]) < 1e-6) > 0.999
        assert np.all(np.abs(mine[2] - theirs[2]) < edge + 1e-6)


def test_closed_loop_pi_stuck_time_agrees_with_the_protocol_on_fricomp_plant():
    """PI through ControllerRuntime on this simulator vs fricomp.protocol.run_case on fricomp's plant."""
    mine, theirs = ut.run_one(("lag", "pi", 1)), ut.run_protocol(("lag", "pi", 1))
    assert 0.10 < mine["stuck"] < 0.25
    assert mine["stuck"] == pytest.approx(theirs["stuck"], rel=0.03)
    assert mine["rms"] == pytest.approx(theirs["rms"], rel=0.01)


def test_neurofuzzy_commissions_itself_and_ends_compensating():
    """The default controller, stepped with nothing else done, identifies, learns and cuts PI's dead zone."""
    pi, nf = ut.run_one(("paper", "pi", 2)), ut.run_one(("paper", "neurofuzzy", 2))
    c = nf["commissioning"]
    assert c["phase"] == "COMPENSATE" and c["reason"] == "OK" and c["faults"] == 0
    assert c["time"] <= 30.0 + 1e-9  # the budget for identification + learning
    assert c["identified_gain"] > 0
    assert nf["stuck"] <= 0.2 * pi["stuck"]  # the cut of >= 80 %
    assert nf["rms"] < pi["rms"] and nf["max"] < pi["max"]


def test_table_renders_the_runs():
    rows = [
        {"case": "paper", "controller": "pi", "seed": 1, "stuck": 0.155, "rms": 0.18, "max": 0.27},
        {"case": "paper", "controller": "coulomb_ff", "seed": 1, "stuck": 0.074, "rms": 0.13, "max": 0.2},
        {
            "case": "paper",
            "controller": "neurofuzzy",
            "seed": 1,
            "stuck": 0.0031,
            "rms": 0.06,
            "max": 0.135,
            "commissioning": {"phase": "COMPENSATE", "time": 30.0},
        },
    ]
    text = ut.table(rows, [1])
    assert (
        "| paper plant, Stribeck | 155 ms | 74 ms (Coulomb FF) | 3.1 ms | −98 % | 0.33 | 0.50 | COMPENSATE 1/1" in text
    )


def test_verdicts_list_every_miss_and_a_held_reference_is_scored_on_its_error():
    base = {"commissioning": {"phase": "COMPENSATE", "time": 30.0}}
    rows = [
        {"case": "hold", "controller": "pi", "seed": 1, "stuck": 0.0, "rms": 0.0, "max": 0.0},
        {"case": "hold", "controller": "coulomb_ff", "seed": 1, "stuck": 0.0, "rms": 0.0, "max": 0.0},
        {"case": "hold", "controller": "neurofuzzy", "seed": 1, "stuck": 0.0, "rms": 0.06, "max": 0.14, **base},
        {"case": "lag", "controller": "pi", "seed": 1, "stuck": 0.16, "rms": 0.18, "max": 0.27},
        {"case": "lag", "controller": "neurofuzzy", "seed": 1, "stuck": 0.04, "rms": 0.1, "max": 0.3, **base},
    ]
    text = ut.verdicts(rows, ["lag", "hold"])
    assert "cut >= 80 % against PI: 1/2" in text and "worse than PI by > 5 % (stuck, RMS or max): 2" in text
    assert "- lag seed 1: cut < 80 %; worse than PI on max" in text
    assert "- hold seed 1: worse than PI on rms, max" in text
    hold = ut.table(rows, [1], ["hold"])
    assert "– (PI never sticks) | 0.06 rad/s (PI 0) | 0.14 rad/s (PI 0)" in hold


@pytest.mark.parametrize(
    "setting, message",
    [
        ("delay=x", "--set delay = 'x': not a number"),
        ("inertia=-1", "motor.inertia = -1.0: must be > 0"),
        ("mass=2", "--set 'mass=2': expected FIELD=VALUE"),
        ("counts_per_rev=0.5", "motor.counts_per_rev = 0.5: must be >= 1"),
    ],
)
def test_bad_settings_are_one_line_errors_before_anything_runs(setting, message, capsys):
    with pytest.raises(SystemExit) as exit_:
        ut.main(["--cases", "paper", "--set", setting])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_doc_block_is_replaced_and_a_file_without_it_refused(tmp_path):
    doc = tmp_path / "b.md"
    doc.write_text(f"# x\n\n{ut.DOC_BEGIN}\nold\n{ut.DOC_END}\n\nafter\n")
    ut.write_doc(str(doc), "new table")
    assert doc.read_text() == f"# x\n\n{ut.DOC_BEGIN}\n\nnew table\n\n{ut.DOC_END}\n\nafter\n"
    doc.write_text("no block\n")
    with pytest.raises(ValueError, match="needs exactly one"):
        ut.write_doc(str(doc), "new table")
    assert doc.read_text() == "no block\n"
