"""The Python friction objects (fricomp.friction): steady-state curves against the
documented formulas (written out again here, not taken from the package), breakaway
levels, the table's interpolation, and the to_dict/from_dict round trip.

The curves are evaluated by the C core (``fc_friction_steady``); the tolerance 1e-12
N·m is a few ulps of the torques involved (double build).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fricomp import friction as F

TOL = 1e-12
# speeds across the Stribeck region (w_s = 0.05 .. 0.08), both signs, and far beyond it
VELOCITIES = np.concatenate([-np.geomspace(5.0, 1e-6, 40), np.geomspace(1e-6, 5.0, 40)])


def sgn(w):
    return np.sign(w)


def stribeck_magnitude(speed, fc, fs, ws, delta):
    """g(|w|) = F_c + (F_s - F_c) exp(-|w/w_s|^delta)."""
    return fc + (fs - fc) * np.exp(-(np.abs(speed / ws) ** delta))


CURVES = [
    ("none", F.NoFriction(), lambda w: 0.0 * w),
    ("coulomb", F.Coulomb(coulomb=0.3, viscous=0.1), lambda w: 0.3 * sgn(w) + 0.1 * w),
    (
        "stribeck",
        F.Stribeck(coulomb=0.3, breakaway=0.5, stribeck_velocity=0.05, exponent=2.0, viscous=0.05),
        lambda w: sgn(w) * stribeck_magnitude(w, 0.3, 0.5, 0.05, 2.0) + 0.05 * w,
    ),
    (
        "stribeck-delta1.5",
        F.Stribeck(coulomb=0.2, breakaway=0.6, stribeck_velocity=0.08, exponent=1.5),
        lambda w: sgn(w) * stribeck_magnitude(w, 0.2, 0.6, 0.08, 1.5),
    ),
    (
        "asymmetric",
        F.Asymmetric(positive=F.Stribeck(0.3, 0.5, 0.05, 2.0, 0.01), negative=F.Stribeck(0.2, 0.35, 0.08, 1.0, 0.02)),
        lambda w: np.where(
            w > 0,
            stribeck_magnitude(w, 0.3, 0.5, 0.05, 2.0) + 0.01 * w,
            -stribeck_magnitude(w, 0.2, 0.35, 0.08, 1.0) + 0.02 * w,
        ),
    ),
    # LuGre at constant w: dz/dt = 0 gives z = sgn(w) g(w) / sigma0, so sigma1 drops out
    (
        "lugre",
        F.LuGre(coulomb=0.3, breakaway=0.5, stribeck_velocity=0.05, stiffness=200.0, damping=0.7, viscous=0.04),
        lambda w: sgn(w) * stribeck_magnitude(w, 0.3, 0.5, 0.05, 2.0) + 0.04 * w,
    ),
    # Dahl at constant w: F -> sgn(w) F_c
    ("dahl", F.Dahl(coulomb=0.3, stiffness=100.0, exponent=2.0, viscous=0.03), lambda w: 0.3 * sgn(w) + 0.03 * w),
    (
        "tanh",
        F.TanhCoulomb(coulomb=0.3, velocity_scale=0.02, viscous=0.05),
        lambda w: 0.3 * np.tanh(w / 0.02) + 0.05 * w,
    ),
    (
        "table",
        F.Table(velocity=(0.0, 0.05, 0.2, 1.0), torque=(0.5, 0.35, 0.3, 0.32), viscous=0.02),
        lambda w: sgn(w) * np.interp(np.abs(w), (0.0, 0.05, 0.2, 1.0), (0.5, 0.35, 0.3, 0.32)) + 0.02 * w,
    ),
]


@pytest.mark.parametrize("model, formula", [(m, f) for _, m, f in CURVES], ids=[c[0] for c in CURVES])
def test_steady_curve_matches_formula(model, formula):
    np.testing.assert_allclose(model.steady(VELOCITIES), formula(VELOCITIES), rtol=0, atol=TOL)
    # the curve is 0 at rest (the set-valued part is the plant's business)
    assert model.steady(0.0) == 0.0


@pytest.mark.parametrize("model", [m for _, m, _ in CURVES], ids=[c[0] for c in CURVES])
def test_steady_scalar_and_array_agree(model):
    values = model.steady(VELOCITIES)
    assert isinstance(model.steady(0.3), float)
    assert values.shape == VELOCITIES.shape
    assert model.steady(float(VELOCITIES[7])) == values[7]


BREAKAWAY = [
    # (model, has stiction, level for w > 0, level for w < 0)
    ("none", F.NoFriction(), False, 0.0, 0.0),
    ("coulomb", F.Coulomb(coulomb=0.3), True, 0.3, 0.3),
    ("stribeck", F.Stribeck(coulomb=0.3, breakaway=0.5), True, 0.5, 0.5),
    ("asymmetric", F.Asymmetric(positive=F.Stribeck(0.3, 0.5), negative=F.Stribeck(0.2, 0.35)), True, 0.5, 0.35),
    ("table", F.Table(velocity=(0.0, 0.1), torque=(0.45, 0.3)), True, 0.45, 0.45),
    ("lugre", F.LuGre(), False, 0.0, 0.0),
    ("dahl", F.Dahl(), False, 0.0, 0.0),
    ("tanh", F.TanhCoulomb(), False, 0.0, 0.0),
]


@pytest.mark.parametrize(
    "model, stiction, positive, negative", [b[1:] for b in BREAKAWAY], ids=[b[0] for b in BREAKAWAY]
)
def test_breakaway_levels(model, stiction, positive, negative):
    assert model.has_stiction is stiction
    assert model.breakaway_level(+1) == pytest.approx(positive, abs=TOL)
    assert model.breakaway_level(-1) == pytest.approx(negative, abs=TOL)


@pytest.mark.parametrize("model", [F.Stribeck(0.3, 0.5, 0.05), F.Table()], ids=["stribeck", "table"])
def test_stribeck_limit_at_rest_is_breakaway(model):
    """Approaching w = 0 the kinetic curve tends to the breakaway level on each side."""
    level = model.breakaway_level(1)
    assert model.steady(1e-9) == pytest.approx(level, abs=1e-6)
    assert model.steady(-1e-9) == pytest.approx(-level, abs=1e-6)


def test_stribeck_term_vanishes_beyond_critical_velocity():
    """Eq. (2): the nonlinear part is negligible beyond about 3 w_s (exp(-9) of F_s - F_c)."""
    f = F.Stribeck(coulomb=0.3, breakaway=0.5, stribeck_velocity=0.05)
    w = np.linspace(0.15, 5.0, 50)
    assert np.all(np.abs(f.steady(w) - 0.3) <= 0.2 * math.exp(-9) + TOL)


def test_table_interpolation():
    table = F.Table(velocity=(0.0, 0.1, 0.3, 1.0), torque=(0.6, 0.4, 0.2, 0.25))
    # exactly on the points
    np.testing.assert_allclose(table.steady(np.array([0.1, 0.3, 1.0])), [0.4, 0.2, 0.25], atol=TOL)
    # midpoints are the averages of the neighbours (linear), odd in w
    np.testing.assert_allclose(table.steady(np.array([0.05, 0.2, 0.65])), [0.5, 0.3, 0.225], atol=TOL)
    np.testing.assert_allclose(table.steady(np.array([-0.05, -0.2, -0.65])), [-0.5, -0.3, -0.225], atol=TOL)
    # a quarter of the way along a segment
    assert table.steady(0.15) == pytest.approx(0.4 + 0.25 * (0.2 - 0.4), abs=TOL)
    # constant beyond the last point
    np.testing.assert_allclose(table.steady(np.array([1.0, 2.0, 100.0])), 0.25, atol=TOL)
    assert table.breakaway_level(1) == pytest.approx(0.6, abs=TOL)


def test_table_coerces_sequences_to_tuples():
    table = F.Table(velocity=[0, 0.1], torque=np.array([0.5, 0.3]))
    assert table.velocity == (0.0, 0.1) and table.torque == (0.5, 0.3)
    assert hash(table) == hash(F.Table(velocity=(0.0, 0.1), torque=(0.5, 0.3)))


ROUND_TRIP = [
    F.NoFriction(),
    F.Coulomb(coulomb=0.25, viscous=0.01),
    F.Stribeck(coulomb=0.2, breakaway=0.45, stribeck_velocity=0.03, exponent=1.5, viscous=0.02),
    F.Asymmetric(positive=F.Stribeck(0.3, 0.5, 0.05, 2.0, 0.0), negative=F.Stribeck(0.1, 0.2, 0.07, 1.0, 0.03)),
    F.LuGre(
        coulomb=0.3, breakaway=0.5, stribeck_velocity=0.04, stiffness=150.0, damping=0.2, exponent=2.0, viscous=0.01
    ),
    F.Dahl(coulomb=0.35, stiffness=80.0, exponent=1.5, viscous=0.02),
    F.TanhCoulomb(coulomb=0.3, velocity_scale=0.01, viscous=0.0),
    F.Table(velocity=(0.0, 0.05, 0.2, 1.0), torque=(0.5, 0.35, 0.3, 0.3), viscous=0.05),
]


@pytest.mark.parametrize("model", ROUND_TRIP, ids=[m.name for m in ROUND_TRIP])
def test_to_dict_from_dict_round_trip(model):
    d = model.to_dict()
    assert d["model"] == model.name
    again = F.from_dict(d)
    assert again == model and type(again) is type(model)
    # and through JSON text, as a configuration file would carry it
    assert F.from_dict(json.loads(json.dumps(d))) == model
    # the same curve from the rebuilt object
    np.testing.assert_array_equal(again.steady(VELOCITIES), model.steady(VELOCITIES))


def test_models_registry_covers_every_model():
    assert set(F.MODELS) == {"none", "coulomb", "stribeck", "asymmetric", "lugre", "dahl", "tanh", "table"}
    for name, cls in F.MODELS.items():
        assert cls.name == name


def test_from_dict_rejects_unknown_model():
    with pytest.raises(KeyError):
        F.from_dict({"model": "viscous-only"})
