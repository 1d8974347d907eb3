"""Flight sensors (reference chapter section 2.8): transducers, gyros, strapdown IMU, Schuler tuning.

Building blocks (plain functions on numpy or CasADi, no model-core import):

* :mod:`flightsym.sensors.transducer` - voltage transducer (eq. 2.133), linear range, saturation, dead
  zone, hysteresis (play operator with a state);
* :mod:`flightsym.sensors.gyro` - rate gyro (eqs. 2.134-2.139), rate-integrating gyro (eqs. 2.140-2.145),
  two-degree-of-freedom gyro (eqs. 2.146-2.157), vertical gyro;
* :mod:`flightsym.sensors.imu` - strapdown IMU outputs and Schuler tuning (section 2.8.2).

Ready-made sensor models and the attachment of IMU outputs to an existing model are in
:mod:`flightsym.sensors.models` (above the model core); python-control transfer functions in
:mod:`flightsym.design.gyro_tf`.
"""

from flightsym.sensors import gyro, imu, transducer

__all__ = ["gyro", "imu", "transducer"]
