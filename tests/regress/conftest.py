"""The project's own regression baselines use the flightsym pytest fixture.

``pytest_plugins`` may only be set in the rootdir conftest, so the fixture is imported here instead; to
rewrite the baselines deliberately run
``pytest -p flightsym.regress.pytest_plugin --flightsym-update-baselines tests/regress``.
"""

from flightsym.regress.pytest_plugin import flightsym_baseline  # noqa: F401
