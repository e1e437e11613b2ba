"""The evaluation protocol shared by the paper experiments, `fricomp bench` and Monte Carlo.

A case is (controller, plant, sensor, reference kind). The plant is fricomp's
:class:`~fricomp.Plant` (simulated in C) or any plant of yours, an object or a
callable that takes a torque and returns a measurement (:func:`closed_loop`).
Fixed controllers are run once on the evaluation reference. A self-commissioning
neuro-fuzzy controller (``commission.enable``) is stepped untrained for its
commissioning time (it excites and identifies the plant by itself, then learns on
the reference) and then scored from rest. Otherwise the neuro-fuzzy controller
first has its NNI pre-trained on excitation data (closed loop under PI with a
seeded torque dither, NFN frozen), then learns online during a learning phase on
the same kind of reference (LEARNING_TIME simulated seconds at most), and is then
evaluated from rest with learning still on, as in the paper. Every sample is
computed in C; a plant of yours is stepped from Python.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fricomp import marshal, presets
from fricomp import params as params_file
from fricomp import reference as ref
from fricomp.controllers import Controller, NeuroFuzzyController
from fricomp.plant import Plant, Sensor
from fricomp.result import Result
from fricomp.runtime import PlantLoop, Simulation

__all__ = [
    "REFERENCE_KINDS",
    "LEARNING_TIME",
    "PRETRAIN_TIME",
    "PRETRAIN_DITHER",
    "evaluation_reference",
    "learning_reference",
    "CaseResult",
    "run_case",
    "pretrain_reference",
    "pretrained_simulation",
    "identified_jacobian",
    "PretrainingError",
    "compare_with_pi",
    "TARGETS",
    "closed_loop",
    "commissions",
]

REFERENCE_KINDS = ("sine", "step", "triangle")
FIG8_KIND = "sine_step"  # the paper's Fig. 8: a sine, then a step
LEARNING_TIME = 20.0  # s, simulated: NFN online learning before evaluation
PRETRAIN_TIME = 10.0  # s, NNI pre-training on excitation data (with LEARNING_TIME: 30 s in all)
PRETRAIN_DITHER = 1.0  # N·m, uniform torque dither during pre-training


EVALUATION_DURATIONS = {"sine": 8.0, "step": 10.0, "triangle": 20.0, FIG8_KIND: 12.0}
"""Length [s] of each kind's scored reference (:func:`evaluation_reference`)."""


def evaluation_reference(kind: str, period: float = presets.PERIOD) -> np.ndarray:
    """The reference a case is scored on: the Fig. 8 sine (8 s), a 1 rad/s step (10 s), or a slow triangle (20 s)."""
    if not isinstance(kind, str) or kind not in EVALUATION_DURATIONS:
        raise ValueError(f"reference: unknown kind {kind!r} ({', '.join(REFERENCE_KINDS)})")
    duration = EVALUATION_DURATIONS[kind]
    if kind == "sine":
        return ref.sine(duration, period, presets.SINE_AMPLITUDE, presets.SINE_FREQUENCY)
    if kind == "step":
        return ref.step(duration, period, presets.STEP_AMPLITUDE)
    if kind == "triangle":
        return ref.triangle(duration, period, 1.0, 0.05)
    return ref.sine_step(duration, period, presets.SINE_AMPLITUDE, presets.SINE_FREQUENCY, step_time=8.0)


def learning_reference(kind: str, period: float = presets.PERIOD) -> np.ndarray:
    """The learning-phase reference for `kind`: the evaluation signal repeated to LEARNING_TIME.

    For the step the learning signal is a square wave of the same amplitude (steps
    up and down, 5 s each), since a single step teaches nothing after it settles.
    """
    if kind == "step":
        return ref.square(LEARNING_TIME, period, presets.STEP_AMPLITUDE, 0.1)
    base = evaluation_reference(kind, period)
    n = int(round(LEARNING_TIME / period))
    return np.resize(base, n)


EXCITATIONS = ("levels", "chirp")


