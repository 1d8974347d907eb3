"""Automatic reuse of compiled trim problems and linearizers (issue 17) and the trim-side guards (issue 20).

The caches must be invisible: a cached trim or linearization gives exactly the numbers of a freshly
compiled problem (the same arithmetic, so equality is exact), threads sharing a cached problem get exactly
the serial results, and a different model (other parameter defaults) never hits another model's entry.
The guards: non-finite model values end in a failed trim naming what became NaN and where; non-physical
parameters and booleans/strings given as numbers are named errors before any solve.
"""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import flightsym
from flightsym.cache import CompiledCache, fingerprint
from flightsym.cli import main
from flightsym.errors import InertiaError, LinearizationError, SpecificationError, TrimError
from flightsym.linearize.point import LINEARIZERS, Linearizer
from flightsym.trim import TrimProblem, level, trim
from flightsym.trim.problem import PROBLEMS

F16 = dict(speed=502.0, parameters={"xcg": 0.35})


@pytest.fixture(scope="module")
def f16():
    return flightsym.load_model("f16")


def test_fingerprint_is_content_based(f16):
    again = flightsym.load_model("f16")
    assert again is not f16 and fingerprint(again) == fingerprint(f16)
    moved = f16.with_parameters(xcg=0.30)
    assert fingerprint(moved) != fingerprint(f16)


def test_fingerprint_memo_survives_its_weakref_callback_inside_its_own_lock(f16):
    """A model collected while the memo's lock is held by the same thread (the collector runs at any
    allocation, also inside the locked region) must not deadlock: the callback only queues the dead entry,
    which the next insertion removes.  The old callback took the (non-reentrant) lock and hung here."""
    import gc
    import threading

    from flightsym.cache import _FingerprintMemo

    memo = _FingerprintMemo()
    holder = [f16.with_parameters(xcg=0.30)]
    fp = memo(holder[0])
    dead_ident = id(holder[0])

    def collect_under_the_lock():
        with memo._lock:
            holder.clear()
            gc.collect()

    worker = threading.Thread(target=collect_under_the_lock, daemon=True)
    worker.start()
    worker.join(timeout=10)
    assert not worker.is_alive(), "the weakref callback blocked on the memo's lock"
    other = f16.with_parameters(xcg=0.31)
    assert memo(other) == fingerprint(other) and fp == fingerprint(f16.with_parameters(xcg=0.30))
    assert dead_ident not in memo._memo or memo._memo[dead_ident][0]() is not None
    assert id(other) in memo._memo and not memo._dead


def test_plain_trim_reuses_the_compiled_problem_and_agrees_exactly(f16):
    PROBLEMS.clear()
    first = trim(f16, "level", **F16)
    assert PROBLEMS.info().misses == 1
    second = trim(flightsym.load_model("f16"), "level", speed=510.0, parameters={"xcg": 0.35}, guess=first)
    info = PROBLEMS.info()
    assert (info.misses, info.hits, info.size) == (1, 1, 1)
    # the path it replaces: a problem compiled for exactly this spec
    spec = level(f16, speed=510.0).with_parameters(xcg=0.35)
    problem = TrimProblem(f16, spec)
    for _ in range(2):  # the cached problem's second solve runs the compiled loop: so does this one
        problem.compiled_newton()
    fresh = trim(f16, spec, guess=first, problem=problem)
    assert dict(second.free) == dict(fresh.free)
    np.testing.assert_array_equal(second.operating_point.y, fresh.operating_point.y)
    assert second.diagnostics.as_dict() == fresh.diagnostics.as_dict()


def test_a_changed_model_misses_the_cache(f16):
    PROBLEMS.clear()
    base = trim(f16, "level", **F16)
    moved = f16.with_parameters(xcg=0.30)
    other = trim(moved, "level", speed=502.0)
    assert PROBLEMS.info().misses == 2
    assert other.parameters["xcg"] == 0.30 and base.parameters["xcg"] == 0.35
    assert other.inputs["elevator"] != base.inputs["elevator"]


def test_cache_is_bounded_lru(f16):
    cache: CompiledCache[object] = CompiledCache("probe", maxsize=2)
    built = []

    def build(tag):
        built.append(tag)
        return object()

    a = cache.get(f16, "a", lambda: build("a"))
    cache.get(f16, "b", lambda: build("b"))
    assert cache.get(f16, "a", lambda: build("a2")) is a  # hit; "b" is now least recently used
    cache.get(f16, "c", lambda: build("c"))  # evicts "b"
    assert len(cache) == 2
    cache.get(f16, "b", lambda: build("b2"))
    assert built == ["a", "b", "c", "b2"]
    info = cache.info()
    assert (info.hits, info.misses, info.size, info.maxsize) == (1, 4, 2, 2)
    cache.clear()
    assert cache.info().size == 0


