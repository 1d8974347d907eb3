"""Boundary validation shared by the sensor building blocks (numeric inputs only; symbols pass through)."""

from __future__ import annotations

from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym.errors import NonFiniteInputError, ShapeError, SpecificationError


def numeric(x: Any, name: str) -> Any:
    """``x`` unchanged if symbolic, else a finite float array (raises naming ``name``)."""
    if B.is_symbolic(x):
        return x
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{name} must be numeric, got {x!r}") from exc
    if not np.all(np.isfinite(arr)):
        raise NonFiniteInputError(f"{name} contains NaN or infinite values")
    return arr


def positive(x: Any, name: str, *, allow_zero: bool = False) -> Any:
    """A finite numeric value that is > 0 (or >= 0); symbols pass through unchecked."""
    arr = numeric(x, name)
    if B.is_symbolic(arr):
        return arr
    bad = np.any(arr < 0.0) if allow_zero else np.any(arr <= 0.0)
    if bad:
        expected = "non-negative" if allow_zero else "positive"
        raise SpecificationError(f"{name} must be {expected}, got {x!r}")
    return arr


def vector3(v: Any, name: str) -> Any:
    """A 3-vector: CasADi 3x1 (or 1x3) or numeric ``(..., 3)``; validated, returned unchanged in kind."""
    if B.is_symbolic(v):
        if tuple(v.shape) not in ((3, 1), (1, 3)):
            raise ShapeError(f"{name} must be a 3-vector, got a CasADi object of shape {v.shape}")
        return v if v.shape[1] == 1 else v.T
    if isinstance(v, (list, tuple)) and any(B.is_symbolic(c) for c in v):
        if len(v) != 3:
            raise ShapeError(f"{name} must have 3 components, got {len(v)}")
        return B.vector(list(v))
    arr = numeric(v, name)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ShapeError(f"{name} must have shape (..., 3), got shape {arr.shape}")
    return arr
