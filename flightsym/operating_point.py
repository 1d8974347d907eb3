"""Operating points: a complete, named set of values at which a model is evaluated or linearized.

An :class:`OperatingPoint` holds every state, input, disturbance and parameter of a model by name, the time,
and (computed on creation) the state derivatives and outputs there.  Trim results carry one; linearization
accepts one; ``OperatingPoint.from_model`` builds one by hand from named values.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flightsym.model import Model

__all__ = ["OperatingPoint"]


@dataclass(frozen=True)
class OperatingPoint:
    """Named values of a model at one point (eqs. 2.68-2.69 evaluated there).

    Attributes
    ----------
    model_name : str
    x, u, nu, p : numpy arrays in the model's declared order
    t : float
    xdot, y : numpy arrays, the state derivative and outputs at the point
    """

    model_name: str
    x: np.ndarray
    u: np.ndarray
    nu: np.ndarray
    p: np.ndarray
    t: float
    xdot: np.ndarray
    y: np.ndarray
    names: Mapping[str, tuple[str, ...]] = field(repr=False)
    units: Mapping[str, str] = field(repr=False, default_factory=dict)

    @classmethod
    def from_model(
        cls, model: Model, x: Any, u: Any = None, nu: Any = None, p: Any = None, t: float = 0.0
    ) -> OperatingPoint:
        """Validate named (or ordered) values against ``model`` and evaluate f and h there."""
        xv = model.states.vector(x)
        uv = model.vector("inputs", u, allow_batch=False)
        nuv = model.vector("disturbances", nu, allow_batch=False)
        pv = model.parameter_vector(p)
        if pv.ndim != 1:
            raise ValueError("an operating point takes one parameter set, not a batch")
        xdot = model.state_derivative(xv, uv, nuv, pv, t)
        y = model.output(xv, uv, nuv, None, pv, t) if model.ny else np.zeros(0)
        names = {
            k: model.group(k).names for k in ("states", "inputs", "disturbances", "parameters", "outputs")
        }
        for arr in (xv, uv, nuv, pv, xdot, y):
            arr.setflags(write=False)
        return cls(model.name, xv, uv, nuv, pv, float(t), xdot, y, names, model.units())

    def _named(self, kind: str, values: np.ndarray) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.names[kind], values, strict=True)}

    @property
    def states(self) -> dict[str, float]:
        """Named states."""
        return self._named("states", self.x)

    @property
    def inputs(self) -> dict[str, float]:
        """Named control inputs."""
        return self._named("inputs", self.u)

    @property
    def disturbances(self) -> dict[str, float]:
        """Named disturbance inputs."""
        return self._named("disturbances", self.nu)

    @property
    def parameters(self) -> dict[str, float]:
        """Named parameters."""
        return self._named("parameters", self.p)

    @property
    def outputs(self) -> dict[str, float]:
        """Named outputs."""
        return self._named("outputs", self.y)

    @property
    def state_derivatives(self) -> dict[str, float]:
        """Named state derivatives."""
        return self._named("states", self.xdot)

    def max_abs_derivative(self, exclude: tuple[str, ...] = ()) -> float:
        """Largest ``|dζ/dt|`` over the states not excluded (zero at an equilibrium)."""
        keep = [i for i, n in enumerate(self.names["states"]) if n not in exclude]
        return float(np.max(np.abs(self.xdot[keep]))) if keep else 0.0

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready representation (names -> numbers)."""
        return {
            "model": self.model_name,
            "t": self.t,
            "states": self.states,
            "inputs": self.inputs,
            "disturbances": self.disturbances,
            "parameters": self.parameters,
            "outputs": self.outputs,
            "state_derivatives": self.state_derivatives,
        }
