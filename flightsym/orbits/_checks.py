"""Boundary checks shared by the orbit building blocks.

Checks apply to numeric input only: a CasADi symbol has no value to check, so it passes through (its shape is
still checked).  Every message names the offending item and what was expected.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym.errors import NonFiniteInputError, OutOfRangeError, ShapeError

__all__ = [
    "show",
    "finite",
    "positive",
    "nonnegative",
    "vector3",
    "nonzero_vector3",
    "numeric",
    "eccentricity",
]


def show(bad: Any) -> str:
    """Short text listing of (at most three of) the offending values."""
    flat = np.ravel(np.asarray(bad, dtype=float))
    text = ", ".join(f"{v:.17g}" for v in flat[:3])
    return text + (f" ... ({flat.size} values)" if flat.size > 3 else "")


def finite(name: str, value: Any) -> Any:
    """Return ``value`` (as a float array when numeric); raise if it holds NaN or inf."""
    if B.is_symbolic(value):
        return value
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise NonFiniteInputError(f"{name} must be a real number or array of real numbers: {exc}") from None
    if not np.all(np.isfinite(arr)):
        raise NonFiniteInputError(f"{name} must be finite, got {show(arr[~np.isfinite(arr)])}")
    return arr


def positive(name: str, value: Any, unit: str = "") -> Any:
    """Return ``value``; raise if a numeric value is not finite or not strictly positive."""
    arr = finite(name, value)
    if not B.is_symbolic(arr) and np.any(arr <= 0):
        raise OutOfRangeError(f"{name} must be > 0{_u(unit)}, got {show(arr[arr <= 0])}")
    return arr


def nonnegative(name: str, value: Any, unit: str = "") -> Any:
    """Return ``value``; raise if a numeric value is not finite or negative."""
    arr = finite(name, value)
    if not B.is_symbolic(arr) and np.any(arr < 0):
        raise OutOfRangeError(f"{name} must be >= 0{_u(unit)}, got {show(arr[arr < 0])}")
    return arr


def eccentricity(name: str, value: Any, *, below_one: bool = False, above_one: bool = False) -> Any:
    """Return eccentricity ``value``; raise if negative, non-finite or outside the requested conic range."""
    arr = nonnegative(name, value)
    if B.is_symbolic(arr):
        return arr
    if below_one and np.any(arr >= 1):
        raise OutOfRangeError(f"{name} must be in [0, 1) (an ellipse), got {show(arr[arr >= 1])}")
    if above_one and np.any(arr <= 1):
        raise OutOfRangeError(f"{name} must be > 1 (a hyperbola), got {show(arr[arr <= 1])}")
    return arr


def vector3(name: str, value: Any) -> Any:
    """Return a 3-vector (numpy ``(..., 3)`` or CasADi 3x1); raise :class:`ShapeError` naming ``name``."""
    if B.is_symbolic(value):
        if value.shape == (1, 3):
            return value.T
        if value.shape != (3, 1):
            raise ShapeError(f"{name} must be a 3-vector (CasADi 3x1), got shape {value.shape}")
        return value
    arr = finite(name, value)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ShapeError(f"{name} must be a 3-vector of shape (..., 3), got shape {arr.shape}")
    return arr


def nonzero_vector3(name: str, value: Any) -> Any:
    """Like :func:`vector3`, and also raise :class:`OutOfRangeError` for a zero-length numeric vector."""
    arr = vector3(name, value)
    if not B.is_symbolic(arr):
        zero = np.linalg.norm(arr, axis=-1) == 0
        if np.any(zero):
            where = "" if arr.ndim == 1 else f" at batch index {tuple(int(k) for k in np.argwhere(zero)[0])}"
            raise OutOfRangeError(f"{name} must be a nonzero vector, got a zero vector{where}")
    return arr


def numeric(name: str, value: Any) -> np.ndarray:
    """Return a finite float array; raise ``TypeError`` for CasADi input (numeric-only algorithms)."""
    if B.is_symbolic(value):
        raise TypeError(
            f"{name}: this function is numeric-only (an iterative solver); got a CasADi expression. "
            "Evaluate it numerically or use the closed-form building blocks."
        )
    return finite(name, value)


def _u(unit: str) -> str:
    return f" [{unit}]" if unit else ""
