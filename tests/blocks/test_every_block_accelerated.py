"""Every block of our libraries runs compiled in the accelerated mode (issue 17: "every
block in `blocks/` supports accelerated mode"; block contract point 11).

A table of configurations — every registered block type of the `blocks` package and its
domain libraries, and every variant whose kernels differ (a parameter or the input
shapes that pick another kernel) — each built alone in a `BlockHarness`. For each, the
accelerated program's source is generated (`blocksim/accelerated/source.py`, as
`AcceleratedProgram` does, without compiling it: pure Python, no numba) and the
program's fallbacks, the callbacks the compiled code calls back in Python, must name
none of the block's callbacks. The expected value is the contract itself: a library
block's hot callbacks (outputs, derivatives, modes, cache entries, zero crossings) are
kernels. The exceptions are listed, with their reasons, in `STILL_IN_PYTHON`.

What the kernels compute is tested elsewhere, compiled against Python
(tests/kernel_check.py, tests/blocks/**/test_kernels_*.py); discrete updates, events and
initial conditions run in Python in both modes by design (blocksim/accelerated/run.py).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import blocks
from blocks.control import Accommodation, InverseKinematics, ResolvedRate
from blocks.human import HumanOperator
from blocks.hydraulics import (CylinderLinkage, HydraulicCylinder, PressureSource,
                               RotaryActuator, ServoValve)
from blocks.marine import SeaState, SeaStateFromTable
from blocks.robotics import Link, ManipulatorDynamics, SerialArm
from blocks.robotics.presets import HAT_HOME, hat_arm
from blocksim import Diagram
from blocksim.accelerated.kernels import kernel_of
from blocksim.accelerated.source import (NotCompilable, Program, generate_crossings,
                                         generate_major, generate_minor)
from blocksim.accelerated.updates import compilable, generate_updates, step_updaters
from blocksim.registry import block_types
from blocksim.testing import BlockHarness

S = 0.5                                   # a scalar signal
V = np.array([0.5, -2.0, 3.0])            # a vector signal
W = np.array([1.5, 0.25, -1.0])
M22 = np.array([[2.0, 1.0], [0.5, 3.0]])  # an invertible matrix signal
M23 = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
SEA = np.linspace(-0.05, 0.08, 18)        # the sea-state signal (18 values)
LPM = 1e-3 / 60.0                          # m³/s per L/min


# ---- the table ------------------------------------------------------------------------
# name -> a function returning (block, its inputs for BlockHarness) or a compiled Model
# whose every block is checked (tags, which compile() replaces by wires). Constructors
# follow the blocks' own tests (tests/blocks/**) and diagrams/.

CASES: dict = {}


def case(name, block_and_inputs=None):
    """Register a case: `case(name, lambda: (block, inputs))`, or as a decorator."""
    def add(make):
        assert name not in CASES, name
        CASES[name] = make
        return make
    return add if block_and_inputs is None else add(block_and_inputs)


@functools.cache
def _one_link(method):
    mount = np.eye(4)
    mount[:3, 3] = (1.0, 0.5, 2.0)
    return SerialArm([Link(a=0.6, alpha=0.4, d=0.3, mass=4.0, com=(-0.3, 0.0, 0.0),
                           inertia=np.diag([0.01, 0.1, 0.1]))],
                     mount=mount, payload=1.5, method=method)


def _valve(**changes):      # the HAT valve (tests/blocks/hydraulics/hyd_parts.py)
    params = dict(rated_flow=38 * LPM, rated_pressure_drop=7e6, rated_current=0.015,
                  supply_pressure=20.7e6, return_pressure=0.2e6, time_constant=3e-3,
                  transition_pressure=2e4)
    return ServoValve(**{**params, **changes})


def _cylinder(**changes):   # the HAT cylinder, bore 63.5 mm, rod 35 mm
    params = dict(cap_area=np.pi / 4 * 0.0635 ** 2,
                  rod_side_area=np.pi / 4 * (0.0635 ** 2 - 0.035 ** 2), stroke=0.32,
                  dead_volume_cap=1e-4, dead_volume_rod=1e-4, bulk_modulus=1e9)
    return HydraulicCylinder(**{**params, **changes})


# sources
case("Constant", lambda: (blocks.Constant(value=2.5), {}))
case("Constant[vector]", lambda: (blocks.Constant(value=[1.0, 2.0]), {}))
case("Clock", lambda: (blocks.Clock(), {}))
case("Step", lambda: (blocks.Step(step_time=1.0, initial=-1.0, final=2.0), {}))
case("Step[vector]", lambda: (blocks.Step(initial=[0.0, 1.0], final=[2.0, 3.0]), {}))
case("Ramp", lambda: (blocks.Ramp(slope=2.0, start_time=1.0, initial_output=0.5), {}))
case("Ramp[vector]", lambda: (blocks.Ramp(slope=[1.0, -1.0]), {}))
case("Sine", lambda: (blocks.Sine(amplitude=2.0, frequency=3.0, phase=0.1, bias=1.0), {}))
case("Sine[vector]", lambda: (blocks.Sine(amplitude=[1.0, 2.0], frequency=3.0), {}))
case("PulseGenerator", lambda: (blocks.PulseGenerator(amplitude=2.0, period=0.5,
                                                      pulse_width=30.0, phase_delay=0.1), {}))
case("PulseGenerator[vector]", lambda: (blocks.PulseGenerator(amplitude=[1.0, 3.0]), {}))
for _wave in ("sine", "square", "sawtooth"):
    case(f"SignalGenerator[{_wave}]", lambda w=_wave: (
        blocks.SignalGenerator(waveform=w, amplitude=1.5, frequency=2.0), {}))
    case(f"SignalGenerator[{_wave}, vector]", lambda w=_wave: (
        blocks.SignalGenerator(waveform=w, amplitude=[1.0, 2.0]), {}))
case("Chirp", lambda: (blocks.Chirp(amplitude=1.5), {}))
case("Chirp[vector]", lambda: (blocks.Chirp(amplitude=[1.0, 3.0]), {}))
case("WhiteNoise", lambda: (blocks.WhiteNoise(power=0.1, sample_time=0.1), {}))
case("WhiteNoise[vector]", lambda: (blocks.WhiteNoise(power=[0.1, 0.2], sample_time=0.1), {}))
for _interp in ("linear", "zero_order"):
    for _end in ("hold", "extrapolate"):
        case(f"FromTable[{_interp}, {_end}]", lambda i=_interp, e=_end: (blocks.FromTable(
            time=[0.0, 1.0, 2.0], values=[0.0, 1.0, 0.5], interpolation=i, after_end=e), {}))
case("FromTable[vector]", lambda: (blocks.FromTable(
    time=[0.0, 1.0, 2.0], values=[[0.0, 1.0], [1.0, 2.0], [0.5, 0.0]]), {}))
case("FromTable[unlocated]", lambda: (blocks.FromTable(
    time=[0.0, 1.0, 2.0], values=[0.0, 1.0, 0.5], locate_breakpoints=False), {}))

# continuous
case("Integrator", lambda: (blocks.Integrator(), {"in": S}))
case("Integrator[vector]", lambda: (blocks.Integrator(x0=[0.0, 1.0, 2.0]), {"in": V}))
case("Integrator[limits]", lambda: (blocks.Integrator(upper=1.0, lower=-1.0), {"in": S}))
case("Integrator[limits, vector]", lambda: (
    blocks.Integrator(x0=[0.0, 0.5, 0.0], upper=[1.0, 2.0, 3.0], lower=-1.0), {"in": V}))
for _reset in ("rising", "falling", "either"):
    case(f"Integrator[reset {_reset}]", lambda r=_reset: (
        blocks.Integrator(reset=r), {"in": S, "reset": -1.0}))
case("Integrator[reset, vector]", lambda: (
    blocks.Integrator(x0=[0.0, 0.0, 0.0], reset="rising"), {"in": V, "reset": -1.0}))
case("Integrator[reset, limits]", lambda: (
    blocks.Integrator(upper=1.0, lower=-1.0, reset="rising"), {"in": S, "reset": -1.0}))
case("Integrator[reset, external x0, state port]", lambda: (   # the bouncing ball's
    blocks.Integrator(reset="either", external_x0=True, state_port=True),
    {"in": S, "reset": -1.0, "x0": 0.0}))
case("Integrator[external x0]", lambda: (blocks.Integrator(external_x0=True),
                                         {"in": S, "x0": 1.0}))
case("Derivative", lambda: (blocks.Derivative(), {"in": S}))
case("Derivative[vector]", lambda: (blocks.Derivative(), {"in": V}))
case("TransferFunction", lambda: (blocks.TransferFunction(num=[1.0, 2.0], den=[1.0, 3.0, 2.0]),
                                  {"in": S}))
case("TransferFunction[biproper]", lambda: (
    blocks.TransferFunction(num=[2.0, 1.0], den=[1.0, 4.0]), {"in": S}))
case("TransferFunction[vector]", lambda: (
    blocks.TransferFunction(num=[1.0, 2.0], den=[1.0, 3.0, 2.0]), {"in": V}))
case("TransferFunction[gain]", lambda: (blocks.TransferFunction(num=[3.0], den=[1.0]),
                                        {"in": V}))
case("StateSpace", lambda: (blocks.StateSpace(
    A=[[0.0, 1.0], [-2.0, -0.5]], B=[[0.0, 1.0], [1.0, 0.0]],
    C=[[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]], D=[[0.0, 0.0]] * 3), {"in": np.zeros(2)}))
case("StateSpace[feedthrough]", lambda: (blocks.StateSpace(
    A=[[-1.0]], B=[[1.0]], C=[[2.0]], D=[[0.5]]), {"in": np.zeros(1)}))
case("StateSpace[static gain]", lambda: (blocks.StateSpace(
    A=np.zeros((0, 0)), B=np.zeros((0, 1)), C=np.zeros((1, 0)), D=[[3.0]]), {"in": S}))
case("ZeroPole", lambda: (blocks.ZeroPole(zeros=[-1.0], poles=[-2.0, -3.0], gain=4.0),
                          {"in": S}))
case("TransportDelay", lambda: (blocks.TransportDelay(delay=0.5, buffer_size=16), {"in": S}))
case("TransportDelay[vector]", lambda: (
    blocks.TransportDelay(delay=0.5, initial_output=[0.0, 1.0], buffer_size=16),
    {"in": np.zeros(2)}))
case("PID", lambda: (blocks.PID(Kp=2.0, Ki=1.0, Kd=0.3, N=10.0), {"in": S}))
case("PID[limits]", lambda: (blocks.PID(Kp=2.0, Ki=1.0, Kd=0.3, N=10.0, upper=5.0,
                                        lower=-5.0), {"in": S}))
case("PID[clamping]", lambda: (blocks.PID(Kp=2.0, Ki=1.0, upper=1.0, lower=-1.0,
                                          anti_windup="clamping"), {"in": S}))
case("PID[back calculation]", lambda: (blocks.PID(Kp=2.0, Ki=1.0, upper=1.0,
                                                  anti_windup="back_calculation", Kb=2.0),
                                       {"in": S}))
case("PID[integral only]", lambda: (blocks.PID(Kp=0.0, Ki=2.0, upper=0.05), {"in": S}))
case("PID[vector]", lambda: (blocks.PID(Kp=[1.0, 2.0, 3.0], Ki=0.5, Kd=0.1,
                                        upper=[1.0, 2.0, 3.0], lower=-1.0), {"in": V}))

# math operations
case("Gain", lambda: (blocks.Gain(gain=-3.0), {"in": S}))
case("Gain[vector]", lambda: (blocks.Gain(gain=[1.0, 2.0, 3.0]), {"in": V}))
case("Gain[matrix]", lambda: (blocks.Gain(gain=M23, multiplication="matrix"), {"in": V}))
case("Sum[one input]", lambda: (blocks.Sum("-"), {"in1": V}))
case("Sum[two]", lambda: (blocks.Sum("+-"), {"in1": V, "in2": S}))
case("Sum[three]", lambda: (blocks.Sum("+--"), {"in1": S, "in2": S, "in3": S}))
case("Sum[many]", lambda: (blocks.Sum("++++++++-"), {f"in{i + 1}": S for i in range(9)}))
case("Product[two]", lambda: (blocks.Product("*/"), {"in1": S, "in2": S}))
case("Product[three]", lambda: (blocks.Product("**/"), {"in1": V, "in2": S, "in3": W}))
case("Product[many]", lambda: (blocks.Product("*/**"), {"in1": V, "in2": V, "in3": W,
                                                        "in4": V}))
case("Product[matrix]", lambda: (blocks.Product("**", multiplication="matrix"),
                                 {"in1": M22, "in2": M22}))
case("Product[matrix, inverse]", lambda: (blocks.Product("*/", multiplication="matrix"),
                                          {"in1": M22, "in2": M22}))
case("Product[matrix, vector]", lambda: (blocks.Product("**", multiplication="matrix"),
                                         {"in1": M22, "in2": np.array([1.0, 2.0])}))
case("Abs", lambda: (blocks.Abs(), {"in": S}))
case("Abs[vector]", lambda: (blocks.Abs(), {"in": V}))
case("Abs[no crossings]", lambda: (blocks.Abs(detect_crossings=False), {"in": S}))
for _f in ("exp", "log", "log10", "pow10", "sqrt", "square", "reciprocal"):
    case(f"MathFunction[{_f}]", lambda f=_f: (blocks.MathFunction(function=f), {"in": V}))
for _f in ("pow", "mod", "rem", "hypot"):
    case(f"MathFunction[{_f}]", lambda f=_f: (blocks.MathFunction(function=f),
                                              {"in1": V, "in2": S}))
for _f in ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh",
           "acosh", "atanh"):
    case(f"Trig[{_f}]", lambda f=_f: (blocks.Trig(function=f), {"in": S}))
case("Trig[atan2]", lambda: (blocks.Trig(function="atan2"), {"in1": V, "in2": S}))
for _f in ("min", "max"):
    case(f"MinMax[{_f}, elements]", lambda f=_f: (blocks.MinMax(function=f), {"in": V}))
    case(f"MinMax[{_f}, scalars]", lambda f=_f: (blocks.MinMax(function=f, inputs=3),
                                                 {"in1": S, "in2": -S, "in3": 1.0}))
    case(f"MinMax[{_f}, vectors]", lambda f=_f: (blocks.MinMax(function=f, inputs=2),
                                                 {"in1": V, "in2": W}))
    case(f"MinMax[{_f}, mixed]", lambda f=_f: (blocks.MinMax(function=f, inputs=2),
                                               {"in1": V, "in2": S}))
case("MinMax[no crossings]", lambda: (blocks.MinMax(inputs=2, detect_crossings=False),
                                      {"in1": S, "in2": -S}))
case("Fcn", lambda: (blocks.Fcn(expression="k * sin(u)", parameters={"k": 2.0}), {"in": S}))
case("Fcn[vector, time]", lambda: (blocks.Fcn(expression="u[0] * t + u[1] ** 2"),
                                   {"in": np.array([1.0, 2.0])}))
case("Fcn[dot, not translated]", lambda: (blocks.Fcn(expression="dot(u, u)"),
                                          {"in": np.array([1.0, 2.0])}))
for _method in ("linear", "nearest", "cubic"):
    for _extra in ("clip", "extrapolate"):
        case(f"Lookup1D[{_method}, {_extra}]", lambda m=_method, e=_extra: (blocks.Lookup1D(
            breakpoints=[0.0, 1.0, 2.0, 3.0], table=[0.0, 1.0, 4.0, 9.0], method=m,
            extrapolation=e), {"in": S}))
        case(f"LookupND[{_method}, {_extra}]", lambda m=_method, e=_extra: (blocks.LookupND(
            breakpoints=[[0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0, 3.0]],
            table=np.arange(16.0).reshape(4, 4) ** 1.5, method=m, extrapolation=e),
            {"in1": S, "in2": 1.5}))
    case(f"Lookup1D[{_method}, vector]", lambda m=_method: (blocks.Lookup1D(
        breakpoints=[0.0, 1.0, 2.0, 3.0], table=[0.0, 1.0, 4.0, 9.0], method=m), {"in": V}))
    case(f"LookupND[{_method}, vector]", lambda m=_method: (blocks.LookupND(
        breakpoints=[[0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0, 3.0]],
        table=np.arange(16.0).reshape(4, 4), method=m), {"in1": V, "in2": W}))
case("LookupND[3-D]", lambda: (blocks.LookupND(
    breakpoints=[[0.0, 1.0], [0.0, 1.0], [0.0, 1.0, 2.0]],
    table=np.arange(12.0).reshape(2, 2, 3)), {"in1": S, "in2": S, "in3": S}))
case("DotProduct", lambda: (blocks.DotProduct(), {"in1": S, "in2": 2.0}))
case("DotProduct[vector]", lambda: (blocks.DotProduct(), {"in1": V, "in2": W}))
case("MatrixMultiply[matrix, vector]", lambda: (blocks.MatrixMultiply(),
                                                {"in1": M23, "in2": V}))
case("MatrixMultiply[matrix, matrix]", lambda: (blocks.MatrixMultiply(),
                                                {"in1": M22, "in2": M23}))
case("MatrixMultiply[vector, vector]", lambda: (blocks.MatrixMultiply(),
                                                {"in1": V, "in2": W}))

# discontinuities
case("Saturation", lambda: (blocks.Saturation(upper=0.5, lower=-0.5), {"in": S}))
case("Saturation[vector]", lambda: (blocks.Saturation(upper=0.5, lower=-0.5), {"in": V}))
case("Saturation[vector limits]", lambda: (
    blocks.Saturation(upper=[0.5, 1.0], lower=[-0.5, 0.0]), {"in": S}))
case("Saturation[no crossings]", lambda: (blocks.Saturation(detect_crossings=False),
                                          {"in": S}))
case("DeadZone", lambda: (blocks.DeadZone(start=-0.5, end=0.5), {"in": S}))
case("DeadZone[vector]", lambda: (blocks.DeadZone(start=-0.5, end=0.5), {"in": V}))
case("DeadZone[no crossings]", lambda: (blocks.DeadZone(detect_crossings=False), {"in": S}))
case("RateLimiter", lambda: (blocks.RateLimiter(rising=1.0, falling=-2.0), {"in": S}))
case("RateLimiter[vector]", lambda: (blocks.RateLimiter(rising=1.0, falling=-2.0),
                                     {"in": np.array([3.0, -0.8])}))
for _crit in ("u2 >= threshold", "u2 > threshold", "u2 ~= 0"):
    case(f"Switch[{_crit}]", lambda c=_crit: (blocks.Switch(threshold=1.0, criterion=c),
                                              {"in1": 5.0, "in2": S, "in3": 7.0}))
case("Switch[vector]", lambda: (blocks.Switch(threshold=0.0), {
    "in1": np.array([1.0, 2.0]), "in2": np.array([-1.0, 1.0]), "in3": np.array([3.0, 4.0])}))
case("Switch[vector data, scalar control]", lambda: (blocks.Switch(), {
    "in1": np.array([1.0, 2.0]), "in2": S, "in3": 9.0}))
case("Switch[no crossings]", lambda: (blocks.Switch(detect_crossings=False),
                                      {"in1": 5.0, "in2": S, "in3": 7.0}))
case("Relay", lambda: (blocks.Relay(on_point=0.5, off_point=-0.5, on_value=2.0,
                                    off_value=-1.0), {"in": S}))
case("Relay[vector]", lambda: (blocks.Relay(), {"in": V}))
case("Backlash", lambda: (blocks.Backlash(width=1.0), {"in": S}))
case("Backlash[vector]", lambda: (blocks.Backlash(width=1.0), {"in": V}))
case("Backlash[no crossings]", lambda: (blocks.Backlash(detect_crossings=False), {"in": S}))
case("Quantizer", lambda: (blocks.Quantizer(interval=0.5), {"in": S}))
case("Quantizer[vector]", lambda: (blocks.Quantizer(interval=0.5), {"in": V}))
case("Quantizer[no crossings]", lambda: (blocks.Quantizer(detect_crossings=False), {"in": S}))
case("CoulombViscousFriction", lambda: (blocks.CoulombViscousFriction(offset=1.0, gain=2.0),
                                        {"in": S}))
case("CoulombViscousFriction[vector]", lambda: (blocks.CoulombViscousFriction(), {"in": V}))
case("CoulombViscousFriction[no crossings]", lambda: (
    blocks.CoulombViscousFriction(detect_crossings=False), {"in": S}))
for _dirn in ("rising", "falling", "either"):
    case(f"HitCrossing[{_dirn}]", lambda r=_dirn: (blocks.HitCrossing(offset=0.2, direction=r),
                                                   {"in": S}))
case("HitCrossing[vector]", lambda: (blocks.HitCrossing(), {"in": V}))

# discrete
case("UnitDelay", lambda: (blocks.UnitDelay(x0=1.0, sample_time=0.1), {"in": S}))
case("UnitDelay[vector]", lambda: (blocks.UnitDelay(x0=[1.0, 2.0], sample_time=0.1),
                                   {"in": np.zeros(2)}))
case("Memory", lambda: (blocks.Memory(x0=1.0), {"in": S}))
case("ZeroOrderHold", lambda: (blocks.ZeroOrderHold(sample_time=0.1), {"in": S}))
case("ZeroOrderHold[vector]", lambda: (blocks.ZeroOrderHold(sample_time=0.1), {"in": V}))
case("DiscreteTransferFunction", lambda: (blocks.DiscreteTransferFunction(
    num=[1.0, 0.5], den=[1.0, -0.5, 0.06], sample_time=0.1), {"in": S}))
case("DiscreteFilter", lambda: (blocks.DiscreteFilter(num=[0.5, 0.5], den=[1.0, -0.2],
                                                      sample_time=0.1), {"in": S}))
case("DiscreteStateSpace", lambda: (blocks.DiscreteStateSpace(
    A=[[0.5, 0.1], [0.0, 0.2]], B=[[1.0], [0.5]], C=[[1.0, -1.0]], D=[[0.25]],
    sample_time=0.1), {"in": np.zeros(1)}))
for _method in ("forward_euler", "backward_euler", "trapezoidal"):
    case(f"DiscreteIntegrator[{_method}]", lambda m=_method: (
        blocks.DiscreteIntegrator(method=m, sample_time=0.1), {"in": S}))
case("DiscreteIntegrator[limits]", lambda: (
    blocks.DiscreteIntegrator(upper=2.2, lower=-1.0, sample_time=0.1), {"in": S}))
case("DiscreteIntegrator[vector]", lambda: (
    blocks.DiscreteIntegrator(method="trapezoidal", upper=2.2, sample_time=0.1),
    {"in": np.array([4.0, 1.0])}))
case("DiscretePID", lambda: (blocks.DiscretePID(Kp=1.0, Ki=2.0, sample_time=0.1), {"in": S}))
case("DiscretePID[no feedthrough]", lambda: (blocks.DiscretePID(Kp=0.0, Ki=2.0,
                                                                sample_time=0.1), {"in": S}))
for _aw in ("clamping", "back_calculation"):
    case(f"DiscretePID[{_aw}]", lambda a=_aw: (blocks.DiscretePID(
        Kp=1.0, Ki=2.0, upper=3.0, anti_windup=a, sample_time=0.1), {"in": S}))
case("DiscretePID[derivative, backward Euler]", lambda: (blocks.DiscretePID(
    Kp=0.0, Kd=1.0, N=10.0, method="backward_euler", sample_time=0.1), {"in": S}))
case("DiscretePID[vector]", lambda: (blocks.DiscretePID(
    Kp=[1.0, 2.0], Ki=2.0, upper=3.0, anti_windup="clamping", sample_time=0.1),
    {"in": np.array([3.0, -1.0])}))

# routing
case("Mux[scalars]", lambda: (blocks.Mux(inputs=3), {"in1": S, "in2": S, "in3": S}))
case("Mux[vectors]", lambda: (blocks.Mux(inputs=2), {"in1": V, "in2": np.array([3.0])}))
case("Mux[mixed]", lambda: (blocks.Mux(inputs=2), {"in1": S, "in2": np.array([2.0, 3.0])}))
case("Demux[count, scalars]", lambda: (blocks.Demux(split=6), {"in": np.arange(6.0)}))
case("Demux[count, vectors]", lambda: (blocks.Demux(split=2), {"in": np.arange(6.0)}))
case("Demux[sizes]", lambda: (blocks.Demux(split=[1, 3, 2]), {"in": np.arange(6.0)}))
case("Selector[one]", lambda: (blocks.Selector(indices=4), {"in": M23}))
case("Selector[many]", lambda: (blocks.Selector(indices=[5, 0, 1]), {"in": M23}))
case("Concatenate[scalars]", lambda: (blocks.Concatenate(inputs=3),
                                      {"in1": S, "in2": S, "in3": S}))
case("Concatenate[vectors]", lambda: (blocks.Concatenate(), {"in1": V, "in2": S}))
case("Concatenate[matrices, axis 1]", lambda: (blocks.Concatenate(axis=1),
                                               {"in1": M22, "in2": M23}))
case("RateTransition[hold]", lambda: (blocks.RateTransition(mode="hold", sample_time=0.1),
                                      {"in": S}))
case("RateTransition[delay]", lambda: (blocks.RateTransition(mode="delay", x0=1.0,
                                                             sample_time=0.1), {"in": S}))


@case("Goto+From")
def _tags():
    """A Goto/From pair is a wire after compile(): no block of theirs is left to run."""
    d = Diagram("tags")
    d.add("c", blocks.Constant(value=2.0))
    d.add("goto", blocks.Goto(tag="speed"))
    d.add("from", blocks.From(tag="speed"))
    d.add("g", blocks.Gain(gain=3.0))
    d.connect("c.out", "goto.in")
    d.connect("from.out", "g.in")
    model = d.compile()
    assert not [cb.label for cb in model.blocks if type(cb.block) in (blocks.Goto, blocks.From)]
    return model


# conditional execution: the If's conditions translated, SwitchCase's tables, and in a
# model the action subsystems' control blocks and the Merge its engine-decided mode
case("If", lambda: (blocks.If(conditions=["u1 >= 0"]), {"in1": S}))
case("If[two inputs, functions, no else]", lambda: (blocks.If(
    conditions=["u1 > 0 and u2 < -1", "sin(u1) + abs(u2) > 1", "t > 2"], inputs=2,
    show_else=False), {"in1": S, "in2": S}))
case("SwitchCase", lambda: (blocks.SwitchCase(cases=[0, [1, 3], 2]), {"in": S}))
case("SwitchCase[no default]", lambda: (blocks.SwitchCase(cases=[[-1, 1]], show_default=False),
                                        {"in": S}))


@case("If+SwitchCase+Merge")
def _conditional():
    """|u| from an If, two action subsystems and a Merge, with a SwitchCase beside it."""
    from blocksim import Subsystem
    d = Diagram("conditional")
    d.add("u", blocks.Sine())
    d.add("if", blocks.If(conditions=["u1 >= 0"]))
    d.add("sw", blocks.SwitchCase(cases=[0, [1, 3]]))
    d.connect("u.out", "if.in1", "sw.in")
    d.add("m", blocks.Merge(inputs=3, initial=[0.0, 1.0]))
    for k, (name, port) in enumerate((("pos", "if.if1"), ("neg", "if.else"),
                                      ("other", "sw.default"))):
        s = Subsystem(name, action=True)
        s.add("g", blocks.Gain(gain=[1.0 - 2 * (k == 1), 2.0]))
        s.add_input("u", "g.in")
        s.add_output("y", "g.out")
        d.add(name, s)
        d.connect("u.out", f"{name}.u")
        d.connect(port, f"{name}.action")
        d.connect(f"{name}.y", f"m.in{k + 1}")
    return d.compile()


# sinks
case("Scope", lambda: (blocks.Scope(), {"in": V}))
case("ToWorkspace", lambda: (blocks.ToWorkspace(), {"in": S}))
case("Terminator", lambda: (blocks.Terminator(), {"in": S}))
case("Stop", lambda: (blocks.Stop(), {"in": S}))
case("Stop[vector]", lambda: (blocks.Stop(), {"in": V}))
case("Stop[no crossings]", lambda: (blocks.Stop(detect_crossings=False), {"in": S}))
case("Assertion", lambda: (blocks.Assertion(), {"in": S}))
case("Assertion[disabled]", lambda: (blocks.Assertion(enabled=False), {"in": S}))

# user-defined
case("SFunction", lambda: (blocks.SFunction(
    output=lambda t, u, x, d: x[0] + u[0], derivative=lambda t, u, x, d: -x + u[0],
    zero_crossings=lambda t, u, x, d: x, n_zero_crossings=1, x0=[1.0]), {"in1": S}))

# hydraulics
case("ServoValve", lambda: (_valve(), {"i": 0.01, "p1": 15e6, "p2": 3e6}))
case("ServoValve[leakage, underlap]", lambda: (_valve(leakage=1e-12, underlap=0.02),
                                               {"i": 0.01, "p1": 15e6, "p2": 3e6}))
case("ServoValve[second order, pressure inputs]", lambda: (
    _valve(spool_dynamics="second_order", pressure_inputs=True, leakage=1e-12),
    {"i": 0.01, "p1": 4e6, "p2": 16e6, "ps": 20.7e6, "pr": 0.2e6}))
case("ServoValve[second order]", lambda: (_valve(spool_dynamics="second_order"),
                                          {"i": 0.01, "p1": 15e6, "p2": 3e6}))
case("HydraulicCylinder", lambda: (_cylinder(), {"Q1": 1e-4, "Q2": -2e-4, "x": 0.1, "v": 0.05}))
case("HydraulicCylinder[friction, leakage]", lambda: (
    _cylinder(coulomb_friction=300.0, viscous_friction=2e3, leakage=1e-13, min_pressure=-1e5),
    {"Q1": 1e-4, "Q2": -2e-4, "x": 0.1, "v": 0.05}))
for _kind in ("vane", "motor"):
    case(f"RotaryActuator[{_kind}]", lambda k=_kind: (RotaryActuator(
        displacement=2.5e-4, kind=k, coulomb_friction=20.0, viscous_friction=5.0,
        leakage=1e-13), {"Q1": 1e-4, "Q2": -2e-4, "theta": 0.3, "omega": -0.4}))
case("CylinderLinkage", lambda: (CylinderLinkage(**CylinderLinkage.example),
                                 {"theta": 1.0, "theta_dot": 0.7, "force": 2e4}))
case("PressureSource", lambda: (PressureSource(pressure=3e6), {}))

# marine
case("SeaState", lambda: (SeaState(n_components=40, ramp_time=20.0), {}))
case("SeaState[no ramp]", lambda: (SeaState(n_components=40, ramp_time=0.0), {}))
case("SeaStateFromTable", lambda: (SeaStateFromTable(**SeaStateFromTable.example()), {}))
case("SeaStateFromTable[hold]", lambda: (SeaStateFromTable(
    **SeaStateFromTable.example(), out_of_range="hold"), {}))

# human
_HAND = {"hand": np.array([1.9, 0.1, 1.25]), "tip": np.array([1.88, 0.0, 1.2]),
         "tip_velocity": np.array([0.01, 0.03, -0.02])}
_K = np.array([[500.0, 20.0, 0.0], [20.0, 400.0, 0.0], [0.0, 0.0, 600.0]])
case("HumanOperator", lambda: (HumanOperator(), _HAND))
case("HumanOperator[matrix gains]", lambda: (HumanOperator(stiffness=_K, damping=0.1 * _K),
                                             _HAND))
case("HumanOperator[hand velocity]", lambda: (HumanOperator(
    hand_velocity_input=True, stiffness=300.0, damping=0.1 * _K),
    {**_HAND, "hand_velocity": np.array([0.05, -0.02, 0.1])}))

# control
_LOAD = np.array([0.0, 0.0, -2224.0])
case("Accommodation", lambda: (Accommodation(amplification=100.0, admittance=3e-5),
                               {"human_force": np.zeros(3), "load_force": _LOAD}))
case("Accommodation[matrix, deadband, limit]", lambda: (Accommodation(
    amplification=100.0, admittance=np.diag([3e-5, 2e-5, 4e-5]), deadband=1.0,
    velocity_limit=0.05), {"human_force": np.zeros(3), "load_force": _LOAD}))
case("ResolvedRate[symbolic]", lambda: (ResolvedRate(arm=_one_link("symbolic"), q0=[0.3]),
                                        {"velocity": np.zeros(3)}))
case("ResolvedRate[numeric]", lambda: (ResolvedRate(arm=hat_arm(), q0=HAT_HOME),
                                       {"velocity": np.zeros(3)}))
case("InverseKinematics", lambda: (InverseKinematics(arm=hat_arm(), q_guess=HAT_HOME),
                                   {"tip": np.array([1.9, 0.0, 1.2])}))

# robotics: the kernels are the same for every arm; a one-link arm keeps the symbolic
# derivation short (tests/blocks/robotics/test_kernels_robotics.py)
_ROBOT_U = {"tau": np.array([2.0]), "sea": SEA, "f_ext": np.zeros(3)}
for _method in ("symbolic", "numeric"):
    case(f"ManipulatorDynamics[{_method}]", lambda m=_method: (
        ManipulatorDynamics(arm=_one_link(m), q0=[0.3]), _ROBOT_U))
    case(f"ManipulatorDynamics[{_method}, wrench 6]", lambda m=_method: (
        ManipulatorDynamics(arm=_one_link(m), q0=[0.3], f_ext_size=6),
        {**_ROBOT_U, "f_ext": np.zeros(6)}))
    case(f"ManipulatorDynamics[{_method}, joint stops]", lambda m=_method: (
        ManipulatorDynamics(arm=_one_link(m), q0=[0.3], q_min=[-1.0], q_max=[1.0]),
        _ROBOT_U))


# ---- what is still called back in Python -----------------------------------------------
# (case or block type, callback): a block type stands for every case of that type. The
# callbacks are named as the run's warning names them: "output <ports>", "modes",
# "derivatives", "zero crossings", "cache <entry>"; "not compilable: ..." where the
# program cannot be written at all (the run then goes in the normal mode, with a warning).

# Not converted to kernels yet on this branch (issue 17's progress note, item 6). The lead
# shrinks this as the converting branches land: test_still_in_python_lists_only_... fails
# for an entry that compiles now.
NOT_CONVERTED_YET = {
    # LookupND: linear interpolation of scalars is a kernel; arrays, nearest and cubic
    # keep scipy's RegularGridInterpolator (the normal mode's reference rounding)
    ("LookupND", "output out"),
    # an Fcn expression blocks/_fcn_kernel.py does not translate keeps the evaluator
    ("Fcn[dot, not translated]", "output out"),
}

# By design: a user's SFunction runs its Python callbacks (the run's warning names them
# and their cost). The sinks (Scope, ToWorkspace, Terminator) have no hot callback.
# Stop's and Assertion's crossings are kernels; their updates end or fail the run by
# raising in Python, so a diagram with one takes its fixed steps in the Python loop.
BY_DESIGN = {("SFunction", "output out1"), ("SFunction", "derivatives"),
             ("SFunction", "zero crossings"), ("Stop", "update"), ("Assertion", "update")}

STILL_IN_PYTHON = NOT_CONVERTED_YET | BY_DESIGN


def _type_of(name: str) -> str:
    return name.split("[")[0]


def still_in_python(name) -> set:
    """The callbacks of case `name` that STILL_IN_PYTHON allows to fall back."""
    return {cb for key, cb in STILL_IN_PYTHON if key in (name, _type_of(name))}


# ---- the checks ---------------------------------------------------------------------------

def _model_and_blocks(name):
    """(the case's compiled model, the labels of the blocks under test in it)."""
    made = CASES[name]()
    if isinstance(made, tuple):
        block, inputs = made
        harness = BlockHarness(block, inputs)
        # only the block itself: the harness's input sources (_Source) are no library's
        return harness.model, [harness.model.block(harness.name).label]
    return made, [cb.label for cb in made.blocks]


def fallbacks(name) -> set:
    """The callbacks of case `name`'s block(s) that its accelerated program calls back in
    Python: {"output out", "modes", "derivatives", "zero crossings", "cache NAME", ...};
    "not compilable: ..." if the program cannot be written at all."""
    model, labels = _model_and_blocks(name)
    program = Program(model)
    try:
        generate_minor(program)
        generate_major(program)
        if model.n_zero_crossings:
            generate_crossings(program)
        if compilable(model):   # per-step updates, compiled into a fixed step's segment
            generate_updates(program)
    except NotCompilable as exc:   # the whole model then runs in the normal mode
        reason = str(exc)
        for label in labels:
            reason = reason.removeprefix(f"block {label}: ")
        return {f"not compilable: {reason}"}
    found = {"update" for cb in step_updaters(model)
             if cb.label in labels and kernel_of(cb.block.update) is None}
    for where, _ in program.fallbacks:
        for label in labels:
            if where.startswith(f"block {label} "):
                found.add(where[len(f"block {label} "):])
        if where.startswith("algebraic loop"):
            found.add(where)
    return found


@pytest.fixture(scope="module", autouse=True)
def private_cache(tmp_path_factory):
    """The symbolic arms' generated code goes to a temporary cache, not ~/.cache."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("BLOCKSIM_CACHE", str(tmp_path_factory.mktemp("blocksim_cache")))
        yield


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_block_runs_compiled_with_no_callback_in_python(name):
    unexpected = sorted(fallbacks(name) - still_in_python(name))
    assert not unexpected, (
        f"{name}: the accelerated mode calls these callbacks back in Python: "
        f"{'; '.join(unexpected)} — give them kernels (block contract point 11) or, if "
        f"they are not converted yet, list them in STILL_IN_PYTHON")


OUR_LIBRARIES = ("blocks",)   # the package the `blocksim.blocks` entry points name


def test_the_table_covers_every_registered_block_type():
    """Every block type our libraries register (blocks, hydraulics, robotics, marine,
    human, control) has at least one case, its name the type's (or 'Type[variant]')."""
    ours = {name for name, cls in block_types().items()
            if cls.__module__.split(".")[0] in OUR_LIBRARIES}
    covered = {part.split("[")[0] for name in CASES for part in name.split("+")}
    missing = sorted(ours - covered)
    assert not missing, (f"block types without a case in {__name__}'s table: "
                         f"{', '.join(missing)} — add one (and one per kernel variant)")
    assert len(ours) >= 71      # the count when this table was written (issue 17)


def test_still_in_python_lists_only_what_falls_back():
    """Each entry of STILL_IN_PYTHON is a real fallback of a case (of one case, or of at
    least one case of a block type): a conversion that lands makes its entry stale, and
    it must go."""
    stale = []
    for key, cb in sorted(STILL_IN_PYTHON):
        names = [n for n in CASES if key in (n, _type_of(n))]
        if not any(cb in fallbacks(n) for n in names):
            stale.append(f"({key!r}, {cb!r})" + ("" if names else " (no such case)"))
    assert not stale, ("STILL_IN_PYTHON lists callbacks that compile now: "
                       + "; ".join(stale) + " — remove them")
