"""The neuro-fuzzy controller: causality of the learning law, safeguards, save/load,
the step-by-step API, identification, and the targets of the paper preset."""

import dataclasses
import json

import numpy as np
import pytest

import fricomp as fc
from fricomp import presets, protocol
from fricomp._c import lib


def runtime(**changes):
    return fc.ControllerRuntime(presets.paper_neurofuzzy_controller(1, **changes), period=presets.PERIOD)


def drive(rt, n, seed=0):
    """Feed a controller a plausible closed loop (first-order motor model) for n samples."""
    rng = np.random.default_rng(seed)
    w, out = 0.0, []
    for k in range(n):
        ref = np.sin(2 * np.pi * 0.25 * k * 1e-3)
        t = rt.step(ref, w + 1e-3 * rng.standard_normal())
        w = 0.9365 * w + 0.0677 * (t - 0.3 * np.sign(w))
        out.append(t)
    return np.array(out)


def test_update_pairs_error_with_the_activations_that_produced_the_torque():
    """At sample k the NFN weights move by eta_c * e_c(k) * J(k) * s_o * phi(k-1), not phi(k)."""
    rt = runtime(nfn=fc.NFN(terms=(3, 3, 2), rate_centre=0.0, rate_width=0.0, output_scale=1.0), learn_nni=False)
    drive(rt, 50)
    phi_prev = activations(rt)
    w_before = weights(rt)
    ref, meas = 0.4, 0.1
    rt.step(ref, meas)
    w_after = weights(rt)
    phi_now = activations(rt)
    ec = ref - rt.nni_output
    expected = 0.015 * ec * rt.jacobian * phi_prev
    np.testing.assert_allclose(w_after - w_before, expected, rtol=1e-12, atol=1e-15)
    assert not np.allclose(phi_now, phi_prev)  # the test would notice the wrong pairing


def weights(rt):
    return np.array(rt.get_params()["nfn"]["weights"])


def activations(rt):
    """phi of the NFN's last forward pass, through the C getters (the struct members are private)."""
    c = rt._controller_ptr()
    trace = lib.fc_controller_nfn_trace(c)
    return np.array([trace.phi[k] for k in range(lib.fc_controller_nfn_rules(c))])


def test_sigma_floor_and_weight_projection_hold_under_aggressive_learning():
    nfn = fc.NFN(
        terms=(3, 3, 2),
        rate_weight=500.0,
        rate_centre=500.0,
        rate_width=500.0,
        width_floor=0.2,
        weight_limit=0.7,
        centre_limit=1.5,
    )
    rt = runtime(nfn=nfn)
    torques = drive(rt, 3000)
    nfn_params = rt.get_params()["nfn"]
    widths = [x for row in nfn_params["widths"] for x in row]
    centres = [x for row in nfn_params["centres"] for x in row]
    assert min(widths) >= 0.2
    assert max(abs(c) for c in centres) <= 1.5
    assert np.max(np.abs(weights(rt))) <= 0.7 + 1e-12
    assert np.all(np.isfinite(torques))
    assert np.max(np.abs(weights(rt))) == pytest.approx(0.7)  # the projection was active


def test_non_finite_state_falls_back_to_pi_with_a_sticky_fault():
    rt = runtime(nni=fc.NNI(rate=1e300, init_range=0.5))
    torques = drive(rt, 200)
    assert np.all(np.isfinite(torques))
    assert rt.faults & lib.FC_FAULT_NONFINITE_STATE
    pi = fc.ControllerRuntime(fc.PIController(pi=presets.paper_pi()), presets.PERIOD)
    # from now on the command is the PI's own: same integral state, so compare increments
    rt.clear_faults()
    e = [0.3, -0.2, 0.5]
    pi_torques = [pi.step(r, 0.0) for r in e]
    pi.restart()
    rt.restart()
    assert [rt.step(r, 0.0) for r in e] == pytest.approx([pi.step(r, 0.0) for r in e])
    assert rt.t2 == 0.0
    assert pi_torques  # both runtimes produced commands
    assert not (rt.faults & lib.FC_FAULT_NONFINITE_STATE)  # cleared, and the compensator stays off
    rt.reset()
    assert rt.faults == 0


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")], ids=["nan", "inf", "-inf"])
def test_non_finite_input_gives_zero_torque_and_a_fault(bad):
    rt = runtime()
    drive(rt, 20)
    assert rt.step(bad, 0.1) == 0.0
    assert rt.step(0.5, bad) == 0.0
    assert rt.faults & lib.FC_FAULT_NONFINITE_INPUT
    assert np.isfinite(rt.step(0.5, 0.1))


