"""Plant, sensor and controller configurations, and the closed-loop simulation.

The objects here are plain frozen dataclasses; ``Simulation`` copies them into the
C core's structs (``fc_sim_config_t``), lets the core validate them, and runs
whole trajectories in C (``fc_sim_run``): no per-sample Python.

Examples
--------
>>> import fricomp as fc
>>> sim = fc.Simulation(fc.Plant(friction=fc.friction.Stribeck()), fc.PIController())
>>> res = sim.run(fc.reference.step(duration=2.0, period=sim.period, amplitude=1.0))
>>> bool(0.7 < res.velocity[-1] < 1.0)
True
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass, field
from typing import ClassVar, Optional, Sequence

import numpy as np

from fricomp import params
from fricomp._c import CoreError, check, ffi, lib
from fricomp.friction import Friction, NoFriction

__all__ = [
    "Plant",
    "Armature",
    "Sensor",
    "PI",
    "NNI",
    "NFN",
    "Commission",
    "Plausibility",
    "Controller",
    "PIController",
    "NeuroFuzzyController",
    "OracleController",
    "Simulation",
    "ControllerRuntime",
    "PlantLoop",
    "CoreError",
    "Fault",
]

INF = float("inf")


@dataclass(frozen=True)
class Armature:
    """The armature circuit of a DC motor, L di/dt = V - R i - K_e w, shaft torque T = K_t i.

    Defaults are the C core's (``fc_plant_default_config``): a motor able to give the
    paper plant its 10 N·m (20 A at K_t = 0.5) from a 48 V supply, and a current PI
    tuned by pole-zero cancellation for a 500 Hz loop (kp = 2π·500·L, ki = 2π·500·R):
    a 0.32 ms current-loop lag.

    Parameters
    ----------
    mode : {"current_pi", "voltage"}, default "current_pi"
        ``current_pi``: the plant's input is a torque command [N·m] (saturated to the
        plant's ``torque_limit``), turned into the current reference T/K_t of a PI in the
        drive with voltage limit. ``voltage``: the plant's input is the armature voltage
        [V] itself, saturated to ±``voltage_limit`` (``torque_limit`` unused).
    inductance : float, default 2e-3
        L [H], > 0.
    resistance : float, default 1
        R [Ω], >= 0.
    torque_constant : float, default 0.5
        K_t [N·m/A], > 0.
    emf_constant : float, default 0.5
        K_e [V·s/rad], >= 0 (equal to K_t in SI units for a DC motor).
    voltage_limit : float, default 48
        V_max [V], > 0 (``inf`` for none).
    current_kp : float, default 6.283
        Drive current PI proportional gain [V/A], >= 0.
    current_ki : float, default 3141.6
        Drive current PI integral gain [V/(A·s)], >= 0.
    """

    mode: str = "current_pi"
    inductance: float = 2e-3
    resistance: float = 1.0
    torque_constant: float = 0.5
    emf_constant: float = 0.5
    voltage_limit: float = 48.0
    current_kp: float = 2 * np.pi * 500 * 2e-3
    current_ki: float = 2 * np.pi * 500 * 1.0

    MODES: ClassVar[dict] = {"current_pi": lib.FC_ARMATURE_CURRENT_PI, "voltage": lib.FC_ARMATURE_VOLTAGE}

    def fill(self, cfg) -> None:
        """Write into the C core's ``fc_armature_config_t``."""
        cfg.mode = self.MODES.get(self.mode, 99)
        cfg.inductance = self.inductance
        cfg.resistance = self.resistance
        cfg.torque_constant = self.torque_constant
        cfg.emf_constant = self.emf_constant
        cfg.voltage_limit = self.voltage_limit
        cfg.current_kp = self.current_kp
        cfg.current_ki = self.current_ki


