"""Two-body conic geometry: angular momentum, eccentricity, orbit equation and velocity (eqs. 2.76-2.96).

Conventions
-----------
* Inertial (celestial) frame ``(I, J, K)`` centred on the planet; ``r``, ``v`` are position and velocity of the
  spacecraft relative to the planet centre (eq. 2.76).
* Perifocal frame ``(i_e, i_p, i_h)``: ``i_e`` towards periapsis (along ``e``), ``i_h`` along ``h``,
  ``i_p = i_h x i_e`` (eq. 2.81).  Perifocal vectors are ordered ``(e, p, h)`` components.
* ``theta`` (also called ``nu``) is the true anomaly and ``phi`` the flight-path angle, positive when the
  spacecraft climbs (``r_dot > 0``), measured from the local horizontal (eq. 2.83).
* Units are whatever consistent system the caller uses (e.g. km, km/s, km^3/s^2 or m, m/s, m^3/s^2);
  nothing here carries a constant other than ``pi``.  Angles in radians.

The vector formulas (:func:`angular_momentum`, :func:`eccentricity_vector`, :func:`specific_energy`,
:func:`orbit_radius`, :func:`flight_path_angle`, :func:`perifocal_position`, :func:`perifocal_velocity`,
:func:`radial_transverse_velocity`, ...) work on numpy arrays (vectorized over leading batch axes, vectors
``(..., 3)``) and on CasADi SX/MX expressions (3 x 1 columns).  :func:`classify_conic` and
:func:`classify_orbit` return strings and are numeric-only.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym import _validate as chk
from flightsym.errors import OutOfRangeError

__all__ = [
    "CONIC_TYPES",
    "E_TOL",
    "H_TOL",
    "angular_momentum",
    "eccentricity_vector",
    "specific_energy",
    "orbit_parameter",
    "semimajor_axis",
    "semimajor_axis_from_energy",
    "orbit_radius",
    "flight_path_angle",
    "perifocal_position",
    "perifocal_velocity",
    "radial_transverse_velocity",
    "vis_viva_speed",
    "mean_motion",
    "period",
    "classify_conic",
    "classify_orbit",
]

#: The values :func:`classify_conic` and :func:`classify_orbit` can return.
CONIC_TYPES = ("circle", "ellipse", "parabola", "hyperbola", "rectilinear")

#: Default absolute tolerance on the (dimensionless) eccentricity for "circle" and "parabola".
E_TOL = 1e-10

#: Default tolerance on ``|h| / (|r| |v|)`` (the cosine of the flight-path angle) for "rectilinear".
H_TOL = 1e-10


def _eccentricity(name: str, value: Any, *, below_one: bool = False, above_one: bool = False) -> Any:
    """Eccentricity ``value`` checked (finite, >= 0, and in the requested conic range); CasADi passes through.

    Shared by the orbit modules; raises :class:`OutOfRangeError` naming ``name``.
    """
    arr = chk.nonnegative(name, value)
    if B.is_symbolic(arr):
        return arr
    if below_one and np.any(arr >= 1):
        raise OutOfRangeError(f"{name} must be in [0, 1) (an ellipse), got {chk.show(arr[arr >= 1])}")
    if above_one and np.any(arr <= 1):
        raise OutOfRangeError(f"{name} must be > 1 (a hyperbola), got {chk.show(arr[arr <= 1])}")
    return arr


def angular_momentum(r: Any, v: Any) -> Any:
    """Specific orbital angular momentum ``h = r x v`` (eq. 2.78).

    Parameters
    ----------
    r : array_like, shape (..., 3), or casadi 3x1
        Position [L].
    v : array_like, shape (..., 3), or casadi 3x1
        Velocity [L/T].

    Returns
    -------
    h : ndarray, shape (..., 3), or casadi 3x1
        Angular momentum per unit mass [L^2/T], normal to the orbital plane.
    """
    return B.cross(chk.vector3("r", r), chk.vector3("v", v))


def eccentricity_vector(r: Any, v: Any, mu: Any) -> Any:
    """Eccentricity vector ``e = (v x h)/mu - r/|r|`` (eq. 2.80), pointing towards periapsis.

    Parameters
    ----------
    r : array_like, shape (..., 3), or casadi 3x1
        Position [L], nonzero.
    v : array_like, shape (..., 3), or casadi 3x1
        Velocity [L/T].
    mu : float or array_like, shape (...)
        Gravitational parameter ``G M`` [L^3/T^2], > 0.

    Returns
    -------
    e : ndarray, shape (..., 3), or casadi 3x1
        Dimensionless eccentricity vector; its norm is the eccentricity.
    """
    r = chk.nonzero_vector3("r", r)
    v = chk.vector3("v", v)
    mu = chk.positive("mu", mu)
    h = B.cross(r, v)
    return B.scale(B.cross(v, h), 1.0 / mu) - B.scale(r, 1.0 / B.norm(r))


def specific_energy(r: Any, v: Any, mu: Any) -> Any:
    """Specific mechanical energy ``v^2/2 - mu/r`` [L^2/T^2] (the vis-viva integral of eq. 2.76).

    Negative for ellipses, zero for parabolas, positive for hyperbolas.
    """
    r = chk.nonzero_vector3("r", r)
    v = chk.vector3("v", v)
    mu = chk.positive("mu", mu)
    return 0.5 * B.dot(v, v) - mu / B.norm(r)


def orbit_parameter(h: Any, mu: Any) -> Any:
    """Parameter (semi-latus rectum) ``p = h^2 / mu`` [L] (eq. 2.88).

    Parameters
    ----------
    h : float or array_like, shape (...)
        Magnitude of the specific angular momentum [L^2/T], >= 0.
    mu : float or array_like
        Gravitational parameter [L^3/T^2], > 0.
    """
    h = chk.nonnegative("h", h)
    mu = chk.positive("mu", mu)
    return h * h / mu


def semimajor_axis(p: Any, e: Any) -> Any:
    """Semimajor axis ``a = p / (1 - e^2)`` [L] (eqs. 2.87-2.88).

    Positive for ellipses, negative for hyperbolas and ``inf`` for a parabola (``e == 1`` exactly).
    ``1 - e^2`` is formed as ``(1 - e)(1 + e)`` to keep its relative accuracy near ``e = 1``.
    """
    p = chk.nonnegative("p", p)
    e = _eccentricity("e", e)
    with np.errstate(divide="ignore"):
        return p / ((1.0 - e) * (1.0 + e))


def semimajor_axis_from_energy(energy: Any, mu: Any) -> Any:
    """Semimajor axis from the specific energy, ``a = -mu / (2 energy)`` [L] (vis-viva).

    ``inf`` for zero energy (parabola).
    """
    energy = chk.finite("energy", energy)
    mu = chk.positive("mu", mu)
    with np.errstate(divide="ignore"):
        return -mu / (2.0 * energy)


def orbit_radius(theta: Any, p: Any, e: Any) -> Any:
    """Orbit equation ``r = p / (1 + e cos theta)`` [L] (eqs. 2.86, 2.89).

    Parameters
    ----------
    theta : float or array_like, or casadi
        True anomaly [rad].
    p : float or array_like, or casadi
        Parameter [L], > 0.
    e : float or array_like, or casadi
        Eccentricity, >= 0.

    Raises
    ------
    OutOfRangeError
        For numeric input with ``1 + e cos theta <= 0`` (a true anomaly on or beyond the asymptote of a
        hyperbola or the point at infinity of a parabola): no point of the orbit has that true anomaly.
    """
    theta = chk.finite("theta", theta)
    p = chk.positive("p", p)
    e = _eccentricity("e", e)
    denom = 1.0 + e * B.cos(theta)
    if not B.is_symbolic(denom) and np.any(denom <= 0):
        raise OutOfRangeError(
            "theta: 1 + e cos(theta) must be > 0 (true anomaly inside the asymptotes of the conic), "
            f"got {chk.show(denom[denom <= 0])}"
        )
    return p / denom


def flight_path_angle(theta: Any, e: Any) -> Any:
    """Flight-path angle from the true anomaly, ``phi = atan2(e sin theta, 1 + e cos theta)`` [rad].

    Combines (eq. 2.90) ``cos phi = mu (1 + e cos theta) / (h v)`` and (eq. 2.92)
    ``sin phi = mu e sin theta / (h v)``: both share the positive factor ``mu / (h v)``, so the quadrant is
    unique (``-pi/2 < phi < pi/2``) and neither ``mu``, ``h`` nor ``v`` is needed.
    """
    theta = chk.finite("theta", theta)
    e = _eccentricity("e", e)
    return B.arctan2(e * B.sin(theta), 1.0 + e * B.cos(theta))


def perifocal_position(theta: Any, p: Any, e: Any) -> Any:
    """Position in perifocal components, ``r (cos theta, sin theta, 0)`` [L] (eqs. 2.82, 2.89)."""
    r = orbit_radius(theta, p, e)
    return B.vector([r * B.cos(theta), r * B.sin(theta), 0.0 * r])


def perifocal_velocity(theta: Any, p: Any, e: Any, mu: Any) -> Any:
    """Velocity in perifocal components, ``(mu/h) (-sin theta, e + cos theta, 0)`` [L/T] (eq. 2.93).

    ``mu / h = sqrt(mu / p)`` by (eq. 2.88).
    """
    theta = chk.finite("theta", theta)
    p = chk.positive("p", p)
    e = _eccentricity("e", e)
    mu = chk.positive("mu", mu)
    k = B.sqrt(mu / p)
    return B.vector([-k * B.sin(theta), k * (e + B.cos(theta)), 0.0 * k * theta])


def radial_transverse_velocity(theta: Any, p: Any, e: Any, mu: Any) -> Any:
    """Radial and transverse velocity ``(r_dot, r theta_dot) = (mu/h)(e sin theta, 1 + e cos theta)`` [L/T].

    From (eq. 2.91) with (eq. 2.79): ``r_dot = v sin phi`` and ``r theta_dot = h / r = v cos phi``.
    Returns a 2-vector (``(..., 2)`` numpy, 2x1 CasADi).
    """
    theta = chk.finite("theta", theta)
    p = chk.positive("p", p)
    e = _eccentricity("e", e)
    mu = chk.positive("mu", mu)
    k = B.sqrt(mu / p)
    return B.vector([k * e * B.sin(theta), k * (1.0 + e * B.cos(theta))])


def vis_viva_speed(r: Any, a: Any, mu: Any) -> Any:
    """Speed from the energy integral, ``v = sqrt(mu (2/r - 1/a))`` [L/T].

    ``a`` is negative for a hyperbola and may be ``inf`` for a parabola.
    """
    r = chk.positive("r", r)
    mu = chk.positive("mu", mu)
    if not B.is_symbolic(a):
        a = np.asarray(a, dtype=float)
        if np.any(np.isnan(a)) or np.any(a == 0):
            raise OutOfRangeError(f"a must be nonzero and not NaN, got {chk.show(a[np.isnan(a) | (a == 0)])}")
        if np.any((a > 0) & (2.0 * a < np.asarray(r, dtype=float))):
            raise OutOfRangeError("r must be <= 2 a for an ellipse (apoapsis is at most 2 a from the focus)")
    return B.sqrt(mu * (2.0 / r - 1.0 / a))


def mean_motion(a: Any, mu: Any) -> Any:
    """Mean motion ``n = sqrt(mu / |a|^3)`` [rad/T] (eq. 2.96; ``|a|`` also serves hyperbolas)."""
    mu = chk.positive("mu", mu)
    a = chk.finite("a", a)
    if not B.is_symbolic(a) and np.any(a == 0):
        raise OutOfRangeError("a must be nonzero")
    aa = B.fabs(a)
    return B.sqrt(mu / (aa * aa * aa))


def period(a: Any, mu: Any) -> Any:
    """Orbital period ``T = 2 pi sqrt(a^3 / mu)`` [T] of an ellipse (``a > 0``; eq. 2.96, ``T = 2 pi / n``)."""
    a = chk.positive("a (semimajor axis of an ellipse)", a)
    mu = chk.positive("mu", mu)
    return 2.0 * math.pi * B.sqrt(a * a * a / mu)


def classify_conic(e: Any, *, h_ratio: Any = None, e_tol: float = E_TOL, h_tol: float = H_TOL) -> Any:
    """Name the conic section of an orbit with eccentricity ``e`` (section 2.6.1, after eq. 2.86).

    Rules, applied in this order (tolerances are absolute on dimensionless numbers):

    * ``"rectilinear"`` if ``h_ratio`` is given and ``h_ratio <= h_tol``; ``h_ratio = |h| / (|r| |v|)`` is the
      cosine of the flight-path angle (eq. 2.84), zero for a purely radial trajectory (``h = 0``);
    * ``"circle"`` if ``e <= e_tol``;
    * ``"parabola"`` if ``|e - 1| <= e_tol``;
    * ``"ellipse"`` if ``e < 1``, otherwise ``"hyperbola"``.

    Parameters
    ----------
    e : float or array_like
        Eccentricity (numeric only).
    h_ratio : float or array_like, optional
        ``|h| / (|r| |v|)`` in [0, 1].
    e_tol, h_tol : float
        Tolerances (defaults :data:`E_TOL` = 1e-10 and :data:`H_TOL` = 1e-10).

    Returns
    -------
    str or ndarray of str
        One of :data:`CONIC_TYPES`: a ``str`` for scalar input, else an array of the broadcast shape.
    """
    e = _eccentricity("e", chk.numeric("e", e))
    e_tol = float(chk.nonnegative("e_tol", e_tol))
    h_tol = float(chk.nonnegative("h_tol", h_tol))
    out = np.where(e < 1.0, "ellipse", "hyperbola").astype("<U11")
    out = np.where(np.abs(e - 1.0) <= e_tol, "parabola", out)
    out = np.where(e <= e_tol, "circle", out)
    if h_ratio is not None:
        h_ratio = chk.nonnegative("h_ratio", chk.numeric("h_ratio", h_ratio))
        out = np.where(h_ratio <= h_tol, "rectilinear", out)
    return str(out) if out.ndim == 0 else out


def classify_orbit(r: Any, v: Any, mu: Any, *, e_tol: float = E_TOL, h_tol: float = H_TOL) -> Any:
    """Name the conic followed by the state ``(r, v)``: see :func:`classify_conic` for rules and tolerances.

    A state with zero velocity is rectilinear (it falls straight in).
    """
    r = chk.nonzero_vector3("r", chk.numeric("r", r))
    v = chk.vector3("v", chk.numeric("v", v))
    e = np.linalg.norm(eccentricity_vector(r, v, mu), axis=-1)
    rv = np.linalg.norm(r, axis=-1) * np.linalg.norm(v, axis=-1)
    hn = np.linalg.norm(np.cross(r, v), axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        h_ratio = np.where(rv > 0, hn / np.where(rv > 0, rv, 1.0), 0.0)
    return classify_conic(e, h_ratio=h_ratio, e_tol=e_tol, h_tol=h_tol)
