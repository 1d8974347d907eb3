"""Stability and control derivatives recovered exactly from the fixture aircraft's linear aerodynamics."""

import math

import pytest
from lin_aircraft_fixture import COEFFS, GEOMETRY

from flightsym.errors import SpecificationError
from flightsym.linearize import stability_derivatives
from flightsym.model import ModelBuilder

TOL = 1e-12


def test_nondimensional_recovered_exactly(aircraft, aircraft_trim):
    sd = stability_derivatives(aircraft, aircraft_trim, axes="body")
    d = sd.derivatives
    c = COEFFS
    # coefficient signals differentiated directly (oracle: the values put into the fixture)
    for key, want in (
        ("CL_alpha", c["CLa"]),
        ("CL_q", c["CLq"]),
        ("CL_alphadot", c["CLad"]),
        ("CL_dE", c["CLde"]),
        ("CD_alpha", c["CDa"]),
    ):
        assert d[key] == pytest.approx(want, abs=TOL), key
    # moment coefficients in body axes (Cl, Cm, Cn are body-axis coefficients in the fixture)
    for key, want in (
        ("Cm_alpha", c["Cma"]),
        ("Cm_q", c["Cmq"]),
        ("Cm_alphadot", c["Cmad"]),
        ("Cm_dE", c["Cmde"]),
        ("Cl_beta", c["Clb"]),
        ("Cl_p", c["Clp"]),
        ("Cl_r", c["Clr"]),
        ("Cl_dA", c["Clda"]),
        ("Cl_dR", c["Cldr"]),
        ("Cn_beta", c["Cnb"]),
        ("Cn_p", c["Cnp"]),
        ("Cn_r", c["Cnr"]),
        ("Cn_dA", c["Cnda"]),
        ("Cn_dR", c["Cndr"]),
        ("CY_beta", c["CYb"]),
        ("CY_dR", c["CYdr"]),
    ):
        assert d[key] == pytest.approx(want, abs=TOL), key
    assert sd.units["Cm_q"] == "1" and sd.axes == "body"


def test_dimensional_stability_axes(aircraft, aircraft_trim):
    sd = stability_derivatives(aircraft, aircraft_trim, axes="stability")
    d = sd.derivatives
    c, g = COEFFS, GEOMETRY
    V, al = aircraft_trim["V"], aircraft_trim["alpha"]
    qbar = 0.5 * g["rho"] * V**2
    S, cb, b = g["S"], g["cbar"], g["b"]
    CD = c["CD0"] + c["CDa"] * al
    CL = c["CL0"] + c["CLa"] * al + c["CLde"] * aircraft_trim["elevator"]
    assert sd.alpha_ref == al
    # Closed forms in stability axes: Z_s = -D sin(α-αe) - L cos(α-αe) => Z_alpha = -qbar S (CLa + CD)
    assert d["Z_alpha"] == pytest.approx(-qbar * S * (c["CLa"] + CD), rel=TOL)
    assert d["CZ_alpha"] == pytest.approx(-(c["CLa"] + CD), abs=TOL)
    assert d["CX_alpha"] == pytest.approx(CL - c["CDa"], abs=TOL)
    assert d["Z_alphadot"] == pytest.approx(-qbar * S * c["CLad"] * cb / (2 * V), rel=TOL)
    assert d["M_alphadot"] == pytest.approx(qbar * S * cb * c["Cmad"] * cb / (2 * V), rel=TOL)
    assert d["M_q"] == pytest.approx(qbar * S * cb * c["Cmq"] * cb / (2 * V), rel=TOL)
    assert d["X_u"] == pytest.approx(-g["rho"] * V * S * CD, rel=TOL)
    assert d["Y_beta"] == pytest.approx(qbar * S * c["CYb"], rel=TOL)
    assert d["L_dA"] == pytest.approx(
        qbar * S * b * (math.cos(al) * c["Clda"] + math.sin(al) * c["Cnda"]), rel=TOL
    )
    assert d["N_dR"] == pytest.approx(
        qbar * S * b * (-math.sin(al) * c["Cldr"] + math.cos(al) * c["Cndr"]), rel=TOL
    )
    assert sd.units["M_q"] == "lbf*ft/(rad/s)" and sd.units["X_u"] == "lbf/(ft/s)"
    assert sd.units["Z_alphadot"] == "lbf/(rad/s)"


def test_stability_body_rotation_consistent(aircraft, aircraft_trim):
    # N_beta in stability axes = -sin(αe) L_beta + cos(αe) N_beta in body axes (rotation about y)
    body = stability_derivatives(aircraft, aircraft_trim, axes="body").derivatives
    stab = stability_derivatives(aircraft, aircraft_trim, axes="stability").derivatives
    al = aircraft_trim["alpha"]
    assert stab["N_beta"] == pytest.approx(
        -math.sin(al) * body["L_beta"] + math.cos(al) * body["N_beta"], rel=1e-12
    )
    assert stab["M_q"] == pytest.approx(body["M_q"], rel=1e-12)


def test_bad_input(aircraft, aircraft_trim):
    with pytest.raises(SpecificationError, match="axes"):
        stability_derivatives(aircraft, aircraft_trim, axes="wind")
    b = ModelBuilder("no_forces")
    x = b.state("x")
    b.set_derivative("x", -x)
    with pytest.raises(SpecificationError, match="force and moment"):
        stability_derivatives(b.build(), {"x": 0.0})
