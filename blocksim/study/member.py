"""One member of a study, run where Dask puts it: load, simulate, measure.

`run_member` never raises for the member's own failure (a bad value, a solver failure,
an error in a block, a metric that cannot be evaluated): it returns a row (rows.py) with
the message, so one member cannot take a study down.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import os
import time
from dataclasses import dataclass, field

from ..errors import BlocksimError
from . import rows


@dataclass(frozen=True)
class MemberTask:
    """What a worker needs for one member; pickled to it."""
    member: str                 # the member's stable id
    source: object              # a diagram file path, or a Diagram
    overrides: dict             # parameter name → value, as `--set` takes them
    metrics: dict               # metric name → expression
    options: dict = field(default_factory=dict)   # simulate() keyword arguments
    trace_path: str | None = None                 # where to save the Result, if kept
    allow_outside: bool = False                   # the file may name files outside its folder


@functools.lru_cache(maxsize=8)
def _parsed(path, mtime_ns, size, allow_outside):
    from ..files.loader import DiagramFile
    return DiagramFile(path, allow_outside=allow_outside)


def build(source, overrides, allow_outside=False):
    """The member's Diagram: a file built with overrides, or a Diagram with blocks rebuilt."""
    if isinstance(source, (str, os.PathLike)):
        stat = os.stat(source)
        return _parsed(os.fspath(source), stat.st_mtime_ns, stat.st_size,
                       allow_outside).build(overrides)
    return with_block_parameters(source, overrides)


def with_block_parameters(diagram, overrides):
    """A copy of a Diagram whose named blocks are rebuilt with new parameter values."""
    if not overrides:
        return diagram
    diagram = copy.deepcopy(diagram)
    for key, value in overrides.items():
        path, dot, pname = key.rpartition(".")
        if not dot:
            raise BlocksimError(f"'{key}': a Diagram object has no diagram parameters; give "
                                f"a block parameter (block.param) or run a diagram file")
        *subs, name = path.split("/")
        container = diagram
        for sub in subs:
            container = container.blocks.get(sub)
            if container is None or not hasattr(container, "graph"):
                raise BlocksimError(f"'{key}': no subsystem '{sub}'")
        block = container.blocks.get(name)
        if block is None or hasattr(block, "graph"):
            raise BlocksimError(f"'{key}': no block '{path}'")
        if pname not in block.parameter_specs():
            raise BlocksimError(f"'{key}': block '{path}' has no parameter '{pname}'")
        values = block.params()
        values[pname] = value
        container.graph.nodes[name]["block"] = type(block)(**values)
    return diagram


def run_member(task: MemberTask) -> dict:
    """Run one member; a row of the study's table (never raises for the member's failure)."""
    from ..run.simulate import simulate
    from .metrics import metrics as make_metrics
    start = time.perf_counter()
    row = rows.new_row(task.member)
    try:
        diagram = build(task.source, task.overrides, task.allow_outside)
        result = simulate(diagram, **task.options)
        if task.trace_path:
            result.save(task.trace_path)
    except BlocksimError as exc:
        # a run that timed out is tried again by a rerun (whose limit may be longer)
        row.update(run="failed", error=str(exc), retry=_timed_out(exc, task))
        partial = getattr(exc, "result", None)    # a failed or timed-out run's rows so far
        if task.trace_path and partial is not None:
            with contextlib.suppress(OSError):    # a courtesy: never hide the member's error
                partial.save(task.trace_path)
    except Exception as exc:  # noqa: BLE001 - one member's bug must not end the study
        row.update(run="failed", error=f"{type(exc).__name__}: {exc}", retry=True)
    else:
        rows.evaluate(row, make_metrics(task.metrics), result)
    row["wall_time"] = time.perf_counter() - start
    return row


def _timed_out(exc, task) -> bool:
    from ..errors import SimulationError
    return (isinstance(exc, SimulationError) and task.options.get("timeout") is not None
            and str(exc).startswith("timed out after"))
