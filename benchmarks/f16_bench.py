"""The issue-17 rows on the bundled F-16 (502 ft/s, sea level, xcg 0.35): plain public calls, each beside its
peer and its floor (the raw CasADi cost of the evaluations it needs), measured in the same run.

``run(quick)`` returns ``[{name, flightsym_s, peer, peer_s, ratio, floor_s, note}]`` (seconds per operation,
min of repeats; ratio = peer_s / flightsym_s, > 1 means flightsym is faster).  Benchmarks never fail.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np


def _best(fn, n: int = 1, repeat: int = 5) -> float:
    """Min over ``repeat`` runs of the mean time of ``n`` calls (the linearize suite's timer)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from linearize_bench import _time

    return _time(fn, n, repeat)


def _row(name, fs, peer=None, peer_s=None, floor_s=None, note=""):
    ratio = (peer_s / fs) if (peer_s is not None and fs) else None
    return {
        "name": name,
        "flightsym_s": fs,
        "peer": peer,
        "peer_s": peer_s,
        "ratio": ratio,
        "floor_s": floor_s,
        "note": note,
    }


class _Buffered:
    """A CasADi Function called through its memory buffers (the floor of any caller)."""

    def __init__(self, fun, *args):
        self.args = [np.array(a, dtype=float).ravel() for a in args]
        self.res = [np.zeros(fun.nnz_out(i)) for i in range(fun.n_out())]
        self.buf, self.trigger = fun.buffer()
        for i, a in enumerate(self.args):
            self.buf.set_arg(i, memoryview(a))
        for i, r in enumerate(self.res):
            self.buf.set_res(i, memoryview(r))

    def __call__(self, *args):
        for b, a in zip(self.args, args, strict=True):
            b[:] = a
        self.trigger()
        return self.res[0]


def _import_time(stmt: str, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", stmt], check=True, stdout=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - t)
    return best


def run(quick: bool = False) -> list[dict[str, Any]]:
    import casadi as ca
    import control

    import flightsym
    from flightsym.trim.problem import cached_problem

    reps = 3 if quick else 7
    import os

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    model = flightsym.load_model("f16")
    p = {"xcg": 0.35}
    rows = []
    first = flightsym.trim(model, "level", speed=502.0, altitude=0.0, parameters=p)

    # -- 1. plain trim, warm --------------------------------------------------------------------------
    def ours():
        return flightsym.trim(model, "level", speed=510.0, parameters=p, guess=first)

    warm = ours()
    fs = _best(ours, 20, reps)
    spec = warm.spec
    problem = cached_problem(model, spec)
    c = problem.values(spec)
    gJ = _Buffered(problem._bgJ.function, problem.guess(spec, first), c)
    z = np.array(list(warm.free.values()))
    floor = (warm.iterations + 1) * _best(lambda: gJ(z, c), 200, reps)

    f_num = model.functions.f
    pv = model.parameter_vector(p)
    nu0 = np.zeros(len(model.disturbances))
    fb = _Buffered(f_num, first.x, first.u, nu0, pv, [0.0])
    ix = [model.states.index(n) for n in model.states.names if n in spec.fixed]
    idx = [model.states.index(n) for n in model.states.names if n not in spec.ignore]
    nx, ni = len(model.states), len(model.inputs)
    x0 = np.array(first.x)
    x0[model.states.index("VT")] = 510.0
    dx0 = np.zeros(nx)
    dx0[model.states.index("north")] = 510.0

    def peer_with(fun):
        sys_ = control.nlsys(
            lambda t, x, u, _p: np.array(fun(x, u), dtype=float).ravel(),
            lambda t, x, u, _p: np.zeros(0),
            states=nx,
            inputs=ni,
            outputs=0,
        )
        return lambda: control.find_operating_point(
            sys_, x0, first.u, ix=ix, idx=idx, dx0=dx0, return_result=True
        )

    peer_plain = peer_with(lambda x, u: f_num(x, u, nu0, pv, 0.0))
    peer_buf = peer_with(lambda x, u: fb(x, u, nu0, pv, [0.0]).copy())
    pc = _best(peer_plain, 2, reps)
    pcb = _best(peer_buf, 2, reps)
    note = (
        f"{warm.iterations} iterations, residual {warm.residual:.1e}; targets >= 10x plain peer, >= 2x "
        f"buffered; 1-min load average at the start {load:.2f}"
    )
    rows.append(
        _row(
            "flightsym.trim(f16, 'level', speed=510, guess=previous)",
            fs,
            "python-control find_operating_point",
            pc,
            floor,
            note,
        )
    )
    rows.append(
        _row("  same, peer given a buffered f", fs, "find_operating_point (buffered f)", pcb, floor, "")
    )

    # -- 2. plain linearize ---------------------------------------------------------------------------
    fl = _best(lambda: flightsym.linearize(model, warm), 200, reps)
    S = model.symbols
    Jfun = ca.Function(
        "J", [S.x, S.u, S.nu, S.p, S.t], [ca.densify(ca.jacobian(ca.vertcat(S.f, S.h), ca.vertcat(S.x, S.u)))]
    )
    op = warm.operating_point
    Jb = _Buffered(Jfun, op.x, op.u, op.nu, op.p, [0.0])
    plain_floor = _best(lambda: Jb(op.x, op.u, op.nu, op.p, [0.0]), 500, reps)
    # the floor of what linearize evaluates: the linearizer's own packed function (f, h and their exact
    # Jacobians, common subexpressions merged), called through its buffers
    from flightsym.linearize.point import cached_linearizer

    own = cached_linearizer(model).function
    Ob = _Buffered(own, op.x, op.u, op.nu, op.p, [0.0])
    lfloor = _best(lambda: Ob(op.x, op.u, op.nu, op.p, [0.0]), 500, reps)
    sysl = control.nlsys(
        lambda t, x, u, _p: np.asarray(f_num(x, u, nu0, op.p, t)).ravel(),
        None,
        states=nx,
        inputs=ni,
        outputs=nx,
    )
    pl = _best(lambda: control.linearize(sysl, op.x, op.u), 5, reps)
    rows.append(
        _row(
            "flightsym.linearize(f16, op)",
            fl,
            "python-control linearize",
            pl,
            lfloor,
            f"target >= 50x, <= 50 us; floor: the packed function ({own.n_instructions()} instructions); "
            f"the unmerged Jacobian of [f; h] ({Jfun.n_instructions()} instructions) costs "
            f"{plain_floor * 1e6:.0f} us",
        )
    )

    # -- 3. batch exact A, B ----------------------------------------------------------------------------
    N = 1000 if quick else 10000
    rng = np.random.default_rng(0)
    xs = op.x + 1e-3 * rng.standard_normal((N, nx))
    us = np.broadcast_to(op.u, (N, ni))
    nus = np.zeros((N, len(model.disturbances)))
    ts = np.zeros(N)
    lz = cached_linearizer(model)
    import tracemalloc

    tracemalloc.start()
    lz.batch(xs, us, nus, op.p, ts)
    peak_mb = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    fb_s = _best(lambda: lz.batch(xs, us, nus, op.p, ts), 1, reps) / N
    m = 50
    t0 = time.perf_counter()
    for k in range(m):
        control.linearize(sysl, xs[k], us[k])
    pcl = (time.perf_counter() - t0) / m
    rows.append(
        _row(
            f"batch exact A, B, N = {N} (per point)",
            fb_s,
            "python-control linearize loop",
            pcl,
            lfloor,
            f"target <= 5 us/point; peak Python memory of the batch {peak_mb:.0f} MB (target < 200 MB); "
            "evaluated as numpy operations over the packed function's instructions (flightsym.vectorized); "
            "floor: one point through CasADi's virtual machine",
        )
    )
    if not quick:
        import os
        import tempfile

        from flightsym.compiled import CACHE_DIR_ENV
        from flightsym.linearize.point import Linearizer
        from flightsym.trim.problem import TrimProblem

        saved = os.environ.get(CACHE_DIR_ENV)
        with tempfile.TemporaryDirectory(prefix="f16_bench_jit_") as cache:
            os.environ[CACHE_DIR_ENV] = cache  # an empty JIT cache: the first build really compiles
            try:
                t0 = time.perf_counter()
                lzj = Linearizer(model, jit=True)
                compile_s = time.perf_counter() - t0
                t0 = time.perf_counter()
                Linearizer(model, jit=True)
                reload_s = time.perf_counter() - t0
                t0 = time.perf_counter()
                TrimProblem(model, spec, jit=True)
                trim_compile_s = time.perf_counter() - t0
                t0 = time.perf_counter()
                TrimProblem(model, spec, jit=True)
                trim_reload_s = time.perf_counter() - t0
            finally:
                if saved is None:
                    os.environ.pop(CACHE_DIR_ENV, None)
                else:
                    os.environ[CACHE_DIR_ENV] = saved
            lzj.batch(xs, us, nus, op.p, ts)
            fbj = _best(lambda: lzj.batch(xs, us, nus, op.p, ts), 1, reps) / N
        rows.append(
            _row(
                "  same, jit=True",
                fbj,
                "python-control linearize loop",
                pcl,
                None,
                f"target <= 2 us/point (JIT compile {compile_s:.1f} s, reload from the disk cache "
                f"{reload_s:.2f} s)",
            )
        )
        rows.append(
            _row(
                "JIT compile: Linearizer(f16) / TrimProblem(f16, level) (empty cache)",
                compile_s,
                None,
                None,
                None,
                f"TrimProblem {trim_compile_s:.1f} s (its residual-and-Jacobian function; the Newton loop "
                "calls it); "
                f"reloads {reload_s:.2f} / {trim_reload_s:.2f} s; target < 3 s each",
            )
        )

    # -- 4. table lookups: the same F-16 with each table implementation ----------------------------------
    # f and the linearizer's packed function (f, h and their Jacobians, cse) called through their buffers;
    # the default model's tables are "indexed".
    costs = {}
    for impl in ("indexed", "expression", "interpolant"):
        mi = model if impl == "indexed" else flightsym.load_model("f16", table_implementation=impl)
        fi = _Buffered(mi.functions.f, op.x, op.u, op.nu, op.p, [0.0])
        pk = cached_linearizer(mi).function
        pb = _Buffered(pk, op.x, op.u, op.nu, op.p, [0.0])
        costs[impl] = (
            _best(lambda fi=fi: fi(op.x, op.u, op.nu, op.p, [0.0]), 500, reps),
            _best(lambda pb=pb: pb(op.x, op.u, op.nu, op.p, [0.0]), 500, reps),
            mi.functions.f.n_instructions(),
            pk.n_instructions(),
        )
    ix = costs["indexed"]
    for impl in ("expression", "interpolant"):
        other = costs[impl]
        rows.append(
            _row(
                f"F-16 tables 'indexed' (default): f / packed Jacobian, vs '{impl}'",
                ix[0],
                f"'{impl}' tables",
                other[0],
                None,
                f"f {ix[2]} vs {other[2]} instructions; packed f, h, Jacobians {ix[1] * 1e6:.1f} vs "
                f"{other[1] * 1e6:.1f} us ({other[1] / ix[1]:.2f}x), {ix[3]} vs {other[3]} instructions",
            )
        )

    # -- 5. 1000-point sweep ---------------------------------------------------------------------------
    n_v, n_h = (10, 10) if quick else (40, 25)
    grid = {"speed": np.linspace(350.0, 900.0, n_v), "altitude": np.linspace(0.0, 30000.0, n_h)}
    flightsym.sweep(model, "level", {"speed": [500.0, 510.0]}, parameters=p, progress=False)  # loads xarray
    times = []
    for _ in range(3):  # the first sweep of this size also builds its mapped Newton loop
        t0 = time.perf_counter()
        ds = flightsym.sweep(model, "level", grid, parameters=p, progress=False)
        times.append(time.perf_counter() - t0)
    rows.append(
        _row(
            f"{n_v * n_h}-point speed x altitude sweep",
            min(times),
            note=f"{int(ds['success'].sum())}/{n_v * n_h} converged, {int(ds['iterations'].sum())} iterations; "
            f"min of 3 (the first, building its mapped Newton loop: {times[0]:.3f} s); "
            "target <= 0.3 s for 1000 points",
        )
    )

    # -- 6. import time -----------------------------------------------------------------------------------
    base = _import_time("import casadi, numpy", reps)
    ours_imp = _import_time("import flightsym", reps)
    rows.append(
        _row(
            "import flightsym (fresh interpreter)",
            ours_imp,
            "import casadi, numpy",
            base,
            None,
            "target <= 2x the peer (ratio >= 0.5)",
        )
    )
    help_stmt = (
        "import runpy, sys\n"
        "sys.argv = ['flightsym', '--help']\n"
        "try:\n    runpy.run_module('flightsym', run_name='__main__')\n"
        "except SystemExit:\n    pass"
    )
    helps = _import_time(help_stmt, reps)
    rows.append(_row("flightsym --help", helps, None, None, None, "target < 0.3 s"))
    return rows


if __name__ == "__main__":  # pragma: no cover
    for r in run(quick="--quick" in sys.argv):
        print(r)
