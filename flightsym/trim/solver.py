"""Trim: ``trim(model, condition, ...)`` and ``check(...)``, and the solve paths behind them.

The problem is compiled by :mod:`flightsym.trim.problem` (and cached: repeated trims of one model and
specification structure compile once), started from :mod:`flightsym.trim.guess`, solved by one of the
paths below and reported by :mod:`flightsym.trim.report`.

Solvers
-------
``newton``
    Bounded damped Gauss-Newton (:mod:`flightsym.trim.newton`).  On a square, regular problem it is
    Newton's method; on an infeasible one it converges to the nearest bounded least-squares point.
``ipopt``
    Used for problems with an objective, output inequalities, or more unknowns than equations: IPOPT through
    ``casadi.nlpsol`` on the same scaled variables (:mod:`flightsym.trim.ipopt`), polished by Newton.
``auto``
    ``ipopt`` where needed, else ``newton`` with an IPOPT feasibility solve as a fall-back if Newton fails.

Every model evaluation is checked for NaN and infinity: a trim whose equations or outputs become
non-finite fails (never raises numpy's errors) and its diagnostics name what became non-finite and where.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from functools import partial
from typing import Any, NamedTuple

import numpy as np

from flightsym.cache import CompiledCache, fingerprint
from flightsym.errors import SpecificationError, TrimError, UnknownSignalError
from flightsym.model import FrozenMapping, Model
from flightsym.trim.conditions import make_spec
from flightsym.trim.diagnostics import Diagnostics
from flightsym.trim.ipopt import solve_ipopt
from flightsym.trim.newton import newton, solve_newton
from flightsym.trim.problem import TrimProblem, cached_problem
from flightsym.trim.report import condition_number, failure_message, flat_unknowns, non_finite_report
from flightsym.trim.result import TrimResult
from flightsym.trim.spec import TrimSpec, output_equation

__all__ = ["trim", "check", "solve", "SolveOptions", "TrimProblem", "DEFAULT_TOL"]

#: Default tolerance on the largest absolute trim-equation residual (model units).
DEFAULT_TOL = 1e-8

METHODS = ("auto", "newton", "ipopt")


@dataclass(frozen=True)
class SolveOptions:
    """How to solve: the method, the tolerance and iteration limit, the fall-back and failure handling.

    ``fallback`` applies to ``method="auto"`` on problems Newton can solve: retry a failed Newton solve as
    an IPOPT feasibility problem.
    """

    method: str = "auto"
    tol: float = DEFAULT_TOL
    max_iter: int = 100
    raise_on_failure: bool = True
    fallback: bool = True


class _Attempt(NamedTuple):
    """What one solve path returned (immutable; a named tuple: built on every trim, ~10x cheaper than a
    frozen dataclass)."""

    z: np.ndarray
    iterations: int
    converged: bool
    solver: str
    solver_ok: bool = True
    g_J: tuple[np.ndarray, np.ndarray] | None = None  # (g, a Jacobian near z) when the solver has them
    least_squares: np.ndarray | None = None  # Newton's (bounded least-squares) end point
    point: tuple[np.ndarray, ...] | None = None  # the point values at z, when the solver returned them
    notes: tuple[str, ...] = ()


def _newton_path(problem, c, z0, s, opt: SolveOptions) -> _Attempt:
    out = solve_newton(problem, z0, c, s, opt.tol, opt.max_iter)
    return _Attempt(
        out.z,
        out.iterations,
        out.converged,
        "newton",
        g_J=(out.g, out.J) if out.converged else None,
        least_squares=out.z,
        point=out.point,
    )


def _newton_then_ipopt(problem, spec, c, z0, s, opt: SolveOptions) -> _Attempt:
    first = _newton_path(problem, c, z0, s, opt)
    if first.converged or not problem.unknowns:
        return first
    zi, iters, _, status = solve_ipopt(problem, spec, z0, c, s, opt.max_iter, use_objective=False)
    gi = problem.residual(zi, c)
    total = first.iterations + iters
    if np.all(np.isfinite(gi)) and np.max(np.abs(gi), initial=0.0) <= opt.tol:
        note = "Newton failed; an IPOPT feasibility solve succeeded"
        return _Attempt(zi, total, True, "newton+ipopt", least_squares=first.z, notes=(note,))
    note = f"Newton failed; an IPOPT feasibility solve failed too ({status})"
    return _Attempt(first.z, total, False, "newton", least_squares=first.z, notes=(note,))


def _ipopt_path(problem, spec, c, z0, s, opt: SolveOptions, use_objective: bool) -> _Attempt:
    z, iters, ok, status = solve_ipopt(problem, spec, z0, c, s, opt.max_iter, use_objective)
    g = problem.residual(z, c)
    if np.all(np.isfinite(g)) and 0 < np.max(np.abs(g), initial=0.0) <= 1e4 * opt.tol:
        polished = newton(problem, z, c, s, opt.tol, 10)  # polish the constraints (min-norm steps)
        z, iters = polished.z, iters + polished.iterations
        g = problem.residual(z, c)
    converged = bool(np.all(np.isfinite(g)) and np.max(np.abs(g), initial=0.0) <= opt.tol)
    return _Attempt(z, iters, converged, "ipopt", ok, notes=() if ok else (f"IPOPT returned {status}",))


def _structural_notes(
    problem: TrimProblem, spec: TrimSpec, c: np.ndarray, z0: np.ndarray, tol: float
) -> list:
    """Notes on dead equations and unknowns; a dead equation the fixed values violate is an error."""
    notes = list(problem.structure().notes)
    if problem.dead_equations:
        g0 = problem.residual(z0, c)
        rows = [problem.equations.index(e) for e in problem.dead_equations]
        bad = [(problem.equations[i], g0[i]) for i in rows if not abs(g0[i]) <= tol]
        if bad:
            listing = ", ".join(f"{e} = {v:.6g} [{problem.equation_units[e]}]" for e, v in bad)
            raise SpecificationError(
                f"trim {spec.condition!r} of model {problem.model.name!r}: equation(s) {listing} depend on no "
                "free variable and are not satisfied by the fixed values: the specification is over-determined "
                f"or contradictory ({problem.structure().counts()})"
            )
        notes.append(
            f"equations {', '.join(problem.dead_equations)} depend on no free variable "
            "(satisfied by the fixed values)"
        )
    if problem.dead_unknowns:
        notes.append(f"free variables {', '.join(problem.dead_unknowns)} affect no equation")
    return notes


def solve(
    problem: TrimProblem, spec: TrimSpec, z0: np.ndarray, options: SolveOptions, t0: float | None = None
) -> TrimResult:
    """Solve ``problem`` for the values of ``spec`` from the initial guess ``z0``.

    ``t0`` is the ``time.perf_counter()`` the reported wall time counts from (default: now).
    """
    t0 = time.perf_counter() if t0 is None else t0
    _, c, _, s = problem._prepared(spec)
    notes = _structural_notes(problem, spec, c, z0, options.tol)
    n, m = len(problem.unknowns), len(problem.equations)
    needs_nlp = bool(spec.objective or spec.output_bounds or n > m)
    if options.method == "ipopt" or (options.method == "auto" and needs_nlp):
        attempt = _ipopt_path(problem, spec, c, z0, s, options, use_objective=needs_nlp)
    elif options.method == "auto" and options.fallback:
        attempt = _newton_then_ipopt(problem, spec, c, z0, s, options)
    else:
        attempt = _newton_path(problem, c, z0, s, options)
    notes.extend(attempt.notes)
    return _result(problem, spec, c, s, attempt, options, notes, t0)


def _result(
    problem: TrimProblem,
    spec: TrimSpec,
    c: np.ndarray,
    s: np.ndarray,
    attempt: _Attempt,
    options: SolveOptions,
    notes: list,
    t0: float,
) -> TrimResult:
    tol = options.tol
    z = attempt.z
    g, J = attempt.g_J if attempt.g_J is not None else problem.residual_and_jacobian(z, c)
    violated = _violations(problem, spec, z, c, tol)
    g_list = g.tolist()  # the bookkeeping below works on a handful of numbers: Python floats are cheaper
    finite_g = all(map(math.isfinite, g_list))
    success = bool(attempt.converged and attempt.solver_ok and not violated and finite_g)
    if success:
        return _converged_result(problem, spec, c, s, attempt, tol, notes, t0, g_list, J)
    # not converged: the failure path computes every diagnostic now
    nearest: dict[str, float] = {}
    if problem.unknowns and np.all(np.isfinite(z)) and not (attempt.converged and violated):
        # report the nearest bounded least-squares point, whichever solver stopped
        zl = attempt.least_squares
        if zl is None:
            zl = newton(problem, z, c, s, tol, options.max_iter).z
        gl = problem.residual(zl, c)
        if np.all(np.isfinite(gl)) and np.linalg.norm(gl) <= np.linalg.norm(g) or not np.all(np.isfinite(g)):
            z = zl
            g, J = problem.residual_and_jacobian(z, c)
            g_list = g.tolist()
            finite_g = all(map(math.isfinite, g_list))
        nearest = dict(zip(problem.unknowns, map(float, z), strict=True))
    solver_notes = list(attempt.notes)  # what the solvers said: ends a failure message
    violated = _violations(problem, spec, z, c, tol)
    bounds = [f"{e} = {v:.6g} violates its bounds [{lo:.6g}, {hi:.6g}]" for e, v, lo, hi in violated]
    notes.extend(bounds)
    solver_notes.extend(bounds)
    non_finite, where = non_finite_report(problem, spec, z, c, g, J)
    if non_finite:
        notes.append("the model evaluated to NaN or infinity: " + ", ".join(non_finite))
    flat = flat_unknowns(problem, J)
    if flat:
        said = f"no equation responds to {', '.join(flat)} at the returned point (zero Jacobian column)"
        notes.append(said)
        solver_notes.append(said)

    residuals = dict(zip(problem.equations, g_list, strict=True))
    z_list = z.tolist()
    active, bound_values = _active_bounds(problem, z_list, s)
    unsatisfied = tuple(e for e, v in residuals.items() if not abs(v) <= tol)
    diag = problem.structure().updated(
        condition_number=condition_number(J),
        residuals=residuals,
        active_bounds=active,
        bound_values=bound_values,
        unsatisfied=unsatisfied,
        nearest=nearest,
        solver=attempt.solver,
        tolerance=float(tol),
        notes=tuple(notes),
        non_finite=non_finite,
        non_finite_point=where,
        flat_unknowns=flat,
    )

    op = problem.operating_point(z, c, spec, attempt.point if z is attempt.z else None)
    # largest |residual|; inf when any residual is NaN or infinite (as max |g| over a non-finite g was)
    max_res = max(map(abs, g_list), default=0.0) if finite_g else math.inf
    message = failure_message(problem, spec, diag, max_res, solver_notes)
    result = TrimResult(
        model_name=problem.model.name,
        condition=spec.condition,
        arguments=dict(spec.arguments),
        success=False,
        operating_point=op,
        free=dict(zip(problem.unknowns, z_list, strict=True)),
        residuals=residuals,
        residual=max_res,
        iterations=int(attempt.iterations),
        wall_time=time.perf_counter() - t0,
        diagnostics=diag,
        spec=spec,
        message=message,
    )
    if options.raise_on_failure:
        raise TrimError(message, result)
    return result


#: Diagnostics fields of a converged trim computed only when read (:meth:`Diagnostics.with_deferred`).
_CONVERGED_DEFERRED = ("active_bounds", "bound_values", "unsatisfied", "condition_number")
#: The empty read-only mapping of a converged trim's failure fields (immutable: shared by all results).
_NONE = FrozenMapping()


def _converged_result(
    problem: TrimProblem,
    spec: TrimSpec,
    c: np.ndarray,
    s: np.ndarray,
    attempt: _Attempt,
    tol: float,
    notes: list,
    t0: float,
    g_list: list[float],
    J: np.ndarray,
) -> TrimResult:
    """The result of a converged solve (finite residuals within ``tol``, no violated output bound).

    The same content the failure path builds; the active bounds and their values, the unsatisfied equations
    (none, for a converged solve) and the condition number (an SVD) are computed when one is first read.
    """
    z = attempt.z
    # one read-only mapping of the residuals, shared by the result and its diagnostics
    residuals = FrozenMapping._wrap(dict(zip(problem.equations, g_list, strict=True)))
    z_list = z.tolist()
    diag = problem.structure().with_deferred(
        partial(_converged_fields, problem, z_list, s, J, residuals, tol),
        _CONVERGED_DEFERRED,
        residuals=residuals,
        nearest=_NONE,
        solver=attempt.solver,
        tolerance=float(tol),
        notes=tuple(notes),
        non_finite=_NONE,
        non_finite_point=_NONE,
        flat_unknowns=(),
    )
    return TrimResult._trusted(
        model_name=problem.model.name,
        condition=spec.condition,
        arguments=spec.arguments,
        success=True,
        operating_point=problem.operating_point(z, c, spec, attempt.point),
        free=dict(zip(problem.unknowns, z_list, strict=True)),
        residuals=residuals,
        residual=max(map(abs, g_list), default=0.0),
        iterations=int(attempt.iterations),
        wall_time=time.perf_counter() - t0,
        diagnostics=diag,
        spec=spec,
        message="converged",
    )


def _converged_fields(
    problem: TrimProblem, z_list: list[float], s: np.ndarray, J: np.ndarray, residuals: Mapping, tol: float
) -> dict[str, Any]:
    """The deferred diagnostics of a converged trim (:data:`_CONVERGED_DEFERRED`)."""
    active, bound_values = _active_bounds(problem, z_list, s)
    return {
        "active_bounds": active,
        "bound_values": bound_values,
        "unsatisfied": tuple(e for e, v in residuals.items() if not abs(v) <= tol),
        "condition_number": condition_number(J),
    }


def _active_bounds(problem: TrimProblem, z_list: list[float], s: np.ndarray) -> tuple[dict, dict]:
    """``({name: "lower" | "upper"}, {name: bound})`` of the free variables within ``1e-9 s`` of a bound."""
    active: dict[str, str] = {}
    bound_values: dict[str, float] = {}
    bounds_of = zip(problem.unknowns, z_list, problem.lb_list, problem.ub_list, s.tolist(), strict=True)
    for nm, zi, lo, hi, si in bounds_of:
        span = 1e-9 * si
        if zi <= lo + span:
            active[nm], bound_values[nm] = "lower", lo
        elif zi >= hi - span:
            active[nm], bound_values[nm] = "upper", hi
    return active, bound_values


def _violations(problem: TrimProblem, spec: TrimSpec, z: np.ndarray, c: np.ndarray, tol: float) -> list:
    out = []
    if problem.ineq_outputs:
        for nm, v in zip(problem.ineq_outputs, problem.inequalities(z, c), strict=True):
            lo, hi = spec.output_bounds[nm]
            if not (lo - tol <= v <= hi + tol):
                out.append((output_equation(nm), float(v), lo, hi))
    return out


def check(
    model: Model,
    condition: TrimSpec | str = "level",
    *,
    roles: Mapping[str, Any] | None = None,
    parameters: Mapping[str, float] | None = None,
    **arguments: Any,
) -> Diagnostics:
    """Pre-solve diagnostics of a trim specification, without solving.

    Returns the named unknowns and equations and the structural check (dead equations, dead unknowns,
    structural rank).  Same arguments as :func:`trim`.
    """
    spec = _as_spec(model, condition, roles, parameters, arguments)
    return cached_problem(model, spec).structure()


def _as_spec(model, condition, roles, parameters, arguments) -> TrimSpec:
    if not isinstance(model, Model):
        raise SpecificationError(f"trim needs a flightsym Model, got {type(model).__name__}")
    if isinstance(condition, TrimSpec):
        if arguments:
            raise SpecificationError(
                f"condition arguments {sorted(arguments)} given together with a ready TrimSpec; "
                "put them in the spec instead"
            )
        spec = condition
    elif isinstance(condition, str) or callable(condition):
        spec = make_spec(model, condition, arguments, roles)
    else:
        raise SpecificationError(
            f"condition must be a name, a condition function or a TrimSpec, got {type(condition).__name__}"
        )
    if parameters is not None and not isinstance(parameters, Mapping):
        raise SpecificationError(
            f"parameters must be a mapping {{name: value}}, got {type(parameters).__name__}"
        )
    if parameters:
        spec = spec.with_parameters(**dict(parameters))
    return spec


#: Specifications of plain ``flightsym.trim`` calls with a built-in condition name, with their structure
#: keys, keyed by the model's fingerprint and the exact call (condition, argument, role and parameter
#: values and types; 256 entries, least recently used evicted).  A repeated call (a warm re-trim at the
#: same condition) skips building and validating the spec; any other call builds it as before.
SPECS: CompiledCache[tuple[TrimSpec, tuple]] = CompiledCache("trim specifications", maxsize=256)

_KEY_TYPES = (float, int, str, type(None))


def _exact(value: Any) -> tuple | None:
    """A hashable stand-in for ``value`` that tells apart values building different specs (``510`` from
    ``510.0``, ``-0.0`` from ``0.0``), or None for values the spec cache does not take."""
    if type(value) in _KEY_TYPES:
        return (type(value), repr(value))
    if type(value) is tuple and all(type(v) is str for v in value):
        return (tuple, value)
    return None


def _call_key(condition: Any, roles: Any, parameters: Any, arguments: Mapping[str, Any]) -> tuple | None:
    """The :data:`SPECS` key of a ``trim`` call, or None when the call is not cacheable (a condition
    function or ready spec, values of other types)."""
    if type(condition) is not str:
        return None
    parts: list[tuple] = []
    for group in (arguments, roles, parameters):
        if group is None:
            parts.append(())
            continue
        if type(group) is not dict:
            return None
        items = []
        for k, v in group.items():
            ev = _exact(v)
            if ev is None or type(k) is not str:
                return None
            items.append((k, ev))
        parts.append(tuple(items))
    return (condition, *parts)


def _same_model(problem: TrimProblem, model: Model) -> bool:
    return problem.model is model or fingerprint(problem.model) == fingerprint(model)


def trim(
    model: Model,
    condition: TrimSpec | str = "level",
    *,
    guess: Any = None,
    roles: Mapping[str, Any] | None = None,
    parameters: Mapping[str, float] | None = None,
    method: str = "auto",
    tol: float = DEFAULT_TOL,
    max_iter: int = 100,
    raise_on_failure: bool = True,
    problem: TrimProblem | None = None,
    fallback: bool = True,
    jit: bool = False,
    **arguments: Any,
) -> TrimResult:
    """Find an operating point of ``model`` satisfying a condition.

    Compiled problems are reused automatically: the first trim of a model and specification structure
    compiles it, later ones (other values, other guesses, another load of the same model) take it from a
    bounded cache (:data:`flightsym.trim.problem.PROBLEMS`).

    Parameters
    ----------
    model : Model
    condition : str, condition function or TrimSpec
        A built-in condition name (``"level"``, ``"climb"``, ``"turn"``, ``"pullup"``, ``"roll"``,
        ``"spin"``) whose arguments are given as keywords (``speed=``, ``altitude=``...), or a ready spec.
    guess : TrimResult, OperatingPoint or mapping, optional
        Warm start (a neighbouring trim) or initial values of free variables by name.
    roles : mapping, optional
        Role overrides for the condition (see :mod:`flightsym.trim.conditions`).
    parameters : mapping, optional
        Parameter overrides (e.g. ``{"xcg": 0.35}``); numbers only (booleans and strings are refused).
    method : {"auto", "newton", "ipopt"}
    tol : float
        Largest acceptable absolute residual of any trim equation (model units).
    max_iter : int
    raise_on_failure : bool
        Raise :class:`~flightsym.errors.TrimError` (carrying the failed result) when the trim fails
        (default), or return the result with ``success=False``.
    problem : TrimProblem, optional
        A compiled problem of the same structure to use (otherwise the cached one is taken).
    fallback : bool
        With ``method="auto"``, retry a failed Newton solve as an IPOPT feasibility problem.
    jit : bool
        JIT-compile the problem (see :class:`TrimProblem`); ignored when a compatible ``problem`` is given
        (its own setting applies).  Worth it only when the problem is reused.
    **arguments
        Condition arguments.

    Returns
    -------
    TrimResult

    Raises
    ------
    TrimError
        The trim failed (``raise_on_failure``); its result carries the diagnostics, including which
        equations or signals became NaN or infinite and where.
    InertiaError
        Non-physical parameter values (mass <= 0, an impossible inertia tensor), before any solve.
    SpecificationError
        Bad arguments: unknown names, booleans or strings given as numbers, contradictory specifications.
    """
    t0 = time.perf_counter()
    if method not in METHODS:
        raise UnknownSignalError(str(method), "trim method", METHODS)
    if isinstance(tol, bool) or not (isinstance(tol, (int, float)) and tol > 0 and math.isfinite(tol)):
        raise SpecificationError(f"tol must be a positive finite number, got {tol!r}")
    if isinstance(max_iter, bool) or not (isinstance(max_iter, int) and max_iter > 0):
        raise SpecificationError(f"max_iter must be a positive integer, got {max_iter!r}")
    call = _call_key(condition, roles, parameters, arguments) if isinstance(model, Model) else None
    if call is None:
        spec = _as_spec(model, condition, roles, parameters, arguments)
        key = TrimProblem.structure_key(spec)
    else:

        def build() -> tuple[TrimSpec, tuple]:
            built = _as_spec(model, condition, roles, parameters, arguments)
            return built, TrimProblem.structure_key(built)

        spec, key = SPECS.get(model, call, build)
    if problem is None or problem.key != key or not _same_model(problem, model):
        problem = cached_problem(model, spec, jit=jit, key=key)
    z0 = problem.guess(spec, guess)
    options = SolveOptions(method, float(tol), max_iter, bool(raise_on_failure), bool(fallback))
    return solve(problem, spec, z0, options, t0)
