"""The evaluation protocol shared by the paper experiments, `fricomp bench` and Monte Carlo.

A case is (controller, plant, sensor, reference kind). Fixed controllers are run
once on the evaluation reference. The neuro-fuzzy controller first has its NNI
pre-trained on excitation data (closed loop under PI with a seeded torque dither,
NFN frozen), then learns online during a learning phase on the same kind of
reference (LEARNING_TIME simulated seconds at most), and is then evaluated from
rest with learning still on, as in the paper. Everything per sample runs in C.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fricomp import presets, reference as ref
from fricomp.result import Result
from fricomp.system import Controller, NeuroFuzzyController, Plant, Sensor, Simulation

__all__ = ["REFERENCE_KINDS", "LEARNING_TIME", "PRETRAIN_TIME", "PRETRAIN_DITHER", "evaluation_reference",
           "learning_reference", "CaseResult", "run_case", "pretrain_reference", "pretrained_simulation",
           "identified_jacobian", "PretrainingError", "compare_with_pi", "TARGETS"]

REFERENCE_KINDS = ("sine", "step", "triangle")
FIG8_KIND = "sine_step"  # the paper's Fig. 8: a sine, then a step
LEARNING_TIME = 20.0   # s, simulated: NFN online learning before evaluation
PRETRAIN_TIME = 10.0   # s, NNI pre-training on excitation data (with LEARNING_TIME: 30 s in all)
PRETRAIN_DITHER = 1.0  # N·m, uniform torque dither during pre-training


def evaluation_reference(kind: str, period: float = presets.PERIOD) -> np.ndarray:
    """The reference a case is scored on: the Fig. 8 sine (8 s), a 1 rad/s step (10 s), or a slow triangle (20 s)."""
    if kind == "sine":
        return ref.sine(8.0, period, presets.SINE_AMPLITUDE, presets.SINE_FREQUENCY)
    if kind == "step":
        return ref.step(10.0, period, presets.STEP_AMPLITUDE)
    if kind == "triangle":
        return ref.triangle(20.0, period, 1.0, 0.05)
    if kind == FIG8_KIND:
        return ref.sine_step(12.0, period, presets.SINE_AMPLITUDE, presets.SINE_FREQUENCY, step_time=8.0)
    raise ValueError(f"reference: unknown kind {kind!r} ({', '.join(REFERENCE_KINDS)})")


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


def pretrain_reference(period: float = presets.PERIOD, seed: int = 1, *, duration: float | None = None,
                       kind: str = "levels", amplitude: float = 1.5) -> np.ndarray:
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


class PretrainingError(RuntimeError):
    """The identifier did not learn a positive torque-to-velocity gain."""


def identified_jacobian(pre: Result) -> float:
    """Median NNI Jacobian over the last 20 % of pre-training [(rad/s)/(N·m)]."""
    tail = pre.jacobian[int(0.8 * pre.jacobian.size):]
    return float(np.median(tail))


def pretrained_simulation(controller: NeuroFuzzyController, plant: Plant, sensor: Sensor | None = None,
                          period: float = presets.PERIOD, *, excitation=None, dither: float = PRETRAIN_DITHER,
                          true_jacobian: bool = False) -> tuple[Simulation, Result]:
    """Pre-train the NNI, then return a closed loop that starts from those weights.

    Pre-training runs the controller with the NFN frozen and a seeded uniform torque
    dither of ±``dither`` on ``excitation`` (default :func:`pretrain_reference`); the
    returned simulation holds the identified NNI, the jacobian floor asked for by
    ``controller.jacobian_floor_fraction``, and the plant at rest.

    Raises
    ------
    PretrainingError
        When a floor is asked for and the identified dw/dT is not positive.
    """
    if excitation is None:
        excitation = pretrain_reference(period, controller.nni.seed)
    pre_sim = Simulation(plant, controller.replace(dither=dither, learn_nfn=False, learn_nni=True), sensor, period)
    pre = pre_sim.run(excitation, true_jacobian=true_jacobian)
    sim = Simulation(plant, _with_jacobian_floor(controller, pre), sensor, period)
    sim.set_params(pre_sim.get_params())
    return sim, pre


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
        m.update({f"step_{k}": v for k, v in step.items() if k in ("rise_time", "overshoot", "settling_time",
                                                                    "steady_state_error")})
        return m
    return res.metrics("step" if kind == "step" else "sine" if kind in ("sine", "triangle") else "tracking")


def run_case(controller: Controller, plant: Plant, sensor: Sensor | None = None, kind: str = "sine", *,
             period: float = presets.PERIOD, keep_signals: bool = True, true_jacobian: bool = False,
             progress=None, evaluation=None, learning=None, load=None) -> CaseResult:
    """Run one case of the protocol and score it.

    Parameters
    ----------
    controller : Controller
    plant : Plant
    sensor : Sensor, optional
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
    sensor = sensor if sensor is not None else Sensor()
    if evaluation is None:
        evaluation = evaluation_reference(kind, period)
        learning = learning_reference(kind, period) if learning is None else ref.from_array(learning)
    else:
        evaluation = ref.from_array(evaluation)
        learning = (np.resize(evaluation, int(round(LEARNING_TIME / period))) if learning is None
                    else ref.from_array(learning))
    pre = learn = None
    params = None
    learns = isinstance(controller, NeuroFuzzyController)
    phases = [pretrain_reference(period, controller.nni.seed), learning] if learns else []
    if progress is not None:
        progress.total += sum(p.size for p in phases) + evaluation.size

    def advance(n):
        if progress is not None:
            progress.update(n)

    if learns:
        sim, pre = pretrained_simulation(controller, plant, sensor, period, excitation=phases[0],
                                         true_jacobian=true_jacobian)
        advance(phases[0].size)
        learn = sim.run(phases[1], true_jacobian=true_jacobian)
        advance(phases[1].size)
        sim.restart()
    else:
        sim = Simulation(plant, controller, sensor, period)
    res = sim.run(evaluation, load, true_jacobian=true_jacobian)
    advance(evaluation.size)
    if isinstance(controller, NeuroFuzzyController):
        params = sim.get_params()
    metrics = _score(res, kind)
    return CaseResult(metrics, res, learn if keep_signals else None, pre if keep_signals else None, params)


