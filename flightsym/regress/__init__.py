"""Regression baselines: stored stability derivatives / linear models, recomputed and compared in CI.

A *baseline file* (JSON, :mod:`flightsym.regress.baseline`) holds one or more *points*: a bundled model
trimmed at a condition with given arguments and parameter overrides, and the quantities computed there
(``derivatives``, ``A``, ``B``, ``eigenvalues``, ``modes``) with units, the operating point, the model's
definition hash (:func:`model_hash`) and per-quantity tolerances.  :func:`check_baseline` recomputes every
point and compares entry by entry (``|new - old| <= atol + rtol |old|``).

>>> spec = PointSpec("f16", "level", {"speed": 502.0, "altitude": 0.0})   # doctest: +SKIP
>>> save_points("f16.json", [spec])                                       # doctest: +SKIP
>>> report = check_baseline("f16.json"); report.passed                     # doctest: +SKIP

The command line (``flightsym regress save|check``) and the pytest fixture
(:mod:`flightsym.regress.pytest_plugin`) are thin layers over these functions.
"""

from flightsym.regress.baseline import (
    DEFAULT_TOLERANCES,
    FORMAT_NAME,
    FORMAT_VERSION,
    QUANTITIES,
    Baseline,
    BaselineError,
    Tolerance,
    load_baseline,
    write_baseline,
)
from flightsym.regress.compare import (
    EntryResult,
    PointReport,
    QuantityReport,
    RegressionReport,
    check_baseline,
    compare_point,
)
from flightsym.regress.compute import PointSpec, compute_point, save_points
from flightsym.regress.hashing import HASH_COVERS, model_hash

__all__ = [
    "Baseline",
    "BaselineError",
    "Tolerance",
    "DEFAULT_TOLERANCES",
    "QUANTITIES",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "load_baseline",
    "write_baseline",
    "PointSpec",
    "compute_point",
    "save_points",
    "compare_point",
    "check_baseline",
    "RegressionReport",
    "PointReport",
    "QuantityReport",
    "EntryResult",
    "model_hash",
    "HASH_COVERS",
]
