"""Gravitational acceleration of a planet: inverse-square (eq. 2.76) and with the J2 zonal harmonic.

Conventions
-----------
* Vector forms take the position ``r_vec`` of the vehicle's centre of mass relative to the planet's centre,
  resolved in planet-centred axes whose third axis **K** is the polar (rotation) axis: either the
  planet-fixed frame (SXYZ) or the inertial frame (SX'Y'Z) of the reference chapter, section 2.4.1; the
  zonal field is axially symmetric, so both give the same components.
* Local-horizon forms return components along (i_r, i_lambda, i_delta) = (up, east, north), eq. (2.49).
* Units are those of the arguments: ``mu`` [length^3/s^2], ``radius`` and positions [length]; the result
  is in [length/s^2]. Nothing here knows a unit system; the :class:`~flightsym.environment.Planet` does.

The J2 potential (Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed., section 8.6) is

    V = (mu / r) [1 - J2 (R / r)^2 P2(sin delta)],    P2(s) = (3 s^2 - 1) / 2,

and the acceleration is ``g = grad V``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym import _validate as chk
from flightsym.errors import ModelDefinitionError, SingularityError

__all__ = [
    "gravity_inverse_square",
    "gravity_j2",
    "gravity_potential_j2",
    "gravity_local_horizon",
]


def _radius_squared(name: str, comps: list) -> Any:
    x, y, z = comps
    r2 = x * x + y * y + z * z
    if not B.is_symbolic(r2) and np.any(np.asarray(r2) == 0.0):
        raise SingularityError(f"{name} must not be the zero vector (gravity is singular at the centre)")
    return r2


def gravity_inverse_square(r_vec: Any, mu: Any) -> Any:
    """Inverse-square (point-mass) gravitational acceleration ``-mu r / r^3`` (eq. 2.76).

    Parameters
    ----------
    r_vec : array_like or casadi.SX/MX
        Position relative to the planet's centre [length], shape ``(..., 3)`` or ``3 x 1``.
    mu : float or casadi expression
        Gravitational parameter G M [length^3/s^2], > 0.

    Returns
    -------
    Acceleration vector [length/s^2] in the same axes as ``r_vec``.
    """
    comps = B.components(chk.vector3("r_vec", r_vec), 3)
    chk.positive("mu", mu, "length^3/s^2")
    r2 = _radius_squared("r_vec", comps)
    k = -mu / (r2 * B.sqrt(r2))
    return B.vector([k * c for c in comps])


def gravity_j2(r_vec: Any, mu: Any, radius: Any, j2: Any) -> Any:
    """Gravitational acceleration of an oblate planet: point mass plus the J2 zonal term.

    ``g = -mu r / r^3 - (3/2) J2 mu R^2 / r^5 [x (1 - 5 z^2/r^2), y (1 - 5 z^2/r^2), z (3 - 5 z^2/r^2)]``,
    the gradient of the J2 potential of :func:`gravity_potential_j2`.

    Parameters
    ----------
    r_vec : array_like or casadi.SX/MX
        Position relative to the planet's centre in planet-centred axes, **K** polar [length].
    mu : float or casadi expression
        Gravitational parameter [length^3/s^2], > 0.
    radius : float or casadi expression
        Reference (equatorial) radius R of the ``j2`` coefficient [length], > 0.
    j2 : float or casadi expression
        Second zonal harmonic [-].

    Returns
    -------
    Acceleration vector [length/s^2] in the axes of ``r_vec``.
    """
    comps = B.components(chk.vector3("r_vec", r_vec), 3)
    chk.positive("mu", mu, "length^3/s^2")
    chk.positive("radius", radius, "length")
    chk.finite("j2", j2)
    x, y, z = comps
    r2 = _radius_squared("r_vec", comps)
    r = B.sqrt(r2)
    k0 = -mu / (r2 * r)
    k2 = -1.5 * j2 * mu * radius**2 / (r2 * r2 * r)
    s = 5.0 * z * z / r2
    return B.vector([k0 * x + k2 * x * (1.0 - s), k0 * y + k2 * y * (1.0 - s), k0 * z + k2 * z * (3.0 - s)])


def gravity_potential_j2(r_vec: Any, mu: Any, radius: Any, j2: Any) -> Any:
    """Gravitational potential (per unit mass, positive convention ``g = grad V``) with J2.

    ``V = (mu / r) [1 - J2 (R / r)^2 (3 z^2 / r^2 - 1) / 2]`` [length^2/s^2]; parameters as in
    :func:`gravity_j2`.
    """
    comps = B.components(chk.vector3("r_vec", r_vec), 3)
    chk.positive("mu", mu, "length^3/s^2")
    chk.positive("radius", radius, "length")
    chk.finite("j2", j2)
    r2 = _radius_squared("r_vec", comps)
    r = B.sqrt(r2)
    z = comps[2]
    return mu / r * (1.0 - j2 * radius**2 / r2 * 0.5 * (3.0 * z * z / r2 - 1.0))


def gravity_local_horizon(r: Any, delta: Any, mu: Any, radius: Any = None, j2: Any = 0.0) -> Any:
    """Gravitational acceleration in local-horizon components (up, east, north).

    ``g_r = -(mu / r^2) [1 - 3 J2 (R/r)^2 P2(sin delta)]``, ``g_lambda = 0``,
    ``g_delta = -3 J2 (mu / r^2) (R/r)^2 sin delta cos delta``; with ``j2 = 0`` this is the inverse-square
    field ``(-mu / r^2, 0, 0)``, in which ``g = mu / r^2`` is the magnitude used with eq. (2.124).

    Parameters
    ----------
    r : float, array_like or casadi expression
        Radial coordinate r = R0 + h [length], > 0.
    delta : float, array_like or casadi expression
        Latitude [rad].
    mu : float or casadi expression
        Gravitational parameter [length^3/s^2], > 0.
    radius : float or casadi expression, optional
        Reference radius of ``j2`` [length]; required when ``j2`` is not zero.
    j2 : float or casadi expression, optional
        Second zonal harmonic [-] (default 0: inverse-square gravity).

    Returns
    -------
    Vector (g_r, g_lambda, g_delta) [length/s^2] along (i_r, i_lambda, i_delta) of eq. (2.49).

    Raises
    ------
    ModelDefinitionError
        If ``j2`` is non-zero (or symbolic) and ``radius`` is not given.
    """
    chk.positive("r", r, "length")
    chk.finite("delta", delta)
    chk.positive("mu", mu, "length^3/s^2")
    chk.finite("j2", j2)
    if radius is None:
        if B.is_symbolic(j2) or np.any(np.asarray(j2, dtype=float) != 0.0):
            raise ModelDefinitionError(
                "gravity_local_horizon: radius (the reference radius of j2) is required"
            )
        radius = 1.0  # multiplies j2 == 0 only
    else:
        chk.positive("radius", radius, "length")
    s, c = B.sin(delta), B.cos(delta)
    g0 = mu / (r * r)
    e = j2 * (radius / r) ** 2
    g_r = -g0 * (1.0 - 3.0 * e * 0.5 * (3.0 * s * s - 1.0))
    g_d = -3.0 * g0 * e * s * c
    return B.vector([g_r, B.zeros_like_scalar(g_r), g_d])
