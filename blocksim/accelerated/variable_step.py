"""The variable-step solvers' native stepping loop, and the stepper the Python loop drives.

rk23, rk45, dop853 (native_rk.py), radau (native_radau.py) and bdf (native_bdf.py) are
scipy's algorithms compiled once for every diagram: their functions take the diagram's
compiled `minor` pass as a numba first-class function (their last argument), so one
module per method family (`solver_module`) holds them and its machine code is cached
once. So is `vsegment` (`segment_module`: one for every diagram and family), which takes
their steps between the Python loop's stops, as a fixed-step segment does
(fixed_step.py): after each accepted step the step end (step_end.py: the major pass with
the modes decided, the zero-crossing signals, the logged row), the output grid's rows
from the step's dense output (a step end at each with the modes held), and the per-step
work-state updates.
It stops at a step the Python loop must take itself — one ending at or within the loop's
tolerance of the next stop (a sample hit, a time event, t_final), a mode change, a
crossing signal's sign change, a non-finite value, a stalled or failed step, full
buffers — and hands that step back *taken but not committed*: the stepper's next
`step()` returns it, so the loop's own checks, event location (`dense()`: the same
interpolant) and recording run on exactly that step.

The solver's state (W and the arrays Ar) is the stepper's, so the Python loop's single
steps (after an event that left a signal at zero, the re-integration to an event's
left side) and native segments continue one another.
"""

from __future__ import annotations

import functools
import inspect
from types import SimpleNamespace

import numpy as np

from ..solvers.base import Stepper
from . import function_args, native_common as common, step_end
from . import native_bdf, native_radau, native_rk
from .fixed_step import GRID_TOL, crossed, modes_changed
from .native_common import TNOW, TOLD
from .updates import step_updaters

METHODS = {"rk23": native_rk, "rk45": native_rk, "dop853": native_rk,
           "radau": native_radau, "bdf": native_bdf}
SLOT_NAMES = ("TNOW", "TOLD", "HABS", "TB", "MAXS", "RTOL", "FIRST", "INIT", "NRHS", "NREJ",
              "HPREV", "DENSE", "ORDER")
FAILURES = {1: "Required step size is less than spacing between numbers.",
            2: "The solver's Newton iterations did not converge."}


def supported(solver_name, options) -> bool:
    """Whether the accelerated mode takes this solver's steps natively (lsoda stays
    scipy's Fortran; an implicit method with a sparsity pattern or a Jacobian callable
    stays scipy's too)."""
    if solver_name not in METHODS:
        return False
    return (solver_name not in ("radau", "bdf")
            or (options.jac is None and options.jac_sparsity is None))


