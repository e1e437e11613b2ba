"""The names of the signals a run records, in one place.

:data:`SIGNALS` is read from the C core's output struct ``fc_sim_outputs_t`` (one
``fc_real_t`` array per signal): the C writes them, :class:`fricomp.Result` holds them,
the runtimes, the CSV writers, the FMU and gym layers and the command line read the
names from here.
"""

from __future__ import annotations

from fricomp._c import ffi, lib

__all__ = ["SIGNALS", "ON_REQUEST", "RECORDED", "NEUROFUZZY_ONLY", "COLUMNS", "PLANT_SIGNALS"]

SIGNALS: tuple[str, ...] = tuple(
    name
    for name, f in ffi.typeof("fc_sim_outputs_t").fields
    if f.type.kind == "pointer" and f.type.item.cname in ("double", "float")
)
"""Every signal of a run, in the order of ``fc_sim_outputs_t``: velocity, measured, position,
torque, t1, t2, friction, nni_output, jacobian, true_jacobian."""

ON_REQUEST: tuple[str, ...] = ("true_jacobian",)
"""Signals recorded only when asked for (``Simulation.run(..., true_jacobian=True)``: two plant steps a sample)."""

RECORDED: tuple[str, ...] = tuple(s for s in SIGNALS if s not in ON_REQUEST)
"""The signals every run holds."""

NEUROFUZZY_ONLY: tuple[str, ...] = ("nni_output", "jacobian")
"""Signals that only the neuro-fuzzy controller gives a meaning (0 for the others; not in their CSV)."""

COLUMNS: tuple[str, ...] = ("t", "reference", "velocity", "measured", "torque", "t1", "t2", "friction", "load")
COLUMNS += NEUROFUZZY_ONLY
"""The columns of a run's CSV (``Result.to_csv``, ``fricomp simulate``), in their order; ``true_jacobian``
follows when it was recorded."""

PLANT_SIGNALS = {
    lib.FC_PLANT_SIGNAL_VELOCITY: "velocity",
    lib.FC_PLANT_SIGNAL_POSITION: "position",
    lib.FC_PLANT_SIGNAL_BRISTLE: "friction",
    lib.FC_PLANT_SIGNAL_CURRENT: "current",  # the armature current: no signal of its own
}
"""The diverged plant state (``fc_plant_t.fault_signal``) by the name of the signal it shows in."""

# a core whose output struct lost a signal named here fails at import, not in a run
_missing = (set(ON_REQUEST) | set(NEUROFUZZY_ONLY) | set(COLUMNS)) - set(SIGNALS) - {"t", "reference", "load"}
if _missing:  # pragma: no cover
    raise ImportError(f"fc_sim_outputs_t has no {', '.join(sorted(_missing))}: rebuild fricomp's C core")
