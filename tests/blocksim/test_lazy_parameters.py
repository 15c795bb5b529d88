"""A derived parameter that nothing reads is no error: `b: 1 / a` with a = 0 loads while no
block or parameter uses b, and fails, naming b's line and why, where one does. A typo or a
refused construct is still an error at once (a parameter nobody uses should still be
right)."""

import textwrap

import pytest

import blocksim
from blocksim.files.dumper import dumps
from blocksim.files.loader import DiagramFileError

TEMPLATE = """\
    parameters:
      a: 0.0
      b: 1 / a
      c: 2 * b
    blocks:
      k: {type: Constant, value: VALUE}
      s: {type: Terminator}
    connections:
      - k -> s
    """


def _write(tmp_path, value, template=TEMPLATE):
    path = tmp_path / "d.yaml"
    path.write_text(textwrap.dedent(template).replace("VALUE", value))
    return str(path)


def test_an_unused_parameter_that_cannot_be_evaluated_is_no_error(tmp_path):
    path = _write(tmp_path, "a + 3")
    r = blocksim.simulate(blocksim.load(path), t_final=1.0, solver="rk4", dt=0.5)
    assert r["k.out"][-1] == 3.0


def test_the_error_comes_where_the_parameter_is_read(tmp_path):
    path = _write(tmp_path, "c")
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(path)
    # c reads b (line 3), which failed: both places are named, the block's line first
    assert err.value.line == 6
    assert err.value.reason == (
        f"block 'k' (Constant) parameter 'value': parameter 'c' ({path}:4): parameter 'b' "
        f"({path}:3): cannot evaluate '1 / a': ZeroDivisionError: float division by zero")


def test_a_set_that_makes_it_computable_works(tmp_path):
    path = _write(tmp_path, "b")
    assert blocksim.load(path, {"a": 4.0}).blocks["k"].value == 0.25


@pytest.mark.parametrize("text, reason", [
    ("1 / aa", "unknown name 'aa' in expression '1 / aa'. Did you mean 'a'?"),
    ("1 +", "invalid expression '1 +': invalid syntax"),
])
def test_a_typo_in_an_unused_parameter_is_still_an_error_at_once(tmp_path, text, reason):
    path = _write(tmp_path, "a", TEMPLATE.replace("1 / a", text))
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(path)
    assert err.value.line == 3 and err.value.reason == f"parameter 'b': {reason}"


def test_dump_keeps_the_unevaluated_parameters_text(tmp_path):
    path = _write(tmp_path, "a + 3")
    text = dumps(blocksim.load(path))
    assert "b: 1 / a" in text and "c: 2 * b" in text
    again = tmp_path / "again.yaml"
    again.write_text(text)
    assert blocksim.load(str(again)).blocks["k"].value == 3.0