def vsegment(W, Ar, guard, hits, D, M, H, P, FB, G, gi, gridded, refine, Q, g, TT, R, X, XD,
             limit, has_updates, minor, advance, dense, end_step, step_updates, grid_row):
    """-> (steps committed, rows written, next grid index, 0 / 1: a step taken and handed
    back / 2: a failed step handed back, crossings at the last committed step).
    The rows inside a step are at Q[:k] (Q, XD: the buffers of their times and states):
    the output grid's times, or without a grid Refine's `refine` − 1 evenly spaced ones."""
    n = 0
    m = 0
    handed = 0
    Ms = M.copy()
    hold = limit < 0   # not a literal: fixed_step.py says why
    decide = not hold
    want_g = g.size > 0
    g = g.copy()   # the caller's stays as it was
    g_new = np.empty(g.size)
    row = np.empty(R.shape[1])
    y = Ar[0]
    while n < limit:
        t = W[TNOW]
        if advance(W, Ar, D, M, H, P, FB, minor) != 0:
            handed = 2
            break
        handed = 1
        t_new = W[TNOW]
        stalled = not t_new - t > 1e-15 * abs(t)
        if t_new >= guard or stalled or not np.isfinite(y.sum()):
            break
        Ms[:] = M
        end_step(t_new, y, hits, decide, D, M, H, P, FB, row, want_g, g_new)
        if modes_changed(M, Ms):
            M[:] = Ms
            break
        if crossed(g, g_new):
            break
        if not np.isfinite(row.sum()):
            break
        j = m
        near = GRID_TOL * max(1.0, abs(t_new))
        k = 0   # Q[:k]: the rows' times inside the step
        if gridded:
            while gi + k < G.size and G[gi + k] < t_new - near:
                k += 1
            if k > Q.size:
                break
            Q[:k] = G[gi:gi + k]
        elif refine > 1:   # output_grid.py's _record_grid: Refine's rows
            h = (t_new - W[TOLD]) / refine
            for q in range(1, refine):
                if W[TOLD] + q * h < t_new - near:
                    Q[k] = W[TOLD] + q * h
                    k += 1
        if j + k + 1 > TT.size:
            break
        ok = True
        if k > 0:
            dense(W, Ar, Q[:k], XD, D, M, H, P, FB, minor)
            for q in range(k):
                if not np.isfinite(grid_row(Q[q], XD[q], D, M, H, P, FB, R[j])):
                    ok = False
                    break
                TT[j] = Q[q]
                X[j] = XD[q]
                j += 1
        if not ok:
            break
        if gridded:
            gi += k
            if gi < G.size and abs(G[gi] - t_new) <= near:
                TT[j] = G[gi]
                R[j] = row
                X[j] = y
                j += 1
                gi += 1
        else:
            TT[j] = t_new
            R[j] = row
            X[j] = y
            j += 1
        handed = 0
        m = j
        if want_g:   # the rows' step ends left g_new alone (want_g False there)
            g, g_new = g_new, g
        # the Python loop's run_updates at its next pass; a changed work state may move a
        # crossing signal
        if has_updates and step_updates(t_new, y, hits, hold, D, M, H, P, FB) and want_g:
            end_step(t_new, y, hits, hold, D, M, H, P, FB, row, True, g)
        n += 1
    return n, m, gi, handed, g


def vlocate(W, Ar, t_a, t_b, g_a, fired, mask, directions, leave_zero, hits, D, M, H, P, FB,
            T1, X1, row, minor, dense, end_step):
    """-> (t just before the earliest crossing, t just after it, the signals crossed by
    then): run/events.py's `_locate`, the same bisection on the step's dense output with
    the modes held, in one compiled call (T1, X1: one time's buffers for `dense`; row:
    scratch for the logged signals, which the step end writes too)."""
    hold = t_b < t_a   # False, not as a literal (fixed_step.py says why)
    tol = 1e-12 * max(1.0, abs(t_b))
    lo, hi = t_a, t_b
    g = np.empty(g_a.size)
    while hi - lo > tol:
        mid = lo + 0.5 * (hi - lo)
        T1[0] = mid
        dense(W, Ar, T1, X1, D, M, H, P, FB, minor)
        x_mid = X1[0].copy()
        end_step(mid, x_mid, hits, hold, D, M, H, P, FB, row, True, g)
        rising = (g_a < 0) & (g >= 0)
        falling = (g_a > 0) & (g <= 0)
        if leave_zero:
            rising |= (g_a == 0) & (g > 0)
            falling |= (g_a == 0) & (g < 0)
        now = np.where(directions > 0, rising,
                       np.where(directions < 0, falling, rising | falling)) & mask
        if now.any():
            hi, fired = mid, now
        else:
            lo = mid
    return lo, hi, fired


LOOPS = (modes_changed, crossed, vsegment, vlocate)


def segment_module():
    """The generated module of `vsegment` and `vlocate`: one for every diagram and
    method family (the diagram's passes and the family's `advance` and `dense` are
    their last arguments, first-class functions), its machine code cached once."""
    from .program import _module
    return _module(["# variable-step segment"], [_slots(), f"GRID_TOL = {GRID_TOL!r}", _source()],
                   [f.__name__ for f in LOOPS], {})


@functools.cache   # inspect.getsource reads the file: once
def _source() -> str:
    return "\n\n\n".join(inspect.getsource(f) for f in LOOPS)


