"""Aerodynamic coefficients, forces and moments (reference chapter section 2.7.2, eqs. 2.119-2.123).

Nondimensionalization (eq. 2.123)
---------------------------------
``F_a = qbar S C_F`` and ``tau_a = qbar S l C_tau`` with dynamic pressure ``qbar = rho v^2 / 2``.  The force
coefficients drag ``CD``, side force ``CY`` and lift ``CL`` are wind-axes components (eq. 2.109):
``C_F,wind = (-CD, CY, -CL)``; the moment coefficients ``Cl`` (roll), ``Cm`` (pitch), ``Cn`` (yaw) are
body-axes components (eq. 2.105).  The chapter uses one reference length ``l``; here rolling and yawing
moments use the span ``b`` and the pitching moment the chord ``c`` (``b = c = l`` gives the chapter's form).

Nondimensional motion variables
-------------------------------
``p_hat = p b / 2v``, ``q_hat = q c / 2v``, ``r_hat = r b / 2v``, ``alphadot_hat = alpha_dot c / 2v``,
``betadot_hat = beta_dot b / 2v``, ``u_hat = u / v`` and ``udot_hat = u_dot c / 2v^2`` (``u`` a forward-speed
perturbation, eq. 2.119), with ``alpha``, ``beta`` and the bank angle ``sigma`` in radians and control
deflections (``de``, ``da``, ``dr`` by default) in radians.  They are carried by :class:`AeroVariables`.

Coefficient models
------------------
A coefficient model is a frozen object whose :meth:`~CoefficientModel.evaluate` (or call) maps
:class:`AeroVariables` to :class:`AeroCoefficients`.  Three kinds compose by addition (``m1 + m2`` sums their
contributions coefficient by coefficient):

* :class:`StabilityDerivatives` -- the linear expansion of (eqs. 2.120-2.121) in nondimensional form,
  ``C = C0 + sum_k C_k x_k``, including the aerodynamic-inertia terms in ``u_dot``, ``alpha_dot`` and
  ``beta_dot``.  Those rates enter as explicit variables, so a model builder can pass the state derivatives
  as symbols and obtain an implicit model ``E(x) x_dot = f(x, u)``;
* :class:`TableCoefficients` -- terms ``table(inputs...) [* multiplier]`` of :class:`~flightsym.tables.Table`;
* :class:`ExpressionCoefficients` -- any callable returning CasADi/numpy expressions per coefficient.

Units: SI (Pa, m^2, m, N, N m, rad, rad/s, m/s).  Everything works on numpy arrays and on CasADi SX/MX.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Any

import numpy as np

from flightsym import _backend as B
from flightsym import _validate as chk
from flightsym.errors import (
    MissingSignalError,
    ModelDefinitionError,
    NonFiniteInputError,
    UnknownSignalError,
)
from flightsym.tables import Table
from flightsym.windaxes import C_body_from_wind, aero_force_wind

__all__ = [
    "COEFFICIENTS",
    "MOTION_DERIVATIVES",
    "DEFAULT_CONTROLS",
    "dynamic_pressure",
    "nondimensional_rates",
    "force_wind_from_coefficients",
    "force_body_from_coefficients",
    "moment_body_from_coefficients",
    "AeroCoefficients",
    "AeroVariables",
    "AeroLoads",
    "aero_loads",
    "CoefficientModel",
    "StabilityDerivatives",
    "TableTerm",
    "TableCoefficients",
    "ExpressionCoefficients",
    "CoefficientSum",
]

#: The six aerodynamic coefficients: wind-axes force (drag, side force, lift), body-axes moment.
COEFFICIENTS = ("CD", "CY", "CL", "Cl", "Cm", "Cn")

#: Derivative suffix -> name of the nondimensional variable it multiplies (eqs. 2.120-2.121).
MOTION_DERIVATIVES = MappingProxyType(
    {
        "alpha": "alpha",
        "beta": "beta",
        "u": "u_hat",
        "udot": "udot_hat",
        "alphadot": "alphadot_hat",
        "betadot": "betadot_hat",
        "sigma": "sigma",
        "p": "p_hat",
        "q": "q_hat",
        "r": "r_hat",
    }
)

#: Default control-deflection names: elevator, aileron, rudder [rad].
DEFAULT_CONTROLS = ("de", "da", "dr")


# ----------------------------------------------------------------------------------------------- checks


def _check_finite(name: str, x: Any) -> None:
    if B.is_symbolic(x):
        return
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ModelDefinitionError(
            f"{name} must be a number, array or CasADi expression, got {x!r}"
        ) from None
    if not np.all(np.isfinite(arr)):
        raise NonFiniteInputError(f"{name} must be finite")


# ------------------------------------------------------------------------------ forces and moments


def dynamic_pressure(rho: Any, airspeed: Any) -> Any:
    """Dynamic pressure ``qbar = rho v^2 / 2`` [Pa] (eq. 2.123).

    Parameters
    ----------
    rho : array_like or casadi.SX/MX
        Air density [kg/m^3].
    airspeed : array_like or casadi.SX/MX
        Airspeed [m/s].
    """
    return 0.5 * rho * airspeed * airspeed


def nondimensional_rates(p: Any, q: Any, r: Any, airspeed: Any, b: Any, c: Any) -> tuple[Any, Any, Any]:
    """Nondimensional body rates ``(p b / 2v, q c / 2v, r b / 2v)``.

    Parameters
    ----------
    p, q, r : array_like or casadi.SX/MX
        Roll, pitch and yaw rates [rad/s] (eq. 2.104).
    airspeed : array_like or casadi.SX/MX
        Airspeed [m/s], > 0.
    b, c : array_like or casadi.SX/MX
        Reference span and chord [m], > 0.

    Returns
    -------
    p_hat, q_hat, r_hat : ndarray or casadi scalar
        Dimensionless rates.
    """
    chk.positive("airspeed", airspeed)
    chk.positive("reference span b", b)
    chk.positive("reference chord c", c)
    return p * b / (2 * airspeed), q * c / (2 * airspeed), r * b / (2 * airspeed)


def force_wind_from_coefficients(qbar: Any, S: Any, CD: Any, CY: Any, CL: Any) -> Any:
    """Aerodynamic force in wind axes from coefficients, ``qbar S (-CD, CY, -CL)`` [N] (eqs. 2.109, 2.123).

    Parameters
    ----------
    qbar : array_like or casadi.SX/MX
        Dynamic pressure [Pa].
    S : array_like or casadi.SX/MX
        Reference area [m^2], > 0.
    CD, CY, CL : array_like or casadi.SX/MX
        Drag, side-force and lift coefficients [-].

    Returns
    -------
    F_w : ndarray, shape (..., 3), or casadi 3x1
    """
    chk.positive("reference area S", S)
    qS = qbar * S
    return aero_force_wind(qS * CD, qS * CY, qS * CL)


def force_body_from_coefficients(qbar: Any, S: Any, CD: Any, CY: Any, CL: Any, alpha: Any, beta: Any) -> Any:
    """Aerodynamic force in body axes from coefficients [N] (eqs. 2.108, 2.109, 2.114, 2.123).

    Parameters
    ----------
    qbar, S, CD, CY, CL
        As in :func:`force_wind_from_coefficients`.
    alpha, beta : array_like or casadi.SX/MX
        Angle of attack and sideslip [rad].

    Returns
    -------
    F_b : ndarray, shape (..., 3), or casadi 3x1
    """
    return B.matvec(C_body_from_wind(alpha, beta), force_wind_from_coefficients(qbar, S, CD, CY, CL))


def moment_body_from_coefficients(qbar: Any, S: Any, b: Any, c: Any, Cl: Any, Cm: Any, Cn: Any) -> Any:
    """Aerodynamic moment in body axes, ``qbar S (b Cl, c Cm, b Cn)`` [N m] (eqs. 2.105, 2.123).

    Parameters
    ----------
    qbar : array_like or casadi.SX/MX
        Dynamic pressure [Pa].
    S : array_like or casadi.SX/MX
        Reference area [m^2], > 0.
    b, c : array_like or casadi.SX/MX
        Reference span (roll, yaw) and chord (pitch) [m], > 0; the chapter's single ``l`` is ``b = c = l``.
    Cl, Cm, Cn : array_like or casadi.SX/MX
        Rolling, pitching and yawing moment coefficients [-].

    Returns
    -------
    tau_b : ndarray, shape (..., 3), or casadi 3x1
        ``(L, M, N)`` [N m].
    """
    chk.positive("reference area S", S)
    chk.positive("reference span b", b)
    chk.positive("reference chord c", c)
    qS = qbar * S
    return B.vector([qS * b * Cl, qS * c * Cm, qS * b * Cn])


# ------------------------------------------------------------------------------------ result records


@dataclass(frozen=True)
class AeroCoefficients:
    """The six nondimensional aerodynamic coefficients (eq. 2.123); a coefficient left out is zero.

    Attributes
    ----------
    CD, CY, CL : scalar, ndarray or casadi scalar
        Drag, side-force and lift coefficients (wind axes) [-].
    Cl, Cm, Cn : scalar, ndarray or casadi scalar
        Rolling, pitching and yawing moment coefficients (body axes) [-].
    """

    CD: Any = 0.0
    CY: Any = 0.0
    CL: Any = 0.0
    Cl: Any = 0.0
    Cm: Any = 0.0
    Cn: Any = 0.0

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> AeroCoefficients:
        """Build from ``{name: value}``; names must be among :data:`COEFFICIENTS`.

        Raises
        ------
        UnknownSignalError
            A name that is not an aerodynamic coefficient.
        """
        for key in values:
            if key not in COEFFICIENTS:
                raise UnknownSignalError(key, "aerodynamic coefficient", COEFFICIENTS)
        return cls(**dict(values))

    def as_dict(self) -> dict[str, Any]:
        """``{name: value}`` in the order of :data:`COEFFICIENTS`."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def __add__(self, other: AeroCoefficients) -> AeroCoefficients:
        if not isinstance(other, AeroCoefficients):
            return NotImplemented
        return AeroCoefficients(**{k: getattr(self, k) + getattr(other, k) for k in COEFFICIENTS})


