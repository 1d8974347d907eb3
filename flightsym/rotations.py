"""Attitude representations (reference chapter section 2.3, eqs. 2.20-2.47).

Conventions
-----------
* A rotation matrix ``C`` maps components of a vector in the *reference* frame to its components in the
  *body* frame: ``v_body = C @ v_ref`` (a passive, "frame" rotation, as in the reference chapter, eq. 2.20).
  ``C`` is proper orthogonal: ``C.T @ C = I`` and ``det C = +1``.
* Elementary rotations ``C1(a)``, ``C2(a)``, ``C3(a)`` rotate the frame by angle ``a`` about its axis 1, 2, 3
  (eqs. 2.25-2.27).
* Euler sequences are strings of three axis digits, e.g. ``"321"``; the first digit is the axis of the
  first rotation. ``dcm_from_euler("321", [psi, theta, phi]) == C1(phi) @ C2(theta) @ C3(psi)`` (eq. 2.29).
  All twelve sequences are supported: six asymmetric ("123", "132", "213", "231", "312", "321") whose
  middle angle lies in ``[-pi/2, pi/2]`` and which lock at ``|theta_2| = pi/2``, and six symmetric ("121",
  "131", "212", "232", "313", "323") whose middle angle lies in ``[0, pi]`` and which lock at ``theta_2 = 0``
  or ``pi`` (eq. 2.30). First and third angles lie in ``(-pi, pi]``.
* Quaternions are ``q = [q1, q2, q3, q4]`` with the vector part first and the scalar part last,
  ``q_vec = e sin(Phi/2)``, ``q4 = cos(Phi/2)`` (eqs. 2.34-2.36). ``q`` and ``-q`` are the same attitude;
  every ``quat_from_*`` function returns the canonical sign ``q4 >= 0``. Use :func:`quat_to_scalar_first` /
  :func:`quat_from_scalar_first` to talk to scalar-first libraries.
  Relation to scipy: ``scipy.spatial.transform.Rotation.from_quat(q)`` (scalar-last, an *active* rotation)
  holds the same four numbers, and its ``as_matrix()`` is ``C.T``.
* Euler axis / principal angle ``(e, Phi)``: ``C e = e`` and ``cos Phi = (trace C - 1) / 2``.
* Rodrigues (Gibbs) vector ``g = e tan(Phi/2) = q_vec / q4`` (singular at ``Phi = pi``); modified Rodrigues
  parameters (MRP) ``sigma = e tan(Phi/4) = q_vec / (1 + q4)`` with shadow set ``-sigma / |sigma|^2``.

Units: angles in radians [rad]; all other parameters are dimensionless.

Every function accepts numpy input (vectorized over leading batch axes: vectors ``(..., n)``, matrices
``(..., 3, 3)``) or CasADi SX/MX/DM input (``n x 1`` columns, ``3 x 3`` matrices). Numeric (numpy) input is
validated: shapes, finite values, orthogonality of matrices, unit norm of quaternions and axes. Symbolic
input is only checked for shape, and singularity detection (warnings/raising) is skipped for it.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym import _validate as chk
from flightsym.errors import (
    GimbalLockWarning,
    RotationError,
    ShapeError,
    SingularityError,
)

__all__ = [
    "EULER_SEQUENCES",
    "C1",
    "C2",
    "C3",
    "elementary_rotation",
    "is_rotation_matrix",
    "check_rotation_matrix",
    "dcm_from_euler",
    "euler_from_dcm",
    "dcm_from_quat",
    "quat_from_dcm",
    "quat_normalize",
    "quat_multiply",
    "quat_conjugate",
    "quat_to_scalar_first",
    "quat_from_scalar_first",
    "quat_from_euler",
    "euler_from_quat",
    "dcm_from_axis_angle",
    "axis_angle_from_dcm",
    "quat_from_axis_angle",
    "axis_angle_from_quat",
    "dcm_from_rodrigues",
    "rodrigues_from_dcm",
    "quat_from_rodrigues",
    "rodrigues_from_quat",
    "dcm_from_mrp",
    "mrp_from_dcm",
    "quat_from_mrp",
    "mrp_from_quat",
    "mrp_shadow",
    "mrp_switch",
]

#: The twelve valid Euler sequences (first digit = axis of the first rotation).
EULER_SEQUENCES: tuple[str, ...] = (
    "121",
    "123",
    "131",
    "132",
    "212",
    "213",
    "231",
    "232",
    "312",
    "313",
    "321",
    "323",
)

#: Default tolerance on ``|C^T C - I|`` and ``|det C - 1|`` (and on ``| |q| - 1 |``) for numeric input.
ORTHOGONALITY_TOL = 1e-6

_ON_SINGULARITY = ("warn", "raise", "ignore")


# ----------------------------------------------------------------------------------------------------------
# Input validation (boundary checks; numeric input only beyond shapes)
# ----------------------------------------------------------------------------------------------------------


def _parse_sequence(seq: Any) -> tuple[int, int, int]:
    """Zero-based axis indices of an Euler sequence string, or a RotationError naming the valid ones."""
    if not isinstance(seq, str) or seq not in EULER_SEQUENCES:
        raise RotationError(
            f"unknown Euler sequence {seq!r}: valid sequences are {', '.join(EULER_SEQUENCES)} "
            "(three axis digits, no axis repeated consecutively)"
        )
    return tuple(int(ch) - 1 for ch in seq)  # type: ignore[return-value]


def _check_on_singularity(on_singularity: str) -> None:
    if on_singularity not in _ON_SINGULARITY:
        raise RotationError(
            f"unknown on_singularity option {on_singularity!r}: expected one of {', '.join(_ON_SINGULARITY)}"
        )


def _vector(v: Any, n: int, name: str) -> list:
    """Validated scalar components of an ``n``-vector (numpy ``(..., n)``, CasADi ``n x 1`` or a list)."""
    if B.is_symbolic(v):
        if tuple(v.shape) not in ((n, 1), (1, n)):
            raise ShapeError(f"{name} must be a {n}-vector, got a CasADi object of shape {v.shape}")
        return B.components(v, n)
    if isinstance(v, (list, tuple)) and any(B.is_symbolic(c) for c in v):
        if len(v) != n:
            raise ShapeError(f"{name} must have {n} components, got {len(v)}")
        return list(v)
    arr = chk.real(name, v)
    if arr.ndim == 0 or arr.shape[-1] != n:
        raise ShapeError(f"{name} must have shape (..., {n}), got shape {arr.shape}")
    return B.components(chk.finite(name, arr), n)


def _matrix3(C: Any, name: str) -> Any:
    """``C`` as a validated 3x3 (batched for numpy) matrix; shape and finiteness only."""
    if B.is_symbolic(C):
        if tuple(C.shape) != (3, 3):
            raise ShapeError(f"{name} must be a 3x3 matrix, got a CasADi object of shape {C.shape}")
        return C
    arr = chk.real(name, C)
    if arr.ndim < 2 or arr.shape[-2:] != (3, 3):
        raise ShapeError(f"{name} must have shape (..., 3, 3), got shape {arr.shape}")
    return chk.finite(name, arr)


def _rotation_defects(C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-matrix orthogonality defect ``max|C^T C - I|`` and determinant."""
    gram = np.swapaxes(C, -1, -2) @ C
    ortho = np.max(np.abs(gram - np.eye(3)), axis=(-2, -1))
    return ortho, np.linalg.det(C)