def solver_module(method):
    """The generated module of the method family's functions: one for every diagram (the
    diagram's `minor` is their last argument, a first-class function), so its source's
    sha256 and its machine code in the disk cache are the same for all. advance and
    dense keep numba's C wrapper: the segment gets them as first-class functions too."""
    from .program import _module
    helpers = dict(method.HELPERS, rms=common.rms)
    names = [f.__name__ for f in method.COMPILED]
    return _module([f"# {method.PREFIX} solver"], [_slots(), method.source()], names, helpers,
                   wrapped=(f"{method.PREFIX}_advance", f"{method.PREFIX}_dense"))


def _slots() -> str:
    return "\n".join(f"{name} = {i}" for i, name in enumerate(SLOT_NAMES))


def _compile_for(function, args):
    """`function` compiled for `args` (loaded from the disk cache if there), and then
    closed to compiling: a caller passing a dispatcher where `args` has a first-class
    function (the segment, the Python stepper) is then matched to that signature instead
    of numba compiling `function` anew for that one dispatcher. The signature."""
    args = tuple(args)
    if args not in function.overloads:
        function.disable_compile(False)
        try:
            function.compile(args)
        finally:
            function.disable_compile(True)
    function.disable_compile(True)
    return function.overloads[args].signature


def compile_solver(solver, method, method_name, program, n_states):
    """The first-class function types of (minor, advance, dense), the solver's functions
    compiled for the types of the diagram's pass arguments (D, M, H, P, FB): P's other
    values (P[1:]) have types of their own, so a signature is compiled per set of them —
    diagrams whose kernels take only numbers and float arrays share the one of
    P = (P[0],)."""
    from numba import typeof, types
    vector, matrix = types.float64[::1], types.float64[:, ::1]
    tail = (vector, vector, vector, typeof(program.params), types.int64)
    minor = program.module.minor
    minor_args = (types.float64, vector, *tail)
    minor.compile(minor_args)
    minor_type = types.FunctionType(minor.overloads[minor_args].signature)
    state = (vector, typeof(method.arrays(method_name, n_states, 1.0)))
    advance = _compile_for(getattr(solver, f"{method.PREFIX}_advance"),
                           (*state, *tail, minor_type))
    dense = _compile_for(getattr(solver, f"{method.PREFIX}_dense"),
                         (*state, vector, matrix, *tail, minor_type))
    return minor_type, types.FunctionType(advance), types.FunctionType(dense)


def build_module(program, model, method_name):
    """(the functions a native run of `method_name` calls: vsegment and vlocate (one for
    every diagram: segment_module), the method family's advance and dense (one for every
    diagram: solver_module), the diagram's minor pass and step ends (step_end.py)). Its
    `function_types`: the first-class types of (minor, advance, dense,
    end_step, step_updates, grid_row), the loops' last arguments."""
    function_args.install()   # the functions passed from Python: addresses looked up once
    method = METHODS[method_name]
    solver = solver_module(method)
    minor_type, advance_type, dense_type = compile_solver(solver, method, method_name,
                                                          program, model.n_states)
    from numba import types
    _, end_type, updates_type = step_end.function_types(program, types.boolean[::1])
    loops = segment_module()
    module = SimpleNamespace(
        minor=program.module.minor, vsegment=loops.vsegment, vlocate=loops.vlocate,
        end_step=program.run_module.end_step, step_updates=program.run_module.step_updates,
        grid_row=program.run_module.grid_row,
        has_updates=bool(step_updaters(model)),
        function_types=(minor_type, advance_type, dense_type, end_type, updates_type,
                        step_end.grid_row_type(program)),
        **{f"{method.PREFIX}_{name}": getattr(solver, f"{method.PREFIX}_{name}")
           for name in ("advance", "dense")})
    return module


def call_segment(stepper, args):
    """stepper's vsegment(*args, minor, advance, dense, end_step, step_updates, grid_row)
    (call_native)."""
    return call_native(stepper.vsegment, args, stepper.functions, stepper.function_types)


