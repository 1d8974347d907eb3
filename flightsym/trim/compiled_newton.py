"""The bounded damped Newton method of :mod:`flightsym.trim.newton` as one compiled CasADi Function.

One call from Python runs the whole iteration -- scaling, damping, bounds and convergence test -- in
CasADi's virtual machine (or in machine code with ``jit=True``): a loop (``Function.fold``) of at most
``N`` iterations whose body switches (short-circuit ``if_else``, so a finished solve costs almost nothing
per remaining iteration) between

* a Newton step: ``J_s Δw = -g_s`` on variables scaled by ``s`` and equations scaled by the initial
  Jacobian row norms ``e``; variables on a bound whose descent direction points outward are frozen (the
  step then solves the normal equations of the remaining columns); a projected Armijo line search over
  step lengths ``1, 1/2, ..., 1/32`` (each candidate evaluated only if the previous one was refused; the
  full step evaluates the residual together with its Jacobian, which the next iteration then reuses, so
  an iteration whose full step is accepted costs one model evaluation);
* the polishing step once ``max |g| <= tol`` (one more Newton step, kept if it reduces ``|g/e|``);
* stopping: converged, stalled (two steps without progress), non-finite values, or a step no line-search
  length improves.

It is the Python loop's arithmetic except for the linear solves (QR instead of LAPACK's SVD-based least
squares), so both reach the same root to rounding.  The compiled loop has no Levenberg-Marquardt
fall-back and square problems only: whenever it does not converge (``status != 1``), the caller runs the
Python loop from the same start, so failures -- and their diagnostics -- are exactly the Python method's.

Status codes: 0 still running after ``N`` iterations or ``max_iter``, 1 converged, 2 stopped (non-finite
values or stalled away from a root), 3 the line search found no acceptable step.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from flightsym.compiled import casadi_function

if TYPE_CHECKING:
    from flightsym.trim.problem import TrimProblem

__all__ = ["newton_function", "ITERATIONS", "SHORT_ITERATIONS", "CONVERGED"]

#: Iterations the compiled loop runs at most (a warm F-16 trim needs 2-4, a cold one 5-8).
ITERATIONS = 30
#: Iterations of the short loop tried first (:meth:`TrimProblem.compiled_newton_short`): a finished
#: iteration still costs its pass through the fold (~1-2 µs each), so a warm trim is cheaper in a loop of
#: 8 than of 30; a solve still running after 8 is repeated by the full loop (the same arithmetic).
SHORT_ITERATIONS = 8
#: Status of a converged solve.
CONVERGED = 1

#: CasADi linear solver of the Newton steps ("qr": dense QR, supports code generation for ``jit=True``).
LINSOL = "qr"
#: Options of the loop's helper Functions: substituted where they are called (same graph, same
#: arithmetic), so that only the short-circuit branches (Switch) remain as calls -- each call level
#: costs the virtual machine ~0.3 µs.
_INLINE = {"always_inline": True}
_LENGTHS = tuple(0.5**i for i in range(6))  # 1, 1/2, ..., 1/32: the Python loop's ``while a > 0.03``


def _finite(x: ca.MX) -> ca.MX:
    """1 if every entry of ``x`` is finite (``x - x`` is 0 for finite entries and NaN otherwise)."""
    return ca.sum1(ca.vec(x - x)) == 0


def _clip(w: ca.MX, lo: ca.MX, hi: ca.MX) -> ca.MX:
    return ca.fmin(ca.fmax(w, lo), hi)


def _pick(name: str, values: list, build) -> ca.MX:
    """A short-circuit choice whose branches reuse values computed once for the condition.

    ``build(*symbols)`` returns ``(condition, if_true, if_false)`` in terms of symbols standing for
    ``values``; the branches are evaluated only when taken, and what they share with the condition is not
    evaluated again inside them (a short-circuit ``if_else`` re-derives its branches from free symbols).
    """
    syms = [ca.MX.sym(f"{name}_{i}", v.sparsity()) for i, v in enumerate(values)]
    cond, if_true, if_false = build(*syms)
    return ca.Function(name, syms, [ca.if_else(cond, if_true, if_false, True)], _INLINE)(*values)


def newton_function(
    problem: TrimProblem,
    iterations: int = ITERATIONS,
    *,
    jit: bool = False,
    residual_from_jacobian: bool = False,
    gJ: ca.Function | None = None,
    point: bool = False,
) -> ca.Function:
    """``(z0, c, s, lb, ub, tol, max_iter) -> (z, iterations, status, g, J)`` for a square ``problem``.

    With ``point=True`` the outputs go on with ``x, u, p, xdot, y``: the problem's point function
    (:meth:`~flightsym.trim.problem.TrimProblem.point_values`) at the returned ``z``, evaluated in the same
    call (the same function at the same numbers: bitwise what a separate call returns).

    ``jit=True`` compiles it to machine code (see :func:`~flightsym.compiled.casadi_function`).  With
    ``residual_from_jacobian=True`` every residual is taken from the residual-and-Jacobian function (the
    residual function is not called): one model evaluation to compile instead of two, at the price of
    Jacobians computed and dropped in line searches (negligible in machine code).  ``gJ`` replaces the
    problem's residual-and-Jacobian function (e.g. by its JIT-compiled version).
    """
    n, m = len(problem.unknowns), len(problem.equations)
    if n != m or n == 0:
        raise ValueError("the compiled Newton loop is for square, non-empty trim problems")
    nc = problem.n_values
    gJf = problem.gJ_function if gJ is None else gJ
    if residual_from_jacobian:

        def gf(z: ca.MX, c: ca.MX) -> ca.MX:
            return gJf(z, c)[0]

    else:
        gf = problem.g_function

    def sym(name: str, k: int) -> ca.MX:
        return ca.MX.sym(name, k)

    # ---- line search: candidate i accepted, else candidate i + 1 (evaluated only then)
    w, step, g, phi0, es, s, c, lbw, ubw = (
        sym("w", n),
        sym("step", n),
        sym("g", m),
        sym("phi0", 1),
        sym("es", m),
        sym("s", n),
        sym("c", nc),
        sym("lbw", n),
        sym("ubw", n),
    )
    ls_args = [w, step, g, phi0, es, s, c, lbw, ubw]
    nxt: ca.Function | None = None
    no_J = ca.MX.zeros(m * n, 1)
    for i in reversed(range(len(_LENGTHS))):
        a = _LENGTHS[i]
        w_a = _clip(w + a * step, lbw, ubw)
        if i == 0:
            # the full step is accepted on almost every iteration: evaluate g and J there at once, so the
            # iteration that follows does not evaluate the model at the same point again
            g_a, J_a = gJf(w_a * s, c)
            J_a, has_J = ca.vec(J_a), 1
        else:
            g_a, J_a, has_J = gf(w_a * s, c), no_J, 0
        gn = g_a / es
        ok = ca.logic_and(_finite(gn), 0.5 * ca.sumsqr(gn) <= phi0 * (1.0 - 1e-4 * a))

        def branches(wa_, ga_, Ja_, ok_, *la, later=nxt, has=has_J):
            refused = ca.vertcat(la[0], la[2], 0, 0, no_J) if later is None else later(*la)
            return ok_, ca.vertcat(wa_, ga_, 1, has, Ja_), refused

        chosen = _pick(f"trim_ls{i}_pick", [w_a, g_a, J_a, ok, *ls_args], branches)
        nxt = ca.Function(f"trim_ls{i}", ls_args, [chosen], _INLINE)
    line_search = nxt
    assert line_search is not None

    # ---- one iteration of the running solve
    J = sym("J", m * n)
    k, status, stall, tol, kmax = (
        sym("k", 1),
        sym("status", 1),
        sym("stall", 1),
        sym("tol", 1),
        sym("kmax", 1),
    )
    Jm = ca.reshape(J, m, n)
    sT = ca.repmat(s.T, m, 1)
    Js = (Jm * sT) / ca.repmat(es, 1, n)
    gs = g / es
    gmax = ca.mmax(ca.fabs(g))
    finite_g, finite_J = _finite(g), _finite(J)
    converged_here = ca.logic_and(finite_g, gmax <= tol)

    # polishing (Python: skipped when g is exactly zero)
    p_step = ca.solve(Js, -gs, LINSOL)
    w_p = _clip(w + p_step, lbw, ubw)
    g_p = gf(w_p * s, c)
    better = ca.logic_and(_finite(g_p), ca.norm_2(g_p / es) < ca.norm_2(gs))
    better = ca.logic_and(better, ca.mmax(ca.fabs(g)) > 0)
    polish_args = [w, g, J, es, s, c, lbw, ubw]
    polish = ca.Function(
        "trim_polish",
        polish_args,
        [
            _pick(
                "trim_polish_pick",
                [w_p, g_p, better, w, g],
                lambda wp, gp, b, w_, g_: (b, ca.vertcat(wp, gp), ca.vertcat(w_, g_)),
            )
        ],
        _INLINE,
    )

    # a damped step with frozen variables at outward-pointing bounds
    grad = Js.T @ gs
    span = 1e-12 * ca.fmax(1.0, ca.fabs(w))
    frozen = ca.logic_or(ca.logic_and(w <= lbw + span, grad > 0), ca.logic_and(w >= ubw - span, grad < 0))
    active = 1 - frozen
    Ma = ca.diag(active)
    H = Ma @ (Js.T @ Js) @ Ma + ca.diag(frozen)
    step_frozen = ca.solve(H, -(Ma @ (Js.T @ gs)), LINSOL)
    step_free = ca.solve(Js, -gs, LINSOL)
    any_frozen = ca.sum1(frozen) > 0
    all_frozen = ca.sum1(frozen) >= n
    dstep = ca.if_else(any_frozen, step_frozen, step_free, True)
    phi = 0.5 * ca.sumsqr(gs)
    found = line_search(w, dstep, g, phi, es, s, c, lbw, ubw)
    step_args = [w, g, J, k, stall, es, s, c, lbw, ubw, tol]
    # after an accepted step: Jacobian at the new point (from the line search at the full step, else
    # evaluated here) and the stall test of the Python loop
    wa, ga_sym, hasJ_sym, Ja_sym = sym("w_new", n), sym("g_new", m), sym("has_J", 1), sym("J_new", m * n)
    gJ2 = _pick(
        "trim_new_jacobian",
        [hasJ_sym, ga_sym, Ja_sym, wa, s, c],
        lambda h_, ga_, Ja_, wa_, s_, c_: (h_ != 0, ca.vertcat(ga_, Ja_), _stacked(gJf(wa_ * s_, c_))),
    )
    g2, J2 = gJ2[:m], gJ2[m:]
    moved = ca.mmax(ca.fabs(wa - w))
    decrease = phi - 0.5 * ca.sumsqr(ga_sym / es)
    stalled = ca.logic_or(moved < 1e-14, decrease <= 1e-9 * ca.fmax(phi, 1e-300))
    stall2 = ca.if_else(stalled, stall + 1, 0)
    done2 = ca.logic_and(_finite(g2), ca.mmax(ca.fabs(g2)) <= tol)
    status2 = ca.if_else(stall2 >= 2, ca.if_else(done2, 1, 2), 0)
    after = ca.Function(
        "trim_after_step",
        [wa, ga_sym, hasJ_sym, Ja_sym, w, g, J, k, stall, es, s, c, tol],
        [ca.vertcat(wa, g2, ca.vec(J2), k + 1, status2, stall2)],
        _INLINE,
    )

    def step_branches(fd, af, w_, g_, J_, k_, st_, es_, s_, c_, lbw_, ubw_, tol_):
        take = ca.logic_and(fd[n + m], ca.logic_not(af))
        stepped = after(
            fd[:n], fd[n : n + m], fd[n + m + 1], fd[n + m + 2 :], w_, g_, J_, k_, st_, es_, s_, c_, tol_
        )
        return take, stepped, ca.vertcat(w_, g_, J_, k_ + 1, 3, st_)

    step_fn = ca.Function(
        "trim_step",
        step_args,
        [_pick("trim_step_pick", [found, all_frozen, *step_args], step_branches)],
        _INLINE,
    )

    polished = polish(w, g, J, es, s, c, lbw, ubw)
    # one switch over the four cases (the Python loop's order of tests: a non-finite Jacobian, converged,
    # a non-finite residual, else a step), each case evaluated only when taken
    case = ca.if_else(
        ca.logic_not(finite_J), 0, ca.if_else(converged_here, 1, ca.if_else(ca.logic_not(finite_g), 2, 3))
    )
    running_out = ca.conditional(
        case,
        [
            ca.vertcat(w, g, J, k, ca.if_else(converged_here, 1, 2), stall),
            ca.vertcat(polished, J, k, 1, stall),
            ca.vertcat(w, g, J, k, 2, stall),
        ],
        step_fn(w, g, J, k, stall, es, s, c, lbw, ubw, tol),
        True,
    )
    state_syms = [w, g, J, k, status, stall]
    params = [es, s, c, lbw, ubw, tol, kmax]
    running = ca.Function("trim_running", state_syms + params, [running_out], _INLINE)
    # the loop body on packed vectors: ``fold`` carries one state vector and holds the parameters
    st = sym("state", n + m + m * n + 3)
    pr = sym("params", m + n + nc + n + n + 2)
    sp = ca.vertsplit(st, _offsets([n, m, m * n, 1, 1, 1]))
    pp = ca.vertsplit(pr, _offsets([m, n, nc, n, n, 1, 1]))
    go = ca.logic_and(sp[4] == 0, sp[3] < pp[6])
    body = ca.Function("trim_newton_body", [st, pr], [ca.if_else(go, running(*sp, *pp), st, True)])
    loop = body.fold(iterations)

    # ---- the start: clip, evaluate, row scales, then the loop
    z0, cc, ss, lb, ub, tl, km = (
        sym("z0", n),
        sym("c", nc),
        sym("s", n),
        sym("lb", n),
        sym("ub", n),
        sym("tol", 1),
        sym("max_iter", 1),
    )
    lbw0, ubw0 = lb / ss, ub / ss
    w0 = _clip(z0 / ss, lbw0, ubw0)
    g0, J0 = gJf(w0 * ss, cc)
    rn = ca.sqrt(ca.sum2((J0 * ca.repmat(ss.T, m, 1)) ** 2))
    es0 = ca.if_else(rn > 1e-10, rn, 1.0)
    start = ca.vertcat(w0, g0, ca.vec(J0), 0, 0, 0)
    pack = ca.vertcat(es0, ss, cc, lbw0, ubw0, tl, km)
    final = loop(start, ca.repmat(pack, 1, iterations))
    wf = final[:n]
    gf_ = final[n : n + m]
    Jf = ca.reshape(final[n + m : n + m + m * n], m, n)
    kf, sf = final[n + m + m * n], final[n + m + m * n + 1]
    zf = wf * ss
    outputs, names = [zf, kf, sf, gf_, Jf], ["z", "iterations", "status", "g", "J"]
    if point:
        outputs += problem.point_function(zf, cc)
        names += ["x", "u", "p", "xdot", "y"]
    return casadi_function(
        "trim_newton",
        [z0, cc, ss, lb, ub, tl, km],
        outputs,
        ["z0", "c", "s", "lb", "ub", "tol", "max_iter"],
        names,
        jit=jit,
    )


def _stacked(gJ: list) -> ca.MX:
    """``vertcat(g, vec(J))``."""
    return ca.vertcat(gJ[0], ca.vec(gJ[1]))


def _offsets(sizes: list[int]) -> list[int]:
    out = [0]
    for k in sizes:
        out.append(out[-1] + k)
    return out
