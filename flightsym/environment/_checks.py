"""Boundary checks shared by the environment modules.

Checks apply to numeric input only: a CasADi symbol has no value to check, so it passes through.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym.errors import NonFiniteInputError, OutOfRangeError, ShapeError

__all__ = ["check_finite", "check_positive", "check_nonnegative", "vector3"]


def check_finite(name: str, value: Any) -> None:
    """Raise :class:`NonFiniteInputError` if numeric ``value`` holds a NaN or an infinity."""
    if B.is_symbolic(value):
        return
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise NonFiniteInputError(f"{name} must be finite, got {_show(arr[~np.isfinite(arr)])}")


def check_positive(name: str, value: Any, unit: str = "") -> None:
    """Raise if numeric ``value`` is not finite or not strictly positive."""
    if B.is_symbolic(value):
        return
    check_finite(name, value)
    arr = np.asarray(value, dtype=float)
    if np.any(arr <= 0):
        raise OutOfRangeError(f"{name} must be > 0{_u(unit)}, got {_show(arr[arr <= 0])}")


def check_nonnegative(name: str, value: Any, unit: str = "") -> None:
    """Raise if numeric ``value`` is not finite or negative."""
    if B.is_symbolic(value):
        return
    check_finite(name, value)
    arr = np.asarray(value, dtype=float)
    if np.any(arr < 0):
        raise OutOfRangeError(f"{name} must be >= 0{_u(unit)}, got {_show(arr[arr < 0])}")


def _u(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def _show(bad: np.ndarray) -> str:
    flat = np.ravel(bad)
    text = ", ".join(f"{v:g}" for v in flat[:3])
    return text + (f" ... ({flat.size} values)" if flat.size > 3 else "")


def vector3(name: str, value: Any) -> list:
    """Components of a 3-vector, raising :class:`ShapeError` (naming ``name``) on a wrong shape."""
    check_finite(name, value)
    try:
        return B.components(value, 3)
    except ValueError as exc:
        raise ShapeError(f"{name} must be a 3-vector (numpy (..., 3) or CasADi 3x1): {exc}") from None