@dataclass(frozen=True)
class Plant:
    """DC motor of eq. (1), J dw/dt = -B w + T - T_f - T_d; paper values from eq. (13).

    The torque T reaches the shaft through an actuator: by default the paper's ideal
    one (T = the saturated command, at once); optionally after a transport delay,
    through a first-order lag, or through the armature circuit (``csrc/fricomp/fc_plant.h``).

    Parameters
    ----------
    inertia : float, default 0.0143
        J [kg·m²], > 0.
    damping : float, default 0.9385
        B [N·m·s/rad], >= 0.
    torque_limit : float, default 10
        Actuator saturation [N·m], > 0 (``inf`` for none).
    substeps : int, default 10
        RK4 sub-steps per control period (raised automatically where the plant is stiff).
    initial_velocity : float, default 0
        w(0) [rad/s].
    friction : Friction, default NoFriction()
        The friction model (see :mod:`fricomp.friction`).
    torque_lag : float, default 0
        Time constant τ [s] of a first-order torque (current-loop) lag,
        τ dT/dt = T_c - T; >= 0, 0 = none. Not together with ``armature``.
    delay : int, default 0
        Computation/transport delay [control periods], 0..``lib.FC_MAX_DELAY``:
        the command of sample k acts during period k + delay.
    armature : Armature, optional
        Simulate the armature circuit (see :class:`Armature`); None = no circuit.
    """

    inertia: float = 0.0143
    damping: float = 0.9385
    torque_limit: float = 10.0
    substeps: int = 10
    initial_velocity: float = 0.0
    friction: Friction = field(default_factory=NoFriction)
    torque_lag: float = 0.0
    delay: int = 0
    armature: Optional[Armature] = None

    def fill(self, cfg) -> None:
        """Write these settings into the C core's ``fc_plant_config_t`` (used by :class:`Simulation`)."""
        cfg.inertia = self.inertia
        cfg.damping = self.damping
        cfg.torque_limit = self.torque_limit
        cfg.substeps = int(self.substeps)
        cfg.initial_velocity = self.initial_velocity
        cfg.friction = lib.fc_friction_default_config()
        self.friction.fill(cfg.friction)
        cfg.torque_lag = self.torque_lag
        cfg.delay = int(self.delay)
        cfg.armature = lib.fc_plant_default_config().armature
        if self.armature is not None:
            self.armature.fill(cfg.armature)

    def replace(self, **changes) -> "Plant":
        """A copy with the given fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)

    def state_space(self):
        """The linear part (friction and saturation left out) as a python-control ``StateSpace``.

        Input: the torque command (the armature voltage in ``voltage`` mode); output: w.
        States: w; plus the shaft torque T with a torque lag; plus the current i (and the
        drive's PI state [V] in ``current_pi`` mode) with the armature. The delay is not a
        finite-dimensional state: :meth:`discrete` includes it exactly.

        Examples
        --------
        >>> import fricomp as fc
        >>> fc.Plant(torque_lag=0.002).state_space().nstates
        2
        """
        import control

        J, B = self.inertia, self.damping
        if self.armature is not None:
            a = self.armature
            L, R, Kt, Ke = a.inductance, a.resistance, a.torque_constant, a.emf_constant
            if a.mode == "voltage":
                # x = [w, i]: J w' = -B w + Kt i, L i' = V - R i - Ke w
                A = [[-B / J, Kt / J], [-Ke / L, -R / L]]
                return control.ss(A, [[0.0], [1.0 / L]], [[1.0, 0.0]], [[0.0]])
            # x = [w, i, x_I], i_ref = T/Kt, V = kp (i_ref - i) + x_I, x_I' = ki (i_ref - i)
            kp, ki = a.current_kp, a.current_ki
            A = [[-B / J, Kt / J, 0.0], [-Ke / L, -(R + kp) / L, 1.0 / L], [0.0, -ki, 0.0]]
            Bm = [[0.0], [kp / (Kt * L)], [ki / Kt]]
            return control.ss(A, Bm, [[1.0, 0.0, 0.0]], [[0.0]])
        if self.torque_lag > 0:
            tau = self.torque_lag
            # x = [w, T]: J w' = -B w + T, tau T' = T_c - T
            return control.ss([[-B / J, 1.0 / J], [0.0, -1.0 / tau]], [[0.0], [1.0 / tau]], [[1.0, 0.0]], [[0.0]])
        return control.ss([[-B / J]], [[1.0 / J]], [[1.0]], [[0.0]])

    def transfer_function(self):
        """The linear part as a python-control ``TransferFunction`` (command -> velocity).

        1/(J s + B) for the ideal actuator, times 1/(τ s + 1) with a torque lag, the
        armature's closed current loop with one; the delay is left out (see :meth:`discrete`).

        Examples
        --------
        >>> import fricomp as fc
        >>> G = fc.Plant().transfer_function()
        >>> round(float(G.dcgain()), 4)
        1.0655
        """
        import control

        if self.armature is None and self.torque_lag == 0:
            return control.tf([1.0], [self.inertia, self.damping])
        return control.minreal(control.ss2tf(self.state_space()), verbose=False)

    def discrete(self, period: float):
        """Zero-order-hold discretisation at ``period`` [s] (python-control ``TransferFunction``),
        with the delay as z^-delay."""
        import control

        G = self.transfer_function().sample(period, method="zoh")
        if self.delay:
            G = G * control.tf([1.0], [1.0] + [0.0] * int(self.delay), period)
        return G


@dataclass(frozen=True)
class Sensor:
    """Velocity measurement.

    Parameters
    ----------
    kind : {"ideal", "encoder"}, default "ideal"
        ``encoder`` differentiates the quantised position over the control period.
    counts_per_rev : float, default 4096
        Encoder counts per revolution (after quadrature).
    noise_std : float, default 0
        Standard deviation of additive Gaussian velocity noise [rad/s].
    seed : int, default 1
        Noise seed.
    """

    kind: str = "ideal"
    counts_per_rev: float = 4096.0
    noise_std: float = 0.0
    seed: int = 1

    KINDS: ClassVar[dict] = {"ideal": lib.FC_SENSOR_IDEAL, "encoder": lib.FC_SENSOR_ENCODER}

    def fill(self, cfg) -> None:
        """Write these settings into the C core's ``fc_sensor_config_t`` (used by :class:`Simulation`)."""
        cfg.kind = self.KINDS.get(self.kind, 99)
        cfg.counts_per_rev = self.counts_per_rev
        cfg.noise_std = self.noise_std
        cfg.seed = int(self.seed) & 0xFFFFFFFF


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

    def fill(self, cfg) -> None:
        """Write these settings into the C core's ``fc_pi_config_t`` (used by :class:`Simulation`)."""
        cfg.kp = self.kp
        cfg.ki = self.ki
        cfg.output_limit = self.output_limit
        cfg.anti_windup = 1 if self.anti_windup else 0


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

    def fill(self, cfg) -> None:
        """Write these settings into the C core's ``fc_nni_config_t`` (used by :class:`Simulation`)."""
        cfg.hidden = int(self.hidden)
        cfg.rate = self.rate
        cfg.use_bias = 1 if self.use_bias else 0
        cfg.torque_scale = self.torque_scale
        cfg.velocity_scale = self.velocity_scale
        cfg.init_range = self.init_range
        cfg.seed = int(self.seed) & 0xFFFFFFFF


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
    centres: Optional[Sequence[Sequence[float]]] = None
    widths: Optional[Sequence[Sequence[float]]] = None
    weights: Optional[Sequence[float]] = None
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
        """The core's default layout (fc_nfn_default_config) for these terms."""
        terms = [int(t) for t in self.terms]
        ok = len(terms) == lib.FC_NFN_INPUTS and all(1 <= t <= lib.FC_NFN_MAX_TERMS for t in terms)
        return lib.fc_nfn_default_config(*(terms if ok else (1, 1, 1)))

    def fill(self, cfg) -> None:
        """Write into a ``fc_nfn_config_t`` that holds :meth:`c_default`."""
        terms = [int(t) for t in self.terms]
        if len(terms) != lib.FC_NFN_INPUTS or any(not 1 <= t <= lib.FC_NFN_MAX_TERMS for t in terms):
            cfg.terms[0] = 0  # rejected by the core as FC_ERR_SIZE
            return
        for i in range(3):
            cfg.input_scale[i] = self.input_scale[i]
            for j in range(terms[i]):
                if self.centres is not None:
                    cfg.centre[i][j] = self.centres[i][j]
                if self.widths is not None:
                    cfg.width[i][j] = self.widths[i][j]
        if self.weights is not None:
            for k, w in enumerate(self.weights[: lib.FC_NFN_MAX_RULES]):
                cfg.weight[k] = w
        cfg.output_scale = self.output_scale
        cfg.rate_weight = self.rate_weight
        cfg.rate_centre = self.rate_centre
        cfg.rate_width = self.rate_width
        cfg.width_floor = self.width_floor
        cfg.weight_limit = self.weight_limit
        cfg.centre_limit = self.centre_limit


def _c_fields(ctype) -> tuple:
    """The field names of a C struct (a type name or a ctype), in declaration order (from the core's headers)."""
    t = ffi.typeof(ctype) if isinstance(ctype, str) else ctype
    return tuple(name for name, _ in t.fields)


def _fill_fields(obj, cfg) -> None:
    for name in _c_fields(ffi.typeof(cfg)):
        value = getattr(obj, name)
        setattr(cfg, name, int(value) if isinstance(value, bool) else value)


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
        moving_velocity) for ``runaway_time``.
    runaway_time : float, default 0.1
        [s]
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

    def fill(self, cfg) -> None:
        """Write into a ``fc_commission_config_t``."""
        _fill_fields(self, cfg)


