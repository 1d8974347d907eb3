"""Two-degree-of-freedom gyro (eqs. 2.146-2.157) and vertical gyro."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flightsym import rigidbody, rotations
from flightsym.errors import ShapeError, SpecificationError
from flightsym.sensors import gyro as G

Jxx, Jzz = 2.0e-5, 3.6e-5  # a wheel-like rotor [kg m^2], Jzz <= 2 Jxx


def printed_2_152_to_2_154(Jxx, Jzz, n, O, Od, wi, wo, wid, wod):
    """Eqs. 2.152-2.154 transcribed from the reference chapter."""
    Ox, Oy, Oz = O
    Mx = Jxx * (Od[0] + wid) + (Jzz - Jxx) * (Oy * Oz + n * Oy + wo * Oz + n * wo)
    My = Jxx * (Od[1] + wod) + (Jxx - Jzz) * (Ox * Oz + n * Ox + wi * Oz + n * wi)
    Mz = Jzz * Od[2]
    return [Mx, My, Mz]


def test_symbolic_derivation_reproduces_printed_equations():
    n, wi, wo, wid, wod, jx, jz = (ca.SX.sym(s) for s in ("n", "wi", "wo", "wid", "wod", "jx", "jz"))
    O, Od = ca.SX.sym("O", 3), ca.SX.sym("Od", 3)
    M = G.two_dof_gyro_torque(jx, jz, n, O, Od, wi, wo, wid, wod, axes="wheel")
    ref = ca.vertcat(
        *printed_2_152_to_2_154(
            jx, jz, n, [O[i] for i in range(3)], [Od[i] for i in range(3)], wi, wo, wid, wod
        )
    )
    diff = M - ref
    # identical polynomials: the difference and all its first derivatives vanish at random points
    args = [jx, jz, n, O, Od, wi, wo, wid, wod]
    fn = ca.Function("d", args, [diff, ca.jacobian(diff, ca.vertcat(*args))])
    rng = np.random.default_rng(5)
    for _ in range(5):
        vals = [
            rng.uniform(0.5, 2),
            rng.uniform(0.5, 2),
            rng.normal(scale=100),
            rng.normal(size=3),
            rng.normal(size=3),
            rng.normal(),
            rng.normal(),
            rng.normal(),
            rng.normal(),
        ]
        d, jac = fn(*vals)
        assert np.max(np.abs(np.asarray(d))) < 1e-12 and np.max(np.abs(np.asarray(jac))) < 1e-12
    # eq. 2.147: h = n Jzz k + Jxx (wi i + wo j) + J Omega
    Ov = np.array([0.1, -0.2, 0.3])
    h = G.two_dof_gyro_angular_momentum(Jxx, Jzz, G.two_dof_gyro_angular_velocity(Ov, 500.0, 0.4, -0.7))
    np.testing.assert_allclose(h, [Jxx * (0.4 + 0.1), Jxx * (-0.7 - 0.2), Jzz * (500 + 0.3)], rtol=1e-14)


def test_wheel_axes_torque_is_eulers_equation_of_the_rigidbody_block():
    rng = np.random.default_rng(7)
    O, Od = rng.normal(size=(10, 3)), rng.normal(size=(10, 3))
    wi, wo, wid, wod = rng.normal(size=(4, 10))
    n = 300.0
    M = G.two_dof_gyro_torque(Jxx, Jzz, n, O, Od, wi, wo, wid, wod, axes="wheel")
    J = rigidbody.inertia_tensor(Jxx, Jxx, Jzz)
    w = G.two_dof_gyro_angular_velocity(O, n, wi, wo)
    wdot = rigidbody.rotational_kinetics(M, J, w)  # Euler's equation (eq. 2.16) solved the other way round
    np.testing.assert_allclose(wdot, Od + np.stack([wid, wod, 0 * wid], axis=-1), rtol=1e-9, atol=1e-9)
    Mg = G.two_dof_gyro_torque(Jxx, Jzz, n, O, Od, wi, wo, wid, wod, axes="gimbal")
    np.testing.assert_allclose(
        Mg - M, n * Jxx * np.stack([w[:, 1], -w[:, 0], 0 * wi], axis=-1), rtol=1e-12, atol=1e-15
    )


def test_gimbal_axes_torque_against_finite_difference_of_inertial_momentum():
    # Independent oracle: prescribe the gimbal frame's attitude C(t) (inertial -> gimbal), get its angular
    # velocity from S(w) = -dC/dt C^T, and differentiate the inertial angular momentum C^T J (w + n k).
    n = 400.0
    wi_f, wo_f = (lambda t: 0.3 * np.cos(2 * t)), (lambda t: -0.2 + 0.1 * t)

    def C(t):
        return rotations.dcm_from_euler("321", [0.4 * t + 0.1 * t**2, 0.3 * np.sin(t), 0.2 + 0.5 * t])

    def omega_frame(t, dt=1e-6):
        S = -(C(t + dt) - C(t - dt)) / (2 * dt) @ C(t).T
        return np.array([S[2, 1], S[0, 2], S[1, 0]])

    def Omega(t):  # vehicle rate in gimbal axes = frame rate minus the gimbal rates
        return omega_frame(t) - np.array([wi_f(t), wo_f(t), 0.0])

    J = np.diag([Jxx, Jxx, Jzz])

    def h_inertial(t):
        return C(t).T @ (J @ (omega_frame(t) + np.array([0, 0, n])))

    t0, dt = 0.7, 1e-4
    M_ref = C(t0) @ ((h_inertial(t0 + dt) - h_inertial(t0 - dt)) / (2 * dt))
    Od = (Omega(t0 + dt) - Omega(t0 - dt)) / (2 * dt)
    wid, wod = (wi_f(t0 + dt) - wi_f(t0 - dt)) / (2 * dt), (wo_f(t0 + dt) - wo_f(t0 - dt)) / (2 * dt)
    M = G.two_dof_gyro_torque(Jxx, Jzz, n, Omega(t0), Od, wi_f(t0), wo_f(t0), wid, wod, axes="gimbal")
    scale = Jzz * n * np.linalg.norm(omega_frame(t0))
    np.testing.assert_allclose(M, M_ref, atol=1e-6 * scale)  # finite-difference truncation ~1e-8 relative
    # the printed (wheel-axes) form misses n Jxx (w_y, -w_x, 0) when read in gimbal axes
    Mw = G.two_dof_gyro_torque(Jxx, Jzz, n, Omega(t0), Od, wi_f(t0), wo_f(t0), wid, wod, axes="wheel")
    assert np.linalg.norm(Mw - M_ref) > 0.3 * np.linalg.norm(M_ref)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(
    st.floats(100, 5000),
    st.floats(-0.5, 0.5),
    st.floats(-0.5, 0.5),
    st.floats(-0.5, 0.5),
    st.floats(-0.2, 0.2),
    st.floats(-0.2, 0.2),
)
def test_approximation_error_quantified(n, Ox, Oy, Oz, wi, wo):
    # constant rates: the transverse torques of eqs. 2.155-2.156 are off by exactly the factor Omega_z/n
    O = np.array([Ox, Oy, Oz])
    for axes in ("wheel", "gimbal"):
        exact = G.two_dof_gyro_torque(Jxx, Jzz, n, O, np.zeros(3), wi, wo, axes=axes)
        approx = G.two_dof_gyro_torque_approx(Jxx, Jzz, n, O, wi, wo, axes=axes)
        err = G.two_dof_gyro_approximation_error(Jxx, Jzz, n, O, np.zeros(3), wi, wo, axes=axes)
        np.testing.assert_allclose(exact - approx, err, atol=1e-15)
        ratio = Oz / n if axes == "wheel" else Oz * (Jzz - Jxx) / (Jzz * n)
        np.testing.assert_allclose(err[:2], ratio * approx[:2], rtol=1e-9, atol=1e-16)
        assert abs(exact[2]) < 1e-20 and approx[2] == 0.0  # eq. 2.157 exact at constant rates (rounding)
    # with rate changes the neglected terms include J Omega_dot, as stated in the docstring
    err = G.two_dof_gyro_approximation_error(Jxx, Jzz, n, O, [0.1, 0.2, 0.3], wi, wo, 0.4, 0.5)
    np.testing.assert_allclose(
        err,
        [Jxx * 0.5 + (Jzz - Jxx) * (Oy + wo) * Oz, Jxx * 0.7 - (Jzz - Jxx) * (Ox + wi) * Oz, Jzz * 0.3],
        rtol=1e-9,
        atol=1e-15,
    )


def test_vertical_gyro_reads_roll_and_pitch_whatever_the_heading():
    rng = np.random.default_rng(11)
    ang = np.column_stack(
        [rng.uniform(-np.pi, np.pi, 30), rng.uniform(-1.4, 1.4, 30), rng.uniform(-3, 3, 30)]
    )
    C = rotations.dcm_from_euler("321", ang)
    phi, theta = G.vertical_gyro_angles(C)
    np.testing.assert_allclose(phi, ang[:, 2], atol=1e-12)
    np.testing.assert_allclose(theta, ang[:, 1], atol=1e-12)
    s = ca.SX.sym("a", 3)
    fn = ca.Function("v", [s], [ca.vertcat(*G.vertical_gyro_angles(rotations.dcm_from_euler("321", s)))])
    np.testing.assert_allclose(np.asarray(fn(ang[0])).ravel(), [ang[0, 2], ang[0, 1]], atol=1e-12)


def test_bad_inputs_two_dof():
    with pytest.raises(SpecificationError, match="axes"):
        G.two_dof_gyro_torque(Jxx, Jzz, 1.0, np.zeros(3), np.zeros(3), 0.0, 0.0, axes="case")
    with pytest.raises(SpecificationError, match="triangle"):
        G.two_dof_gyro_angular_momentum(1.0, 3.0, np.zeros(3))
    with pytest.raises(SpecificationError, match="Jxx"):
        G.two_dof_gyro_torque_approx(-1.0, Jzz, 1.0, np.zeros(3), 0.0, 0.0)
    with pytest.raises(ShapeError, match="Omega"):
        G.two_dof_gyro_angular_velocity(np.zeros(2), 1.0, 0.0, 0.0)
    with pytest.raises(ShapeError, match="C_bh"):
        G.vertical_gyro_angles(np.eye(2))