def test_threads_sharing_a_cached_problem_get_the_serial_results(f16):
    speeds = [480.0, 500.0, 520.0, 540.0, 560.0, 580.0, 600.0, 620.0]
    serial = [dict(trim(f16, "level", speed=v, parameters={"xcg": 0.35}).free) for v in speeds]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(
            pool.map(lambda v: dict(trim(f16, "level", speed=v, parameters={"xcg": 0.35}).free), speeds * 2)
        )
    assert threaded == serial * 2


def test_plain_linearize_reuses_the_linearizer_and_agrees_exactly(f16):
    op = trim(f16, "level", **F16)
    LINEARIZERS.clear()
    a = flightsym.linearize(f16, op)
    b = flightsym.linearize(flightsym.load_model("f16"), op)
    info = LINEARIZERS.info()
    assert (info.misses, info.hits) == (1, 1)
    ref = Linearizer(f16)(op)
    for m in ("A", "B", "C", "D", "f0"):
        np.testing.assert_array_equal(getattr(a, m), getattr(ref, m))
        np.testing.assert_array_equal(getattr(b, m), getattr(ref, m))


# ------------------------------------------------------------------------------------------- guards
def test_nan_during_trim_is_a_failed_trim_naming_the_equations(f16):
    # 1e7 ft is far above the atmosphere model's range: density and speed of sound become NaN
    with pytest.raises(TrimError) as info:
        trim(f16, "level", speed=502.0, altitude=1e7)
    res = info.value.result
    assert not res.success
    diag = res.diagnostics
    assert diag.non_finite["der(VT)"] == "nan"
    assert set(diag.non_finite_point) == set(diag.unknowns)
    assert "NaN or infinity" in res.message and "der(VT) = nan" in res.message
    json.dumps(res.as_dict())  # the failed result is JSON-ready


def test_cli_nan_trim_ends_in_failed_trim_json(capsys):
    code = main(
        ["trim", "f16", "--condition", "level", "--set", "speed=502", "--set", "altitude=1e7", "--json"]
    )
    out = json.loads(capsys.readouterr().out)
    assert code != 0 and out["success"] is False
    assert out["diagnostics"]["non_finite"]["der(VT)"] == "nan"


def test_non_physical_parameters_are_refused_before_solving(f16):
    with pytest.raises(InertiaError, match="'mass'"):
        trim(f16, "level", speed=502.0, parameters={"mass": 0.0})
    # positive moments, but a product of inertia no mass distribution has
    with pytest.raises(InertiaError, match="Jxz"):
        trim(f16, "level", speed=502.0, parameters={"Jxz": 1e6})


@pytest.mark.parametrize(
    "kwargs",
    [
        {"speed": True},
        {"speed": "502"},
        {"speed": 502.0, "parameters": {"xcg": "0.3"}},
        {"speed": 502.0, "parameters": {"xcg": False}},
        {"speed": 502.0, "guess": {"alpha": True}},
    ],
)
def test_booleans_and_strings_are_not_numbers(f16, kwargs):
    with pytest.raises(SpecificationError, match="not a number"):
        trim(f16, "level", **kwargs)


def test_sweep_and_linearize_refuse_non_numbers(f16):
    pytest.importorskip("xarray")
    with pytest.raises(SpecificationError, match="not a number"):
        flightsym.sweep(f16, "level", {"speed": [500.0, True]})
    op = trim(f16, "level", **F16)
    values = {**op.states, **op.inputs, "xcg": "0.35"}
    with pytest.raises(SpecificationError, match="not a number"):
        flightsym.linearize(f16, values)


def test_linearize_nan_state_equations_raise(f16):
    op = trim(f16, "level", **F16)
    values = {**op.states, **op.inputs}
    values["altitude"] = 1e7
    with pytest.raises(LinearizationError, match="NaN or infinity"):
        flightsym.linearize(f16, values)


# ------------------------------------------------------------------------------- compiled Newton loop
@pytest.mark.parametrize("start", ["warm", "cold", "far"])
def test_compiled_newton_agrees_with_the_python_loop(f16, start):
    from flightsym.trim.compiled_newton import CONVERGED, newton_function
    from flightsym.trim.newton import newton
    from flightsym.trim.problem import cached_problem

    first = trim(f16, "level", **F16)
    spec = level(f16, speed=560.0).with_parameters(xcg=0.35)
    problem = cached_problem(f16, spec)
    _, c, z_default, s = problem._prepared(spec)
    z0 = {"warm": problem.guess(spec, first), "cold": z_default, "far": 0.5 * z_default + 0.1}[start]
    z, k, status, g, J = newton_function(problem)(z0, c, s, problem.lb, problem.ub, 1e-8, 100)
    ref = newton(problem, z0, c, s, 1e-8, 100)
    assert ref.converged and int(status) == CONVERGED and int(k) == ref.iterations
    # same iteration, linear solves by QR instead of SVD least squares: equal to rounding
    np.testing.assert_allclose(np.asarray(z).ravel(), ref.z, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.asarray(g).ravel(), ref.g, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.asarray(J), ref.J, rtol=1e-12, atol=1e-12)


