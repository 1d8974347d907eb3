"""Single-axis gyros (eqs. 2.134-2.145), Example 2.3 / Fig. 2.15 and Exercise 2.9."""

import casadi as ca
import control
import numpy as np
import pytest

from flightsym.design import gyro_tf
from flightsym.errors import SpecificationError
from flightsym.sensors import gyro as G
from flightsym.sensors.models import rate_gyro_model, rate_integrating_gyro_model
from flightsym.simulate import simulate

P = G.EXAMPLE_2_3
H, J, c, k = P["H_r"], P["J"], P["c"], P["k"]


def test_eq_2_134_cross_product_and_linearization():
    rng = np.random.default_rng(0)
    th, td, pd = rng.normal(scale=0.3, size=(3, 50))
    out = G.rate_gyro_rotor_momentum_rate(H, th, td, pd)
    ref = H * np.stack([-td * np.sin(th), pd * np.cos(th), -td * np.cos(th)], axis=-1)  # printed eq. 2.134
    np.testing.assert_allclose(out, ref, rtol=1e-13, atol=1e-18)
    # eq. 2.135: the linearization error of the gimbal-axis torque is O(theta^2)
    small = G.rate_gyro_rotor_momentum_rate(H, 1e-3, 0.0, 2.0)
    assert small[1] == pytest.approx(H * 2.0, rel=1e-6)
    s = ca.SX.sym("s", 3)
    fn = ca.Function("f", [s], [G.rate_gyro_rotor_momentum_rate(H, s[0], s[1], s[2])])
    np.testing.assert_allclose(np.asarray(fn([th[0], td[0], pd[0]])).ravel(), out[0], rtol=1e-13)


def test_steady_states_and_time_constants_closed_form():
    # eq. 2.137 from the gimbal equation: acceleration vanishes at theta_e with theta_dot = 0
    th_e = G.rate_gyro_steady_state(0.1, H, k)
    assert th_e == pytest.approx(-H * 0.1 / k, rel=1e-15)
    assert G.rate_gyro_gimbal_acceleration(th_e, 0.0, 0.1, H, J, c, k) == pytest.approx(0.0, abs=1e-9)
    assert G.rate_integrating_gyro_steady_state(0.1, H, c) == pytest.approx(-0.2, rel=1e-12)  # eq. 2.142
    assert G.rate_gyro_gain(H, k, 100.0) == pytest.approx(100 * 1e4 / 3.03e5, rel=1e-12)  # eq. 2.139
    assert G.rate_integrating_gyro_gain(H, c, 10.0) == pytest.approx(-20.0, rel=1e-12)  # eq. 2.144
    assert G.rate_integrating_gyro_time_constant(J, c) == pytest.approx(34 / 5000, rel=1e-12)
    assert G.rate_gyro_natural_frequency(J, k) == pytest.approx(np.sqrt(3.03e5 / 34), rel=1e-12)
    assert G.rate_gyro_damping_ratio(J, c, k) == pytest.approx(5000 / (2 * np.sqrt(3.03e5 * 34)), rel=1e-12)
    # transfer-function DC gains agree with eqs. 2.137/2.139/2.142
    assert control.dcgain(gyro_tf.rate_gyro_tf(H, J, c, k, 100.0)) == pytest.approx(
        -G.rate_gyro_gain(H, k, 100.0)
    )
    rig = gyro_tf.rate_integrating_gyro_tf(H, J, c, 10.0, input="displacement")
    assert control.dcgain(rig) == pytest.approx(G.rate_integrating_gyro_gain(H, c, 10.0), rel=1e-12)
    assert np.real(rig.poles()[0]) == pytest.approx(
        -1 / G.rate_integrating_gyro_time_constant(J, c), rel=1e-12
    )


