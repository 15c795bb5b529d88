"""Every diagram-file error names the file and the line of the offending entry."""

import textwrap

import pytest

import blocks
import blocksim
from blocksim import Block, Number, Param
from blocksim.files.loader import DiagramFileError
from blocksim.registry import register

MSD = textwrap.dedent("""\
    name: msd
    parameters:
      m: 1.0
      k: 4.0
    blocks:
      u:   {type: Sine}
      sum: {type: Sum, signs: "+-"}
      acc: {type: Gain, gain: 1 / m}
      v:   {type: Integrator}
      x:   {type: Integrator}
      k:   {type: Gain, gain: k}
    connections:
      - u -> sum.in1
      - k -> sum.in2
      - sum -> acc -> v -> x
      - x -> k
    simulation: {t_final: 10, solver: rk45}
    log: [x.out]
    """)


@register
class LoaderTestValve(Block):
    """A block with a required parameter (for the missing-parameter message)."""

    tau = Param(Number(min=0, min_exclusive=True), doc="time constant", unit="s")
    gain = Param(Number(), 1.0, "gain", unit="1")

    def setup(self):
        self.add_input("in")
        self.add_output("out")

    def outputs(self, t, u, x, d):
        return self.gain * u[0]


def load_text(tmp_path, text, name="d.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return blocksim.load(str(path))


def error_of(tmp_path, text, name="d.yaml"):
    with pytest.raises(DiagramFileError) as info:
        load_text(tmp_path, text, name)
    return info.value


def line_of(text, fragment):
    """1-based line of the first line containing `fragment` (found independently)."""
    return 1 + next(i for i, s in enumerate(text.splitlines()) if fragment in s)


def test_the_base_file_loads():
    assert isinstance(DiagramFileError("x"), blocksim.BlocksimError)


def test_yaml_syntax_error(tmp_path):
    text = MSD.replace('sum: {type: Sum, signs: "+-"}', 'sum: {type: Sum signs: "+-"}')
    err = error_of(tmp_path, text)
    assert err.file.endswith("d.yaml") and err.line == line_of(text, "sum: {type")
    assert str(err).startswith(f"{err.file}:{err.line}: YAML syntax error")


def test_unknown_block_type_names_the_nearest(tmp_path):
    text = MSD.replace("acc: {type: Gain", "acc: {type: Gian")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "acc:")
    assert err.reason == "block 'acc': unknown block type 'Gian'. Did you mean 'Gain'?"


def test_unknown_parameter_lists_the_valid_ones(tmp_path):
    text = MSD.replace("gain: 1 / m", "gian: 1 / m")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "gian")
    assert err.reason == ("block 'acc' (Gain): unknown parameter 'gian'. Did you mean 'gain'? "
                          "Gain's parameters: gain, multiplication.")


def test_missing_parameter_lists_the_valid_ones(tmp_path):
    text = MSD.replace("acc: {type: Gain, gain: 1 / m}", "acc: {type: LoaderTestValve}")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "acc:")
    assert err.reason == ("block 'acc' (LoaderTestValve): missing required parameter 'tau' "
                          "(time constant). LoaderTestValve's parameters: tau, gain.")


def test_bad_parameter_value_keeps_the_blocks_message(tmp_path):
    text = MSD.replace('signs: "+-"', 'signs: "+x"')
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "sum:")
    assert err.reason == ("block 'sum': Sum: parameter 'signs' must be a string of '+' and '-', "
                          "got '+x'")


@pytest.mark.parametrize("expression, message", [
    ("__import__('os')",
     "the name '__import__' is not allowed in expression \"__import__('os')\""),
    ("m.real", "attribute access '.real' is not allowed in expression 'm.real'"),
    ("1 / mass", "unknown name 'mass' in expression '1 / mass'."),
    ("open('x')", "unknown function 'open' in expression \"open('x')\"."),
])
def test_expressions_that_are_not_allowed(tmp_path, expression, message):
    text = MSD.replace("gain: 1 / m", f'gain: "{expression}"')
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "acc:")
    assert err.reason.startswith(f"block 'acc' (Gain) parameter 'gain': {message}")


def test_parameter_expression_error_points_at_the_parameter(tmp_path):
    text = MSD.replace("k: 4.0", "k: sqrt(m) * n")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "k: sqrt")
    assert err.reason.startswith("parameter 'k': unknown name 'n' in expression 'sqrt(m) * n'")


