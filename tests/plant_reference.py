"""An independent reference simulator of the plant, for tests/test_plant_accuracy.py.

Nothing here calls the C core: the friction laws are written out again from their
documented formulas (csrc/fricomp/fc_friction.h), and the motor equation
J dw/dt = -B w + u - T_f is integrated with scipy's adaptive DOP853 at tight
tolerances, restarted at every control period (zero-order hold on the torque).

Stiction models are integrated piecewise: each piece runs on the kinetic branch of
its direction of motion until a terminal event at w = 0; there the shaft sticks
while -F_s^- <= u <= F_s^+ and otherwise breaks away in the direction of u, on the
branch (and breakaway level) of that side.

Run ``python tests/test_plant_accuracy.py`` to print the measured error table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

J = 0.0143  # inertia of eq. (13) [kg·m²]
B = 0.9385  # viscous damping of eq. (13) [N·m·s/rad]
RTOL = 1e-10
ATOL = 1e-12


def _sgn(x: float) -> float:
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)


@dataclass
class Side:
    """Parameters of one direction of motion (as fc_friction_side_t)."""

    coulomb: float = 0.0
    breakaway: float = 0.0
    stribeck_velocity: float = 0.05
    exponent: float = 2.0
    viscous: float = 0.0

    def stribeck(self, speed: float) -> float:
        """g(|w|) = F_c + (F_s - F_c) exp(-|w/w_s|^delta)."""
        return self.coulomb + (self.breakaway - self.coulomb) * math.exp(
            -(abs(speed / self.stribeck_velocity) ** self.exponent)
        )


@dataclass
class RefModel:
    """One friction law, written out from the header's formulas.

    kind: none, coulomb, stribeck, asymmetric, table (static, with stiction for all
    but none), lugre, dahl (state z), tanh (smooth, memoryless).
    """

    kind: str
    positive: Side = field(default_factory=Side)
    negative: Side | None = None
    stiffness: float = 100.0  # sigma0 [N·m/rad]
    damping: float = 0.3  # sigma1 [N·m·s/rad]
    dahl_exponent: float = 1.0  # alpha
    tanh_velocity: float = 0.05  # epsilon [rad/s]
    table_velocity: tuple = ()
    table_torque: tuple = ()

    @property
    def stiction(self) -> bool:
        return self.kind in ("coulomb", "stribeck", "asymmetric", "table")

    @property
    def dynamic(self) -> bool:
        return self.kind in ("lugre", "dahl")

    def side(self, direction: int) -> Side:
        if self.kind == "asymmetric" and direction < 0:
            return self.negative
        return self.positive

    def breakaway(self, direction: int) -> float:
        """Static friction limit at rest for motion in `direction` [N·m]."""
        s = self.side(direction)
        if self.kind == "coulomb":
            return s.coulomb
        if self.kind in ("stribeck", "asymmetric"):
            return s.breakaway
        if self.kind == "table":
            return self.table_torque[0]
        return 0.0

    def kinetic(self, w: float, direction: int) -> float:
        """T_f of a memoryless model on the branch of `direction` (continuous up to w = 0)."""
        s = self.side(direction)
        if self.kind == "none":
            return 0.0
        if self.kind == "coulomb":
            return direction * s.coulomb + s.viscous * w
        if self.kind in ("stribeck", "asymmetric"):
            return direction * s.stribeck(abs(w)) + s.viscous * w
        if self.kind == "table":
            return direction * float(np.interp(abs(w), self.table_velocity, self.table_torque)) + s.viscous * w
        if self.kind == "tanh":
            return s.coulomb * math.tanh(w / self.tanh_velocity) + s.viscous * w
        raise ValueError(self.kind)

    def z_rate(self, z: float, w: float) -> float:
        s = self.positive
        if self.kind == "lugre":
            # dz/dt = w - sigma0 |w| z / g(w)
            return w - self.stiffness * abs(w) * z / s.stribeck(abs(w))
        # Dahl, F = sigma0 z: dF/dt = sigma0 w |r|^alpha sgn(r), r = 1 - sgn(w) F / F_c
        r = 1.0 - _sgn(w) * self.stiffness * z / s.coulomb
        return w * _sgn(r) * abs(r) ** self.dahl_exponent

    def dynamic_friction(self, z: float, w: float) -> float:
        s = self.positive
        if self.kind == "lugre":
            # T_f = sigma0 z + sigma1 dz/dt + F_v w
            return self.stiffness * z + self.damping * self.z_rate(z, w) + s.viscous * w
        return self.stiffness * z + s.viscous * w


@dataclass
class RefState:
    theta: float = 0.0
    w: float = 0.0
    z: float = 0.0
    stuck: bool = False


def _advance_smooth(m: RefModel, s: RefState, u: float, ts: float) -> None:
    if m.dynamic:

        def rhs(_t, y):
            zd = m.z_rate(y[2], y[1])
            return [y[1], (u - B * y[1] - m.dynamic_friction(y[2], y[1])) / J, zd]

        y0 = [s.theta, s.w, s.z]
    else:

        def rhs(_t, y):
            return [y[1], (u - B * y[1] - m.kinetic(y[1], 1)) / J]

        y0 = [s.theta, s.w]
    sol = solve_ivp(rhs, (0.0, ts), y0, method="DOP853", rtol=RTOL, atol=ATOL)
    s.theta, s.w = float(sol.y[0, -1]), float(sol.y[1, -1])
    if m.dynamic:
        s.z = float(sol.y[2, -1])


def _advance_stiction(m: RefModel, s: RefState, u: float, ts: float) -> None:
    t = 0.0
    for _ in range(16):  # a period holds at most a stop, a breakaway and a stop
        if s.stuck:
            if -m.breakaway(-1) <= u <= m.breakaway(1):
                return  # static friction balances u for the rest of the period
            s.stuck = False
            s.w = 0.0
            direction = 1 if u > 0 else -1
        else:
            direction = 1 if s.w > 0 else -1

        def rhs(_t, y, d=direction):
            return [y[1], (u - B * y[1] - m.kinetic(y[1], d)) / J]

        def stop(_t, y):
            return y[1]

        stop.terminal = True
        stop.direction = -direction  # only w reaching 0 from the side of motion
        sol = solve_ivp(rhs, (t, ts), [s.theta, s.w], method="DOP853", rtol=RTOL, atol=ATOL, events=stop)
        if sol.status == 1:
            t = float(sol.t_events[0][0])
            s.theta = float(sol.y_events[0][0][0])
            s.w = 0.0
            s.stuck = True
            if ts - t <= 0.0:
                return
        else:
            s.theta, s.w = float(sol.y[0, -1]), float(sol.y[1, -1])
            return
    raise RuntimeError("reference: too many stick/slip events in one period")


def advance(m: RefModel, s: RefState, u: float, ts: float) -> None:
    """Integrate one control period with the net torque u held constant."""
    if m.stiction:
        _advance_stiction(m, s, u, ts)
    else:
        _advance_smooth(m, s, u, ts)


def simulate_open_loop(m: RefModel, torque, ts: float, w0: float = 0.0, torque_limit: float = 10.0):
    """w(k), theta(k) at t = k ts (before the period's torque acts), like fc_sim_open_loop."""
    n = len(torque)
    w = np.empty(n)
    th = np.empty(n)
    s = RefState(w=w0, stuck=m.stiction and w0 == 0.0)
    for k in range(n):
        w[k], th[k] = s.w, s.theta
        advance(m, s, float(np.clip(torque[k], -torque_limit, torque_limit)), ts)
    return w, th


@dataclass
class RefPI:
    """The PI of eq. (7), written out again.

    e = w_d - w, I_cand = I + Ts e (backward Euler), T = sat(Kp e + Ki I_cand);
    I <- I_cand unless (anti-windup) the command is beyond the limit and e pushes further into it.
    """

    ts: float
    kp: float = 4.0
    ki: float = 2.0
    limit: float = 10.0
    anti_windup: bool = True
    integral: float = 0.0

    def step(self, reference: float, w: float) -> float:
        e = reference - w
        cand = self.integral + self.ts * e
        command = self.kp * e + self.ki * cand
        if not (self.anti_windup and abs(command) > self.limit and e * command > 0):
            self.integral = cand
        return min(max(command, -self.limit), self.limit)


def simulate_pi(
    m: RefModel, reference, ts: float, kp: float = 4.0, ki: float = 2.0, limit: float = 10.0, anti_windup: bool = True
):
    """Closed loop with :class:`RefPI` and an ideal sensor."""
    n = len(reference)
    w = np.empty(n)
    torque = np.empty(n)
    s = RefState(stuck=m.stiction)
    pi = RefPI(ts, kp, ki, limit, anti_windup)
    for k in range(n):
        w[k] = s.w
        torque[k] = t = pi.step(reference[k], s.w)
        advance(m, s, t, ts)
    return w, torque


# --------------------------------------------------------------------------- actuator dynamics
#
# The actuator written out again from fc_plant.h, as ODEs integrated with the mechanics
# (the C core uses the closed form of the lag; here it is a state like any other):
#   lag         tau dT/dt = T_c - T                         shaft torque T
#   current_pi  L di/dt = V - R i - K_e w,  V = sat(kp e + x, +-V_max), e = T_c/K_t - i,
#               dx/dt = ki e unless V is saturated and e pushes further;  T = K_t i
#   voltage     L di/dt = V_c - R i - K_e w;  T = K_t i
# and a transport delay of n periods (a FIFO of commands, zeros at the start).
# A stuck shaft breaks away at the instant (an event) T(t) - T_d reaches a breakaway level.


@dataclass
class RefActuator:
    kind: str = "ideal"  # ideal | lag | current_pi | voltage
    tau: float = 0.0  # lag [s]
    inductance: float = 2e-3
    resistance: float = 1.0
    torque_constant: float = 0.5
    emf_constant: float = 0.5
    voltage_limit: float = 48.0
    kp: float = 2 * math.pi * 500 * 2e-3
    ki: float = 2 * math.pi * 500 * 1.0
    delay: int = 0

    @property
    def states(self) -> int:
        return {"ideal": 0, "lag": 1, "current_pi": 2, "voltage": 1}[self.kind]

    def initial(self) -> list:
        return [0.0] * self.states

    def command_limit(self, torque_limit: float) -> float:
        return self.voltage_limit if self.kind == "voltage" else torque_limit

    def torque(self, xa, command: float) -> float:
        if self.kind == "ideal":
            return command
        if self.kind == "lag":
            return xa[0]
        return self.torque_constant * xa[0]

    def rate(self, xa, command: float, w: float) -> list:
        if self.kind == "ideal":
            return []
        if self.kind == "lag":
            return [(command - xa[0]) / self.tau]
        i = xa[0]
        if self.kind == "voltage":
            v, dx = command, []
        else:
            e = command / self.torque_constant - i
            vu = self.kp * e + xa[1]
            v = min(max(vu, -self.voltage_limit), self.voltage_limit)
            dx = [0.0 if (v != vu and vu * e > 0) else self.ki * e]
        return [(v - self.resistance * i - self.emf_constant * w) / self.inductance] + dx


@dataclass
class RefActState(RefState):
    xa: list = field(default_factory=list)  # the actuator's states (RefActuator.states of them)


def _mech_rate(m: RefModel, y, u: float, direction: int):
    """[theta', w', (z')] for state [theta, w, (z), ...] under net torque u."""
    if m.dynamic:
        zd = m.z_rate(y[2], y[1])
        return [y[1], (u - B * y[1] - m.dynamic_friction(y[2], y[1])) / J, zd]
    return [y[1], (u - B * y[1] - m.kinetic(y[1], direction)) / J]


def advance_actuator(m: RefModel, a: RefActuator, s: RefActState, command: float, load: float, ts: float) -> None:
    """One control period with the command held, the actuator integrated with the mechanics."""
    nm = 3 if m.dynamic else 2

    def full(direction):
        def rhs(_t, y):
            u = a.torque(y[nm:], command) - load
            return _mech_rate(m, y, u, direction) + a.rate(y[nm:], command, y[1])

        return rhs

    def pack():
        return [s.theta, s.w] + ([s.z] if m.dynamic else []) + list(s.xa)

    if not m.stiction:
        sol = solve_ivp(full(1), (0.0, ts), pack(), method="DOP853", rtol=RTOL, atol=ATOL)
        y = sol.y[:, -1]
        s.theta, s.w = float(y[0]), float(y[1])
        if m.dynamic:
            s.z = float(y[2])
        s.xa = [float(v) for v in y[nm:]]
        return
    t = 0.0
    for _ in range(16):
        if s.stuck:
            u = a.torque(s.xa, command) - load
            if -m.breakaway(-1) <= u <= m.breakaway(1):
                if a.kind == "ideal":
                    return

                def rest(_t, x):
                    return a.rate(x, command, 0.0)

                def over(_t, x):
                    return a.torque(x, command) - load - m.breakaway(1)

                def under(_t, x):
                    return a.torque(x, command) - load + m.breakaway(-1)

                over.terminal = under.terminal = True
                over.direction, under.direction = 1, -1
                sol = solve_ivp(rest, (t, ts), list(s.xa), method="DOP853", rtol=RTOL, atol=ATOL, events=(over, under))
                if sol.status != 1:
                    s.xa = [float(v) for v in sol.y[:, -1]]
                    return  # held for the rest of the period
                which = 0 if sol.t_events[0].size else 1
                t = float(sol.t_events[which][0])
                s.xa = [float(v) for v in sol.y_events[which][0]]
                u = a.torque(s.xa, command) - load
                direction = 1 if which == 0 else -1
            else:
                direction = 1 if u > 0 else -1
            s.stuck = False
            s.w = 0.0
        else:
            direction = 1 if s.w > 0 else -1

        def stop(_t, y):
            return y[1]

        stop.terminal = True
        stop.direction = -direction
        sol = solve_ivp(
            full(direction), (t, ts), [s.theta, s.w] + list(s.xa), method="DOP853", rtol=RTOL, atol=ATOL, events=stop
        )
        if sol.status == 1:
            t = float(sol.t_events[0][0])
            y = sol.y_events[0][0]
            s.theta, s.w, s.xa = float(y[0]), 0.0, [float(v) for v in y[2:]]
            s.stuck = True
            if ts - t <= 0.0:
                return
        else:
            y = sol.y[:, -1]
            s.theta, s.w, s.xa = float(y[0]), float(y[1]), [float(v) for v in y[2:]]
            return
    raise RuntimeError("reference: too many stick/slip events in one period")


def simulate_open_loop_actuator(m: RefModel, a: RefActuator, command, ts: float, torque_limit: float = 10.0, load=None):
    """w(k), theta(k) at t = k ts under the command array, through the delay and the actuator."""
    n = len(command)
    w = np.empty(n)
    th = np.empty(n)
    s = RefActState(stuck=m.stiction, xa=a.initial())
    fifo = [0.0] * a.delay
    lim = a.command_limit(torque_limit)
    for k in range(n):
        w[k], th[k] = s.w, s.theta
        c = float(np.clip(command[k], -lim, lim))
        if a.delay:
            fifo.append(c)
            c = fifo.pop(0)
        advance_actuator(m, a, s, c, 0.0 if load is None else float(load[k]), ts)
    return w, th


def simulate_pi_actuator(
    m: RefModel, a: RefActuator, reference, ts: float, kp: float = 4.0, ki: float = 2.0, limit: float = 10.0
):
    """simulate_pi's loop (eq. 7, anti-windup) around the delay and the actuator, ideal sensor."""
    n = len(reference)
    w = np.empty(n)
    torque = np.empty(n)
    s = RefActState(stuck=m.stiction, xa=a.initial())
    fifo = [0.0] * a.delay
    pi = RefPI(ts, kp, ki, limit)
    for k in range(n):
        w[k] = s.w
        torque[k] = c = pi.step(reference[k], s.w)
        if a.delay:
            fifo.append(c)
            c = fifo.pop(0)
        advance_actuator(m, a, s, c, 0.0, ts)
    return w, torque
