"""Generic assembled models: building blocks wired into complete :class:`~flightsym.model.Model` objects."""
