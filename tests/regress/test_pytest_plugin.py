"""The pytest plugin in a user's own suite: check passes, drift fails with the table, the option rewrites.

Runs pytest in a subprocess on a throw-away project whose top-level conftest enables the plugin with
``pytest_plugins = ["flightsym.regress.pytest_plugin"]`` (the documented way).
"""

import json
import subprocess
import sys
import textwrap

import pytest

TEST = textwrap.dedent(
    """
    from flightsym.regress import PointSpec

    def test_navion(flightsym_baseline):
        flightsym_baseline.check(
            "baselines/navion.json",
            [PointSpec("navion", "level", {"speed": 176.0}, quantities=("derivatives", "eigenvalues"))],
        )
    """
)


def _pytest(project, *args):
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *args],
        cwd=project, capture_output=True, text=True, timeout=120,
    )


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    root = tmp_path_factory.mktemp("userproject")
    (root / "conftest.py").write_text('pytest_plugins = ["flightsym.regress.pytest_plugin"]\n')
    (root / "test_user.py").write_text(TEST)
    (root / "baselines").mkdir()
    return root


def test_missing_baseline_fails_then_update_creates_then_check_passes_then_drift_fails(project):
    base = project / "baselines" / "navion.json"
    proc = _pytest(project)
    assert proc.returncode == 1 and "--flightsym-update-baselines" in proc.stdout
    proc = _pytest(project, "--flightsym-update-baselines")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert set(json.loads(base.read_text())["points"][0]["quantities"]) == {"derivatives", "eigenvalues"}
    proc = _pytest(project)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads(base.read_text())
    data["points"][0]["quantities"]["derivatives"]["values"]["Z_alpha"] *= 1.001
    base.write_text(json.dumps(data))
    proc = _pytest(project)
    assert proc.returncode == 1
    assert "derivatives[Z_alpha]" in proc.stdout and "DRIFT" in proc.stdout
    data["points"][0]["quantities"]["derivatives"]["values"]["Z_alpha"] /= 1.001
    data["points"][0]["model_hash"] = "sha256:" + "2" * 64
    base.write_text(json.dumps(data))
    proc = _pytest(project, "-W", "default")
    assert proc.returncode == 0 and "BaselineHashWarning" in proc.stdout
