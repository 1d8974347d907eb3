"""Exact linearization of a model at an operating point (reference chapter eqs. 2.68-2.71).

About a point ``(ζ0, u0, ν0, p, t0)`` the state and output equations are expanded to first order,

    d(δζ)/dt = f0 + A δζ + B δu + G δν,        δy = C δζ + D δu,

with ``A = ∂f/∂ζ``, ``B = ∂f/∂u``, ``G = ∂f/∂ν`` (disturbance input), ``C = ∂h/∂ζ``, ``D = ∂h/∂u`` and
``f0 = f(ζ0, u0, ν0, p, t0)`` (zero at an equilibrium; a non-equilibrium point is allowed and reported).
For implicit models ``F(dζ/dt, ζ, u, ν, p, t) = 0`` the mass matrix ``E = ∂F/∂(dζ/dt)`` is evaluated at the
point and the explicit matrices are formed as ``A = −E⁻¹ ∂F/∂ζ``, ``B = −E⁻¹ ∂F/∂u``, ``G = −E⁻¹ ∂F/∂ν``,
formed exactly through the model core's symbolic
elimination ``f = −E⁻¹ F(0, ζ, ...)``; ``E`` is evaluated too, and a (numerically) singular ``E`` raises
:class:`~flightsym.errors.LinearizationError` naming the states and equations involved.

Every Jacobian is an exact CasADi SX Jacobian, compiled once per model in a :class:`Linearizer` (reuse it:
``lin = Linearizer(model); lin(point)``).  Entries outside the symbolic sparsity pattern are exact zeros.

Quaternion attitude states are replaced by a three-component body-frame attitude error ``δθ`` [rad]
(``q = δq ⊗ q0`` with ``δq ≈ [δθ/2, 1]``, i.e. δθ is twice the vector part of the error quaternion), see
:mod:`flightsym.linearize._quaternion`; the realization is then minimal.  Units follow the model's.
"""

from __future__ import annotations

import math
import os
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from dataclasses import fields as dataclass_fields
from typing import Any

import casadi as ca
import numpy as np

from flightsym.cache import CompiledCache
from flightsym.compiled import bind_buffers, casadi_function
from flightsym.errors import LinearizationError, ShapeError, SpecificationError, UnknownSignalError
from flightsym.linearize._quaternion import (
    attitude_error_basis,
    attitude_error_projection,
    reduced_state_names,
)
from flightsym.model import FrozenMapping, Model
from flightsym.operating_point import EQUILIBRIUM_TOL, OperatingPoint, ignorable_states, point_names
from flightsym.trim.result import TrimResult
from flightsym.vectorized import NotVectorizable, VectorizedFunction

__all__ = [
    "LinearModel",
    "Linearizer",
    "cached_linearizer",
    "linearize_many",
    "LINEARIZERS",
    "as_operating_point",
    "EQUILIBRIUM_TOL",
]

#: Relative size of the smallest singular value of E below which E counts as singular.
SINGULAR_E_RTOL = 1e-12

#: Points per mapped call of :meth:`Linearizer.batch` (a power of two; see :meth:`Linearizer._run_batch`).
BATCH_CHUNK = 4096

#: Batches of at least this many points on an interpreted (not JIT-compiled) linearizer are evaluated by
#: :class:`flightsym.vectorized.VectorizedFunction` (numpy over all points at once: its fixed cost of
#: ~2.5 ms per block is repaid from about 300 points on the F-16); smaller ones by CasADi maps.
VECTORIZE_MIN = 512


