"""Trim diagnostics: what was solved, whether it could be, and what happened.

Before solving, :class:`Diagnostics` records the named unknowns and equations and a structural check from
the sparsity of the trim Jacobian ``∂g/∂z``: equations that no free variable can affect (``dead_equations``)
and free variables that affect no equation (``dead_unknowns``), plus the structural rank.  After solving it
adds the residual of every equation by name, the active bounds, the condition number of the trim Jacobian
and, for a failure, the nearest (bounded) least-squares point and the equations left unsatisfied.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

from flightsym._json import finite_or_none
from flightsym.model import FrozenMapping

__all__ = ["Diagnostics"]

#: Mapping-valued fields of :class:`Diagnostics` (stored as read-only mappings).
_MAPPINGS = (
    "unknown_kinds",
    "residuals",
    "active_bounds",
    "bound_values",
    "nearest",
    "non_finite",
    "non_finite_point",
)


@dataclass(frozen=True)
class Diagnostics:
    """Everything known about one trim problem and its solution.

    Attributes
    ----------
    unknowns : tuple of str
        Free variables in solver order.
    unknown_kinds : mapping
        ``{name: "state" | "input" | "parameter"}``.
    equations : tuple of str
        Equality constraints (``der(NAME)``, ``out(NAME)``).
    inequalities : tuple of str
        Output inequality constraints.
    dead_equations, dead_unknowns : tuple of str
        Structural defects found from the Jacobian sparsity.
    flat_unknowns : tuple of str
        For a failure: free variables that do appear in the equations but whose Jacobian column is exactly
        zero at the returned point, so that no equation responds to them there (a throttle whose effect a
        switch has cut off, a control that only acts through a saturated or disconnected path).
    structural_rank : int
        Structural rank of the trim Jacobian.
    residuals : mapping
        Residual of every equation by name at the returned point (model units).
    active_bounds : mapping
        ``{name: "lower" | "upper"}`` for free variables on a bound.
    condition_number : float
        2-norm condition number of the trim Jacobian at the returned point (``inf`` if rank deficient).
    unsatisfied : tuple of str
        Equations whose residual exceeds the tolerance.
    nearest : mapping
        For a failure: the free variables at the nearest least-squares point (bounds honoured).
    solver : str
        ``"newton"`` (bounded damped Gauss-Newton) or ``"ipopt"``.
    notes : tuple of str
        Human-readable remarks (structural warnings, fall-backs taken).
    non_finite : mapping
        For a trim whose model evaluations became NaN or infinite: ``{name: "nan" | "inf" | "-inf"}`` of
        the equations (``der(VT)``), Jacobian entries (``d der(VT)/d alpha``), state derivatives
        (``xdot(VT)``) and outputs affected; empty otherwise.
    non_finite_point : mapping
        The free variables at which those values were non-finite.
    """

    unknowns: tuple[str, ...] = ()
    unknown_kinds: Mapping[str, str] = field(default_factory=dict)
    equations: tuple[str, ...] = ()
    inequalities: tuple[str, ...] = ()
    dead_equations: tuple[str, ...] = ()
    dead_unknowns: tuple[str, ...] = ()
    flat_unknowns: tuple[str, ...] = ()
    structural_rank: int = 0
    residuals: Mapping[str, float] = field(default_factory=dict)
    active_bounds: Mapping[str, str] = field(default_factory=dict)
    bound_values: Mapping[str, float] = field(default_factory=dict)
    condition_number: float = math.nan
    unsatisfied: tuple[str, ...] = ()
    nearest: Mapping[str, float] = field(default_factory=dict)
    solver: str = ""
    tolerance: float = math.nan
    notes: tuple[str, ...] = ()
    non_finite: Mapping[str, str] = field(default_factory=dict)
    non_finite_point: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in _MAPPINGS:
            object.__setattr__(self, name, FrozenMapping(getattr(self, name)))

    @property
    def n_unknowns(self) -> int:
        """Number of free variables."""
        return len(self.unknowns)

    @property
    def n_equations(self) -> int:
        """Number of equality constraints."""
        return len(self.equations)

    @property
    def structurally_sound(self) -> bool:
        """No dead equation, no dead unknown, and full structural rank."""
        return (
            not self.dead_equations
            and not self.dead_unknowns
            and self.structural_rank == min(self.n_unknowns, self.n_equations)
        )

    def updated(self, **changes: Any) -> Diagnostics:
        """A copy with some fields replaced (unknown field names raise ``TypeError``, as ``replace``)."""
        unknown = set(changes) - _FIELDS
        if unknown:
            return replace(self, **changes)  # raises, naming the field
        new = object.__new__(Diagnostics)
        new.__dict__.update(self.__dict__)
        for name, value in changes.items():
            object.__setattr__(new, name, FrozenMapping(value) if name in _MAPPINGS else value)
        return new

    def with_deferred(
        self, compute: Callable[[], Mapping[str, Any]], deferred: tuple[str, ...], **changes: Any
    ) -> Diagnostics:
        """A copy with ``changes`` whose fields ``deferred`` are ``compute()[name]``, evaluated on first read.

        A converged trim does not pay for what nobody reads (the singular values of its Jacobian, the
        bound and tolerance bookkeeping): the first read of any deferred field calls ``compute()`` once
        and keeps its values, which are the ones the eager path stores.  The copy reads, compares, prints,
        pickles and copies like the eager object.
        """
        unknown = (set(changes) | set(deferred)) - _FIELDS
        if unknown:
            raise TypeError(f"Diagnostics has no field(s) {sorted(unknown)}")
        new = object.__new__(_DeferredDiagnostics)
        d = new.__dict__
        d.update(self.__dict__)
        for name, value in changes.items():  # a read-only mapping given is shared, not copied
            d[name] = (
                FrozenMapping(value) if name in _MAPPINGS and type(value) is not FrozenMapping else value
            )
        for name in deferred:
            d.pop(name, None)
        d["_source"] = (compute, deferred)
        return new

    def counts(self) -> str:
        """``"10 unknowns (alpha, ...), 10 equations (der(V), ...)"``."""
        return (
            f"{self.n_unknowns} unknowns ({', '.join(self.unknowns) or 'none'}), "
            f"{self.n_equations} equations ({', '.join(self.equations) or 'none'})"
            + (f", {len(self.inequalities)} inequalities" if self.inequalities else "")
        )

    def describe_bounds(self) -> str:
        """``"elevator at its lower bound -0.349"`` for each active bound."""
        return ", ".join(
            f"{n} ({self.unknown_kinds.get(n, '?')}) at its {side} bound {self.bound_values.get(n, math.nan):.6g}"
            for n, side in self.active_bounds.items()
        )

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready representation (non-finite numbers become ``None``)."""
        return {
            "unknowns": list(self.unknowns),
            "unknown_kinds": dict(self.unknown_kinds),
            "n_unknowns": self.n_unknowns,
            "equations": list(self.equations),
            "n_equations": self.n_equations,
            "inequalities": list(self.inequalities),
            "dead_equations": list(self.dead_equations),
            "dead_unknowns": list(self.dead_unknowns),
            "flat_unknowns": list(self.flat_unknowns),
            "structural_rank": self.structural_rank,
            "residuals": {k: finite_or_none(v) for k, v in self.residuals.items()},
            "active_bounds": dict(self.active_bounds),
            "condition_number": finite_or_none(self.condition_number),
            "unsatisfied": list(self.unsatisfied),
            "nearest": {k: finite_or_none(v) for k, v in self.nearest.items()},
            "solver": self.solver,
            "tolerance": finite_or_none(self.tolerance),
            "notes": list(self.notes),
            "non_finite": dict(self.non_finite),
            "non_finite_point": {k: finite_or_none(v) for k, v in self.non_finite_point.items()},
        }

    def summary(self) -> str:
        """A multi-line readable account."""
        lines = [self.counts()]
        if self.dead_equations:
            lines.append(f"equations no free variable affects: {', '.join(self.dead_equations)}")
        if self.dead_unknowns:
            lines.append(f"free variables that affect no equation: {', '.join(self.dead_unknowns)}")
        if self.flat_unknowns:
            lines.append(f"free variables no equation responds to here: {', '.join(self.flat_unknowns)}")
        if self.residuals:
            worst = max(self.residuals.values(), key=abs, default=0.0)
            lines.append(
                f"max |residual| {abs(worst):.3g} (tolerance {self.tolerance:.3g}); "
                f"condition number {self.condition_number:.3g}"
            )
        if self.active_bounds:
            lines.append(f"active bounds: {self.describe_bounds()}")
        if self.unsatisfied:
            lines.append(
                "unsatisfied: " + ", ".join(f"{e} = {self.residuals[e]:.3g}" for e in self.unsatisfied)
            )
        if self.non_finite:
            lines.append("non-finite: " + ", ".join(f"{k} = {v}" for k, v in self.non_finite.items()))
        lines.extend(self.notes)
        return "\n".join(lines)


