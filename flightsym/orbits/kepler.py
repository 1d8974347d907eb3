"""Kepler's equation and the anomalies of elliptic, parabolic and hyperbolic orbits (eqs. 2.94-2.100).

Definitions
-----------
* ``nu`` true anomaly [rad] (the chapter's ``theta``), measured from periapsis in the direction of motion.
* Ellipse (``0 <= e < 1``): eccentric anomaly ``E`` (eqs. 2.97, 2.99), mean anomaly ``M = n (t - tau)``,
  Kepler's equation ``E - e sin E = M`` (eq. 2.98), ``n = sqrt(mu / a^3)`` (eq. 2.96).
* Hyperbola (``e > 1``): hyperbolic anomaly ``F`` with ``tanh(F/2) = sqrt((e-1)/(e+1)) tan(nu/2)`` and the
  hyperbolic Kepler equation ``e sinh F - F = N``, ``N = n (t - tau)``, ``n = sqrt(mu / (-a)^3)``
  (Tewari's other cases, ref. [21] of the chapter).
* Parabola (``e = 1``): Barker's equation ``M_p = (D + D^3/3) / 2`` with ``D = tan(nu/2)`` and the parabolic
  mean anomaly ``M_p = sqrt(mu / p^3) (t - tau)``, obtained by integrating (eq. 2.94) with ``e = 1``.

Conversions keep the revolution count: an elliptic anomaly ``x + 2 pi k`` maps to the same ``k`` (the
half angles ``E/2`` and ``nu/2`` are kept in the same quadrant, as the chapter notes after eq. 2.99), so
``M`` grows monotonically with ``nu`` and time.  Hyperbolic true anomalies are taken modulo ``2 pi`` into
``(-pi, pi]`` and must lie strictly inside the asymptotes ``|nu| < acos(-1/e)``.

Everything here is numeric-only (numpy, vectorized over any broadcast shape): the Kepler solvers iterate and
the conversions unwrap revolutions; the closed-form :func:`perifocal_state_from_eccentric` (eq. 2.100) also
accepts CasADi expressions.

Solvers
-------
:func:`solve_kepler` and :func:`solve_kepler_hyperbolic` run Halley's method inside a bracket that is shrunk
every step; a step that leaves the bracket is replaced by bisection, so they converge for every input
(``e`` in ``[0, 1)`` resp. ``(1, inf)``, any real anomaly).  The residual is evaluated as
``(1 - e) E + e (E - sin E) - M`` (resp. ``(e - 1) sinh F + (sinh F - F) - N``) with series for the
differences at small angles, which keeps it accurate in the corner ``e -> 1``, ``M -> 0``.  The elliptic
starter is Markley's (Celest. Mech. Dyn. Astron. 63, 101-111, 1995).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym import _validate as chk
from flightsym.errors import ConvergenceError, OutOfRangeError
from flightsym.orbits.conics import _eccentricity

__all__ = [
    "solve_kepler",
    "solve_kepler_hyperbolic",
    "solve_barker",
    "eccentric_anomaly_from_true",
    "true_anomaly_from_eccentric",
    "mean_anomaly_from_eccentric",
    "mean_anomaly_from_true",
    "true_anomaly_from_mean",
    "hyperbolic_anomaly_from_true",
    "true_anomaly_from_hyperbolic",
    "hyperbolic_mean_anomaly_from_hyperbolic",
    "hyperbolic_mean_anomaly_from_true",
    "true_anomaly_from_hyperbolic_mean",
    "parabolic_mean_anomaly_from_true",
    "perifocal_state_from_eccentric",
    "time_since_periapsis",
]

_TWO_PI = 2.0 * math.pi
_EPS = np.finfo(float).eps


# --------------------------------------------------------------------------------------------------------
# accurate differences at small angles
# --------------------------------------------------------------------------------------------------------
def _x_minus_sin(x: np.ndarray) -> np.ndarray:
    """``x - sin x`` without cancellation for small ``|x|`` (Taylor series below 1, direct above)."""
    x = np.asarray(x, dtype=float)
    x2 = x * x
    # x^3/3! - x^5/5! + ... ; 10 terms reach 1/23! ~ 4e-23 relative at |x| = 1
    series = np.zeros_like(x)
    for k in range(10, 0, -1):
        series = 1.0 / math.factorial(2 * k + 1) - x2 * series
    series = x * x2 * series
    return np.where(np.abs(x) < 1.0, series, x - np.sin(x))


def _sinh_minus_x(x: np.ndarray) -> np.ndarray:
    """``sinh x - x`` without cancellation for small ``|x|``."""
    x = np.asarray(x, dtype=float)
    x2 = x * x
    series = np.zeros_like(x)
    for k in range(10, 0, -1):
        series = 1.0 / math.factorial(2 * k + 1) + x2 * series
    series = x * x2 * series
    with np.errstate(over="ignore"):
        direct = np.sinh(x) - x
    return np.where(np.abs(x) < 1.0, series, direct)


# --------------------------------------------------------------------------------------------------------
# bracketed Halley iteration
# --------------------------------------------------------------------------------------------------------
def _bracketed_halley(
    fun: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]],
    x0: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    *,
    what: str,
    max_iter: int = 100,
) -> np.ndarray:
    """Root of an increasing function ``fun`` with ``f(lo) <= 0 <= f(hi)``, elementwise.

    ``fun(x)`` returns ``(f, f', f'', f_scale)`` where ``f_scale`` bounds the magnitude of the terms summed
    in ``f`` (so ``eps f_scale`` is its rounding noise).  Each step shrinks the bracket with the sign of ``f``
    and takes a Halley step (a Newton step where the Halley correction is large), written as
    ``t / (1 - t f'' / (2 f'))`` with ``t = f / f'`` so that huge ``f`` cannot overflow.  As in the classic
    safeguarded Newton method, the step is replaced by bisection when it leaves the bracket, is not finite,
    or is not at least twice as small as the previous step (slow progress, e.g. from far out on an
    exponential).  A non-finite ``f`` is treated as lying beyond the root.  Stops when the step or the
    bracket is below a few ulps of ``x`` or ``|f|`` is at its rounding-noise level.
    """
    lo = np.array(lo, dtype=float)
    hi = np.array(hi, dtype=float)
    x = np.clip(np.array(x0, dtype=float), lo, hi)
    prev_step = np.abs(hi - lo)
    done = np.zeros(x.shape, dtype=bool)
    for _ in range(max_iter):
        with np.errstate(all="ignore"):
            f, d1, d2, f_scale = fun(x)
            lo = np.where(f < 0, x, lo)
            # a non-finite f (overflow of cosh/sinh far out) lies beyond the root of an increasing function
            hi = np.where((f > 0) | ~np.isfinite(f), x, hi)
            t = f / d1
            c = 0.5 * t * d2 / d1
            step = np.where(np.abs(c) < 0.5, t / (1.0 - c), t)
            cand = x - step
        ok = np.isfinite(cand) & (cand >= lo) & (cand <= hi) & (np.abs(step) <= 0.5 * prev_step)
        x_new = np.where(ok, cand, 0.5 * (lo + hi))
        tol = 4.0 * _EPS * np.maximum(np.abs(x_new), np.finfo(float).tiny)
        noise = np.isfinite(f) & (np.abs(f) <= 4.0 * _EPS * f_scale)
        finished = np.isfinite(f) & ((f == 0) | noise | (np.abs(x_new - x) <= tol) | (hi - lo <= tol))
        # converged points stay frozen; a root hit exactly (f == 0) is kept as is
        keep = done | (f == 0)
        prev_step = np.where(keep, prev_step, np.abs(x_new - x))
        x = np.where(keep, x, x_new)
        done = done | finished
        if np.all(done):
            return x
    bad = np.argwhere(~done)
    where = f" at batch index {tuple(int(k) for k in bad[0])}" if x.ndim else ""
    raise ConvergenceError(
        f"{what}: no convergence in {max_iter} iterations at {bad.shape[0]} point(s){where}"
    )


def _wrap(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split ``x = x_r + 2 pi k`` with ``x_r`` in ``[-pi, pi]`` and integer ``k``."""
    k = np.round(x / _TWO_PI)
    return x - _TWO_PI * k, k


# --------------------------------------------------------------------------------------------------------
# elliptic
# --------------------------------------------------------------------------------------------------------
def _markley_starter(M: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Markley's (1995) cubic starter for ``0 <= M <= pi`` (accurate to ~1e-3 rad or better everywhere)."""
    pi = math.pi
    alpha = (3.0 * pi * pi + 1.6 * pi * (pi - M) / (1.0 + e)) / (pi * pi - 6.0)
    d = 3.0 * (1.0 - e) + alpha * e
    q = 2.0 * alpha * d * (1.0 - e) - M * M
    r = 3.0 * alpha * d * (d - 1.0 + e) * M + M * M * M
    w = np.cbrt(np.abs(r) + np.sqrt(q * q * q + r * r)) ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        E1 = (2.0 * r * w / (w * w + w * q + q * q) + M) / d
    return np.where(np.isfinite(E1), E1, M)


def solve_kepler(M: Any, e: Any) -> np.ndarray:
    """Eccentric anomaly ``E`` solving Kepler's equation ``E - e sin E = M`` (eq. 2.98).

    Converges for every ``e`` in ``[0, 1)`` and every real ``M``; the result keeps the revolution count of
    ``M`` (``M + 2 pi k -> E + 2 pi k``) and is odd in ``M``.  Numeric-only (iterative).

    Parameters
    ----------
    M : float or array_like
        Mean anomaly [rad], any real value.
    e : float or array_like
        Eccentricity in ``[0, 1)``; broadcast against ``M``.

    Returns
    -------
    E : ndarray
        Eccentric anomaly [rad], same broadcast shape, with ``|E - e sin E - M|`` at the level of rounding of
        ``M`` (about ``1e-15 max(1, |M|)``).
    """
    M = chk.numeric("M", M)
    e = _eccentricity("e", chk.numeric("e", e), below_one=True)
    M, e = np.broadcast_arrays(M, e)
    Mr, k = _wrap(M)
    s = np.where(Mr < 0, -1.0, 1.0)
    Ma = np.abs(Mr)  # solve on [0, pi], odd symmetry

    def fun(E):
        f = (1.0 - e) * E + e * _x_minus_sin(E) - Ma
        return f, 1.0 - e * np.cos(E), e * np.sin(E), Ma

    lo = Ma
    hi = np.minimum(Ma + e, math.pi)
    E = _bracketed_halley(fun, _markley_starter(Ma, e), lo, hi, what="solve_kepler")
    return s * E + _TWO_PI * k


def eccentric_anomaly_from_true(nu: Any, e: Any) -> np.ndarray:
    """Eccentric anomaly from true anomaly, ``tan(E/2) = sqrt((1-e)/(1+e)) tan(nu/2)`` (eq. 2.99).

    ``E/2`` is kept in the quadrant of ``nu/2`` and revolutions are preserved (``nu + 2 pi k -> E + 2 pi k``).
    ``e`` in ``[0, 1)``.
    """
    nu = chk.numeric("nu", nu)
    e = _eccentricity("e", chk.numeric("e", e), below_one=True)
    nr, k = _wrap(nu)
    half = np.arctan2(np.sqrt(1.0 - e) * np.sin(0.5 * nr), np.sqrt(1.0 + e) * np.cos(0.5 * nr))
    return 2.0 * half + _TWO_PI * k


def true_anomaly_from_eccentric(E: Any, e: Any) -> np.ndarray:
    """True anomaly from eccentric anomaly, the inverse of (eq. 2.99), revolutions preserved."""
    E = chk.numeric("E", E)
    e = _eccentricity("e", chk.numeric("e", e), below_one=True)
    Er, k = _wrap(E)
    half = np.arctan2(np.sqrt(1.0 + e) * np.sin(0.5 * Er), np.sqrt(1.0 - e) * np.cos(0.5 * Er))
    return 2.0 * half + _TWO_PI * k


def mean_anomaly_from_eccentric(E: Any, e: Any) -> np.ndarray:
    """Mean anomaly ``M = E - e sin E`` (eq. 2.98), accurate near ``e -> 1`` at small ``E``."""
    E = chk.numeric("E", E)
    e = _eccentricity("e", chk.numeric("e", e), below_one=True)
    Er, k = _wrap(E)
    return (1.0 - e) * Er + e * _x_minus_sin(Er) + _TWO_PI * k


def mean_anomaly_from_true(nu: Any, e: Any) -> np.ndarray:
    """Mean anomaly from true anomaly (eqs. 2.99 then 2.98), ``e`` in ``[0, 1)``."""
    return mean_anomaly_from_eccentric(eccentric_anomaly_from_true(nu, e), e)


def true_anomaly_from_mean(M: Any, e: Any) -> np.ndarray:
    """True anomaly from mean anomaly (eq. 2.98 solved by :func:`solve_kepler`, then eq. 2.99)."""
    return true_anomaly_from_eccentric(solve_kepler(M, e), e)


def perifocal_state_from_eccentric(E: Any, a: Any, e: Any, mu: Any) -> tuple[Any, Any]:
    """Perifocal position and velocity of an ellipse from the eccentric anomaly (eq. 2.100).

    ``r = a (cos E - e) i_e + sqrt(a p) sin E i_p``,
    ``v = -(sqrt(mu a)/r) sin E i_e + (sqrt(mu p)/r) cos E i_p``, with ``p = a (1 - e^2)`` and
    ``r = a (1 - e cos E)``.  Works on numpy and CasADi.

    Parameters
    ----------
    E : float or array_like, or casadi
        Eccentric anomaly [rad].
    a : float or array_like, or casadi
        Semimajor axis [L], > 0.
    e : float or array_like, or casadi
        Eccentricity in ``[0, 1)``.
    mu : float or array_like, or casadi
        Gravitational parameter [L^3/T^2], > 0.

    Returns
    -------
    r_pf, v_pf : ndarray, shape (..., 3), or casadi 3x1
        Position [L] and velocity [L/T] in perifocal components ``(e, p, h)``.
    """
    E = chk.finite("E", E)
    a = chk.positive("a (semimajor axis of an ellipse)", a)
    e = _eccentricity("e", e, below_one=True)
    mu = chk.positive("mu", mu)
    p = a * (1.0 - e) * (1.0 + e)
    cE, sE = B.cos(E), B.sin(E)
    r = a * (1.0 - e * cE)
    zero = 0.0 * r
    r_pf = B.vector([a * (cE - e), B.sqrt(a * p) * sE, zero])
    v_pf = B.vector([-B.sqrt(mu * a) / r * sE, B.sqrt(mu * p) / r * cE, zero])
    return r_pf, v_pf


# --------------------------------------------------------------------------------------------------------
# hyperbolic
# --------------------------------------------------------------------------------------------------------
def solve_kepler_hyperbolic(N: Any, e: Any) -> np.ndarray:
    """Hyperbolic anomaly ``F`` solving ``e sinh F - F = N`` for ``e > 1`` and any real ``N``.

    Bracket for ``N >= 0``: ``asinh((N + asinh(N/e))/e) <= F <= asinh(N/(e-1))`` (from ``sinh F >= F``); the
    starter is the root of the cubic model ``(e-1) F + e F^3/6 = N`` for small anomalies, else the lower
    bound.  Odd in ``N``.  Numeric-only.

    Parameters
    ----------
    N : float or array_like
        Hyperbolic mean anomaly ``n (t - tau)`` [rad].
    e : float or array_like
        Eccentricity, > 1.

    Returns
    -------
    F : ndarray
        Hyperbolic anomaly [rad].
    """
    N = chk.numeric("N", N)
    e = _eccentricity("e", chk.numeric("e", e), above_one=True)
    N, e = np.broadcast_arrays(N, e)
    s = np.where(N < 0, -1.0, 1.0)
    Na = np.abs(N)
    em1 = e - 1.0

    def fun(F):
        with np.errstate(over="ignore"):
            sh, ch = np.sinh(F), np.cosh(F)
        f = em1 * sh + _sinh_minus_x(F) - Na
        return f, e * ch - 1.0, e * sh, Na

    lo = np.arcsinh((Na + np.arcsinh(Na / e)) / e)
    hi = np.arcsinh(Na / em1)
    # cubic model root: F^3 + 3 P F - 2 Q = 0 with P = 2 (e-1)/e, Q = 3 N / e  ->  F = 2 sqrt(P) sinh(asinh(Q/P^1.5)/3)
    P = 2.0 * em1 / e
    Q = 3.0 * Na / e
    with np.errstate(over="ignore"):
        cubic = 2.0 * np.sqrt(P) * np.sinh(np.arcsinh(Q / P**1.5) / 3.0)
    x0 = np.where(cubic < 1.0, cubic, lo)
    F = _bracketed_halley(fun, x0, lo, hi, what="solve_kepler_hyperbolic")
    return s * F


def _asymptote_check(nu_r: np.ndarray, e: np.ndarray) -> None:
    bad = 1.0 + e * np.cos(nu_r) <= 0
    if np.any(bad):
        raise OutOfRangeError(
            "nu must lie strictly inside the asymptotes of the hyperbola, |nu| < acos(-1/e); "
            f"got nu (mod 2 pi) = {chk.show(nu_r[bad])}"
        )


def hyperbolic_anomaly_from_true(nu: Any, e: Any) -> np.ndarray:
    """Hyperbolic anomaly ``F = 2 atanh(sqrt((e-1)/(e+1)) tan(nu/2))``; ``nu`` taken mod ``2 pi``, ``e > 1``."""
    nu = chk.numeric("nu", nu)
    e = _eccentricity("e", chk.numeric("e", e), above_one=True)
    nr, _ = _wrap(nu)
    nr, e = np.broadcast_arrays(nr, e)
    _asymptote_check(nr, e)
    return 2.0 * np.arctanh(np.sqrt((e - 1.0) / (e + 1.0)) * np.tan(0.5 * nr))


def true_anomaly_from_hyperbolic(F: Any, e: Any) -> np.ndarray:
    """True anomaly ``nu = 2 atan(sqrt((e+1)/(e-1)) tanh(F/2))`` in ``(-acos(-1/e), acos(-1/e))``."""
    F = chk.numeric("F", F)
    e = _eccentricity("e", chk.numeric("e", e), above_one=True)
    return 2.0 * np.arctan2(np.sqrt(e + 1.0) * np.tanh(0.5 * F), np.sqrt(e - 1.0))


def hyperbolic_mean_anomaly_from_hyperbolic(F: Any, e: Any) -> np.ndarray:
    """Hyperbolic mean anomaly ``N = e sinh F - F``, accurate near ``e -> 1`` at small ``F``."""
    F = chk.numeric("F", F)
    e = _eccentricity("e", chk.numeric("e", e), above_one=True)
    return (e - 1.0) * np.sinh(F) + _sinh_minus_x(F)


def hyperbolic_mean_anomaly_from_true(nu: Any, e: Any) -> np.ndarray:
    """Hyperbolic mean anomaly from true anomaly (``e > 1``)."""
    return hyperbolic_mean_anomaly_from_hyperbolic(hyperbolic_anomaly_from_true(nu, e), e)


def true_anomaly_from_hyperbolic_mean(N: Any, e: Any) -> np.ndarray:
    """True anomaly from hyperbolic mean anomaly (:func:`solve_kepler_hyperbolic`, then the half-angle map)."""
    return true_anomaly_from_hyperbolic(solve_kepler_hyperbolic(N, e), e)


# --------------------------------------------------------------------------------------------------------
# parabolic
# --------------------------------------------------------------------------------------------------------
def parabolic_mean_anomaly_from_true(nu: Any) -> np.ndarray:
    """Barker's equation ``M_p = (D + D^3/3)/2``, ``D = tan(nu/2)``; ``nu`` taken mod ``2 pi``, ``|nu| < pi``."""
    nu = chk.numeric("nu", nu)
    nr, _ = _wrap(nu)
    _asymptote_check(nr, np.ones_like(nr))
    D = np.tan(0.5 * nr)
    return 0.5 * (D + D * D * D / 3.0)


def solve_barker(M_p: Any) -> np.ndarray:
    """True anomaly of a parabola from Barker's equation, in closed form.

    ``D^3 + 3 D - 6 M_p = 0`` has the single real root ``D = 2 sinh(asinh(3 M_p) / 3)`` (substitute
    ``D = 2 sinh(s)`` and use ``sinh 3s = 3 sinh s + 4 sinh^3 s``); then ``nu = 2 atan D``.  This form has no
    cancellation for small or negative ``M_p``.

    Parameters
    ----------
    M_p : float or array_like
        Parabolic mean anomaly ``sqrt(mu / p^3) (t - tau)`` [rad].

    Returns
    -------
    nu : ndarray
        True anomaly [rad] in ``(-pi, pi)``.
    """
    M_p = chk.numeric("M_p", M_p)
    D = 2.0 * np.sinh(np.arcsinh(3.0 * M_p) / 3.0)
    return 2.0 * np.arctan(D)


# --------------------------------------------------------------------------------------------------------
# time of flight, all conics
# --------------------------------------------------------------------------------------------------------
def time_since_periapsis(nu: Any, p: Any, e: Any, mu: Any) -> np.ndarray:
    """Signed time since periapsis passage ``t - tau`` [T] at true anomaly ``nu`` for any conic.

    * ellipse (``e < 1``): ``M / n`` with (eqs. 2.96-2.99); revolutions of ``nu`` add whole periods;
    * parabola (``e == 1`` exactly): Barker's equation, ``M_p sqrt(p^3 / mu)``;
    * hyperbola (``e > 1``): ``N / n`` with ``n = sqrt(mu / (-a)^3)``.

    Negative before periapsis (``nu`` in ``(-pi, 0)`` modulo ``2 pi``).  The elliptic and hyperbolic forms use
    ``1 - e^2 = (1 - e)(1 + e)`` and the cancellation-free anomaly differences, so they stay accurate as
    ``e -> 1`` and join the parabolic value continuously.

    Parameters
    ----------
    nu : float or array_like
        True anomaly [rad].
    p : float or array_like
        Parameter (semi-latus rectum) [L], > 0.
    e : float or array_like
        Eccentricity, >= 0.
    mu : float or array_like
        Gravitational parameter [L^3/T^2], > 0.
    """
    nu = chk.numeric("nu", nu)
    p = chk.positive("p", chk.numeric("p", p))
    e = _eccentricity("e", chk.numeric("e", e))
    mu = chk.positive("mu", chk.numeric("mu", mu))
    nu, p, e, mu = np.broadcast_arrays(nu, p, e, mu)
    out = np.empty(nu.shape, dtype=float)
    ell, par, hyp = e < 1.0, e == 1.0, e > 1.0
    if np.any(ell):
        ee, pp = e[ell], p[ell]
        a = pp / ((1.0 - ee) * (1.0 + ee))
        out[ell] = mean_anomaly_from_true(nu[ell], ee) * np.sqrt(a**3 / mu[ell])
    if np.any(par):
        out[par] = parabolic_mean_anomaly_from_true(nu[par]) * np.sqrt(p[par] ** 3 / mu[par])
    if np.any(hyp):
        ee, pp = e[hyp], p[hyp]
        minus_a = pp / ((ee - 1.0) * (ee + 1.0))
        out[hyp] = hyperbolic_mean_anomaly_from_true(nu[hyp], ee) * np.sqrt(minus_a**3 / mu[hyp])
    return out
