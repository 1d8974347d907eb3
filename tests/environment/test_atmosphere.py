"""U.S. Standard Atmosphere 1976 and the exponential atmosphere.

Oracles:
* the ``ambiance`` package (an independent implementation of the ICAO Standard Atmosphere 1993, identical
  to the 1976 Standard below 80 km except for three constants, see ``test_against_ambiance``);
* values printed in NOAA-S/T 76-1562 (layer base pressures, sea level, 86 km);
* scipy's solve_ivp integrating the hydrostatic equation in geometric altitude with inverse-square gravity
  (independent of the layer base pressures and of the geopotential formulas);
* closed-form dT/dz in each layer, central differences for the CasADi derivatives.
"""

from __future__ import annotations

import math
import warnings

import casadi as ca
import numpy as np
import pytest
from ambiance import Atmosphere
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from flightsym.environment import (
    ALTITUDE_MAX,
    ALTITUDE_MIN,
    US,
    US76,
    US76_LAYERS,
    US76_US,
    AtmosphereState,
    StandardAtmosphere1976,
    exponential_density,
    geometric_altitude,
    geopotential_altitude,
)
from flightsym.errors import ExtrapolationWarning, NonFiniteInputError, OutOfRangeError

FIELDS = (
    "temperature",
    "pressure",
    "density",
    "speed_of_sound",
    "viscosity",
    "kinematic_viscosity",
    "mean_free_path",
)
R0 = 6356766.0
# Geometric altitudes of the layer boundaries (geopotential 11, 20, 32, 47, 51, 71 km').
BOUNDARIES_Z = np.array([R0 * H / (R0 - H) for H in (11e3, 20e3, 32e3, 47e3, 51e3, 71e3)])
Z_GRID = np.unique(np.concatenate([np.linspace(-5000.0, 80000.0, 1701), BOUNDARIES_Z]))


def casadi_state_function(model=US76, kind=ca.SX):
    h = kind.sym("h")
    state = model.state(h)
    return ca.Function("atm", [h], [getattr(state, f) for f in FIELDS])


# ---------------------------------------------------------------------------------------------------------
# Against ambiance (ICAO 1993) over -5 .. 80 km
# ---------------------------------------------------------------------------------------------------------


def test_against_ambiance():
    """Agreement achievable with ambiance, and why it is not tighter than stated:

    * temperature and viscosity: the same formulas and constants -> rtol 1e-12 (observed 3e-16);
    * pressure, density, kinematic viscosity: ambiance hard-codes 6-digit ICAO base pressures (rounding up
      to 7.7e-6) and uses R = 287.05287 J/(kg K) instead of R*/M0 = 287.05307 -> rtol 1.2e-5 (observed
      9.1e-6);
    * speed of sound: only the R difference (7e-7, square-rooted) -> rtol 1e-6 (observed 3.5e-7);
    * mean free path: ambiance's Avogadro constant 6.02257e23 vs the 1976 Standard's 6.022169e23 (6.7e-5)
      -> rtol 8e-5 (observed 6.7e-5).
    """
    ours = US76.state(Z_GRID)
    ref = Atmosphere(Z_GRID)
    tolerances = {
        "temperature": (ref.temperature, 1e-12),
        "pressure": (ref.pressure, 1.2e-5),
        "density": (ref.density, 1.2e-5),
        "speed_of_sound": (ref.speed_of_sound, 1e-6),
        "viscosity": (ref.dynamic_viscosity, 1e-12),
        "kinematic_viscosity": (ref.kinematic_viscosity, 1.2e-5),
        "mean_free_path": (ref.mean_free_path, 8e-5),
    }
    for name, (expected, rtol) in tolerances.items():
        np.testing.assert_allclose(getattr(ours, name), expected, rtol=rtol, err_msg=name)


def test_pressure_shape_within_layers_against_ambiance():
    # Normalizing by each implementation's own layer-base pressure removes ambiance's base-pressure
    # rounding; what remains is the gas-constant difference in the exponent (7e-7 x |ln(P/P_b)| <= 2e-6).
    # The points stay 1 m inside each layer: ambiance's rounded base pressures make it jump at boundaries.
    z_bases = np.concatenate([[-5000.0, 0.0], BOUNDARIES_Z])
    z_tops = np.concatenate([[0.0], BOUNDARIES_Z, [80000.0]])
    for zb, zt in zip(z_bases, z_tops, strict=True):
        z = np.linspace(zb + 1.0, zt - 1.0, 50)
        ours = US76.pressure(z) / US76.pressure(z[0])
        ref = Atmosphere(z).pressure / Atmosphere(z[0]).pressure
        np.testing.assert_allclose(ours, ref, rtol=2e-6)


