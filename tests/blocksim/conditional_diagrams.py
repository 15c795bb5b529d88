"""Small diagrams with conditional subsystems (issue 23), shared by the normal-mode tests
(test_conditional.py) and the accelerated-mode ones (test_conditional_accelerated.py).
Each comes with the analytic answer the tests compare against."""

from __future__ import annotations

import math

import numpy as np

import blocks
from blocksim import Diagram, Subsystem

INITIAL = -0.5   # an initial output no integral of 1 reaches: seen only where it applies


def enabled_integrator(enable="pulse", states="held", outputs="held"):
    """An Integrator of 1 inside an enabled subsystem. enable 'pulse': a square wave of
    period 2 s, 50 % duty, on in [2k, 2k + 1) (its edges time events); 'sine':
    sin(π(t − 0.5)), on in (2k + 0.5, 2k + 1.5), its sign changes located as zero
    crossings."""
    d = Diagram(f"enabled_{enable}_{states}_{outputs}")
    if enable == "pulse":
        d.add("en", blocks.PulseGenerator(amplitude=1.0, period=2.0, pulse_width=50.0))
    else:
        d.add("en", blocks.Sine(frequency=math.pi, phase=-math.pi / 2))
    sub = Subsystem("hold", enable=True, states_when_enabling=states,
                    outputs_when_disabled={"y": outputs}, initial_outputs={"y": INITIAL})
    sub.add("one", blocks.Constant(1.0))
    sub.add("int", blocks.Integrator(0.0))
    sub.connect("one", "int")
    sub.add_output("y", "int")
    d.add("hold", sub)
    d.connect("en", "hold.enable")
    return d


def enabled_expected(t, left, enable="pulse", states="held", outputs="held"):
    """The analytic output of `enabled_integrator` at times t; at an event's left row
    (`left`) the regime before the switch. With the switches at s0 + k (s0 = 0 for the
    pulse, 0.5 for the sine), on after even k: y is the time spent on (held states), the
    time since the last enable (reset states), and INITIAL while off (reset outputs, or
    before the first enable)."""
    s0 = 0.0 if enable == "pulse" else 0.5
    t = np.asarray(t, dtype=float)
    tau = t - s0
    k = np.floor(tau + 1e-9)                       # switches at or before t
    k = np.where(left & (np.abs(tau - np.round(tau)) < 1e-6), np.round(tau) - 1, k)
    on = (k >= 0) & (k % 2 == 0)
    since = np.clip(tau - k, 0.0, 1.0)             # time since switch k (≤ 1 s)
    done = np.where(k >= 0, np.floor((k + 1) / 2), 0.0)   # whole on-intervals completed
    if states == "held":
        y = np.where(on, done + since, done)
    else:
        y = np.where(on, since, np.where(k >= 1, 1.0, 0.0))
    before = k < 0
    if outputs == "reset":
        return np.where(on, y, INITIAL)
    return np.where(before, INITIAL if enable == "sine" else y, y)


def sample_and_hold(edge="rising"):
    """A triggered subsystem sampling sin(t) (a Gain of 1) and counting its edges (a Unit
    Delay and a Sum), triggered by a pulse of period 1 s, high on [k + 0.25, k + 0.55)."""
    d = Diagram(f"sample_hold_{edge}")
    d.add("sin", blocks.Sine())
    d.add("p", blocks.PulseGenerator(period=1.0, pulse_width=30.0, phase_delay=0.25))
    sub = Subsystem("s", trigger=edge)
    sub.add("g", blocks.Gain(1.0))
    sub.add("one", blocks.Constant(1.0))
    sub.add("sum", blocks.Sum("++"))
    sub.add("z", blocks.UnitDelay(0.0))
    sub.connect("one", "sum.in1")
    sub.connect("z", "sum.in2")
    sub.connect("sum", "z")
    sub.add_input("u", "g")
    sub.add_output("y", "g")
    sub.add_output("n", "sum")
    sub.add_output("previous", "z")
    d.add("s", sub)
    d.connect("sin", "s.u")
    d.connect("p", "s.trigger")
    return d


def resettable_integrator(kind="rising"):
    """An Integrator of 1 in a resettable subsystem whose reset is a pulse of period 2 s
    high on [2k + 1, 2k + 2)."""
    d = Diagram(f"resettable_{kind}")
    d.add("r", blocks.PulseGenerator(period=2.0, pulse_width=50.0, phase_delay=1.0))
    sub = Subsystem("acc", reset=kind)
    sub.add("one", blocks.Constant(1.0))
    sub.add("int", blocks.Integrator(0.0))
    sub.connect("one", "int")
    sub.add_output("y", "int")
    d.add("acc", sub)
    d.connect("r", "acc.reset")
    return d


