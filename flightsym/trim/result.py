"""The frozen result of a trim: an operating point plus the record of how it was found."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from flightsym._json import finite_or_none
from flightsym.model import FrozenMapping
from flightsym.operating_point import OperatingPoint
from flightsym.trim.diagnostics import Diagnostics
from flightsym.trim.spec import TrimSpec

__all__ = ["TrimResult"]

#: Mapping-valued fields of :class:`TrimResult` (stored as read-only mappings).
_MAPPINGS = ("arguments", "free", "residuals")


@dataclass(frozen=True)
class TrimResult:
    """Outcome of :func:`flightsym.trim.trim`.

    ``simulate(model, result, ...)`` and linearization accept it directly (through :attr:`x` and
    :attr:`operating_point`).  A failed trim (``success`` False) still carries the point where the solver
    stopped -- the nearest least-squares point -- and full :attr:`diagnostics`; never use it as an
    equilibrium without checking ``success``.

    Attributes
    ----------
    model_name, condition : str
    arguments : mapping
        Condition arguments.
    success : bool
    operating_point : OperatingPoint
        Named states, inputs, parameters, outputs and state derivatives at the returned point.
    free : mapping
        ``{name: value}`` of the free variables.
    residuals : mapping
        Residual of every trim equation by name.
    residual : float
        Largest absolute trim-equation residual.
    iterations : int
    wall_time : float
        Seconds spent in :func:`trim` (problem set-up included).
    diagnostics : Diagnostics
    spec : TrimSpec
    message : str
    """

    model_name: str
    condition: str
    arguments: Mapping[str, Any]
    success: bool
    operating_point: OperatingPoint
    free: Mapping[str, float]
    residuals: Mapping[str, float]
    residual: float
    iterations: int
    wall_time: float
    diagnostics: Diagnostics
    spec: TrimSpec = field(repr=False)
    message: str = ""

    def __post_init__(self) -> None:
        for name in _MAPPINGS:
            object.__setattr__(self, name, FrozenMapping(getattr(self, name)))

    @classmethod
    def _trusted(cls, **values: Any) -> TrimResult:
        """Construct from the solver's own values, every field given by name (no defaults).

        For the converged-trim path: read-only mappings (the spec's ``arguments``) are shared; ``free`` and
        ``residuals`` given as dictionaries are fresh ones the result takes over (wrapped, not copied).
        """
        if values.keys() != _FIELD_NAMES:
            raise TypeError(f"TrimResult._trusted needs exactly the fields {sorted(_FIELD_NAMES)}")
        if type(values["arguments"]) is not FrozenMapping:
            values["arguments"] = FrozenMapping(values["arguments"])
        for name in ("free", "residuals"):
            if type(values[name]) is not FrozenMapping:
                values[name] = FrozenMapping._wrap(values[name])
        obj = object.__new__(cls)
        obj.__dict__.update(values)  # a frozen dataclass without slots: what its __init__ stores
        return obj

    # -- the operating point ------------------------------------------------------------------------
    @property
    def x(self) -> np.ndarray:
        """State vector in declared order (what ``simulate`` takes as ``x0``)."""
        return self.operating_point.x

    @property
    def u(self) -> np.ndarray:
        """Input vector in declared order."""
        return self.operating_point.u

    @property
    def p(self) -> np.ndarray:
        """Parameter vector in declared order."""
        return self.operating_point.p

    @property
    def states(self) -> dict[str, float]:
        """Named states."""
        return self.operating_point.states

    @property
    def inputs(self) -> dict[str, float]:
        """Named inputs."""
        return self.operating_point.inputs

    @property
    def parameters(self) -> dict[str, float]:
        """Named parameters."""
        return self.operating_point.parameters

    @property
    def outputs(self) -> dict[str, float]:
        """Named outputs."""
        return self.operating_point.outputs

    @property
    def state_derivatives(self) -> dict[str, float]:
        """Named state derivatives."""
        return self.operating_point.state_derivatives

    @property
    def is_equilibrium(self) -> bool:
        """Converged and at an equilibrium (:attr:`OperatingPoint.is_equilibrium
        <flightsym.operating_point.OperatingPoint.is_equilibrium>`): true for a converged level trim or steady
        turn, false for a failed trim and for a steady climb through air whose density varies with altitude."""
        return bool(self.success) and self.operating_point.is_equilibrium

    # -- displays (formatting in flightsym.display) ---------------------------------------------------
    def to_text(self, *, degrees: bool = False, digits: int = 6) -> str:
        """Outcome, residual and the labelled operating point (units in brackets)."""
        from flightsym.display import trim_display

        return trim_display(self, degrees=degrees, digits=digits).to_text()

    def __str__(self) -> str:
        return self.to_text()

    def _repr_html_(self) -> str:
        from flightsym.display import trim_display

        return trim_display(self).to_html()

    def __bool__(self) -> bool:  # pragma: no cover - explicit is better; documented for completeness
        return bool(self.success)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready representation (the CLI's ``--json`` object minus ``units``)."""

        def clean(d: Mapping[str, float]) -> dict[str, float | None]:
            return {k: finite_or_none(v) for k, v in d.items()}

        return {
            "model": self.model_name,
            "condition": self.condition,
            "arguments": {k: (v if isinstance(v, str) else float(v)) for k, v in self.arguments.items()},
            "success": bool(self.success),
            "is_equilibrium": self.is_equilibrium,
            "states": clean(self.states),
            "inputs": clean(self.inputs),
            "outputs": clean(self.outputs),
            "parameters": clean(self.parameters),
            "state_derivatives": clean(self.state_derivatives),
            "residual": finite_or_none(self.residual),
            "iterations": int(self.iterations),
            "wall_time": float(self.wall_time),
            "message": self.message,
            "diagnostics": self.diagnostics.as_dict(),
        }


_FIELD_NAMES = frozenset(f.name for f in fields(TrimResult))
