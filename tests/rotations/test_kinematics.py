"""Tests of flightsym.kinematics (attitude kinematics, reference chapter eqs. 2.23, 2.31-2.33, 2.46-2.47).

Oracles: closed-form rotation under a constant body rate; central finite differences of the (scipy-checked)
``dcm_from_*`` maps, from which the body rate follows as ``S(omega) = -dC/dt C^T`` (eq. 2.23); the chapter's
printed eqs. 2.32, 2.33 and 2.47; the textbook 3-2-1 rate relations; and cross-integration of one body-rate
history through all representations with ``scipy.integrate.solve_ivp`` (DOP853, rtol = atol = 1e-12).
"""

from __future__ import annotations

import warnings

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flightsym import kinematics as kin
from flightsym import rotations as rot
from flightsym.errors import (
    GimbalLockWarning,
    NonFiniteInputError,
    RotationError,
    ShapeError,
    SingularityError,
)

SEQS = rot.EULER_SEQUENCES
TIGHT = 1e-12
FD_STEP = 1e-5  # central differences: truncation ~h^2 = 1e-10, round-off ~eps/h = 1e-11
FD_TOL = 1e-8


def vee(S):
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def ca_eval(fn, shapes, values):
    syms = [ca.SX.sym(f"x{i}", *shape) for i, shape in enumerate(shapes)]
    F = ca.Function("F", syms, [fn(*syms)])
    return np.array(
        F(*[np.asarray(v, dtype=float).reshape(s, order="F") for v, s in zip(values, shapes, strict=True)])
    )


def interior_angles(rng, seq, margin=0.2):
    a = rng.uniform(-np.pi, np.pi, 3)
    a[1] = rng.uniform(margin, np.pi - margin) if seq[0] == seq[2] else rng.uniform(-1.3, 1.3)
    return a


# ------------------------------------------------------------------------------------------------- dC/dt


def test_dcm_rate_sign_from_constant_spin_closed_form():
    # A body spinning at constant rate w about its axis 3, starting aligned, has C(t) = C3(w t):
    # d/dt C3(w t) = w [[-s, c, 0], [-c, -s, 0], [0, 0, 0]] (direct differentiation of eq. 2.27).
    w = 0.8
    for t in (0.0, 0.4, 2.5):
        c, s = np.cos(w * t), np.sin(w * t)
        expected = w * np.array([[-s, c, 0], [-c, -s, 0], [0, 0, 0]])
        np.testing.assert_allclose(kin.dcm_rate(rot.C3(w * t), [0, 0, w]), expected, atol=TIGHT)


def test_dcm_rate_is_batched_and_keeps_orthogonality_to_first_order():
    rng = np.random.default_rng(1)
    C = rot.dcm_from_euler("321", rng.uniform(-1, 1, (6, 3)))
    w = rng.normal(size=(6, 3))
    Cd = kin.dcm_rate(C, w)
    assert Cd.shape == (6, 3, 3)
    for i in range(6):
        np.testing.assert_allclose(Cd[i], -skew(w[i]) @ C[i], atol=TIGHT)
        # d(C^T C)/dt = Cd^T C + C^T Cd = 0
        np.testing.assert_allclose(Cd[i].T @ C[i] + C[i].T @ Cd[i], 0, atol=TIGHT)


# ---------------------------------------------------------------------------------------------- Euler rates


@pytest.mark.parametrize("seq", SEQS)
def test_euler_rate_matrix_against_finite_differences(seq):
    rng = np.random.default_rng(int(seq))
    a = interior_angles(rng, seq)
    ad = rng.normal(size=3)
    h = FD_STEP
    Cd = (rot.dcm_from_euler(seq, a + h * ad) - rot.dcm_from_euler(seq, a - h * ad)) / (2 * h)
    C = rot.dcm_from_euler(seq, a)
    omega_fd = vee(-Cd @ C.T)  # eq. 2.23 solved for S(omega)
    np.testing.assert_allclose(kin.body_rates_from_euler_rates(seq, a, ad), omega_fd, atol=FD_TOL)
    np.testing.assert_allclose(kin.euler_rate_matrix(seq, a) @ ad, omega_fd, atol=FD_TOL)
    np.testing.assert_allclose(kin.euler_rates(seq, a, omega_fd), ad, atol=1e-7)
    E = kin.euler_rate_matrix(seq, a)
    np.testing.assert_allclose(kin.euler_rate_matrix_inverse(seq, a) @ E, np.eye(3), atol=TIGHT)
    np.testing.assert_allclose(np.linalg.det(E), kin.euler_singularity(seq, a), atol=TIGHT)