@dataclass(frozen=True)
class AeroLoads:
    """Aerodynamic force and moment produced by :func:`aero_loads`.

    Attributes
    ----------
    force_wind : ndarray (..., 3) or casadi 3x1
        Force in wind axes [N] (eq. 2.109).
    force_body : ndarray (..., 3) or casadi 3x1
        Force in body axes [N] (eq. 2.108 without thrust).
    moment_body : ndarray (..., 3) or casadi 3x1
        Moment ``(L, M, N)`` in body axes [N m] (eq. 2.105).
    """

    force_wind: Any
    force_body: Any
    moment_body: Any


def aero_loads(
    coefficients: AeroCoefficients, qbar: Any, S: Any, b: Any, c: Any, alpha: Any, beta: Any
) -> AeroLoads:
    """Force and moment from a set of coefficients (eqs. 2.108-2.109, 2.114, 2.123).

    Parameters
    ----------
    coefficients : AeroCoefficients
        E.g. the output of a coefficient model.
    qbar : array_like or casadi.SX/MX
        Dynamic pressure [Pa].
    S, b, c : array_like or casadi.SX/MX
        Reference area [m^2], span [m] and chord [m].
    alpha, beta : array_like or casadi.SX/MX
        Angle of attack and sideslip [rad].

    Returns
    -------
    AeroLoads
    """
    k = coefficients
    F_w = force_wind_from_coefficients(qbar, S, k.CD, k.CY, k.CL)
    F_b = B.matvec(C_body_from_wind(alpha, beta), F_w)
    M_b = moment_body_from_coefficients(qbar, S, b, c, k.Cl, k.Cm, k.Cn)
    return AeroLoads(force_wind=F_w, force_body=F_b, moment_body=M_b)


