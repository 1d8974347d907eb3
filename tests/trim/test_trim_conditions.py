"""Built-in trim conditions on a small 6-DOF test aircraft and on the generic rigid body.

Oracles: an independent numpy/scipy solution of the longitudinal force and moment balance, closed-form
kinematics of steady turns and pull-ups, the principal axes of the inertia tensor (numpy ``eigh``) for a
torque-free spin, and simulation (an equilibrium must stay put).
"""

import dataclasses
import math

import numpy as np
import pytest
import scipy.optimize
from trim_jet_fixture import G0, build_jet

from flightsym.assemble.rigid_body import rigid_body_model
from flightsym.simulate import simulate
from flightsym.trim import TrimResult, roll, spin, trim

TOL = 1e-8


@pytest.fixture(scope="module")
def jet():
    return build_jet()


def longitudinal_oracle(V, h, gamma=0.0, elevator=None):
    """Level/climbing flight of the test jet solved by scipy from the force/moment balance (wind axes).

    Unknowns alpha, elevator (or V if ``elevator`` is given), throttle; written directly from the fixture's
    coefficient model, not through CasADi.
    """
    S, Tmax, W = 20.0, 30000.0, 5000.0 * G0
    rho = 1.225 * math.exp(-h / 9000.0)

    def eqs(z):
        alpha, de_or_V, thr = z
        de, VV = (de_or_V, V) if elevator is None else (elevator, de_or_V)
        qS = 0.5 * rho * VV**2 * S
        CL = 0.2 + 5.0 * alpha + 0.4 * de
        CD = 0.02 + 0.06 * CL**2
        Cm = 0.02 - 1.5 * alpha - 1.0 * de
        T = Tmax * thr * rho / 1.225
        return [
            T * math.cos(alpha) - qS * CD - W * math.sin(gamma),
            T * math.sin(alpha) + qS * CL - W * math.cos(gamma),
            Cm,
        ]

    z0 = [0.05, 0.0 if elevator is None else 100.0, 0.3]
    sol, info, ier, msg = scipy.optimize.fsolve(eqs, z0, full_output=True, xtol=1e-13)
    assert ier == 1, msg
    return sol


def test_level_trim_matches_independent_force_balance(jet):
    res = trim(jet, "level", speed=150.0, altitude=1000.0)
    assert isinstance(res, TrimResult) and res.success
    alpha, de, thr = longitudinal_oracle(150.0, 1000.0)
    # fsolve on the same physics written in numpy; agreement to 1e-9 (both converge to ~1e-13)
    assert res.states["alpha"] == pytest.approx(alpha, abs=1e-9)
    assert res.inputs["elevator"] == pytest.approx(de, abs=1e-9)
    assert res.inputs["throttle"] == pytest.approx(thr, abs=1e-9)
    assert res.states["theta"] == pytest.approx(alpha, abs=1e-12)  # gamma = theta - alpha = 0
    assert res.states["phi"] == 0.0 and abs(res.states["beta"]) < 1e-12
    assert res.residual <= TOL and max(abs(v) for v in res.residuals.values()) == res.residual
    # every non-ignored derivative vanishes; north moves at V
    d = res.state_derivatives
    for n in ("V", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "h"):
        assert abs(d[n]) < 1e-8
    assert d["north"] == pytest.approx(150.0, rel=1e-12)


def test_equilibrium_stays_put_in_simulation(jet):
    res = trim(jet, "level", speed=150.0, altitude=1000.0)
    traj = simulate(jet, res, res.inputs, np.linspace(0.0, 5.0, 11))  # a TrimResult is accepted as x0
    for n in ("V", "alpha", "theta", "q", "h"):
        np.testing.assert_allclose(traj[n], res.states[n], atol=1e-6)


def test_newton_and_ipopt_agree(jet):
    a = trim(jet, "level", speed=200.0, altitude=3000.0, method="newton")
    b = trim(jet, "level", speed=200.0, altitude=3000.0, method="ipopt")
    assert a.diagnostics.solver == "newton" and b.diagnostics.solver == "ipopt"
    np.testing.assert_allclose(a.x, b.x, atol=1e-8)
    np.testing.assert_allclose(a.u, b.u, atol=1e-8)


def test_climb_imposes_flight_path(jet):
    gamma = 0.08
    res = trim(jet, "climb", speed=150.0, gamma=gamma, altitude=500.0)
    assert res.outputs["gamma"] == pytest.approx(gamma, abs=1e-10)
    assert res.state_derivatives["h"] == pytest.approx(150.0 * math.sin(gamma), abs=1e-8)
    alpha, de, thr = longitudinal_oracle(150.0, 500.0, gamma)
    assert res.inputs["throttle"] == pytest.approx(thr, abs=1e-9)
    assert res.states["alpha"] == pytest.approx(alpha, abs=1e-9)


