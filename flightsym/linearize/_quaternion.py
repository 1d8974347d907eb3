"""Minimal attitude-error coordinates for quaternion states (used by linearization).

A unit quaternion ``q = [q1, q2, q3, q4]`` (vector part first, scalar last, eq. 2.34) has four components
but three degrees of freedom.  Linearized about a nominal ``q0``, the perturbation is expressed as a
*body-frame small rotation vector* ``δθ`` [rad]:

    q = δq ⊗ q0,   δq ≈ [δθ/2, 1],   so that   C(q) ≈ (I − S(δθ)) C(q0)   (eqs. 2.37-2.45),

i.e. ``δθ`` is twice the vector part of the error quaternion ``δq = q ⊗ q0⁻¹``.  To first order

    δq_full = T(q0) δθ,   T(q) = ½ [[ q4, −q3,  q2],
                                    [ q3,  q4, −q1],
                                    [−q2,  q1,  q4],
                                    [−q1, −q2, −q3]],

which is the same matrix as in the quaternion kinematics ``dq/dt = T(q) ω`` (eqs. 2.46-2.47).  The columns of
``T`` are orthogonal to ``q0`` (the norm direction is removed) and ``TᵀT = |q|²/4 I``, so the left inverse is
``P(q) = 4 Tᵀ / |q|²``.  The matrices here are plain numpy functions of the nominal quaternion.
"""

from __future__ import annotations

import numpy as np

__all__ = ["attitude_error_basis", "attitude_error_projection", "reduced_state_names"]


def attitude_error_basis(q: np.ndarray) -> np.ndarray:
    """``T(q)`` [-]: ``δq = T δθ`` for quaternion(s) ``q`` of shape ``(..., 4)``; returns ``(..., 4, 3)``."""
    q = np.asarray(q, dtype=float)
    q1, q2, q3, q4 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    rows = [
        [q4, -q3, q2],
        [q3, q4, -q1],
        [-q2, q1, q4],
        [-q1, -q2, -q3],
    ]
    return 0.5 * np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def attitude_error_projection(q: np.ndarray) -> np.ndarray:
    """``P(q) = 4 Tᵀ/|q|²`` [-]: ``δθ = P δq`` (the left inverse of :func:`attitude_error_basis`), ``(..., 3, 4)``."""
    q = np.asarray(q, dtype=float)
    T = attitude_error_basis(q)
    n2 = np.sum(q * q, axis=-1)[..., None, None]
    return 4.0 * np.swapaxes(T, -1, -2) / n2


def reduced_state_names(quaternions: tuple[tuple[str, str, str, str], ...]) -> list[tuple[str, str, str]]:
    """Names of the attitude-error states replacing each quaternion.

    One quaternion: ``dtheta_x, dtheta_y, dtheta_z``; several: suffixed with the first component's name.
    """
    if len(quaternions) == 1:
        return [("dtheta_x", "dtheta_y", "dtheta_z")]
    return [tuple(f"dtheta_{ax}_{quat[0]}" for ax in "xyz") for quat in quaternions]  # type: ignore[misc]