def call_native(fn, args, functions, function_types):
    """fn(*args, *functions), compiled (or loaded) for these argument types with the
    functions as first-class ones (of `function_types`) when they are new: numba would
    otherwise compile it for the dispatchers themselves, the solver's code linked in
    (compiled again) and the dispatchers' addresses in it (never cached)."""
    from numba import typeof
    from numba.core.errors import TypingError
    if fn.overloads:   # closed to compiling (_compile_for); not `signatures`, a new list a call
        try:
            return fn(*args, *functions)
        except TypeError as exc:   # numba's: no compiled version takes these types
            message = str(exc)
            if isinstance(exc, TypingError) or not (
                    "No matching definition" in message   # an argument's type
                    or message.startswith("mismatch of return type")   # a function's type
                    or message.endswith("not available and compilation disabled")):  # a function's
                raise
    _compile_for(fn, (*(typeof(a) for a in args), *function_types))
    return fn(*args, *functions)


def locate(run, t_a, t_b, g_a, fired, leave_zero):
    """run/events.py's `_locate` for a native stepper's step, in one compiled call
    (vlocate); None where a pass raised (the Python loop then locates it itself)."""
    stepper, ctx, model = run.stepper, run.ctx, run.model
    W, Ar = stepper.W.copy(), tuple(a.copy() for a in stepper.Ar)   # as dense() does
    minor_type, _, dense_type, end_type, _, _ = stepper.function_types
    try:
        return call_native(stepper.vlocate, (
            W, Ar, float(t_a), float(t_b), g_a, fired, model.zc_located, model.zc_directions,
            bool(leave_zero), ctx.hits_array(run.nohits), *stepper.passes_args, np.empty(1),
            np.empty((1, model.n_states)), np.empty(run.row_width)),
            (stepper.minor_pass, stepper.dense_fn, stepper.end_step),
            (minor_type, dense_type, end_type))
    except Exception:   # noqa: BLE001 - the Python loop's own passes say what went wrong
        if hasattr(ctx, "fault"):
            ctx.fault[0] = 0.0
        return None


class NativeStepper(Stepper):
    """A variable-step solver whose state lives in arrays the compiled code steps: the
    Python loop's `step()`, `dense()`, `reset()` work on it as on scipy's solver, and
    `segment()` takes native steps on the same state."""

    fixed_step = False

    def __init__(self, module, method_name, minor, t0, x0, t_bound, options, n_states):
        super().__init__(minor, t0, x0, t_bound, options)
        self.name = method_name
        method = METHODS[method_name]
        self.method = method
        self.advance = getattr(module, f"{method.PREFIX}_advance")
        self.dense_fn = getattr(module, f"{method.PREFIX}_dense")
        self.minor_pass = module.minor   # the compiled functions' last argument
        self.end_step = module.end_step
        self.functions = (module.minor, self.advance, self.dense_fn, module.end_step,
                          module.step_updates, module.grid_row)
        self.function_types = module.function_types
        self.has_updates = module.has_updates
        self.vsegment = module.vsegment
        self.vlocate = module.vlocate
        self.W = np.zeros(common.SLOTS)
        self.Ar = method.arrays(method_name, n_states, options.atol)
        self.W[common.RTOL] = max(options.rtol, 100 * np.finfo(float).eps)   # validate_tol
        self.W[common.MAXS] = options.max_step
        self.W[common.FIRST] = options.first_step if options.first_step is not None else -1.0
        method.configure(self.W, method_name, self.W[common.RTOL])
        self.handed = 0   # a step the segment took and handed back (1), or failed at (2)
        self.ctx = None   # the run's context, whose arrays the compiled code reads
        self._start(self.t, self.x)
        self.set_bound(t_bound)

    def _start(self, t, x):
        W, y = self.W, self.Ar[0]
        W[common.TNOW] = W[common.TOLD] = t
        y[:] = x
        self.Ar[2][:] = x
        W[common.INIT] = 1.0
        self.method.restart(W, self.Ar)

    def set_bound(self, t_bound):
        super().set_bound(t_bound)
        self.W[common.TB] = self.t_bound

    def reset(self, t, x):
        super().reset(t, x)
        self.handed = 0
        self._start(self.t, self.x)

    def _step_impl(self):
        handed, self.handed = self.handed, 0
        status = 2 if handed == 2 else (0 if handed else self.advance(
            self.W, self.Ar, *self.passes_args, self.minor_pass))
        if status:
            return FAILURES.get(int(status), "step failed")
        W, Ar = self.W, self.Ar
        self.t_old, self.x_old = W[common.TOLD], Ar[2].copy()
        self.t, self.x = W[common.TNOW], Ar[0].copy()
        return None

    def dense(self):
        # the step's own copy, as scipy's dense_output(): an event's re-integration steps
        # this stepper again before the loop asks the interpolant for the state after it
        W, Ar = self.W.copy(), tuple(a.copy() for a in self.Ar)
        fn, args, minor = self.dense_fn, self.passes_args, self.minor_pass
        n = Ar[0].size

        def interpolant(t):
            T = np.atleast_1d(np.asarray(t, dtype=float))
            X = fn(W, Ar, np.ascontiguousarray(T), np.empty((T.size, n)), *args, minor)
            return X[0].copy() if np.ndim(t) == 0 else X.T.copy()
        return interpolant

    @property
    def passes_args(self):
        """(D, M, H, P, FB): the compiled passes' arguments after (t, x)."""
        ctx = self.ctx
        return (ctx.discrete, ctx.modes, ctx.held_values.flat, ctx.program.params,
                ctx.fallback_table)

    def stats(self):
        out = super().stats()
        W = self.W
        out["rhs_evaluations"] = int(W[common.NRHS])
        out["rejected_steps"] = int(W[common.NREJ])
        out["jacobian_evaluations"] = self.method.jacobians(W)
        return out


