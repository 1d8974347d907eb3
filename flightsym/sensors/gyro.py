"""Gyroscopes as sensors (reference chapter section 2.8.1, eqs. 2.134-2.157).

Conventions
-----------
* Single-axis gyros (Fig. 2.14): the rotor spins about the gimbal axis ``ox`` with constant angular
  momentum ``H_r``; the gimbal turns by ``theta`` about ``oy`` relative to the vehicle, restrained by a
  spring ``k`` and a viscous damper ``c``; the vehicle turns by ``psi`` about the input axis ``oz``.
  ``J`` is the gimbal-plus-rotor moment of inertia about ``oy``.  A pick-off of gain ``K_theta`` gives the
  voltage ``e_theta = K_theta theta``.
* Two-degree-of-freedom gyro (Fig. 2.16): vectors are resolved in the gimbal axes ``(i, j, k)``; the wheel
  spins at ``n`` about ``k`` relative to the inner gimbal; ``omega_i`` (inner gimbal relative to outer, about
  ``i``) and ``omega_o`` (outer gimbal relative to the case, about ``j``) are the gimbal rates; ``Omega`` is
  the vehicle's inertial angular velocity; the wheel's inertia is ``diag(Jxx, Jxx, Jzz)`` (eq. 2.148).
* Units: any consistent system (the defaults of the example constants are SI: kg m^2, N m, rad, s).
  Angles in radians.

The functions are plain building blocks on numpy arrays or CasADi expressions; ``add_rate_gyro`` and
``add_rate_integrating_gyro`` declare the gimbal dynamics on a model builder, driven by any rate expression
of the vehicle model.  The python-control transfer functions (eqs. 2.138-2.144, 2.163) live in
:mod:`flightsym.design.gyro_tf`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym import _validate as chk
from flightsym import rigidbody
from flightsym.errors import ShapeError, SpecificationError

__all__ = [
    "EXAMPLE_2_3",
    "G_CM2_TO_KG_M2",
    "rate_gyro_rotor_momentum_rate",
    "rate_gyro_gimbal_acceleration",
    "rate_gyro_steady_state",
    "rate_gyro_gain",
    "rate_gyro_natural_frequency",
    "rate_gyro_damping_ratio",
    "rate_integrating_gyro_gimbal_acceleration",
    "rate_integrating_gyro_steady_state",
    "rate_integrating_gyro_gain",
    "rate_integrating_gyro_time_constant",
    "rate_integrating_gyro_step_response",
    "add_rate_gyro",
    "add_rate_integrating_gyro",
    "two_dof_gyro_angular_velocity",
    "two_dof_gyro_angular_momentum",
    "two_dof_gyro_torque",
    "two_dof_gyro_torque_approx",
    "two_dof_gyro_approximation_error",
    "vertical_gyro_angles",
]

#: 1 g cm^2 in kg m^2 (exact): the chapter's Example 2.3 is written in gram-centimetre units.
G_CM2_TO_KG_M2 = 1e-7

#: Example 2.3 rate gyro converted to SI: H_r = 1e4 g cm^2/s, J = 34 g cm^2, k = 3.03e5 g cm^2/s^2,
#: c = 5000 g cm^2/s; transducer 100 V/rad (rate gyro) and 10 V/rad (rate-integrating gyro, k = 0).
EXAMPLE_2_3 = {
    "H_r": 1e4 * G_CM2_TO_KG_M2,
    "J": 34.0 * G_CM2_TO_KG_M2,
    "k": 3.03e5 * G_CM2_TO_KG_M2,
    "c": 5000.0 * G_CM2_TO_KG_M2,
    "K_theta": 100.0,
    "K_theta_rig": 10.0,
}


# -- single-degree-of-freedom rate gyro --------------------------------------------------------------
def rate_gyro_rotor_momentum_rate(H_r: Any, theta: Any, theta_dot: Any, psi_dot: Any) -> Any:
    """Inertial rate of the rotor angular momentum in gimbal-vehicle axes (eq. 2.134).

    ``dH_r/dt = (theta_dot j + psi_dot k) x H_r (cos(theta) i - sin(theta) k)``, computed as a cross product.

    Parameters
    ----------
    H_r : scalar [kg m^2/s]
        Rotor angular momentum.
    theta, theta_dot : scalar [rad], [rad/s]
        Gimbal angle and rate.
    psi_dot : scalar [rad/s]
        Vehicle rate about the input axis.

    Returns
    -------
    vector [N m]
        ``H_r (-theta_dot sin(theta), psi_dot cos(theta), -theta_dot cos(theta))``; the linearization is
        ``H_r psi_dot j`` (eq. 2.135).
    """
    H_r, theta = chk.finite("H_r", H_r), chk.finite("theta", theta)
    td, pd = chk.finite("theta_dot", theta_dot), chk.finite("psi_dot", psi_dot)
    zero = B.zeros_like_scalar(theta + td + pd)
    w = B.vector([zero, td + zero, pd + zero])
    h = B.vector([H_r * B.cos(theta) + zero, zero, -H_r * B.sin(theta) + zero])
    return B.cross(w, h)


def rate_gyro_gimbal_acceleration(
    theta: Any, theta_dot: Any, psi_dot: Any, H_r: Any, J: Any, c: Any, k: Any, *, small_angle: bool = True
) -> Any:
    """Gimbal angular acceleration of the rate gyro (eq. 2.136).

    ``J theta'' + c theta' + k theta = -H_r psi'`` (``small_angle=True``, eq. 2.136 with eq. 2.135), or with
    the gimbal-axis torque of eq. 2.134 kept exact, ``-H_r psi' cos(theta)`` (``small_angle=False``).

    Parameters
    ----------
    theta, theta_dot : scalar [rad], [rad/s]
    psi_dot : scalar [rad/s]
        Vehicle inertial rate about the input axis.
    H_r : scalar [kg m^2/s]
    J : scalar > 0 [kg m^2]
    c : scalar >= 0 [N m s/rad]
    k : scalar >= 0 [N m/rad]
    small_angle : bool
    """
    J = chk.positive("J", J, error=SpecificationError)
    c = chk.nonnegative("c", c, error=SpecificationError)
    k = chk.nonnegative("k", k, error=SpecificationError)
    theta, td = chk.finite("theta", theta), chk.finite("theta_dot", theta_dot)
    drive = chk.finite("H_r", H_r) * chk.finite("psi_dot", psi_dot)
    if not small_angle:
        drive = drive * B.cos(theta)
    return (-drive - c * td - k * theta) / J


def rate_gyro_steady_state(psi_dot: Any, H_r: Any, k: Any) -> Any:
    """Equilibrium gimbal angle of the rate gyro, ``theta_e = -H_r psi_dot / k`` [rad] (eq. 2.137)."""
    H_r, psi_dot = chk.finite("H_r", H_r), chk.finite("psi_dot", psi_dot)
    return -H_r * psi_dot / chk.positive("k", k, error=SpecificationError)


def rate_gyro_gain(H_r: Any, k: Any, K_theta: Any = 1.0) -> Any:
    """Rate-gyro gain constant ``K_rg = K_theta H_r / k`` [V/(rad/s)] (eq. 2.139).

    The sign of eq. 2.139 is as printed (magnitude); the gimbal deflects opposite to the rate (eq. 2.137).
    """
    K_theta, H_r = chk.finite("K_theta", K_theta), chk.finite("H_r", H_r)
    return K_theta * H_r / chk.positive("k", k, error=SpecificationError)


def rate_gyro_natural_frequency(J: Any, k: Any) -> Any:
    """Undamped natural frequency ``sqrt(k/J)`` [rad/s] of the gimbal (denominator of eq. 2.138)."""
    k = chk.positive("k", k, error=SpecificationError)
    return B.sqrt(k / chk.positive("J", J, error=SpecificationError))


def rate_gyro_damping_ratio(J: Any, c: Any, k: Any) -> Any:
    """Damping ratio ``c / (2 sqrt(k J))`` [-] of the gimbal (denominator of eq. 2.138)."""
    c = chk.nonnegative("c", c, error=SpecificationError)
    k = chk.positive("k", k, error=SpecificationError)
    return c / (2.0 * B.sqrt(k * chk.positive("J", J, error=SpecificationError)))


# -- rate-integrating (displacement) gyro ----------------------------------------------------------
def rate_integrating_gyro_gimbal_acceleration(theta_dot: Any, psi_dot: Any, H_r: Any, J: Any, c: Any) -> Any:
    """Gimbal acceleration without the spring: ``J theta'' + c theta' = -H_r psi'`` (eqs. 2.140-2.141)."""
    J = chk.positive("J", J, error=SpecificationError)
    c = chk.positive("c", c, error=SpecificationError)
    H_r, psi_dot = chk.finite("H_r", H_r), chk.finite("psi_dot", psi_dot)
    return (-H_r * psi_dot - c * chk.finite("theta_dot", theta_dot)) / J


def rate_integrating_gyro_steady_state(psi: Any, H_r: Any, c: Any) -> Any:
    """Equilibrium gimbal angle ``theta_e = -H_r psi / c`` [rad] for a vehicle displacement ``psi`` (eq. 2.142)."""
    H_r, psi = chk.finite("H_r", H_r), chk.finite("psi", psi)
    return -H_r * psi / chk.positive("c", c, error=SpecificationError)


def rate_integrating_gyro_gain(H_r: Any, c: Any, K_theta: Any = 1.0) -> Any:
    """Displacement-gyro gain ``K_rig = -K_theta H_r / c`` [V/rad] (eq. 2.144)."""
    K_theta, H_r = chk.finite("K_theta", K_theta), chk.finite("H_r", H_r)
    return -K_theta * H_r / chk.positive("c", c, error=SpecificationError)


def rate_integrating_gyro_time_constant(J: Any, c: Any) -> Any:
    """Time constant ``T = J / c`` [s] of the displacement gyro (after eq. 2.145)."""
    J = chk.positive("J", J, error=SpecificationError)
    return J / chk.positive("c", c, error=SpecificationError)


def rate_integrating_gyro_step_response(t: Any, psi_step: Any, H_r: Any, J: Any, c: Any) -> Any:
    """Gimbal angle after a step ``psi_step`` in vehicle attitude at ``t = 0`` [rad] (eq. 2.145).

    ``theta(t) = -(H_r psi_step / c) (1 - exp(-c t / J))``; eq. 2.145 is printed for a unit step.
    """
    t = chk.finite("t", t)
    if not B.is_symbolic(t) and np.any(t < 0.0):
        raise SpecificationError("rate_integrating_gyro_step_response: t must be >= 0")
    T = rate_integrating_gyro_time_constant(J, c)
    return rate_integrating_gyro_steady_state(psi_step, H_r, c) * (1.0 - B.exp(-t / T))


def _name(prefix: str, name: str) -> str:
    return f"{prefix}_{name}" if prefix else name


def _declare_gimbal(builder: Any, prefix: str, H_r: float, J: float, c: float, K_theta: float, noise: bool):
    theta = builder.state(_name(prefix, "theta"), "rad", "gimbal angle relative to the vehicle")
    theta_dot = builder.state(_name(prefix, "theta_dot"), "rad/s", "gimbal angular rate")
    pH = builder.parameter(_name(prefix, "H"), H_r, "kg*m^2/s", "rotor angular momentum H_r")
    pJ = builder.parameter(
        _name(prefix, "J"), J, "kg*m^2", "gimbal + rotor inertia about the gimbal axis", lower=0.0
    )
    pc = builder.parameter(_name(prefix, "c"), c, "N*m*s/rad", "gimbal viscous damping constant", lower=0.0)
    pK = builder.parameter(_name(prefix, "K"), K_theta, "V/rad", "pick-off (transducer) gain K_theta")
    e = pK * theta
    if noise:
        e = e + builder.noise(_name(prefix, "w"), "V", "pick-off voltage noise")
    return theta, theta_dot, pH, pJ, pc, pK, e


def add_rate_gyro(
    builder: Any,
    rate: Any,
    prefix: str = "rg",
    *,
    H_r: float = EXAMPLE_2_3["H_r"],
    J: float = EXAMPLE_2_3["J"],
    c: float = EXAMPLE_2_3["c"],
    k: float = EXAMPLE_2_3["k"],
    K_theta: float = EXAMPLE_2_3["K_theta"],
    small_angle: bool = True,
    noise: bool = True,
) -> Any:
    """Declare a rate gyro's gimbal dynamics (eq. 2.136) on a model builder, driven by ``rate``.

    Adds states ``{prefix}_theta`` [rad], ``{prefix}_theta_dot`` [rad/s]; parameters ``{prefix}_H``,
    ``{prefix}_J``, ``{prefix}_c``, ``{prefix}_k``, ``{prefix}_K`` (defaults: Example 2.3 in SI); the noise input
    ``{prefix}_w`` [V] (if ``noise``); and the output ``{prefix}_e = K theta + w`` [V].

    Parameters
    ----------
    builder : flightsym.model.ModelBuilder
    rate : CasADi expression [rad/s]
        Vehicle inertial rate about the gyro's input axis (a body-rate state, an input...).
    prefix : str
        Name prefix of everything declared (``""``: no prefix, e.g. ``theta``, ``e``).

    Returns
    -------
    casadi.SX
        The gimbal-angle state symbol.
    """
    for name, value in (("J", J), ("k", k)):
        chk.positive(f"{prefix} {name}", value, error=SpecificationError)
    chk.nonnegative(f"{prefix} c", c, error=SpecificationError)
    theta, theta_dot, pH, pJ, pc, pK, e = _declare_gimbal(builder, prefix, H_r, J, c, K_theta, noise)
    pk = builder.parameter(_name(prefix, "k"), k, "N*m/rad", "gimbal restraining spring stiffness", lower=0.0)
    builder.set_derivative(_name(prefix, "theta"), theta_dot)
    builder.set_derivative(
        _name(prefix, "theta_dot"),
        rate_gyro_gimbal_acceleration(theta, theta_dot, rate, pH, pJ, pc, pk, small_angle=small_angle),
    )
    builder.output(_name(prefix, "e"), e, "V", "rate-gyro pick-off voltage (eq. 2.138)")
    return theta


def add_rate_integrating_gyro(
    builder: Any,
    rate: Any,
    prefix: str = "rig",
    *,
    H_r: float = EXAMPLE_2_3["H_r"],
    J: float = EXAMPLE_2_3["J"],
    c: float = EXAMPLE_2_3["c"],
    K_theta: float = EXAMPLE_2_3["K_theta_rig"],
    noise: bool = True,
) -> Any:
    """Declare a rate-integrating gyro (eq. 2.140, no spring) on a model builder, driven by ``rate``.

    Same declarations as :func:`add_rate_gyro` without the spring parameter; output ``{prefix}_e`` [V].
    Returns the gimbal-angle state symbol.
    """
    chk.positive(f"{prefix} J", J, error=SpecificationError)
    chk.positive(f"{prefix} c", c, error=SpecificationError)
    theta, theta_dot, pH, pJ, pc, pK, e = _declare_gimbal(builder, prefix, H_r, J, c, K_theta, noise)
    builder.set_derivative(_name(prefix, "theta"), theta_dot)
    builder.set_derivative(
        _name(prefix, "theta_dot"), rate_integrating_gyro_gimbal_acceleration(theta_dot, rate, pH, pJ, pc)
    )
    builder.output(_name(prefix, "e"), e, "V", "rate-integrating-gyro pick-off voltage (eq. 2.141)")
    return theta


# -- two-degree-of-freedom gyro ----------------------------------------------------------------------
_AXES = ("wheel", "gimbal")


def _check_axes(axes: str) -> None:
    if axes not in _AXES:
        raise SpecificationError(f"axes must be one of {', '.join(_AXES)}, got {axes!r}")


def _gimbal_rates(omega_i: Any, omega_o: Any) -> Any:
    oi, oo = chk.finite("omega_i", omega_i), chk.finite("omega_o", omega_o)
    return B.vector([oi, oo, B.zeros_like_scalar(oi + oo)])


def two_dof_gyro_angular_velocity(Omega: Any, n: Any, omega_i: Any, omega_o: Any) -> Any:
    """Wheel inertial angular velocity ``n k + omega_i i + omega_o j + Omega`` [rad/s] (eq. 2.146)."""
    Omega = chk.vector3("Omega", Omega)
    n = chk.finite("n", n)
    oi, oo = chk.finite("omega_i", omega_i), chk.finite("omega_o", omega_o)
    x, y, z = B.components(Omega, 3)
    return B.vector([x + oi, y + oo, z + n])


def _wheel_inertia(Jxx: Any, Jzz: Any) -> Any:
    Jxx = chk.positive("Jxx", Jxx, error=SpecificationError)
    Jzz = chk.positive("Jzz", Jzz, error=SpecificationError)
    if not B.is_symbolic(Jxx, Jzz) and np.any(Jzz > 2.0 * Jxx * (1 + 1e-12)):
        raise SpecificationError(
            f"axisymmetric wheel needs Jzz <= 2 Jxx (triangle inequality), got {Jxx}, {Jzz}"
        )
    return rigidbody.inertia_tensor(Jxx, Jxx, Jzz)


def two_dof_gyro_angular_momentum(Jxx: Any, Jzz: Any, omega: Any) -> Any:
    """Wheel angular momentum ``h = J omega`` with ``J = diag(Jxx, Jxx, Jzz)`` [kg m^2/s] (eqs. 2.147-2.148).

    With ``omega`` from eq. 2.146 this equals ``n Jzz k + Jxx (omega_i i + omega_o j) + J Omega``.
    """
    return rigidbody.angular_momentum(_wheel_inertia(Jxx, Jzz), chk.vector3("omega", omega))


def two_dof_gyro_torque(
    Jxx: Any,
    Jzz: Any,
    n: Any,
    Omega: Any,
    Omega_rate: Any,
    omega_i: Any,
    omega_o: Any,
    omega_i_rate: Any = 0.0,
    omega_o_rate: Any = 0.0,
    *,
    axes: str = "wheel",
) -> Any:
    """Torque on the wheel of a two-degree-of-freedom gyro, ``M = dh/dt`` (eqs. 2.150-2.154).

    Built from the rigid-body blocks: ``h = J omega`` (:func:`flightsym.rigidbody.angular_momentum`) and
    ``M = J d(omega)/dt + omega_f x h`` with the spin rate ``n`` constant (eq. 2.151).

    Parameters
    ----------
    Jxx, Jzz : scalar > 0 [kg m^2]
        Transverse and polar moments of inertia of the wheel (eq. 2.148).
    n : scalar [rad/s]
        Spin rate relative to the inner gimbal.
    Omega, Omega_rate : vector [rad/s], [rad/s^2]
        Vehicle angular velocity and the time derivative of its components.
    omega_i, omega_o : scalar [rad/s]
        Inner- and outer-gimbal rates; ``omega_i_rate``, ``omega_o_rate`` their derivatives.
    axes : {"wheel", "gimbal"}
        ``"wheel"``: the transport rate is the wheel's own ``omega`` (eq. 2.150 as printed).  This is Euler's
        equation (eq. 2.16) and is exact when every component is taken in wheel-fixed axes; it reproduces
        eqs. 2.152-2.154 term by term.  ``"gimbal"``: components in the non-spinning gimbal axes, which turn
        at ``omega - n k``; then ``M_gimbal = M_wheel + n Jxx (omega_y, -omega_x, 0)`` and the gyroscopic
        term is ``Jzz n`` rather than ``(Jzz - Jxx) n``.

    Returns
    -------
    vector [N m]
        ``(M_x, M_y, M_z)`` resolved in the chosen axes.
    """
    _check_axes(axes)
    J = _wheel_inertia(Jxx, Jzz)
    omega = two_dof_gyro_angular_velocity(Omega, n, omega_i, omega_o)
    h = rigidbody.angular_momentum(J, omega)
    omega_rate = chk.vector3("Omega_rate", Omega_rate) + _gimbal_rates(omega_i_rate, omega_o_rate)
    transport = omega
    if axes == "gimbal":
        n = chk.finite("n", n)
        zero = B.zeros_like_scalar(n)
        transport = omega - B.vector([zero, zero, n])
    return B.matvec(J, omega_rate) + B.cross(transport, h)


def two_dof_gyro_torque_approx(
    Jxx: Any, Jzz: Any, n: Any, Omega: Any, omega_i: Any, omega_o: Any, *, axes: str = "wheel"
) -> Any:
    """Torque for a slow, steady vehicle rotation (eqs. 2.155-2.157).

    ``"wheel"`` (as printed): ``M ~ ((Jzz - Jxx) n (Omega_y + omega_o), (Jxx - Jzz) n (Omega_x + omega_i), 0)``;
    ``"gimbal"``: the same with ``Jzz`` in place of ``Jzz - Jxx`` (see :func:`two_dof_gyro_torque`) [N m].
    """
    _check_axes(axes)
    Jxx = chk.positive("Jxx", Jxx, error=SpecificationError)
    Jzz = chk.positive("Jzz", Jzz, error=SpecificationError)
    n = chk.finite("n", n)
    x, y, _ = B.components(chk.vector3("Omega", Omega), 3)
    oi, oo = chk.finite("omega_i", omega_i), chk.finite("omega_o", omega_o)
    gain = (Jzz - Jxx) * n if axes == "wheel" else Jzz * n
    return B.vector([gain * (y + oo), -gain * (x + oi), B.zeros_like_scalar(x + y + oi + oo + n)])


def two_dof_gyro_approximation_error(
    Jxx: Any,
    Jzz: Any,
    n: Any,
    Omega: Any,
    Omega_rate: Any,
    omega_i: Any,
    omega_o: Any,
    omega_i_rate: Any = 0.0,
    omega_o_rate: Any = 0.0,
    *,
    axes: str = "wheel",
) -> Any:
    """Terms neglected by eqs. 2.155-2.157: exact torque minus approximation [N m].

    For ``axes="wheel"`` these are ``Jxx (Omega_x' + omega_i') + (Jzz - Jxx) (Omega_y + omega_o) Omega_z``,
    ``Jxx (Omega_y' + omega_o') - (Jzz - Jxx) (Omega_x + omega_i) Omega_z`` and ``Jzz Omega_z'``; at constant
    rates the relative error of the transverse torques is exactly ``Omega_z / n``.
    """
    exact = two_dof_gyro_torque(
        Jxx, Jzz, n, Omega, Omega_rate, omega_i, omega_o, omega_i_rate, omega_o_rate, axes=axes
    )
    return exact - two_dof_gyro_torque_approx(Jxx, Jzz, n, Omega, omega_i, omega_o, axes=axes)


def vertical_gyro_angles(C_bh: Any) -> tuple[Any, Any]:
    """Roll and pitch indicated by a vertical gyro (artificial horizon), section 2.8.1.3.

    The spin axis stays along the local vertical; with the outer gimbal on the body roll axis and the inner
    gimbal on the pitch axis, the gimbal angles are the roll ``phi`` and pitch ``theta`` of the 3-2-1
    sequence, whatever the heading: with ``d = C_bh (0, 0, 1)`` the vertical in body axes,
    ``phi = atan2(d_y, d_z)``, ``theta = -asin(d_x)``.

    Parameters
    ----------
    C_bh : 3x3 (or (..., 3, 3))
        Rotation matrix from local-horizon (north-east-down) to body components.

    Returns
    -------
    (phi, theta) : scalars [rad]
    """
    try:
        rows = B.matrix_entries(chk.finite("C_bh", C_bh), 3, 3)
    except ValueError as exc:
        raise ShapeError(f"C_bh must be a 3x3 rotation matrix: {exc}") from None
    dx, dy, dz = rows[0][2], rows[1][2], rows[2][2]
    return B.arctan2(dy, dz), -B.arcsin(B.clip(dx, -1.0, 1.0))
