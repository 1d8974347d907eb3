"""Bounded damped Gauss-Newton for trim problems.

Damped Gauss-Newton on variables scaled by ``s`` and equations scaled by their initial Jacobian row norms,
with bounds handled by an active set (a variable on a bound whose descent direction points outward is
frozen) and a projected Armijo line search, falling back to Levenberg-Marquardt steps.  On a square,
regular problem it is Newton's method; on an infeasible one it converges to the nearest bounded
least-squares point, which is exactly what a failure report needs.  Once within tolerance one more
(polishing) step is taken: quadratic convergence makes it nearly exact.
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from flightsym.compiled import EvaluationFailed
from flightsym.trim.compiled_newton import ITERATIONS, SHORT_ITERATIONS

if TYPE_CHECKING:
    from flightsym.trim.problem import TrimProblem

__all__ = ["NewtonOutcome", "newton", "solve_newton", "lstsq"]


class NewtonOutcome(NamedTuple):
    """Where Newton stopped: ``z``, iterations, whether ``max |g| <= tol``, ``g(z)`` and the last Jacobian.

    Immutable (a named tuple: built on every trim, much cheaper than a frozen dataclass).

    The Jacobian is the one at ``z`` except after the final polishing step, where it is the one at the
    point the step started from (within the tolerance of ``z``, so good for the condition number).
    """

    z: np.ndarray
    iterations: int
    converged: bool
    g: np.ndarray
    J: np.ndarray
    #: ``[x, u, p, xdot, y]`` at ``z`` (:meth:`TrimProblem.point_values`) when the solve returned them
    point: tuple[np.ndarray, ...] | None = None


@functools.lru_cache(maxsize=64)
def _gelsd_work(m: int, n: int) -> tuple[int, int]:
    import scipy.linalg.lapack as _lapack  # noqa: PLC0415 - lazy: scipy.linalg costs ~0.4 s to import

    work, iwork, _ = _lapack.dgelsd_lwork(m, n, 1)
    return max(1, int(work)), max(1, int(iwork))


def lstsq(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Minimum-norm least-squares solution of ``A x = b``, as ``numpy.linalg.lstsq(A, b, rcond=None)``.

    Calls LAPACK's SVD-based ``gelsd`` directly, with numpy's default cut-off ``eps * max(m, n)`` for small
    singular values: the same routine numpy uses (so the same iterates, bit for bit), without the ~25 µs of
    Python overhead per 11 x 11 solve that ``numpy.linalg.lstsq`` adds.
    """
    import scipy.linalg.lapack as _lapack  # noqa: PLC0415 - lazy: scipy.linalg costs ~0.4 s to import

    m, n = A.shape
    if not (m and n and math.isfinite(float(A.sum() + b.sum()))):
        return np.linalg.lstsq(A, b, rcond=None)[0]
    lwork, iwork = _gelsd_work(m, n)
    bb = np.zeros(max(m, n))
    bb[:m] = b
    x, _, _, info = _lapack.dgelsd(A, bb, lwork, iwork, np.finfo(float).eps * max(m, n))
    if info != 0:  # pragma: no cover - SVD did not converge: let numpy report it
        return np.linalg.lstsq(A, b, rcond=None)[0]
    return x[:n]


