"""Voltage transducers and their nonlinearities (reference chapter section 2.8, eq. 2.133).

A sensor converts a motion variable ``y`` (displacement, rate, acceleration in any consistent unit) into a
voltage ``e_y = a y + b`` (eq. 2.133) with calibration constants ``a`` [V per unit of y] and ``b`` [V].  The
relation holds on the *linear range* ``y_a <= y <= y_b``; outside it the chapter names three nonlinearities,
modelled here as output maps:

* saturation: the reading is clipped to the range;
* dead zone: no reading for ``|y| <= d``, then ``y -+ d``;
* hysteresis: the reading depends on the input history.  It is modelled honestly, with a state: the
  *play* (backlash) operator, whose output ``z`` follows the input only once the input has moved a full
  half-width ``r`` from it, ``z_k = min(max(z_{k-1}, y_k - r), y_k + r)``.  The continuous-time form is the
  rate-independent Duhem-type equation ``dz/dt = dy/dt`` while the input pushes on an edge of the play band
  and ``0`` inside it (:func:`backlash_rate`, optionally with a Lipschitz smoothing of the switch), which
  :func:`add_backlash` declares as a model state.

All maps work on numpy arrays (vectorized) and CasADi expressions (via :mod:`flightsym._backend`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym import _validate as chk
from flightsym.errors import OutOfRangeError, ShapeError, SpecificationError

__all__ = [
    "Calibration",
    "transducer_voltage",
    "transducer_reading",
    "calibrate_transducer",
    "in_linear_range",
    "check_linear_range",
    "saturation",
    "dead_zone",
    "play_operator_step",
    "play_operator",
    "backlash_rate",
    "add_backlash",
]


@dataclass(frozen=True)
class Calibration:
    """Least-squares calibration of a linear transducer ``e = a y + b`` (eq. 2.133).

    Attributes
    ----------
    a : float
        Gain [V per unit of the measured variable].
    b : float
        Offset [V].
    rms_residual : float
        Root-mean-square of the calibration residual [V].
    y_range : tuple of float
        Smallest and largest calibration input: the demonstrated linear range.
    """

    a: float
    b: float
    rms_residual: float
    y_range: tuple[float, float]

    def voltage(self, y: Any) -> Any:
        """Voltage for the motion variable ``y`` (eq. 2.133)."""
        return transducer_voltage(y, self.a, self.b)

    def reading(self, e: Any) -> Any:
        """Motion variable inferred from the voltage ``e`` (inverse of eq. 2.133)."""
        return transducer_reading(e, self.a, self.b)


def transducer_voltage(y: Any, a: Any, b: Any = 0.0) -> Any:
    """Transducer output voltage ``e_y = a y + b`` (eq. 2.133).

    Parameters
    ----------
    y : scalar or array [unit of y]
        Measured motion variable.
    a : scalar [V/unit of y]
        Calibration gain.
    b : scalar [V]
        Calibration offset.
    """
    return chk.finite("a", a) * chk.finite("y", y) + chk.finite("b", b)


def transducer_reading(e: Any, a: Any, b: Any = 0.0) -> Any:
    """Invert eq. 2.133: the motion variable ``y = (e - b)/a`` indicated by the voltage ``e`` [V]."""
    a = chk.finite("a", a)
    if not B.is_symbolic(a) and np.any(a == 0.0):
        raise SpecificationError("transducer gain a must be non-zero to invert eq. 2.133")
    return (chk.finite("e", e) - chk.finite("b", b)) / a


def calibrate_transducer(y: Any, e: Any) -> Calibration:
    """Fit ``e = a y + b`` (eq. 2.133) to calibration samples by least squares.

    Parameters
    ----------
    y : array (N,) [unit of y]
        Reference values of the motion variable (at least two distinct ones).
    e : array (N,) [V]
        Measured voltages.
    """
    ys = chk.finite("y", y)
    es = chk.finite("e", e)
    if ys.ndim != 1 or es.shape != ys.shape:
        raise ShapeError(
            f"calibration samples y and e must be 1-D of equal length, got {ys.shape} and {es.shape}"
        )
    if ys.size < 2 or np.ptp(ys) == 0.0:
        raise SpecificationError("calibration needs at least two distinct values of y")
    A = np.column_stack([ys, np.ones_like(ys)])
    (a, b), *_ = np.linalg.lstsq(A, es, rcond=None)
    resid = es - (a * ys + b)
    return Calibration(
        float(a), float(b), float(np.sqrt(np.mean(resid**2))), (float(ys.min()), float(ys.max()))
    )


def in_linear_range(y: Any, y_a: Any, y_b: Any) -> Any:
    """Whether ``y_a <= y <= y_b``, the linear range of eq. 2.133 (boolean array or CasADi 0/1)."""
    y = chk.finite("y", y)
    return B.logical_and(y >= chk.finite("y_a", y_a), y <= chk.finite("y_b", y_b))


def check_linear_range(y: Any, y_a: float, y_b: float, *, name: str = "y") -> np.ndarray:
    """Return numeric ``y`` if it lies within the linear range, else raise :class:`OutOfRangeError`."""
    arr = chk.finite(name, y)
    if B.is_symbolic(arr):
        raise ShapeError(f"{name}: check_linear_range needs numbers; use in_linear_range for expressions")
    if y_a >= y_b:
        raise SpecificationError(f"linear range of {name} needs y_a < y_b, got [{y_a}, {y_b}]")
    bad = (arr < y_a) | (arr > y_b)
    if np.any(bad):
        worst = arr[bad].ravel()[0]
        raise OutOfRangeError(f"{name} = {worst} lies outside the sensor's linear range [{y_a}, {y_b}]")
    return arr


def saturation(y: Any, lower: Any, upper: Any) -> Any:
    """Saturated reading ``min(max(y, lower), upper)`` [unit of y]."""
    lo, hi = chk.finite("lower", lower), chk.finite("upper", upper)
    if not B.is_symbolic(lo, hi) and np.any(lo > hi):
        raise SpecificationError(f"saturation needs lower <= upper, got {lower} > {upper}")
    return B.clip(chk.finite("y", y), lo, hi)


def dead_zone(y: Any, width: Any) -> Any:
    """Dead-zone reading: ``0`` for ``|y| <= d``, else ``y - d sign(y)`` [unit of y].

    Parameters
    ----------
    y : scalar or array [unit of y]
    width : scalar >= 0 [unit of y]
        Half-width ``d`` of the dead band.
    """
    d = chk.nonnegative("dead-zone width", width, error=SpecificationError)
    y = chk.finite("y", y)
    return B.fmax(y - d, 0.0 * y) + B.fmin(y + d, 0.0 * y)


def play_operator_step(z_prev: Any, y: Any, half_width: Any) -> Any:
    """One update of the play (backlash) hysteresis operator: ``min(max(z_prev, y - r), y + r)``.

    Parameters
    ----------
    z_prev : scalar or array [unit of y]
        Previous output (the hysteresis state).
    y : scalar or array [unit of y]
        Current input.
    half_width : scalar >= 0 [unit of y]
        Half-width ``r`` of the play band; the loop is ``2 r`` wide.
    """
    r = chk.nonnegative("half_width", half_width, error=SpecificationError)
    y = chk.finite("y", y)
    return B.clip(chk.finite("z_prev", z_prev), y - r, y + r)


def play_operator(y: Any, half_width: float, z0: Any = None) -> np.ndarray:
    """Play-operator response to an input history sampled along axis 0 (numpy only).

    Parameters
    ----------
    y : array (N, ...) [unit of y]
        Input samples, time along the first axis.
    half_width : float >= 0 [unit of y]
    z0 : scalar or array (...), optional
        State before the first sample; default ``y[0]`` (a relaxed start).

    Returns
    -------
    array (N, ...)
        Output samples; exact for piecewise-monotone inputs between samples.
    """
    ys = chk.finite("y", y)
    if B.is_symbolic(ys) or ys.ndim == 0 or ys.shape[0] == 0:
        raise ShapeError("play_operator needs a numeric input history of shape (N, ...) with N >= 1")
    z = ys[0] if z0 is None else np.broadcast_to(chk.finite("z0", z0), ys.shape[1:]).astype(float)
    out = np.empty_like(ys)
    for k in range(ys.shape[0]):
        z = play_operator_step(z, ys[k], half_width)
        out[k] = z
    return out


def backlash_rate(z: Any, y: Any, y_rate: Any, half_width: Any, smoothing: Any = 0.0) -> Any:
    """Rate of the continuous-time play operator, a rate-independent Duhem-type model.

    Duhem form ``dz/dt = g_up(y, z) max(dy/dt, 0) + g_down(y, z) min(dy/dt, 0)``.  With ``smoothing = 0`` the
    gains are switches: 1 while the input pushes on an edge of the band (``z <= y - r`` going up,
    ``z >= y + r`` going down), else 0, and the solution is exactly the play operator applied to ``y(t)``.
    That right-hand side is discontinuous, which adaptive integrators resolve only by chattering; a
    ``smoothing`` width ``eps > 0`` ramps each gain linearly from 1 at the edge to 0 at ``eps`` inside the
    band, ``g_up = clip(1 + (y - r - z)/eps, 0, 1)``.  The right-hand side is then Lipschitz and the output
    stays within ``eps`` of the exact play operator.

    Parameters
    ----------
    z : scalar [unit of y]
        Hysteresis state (the output).
    y, y_rate : scalar [unit of y], [unit of y/s]
        Input and its time derivative.
    half_width : scalar >= 0 [unit of y]
    smoothing : scalar >= 0 [unit of y]
    """
    r = chk.nonnegative("half_width", half_width, error=SpecificationError)
    eps = chk.nonnegative("smoothing", smoothing, error=SpecificationError)
    z, y, yd = chk.finite("z", z), chk.finite("y", y), chk.finite("y_rate", y_rate)
    zero = 0.0 * yd
    if not B.is_symbolic(eps) and np.all(eps == 0.0):
        g_up = B.if_else(z <= y - r, 1.0 + zero, zero)
        g_down = B.if_else(z >= y + r, 1.0 + zero, zero)
    else:
        g_up = B.clip(1.0 + (y - r - z) / eps, 0.0, 1.0)
        g_down = B.clip(1.0 + (z - y - r) / eps, 0.0, 1.0)
    return g_up * B.fmax(yd, zero) + g_down * B.fmin(yd, zero)


def add_backlash(
    builder: Any,
    name: str,
    y: Any,
    y_rate: Any,
    half_width: float,
    unit: str = "1",
    *,
    smoothing: float | None = None,
) -> Any:
    """Declare a backlash-hysteresis sensor on a model builder and return its output symbol.

    Adds state ``{name}_state`` (the hysteretic reading) with the Duhem-type equation of
    :func:`backlash_rate`, parameters ``{name}_play`` (the half-width ``half_width``) and ``{name}_eps`` (the
    smoothing width, default ``half_width / 100``), and output ``name``.

    Parameters
    ----------
    builder : flightsym.model.ModelBuilder
    name : str
        Name of the new output (the state is ``{name}_state``).
    y, y_rate : CasADi expressions
        The measured signal and its time derivative, in the builder's symbols.
    half_width : float > 0 [unit]
    unit : str
    smoothing : float > 0, optional [unit]
    """
    chk.positive(f"{name}_play", half_width, error=SpecificationError)
    eps = half_width / 100.0 if smoothing is None else smoothing
    chk.positive(f"{name}_eps", eps, error=SpecificationError)
    z = builder.state(f"{name}_state", unit, "backlash (play-operator) hysteretic reading")
    r = builder.parameter(f"{name}_play", half_width, unit, "half-width of the backlash band", lower=0.0)
    e = builder.parameter(f"{name}_eps", eps, unit, "smoothing width of the Duhem backlash model", lower=0.0)
    builder.set_derivative(f"{name}_state", backlash_rate(z, y, y_rate, r, e))
    builder.output(name, z, unit, "hysteretic sensor reading (play operator)")
    return z
