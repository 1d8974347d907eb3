"""Unit systems, planet constants, local-horizon frames and kinematics (eqs. 2.48-2.56), and gravity.

Oracles: exact definitions of the units (NIST SP 811), the closed form of eq. (2.50) typed in here, a
point fixed on the equator (v_I = Omega R east), scipy's solve_ivp trajectory differentiated numerically
(4th-order central differences), the transport theorem, a J2 potential written out in this file and
differentiated by finite differences and by CasADi, and the equator/pole closed forms of J2 gravity.
"""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from flightsym import _backend as B
from flightsym.environment import (
    C_LH,
    EARTH,
    EARTH_US,
    SI,
    US,
    US76,
    US76_US,
    Planet,
    convert,
    get_unit_system,
    gravity_inverse_square,
    gravity_j2,
    gravity_local_horizon,
    gravity_potential_j2,
    inertial_to_planet_fixed,
    inertial_velocity_local_horizon,
    omega_LH,
    planet_fixed_to_inertial,
    planet_fixed_to_spherical,
    planet_rate_LH,
    require_same_unit_system,
    spherical_kinematics,
    spherical_to_planet_fixed,
    velocity_from_rates,
    velocity_inertial_to_planet_fixed,
    velocity_local_horizon,
    velocity_planet_fixed_to_inertial,
    velocity_to_speed_angles,
)
from flightsym.errors import (
    ModelDefinitionError,
    NonFiniteInputError,
    OutOfRangeError,
    ShapeError,
    SingularityError,
    UnitSystemError,
)

HYP = settings(max_examples=60, deadline=None, derandomize=True)
angle = st.floats(-math.pi, math.pi, allow_nan=False)
latitude = st.floats(-1.5, 1.5, allow_nan=False)
R_E = 6378137.0
OMEGA = 7.2921159e-5


def casadi_eval(fn, *args):
    """Evaluate ``fn`` on CasADi SX symbols through a casadi.Function, at the numeric ``args``.

    Scalars become scalar symbols and 1-d arrays column-vector symbols; returns a list of numpy arrays.
    """
    syms = [ca.SX.sym(f"a{i}", np.size(a)) for i, a in enumerate(args)]
    out = fn(*syms)
    outs = list(out) if isinstance(out, tuple) else [out]
    f = ca.Function("f", syms, outs)
    res = f(*[np.ravel(np.asarray(a, dtype=float)) for a in args])
    res = res if isinstance(res, tuple) else (res,)
    return [np.array(r).squeeze() for r in res]


# ---------------------------------------------------------------------------------------------------------
# Unit systems
# ---------------------------------------------------------------------------------------------------------


def test_unit_constants_match_their_definitions():
    # NIST SP 811 (2008), appendix B.8: exact values of ft and lbf; slug = lbf s^2/ft.
    assert US.length_in_m == 0.3048
    assert US.force_in_n == pytest.approx(4.4482216152605, rel=1e-15)
    assert US.mass_in_kg == pytest.approx(14.59390294, rel=1e-9)
    assert US.temperature_in_k == pytest.approx(5.0 / 9.0, rel=1e-15)
    assert SI.factor_to_si(mass=1, length=-3) == 1.0
    # pressure: 1 lbf/ft^2 = 47.880259 Pa (NIST SP 811 B.8)
    assert US.factor_to_si(mass=1, length=-1, time=-2) == pytest.approx(47.880259, rel=1e-7)


@HYP
@given(st.floats(-1e6, 1e6, allow_nan=False), st.integers(-3, 3), st.integers(-3, 3))
def test_convert_round_trip(x, m, length):
    there = convert(x, "SI", "US", mass=m, length=length, time=-2)
    back = convert(there, US, SI, mass=m, length=length, time=-2)
    np.testing.assert_allclose(back, x, rtol=1e-13, atol=1e-300)


def test_convert_works_on_casadi():
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [convert(x, "US", "SI", length=1)])
    assert float(f(10.0)) == pytest.approx(3.048, rel=1e-15)


def test_unknown_unit_system_raises():
    with pytest.raises(UnitSystemError, match="imperial"):
        get_unit_system("imperial")
    with pytest.raises(UnitSystemError):
        Planet("X", 1.0, 0.0, 1.0, units="cgs")
    assert get_unit_system("us") is US


