"""The simulation loop in the accelerated mode: the normal loop (`blocksim/run/simulate.py`)
over compiled passes, and a fixed-step solver's plain steps taken natively.

Every pass the loop calls (minor, major, crossings) is one call of compiled code; a
fixed-step run takes its steps between sample hits, time events and anything that needs
the loop (an event, a mode change, a non-finite value: fixed_step.py) in one native
call per `CHUNK` steps, recording them in bulk. Initialisation, updates at sample hits,
events and failure diagnosis stay in Python: they are rare, and the same code as in the
normal mode.
"""

from __future__ import annotations

import math
import sys
import warnings

import numpy as np

from ..errors import BlocksimWarning, SimulationError
from ..run.simulate import _Run
from .context import AcceleratedContext
from . import compile_record, compile_watch, fixed_step, function_args, step_end, updates
from .fixed_step import progress, progress_size
from .plain_lu import solve_lu_compiled
from .program import AcceleratedProgram
from .source import NotCompilable
from . import variable_step

_not_compiled: dict = {}   # AcceleratedRun._compiled_key() -> why numba could not compile it
CHUNK = 4096   # native steps per call (bounds the buffers; the progress bar moves between)


class AcceleratedRun(_Run):
    def __init__(self, model, *settings, **named):
        super().__init__(model, *settings, **named)   # the normal loop's settings, as given
        self.settings = (settings, named)
        self.native = self.fixed and model.n_states > 0 and updates.compilable(model)
        self.native_steps = 0   # of the steps, those taken in native segments
        scoped = [model.signals[sc["sid"]] for sc in self.recorder.scopes]
        recorded = list(self.recorder.chosen) + scoped
        tableau = getattr(self.cls, "tableau", None) if self.native else None
        self.native = tableau is not None
        variable = (not self.fixed and model.n_states > 0 and updates.compilable(model)
                    and variable_step.supported(self.solver_name, self.options))
        self.native_variable = None   # a variable-step solver's own compiled module
        # dense_rows: scipy's variable steps' grid rows (a native solver's are its
        # segment's, and a step it hands back takes the compiled major a row: no compile)
        try:
            self.program = AcceleratedProgram.of(
                model, recorded, native_steps=self.native or variable,
                dense_rows=not self.fixed and self.grid is not None and not variable)
        except NotCompilable as exc:
            warnings.warn(BlocksimWarning(f"accelerated mode: {exc}; '{model.name}' runs in "
                                          f"the normal mode"), stacklevel=3)
            self.program, self.native = None, False
            return
        if self._compiled_key() in _not_compiled:   # a study's next member
            warnings.warn(BlocksimWarning(_not_compiled[self._compiled_key()]), stacklevel=3)
            self.program, self.native = None, False
            return
        labels = list(dict.fromkeys(where for where, _ in self.program.fallbacks))
        if labels:
            warnings.warn(BlocksimWarning(fallback_message(labels)), stacklevel=3)
        self.lines = self.program.lines   # the compile record's size
        self.row_width = sum(s.size for s in recorded)
        if self.native:
            A, b, c, _ = tableau   # A's rows as long as each stage's (its lower triangle)
            AB = np.zeros((len(b) + 1, len(b)))   # the segment's: A, and b as its last row
            for i, row in enumerate([*A, b]):
                AB[i, :len(row)] = row
            self.tableau = (AB, np.array(c, dtype=float))
            self.segment = None   # the segment and its functions, at the first one
            self.has_updates = bool(updates.step_updaters(model))
            self.buffers = (np.empty(CHUNK), np.empty((CHUNK, self.row_width)),
                            np.empty((CHUNK, model.n_states)))
            self.native_grid = self.grid if self.grid is not None else np.zeros(0)
            self.progress_buffers = (np.zeros(progress_size(model.n_states,
                                                            model.n_zero_crossings)),
                                     np.empty(model.m0.size))
        if variable and not self.program.fallbacks:   # a callback's faults: scipy's, here
            self._use_native_solver(recorded)
        self.scope_columns = []
        offset = self.recorder.width
        for sig in scoped:
            self.scope_columns.append((offset, sig.size, sig.shape))
            offset += sig.size

    def run(self):
        """The run; if numba cannot compile a kernel for the signals' types, the normal
        mode's run instead, with a warning naming the error (nothing is lost)."""
        try:
            return super().run()
        except SimulationError as err:
            import numba.core.errors
            if self.program is None or not isinstance(err.__cause__,
                                                      numba.core.errors.NumbaError):
                raise
            first = str(err.__cause__).strip().splitlines()
            message = (f"accelerated mode: numba could not compile '{self.model.name}' "
                       f"({first[0] if first else type(err.__cause__).__name__}); it runs in "
                       f"the normal mode")
            # the same module fails alike: a study's other members skip the attempt
            _not_compiled[self._compiled_key()] = message
            warnings.warn(BlocksimWarning(message), stacklevel=4)
            settings, named = self.settings
            return _Run(self.model, *settings, **named).run()

    def _compiled_key(self):
        """What numba compiles for this run: the passes' module, the run's own, the solver."""
        run_module = self.program.run_module
        return (self.program.module.__name__, getattr(run_module, "__name__", None),
                self.solver_name)

    def _run(self):
        """The loop, watching what numba compiles (stats, the compiling line, its record)."""
        if self.program is None:
            return super()._run()
        with compile_watch.watching(self._compile_starts) as self.watch:
            try:
                return super()._run()
            finally:
                if self.watch.compiled:
                    compile_record.store(self.program.folder, self.model.name,
                                         self.lines, self.watch.seconds)

    def _compile_starts(self):
        line = compile_record.compile_line(self.model.name, self.program.folder,
                                           self.lines, self.progress)
        if line:   # on stderr even when piped: a long wait is never unexplained
            sys.stderr.write(line)
            sys.stderr.flush()

    def _new_context(self, state=None):
        if self.program is None:
            return super()._new_context(state)
        model = self.model
        if state is None:
            ctx = AcceleratedContext(model, self.program, model.d0, model.m0, model.initial_held())
        else:
            ctx = AcceleratedContext.from_state(model, state, self.program)
        if model.n_states:   # an implicit method's Jacobian columns in one call
            self.options.fun_columns = ctx.minor_columns
            self.options.solve_lu = solve_lu_compiled
        return ctx

    def _use_native_solver(self, recorded):
        """Step with the native variable-step solver (variable_step.py)."""
        module = variable_step.build_module(self.program, self.model, self.solver_name)
        self.native_variable = module
        self.native_grid = self.grid if self.grid is not None else np.zeros(0)
        self.variable_buffers = variable_step.buffers(CHUNK, self.row_width, self.model.n_states,
                                                      self.grid, self.refine)
        name, n = self.solver_name, self.model.n_states

        def make(minor, t0, x0, t_bound, options):
            stepper = variable_step.NativeStepper(module, name, minor, t0, x0, t_bound,
                                                  options, n)
            stepper.ctx = self.ctx
            return stepper
        self.cls = make

    def _locate(self, t_a, t_b, g_a, fired, leave_zero):
        """A native solver's step's crossing located in one compiled call."""
        if isinstance(self.stepper, variable_step.NativeStepper):
            located = variable_step.locate(self, t_a, t_b, g_a, fired, leave_zero)
            if located is not None:
                return located
        return super()._locate(t_a, t_b, g_a, fired, leave_zero)

    def _fast_forward(self, t, x, S, g):
        """The plain fixed steps from t up to the next stop the loop must take itself
        (a variable-step solver's: its native steps, variable_step.py)."""
        if self.native_variable is not None and self.zero_dir is None:
            return variable_step.run_segment(self, t, x, S, g, self.variable_buffers)
        if not self.native or self.zero_dir is not None:
            return t, x, S, g
        model, ctx, stepper = self.model, self.ctx, self.stepper
        dt, t0 = self.dt, self.t0
        stop = self.tf
        for r, n in zip(model.rates, self.next_hit):
            stop = min(stop, r.time_of(n))
        if self.next_time_events:
            stop = min(stop, min(self.next_time_events))
        k = math.floor((t - t0) / dt * (1 + 1e-12) + 1e-9) + 1
        k_end = min(k + CHUNK - 1, math.floor((stop - t0) / dt - 0.5))
        if k_end <= k:
            return t, x, S, g
        f0 = stepper.f_start
        if f0 is None:   # the first stage, as the stepper would evaluate (and count) it
            f0 = ctx.minor(t, x)
            stepper.n_rhs += 1
        g0 = g if g is not None else np.zeros(0)
        T, R, X = self.buffers
        W, Ms = self.progress_buffers
        hits = ctx.hits_array(self.nohits)
        if self.segment is None:
            self._prepare_segment(hits)
        segment, functions, types = self.segment
        W[0], Ms[:] = 0, ctx.modes   # as the segment sets them first: a call refused before
        try:                         # it ran (numba's dispatch) then took no step
            variable_step.call_native(segment, (
                t, x, f0, g0, t0, dt, k, k_end, hits, ctx.discrete, ctx.modes,
                ctx.held_values.flat, self.program.params, ctx.fallback_table, ctx.fault, Ms,
                W, self.native_grid, self.grid_next, self.grid is not None,
                self.has_updates, T, R, X, *self.tableau), functions, types)
        except Exception as exc:   # a pass raised within a step: the steps before it stand
            ctx.normal_passes(exc)   # (numba's own errors go on up)
            ctx.modes[:] = Ms
        ctx.fault[0] = 0.0   # a fallback failed in the step the loop now takes itself
        n, m, self.grid_next, n_dense, t_n, pending, x_n, f_n, g_n = progress(
            W, model.n_states, model.n_zero_crossings)
        if n == 0:
            stepper.f_start = f0
            return t, x, S, g
        self._record_rows(T[:m], R[:m], X[:m])
        stepper.t, stepper.x, stepper.t_old, stepper.x_old = t_n, x_n, t_n, x_n
        stepper.f_start = f_n
        stepper.n_steps += n
        stepper.n_rhs += n * (stepper.stages - 1) + n_dense
        self.native_steps += n
        self.t, self.x = t_n, x_n
        S_n = ctx.major(t_n, x_n, self.nohits)
        g_n = g_n if g is not None else None
        if pending:   # the last step's updates (or the passes after them) raised
            if pending == 2 or ctx.run_updates(t_n, x_n, S_n, self.nohits):
                stepper.f_start = None
                if g is not None:
                    g_n = ctx.crossings(t_n, x_n, ctx.major(t_n, x_n, self.nohits))
        return t_n, x_n, S_n, g_n

    def _prepare_segment(self, hits):
        """The fixed-step segment (one for every diagram: fixed_step.py), this diagram's
        functions it calls, and their first-class types."""
        from numba import typeof
        function_args.install()   # the functions passed from Python: addresses looked up once
        program = self.program
        functions = (program.function("minor"), *(program.function(n) for n in step_end.NAMES))
        types = step_end.function_types(program, typeof(hits))
        self.segment = (fixed_step.segment_module().segment, functions, types)

    def _stats(self, wall, stopped):
        """The normal mode's statistics, and `mode` ('accelerated', or 'normal' where the
        model could not be compiled), `compiled` (True: numba compiled code in this run,
        False: all loaded from the disk cache or this process), `compile_time` (s, of
        `wall_time`) and `simulation_time` (s, the rest)."""
        stats = super()._stats(wall, stopped)
        stats["mode"] = "normal" if self.program is None else "accelerated"
        if self.program is not None:
            stats["compiled"] = self.watch.compiled
            stats["compile_time"] = self.watch.seconds
            stats["simulation_time"] = max(stats["wall_time"] - self.watch.seconds, 0.0)
            stats["native_steps"] = self.native_steps
        return stats

    def _record_dense(self, times, dense):
        """The output grid's rows within a variable step: the interpolant's states at
        `times` in one call of it, their rows in one compiled call (dense_rows.py)."""
        if self.program is None or self.fixed or self.program.run_module is None:
            return super()._record_dense(times, dense)   # a fixed step's: its segment's job
        ctx = self.ctx
        T = np.array(times, dtype=float)
        X = np.array(np.asarray(dense(T), dtype=float).T, order="C")
        try:
            R = self.program.function("dense_rows")(
                T, X, ctx.hits_array(self.nohits), ctx.discrete, ctx.modes,
                ctx.held_values.flat, self.program.params, ctx.fallback_table,
                np.empty((len(T), self.row_width)))
            failed = bool(ctx.fault[0])
        except Exception as exc:
            ctx.normal_passes(exc)   # numba's own errors go on up
            failed = True
        if failed:   # a row raised: the normal loop's rows, one major pass at a time
            ctx.fault[0] = 0.0
            return super()._record_dense(times, dense)
        bad = ~np.isfinite(R[:, :self.recorder.width].sum(axis=1))
        if bad.any():   # as the normal loop: the rows up to the first bad one, then its error
            k = int(np.argmax(bad))
            self._record_rows(T[:k + 1], R[:k + 1], X[:k + 1])
            self._non_finite_output(T[k], X[k], None)
        self._record_rows(T, R, X)

    def _record_rows(self, T, R, X):
        """Record rows compiled code wrote (a segment's: the loop's `_record` and
        `_record_grid` rows; or dense rows), and the Scope logs' share of them (every
        `every`-th recorded row, as Recorder.record keeps them)."""
        recorder = self.recorder
        recorder.record_rows(T, R[:, :recorder.width], X)
        for sc, (a, size, shape) in zip(recorder.scopes, self.scope_columns):
            picked = np.nonzero((sc["count"] + np.arange(len(T))) % sc["every"] == 0)[0]
            sc["t"].extend(T[picked].tolist())
            sc["v"].extend(R[i, a:a + size].reshape(shape).copy() for i in picked)
            sc["count"] += len(T)


def fallback_message(labels) -> str:
    """The warning naming the callbacks the compiled code calls back in Python."""
    many = len(labels) > 1
    return (f"accelerated mode: {'; '.join(labels)} ha{'ve' if many else 's'} no kernel (block "
            f"contract point 11): {'they run' if many else 'it runs'} in Python, called back "
            f"from the compiled code at every evaluation, at the normal mode's cost plus "
            f"about 5 µs a call")
