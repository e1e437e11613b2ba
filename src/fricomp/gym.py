"""Gymnasium environments on fricomp's friction plant, stepped in C.

Importing this module registers

* ``fricomp/FrictionCompensation-v0``: the action is a compensation torque T2 [N·m]
  added to the paper's PI (or to any built-in controller) before its saturation;
* ``fricomp/FrictionTorque-v0``: the action is the whole torque command [N·m].

Both are :class:`FrictionCompensationEnv`; ``gymnasium.make_vec(id, num_envs,
vectorization_mode="vector_entry_point")`` gives :class:`FrictionCompensationVectorEnv`,
which steps every plant inside C in one call.

Sample k (period Ts, 1 ms by default) runs as ``fricomp.Simulation`` does: the agent
sees the observation of t = k Ts, its action a(k) is held over [k Ts, (k+1) Ts) while
the plant is integrated (RK4 sub-steps, stick/slip events located), and the sensor
measures at (k+1) Ts. One ``step`` is one C call (``fc_env_step``, csrc/fricomp/fc_env.h).

Observation (float32, :data:`OBSERVATION`): the reference w_d(k), the measured velocity
y(k), the tracking error w_d(k) - y(k), its integral Σ Ts (w_d - y) [rad], the
previous measurement y(k-1) and the torque applied at the previous sample T(k-1):
what a compensator on a real drive can see. The true velocity and friction are not
in it (they are in ``info``).

Reward of step k: ``-reward_scale · e(k+1)² - dead_zone_weight · stuck(k+1) -
action_weight · a(k)²`` with e = w_d - w on the *true* velocity (as
:mod:`fricomp.metrics` scores), w_d(n) taken as w_d(n-1) at the end, and stuck = 1
while the reference asks for motion (|w_d| > 0.01 rad/s) and the shaft does not
move (|w| <= 0.01 rad/s): the paper's dead zone, the metrics' stuck time. The action
penalty takes a(k) clipped to the action space (as Gymnasium's Pendulum does; the
plant gets the action as given and saturates the torque), so a huge finite action
costs what the largest one in the space costs, and the reward is always finite
(a sum beyond the floating-point range is -``sys.float_info.max``).

An episode is one benchmark reference (:func:`fricomp.protocol.evaluation_reference`:
``sine`` 8 s, ``step`` 10 s, ``triangle`` 20 s, ``sine_step`` 12 s) from rest, and
ends truncated after its last sample. :func:`evaluate` scores an episode with the
metrics of ``fricomp bench``; :func:`evaluate_builtin` runs the built-in compensators
on the same environment, on equal terms.

Examples
--------
>>> import numpy as np, fricomp.gym as fg
>>> env = fg.FrictionCompensationEnv(reference="step", sensor="ideal")
>>> obs, info = env.reset(seed=1)
>>> [round(float(x), 3) for x in obs[:3]]       # w_d, y, e at t = 0: at rest
[1.0, 0.0, 1.0]
>>> obs, reward, terminated, truncated, info = env.step(np.zeros(1, np.float32))
>>> bool(obs[1] > 0)                            # the PI's 4 N·m broke the stiction
True
"""

from __future__ import annotations

import dataclasses
import math
import types
from typing import Any, TypeVar

import gymnasium
import numpy as np
from gymnasium import spaces

from fricomp import friction as fr
from fricomp import marshal, presets, protocol
from fricomp import params as params_format
from fricomp._c import CoreError, ffi, lib
from fricomp.controllers import Controller, NeuroFuzzyController
from fricomp.metrics import STUCK_THRESHOLD
from fricomp.plant import Plant, Sensor
from fricomp.runtime import Simulation
from fricomp.signals import NEUROFUZZY_ONLY, RECORDED

__all__ = [
    "OBSERVATION",
    "MODES",
    "ENV_ID",
    "TORQUE_ENV_ID",
    "EnvOptionError",
    "FrictionCompensationEnv",
    "FrictionCompensationVectorEnv",
    "evaluate",
    "evaluate_builtin",
    "builtin_controller",
    "BUILTINS",
]

