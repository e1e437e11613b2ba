"""fricomp: friction compensation for motor drives.

A C99 core (plant with friction models, sensor, PI, the neuro-fuzzy controller
with its online identifier, baselines, closed-loop simulation) and, around it,
this Python API, experiments, metrics, plots, TOML configurations and the CLI.
"""
from fricomp import friction, metrics, reference
from fricomp._c import CoreError
from fricomp.result import Result
from fricomp.system import (
    NFN, NNI, PI, Controller, ControllerRuntime, NeuroFuzzyController, OracleController,
    PIController, Plant, Sensor, Simulation,
)

from fricomp.baselines import CoulombFeedforward, FriedlandPark, LuGreObserver  # noqa: E402 (baselines)

__version__ = "0.1.0"

__all__ = [
    "friction", "metrics", "reference", "CoreError", "Result", "NFN", "NNI", "PI", "Controller",
    "ControllerRuntime", "NeuroFuzzyController", "OracleController", "PIController", "Plant", "Sensor",
    "Simulation", "__version__",
]
__all__ += ["CoulombFeedforward", "FriedlandPark", "LuGreObserver"]
