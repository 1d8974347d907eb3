"""Classical elements <-> state (eqs. 2.101-2.102) and celestial <-> local-horizon coordinates (Ex. 2.4-2.5).

Oracles: scipy's Rotation (intrinsic "ZXZ" Euler angles) for the perifocal rotation, round trips with
hypothesis (derandomized), the explicit matrix of (eq. 2.50), the defining angle relations, and the
independent formula cos i = cos(dec) sin(azimuth) of Exercise 2.5 against the inclination from h.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from flightsym import orbits as o
from flightsym.errors import OutOfRangeError, ShapeError, SingularityError, SpecificationError

MU_EARTH = 398600.4418
TWO_PI = 2 * math.pi
HYP = settings(max_examples=150, deadline=None, derandomize=True)

angle = st.floats(0.0, TWO_PI, exclude_max=True)


def _angdiff(a, b):
    d = np.mod(np.asarray(a) - np.asarray(b) + math.pi, TWO_PI) - math.pi
    return np.abs(d)


def _assert_state_close(r1, v1, r2, v2, rtol):
    np.testing.assert_allclose(r1, r2, rtol=0, atol=rtol * np.linalg.norm(r2))
    np.testing.assert_allclose(v1, v2, rtol=0, atol=rtol * np.linalg.norm(v2))


# ---------------------------------------------------------------------------------------------------------
# rotation (eq. 2.101)
# ---------------------------------------------------------------------------------------------------------
def test_perifocal_rotation_against_scipy():
    rng = np.random.default_rng(3)
    ang = rng.uniform(0, [TWO_PI, math.pi, TWO_PI], size=(20, 3))
    C = o.C_perifocal_from_celestial(ang[:, 0], ang[:, 1], ang[:, 2])
    # {I,J,K} = C^T {i_e,i_p,i_h} (eq. 2.102): C^T is the active rotation Rz(Omega) Rx(i) Rz(omega)
    ref = Rotation.from_euler("ZXZ", ang).as_matrix()
    np.testing.assert_allclose(o.C_celestial_from_perifocal(ang[:, 0], ang[:, 1], ang[:, 2]), ref, atol=1e-15)
    np.testing.assert_allclose(np.swapaxes(C, -1, -2), ref, atol=1e-15)
    Om, i, w = ca.SX.sym("Om"), ca.SX.sym("i"), ca.SX.sym("w")
    f = ca.Function("C", [Om, i, w], [o.C_perifocal_from_celestial(Om, i, w)])
    np.testing.assert_allclose(f(*ang[0]).full(), C[0], atol=1e-15)


# ---------------------------------------------------------------------------------------------------------
# round trips
# ---------------------------------------------------------------------------------------------------------
def _round_trip(el, mu=MU_EARTH):
    r, v = o.state_from_elements(el, mu)
    back = o.elements_from_state(r, v, mu)
    r2, v2 = o.state_from_elements(back, mu)
    return r, v, back, r2, v2


@HYP
@given(
    a=st.floats(6600.0, 1e5),
    e=st.floats(1e-6, 0.95),
    i=st.floats(1e-6, math.pi - 1e-6),
    Om=angle,
    w=angle,
    nu=angle,
)
def test_round_trip_general_ellipse(a, e, i, Om, w, nu):
    el = o.OrbitalElements.from_semimajor_axis(a, e, i, Om, w, nu)
    r, v, back, r2, v2 = _round_trip(el)
    assert back.case == "general"
    _assert_state_close(r2, v2, r, v, 1e-12)
    np.testing.assert_allclose([back.p, back.a], [el.p, a], rtol=1e-11)
    assert abs(back.e - e) <= 1e-13
    assert abs(back.i - i) <= 1e-12
    # omega and nu individually degrade like eps/e; Omega like eps/sin i; their sums do not
    assert _angdiff(back.Omega, Om) <= 1e-12 / math.sin(i)
    assert _angdiff(back.omega, w) <= 1e-12 / e + 1e-12 / math.sin(i)
    assert _angdiff(back.nu, nu) <= 1e-12 / e
    assert _angdiff(back.argument_of_latitude, el.argument_of_latitude) <= 1e-12 / math.sin(i)
    assert _angdiff(back.true_longitude, el.true_longitude) <= 1e-11
    for ang_ in (back.Omega, back.omega, back.nu):
        assert 0.0 <= ang_ < TWO_PI


@HYP
@given(
    e=st.one_of(st.floats(2e-11, 1e-6), st.floats(0.05, 0.9)),
    i=st.one_of(st.floats(2e-11, 1e-6), st.floats(math.pi - 1e-6, math.pi - 2e-11), st.floats(0.1, 3.0)),
    Om=angle,
    w=angle,
    nu=angle,
)
def test_round_trip_near_circular_and_near_equatorial(e, i, Om, w, nu):
    """Just above the singular tolerance (1e-11) the general branch is kept and the state still round-trips;
    the well-defined combinations u, longitude of periapsis and true longitude are accurate."""
    el = o.OrbitalElements(7000.0, e, i, Om, w, nu)
    r, v, back, r2, v2 = _round_trip(el)
    assert back.case == "general"
    _assert_state_close(r2, v2, r, v, 1e-12)
    sin_i = math.sin(i)
    assert abs(back.i - i) <= 1e-12
    assert _angdiff(back.argument_of_latitude, el.argument_of_latitude) <= 1e-12 / sin_i
    if i < 1.0:  # prograde near-equatorial: Omega + omega well defined
        assert _angdiff(back.longitude_of_periapsis, el.longitude_of_periapsis) <= 1e-12 / e
        assert _angdiff(back.true_longitude, el.true_longitude) <= 1e-11


@HYP
@given(
    e=st.floats(1.01, 5.0),
    a=st.floats(-1e5, -5000.0),
    i=st.floats(0.01, math.pi - 0.01),
    Om=angle,
    w=angle,
    frac=st.floats(-0.95, 0.95),
)
def test_round_trip_hyperbola(e, a, i, Om, w, frac):
    nu = frac * math.acos(-1 / e)
    el = o.OrbitalElements.from_semimajor_axis(a, e, i, Om, w, nu)
    r, v, back, r2, v2 = _round_trip(el)
    _assert_state_close(r2, v2, r, v, 1e-11)
    np.testing.assert_allclose([back.a, back.e], [a, e], rtol=1e-10)
    assert _angdiff(back.nu, nu) <= 1e-11
    assert o.classify_orbit(r, v, MU_EARTH) == "hyperbola"


def test_round_trip_parabola_and_batch():
    el = o.OrbitalElements(np.array([8000.0, 9000.0]), 1.0, 0.4, 1.0, 2.0, np.array([0.5, -2.0]))
    r, v, back, r2, v2 = _round_trip(el)
    assert r.shape == (2, 3)
    _assert_state_close(r2, v2, r, v, 1e-12)
    assert np.all(np.isinf(el.a))
    np.testing.assert_allclose(back.e, 1.0, atol=1e-14)
    assert back.case.tolist() == ["general", "general"]
    np.testing.assert_allclose(back.nu, np.mod([0.5, -2.0], TWO_PI), atol=1e-12)


# ---------------------------------------------------------------------------------------------------------
# singular cases
# ---------------------------------------------------------------------------------------------------------
def test_singular_cases_are_recorded_and_reproduce_the_state():
    vc = math.sqrt(MU_EARTH / 7000.0)
    u = 0.8
    # circular inclined: omega = 0, nu = argument of latitude from the node
    el = o.OrbitalElements(7000.0, 0.0, 0.6, 1.1, 0.0, u)
    r, v, back, r2, v2 = _round_trip(el)
    assert back.case == "circular" and back.omega == 0.0
    np.testing.assert_allclose([back.Omega, back.nu, back.i], [1.1, u, 0.6], atol=1e-13)
    _assert_state_close(r2, v2, r, v, 1e-14)
    # equatorial eccentric, prograde: Omega = 0, omega = longitude of periapsis from I
    el = o.OrbitalElements(7000.0, 0.2, 0.0, 0.0, 2.5, 1.0)
    r, v, back, r2, v2 = _round_trip(el)
    assert back.case == "equatorial" and back.Omega == 0.0
    np.testing.assert_allclose([back.omega, back.nu], [2.5, 1.0], atol=1e-13)
    np.testing.assert_allclose(
        back.longitude_of_periapsis, math.atan2(*o.eccentricity_vector(r, v, MU_EARTH)[1::-1]) % TWO_PI
    )
    _assert_state_close(r2, v2, r, v, 1e-14)
    # equatorial retrograde (i = pi): angles measured in the direction of motion
    el = o.OrbitalElements(7000.0, 0.2, math.pi, 0.0, 2.5, 1.0)
    r, v, back, r2, v2 = _round_trip(el)
    assert back.case == "equatorial"
    np.testing.assert_allclose([back.i, back.omega, back.nu], [math.pi, 2.5, 1.0], atol=1e-13)
    _assert_state_close(r2, v2, r, v, 1e-14)
    # circular equatorial: nu carries the true longitude, measured from I
    r = np.array([7000.0 * math.cos(2.0), 7000.0 * math.sin(2.0), 0.0])
    v = np.array([-vc * math.sin(2.0), vc * math.cos(2.0), 0.0])
    back = o.elements_from_state(r, v, MU_EARTH)
    assert back.case == "circular_equatorial"
    assert back.Omega == 0.0 and back.omega == 0.0
    np.testing.assert_allclose([back.nu, back.true_longitude, back.i], [2.0, 2.0, 0.0], atol=1e-14)
    r2, v2 = o.state_from_elements(back, MU_EARTH)
    _assert_state_close(r2, v2, r, v, 1e-14)
    # batch with mixed cases
    rb = np.stack([r, [7000.0, 0, 0]])
    vb = np.stack([v, [0, 7.0, 3.0]])
    cases = o.elements_from_state(rb, vb, MU_EARTH).case
    assert cases.tolist() == ["circular_equatorial", "general"]


def test_within_tolerance_of_singular_case():
    """e and sin i below tol (1e-11) switch to the singular conventions; the neglected eccentricity / tilt
    changes the reproduced state by at most ~tol |r| (documented)."""
    el = o.OrbitalElements(7000.0, 3e-12, 4e-12, 1.0, 2.0, 0.5)
    r, v, back, r2, v2 = _round_trip(el)
    assert back.case == "circular_equatorial"
    _assert_state_close(r2, v2, r, v, 2e-11)
    np.testing.assert_allclose(back.true_longitude, el.true_longitude, atol=2e-11)
    # looser tolerance moves the switch
    assert o.elements_from_state(r, v, MU_EARTH, tol=0.0).case == "general"


# ---------------------------------------------------------------------------------------------------------
# Exercise 2.4 and local-horizon coordinates (Exercise 2.5)
# ---------------------------------------------------------------------------------------------------------
def test_exercise_2_4_two_ways():
    """Exercise 2.4: the orbit of Exercise 2.3 (r_p = 6678.14 km, v_p = 8 km/s, mu = 398600.4) with
    Omega = 30 deg, i = 60 deg, omega = 200 deg at nu = 100 deg.

    Way 1: :func:`state_from_elements` (C^T of eq. 2.102).  Way 2: the perifocal state (eqs. 2.82, 2.93)
    rotated by scipy's Rotation.from_euler("ZXZ", [Omega, i, omega]).  Computed:
    r = (4710.084, -906.456, -5438.737) km, v = (4.949392, 4.718844, 2.791968) km/s; agreement 1e-13 relative.
    """
    mu, rp, vp = 398600.4, 6678.14, 8.0
    p = (rp * vp) ** 2 / mu
    e = p / rp - 1.0
    Om, i, w, nu = np.radians([30.0, 60.0, 200.0, 100.0])
    r1, v1 = o.state_from_elements(o.OrbitalElements(p, e, i, Om, w, nu), mu)
    R = Rotation.from_euler("ZXZ", [Om, i, w])
    r2 = R.apply(o.perifocal_position(nu, p, e))
    v2 = R.apply(o.perifocal_velocity(nu, p, e, mu))
    _assert_state_close(r1, v1, r2, v2, 1e-13)
    np.testing.assert_allclose(r1, [4710.08410, -906.456108, -5438.73665], rtol=1e-9)
    np.testing.assert_allclose(v1, [4.94939161, 4.71884435, 2.79196766], rtol=1e-8)
    # and back: the elements come out unchanged
    back = o.elements_from_state(r1, v1, mu)
    np.testing.assert_allclose([back.Omega, back.i, back.omega, back.nu], [Om, i, w, nu], atol=1e-12)
    # Exercise 2.5 at this point: cos i = cos(dec) sin(azimuth)
    lh = o.local_horizon_from_state(r1, v1)
    np.testing.assert_allclose(math.cos(i), math.cos(lh.dec) * math.sin(lh.azimuth), atol=1e-14)


def test_local_horizon_matrix_round_trip_and_exercise_2_5():
    rng = np.random.default_rng(5)
    r = rng.normal(size=(200, 3)) * 7000
    v = rng.normal(size=(200, 3)) * 6
    lh = o.local_horizon_from_state(r, v)
    # explicit matrix of (eq. 2.50) with longitude -> right ascension, latitude -> declination
    a, d = lh.ra[0], lh.dec[0]
    C = np.array(
        [
            [math.cos(d) * math.cos(a), math.cos(d) * math.sin(a), math.sin(d)],
            [-math.sin(a), math.cos(a), 0.0],
            [-math.sin(d) * math.cos(a), -math.sin(d) * math.sin(a), math.cos(d)],
        ]
    )
    np.testing.assert_allclose(o.C_local_from_celestial(a, d), C, atol=1e-15)
    np.testing.assert_allclose(C @ r[0], [np.linalg.norm(r[0]), 0, 0], atol=1e-9)
    # sin(fpa) = r.v / (r v), and the state round-trips
    np.testing.assert_allclose(np.sin(lh.fpa), np.sum(r * v, axis=-1) / (lh.r * lh.v), atol=1e-14)
    r2, v2 = o.state_from_local_horizon(lh)
    np.testing.assert_allclose(r2, r, atol=1e-9)
    np.testing.assert_allclose(v2, v, atol=1e-12)
    # Exercise 2.5: cos i = cos(dec) sin(azimuth), against the inclination from h = r x v
    i_h = o.elements_from_state(r, v, MU_EARTH).i
    np.testing.assert_allclose(o.inclination_from_azimuth(lh.dec, lh.azimuth), i_h, atol=1e-7)
    np.testing.assert_allclose(np.cos(i_h), np.cos(lh.dec) * np.sin(lh.azimuth), atol=1e-14)
    # azimuth from inclination: the northbound pass has cos(azimuth) >= 0
    north = np.cos(lh.azimuth) >= 0
    np.testing.assert_allclose(o.azimuth_from_inclination(i_h, lh.dec)[north], lh.azimuth[north], atol=1e-6)
    np.testing.assert_allclose(
        np.sin(o.azimuth_from_inclination(i_h, lh.dec)), np.sin(lh.azimuth), atol=1e-13
    )
    # radec helpers
    rn, ra, dec = o.radec_from_position(r)
    np.testing.assert_allclose(o.position_from_radec(rn, ra, dec), r, atol=1e-9)
    # CasADi path
    rs, vs = ca.SX.sym("r", 3), ca.SX.sym("v", 3)
    lhs = o.local_horizon_from_state(rs, vs)
    f = ca.Function("lh", [rs, vs], [lhs.r, lhs.ra, lhs.dec, lhs.v, lhs.fpa, lhs.azimuth])
    got = [float(x) for x in f(r[0], v[0])]
    np.testing.assert_allclose(
        got, [lh.r[0], lh.ra[0], lh.dec[0], lh.v[0], lh.fpa[0], lh.azimuth[0]], atol=1e-12
    )


def test_state_from_elements_casadi_matches_numpy():
    syms = [ca.SX.sym(n) for n in ("p", "e", "i", "Om", "w", "nu", "mu")]
    el = o.OrbitalElements(*syms[:6])
    f = ca.Function("s", syms, list(o.state_from_elements(el, syms[6])))
    vals = (7000.0, 0.2, 0.5, 1.0, 2.0, 0.3, MU_EARTH)
    rc, vc = f(*vals)
    r, v = o.state_from_elements(o.OrbitalElements(*vals[:6]), MU_EARTH)
    np.testing.assert_allclose(rc.full().ravel(), r, rtol=1e-14)
    np.testing.assert_allclose(vc.full().ravel(), v, rtol=1e-14)


# ---------------------------------------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------------------------------------
def test_bad_inputs_name_the_item():
    r, v = np.array([7000.0, 0, 0]), np.array([0, 7.5, 1.0])
    with pytest.raises(OutOfRangeError, match=r"a \(semimajor axis\) must be > 0 for an ellipse"):
        o.OrbitalElements.from_semimajor_axis(-7000.0, 0.1, 0.3, 0, 0, 0)
    with pytest.raises(OutOfRangeError, match=r"a \(semimajor axis\) must be < 0 for a hyperbola"):
        o.OrbitalElements.from_semimajor_axis(7000.0, 1.5, 0.3, 0, 0, 0)
    with pytest.raises(OutOfRangeError, match="parabola"):
        o.OrbitalElements.from_semimajor_axis(7000.0, 1.0, 0.3, 0, 0, 0)
    with pytest.raises(OutOfRangeError, match="e must be >= 0"):
        o.OrbitalElements(7000.0, -0.1, 0.3, 0, 0, 0)
    with pytest.raises(OutOfRangeError, match=r"i \(inclination\) must be in \[0, pi\]"):
        o.OrbitalElements(7000.0, 0.1, -0.01, 0, 0, 0)
    with pytest.raises(OutOfRangeError, match=r"i \(inclination\)"):
        o.OrbitalElements(7000.0, 0.1, math.pi + 1e-9, 0, 0, 0)
    with pytest.raises(OutOfRangeError, match="p must be > 0"):
        o.OrbitalElements(0.0, 0.1, 0.3, 0, 0, 0)
    with pytest.raises(SpecificationError, match="case"):
        o.OrbitalElements(7000.0, 0.1, 0.3, 0, 0, 0, case="polar")
    with pytest.raises(OutOfRangeError, match="r must be a nonzero vector"):
        o.elements_from_state(np.zeros(3), v, MU_EARTH)
    with pytest.raises(OutOfRangeError, match="mu must be > 0"):
        o.elements_from_state(r, v, 0.0)
    with pytest.raises(OutOfRangeError, match="mu must be > 0"):
        o.state_from_elements(o.OrbitalElements(7000.0, 0.1, 0.3, 0, 0, 0), -1.0)
    with pytest.raises(SingularityError, match="rectilinear"):
        o.elements_from_state(r, np.array([3.0, 0, 0]), MU_EARTH)
    with pytest.raises(ShapeError, match="v must be a 3-vector"):
        o.elements_from_state(r, np.ones(2), MU_EARTH)
    with pytest.raises(OutOfRangeError, match="theta"):
        o.state_from_elements(o.OrbitalElements(7000.0, 2.0, 0.3, 0, 0, 2.5), MU_EARTH)
    with pytest.raises(SpecificationError, match="OrbitalElements"):
        o.state_from_elements((7000.0, 0.1, 0.3, 0, 0, 0), MU_EARTH)
    with pytest.raises(OutOfRangeError, match="declination"):
        o.azimuth_from_inclination(0.3, 0.5)
    with pytest.raises(OutOfRangeError, match="r must be a nonzero"):
        o.local_horizon_from_state(np.zeros(3), v)