def test_require_same_unit_system():
    assert require_same_unit_system(EARTH, US76) is SI
    assert require_same_unit_system(EARTH_US, US76_US, US) is US
    with pytest.raises(UnitSystemError, match="Earth.*SI.*US"):
        require_same_unit_system(EARTH, US76_US)
    with pytest.raises(UnitSystemError, match="does not state its unit system"):
        require_same_unit_system(EARTH, object())
    with pytest.raises(UnitSystemError, match="at least one"):
        require_same_unit_system()


# ---------------------------------------------------------------------------------------------------------
# Planet
# ---------------------------------------------------------------------------------------------------------


def test_earth_constants():
    assert EARTH.units is SI and EARTH_US.units is US
    assert EARTH.radius == 6378137.0 and EARTH.mu == 3.986004418e14
    # J2 = -sqrt(5) C20bar with EGM96 C20bar = -0.484165371736e-3 (Lemoine et al. 1998).
    assert EARTH.j2 == pytest.approx(math.sqrt(5.0) * 0.484165371736e-3, rel=1e-8)
    # Mean sidereal day 86164.0905 s.
    assert EARTH.rotation_rate == pytest.approx(2 * math.pi / 86164.0905, rel=1e-8)
    assert EARTH.surface_gravity == pytest.approx(9.798, rel=1e-3)
    assert EARTH_US.radius == pytest.approx(6378137.0 / 0.3048, rel=1e-15)
    assert EARTH_US.mu == pytest.approx(3.986004418e14 / 0.3048**3, rel=1e-15)
    assert EARTH_US.rotation_rate == EARTH.rotation_rate and EARTH_US.j2 == EARTH.j2
    back = EARTH_US.to_units("SI")
    assert back.radius == pytest.approx(EARTH.radius, rel=1e-15) and back.units is SI


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(radius=-1.0), ModelDefinitionError, "radius must be > 0"),
        (dict(radius=0.0), ModelDefinitionError, "radius"),
        (dict(mu=0.0), ModelDefinitionError, "mu must be > 0"),
        (dict(mu=float("nan")), NonFiniteInputError, "mu"),
        (dict(rotation_rate=float("inf")), NonFiniteInputError, "rotation_rate"),
        (dict(j2="big"), ModelDefinitionError, "j2"),
        (dict(name=""), ModelDefinitionError, "name"),
    ],
)
def test_planet_validation(kwargs, exc, match):
    args = dict(name="P", radius=1.0e6, rotation_rate=1e-4, mu=1.0e13, j2=1e-3)
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        Planet(**args)


def test_planet_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        EARTH.radius = 1.0


# ---------------------------------------------------------------------------------------------------------
# Local horizon frame (eqs. 2.49-2.51)
# ---------------------------------------------------------------------------------------------------------


def c_lh_closed_form(d, lam):
    """Eq. (2.50) as printed in the reference chapter."""
    cd, sd, cl, sl = math.cos(d), math.sin(d), math.cos(lam), math.sin(lam)
    return np.array([[cd * cl, cd * sl, sd], [-sl, cl, 0.0], [-sd * cl, -sd * sl, cd]])


@HYP
@given(latitude, angle)
def test_C_LH_closed_form_and_orthogonal(d, lam):
    C = C_LH(d, lam)
    np.testing.assert_allclose(C, c_lh_closed_form(d, lam), atol=1e-15)
    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(C) == pytest.approx(1.0, abs=1e-14)
    # the first row (i_r) is the unit position vector
    np.testing.assert_allclose(C[0], spherical_to_planet_fixed(1.0, d, lam), atol=1e-15)