def resettable_expected(t, left, kind="rising"):
    """rising: y = t − (the last rising edge, 2k + 1); level: 0 while the reset is high,
    t − 2k after it falls at 2k."""
    t = np.asarray(t, dtype=float)
    at_edge = left & (np.abs(t - np.round(t)) < 1e-6)
    k = np.where(at_edge, np.round(t) - 1, np.floor(t + 1e-9))   # the last whole second
    high = (k >= 1) & (k % 2 == 1)
    if kind == "rising":
        last = np.where(k >= 1, np.where(high, k, k - 1), 0.0)
        return t - last
    return np.where(high, 0.0, t - k)


def absolute_value():
    """|u| of u = sin(t): an If (u1 >= 0), two action subsystems (Gain 1, Gain −1) and a
    Merge."""
    d = Diagram("abs_if_merge")
    d.add("u", blocks.Sine())
    d.add("if", blocks.If(conditions=["u1 >= 0"]))
    d.connect("u", "if.in1")
    for name, gain in (("pos", 1.0), ("neg", -1.0)):
        s = Subsystem(name, action=True)
        s.add("g", blocks.Gain(gain))
        s.add_input("u", "g")
        s.add_output("y", "g")
        d.add(name, s)
        d.connect("u", f"{name}.u")
    d.connect("if.if1", "pos.action")
    d.connect("if.else", "neg.action")
    d.add("m", blocks.Merge(inputs=2))
    d.connect("pos.y", "m.in1")
    d.connect("neg.y", "m.in2")
    return d


CASES = [0, [1, 3], 2]   # SwitchCase's cases: case1 {0}, case2 {1, 3}, case3 {2}


def switch_case(staircase="continuous"):
    """SwitchCase on u = t − 1.5: 'continuous' a ramp, 'discrete' the same sampled by a
    zero-order hold every 0.5 s (a staircase); each case's action subsystem gives its
    number (a Constant), merged. Rounded toward zero, u in (−1, 1) is case 0."""
    d = Diagram(f"switch_case_{staircase}")
    d.add("ramp", blocks.Ramp(slope=1.0, initial_output=-1.5))
    source = "ramp"
    if staircase == "discrete":
        d.add("zoh", blocks.ZeroOrderHold(sample_time=0.5))
        d.connect("ramp", "zoh")
        source = "zoh"
    d.add("sw", blocks.SwitchCase(cases=CASES))
    d.connect(source, "sw.in")
    d.add("m", blocks.Merge(inputs=4, initial=-99.0))
    for j, port in enumerate(["case1", "case2", "case3", "default"]):
        s = Subsystem(port, action=True)
        s.add("c", blocks.Constant(float(j + 1)))
        s.add_output("y", "c")
        d.add(port, s)
        d.connect(f"sw.{port}", f"{port}.action")
        d.connect(f"{port}.y", f"m.in{j + 1}")
    return d


def switch_case_expected(u):
    """The active output's number (1-based; 4 = default) for input values u."""
    v = np.trunc(u)
    return np.select([v == 0, (v == 1) | (v == 3), v == 2], [1.0, 2.0, 3.0], 4.0)


def nested_counter():
    """A counter in an enabled subsystem (enable high on [0, 2), [4, 6)) inside a
    triggered one (edges at k + 0.25): it counts the edges at 0.25, 1.25, 4.25, 5.25."""
    d = Diagram("nested")
    d.add("p", blocks.PulseGenerator(period=1.0, pulse_width=30.0, phase_delay=0.25))
    d.add("en", blocks.PulseGenerator(period=4.0, pulse_width=50.0))
    outer = Subsystem("outer", trigger="rising")
    inner = Subsystem("inner", enable=True)
    inner.add("one", blocks.Constant(1.0))
    inner.add("sum", blocks.Sum("++"))
    inner.add("z", blocks.UnitDelay(0.0))
    inner.connect("one", "sum.in1")
    inner.connect("z", "sum.in2")
    inner.connect("sum", "z")
    inner.add_output("n", "sum")
    outer.add("inner", inner)
    outer.add_input("en", "inner.enable")
    outer.add_output("n", "inner.n")
    d.add("outer", outer)
    d.connect("p", "outer.trigger")
    d.connect("en", "outer.en")
    return d


def discrete_counter_enabled():
    """A counter at 0.25 s (UnitDelay + 1) in a subsystem enabled on [0, 1), [2, 3), ..."""
    d = Diagram("discrete_enabled")
    d.add("en", blocks.PulseGenerator(period=2.0, pulse_width=50.0))
    sub = Subsystem("c", enable=True)
    sub.add("one", blocks.Constant(1.0))
    sub.add("sum", blocks.Sum("++"))
    sub.add("z", blocks.UnitDelay(0.0, sample_time=0.25))
    sub.connect("one", "sum.in1")
    sub.connect("z", "sum.in2")
    sub.connect("sum", "z")
    sub.add_output("n", "z")
    d.add("c", sub)
    d.connect("en", "c.enable")
    return d