@dataclass(frozen=True)
class Plausibility:
    """Plausibility checks of the measurement (``fc_plausibility_config_t``, csrc/fricomp/fc_commission.h).

    With ``enable`` a measurement that implies an acceleration beyond what the torque
    limit can produce through the identified gain (``FC_FAULT_IMPLAUSIBLE_ACCELERATION``),
    a speed beyond ``max_velocity`` (``FC_FAULT_IMPLAUSIBLE_VELOCITY``), a reading frozen
    at a non-zero value while the command moved (``FC_FAULT_FROZEN_MEASUREMENT``) or a
    speed persistently opposite to a large torque (``FC_FAULT_SIGN_INCONSISTENT``)
    raises that fault; the sample and ``hold_samples`` after it are not learned from
    and get T2 = 0. Defaults are read from ``fc_plausibility_default_config()``.

    Parameters
    ----------
    enable : bool, default False
    max_acceleration : float, default inf
        [rad/s²]; inf = derived from commissioning (``accel_margin`` × 2 T_limit × gain per
        sample + 10 × the fit's residual), no bound without it.
    accel_margin : float, default 4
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

    def fill(self, cfg) -> None:
        """Write into a ``fc_plausibility_config_t``."""
        _fill_fields(self, cfg)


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

    def fill(self, cfg) -> None:
        """Write these settings into the C core's ``fc_controller_config_t`` (used by :class:`Simulation`)."""
        cfg.kind = self.kind_id
        self.pi.fill(cfg.pi)
        cfg.dither = self.dither
        cfg.dither_seed = int(self.dither_seed) & 0xFFFFFFFF

    def c_config(self, period: float):
        """A new C ``fc_controller_config_t`` holding this controller at control period ``period`` [s]."""
        cfg = ffi.new("fc_controller_config_t *", lib.fc_controller_default_config())
        cfg.period = period
        self.fill(cfg)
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


