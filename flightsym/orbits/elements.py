"""Classical orbital elements and their conversion to and from position and velocity (eqs. 2.101-2.102).

Frames and angles
-----------------
* Celestial frame ``(I, J, K)``: inertial, ``I`` towards the vernal equinox, ``K`` the polar axis.
* Perifocal frame ``(i_e, i_p, i_h)`` (eq. 2.81).  Its orientation is the Euler sequence
  ``(Omega)_3, (i)_1, (omega)_3``, ``C = C3(omega) C1(i) C3(Omega)`` (eq. 2.101), and
  ``{I, J, K} = C^T {i_e, i_p, i_h}`` (eq. 2.102): ``C`` maps celestial components to perifocal components,
  ``x_pf = C x_cel`` (:func:`C_perifocal_from_celestial`).
* ``Omega`` right ascension of the ascending node, ``i`` inclination in ``[0, pi]``, ``omega`` argument of
  periapsis, ``nu`` true anomaly, all in radians; returned angles other than ``i`` lie in ``[0, 2 pi)``.
* Size and shape are ``p`` (parameter, eq. 2.88; defined for every non-rectilinear conic) and ``e``;
  ``a = p / (1 - e^2)`` is a derived property (``inf`` for a parabola, negative for a hyperbola).

Singular cases
--------------
The split of the in-plane angle ``Omega + omega + nu`` is undefined when ``e = 0`` (no periapsis) or when
``sin i = 0`` (no node).  :func:`elements_from_state` decides with the tolerance ``tol`` (default 1e-11,
absolute on ``e`` and on ``sin i``) and records its choice in ``OrbitalElements.case``:

============================  =======================  ======================================================
case                          set to zero              carries the in-plane angle
============================  =======================  ======================================================
``"general"``                 nothing                  ``omega`` from the node, ``nu`` from periapsis
``"circular"``                ``omega = 0``            ``nu`` = argument of latitude ``u`` (from the node)
``"equatorial"``              ``Omega = 0``            ``omega`` = longitude of periapsis (from ``I``)
``"circular_equatorial"``     ``Omega = omega = 0``    ``nu`` = true longitude ``l`` (from ``I``)
============================  =======================  ======================================================

Angles are always measured in the direction of motion (about ``h``), so ``state_from_elements`` reproduces
the state in every case; for a state merely *within* ``tol`` of a singular case, the neglected tilt or
eccentricity makes the reproduced state differ by at most about ``tol |r|``.  The well-defined combinations
are available as :attr:`OrbitalElements.argument_of_latitude`, :attr:`~OrbitalElements.longitude_of_periapsis`
and :attr:`~OrbitalElements.true_longitude` in every case.  Rectilinear states (``h = 0``) have no orbital
plane and raise :class:`~flightsym.errors.SingularityError`.

:func:`C_perifocal_from_celestial` and :func:`state_from_elements` also accept CasADi expressions (as element
values); :func:`elements_from_state` is numeric-only (case selection).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym import _validate as chk
from flightsym.errors import OutOfRangeError, SingularityError, SpecificationError
from flightsym.orbits.conics import H_TOL, _eccentricity, perifocal_position, perifocal_velocity
from flightsym.rotations import C1, C3

__all__ = [
    "ELEMENT_CASES",
    "SINGULAR_TOL",
    "OrbitalElements",
    "C_perifocal_from_celestial",
    "C_celestial_from_perifocal",
    "elements_from_state",
    "state_from_elements",
]

#: Values of :attr:`OrbitalElements.case`.
ELEMENT_CASES = ("general", "circular", "equatorial", "circular_equatorial")

#: Default tolerance of :func:`elements_from_state` on ``e`` (circular) and ``sin i`` (equatorial).
SINGULAR_TOL = 1e-11

_TWO_PI = 2.0 * math.pi


def _wrap_2pi(x):
    # np.mod(-1e-17, 2 pi) rounds to 2 pi itself; fold that onto 0 so the range is [0, 2 pi)
    w = np.mod(np.asarray(x, dtype=float), _TWO_PI)
    w = np.where(w >= _TWO_PI, 0.0, w)
    return float(w) if w.ndim == 0 else w


@dataclass(frozen=True, eq=False)
class OrbitalElements:
    """Classical orbital elements (section 2.6.1.2).

    Attributes
    ----------
    p : float or ndarray
        Parameter (semi-latus rectum) ``h^2 / mu`` [L], > 0 (eq. 2.88).
    e : float or ndarray
        Eccentricity, >= 0.
    i : float or ndarray
        Inclination [rad] in ``[0, pi]``.
    Omega : float or ndarray
        Right ascension of the ascending node [rad] (0 by convention in the equatorial cases).
    omega : float or ndarray
        Argument of periapsis [rad] (0 in the circular cases; the longitude of periapsis in the
        ``"equatorial"`` case).
    nu : float or ndarray
        True anomaly [rad] (the argument of latitude in the ``"circular"`` case, the true longitude in the
        ``"circular_equatorial"`` case).
    case : str or ndarray of str
        Which of :data:`ELEMENT_CASES` the angles follow (see the module docstring).

    Fields may be arrays of a common broadcast shape (a batch of orbits) or CasADi expressions (then they are
    not validated).  Construct from a semimajor axis with :meth:`from_semimajor_axis`.
    """

    p: Any
    e: Any
    i: Any
    Omega: Any
    omega: Any
    nu: Any
    case: Any = "general"

    def __post_init__(self) -> None:
        chk.positive("p", self.p)
        _eccentricity("e", self.e)
        inc = chk.finite("i", self.i)
        if not B.is_symbolic(inc) and np.any((inc < 0) | (inc > math.pi)):
            raise OutOfRangeError(
                f"i (inclination) must be in [0, pi] rad, got {chk.show(inc[(inc < 0) | (inc > math.pi)])}"
            )
        for name in ("Omega", "omega", "nu"):
            chk.finite(name, getattr(self, name))
        cases = np.asarray(self.case)
        if cases.dtype.kind != "U" or not np.all(np.isin(cases, ELEMENT_CASES)):
            raise SpecificationError(f"case must be one of {ELEMENT_CASES}, got {self.case!r}")

    @classmethod
    def from_semimajor_axis(
        cls, a: Any, e: Any, i: Any, Omega: Any, omega: Any, nu: Any, case: Any = "general"
    ) -> OrbitalElements:
        """Elements from the semimajor axis ``a`` [L] instead of ``p``: ``p = a (1 - e^2)`` (eq. 2.88).

        ``a > 0`` is required for an ellipse (``e < 1``) and ``a < 0`` for a hyperbola; a parabola has no finite
        semimajor axis (construct it with ``p``).
        """
        a = chk.finite("a", a)
        e = _eccentricity("e", e)
        if not B.is_symbolic(a) and not B.is_symbolic(e):
            a, e_b = np.broadcast_arrays(a, e)
            if np.any((e_b < 1) & (a <= 0)):
                raise OutOfRangeError(
                    f"a (semimajor axis) must be > 0 for an ellipse (e < 1), got {chk.show(a[(e_b < 1) & (a <= 0)])}"
                )
            if np.any(e_b == 1):
                raise OutOfRangeError("a (semimajor axis) is infinite for a parabola (e = 1): give p instead")
            if np.any((e_b > 1) & (a >= 0)):
                raise OutOfRangeError(
                    f"a (semimajor axis) must be < 0 for a hyperbola (e > 1), got {chk.show(a[(e_b > 1) & (a >= 0)])}"
                )
            a = a if a.ndim else float(a)
        return cls(a * (1.0 - e) * (1.0 + e), e, i, Omega, omega, nu, case)

    @property
    def a(self) -> Any:
        """Semimajor axis ``p / (1 - e^2)`` [L] (eq. 2.87); ``inf`` for a parabola, < 0 for a hyperbola."""
        with np.errstate(divide="ignore"):
            return self.p / ((1.0 - self.e) * (1.0 + self.e))

    @property
    def argument_of_latitude(self) -> Any:
        """``u = omega + nu`` [rad] in ``[0, 2 pi)``: angle from the ascending node to ``r`` (numeric)."""
        return _wrap_2pi(self.omega + self.nu)

    @property
    def longitude_of_periapsis(self) -> Any:
        """``Omega + omega`` [rad] in ``[0, 2 pi)`` (numeric)."""
        return _wrap_2pi(self.Omega + self.omega)

    @property
    def true_longitude(self) -> Any:
        """``l = Omega + omega + nu`` [rad] in ``[0, 2 pi)`` (numeric)."""
        return _wrap_2pi(self.Omega + self.omega + self.nu)

    @property
    def periapsis_radius(self) -> Any:
        """``r_p = p / (1 + e)`` [L] (eq. 2.89 at ``nu = 0``)."""
        return self.p / (1.0 + self.e)


def C_perifocal_from_celestial(Omega: Any, i: Any, omega: Any) -> Any:
    """Rotation ``C = C3(omega) C1(i) C3(Omega)`` (eq. 2.101): ``x_perifocal = C @ x_celestial``.

    Parameters
    ----------
    Omega, i, omega : float or array_like, or casadi
        Right ascension of the ascending node, inclination and argument of periapsis [rad].

    Returns
    -------
    C : ndarray, shape (..., 3, 3), or casadi 3x3
    """
    for name, val in (("Omega", Omega), ("i", i), ("omega", omega)):
        chk.finite(name, val)
    return B.matmul(C3(omega), B.matmul(C1(i), C3(Omega)))


def C_celestial_from_perifocal(Omega: Any, i: Any, omega: Any) -> Any:
    """``C^T`` of (eq. 2.102): ``x_celestial = C^T @ x_perifocal``."""
    return B.transpose(C_perifocal_from_celestial(Omega, i, omega))


def state_from_elements(elements: OrbitalElements, mu: Any) -> tuple[Any, Any]:
    """Celestial position and velocity from classical elements (eqs. 2.82, 2.89, 2.93, 2.102).

    Parameters
    ----------
    elements : OrbitalElements
        The orbit and the position on it (any :attr:`~OrbitalElements.case`).
    mu : float or array_like, or casadi
        Gravitational parameter [L^3/T^2], > 0.

    Returns
    -------
    r, v : ndarray, shape (..., 3), or casadi 3x1
        Celestial position [L] and velocity [L/T].

    Raises
    ------
    OutOfRangeError
        If ``nu`` of a hyperbola or parabola is on or beyond an asymptote (``1 + e cos nu <= 0``), or ``mu <= 0``.
    """
    if not isinstance(elements, OrbitalElements):
        raise SpecificationError(f"elements must be an OrbitalElements, got {type(elements).__name__}")
    el = elements
    mu = chk.positive("mu", mu)
    r_pf = perifocal_position(el.nu, el.p, el.e)
    v_pf = perifocal_velocity(el.nu, el.p, el.e, mu)
    C_t = C_celestial_from_perifocal(el.Omega, el.i, el.omega)
    return B.matvec(C_t, r_pf), B.matvec(C_t, v_pf)


def _signed_angle(a: np.ndarray, b: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Angle from ``a`` to ``b`` measured positively about unit ``axis``, in ``[0, 2 pi)``."""
    y = np.sum(np.cross(a, b) * axis, axis=-1)
    x = np.sum(a * b, axis=-1)
    return _wrap_2pi(np.arctan2(y, x))


