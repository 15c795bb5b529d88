"""Sources: blocks without inputs that generate signals (Simulink's Sources library).

Sources whose output jumps or kinks at known instants (Step, Ramp, PulseGenerator,
SignalGenerator square/sawtooth, FromTable) keep the current piece ("segment") as a
mode and schedule each edge as a time event: the loop lands on it exactly, like a
sample hit, and the new segment starts there, so within a step the output keeps the
form it started with, as Simulink's modes do — integrals of these signals are exact,
not smeared over the step that contains the edge — and a sample hit at an edge sees
the new value.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from blocksim import CONSTANT, Array, Block, FilePath, Flag, Number, Param, Rate, Text
from blocksim.files.file_refs import FileRefused, read_text

from . import _tables as tables
from ._util import UNSET, broadcast_params, require_discrete, scalar_or_array

NO_EDGE = math.inf


# ---- kernels (block contract point 11) ---------------------------------------------------

def constant_out(t, u, x, d, value):
    return value


def clock_out(t, u, x, d):
    return t


def sine_scalar(t, u, x, d, a, w, p, b):
    return b + a * math.sin(w * t + p)


def sine_array(t, u, x, d, a, w, p, b):
    return b + a * np.sin(w * t + p)


def chirp_scalar(t, u, x, d, a, w0, c):
    return a * math.sin(w0 * t + c * t * t)


def chirp_array(t, u, x, d, a, w0, c):
    return a * np.sin(w0 * t + c * t * t)


def edge_modes(t, u, x, d, m, at):
    """The segment of a source with one edge at `at` (s): 0 before, 1 from it on."""
    return 1.0 if t >= at else 0.0


def _held_segment(t, m, at):
    """The held segment, or the one at t before the modes are first decided."""
    if m == UNSET:
        return 1.0 if t >= at else 0.0
    return m


def step_out(t, u, x, d, m, at, before, after):
    return after if _held_segment(t, m, at) > 0.5 else before


def ramp_out(t, u, x, d, m, at, slope, y0):
    if _held_segment(t, m, at) > 0.5:
        return y0 + slope * (t - at)
    return y0


def pulse_edge(k, delay, period, width):
    """The time (s) segment k of a pulse train ends: even segments are off, odd on."""
    n, r = divmod(k, 2)
    return delay + n * period + (width if r else 0.0)


def pulse_segment(t, delay, period, width):
    if t < delay:
        return 0
    n = math.floor((t - delay) / period)
    while pulse_edge(2 * n, delay, period, width) > t:   # correct the division's rounding
        n -= 1
    while pulse_edge(2 * n + 2, delay, period, width) <= t:
        n += 1
    return 2 * n + (2 if t >= pulse_edge(2 * n + 1, delay, period, width) else 1)


def pulse_modes(t, u, x, d, m, delay, period, width):
    return float(pulse_segment(t, delay, period, width))


def pulse_out(t, u, x, d, m, delay, period, width, on, off):
    k = pulse_segment(t, delay, period, width) if m == UNSET else int(m)
    return on if k % 2 else off


def wave_segment(t, piece):
    """The piece (a half period of a square wave, a period of a sawtooth) t is in."""
    k = math.floor(t / piece)
    while k * piece > t:
        k -= 1
    while (k + 1) * piece <= t:
        k += 1
    return k


def wave_modes(t, u, x, d, m, piece):
    return float(wave_segment(t, piece))


def square_out(t, u, x, d, m, piece, a):
    k = wave_segment(t, piece) if m == UNSET else int(m)
    return a if k % 2 == 0 else -a


def sawtooth_out(t, u, x, d, m, piece, a):
    k = wave_segment(t, piece) if m == UNSET else int(m)
    return a * (2.0 * (t - k * piece) / piece - 1.0)


def wave_sine(t, u, x, d, a, w):
    if isinstance(a, float):
        return a * math.sin(w * t)
    return a * np.sin(w * t)


class Constant(Block):
    """A constant value, computed once (sample time constant)."""

    value = Param(Array(), 1.0, "the output value", unit="any")

    def setup(self):
        self._value = scalar_or_array(self.value)
        self.add_output("out", shape=self.value.shape, doc="the constant")
        self.set_sample_time(CONSTANT)
        self.add_kernel("outputs", constant_out, self._value)


class Clock(Block):
    """The simulation time t (s)."""

    def setup(self):
        self.add_output("out", shape=(), doc="time", unit="s")
        self.add_kernel("outputs", clock_out)


class _Segmented(Block):
    """Base of time-driven sources made of pieces: segment k runs up to edge(k).

    Subclasses define segment(t) (non-decreasing; consistent with edge: t >= edge(k)
    implies segment(t) > k), edge(k) (NO_EDGE when none follows), and kernels for the
    outputs and modes, and call `_declare_segments()` in setup (the outputs kernel then
    takes the segment as its mode m)."""

    def _declare_segments(self):
        self.add_modes(UNSET)
        self.add_time_events()

    def outputs(self, t, u, x, d, m=None):
        """The outputs kernel's value (the engine calls the kernel itself; linearisation
        and loop solving call this, with the segment undecided when m is not given)."""
        if self.has_modes():
            return self.kernels["outputs"](t, u, x, d, UNSET if m is None else m)
        return self.kernels["outputs"](t, u, x, d)

    def modes(self, t, u, x, d, m):
        return float(self.segment(t))

    def next_time_event(self, t):
        return self.edge(self.segment(t))


class Step(_Segmented):
    """A step from `initial` to `final` at `step_time`, scheduled as a time event."""

    step_time = Param(Number(), 1.0, "time of the step", unit="s")
    initial = Param(Array(), 0.0, "output before the step", unit="any")
    final = Param(Array(), 1.0, "output from the step on", unit="any")

    def check(self):
        if self.initial.shape != self.final.shape:
            self.fail("final", f"must have the shape of 'initial' {self.initial.shape}, "
                               f"got {self.final.shape}")

    def setup(self):
        self._values = (scalar_or_array(self.initial), scalar_or_array(self.final))
        self.add_output("out", shape=self.initial.shape)
        self._declare_segments()
        self.add_kernel("modes", edge_modes, float(self.step_time))
        self.add_kernel("outputs", step_out, float(self.step_time), *self._values)

    def segment(self, t):
        return 1 if t >= self.step_time else 0

    def edge(self, k):
        return self.step_time if k == 0 else NO_EDGE


class Ramp(_Segmented):
    """initial_output until start_time, then rising at `slope`: y = y0 + slope·(t − t0)."""

    slope = Param(Array(), 1.0, "rate of change after the start", unit="any/s")
    start_time = Param(Number(), 0.0, "time the ramp starts", unit="s")
    initial_output = Param(Array(), 0.0, "output before the start", unit="any")

    def setup(self):
        shape = broadcast_params(self, ["slope", "initial_output"])
        self._k = scalar_or_array(np.broadcast_to(self.slope, shape))
        self._y0 = scalar_or_array(np.broadcast_to(self.initial_output, shape))
        self.add_output("out", shape=shape)
        self._declare_segments()
        self.add_kernel("modes", edge_modes, float(self.start_time))
        self.add_kernel("outputs", ramp_out, float(self.start_time), self._k, self._y0)

    def segment(self, t):
        return 1 if t >= self.start_time else 0

    def edge(self, k):
        return self.start_time if k == 0 else NO_EDGE


class Sine(Block):
    """bias + amplitude·sin(frequency·t + phase)."""

    amplitude = Param(Array(), 1.0, "amplitude", unit="any")
    frequency = Param(Array(), 1.0, "angular frequency", unit="rad/s")
    phase = Param(Array(), 0.0, "phase", unit="rad")
    bias = Param(Array(), 0.0, "offset added to the sine", unit="any")

    def check(self):
        self._shape = broadcast_params(self, ["amplitude", "frequency", "phase", "bias"])

    def setup(self):
        self._a, self._w = scalar_or_array(self.amplitude), scalar_or_array(self.frequency)
        self._p, self._b = scalar_or_array(self.phase), scalar_or_array(self.bias)
        self._scalar = self._shape == ()
        self.add_output("out", shape=self._shape)
        self.add_kernel("outputs", sine_scalar if self._scalar else sine_array,
                        self._a, self._w, self._p, self._b)


class PulseGenerator(_Segmented):
    """A rectangular pulse train: `amplitude` for pulse_width % of each period, else 0.

    The first pulse starts at phase_delay; each edge is scheduled as a time event."""

    amplitude = Param(Array(), 1.0, "pulse height", unit="any")
    period = Param(Number(min=0, min_exclusive=True), 1.0, "pulse period", unit="s")
    pulse_width = Param(Number(min=0, min_exclusive=True), 50.0,
                        "pulse width, in percent of the period (0 < width < 100)", unit="%")
    phase_delay = Param(Number(), 0.0, "time the first pulse starts", unit="s")

    def check(self):
        if self.pulse_width >= 100:
            self.fail("pulse_width", f"must be < 100 (percent of the period), got "
                                     f"{self.pulse_width}")

    def setup(self):
        self._on = scalar_or_array(self.amplitude)
        self._off = scalar_or_array(np.zeros_like(self.amplitude))
        self._width = self.period * self.pulse_width / 100.0
        self.add_output("out", shape=self.amplitude.shape)
        self._declare_segments()
        self._timing = (float(self.phase_delay), float(self.period), float(self._width))
        self.add_kernel("modes", pulse_modes, *self._timing)
        self.add_kernel("outputs", pulse_out, *self._timing, self._on, self._off)

    def edge(self, k):
        return pulse_edge(k, *self._timing)

    def segment(self, t):
        return pulse_segment(t, *self._timing)


class SignalGenerator(_Segmented):
    """A sine, square or sawtooth wave of `amplitude` and angular `frequency`.

    square: +amplitude for the first half of each period 2π/frequency, −amplitude for
    the second; sawtooth: rises from −amplitude to +amplitude over each period. Their
    jumps are scheduled as time events."""

    waveform = Param(Text(("sine", "square", "sawtooth")), "sine", "the wave form")
    amplitude = Param(Array(), 1.0, "amplitude", unit="any")
    frequency = Param(Number(min=0, min_exclusive=True), 1.0, "angular frequency",
                      unit="rad/s")

    def setup(self):
        self._a = scalar_or_array(self.amplitude)
        self._period = 2 * math.pi / self.frequency
        # square: segments are half periods; sawtooth: whole periods
        self._piece = self._period / 2 if self.waveform == "square" else self._period
        self.add_output("out", shape=self.amplitude.shape)
        if self.waveform == "sine":
            self.add_kernel("outputs", wave_sine, self._a, float(self.frequency))
            return
        self._declare_segments()
        self.add_kernel("modes", wave_modes, float(self._piece))
        self.add_kernel("outputs", square_out if self.waveform == "square" else sawtooth_out,
                        float(self._piece), self._a)

    def edge(self, k):
        return (k + 1) * self._piece

    def segment(self, t):
        return wave_segment(t, self._piece)


class Chirp(Block):
    """A linear frequency sweep: amplitude·sin(ω0·t + (ω1 − ω0)·t²/(2·T)).

    The angular frequency starts at initial_frequency and reaches target_frequency at
    target_time (it keeps changing at the same rate afterwards)."""

    amplitude = Param(Array(), 1.0, "amplitude", unit="any")
    initial_frequency = Param(Number(min=0), 0.1, "angular frequency at t = 0", unit="rad/s")
    target_frequency = Param(Number(min=0), 1.0, "angular frequency at target_time",
                             unit="rad/s")
    target_time = Param(Number(min=0, min_exclusive=True), 100.0,
                        "time the target frequency is reached", unit="s")

    def setup(self):
        self._a = scalar_or_array(self.amplitude)
        self._w0 = self.initial_frequency
        self._c = (self.target_frequency - self.initial_frequency) / (2 * self.target_time)
        self.add_output("out", shape=self.amplitude.shape)
        self.add_kernel("outputs", chirp_scalar if np.ndim(self._a) == 0 else chirp_array,
                        self._a, float(self._w0), float(self._c))


def noise_scalar(t, u, x, d):
    """The sample the work state holds (see WhiteNoise): before t = d[1] the start's."""
    return d[3] if t > d[1] else d[2]


