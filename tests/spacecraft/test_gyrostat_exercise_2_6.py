"""Exercise 2.6 answered by simulating the gyrostat, and the bundled ``spacecraft_rotor`` model.

An axisymmetric spacecraft ``(Jt, Jt, Ja)``, initially not rotating, carries a rotor of inertia ``Jr`` spinning at
``w_r`` about the symmetry axis ``k``.  No external torque acts, so the inertial angular momentum stays
``h K``, ``h = Jr w_r`` (eqs. 2.57, 2.59).  Closed forms (README of the model):

* (a) rotor axis turned by 45 deg at once: ``ω = (-h sin45/Jt, 0, h (1 - cos45)/Ja)`` right after; then
  ``Cᵀ H = h K`` and ``½ ωᵀ J ω`` stay constant;
* (b) rotor speeded up to ``2 w_r``: ``ω = (0, 0, -Jr w_r/Ja)`` whatever the profile.

Independent check of the momentum-form equations: eq. 2.59 with the ``Ḣ_R`` term in body-rate form
(``flightsym.rigidbody.rotational_kinetics(..., H_rotor_rate=...)``) driven by the analytic rotor motion.
Tolerances: 1e-9 relative for conservation (CVODES, rtol = atol = 1e-12) and 1e-8 between formulations.
"""

import math

import casadi as ca
import numpy as np
import pytest

import flightsym
from flightsym import kinematics, rigidbody, rotations
from flightsym.assemble.spacecraft import gyrostat_model
from flightsym.errors import InertiaError, ModelDefinitionError
from flightsym.model import ModelBuilder
from flightsym.simulate import simulate

TIGHT = {"rtol": 1e-12, "atol": 1e-12}
W_R = 600.0  # rad/s, initial rotor rate


@pytest.fixture(scope="module")
def sc():
    return flightsym.load_model("spacecraft_rotor")


@pytest.fixture(scope="module")
def par(sc):
    return dict(zip(sc.parameters.names, sc.parameters.defaults, strict=True))


def _x0(sc, h):
    return dict(dict.fromkeys(sc.states.names, 0.0), Hz_b=h, q4=1.0)


def _inputs(sc, **values):
    return dict(dict.fromkeys(sc.inputs.names, 0.0), **values)


def test_model_loads_and_documents_itself(sc):
    assert sc.name == "spacecraft_rotor"
    assert "spacecraft_rotor" in [info.name for info in flightsym.list_models()]
    assert {"rotor_tilt", "rotor_rate", "L_c", "M_c", "N_c"} <= set(sc.inputs.names)
    assert sc.units()["rotor_tilt"] == "rad" and sc.units()["Jt"] == "kg*m^2"
    assert all(s.source for s in sc.parameters)
    euler = flightsym.load_model("spacecraft_rotor", attitude="321")
    assert ("psi", "theta", "phi") == euler.states.names[3:]
    us = flightsym.load_model("spacecraft_rotor", units="US")
    assert us.unit_system == "US"
    np.testing.assert_allclose(
        us.parameters.defaults[0], 1500.0 / (14.593902937206364 * 0.3048**2), rtol=1e-12
    )


def test_exercise_2_6a_instantaneous_tilt(sc, par):
    Jt, Ja, Jr = par["Jt"], par["Ja"], par["Jr"]
    h = Jr * W_R
    tilt = math.pi / 4
    w_plus = np.array([-h * math.sin(tilt) / Jt, 0.0, h * (1.0 - math.cos(tilt)) / Ja])
    t = np.linspace(0.0, 300.0, 301)
    u = _inputs(sc, rotor_tilt=tilt, rotor_rate=W_R)
    traj = simulate(sc, _x0(sc, h), u, t, **TIGHT)
    w = np.c_[traj["P"], traj["Q"], traj["R"]]
    np.testing.assert_allclose(w[0], w_plus, rtol=1e-14, atol=1e-16)
    # torque-free afterwards: inertial H fixed at h K, rotational energy constant; the body nutates
    H_i = np.c_[traj["Hx"], traj["Hy"], traj["Hz"]]
    np.testing.assert_allclose(H_i, np.tile([0.0, 0.0, h], (len(t), 1)), atol=1e-9 * h)
    T0 = 0.5 * w_plus @ np.diag([Jt, Jt, Ja]) @ w_plus
    np.testing.assert_allclose(traj["T_rot"], T0, rtol=1e-9)
    assert np.ptp(w[:, 0]) > 0.1 * abs(w_plus[0])  # ω is not constant in body axes

    # the same motion from eq. 2.59 with constant H_R in body-rate form (gyrostat_model(rotor="parameter"))
    g = gyrostat_model(rotor="parameter")
    pg = {"Jxx": Jt, "Jyy": Jt, "Jzz": Ja, "HRx": h * math.sin(tilt), "HRz": h * math.cos(tilt)}
    xg = dict(dict.fromkeys(g.states.names, 0.0), P=w_plus[0], R=w_plus[2], q4=1.0)
    tg = simulate(g, xg, None, t, p=pg, **TIGHT)
    np.testing.assert_allclose(np.c_[tg["P"], tg["Q"], tg["R"]], w, atol=1e-8 * np.linalg.norm(w_plus))
    np.testing.assert_allclose(tg.x[:, 3:], traj.x[:, 3:], atol=1e-8)