LEARNING_LAWS = ("indirect", "sign", "normalised", "feedback_error", "hybrid")
"""Names of the NFN learning laws, in the order of the core's fc_nfc_law_t."""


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
    jacobian_floor_fraction: Optional[float] = None
    commission: Commission = field(default_factory=Commission)
    plausibility: Plausibility = field(default_factory=Plausibility)

    def fill(self, cfg) -> None:
        super().fill(cfg)
        n = cfg.neurofuzzy
        n.nfn = self.nfn.c_default()
        self.nfn.fill(n.nfn)
        self.nni.fill(n.nni)
        n.learn_nfn = 1 if self.learn_nfn else 0
        n.learn_nni = 1 if self.learn_nni else 0
        n.jacobian_min = self.jacobian_min
        n.jacobian_max = self.jacobian_max
        n.sign_deadband = self.sign_deadband
        n.sign_at_rest_from_error = 1 if self.sign_at_rest_from_error else 0
        n.error_from_plant = 1 if self.error_from_plant else 0
        self.commission.fill(n.commission)
        self.plausibility.fill(n.plausibility)
        # an unknown name is passed as -1, which the core rejects (FC_ERR_CONTROLLER)
        n.law = LEARNING_LAWS.index(self.law) if self.law in LEARNING_LAWS else -1
        n.gain = self.gain
        n.normalise = self.normalise
        n.rest_gain = self.rest_gain
        n.rest_samples = int(self.rest_samples)
        n.rest_sign_level = self.rest_sign_level
        n.low_speed_velocity = self.low_speed_velocity


def _c_constants(prefix: str) -> dict:
    """``{NAME: value}`` of the C core's constants ``<prefix>NAME`` as cffi exports them (the C owns the values)."""
    return {n[len(prefix) :]: int(getattr(lib, n)) for n in dir(lib) if n.startswith(prefix)}


def _c_enum(type_name: str, prefix: str) -> dict:
    """The members of the C enum ``type_name``, prefix stripped; empty when this core has no such type."""
    try:
        elements = ffi.typeof(type_name).relements
    except ffi.error:
        return {}
    return {k[len(prefix) :]: int(v) for k, v in sorted(elements.items(), key=lambda kv: kv[1])}


Fault = enum.IntFlag("Fault", {k: v for k, v in _c_constants("FC_FAULT_").items() if v}, module=__name__)
Fault.__doc__ = """The controller's sticky fault bits, one flag per ``FC_FAULT_*`` constant of the C core.

``Fault(0)`` is no fault; test one with ``Fault.SATURATED in rt.faults``. An ``int``,
so a logged mask converts back with ``Fault(mask)``.
"""

_PHASES = _c_enum("fc_phase_t", "FC_PHASE_")
_REASONS = _c_enum("fc_commission_reason_t", "FC_COMMISSION_")
if _PHASES:
    Phase = enum.IntEnum("Phase", _PHASES, module=__name__)
    Phase.__doc__ = """Self-commissioning phase of a controller (``FC_PHASE_*`` of the C core).

    NONE: no commissioning (the paper's path, PI, baselines); EXCITE: the controller
    drives its own excitation and identifies the plant (the caller's reference is
    ignored); LEARN: identification passed, the NFN learns and compensates;
    COMPENSATE: commissioned, or trained parameters loaded; FAILED: identification
    failed its checks, the controller stays a PI with ``Fault.IDENTIFICATION``
    (``commission_reason`` says which check).
    """
    CommissionReason = enum.IntEnum("CommissionReason", _REASONS, module=__name__)
    CommissionReason.__doc__ = "Which identification check failed (``FC_COMMISSION_*``); OK while none has."
    __all__ += ["Phase", "CommissionReason"]


