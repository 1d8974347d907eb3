"""The numpy evaluation of SX instruction lists (flightsym.vectorized) against CasADi's virtual machine.

The reference is CasADi itself: the same Function evaluated point by point through ``Function.map``.
Operations IEEE 754 rounds correctly (+ - * /, sqrt, floor, fmin, comparisons...) must agree bit for bit;
the transcendental ones (numpy's implementations against the C library's) to 4 ulp.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flightsym
from flightsym.linearize import Linearizer
from flightsym.vectorized import SUPPORTED, NotVectorizable, VectorizedFunction

EDGE = np.array([0.0, -0.0, 1.0, -1.0, 0.5, -2.5, 3.0, 1e-300, -1e300, np.inf, -np.inf, np.nan, 0.75, 7.0])


def _vm(fun: ca.Function, *args: np.ndarray) -> list[np.ndarray]:
    """``fun`` at each of the N points (rows of ``args``) by CasADi's own map: ``(nnz_out, N)`` arrays."""
    N = max(a.shape[0] for a in args)
    cols = [ca.DM(np.broadcast_to(a, (N, a.shape[1])).T) for a in args]
    res = fun.map(N)(*cols)
    res = res if isinstance(res, (list, tuple)) else [res]
    return [
        np.asarray(ca.densify(r), dtype=float).reshape(fun.nnz_out(j), N, order="F")
        for j, r in enumerate(res)
    ]


def _grid(k: int) -> np.ndarray:
    """All pairs of the edge values (``(len(EDGE)**2, 2)``) plus random values, ``k`` columns."""
    a, b = np.meshgrid(EDGE, EDGE)
    pairs = np.column_stack([a.ravel(), b.ravel()])
    rng = np.random.default_rng(7)
    rand = rng.uniform(-4, 4, (200, 2))
    pts = np.vstack([pairs, rand])
    return pts if k == 2 else pts[:, :k]


EXACT_BINARY = {
    "add": lambda x, y: x + y,
    "sub": lambda x, y: x - y,
    "mul": lambda x, y: x * y,
    "div": lambda x, y: x / y,
    "lt": lambda x, y: x < y,
    "le": lambda x, y: x <= y,
    "eq": lambda x, y: x == y,
    "ne": lambda x, y: x != y,
    "and": ca.logic_and,
    "or": ca.logic_or,
    "if_else_zero": lambda x, y: ca.if_else(x, y, 0),
    "fmin": ca.fmin,
    "fmax": ca.fmax,
    "fmod": ca.fmod,
    "copysign": ca.copysign,
    "hypot": ca.hypot,
}
EXACT_UNARY = {
    "neg": lambda x: -x,
    "not": ca.logic_not,
    "twice": lambda x: 2 * x,
    "sq": lambda x: x**2,
    "sqrt": ca.sqrt,
    "inv": lambda x: 1 / x,
    "fabs": ca.fabs,
    "sign": ca.sign,
    "floor": ca.floor,
    "ceil": ca.ceil,
}
INEXACT = {
    "pow": lambda x, y: x**y,
    "constpow": lambda x, y: x**3.5 + y,
    "atan2": ca.atan2,
    "exp": lambda x, y: ca.exp(x),
    "log": lambda x, y: ca.log(x),
    "sin": lambda x, y: ca.sin(x),
    "cos": lambda x, y: ca.cos(x),
    "tan": lambda x, y: ca.tan(x),
    "asin": lambda x, y: ca.asin(x),
    "acos": lambda x, y: ca.acos(x),
    "atan": lambda x, y: ca.atan(x),
    "sinh": lambda x, y: ca.sinh(x),
    "cosh": lambda x, y: ca.cosh(x),
    "tanh": lambda x, y: ca.tanh(x),
    "asinh": lambda x, y: ca.asinh(x),
    "acosh": lambda x, y: ca.acosh(x),
    "atanh": lambda x, y: ca.atanh(x),
    "log1p": lambda x, y: ca.log1p(x),
    "expm1": lambda x, y: ca.expm1(x),
}


def _pair_function(expr) -> ca.Function:
    x = ca.SX.sym("x", 2)
    return ca.Function("op", [x], [expr(x[0], x[1])])


@pytest.mark.parametrize("name", sorted(EXACT_BINARY) + sorted(EXACT_UNARY))
def test_correctly_rounded_operations_are_bitwise_the_virtual_machines(name):
    expr = EXACT_BINARY.get(name) or (lambda x, y, f=EXACT_UNARY[name]: f(x))
    fun = _pair_function(expr)
    pts = _grid(2)
    with np.errstate(all="ignore"):
        got = VectorizedFunction(fun)(pts)[0]
    want = _vm(fun, pts)[0]
    # bitwise, NaN for NaN and signed zeros included
    np.testing.assert_array_equal(got.view(np.int64), want.view(np.int64))


