"""Context: the mutable state of one run of a Model (Drake's Context).

A compiled Model is frozen: its structure, its generated code and its initial values
never change. Everything a run changes lives in a Context made for that run by
`model.new_context()` (or `model.new_context(state)` from a `SimState`): the discrete/work
state `discrete` (D), the modes `modes` (M) and the changes a deciding pass made to them
(MC), the held outputs of discrete and constant tasks `held_values` (H), the algebraic
loops' warm starts `loop_guesses`. The Model's generated hot path is made once; a
Context binds it to its own arrays (`minor`, `major`, ...), which costs a few closures,
not a regeneration. Several runs of one Model may go on at once, each with its own
Context; a Context serves one run at a time.
"""

from __future__ import annotations

import numpy as np

from ..errors import BlocksimError, SimulationError, StopSimulation


class Context:
    """One run's state of `model`, and the model's hot path bound to it."""

    def __init__(self, model, discrete, modes, held_values, loop_guesses=None):
        self.model = model
        self.discrete = np.array(discrete, dtype=float)
        self.modes = np.array(modes, dtype=float)
        self.held_values = list(held_values) + [None] * (len(model.signals) - len(held_values))
        for sid, value in model.contexts.initial.items():   # a conditional subsystem's outputs
            if self.held_values[sid] is None:               # before it first runs
                self.held_values[sid] = value.copy() if value.ndim else float(value)
        self.mode_changed: list = []   # (offset, old modes) per block a deciding pass changed
        self.loop_guesses = {k: np.array(v, dtype=float) for k, v in (loop_guesses or {}).items()}
        code = model.code
        self.minor = code.minor(self)
        self.major = code.major(self)                 # modes held
        self.major_modes = code.major_modes(self)     # modes decided first
        self.major_dx = code.major_dx(self) if code.major_dx else None
        self.crossings = code.crossings(self) if code.crossings else None
        self._checked = None

    # ---- SimState <-> Context -------------------------------------------------------
    @classmethod
    def from_state(cls, model, state) -> Context:
        """A Context holding a copy of `state`'s discrete states, modes, held outputs and
        loop guesses (the model's initial modes if the state has none of its shape)."""
        modes = state.modes if state.modes is not None and \
            np.shape(state.modes) == model.m0.shape else model.m0
        held = [None if v is None else np.array(v, dtype=float) for v in state.held]
        return cls(model, state.d, modes, held[:len(model.signals)],
                   getattr(state, "loop_guesses", None))

    def state(self, t, x):
        """The SimState of this context at time t (s) and continuous state x (copies)."""
        from .model import SimState
        return SimState(float(t), np.array(x, dtype=float), self.discrete.copy(),
                        [None if v is None else np.array(v, dtype=float) for v in self.held_values],
                        self.modes.copy(),
                        {k: v.copy() for k, v in self.loop_guesses.items()})

    def copy(self) -> Context:
        return Context(self.model, self.discrete, self.modes,
                       [None if v is None else np.array(v, dtype=float) for v in self.held_values],
                       self.loop_guesses)

    # ---- checked variants (initialisation and diagnosis) ---------------------------
    def checked(self):
        """(minor, major) with per-call checks, bound to this context."""
        if self._checked is None:
            code = self.model.code
            self._checked = (code.minor_checked(self), code.major_checked(self),
                             code.major_modes_checked(self))
        return self._checked[:2]

    def checked_major_modes(self):
        """The checked major pass that decides modes first (initialisation)."""
        self.checked()
        return self._checked[2]

    # ---- generic (major-step) evaluation -------------------------------------------
    def block_states(self, cb, x):
        """(x, d) of a block, and its modes after them if it declares any."""
        xb = db = None
        if cb.x_shape is not None:
            xb = _view(x, cb.x_start, cb.x_shape)
        if cb.d_shape is not None:
            db = _view(self.discrete, cb.d_start, cb.d_shape)
            db = db if cb.d_shape == () else db.copy()
        if cb.m_shape is not None:
            mb = _view(self.modes, cb.m_start, cb.m_shape)
            return xb, db, (mb if cb.m_shape == () else mb.copy())
        return xb, db

    def restore_modes(self):
        """Undo the mode changes noted in `mode_changed` since it was last cleared."""
        for start, old in reversed(self.mode_changed):
            self.modes[start:start + np.size(old)] = np.ravel(old)
        self.mode_changed.clear()

    def run_updates(self, t, x, S, hits) -> bool:
        """Discrete and work-state updates at a major step (after all outputs); True if a
        discrete or work state changed."""
        model = self.model
        rate_index = model._rate_index
        contexts = model.contexts
        guarded = bool(contexts)
        changed = False
        for cb in model.update_blocks:
            if cb.rate.is_discrete and not hits[rate_index[cb.rate]]:
                continue
            if guarded and not contexts.allows_update(cb, self.discrete):
                continue   # inside a conditional subsystem that does not run now
            new = self._call(cb, "update", t, x, S)
            if new is not None and cb.d_size:
                changed = self._store_discrete(cb, new, t) or changed
        return changed

    def zero_crossings(self, t, x, S) -> np.ndarray:
        g = np.empty(self.model.n_zero_crossings)
        for cb in self.model.zc_blocks:
            value = self._call(cb, "zero_crossings", t, x, S)
            g[cb.zc_start:cb.zc_start + cb.zc_size] = np.ravel(value)
        return g

    def run_events(self, t, x, S, fired) -> np.ndarray:
        """Call each block's event action for its fired signals; returns the new x."""
        x = np.array(x, dtype=float)
        contexts = self.model.contexts
        before = contexts.flags(self.discrete)
        for cb in self.model.zc_blocks:
            mine = fired[cb.zc_start:cb.zc_start + cb.zc_size]
            if not mine.any():
                continue
            new_x, new_d = self._call(cb, "event", t, x, S, mine.copy())
            if new_x is not None and cb.x_size:
                x[cb.x_start:cb.x_start + cb.x_size] = np.ravel(new_x)
            if new_d is not None and cb.d_size:
                self._store_discrete(cb, new_d, t)
        if contexts:   # conditional subsystems switched: their resets (contexts.py)
            x = contexts.after_events(self, x, before)
        return x

    def run_initial_conditions(self, t, x, S) -> np.ndarray:
        """Each block's initial_conditions at the start of a run; returns the new x."""
        model = self.model
        x = np.array(x, dtype=float)
        for cb in model.start_blocks:
            xb, db = self.block_states(cb, x)[:2]
            try:
                new_x, new_d = cb.block.initial_conditions(t, model.block_inputs(cb, S), xb, db)
            except BlocksimError:
                raise
            except Exception as exc:
                raise model.blame(exc, f"block {cb.label} initial_conditions", t, x) from exc
            if new_x is not None and cb.x_size:
                x[cb.x_start:cb.x_start + cb.x_size] = np.ravel(new_x)
            if new_d is not None and cb.d_size:
                self._store_discrete(cb, new_d, t)
        return x

    def _call(self, cb, callback, t, x, S, *extra):
        """`cb.block.<callback>(t, u, x, d[, m], *extra)`; a failure is blamed on the block,
        naming its inputs."""
        states = self.block_states(cb, x)
        u = self.model.block_inputs(cb, S)
        try:
            return getattr(cb.block, callback)(t, u, *states, *extra)
        except (StopSimulation, SimulationError):
            raise
        except Exception as exc:
            raise self.model.blame(exc, f"block {cb.label} {callback}", t, x,
                                   cb.block.input_names(), u) from exc

    def _store_discrete(self, cb, value, t) -> bool:
        """Write a block's new discrete state; True if it differs from the old one."""
        flat = np.ravel(np.asarray(value, dtype=float))
        if flat.size != cb.d_size:
            raise SimulationError(f"block {cb.label} returned a discrete state of {flat.size} "
                                  f"values at t = {t:.9g} s; it declares {cb.d_size}",
                                  time=float(t), block=cb.path)
        view = self.discrete[cb.d_start:cb.d_start + cb.d_size]
        if np.array_equal(view, flat):
            return False
        view[:] = flat
        return True


def _view(array, start, shape):
    if shape == ():
        return float(array[start])
    size = int(np.prod(shape, dtype=int))
    return array[start:start + size].reshape(shape)
