"""The drives family of `fricomp montecarlo --family drives` (issue 7): the draw, the criteria, the outputs."""

import csv
import json
import sys

import numpy as np
import pytest

import bench_scripts
from fricomp import montecarlo as mc
from fricomp import presets
from fricomp.cli import main


def test_draw_is_seeded_and_spans_every_axis_and_class():
    assert mc.family_draw(3, 11) == mc.family_draw(3, 11)
    assert mc.family_draw(3, 11) != mc.family_draw(3, 12) != mc.family_draw(4, 11)
    draws = [mc.family_draw(1, i) for i in range(400)]
    col = {
        k: np.array([d[k] for d in draws])
        for k in (
            "inertia_factor",
            "damping_factor",
            "coulomb_factor",
            "breakaway_factor",
            "stribeck_velocity_factor",
            "asymmetry",
            "load_factor",
            "encoder_bits",
            "delay",
            "torque_lag",
        )
    }
    for key, lo, hi in (
        ("inertia_factor", 0.5, 3.0),
        ("damping_factor", 0.3, 2.0),
        ("coulomb_factor", 0.5, 1.5),
        ("stribeck_velocity_factor", 0.5, 2.0),
        ("asymmetry", -0.3, 0.3),
        ("load_factor", -0.5, 0.5),
    ):
        x = col[key]
        assert lo <= x.min() and x.max() <= hi, key
        assert x.min() < lo + 0.1 * (hi - lo) and x.max() > hi - 0.1 * (hi - lo), key  # the whole range is used
    bits = col["encoder_bits"]
    assert set(bits[bits > 0]) == set(range(14, 21)) and 0.15 < np.mean(bits == 0) < 0.35
    assert {d["reference"] for d in draws} == set(mc.FAMILY_REFERENCES)
    sines = [d["frequency"] for d in draws if d["reference"] == "sine"]
    assert 0.05 <= min(sines) < 0.07 and 0.4 < max(sines) <= 0.5
    avail = mc.actuator_axes_available()
    assert (col["torque_lag"].max() > 0.004) == avail["torque_lag"] and (col["delay"].max() == 2) == avail["delay"]
    for axis, classify, labels in mc.family_classes():
        seen = {classify(d) for d in draws}
        assert seen <= set(labels), axis
        if axis not in ("actuator lag τ", "delay") or all(avail.values()):
            assert seen == set(labels), axis  # every class of the table is populated by 400 cases


def test_drawn_plant_sensor_and_reference_follow_the_parameters():
    p = dict(
        mc.family_draw(1, 0),
        inertia_factor=2.0,
        damping_factor=0.5,
        coulomb_factor=1.2,
        breakaway_factor=0.4,
        asymmetry=-0.2,
        encoder_bits=16,
        noise_std=0.001,
        reference="sine",
        frequency=0.3,
        load_factor=0.5,
        load_time_fraction=0.5,
    )
    plant = mc.family_plant(p)
    nominal = presets.paper_plant()
    assert plant.inertia == pytest.approx(2 * nominal.inertia) and plant.damping == pytest.approx(0.5 * nominal.damping)
    f = plant.friction
    assert f.positive.coulomb == pytest.approx(0.36) and f.positive.breakaway == pytest.approx(0.36)  # F_s >= F_c
    assert f.negative.coulomb == pytest.approx(0.36 * 0.8)
    s = mc.family_sensor(p)
    assert s.kind == "encoder" and s.counts_per_rev == 2**16 and s.noise_std == 0.001
    assert mc.family_sensor(dict(p, encoder_bits=0)).kind == "ideal"
    r, load = mc.family_reference(p)
    assert r.size == 10000  # 3 whole periods of 0.3 Hz, the first >= 8 s
    assert load[0] == 0 and load[-1] == pytest.approx(0.5 * 0.36)
    assert np.count_nonzero(load) == pytest.approx(5000, abs=2)


