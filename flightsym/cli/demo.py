"""``flightsym demo``: the main job, end to end on a bundled model."""

from __future__ import annotations

import numpy as np

from flightsym import library
from flightsym.cli.format import print_table
from flightsym.simulate import simulate

__all__ = ["run"]


def run(*, json_output: bool = False) -> int:
    """Torque-free tumbling of an asymmetric rigid body: integrate and check the conserved quantities."""
    model = library.load_model("rigid_body").with_parameters(Jxx=100.0, Jyy=150.0, Jzz=220.0, Jxz=-5.0)
    x0 = dict.fromkeys(model.states.names, 0.0)
    x0.update(P=0.4, Q=0.02, R=-0.3, q4=1.0)
    t = np.linspace(0.0, 100.0, 201)
    traj = simulate(model, x0, None, t)
    H = np.linalg.norm(np.column_stack([traj["Hx"], traj["Hy"], traj["Hz"]]), axis=1)
    T = traj["T_rot"]
    drift_H = float(np.max(np.abs(H - H[0])) / H[0])
    drift_T = float(np.max(np.abs(T - T[0])) / T[0])
    if json_output:
        from flightsym.cli.commands import emit_json

        emit_json(
            {
                "model": model.name,
                "t_final": float(t[-1]),
                "final_state": traj.final_state,
                "angular_momentum_drift": drift_H,
                "energy_drift": drift_T,
            }
        )
        return 0
    print(f"flightsym demo: torque-free rigid body ({model.name}), J = diag(100, 150, 220), Jxz = -5 kg m^2")
    rows = [
        [f"{ti:.0f}", *(traj[n][i] for n in ("P", "Q", "R", "q1", "q2", "q3", "q4"))]
        for i, ti in enumerate(t)
        if i % 40 == 0
    ]
    print_table(["t [s]", "P", "Q", "R", "q1", "q2", "q3", "q4"], rows)
    print(f"relative drift over 100 s: |H| {drift_H:.2e}, rotational energy {drift_T:.2e}")
    return 0
