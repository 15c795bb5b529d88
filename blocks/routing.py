"""Signal routing (Simulink's Signal Routing library): Mux, Demux, Selector,
Concatenate, RateTransition between sample rates, and Goto/From tags (wireless wires)."""

from __future__ import annotations

import numpy as np

from blocksim import (REQUIRED, Array, Block, Data, Kernel, Number, Param, Rate, ShapeError,
                      Text)
from blocksim.diagram.builders import NAME_PATTERN
from blocksim.limits import MAX_PORTS
from blocksim.diagram.tags import VISIBILITIES

from ._util import (discrete_state, first_input, flat, like_input, require_discrete,
                    shape_error, size_of)


class Mux(Block):
    """out = the inputs in1..inN flattened and joined into one vector."""

    inputs = Param(Number(min=1, max=MAX_PORTS, integer=True), 2, "number of inputs", unit="1")

    def setup(self):
        for i in range(self.inputs):
            self.add_input(f"in{i + 1}")
        self.add_output("out", shape=lambda s: (sum(size_of(v) for v in s.values()),))

    def shape_kernels(self, input_shapes):
        kernel = join_kernel(input_shapes)
        return {} if kernel is None else {"outputs": kernel}

    def outputs(self, t, u, x, d):
        return (join_kernel(tuple(np.shape(v) for v in u)) or Kernel(join_flat))(t, u, x, d)


def join_kernel(input_shapes) -> Kernel | None:
    """The kernel joining inputs of these shapes, flattened, into one vector; None for
    more than six of mixed dimensions (numba cannot index them: Python's join_flat)."""
    if all(s == () for s in input_shapes):
        return Kernel(mux_scalars)      # the common case
    if all(len(s) == 1 for s in input_shapes):
        return Kernel(mux_vectors)
    if len(input_shapes) in JOINS:
        return Kernel(JOINS[len(input_shapes)])
    if len({len(s) for s in input_shapes}) == 1:
        return Kernel(join_flat)
    return None


def mux_scalars(t, u, x, d):
    return np.array(u)


def mux_vectors(t, u, x, d):
    return np.concatenate(u)


# a mix of scalars and arrays: numba unpacks a tuple of mixed types by constant indices
def join_two(t, u, x, d):
    return np.concatenate((flat(u[0]), flat(u[1])))


def join_three(t, u, x, d):
    return np.concatenate((flat(u[0]), flat(u[1]), flat(u[2])))


def join_four(t, u, x, d):
    return np.concatenate((flat(u[0]), flat(u[1]), flat(u[2]), flat(u[3])))


def join_five(t, u, x, d):
    return np.concatenate((join_four(t, u, x, d), flat(u[4])))


def join_six(t, u, x, d):
    return np.concatenate((join_four(t, u, x, d), flat(u[4]), flat(u[5])))


def join_flat(t, u, x, d):
    """Any inputs; compiled, arrays of one type (numba loops over a tuple only then)."""
    n = 0
    for v in u:
        n += flat(v).size
    out, i = np.empty(n), 0
    for v in u:
        part = flat(v)
        out[i:i + part.size] = part
        i += part.size
    return out


JOINS = {2: join_two, 3: join_three, 4: join_four, 5: join_five, 6: join_six}


def concatenate_along(t, u, x, d, axis):
    return np.concatenate(u, axis=axis)


def _split(value):
    if isinstance(value, bool):
        raise ValueError(f"expected a count or a list of sizes, got {value!r}")
    if isinstance(value, (int, np.integer)) and 1 <= value <= MAX_PORTS:
        return int(value)
    if isinstance(value, (int, np.integer)) and value > MAX_PORTS or (
            isinstance(value, (list, tuple)) and len(value) > MAX_PORTS):
        raise ValueError(f"more than {MAX_PORTS} parts (the limit of ports a block may have)")
    if isinstance(value, (list, tuple)) and value and all(
            isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n >= 1
            for n in value):
        return [int(n) for n in value]
    raise ValueError(f"expected a count >= 1 or a list of sizes >= 1, got {value!r}")


