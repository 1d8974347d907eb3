"""Compiling a trim specification's structure into CasADi Functions (the frozen problem description).

A :class:`TrimProblem` compiles one specification *structure* (which names are free, fixed, constrained)
into CasADi Functions of the free variables ``z`` and a value vector ``c`` holding every fixed value and
target.  Changing only values (the next point of a sweep) reuses the compiled problem; ``flightsym.trim``
keeps compiled problems in a bounded cache (:data:`PROBLEMS`), so repeated trims of one model and
structure compile once.

The trim equations are ``g(z, c) = 0`` with rows ``der(NAME) = f_NAME(ζ, u, 0, p) - target`` and
``out(NAME) = h_NAME(ζ, u, 0, 0, p) - target`` (eqs. 2.68-2.69 at rest), with the exact Jacobian
``∂g/∂z`` from ``casadi.jacobian`` on the model's symbolic expressions.  Each equation is described by a
frozen :class:`TrimEquation` (its label, the signal it comes from and the unit of its residual).

The solvers (:mod:`flightsym.trim.newton`, :mod:`flightsym.trim.ipopt`), the initial guess
(:mod:`flightsym.trim.guess`) and the reports (:mod:`flightsym.trim.report`) read this description; none
of them changes it.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from flightsym.cache import CompiledCache
from flightsym.compiled import BufferedFunction, casadi_function, jit_compile
from flightsym.errors import SpecificationError, UnknownSignalError
from flightsym.model import FrozenMapping, Model
from flightsym.operating_point import OperatingPoint, point_names
from flightsym.signals import SignalGroup
from flightsym.trim import guess as _guess
from flightsym.trim.diagnostics import Diagnostics
from flightsym.trim.spec import TrimSpec, derivative_equation, output_equation

__all__ = ["TrimProblem", "TrimEquation", "PROBLEMS", "cached_problem", "KIND_GROUP"]

#: Signal group of each kind of free variable.
KIND_GROUP = {"state": "states", "input": "inputs", "parameter": "parameters"}


def derivative_unit(unit: str) -> str:
    """Unit of a state derivative ``d(NAME)/dt`` given the state's unit (``ft/s`` -> ``ft/s^2``)."""
    if unit == "1":
        return "1/s"
    return f"{unit[:-2]}/s^2" if unit.endswith("/s") else f"{unit}/s"


@dataclass(frozen=True)
class TrimEquation:
    """One trim equation: ``der(NAME)`` (a state derivative) or ``out(NAME)`` (an output target).

    Attributes
    ----------
    label : str
        ``"der(alpha)"``, ``"out(nz)"``: the name used in residuals and diagnostics.
    kind : {"derivative", "output"}
    signal : str
        The state or output it constrains.
    unit : str
        Unit of its residual.
    """

    label: str
    kind: str
    signal: str
    unit: str


