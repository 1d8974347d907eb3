"""Exercises 2.7 and 2.8 of the reference chapter as models (model 5).

Exercise 2.7 -- :func:`rocket_vertical_plane_model`
---------------------------------------------------
A rocket in a vertical plane (``psi`` = const), body-fixed principal axes, flat non-rotating Earth.  In the
plane the 3-1-3 orientation of the exercise reduces to one angle, the pitch attitude ``theta`` of the body
x axis above the local horizontal; body z points "down" when ``theta = 0``.  States: downrange ``x``,
altitude ``h``, body velocity components ``U`` (along the axis) and ``W``, pitch rate ``Q``, ``theta`` and the
mass ``m``.  Equations (eqs. 2.3-2.4, 2.16 in the plane, 2.106, Exercise 2.7)::

    U' = (T cos mu1 - D U / v) / m - g sin theta - Q W
    W' = (T sin mu1 - D W / v) / m + g cos theta + Q U
    Q' = (l_T T sin mu1 - J' Q) / J,    J = Jyy0 m / m0 (uniformly shrinking mass distribution)
    theta' = Q,   x' = U cos theta + W sin theta,   h' = U sin theta - W cos theta
    m' = -T / v_e

with constant thrust ``T``, thrust angle ``mu1`` (input; towards body k, eq. 2.106 with ``mu2 = 0`` in the
plane), nozzle at ``l_T`` behind the centre of mass (torque ``r x T``, :func:`flightsym.propulsion.thrust_torque`),
drag ``D = rho v^2 S C_D / 2`` along the relative velocity, and zero aerodynamic normal force and rolling
moment as the exercise requires.  Gravity ``g = mu / (R0 + h)^2`` acts vertically; the density is the 1976
Standard of ``h`` as a CasADi expression.

Exercise 2.8 -- :func:`airplane_horizontal_plane_model`
--------------------------------------------------------
An airplane in a horizontal plane (flight-path angle ``phi = 0``) with wings level, Euler "321" angles with
``theta = phi_roll = 0`` so that the body x-y plane is horizontal; principal axes.  States: ``north``, ``east``,
body velocity ``U, V``, yaw rate ``R`` and heading ``psi``.  Constant thrust ``T`` along body x; drag as in
Exercise 2.7; side force ``Y = qbar S CY(beta)`` with ``CY = CY_beta beta``; the normal force
``Z = -qbar S CL(alpha)`` balances the weight, which fixes the angle of attack (published as the output
``alpha_required`` for ``CL = CL0 + CL_alpha alpha``; its tilt of the body axes out of the horizontal plane is
neglected, a small-angle assumption).  Yawing moment ``N = qbar S b (Cn_beta beta + Cn_r r_hat + Cn_dr dr)``
with the rudder ``dr`` as input::

    U' = (T - D U / v) / m + R V,   V' = (Y - D V / v) / m - R U,   R' = N / Jzz,   psi' = R
    north' = U cos psi - V sin psi,   east' = U sin psi + V cos psi

Units: SI.  Default parameters are illustrative (documented per parameter).
"""

from __future__ import annotations

import math

import casadi as ca

from flightsym.assemble._common import check_mass_inertia
from flightsym.environment import EARTH, US76
from flightsym.model import Model, ModelBuilder
from flightsym.propulsion import mass_rate, thrust_body, thrust_torque
from flightsym.windaxes import alpha_beta

__all__ = ["rocket_vertical_plane_model", "airplane_horizontal_plane_model"]

_ILL = "illustrative"