def _threads() -> int:
    """Threads of a mapped call: the CPUs this process may run on, at most 8."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, 8))


#: Integers a flat mapping of named values may hold on the fast path (exactly representable as floats).
_EXACT_INT = 2**53

_POINT_KEYS = ("model", "t", "states", "inputs", "disturbances", "parameters", "outputs", "state_derivatives")


def _frozen(a: Any) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class LinearModel:
    """A frozen linear model ``dx/dt = f0 + A x + B u + G ν``, ``y = C x + D u`` with names and units.

    Attributes
    ----------
    model_name : str
    states, inputs, disturbances, outputs : tuple of str
        Names in matrix order.
    state_units, input_units, disturbance_units, output_units : tuple of str
        Unit of each signal (after any rescaling).
    A, B, G, C, D : numpy.ndarray
        The matrices (read-only).
    f0 : numpy.ndarray
        State derivative at the point, in the linear model's state coordinates (zero at an equilibrium).
    E : numpy.ndarray or None
        Mass matrix ``∂F/∂(dζ/dt)`` of an implicit model at the point, in the model's own (unreduced)
        state coordinates; ``None`` for explicit models.
    operating_point : OperatingPoint
        The point of the linearization.
    A_structure, B_structure : numpy.ndarray of bool
        Structural non-zeros of the exact Jacobians (entries outside are exact zeros).
    T, P : numpy.ndarray
        Map from linear-model states to the model's states (``δζ = T x``) and its left inverse
        (``x = P δζ``); identities unless quaternions were reduced or states selected.
    model_states : tuple of str
        The model's own state names (the rows of ``T``).
    roles : mapping
        The model's role metadata (``speed``, ``alpha``, ``elevator``...), used by partition and modes.
    warnings : tuple of str
        Why the point may not be a valid equilibrium, when linearization there was explicitly allowed
        (``linearize(..., allow_non_equilibrium=True)``) or the point is a steady trim that is not an
        equilibrium; empty otherwise.  Shown by the displays.

    Notes
    -----
    :attr:`is_equilibrium`: ``|f0_i| <= EQUILIBRIUM_TOL`` (1e-8 model units/s) for every state not in
    :attr:`ignorable_states` -- the states on which no other state's derivative depends, found from the
    exact sparsity ``A_structure`` (:func:`flightsym.operating_point.ignorable_states`; the aircraft's
    north, east and heading).  True for a converged level trim and a steady turn.
    """

    model_name: str
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    disturbances: tuple[str, ...]
    outputs: tuple[str, ...]
    state_units: tuple[str, ...]
    input_units: tuple[str, ...]
    disturbance_units: tuple[str, ...]
    output_units: tuple[str, ...]
    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    C: np.ndarray
    D: np.ndarray
    f0: np.ndarray
    E: np.ndarray | None = None
    operating_point: OperatingPoint | None = field(default=None, repr=False)
    A_structure: np.ndarray | None = field(default=None, repr=False)
    B_structure: np.ndarray | None = field(default=None, repr=False)
    T: np.ndarray | None = field(default=None, repr=False)
    P: np.ndarray | None = field(default=None, repr=False)
    model_states: tuple[str, ...] = ()
    roles: Mapping[str, str] = field(default_factory=dict, repr=False)
    warnings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        nx, nu, nd, ny = len(self.states), len(self.inputs), len(self.disturbances), len(self.outputs)
        expect = {"A": (nx, nx), "B": (nx, nu), "G": (nx, nd), "C": (ny, nx), "D": (ny, nu), "f0": (nx,)}
        for name, shape in expect.items():
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != shape:
                raise ShapeError(f"linear model matrix {name}: expected shape {shape}, got {arr.shape}")
            object.__setattr__(self, name, _frozen(arr))
        for names, units, what in (
            (self.states, self.state_units, "state"),
            (self.inputs, self.input_units, "input"),
            (self.disturbances, self.disturbance_units, "disturbance"),
            (self.outputs, self.output_units, "output"),
        ):
            if len(names) != len(units):
                raise ShapeError(f"{len(names)} {what} names but {len(units)} units")
            if len(set(names)) != len(names):
                raise SpecificationError(f"duplicate {what} names in {list(names)}")
        if self.A_structure is None:
            object.__setattr__(self, "A_structure", self.A != 0)
        if self.B_structure is None:
            object.__setattr__(self, "B_structure", self.B != 0)
        if self.T is None:
            object.__setattr__(self, "T", np.eye(nx))
        if self.P is None:
            object.__setattr__(self, "P", np.eye(nx))
        if not self.model_states:
            object.__setattr__(self, "model_states", tuple(self.states))
        for name in ("A_structure", "B_structure", "T", "P", "E"):
            v = getattr(self, name)
            if v is not None:
                arr = np.array(v)
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)

    @classmethod
    def _trusted(cls, _ignorable: tuple[str, ...] | None = None, **fields: Any) -> LinearModel:
        """Construct without re-validating (for the linearizer's fast path, whose shapes are known).

        ``_ignorable`` is :attr:`ignorable_states` when the caller knows it (it depends on ``A_structure``
        only, which a linearizer shares between all its models).
        """
        obj = object.__new__(cls)
        for value in fields.values():
            if type(value) is np.ndarray:
                value.setflags(write=False)
        obj.__dict__.update(fields)  # a frozen dataclass without slots: what object.__setattr__ would do
        if _ignorable is not None:
            obj.__dict__["_ignorable"] = _ignorable
        return obj

    def _with_warnings(self, warnings: tuple[str, ...]) -> LinearModel:
        """A copy with :attr:`warnings` replaced (every other field shared: they are read-only)."""
        obj = object.__new__(type(self))
        obj.__dict__.update(self.__dict__)
        obj.__dict__["warnings"] = tuple(warnings)
        return obj

    # -- introspection ------------------------------------------------------------------------------
    @property
    def nx(self) -> int:
        """Number of states."""
        return len(self.states)

    @property
    def ignorable_states(self) -> tuple[str, ...]:
        """States that do not feed back into the dynamics (from ``A_structure``; class notes)."""
        known = self.__dict__.get("_ignorable")  # a linearizer's models share its structure's answer
        if known is not None:
            return known
        return ignorable_states(self.A_structure, self.states)

    @property
    def max_relevant_derivative(self) -> float:
        """``max |f0|`` over the states that are not ignorable [model units/s]."""
        ign = set(self.ignorable_states)
        keep = [i for i, n in enumerate(self.states) if n not in ign]
        return float(np.max(np.abs(self.f0[keep]))) if keep else 0.0  # NaN propagates: not an equilibrium

    @property
    def is_equilibrium(self) -> bool:
        """Whether the point is an equilibrium (class notes): ``max_relevant_derivative <= EQUILIBRIUM_TOL``."""
        return bool(self.max_relevant_derivative <= EQUILIBRIUM_TOL)

    @property
    def max_derivative(self) -> float:
        """``max |f0|`` over the states [model units/s]."""
        return float(np.max(np.abs(self.f0))) if self.f0.size else 0.0

    @property
    def nonzero_derivatives(self) -> dict[str, float]:
        """``{state: f0}`` for the states whose derivative at the point exceeds ``EQUILIBRIUM_TOL``."""
        return {n: float(v) for n, v in zip(self.states, self.f0, strict=True) if abs(v) > EQUILIBRIUM_TOL}

    def units(self) -> dict[str, str]:
        """``{name: unit}`` of every state, input, disturbance and output."""
        out: dict[str, str] = {}
        for names, units in (
            (self.outputs, self.output_units),
            (self.disturbances, self.disturbance_units),
            (self.inputs, self.input_units),
            (self.states, self.state_units),
        ):
            out.update(zip(names, units, strict=True))
        return out

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``A`` [1/s], sorted by real part then imaginary part."""
        ev = np.linalg.eigvals(self.A) if self.nx else np.zeros(0, complex)
        return ev[np.lexsort((ev.imag, ev.real))]

    def descriptor(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Descriptor form ``(E, E A, E B, E G)`` of ``E dx/dt = (E A) x + (E B) u + (E G) ν``.

        Only for unreduced linear models of implicit models; the identity ``E`` otherwise.
        """
        E = self.E if (self.E is not None and self.E.shape == self.A.shape) else np.eye(self.nx)
        return E, E @ self.A, E @ self.B, E @ self.G

    # -- conversions --------------------------------------------------------------------------------
    def to_statespace(self, *, disturbances: bool = False):
        """A ``control.StateSpace`` with state, input and output names carried over.

        With ``disturbances=True`` the disturbance inputs are appended to the control inputs (``[B G]``).
        The only place below the design layer that imports python-control.
        """
        import control  # noqa: PLC0415 - kept local: control is a design-layer dependency

        B, D, inputs = self.B, self.D, list(self.inputs)
        if disturbances:
            B = np.hstack([self.B, self.G])
            D = np.hstack([self.D, np.zeros((len(self.outputs), len(self.disturbances)))])
            inputs += list(self.disturbances)
        ny = len(self.outputs)
        C = self.C if ny else np.zeros((0, self.nx))
        return control.ss(
            self.A,
            B,
            C,
            D if ny else np.zeros((0, B.shape[1])),
            states=list(self.states),
            inputs=inputs,
            outputs=list(self.outputs),
            name=self.model_name,
        )

    @classmethod
    def from_statespace(
        cls, sys: Any, *, units: Mapping[str, str] | None = None, model_name: str | None = None
    ) -> LinearModel:
        """A :class:`LinearModel` from a ``control.StateSpace`` (names from its signal names; ``f0 = 0``)."""
        units = dict(units or {})
        states = tuple(sys.state_labels)
        inputs = tuple(sys.input_labels)
        outputs = tuple(sys.output_labels)
        A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
        return cls(
            model_name=model_name or str(getattr(sys, "name", "statespace")),
            states=states,
            inputs=inputs,
            disturbances=(),
            outputs=outputs,
            state_units=tuple(units.get(n, "1") for n in states),
            input_units=tuple(units.get(n, "1") for n in inputs),
            disturbance_units=(),
            output_units=tuple(units.get(n, "1") for n in outputs),
            A=A,
            B=B,
            G=np.zeros((len(states), 0)),
            C=C.reshape(len(outputs), len(states)),
            D=D.reshape(len(outputs), len(inputs)),
            f0=np.zeros(len(states)),
        )

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready representation (names, units, matrices as lists of rows, the operating point)."""
        return {
            "model": self.model_name,
            "states": list(self.states),
            "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "disturbances": list(self.disturbances),
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "C": self.C.tolist(),
            "D": self.D.tolist(),
            "G": self.G.tolist(),
            "f0": self.f0.tolist(),
            "is_equilibrium": self.is_equilibrium,
            "warnings": list(self.warnings),
            "units": self.units(),
            "operating_point": self.operating_point.as_dict() if self.operating_point is not None else None,
        }

    # -- displays (flightsym.linearize.display) and export (flightsym.linearize.export) ---------------
    def to_text(self, *, degrees: bool = False, digits: int = 4, matrices: str = "AB") -> str:
        """Summary and labelled matrices (``matrices`` from ``"ABGCD"``), units in brackets, noise shown as 0."""
        from flightsym.linearize.display import linear_model_display

        return linear_model_display(self, degrees=degrees, digits=digits, matrices=matrices).to_text()

    def __str__(self) -> str:
        return self.to_text()

    def _repr_html_(self) -> str:
        from flightsym.linearize.display import linear_model_display

        return linear_model_display(self, matrices="ABCD").to_html()

    def to_mat(self, path: Any) -> None:
        """Write a MATLAB ``.mat`` file: matrices, signal names and units (:mod:`flightsym.linearize.export`)."""
        from flightsym.linearize.export import to_mat

        to_mat(self, path)

    def to_json(self, path: Any = None, *, indent: int | None = 1) -> str:
        """Exact JSON of every field (returned; also written atomically to ``path`` if given)."""
        from flightsym.linearize.export import dumps, write_json

        if path is not None:
            write_json(self, path, indent)
        return dumps(self, indent)

    @classmethod
    def from_json(cls, text: str) -> LinearModel:
        """The :class:`LinearModel` of :meth:`to_json` text (exact round trip)."""
        import json

        from flightsym.linearize.export import from_json_dict

        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise SpecificationError(f"from_json: not valid JSON ({exc})") from None
        return from_json_dict(cls, data)

    # -- selection (implemented in flightsym.linearize.select) ----------------------------------------
    def select(
        self,
        states: Sequence[str] | None = None,
        inputs: Sequence[str] | None = None,
        outputs: Sequence[str] | None = None,
        disturbances: Sequence[str] | None = None,
    ) -> LinearModel:
        """Subsystem with the named signals in the given order (see :func:`~flightsym.linearize.select.select`)."""
        from flightsym.linearize.select import select

        return select(self, states=states, inputs=inputs, outputs=outputs, disturbances=disturbances)

    def rescale(self, **scales: Any) -> LinearModel:
        """Rescaled copy (see :func:`~flightsym.linearize.select.rescale`)."""
        from flightsym.linearize.select import rescale

        return rescale(self, **scales)

    def partition(self, **kw: Any):
        """Longitudinal / lateral-directional split (see :func:`~flightsym.linearize.select.partition`)."""
        from flightsym.linearize.select import partition

        return partition(self, **kw)


# ---------------------------------------------------------------------------------------------------
# Operating-point normalization
# ---------------------------------------------------------------------------------------------------
def as_operating_point(model: Model, point: Any) -> OperatingPoint:
    """Turn ``point`` into an :class:`OperatingPoint` of ``model``.

    Accepts an ``OperatingPoint``; anything with an ``operating_point`` attribute (a trim result); a nested
    mapping like :meth:`OperatingPoint.as_dict` (keys ``states``, ``inputs``, ``disturbances``,
    ``parameters``, ``t``); or a flat mapping ``{name: value}`` of states (all required), inputs (all or
    none; none means zero), disturbances (likewise), parameter overrides and ``t``.
    """
    op = _point_or_values(model, point)
    if isinstance(op, OperatingPoint):
        return op
    x, u, nu, p, t = op
    return OperatingPoint.from_model(model, x, u, nu, p, t)


def _point_or_values(model: Model, point: Any) -> OperatingPoint | tuple:
    """``point`` as an :class:`OperatingPoint`, or, for a mapping of values, the validated
    ``(x, u, nu, p, t)`` arrays without evaluating f and h (see :func:`as_operating_point`)."""
    depth = 0
    while (
        not isinstance(point, (OperatingPoint, Mapping)) and hasattr(point, "operating_point") and depth < 3
    ):
        point = point.operating_point
        depth += 1
    if isinstance(point, OperatingPoint):
        if point.model_name != model.name:
            raise SpecificationError(
                f"the operating point belongs to model {point.model_name!r}, not {model.name!r}"
            )
        if (
            point.x.shape != (model.n_states,)
            or point.u.shape != (model.n_inputs,)
            or point.nu.shape != (len(model.disturbances),)
            or point.p.shape != (len(model.parameters),)
        ):
            raise ShapeError(f"the operating point does not match the signals of model {model.name!r}")
        return point
    if not isinstance(point, Mapping):
        raise SpecificationError(
            f"cannot linearize at a {type(point).__name__}: give an OperatingPoint, a trim result, "
            "a Trajectory or a mapping of named values"
        )
    if "states" in point and isinstance(point["states"], Mapping):
        unknown = [k for k in point if k not in _POINT_KEYS]
        if unknown:
            raise UnknownSignalError(str(unknown[0]), "operating-point key", _POINT_KEYS)
        return _values(
            model,
            point["states"],
            point.get("inputs") or None,
            point.get("disturbances") or None,
            point.get("parameters") or None,
            float(point.get("t", 0.0)),
        )
    groups: dict[str, dict[str, float]] = {"states": {}, "inputs": {}, "disturbances": {}, "parameters": {}}
    t = 0.0
    for key, value in point.items():
        if key == "t":
            t = float(value)
            continue
        for kind in groups:
            if key in model.group(kind):
                groups[kind][key] = value
                break
        else:
            known = (
                model.states.names + model.inputs.names + model.disturbances.names + model.parameters.names
            )
            raise UnknownSignalError(str(key), "signal", known + ("t",))
    return _values(
        model,
        groups["states"],
        groups["inputs"] or None,
        groups["disturbances"] or None,
        groups["parameters"] or None,
        t,
    )


def _refuse_non_numbers(values: Any, what: str) -> None:
    """Booleans and strings given as signal values are errors, not 1.0 / parsed numbers."""
    if isinstance(values, Mapping):
        for k, v in values.items():
            if isinstance(v, (bool, np.bool_, str, bytes)):
                raise SpecificationError(f"{what} {k!r}: {v!r} is a {type(v).__name__}, not a number")


def _values(model: Model, x: Any, u: Any, nu: Any, p: Any, t: float) -> tuple:
    for values, what in ((x, "state"), (u, "input"), (nu, "disturbance"), (p, "parameter")):
        _refuse_non_numbers(values, what)
    xv, uv, nuv, pv = OperatingPoint.validated_values(model, x, u, nu, p)
    if not math.isfinite(t):
        raise ShapeError("time t must be finite")
    return xv, uv, nuv, pv, float(t)


# ---------------------------------------------------------------------------------------------------
# Compiled Jacobians
# ---------------------------------------------------------------------------------------------------
def _pack(mats: Sequence[ca.SX]) -> tuple[ca.SX, list[tuple[int, int, int]]]:
    layout, cols, off = [], [], 0
    for m in mats:
        d = ca.densify(m)
        layout.append((off, d.shape[0], d.shape[1]))
        off += d.shape[0] * d.shape[1]
        cols.append(ca.vec(d))
    return (ca.vertcat(*cols) if cols else ca.SX(0, 1)), layout


def _structure(J: ca.SX) -> np.ndarray:
    """Boolean mask of the structural non-zeros of a symbolic Jacobian (read-only: see :func:`_sealed`)."""
    return _sealed(np.asarray(ca.DM(J.sparsity(), 1).full(), dtype=float) != 0)


def _sealed(a: np.ndarray) -> np.ndarray:
    """A read-only view of ``a`` that cannot be made writable again (its base is read-only): for the arrays
    a linearizer shares between all the linear models it returns."""
    a.setflags(write=False)
    return a.view()


def _unpack(buf: np.ndarray, layout: list[tuple[int, int, int]]) -> list[np.ndarray]:
    """Split a packed column (or ``(L, N)`` batch) into matrices (column-major vec, as CasADi)."""
    out: list[np.ndarray] = []
    for off, r, c in layout:
        seg = buf[off : off + r * c]
        if buf.ndim == 1:
            out.append(seg.reshape(c, r).T)
        else:
            out.append(np.moveaxis(seg.reshape(c, r, buf.shape[1]), -1, 0).transpose(0, 2, 1))
    return out


def _singular_samples(E: np.ndarray, finite: np.ndarray) -> np.ndarray:
    """Indices of the ``(N, n, n)`` mass matrices that are non-finite or have ``s_min <= SINGULAR_E_RTOL s_max``.

    Most mass matrices are strictly diagonally dominant (identity-like), for which Varah's bound
    ``|E⁻¹|_∞ <= 1 / δ``, ``δ = min_i (|E_ii| - Σ_j≠i |E_ij|)`` gives ``s_min >= δ / √n`` and
    ``s_max <= |E|_F``: a sample with ``|E|_F √n / δ < 1e10`` passes the criterion for certain, at
    elementwise cost.  Only the others get the (exact) SVD check.
    """
    n = E.shape[-1]
    with np.errstate(all="ignore"):
        absE = np.abs(np.where(finite[:, None, None], E, 0.0))
        diag = np.diagonal(absE, axis1=1, axis2=2)
        delta = np.min(2.0 * diag - absE.sum(axis=2), axis=1, initial=np.inf)
        fro = np.sqrt(np.einsum("nij,nij->n", absE, absE))
        sure = finite & (delta > 0) & (fro * math.sqrt(n) < 1e10 * delta)
    check = np.flatnonzero(~sure)
    if not check.size:
        return check
    ok = finite[check]
    s = np.linalg.svd(np.where(ok[:, None, None], E[check], 0.0), compute_uv=False)
    return check[~ok | (s[:, -1] <= SINGULAR_E_RTOL * s[:, 0])]


class Linearizer:
    """Exact Jacobians of a model compiled once; call it on operating points.

    ``Linearizer(model)(point)`` returns a :class:`LinearModel`; :meth:`matrices` is the raw fast path
    (full model coordinates, no name handling) and :meth:`batch` evaluates many points at once through
    CasADi ``map`` with threads.  Instances are immutable apart from internal evaluation buffers
    (guarded by a lock) and a cache of mapped functions.

    Parameters
    ----------
    model : Model
    reduce_quaternions : bool
        Replace each quaternion by a three-component attitude error (module docstring).  Default True.
    jit : bool
        JIT-compile the packed Jacobian function to machine code (explicit opt-in, see
        :func:`flightsym.compiled.casadi_function`): ~0.4 s (Navion) to ~1 s (F-16) of compilation once,
        then 3-20x faster evaluation per point and in batch.  Default False.
    """

    def __init__(self, model: Model, *, reduce_quaternions: bool = True, jit: bool = False):
        if not isinstance(model, Model):
            raise SpecificationError(f"Linearizer needs a flightsym Model, got {type(model).__name__}")
        self.model = model
        self.jit = bool(jit)
        self.reduce_quaternions = bool(reduce_quaternions) and bool(model.quaternions)
        S = model.symbols
        nx, nu, nf = model.n_states, model.n_inputs, S.f.shape[0]
        # One Jacobian of [f; h] with respect to [ζ; u; ν]: h shares most of its graph with f, so the
        # stacked Jacobian evaluates about twice as fast as five separate ones (same values, bit for bit).
        Jall = ca.jacobian(ca.vertcat(S.f, S.h), ca.vertcat(S.x, S.u, S.nu))
        A, B, G = Jall[:nf, :nx], Jall[:nf, nx : nx + nu], Jall[:nf, nx + nu :]
        hC, hD = Jall[nf:, :nx], Jall[nf:, nx : nx + nu]
        self.A_structure = _structure(A)
        self.B_structure = _structure(B)
        self.G_structure = _structure(G)
        args = [S.x, S.u, S.nu, S.p, S.t]
        # For implicit models S.f = -E⁻¹ F(0, ζ, ...) is the model core's symbolic elimination, so its exact
        # Jacobians equal -E⁻¹ ∂F/∂ζ, -E⁻¹ ∂F/∂u, -E⁻¹ ∂F/∂ν at the point; E is returned as well so that a
        # numerically singular E is detected (and reported by name) instead of producing inf/NaN.
        mats = [S.f, A, B, G, S.h, hC, hD] + ([S.E] if model.implicit else [])
        packed, self._layout = _pack(mats)
        self.function = casadi_function(
            f"{model.name}_linearization",
            args,
            [packed],
            ["x", "u", "nu", "p", "t"],
            ["J"],
            jit=self.jit,
            cse=True,
        )
        self._keys = ("f0", "A", "B", "G", "h", "C", "D") + (("E",) if model.implicit else ())
        # f0, A, B, G lead the packed vector: a NaN or inf there is an error (LinearizationError naming
        # the rows); outputs may legitimately have undefined slopes (|v| at rest) and are returned as is.
        self._n_state_part = self._layout[4][0]
        self._slices = tuple(
            (key, (off, off + r * c, r, c)) for key, (off, r, c) in zip(self._keys, self._layout, strict=True)
        )
        self._h_slice = (self._layout[4][0], self._layout[4][0] + self._layout[4][1] * self._layout[4][2])
        self._size = int(packed.shape[0])
        self._lock = threading.Lock()
        self._out = np.zeros(self._size)
        # argument memory bound once; matrices() copies the point in (the buffer keeps raw pointers)
        # x, u, nu, p are consecutive views of one array (the fast path fills it with one concatenate)
        sizes = (model.n_states, len(model.inputs), len(model.disturbances), len(model.parameters))
        self._in = np.zeros(sum(sizes))
        self._args = [self._in[a : a + n] for a, n in zip(np.cumsum((0,) + sizes[:-1]), sizes, strict=True)]
        self._args.append(np.zeros(1))
        self._buffer, self._trigger = bind_buffers(self.function, self._args, [self._out])
        self._point_names = FrozenMapping(point_names(model))
        self._units = FrozenMapping(model.units())
        self._maps: dict[int, ca.Function] = {}  # mapped(n): the last few sizes asked for
        self._chunk_maps: dict[int, ca.Function] = {}  # batch(): maps over powers of two up to BATCH_CHUNK
        # batch() of VECTORIZE_MIN points or more: the packed function's instructions over numpy arrays
        # (decoded on first use; None once found not vectorizable -- then maps are used)
        self._vectorized: VectorizedFunction | None = None
        self._vectorize = not self.jit
        # Quaternion bookkeeping
        self._q_idx = [model.states.indices(q) for q in model.quaternions] if self.reduce_quaternions else []
        self.states = self._reduced_names()
        self._eye = _sealed(np.eye(model.n_states))
        self._static = dict(
            states=self.states,
            inputs=model.inputs.names,
            disturbances=model.disturbances.names,
            outputs=model.outputs.names,
            state_units=self._state_units(),
            input_units=tuple(model.inputs.units.values()),
            disturbance_units=tuple(model.disturbances.units.values()),
            output_units=tuple(model.outputs.units.values()),
            model_states=model.states.names,
            roles=dict(model.vehicle.roles),
        )
        # ignorable states depend on the (reduced) structure only: found once for every model returned
        structure = self._reduced_structure[0] if self._q_idx else self.A_structure
        self._ignorable = ignorable_states(structure, self.states)
        self._reduced_structures = (
            self._reduced_structure if self._q_idx else (self.A_structure, self.B_structure)
        )
        # -- the per-point fast path (__call__ on an operating point): everything that does not depend on
        # the point, computed once.  A point is accepted when it belongs to this model and its arrays have
        # the model's shapes (what _point_or_values checks, which names the mismatch otherwise).
        self._point_shapes = (
            model.name,
            (model.n_states,),
            (model.n_inputs,),
            (len(model.disturbances),),
            (len(model.parameters),),
        )
        # indices (linear-model states) whose |f0| decides is_equilibrium: the states that are not ignorable
        ignorable = set(self._ignorable)
        self._relevant = tuple(i for i, n in enumerate(self.states) if n not in ignorable)
        # views of the packed column that become the LinearModel's matrices: [A B G] and [C D] are each one
        # column-major block (same rows), so one reshaped view per block and a column slice per matrix
        # (the same memory layout as a view per matrix, fewer numpy calls)
        self._blocks = tuple(
            self._block(keys) for keys in (("A", "B", "G"), ("C", "D"), ("E",)) if keys[0] in self._keys
        )
        self._f0_slice = (self._slices[0][1][0], self._slices[0][1][1])
        # a LinearModel's fields in declaration order; the point-dependent ones are filled per call
        self._template: dict[str, Any] = {f.name: None for f in dataclass_fields(LinearModel)}
        self._template.update(
            model_name=model.name,
            A_structure=self.A_structure,
            B_structure=self.B_structure,
            T=self._eye,
            P=self._eye,
            **self._static,
        )
        del self._template["warnings"]  # the class default, as LinearModel._trusted leaves it
        self._template["_ignorable"] = self._ignorable
        # flat mappings of named values: each name's position in one [x; u; nu; p] vector (the first group
        # that has the name, as _point_or_values looks them up) and its group (0..3)
        self._position: dict[str, tuple[int, int]] = {}
        for g in (3, 2, 1, 0):
            kind = ("states", "inputs", "disturbances", "parameters")[g]
            start = sum(sizes[:g])
            self._position.update((n, (start + i, g)) for i, n in enumerate(model.group(kind).names))
        self._sizes = sizes
        self._base = np.concatenate([np.zeros(sum(sizes[:3])), model.parameters.defaults])
        self._screen_in = _sealed(np.full(self._base.size, 2.0**-60))

    # -- names --------------------------------------------------------------------------------------
    def _reduced_names(self) -> tuple[str, ...]:
        m = self.model
        if not self._q_idx:
            return m.states.names
        replaced = {
            idx[0]: names for idx, names in zip(self._q_idx, reduced_state_names(m.quaternions), strict=True)
        }
        dropped = {i for idx in self._q_idx for i in idx[1:]}
        out: list[str] = []
        for i, n in enumerate(m.states.names):
            if i in replaced:
                out.extend(replaced[i])
            elif i not in dropped and i not in {idx[0] for idx in self._q_idx}:
                out.append(n)
        return tuple(out)

    def _state_units(self) -> tuple[str, ...]:
        m = self.model
        units = m.states.units
        return tuple(units.get(n, "rad") for n in self.states)

    def reduction(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(T, P)`` at state(s) ``x`` (``(nx,)`` or ``(N, nx)``): ``δζ = T δx_lin``, ``δx_lin = P δζ``."""
        x = np.asarray(x, dtype=float)
        nx = self.model.n_states
        batch = x.shape[:-1]
        if not self._q_idx:
            eye = np.eye(nx)
            return np.broadcast_to(eye, batch + (nx, nx)), np.broadcast_to(eye, batch + (nx, nx))
        nr = len(self.states)
        T = np.zeros(batch + (nx, nr))
        P = np.zeros(batch + (nr, nx))
        q_first = {idx[0]: idx for idx in self._q_idx}
        in_quat = {i for idx in self._q_idx for i in idx}
        col = 0
        for i in range(nx):
            if i in q_first:
                idx = q_first[i]
                q = x[..., idx]
                T[..., idx, col : col + 3] = attitude_error_basis(q)
                P[..., col : col + 3, idx] = attitude_error_projection(q)
                col += 3
            elif i not in in_quat:
                T[..., i, col] = 1.0
                P[..., col, i] = 1.0
                col += 1
        return T, P

    def quaternion_rate_basis(self, xdot: np.ndarray) -> np.ndarray:
        """``dT/dt`` given the state derivative(s) (``T`` is linear in the quaternion components)."""
        xdot = np.asarray(xdot, dtype=float)
        nx = self.model.n_states
        Td = np.zeros(xdot.shape[:-1] + (nx, len(self.states)))
        if not self._q_idx:
            return Td
        col_of = {}
        col = 0
        in_quat = {i for idx in self._q_idx for i in idx}
        q_first = {idx[0]: idx for idx in self._q_idx}
        for i in range(nx):
            if i in q_first:
                col_of[i] = col
                col += 3
            elif i not in in_quat:
                col += 1
        for first, idx in q_first.items():
            c = col_of[first]
            Td[..., idx, c : c + 3] = attitude_error_basis(xdot[..., idx])
        return Td

    # -- evaluation ---------------------------------------------------------------------------------
    def matrices(
        self, x: np.ndarray, u: np.ndarray, nu: np.ndarray, p: np.ndarray, t: float = 0.0
    ) -> dict[str, np.ndarray]:
        """Raw matrices in the model's own coordinates: ``f0, A, B, G, h, C, D`` (+ ``E``, implicit models).

        Arguments are float arrays in declared order (not validated: this is the fast path).
        """
        buf = self._evaluate(x, u, nu, p, t)
        # views of the one copy (column-major blocks, as _unpack); f0 and h are columns
        out = {key: buf[a:b].reshape(c, r).T for key, (a, b, r, c) in self._slices}
        out["f0"] = buf[self._slices[0][1][0] : self._slices[0][1][1]]
        out["h"] = buf[self._h_slice[0] : self._h_slice[1]]
        if self.model.implicit:
            self._check_E(out["E"], x)
        return out

    def _evaluate(self, x: Any, u: Any, nu: Any, p: Any, t: float) -> np.ndarray:
        """The packed column at one point (a fresh copy); raises when f0, A, B or G is not finite.

        Arguments as :meth:`matrices` takes them (anything a numpy slice assignment accepts).
        """
        with self._lock:
            ax, au, anu, ap, at = self._args
            ax[:], au[:], anu[:], ap[:] = x, u, nu, p
            at[0] = t
            self._trigger()
            buf = self._out.copy()
        self._check_finite(buf, x)
        return buf

    def _evaluate_arrays(
        self, x: np.ndarray, u: np.ndarray, nu: np.ndarray, p: np.ndarray, t: float
    ) -> np.ndarray:
        """:meth:`_evaluate` for 1-D float arrays of the model's sizes (checked by the caller)."""
        with self._lock:
            np.concatenate((x, u, nu, p), out=self._in)
            self._args[4][0] = t
            self._trigger()
            buf = self._out.copy()
        state_part = buf[: self._n_state_part]
        if not math.isfinite(state_part.dot(state_part)):  # the screen of _check_finite
            self._check_finite(buf, x)
        return buf

    def _check_finite(self, buf: np.ndarray, x: Any) -> None:
        """Raise the error naming the rows when f0, A, B or G (the state part of ``buf``) is not finite.

        The screen is ``v · v`` (one BLAS dot product, no temporary array): it is NaN or infinite whenever
        an entry is, since NaN and infinity propagate through the products and the sum and the terms are
        not negative (no ``inf - inf``, so no invalid-operation warning either).  A finite vector reaches
        infinity only by overflow (entries beyond ~1.3e154; numpy then warns of the overflow), so the exact
        elementwise test decides when the screen is not finite.
        """
        state_part = buf[: self._n_state_part]
        if not math.isfinite(state_part.dot(state_part)) and not np.isfinite(state_part).all():
            raise self._non_finite_error(buf, np.asarray(x, dtype=float), "")

    def _non_finite_error(self, packed: np.ndarray, x: np.ndarray, where: str) -> LinearizationError:
        """Name the matrices and rows (state equations / outputs) that evaluated to NaN or infinity."""
        m = self.model
        rows = {"f0": m.states.names, "A": m.states.names, "B": m.states.names, "G": m.states.names}
        rows.update({"h": m.outputs.names, "C": m.outputs.names, "D": m.outputs.names, "E": m.states.names})
        found = []
        for key, mat in zip(self._keys[:4], _unpack(packed, self._layout[:4]), strict=True):
            bad = ~np.isfinite(mat)
            if bad.any():
                names = [rows[key][i] for i in np.flatnonzero(bad.any(axis=1))]
                found.append(f"{key} (rows {', '.join(names)})")
        point = ", ".join(f"{n}={v:.6g}" for n, v in zip(m.states.names, x, strict=True))
        return LinearizationError(
            f"{m.name}: the model evaluated to NaN or infinity{where} in {'; '.join(found)}; point: {point}"
        )

    def _check_E(self, E: np.ndarray, x: np.ndarray) -> None:
        if np.isfinite(E).all():
            import scipy.linalg.lapack as _lapack  # noqa: PLC0415 - lazy: scipy.linalg is slow to import

            s, info = _lapack.dgesdd(E, compute_uv=0)[1::2]  # numpy's SVD driver, minus its overhead
            if info != 0:  # pragma: no cover - divide-and-conquer failure: take numpy's path
                s = np.linalg.svd(E, compute_uv=False)
        else:
            s = np.array([1.0, 0.0])
        if s.size and s[-1] <= SINGULAR_E_RTOL * max(s[0], 1e-300):
            raise self._singular_error(E, x)

    def _singular_error(self, E: np.ndarray, x: np.ndarray) -> LinearizationError:
        names = self.model.states.names
        if np.all(np.isfinite(E)):
            U, s, Vt = np.linalg.svd(E)
            v, w = np.abs(Vt[-1]), np.abs(U[:, -1])
            states = [names[i] for i in np.flatnonzero(v > 0.1 * v.max())]
            eqs = [self.model.equation_names[i] for i in np.flatnonzero(w > 0.1 * w.max())]
            detail = f"smallest singular value {s[-1]:.3g} of {s[0]:.3g}"
        else:
            bad = np.argwhere(~np.isfinite(E))
            states = sorted({names[j] for _, j in bad})
            eqs = sorted({self.model.equation_names[i] for i, _ in bad})
            detail = "non-finite entries"
        point = ", ".join(f"{n}={v:.6g}" for n, v in zip(names, np.asarray(x, dtype=float), strict=True))
        return LinearizationError(
            f"{self.model.name}: the mass matrix E = dF/d(xdot) is singular at the point ({detail}); "
            f"the derivatives of state(s) {', '.join(states)} cannot be resolved from equation(s) "
            f"{', '.join(eqs)}; point: {point}"
        )

    def mapped(self, n: int) -> ca.Function:
        """The compiled Jacobian function mapped over ``n`` points (threads; the last 8 sizes are kept).

        :meth:`batch` does not use it: building a map costs CasADi ~25-50 µs per point of its size, so a
        batch runs as calls of maps over powers of two up to :data:`BATCH_CHUNK` points, built once.
        """
        fun = self._maps.get(n)
        if fun is None:
            fun = self.function.map(n, "thread", _threads())
            maps = self._maps if len(self._maps) < 8 else {}
            self._maps = {**maps, n: fun}  # replaced, never mutated in place: readers need no lock
        return fun

    def _chunk_map(self, n: int) -> ca.Function:
        """The function mapped over ``n`` points (a power of two up to :data:`BATCH_CHUNK`), built once."""
        fun = self._chunk_maps.get(n)
        if fun is None:
            fun = self.function.map(n, "thread", min(n, _threads())) if n > 1 else self.function
            self._chunk_maps = {**self._chunk_maps, n: fun}  # at most log2(BATCH_CHUNK) + 1 entries
        return fun

    def _vectorizer(self) -> VectorizedFunction | None:
        """The packed function as a :class:`VectorizedFunction` (built once), or None when it is not
        vectorizable (an instruction numpy does not run; then :meth:`_run_batch` uses maps)."""
        vec = self._vectorized
        if vec is None and self._vectorize:
            with self._lock:
                vec = self._vectorized
                if vec is None and self._vectorize:
                    try:
                        vec = self._vectorized = VectorizedFunction(self.function)
                    except NotVectorizable:
                        self._vectorize = False
        return vec

    def _run_batch(self, args: list[np.ndarray], N: int) -> np.ndarray:
        """``(N, size)`` packed rows at ``N`` points given C-contiguous ``(N, k)`` argument arrays.

        From :data:`VECTORIZE_MIN` points on (interpreted linearizers), the packed function's instructions
        run as numpy operations over all points (:class:`~flightsym.vectorized.VectorizedFunction`: the
        virtual machine's arithmetic in its order, bitwise equal for ``+ - * /``, ``sqrt`` and the other
        correctly rounded operations; the rows are a transposed view).  Otherwise the points go through
        maps over ``BATCH_CHUNK`` points, then powers of two for the rest (the binary digits of the
        remainder): every point is one evaluation of the same function, bit for bit what a single map
        over all ``N`` gives, without building a map per batch size.
        """
        if N >= VECTORIZE_MIN:
            vec = self._vectorizer()
            if vec is not None:
                return vec(*args)[0].T
        res = np.empty((N, self._size))
        start = 0
        while start < N:
            n = min(BATCH_CHUNK, 1 << ((N - start).bit_length() - 1))
            stop = start + n
            _buf, trigger = bind_buffers(self._chunk_map(n), [a[start:stop] for a in args], [res[start:stop]])
            trigger()
            start = stop
        return res

    def batch(
        self, xs: np.ndarray, us: np.ndarray, nus: np.ndarray, p: np.ndarray, ts: np.ndarray
    ) -> dict[str, np.ndarray]:
        """Raw matrices at ``N`` points (arrays ``(N, n)``; ``p`` one set ``(np,)``); results ``(N, ...)``.

        For implicit models a singular ``E`` at any point raises :class:`LinearizationError` naming the
        sample index and the states.
        """
        xs = np.asarray(xs, dtype=float)
        N = xs.shape[0]
        # CasADi matrices are column-major: an (n, N) argument is the C-ordered (N, n) array, so the
        # mapped function reads and writes numpy memory directly through a buffer (no DM conversion).
        args = [np.ascontiguousarray(np.asarray(a, dtype=float).reshape(N, -1)) for a in (xs, us, nus)]
        args.append(np.ascontiguousarray(np.broadcast_to(np.asarray(p, dtype=float), (N, len(p)))))
        args.append(np.ascontiguousarray(np.asarray(ts, dtype=float).reshape(N, 1)))
        res_arr = self._batch_packed(args, N, xs)
        out = res_arr.T
        res = dict(zip(self._keys, _unpack(out, self._layout), strict=True))
        res["f0"], res["h"] = res["f0"][..., 0], res["h"][..., 0]
        if self.model.implicit:
            E = res["E"]
            finite = np.all(np.isfinite(E), axis=(1, 2))
            bad = _singular_samples(E, finite)
            if bad.size:
                err = self._singular_error(E[bad[0]], xs[bad[0]])
                raise LinearizationError(f"at sample {int(bad[0])} (of {bad.size} singular): {err}")
        return res

    def _batch_packed(self, args: list[np.ndarray], N: int, xs: np.ndarray) -> np.ndarray:
        """The ``(N, size)`` packed rows of the mapped calls (row ``k``: point ``k``'s packed column);
        raises the error naming the first sample whose f0, A, B or G is not finite."""
        res_arr = self._run_batch(args, N)
        state_part = res_arr[:, : self._n_state_part]
        # a row sum is NaN or infinite when an entry is (or by overflow: those rows are tested exactly); as
        # a product with ones (BLAS): ~5x faster than ``sum(axis=1)`` over 10 000 rows of the F-16's ~300
        with np.errstate(over="ignore", invalid="ignore"):
            suspect = np.flatnonzero(~np.isfinite(state_part @ np.ones(state_part.shape[1])))
        if suspect.size:
            bad = suspect[~np.isfinite(state_part[suspect]).all(axis=1)]
            if bad.size:
                k = int(bad[0])
                raise self._non_finite_error(res_arr[k], xs[k], f" at sample {k} (of {bad.size})")
        return res_arr

    def __call__(self, point: Any) -> LinearModel:
        """The :class:`LinearModel` at ``point`` (see :func:`as_operating_point`).

        A point given as values (a mapping) is validated like :func:`as_operating_point` does, but f and h
        are not evaluated separately: the compiled Jacobian function returns them (``f0``, ``h``) and the
        attached :class:`OperatingPoint` is built from those.
        """
        op = point
        if type(op) is TrimResult:
            op = op.operating_point
        elif type(op) is not OperatingPoint and not isinstance(op, Mapping):
            op = getattr(op, "operating_point", op)  # another result (deeper nesting: _point_or_values)
        if (
            type(op) is OperatingPoint
            and not self._q_idx
            and (op.model_name, op.x.shape, op.u.shape, op.nu.shape, op.p.shape) == self._point_shapes
        ):  # the fast path: a point of this model, no quaternion reduction
            return self._linear_model(self._evaluate_arrays(op.x, op.u, op.nu, op.p, op.t), op)
        values = self._flat_values(op) if type(op) is dict else None
        op = values if values is not None else _point_or_values(self.model, point)
        if isinstance(op, OperatingPoint):
            raw = self.matrices(op.x, op.u, op.nu, op.p, op.t)
            return self._assemble(raw, op)
        x, u, nu, p, t = op
        if self._q_idx:
            raw = self.matrices(x, u, nu, p, t)
            op = OperatingPoint._trusted(
                self.model.name,
                x,
                u,
                nu,
                p,
                t,
                raw["f0"].copy(),
                raw["h"].copy(),
                self._point_names,
                self._units,
            )
            return self._assemble(raw, op)
        buf = self._evaluate_arrays(x, u, nu, p, t)
        buf.setflags(write=False)
        (f_a, f_b), (h_a, h_b) = self._f0_slice, self._h_slice
        op = OperatingPoint._trusted(
            self.model.name, x, u, nu, p, t, buf[f_a:f_b], buf[h_a:h_b], self._point_names, self._units
        )
        return self._linear_model(buf, op)

    def _flat_values(self, point: dict[str, Any]) -> tuple | None:
        """``(x, u, nu, p, t)`` of a flat mapping of plain numbers that :func:`_values` would accept, or
        ``None`` for anything else (which then takes the general path and its errors).

        The same numbers as the general path: every state, all inputs or none (zeros), all disturbances or
        none, parameter overrides of the defaults (checked by ``model.check_parameters`` when any is
        given, as ``model.parameter_vector`` does), a finite ``t``; Python floats and ints only (no
        booleans, strings or arrays; integers up to 2**53), all finite.
        """
        v = self._base.tolist()  # plain floats: item assignment into a list is cheaper than into an array
        counts = [0, 0, 0, 0]
        t = 0.0
        position = self._position
        for key, value in point.items():
            kind = type(value)
            if kind is int:
                if not -_EXACT_INT <= value <= _EXACT_INT:
                    return None
            elif kind is not float and kind is not np.float64:
                return None
            where = position.get(key)
            if where is None:
                if key != "t":
                    return None
                t = float(value)
                continue
            v[where[0]] = value
            counts[where[1]] += 1
        nx, nu, nd, _ = self._sizes
        if counts[0] != nx or counts[1] not in (0, nu) or counts[2] not in (0, nd) or not math.isfinite(t):
            return None
        arr = np.array(v, dtype=float)
        # Σ |v| 2⁻⁶⁰ is NaN or infinite exactly when a value is (finite terms are below 1.6e290: no overflow)
        if not math.isfinite(np.abs(arr).dot(self._screen_in)):
            return None
        a, b, c = nx, nx + nu, nx + nu + nd
        if counts[3]:
            self.model.check_parameters(arr[c:])
        arr.setflags(write=False)
        return arr[:a], arr[a:b], arr[b:c], arr[c:], t

    def _linear_model(self, buf: np.ndarray, op: OperatingPoint) -> LinearModel:
        """The :class:`LinearModel` of a packed column (no quaternion reduction): read-only views of it.

        Equal field by field to what :meth:`_assemble` builds from :meth:`matrices`, without re-validating
        what this linearizer guarantees (shapes, names, units: :meth:`LinearModel._trusted`).
        """
        buf.setflags(write=False)  # views of a read-only array are read-only (and cannot be made writable)
        fields = self._template.copy()
        for segment, cols, rows, parts in self._blocks:
            block = buf[segment].reshape(cols, rows).T
            for key, columns in parts:
                fields[key] = block[:, columns]
        if self.model.implicit:
            self._check_E(fields["E"], op.x)
        fields["f0"] = buf[self._f0_slice[0] : self._f0_slice[1]]
        fields["operating_point"] = op
        obj = object.__new__(LinearModel)
        obj.__dict__.update(fields)  # a frozen dataclass without slots: what object.__setattr__ would do
        return obj

    def _block(self, keys: tuple[str, ...]) -> tuple[slice, int, int, tuple[tuple[str, slice], ...]]:
        """``(segment, columns, rows, ((key, column slice), ...))`` of consecutive packed matrices ``keys``
        with the same number of rows (see :meth:`_linear_model`)."""
        layout = dict(zip(self._keys, self._layout, strict=True))
        start, rows, _ = layout[keys[0]]
        parts, col = [], 0
        for key in keys:
            off, r, c = layout[key]
            if r != rows or off != start + rows * col:
                raise AssertionError(f"packed matrices {keys} are not one block")  # pragma: no cover
            parts.append((key, slice(col, col + c)))
            col += c
        return slice(start, start + rows * col), col, rows, tuple(parts)

    def _linear_models(self, rows: np.ndarray, ops: Sequence[OperatingPoint]) -> list[LinearModel]:
        """:meth:`_linear_model` of every row of a batch (row ``i``: the packed column at ``ops[i]``).

        Each matrix is indexed out of one ``(N, rows, columns)`` view of the batch per matrix: the same
        memory layout as :meth:`_linear_model`'s views of a single row, a few numpy calls per point fewer.
        """
        rows.setflags(write=False)
        N = rows.shape[0]
        stacks: list[tuple[str, np.ndarray]] = []
        for segment, cols, nrows, parts in self._blocks:
            block = rows[:, segment].reshape(N, cols, nrows).transpose(0, 2, 1)
            stacks.extend((key, block[:, :, columns]) for key, columns in parts)
        f0s = rows[:, self._f0_slice[0] : self._f0_slice[1]]
        out = []
        for i, op in enumerate(ops):
            fields = self._template.copy()
            for key, stack in stacks:
                fields[key] = stack[i]
            fields["f0"] = f0s[i]
            fields["operating_point"] = op
            obj = object.__new__(LinearModel)
            obj.__dict__.update(fields)
            out.append(obj)
        return out

    def _at_rest(self, f0: np.ndarray) -> bool:
        """Whether ``|f0| <= EQUILIBRIUM_TOL`` for every state that is not ignorable (not NaN)."""
        values = f0.tolist()
        for i in self._relevant:
            if not abs(values[i]) <= EQUILIBRIUM_TOL:
                return False
        return True

    def _assemble(self, raw: Mapping[str, np.ndarray], op: OperatingPoint) -> LinearModel:
        m = self.model
        A, B, G, C, D, f0 = raw["A"], raw["B"], raw["G"], raw["C"], raw["D"], raw["f0"]
        As, Bs = self.A_structure, self.B_structure
        if self._q_idx:
            T, P = self.reduction(op.x)
            A, B, G, C, f0 = P @ A @ T, P @ B, P @ G, C @ T, P @ f0
            As, Bs = self._reduced_structures
            A = np.where(As, A, 0.0)
        else:
            T = P = self._eye
        return LinearModel._trusted(
            self._ignorable,
            model_name=m.name,
            A=A,
            B=B,
            G=G,
            C=C,
            D=D,
            f0=f0,
            E=raw.get("E"),
            operating_point=op,
            A_structure=As,
            B_structure=Bs,
            T=T,
            P=P,
            **self._static,
        )

    @property
    def _reduced_structure(self) -> tuple[np.ndarray, np.ndarray]:
        T, P = self.reduction(np.full(self.model.n_states, 0.5))  # generic point: structural pattern of T, P
        Tn, Pn = (np.abs(T) > 0).astype(int), (np.abs(P) > 0).astype(int)
        return (
            _sealed((Pn @ self.A_structure.astype(int) @ Tn) > 0),
            _sealed((Pn @ self.B_structure.astype(int)) > 0),
        )


#: Compiled linearizers of plain ``flightsym.linearize`` calls, keyed by the model's fingerprint, the
#: quaternion reduction and ``jit`` (32 entries, least recently used evicted).
LINEARIZERS: CompiledCache[Linearizer] = CompiledCache("linearizers", maxsize=32)


def cached_linearizer(model: Model, *, reduce_quaternions: bool = True, jit: bool = False) -> Linearizer:
    """The :class:`Linearizer` of ``model`` (built once, then taken from :data:`LINEARIZERS`)."""
    if not isinstance(model, Model):
        raise SpecificationError(
            f"linearize needs a flightsym Model or Linearizer, got {type(model).__name__}"
        )
    key = (bool(reduce_quaternions), bool(jit))
    return LINEARIZERS.get(
        model, key, lambda: Linearizer(model, reduce_quaternions=reduce_quaternions, jit=jit)
    )


def linearize_many(
    model: Model | Linearizer, points: Sequence[Any], *, reduce_quaternions: bool = True
) -> list:
    """:class:`LinearModel` at each of ``points`` from one mapped, multi-threaded Jacobian call.

    ``points`` are operating points or trim results of ``model`` (e.g. from
    :func:`flightsym.trim.batch.trim_batch`); each linear model equals ``Linearizer(model)(point)``.
    """
    lin = (
        model
        if isinstance(model, Linearizer)
        else cached_linearizer(model, reduce_quaternions=reduce_quaternions)
    )
    shapes = lin._point_shapes
    ops: list[OperatingPoint] = []
    for pt in points:
        op = (
            pt
            if type(pt) is OperatingPoint or isinstance(pt, Mapping)
            else getattr(pt, "operating_point", pt)
        )
        if (
            type(op) is not OperatingPoint
            or (op.model_name, op.x.shape, op.u.shape, op.nu.shape, op.p.shape) != shapes
        ):  # anything else: the checks (and errors) of a single point
            op = _point_or_values(lin.model, pt)
            if not isinstance(op, OperatingPoint):
                raise SpecificationError(
                    "linearize_many takes operating points or trim results (not value mappings)"
                )
        ops.append(op)
    if not ops:
        return []
    N = len(ops)
    ps = np.array([op.p for op in ops]).reshape(N, -1)
    if not (ps == ps[0]).all():  # as numpy.array_equal of every point's p with the first's
        raise SpecificationError("linearize_many: every point must have the same parameter values")
    xs, us, nus = (np.array([getattr(op, a) for op in ops]).reshape(N, -1) for a in ("x", "u", "nu"))
    ts = np.array([op.t for op in ops], dtype=float)
    if lin._q_idx or lin.model.implicit:  # per-point reduction / the batch's check of E: raw matrices
        raw = lin.batch(xs, us, nus, ops[0].p, ts)
        return [lin._assemble({k: v[i] for k, v in raw.items()}, op) for i, op in enumerate(ops)]
    # row i of the mapped call's output is point i's packed column: each model is read-only views of it
    p = np.ascontiguousarray(np.broadcast_to(ops[0].p, ps.shape))  # the first point's, as Linearizer.batch
    rows = lin._batch_packed([xs, us, nus, p, ts.reshape(N, 1)], N, xs)
    return lin._linear_models(rows, ops)