def is_rotation_matrix(C: Any, *, tol: float = ORTHOGONALITY_TOL) -> Any:
    """Whether ``C`` is a proper rotation matrix (orthogonal, ``det C = +1``) within ``tol``.

    Parameters
    ----------
    C : array_like, shape (..., 3, 3)
        Numeric candidate matrices [-].
    tol : float
        Tolerance on ``max|C^T C - I|`` and on ``|det C - 1|`` [-].

    Returns
    -------
    bool or numpy.ndarray of bool, shape (...)
        ``False`` also for wrong shapes or non-finite entries (no exception is raised).
    """
    if B.is_symbolic(C):
        raise RotationError("is_rotation_matrix needs numeric input; got a CasADi expression")
    arr = np.asarray(C, dtype=float)
    if arr.ndim < 2 or arr.shape[-2:] != (3, 3):
        return False
    finite = np.all(np.isfinite(arr), axis=(-2, -1))
    safe = np.where(finite[..., None, None], arr, np.eye(3))
    ortho, det = _rotation_defects(safe)
    ok = finite & (ortho <= tol) & (np.abs(det - 1.0) <= tol)
    return bool(ok) if ok.ndim == 0 else ok


def check_rotation_matrix(C: Any, *, name: str = "C", tol: float = ORTHOGONALITY_TOL) -> Any:
    """Validate a rotation matrix at an API boundary and return it.

    Numeric input must have shape ``(..., 3, 3)`` (else :class:`~flightsym.errors.ShapeError`), be finite
    (else :class:`~flightsym.errors.NonFiniteInputError`) and be proper orthogonal within ``tol``
    (else :class:`~flightsym.errors.RotationError` naming the defect). CasADi input is checked for shape only.

    Parameters
    ----------
    C : array_like (..., 3, 3) or CasADi 3x3
        Rotation matrix, reference to body components [-].
    name : str
        Name used in error messages.
    tol : float
        Tolerance on ``max|C^T C - I|`` and ``|det C - 1|`` [-].

    Returns
    -------
    numpy.ndarray or CasADi matrix
        The validated matrix (numpy input converted to a float array).
    """
    C = _matrix3(C, name)
    if B.is_symbolic(C):
        return C
    ortho, det = _rotation_defects(C)
    worst = float(np.max(ortho)) if ortho.size else 0.0
    if worst > tol:
        raise RotationError(
            f"{name} is not a rotation matrix: max|C^T C - I| = {worst:.3g} exceeds tolerance {tol:g}"
        )
    if det.size and np.any(np.abs(det - 1.0) > tol):
        bad = float(det.flat[int(np.argmax(np.abs(det - 1.0)))])
        raise RotationError(
            f"{name} is not a proper rotation matrix: det = {bad:.6g} (expected +1; a reflection?)"
        )
    return C


def _quat(q: Any, name: str = "q", *, unit: bool = True, tol: float = ORTHOGONALITY_TOL) -> list:
    """Validated quaternion components; numeric input must have unit norm within ``tol`` if ``unit``."""
    comps = _vector(q, 4, name)
    if unit and not B.is_symbolic(*comps):
        norm = np.sqrt(sum(c * c for c in comps))
        if np.any(np.abs(norm - 1.0) > tol):
            worst = float(np.asarray(norm).flat[int(np.argmax(np.abs(norm - 1.0)))])
            raise RotationError(
                f"{name} is not a unit quaternion: |{name}| = {worst:.9g} (expected 1 within {tol:g}); "
                "use quat_normalize first"
            )
    return comps