def run_segment(run, t, x, S, g, buffers):
    """The native steps from (t, x) up to the Python loop's next stop; returns
    (t, x, S, g) at the last step the segment committed (the loop's own if none)."""
    stepper, ctx, model = run.stepper, run.ctx, run.model
    stop, _, _ = run._next_stop(t)
    guard = stop - 1e-12 * max(1.0, abs(stop))
    for r, n in zip(model.rates, run.next_hit):
        guard = min(guard, r.time_of(n) - 1e-9 * r.period)
    stepper.set_bound(stop)
    TT, R, X, XD, Q = buffers
    g0 = g if g is not None else np.zeros(0)
    gridded = run.grid is not None
    arrays = (stepper.W, *stepper.Ar, ctx.discrete, ctx.modes, ctx.held_values.flat)
    saved = [a.copy() for a in arrays]
    try:
        n, m, grid_next, handed, g_n = call_segment(stepper, (
            stepper.W, stepper.Ar, guard, ctx.hits_array(run.nohits), *stepper.passes_args,
            run.native_grid, run.grid_next, gridded, run.refine, Q, g0, TT, R, X, XD, TT.size,
            stepper.has_updates))
    except Exception:   # a pass raised (faults: context.py): nothing of this call stands,
        for a, b in zip(arrays, saved):   # the Python loop takes the step with its passes
            a[...] = b
        if hasattr(ctx, "fault"):
            ctx.fault[0] = 0.0
        return t, x, S, g
    run.grid_next = grid_next
    stepper.handed = handed
    if m:
        run._record_rows(TT[:m], R[:m], X[:m])
    if n == 0:
        return t, x, S, g
    W, Ar = stepper.W, stepper.Ar
    if handed:   # the last committed step is the handed-back one's start
        t_n, x_n = W[common.TOLD], Ar[2].copy()
    else:
        t_n, x_n = W[common.TNOW], Ar[0].copy()
    stepper.t, stepper.x = t_n, x_n
    stepper.t_old, stepper.x_old = t_n, x_n
    stepper.n_steps += n
    run.native_steps += n
    run.t, run.x = t_n, x_n
    return t_n, x_n, ctx.major(t_n, x_n, run.nohits), (g_n if g is not None else None)


def buffers(chunk, row_width, n_states, grid, refine):
    """The segment's row buffers (TT, R, X), and the times and dense states of the rows
    inside a step (XD, Q: the output grid's times, or Refine's)."""
    inside = (max(1, min(chunk, len(grid))) if grid is not None and len(grid) >= 2
              else max(1, refine - 1))
    return (np.empty(chunk), np.empty((chunk, row_width)), np.empty((chunk, n_states)),
            np.empty((inside, n_states)), np.empty(inside))
