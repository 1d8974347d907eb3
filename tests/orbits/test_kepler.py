"""Kepler's equation, Barker's equation, anomaly conversions and time of flight (eqs. 2.94-2.100).

Oracles: the residual of Kepler's equation in plain floating point and in 50-digit decimal arithmetic,
scipy's brentq, numpy's polynomial roots (Barker's cubic), the defining relation (eq. 2.97) and quadrant rule
after (eq. 2.99), quadrature of (eq. 2.94) with scipy.integrate.quad, and DOP853 integration of (eq. 2.76).
"""

from __future__ import annotations

import math
from decimal import Decimal, localcontext

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from flightsym import orbits as o
from flightsym.errors import NonFiniteInputError, OutOfRangeError

MU_EARTH = 398600.4418
E_GRID = np.concatenate([np.linspace(0.0, 0.99, 100), [0.995, 0.999, 0.9999, 0.99999, 0.999999]])
SPECIAL_M = np.array(
    [0.0, 1e-300, 1e-16, 1e-12, 1e-8, 1e-4, math.pi, np.nextafter(math.pi, 0), 2 * math.pi, 4 * math.pi]
)


def _sin_decimal(x: Decimal) -> Decimal:
    """sin by its Taylor series in the current decimal context (|x| <~ 15)."""
    term, total, k = x, x, 1
    while True:
        term = -term * x * x / ((2 * k) * (2 * k + 1))
        if abs(term) < Decimal(10) ** (-60):
            return total
        total += term
        k += 1


def _kepler_residual_exact(E: float, e: float, M: float) -> float:
    with localcontext() as ctx:
        ctx.prec = 50
        dE, de, dM = Decimal(E), Decimal(e), Decimal(M)
        return float(dE - de * _sin_decimal(dE) - dM)


# ---------------------------------------------------------------------------------------------------------
# elliptic Kepler equation
# ---------------------------------------------------------------------------------------------------------
def test_kepler_residual_dense_grid():
    """|E - e sin E - M| < 1e-12 (float evaluation) for e up to 0.999999 and M in [-4 pi, 4 pi] incl. 0, pi, 2 pi."""
    M = np.concatenate([np.linspace(-4 * math.pi, 4 * math.pi, 4001), SPECIAL_M, -SPECIAL_M])
    e = E_GRID[:, None]
    E = o.solve_kepler(M[None, :], e)
    assert E.shape == (E_GRID.size, M.size)
    residual = np.abs(E - e * np.sin(E) - M[None, :])
    assert residual.max() < 1e-12
    # monotone in M for every e (the solution is unique and increasing)
    order = np.argsort(M)
    assert np.all(np.diff(E[:, order], axis=1) >= 0)


def test_kepler_corner_high_precision_residual():
    """Near e -> 1, M -> 0 the solution is ill-conditioned (E' = 1/(1 - e cos E) ~ 1e6); check the residual
    in 50-digit arithmetic: it is within a few ulps of M, so E is accurate to ~eps |M| / (1 - e cos E)."""
    for e in (0.9, 0.999, 0.999999, 1 - 1e-12):
        for M in (1e-300, 1e-15, 1e-10, 1e-6, 1e-3, 0.1, 1.0, 3.0, math.pi, -1e-7, -2.5):
            E = float(o.solve_kepler(M, e))
            assert abs(_kepler_residual_exact(E, e, M)) <= 8 * np.finfo(float).eps * max(abs(M), 1e-300)
    assert float(o.solve_kepler(0.0, 0.999999)) == 0.0
    assert float(o.solve_kepler(math.pi, 0.999999)) == math.pi
    assert float(o.solve_kepler(-math.pi, 0.5)) == -math.pi


def test_kepler_against_brentq_and_symmetries():
    rng = np.random.default_rng(11)
    M = rng.uniform(-10, 10, 300)
    e = rng.uniform(0, 0.99, 300)
    E = o.solve_kepler(M, e)
    for Mk, ek, Ek in zip(M, e, E, strict=True):
        ref = brentq(
            lambda x, Mk=Mk, ek=ek: x - ek * math.sin(x) - Mk, Mk - 1.0, Mk + 1.0, xtol=1e-15, rtol=1e-15
        )
        assert abs(Ek - ref) <= 1e-13 * max(1.0, abs(ref)) / (1 - ek)
    np.testing.assert_array_equal(o.solve_kepler(-M, e), -E)
    np.testing.assert_allclose(o.solve_kepler(M + 2 * math.pi, e), E + 2 * math.pi, rtol=0, atol=1e-13)
    assert np.all(o.solve_kepler(M, 0.0) == M)


