"""Recorder: collects logged signals, states and Scope logs into growing arrays."""

from __future__ import annotations

import numpy as np

from ..compiler.codegen import generate_pack
from .result import Result


class Recorder:
    """Rows of the chosen signals and the continuous state at each recorded time."""

    def __init__(self, model, names=None, capacity: int = 1024):
        if names is None:
            chosen = list(model.signals)
        else:
            chosen, seen = [], set()
            for name in names:
                sig = model.signal(name)
                if sig.id not in seen:
                    seen.add(sig.id)
                    chosen.append(sig)
        self.model = model
        self.chosen = chosen
        self.width = sum(s.size for s in chosen)
        self.layout, offset = {}, 0
        for s in chosen:
            self.layout[s.name] = (offset, s.shape)
            offset += s.size
        self._pack = generate_pack(model, chosen)
        self.n = 0
        # rows double as they fill; start small for wide models (100k signals: 8 MB, not 800)
        capacity = max(8, min(capacity, 2 ** 20 // max(1, self.width, model.n_states)))
        self._t = np.empty(capacity)
        self._rows = np.empty((capacity, self.width))
        self._x = np.empty((capacity, model.n_states))
        self.scopes = [{"name": name, "sid": cb.inputs[cb.block.input_names().index(port)],
                        "every": max(1, dec), "count": 0, "t": [], "v": []}
                       for cb, name, port, dec in model.log_requests]

    def _grow(self, need=0):
        cap = max(2 * len(self._t), need)
        self._t = np.resize(self._t, cap)
        self._rows = np.resize(self._rows, (cap, self.width))
        self._x = np.resize(self._x, (cap, self.model.n_states))

    def pack(self, S):
        """The row of S that record() would store, without storing it (for checks)."""
        return self._pack(S, np.empty(self.width))

    def record(self, t, S, x):
        """Record one time point; returns the packed row (for finiteness checks)."""
        if self.n == len(self._t):
            self._grow()
        n = self.n
        self._t[n] = t
        row = self._pack(S, self._rows[n])
        self._x[n] = x
        self.n += 1
        for sc in self.scopes:
            if sc["count"] % sc["every"] == 0:
                sc["t"].append(t)
                sc["v"].append(np.array(S[sc["sid"]], dtype=float))
            sc["count"] += 1
        return row

    def record_rows(self, t, rows, x):
        """Record len(t) time points whose packed rows and states are given (the
        accelerated mode's native steps; the caller records their Scope logs)."""
        m = len(t)
        if self.n + m > len(self._t):   # one copy, however many rows come
            self._grow(self.n + m)
        n = self.n
        self._t[n:n + m] = t
        self._rows[n:n + m] = rows
        self._x[n:n + m] = x
        self.n += m

    def result(self, final_state=None, stats=None, parameters=None, meta=None) -> Result:
        n = self.n
        logs = {}
        for sc in self.scopes:
            shape = self.model.signals[sc["sid"]].shape
            logs[sc["name"]] = (np.array(sc["t"]),
                                np.array(sc["v"]).reshape((len(sc["t"]),) + tuple(shape)))
        return Result(self._t[:n].copy(), self._rows[:n].copy(), self.layout, self._x[:n].copy(),
                      self.model.state_names(), final_state, stats, logs, parameters, meta,
                      aliases=self.model.aliases)
