"""Tests of flightsym.aero (reference chapter eqs. 2.119-2.123).

Oracles: the standard resolution of lift and drag into body axes at zero sideslip
(X = qS(CL sin a - CD cos a), Z = -qS(CL cos a + CD sin a)), derived by hand from the geometry, not from
the library's matrices;
an independently written sum for the derivative model; CasADi jacobians and central finite differences
(rtol 1e-6) for the dimensional derivatives of (eq. 2.122); direct table calls for table terms.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from flightsym import _backend as B
from flightsym import aero
from flightsym.aero import (
    AeroCoefficients,
    AeroVariables,
    CoefficientSum,
    ExpressionCoefficients,
    StabilityDerivatives,
    TableCoefficients,
    TableTerm,
)
from flightsym.errors import (
    MissingSignalError,
    ModelDefinitionError,
    NonFiniteInputError,
    OutOfRangeError,
    UnknownSignalError,
)
from flightsym.tables import Table
from flightsym.windaxes import C_body_from_wind

RNG = np.random.default_rng(3)

# A light-aircraft-like derivative set (values only need to be plausible for these tests).
DERIVS = {
    "CL0": 0.25,
    "CL_alpha": 4.6,
    "CL_q": 3.9,
    "CL_alphadot": 1.7,
    "CL_de": 0.43,
    "CL_u": 0.05,
    "CL_udot": 0.01,
    "CD0": 0.03,
    "CD_alpha": 0.13,
    "CD_u": 0.002,
    "Cm0": 0.04,
    "Cm_alpha": -0.89,
    "Cm_q": -12.4,
    "Cm_alphadot": -5.2,
    "Cm_de": -1.28,
    "CY_beta": -0.56,
    "CY_betadot": -0.1,
    "CY_dr": 0.16,
    "CY_sigma": 0.01,
    "Cl_beta": -0.074,
    "Cl_p": -0.41,
    "Cl_r": 0.107,
    "Cl_da": -0.134,
    "Cl_dr": 0.011,
    "Cn_beta": 0.071,
    "Cn_p": -0.0575,
    "Cn_r": -0.125,
    "Cn_da": -0.0035,
    "Cn_dr": -0.072,
}

VARS = {
    "alpha": 0.07,
    "beta": -0.03,
    "p_hat": 0.01,
    "q_hat": -0.004,
    "r_hat": 0.006,
    "alphadot_hat": 0.002,
    "betadot_hat": -0.001,
    "u_hat": 0.02,
    "udot_hat": 0.0005,
    "sigma": 0.1,
    "de": -0.05,
    "da": 0.02,
    "dr": 0.01,
}

SUFFIX_VAR = {
    "alpha": "alpha",
    "beta": "beta",
    "p": "p_hat",
    "q": "q_hat",
    "r": "r_hat",
    "alphadot": "alphadot_hat",
    "betadot": "betadot_hat",
    "u": "u_hat",
    "udot": "udot_hat",
    "sigma": "sigma",
}


def _reference_sum(derivs, values):
    """An independent evaluation of C = C0 + sum C_x x, written without the library's parser."""
    out = dict.fromkeys(("CD", "CY", "CL", "Cl", "Cm", "Cn"), 0.0)
    for name, d in derivs.items():
        if "_" not in name:
            out[name[:-1]] += d
            continue
        coef, var = name.split("_", 1)
        out[coef] += d * values[SUFFIX_VAR.get(var, var)]
    return out


# ---------------------------------------------------------------------------------- forces and moments


def test_dynamic_pressure():
    assert aero.dynamic_pressure(1.225, 100.0) == pytest.approx(6125.0)


def test_body_force_matches_zero_sideslip_closed_form():
    qbar, S, CD, CL = 5000.0, 16.2, 0.04, 0.6
    for alpha in (-0.2, 0.0, 0.1, 0.35):
        F = aero.force_body_from_coefficients(qbar, S, CD, 0.0, CL, alpha, 0.0)
        qS = qbar * S
        expected = [
            qS * (CL * math.sin(alpha) - CD * math.cos(alpha)),
            0.0,
            -qS * (CL * math.cos(alpha) + CD * math.sin(alpha)),
        ]
        np.testing.assert_allclose(F, expected, rtol=1e-13, atol=1e-9)


