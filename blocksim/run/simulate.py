"""simulate(): the Simulink loop over a compiled Model.

At each major step: the blocks' modes decided and outputs in sorted order (discrete ones
at their hits), record, updates of discrete and work states, one solver step with the
modes held that stops exactly at the next sample hit, scheduled time event or the final
time, then zero-crossing detection over the step, located by bisection on the solver's
dense output. An event (a located crossing, a time event) records its left side, runs
the blocks' event actions, decides the modes and records its right side: two rows at
one t. The solver is reset only after an event, a mode change, or when a discrete output
that feeds the continuous part changed. A failed or interrupted run raises a
SimulationError carrying the partial Result.
"""

from __future__ import annotations

import math
import time as _time
import warnings

import numpy as np

from typing import Any

from ..diagram.builders import Diagram
from ..errors import (BlocksimError, BlocksimWarning, OptionError, SimulationError,
                      StopSimulation)
from ..compiler.model import Model, SimState
from .events import EventHandling, _fired
from .output_grid import GridRecording, make_grid
from ..options import RunOptions
from .backends import loop_class
from .recorder import Recorder
from .result import Result
from .solver_jacobian import solver_jacobian
from .warning_log import collected
from ..sample_time import check_multiple, fundamental_step
from ..solvers import NoStates, SolverOptions, StepFailure, get_solver

def simulate(model: Model | Diagram, options: RunOptions | None = None, *,
             initial_state: SimState | None = None, **changes: Any) -> Result:
    """Simulate `model` (a Model, or a Diagram to compile) from t_start to t_final (s).

    options: a RunOptions (blocksim/options.py), which replaces the diagram's
    `simulation` settings altogether (default: those settings); keyword arguments named
    as its fields replace its values (None: not given), e.g.
    `simulate(d, t_final=10.0, solver="radau", rtol=1e-6)`.

    solver: a fixed-step name ('euler', 'heun', 'bogacki_shampine', 'rk4',
    'dormand_prince', Simulink's 'ode1'..'ode5') stepping at `dt` (default: the
    fundamental sample time, else (t_final − t_start)/50), or a variable-step one
    ('rk23', 'rk45', 'dop853', 'radau', 'bdf', 'lsoda') with rtol (default 1e-3), atol
    (1e-6) and max_step ((t_final − t_start)/50). output_step (s): record at t0 +
    n·output_step (and both sides of events) instead of at every solver step, from the
    solver's dense output; output_times: record at these times only.
    algebraic_loops ('error' or 'solve') and zero_crossings (False: no block's crossings
    are located; modes are decided at every evaluation) are used when `model` is a
    Diagram to compile; a Model keeps those it was compiled with.
    initial_state: a `result.final_state` to continue from. steady_state: start from
    rest instead, `{"hold": [blocks], "moving": [blocks]}` (see trim.steady_state).
    log: signal names to record (default: the diagram's log, else every signal).
    progress: show a progress bar on long runs. timeout (s): a wall-clock limit, checked
    at every major step; past it the run fails (a SimulationError with the partial Result).
    """
    options = run_options(model, options, **changes)
    if isinstance(model, Diagram):
        caught = []
        with collected(lambda message, category, *where:
                       caught.append(f"{category.__name__}: {message}")):
            model = model.compile(algebraic_loops=options.algebraic_loops,
                                  zero_crossings=options.zero_crossings)
        for text in dict.fromkeys(caught):
            warnings.warn(BlocksimWarning(f"while compiling '{model.name}': {text}"),
                          stacklevel=2)
    elif changes.get("zero_crossings") is not None and \
            bool(changes["zero_crossings"]) != model.zero_crossings_enabled:
        raise BlocksimError(f"this model was compiled with zero crossings "
                            f"{'on' if model.zero_crossings_enabled else 'off'}; compile it with "
                            f"zero_crossings={bool(changes['zero_crossings'])} instead")
    run = _run_class(options.mode)(model, options, initial_state)
    try:
        return run.run()
    finally:
        for text in run.warning_summary():
            warnings.warn(BlocksimWarning(text), stacklevel=2)


