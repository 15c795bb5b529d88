"""ELK's layered layout run from Python: the vendored elk.bundled.js in V8 (mini-racer),
the same script and the same graph (graph.py) as the page, so `blocksim draw` and
`blocksim view` place every block and wire alike.

mini-racer embeds V8 itself (a wheel, no Node needed); one context is made per process
and reused.
"""

from __future__ import annotations

import atexit
import json
import os
import queue
import threading

from ...errors import BlocksimError

HERE = os.path.dirname(os.path.abspath(__file__))
_lock = threading.Lock()
_worker = None

# elkjs' FakeWorker defers with setTimeout(f, 0); mini-racer's own timer fails on a zero
# delay, so a microtask stands in (the layout never waits for a real time)
_PRELUDE = ("var window = globalThis; var self = globalThis;"
            "globalThis.setTimeout = function (f) { Promise.resolve().then(f); return 0; };")


def vendor_text(name: str) -> str:
    """A vendored file's text (vendor/VERSIONS names each and its licence)."""
    with open(os.path.join(HERE, "vendor", name), encoding="utf-8") as f:
        return f.read()


class _V8:
    """One V8 context and the one thread that makes, uses and closes it: V8 binds a
    context to its thread (closing it from another crashes the process), and a thread of
    our own has no running asyncio loop for mini-racer to adopt (Playwright's, Jupyter's)."""

    def __init__(self):
        self.jobs: queue.Queue = queue.Queue()
        threading.Thread(target=self._serve, name="blocksim-elk", daemon=True).start()
        self.call(self._open)
        atexit.register(self.call, self._close)     # before the interpreter's teardown

    def _serve(self):
        while True:
            fn, box, done = self.jobs.get()
            try:
                box.append((True, fn()))
            except BaseException as exc:            # noqa: BLE001 - handed to the caller
                box.append((False, exc))
            done.set()

    def call(self, fn):
        box, done = [], threading.Event()
        self.jobs.put((fn, box, done))
        done.wait()
        ok, value = box[0]
        if not ok:
            raise value
        return value

    def _open(self):
        try:
            from py_mini_racer import MiniRacer
        except ImportError:
            raise BlocksimError("drawing a diagram needs the mini-racer package (V8 for the "
                                "ELK layout): pip install mini-racer") from None
        self.ctx = MiniRacer()
        self.ctx.eval(_PRELUDE)
        self.ctx.eval(vendor_text("elk.bundled.js"))
        self.ctx.eval("var blocksimElk = new ELK();")

    def _close(self):
        if getattr(self, "ctx", None) is not None:
            self.ctx.close()
            self.ctx = None

    def layout(self, text):
        promise = self.ctx.eval(f"blocksimElk.layout({text})"
                                ".then(function (g) { return JSON.stringify(g); })")
        return promise.get()


def layout(graph: dict) -> dict:
    """The ELK graph `graph` with positions: every node's x, y (relative to its parent),
    every edge's sections (points relative to its container, or the root's with the
    option elk.json.edgeCoords = ROOT)."""
    global _worker
    text = json.dumps(graph)
    with _lock:
        if _worker is None:
            _worker = _V8()
        worker = _worker
    return json.loads(worker.call(lambda: worker.layout(text)))