def _is_numeric(*xs: Any) -> bool:
    return not B.is_symbolic(*xs)


# ----------------------------------------------------------------------------------------------------------
# Elementary rotations and Euler angles (eqs. 2.25-2.33)
# ----------------------------------------------------------------------------------------------------------


def C1(angle):
    """Elementary frame rotation about axis 1 by ``angle`` [rad] (eq. 2.25)."""
    c, s = B.cos(angle), B.sin(angle)
    one, zero = 1 + 0 * c, 0 * c
    return B.matrix([[one, zero, zero], [zero, c, s], [zero, -s, c]])


def C2(angle):
    """Elementary frame rotation about axis 2 by ``angle`` [rad] (eq. 2.26)."""
    c, s = B.cos(angle), B.sin(angle)
    one, zero = 1 + 0 * c, 0 * c
    return B.matrix([[c, zero, -s], [zero, one, zero], [s, zero, c]])


def C3(angle):
    """Elementary frame rotation about axis 3 by ``angle`` [rad] (eq. 2.27)."""
    c, s = B.cos(angle), B.sin(angle)
    one, zero = 1 + 0 * c, 0 * c
    return B.matrix([[c, s, zero], [-s, c, zero], [zero, zero, one]])


_ELEMENTARY = (C1, C2, C3)


def elementary_rotation(axis: int, angle):
    """Elementary frame rotation ``C_axis(angle)`` for ``axis`` in {1, 2, 3} [rad] (eqs. 2.25-2.27)."""
    if axis not in (1, 2, 3):
        raise RotationError(f"unknown rotation axis {axis!r}: expected 1, 2 or 3")
    return _ELEMENTARY[axis - 1](angle)


def _parity(i: int, j: int, k: int) -> int:
    """+1 if the distinct zero-based axes (i, j, k) are a cyclic permutation of (0, 1, 2), else -1."""
    return 1 if (j - i) % 3 == 1 else -1


def _third_axis(i: int, j: int) -> int:
    return 3 - i - j


def dcm_from_euler(seq: str, angles: Any) -> Any:
    """Rotation matrix of an Euler-angle sequence (eqs. 2.28-2.29).

    Parameters
    ----------
    seq : str
        One of :data:`EULER_SEQUENCES`, e.g. ``"321"`` (first rotation about axis 3).
    angles : array_like (..., 3) or CasADi 3-vector
        ``[theta1, theta2, theta3]``: the angles of the first, second and third rotation [rad].

    Returns
    -------
    C : numpy.ndarray (..., 3, 3) or CasADi 3x3
        ``C = C_{a3}(theta3) C_{a2}(theta2) C_{a1}(theta1)`` mapping reference to body components [-].
        For ``"321"`` with ``[psi, theta, phi]`` this is ``C1(phi) C2(theta) C3(psi)`` (eq. 2.29); for
        ``"313"`` it is eq. 2.28.
    """
    a1, a2, a3 = _parse_sequence(seq)
    t1, t2, t3 = _vector(angles, 3, "angles")
    return B.matmul(_ELEMENTARY[a3](t3), B.matmul(_ELEMENTARY[a2](t2), _ELEMENTARY[a1](t1)))