def _row(case, ctrl, stuck, rms=0.1, mx=0.2, failed=False, **extra):
    spec = {"id": f"{ctrl}/{case}", "family": "drives", "controller": ctrl, "seed": 1, "case": case}
    return spec, dict({"stuck_time_per_crossing": stuck, "rms_error": rms, "max_error": mx, "failed": failed}, **extra)


def test_verdicts_apply_the_issue_criteria():
    rows = []
    for case, (pi, nf, bases, nf_rms, nf_max, div) in enumerate(
        [
            (0.100, 0.010, (0.05, 0.02, 0.03), 0.104, 0.2, False),  # passes (RMS 4 % worse is allowed)
            (0.100, 0.010, (0.05, 0.02, 0.03), 0.106, 0.2, False),  # RMS 6 % worse than PI
            (0.100, 0.025, (0.05, 0.02, 0.03), 0.05, 0.1, False),  # cut 75 %, and > the LuGre observer
            (0.100, 0.019, (0.05, 0.02, 0.03), 0.05, 0.1, True),  # diverged
            (0.0, 0.0, (0.0, 0.0, 0.0), 0.05, 0.25, False),
        ]
    ):  # no stuck at all; max error 25 % worse
        rows.append(_row(case, "pi", pi))
        rows.append(_row(case, "neurofuzzy", nf, nf_rms, nf_max, div))
        for name, b in zip(("coulomb_ff", "lugre_observer", "friedland_park"), bases):
            rows.append(_row(case, name, b))
    v = mc.family_verdicts(rows)
    assert [x["failed"] for x in v] == [False, True, True, True, True]
    assert v[1]["worse_than_pi"] == ["RMS"] and v[1]["cut_ok"] and v[1]["beats_baselines"]
    assert not v[2]["cut_ok"] and not v[2]["beats_baselines"] and v[2]["best_baseline"] == "lugre_observer"
    assert v[3]["diverged"] and v[3]["reasons"] == ["diverged"]
    assert v[4]["cut_ok"] and v[4]["worse_than_pi"] == ["max"]
    md = mc.family_markdown(rows, "test")
    assert "| stuck time per crossing cut by ≥ 80 % against PI | ≥ 95 % of cases | 4/5 (80.0 %) | **no** |" in md
    assert "| diverged | 0 cases | 1 | **no** |" in md
    assert "### Failing cases (4 of 5), every one" in md and "worse than PI: RMS" in md


def test_a_case_worse_than_a_pi_that_diverged_still_counts_and_says_so():
    """Seed 1 case 134: PI (and every baseline) saturated for more than a second, the neuro-fuzzy controller did
    not, and it stuck longer than the oscillating PI. It counts as worse than PI, as the issue asks, and the reason
    and the targets table say that PI diverged there; a PI that did not diverge adds nothing."""
    rows = []
    for case, pi_failed in enumerate((True, False)):
        rows.append(_row(case, "pi", 0.004, 1.96, 3.1, failed=pi_failed))
        rows.append(_row(case, "neurofuzzy", 0.009, 0.04, 0.2))
        for name in ("coulomb_ff", "lugre_observer", "friedland_park"):
            rows.append(_row(case, name, 0.003, 2.0, 3.1, failed=pi_failed))
    v = mc.family_verdicts(rows)
    assert [x["worse_than_pi"] for x in v] == [["stuck"], ["stuck"]]
    assert "worse than PI: stuck (PI diverged)" in v[0]["reasons"]
    assert "worse than PI: stuck" in v[1]["reasons"] and "(PI diverged)" not in "; ".join(v[1]["reasons"])
    md = mc.family_markdown(rows, "test")
    assert (
        "| worse than PI by > 5 % on stuck time, RMS or max error | 0 cases | 2 (PI itself diverged in 1) | **no** |"
        in md
    )


