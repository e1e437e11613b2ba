"""The runtimes: a controller stepped sample by sample, in closed loop with any plant, or simulated in C.

``Simulation`` copies the model objects (:mod:`fricomp.plant`, :mod:`fricomp.controllers`)
into the C core's ``fc_sim_config_t``, lets the core validate them, and runs whole
trajectories in C (``fc_sim_run``): no per-sample Python.

Examples
--------
>>> import fricomp as fc
>>> sim = fc.Simulation(fc.Plant(friction=fc.friction.Stribeck()), fc.PIController())
>>> res = sim.run(fc.reference.step(duration=2.0, period=sim.period, amplitude=1.0))
>>> bool(0.7 < res.velocity[-1] < 1.0)
True
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from fricomp import marshal, params
from fricomp._c import check, ffi, lib
from fricomp.codes import CommissionReason, Fault, Phase
from fricomp.controllers import Controller, NeuroFuzzyController, OracleController
from fricomp.marshal import Member, Struct
from fricomp.plant import Plant, Sensor
from fricomp.result import Result
from fricomp.signals import ON_REQUEST, PLANT_SIGNALS, RECORDED, SIGNALS

__all__ = ["ControllerRuntime", "PlantLoop", "Simulation", "SIGNALS", "PLANT_SIGNALS"]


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
    "loop_radius",
    "pi_scale",
    "retuned_radius",
    "latency",
    "retries",
    "lag",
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
    def viscous(self) -> float:
        """The learned viscous feedforward b of T2 = NFN + b·w_d [N·m·s/rad] (``viscous_rate``; 0 otherwise)."""
        return float(_core("fc_controller_viscous")(self._controller_ptr()))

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
        """The learned parameters of a neuro-fuzzy controller as a JSON-ready dict (see :mod:`fricomp.params`):
        the NNI and NFN weights and, under ``"commissioning"``, what commissioning left (the gain the
        learning law uses, the PI gains in force, the Jacobian floor, the plausibility bound)."""
        p = ffi.new("fc_nfc_params_t *")
        check(lib.fc_controller_get_params(self._controller_ptr(), p), "controller.params")
        return params.from_c(p)

    def set_params(self, values: dict) -> None:
        """Load parameters from :meth:`get_params`; a refused set raises :class:`fricomp.params.ParamsError`
        naming the value (sizes must match the configuration, values within its projection limits)
        and changes nothing. A commissioning controller then skips commissioning; the set's
        ``"commissioning"`` values replace the controller's (a set without them, format /1, keeps them)."""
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


def _plant_number(value, problem: str, where: str = "plant") -> float:
    """A number a user plant gave (numpy scalars and 0-d arrays too; not a bool, text or a longer array)."""
    try:
        return marshal.real(value, where)
    except marshal.FieldError:
        raise marshal.FieldError(where, problem, value) from None


def _require(value, cls, where: str, what: str) -> None:
    if not isinstance(value, cls):
        raise marshal.FieldError(where, f"must be {what}", value)


