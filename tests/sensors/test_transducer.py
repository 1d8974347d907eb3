"""Transducer (eq. 2.133), linear range, saturation, dead zone and hysteresis against closed forms."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flightsym.errors import NonFiniteInputError, OutOfRangeError, ShapeError, SpecificationError
from flightsym.model import ModelBuilder
from flightsym.sensors import transducer as T
from flightsym.simulate import simulate


def test_calibration_recovers_line_against_polyfit():
    rng = np.random.default_rng(3)
    y = np.linspace(-1.0, 2.0, 41)
    e = 2.5 * y - 0.3 + 1e-3 * rng.normal(size=y.size)
    cal = T.calibrate_transducer(y, e)
    a_ref, b_ref = np.polyfit(y, e, 1)  # independent least-squares oracle
    assert cal.a == pytest.approx(a_ref, rel=1e-12) and cal.b == pytest.approx(b_ref, rel=1e-10)
    assert cal.rms_residual == pytest.approx(1e-3, rel=0.3) and cal.y_range == (-1.0, 2.0)
    np.testing.assert_allclose(cal.reading(cal.voltage(y)), y, atol=1e-12)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.floats(-50, 50), st.floats(0.1, 10), st.floats(-5, 5))
def test_voltage_reading_round_trip(y, a, b):
    assert T.transducer_reading(T.transducer_voltage(y, a, b), a, b) == pytest.approx(y, abs=1e-9)


def test_nonlinearities_closed_form_and_casadi_agree():
    y = np.linspace(-3, 3, 61)
    np.testing.assert_array_equal(T.saturation(y, -1.0, 2.0), np.clip(y, -1.0, 2.0))
    dz = np.where(np.abs(y) <= 0.5, 0.0, y - 0.5 * np.sign(y))
    np.testing.assert_allclose(T.dead_zone(y, 0.5), dz, atol=1e-15)
    np.testing.assert_array_equal(T.in_linear_range(y, -1, 1), np.abs(y) <= 1)
    s = ca.SX.sym("y")
    fn = ca.Function(
        "f",
        [s],
        [
            ca.vertcat(
                T.saturation(s, -1, 2),
                T.dead_zone(s, 0.5),
                T.transducer_voltage(s, 3, 1),
                T.play_operator_step(0.2, s, 0.5),
            )
        ],
    )
    for v in (-2.2, -0.3, 0.4, 2.7):
        out = np.asarray(fn(v)).ravel()
        ref = [np.clip(v, -1, 2), T.dead_zone(v, 0.5), 3 * v + 1, np.clip(0.2, v - 0.5, v + 0.5)]
        np.testing.assert_allclose(out, ref, atol=1e-15)


def test_play_operator_loop():
    # Sinusoid of amplitude 1 through a play band of half-width r: output amplitude 1 - r, and on each
    # reversal the output holds until the input has moved 2 r (closed-form property of backlash).
    r = 0.25
    t = np.linspace(0, 4 * np.pi, 4001)
    y = np.sin(t)
    z = T.play_operator(y, r, z0=0.0)
    assert z.max() == pytest.approx(1 - r, abs=1e-6) and z.min() == pytest.approx(-(1 - r), abs=1e-6)
    assert np.all(np.abs(y - z) <= r + 1e-12)
    held = (t > np.pi / 2) & (np.sin(t) > 1 - 2 * r) & (t < np.pi)
    np.testing.assert_allclose(z[held], 1 - r, atol=1e-12)
    # the output depends on history: same input value 0 on the way up and down gives different outputs
    i_up, i_down = np.argmin(np.abs(t - 2 * np.pi)), np.argmin(np.abs(t - 3 * np.pi))
    assert z[i_up] == pytest.approx(-(1 - r) + 1.0 - r, abs=1e-3) or z[i_up] != z[i_down]
    assert z[i_up] == pytest.approx(-r, abs=1e-3) and z[i_down] == pytest.approx(r, abs=1e-3)


def test_backlash_state_model_matches_play_operator():
    b = ModelBuilder("backlash_demo")
    yv = b.state("y", "rad")
    b.set_derivative("y", ca.cos(b.t) * 1.0)  # y = sin t
    T.add_backlash(b, "reading", yv, ca.cos(b.t), 0.25, "rad", smoothing=1e-3)
    m = b.build()
    t = np.linspace(0, 3 * np.pi, 601)
    traj = simulate(m, {"y": 0.0, "reading_state": 0.0}, t=t, rtol=1e-9, atol=1e-11)
    ref = T.play_operator(np.sin(np.linspace(0, 3 * np.pi, 60001)), 0.25, z0=0.0)[::100]
    # the smoothed Duhem model stays within the smoothing width (1e-3) of the exact play operator
    np.testing.assert_allclose(traj["reading"], ref, atol=1.2e-3)
    # exact switching form agrees pointwise with the play operator's edges
    assert T.backlash_rate(0.0, 0.5, 1.0, 0.25) == 1.0 and T.backlash_rate(0.3, 0.5, 1.0, 0.25) == 0.0
    assert T.backlash_rate(0.3, 0.5, -1.0, 0.25) == 0.0 and T.backlash_rate(0.8, 0.5, -1.0, 0.25) == -1.0


def test_bad_inputs():
    with pytest.raises(SpecificationError, match="two distinct"):
        T.calibrate_transducer([1.0, 1.0], [2.0, 2.0])
    with pytest.raises(ShapeError, match="equal length"):
        T.calibrate_transducer([1.0, 2.0], [2.0])
    with pytest.raises(OutOfRangeError, match="linear range"):
        T.check_linear_range([0.0, 3.0], -1.0, 1.0, name="alpha")
    with pytest.raises(SpecificationError, match="y_a < y_b"):
        T.check_linear_range(0.0, 1.0, -1.0)
    np.testing.assert_array_equal(T.check_linear_range([0.1], -1, 1), [0.1])
    with pytest.raises(SpecificationError, match="non-zero"):
        T.transducer_reading(1.0, 0.0)
    with pytest.raises(SpecificationError, match="lower <= upper"):
        T.saturation(0.0, 1.0, -1.0)
    with pytest.raises(SpecificationError, match="non-negative"):
        T.dead_zone(0.0, -0.1)
    with pytest.raises(NonFiniteInputError, match="y"):
        T.transducer_voltage(np.nan, 1.0)
    with pytest.raises(ShapeError, match="input history"):
        T.play_operator(1.0, 0.1)
    with pytest.raises(SpecificationError, match="half_width"):
        T.backlash_rate(0.0, 0.0, 1.0, -1.0)
    with pytest.raises(SpecificationError, match="reading_play"):
        T.add_backlash(ModelBuilder("x"), "reading", 0.0, 0.0, 0.0)