_INFO_SIGNALS = ("velocity", "measured", "torque", "t2", "friction")
"""The signals of a step's ``info`` (members of the C core's ``fc_env_sample_t``)."""
OBSERVATION = ("reference", "measured", "error", "error_integral", "previous_measured", "previous_torque")
MODES = {"add": lib.FC_ENV_ADD_TO_CONTROLLER, "torque": lib.FC_ENV_WHOLE_TORQUE}
ENV_ID = "fricomp/FrictionCompensation-v0"
TORQUE_ENV_ID = "fricomp/FrictionTorque-v0"
REFERENCES = protocol.REFERENCE_KINDS + (protocol.FIG8_KIND,)
MAX_SAMPLES = 10**8
"""Samples an episode's reference may hold (800 MB of float64)."""
RANDOMIZABLE = ("inertia", "damping", "friction")
SENSORS = ("ideal", "paper", "encoder")
FAMILIES = (None, "montecarlo")
BUILTINS = ("pi", "coulomb_ff", "lugre_observer", "friedland_park", "neurofuzzy")


class EnvOptionError(ValueError):
    """A bad environment option; the message is one line naming the option."""


# --------------------------------------------------------------------------- options


def _number(name, value, low=None, *, strict=False) -> float:
    if isinstance(value, (bool, np.bool_, str, bytes)):  # float() would take True as 1 and "0.001" as a number
        raise EnvOptionError(f"{name}: {value!r} is not a number")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise EnvOptionError(f"{name}: {value!r} is not a number") from None
    if not math.isfinite(v) or (low is not None and (v <= low if strict else v < low)):
        need = "finite" if low is None else f"finite and {'>' if strict else '>='} {low}"
        raise EnvOptionError(f"{name}: {value!r} must be {need}")
    return v


def _friction_option(friction):
    from fricomp import bench

    if friction is None or isinstance(friction, fr.Friction):
        return friction
    if friction == "none":
        return fr.NoFriction()
    try:
        return bench.make_friction(friction)
    except ValueError:
        raise EnvOptionError(
            f"friction: unknown {friction!r} (none, {', '.join(bench.FRICTIONS)}, or a fricomp.friction model)"
        ) from None


def _sensor_option(sensor) -> Sensor:
    from fricomp import montecarlo

    if isinstance(sensor, Sensor):
        return sensor
    if sensor == "ideal":
        return Sensor()
    if sensor == "paper":
        return presets.paper_sensor()
    if sensor == "encoder":
        return Sensor(
            kind="encoder", counts_per_rev=float(montecarlo.ENCODER_COUNTS), noise_std=montecarlo.ENCODER_NOISE
        )
    raise EnvOptionError(f"sensor: unknown {sensor!r} ({', '.join(SENSORS)}, or a fricomp.Sensor)")


def _controller_option(controller) -> Controller:
    from fricomp import bench

    if isinstance(controller, Controller):
        ctrl = controller
    elif controller in BUILTINS:
        ctrl = bench.make_controller(controller)
    else:
        raise EnvOptionError(f"controller: unknown {controller!r} ({', '.join(BUILTINS)}, or a fricomp Controller)")
    if ctrl.name == "oracle":
        raise EnvOptionError("controller: the oracle sees the true friction, which a compensator may not")
    return ctrl


def _reference_option(reference):
    if isinstance(reference, str):
        reference = (reference,)
    if isinstance(reference, np.ndarray):
        if reference.dtype.kind not in "fiu":  # booleans were read as 0/1, text failed in numpy
            raise EnvOptionError(f"reference: an array must hold numbers, not {reference.dtype}")
        arr = np.asarray(reference, dtype=float)
        if arr.ndim != 1 or arr.size < 2 or not np.all(np.isfinite(arr)):
            raise EnvOptionError("reference: an array must be 1-D, finite, with at least 2 samples")
        peak = float(np.max(np.abs(arr)))
        if peak > lib.FC_MAX_SPEED:  # 1e308 overflowed the float32 observation (inf and a numpy warning)
            raise EnvOptionError(
                f"reference: |w_d| must be <= {lib.FC_MAX_SPEED} rad/s (FC_MAX_SPEED, a runaway beyond it), "
                f"got {peak:g}"
            )
        return [arr.copy()]
    try:
        kinds = tuple(reference)
    except TypeError:
        raise EnvOptionError(f"reference: {reference!r} is not a kind, a list of kinds or an array") from None
    if not kinds:
        raise EnvOptionError("reference: no reference kind given")
    for k in kinds:
        if k not in REFERENCES:
            raise EnvOptionError(f"reference: unknown kind {k!r} ({', '.join(REFERENCES)})")
    return list(kinds)