# ---------------------------------------------------------------------------------------------------------
# Published values of NOAA-S/T 76-1562
# ---------------------------------------------------------------------------------------------------------


def test_layer_base_values_against_the_standard():
    # Base temperatures and pressures as printed in the Standard (7 significant digits); ours are derived
    # from the constants.
    printed_t = (288.15, 216.65, 216.65, 228.65, 270.65, 270.65, 214.65)
    printed_p = (101325.0, 22632.06, 5474.889, 868.0187, 110.9063, 66.93887, 3.956420)
    for layer, t, p in zip(US76_LAYERS, printed_t, printed_p, strict=True):
        assert layer.base_temperature == pytest.approx(t, rel=1e-12)
        assert layer.base_pressure == pytest.approx(p, rel=2e-6)


def test_sea_level_values():
    s = US76.state(0.0)
    assert s.temperature == pytest.approx(288.15, rel=1e-14)
    assert s.pressure == pytest.approx(101325.0, rel=1e-14)
    assert s.density == pytest.approx(1.2250, rel=1e-4)
    assert s.speed_of_sound == pytest.approx(340.294, rel=3e-6)
    assert s.viscosity == pytest.approx(1.7894e-5, rel=1e-4)
    assert s.kinematic_viscosity == pytest.approx(1.4607e-5, rel=1e-4)
    assert s.mean_free_path == pytest.approx(6.6328e-8, rel=1e-4)


def test_86_km_values_including_molecular_weight_correction():
    s = US76.state(86000.0)
    assert s.temperature == pytest.approx(186.87, rel=1e-4)  # kinetic, includes M/M0 = 0.999579
    assert US76.molecular_temperature(86000.0) == pytest.approx(186.946, rel=1e-5)
    assert s.pressure == pytest.approx(0.37338, rel=1e-4)
    assert s.density == pytest.approx(6.958e-6, rel=1e-4)
    assert s.speed_of_sound == pytest.approx(274.10, rel=1e-4)
    # below 80 km kinetic and molecular-scale temperatures coincide
    assert US76.temperature(79000.0) == US76.molecular_temperature(79000.0)


def test_us_sea_level_values():
    # U.S. customary sea-level values of the 1976 Standard.
    s = US76_US.state(0.0)
    assert s.units is US
    assert s.temperature == pytest.approx(518.67, rel=1e-12)
    assert s.pressure == pytest.approx(2116.22, rel=2e-6)
    assert s.density == pytest.approx(0.0023769, rel=2e-5)
    assert s.speed_of_sound == pytest.approx(1116.45, rel=5e-6)


# ---------------------------------------------------------------------------------------------------------
# Hydrostatics and closed forms
# ---------------------------------------------------------------------------------------------------------


def test_pressure_against_integrated_hydrostatic_equation():
    # d ln P / dz = -g(z) M0 / (R* T_M(z)), g(z) = g0 (r0 / (r0 + z))^2, integrated layer by layer.
    g0, m0, r_star = 9.80665, 28.9644, 8314.32

    def rhs(z, y):
        g = g0 * (R0 / (R0 + z)) ** 2
        return [-g * m0 / (r_star * US76.molecular_temperature(z))]

    edges = np.concatenate([[0.0], BOUNDARIES_Z, [86000.0]])
    log_p = math.log(101325.0)
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        z_eval = np.linspace(a, b, 7)
        sol = solve_ivp(rhs, (a, b), [log_p], t_eval=z_eval, rtol=1e-12, atol=1e-12, method="DOP853")
        np.testing.assert_allclose(US76.pressure(z_eval), np.exp(sol.y[0]), rtol=1e-9)
        log_p = sol.y[0, -1]
    # and the negative-altitude end of the troposphere
    sol = solve_ivp(rhs, (0.0, -5000.0), [math.log(101325.0)], rtol=1e-12, atol=1e-12, method="DOP853")
    assert US76.pressure(-5000.0) == pytest.approx(math.exp(sol.y[0, -1]), rel=1e-9)


def test_equation_of_state_and_derived_quantities():
    s = US76.state(Z_GRID)
    t_m = US76.molecular_temperature(Z_GRID)
    np.testing.assert_allclose(s.density, s.pressure * 28.9644 / (8314.32 * t_m), rtol=1e-14)
    np.testing.assert_allclose(s.speed_of_sound, np.sqrt(1.4 * 8314.32 / 28.9644 * t_m), rtol=1e-14)
    np.testing.assert_allclose(s.kinematic_viscosity, s.viscosity / s.density, rtol=1e-14)
    np.testing.assert_allclose(
        s.viscosity, 1.458e-6 * s.temperature**1.5 / (s.temperature + 110.4), rtol=1e-14
    )


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.floats(-5000.0, 86000.0))
def test_geopotential_round_trip(z):
    H = geopotential_altitude(z)
    assert geometric_altitude(H) == pytest.approx(z, rel=1e-12, abs=1e-9)
    H_ft = geopotential_altitude(z / 0.3048, units="US")
    assert H_ft * 0.3048 == pytest.approx(H, rel=1e-12, abs=1e-9)


