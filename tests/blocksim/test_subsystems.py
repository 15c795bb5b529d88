"""Subsystems: nesting, exported ports, paths, and equivalence with flat wiring."""

import numpy as np
import pytest

import blocks
from blocksim import Diagram, DiagramError, Subsystem, simulate


def lag(tau):
    """A first-order lag x' = (u - x)/tau as a subsystem with ports u -> y."""
    s = Subsystem("lag")
    s.add("err", blocks.Sum("+-"))
    s.add("gain", blocks.Gain(1.0 / tau))
    s.add("x", blocks.Integrator(0.0))
    s.connect("err", "gain")
    s.connect("gain", "x")
    s.connect("x", "err.in2")
    s.add_input("u", "err.in1")
    s.add_output("y", "x")
    return s


def two_lags_as_subsystems():
    d = Diagram("nested")
    d.add("u", blocks.Step(step_time=0.5))
    d.add("a", lag(0.5))
    d.add("b", lag(2.0))
    d.connect("u", "a.u")
    d.connect("a.y", "b.u")
    return d


def two_lags_flat():
    d = Diagram("flat")
    d.add("u", blocks.Step(step_time=0.5))
    for name, tau in (("a", 0.5), ("b", 2.0)):
        d.add(f"{name}_err", blocks.Sum("+-"))
        d.add(f"{name}_gain", blocks.Gain(1.0 / tau))
        d.add(f"{name}_x", blocks.Integrator(0.0))
        d.connect(f"{name}_err", f"{name}_gain")
        d.connect(f"{name}_gain", f"{name}_x")
        d.connect(f"{name}_x", f"{name}_err.in2")
    d.connect("u", "a_err.in1")
    d.connect("a_x", "b_err.in1")
    return d


def test_subsystem_used_twice_equals_flat_wiring():
    for solver, opts in (("rk4", {"dt": 0.01}), ("rk45", {"rtol": 1e-8})):
        nested = simulate(two_lags_as_subsystems(), t_final=5.0, solver=solver, **opts)
        flat = simulate(two_lags_flat(), t_final=5.0, solver=solver, **opts)
        assert np.array_equal(nested.t, flat.t)
        assert np.array_equal(nested["b/x.out"], flat["b_x.out"])
        # the exported port is an alias of the inner signal
        assert np.array_equal(nested["b.y"], nested["b/x.out"])


def test_nested_three_deep_with_an_input_feeding_two_inner_ports():
    inner = Subsystem("inner")
    inner.add("g1", blocks.Gain(2.0))
    inner.add("g2", blocks.Gain(3.0))
    inner.add("s", blocks.Sum("++"))
    inner.connect("g1", "s.in1")
    inner.connect("g2", "s.in2")
    inner.add_input("u", "g1", "g2")
    inner.add_output("y", "s")
    mid = Subsystem("mid")
    mid.add("inner", inner)
    mid.add_input("u", "inner.u")
    mid.add_output("y", "inner.y")
    d = Diagram("top")
    d.add("c", blocks.Constant(1.5))
    d.add("mid", mid)
    d.connect("c", "mid.u")
    r = simulate(d, t_final=1.0, solver="rk4", dt=0.5)
    assert r["mid.y"][-1] == pytest.approx(5 * 1.5)
    assert r["mid/inner/g2.out"][-1] == pytest.approx(4.5)
    assert r["mid/inner.y"][-1] == pytest.approx(7.5)


def test_connection_from_a_path_inside_a_subsystem():
    d = two_lags_as_subsystems()
    d.add("probe", blocks.Gain(1.0))
    d.connect("a/gain.out", "probe")
    r = simulate(d, t_final=1.0, solver="rk4", dt=0.1)
    assert np.array_equal(r["probe.out"], r["a/gain.out"])


def test_unknown_subsystem_port_names_the_nearest():
    d = two_lags_as_subsystems()
    d.add("g", blocks.Gain(1.0))
    d.connect("a.yy", "g")
    with pytest.raises(DiagramError) as err:
        d.compile()
    assert "block 'a' (Subsystem) has no output 'yy'. Did you mean 'y'?" in str(err.value)
