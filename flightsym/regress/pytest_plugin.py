"""pytest integration: the ``flightsym_baseline`` fixture and the ``--flightsym-update-baselines`` option.

Enable it in a ``conftest.py`` (top-level, as pytest requires for ``pytest_plugins``)::

    pytest_plugins = ["flightsym.regress.pytest_plugin"]

then, in a test::

    from flightsym.regress import PointSpec

    def test_f16_derivatives(flightsym_baseline):
        flightsym_baseline.check(
            "baselines/f16_level.json",                       # relative to the test file
            [PointSpec("f16", "level", {"speed": 502.0, "altitude": 0.0})],
        )

``check`` recomputes the points stored in the file and fails the test (with the per-quantity table) on drift
beyond tolerance; a changed model hash with unchanged numbers issues a :class:`BaselineHashWarning`.  With
``pytest --flightsym-update-baselines`` the file is (re)written from the given specs (or from the points
already in it), deliberately; a missing file fails the test unless the option is given.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from pathlib import Path

import pytest

from flightsym.regress.baseline import load_baseline
from flightsym.regress.compare import RegressionReport, check_baseline
from flightsym.regress.compute import PointSpec, save_points

__all__ = ["BaselineChecker", "BaselineHashWarning", "pytest_addoption", "flightsym_baseline"]

OPTION = "--flightsym-update-baselines"


class BaselineHashWarning(UserWarning):
    """A baseline's model hash changed while every number stayed within tolerance."""


def pytest_addoption(parser: pytest.Parser) -> None:
    """Add ``--flightsym-update-baselines``."""
    parser.getgroup("flightsym").addoption(
        OPTION,
        action="store_true",
        default=False,
        help="rewrite flightsym regression baselines from the current code instead of checking them",
    )


class BaselineChecker:
    """What the ``flightsym_baseline`` fixture returns.

    Parameters
    ----------
    update : bool
        Rewrite baselines instead of checking them (``--flightsym-update-baselines``).
    root : Path
        Directory relative baseline paths are resolved against (the requesting test file's folder).
    """

    def __init__(self, update: bool, root: Path):
        self.update = update
        self.root = root

    def resolve(self, path: str | os.PathLike) -> Path:
        """``path`` resolved against :attr:`root` when relative."""
        p = Path(path)
        return p if p.is_absolute() else self.root / p

    def check(
        self, path: str | os.PathLike, specs: Sequence[PointSpec] | None = None, *, strict_hash: bool = False
    ) -> RegressionReport | None:
        """Check (or, when updating, rewrite) the baseline at ``path``.

        ``specs`` lists the points the file should hold; when checking, stored points missing from the file
        are a failure (run with the update option to add them).  Returns the report (``None`` after an
        update); fails the test on any drift.
        """
        target = self.resolve(path)
        if self.update:
            if specs is None and not target.exists():
                pytest.fail(f"{target}: no baseline and no point specs to create it from")
            save_points(target, specs)
            return None
        if not target.exists():
            pytest.fail(f"baseline {target} does not exist; create it with pytest {OPTION}")
        baseline = load_baseline(target)
        if specs is not None:
            stored = {p["id"] for p in baseline.points}
            missing = [s.id for s in specs if s.id not in stored]
            if missing:
                pytest.fail(f"baseline {target} lacks point(s) {missing}; add them with pytest {OPTION}")
        report = check_baseline(baseline, strict_hash=strict_hash)
        for w in report.warnings:
            warnings.warn(BaselineHashWarning(w), stacklevel=2)
        if not report.passed:
            pytest.fail(report.format() + f"\n(if the change is intended: pytest {OPTION})", pytrace=False)
        return report


@pytest.fixture
def flightsym_baseline(request: pytest.FixtureRequest) -> BaselineChecker:
    """A :class:`BaselineChecker` for the requesting test (module docstring)."""
    try:
        update = bool(request.config.getoption(OPTION))
    except ValueError:  # the option was not registered (plugin imported without pytest_addoption)
        update = False
    return BaselineChecker(update, Path(str(request.path)).parent)
