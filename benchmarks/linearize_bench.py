"""Linearization benchmarks on the bundled F-16 (502 ft/s, sea level, xcg 0.35): flightsym's exact Jacobians
beside python-control's ``linearize`` and beside the floor, measured in the same run.

``run(quick)`` returns rows ``{name, flightsym_s, peer, peer_s, ratio, floor_s, note}`` (seconds per point,
min of repeats; ``ratio = peer_s / flightsym_s``).  The floor is the raw CasADi cost of what the row
evaluates: the linearizer's own packed function (f, h and their exact Jacobians) called through its memory
buffers on preallocated arrays -- for a batch, the mapped function likewise, per point.  ``flightsym_s -
floor_s`` is what the Python around the call costs (the note says it).  python-control's ``linearize``
differentiates numerically, so its f is the model's compiled CasADi f wrapped as a Python function.  JSBSim's
``FGLinearization`` on imported aircraft is compared in ``jsbsim_bench.py``.  Benchmarks never fail.
"""

from __future__ import annotations

import os
import time
from typing import Any

import numpy as np


def _time(fn, n: int, repeat: int = 5) -> float:
    """Best over ``repeat`` runs of the mean time of ``n`` calls (robust to a busy machine)."""
    fn()
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t) / n)
    return best


def _interleaved(cases: dict[str, Any], n: int, repeat: int) -> dict[str, float]:
    """Per-call time of every case: ``repeat`` rounds, each running every case ``n`` times in a row (a
    steady loop, as a caller's), the cases taken in turn so that a busy spell of a shared machine slows all
    of them; the best round's mean per case (the floor and the rows it bounds under the same conditions)."""
    for fn in cases.values():
        fn()
    best = dict.fromkeys(cases, float("inf"))
    clock = time.perf_counter
    for _ in range(repeat):
        for key, fn in cases.items():
            t = clock()
            for _ in range(n):
                fn()
            best[key] = min(best[key], (clock() - t) / n)
    return best


def _floor(fun, args: list[np.ndarray], size: int):
    """The buffered call of ``fun`` on ``args`` (kept alive with the buffer); returns its trigger."""
    from flightsym.compiled import bind_buffers

    args = [np.ascontiguousarray(a, dtype=float) for a in args]
    out = np.zeros(size)
    buf, trigger = bind_buffers(fun, args, [out])
    keep = (args, out, buf)
    return lambda: (trigger(), keep)


def _row(name, fs, peer, peer_s, floor_s, note) -> dict[str, Any]:
    return {
        "name": name,
        "flightsym_s": fs,
        "peer": peer,
        "peer_s": peer_s,
        "ratio": (peer_s / fs) if (peer_s is not None and fs) else None,
        "floor_s": floor_s,
        "note": note,
    }


def _python(fs: float, floor: float) -> str:
    return f"Python around the CasADi call {1e6 * (fs - floor):.1f} us"