def _randomize_option(randomize) -> dict:
    if randomize is None:
        return {}
    if not isinstance(randomize, dict):
        raise EnvOptionError(f"randomize: {randomize!r} is not a mapping such as {{'inertia': (0.7, 1.3)}}")
    out = {}
    for key, rng in randomize.items():
        if key not in RANDOMIZABLE:
            raise EnvOptionError(f"randomize: unknown key {key!r} ({', '.join(RANDOMIZABLE)})")
        try:
            lo, hi = (float(x) for x in rng)
        except (TypeError, ValueError):
            raise EnvOptionError(f"randomize.{key}: {rng!r} is not a (low, high) pair of scale factors") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
            raise EnvOptionError(f"randomize.{key}: ({lo}, {hi}) must be scale factors with 0 < low <= high")
        out[key] = (lo, hi)
    return out


_F = TypeVar("_F", bound=fr.Friction)


def _scale_friction(f: _F, s: float) -> _F:
    """Every friction torque level of ``f`` times ``s`` (velocities and shapes unchanged)."""
    if isinstance(f, fr.Asymmetric):
        return dataclasses.replace(f, positive=_scale_friction(f.positive, s), negative=_scale_friction(f.negative, s))
    changes = {k: getattr(f, k) * s for k in ("coulomb", "breakaway") if hasattr(f, k)}
    if isinstance(f, fr.Table):
        changes = {"torque": tuple(t * s for t in f.torque)}
    return dataclasses.replace(f, **changes) if changes else f


# --------------------------------------------------------------------------- episodes