def _core(name: str):
    fn = getattr(lib, name, None)
    if fn is None:  # pragma: no cover - only with a core built before self-commissioning
        raise NotImplementedError(f"this build of the C core has no {name}; reinstall fricomp")
    return fn


_IDENTIFICATION_FIELDS = (
    "valid",
    "gain",
    "peak_lag",
    "gain_std",
    "one_step_gain",
    "horizon_gain",
    "horizon",
    "nni_jacobian",
    "torque_std",
    "velocity_std",
    "moving_fraction",
    "residual_std",
    "max_velocity_step",
)


class _ControllerOps:
    """Learning switches, faults, commissioning state and parameter save/load shared by the runtimes."""

    def _controller_ptr(self):  # pragma: no cover - overridden
        raise NotImplementedError

    def set_learning(self, nfn: bool = True, nni: bool = True) -> None:
        """Freeze (False) or unfreeze (True) online learning of each network."""
        lib.fc_controller_set_learning(self._controller_ptr(), 1 if nfn else 0, 1 if nni else 0)

    @property
    def faults(self) -> Fault:
        """Sticky fault bits as :class:`Fault` flags (an ``int``: ``rt.faults & Fault.SATURATED``)."""
        return Fault(int(lib.fc_controller_faults(self._controller_ptr())))

    @property
    def phase(self):
        """Self-commissioning phase (:class:`Phase`); ``Phase.NONE`` unless a commissioning neuro-fuzzy controller."""
        return Phase(int(_core("fc_controller_phase")(self._controller_ptr())))

    @property
    def commission_reason(self):
        """:class:`CommissionReason`: why identification failed (``OK`` while nothing has)."""
        return CommissionReason(int(_core("fc_controller_commission_reason")(self._controller_ptr())))

    @property
    def commission_progress(self) -> float:
        """Fraction 0..1 of excitation + learning done (1 once compensating or failed, 0 without commissioning)."""
        return float(_core("fc_controller_commission_progress")(self._controller_ptr()))

    @property
    def commission_time_left(self) -> float:
        """Plant time until the controller compensates fully [s] (0 when none is left)."""
        return float(_core("fc_controller_commission_time_left")(self._controller_ptr()))

    @property
    def identification(self) -> dict | None:
        """What commissioning identified (``valid`` is False until its checks passed); None unless neuro-fuzzy."""
        ident = _core("fc_controller_identification")(self._controller_ptr())
        if ident == ffi.NULL:
            return None
        out = {k: getattr(ident, k) for k in _IDENTIFICATION_FIELDS if hasattr(ident, k)}
        return {k: (bool(v) if k == "valid" else int(v) if isinstance(v, int) else float(v)) for k, v in out.items()}

    @property
    def identified_gain(self) -> float:
        """The identified torque-to-velocity gain [(rad/s)/(N·m)] the learning law uses; NaN before identification."""
        return float(_core("fc_controller_identified_gain")(self._controller_ptr()))

    @property
    def nni_output(self) -> float:
        """The NNI's prediction w-hat(k) of the last sample [rad/s] (0 unless neuro-fuzzy)."""
        return float(_core("fc_controller_nni_output")(self._controller_ptr()))

    @property
    def jacobian(self) -> float:
        """The NNI's Jacobian dw-hat(k)/dT(k-1) of the last sample [(rad/s)/(N·m)] (0 unless neuro-fuzzy)."""
        return float(_core("fc_controller_jacobian")(self._controller_ptr()))

    @property
    def jacobian_floor(self) -> float:
        """The floor on the Jacobian in force in the NFN update (configured, or set by commissioning in C)."""
        return float(_core("fc_controller_jacobian_floor")(self._controller_ptr()))

    @property
    def plausibility_flags(self) -> Fault:
        """The plausibility :class:`Fault` bits raised by the last sample alone (not sticky)."""
        return Fault(int(_core("fc_controller_plausibility_flags")(self._controller_ptr())))

    def recommission(self) -> None:
        """Start self-commissioning over (phase EXCITE, identification cleared; the weights are the starting point)."""
        check(_core("fc_controller_recommission")(self._controller_ptr()), "controller.recommission")

    def clear_faults(self) -> None:
        """Clear the fault bits (a compensator switched off by a non-finite state stays off until reset)."""
        lib.fc_controller_clear_faults(self._controller_ptr())

    def get_params(self) -> dict:
        """The learned parameters of a neuro-fuzzy controller as a JSON-ready dict (see :mod:`fricomp.params`)."""
        p = ffi.new("fc_nfc_params_t *")
        check(lib.fc_controller_get_params(self._controller_ptr(), p), "controller.params")
        return params.from_c(p)

    def set_params(self, values: dict) -> None:
        """Load parameters from :meth:`get_params`; a refused set raises :class:`fricomp.params.ParamsError`
        naming the value (sizes must match the configuration, values within its projection limits)
        and changes nothing."""
        check(
            lib.fc_controller_set_params(self._controller_ptr(), params.check_against(self._controller_ptr(), values)),
            "controller.params",
        )

    def save_params(self, path) -> None:
        """Write the learned parameters to a JSON file, atomically (floats round-trip exactly)."""
        params.write(path, self.get_params())

    def load_params(self, path) -> None:
        """Load parameters written by :meth:`save_params`; a refused file raises
        :class:`fricomp.params.ParamsError` (one line: file, JSON path, value) and changes nothing."""
        values = params.read(path)
        try:
            self.set_params(values)
        except params.ParamsError as err:
            raise err.in_file(path) from None

    def params_schema(self) -> dict:
        """The exact JSON Schema of the parameter files this controller loads (sizes and limits from C)."""
        return params.schema_for(self._controller_ptr())