def test_rate_gyro_model_matches_transfer_function_and_steady_state():
    m = rate_gyro_model()
    t = np.linspace(0, 0.2, 401)
    traj = simulate(m, {"theta": 0.0, "theta_dot": 0.0}, u={"psi_dot": 0.1}, t=t)
    ref = control.step_response(0.1 * gyro_tf.rate_gyro_tf(H, J, c, k, 100.0), t).outputs
    np.testing.assert_allclose(
        traj["e"], np.squeeze(ref), atol=1e-7
    )  # CVODES (atol 1e-10 rad x 100 V/rad) vs exact step
    assert traj["theta"][-1] == pytest.approx(G.rate_gyro_steady_state(0.1, H, k), rel=1e-6)
    # noise input w enters the output additively
    y = m.output({"theta": 0.01, "theta_dot": 0.0}, w={"w": 0.5})
    assert y[0] == pytest.approx(100 * 0.01 + 0.5)
    # exact gimbal torque (cos theta of eq. 2.134): same steady state to O(theta^2)
    mn = rate_gyro_model(small_angle=False)
    trn = simulate(mn, {"theta": 0.0, "theta_dot": 0.0}, u={"psi_dot": 0.1}, t=t)
    assert trn["theta"][-1] == pytest.approx(traj["theta"][-1], rel=1e-4)


def test_rate_integrating_gyro_closed_form_eq_2_145():
    # A step of 0.1 rad in vehicle attitude is an impulse 0.1 delta(t) in rate: theta_dot(0+) = -H 0.1/J.
    m = rate_integrating_gyro_model()
    t = np.linspace(0, 0.05, 201)
    traj = simulate(m, {"theta": 0.0, "theta_dot": -H * 0.1 / J}, t=t)
    np.testing.assert_allclose(
        traj["theta"], G.rate_integrating_gyro_step_response(t, 0.1, H, J, c), atol=1e-10
    )
    np.testing.assert_allclose(traj["e"], 10.0 * traj["theta"], rtol=1e-14)
    ideal = gyro_tf.rate_integrating_gyro_ideal_tf(H, c, 10.0, input="rate")
    for w in (0.5j, 3j, 40j):  # eq. 2.143: K_rig / s with K_rig = -K_theta H / c
        assert ideal(w) * w == pytest.approx(-20.0, rel=1e-12)


def test_example_2_3_fig_2_15_numbers():
    res = gyro_tf.example_2_3()
    rg, rig = res.rate_gyro, res.rate_integrating_gyro
    # (a) 0.1 rad/s rate step, 100 V/rad: e_ss = -100 H 0.1/k = -0.330 V (eqs. 2.137, 2.139)
    assert rg.final_value == pytest.approx(-100 * 1e4 * 0.1 / 3.03e5, rel=1e-12)
    assert rg.y[-1] == pytest.approx(rg.final_value, rel=1e-6)
    # (b) 0.1 rad attitude step, 10 V/rad: e_ss = -10 H 0.1/c = -2 V (eq. 2.142)
    assert rig.final_value == pytest.approx(-2.0, rel=1e-12)
    # first-order 2 % settling time T ln 50 (closed form of eq. 2.145); grid step 5e-6 s
    assert rig.settling_time == pytest.approx(34 / 5000 * np.log(50), abs=1e-5)
    np.testing.assert_allclose(
        rig.y, G.rate_integrating_gyro_step_response(rig.t, 0.1, H, J, c) * 10, atol=1e-9
    )
    # rate gyro: zeta = 0.779, overshoot exp(-pi zeta/sqrt(1-zeta^2)) ~ 2.0 %, 2 % settling 0.0546 s
    zeta = G.rate_gyro_damping_ratio(J, c, k)
    assert rg.overshoot == pytest.approx(np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)), rel=1e-4)
    assert rg.settling_time == pytest.approx(0.0546, abs=5e-4)
    # the chapter: the rate-integrating gyro settles in "about half" the rate gyro's time (0.04 s read off
    # Fig. 2.15; the 2 % criterion gives 0.027 s vs 0.055 s, ratio 0.49)
    assert 0.4 < rig.settling_time / rg.settling_time < 0.6
    # MATLAB commands of Example 2.3 (unit steps of -1e4/(34s^2+5000s+3.03e5), -1e4/(34s+5000)) are the
    # g-cm^2 forms of the same transfer functions
    cgs = control.tf([-1e4], [34, 5000, 3.03e5])
    w = np.array([1.0, 30.0, 300.0]) * 1j
    np.testing.assert_allclose(cgs(w), gyro_tf.rate_gyro_tf(H, J, c, k)(w), rtol=1e-12)