class _Episodes:
    """Draws and builds episodes: reference, plant, sensor and the C config; shared by both env classes."""

    def __init__(
        self,
        *,
        plant,
        friction,
        sensor,
        controller,
        controller_params,
        reference,
        mode,
        period,
        family,
        family_friction,
        randomize,
        reseed_sensor,
        load,
        controller_from=None,
    ):
        self.period = _number("period", period, 0, strict=True)
        self.snapshot = None
        if controller_from is not None:
            from fricomp.runtime import Simulation

            if not isinstance(controller_from, Simulation):
                raise EnvOptionError(
                    f"controller_from: expected a fricomp.Simulation, got {type(controller_from).__name__}"
                )
            if controller_from.period != self.period:
                raise EnvOptionError(
                    f"controller_from: its period {controller_from.period} s is not the environment's {self.period} s"
                )
            if controller_params is not None:
                raise EnvOptionError("controller_from: give it or controller_params, not both")
            controller = controller_from.controller
            # the whole controller state (weights, phase, identification, floor), copied into every episode
            self.snapshot = bytes(ffi.buffer(controller_from._controller_ptr()))
        if mode not in MODES:
            raise EnvOptionError(f"mode: unknown {mode!r} ({', '.join(MODES)})")
        self.mode = MODES[mode]
        if plant is not None and not isinstance(plant, Plant):
            raise EnvOptionError(f"plant: expected a fricomp.Plant, got {type(plant).__name__}")
        base = plant if plant is not None else presets.paper_plant()
        f = _friction_option(friction)
        self.plant = dataclasses.replace(base, friction=f) if f is not None else base
        self.sensor = _sensor_option(sensor)
        self.controller = _controller_option(controller)
        self.params = None
        if controller_params is not None:
            if not isinstance(self.controller, NeuroFuzzyController):
                raise EnvOptionError("controller_params: only a neuro-fuzzy controller has parameters to load")
            try:
                self.params = params_format.to_c(controller_params)
            except params_format.ParamsError as exc:
                raise EnvOptionError(f"controller_params: {exc}") from None
        self.references = _reference_option(reference)
        for kind in self.references:  # an episode of 0 or 1 samples failed in step(), one of 1e300 in numpy
            if isinstance(kind, str):
                duration = protocol.EVALUATION_DURATIONS[kind]
                n = round(duration / self.period)
                if not 2 <= n <= MAX_SAMPLES:
                    raise EnvOptionError(
                        f"period: {period!r} gives the {duration:g} s {kind!r} reference {n:.3g} samples "
                        f"(it needs 2 to {MAX_SAMPLES:.0e})"
                    )
        if family not in FAMILIES:
            raise EnvOptionError(f"family: unknown {family!r} (None or 'montecarlo')")
        self.family = family
        from fricomp import montecarlo

        if family is not None:
            try:
                montecarlo.randomised_case(family_friction, 1, 0)
            except (ValueError, KeyError):
                raise EnvOptionError(f"family_friction: {family_friction!r} cannot be randomised") from None
        self.family_friction = family_friction
        self.randomize = _randomize_option(randomize)
        if not isinstance(reseed_sensor, (bool, np.bool_)):  # bool("no") was True
            raise EnvOptionError(f"reseed_sensor: {reseed_sensor!r} is not True or False")
        self.reseed_sensor = bool(reseed_sensor)
        self.load = _number("load", load)
        self._kind_cache = {}
        limit = min(self.plant.torque_limit, self.controller.pi.output_limit)
        self.action_limit = float(limit if math.isfinite(limit) else 1e3)
        # build once now: the C core's verdict on the configuration belongs to construction
        self.build(np.random.default_rng(0), self.alloc())

    @staticmethod
    def alloc():
        return ffi.new("fc_env_t *")

    def reference_for(self, rng):
        i = int(rng.integers(len(self.references))) if len(self.references) > 1 else 0
        ref = self.references[i]
        if isinstance(ref, np.ndarray):
            return "tracking", ref
        if ref not in self._kind_cache:
            self._kind_cache[ref] = np.ascontiguousarray(protocol.evaluation_reference(ref, self.period))
        return ref, self._kind_cache[ref]

    def draw_plant(self, rng) -> tuple[Plant, dict]:
        from fricomp import montecarlo

        plant, drawn = self.plant, {}
        if self.family == "montecarlo":
            case = montecarlo.randomised_case(self.family_friction, int(rng.integers(2**31 - 1)), 0)
            plant, drawn = case["plant"], dict(case["params"])
        scale = {k: float(rng.uniform(*r)) for k, r in self.randomize.items()}
        if scale:
            plant = dataclasses.replace(
                plant,
                inertia=plant.inertia * scale.get("inertia", 1.0),
                damping=plant.damping * scale.get("damping", 1.0),
                friction=_scale_friction(plant.friction, scale.get("friction", 1.0)),
            )
            drawn.update({f"{k}_scale": v for k, v in scale.items()})
        return plant, drawn

    def build(self, rng, env_ptr):
        """Draw an episode and initialise ``env_ptr`` (an ``fc_env_t *``); returns (kind, reference, info)."""
        kind, ref = self.reference_for(rng)
        plant, drawn = self.draw_plant(rng)
        sensor = self.sensor
        if self.reseed_sensor:
            sensor = dataclasses.replace(sensor, seed=int(rng.integers(1, 2**31 - 1)))
        cfg = ffi.new("fc_sim_config_t *", lib.fc_sim_default_config())
        marshal.fill(plant, cfg.plant, "plant")
        marshal.fill(sensor, cfg.sensor, "sensor")
        cfg.controller = self.controller.c_config(self.period)[0]
        try:  # the C core's verdict, naming the field of the plant, sensor or controller given
            parts = types.SimpleNamespace(plant=plant, sensor=sensor, controller=self.controller, period=self.period)
            marshal.validate(lib.fc_env_validate, cfg, parts, "", self.mode, table=Simulation.C_TABLE)
        except marshal.FieldError as refused:
            raise EnvOptionError(str(refused)) from None
        st = lib.fc_env_init(env_ptr, cfg, self.mode)
        if st != lib.FC_OK:
            err = CoreError("environment", st)
            raise EnvOptionError(f"plant/sensor/controller: rejected by the C core ({err.status})")
        if self.snapshot is not None:
            ffi.memmove(ffi.addressof(env_ptr.sim, "controller"), self.snapshot, len(self.snapshot))
        if self.params is not None:
            st = lib.fc_controller_set_params(ffi.addressof(env_ptr.sim, "controller"), self.params)
            if st != lib.FC_OK:
                raise EnvOptionError(f"controller_params: rejected by the C core ({CoreError('', st).status})")
        return kind, ref, {"plant": plant, "sensor_seed": sensor.seed, **drawn}


def _reward_terms(reference_next, velocity, action, scale, dead_zone_weight, action_weight, action_limit):
    """The rewards of a batch (module docstring): the action penalty on the action clipped to
    the action space, a sum beyond the floating-point range saturated at -float max."""
    with np.errstate(over="ignore", invalid="ignore"):
        e = reference_next - velocity
        r = -scale * e * e
        if dead_zone_weight:
            stuck = (np.abs(reference_next) > STUCK_THRESHOLD) & (np.abs(velocity) <= STUCK_THRESHOLD)
            r = r - dead_zone_weight * stuck
        if action_weight:
            a = np.clip(action, -action_limit, action_limit)
            r = r - action_weight * a * a
    return np.nan_to_num(r, nan=-_FLOAT_MAX, neginf=-_FLOAT_MAX)


