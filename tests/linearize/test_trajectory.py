"""A(t), B(t) along trajectories, validated on the two-body problem (closed-form gravity gradient)."""

import casadi as ca
import numpy as np
import pytest

from flightsym.errors import SpecificationError
from flightsym.linearize import Linearizer, LinearTrajectory, linearize
from flightsym.model import ModelBuilder
from flightsym.simulate import simulate

MU = 1.0  # canonical units


def two_body():
    b = ModelBuilder("two_body", "point mass in a central inverse-square field")
    r = b.states(("x", "y", "z"), "DU")
    v = b.states(("vx", "vy", "vz"), "DU/TU")
    a = b.inputs(("ax", "ay", "az"), "DU/TU^2")
    mu = b.parameter("mu", MU, "DU^3/TU^2")
    b.set_derivative(("x", "y", "z"), v)
    b.set_derivative(("vx", "vy", "vz"), -mu * r / ca.norm_2(r) ** 3 + a)
    return b.build()


def gravity_gradient(r):
    # mu / r^3 (3 r_hat r_hat^T - I)
    n = np.linalg.norm(r)
    rh = r / n
    return MU / n**3 * (3 * np.outer(rh, rh) - np.eye(3))


@pytest.fixture(scope="module")
def model():
    return two_body()


@pytest.mark.parametrize("e", [0.0, 0.5])
def test_gravity_gradient_block(model, e):
    # periapsis at r = 1 - e... choose a = 1: r_p = 1 - e, v_p = sqrt(mu (1 + e) / r_p)
    rp = 1.0 - e
    vp = np.sqrt(MU * (1 + e) / rp)
    x0 = {"x": rp, "y": 0.0, "z": 0.0, "vx": 0.0, "vy": vp * np.cos(0.3), "vz": vp * np.sin(0.3)}
    t = np.linspace(0.0, 2 * np.pi, 101)
    traj = simulate(model, x0, None, t)
    lt = linearize(model, traj)
    assert isinstance(lt, LinearTrajectory) and lt.A.shape == (101, 6, 6)
    for k in range(0, 101, 10):
        np.testing.assert_allclose(lt.A[k, 3:, :3], gravity_gradient(traj.x[k, :3]), rtol=1e-12, atol=1e-13)
    np.testing.assert_array_equal(lt.A[:, :3, 3:], np.broadcast_to(np.eye(3), (101, 3, 3)))
    np.testing.assert_array_equal(lt.A[:, :3, :3], 0.0)
    np.testing.assert_array_equal(lt.B[:, 3:, :], np.broadcast_to(np.eye(3), (101, 3, 3)))
    # interpolation: exact at samples, linear between
    np.testing.assert_array_equal(lt.A_at(t[7]), lt.A[7])
    np.testing.assert_allclose(lt.A_at(0.5 * (t[7] + t[8])), 0.5 * (lt.A[7] + lt.A[8]), rtol=1e-14)
    with pytest.raises(SpecificationError, match="outside"):
        lt.A_at(10.0)


def test_state_transition_matrix(model):
    # Oracles: (1) det Φ = 1 and Φ^T J Φ = J (the flow is Hamiltonian: Liouville/symplecticity);
    # (2) central differences of two nonlinear simulations, step 1e-6, tolerance 1e-6.
    e, rp = 0.3, 0.7
    x0 = np.array([rp, 0.0, 0.0, 0.0, np.sqrt(MU * (1 + e) / rp), 0.0])
    t = np.linspace(0.0, 3.0, 31)
    traj = simulate(model, x0, None, t, rtol=1e-12, atol=1e-12)
    lt = linearize(model, traj, transition=True, rtol=1e-12, atol=1e-13)
    Phi = lt.transition
    assert Phi.shape == (31, 6, 6)
    np.testing.assert_array_equal(Phi[0], np.eye(6))
    J = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.eye(3), np.zeros((3, 3))]])
    for k in (10, 30):
        assert abs(np.linalg.det(Phi[k]) - 1) < 1e-8
        np.testing.assert_allclose(Phi[k].T @ J @ Phi[k], J, atol=1e-8)
    h = 1e-6
    for j in (0, 4):
        dx = np.zeros(6)
        dx[j] = h
        plus = simulate(model, x0 + dx, None, t, rtol=1e-12, atol=1e-12).x[-1]
        minus = simulate(model, x0 - dx, None, t, rtol=1e-12, atol=1e-12).x[-1]
        np.testing.assert_allclose(Phi[-1][:, j], (plus - minus) / (2 * h), rtol=1e-5, atol=1e-6)


def test_reuse_linearizer_and_bad_trajectory(model):
    lz = Linearizer(model)
    t = np.linspace(0, 1, 5)
    traj = simulate(model, [1, 0, 0, 0, 1, 0], None, t)
    a = linearize(lz, traj)
    np.testing.assert_array_equal(a.A[2], lz.matrices(traj.x[2], traj.u[2], traj.nu[2], traj.p, t[2])["A"])
    other = simulate(two_body_renamed(), [1, 0, 0, 0, 1, 0], None, t)
    with pytest.raises(SpecificationError, match="belongs to model"):
        linearize(lz, other)


def two_body_renamed():
    b = ModelBuilder("other")
    x = b.states(("x", "y", "z", "vx", "vy", "vz"))
    b.set_derivative(("x", "y", "z", "vx", "vy", "vz"), x)
    return b.build()