def _commissions(controller) -> bool:
    return bool(getattr(getattr(controller, "commission", None), "enable", False))


def _warn_unset_floor(controller) -> None:
    """``jacobian_floor_fraction`` is a protocol setting: say so when it would matter and nothing sets it."""
    if not isinstance(controller, NeuroFuzzyController) or controller.jacobian_floor_fraction is None:
        return
    if not controller.learn_nfn or np.isfinite(controller.jacobian_min):
        return
    if _commissions(controller):
        return  # the C core sets the floor when commissioning passes
    import warnings

    warnings.warn(
        "jacobian_floor_fraction is applied by fricomp.protocol's pre-training only: this controller runs "
        "without a Jacobian floor; pre-train it (protocol.pretrained_simulation), set jacobian_min, or "
        "let it commission itself in C",
        stacklevel=3,
    )


class ControllerRuntime(_ControllerOps):
    """A controller stepped one sample at a time (for a real-time loop or a custom plant).

    Parameters
    ----------
    controller : Controller
    period : float
        Control period Ts [s].

    Examples
    --------
    >>> import fricomp as fc
    >>> rt = fc.ControllerRuntime(fc.PIController(), period=0.001)
    >>> round(rt.step(reference=1.0, measured=0.0), 6)    # Kp e + Ki Ts e
    4.002
    """

    def __init__(self, controller: Controller, period: float = 0.001):
        self.controller = controller
        self.period = period
        self._c = ffi.new("fc_controller_t *")
        check(lib.fc_controller_init(self._c, controller.c_config(period)), "controller")
        _warn_unset_floor(controller)

    def _controller_ptr(self):
        return self._c

    def step(self, reference: float, measured: float) -> float:
        """One control period: returns the torque command T(k) [N·m]."""
        return float(lib.fc_controller_step(self._c, reference, measured, ffi.NULL))

    @property
    def t1(self) -> float:
        """The PI part of the last command [N·m]."""
        return float(lib.fc_controller_t1(self._c))

    @property
    def t2(self) -> float:
        """The compensation part of the last command [N·m]."""
        return float(lib.fc_controller_t2(self._c))

    @property
    def torque(self) -> float:
        """The last command T(k) [N·m]."""
        return float(lib.fc_controller_torque(self._c))

    def reset(self) -> None:
        """Back to the configuration (learning lost)."""
        lib.fc_controller_reset(self._c)

    def restart(self) -> None:
        """New run, learned parameters kept."""
        lib.fc_controller_restart(self._c)