def test_chapter_eq_2_32_and_2_33_for_sequence_313():
    Psi, Th, sg = 0.4, 1.0, -0.7
    ss, cs, sT, cT = np.sin(sg), np.cos(sg), np.sin(Th), np.cos(Th)
    E_232 = np.array(
        [[ss * sT, cs, 0], [cs * sT, -ss, 0], [cT, 0, 1]]
    )  # columns: Psi_dot, Theta_dot, sigma_dot
    Einv_233 = np.array([[ss, cs, 0], [cs * sT, -ss * sT, 0], [-ss * cT, -cs * cT, sT]]) / sT
    a = [Psi, Th, sg]
    np.testing.assert_allclose(kin.euler_rate_matrix("313", a), E_232, atol=TIGHT)
    np.testing.assert_allclose(kin.euler_rate_matrix_inverse("313", a), Einv_233, atol=TIGHT)
    np.testing.assert_allclose(kin.euler_singularity("313", a), -sT, atol=TIGHT)


def test_textbook_321_aircraft_rate_relations():
    # phi_dot = p + (q sin phi + r cos phi) tan theta, theta_dot = q cos phi - r sin phi,
    # psi_dot = (q sin phi + r cos phi) / cos theta  (e.g. Stevens & Lewis, Aircraft Control and Simulation)
    psi, theta, phi = 0.3, -0.5, 1.1
    p, q, r = 0.2, -0.4, 0.7
    expected = [
        (q * np.sin(phi) + r * np.cos(phi)) / np.cos(theta),
        q * np.cos(phi) - r * np.sin(phi),
        p + (q * np.sin(phi) + r * np.cos(phi)) * np.tan(theta),
    ]
    np.testing.assert_allclose(kin.euler_rates("321", [psi, theta, phi], [p, q, r]), expected, atol=TIGHT)
    assert np.isclose(kin.euler_singularity("321", [psi, theta, phi]), -np.cos(theta))


def test_euler_rates_are_batched():
    rng = np.random.default_rng(3)
    a = rng.uniform(-1, 1, (4, 2, 3))
    w = rng.normal(size=(4, 2, 3))
    out = kin.euler_rates("213", a, w)
    assert out.shape == (4, 2, 3)
    np.testing.assert_allclose(out[2, 1], kin.euler_rates("213", a[2, 1], w[2, 1]), atol=TIGHT)


@pytest.mark.parametrize("seq", ["321", "313", "123", "232"])
def test_euler_rates_gimbal_lock_warn_raise_ignore(seq):
    a = [0.3, 0.0 if seq[0] == seq[2] else np.pi / 2, 0.2]
    assert abs(kin.euler_singularity(seq, a)) < 1e-15
    with pytest.warns(GimbalLockWarning, match="gimbal lock"):
        kin.euler_rates(seq, a, [0.1, 0.2, 0.3])
    with pytest.raises(SingularityError, match=seq):
        kin.euler_rates(seq, a, [0.1, 0.2, 0.3], on_singularity="raise")
    with pytest.raises(SingularityError):
        kin.euler_rate_matrix_inverse(seq, a, on_singularity="raise")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        kin.euler_rates(seq, a, [0.1, 0.2, 0.3], on_singularity="ignore")
        kin.euler_rates(seq, [0.3, 0.7, 0.2], [0.1, 0.2, 0.3])  # away from lock: silent


# ------------------------------------------------------------------------------------- quaternion, MRP, Gibbs


def test_quat_omega_matrix_is_chapter_eq_2_47():
    wx, wy, wz = 0.3, -1.2, 0.5
    Omega = np.array([[0, wz, -wy, wx], [-wz, 0, wx, wy], [wy, -wx, 0, wz], [-wx, -wy, -wz, 0]])
    np.testing.assert_allclose(kin.quat_omega_matrix([wx, wy, wz]), Omega, atol=0)
    q = rot.quat_normalize([0.2, 0.4, -0.1, 0.8])
    np.testing.assert_allclose(kin.quat_rate(q, [wx, wy, wz]), 0.5 * Omega @ q, atol=TIGHT)  # eq. 2.46


def _fd_dcm_rate(to_dcm, x, xd, h=FD_STEP):
    return (to_dcm(x + h * xd) - to_dcm(x - h * xd)) / (2 * h)


def test_quat_rate_is_consistent_with_eq_2_23_and_preserves_norm():
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = rot.quat_normalize(rng.normal(size=4), canonical=False)
        w = rng.normal(size=3)
        qd = kin.quat_rate(q, w)
        assert abs(q @ qd) < TIGHT
        Cd = _fd_dcm_rate(rot.dcm_from_quat, q, qd)
        np.testing.assert_allclose(Cd, -skew(w) @ rot.dcm_from_quat(q), atol=FD_TOL)