def pretrain_reference(
    period: float = presets.PERIOD,
    seed: int = 1,
    *,
    duration: float | None = None,
    kind: str = "levels",
    amplitude: float = 1.5,
) -> np.ndarray:
    """Excitation reference for NNI pre-training (the torque dither is added by the controller).

    Parameters
    ----------
    period : float
    seed : int
    duration : float, default PRETRAIN_TIME
    kind : {"levels", "chirp"}
        ``levels``: seeded random velocity levels in ±amplitude held 0.5 s (the preset);
        ``chirp``: a sine of ±amplitude sweeping 0.05 -> 2 Hz.
    amplitude : float, default 1.5
        [rad/s]
    """
    duration = PRETRAIN_TIME if duration is None else duration
    n = max(1, int(round(duration / period)))
    if kind == "levels":
        rng = np.random.default_rng(seed)
        hold = max(1, int(round(0.5 / period)))  # at least one sample a level, whatever the period
        levels = rng.uniform(-amplitude, amplitude, size=n // hold + 1)
        return np.repeat(levels, hold)[:n]
    if kind == "chirp":
        from scipy.signal import chirp

        t = np.arange(n) * period
        return amplitude * chirp(t, f0=0.05, t1=max(t[-1], period), f1=2.0, method="logarithmic")
    raise ValueError(f"excitation: unknown kind {kind!r} ({', '.join(EXCITATIONS)})")


@dataclass
class CaseResult:
    metrics: dict
    result: Result
    learning: Result | None = None
    pretrain: Result | None = None
    params: dict | None = field(default=None, repr=False)
    commissioning: dict | None = None
    """Of a self-commissioning controller: ``phase`` and ``reason`` (names) at the end, ``identified_gain``, the
    plant ``time`` given to it [s], and when it entered LEARN and COMPENSATE (``learn_start``,
    ``compensate_start`` [s], None if never)."""


class PretrainingError(RuntimeError):
    """The identifier did not learn a positive torque-to-velocity gain."""


def identified_jacobian(pre: Result) -> float:
    """Median NNI Jacobian over the last 20 % of pre-training [(rad/s)/(N·m)]."""
    tail = pre.jacobian[int(0.8 * pre.jacobian.size) :]
    return float(np.median(tail))


def closed_loop(plant, controller: Controller, sensor: Sensor | None = None, period: float = presets.PERIOD):
    """The closed loop of ``controller`` on ``plant``, the plant at rest.

    ``plant`` is fricomp's :class:`Plant` (a :class:`Simulation`, run in C, with
    ``sensor``), or any plant of yours: an object with ``step(torque) ->
    measurement`` or a callable ``torque -> measurement``, stepped sample by sample
    through :class:`fricomp.ControllerRuntime` (a :class:`fricomp.PlantLoop`; see
    there for the optional ``reset()``, ``velocity`` and ``position``). A plant of
    yours measures for itself, so ``sensor`` must then be None; ``reset()``, if it
    has one, is called first.
    """
    if isinstance(plant, Plant):
        return Simulation(plant, controller, sensor, period)
    if sensor is not None:
        raise ValueError("sensor: a plant of your own returns its own measurement; give no sensor")
    loop = PlantLoop(plant, controller, period)
    loop.restart()
    return loop


def commissions(controller: Controller) -> bool:
    """True when ``controller`` identifies and learns by itself in the C core (``commission.enable``)."""
    from fricomp.runtime import _commissions

    return _commissions(controller)


def pretrained_simulation(
    controller: NeuroFuzzyController,
    plant,
    sensor: Sensor | None = None,
    period: float = presets.PERIOD,
    *,
    excitation=None,
    dither: float = PRETRAIN_DITHER,
    true_jacobian: bool = False,
):
    """Pre-train the NNI, then return a closed loop that starts from those weights.

    Pre-training runs the controller with the NFN frozen and a seeded uniform torque
    dither of ±``dither`` on ``excitation`` (default :func:`pretrain_reference`); the
    returned loop (a :class:`Simulation`, or a :class:`fricomp.PlantLoop` for a plant
    of your own, see :func:`closed_loop`) holds the identified NNI, the jacobian floor
    asked for by ``controller.jacobian_floor_fraction``, and the plant at rest.

    Raises
    ------
    PretrainingError
        When a floor is asked for and the identified dw/dT is not positive.
    """
    if excitation is None:
        excitation = pretrain_reference(period, controller.nni.seed)
    pre_sim = closed_loop(plant, controller.replace(dither=dither, learn_nfn=False, learn_nni=True), sensor, period)
    pre = _run(pre_sim, excitation, "pre-training", true_jacobian=true_jacobian)
    sim = closed_loop(plant, _with_jacobian_floor(controller, pre), sensor, period)
    # the identified weights only: this loop's Jacobian floor is the one set from pre-training above
    sim.set_params(params_file.without_commissioning(pre_sim.get_params()))
    return sim, pre


def _run(sim, reference, phase: str, load=None, *, true_jacobian: bool = False) -> Result:
    """One phase of the protocol on ``sim``; on a plant of your own its velocities must be finite.

    A non-finite *measurement* alone is the controller's to handle (a measurement fault, 0 N·m,
    as in :meth:`fricomp.ControllerRuntime.step`) and the run goes on. The velocity the metrics
    are computed on (the plant's ``velocity``, else its measurement) cannot be scored when it is
    not finite: that stops the run with a :class:`fricomp.marshal.FieldError` naming the plant's
    signal, the sample and the phase (the metrics were NaN, silently).
    """
    res = sim.run(reference, load, true_jacobian=true_jacobian)
    if isinstance(sim, PlantLoop):
        bad = np.flatnonzero(~np.isfinite(res.velocity))
        if bad.size:
            k = int(bad[0])
            where = "plant.velocity" if hasattr(sim.plant, "velocity") else "plant"
            what = "is not finite" if where == "plant.velocity" else "step(torque) returned a non-finite measurement"
            raise marshal.FieldError(
                where,
                f"{what} at sample {k} (t = {res.t[k]:.6g} s) of the {phase} run; the protocol cannot score it",
                float(res.velocity[k]),
            )
    return res


def _with_jacobian_floor(controller: NeuroFuzzyController, pre: Result) -> NeuroFuzzyController:
    """Set jacobian_min from pre-training when the controller asks for it (jacobian_floor_fraction)."""
    if controller.jacobian_floor_fraction is None:
        return controller
    j = identified_jacobian(pre)
    if not j > 0:
        raise PretrainingError(f"NNI pre-training identified dw/dT = {j:.4g} <= 0; more excitation is needed")
    return controller.replace(jacobian_min=controller.jacobian_floor_fraction * j)


def _score(res: Result, kind: str) -> dict:
    if kind == FIG8_KIND:
        # dead zone on the sine part, step metrics on the step part
        m = res.metrics("sine")
        step = res.window(8.0).metrics("step", step_time=8.0)
        m.update(
            {
                f"step_{k}": v
                for k, v in step.items()
                if k in ("rise_time", "overshoot", "settling_time", "steady_state_error")
            }
        )
        return m
    return res.metrics("step" if kind == "step" else "sine" if kind in ("sine", "triangle") else "tracking")


def run_case(
    controller: Controller,
    plant,
    sensor: Sensor | None = None,
    kind: str = "sine",
    *,
    period: float = presets.PERIOD,
    keep_signals: bool = True,
    true_jacobian: bool = False,
    progress=None,
    evaluation=None,
    learning=None,
    load=None,
) -> CaseResult:
    """Run one case of the protocol and score it.

    Parameters
    ----------
    controller : Controller
    plant : Plant, or a plant of your own
        An object with ``step(torque) -> measurement`` or a callable (:func:`closed_loop`).
    sensor : Sensor, optional
        For fricomp's :class:`Plant` only (default ideal).
    kind : {"sine", "step", "triangle"}
    period : float
    keep_signals : bool
        Keep the learning/pre-training results (memory) as well as the evaluation.
    true_jacobian : bool
        Record the plant's true sensitivity beside the NNI's Jacobian.
    progress : fricomp.progress.Progress, optional
        Advanced by the samples of each phase.
    evaluation : array_like, optional
        The scored reference w_d(k) instead of :func:`evaluation_reference` (``kind``
        then only picks the metrics: ``step`` the step metrics, else the stuck time).
    learning : array_like, optional
        The learning-phase reference; default :func:`learning_reference`, or with
        ``evaluation`` given, ``evaluation`` repeated to LEARNING_TIME.
    load : array_like or float, optional
        Load torque T_d(k) during the scored run [N·m] (the phases before it run unloaded).

    Returns
    -------
    CaseResult
    """
    if isinstance(plant, Plant):
        sensor = sensor if sensor is not None else Sensor()
    if evaluation is None:
        evaluation = evaluation_reference(kind, period)
        learning = learning_reference(kind, period) if learning is None else ref.from_array(learning)
    else:
        evaluation = ref.from_array(evaluation)
        learning = (
            np.resize(evaluation, int(round(LEARNING_TIME / period))) if learning is None else ref.from_array(learning)
        )
    pre = learn = None
    params = None
    nf = controller if isinstance(controller, NeuroFuzzyController) else None
    self_commissioning = nf is not None and commissions(nf)
    if nf is not None and self_commissioning:
        # the controller excites and identifies by itself (ignoring the reference meanwhile), then learns on
        # the reference for learn_time: one run of excite_time + learn_time, no pre-training here
        c = nf.commission
        n_excite, n_learn = (int(round(x / period)) for x in (c.excite_time, c.learn_time))
        phases = [np.concatenate([np.zeros(n_excite), np.resize(learning, n_learn)])]
    elif nf is not None:
        phases = [pretrain_reference(period, nf.nni.seed), learning]
    else:
        phases = []
    if progress is not None:
        progress.total += sum(p.size for p in phases) + evaluation.size

    def advance(n):
        if progress is not None:
            progress.update(n)

    if self_commissioning:
        sim = closed_loop(plant, controller, sensor, period)
        learn = _run(sim, phases[0], "commissioning", true_jacobian=true_jacobian)
        advance(phases[0].size)
        sim.restart()
    elif nf is not None:
        sim, pre = pretrained_simulation(nf, plant, sensor, period, excitation=phases[0], true_jacobian=true_jacobian)
        advance(phases[0].size)
        learn = _run(sim, phases[1], "learning", true_jacobian=true_jacobian)
        advance(phases[1].size)
        sim.restart()
    else:
        sim = closed_loop(plant, controller, sensor, period)
    res = _run(sim, evaluation, "scored", load, true_jacobian=true_jacobian)
    advance(evaluation.size)
    if isinstance(controller, NeuroFuzzyController):
        params = sim.get_params()
    metrics = _score(res, kind)
    commissioning = None
    if self_commissioning:
        assert learn is not None  # the self-commissioning run above
        done = learn.phase_start("COMPENSATE")
        commissioning = {
            "phase": sim.phase.name,
            "reason": sim.commission_reason.name,
            "identified_gain": sim.identified_gain,
            "time": phases[0].size * period,
            "learn_start": learn.phase_start("LEARN"),
            "compensate_start": done,
        }
    return CaseResult(
        metrics, res, learn if keep_signals else None, pre if keep_signals else None, params, commissioning
    )


def _cut(value: float, pi: float) -> float:
    """1 - value / pi; a PI with nothing to cut (0: it never sticks) gives NaN, or -inf if value > 0."""
    if pi > 0:
        return 1 - value / pi
    return float("nan") if value == 0 else float("-inf")


TARGETS = {"stuck_cut": 0.70, "rms_cut": 0.30, "steady_state_error": 1.0, "extra_overshoot": 5.0}
"""The paper preset's acceptance targets against PI with the same gains (issue 3)."""


def compare_with_pi(
    make_controller,
    seeds=range(1, 21),
    plant=None,
    noise_std: float | None = None,
    *,
    period: float = presets.PERIOD,
) -> list[dict]:
    """Score a controller against PI with the same gains on the sine and the step, one row per seed.

    The PI is the controller's own PI (its gains and torque limit: on a drive of another
    torque scale, the drive's PI), ``presets.paper_pi()`` for a controller without one.

    Parameters
    ----------
    make_controller : callable
        ``seed -> Controller``.
    seeds : iterable of int
        Each seed also seeds the sensor noise (``presets.paper_sensor(seed)``).
    plant : Plant, or a plant of your own, optional
        Default ``presets.paper_plant()``. A plant of your own (see :func:`closed_loop`)
        measures for itself, and needs a ``reset()`` for every run to start at rest (a
        plant without one is refused: each run would start where the last one stopped).
    noise_std : float, optional
        Sensor noise [rad/s] of fricomp's plant; default the preset's (``presets.paper_sensor``).
    period : float, default presets.PERIOD
        Control period Ts [s] of every run (a plant of your own must advance by this much per step).

    Returns
    -------
    list of dict
        Per seed: PI's and the controller's sine and step metrics, the relative cuts
        ``stuck_cut`` and ``rms_cut`` (fractions; NaN when PI's value is 0 and so is the
        controller's, -inf when only PI's is: a PI that never sticks has no dead zone to
        cut), ``extra_overshoot`` (percentage points) and ``passed`` against :data:`TARGETS`.
    """
    from fricomp.controllers import PIController

    plant = plant if plant is not None else presets.paper_plant()
    if not isinstance(plant, Plant) and not callable(getattr(plant, "reset", None)):
        raise TypeError(
            "plant: compare_with_pi runs the PI and the controller on the same plant, each from rest; "
            "a plant of your own needs a reset() method that puts it at rest"
        )
    rows = []
    for seed in seeds:
        if not isinstance(plant, Plant):
            sensor = None
        elif noise_std is None:
            sensor = presets.paper_sensor(seed)
        else:
            sensor = presets.paper_sensor(seed, noise_std)
        ctrl = make_controller(seed)
        # PI with the same gains: the controller's own (a drive's gains and torque limit), not the paper's
        pi = PIController(pi=getattr(ctrl, "pi", None) or presets.paper_pi())
        row = {"seed": seed}
        for kind in ("sine", "step"):
            row[f"pi_{kind}"] = run_case(pi, plant, sensor, kind, period=period, keep_signals=False).metrics
            try:
                row[f"nf_{kind}"] = run_case(ctrl, plant, sensor, kind, period=period, keep_signals=False).metrics
            except PretrainingError as exc:
                row["error"] = str(exc)
        if "error" in row:
            row.update(stuck_cut=float("nan"), rms_cut=float("nan"), extra_overshoot=float("nan"), passed=False)
            rows.append(row)
            continue
        s_pi, s_nf, t_pi, t_nf = row["pi_sine"], row["nf_sine"], row["pi_step"], row["nf_step"]
        row["stuck_cut"] = _cut(s_nf["stuck_time_per_crossing"], s_pi["stuck_time_per_crossing"])
        row["rms_cut"] = _cut(s_nf["rms_error"], s_pi["rms_error"])
        row["extra_overshoot"] = t_nf["overshoot"] - t_pi["overshoot"]
        row["passed"] = bool(
            row["stuck_cut"] >= TARGETS["stuck_cut"]
            and row["rms_cut"] >= TARGETS["rms_cut"]
            and t_nf["steady_state_error"] <= TARGETS["steady_state_error"]
            and row["extra_overshoot"] <= TARGETS["extra_overshoot"]
            and s_nf["faults"] == 0
            and t_nf["faults"] == 0
        )
        rows.append(row)
    return rows