_FLOAT_MAX = float(np.finfo(np.float64).max)


class FrictionCompensationEnv(gymnasium.Env):
    """One friction plant under the paper's PI (or another built-in controller), stepped in C.

    Parameters
    ----------
    plant : fricomp.Plant, default presets.paper_plant()
    friction : str or fricomp.friction.Friction, optional
        Replaces the plant's friction: a ``fricomp bench`` model name (``coulomb``,
        ``stribeck``, ``lugre``, ``dahl``, ``asymmetric``), ``none``, or a model.
    sensor : {"paper", "ideal", "encoder"} or fricomp.Sensor, default "paper"
        ``paper``: ideal + 0.002 rad/s noise; ``encoder``: the Monte Carlo's 17-bit encoder.
    controller : str or fricomp.Controller, default "pi"
        The built-in controller the action is added to (mode ``add``): ``pi`` (the paper
        PI), ``coulomb_ff``, ``lugre_observer``, ``friedland_park``, ``neurofuzzy``.
    controller_params : dict, optional
        Learned neuro-fuzzy parameters loaded at every reset.
    controller_from : fricomp.Simulation, optional
        Start every episode's controller from this simulation's controller state as it is
        now (learned weights, commissioning phase, identification, Jacobian floor); its
        controller replaces ``controller``. For a controller prepared by any protocol.
    reference : str, sequence of str, or array, default "sine"
        Benchmark reference kind(s) (one drawn per episode) or a custom reference array.
    mode : {"add", "torque"}, default "add"
        ``add``: T = sat(T1 + T2 + a); ``torque``: T = a (the agent commands everything).
    period : float, default 0.001
        Control period [s].
    family : {None, "montecarlo"}
        ``montecarlo``: every episode's plant is drawn from ``fricomp montecarlo``'s family
        (J, B ±30 %, friction levels ±50 %, w_s ×/÷ 2) for ``family_friction``.
    family_friction : str, default "stribeck"
    randomize : dict, optional
        Extra scale factors drawn per episode, e.g. ``{"inertia": (0.8, 1.2), "friction": (0.5, 1.5)}``.
    reseed_sensor : bool, default True
        Draw the sensor-noise seed per episode (False: the sensor's own seed, as ``fricomp bench``).
    load : float, default 0
        Constant load torque T_d [N·m].
    reward_scale, dead_zone_weight, action_weight : float
        Reward terms (module docstring); defaults 1, 0, 0.

    Raises
    ------
    EnvOptionError
        A bad option, in one line naming it (including the C core's rejection of a plant).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        *,
        plant=None,
        friction=None,
        sensor="paper",
        controller="pi",
        controller_params=None,
        controller_from=None,
        reference="sine",
        mode="add",
        period=presets.PERIOD,
        family=None,
        family_friction="stribeck",
        randomize=None,
        reseed_sensor=True,
        load=0.0,
        reward_scale=1.0,
        dead_zone_weight=0.0,
        action_weight=0.0,
    ):
        # keywords: fourteen options of one kind (names) passed in order were one swap from a silent mix-up
        self._episodes = _Episodes(
            plant=plant,
            friction=friction,
            sensor=sensor,
            controller=controller,
            controller_params=controller_params,
            reference=reference,
            mode=mode,
            period=period,
            family=family,
            family_friction=family_friction,
            randomize=randomize,
            reseed_sensor=reseed_sensor,
            load=load,
            controller_from=controller_from,
        )
        self.reward_scale = _number("reward_scale", reward_scale, 0)
        self.dead_zone_weight = _number("dead_zone_weight", dead_zone_weight, 0)
        self.action_weight = _number("action_weight", action_weight, 0)
        lim = self._episodes.action_limit
        self.action_space = spaces.Box(-lim, lim, shape=(1,), dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(len(OBSERVATION),), dtype=np.float32)
        self._env = self._episodes.alloc()
        self._out = ffi.new("fc_env_sample_t *")
        self._ref = None
        self._k = 0
        self.kind = None
        self.period = self._episodes.period

    def _obs(self, k):
        e = self._env
        r = self._ref[k]
        y = e.measured
        return np.array((r, y, r - y, e.error_integral, e.measured_past, e.torque_past), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        _no_options(options)
        super().reset(seed=seed)
        self.kind, self._ref, info = self._episodes.build(self.np_random, self._env)
        self._k = 0
        info["velocity"] = float(self._env.sim.plant.velocity)
        info["kind"] = self.kind
        return self._obs(0), info

    def step(self, action):
        if self._ref is None:
            raise RuntimeError("step() before reset()")
        if self._k >= self._ref.size:  # was an IndexError from the reference array
            raise RuntimeError(f"step() after the episode ended (truncated after {self._k} steps); call reset()")
        a = float(action) if type(action) is float and math.isfinite(action) else float(_actions(action, 1)[0])
        ref = self._ref
        n = ref.size
        k = self._k
        out = self._out
        lib.fc_env_step(self._env, ref[k], a, self._episodes.load, out)  # the whole sample, in C
        k += 1
        self._k = k
        truncated = k >= n
        r_next = ref[k if k < n else n - 1]
        w = out.velocity
        e = r_next - w
        reward = -self.reward_scale * e * e
        if self.dead_zone_weight and abs(r_next) > STUCK_THRESHOLD and abs(w) <= STUCK_THRESHOLD:
            reward -= self.dead_zone_weight
        if self.action_weight:  # on the action within the action space (module docstring)
            lim = self._episodes.action_limit
            ac = a if -lim <= a <= lim else math.copysign(lim, a)
            reward -= self.action_weight * ac * ac
        if not math.isfinite(reward):  # beyond the floating-point range (huge weights or velocity)
            reward = -_FLOAT_MAX
        info = {"velocity": w, "torque": out.torque, "t2": out.t2, "friction": out.friction, "faults": out.faults}
        return self._obs(k if k < n else n - 1), float(reward), False, truncated, info


def _actions(action, n: int, dtype=np.float64) -> np.ndarray:
    """``n`` finite torques [N·m] from an action (None, text, booleans or another count are refused)."""
    arr = np.asarray(action)
    if arr.size != n or arr.dtype.kind not in "fiu":
        raise EnvOptionError(f"action: must be {n} number{'s' if n > 1 else ''}, got {action!r}"[:200])
    out = arr.astype(dtype).reshape(n)
    if not np.all(np.isfinite(out)):
        raise EnvOptionError(f"action: must be finite, got {action!r}"[:200])
    return out


def _no_options(options) -> None:
    if options:  # nothing is read from them: an option given here would be silently ignored
        raise EnvOptionError(f"options: reset() takes none (set them when making the env), got {options!r}"[:200])


class FrictionCompensationVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` plants stepped by one C call (``fc_env_step_many``) per step.

    Options as :class:`FrictionCompensationEnv`. Sub-environment i draws its episodes
    from ``numpy.random.default_rng([seed, i])``; an episode that ends is reset at the
    next step (Gymnasium's NEXT_STEP autoreset: that step returns the reset observation,
    reward 0, and ignores the action).
    """

    metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 8, **options):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise EnvOptionError(f"num_envs: {num_envs!r} must be an integer >= 1")
        single = FrictionCompensationEnv(**options)  # validates every option
        self._single = single
        self._episodes = single._episodes
        self.num_envs = int(num_envs)
        self.single_action_space = single.action_space
        self.single_observation_space = single.observation_space
        self.action_space = gymnasium.vector.utils.batch_space(single.action_space, self.num_envs)
        self.observation_space = gymnasium.vector.utils.batch_space(single.observation_space, self.num_envs)
        n = self.num_envs
        self._envs = ffi.new("fc_env_t[]", n)
        self._out = ffi.new("fc_env_sample_t[]", n)
        out_dtype = np.dtype(
            {
                "names": list(_INFO_SIGNALS),
                "formats": [np.float64] * len(_INFO_SIGNALS),
                "offsets": [ffi.offsetof("fc_env_sample_t", k) for k in _INFO_SIGNALS],
                "itemsize": ffi.sizeof("fc_env_sample_t"),
            }
        )
        self._samples = np.frombuffer(ffi.buffer(self._out), dtype=out_dtype)
        env_size = ffi.sizeof("fc_env_t")

        def field(name):
            return np.ndarray(
                (n,),
                np.float64,
                buffer=ffi.buffer(self._envs),
                offset=ffi.offsetof("fc_env_t", name),
                strides=(env_size,),
            )

        self._measured, self._measured_past = field("measured"), field("measured_past")
        self._integral, self._torque_past = field("error_integral"), field("torque_past")
        self._refs = np.zeros((n, 2))
        self._lengths = np.ones(n, dtype=np.int64)
        self._k = np.zeros(n, dtype=np.int64)
        self._rngs = [np.random.default_rng([0, i]) for i in range(n)]
        self._autoreset = np.zeros(n, dtype=bool)
        self._action = np.zeros(n)
        self._ref_now = np.zeros(n)
        self._loads = np.full(n, self._episodes.load)
        self.kinds = [None] * n
        self._started = False

    def _reset_one(self, i):
        kind, ref, _ = self._episodes.build(self._rngs[i], self._envs + i)
        if ref.size > self._refs.shape[1]:
            grown = np.empty((self.num_envs, ref.size))
            grown[:, : self._refs.shape[1]] = self._refs
            grown[:, self._refs.shape[1] :] = self._refs[:, -1:]
            self._refs = grown
        self._refs[i, : ref.size] = ref
        self._refs[i, ref.size :] = ref[-1]
        self._lengths[i] = ref.size
        self._k[i] = 0
        self.kinds[i] = kind

    def _obs(self):
        r = self._refs[np.arange(self.num_envs), np.minimum(self._k, self._lengths - 1)]
        y = self._measured
        return np.stack((r, y, r - y, self._integral, self._measured_past, self._torque_past), axis=1).astype(
            np.float32
        )

    def reset(self, *, seed=None, options=None):
        _no_options(options)
        if seed is not None:
            seeds = list(seed) if isinstance(seed, (list, tuple)) else [seed] * self.num_envs
            if len(seeds) != self.num_envs:  # a shorter list was an IndexError, a longer one silently cut
                raise EnvOptionError(f"seed: a list must hold num_envs = {self.num_envs} seeds, got {len(seeds)}")
            for s in seeds:
                if isinstance(s, (bool, np.bool_)) or not isinstance(s, (int, np.integer)) or s < 0:
                    raise EnvOptionError(f"seed: {s!r} must be an integer >= 0"[:200])
            self._rngs = [np.random.default_rng([int(s), i]) for i, s in enumerate(seeds)]
        for i in range(self.num_envs):
            self._reset_one(i)
        self._autoreset[:] = False
        self._started = True
        return self._obs(), {}

    def step(self, actions):
        if not self._started:  # stepped plants that were never initialised, silently
            raise RuntimeError("step() before reset()")
        n = self.num_envs
        np.copyto(self._action, _actions(actions, n))
        idx = np.arange(n)
        np.copyto(self._ref_now, self._refs[idx, np.minimum(self._k, self._lengths - 1)])
        lib.fc_env_step_many(
            self._envs,
            n,
            ffi.cast("fc_real_t *", ffi.from_buffer(self._ref_now)),
            ffi.cast("fc_real_t *", ffi.from_buffer(self._action)),
            ffi.cast("fc_real_t *", ffi.from_buffer(self._loads)),
            self._out,
        )
        self._k += 1
        k_next = np.minimum(self._k, self._lengths - 1)
        r_next = self._refs[idx, k_next]
        s = self._single
        reward = _reward_terms(
            r_next,
            self._samples["velocity"],
            self._action,
            s.reward_scale,
            s.dead_zone_weight,
            s.action_weight,
            self._episodes.action_limit,
        )
        truncated = self._k >= self._lengths
        terminated = np.zeros(n, dtype=bool)
        if self._autoreset.any():
            for i in np.flatnonzero(self._autoreset):
                self._reset_one(i)
            reward[self._autoreset] = 0.0
            truncated[self._autoreset] = False
        self._autoreset = truncated.copy()
        info = {"velocity": self._samples["velocity"].copy(), "torque": self._samples["torque"].copy()}
        return self._obs(), reward, terminated, truncated, info