@pytest.mark.parametrize("scale", [0.4, 2.5])  # |sigma| < 1 and the shadow set |sigma| > 1
def test_mrp_rate_is_consistent_with_eq_2_23(scale):
    rng = np.random.default_rng(5)
    for _ in range(5):
        v = rng.normal(size=3)
        sigma = scale * v / np.linalg.norm(v)
        w = rng.normal(size=3)
        Cd = _fd_dcm_rate(rot.dcm_from_mrp, sigma, kin.mrp_rate(sigma, w))
        np.testing.assert_allclose(Cd, -skew(w) @ rot.dcm_from_mrp(sigma), atol=FD_TOL)


def test_rodrigues_rate_is_consistent_with_eq_2_23():
    rng = np.random.default_rng(6)
    for _ in range(5):
        g = rng.normal(size=3)
        w = rng.normal(size=3)
        Cd = _fd_dcm_rate(rot.dcm_from_rodrigues, g, kin.rodrigues_rate(g, w))
        np.testing.assert_allclose(Cd, -skew(w) @ rot.dcm_from_rodrigues(g), atol=FD_TOL)


# ---------------------------------------------------------------------------------------------- integration

RTOL = ATOL = 1e-12
T_END = 10.0
T_EVAL = np.linspace(0.0, T_END, 21)


def omega_of_t(t):
    return np.array([np.sin(t), 0.5 * np.cos(2 * t), 0.3])


def integrate(rhs, y0, t_eval=T_EVAL, events=None):
    return solve_ivp(
        rhs, (t_eval[0], t_eval[-1]), y0, method="DOP853", rtol=RTOL, atol=ATOL, t_eval=t_eval, events=events
    )


def integrate_mrp_with_switching(sigma0, omega_fn, t_eval):
    """Integrate the MRP rate, switching to the shadow set whenever |sigma| reaches 1."""

    def hits_unit_sphere(t, s):
        return s @ s - 1.0

    hits_unit_sphere.terminal = True
    hits_unit_sphere.direction = 1.0
    out = np.empty((len(t_eval), 3))
    t0, s0, switches = t_eval[0], np.asarray(sigma0, dtype=float), 0
    while True:
        sol = solve_ivp(
            lambda t, s: kin.mrp_rate(s, omega_fn(t)),
            (t0, t_eval[-1]),
            s0,
            method="DOP853",
            rtol=RTOL,
            atol=ATOL,
            dense_output=True,
            events=hits_unit_sphere,
        )
        assert sol.success
        mask = (t_eval >= t0) & (t_eval <= sol.t[-1])
        out[mask] = sol.sol(t_eval[mask]).T
        if sol.status != 1:
            return out, switches
        t0, s0 = sol.t[-1], rot.mrp_switch(sol.y[:, -1] * (1 + 1e-14))
        switches += 1


def test_integrated_attitude_agrees_across_representations():
    C0 = rot.dcm_from_euler("321", [0.4, -0.3, 0.2])

    dcm = integrate(lambda t, y: kin.dcm_rate(y.reshape(3, 3), omega_of_t(t)).ravel(), C0.ravel())
    assert dcm.success
    C_ref = dcm.y.T.reshape(-1, 3, 3)
    np.testing.assert_allclose(
        np.swapaxes(C_ref, -1, -2) @ C_ref, np.broadcast_to(np.eye(3), C_ref.shape), atol=1e-10
    )

    quat = integrate(lambda t, q: kin.quat_rate(q, omega_of_t(t)), rot.quat_from_dcm(C0))
    assert quat.success
    np.testing.assert_allclose(np.linalg.norm(quat.y, axis=0), 1.0, atol=1e-10)  # |q| is a first integral
    C_quat = rot.dcm_from_quat(rot.quat_normalize(quat.y.T, canonical=False))

    results = {"quaternion": C_quat}
    for seq in ("321", "313"):
        a0 = rot.euler_from_dcm(seq, C0, on_singularity="raise")
        sol = integrate(
            lambda t, a, seq=seq: kin.euler_rates(seq, a, omega_of_t(t), on_singularity="raise"), a0
        )
        assert sol.success
        # the trajectory stays clear of gimbal lock, so the comparison is meaningful
        assert np.min(np.abs(kin.euler_singularity(seq, sol.y.T))) > 0.05
        results[seq] = rot.dcm_from_euler(seq, sol.y.T)

    sigma, switches = integrate_mrp_with_switching(rot.mrp_from_dcm(C0), omega_of_t, T_EVAL)
    assert switches >= 1  # this history passes Phi = pi near t = 9 s, exercising the shadow switch
    assert np.all(np.linalg.norm(sigma, axis=-1) <= 1 + 1e-9)
    results["mrp"] = rot.dcm_from_mrp(sigma)

    for name, C in results.items():
        np.testing.assert_allclose(C, C_ref, atol=1e-9, err_msg=name)


