"""Tests of flightsym.rotations (reference chapter section 2.3, eqs. 2.25-2.45).

Oracle: ``scipy.spatial.transform.Rotation`` (scipy 1.17), plus the chapter's printed matrices.

scipy convention mapping (worked out once, used throughout):
  * Our elementary rotations are *passive* (frame) rotations: ``C_a(t) = R_a(t).T`` where ``R_a`` is scipy's
    active rotation about axis ``a`` (compare eq. 2.25 with ``Rotation.from_euler("x", t).as_matrix()``).
  * ``dcm_from_euler(seq, [t1, t2, t3]) = C_a3(t3) C_a2(t2) C_a1(t1) = (R_a1(t1) R_a2(t2) R_a3(t3)).T``, and
    ``R_a1 R_a2 R_a3`` is scipy's *intrinsic* (upper-case) sequence, so
    ``C = Rotation.from_euler("ZYX", [t1, t2, t3]).as_matrix().T`` for ``seq = "321"``.
  * The same Rotation object holds our quaternion: scipy's scalar-last ``as_quat()`` has the same four numbers
    (up to sign), and ``Rotation.from_quat(q).as_matrix() = dcm_from_quat(q).T``. Likewise scipy's
    ``as_mrp()`` / ``as_rotvec()`` give our MRP / ``e * Phi``.
  * Composition: ``C(q2) C(q1) = R2.T R1.T = (R1 R2).T``, i.e. ``quat_multiply(q2, q1)`` is ``(r1 * r2)``.
"""

from __future__ import annotations

import warnings

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from flightsym import rotations as rot
from flightsym.errors import (
    FlightsymError,
    GimbalLockWarning,
    NonFiniteInputError,
    RotationError,
    ShapeError,
    SingularityError,
)

SEQS = rot.EULER_SEQUENCES
SYMMETRIC = [s for s in SEQS if s[0] == s[2]]
ASYMMETRIC = [s for s in SEQS if s[0] != s[2]]
HYP = settings(max_examples=150, deadline=None, derandomize=True)
TIGHT = 1e-12  # round-off level for O(1) matrix entries


def scipy_seq(seq: str) -> str:
    """Intrinsic scipy axis string for our sequence ("321" -> "ZYX")."""
    return "".join("XYZ"[int(ch) - 1] for ch in seq)


def scipy_dcm(seq: str, angles) -> np.ndarray:
    return np.swapaxes(Rotation.from_euler(scipy_seq(seq), angles).as_matrix(), -1, -2)


def random_angles(rng, seq: str, n: int, margin: float = 0.05) -> np.ndarray:
    a = rng.uniform(-np.pi, np.pi, size=(n, 3))
    if seq[0] == seq[2]:
        a[:, 1] = rng.uniform(margin, np.pi - margin, size=n)
    else:
        a[:, 1] = rng.uniform(-np.pi / 2 + margin, np.pi / 2 - margin, size=n)
    return a


def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def same_quat(p, q, atol=TIGHT):
    """Quaternions equal up to the sign ambiguity (eq. 2.41)."""
    p, q = np.asarray(p), np.asarray(q)
    return min(np.max(np.abs(p - q)), np.max(np.abs(p + q))) <= atol


def ca_eval(fn, shapes, values):
    """Evaluate ``fn`` on CasADi SX symbols through a casadi.Function; returns numpy outputs (tuple)."""
    syms = [ca.SX.sym(f"x{i}", *shape) for i, shape in enumerate(shapes)]
    out = fn(*syms)
    outs = list(out) if isinstance(out, tuple) else [out]
    F = ca.Function("F", syms, outs)
    res = F(
        *[
            ca.DM(np.asarray(v, dtype=float).reshape(shape, order="F"))
            for v, shape in zip(values, shapes, strict=True)
        ]
    )
    res = res if isinstance(res, (list, tuple)) else [res]
    return tuple(np.array(r.full()).squeeze() for r in res)


# ------------------------------------------------------------------------------------------ elementary, Euler


@pytest.mark.parametrize("axis", [1, 2, 3])
def test_elementary_rotations_are_transposed_scipy_active_rotations(axis):
    t = np.linspace(-3, 3, 7)
    expected = np.swapaxes(Rotation.from_euler("xyz"[axis - 1], t[:, None]).as_matrix(), -1, -2)
    np.testing.assert_allclose(rot.elementary_rotation(axis, t), expected, atol=TIGHT)
    np.testing.assert_allclose((rot.C1, rot.C2, rot.C3)[axis - 1](t), expected, atol=TIGHT)