# --------------------------------------------------------------------------------------- variables


@dataclass(frozen=True)
class AeroVariables:
    """Named nondimensional variables a coefficient model reads (module docstring lists the standard ones).

    Build with :meth:`from_values` (already nondimensional) or :meth:`from_dimensional`.  Any further names
    (control deflections, Mach number, table inputs) may be added.  Values may be numbers, numpy arrays or
    CasADi expressions.  ``variables[name]`` raises :class:`MissingSignalError` for a name not supplied, so a
    model that needs, say, ``alphadot_hat`` fails loudly instead of silently assuming zero.
    """

    values: Mapping[str, Any]

    def __post_init__(self) -> None:
        vals = dict(self.values)
        for key, value in vals.items():
            if not isinstance(key, str) or not key:
                raise ModelDefinitionError(
                    f"aerodynamic variable names must be non-empty strings, got {key!r}"
                )
            _check_finite(f"aerodynamic variable {key!r}", value)
        object.__setattr__(self, "values", MappingProxyType(vals))

    @classmethod
    def from_values(cls, **values: Any) -> AeroVariables:
        """Variables given directly, e.g. ``from_values(alpha=0.05, beta=0.0, q_hat=0.01, de=-0.02)``."""
        return cls(values=values)

    @classmethod
    def from_dimensional(
        cls,
        *,
        alpha: Any,
        beta: Any,
        airspeed: Any,
        p: Any,
        q: Any,
        r: Any,
        b: Any,
        c: Any,
        alpha_dot: Any = None,
        beta_dot: Any = None,
        u: Any = None,
        u_dot: Any = None,
        sigma: Any = None,
        controls: Mapping[str, Any] | None = None,
        extra: Mapping[str, Any] | None = None,
    ) -> AeroVariables:
        """Nondimensionalize dimensional motion variables.

        Parameters
        ----------
        alpha, beta : array_like or casadi.SX/MX
            Angle of attack and sideslip [rad].
        airspeed : array_like or casadi.SX/MX
            Airspeed ``v`` [m/s], > 0.
        p, q, r : array_like or casadi.SX/MX
            Body rates [rad/s].
        b, c : array_like or casadi.SX/MX
            Reference span and chord [m], > 0.
        alpha_dot, beta_dot : array_like or casadi.SX/MX, optional
            Rates of angle of attack and sideslip [rad/s] (aerodynamic inertia).  Pass the state derivative
            symbols to obtain an implicit model.  Left out, a model that needs them raises.
        u, u_dot : array_like or casadi.SX/MX, optional
            Forward-speed perturbation [m/s] and its rate [m/s^2] (eq. 2.119).
        sigma : array_like or casadi.SX/MX, optional
            Bank angle [rad] (eq. 2.121).
        controls : mapping, optional
            Control deflections by name [rad], e.g. ``{"de": ..., "da": ..., "dr": ...}``.
        extra : mapping, optional
            Other named variables passed through unchanged (e.g. ``{"mach": ...}``).

        Returns
        -------
        AeroVariables
            With ``alpha, beta, p_hat, q_hat, r_hat`` and, where supplied, ``alphadot_hat, betadot_hat,
            u_hat, udot_hat, sigma`` plus the controls and extras.
        """
        p_hat, q_hat, r_hat = nondimensional_rates(p, q, r, airspeed, b, c)
        values: dict[str, Any] = {
            "alpha": alpha,
            "beta": beta,
            "p_hat": p_hat,
            "q_hat": q_hat,
            "r_hat": r_hat,
        }
        if alpha_dot is not None:
            values["alphadot_hat"] = alpha_dot * c / (2 * airspeed)
        if beta_dot is not None:
            values["betadot_hat"] = beta_dot * b / (2 * airspeed)
        if u is not None:
            values["u_hat"] = u / airspeed
        if u_dot is not None:
            values["udot_hat"] = u_dot * c / (2 * airspeed * airspeed)
        if sigma is not None:
            values["sigma"] = sigma
        for group_name, group in (("control", controls or {}), ("extra variable", extra or {})):
            for key, value in group.items():
                if key in values:
                    raise ModelDefinitionError(
                        f"{group_name} {key!r} clashes with a motion variable of that name"
                    )
                values[key] = value
        return cls(values=values)

    @property
    def names(self) -> tuple[str, ...]:
        """Names of the supplied variables."""
        return tuple(self.values)

    def __getitem__(self, name: str) -> Any:
        try:
            return self.values[name]
        except KeyError:
            raise MissingSignalError([name], "aerodynamic variable") from None

    def __contains__(self, name: object) -> bool:
        return name in self.values


