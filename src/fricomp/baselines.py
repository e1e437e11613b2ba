"""Model-based baseline compensators: Coulomb feedforward, LuGre observer, Friedland–Park.

Each is the paper's PI plus a compensation torque T2 computed by the C core
(``csrc/fricomp/fc_baselines.h``, where the equations and references are, and
``docs/baselines.md``). Every model parameter here is a *nominal* value the
designer believes in; it may differ from the simulated plant's, which is the
point of the comparison.

Examples
--------
>>> import fricomp as fc
>>> from fricomp.baselines import CoulombFeedforward
>>> plant = fc.Plant(friction=fc.friction.Coulomb(coulomb=0.3))
>>> ref = fc.reference.sine(4.0, 0.001, 1.0, 0.25)
>>> pi = fc.Simulation(plant, fc.PIController()).run(ref).metrics("sine")
>>> ff = fc.Simulation(plant, CoulombFeedforward(coulomb=0.3)).run(ref).metrics("sine")
>>> ff["stuck_time_per_crossing"] < 0.5 * pi["stuck_time_per_crossing"]
True
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from fricomp._c import lib
from fricomp.controllers import Controller
from fricomp.friction import LuGre
from fricomp.marshal import Member, Struct, c_choices, named

__all__ = ["CoulombFeedforward", "LuGreObserver", "FriedlandPark", "BASELINES", "estimate"]

# which velocity a baseline runs on: fc_velocity_source_t, {"reference": ..., "measured": ...}
_SOURCES = c_choices("fc_velocity_source_t", "FC_VELOCITY_")


@dataclass(frozen=True)
class CoulombFeedforward(Controller):
    """PI plus fixed Coulomb feedforward T2 = F̂_c·sgn(v_s) (baseline (c)).

    Parameters
    ----------
    coulomb : float, default 0.3
        The assumed Coulomb level F̂_c [N·m], >= 0 (possibly wrong on purpose).
    sign_source : {"reference", "measured"}, default "reference"
        Whose sign drives the feedforward: the reference w_d (no chatter on noise,
        breaks a stuck shaft away) or the measured velocity w.
    deadband : float, default 0
        T2 = 0 while |v_s| <= deadband [rad/s].
    pi, dither, dither_seed
        As for every :class:`fricomp.controllers.Controller`.
    """

    name: ClassVar[str] = "coulomb_ff"
    kind_id: ClassVar[int] = lib.FC_CONTROLLER_COULOMB_FF
    coulomb: float = 0.3
    sign_source: str = "reference"
    deadband: float = 0.0

    C_TABLE: ClassVar[Struct] = Controller.C_TABLE.extend(
        Member("coulomb", "baseline.coulomb_ff.coulomb"),
        Member("sign_source", "baseline.coulomb_ff.sign_source", choices=_SOURCES, what="sign source"),
        Member("deadband", "baseline.coulomb_ff.deadband"),
    )


@dataclass(frozen=True)
class LuGreObserver(Controller):
    """PI plus LuGre observer-based compensation (baseline (d); Canudas de Wit et al., IEEE TAC 1995).

    dẑ/dt = v − σ0|v|ẑ/g(v) − k·e, F̂ = σ0ẑ + σ1·dẑ/dt + σ2·v, T2 = F̂, with
    e = w − w_d the velocity tracking error and v the measured velocity.

    Parameters
    ----------
    model : fricomp.friction.LuGre, default LuGre()
        Nominal LuGre parameters (F_c > 0, F_s, w_s, δ, σ0, σ1 and σ2 = ``viscous``).
    gain : float, default 1
        Observer gain k [-], >= 0 (0: open-loop LuGre model).
    velocity_source : {"measured", "reference"}, default "measured"
        The velocity v the observer runs on.
    pi, dither, dither_seed
        As for every :class:`fricomp.controllers.Controller`.
    """

    name: ClassVar[str] = "lugre_observer"
    kind_id: ClassVar[int] = lib.FC_CONTROLLER_LUGRE_OBSERVER
    model: LuGre = field(default_factory=LuGre)
    gain: float = 1.0
    velocity_source: str = "measured"

    C_TABLE: ClassVar[Struct] = Controller.C_TABLE.extend(
        # the nominal LuGre model's parameters, by the observer's member names
        *(Member(f"model.{n}", f"baseline.lugre.{n}") for n in ("coulomb", "breakaway", "stribeck_velocity")),
        Member("model.exponent", "baseline.lugre.stribeck_exponent"),
        *(Member(f"model.{n}", f"baseline.lugre.{n}") for n in ("stiffness", "damping", "viscous")),
        Member("gain", "baseline.lugre.gain"),
        Member("velocity_source", "baseline.lugre.velocity_source", choices=_SOURCES, what="velocity source"),
    )


@dataclass(frozen=True)
class FriedlandPark(Controller):
    """PI plus adaptive Coulomb compensation by Friedland & Park's reduced-order observer (baseline (e)).

    â = z − k|w|^μ, ż = kμ|w|^(μ−1)·[u − B·w − â·sgn(w)]·sgn(w)/J, T2 = â·sgn(w),
    with u the applied torque and nominal J, B (IEEE TAC 37(10), 1992).

    Parameters
    ----------
    gain : float, default 0.05
        k [N·m/(rad/s)^μ], > 0. The estimate converges at the rate kμ|w|^(μ−1)/J.
    exponent : float, default 2
        μ [-], > 0.
    inertia : float, default 0.0143
        Nominal J [kg·m²], > 0.
    damping : float, default 0.9385
        Nominal B [N·m·s/rad], >= 0.
    initial_estimate : float, default 0
        â(0) [N·m].
    estimate_limit : float, default 10
        â is projected onto [0, estimate_limit] [N·m] (``inf`` for none).
    velocity_floor : float, default 1e-3
        Floor of |w| in |w|^(μ−1) when μ < 1 [rad/s], > 0.
    deadband : float, default 0
        T2 = 0 while |w| <= deadband [rad/s].
    pi, dither, dither_seed
        As for every :class:`fricomp.controllers.Controller`.

    Examples
    --------
    >>> import fricomp as fc
    >>> sim = fc.Simulation(fc.Plant(friction=fc.friction.Coulomb(coulomb=0.3)), FriedlandPark())
    >>> _ = sim.run(fc.reference.sine(8.0, 0.001, 1.0, 0.25))
    >>> 0.2 < estimate(sim) < 0.4
    True
    """

    name: ClassVar[str] = "friedland_park"
    kind_id: ClassVar[int] = lib.FC_CONTROLLER_FRIEDLAND_PARK
    gain: float = 0.05
    exponent: float = 2.0
    inertia: float = 0.0143
    damping: float = 0.9385
    initial_estimate: float = 0.0
    estimate_limit: float = 10.0
    velocity_floor: float = 1e-3
    deadband: float = 0.0

    C_TABLE: ClassVar[Struct] = Controller.C_TABLE.extend(
        *named("gain", "exponent", "inertia", "damping", prefix="baseline.friedland_park."),
        *named("initial_estimate", "estimate_limit", "velocity_floor", "deadband", prefix="baseline.friedland_park."),
    )


BASELINES = {cls.name: cls for cls in (CoulombFeedforward, LuGreObserver, FriedlandPark)}


def estimate(sim) -> float:
    """The baseline observer's current estimate: F̂ [N·m] (LuGre) or â [N·m] (Friedland–Park).

    Parameters
    ----------
    sim : fricomp.Simulation
        A simulation whose controller is a baseline (0 for Coulomb feedforward).
    """
    return float(lib.fc_controller_baseline_estimate(sim._controller_ptr()))
