"""Goto/From tags: wireless connections, scoped as Simulink's tag visibility.

Expected values: a tagged pair must behave exactly as a wire (the same diagram wired
directly gives bit-identical results) and analytic solutions (2·sin t, e^−t); the
errors are exact messages.
"""

import textwrap

import numpy as np
import pytest

import blocks
from blocksim import Diagram, DiagramError, Subsystem, load, simulate

RUN = dict(t_final=1.0, solver="rk4", dt=0.01)


def doubled_sine(tagged: bool) -> Diagram:
    d = Diagram("tags")
    d.add("s", blocks.Sine())
    d.add("k", blocks.Gain(2.0))
    if tagged:
        d.add("g", blocks.Goto("sig"))
        d.add("f", blocks.From("sig"))
        d.connect("s", "g")
        d.connect("f", "k")
    else:
        d.connect("s", "k")
    return d


def test_a_tagged_pair_is_a_wire():
    tagged, wired = simulate(doubled_sine(True), **RUN), simulate(doubled_sine(False), **RUN)
    np.testing.assert_array_equal(tagged["k.out"], wired["k.out"])
    np.testing.assert_allclose(tagged["k.out"], 2 * np.sin(tagged.t), atol=1e-12)
    np.testing.assert_array_equal(tagged["f.out"], tagged["s.out"])   # the From's name stays


def test_feedback_through_tags_decays_as_exp():
    """x' = −x, the loop closed by a Goto of x and a From feeding the Gain."""
    d = Diagram("decay")
    d.add("x", blocks.Integrator(1.0))
    d.add("send", blocks.Goto("x"))
    d.add("read", blocks.From("x"))
    d.add("k", blocks.Gain(-1.0))
    d.connect("x", "send")
    d.connect("read", "k")
    d.connect("k", "x")
    r = simulate(d, t_final=1.0, solver="rk45", rtol=1e-10, atol=1e-12)
    assert r["x.out"][-1] == pytest.approx(np.exp(-1.0), abs=1e-9)


def inner_reader(tag="sig"):
    sub = Subsystem("inner")
    sub.add("f", blocks.From(tag))
    sub.add_output("y", "f")
    return sub


def with_top_goto(visibility):
    d = Diagram("scopes")
    d.add("s", blocks.Sine())
    d.add("g", blocks.Goto("sig", visibility=visibility))
    d.add("sub", inner_reader())
    d.add("k", blocks.Gain(2.0))
    d.connect("s", "g")
    d.connect("sub.y", "k")
    return d


def test_a_local_goto_is_not_seen_inside_a_subsystem():
    with pytest.raises(DiagramError) as err:
        with_top_goto("local").compile()
    assert str(err.value) == (
        "From 'sub/f' (tag 'sig'): no Goto with this tag in subsystem 'sub', nor a scoped one "
        "around it, nor a global one (a Goto is local to its subsystem unless its visibility "
        "is 'scoped' or 'global').")


@pytest.mark.parametrize("visibility", ["scoped", "global"])
def test_scoped_and_global_gotos_reach_into_subsystems(visibility):
    r = simulate(with_top_goto(visibility), **RUN)
    np.testing.assert_allclose(r["k.out"], 2 * np.sin(r.t), atol=1e-12)
    np.testing.assert_array_equal(r["sub.y"], r["s.out"])


def test_a_global_goto_reaches_a_sibling_subsystem():
    d = Diagram("siblings")
    send = Subsystem("send")
    send.add("s", blocks.Sine())
    send.add("g", blocks.Goto("sig", visibility="global"))
    send.connect("s", "g")
    d.add("a", send)
    d.add("b", inner_reader())
    d.add("k", blocks.Gain(2.0))
    d.connect("b.y", "k")
    r = simulate(d, **RUN)
    np.testing.assert_allclose(r["k.out"], 2 * np.sin(r.t), atol=1e-12)


def test_the_nearest_goto_wins():
    """A From sees its own subsystem's Goto before a scoped one around it."""
    d = with_top_goto("scoped")
    inner = d.blocks["sub"]
    inner.add("c", blocks.Constant(5.0))
    inner.add("g", blocks.Goto("sig"))
    inner.connect("c", "g")
    r = simulate(d, **RUN)
    np.testing.assert_array_equal(r["k.out"], np.full(len(r.t), 10.0))


def test_two_gotos_of_one_tag_in_one_subsystem_are_refused():
    d = doubled_sine(True)
    d.add("g2", blocks.Goto("sig"))
    d.connect("k", "g2")
    with pytest.raises(DiagramError) as err:
        d.compile()
    assert str(err.value) == "two Gotos with tag 'sig' in the top level: 'g' and 'g2'"