@pytest.mark.parametrize("kw", [{"turn_rate": 0.1}, {"bank": 0.6}, {"load_factor": 2.0}])
def test_coordinated_turn_kinematics(jet, kw):
    V = 150.0
    res = trim(jet, "turn", speed=V, altitude=1000.0, **kw)
    assert res.success and res.states["beta"] == 0.0
    o, d = res.outputs, res.state_derivatives
    omega = d["psi"]
    # steady level turn: specific force = centripetal acceleration - gravity, |f| = g sqrt(1 + (omega V / g)^2)
    fmag = math.sqrt(o["ax"] ** 2 + o["ay"] ** 2 + o["az"] ** 2)
    assert fmag == pytest.approx(G0 * math.sqrt(1 + (omega * V / G0) ** 2), rel=1e-9)
    assert abs(d["h"]) < 1e-8 and abs(d["phi"]) < 1e-9 and abs(d["theta"]) < 1e-9
    if "turn_rate" in kw:
        assert omega == pytest.approx(kw["turn_rate"], abs=1e-10)
    if "bank" in kw:
        assert res.states["phi"] == kw["bank"]
    if "load_factor" in kw:
        assert o["nz"] == pytest.approx(2.0, abs=1e-10)


def test_turn_by_bank_and_by_turn_rate_are_the_same_point(jet):
    a = trim(jet, "turn", speed=160.0, bank=0.4)
    b = trim(jet, "turn", speed=160.0, turn_rate=a.state_derivatives["psi"])
    np.testing.assert_allclose(a.x, b.x, atol=1e-8)


def test_pullup_normal_acceleration(jet):
    V, q = 150.0, 0.1
    res = trim(jet, "pullup", speed=V, altitude=1000.0, pitch_rate=q)
    a, o = res.states["alpha"], res.outputs
    # wings level, beta = 0, gamma = 0, alpha steady: gamma_dot = q, so the specific force along the
    # wind z axis is -(g + V q)
    f_zw = -o["ax"] * math.sin(a) + o["az"] * math.cos(a)
    assert f_zw == pytest.approx(-(G0 + V * q), rel=1e-10)
    assert res.states["q"] == q and abs(res.outputs["gamma"]) < 1e-10
    assert res.state_derivatives["theta"] == pytest.approx(q, abs=1e-12)


def test_torque_free_spin_is_about_a_principal_axis():
    rb = rigid_body_model()
    J = {"Jxx": 2.0, "Jyy": 3.0, "Jzz": 4.0, "Jxz": 0.3, "Jxy": 0.0, "Jyz": 0.0}
    spec = spin(rb, 2.0, axis="z", roles={"p": "P", "q": "Q", "r": "R"})
    res = trim(rb, spec, parameters=J)
    assert res.success and res.diagnostics.n_unknowns == 2 and res.diagnostics.n_equations == 3
    w = np.array([res.states[n] for n in ("P", "Q", "R")])
    tensor = np.array([[2.0, 0.0, 0.3], [0.0, 3.0, 0.0], [0.3, 0.0, 4.0]])  # entry (1,3) = Jxz (model doc)
    vals, vecs = np.linalg.eigh(tensor)
    e = vecs[:, np.argmax(np.abs(vecs[2]))]
    np.testing.assert_allclose(w, 2.0 * e / e[2], atol=1e-9)  # an eigenvector scaled to R = 2
    traj = simulate(rb, res, None, np.linspace(0, 3, 7), p=J)  # torque-free: ω stays constant
    np.testing.assert_allclose(traj.x[:, 6:9], np.tile(w, (7, 1)), atol=1e-7)


def test_steady_roll_of_axisymmetric_body_least_effort():
    rb = rigid_body_model()
    roles = {"p": "P", "q": "Q", "r": "R", "north": "x", "east": "y", "altitude": "z"}
    spec = (
        roll(rb, 3.0, roles=roles)
        .fix(vx=0.0, vy=0.0, vz=0.0)
        .replace(guess={"Q": 0.3, "R": -0.2, "L_c": 1.0})
    )
    res = trim(rb, spec, parameters={"Jxx": 2.0, "Jyy": 3.0, "Jzz": 3.0})
    assert res.success and res.diagnostics.solver == "ipopt"
    # §2.4.2: an axisymmetric rocket rolls at constant P^e with Q = R = 0 and no torque
    assert res.states["P"] == 3.0
    assert abs(res.states["Q"]) < 1e-7 and abs(res.states["R"]) < 1e-7
    assert max(abs(v) for v in res.inputs.values()) < 1e-7


def test_warm_start_and_frozen_result(jet):
    cold = trim(jet, "level", speed=150.0, altitude=0.0)
    warm = trim(jet, "level", speed=152.0, altitude=0.0, guess=cold)
    assert warm.success and warm.iterations <= cold.iterations
    with pytest.raises(dataclasses.FrozenInstanceError):
        warm.success = False
    with pytest.raises(TypeError):
        warm.residuals["der(V)"] = 1.0
    assert warm.operating_point.states == warm.states
    named = trim(jet, "level", speed=152.0, altitude=0.0, guess={"alpha": 0.01, "throttle": 0.2})
    np.testing.assert_allclose(named.x, warm.x, atol=1e-9)
