"""Conic geometry, conservation laws and universal-variable propagation (reference chapter section 2.6.1).

Oracles: closed forms (vis-viva, eq. 2.84 h = r v cos phi), numerical integration of (eq. 2.76) with scipy's
DOP853, the Kepler / hyperbolic Kepler / Barker solutions, exact rational Taylor series (fractions) for the
Stumpff functions, and the CasADi path evaluated through ``casadi.Function`` against numpy.
"""

from __future__ import annotations

import math
from fractions import Fraction

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flightsym import orbits as o
from flightsym.errors import (
    ConvergenceError,
    FlightsymError,
    NonFiniteInputError,
    OutOfRangeError,
    ShapeError,
)

MU_EARTH = 398600.4418  # km^3/s^2
RNG = np.random.default_rng(20240611)


def _random_states(n: int, rng: np.random.Generator = RNG) -> tuple[np.ndarray, np.ndarray]:
    r = rng.normal(size=(n, 3)) * 7000.0
    v = rng.normal(size=(n, 3)) * 5.0
    return r, v


def _two_body_rhs(mu: float):
    def rhs(_t, y):
        r = y[:3]
        return np.concatenate([y[3:], -mu * r / np.linalg.norm(r) ** 3])

    return rhs


# ---------------------------------------------------------------------------------------------------------
# vector formulas
# ---------------------------------------------------------------------------------------------------------
def test_h_and_e_vectors_against_definitions():
    r, v = _random_states(50)
    h = o.angular_momentum(r, v)
    np.testing.assert_allclose(h, np.cross(r, v), rtol=0, atol=1e-9)
    e_vec = o.eccentricity_vector(r, v, MU_EARTH)
    # independent form of (eq. 2.80): e = ((v^2 - mu/r) r - (r.v) v) / mu
    rn = np.linalg.norm(r, axis=-1)[:, None]
    rv = np.sum(r * v, axis=-1)[:, None]
    vv = np.sum(v * v, axis=-1)[:, None]
    expected = ((vv - MU_EARTH / rn) * r - rv * v) / MU_EARTH
    np.testing.assert_allclose(e_vec, expected, rtol=1e-12, atol=1e-12)
    # e lies in the orbital plane and r + e.r = h^2/mu (eq. 2.85)
    assert np.all(np.abs(np.sum(e_vec * h, axis=-1)) <= 1e-12 * np.linalg.norm(h, axis=-1))
    p = o.orbit_parameter(np.linalg.norm(h, axis=-1), MU_EARTH)
    np.testing.assert_allclose(rn[:, 0] + np.sum(e_vec * r, axis=-1), p, rtol=1e-11)


def test_energy_and_semimajor_axis_two_ways():
    r, v = _random_states(50)
    energy = o.specific_energy(r, v, MU_EARTH)
    e = np.linalg.norm(o.eccentricity_vector(r, v, MU_EARTH), axis=-1)
    p = o.orbit_parameter(np.linalg.norm(np.cross(r, v), axis=-1), MU_EARTH)
    # a from shape (eq. 2.87) vs a from energy (vis-viva)
    np.testing.assert_allclose(
        o.semimajor_axis(p, e), o.semimajor_axis_from_energy(energy, MU_EARTH), rtol=1e-9
    )
    assert np.isinf(o.semimajor_axis(7000.0, 1.0))
    assert np.isinf(o.semimajor_axis_from_energy(0.0, MU_EARTH))


