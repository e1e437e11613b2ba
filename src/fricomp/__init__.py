"""fricomp: friction compensation for motor drives.

A C99 core (plant with friction models, sensor, PI, the neuro-fuzzy controller
with its online identifier, baselines, closed-loop simulation) and, around it,
this Python API, experiments, metrics, plots, TOML configurations and the CLI.
"""

from fricomp import friction, metrics, params, reference
from fricomp._c import CoreError
from fricomp.params import ParamsError
from fricomp.result import Result
from fricomp.system import (
    NFN,
    NNI,
    PI,
    Controller,
    ControllerRuntime,
    Fault,
    NeuroFuzzyController,
    OracleController,
    PIController,
    Plant,
    PlantLoop,
    Sensor,
    Simulation,
)
from fricomp.system import Armature  # noqa: E402 (actuator option of Plant)

from fricomp.baselines import CoulombFeedforward, FriedlandPark, LuGreObserver  # noqa: E402 (baselines)
from fricomp.system import Commission, Plausibility  # noqa: E402 (self-commissioning, fc_commission.h)

__version__ = "0.1.0"

__all__ = [
    "friction",
    "metrics",
    "params",
    "reference",
    "CoreError",
    "ParamsError",
    "Result",
    "NFN",
    "NNI",
    "PI",
    "Controller",
    "ControllerRuntime",
    "NeuroFuzzyController",
    "OracleController",
    "PIController",
    "Plant",
    "Sensor",
    "Simulation",
    "PlantLoop",
    "Fault",
    "__version__",
]
try:
    from fricomp.system import CommissionReason, Phase  # a core with self-commissioning (fc_commission.h)

    __all__ += ["Phase", "CommissionReason"]
except ImportError:  # pragma: no cover
    pass
__all__ += ["CoulombFeedforward", "FriedlandPark", "LuGreObserver"]
__all__ += ["Commission", "Plausibility"]
__all__ += ["Armature"]
