"""Friction models: configuration objects for the C core's ``fc_friction_*``.

Every model is a frozen dataclass in SI units of the motor axis (torque in N·m,
velocity in rad/s). The formulas are in ``csrc/fricomp/fc_friction.h`` and in
``docs/models.md``; the values are evaluated by the C core, never in Python.

Examples
--------
>>> from fricomp.friction import Stribeck
>>> f = Stribeck(coulomb=0.3, breakaway=0.5, stribeck_velocity=0.05)
>>> round(f.steady(1.0), 6)          # far beyond the Stribeck region: Coulomb level
0.3
>>> round(f.steady(-1e-9), 6)        # just below zero velocity: breakaway level
-0.5
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import ClassVar

import numpy as np

from fricomp._c import lib
from fricomp.marshal import Member, Struct, named, new

__all__ = [
    "Friction",
    "NoFriction",
    "Coulomb",
    "Stribeck",
    "Asymmetric",
    "LuGre",
    "Dahl",
    "TanhCoulomb",
    "Table",
    "MODELS",
    "from_dict",
]


def _side(prefix: str = "") -> tuple[Member, ...]:
    """The rows of one side of Stribeck parameters (``fc_friction_side_t``), under ``prefix``."""
    return (
        *named("coulomb", "breakaway", "stribeck_velocity", prefix=prefix),
        Member("exponent", prefix + "stribeck_exponent"),
        Member("viscous", prefix + "viscous"),
    )


_SIDE = Struct("fc_friction_side_t", _side())
# a model with one Coulomb level: it is also its breakaway level (stiction at F_c)
_LEVEL = Member("coulomb", ("positive.coulomb", "positive.breakaway"))
_VISCOUS = Member("viscous", "positive.viscous")


@dataclass(frozen=True)
class Friction:
    """Base class. ``name`` is the key used in TOML files (``model = "..."``)."""

    name: ClassVar[str] = ""
    model_id: ClassVar[int] = 0

    C_TABLE: ClassVar[Struct] = Struct(
        "fc_friction_config_t", (Member("model_id", "model"),), default=lambda _: lib.fc_friction_default_config()
    )

    def c_config(self):
        """A new C ``fc_friction_config_t`` holding this model."""
        return new(self, "friction")

    def steady(self, velocity):
        """Steady-state friction torque [N·m] at constant velocity (C ``fc_friction_steady``).

        Parameters
        ----------
        velocity : float or array_like
            Velocity [rad/s].

        Returns
        -------
        float or numpy.ndarray
            The friction characteristic, the curve of the paper's Fig. 1.
        """
        cfg = self.c_config()
        v = np.asarray(velocity, dtype=float)
        out = np.array([lib.fc_friction_steady(cfg, float(x)) for x in v.ravel()]).reshape(v.shape)
        return float(out) if out.ndim == 0 else out

    def to_dict(self) -> dict:
        """``{"model": name, **parameters}``, the form of a TOML ``[plant.friction]`` table."""
        d = {"model": self.name}
        for f in fields(self):
            val = getattr(self, f.name)
            if isinstance(val, Friction):
                val = {k: v for k, v in val.to_dict().items() if k != "model"}
            elif isinstance(val, tuple):
                val = list(val)
            d[f.name] = val
        return d

    @property
    def has_stiction(self) -> bool:
        """True for models with set-valued friction at rest (Coulomb, Stribeck, asymmetric, table)."""
        return bool(lib.fc_friction_has_stiction(self.c_config()))

    def breakaway_level(self, direction: int = 1) -> float:
        """Breakaway torque at rest for motion in ``direction`` (+1/-1) [N·m]; 0 without stiction."""
        return float(lib.fc_friction_breakaway(self.c_config(), 1 if direction >= 0 else -1))


@dataclass(frozen=True)
class NoFriction(Friction):
    """No friction beyond the plant's viscous B."""

    name: ClassVar[str] = "none"
    model_id: ClassVar[int] = lib.FC_FRICTION_NONE