def elements_from_state(r: Any, v: Any, mu: Any, *, tol: float = SINGULAR_TOL) -> OrbitalElements:
    """Classical elements from celestial position and velocity (inverse of :func:`state_from_elements`).

    ``h`` (eq. 2.78), ``e`` (eq. 2.80), ``p = h^2/mu`` (eq. 2.88), the node vector ``n = K x h``; the inclination
    is ``atan2(|h_xy|, h_z)`` and every in-plane angle is a four-quadrant ``atan2`` of a cross and a dot
    product, which stays accurate near 0 and pi.  Singular cases as in the module docstring.

    Parameters
    ----------
    r : array_like, shape (..., 3)
        Celestial position [L], nonzero.
    v : array_like, shape (..., 3)
        Celestial velocity [L/T].
    mu : float or array_like
        Gravitational parameter [L^3/T^2], > 0.
    tol : float
        Absolute tolerance on ``e`` and ``sin i`` below which the circular / equatorial conventions apply.

    Returns
    -------
    OrbitalElements
        Scalars (and ``case`` a ``str``) for a single state, arrays of the batch shape otherwise.

    Raises
    ------
    SingularityError
        For a rectilinear state, ``|r x v| <= H_TOL |r| |v|`` (``H_TOL = 1e-10``, the tolerance of
        :func:`~flightsym.orbits.conics.classify_orbit`): no orbital plane.
    """
    r = chk.nonzero_vector3("r", chk.numeric("r", r))
    v = chk.vector3("v", chk.numeric("v", v))
    mu = chk.positive("mu", chk.numeric("mu", mu))
    tol = float(chk.nonnegative("tol", tol))
    shape = np.broadcast_shapes(r.shape[:-1], v.shape[:-1], mu.shape)
    r = np.broadcast_to(r, shape + (3,))
    v = np.broadcast_to(v, shape + (3,))
    mu = np.broadcast_to(mu, shape)

    h = np.cross(r, v)
    hn = np.linalg.norm(h, axis=-1)
    rn = np.linalg.norm(r, axis=-1)
    vn = np.linalg.norm(v, axis=-1)
    rect = hn <= H_TOL * rn * vn
    if np.any(rect):
        where = "" if not shape else f" at batch index {tuple(int(k) for k in np.argwhere(rect)[0])}"
        raise SingularityError(
            f"r, v: rectilinear trajectory (r x v = 0{where}); it has no orbital plane, so the classical "
            "elements are undefined"
        )
    h_hat = h / hn[..., None]
    e_vec = np.cross(v, h) / mu[..., None] - r / rn[..., None]
    e = np.linalg.norm(e_vec, axis=-1)
    p = hn * hn / mu
    n_xy = np.hypot(h[..., 0], h[..., 1])
    inc = np.arctan2(n_xy, h[..., 2])

    circular = e <= tol
    equatorial = n_xy <= tol * hn
    I_hat = np.broadcast_to(np.array([1.0, 0.0, 0.0]), shape + (3,))
    safe = np.where(equatorial, 1.0, n_xy)
    node_hat = np.stack([-h[..., 1] / safe, h[..., 0] / safe, np.zeros(shape)], axis=-1)
    ref = np.where(equatorial[..., None], I_hat, node_hat)

    Omega = np.where(equatorial, 0.0, _wrap_2pi(np.arctan2(node_hat[..., 1], node_hat[..., 0])))
    omega = np.where(circular, 0.0, _signed_angle(ref, e_vec, h_hat))
    nu = np.where(circular, _signed_angle(ref, r, h_hat), _signed_angle(e_vec, r, h_hat))

    case = np.where(
        circular & equatorial,
        "circular_equatorial",
        np.where(circular, "circular", np.where(equatorial, "equatorial", "general")),
    )

    def out(x):
        return float(x) if np.ndim(x) == 0 else x

    return OrbitalElements(
        out(p), out(e), out(inc), out(Omega), out(omega), out(nu), str(case) if case.ndim == 0 else case
    )
