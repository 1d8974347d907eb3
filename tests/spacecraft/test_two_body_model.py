"""The two-body translational Model (eqs. 2.72-2.73, 2.76) against Kepler propagation and conservation laws.

Oracles: ``flightsym.orbits.propagate`` (universal-variable Kepler propagation, an independent closed-form
solution of eq. 2.76), the constants of motion ``h`` (eq. 2.78), ``e`` (eq. 2.80) and the specific energy, and
the closed-form gravity gradient ``∂g/∂r = -μ/r³ (I - 3 r̂ r̂ᵀ)`` for the A(t) matrix.

Achieved accuracies (measured when writing the test, km units, ten periods, a = 9000 km):

============================  ================  ========  ========  ========
integrator, rtol = atol        position (rel.)   h (rel.)  energy    e (abs.)
============================  ================  ========  ========  ========
cvodes 1e-13, e = 0.1          1.1e-8            1.0e-10   1.6e-10   2.5e-10
cvodes 1e-13, e = 0.7          6.2e-8            6.9e-10   1.8e-10   6.7e-10
cvodes 1e-14, e = 0.1 / 0.7    2.4e-9 / 7.3e-10
scipy-DOP853 1e-13, e = 0.1    5.5e-12           1.1e-13   2.2e-13   1.4e-12
scipy-DOP853 1e-13, e = 0.7    1.3e-10           3.4e-13   3.6e-13   8.3e-13
============================  ================  ========  ========  ========

So CVODES (BDF) at 1e-13 keeps the constants of motion h, e and energy to the required 1e-9 but matches the
Kepler *position* only to ~1e-8 (an along-track phase error that grows with time); the 1e-9 position
requirement is met with the scipy DOP853 fallback.  The CVODES position check uses 1e-7.
"""

import casadi as ca
import numpy as np
import pytest

from flightsym import orbits
from flightsym.assemble.spacecraft import two_body_model
from flightsym.errors import InertiaError, ModelDefinitionError, NonFiniteInputError, OutOfRangeError
from flightsym.simulate import simulate

MU_KM = 398600.4418  # km^3/s^2, flightsym.environment.EARTH.mu / 1e9


@pytest.fixture(scope="module")
def model():
    return two_body_model(units="km")


def _orbit(e, i=0.6, Omega=1.1, omega=0.4, nu=0.3, a=9000.0):
    el = orbits.OrbitalElements(p=a * (1 - e * e), e=e, i=i, Omega=Omega, omega=omega, nu=nu, case="general")
    return orbits.state_from_elements(el, MU_KM)


def _rel(a, b):
    return np.max(np.linalg.norm(a - b, axis=-1) / np.linalg.norm(b, axis=-1))


def test_signals_units_and_default_mu(model):
    assert model.states.names == ("x", "y", "z", "vx", "vy", "vz")
    assert model.inputs.names == ("ax_c", "ay_c", "az_c")
    assert model.disturbances.names == ("ax_d", "ay_d", "az_d")
    assert model.parameters["mu"].default == pytest.approx(MU_KM, rel=1e-15)
    assert model.units()["x"] == "km" and model.units()["mu"] == "km^3/s^2"
    si = two_body_model()
    assert si.unit_system == "SI" and si.parameters["mu"].default == 3.986004418e14
    assert two_body_model(units="US").units()["x"] == "ft"


@pytest.mark.parametrize("e", [0.1, 0.7])
def test_cvodes_orbit_conserves_h_e_energy_and_follows_kepler(model, e):
    r0, v0 = _orbit(e)
    a = 9000.0
    T = float(orbits.period(a, MU_KM))
    t = np.linspace(0.0, 10.0 * T, 101)
    traj = simulate(model, np.r_[r0, v0], None, t, method="cvodes", rtol=1e-13, atol=1e-13)
    h0 = orbits.angular_momentum(r0, v0)
    e0 = orbits.eccentricity_vector(r0, v0, MU_KM)
    E0 = orbits.specific_energy(r0, v0, MU_KM)
    h = np.c_[traj["hx"], traj["hy"], traj["hz"]]
    ev = np.c_[traj["ex"], traj["ey"], traj["ez"]]
    assert np.max(np.linalg.norm(h - h0, axis=1)) / np.linalg.norm(h0) < 1e-9
    # e is dimensionless and the sum of order-one terms (eq. 2.80): its error is judged absolutely
    assert np.max(np.linalg.norm(ev - e0, axis=1)) < 1e-9
    assert np.max(np.abs(traj["energy"] - E0)) / abs(E0) < 1e-9
    # the outputs are the orbits building blocks evaluated on the states
    np.testing.assert_allclose(
        h, orbits.angular_momentum(traj.x[:, :3], traj.x[:, 3:]), rtol=1e-14, atol=1e-9
    )
    r_k, v_k = orbits.propagate(r0, v0, t - t[0], MU_KM)
    # CVODES reaches ~1e-8 (e = 0.1) to ~6e-8 (e = 0.7) relative in position, not 1e-9 (module docstring)
    assert _rel(traj.x[:, :3], r_k) < 1e-7
    assert _rel(traj.x[:, 3:], v_k) < 1e-7


