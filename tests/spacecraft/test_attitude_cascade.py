"""Spacecraft attitude models (Fig. 2.8, eqs. 2.74-2.75): torque-free rotation and the kinetics->kinematics cascade.

Oracles: the closed-form torque-free motion of an axisymmetric body (``R`` constant, transverse rate turning at
``λ = (Ja - Jt) R / Jt``); conservation of the inertial angular momentum and of the rotational energy for an
asymmetric tumbling body; constant-torque spin-up ``R = N t / Jzz``; the cascade of the two separate block models
(kinetics, then kinematics driven by the kinetics' output) against the combined model; quaternion vs Euler-angle
attitude.  Tolerances 1e-9 (CVODES rtol = atol = 1e-12) unless stated.
"""

import math

import numpy as np
import pytest

from flightsym import rotations
from flightsym.assemble.spacecraft import (
    attitude_model,
    gyrostat_model,
    rotational_kinematics_model,
    rotational_kinetics_model,
)
from flightsym.errors import InertiaError, ModelDefinitionError
from flightsym.simulate import simulate

TIGHT = {"rtol": 1e-12, "atol": 1e-12}
P_AXI = {"Jxx": 80.0, "Jyy": 80.0, "Jzz": 120.0}


@pytest.fixture(scope="module")
def model():
    return attitude_model()


def _x0(model, **values):
    x = dict.fromkeys(model.states.names, 0.0)
    if "q4" in x:
        x["q4"] = 1.0
    x.update(values)
    return x


def test_signals(model):
    assert model.states.names == ("P", "Q", "R", "q1", "q2", "q3", "q4")
    assert model.inputs.names == ("L_c", "M_c", "N_c")
    assert model.disturbances.names == ("L_d", "M_d", "N_d")
    assert model.quaternions == (("q1", "q2", "q3", "q4"),)
    kin = rotational_kinematics_model()
    assert kin.inputs.names == ("P", "Q", "R") and kin.states.names == ("q1", "q2", "q3", "q4")
    assert rotational_kinetics_model().outputs.names[:3] == ("omega_x", "omega_y", "omega_z")


def test_torque_free_axisymmetric_closed_form(model):
    p0, r0 = 0.05, 0.4
    lam = (120.0 - 80.0) / 80.0 * r0
    t = np.linspace(0.0, 100.0, 201)
    traj = simulate(model, _x0(model, P=p0, R=r0), None, t, p=P_AXI, **TIGHT)
    np.testing.assert_allclose(traj["P"], p0 * np.cos(lam * t), atol=1e-9)
    np.testing.assert_allclose(traj["Q"], p0 * np.sin(lam * t), atol=1e-9)
    np.testing.assert_allclose(traj["R"], r0, rtol=1e-12)


def test_torque_free_asymmetric_conserves_H_and_energy(model):
    p = {"Jxx": 100.0, "Jyy": 150.0, "Jzz": 200.0, "Jxz": -10.0, "Jxy": 5.0}
    w0 = {"P": 0.01, "Q": 0.6, "R": 0.02}  # near the unstable intermediate axis: a full tumble
    t = np.linspace(0.0, 200.0, 401)
    traj = simulate(model, _x0(model, **w0), None, t, p=p, **TIGHT)
    H = np.c_[traj["Hx"], traj["Hy"], traj["Hz"]]
    np.testing.assert_allclose(H, np.tile(H[0], (len(t), 1)), atol=1e-9 * np.linalg.norm(H[0]))
    np.testing.assert_allclose(traj["T_rot"], traj["T_rot"][0], rtol=1e-9)
    assert np.min(traj["Q"]) < -0.3  # it did tumble


def test_control_torque_spin_up(model):
    N = 2.0
    t = np.linspace(0.0, 10.0, 11)
    traj = simulate(model, _x0(model), {"L_c": 0.0, "M_c": 0.0, "N_c": N}, t, p=P_AXI, **TIGHT)
    np.testing.assert_allclose(traj["R"], N * t / 120.0, rtol=1e-12, atol=1e-15)
    # about z from rest: the attitude is a rotation by ∫R dt about z
    angle = 0.5 * N * t**2 / 120.0
    np.testing.assert_allclose(traj["q3"], np.sin(angle / 2), atol=1e-9)
    np.testing.assert_allclose(traj["q4"], np.cos(angle / 2), atol=1e-9)
    # a disturbance torque enters like a control torque (eq. 2.66)
    traj_d = simulate(model, _x0(model), None, t, nu=[0.0, 0.0, N], p=P_AXI, **TIGHT)
    np.testing.assert_allclose(traj_d.x, traj.x, atol=1e-12)