def _rate_form_model(Jt, Ja):
    """Independent oracle: eq. 2.59 with Ḣ_R, body-rate states, rotor momentum and its rate as inputs."""
    b = ModelBuilder("rate_form_gyrostat")
    w = b.states(("P", "Q", "R"), "rad/s")
    q = b.quaternion_states(("q1", "q2", "q3", "q4"))
    H_R = b.inputs(("HRx", "HRy", "HRz"))
    H_R_rate = b.inputs(("dHRx", "dHRy", "dHRz"))
    J = ca.diag(ca.vertcat(Jt, Jt, Ja))
    b.set_derivative(
        ("P", "Q", "R"), rigidbody.rotational_kinetics(ca.SX.zeros(3), J, w, H_R, H_rotor_rate=H_R_rate)
    )
    b.set_derivative(("q1", "q2", "q3", "q4"), kinematics.quat_rate(q, w))
    return b.build()


def test_exercise_2_6a_smooth_tilt_against_rate_form(sc, par):
    """A finite-time tilt manoeuvre: momentum form vs eq. 2.59 with the Ḣ_R term (callable inputs, scipy)."""
    Jt, Ja, Jr = par["Jt"], par["Ja"], par["Jr"]
    h = Jr * W_R
    Tm = 20.0
    t = np.linspace(0.0, 60.0, 121)

    def tilt(s):
        s = min(s, Tm)
        return 0.25 * math.pi * 0.5 * (1.0 - math.cos(math.pi * s / Tm))

    def tilt_rate(s):
        return 0.25 * math.pi * 0.5 * math.pi / Tm * math.sin(math.pi * s / Tm) if s < Tm else 0.0

    def u_sc(s, x):
        return _inputs(sc, rotor_tilt=tilt(s), rotor_rate=W_R)

    rate_model = _rate_form_model(Jt, Ja)

    def u_rf(s, x):
        d, dd = tilt(s), tilt_rate(s)
        return [h * math.sin(d), 0.0, h * math.cos(d), h * math.cos(d) * dd, 0.0, -h * math.sin(d) * dd]

    opts = {"rtol": 1e-11, "atol": 1e-13, "max_step": 0.5}
    a = simulate(sc, _x0(sc, h), u_sc, t, **opts)
    b = simulate(rate_model, {"P": 0, "Q": 0, "R": 0, "q1": 0, "q2": 0, "q3": 0, "q4": 1.0}, u_rf, t, **opts)
    w_a = np.c_[a["P"], a["Q"], a["R"]]
    np.testing.assert_allclose(w_a, b.x[:, :3], atol=1e-8 * h / Ja)
    np.testing.assert_allclose(a.x[:, 3:], b.x[:, 3:], atol=1e-8)
    # conservation of angular momentum during and after the manoeuvre: C(t)ᵀ (J ω + H_R) = h K
    np.testing.assert_allclose(
        np.c_[a["Hx"], a["Hy"], a["Hz"]], np.tile([0, 0, h], (len(t), 1)), atol=1e-9 * h
    )
    # final state: J ω_f = C_f (h K) - H_R(45 deg), the closed-form statement of conservation
    C_f = np.asarray(rotations.dcm_from_quat(a.x[-1, 3:] / np.linalg.norm(a.x[-1, 3:])))
    H_R_f = h * np.array([math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4)])
    np.testing.assert_allclose(np.diag([Jt, Jt, Ja]) @ w_a[-1], C_f @ [0, 0, h] - H_R_f, atol=1e-9 * h)