def test_freeze_keeps_parameters_and_unfreeze_resumes_learning():
    rt = runtime()
    drive(rt, 500)
    rt.set_learning(nfn=False, nni=False)
    frozen = rt.get_params()
    drive(rt, 500, seed=1)
    assert rt.get_params() == frozen
    rt.set_learning(nfn=True, nni=True)
    drive(rt, 500, seed=2)
    assert rt.get_params() != frozen


def test_reset_restores_the_configured_parameters():
    rt = runtime()
    initial = rt.get_params()
    drive(rt, 500)
    assert rt.get_params() != initial
    rt.reset()
    assert rt.get_params() == initial


def test_saved_parameters_reproduce_the_same_torques_in_a_fresh_controller(tmp_path):
    trained = runtime()
    drive(trained, 2000)
    path = tmp_path / "nf.json"
    trained.save_params(path)
    fresh = runtime()
    fresh.load_params(path)
    assert fresh.get_params() == trained.get_params()
    trained.restart()
    trained.set_learning(False, False)
    fresh.set_learning(False, False)
    inputs = [(np.sin(0.01 * k), 0.3 * np.cos(0.011 * k)) for k in range(300)]
    a = [trained.step(r, m) for r, m in inputs]
    b = [fresh.step(r, m) for r, m in inputs]
    assert a == b  # bit-identical: JSON floats round-trip exactly


def test_loading_mismatched_or_non_finite_parameters_is_refused_and_changes_nothing(tmp_path):
    rt = runtime()
    good = rt.get_params()
    bad = json.loads(json.dumps(good))
    bad["nfn"]["weights"][3] = float("nan")
    with pytest.raises(fc.ParamsError, match=r"^nfn\.weights\[3\]: must be finite.*got nan$"):
        rt.set_params(bad)
    other = json.loads(json.dumps(good))
    other["nfn"]["terms"] = [2, 2, 2]
    other["nfn"]["centres"] = [[0, 0]] * 3
    other["nfn"]["widths"] = [[1, 1]] * 3
    other["nfn"]["weights"] = [0.0] * 8
    with pytest.raises(fc.ParamsError, match=r"^nfn\.terms\[0\]: must be 3 as the controller is configured, got 2"):
        rt.set_params(other)
    assert rt.get_params() == good


def test_step_api_matches_the_whole_run_simulation():
    """Replaying a simulation's measurements through ControllerRuntime gives the same torques."""
    ctrl = presets.paper_neurofuzzy_controller(3, jacobian_min=0.04)
    sim = fc.Simulation(presets.paper_plant(), ctrl, presets.paper_sensor(3), presets.PERIOD)
    res = sim.run(fc.reference.sine(3.0, presets.PERIOD))
    rt = fc.ControllerRuntime(ctrl, presets.PERIOD)
    torques = [rt.step(r, m) for r, m in zip(res.reference, res.measured)]
    np.testing.assert_array_equal(torques, res.torque)


@pytest.mark.parametrize("seed", range(1, 6))
def test_pretrained_identifier_has_the_plants_sign_and_size(seed):
    """The reading notes' failure mode: a wrong-signed dw/dT(k-1). With the dither it is right."""
    case = protocol.run_case(
        presets.paper_neurofuzzy_controller(seed),
        presets.paper_plant(),
        presets.paper_sensor(seed),
        "sine",
        true_jacobian=True,
    )
    identified = protocol.identified_jacobian(case.pretrain)
    true = np.median(case.pretrain.true_jacobian[case.pretrain.true_jacobian > 0])
    assert true == pytest.approx(0.0677, rel=0.01)  # (1 - a)/B of the ZOH motor at 1 kHz
    assert 0.5 * true < identified < 1.3 * true


def test_paper_preset_targets_hold_for_twenty_seeds():
    """Issue targets, against PI with the same gains, 20 seeds (NNI init, dither, sensor noise):
    sine: stuck time per crossing -70 % or better, RMS error -30 % or better;
    step: steady-state error <= 1 %, overshoot <= PI's + 5 percentage points."""
    rows = protocol.compare_with_pi(presets.paper_neurofuzzy_controller, range(1, 21))
    failures = [
        (r["seed"], r["stuck_cut"], r["rms_cut"], r["nf_step"]["steady_state_error"], r["extra_overshoot"])
        for r in rows
        if not r["passed"]
    ]
    assert len(rows) == 20 and not failures, failures


