"""Attitude kinematics: time derivatives of attitude representations (reference chapter §2.3).

Conventions
-----------
* ``C`` maps reference-frame components to body-frame components (see :mod:`flightsym.rotations`).
* ``omega`` is the angular velocity of the body frame relative to the reference frame, in **body-frame**
  components ``[omega_x, omega_y, omega_z]`` [rad/s].
* The governing equation is ``dC/dt = -S(omega) C`` (eq. 2.23) with ``S`` the cross-product matrix
  (eq. 2.19); every other rate here is equivalent to it for the corresponding representation.
* Euler angles ``[theta1, theta2, theta3]`` [rad] of a sequence such as ``"321"`` (first rotation about
  axis 3); quaternions scalar last; MRP and Rodrigues vectors as in :mod:`flightsym.rotations`.

Every function works on numpy input (vectorized over leading batch axes) and on CasADi SX/MX (column
vectors); singularity warnings are issued for numeric input only.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym.errors import GimbalLockWarning, SingularityError
from flightsym.rotations import (
    _ELEMENTARY,
    _check_on_singularity,
    _matrix3,
    _parity,
    _parse_sequence,
    _quat,
    _third_axis,
    _vector,
)

__all__ = [
    "dcm_rate",
    "euler_rate_matrix",
    "euler_rate_matrix_inverse",
    "euler_singularity",
    "euler_rates",
    "body_rates_from_euler_rates",
    "quat_omega_matrix",
    "quat_rate",
    "mrp_rate",
    "rodrigues_rate",
]


def dcm_rate(C: Any, omega: Any) -> Any:
    """Rate of the rotation matrix, ``dC/dt = -S(omega) C`` (eq. 2.23).

    Parameters
    ----------
    C : array_like (..., 3, 3) or CasADi 3x3
        Rotation matrix, reference to body components [-].
    omega : array_like (..., 3) or CasADi 3-vector
        Body angular velocity in body axes [rad/s].

    Returns
    -------
    numpy.ndarray (..., 3, 3) or CasADi 3x3
        ``dC/dt`` [1/s].
    """
    C = _matrix3(C, "C")
    w = B.vector(_vector(omega, 3, "omega"))
    return -1 * B.matmul(B.skew(w), C)


def euler_rate_matrix(seq: str, angles: Any) -> Any:
    """Matrix ``E(theta)`` mapping Euler-angle rates to body rates, ``omega = E(theta) d(theta)/dt``.

    Derived once for every sequence (generalizing eqs. 2.31-2.32): the body rate is the sum of the three
    angle rates, each about its rotation axis expressed in body axes,
    ``omega = C_{a3}(t3) C_{a2}(t2) e_{a1} dt1 + C_{a3}(t3) e_{a2} dt2 + e_{a3} dt3``.

    Parameters
    ----------
    seq : str
        Euler sequence, e.g. ``"321"`` (see :data:`flightsym.rotations.EULER_SEQUENCES`).
    angles : array_like (..., 3) or CasADi 3-vector
        ``[theta1, theta2, theta3]`` [rad].

    Returns
    -------
    E : numpy.ndarray (..., 3, 3) or CasADi 3x3
        Columns are the rotation axes of the first, second and third rotation in body axes [-].
    """
    a1, a2, a3 = _parse_sequence(seq)
    t1, t2, t3 = _vector(angles, 3, "angles")
    R3 = _ELEMENTARY[a3](t3)
    R32 = B.matmul(R3, _ELEMENTARY[a2](t2))
    r3 = B.matrix_entries(R3)
    r32 = B.matrix_entries(R32)
    zero = B.zeros_like_scalar(t1 + t2 + t3)
    col3 = [zero + (1.0 if r == a3 else 0.0) for r in range(3)]
    return B.matrix([[r32[r][a1], r3[r][a2], col3[r]] for r in range(3)])


def euler_singularity(seq: str, angles: Any) -> Any:
    """Determinant of :func:`euler_rate_matrix`; zero exactly at gimbal lock.

    ``det E = eps cos(theta2)`` for asymmetric sequences (eps = +1 for cyclic axis orders such as "123",
    -1 otherwise, e.g. "321") and ``det E = -sin(theta2)`` for symmetric ones (e.g. "313", cf. the
    ``1/sin(Theta)`` of eq. 2.33). ``|det E|`` is the sine of the angular distance of ``theta2`` from the
    nearest locked value.

    Parameters
    ----------
    seq : str
        Euler sequence.
    angles : array_like (..., 3) or CasADi 3-vector
        ``[theta1, theta2, theta3]`` [rad].

    Returns
    -------
    numpy.ndarray (...) or CasADi scalar
        ``det E`` [-].
    """
    a1, a2, a3 = _parse_sequence(seq)
    _, t2, _ = _vector(angles, 3, "angles")
    if a1 == a3:
        return -1 * B.sin(t2)
    return _parity(a1, a2, _third_axis(a1, a2)) * B.cos(t2)


def _report_lock(seq: str, det: Any, on_singularity: str, tol: float) -> None:
    if B.is_symbolic(det) or on_singularity == "ignore":
        return
    n_locked = int(np.count_nonzero(np.abs(det) < tol))
    if not n_locked:
        return
    msg = (
        f"Euler sequence {seq!r} is at gimbal lock at {n_locked} point(s): |det E| < {tol:g}; the angle "
        "rates are unbounded (eq. 2.33)"
    )
    if on_singularity == "raise":
        raise SingularityError(msg)
    warnings.warn(msg, GimbalLockWarning, stacklevel=3)


def euler_rate_matrix_inverse(
    seq: str, angles: Any, *, on_singularity: str = "warn", tol: float = 1e-7
) -> Any:
    """Inverse of :func:`euler_rate_matrix`: ``d(theta)/dt = E(theta)^-1 omega`` (general form of eq. 2.33).

    Parameters
    ----------
    seq : str
        Euler sequence.
    angles : array_like (..., 3) or CasADi 3-vector
        ``[theta1, theta2, theta3]`` [rad].
    on_singularity : {"warn", "raise", "ignore"}
        Numeric input with ``|det E| < tol``: :class:`~flightsym.errors.GimbalLockWarning`,
        :class:`~flightsym.errors.SingularityError`, or nothing. Not checked for CasADi input.
    tol : float
        Lock threshold on ``|det E|`` (:func:`euler_singularity`) [-].

    Returns
    -------
    numpy.ndarray (..., 3, 3) or CasADi 3x3
        ``E^-1`` [-] (entries grow like ``1/|det E|`` near lock; infinite at lock).
    """
    _check_on_singularity(on_singularity)
    e = B.matrix_entries(euler_rate_matrix(seq, angles))
    det = euler_singularity(seq, angles)
    _report_lock(seq, det, on_singularity, tol)

    def cof(r: int, c: int):
        rows = [x for x in range(3) if x != r]
        cols = [x for x in range(3) if x != c]
        minor = e[rows[0]][cols[0]] * e[rows[1]][cols[1]] - e[rows[0]][cols[1]] * e[rows[1]][cols[0]]
        return minor if (r + c) % 2 == 0 else -1 * minor

    with np.errstate(divide="ignore", invalid="ignore"):
        return B.matrix([[cof(c, r) / det for c in range(3)] for r in range(3)])


def euler_rates(seq: str, angles: Any, omega: Any, *, on_singularity: str = "warn", tol: float = 1e-7) -> Any:
    """Euler-angle rates from body rates, ``d(theta)/dt = E(theta)^-1 omega`` (eq. 2.33 for any sequence).

    Parameters
    ----------
    seq : str
        Euler sequence, e.g. ``"321"`` or ``"313"``.
    angles : array_like (..., 3) or CasADi 3-vector
        ``[theta1, theta2, theta3]`` [rad].
    omega : array_like (..., 3) or CasADi 3-vector
        Body angular velocity in body axes [rad/s].
    on_singularity, tol
        Gimbal-lock handling as in :func:`euler_rate_matrix_inverse`.

    Returns
    -------
    numpy.ndarray (..., 3) or CasADi 3x1
        ``[dtheta1, dtheta2, dtheta3]`` [rad/s].
    """
    Einv = euler_rate_matrix_inverse(seq, angles, on_singularity=on_singularity, tol=tol)
    w = B.vector(_vector(omega, 3, "omega"))
    with np.errstate(invalid="ignore"):
        return B.matvec(Einv, w)


def body_rates_from_euler_rates(seq: str, angles: Any, angle_rates: Any) -> Any:
    """Body rates ``omega = E(theta) d(theta)/dt`` (eq. 2.32 for any sequence) [rad/s]."""
    E = euler_rate_matrix(seq, angles)
    return B.matvec(E, B.vector(_vector(angle_rates, 3, "angle_rates")))


def quat_omega_matrix(omega: Any) -> Any:
    """The 4x4 matrix ``Omega(omega)`` of the quaternion kinematics (eq. 2.47) [rad/s]."""
    wx, wy, wz = _vector(omega, 3, "omega")
    zero = B.zeros_like_scalar(wx + wy + wz)
    return B.matrix(
        [
            [zero, wz, -wy, wx],
            [-wz, zero, wx, wy],
            [wy, -wx, zero, wz],
            [-wx, -wy, -wz, zero],
        ]
    )


def quat_rate(q: Any, omega: Any) -> Any:
    """Quaternion rate ``dq/dt = 1/2 Omega(omega) q`` (eqs. 2.46-2.47).

    Equivalently ``d(q_vec)/dt = (q4 omega + q_vec x omega) / 2`` and ``d(q4)/dt = -omega . q_vec / 2``;
    it preserves ``|q|`` exactly. ``q`` is not required to be of unit norm (integrators drift slightly).

    Parameters
    ----------
    q : array_like (..., 4) or CasADi 4-vector
        Quaternion, scalar last [-].
    omega : array_like (..., 3) or CasADi 3-vector
        Body angular velocity in body axes [rad/s].

    Returns
    -------
    numpy.ndarray (..., 4) or CasADi 4x1
        ``dq/dt`` [1/s].
    """
    q1, q2, q3, q4 = _quat(q, unit=False)
    wx, wy, wz = _vector(omega, 3, "omega")
    return B.vector(
        [
            0.5 * (wz * q2 - wy * q3 + wx * q4),
            0.5 * (-wz * q1 + wx * q3 + wy * q4),
            0.5 * (wy * q1 - wx * q2 + wz * q4),
            0.5 * (-wx * q1 - wy * q2 - wz * q3),
        ]
    )


def mrp_rate(sigma: Any, omega: Any) -> Any:
    """MRP rate ``d(sigma)/dt = 1/4 [(1 - sigma^T sigma) I + 2 S(sigma) + 2 sigma sigma^T] omega``.

    Follows from eq. 2.46 with ``sigma = q_vec / (1 + q4)``. Valid for either MRP set; combine with
    :func:`flightsym.rotations.mrp_switch` (e.g. at an integrator event ``|sigma| = 1``) to keep
    ``|sigma| <= 1``.

    Parameters
    ----------
    sigma : array_like (..., 3) or CasADi 3-vector
        Modified Rodrigues parameters [-].
    omega : array_like (..., 3) or CasADi 3-vector
        Body angular velocity in body axes [rad/s].

    Returns
    -------
    numpy.ndarray (..., 3) or CasADi 3x1
        ``d(sigma)/dt`` [1/s].
    """
    s = _vector(sigma, 3, "sigma")
    w = _vector(omega, 3, "omega")
    n2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2]
    sw = s[0] * w[0] + s[1] * w[1] + s[2] * w[2]
    sxw = [s[1] * w[2] - s[2] * w[1], s[2] * w[0] - s[0] * w[2], s[0] * w[1] - s[1] * w[0]]
    return B.vector([0.25 * ((1 - n2) * w[r] + 2 * sxw[r] + 2 * s[r] * sw) for r in range(3)])


def rodrigues_rate(g: Any, omega: Any) -> Any:
    """Rodrigues (Gibbs) vector rate ``dg/dt = 1/2 [I + S(g) + g g^T] omega`` (eq. 2.46, ``g = q_vec/q4``).

    Parameters
    ----------
    g : array_like (..., 3) or CasADi 3-vector
        Rodrigues parameters [-].
    omega : array_like (..., 3) or CasADi 3-vector
        Body angular velocity in body axes [rad/s].

    Returns
    -------
    numpy.ndarray (..., 3) or CasADi 3x1
        ``dg/dt`` [1/s].
    """
    g_ = _vector(g, 3, "g")
    w = _vector(omega, 3, "omega")
    gw = g_[0] * w[0] + g_[1] * w[1] + g_[2] * w[2]
    gxw = [g_[1] * w[2] - g_[2] * w[1], g_[2] * w[0] - g_[0] * w[2], g_[0] * w[1] - g_[1] * w[0]]
    return B.vector([0.5 * (w[r] + gxw[r] + g_[r] * gw) for r in range(3)])
