"""PressureSource: an ideal hydraulic supply (or tank) at constant pressure."""

from __future__ import annotations

from blocksim import CONSTANT, Block, Number, Param


def constant_pressure(t, u, x, d, pressure):
    return pressure


class PressureSource(Block):
    """An ideal pressure source: output `p` = pressure, whatever flow is drawn.

    Feed it to a ServoValve built with pressure_inputs=True (its `ps` or `pr`).
    """

    pressure = Param(Number(), 20.7e6, "the supplied pressure", unit="Pa")

    def setup(self):
        self.add_output("p", (), doc="pressure", unit="Pa")
        self.set_sample_time(CONSTANT)
        self.add_kernel("outputs", constant_pressure, self.pressure)
