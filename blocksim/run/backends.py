"""The run's loops by mode (RunOptions.mode): "normal" is run/simulate.py's own; another
mode's package adds its loop here (`blocksim.accelerated`, when blocksim is imported), so
the run never imports a stage above it. A loop is registered as a function returning its
class, called at the first run in that mode: its package's heavy imports (numba) wait."""

from __future__ import annotations

from collections.abc import Callable

from ..errors import OptionError, did_you_mean

_LOOPS: dict[str, Callable[[], type]] = {}


def register_loop(mode: str, load: Callable[[], type]) -> None:
    """Run `mode` with the class `load()` returns (a subclass of simulate's `_Run`)."""
    _LOOPS[mode] = load


def loop_class(mode: str) -> type:
    """The class registered for `mode`."""
    if mode not in _LOOPS:
        raise OptionError(f"no loop runs mode '{mode}'." + did_you_mean(mode, list(_LOOPS)),
                          "mode")
    return _LOOPS[mode]()