def _sample(value, where: str) -> float:
    """One sample for the core: a number (numpy scalars and 0-d arrays too), not a bool or a string.

    A non-finite sample is the core's to handle (a measurement fault, never a non-finite torque).
    """
    if type(value) is float:
        return value
    if isinstance(value, (bool, np.bool_)):
        raise marshal.FieldError(where, "must be a number, not a bool", value)
    return marshal.real(value, where)  # its refusal already says "must be a number"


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
        _require(controller, Controller, "controller", "a Controller")
        self.controller = controller
        self.period = period = marshal.real(period, "period")
        self._c = ffi.new("fc_controller_t *")
        cfg = controller.c_config(period)
        try:
            _validate("fc_controller_validate", cfg, controller, "controller", "controller")
        except marshal.FieldError as err:
            if err.field != "controller.period":
                raise
            raise marshal.FieldError("period", err.problem, err.value, err.status) from None  # the runtime's argument
        check(lib.fc_controller_init(self._c, cfg), "controller")
        _warn_unset_floor(controller)

    def _controller_ptr(self):
        return self._c

    def step(self, reference: float, measured: float, feedforward: float | None = None) -> float:
        """One control period: returns the torque command T(k) [N·m].

        ``feedforward`` [N·m] is the T2 of an :class:`OracleController` (the controller does
        not know the plant: the loop passes the true friction, see :meth:`pi_preview`) and
        is required for it; the other kinds compute their own T2 and do not take one.
        """
        if type(reference) is not float or type(measured) is not float:  # the common case costs one test
            reference, measured = _sample(reference, "reference"), _sample(measured, "measured")
        if feedforward is None:
            if lib.fc_controller_needs_feedforward(self._c):
                raise ValueError(
                    "feedforward: the oracle controller's T2 is the plant's true friction, which only the loop "
                    "knows; pass step(..., feedforward=friction) or use fricomp.Simulation"
                )
            return float(lib.fc_controller_step(self._c, reference, measured))
        if not lib.fc_controller_needs_feedforward(self._c):
            raise ValueError(f"feedforward: only the oracle controller takes one, not {self.controller.name!r}")
        return float(lib.fc_controller_step_ff(self._c, reference, measured, _sample(feedforward, "feedforward"), 0.0))

    def pi_preview(self, reference: float, measured: float) -> float:
        """The PI part T1 [N·m] the next :meth:`step` with these inputs computes, state untouched.

        Its sign is the direction the PI pushes, which the oracle's feed-forward needs at
        rest under stiction (the breakaway level that way).
        """
        return float(lib.fc_controller_pi_preview(self._c, reference, measured))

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

    An :class:`OracleController` needs the plant's true friction, which only the plant
    knows: the plant then provides ``oracle_feedforward(pi_torque) -> torque``, the torque
    an exact friction canceller adds now [N·m] (at rest under stiction, the breakaway
    level in the direction of the sign of ``pi_torque``, the PI part of this sample).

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
        oracle = getattr(plant, "oracle_feedforward", None)
        if isinstance(controller, OracleController) and not callable(oracle):
            raise TypeError(
                "controller: the oracle needs the plant's true friction; give the plant an "
                "oracle_feedforward(pi_torque) method, or use fricomp.Simulation"
            )
        self.plant = plant
        self._step = step
        self._oracle = oracle if isinstance(controller, OracleController) else None
        self.controller = controller
        self.period = marshal.real(period, "period")
        self.runtime = ControllerRuntime(controller, self.period)
        self.measurement = marshal.real(initial_measurement, "initial_measurement")  # float() took "1"
        self.time = 0.0

    def _controller_ptr(self):
        return self.runtime._controller_ptr()

    def _rest(self) -> None:
        reset = getattr(self.plant, "reset", None)
        if callable(reset):
            first = reset()
            self.measurement = (
                _plant_number(first, "reset() must return the first measurement or None") if first is not None else 0.0
            )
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
        if load is not None:
            raise ValueError("load: a user plant applies its own load; use fricomp.Simulation for a load signal")
        if true_jacobian:
            raise ValueError("true_jacobian: needs fricomp's own plant model (fricomp.Simulation)")
        drive = _samples(reference, "reference")
        if drive.ndim != 1 or not np.all(np.isfinite(drive)):
            raise marshal.FieldError("reference", "must be a 1-D array of finite values", drive)
        n = drive.shape[0]
        arrays: dict[str, Any] = {k: np.empty(n) for k in RECORDED}
        faults = np.zeros(n, dtype=np.uint32)
        c = self._controller_ptr()
        nf = isinstance(self.controller, NeuroFuzzyController)
        has_v, has_x = hasattr(self.plant, "velocity"), hasattr(self.plant, "position")
        velocity, measured, position = arrays["velocity"], arrays["measured"], arrays["position"]
        torque, t1, t2 = arrays["torque"], arrays["t1"], arrays["t2"]
        nni_output, jacobian = arrays["nni_output"], arrays["jacobian"]
        m = self.measurement
        step_c, step_p, step_ff, oracle = lib.fc_controller_step, self._step, lib.fc_controller_step_ff, self._oracle
        get_t1, get_t2, get_faults = lib.fc_controller_t1, lib.fc_controller_t2, lib.fc_controller_faults
        get_nni, get_jac = lib.fc_controller_nni_output, lib.fc_controller_jacobian
        phase = np.zeros(n, dtype=np.int32) if _commissions(self.controller) else None
        for k in range(n):
            measured[k] = m
            if has_v:
                v = self.plant.velocity
                velocity[k] = v if isinstance(v, float) else _plant_number(v, "must be one number", "plant.velocity")
            else:
                velocity[k] = m
            if has_x:
                x = self.plant.position
                position[k] = x if isinstance(x, float) else _plant_number(x, "must be one number", "plant.position")
            if oracle is None:
                u = float(step_c(c, drive[k], m))
            else:
                u = float(step_ff(c, drive[k], m, float(oracle(lib.fc_controller_pi_preview(c, drive[k], m))), 0.0))
            torque[k], t1[k], t2[k] = u, get_t1(c), get_t2(c)
            if nf:
                nni_output[k], jacobian[k] = get_nni(c), get_jac(c)
            faults[k] = get_faults(c)
            if phase is not None:
                phase[k] = lib.fc_controller_phase(c)
            out = step_p(u)
            # None, an array of several values, text, a bool (float() took "0.5" and True)...
            m = (
                float(out)
                if isinstance(out, float)  # numpy's float64 too
                else _plant_number(out, "step(torque) must return the measured velocity as one number")
            )
        self.measurement = m
        if not nf:
            nni_output[:] = 0.0
            jacobian[:] = 0.0
        if not has_x:
            position[:] = np.concatenate(([0.0], np.cumsum(velocity[:-1]))) * self.period if n else velocity
        arrays["friction"][:] = np.nan
        t = self.time + self.period * np.arange(n)
        self.time += self.period * n
        return Result(
            t=t,
            reference=drive,
            faults=faults,
            phase=phase,
            controller=self.controller.name,
            unknown=("friction",),
            **arrays,
        )


