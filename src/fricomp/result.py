"""The result of a simulation run: signal arrays, metrics, plots and CSV export."""

from __future__ import annotations

import csv
import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from fricomp import metrics as _metrics
from fricomp._io import atomic_open
from fricomp.codes import Phase
from fricomp.signals import COLUMNS, NEUROFUZZY_ONLY, ON_REQUEST, SIGNALS

__all__ = ["Result"]


@dataclass(kw_only=True, eq=False)
class Result:
    """Signals of one run, sample k at ``t[k]``.

    A dataclass with one typed field per signal of :data:`fricomp.signals.SIGNALS` (the C
    core's ``fc_sim_outputs_t``); build one with keywords, e.g. by the runtimes.

    Attributes
    ----------
    t : ndarray
        Time [s].
    reference : ndarray
        w_d [rad/s] (closed loop), or the commanded torque (open loop, ``open_loop`` True).
    velocity, measured, position, torque, t1, t2, friction, nni_output, jacobian : ndarray
        See ``fc_sim_outputs_t`` in ``csrc/fricomp/fc_sim.h``.
    load : ndarray
        The load torque T_d [N·m] (zeros when none; None given is zeros).
    controller : str
        The controller's name (``Controller.name``).
    open_loop : bool
        True for :meth:`fricomp.Simulation.run_open_loop`.
    unknown : tuple of str
        Signals the run could not observe, NaN by design (a user plant's friction).
    true_jacobian : ndarray or None
        The plant's dw(k+1)/dT(k), when requested.
    faults : ndarray of uint32
        Controller fault bits after each sample.
    phase : ndarray of int32 or None
        The controller's :class:`fricomp.Phase` after each sample, for a self-commissioning
        controller (``commission.enable``); None otherwise.
    plant_faults : int
        The plant's sticky fault bits at the end of the run (``FC_PLANT_FAULT_NONFINITE``,
        ``FC_PLANT_FAULT_RUNAWAY``); non-zero means the simulation diverged. From the
        divergence on, the plant holds its last finite state, so every signal stays finite
        but is meaningless.
    divergence_signal : str or None
        Which plant signal diverged first (``velocity``, ``position``, ``friction`` for
        the bristle state of LuGre/Dahl, ``current``), None when the run did not diverge.
    divergence_time : float or None
        Time [s], on the axis of ``t``, of the first sample whose plant state is not
        the true one: the end of the control period in which the plant diverged (it
        may lie before ``t[0]`` when an earlier run of the same simulation diverged),
        None when it did not.
    """

    t: np.ndarray
    reference: np.ndarray
    velocity: np.ndarray
    measured: np.ndarray
    position: np.ndarray
    torque: np.ndarray
    t1: np.ndarray
    t2: np.ndarray
    friction: np.ndarray
    nni_output: np.ndarray
    jacobian: np.ndarray
    faults: np.ndarray
    load: np.ndarray = None  # type: ignore[assignment]  # None -> zeros (__post_init__)
    true_jacobian: np.ndarray | None = None
    phase: np.ndarray | None = None
    controller: str = ""
    open_loop: bool = False
    unknown: tuple[str, ...] = ()
    plant_faults: int = 0
    divergence_signal: str | None = None
    divergence_time: float | None = None

    def __post_init__(self):
        if self.load is None:
            self.load = np.zeros_like(self.t)

    def first_nonfinite(self):
        """The first signal and sample where the run stopped being finite, as ``(name, k)``, or None.

        A plant that diverged (``diverged``: its state ran away beyond the core's
        FC_MAX_SPEED or became non-finite, and the core then held it) counts from
        ``divergence_sample`` on, as ``divergence_signal``.

        Examples
        --------
        >>> import fricomp as fc
        >>> fc.Simulation(fc.Plant(), fc.PIController()).run([1.0] * 10).first_nonfinite() is None
        True
        """
        first = None
        for name in SIGNALS:
            values = getattr(self, name, None)
            if values is None or name in self.unknown:
                continue
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size and (first is None or bad[0] < first[1]):
                first = (name, int(bad[0]))
        if self.diverged:
            # the core stopped a diverging plant (it holds its last finite state from there on)
            k = min(self.divergence_sample, max(self.t.size - 1, 0))
            if first is None or k < first[1]:
                first = (self.divergence_signal, k)
        return first

    @property
    def diverged(self) -> bool:
        """True when the plant diverged (non-finite or runaway state) in this run or before it."""
        return self.plant_faults != 0

    @property
    def divergence_sample(self):
        """Index into ``t`` of the first sample at ``divergence_time`` or later (0 if before this run; may
        equal ``t.size`` when the last period diverged), or None."""
        if self.divergence_time is None:
            return None
        if self.t.size == 0:
            return 0
        return int(max(0, round((self.divergence_time - self.t[0]) / self.period))) if self.period else 0

    @property
    def period(self) -> float:
        return float(self.t[1] - self.t[0]) if self.t.size > 1 else 0.0

    @property
    def error(self):
        """e = w_d - w [rad/s] (true velocity)."""
        return self.reference - self.velocity

    def window(self, start: float | None = None, stop: float | None = None) -> Result:
        """The samples with start <= t < stop, as a new Result (arrays are views)."""
        lo = 0 if start is None else int(np.searchsorted(self.t, start - 1e-12))
        hi = self.t.size if stop is None else int(np.searchsorted(self.t, stop - 1e-12))
        sl = slice(lo, hi)
        arrays: dict[str, Any] = {
            k: v[sl]
            for k, v in ((f.name, getattr(self, f.name)) for f in dataclasses.fields(self))
            if isinstance(v, np.ndarray)
        }
        return dataclasses.replace(self, **arrays)

    def phase_start(self, phase) -> float | None:
        """Time of the first sample in ``phase`` (a :class:`fricomp.Phase` or its name) [s]; None if never.

        E.g. ``res.phase_start("COMPENSATE")``: when self-commissioning was done.
        """
        if self.phase is None:
            return None
        value = Phase[phase] if isinstance(phase, str) else Phase(phase)
        hit = np.flatnonzero(self.phase == value)
        return float(self.t[hit[0]]) if hit.size else None

    def metrics(self, kind: str = "tracking", **kw) -> dict:
        """Metrics of this run (definitions in :mod:`fricomp.metrics`).

        Parameters
        ----------
        kind : {"tracking", "step", "sine"}
            ``tracking``: RMS, max, IAE, ISE. ``step`` adds the step metrics, ``sine``
            the stuck time per zero crossing.
        """
        if kind not in ("tracking", "step", "sine"):
            raise ValueError(f"kind: unknown metric set {kind!r} (tracking, step, sine)")
        if self.t.size == 0:  # e.g. a window beyond the run: was an IndexError
            raise ValueError("metrics: the result holds no samples")
        m = _metrics.tracking(self.reference, self.velocity, self.period)
        if kind == "step":
            m.update(_metrics.step_response(self.t, self.reference, self.velocity, **kw))
        elif kind == "sine":
            st = _metrics.stuck_times(self.t, self.reference, self.velocity, **kw)
            m["stuck_time_per_crossing"] = float(np.mean(st)) if st else 0.0
            m["stuck_times"] = st
        elif kind != "tracking":
            raise ValueError(f"kind: unknown metric set {kind!r} (tracking, step, sine)")
        m["faults"] = int(self.faults[-1]) if self.faults.size else 0
        return m

    def columns(self) -> dict:
        """The signals by CSV column name (``nni_output``, ``jacobian`` for neuro-fuzzy runs only)."""
        cols = {name: getattr(self, name) for name in COLUMNS}
        if self.controller != "neurofuzzy":
            for name in NEUROFUZZY_ONLY:
                del cols[name]
        for name in ON_REQUEST:
            if getattr(self, name) is not None:
                cols[name] = getattr(self, name)
        return cols

    def to_csv(self, path, columns=None) -> None:
        """Write the signals as CSV (header row, full float precision), atomically."""
        cols = self.columns()
        names = list(cols) if columns is None else list(columns)
        data = np.column_stack([cols[n] for n in names])
        with atomic_open(path, newline="") as fh:
            w = csv.writer(fh)
            w.writerow(names)
            w.writerows(data.tolist())

    def plot(self, ax=None, label: str | None = None, reference: bool = True):
        """Velocity against time (and the reference) on a matplotlib axis; returns the axis."""
        from fricomp import plots

        return plots.plot_response(self, ax=ax, label=label, reference=reference)


# every signal of the C core's output struct is a typed field above
_fields = {f.name for f in dataclasses.fields(Result)}
if not set(SIGNALS) <= _fields:  # pragma: no cover
    raise ImportError(f"Result lacks the signals {sorted(set(SIGNALS) - _fields)} of fc_sim_outputs_t")
