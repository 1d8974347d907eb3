"""Example 2.1 level-flight model (4), Exercise 2.7 rocket and Exercise 2.8 airplane (5), and the bad-input paths
of the assembled models.  Oracles: closed-form equilibria, the mass law m' = -T/v_e integrated in closed form,
symmetry (a vertical ascent stays vertical), and exact error types naming the offending item."""

import math

import numpy as np
import pytest

from flightsym.aero import StabilityDerivatives, TableCoefficients
from flightsym.assemble.aircraft import (
    air_data,
    aircraft_initial_state,
    aircraft_model,
    illustrative_aircraft_aero,
)
from flightsym.assemble.exercises import (
    RocketParameter,
    airplane_horizontal_plane_model,
    rocket_vertical_plane_model,
    vertical_plane_rocket,
)
from flightsym.assemble.level_flight import level_flight_model
from flightsym.assemble.point_mass import point_mass_model
from flightsym.environment import EARTH_US, US76, US76_US
from flightsym.errors import (
    InertiaError,
    MissingSignalError,
    ModelDefinitionError,
    OutOfRangeError,
    TableDataError,
    UnitSystemError,
)
from flightsym.simulate import simulate
from flightsym.tables import Table

TIGHT = {"rtol": 1e-11, "atol": 1e-11}


def _level_trim(model, delta, psi, v):
    """Closed-form steady level flight heading east/west (cos psi = 0, so delta' = 0 and the speed equation's
    rotation term vanishes): the bank that makes psi' = 0 and the thrust increment that balances drag."""
    p = {s.name: s.default for s in model.parameters}
    r = p["R0"] + p["h"]
    rot = 0.5 * p["Omega"] ** 2 * r * math.sin(psi) * math.sin(2 * delta)
    if model.metadata["equations"].endswith("printed)"):
        cor = -2 * p["Omega"] * v * math.cos(psi) * math.cos(delta)
    else:
        cor = 2 * p["Omega"] * v * math.sin(delta) + v**2 / r * math.sin(psi) * math.tan(delta)
    sigma = math.atan(-(rot + cor) / p["g"])
    drag = 0.5 * p["rho"] * v**2 * p["S"] * p["CD0"] + 2 * p["K"] * p["m0"] ** 2 * p["g"] ** 2 / (
        math.cos(sigma) ** 2 * p["rho"] * p["S"] * v**2
    )
    dT = drag - (p["T0"] + p["T_v"] * (v - p["v_T"]))
    x = {
        "delta": delta,
        "lam": 0.3,
        "psi": psi,
        "v": v,
        "dT": dT,
        "dT_rate": 0.0,
        "sigma": sigma,
        "sigma_rate": 0.0,
        "dA": 0.0,
        "dA_rate": 0.0,
    }
    return x, {"u1": p["a3"] * dT, "u2": 0.0}, v / (r * math.cos(delta)) * math.sin(psi)


@pytest.mark.parametrize("form", ["eq2.113", "printed"])
@pytest.mark.parametrize("delta,psi", [(0.0, math.pi / 2), (0.7, math.pi / 2), (-0.4, -math.pi / 2)])
def test_example_2_1_steady_level_flight_equilibrium(form, delta, psi):
    model = level_flight_model(heading_equation=form)
    x, u, lam_dot = _level_trim(model, delta, psi, 230.0)
    xd = model.named("states", model.state_derivative(x, u))
    assert xd["lam"] == pytest.approx(lam_dot, rel=1e-12)
    for n, val in xd.items():
        if n != "lam":
            assert abs(val) < 1e-12, (n, val)
    if delta == 0.0:
        assert x["sigma"] == pytest.approx(0.0, abs=1e-15)  # at the equator heading east no bank is needed


