"""Gyro-stabilized platform, Example 2.4 / Exercise 2.12 (eqs. 2.158-2.163), as a python-control MIMO system."""

import control
import numpy as np
import pytest

from flightsym.design import gyro_tf
from flightsym.errors import SpecificationError

E = gyro_tf.EXERCISE_2_12


def closed_form(s):
    """Eq. 2.163 entry by entry from eqs. 2.158-2.162 with the Exercise 2.12 numbers."""
    Gs = -E["H"] / (E["J"] * s**2 + E["c"] * s + E["k"])
    Fs = 1e4 / (s**2 + 200 * s + 1e4)
    KF = E["K"] * Fs
    return np.array([[s * KF * Gs, -KF, 0], [KF, s * KF * Gs, 0], [0, -KF, s * KF * Gs]])


def test_exercise_2_12_transfer_matrix_and_stability():
    plat = gyro_tf.exercise_2_12_platform()
    assert plat.tf.input_labels == ["Phi", "Theta", "Psi"] and plat.tf.output_labels == [
        "tau_x",
        "tau_y",
        "tau_z",
    ]
    for w in (0.3, 10.0, 100.0, 2000.0):
        ref = closed_form(1j * w)
        np.testing.assert_allclose(plat.tf(1j * w), ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())
        np.testing.assert_allclose(plat.ss(1j * w), ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())
    # poles: gyro J s^2 + c s + k -> s^2 + 150 s + 1e4 (wn = 100, zeta = 0.75) and servo (s + 100)^2
    gyro_poles = np.roots([1, 150, 1e4])
    for p in plat.poles:
        assert min(abs(p - gyro_poles).min(), abs(p + 100)) < 1e-3
    assert plat.stable and np.all(np.real(plat.poles) < -70)
    # BIBO: the response to a 1 mrad step of every platform deviation settles (bounded torque)
    t = np.linspace(0, 0.3, 3001)
    resp = control.step_response(plat.ss, t)
    y = 1e-3 * np.asarray(resp.outputs)  # (outputs, inputs, time)
    np.testing.assert_allclose(y[..., -1], 1e-3 * np.real(closed_form(1e-9)), atol=1e-6)
    # eq. 2.163 at s -> 0: the diagonal vanishes (s K F G), off-diagonal torques -K F(0) = -/+ 100 N m/rad
    np.testing.assert_allclose(
        np.real(closed_form(1e-12)), [[0, -100, 0], [100, 0, 0], [0, -100, 0]], atol=1e-6
    )


def test_bad_inputs_platform():
    with pytest.raises(SpecificationError, match="SISO"):
        gyro_tf.gyro_stabilized_platform(E["H"], E["J"], E["c"], E["k"], E["K"], F=2.0)
    with pytest.raises(SpecificationError, match="J"):
        gyro_tf.gyro_stabilized_platform(E["H"], 0.0, E["c"], E["k"], E["K"], control.tf([1], [1, 1]))
    with pytest.raises(SpecificationError, match="K"):
        gyro_tf.gyro_stabilized_platform(E["H"], E["J"], E["c"], E["k"], np.inf, control.tf([1], [1, 1]))
    unstable = gyro_tf.gyro_stabilized_platform(
        E["H"], E["J"], E["c"], E["k"], E["K"], control.tf([1], [1, -1])
    )
    assert not unstable.stable
