"""Rigid-body kinetics building blocks (reference chapter sections 2.2 and 2.4.2, eqs. 2.1-2.19, 2.57-2.62).

Conventions
-----------
* Vectors are resolved in the frame named by their suffix: ``_b`` body axes, ``_r`` the reference frame
  (inertial, or rotating at a constant rate ``Omega``).  Body rates ``omega_b = (P, Q, R)``.
* The inertia tensor is written as in eq. 2.15, ``J = [[Jxx, Jxy, Jxz], [Jxy, Jyy, Jyz], [Jxz, Jyz, Jzz]]``,
  where by eq. 2.14 the off-diagonal entries are the *negatives* of the product integrals:
  ``Jxy = -∫ x y dm`` and so on.  A body symmetric about its xz-plane with ``∫ x z dm = I_xz > 0`` therefore
  has ``Jxz = -I_xz``.
* Units are whatever the caller uses consistently (SI or US customary); no constants are hidden here.

All functions work on numpy arrays and CasADi expressions alike (see :mod:`flightsym._backend`).
"""

from __future__ import annotations

import numpy as np

from flightsym import _backend as B
from flightsym.errors import InertiaError, ShapeError

__all__ = [
    "inertia_tensor",
    "validate_inertia",
    "validate_mass",
    "translational_kinetics",
    "translational_kinetics_rotating_frame",
    "position_rate_rotating_frame",
    "rotational_kinetics",
    "angular_momentum",
    "rotational_kinetic_energy",
]


def inertia_tensor(Jxx, Jyy, Jzz, Jxy=0.0, Jxz=0.0, Jyz=0.0):
    """Inertia tensor from its components in the sign convention of eq. 2.15 [mass*length^2]."""
    return B.matrix([[Jxx, Jxy, Jxz], [Jxy, Jyy, Jyz], [Jxz, Jyz, Jzz]])


def validate_inertia(J, name: str = "inertia tensor", *, rtol: float = 1e-9) -> np.ndarray:
    """Check that a numeric inertia tensor is physical and return it as a float array.

    Raises :class:`~flightsym.errors.InertiaError` unless ``J`` is a finite, symmetric, positive-definite
    3x3 matrix whose principal moments satisfy the triangle inequalities ``I1 + I2 >= I3`` (and
    permutations), which every real mass distribution does.
    """
    arr = np.asarray(J, dtype=float)
    if arr.shape != (3, 3):
        raise ShapeError(f"{name}: expected a 3x3 matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InertiaError(f"{name} has non-finite entries")
    scale = max(float(np.max(np.abs(arr))), np.finfo(float).tiny)
    asym = float(np.max(np.abs(arr - arr.T)))
    if asym > rtol * scale:
        raise InertiaError(f"{name} is not symmetric (largest |J - J^T| entry {asym:.3g})")
    principal = np.linalg.eigvalsh(0.5 * (arr + arr.T))
    if principal[0] <= 0.0:
        raise InertiaError(
            f"{name} is not positive definite (principal moments {principal.tolist()}); "
            "check the sign convention of the products of inertia (eq. 2.15)"
        )
    i1, i2, i3 = principal
    if i1 + i2 < i3 * (1 - rtol):
        raise InertiaError(
            f"{name} violates the triangle inequality of principal moments: {i1:.6g} + {i2:.6g} < {i3:.6g}"
        )
    return arr


def validate_mass(m, name: str = "mass") -> float:
    """Check that a numeric mass is finite and positive."""
    v = float(m)
    if not np.isfinite(v) or v <= 0.0:
        raise InertiaError(f"{name} must be a finite positive number, got {m!r}")
    return v


def translational_kinetics(F_b, m, v_b, omega_b):
    """Body-axis acceleration ``dv_b/dt = F_b/m - omega_b x v_b`` (eqs. 2.3-2.4).

    Parameters
    ----------
    F_b : vector [force]
        Net external force in body axes.
    m : scalar [mass]
    v_b : vector [length/time]
        Velocity of the centre of mass relative to an inertial frame, resolved in body axes.
    omega_b : vector [rad/time]
        Body angular velocity in body axes.
    """
    return B.scale(F_b, 1.0 / m) - B.cross(omega_b, v_b)


def position_rate_rotating_frame(v_r, r_r, Omega_r):
    """Rate of the position relative to a frame rotating at constant ``Omega``: ``ṙ_o = v - Ω x r`` (eq. 2.60)."""
    return v_r - B.cross(Omega_r, r_r)


def translational_kinetics_rotating_frame(F_r, m, v_r, Omega_r):
    """Rate of the inertial velocity resolved in a rotating frame: ``v̇_o = F/m - Ω x v`` (eq. 2.61)."""
    return B.scale(F_r, 1.0 / m) - B.cross(Omega_r, v_r)


def angular_momentum(J, omega_b, H_rotor=None):
    """Angular momentum ``H = J ω + H_R`` (eq. 2.57)."""
    H = B.matvec(J, omega_b)
    return H if H_rotor is None else H + H_rotor


def rotational_kinetic_energy(J, omega_b):
    """Rotational kinetic energy of the rigid body ``T = ½ ωᵀ J ω`` (rotors excluded)."""
    return 0.5 * B.dot(omega_b, B.matvec(J, omega_b))


def rotational_kinetics(tau_b, J, omega_b, H_rotor=None, *, J_rate=None, H_rotor_rate=None):
    """Angular acceleration from Euler's equations with rotors (eqs. 2.16-2.18, 2.59).

    ``J ω̇ = τ - ω x (J ω + H_R) - J̇ ω - Ḣ_R``

    Parameters
    ----------
    tau_b : vector [force*length]
        External torque about the centre of mass, body axes (L, M, N of eq. 2.58).
    J : 3x3 [mass*length^2]
        Inertia tensor (eq. 2.15 convention).
    omega_b : vector [rad/time]
    H_rotor : vector, optional [mass*length^2/time]
        Net angular momentum of rotors relative to the body (constant in eq. 2.59).
    J_rate, H_rotor_rate : optional
        ``J̇`` and ``Ḣ_R`` for variable mass distribution and accelerating rotors; the reactive (thrust)
        torques of mass ejection belong to the torque input, as the chapter notes after eq. 2.63.
    """
    H = angular_momentum(J, omega_b, H_rotor)
    rhs = tau_b - B.cross(omega_b, H)
    if J_rate is not None:
        rhs = rhs - B.matvec(J_rate, omega_b)
    if H_rotor_rate is not None:
        rhs = rhs - H_rotor_rate
    return B.solve(J, rhs)