# ---------------------------------------------------------------------------------- coefficient models


class CoefficientModel:
    """Base of the coefficient models: ``model(variables) -> AeroCoefficients``; ``m1 + m2`` composes."""

    def evaluate(self, variables: AeroVariables) -> AeroCoefficients:  # pragma: no cover - interface
        """Coefficients at the given variables."""
        raise NotImplementedError

    def __call__(self, variables: AeroVariables) -> AeroCoefficients:
        if not isinstance(variables, AeroVariables):
            raise ModelDefinitionError(
                f"{type(self).__name__} expects AeroVariables, got {type(variables).__name__}"
            )
        return self.evaluate(variables)

    def __add__(self, other: CoefficientModel) -> CoefficientSum:
        if not isinstance(other, CoefficientModel):
            return NotImplemented
        return CoefficientSum.of(self, other)


def _known_derivative_names(controls: tuple[str, ...]) -> tuple[str, ...]:
    names = []
    for coef in COEFFICIENTS:
        names.append(coef + "0")
        names.extend(f"{coef}_{suffix}" for suffix in (*MOTION_DERIVATIVES, *controls))
    return tuple(names)


@dataclass(frozen=True)
class StabilityDerivatives(CoefficientModel):
    """Linear stability- and control-derivative model (eqs. 2.120-2.122, nondimensional form).

    For every coefficient ``C`` in :data:`COEFFICIENTS`,
    ``C = C0 + C_alpha alpha + C_beta beta + C_u u_hat + C_udot udot_hat + C_alphadot alphadot_hat
    + C_betadot betadot_hat + C_sigma sigma + C_p p_hat + C_q q_hat + C_r r_hat + sum_d C_d d``
    over the control deflections ``d``.  Only the derivatives given are used; the variables they multiply
    must then be present in the :class:`AeroVariables`.

    Build with :meth:`from_dict`, e.g. ``{"CL0": 0.2, "CL_alpha": 5.7, "CL_q": 7.9, "CL_alphadot": 1.7,
    "CL_de": 0.4, "Cm_alpha": -0.6, "Cl_beta": -0.08, "Cl_p": -0.45, "Cn_r": -0.1, "Cn_da": -0.01}``.
    Values are numbers or CasADi symbols (model parameters).

    Attributes
    ----------
    derivatives : mapping
        ``{name: value}`` (read-only).
    controls : tuple of str
        Control-deflection names accepted as derivative suffixes.
    """

    derivatives: Mapping[str, Any]
    controls: tuple[str, ...] = DEFAULT_CONTROLS

    @classmethod
    def from_dict(
        cls, derivatives: Mapping[str, Any], *, controls: Iterable[str] = DEFAULT_CONTROLS
    ) -> StabilityDerivatives:
        """Validated derivative spec.

        Raises
        ------
        UnknownSignalError
            A name that is not ``<coef>0`` or ``<coef>_<variable>`` (the message lists the known names).
        NonFiniteInputError
            A numeric derivative that is NaN or infinite.
        ModelDefinitionError
            A control name that is not an identifier or clashes with a motion-variable suffix.
        """
        return cls(derivatives=dict(derivatives), controls=tuple(controls))

    def __post_init__(self) -> None:
        controls = tuple(self.controls)
        for name in controls:
            if not isinstance(name, str) or not name.isidentifier():
                raise ModelDefinitionError(f"control name {name!r} must be a Python identifier")
            if name in MOTION_DERIVATIVES:
                raise ModelDefinitionError(
                    f"control name {name!r} clashes with a motion-variable derivative suffix"
                )
        if len(set(controls)) != len(controls):
            raise ModelDefinitionError(f"duplicate control names in {controls}")
        known = _known_derivative_names(controls)
        known_set = set(known)
        derivs = dict(self.derivatives)
        for key, value in derivs.items():
            if key not in known_set:
                raise UnknownSignalError(key, "stability derivative", known)
            _check_finite(f"stability derivative {key!r}", value)
        object.__setattr__(self, "controls", controls)
        object.__setattr__(self, "derivatives", MappingProxyType(derivs))

    @staticmethod
    def known_names(controls: Iterable[str] = DEFAULT_CONTROLS) -> tuple[str, ...]:
        """Every derivative name accepted for the given control names."""
        return _known_derivative_names(tuple(controls))

    @property
    def required_variables(self) -> tuple[str, ...]:
        """Names of the :class:`AeroVariables` entries this spec reads."""
        needed: list[str] = []
        for key in self.derivatives:
            _, _, suffix = key.partition("_")
            if suffix:
                var = MOTION_DERIVATIVES.get(suffix, suffix)
                if var not in needed:
                    needed.append(var)
        return tuple(needed)

    def evaluate(self, variables: AeroVariables) -> AeroCoefficients:
        """Coefficients ``C0 + sum C_k x_k`` at ``variables``."""
        totals: dict[str, Any] = {}
        for key, value in self.derivatives.items():
            coef, _, suffix = key.partition("_")
            if not suffix:  # "<coef>0"
                term = value
                coef = key[:-1]
            else:
                term = value * variables[MOTION_DERIVATIVES.get(suffix, suffix)]
            totals[coef] = totals[coef] + term if coef in totals else term
        return AeroCoefficients(**totals)


