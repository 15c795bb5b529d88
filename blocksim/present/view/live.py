"""`blocksim view FILE --serve`: the page, live, from a tornado server on 127.0.0.1 only.

The URL carries a random token; every request without it gets 403. The server reads
one file, the diagram (again at each Run, with the form's values as `--set` overrides:
the same loader and evaluator, so a bad value gets the command line's one-line error),
and writes one, its result `<name>.live.npz` in the current folder. Nothing else on disk
is reachable: the routes are the page, run, stop and poll.

A run advances in chunks of simulated time, each continuing from the last one's
`final_state` (a copy of the run's context, docs/architecture.md), sized to take about
0.1 s of wall time, so the page's polls (every 100 ms) see the traces grow; the solver's
largest step is fixed for the whole run, as one run would have it. Stop ends the run
after the current chunk and keeps the rows so far, saved and marked partial, as Ctrl-C
keeps a partial result.
"""

from __future__ import annotations

import json
import math
import os
import secrets
import threading
import time

import numpy as np

from ...errors import BlocksimError

CHUNK_WALL = 0.1        # s of wall time a chunk aims at


class LiveRun:
    """One run in a thread: rows so far, whether it runs, how it ended."""

    def __init__(self):
        self.lock = threading.Lock()
        self.t: list = []
        self.columns: dict[str, list] = {}
        self.shapes: dict = {}
        self.running = False
        self.stop = threading.Event()
        self.summary = None
        self.error = ""
        self.thread = None

    def start(self, file, overrides, allow_outside, out):
        self.stop.clear()
        with self.lock:
            self.t, self.columns, self.summary, self.error = [], {}, None, ""
            self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True,
                                       args=(file, overrides, allow_outside, out))
        self.thread.start()

    def _run(self, file, overrides, allow_outside, out):
        try:
            self._chunks(file, overrides, allow_outside, out)
        except BlocksimError as exc:
            with self.lock:
                self.error = str(exc)
        finally:
            with self.lock:
                self.running = False

    def _chunks(self, file, overrides, allow_outside, out):
        from ...files.loader import load
        from ...options import RunOptions
        from ...run.result import Result
        from ...run.simulate import simulate
        diagram = load(file, overrides, allow_outside=allow_outside)
        model = diagram.compile()
        options = RunOptions.from_mapping(diagram.simulation)
        t0 = options.t_start or 0.0
        tf = options.t_final if options.t_final is not None else 10.0
        fixed = {}
        if options.max_step is None:
            fixed["max_step"] = (tf - t0) / 50.0        # simulate()'s default for the whole run
        grid = options.output_step
        span = (tf - t0) / 1000.0
        state, parts, t, wall0 = None, [], t0, time.perf_counter()
        while t < tf and not self.stop.is_set():
            end = min(tf, t + span)
            if grid:
                end = min(tf, t0 + max(1, round((end - t0) / grid)) * grid)
            start = time.perf_counter()
            r = simulate(model, options.replace(
                t_start=t, t_final=end, steady_state=None if state else options.steady_state,
                **fixed), initial_state=state)
            took = time.perf_counter() - start
            first = 0 if state is None else 1           # a chunk starts at the last one's end
            parts.append((r, first))
            self._append(r, first)
            state, t = r.final_state, r.t[-1] if len(r.t) else end
            span = min((tf - t0) / 4, max(span * min(4.0, CHUNK_WALL / max(took, 1e-3)), 1e-9))
        stopped = self.stop.is_set() and t < tf
        result = _joined(parts, Result, time.perf_counter() - wall0, stopped, t)
        from ..plotting import signal_metadata
        result.meta.update(file=os.fspath(file), signals=signal_metadata(model))
        result.save(out)
        from .page_data import result_data
        with self.lock:
            self.summary = result_data(result)["summary"]
            self.summary["saved"] = out

    def _append(self, r, first):
        with self.lock:
            self.t += r.t[first:].tolist()
            for name in r.names:
                y = np.asarray(r[name], dtype=float)
                self.shapes[name] = list(y.shape[1:])
                flat = y.reshape(len(y), -1)[first:]
                cols = self.columns.setdefault(name, [[] for _ in range(flat.shape[1])])
                for i, col in enumerate(cols):
                    col += [v if math.isfinite(v) else None for v in flat[:, i].tolist()]

    def rows_since(self, n: int) -> dict:
        with self.lock:
            return {"n": len(self.t), "t": self.t[n:],
                    "signals": {k: {"shape": self.shapes[k], "y": [c[n:] for c in cols]}
                                for k, cols in self.columns.items()},
                    "running": self.running, "summary": self.summary, "error": self.error}


