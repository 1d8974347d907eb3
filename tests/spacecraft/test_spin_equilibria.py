"""Spin equilibria and their stability (section 2.4.2): major/minor axis stable, intermediate unstable.

Oracles: the closed-form eigenvalues ``λ² = -((J_a-J_b)Ω + h)((J_a-J_c)Ω + h)/(J_b J_c)`` of the linearized
torque-free Euler equations (eq. 2.59), derived by hand; a finite-difference Jacobian of the numeric state
derivative; and a nonlinear simulation (a perturbed intermediate-axis spin departs, a major-axis spin
stays close).  Tolerances: eigenvalues 1e-12 relative to the spin rate; finite differences 1e-6.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flightsym.assemble.rigid_body import rigid_body_model
from flightsym.assemble.spacecraft import (
    attitude_model,
    gyrostat_model,
    rotational_kinetics_model,
    spin_equilibrium,
    spin_stability_closed_form,
)
from flightsym.errors import InertiaError, NonFiniteInputError, OutOfRangeError, SpecificationError
from flightsym.rotations import dcm_from_euler
from flightsym.simulate import simulate

P_DIAG = {"Jxx": 100.0, "Jyy": 150.0, "Jzz": 200.0}


@pytest.fixture(scope="module")
def model():
    return attitude_model()


def assert_same_spectrum(a, b, atol):
    """Spectra of the form {0, +λ, -λ} (λ real or imaginary): compare sorted real and imaginary parts."""
    np.testing.assert_allclose(np.sort(np.real(a)), np.sort(np.real(b)), atol=atol)
    np.testing.assert_allclose(np.sort(np.imag(a)), np.sort(np.imag(b)), atol=atol)


@pytest.mark.parametrize(
    ("axis", "body", "index", "expected"),
    [("minor", "x", 0, "stable"), ("intermediate", "y", 1, "unstable"), ("major", "z", 2, "stable")],
)
def test_principal_axis_spins_diagonal_inertia(model, axis, body, index, expected):
    rate = 0.7
    eq = spin_equilibrium(model, axis, rate, p=P_DIAG)
    assert eq.axis == axis and eq.stability == expected
    np.testing.assert_allclose(np.abs(eq.axis_vector), np.eye(3)[index], atol=1e-15)
    np.testing.assert_allclose(eq.point.xdot[:3], 0.0, atol=1e-15)  # P, Q, R steady; the attitude turns
    eig_cf, stab_cf = spin_stability_closed_form([100.0, 150.0, 200.0], index, rate)
    assert stab_cf == expected
    assert_same_spectrum(eq.eigenvalues, eig_cf, 1e-12 * rate)
    # the same equilibrium named by its body axis
    eq_b = spin_equilibrium(model, body, rate, p=P_DIAG)
    assert eq_b.axis == axis and eq_b.stability == expected
    np.testing.assert_allclose(eq_b.eigenvalues, eq.eigenvalues, atol=1e-12 * rate)


def test_jacobian_matches_finite_differences(model):
    eq = spin_equilibrium(model, "intermediate", 0.5, p=P_DIAG)
    x0 = eq.point.x.copy()
    idx = [model.states.index(n) for n in ("P", "Q", "R")]
    step = 1e-6
    fd = np.zeros((3, 3))
    for j, k in enumerate(idx):
        xp, xm = x0.copy(), x0.copy()
        xp[k] += step
        xm[k] -= step
        fd[:, j] = (model.state_derivative(xp, p=P_DIAG)[idx] - model.state_derivative(xm, p=P_DIAG)[idx]) / (
            2 * step
        )
    np.testing.assert_allclose(eq.jacobian, fd, atol=1e-8)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    angles=st.tuples(*[st.floats(-3.0, 3.0)] * 3),
    moments=st.tuples(st.floats(2.0, 2.5), st.floats(2.7, 3.2), st.floats(3.4, 4.5)),
    rate=st.floats(0.05, 3.0),
)
def test_products_of_inertia_rotated_body(model, angles, moments, rate):
    """A body whose principal axes are rotated: the classification follows the principal moments."""
    C = np.asarray(dcm_from_euler("321", np.array(angles)))
    J = C.T @ np.diag(moments) @ C
    p = {"Jxx": J[0, 0], "Jyy": J[1, 1], "Jzz": J[2, 2], "Jxy": J[0, 1], "Jxz": J[0, 2], "Jyz": J[1, 2]}
    for axis, index, expected in (
        ("minor", 0, "stable"),
        ("intermediate", 1, "unstable"),
        ("major", 2, "stable"),
    ):
        eq = spin_equilibrium(model, axis, rate, p=p)
        assert eq.stability == expected
        np.testing.assert_allclose(eq.principal_moments, moments, rtol=1e-12)
        np.testing.assert_allclose(J @ eq.axis_vector, moments[index] * eq.axis_vector, atol=1e-12)
        eig_cf, _ = spin_stability_closed_form(moments, index, rate)
        assert_same_spectrum(eq.eigenvalues, eig_cf, 1e-10 * rate)


def test_other_models_with_body_rates(model):
    """The kinetics block and the generic 6-DOF rigid body give the same eigenvalues."""
    ref = spin_equilibrium(model, "major", 0.3, p=P_DIAG)
    for other in (rotational_kinetics_model(), rigid_body_model(attitude="321")):
        eq = spin_equilibrium(other, "major", 0.3, p=P_DIAG)
        np.testing.assert_allclose(eq.eigenvalues, ref.eigenvalues, atol=1e-14)
        assert eq.stability == "stable"


def test_gyrostat_rotor_stabilizes_intermediate_axis():
    """Dual-spin stabilization: enough rotor momentum along the intermediate axis makes that spin a centre."""
    g = gyrostat_model(rotor="parameter")
    rate = 0.5
    moments = [100.0, 150.0, 200.0]
    for h, expected in ((0.0, "unstable"), (10.0, "unstable"), (40.0, "stable"), (-40.0, "stable")):
        p = dict(P_DIAG, HRy=h)
        eq = spin_equilibrium(g, "intermediate", rate, p=p)
        assert eq.rotor_momentum == pytest.approx(h * np.sign(eq.axis_vector[1]))
        eig_cf, stab_cf = spin_stability_closed_form(moments, 1, rate * np.sign(eq.axis_vector[1]), h)
        assert eq.stability == stab_cf == expected
        assert_same_spectrum(eq.eigenvalues, eig_cf, 1e-12)


def test_nonlinear_simulation_agrees_with_classification(model):
    rate = 1.0
    t = np.linspace(0.0, 60.0, 121)
    out = {}
    for axis in ("major", "intermediate"):
        eq = spin_equilibrium(model, axis, rate, p=P_DIAG)
        x0 = dict(eq.point.states)
        x0["P"] += 1e-4  # small transverse perturbation
        x0["R"] += 1e-4 if axis == "intermediate" else 0.0
        traj = simulate(model, x0, None, t, p=P_DIAG, rtol=1e-10, atol=1e-12)
        w = np.c_[traj["P"], traj["Q"], traj["R"]]
        out[axis] = np.max(np.linalg.norm(w - eq.omega, axis=1))
    assert out["major"] < 1e-3
    assert out["intermediate"] > 0.5  # the intermediate-axis spin tumbles


def test_degenerate_and_critical_cases(model):
    p = {"Jxx": 100.0, "Jyy": 100.0, "Jzz": 150.0}  # axisymmetric about z
    eq = spin_equilibrium(model, "z", 0.4, p=p)
    assert eq.axis == "major" and eq.stability == "stable"
    eq_t = spin_equilibrium(model, "x", 0.4, p=p)
    assert eq_t.axis == "degenerate" and eq_t.stability == "critical"
    assert spin_stability_closed_form([100.0, 100.0, 150.0], 0, 0.4)[1] == "critical"
    with pytest.raises(SpecificationError, match="not unique"):
        spin_equilibrium(model, "minor", 0.4, p=p)


def test_bad_input(model):
    with pytest.raises(SpecificationError, match="axis must be one of"):
        spin_equilibrium(model, "roll", 0.4, p=P_DIAG)
    with pytest.raises(SpecificationError, match="not a principal axis"):
        spin_equilibrium(model, "x", 0.4, p=dict(P_DIAG, Jxy=-5.0))
    with pytest.raises(NonFiniteInputError, match="rate"):
        spin_equilibrium(model, "major", np.nan, p=P_DIAG)
    with pytest.raises(SpecificationError, match="must not set the body rate"):
        spin_equilibrium(model, "major", 0.4, p=P_DIAG, x={"P": 1.0})
    with pytest.raises(SpecificationError, match="not a torque-free equilibrium"):
        spin_equilibrium(gyrostat_model(rotor="parameter"), "z", 0.4, p=dict(P_DIAG, HRx=1.0))
    with pytest.raises(SpecificationError, match="lacks"):
        spin_equilibrium(gyrostat_model(rotor="momentum"), "z", 0.4)
    with pytest.raises(InertiaError, match="positive definite"):
        spin_equilibrium(model, "major", 0.4, p={"Jxx": -1.0})
    with pytest.raises(OutOfRangeError, match="moments"):
        spin_stability_closed_form([1.0, -2.0, 3.0], 0, 1.0)
    with pytest.raises(SpecificationError, match="axis"):
        spin_stability_closed_form([1.0, 2.0, 3.0], 3, 1.0)
