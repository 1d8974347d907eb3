"""Time-varying LQR (backward Riccati) and tracking on the nonlinear two-body orbit."""

import numpy as np
import pytest
import scipy.linalg

from flightsym.assemble.spacecraft import two_body_model
from flightsym.design.lqr import lqr_design
from flightsym.design.tracking import track
from flightsym.design.tvlqr import tvlqr
from flightsym.errors import MissingSignalError, SpecificationError, UnknownSignalError
from flightsym.linearize import linearize
from flightsym.simulate import simulate

MU = 3.986004418e14
R0 = 7000e3


@pytest.fixture(scope="module")
def orbit():
    m = two_body_model()
    v0 = np.sqrt(MU / R0)
    x0 = {"x": R0, "y": 0.0, "z": 0.0, "vx": 0.0, "vy": 1.05 * v0, "vz": 0.0}  # eccentric orbit
    t = np.linspace(0.0, 1500.0, 301)
    nominal = simulate(m, x0, None, t)
    return m, nominal, linearize(m, nominal)


Q = {"x": 1e-6, "y": 1e-6, "z": 1e-6}
R = {"ax_c": 1.0, "ay_c": 1.0, "az_c": 1.0}


def test_riccati_backward_matches_are_for_time_invariant_plant(orbit):
    # Far from the terminal time the Riccati solution of a time-invariant plant converges to the ARE
    # solution (Kalman); freeze A, B at the first sample by using a stationary circular-orbit-free check:
    # build a LinearTrajectory-like object with constant matrices.
    _, _, lt = orbit

    class Frozen:
        t = np.linspace(0.0, 2000.0, 201)
        states, inputs = lt.states, lt.inputs
        A = np.broadcast_to(lt.A[0], (201,) + lt.A[0].shape)
        B = np.broadcast_to(lt.B[0], (201,) + lt.B[0].shape)
        A_at = staticmethod(lambda t: lt.A[0])
        B_at = staticmethod(lambda t: lt.B[0])

    g = tvlqr(Frozen(), Q, R)
    S_are = scipy.linalg.solve_continuous_are(lt.A[0], lt.B[0], np.diag([1e-6] * 3 + [0] * 3), np.eye(3))
    np.testing.assert_allclose(g.riccati(0.0), S_are, rtol=1e-5, atol=1e-9 * np.max(np.abs(S_are)))
    # terminal condition S(tf) = Qf (= Q)
    np.testing.assert_allclose(g.riccati(2000.0), np.diag([1e-6] * 3 + [0] * 3), atol=1e-15)
    # and the LQR design layer agrees on the gain
    from flightsym.linearize import LinearModel

    lm = LinearModel(
        model_name="frozen",
        states=lt.states,
        inputs=lt.inputs,
        disturbances=(),
        outputs=(),
        state_units=("m",) * 3 + ("m/s",) * 3,
        input_units=("m/s^2",) * 3,
        disturbance_units=(),
        output_units=(),
        A=lt.A[0],
        B=lt.B[0],
        G=np.zeros((6, 0)),
        C=np.zeros((0, 6)),
        D=np.zeros((0, 3)),
        f0=np.zeros(6),
    )
    np.testing.assert_allclose(g(0.0), lqr_design(lm, Q, R).K, rtol=1e-5, atol=1e-12)


def test_gain_is_interpolable_and_symmetric(orbit):
    _, _, lt = orbit
    g = tvlqr(lt, Q, R)
    assert g.K.shape == (len(lt.t), 3, 6)
    np.testing.assert_allclose(g.S, np.transpose(g.S, (0, 2, 1)), atol=0)
    tm = 0.5 * (lt.t[10] + lt.t[11])
    np.testing.assert_allclose(g(tm), 0.5 * (g.K[10] + g.K[11]), rtol=1e-12)
    assert g(np.array([0.0, 5.0])).shape == (2, 3, 6)
    with pytest.raises(SpecificationError, match="outside"):
        g(-1.0)
    # frozen-time closed loops are stable along the orbit, except near tf where S -> Qf = Q has no velocity
    # weight (finite-horizon end effect: K loses its velocity feedback)
    ev = g.frozen_eigenvalues()
    early = lt.t <= 1000.0
    assert np.all(ev[early].real < 0)
    np.testing.assert_allclose(
        g(lt.t[-1]), 0.0, atol=1e-15
    )  # K(tf) = R⁻¹ Bᵀ Qf = 0: B drives velocities only


def test_tracking_error_decays_on_nonlinear_orbit(orbit):
    m, _, lt = orbit
    g = tvlqr(lt, Q, R)
    res = track(m, g, {"x": 1000.0, "z": -500.0, "vy": 2.0}, compare_open_loop=True)
    sim = res.simulation
    # closed-loop tracking error: below 1e-4 of its initial (scaled) size after a quarter of an orbit,
    # and monotone-ish decay on the bandwidth (q/r)^(1/4) = 0.03 rad/s: below 5 % after 200 s
    assert res.decay_ratio < 1e-4
    k200 = np.searchsorted(sim.t, 200.0)
    assert sim.norm[k200] < 0.05 * sim.norm[0]
    # without feedback the perturbed orbit drifts away from the nominal
    assert res.open_loop.decay_ratio > 1.0
    # the applied input is the law u = u_n - K(t) (x - x_n) (u_n = 0 on the unforced orbit)
    np.testing.assert_allclose(sim.trajectory.u[0], -g(0.0) @ sim.deviation[0], rtol=1e-12)


def test_bad_input(orbit):
    m, nominal, lt = orbit
    with pytest.raises(MissingSignalError):
        tvlqr(lt, Q, {"ax_c": 1.0})
    with pytest.raises(UnknownSignalError):
        tvlqr(lt, {"q": 1.0}, R)
    with pytest.raises(SpecificationError, match="LinearTrajectory"):
        tvlqr(nominal, Q, R)
    g = tvlqr(lt, Q, R, states=["x", "y", "z", "vx", "vy", "vz"])
    with pytest.raises(UnknownSignalError):
        track(m, g, {"w": 1.0})