class TrimProblem:
    """A compiled trim problem for one model and one specification structure.

    Parameters
    ----------
    model : Model
    spec : TrimSpec
        Its structure (names) is compiled; its values seed :meth:`values` and the default guess.
    jit : bool
        JIT-compile the residual and its Jacobian to machine code (one C function, see
        :func:`~flightsym.compiled.jit_compile`; the compiled Newton loop calls it): compilation once per
        machine (cached on disk), several times faster evaluations after.  Default False.

    Thread safety: a problem holds no per-solve state (its evaluation buffers are per thread), so one
    problem may serve concurrent trims.
    """

    def __init__(self, model: Model, spec: TrimSpec, *, jit: bool = False):
        self.model = model
        self.spec = spec
        self.jit = bool(jit)
        validate_spec(model, spec)
        st, inp, par = model.states, model.inputs, model.parameters
        free: list[tuple[str, str]] = [("state", n) for n in st.names if n not in spec.fixed]
        free += [("input", n) for n in inp.names if n not in spec.fixed]
        free += [("parameter", n) for n in spec.free_parameters]
        self.free = tuple(free)
        self.unknowns = tuple(n for _, n in free)
        self.kinds = FrozenMapping({n: k for k, n in free})
        self.eq_states = tuple(n for n in st.names if n not in spec.ignore)
        self.eq_outputs = tuple(spec.outputs)
        self.ineq_outputs = tuple(spec.output_bounds)
        self.equation_info = tuple(
            TrimEquation(derivative_equation(n), "derivative", n, derivative_unit(st[n].unit))
            for n in self.eq_states
        ) + tuple(
            TrimEquation(output_equation(n), "output", n, model.outputs[n].unit) for n in self.eq_outputs
        )
        self.equations = tuple(e.label for e in self.equation_info)
        self.equation_units = FrozenMapping({e.label: e.unit for e in self.equation_info})
        self.fixed_states = tuple(n for n in st.names if n in spec.fixed)
        self.fixed_inputs = tuple(n for n in inp.names if n in spec.fixed)
        self.fixed_params = tuple(n for n in par.names if n not in spec.free_parameters)
        self.key = self.structure_key(spec)

        n = len(self.free)
        z = ca.SX.sym("z", n)
        c_len = len(self.fixed_states) + len(self.fixed_inputs) + len(self.fixed_params) + len(self.equations)
        c = ca.SX.sym("c", c_len)
        zi = {name: z[i] for i, name in enumerate(self.unknowns)}
        k = 0
        cols: dict[str, dict[str, ca.SX]] = {"states": {}, "inputs": {}, "parameters": {}}
        for group, names in (
            ("states", self.fixed_states),
            ("inputs", self.fixed_inputs),
            ("parameters", self.fixed_params),
        ):
            for nm in names:
                cols[group][nm] = c[k]
                k += 1

        def full(group: str) -> ca.SX:
            g = model.group(group)
            parts = [cols[group][nm] if nm in cols[group] else zi[nm] for nm in g.names]
            return ca.vertcat(*parts) if parts else ca.SX(0, 1)

        x, u, p = full("states"), full("inputs"), full("parameters")
        dist = ca.SX.zeros(len(model.disturbances), 1)
        w = ca.SX.zeros(len(model.noise), 1)
        fx = model.functions.f(x, u, dist, p, 0.0)
        rows = [fx[st.index(nm)] for nm in self.eq_states]
        need_h = bool(self.eq_outputs or self.ineq_outputs)
        hy = model.functions.h(x, u, dist, w, p, 0.0) if need_h else ca.SX(0, 1)
        rows += [hy[model.outputs.index(nm)] for nm in self.eq_outputs]
        targets = c[k:]
        g = (ca.vertcat(*rows) - targets) if rows else ca.SX(0, 1)
        J = ca.jacobian(g, z)
        self.n_values = int(c.numel())
        ineq = (
            ca.vertcat(*[hy[model.outputs.index(nm)] for nm in self.ineq_outputs])
            if self.ineq_outputs
            else ca.SX(0, 1)
        )
        # The IPOPT problem is built from these interpreted Functions (never JIT-compiled: IPOPT is the
        # slow path and its own derivative functions would need compiling too).
        # Common subexpressions merged once (casadi.cse: fewer instructions -- the table lookups several
        # coefficients share, the nominal values J shares with g; results agree to rounding, ~1e-16 rel.)
        gJ_cse = ca.cse([g, ca.densify(J)])  # (one merge; the residual function takes g's part of it)
        self.g_function = ca.Function("trim_g", [z, c], [gJ_cse[0]])
        self.gJ_function = ca.Function("trim_gJ", [z, c], gJ_cse)
        self.ineq_function = ca.Function("trim_ineq", [z, c], [ineq])
        hfull = model.functions.h(x, u, dist, w, p, 0.0) if len(model.outputs) else ca.SX(0, 1)
        self._bg = BufferedFunction(self.g_function)
        self._bgJ = BufferedFunction(self.gJ_function)
        self._bineq = BufferedFunction(self.ineq_function)
        # evaluated once per trim: never worth its compile time
        # (and not merged: the point must equal OperatingPoint.from_model's evaluation of f and h exactly)
        self.point_function = casadi_function("trim_point", [z, c], [x, u, p, fx, hfull])
        self._bpoint = BufferedFunction(self.point_function)
        self._nlp_lock = threading.Lock()
        self._newton_lock = threading.Lock()
        self._compiled_newton: BufferedFunction | None = None
        self._compiled_newton_short: BufferedFunction | None = None
        self._newton_function: ca.Function | None = None
        self._newton_maps: dict[tuple[int, int], ca.Function] = {}
        self._newton_solves = 0
        self._nlp_cache: dict[Any, ca.Function] = {}

        # structural check from the sparsity of the exact Jacobian
        sp = J.sparsity()
        colind, row = np.asarray(sp.colind()), np.asarray(sp.row())
        col_nnz = np.diff(colind)
        row_hit = np.zeros(len(self.equations), dtype=bool)
        row_hit[row] = True
        self.dead_equations = tuple(e for e, hit in zip(self.equations, row_hit, strict=True) if not hit)
        self.dead_unknowns = tuple(nm for nm, cnt in zip(self.unknowns, col_nnz, strict=True) if cnt == 0)
        self.structural_rank = int(ca.sprank(sp)) if n and len(self.equations) else 0

        lb, ub = [], []
        for kind, nm in free:
            sig = model.group(KIND_GROUP[kind])[nm]
            lo, hi = sig.lower, sig.upper
            if nm in spec.bounds:
                blo, bhi = spec.bounds[nm]
                lo, hi = max(lo, blo), min(hi, bhi)
                if lo > hi:
                    raise SpecificationError(
                        f"bounds of {nm!r}: the given ({blo}, {bhi}) do not intersect the declared "
                        f"({sig.lower}, {sig.upper})"
                    )
            lb.append(lo)
            ub.append(hi)
        self.lb, self.ub = np.array(lb, dtype=float), np.array(ub, dtype=float)
        self.lb.setflags(write=False)
        self.ub.setflags(write=False)
        self.lb_list, self.ub_list = tuple(self.lb.tolist()), tuple(self.ub.tolist())  # as Python floats
        # warm starts read the free variables straight from an operating point's concat(x, u, p)
        nx, ni = len(model.states), len(model.inputs)
        offset = {"state": 0, "input": nx, "parameter": nx + ni}
        self.warm_index = np.array(
            [offset[kind] + model.group(KIND_GROUP[kind]).index(nm) for kind, nm in free], dtype=int
        )
        self.n_xup = nx + ni + len(par)
        self.unknown_index = FrozenMapping({nm: i for i, nm in enumerate(self.unknowns)})
        self.free_parameter_index = tuple(
            (i, par.index(nm)) for i, (kind, nm) in enumerate(free) if kind == "parameter"
        )
        self.static_guess = _guess.static_guess(self)
        if self.jit:
            self._compile_jit()
        self._p_default = np.array(model.parameter_vector(None), dtype=float)
        self._p_index = {nm: i for i, nm in enumerate(par.names)}
        self._fixed_param_index = np.array([par.index(nm) for nm in self.fixed_params], dtype=int)
        self._point_names = FrozenMapping(point_names(model))
        self._units = FrozenMapping(model.units())
        self._nu0 = np.zeros(len(model.disturbances))
        self._nu0.setflags(write=False)
        self._diagnostics: Diagnostics | None = None
        # parameters whose override triggers guess.check_physical_parameters (it ignores all others)
        self._physical_names = frozenset(_guess.physical_parameter_names(model))
        # specs are frozen: the (spec, c, default guess, scale) of the last one seen are kept (replaced
        # as a whole, so concurrent readers see one consistent tuple)
        self._last: tuple | None = None

    def _compile_jit(self) -> None:
        """Machine code for the residual-and-Jacobian function, cached on disk
        (:func:`flightsym.compiled.jit_compile`); the residual is its first output, so one model
        evaluation is compiled, not two.

        The compiled Newton loop of a square problem calls that machine code from CasADi's virtual machine:
        compiling the loop itself would more than double the compile time (its C is larger than the
        model's) for a few tens of microseconds per solve.
        """
        compiled_gJ = jit_compile([self.gJ_function])[0]
        z, c = ca.MX.sym("z", len(self.unknowns)), ca.MX.sym("c", self.n_values)
        self._bg = BufferedFunction(ca.Function("trim_g", [z, c], [compiled_gJ(z, c)[0]]))
        self._bgJ = BufferedFunction(compiled_gJ)
        if len(self.unknowns) == len(self.equations) and self.unknowns:
            from flightsym.trim.compiled_newton import SHORT_ITERATIONS, newton_function

            self._newton_function = newton_function(self, residual_from_jacobian=True, gJ=compiled_gJ)
            self._compiled_newton = BufferedFunction(self._newton_function)
            short = newton_function(
                self, SHORT_ITERATIONS, residual_from_jacobian=True, gJ=compiled_gJ, point=True
            )
            self._compiled_newton_short = BufferedFunction(short)

    # -- structure ----------------------------------------------------------------------------------
    @staticmethod
    def structure_key(spec: TrimSpec) -> tuple:
        """What must match for a compiled problem to be reused with new values (:attr:`TrimSpec.structure`)."""
        return spec.structure

    def compatible(self, spec: TrimSpec) -> bool:
        """Whether ``spec`` has the same structure (then :meth:`values` can reuse this problem)."""
        return self.structure_key(spec) == self.key

    def equation_unit(self, eq: str) -> str:
        """Unit of a trim equation's residual."""
        return self.equation_units[eq]

    def structure(self) -> Diagnostics:
        """The pre-solve diagnostics: named counts and the structural check (computed once)."""
        if self._diagnostics is None:
            from flightsym.trim.report import structure_diagnostics

            self._diagnostics = structure_diagnostics(self)
        return self._diagnostics

    # -- values -------------------------------------------------------------------------------------
    def values(self, spec: TrimSpec) -> np.ndarray:
        """The value vector ``c`` for a spec of this structure."""
        return self._prepared(spec)[1].copy()

    def _prepared(self, spec: TrimSpec) -> tuple:
        """``(spec, c, default guess, scale)`` of ``spec``, validated and computed once per spec object."""
        last = self._last
        if last is not None and last[0] is spec:
            return last
        if spec is not self.spec:
            if not self.compatible(spec):
                raise SpecificationError(
                    "the specification's structure differs from the compiled trim problem"
                )
            # same structure as the validated self.spec: only the names outside the key and the values
            _validate_values(self.model, spec)
        m = self.model
        # parameter values: the defaults (checked when the model was built) with the spec's overrides,
        # whose names and bounds were checked above; the model's own physical checks run on overrides
        pdef = self._p_default.copy()
        for nm, v in spec.parameters.items():
            pdef[self._p_index[nm]] = v
        if spec.parameters:
            m.check_parameters(pdef)
            if not self._physical_names.isdisjoint(spec.parameters):
                _guess.check_physical_parameters(m, pdef, spec.parameters)
        vals = [spec.fixed[n] for n in self.fixed_states] + [spec.fixed[n] for n in self.fixed_inputs]
        vals += pdef[self._fixed_param_index].tolist()
        vals += [spec.derivatives.get(n, 0.0) for n in self.eq_states]
        vals += [spec.outputs[n] for n in self.eq_outputs]
        c = np.array(vals, dtype=float)
        c.setflags(write=False)
        z0 = _guess.default_guess(self, spec, pdef)
        z0.setflags(write=False)
        scale = np.fmax(1.0, np.abs(z0))  # max(1, |v|); fmax, like max(1.0, nan), gives 1 for NaN
        for nm, v in spec.scale.items():
            i = self.unknown_index.get(nm)
            if i is not None:
                scale[i] = v
        scale.setflags(write=False)
        prepared = (spec, c, z0, scale)
        self._last = prepared
        return prepared

    def scale_of(self, spec: TrimSpec) -> np.ndarray:
        """Variable scales ``s`` of ``spec``: its ``scale`` entries, else ``max(1, |default guess|)``."""
        return self._prepared(spec)[3]

    def default_guess(self, spec: TrimSpec) -> np.ndarray:
        """Initial guess of the free variables: spec guess, ``model.vehicle.trim_guess``, defaults, bounds."""
        return self._prepared(spec)[2].copy()

    def guess(self, spec: TrimSpec, warm: Any = None) -> np.ndarray:
        """Default guess overridden by a warm start (a TrimResult, OperatingPoint or ``{name: value}``)."""
        return _guess.initial_guess(self, spec, warm)

    # -- numerics -----------------------------------------------------------------------------------
    def residual(self, z: np.ndarray, c: np.ndarray) -> np.ndarray:
        """Trim equations ``g(z, c)``."""
        return self._bg(z, c)[0]

    def residual_and_jacobian(self, z: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``g`` and the exact ``∂g/∂z`` (dense)."""
        g, J = self._bgJ(z, c)
        return g, J.reshape(len(self.equations), len(self.unknowns))

    def inequalities(self, z: np.ndarray, c: np.ndarray) -> np.ndarray:
        """Outputs under inequality constraints at ``z``."""
        return self._bineq(z, c)[0]

    def compiled_newton(self) -> BufferedFunction | None:
        """The compiled Newton loop (:mod:`flightsym.trim.compiled_newton`) of a square problem, or None.

        Built on the second request (a problem solved once does not pay its ~0.1-0.2 s build), then kept.
        """
        if len(self.unknowns) != len(self.equations) or not self.unknowns:
            return None
        with self._newton_lock:
            if self._compiled_newton is None:
                self._newton_solves += 1
                if self._newton_solves < 2:
                    return None
                from flightsym.trim.compiled_newton import SHORT_ITERATIONS, newton_function

                if self._newton_function is None:
                    self._newton_function = newton_function(self)
                # the short loop (what a warm trim runs) also returns the point values at its end
                self._compiled_newton_short = BufferedFunction(
                    newton_function(self, SHORT_ITERATIONS, point=True)
                )
                self._compiled_newton = BufferedFunction(self._newton_function)
            return self._compiled_newton

    def compiled_newton_short(self) -> BufferedFunction | None:
        """The compiled Newton loop of at most
        :data:`~flightsym.trim.compiled_newton.SHORT_ITERATIONS` iterations, built together with
        :meth:`compiled_newton` (None before): tried first, its iterations are the full loop's."""
        return self._compiled_newton_short

    def newton_map(self, n: int, threads: int) -> ca.Function:
        """The compiled Newton loop mapped over ``n`` problems with ``threads`` threads (cached per size)."""
        key = (int(n), int(threads))
        with self._newton_lock:
            fun = self._newton_maps.get(key)
            if fun is None:
                if self._newton_function is None:
                    from flightsym.trim.compiled_newton import newton_function

                    self._newton_function = newton_function(self)
                fun = self._newton_function.map(int(n), "thread", int(threads))
                self._newton_maps = (
                    {**self._newton_maps, key: fun} if len(self._newton_maps) < 8 else {key: fun}
                )
            return fun

    def point_values(self, z: np.ndarray, c: np.ndarray) -> list[np.ndarray]:
        """``[x, u, p, dζ/dt, y]`` at ``z`` (one compiled evaluation)."""
        return self._bpoint(z, c)

    def newton(
        self, z0: np.ndarray, c: np.ndarray, tol: float, max_iter: int
    ) -> tuple[np.ndarray, int, bool]:
        """Bounded damped Gauss-Newton from ``z0`` (scales of :attr:`spec`); ``(z, iterations, converged)``."""
        from flightsym.trim.newton import newton

        out = newton(self, z0, c, self.scale_of(self.spec), tol, max_iter)
        return out.z, out.iterations, out.converged

    def ipopt(
        self, z0: np.ndarray, c: np.ndarray, tol: float, max_iter: int, use_objective: bool
    ) -> tuple[np.ndarray, int, bool, str]:
        """IPOPT solve (bounds of :attr:`spec`); returns ``(z, iterations, solver_success, status)``."""
        from flightsym.trim.ipopt import solve_ipopt

        return solve_ipopt(self, self.spec, z0, c, self.scale_of(self.spec), max_iter, use_objective)

    def operating_point(
        self, z: np.ndarray, c: np.ndarray, spec: TrimSpec, values: Sequence[np.ndarray] | None = None
    ) -> OperatingPoint:
        """The :class:`OperatingPoint` at free variables ``z`` with values ``c`` (of ``spec``).

        States, inputs, parameters, state derivatives and outputs come from one compiled evaluation
        (``values``: that evaluation's ``[x, u, p, xdot, y]`` at this ``z`` and ``c`` when the caller has
        it, as the compiled Newton loop returns it); a non-finite ``z`` goes through
        :meth:`OperatingPoint.from_model`, which reports it by name.
        """
        if not all(map(math.isfinite, z.tolist())):  # (on a dozen numbers: cheaper than numpy's test)
            xs, us, ps = self.named_values(spec, z)
            return OperatingPoint.from_model(self.model, xs, us, None, ps)
        x, u, p, xdot, y = self._bpoint(z, c) if values is None else values
        return OperatingPoint._trusted(
            self.model.name, x, u, self._nu0, p, 0.0, xdot, y, self._point_names, self._units
        )

    def named_values(self, spec: TrimSpec, z: np.ndarray) -> tuple[dict, dict, dict]:
        """``(states, inputs, parameters)`` by name at free variables ``z``."""
        m = self.model
        zi = dict(zip(self.unknowns, map(float, z), strict=True))
        x = {n: zi[n] if self.kinds.get(n) == "state" else spec.fixed[n] for n in m.states.names}
        u = {n: zi[n] if self.kinds.get(n) == "input" else spec.fixed[n] for n in m.inputs.names}
        p = dict(spec.parameters)
        for n in spec.free_parameters:
            p[n] = zi[n]
        return x, u, p


def _check_variable_names(
    spec: TrimSpec, field_names: tuple[str, ...], st: SignalGroup, inp: SignalGroup, par: SignalGroup
) -> None:
    """The names of ``spec``'s per-variable fields ``field_names`` are states, inputs or free parameters."""
    for field_name in field_names:
        for nm in getattr(spec, field_name):
            if nm in par and nm not in spec.free_parameters:
                raise SpecificationError(
                    f"{field_name} given for parameter {nm!r}, which is not free (list it in free_parameters)"
                )
            if nm not in st and nm not in inp and nm not in par:
                raise UnknownSignalError(
                    nm, f"{field_name} variable", st.names + inp.names + spec.free_parameters
                )


def _check_values_in_bounds(spec: TrimSpec, st: SignalGroup, inp: SignalGroup, par: SignalGroup) -> None:
    """The fixed values and parameter values of ``spec`` lie within their signals' bounds."""
    for nm, v in spec.fixed.items():
        sig = st[nm] if nm in st else inp[nm]
        if not (sig.lower <= v <= sig.upper):
            raise SpecificationError(
                f"fixed value {v} of {nm!r} lies outside its bounds [{sig.lower}, {sig.upper}] [{sig.unit}]"
            )
    for nm, v in spec.parameters.items():
        sig = par[nm]
        if not (sig.lower <= v <= sig.upper):
            raise SpecificationError(
                f"parameter {nm!r} = {v} lies outside its bounds [{sig.lower}, {sig.upper}] [{sig.unit}]"
            )


def validate_spec(model: Model, spec: TrimSpec) -> None:
    """Check every name and fixed value of ``spec`` against ``model`` (errors name the offending item)."""
    st, inp, par, out = model.states, model.inputs, model.parameters, model.outputs
    for nm in spec.fixed:
        if nm not in st and nm not in inp:
            if nm in par:
                raise SpecificationError(f"{nm!r} is a parameter: set it through parameters, not fixed")
            raise UnknownSignalError(nm, "state or input", st.names + inp.names)
    for nm in list(spec.parameters) + list(spec.free_parameters):
        par.index(nm)
    _check_variable_names(spec, ("guess", "bounds", "scale", "objective"), st, inp, par)
    for nm in list(spec.derivatives) + list(spec.ignore):
        st.index(nm)
    for nm in list(spec.outputs) + list(spec.output_bounds):
        out.index(nm)
    _check_values_in_bounds(spec, st, inp, par)


def _validate_values(model: Model, spec: TrimSpec) -> None:
    """:func:`validate_spec` for a spec whose structure key equals that of a validated one.

    The key fixes the names of the fixed values, free parameters, ignored states, outputs, output bounds,
    objective and bounds; what remains to check are the parameter, guess, scale and derivative names and
    every value against its bounds (the same checks and messages as :func:`validate_spec`).
    """
    _validate_names(model, spec)
    _check_values_in_bounds(spec, model.states, model.inputs, model.parameters)


def _validate_names(model: Model, spec: TrimSpec) -> None:
    """The name checks of :func:`_validate_values`: parameter, guess, scale and derivative names."""
    st, inp, par = model.states, model.inputs, model.parameters
    for nm in spec.parameters:
        par.index(nm)
    _check_variable_names(spec, ("guess", "scale"), st, inp, par)
    for nm in spec.derivatives:
        st.index(nm)


#: Compiled trim problems of plain ``flightsym.trim`` / ``check`` / ``sweep`` calls, keyed by the model's
#: fingerprint, the specification structure and ``jit`` (64 entries, least recently used evicted).
PROBLEMS: CompiledCache[TrimProblem] = CompiledCache("trim problems", maxsize=64)


def cached_problem(
    model: Model, spec: TrimSpec, *, jit: bool = False, key: tuple | None = None
) -> TrimProblem:
    """The compiled problem for ``model`` and the structure of ``spec`` (built once, then from :data:`PROBLEMS`).

    The returned problem may have been compiled from another spec of the same structure, or from an equal
    model object (same fingerprint): values always come from the spec passed to the solver.  ``key`` is
    ``TrimProblem.structure_key(spec)`` when the caller has it already.
    """
    if not isinstance(model, Model):
        raise SpecificationError(f"trim needs a flightsym Model, got {type(model).__name__}")
    structure = TrimProblem.structure_key(spec) if key is None else key
    return PROBLEMS.get(model, (structure, bool(jit)), lambda: TrimProblem(model, spec, jit=jit))
