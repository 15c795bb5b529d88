"""The run context of the accelerated mode: the same arrays as a normal Context, and the
model's compiled passes bound to them.

D (discrete/work states) and M (modes) are the Context's arrays; the held outputs live
in one flat array H that `held_values` reads and writes by signal id (so the normal
mode's checked passes, which run at initialisation and to name a failing block, work on
it unchanged). Each bound pass is one call of a compiled function.

A compiled pass that raises (a kernel's ZeroDivisionError, a value the compiled code
finds not finite, a fallback callback that raised: fallback.py sets `fault`) is
evaluated again by the normal mode's pass on the same arguments, modes restored: that
pass gives the normal mode's value, or raises the normal mode's error from a generated
frame, which the loop's diagnosis re-runs checked to name the block and the time
(issue 27 item 3). Both modes thus fail alike, whatever failed in the compiled code.
"""

from __future__ import annotations

import weakref

import numpy as np

from ..compiler.context import Context
from . import fallback
from .source import crossing_inputs


class HeldValues:
    """The held output of each signal by id (None until first computed), stored in the
    flat array `flat` where the compiled code reads and writes them."""

    def __init__(self, model, offsets, size, values=()):
        self.flat = np.zeros(size)
        self.shapes = [s.shape for s in model.signals]
        self.offsets = offsets
        self.known = [False] * len(self.shapes)
        for sid, value in enumerate(values):
            self[sid] = value

    def __len__(self):
        return len(self.shapes)

    def __iter__(self):
        return (self[sid] for sid in range(len(self.shapes)))

    def __getitem__(self, sid):
        if not self.known[sid]:
            return None
        a, shape = self.offsets[sid], self.shapes[sid]
        if shape == ():
            return float(self.flat[a])
        return self.flat[a:a + int(np.prod(shape, dtype=int))].reshape(shape).copy()

    def __setitem__(self, sid, value):
        if value is None:
            self.known[sid] = False
            return
        a, shape = self.offsets[sid], self.shapes[sid]
        self.flat[a:a + int(np.prod(shape, dtype=int))] = np.ravel(np.asarray(value, dtype=float))
        self.known[sid] = True


