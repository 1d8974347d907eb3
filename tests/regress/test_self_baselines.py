"""The bundled models' stability derivatives, A, B, eigenvalues and modes match the checked-in baselines.

Oracle: the values this code produced when the baselines were saved (``tests/regress/baselines/*.json``),
within the per-quantity tolerances stored there (defaults rtol 1e-6, atol 1e-8 in model units).
"""

from flightsym.regress import PointSpec

F16 = PointSpec("f16", "level", {"speed": 502.0, "altitude": 0.0})
NAVION = PointSpec("navion", "level", {"speed": 176.0})


def test_f16_level_502_fps_sea_level(flightsym_baseline):
    report = flightsym_baseline.check("baselines/f16_level.json", [F16])
    if report is not None:  # None after --flightsym-update-baselines
        assert report.passed and not report.warnings


def test_navion_level_176_fps(flightsym_baseline):
    report = flightsym_baseline.check("baselines/navion_level.json", [NAVION])
    if report is not None:
        assert report.passed and not report.warnings
        quantities = {q.quantity for q in report.points[0].quantities}
        assert quantities == {"derivatives", "A", "B", "eigenvalues", "modes"}