@pytest.mark.parametrize("e", [0.1, 0.7])
def test_dop853_orbit_matches_kepler_to_1e9_over_ten_periods(model, e):
    r0, v0 = _orbit(e)
    T = float(orbits.period(9000.0, MU_KM))
    t = np.linspace(0.0, 10.0 * T, 41)
    traj = simulate(model, np.r_[r0, v0], None, t, method="scipy-DOP853", rtol=1e-13, atol=1e-13)
    r_k, v_k = orbits.propagate(r0, v0, t, MU_KM)
    assert _rel(traj.x[:, :3], r_k) < 1e-9
    assert _rel(traj.x[:, 3:], v_k) < 1e-9
    E0 = orbits.specific_energy(r0, v0, MU_KM)
    assert np.max(np.abs(traj["energy"] - E0)) / abs(E0) < 1e-11


def test_force_input_equals_acceleration_input():
    acc = two_body_model(units="km")
    frc = two_body_model(thrust="force", units="km", name="two_body_force")
    assert frc.inputs.names == ("Fx_c", "Fy_c", "Fz_c") and frc.units()["Fx_c"] == "kN"
    x = np.array([7000.0, 100.0, -300.0, 0.5, 7.4, 1.0])
    m = 500.0
    F = np.array([0.2, -0.1, 0.05])  # kN
    Fd = np.array([0.01, 0.0, -0.02])
    np.testing.assert_allclose(
        frc.state_derivative(x, F, Fd, {"m": m}), acc.state_derivative(x, F / m, Fd / m), rtol=1e-15
    )


def test_unforced_derivative_and_A_matrix_against_closed_form(model):
    """f is eq. 2.76; ∂f/∂x (the A(t) of eq. 2.71 along the orbit) has the gravity-gradient block."""
    rng = np.random.default_rng(7)
    S = model.symbols
    A_fun = ca.Function("A", S.args("f"), [ca.jacobian(S.f, S.x)])
    B_fun = ca.Function("B", S.args("f"), [ca.jacobian(S.f, S.u)])
    for _ in range(5):
        r = rng.normal(size=3) * 7000.0
        v = rng.normal(size=3) * 7.0
        xdot = model.state_derivative(np.r_[r, v])
        rn = np.linalg.norm(r)
        np.testing.assert_allclose(xdot, np.r_[v, -MU_KM * r / rn**3], rtol=1e-14)
        A = np.asarray(A_fun(np.r_[r, v], np.zeros(3), np.zeros(3), [MU_KM], 0.0))
        rhat = r / rn
        G = -MU_KM / rn**3 * (np.eye(3) - 3.0 * np.outer(rhat, rhat))
        np.testing.assert_allclose(A[3:, :3], G, rtol=1e-12, atol=1e-15 * np.max(np.abs(G)))
        np.testing.assert_array_equal(A[:3, 3:], np.eye(3))
        Bm = np.asarray(B_fun(np.r_[r, v], np.zeros(3), np.zeros(3), [MU_KM], 0.0))
        np.testing.assert_array_equal(Bm, np.vstack([np.zeros((3, 3)), np.eye(3)]))


def test_bad_input(model):
    x = np.array([7000.0, 0, 0, 0, 7.5, 0])
    for bad in (0.0, -1.0, -np.finfo(float).tiny):
        with pytest.raises(OutOfRangeError, match="'mu'.*> 0"):
            model.state_derivative(x, p={"mu": bad})
    with pytest.raises(NonFiniteInputError, match="'mu'"):
        model.state_derivative(x, p={"mu": np.inf})
    with pytest.raises(OutOfRangeError, match="'mu'"):
        model.with_parameters(mu=-398600.0)
    with pytest.raises(OutOfRangeError, match="'mu'"):
        simulate(model, x, None, [0.0, 10.0], p={"mu": 0.0})
    frc = two_body_model(thrust="force", units="km", name="f")
    with pytest.raises(InertiaError, match="'m'"):
        frc.with_parameters(m=0.0)
    with pytest.raises(ModelDefinitionError, match="thrust"):
        two_body_model(thrust="impulse")
    with pytest.raises(ModelDefinitionError, match="units"):
        two_body_model(units="AU")
