"""Rigid-body kinetics (eqs. 2.1-2.19, 2.57-2.63) against closed forms and conservation laws."""

import casadi as ca
import numpy as np
import pytest

from flightsym import rigidbody
from flightsym.assemble.rigid_body import rigid_body_model
from flightsym.errors import InertiaError, ShapeError
from flightsym.simulate import simulate

TIGHT = {"rtol": 1e-13, "atol": 1e-13}


def x0_for(model, **values):
    x0 = dict.fromkeys(model.states.names, 0.0)
    if "q4" in x0:
        x0["q4"] = 1.0
    x0.update(values)
    return x0


def test_inertia_validation():
    J = rigidbody.inertia_tensor(10.0, 20.0, 25.0, Jxz=-1.0)
    np.testing.assert_array_equal(rigidbody.validate_inertia(J), J)
    with pytest.raises(InertiaError, match="not symmetric"):
        rigidbody.validate_inertia([[1, 0.5, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(InertiaError, match="not positive definite"):
        rigidbody.validate_inertia(np.diag([1.0, -1.0, 1.0]))
    with pytest.raises(InertiaError, match="triangle inequality"):
        rigidbody.validate_inertia(np.diag([1.0, 1.0, 3.0]))
    with pytest.raises(InertiaError, match="non-finite"):
        rigidbody.validate_inertia(np.diag([1.0, np.nan, 1.0]))
    with pytest.raises(ShapeError, match="3x3"):
        rigidbody.validate_inertia(np.eye(2))
    with pytest.raises(InertiaError, match="mass"):
        rigidbody.validate_mass(-2.0)


def test_kinetics_numpy_batch_and_casadi_agree():
    rng = np.random.default_rng(1)
    J = rigidbody.inertia_tensor(3.0, 4.0, 5.0, 0.1, -0.2, 0.05)
    w = rng.normal(size=(20, 3))
    tau = rng.normal(size=(20, 3))
    HR = np.array([0.3, -0.1, 0.7])
    wd = rigidbody.rotational_kinetics(tau, J, w, HR)
    # closed form check of eq. 2.59: J wdot + w x (J w + H_R) = tau
    resid = np.einsum("ij,nj->ni", J, wd) + np.cross(w, w @ J.T + HR) - tau
    np.testing.assert_allclose(resid, 0.0, atol=1e-13)
    ws, ts = ca.SX.sym("w", 3), ca.SX.sym("t", 3)
    fn = ca.Function("f", [ws, ts], [rigidbody.rotational_kinetics(ts, ca.DM(J), ws, ca.DM(HR))])
    np.testing.assert_allclose(np.asarray(fn(w[3], tau[3])).ravel(), wd[3], rtol=1e-13)
    vd = rigidbody.translational_kinetics(tau, np.full(20, 2.0), w, w[::-1])
    np.testing.assert_allclose(vd, tau / 2.0 - np.cross(w[::-1], w), rtol=1e-14)


def test_torque_free_axisymmetric_precession_closed_form():
    It, Ia = 100.0, 160.0
    model = rigid_body_model(attitude="quaternion").with_parameters(Jxx=It, Jyy=It, Jzz=Ia)
    w10, w20, w3 = 0.05, -0.02, 0.8
    t = np.linspace(0, 60, 121)
    traj = simulate(model, x0_for(model, P=w10, Q=w20, R=w3), None, t, **TIGHT)
    lam = (Ia - It) / It * w3
    np.testing.assert_allclose(traj["P"], w10 * np.cos(lam * t) - w20 * np.sin(lam * t), atol=1e-10)
    np.testing.assert_allclose(traj["Q"], w10 * np.sin(lam * t) + w20 * np.cos(lam * t), atol=1e-10)
    np.testing.assert_allclose(traj["R"], w3, atol=1e-12)


@pytest.mark.parametrize("attitude", ["quaternion", "321", "313"])
def test_energy_and_momentum_conserved_tumbling(attitude):
    model = rigid_body_model(attitude=attitude).with_parameters(Jxx=120.0, Jyy=170.0, Jzz=230.0, Jxz=-8.0)
    extra = {} if attitude == "quaternion" else {"theta": 0.6, "phi": 0.2, "psi": 0.1}
    x0 = x0_for(model, P=0.3, Q=0.05, R=-0.2, **extra)
    t = np.linspace(0, 100, 101)
    traj = simulate(model, x0, None, t, **TIGHT)
    H = np.column_stack([traj["Hx"], traj["Hy"], traj["Hz"]])
    # inertial angular momentum is constant as a vector, energy as a scalar (1e-9 over 100 s)
    np.testing.assert_allclose(H, np.broadcast_to(H[0], H.shape), rtol=0, atol=1e-9 * np.linalg.norm(H[0]))
    np.testing.assert_allclose(traj["T_rot"], traj["T_rot"][0], rtol=1e-9)


def test_equilibrium_spin_about_principal_axis():
    model = rigid_body_model().with_parameters(Jxx=2.0, Jyy=3.0, Jzz=4.0)
    x0 = x0_for(model, R=1.5)
    xdot = model.state_derivative(x0)
    named = model.named("states", xdot)
    assert named["P"] == 0.0 and named["Q"] == 0.0 and named["R"] == 0.0
    # a spinning body about z: quaternion rotates at half rate about z only
    assert named["q3"] == pytest.approx(0.75)


def test_gyrostat_with_rotor_momentum():
    # With H_R the total momentum J w + H_R is conserved (eq. 2.59), and the spin about an axis
    # carrying the rotor is an equilibrium even for the intermediate axis.
    model = rigid_body_model(rotors=True).with_parameters(Jxx=10.0, Jyy=20.0, Jzz=30.0, HRy=5.0)
    named = model.named("states", model.state_derivative(x0_for(model, Q=0.5)))
    assert named["P"] == 0.0 and named["R"] == 0.0
    t = np.linspace(0, 100, 51)
    traj = simulate(model, x0_for(model, P=0.1, Q=0.4, R=0.1), None, t, **TIGHT)
    H = np.column_stack([traj["Hx"], traj["Hy"], traj["Hz"]])
    np.testing.assert_allclose(H, np.broadcast_to(H[0], H.shape), atol=1e-9 * np.linalg.norm(H[0]))
    # rotor-free rigid-body energy is conserved for constant H_R (w . (w x H) = 0)
    np.testing.assert_allclose(traj["T_rot"], traj["T_rot"][0], rtol=1e-9)
    # the rotor stabilizes spin about the intermediate axis: Q stays near its initial value
    stiff = simulate(model, x0_for(model, P=1e-3, Q=0.5, R=1e-3), None, t, **TIGHT)
    assert np.max(np.abs(stiff["Q"] - 0.5)) < 1e-3


def test_uniform_gravity_free_fall_and_rotating_frame():
    model = rigid_body_model(gravity="uniform").with_parameters(gz=9.81)
    traj = simulate(model, x0_for(model, vx=3.0), None, np.linspace(0, 2, 5), **TIGHT)
    np.testing.assert_allclose(traj["z"], 0.5 * 9.81 * traj.t**2, rtol=1e-10)
    np.testing.assert_allclose(traj["x"], 3.0 * traj.t, rtol=1e-10)
    # A body at rest in inertial space, seen from a frame rotating at Omega about z (eqs. 2.60-2.61):
    # its position rotates backwards at -Omega.
    rot = rigid_body_model(frame="rotating").with_parameters(Omega=0.1)
    t = np.linspace(0, 10, 11)
    traj = simulate(rot, x0_for(rot, x=1.0), None, t, **TIGHT)
    np.testing.assert_allclose(traj["x"], np.cos(0.1 * t), atol=1e-10)
    np.testing.assert_allclose(traj["y"], -np.sin(0.1 * t), atol=1e-10)


def test_variable_mass():
    model = rigid_body_model(variable_mass=True).with_parameters(m0=10.0, Jxx=1, Jyy=1, Jzz=1)
    x0 = x0_for(model, m=10.0, vx=0.0)
    # constant thrust along body x with mass flow: v(t) = ve ln(m0/m(t)) when F = ve * mdot
    ve, mdot = 300.0, 0.5
    u = {"Fx_c": ve * mdot, "Fy_c": 0.0, "Fz_c": 0.0, "L_c": 0.0, "M_c": 0.0, "N_c": 0.0, "mdot": mdot}
    t = np.linspace(0, 8, 9)
    traj = simulate(model, x0, u, t, **TIGHT)
    m = 10.0 - mdot * t
    np.testing.assert_allclose(traj["m"], m, rtol=1e-12)
    np.testing.assert_allclose(traj["vx"], ve * np.log(10.0 / m), rtol=1e-9)


def test_non_physical_parameters_rejected_by_name():
    model = rigid_body_model()
    with pytest.raises(InertiaError, match="not positive definite"):
        model.with_parameters(Jxx=-1.0)
    with pytest.raises(InertiaError, match="triangle inequality"):
        model.state_derivative(x0_for(model), p={"Jxx": 1.0, "Jyy": 1.0, "Jzz": 5.0})
    with pytest.raises(InertiaError, match="parameter 'm'"):
        model.state_derivative(x0_for(model), p={"m": 0.0})
    # a physical override passes
    model.state_derivative(x0_for(model), p={"Jxx": 2.0, "Jyy": 2.0, "Jzz": 3.0})


def test_unknown_builder_keyword_is_an_error():
    from flightsym import load_model
    from flightsym.errors import SpecificationError

    with pytest.raises(SpecificationError, match="bogus"):
        load_model("rigid_body", bogus=1)
    with pytest.raises(Exception, match="unknown Euler sequence|sequence"):
        rigid_body_model(attitude="322")
