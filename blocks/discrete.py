"""Discrete-time blocks (Simulink's Discrete library)."""

from __future__ import annotations

from blocksim import Array, Block, Param, Rate


class UnitDelay(Block):
    """out[n] = in[n−1]: holds its input for one sample period."""

    x0 = Param(Array(), 0.0, "initial output (broadcast to the input's shape)", unit="in")
    sample_time = Param(Rate(), 1.0, "sample period, or [period, offset]", unit="s")

    def check(self):
        if not self.sample_time.is_discrete:
            self.fail("sample_time", f"must be a discrete period > 0, got {self.sample_time}")

    def setup(self):
        self.add_input("in")
        shape = None if self.x0.ndim == 0 else self.x0.shape
        self.add_discrete_state(self.x0, shape=shape or "in")
        self.add_output("out", shape=shape or "in", feedthrough=False)
        self.set_sample_time(self.sample_time)

    def outputs(self, t, u, x, d):
        return d

    def update(self, t, u, x, d):
        return u[0]


class ZeroOrderHold(Block):
    """Samples its input at each sample hit and holds it until the next."""

    sample_time = Param(Rate(), 1.0, "sample period, or [period, offset]", unit="s")

    def check(self):
        if not self.sample_time.is_discrete:
            self.fail("sample_time", f"must be a discrete period > 0, got {self.sample_time}")

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape="in")
        self.set_sample_time(self.sample_time)

    def outputs(self, t, u, x, d):
        return u[0]