def rocket_vertical_plane_model(*, name: str = "rocket_vertical_plane") -> Model:
    """Exercise 2.7: thrust-vectoring rocket with variable mass in a vertical plane (module docstring).

    Returns
    -------
    Model
        States ``x, h, U, W, Q, theta, m``; input ``mu1``; parameters ``T, v_e, S, CD, l_T, Jyy0, m0, mu, R0``;
        auxiliaries ``X, Z, M, qbar, drag, mdot``; outputs ``airspeed, alpha, gamma``; ``metadata["roles"]``.
    """
    b = ModelBuilder(
        name, "Exercise 2.7: rocket in a vertical plane, thrust vectoring, variable mass", unit_system="SI"
    )
    b.state("x", "m", "downrange distance")
    h = b.state("h", "m", "altitude")
    U = b.state("U", "m/s", "body-axis velocity along the rocket axis")
    W = b.state("W", "m/s", "body-axis velocity along body z (in the vertical plane)")
    Q = b.state("Q", "rad/s", "pitch rate")
    theta = b.state("theta", "rad", "pitch attitude of the body x axis above the horizontal")
    m = b.state("m", "kg", "rocket mass", lower=0.0)
    mu1 = b.input("mu1", "rad", "thrust (gimbal) angle towards body k (eq. 2.106)")
    T = b.parameter("T", 2.0e5, "N", "constant thrust", source=_ILL, lower=0.0)
    v_e = b.parameter("v_e", 2500.0, "m/s", "effective exhaust speed", source=_ILL, lower=0.0)
    S = b.parameter("S", 1.0, "m^2", "reference area", source=_ILL, lower=0.0)
    CD = b.parameter("CD", 0.3, "1", "drag coefficient", source=_ILL, lower=0.0)
    l_T = b.parameter("l_T", 5.0, "m", "distance of the nozzle hinge behind the centre of mass", source=_ILL)
    J0 = b.parameter("Jyy0", 2.0e5, "kg*m^2", "pitch moment of inertia at m = m0", source=_ILL, lower=0.0)
    m0 = b.parameter("m0", 1.0e4, "kg", "reference (lift-off) mass of Jyy0", source=_ILL, lower=0.0)
    mu = b.parameter(
        "mu", EARTH.mu, "m^3/s^2", "gravitational parameter", source="flightsym.environment.EARTH"
    )
    R0 = b.parameter(
        "R0", EARTH.radius, "m", "planet radius", source="flightsym.environment.EARTH", lower=0.0
    )
    b.add_parameter_check(check_mass_inertia)

    g = mu / (R0 + h) ** 2
    v = ca.sqrt(U**2 + W**2)
    drag = 0.5 * US76.density(h) * v**2 * S * CD
    T_b = thrust_body(T, mu1, 0.0)
    tau = thrust_torque(ca.vertcat(-l_T, 0.0, 0.0), T_b)
    X = T_b[0] - drag * U / v
    Z = T_b[2] - drag * W / v
    mdot = mass_rate(T, v_e)
    J = J0 * m / m0
    J_rate = J0 * mdot / m0
    st, ct = ca.sin(theta), ca.cos(theta)
    b.set_derivative("x", U * ct + W * st)
    b.set_derivative("h", U * st - W * ct)
    b.set_derivative("U", X / m - g * st - Q * W)
    b.set_derivative("W", Z / m + g * ct + Q * U)
    b.set_derivative("Q", (tau[1] - J_rate * Q) / J)
    b.set_derivative("theta", Q)
    b.set_derivative("m", mdot)
    alpha, _ = alpha_beta(U, 0.0 * U, W)
    b.auxiliary("X", X, "N", "forward force, thrust plus drag, body x (eq. 2.108)")
    b.auxiliary("Z", Z, "N", "downward force, body z (eq. 2.108)")
    b.auxiliary("M", tau[1], "N*m", "pitching moment of the deflected thrust")
    b.auxiliary("qbar", 0.5 * US76.density(h) * v**2, "Pa", "dynamic pressure")
    b.auxiliary("drag", drag, "N", "drag rho v^2 S CD / 2")
    b.auxiliary("mdot", mdot, "kg/s", "mass rate -T / v_e (Exercise 2.7)")
    b.output("airspeed", v, "m/s", "speed (no wind)")
    b.output("alpha", alpha, "rad", "angle of attack asin(W / v) (eq. 2.117)")
    b.output("gamma", ca.atan2(U * st - W * ct, U * ct + W * st), "rad", "flight-path angle")
    b.metadata["roles"] = {
        "speed": "airspeed",
        "altitude": "h",
        "alpha": "alpha",
        "gamma": "gamma",
        "theta": "theta",
        "q": "Q",
        "qbar": "qbar",
        "S": "S",
        "mass": "m",
    }
    b.metadata["equations"] = "eqs. 2.3-2.4, 2.16, 2.106, 2.117; Exercise 2.7"
    return b.build()