def noise_array(t, u, x, d, shape):
    size = (d.size - 2) // 2
    start = 2 + size if t > d[1] else 2
    return d[start:start + size].copy().reshape(shape)


class WhiteNoise(Block):
    """Band-limited white noise: a normal sample of variance power/sample_time per hit.

    Simulink's Band-Limited White Noise: `power` is the height of the noise's power
    spectral density. Sample n (the hit index, t = n·Ts + offset) is drawn from a
    generator seeded with (seed, n), so a run is reproducible, a continued run gives
    the same samples as an uninterrupted one, and the index is the only memory.

    The samples are drawn in Python, at the start and in `update` at each hit, into the
    work state (n, t_start, the start's sample, sample n): the output is a kernel that
    reads it (sample n from the first hit on; the start's before it, as hit index
    round((t − offset)/Ts) gives it)."""

    power = Param(Array(), 0.1, "noise power (height of the PSD)", unit="any²·s")
    sample_time = Param(Rate(), 0.1, "sample period, or [period, offset]", unit="s")
    seed = Param(Number(min=0, integer=True), 23341, "seed of the generator", unit="1")

    def check(self):
        require_discrete(self)
        if np.any(self.power < 0):
            self.fail("power", f"must be >= 0, got {self.power.tolist()}")

    def setup(self):
        self._std = scalar_or_array(np.sqrt(self.power / self.sample_time.period))
        self._shape = self.power.shape
        self._size = int(self.power.size)
        self.add_output("out", shape=self._shape, feedthrough=False)
        self.add_discrete_state(self._state(0, 0.0, 0, 0))   # a start at hit 0
        self.set_sample_time(self.sample_time)
        if self._shape == ():
            self.add_kernel("outputs", noise_scalar)
        else:
            self.add_kernel("outputs", noise_array, tuple(int(n) for n in self._shape))

    def sample(self, n: int):
        """Sample n of the sequence (seed, n) → N(0, power/Ts)."""
        key = 2 * n if n >= 0 else -2 * n - 1
        rng = np.random.default_rng([self.seed, key])
        if self._shape == ():
            return self._std * float(rng.standard_normal())
        return self._std * rng.standard_normal(self._shape)

    def _state(self, n, t_start, n_start, n_sample, start=None):
        """The work state (n, t_start, sample n_start (or `start`), sample n_sample): the
        output is sample n_sample after t_start, and update draws sample n + 1."""
        first = self.sample(n_start) if start is None else start
        return np.concatenate([[float(n), t_start], np.ravel(first),
                               np.ravel(self.sample(n_sample))])

    def initial_conditions(self, t, u, x, d):
        """The samples at the start t: hit index round((t − offset)/Ts) there, the next
        hit's (at or after t) from that hit on."""
        rate = self.sample_time
        here, first = round(rate.hit_index(t)), rate.next_index(t)
        if here == first == 0:
            return None, None        # as declared
        return None, self._state(first, t, here, first)

    def update(self, t, u, x, d):
        n = int(d[0]) + 1
        return self._state(n, d[1], 0, n, start=d[2:2 + self._size])