class PlantLoop(_ControllerOps):
    """A controller in closed loop with *any* plant, stepped one sample at a time.

    The plant is yours: a simulator of your own, a hardware link, a co-simulation.
    Each control period the loop calls ``ControllerRuntime.step(w_d(k), m(k))`` and
    hands the torque to the plant, which returns the next measurement:

    * an object with ``step(torque) -> measurement``: apply T(k) for one period and
      return m(k+1) [rad/s]. Optional: ``reset()`` puts it at rest again (called by
      :meth:`restart` and :meth:`reset`; may return the first measurement, else 0),
      and ``velocity`` / ``position`` attributes, the true state at the measurement,
      which the run records (metrics are computed on ``velocity``; without it, on
      the measurement);
    * or a callable ``torque -> measurement`` (the same as ``step``).

    Parameters
    ----------
    plant : object or callable
    controller : Controller
    period : float, default 0.001
        Control period Ts [s] (the plant must advance by this much per step).
    initial_measurement : float, default 0
        m(0), before the plant was stepped [rad/s].

    Examples
    --------
    >>> import fricomp as fc
    >>> class Motor:                      # J dw/dt = -B w + T, explicit Euler at 1 kHz
    ...     velocity = 0.0
    ...     def step(self, torque):
    ...         self.velocity += 0.001 * (torque - 0.9385 * self.velocity) / 0.0143
    ...         return self.velocity
    >>> loop = fc.PlantLoop(Motor(), fc.PIController())
    >>> res = loop.run(fc.reference.step(2.0, 0.001))
    >>> bool(0.7 < res.velocity[-1] < 1.0)
    True
    """

    def __init__(self, plant, controller: Controller, period: float = 0.001, initial_measurement: float = 0.0):
        step = getattr(plant, "step", None)
        if not callable(step):
            if not callable(plant):
                raise TypeError(f"plant: needs a step(torque) method or to be callable, got {type(plant).__name__}")
            step = plant
        self.plant = plant
        self._step = step
        self.controller = controller
        self.period = float(period)
        self.runtime = ControllerRuntime(controller, self.period)
        self.measurement = float(initial_measurement)
        self.time = 0.0

    def _controller_ptr(self):
        return self.runtime._controller_ptr()

    def _rest(self) -> None:
        reset = getattr(self.plant, "reset", None)
        if callable(reset):
            first = reset()
            self.measurement = float(first) if first is not None else 0.0
        self.time = 0.0

    def reset(self) -> None:
        """The plant at rest again (its ``reset()``, if it has one), the controller back to its configuration."""
        self._rest()
        self.runtime.reset()

    def restart(self) -> None:
        """The plant at rest again (its ``reset()``, if it has one); the controller keeps what it learned."""
        self._rest()
        self.runtime.restart()

    def run(self, reference, load=None, *, true_jacobian: bool = False):
        """Step the loop over a reference, continuing from the current state (a :class:`fricomp.Result`).

        ``friction`` is unknown (NaN) and ``position`` is the plant's if it has one,
        else the integral of the recorded velocity. ``load`` and ``true_jacobian``
        need fricomp's own plant model (:class:`Simulation`).
        """
        from fricomp.result import Result

        if load is not None:
            raise ValueError("load: a user plant applies its own load; use fricomp.Simulation for a load signal")
        if true_jacobian:
            raise ValueError("true_jacobian: needs fricomp's own plant model (fricomp.Simulation)")
        drive = np.ascontiguousarray(reference, dtype=np.float64)
        if drive.ndim != 1 or not np.all(np.isfinite(drive)):
            raise ValueError("reference: must be a 1-D array of finite values")
        n = drive.shape[0]
        names = [k for k in SIGNALS if k != "true_jacobian"]
        arrays = {k: np.empty(n) for k in names}
        faults = np.zeros(n, dtype=np.uint32)
        c = self._controller_ptr()
        nf = isinstance(self.controller, NeuroFuzzyController)
        has_v, has_x = hasattr(self.plant, "velocity"), hasattr(self.plant, "position")
        velocity, measured, position = arrays["velocity"], arrays["measured"], arrays["position"]
        torque, t1, t2 = arrays["torque"], arrays["t1"], arrays["t2"]
        nni_output, jacobian = arrays["nni_output"], arrays["jacobian"]
        m = self.measurement
        step_c, step_p = lib.fc_controller_step, self._step
        get_t1, get_t2, get_faults = lib.fc_controller_t1, lib.fc_controller_t2, lib.fc_controller_faults
        get_nni, get_jac = lib.fc_controller_nni_output, lib.fc_controller_jacobian
        phase = np.zeros(n, dtype=np.int32) if _commissions(self.controller) else None
        for k in range(n):
            measured[k] = m
            velocity[k] = float(self.plant.velocity) if has_v else m
            if has_x:
                position[k] = float(self.plant.position)
            u = float(step_c(c, drive[k], m, ffi.NULL))
            torque[k], t1[k], t2[k] = u, get_t1(c), get_t2(c)
            if nf:
                nni_output[k], jacobian[k] = get_nni(c), get_jac(c)
            faults[k] = get_faults(c)
            if phase is not None:
                phase[k] = lib.fc_controller_phase(c)
            m = float(step_p(u))
        self.measurement = m
        if not nf:
            nni_output[:] = 0.0
            jacobian[:] = 0.0
        if not has_x:
            position[:] = np.concatenate(([0.0], np.cumsum(velocity[:-1]))) * self.period if n else velocity
        arrays["friction"][:] = np.nan
        t = self.time + self.period * np.arange(n)
        self.time += self.period * n
        res = Result(t=t, drive=drive, load=None, faults=faults, arrays=arrays, controller=self.controller.name)
        res.unknown = ("friction",)
        res.phase = phase
        return res


PLANT_SIGNALS = {
    lib.FC_PLANT_SIGNAL_VELOCITY: "velocity",
    lib.FC_PLANT_SIGNAL_POSITION: "position",
    lib.FC_PLANT_SIGNAL_BRISTLE: "friction",
    lib.FC_PLANT_SIGNAL_CURRENT: "current",
}
"""The diverged plant state (``fc_plant_t.fault_signal``) by the name of the signal it shows in."""