def test_exercise_2_6b_rotor_speed_up(sc, par):
    Ja, Jr = par["Ja"], par["Jr"]
    h = Jr * W_R
    t = np.linspace(0.0, 100.0, 201)
    rotor_rate = np.interp(t, [0.0, 10.0, 40.0, 100.0], [W_R, W_R, 2 * W_R, 2 * W_R])
    u = {n: np.zeros_like(t) for n in sc.inputs.names}
    u["rotor_rate"] = rotor_rate
    traj = simulate(sc, _x0(sc, h), u, t, **TIGHT)
    np.testing.assert_allclose(traj["P"], 0.0, atol=1e-15)
    np.testing.assert_allclose(traj["Q"], 0.0, atol=1e-15)
    np.testing.assert_allclose(traj["R"], Jr * (W_R - rotor_rate) / Ja, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(traj["R"][-1], -Jr * W_R / Ja, rtol=1e-12)  # the answer: -0.048 rad/s
    np.testing.assert_allclose(traj["Hz"], h, rtol=1e-9)  # limited by the quaternion-norm drift of CVODES


def test_rotor_inputs_and_parameter_forms_agree(par):
    """gyrostat_model: spin-rate and momentum inputs give the same derivative as the constant-H_R form."""
    rng = np.random.default_rng(3)
    p = {"Jxx": 120.0, "Jyy": 150.0, "Jzz": 100.0, "Jxz": -4.0}
    gm = gyrostat_model(rotor="momentum")
    gs = gyrostat_model(rotor="spin_rate")
    gp = gyrostat_model(rotor="parameter")
    J = rigidbody.inertia_tensor(120.0, 150.0, 100.0, Jxz=-4.0)
    axis = np.array([0.3, -0.2, 0.9])
    Jr, w_r = 0.05, 400.0
    H_R = Jr * w_r * axis / np.linalg.norm(axis)
    for _ in range(3):
        w = rng.normal(size=3) * 0.1
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        H = J @ w + H_R
        xm = np.r_[H, q]
        tau = rng.normal(size=3)
        dm = gm.state_derivative(xm, np.r_[tau, H_R], None, p)
        ds = gs.state_derivative(xm, np.r_[tau, w_r], None, dict(p, Jr=Jr, ar_x=0.3, ar_y=-0.2, ar_z=0.9))
        dp = gp.state_derivative(np.r_[w, q], tau, None, dict(p, HRx=H_R[0], HRy=H_R[1], HRz=H_R[2]))
        np.testing.assert_allclose(ds, dm, rtol=1e-13, atol=1e-15)
        # constant H_R: dH/dt = J dω/dt; the attitude rates coincide
        np.testing.assert_allclose(dm[:3], J @ dp[:3], rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(dm[3:], dp[3:], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(gm.output(xm, np.r_[tau, H_R], p=p)[:3], w, rtol=1e-12, atol=1e-15)


def test_bad_parameters(sc):
    with pytest.raises(InertiaError, match="Jr"):
        sc.with_parameters(Jr=2000.0)
    with pytest.raises(InertiaError, match="Jr"):
        sc.state_derivative(np.r_[0, 0, 1.0, 0, 0, 0, 1.0], p={"Jr": -0.1})
    with pytest.raises(InertiaError, match="triangle"):
        sc.with_parameters(Ja=4000.0)
    with pytest.raises(ModelDefinitionError, match="units"):
        flightsym.load_model("spacecraft_rotor", units="km")
    with pytest.raises(ModelDefinitionError, match="attitude"):
        flightsym.load_model("spacecraft_rotor", attitude="quat")
    gs = gyrostat_model(rotor="spin_rate")
    with pytest.raises(Exception, match="rotor axis"):
        gs.with_parameters(ar_x=0.0, ar_y=0.0, ar_z=0.0)
    with pytest.raises(ModelDefinitionError, match="rotor"):
        gyrostat_model(rotor="wheel")