def airplane_horizontal_plane_model(*, name: str = "airplane_horizontal_plane") -> Model:
    """Exercise 2.8: airplane in a horizontal plane, wings level, rudder-controlled (module docstring).

    Returns
    -------
    Model
        States ``north, east, U, V, R, psi``; input ``rudder``; auxiliaries ``X, Y, N, qbar, drag``; outputs
        ``airspeed, beta, alpha_required, lateral_acceleration``; ``metadata["roles"]``.
    """
    b = ModelBuilder(name, "Exercise 2.8: airplane in a horizontal plane", unit_system="SI")
    b.state("north", "m", "position north")
    b.state("east", "m", "position east")
    U = b.state("U", "m/s", "body-axis forward velocity")
    V = b.state("V", "m/s", "body-axis side velocity")
    R = b.state("R", "rad/s", "yaw rate")
    psi = b.state("psi", "rad", "heading (yaw) of the body x axis from North")
    dr = b.input("rudder", "rad", "rudder deflection")
    par = {
        "T": (1500.0, "N", "constant thrust"),
        "m": (1100.0, "kg", "mass"),
        "Jzz": (2700.0, "kg*m^2", "yaw moment of inertia (principal)"),
        "S": (16.2, "m^2", "reference area"),
        "b": (10.9, "m", "span"),
        "CD": (0.035, "1", "drag coefficient"),
        "CY_beta": (-0.31, "1", "side-force derivative"),
        "Cn_beta": (0.065, "1", "weathercock stability derivative"),
        "Cn_r": (-0.099, "1", "yaw damping derivative"),
        "Cn_dr": (-0.0657, "1", "rudder control derivative"),
        "CL0": (0.3, "1", "lift coefficient at zero alpha"),
        "CL_alpha": (4.6, "1", "lift-curve slope [1/rad]"),
        "rho": (1.225, "kg/m^3", "air density (sea level, 1976 Standard)"),
        "g": (9.80665, "m/s^2", "gravity"),
    }
    pos = {"T", "m", "Jzz", "S", "b", "rho", "g"}
    p = {
        n: b.parameter(n, v, u, d, source=_ILL, lower=0.0 if n in pos else -math.inf)
        for n, (v, u, d) in par.items()
    }
    b.add_parameter_check(check_mass_inertia)
    v = ca.sqrt(U**2 + V**2)
    _, beta = alpha_beta(U, V, 0.0 * U)
    qS = 0.5 * p["rho"] * v**2 * p["S"]
    drag = qS * p["CD"]
    Y = qS * p["CY_beta"] * beta
    N = qS * p["b"] * (p["Cn_beta"] * beta + p["Cn_r"] * R * p["b"] / (2 * v) + p["Cn_dr"] * dr)
    X = p["T"] - drag * U / v
    Yt = Y - drag * V / v
    b.set_derivative("north", U * ca.cos(psi) - V * ca.sin(psi))
    b.set_derivative("east", U * ca.sin(psi) + V * ca.cos(psi))
    b.set_derivative("U", X / p["m"] + R * V)
    b.set_derivative("V", Yt / p["m"] - R * U)
    b.set_derivative("R", N / p["Jzz"])
    b.set_derivative("psi", R)
    b.auxiliary("X", X, "N", "forward force, thrust plus drag, body x (eq. 2.108)")
    b.auxiliary("Y", Yt, "N", "side force including the drag component, body y")
    b.auxiliary("N", N, "N*m", "yawing moment")
    b.auxiliary("qbar", qS / p["S"], "Pa", "dynamic pressure")
    b.auxiliary("drag", drag, "N", "drag")
    b.output("airspeed", v, "m/s", "airspeed")
    b.output("beta", beta, "rad", "sideslip atan(V / U) (eq. 2.118)")
    b.output(
        "alpha_required",
        (p["m"] * p["g"] / qS - p["CL0"]) / p["CL_alpha"],
        "rad",
        "angle of attack at which the normal force balances the weight",
    )
    b.output("lateral_acceleration", Yt / p["m"], "m/s^2", "lateral specific force")
    b.metadata["roles"] = {
        "speed": "airspeed",
        "beta": "beta",
        "r": "R",
        "psi": "psi",
        "north": "north",
        "east": "east",
        "rudder": "rudder",
        "qbar": "qbar",
        "S": "S",
        "b": "b",
        "mass": "m",
        "lateral_acceleration": "lateral_acceleration",
    }
    b.metadata["equations"] = "eqs. 2.3-2.4, 2.16, 2.118, 2.123; Exercise 2.8"
    return b.build()
