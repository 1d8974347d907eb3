"""Universal-variable two-body propagation for every conic, with Stumpff functions.

The solution of (eq. 2.76) from ``(r0, v0)`` over a time ``dt`` is written with the universal anomaly ``chi``
[sqrt(L)], ``alpha = 1/a = 2/r0 - v0^2/mu`` [1/L] and ``psi = alpha chi^2``.  With the Stumpff functions
``C(psi) = (1 - cos sqrt(psi)) / psi`` and ``S(psi) = (sqrt(psi) - sin sqrt(psi)) / sqrt(psi)^3`` (and their
hyperbolic continuations for ``psi < 0``) define Battin's universal functions

``U0 = 1 - psi C``, ``U1 = chi (1 - psi S)``, ``U2 = chi^2 C``, ``U3 = chi^3 S``.

The universal Kepler equation is ``sqrt(mu) dt = r0 U1 + sigma0 U2 + U3`` with ``sigma0 = r0 . v0 / sqrt(mu)``;
its derivative with respect to ``chi`` is the radius ``r = r0 U0 + sigma0 U1 + U2 > 0``, so it has exactly one
root.  The Lagrange coefficients then give the state (``r = f r0 + g v0``, ``v = f_dot r0 + g_dot v0``):

``f = 1 - U2/r0``, ``g = (r0 U1 + sigma0 U2)/sqrt(mu)``, ``f_dot = -sqrt(mu) U1/(r r0)``, ``g_dot = 1 - U2/r``.

The formulas are the standard ones (e.g. Battin, *An Introduction to the Mathematics and Methods of
Astrodynamics*, AIAA 1999, ch. 4); the code is our own.  Numeric-only: the root is found iteratively.

Robustness
----------
* The Stumpff functions use their Taylor series for ``|psi| < 1`` (no cancellation as ``psi -> 0``, which is
  the parabolic limit and the start of every propagation) and half-angle forms
  ``1 - cos x = 2 sin^2(x/2)`` otherwise.
* For ellipses ``dt`` is first reduced modulo the period, so ``|psi| <= pi^2`` and long propagations lose no
  accuracy.
* The root is bracketed by doubling and refined with the bracketed Halley iteration shared with the Kepler
  solvers; the result is the same for near-parabolic ellipses and hyperbolas as for a parabola.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flightsym import _validate as chk
from flightsym.errors import ConvergenceError
from flightsym.orbits.kepler import _bracketed_halley

__all__ = ["stumpff_c", "stumpff_s", "propagate"]

_N_SERIES = 12


def stumpff_c(psi: Any) -> np.ndarray:
    """Stumpff function ``C(psi) = (1 - cos sqrt(psi)) / psi``; ``(cosh sqrt(-psi) - 1)/(-psi)`` for ``psi < 0``.

    ``C(0) = 1/2``; series ``sum_k (-psi)^k / (2k + 2)!`` for ``|psi| < 1``, ``2 sin^2(x/2) / psi`` beyond.
    """
    return _stumpff_c(chk.numeric("psi", psi))


def stumpff_s(psi: Any) -> np.ndarray:
    """Stumpff function ``S(psi) = (sqrt(psi) - sin sqrt(psi)) / sqrt(psi)^3``; hyperbolic form for ``psi < 0``.

    ``S(0) = 1/6``; series ``sum_k (-psi)^k / (2k + 3)!`` for ``|psi| < 1``.
    """
    return _stumpff_s(chk.numeric("psi", psi))


def _stumpff_c(psi: np.ndarray) -> np.ndarray:
    series = np.zeros_like(psi)
    for k in range(_N_SERIES, -1, -1):
        series = 1.0 / math.factorial(2 * k + 2) - psi * series
    with np.errstate(all="ignore"):
        xp = np.sqrt(np.abs(psi))
        ell = 2.0 * np.sin(0.5 * xp) ** 2 / psi
        hyp = 2.0 * np.sinh(0.5 * xp) ** 2 / (-psi)
    return np.where(np.abs(psi) < 1.0, series, np.where(psi > 0, ell, hyp))


def _stumpff_s(psi: np.ndarray) -> np.ndarray:
    series = np.zeros_like(psi)
    for k in range(_N_SERIES, -1, -1):
        series = 1.0 / math.factorial(2 * k + 3) - psi * series
    with np.errstate(all="ignore"):
        xp = np.sqrt(np.abs(psi))
        ell = (xp - np.sin(xp)) / (xp * xp * xp)
        hyp = (np.sinh(xp) - xp) / (xp * xp * xp)
    return np.where(np.abs(psi) < 1.0, series, np.where(psi > 0, ell, hyp))


def _universal(chi, alpha):
    with np.errstate(all="ignore"):
        psi = alpha * chi * chi
    C, S = _stumpff_c(psi), _stumpff_s(psi)
    U0 = 1.0 - psi * C
    U1 = chi * (1.0 - psi * S)
    U2 = chi * chi * C
    U3 = chi * chi * chi * S
    return U0, U1, U2, U3


def propagate(r0: Any, v0: Any, dt: Any, mu: Any, *, max_iter: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Two-body state after a time ``dt`` for any conic (universal variables, Lagrange coefficients).

    Parameters
    ----------
    r0 : array_like, shape (..., 3)
        Initial position [L], nonzero.
    v0 : array_like, shape (..., 3)
        Initial velocity [L/T].
    dt : float or array_like, shape (...)
        Time of flight [T]; negative propagates backwards.  Broadcast against the batch of states.
    mu : float or array_like
        Gravitational parameter [L^3/T^2], > 0.
    max_iter : int
        Iteration limit of the root finder.

    Returns
    -------
    r, v : ndarray, shape (..., 3)
        Position [L] and velocity [L/T] at ``t0 + dt``.

    Raises
    ------
    ConvergenceError
        If the universal Kepler equation could not be solved at some batch point (for instance a hyperbolic
        ``dt`` so large that ``cosh`` overflows).

    Notes
    -----
    A rectilinear trajectory (``r0 x v0 = 0``) is propagated correctly until it reaches the centre, where the
    two-body model itself is singular.  The universal-variable formulas are not regularized there: over an
    interval containing the collision they return the *reflected* motion (the body bounces back out) without
    raising, so intervals of rectilinear propagation must not include the impact.
    """
    r0 = chk.nonzero_vector3("r0", chk.numeric("r0", r0))
    v0 = chk.vector3("v0", chk.numeric("v0", v0))
    dt = chk.numeric("dt", dt)
    mu = chk.positive("mu", chk.numeric("mu", mu))
    shape = np.broadcast_shapes(r0.shape[:-1], v0.shape[:-1], dt.shape, mu.shape)
    r0 = np.broadcast_to(r0, shape + (3,))
    v0 = np.broadcast_to(v0, shape + (3,))
    dt = np.broadcast_to(dt, shape).astype(float)
    mu = np.broadcast_to(mu, shape)

    sqmu = np.sqrt(mu)
    r0n = np.linalg.norm(r0, axis=-1)
    sigma0 = np.sum(r0 * v0, axis=-1) / sqmu
    alpha = 2.0 / r0n - np.sum(v0 * v0, axis=-1) / mu
    one_minus_ar0 = 1.0 - alpha * r0n

    # ellipse: remove whole periods (exact periodicity keeps psi bounded)
    with np.errstate(divide="ignore", invalid="ignore"):
        T = np.where(alpha > 0, 2.0 * math.pi / (sqmu * np.abs(alpha) ** 1.5), np.inf)
        dt = np.where(np.isfinite(T), dt - T * np.round(dt / np.where(np.isfinite(T), T, 1.0)), dt)
    target = sqmu * dt

    def kepler(chi):
        U0, U1, U2, U3 = _universal(chi, alpha)
        terms = (r0n * U1, sigma0 * U2, U3)
        f = terms[0] + terms[1] + terms[2] - target
        r = r0n * U0 + sigma0 * U1 + U2
        dr = one_minus_ar0 * U1 + sigma0 * U0
        return f, r, dr, np.abs(terms[0]) + np.abs(terms[1]) + np.abs(terms[2]) + np.abs(target)

    # bracket the root by doubling from |chi| ~ sqrt(mu)|dt|/r0 (exact for dt -> 0)
    sgn = np.where(dt < 0, -1.0, 1.0)
    b = sgn * np.maximum(np.abs(target) / r0n, np.finfo(float).tiny)
    prev = np.zeros(shape)
    found = dt == 0
    for _ in range(2100):
        with np.errstate(all="ignore"):
            fb = kepler(b)[0]
        # a NaN/inf beyond the root (overflowing cosh) still closes the bracket
        now = ~found & ((sgn * fb >= 0) | ~np.isfinite(fb))
        found = found | now
        if np.all(found):
            break
        prev = np.where(found, prev, b)
        b = np.where(found, b, 2.0 * b)
    else:
        bad = np.argwhere(~found)
        raise ConvergenceError(
            f"propagate: could not bracket the universal anomaly at batch index {tuple(int(k) for k in bad[0])}"
        )
    lo = np.where(dt == 0, 0.0, np.minimum(prev, b))
    hi = np.where(dt == 0, 0.0, np.maximum(prev, b))
    chi = _bracketed_halley(kepler, 0.5 * (lo + hi), lo, hi, what="propagate", max_iter=max_iter)

    with np.errstate(all="ignore"):
        U0, U1, U2, U3 = _universal(chi, alpha)
        r = r0n * U0 + sigma0 * U1 + U2
        f = 1.0 - U2 / r0n
        g = (r0n * U1 + sigma0 * U2) / sqmu
        fdot = -sqmu * U1 / (r * r0n)
        gdot = 1.0 - U2 / r
    if not (np.all(np.isfinite(r)) and np.all(r > 0)):
        bad = np.argwhere(~(np.isfinite(r) & (r > 0)))
        raise ConvergenceError(
            "propagate: non-finite or non-positive radius (overflow or passage through the centre) at batch "
            f"index {tuple(int(k) for k in bad[0])}"
        )
    r_vec = f[..., None] * r0 + g[..., None] * v0
    v_vec = fdot[..., None] * r0 + gdot[..., None] * v0
    return r_vec, v_vec
