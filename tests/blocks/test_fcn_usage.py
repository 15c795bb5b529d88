"""Fcn as people use it: it reads the diagram file's parameters (so --set reaches them),
and the compile-time shape probe does not refuse an expression singular at a probe point.

Expected values are the expressions evaluated by hand on the constant inputs."""

import textwrap

import numpy as np
import pytest

import blocks
import blocksim
from blocksim import ParameterError, simulate

from stdlib_helpers import run

DIAGRAM = """
    name: fcn_reads_parameters
    parameters:
      k: 3.0
      offset: [1.0, 2.0]
    blocks:
      c: {type: Constant, value: 2.0}
      f: {type: Fcn, expression: "k * u + offset"}
    connections:
      - c -> f
    """


def write(tmp_path, text):
    path = tmp_path / "fcn.yaml"
    path.write_text(textwrap.dedent(text))
    return str(path)


def last(diagram, name="f.out"):
    return simulate(diagram, t_final=1.0, solver="rk4", dt=0.5)[name][-1]


def test_fcn_reads_the_files_parameters(tmp_path):
    path = write(tmp_path, DIAGRAM)
    np.testing.assert_array_equal(last(blocksim.load(path)), [3.0 * 2.0 + 1.0, 3.0 * 2.0 + 2.0])


def test_set_reaches_a_parameter_the_fcn_reads(tmp_path):
    """Before: `--set k=8` gave "unknown name 'k'" (issue 11 item 7)."""
    path = write(tmp_path, DIAGRAM)
    diagram = blocksim.load(path, overrides={"k": "8", "offset": "[0, -1]"})
    np.testing.assert_array_equal(last(diagram), [16.0, 15.0])


def test_the_blocks_own_parameters_take_precedence(tmp_path):
    path = write(tmp_path, DIAGRAM.replace('expression: "k * u + offset"',
                                           'expression: "k * u + offset", parameters: {k: 10}'))
    np.testing.assert_array_equal(last(blocksim.load(path)), [21.0, 22.0])


def test_a_dumped_fcn_reads_the_dumped_files_parameters(tmp_path):
    """dump does not freeze the file's parameters into the block: --set on the dumped
    file still reaches the expression."""
    path = write(tmp_path, DIAGRAM)
    copy = tmp_path / "copy.yaml"
    blocksim.dump(blocksim.load(path), copy)
    assert "diagram_parameters" not in copy.read_text()
    np.testing.assert_array_equal(last(blocksim.load(str(copy), overrides={"k": "-1"})),
                                  [-1.0, 0.0])


def test_unknown_names_are_still_refused_naming_file_and_line(tmp_path):
    path = write(tmp_path, DIAGRAM.replace("k * u", "kk * u"))
    with pytest.raises(blocksim.BlocksimError,
                       match=r"fcn.yaml:8: block 'f': Fcn: parameter 'expression' is not valid: "
                             r"unknown name 'kk'.*Did you mean 'k'"):
        blocksim.load(path)


def test_a_diagram_parameter_cannot_be_given_on_the_block(tmp_path):
    path = write(tmp_path, DIAGRAM.replace('expression: "k * u + offset"',
                                           'expression: "u", diagram_parameters: {k: 1}'))
    with pytest.raises(blocksim.BlocksimError,
                       match=r"fcn.yaml:8: block 'f' \(Fcn\): parameter 'diagram_parameters' is "
                             r"filled in from the file's 'parameters:'; it cannot be given"):
        blocksim.load(path)


def test_python_api_without_parameters_still_refuses_unknown_names():
    with pytest.raises(ParameterError, match=r"unknown name 'k'"):
        blocks.Fcn("k * u")


@pytest.mark.parametrize("value, shape", [(5.0, ()), ([5.0, 3.0, -2.0], (3,))])
def test_probe_singular_at_one_does_not_decide_the_shape(value, shape):
    """1/(u-1) is singular at the probe's first value (1); fed 5 it is 1/4 (issue 11 item 7)."""
    r = run({"c": blocks.Constant(value), "f": blocks.Fcn("1 / (u - 1)")}, [("c", "f")], 1.0,
            solver="rk4", dt=0.5)
    assert r["f.out"].shape[1:] == shape
    np.testing.assert_array_equal(r["f.out"][-1], 1.0 / (np.array(value) - 1.0))


def test_an_expression_that_fails_at_every_probe_is_a_shape_error():
    with pytest.raises(blocksim.ShapeError, match=r"Fcn: cannot evaluate 'u\[3\]' for an input "
                                                  r"of shape \(2,\)"):
        run({"c": blocks.Constant([1.0, 2.0]), "f": blocks.Fcn("u[3]")}, [("c", "f")], 1.0)