def run(quick: bool = True) -> list[dict[str, Any]]:
    """Per-point and batch linearization of the F-16 beside python-control and the floor."""
    import control

    import flightsym
    from flightsym.linearize import Linearizer, linearize_many, verify_linearization
    from flightsym.linearize.point import cached_linearizer
    from flightsym.operating_point import OperatingPoint

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    model = flightsym.load_model("f16")
    result = flightsym.trim(model, "level", speed=502.0, altitude=0.0, parameters={"xcg": 0.35})
    op = result.operating_point
    n = 300 if quick else 3000
    reps = 5 if quick else 9
    lz = cached_linearizer(model)
    timed = _interleaved(
        {
            "floor": _floor(lz.function, [op.x, op.u, op.nu, op.p, [op.t]], lz._size),
            "trim": lambda: flightsym.linearize(model, result),
            "op": lambda: flightsym.linearize(model, op),
            "call": lambda: lz(op),
            "raw": lambda: lz.matrices(op.x, op.u, op.nu, op.p, op.t),
        },
        n // 3,
        3 * reps,
    )
    floor, fs_trim, fs_op, fs_call, fs_raw = (timed[k] for k in ("floor", "trim", "op", "call", "raw"))
    named = {**op.states, **op.inputs, **op.parameters}
    fs_named = _time(lambda: flightsym.linearize(model, named), max(20, n // 4), reps)

    f = model.functions.f
    nu0, p0 = op.nu, op.p

    def upd(t, x, u, params):
        return np.asarray(f(x, u, nu0, p0, t)).ravel()

    sys = control.nlsys(
        upd, None, states=model.n_states, inputs=model.n_inputs, outputs=model.n_states, name="peer"
    )
    pc_point = _time(lambda: control.linearize(sys, op.x, op.u), max(5, n // 60), reps)
    peer = "python-control linearize"
    rows = [
        _row(
            "flightsym.linearize(f16, trim result)",
            fs_trim,
            peer,
            pc_point,
            floor,
            f"target >= 50x and <= 50 us; {_python(fs_trim, floor)}; 1-min load average {load:.2f}",
        ),
        _row("  from its OperatingPoint", fs_op, peer, pc_point, floor, _python(fs_op, floor)),
        _row(
            "  Linearizer(f16)(op) (no equilibrium check)",
            fs_call,
            peer,
            pc_point,
            floor,
            _python(fs_call, floor),
        ),
        _row("  Linearizer.matrices (raw dict)", fs_raw, peer, pc_point, floor, _python(fs_raw, floor)),
        _row(
            "  from named values (mapping)",
            fs_named,
            peer,
            pc_point,
            floor,
            "validation of the names included; f0 and h taken from the packed call",
        ),
    ]

    # -- batch --------------------------------------------------------------------------------------------
    N = 1000 if quick else 10000
    rng = np.random.default_rng(0)
    xs = op.x + 1e-3 * rng.standard_normal((N, model.n_states))
    us = np.broadcast_to(op.u, (N, model.n_inputs))
    nus = np.zeros((N, len(model.disturbances)))
    ts = np.zeros(N)
    # the batch's points as operating points (f and h at the trim: linearize_many does not read them)
    points = [
        OperatingPoint._trusted(model.name, x, op.u, op.nu, op.p, 0.0, op.xdot, op.y, op.names, op.units)
        for x in xs.copy()
    ]
    m = min(N, 50)
    t0 = time.perf_counter()
    for k in range(m):
        control.linearize(sys, xs[k], us[k])
    pc_batch = (time.perf_counter() - t0) / m
    threads = max(1, min(os.cpu_count() or 1, 8))

    def batch_rows(lin: Linearizer, tag: str) -> list[dict[str, Any]]:
        fn = lin.mapped(N)
        args = [xs, us, nus, np.broadcast_to(op.p, (N, len(op.p))), ts.reshape(N, 1)]
        timed = _interleaved(
            {
                "floor": _floor(fn, args, N * lin._size),
                "batch": lambda: lin.batch(xs, us, nus, op.p, ts),
                "many": lambda: linearize_many(lin, points),
            },
            1,
            reps,
        )
        bfloor, fb, fm = (timed[k] / N for k in ("floor", "batch", "many"))
        return [
            _row(
                f"batch exact A, B, N = {N}{tag} (per point)",
                fb,
                "python-control linearize (loop)",
                pc_batch,
                bfloor,
                (
                    f"Linearizer.batch: raw (N, ...) arrays; CasADi map over {threads} threads; {_python(fb, bfloor)}"
                    if lin.jit
                    else "Linearizer.batch: raw (N, ...) arrays, the packed function's instructions run as numpy "
                    f"operations over all points (flightsym.vectorized); floor: the same function as one CasADi "
                    f"map over {threads} threads, {bfloor / fb:.1f}x the batch's time"
                ),
            ),
            _row(
                f"  linearize_many, N = {N}{tag} (LinearModels)",
                fm,
                "python-control linearize (loop)",
                pc_batch,
                bfloor,
                f"one LinearModel per point (views of the batch output); {_python(fm, bfloor)}",
            ),
        ]

    rows += batch_rows(lz, "")
    # Opt-in JIT (compile or reload from the on-disk cache once, not included)
    t0 = time.perf_counter()
    lzj = Linearizer(model, jit=True)
    build_s = time.perf_counter() - t0
    timed = _interleaved(
        {
            "floor": _floor(lzj.function, [op.x, op.u, op.nu, op.p, [op.t]], lzj._size),
            "jit": lambda: flightsym.linearize(lzj, result),
        },
        n,
        3 * reps,
    )
    jfloor, fs_jit = timed["floor"], timed["jit"]
    diff = float(np.max(np.abs(lzj(op).A - lz(op).A)))
    rows.append(
        _row(
            "flightsym.linearize(Linearizer(f16, jit=True), trim result)",
            fs_jit,
            peer,
            pc_point,
            jfloor,
            f"build {build_s:.2f} s once (JIT cache; not included); max |A_jit - A| = {diff:.1e}; "
            f"{_python(fs_jit, jfloor)}",
        )
    )
    rows += batch_rows(lzj, ", jit=True")
    rep = verify_linearization(model, op)
    rows.append(
        _row(
            "central-difference disagreement",
            None,
            "central differences",
            None,
            None,
            f"max |exact - central difference| = {rep.max_error:.3g}, {len(rep.flagged())} flagged "
            "(JSBSim's FGLinearization is compared in jsbsim_bench.py)",
        )
    )
    return rows


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(run(quick=True), indent=1))