def test_C_LH_special_points():
    np.testing.assert_allclose(C_LH(0.0, 0.0), np.eye(3), atol=1e-15)
    # At longitude 90 deg on the equator: up = J, east = -I, north = K.
    np.testing.assert_allclose(C_LH(0.0, math.pi / 2), [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-15)
    # At the north pole up = K.
    np.testing.assert_allclose(C_LH(math.pi / 2, 0.3)[0], [0, 0, 1], atol=1e-15)


def test_C_LH_batched_and_casadi():
    d = np.array([[0.1, -0.5], [1.2, 0.0]])
    lam = np.array([[2.0, -3.0], [0.4, 1.0]])
    C = C_LH(d, lam)
    assert C.shape == (2, 2, 3, 3)
    np.testing.assert_allclose(C[1, 0], c_lh_closed_form(1.2, 0.4), atol=1e-15)
    (Cs,) = casadi_eval(C_LH, 1.2, 0.4)
    np.testing.assert_allclose(Cs, c_lh_closed_form(1.2, 0.4), atol=1e-15)


def test_planet_rate_LH_is_K_in_local_horizon_axes():
    d, lam = 0.7, -2.1
    np.testing.assert_allclose(planet_rate_LH(d, OMEGA), C_LH(d, lam) @ [0, 0, OMEGA], atol=1e-20)


# ---------------------------------------------------------------------------------------------------------
# Velocities (eqs. 2.48, 2.52, 2.53) and a point fixed on the equator
# ---------------------------------------------------------------------------------------------------------


def test_point_fixed_on_equator_moves_east_at_omega_R():
    # v = 0 relative to the planet: v_I = Omega R0 i_lambda (eq. 2.53).
    v_I = inertial_velocity_local_horizon(np.zeros(3), R_E, 0.0, OMEGA)
    np.testing.assert_allclose(v_I, [0.0, OMEGA * R_E, 0.0], rtol=1e-15)
    assert OMEGA * R_E == pytest.approx(465.1, abs=0.1)
    # Same through the frame conversion: Omega x r at longitude lam, time t.
    lam, t = 0.8, 1234.0
    r_P = spherical_to_planet_fixed(R_E, 0.0, lam)
    v_I_vec = velocity_planet_fixed_to_inertial(r_P, np.zeros(3), t, OMEGA)
    east_inertial = planet_fixed_to_inertial(C_LH(0.0, lam)[1], t, OMEGA)
    np.testing.assert_allclose(v_I_vec, OMEGA * R_E * east_inertial, atol=1e-12)


@HYP
@given(st.floats(1.0, 3000.0), st.floats(-1.5, 1.5), angle, latitude, st.floats(6.0e6, 7.0e6))
def test_eq_2_52_with_rates_of_2_54_to_2_56_reproduces_eq_2_48(v, phi, psi, d, r):
    rates = spherical_kinematics(r, d, v, phi, psi)
    v_from_rates = velocity_from_rates(r, d, rates.r_dot, rates.delta_dot, rates.lam_dot)
    np.testing.assert_allclose(v_from_rates, velocity_local_horizon(v, phi, psi), rtol=1e-12, atol=1e-9)


@HYP
@given(st.floats(0.0, 3000.0), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_speed_angles_round_trip(v, phi, psi):
    vv, pp, ss = velocity_to_speed_angles(velocity_local_horizon(v, phi, psi))
    assert vv == pytest.approx(v, rel=1e-12, abs=1e-12)
    if v > 1e-6:
        assert pp == pytest.approx(phi, abs=1e-9)
        assert ss == pytest.approx(psi, abs=1e-9)


# Trajectory for the kinematics tests: smooth, prescribed speed, flight-path and heading histories.
def _v(t):
    return 800.0 + 50.0 * np.sin(0.02 * t)


def _phi(t):
    return 0.1 * np.sin(0.03 * t)


def _psi(t):
    return 0.5 + 0.2 * np.cos(0.025 * t)


@pytest.fixture(scope="module")
def trajectory():
    def rhs(t, y):
        r, d, _lam = y
        return list(spherical_kinematics(r, d, _v(t), _phi(t), _psi(t)))

    h = 0.25
    centres = np.array([40.0, 100.0, 170.0])
    offsets = np.array([-2, -1, 0, 1, 2]) * h
    t_eval = np.sort((centres[:, None] + offsets[None, :]).ravel())
    sol = solve_ivp(
        rhs,
        (0.0, 200.0),
        [R_E + 10000.0, 0.6, -1.2],
        method="DOP853",
        rtol=1e-13,
        atol=[1e-7, 1e-14, 1e-14],
        t_eval=t_eval,
        dense_output=False,
    )
    assert sol.success
    return h, sol.t.reshape(3, 5), sol.y.T.reshape(3, 5, 3)


def _central_difference(f, h):
    """4th-order central difference at the middle of 5 equally spaced samples (axis 0)."""
    return (-f[4] + 8 * f[3] - 8 * f[1] + f[0]) / (12 * h)


def test_kinematics_against_differentiated_position(trajectory):
    # Eqs. 2.54-2.56 integrated by solve_ivp; the planet-fixed position r_P(t) is then differentiated
    # numerically and must equal eq. (2.48) resolved in planet-fixed axes. Truncation ~ h^4 v (w)^4 and
    # integration error ~ 1e-13 r / h give ~1e-8 m/s at v ~ 800 m/s (observed <= 7e-8); tolerance 1e-6 m/s.
    h, ts, ys = trajectory
    for t, y in zip(ts, ys, strict=True):
        r_P = spherical_to_planet_fixed(y[:, 0], y[:, 1], y[:, 2])
        v_numeric = _central_difference(r_P, h)
        tc, (_r, d, lam) = t[2], y[2]
        v_model = C_LH(d, lam).T @ velocity_local_horizon(_v(tc), _phi(tc), _psi(tc))
        np.testing.assert_allclose(v_numeric, v_model, rtol=0, atol=1e-6)


def test_inertial_velocity_against_differentiated_inertial_position(trajectory):
    # Eq. (2.53): differentiate r_I(t) = C3(Omega t)^T r_P(t); compare with v + Omega r cos(delta) i_lambda.
    h, ts, ys = trajectory
    for t, y in zip(ts, ys, strict=True):
        r_P = spherical_to_planet_fixed(y[:, 0], y[:, 1], y[:, 2])
        r_I = planet_fixed_to_inertial(r_P, t, OMEGA)
        v_numeric = _central_difference(r_I, h)
        tc, (r, d, lam) = t[2], y[2]
        v_I_LH = inertial_velocity_local_horizon(
            velocity_local_horizon(_v(tc), _phi(tc), _psi(tc)), r, d, OMEGA
        )
        v_model = planet_fixed_to_inertial(C_LH(d, lam).T @ v_I_LH, tc, OMEGA)
        np.testing.assert_allclose(v_numeric, v_model, rtol=0, atol=1e-6)
        # and the transport-theorem conversion gives the same vector
        v_conv = velocity_planet_fixed_to_inertial(
            r_P[2], C_LH(d, lam).T @ velocity_local_horizon(_v(tc), _phi(tc), _psi(tc)), tc, OMEGA
        )
        np.testing.assert_allclose(v_conv, v_model, atol=1e-9)


def test_omega_LH_against_differentiated_C_LH(trajectory):
    # d C_LH/dt = -S(omega_LH) C_LH with omega_LH in local-horizon components (eq. 2.51).
    h, ts, ys = trajectory
    for t, y in zip(ts, ys, strict=True):
        C = C_LH(y[:, 1], y[:, 2])
        C_dot = _central_difference(C, h)
        tc, (r, d, _lam) = t[2], y[2]
        rates = spherical_kinematics(r, d, _v(tc), _phi(tc), _psi(tc))
        w = omega_LH(d, rates.delta_dot, rates.lam_dot)
        np.testing.assert_allclose(C_dot, -B.skew(w) @ C[2], atol=1e-12)


def test_frame_functions_casadi_match_numpy():
    r, d, lam, v, phi, psi, t = 6.4e6, 0.4, -0.9, 700.0, 0.05, 1.1, 321.0
    num = spherical_kinematics(r, d, v, phi, psi)
    sym = casadi_eval(spherical_kinematics, r, d, v, phi, psi)
    np.testing.assert_allclose(sym, list(num), rtol=1e-14)
    checks = [
        (omega_LH, (d, 1e-4, 2e-4)),
        (planet_rate_LH, (d, OMEGA)),
        (velocity_local_horizon, (v, phi, psi)),
        (velocity_from_rates, (r, d, 10.0, 1e-4, 2e-4)),
        (spherical_to_planet_fixed, (r, d, lam)),
        (inertial_velocity_local_horizon, (np.array([1.0, 2.0, 3.0]), r, d, OMEGA)),
        (planet_fixed_to_inertial, (np.array([1.0, 2.0, 3.0]), t, OMEGA)),
        (inertial_to_planet_fixed, (np.array([1.0, 2.0, 3.0]), t, OMEGA)),
        (velocity_planet_fixed_to_inertial, (np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0]), t, OMEGA)),
        (velocity_inertial_to_planet_fixed, (np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0]), t, OMEGA)),
        (planet_fixed_to_spherical, (np.array([1.0, 2.0, 3.0]),)),
        (velocity_to_speed_angles, (np.array([1.0, 2.0, 3.0]),)),
    ]
    for fn, args in checks:
        expected = fn(*args)
        got = casadi_eval(fn, *args)
        expected = list(expected) if isinstance(expected, tuple) else [expected]
        for g, e in zip(got, expected, strict=True):
            np.testing.assert_allclose(g, e, rtol=1e-14, atol=1e-14, err_msg=fn.__name__)