_FIELDS = frozenset(f.name for f in fields(Diagnostics))


class _DeferredDiagnostics(Diagnostics):
    """:class:`Diagnostics` some of whose fields are computed on first access (see
    :meth:`Diagnostics.with_deferred`); equal to, and shown as, the eager object."""

    def _materialize(self) -> None:
        d = self.__dict__
        source = d.get("_source")
        if source is None:  # another thread finished meanwhile (it stores the values first)
            return
        compute, deferred = source
        values = compute()  # concurrent first readers may both compute them: the same values
        missing = [name for name in deferred if name not in values]
        if missing:
            raise TypeError(f"deferred diagnostics: the computation returned no {missing}")
        d.update(
            {name: FrozenMapping(values[name]) if name in _MAPPINGS else values[name] for name in deferred}
        )
        d.pop("_source", None)

    def updated(self, **changes: Any) -> Diagnostics:
        self._materialize()
        plain = object.__new__(Diagnostics)
        plain.__dict__.update({k: v for k, v in self.__dict__.items() if k != "_source"})
        return plain.updated(**changes)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Diagnostics):
            return NotImplemented
        return all(getattr(self, f) == getattr(other, f) or _both_nan(self, other, f) for f in _FIELDS)

    __hash__ = Diagnostics.__hash__

    def __repr__(self) -> str:
        return repr(self.updated())  # shown as the public class, with the values computed

    def __reduce_ex__(self, protocol: Any) -> Any:
        return _plain_diagnostics, (dict(self.updated().__dict__),)  # pickled as the plain, eager object


def _deferred_field(name: str) -> property:
    def get(self: _DeferredDiagnostics) -> Any:
        d = self.__dict__
        try:
            return d[name]
        except KeyError:
            self._materialize()
            return d[name]

    def put(self: _DeferredDiagnostics, value: Any) -> None:  # dataclass __init__ (``dataclasses.replace``)
        self.__dict__[name] = value

    return property(get, put, doc=f"The ``{name}`` field (computed on first access when deferred).")


for _name in sorted(_FIELDS):
    setattr(_DeferredDiagnostics, _name, _deferred_field(_name))
del _name


def _plain_diagnostics(state: dict[str, Any]) -> Diagnostics:
    """A :class:`Diagnostics` with the given field values (unpickling a deferred one)."""
    new = object.__new__(Diagnostics)
    new.__dict__.update(state)
    return new


def _both_nan(a: Diagnostics, b: Diagnostics, name: str) -> bool:
    x, y = getattr(a, name), getattr(b, name)
    return isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y)