def test_the_pi_retuned_by_commissioning_is_reported_beside_a_pi_that_diverged():
    """With the sweep's `pi_retuned` runs, a case worse than a diverged PI also says how it compares with the PI
    the commissioning retuned; the issue's count is unchanged, and the paragraph counts the same criteria
    against the retuned PI over every case."""
    rows = []
    for case, (pi_failed, rt_stuck, rt_max) in enumerate(((True, 0.185, 0.3), (False, 0.1, 0.1))):
        rows.append(_row(case, "pi", 0.004 if pi_failed else 0.1, 1.96, 3.1, failed=pi_failed))
        rows.append(_row(case, "neurofuzzy", 0.009, 0.04, 0.2))
        rows.append(_row(case, "pi_retuned", rt_stuck, 0.14, rt_max, pi_scale=0.7071 if pi_failed else 1.0))
        for name in ("coulomb_ff", "lugre_observer", "friedland_park"):
            rows.append(_row(case, name, 0.003, 2.0, 3.1, failed=pi_failed))
    v = mc.family_verdicts(rows)
    assert v[0]["worse_than_pi"] == ["stuck"] and v[0]["retuned"]["worse"] == []
    assert v[0]["retuned"]["cut"] == pytest.approx(1 - 0.009 / 0.185)
    assert "worse than PI: stuck (PI diverged; the PI retuned ×0.71 sticks 185 ms, cut 95 %)" in v[0]["reasons"]
    assert v[1]["retuned"]["worse"] == ["max"]  # 0.2 against 0.1: the paragraph's count
    md = mc.family_markdown(rows, "test")
    assert "| 1 (PI itself diverged in 1; worse than the PI retuned by commissioning in 0 of them) | **no** |" in md
    assert (
        "scaled below 1 on 1 of 2 drives" in md and "which diverged in 0 cases where the nominal PI diverged in 1" in md
    )
    assert "cuts its stuck time by ≥ 80 % in 2/2 cases and is worse than it by > 5 % in 1 (case 1)" in md


def test_seed_1_case_134_against_the_pi_commissioning_retuned():
    """The family's one case worse than PI (seed 1 case 134) has a nominal PI that diverges; the PI its own
    commissioning retunes (Kp, Ki × 1/sqrt 2 there) does not, and sticks far longer than the neuro-fuzzy controller."""
    spec = {"family": "drives", "seed": 1, "case": 134}
    pi = mc.family_case(dict(spec, controller="pi"))
    rt = mc.family_case(dict(spec, controller="pi_retuned"))
    nf = mc.family_case(dict(spec, controller="neurofuzzy"))
    assert pi["failed"] and not rt["failed"] and not nf["failed"]
    assert rt["pi_scale"] == pytest.approx(2**-0.5)
    assert rt["stuck_time_per_crossing"] > 10 * nf["stuck_time_per_crossing"] > 10 * pi["stuck_time_per_crossing"]
    assert nf["rms_error"] < 0.5 * rt["rms_error"] and nf["max_error"] < rt["max_error"]


