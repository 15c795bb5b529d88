"""Names: line breaks and other control characters are refused, duplicate logs too.

Expected values are the exact messages (a name rule: letters, digits and '_', starting
with a letter or '_'; Python's `$` let a final line break through).
"""

import textwrap

import pytest

import blocks
from blocksim import Diagram, DiagramError, ParameterError, Subsystem, load
from blocksim.files.loader import DiagramFileError

BAD_NAMES = ["c\n", "c\r", "a\tb", "a\x00", "\nc", "c\x1b"]


@pytest.mark.parametrize("name", BAD_NAMES)
def test_diagram_add_refuses_control_characters(name):
    with pytest.raises(DiagramError) as err:
        Diagram("d").add(name, blocks.Gain())
    assert str(err.value) == (f"invalid block name {name!r}: use letters, digits and '_', "
                              f"starting with a letter or '_'")


@pytest.mark.parametrize("name", BAD_NAMES)
def test_exported_ports_refuse_control_characters(name):
    sub = Subsystem("s")
    sub.add("g", blocks.Gain())
    for export in (lambda: sub.add_input(name, "g"), lambda: sub.add_output(name, "g")):
        with pytest.raises(DiagramError) as err:
            export()
        assert str(err.value) == (f"invalid port name {name!r}: use letters, digits and '_', "
                                  f"starting with a letter or '_'")


def write(tmp_path, text):
    path = tmp_path / "names.yaml"
    path.write_text(textwrap.dedent(text))
    return str(path)


def test_a_file_refuses_a_block_name_with_a_line_break(tmp_path):
    path = write(tmp_path, """
        blocks:
          "c\\n": {type: Gain}
        """)
    with pytest.raises(DiagramFileError) as err:
        load(path)
    assert str(err.value) == (f"{path}:3: invalid block name 'c\\n': use letters, digits and "
                              f"'_', starting with a letter or '_'")


def test_a_file_refuses_an_exported_port_with_a_line_break(tmp_path):
    path = write(tmp_path, """
        blocks:
          sub:
            type: Subsystem
            blocks:
              g: {type: Gain}
            inputs:
              "u\\n": g
            outputs:
              y: g
        """)
    with pytest.raises(DiagramFileError) as err:
        load(path)
    assert str(err.value) == (f"{path}:8: invalid port name 'u\\n': use letters, digits and "
                              f"'_', starting with a letter or '_'")


def test_a_file_refuses_a_parameter_name_with_a_line_break(tmp_path):
    path = write(tmp_path, """
        parameters:
          "k\\n": 1
        """)
    with pytest.raises(DiagramFileError) as err:
        load(path)
    assert str(err.value) == (f"{path}:3: invalid parameter name 'k\\n': use letters, digits "
                              f"and '_'")


def test_a_scope_name_with_a_line_break_is_refused():
    with pytest.raises(ParameterError) as err:
        blocks.Scope(name="y\n")
    assert str(err.value) == ("Scope: parameter 'name' must be printable text without line "
                              "breaks or other control characters, got 'y\\n'")


def test_two_scopes_logging_under_one_name_are_refused():
    d = Diagram("d")
    d.add("s", blocks.Sine())
    d.add("a", blocks.Scope(name="y"))
    d.add("b", blocks.Scope(name="y"))
    d.connect("s", "a", "b")
    with pytest.raises(DiagramError) as err:
        d.compile()
    assert str(err.value) == ("two blocks log under the name 'y': 'a' (Scope) and 'b' (Scope); "
                              "give each its own name")


def test_a_scope_named_as_another_scopes_path_is_refused_in_a_file(tmp_path):
    path = write(tmp_path, """
        blocks:
          s: {type: Sine}
          a: {type: Scope}
          b: {type: Scope, name: a}
        connections:
          - s -> a, b
        """)
    with pytest.raises(DiagramError) as err:
        load(path).compile()
    assert str(err.value) == (f"two blocks log under the name 'a': 'a' (Scope at {path}:4) "
                              f"and 'b' (Scope at {path}:5); give each its own name")
