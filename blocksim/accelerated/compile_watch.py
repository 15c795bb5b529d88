"""What numba compiles during a run, seen as it happens: whether the run compiled, for
how long, and a hook called as its first compile starts.

numba announces each compile with a "numba:compile" event (numba.core.event), and not a
load from its disk cache: a run compiled exactly when one of its thread's events
started. A compile nested in another (a kernel typed inside a pass) counts once; numba
compiles under one lock, so a thread's events do not overlap another's.
"""

from __future__ import annotations

import threading
import time
from contextlib import contextmanager

_watches: dict = {}    # thread id -> the innermost Watch of that thread
_listener: list = []   # the listener, once registered
_lock = threading.Lock()


class Watch:
    """One run's compiles: `compiled` (any), `seconds` (their wall time, s)."""

    def __init__(self, on_first=None):
        self.on_first = on_first
        self.compiled, self.seconds = False, 0.0
        self.depth, self.started = 0, 0.0


@contextmanager
def watching(on_first=None):
    """A Watch of this thread's compiles while the block runs; `on_first()` is called as
    the first one starts."""
    _register()
    tid = threading.get_ident()
    previous = _watches.get(tid)
    watch = _watches[tid] = Watch(on_first)
    try:
        yield watch
    finally:
        if previous is None:
            _watches.pop(tid, None)
        else:
            _watches[tid] = previous


def _register() -> None:
    with _lock:
        if not _listener:
            _listener.append(_make_listener())


def _make_listener():
    from numba.core import event

    class Listener(event.Listener):
        def on_start(self, ev):
            watch = _watches.get(threading.get_ident())
            if watch is None:
                return
            if watch.depth == 0:
                if not watch.compiled and watch.on_first is not None:
                    watch.on_first()
                watch.compiled, watch.started = True, time.perf_counter()
            watch.depth += 1

        def on_end(self, ev):
            watch = _watches.get(threading.get_ident())
            if watch is None or watch.depth == 0:
                return
            watch.depth -= 1
            if watch.depth == 0:
                watch.seconds += time.perf_counter() - watch.started

    listener = Listener()
    event.register("numba:compile", listener)
    return listener