@dataclass(frozen=True)
class TableTerm:
    """One tabulated contribution ``coefficient += table(inputs...) [* multiplier]``.

    Attributes
    ----------
    coefficient : str
        One of :data:`COEFFICIENTS`.
    table : flightsym.tables.Table
        The table.
    inputs : tuple of str
        Names of the :class:`AeroVariables` entries fed to the table, one per table axis.
    multiplier : str or None
        Optional variable name multiplying the table value (e.g. ``"de"`` for a control effectiveness
        ``Cm_de(alpha) * de``, or ``"q_hat"`` for a damping derivative ``Cm_q(alpha) * q_hat``).
    """

    coefficient: str
    table: Table
    inputs: tuple[str, ...]
    multiplier: str | None = None

    def __post_init__(self) -> None:
        if self.coefficient not in COEFFICIENTS:
            raise UnknownSignalError(self.coefficient, "aerodynamic coefficient", COEFFICIENTS)
        if not isinstance(self.table, Table):
            raise ModelDefinitionError(
                f"table term for {self.coefficient!r}: expected a flightsym.tables.Table, "
                f"got {type(self.table).__name__}"
            )
        inputs = (self.inputs,) if isinstance(self.inputs, str) else tuple(self.inputs)
        if len(inputs) != self.table.ndim:
            raise ModelDefinitionError(
                f"table term for {self.coefficient!r}: table {self.table.name!r} has {self.table.ndim} "
                f"axis/axes {self.table.axis_names} but {len(inputs)} input name(s) {inputs} were given"
            )
        object.__setattr__(self, "inputs", inputs)

    def evaluate(self, variables: AeroVariables) -> Any:
        """The term's value at ``variables``."""
        value = self.table(*[variables[name] for name in self.inputs])
        if self.multiplier is not None:
            value = value * variables[self.multiplier]
        return value


