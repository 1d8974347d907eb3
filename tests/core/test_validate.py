"""The shared boundary checks of :mod:`flightsym._validate`: numeric and CasADi paths and every error path.

Oracles: numpy itself (a checked numeric value must come back as ``np.asarray(value, dtype=float)``,
compared exactly), and for the CasADi path a ``casadi.Function`` evaluated numerically and compared
exactly with the numpy value of the same input. Range checks are compared against the elementwise
predicate they implement (hypothesis, fixed seed).
"""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, seed, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from flightsym import _validate as chk
from flightsym.environment import flow
from flightsym.errors import (
    FlightsymError,
    NonFiniteInputError,
    OutOfRangeError,
    ShapeError,
    SpecificationError,
)
from flightsym.orbits import conics
from flightsym.sensors import gyro

SYMBOLS = [ca.SX.sym("s"), ca.MX.sym("m"), ca.DM(-1.0)]


# -- show --------------------------------------------------------------------------------------------------
def test_show_lists_at_most_three_values_in_shortest_round_trip_form():
    assert chk.show(-1) == "-1.0"
    assert chk.show([0.1, np.nan, np.inf]) == "0.1, nan, inf"
    assert chk.show(np.array([[1.0000000001, 2.0], [3.0, 4.0]])) == "1.0000000001, 2.0, 3.0 ... (4 values)"
    assert float(chk.show(1 / 3)) == 1 / 3  # reads back to the same float


# -- real / finite -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("value", [1, 2.5, [1, 2, 3], [[1.0, 2.0], [3.0, 4.0]], np.arange(6).reshape(2, 3)])
def test_numeric_input_comes_back_as_float_array(value):
    for check in (chk.real, chk.finite):
        got = check("x", value)
        assert isinstance(got, np.ndarray) and got.dtype == float
        np.testing.assert_array_equal(got, np.asarray(value, dtype=float))


@pytest.mark.parametrize("sym", SYMBOLS)
def test_casadi_objects_pass_through_unchanged(sym):
    for check in (chk.real, chk.finite, chk.positive, chk.nonnegative, chk.scalar):
        assert check("x", sym) is sym


@pytest.mark.parametrize("bad", ["abc", [1.0, [2.0, 3.0]], {"a": 1}])
def test_non_numeric_input_is_a_shape_error_naming_the_item(bad):
    for check in (chk.real, chk.finite, chk.positive, chk.nonnegative, chk.scalar, chk.vector3, chk.numeric):
        with pytest.raises(ShapeError, match="^thing must be a real number or an array of real numbers, got"):
            check("thing", bad)


@pytest.mark.parametrize("bad, shown", [(np.nan, "nan"), ([1.0, np.inf, -np.inf], "inf, -inf")])
def test_finite_rejects_nan_and_inf_naming_item_and_values(bad, shown):
    with pytest.raises(NonFiniteInputError, match=f"^rho must be finite, got {shown}$"):
        chk.finite("rho", bad)
    assert chk.real("rho", bad).shape == np.shape(bad)  # the conversion step alone does not check values


# -- positive / nonnegative --------------------------------------------------------------------------------
def test_positive_and_nonnegative_accept_and_return_arrays():
    np.testing.assert_array_equal(chk.positive("L", [1e-300, 2.0]), [1e-300, 2.0])
    np.testing.assert_array_equal(chk.positive("L", [0.0, 2.0], allow_zero=True), [0.0, 2.0])
    np.testing.assert_array_equal(chk.nonnegative("L", 0.0), 0.0)


def test_positive_messages_name_item_unit_and_only_the_offending_values():
    with pytest.raises(OutOfRangeError, match=r"^L must be > 0 \(positive\) \[length\], got 0.0, -2.0$"):
        chk.positive("L", [1.0, 0.0, -2.0], "length")
    with pytest.raises(OutOfRangeError, match=r"^V must be >= 0 \(non-negative\) \[length/s\], got -1.0$"):
        chk.nonnegative("V", [0.0, -1.0], "length/s")
    with pytest.raises(OutOfRangeError, match=r"^c must be >= 0 \(non-negative\), got -0.5$"):
        chk.positive("c", -0.5, allow_zero=True)


def test_range_checks_raise_the_callers_error_class():
    with pytest.raises(SpecificationError, match="J must be > 0"):
        chk.positive("J", 0.0, error=SpecificationError)
    with pytest.raises(SpecificationError, match="k must be >= 0"):
        chk.nonnegative("k", -1.0, error=SpecificationError)
    with pytest.raises(SpecificationError, match="r must be a nonzero vector"):
        chk.nonzero_vector3("r", np.zeros(3), error=SpecificationError)


def test_finiteness_is_checked_before_the_range():
    with pytest.raises(NonFiniteInputError, match="mu must be finite"):
        chk.positive("mu", [np.nan, -1.0])
    with pytest.raises(NonFiniteInputError, match="mu must be finite"):
        chk.nonnegative("mu", -np.inf)


@seed(20240611)
@settings(max_examples=60, deadline=None)
@given(hnp.arrays(float, hnp.array_shapes(min_dims=0, max_dims=2, max_side=4), elements=st.floats(-5, 5)))
def test_range_checks_match_the_elementwise_predicate(arr):
    for check, ok in ((chk.positive, np.all(arr > 0)), (chk.nonnegative, np.all(arr >= 0))):
        if ok:
            np.testing.assert_array_equal(check("x", arr), arr)
        else:
            with pytest.raises(OutOfRangeError, match="^x must be"):
                check("x", arr)


