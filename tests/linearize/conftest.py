"""Shared fixtures of the linearization tests (the fixture aircraft is built once per session)."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from lin_aircraft_fixture import build_aircraft, trim_level  # noqa: E402


@pytest.fixture(scope="session")
def aircraft():
    return build_aircraft()


@pytest.fixture(scope="session")
def aircraft_trim(aircraft):
    return trim_level(aircraft, 176.0)
