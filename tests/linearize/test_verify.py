"""Finite-difference verification report."""

import casadi as ca
import numpy as np
import pytest

from flightsym.errors import SpecificationError
from flightsym.linearize import verify_linearization
from flightsym.model import ModelBuilder


def test_fixture_passes(aircraft, aircraft_trim):
    rep = verify_linearization(aircraft, aircraft_trim)
    assert rep.passed, rep.summary()
    assert rep.max_error < 1e-6
    assert rep.exact_zeros_exact
    assert rep.A_flag.shape == rep.A.shape and rep.B.shape == (9, 4)


def test_kink_is_flagged_and_zeros_exact():
    # f = (2x if x > 0 else x) has a kink at 0: central differences give 1.5, the exact derivative (x <= 0 branch) 1.
    b = ModelBuilder("kink")
    x, y = b.state("x"), b.state("y")
    u = b.input("u")
    b.set_derivative("x", ca.if_else(x > 0, 2 * x, x) + u)
    b.set_derivative("y", ca.sin(y) * 1e3)  # independent of x, u: structural zeros
    rep = verify_linearization(b.build(), {"x": 0.0, "y": 0.7, "u": 0.0})
    assert not rep.passed
    flagged = rep.flagged()
    assert [(e["matrix"], e["row"], e["column"]) for e in flagged] == [("A", "x", "x")]
    assert flagged[0]["fd"] == pytest.approx(1.5)
    assert rep.A[1, 0] == 0.0 and rep.B[1, 0] == 0.0 and not rep.A_structure[1, 0]
    assert rep.exact_zeros_exact
    assert rep.A[1, 1] == pytest.approx(1e3 * np.cos(0.7), rel=1e-15)
    assert "flagged" in rep.summary()


def test_bad_steps(aircraft, aircraft_trim):
    with pytest.raises(SpecificationError, match="steps"):
        verify_linearization(aircraft, aircraft_trim, steps=(0.0,))
    with pytest.raises(SpecificationError, match="tolerances"):
        verify_linearization(aircraft, aircraft_trim, rtol=-1)
