"""The pytest plugin in a user's own suite: check passes, drift fails with the table, the option rewrites.

Runs pytest in a subprocess on a throw-away project whose top-level conftest enables the plugin with
``pytest_plugins = ["flightsym.regress.pytest_plugin"]`` (the documented way).
"""

import json
import subprocess
import sys
import textwrap

import pytest

from flightsym.regress import PointSpec
from flightsym.regress.pytest_plugin import BaselineChecker, BaselineHashWarning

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
        cwd=project,
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    root = tmp_path_factory.mktemp("userproject")
    (root / "conftest.py").write_text('pytest_plugins = ["flightsym.regress.pytest_plugin"]\n')
    (root / "test_user.py").write_text(TEST)
    (root / "baselines").mkdir()
    return root


def test_update_option_creates_and_drift_fails_with_the_table(project):
    base = project / "baselines" / "navion.json"
    proc = _pytest(project, "--flightsym-update-baselines")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads(base.read_text())
    assert set(data["points"][0]["quantities"]) == {"derivatives", "eigenvalues"}
    data["points"][0]["quantities"]["derivatives"]["values"]["Z_alpha"] *= 1.001
    base.write_text(json.dumps(data))
    proc = _pytest(project)
    assert proc.returncode == 1
    assert "derivatives[Z_alpha]" in proc.stdout and "DRIFT" in proc.stdout


SPEC = PointSpec("navion", "level", {"speed": 176.0}, quantities=("eigenvalues",))


def test_checker_in_process(tmp_path):
    checker = BaselineChecker(update=False, root=tmp_path)
    with pytest.raises(pytest.fail.Exception, match="--flightsym-update-baselines"):
        checker.check("b.json", [SPEC])  # missing file
    assert BaselineChecker(update=True, root=tmp_path).check("b.json", [SPEC]) is None
    report = checker.check("b.json", [SPEC])
    assert report.passed and not report.warnings
    other = PointSpec("navion", "level", {"speed": 200.0}, quantities=("eigenvalues",))
    with pytest.raises(pytest.fail.Exception, match="lacks point"):
        checker.check("b.json", [SPEC, other])
    data = json.loads((tmp_path / "b.json").read_text())
    data["points"][0]["model_hash"] = "sha256:" + "2" * 64
    (tmp_path / "b.json").write_text(json.dumps(data))
    with pytest.warns(BaselineHashWarning, match="model hash changed"):
        assert checker.check("b.json", [SPEC]).passed
    with pytest.raises(pytest.fail.Exception, match="MODEL HASH CHANGED"):
        checker.check(tmp_path / "b.json", strict_hash=True)  # absolute path
    with pytest.raises(pytest.fail.Exception, match="no point specs"):
        BaselineChecker(update=True, root=tmp_path).check("new.json")