def select_element(t, u, x, d, index):
    v = u[0]
    if isinstance(v, float):   # a scalar input (its element 0)
        return float(v)
    return float(v.flat[index])   # (compiled: no flattened copy, a tenth of a µs a call)


def select_elements(t, u, x, d, indices):
    return flat(u[0])[indices]


def select_slice(t, u, x, d, start, stop):
    return flat(u[0])[start:stop].copy()


class Demux(Block):
    """Splits a vector into out1..outN: equal parts (a count) or given sizes (a list).

    A part of size 1 is a scalar."""

    split = Param(Data(check=_split, description="count or list of sizes"), 2,
                  "number of equal parts, or the size of each part")

    def setup(self):
        self.add_input("in")
        if isinstance(self.split, int):   # the parts wait for the input's shape: shape_kernels
            for i in range(self.split):
                self.add_output(f"out{i + 1}", shape=self._part(i))
            return
        for i, calc in enumerate(self._part_kernels(self.split)):   # each port its own kernel
            self.add_output(f"out{i + 1}", shape=self._part(i), calc=calc)

    @staticmethod
    def _part_kernels(sizes):
        kernels, start = [], 0
        for m in sizes:
            kernels.append(Kernel(select_element, start) if m == 1
                           else Kernel(select_slice, start, start + m))
            start += m
        return kernels

    def shape_kernels(self, input_shapes):
        if not isinstance(self.split, int):
            return {}
        kernels = self._part_kernels(self._sizes(size_of(input_shapes[0])))
        return {f"out{i + 1}": k for i, k in enumerate(kernels)}

    def _sizes(self, n):
        if isinstance(self.split, int):
            if n % self.split:
                raise shape_error(self, f"an input of {n} elements does not split into "
                                        f"{self.split} equal parts")
            return [n // self.split] * self.split
        if sum(self.split) != n:
            raise shape_error(self, f"parts {self.split} add up to {sum(self.split)}, the "
                                    f"input has {n} elements")
        return self.split

    def _part(self, i):
        def shape(shapes):
            m = self._sizes(size_of(shapes["in"]))[i]
            return () if m == 1 else (m,)
        return shape

    def outputs(self, t, u, x, d):
        """Every part (for callers outside the generated code, which calls the kernels)."""
        parts = [k(t, u, x, d) for k in self._part_kernels(self._sizes(np.size(u[0])))]
        return tuple(parts) if len(parts) > 1 else parts[0]


class Selector(Block):
    """out = elements of the (flattened) input at `indices` (0-based, row-major).

    A scalar index gives a scalar output, a vector of indices a vector."""

    indices = Param(Array(), 0, "0-based indices into the flattened input", unit="1")

    def check(self):
        if np.any(self.indices < 0) or np.any(self.indices != np.round(self.indices)):
            self.fail("indices", f"must be integers >= 0, got {self.indices.tolist()}")
        if self.indices.ndim > 1:
            self.fail("indices", f"must be a number or a vector, got shape {self.indices.shape}")
        self._idx = self.indices.astype(int)

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape=self._out_shape)
        if self._idx.ndim == 0:
            self.add_kernel("outputs", select_element, int(self._idx))
        else:
            self.add_kernel("outputs", select_elements, self._idx.astype(np.int64))

    def _out_shape(self, shapes):
        n = size_of(shapes["in"])
        if self._idx.size and self._idx.max() >= n:
            raise shape_error(self, f"index {int(self._idx.max())} is out of range for an input "
                                    f"of {n} elements")
        return self._idx.shape


