"""The former home of the model objects and runtimes, kept as a re-export for existing imports.

The code lives by job in :mod:`fricomp.plant` (plant, armature, sensor),
:mod:`fricomp.controllers` (PI, NNI, NFN, commissioning, the controller kinds),
:mod:`fricomp.codes` (fault bits and phases), :mod:`fricomp.marshal` (the C structs) and
:mod:`fricomp.runtime` (``ControllerRuntime``, ``PlantLoop``, ``Simulation``). New code
imports from ``fricomp`` itself or from those modules.

Examples
--------
>>> import fricomp as fc
>>> from fricomp.system import Plant, Simulation
>>> Plant is fc.Plant and Simulation is fc.Simulation
True
"""

from __future__ import annotations

from fricomp import codes, controllers, plant, runtime
from fricomp._c import CoreError
from fricomp.codes import *  # noqa: F403  (the re-export: each module's __all__, written once there)
from fricomp.controllers import *  # noqa: F403
from fricomp.marshal import c_fields as _c_fields
from fricomp.plant import *  # noqa: F403
from fricomp.runtime import *  # noqa: F403
from fricomp.runtime import _commissions

__all__ = [*plant.__all__, *controllers.__all__, *runtime.__all__, "CoreError", *codes.__all__]
_private = (_c_fields, _commissions)  # re-exported for older imports (tests/test_commission.py, protocol)
