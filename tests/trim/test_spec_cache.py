"""The fast paths of a warm plain ``flightsym.trim`` call (issue 17): the spec cache
(:data:`flightsym.trim.solver.SPECS`) and the short compiled Newton loop tried first.

A repeated call takes its spec from the cache instead of building it: the cached spec must equal the spec the
condition builds (field by field, exactly), the trim from it must give exactly the numbers of the path it
replaces (a ready spec passed in: the same arithmetic), calls that differ only in a value's type or sign get
their own entries, and bad input is never cached (each call raises the same error).
"""

from __future__ import annotations

import numpy as np
import pytest

import flightsym
from flightsym.errors import SpecificationError, UnknownSignalError
from flightsym.trim import level, trim
from flightsym.trim.solver import SPECS, _call_key


@pytest.fixture(scope="module")
def f16():
    return flightsym.load_model("f16")


def test_repeated_call_reuses_the_spec_and_agrees_exactly(f16):
    SPECS.clear()
    first = trim(f16, "level", speed=502.0, parameters={"xcg": 0.35})
    a = trim(f16, "level", speed=510.0, parameters={"xcg": 0.35}, guess=first)
    b = trim(flightsym.load_model("f16"), "level", speed=510.0, parameters={"xcg": 0.35}, guess=first)
    info = SPECS.info()
    assert (info.misses, info.hits) == (2, 1)
    assert b.spec is a.spec
    # the path it replaces: the spec built by the condition, passed in ready
    built = level(f16, speed=510.0).with_parameters(xcg=0.35)
    assert built == a.spec and built.as_dict() == a.spec.as_dict()
    fresh = trim(f16, built, guess=first)
    assert dict(fresh.free) == dict(b.free) and fresh.residuals == b.residuals
    np.testing.assert_array_equal(fresh.operating_point.y, b.operating_point.y)
    assert fresh.diagnostics.as_dict() == b.diagnostics.as_dict()


def test_values_differing_in_type_or_sign_get_their_own_entries(f16):
    assert _call_key("level", None, None, {"speed": 510}) != _call_key("level", None, None, {"speed": 510.0})
    assert _call_key("level", None, None, {"altitude": -0.0}) != _call_key(
        "level", None, None, {"altitude": 0.0}
    )
    SPECS.clear()
    whole = trim(f16, "level", speed=510, parameters={"xcg": 0.35})
    real = trim(f16, "level", speed=510.0, parameters={"xcg": 0.35})
    assert SPECS.info().misses == 2
    assert type(whole.spec.arguments["speed"]) is int and type(real.spec.arguments["speed"]) is float
    # values the cache does not key (arrays, condition functions) take the uncached path
    assert _call_key("level", None, None, {"speed": np.array(510.0)}) is None
    assert _call_key(level, None, None, {"speed": 510.0}) is None


def test_bad_input_is_never_cached(f16):
    SPECS.clear()
    for _ in range(2):
        with pytest.raises(UnknownSignalError, match="spede"):
            trim(f16, "level", spede=510.0)
        with pytest.raises(SpecificationError, match="'speed' must be positive"):
            trim(f16, "level", speed=-1.0)
        with pytest.raises(SpecificationError, match="True is a bool"):
            trim(f16, "level", speed=510.0, parameters={"xcg": True})
    assert SPECS.info().size == 0


def test_short_compiled_loop_agrees_exactly_with_the_full_loop(f16, monkeypatch):
    """The short loop tried first runs the full loop's iterations: a warm solve gives exactly the full
    loop's numbers; a solve still running after SHORT_ITERATIONS goes on in the full loop."""
    from flightsym.compiled import BufferedFunction
    from flightsym.trim import newton as newton_module
    from flightsym.trim.compiled_newton import newton_function
    from flightsym.trim.newton import solve_newton
    from flightsym.trim.problem import TrimProblem

    first = trim(f16, "level", speed=502.0, parameters={"xcg": 0.35})
    spec = level(f16, speed=510.0).with_parameters(xcg=0.35)
    problem = TrimProblem(f16, spec)
    for _ in range(2):
        full = problem.compiled_newton()
    short = problem.compiled_newton_short()
    assert full is not None and short is not None
    _, c, _, s = problem._prepared(spec)
    for z0 in (problem.guess(spec, first), problem.guess(spec)):  # warm, cold
        out = solve_newton(problem, z0, c, s, 1e-8, 100)
        z, k, status, g, J = full(z0, c, s, problem.lb, problem.ub, 1e-8, 100)
        assert out.converged and int(status[0]) == 1
        assert out.iterations == int(k[0])
        np.testing.assert_array_equal(out.z, z)
        np.testing.assert_array_equal(out.g, g)
        np.testing.assert_array_equal(out.J, J)
    # a solve the short loop cannot finish (a loop of one iteration here) goes on in the full loop, which
    # returns exactly what it returns alone
    monkeypatch.setattr(newton_module, "SHORT_ITERATIONS", 1)
    problem._compiled_newton_short = BufferedFunction(newton_function(problem, 1))
    z0 = problem.guess(spec)
    _, ks, sts, _, _ = problem.compiled_newton_short()(z0, c, s, problem.lb, problem.ub, 1e-8, 100)
    assert (int(sts[0]), int(ks[0])) == (0, 1)
    out = solve_newton(problem, z0, c, s, 1e-8, 100)
    z, k, status, g, J = full(z0, c, s, problem.lb, problem.ub, 1e-8, 100)
    assert out.converged and int(k[0]) > 1 and out.iterations == int(k[0])
    np.testing.assert_array_equal(out.z, z)
    np.testing.assert_array_equal(out.J, J)


def test_short_loop_point_values_are_bitwise_the_separate_evaluation(f16):
    """The short compiled loop returns x, u, p, dζ/dt and y at its end point in the same call; they must
    be exactly what TrimProblem.point_values gives there, and the trim's operating point is built from
    them only when the result's z is the loop's."""
    from flightsym.trim.newton import solve_newton
    from flightsym.trim.problem import TrimProblem

    first = trim(f16, "level", speed=502.0, parameters={"xcg": 0.35})
    spec = level(f16, speed=510.0).with_parameters(xcg=0.35)
    problem = TrimProblem(f16, spec)
    _, c, _, s = problem._prepared(spec)
    z0 = problem.guess(spec, first)
    assert solve_newton(problem, z0, c, s, 1e-8, 100).point is None  # first solve: the Python loop
    out = solve_newton(problem, z0, c, s, 1e-8, 100)  # second: the compiled loops are built
    assert out.converged and out.point is not None
    for got, want in zip(out.point, problem.point_values(out.z, c), strict=True):
        np.testing.assert_array_equal(got, want)
    res = trim(f16, "level", speed=510.0, parameters={"xcg": 0.35}, guess=first, problem=problem)
    op = res.operating_point
    x, u, p, xdot, y = problem.point_values(np.array(list(res.free.values())), c)
    for got, want in ((op.x, x), (op.u, u), (op.p, p), (op.xdot, xdot), (op.y, y)):
        np.testing.assert_array_equal(got, want)