@dataclass(frozen=True)
class TableCoefficients(CoefficientModel):
    """Table-based coefficient model: the sum of its :class:`TableTerm` contributions per coefficient."""

    terms: tuple[TableTerm, ...]

    @classmethod
    def from_terms(cls, terms: Iterable[TableTerm | tuple]) -> TableCoefficients:
        """Build from :class:`TableTerm` objects or ``(coefficient, table, inputs[, multiplier])`` tuples."""
        built = tuple(t if isinstance(t, TableTerm) else TableTerm(*t) for t in terms)
        return cls(terms=built)

    def __post_init__(self) -> None:
        terms = tuple(self.terms)
        for t in terms:
            if not isinstance(t, TableTerm):
                raise ModelDefinitionError(
                    f"TableCoefficients expects TableTerm objects, got {type(t).__name__}"
                )
        object.__setattr__(self, "terms", terms)

    @property
    def required_variables(self) -> tuple[str, ...]:
        """Names of the :class:`AeroVariables` entries the tables read."""
        needed: list[str] = []
        for t in self.terms:
            for name in (*t.inputs, *(() if t.multiplier is None else (t.multiplier,))):
                if name not in needed:
                    needed.append(name)
        return tuple(needed)

    def evaluate(self, variables: AeroVariables) -> AeroCoefficients:
        """Sum of the table terms at ``variables``."""
        totals: dict[str, Any] = {}
        for t in self.terms:
            v = t.evaluate(variables)
            totals[t.coefficient] = totals[t.coefficient] + v if t.coefficient in totals else v
        return AeroCoefficients(**totals)


