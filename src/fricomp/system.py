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

from fricomp._c import CoreError
from fricomp.codes import CommissionReason, Fault, Phase
from fricomp.controllers import (
    LEARNING_LAWS,
    NFN,
    NNI,
    PI,
    Commission,
    Controller,
    NeuroFuzzyController,
    OracleController,
    PIController,
    Plausibility,
)
from fricomp.marshal import c_fields as _c_fields
from fricomp.plant import Armature, Plant, Sensor
from fricomp.runtime import PLANT_SIGNALS, SIGNALS, ControllerRuntime, PlantLoop, Simulation, _commissions

__all__ = [
    "Plant",
    "Armature",
    "Sensor",
    "PI",
    "NNI",
    "NFN",
    "Commission",
    "Plausibility",
    "Controller",
    "PIController",
    "NeuroFuzzyController",
    "OracleController",
    "Simulation",
    "ControllerRuntime",
    "PlantLoop",
    "CoreError",
    "Fault",
    "Phase",
    "CommissionReason",
    "LEARNING_LAWS",
    "SIGNALS",
    "PLANT_SIGNALS",
]
_private = (_c_fields, _commissions)  # re-exported for older imports (tests/test_commission.py, protocol)