@HYP
@given(st.floats(1.0, 1e8), latitude, angle, st.floats(-1e5, 1e5), angle)
def test_position_round_trips(r, d, lam, t, theta0):
    r_P = spherical_to_planet_fixed(r, d, lam)
    back = planet_fixed_to_spherical(r_P)
    np.testing.assert_allclose([back.r, back.delta, back.lam], [r, d, lam], rtol=1e-12, atol=1e-12)
    r_I = planet_fixed_to_inertial(r_P, t, OMEGA, theta0)
    np.testing.assert_allclose(np.linalg.norm(r_I), r, rtol=1e-13)
    np.testing.assert_allclose(
        inertial_to_planet_fixed(r_I, t, OMEGA, theta0), r_P, rtol=1e-12, atol=1e-12 * r
    )
    v_P = np.array([100.0, -50.0, 20.0])
    v_I = velocity_planet_fixed_to_inertial(r_P, v_P, t, OMEGA, theta0)
    np.testing.assert_allclose(
        velocity_inertial_to_planet_fixed(r_I, v_I, t, OMEGA, theta0), v_P, atol=1e-9 * (1 + r * OMEGA)
    )


def test_frames_bad_input():
    with pytest.raises(SingularityError, match="pole"):
        spherical_kinematics(R_E, math.pi / 2, 100.0, 0.0, 0.0)
    with pytest.raises(OutOfRangeError, match="r must be > 0"):
        spherical_kinematics(-1.0, 0.0, 100.0, 0.0, 0.0)
    with pytest.raises(NonFiniteInputError, match="delta"):
        C_LH(float("nan"), 0.0)
    with pytest.raises(ShapeError, match="r_P"):
        planet_fixed_to_inertial(np.ones(2), 0.0, OMEGA)
    with pytest.raises(ShapeError, match="v_LH"):
        inertial_velocity_local_horizon(np.ones(4), R_E, 0.0, OMEGA)


