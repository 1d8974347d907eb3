"""flightsym: flight-vehicle equations of motion in CasADi, trimmed and linearized exactly.

The curated public API is re-exported here: build or load a :class:`Model`, :func:`trim` it, :func:`linearize`
it at the trim point (or along a :func:`simulate`-d trajectory) and hand the result to the design layer
(:mod:`flightsym.design`) or to python-control.  Building blocks live in their own modules
(:mod:`flightsym.rotations`, :mod:`flightsym.kinematics`, :mod:`flightsym.rigidbody`, :mod:`flightsym.environment`,
:mod:`flightsym.aero`, :mod:`flightsym.orbits`, :mod:`flightsym.sensors`, ...).
"""

from flightsym import (
    aero,
    environment,
    errors,
    kinematics,
    orbits,
    propulsion,
    rigidbody,
    rotations,
    sensors,
    tables,
    windaxes,
)
from flightsym._version import __version__
from flightsym.library import list_models, load_model
from flightsym.linearize import (
    Linearizer,
    LinearModel,
    LinearTrajectory,
    linearize,
    modal_analysis,
    stability_derivatives,
    verify_linearization,
)
from flightsym.model import Model, ModelBuilder
from flightsym.operating_point import OperatingPoint
from flightsym.signals import Signal, SignalGroup
from flightsym.simulate import Trajectory, simulate
from flightsym.trim import TrimResult, TrimSpec, sweep, trim

__all__ = [
    "__version__",
    "LinearModel",
    "LinearTrajectory",
    "Linearizer",
    "Model",
    "ModelBuilder",
    "OperatingPoint",
    "Signal",
    "SignalGroup",
    "Trajectory",
    "TrimResult",
    "TrimSpec",
    "aero",
    "environment",
    "errors",
    "kinematics",
    "linearize",
    "list_models",
    "load_model",
    "modal_analysis",
    "orbits",
    "propulsion",
    "rigidbody",
    "rotations",
    "sensors",
    "simulate",
    "stability_derivatives",
    "sweep",
    "tables",
    "trim",
    "verify_linearization",
    "windaxes",
]