def test_chapter_printed_matrices_eq_2_28_and_2_29():
    # Eq. 2.28 (sequence 313) and eq. 2.29 (sequence 321) typed in from the chapter.
    Psi, Th, sg = 0.7, 1.1, -0.4
    cP, sP, cT, sT, cs, ss = np.cos(Psi), np.sin(Psi), np.cos(Th), np.sin(Th), np.cos(sg), np.sin(sg)
    C313 = np.array(
        [
            [cP * cs - sP * ss * cT, sP * cs + cP * ss * cT, ss * sT],
            [-(cP * ss + sP * cs * cT), -sP * ss + cP * cs * cT, cs * sT],
            [sP * sT, -cP * sT, cT],
        ]
    )
    np.testing.assert_allclose(rot.dcm_from_euler("313", [Psi, Th, sg]), C313, atol=TIGHT)
    C321 = np.array(
        [
            [cT * cP, cT * sP, -sT],
            [ss * sT * cP - cs * sP, ss * sT * sP + cs * cP, ss * cT],
            [cs * sT * cP + ss * sP, cs * sT * sP - ss * cP, cs * cT],
        ]
    )
    np.testing.assert_allclose(rot.dcm_from_euler("321", [Psi, Th, sg]), C321, atol=TIGHT)
    np.testing.assert_allclose(
        rot.dcm_from_euler("321", [Psi, Th, sg]), rot.C1(sg) @ rot.C2(Th) @ rot.C3(Psi), atol=TIGHT
    )


@pytest.mark.parametrize("seq", SEQS)
def test_dcm_from_euler_matches_scipy_all_sequences_and_is_batched(seq):
    rng = np.random.default_rng(int(seq))
    a = rng.uniform(-4, 4, size=(2, 5, 3))
    C = rot.dcm_from_euler(seq, a)
    assert C.shape == (2, 5, 3, 3)
    np.testing.assert_allclose(C, scipy_dcm(seq, a.reshape(-1, 3)).reshape(2, 5, 3, 3), atol=TIGHT)
    np.testing.assert_allclose(np.swapaxes(C, -1, -2) @ C, np.broadcast_to(np.eye(3), C.shape), atol=TIGHT)
    np.testing.assert_allclose(np.linalg.det(C), 1.0, atol=TIGHT)
    # a plain list is accepted
    np.testing.assert_allclose(rot.dcm_from_euler(seq, list(a[0, 0])), C[0, 0], atol=TIGHT)


@pytest.mark.parametrize("seq", SEQS)
def test_euler_from_dcm_matches_scipy_as_euler(seq):
    rng = np.random.default_rng(100 + int(seq))
    a = random_angles(rng, seq, 50)
    C = rot.dcm_from_euler(seq, a)
    ours = rot.euler_from_dcm(seq, C)
    theirs = Rotation.from_euler(scipy_seq(seq), a).as_euler(scipy_seq(seq))
    np.testing.assert_allclose(wrap(ours - theirs), 0.0, atol=1e-10)
    np.testing.assert_allclose(wrap(ours - a), 0.0, atol=1e-10)


@st.composite
def seq_and_angles(draw, margin=1e-3):
    seq = draw(st.sampled_from(SEQS))
    t1 = draw(st.floats(-np.pi, np.pi))
    t3 = draw(st.floats(-np.pi, np.pi))
    if seq[0] == seq[2]:
        t2 = draw(st.floats(margin, np.pi - margin))
    else:
        t2 = draw(st.floats(-np.pi / 2 + margin, np.pi / 2 - margin))
    return seq, np.array([t1, t2, t3])


@HYP
@given(seq_and_angles())
def test_property_euler_dcm_round_trip_away_from_lock(sa):
    seq, a = sa
    C = rot.dcm_from_euler(seq, a)
    back = rot.euler_from_dcm(seq, C, on_singularity="raise")
    # conditioning of the outer angles is ~eps / margin = 1e-13
    np.testing.assert_allclose(wrap(back - a), 0.0, atol=1e-9)
    np.testing.assert_allclose(rot.dcm_from_euler(seq, back), C, atol=TIGHT)
    # through the quaternion as well
    q = rot.quat_from_euler(seq, a)
    assert q[3] >= 0
    np.testing.assert_allclose(rot.dcm_from_quat(q), C, atol=TIGHT)
    np.testing.assert_allclose(wrap(rot.euler_from_quat(seq, q) - a), 0.0, atol=1e-9)


