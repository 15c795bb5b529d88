"""Mistakes are refused where they are made, before any solve: a Python API wire at
`connect()`, a diagram's `log` at compile, `linearize`'s names before its operating point
is solved or run to. Each expected message is the one compile/the loader gives (its
text is quoted from flatten.find_endpoint and Model.signal)."""

import importlib

import pytest

import blocks
from blocksim import Diagram, DiagramError, LinearizationError, Subsystem, linearize, simulate
from engine_helpers import first_order_lag_loop


def test_a_wire_to_a_missing_port_is_refused_at_connect_and_not_stored():
    d = Diagram("d")
    d.add("u", blocks.Step())
    d.add("g", blocks.Gain(2.0))
    with pytest.raises(DiagramError) as err:
        d.connect("u", "g.in2")
    assert str(err.value) == "in diagram 'd': block 'g' (Gain) has no input 'in2'. Did you mean 'in'?"
    assert d.wires == [] and d.graph.number_of_edges() == 0


def test_a_wire_from_an_unknown_block_is_refused_at_connect_with_its_file_line():
    d = first_order_lag_loop()
    with pytest.raises(DiagramError) as err:
        d.connect("yy", "y", origin="f.yaml:7")
    assert str(err.value) == ("f.yaml:7: in diagram 'lag': connection from unknown block "
                              "'yy'. Did you mean 'y'?")


def test_one_bad_destination_stores_none_of_the_wire():
    d = Diagram("d")
    d.add("u", blocks.Step())
    d.add("a", blocks.Terminator())
    with pytest.raises(DiagramError, match="unknown block 'b'"):
        d.connect("u", "a", "b")
    assert d.wires == []


def test_a_subsystem_port_declared_after_the_wire_still_works():
    # the builder allows exporting a subsystem's port after the outer wire names it
    d = Diagram("d")
    d.add("u", blocks.Constant(3.0))
    sub = d.add("s", Subsystem("s"))
    d.connect("u", "s.x")
    sub.add("g", blocks.Gain(2.0))
    sub.add_input("x", "g")
    sub.add_output("y", "g")
    d.add("sink", blocks.Terminator())
    d.connect("s.y", "sink")
    r = simulate(d, t_final=1.0, solver="rk4", dt=0.5)
    assert r["s.y"][-1] == 6.0     # 2 · 3


def test_a_subsystem_port_never_declared_is_refused_at_compile():
    d = Diagram("d")
    d.add("u", blocks.Constant(3.0))
    d.add("s", Subsystem("s"))
    d.connect("u", "s.x")
    with pytest.raises(DiagramError) as err:
        d.compile()
    assert str(err.value) == ("in diagram 'd': block 's' (Subsystem) has no input 'x'. "
                              "It has no inputs.")


def test_a_python_diagrams_log_is_checked_at_compile():
    d = first_order_lag_loop()
    d.log = ["y.ot"]
    with pytest.raises(DiagramError) as err:
        d.compile()
    assert str(err.value) == "log: no signal 'y.ot' in diagram 'lag'. Did you mean 'y.out'?"


def test_linearize_names_are_checked_before_the_operating_point(monkeypatch):
    model = first_order_lag_loop().compile()

    def no_solve(*args):
        raise AssertionError("the operating point was computed before the names were checked")
    monkeypatch.setattr(importlib.import_module("blocksim.linear.linearize"), "operating_point",
                        no_solve)
    for kwargs, message in [
            (dict(inputs=["y.ot"], outputs=["y.out"]), "no signal 'y.ot'"),
            (dict(inputs=["y.out"], outputs=["yy.out"]), "no signal 'yy.out'"),
            (dict(inputs=["y.out"], outputs=["y.out"], open_loops=["y.o"]), "no signal 'y.o'")]:
        for at in (None, "steady", 2.0):
            with pytest.raises(LinearizationError) as err:
                linearize(model, at=at, **kwargs)
            assert message in str(err.value) and "Did you mean 'y.out'?" in str(err.value)
