"""The symbolic model core (reference chapter section 2.5, eqs. 2.60-2.71).

A :class:`Model` is a frozen description of a flight-dynamics plant

* state equation, in implicit form ``F(dζ/dt, ζ, u, ν, p, t) = 0`` (eq. 2.68 generalized so that forces
  depending on state derivatives, such as the aerodynamic-inertia terms of eqs. 2.120-2.121, stay exact);
  explicit models have ``F = dζ/dt - f(ζ, u, ν, p, t)``;
* output equation ``y = h(ζ, u, ν, w, p, t)`` (eq. 2.69), where ``w`` is measurement noise;
* auxiliary signals: named intermediate expressions (forces, moments, coefficients) that analyses such as
  stability-derivative extraction differentiate.

with named, unit-annotated states ``ζ``, control inputs ``u``, disturbance inputs ``ν`` (process noise,
eq. 2.66), measurement-noise inputs ``w``, parameters ``p`` and outputs ``y``.  The equations are CasADi
expressions compiled once into CasADi Functions with named inputs and outputs.  Parameters are overridable
per call without a rebuild.

Models are made with a :class:`ModelBuilder`: declare signals (each declaration returns its CasADi symbol),
write the equations with building-block functions, then :meth:`ModelBuilder.build`.

Implicit models must be affine in ``dζ/dt`` (every case in the reference chapter is); the explicit form
``dζ/dt = -E⁻¹ F(0, ζ, ...)`` with ``E = ∂F/∂(dζ/dt)`` is then formed symbolically, and ``E`` is available for
descriptor-form linearization.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from flightsym import _validate as chk
from flightsym.errors import (
    MissingSignalError,
    ModelDefinitionError,
    ShapeError,
    UnitSystemError,
    UnknownSignalError,
)
from flightsym.signals import GROUP_KINDS, Signal, SignalGroup
from flightsym.typing import ArrayLike, Expr, Values
from flightsym.units import get_unit_system

__all__ = [
    "Model",
    "ModelBuilder",
    "ModelSymbols",
    "ModelFunctions",
    "VehicleInfo",
    "VEHICLE_ROLES",
    "ARGUMENT_GROUPS",
]

#: Which signal groups each compiled function takes, in call order (plus time ``t`` last).
ARGUMENT_GROUPS = {
    "F": ("xdot", "x", "u", "nu", "p", "t"),
    "f": ("x", "u", "nu", "p", "t"),
    "h": ("x", "u", "nu", "w", "p", "t"),
    "aux": ("x", "u", "nu", "p", "t"),
    "E": ("x", "u", "nu", "p", "t"),
}

_GROUP_OF_ARG = {"x": "states", "u": "inputs", "nu": "disturbances", "w": "noise", "p": "parameters"}


@dataclass(frozen=True)
class ModelSymbols:
    """The CasADi symbols and expressions a model was built from (for analyses that differentiate).

    ``F`` is the implicit residual in terms of ``xdot``; ``f``, ``h`` and ``aux`` are explicit (any
    dependence on ``xdot`` has been eliminated).  ``E = ∂F/∂xdot``.  ``aux_implicit`` holds the
    auxiliary signals *before* elimination, so that partial derivatives with respect to state derivatives
    (the aerodynamic-inertia derivatives Z_α̇, M_α̇ of eqs. 2.120-2.121) can be taken.
    """

    xdot: ca.SX
    x: ca.SX
    u: ca.SX
    nu: ca.SX
    w: ca.SX
    p: ca.SX
    t: ca.SX
    F: ca.SX
    f: ca.SX
    h: ca.SX
    aux: ca.SX
    E: ca.SX
    aux_implicit: ca.SX

    def __reduce__(self) -> tuple[Callable[[str], ModelSymbols], tuple[str]]:
        # SX graphs pickle only as a whole (shared symbols must stay shared), so serialize all fields at once.
        ser = ca.StringSerializer()
        ser.pack([getattr(self, f) for f in _SYMBOL_FIELDS])
        return (_unpack_symbols, (ser.encode(),))

    def args(self, which: str) -> list[ca.SX]:
        """Symbols in the argument order of compiled function ``which`` (see ``ARGUMENT_GROUPS``)."""
        return [getattr(self, a) for a in ARGUMENT_GROUPS[which]]


class FrozenMapping(Mapping):
    """A read-only, picklable mapping (documentation metadata of a model)."""

    def __init__(self, data: Mapping[str, Any] | None = None):
        self._data = dict(data or {})

    @classmethod
    def _wrap(cls, data: dict[str, Any]) -> FrozenMapping:
        """A read-only view that takes over the caller's fresh ``data`` (no copy: the caller must not keep
        a reference it modifies)."""
        new = object.__new__(cls)
        new._data = data
        return new

    def __getitem__(self, key: str) -> Any:
        return self._data[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        return f"FrozenMapping({self._data!r})"


def _deprecated_count(old: str, new: str) -> None:
    warnings.warn(
        f"Model.{old} is deprecated, use Model.{new} (counts are n_*; nu names the disturbance vector ν)",
        DeprecationWarning,
        stacklevel=3,
    )


_SYMBOL_FIELDS = ("xdot", "x", "u", "nu", "w", "p", "t", "F", "f", "h", "aux", "E", "aux_implicit")


def _unpack_symbols(data: str) -> ModelSymbols:
    return ModelSymbols(*ca.StringDeserializer(data).unpack())


#: Role names a vehicle may declare in :attr:`VehicleInfo.roles` (role -> signal name), grouped by the
#: analysis that looks signals up by them.  Anything else is a :class:`~flightsym.errors.ModelDefinitionError`
#: at build time, so a misspelt role cannot be silently ignored.
VEHICLE_ROLES: Mapping[str, tuple[str, ...]] = {
    # trim conditions (flightsym.trim.conditions) and modal grouping (flightsym.linearize.modes)
    "motion": ("speed", "altitude", "height", "alpha", "beta", "gamma", "phi", "theta", "psi", "heading"),
    "rates": ("p", "q", "r"),
    "position": ("north", "east", "latitude", "longitude"),
    "outputs": ("load_factor", "lateral_acceleration"),
    "controls": (
        "throttle", "elevator", "aileron", "rudder", "aileron_command", "pitch_gimbal", "yaw_gimbal",
    ),
    "engine": ("power", "engine", "thrust"),
    # stability derivatives (flightsym.linearize.derivatives) and design helpers
    "forces": ("X", "Y", "Z", "L", "M", "N", "lift", "drag", "CL", "CD", "qbar"),
    "geometry": ("S", "cbar", "b", "mass", "Jxx"),
}  # fmt: skip

_KNOWN_ROLES = frozenset(r for group in VEHICLE_ROLES.values() for r in group)
_ROLE_KINDS = ("states", "inputs", "outputs", "parameters", "auxiliaries")


#: Values of :attr:`VehicleInfo.position_frame`.
POSITION_FRAMES = (None, "ECEF", "ECI")


@dataclass(frozen=True)
class VehicleInfo:
    """What analyses read about a vehicle: typed, frozen and checked against the model when it is built.

    Set it with :meth:`ModelBuilder.set_vehicle`; read it as ``model.vehicle``.  Free-form prose (sources,
    choices, notes) belongs in ``model.metadata``, which no analysis reads.

    Attributes
    ----------
    roles : mapping of str to str
        ``{role: signal name}``: which state, input, output, parameter or auxiliary signal plays which part
        for trim conditions, stability derivatives and modal analysis (role names: :data:`VEHICLE_ROLES`).
    trim_guess : mapping of str to float
        Initial values [model units] of trim's free variables (states, inputs or parameters) by name.
    secondary_inputs : tuple of str
        Inputs the aircraft trim conditions hold fixed: flaps, speed brakes, spoilers, gear, mixture levers;
        each at its declared default, or at zero clipped into its bounds when it has none.
    atmosphere : object or None
        The atmosphere model the equations were built with (its ``density(h)`` bounds the altitude accepted
        by air-data helpers), or None.
    position_frame : {"ECEF", "ECI"} or None
        The frame the position and velocity states of a six-degree-of-freedom model over the rotating
        ellipsoid are resolved in (eqs. 2.60-2.63; :func:`flightsym.assemble.six_dof.six_dof_model`), or
        None for every other model.
    """

    roles: Mapping[str, str] = field(default_factory=dict)
    trim_guess: Mapping[str, float] = field(default_factory=dict)
    secondary_inputs: tuple[str, ...] = ()
    atmosphere: Any = field(default=None, compare=False)
    position_frame: str | None = None

    def __post_init__(self) -> None:
        roles = dict(self.roles or {})
        for role, name in roles.items():
            if not isinstance(role, str) or not isinstance(name, str):
                raise ModelDefinitionError(f"vehicle role {role!r} must map to one signal name, got {name!r}")
        guess = {
            str(name): chk.finite_float(f"trim_guess[{name!r}]", value, error=ModelDefinitionError)
            for name, value in dict(self.trim_guess or {}).items()
        }
        secondary = self.secondary_inputs
        if isinstance(secondary, str) or not all(isinstance(n, str) for n in secondary):
            raise ModelDefinitionError(
                f"secondary_inputs must be a sequence of input names, got {secondary!r}"
            )
        if self.position_frame not in POSITION_FRAMES:
            raise ModelDefinitionError(
                f"position_frame must be one of {POSITION_FRAMES}, got {self.position_frame!r}"
            )
        object.__setattr__(self, "roles", FrozenMapping(roles))
        object.__setattr__(self, "trim_guess", FrozenMapping(guess))
        object.__setattr__(self, "secondary_inputs", tuple(secondary))

    def replace(self, **changes: Any) -> VehicleInfo:
        """A copy with some fields replaced (``roles=``, ``trim_guess=``, ...)."""
        return replace(self, **changes)

    def check(self, model_name: str, groups: Mapping[str, SignalGroup]) -> None:
        """Every role known and every named signal declared in ``groups``; else ModelDefinitionError."""
        unknown = sorted(set(self.roles) - _KNOWN_ROLES)
        if unknown:
            raise ModelDefinitionError(
                f"{model_name}: unknown vehicle role(s) {unknown}; known roles: {sorted(_KNOWN_ROLES)}"
            )
        for role, name in self.roles.items():
            if not any(name in groups[k] for k in _ROLE_KINDS):
                raise ModelDefinitionError(
                    f"{model_name}: role {role!r} names {name!r}, which is not a state, input, output, "
                    "parameter or auxiliary signal of the model"
                )
        for name in self.trim_guess:
            if not any(name in groups[k] for k in ("states", "inputs", "parameters")):
                raise ModelDefinitionError(
                    f"{model_name}: trim_guess names {name!r}, which is not a state, input or parameter"
                )
        for name in self.secondary_inputs:
            if name not in groups["inputs"]:
                raise ModelDefinitionError(
                    f"{model_name}: secondary input {name!r} is not an input (inputs: {groups['inputs'].names})"
                )


#: Metadata keys that used to carry behaviour; they now live in :class:`VehicleInfo`.
_VEHICLE_KEYS = ("roles", "trim_guess", "secondary_inputs", "position_frame")
_PLAIN = (str, int, float, bool, type(None))


def _split_metadata(
    owner: str, metadata: Mapping[str, Any], vehicle: VehicleInfo
) -> tuple[dict, VehicleInfo]:
    """Documentation metadata without the behaviour keys (moved into ``vehicle`` with a DeprecationWarning),
    each value checked to be plain data (text, numbers, and lists/tuples/dicts of them)."""
    meta = dict(metadata)
    moved = {k: meta.pop(k) for k in _VEHICLE_KEYS if k in meta}
    if moved:
        warnings.warn(
            f"{owner}: metadata {sorted(moved)} carry behaviour and are deprecated there; use "
            "ModelBuilder.set_vehicle(...) / Model.with_vehicle(...) (model.vehicle)",
            DeprecationWarning,
            stacklevel=3,
        )
        if "secondary_inputs" in moved:
            moved["secondary_inputs"] = tuple(moved["secondary_inputs"] or ())
        vehicle = vehicle.replace(
            **{k: v if k in ("secondary_inputs", "position_frame") else (v or {}) for k, v in moved.items()}
        )
    for key, value in meta.items():
        if not _is_plain(value):
            raise ModelDefinitionError(
                f"{owner}: metadata[{key!r}] holds a {type(value).__name__}; metadata is documentation "
                "(text, numbers, lists and dicts of them): describe the object in words instead"
            )
    return meta, vehicle


def _is_plain(value: Any) -> bool:
    if isinstance(value, _PLAIN):
        return True
    if isinstance(value, (list, tuple)):
        return all(_is_plain(v) for v in value)
    if isinstance(value, Mapping):
        return all(isinstance(k, str) and _is_plain(v) for k, v in value.items())
    return False


@dataclass(frozen=True)
class ModelFunctions:
    """Compiled CasADi Functions of a model, with named inputs and outputs."""

    F: ca.Function
    f: ca.Function
    h: ca.Function
    aux: ca.Function
    E: ca.Function


@dataclass(frozen=True)
class Model:
    """A frozen, named, unit-annotated flight-dynamics model (eqs. 2.68-2.69).

    Do not construct directly; use :class:`ModelBuilder`.  Numeric evaluation accepts each signal group
    as a ``{name: value}`` mapping or as an array in declared order, with an optional leading batch axis;
    batches are evaluated through CasADi ``map`` (threads), not Python loops.

    Attributes
    ----------
    name, description : str
    states, inputs, disturbances, noise, parameters, outputs, auxiliaries : SignalGroup
    implicit : bool
        Whether the state equation is given implicitly (``E`` is not the identity).
    unit_system : str or None
        ``"SI"``, ``"US"`` or ``None`` for unit-agnostic models.
    quaternions : tuple of 4-tuples of state names
        Quaternion attitude states (vector part first, scalar last), so that linearization can reduce them
        to a minimal three-parameter attitude error.
    vehicle : VehicleInfo
        What analyses read: roles, trim guesses, secondary inputs, the atmosphere model (typed, validated at
        build).
    metadata : mapping
        Free-form documentation: sources, choices, notes (plain data; nothing reads it).
    """

    name: str
    description: str
    states: SignalGroup
    inputs: SignalGroup
    disturbances: SignalGroup
    noise: SignalGroup
    parameters: SignalGroup
    outputs: SignalGroup
    auxiliaries: SignalGroup
    implicit: bool
    symbols: ModelSymbols = field(repr=False, compare=False)
    functions: ModelFunctions = field(repr=False, compare=False)
    unit_system: str | None = None
    quaternions: tuple[tuple[str, str, str, str], ...] = ()
    parameter_checks: tuple[Callable[[Mapping[str, float]], None], ...] = field(default=(), compare=False)
    equation_names: tuple[str, ...] = ()
    metadata: Mapping[str, Any] = field(default_factory=dict, compare=False)
    vehicle: VehicleInfo = field(default_factory=VehicleInfo, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "metadata", FrozenMapping(self.metadata))

    # -- introspection ------------------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        """Number of states ζ."""
        return len(self.states)

    @property
    def n_inputs(self) -> int:
        """Number of control inputs u (``nu`` is the disturbance vector ν, never this count)."""
        return len(self.inputs)

    @property
    def n_outputs(self) -> int:
        """Number of outputs y."""
        return len(self.outputs)

    @property
    def nx(self) -> int:
        """Deprecated alias of :attr:`n_states`."""
        _deprecated_count("nx", "n_states")
        return self.n_states

    @property
    def nu(self) -> int:
        """Deprecated alias of :attr:`n_inputs` (``nu`` names the disturbance vector everywhere else)."""
        _deprecated_count("nu", "n_inputs")
        return self.n_inputs

    @property
    def ny(self) -> int:
        """Deprecated alias of :attr:`n_outputs`."""
        _deprecated_count("ny", "n_outputs")
        return self.n_outputs

    def group(self, kind: str) -> SignalGroup:
        """The signal group called ``kind`` (``"states"``, ``"inputs"``, ...)."""
        if kind not in GROUP_KINDS:
            raise UnknownSignalError(kind, "signal group", tuple(GROUP_KINDS))
        return getattr(self, kind)

    def units(self) -> dict[str, str]:
        """Unit of every named signal (states, inputs, disturbances, noise, parameters, outputs)."""
        out: dict[str, str] = {}
        for kind in ("outputs", "auxiliaries", "parameters", "noise", "disturbances", "inputs", "states"):
            out.update(self.group(kind).units)
        return out

    def with_parameters(self, *, sources: Mapping[str, str] | None = None, **defaults: float) -> Model:
        """A copy whose parameter defaults (and optionally their documented sources) are changed.

        No symbolic rebuild happens: parameters are inputs of the compiled functions.  ``sources`` maps
        parameter names to the new ``source`` text of each.
        """
        sigs = list(self.parameters.signals)
        for name, value in defaults.items():
            i = self.parameters.index(name)
            v = float(value)
            if not math.isfinite(v):
                raise ModelDefinitionError(f"parameter {name!r}: value {value} is not finite")
            sigs[i] = replace(sigs[i], default=v)
        for name, text in (sources or {}).items():
            i = self.parameters.index(name)
            sigs[i] = replace(sigs[i], source=str(text))
        new = replace(self, parameters=SignalGroup("parameters", tuple(sigs)))
        new.check_parameters(new.parameters.defaults)
        return new

    def with_metadata(self, *, description: str | None = None, **metadata: Any) -> Model:
        """A copy with an updated description and extra (or replaced) documentation metadata entries."""
        meta, vehicle = _split_metadata(self.name, {**dict(self.metadata), **metadata}, self.vehicle)
        if vehicle is not self.vehicle:
            vehicle.check(self.name, {k: self.group(k) for k in _ROLE_KINDS})
        return replace(
            self,
            description=self.description if description is None else description,
            metadata=meta,
            vehicle=vehicle,
        )

    def with_vehicle(
        self,
        *,
        roles: Mapping[str, str] | None = None,
        trim_guess: Mapping[str, float] | None = None,
        secondary_inputs: Sequence[str] | None = None,
        atmosphere: Any = None,
        position_frame: str | None = None,
    ) -> Model:
        """A copy whose :class:`VehicleInfo` fields given here are replaced (validated like at build)."""
        vehicle = _vehicle_with(self.vehicle, roles, trim_guess, secondary_inputs, atmosphere, position_frame)
        vehicle.check(self.name, {k: self.group(k) for k in _ROLE_KINDS})
        return replace(self, vehicle=vehicle)

    def check_parameters(self, values: np.ndarray) -> None:
        """Run the model's physical-validity checks (e.g. inertia) on parameter values in declared order."""
        if not self.parameter_checks:
            return
        arr = np.atleast_2d(values)
        for row in arr:
            named = dict(zip(self.parameters.names, row.tolist(), strict=True))
            for check in self.parameter_checks:
                check(named)

    # -- value conversion ---------------------------------------------------------------------------
    def parameter_vector(self, p: Values | None = None) -> np.ndarray:
        """Parameter values in declared order: defaults overridden by ``p`` (a partial mapping or a full array)."""
        pv = self.parameters.vector(p, base=self.parameters.defaults, partial=True, allow_batch=True)
        if p is not None:
            self.check_parameters(pv)
        return pv

    def vector(self, kind: str, values: Values | None, *, allow_batch: bool = True) -> np.ndarray:
        """Validated values of signal group ``kind`` in declared order.

        ``None`` means zeros for inputs, disturbances and noise (the unforced, undisturbed case of eq. 2.70)
        and the defaults for parameters; states must always be given.
        """
        group = self.group(kind)
        if kind == "parameters":
            return self.parameter_vector(values)
        if values is None and kind in ("inputs", "disturbances", "noise"):
            return np.zeros(len(group))
        return group.vector(values, allow_batch=allow_batch)

    def named(self, kind: str, values: ArrayLike) -> dict[str, Any]:
        """``{name: value}`` of an array of group ``kind`` in declared order."""
        return self.group(kind).as_dict(values)

    # -- numeric evaluation -------------------------------------------------------------------------
    def _call(self, which: str, values: dict[str, Any]) -> np.ndarray:
        fun: ca.Function = getattr(self.functions, which)
        args = []
        batch = None
        for a in ARGUMENT_GROUPS[which]:
            if a == "t":
                v = np.asarray(values.get("t", 0.0), dtype=float)
                if v.ndim > 1:
                    raise ShapeError(f"time t: expected a scalar or a 1-D batch, got shape {v.shape}")
                if not np.all(np.isfinite(v)):
                    raise ShapeError("time t must be finite")
                v = v.reshape(-1, 1) if v.ndim == 1 else v.reshape(1)
            elif a == "xdot":
                v = self.states.vector(values["xdot"], allow_batch=True)
            else:
                v = self.vector(_GROUP_OF_ARG[a], values.get(a), allow_batch=True)
            if v.ndim == 2:
                if batch is not None and v.shape[0] != batch:
                    raise ShapeError(f"argument {a!r}: batch length {v.shape[0]} differs from {batch}")
                batch = v.shape[0]
            args.append(v)
        if batch is None:
            out = fun.call([ca.DM(v) for v in args])[0]
            return np.asarray(out, dtype=float).reshape(-1)
        cols = [np.broadcast_to(v.reshape(1, -1) if v.ndim == 1 else v, (batch, v.shape[-1])).T for v in args]
        mapped = fun.map(batch, "thread", 2)
        out = mapped.call([ca.DM(np.ascontiguousarray(c)) for c in cols])[0]
        return np.asarray(out, dtype=float).T

    def state_derivative(
        self,
        x: Values,
        u: Values | None = None,
        nu: Values | None = None,
        p: Values | None = None,
        t: ArrayLike = 0.0,
    ) -> np.ndarray:
        """dζ/dt = f(ζ, u, ν, p, t) (eq. 2.68), shape ``(nx,)`` or ``(N, nx)`` for a batch."""
        return self._call("f", {"x": x, "u": u, "nu": nu, "p": p, "t": t})

    def residual(
        self,
        xdot: Values,
        x: Values,
        u: Values | None = None,
        nu: Values | None = None,
        p: Values | None = None,
        t: ArrayLike = 0.0,
    ) -> np.ndarray:
        """Implicit residual F(dζ/dt, ζ, u, ν, p, t), zero on solutions."""
        return self._call("F", {"xdot": xdot, "x": x, "u": u, "nu": nu, "p": p, "t": t})

    def output(
        self,
        x: Values,
        u: Values | None = None,
        nu: Values | None = None,
        w: Values | None = None,
        p: Values | None = None,
        t: ArrayLike = 0.0,
    ) -> np.ndarray:
        """y = h(ζ, u, ν, w, p, t) (eq. 2.69), shape ``(ny,)`` or ``(N, ny)``."""
        return self._call("h", {"x": x, "u": u, "nu": nu, "w": w, "p": p, "t": t})

    def auxiliary(
        self,
        x: Values,
        u: Values | None = None,
        nu: Values | None = None,
        p: Values | None = None,
        t: ArrayLike = 0.0,
    ) -> np.ndarray:
        """Auxiliary signals (forces, moments, coefficients...) in declared order."""
        return self._call("aux", {"x": x, "u": u, "nu": nu, "p": p, "t": t})

    def mass_matrix(
        self,
        x: Values,
        u: Values | None = None,
        nu: Values | None = None,
        p: Values | None = None,
        t: float = 0.0,
    ) -> np.ndarray:
        """E = ∂F/∂(dζ/dt) at a point (the identity for explicit models), shape ``(nx, nx)``."""
        vals = {"x": x, "u": u, "nu": nu, "p": p, "t": t}
        out = self.functions.E.call(
            [
                ca.DM(self.vector(_GROUP_OF_ARG[a], vals[a], allow_batch=False)) if a != "t" else ca.DM(t)
                for a in ARGUMENT_GROUPS["E"]
            ]
        )[0]
        return np.asarray(ca.densify(out), dtype=float)

    def evaluate(
        self,
        x: Values,
        u: Values | None = None,
        nu: Values | None = None,
        w: Values | None = None,
        p: Values | None = None,
        t: ArrayLike = 0.0,
    ) -> dict[str, dict[str, Any]]:
        """Named state derivatives, outputs and auxiliary signals at one point or a batch."""
        xdot = self.state_derivative(x, u, nu, p, t)
        return {
            "xdot": self.named("states", xdot),
            "outputs": self.named("outputs", self.output(x, u, nu, w, p, t)) if self.n_outputs else {},
            "auxiliaries": self.named("auxiliaries", self.auxiliary(x, u, nu, p, t))
            if len(self.auxiliaries)
            else {},
        }

    def describe(self) -> str:
        """A readable listing of the model's signals, units and parameter values."""
        lines = [f"model {self.name}: {self.description}".rstrip(": ")]
        if self.unit_system:
            lines.append(f"unit system: {self.unit_system}")
        lines.append(f"state equation: {'implicit (E not identity)' if self.implicit else 'explicit'}")
        for kind in ("states", "inputs", "disturbances", "noise", "parameters", "outputs"):
            group = self.group(kind)
            if not len(group):
                continue
            lines.append(f"{kind}:")
            for s in group:
                extra = []
                if s.default is not None:
                    extra.append(f"= {s.default:g}")
                if s.bounded:
                    extra.append(f"in [{s.lower:g}, {s.upper:g}]")
                if s.source:
                    extra.append(f"source: {s.source}")
                lines.append(f"  {s.name:<14} [{s.unit}] {s.description} {' '.join(extra)}".rstrip())
        return "\n".join(lines)