def euler_from_dcm(
    seq: str,
    C: Any,
    *,
    on_singularity: str = "warn",
    tol: float = 1e-7,
    orthogonality_tol: float = ORTHOGONALITY_TOL,
) -> Any:
    """Euler angles of a rotation matrix, for any of the twelve sequences, with gimbal-lock detection.

    The extraction is written once for all sequences from the axis indices (generalizing eq. 2.28 and its
    inverse): with ``i, j`` the first two axes, ``k`` the remaining axis and ``eps`` the parity of
    ``(i, j, k)``, the middle angle comes from the row/column of ``C`` that does not depend on the outer
    angles, and the outer angles from two-argument arctangents of the adjacent entries.

    Gimbal lock (eq. 2.30) occurs when ``cos(theta2) = 0`` (asymmetric sequences) or ``sin(theta2) = 0``
    (symmetric sequences): only the sum or difference of the outer angles is defined. The lock is
    detected when that sine/cosine, computed from ``C``, is below ``tol``; there the documented convention
    is **``theta3 = 0``** and ``theta1`` carries the whole outer rotation, so that
    ``dcm_from_euler(seq, angles)`` still reproduces ``C``.

    Parameters
    ----------
    seq : str
        One of :data:`EULER_SEQUENCES`.
    C : array_like (..., 3, 3) or CasADi 3x3
        Rotation matrix, reference to body components [-]. Numeric input must be proper orthogonal
        within ``orthogonality_tol``.
    on_singularity : {"warn", "raise", "ignore"}
        Numeric input at gimbal lock: emit :class:`~flightsym.errors.GimbalLockWarning`, raise
        :class:`~flightsym.errors.SingularityError`, or silently apply the convention. For CasADi input no
        detection is reported (symbolic values cannot be inspected); the ``theta3 = 0`` convention is still
        applied through ``if_else`` with the same ``tol``.
    tol : float
        Lock threshold on ``|cos theta2|`` (asymmetric) or ``|sin theta2|`` (symmetric) [-].
    orthogonality_tol : float
        Tolerance of the rotation-matrix validation of numeric input [-].

    Returns
    -------
    angles : numpy.ndarray (..., 3) or CasADi 3x1
        ``[theta1, theta2, theta3]`` [rad]; ``theta1, theta3`` in ``(-pi, pi]``, ``theta2`` in
        ``[-pi/2, pi/2]`` (asymmetric) or ``[0, pi]`` (symmetric).
    """
    a1, a2, a3 = _parse_sequence(seq)
    _check_on_singularity(on_singularity)
    C = check_rotation_matrix(C, tol=orthogonality_tol)
    c = B.matrix_entries(C)
    i, j = a1, a2
    k = _third_axis(i, j)
    eps = _parity(i, j, k)
    if a1 == a3:  # symmetric: C[i, i] = cos(theta2)
        lock_metric = B.sqrt(c[i][j] ** 2 + c[i][k] ** 2)
        t2 = B.arctan2(lock_metric, c[i][i])
        t1 = B.arctan2(c[i][j], -eps * c[i][k])
        t3 = B.arctan2(c[j][i], eps * c[k][i])
    else:  # asymmetric: C[k, i] = eps sin(theta2)
        lock_metric = B.sqrt(c[k][j] ** 2 + c[k][k] ** 2)
        t2 = B.arctan2(eps * c[k][i], lock_metric)
        t1 = B.arctan2(-eps * c[k][j], c[k][k])
        t3 = B.arctan2(-eps * c[j][i], c[i][i])
    # With theta3 = 0, C = C_j(theta2) C_i(theta1), whose row j is row j of C_i(theta1).
    t1_lock = B.arctan2(eps * c[j][k], c[j][j])
    locked = lock_metric < tol
    if _is_numeric(C) and on_singularity != "ignore":
        n_locked = int(np.count_nonzero(locked))
        if n_locked:
            msg = (
                f"gimbal lock in Euler sequence {seq!r} at {n_locked} attitude(s) (eq. 2.30): "
                f"{'|sin' if a1 == a3 else '|cos'} theta2| < {tol:g}; only the combination of the outer "
                "angles is defined, returning theta3 = 0"
            )
            if on_singularity == "raise":
                raise SingularityError(msg)
            warnings.warn(msg, GimbalLockWarning, stacklevel=2)
    t1 = B.if_else(locked, t1_lock, t1)
    t3 = B.if_else(locked, B.zeros_like_scalar(t3), t3)
    return B.vector([t1, t2, t3])


# ----------------------------------------------------------------------------------------------------------
# Quaternion (eqs. 2.34-2.45)
# ----------------------------------------------------------------------------------------------------------


def _canonical(q1, q2, q3, q4) -> Any:
    """Flip the sign so that ``q4 >= 0``."""
    s = B.if_else(q4 < 0, -1 + 0 * q4, 1 + 0 * q4)
    return B.vector([s * q1, s * q2, s * q3, s * q4])


def quat_normalize(q: Any, *, canonical: bool = True) -> Any:
    """Scale a quaternion to unit norm (eq. 2.36) and, by default, to the canonical sign ``q4 >= 0``.

    Parameters
    ----------
    q : array_like (..., 4) or CasADi 4-vector
        Nonzero quaternion, vector part first [-].
    canonical : bool
        Also flip the sign so that ``q4 >= 0`` (``q`` and ``-q`` are the same attitude). Pass ``False`` to
        keep the sign, e.g. when renormalizing a continuously integrated quaternion.

    Returns
    -------
    numpy.ndarray (..., 4) or CasADi 4x1
        The unit quaternion.
    """
    q1, q2, q3, q4 = _quat(q, unit=False)
    n = B.sqrt(q1 * q1 + q2 * q2 + q3 * q3 + q4 * q4)
    if _is_numeric(n) and np.any(n == 0.0):
        raise RotationError("q has zero norm and cannot be normalized to an attitude quaternion")
    comps = [q1 / n, q2 / n, q3 / n, q4 / n]
    return _canonical(*comps) if canonical else B.vector(comps)


def dcm_from_quat(q: Any, *, tol: float = ORTHOGONALITY_TOL) -> Any:
    """Rotation matrix of a unit quaternion (eqs. 2.37-2.39).

    ``C = (q4^2 - q^T q) I + 2 q q^T - 2 q4 S(q)``, written out element by element as eq. 2.39.

    Parameters
    ----------
    q : array_like (..., 4) or CasADi 4-vector
        Unit quaternion ``[q1, q2, q3, q4]``, scalar last [-]. Numeric input must have unit norm within
        ``tol`` (:class:`~flightsym.errors.RotationError` otherwise).
    tol : float
        Unit-norm tolerance [-].

    Returns
    -------
    C : numpy.ndarray (..., 3, 3) or CasADi 3x3
        Rotation matrix, reference to body components [-].
    """
    q1, q2, q3, q4 = _quat(q, tol=tol)
    return B.matrix(
        [
            [q1 * q1 - q2 * q2 - q3 * q3 + q4 * q4, 2 * (q1 * q2 + q3 * q4), 2 * (q1 * q3 - q2 * q4)],
            [2 * (q1 * q2 - q3 * q4), -q1 * q1 + q2 * q2 - q3 * q3 + q4 * q4, 2 * (q2 * q3 + q1 * q4)],
            [2 * (q1 * q3 + q2 * q4), 2 * (q2 * q3 - q1 * q4), -q1 * q1 - q2 * q2 + q3 * q3 + q4 * q4],
        ]
    )


