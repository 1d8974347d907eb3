"""An SX Function evaluated at many points at once: its instruction list run as numpy array operations.

CasADi's virtual machine evaluates an ``SXFunction`` one point at a time, one instruction after another;
``Function.map`` repeats that per point.  :class:`VectorizedFunction` reads the same instruction list
(``instruction_id`` / ``instruction_input`` / ``instruction_output`` / ``instruction_constant``) once and
runs every instruction as one numpy operation over a block of points: the work vector becomes a
``(work size, points)`` array and ``w[o] = w[a] * w[b]`` becomes ``numpy.multiply(W[a], W[b], out=W[o])``.
The Python cost is per instruction, not per point, so for thousands of points the cost per point is that
of numpy's inner loops (the F-16's linearization, 2194 instructions: ~2-3 µs per point against 15 µs per
point in the virtual machine).

Exactness.  The operations are the virtual machine's in the same order on the same operands, and IEEE 754
makes ``+ - * /``, ``sqrt``, ``floor``, ``ceil``, ``fabs``, ``fmin``, ``fmax``, ``fmod``, ``copysign`` and the
comparisons correctly rounded or exact in both, so results built from them are bitwise equal.  The
transcendental functions (``sin``, ``exp``, ``pow``...) are numpy's implementations, which may differ from
the C library's by an ulp.  A call node (``OP_CALL``: an interpolant, an external function) is evaluated by
CasADi itself, once per distinct argument among the block's points, and scattered back.

An instruction outside :data:`SUPPORTED` makes the constructor raise :class:`NotVectorizable`; callers
fall back to ``Function.map``.  Threads do not help here (the per-instruction dispatch holds the GIL and
the inner loops are memory-bound), so blocks run one after another.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np

__all__ = ["VectorizedFunction", "NotVectorizable", "BLOCK", "SUPPORTED"]

#: Points per block: one work array of ``(work size, BLOCK)`` doubles (the F-16 linearization: 291 x 16384,
#: 38 MB) -- large enough that the per-instruction Python cost (~1 µs) is small per point.
BLOCK = 16384


class NotVectorizable(ValueError):
    """The Function cannot be evaluated by :class:`VectorizedFunction` (the message says why)."""


def _if_else_zero(c: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
    # CasADi: if_else_zero(c, y) = (c == 0) ? 0 : y -- a NaN y is dropped where c is 0, a NaN c keeps y
    np.copyto(out, np.where(c != 0, y, 0.0))


def _sign(x: np.ndarray, out: np.ndarray) -> None:
    # CasADi: x < 0 ? -1 : (x > 0 ? 1 : x) -- signed zeros and NaN pass through
    np.copyto(out, np.where(x < 0, -1.0, np.where(x > 0, 1.0, x)))


def _fmin(x: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
    # as the virtual machine computes it: x on ties (fmin(-0, 0) is -0, fmin(0, -0) is 0), a NaN ignored
    np.copyto(out, np.where((x <= y) | np.isnan(y), x, y))


def _fmax(x: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
    np.copyto(out, np.where((x >= y) | np.isnan(y), x, y))


def _logical_and(x: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
    np.logical_and(x, y, out=out)


def _logical_or(x: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
    np.logical_or(x, y, out=out)


def _logical_not(x: np.ndarray, out: np.ndarray) -> None:
    np.logical_not(x, out=out)


def _twice(x: np.ndarray, out: np.ndarray) -> None:
    np.add(x, x, out=out)  # 2 x, exactly


#: Binary instructions: CasADi operation -> ``f(x, y, out)``.
_BINARY: dict[int, Callable[..., Any]] = {
    ca.OP_ADD: np.add,
    ca.OP_SUB: np.subtract,
    ca.OP_MUL: np.multiply,
    ca.OP_DIV: np.divide,
    ca.OP_POW: np.power,
    ca.OP_CONSTPOW: np.power,
    ca.OP_LT: np.less,
    ca.OP_LE: np.less_equal,
    ca.OP_EQ: np.equal,
    ca.OP_NE: np.not_equal,
    ca.OP_AND: _logical_and,
    ca.OP_OR: _logical_or,
    ca.OP_IF_ELSE_ZERO: _if_else_zero,
    ca.OP_FMIN: _fmin,
    ca.OP_FMAX: _fmax,
    ca.OP_FMOD: np.fmod,
    ca.OP_ATAN2: np.arctan2,
    ca.OP_COPYSIGN: np.copysign,
    ca.OP_HYPOT: np.hypot,
}

#: Unary instructions: CasADi operation -> ``f(x, out)``.
_UNARY: dict[int, Callable[..., Any]] = {
    ca.OP_NEG: np.negative,
    ca.OP_NOT: _logical_not,
    ca.OP_TWICE: _twice,
    ca.OP_SQ: np.square,
    ca.OP_SQRT: np.sqrt,
    ca.OP_INV: np.reciprocal,
    ca.OP_FABS: np.fabs,
    ca.OP_SIGN: _sign,
    ca.OP_FLOOR: np.floor,
    ca.OP_CEIL: np.ceil,
    ca.OP_EXP: np.exp,
    ca.OP_LOG: np.log,
    ca.OP_SIN: np.sin,
    ca.OP_COS: np.cos,
    ca.OP_TAN: np.tan,
    ca.OP_ASIN: np.arcsin,
    ca.OP_ACOS: np.arccos,
    ca.OP_ATAN: np.arctan,
    ca.OP_SINH: np.sinh,
    ca.OP_COSH: np.cosh,
    ca.OP_TANH: np.tanh,
    ca.OP_ASINH: np.arcsinh,
    ca.OP_ACOSH: np.arccosh,
    ca.OP_ATANH: np.arctanh,
    ca.OP_LOG1P: np.log1p,
    ca.OP_EXPM1: np.expm1,
}

_STRUCTURAL = (ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_CALL)
#: Every CasADi operation code the evaluator runs.
SUPPORTED = frozenset(_BINARY) | frozenset(_UNARY) | frozenset(_STRUCTURAL)

# instruction kinds of the decoded program
_BIN, _UN, _IN, _OUT, _CONST, _CALL = range(6)

_OP_NAMES = {getattr(ca, k): k for k in dir(ca) if k.startswith("OP_")}


def _distinct(args: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(rows, inverse)``: the distinct rows of ``args`` (``(N, k)``) and each point's row number.

    A call node is usually a table fetch at a cell number -- one integer of a small range -- which is
    counted without sorting; anything else goes through ``numpy.unique`` (signed zeros are one value).
    """
    if args.shape[1] == 1:
        k = args[:, 0]
        lo, hi = (float(k.min()), float(k.max())) if k.size else (0.0, 0.0)
        # an integer lo below 2**52 makes k - lo exact for integer k, and lo + (k - lo) == k
        if lo == math.floor(lo) and abs(lo) < 2.0**52 and math.isfinite(hi) and hi - lo <= 4 * k.size + 64:
            offset = k - lo
            idx = offset.astype(np.intp)
            if np.array_equal(idx, offset):  # integer-valued
                present = np.zeros(int(hi - lo) + 1, dtype=bool)
                present[idx] = True
                values = np.flatnonzero(present)
                number = np.cumsum(present) - 1
                return (values + lo).reshape(-1, 1), number[idx]
        uniq, inverse = np.unique(k, return_inverse=True)
        return uniq.reshape(-1, 1), inverse.reshape(-1)
    uniq, inverse = np.unique(args, axis=0, return_inverse=True)
    return uniq, inverse.reshape(-1)


