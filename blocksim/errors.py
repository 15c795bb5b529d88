"""blocksim's error types: every error says where (file, block, port, time) and what.

All derive from `BlocksimError`, so a caller can catch everything blocksim raises on
bad input with one clause; nothing from numpy, scipy or yaml escapes unexplained.
"""

from __future__ import annotations

import difflib


class BlocksimError(Exception):
    """Base of every error blocksim raises on bad input or a failed run."""


class ParameterError(BlocksimError, ValueError):
    """A block parameter has the wrong type or value."""


class DiagramError(BlocksimError):
    """The diagram is wired wrongly: unknown block or port, doubly driven input, ..."""


class DiagramFileError(BlocksimError):
    """An error in a diagram file; `file` and `line` (1-based, or None) say where."""

    def __init__(self, message: str, file: str | None = None, line: int | None = None):
        self.file, self.line, self.reason = file, line, message
        where = f"{file}:{line}: " if file and line else (f"{file}: " if file else "")
        super().__init__(where + message)


class ShapeError(DiagramError):
    """Two connected ports disagree on the shape of their signal."""


class AlgebraicLoopError(DiagramError):
    """A loop of direct-feedthrough ports; `loops` lists each loop's block names."""

    def __init__(self, message: str, loops: list[list[str]]):
        super().__init__(message)
        self.loops = loops


class SampleTimeError(DiagramError):
    """Sample times that cannot be scheduled together."""


class ExpressionError(BlocksimError, ValueError):
    """An expression uses something the restricted evaluator does not allow."""


class ExpressionLimit(ExpressionError):
    """An expression asks for more work or memory than the limits allow (blocksim/limits.py)."""


class SimulationError(BlocksimError):
    """A run failed. Carries where and when, and the partial `Result` computed so far."""

    def __init__(self, message: str, *, time: float | None = None, block: str | None = None,
                 state=None, result=None):
        super().__init__(message)
        self.time = time
        self.block = block
        self.state = state
        self.result = result


class EventStormError(SimulationError):
    """Too many zero-crossing events at (almost) the same time: a Zeno run."""


class OutputError(BlocksimError, OSError):
    """A file cannot be written: a bad name or format, a missing or unwritable folder, a
    full disk. An OSError too, for callers that catch those."""


class BlocksimWarning(UserWarning):
    """A concise warning of blocksim's own, e.g. numpy's warnings during a run, summarised."""


class OptionError(BlocksimError, ValueError):
    """A run option is unknown or impossible; `option` names it, `in_file` is the message
    as a file's `simulation:` section reports it."""

    def __init__(self, message: str, option: str | None = None, in_file: str | None = None):
        super().__init__(message)
        self.option = option
        self.in_file = in_file or message


class LinearizationError(BlocksimError):
    """A diagram cannot be linearised at the point asked: names the block or signal."""


class StopSimulation(Exception):
    """Raised by a block (e.g. Stop) to end a run cleanly at the current major step."""

    def __init__(self, reason: str = ""):
        super().__init__(reason)
        self.reason = reason


class AssertionFailure(SimulationError):
    """A block's run-time assertion was violated."""


def did_you_mean(name: str, candidates) -> str:
    """' Did you mean 'x'?' for the nearest candidate names, or a list of valid names."""
    candidates = sorted(str(c) for c in candidates)
    close = difflib.get_close_matches(str(name), candidates, n=3, cutoff=0.5)
    if close:
        def score(c):
            return difflib.SequenceMatcher(None, str(name), c).ratio()
        best = score(close[0])
        close = [c for c in close if score(c) >= best - 0.05]
        return " Did you mean " + " or ".join(repr(c) for c in close) + "?"
    if not candidates:
        return ""
    shown = ", ".join(repr(c) for c in candidates[:12])
    more = " ..." if len(candidates) > 12 else ""
    return f" Valid names: {shown}{more}."
