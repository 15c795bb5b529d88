"""Sinks: blocks that record a signal, cap it, or end the run (Simulink's Sinks library)."""

from __future__ import annotations

import numpy as np

from blocksim import AssertionFailure, Block, Flag, Number, Param, StopSimulation, Text


def magnitude(t, u, x, d):
    """|in|, flat: the zero-crossing signal of Stop and Assertion (kernel, point 11)."""
    return np.abs(np.asarray(u[0], dtype=np.float64).ravel())


class Scope(Block):
    """Records its input in the Result under `name` (default: the block's path)."""

    name = Param(Text(), "", "name in the Result (empty: the block's path)")
    decimation = Param(Number(min=1, integer=True), 1, "record every n-th point", unit="1")

    def check(self):
        if not self.name.isprintable():
            self.fail("name", f"must be printable text without line breaks or other control "
                              f"characters, got {self.name!r}")

    def setup(self):
        self.add_input("in")
        self.add_log("in", self.name or None, self.decimation)


class ToWorkspace(Scope):
    """Logs its input into the Result under `name`, every `decimation`-th point.

    Simulink's To Workspace: `result[name]` is the logged array and
    `result.time_of(name)` its times."""


class Terminator(Block):
    """Accepts a signal and does nothing with it: caps an unused output."""

    def setup(self):
        self.add_input("in")


class Stop(Block):
    """Ends the run (cleanly, with its result) when its input becomes nonzero.

    The instant is located by a zero crossing of |in|, so a 0/1 condition computed from
    continuous signals stops the run where it switches."""

    detect_crossings = Param(Flag(), True, "locate the instant by a zero crossing")

    def setup(self):
        self.add_input("in")
        if self.detect_crossings:
            self.add_zero_crossings("in", "rising")
            self.add_kernel("zero_crossings", magnitude)

    def update(self, t, u, x, d):
        if np.any(u[0] != 0):
            raise StopSimulation(f"Stop block: input nonzero at t = {t:.9g} s")


class Assertion(Block):
    """Fails the run with `message` when its input (a condition) becomes zero.

    Raises blocksim.AssertionFailure, which carries the time and the partial result;
    the instant is located by a zero crossing of |in|."""

    message = Param(Text(), "assertion failed", "text of the failure")
    enabled = Param(Flag(), True, "check the condition (false: ignore it)")
    detect_crossings = Param(Flag(), True, "locate the instant by a zero crossing")

    def setup(self):
        self.add_input("in", doc="the condition: nonzero while it holds")
        if self.enabled and self.detect_crossings:
            self.add_zero_crossings("in", "falling")
            self.add_kernel("zero_crossings", magnitude)

    def has_update(self):
        return self.enabled

    def update(self, t, u, x, d):
        if np.any(u[0] == 0):
            raise AssertionFailure(f"Assertion: {self.message} (condition is zero at "
                                   f"t = {t:.9g} s)", time=float(t))
