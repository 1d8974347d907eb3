"""Celestial <-> local-horizon coordinates of a spacecraft (section 2.6.1.2, Fig. 2.7b; Exercises 2.4-2.5).

Frames
------
* Celestial frame ``(I, J, K)``: inertial, ``I`` towards the vernal equinox, ``K`` the polar axis.
* Local horizon frame ``(i_r, i_lambda, i_delta)``: Up, East, North at the spacecraft, reached from the
  celestial frame by ``(alpha)_3, (-delta)_2`` exactly as the planet-fixed case (eqs. 2.49-2.50) with the
  longitude replaced by the **right ascension** ``alpha`` and the latitude by the **declination** ``delta``:
  ``C = C2(-delta) C3(alpha)``, ``x_local = C @ x_celestial`` (:func:`C_local_from_celestial`).
* Velocity in the local horizon frame is described by the speed ``v``, flight-path angle ``phi`` (positive up)
  and velocity azimuth ``psi`` (from North towards East), as in (eq. 2.48):
  ``v_local = v (sin phi, cos phi sin psi, cos phi cos psi)``.

Exercise 2.5: with ``h = r x v`` and ``K = sin delta i_r + cos delta i_delta`` one finds
``h . K = r v cos phi sin psi cos delta`` and ``|h| = r v cos phi`` (eq. 2.84), hence
``cos i = cos delta sin psi`` (:func:`inclination_from_azimuth`, :func:`azimuth_from_inclination`).

Angles returned lie in ``(-pi, pi]`` (right ascension, azimuth) and ``[-pi/2, pi/2]`` (declination, flight-path
angle).  All functions except :func:`azimuth_from_inclination`'s range check work on numpy (batched) and
CasADi inputs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym import _validate as chk
from flightsym.errors import OutOfRangeError, SpecificationError
from flightsym.rotations import C2, C3

__all__ = [
    "LocalHorizonState",
    "C_local_from_celestial",
    "radec_from_position",
    "position_from_radec",
    "local_horizon_from_state",
    "state_from_local_horizon",
    "inclination_from_azimuth",
    "azimuth_from_inclination",
]


@dataclass(frozen=True, eq=False)
class LocalHorizonState:
    """Spherical description of a celestial state (eq. 2.48 with celestial angles).

    Attributes
    ----------
    r : float or ndarray
        Radius [L].
    ra : float or ndarray
        Right ascension ``alpha`` [rad].
    dec : float or ndarray
        Declination ``delta`` [rad].
    v : float or ndarray
        Speed [L/T].
    fpa : float or ndarray
        Flight-path angle ``phi`` [rad], positive up.
    azimuth : float or ndarray
        Velocity azimuth ``psi`` [rad], from North towards East.
    """

    r: Any
    ra: Any
    dec: Any
    v: Any
    fpa: Any
    azimuth: Any


def C_local_from_celestial(ra: Any, dec: Any) -> Any:
    """``C = C2(-dec) C3(ra)`` (eq. 2.50 with ``lambda -> ra``, ``delta -> dec``): ``x_local = C @ x_celestial``.

    Local components are ordered (Up, East, North).
    """
    chk.finite("ra", ra)
    chk.finite("dec", dec)
    return B.matmul(C2(-dec), C3(ra))


def radec_from_position(r: Any) -> tuple[Any, Any, Any]:
    """Radius [L], right ascension [rad] and declination [rad] of a celestial position vector."""
    r = chk.nonzero_vector3("r", r)
    x, y, z = B.components(r, 3)
    rho = B.sqrt(x * x + y * y)
    return B.norm(r), B.arctan2(y, x), B.arctan2(z, rho)


def position_from_radec(r: Any, ra: Any, dec: Any) -> Any:
    """Celestial position ``r (cos dec cos ra, cos dec sin ra, sin dec)`` [L] (first row of eq. 2.50)."""
    r = chk.finite("r", r)
    ra = chk.finite("ra", ra)
    dec = chk.finite("dec", dec)
    cd = B.cos(dec)
    return B.vector([r * cd * B.cos(ra), r * cd * B.sin(ra), r * B.sin(dec)])


def local_horizon_from_state(r: Any, v: Any) -> LocalHorizonState:
    """Right ascension, declination, speed, flight-path angle and azimuth of a celestial state (eq. 2.48).

    Parameters
    ----------
    r : array_like, shape (..., 3), or casadi 3x1
        Celestial position [L], nonzero.
    v : array_like, shape (..., 3), or casadi 3x1
        Celestial velocity [L/T].
    """
    rn, ra, dec = radec_from_position(r)
    v = chk.vector3("v", v)
    v_up, v_east, v_north = B.components(B.matvec(C_local_from_celestial(ra, dec), v), 3)
    horiz = B.sqrt(v_east * v_east + v_north * v_north)
    return LocalHorizonState(rn, ra, dec, B.norm(v), B.arctan2(v_up, horiz), B.arctan2(v_east, v_north))


def state_from_local_horizon(state: LocalHorizonState) -> tuple[Any, Any]:
    """Celestial position and velocity from a :class:`LocalHorizonState` (eqs. 2.48-2.50, transposed)."""
    if not isinstance(state, LocalHorizonState):
        raise SpecificationError(f"state must be a LocalHorizonState, got {type(state).__name__}")
    s = state
    chk.nonnegative("r", s.r)
    chk.nonnegative("v", s.v)
    for name in ("fpa", "azimuth"):
        chk.finite(name, getattr(s, name))
    r_vec = position_from_radec(s.r, s.ra, s.dec)
    cphi = B.cos(s.fpa)
    v_local = B.vector([s.v * B.sin(s.fpa), s.v * cphi * B.sin(s.azimuth), s.v * cphi * B.cos(s.azimuth)])
    v_vec = B.matvec(B.transpose(C_local_from_celestial(s.ra, s.dec)), v_local)
    return r_vec, v_vec


def inclination_from_azimuth(dec: Any, azimuth: Any) -> Any:
    """Orbital inclination from declination and velocity azimuth: ``cos i = cos dec sin psi`` (Exercise 2.5).

    Returns ``i`` [rad] in ``[0, pi]``.
    """
    dec = chk.finite("dec", dec)
    azimuth = chk.finite("azimuth", azimuth)
    return B.arccos(B.clip(B.cos(dec) * B.sin(azimuth), -1.0, 1.0))


def azimuth_from_inclination(i: Any, dec: Any) -> Any:
    """Velocity azimuth of the northbound pass: ``sin psi = cos i / cos dec`` (Exercise 2.5).

    Returns ``psi`` [rad] in ``[-pi/2, pi/2]`` (heading north of east or west); the southbound pass at the same
    declination has azimuth ``pi - psi``.

    Raises
    ------
    OutOfRangeError
        For numeric input with ``|cos i| > cos dec``: an orbit of inclination ``i`` never reaches declination
        ``dec`` (``|dec| > min(i, pi - i)``).
    """
    i = chk.finite("i", i)
    dec = chk.finite("dec", dec)
    ratio = B.cos(i) / B.cos(dec)
    if not B.is_symbolic(ratio):
        bad = np.abs(ratio) > 1.0 + 1e-12
        if np.any(bad):
            raise OutOfRangeError(
                f"dec: |declination| must not exceed min(i, pi - i) for inclination i; got cos i / cos dec = "
                f"{chk.show(ratio[bad])}"
            )
    return B.arcsin(B.clip(ratio, -1.0, 1.0))