def test_exercise_2_9_rate_gyro_cannot_hold_a_displacement():
    Gd = gyro_tf.rate_gyro_displacement_tf(H, J, c, k, 100.0)
    s = control.tf("s")
    # final-value theorem: impulse 0.1 -> Y = 0.1 G_d; step 0.1 -> Y = 0.1 G_d / s; both limits are 0
    assert gyro_tf.final_value(0.1 * Gd) == pytest.approx(0.0, abs=1e-15)
    assert gyro_tf.final_value(0.1 * Gd / s) == pytest.approx(0.0, abs=1e-15)
    t = np.linspace(0, 0.3, 3001)
    imp = 0.1 * np.squeeze(control.impulse_response(Gd, t).outputs)
    stp = 0.1 * np.squeeze(control.step_response(Gd, t).outputs)
    assert abs(imp[-1]) < 1e-4 * np.max(np.abs(imp)) and abs(stp[-1]) < 1e-4 * np.max(np.abs(stp))
    # step of displacement = impulse of rate: the model from theta_dot(0+) = -H 0.1/J gives the same theta
    traj = simulate(rate_gyro_model(), {"theta": 0.0, "theta_dot": -H * 0.1 / J}, t=t)
    np.testing.assert_allclose(traj["e"], stp, atol=1e-6 * np.max(np.abs(stp)))
    assert np.max(np.abs(stp)) > 0.1  # it does respond transiently (peak of a few tenths of a volt)
    # a ramp in attitude (constant rate 1 rad/s) is what it measures: e -> -K_rg (eq. 2.139)
    assert gyro_tf.final_value(Gd / s**2) == pytest.approx(-G.rate_gyro_gain(H, k, 100.0), rel=1e-9)
    with pytest.raises(SpecificationError, match="final-value theorem"):
        gyro_tf.final_value(Gd / s**3)  # a ramp in rate: the output grows without bound


def test_bad_inputs_gyros():
    with pytest.raises(SpecificationError, match="J"):
        G.rate_gyro_gimbal_acceleration(0, 0, 0, H, -1.0, c, k)
    with pytest.raises(SpecificationError, match="k"):
        G.rate_gyro_steady_state(0.1, H, 0.0)
    with pytest.raises(SpecificationError, match="t must be"):
        G.rate_integrating_gyro_step_response(-1.0, 0.1, H, J, c)
    with pytest.raises(SpecificationError, match="c"):
        gyro_tf.rate_gyro_tf(H, J, -1.0, k)
    with pytest.raises(SpecificationError, match="input"):
        gyro_tf.rate_integrating_gyro_tf(H, J, c, input="angle")
    with pytest.raises(SpecificationError, match="input"):
        gyro_tf.rate_integrating_gyro_ideal_tf(H, c, input="angle")
    with pytest.raises(SpecificationError, match="SISO"):
        gyro_tf.step_characteristics(control.tf([[[1]], [[1]]], [[[1, 1]], [[1, 1]]]), 1.0)
    with pytest.raises(SpecificationError, match="stable"):
        gyro_tf.step_characteristics(control.tf([1], [1, 0]), 1.0)
    with pytest.raises(SpecificationError, match="settled"):
        gyro_tf.step_characteristics(gyro_tf.rate_gyro_tf(H, J, c, k), 0.01)
    with pytest.raises(SpecificationError, match="c"):
        rate_integrating_gyro_model(c=0.0)