def test_hyperbolic_kepler_residual_and_brentq():
    e = np.array([1 + 1e-9, 1 + 1e-6, 1.001, 1.1, 1.5, 2.0, 5.0, 10.0, 100.0, 1e4])[:, None]
    N = np.concatenate([[0.0, 1e-300, 1e-12], np.logspace(-8, 5, 300), -np.logspace(-8, 5, 50)])[None, :]
    F = o.solve_kepler_hyperbolic(N, e)
    residual = np.abs(e * np.sinh(F) - F - N)
    # float evaluation of e sinh F - F carries rounding of size eps e cosh F |F|
    assert np.all(residual <= 1e-14 * np.maximum(1.0, np.abs(N)) + 4e-16 * e * np.cosh(F) * np.abs(F))
    for ek, Nk in ((1.2, 0.3), (3.0, 50.0), (1.0001, 1e-4), (20.0, -7.0)):
        ref = brentq(lambda x, ek=ek, Nk=Nk: ek * math.sinh(x) - x - Nk, -50, 50, xtol=1e-15, rtol=1e-15)
        np.testing.assert_allclose(o.solve_kepler_hyperbolic(Nk, ek), ref, rtol=1e-13)


def test_barker_closed_form_against_cubic_roots_and_quadrature():
    for Mp in (-1e3, -2.0, -1e-10, 0.0, 1e-10, 0.3, 1.0, 7.0, 1e4):
        nu = float(o.solve_barker(Mp))
        roots = np.roots([1.0 / 3.0, 0.0, 1.0, -2.0 * Mp])
        D = roots[np.abs(roots.imag) < 1e-9].real[0]
        np.testing.assert_allclose(math.tan(nu / 2), D, rtol=1e-10, atol=1e-16)
        np.testing.assert_allclose(o.parabolic_mean_anomaly_from_true(nu), Mp, rtol=1e-13, atol=1e-300)
    # small-M_p accuracy (no cancellation): D ~ 2 M_p
    np.testing.assert_allclose(np.tan(o.solve_barker(1e-200) / 2), 2e-200, rtol=1e-15)


# ---------------------------------------------------------------------------------------------------------
# anomaly conversions
# ---------------------------------------------------------------------------------------------------------
def test_true_eccentric_mean_conversions_quadrants_and_revolutions():
    e = np.array([0.0, 0.2, 0.7, 0.99, 0.999999])[:, None]
    nu = np.linspace(-3 * math.pi, 5 * math.pi, 801)[None, :]
    E = o.eccentric_anomaly_from_true(nu, e)
    # (eq. 2.97): cos E = (e + cos nu)/(1 + e cos nu)
    np.testing.assert_allclose(np.cos(E), (e + np.cos(nu)) / (1 + e * np.cos(nu)), atol=1e-12)
    # E/2 and nu/2 in the same quadrant (note after eq. 2.99); revolution count kept
    same = np.floor(E / math.pi + 1e-12) == np.floor(nu / math.pi + 1e-12)
    assert np.all(same | (np.abs(np.sin(nu / 2) * np.cos(nu / 2)) < 1e-9))
    # round trip; near periapsis d nu / dE = sqrt((1 + e)/(1 - e)) ~ 1414 at e = 0.999999 amplifies the rounding
    # of E (~eps |E|, |E| up to 5 pi) to ~1e-12
    nu_b = np.broadcast_to(nu, E.shape)
    np.testing.assert_allclose(o.true_anomaly_from_eccentric(E[:4], e[:4]), nu_b[:4], rtol=0, atol=1e-12)
    np.testing.assert_allclose(o.true_anomaly_from_eccentric(E[4:], e[4:]), nu_b[4:], rtol=0, atol=5e-12)
    M = o.mean_anomaly_from_true(nu, e)
    assert np.all(np.diff(M, axis=1) > 0)
    np.testing.assert_allclose(
        o.true_anomaly_from_mean(M[:3], e[:3]), np.broadcast_to(nu, M[:3].shape), atol=1e-12
    )
    np.testing.assert_allclose(o.mean_anomaly_from_eccentric(E, e), E - e * np.sin(E), atol=1e-14)


