"""Roll autopilot of Example 2.2 (eqs. 2.127-2.132) against its closed forms."""

import math

import numpy as np
import pytest

from flightsym.design.roll import RollPlant, design_roll_autopilot
from flightsym.errors import SpecificationError

# An illustrative small rocket: Jxx = 10 kg m^2, weak damping, fin effectiveness 50 N m/rad.
PLANT = RollPlant(Jxx=10.0, Lp=-2.0, Lf=50.0)


def test_gain_meets_settling_time_closed_form():
    d = design_roll_autopilot(PLANT, 0.5, p0=0.2, deflection_limit=math.radians(30))
    assert d.feasible
    # eq. 2.131 solved for K
    K = (PLANT.Lp - PLANT.Jxx * math.log(0.02) / 0.5) / PLANT.Lf
    assert d.K == pytest.approx(K, rel=1e-14)
    assert d.settling_time == pytest.approx(0.5, rel=1e-12)
    # simulated response (python-control) equals the analytic eq. 2.130
    np.testing.assert_allclose(d.response_p, d.analytic_response(d.response_t), rtol=1e-6, atol=1e-9)
    # 2 % band reached at t_s, not before
    p = d.analytic_response([0.5 * 0.999, 0.5 * 1.001])
    assert abs(p[0]) > 0.02 * 0.2 > abs(p[1])
    assert d.max_deflection == pytest.approx(d.K * 0.2)


def test_deflection_limit_caps_gain_and_reports_fastest_settling():
    limit = math.radians(5)
    d = design_roll_autopilot(PLANT, 0.1, p0=1.0, deflection_limit=limit)
    assert not d.meets_settling and d.meets_deflection and not d.feasible
    assert d.K == pytest.approx(limit / 1.0)  # eq. 2.132
    # eq. 2.131 with the sign that makes t_s positive: t_s = J ln(0.02) / (L_p - K L_f)
    fastest = PLANT.Jxx * math.log(0.02) / (PLANT.Lp - d.K * PLANT.Lf)
    assert d.settling_time == pytest.approx(fastest)
    assert "fastest settling" in d.message and f"{fastest:.4g}" in d.message
    assert np.max(np.abs(d.response_delta)) <= limit * (1 + 1e-9)


def test_open_loop_already_fast_enough():
    d = design_roll_autopilot(RollPlant(Jxx=1.0, Lp=-20.0, Lf=5.0), 2.0, p0=0.1)
    assert d.K == 0.0 and d.feasible and "no feedback" in d.message


def test_from_linear_entries():
    plant = RollPlant.from_linear(A_pp=-0.2, B_pf=5.0, Jxx=10.0)
    assert plant.Lp == pytest.approx(-2.0) and plant.Lf == pytest.approx(50.0)


def test_bad_input():
    with pytest.raises(SpecificationError, match="Jxx must be positive"):
        RollPlant(Jxx=0.0, Lp=-1.0, Lf=1.0)
    with pytest.raises(SpecificationError, match="Lf is zero"):
        RollPlant(Jxx=1.0, Lp=-1.0, Lf=0.0)
    with pytest.raises(SpecificationError, match="settling_time"):
        design_roll_autopilot(PLANT, -1.0)
    with pytest.raises(SpecificationError, match="needs the expected disturbance"):
        design_roll_autopilot(PLANT, 1.0, deflection_limit=0.1)