def _joined(parts, Result, wall, stopped, t_end):
    """One Result of the chunks (each later chunk's first row is the last one's end)."""
    first = parts[0][0]
    t = np.concatenate([r.t[k:] for r, k in parts])
    values = np.concatenate([r.values[k:] for r, k in parts])
    stats = dict(parts[-1][0].stats)
    for key in ("steps", "rhs_evaluations", "events"):
        stats[key] = sum(int(r.stats.get(key) or 0) for r, _ in parts)
    stats["event_log"] = [e for r, _ in parts for e in r.stats.get("event_log", [])]
    stats.update(t_start=first.stats.get("t_start"), wall_time=wall)
    meta = dict(parts[-1][0].meta)
    if stopped:
        meta.update(partial=True, error=f"interrupted at t = {t_end:.9g} s")
    return Result(t, values, first.layout, final_state=parts[-1][0].final_state, stats=stats,
                  parameters=first.parameters, meta=meta, aliases=first.aliases)


def check_values(file, values: dict, allow_outside) -> dict:
    """{parameter: the command line's one-line error} of the values that do not load."""
    from ...files.loader import load
    from ...files.overrides import parse_overrides
    errors = {}
    for name, text in values.items():
        try:
            load(file, parse_overrides([f"{name}={text}"]), allow_outside=allow_outside)
        except BlocksimError as exc:
            errors[name] = str(exc)
    return errors


def _text(value) -> str:
    """A parameter's value as `--set` reads it back."""
    a = np.asarray(value) if not isinstance(value, str) else None
    if a is not None and a.dtype.kind in "biuf":
        return json.dumps(a.tolist())
    return str(value)


def make_app(file, overrides, allow_outside=False, token=None, out=None):
    """(tornado Application, token, the LiveRun)."""
    try:
        import tornado.web
    except ImportError:
        raise BlocksimError("blocksim view --serve needs tornado: pip install tornado") from None
    from . import load_inputs
    from .page import page_data, render
    token = token or secrets.token_urlsafe(24)
    diagram, model, _, _ = load_inputs(file, overrides=overrides, allow_outside=allow_outside)
    out = out or f"{diagram.name}.live.npz"
    params = [[k, str(diagram.expressions[k][0]) if k in diagram.expressions else _text(v)]
              for k, v in diagram.parameters.items()]
    base = dict(overrides)
    run = LiveRun()
    page = render(page_data(diagram, model, live={"token": token, "parameters": params,
                                                  "result_file": out}))

    class Handler(tornado.web.RequestHandler):
        def prepare(self):
            given = self.get_query_argument("token", "")
            if not secrets.compare_digest(given.encode(), token.encode()):
                raise tornado.web.HTTPError(403)

        def set_default_headers(self):
            self.set_header("Cache-Control", "no-store")

    class PageHandler(Handler):
        def get(self):
            self.set_header("Content-Type", "text/html; charset=utf-8")
            self.write(page)

    class RunHandler(Handler):
        def post(self):
            try:
                values = {str(k): str(v) for k, v in json.loads(self.request.body or b"{}")
                          .get("set", {}).items()}
            except (ValueError, AttributeError):
                raise tornado.web.HTTPError(400) from None
            errors = check_values(file, values, allow_outside)
            if errors:
                self.write({"ok": False, "errors": errors})
                return
            if run.running:
                self.write({"ok": False, "errors": {"": "a run is going on; Stop it first"}})
                return
            from ...files.overrides import parse_overrides
            chosen = {**base, **parse_overrides([f"{k}={v}" for k, v in values.items()])}
            run.start(file, chosen, allow_outside, out)
            self.write({"ok": True})

    class StopHandler(Handler):
        def post(self):
            run.stop.set()
            self.write({"ok": True})

    class PollHandler(Handler):
        def get(self):
            since = max(0, int(self.get_query_argument("since", "0") or 0))
            self.set_header("Content-Type", "application/json")
            self.write(json.dumps(run.rows_since(since), allow_nan=False))

    app = tornado.web.Application([(r"/", PageHandler), (r"/run", RunHandler),
                                   (r"/stop", StopHandler), (r"/poll", PollHandler)])
    return app, token, run


def serve(file, overrides, port=0, open_browser=False, allow_outside=False):
    """Serve the live page until interrupted; prints its URL."""
    import asyncio

    import tornado.httpserver
    app, token, run = make_app(file, overrides, allow_outside)

    async def main():
        server = tornado.httpserver.HTTPServer(app)
        sockets = tornado.netutil.bind_sockets(port, address="127.0.0.1")
        server.add_sockets(sockets)
        url = f"http://127.0.0.1:{sockets[0].getsockname()[1]}/?token={token}"
        print(url, flush=True)
        if open_browser:
            import webbrowser
            webbrowser.open(url)
        await asyncio.Event().wait()

    import tornado.netutil
    try:
        asyncio.run(main())
    except KeyboardInterrupt:
        run.stop.set()
    return 0
