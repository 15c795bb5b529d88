"""ELK's layered layout run from Python: the vendored elk.bundled.js in V8 (mini-racer),
the same script and the same graph (graph.py) as the page, so `blocksim draw` and
`blocksim view` place every block and wire alike.

mini-racer embeds V8 itself (a wheel, no Node needed); one context is made per process
and reused.
"""

from __future__ import annotations

import json
import os
import threading

from ...errors import BlocksimError

HERE = os.path.dirname(os.path.abspath(__file__))
_lock = threading.Lock()
_context = None

# elkjs' FakeWorker defers with setTimeout(f, 0); mini-racer's own timer fails on a zero
# delay, so a microtask stands in (the layout never waits for a real time)
_PRELUDE = ("var window = globalThis; var self = globalThis;"
            "globalThis.setTimeout = function (f) { Promise.resolve().then(f); return 0; };")


def vendor_text(name: str) -> str:
    """A vendored file's text (vendor/VERSIONS names each and its licence)."""
    with open(os.path.join(HERE, "vendor", name), encoding="utf-8") as f:
        return f.read()


def _elk():
    global _context
    if _context is None:
        try:
            from py_mini_racer import MiniRacer
        except ImportError:
            raise BlocksimError("drawing a diagram needs the mini-racer package (V8 for the "
                                "ELK layout): pip install mini-racer") from None
        ctx = MiniRacer()
        ctx.eval(_PRELUDE)
        ctx.eval(vendor_text("elk.bundled.js"))
        ctx.eval("var blocksimElk = new ELK();")
        _context = ctx
    return _context


def layout(graph: dict) -> dict:
    """The ELK graph `graph` with positions: every node's x, y (relative to its parent),
    every edge's sections (points relative to its container)."""
    with _lock:
        ctx = _elk()
        promise = ctx.eval(f"blocksimElk.layout({json.dumps(graph)})"
                           ".then(function (g) { return JSON.stringify(g); })")
        return json.loads(promise.get())