def test_geopotential_published_value():
    # 86 km geometric is 84.8520 km' (NOAA-S/T 76-1562, Table 4 footnote).
    assert geopotential_altitude(86000.0) == pytest.approx(84852.0, abs=0.1)


# ---------------------------------------------------------------------------------------------------------
# Vectorization, U.S. units
# ---------------------------------------------------------------------------------------------------------


def test_vectorized_shapes_and_per_quantity_methods():
    z = np.array([[0.0, 5000.0, 15000.0], [33000.0, 60000.0, 85000.0]])
    s = US76.state(z)
    assert isinstance(s, AtmosphereState)
    for name in FIELDS:
        assert getattr(s, name).shape == z.shape
        np.testing.assert_allclose(getattr(US76, name)(z), getattr(s, name), rtol=1e-15, err_msg=name)
    scalar = US76.state(1234.5)
    assert np.ndim(scalar.density) == 0
    assert scalar.density == US76.state(np.array([1234.5])).density[0]


def test_us_units_against_converted_si():
    # Independent conversion factors (NIST SP 811): ft, slug = lbf s^2/ft, degR.
    ft, lbf = 0.3048, 4.4482216152605
    slug = lbf / ft
    to_si = {
        "temperature": 5.0 / 9.0,
        "pressure": lbf / ft**2,
        "density": slug / ft**3,
        "speed_of_sound": ft,
        "viscosity": slug / ft,
        "kinematic_viscosity": ft**2,
        "mean_free_path": ft,
    }
    z_m = np.linspace(-5000.0, 86000.0, 400)
    us = US76_US.state(z_m / ft)
    si = US76.state(z_m)
    for name, factor in to_si.items():
        np.testing.assert_allclose(getattr(us, name) * factor, getattr(si, name), rtol=1e-13, err_msg=name)
    assert US76_US.altitude_range == pytest.approx((-5000.0 / ft, 86000.0 / ft), rel=1e-15)
    assert US76.to_units("US") == US76_US


# ---------------------------------------------------------------------------------------------------------
# CasADi path
# ---------------------------------------------------------------------------------------------------------


def test_casadi_matches_numpy():
    f = casadi_state_function()
    z = np.concatenate([Z_GRID[::17], BOUNDARIES_Z, [86000.0]])
    fmap = f.map(z.size)
    got = fmap(z[None, :])
    ref = US76.state(z)
    for name, g in zip(FIELDS, got, strict=True):
        np.testing.assert_allclose(np.array(g).ravel(), getattr(ref, name), rtol=1e-13, err_msg=name)


def test_casadi_mx_and_us_units():
    f = casadi_state_function(US76_US, ca.MX)
    got = f(30000.0)
    ref = US76_US.state(30000.0)
    for name, g in zip(FIELDS, got, strict=True):
        assert float(g) == pytest.approx(float(getattr(ref, name)), rel=1e-13), name


def test_casadi_density_derivative_against_central_differences():
    h = ca.SX.sym("h")
    drho = ca.Function("drho", [h], [ca.jacobian(US76.density(h), h)])
    z = np.linspace(-4900.0, 85900.0, 181)
    z = z[np.min(np.abs(z[:, None] - BOUNDARIES_Z[None, :]), axis=1) > 10.0]  # a kink at each boundary
    step = 0.5  # [m]: truncation error ~ step^2 rho''' / 6 ~ 1e-9 relative
    fd = (US76.density(z + step) - US76.density(z - step)) / (2 * step)
    ad = np.array([float(drho(zi)) for zi in z])
    np.testing.assert_allclose(ad, fd, rtol=1e-6)


def test_casadi_temperature_derivative_is_the_lapse_rate():
    # dT/dz = L_b dH/dz = L_b r0^2 / (r0 + z)^2 in each layer (below 80 km, where T = T_M).
    h = ca.SX.sym("h")
    dT = ca.Function("dT", [h], [ca.jacobian(US76.temperature(h), h)])
    lapse = [layer.lapse_rate for layer in US76_LAYERS]
    mids = np.array([-2000.0, 15000.0, 25000.0, 40000.0, 49000.0, 60000.0, 75000.0])
    for z, lapse_rate in zip(mids, lapse, strict=True):
        assert float(dT(z)) == pytest.approx(lapse_rate * R0**2 / (R0 + z) ** 2, rel=1e-12, abs=1e-18)


