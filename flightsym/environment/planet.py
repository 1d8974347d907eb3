"""Planet constants: a frozen :class:`Planet` description and the Earth in SI and U.S. units.

A planet is modelled as a sphere of radius ``radius`` rotating at the constant rate ``rotation_rate`` about
its polar axis **K** (reference chapter section 2.4.1), with gravitational parameter ``mu = G M`` and,
optionally, the second zonal harmonic ``j2`` of its gravity field.

Earth's values
--------------
* ``radius`` R0 = 6 378 137 m: the WGS-84 equatorial radius (semi-major axis; NIMA TR8350.2, 3rd ed.,
  2000, table 3.1). The reference chapter uses R0 = 6378.14 km (Exercise 2.2), the same value to its
  rounding. The equatorial rather than the mean radius (6371.0 km) is chosen because it is also the
  reference radius of the J2 coefficient below, so the J2 term is consistent with it.
* ``rotation_rate`` = 7.2921159e-5 rad/s: the mean sidereal rotation rate 2 pi / 86164.0905 s, rounded to
  8 digits (the WGS-84 defining value 7.292115e-5 rad/s differs by 1.2e-7 relative).
* ``mu`` = 3.986004418e14 m^3/s^2 (WGS-84 / IERS Conventions 2010, table 1.1).
* ``j2`` = 1.08262668e-3 = -sqrt(5) C20bar with the normalized EGM96 coefficient
  C20bar = -0.484165371736e-3 (Lemoine et al., NASA/TP-1998-206861), reference radius 6378137 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

from flightsym.environment.gravity import gravity_j2, gravity_local_horizon
from flightsym.errors import ModelDefinitionError, NonFiniteInputError
from flightsym.units import SI, US, UnitSystem, get_unit_system

__all__ = ["Planet", "EARTH", "EARTH_US"]


@dataclass(frozen=True)
class Planet:
    """A spherical, uniformly rotating planet.

    Parameters
    ----------
    name : str
        Name of the planet.
    radius : float
        Radius R0 of the spherical planet [length], also the reference radius of ``j2``.
    rotation_rate : float
        Rotation rate Omega of the planet-fixed frame about its axis **K** relative to inertial space
        [rad/s]; negative for retrograde rotation.
    mu : float
        Gravitational parameter G M [length^3/s^2].
    j2 : float, optional
        Second zonal harmonic coefficient [-] (0 for a spherical mass distribution).
    units : UnitSystem or str, optional
        The unit system of ``radius`` and ``mu`` (default ``SI``).

    Raises
    ------
    ModelDefinitionError
        If ``radius`` or ``mu`` is not positive, or ``name`` is empty.
    NonFiniteInputError
        If a constant is NaN or infinite.
    """

    name: str
    radius: float
    rotation_rate: float
    mu: float
    j2: float = 0.0
    units: UnitSystem = field(default=SI)

    def __post_init__(self) -> None:
        object.__setattr__(self, "units", get_unit_system(self.units))
        if not isinstance(self.name, str) or not self.name:
            raise ModelDefinitionError(f"Planet name must be a non-empty string, got {self.name!r}")
        length = self.units.length
        for attr, unit in (
            ("radius", length),
            ("rotation_rate", "rad/s"),
            ("mu", f"{length}^3/s^2"),
            ("j2", "-"),
        ):
            value = getattr(self, attr)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ModelDefinitionError(
                    f"Planet {self.name!r}: {attr} must be a real number [{unit}], got {value!r}"
                ) from None
            if not math.isfinite(value):
                raise NonFiniteInputError(
                    f"Planet {self.name!r}: {attr} must be finite [{unit}], got {value}"
                )
            object.__setattr__(self, attr, value)
        for attr in ("radius", "mu"):
            if getattr(self, attr) <= 0:
                raise ModelDefinitionError(
                    f"Planet {self.name!r}: {attr} must be > 0, got {getattr(self, attr)}"
                )

    def to_units(self, units: UnitSystem | str) -> Planet:
        """The same planet with ``radius`` and ``mu`` expressed in ``units``."""
        dst = get_unit_system(units)
        length = self.units.length_in_m / dst.length_in_m
        return replace(self, radius=self.radius * length, mu=self.mu * length**3, units=dst)

    @property
    def surface_gravity(self) -> float:
        """Inverse-square gravitational acceleration mu / R0^2 at the surface [length/s^2]."""
        return self.mu / self.radius**2

    def gravity(self, r_vec: Any) -> Any:
        """Gravitational acceleration at ``r_vec`` (planet-centred axes) including ``j2``, see
        :func:`flightsym.environment.gravity.gravity_j2`."""
        return gravity_j2(r_vec, self.mu, self.radius, self.j2)

    def gravity_local_horizon(self, r: Any, delta: Any) -> Any:
        """Gravitational acceleration in local-horizon components (up, east, north) including ``j2``,
        see :func:`flightsym.environment.gravity.gravity_local_horizon`."""
        return gravity_local_horizon(r, delta, self.mu, self.radius, self.j2)


EARTH = Planet(
    name="Earth",
    radius=6378137.0,
    rotation_rate=7.2921159e-5,
    mu=3.986004418e14,
    j2=1.08262668e-3,
    units=SI,
)
"""The Earth in SI units (see the module docstring for sources)."""

EARTH_US = EARTH.to_units(US)
"""The Earth in U.S. customary units (radius [ft], mu [ft^3/s^2])."""
