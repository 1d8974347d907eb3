"""Unit strings for the two unit systems models are written in.

The core equations are unit-consistent and carry no constants, so a model only needs to *label* its
signals; these tables keep the labels consistent.  Conversion constants are exact by definition
(NIST SP 811, appendix B): 1 ft = 0.3048 m, 1 lbm = 0.45359237 kg, g0 = 9.80665 m/s^2.
"""

from __future__ import annotations

from flightsym.errors import UnitSystemError

__all__ = ["UNIT_LABELS", "unit_labels", "FT", "SLUG", "LBF", "G0_SI"]

FT = 0.3048  #: metres per foot (exact)
G0_SI = 9.80665  #: standard gravity [m/s^2] (exact)
LBF = 0.45359237 * G0_SI  #: newtons per pound-force (exact)
SLUG = LBF / FT  #: kilograms per slug

UNIT_LABELS: dict[str, dict[str, str]] = {
    "SI": {
        "length": "m",
        "mass": "kg",
        "time": "s",
        "force": "N",
        "torque": "N*m",
        "velocity": "m/s",
        "acceleration": "m/s^2",
        "inertia": "kg*m^2",
        "angular_momentum": "kg*m^2/s",
        "energy": "J",
        "mass_rate": "kg/s",
        "density": "kg/m^3",
        "pressure": "Pa",
        "temperature": "K",
        "mu": "m^3/s^2",
    },
    "US": {
        "length": "ft",
        "mass": "slug",
        "time": "s",
        "force": "lbf",
        "torque": "lbf*ft",
        "velocity": "ft/s",
        "acceleration": "ft/s^2",
        "inertia": "slug*ft^2",
        "angular_momentum": "slug*ft^2/s",
        "energy": "ft*lbf",
        "mass_rate": "slug/s",
        "density": "slug/ft^3",
        "pressure": "lbf/ft^2",
        "temperature": "degR",
        "mu": "ft^3/s^2",
    },
}


def unit_labels(system: str) -> dict[str, str]:
    """Unit strings of ``system`` (``"SI"`` or ``"US"``) by physical quantity."""
    try:
        return UNIT_LABELS[system]
    except KeyError:
        raise UnitSystemError(f"unknown unit system {system!r}; known: {sorted(UNIT_LABELS)}") from None
