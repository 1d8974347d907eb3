"""The project's own regression baselines use the flightsym pytest fixture.

The plugin is loaded for the whole suite by ``-p flightsym.regress.pytest_plugin`` in the pytest ``addopts``;
rewrite the baselines deliberately with ``python -m pytest tests/regress --flightsym-update-baselines``.
"""