class FromTable(_Segmented):
    """Replays a signal given as samples: time/value arrays or a CSV file (From Workspace).

    values has one row per time (a 1-D `values` gives a scalar signal). A CSV file
    has the time (s) in its first column and the signal in the others; a header line
    and '#' comments are skipped. With after_end 'hold' the first value is held before
    time[0] and the last after the last time; with 'extrapolate' (linear) the first and
    last segments are extrapolated on either side. With
    locate_breakpoints each sample time is a scheduled time event (the solver steps to it and
    the zero-order jumps are exact); turn it off for long, dense tables."""

    time = Param(Array(ndim=1), [], "sample times, strictly increasing", unit="s")
    values = Param(Array(), [], "samples: one row per time", unit="any")
    file = Param(FilePath(), "", "CSV file to read instead of time/values (relative to the "
                                 "diagram file when loaded from one)")
    interpolation = Param(Text(("linear", "zero_order")), "linear",
                          "between samples: linear, or hold the last sample")
    after_end = Param(Text(("hold", "extrapolate")), "hold",
                      "after the last time: hold the last value or extrapolate")
    locate_breakpoints = Param(Flag(), True, "schedule each sample time as a time event")

    example = {"time": [0.0, 1.0, 2.0], "values": [0.0, 1.0, 0.5]}

    def check(self):
        if self.file:
            if self.time.size or self.values.size:
                self.fail("file", "replaces 'time' and 'values'; give one or the other")
            self._t, self._v = self._read_csv(self.file)
        else:
            if self.time.size == 0:
                self.fail("time", "needs at least one sample time (or give 'file')")
            self._t, self._v = self.time, self.values
            if self._v.ndim == 0 or self._v.shape[0] != self._t.size:
                self.fail("values", f"must have one row per time ({self._t.size}), got shape "
                                    f"{self._v.shape}")
        if np.any(np.diff(self._t) <= 0):
            self.fail("time", "must be strictly increasing")

    def _read_csv(self, path):
        """Rows of numbers; the file's content is never quoted (it may be any file)."""
        try:
            # a regular file of bounded size only: not a FIFO, a device or a folder
            text = read_text(path)
        except FileRefused as exc:
            self.fail("file", f"{path!r}: {exc}")
        except UnicodeDecodeError:
            self.fail("file", f"{path!r}: not a text file (UTF-8)")
        except OSError as exc:
            self.fail("file", f"cannot be read: {exc.strerror or type(exc).__name__}: {path!r}")
        lines = [(n, ln) for n, ln in enumerate(text.splitlines(), 1)
                 if ln.strip() and not ln.lstrip().startswith("#")]
        try:
            float(lines[0][1].split(",")[0])
        except (ValueError, IndexError):
            lines = lines[1:]            # a header line
        rows = []
        for lineno, line in lines:
            fields = line.split(",")
            for col, field in enumerate(fields, 1):
                try:
                    float(field)
                except ValueError:
                    self.fail("file", f"{path!r}, line {lineno}: column {col} is not a number")
            rows.append([float(c) for c in fields])
            if len(rows[-1]) != len(rows[0]):
                self.fail("file", f"{path!r}, line {lineno}: {len(rows[-1])} values, but the "
                                  f"first data row has {len(rows[0])}")
        data = np.array(rows, dtype=float).reshape(len(rows), -1)
        if data.shape[0] == 0 or data.shape[1] < 2:
            self.fail("file", f"{path!r}: needs rows of 'time, value[, value ...]', got "
                              f"shape {data.shape}")
        if not np.all(np.isfinite(data)):
            self.fail("file", f"{path!r}: contains non-finite numbers")
        values = data[:, 1] if data.shape[1] == 2 else data[:, 1:]
        return data[:, 0], values

    def setup(self):
        self._n = self._t.size
        self._tl = self._t.tolist()
        if self.interpolation == "zero_order" or self._n == 1:
            kernels = tables.table_hold, tables.table_hold_unlocated
        elif self.after_end == "hold":
            kernels = tables.table_linear_held, tables.table_linear_held_unlocated
        else:
            kernels = tables.table_linear, tables.table_linear_unlocated
        xp = np.array(self._t, dtype=float)
        fp = np.ascontiguousarray(self._v, dtype=float)
        self.add_output("out", shape=self._v.shape[1:])
        if self.locate_breakpoints:
            self._declare_segments()
            self.add_kernel("modes", tables.table_modes, xp, fp)
            self.add_kernel("outputs", kernels[0], xp, fp)
        else:
            self.add_kernel("outputs", kernels[1], xp, fp)

    def segment(self, t):
        return bisect.bisect_right(self._tl, t)

    def edge(self, k):
        return self._tl[k] if k < self._n else NO_EDGE