TARGETS = {"stuck_cut": 0.70, "rms_cut": 0.30, "steady_state_error": 1.0, "extra_overshoot": 5.0}
"""The paper preset's acceptance targets against PI with the same gains (issue 3)."""


def compare_with_pi(make_controller, seeds=range(1, 21), plant: Plant | None = None,
                    noise_std: float | None = None) -> list[dict]:
    """Score a controller against PI on the sine and the step, one row per seed.

    Parameters
    ----------
    make_controller : callable
        ``seed -> Controller``.
    seeds : iterable of int
        Each seed also seeds the sensor noise (``presets.paper_sensor(seed)``).
    plant : Plant, optional
        Default ``presets.paper_plant()``.
    noise_std : float, optional
        Sensor noise [rad/s]; default the preset's (``presets.paper_sensor``).

    Returns
    -------
    list of dict
        Per seed: PI's and the controller's sine and step metrics, the relative cuts
        ``stuck_cut`` and ``rms_cut`` (fractions), ``extra_overshoot`` (percentage
        points) and ``passed`` against :data:`TARGETS`.
    """
    from fricomp.system import PIController

    plant = plant if plant is not None else presets.paper_plant()
    pi = PIController(pi=presets.paper_pi())
    rows = []
    for seed in seeds:
        sensor = presets.paper_sensor(seed) if noise_std is None else presets.paper_sensor(seed, noise_std)
        ctrl = make_controller(seed)
        row = {"seed": seed}
        for kind in ("sine", "step"):
            row[f"pi_{kind}"] = run_case(pi, plant, sensor, kind, keep_signals=False).metrics
            try:
                row[f"nf_{kind}"] = run_case(ctrl, plant, sensor, kind, keep_signals=False).metrics
            except PretrainingError as exc:
                row["error"] = str(exc)
        if "error" in row:
            row.update(stuck_cut=float("nan"), rms_cut=float("nan"), extra_overshoot=float("nan"), passed=False)
            rows.append(row)
            continue
        s_pi, s_nf, t_pi, t_nf = row["pi_sine"], row["nf_sine"], row["pi_step"], row["nf_step"]
        row["stuck_cut"] = 1 - s_nf["stuck_time_per_crossing"] / s_pi["stuck_time_per_crossing"]
        row["rms_cut"] = 1 - s_nf["rms_error"] / s_pi["rms_error"]
        row["extra_overshoot"] = t_nf["overshoot"] - t_pi["overshoot"]
        row["passed"] = bool(row["stuck_cut"] >= TARGETS["stuck_cut"] and row["rms_cut"] >= TARGETS["rms_cut"]
                             and t_nf["steady_state_error"] <= TARGETS["steady_state_error"]
                             and row["extra_overshoot"] <= TARGETS["extra_overshoot"]
                             and s_nf["faults"] == 0 and t_nf["faults"] == 0)
        rows.append(row)
    return rows