# --------------------------------------------------------------------------- evaluation on equal terms


def evaluate(env: FrictionCompensationEnv, policy=None, *, seed=None) -> dict:
    """Run one episode and score it with ``fricomp bench``'s metrics (:mod:`fricomp.metrics`).

    Parameters
    ----------
    env : FrictionCompensationEnv
    policy : callable, optional
        ``obs -> action``; default the zero action (the built-in controller alone).
    seed : int, optional
        Passed to ``env.reset``.

    Returns
    -------
    dict
        The metrics of :func:`fricomp.protocol.run_case` for the episode's reference kind
        (computed by the same function), scored on the true velocity w(k), k = 0..n-1.
    """
    from fricomp.result import Result

    obs, info = env.reset(seed=seed)
    kind, ref = env.kind, env._ref
    n = ref.size
    velocity = np.empty(n)
    torque = np.empty(n)
    t2 = np.empty(n)
    faults = np.zeros(n, dtype=np.uint32)
    velocity[0] = info["velocity"]
    zero = np.zeros(1, dtype=np.float32)
    for k in range(n):
        action = zero if policy is None else policy(obs)
        obs, _, _, truncated, info = env.step(action)
        if k + 1 < n:
            velocity[k + 1] = info["velocity"]
        torque[k], t2[k], faults[k] = info["torque"], info["t2"], info["faults"]
    t = env.period * np.arange(n)
    # what an episode does not observe is NaN; an agent has no identifier (0, as for every non-neuro-fuzzy run)
    arrays: dict[str, Any] = {name: np.full(n, np.nan) for name in RECORDED}
    arrays.update({name: np.zeros(n) for name in NEUROFUZZY_ONLY})
    arrays.update(velocity=velocity, torque=torque, t1=torque - t2, t2=t2)
    res = Result(t=t, reference=ref, faults=faults, controller="agent", **arrays)
    return protocol._score(res, kind)


