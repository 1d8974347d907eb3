"""Adapters that hand flightsym objects to other libraries (python-control)."""
