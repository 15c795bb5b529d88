"""User-defined functions: blocks from plain Python callables (Level-2 S-functions).

They declare no kernels (block contract point 11): a user's functions are arbitrary
Python, so in the accelerated mode they are called back from the compiled code, at a
cost the run's warning names."""

from __future__ import annotations

import numpy as np

from blocksim import INHERITED, Array, Block, Data, Function, Number, Param, ParameterError, Rate
from blocksim.limits import MAX_PORTS


def _ports(value, what):
    """Port declarations from an int (in1..inN), a list of names or a {name: shape} map."""
    if isinstance(value, bool):
        raise ParameterError(f"SFunction: parameter '{what}' expects a count, a list of names "
                             f"or a mapping of names to shapes, got {value!r}")
    if np.size(value) > MAX_PORTS or (isinstance(value, (int, np.integer)) and value > MAX_PORTS):
        raise ParameterError(f"SFunction: parameter '{what}': more than {MAX_PORTS} ports "
                             "(the limit of ports a block may have)")
    if isinstance(value, (int, np.integer)):
        prefix = "in" if what == "inports" else "out"
        return [(f"{prefix}{i + 1}", None) for i in range(int(value))]
    if isinstance(value, dict):
        return [(str(k), None if v is None else tuple(np.atleast_1d(v).astype(int)) if np.ndim(v)
                 else ((int(v),) if v else ())) for k, v in value.items()]
    if isinstance(value, (list, tuple)):
        return [(str(v), None) for v in value]
    raise ParameterError(f"SFunction: parameter '{what}' expects a count, a list of names or a "
                         f"mapping of names to shapes, got {value!r}")


class SFunction(Block):
    """A block whose callbacks are plain functions of (t, u, x, d): Simulink's S-function.

    output(t, u, x, d) returns the outputs (a tuple when there are several);
    derivative returns dx/dt; update the new discrete state; zero_crossings the
    zero-crossing signals; event(t, u, x, d, fired) the new (x, d). `u` is the tuple of
    inputs in port order. Output shapes default to the first input's (or scalar).
    """

    output = Param(Function(), None, "output(t, u, x, d) -> value or tuple of values")
    derivative = Param(Function(), None, "derivative(t, u, x, d) -> dx/dt")
    update = Param(Function(), None, "update(t, u, x, d) -> new discrete state")
    zero_crossings = Param(Function(), None, "zero_crossings(t, u, x, d) -> signals")
    event = Param(Function(), None, "event(t, u, x, d, fired) -> (x, d)")
    inports = Param(Data(description="count, names or {name: shape}"), 1, "input ports")
    outports = Param(Data(description="count, names or {name: shape}"), 1, "output ports")
    feedthrough = Param(Data(description="true, false or input names"), True,
                        "which inputs the outputs read at the same instant")
    x0 = Param(Array(ndim=1), [], "initial continuous state (empty: none)", unit="any")
    d0 = Param(Array(ndim=1), [], "initial discrete state (empty: none)", unit="any")
    sample_time = Param(Rate(), -1.0, "sample time of the update, [period, offset]", unit="s")
    n_zero_crossings = Param(Number(min=0, integer=True), 0, "number of zero-crossing signals",
                             unit="1")
    directions = Param(Data(description="direction or list"), "either",
                       "zero-crossing directions: rising, falling or either")

    example = {"output": lambda t, u, x, d: u[0]}

    def check(self):
        self._in = _ports(self.inports, "inports")
        self._out = _ports(self.outports, "outports")
        if self._out and self.output is None:
            self.fail("output", "is required when the block has output ports")
        if self.x0.size and self.derivative is None:
            self.fail("derivative", "is required when x0 declares a continuous state")
        if self.n_zero_crossings and self.zero_crossings is None:
            self.fail("zero_crossings", "is required when n_zero_crossings > 0")
        ft = self.feedthrough
        if not isinstance(ft, bool) and not (isinstance(ft, (list, tuple))
                                             and all(isinstance(n, str) for n in ft)):
            self.fail("feedthrough", f"must be true, false or a list of input names, got {ft!r}")

    def setup(self):
        for name, shape in self._in:
            self.add_input(name, shape)
        for name, shape in self._out:
            self.add_output(name, shape, feedthrough=self.feedthrough)
        if self.x0.size:
            self.add_continuous_state(self.x0)
        if self.d0.size:
            self.add_discrete_state(self.d0)
        if self.sample_time != INHERITED:
            self.set_sample_time(self.sample_time)
        if self.n_zero_crossings:
            self.add_zero_crossings(self.n_zero_crossings, self.directions)
        if self.event is None:
            self.event = _no_event

    def has_update(self) -> bool:
        return self.update is not None

    def outputs(self, t, u, x, d):
        return self.output(t, u, x, d)

    def derivatives(self, t, u, x, d):
        return self.derivative(t, u, x, d)


def _no_event(t, u, x, d, fired):
    return None, None


def from_function(fn, inputs: int = 1, shape=None, name: str = "out") -> SFunction:
    """A stateless block computing fn(*inputs) with direct feedthrough."""
    return SFunction(output=lambda t, u, x, d: fn(*u), inports=inputs,
                     outports={name: shape} if shape is not None else [name])