def test_connection_to_a_block_that_does_not_exist(tmp_path):
    text = MSD.replace("- x -> k", "- x -> kk")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "x -> kk")
    assert err.reason == "connection to unknown block 'kk'. Did you mean 'k'?"


def test_connection_to_a_port_that_does_not_exist(tmp_path):
    text = MSD.replace("- k -> sum.in2", "- k -> sum.in3")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "sum.in3")
    assert err.reason == "block 'sum' (Sum) has no input 'in3'. Did you mean 'in2' or 'in1'?"


def test_connection_from_an_unnamed_port_of_a_multi_output_block(tmp_path):
    text = MSD.replace("- u -> sum.in1", "- u -> sum")
    err = error_of(tmp_path, text)
    assert err.reason == ("block 'sum' (Sum) has inputs in1, in2; name the port as "
                          "'sum.<port>'")


def test_duplicate_block_name(tmp_path):
    # plain YAML would keep the second 'v' silently
    text = MSD.replace("  x:   {type: Integrator}", "  v:   {type: Integrator}")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "  v:   {type: Integrator}") + 1
    assert err.reason == ("duplicate key 'v' (first written at line "
                          f"{line_of(text, '  v:   {type: Integrator}')}); YAML would silently "
                          "keep only the last")


def test_included_file_missing(tmp_path):
    text = MSD.replace("  k:   {type: Gain, gain: k}", "  k:   {include: parts/spring.yaml}")
    err = error_of(tmp_path, text)
    assert err.file.endswith("d.yaml") and err.line == line_of(text, "include:")
    assert err.reason == f"included file '{tmp_path / 'parts' / 'spring.yaml'}' not found"


def test_included_file_that_includes_itself_directly_and_through_another(tmp_path):
    (tmp_path / "a.yaml").write_text("blocks:\n  inner: {include: b.yaml}\n")
    (tmp_path / "b.yaml").write_text("blocks:\n  again: {include: a.yaml}\n")
    err = error_of(tmp_path, "blocks:\n  s: {include: a.yaml}\n", "top.yaml")
    assert err.file == str(tmp_path / "b.yaml") and err.line == 2
    assert err.reason == "block 'again': 'a.yaml' includes itself (top.yaml -> a.yaml -> b.yaml -> a.yaml)"
    (tmp_path / "self.yaml").write_text("blocks:\n  me: {include: self.yaml}\n")
    err = error_of(tmp_path, "blocks:\n  s: {include: self.yaml}\n", "top.yaml")
    assert err.reason == "block 'me': 'self.yaml' includes itself (top.yaml -> self.yaml -> self.yaml)"


def test_included_file_parameter_that_it_does_not_have(tmp_path):
    (tmp_path / "lag.yaml").write_text(textwrap.dedent("""\
        parameters: {tau: 1.0}
        inputs: {u: [g]}
        outputs: {y: g}
        blocks:
          g: {type: Gain, gain: 1 / tau}
        """))
    text = "blocks:\n  s:\n    include: lag.yaml\n    parameters: {tua: 2.0}\n"
    err = error_of(tmp_path, text)
    assert err.line == 4
    assert err.reason == "included subsystem 's' (lag.yaml) has no parameter 'tua'. Did you mean 'tau'?"


def test_error_inside_an_included_file_names_that_file(tmp_path):
    (tmp_path / "lag.yaml").write_text("blocks:\n  g: {type: Gain, gain: 1 / tau}\n")
    err = error_of(tmp_path, "blocks:\n  s: {include: lag.yaml}\n")
    assert err.file == str(tmp_path / "lag.yaml") and err.line == 2
    assert "unknown name 'tau'" in err.reason


def test_unknown_override(tmp_path):
    path = tmp_path / "d.yaml"
    path.write_text(MSD)
    with pytest.raises(DiagramFileError) as info:
        blocksim.load(str(path), {"acc.gian": 2})
    assert info.value.reason == ("--set acc.gian: block 'acc' has no parameter 'gian'. "
                                 "Did you mean 'gain'?")
    with pytest.raises(DiagramFileError) as info:
        blocksim.load(str(path), {"ac.gain": 2})
    assert info.value.reason == "--set ac.gain: no block or subsystem 'ac'. Did you mean 'acc'?"
    with pytest.raises(DiagramFileError) as info:
        blocksim.load(str(path), {"mm": 2})
    assert info.value.reason.startswith("--set mm: the diagram has no parameter 'mm'")


