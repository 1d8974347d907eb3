"""Readers of vehicle definitions in other tools' formats (same layer as :mod:`flightsym.assemble`).

:mod:`flightsym.io.jsbsim` turns JSBSim aircraft XML into flightsym models.
"""
