"""Orbital mechanics building blocks (reference chapter section 2.6.1, eqs. 2.72-2.102).

Sub-modules
-----------
* :mod:`~flightsym.orbits.conics` -- angular momentum, eccentricity, energy, orbit equation, flight-path angle,
  perifocal velocity, period, conic classification (numpy and CasADi).
* :mod:`~flightsym.orbits.kepler` -- Kepler's equation (elliptic, hyperbolic), Barker's equation, anomaly
  conversions, time since periapsis (numeric).
* :mod:`~flightsym.orbits.universal` -- Stumpff functions and universal-variable propagation (numeric).
* :mod:`~flightsym.orbits.elements` -- classical elements <-> position/velocity through
  ``(Omega)_3 (i)_1 (omega)_3`` (eqs. 2.101-2.102) with the singular cases made explicit.
* :mod:`~flightsym.orbits.horizon` -- celestial <-> local-horizon coordinates (Exercises 2.4-2.5).

Units are any consistent system (km, km/s, km^3/s^2 or SI); angles are radians.  Pure functions only.
"""

from flightsym.orbits.conics import (
    CONIC_TYPES,
    E_TOL,
    H_TOL,
    angular_momentum,
    classify_conic,
    classify_orbit,
    eccentricity_vector,
    flight_path_angle,
    mean_motion,
    orbit_parameter,
    orbit_radius,
    perifocal_position,
    perifocal_velocity,
    period,
    radial_transverse_velocity,
    semimajor_axis,
    semimajor_axis_from_energy,
    specific_energy,
    vis_viva_speed,
)
from flightsym.orbits.elements import (
    ELEMENT_CASES,
    SINGULAR_TOL,
    C_celestial_from_perifocal,
    C_perifocal_from_celestial,
    OrbitalElements,
    elements_from_state,
    state_from_elements,
)
from flightsym.orbits.horizon import (
    C_local_from_celestial,
    LocalHorizonState,
    azimuth_from_inclination,
    inclination_from_azimuth,
    local_horizon_from_state,
    position_from_radec,
    radec_from_position,
    state_from_local_horizon,
)
from flightsym.orbits.kepler import (
    eccentric_anomaly_from_true,
    hyperbolic_anomaly_from_true,
    hyperbolic_mean_anomaly_from_hyperbolic,
    hyperbolic_mean_anomaly_from_true,
    mean_anomaly_from_eccentric,
    mean_anomaly_from_true,
    parabolic_mean_anomaly_from_true,
    perifocal_state_from_eccentric,
    solve_barker,
    solve_kepler,
    solve_kepler_hyperbolic,
    time_since_periapsis,
    true_anomaly_from_eccentric,
    true_anomaly_from_hyperbolic,
    true_anomaly_from_hyperbolic_mean,
    true_anomaly_from_mean,
)
from flightsym.orbits.universal import propagate, stumpff_c, stumpff_s

__all__ = [
    # conics
    "CONIC_TYPES",
    "E_TOL",
    "H_TOL",
    "angular_momentum",
    "eccentricity_vector",
    "specific_energy",
    "orbit_parameter",
    "semimajor_axis",
    "semimajor_axis_from_energy",
    "orbit_radius",
    "flight_path_angle",
    "perifocal_position",
    "perifocal_velocity",
    "radial_transverse_velocity",
    "vis_viva_speed",
    "mean_motion",
    "period",
    "classify_conic",
    "classify_orbit",
    # kepler
    "solve_kepler",
    "solve_kepler_hyperbolic",
    "solve_barker",
    "eccentric_anomaly_from_true",
    "true_anomaly_from_eccentric",
    "mean_anomaly_from_eccentric",
    "mean_anomaly_from_true",
    "true_anomaly_from_mean",
    "hyperbolic_anomaly_from_true",
    "true_anomaly_from_hyperbolic",
    "hyperbolic_mean_anomaly_from_hyperbolic",
    "hyperbolic_mean_anomaly_from_true",
    "true_anomaly_from_hyperbolic_mean",
    "parabolic_mean_anomaly_from_true",
    "perifocal_state_from_eccentric",
    "time_since_periapsis",
    # universal variables
    "stumpff_c",
    "stumpff_s",
    "propagate",
    # elements
    "ELEMENT_CASES",
    "SINGULAR_TOL",
    "OrbitalElements",
    "C_perifocal_from_celestial",
    "C_celestial_from_perifocal",
    "elements_from_state",
    "state_from_elements",
    # local horizon
    "LocalHorizonState",
    "C_local_from_celestial",
    "radec_from_position",
    "position_from_radec",
    "local_horizon_from_state",
    "state_from_local_horizon",
    "inclination_from_azimuth",
    "azimuth_from_inclination",
]