def lock_angles(seq: str, t1: float, t3: float, upper: bool) -> np.ndarray:
    if seq[0] == seq[2]:
        t2 = np.pi if upper else 0.0
    else:
        t2 = np.pi / 2 if upper else -np.pi / 2
    return np.array([t1, t2, t3])


@pytest.mark.parametrize("seq", SEQS)
@pytest.mark.parametrize("upper", [False, True])
def test_gimbal_lock_warns_and_uses_theta3_zero_convention(seq, upper):
    a = lock_angles(seq, 0.7, -0.4, upper)
    C = rot.dcm_from_euler(seq, a)
    with pytest.warns(GimbalLockWarning, match=seq):
        back = rot.euler_from_dcm(seq, C)
    assert back[2] == 0.0
    np.testing.assert_allclose(back[1], a[1], atol=1e-7)
    np.testing.assert_allclose(rot.dcm_from_euler(seq, back), C, atol=1e-12)
    with pytest.raises(SingularityError, match="gimbal lock"):
        rot.euler_from_dcm(seq, C, on_singularity="raise")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        quiet = rot.euler_from_dcm(seq, C, on_singularity="ignore")
    np.testing.assert_array_equal(quiet, back)
    # the CasADi path applies the same convention (no warning possible on symbols)
    (sym,) = ca_eval(lambda M: rot.euler_from_dcm(seq, M), [(3, 3)], [C])
    np.testing.assert_allclose(sym, back, atol=1e-12)


def test_gimbal_lock_in_a_batch_only_affects_locked_entries():
    a = np.array([[0.3, 0.2, 0.1], [0.3, np.pi / 2, 0.1], [-1.0, -0.5, 2.0]])
    C = rot.dcm_from_euler("321", a)
    with pytest.warns(GimbalLockWarning, match="1 attitude"):
        back = rot.euler_from_dcm("321", C)
    np.testing.assert_allclose(back[[0, 2]], a[[0, 2]], atol=1e-12)
    # at lock of 321 (theta = +pi/2) only psi - phi is defined: 0.3 - 0.1
    np.testing.assert_allclose(back[1], [0.2, np.pi / 2, 0.0], atol=1e-12)


def test_near_lock_outside_tolerance_is_resolved():
    a = np.array([0.5, np.pi / 2 - 1e-5, -0.3])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        back = rot.euler_from_dcm("321", rot.dcm_from_euler("321", a))
    np.testing.assert_allclose(back, a, atol=1e-9)  # error ~ eps / 1e-5


# ------------------------------------------------------------------------------------------------ quaternion


def test_dcm_from_quat_matches_chapter_eq_2_37_and_scipy():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(20, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    C = rot.dcm_from_quat(q)
    np.testing.assert_allclose(C, np.swapaxes(Rotation.from_quat(q).as_matrix(), -1, -2), atol=TIGHT)
    # eq. 2.37 in matrix form, evaluated independently
    for qi, Ci in zip(q, C, strict=True):
        v, s = qi[:3], qi[3]
        S = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        np.testing.assert_allclose(
            Ci, (s * s - v @ v) * np.eye(3) + 2 * np.outer(v, v) - 2 * s * S, atol=TIGHT
        )


def test_quat_from_dcm_matches_scipy_and_is_canonical():
    rng = np.random.default_rng(8)
    r = Rotation.random(200, random_state=rng)
    q = rot.quat_from_dcm(np.swapaxes(r.as_matrix(), -1, -2))
    assert np.all(q[:, 3] >= 0)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=TIGHT)
    ref = r.as_quat(canonical=False)
    ref = ref * np.where(ref[:, 3:] < 0, -1.0, 1.0)
    np.testing.assert_allclose(q, ref, atol=1e-12)


@st.composite
def unit_quaternions(draw):
    """Generic unit quaternions plus the hard cases q4 ~ 0 (rotations near pi) and q ~ identity."""
    v = np.array([draw(st.floats(-1, 1)) for _ in range(3)])
    if np.linalg.norm(v) < 1e-3:
        v = np.array([0.3, -0.8, 0.5])
    v = v / np.linalg.norm(v)
    kind = draw(st.sampled_from(["generic", "q4_zero", "near_pi", "near_identity"]))
    if kind == "generic":
        q4 = draw(st.floats(-1, 1))
    elif kind == "q4_zero":
        q4 = 0.0
    elif kind == "near_pi":
        q4 = draw(st.floats(-1e-8, 1e-8))
    else:
        q4 = 1 - draw(st.floats(0, 1e-10))
    return np.concatenate([v * np.sqrt(max(0.0, 1 - q4 * q4)), [q4]])


