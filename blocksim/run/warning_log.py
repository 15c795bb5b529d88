"""The warnings raised during a run, collected for that run even while others run in
other threads.

`warnings.catch_warnings` swaps process-wide hooks, so two runs in two threads would
restore each other's: the second to finish would leave the first one's collector
installed for good. Here the hooks are swapped once, while any collection is active,
and each warning goes to the collector of the thread that raised it; a thread with
none shows it as before.
"""

from __future__ import annotations

import threading
import warnings
from contextlib import contextmanager

_lock = threading.Lock()
_local = threading.local()
_active = 0
_outer = None   # (the catch_warnings holding the hooks, the showwarning it replaced)


def _show(message, category, filename, lineno, file=None, line=None):
    note = getattr(_local, "note", None)
    if note is not None:
        note(message, category, filename, lineno, file, line)
    elif _outer is not None:
        _outer[1](message, category, filename, lineno, file, line)


@contextmanager
def collected(note):
    """Within the block, every warning this thread raises (each time, not once per place)
    is passed to note(message, category, filename, lineno, file, line)."""
    global _active, _outer
    with _lock:
        if _active == 0:
            hooks = warnings.catch_warnings()
            hooks.__enter__()
            _outer = (hooks, warnings.showwarning)
            warnings.simplefilter("always")
            warnings.showwarning = _show
        _active += 1
    before = getattr(_local, "note", None)
    _local.note = note
    try:
        yield
    finally:
        _local.note = before
        with _lock:
            _active -= 1
            if _active == 0:
                hooks, _outer = _outer[0], None
                hooks.__exit__(None, None, None)