@pytest.mark.parametrize("name", sorted(INEXACT))
def test_transcendental_operations_agree_to_a_few_ulp(name):
    fun = _pair_function(INEXACT[name])
    pts = _grid(2)
    with np.errstate(all="ignore"):
        got = VectorizedFunction(fun)(pts)[0]
    want = _vm(fun, pts)[0]
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    ok = ~np.isnan(want)
    np.testing.assert_array_equal(np.isinf(got[ok]), np.isinf(want[ok]))
    fin = ok & np.isfinite(want)
    assert np.all(np.abs(got[fin] - want[fin]) <= 4 * np.spacing(np.abs(want[fin]))), name


def test_every_supported_operation_is_exercised():
    seen: set[int] = set()
    for expr in [*EXACT_BINARY.values(), *INEXACT.values()]:
        fun = _pair_function(expr)
        seen |= {fun.instruction_id(k) for k in range(fun.n_instructions())}
    for f in EXACT_UNARY.values():
        fun = _pair_function(lambda x, y, f=f: f(x))
        seen |= {fun.instruction_id(k) for k in range(fun.n_instructions())}
    untested = SUPPORTED - seen - {ca.OP_CALL}  # calls: tests below
    names = {getattr(ca, k): k for k in dir(ca) if k.startswith("OP_")}
    assert not untested, sorted(names[o] for o in untested)


def _call_function() -> tuple[ca.Function, ca.Function]:
    """A function with call nodes: an interpolant at a cell number and a never-inlined SX function with a
    constant argument, a 2-nonzero input and an unused output."""
    data = np.arange(40.0) ** 1.5 / 7.0
    cells = ca.interpolant("cells", "linear", [list(range(20))], np.ravel(data.reshape(20, 2), order="F"))
    a, b = ca.SX.sym("a", 2), ca.SX.sym("b")
    inner = ca.Function("inner", [a, b], [a * b, ca.sin(b), a[0] + 1], {"never_inline": True})
    x = ca.SX.sym("x", 3)
    c = cells(ca.floor(ca.fmin(ca.fmax(x[0], 0), 19)))
    r = inner(ca.vertcat(x[1], 0.25), x[2])
    f = ca.Function("f", [x], [ca.vertcat(c * x[1], r[0] + r[2]), r[1] * x[0]])
    return f, cells


@pytest.mark.parametrize("cells", ["integers", "non-integers", "nan", "one point"])
def test_call_nodes_are_evaluated_once_per_distinct_argument(cells):
    f, _ = _call_function()
    rng = np.random.default_rng(3)
    N = 1 if cells == "one point" else 500
    pts = rng.uniform(-3, 25, (N, 3))
    if cells == "integers":
        pts[:, 0] = np.round(pts[:, 0])
    if cells == "nan":
        pts[::7, 0] = np.nan
        pts[::5, 2] = np.nan
    vec = VectorizedFunction(f)
    assert vec.n_calls == 2
    got, want = vec(pts), _vm(f, pts)
    for g, w in zip(got, want, strict=True):
        np.testing.assert_array_equal(g, w)


def test_blocks_and_shared_rows_give_the_single_block_result():
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 3)
    f = ca.Function("f", [x, p], [ca.vertcat(x[0] * p[0] + ca.sin(x[1]), p[2] / x[1]), ca.sumsqr(x) * p[1]])
    rng = np.random.default_rng(1)
    xs, p0 = rng.standard_normal((37, 2)), np.array([1.5, -2.0, 0.25])
    whole = VectorizedFunction(f)(xs, p0)
    for block in (1, 5, 36, 37, 100):
        parts = VectorizedFunction(f, block=block)(xs, np.tile(p0, (37, 1)))
        for a, b in zip(whole, parts, strict=True):
            np.testing.assert_array_equal(a, b)
    for a, b in zip(whole, _vm(f, xs, p0[None, :]), strict=True):
        np.testing.assert_array_equal(a, b)
    assert whole[0].shape == (2, 37) and whole[1].shape == (1, 37)