@HYP
@given(unit_quaternions())
def test_property_quat_dcm_round_trip_including_q4_zero(q):
    C = rot.dcm_from_quat(q)
    assert rot.is_rotation_matrix(C, tol=1e-12)
    back = rot.quat_from_dcm(C)
    assert back[3] >= 0
    assert same_quat(back, q, atol=1e-12)
    np.testing.assert_allclose(rot.dcm_from_quat(back), C, atol=TIGHT)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_quat_from_dcm_at_rotations_by_pi_each_branch_numpy_and_casadi(axis):
    e = np.zeros(3)
    e[axis] = 1.0
    e = 0.9 * e + 0.1 * np.array([0.2, -0.3, 0.4])
    e /= np.linalg.norm(e)
    for Phi in (np.pi, np.pi - 1e-9):
        C = rot.dcm_from_axis_angle(e, Phi)
        q = rot.quat_from_dcm(C)
        ref = Rotation.from_rotvec(e * Phi).as_quat()
        assert same_quat(q, ref, atol=1e-12)
        (qs,) = ca_eval(rot.quat_from_dcm, [(3, 3)], [C])
        np.testing.assert_allclose(qs, q, atol=1e-14)


def test_quat_multiply_is_matrix_composition_and_matches_scipy():
    rng = np.random.default_rng(9)
    r1, r2 = Rotation.random(10, random_state=rng), Rotation.random(10, random_state=rng)
    q1, q2 = r1.as_quat(), r2.as_quat()
    q21 = rot.quat_multiply(q2, q1)
    np.testing.assert_allclose(
        rot.dcm_from_quat(q21), rot.dcm_from_quat(q2) @ rot.dcm_from_quat(q1), atol=TIGHT
    )
    for a, b in zip(q21, (r1 * r2).as_quat(), strict=True):
        assert same_quat(a, b)
    # eq. 2.45 typed in for one pair (q' = q2 applied after q = q1)
    p, q = q2[0], q1[0]
    M = np.array(
        [
            [p[3], p[2], -p[1], p[0]],
            [-p[2], p[3], p[0], p[1]],
            [p[1], -p[0], p[3], p[2]],
            [-p[0], -p[1], -p[2], p[3]],
        ]
    )
    np.testing.assert_allclose(q21[0], M @ q, atol=TIGHT)


def test_quat_conjugate_inverse_and_scalar_first_converters():
    q = rot.quat_normalize([0.1, -0.5, 0.3, 0.7])
    np.testing.assert_allclose(rot.dcm_from_quat(rot.quat_conjugate(q)), rot.dcm_from_quat(q).T, atol=TIGHT)
    np.testing.assert_allclose(rot.quat_multiply(q, rot.quat_conjugate(q)), [0, 0, 0, 1], atol=TIGHT)
    p = rot.quat_to_scalar_first(q)
    np.testing.assert_array_equal(p, [q[3], q[0], q[1], q[2]])
    np.testing.assert_array_equal(rot.quat_from_scalar_first(p), q)
    # scipy's scalar_first option as the independent oracle
    r = Rotation.from_quat(q)
    np.testing.assert_allclose(r.as_quat(scalar_first=True), p, atol=TIGHT)


def test_quat_normalize_norm_and_sign():
    np.testing.assert_allclose(rot.quat_normalize([0, 0, 0, -2.0]), [0, 0, 0, 1])
    np.testing.assert_allclose(rot.quat_normalize([0, 0, 0, -2.0], canonical=False), [0, 0, 0, -1])
    q = rot.quat_normalize(np.array([[1.0, 2, 3, -4], [1, 1, 1, 1]]))
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=TIGHT)
    assert np.all(q[:, 3] >= 0)
    np.testing.assert_allclose(q[0], -np.array([1.0, 2, 3, -4]) / np.sqrt(30), atol=TIGHT)