class _Call:
    """A call node: its Function, the work rows of its argument nonzeros and of its result nonzeros."""

    __slots__ = ("fun", "inputs", "outputs", "in_sizes", "out_sizes")

    def __init__(self, fun: ca.Function, inputs: list[int], outputs: list[int]):
        self.fun = fun
        self.inputs = inputs
        self.outputs = outputs
        self.in_sizes = [fun.nnz_in(j) for j in range(fun.n_in())]
        self.out_sizes = [fun.nnz_out(j) for j in range(fun.n_out())]
        if sum(self.in_sizes) != len(inputs) or sum(self.out_sizes) != len(outputs):  # pragma: no cover
            raise NotVectorizable(f"call of {fun.name()!r}: unexpected instruction layout")

    def __call__(self, W: np.ndarray) -> None:
        n = W.shape[1]
        args = np.empty((n, len(self.inputs)))
        for j, r in enumerate(self.inputs):
            args[:, j] = W[r] if r >= 0 else 0.0
        uniq, inverse = _distinct(args)
        m = uniq.shape[0]
        fun = self.fun
        ins, k = [], 0
        for j, size in enumerate(self.in_sizes):
            sp = ca.repmat(fun.sparsity_in(j), 1, m)
            ins.append(ca.DM(sp, np.ascontiguousarray(uniq[:, k : k + size]).ravel()))
            k += size
        res = fun.call(ins)
        vals = np.empty((m, len(self.outputs)))
        k = 0
        for j, size in enumerate(self.out_sizes):
            vals[:, k : k + size] = np.asarray(res[j].nonzeros(), dtype=float).reshape(m, size)
            k += size
        for j, r in enumerate(self.outputs):
            if r >= 0:
                np.take(vals[:, j], inverse, out=W[r])


