"""Correctness of the performance code paths (issues 5 and 6): JIT compilation, the trim warm path, the
linearizer's packed Jacobian and named-value path, the batched singular-E screen and sweep prediction.

Every fast path is checked against the slow path it replaces (numpy's ``lstsq`` / ``svd`` / ``cond``,
``OperatingPoint.from_model``, separate CasADi Jacobians, interpreted CasADi Functions).  No timing
assertions: benchmarks live in ``benchmarks/``.
"""

from __future__ import annotations

import math
import os
import tempfile

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flightsym
from flightsym import compiled as compiled_mod
from flightsym.compiled import casadi_function
from flightsym.errors import NonFiniteInputError, ShapeError, SpecificationError, UnknownSignalError
from flightsym.linearize import Linearizer, as_operating_point
from flightsym.linearize.point import SINGULAR_E_RTOL, _singular_samples
from flightsym.operating_point import OperatingPoint
from flightsym.trim import TrimProblem, level, sweep, trim
from flightsym.trim.newton import lstsq as _lstsq
from flightsym.trim.report import condition_number as _condition_number
from flightsym.trim.sweep import _predict


@pytest.fixture(scope="module")
def f16():
    return flightsym.load_model("f16")


@pytest.fixture(scope="module")
def navion():
    return flightsym.load_model("navion")


@pytest.fixture(scope="module")
def f16_trim(f16):
    return trim(f16, "level", speed=502.0, altitude=0.0, parameters={"xcg": 0.35})


# -- JIT -----------------------------------------------------------------------------------------------
def test_jit_function_with_interpolant_matches_interpreted_and_leaves_no_files():
    # A linear interpolant node (what the F-16 tables compile to) plus ordinary arithmetic.
    table = ca.interpolant("t", "linear", [[0.0, 1.0, 2.0, 4.0]], [0.0, 2.0, 1.0, 5.0])
    x = ca.SX.sym("x", 2)
    y = ca.vertcat(table(x[0]) * ca.sin(x[1]), ca.exp(x[0]) - x[1] ** 3)
    J = ca.densify(ca.jacobian(y, x))
    tmp = tempfile.gettempdir()
    before_tmp = {n for n in os.listdir(tmp) if n.startswith("flightsym_jit_")}
    before_cwd = set(os.listdir("."))
    plain = casadi_function("probe", [x], [y, J])
    jitted = casadi_function("probe", [x], [y, J], jit=True)
    assert {n for n in os.listdir(tmp) if n.startswith("flightsym_jit_")} == before_tmp
    assert set(os.listdir(".")) == before_cwd
    for pt in ([0.3, 0.2], [1.5, -1.0], [3.9, 2.5], [-0.5, 0.1], [5.0, 0.0]):  # incl. extrapolation
        for a, b in zip(plain(pt), jitted(pt), strict=True):
            np.testing.assert_allclose(np.asarray(b), np.asarray(a), rtol=1e-14, atol=1e-14)


def test_jit_without_compiler_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(compiled_mod.shutil, "which", lambda name: None)
    x = ca.SX.sym("x")
    with pytest.raises(SpecificationError, match="C compiler"):
        casadi_function("nocc", [x], [x**2], jit=True)