def _validate(name: str, cfg, obj, path: str, what: str) -> None:
    """Run the C core's validator ``name``: a rejection names the Python field (:func:`fricomp.marshal.raise_for`)."""
    fn = getattr(lib, name, None)
    if fn is not None:  # a core built before the validators: its *_init still refuses, without the field
        marshal.validate(fn, cfg, obj, path, what=what)


def _samples(values, label: str) -> np.ndarray:
    """``values`` as a contiguous float64 array; booleans, complex numbers and text are refused, not converted."""
    if values is None:  # an object array that float64 made [nan]: the message said "got [nan]"
        raise marshal.FieldError(label, "must be numbers, not None", values)
    arr = np.asarray(values)
    if arr.dtype.kind not in "fiu":
        numbers = arr.dtype.kind == "O"  # an object array of numbers converts; of anything else it does not
        if numbers:
            try:
                arr = np.asarray(arr, dtype=np.float64)
            except (TypeError, ValueError):
                numbers = False
        if not numbers:
            raise marshal.FieldError(label, f"must be numbers, not {arr.dtype}", values)
    return np.ascontiguousarray(arr, dtype=np.float64)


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

    C_TABLE: ClassVar[Struct] = Struct(
        "fc_sim_config_t",
        # period after controller: the controller row starts from fc_controller_default_config()
        (Member("plant"), Member("sensor"), Member("controller"), Member("period", "controller.period")),
        default=lambda _: lib.fc_sim_default_config(),
    )

    def __init__(self, plant: Plant, controller: Controller, sensor: Sensor | None = None, period: float = 0.001):
        # None was taken as the default plant or PI silently (and a controller None failed in run())
        _require(plant, Plant, "plant", "a Plant")
        _require(controller, Controller, "controller", "a Controller")
        self.plant = plant
        self.controller = controller
        self.sensor = sensor if sensor is not None else Sensor()
        self.period = marshal.real(period, "period")
        cfg = marshal.new(self, "")
        _validate("fc_sim_validate", cfg, self, "", "simulation")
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
        drive = _samples(drive, label)
        n = drive.shape[0]
        if drive.ndim != 1 or not np.all(np.isfinite(drive)):
            raise marshal.FieldError(label, "must be a 1-D array of finite values", drive)
        if n == 0:
            raise marshal.FieldError(label, "must hold at least one sample", drive)
        load_arr = None
        if load is not None:
            load_arr = _samples(load, "load")
            if load_arr.size == 1:  # a constant load torque
                load_arr = np.full(n, load_arr.reshape(-1)[0])
            if load_arr.shape != (n,) or not np.all(np.isfinite(load_arr)):
                raise marshal.FieldError("load", f"must be a number or a 1-D array of {n} finite values", load_arr)
        names = RECORDED + (ON_REQUEST if true_jacobian else ())
        # one block for every signal: a single allocation (and first touch) instead of
        # ten page-aligned ones, which cost more than the simulation on short runs
        block = np.empty((len(names), n))
        arrays: dict[str, Any] = dict(zip(names, block, strict=True))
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
        plant_faults = self.plant_faults
        return Result(
            t=t,
            reference=drive,
            load=np.zeros(n) if load_arr is None else load_arr,
            faults=faults,
            phase=phase,
            controller=self.controller.name,
            open_loop=(fn is lib.fc_sim_open_loop),
            plant_faults=plant_faults,
            divergence_signal=PLANT_SIGNALS.get(int(self._sim.plant.fault_signal), "velocity")
            if plant_faults
            else None,
            divergence_time=float(self._sim.fault_sample + 1) * self.period if plant_faults else None,
            **arrays,
        )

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