@dataclass(frozen=True)
class Coulomb(Friction):
    """Viscous + Coulomb friction, T_f = F_c sgn(w) + F_v w, with stiction at F_c.

    Parameters
    ----------
    coulomb : float
        F_c [N·m], >= 0.
    viscous : float, default 0
        F_v [N·m·s/rad], >= 0, in addition to the plant's B.
    """

    name: ClassVar[str] = "coulomb"
    model_id: ClassVar[int] = lib.FC_FRICTION_COULOMB
    coulomb: float = 0.3
    viscous: float = 0.0

    C_TABLE: ClassVar[Struct] = Friction.C_TABLE.extend(_LEVEL, _VISCOUS)


@dataclass(frozen=True)
class Stribeck(Friction):
    """Stribeck friction with breakaway and true stiction (the paper's eq. 2).

    T_f = sgn(w) [F_c + (F_s - F_c) exp(-|w/w_s|^delta)] + F_v w; at rest the shaft
    sticks while |T - T_d| <= F_s. The nonlinear term vanishes beyond a critical
    velocity of about 3 w_s.

    Parameters
    ----------
    coulomb : float
        F_c [N·m], >= 0.
    breakaway : float
        F_s [N·m], >= F_c.
    stribeck_velocity : float
        w_s [rad/s], > 0.
    exponent : float, default 2
        delta [-], > 0.
    viscous : float, default 0
        F_v [N·m·s/rad], >= 0.
    """

    name: ClassVar[str] = "stribeck"
    model_id: ClassVar[int] = lib.FC_FRICTION_STRIBECK
    coulomb: float = 0.3
    breakaway: float = 0.5
    stribeck_velocity: float = 0.05
    exponent: float = 2.0
    viscous: float = 0.0

    C_TABLE: ClassVar[Struct] = Friction.C_TABLE.extend(*_side("positive."))


@dataclass(frozen=True)
class Asymmetric(Friction):
    """Stribeck friction with separate parameters for positive and negative velocity."""

    name: ClassVar[str] = "asymmetric"
    model_id: ClassVar[int] = lib.FC_FRICTION_ASYMMETRIC
    positive: Stribeck = field(default_factory=lambda: Stribeck(0.3, 0.5, 0.05))
    negative: Stribeck = field(default_factory=lambda: Stribeck(0.2, 0.35, 0.05))

    C_TABLE: ClassVar[Struct] = Friction.C_TABLE.extend(
        Member("positive", table=_SIDE), Member("negative", table=_SIDE)
    )


@dataclass(frozen=True)
class LuGre(Friction):
    """LuGre dynamic friction (Canudas de Wit, Olsson, Åström, Lischinsky 1995).

    dz/dt = w - sigma0 |w| z / g(w), g(w) = F_c + (F_s - F_c) exp(-|w/w_s|^delta),
    T_f = sigma0 z + sigma1 dz/dt + F_v w.

    Parameters
    ----------
    coulomb, breakaway, stribeck_velocity, exponent, viscous
        As for :class:`Stribeck`; ``coulomb`` must be > 0.
    stiffness : float
        sigma0 [N·m/rad], > 0. Stiff bristles are integrated with more RK4 sub-steps,
        chosen per period from sqrt(sigma0/J) near rest and sigma0 |w| / F_c while
        sliding (see "Stiffness" in ``csrc/fricomp/fc_plant.h``); a stiffness that would
        need more than the core's maximum at the control period is refused
        (``FC_ERR_STIFF``).
    damping : float
        sigma1 [N·m·s/rad], >= 0.
    """

    name: ClassVar[str] = "lugre"
    model_id: ClassVar[int] = lib.FC_FRICTION_LUGRE
    coulomb: float = 0.3
    breakaway: float = 0.5
    stribeck_velocity: float = 0.05
    stiffness: float = 100.0
    damping: float = 0.3
    exponent: float = 2.0
    viscous: float = 0.0

    C_TABLE: ClassVar[Struct] = Friction.C_TABLE.extend(*_side("positive."), *named("stiffness", "damping"))