def test_wind_force_and_moment_components():
    np.testing.assert_allclose(aero.force_wind_from_coefficients(2.0, 3.0, 0.1, 0.2, 0.5), [-0.6, 1.2, -3.0])
    np.testing.assert_allclose(
        aero.moment_body_from_coefficients(2.0, 3.0, 10.0, 1.5, 0.01, -0.02, 0.03), [0.6, -0.18, 1.8]
    )


def test_aero_loads_batched_matches_casadi():
    n = 5
    coeffs = AeroCoefficients(*(RNG.normal(size=n) * 0.1 for _ in range(6)))
    qbar = RNG.uniform(1e3, 1e4, n)
    alpha = RNG.uniform(-0.3, 0.3, n)
    beta = RNG.uniform(-0.2, 0.2, n)
    loads = aero.aero_loads(coeffs, qbar, 16.0, 10.0, 1.5, alpha, beta)
    assert loads.force_body.shape == loads.force_wind.shape == loads.moment_body.shape == (n, 3)
    np.testing.assert_allclose(
        loads.force_body, np.einsum("nij,nj->ni", C_body_from_wind(alpha, beta), loads.force_wind), rtol=1e-14
    )
    s = ca.SX.sym("s", 9)
    sym = aero.aero_loads(AeroCoefficients(*[s[i] for i in range(6)]), s[6], 16.0, 10.0, 1.5, s[7], s[8])
    f = ca.Function("loads", [s], [sym.force_wind, sym.force_body, sym.moment_body])
    for k in range(n):
        args = [*(getattr(coeffs, c)[k] for c in aero.COEFFICIENTS), qbar[k], alpha[k], beta[k]]
        Fw, Fb, Mb = f(args)
        np.testing.assert_allclose(np.array(Fw).ravel(), loads.force_wind[k], rtol=1e-13)
        np.testing.assert_allclose(np.array(Fb).ravel(), loads.force_body[k], rtol=1e-13, atol=1e-9)
        np.testing.assert_allclose(np.array(Mb).ravel(), loads.moment_body[k], rtol=1e-13)


