"""The controller configurations: the PI, the neuro-fuzzy networks, self-commissioning and the controller kinds.

Plain frozen dataclasses; :meth:`Controller.c_config` copies one into the C core's
``fc_controller_config_t``, which the runtimes (:mod:`fricomp.runtime`) hand to the core.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from fricomp._c import lib
from fricomp.marshal import Member, Struct, c_choices, named, new, real, same_named

__all__ = [
    "PI",
    "NNI",
    "NFN",
    "Commission",
    "Plausibility",
    "Controller",
    "PIController",
    "OracleController",
    "NeuroFuzzyController",
    "LEARNING_LAWS",
]

INF = float("inf")


@dataclass(frozen=True)
class PI:
    """The linear controller T1 = Kp e + Ki ∫e (paper: Kp = 4, Ki = 2).

    ∫e is the time integral [rad] (backward Euler, I += Ts e), so Ki is in N·m/rad.

    Parameters
    ----------
    kp : float, default 4
    ki : float, default 2
    output_limit : float, default 10
        Limit of the whole command |T| [N·m].
    anti_windup : bool, default True
        Conditional integration while saturated.
    """

    kp: float = 4.0
    ki: float = 2.0
    output_limit: float = 10.0
    anti_windup: bool = True

    C_TABLE: ClassVar[Struct] = Struct("fc_pi_config_t", same_named("fc_pi_config_t", booleans=("anti_windup",)))


@dataclass(frozen=True)
class NNI:
    """Neural-network identifier of eqs. (3)-(6).

    The paper's form is ``torque_scale = velocity_scale = 1`` and ``use_bias = False``.

    Parameters
    ----------
    hidden : int, default 5
    rate : float, default 0.015
        eta, per sample.
    use_bias : bool, default False
    torque_scale, velocity_scale : float, default 1
        Inputs are divided by these (extension; 1 = the paper's raw signals).
    init_range : float, default 0.5
        Initial weights uniform in ±init_range.
    seed : int, default 1
    """

    hidden: int = 5
    rate: float = 0.015
    use_bias: bool = False
    torque_scale: float = 1.0
    velocity_scale: float = 1.0
    init_range: float = 0.5
    seed: int = 1

    C_TABLE: ClassVar[Struct] = Struct("fc_nni_config_t", same_named("fc_nni_config_t", booleans=("use_bias",)))


@dataclass(frozen=True)
class NFN:
    """Neuro-fuzzy network of eq. (8) with inputs [e, ∫e, sgn(w)].

    Parameters
    ----------
    terms : tuple of 3 int, default (3, 3, 2)
        Gaussian terms per input; the rule layer is their full grid.
    input_scale : tuple of 3 float, default (1, 1, 1)
        Inputs are divided by these before the memberships.
    output_scale : float, default 1
        T2 = output_scale · Σ w_k φ_k [N·m].
    centres, widths : sequence of 3 sequences, optional
        Initial m_ij, σ_ij (scaled units); default evenly on [-1, 1], width = spacing.
    weights : sequence of float, optional
        Initial w_k; default 0.
    rate_weight, rate_centre, rate_width : float
        η_c = 0.015, η_m = 0.01, η_σ = 0.012 (paper).
    width_floor : float, default 0.05
    weight_limit : float, default 100
    centre_limit : float, default 3
    """

    terms: Sequence[int] = (3, 3, 2)
    input_scale: Sequence[float] = (1.0, 1.0, 1.0)
    output_scale: float = 1.0
    centres: Sequence[Sequence[float]] | None = None
    widths: Sequence[Sequence[float]] | None = None
    weights: Sequence[float] | None = None
    rate_weight: float = 0.015
    rate_centre: float = 0.01
    rate_width: float = 0.012
    width_floor: float = 0.05
    weight_limit: float = 100.0
    centre_limit: float = 3.0

    @property
    def rules(self) -> int:
        """Rule nodes: the product of the terms."""
        return int(np.prod(self.terms))

    def c_default(self):
        """The core's default layout (``fc_nfn_default_config``) for these terms, over which the fields are written."""
        terms = list(self.terms) if isinstance(self.terms, (tuple, list, np.ndarray)) else []
        ok = len(terms) == lib.FC_NFN_INPUTS
        ok = ok and all(isinstance(t, (int, np.integer)) and -(2**31) <= t < 2**31 for t in terms)
        # a wrong type or shape is refused while the fields are written, a wrong count by the C core
        return lib.fc_nfn_default_config(*([int(t) for t in terms] if ok else (1, 1, 1)))

    C_TABLE: ClassVar[Struct] = Struct(
        "fc_nfn_config_t",
        (
            Member("terms", shape=(lib.FC_NFN_INPUTS,)),
            Member("input_scale", shape=(lib.FC_NFN_INPUTS,)),
            Member("output_scale"),
            Member("centres", "centre", shape=lambda n: (lib.FC_NFN_INPUTS, n.terms)),
            Member("widths", "width", shape=lambda n: (lib.FC_NFN_INPUTS, n.terms)),
            Member("weights", "weight", shape=lambda n: (n.rules,)),
            *named("rate_weight", "rate_centre", "rate_width", "width_floor", "weight_limit", "centre_limit"),
        ),
        default=lambda n: n.c_default(),
    )


_COMMISSION_DEFAULT = lib.fc_commission_default_config()
_PLAUSIBILITY_DEFAULT = lib.fc_plausibility_default_config()


@dataclass(frozen=True)
class Commission:
    """Self-commissioning of a neuro-fuzzy controller (``fc_commission_config_t``, csrc/fricomp/fc_commission.h).

    With ``enable`` the untrained controller first excites the plant itself for
    ``excite_time`` (its own reference: seeded velocity levels in ±``excite_amplitude``
    held ``excite_hold``, plus a ±``excite_dither`` torque dither; the caller's
    reference is ignored meanwhile), identifies the torque -> velocity gain (NNI and a
    least-squares ARX fit), checks it (torque excitation, time moving, run-away, sign,
    range, uncertainty), then learns on the caller's reference for ``learn_time`` and
    compensates. A failed check leaves a PI with ``FC_FAULT_IDENTIFICATION``. Every
    default below is read from the C core's ``fc_commission_default_config()``; see the
    header for each field's unit and range. The default ``enable = False`` is the paper's
    path (pre-training by :mod:`fricomp.protocol` instead).

    Parameters
    ----------
    enable : bool, default False
    excite_time : float, default 10
        [s]
    excite_amplitude : float, default 1.5
        [rad/s]
    excite_hold : float, default 0.5
        [s]
    excite_dither : float, default 1
        [N·m]
    learn_time : float, default 20
        [s]; excitation + learning: 30 s of plant time.
    floor_fraction : float, default 0.8
        The NFN update's Jacobian floor becomes this × the identified gain (0 = keep ``jacobian_min``).
    horizon_time : float, default 0.02
        [s] horizon of the step-response gain checked against ``gain_min``/``gain_max``.
    gain_min, gain_max : float, default 1e-3, 1e3
        [(rad/s)/(N·m)]
    max_gain_uncertainty : float, default 0.5
        Standard error / gain at most.
    min_torque_std : float, default 0.05
        [N·m]
    moving_velocity : float, default 0.05
        [rad/s]
    min_moving_fraction : float, default 0.3
    runaway_factor : float, default 4
        The excitation stops (reason RUNAWAY) when |w| > runaway_factor × (excite_amplitude +
        moving_velocity) for ``runaway_time``; a run-away in both directions (the PI loop oscillating)
        with ``retune_radius`` on first starts it again under Kp, Ki × 1/sqrt(2), to 1/4 of the gains
        (``identification["retries"]``).
    runaway_time : float, default 0.1
        [s]
    retune_radius : float, default 0.97
        In [0, 1), 0 = off. Identification passed, the identified plant under the PI's Kp is checked: if its
        slowest closed-loop pole has a modulus above this (a loop close to oscillating, e.g. a light plant with
        a current-loop lag and a delay), Kp and Ki are scaled down by 1/sqrt(2) at a time (to 1/4 at most)
        until it has not: a drive's auto-tune. A loop the fit already shows growing is stepped down during the
        excitation (every 0.5 s); a failed identification keeps the configured gains.
        ``ControllerRuntime.identification`` reports ``loop_radius``, ``pi_scale``, ``retuned_radius`` and
        ``retries``.
    """

    enable: bool = bool(_COMMISSION_DEFAULT.enable)
    excite_time: float = float(_COMMISSION_DEFAULT.excite_time)
    excite_amplitude: float = float(_COMMISSION_DEFAULT.excite_amplitude)
    excite_hold: float = float(_COMMISSION_DEFAULT.excite_hold)
    excite_dither: float = float(_COMMISSION_DEFAULT.excite_dither)
    learn_time: float = float(_COMMISSION_DEFAULT.learn_time)
    floor_fraction: float = float(_COMMISSION_DEFAULT.floor_fraction)
    horizon_time: float = float(_COMMISSION_DEFAULT.horizon_time)
    gain_min: float = float(_COMMISSION_DEFAULT.gain_min)
    gain_max: float = float(_COMMISSION_DEFAULT.gain_max)
    max_gain_uncertainty: float = float(_COMMISSION_DEFAULT.max_gain_uncertainty)
    min_torque_std: float = float(_COMMISSION_DEFAULT.min_torque_std)
    moving_velocity: float = float(_COMMISSION_DEFAULT.moving_velocity)
    min_moving_fraction: float = float(_COMMISSION_DEFAULT.min_moving_fraction)
    runaway_factor: float = float(_COMMISSION_DEFAULT.runaway_factor)
    runaway_time: float = float(_COMMISSION_DEFAULT.runaway_time)
    retune_radius: float = float(_COMMISSION_DEFAULT.retune_radius)

    C_TABLE: ClassVar[Struct] = Struct("fc_commission_config_t", same_named("fc_commission_config_t", ("enable",)))


@dataclass(frozen=True)
class Plausibility:
    """Plausibility checks of the measurement (``fc_plausibility_config_t``, csrc/fricomp/fc_commission.h).

    With ``enable`` a measurement that implies an acceleration beyond what the torque
    limit can produce through the identified gain (``FC_FAULT_IMPLAUSIBLE_ACCELERATION``),
    a speed beyond ``max_velocity`` (``FC_FAULT_IMPLAUSIBLE_VELOCITY``), a reading frozen
    at a non-zero value while the command moved, or at rest under several times the
    shaft's breakaway torque (``FC_FAULT_FROZEN_MEASUREMENT``) or a
    speed persistently opposite to a large torque (``FC_FAULT_SIGN_INCONSISTENT``)
    raises that fault; the sample and ``hold_samples`` after it are not learned from.
    A reading implausibly far from the last plausible one (acceleration, speed), or a
    missing one (NaN, inf, ``FC_FAULT_NONFINITE_INPUT``) outside the excitation, is
    replaced by that last plausible reading for up to ``stand_in_time`` in a row, so one
    spike or dropout does not reach the PI, and T2 goes on with it; a flagged reading the
    controller acts on as it is (frozen, sign-inconsistent, a run of spikes longer than
    that) gets T2 = 0 for it and the ``hold_samples`` after it. Defaults are read from
    ``fc_plausibility_default_config()``.

    Parameters
    ----------
    enable : bool, default False
    max_acceleration : float, default inf
        [rad/s²]; inf = derived from commissioning (``accel_margin`` × 2 T_limit × gain per
        sample + 10 × the fit's residual), no bound without it.
    accel_margin : float, default 2
    max_velocity : float, default inf
        [rad/s]; inf = none.
    frozen_time : float, default 0.05
        [s]
    frozen_torque_fraction : float, default 0.2
        Of the torque limit: how far the command must move while the reading is frozen.
    sign_time : float, default 0.2
        [s] time constant of the running average of sgn(w)·sgn(T).
    sign_threshold : float, default -0.5
    sign_velocity : float, default 0.2
        [rad/s]
    sign_torque_fraction : float, default 0.1
    hold_samples : int, default 3
    stand_in_time : float, default 0.005
        [s], at most ``FC_PLAUSIBILITY_STAND_IN_MAX`` (1 s); 0 = the PI acts on every finite
        reading, and a missing one gives 0 N·m (as with ``enable`` off).
    stall_factor : float, default 3
        A reading at rest (within 0.1 × ``Commission.moving_velocity``) for more than
        ``stall_time`` while the torque one way exceeds this × the shaft's breakaway torque that
        way is ``FC_FAULT_FROZEN_MEASUREMENT`` (a dropout that reads 0, or a locked rotor): not
        learned from, no T2, until the reading moves beyond ``moving_velocity`` or the torque
        falls to the breakaway torque. The breakaway torque is the largest torque the shaft
        stood under through a stick of ``stall_time`` or more that ended in ``stall_time`` of
        readings moving that way (plausible readings since the last restart, outside the
        excitation); until then the direction is not checked. 0 = off.
    stall_time : float, default 0.01
        [s]
    residual_factor : float, default 8
        A reading at rest (as for ``stall_factor``) farther from the NNI's one-step
        prediction than this × the RMS of its residual (over the last second of plausible
        readings) plus ``accel_margin`` × the larger of the identified gain and the NNI's own
        answer to torque × (twice the largest breakaway torque seen + the torque's recent
        swing), a stop the model cannot explain, is ``FC_FAULT_IMPLAUSIBLE_ACCELERATION`` and
        stood in for like a spike: a moving shaft that suddenly reads 0 is caught at its first
        sample, not after ``stall_time``. Armed once a second of plausible readings and a
        breakaway have been seen since the last restart, outside the excitation. 0 = off.
    """

    enable: bool = bool(_PLAUSIBILITY_DEFAULT.enable)
    max_acceleration: float = float(_PLAUSIBILITY_DEFAULT.max_acceleration)
    accel_margin: float = float(_PLAUSIBILITY_DEFAULT.accel_margin)
    max_velocity: float = float(_PLAUSIBILITY_DEFAULT.max_velocity)
    frozen_time: float = float(_PLAUSIBILITY_DEFAULT.frozen_time)
    frozen_torque_fraction: float = float(_PLAUSIBILITY_DEFAULT.frozen_torque_fraction)
    sign_time: float = float(_PLAUSIBILITY_DEFAULT.sign_time)
    sign_threshold: float = float(_PLAUSIBILITY_DEFAULT.sign_threshold)
    sign_velocity: float = float(_PLAUSIBILITY_DEFAULT.sign_velocity)
    sign_torque_fraction: float = float(_PLAUSIBILITY_DEFAULT.sign_torque_fraction)
    hold_samples: int = int(_PLAUSIBILITY_DEFAULT.hold_samples)
    stand_in_time: float = float(_PLAUSIBILITY_DEFAULT.stand_in_time)
    stall_factor: float = float(_PLAUSIBILITY_DEFAULT.stall_factor)
    stall_time: float = float(_PLAUSIBILITY_DEFAULT.stall_time)
    residual_factor: float = float(_PLAUSIBILITY_DEFAULT.residual_factor)

    C_TABLE: ClassVar[Struct] = Struct("fc_plausibility_config_t", same_named("fc_plausibility_config_t", ("enable",)))


@dataclass(frozen=True)
class Controller:
    """Base of every controller: the same PI plus a compensation torque T2.

    ``dither`` adds seeded uniform noise in ±dither [N·m] to the command
    (identification excitation).
    """

    name: ClassVar[str] = ""
    kind_id: ClassVar[int] = -1
    pi: PI = field(default_factory=PI)
    dither: float = 0.0
    dither_seed: int = 1

    C_TABLE: ClassVar[Struct] = Struct(
        "fc_controller_config_t",
        (Member("kind_id", "kind"), Member("pi"), *named("dither", "dither_seed")),
        default=lambda _: lib.fc_controller_default_config(),
    )

    def c_config(self, period: float):
        """A new C ``fc_controller_config_t`` holding this controller at control period ``period`` [s]."""
        cfg = new(self, "controller")
        cfg.period = real(period, "controller.period")
        return cfg

    def replace(self, **changes):
        """A copy with the given fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class PIController(Controller):
    """PI alone (baseline (a))."""

    name: ClassVar[str] = "pi"
    kind_id: ClassVar[int] = lib.FC_CONTROLLER_PI


@dataclass(frozen=True)
class OracleController(Controller):
    """PI plus exact cancellation of the simulator's true friction: an upper bound, not a controller."""

    name: ClassVar[str] = "oracle"
    kind_id: ClassVar[int] = lib.FC_CONTROLLER_ORACLE


_LAWS = c_choices("fc_nfc_law_t", "FC_NFC_LAW_")
LEARNING_LAWS = tuple(_LAWS)
"""Names of the NFN learning laws, in the order of the core's fc_nfc_law_t (read from it)."""
_BOOLS = ("sign_at_rest_from_error", "error_from_plant", "reference_direction")


@dataclass(frozen=True)
class NeuroFuzzyController(Controller):
    """PI plus the NFN trained online through the NNI (the paper's controller).

    Parameters
    ----------
    nfn : NFN
    nni : NNI
    learn_nfn, learn_nni : bool, default True
        Online learning of each network.
    jacobian_min, jacobian_max : float, default -inf, inf
        Clamp of the NNI Jacobian used by the NFN update (extension; none in the paper).
    sign_deadband : float, default 0
        sgn(w) = 0 while |w| <= this [rad/s].
    sign_at_rest_from_error : bool, default False
        At rest (|w| <= sign_deadband) feed the NFN sgn(e) instead of 0: the direction
        the shaft must break away in (extension; the paper's sgn(0) = 0 says nothing).
    error_from_plant : bool, default False
        Use w_d - w instead of the paper's w_d - w-hat as the NFN's error.
    rest_sign_level : float, default 1
        With ``sign_at_rest_from_error``, the third input at rest is this × sgn(e) (> 0):
        a level apart from the moving rules' ±1 gives breaking away rules of its own.
    low_speed_velocity : float, default 0
        > 0: while moving the third input is sgn(w)·(1 + max(0, 1 − |w|/this)) [rad/s], ±1 at
        speed and ±2 towards rest, so rules at ±2 can learn the low-speed (Stribeck) rise.
    law : {"indirect", "sign", "normalised", "feedback_error", "hybrid"}, default "indirect"
        The NFN's learning law (docs/learning.md): the paper's e_c·∂ŵ/∂T, e_c times the
        sign of ``gain``, e_c / ``gain``, or the PI output T1 as the teaching torque.
    gain : float, default 0
        Identified plant gain [(rad/s)/(N·m)] for the laws other than "indirect"; 0 = not
        identified (they then do not learn).
    normalise : float, default 0
        NLMS: the step is divided by (normalise + s_o²·Σφ²) when > 0 (not for "indirect").
    rest_gain : float, default 0
        "hybrid" at rest teaches with rest_gain·e [N·m/(rad/s)] once at rest for more than
        ``rest_samples`` samples (before that, and with 0, the PI's Kp).
    rest_samples : int, default 0
    viscous_rate : float, default 0
        > 0 (laws "feedback_error" and "hybrid"): T2 also holds a learned viscous feedforward
        b·w_d on the reference velocity, b += viscous_rate·g·w_d while the shaft moves, so the
        NFN's levels learn the friction and not B·|w| as well (they overshoot at reversals
        otherwise); 0 = none (paper). The learned b: ``fricomp.ControllerRuntime.viscous``.
    viscous_limit : float, default 0
        b stays within [0, viscous_limit] [N·m·s/rad].
    tuned_period : float, default 0
        > 0: the control period [s] the per-sample settings of the learning law were chosen
        at; at another period the controller rescales them (teaching steps × period /
        tuned_period, ``rest_samples`` × tuned_period / period), so they learn as fast per
        second and wait as long at 100 Hz as at 1 kHz. 0 = per sample as given (paper).
        The default controller has 0.001, the period its settings were measured at.
    tuned_torque_limit : float, default 0
        > 0: the PI output limit [N·m] the torque-valued settings were chosen for; the C
        controller rescales them by s = ``pi.output_limit`` / tuned_torque_limit when it is
        initialised (× s the NFN's weight bound and initial weights, ``rest_gain``,
        ``viscous_limit``, the NNI's torque scale, commissioning's dither and torque floor;
        ÷ s ``gain``, the Jacobian bounds and commissioning's gain bounds), so a drive with
        s × the torques is controlled as this one. Set ``pi.output_limit`` to the drive's
        torque limit. 0 = as given (paper). The default controller has 10, its PI's limit.
    tuned_latency : float, default 0
        > 0 (with ``tuned_period`` and commissioning): the latest response [s] that pace was
        chosen for. When commissioning identifies a loop that answers later
        (``identification["latency"]``: a delay of whole periods, a slow current loop, a slow
        rate), the law is paced as if tuned at tuned_period × latency / tuned_latency (smaller
        teaching steps, a longer rest wait). Saved and loaded with the trained parameters
        (``commissioning.latency``). 0 = never (paper). The default controller has 0.01.
    lag_lead : float, default 0
        Within [0, 1] (with commissioning): a lead on the command against the actuator's lag.
        When commissioning identifies a first-order lag τ between command and torque
        (``identification["lag"]``: a current loop), the PI's part goes out as
        T1 + a·(T1 − T1_prev), a = lag_lead × τ / period (at most 3; the added term at most
        0.1 × the torque limit), while learning and compensating: the PI's answer to the
        shaft's kick after a breakaway reaches it sooner. Saved and loaded with the trained
        parameters (``commissioning.lag``). 0 = none (paper). The default controller has 0.5.
    hold_deadband : float, default 0
        > 0: while the reference is at rest (|w_d| ≤ this) [rad/s], T2 = 0 and nothing is
        learned: a reference at rest asks for no motion (friction helps hold or stop the
        shaft), and T2's direction would follow the sensor's noise.
    reference_direction : bool, default False
        While the shaft moves against the reference (outside ``hold_deadband``), T2's
        direction input is sgn(w_d) instead of sgn(w): T2 brakes a shaft moving the wrong
        way instead of driving it on (positive feedback with a learned level above the
        friction).
    jacobian_floor_fraction : float, optional
        Not a C setting: when given, :func:`fricomp.protocol.run_case` sets
        ``jacobian_min`` to this fraction of the Jacobian identified in pre-training.
    commission : Commission, default Commission() (off)
        Self-commissioning in the C core (:class:`Commission`).
    plausibility : Plausibility, default Plausibility() (off)
        Measurement plausibility checks in the C core (:class:`Plausibility`).
    """

    name: ClassVar[str] = "neurofuzzy"
    kind_id: ClassVar[int] = lib.FC_CONTROLLER_NEUROFUZZY
    nfn: NFN = field(default_factory=NFN)
    nni: NNI = field(default_factory=NNI)
    learn_nfn: bool = True
    learn_nni: bool = True
    jacobian_min: float = -INF
    jacobian_max: float = INF
    sign_deadband: float = 0.0
    sign_at_rest_from_error: bool = False
    error_from_plant: bool = False
    rest_sign_level: float = 1.0
    low_speed_velocity: float = 0.0
    law: str = "indirect"
    gain: float = 0.0
    normalise: float = 0.0
    rest_gain: float = 0.0
    rest_samples: int = 0
    viscous_rate: float = 0.0
    viscous_limit: float = 0.0
    tuned_period: float = 0.0
    tuned_torque_limit: float = 0.0
    tuned_latency: float = 0.0
    lag_lead: float = 0.0
    hold_deadband: float = 0.0
    reference_direction: bool = False
    jacobian_floor_fraction: float | None = None
    commission: Commission = field(default_factory=Commission)
    plausibility: Plausibility = field(default_factory=Plausibility)

    C_TABLE: ClassVar[Struct] = Controller.C_TABLE.extend(
        Member("nfn", "neurofuzzy.nfn"),
        Member("nni", "neurofuzzy.nni"),
        *named("learn_nfn", "learn_nni", prefix="neurofuzzy.", booleans=("learn_nfn", "learn_nni")),
        *named("jacobian_min", "jacobian_max", "sign_deadband", prefix="neurofuzzy."),
        *named("sign_at_rest_from_error", "error_from_plant", prefix="neurofuzzy.", booleans=_BOOLS),
        Member("commission", "neurofuzzy.commission"),
        Member("plausibility", "neurofuzzy.plausibility"),
        Member("law", "neurofuzzy.law", choices=_LAWS, what="learning law"),
        *named("gain", "normalise", "rest_gain", "rest_samples", "rest_sign_level", prefix="neurofuzzy."),
        Member("low_speed_velocity", "neurofuzzy.low_speed_velocity"),
        *named("viscous_rate", "viscous_limit", "hold_deadband", prefix="neurofuzzy."),
        *named("tuned_period", "tuned_torque_limit", "tuned_latency", "lag_lead", prefix="neurofuzzy."),
        *named("reference_direction", prefix="neurofuzzy.", booleans=_BOOLS),
    )
