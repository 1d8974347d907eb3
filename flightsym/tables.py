"""Gridded lookup tables in any number of variables, evaluated through CasADi interpolants.

A :class:`Table` holds breakpoints (one strictly increasing 1-D array per axis) and values on the full
grid, and evaluates as ``table(x1, x2, ...)`` on numbers, numpy arrays (broadcast against each other,
result of the broadcast shape) or CasADi SX/MX expressions (result 1 x 1).  Aerodynamic coefficients tabulated
against angle of attack, Mach number or control deflection (reference chapter section 2.7.2, eq. 2.123)
are the main use.

Methods
-------
``"linear"``
    Multilinear interpolation (CasADi ``interpolant(..., "linear")``).  Continuous, piecewise linear; its
    derivative at a breakpoint is the one-sided slope CasADi picks (the slope of the cell on the upper side
    for interior breakpoints, of the boundary cell at the ends).
``"bspline"``
    Smooth tensor-product B-spline through the data (CasADi ``interpolant(..., "bspline")``), of degree
    ``min(3, n - 1)`` along an axis with ``n`` breakpoints.

Extrapolation (inputs outside ``[breakpoints[0], breakpoints[-1]]`` on some axis)
-------------------------------------------------------------------------------
``"linear"``
    Linear continuation: for ``"linear"`` the edge cells' multilinear formula continued (as CasADi and
    ``scipy.interpolate.RegularGridInterpolator(fill_value=None)`` do); for ``"bspline"`` the first-order
    Taylor expansion about the nearest point of the domain, which keeps value and gradient continuous.
``"clamp"``
    The inputs are clipped to the domain first (the value is held constant outside).
``"error"``
    Numeric input outside the domain raises :class:`~flightsym.errors.OutOfRangeError` naming the table, the
    axis and the value.  A symbolic expression cannot be range-checked when the graph is built, so for
    SX/MX input the table evaluates as ``"clamp"`` (it never returns values beyond the data); check a numeric
    result (a trim point, a simulated trajectory) with :meth:`Table.check_in_range`.

Units are whatever the data carry; the table itself holds no constants.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from flightsym import _backend as B
from flightsym.errors import (
    ModelDefinitionError,
    NonFiniteInputError,
    OutOfRangeError,
    ShapeError,
    TableDataError,
)

__all__ = ["Table", "METHODS", "EXTRAPOLATIONS"]

#: Interpolation methods accepted by :meth:`Table.from_grid`.
METHODS = ("linear", "bspline")
#: Extrapolation modes accepted by :meth:`Table.from_grid`.
EXTRAPOLATIONS = ("linear", "clamp", "error")


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.flags.writeable = False
    return a


def _function_name(name: str) -> str:
    """A valid CasADi Function name derived from the table name."""
    return "table_" + re.sub(r"[^0-9A-Za-z_]", "_", name)


@dataclass(frozen=True, eq=False)
class Table:
    """An immutable N-D lookup table; build it with :meth:`Table.from_grid`.

    Attributes
    ----------
    name : str
        Name used in error messages and in the CasADi function name.
    breakpoints : tuple of ndarray
        One strictly increasing, read-only 1-D array per axis.
    values : ndarray
        Read-only values of shape ``tuple(len(b) for b in breakpoints)``; ``values[i, j, ...]`` is the
        value at ``(breakpoints[0][i], breakpoints[1][j], ...)``.
    method : str
        ``"linear"`` or ``"bspline"``.
    extrapolation : str
        ``"linear"``, ``"clamp"`` or ``"error"``.
    axis_names : tuple of str
        Names of the table inputs (used in error messages), ``("x1", "x2", ...)`` unless given.
    """

    name: str
    breakpoints: tuple[np.ndarray, ...]
    values: np.ndarray
    method: str
    extrapolation: str
    axis_names: tuple[str, ...]
    _function: ca.Function = field(init=False, repr=False, compare=False)

    @classmethod
    def from_grid(
        cls,
        breakpoints: Sequence[Any],
        values: Any,
        *,
        method: str = "linear",
        extrapolation: str = "linear",
        name: str = "table",
        axis_names: Sequence[str] | None = None,
    ) -> Table:
        """Build a table from breakpoints and gridded values.

        Parameters
        ----------
        breakpoints : sequence of 1-D array_like
            One strictly increasing, finite array of at least 2 points per input variable.
        values : array_like
            Finite values of shape ``(len(breakpoints[0]), len(breakpoints[1]), ...)`` (a 1-D array for a
            1-D table).
        method : {"linear", "bspline"}
            Interpolation method (see the module docstring).
        extrapolation : {"linear", "clamp", "error"}
            Behaviour outside the breakpoint range (see the module docstring).
        name : str
            Table name for messages.
        axis_names : sequence of str, optional
            Input names for messages, e.g. ``("alpha", "mach")``.

        Returns
        -------
        Table

        Raises
        ------
        TableDataError
            Non-monotonic, non-finite or too short breakpoints, values of the wrong shape or non-finite
            values; the message names the table and the axis.
        ModelDefinitionError
            Unknown ``method`` or ``extrapolation``, or ``axis_names`` of the wrong length.
        """
        if isinstance(breakpoints, np.ndarray) and breakpoints.ndim == 1:
            breakpoints = [breakpoints]
        return cls(
            name=str(name),
            breakpoints=tuple(breakpoints),
            values=values,
            method=method,
            extrapolation=extrapolation,
            axis_names=tuple(axis_names) if axis_names is not None else (),
        )

    def __post_init__(self) -> None:
        name = self.name
        if self.method not in METHODS:
            raise ModelDefinitionError(
                f"table {name!r}: unknown method {self.method!r}; expected one of {METHODS}"
            )
        if self.extrapolation not in EXTRAPOLATIONS:
            raise ModelDefinitionError(
                f"table {name!r}: unknown extrapolation {self.extrapolation!r}; "
                f"expected one of {EXTRAPOLATIONS}"
            )
        if len(self.breakpoints) == 0:
            raise TableDataError(f"table {name!r}: at least one breakpoint axis is required")
        bps = []
        for i, bp in enumerate(self.breakpoints):
            try:
                arr = np.asarray(bp, dtype=float)
            except (TypeError, ValueError) as exc:
                raise TableDataError(
                    f"table {name!r}, axis {i}: breakpoints are not numeric ({exc})"
                ) from None
            if arr.ndim != 1:
                raise TableDataError(
                    f"table {name!r}, axis {i}: breakpoints must be 1-D, got shape {arr.shape}"
                )
            if arr.size < 2:
                raise TableDataError(
                    f"table {name!r}, axis {i}: at least 2 breakpoints are required, got {arr.size}"
                )
            if not np.all(np.isfinite(arr)):
                raise TableDataError(f"table {name!r}, axis {i}: breakpoints must be finite")
            if not np.all(np.diff(arr) > 0):
                k = int(np.argmax(~(np.diff(arr) > 0)))
                raise TableDataError(
                    f"table {name!r}, axis {i}: breakpoints must be strictly increasing; "
                    f"entry {k + 1} ({arr[k + 1]!r}) does not exceed entry {k} ({arr[k]!r})"
                )
            bps.append(_readonly(arr))
        ndim = len(bps)
        expected = tuple(b.size for b in bps)
        try:
            vals = np.asarray(self.values, dtype=float)
        except (TypeError, ValueError) as exc:
            raise TableDataError(f"table {name!r}: values are not numeric ({exc})") from None
        if vals.shape != expected:
            axis = next(
                (i for i in range(min(vals.ndim, ndim)) if vals.shape[i] != expected[i]), min(vals.ndim, ndim)
            )
            raise TableDataError(
                f"table {name!r}: values have shape {vals.shape}, expected {expected} "
                f"(the breakpoint lengths); first mismatch at axis {axis}"
            )
        if not np.all(np.isfinite(vals)):
            idx = tuple(int(k) for k in np.argwhere(~np.isfinite(vals))[0])
            raise TableDataError(f"table {name!r}: values must be finite; non-finite entry at index {idx}")
        axis_names = self.axis_names or tuple(f"x{i + 1}" for i in range(ndim))
        if len(axis_names) != ndim:
            raise ModelDefinitionError(
                f"table {name!r}: {len(axis_names)} axis names given for {ndim} breakpoint axes"
            )
        object.__setattr__(self, "breakpoints", tuple(bps))
        object.__setattr__(self, "values", _readonly(vals))
        object.__setattr__(self, "axis_names", tuple(str(a) for a in axis_names))
        object.__setattr__(self, "_function", self._build_function())

    # ------------------------------------------------------------------------------------------ internals

    def _build_function(self) -> ca.Function:
        grid = [list(b) for b in self.breakpoints]
        flat = self.values.ravel(order="F")  # CasADi: first axis varies fastest
        fname = _function_name(self.name)
        if self.method == "linear":
            raw = ca.interpolant(fname + "_raw", "linear", grid, flat)
        else:
            degree = [min(3, len(b) - 1) for b in grid]
            raw = ca.interpolant(fname + "_raw", "bspline", grid, flat, {"degree": degree})
        n = self.ndim
        x = ca.SX.sym("x", n)
        lo = ca.DM([b[0] for b in grid])
        hi = ca.DM([b[-1] for b in grid])
        x_clamped = ca.fmin(ca.fmax(x, lo), hi)
        if self.extrapolation == "linear" and self.method == "linear":
            out = raw(x)
        elif self.extrapolation == "linear":
            z = ca.SX.sym("z", n)
            value_and_gradient = ca.Function(fname + "_vg", [z], [raw(z), ca.jacobian(raw(z), z)])
            value, gradient = value_and_gradient(x_clamped)
            out = value + ca.mtimes(gradient, x - x_clamped)
        else:  # "clamp", and "error" for symbolic input
            out = raw(x_clamped)
        return ca.Function(fname, [x], [out], ["x"], ["y"])

    # ----------------------------------------------------------------------------------------- public API

    @property
    def ndim(self) -> int:
        """Number of input variables."""
        return len(self.breakpoints)

    @property
    def domain(self) -> tuple[tuple[float, float], ...]:
        """``(lowest, highest)`` breakpoint per axis."""
        return tuple((float(b[0]), float(b[-1])) for b in self.breakpoints)

    @property
    def function(self) -> ca.Function:
        """The CasADi Function ``y = f(x)`` (``x`` an ``ndim`` vector) behind this table."""
        return self._function

    def check_in_range(self, *xs: Any) -> None:
        """Raise :class:`OutOfRangeError` if any numeric input lies outside the breakpoint range.

        Parameters
        ----------
        *xs : array_like
            One numeric value or array per axis (broadcast against each other).

        Raises
        ------
        OutOfRangeError
            Naming the table, the axis and the first offending value.
        """
        self._check_arity(xs)
        for i, x in enumerate(xs):
            arr = np.asarray(x, dtype=float)
            lo, hi = self.domain[i]
            bad = (arr < lo) | (arr > hi)
            if np.any(bad):
                value = float(arr[bad].ravel()[0]) if arr.ndim else float(arr)
                raise OutOfRangeError(
                    f"table {self.name!r}: input {self.axis_names[i]!r} (axis {i}) = {value!r} is outside "
                    f"the tabulated range [{lo!r}, {hi!r}] and extrapolation is 'error'"
                )

    def _check_arity(self, xs: tuple[Any, ...]) -> None:
        if len(xs) != self.ndim:
            raise ShapeError(
                f"table {self.name!r} takes {self.ndim} input(s) {self.axis_names}, got {len(xs)}"
            )

    def __call__(self, *xs: Any) -> Any:
        """Evaluate the table.

        Parameters
        ----------
        *xs : array_like or casadi.SX/MX
            One input per axis, in the order of :attr:`breakpoints`.

        Returns
        -------
        y : ndarray (the broadcast shape of the inputs) or casadi 1x1
        """
        self._check_arity(xs)
        if B.is_symbolic(*xs):
            return self._function(ca.vertcat(*xs))
        arrays = np.broadcast_arrays(*[np.asarray(x, dtype=float) for x in xs])
        for i, arr in enumerate(arrays):
            if not np.all(np.isfinite(arr)):
                raise NonFiniteInputError(
                    f"table {self.name!r}: input {self.axis_names[i]!r} (axis {i}) must be finite"
                )
        if self.extrapolation == "error":
            self.check_in_range(*arrays)
        shape = arrays[0].shape
        points = np.stack([a.ravel() for a in arrays], axis=0)  # ndim x N
        count = points.shape[1]
        if count == 0:
            return np.zeros(shape)
        f = self._function if count == 1 else self._function.map(count)
        out = np.array(f(points), dtype=float).reshape(count)
        return out.reshape(shape)

    def __repr__(self) -> str:
        sizes = "x".join(str(b.size) for b in self.breakpoints)
        return (
            f"Table(name={self.name!r}, axes={self.axis_names}, grid={sizes}, method={self.method!r}, "
            f"extrapolation={self.extrapolation!r})"
        )
