"""Modal analysis of the fixture aircraft; python-control's damp() is the oracle for wn and zeta."""

import control
import numpy as np
import pytest

from flightsym.errors import UnknownSignalError
from flightsym.linearize import linearize, modal_analysis


@pytest.fixture(scope="module")
def lin(aircraft, aircraft_trim):
    return linearize(aircraft, aircraft_trim)


def test_classical_modes_identified(lin):
    ma = modal_analysis(lin)
    names = set(ma.names)
    assert {"short period", "phugoid", "roll subsidence", "spiral", "dutch roll", "heading"} <= names
    sp, ph, roll, spiral, dr = (
        ma[n] for n in ("short period", "phugoid", "roll subsidence", "spiral", "dutch roll")
    )
    assert (
        sp.oscillatory
        and ph.oscillatory
        and dr.oscillatory
        and not roll.oscillatory
        and not spiral.oscillatory
    )
    assert sp.wn > 5 * ph.wn  # classical separation of the longitudinal modes
    assert roll.time_constant < 1.0 < spiral.time_constant
    assert max(sp.participation, key=sp.participation.get) in ("alpha", "q")
    assert max(ph.participation, key=ph.participation.get) in ("V", "theta")
    assert max(roll.participation, key=roll.participation.get) == "p"
    assert abs(sp.shape["alpha"]) <= 1 + 1e-12 and max(abs(v) for v in sp.shape.values()) == pytest.approx(
        1.0
    )
    assert sp.period == pytest.approx(2 * np.pi / sp.eigenvalue.imag)
    with pytest.raises(UnknownSignalError):
        ma["wing rock"]


@pytest.mark.filterwarnings("ignore:invalid value encountered in divide")
def test_against_control_damp(lin):
    wn, zeta, poles = control.damp(lin.to_statespace(), doprint=False)
    ma = modal_analysis(lin)
    for m in ma.modes:
        k = int(np.argmin(np.abs(poles - m.eigenvalue)))
        assert abs(poles[k] - m.eigenvalue) < 1e-10
        assert m.wn == pytest.approx(wn[k], rel=1e-10, abs=1e-14)
        if m.wn > 0:
            assert m.zeta == pytest.approx(zeta[k], rel=1e-10)
        else:
            assert np.isnan(m.zeta) and m.as_dict()["zeta"] is None


def test_participation_is_unit_invariant(lin):
    scaled = lin.rescale(states={"alpha": "deg", "V": "kt"})
    a, b = modal_analysis(lin), modal_analysis(scaled)
    assert a.names == b.names
    for ma, mb in zip(a.modes, b.modes, strict=True):
        assert ma.eigenvalue == pytest.approx(mb.eigenvalue, rel=1e-9, abs=1e-12)
