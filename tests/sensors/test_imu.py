"""Strapdown IMU outputs on a rigid-body model, sensor error model, and Schuler tuning (section 2.8.2)."""

import casadi as ca
import numpy as np
import pytest
import scipy.interpolate

from flightsym import rotations
from flightsym.assemble.rigid_body import rigid_body_model
from flightsym.errors import ModelDefinitionError, ShapeError, SpecificationError, UnknownSignalError
from flightsym.sensors import imu
from flightsym.sensors.models import attach_strapdown_imu, schuler_platform_model
from flightsym.simulate import simulate

G_REF = np.array([0.0, 0.0, 9.80665])


@pytest.fixture(scope="module")
def imu_model():
    return attach_strapdown_imu(rigid_body_model(attitude="quaternion", gravity="uniform"), name="rb_imu")


def test_specific_force_on_rigid_body_trajectory(imu_model):
    m = imu_model
    p = {"m": 2.0, "Jxx": 0.5, "Jyy": 0.7, "Jzz": 0.9, "gz": 9.80665}
    x0 = dict.fromkeys(m.states.names, 0.0)
    x0.update(q4=1.0, P=0.3, Q=-0.2, R=0.5, vx=10.0)
    u = dict.fromkeys(m.inputs.names, 0.0) | {"Fx_c": 3.0, "Fz_c": -19.6133, "L_c": 0.05, "M_c": -0.02}
    t = np.linspace(0.0, 4.0, 801)
    traj = simulate(m, x0, u=u, t=t, p=p)
    # independent: differentiate the reference-axis velocity samples (spline), remove gravity, rotate to body
    v = traj.x[:, [m.states.index(n) for n in ("vx", "vy", "vz")]]
    a_ref = scipy.interpolate.CubicSpline(t, v, axis=0)(t, 1)
    q = traj.x[:, [m.states.index(n) for n in ("q1", "q2", "q3", "q4")]]
    C = rotations.dcm_from_quat(rotations.quat_normalize(q))
    f_b = imu.specific_force(np.einsum("nij,nj->ni", C, a_ref), C @ G_REF)
    f_imu = np.column_stack([traj[f"imu_f{ax}"] for ax in "xyz"])
    sl = slice(5, -5)  # spline end effects
    np.testing.assert_allclose(f_imu[sl], f_b[sl], atol=2e-6)  # spline derivative error at dt = 5 ms
    np.testing.assert_allclose(
        np.column_stack([traj[f"imu_{r}"] for r in "pqr"]),
        traj.x[:, [m.states.index(n) for n in "PQR"]],
        atol=1e-15,
    )
    # at rest in uniform gravity an accelerometer reads -g (pointing up), not zero
    y = m.evaluate(x0 | {"P": 0.0, "Q": 0.0, "R": 0.0}, u=None, p=p)["outputs"]
    assert y["imu_fz"] == pytest.approx(0.0) and imu.specific_force([0, 0, 0], G_REF)[2] == -9.80665


def test_sensor_errors_bias_scale_misalignment_noise(imu_model):
    m = imu_model
    x = dict.fromkeys(m.states.names, 0.0) | {"q4": 1.0, "P": 0.1, "Q": 0.2, "R": -0.3}
    p = {"imu_bgx": 0.01, "imu_sgy": 0.05, "imu_mgz": 0.02}
    w = dict.fromkeys(m.noise.names, 0.0) | {"imu_wgz": 0.003}
    y = m.evaluate(x, p=p, w=w)["outputs"]
    # closed form: y = (I + diag s)(I - S(mu)) omega + b + w, mu = (0, 0, 0.02)
    om = np.array([0.1, 0.2, -0.3])
    mis = om - np.cross([0, 0, 0.02], om)
    ref = (1 + np.array([0, 0.05, 0])) * mis + np.array([0.01, 0, 0.003])
    np.testing.assert_allclose([y["imu_p"], y["imu_q"], y["imu_r"]], ref, rtol=1e-14)
    np.testing.assert_allclose(
        imu.sensor_triad(om, [0.01, 0, 0], [0, 0.05, 0], [0, 0, 0.02], [0, 0, 0.003]), ref, rtol=1e-14
    )
    # misalignment is a small rotation: to first order it preserves the norm
    assert np.linalg.norm(imu.sensor_triad(om, misalignment=[1e-4, 2e-4, -1e-4])) == pytest.approx(
        np.linalg.norm(om), rel=1e-7
    )
    s = ca.SX.sym("x", 3)
    fn = ca.Function("f", [s], [imu.sensor_triad(s, [0.01, 0, 0], [0, 0.05, 0], [0, 0, 0.02], [0, 0, 0.003])])
    np.testing.assert_allclose(np.asarray(fn(om)).ravel(), ref, rtol=1e-14)


def test_schuler_period_84_minutes():
    T = imu.schuler_period()
    assert T == pytest.approx(2 * np.pi * np.sqrt(6378.14e3 / 9.80665), rel=1e-15)
    assert T / 60 == pytest.approx(84.4, abs=0.1)  # section 2.8.2: the 84-minute pendulum
    m = schuler_platform_model()
    # an initial tilt of 1 mrad oscillates at the Schuler period: zero crossings every T/2
    t = np.linspace(0.0, 2 * T, 4001)
    traj = simulate(
        m, {"s": 0.0, "v": 0.0, "plat_angle": 1e-3, "plat_rate": 0.0}, t=t, rtol=1e-11, atol=1e-14
    )
    tilt = traj["plat_tilt"]
    np.testing.assert_allclose(tilt, 1e-3 * np.cos(2 * np.pi * t / T), atol=1e-9)  # small-angle closed form
    crossings = t[:-1][np.sign(tilt[:-1]) != np.sign(tilt[1:])]
    assert np.diff(crossings).mean() * 2 == pytest.approx(T, rel=1e-3)


def test_schuler_tuned_platform_stays_level_under_acceleration():
    m = schuler_platform_model()
    t = np.linspace(0.0, 3600.0, 721)
    acc = 2.0 * np.sin(2 * np.pi * t / 900.0)[:, None]
    x0 = {"s": 0.0, "v": 200.0, "plat_angle": 0.0, "plat_rate": 200.0 / imu.EARTH_RADIUS_M}
    tuned = simulate(m, x0, u=acc, t=t)
    assert np.max(np.abs(tuned["plat_tilt"])) < 1e-9
    # mistuned to a 1000 km pendulum the platform tilts under the same acceleration
    mis = simulate(m, x0, u=acc, t=t, p={"plat_R_tuned": 1.0e6})
    assert np.max(np.abs(mis["plat_tilt"])) > 1e-4


def test_bad_inputs_imu(imu_model):
    with pytest.raises(UnknownSignalError, match="nope"):
        attach_strapdown_imu(rigid_body_model(), mass="nope")
    with pytest.raises(ModelDefinitionError, match="3 rate"):
        attach_strapdown_imu(rigid_body_model(), rates=("P", "Q"))
    with pytest.raises(ModelDefinitionError, match="duplicate"):
        attach_strapdown_imu(imu_model)  # a second IMU needs another prefix
    assert "imu2_p" in attach_strapdown_imu(imu_model, prefix="imu2").outputs
    with pytest.raises(ShapeError, match="x_b"):
        imu.sensor_triad(np.zeros(2))
    with pytest.raises(SpecificationError, match="R"):
        imu.schuler_period(-1.0)
    with pytest.raises(SpecificationError, match="g"):
        imu.schuler_frequency(1.0, 0.0)