def quat_from_dcm(C: Any, *, orthogonality_tol: float = ORTHOGONALITY_TOL) -> Any:
    """Quaternion of a rotation matrix, well conditioned for every attitude (eqs. 2.40-2.43).

    The four squared magnitudes ``4 q4^2 = 1 + trace C`` and ``4 q_i^2 = 1 + 2 c_ii - trace C`` are formed,
    and the branch dividing by the largest of ``q1..q4`` is used (eq. 2.40-2.41 when ``q4`` is largest,
    eq. 2.42-2.43 when ``q1`` is, and their analogues for ``q2``, ``q3``). The largest magnitude is at least
    ``1/2``, so no branch divides by a small number, including at ``q4 = 0`` (rotations by ``pi``). The
    CasADi path selects the branch with ``if_else``. The result is normalized and given the sign ``q4 >= 0``.

    Parameters
    ----------
    C : array_like (..., 3, 3) or CasADi 3x3
        Rotation matrix, reference to body components [-].
    orthogonality_tol : float
        Tolerance of the rotation-matrix validation of numeric input [-].

    Returns
    -------
    q : numpy.ndarray (..., 4) or CasADi 4x1
        Canonical unit quaternion ``[q1, q2, q3, q4]`` [-].
    """
    C = check_rotation_matrix(C, tol=orthogonality_tol)
    c = B.matrix_entries(C)
    tr = c[0][0] + c[1][1] + c[2][2]
    r4 = 1 + tr
    r1 = 1 + 2 * c[0][0] - tr
    r2 = 1 + 2 * c[1][1] - tr
    r3 = 1 + 2 * c[2][2] - tr

    # The selected radicand is >= 1; clamping keeps the other (discarded) branches finite.
    def four_q(r):
        return 2 * B.sqrt(B.fmax(r, 0.25))

    d4, d1, d2, d3 = four_q(r4), four_q(r1), four_q(r2), four_q(r3)
    branch4 = [(c[1][2] - c[2][1]) / d4, (c[2][0] - c[0][2]) / d4, (c[0][1] - c[1][0]) / d4, d4 / 4]
    branch1 = [d1 / 4, (c[0][1] + c[1][0]) / d1, (c[2][0] + c[0][2]) / d1, (c[1][2] - c[2][1]) / d1]
    branch2 = [(c[0][1] + c[1][0]) / d2, d2 / 4, (c[1][2] + c[2][1]) / d2, (c[2][0] - c[0][2]) / d2]
    branch3 = [(c[2][0] + c[0][2]) / d3, (c[1][2] + c[2][1]) / d3, d3 / 4, (c[0][1] - c[1][0]) / d3]
    use4 = B.logical_and(B.logical_and(r4 >= r1, r4 >= r2), r4 >= r3)
    use1 = B.logical_and(r1 >= r2, r1 >= r3)
    use2 = r2 >= r3
    comps = [
        B.if_else(use4, b4, B.if_else(use1, b1, B.if_else(use2, b2, b3)))
        for b4, b1, b2, b3 in zip(branch4, branch1, branch2, branch3, strict=True)
    ]
    n = B.sqrt(sum(x * x for x in comps))
    return _canonical(*[x / n for x in comps])


def quat_multiply(q2: Any, q1: Any) -> Any:
    """Compose two attitudes: the quaternion of ``dcm_from_quat(q2) @ dcm_from_quat(q1)`` (eqs. 2.44-2.45).

    ``q1`` is the first rotation (reference to intermediate frame) and ``q2`` the second (intermediate to
    body), matching the order of the matrix product; eq. 2.45 with ``q' = q2``, ``q = q1``:
    ``vec = q4' q + q4 q' - q' x q``, ``scalar = q4' q4 - q' . q``. The result is neither normalized nor
    sign-canonicalized.

    Parameters
    ----------
    q2, q1 : array_like (..., 4) or CasADi 4-vector
        Quaternions, scalar last [-] (broadcast against each other for numpy).

    Returns
    -------
    numpy.ndarray (..., 4) or CasADi 4x1
    """
    a1, a2, a3, a4 = _quat(q2, "q2", unit=False)
    b1, b2, b3, b4 = _quat(q1, "q1", unit=False)
    return B.vector(
        [
            a4 * b1 + a3 * b2 - a2 * b3 + a1 * b4,
            -a3 * b1 + a4 * b2 + a1 * b3 + a2 * b4,
            a2 * b1 - a1 * b2 + a4 * b3 + a3 * b4,
            -a1 * b1 - a2 * b2 - a3 * b3 + a4 * b4,
        ]
    )


def quat_conjugate(q: Any) -> Any:
    """Conjugate ``[-q_vec, q4]``; for a unit quaternion the inverse attitude (``C^T``)."""
    q1, q2, q3, q4 = _quat(q, unit=False)
    return B.vector([-q1, -q2, -q3, q4])


def quat_to_scalar_first(q: Any) -> Any:
    """Reorder ``[q1, q2, q3, q4]`` (scalar last, this library) to ``[q4, q1, q2, q3]`` (scalar first)."""
    q1, q2, q3, q4 = _quat(q, unit=False)
    return B.vector([q4, q1, q2, q3])


