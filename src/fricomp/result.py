"""The result of a simulation run: signal arrays, metrics, plots and CSV export."""

from __future__ import annotations

import csv

import numpy as np

from fricomp import metrics as _metrics
from fricomp._io import atomic_open

__all__ = ["Result"]


class Result:
    """Signals of one run, sample k at ``t[k]``.

    Attributes
    ----------
    t : ndarray
        Time [s].
    reference : ndarray
        w_d [rad/s] (closed loop), or the commanded torque (open loop, ``open_loop`` True).
    velocity, measured, position, torque, t1, t2, friction, nni_output, jacobian : ndarray
        See ``fc_sim_outputs_t`` in ``csrc/fricomp/fc_sim.h``.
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

    plant_faults = 0
    divergence_signal = None
    divergence_time = None

    def __init__(self, t, drive, load, faults, arrays, controller="", open_loop=False):
        self.t = t
        self.reference = drive
        self.load = load if load is not None else np.zeros_like(t)
        self.faults = faults
        self.controller = controller
        self.open_loop = open_loop
        self.true_jacobian = None
        self.phase = None
        self.unknown = ()  # signals the run could not observe (NaN by design, e.g. a user plant's friction)
        for k, v in arrays.items():
            setattr(self, k, v)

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
        for name in (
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
        ):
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

    def window(self, start: float | None = None, stop: float | None = None) -> "Result":
        """The samples with start <= t < stop, as a new Result (arrays are views)."""
        lo = 0 if start is None else int(np.searchsorted(self.t, start - 1e-12))
        hi = self.t.size if stop is None else int(np.searchsorted(self.t, stop - 1e-12))
        sl = slice(lo, hi)
        arrays = {
            k: getattr(self, k)[sl]
            for k in ("velocity", "measured", "position", "torque", "t1", "t2", "friction", "nni_output", "jacobian")
        }
        r = Result(
            self.t[sl], self.reference[sl], self.load[sl], self.faults[sl], arrays, self.controller, self.open_loop
        )
        r.true_jacobian = None if self.true_jacobian is None else self.true_jacobian[sl]
        r.phase = None if self.phase is None else self.phase[sl]
        r.unknown = self.unknown
        r.plant_faults, r.divergence_signal, r.divergence_time = (
            self.plant_faults,
            self.divergence_signal,
            self.divergence_time,
        )
        return r

    def phase_start(self, phase) -> float | None:
        """Time of the first sample in ``phase`` (a :class:`fricomp.Phase` or its name) [s]; None if never.

        E.g. ``res.phase_start("COMPENSATE")``: when self-commissioning was done.
        """
        if self.phase is None:
            return None
        from fricomp.codes import Phase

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
        cols = {
            "t": self.t,
            "reference": self.reference,
            "velocity": self.velocity,
            "measured": self.measured,
            "torque": self.torque,
            "t1": self.t1,
            "t2": self.t2,
            "friction": self.friction,
            "load": self.load,
        }
        if self.controller == "neurofuzzy":
            cols["nni_output"] = self.nni_output
            cols["jacobian"] = self.jacobian
        if self.true_jacobian is not None:
            cols["true_jacobian"] = self.true_jacobian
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
