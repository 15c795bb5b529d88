"""The run context of the accelerated mode: the same arrays as a normal Context, and the
model's compiled passes bound to them.

D (discrete/work states) and M (modes) are the Context's arrays; the held outputs live
in one flat array H that `held_values` reads and writes by signal id (so the normal
mode's checked passes, which run at initialisation and to name a failing block, work on
it unchanged). Each bound pass is one call of a compiled function.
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
        self.mode_changed: list = []
        self.loop_guesses = {k: np.array(v, dtype=float) for k, v in (loop_guesses or {}).items()}
        self._checked = None
        me = weakref.ref(self)
        self.fallback_table = fallback.register([make(me) for _, make in program.fallbacks])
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

        self.minor = lambda t, x: minor(t, x, D, M, H, P, FB)
        self.major = lambda t, x, hits: major(t, x, hits_array(hits), False, D, M, H, P, FB)[0]

        def major_dx(t, x, hits):
            if not mode_blocks:
                return major(t, x, hits_array(hits), True, D, M, H, P, FB)
            before = M.copy()
            value = major(t, x, hits_array(hits), True, D, M, H, P, FB)
            note_modes(before)
            return value

        self.major_modes = lambda t, x, hits: major_dx(t, x, hits)[0]
        self.major_dx = major_dx if model.n_states else None
        if model.n_states:
            columns = program.function("minor_columns")
            self.minor_columns = lambda t, X: columns(t, X, D, M, H, P, FB)
        self.crossings = None
        if model.n_zero_crossings:
            crossings, reads = program.function("crossings"), crossing_inputs(model)
            self.crossings = lambda t, x, S: crossings(t, x, tuple([S[i] for i in reads]),
                                                       D, M, H, P, FB)
        self.hits_array = hits_array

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