class Concatenate(Block):
    """out = in1..inN joined along `axis` (scalars count as 1-element vectors)."""

    inputs = Param(Number(min=1, max=MAX_PORTS, integer=True), 2, "number of inputs", unit="1")
    axis = Param(Number(min=0, integer=True), 0, "axis to join along", unit="1")

    def setup(self):
        for i in range(self.inputs):
            self.add_input(f"in{i + 1}")
        self.add_output("out", shape=self._out_shape)

    def _out_shape(self, shapes):
        try:
            return np.concatenate([np.atleast_1d(np.zeros(s)) for s in shapes.values()],
                                  axis=self.axis).shape
        except (ValueError, np.exceptions.AxisError):
            raise shape_error(self, f"inputs of shapes {list(shapes.values())} cannot be "
                                    f"joined along axis {self.axis}") from None

    def shape_kernels(self, input_shapes):
        if all(len(s) <= 1 for s in input_shapes):   # (scalars count as vectors: axis 0)
            kernel = join_kernel(input_shapes)
            return {} if kernel is None else {"outputs": kernel}
        return {"outputs": Kernel(concatenate_along, int(self.axis))}   # one ndim >= 2

    def outputs(self, t, u, x, d):
        kernel = self.shape_kernels(tuple(np.shape(v) for v in u)).get("outputs")
        return (kernel or Kernel(join_flat))(t, u, x, d)


class RateTransition(Block):
    """Moves a signal to the rate `sample_time`, deterministically.

    'hold': at each output hit, the input's current value (from a slower rate: its
    latest sample held; from a faster or continuous one: a sample of it); direct
    feedthrough. 'delay': the input as it was at the previous output hit (x0 at the
    first): a unit delay at the output rate, which breaks algebraic loops."""

    sample_time = Param(Rate(), 0.1, "output sample period, or [period, offset]", unit="s")
    mode = Param(Text(("hold", "delay")), "hold", "transfer: hold (feedthrough) or delay")
    x0 = Param(Array(), 0.0, "initial output in 'delay' mode", unit="in")

    def check(self):
        require_discrete(self)

    def setup(self):
        self.add_input("in")
        shape = None if self.x0.ndim == 0 else self.x0.shape
        if self.mode == "hold":
            self.add_output("out", shape="in")
            self.add_kernel("outputs", first_input)
        else:
            self.add_discrete_state(self.x0, shape=shape or "in")
            self.add_output("out", shape=shape or like_input(), feedthrough=False)
            self.add_kernel("outputs", discrete_state)
            self.add_kernel("update", first_input)
        self.set_sample_time(self.sample_time)


def _check_tag(block):
    if not NAME_PATTERN.match(block.tag):
        block.fail("tag", f"must be a name (letters, digits and '_', starting with a letter "
                          f"or '_'), got {block.tag!r}")


def _resolved_at_flatten(shapes):
    """A From's shape is its Goto's input's: flattening replaces the pair by a wire, so
    this rule is never evaluated."""
    raise ShapeError("a From block is replaced by a wire when the diagram is flattened")


class Goto(Block):
    """Sends its input, without a wire, to the From blocks of the same `tag`.

    visibility, as Simulink's tag visibility: 'local' (the default) — Froms in the same
    subsystem; 'scoped' — also in every subsystem inside it; 'global' — anywhere in the
    diagram. At compile each From/Goto pair becomes an ordinary wire, so tags cost
    nothing at run time (see blocksim/diagram/tags.py)."""

    tag = Param(Text(), REQUIRED, "the tag the From blocks name")
    visibility = Param(Text(VISIBILITIES), "local", "where Froms see the tag: local, scoped "
                       "or global")

    example = {"tag": "speed"}

    def check(self):
        _check_tag(self)

    def setup(self):
        self.add_input("in", doc="the signal sent under the tag")

    @property
    def goto_tag(self) -> str:
        return self.tag

    @property
    def tag_visibility(self) -> str:
        return self.visibility


class From(Block):
    """Gives the signal of the Goto with the same `tag`, as if wired to it.

    Its output has the shape and the rate of the Goto's input; its name ('f.out') stays
    a name of that signal in results. A From sees the Goto of its tag in its own
    subsystem, else the nearest 'scoped' one around it, else a 'global' one."""

    tag = Param(Text(), REQUIRED, "the tag of the Goto to read")

    example = {"tag": "speed"}

    def check(self):
        _check_tag(self)

    def setup(self):
        self.add_output("out", shape=_resolved_at_flatten, doc="the Goto's input signal "
                        "(its shape and rate)")

    @property
    def from_tag(self) -> str:
        return self.tag