SIGNALS = (
    "velocity",
    "measured",
    "position",
    "torque",
    "t1",
    "t2",
    "friction",
    "nni_output",
    "jacobian",
    "true_jacobian",
)


class Simulation(_ControllerOps):
    """A closed loop of plant, sensor and controller, run in C.

    Parameters
    ----------
    plant : Plant
    controller : Controller
    sensor : Sensor, default Sensor()
    period : float, default 0.001
        Control period Ts [s] (the project's preset: 1 kHz, see docs/control-rate.md).

    Raises
    ------
    CoreError
        When the C core rejects the configuration; the message names the status.
    """

    def __init__(self, plant: Plant, controller: Controller, sensor: Sensor | None = None, period: float = 0.001):
        self.plant = plant
        self.controller = controller
        self.sensor = sensor if sensor is not None else Sensor()
        self.period = float(period)
        cfg = ffi.new("fc_sim_config_t *", lib.fc_sim_default_config())
        plant.fill(cfg.plant)
        self.sensor.fill(cfg.sensor)
        cfg.controller = controller.c_config(self.period)[0]
        self._cfg = cfg
        self._sim = ffi.new("fc_sim_t *")
        check(lib.fc_sim_init(self._sim, cfg), "simulation")
        self.time = 0.0

    def _controller_ptr(self):
        return ffi.addressof(self._sim, "controller")

    def reset(self) -> None:
        """Plant, sensor and controller back to their initial state (learning lost)."""
        lib.fc_sim_reset(self._sim)
        self.time = 0.0

    def restart(self) -> None:
        """Plant at rest again, controller keeps what it learned."""
        lib.fc_sim_restart(self._sim)
        self.time = 0.0

    def _run(self, fn, drive, load, true_jacobian: bool, label: str):
        from fricomp.result import Result

        drive = np.ascontiguousarray(drive, dtype=np.float64)
        n = drive.shape[0]
        if drive.ndim != 1 or not np.all(np.isfinite(drive)):
            raise ValueError(f"{label}: must be a 1-D array of finite values")
        load_arr = None
        if load is not None:
            load_arr = np.ascontiguousarray(np.broadcast_to(np.asarray(load, dtype=np.float64), (n,)))
        names = [k for k in SIGNALS if k != "true_jacobian" or true_jacobian]
        # one block for every signal: a single allocation (and first touch) instead of
        # ten page-aligned ones, which cost more than the simulation on short runs
        block = np.empty((len(names), n))
        arrays = dict(zip(names, block))
        faults = np.zeros(n, dtype=np.uint32)
        out = ffi.new("fc_sim_outputs_t *")
        for k, a in arrays.items():
            setattr(out, k, ffi.cast("fc_real_t *", ffi.from_buffer(a)))
        out.faults = ffi.cast("uint32_t *", ffi.from_buffer(faults))
        phase = np.zeros(n, dtype=np.int32) if _commissions(self.controller) else None
        if phase is not None:
            out.phase = ffi.cast("int32_t *", ffi.from_buffer(phase))
        ld = ffi.cast("fc_real_t *", ffi.from_buffer(load_arr)) if load_arr is not None else ffi.NULL
        check(fn(self._sim, n, ffi.cast("fc_real_t *", ffi.from_buffer(drive)), ld, out), "simulation.run")
        t = self.time + self.period * np.arange(n)
        self.time += self.period * n
        res = Result(
            t=t,
            drive=drive,
            load=load_arr,
            faults=faults,
            arrays=arrays,
            controller=self.controller.name,
            open_loop=(fn is lib.fc_sim_open_loop),
        )
        res.phase = phase
        res.plant_faults = self.plant_faults
        if res.plant_faults:
            res.divergence_signal = PLANT_SIGNALS.get(int(self._sim.plant.fault_signal), "velocity")
            res.divergence_time = float(self._sim.fault_sample + 1) * self.period
        return res

    @property
    def plant_faults(self) -> int:
        """The plant's sticky fault bits (``FC_PLANT_FAULT_*``: the simulation diverged); 0 = none."""
        return int(self._sim.plant.faults)

    def run(self, reference, load=None, *, true_jacobian: bool = False):
        """Run the closed loop over a reference, continuing from the current state.

        Parameters
        ----------
        reference : array_like
            w_d(k) [rad/s], one value per control period.
        load : array_like or float, optional
            Load torque T_d(k) [N·m].
        true_jacobian : bool, default False
            Also record the plant's true sensitivity dw(k+1)/dT(k) (costs two plant steps).

        Returns
        -------
        fricomp.result.Result
        """
        return self._run(lib.fc_sim_run, reference, load, true_jacobian, "reference")

    def run_open_loop(self, torque, load=None, *, true_jacobian: bool = False):
        """Drive the plant with a torque array (no controller)."""
        return self._run(lib.fc_sim_open_loop, torque, load, true_jacobian, "torque")