# ---------------------------------------------------------------------------------------------------------
# Gravity
# ---------------------------------------------------------------------------------------------------------


def j2_potential_reference(p, mu, R, J2):
    """U = (mu/r) [1 - J2 (R/r)^2 P2(z/r)], P2(s) = (3 s^2 - 1)/2 (Vallado 4th ed. eq. 8-19, first terms)."""
    r = np.linalg.norm(p)
    s = p[2] / r
    return mu / r * (1.0 - J2 * (R / r) ** 2 * 0.5 * (3.0 * s * s - 1.0))


def test_inverse_square_closed_form():
    r_vec = np.array([[R_E, 0.0, 0.0], [0.0, 0.0, 2 * R_E], [3e6, -4e6, 5e6]])
    g = gravity_inverse_square(r_vec, EARTH.mu)
    r = np.linalg.norm(r_vec, axis=-1)
    np.testing.assert_allclose(np.linalg.norm(g, axis=-1), EARTH.mu / r**2, rtol=1e-14)
    np.testing.assert_allclose(np.cross(g, r_vec), 0.0, atol=1e-6)  # radial
    assert np.all(np.sum(g * r_vec, axis=-1) < 0)  # attractive


def test_j2_against_finite_difference_gradient_of_potential():
    rng = np.random.default_rng(20240613)
    for _ in range(10):
        direction = rng.normal(size=3)
        p = direction / np.linalg.norm(direction) * rng.uniform(1.0, 3.0) * R_E
        eps = 1.0  # [m]; central-difference error ~ eps^2 U''' ~ 1e-12 relative
        fd = np.array(
            [
                (
                    j2_potential_reference(p + eps * e, EARTH.mu, R_E, EARTH.j2)
                    - j2_potential_reference(p - eps * e, EARTH.mu, R_E, EARTH.j2)
                )
                / (2 * eps)
                for e in np.eye(3)
            ]
        )
        np.testing.assert_allclose(gravity_j2(p, EARTH.mu, R_E, EARTH.j2), fd, rtol=1e-7)
        assert gravity_potential_j2(p, EARTH.mu, R_E, EARTH.j2) == pytest.approx(
            j2_potential_reference(p, EARTH.mu, R_E, EARTH.j2), rel=1e-14
        )


