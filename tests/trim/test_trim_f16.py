"""Acceptance: the bundled F-16 trimmed against Stevens & Lewis (skipped until models/f16 exists)."""

import math

import pytest

import flightsym
from flightsym.errors import ModelNotFoundError, TrimError
from flightsym.trim import trim


@pytest.fixture(scope="module")
def f16():
    try:
        return flightsym.load_model("f16")
    except ModelNotFoundError:
        pytest.skip("the f16 model is not available")


def test_level_trim_502_fps_sea_level(f16):
    res = trim(f16, "level", speed=502.0, altitude=0.0, parameters={"xcg": 0.35})
    # Stevens, Lewis & Johnson, Aircraft Control and Simulation, Table 3.6-3 (xcg = 0.35, 502 ft/s, h = 0):
    # alpha = 2.11 deg, elevator = -0.756 deg, throttle = 0.137 (book rounding; tolerances cover it)
    assert res.success and res.residual <= 1e-8
    assert math.degrees(res.states["alpha"]) == pytest.approx(2.1, abs=0.05)
    assert math.degrees(res.inputs["elevator"]) == pytest.approx(-0.76, abs=0.02)
    assert res.inputs["throttle"] == pytest.approx(0.139, abs=0.003)


def test_below_minimum_speed_names_saturation(f16):
    with pytest.raises(TrimError) as info:
        trim(f16, "level", speed=120.0, altitude=0.0, parameters={"xcg": 0.35})
    msg = str(info.value)
    assert "bound" in msg and ("elevator" in msg or "throttle" in msg or "alpha" in msg)