class ModelBuilder:
    """Mutable workspace that assembles a :class:`Model` from building-block expressions.

    Every ``state``/``input``/``disturbance``/``noise``/``parameter`` declaration returns the CasADi ``SX``
    symbol of that signal; the plural forms return a column vector.  Equations are given per state, either
    explicitly (:meth:`set_derivative`) or as implicit residual rows (:meth:`set_residual`, using
    :meth:`derivative` for the symbols of state derivatives).

    Examples
    --------
    >>> b = ModelBuilder("spring")
    >>> x = b.state("x", "m"); v = b.state("v", "m/s")
    >>> k = b.parameter("k", 4.0, "N/m"); F = b.input("F", "N")
    >>> b.set_derivative("x", v); b.set_derivative("v", F - k * x)
    >>> model = b.build()
    """

    def __init__(self, name: str, description: str = "", *, unit_system: str | None = None):
        if not isinstance(name, str) or not name:
            raise ModelDefinitionError("a model needs a non-empty name")
        if unit_system not in (None, "SI", "US"):
            raise ModelDefinitionError(f"unit_system must be 'SI', 'US' or None, got {unit_system!r}")
        self.name = name
        self.description = description
        self.unit_system = unit_system
        self._signals: dict[str, list[Signal]] = {k: [] for k in GROUP_KINDS}
        self._symbols: dict[str, dict[str, ca.SX]] = {k: {} for k in GROUP_KINDS}
        self._xdot: dict[str, ca.SX] = {}
        self._equations: dict[str, tuple[str, ca.SX]] = {}  # state name -> ("explicit"|"implicit", expr)
        self._exprs: dict[str, dict[str, ca.SX]] = {"outputs": {}, "auxiliaries": {}}
        self._quaternions: list[tuple[str, str, str, str]] = []
        self._parameter_checks: list[Callable[[Mapping[str, float]], None]] = []
        self.metadata: dict[str, Any] = {}
        self._vehicle = VehicleInfo()
        self.t = ca.SX.sym("t")

    @classmethod
    def extend(cls, model: Model, name: str | None = None, description: str | None = None) -> ModelBuilder:
        """A builder holding ``model``'s signals and equations, to add outputs, noise inputs or equations.

        Sensors attach this way: ``b = ModelBuilder.extend(model); w = b.noise(...); b.output(...)``.
        The original model is unchanged (models are frozen).
        """
        b = cls(
            name or model.name,
            model.description if description is None else description,
            unit_system=model.unit_system,
        )
        S = model.symbols
        b.t = S.t
        pairs = {"states": S.x, "inputs": S.u, "disturbances": S.nu, "noise": S.w, "parameters": S.p}
        for kind, vec in pairs.items():
            group = model.group(kind)
            b._signals[kind] = list(group.signals)
            b._symbols[kind] = {s.name: vec[i] for i, s in enumerate(group.signals)}
        b._xdot = {s.name: S.xdot[i] for i, s in enumerate(model.states.signals)}
        for i, s in enumerate(model.states.signals):
            b._equations[s.name] = ("implicit", S.F[i]) if model.implicit else ("explicit", S.f[i])
        for kind, expr in (("outputs", S.h), ("auxiliaries", S.aux_implicit)):
            group = model.group(kind)
            b._signals[kind] = list(group.signals)
            b._exprs[kind] = {s.name: expr[i] for i, s in enumerate(group.signals)}
        b._quaternions = list(model.quaternions)
        b._parameter_checks = list(model.parameter_checks)
        b.metadata = dict(model.metadata)
        b._vehicle = model.vehicle
        return b

    # -- declarations -------------------------------------------------------------------------------
    def _declare(self, kind: str, name: str, unit: str, **kw: Any) -> ca.SX:
        if name in self._symbols[kind]:
            raise ModelDefinitionError(f"{self.name}: duplicate {GROUP_KINDS[kind]} {name!r}")
        for other in ("states", "inputs", "disturbances", "noise", "parameters"):
            if other != kind and name in self._symbols[other]:
                raise ModelDefinitionError(
                    f"{self.name}: {name!r} is already declared as a {GROUP_KINDS[other]}"
                )
        sig = Signal(name, unit, **kw)
        sym = ca.SX.sym(name)
        self._signals[kind].append(sig)
        self._symbols[kind][name] = sym
        if kind == "states":
            self._xdot[name] = ca.SX.sym(f"d{name}_dt")
        return sym

    def state(
        self,
        name: str,
        unit: str = "1",
        description: str = "",
        *,
        lower: float = -math.inf,
        upper: float = math.inf,
    ) -> ca.SX:
        """Declare a state ζ_i."""
        return self._declare("states", name, unit, description=description, lower=lower, upper=upper)

    def input(
        self,
        name: str,
        unit: str = "1",
        description: str = "",
        *,
        lower: float = -math.inf,
        upper: float = math.inf,
        default: float | None = None,
    ) -> ca.SX:
        """Declare a control input u_i (eq. 2.67).

        ``default`` [unit] is the value the aircraft trim conditions hold a secondary input at (a mixture
        lever at full rich, say); without it they hold it at zero clipped into ``[lower, upper]``.
        """
        return self._declare(
            "inputs", name, unit, description=description, lower=lower, upper=upper, default=default
        )

    def disturbance(self, name: str, unit: str = "1", description: str = "") -> ca.SX:
        """Declare a disturbance (process-noise) input ν_i (eq. 2.66)."""
        return self._declare("disturbances", name, unit, description=description)

    def noise(self, name: str, unit: str = "1", description: str = "") -> ca.SX:
        """Declare a measurement-noise input w_i of the output equation (eq. 2.69)."""
        return self._declare("noise", name, unit, description=description)

    def parameter(
        self,
        name: str,
        default: float,
        unit: str = "1",
        description: str = "",
        *,
        source: str = "",
        lower: float = -math.inf,
        upper: float = math.inf,
    ) -> ca.SX:
        """Declare a parameter with its default value (overridable per call)."""
        if default is None:
            raise ModelDefinitionError(f"{self.name}: parameter {name!r} needs a default value")
        d = float(default)
        if not (lower <= d <= upper):
            raise ModelDefinitionError(
                f"{self.name}: parameter {name!r} default {d} lies outside [{lower}, {upper}]"
            )
        return self._declare(
            "parameters",
            name,
            unit,
            description=description,
            default=d,
            source=source,
            lower=lower,
            upper=upper,
        )

    def _many(self, fn: Callable[..., ca.SX], names: Iterable[str], *args: Any, **kw: Any) -> ca.SX:
        return ca.vertcat(*[fn(n, *args, **kw) for n in names])

    def states(self, names: Iterable[str], unit: str = "1", description: str = "", **kw: Any) -> ca.SX:
        """Declare several states with one unit; returns their column vector."""
        return self._many(self.state, names, unit, description, **kw)

    def inputs(self, names: Iterable[str], unit: str = "1", description: str = "", **kw: Any) -> ca.SX:
        """Declare several control inputs; returns their column vector."""
        return self._many(self.input, names, unit, description, **kw)

    def disturbances(self, names: Iterable[str], unit: str = "1", description: str = "") -> ca.SX:
        """Declare several disturbance inputs; returns their column vector."""
        return self._many(self.disturbance, names, unit, description)

    def noises(self, names: Iterable[str], unit: str = "1", description: str = "") -> ca.SX:
        """Declare several measurement-noise inputs; returns their column vector."""
        return self._many(self.noise, names, unit, description)

    def quaternion_states(self, names: Sequence[str], description: str = "attitude quaternion") -> ca.SX:
        """Declare four states forming a quaternion (vector part first, scalar last; eq. 2.34)."""
        if len(names) != 4:
            raise ModelDefinitionError(f"{self.name}: a quaternion needs 4 state names, got {list(names)}")
        q = self.states(names, "1", description, lower=-1.0, upper=1.0)
        self._quaternions.append(tuple(names))  # type: ignore[arg-type]
        return q

    def add_parameter_check(self, check: Callable[[Mapping[str, float]], None]) -> None:
        """Register a validity check run on every parameter set the model is evaluated with.

        ``check`` receives ``{name: value}`` of all parameters and raises a flightsym error naming what is
        non-physical.  It runs when parameters are overridden (per call or by ``with_parameters``) and on
        the defaults at build time.  Use a module-level function so that models stay picklable.
        """
        if not callable(check):
            raise ModelDefinitionError(f"{self.name}: a parameter check must be callable, got {check!r}")
        self._parameter_checks.append(check)

    def require_units(self, *components: Any) -> None:
        """Check that constant-carrying components (planet, atmosphere...) use this model's unit system.

        Each component must have a ``units`` attribute (a :class:`~flightsym.units.UnitSystem` or its
        name); a mismatch raises :class:`~flightsym.errors.UnitSystemError` naming the component.
        """
        if self.unit_system is None:
            raise UnitSystemError(f"{self.name}: declare the model's unit_system before adding {components}")
        for comp in components:
            units = getattr(comp, "units", None)
            if units is None:
                raise UnitSystemError(f"{self.name}: component {comp!r} does not state its unit system")
            name = get_unit_system(units).name
            if name != self.unit_system:
                label = getattr(comp, "name", type(comp).__name__)
                raise UnitSystemError(
                    f"{self.name}: component {label!r} is in {name} units but the model is in {self.unit_system}"
                )

    def set_vehicle(
        self,
        *,
        roles: Mapping[str, str] | None = None,
        trim_guess: Mapping[str, float] | None = None,
        secondary_inputs: Sequence[str] | None = None,
        atmosphere: Any = None,
        position_frame: str | None = None,
    ) -> None:
        """Declare what analyses read about the vehicle (:class:`VehicleInfo`); fields not given are kept.

        Checked by :meth:`build`: an unknown role name, or a role, guess or secondary input naming a signal
        the model does not declare, is a :class:`~flightsym.errors.ModelDefinitionError`.
        """
        self._vehicle = _vehicle_with(
            self._vehicle, roles, trim_guess, secondary_inputs, atmosphere, position_frame
        )

    @property
    def vehicle(self) -> VehicleInfo:
        """The vehicle information declared so far."""
        return self._vehicle

    def symbol(self, name: str) -> ca.SX:
        """The symbol of an already declared state, input, disturbance, noise input or parameter."""
        for kind in ("states", "inputs", "disturbances", "noise", "parameters"):
            if name in self._symbols[kind]:
                return self._symbols[kind][name]
        raise UnknownSignalError(name, "signal", [n for d in self._symbols.values() for n in d])

    def derivative(self, name: str) -> ca.SX:
        """The symbol of dζ_name/dt, for implicit equations and for outputs that use accelerations."""
        if name not in self._xdot:
            raise UnknownSignalError(name, "state", tuple(self._xdot))
        return self._xdot[name]

    # -- equations ----------------------------------------------------------------------------------
    def _set(self, names: str | Sequence[str], expr: Any, how: str) -> None:
        names_list = [names] if isinstance(names, str) else list(names)
        e = ca.SX(expr) if not isinstance(expr, ca.SX) else expr
        e = ca.vec(e)
        if e.shape[0] != len(names_list):
            raise ShapeError(
                f"{self.name}: {len(names_list)} state name(s) {names_list} but an expression of size {e.shape[0]}"
            )
        for i, n in enumerate(names_list):
            if n not in self._xdot:
                raise UnknownSignalError(n, "state", tuple(self._xdot))
            if n in self._equations:
                raise ModelDefinitionError(f"{self.name}: state {n!r} already has an equation")
            self._equations[n] = (how, e[i])

    def set_derivative(self, names: str | Sequence[str], expr: Expr) -> None:
        """Explicit equation(s) dζ/dt = expr for the named state(s)."""
        self._set(names, expr, "explicit")

    def set_residual(self, names: str | Sequence[str], expr: Expr) -> None:
        """Implicit equation(s) 0 = expr, one row per named state (the row is named after the state).

        The expression may involve :meth:`derivative` symbols; it must be affine in them.
        """
        self._set(names, expr, "implicit")

    def _named_expr(self, kind: str, name: str, expr: Any, unit: str, description: str) -> None:
        if name in self._exprs[kind]:
            raise ModelDefinitionError(f"{self.name}: duplicate {GROUP_KINDS[kind]} {name!r}")
        e = ca.SX(expr) if not isinstance(expr, ca.SX) else expr
        if e.numel() != 1:
            raise ShapeError(
                f"{self.name}: {GROUP_KINDS[kind]} {name!r} must be a scalar, got shape {e.shape}"
            )
        self._signals[kind].append(Signal(name, unit, description=description))
        self._exprs[kind][name] = e

    def output(self, name: str, expr: Expr, unit: str = "1", description: str = "") -> None:
        """Declare an output y_i = h_i(ζ, u, ν, w, p, t) (eq. 2.69); may use state-derivative symbols."""
        self._named_expr("outputs", name, expr, unit, description)

    def auxiliary(self, name: str, expr: Expr, unit: str = "1", description: str = "") -> None:
        """Declare a named intermediate signal (a force, moment or coefficient) for analyses to differentiate."""
        self._named_expr("auxiliaries", name, expr, unit, description)

    # -- build --------------------------------------------------------------------------------------
    def build(self) -> Model:
        """Validate, eliminate state derivatives, compile the CasADi Functions and return the Model."""
        state_names = [s.name for s in self._signals["states"]]
        if not state_names:
            raise ModelDefinitionError(f"{self.name}: a model needs at least one state")
        missing = [n for n in state_names if n not in self._equations]
        if missing:
            raise MissingSignalError(missing, f"equation for state (model {self.name})")

        def vec(kind: str) -> ca.SX:
            syms = list(self._symbols[kind].values())
            return ca.vertcat(*syms) if syms else ca.SX(0, 1)

        x, u, nu, w, p = vec("states"), vec("inputs"), vec("disturbances"), vec("noise"), vec("parameters")
        t = self.t
        xdot = ca.vertcat(*[self._xdot[n] for n in state_names])
        rows = []
        implicit = False
        for n in state_names:
            how, e = self._equations[n]
            if how == "explicit":
                rows.append(self._xdot[n] - e)
            else:
                rows.append(e)
                implicit = True
        F = ca.vertcat(*rows)

        allowed_core = ca.vertcat(xdot, x, u, nu, p, t)
        self._check_free(F, allowed_core, "state equation")
        E = ca.jacobian(F, xdot)
        if ca.depends_on(E, xdot):
            lost = _xdot_dependence(E, xdot, ca.vertcat(x, u, nu, p, t), state_names)
            if lost:
                raise ModelDefinitionError(
                    f"{self.name}: the implicit state equation is not affine in the state derivatives "
                    f"(dF/d(xdot) varies with the derivatives of {lost}); only affine implicit models "
                    "are supported"
                )
            # structurally but not numerically dependent: E is E at xdot = 0 (see _xdot_dependence)
            E = ca.substitute(E, xdot, ca.SX.zeros(xdot.shape))
        if ca.sprank(E.sparsity()) < len(state_names):
            raise ModelDefinitionError(
                f"{self.name}: the state-derivative matrix E = dF/d(xdot) is structurally singular; "
                f"check the implicit equations of {self._structurally_lost(E, state_names)}"
            )
        F0 = ca.substitute(F, xdot, ca.SX.zeros(xdot.shape))
        if implicit:
            f = ca.solve(E, -F0)
        else:
            f = -F0
        # Outputs and auxiliaries may use accelerations: eliminate them with the explicit f.
        h_exprs = list(self._exprs["outputs"].values())
        h = ca.vertcat(*h_exprs) if h_exprs else ca.SX(0, 1)
        self._check_free(h, ca.vertcat(allowed_core, w), "output equation")
        h = ca.substitute(h, xdot, f)
        a_exprs = list(self._exprs["auxiliaries"].values())
        aux = ca.vertcat(*a_exprs) if a_exprs else ca.SX(0, 1)
        self._check_free(aux, allowed_core, "auxiliary signals")
        aux_implicit = aux
        aux = ca.substitute(aux, xdot, f)

        syms = ModelSymbols(
            xdot=xdot, x=x, u=u, nu=nu, w=w, p=p, t=t, F=F, f=f, h=h, aux=aux, E=E, aux_implicit=aux_implicit
        )
        names_in = {"xdot": "xdot", "x": "x", "u": "u", "nu": "nu", "w": "w", "p": "p", "t": "t"}
        fns = ModelFunctions(
            F=ca.Function(
                f"{self.name}_F", syms.args("F"), [F], [names_in[a] for a in ARGUMENT_GROUPS["F"]], ["F"]
            ),
            f=ca.Function(f"{self.name}_f", syms.args("f"), [f], list(ARGUMENT_GROUPS["f"]), ["xdot"]),
            h=ca.Function(f"{self.name}_h", syms.args("h"), [h], list(ARGUMENT_GROUPS["h"]), ["y"]),
            aux=ca.Function(
                f"{self.name}_aux", syms.args("aux"), [aux], list(ARGUMENT_GROUPS["aux"]), ["aux"]
            ),
            E=ca.Function(f"{self.name}_E", syms.args("E"), [E], list(ARGUMENT_GROUPS["E"]), ["E"]),
        )
        groups = {k: SignalGroup(k, tuple(v)) for k, v in self._signals.items()}
        metadata, vehicle = _split_metadata(self.name, self.metadata, self._vehicle)
        vehicle.check(self.name, groups)
        model = Model(
            name=self.name,
            description=self.description,
            implicit=implicit and not _is_identity(E),
            symbols=syms,
            functions=fns,
            unit_system=self.unit_system,
            quaternions=tuple(self._quaternions),
            parameter_checks=tuple(self._parameter_checks),
            equation_names=tuple(state_names),
            metadata=metadata,
            vehicle=vehicle,
            **groups,
        )
        model.check_parameters(model.parameters.defaults)
        return model

    def _check_free(self, expr: ca.SX, allowed: ca.SX, what: str) -> None:
        # CasADi itself knows which symbols are free; ask it rather than comparing names.
        try:
            probe = ca.Function("probe", [allowed], [expr])
        except RuntimeError as exc:
            found = re.findall(r"variables \[([^\]]*)\] are free", str(exc))
            listing = found[0] if found else str(exc).splitlines()[-1]
            raise ModelDefinitionError(
                f"{self.name}: the {what} uses symbol(s) [{listing}] that are not declared signals of this model"
            ) from None
        if probe.has_free():
            raise ModelDefinitionError(
                f"{self.name}: the {what} uses symbols {probe.get_free()} that are not declared signals"
            )

    @staticmethod
    def _structurally_lost(E: ca.SX, names: list[str]) -> list[str]:
        sp = E.sparsity()
        empty_cols = [names[j] for j in range(len(names)) if sp.colind()[j + 1] == sp.colind()[j]]
        return empty_cols or names


