"""Generic rigid body in an inertial frame, quaternion attitude, no gravity (eqs. 2.60-2.63)."""

from flightsym.assemble.rigid_body import rigid_body_model

SUMMARY = "generic 6-DOF rigid body (quaternion or Euler attitude, optional rotors, gravity, variable mass)"


def build(
    *,
    attitude: str = "quaternion",
    frame: str = "inertial",
    gravity: str = "none",
    rotors: bool = False,
    variable_mass: bool = False,
    units: str = "SI",
):
    """Build the generic rigid body; every option is passed to ``rigid_body_model``."""
    return rigid_body_model(
        attitude=attitude,
        frame=frame,
        gravity=gravity,
        rotors=rotors,
        variable_mass=variable_mass,
        units=units,
        name="rigid_body",
    )
