"""Thrust-vector rate-feedback gains of Exercise 2.10 (reference chapter §2.7, eqs. 2.62, 2.106-2.107).

An axisymmetric rocket in space (``J_yy = J_zz``, no aerodynamic torque) with pitch and yaw rate
perturbations ``Q, R`` about its equilibrium attitude is controlled through the gimbal angles with the
laws ``ε = -k1 R``, ``μ = -k2 Q``.  The linear rotational kinetics are taken *exactly* from the model
(``flightsym.linearize`` differentiates the model's symbolic equations): ``d(Q, R)/dt = A_r (Q, R) +
B_r (ε, μ)`` with ``A_r, B_r`` the rate rows/columns of the linearization (``A_r`` is zero without spin;
a steady spin ``P0`` adds the gyroscopic coupling ``±(J_yy - J_xx) P0/J_yy``).  With
``K = [[0, k1], [k2, 0]]`` (rows ``ε, μ``; columns ``Q, R``) the closed loop is ``A_cl = A_r - B_r K``.

Stability (Routh–Hurwitz for the characteristic polynomial ``s² + a1 s + a0`` of the 2x2 ``A_cl``): the
loop is asymptotically stable iff ``a1 > 0`` and ``a0 > 0``, where ``a1 = -tr A_cl`` is affine and
``a0 = det A_cl`` bilinear in ``(k1, k2)``; their coefficients are computed exactly from ``A_r, B_r``.
For the model of Exercise 2.10 without spin, ``B_r = b I`` with ``b = l_T T / J_yy`` on (``μ → Q``,
``ε → R``), so ``a1 = b (k1 + k2)``, ``a0 = b² k1 k2``: stable iff ``k1 > 0`` and ``k2 > 0``
(``b > 0``), and for ``k1 = k2 = k`` the response is ``Q(t) = Q0 e^{-b k t}``, ``R(t) = R0 e^{-b k t}``.

The closed-form response for any 2x2 ``A_cl`` uses Sylvester's formula
``e^{A t} = e^{τ t} [c(t) I + s(t) (A - τ I)]`` with ``τ = tr A / 2``, ``Δ = τ² - det A``,
``c = cosh(√Δ t)``, ``s = sinh(√Δ t)/√Δ`` (``cos``/``sin`` with ``√-Δ`` when ``Δ < 0``; ``1, t`` when
``Δ = 0``).  SI or any consistent units; angles in radians, rates in rad/s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from flightsym.design._common import LoopMargins, loop_margins
from flightsym.errors import SpecificationError, UnknownSignalError
from flightsym.linearize.point import LinearModel
from flightsym.linearize.select import select

__all__ = [
    "TVCStabilityConditions",
    "TVCRateFeedbackDesign",
    "tvc_rate_plant",
    "tvc_stability_conditions",
    "design_tvc_rate_feedback",
    "expm2",
]


def _frozen(a: Any, dtype: Any = float) -> np.ndarray:
    arr = np.array(a, dtype=dtype)
    arr.setflags(write=False)
    return arr


def expm2(A: np.ndarray, t: Any) -> np.ndarray:
    """Closed-form ``exp(A t)`` of a real 2x2 matrix (Sylvester's formula); ``t`` scalar or ``(N,)``.

    Returns ``(2, 2)`` or ``(N, 2, 2)``.
    """
    A = np.asarray(A, dtype=float)
    if A.shape != (2, 2):
        raise SpecificationError(f"expm2 needs a 2x2 matrix, got shape {A.shape}")
    tt = np.asarray(t, dtype=float)
    tau = 0.5 * np.trace(A)
    delta = tau**2 - np.linalg.det(A)
    scale = max(abs(tau) ** 2, abs(np.linalg.det(A)), 1e-300)
    if abs(delta) <= 1e-14 * scale:
        c, s = np.ones_like(tt), tt
    elif delta > 0:
        r = math.sqrt(delta)
        c, s = np.cosh(r * tt), np.sinh(r * tt) / r
    else:
        w = math.sqrt(-delta)
        c, s = np.cos(w * tt), np.sin(w * tt) / w
    M = A - tau * np.eye(2)
    e = np.exp(tau * tt)
    return e[..., None, None] * (c[..., None, None] * np.eye(2) + s[..., None, None] * M)


@dataclass(frozen=True)
class TVCStabilityConditions:
    """Closed-form stability conditions of the rate loop ``ε = -k1 R``, ``μ = -k2 Q``.

    Characteristic polynomial ``s² + a1 s + a0`` with ``a1 = c0 + c1 k1 + c2 k2`` and
    ``a0 = d0 + d1 k1 + d2 k2 + d3 k1 k2`` (exact: ``A_cl`` is affine in the gains).

    Attributes
    ----------
    c : tuple (c0, c1, c2) [1/s, 1/(s·gain)]
    d : tuple (d0, d1, d2, d3)
    A, B : ndarray (2, 2)
        The rate plant ``A_r``, ``B_r`` (rows ``Q, R``; columns ``Q, R`` / ``ε, μ``).
    """

    c: tuple[float, float, float]
    d: tuple[float, float, float, float]
    A: np.ndarray = field(repr=False)
    B: np.ndarray = field(repr=False)

    def coefficients(self, k1: float, k2: float) -> tuple[float, float]:
        """``(a1, a0)`` at the gains."""
        c0, c1, c2 = self.c
        d0, d1, d2, d3 = self.d
        return c0 + c1 * k1 + c2 * k2, d0 + d1 * k1 + d2 * k2 + d3 * k1 * k2

    def classify(self, k1: float, k2: float, *, tol: float = 1e-12) -> str:
        """``"asymptotically stable"``, ``"marginally stable"`` (undamped) or ``"unstable"``."""
        a1, a0 = self.coefficients(k1, k2)
        scale = max(1.0, abs(a1), abs(a0))
        if a1 > tol * scale and a0 > tol * scale:
            return "asymptotically stable"
        if abs(a1) <= tol * scale and a0 > tol * scale:
            return "marginally stable"
        return "unstable"

    def is_stable(self, k1: float, k2: float) -> bool:
        """Asymptotic stability (``a1 > 0`` and ``a0 > 0``)."""
        return self.classify(k1, k2) == "asymptotically stable"

    def describe(self) -> str:
        """The two Routh–Hurwitz conditions as text with the model's numbers."""
        c0, c1, c2 = self.c
        d0, d1, d2, d3 = self.d
        return (
            f"a1 = {c0:.6g} + {c1:.6g} k1 + {c2:.6g} k2 > 0  and  "
            f"a0 = {d0:.6g} + {d1:.6g} k1 + {d2:.6g} k2 + {d3:.6g} k1 k2 > 0"
        )


def tvc_rate_plant(
    lin: LinearModel, *, rates: Sequence[str] = ("Q", "R"), gimbals: Sequence[str] = ("epsilon", "mu")
) -> LinearModel:
    """The rate subsystem ``(Q, R)`` driven by the gimbal angles ``(ε, μ)`` of a linearized rocket."""
    if not isinstance(lin, LinearModel):
        raise SpecificationError(f"tvc_rate_plant needs a LinearModel, got {type(lin).__name__}")
    if len(rates) != 2 or len(gimbals) != 2:
        raise SpecificationError(
            f"give two rates (pitch, yaw) and two gimbals (ε, μ), got {rates}, {gimbals}"
        )
    return select(lin, states=list(rates), inputs=list(gimbals), outputs=(), disturbances=())


def tvc_stability_conditions(plant: LinearModel) -> TVCStabilityConditions:
    """Exact coefficients of ``a1(k1, k2)``, ``a0(k1, k2)`` for the 2x2 rate plant (module docstring)."""
    A, B = np.asarray(plant.A, float), np.asarray(plant.B, float)
    if A.shape != (2, 2) or B.shape != (2, 2):
        raise SpecificationError(f"the rate plant must be 2x2 (Q, R; ε, μ), got A {A.shape}, B {B.shape}")

    def coeffs(k1: float, k2: float) -> tuple[float, float]:
        Acl = A - B @ _gain(k1, k2)
        return -float(np.trace(Acl)), float(np.linalg.det(Acl))

    a1_00, a0_00 = coeffs(0.0, 0.0)
    a1_10, a0_10 = coeffs(1.0, 0.0)
    a1_01, a0_01 = coeffs(0.0, 1.0)
    _, a0_11 = coeffs(1.0, 1.0)
    d1, d2 = a0_10 - a0_00, a0_01 - a0_00
    return TVCStabilityConditions(
        c=(a1_00, a1_10 - a1_00, a1_01 - a1_00),
        d=(a0_00, d1, d2, a0_11 - a0_00 - d1 - d2),
        A=_frozen(A),
        B=_frozen(B),
    )


def _gain(k1: float, k2: float) -> np.ndarray:
    """``K`` of ``(ε, μ) = -K (Q, R)``: ε = -k1 R, μ = -k2 Q."""
    return np.array([[0.0, k1], [k2, 0.0]])


@dataclass(frozen=True)
class TVCRateFeedbackDesign:
    """The closed rate loop of Exercise 2.10 (frozen).

    Attributes
    ----------
    k1, k2 : float [rad/(rad/s)]
    K : ndarray (2, 2)
        Rows ``(ε, μ)``, columns ``(Q, R)``.
    plant : LinearModel
        The 2x2 rate plant.
    conditions : TVCStabilityConditions
    classification : str
    closed_loop : control.StateSpace
    eigenvalues : ndarray (complex)
    margins : dict[str, LoopMargins]
        Per-gimbal loop-at-input margins.
    t : ndarray [s]
    response : ndarray (N, 2)
        Closed-form ``(Q, R)`` from ``(Q0, R0)``.
    response_control : ndarray (N, 2)
        python-control ``initial_response`` of the same (an independent evaluation).
    simulation : Trajectory or None
        The nonlinear model with the gimbal laws, when a model was given.
    """

    k1: float
    k2: float
    K: np.ndarray = field(repr=False)
    plant: LinearModel = field(repr=False)
    conditions: TVCStabilityConditions
    classification: str
    closed_loop: Any = field(repr=False)
    eigenvalues: np.ndarray
    margins: Mapping[str, LoopMargins] = field(repr=False)
    t: np.ndarray = field(repr=False)
    response: np.ndarray = field(repr=False)
    response_control: np.ndarray = field(repr=False)
    Q0: float = 0.0
    R0: float = 0.0
    simulation: Any = field(default=None, repr=False)

    def closed_form(self, t: Any, Q0: float | None = None, R0: float | None = None) -> np.ndarray:
        """``(Q, R)(t)`` from Sylvester's closed form (module docstring); ``(N, 2)``."""
        x0 = np.array([self.Q0 if Q0 is None else Q0, self.R0 if R0 is None else R0])
        Acl = np.asarray(self.plant.A) - np.asarray(self.plant.B) @ self.K
        return np.einsum("nij,j->ni", np.atleast_3d(expm2(Acl, np.atleast_1d(t))), x0)


def design_tvc_rate_feedback(
    lin: LinearModel,
    k1: float,
    k2: float,
    *,
    Q0: float = 0.01,
    R0: float = 0.0,
    rates: Sequence[str] = ("Q", "R"),
    gimbals: Sequence[str] = ("epsilon", "mu"),
    t_final: float = 5.0,
    n: int = 201,
    model: Any = None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> TVCRateFeedbackDesign:
    """Close ``ε = -k1 R``, ``μ = -k2 Q`` on the linearized rocket and check it.

    Parameters
    ----------
    lin : LinearModel
        Linearization of the rocket (e.g. ``tvc_rocket`` with ``environment="space"``) at its equilibrium
        attitude (any constant spin ``P0``).
    k1, k2 : float [rad/(rad/s)]
        Gains (finite).
    Q0, R0 : float [rad/s]
        Initial rate perturbations for the response.
    rates, gimbals : pair of str
        Names of the pitch/yaw rate states and the (ε, μ) gimbal inputs.
    t_final : float [s]
    n : int
    model : Model, optional
        The nonlinear model of ``lin``: simulated from the linearization point plus ``(Q0, R0)`` with the
        gimbal laws (``simulation``).
    """
    for name, v in (("k1", k1), ("k2", k2), ("Q0", Q0), ("R0", R0)):
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            raise SpecificationError(f"{name} must be a finite number, got {v!r}")
    if not t_final > 0:
        raise SpecificationError(f"t_final must be positive, got {t_final!r}")
    plant = tvc_rate_plant(lin, rates=rates, gimbals=gimbals)
    cond = tvc_stability_conditions(plant)
    K = _gain(float(k1), float(k2))
    Acl = np.asarray(plant.A) - np.asarray(plant.B) @ K
    ev = np.linalg.eigvals(Acl)
    ev = ev[np.lexsort((ev.imag, ev.real))]
    closed = control.ss(
        Acl,
        plant.B,
        np.eye(2),
        np.zeros((2, 2)),
        states=list(plant.states),
        inputs=list(plant.inputs),
        outputs=list(plant.states),
        name="tvc_rate_loop",
    )
    t = np.linspace(0.0, float(t_final), int(n))
    x0 = np.array([Q0, R0], dtype=float)
    resp_cf = np.einsum("nij,j->ni", expm2(Acl, t), x0)
    resp_ct = np.asarray(control.initial_response(closed, T=t, X0=x0).states, dtype=float).T
    sim = None
    if model is not None:
        sim = _simulate_gimbal_laws(model, plant, lin, K, Q0, R0, t, rates, gimbals, rtol, atol)
    return TVCRateFeedbackDesign(
        k1=float(k1),
        k2=float(k2),
        K=_frozen(K),
        plant=plant,
        conditions=cond,
        classification=cond.classify(k1, k2),
        closed_loop=closed,
        eigenvalues=_frozen(ev, complex),
        margins=dict(loop_margins(plant.A, plant.B, K, plant.inputs)),
        t=_frozen(t),
        response=_frozen(resp_cf),
        response_control=_frozen(resp_ct),
        Q0=float(Q0),
        R0=float(R0),
        simulation=sim,
    )


def _simulate_gimbal_laws(model, plant, lin, K, Q0, R0, t, rates, gimbals, rtol, atol):
    from flightsym.simulate import simulate  # noqa: PLC0415 - analysis layer, imported when used

    op = lin.operating_point
    if op is None:
        raise SpecificationError("the linear model carries no operating point to simulate from")
    for n in rates:
        if n not in model.states.names:
            raise UnknownSignalError(n, "state", model.states.names)
    iq, ir = (model.states.index(n) for n in rates)
    ig = [model.inputs.index(n) for n in gimbals]
    x_op, u_op = np.asarray(op.x, float), np.asarray(op.u, float)
    x0 = x_op.copy()
    x0[iq] += Q0
    x0[ir] += R0

    def law(tt: float, x: np.ndarray) -> np.ndarray:
        u = u_op.copy()
        u[ig] = u_op[ig] - K @ np.array([x[iq] - x_op[iq], x[ir] - x_op[ir]])
        return u

    return simulate(model, x0, law, t + op.t, p=op.parameters, method="scipy-DOP853", rtol=rtol, atol=atol)
