"""Signal names in one place (fricomp.signals, read from fc_sim_outputs_t) and Result as a typed dataclass."""

import dataclasses

import numpy as np
import pytest

import fricomp as fc
from fricomp import presets, progress, signals
from fricomp._c import ffi


def test_signals_are_the_c_output_struct():
    c = [name for name, f in ffi.typeof("fc_sim_outputs_t").fields if f.type.item.cname in ("double", "float")]
    assert list(signals.SIGNALS) == c
    assert set(signals.RECORDED) | set(signals.ON_REQUEST) == set(signals.SIGNALS)


def test_result_is_a_dataclass_with_a_field_per_signal():
    names = {f.name: f for f in dataclasses.fields(fc.Result)}
    assert set(signals.SIGNALS) <= set(names)
    res = fc.Simulation(fc.Plant(), fc.PIController()).run(np.ones(50), true_jacobian=True)
    for name in signals.SIGNALS:
        assert getattr(res, name).shape == (50,), name
    assert "velocity" not in vars(type(res))  # a field of each instance, not a class attribute set by hand


def test_csv_columns_come_from_signals(tmp_path):
    sim = fc.Simulation(presets.paper_plant(), fc.NeuroFuzzyController())
    nf = sim.run(np.ones(20))
    assert tuple(nf.columns()) == signals.COLUMNS
    pi = fc.Simulation(presets.paper_plant(), fc.PIController()).run(np.ones(20), true_jacobian=True)
    assert tuple(pi.columns()) == tuple(c for c in signals.COLUMNS if c not in signals.NEUROFUZZY_ONLY) + (
        "true_jacobian",
    )
    pi.to_csv(tmp_path / "pi.csv")
    header = (tmp_path / "pi.csv").read_text().splitlines()[0].split(",")
    assert header == list(pi.columns())


def test_window_and_concatenation_keep_every_field():
    sim = fc.Simulation(presets.paper_plant(), fc.PIController())
    whole = sim.run(np.ones(300), true_jacobian=True)
    w = whole.window(0.1, 0.2)
    assert w.t.size == 100 and w.t[0] == pytest.approx(0.1)
    for f in dataclasses.fields(fc.Result):
        a, b = getattr(whole, f.name), getattr(w, f.name)
        if isinstance(a, np.ndarray):
            assert np.array_equal(a[100:200], b), f.name
        else:
            assert a == b, f.name
    sim.reset()
    parts = progress.run_chunked(sim, np.ones(300), chunk=70, true_jacobian=True)
    for name in signals.SIGNALS + ("t", "reference", "load", "faults"):
        assert np.array_equal(getattr(parts, name), getattr(whole, name)), name


def test_concatenation_keeps_a_divergence():
    """A run joined from chunks reports the plant's divergence as one run does (it diverges in the third chunk)."""
    plant = fc.Plant(torque_limit=float("inf"), damping=0.0)
    ctrl = fc.PIController(pi=fc.PI(kp=1e3, ki=0.0, output_limit=float("inf")))
    reference = np.concatenate([np.zeros(250), np.full(100, 1e6)])
    one = fc.Simulation(plant, ctrl).run(reference)
    joined = progress.run_chunked(fc.Simulation(plant, ctrl), reference, chunk=100)
    assert one.diverged and joined.diverged
    assert (joined.plant_faults, joined.divergence_signal) == (one.plant_faults, one.divergence_signal)
    assert joined.divergence_time == pytest.approx(one.divergence_time) == pytest.approx(0.251)
    assert joined.first_nonfinite() == one.first_nonfinite() == ("velocity", 251)