def test_example_2_1_wind_and_actuators():
    """Wind adds its ground-speed components to delta', lam' (eq. 2.124); the actuators settle to their static
    gains dT -> u1/a3 and, for sigma, a ramp at rate dA/a5 with dA -> u2/a8 (eqs. 2.125-2.126)."""
    model = level_flight_model()
    x, u, _ = _level_trim(model, 0.0, math.pi / 2, 230.0)
    r = model.parameters["R0"].default + model.parameters["h"].default
    xd = model.named("states", model.state_derivative(x, u, {"v_w": 20.0, "psi_w": 0.0}))
    assert xd["delta"] == pytest.approx(20.0 / r, rel=1e-12)
    t = np.linspace(0.0, 40.0, 41)
    tr = simulate(model, x, {"u1": u["u1"] + 500.0, "u2": 0.01}, t, **TIGHT)
    assert tr["dT"][-1] == pytest.approx(x["dT"] + 500.0, rel=1e-6)
    assert tr["dA"][-1] == pytest.approx(0.01, rel=1e-6)
    assert tr["sigma_rate"][-1] == pytest.approx(0.01 / 2.0, rel=1e-6)


def test_exercise_2_7_mass_law_and_vertical_ascent():
    """m(t) = m0 - (T/v_e) t exactly; with mu1 = 0 from a vertical attitude the rocket stays vertical
    (x, W, Q, theta - pi/2 remain zero) and climbs."""
    model = rocket_vertical_plane_model()
    p = {s.name: s.default for s in model.parameters}
    x0 = {"x": 0.0, "h": 0.0, "U": 10.0, "W": 0.0, "Q": 0.0, "theta": math.pi / 2, "m": p["m0"]}
    t = np.linspace(0.0, 20.0, 21)
    tr = simulate(model, x0, {"mu1": 0.0}, t, **TIGHT)
    np.testing.assert_allclose(tr["m"], p["m0"] - p["T"] / p["v_e"] * t, rtol=1e-12)
    aux = model.evaluate(x0, {"mu1": 0.0})["auxiliaries"]
    assert aux["mdot"] == pytest.approx(-p["T"] / p["v_e"], rel=1e-14)
    for n in ("x", "W", "Q"):
        np.testing.assert_allclose(tr[n], 0.0, atol=1e-9)
    np.testing.assert_allclose(tr["theta"], math.pi / 2, atol=1e-12)
    assert tr["h"][-1] > 1000.0 and np.all(np.diff(tr["U"]) > 0)
    # a deflected thrust pitches the rocket: positive mu1 gives a nose-up moment l_T T sin(mu1)
    xd = model.named("states", model.state_derivative(x0, {"mu1": 0.02}))
    assert xd["Q"] == pytest.approx(p["l_T"] * p["T"] * math.sin(0.02) / p["Jyy0"], rel=1e-12)


def test_exercise_2_8_straight_flight_and_turn_symmetry():
    model = airplane_horizontal_plane_model()
    p = {s.name: s.default for s in model.parameters}
    v = math.sqrt(2 * p["T"] / (p["rho"] * p["S"] * p["CD"]))  # thrust equals drag
    x = {"north": 0.0, "east": 0.0, "U": v, "V": 0.0, "R": 0.0, "psi": 0.3}
    xd = model.named("states", model.state_derivative(x, {"rudder": 0.0}))
    assert xd["north"] == pytest.approx(v * math.cos(0.3), rel=1e-14)
    for n in ("U", "V", "R", "psi"):
        assert abs(xd[n]) < 1e-12
    t = np.linspace(0.0, 5.0, 6)
    left = simulate(model, x, {"rudder": 0.02}, t, **TIGHT)
    right = simulate(model, x, {"rudder": -0.02}, t, **TIGHT)
    np.testing.assert_allclose(left["psi"] - 0.3, -(right["psi"] - 0.3), atol=1e-9)
    assert left["psi"][-1] < 0.3  # positive rudder yaws left (Cn_dr < 0)


# ---------------------------------------------------------------------------------------------- bad input