# -- scalar ------------------------------------------------------------------------------------------------
def test_scalar_numeric_any_batch_shape_and_casadi_1x1():
    np.testing.assert_array_equal(chk.scalar("Phi", [[0.1, 0.2]]), [[0.1, 0.2]])
    sym = ca.MX.sym("p")
    assert chk.scalar("Phi", sym) is sym
    with pytest.raises(ShapeError, match=r"^Phi must be a scalar, got a CasADi object of shape \(2, 1\)$"):
        chk.scalar("Phi", ca.SX.sym("p", 2))
    with pytest.raises(NonFiniteInputError, match="Phi must be finite"):
        chk.scalar("Phi", [0.1, np.nan])


# -- vector3 / nonzero_vector3 -----------------------------------------------------------------------------
@pytest.mark.parametrize("value", [[1, 2, 3], (0.5, -1.0, 2.0), np.arange(12.0).reshape(2, 2, 3)])
def test_vector3_numeric(value):
    for check in (chk.vector3, chk.nonzero_vector3):
        np.testing.assert_array_equal(check("r", value), np.asarray(value, dtype=float))


@pytest.mark.parametrize("sx", [ca.SX, ca.MX])
def test_vector3_casadi_column_row_and_component_list_evaluate_like_numpy(sx):
    col = sx.sym("v", 3)
    assert chk.vector3("v", col) is col
    row, a, b, c = sx.sym("w", 1, 3), sx.sym("a"), sx.sym("b"), sx.sym("c")
    values = np.array([0.3, -1.2, 4.0])
    cases = [  # (checked expression, its inputs, numeric arguments, numpy value of the same input)
        (chk.vector3("w", row), [row], [values.reshape(1, 3)], values),
        (chk.nonzero_vector3("w", row), [row], [values.reshape(1, 3)], values),
        (chk.vector3("v", [a, b, c]), [a, b, c], list(values), values),
        (
            chk.vector3("v", (a, 2.0, c)),
            [a, c],
            [values[0], values[2]],
            np.array([values[0], 2.0, values[2]]),
        ),
    ]
    for expr, inputs, args, expected in cases:
        assert expr.shape == (3, 1)
        got = np.asarray(ca.Function("f", inputs, [expr])(*args)).ravel()
        np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize(
    "bad, pattern",
    [
        (np.zeros(2), r"^r must be a 3-vector of shape \(\.\.\., 3\), got shape \(2,\)$"),
        (1.0, r"^r must be a 3-vector of shape \(\.\.\., 3\), got shape \(\)$"),
        (np.zeros((3, 2)), r"^r must be a 3-vector of shape \(\.\.\., 3\), got shape \(3, 2\)$"),
        (ca.SX.sym("r", 2), r"^r must be a 3-vector \(CasADi 3x1\), got a CasADi object of shape \(2, 1\)$"),
        (
            ca.MX.sym("r", 3, 3),
            r"^r must be a 3-vector \(CasADi 3x1\), got a CasADi object of shape \(3, 3\)$",
        ),
        ([ca.SX.sym("a"), ca.SX.sym("b")], r"^r must be a 3-vector, got 2 components$"),
    ],
)
def test_vector3_shape_errors_name_the_item(bad, pattern):
    for check in (chk.vector3, chk.nonzero_vector3):
        with pytest.raises(ShapeError, match=pattern):
            check("r", bad)


def test_vector3_checks_finiteness_before_shape():
    with pytest.raises(NonFiniteInputError, match="r must be finite, got nan"):
        chk.vector3("r", [1.0, np.nan])


def test_nonzero_vector3_reports_the_zero_vector_and_its_batch_index():
    with pytest.raises(OutOfRangeError, match="^r must be a nonzero vector, got a zero vector$"):
        chk.nonzero_vector3("r", [0.0, 0.0, 0.0])
    batch = np.ones((2, 3, 3))
    batch[1, 2] = 0.0
    with pytest.raises(OutOfRangeError, match=r"got a zero vector at batch index \(1, 2\)$"):
        chk.nonzero_vector3("r", batch)
    sym = ca.SX.sym("r", 3)  # a symbol has no value: only its shape is checked
    assert chk.nonzero_vector3("r", sym) is sym


# -- numeric -----------------------------------------------------------------------------------------------
def test_numeric_only_checks():
    np.testing.assert_array_equal(chk.numeric("M", [0.1, 0.2]), [0.1, 0.2])
    for sym in SYMBOLS:
        with pytest.raises(TypeError, match="^M: this function is numeric-only"):
            chk.numeric("M", sym)
    with pytest.raises(NonFiniteInputError, match="M must be finite"):
        chk.numeric("M", np.inf)


def test_errors_are_flightsym_errors_and_value_errors():
    for exc in (ShapeError, NonFiniteInputError, OutOfRangeError):
        assert issubclass(exc, FlightsymError) and issubclass(exc, ValueError)


# -- the call sites keep their layer's exception class -----------------------------------------------------
@pytest.mark.parametrize(
    "call, exc, match",
    [
        (lambda: flow.mach(100.0, 0.0), OutOfRangeError, "a must be > 0"),  # environment
        (lambda: conics.orbit_parameter(1.0, -1.0), OutOfRangeError, "mu must be > 0"),  # orbits
        (lambda: gyro.rate_gyro_natural_frequency(1.0, 0.0), SpecificationError, "k must be > 0"),  # sensors
        (lambda: gyro.rate_gyro_damping_ratio(1.0, -1.0, 1.0), SpecificationError, "c must be >= 0"),
    ],
)
def test_call_sites_keep_their_exception_class(call, exc, match):
    with pytest.raises(exc, match=match):
        call()