def test_hyperbolic_conversions():
    e = np.array([1.0001, 1.5, 4.0])[:, None]
    nu_inf = np.arccos(-1 / e)
    nu = np.linspace(-0.999, 0.999, 301)[None, :] * nu_inf
    F = o.hyperbolic_anomaly_from_true(nu, e)
    # defining relation cosh F = (e + cos nu) / (1 + e cos nu), and sign(F) = sign(nu)
    np.testing.assert_allclose(np.cosh(F), (e + np.cos(nu)) / (1 + e * np.cos(nu)), rtol=1e-9)
    assert np.all(np.sign(F) == np.sign(nu))
    np.testing.assert_allclose(o.true_anomaly_from_hyperbolic(F, e), nu, atol=1e-12)
    N = o.hyperbolic_mean_anomaly_from_true(nu, e)
    np.testing.assert_allclose(o.true_anomaly_from_hyperbolic_mean(N, e), nu, atol=1e-11)
    np.testing.assert_allclose(
        o.hyperbolic_mean_anomaly_from_hyperbolic(F, e), e * np.sinh(F) - F, atol=1e-12
    )
    # nu taken modulo 2 pi: the incoming branch written as 2 pi - x is -x
    np.testing.assert_allclose(
        o.hyperbolic_anomaly_from_true(2 * math.pi - 0.5, 2.0), o.hyperbolic_anomaly_from_true(-0.5, 2.0)
    )