def quat_from_scalar_first(p: Any) -> Any:
    """Reorder a scalar-first quaternion ``[w, x, y, z]`` to this library's ``[x, y, z, w]``."""
    w, x, y, z = _vector(p, 4, "p")
    return B.vector([x, y, z, w])


def _quat_elementary(axis: int, angle) -> list:
    half = 0.5 * angle
    s, c = B.sin(half), B.cos(half)
    zero = 0 * s
    comps = [zero, zero, zero, c]
    comps[axis] = s
    return comps


def quat_from_euler(seq: str, angles: Any) -> Any:
    """Canonical quaternion (``q4 >= 0``) of an Euler-angle sequence.

    The product of the elementary quaternions ``[e_a sin(theta/2), cos(theta/2)]`` (eq. 2.35) in the order
    of the rotation matrices (eq. 2.45), so that
    ``dcm_from_quat(quat_from_euler(seq, a)) == dcm_from_euler(seq, a)``.

    Parameters
    ----------
    seq : str
        One of :data:`EULER_SEQUENCES`.
    angles : array_like (..., 3) or CasADi 3-vector
        ``[theta1, theta2, theta3]`` [rad].

    Returns
    -------
    numpy.ndarray (..., 4) or CasADi 4x1
    """
    a1, a2, a3 = _parse_sequence(seq)
    t1, t2, t3 = _vector(angles, 3, "angles")
    q = quat_multiply(
        B.vector(_quat_elementary(a3, t3)),
        quat_multiply(B.vector(_quat_elementary(a2, t2)), B.vector(_quat_elementary(a1, t1))),
    )
    return _canonical(*B.components(q, 4))


def euler_from_quat(
    seq: str, q: Any, *, on_singularity: str = "warn", tol: float = 1e-7, norm_tol: float = ORTHOGONALITY_TOL
) -> Any:
    """Euler angles of a unit quaternion (through :func:`dcm_from_quat` and :func:`euler_from_dcm`).

    Parameters
    ----------
    seq : str
        One of :data:`EULER_SEQUENCES`.
    q : array_like (..., 4) or CasADi 4-vector
        Unit quaternion, scalar last [-].
    on_singularity, tol
        Gimbal-lock handling, as in :func:`euler_from_dcm` (``theta3 = 0`` at lock).
    norm_tol : float
        Unit-norm tolerance for numeric ``q`` [-].

    Returns
    -------
    numpy.ndarray (..., 3) or CasADi 3x1
        ``[theta1, theta2, theta3]`` [rad].
    """
    _parse_sequence(seq)
    _check_on_singularity(on_singularity)
    C = dcm_from_quat(q, tol=norm_tol)
    return euler_from_dcm(seq, C, on_singularity=on_singularity, tol=tol, orthogonality_tol=10 * norm_tol)


# ----------------------------------------------------------------------------------------------------------
# Euler axis / principal angle
# ----------------------------------------------------------------------------------------------------------


def _unit_axis(e: Any, tol: float) -> list:
    comps = _vector(e, 3, "e")
    if _is_numeric(*comps):
        n = np.sqrt(sum(x * x for x in comps))
        if np.any(np.abs(n - 1.0) > tol):
            worst = float(np.asarray(n).flat[int(np.argmax(np.abs(n - 1.0)))])
            raise RotationError(f"Euler axis e must be a unit vector: |e| = {worst:.9g} (tolerance {tol:g})")
    return comps


def quat_from_axis_angle(e: Any, Phi: Any, *, tol: float = ORTHOGONALITY_TOL) -> Any:
    """Canonical quaternion ``[e sin(Phi/2), cos(Phi/2)]`` (sign flipped if ``q4 < 0``) (eq. 2.35).

    Parameters
    ----------
    e : array_like (..., 3) or CasADi 3-vector
        Unit Euler axis [-] (numeric input must have unit norm within ``tol``).
    Phi : array_like (...) or CasADi scalar
        Principal angle [rad].
    """
    e1, e2, e3 = _unit_axis(e, tol)
    Phi = chk.scalar("Phi", Phi)
    s, c = B.sin(0.5 * Phi), B.cos(0.5 * Phi)
    return _canonical(e1 * s, e2 * s, e3 * s, c + 0 * e1)


def dcm_from_axis_angle(e: Any, Phi: Any, *, tol: float = ORTHOGONALITY_TOL) -> Any:
    """Rotation matrix of a rotation by the principal angle ``Phi`` about the Euler axis ``e``.

    ``C = cos(Phi) I + (1 - cos Phi) e e^T - sin(Phi) S(e)`` (eq. 2.37 with eq. 2.35 substituted); it
    satisfies ``C e = e`` and ``cos Phi = (trace C - 1) / 2`` (section 2.3).

    Parameters
    ----------
    e : array_like (..., 3) or CasADi 3-vector
        Unit Euler axis [-] (numeric input must have unit norm within ``tol``).
    Phi : array_like (...) or CasADi scalar
        Principal angle [rad].

    Returns
    -------
    numpy.ndarray (..., 3, 3) or CasADi 3x3
    """
    e1, e2, e3 = _unit_axis(e, tol)
    Phi = chk.scalar("Phi", Phi)
    c, s = B.cos(Phi), B.sin(Phi)
    v = 1 - c
    return B.matrix(
        [
            [c + v * e1 * e1, v * e1 * e2 + s * e3, v * e1 * e3 - s * e2],
            [v * e2 * e1 - s * e3, c + v * e2 * e2, v * e2 * e3 + s * e1],
            [v * e3 * e1 + s * e2, v * e3 * e2 - s * e1, c + v * e3 * e3],
        ]
    )