def run_options(model: Model | Diagram, options: RunOptions | None = None,
                **changes: Any) -> RunOptions:
    """The RunOptions `simulate(model, options, **changes)` runs with: `options`
    (default: the diagram's `simulation` settings) with the keyword arguments that are
    not None replacing its fields (jac_sparsity=None too: no sparsity)."""
    if not isinstance(model, (Model, Diagram)):
        raise BlocksimError(f"simulate() needs a Diagram or a Model, got {type(model).__name__}")
    if options is None:
        diagram = model if isinstance(model, Diagram) else model.diagram
        options = RunOptions.from_mapping(diagram.simulation)
    elif not isinstance(options, RunOptions):
        raise OptionError(f"simulate(): options must be a RunOptions, got "
                          f"{type(options).__name__} (give t_final=... as a keyword)")
    given = {k: v for k, v in changes.items() if v is not None or k == "jac_sparsity"}
    return options.replace(**given) if given else options


def _run_class(mode):
    """The loop for `mode` (RunOptions checked it): the normal one, or the one another
    mode's package registered (run/backends.py). The one place the mode is dispatched."""
    if mode == "normal":
        return _Run
    return loop_class(mode)


class _Run(EventHandling, GridRecording):
    """The normal mode's loop (its zero crossings and events: run/events.py; what it
    records on an output grid: run/output_grid.py)."""

    def __init__(self, model: Model, options: RunOptions, initial_state: SimState | None):
        self.model = model
        self.ctx = None   # this run's Context, made at initialisation
        if initial_state is not None and not isinstance(initial_state, SimState):
            raise BlocksimError("initial_state must be a SimState, e.g. result.final_state")
        t0 = options.t_start
        if t0 is None:
            t0 = initial_state.t if initial_state is not None else 0.0
        if options.t_final is None:
            raise BlocksimError("simulate() needs t_final (s)")
        self.t0, self.tf = float(t0), options.t_final
        if not (math.isfinite(self.t0) and math.isfinite(self.tf)) or self.tf <= self.t0:
            raise BlocksimError(f"t_final ({self.tf:g} s) must be finite and after "
                                f"t_start ({self.t0:g} s)")
        self.initial_state = initial_state
        self.steady = options.steady_state
        if self.steady is not None and initial_state is not None:
            raise BlocksimError("give initial_state or steady_state, not both")
        self.progress = options.progress
        self.timeout = options.timeout   # s of wall time; the loop checks it at every step
        name = options.solver or ("rk4" if options.dt else "rk45")
        cls = get_solver(name)
        self.solver_name = cls.name
        self.fixed = cls.fixed_step
        span = self.tf - self.t0
        o = SolverOptions(rtol=options.rtol, atol=options.atol, first_step=options.first_step)
        o.max_step = options.max_step if options.max_step is not None else span / 50
        if cls.fixed_step:
            o.max_step = math.inf   # the grid bounds the step
        self.dt = self._fixed_step(options.dt, span) if self.fixed else None
        self.stiff = bool(cls.__dict__.get("stiff") or getattr(cls, "stiff", False))
        if self.stiff:
            o.jac_sparsity = self._sparsity(options.jac_sparsity)
        self.options = o
        self.cls = cls if model.n_states else NoStates
        self.max_events = options.max_consecutive_events
        self.grid = make_grid(self.t0, self.tf, options.output_step, options.output_times)
        self.grid_next = 0   # index of the first grid time not yet recorded
        self.grid_events = options.output_times is None   # output_times: those rows only
        # Simulink's Refine: rows inside each variable step, unless a grid says when to record
        self.refine = (options.refine if self.grid is None and not self.fixed
                       and model.n_states else 1)
        self.recorder = Recorder(model, options.log if options.log is not None
                                 else model.diagram.log or None)
        self.n_events = 0
        self.event_times = []
        self.event_log = []     # (t, block, crossing index or -1 for a time event, direction)

    # ---- set-up helpers -------------------------------------------------------------
    def _new_context(self, state=None):
        return self.model.new_context(state)

    def _fast_forward(self, t, x, S, g):
        """(t, x, S, g) after the steps another mode takes at once (none here)."""
        return t, x, S, g

    def _fixed_step(self, dt, span):
        rates = self.model.rates
        if dt is None:
            periods = [r.period for r in rates] + [r.offset for r in rates if r.offset]
            dt = fundamental_step(periods) if rates else span / 50
        dt = float(dt)
        if not (dt > 0 and math.isfinite(dt)):
            raise BlocksimError(f"dt must be a positive step in s, got {dt}")
        for r in rates:
            check_multiple(r.period, dt, "sample time")
            check_multiple(r.offset, dt, "sample-time offset")
        return dt

    def _sparsity(self, choice):
        if choice is None or choice is False:
            return None
        if choice is True or choice == "auto":
            n = self.model.n_states
            if choice == "auto" and n < 40:
                return None   # dense LU is faster than sparse for small systems ...
            pattern = self.model.jacobian_sparsity()
            if choice == "auto" and pattern.nnz > 0.3 * n * n:
                return None   # ... and for dense ones
            return pattern
        return choice

    # ---- the loop ----------------------------------------------------------------------
    def run(self):
        """The run, with numpy's and scipy's warnings collected for warning_summary()."""
        self.warnings_seen = {}
        with collected(self._note_warning):   # this thread's warnings only
            return self._run()

    def _run(self):
        model = self.model
        wall = _time.perf_counter()
        deadline = wall + self.timeout if self.timeout is not None else math.inf
        self.t, self.x = self.t0, None
        bar = None
        try:
            t, x, S, hits = self._initialise()
            ctx = self.ctx
            self.t, self.x = t, x
            self._record(t, S, x)
            if self.stiff and self.options.jac is None:   # None: finite differences
                self.options.jac = solver_jacobian(model, ctx)
            stepper = self.cls(ctx.minor, t, x, self.tf, self.options)
            self.stepper = stepper
            bar = self._progress_bar()
            nz = model.n_zero_crossings
            self.nohits = nohits = [False] * (len(model.rates) + 1)
            g = ctx.crossings(t, x, S) if nz else None
            self.need_reset = False
            self.zero_dir = None   # direction of signals an event left at exactly 0
            self.last_event, self.storm = -math.inf, 0
            self.next_time_events = [cb.block.next_time_event(t) for cb in model.time_event_blocks]
            # A signal at exactly 0 that leaves it counts as crossing (an event action that
            # put it there must see it leave), except at the start: a Step at t = 0 is no event.
            leave_zero = False
            changed = ctx.mode_changed
            while t < self.tf:
                if _time.perf_counter() > deadline:
                    raise SimulationError(f"timed out after {self.timeout:g} s (wall clock) at "
                                          f"t = {self.t:.9g} s", time=self.t, state=self.x)
                if model.update_blocks and ctx.run_updates(t, x, S, hits):
                    stepper.f_start = None   # a changed work state may change dx/dt
                    if nz:   # ... and move a zero-crossing signal
                        g = ctx.crossings(t, x, ctx.major(t, x, nohits))
                if self.need_reset:
                    stepper.reset(t, x)
                    self.need_reset = False
                t, x, S, g = self._fast_forward(t, x, S, g)
                stop, at_hit, at_time = self._next_stop(t)
                stepper.set_bound(stop)
                stepper.step()
                t_new, x_new = stepper.t, stepper.x
                if not math.isfinite(x_new.sum()):
                    self._non_finite_state(t, x, t_new, x_new)
                if t_new != stop and abs(t_new - stop) <= 1e-12 * max(1.0, abs(stop)):
                    t_new = stop   # a step that ended an ulp short of the stop lands on it
                at_hit, at_time = at_hit and t_new == stop, at_time and t_new == stop
                # the step's end with the modes held through it (for zero crossings and
                # the left side of an event); a plain step decides its modes in the same pass
                S, moved = None, False
                if not (at_hit or at_time):
                    changed.clear()
                    S = self._major(t_new, x_new, nohits)
                    if changed:     # a mode moved: the held values are another pass
                        moved = True
                        ctx.restore_modes()
                        S_minus = ctx.major(t_new, x_new, nohits)
                    else:
                        S_minus = S
                elif nz or at_time:   # the left side, before the hit or the time event
                    S_minus = ctx.major(t_new, x_new, nohits)
                else:
                    S_minus = None
                if nz:
                    g_new = ctx.crossings(t_new, x_new, S_minus)
                    fired = _fired(g, g_new, model.zc_directions, leave_zero)
                    if self.zero_dir is not None:
                        fired = self._same_crossing(g, g_new, fired)
                    if fired is not None:
                        located = fired if model.zc_all_located else fired & model.zc_located
                        if located.any():
                            t_lo, t_e, fired = self._locate(t, t_new, g, located, leave_zero)
                            self._record_grid(t_e)
                            x_e = self._state_after(t, x, t_lo, t_e, g, fired, leave_zero)
                            S_left = ctx.major(t_e, x_e, nohits)
                            g_left = ctx.crossings(t_e, x_e, S_left)
                            t_prev, t = t, t_e
                        else:           # crossings of blocks with zero crossings off
                            self._record_grid(t_new)
                            x_e, S_left, g_left, t_prev, t = x_new, S_minus, g_new, t, t_new
                        t, x, S, g, hits = self._event(t, x_e, S_left, g, g_left, fired, t_prev)
                        leave_zero = True
                        continue
                self._record_grid(t_new)
                hits = self._hits_at(t_new)
                if S is None or moved:
                    if at_time:   # the left side is a major step too
                        self._record(t_new, S_minus, x_new, event=True)
                        if model.update_blocks:
                            ctx.run_updates(t_new, x_new, S_minus, nohits)
                        self._time_events(t_new)
                    watched = model.held_feeding_continuous
                    before = [ctx.held_values[i] for i in watched]
                    changed.clear()
                    S = self._major(t_new, x_new, hits)
                    if at_time or changed or (watched and _changed(
                            before, [ctx.held_values[i] for i in watched])):
                        self.need_reset = True
                t_prev, t, x = t, t_new, x_new
                self.t, self.x = t, x
                if nz and (at_hit or at_time or self.need_reset):
                    # signals that jumped at the hit (a trigger fed by a held output) fire now
                    g_hit = ctx.crossings(t, x, S)
                    fired = _fired(g_new, g_hit, model.zc_directions, True)
                    if fired is not None:
                        if not at_time:
                            self._record(t, S_minus, x, event=True)   # the left side
                        t, x, S, g, hits = self._event(t, x, S, g_new, g_hit, fired, None,
                                                       hits=hits, hits_taken=True)
                        leave_zero = True
                        continue
                    g_new = g_hit
                self._record(t, S, x, hits=hits)
                if nz:
                    g, leave_zero = g_new, True
                if bar is not None:
                    bar.update(t - bar.n)
            stopped = None
        except StopSimulation as stop:
            stopped = stop.reason or "stop requested"
        except SimulationError as err:
            raise self._with_result(err, wall) from err.__cause__
        except StepFailure as exc:
            err = SimulationError(
                f"solver '{self.solver_name}' failed at t = {self.t:.9g} s: "
                f"{str(exc).rstrip('.')}. "
                f"If the model is "
                f"stiff (hydraulics, fast poles), try solver='radau' or 'bdf', or a smaller dt",
                time=self.t, state=self.x)
            raise self._with_result(err, wall) from None
        except KeyboardInterrupt:
            err = SimulationError(f"interrupted at t = {self.t:.9g} s", time=self.t, state=self.x)
            raise self._with_result(err, wall) from None
        except BlocksimError as exc:   # from inside a block (an expression, a table): blame it
            err = self._diagnose(exc, only_blocks=True)
            if err is None:
                raise
            raise self._with_result(err, wall) from exc
        except Exception as exc:
            raise self._with_result(self._diagnose(exc), wall) from exc
        finally:
            if bar is not None:
                bar.close()
        return self._result(wall, stopped)

    def _major(self, t, x, hits):
        """A major step's outputs, modes decided first; a fixed-step run also keeps dx/dt
        from the same pass as the first stage of its next step."""
        if self.fixed and self.ctx.major_dx is not None:
            S, self.stepper.f_start = self.ctx.major_dx(t, x, hits)
            return S
        return self.ctx.major_modes(t, x, hits)

    # ---- pieces of the loop ------------------------------------------------------
    def _initialise(self):
        model, st = self.model, self.initial_state
        t = self.t0
        if st is None:
            x = model.x0.copy()
            if self.steady is not None:
                from .trim import steady_state
                x = steady_state(model, self.steady.get("hold", ()), self.steady.get("moving", ()),
                                 self.steady.get("bounds"), t=t, context=self._new_context())
            self.ctx = ctx = self._new_context()
            hits = model.hits_at(t, init=True)
        else:
            if st.x.shape != model.x0.shape or st.d.shape != model.d0.shape:
                raise BlocksimError(f"initial_state has {st.x.size} continuous and {st.d.size} "
                                    f"discrete states; the model has {model.n_states} and "
                                    f"{model.n_discrete}")
            x = st.x.astype(float).copy()
            self.ctx = ctx = self._new_context(st)
            hits = model.hits_at(t)
            hits[-1] = True
            for i in model.held_signals:   # a held output never computed must be now
                if ctx.held_values[i] is None:
                    hits = model.hits_at(t, init=True)
                    break
        self.next_hit = [r.next_index(t) for r in model.rates]
        update_hits = self._hits_at(t)   # updates only at true hits, outputs at all above
        minor_checked, _ = ctx.checked()
        S = ctx.checked_major_modes()(t, x, hits)   # the modes at the start, then outputs
        if st is None and model.start_blocks:    # states whose start value is an input
            x = ctx.run_initial_conditions(t, x, S)
            S = ctx.checked_major_modes()(t, x, hits)
        if model.n_states:
            minor_checked(t, x)
        return t, x, S, update_hits

    def _advance_hits(self, t):
        hits = []
        for i, r in enumerate(self.model.rates):
            hit = False
            tol = 1e-9 * r.period
            while r.time_of(self.next_hit[i]) <= t + tol:
                hit = hit or abs(r.time_of(self.next_hit[i]) - t) <= tol
                self.next_hit[i] += 1
            hits.append(hit)
        return hits

    def _hits_at(self, t):
        return self._advance_hits(t) + [False]

    def _next_stop(self, t):
        """(the step's end, whether a sample hit is due there, whether a scheduled time
        event is)."""
        te = min(self.next_time_events) if self.next_time_events else math.inf
        rates = self.model.rates
        if self.fixed:
            k = math.floor((t - self.t0) / self.dt * (1 + 1e-12) + 1e-9) + 1
            grid = min(self.t0 + k * self.dt, self.tf)
            if te < grid:
                return te, False, True
            hit = False
            for r, n in zip(rates, self.next_hit):
                if abs(r.time_of(n) - grid) <= 1e-9 * r.period:
                    hit = True
                    break
            return grid, hit, te == grid
        hit = math.inf
        for r, n in zip(rates, self.next_hit):
            hit = min(hit, r.time_of(n))
        stop = min(self.tf, hit, te)
        return stop, hit == stop, te == stop

    # ---- failures -----------------------------------------------------------------------
    def _non_finite_state(self, t, x, t_new, x_new):
        minor_checked, _ = self.ctx.checked()
        with np.errstate(all="ignore"):   # a re-run: its warnings were counted the first time
            minor_checked(t, x)   # raises, naming the block, if a value is already bad at t
        bad = [n for n, v in zip(self.model.state_names(), x_new) if not math.isfinite(v)]
        raise SimulationError(f"the state became non-finite in the step from t = {t:.9g} s to "
                              f"{t_new:.9g} s (states {', '.join(bad[:8])}); the model is unstable "
                              f"or stiff: try a smaller step or solver='radau'",
                              time=t, block=bad[0].split("[")[0] if bad else None, state=x)

    def _non_finite_output(self, t, x, hits):
        _, major_checked = self.ctx.checked()
        with np.errstate(all="ignore"):
            major_checked(t, x, hits or [False] * (len(self.model.rates) + 1))
        raise SimulationError(f"a logged signal is not finite at t = {t:.9g} s", time=t, state=x)

    def _diagnose(self, exc, only_blocks=False) -> SimulationError | None:
        """Re-run the failing evaluation with checks, to name the block that failed. With
        only_blocks, None unless the exception came from a block's evaluation."""
        tb, frame = exc.__traceback__, None
        while tb is not None:
            if tb.tb_frame.f_code.co_filename.startswith("<blocksim "):
                frame = tb.tb_frame
            tb = tb.tb_next
        if frame is not None:
            loc = frame.f_locals
            ctx = self.ctx or self.model.new_context()
            minor_checked, major_checked = ctx.checked()
            try:
                with np.errstate(all="ignore"):   # a re-run: its warnings were counted
                    if frame.f_code.co_name == "minor":
                        minor_checked(loc["t"], loc["x"])
                    elif frame.f_code.co_name == "major":
                        major_checked(loc["t"], loc["x"], loc["hits"])
                    elif frame.f_code.co_name == "crossings":
                        ctx.zero_crossings(loc["t"], loc["x"], loc["S"])
            except SimulationError as err:
                return err
        if only_blocks:
            return None
        return SimulationError(f"{type(exc).__name__} at t = {self.t:.9g} s: {exc}",
                               time=self.t, state=self.x)

    # ---- result ------------------------------------------------------------------------
    def _progress_bar(self):
        if not self.progress:
            return None
        from tqdm import tqdm
        return tqdm(total=self.tf - self.t0, initial=0.0, unit="s", delay=2.0, leave=False,
                    bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g} s simulated "
                               "[{elapsed}<{remaining}]")

    def _stats(self, wall, stopped):
        stepper = getattr(self, "stepper", None)
        stats = stepper.stats() if stepper is not None else {
            "steps": 0, "rejected_steps": 0, "rhs_evaluations": 0, "jacobian_evaluations": 0}
        stats.update({"events": self.n_events, "event_times": list(self.event_times),
                      "event_log": [list(e) for e in self.event_log],
                      "solver": self.solver_name, "mode": "normal",
                      "wall_time": _time.perf_counter() - wall, "t_start": self.t0,
                      "t_end": self.t, "t_final": self.tf, "stopped_by": stopped})
        if self.fixed:
            stats["dt"] = self.dt
        else:
            stats.update(rtol=self.options.rtol, atol=self.options.atol,
                         max_step=self.options.max_step)
        return stats

    def _final_state(self):
        if self.x is None or self.ctx is None:
            return None
        return self.ctx.state(self.t, self.x)

    def _result(self, wall, stopped):
        return self.recorder.result(self._final_state(), self._stats(wall, stopped),
                                    self.model.diagram.parameters,
                                    self._meta())

    def _meta(self):
        meta = {"model": self.model.name}
        plots = getattr(self.model.diagram, "plots", None)
        if plots:
            meta["plot_presets"] = dict(plots)   # so `blocksim plot --preset` finds them
        return meta

    def _note_warning(self, message, category, filename, lineno, file=None, line=None):
        """Collect a warning raised during the run (counted, with the first time)."""
        key = (category.__name__, str(message))
        if key in self.warnings_seen:
            self.warnings_seen[key][1] += 1
        else:
            self.warnings_seen[key] = [self.t, 1]

    def warning_summary(self) -> list[str]:
        """One concise line per distinct warning the run raised."""
        lines = []
        for (category, text), (t, count) in getattr(self, "warnings_seen", {}).items():
            times = f", {count} times" if count > 1 else ""
            lines.append(f"during the run of '{self.model.name}' (first in the step from "
                         f"t = {t:.9g} s{times}): {category}: {text}")
        return lines

    def _with_result(self, err, wall):
        try:
            err.result = self._result(wall, None)
            err.result.meta.update(partial=True, error=str(err))
        except Exception:   # the partial result is a courtesy; never hide the real error
            err.result = None
        if err.time is None:
            err.time = self.t
        return err


def _changed(before, after) -> bool:
    for a, b in zip(before, after):
        if a is None or b is None or not np.array_equal(a, b):
            return True
    return False