def test_orbit_equation_fpa_and_velocity_consistency():
    """Perifocal r, v (eqs. 2.82, 2.89, 2.93) reproduce h = sqrt(mu p) (2.88), h = r v cos phi (2.84),
    the flight-path angle of (2.90, 2.92) and e along i_e."""
    mu, p = MU_EARTH, 9000.0
    for e in (0.0, 0.3, 1.0, 2.5):
        nu_max = math.acos(-1.0 / e) if e > 1 else math.pi
        theta = np.linspace(-0.99 * nu_max, 0.99 * nu_max, 41)
        r_pf = o.perifocal_position(theta, p, e)
        v_pf = o.perifocal_velocity(theta, p, e, mu)
        h = np.cross(r_pf, v_pf)
        # r x v cancels near the asymptotes (r ~ 100 p there): rtol 1e-12
        np.testing.assert_allclose(h[:, 2], math.sqrt(mu * p), rtol=1e-12)
        rn, vn = np.linalg.norm(r_pf, axis=-1), np.linalg.norm(v_pf, axis=-1)
        phi = np.arcsin(np.sum(r_pf * v_pf, axis=-1) / (rn * vn))
        np.testing.assert_allclose(o.flight_path_angle(theta, e), phi, atol=1e-12)
        np.testing.assert_allclose(rn * vn * np.cos(phi), math.sqrt(mu * p), rtol=1e-12)
        # (eq. 2.90) and (2.92) individually
        hv = math.sqrt(mu * p) * vn
        np.testing.assert_allclose(np.cos(phi), mu * (1 + e * np.cos(theta)) / hv, rtol=1e-12)
        np.testing.assert_allclose(np.sin(phi), mu * e * np.sin(theta) / hv, atol=1e-12)
        e_vec = o.eccentricity_vector(r_pf, v_pf, mu)
        np.testing.assert_allclose(e_vec, np.broadcast_to([e, 0, 0], e_vec.shape), atol=1e-12)
        vr_vt = o.radial_transverse_velocity(theta, p, e, mu)
        np.testing.assert_allclose(vr_vt[:, 0], vn * np.sin(phi), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(vr_vt[:, 1], vn * np.cos(phi), rtol=1e-12)
        # vis-viva with a = p / (1 - e^2)
        a = o.semimajor_axis(p, e)
        np.testing.assert_allclose(o.vis_viva_speed(rn, a, mu), vn, rtol=1e-12)


def test_period_and_mean_motion():
    a = 7000.0
    T = o.period(a, MU_EARTH)
    np.testing.assert_allclose(T * o.mean_motion(a, MU_EARTH), 2 * math.pi, rtol=1e-15)
    # published: a 7000 km Earth orbit has a period of about 5828.5 s (2 pi sqrt(a^3/mu))
    assert abs(T - 5828.5) < 0.1
    np.testing.assert_allclose(o.mean_motion(-a, MU_EARTH), o.mean_motion(a, MU_EARTH))


def test_classification_and_tolerances():
    assert o.classify_conic(0.0) == "circle"
    assert o.classify_conic(5e-11) == "circle"
    assert o.classify_conic(2e-10) == "ellipse"
    assert o.classify_conic(1.0 - 5e-11) == "parabola"
    assert o.classify_conic(1.0 + 2e-10) == "hyperbola"
    assert o.classify_conic(0.5, h_ratio=0.0) == "rectilinear"
    out = o.classify_conic(np.array([0.0, 0.5, 1.0, 3.0]))
    assert out.tolist() == ["circle", "ellipse", "parabola", "hyperbola"]
    assert set(out.tolist()) <= set(o.CONIC_TYPES)
    r = np.array([7000.0, 0.0, 0.0])
    vc = math.sqrt(MU_EARTH / 7000.0)
    v = np.array(
        [[0, vc, 0], [0, 1.2 * vc, 0], [0, math.sqrt(2) * vc, 0], [0, 2 * vc, 0], [3.0, 0, 0], [0, 0, 0]]
    )
    assert o.classify_orbit(r, v, MU_EARTH).tolist() == [
        "circle",
        "ellipse",
        "parabola",
        "hyperbola",
        "rectilinear",
        "rectilinear",
    ]
    assert o.classify_orbit(r, v[1], MU_EARTH) == "ellipse"


def test_casadi_matches_numpy():
    r, v = _random_states(5)
    theta = RNG.uniform(-2, 2, size=5)
    p = RNG.uniform(6000, 9000, size=5)
    e = RNG.uniform(0, 0.9, size=5)
    rs, vs, mus = ca.SX.sym("r", 3), ca.SX.sym("v", 3), ca.SX.sym("mu")
    ths, ps, es = ca.SX.sym("th"), ca.SX.sym("p"), ca.SX.sym("e")
    f_state = ca.Function(
        "f",
        [rs, vs, mus],
        [o.angular_momentum(rs, vs), o.eccentricity_vector(rs, vs, mus), o.specific_energy(rs, vs, mus)],
    )
    f_conic = ca.Function(
        "g",
        [ths, ps, es, mus],
        [
            o.orbit_radius(ths, ps, es),
            o.flight_path_angle(ths, es),
            o.perifocal_position(ths, ps, es),
            o.perifocal_velocity(ths, ps, es, mus),
            o.radial_transverse_velocity(ths, ps, es, mus),
        ],
    )
    for k in range(5):
        h, ev, en = f_state(r[k], v[k], MU_EARTH)
        np.testing.assert_allclose(h.full().ravel(), o.angular_momentum(r[k], v[k]), rtol=1e-14)
        np.testing.assert_allclose(ev.full().ravel(), o.eccentricity_vector(r, v, MU_EARTH)[k], rtol=1e-13)
        np.testing.assert_allclose(float(en), o.specific_energy(r, v, MU_EARTH)[k], rtol=1e-14)
        outs = f_conic(theta[k], p[k], e[k], MU_EARTH)
        expected = [
            o.orbit_radius(theta, p, e)[k],
            o.flight_path_angle(theta, e)[k],
            o.perifocal_position(theta, p, e)[k],
            o.perifocal_velocity(theta, p, e, MU_EARTH)[k],
            o.radial_transverse_velocity(theta, p, e, MU_EARTH)[k],
        ]
        for got, exp in zip(outs, expected, strict=True):
            np.testing.assert_allclose(got.full().ravel(), np.ravel(exp), rtol=1e-13, atol=1e-13)


# ---------------------------------------------------------------------------------------------------------
# Exercise 2.2, two ways
# ---------------------------------------------------------------------------------------------------------
def test_exercise_2_2():
    """Exercise 2.2: e = 0.2, a = 15000 km, mu = 398600.4 km^3/s^2, true anomaly 60 deg.

    Way 1 (closed form): r = p/(1 + e cos nu) (eq. 2.89) = 13090.909 km; v from (eq. 2.93) = 5.85866 km/s and
    from vis-viva; phi = atan2(e sin nu, 1 + e cos nu) (eqs. 2.90, 2.92) = 8.94828 deg.
    Way 2: integrate (eq. 2.76) with DOP853 from periapsis until the position angle reaches 60 deg and read
    r, v and phi = asin(r.v / (r v)) off the integrated state.  Tolerance 1e-9 relative.
    """
    mu, e, a, nu = 398600.4, 0.2, 15000.0, math.radians(60.0)
    p = a * (1 - e * e)
    r1 = o.orbit_radius(nu, p, e)
    v1 = np.linalg.norm(o.perifocal_velocity(nu, p, e, mu))
    phi1 = o.flight_path_angle(nu, e)
    np.testing.assert_allclose(o.vis_viva_speed(r1, a, mu), v1, rtol=1e-14)
    assert abs(r1 - 13090.909090909) < 1e-6
    assert abs(v1 - 5.858662) < 1e-6
    assert abs(math.degrees(phi1) - 8.948276) < 1e-6

    rp = a * (1 - e)
    y0 = [rp, 0, 0, 0, math.sqrt(mu * p) / rp, 0]

    def angle_reached(_t, y):
        return math.atan2(y[1], y[0]) - nu

    angle_reached.terminal = True
    sol = solve_ivp(
        _two_body_rhs(mu), (0, 1e5), y0, method="DOP853", rtol=1e-12, atol=1e-10, events=angle_reached
    )
    y = sol.y_events[0][0]
    r2, v2 = np.linalg.norm(y[:3]), np.linalg.norm(y[3:])
    phi2 = math.asin(np.dot(y[:3], y[3:]) / (r2 * v2))
    np.testing.assert_allclose([r2, v2, phi2], [r1, v1, phi1], rtol=1e-9)


# ---------------------------------------------------------------------------------------------------------
# conservation along integrated orbits, against Kepler propagation over ten periods
# ---------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("e", "rtol_ivp"), [(0.1, 1e-12), (0.3, 1e-13), (0.7, 1e-13)])
def test_integrated_orbit_conserves_h_e_energy_and_matches_kepler(e, rtol_ivp):
    """solve_ivp (DOP853) over ten periods (mu = a = 1): h, e vector and energy are conserved to 1e-9 relative
    at rtol 1e-12, and the trajectory agrees with Kepler's equation (eqs. 2.96-2.99, 2.82, 2.93, 2.102) and
    with universal-variable propagation to 1e-9 relative.  DOP853's own global error at rtol 1e-12 over ten
    periods was measured at 2e-9 (e = 0.3) and 3e-9 (e = 0.7), so those position comparisons integrate at
    rtol 1e-13; the invariants are checked on a separate rtol 1e-12 run."""
    mu, a = 1.0, 1.0
    el = o.OrbitalElements.from_semimajor_axis(a, e, 0.5, 1.0, 2.0, 0.3)
    r0, v0 = o.state_from_elements(el, mu)
    T = o.period(a, mu)
    ts = np.linspace(0.0, 10 * T, 101)

    def run(rtol):
        sol = solve_ivp(
            _two_body_rhs(mu),
            (0, ts[-1]),
            np.concatenate([r0, v0]),
            "DOP853",
            t_eval=ts,
            rtol=rtol,
            atol=1e-14,
        )
        assert sol.success
        return sol.y[:3].T, sol.y[3:].T

    R, V = run(1e-12)
    h, ev, en = o.angular_momentum(R, V), o.eccentricity_vector(R, V, mu), o.specific_energy(R, V, mu)
    assert np.max(np.linalg.norm(h - h[0], axis=-1)) / np.linalg.norm(h[0]) < 1e-9
    assert np.max(np.linalg.norm(ev - ev[0], axis=-1)) / e < 1e-9
    assert np.max(np.abs(en / en[0] - 1)) < 1e-9
    np.testing.assert_allclose(h[0], np.cross(r0, v0), rtol=1e-14)

    if rtol_ivp != 1e-12:
        R, V = run(rtol_ivp)
    # Kepler: M = M0 + n t, E from solve_kepler, nu from (eq. 2.99)
    M = o.mean_anomaly_from_true(el.nu, e) + o.mean_motion(a, mu) * ts
    nu = o.true_anomaly_from_mean(M, e)
    rk, vk = o.state_from_elements(o.OrbitalElements(el.p, e, el.i, el.Omega, el.omega, nu), mu)
    ru, vu = o.propagate(r0, v0, ts, mu)
    for r_ref, v_ref in ((rk, vk), (ru, vu)):
        assert np.max(np.linalg.norm(R - r_ref, axis=-1) / np.linalg.norm(r_ref, axis=-1)) < 1e-9
        assert np.max(np.linalg.norm(V - v_ref, axis=-1) / np.linalg.norm(v_ref, axis=-1)) < 1e-9
    # Kepler and universal variables agree far better than the integrator
    np.testing.assert_allclose(ru, rk, rtol=0, atol=1e-11)
    np.testing.assert_allclose(vu, vk, rtol=0, atol=1e-11)


# ---------------------------------------------------------------------------------------------------------
# universal variables
# ---------------------------------------------------------------------------------------------------------
def _stumpff_exact(psi: float, offset: int) -> float:
    x = Fraction(psi)
    total, term = Fraction(0), Fraction(1, math.factorial(offset))
    for k in range(40):
        total += term
        term = -term * x / ((2 * k + offset + 1) * (2 * k + offset + 2))
    return float(total)


def test_stumpff_functions_against_exact_series_and_closed_form():
    # exact rational Taylor series (40 terms) near zero, where the closed form cancels
    for psi in (0.0, 1e-300, 1e-12, -1e-8, 1e-4, 0.5, -0.999, 0.999, 1.0, -1.0, 3.0, -3.0):
        np.testing.assert_allclose(o.stumpff_c(psi), _stumpff_exact(psi, 2), rtol=2e-15)
        np.testing.assert_allclose(o.stumpff_s(psi), _stumpff_exact(psi, 3), rtol=2e-15)
    # closed forms away from zero
    psi = np.array([2.0, 10.0, 39.0, 100.0])
    x = np.sqrt(psi)
    np.testing.assert_allclose(o.stumpff_c(psi), (1 - np.cos(x)) / psi, rtol=1e-13)
    np.testing.assert_allclose(o.stumpff_s(psi), (x - np.sin(x)) / x**3, rtol=1e-13)
    np.testing.assert_allclose(o.stumpff_c(-psi), (np.cosh(x) - 1) / psi, rtol=1e-13)
    np.testing.assert_allclose(o.stumpff_s(-psi), (np.sinh(x) - x) / x**3, rtol=1e-13)
    # continuity across the series switch at |psi| = 1
    for side in (1.0, -1.0):
        a, b = np.nextafter(side, 0.0), side
        np.testing.assert_allclose(o.stumpff_c(a), o.stumpff_c(b), rtol=1e-14)
        np.testing.assert_allclose(o.stumpff_s(a), o.stumpff_s(b), rtol=1e-14)


def test_propagate_ellipse_vs_kepler():
    rng = np.random.default_rng(7)
    n = 200
    a = rng.uniform(6600, 40000, n)
    e = rng.uniform(0, 0.95, n)
    el = o.OrbitalElements.from_semimajor_axis(
        a, e, rng.uniform(0, math.pi, n), rng.uniform(0, 6, n), rng.uniform(0, 6, n), rng.uniform(0, 6, n)
    )
    r0, v0 = o.state_from_elements(el, MU_EARTH)
    dt = rng.uniform(-3, 30, n) * o.period(a, MU_EARTH)
    r, v = o.propagate(r0, v0, dt, MU_EARTH)
    M = o.mean_anomaly_from_true(el.nu, e) + o.mean_motion(a, MU_EARTH) * dt
    nu = o.true_anomaly_from_mean(M, e)
    rk, vk = o.state_from_elements(o.OrbitalElements(el.p, e, el.i, el.Omega, el.omega, nu), MU_EARTH)
    # tolerance: dt ~ 30 periods carries ~1e-14 relative rounding in n dt, amplified by 1/(1-e) near periapsis
    assert np.max(np.linalg.norm(r - rk, axis=-1) / np.linalg.norm(rk, axis=-1)) < 1e-10
    assert np.max(np.linalg.norm(v - vk, axis=-1) / np.linalg.norm(vk, axis=-1)) < 1e-10


def test_propagate_hyperbola_vs_hyperbolic_kepler():
    rng = np.random.default_rng(8)
    n = 100
    e = rng.uniform(1.0001, 5, n)
    a = -rng.uniform(5000, 50000, n)
    nu_inf = np.arccos(-1 / e)
    nu0 = rng.uniform(-0.9, 0.9, n) * nu_inf
    el = o.OrbitalElements.from_semimajor_axis(a, e, rng.uniform(0, math.pi, n), 1.0, 2.0, nu0)
    r0, v0 = o.state_from_elements(el, MU_EARTH)
    dt = rng.uniform(-2e4, 2e5, n)
    N = o.hyperbolic_mean_anomaly_from_true(nu0, e) + o.mean_motion(a, MU_EARTH) * dt
    # keep points that have not come from beyond the incoming asymptote (N real for all dt; always fine)
    nu = o.true_anomaly_from_hyperbolic_mean(N, e)
    rk, vk = o.state_from_elements(o.OrbitalElements(el.p, e, el.i, el.Omega, el.omega, nu), MU_EARTH)
    r, v = o.propagate(r0, v0, dt, MU_EARTH)
    assert np.max(np.linalg.norm(r - rk, axis=-1) / np.linalg.norm(rk, axis=-1)) < 1e-10
    assert np.max(np.linalg.norm(v - vk, axis=-1) / np.linalg.norm(vk, axis=-1)) < 1e-10


def test_propagate_parabola_vs_barker_and_near_parabolic_continuity():
    p = 10000.0
    el = o.OrbitalElements(p, 1.0, 0.7, 0.2, 1.0, -1.5)
    r0, v0 = o.state_from_elements(el, MU_EARTH)
    assert o.classify_orbit(r0, v0, MU_EARTH) == "parabola"
    dt = np.linspace(-5e3, 5e5, 301)
    r, v = o.propagate(r0, v0, dt, MU_EARTH)
    Mp = o.parabolic_mean_anomaly_from_true(el.nu) + math.sqrt(MU_EARTH / p**3) * dt
    nu = o.solve_barker(Mp)
    rk, vk = o.state_from_elements(o.OrbitalElements(p, 1.0, el.i, el.Omega, el.omega, nu), MU_EARTH)
    assert np.max(np.linalg.norm(r - rk, axis=-1) / np.linalg.norm(rk, axis=-1)) < 1e-11
    assert np.max(np.linalg.norm(v - vk, axis=-1) / np.linalg.norm(vk, axis=-1)) < 1e-11
    # e = 1 -+ 1e-9 (psi ~ 0 throughout) agrees with the parabola to ~1e-8 (first order in e - 1)
    for de in (-1e-9, 1e-9):
        r0e, v0e = o.state_from_elements(
            o.OrbitalElements(p, 1.0 + de, el.i, el.Omega, el.omega, -1.5), MU_EARTH
        )
        re, _ = o.propagate(r0e, v0e, dt[:50], MU_EARTH)
        assert np.max(np.linalg.norm(re - r[:50], axis=-1) / np.linalg.norm(r[:50], axis=-1)) < 1e-7


def test_propagate_edge_cases():
    r0 = np.array([7000.0, 0, 0])
    v0 = np.array([0, 7.5, 1.0])
    r, v = o.propagate(r0, v0, 0.0, MU_EARTH)
    np.testing.assert_array_equal(r, r0)
    np.testing.assert_array_equal(v, v0)
    # forward then backward returns
    r1, v1 = o.propagate(r0, v0, 12345.0, MU_EARTH)
    r2, v2 = o.propagate(r1, v1, -12345.0, MU_EARTH)
    np.testing.assert_allclose(r2, r0, rtol=0, atol=1e-8)
    np.testing.assert_allclose(v2, v0, rtol=0, atol=1e-11)
    # rectilinear outbound escape: radial speed above escape; energy is conserved
    vr = np.array([1.5 * math.sqrt(2 * MU_EARTH / 7000.0), 0, 0])
    rr, vv = o.propagate(r0, vr, np.array([10.0, 1000.0, 1e5]), MU_EARTH)
    np.testing.assert_allclose(rr[:, 1:], 0.0, atol=1e-9)
    np.testing.assert_allclose(
        o.specific_energy(rr, vv, MU_EARTH), o.specific_energy(r0, vr, MU_EARTH), rtol=1e-12
    )
    # a hyperbolic time so large that cosh overflows everywhere is reported, not returned as a state
    with pytest.raises(ConvergenceError, match="propagate"):
        o.propagate(r0, np.array([0, 12.0, 0]), 1e200, MU_EARTH)
    # very long hyperbolic and parabolic flights stay on the energy integral
    for v_esc_factor, dt_long in ((1.5, 1e12), (1.0, 1e10)):
        v_long = np.array([0, v_esc_factor * math.sqrt(2 * MU_EARTH / 7000.0), 0.3])
        rl, vl = o.propagate(r0, v_long, dt_long, MU_EARTH)
        e0 = o.specific_energy(r0, v_long, MU_EARTH)
        assert abs(o.specific_energy(rl, vl, MU_EARTH) - e0) <= 1e-14 * np.dot(v_long, v_long)
        # r x v of nearly parallel, huge vectors carries rounding ~eps |r| |v|
        h_tol = 8 * np.finfo(float).eps * np.linalg.norm(rl) * np.linalg.norm(vl)
        np.testing.assert_allclose(np.cross(rl, vl), np.cross(r0, v_long), rtol=1e-12, atol=h_tol)
    # batch broadcasting of states against times
    rb, vb = o.propagate(
        np.stack([r0, 2 * r0]), np.stack([v0, v0 / 2]), np.array([[1.0], [2.0], [3.0]]), MU_EARTH
    )
    assert rb.shape == (3, 2, 3)


# ---------------------------------------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------------------------------------
def test_bad_inputs_name_the_item():
    r, v = np.array([7000.0, 0, 0]), np.array([0, 7.5, 0])
    with pytest.raises(OutOfRangeError, match="mu"):
        o.eccentricity_vector(r, v, 0.0)
    with pytest.raises(OutOfRangeError, match="mu"):
        o.specific_energy(r, v, -1.0)
    with pytest.raises(OutOfRangeError, match="mu"):
        o.propagate(r, v, 10.0, -MU_EARTH)
    with pytest.raises(OutOfRangeError, match="r must be a nonzero"):
        o.eccentricity_vector(np.zeros(3), v, MU_EARTH)
    with pytest.raises(OutOfRangeError, match="r0 must be a nonzero"):
        o.propagate(np.zeros(3), v, 10.0, MU_EARTH)
    with pytest.raises(OutOfRangeError, match="batch index"):
        o.classify_orbit(np.array([[1.0, 0, 0], [0, 0, 0]]), v, MU_EARTH)
    with pytest.raises(ShapeError, match="v must be a 3-vector"):
        o.angular_momentum(r, [1.0, 2.0])
    with pytest.raises(ShapeError, match="r must be a 3-vector"):
        o.angular_momentum(ca.SX.sym("r", 2), ca.SX.sym("v", 3))
    with pytest.raises(NonFiniteInputError, match="dt"):
        o.propagate(r, v, np.nan, MU_EARTH)
    with pytest.raises(NonFiniteInputError, match="r"):
        o.angular_momentum([np.inf, 0, 0], v)
    with pytest.raises(OutOfRangeError, match="e must be >= 0"):
        o.flight_path_angle(1.0, -0.1)
    with pytest.raises(OutOfRangeError, match="e must be >= 0"):
        o.classify_conic(-1e-3)
    with pytest.raises(OutOfRangeError, match="theta"):
        o.orbit_radius(3.0, 7000.0, 2.0)  # beyond the asymptote acos(-1/2) = 2.09 rad
    with pytest.raises(OutOfRangeError, match="p must be > 0"):
        o.orbit_radius(0.0, -7000.0, 0.1)
    with pytest.raises(OutOfRangeError, match="semimajor axis of an ellipse"):
        o.period(-7000.0, MU_EARTH)
    with pytest.raises(OutOfRangeError, match="r must be <= 2 a"):
        o.vis_viva_speed(20000.0, 7000.0, MU_EARTH)
    with pytest.raises(OutOfRangeError, match="a must be nonzero"):
        o.mean_motion(0.0, MU_EARTH)
    with pytest.raises(OutOfRangeError, match="h must be >= 0"):
        o.orbit_parameter(-1.0, MU_EARTH)
    with pytest.raises(TypeError, match="numeric-only"):
        o.propagate(ca.SX.sym("r", 3), v, 1.0, MU_EARTH)
    # every flightsym error is also a ValueError for generic handlers
    with pytest.raises(ValueError):
        o.semimajor_axis(7000.0, -0.5)
    assert issubclass(OutOfRangeError, FlightsymError)