def newton(
    problem: TrimProblem, z0: np.ndarray, c: np.ndarray, s: np.ndarray, tol: float, max_iter: int
) -> NewtonOutcome:
    """Bounded damped Gauss-Newton from ``z0`` with values ``c`` and variable scales ``s``."""
    lbw, ubw = problem.lb / s, problem.ub / s
    w = np.minimum(np.maximum(z0 / s, lbw), ubw)
    g, J = problem.residual_and_jacobian(w * s, c)
    if not len(problem.equations):
        return NewtonOutcome(w * s, 0, True, g, J)
    rn = np.linalg.norm(J * s, axis=1)
    es = np.where(rn > 1e-10, rn, 1.0)
    it = 0
    stall = 0
    bounded = bool(np.isfinite(lbw).any() or np.isfinite(ubw).any())
    while it < max_iter:
        gmax = np.abs(g).max()  # NaN and inf propagate
        if not np.isfinite(J).all():  # no step can be computed: the report names the non-finite entries
            return NewtonOutcome(w * s, it, bool(gmax <= tol), g, J)
        if gmax <= tol:
            z, g = _polish(problem, w, s, c, g, J, es, lbw, ubw)
            return NewtonOutcome(z, it, True, g, J)
        if not math.isfinite(gmax):
            return NewtonOutcome(w * s, it, False, g, J)
        it += 1
        gs = g / es
        Js = (J * s) / es[:, None]
        if bounded:
            grad = Js.T @ gs
            span = 1e-12 * np.maximum(1.0, np.abs(w))
            frozen = ((w <= lbw + span) & (grad > 0)) | ((w >= ubw - span) & (grad < 0))
            n_frozen = int(np.count_nonzero(frozen))
        else:
            frozen, n_frozen = None, 0
        phi0 = 0.5 * float(gs @ gs)
        accepted = False
        if n_frozen < w.size:
            if n_frozen:
                act = ~frozen
                step = np.zeros_like(w)
                step[act] = lstsq(Js[:, act], -gs)
            else:
                step = lstsq(Js, -gs)
            a = 1.0
            while a > 0.03:
                w_new = np.minimum(np.maximum(w + a * step, lbw), ubw)
                g_new = problem.residual(w_new * s, c)
                gn = g_new / es
                if np.isfinite(gn).all() and 0.5 * float(gn @ gn) <= phi0 * (1.0 - 1e-4 * a):
                    accepted = True
                    break
                a *= 0.5
            if not accepted:  # Levenberg-Marquardt steps, increasingly short
                act = ~frozen if frozen is not None else np.ones(w.size, dtype=bool)
                JA = Js[:, act]
                H = JA.T @ JA
                mu = 1e-4 * max(float(np.max(np.diag(H))), 1e-12)
                for _ in range(8):
                    step = np.zeros_like(w)
                    step[act] = np.linalg.solve(H + mu * np.eye(H.shape[0]), -JA.T @ gs)
                    w_new = np.minimum(np.maximum(w + step, lbw), ubw)
                    g_new = problem.residual(w_new * s, c)
                    gn = g_new / es
                    if np.isfinite(gn).all() and 0.5 * float(gn @ gn) < phi0:
                        accepted = True
                        break
                    mu *= 10.0
        if not accepted:
            return NewtonOutcome(w * s, it, False, g, J)
        moved = np.abs(w_new - w).max() if w.size else 0.0
        decrease = phi0 - 0.5 * float(gn @ gn)
        w = w_new
        g, J = problem.residual_and_jacobian(w * s, c)
        if moved < 1e-14 or decrease <= 1e-9 * max(phi0, 1e-300):
            stall += 1  # converging to a non-zero least-squares minimum: stop once progress stalls
            if stall >= 2:
                break
        else:
            stall = 0
    return NewtonOutcome(w * s, it, bool(np.abs(g).max() <= tol), g, J)


def _polish(problem, w, s, c, g, J, es, lbw, ubw) -> tuple[np.ndarray, np.ndarray]:
    """One more Gauss-Newton step once within tolerance; returns ``(z, g(z))``."""
    if not np.any(g):
        return w * s, g
    Js = (J * s) / es[:, None]
    step = lstsq(Js, -g / es)
    w_new = np.minimum(np.maximum(w + step, lbw), ubw)
    g_new = problem.residual(w_new * s, c)
    if np.isfinite(g_new).all() and np.linalg.norm(g_new / es) < np.linalg.norm(g / es):
        return w_new * s, g_new
    return w * s, g


def solve_newton(
    problem: TrimProblem, z0: np.ndarray, c: np.ndarray, s: np.ndarray, tol: float, max_iter: int
) -> NewtonOutcome:
    """:func:`newton` through the problem's compiled loop when it has one (one call from Python).

    A compiled solve that does not converge is repeated by :func:`newton` from the same start, so a
    failure (and its diagnostics) is exactly the Python loop's; a converged one agrees with it to rounding
    (the linear solves differ: QR instead of SVD-based least squares).
    """
    fast = problem.compiled_newton()
    if fast is not None:
        # the short loop first (a warm start converges within it); its iterations are the full loop's, so
        # only a solve still running after its last iteration needs the full loop
        stages = ((problem.compiled_newton_short(), SHORT_ITERATIONS), (fast, ITERATIONS))
        for loop, length in stages:
            if loop is None:
                continue
            try:
                z, k, status, g, J, *point = loop(z0, c, s, problem.lb, problem.ub, tol, max_iter)
            except EvaluationFailed:  # e.g. the QR solve of a singular step: the Python loop decides
                break
            code, done = int(status[0]), int(k[0])
            if code == 1:
                return NewtonOutcome(z, done, True, g, J, tuple(point) if point else None)
            if code != 0 or done < length:  # stopped, or max_iter reached: a longer loop ends the same way
                break
    return newton(problem, z0, c, s, tol, max_iter)