def axis_angle_from_quat(q: Any, *, tol: float = ORTHOGONALITY_TOL) -> tuple[Any, Any]:
    """Euler axis and principal angle of a unit quaternion.

    ``Phi = 2 atan2(|q_vec|, |q4|)`` in ``[0, pi]`` and ``e = sign(q4) q_vec / |q_vec|``, accurate for all
    angles. For ``Phi = 0`` the axis is undefined and the convention ``e = [1, 0, 0]`` is returned.

    Returns
    -------
    e : numpy.ndarray (..., 3) or CasADi 3x1
        Unit Euler axis [-].
    Phi : numpy.ndarray (...) or CasADi scalar
        Principal angle [rad], in ``[0, pi]``.
    """
    q1, q2, q3, q4 = _quat(q, tol=tol)
    s = B.if_else(q4 < 0, -1 + 0 * q4, 1 + 0 * q4)
    q1, q2, q3, q4 = s * q1, s * q2, s * q3, s * q4
    n = B.sqrt(q1 * q1 + q2 * q2 + q3 * q3)
    Phi = 2 * B.arctan2(n, q4)
    zero = n == 0
    safe = B.if_else(zero, 1 + 0 * n, n)
    e = [
        B.if_else(zero, 1 + 0 * n, q1 / safe),
        B.if_else(zero, 0 * n, q2 / safe),
        B.if_else(zero, 0 * n, q3 / safe),
    ]
    return B.vector(e), Phi


def axis_angle_from_dcm(C: Any, *, orthogonality_tol: float = ORTHOGONALITY_TOL) -> tuple[Any, Any]:
    """Euler axis ``e`` (``C e = e``) and principal angle ``Phi`` (``cos Phi = (trace C - 1)/2``) of ``C``.

    Computed through the best-conditioned quaternion branch (:func:`quat_from_dcm`) rather than from the
    trace, so both the angle and the axis stay accurate near ``Phi = 0`` and ``Phi = pi``. At ``Phi = pi``
    ``e`` and ``-e`` describe the same attitude; at ``Phi = 0`` the convention ``e = [1, 0, 0]`` is used.

    Returns
    -------
    e : numpy.ndarray (..., 3) or CasADi 3x1
        Unit Euler axis [-].
    Phi : numpy.ndarray (...) or CasADi scalar
        Principal angle [rad], in ``[0, pi]``.
    """
    return axis_angle_from_quat(quat_from_dcm(C, orthogonality_tol=orthogonality_tol), tol=1e-9)


# ----------------------------------------------------------------------------------------------------------
# Rodrigues (Gibbs) vector and modified Rodrigues parameters
# ----------------------------------------------------------------------------------------------------------


def _rodrigues_like_dcm(p1, p2, p3, a, b, d):
    """The matrix ``a I + (2 / d) p p^T - b S(p)`` written out (shared by the Gibbs and MRP forms)."""
    return B.matrix(
        [
            [a + 2 * p1 * p1 / d, 2 * p1 * p2 / d + b * p3, 2 * p1 * p3 / d - b * p2],
            [2 * p2 * p1 / d - b * p3, a + 2 * p2 * p2 / d, 2 * p2 * p3 / d + b * p1],
            [2 * p3 * p1 / d + b * p2, 2 * p3 * p2 / d - b * p1, a + 2 * p3 * p3 / d],
        ]
    )


def dcm_from_rodrigues(g: Any) -> Any:
    """Rotation matrix of a Rodrigues (Gibbs) vector ``g = e tan(Phi/2)``.

    ``C = [(1 - g^T g) I + 2 g g^T - 2 S(g)] / (1 + g^T g)`` (eq. 2.37 with ``q = g q4``,
    ``q4^2 = 1 / (1 + g^T g)``).

    Parameters
    ----------
    g : array_like (..., 3) or CasADi 3-vector
        Rodrigues parameters [-].

    Returns
    -------
    numpy.ndarray (..., 3, 3) or CasADi 3x3
    """
    g1, g2, g3 = _vector(g, 3, "g")
    d = 1 + g1 * g1 + g2 * g2 + g3 * g3
    return _rodrigues_like_dcm(g1, g2, g3, (2 - d) / d, 2 / d, d)


def quat_from_rodrigues(g: Any) -> Any:
    """Canonical quaternion ``[g, 1] / sqrt(1 + g^T g)`` of a Rodrigues vector."""
    g1, g2, g3 = _vector(g, 3, "g")
    q4 = 1 / B.sqrt(1 + g1 * g1 + g2 * g2 + g3 * g3)
    return B.vector([g1 * q4, g2 * q4, g3 * q4, q4])


def rodrigues_from_quat(q: Any, *, tol: float = ORTHOGONALITY_TOL) -> Any:
    """Rodrigues vector ``g = q_vec / q4`` (independent of the sign of ``q``).

    Raises :class:`~flightsym.errors.SingularityError` for numeric ``q`` with ``q4 = 0`` (principal angle
    ``pi``), where the Gibbs vector is infinite.
    """
    q1, q2, q3, q4 = _quat(q, tol=tol)
    if _is_numeric(q4) and np.any(q4 == 0.0):
        raise SingularityError("Rodrigues (Gibbs) vector is infinite for a rotation by pi (q4 = 0)")
    return B.vector([q1 / q4, q2 / q4, q3 / q4])


