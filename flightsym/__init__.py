"""flightsym: flight-vehicle equations of motion in CasADi, trimmed and linearized exactly.

The curated public API is re-exported here; building blocks live in their own modules
(:mod:`flightsym.rotations`, :mod:`flightsym.kinematics`, :mod:`flightsym.rigidbody`, ...).
"""

from flightsym import aero, errors, kinematics, propulsion, rigidbody, rotations, tables, windaxes
from flightsym._version import __version__
from flightsym.library import list_models, load_model
from flightsym.model import Model, ModelBuilder
from flightsym.operating_point import OperatingPoint
from flightsym.signals import Signal, SignalGroup
from flightsym.simulate import Trajectory, simulate

__all__ = [
    "__version__",
    "Model",
    "OperatingPoint",
    "aero",
    "errors",
    "kinematics",
    "propulsion",
    "rigidbody",
    "rotations",
    "tables",
    "windaxes",
    "ModelBuilder",
    "Signal",
    "SignalGroup",
    "Trajectory",
    "list_models",
    "load_model",
    "simulate",
]