def test_simulation_and_log_errors(tmp_path):
    err = error_of(tmp_path, MSD.replace("solver: rk45", "solvr: rk45"))
    assert err.reason == "unknown simulation setting 'solvr'. Did you mean 'solver'?"
    assert err.line == line_of(MSD, "simulation:")
    err = error_of(tmp_path, MSD.replace("solver: rk45", "solver: rk54"))
    assert err.reason.startswith("unknown solver 'rk54'. Did you mean")
    err = error_of(tmp_path, MSD.replace("log: [x.out]", "log: [x.outt]"))
    assert err.reason == "block 'x' (Integrator) has no output 'outt'. Did you mean 'out'?"
    assert err.line == line_of(MSD, "log:")


def test_code_cannot_come_from_a_file(tmp_path):
    text = MSD.replace("acc: {type: Gain, gain: 1 / m}", "acc: {type: SFunction, output: 'u[0]'}")
    err = error_of(tmp_path, text)
    assert err.reason.startswith("block 'acc' (SFunction) parameter 'output' takes a Python "
                                 "callable, which a diagram file cannot hold")


def test_inner_inputs_are_not_wired_by_path(tmp_path):
    text = textwrap.dedent("""\
        blocks:
          one: {type: Constant}
          s:
            type: Subsystem
            blocks: {g: {type: Gain}}
            inputs: {u: [g]}
            outputs: {y: g}
        connections:
          - one -> s/g
        """)
    err = error_of(tmp_path, text)
    assert err.line == 9
    assert err.reason == ("connection to 's/g': an inner input is fed through its subsystem's "
                          "exported input, not by its path")


NESTED = textwrap.dedent("""\
    blocks:
      s:
        type: Subsystem
        blocks: {gain: {type: Gain}}
        inputs: {u: [gain]}
        outputs: {y: gain}
      sink: {type: Terminator}
    connections:
      - s/gian.out -> sink
    """)


def test_a_file_and_the_python_api_report_a_bad_path_alike(tmp_path):
    # One resolver (flatten.find_endpoint) for both: the loader's message at the line,
    # and connect()'s (compile's) after the place, are the same text.
    err = error_of(tmp_path, NESTED)
    assert err.line == 9
    assert err.reason == "connection from unknown block 's/gian'. Did you mean 'gain'?"
    d = blocksim.Diagram("api")
    s = d.add("s", blocksim.Subsystem("s"))
    s.add("gain", blocks.Gain())
    s.add_input("u", "gain")
    s.add_output("y", "gain")
    d.add("sink", blocks.Terminator())
    with pytest.raises(blocksim.DiagramError) as info:   # at connect(), compile's message
        d.connect("s/gian.out", "sink")
    assert str(info.value) == ("in diagram 'api': connection from unknown block 's/gian'. "
                               "Did you mean 'gain'?")


@pytest.mark.parametrize("text, message", [
    ("", "the file is empty"),
    ("- a\n- b\n", "a diagram file must be a mapping of sections"),
    ("blocks: [a, b]\n", "'blocks' must be a mapping, got a list"),
    ("blocks:\n  a: 3\n", "block 'a' must be a mapping with a 'type' (or an 'include'), got 3"),
    ("blocks:\n  2a: {type: Gain}\n", "invalid block name '2a'"),
    ("parameters: {m: 1" + "0" * 400 + "}\n", "parameter 'm': the number 1000"),
    ("name: x\nblokcs: {}\n", "unknown key 'blokcs' in the diagram file. Did you mean 'blocks'?"),
])
def test_malformed_files(tmp_path, text, message):
    assert message in error_of(tmp_path, text).reason


# ---- origin unconnected (was test_found_origin_unconnected.py) ----
# Found while testing diagram files: compile's 'unconnected input' error does not say
# where the block was declared, although the block's origin ('file:line') is known
# (CompiledBlock.origin); DESIGN.md asks every error to name the YAML file and line.
# Fixed: compile names a block with its origin wherever it names the block.


def test_unconnected_input_error_names_the_file_and_line(tmp_path):
    path = tmp_path / "open.yaml"
    path.write_text("blocks:\n  g: {type: Gain}\n")
    with pytest.raises(blocksim.DiagramError) as info:
        blocksim.load(str(path)).compile()
    assert f"{path}:2" in str(info.value)