class AcceleratedContext(Context):
    """A Context whose minor, major, major_modes, major_dx and crossings are compiled, with
    `minor_columns` (t, X) -> dx/dt at each column of X (n × k)."""

    def __init__(self, model, program, discrete, modes, held_values, loop_guesses=None):
        self.model, self.program = model, program
        self.discrete = np.array(discrete, dtype=float)
        self.modes = np.array(modes, dtype=float)
        layout = program.program
        self.held_values = HeldValues(model, layout.offsets, layout.held_size, held_values)
        layout.clear_time_slots(self.held_values.flat)   # (source.py)
        self.mode_changed: list = []
        self.loop_guesses = {k: np.array(v, dtype=float) for k, v in (loop_guesses or {}).items()}
        self._checked = None
        self._normal = None
        self.fault = np.zeros(1)   # 1.0: a fallback raised during the last compiled call
        me = weakref.ref(self)
        entries = [make(me) for _, make in program.fallbacks]
        for entry in entries:
            entry.fault = self.fault
        self.fallback_table = fallback.register(entries)
        weakref.finalize(self, fallback.release, self.fallback_table)
        self._bind()

    def _bind(self):
        program, model = self.program, self.model
        D, M, H, P, FB = (self.discrete, self.modes, self.held_values.flat, program.params,
                          self.fallback_table)
        minor, major = program.function("minor"), program.function("major")
        hit_arrays = {}
        mode_blocks = [(cb.m_start, cb.m_size, cb.m_shape) for cb in model.mode_blocks]
        changed = self.mode_changed

        def hits_array(hits):
            key = tuple(hits)
            if key not in hit_arrays:
                hit_arrays[key] = np.array(key, dtype=bool)
            return hit_arrays[key]

        def note_modes(before):
            """The mode changes of a deciding pass, as the normal mode's MC notes them."""
            if np.array_equal(before, M):
                return
            for a, n, shape in mode_blocks:
                if not np.array_equal(before[a:a + n], M[a:a + n]):
                    changed.append((a, float(before[a]) if shape == () else before[a:a + n]))

        fault, normal = self.fault, self.normal_passes

        def minor_(t, x):
            try:
                dx = minor(t, x, D, M, H, P, FB)
            except Exception as exc:
                return normal(exc).minor(t, x)
            return normal(None).minor(t, x) if fault[0] else dx

        def major_(t, x, hits):
            try:
                S = major(t, x, hits_array(hits), False, D, M, H, P, FB)[0]
            except Exception as exc:
                return normal(exc).major(t, x, hits)
            return normal(None).major(t, x, hits) if fault[0] else S

        def major_dx(t, x, hits):
            before = M.copy() if mode_blocks else M   # (restored if the pass fails)
            try:
                value = major(t, x, hits_array(hits), True, D, M, H, P, FB)
            except Exception as exc:
                M[:] = before
                return normal(exc).major_dx(t, x, hits)
            if fault[0]:
                M[:] = before
                return normal(None).major_dx(t, x, hits)
            if mode_blocks:
                note_modes(before)
            return value

        self.minor, self.major = minor_, major_
        self.major_modes = lambda t, x, hits: major_dx(t, x, hits)[0]
        self.major_dx = major_dx if model.n_states else None
        if model.n_states:
            columns = program.function("minor_columns")

            def minor_columns(t, X):
                try:
                    F = columns(t, X, D, M, H, P, FB)
                except Exception as exc:
                    return normal(exc).columns(t, X)
                return normal(None).columns(t, X) if fault[0] else F
            self.minor_columns = minor_columns
        self.crossings = None
        if model.n_zero_crossings:
            crossings, reads = program.function("crossings"), crossing_inputs(model)

            def crossings_(t, x, S):
                try:
                    g = crossings(t, x, tuple([S[i] for i in reads]), D, M, H, P, FB)
                except Exception as exc:
                    return normal(exc).crossings(t, x, S)
                return normal(None).crossings(t, x, S) if fault[0] else g
            self.crossings = crossings_
        self.hits_array = hits_array

    def normal_passes(self, exc):
        """The normal mode's passes bound to this context (made at the first failure of
        a compiled one), to evaluate again what the compiled pass `exc` came from (None:
        a fallback raised). numba's own errors (it could not compile a pass) go on up:
        the run then starts again in the normal mode (run.py)."""
        if exc is not None:
            from numba.core.errors import NumbaError
            if isinstance(exc, NumbaError):
                raise exc
        self.fault[0] = 0.0
        if self._normal is None:
            self._normal = _NormalPasses(self)
        return self._normal

    @classmethod
    def from_state(cls, model, state, program=None):
        modes = state.modes if state.modes is not None and \
            np.shape(state.modes) == model.m0.shape else model.m0
        held = [None if v is None else np.array(v, dtype=float) for v in state.held]
        return cls(model, program, state.d, modes, held[:len(model.signals)],
                   getattr(state, "loop_guesses", None))

    def copy(self):
        return AcceleratedContext(self.model, self.program, self.discrete, self.modes,
                                  list(self.held_values), self.loop_guesses)


class _NormalPasses:
    """The normal mode's generated passes (compiler/codegen.py) bound to an accelerated
    context: they read and write its D, M and H (through HeldValues) as the compiled
    ones do."""

    def __init__(self, ctx):
        code = ctx.model.code
        self.minor, self.major = code.minor(ctx), code.major(ctx)
        self.major_dx = code.major_dx(ctx) if code.major_dx else _major_and_minor(ctx)
        self.crossings = code.crossings(ctx) if code.crossings else None

    def columns(self, t, X):
        """dx/dt at each column of X, one column after another, as scipy's num_jac
        evaluates them in the normal mode."""
        F = np.empty_like(X)
        for j in range(X.shape[1]):
            F[:, j] = self.minor(t, X[:, j].copy())
        return F


def _major_and_minor(ctx):
    """(signals with modes decided, dx/dt) for a model without continuous states."""
    major_modes = ctx.model.code.major_modes(ctx)
    return lambda t, x, hits: (major_modes(t, x, hits), np.empty(0))