@pytest.mark.parametrize("seq", SEQS)
def test_quat_from_euler_matches_scipy(seq):
    rng = np.random.default_rng(200 + int(seq))
    a = rng.uniform(-3, 3, size=(10, 3))
    q = rot.quat_from_euler(seq, a)
    ref = Rotation.from_euler(scipy_seq(seq), a).as_quat()
    for x, y in zip(q, ref, strict=True):
        assert same_quat(x, y)
    assert np.all(q[:, 3] >= 0)


# ---------------------------------------------------------------------------------------------- axis-angle


def test_dcm_from_axis_angle_matches_scipy_and_chapter_properties():
    rng = np.random.default_rng(10)
    e = rng.normal(size=(30, 3))
    e /= np.linalg.norm(e, axis=-1, keepdims=True)
    Phi = rng.uniform(0, np.pi, size=30)
    C = rot.dcm_from_axis_angle(e, Phi)
    np.testing.assert_allclose(
        C, np.swapaxes(Rotation.from_rotvec(e * Phi[:, None]).as_matrix(), -1, -2), atol=TIGHT
    )
    np.testing.assert_allclose(np.einsum("...ij,...j->...i", C, e), e, atol=TIGHT)  # C e = e
    np.testing.assert_allclose((np.trace(C, axis1=-2, axis2=-1) - 1) / 2, np.cos(Phi), atol=TIGHT)


@st.composite
def axis_and_angle(draw):
    v = np.array([draw(st.floats(-1, 1)) for _ in range(3)])
    if np.linalg.norm(v) < 1e-3:
        v = np.array([-0.2, 0.4, 0.9])
    e = v / np.linalg.norm(v)
    Phi = draw(
        st.one_of(
            st.floats(1e-3, np.pi - 1e-3),
            st.floats(1e-12, 1e-6),
            st.floats(np.pi - 1e-6, np.pi),
        )
    )
    return e, Phi


@HYP
@given(axis_and_angle())
def test_property_axis_angle_round_trip_near_zero_and_pi(ea):
    e, Phi = ea
    C = rot.dcm_from_axis_angle(e, Phi)
    e_back, Phi_back = rot.axis_angle_from_dcm(C)
    # the principal angle is recovered to round-off everywhere (the trace formula alone would lose
    # ~sqrt(eps) = 1e-8 near 0 and pi)
    np.testing.assert_allclose(Phi_back, Phi, atol=1e-13)
    # the axis is determined to ~ eps / sin(Phi/2) near Phi = 0 (the problem's own conditioning)
    axis_tol = max(1e-12, 4e-16 / np.sin(Phi / 2))
    if Phi > np.pi - 1e-6:
        assert min(np.max(np.abs(e_back - e)), np.max(np.abs(e_back + e))) <= 1e-7 + axis_tol
    else:
        np.testing.assert_allclose(e_back, e, atol=axis_tol)
    np.testing.assert_allclose(C @ e_back, e_back, atol=1e-12)
    np.testing.assert_allclose(rot.dcm_from_axis_angle(e_back, Phi_back), C, atol=1e-12)
    # scipy's rotation vector as independent oracle
    rv = Rotation.from_matrix(C.T).as_rotvec()
    np.testing.assert_allclose(np.linalg.norm(rv), Phi_back, atol=1e-9)


def test_axis_angle_identity_convention_and_quaternion_relation():
    e, Phi = rot.axis_angle_from_dcm(np.eye(3))
    np.testing.assert_array_equal(e, [1, 0, 0])
    assert Phi == 0.0
    q = rot.quat_from_axis_angle([0.0, 0.6, 0.8], 1.2)
    np.testing.assert_allclose(
        q, [0, 0.6 * np.sin(0.6), 0.8 * np.sin(0.6), np.cos(0.6)], atol=TIGHT
    )  # eq. 2.35
    e2, Phi2 = rot.axis_angle_from_quat(-q)
    np.testing.assert_allclose(e2, [0, 0.6, 0.8], atol=TIGHT)
    np.testing.assert_allclose(Phi2, 1.2, atol=TIGHT)


# ---------------------------------------------------------------------------------------- Rodrigues and MRP