class VectorizedFunction:
    """Evaluate an SX ``ca.Function`` at ``N`` points at once (see the module docstring).

    Parameters
    ----------
    fun : casadi.Function
        An ``SXFunction`` without free variables.  Raises :class:`NotVectorizable` otherwise, or when it
        has an instruction outside :data:`SUPPORTED`.
    block : int
        Points per block (:data:`BLOCK`).

    Calling it with one ``(N, nnz_in_i)`` array per input (a ``(1, nnz_in_i)`` or 1-D row is shared by every
    point) returns one
    ``(nnz_out_j, N)`` array per output: column ``k`` holds the output nonzeros at point ``k``, as
    ``Function.map`` would return them.  Instances hold no evaluation state: concurrent calls are safe.
    """

    def __init__(self, fun: ca.Function, *, block: int = BLOCK):
        if not isinstance(fun, ca.Function) or not fun.is_a("SXFunction"):
            what = fun.class_name() if isinstance(fun, ca.Function) else type(fun).__name__
            raise NotVectorizable(f"only SX Functions are vectorized, got {what}")
        if fun.has_free():
            raise NotVectorizable(f"{fun.name()!r} has free variables")
        if int(block) < 1:
            raise ValueError(f"block must be a positive number of points, got {block}")
        self.function = fun
        self.block = int(block)
        self.n_work = int(fun.sz_w())
        self.in_sizes = tuple(int(fun.nnz_in(i)) for i in range(fun.n_in()))
        self.out_sizes = tuple(int(fun.nnz_out(i)) for i in range(fun.n_out()))
        calls: list[Any] = []
        program: list[tuple] = []
        sx: Any = None
        for k in range(fun.n_instructions()):
            op = fun.instruction_id(k)
            i, o = fun.instruction_input(k), fun.instruction_output(k)
            if op in _BINARY:
                program.append((_BIN, _BINARY[op], (i[0], i[1], o[0])))
            elif op in _UNARY:
                program.append((_UN, _UNARY[op], (i[0], o[0])))
            elif op == ca.OP_INPUT:
                program.append((_IN, None, (i[0], i[1], o[0])))
            elif op == ca.OP_OUTPUT:
                program.append((_OUT, None, (o[0], o[1], i[0])))
            elif op == ca.OP_CONST:
                program.append((_CONST, None, (float(fun.instruction_constant(k)), o[0])))
            elif op == ca.OP_CALL:
                if sx is None:
                    sx = fun.instructions_sx()
                call = _Call(sx[k].which_function(), list(i), list(o))
                calls.append(call)
                program.append((_CALL, None, (call,)))
            else:
                name = _OP_NAMES.get(op, str(op))
                raise NotVectorizable(f"{fun.name()!r}: instruction {k} is {name}, which is not vectorized")
        self._program = tuple(program)
        self.n_calls = len(calls)

    def __repr__(self) -> str:
        return (
            f"VectorizedFunction({self.function.name()!r}, {len(self._program)} instructions, "
            f"work {self.n_work}, block {self.block})"
        )

    def __call__(self, *args: np.ndarray) -> list[np.ndarray]:
        if len(args) != len(self.in_sizes):
            raise ValueError(f"{self.function.name()!r} takes {len(self.in_sizes)} inputs, got {len(args)}")
        arrays = []
        N = 1
        for j, (a, size) in enumerate(zip(args, self.in_sizes, strict=True)):
            arr = np.asarray(a, dtype=float)
            if arr.ndim == 1 and arr.size == size:
                arr = arr[None, :]  # one row for every point
            if arr.ndim != 2 or arr.shape[1] != size:
                raise ValueError(
                    f"input {j} of {self.function.name()!r} must be (N, {size}), got shape {np.shape(a)}"
                )
            if arr.shape[0] != 1:
                if N != 1 and arr.shape[0] != N:
                    raise ValueError(f"inputs of {self.function.name()!r} disagree on the number of points")
                N = arr.shape[0]
            arrays.append(arr)
        outs = [np.empty((size, N)) for size in self.out_sizes]
        for start in range(0, N, self.block):
            stop = min(N, start + self.block)
            blk = [a if a.shape[0] == 1 else a[start:stop] for a in arrays]
            self._run(blk, [o[:, start:stop] for o in outs], stop - start)
        return outs

    def _run(self, args: list[np.ndarray], outs: list[np.ndarray], n: int) -> None:
        W = np.empty((self.n_work, n))
        rows = list(W)
        copy = np.copyto
        bound: list[tuple[Callable[..., Any], tuple]] = []
        append = bound.append
        for kind, fn, ops in self._program:  # bind the block's rows once, then run without lookups
            if kind == _BIN:
                append((fn, (rows[ops[0]], rows[ops[1]], rows[ops[2]])))
            elif kind == _UN:
                append((fn, (rows[ops[0]], rows[ops[1]])))
            elif kind == _IN:
                append((copy, (rows[ops[2]], args[ops[0]][:, ops[1]])))
            elif kind == _OUT:
                append((copy, (outs[ops[0]][ops[1]], rows[ops[2]])))
            elif kind == _CONST:
                append((rows[ops[1]].fill, (ops[0],)))
            else:
                append((ops[0], (W,)))
        for fn, a in bound:
            fn(*a)
