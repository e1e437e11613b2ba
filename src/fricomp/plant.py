"""The plant and sensor configurations: the DC motor, its actuator and the velocity measurement.

Plain frozen dataclasses; :class:`fricomp.Simulation` copies them into the C core's
``fc_plant_config_t`` and ``fc_sensor_config_t``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from fricomp._c import lib
from fricomp.friction import Friction, NoFriction
from fricomp.marshal import Member, Struct, named

__all__ = ["Armature", "Plant", "Sensor"]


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
    C_TABLE: ClassVar[Struct] = Struct(
        "fc_armature_config_t",
        (
            Member("mode", choices=MODES, what="armature mode"),
            *named("inductance", "resistance", "torque_constant", "emf_constant", "voltage_limit"),
            *named("current_kp", "current_ki"),
        ),
    )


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
    armature: Armature | None = None

    C_TABLE: ClassVar[Struct] = Struct(
        "fc_plant_config_t",
        (
            *named("inertia", "damping", "torque_limit", "substeps", "initial_velocity"),
            Member("friction"),
            *named("torque_lag", "delay"),
            # without an armature the C default's circuit, unused, as fc_plant_default_config() leaves it
            Member("armature", default=lambda _: lib.fc_plant_default_config().armature),
        ),
    )

    def replace(self, **changes) -> Plant:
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
    C_TABLE: ClassVar[Struct] = Struct(
        "fc_sensor_config_t",
        (Member("kind", choices=KINDS, what="sensor kind"), *named("counts_per_rev", "noise_std", "seed")),
    )