def test_rodrigues_matches_half_angle_tangent_and_round_trips():
    rng = np.random.default_rng(11)
    e = rng.normal(size=(20, 3))
    e /= np.linalg.norm(e, axis=-1, keepdims=True)
    Phi = rng.uniform(0, 3.0, size=20)
    g = e * np.tan(Phi / 2)[:, None]  # Gibbs vector definition
    ref = np.swapaxes(Rotation.from_rotvec(e * Phi[:, None]).as_matrix(), -1, -2)
    np.testing.assert_allclose(rot.dcm_from_rodrigues(g), ref, atol=1e-12)
    np.testing.assert_allclose(rot.rodrigues_from_dcm(ref), g, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(rot.rodrigues_from_quat(rot.quat_from_rodrigues(g)), g, rtol=1e-12, atol=1e-14)


def test_mrp_matches_scipy_and_quarter_angle_tangent():
    rng = np.random.default_rng(12)
    r = Rotation.random(50, random_state=rng)
    C = np.swapaxes(r.as_matrix(), -1, -2)
    sigma = rot.mrp_from_dcm(C)
    np.testing.assert_allclose(sigma, r.as_mrp(), atol=1e-12)  # scipy returns the |sigma| <= 1 set
    assert np.all(np.linalg.norm(sigma, axis=-1) <= 1 + 1e-15)
    np.testing.assert_allclose(rot.dcm_from_mrp(r.as_mrp()), C, atol=TIGHT)
    e, Phi = rot.axis_angle_from_dcm(C)
    np.testing.assert_allclose(sigma, e * np.tan(Phi / 4)[:, None], atol=1e-12)
    np.testing.assert_allclose(rot.dcm_from_quat(rot.quat_from_mrp(sigma)), C, atol=TIGHT)
    np.testing.assert_allclose(rot.mrp_from_quat(rot.quat_from_dcm(C)), sigma, atol=TIGHT)


@HYP
@given(st.lists(st.floats(-3, 3), min_size=3, max_size=3).filter(lambda v: 1e-3 < np.linalg.norm(v) < 3))
def test_property_mrp_shadow_and_switching(v):
    sigma = np.array(v)
    C = rot.dcm_from_mrp(sigma)
    shadow = rot.mrp_shadow(sigma)
    np.testing.assert_allclose(rot.dcm_from_mrp(shadow), C, atol=1e-12)
    np.testing.assert_allclose(rot.mrp_shadow(shadow), sigma, rtol=1e-12, atol=1e-15)
    switched = rot.mrp_switch(sigma)
    assert np.linalg.norm(switched) <= 1 + 1e-12
    np.testing.assert_allclose(rot.dcm_from_mrp(switched), C, atol=1e-12)
    if abs(np.linalg.norm(sigma) - 1) > 1e-6:
        np.testing.assert_allclose(rot.mrp_from_dcm(C), switched, atol=1e-9)


# --------------------------------------------------------------------------------------------------- CasADi


@pytest.mark.parametrize("seq", SEQS)
def test_casadi_euler_paths_equal_numpy(seq):
    rng = np.random.default_rng(300 + int(seq))
    a = random_angles(rng, seq, 1)[0]
    C = rot.dcm_from_euler(seq, a)
    (Cs,) = ca_eval(lambda x: rot.dcm_from_euler(seq, x), [(3, 1)], [a])
    np.testing.assert_allclose(Cs, C, atol=1e-14)
    (es,) = ca_eval(lambda M: rot.euler_from_dcm(seq, M), [(3, 3)], [C])
    np.testing.assert_allclose(es, rot.euler_from_dcm(seq, C), atol=1e-14)
    (qs,) = ca_eval(lambda x: rot.quat_from_euler(seq, x), [(3, 1)], [a])
    np.testing.assert_allclose(qs, rot.quat_from_euler(seq, a), atol=1e-14)
    (eq,) = ca_eval(lambda x: rot.euler_from_quat(seq, x), [(4, 1)], [qs])
    np.testing.assert_allclose(eq, rot.euler_from_quat(seq, qs), atol=1e-14)
    # a list of CasADi scalars is accepted as the angle vector
    x = ca.SX.sym("x", 3)
    F = ca.Function("F", [x], [rot.dcm_from_euler(seq, [x[0], x[1], x[2]])])
    np.testing.assert_allclose(np.array(F(a)), C, atol=1e-14)


def test_casadi_quaternion_axis_angle_rodrigues_mrp_paths_equal_numpy():
    q = rot.quat_normalize([0.3, -0.2, 0.6, 0.5])
    q2 = rot.quat_normalize([-0.1, 0.7, 0.2, -0.4], canonical=False)
    C = rot.dcm_from_quat(q)
    e, Phi = rot.axis_angle_from_dcm(C)
    sigma = np.array([0.9, -1.2, 0.4])
    g = np.array([0.4, 0.1, -2.0])
    cases = [
        (rot.dcm_from_quat, [(4, 1)], [q], [C]),
        (rot.quat_from_dcm, [(3, 3)], [C], [q]),
        (rot.quat_multiply, [(4, 1), (4, 1)], [q2, q], [rot.quat_multiply(q2, q)]),
        (rot.quat_conjugate, [(4, 1)], [q], [rot.quat_conjugate(q)]),
        (rot.quat_normalize, [(4, 1)], [2 * q2], [rot.quat_normalize(2 * q2)]),
        (rot.quat_to_scalar_first, [(4, 1)], [q], [rot.quat_to_scalar_first(q)]),
        (rot.quat_from_scalar_first, [(4, 1)], [q], [rot.quat_from_scalar_first(q)]),
        (rot.dcm_from_axis_angle, [(3, 1), (1, 1)], [e, Phi], [C]),
        (rot.quat_from_axis_angle, [(3, 1), (1, 1)], [e, Phi], [q]),
        (rot.axis_angle_from_dcm, [(3, 3)], [C], [e, Phi]),
        (rot.axis_angle_from_quat, [(4, 1)], [q], [e, Phi]),
        (rot.dcm_from_rodrigues, [(3, 1)], [g], [rot.dcm_from_rodrigues(g)]),
        (rot.rodrigues_from_dcm, [(3, 3)], [C], [rot.rodrigues_from_dcm(C)]),
        (rot.quat_from_rodrigues, [(3, 1)], [g], [rot.quat_from_rodrigues(g)]),
        (rot.rodrigues_from_quat, [(4, 1)], [q], [rot.rodrigues_from_quat(q)]),
        (rot.dcm_from_mrp, [(3, 1)], [sigma], [rot.dcm_from_mrp(sigma)]),
        (rot.mrp_from_dcm, [(3, 3)], [C], [rot.mrp_from_dcm(C)]),
        (rot.quat_from_mrp, [(3, 1)], [sigma], [rot.quat_from_mrp(sigma)]),
        (rot.mrp_from_quat, [(4, 1)], [q2], [rot.mrp_from_quat(q2)]),
        (rot.mrp_shadow, [(3, 1)], [sigma], [rot.mrp_shadow(sigma)]),
        (rot.mrp_switch, [(3, 1)], [sigma], [rot.mrp_switch(sigma)]),
        (rot.mrp_switch, [(3, 1)], [0.5 * sigma], [0.5 * sigma]),
    ]
    for fn, shapes, args, expected in cases:
        got = ca_eval(fn, shapes, args)
        for x, y in zip(got, expected, strict=True):
            np.testing.assert_allclose(x, y, atol=1e-14, err_msg=fn.__name__)


# ------------------------------------------------------------------------------------------------ bad input


def test_is_rotation_matrix():
    assert rot.is_rotation_matrix(rot.dcm_from_euler("321", [0.1, 0.2, 0.3])) is True
    assert rot.is_rotation_matrix(2 * np.eye(3)) is False
    assert rot.is_rotation_matrix(np.diag([1.0, 1.0, -1.0])) is False  # reflection
    assert rot.is_rotation_matrix(np.eye(2)) is False
    assert rot.is_rotation_matrix(np.full((3, 3), np.nan)) is False
    batch = np.stack([np.eye(3), 1.1 * np.eye(3)])
    np.testing.assert_array_equal(rot.is_rotation_matrix(batch), [True, False])
    with pytest.raises(RotationError, match="numeric"):
        rot.is_rotation_matrix(ca.SX.sym("C", 3, 3))


@pytest.mark.parametrize("bad", ["322", "12", "1234", "abc", "000", 321, None, "XYZ"])
def test_unknown_euler_sequence(bad):
    with pytest.raises(RotationError, match="unknown Euler sequence") as info:
        rot.dcm_from_euler(bad, [0.1, 0.2, 0.3])
    assert "valid sequences are 121, 123" in str(info.value)
    assert isinstance(info.value, ValueError)
    for fn in (
        lambda: rot.euler_from_dcm(bad, np.eye(3)),
        lambda: rot.quat_from_euler(bad, [0.1, 0.2, 0.3]),
        lambda: rot.euler_from_quat(bad, [0, 0, 0, 1.0]),
    ):
        with pytest.raises(RotationError, match="unknown Euler sequence"):
            fn()


def test_bad_shapes_and_values():
    with pytest.raises(ShapeError, match=r"angles must have shape \(\.\.\., 3\)"):
        rot.dcm_from_euler("321", [0.1, 0.2])
    with pytest.raises(ShapeError, match="angles"):
        rot.dcm_from_euler("321", 0.1)
    with pytest.raises(ShapeError, match="angles"):
        rot.dcm_from_euler("321", ["a", "b", "c"])
    with pytest.raises(ShapeError, match="angles must have 3 components"):
        rot.dcm_from_euler("321", [ca.SX.sym("a"), ca.SX.sym("b")])
    with pytest.raises(ShapeError, match="CasADi object of shape"):
        rot.dcm_from_euler("321", ca.SX.sym("a", 2))
    with pytest.raises(NonFiniteInputError, match="angles"):
        rot.dcm_from_euler("321", [0.1, np.nan, 0.3])
    with pytest.raises(ShapeError, match=r"C must have shape \(\.\.\., 3, 3\)"):
        rot.euler_from_dcm("321", np.eye(3)[:, :2])
    with pytest.raises(ShapeError, match="3x3"):
        rot.quat_from_dcm(ca.SX.sym("C", 3, 2))
    with pytest.raises(NonFiniteInputError, match="C"):
        rot.quat_from_dcm(np.full((3, 3), np.inf))
    with pytest.raises(ShapeError, match="q must have shape"):
        rot.dcm_from_quat([0, 0, 1.0])
    with pytest.raises(ShapeError, match="Phi must be a scalar"):
        rot.dcm_from_axis_angle(ca.SX.sym("e", 3), ca.SX.sym("p", 2))
    with pytest.raises(ShapeError, match="sigma"):
        rot.dcm_from_mrp(np.zeros((4, 2)))


def test_non_rotation_matrices_are_rejected():
    for fn in (rot.quat_from_dcm, rot.axis_angle_from_dcm, rot.rodrigues_from_dcm, rot.mrp_from_dcm):
        with pytest.raises(RotationError, match=r"not a rotation matrix: max\|C\^T C - I\|"):
            fn(2 * np.eye(3))
        with pytest.raises(RotationError, match="det = -1"):
            fn(np.diag([1.0, -1.0, 1.0]))
    with pytest.raises(RotationError, match="not a rotation matrix"):
        rot.euler_from_dcm("313", np.ones((3, 3)))
    with pytest.raises(RotationError, match="not a rotation matrix"):
        rot.check_rotation_matrix(np.stack([np.eye(3), np.eye(3) + 1e-3]), name="C_bn")
    # a slightly perturbed matrix within tolerance is accepted
    rot.quat_from_dcm(np.eye(3) + 1e-9)


def test_other_bad_inputs():
    with pytest.raises(RotationError, match="on_singularity"):
        rot.euler_from_dcm("321", np.eye(3), on_singularity="explode")
    with pytest.raises(RotationError, match="not a unit quaternion"):
        rot.dcm_from_quat([0, 0, 0, 2.0])
    with pytest.raises(RotationError, match="zero norm"):
        rot.quat_normalize([0.0, 0, 0, 0])
    with pytest.raises(RotationError, match="unit vector"):
        rot.dcm_from_axis_angle([0, 0, 2.0], 0.1)
    with pytest.raises(RotationError, match="unit vector"):
        rot.quat_from_axis_angle([0, 0, 0.0], 0.1)
    with pytest.raises(NonFiniteInputError, match="Phi"):
        rot.dcm_from_axis_angle([0, 0, 1.0], np.inf)
    with pytest.raises(SingularityError, match="Gibbs"):
        rot.rodrigues_from_quat([1.0, 0, 0, 0])
    with pytest.raises(SingularityError, match="q4 = -1"):
        rot.mrp_from_quat([0, 0, 0, -1.0])
    with pytest.raises(SingularityError, match="shadow"):
        rot.mrp_shadow([0.0, 0, 0])
    with pytest.raises(RotationError, match="threshold"):
        rot.mrp_switch([0.1, 0, 0], threshold=0.5)
    with pytest.raises(RotationError, match="axis"):
        rot.elementary_rotation(4, 0.1)
    for err in (RotationError, ShapeError, NonFiniteInputError):
        assert issubclass(err, FlightsymError) and issubclass(err, ValueError)
