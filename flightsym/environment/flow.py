"""Similarity parameters of the flow and the flow-regime classification (reference chapter section 2.7.2).

* Mach number ``M = v / a``; Reynolds number ``Re = rho v l / mu`` (section 2.7.2); Knudsen number
  ``Kn = lambda_bar / l`` (section 2.7.2); dynamic pressure ``q = rho v^2 / 2``.
* Knudsen regimes, with the chapter's thresholds (section 2.7.2): continuum for Kn < 0.01, transition for
  0.01 <= Kn < 10, free-molecular for Kn >= 10 (the chapter writes both boundaries as inclusive; here each
  boundary value belongs to the rarer regime). With ``include_slip=True`` the chapter's transition band is
  split at Kn = 0.1 into slip flow (0.01 <= Kn < 0.1) and transition (0.1 <= Kn < 10), the common
  four-regime scheme (e.g. Schaaf and Chambre, *Flow of Rarefied Gases*, Princeton, 1961).
* Mach regimes: the chapter gives no thresholds, so the customary ones of Anderson (*Fundamentals of
  Aerodynamics*, section 1.10) are used: subsonic M < 0.8, transonic 0.8 <= M < 1.2, supersonic
  1.2 <= M < 5, hypersonic M >= 5.

The similarity parameters work on numbers, numpy arrays and CasADi expressions in any consistent unit
system; the classifications are numeric only (they return names) and accept scalars or arrays.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym import _validate as chk
from flightsym.errors import ModelDefinitionError

__all__ = [
    "KNUDSEN_BOUNDS",
    "KNUDSEN_BOUNDS_WITH_SLIP",
    "MACH_BOUNDS",
    "mach",
    "reynolds",
    "knudsen",
    "dynamic_pressure",
    "knudsen_regime",
    "mach_regime",
]

KNUDSEN_BOUNDS: tuple[float, ...] = (0.01, 10.0)
"""Knudsen-number boundaries of the chapter's regimes (continuum | transition | free-molecular)."""
KNUDSEN_BOUNDS_WITH_SLIP: tuple[float, ...] = (0.01, 0.1, 10.0)
"""Boundaries of the four-regime scheme (continuum | slip | transition | free-molecular)."""
MACH_BOUNDS: tuple[float, ...] = (0.8, 1.2, 5.0)
"""Mach-number boundaries (subsonic | transonic | supersonic | hypersonic)."""

_KNUDSEN_NAMES = ("continuum", "transition", "free-molecular")
_KNUDSEN_NAMES_WITH_SLIP = ("continuum", "slip", "transition", "free-molecular")
_MACH_NAMES = ("subsonic", "transonic", "supersonic", "hypersonic")


def mach(V: Any, a: Any) -> Any:
    """Mach number ``V / a`` [-].

    Parameters
    ----------
    V : airspeed [length/s], >= 0
    a : speed of sound [length/s], > 0
    """
    chk.nonnegative("V", V, "length/s")
    chk.positive("a", a, "length/s")
    return B.as_array(V) / a


def reynolds(rho: Any, V: Any, L: Any, mu: Any) -> Any:
    """Reynolds number ``rho V L / mu`` [-] (section 2.7.2).

    Parameters
    ----------
    rho : density [mass/length^3], >= 0
    V : airspeed [length/s], >= 0
    L : characteristic length [length], > 0
    mu : dynamic viscosity [mass/(length s)], > 0
    """
    chk.nonnegative("rho", rho, "mass/length^3")
    chk.nonnegative("V", V, "length/s")
    chk.positive("L", L, "length")
    chk.positive("mu", mu, "mass/(length s)")
    return B.as_array(rho) * V * L / mu


def knudsen(mean_free_path: Any, L: Any) -> Any:
    """Knudsen number ``mean_free_path / L`` [-] (section 2.7.2).

    Parameters
    ----------
    mean_free_path : mean free path of the gas molecules [length], > 0
    L : characteristic length [length], > 0
    """
    chk.positive("mean_free_path", mean_free_path, "length")
    chk.positive("L", L, "length")
    return B.as_array(mean_free_path) / L


def dynamic_pressure(rho: Any, V: Any) -> Any:
    """Dynamic pressure ``rho V^2 / 2`` [mass/(length s^2)].

    Parameters
    ----------
    rho : density [mass/length^3], >= 0
    V : airspeed [length/s] (its sign does not matter)
    """
    chk.nonnegative("rho", rho, "mass/length^3")
    chk.finite("V", V)
    return 0.5 * B.as_array(rho) * V * V


def _classify(name: str, value: Any, bounds: Sequence[float], names: Sequence[str]) -> Any:
    if B.is_symbolic(value):
        raise ModelDefinitionError(
            f"{name}: the regime classification is numeric only and cannot take a CasADi expression"
        )
    chk.nonnegative(name, value)
    b = np.asarray(bounds, dtype=float)
    if b.ndim != 1 or b.size != len(names) - 1 or np.any(np.diff(b) <= 0) or np.any(b <= 0):
        raise ModelDefinitionError(
            f"{name} regime bounds must be {len(names) - 1} increasing positive numbers, got {tuple(bounds)}"
        )
    idx = np.searchsorted(b, np.asarray(value, dtype=float), side="right")
    labels = np.asarray(names, dtype=object)[idx]
    return str(labels) if np.ndim(labels) == 0 else labels


def knudsen_regime(kn: Any, *, include_slip: bool = False, bounds: Sequence[float] | None = None) -> Any:
    """Flow regime by Knudsen number (section 2.7.2).

    Parameters
    ----------
    kn : Knudsen number [-], >= 0 (a number or a numpy array)
    include_slip : bool, optional
        False (default): the chapter's three regimes ``"continuum"``, ``"transition"``,
        ``"free-molecular"``. True: four regimes, with ``"slip"`` for 0.01 <= Kn < 0.1.
    bounds : sequence of float, optional
        Override the boundaries (2 increasing values, or 3 with ``include_slip``); a value equal to a
        boundary belongs to the higher regime.

    Returns
    -------
    str for scalar input, else a numpy object array of names with the shape of ``kn``.
    """
    names = _KNUDSEN_NAMES_WITH_SLIP if include_slip else _KNUDSEN_NAMES
    if bounds is None:
        bounds = KNUDSEN_BOUNDS_WITH_SLIP if include_slip else KNUDSEN_BOUNDS
    return _classify("Knudsen number kn", kn, bounds, names)


def mach_regime(M: Any, *, bounds: Sequence[float] | None = None) -> Any:
    """Compressibility regime by Mach number: ``"subsonic"``, ``"transonic"``, ``"supersonic"`` or
    ``"hypersonic"`` (boundaries :data:`MACH_BOUNDS` unless ``bounds`` gives 3 increasing values).

    Returns a str for scalar input, else a numpy object array of names with the shape of ``M``.
    """
    return _classify("Mach number M", M, MACH_BOUNDS if bounds is None else bounds, _MACH_NAMES)