@dataclass(frozen=True)
class ExpressionCoefficients(CoefficientModel):
    """Coefficients from an arbitrary callable ``function(variables) -> {coefficient: expression}``.

    The callable must be pure (no hidden state) and use operations valid for its inputs (CasADi or
    :mod:`flightsym._backend` helpers to work on both numbers and symbols).  It may return a mapping with any
    subset of :data:`COEFFICIENTS` or an :class:`AeroCoefficients`.

    Attributes
    ----------
    function : callable
        ``AeroVariables -> Mapping[str, expression] | AeroCoefficients``.
    name : str
        Name for error messages.
    """

    function: Callable[[AeroVariables], Any]
    name: str = "expression"

    @classmethod
    def from_callable(
        cls, function: Callable[[AeroVariables], Any], *, name: str = "expression"
    ) -> ExpressionCoefficients:
        """Wrap a callable (see the class docstring)."""
        return cls(function=function, name=name)

    def __post_init__(self) -> None:
        if not callable(self.function):
            raise ModelDefinitionError(f"expression coefficients {self.name!r}: function must be callable")

    def evaluate(self, variables: AeroVariables) -> AeroCoefficients:
        """Call the function and validate its result."""
        out = self.function(variables)
        if isinstance(out, AeroCoefficients):
            return out
        if not isinstance(out, Mapping):
            raise ModelDefinitionError(
                f"expression coefficients {self.name!r}: function must return a mapping of coefficient names "
                f"or AeroCoefficients, got {type(out).__name__}"
            )
        return AeroCoefficients.from_mapping(out)


@dataclass(frozen=True)
class CoefficientSum(CoefficientModel):
    """Sum of coefficient models, coefficient by coefficient."""

    models: tuple[CoefficientModel, ...]

    @classmethod
    def of(cls, *models: CoefficientModel) -> CoefficientSum:
        """Sum of ``models`` (nested sums are flattened)."""
        flat: list[CoefficientModel] = []
        for m in models:
            if isinstance(m, CoefficientSum):
                flat.extend(m.models)
            else:
                flat.append(m)
        return cls(models=tuple(flat))

    def __post_init__(self) -> None:
        models = tuple(self.models)
        if not models:
            raise ModelDefinitionError("CoefficientSum needs at least one model")
        for m in models:
            if not isinstance(m, CoefficientModel):
                raise ModelDefinitionError(
                    f"CoefficientSum expects coefficient models, got {type(m).__name__}"
                )
        object.__setattr__(self, "models", models)

    def evaluate(self, variables: AeroVariables) -> AeroCoefficients:
        """Sum of every model's coefficients."""
        total = self.models[0](variables)
        for m in self.models[1:]:
            total = total + m(variables)
        return total