def test_j2_is_casadi_gradient_of_potential():
    x = ca.SX.sym("x", 3)
    grad = ca.gradient(gravity_potential_j2(x, EARTH.mu, R_E, EARTH.j2), x)
    f = ca.Function("f", [x], [grad, gravity_j2(x, EARTH.mu, R_E, EARTH.j2)])
    for p in ([7e6, -1e6, 2e6], [1e6, 2e6, -6.5e6]):
        g_ad, g_sym = f(p)
        np.testing.assert_allclose(np.array(g_sym).ravel(), np.array(g_ad).ravel(), rtol=1e-13)
        np.testing.assert_allclose(
            np.array(g_sym).ravel(), gravity_j2(np.array(p), EARTH.mu, R_E, EARTH.j2), rtol=1e-14
        )


def test_j2_equator_and_pole_closed_forms():
    mu, J2 = EARTH.mu, EARTH.j2
    g_eq = gravity_j2(np.array([R_E, 0.0, 0.0]), mu, R_E, J2)
    np.testing.assert_allclose(g_eq, [-mu / R_E**2 * (1 + 1.5 * J2), 0.0, 0.0], rtol=1e-15)
    g_pole = gravity_j2(np.array([0.0, 0.0, R_E]), mu, R_E, J2)
    np.testing.assert_allclose(g_pole, [0.0, 0.0, -mu / R_E**2 * (1 - 3 * J2)], rtol=1e-15)
    np.testing.assert_allclose(
        gravity_j2(np.array([3e6, 4e6, 5e6]), mu, R_E, 0.0),
        gravity_inverse_square(np.array([3e6, 4e6, 5e6]), mu),
    )


@HYP
@given(st.floats(6.0e6, 4.0e7), latitude, angle)
def test_local_horizon_gravity_is_vector_gravity_rotated(r, d, lam):
    p = spherical_to_planet_fixed(r, d, lam)
    g_LH = gravity_local_horizon(r, d, EARTH.mu, R_E, EARTH.j2)
    np.testing.assert_allclose(
        C_LH(d, lam) @ gravity_j2(p, EARTH.mu, R_E, EARTH.j2), g_LH, rtol=1e-12, atol=1e-13
    )
    np.testing.assert_allclose(EARTH.gravity_local_horizon(r, d), g_LH, rtol=1e-15)
    np.testing.assert_allclose(EARTH.gravity(p), gravity_j2(p, EARTH.mu, R_E, EARTH.j2), rtol=1e-15)
    np.testing.assert_allclose(gravity_local_horizon(r, d, EARTH.mu), [-EARTH.mu / r**2, 0, 0], rtol=1e-15)


def test_gravity_casadi_matches_numpy():
    p = np.array([4e6, -3e6, 5e6])
    for fn, args in [
        (gravity_inverse_square, (p, EARTH.mu)),
        (gravity_j2, (p, EARTH.mu, R_E, EARTH.j2)),
        (gravity_potential_j2, (p, EARTH.mu, R_E, EARTH.j2)),
        (gravity_local_horizon, (7e6, 0.3, EARTH.mu, R_E, EARTH.j2)),
    ]:
        (got,) = casadi_eval(fn, *args)
        np.testing.assert_allclose(got, fn(*args), rtol=1e-14)


def test_gravity_bad_input():
    with pytest.raises(SingularityError, match="zero vector"):
        gravity_inverse_square(np.zeros(3), EARTH.mu)
    with pytest.raises(OutOfRangeError, match="mu must be > 0"):
        gravity_j2(np.ones(3), -1.0, R_E, EARTH.j2)
    with pytest.raises(OutOfRangeError, match="radius must be > 0"):
        gravity_j2(np.ones(3), EARTH.mu, 0.0, EARTH.j2)
    with pytest.raises(ModelDefinitionError, match="radius"):
        gravity_local_horizon(R_E, 0.0, EARTH.mu, j2=EARTH.j2)
    with pytest.raises(NonFiniteInputError, match="r_vec"):
        gravity_j2(np.array([np.nan, 0.0, 1.0]), EARTH.mu, R_E, EARTH.j2)
    with pytest.raises(ShapeError):
        gravity_inverse_square(np.ones(2), EARTH.mu)