def test_two_global_gotos_of_one_tag_are_refused():
    d = Diagram("globals")
    for name in ("a", "b"):
        sub = Subsystem(name)
        sub.add("s", blocks.Sine())
        sub.add("g", blocks.Goto("sig", visibility="global"))
        sub.connect("s", "g")
        d.add(name, sub)
    with pytest.raises(DiagramError) as err:
        d.compile()
    assert str(err.value) == "two global Gotos with tag 'sig': 'a/g' and 'b/g'"


def test_a_from_without_goto_names_the_tags_it_could_mean():
    d = doubled_sine(True)
    d.add("f2", blocks.From("sgi"))
    d.add("t", blocks.Terminator())
    d.connect("f2", "t")
    with pytest.raises(DiagramError) as err:
        d.compile()
    assert str(err.value).startswith(
        "From 'f2' (tag 'sgi'): no Goto with this tag in the top level, nor a scoped one around "
        "it, nor a global one")
    assert "'sig'" in str(err.value)    # did you mean


def test_tags_relayed_through_a_from_goto_pair():
    d = doubled_sine(True)
    d.add("relay_in", blocks.From("sig"))
    d.add("relay_out", blocks.Goto("again"))
    d.add("f2", blocks.From("again"))
    d.add("k2", blocks.Gain(3.0))
    d.connect("relay_in", "relay_out")
    d.connect("f2", "k2")
    r = simulate(d, **RUN)
    np.testing.assert_allclose(r["k2.out"], 3 * np.sin(r.t), atol=1e-12)


def test_tags_in_a_loop_with_no_block_are_refused():
    d = Diagram("tag_loop")
    d.add("fa", blocks.From("a"))
    d.add("gb", blocks.Goto("b"))
    d.add("fb", blocks.From("b"))
    d.add("ga", blocks.Goto("a"))
    d.connect("fa", "gb")
    d.connect("fb", "ga")
    with pytest.raises(DiagramError) as err:
        d.compile()
    assert str(err.value) == "From/Goto tags form a loop with no block in it: 'fa' -> 'fb' -> 'fa'"


def test_a_goto_without_input_is_refused():
    d = Diagram("open")
    d.add("g", blocks.Goto("sig"))
    with pytest.raises(DiagramError) as err:
        d.compile()
    assert str(err.value) == ("unconnected input 'g.in' (Goto, tag 'sig'); connect the signal "
                              "it sends")


def test_a_tag_must_be_a_name():
    with pytest.raises(Exception) as err:
        blocks.Goto("a b")
    assert str(err.value) == ("Goto: parameter 'tag' must be a name (letters, digits and '_', "
                              "starting with a letter or '_'), got 'a b'")


def write(tmp_path, text):
    path = tmp_path / "tags.yaml"
    path.write_text(textwrap.dedent(text))
    return str(path)


def test_tags_from_a_file(tmp_path):
    path = write(tmp_path, """
        blocks:
          s: {type: Sine}
          g: {type: Goto, tag: sig, visibility: scoped}
          sub:
            type: Subsystem
            blocks:
              f: {type: From, tag: sig}
              k: {type: Gain, gain: 2.0}
            connections:
              - f -> k
            outputs:
              y: k
          t: {type: Terminator}
        connections:
          - s -> g
          - sub.y -> t
        log: [sub.y, sub/f.out]
        """)
    r = simulate(load(path), **RUN)
    np.testing.assert_allclose(r["sub.y"], 2 * np.sin(r.t), atol=1e-12)
    np.testing.assert_array_equal(r["sub/f.out"], np.sin(r.t))


def test_a_from_without_goto_in_a_file_names_its_line(tmp_path):
    path = write(tmp_path, """
        blocks:
          f: {type: From, tag: speed}
          t: {type: Terminator}
        connections:
          - f -> t
        """)
    with pytest.raises(DiagramError) as err:
        load(path).compile()
    assert str(err.value).startswith(f"{path}:3: From 'f' (tag 'speed'): no Goto with this tag")


def test_tags_survive_a_dump_and_reload(tmp_path):
    """Written back by dump, the file gives bit-identical results."""
    from blocksim.files.dumper import dump
    d = with_top_goto("scoped")
    again = load(dump(d, str(tmp_path / "again.yaml")))
    np.testing.assert_array_equal(simulate(again, **RUN)["k.out"], simulate(d, **RUN)["k.out"])