def _vehicle_with(
    vehicle: VehicleInfo,
    roles: Mapping[str, str] | None,
    trim_guess: Mapping[str, float] | None,
    secondary_inputs: Sequence[str] | None,
    atmosphere: Any,
    position_frame: str | None = None,
) -> VehicleInfo:
    changes: dict[str, Any] = {}
    if roles is not None:
        changes["roles"] = roles
    if trim_guess is not None:
        changes["trim_guess"] = trim_guess
    if secondary_inputs is not None:
        if isinstance(secondary_inputs, str):
            raise ModelDefinitionError(
                f"secondary_inputs must be a sequence of names, got {secondary_inputs!r}"
            )
        changes["secondary_inputs"] = tuple(secondary_inputs)
    if atmosphere is not None:
        changes["atmosphere"] = atmosphere
    if position_frame is not None:
        changes["position_frame"] = position_frame
    return vehicle.replace(**changes) if changes else vehicle


#: Sample points at which :func:`_xdot_dependence` evaluates ``dE/d(xdot)`` (fixed seed: reproducible).
_AFFINE_SAMPLES = 8


def _xdot_dependence(E: ca.SX, xdot: ca.SX, others: ca.SX, names: list[str]) -> list[str]:
    """State names whose derivatives ``E = dF/d(xdot)`` really varies with (empty: ``F`` is affine).

    CasADi's structural test ``depends_on(E, xdot)`` also reports terms that are identically zero: the
    derivative of a product ``xdot_i * g(z)`` through a table Function call ``g`` keeps a call of the
    table's forward derivative with a zero seed, times ``xdot_i`` (an exact zero CasADi cannot fold).
    So ``E`` itself is compared: at ``_AFFINE_SAMPLES`` random points (every state, input, disturbance,
    parameter and time uniform in [0.1, 1.1] with random sign, fixed seed) each derivative in turn is
    redrawn, and a derivative counts as a real dependence when ``E`` changes (exact comparison: the
    spurious terms contribute exactly 0.0) or no sample is finite.  A genuinely non-affine term
    (``xdot_i**2``, a table of ``xdot_i``, piecewise-linear ones included) changes ``E`` at random points
    almost surely.
    """
    fn = ca.Function("E_probe", [xdot, others], [E])
    rng = np.random.default_rng(20261217)
    n_x, n_o = xdot.shape[0], others.shape[0]

    def pick(n: int) -> np.ndarray:
        return rng.uniform(0.1, 1.1, n) * rng.choice([-1.0, 1.0], n)

    varying = np.zeros(n_x, dtype=bool)
    finite = 0
    for _ in range(_AFFINE_SAMPLES):
        o, d0 = pick(n_o), pick(n_x)
        E0 = np.asarray(fn(d0, o), dtype=float)
        if not np.all(np.isfinite(E0)):
            continue
        finite += 1
        for j in range(n_x):
            d = d0.copy()
            d[j] = pick(1)[0]
            varying[j] |= not np.array_equal(np.asarray(fn(d, o), dtype=float), E0)
    if finite == 0:
        return list(names)
    return [names[j] for j in range(n_x) if varying[j]]


def _is_identity(E: ca.SX) -> bool:
    if not E.is_constant():
        return False
    M = np.asarray(ca.DM(E), dtype=float)
    return bool(np.array_equal(M, np.eye(M.shape[0])))