def test_mrp_switching_through_pi_matches_closed_form_spin():
    # Constant spin at 1 rad/s about body axis 3 from C = I: C(t) = C3(t); passes Phi = pi at t = pi.
    t_eval = np.linspace(0.0, 7.0, 15)
    sigma, switches = integrate_mrp_with_switching(np.zeros(3), lambda t: np.array([0.0, 0.0, 1.0]), t_eval)
    assert switches >= 1
    np.testing.assert_allclose(rot.dcm_from_mrp(sigma), rot.C3(t_eval), atol=1e-10)
    q = integrate(lambda t, q: kin.quat_rate(q, [0.0, 0.0, 1.0]), np.array([0, 0, 0, 1.0]), t_eval)
    np.testing.assert_allclose(
        q.y.T, np.stack([0 * t_eval, 0 * t_eval, np.sin(t_eval / 2), np.cos(t_eval / 2)], -1), atol=1e-10
    )


# --------------------------------------------------------------------------------------------------- CasADi


def test_casadi_paths_equal_numpy():
    a = np.array([0.3, -0.6, 1.1])
    w = np.array([0.2, -0.5, 0.9])
    C = rot.dcm_from_euler("231", a)
    q = rot.quat_from_dcm(C)
    sigma = np.array([0.2, 0.5, -0.3])
    for seq in SEQS:
        for fn, shapes, args, expected in [
            (lambda x, seq=seq: kin.euler_rate_matrix(seq, x), [(3, 1)], [a], kin.euler_rate_matrix(seq, a)),
            (
                lambda x, seq=seq: kin.euler_rate_matrix_inverse(seq, x),
                [(3, 1)],
                [a],
                kin.euler_rate_matrix_inverse(seq, a),
            ),
            (lambda x, seq=seq: kin.euler_singularity(seq, x), [(3, 1)], [a], kin.euler_singularity(seq, a)),
            (
                lambda x, y, seq=seq: kin.euler_rates(seq, x, y),
                [(3, 1), (3, 1)],
                [a, w],
                kin.euler_rates(seq, a, w),
            ),
            (
                lambda x, y, seq=seq: kin.body_rates_from_euler_rates(seq, x, y),
                [(3, 1), (3, 1)],
                [a, w],
                kin.body_rates_from_euler_rates(seq, a, w),
            ),
        ]:
            np.testing.assert_allclose(ca_eval(fn, shapes, args).squeeze(), expected, atol=1e-14, err_msg=seq)
    for fn, shapes, args in [
        (kin.dcm_rate, [(3, 3), (3, 1)], [C, w]),
        (kin.quat_rate, [(4, 1), (3, 1)], [q, w]),
        (kin.quat_omega_matrix, [(3, 1)], [w]),
        (kin.mrp_rate, [(3, 1), (3, 1)], [sigma, w]),
        (kin.rodrigues_rate, [(3, 1), (3, 1)], [sigma, w]),
    ]:
        np.testing.assert_allclose(
            ca_eval(fn, shapes, args).squeeze(), fn(*args), atol=1e-14, err_msg=fn.__name__
        )


# ------------------------------------------------------------------------------------------------ bad input


def test_bad_inputs():
    with pytest.raises(RotationError, match="unknown Euler sequence '322'"):
        kin.euler_rates("322", [0.1, 0.2, 0.3], [0, 0, 0])
    with pytest.raises(RotationError, match="unknown Euler sequence"):
        kin.euler_rate_matrix("11", [0.1, 0.2, 0.3])
    with pytest.raises(RotationError, match="on_singularity"):
        kin.euler_rates("321", [0.1, 0.2, 0.3], [0, 0, 0], on_singularity="maybe")
    with pytest.raises(ShapeError, match="omega"):
        kin.euler_rates("321", [0.1, 0.2, 0.3], [0, 0])
    with pytest.raises(ShapeError, match="angles"):
        kin.euler_singularity("321", [0.1, 0.2])
    with pytest.raises(ShapeError, match="C must"):
        kin.dcm_rate(np.eye(2), [0, 0, 1.0])
    with pytest.raises(ShapeError, match="omega"):
        kin.dcm_rate(np.eye(3), ca.SX.sym("w", 2))
    with pytest.raises(ShapeError, match="q must"):
        kin.quat_rate([0, 0, 1.0], [0, 0, 1.0])
    with pytest.raises(NonFiniteInputError, match="omega"):
        kin.quat_rate([0, 0, 0, 1.0], [0, np.nan, 1.0])
    with pytest.raises(ShapeError, match="sigma"):
        kin.mrp_rate([0, 0], [0, 0, 1.0])
    with pytest.raises(ShapeError, match="g must"):
        kin.rodrigues_rate(np.zeros((2, 2)), [0, 0, 1.0])
    with pytest.raises(ShapeError, match="angle_rates"):
        kin.body_rates_from_euler_rates("321", [0.1, 0.2, 0.3], [1.0])