def test_without_the_jacobian_floor_some_seeds_fail():
    """The paper's exact law (no floor) misses the targets for some seeds: the floor is doing real work."""
    rows = protocol.compare_with_pi(
        lambda s: presets.paper_neurofuzzy_controller(s, jacobian_floor_fraction=None), range(1, 21)
    )
    assert sum(r["passed"] for r in rows) < 20


def test_learning_law_names_follow_the_core_enum():
    from fricomp.system import LEARNING_LAWS

    core = [
        lib.FC_NFC_LAW_INDIRECT,
        lib.FC_NFC_LAW_SIGN,
        lib.FC_NFC_LAW_NORMALISED,
        lib.FC_NFC_LAW_FEEDBACK_ERROR,
        lib.FC_NFC_LAW_HYBRID,
    ]
    assert core == list(range(len(LEARNING_LAWS)))
    with pytest.raises(fc.CoreError):
        fc.ControllerRuntime(presets.paper_neurofuzzy_controller(1, law="newton"), period=presets.PERIOD)


def test_paper_preset_keeps_the_paper_learning_law():
    c = presets.paper_neurofuzzy_controller(1)
    assert c.law == "indirect" and c.gain == 0.0 and c.normalise == 0.0


# The default controller (presets.neurofuzzy_controller): commissions itself, then learns by feedback error.
# Plants that are not the paper's, each with the protocol's evaluation: stuck time per crossing cut by >= 80 %
# against PI and no more than the best fixed baseline (issue 7 sec. 2), never worse than PI by > 5 %.
DEFAULT_CASES = {
    "paper plant": ({}, "sine"),
    "J x2.5, B x0.5": ({"inertia": 0.0143 * 2.5, "damping": 0.9385 * 0.5}, "sine"),
    "J x0.5, B x0.3": ({"inertia": 0.0143 * 0.5, "damping": 0.9385 * 0.3}, "sine"),
    "slow triangle": ({}, "triangle"),
    "asymmetric friction": (
        {
            "friction": fc.friction.Asymmetric(
                positive=fc.friction.Stribeck(0.39, 0.65, 0.05), negative=fc.friction.Stribeck(0.21, 0.35, 0.05)
            )
        },
        "sine",
    ),
}


@pytest.mark.parametrize("name", list(DEFAULT_CASES))
def test_default_controller_commissions_and_beats_pi_and_the_baselines(name):
    from fricomp.bench import make_controller

    kw, kind = DEFAULT_CASES[name]
    base = presets.paper_plant()
    plant = dataclasses.replace(base, **kw)
    sensor = fc.Sensor(noise_std=0.0)
    case = protocol.run_case(presets.neurofuzzy_controller(1), plant, sensor, kind)
    assert case.commissioning["phase"] == "COMPENSATE" and case.commissioning["time"] <= 30.0
    nf = case.metrics
    pi = protocol.run_case(fc.PIController(pi=presets.paper_pi()), plant, sensor, kind).metrics
    best = min(
        protocol.run_case(make_controller(b, 1), plant, sensor, kind).metrics["stuck_time_per_crossing"]
        for b in ("coulomb_ff", "lugre_observer", "friedland_park")
    )
    assert nf["stuck_time_per_crossing"] <= 0.2 * pi["stuck_time_per_crossing"]
    assert nf["stuck_time_per_crossing"] <= best
    for key in ("rms_error", "max_error"):
        assert nf[key] <= 1.05 * pi[key]
    assert nf["faults"] & lib.FC_FAULT_NONFINITE_STATE == 0


def test_default_controller_learns_only_after_a_positive_gain_is_identified():
    rt = fc.ControllerRuntime(
        presets.neurofuzzy_controller(1, commission=fc.Commission(enable=False)), period=presets.PERIOD
    )
    before = weights(rt)
    drive(rt, 3000)  # gain 0: not identified, the feedback-error law does not learn
    np.testing.assert_array_equal(weights(rt), before)
    rt = fc.ControllerRuntime(
        presets.neurofuzzy_controller(1, commission=fc.Commission(enable=False), gain=0.05), period=presets.PERIOD
    )
    drive(rt, 3000)
    assert np.any(weights(rt) != before)