def test_bad_airspeed_and_altitude_are_named():
    model = aircraft_model(illustrative_aircraft_aero())
    with pytest.raises(OutOfRangeError, match="airspeed"):
        aircraft_initial_state(model, airspeed=-20.0, altitude=1000.0)
    with pytest.raises(OutOfRangeError, match="airspeed"):
        aircraft_initial_state(model, airspeed=0.0, altitude=1000.0)
    with pytest.raises(OutOfRangeError, match="altitude"):
        aircraft_initial_state(model, airspeed=50.0, altitude=120e3)
    x = aircraft_initial_state(model, airspeed=50.0, altitude=1000.0)
    with pytest.raises(OutOfRangeError, match="altitude"):
        air_data(model, dict(x, h=-6000.0))
    with pytest.raises(OutOfRangeError, match="airspeed"):
        air_data(model, dict(x, U=0.0, V=0.0, W=0.0))
    assert air_data(model, x)["airspeed"] == pytest.approx(50.0)


def test_mixed_unit_systems_raise():
    aero = illustrative_aircraft_aero()
    with pytest.raises(UnitSystemError, match="US"):
        aircraft_model(aero, earth="rotating", planet=EARTH_US)
    with pytest.raises(UnitSystemError):
        aircraft_model(aero, units="US", atmosphere=US76)
    with pytest.raises(UnitSystemError):
        point_mass_model(units="SI", atmosphere=US76_US)
    with pytest.raises(UnitSystemError, match="unknown unit system"):
        point_mass_model(units="furlong")


def test_bad_model_options_and_aero_are_named():
    aero = illustrative_aircraft_aero()
    with pytest.raises(ModelDefinitionError, match="earth"):
        aircraft_model(aero, earth="round")
    with pytest.raises(ModelDefinitionError, match="attitude"):
        aircraft_model(aero, attitude="313")
    with pytest.raises(ModelDefinitionError, match="position='altitude'"):
        aircraft_model(aero, earth="rotating", position="altitude")
    with pytest.raises(ModelDefinitionError, match="CoefficientModel"):
        aircraft_model({"CL_alpha": 5.0})
    with pytest.raises(ModelDefinitionError, match="heading_equation"):
        level_flight_model(heading_equation="book")
    # a coefficient model that reads a variable the aircraft does not provide
    with pytest.raises(MissingSignalError, match="flap"):
        aircraft_model(StabilityDerivatives.from_dict({"CL_flap": 0.5}, controls=("de", "da", "dr", "flap")))
    with pytest.raises(InertiaError, match="positive definite"):
        aircraft_model(aero).with_parameters(Jxx=-1.0)


def test_table_data_errors_and_table_aero():
    with pytest.raises(TableDataError, match="CL_table.*strictly increasing"):
        Table.from_grid([[0.0, 0.2, 0.1]], [0.0, 1.0, 0.5], name="CL_table")
    with pytest.raises(TableDataError, match="CL_table"):
        Table.from_grid([[0.0, 0.1, 0.2]], [0.0, 1.0], name="CL_table")
    # a valid table model over (alpha, mach) builds and evaluates like the equivalent derivative
    alphas, machs = np.linspace(-0.2, 0.4, 7), np.array([0.0, 0.5, 1.0])
    tab = Table.from_grid([alphas, machs], np.outer(4.6 * alphas, np.ones(3)), name="CL_alpha_mach")
    model = aircraft_model(TableCoefficients.from_terms([("CL", tab, ("alpha", "mach"))]))
    ref = aircraft_model(StabilityDerivatives.from_dict({"CL_alpha": 4.6}))
    x = aircraft_initial_state(model, airspeed=50.0, altitude=500.0, alpha=0.07)
    u = {"elevator": 0, "aileron": 0, "rudder": 0, "throttle": 0}
    np.testing.assert_allclose(
        model.state_derivative(x, u), ref.state_derivative(x, u), rtol=1e-12, atol=1e-12
    )


# ------------------------------------------------------------------- generic vertical-plane rocket builder
_ROCKET = {
    "T": RocketParameter(1.5e5, "N", "thrust", "test", 0.0),
    "v_e": RocketParameter(2800.0, "m/s", "exhaust speed", "test", 0.0),
    "m0": RocketParameter(9000.0, "kg", "reference mass", "test", 0.0),
    "l_T": RocketParameter(6.0, "m", "nozzle hinge behind the c.g.", "test"),
    "Jyy0": RocketParameter(2.5e5, "kg*m^2", "pitch inertia at m0", "test", 0.0),
    "S": RocketParameter(1.1, "m^2", "reference area", "test", 0.0),
    "CD": RocketParameter(0.35, "1", "drag coefficient", "test"),
    "CN_alpha": RocketParameter(2.2, "1", "normal-force slope", "test"),
    "x_cp": RocketParameter(-3.0, "m", "centre of pressure ahead of the c.g.", "test"),
}


