"""Export to python-control: named signals, dynamics equal to the model's, control's own tools work."""

import casadi as ca
import control
import numpy as np
import pytest

from flightsym.errors import UnknownSignalError
from flightsym.interop.control import to_nlsys
from flightsym.model import ModelBuilder


def pendulum():
    b = ModelBuilder("pendulum", unit_system="SI")
    th = b.state("theta", "rad")
    om = b.state("omega", "rad/s")
    g = b.parameter("g", 9.80665, "m/s^2")
    length = b.parameter("l", 1.0, "m", lower=0.0)
    c = b.parameter("c", 0.3, "1/s")
    tq = b.input("torque", "1/s^2")
    gust = b.disturbance("gust", "1/s^2")
    b.set_derivative("theta", om)
    b.set_derivative("omega", -g / length * ca.sin(th) - c * om + tq + gust)
    b.output("theta_out", th, "rad")
    return b.build()


def test_names_and_dynamics_match():
    m = pendulum()
    sys = to_nlsys(m, include_disturbances=True)
    assert sys.state_labels == ["theta", "omega"]
    assert sys.input_labels == ["torque", "gust"]
    assert sys.output_labels == ["theta_out"]
    x, u = np.array([0.3, -0.2]), np.array([0.5, 0.1])
    np.testing.assert_allclose(sys.dynamics(0.0, x, u), m.state_derivative(x, u[:1], u[1:]), rtol=1e-15)
    np.testing.assert_allclose(sys.output(0.0, x, u), [0.3])


def test_parameters_fixed_and_overridable_by_name():
    m = pendulum()
    sys = to_nlsys(m, p={"l": 2.0})
    x = np.array([0.3, 0.0])
    np.testing.assert_allclose(sys.dynamics(0.0, x, [0.0]), m.state_derivative(x, p={"l": 2.0}))
    with pytest.raises(UnknownSignalError):
        to_nlsys(m, p={"length": 2.0})


def test_python_control_tools_run_on_export():
    m = pendulum()
    sys = to_nlsys(m)
    op = control.find_operating_point(sys, [0.1, 0.1], [0.0])
    np.testing.assert_allclose(op.states, [0.0, 0.0], atol=1e-8)
    lin = control.linearize(sys, [0.0, 0.0], [0.0])
    # closed form at the hanging equilibrium: A = [[0, 1], [-g/l, -c]]
    np.testing.assert_allclose(lin.A, [[0, 1], [-9.80665, -0.3]], rtol=1e-5, atol=1e-6)
