"""Ready-made sensor models and sensor attachment to existing models (reference chapter section 2.8).

This module builds :class:`~flightsym.model.Model` objects, so it sits above the model core (the other
``flightsym.sensors`` modules are building blocks and never import it):

* :func:`rate_gyro_model`, :func:`rate_integrating_gyro_model`: gimbal dynamics (eqs. 2.136, 2.140) driven
  by the vehicle-rate input ``psi_dot`` [rad/s]; output the pick-off voltage ``e`` [V];
* :func:`schuler_platform_model`: a vehicle on a great circle carrying a Schuler-tuned platform;
* :func:`attach_strapdown_imu`: a copy of any model (e.g. the generic rigid body) with strapdown-IMU
  outputs added, via :meth:`flightsym.model.ModelBuilder.extend`.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca

from flightsym.errors import ModelDefinitionError, UnknownSignalError
from flightsym.model import Model, ModelBuilder
from flightsym.sensors.gyro import EXAMPLE_2_3, add_rate_gyro, add_rate_integrating_gyro
from flightsym.sensors.imu import EARTH_RADIUS_M, G0, add_schuler_platform, add_strapdown_imu

__all__ = ["rate_gyro_model", "rate_integrating_gyro_model", "schuler_platform_model", "attach_strapdown_imu"]


def rate_gyro_model(
    *,
    H_r: float = EXAMPLE_2_3["H_r"],
    J: float = EXAMPLE_2_3["J"],
    c: float = EXAMPLE_2_3["c"],
    k: float = EXAMPLE_2_3["k"],
    K_theta: float = EXAMPLE_2_3["K_theta"],
    small_angle: bool = True,
    name: str = "rate_gyro",
) -> Model:
    """Single-degree-of-freedom rate gyro (eq. 2.136) driven by the input ``psi_dot`` [rad/s].

    States ``theta`` [rad], ``theta_dot`` [rad/s]; parameters ``H, J, c, k, K`` (defaults: Example 2.3 in
    SI units); noise ``w`` [V]; output ``e = K theta + w`` [V].  ``small_angle=False`` keeps the
    ``cos(theta)`` of the gimbal-axis torque of eq. 2.134.
    """
    b = ModelBuilder(name, "single-degree-of-freedom rate gyro, eqs. 2.134-2.137", unit_system="SI")
    rate = b.input("psi_dot", "rad/s", "vehicle inertial rate about the gyro input axis")
    add_rate_gyro(b, rate, "", H_r=H_r, J=J, c=c, k=k, K_theta=K_theta, small_angle=small_angle)
    b.metadata["equations"] = "eq. 2.136" if small_angle else "eqs. 2.134 (gimbal-axis torque), 2.136"
    return b.build()


def rate_integrating_gyro_model(
    *,
    H_r: float = EXAMPLE_2_3["H_r"],
    J: float = EXAMPLE_2_3["J"],
    c: float = EXAMPLE_2_3["c"],
    K_theta: float = EXAMPLE_2_3["K_theta_rig"],
    name: str = "rate_integrating_gyro",
) -> Model:
    """Rate-integrating (displacement) gyro (eq. 2.140) driven by the input ``psi_dot`` [rad/s].

    Same signals as :func:`rate_gyro_model` without the spring ``k``; the default transducer gain is the
    10 V/rad of Example 2.3(b).
    """
    b = ModelBuilder(name, "rate-integrating gyro, eqs. 2.140-2.145", unit_system="SI")
    rate = b.input("psi_dot", "rad/s", "vehicle inertial rate about the gyro input axis")
    add_rate_integrating_gyro(b, rate, "", H_r=H_r, J=J, c=c, K_theta=K_theta)
    b.metadata["equations"] = "eq. 2.140"
    return b.build()


def schuler_platform_model(
    *, R: float = EARTH_RADIUS_M, g: float = G0, R_tuned: float | None = None, name: str = "schuler_platform"
) -> Model:
    """A vehicle on a great circle of radius ``R`` carrying a single-axis Schuler-tuned platform (section 2.8.2).

    States ``s`` [m] (along-track distance), ``v`` [m/s], ``plat_angle`` [rad], ``plat_rate`` [rad/s]; input
    ``a`` [m/s^2] (along-track acceleration); output ``plat_tilt`` [rad] (platform angle minus ``s/R``).
    With ``R_tuned == R`` and a level start (``plat_angle = s/R``, ``plat_rate = v/R``) the tilt stays zero
    for any ``a(t)``; an initial tilt oscillates with the Schuler period ``2 pi sqrt(R/g)``.
    """
    b = ModelBuilder(name, "great-circle vehicle with a Schuler-tuned platform", unit_system="SI")
    s = b.state("s", "m", "along-track distance on the great circle")
    v = b.state("v", "m/s", "along-track speed")
    a = b.input("a", "m/s^2", "along-track acceleration")
    b.set_derivative("s", v)
    b.set_derivative("v", a)
    add_schuler_platform(b, a, v, s, "plat", R=R, g=g, R_tuned=R_tuned)
    b.metadata["equations"] = "section 2.8.2, Schuler's pendulum theta'' = a / (R0 + h)"
    return b.build()


def _resolve(model: Model, builder: ModelBuilder, name: str, role: str) -> ca.SX:
    for kind in ("states", "inputs", "disturbances", "parameters"):
        if name in model.group(kind):
            return builder.symbol(name)
    S = model.symbols
    if name in model.auxiliaries:
        return S.aux[model.auxiliaries.index(name)]
    if name in model.outputs:
        return S.h[model.outputs.index(name)]
    known = (
        model.states.names
        + model.inputs.names
        + model.parameters.names
        + model.auxiliaries.names
        + model.outputs.names
    )
    raise UnknownSignalError(name, f"signal for the IMU {role}", known)


def attach_strapdown_imu(
    model: Model,
    *,
    rates: Sequence[str] = ("P", "Q", "R"),
    force: Sequence[str] = ("Fx_b", "Fy_b", "Fz_b"),
    mass: str = "m",
    prefix: str = "imu",
    name: str | None = None,
) -> Model:
    """A copy of ``model`` with strapdown-IMU outputs (gyro and accelerometer triads, section 2.8.2).

    The body rates are the named signals ``rates``; the specific force is the non-gravitational body-axis
    force ``force`` divided by ``mass`` (defaults: the generic rigid body of
    :func:`flightsym.assemble.rigid_body.rigid_body_model`, whose ``F*_b`` auxiliaries exclude gravity).
    Names may be states, inputs, parameters, auxiliaries or outputs.  Adds the parameters, noise inputs
    and outputs of :func:`flightsym.sensors.imu.add_strapdown_imu`.
    """
    if len(rates) != 3 or len(force) != 3:
        raise ModelDefinitionError(
            f"attach_strapdown_imu: need 3 rate and 3 force names, got {rates}, {force}"
        )
    b = ModelBuilder.extend(model, name=name)
    omega = ca.vertcat(*[_resolve(model, b, n, "body rate") for n in rates])
    F = ca.vertcat(*[_resolve(model, b, n, "force") for n in force])
    m = _resolve(model, b, mass, "mass")
    add_strapdown_imu(b, omega, F / m, prefix)
    return b.build()