def test_family_cli_writes_summary_csv_and_the_doc_block(tmp_path, capsys):
    doc = tmp_path / "bench.md"
    doc.write_text(
        "intro\n" + mc.DOC_BEGIN.format(family="drives") + "\nold\n" + mc.DOC_END.format(family="drives") + "\noutro\n"
    )
    argv = [
        "montecarlo",
        "--family",
        "drives",
        "--cases",
        "3",
        "--seed",
        "2",
        "--controllers",
        "pi,coulomb_ff,neurofuzzy",
        "--out",
        str(tmp_path),
        "--workers",
        "1",
        "--doc",
        str(doc),
    ]
    assert main(argv) == 0
    out = tmp_path / "family-drives"
    summary = (out / "summary.md").read_text()
    assert "Produced by `fricomp montecarlo --family drives --cases 3 --seed 2 --controllers" in summary
    assert "### Per family member class" in summary and "| inertia J |" in summary
    text = doc.read_text()
    assert text.startswith("intro\n") and text.endswith("outro\n") and "old" not in text and summary.strip() in text
    records = [json.loads(line) for line in (out / "cases.jsonl").read_text().splitlines()]
    assert len(records) == 9
    with open(out / "cases.csv") as fh:
        cases = list(csv.DictReader(fh))
    assert [int(c["case"]) for c in cases] == [0, 1, 2]
    for c in cases:  # the verdict columns agree with the raw records, recomputed here
        res = {r["spec"]["controller"]: r["result"] for r in records if r["spec"]["case"] == int(c["case"])}
        pi, nf = res["pi"]["stuck_time_per_crossing"], res["neurofuzzy"]["stuck_time_per_crossing"]
        assert (c["cut_ok"] == "True") == (nf <= 0.2 * pi)
        assert (c["beats_baselines"] == "True") == (nf <= res["coulomb_ff"]["stuck_time_per_crossing"])
    assert "updated" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--family", "cars"], "--family: unknown 'cars'"),
        (["--family", "drives", "--friction", "coulomb"], "--friction: not with --family"),
        (["--family", "drives", "--controllers", "pi,magic"], "--controllers: unknown magic"),
        (["--doc", "x.md"], "--doc: only with --family"),
        (["--judge", "neurofuzzy"], "--judge: only with --family"),
        (
            ["--family", "drives", "--controllers", "pi,coulomb_ff", "--judge", "neurofuzzy"],
            "--judge: 'neurofuzzy' is not among the controllers run",
        ),
        (["--family", "drives", "--doc", "missing.md"], "--doc: missing.md is not a file"),
    ],
)
def test_family_cli_errors_are_one_line(argv, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["montecarlo"] + argv + ["--cases", "1"]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_the_criteria_can_judge_another_configuration():
    rows = [
        _row(0, "pi", 0.1),
        _row(0, "neurofuzzy", 0.05),
        _row(0, "neurofuzzy_commissioning", 0.01),
        _row(0, "coulomb_ff", 0.03),
    ]
    assert mc.family_verdicts(rows)[0]["failed"]
    v = mc.family_verdicts(rows, judge="neurofuzzy_commissioning")[0]
    assert not v["failed"] and v["nf_stuck"] == 0.01 and v["judge"] == "neurofuzzy_commissioning"
    assert "### Targets (neuro-fuzzy (paper config, commissioning in C), per case)" in mc.family_markdown(
        rows, "x", judge="neurofuzzy_commissioning"
    )


def test_family_cli_resumes_an_interrupted_run(tmp_path, capsys):
    from fricomp import bench
    from fricomp.sweep import run_sweep

    specs = mc.family_specs(cases=2, seed=1, controllers=("pi", "coulomb_ff"))
    state = bench.sweep_state_file(tmp_path / "family-drives")
    run_sweep(specs[:3], mc.family_case, state, workers=1, progress=False)  # killed after 3 of 4
    argv = "montecarlo --family drives --cases 2 --controllers pi,coulomb_ff --workers 1 --judge coulomb_ff".split()
    argv += ["--out", str(tmp_path)]
    assert main(argv) == 0
    assert "1 cases computed, 3 resumed" in capsys.readouterr().out
    assert not state.exists() and (tmp_path / "family-drives" / "summary.md").exists()


def test_the_wider_draw_widens_the_family_and_runs(capsys):
    """bench/beyond_family.py: each case is the family's with J, B, friction, lag and delay redrawn on the
    wider ranges docs/learning.md quotes, and the script runs end to end (2 cases, 1 worker)."""
    mod = bench_scripts.load("beyond_family")
    draws = [mod.draw(7, i) for i in range(200)]
    j = [d["inertia_factor"] for d in draws]
    assert min(j) < 0.5 and max(j) > 3.0 and all(0.2 <= x <= 10.0 for x in j)  # beyond the family's 0.5-3
    assert max(d["delay"] for d in draws) == 4 and max(d["torque_lag"] for d in draws) > 0.005
    base = mc.family_draw(7, 3, "drives")
    assert {k: v for k, v in mod.draw(7, 3).items() if k not in mod.WIDENED} == {
        k: v for k, v in base.items() if k not in mod.WIDENED
    }
    assert mod.main(["--cases", "2", "--workers", "1"]) == 0
    assert "of 2 cases flagged" in capsys.readouterr().out


def test_the_wider_draws_heavy_coarse_case_is_not_called_a_wiring_fault(capsys):
    """docs/learning.md, beyond the family: case 38 (J x8.6, 9.5 ms lag, 3 periods of delay, 2^14 encoder) is
    wired the right way round, yet its fit comes out negative 1.5 s into the excitation. That was GAIN_SIGN, the
    drive left as a PI; now the torque's work on the shaft (fc_commission.c) says the wiring is right, the
    excitation goes on, and it compensates at a fraction of PI's RMS, with the default dither and with 0.5 N·m."""
    mod = bench_scripts.load("beyond_family")
    for dither in ([], ["--excite-dither", "0.5"]):
        assert mod.main(["--only", "38", "--workers", "1", *dither]) == 0
        out = capsys.readouterr().out
        assert "38: J×8.56" in out and "| COMPENSATE, RMS x0." in out and "0 of 1 cases flagged" in out
        rms = float(out.split("RMS x")[1].split(",")[0])
        assert rms < 0.5
    p = mod.draw(7, 38)
    ts_over_j = 0.001 / mc.family_plant(p).inertia
    gain = float(out.split("identified gain ")[1].split()[0])
    assert gain > 5 * ts_over_j  # what passes is no model of the plant's first sample: the learning copes anyway


def test_the_core_fit_of_the_lag_agrees_with_its_python_reference():
    """bench/lag_fit.py --reference 10 2 (docs/learning.md, tenth round): the same fit as the core's, from the
    response the core deconvolved, with the model simulated in 64 substeps a period where the core simulates 8
    for 3 periods and recurs after them. On seed 2's first 40 cases it finds the core's lag in most, and
    within 0.5 ms (two steps of the grid) in all; the ninth round's fit over all 16 lags (0, 4) does not."""
    mod = bench_scripts.load("lag_fit")
    core = [mod.identified((2, case)) for case in range(40)]
    try:
        mod.REFERENCE = (10, 2.0)
        ref = [mod.identified((2, case)) for case in range(40)]
        mod.REFERENCE = (0, 4.0)
        ninth = [mod.identified((2, case)) for case in range(40)]
    finally:
        mod.REFERENCE = None
    pairs = [(c["lag"], r["lag"], n["lag"]) for c, r, n in zip(core, ref, ninth) if c["lag"] is not None]
    assert len(pairs) >= 38
    diff = np.array([abs(c - r) for c, r, _ in pairs])
    assert np.mean(diff < 1e-9) >= 0.8 and diff.max() <= 0.5e-3 + 1e-9
    assert max(abs(c - n) for c, _, n in pairs) > 0.5e-3


def test_the_preview_script_reproduces_the_familys_run_without_preview(capsys):
    """bench/preview_reference.py (docs/learning.md, tenth round): with factor 0 its scored run is the family's
    own (seed 1 case 134: 9.3 ms stuck per crossing against PI's 4), and the reference previewed by the
    identified latency moves that stuck time."""
    mod = bench_scripts.load("preview_reference")
    assert mod.main(["--seed", "1", "--only", "134", "--factors", "0", "1.5", "--workers", "1"]) == 0
    out = capsys.readouterr().out.splitlines()
    family = mc.family_case({"family": "drives", "seed": 1, "case": 134, "controller": "neurofuzzy"})
    stuck = 1e3 * family["stuck_time_per_crossing"]
    assert out[0].startswith("factor 0: ") and f"134 ({stuck:.1f} / 4 ms, n 0, worse than PI)" in out[0]
    n = int(out[1].split(", n ")[1].split(")")[0].split(",")[0])
    assert out[1].startswith("factor 1.5: ") and n == 9 and f"({stuck:.1f} /" not in out[1]


def test_the_ablation_script_builds_every_variant_and_prints_the_ratios(capsys):
    """bench/ablation_drives.py (docs/learning.md's second to fourth rounds): every named variant is a
    controller the C core accepts, and one case runs end to end with the NF/PI ratio quantiles."""
    from fricomp.runtime import ControllerRuntime

    mod = bench_scripts.load("ablation_drives")
    try:
        for make in mod.VARIANTS.values():
            ControllerRuntime(make(1))  # raises on a configuration the core refuses
        assert mod.main(["--seed", "2", "--only", "0", "--workers", "1", "--ratios"]) == 0
    finally:
        mc._family_controller = mod._family_controller  # the script swaps the sweep's runner
        del sys.modules["ablation_drives"]
    out = capsys.readouterr().out
    assert "| default | 1 |" in out and "max NF/PI: median" in out


def test_the_kick_after_a_breakaway_is_where_the_maximum_error_is_lost():
    """docs/learning.md, fifth round: seed 4 case 117 (0.05 Hz triangle, 3.8 ms of latency, J x0.56) was worse
    than PI on the maximum error only, and bench/breakaway_kick.py says why: the maximum is the kick within a
    few latencies after the reversal, the size of (F_s - F_c) L / J, with the learned level at or above F_s.
    That is the controller without the lead on the actuator's lag (lag_lead 0); with the default's lead the
    PI's answer to the kick reaches the shaft sooner and the case is no longer worse than PI (eighth round)."""
    mod = bench_scripts.load("breakaway_kick")
    try:
        mod.with_lag_lead(0.0)
        a = mod.anatomy(4, 117)
    finally:
        mod.with_lag_lead(None)
    assert a["reference"] == "triangle" and a["after"] == "crossing"
    assert a["neurofuzzy"] > (1 + mc.WORSE_MARGIN) * a["pi"]
    assert 0 < a["at"] < 10 * a["latency"]
    assert a["level"] >= a["breakaway"] > a["coulomb"]
    kick = a["kick"][a["direction"]]
    assert kick == pytest.approx((a["breakaway"] - a["coulomb"]) * a["latency"] / a["inertia"])
    assert 0.7 * a["neurofuzzy"] < kick < 1.3 * a["neurofuzzy"]
    led = mod.anatomy(4, 117)
    assert led["pi"] == a["pi"] and led["neurofuzzy"] < a["pi"] < a["neurofuzzy"]


def test_the_fit_of_the_actuator_lag_follows_the_familys_true_lag(capsys):
    """docs/learning.md, ninth and tenth rounds: commissioning's fit of the current-loop lag
    (identification["lag"]), run through the excitation of seed 2's 200 family cases (bench/lag_fit.py), against
    each case's true tau. With the ideal sensor or 2^16-2^20 encoders the lags above 1 ms come out 0.85-1.15 x tau
    at the median; through 2^14-2^15 encoders about half of tau, found in most cases. No lagless plant's
    (tau < 0.5 ms) is found above 0.5 ms: the fit over the rise only (the tenth round's window) no longer trades
    the lag for the decay's shape, which found up to 2.75 ms there (1.5 ms through a 2^14 encoder, where its lead
    cost RMS). The eighth round's fit gave medians of 0.46, 0.37 and 0."""
    mod = bench_scripts.load("lag_fit")
    rows = [mod.identified((2, case)) for case in range(200)]
    rows = [r for r in rows if r["lag"] is not None]
    assert len(rows) >= 195
    for name, member in mod.CLASSES.items():
        sub = [r for r in rows if member(r["bits"])]
        ratio = np.array([r["lag"] / r["tau"] for r in sub if r["tau"] > 1e-3])
        lagless = np.array([r["lag"] for r in sub if r["tau"] < 0.5e-3])
        assert ratio.size >= 20 and lagless.size >= 3, name
        if name.startswith("2^14"):
            assert 0.3 <= np.median(ratio) <= 1.0, (name, np.median(ratio))
            assert np.mean(ratio == 0) <= 0.2, name
        else:
            assert 0.85 <= np.median(ratio) <= 1.15, (name, np.median(ratio))
            assert np.quantile(ratio, 0.9) <= 1.4, name
        assert lagless.max() <= 0.5e-3, name
    assert mod.main(["--seeds", "2", "--cases", "12", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "| ideal sensor |" in out and "| 2^16-2^20 encoders |" in out