def test_casadi_derivatives_finite_everywhere():
    # Every unselected layer formula sees its own base altitude, so no branch produces NaN in the graph
    # (the troposphere formula alone would be NaN above 44 km).
    h = ca.SX.sym("h")
    s = US76.state(h)
    jac = ca.Function("jac_state", [h], [ca.jacobian(ca.vertcat(*[getattr(s, f) for f in FIELDS]), h)])
    for z in np.concatenate([BOUNDARIES_Z, [-5000.0, 0.0, 44500.0, 60000.0, 80000.0, 86000.0, 95000.0]]):
        assert np.all(np.isfinite(np.array(jac(z)))), z


# ---------------------------------------------------------------------------------------------------------
# Range checks and extrapolation
# ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("z", [-5000.1, 86000.1, np.array([0.0, 1e5])])
def test_out_of_range_raises(z):
    with pytest.raises(OutOfRangeError, match="outside the range"):
        US76.state(z)
    with pytest.raises(OutOfRangeError):
        US76.density(z)


def test_out_of_range_us_units_message_in_feet():
    with pytest.raises(OutOfRangeError, match=r"ft"):
        US76_US.temperature(300000.0)
    US76_US.temperature(ALTITUDE_MAX / 0.3048)  # the bound itself is valid


def test_range_bounds_are_inclusive():
    US76.state(np.array([ALTITUDE_MIN, ALTITUDE_MAX]))


def test_non_finite_altitude_raises():
    with pytest.raises(NonFiniteInputError, match="altitude"):
        US76.pressure(np.array([1000.0, np.nan]))


def test_extrapolation_warns_and_continues_end_layers():
    model = StandardAtmosphere1976(extrapolate=True)
    with pytest.warns(ExtrapolationWarning, match="extrapolating"):
        s = model.state(np.array([-6000.0, 90000.0]))
    H = geopotential_altitude(np.array([-6000.0, 90000.0]))
    t_m_expected = [288.15 - 6.5e-3 * H[0], 214.65 - 2.0e-3 * (H[1] - 71000.0)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        np.testing.assert_allclose(model.molecular_temperature(np.array([-6000.0, 90000.0])), t_m_expected)
    np.testing.assert_allclose(s.temperature[1], t_m_expected[1] * 0.999579, rtol=1e-12)
    # In range, the extrapolating model is silent and identical.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_allclose(model.density(1000.0), US76.density(1000.0), rtol=0)


def test_casadi_symbols_are_not_checked_and_extrapolate():
    f = casadi_state_function()
    model = StandardAtmosphere1976(extrapolate=True)
    for z in (-6000.0, 90000.0):
        with pytest.warns(ExtrapolationWarning):
            ref = model.state(z)
        for name, g in zip(FIELDS, f(z), strict=True):
            assert float(g) == pytest.approx(float(getattr(ref, name)), rel=1e-13), name


def test_unknown_unit_system():
    from flightsym.errors import UnitSystemError

    with pytest.raises(UnitSystemError):
        StandardAtmosphere1976(units="furlong")


# ---------------------------------------------------------------------------------------------------------
# Exponential atmosphere
# ---------------------------------------------------------------------------------------------------------


def test_exponential_density():
    h = np.array([0.0, 7200.0, 14400.0])
    np.testing.assert_allclose(
        exponential_density(h, 1.225, 7200.0), 1.225 * np.exp([0.0, -1.0, -2.0]), rtol=1e-15
    )
    x = ca.SX.sym("x")
    rho0, H = ca.SX.sym("rho0"), ca.SX.sym("H")
    f = ca.Function(
        "f", [x, rho0, H], [exponential_density(x, rho0, H), ca.jacobian(exponential_density(x, rho0, H), x)]
    )
    val, der = f(3000.0, 1.225, 7200.0)
    assert float(val) == pytest.approx(1.225 * math.exp(-3000.0 / 7200.0), rel=1e-15)
    assert float(der) == pytest.approx(-float(val) / 7200.0, rel=1e-14)


@pytest.mark.parametrize(
    "args, exc, match",
    [
        ((0.0, -1.0, 7200.0), OutOfRangeError, "rho0"),
        ((0.0, 1.2, 0.0), OutOfRangeError, "scale_height"),
        ((np.nan, 1.2, 7200.0), NonFiniteInputError, "h"),
    ],
)
def test_exponential_density_bad_input(args, exc, match):
    with pytest.raises(exc, match=match):
        exponential_density(*args)
