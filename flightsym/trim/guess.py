"""Initial guesses of trim problems, and the physical checks of parameter values before any solve.

The default guess of each free variable is, in order of preference: the specification's ``guess``, the
parameter's value (free parameters), the model's ``vehicle.trim_guess``, the signal's declared default, 1 for
the scalar part of a quaternion, the middle of a bounded input's range, else 0 -- projected onto the
bounds.  A warm start (a neighbouring :class:`~flightsym.trim.TrimResult`, an
:class:`~flightsym.operating_point.OperatingPoint` or ``{name: value}``) overrides it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from flightsym import rigidbody
from flightsym.errors import NonFiniteInputError, ShapeError, SpecificationError, UnknownSignalError
from flightsym.model import Model
from flightsym.operating_point import OperatingPoint
from flightsym.trim.spec import TrimSpec, real_number

if TYPE_CHECKING:
    from flightsym.trim.problem import TrimProblem

__all__ = ["default_guess", "initial_guess", "check_physical_parameters"]

_KIND_GROUP = {"state": "states", "input": "inputs", "parameter": "parameters"}
_INERTIA = ("Jxx", "Jyy", "Jzz", "Jxy", "Jxz", "Jyz")


def _trim_metadata(model: Model) -> tuple[Mapping[str, float], Mapping[str, str]]:
    """The model's trim-guess values and role map (the one place trim reads ``model.vehicle``)."""
    return dict(model.vehicle.trim_guess), dict(model.vehicle.roles)


def physical_parameter_names(model: Model) -> tuple[str, ...]:
    """The parameters :func:`check_physical_parameters` looks at: the ``mass`` role and the inertia names."""
    _, roles = _trim_metadata(model)
    mass = roles.get("mass")
    return ((mass,) if isinstance(mass, str) else ()) + _INERTIA


def check_physical_parameters(model: Model, p: np.ndarray, overridden: Any = None) -> None:
    """Refuse non-physical parameter values before a solve (mass <= 0, an impossible inertia tensor).

    The mass is the parameter of the model's ``mass`` role; the inertia tensor is formed from parameters
    ``Jxx, Jyy, Jzz, Jxy, Jxz, Jyz`` where the model declares ``Jxx`` (undeclared products are zero) and
    must be symmetric positive definite with principal moments satisfying the triangle inequality
    (eq. 2.15).  The model's own parameter checks run in :meth:`Model.parameter_vector`.  With
    ``overridden`` (the names the caller changed), nothing is checked unless one of them is involved.

    Raises
    ------
    InertiaError
        Naming the parameter(s) and value(s).
    """
    _, roles = _trim_metadata(model)
    mass = roles.get("mass")
    if overridden is not None and not any(n == mass or n in _INERTIA for n in overridden):
        return
    names = model.parameters.names
    values = dict(zip(names, np.asarray(p, dtype=float).tolist(), strict=True))
    if isinstance(mass, str) and mass in values:
        rigidbody.validate_mass(values[mass], f"parameter {mass!r} (the vehicle mass)")
    if "Jxx" in values:
        J = rigidbody.inertia_tensor(*(values.get(n, 0.0) for n in _INERTIA))
        present = ", ".join(f"{n}={values[n]:.6g}" for n in _INERTIA if n in values)
        rigidbody.validate_inertia(J, f"inertia tensor from parameters ({present})")


def static_guess(problem: TrimProblem) -> np.ndarray:
    """The part of the default guess that no specification value changes (computed once per problem).

    Per free state or input: the model's ``vehicle.trim_guess``, else the signal's default, else 1 for the
    scalar part of a quaternion, else the middle of a bounded input's range, else 0; free parameters get
    NaN here (their value comes from the spec's parameters).
    """
    m = problem.model
    meta, _ = _trim_metadata(m)
    quat_scalars = {q[3] for q in m.quaternions}
    out = []
    for (kind, nm), lo, hi in zip(problem.free, problem.lb, problem.ub, strict=True):
        sig = m.group(_KIND_GROUP[kind])[nm]
        if kind == "parameter":
            v = math.nan
        elif nm in meta:
            v = float(meta[nm])
        elif sig.default is not None:
            v = sig.default
        elif nm in quat_scalars:
            v = 1.0
        elif kind == "input" and math.isfinite(lo) and math.isfinite(hi):
            v = 0.5 * (lo + hi)
        else:
            v = 0.0
        out.append(v)
    arr = np.array(out, dtype=float)
    arr.setflags(write=False)
    return arr


def default_guess(problem: TrimProblem, spec: TrimSpec, pvals: np.ndarray) -> np.ndarray:
    """The default initial guess of ``problem``'s free variables for ``spec`` (parameters ``pvals``).

    The spec's ``guess`` first, then (free parameters) the parameter's value, then :func:`static_guess`;
    projected onto the bounds.
    """
    z = problem.static_guess.copy()
    for i, p_index in problem.free_parameter_index:
        z[i] = pvals[p_index]
    if spec.guess:
        index = problem.unknown_index
        for nm, v in spec.guess.items():
            if nm in index:
                z[index[nm]] = v
    return np.minimum(np.maximum(z, problem.lb), problem.ub)


def initial_guess(problem: TrimProblem, spec: TrimSpec, warm: Any = None) -> np.ndarray:
    """Default guess overridden by a warm start (a TrimResult, OperatingPoint or ``{name: value}``)."""
    if warm is None:
        return problem.default_guess(spec)
    if isinstance(warm, Mapping):
        z0 = problem.default_guess(spec)
        named = dict(warm)
        unknown = [k for k in named if k not in problem.kinds]
        if unknown:
            raise UnknownSignalError(unknown[0], "free variable of the guess", problem.unknowns)
        for i, nm in enumerate(problem.unknowns):
            if nm in named:
                v = real_number("guess", nm, named[nm])
                if not math.isfinite(v):
                    raise NonFiniteInputError(f"guess {nm!r} is {v}; a finite value is required")
                z0[i] = min(max(v, problem.lb[i]), problem.ub[i])
        return z0
    op = getattr(warm, "operating_point", warm)
    if not isinstance(op, OperatingPoint):
        raise SpecificationError(
            f"guess must be a TrimResult, an OperatingPoint or a mapping, got {type(warm).__name__}"
        )
    if op.model_name != problem.model.name:
        raise SpecificationError(f"warm start from model {op.model_name!r}, not {problem.model.name!r}")
    xup = np.concatenate((op.x, op.u, op.p))
    if xup.shape != (problem.n_xup,):
        raise ShapeError(
            f"warm start: the operating point does not match the signals of model {problem.model.name!r}"
        )
    z0 = xup[problem.warm_index]
    if not all(map(math.isfinite, z0.tolist())):  # (on a dozen numbers: cheaper than numpy's test)
        i = int(np.flatnonzero(~np.isfinite(z0))[0])
        raise NonFiniteInputError(f"guess {problem.unknowns[i]!r} is {z0[i]}; a finite value is required")
    return np.minimum(np.maximum(z0, problem.lb), problem.ub)
