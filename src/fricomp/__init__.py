"""fricomp: friction compensation for motor drives.

A C99 core (plant with friction models, sensor, PI, the neuro-fuzzy controller
with its online identifier, baselines, closed-loop simulation) and, around it,
this Python API, experiments, metrics, plots, TOML configurations and the CLI.
"""

from fricomp import friction, metrics, params, reference
from fricomp._c import CoreError
from fricomp.baselines import CoulombFeedforward, FriedlandPark, LuGreObserver
from fricomp.codes import CommissionReason, Fault, Phase
from fricomp.controllers import (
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
from fricomp.params import ParamsError
from fricomp.plant import Armature, Plant, Sensor
from fricomp.result import Result
from fricomp.runtime import ControllerRuntime, PlantLoop, Simulation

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
__all__ += ["Phase", "CommissionReason"]
__all__ += ["CoulombFeedforward", "FriedlandPark", "LuGreObserver"]
__all__ += ["Commission", "Plausibility"]
__all__ += ["Armature"]