def _rocket_oracle(p, x, mu1, wx, wh, *, aero, inertia_rate):
    """Independent form of the vertical-plane equations: the acceleration in the (downrange, up) frame,
    projected on the rotating body axes x = (cos t, sin t), z = (sin t, -cos t) (dx/dt = -Q z, dz/dt = Q x)."""
    t, U, W, Q, m, h = x["theta"], x["U"], x["W"], x["Q"], x["m"], x["h"]
    ex, ez = np.array([math.cos(t), math.sin(t)]), np.array([math.sin(t), -math.cos(t)])
    v_air = U * ex + W * ez - np.array([wx, wh])  # air-relative velocity, ground frame
    Ua, Wa = v_air @ ex, v_air @ ez
    va = math.hypot(Ua, Wa)
    qbar = 0.5 * float(US76.density(h)) * va**2
    F = p["T"] * (math.cos(mu1) * ex + math.sin(mu1) * ez) - qbar * p["S"] * p["CD"] * v_air / va
    M = p["l_T"] * p["T"] * math.sin(mu1)
    if aero:
        Z_N = -qbar * p["S"] * p["CN_alpha"] * Wa / va
        F = F + Z_N * ez
        M -= p["x_cp"] * Z_N  # (x_cp, 0, 0) x (0, 0, Z_N), body y
    g = p["mu"] / (p["R0"] + h) ** 2
    a = F / m + np.array([0.0, -g])
    mdot = -p["T"] / p["v_e"]
    J, J_rate = p["Jyy0"] * m / p["m0"], p["Jyy0"] * mdot / p["m0"]
    return {
        "x": U * ex[0] + W * ez[0],
        "h": U * ex[1] + W * ez[1],
        "U": a @ ex - Q * W,
        "W": a @ ez + Q * U,
        "Q": (M - (J_rate * Q if inertia_rate else 0.0)) / J,
        "theta": Q,
        "m": mdot,
    }, {"airspeed": va, "alpha": math.atan2(Wa, Ua)}


@pytest.mark.parametrize("aero", [False, True])
@pytest.mark.parametrize("inertia_rate", [False, True])
def test_generic_rocket_builder_against_independent_equations(aero, inertia_rate):
    """vertical_plane_rocket with wind, optional normal force and -J'Q term against _rocket_oracle (rtol 1e-12,
    same US76 density) at 8 seeded random states; bounds, disturbances and the gimbal name as requested."""
    params = dict(_ROCKET) if aero else {k: v for k, v in _ROCKET.items() if k not in ("CN_alpha", "x_cp")}
    model = vertical_plane_rocket(
        params,
        name="generic",
        gimbal="delta",
        gimbal_limit=0.1,
        aero_normal_force=aero,
        wind=True,
        inertia_rate=inertia_rate,
        gravitational_parameter="GM",
        auxiliaries=("X", "Z", "M", "Jyy") + (("Z_N", "M_aero") if aero else ()),
    )
    assert model.inputs.names == ("delta",)
    assert (model.inputs["delta"].lower, model.inputs["delta"].upper) == (-0.1, 0.1)
    assert model.disturbances.names == ("wind_x", "wind_h")
    assert model.parameters.names == tuple(params) + ("GM", "R0")
    assert model.auxiliaries.names == ("X", "Z", "M", "Jyy") + (("Z_N", "M_aero") if aero else ())
    p = {s.name: s.default for s in model.parameters}
    p["mu"] = p["GM"]
    rng = np.random.default_rng(27)
    for _ in range(8):
        x = {
            "x": rng.uniform(-100, 100),
            "h": rng.uniform(0.0, 20000.0),
            "U": rng.uniform(50.0, 600.0),
            "W": rng.uniform(-30.0, 30.0),
            "Q": rng.uniform(-0.1, 0.1),
            "theta": rng.uniform(0.2, 1.5),
            "m": rng.uniform(4000.0, 9000.0),
        }
        mu1, wx, wh = rng.uniform(-0.1, 0.1), rng.uniform(-20, 20), rng.uniform(-10, 10)
        ev = model.evaluate(x, {"delta": mu1}, {"wind_x": wx, "wind_h": wh})
        xd, out = _rocket_oracle(p, x, mu1, wx, wh, aero=aero, inertia_rate=inertia_rate)
        for n, v in xd.items():
            assert ev["xdot"][n] == pytest.approx(v, rel=1e-12, abs=1e-12), n
        for n, v in out.items():
            assert ev["outputs"][n] == pytest.approx(v, rel=1e-12), n
        assert ev["auxiliaries"]["Jyy"] == pytest.approx(p["Jyy0"] * x["m"] / p["m0"], rel=1e-14)