def test_cascade_of_blocks_equals_combined_model(model):
    """Fig. 2.8: kinetics output ω(t) drives the kinematics block; same attitude as the combined model."""
    p = {"Jxx": 100.0, "Jyy": 150.0, "Jzz": 200.0}
    w0 = {"P": 0.2, "Q": 0.1, "R": 0.3}
    t = np.linspace(0.0, 30.0, 61)
    torque = {"L_c": 0.5, "M_c": -0.2, "N_c": 0.1}
    full = simulate(model, _x0(model, **w0), torque, t, p=p, **TIGHT)
    kinetics = rotational_kinetics_model()
    k_traj = simulate(kinetics, w0, torque, t, p=p, **TIGHT)
    np.testing.assert_allclose(
        np.c_[k_traj["omega_x"], k_traj["omega_y"], k_traj["omega_z"]], full.x[:, :3], atol=1e-10
    )
    kinematics = rotational_kinematics_model()

    def omega_of_t(s, x):  # the kinetics block's output, interpolated from its own samples
        return kinetics.output(k_traj.state_at(s))[:3]

    # cubic interpolation of ω between 0.5 s samples limits this comparison (1.2e-7 measured)
    q_traj = simulate(
        kinematics, {"q4": 1.0, "q1": 0, "q2": 0, "q3": 0}, omega_of_t, t, rtol=1e-11, atol=1e-12
    )
    np.testing.assert_allclose(q_traj.x, full.x[:, 3:], atol=5e-7)


def test_kinematics_block_driven_by_exact_torque_free_rates(model):
    """The kinematics block fed the closed-form torque-free ω(t) of an axisymmetric body (no interpolation)."""
    p0, r0 = 0.05, 0.4
    lam = (120.0 - 80.0) / 80.0 * r0
    t = np.linspace(0.0, 60.0, 61)
    full = simulate(model, _x0(model, P=p0, R=r0), None, t, p=P_AXI, **TIGHT)
    kinematics = rotational_kinematics_model()

    def omega(s, x):
        return [p0 * math.cos(lam * s), p0 * math.sin(lam * s), r0]

    q = simulate(kinematics, {"q1": 0, "q2": 0, "q3": 0, "q4": 1.0}, omega, t, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(q.x, full.x[:, 3:], atol=1e-9)


def test_euler_attitude_matches_quaternion(model):
    e_model = attitude_model(attitude="321", name="att321")
    assert e_model.states.names[3:] == ("psi", "theta", "phi")
    w0 = {"P": 0.05, "Q": -0.03, "R": 0.1}
    p = {"Jxx": 100.0, "Jyy": 150.0, "Jzz": 200.0}
    t = np.linspace(0.0, 20.0, 21)
    tq = simulate(model, _x0(model, **w0), [0.0, 0.3, 0.0], t, p=p, **TIGHT)
    te = simulate(e_model, _x0(e_model, **w0), [0.0, 0.3, 0.0], t, p=p, **TIGHT)
    np.testing.assert_allclose(te.x[:, :3], tq.x[:, :3], atol=1e-10)
    Cq = np.asarray(rotations.dcm_from_quat(tq.x[-1, 3:] / np.linalg.norm(tq.x[-1, 3:])))
    Ce = np.asarray(rotations.dcm_from_euler("321", te.x[-1, 3:]))
    np.testing.assert_allclose(Ce, Cq, atol=1e-9)
    # the kinematics block's C outputs are the inertial-to-body matrix
    kin = rotational_kinematics_model()
    C_out = kin.output(tq.x[-1, 3:] / np.linalg.norm(tq.x[-1, 3:])).reshape(3, 3)
    np.testing.assert_allclose(C_out, Cq, atol=1e-14)


def test_us_units_and_gyrostat_parameter_form():
    us = attitude_model(units="US", name="att_us")
    assert us.units()["L_c"] == "lbf*ft" and us.units()["Jxx"] == "slug*ft^2"
    g = gyrostat_model(rotor="parameter", attitude=None)
    assert g.states.names == ("P", "Q", "R") and "HRz" in g.parameters.names
    # rotor momentum along z with zero body rate is an equilibrium; along x with a z spin it is not
    assert np.allclose(g.state_derivative([0.0, 0.0, 0.0], p={"HRz": 5.0}), 0.0)
    d = g.state_derivative([0.0, 0.0, 0.5], p={"HRx": 5.0, "Jxx": 2.0, "Jyy": 2.0, "Jzz": 2.0})
    np.testing.assert_allclose(d, [0.0, -0.5 * 5.0 / 2.0, 0.0], atol=1e-15)  # -ω x H_R / J


def test_bad_input(model):
    for bad in ("xyz", "3x1", "331", 321, None):
        with pytest.raises(ModelDefinitionError, match="attitude"):
            attitude_model(attitude=bad)
    with pytest.raises(ModelDefinitionError, match="attitude"):
        rotational_kinematics_model(attitude="quat")
    with pytest.raises(ModelDefinitionError, match="units"):
        attitude_model(units="km")
    with pytest.raises(ModelDefinitionError, match="units"):
        rotational_kinetics_model(units="cgs")
    with pytest.raises(InertiaError, match="positive definite"):
        model.with_parameters(Jxx=-1.0)
    with pytest.raises(InertiaError, match="triangle"):
        model.state_derivative(_x0(model), p={"Jxx": 1.0, "Jyy": 1.0, "Jzz": 3.0})
    with pytest.raises(InertiaError, match="positive definite"):
        simulate(model, _x0(model), None, [0.0, 1.0], p={"Jxy": 5.0})
    assert math.isfinite(model.state_derivative(_x0(model, P=1.0))[0])