def rodrigues_from_dcm(C: Any, *, orthogonality_tol: float = ORTHOGONALITY_TOL) -> Any:
    """Rodrigues vector ``e tan(Phi/2)`` of a rotation matrix (singular at ``Phi = pi``, see
    :func:`rodrigues_from_quat`)."""
    return rodrigues_from_quat(quat_from_dcm(C, orthogonality_tol=orthogonality_tol), tol=1e-9)


def dcm_from_mrp(sigma: Any) -> Any:
    """Rotation matrix of modified Rodrigues parameters ``sigma = e tan(Phi/4)``.

    ``C = I + [8 S(sigma)^2 - 4 (1 - sigma^T sigma) S(sigma)] / (1 + sigma^T sigma)^2`` (eq. 2.37 with
    ``q = 2 sigma / (1 + s2)``, ``q4 = (1 - s2) / (1 + s2)``, ``s2 = sigma^T sigma``). A parameter set and its
    shadow (:func:`mrp_shadow`) give the same matrix.

    Parameters
    ----------
    sigma : array_like (..., 3) or CasADi 3-vector
        MRP [-].

    Returns
    -------
    numpy.ndarray (..., 3, 3) or CasADi 3x3
    """
    s1, s2, s3 = _vector(sigma, 3, "sigma")
    n2 = s1 * s1 + s2 * s2 + s3 * s3
    d = 1 + n2
    q4 = (1 - n2) / d
    # In terms of the quaternion q = 2 sigma / d: C = (q4^2 - q.q) I + 2 q q^T - 2 q4 S(q).
    a = q4 * q4 - 4 * n2 / (d * d)
    b = 4 * q4 / d
    return _rodrigues_like_dcm(s1, s2, s3, a, b, d * d / 4)


def quat_from_mrp(sigma: Any) -> Any:
    """Canonical quaternion of MRP: ``[2 sigma, 1 - s2] / (1 + s2)``, sign flipped if ``s2 > 1``."""
    s1, s2, s3 = _vector(sigma, 3, "sigma")
    n2 = s1 * s1 + s2 * s2 + s3 * s3
    d = 1 + n2
    return _canonical(2 * s1 / d, 2 * s2 / d, 2 * s3 / d, (1 - n2) / d)


def mrp_from_quat(q: Any, *, tol: float = ORTHOGONALITY_TOL) -> Any:
    """MRP ``sigma = q_vec / (1 + q4)`` of a unit quaternion.

    The sign of ``q`` selects the set: ``q4 >= 0`` gives ``|sigma| <= 1``, ``q4 < 0`` the shadow set
    ``|sigma| > 1``. Raises :class:`~flightsym.errors.SingularityError` for numeric ``q = [0, 0, 0, -1]``.
    """
    q1, q2, q3, q4 = _quat(q, tol=tol)
    d = 1 + q4
    if _is_numeric(d) and np.any(d == 0.0):
        raise SingularityError("MRP are infinite for q4 = -1; use the canonical quaternion (q4 >= 0)")
    return B.vector([q1 / d, q2 / d, q3 / d])


def mrp_from_dcm(C: Any, *, orthogonality_tol: float = ORTHOGONALITY_TOL) -> Any:
    """MRP of a rotation matrix, from the canonical quaternion, so ``|sigma| <= 1`` (``Phi <= pi``)."""
    return mrp_from_quat(quat_from_dcm(C, orthogonality_tol=orthogonality_tol), tol=1e-9)


def mrp_shadow(sigma: Any) -> Any:
    """Shadow MRP ``-sigma / (sigma^T sigma)``: the same attitude, principal angle ``Phi - 2 pi``.

    Undefined for ``sigma = 0``: numeric input raises :class:`~flightsym.errors.SingularityError`.
    """
    s1, s2, s3 = _vector(sigma, 3, "sigma")
    n2 = s1 * s1 + s2 * s2 + s3 * s3
    if _is_numeric(n2) and np.any(n2 == 0.0):
        raise SingularityError("the shadow of sigma = 0 is at infinity")
    return B.vector([-s1 / n2, -s2 / n2, -s3 / n2])


def mrp_switch(sigma: Any, threshold: float = 1.0) -> Any:
    """Replace MRP by their shadow set where ``|sigma| > threshold``, keeping ``|sigma| <= 1``.

    Parameters
    ----------
    sigma : array_like (..., 3) or CasADi 3-vector
        MRP [-].
    threshold : float
        Switching radius, ``>= 1`` (``1`` is the usual choice, switching at ``Phi = pi``) [-].

    Returns
    -------
    numpy.ndarray (..., 3) or CasADi 3x1
        ``sigma`` where ``|sigma| <= threshold``, else ``mrp_shadow(sigma)``; same attitude.
    """
    if not threshold >= 1.0:
        raise RotationError(f"MRP switching threshold must be >= 1, got {threshold!r}")
    s1, s2, s3 = _vector(sigma, 3, "sigma")
    n2 = s1 * s1 + s2 * s2 + s3 * s3
    switch = n2 > threshold * threshold
    safe = B.if_else(switch, n2, 1 + 0 * n2)
    return B.vector([B.if_else(switch, -x / safe, x) for x in (s1, s2, s3)])
