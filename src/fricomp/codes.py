"""The C core's fault bits, commissioning phases and reasons as Python enums.

Every member and value is read from the compiled core (``FC_FAULT_*``, ``fc_phase_t``,
``fc_commission_reason_t``): the C owns them. (So mypy, which reads no C, cannot list the
members: the ``type: ignore[misc]`` below say that, and nothing else.)
"""

from __future__ import annotations

import enum

from fricomp.marshal import c_constants, c_enum

__all__ = ["Fault", "Phase", "CommissionReason"]


Fault = enum.IntFlag("Fault", {k: v for k, v in c_constants("FC_FAULT_").items() if v}, module=__name__)  # type: ignore[misc]
Fault.__doc__ = """The controller's sticky fault bits, one flag per ``FC_FAULT_*`` constant of the C core.

``Fault(0)`` is no fault; test one with ``Fault.SATURATED in rt.faults``. An ``int``,
so a logged mask converts back with ``Fault(mask)``.
"""

Phase = enum.IntEnum("Phase", c_enum("fc_phase_t", "FC_PHASE_"), module=__name__)  # type: ignore[misc]
Phase.__doc__ = """Self-commissioning phase of a controller (``FC_PHASE_*`` of the C core).

NONE: no commissioning (the paper's path, PI, baselines); EXCITE: the controller
drives its own excitation and identifies the plant (the caller's reference is
ignored); LEARN: identification passed, the NFN learns and compensates;
COMPENSATE: commissioned, or trained parameters loaded; FAILED: identification
failed its checks, the controller stays a PI with ``Fault.IDENTIFICATION``
(``commission_reason`` says which check).
"""

CommissionReason = enum.IntEnum("CommissionReason", c_enum("fc_commission_reason_t", "FC_COMMISSION_"), module=__name__)  # type: ignore[misc]
CommissionReason.__doc__ = "Which identification check failed (``FC_COMMISSION_*``); OK while none has."