def test_trim_through_the_compiled_loop_matches_the_python_loop(f16):
    from flightsym.trim.problem import TrimProblem

    first = trim(f16, "level", **F16)
    spec = level(f16, speed=530.0).with_parameters(xcg=0.35)
    compiled = TrimProblem(f16, spec)
    compiled.compiled_newton()  # first request: not built yet
    assert compiled.compiled_newton() is not None
    python = TrimProblem(f16, spec)  # never asked twice: the Python loop
    a = trim(f16, spec, guess=first, problem=compiled)
    b = trim(f16, spec, guess=first, problem=python)
    np.testing.assert_allclose(list(a.free.values()), list(b.free.values()), rtol=1e-12, atol=1e-12)
    assert a.iterations == b.iterations and a.success and b.success
    # a failing trim gives exactly the Python loop's diagnostics (the compiled loop hands over)
    hard = level(f16, speed=90.0).with_parameters(xcg=0.35)
    failing = TrimProblem(f16, hard)
    failing.compiled_newton()
    fa = trim(f16, hard, problem=failing, raise_on_failure=False, fallback=False)
    fb = trim(f16, hard, problem=TrimProblem(f16, hard), raise_on_failure=False, fallback=False)
    assert not fa.success and fa.message == fb.message
    assert fa.diagnostics.as_dict() == fb.diagnostics.as_dict()


# ------------------------------------------------------------------------------------------ batches
def test_trim_batch_equals_single_trims_and_linearize_many_equals_linearizers(f16):
    from flightsym.linearize import linearize_many
    from flightsym.trim import trim_batch

    speeds = [400.0, 502.0, 650.0, 800.0]
    batch = trim_batch(f16, "level", {"speed": speeds}, parameters={"xcg": 0.35})
    assert [r.success for r in batch] == [True] * 4
    for v, res in zip(speeds, batch, strict=True):
        # the path it replaces: one trim from the same (default) start through the compiled loop
        spec = level(f16, speed=v).with_parameters(xcg=0.35)
        problem = TrimProblem(f16, spec)
        for _ in range(2):
            problem.compiled_newton()
        one = trim(f16, spec, problem=problem)
        np.testing.assert_allclose(list(res.free.values()), list(one.free.values()), rtol=1e-12, atol=1e-12)
        assert res.iterations == one.iterations and res.arguments["speed"] == v
        # the Jacobian handed back by the mapped call (column-major per point) gives the same diagnostics
        assert res.diagnostics.condition_number == pytest.approx(one.diagnostics.condition_number, rel=1e-9)
        np.testing.assert_allclose(list(res.residuals.values()), list(one.residuals.values()), atol=1e-12)
    lins = linearize_many(f16, batch)
    for res, lin in zip(batch, lins, strict=True):
        ref = Linearizer(f16)(res)
        for m in ("A", "B", "C", "D"):
            np.testing.assert_allclose(getattr(lin, m), getattr(ref, m), rtol=1e-13, atol=1e-13)


def test_trim_batch_failed_point_gets_the_single_trim_diagnostics(f16):
    from flightsym.trim import trim_batch

    res = trim_batch(f16, "level", [{"speed": 502.0}, {"speed": 90.0}], parameters={"xcg": 0.35})
    assert res[0].success and not res[1].success
    single = trim(f16, "level", speed=90.0, parameters={"xcg": 0.35}, raise_on_failure=False)
    assert res[1].message == single.message
    with pytest.raises(SpecificationError, match="not a number"):
        trim_batch(f16, "level", [{"speed": True}])


def test_warm_start_from_a_point_with_a_non_finite_or_huge_value(f16):
    # Oracle: the definition -- a NaN or infinite warm-start value is refused by name; huge finite values are
    # taken and projected onto the bounds (numpy's clip of the same numbers).
    from flightsym.errors import NonFiniteInputError
    from flightsym.operating_point import OperatingPoint
    from flightsym.trim.problem import cached_problem

    first = trim(f16, "level", **F16)
    op = first.operating_point
    problem = cached_problem(f16, first.spec)

    def point(**values):
        x, u = op.x.copy(), op.u.copy()
        for name, v in values.items():
            if name in f16.states:
                x[f16.states.index(name)] = v
            else:
                u[f16.inputs.index(name)] = v
        return OperatingPoint._trusted(
            op.model_name,
            x,
            u,
            op.nu.copy(),
            op.p.copy(),
            0.0,
            op.xdot.copy(),
            op.y.copy(),
            op.names,
            op.units,
        )

    for bad in (np.nan, np.inf, -np.inf):
        with pytest.raises(NonFiniteInputError, match="guess 'alpha'"):
            problem.guess(first.spec, point(alpha=bad))
    huge = {"alpha": 1e200, "throttle": 1e300, "elevator": -1e300}
    z0 = problem.guess(first.spec, point(**huge))
    for name, v in huge.items():
        i = problem.unknowns.index(name)
        assert z0[i] == np.clip(v, problem.lb[i], problem.ub[i])
    assert np.isfinite(problem.ub[problem.unknowns.index("throttle")])
