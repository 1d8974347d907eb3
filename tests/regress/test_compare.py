"""Comparison verdicts on hand-made perturbations of a stored point (oracle: |new-old| <= atol + rtol|old|)."""

import copy
from pathlib import Path

import pytest

from flightsym.regress import check_baseline, compare_point, load_baseline

NAVION = Path(__file__).parent / "baselines" / "navion_level.json"


@pytest.fixture
def base():
    return load_baseline(NAVION)


def _verdicts(report):
    return {e.label: e.verdict for q in report.quantities for e in q.entries}


def test_identical_point_passes(base):
    stored = base.points[0]
    r = compare_point(base, stored, copy.deepcopy(stored))
    assert r.passed and not r.hash_changed and not r.warnings
    assert set(_verdicts(r).values()) == {"ok"}


def test_drift_just_beyond_and_within_tolerance(base):
    stored = base.points[0]
    old = stored["quantities"]["derivatives"]["values"]["M_q"]
    tol = base.tolerance(stored, "derivatives[M_q]")
    allowed = tol.atol + tol.rtol * abs(old)
    for factor, verdict in ((0.5, "ok"), (2.0, "DRIFT")):
        cur = copy.deepcopy(stored)
        cur["quantities"]["derivatives"]["values"]["M_q"] = old + factor * allowed
        r = compare_point(base, stored, cur)
        assert _verdicts(r)["derivatives[M_q]"] == verdict
        assert r.passed is (verdict == "ok")
    entry = next(e for q in r.quantities for e in q.failures)
    assert entry.diff == pytest.approx(2.0 * allowed) and entry.unit == "lbf*ft/(rad/s)"
    assert "unchanged model hash" in r.explanation


def test_matrix_entry_drift_is_labelled_by_row_and_column(base):
    stored = base.points[0]
    cur = copy.deepcopy(stored)
    cur["quantities"]["A"]["values"][0][1] += 1.0
    r = compare_point(base, stored, cur)
    rows, cols = stored["quantities"]["A"]["rows"], stored["quantities"]["A"]["cols"]
    assert _verdicts(r)[f"A[{rows[0]},{cols[1]}]"] == "DRIFT"
    assert [e.label for q in r.quantities for e in q.failures] == [f"A[{rows[0]},{cols[1]}]"]


def test_structure_changes_fail(base):
    stored = base.points[0]
    cur = copy.deepcopy(stored)
    cur["quantities"]["B"]["cols"] = cur["quantities"]["B"]["cols"][::-1]
    cur["quantities"]["eigenvalues"]["values"].pop()
    r = compare_point(base, stored, cur)
    v = _verdicts(r)
    assert v["B[shape]"] == "STRUCTURE" and v["eigenvalues[count]"] == "STRUCTURE" and not r.passed


def test_reordered_eigenvalues_and_modes_are_not_drift(base):
    stored = base.points[0]
    cur = copy.deepcopy(stored)
    cur["quantities"]["eigenvalues"]["values"].reverse()
    cur["quantities"]["modes"]["values"].reverse()
    assert compare_point(base, stored, cur).passed


def test_missing_added_and_non_finite_entries(base):
    stored = base.points[0]
    cur = copy.deepcopy(stored)
    del cur["quantities"]["derivatives"]["values"]["X_u"]
    cur["quantities"]["derivatives"]["values"]["X_new"] = 1.0
    cur["quantities"]["derivatives"]["values"]["Z_u"] = None
    cur["quantities"]["modes"]["values"] = [
        m for m in cur["quantities"]["modes"]["values"] if m["name"] != "phugoid"
    ]
    del cur["quantities"]["A"]
    v = _verdicts(compare_point(base, stored, cur))
    assert v["derivatives[X_u]"] == "MISSING" and v["derivatives[Z_u]"] == "MISSING"
    assert v["derivatives[X_new]"] == "added"  # informative only
    assert v["modes[phugoid]"] == "MISSING" and v["A[*]"] == "MISSING"


def test_only_additions_pass(base):
    stored = base.points[0]
    cur = copy.deepcopy(stored)
    cur["quantities"]["derivatives"]["values"]["X_new"] = 1.0
    assert compare_point(base, stored, cur).passed


def test_hash_change_policy(base):
    stored = base.points[0]
    cur = copy.deepcopy(stored)
    cur["model_hash"] = "sha256:" + "0" * 64
    r = compare_point(base, stored, cur)
    assert r.passed and r.hash_changed and "MODEL HASH CHANGED" in r.explanation
    assert len(r.warnings) == 1 and "within tolerance" in r.warnings[0]
    strict = compare_point(base, stored, cur, strict_hash=True)
    assert not strict.passed and not strict.warnings
    cur["quantities"]["derivatives"]["values"]["M_q"] += 100.0
    r = compare_point(base, stored, cur)
    assert not r.passed and "MODEL HASH CHANGED" in r.explanation and not r.warnings


def test_per_entry_tolerance_override_loosens_one_entry(base):
    stored = copy.deepcopy(base.points[0])
    stored["tolerances"] = {"derivatives[M_q]": {"atol": 1000.0}}
    cur = copy.deepcopy(stored)
    cur["quantities"]["derivatives"]["values"]["M_q"] += 999.0
    cur["quantities"]["derivatives"]["values"]["M_alpha"] += 999.0
    v = _verdicts(compare_point(base, stored, cur))
    assert v["derivatives[M_q]"] == "ok" and v["derivatives[M_alpha]"] == "DRIFT"


def test_failed_recomputation_is_a_failure_and_others_are_still_checked(tmp_path, base):
    good = copy.deepcopy(base.points[0])
    bad = copy.deepcopy(good)
    bad["id"] = "navion/level/speed=-5"
    bad["arguments"] = {"speed": -5.0}
    base.points = [bad, good]
    base.path = tmp_path / "x.json"
    report = check_baseline(base)
    assert not report.passed
    assert report.points[0].error and not report.points[0].passed
    assert report.points[1].passed
    text = report.format()
    assert "recomputation failed" in text and "FAIL (1 of 2 point(s))" in text
    d = report.as_dict()
    assert d["success"] is False and d["points"][0]["error"]