def test_perifocal_state_from_eccentric_matches_true_anomaly_form():
    """(eq. 2.100) vs (eqs. 2.82, 2.89, 2.93) with nu from (eq. 2.99), numpy and CasADi."""
    a, e = 12000.0, np.array([0.0, 0.3, 0.9])[:, None]
    E = np.linspace(-4, 9, 27)[None, :]
    r_pf, v_pf = o.perifocal_state_from_eccentric(E, a, e, MU_EARTH)
    nu = o.true_anomaly_from_eccentric(E, e)
    p = a * (1 - e**2)
    np.testing.assert_allclose(r_pf, o.perifocal_position(nu, p, e), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(v_pf, o.perifocal_velocity(nu, p, e, MU_EARTH), rtol=1e-12, atol=1e-12)
    Es, as_, es, mus = (ca.SX.sym(n) for n in ("E", "a", "e", "mu"))
    f = ca.Function("f", [Es, as_, es, mus], list(o.perifocal_state_from_eccentric(Es, as_, es, mus)))
    rc, vc = f(1.3, a, 0.3, MU_EARTH)
    r_np, v_np = o.perifocal_state_from_eccentric(1.3, a, 0.3, MU_EARTH)
    np.testing.assert_allclose(rc.full().ravel(), r_np, rtol=1e-14)
    np.testing.assert_allclose(vc.full().ravel(), v_np, rtol=1e-14)


# ---------------------------------------------------------------------------------------------------------
# time of flight
# ---------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("e", [0.0, 0.5, 0.95, 1.0, 1.3, 3.0])
def test_time_since_periapsis_against_quadrature_of_eq_2_94(e):
    """t(nu) = integral_0^nu dnu / nu_dot with nu_dot = sqrt(mu/p^3) (1 + e cos nu)^2 (eq. 2.94); rtol 1e-10."""
    p = 9000.0
    nu_max = math.acos(-1 / e) if e > 1 else math.pi
    for frac in (-0.9, -0.3, 0.1, 0.5, 0.95):
        nu = frac * nu_max
        ref, _ = quad(
            lambda x: math.sqrt(p**3 / MU_EARTH) / (1 + e * math.cos(x)) ** 2, 0.0, nu, epsabs=0, epsrel=1e-13
        )
        np.testing.assert_allclose(o.time_since_periapsis(nu, p, e, MU_EARTH), ref, rtol=1e-10)
    if e < 1:
        # a full revolution adds one period
        T = o.period(p / (1 - e * e), MU_EARTH)
        np.testing.assert_allclose(
            o.time_since_periapsis(0.4 + 2 * math.pi, p, e, MU_EARTH)
            - o.time_since_periapsis(0.4, p, e, MU_EARTH),
            T,
            rtol=1e-12,
        )


def test_time_since_periapsis_continuous_across_parabola():
    nu = np.array([0.5, 2.0, -2.5])
    t = o.time_since_periapsis(nu, 7000.0, np.array([[1 - 1e-10], [1.0], [1 + 1e-10]]), MU_EARTH)
    np.testing.assert_allclose(t[0], t[1], rtol=1e-8)
    np.testing.assert_allclose(t[2], t[1], rtol=1e-8)


def test_exercise_2_3_two_ways():
    """Exercise 2.3: perigee speed 8 km/s at 300 km altitude (R0 = 6378.14 km, mu = 398600.4 km^3/s^2); state
    and time since perigee at true anomaly 100 deg.

    Computed: h = r_p v_p = 53425.12 km^2/s, p = h^2/mu = 7160.664 km, e = p/r_p - 1 = 0.0722542, a = 7198.243 km;
    at nu = 100 deg r = 7251.649 km, perifocal r = (-1259.236, 7141.480, 0) km, v = (-7.347569, -0.756492, 0)
    km/s, t - tau = 1549.4439 s.
    Way 1: orbit equation / (eq. 2.93) / Kepler's equation (eqs. 2.96-2.99).  Way 2: DOP853 integration of
    (eq. 2.76) from perigee with an event at the 100 deg position angle (rtol 1e-12).  Also universal-variable
    propagation over the computed time lands on the same state.  Agreement 1e-9 relative."""
    mu, rp, vp, nu = 398600.4, 6378.14 + 300.0, 8.0, math.radians(100.0)
    p = (rp * vp) ** 2 / mu
    e = p / rp - 1.0
    r1 = o.perifocal_position(nu, p, e)
    v1 = o.perifocal_velocity(nu, p, e, mu)
    t1 = float(o.time_since_periapsis(nu, p, e, mu))
    np.testing.assert_allclose([p, e], [7160.66378, 0.0722542175], rtol=1e-9)
    np.testing.assert_allclose(r1, [-1259.23561, 7141.48002, 0], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(v1, [-7.34756916, -0.756491950, 0], rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(t1, 1549.4439334, rtol=1e-9)

    def rhs(_t, y):
        return np.concatenate([y[3:], -mu * y[:3] / np.linalg.norm(y[:3]) ** 3])

    def at_nu(_t, y):
        return math.atan2(y[1], y[0]) - nu

    at_nu.terminal = True
    y0 = [rp, 0.0, 0.0, 0.0, vp, 0.0]
    sol = solve_ivp(rhs, (0, 5000.0), y0, method="DOP853", rtol=1e-12, atol=1e-12, events=at_nu)
    t2, y2 = sol.t_events[0][0], sol.y_events[0][0]
    np.testing.assert_allclose(t2, t1, rtol=1e-9)
    np.testing.assert_allclose(y2[:3], r1, rtol=0, atol=1e-9 * np.linalg.norm(r1))
    np.testing.assert_allclose(y2[3:], v1, rtol=0, atol=1e-9 * np.linalg.norm(v1))
    r3, v3 = o.propagate(np.array(y0[:3]), np.array(y0[3:]), t1, mu)
    np.testing.assert_allclose(r3, r1, rtol=0, atol=1e-10 * np.linalg.norm(r1))
    np.testing.assert_allclose(v3, v1, rtol=0, atol=1e-10 * np.linalg.norm(v1))


# ---------------------------------------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------------------------------------
def test_bad_inputs():
    with pytest.raises(OutOfRangeError, match=r"e must be in \[0, 1\)"):
        o.solve_kepler(1.0, 1.0)
    with pytest.raises(OutOfRangeError, match="e must be >= 0"):
        o.solve_kepler(1.0, -0.1)
    with pytest.raises(OutOfRangeError, match="e must be > 1"):
        o.solve_kepler_hyperbolic(1.0, 0.9)
    with pytest.raises(NonFiniteInputError, match="M must be finite"):
        o.solve_kepler(np.nan, 0.1)
    with pytest.raises(NonFiniteInputError, match="N must be finite"):
        o.solve_kepler_hyperbolic(np.inf, 2.0)
    with pytest.raises(OutOfRangeError, match="asymptotes"):
        o.hyperbolic_anomaly_from_true(2.5, 1.5)
    with pytest.raises(OutOfRangeError, match="asymptotes"):
        o.parabolic_mean_anomaly_from_true(math.pi)
    with pytest.raises(OutOfRangeError, match="asymptotes"):
        o.time_since_periapsis(2.5, 7000.0, 1.5, MU_EARTH)
    with pytest.raises(OutOfRangeError, match="mu"):
        o.time_since_periapsis(0.5, 7000.0, 0.5, 0.0)
    with pytest.raises(OutOfRangeError, match="p must be > 0"):
        o.time_since_periapsis(0.5, 0.0, 0.5, MU_EARTH)
    with pytest.raises(OutOfRangeError, match="semimajor axis of an ellipse"):
        o.perifocal_state_from_eccentric(0.3, -7000.0, 0.1, MU_EARTH)
    with pytest.raises(TypeError, match="numeric-only"):
        o.solve_kepler(ca.SX.sym("M"), 0.1)