def test_bad_geometry_raises():
    with pytest.raises(OutOfRangeError, match="reference area S must be > 0"):
        aero.force_wind_from_coefficients(1.0, 0.0, 0.1, 0.0, 0.5)
    with pytest.raises(OutOfRangeError, match="reference span b"):
        aero.moment_body_from_coefficients(1.0, 1.0, -1.0, 1.0, 0.0, 0.0, 0.0)
    with pytest.raises(OutOfRangeError, match="reference chord c"):
        aero.moment_body_from_coefficients(1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(NonFiniteInputError, match="reference area S"):
        aero.force_wind_from_coefficients(1.0, np.nan, 0.1, 0.0, 0.5)
    with pytest.raises(OutOfRangeError, match="airspeed must be > 0"):
        aero.nondimensional_rates(0.1, 0.1, 0.1, 0.0, 10.0, 1.5)


def test_nondimensional_rates():
    p_hat, q_hat, r_hat = aero.nondimensional_rates(0.2, 0.1, -0.05, 50.0, 10.0, 1.5)
    assert (p_hat, q_hat, r_hat) == pytest.approx((0.02, 0.0015, -0.005))


# ------------------------------------------------------------------------------------- derivative model


def test_stability_derivatives_match_independent_sum():
    model = StabilityDerivatives.from_dict(DERIVS)
    got = model(AeroVariables.from_values(**VARS)).as_dict()
    expected = _reference_sum(DERIVS, VARS)
    for name in aero.COEFFICIENTS:
        assert float(got[name]) == pytest.approx(expected[name], rel=1e-14, abs=1e-16)


def test_stability_derivatives_are_exact_jacobians():
    model = StabilityDerivatives.from_dict(DERIVS)
    names = list(VARS)
    x = ca.SX.sym("x", len(names))
    coeffs = model(AeroVariables.from_values(**{n: x[i] for i, n in enumerate(names)}))
    for coef in aero.COEFFICIENTS:
        J = ca.Function("J", [x], [ca.jacobian(getattr(coeffs, coef), x)])(list(VARS.values()))
        J = np.array(J).ravel()
        for i, var in enumerate(names):
            suffix = {v: k for k, v in SUFFIX_VAR.items()}.get(var, var)
            assert J[i] == pytest.approx(DERIVS.get(f"{coef}_{suffix}", 0.0), abs=1e-15)


def test_dimensional_derivatives_by_finite_differences():
    """(eq. 2.122): M_q = qbar S c Cm_q c/(2v), L_p = qbar S b Cl_p b/(2v)... by central differences."""
    model = StabilityDerivatives.from_dict(DERIVS)
    rho, v, S, b, c = 1.0, 60.0, 16.2, 10.9, 1.5
    qbar = aero.dynamic_pressure(rho, v)
    state = {"alpha": 0.05, "beta": 0.01, "p": 0.02, "q": -0.01, "r": 0.03, "alpha_dot": 0.0}

    def loads(**kw):
        s = {**state, **kw}
        variables = AeroVariables.from_dimensional(
            alpha=s["alpha"], beta=s["beta"], airspeed=v, p=s["p"], q=s["q"], r=s["r"], b=b, c=c,
            alpha_dot=s["alpha_dot"], beta_dot=0.0, u=0.0, u_dot=0.0, sigma=0.0,
            controls={"de": 0.0, "da": 0.0, "dr": 0.0},
        )  # fmt: skip
        return aero.aero_loads(model(variables), qbar, S, b, c, s["alpha"], s["beta"])

    def fd(key, h, attr, i):
        hi = getattr(loads(**{key: state[key] + h}), attr)[i]
        lo = getattr(loads(**{key: state[key] - h}), attr)[i]
        return (hi - lo) / (2 * h)

    assert fd("q", 1e-4, "moment_body", 1) == pytest.approx(
        qbar * S * c * DERIVS["Cm_q"] * c / (2 * v), rel=1e-6
    )
    assert fd("p", 1e-4, "moment_body", 0) == pytest.approx(
        qbar * S * b * DERIVS["Cl_p"] * b / (2 * v), rel=1e-6
    )
    assert fd("r", 1e-4, "moment_body", 2) == pytest.approx(
        qbar * S * b * DERIVS["Cn_r"] * b / (2 * v), rel=1e-6
    )
    M_alphadot = qbar * S * c * DERIVS["Cm_alphadot"] * c / (2 * v)
    assert fd("alpha_dot", 1e-4, "moment_body", 1) == pytest.approx(M_alphadot, rel=1e-6)


def test_aerodynamic_inertia_terms_are_explicit_for_implicit_models():
    model = StabilityDerivatives.from_dict(DERIVS)
    alpha, alpha_dot, beta_dot, u_dot = (ca.SX.sym(n) for n in ("alpha", "alpha_dot", "beta_dot", "u_dot"))
    v, b, c = 50.0, 10.0, 1.5
    variables = AeroVariables.from_dimensional(
        alpha=alpha, beta=0.0, airspeed=v, p=0.0, q=0.0, r=0.0, b=b, c=c,
        alpha_dot=alpha_dot, beta_dot=beta_dot, u=0.0, u_dot=u_dot, sigma=0.0,
        controls={"de": 0.0, "da": 0.0, "dr": 0.0},
    )  # fmt: skip
    k = model(variables)
    rates = ca.vertcat(alpha_dot, beta_dot, u_dot)
    E = ca.Function("E", [alpha], [ca.jacobian(ca.vertcat(k.CL, k.Cm, k.CY), rates)])(0.1)
    expected = np.array(
        [
            [DERIVS["CL_alphadot"] * c / (2 * v), 0.0, DERIVS["CL_udot"] * c / (2 * v * v)],
            [DERIVS["Cm_alphadot"] * c / (2 * v), 0.0, 0.0],
            [0.0, DERIVS["CY_betadot"] * b / (2 * v), 0.0],
        ]
    )
    np.testing.assert_allclose(np.array(E), expected, rtol=1e-14, atol=1e-18)


def test_missing_variable_raises_naming_it():
    model = StabilityDerivatives.from_dict({"CL0": 0.2, "CL_alphadot": 1.5})
    with pytest.raises(MissingSignalError, match="alphadot_hat"):
        model(AeroVariables.from_values(alpha=0.1))
    variables = AeroVariables.from_dimensional(
        alpha=0.1, beta=0.0, airspeed=50.0, p=0, q=0, r=0, b=10.0, c=1.5
    )
    with pytest.raises(MissingSignalError, match="alphadot_hat"):
        model(variables)
    assert model.required_variables == ("alphadot_hat",)


@pytest.mark.parametrize("bad", ["CL_gamma", "CX_alpha", "CL_0", "cl_alpha", "Cm_elevator", "CL"])
def test_unknown_derivative_name_raises(bad):
    with pytest.raises(UnknownSignalError, match=f"unknown stability derivative '{bad}'") as info:
        StabilityDerivatives.from_dict({"CL0": 0.1, bad: 1.0})
    assert "CL_alpha" in info.value.known and "Cn_dr" in info.value.known


def test_custom_controls():
    model = StabilityDerivatives.from_dict({"Cm_d1": -1.0, "Cl_d2": 0.2}, controls=("d1", "d2"))
    k = model(AeroVariables.from_values(d1=0.1, d2=0.5))
    assert float(k.Cm) == pytest.approx(-0.1) and float(k.Cl) == pytest.approx(0.1)
    assert set(model.required_variables) == {"d1", "d2"}
    assert "Cm_d1" in StabilityDerivatives.known_names(("d1",))
    with pytest.raises(UnknownSignalError, match="'Cm_de'"):
        StabilityDerivatives.from_dict({"Cm_de": -1.0}, controls=("d1",))


@pytest.mark.parametrize("controls", [("alpha",), ("d-e",), ("de", "de"), (3,)])
def test_bad_control_names_raise(controls):
    with pytest.raises(ModelDefinitionError):
        StabilityDerivatives.from_dict({"CL0": 0.1}, controls=controls)


def test_bad_derivative_values_raise():
    with pytest.raises(NonFiniteInputError, match="'CL_alpha'"):
        StabilityDerivatives.from_dict({"CL_alpha": float("nan")})
    with pytest.raises(ModelDefinitionError, match="'CL_alpha'"):
        StabilityDerivatives.from_dict({"CL_alpha": "big"})


def test_symbolic_derivative_values_as_parameters():
    CLa, Cmq = ca.SX.sym("CLa"), ca.SX.sym("Cmq")
    model = StabilityDerivatives.from_dict({"CL0": 0.2, "CL_alpha": CLa, "Cm_q": Cmq})
    k = model(AeroVariables.from_values(alpha=0.1, q_hat=0.01))
    f = ca.Function("f", [CLa, Cmq], [k.CL, k.Cm])
    CL, Cm = f(5.0, -10.0)
    assert float(CL) == pytest.approx(0.7) and float(Cm) == pytest.approx(-0.1)
    with pytest.raises(AttributeError):
        model.controls = ()
    with pytest.raises(TypeError):
        model.derivatives["CL0"] = 1.0  # read-only mapping


def test_derivative_model_batched_matches_casadi():
    model = StabilityDerivatives.from_dict(DERIVS)
    n = 4
    batch = {name: val + RNG.normal(size=n) * 0.01 for name, val in VARS.items()}
    k_np = model(AeroVariables.from_values(**batch))
    x = ca.SX.sym("x", len(VARS))
    k_sx = model(AeroVariables.from_values(**{name: x[i] for i, name in enumerate(VARS)}))
    f = ca.Function("k", [x], [ca.vertcat(*k_sx.as_dict().values())])
    for j in range(n):
        got = np.array(f([batch[name][j] for name in VARS])).ravel()
        np.testing.assert_allclose(
            got, [np.asarray(v)[j] for v in k_np.as_dict().values()], rtol=1e-13, atol=1e-16
        )


# ------------------------------------------------------------------------------------------ table model


def _tables():
    alpha_bp = np.linspace(-0.2, 0.4, 7)
    mach_bp = np.array([0.1, 0.5, 0.8])
    CL_grid = 0.2 + 5.0 * alpha_bp[:, None] * (1 + 0.2 * mach_bp[None, :]) - 3.0 * alpha_bp[:, None] ** 3
    CL_table = Table.from_grid([alpha_bp, mach_bp], CL_grid, name="CL_basic", axis_names=("alpha", "mach"))
    Cm_de_table = Table.from_grid([alpha_bp], -1.2 + 0.5 * alpha_bp, name="Cm_de", axis_names=("alpha",))
    return CL_table, Cm_de_table


def test_table_coefficients_match_direct_table_calls():
    CL_table, Cm_de_table = _tables()
    model = TableCoefficients.from_terms(
        [("CL", CL_table, ("alpha", "mach")), TableTerm("Cm", Cm_de_table, ("alpha",), multiplier="de")]
    )
    variables = AeroVariables.from_values(alpha=0.13, mach=0.6, de=-0.04)
    k = model(variables)
    assert float(k.CL) == pytest.approx(float(CL_table(0.13, 0.6)), rel=1e-15)
    assert float(k.Cm) == pytest.approx(float(Cm_de_table(0.13)) * -0.04, rel=1e-15)
    assert float(k.CD) == 0.0
    assert model.required_variables == ("alpha", "mach", "de")
    # symbolic path and its derivative dCm/dde = Cm_de(alpha)
    a, de = ca.SX.sym("a"), ca.SX.sym("de")
    ks = model(AeroVariables.from_values(alpha=a, mach=0.6, de=de))
    f = ca.Function("f", [a, de], [ks.CL, ks.Cm, ca.jacobian(ks.Cm, de)])
    CL, Cm, dCm = f(0.13, -0.04)
    assert float(CL) == pytest.approx(float(k.CL), rel=1e-14)
    assert float(Cm) == pytest.approx(float(k.Cm), rel=1e-14)
    assert float(dCm) == pytest.approx(float(Cm_de_table(0.13)), rel=1e-14)


def test_table_terms_sum_per_coefficient():
    _, Cm_de_table = _tables()
    model = TableCoefficients.from_terms(
        [("Cm", Cm_de_table, "alpha", "de"), ("Cm", Cm_de_table, ("alpha",))]
    )
    k = model(AeroVariables.from_values(alpha=0.0, de=2.0))
    assert float(k.Cm) == pytest.approx(-1.2 * 2.0 - 1.2)


def test_bad_table_terms_raise():
    CL_table, _ = _tables()
    with pytest.raises(ModelDefinitionError, match=r"'CL_basic' has 2 axis"):
        TableTerm("CL", CL_table, ("alpha",))
    with pytest.raises(UnknownSignalError, match="aerodynamic coefficient 'CZ'"):
        TableTerm("CZ", CL_table, ("alpha", "mach"))
    with pytest.raises(ModelDefinitionError, match="expected a flightsym.tables.Table"):
        TableTerm("CL", lambda a: a, ("alpha",))
    with pytest.raises(ModelDefinitionError, match="TableTerm objects"):
        TableCoefficients(terms=("CL",))
    model = TableCoefficients.from_terms([("CL", CL_table, ("alpha", "mach"))])
    with pytest.raises(MissingSignalError, match="mach"):
        model(AeroVariables.from_values(alpha=0.1))


# ------------------------------------------------------------------------------------- expression model


def _drag_polar(variables):
    alpha = variables["alpha"]
    return {"CD": 0.02 + 0.8 * alpha * alpha, "Cn": 0.01 * B.sin(variables["beta"])}


def test_expression_coefficients_numeric_and_symbolic():
    model = ExpressionCoefficients.from_callable(_drag_polar, name="polar")
    k = model(AeroVariables.from_values(alpha=0.1, beta=0.2))
    assert float(k.CD) == pytest.approx(0.028) and float(k.Cn) == pytest.approx(0.01 * math.sin(0.2))
    a = ca.SX.sym("a")
    ks = model(AeroVariables.from_values(alpha=a, beta=0.2))
    dCD = ca.Function("d", [a], [ca.jacobian(ks.CD, a)])(0.1)
    assert float(dCD) == pytest.approx(0.16)
    passthrough = ExpressionCoefficients.from_callable(lambda v: AeroCoefficients(CL=v["alpha"]))
    assert float(passthrough(AeroVariables.from_values(alpha=0.3)).CL) == pytest.approx(0.3)


def test_bad_expression_models_raise():
    with pytest.raises(UnknownSignalError, match="aerodynamic coefficient 'CX'"):
        ExpressionCoefficients.from_callable(lambda v: {"CX": 1.0})(AeroVariables.from_values())
    with pytest.raises(ModelDefinitionError, match="'bad'.*must return a mapping"):
        ExpressionCoefficients.from_callable(lambda v: 1.0, name="bad")(AeroVariables.from_values())
    with pytest.raises(ModelDefinitionError, match="must be callable"):
        ExpressionCoefficients(function=3)
    with pytest.raises(ModelDefinitionError, match="expects AeroVariables"):
        ExpressionCoefficients.from_callable(_drag_polar)({"alpha": 0.1})


# -------------------------------------------------------------------------------------------- composing


def test_three_models_compose_by_summing_contributions():
    CL_table, Cm_de_table = _tables()
    derivs = StabilityDerivatives.from_dict({"CL_q": 3.9, "Cm_q": -12.0, "Cm_alpha": -0.5, "Cl_p": -0.4})
    tables = TableCoefficients.from_terms(
        [("CL", CL_table, ("alpha", "mach")), ("Cm", Cm_de_table, ("alpha",), "de")]
    )
    expr = ExpressionCoefficients.from_callable(_drag_polar)
    total = derivs + tables + expr
    assert isinstance(total, CoefficientSum) and len(total.models) == 3  # flattened
    assert (expr + (derivs + tables)).models == (expr, derivs, tables)
    variables = AeroVariables.from_values(alpha=0.1, beta=0.05, mach=0.3, de=-0.02, q_hat=0.01, p_hat=0.02)
    k = total(variables)
    parts = [m(variables) for m in (derivs, tables, expr)]
    for name in aero.COEFFICIENTS:
        assert float(getattr(k, name)) == pytest.approx(
            sum(float(getattr(p, name)) for p in parts), rel=1e-14
        )
    assert CoefficientSum.of(derivs, tables, expr)(variables) == k
    with pytest.raises(ModelDefinitionError, match="at least one model"):
        CoefficientSum(models=())
    with pytest.raises(ModelDefinitionError, match="coefficient models"):
        CoefficientSum(models=(derivs, 1.0))
    with pytest.raises(TypeError):
        derivs + 1.0


def test_aero_coefficients_record():
    k = AeroCoefficients.from_mapping({"CL": 0.5, "Cm": -0.1})
    assert k.as_dict() == {"CD": 0.0, "CY": 0.0, "CL": 0.5, "Cl": 0.0, "Cm": -0.1, "Cn": 0.0}
    assert (k + k).CL == 1.0
    with pytest.raises(UnknownSignalError, match="'Cx'"):
        AeroCoefficients.from_mapping({"Cx": 1.0})
    with pytest.raises(AttributeError):
        k.CL = 2.0


def test_aero_variables_validation():
    with pytest.raises(NonFiniteInputError, match="'alpha'"):
        AeroVariables.from_values(alpha=float("inf"))
    with pytest.raises(ModelDefinitionError, match="control 'alpha' clashes"):
        AeroVariables.from_dimensional(
            alpha=0.1, beta=0.0, airspeed=50.0, p=0, q=0, r=0, b=10.0, c=1.5, controls={"alpha": 0.0}
        )
    with pytest.raises(OutOfRangeError, match="airspeed"):
        AeroVariables.from_dimensional(alpha=0.1, beta=0.0, airspeed=-5.0, p=0, q=0, r=0, b=10.0, c=1.5)
    v = AeroVariables.from_dimensional(
        alpha=0.1, beta=0.0, airspeed=50.0, p=0.2, q=0.1, r=0.0, b=10.0, c=1.5,
        u=5.0, u_dot=2.0, beta_dot=1.0, extra={"mach": 0.15},
    )  # fmt: skip
    assert v["u_hat"] == pytest.approx(0.1)
    assert v["udot_hat"] == pytest.approx(2.0 * 1.5 / (2 * 2500.0))
    assert v["betadot_hat"] == pytest.approx(0.1)
    assert v["p_hat"] == pytest.approx(0.02)
    assert "mach" in v and "alphadot_hat" not in v
    assert set(v.names) >= {"alpha", "beta", "p_hat", "q_hat", "r_hat", "u_hat", "udot_hat", "mach"}
