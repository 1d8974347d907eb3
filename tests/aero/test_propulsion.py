"""Tests of flightsym.propulsion (reference chapter eqs. 2.106-2.107, Exercise 2.7).

Oracles: scipy ``Rotation`` for the thrust direction (tolerance 1e-13); the Taylor expansion of (eq. 2.106)
for the order of the small-angle error (eq. 2.107); ``numpy.cross`` for the torque; Tsiolkovsky's rocket
equation ``dv = v_e ln(m0 / m1)`` integrated with ``scipy.integrate.solve_ivp`` (rtol 1e-9) for the mass rate.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from flightsym import propulsion as pr
from flightsym.errors import NonFiniteInputError, OutOfRangeError, ShapeError

RNG = np.random.default_rng(11)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.floats(1e-3, 1e7), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_exact_thrust_matches_rotated_axis(T, mu1, mu2):
    T_b = pr.thrust_body(T, mu1, mu2)
    direction = Rotation.from_euler("ZY", [mu2, -mu1]).apply([1.0, 0.0, 0.0])
    np.testing.assert_allclose(T_b, T * direction, rtol=0, atol=1e-13 * max(T, 1.0))
    assert np.linalg.norm(T_b) == pytest.approx(T, rel=1e-13)


def test_small_angle_thrust_error_is_second_order():
    T = 2.0e5
    a, b = 0.7, -1.3  # directions of approach in (mu1, mu2)
    errors = []
    for eps in (1e-1, 5e-2, 2.5e-2, 1.25e-2):
        exact = pr.thrust_body(T, a * eps, b * eps)
        small = pr.thrust_body_small_angle(T, a * eps, b * eps)
        errors.append(np.linalg.norm(small - exact))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 4.0, rtol=0.02)  # halving the angles quarters the error
    # leading term from the Taylor series of (eq. 2.106): x error = T (mu1^2 + mu2^2) / 2
    eps = 1e-4
    dx = pr.thrust_body_small_angle(T, a * eps, b * eps)[0] - pr.thrust_body(T, a * eps, b * eps)[0]
    assert dx / eps**2 == pytest.approx(T * (a * a + b * b) / 2, rel=1e-3)
    np.testing.assert_allclose(pr.thrust_body_small_angle(T, 0.0, 0.0), pr.thrust_body(T, 0.0, 0.0), atol=0)


def test_thrust_batched_and_symbolic():
    T = RNG.uniform(1e3, 1e5, 5)
    m1 = RNG.uniform(-0.2, 0.2, 5)
    m2 = RNG.uniform(-0.2, 0.2, 5)
    exact = pr.thrust_body(T, m1, m2)
    small = pr.thrust_body_small_angle(T, m1, m2)
    assert exact.shape == small.shape == (5, 3)
    s = ca.SX.sym("s", 3)
    f = ca.Function(
        "f", [s], [pr.thrust_body(s[0], s[1], s[2]), pr.thrust_body_small_angle(s[0], s[1], s[2])]
    )
    for k in range(5):
        e, sm = f([T[k], m1[k], m2[k]])
        np.testing.assert_allclose(np.array(e).ravel(), exact[k], rtol=1e-14)
        np.testing.assert_allclose(np.array(sm).ravel(), small[k], rtol=1e-14)


def test_thrust_torque_against_numpy_cross_and_tvc_closed_form():
    r = RNG.normal(size=(6, 3))
    T_b = RNG.normal(size=(6, 3)) * 1e4
    np.testing.assert_allclose(pr.thrust_torque(r, T_b), np.cross(r, T_b), rtol=1e-14)
    # nozzle a distance l behind the centre of mass, deflected by mu1 towards k: a nose-up pitch torque
    l_arm, T, mu1 = 3.0, 5e4, 0.05
    tau = pr.thrust_torque([-l_arm, 0.0, 0.0], pr.thrust_body(T, mu1, 0.0))
    np.testing.assert_allclose(tau, [0.0, l_arm * T * math.sin(mu1), 0.0], atol=1e-9)


def test_thrust_torque_symbolic_and_mixed():
    T = ca.SX.sym("T")
    mu = ca.SX.sym("mu", 2)
    r = np.array([-2.0, 0.1, 0.3])
    tau = pr.thrust_torque(r, pr.thrust_body(T, mu[0], mu[1]))
    f = ca.Function("tau", [T, mu], [tau])
    got = np.array(f(1e4, [0.02, -0.03])).ravel()
    np.testing.assert_allclose(got, np.cross(r, pr.thrust_body(1e4, 0.02, -0.03)), rtol=1e-13)
    rs = ca.SX.sym("r", 3)
    g = ca.Function("g", [rs, T, mu], [pr.thrust_torque(rs, pr.thrust_body(T, mu[0], mu[1]))])
    np.testing.assert_allclose(np.array(g(r, 1e4, [0.02, -0.03])).ravel(), got, rtol=1e-14)


def test_thrust_torque_bad_shape():
    with pytest.raises(ShapeError, match="thrust point r_b"):
        pr.thrust_torque([1.0, 2.0], [1.0, 0.0, 0.0])
    with pytest.raises(ShapeError, match="thrust vector T_b"):
        pr.thrust_torque([1.0, 2.0, 3.0], 5.0)


def test_mass_rate_and_isp():
    assert pr.mass_rate(1e4, 2500.0) == pytest.approx(-4.0)
    assert pr.exhaust_velocity_from_isp(300.0) == pytest.approx(300.0 * 9.80665)
    assert pr.mass_rate_from_isp(9.80665e3, 100.0) == pytest.approx(-10.0)
    np.testing.assert_allclose(pr.mass_rate(np.array([1.0, 2.0]), np.array([1.0, 4.0])), [-1.0, -0.5])
    s = ca.SX.sym("s", 2)
    f = ca.Function("md", [s], [pr.mass_rate(s[0], s[1]), pr.mass_rate_from_isp(s[0], s[1])])
    md, md_isp = f([1e4, 250.0])
    assert float(md) == pytest.approx(-40.0)
    assert float(md_isp) == pytest.approx(-1e4 / (250.0 * 9.80665))


def test_mass_rate_reproduces_rocket_equation():
    # Constant thrust in free space (Exercise 2.7 without gravity or drag): dv/dt = T/m, dm/dt = -T/v_e.
    T, v_e, m0, m1 = 2.0e5, 3000.0, 1.0e4, 4.0e3
    burn = (m0 - m1) * v_e / T

    def rhs(_t, y):
        return [T / y[1], float(pr.mass_rate(T, v_e))]

    sol = solve_ivp(rhs, (0.0, burn), [0.0, m0], rtol=1e-11, atol=1e-9)
    assert sol.y[1, -1] == pytest.approx(m1, rel=1e-9)
    assert sol.y[0, -1] == pytest.approx(v_e * math.log(m0 / m1), rel=1e-9)  # Tsiolkovsky


@pytest.mark.parametrize("bad", [0.0, -10.0, np.array([100.0, 0.0])])
def test_non_positive_exhaust_speed_raises(bad):
    with pytest.raises(OutOfRangeError, match="exhaust speed v_e must be > 0"):
        pr.mass_rate(1e3, bad)


def test_non_finite_and_bad_isp_raise():
    with pytest.raises(NonFiniteInputError, match="v_e"):
        pr.mass_rate(1e3, np.nan)
    with pytest.raises(OutOfRangeError, match="specific impulse isp"):
        pr.mass_rate_from_isp(1e3, -1.0)
    with pytest.raises(OutOfRangeError, match="standard gravity g0"):
        pr.exhaust_velocity_from_isp(300.0, g0=0.0)
    with pytest.raises(NonFiniteInputError, match="isp"):
        pr.exhaust_velocity_from_isp(np.inf)