def test_bad_functions_and_inputs_are_named():
    x = ca.MX.sym("x")
    with pytest.raises(NotVectorizable, match="only SX Functions"):
        VectorizedFunction(ca.Function("m", [x], [2 * x]))
    with pytest.raises(NotVectorizable, match="only SX Functions"):
        VectorizedFunction("not a function")  # type: ignore[arg-type]
    y, z = ca.SX.sym("y"), ca.SX.sym("z")
    with pytest.raises(NotVectorizable, match="free variables"):
        VectorizedFunction(ca.Function("free", [y], [y * z], {"allow_free": True}))
    with pytest.raises(NotVectorizable, match=r"instruction \d+ is OP_ERF"):
        VectorizedFunction(ca.Function("erf", [y], [ca.erf(y)]))
    f = ca.Function("f", [y, ca.SX.sym("w", 2)], [y])
    vec = VectorizedFunction(f)
    with pytest.raises(ValueError, match="takes 2 inputs, got 1"):
        vec(np.zeros((3, 1)))
    with pytest.raises(ValueError, match=r"input 1 of 'f' must be \(N, 2\), got shape \(3, 3\)"):
        vec(np.zeros((3, 1)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="disagree on the number of points"):
        vec(np.zeros((3, 1)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="block must be a positive"):
        VectorizedFunction(f, block=0)


_OPS = [
    lambda a, b: a + b,
    lambda a, b: a * b,
    lambda a, b: a - 2.5 * b,
    lambda a, b: a / (1 + b**2),
    lambda a, b: ca.fmax(a, b),
    lambda a, b: ca.if_else(a < b, a, b),
    lambda a, b: ca.sqrt(ca.fabs(a)) + b,
    lambda a, b: ca.floor(a) * b,
]


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, len(_OPS) - 1), st.integers(0, 50), st.integers(0, 50)),
        min_size=1,
        max_size=30,
    )
)
def test_random_graphs_are_bitwise_the_virtual_machines(recipe):
    # random expression graphs of correctly rounded operations over three inputs: the register reuse
    # of CasADi's work vector (outputs written over inputs) is exercised in every shape
    x = ca.SX.sym("x", 3)
    nodes = [x[0], x[1], x[2]]
    for op, i, j in recipe:
        nodes.append(_OPS[op](nodes[i % len(nodes)], nodes[j % len(nodes)]))
    f = ca.Function("g", [x], [ca.vertcat(*nodes[-3:]), nodes[len(nodes) // 2]], {"cse": True})
    pts = np.random.default_rng(len(recipe)).uniform(-3, 3, (64, 3))
    with np.errstate(all="ignore"):
        got = VectorizedFunction(f)(pts)
    for g, w in zip(got, _vm(f, pts), strict=True):
        np.testing.assert_array_equal(g, w)


@pytest.mark.parametrize("vehicle", ["f16", "navion"])
def test_linearizer_batch_vectorized_equals_its_maps(vehicle, monkeypatch):
    # the batch of VECTORIZE_MIN points or more runs through VectorizedFunction; the CasADi maps
    # (the path below the threshold) must give the same matrices, bit for bit
    from flightsym.linearize import point as point_module

    model = flightsym.load_model(vehicle)
    op = flightsym.trim(model, "level", speed=502.0 if vehicle == "f16" else 176.0)
    N = point_module.VECTORIZE_MIN + 3
    rng = np.random.default_rng(5)
    xs = op.x + 1e-3 * rng.standard_normal((N, model.n_states)) * np.maximum(1.0, np.abs(op.x))
    us = np.broadcast_to(op.u, (N, model.n_inputs))
    nus, ts = np.zeros((N, len(model.disturbances))), np.zeros(N)
    lin = Linearizer(model)
    fast = lin.batch(xs, us, nus, op.p, ts)
    assert lin._vectorized is not None
    assert lin._vectorized.n_calls == (5 if vehicle == "f16" else 0)  # the F-16's indexed table fetches
    monkeypatch.setattr(point_module, "VECTORIZE_MIN", 10**9)
    slow = Linearizer(model).batch(xs, us, nus, op.p, ts)
    assert fast.keys() == slow.keys()
    for key in fast:
        np.testing.assert_array_equal(fast[key], slow[key], err_msg=key)


def test_linearizer_batch_without_a_vectorizable_function_uses_maps(monkeypatch):
    from flightsym.linearize import point as point_module

    model = flightsym.load_model("navion")
    op = flightsym.trim(model, "level", speed=176.0)
    lin = Linearizer(model)

    def refuse(fun):
        raise NotVectorizable("refused for the test")

    monkeypatch.setattr(point_module, "VectorizedFunction", refuse)
    N = point_module.VECTORIZE_MIN
    xs = np.tile(op.x, (N, 1))
    raw = lin.batch(xs, np.tile(op.u, (N, 1)), np.zeros((N, len(model.disturbances))), op.p, np.zeros(N))
    assert lin._vectorized is None and not lin._vectorize
    one = lin.matrices(op.x, op.u, np.zeros(len(model.disturbances)), op.p, 0.0)
    np.testing.assert_array_equal(raw["A"][-1], one["A"])