def test_generic_rocket_builder_defaults_are_exercise_2_7_and_smooth_at_rest():
    """The builder's defaults with the exercise's data give rocket_vertical_plane_model; at rest (v = 0) the
    drag vanishes smoothly: X = T cos mu1, U' = T/m - g when vertical (closed form, rel 1e-14)."""
    ref = rocket_vertical_plane_model()
    specs = {
        s.name: RocketParameter(s.default, s.unit, s.description, s.source, s.lower)
        for s in ref.parameters
        if s.name not in ("mu", "R0")
    }
    model = vertical_plane_rocket(specs)
    for kind in ("states", "inputs", "disturbances", "parameters", "outputs", "auxiliaries"):
        assert model.group(kind).signals == ref.group(kind).signals, kind
    assert dict(model.metadata) == dict(ref.metadata)
    p = {s.name: s.default for s in ref.parameters}
    x = {"x": 0.0, "h": 0.0, "U": 0.0, "W": 0.0, "Q": 0.0, "theta": math.pi / 2, "m": p["m0"]}
    ev = ref.evaluate(x, {"mu1": 0.01})
    assert ev["auxiliaries"]["X"] == pytest.approx(p["T"] * math.cos(0.01), rel=1e-14)
    assert ev["auxiliaries"]["drag"] == 0.0
    g0 = p["mu"] / p["R0"] ** 2
    assert ev["xdot"]["U"] == pytest.approx(p["T"] * math.cos(0.01) / p["m0"] - g0, rel=1e-14)


def test_generic_rocket_builder_bad_input_is_named():
    base = {k: v for k, v in _ROCKET.items() if k not in ("CN_alpha", "x_cp")}
    with pytest.raises(ModelDefinitionError, match=r"missing rocket parameters \['CN_alpha', 'x_cp'\]"):
        vertical_plane_rocket(base, aero_normal_force=True)
    with pytest.raises(ModelDefinitionError, match=r"missing rocket parameters \['CD'\]"):
        vertical_plane_rocket({k: v for k, v in base.items() if k != "CD"})
    with pytest.raises(ModelDefinitionError, match="parameter 'S' must be a RocketParameter"):
        vertical_plane_rocket({**base, "S": (1.0, "m^2", "area")})
    for flag in ("aero_normal_force", "wind", "inertia_rate"):
        with pytest.raises(ModelDefinitionError, match=flag):
            vertical_plane_rocket(base, **{flag: 1})
    for bad in (0.0, -0.1, math.inf, math.nan, True, "5deg"):
        with pytest.raises(ModelDefinitionError, match="gimbal_limit"):
            vertical_plane_rocket(base, gimbal_limit=bad)
    with pytest.raises(ModelDefinitionError, match="unknown auxiliary 'lift'"):
        vertical_plane_rocket(base, auxiliaries=("X", "lift"))
    with pytest.raises(ModelDefinitionError, match="auxiliary 'Z_N' needs aero_normal_force=True"):
        vertical_plane_rocket(base, auxiliaries=("Z_N",))
    with pytest.raises(ModelDefinitionError, match="unknown signal 'beta'"):
        vertical_plane_rocket(base, descriptions={"beta": "sideslip"})
