"""Roll-rate autopilot design (reference chapter Example 2.2, eqs. 2.127-2.132).

Plant: single-axis roll-rate dynamics ``J_xx ṗ = L_p p + L_f δ_f`` (eq. 2.127), with rolling-moment
damping ``L_p`` and control derivative ``L_f`` of the fins, ailerons or exhaust vanes (dimensional,
moment per rad/s and per rad).  Control law ``δ_f = -K p`` (eq. 2.129) gives the closed-loop response
``p(t) = p(0) exp(t (L_p - K L_f)/J_xx)`` (eq. 2.130) and the 2 % settling time
``t_s = J_xx ln(0.02)/(L_p - K L_f)`` (eq. 2.131; the printed equation carries an extra minus sign, which
would make ``t_s`` negative for a stable loop — the sign used here is the one that solves
``|p(t_s)| = 0.02 |p(0)|`` from eq. 2.130).  The deflection limit for an expected disturbance
``|p(0)|`` caps the gain, ``K ≤ δ_max/|p(0)|`` (eq. 2.132); when the settling requirement needs more, the
design says so and reports the fastest settling achievable within the limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from flightsym.errors import SpecificationError

__all__ = ["RollPlant", "RollAutopilotDesign", "design_roll_autopilot", "SETTLING_FRACTION"]

#: The settling band of eq. 2.131: within ±2 % of the initial disturbance.
SETTLING_FRACTION = 0.02


@dataclass(frozen=True)
class RollPlant:
    """Roll-rate plant of eq. 2.127.

    Parameters
    ----------
    Jxx : float [mass*length^2]
        Roll moment of inertia (> 0).
    Lp : float [force*length*s/rad]
        Roll damping derivative ∂L/∂p (usually < 0).
    Lf : float [force*length/rad]
        Roll control derivative ∂L/∂δ_f (non-zero).
    source : str
        Where the numbers come from (a linearization, a table...).
    """

    Jxx: float
    Lp: float
    Lf: float
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("Jxx", "Lp", "Lf"):
            v = float(getattr(self, name))
            if not math.isfinite(v):
                raise SpecificationError(f"roll plant {name} must be finite, got {v}")
            object.__setattr__(self, name, v)
        if self.Jxx <= 0:
            raise SpecificationError(f"roll plant Jxx must be positive, got {self.Jxx}")
        if self.Lf == 0:
            raise SpecificationError("roll plant control derivative Lf is zero: roll is not controllable")

    @classmethod
    def from_linear(cls, A_pp: float, B_pf: float, Jxx: float, source: str = "") -> RollPlant:
        """From a linear model's roll-rate entries ``A[p, p] = L_p/J_xx`` and ``B[p, δ] = L_f/J_xx``."""
        return cls(Jxx=Jxx, Lp=A_pp * Jxx, Lf=B_pf * Jxx, source=source)

    @property
    def open_loop_pole(self) -> float:
        """Open-loop roll-subsidence pole ``L_p/J_xx`` [1/s]."""
        return self.Lp / self.Jxx

    def closed_loop_pole(self, K: float) -> float:
        """Closed-loop pole ``(L_p - K L_f)/J_xx`` [1/s] (eq. 2.130)."""
        return (self.Lp - K * self.Lf) / self.Jxx

    def settling_time(self, K: float) -> float:
        """2 % settling time of eq. 2.131 [s] (``inf`` when the loop is not stable)."""
        pole = self.closed_loop_pole(K)
        return math.inf if pole >= 0 else math.log(SETTLING_FRACTION) / pole

    def gain_for_settling_time(self, ts: float) -> float:
        """The gain K that gives settling time ``ts`` (eq. 2.131 solved for K)."""
        return (self.Lp - self.Jxx * math.log(SETTLING_FRACTION) / ts) / self.Lf


@dataclass(frozen=True)
class RollAutopilotDesign:
    """Result of :func:`design_roll_autopilot` (frozen)."""

    plant: RollPlant
    K: float
    required_settling_time: float
    settling_time: float
    closed_loop_pole: float
    max_deflection: float | None
    deflection_limit: float | None
    p0: float | None
    meets_settling: bool
    meets_deflection: bool
    message: str
    closed_loop: Any = field(repr=False)  # control.StateSpace, roll rate p in and out
    response_t: np.ndarray = field(repr=False)
    response_p: np.ndarray = field(repr=False)
    response_delta: np.ndarray = field(repr=False)

    @property
    def feasible(self) -> bool:
        """Both the settling time and the deflection limit are met."""
        return self.meets_settling and self.meets_deflection

    def analytic_response(self, t: Any, p0: float | None = None) -> np.ndarray:
        """Closed-loop roll rate ``p(t)`` of eq. 2.130."""
        p_init = self.p0 if p0 is None else p0
        if p_init is None:
            raise SpecificationError("give p0: the design was made without an expected disturbance")
        return p_init * np.exp(np.asarray(t, dtype=float) * self.closed_loop_pole)