@dataclass(frozen=True)
class Dahl(Friction):
    """Dahl friction: dF/dt = sigma0 w |1 - sgn(w) F/F_c|^alpha sgn(1 - sgn(w) F/F_c).

    Parameters
    ----------
    coulomb : float
        F_c [N·m], > 0.
    stiffness : float
        sigma0 [N·m/rad], > 0; stiff bristles take more RK4 sub-steps, as for :class:`LuGre`.
    exponent : float, default 1
        alpha [-], >= 1.
    viscous : float, default 0
        F_v [N·m·s/rad], >= 0.
    """

    name: ClassVar[str] = "dahl"
    model_id: ClassVar[int] = lib.FC_FRICTION_DAHL
    coulomb: float = 0.3
    stiffness: float = 100.0
    exponent: float = 1.0
    viscous: float = 0.0

    C_TABLE: ClassVar[Struct] = Friction.C_TABLE.extend(
        _LEVEL, Member("stiffness"), Member("exponent", "dahl_exponent"), _VISCOUS
    )


@dataclass(frozen=True)
class TanhCoulomb(Friction):
    """Smooth Coulomb approximation T_f = F_c tanh(w/epsilon) + F_v w (no stiction).

    Small epsilon makes the plant stiff: RK4 needs a sub-step below about
    2.8 J epsilon / F_c.
    """

    name: ClassVar[str] = "tanh"
    model_id: ClassVar[int] = lib.FC_FRICTION_TANH
    coulomb: float = 0.3
    velocity_scale: float = 0.05
    viscous: float = 0.0

    C_TABLE: ClassVar[Struct] = Friction.C_TABLE.extend(_LEVEL, Member("velocity_scale", "tanh_velocity"), _VISCOUS)


@dataclass(frozen=True)
class Table(Friction):
    """A user-given friction curve T_f = sgn(w) interp(|w|) + F_v w, stiction at torque[0].

    Parameters
    ----------
    velocity : sequence of float
        Speeds [rad/s]; first 0, strictly increasing, at most FC_TABLE_MAX points.
    torque : sequence of float
        Friction magnitude [N·m] >= 0 at each speed (linear in between, constant after).
    """

    name: ClassVar[str] = "table"
    model_id: ClassVar[int] = lib.FC_FRICTION_TABLE
    velocity: Sequence[float] = (0.0, 0.05, 0.2, 1.0)
    torque: Sequence[float] = (0.5, 0.35, 0.3, 0.3)
    viscous: float = 0.0

    def __post_init__(self):
        # tuples of floats (hashable, exact in to_dict); anything else is refused by name when marshalled
        for name in ("velocity", "torque"):
            values = getattr(self, name)
            if isinstance(values, (list, tuple, np.ndarray)):
                object.__setattr__(self, name, tuple(_as_float(v) for v in values))

    C_TABLE: ClassVar[Struct] = Friction.C_TABLE.extend(
        Member("velocity", "table_size", length=True),
        Member("velocity", "table_velocity", shape=(None,)),
        Member("torque", "table_torque", shape=lambda t: (len(t.velocity),)),
        _VISCOUS,
    )


def _as_float(value):
    real = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
    return float(value) if real else value


MODELS: dict[str, type[Friction]] = {
    cls.name: cls for cls in (NoFriction, Coulomb, Stribeck, Asymmetric, LuGre, Dahl, TanhCoulomb, Table)
}


def from_dict(d: dict) -> Friction:
    """Build a model from ``{"model": name, **parameters}`` (no validation of values)."""
    d = dict(d)
    cls = MODELS[d.pop("model")]
    if cls is Asymmetric:
        return Asymmetric(positive=Stribeck(**d["positive"]), negative=Stribeck(**d["negative"]))
    return cls(**d)
