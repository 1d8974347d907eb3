"""Flow similarity parameters and the flow-regime classification (reference chapter section 2.7.2).

Oracles: the defining formulas evaluated by hand, textbook values (sea-level Reynolds number per metre,
Anderson's Mach regimes), the chapter's Knudsen thresholds, and the CasADi path against numpy.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from flightsym.environment import (
    KNUDSEN_BOUNDS,
    US76,
    dynamic_pressure,
    knudsen,
    knudsen_regime,
    mach,
    mach_regime,
    reynolds,
)
from flightsym.errors import ModelDefinitionError, NonFiniteInputError, OutOfRangeError


def test_similarity_parameters_closed_forms():
    s = US76.state(0.0)
    # Sea level: a = 340.294 m/s, Re per metre at 100 m/s = 1.225 * 100 / 1.7894e-5 = 6.846e6.
    assert mach(340.294, s.speed_of_sound) == pytest.approx(1.0, rel=3e-6)
    assert reynolds(s.density, 100.0, 1.0, s.viscosity) == pytest.approx(6.846e6, rel=2e-4)
    assert dynamic_pressure(1.225, 100.0) == pytest.approx(6125.0, rel=1e-15)
    assert dynamic_pressure(1.225, -100.0) == pytest.approx(6125.0, rel=1e-15)
    assert knudsen(6.6e-8, 2.0) == pytest.approx(3.3e-8, rel=1e-15)
    # q = gamma p M^2 / 2 for a perfect gas (independent identity)
    V = 250.0
    q = dynamic_pressure(s.density, V)
    assert q == pytest.approx(0.5 * 1.4 * s.pressure * mach(V, s.speed_of_sound) ** 2, rel=1e-12)


def test_vectorized():
    V = np.array([[0.0, 100.0], [200.0, 300.0]])
    np.testing.assert_allclose(mach(V, 300.0), V / 300.0)
    np.testing.assert_allclose(reynolds(1.0, V, 2.0, 1e-5), V * 2.0 / 1e-5)
    np.testing.assert_allclose(dynamic_pressure(np.array([1.0, 0.5]), np.array([10.0, 20.0])), [50.0, 100.0])


def test_casadi_matches_numpy():
    rho, V, L, mu, a, lam = (ca.SX.sym(n) for n in ("rho", "V", "L", "mu", "a", "lam"))
    f = ca.Function(
        "flow",
        [rho, V, L, mu, a, lam],
        [mach(V, a), reynolds(rho, V, L, mu), knudsen(lam, L), dynamic_pressure(rho, V)],
    )
    args = (0.4, 250.0, 3.0, 1.6e-5, 300.0, 1e-7)
    got = [float(x) for x in f(*args)]
    expected = [
        mach(250.0, 300.0),
        reynolds(0.4, 250.0, 3.0, 1.6e-5),
        knudsen(1e-7, 3.0),
        dynamic_pressure(0.4, 250.0),
    ]
    np.testing.assert_allclose(got, [float(e) for e in expected], rtol=1e-15)


@pytest.mark.parametrize(
    "call, exc, match",
    [
        (lambda: reynolds(-1.0, 100.0, 1.0, 1.8e-5), OutOfRangeError, "rho must be >= 0"),
        (lambda: reynolds(1.2, 100.0, 0.0, 1.8e-5), OutOfRangeError, "L must be > 0"),
        (lambda: reynolds(1.2, 100.0, 1.0, 0.0), OutOfRangeError, "mu must be > 0"),
        (lambda: reynolds(1.2, -5.0, 1.0, 1.8e-5), OutOfRangeError, "V must be >= 0"),
        (lambda: knudsen(1e-7, 0.0), OutOfRangeError, "L must be > 0"),
        (lambda: knudsen(-1e-7, 1.0), OutOfRangeError, "mean_free_path"),
        (lambda: mach(100.0, 0.0), OutOfRangeError, "a must be > 0"),
        (lambda: mach(np.nan, 340.0), NonFiniteInputError, "V"),
        (lambda: dynamic_pressure(-0.1, 10.0), OutOfRangeError, "rho"),
        (lambda: dynamic_pressure(1.0, np.inf), NonFiniteInputError, "V"),
        (lambda: knudsen_regime(-1.0), OutOfRangeError, "Knudsen"),
        (lambda: mach_regime(np.nan), NonFiniteInputError, "Mach"),
        (lambda: mach_regime(ca.SX.sym("M")), ModelDefinitionError, "numeric only"),
        (lambda: knudsen_regime(1.0, bounds=(10.0, 0.01)), ModelDefinitionError, "increasing"),
        (lambda: knudsen_regime(1.0, include_slip=True, bounds=(0.01, 10.0)), ModelDefinitionError, "3"),
    ],
)
def test_bad_input(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_knudsen_regimes_chapter_thresholds():
    # Section 2.7.2: continuum Kn <= 0.01, transition 0.01 <= Kn <= 10, free-molecular Kn >= 10.
    assert KNUDSEN_BOUNDS == (0.01, 10.0)
    assert knudsen_regime(0.0) == "continuum"
    assert knudsen_regime(0.009) == "continuum"
    assert knudsen_regime(0.01) == "transition"  # a boundary value belongs to the rarer regime
    assert knudsen_regime(0.05) == "transition"
    assert knudsen_regime(9.99) == "transition"
    assert knudsen_regime(10.0) == "free-molecular"
    assert knudsen_regime(1e3) == "free-molecular"


def test_knudsen_regimes_with_slip():
    kn = np.array([1e-3, 0.01, 0.05, 0.1, 1.0, 10.0, 50.0])
    names = knudsen_regime(kn, include_slip=True)
    assert names.shape == kn.shape
    assert list(names) == [
        "continuum",
        "slip",
        "slip",
        "transition",
        "transition",
        "free-molecular",
        "free-molecular",
    ]


def test_knudsen_regime_of_the_standard_atmosphere():
    # A 1 m body: continuum at sea level (Kn ~ 7e-8); at 86 km, lambda ~ 1.2 cm -> transition.
    s0, s86 = US76.state(0.0), US76.state(86000.0)
    assert knudsen_regime(knudsen(s0.mean_free_path, 1.0)) == "continuum"
    assert knudsen_regime(knudsen(s86.mean_free_path, 1.0)) == "transition"
    assert knudsen_regime(knudsen(s86.mean_free_path, 1e-3)) == "free-molecular"


def test_mach_regimes():
    M = np.array([[0.0, 0.5, 0.8], [1.0, 1.2, 3.0], [5.0, 10.0, 25.0]])
    expected = [
        ["subsonic", "subsonic", "transonic"],
        ["transonic", "supersonic", "supersonic"],
        ["hypersonic", "hypersonic", "hypersonic"],
    ]
    assert mach_regime(M).tolist() == expected
    assert isinstance(mach_regime(0.3), str)
    assert mach_regime(0.9, bounds=(0.95, 1.05, 6.0)) == "subsonic"