def builtin_controller(
    name: str, kind: str = "sine", *, plant=None, sensor="paper", seed: int = 1, period: float = presets.PERIOD
):
    """A built-in compensator ready for an evaluation episode, prepared as ``fricomp bench`` prepares it.

    The fixed controllers are :func:`fricomp.bench.make_controller`'s. The neuro-fuzzy one
    goes through the phases :func:`fricomp.protocol.run_case` runs before its scored run:
    NNI pre-training and the learning phase on ``kind``, or, for a self-commissioning
    controller, its own excitation and identification followed by the learning phase, at
    the control ``period`` [s] of the environment it is for (the default controller's
    per-sample settings follow it: ``tuned_period``, docs/learning.md).
    Returns ``(controller, simulation or None)``: pass the simulation as ``controller_from``.
    """
    from fricomp import bench

    if name not in BUILTINS:
        raise EnvOptionError(f"controller: unknown {name!r} ({', '.join(BUILTINS)})")
    ctrl = bench.make_controller(name, seed)
    if not isinstance(ctrl, NeuroFuzzyController):
        return ctrl, None
    plant = plant if plant is not None else presets.paper_plant()
    sensor = _sensor_option(sensor)
    period = _number("period", period, 0, strict=True)
    learning = protocol.learning_reference(kind, period)
    if protocol.commissions(ctrl):
        c = ctrl.commission
        n_excite, n_learn = (int(round(x / period)) for x in (c.excite_time, c.learn_time))
        sim = protocol.closed_loop(plant, ctrl, sensor, period)
        sim.run(np.concatenate([np.zeros(n_excite), np.resize(learning, n_learn)]))
    else:
        sim, _ = protocol.pretrained_simulation(
            ctrl, plant, sensor, period, excitation=protocol.pretrain_reference(period, ctrl.nni.seed)
        )
        sim.run(learning)
    sim.restart()
    return sim.controller, sim


def evaluate_builtin(name: str, kind: str = "sine", *, seed: int = 1, **options) -> dict:
    """Score built-in compensator ``name`` on the environment (zero action), as ``fricomp bench`` does.

    With the bench's plant and sensor (the defaults, ``sensor=presets.paper_sensor(seed)``)
    the result equals ``fricomp.protocol.run_case(...).metrics`` of that case.
    """
    sensor = options.pop("sensor", presets.paper_sensor(seed))
    plant = options.get("plant")
    period = options.get("period", presets.PERIOD)
    ctrl, sim = builtin_controller(name, kind, plant=plant, sensor=sensor, seed=seed, period=period)
    env = FrictionCompensationEnv(
        controller=ctrl, controller_from=sim, sensor=sensor, reference=kind, reseed_sensor=False, **options
    )
    return evaluate(env, seed=seed)


def _register() -> None:
    for env_id, kwargs in ((ENV_ID, {}), (TORQUE_ENV_ID, {"mode": "torque"})):
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id,
                entry_point="fricomp.gym:FrictionCompensationEnv",
                vector_entry_point="fricomp.gym:FrictionCompensationVectorEnv",
                kwargs=kwargs,
            )


_register()
