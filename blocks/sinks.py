"""Sinks: blocks that record or end a run (Simulink's Sinks library)."""

from __future__ import annotations

from blocksim import Block, Number, Param, Text


class Scope(Block):
    """Records its input in the Result under `name` (default: the block's path)."""

    name = Param(Text(), "", "name in the Result (empty: the block's path)")
    decimation = Param(Number(min=1, integer=True), 1, "record every n-th point")

    def setup(self):
        self.add_input("in")
        self.add_log("in", self.name or None, self.decimation)


class Terminator(Block):
    """Accepts a signal and does nothing with it: caps an unused output."""

    def setup(self):
        self.add_input("in")