def test_jit_trim_problem_gives_the_interpreted_trim(f16, f16_trim):
    # Same F-16 problem, interpreted vs JIT-compiled (interpolant tables inside): identical Newton
    # iterates up to rounding (observed bit-identical), so the same point, residuals and diagnostics.
    spec = level(f16, 510.0, 0.0).with_parameters(xcg=0.35)
    plain = trim(f16, spec, guess=f16_trim, problem=TrimProblem(f16, spec))
    fast = trim(f16, spec, guess=f16_trim, problem=TrimProblem(f16, spec, jit=True))
    assert fast.success and plain.success
    np.testing.assert_allclose(fast.x, plain.x, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(fast.u, plain.u, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(fast.operating_point.y, plain.operating_point.y, rtol=1e-12, atol=1e-12)
    assert fast.residuals.keys() == plain.residuals.keys()
    assert fast.residual <= 1e-8
    assert fast.diagnostics.condition_number == pytest.approx(plain.diagnostics.condition_number, rel=1e-9)


def test_jit_linearizer_matches_interpreted(navion):
    op = trim(navion, "level", speed=176.0, altitude=0.0).operating_point
    a, b = Linearizer(navion)(op), Linearizer(navion, jit=True)(op)
    for name in ("A", "B", "G", "C", "D", "f0"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-13, atol=1e-13)
    rng = np.random.default_rng(3)
    xs = op.x + 1e-3 * rng.standard_normal((7, navion.n_states))
    us = np.broadcast_to(op.u, (7, navion.n_inputs))
    nus, ts = np.zeros((7, len(navion.disturbances))), np.zeros(7)
    ra = Linearizer(navion).batch(xs, us, nus, op.p, ts)
    rb = Linearizer(navion, jit=True).batch(xs, us, nus, op.p, ts)
    for key in ra:
        np.testing.assert_allclose(rb[key], ra[key], rtol=1e-13, atol=1e-13)


# -- trim warm path --------------------------------------------------------------------------------------
@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    m=st.integers(1, 12),
    n=st.integers(1, 12),
    rank_drop=st.integers(0, 2),
    seed=st.integers(0, 2**16),
)
def test_lstsq_equals_numpy(m, n, rank_drop, seed):
    # Oracle: numpy.linalg.lstsq(rcond=None) (the same LAPACK gelsd, called through numpy).
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((m, n))
    r = max(1, min(m, n) - rank_drop)
    if r < min(m, n):  # a rank-deficient matrix: the minimum-norm solution must be taken
        A = rng.standard_normal((m, r)) @ rng.standard_normal((r, n))
    b = rng.standard_normal(m)
    np.testing.assert_allclose(_lstsq(A, b), np.linalg.lstsq(A, b, rcond=None)[0], rtol=1e-10, atol=1e-12)


def test_lstsq_nonfinite_falls_back_to_numpy():
    A = np.array([[1.0, np.nan], [0.0, 1.0]])
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.lstsq(A, np.ones(2), rcond=None)
    with pytest.raises(np.linalg.LinAlgError):
        _lstsq(A, np.ones(2))


def test_condition_number_equals_numpy_cond():
    rng = np.random.default_rng(0)
    for shape in ((11, 11), (5, 7), (7, 5)):
        J = rng.standard_normal(shape)
        assert _condition_number(J) == pytest.approx(np.linalg.cond(J), rel=1e-10)
    assert _condition_number(np.zeros((3, 3))) == math.inf
    assert math.isnan(_condition_number(np.zeros((0, 0))))


def test_trim_diagnostics_from_the_newton_jacobian(f16, f16_trim):
    # The condition number is taken from the last Jacobian Newton evaluated (before the polishing step):
    # it must agree with the 2-norm condition number of the exact Jacobian at the returned point.
    spec = level(f16, 502.0, 0.0).with_parameters(xcg=0.35)
    problem = TrimProblem(f16, spec)
    c = problem.values(spec)
    z = np.array([f16_trim.free[n] for n in problem.unknowns])
    _, J = problem.residual_and_jacobian(z, c)
    assert f16_trim.diagnostics.condition_number == pytest.approx(np.linalg.cond(J), rel=1e-6)
    assert set(f16_trim.residuals) == set(problem.equations)
    g = problem.residual(z, c)
    np.testing.assert_allclose([f16_trim.residuals[e] for e in problem.equations], g, atol=1e-15)


def test_trim_operating_point_equals_from_model(f16, f16_trim):
    # The trim result's point comes from one compiled evaluation; the oracle is the validated public path.
    op = f16_trim.operating_point
    ref = OperatingPoint.from_model(f16, op.states, op.inputs, None, op.parameters)
    for name in ("x", "u", "nu", "p", "xdot", "y"):
        np.testing.assert_allclose(getattr(op, name), getattr(ref, name), rtol=1e-14, atol=1e-14)
        assert not getattr(op, name).flags.writeable
    assert op.names == ref.names and dict(op.units) == dict(ref.units)
    assert op.as_dict() == ref.as_dict()


def test_warm_start_from_point_equals_named_guess(f16, f16_trim):
    spec = level(f16, 510.0, 0.0).with_parameters(xcg=0.35)
    problem = TrimProblem(f16, spec)
    op = f16_trim.operating_point
    named = {**op.states, **op.inputs, **op.parameters}
    expected = problem.guess(spec, {k: v for k, v in named.items() if k in problem.kinds})
    np.testing.assert_array_equal(problem.guess(spec, f16_trim), expected)
    np.testing.assert_array_equal(problem.guess(spec, op), expected)


def test_warm_start_bad_points_are_named(f16, f16_trim):
    spec = level(f16, 510.0, 0.0).with_parameters(xcg=0.35)
    problem = TrimProblem(f16, spec)
    op = f16_trim.operating_point
    x = np.array(op.x)
    x[f16.states.index("alpha")] = np.nan
    bad = OperatingPoint._trusted(
        op.model_name, x, np.array(op.u), np.array(op.nu), np.array(op.p), 0.0, np.array(op.xdot),
        np.array(op.y), op.names, op.units,
    )  # fmt: skip
    with pytest.raises(NonFiniteInputError, match="alpha"):
        problem.guess(spec, bad)
    short = OperatingPoint._trusted(
        op.model_name, np.array(op.x[:-1]), np.array(op.u), np.array(op.nu), np.array(op.p), 0.0,
        np.array(op.xdot), np.array(op.y), op.names, op.units,
    )  # fmt: skip
    with pytest.raises(ShapeError, match="f16"):
        problem.guess(spec, short)
    other = OperatingPoint._trusted(
        "other", np.array(op.x), np.array(op.u), np.array(op.nu), np.array(op.p), 0.0, np.array(op.xdot),
        np.array(op.y), op.names, op.units,
    )  # fmt: skip
    with pytest.raises(SpecificationError, match="other"):
        problem.guess(spec, other)


def test_values_are_cached_per_spec_but_new_specs_validated(f16):
    spec = level(f16, 510.0, 0.0).with_parameters(xcg=0.35)
    problem = TrimProblem(f16, spec)
    c1 = problem.values(spec)
    c1[:] = 0.0  # a copy: the cache is not exposed
    np.testing.assert_array_equal(problem.values(spec), TrimProblem(f16, spec).values(spec))
    bad = spec.with_parameters(xcg=99.0)
    with pytest.raises(SpecificationError, match="xcg"):
        problem.values(bad)


# -- linearization ---------------------------------------------------------------------------------------
def test_stacked_jacobian_equals_separate_jacobians(f16, f16_trim):
    # Oracle: the five Jacobians built separately with casadi.jacobian (the previous construction).
    S = f16.symbols
    fun = ca.Function(
        "ref",
        [S.x, S.u, S.nu, S.p, S.t],
        [ca.jacobian(S.f, v) for v in (S.x, S.u, S.nu)] + [ca.jacobian(S.h, v) for v in (S.x, S.u)],
    )
    op = f16_trim.operating_point
    lin = Linearizer(f16)
    raw = lin.matrices(op.x, op.u, op.nu, op.p, op.t)
    ref = [np.asarray(ca.DM(m).full()) for m in fun(op.x, op.u, op.nu, op.p, op.t)]
    # The linearizer's function is merged by casadi.cse (flightsym.compiled.casadi_function), which may
    # reorder equivalent arithmetic: equal to rounding, and exactly zero where the reference is.
    for key, want in zip(("A", "B", "G", "C", "D"), ref, strict=True):
        np.testing.assert_allclose(raw[key], want, rtol=1e-12, atol=1e-12 * np.abs(want).max(initial=1.0))
        np.testing.assert_array_equal(raw[key] == 0, want == 0)
    np.testing.assert_array_equal(
        lin.A_structure, np.asarray(ca.DM(ca.jacobian(S.f, S.x).sparsity(), 1)) != 0
    )


def test_linearize_named_values_equals_operating_point_path(navion):
    # From a mapping, f0 and h come from the packed Jacobian function instead of a separate evaluation.
    op = trim(navion, "level", speed=176.0, altitude=0.0).operating_point
    named = {**op.states, **op.inputs, "t": 0.0}
    lin = Linearizer(navion)
    fast, ref = lin(named), lin(as_operating_point(navion, named))
    for name in ("A", "B", "C", "D", "G", "f0"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(ref, name))
    for name in ("x", "u", "nu", "p", "xdot", "y"):
        np.testing.assert_allclose(
            getattr(fast.operating_point, name), getattr(ref.operating_point, name), rtol=1e-13, atol=1e-13
        )
    nested = lin(op.as_dict())
    np.testing.assert_array_equal(nested.A, ref.A)


def test_linearize_named_values_bad_input(navion):
    op = trim(navion, "level", speed=176.0, altitude=0.0).operating_point
    lin = Linearizer(navion)
    with pytest.raises(UnknownSignalError, match="nonsense"):
        lin({**op.states, "nonsense": 1.0})
    with pytest.raises(ShapeError, match="finite"):
        lin({**op.states, "t": math.inf})
    first = navion.states.names[0]
    with pytest.raises(NonFiniteInputError, match=first):
        lin({**op.states, first: math.nan})


def _svd_singular(E: np.ndarray) -> np.ndarray:
    finite = np.all(np.isfinite(E), axis=(1, 2))
    s = np.linalg.svd(np.where(finite[:, None, None], E, 0.0), compute_uv=False)
    return np.flatnonzero(~finite | (s[:, -1] <= SINGULAR_E_RTOL * s[:, 0]))


def test_singular_screen_equals_svd_criterion():
    # Oracle: the SVD criterion s_min <= SINGULAR_E_RTOL s_max applied to every sample.
    rng = np.random.default_rng(7)
    n = 6
    E = np.eye(n) + 0.05 * rng.standard_normal((40, n, n))  # diagonally dominant: screened out cheaply
    E[3] = rng.standard_normal((n, n))  # general: SVD-checked, regular
    E[5] = np.outer(rng.standard_normal(n), rng.standard_normal(n))  # rank one
    E[8, 2, :] = 0.0  # a zero row
    E[9] = np.diag([1.0, 1.0, 1e-13, 1.0, 1.0, 1.0])  # dominant but numerically singular
    E[11, 0, 0] = np.nan
    E[12, 1, 2] = np.inf
    E[13] = np.diag([1e9, 1.0, 1.0, 1.0, 1.0, 1e-4])  # dominant, condition 1e13: singular by the criterion
    finite = np.all(np.isfinite(E), axis=(1, 2))
    np.testing.assert_array_equal(_singular_samples(E, finite), _svd_singular(E))
    assert {5, 8, 9, 11, 12, 13} <= set(_singular_samples(E, finite).tolist())


# -- sweeps ----------------------------------------------------------------------------------------------
def test_secant_prediction_rules(f16):
    spec = level(f16, 510.0, 0.0)
    problem = TrimProblem(f16, spec)
    z0, z1 = np.full(len(problem.unknowns), 0.1), np.full(len(problem.unknowns), 0.2)
    hist = [
        ({"speed": 400.0, "altitude": 0.0}, z0, problem),
        ({"speed": 410.0, "altitude": 0.0}, z1, problem),
    ]
    pred = _predict(hist, {"speed": 430.0, "altitude": 0.0}, problem)
    want = np.clip(z1 + 2.0 * (z1 - z0), problem.lb, problem.ub)
    np.testing.assert_allclose(pred, want)
    assert _predict(hist, {"speed": 410.0, "altitude": 100.0}, problem) is None  # the snake turned
    assert _predict(hist, {"speed": 450.0, "altitude": 0.0}, problem) is None  # step ratio 4 > 2
    assert _predict(hist, {"speed": 405.0, "altitude": 0.0}, problem) is None  # moving back
    assert _predict(hist[:1], {"speed": 420.0, "altitude": 0.0}, problem) is None
    other = TrimProblem(f16, spec)
    assert _predict(hist, {"speed": 420.0, "altitude": 0.0}, other) is None


def test_sweep_with_prediction_matches_single_trims(f16):
    xr = pytest.importorskip("xarray")
    assert xr is not None
    speeds, alts = [450.0, 500.0, 550.0, 600.0], [0.0, 5000.0, 10000.0]
    ds = sweep(f16, "level", {"speed": speeds, "altitude": alts}, parameters={"xcg": 0.35}, progress=False)
    assert bool(ds["success"].all())
    for v in (450.0, 600.0):
        for h in (0.0, 10000.0):
            ref = trim(f16, "level", speed=v, altitude=h, parameters={"xcg": 0.35})
            pt = ds.sel(speed=v, altitude=h)
            for name in ("alpha", "theta", "throttle", "elevator"):
                assert float(pt[name]) == pytest.approx(ref.free[name], rel=1e-9, abs=1e-10)


# -- on-disk JIT cache ---------------------------------------------------------------------------------
def test_jit_cache_compiles_once_and_reloads_the_same_function(tmp_path, monkeypatch):
    # Oracle: the interpreted CasADi Function of the same graph.
    x = ca.SX.sym("x", 2)
    y = ca.vertcat(ca.sin(x[0]) * x[1] ** 2, ca.exp(-x[1]))
    plain = casadi_function("probe_cache", [x], [y])
    first = casadi_function("probe_cache", [x], [y], jit=True, cache_dir=tmp_path)
    files = sorted(p.name for p in tmp_path.iterdir())
    assert len(files) == 1 and files[0].startswith("probe_cache-") and files[0].endswith(".so")

    def no_compiler(*a, **k):
        raise AssertionError("the cached shared object must be loaded, not compiled again")

    monkeypatch.setattr(compiled_mod, "_compile", no_compiler)
    again = casadi_function("probe_cache", [x], [y], jit=True, cache_dir=tmp_path)
    for pt in ([0.3, 0.2], [-1.5, 2.0]):
        np.testing.assert_allclose(np.asarray(again(pt)), np.asarray(plain(pt)), rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(np.asarray(first(pt)), np.asarray(plain(pt)), rtol=1e-14, atol=1e-15)
    # another graph is another entry; the environment variable chooses the directory
    monkeypatch.undo()
    other = tmp_path / "env"
    monkeypatch.setenv(compiled_mod.CACHE_DIR_ENV, str(other))
    assert compiled_mod.jit_cache_dir() == other
    casadi_function("probe_cache", [x], [2.0 * y], jit=True)
    assert len(list(other.iterdir())) == 1


def test_jit_cache_in_an_unwritable_place_still_compiles(tmp_path):
    x = ca.SX.sym("x")
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    fun = casadi_function("probe_ro", [x], [x**3], jit=True, cache_dir=blocker / "sub")
    assert float(fun(2.0)) == 8.0


def test_buffered_call_reports_a_failed_evaluation():
    # Oracle: CasADi's generic call, which raises for the same evaluation (a QR solve of a singular matrix).
    from flightsym.compiled import BufferedFunction, EvaluationFailed

    A = ca.MX.sym("A", 2, 2)
    b = ca.MX.sym("b", 2)
    fun = ca.Function("solve2", [A, b], [ca.solve(A, b, "qr")])
    with pytest.raises(RuntimeError):
        fun(np.zeros((2, 2)), np.ones(2))
    buffered = BufferedFunction(fun)
    with pytest.raises(EvaluationFailed, match="solve2"):
        buffered(np.zeros(4), np.ones(2))
    np.testing.assert_allclose(buffered(np.array([2.0, 0.0, 0.0, 4.0]), np.ones(2))[0], [0.5, 0.25])


# -- issue 17: compute-kernel fast paths ------------------------------------------------------------------
def _fresh_trim(f16, f16_trim, **kw):
    return trim(f16, "level", speed=510.0, parameters={"xcg": 0.35}, guess=f16_trim, **kw)


def test_converged_trim_defers_its_bookkeeping_with_unchanged_content(f16, f16_trim):
    # Oracle: diagnostics built eagerly from independent numbers -- numpy's cond of the same Jacobian, the
    # bounds and residuals checked here -- the deferred object must read, compare, print, pickle and copy
    # like it.
    import dataclasses
    import pickle

    from flightsym.trim.diagnostics import Diagnostics
    from flightsym.trim.problem import cached_problem

    deferred = ("active_bounds", "bound_values", "unsatisfied", "condition_number")
    res = _fresh_trim(f16, f16_trim)
    d = res.diagnostics
    assert "_source" in vars(d) and not set(deferred) & set(vars(d))  # not computed by the solve itself
    assert d.solver == "newton" and d.residuals == res.residuals  # eager fields: no computation
    assert "_source" in vars(d)
    problem = cached_problem(f16, res.spec)
    z = np.array(list(res.free.values()))
    _, J = problem.residual_and_jacobian(z, problem.values(res.spec))
    s = problem.scale_of(res.spec)
    lower = {
        n: lo for n, v, lo, si in zip(problem.unknowns, z, problem.lb, s, strict=True) if v <= lo + 1e-9 * si
    }
    upper = {
        n: hi for n, v, hi, si in zip(problem.unknowns, z, problem.ub, s, strict=True) if v >= hi - 1e-9 * si
    }
    names = [f.name for f in dataclasses.fields(Diagnostics) if f.name not in deferred]
    eager = problem.structure().updated(
        condition_number=float(np.linalg.cond(J)),
        active_bounds={**dict.fromkeys(lower, "lower"), **dict.fromkeys(upper, "upper")},
        bound_values={**lower, **upper},
        unsatisfied=tuple(e for e, v in res.residuals.items() if abs(v) > 1e-8),
        **{n: getattr(d, n) for n in names},
    )
    assert d.condition_number == pytest.approx(eager.condition_number, rel=1e-10)
    assert "_source" not in vars(d) and set(deferred) <= set(vars(d))  # computed once, then kept
    assert (d.active_bounds, d.bound_values, d.unsatisfied) == (
        eager.active_bounds,
        eager.bound_values,
        eager.unsatisfied,
    )
    same = dataclasses.replace(eager, condition_number=d.condition_number)
    assert d == same and same == d and d.as_dict() == same.as_dict() and repr(d) == repr(same)
    assert d.summary() == same.summary()
    back = pickle.loads(pickle.dumps(_fresh_trim(f16, f16_trim).diagnostics))
    assert type(back) is Diagnostics
    assert back.as_dict()["condition_number"] == pytest.approx(eager.condition_number, rel=1e-10)
    from concurrent.futures import ThreadPoolExecutor

    shared = _fresh_trim(f16, f16_trim).diagnostics  # first reads from several threads at once
    with ThreadPoolExecutor(8) as pool:
        seen = set(pool.map(lambda i: (shared.condition_number, shared.unsatisfied)[i % 2], range(64)))
    assert seen == {shared.condition_number, shared.unsatisfied}
    copied = dataclasses.replace(_fresh_trim(f16, f16_trim).diagnostics, solver="other")
    assert copied.condition_number == d.condition_number and copied.solver == "other"
    assert copied.active_bounds == d.active_bounds
    assert type(d.updated(solver="x")) is Diagnostics and d.updated(solver="x").unsatisfied == d.unsatisfied
    with pytest.raises(TypeError, match="no field"):
        problem.structure().with_deferred(dict, ("no_such_field",))


def test_converged_trim_result_reads_like_an_eagerly_built_one(f16, f16_trim):
    # Oracle: the dataclass constructor (which wraps and copies the mappings) on the same field values
    import dataclasses

    from flightsym.trim.result import TrimResult

    res = _fresh_trim(f16, f16_trim)
    eager = TrimResult(**{f.name: getattr(res, f.name) for f in dataclasses.fields(TrimResult)})
    assert res == eager and res.as_dict() == eager.as_dict() and repr(res) == repr(eager)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.residual = 0.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        res.free["alpha"] = 0.0  # type: ignore[index]
    with pytest.raises(TypeError, match="exactly the fields"):
        TrimResult._trusted(model_name="f16")


def test_failed_trim_computes_its_diagnostics_eagerly(f16):
    from flightsym.trim.diagnostics import Diagnostics

    res = trim(f16, "level", speed=5000.0, altitude=0.0, raise_on_failure=False, fallback=False)
    assert not res.success
    assert type(res.diagnostics) is Diagnostics and math.isfinite(res.diagnostics.condition_number)


def test_merged_trim_jacobian_equals_the_unmerged_one(f16, f16_trim, monkeypatch):
    # Oracle: the same problem compiled without casadi.cse (the previous construction).
    import importlib

    problem_mod = importlib.import_module("flightsym.trim.problem")

    spec = f16_trim.spec
    merged = TrimProblem(f16, spec)
    with monkeypatch.context() as mp:
        mp.setattr(problem_mod.ca, "cse", lambda e: e)
        plain = TrimProblem(f16, spec)
    assert merged.gJ_function.n_instructions() < plain.gJ_function.n_instructions()
    c = merged.values(spec)
    rng = np.random.default_rng(17)
    z0 = np.array(list(f16_trim.free.values()))
    for z in [z0] + [z0 * (1 + 0.05 * rng.standard_normal(z0.size)) for _ in range(5)]:
        (g1, J1), (g2, J2) = merged.residual_and_jacobian(z, c), plain.residual_and_jacobian(z, c)
        np.testing.assert_allclose(g1, g2, rtol=1e-12, atol=1e-12 * np.abs(g2).max())
        np.testing.assert_allclose(J1, J2, rtol=1e-12, atol=1e-12 * np.abs(J2).max())
        np.testing.assert_array_equal(J1 == 0, J2 == 0)


@pytest.mark.parametrize(
    "change, error, match",
    [
        (dict(guess={"nope": 1.0}), UnknownSignalError, "nope"),
        (dict(scale={"xcg": 2.0}), SpecificationError, "scale given for parameter 'xcg'"),
        (dict(derivatives={"nope": 0.0}), UnknownSignalError, "nope"),
        (dict(fixed={"VT": -5.0, "altitude": 0.0, "north": 0.0, "east": 0.0, "psi": 0.0, "phi": 0.0}),
         SpecificationError, "outside its bounds"),
        (dict(parameters={"xcg": 99.0}), SpecificationError, "xcg"),
        (dict(parameters={"nope": 1.0}), UnknownSignalError, "nope"),
    ],
)  # fmt: skip
def test_same_structure_specs_are_validated_like_new_ones(f16, f16_trim, change, error, match):
    # Oracle: validate_spec, the full check a spec of a new structure gets.
    import dataclasses

    from flightsym.trim.problem import validate_spec

    spec = f16_trim.spec
    if "fixed" in change:
        change = {"fixed": {**spec.fixed, "VT": -5.0}}
    bad = dataclasses.replace(spec, **change)
    problem = TrimProblem(f16, spec)
    assert TrimProblem.structure_key(bad) == problem.key
    with pytest.raises(error, match=match) as fast:
        problem.values(bad)
    with pytest.raises(error) as full:
        validate_spec(f16, bad)
    assert str(fast.value) == str(full.value)


def test_jit_compile_builds_several_functions_from_one_shared_object(tmp_path):
    x = ca.SX.sym("x", 2)
    f = ca.Function("kernel_f", [x], [ca.sin(x) * x[0]])
    g = ca.Function("kernel_g", [x], [ca.jacobian(ca.sin(x) * x[0], x)])
    fj, gj = compiled_mod.jit_compile([f, g], cache_dir=tmp_path)
    assert len(list(tmp_path.glob("*.so"))) == 1
    for pt in ([0.3, -1.2], [2.0, 0.5]):
        np.testing.assert_allclose(np.array(fj(pt)), np.array(f(pt)), rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(np.array(gj(pt)), np.array(g(pt)), rtol=1e-14, atol=1e-15)
    with pytest.raises(SpecificationError, match="distinct"):
        compiled_mod.jit_compile([f, f], cache_dir=tmp_path)