def design_roll_autopilot(
    plant: RollPlant,
    settling_time: float,
    *,
    p0: float | None = None,
    deflection_limit: float | None = None,
    t_final: float | None = None,
) -> RollAutopilotDesign:
    """Choose the roll-rate feedback gain K of eq. 2.129 for a 2 % settling time.

    Parameters
    ----------
    plant : RollPlant
    settling_time : float [s]
        Required 2 % settling time (eq. 2.131).
    p0 : float, optional [rad/s]
        Expected roll-rate disturbance magnitude |p(0)| for the deflection check (eq. 2.132).
    deflection_limit : float, optional [rad]
        δ_max; requires ``p0``.
    t_final : float, optional [s]
        Length of the simulated closed-loop response (default three settling times).

    Returns
    -------
    RollAutopilotDesign
        When the required gain would exceed δ_max/|p(0)|, the gain is set to that limit, ``meets_settling``
        is False and ``message`` states the fastest settling time achievable within the limit.
    """
    ts = float(settling_time)
    if not math.isfinite(ts) or ts <= 0:
        raise SpecificationError(f"settling_time must be a positive number of seconds, got {settling_time!r}")
    if deflection_limit is not None:
        if p0 is None:
            raise SpecificationError("a deflection_limit needs the expected disturbance p0 (eq. 2.132)")
        if not deflection_limit > 0:
            raise SpecificationError(f"deflection_limit must be positive, got {deflection_limit!r}")
    if p0 is not None and (not math.isfinite(p0) or p0 == 0):
        raise SpecificationError(f"p0 must be a finite non-zero roll rate, got {p0!r}")
    K_req = plant.gain_for_settling_time(ts)
    K = K_req
    meets_settling, meets_deflection = True, True
    notes = []
    if K_req < 0:
        # The open loop already settles faster than required: no feedback is needed (K = 0 keeps it).
        K = 0.0
        notes.append(f"the open loop settles in {plant.settling_time(0.0):.4g} s; no feedback needed (K = 0)")
    if deflection_limit is not None:
        K_max = deflection_limit / abs(p0)  # type: ignore[arg-type]
        if K > K_max:
            K = K_max
            meets_settling = False
            notes.append(
                f"required K = {K_req:.4g} exceeds the deflection limit K <= {K_max:.4g} (eq. 2.132); "
                f"the fastest settling within the limit is {plant.settling_time(K_max):.4g} s "
                f"(required {ts:.4g} s)"
            )
    achieved = plant.settling_time(K)
    if achieved > ts * (1 + 1e-12) and not notes:
        meets_settling = False
    pole = plant.closed_loop_pole(K)
    if pole >= 0:
        raise SpecificationError(f"the closed loop is unstable with K = {K:.4g} (pole {pole:.4g} 1/s)")
    max_defl = abs(K * p0) if p0 is not None else None
    if deflection_limit is not None and max_defl is not None and max_defl > deflection_limit * (1 + 1e-12):
        meets_deflection = False
    closed = control.ss(
        [[pole]],
        [[1.0 / plant.Jxx]],
        [[1.0]],
        [[0.0]],
        states=["p"],
        inputs=["L_dist"],
        outputs=["p"],
        name="roll_loop",
    )
    tf_end = t_final if t_final is not None else 3.0 * achieved
    t = np.linspace(0.0, tf_end, 301)
    resp = control.initial_response(closed, T=t, X0=[p0 if p0 is not None else 1.0])
    p = np.asarray(resp.outputs, dtype=float).reshape(-1)
    message = "; ".join(notes) if notes else f"K = {K:.4g} gives t_s = {achieved:.4g} s"
    return RollAutopilotDesign(
        plant=plant,
        K=float(K),
        required_settling_time=ts,
        settling_time=achieved,
        closed_loop_pole=pole,
        max_deflection=max_defl,
        deflection_limit=deflection_limit,
        p0=p0,
        meets_settling=meets_settling,
        meets_deflection=meets_deflection,
        message=message,
        closed_loop=closed,
        response_t=t,
        response_p=p,
        response_delta=-K * p,
    )
