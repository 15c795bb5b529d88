"""Every attack of issue 16 item 2 is refused by a documented limit, before the work.

The expected messages are the limits of blocksim/limits.py (docs/diagram-format.md,
"Limits"): each names the limit that stopped the file, which proves the check ran
before the expansion or allocation it bounds (e.g. 10^12 elements are never allocated:
the message gives the count computed from the shapes alone).
"""

import os

import numpy as np
import pytest

import blocksim
from blocksim import limits
from blocksim.files.loader import DiagramFileError

CONSTANT = "blocks:\n  c: {type: Constant, value: 1.0}\n"


def write(folder, name, text):
    path = folder / name
    path.write_text(text)
    return str(path)


def refused(path, **kw) -> DiagramFileError:
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(path, **kw)
    return err.value


# ---- YAML ------------------------------------------------------------------------------
def test_alias_expansion_across_many_anchors(tmp_path):
    # a 1-KB file that expands to 50 × 9^6 = 26,572,050 numbers
    lines = ["a0: &a0 [" + ", ".join("1" for _ in range(9)) + "]"]
    lines += [f"a{i}: &a{i} [" + ", ".join(f"*a{i - 1}" for _ in range(9)) + "]" for i in range(1, 7)]
    lines.append("x: [" + ", ".join("*a6" for _ in range(50)) + "]")
    text = "parameters:\n" + "".join(f"  {line}\n" for line in lines) + CONSTANT
    assert len(text) < 1100
    err = refused(write(tmp_path, "laughs.yaml", text))
    assert err.reason == (f"aliases ('*name', '<<') would add more than {limits.MAX_ALIAS_NODES} "
                          "nodes when expanded (see 'Limits' in docs/diagram-format.md)")


def test_inline_subsystem_alias_bomb(tmp_path):
    # 16 lines, 2^15 copies of a subsystem
    lines = ["s0: &s0 {type: Subsystem, blocks: {g: {type: Constant, value: 1.0}}}"]
    lines += [f"s{i}: &s{i} {{type: Subsystem, blocks: {{a: *s{i - 1}, b: *s{i - 1}}}}}"
              for i in range(1, 16)]
    err = refused(write(tmp_path, "bomb.yaml", "blocks:\n" + "".join(f"  {x}\n" for x in lines)))
    assert "would add more than 100000 nodes" in err.reason and err.line is not None


def test_merge_key_bomb(tmp_path):
    # each level merges the previous one twice: 2^40 entries if expanded
    lines = ["m0: &m0 {a: 1, b: 2}"]
    lines += [f"m{i}: &m{i} {{<<: [*m{i - 1}, *m{i - 1}], k{i}: 1}}" for i in range(1, 41)]
    text = "objects:\n" + "".join(f"  {x}\n" for x in lines) + CONSTANT
    err = refused(write(tmp_path, "merge.yaml", text))
    assert "would add more than 100000 nodes" in err.reason


@pytest.mark.parametrize("kind", ["flow", "block"])
def test_nesting_deeper_than_the_limit_is_refused_before_pyyaml_recurses(tmp_path, kind):
    if kind == "flow":
        text = "deep: " + "[" * 3000 + "]" * 3000 + "\n" + CONSTANT
    else:
        text = "deep:\n" + "".join("  " * i + "- \n" for i in range(1, 3000)) + CONSTANT
    err = refused(write(tmp_path, "deep.yaml", text))
    assert err.reason.startswith(f"lists and mappings are nested more than "
                                 f"{limits.MAX_YAML_DEPTH} deep")
    # flow: all on line 1; block: the 101st level is on line 101
    assert err.line == (1 if kind == "flow" else limits.MAX_YAML_DEPTH + 1)


def test_nesting_within_the_limit_is_read(tmp_path):
    text = "parameters:\n  p: " + "[" * 20 + "1" + "]" * 20 + "\n" + CONSTANT
    diagram = blocksim.load(write(tmp_path, "ok.yaml", text))
    assert np.shape(diagram.parameters["p"]) == (1,) * 20


# ---- includes and files ------------------------------------------------------------------
def test_include_diamond(tmp_path):
    # 22 files, each including the next twice: 2^21 includes if followed
    for i in range(21):
        write(tmp_path, f"f{i}.yaml", f"blocks:\n  a: {{include: f{i + 1}.yaml}}\n"
                                      f"  b: {{include: f{i + 1}.yaml}}\n")
    write(tmp_path, "f21.yaml", CONSTANT)
    err = refused(str(tmp_path / "f0.yaml"))
    # which of a/b is the 1001st include depends on the depth-first order; the limit is fixed
    assert err.reason[len("block 'a'"):].startswith(f": more than {limits.MAX_INCLUDES} includes "
                                                    "in one diagram (counted with repeats")


def test_a_small_diamond_within_the_limit_loads(tmp_path):
    for i in range(5):       # 2^5 = 32 copies of the constant
        write(tmp_path, f"f{i}.yaml", f"blocks:\n  a: {{include: f{i + 1}.yaml}}\n"
                                      f"  b: {{include: f{i + 1}.yaml}}\n")
    write(tmp_path, "f5.yaml", CONSTANT)
    model = blocksim.load(str(tmp_path / "f0.yaml")).compile()
    assert sum(1 for cb in model.blocks if cb.path.endswith("/c")) == 2 ** 5


def test_include_of_dev_zero(tmp_path):
    path = write(tmp_path, "top.yaml", "blocks:\n  z: {include: /dev/zero}\n")
    err = refused(path)
    assert err.reason.startswith("'/dev/zero' is an absolute path") and err.line == 2
    err = refused(path, allow_outside=True)
    assert err.reason == "cannot read the file: not a regular file (a diagram is read only " \
                         "from a regular file)" and err.file == "/dev/zero"


def test_include_of_a_fifo_does_not_wait(tmp_path):
    os.mkfifo(tmp_path / "pipe.yaml")
    err = refused(write(tmp_path, "top.yaml", "blocks:\n  p: {include: pipe.yaml}\n"))
    assert err.reason.startswith("cannot read the file: not a regular file")


def test_a_folder_is_not_a_diagram(tmp_path):
    (tmp_path / "sub.yaml").mkdir()
    err = refused(write(tmp_path, "top.yaml", "blocks:\n  p: {include: sub.yaml}\n"))
    assert err.reason.startswith("cannot read the file: not a regular file")


def test_a_path_with_a_nul_byte(tmp_path):
    err = refused(write(tmp_path, "top.yaml", 'blocks:\n  p: {include: "a\\0b.yaml"}\n'))
    assert err.reason == "the file name 'a\\x00b.yaml' contains a NUL character" and err.line == 2
    with pytest.raises(DiagramFileError, match="NUL character"):
        blocksim.load("a\0b.yaml")


def test_an_oversized_file_is_not_read(tmp_path, monkeypatch):
    monkeypatch.setattr("blocksim.files.file_refs.MAX_FILE_BYTES", 100)
    text = CONSTANT + "#" * 200 + "\n"
    err = refused(write(tmp_path, "big.yaml", text))
    assert err.reason == f"cannot read the file: the file has {len(text)} bytes; at most 100 are read"


# ---- ports ----------------------------------------------------------------------------
def test_mux_with_a_billion_inputs(tmp_path):
    err = refused(write(tmp_path, "mux.yaml", "blocks:\n  m: {type: Mux, inputs: 1e9}\n"))
    assert "parameter 'inputs' must be <= 10000, got 1000000000" in err.reason


def test_sum_of_100000_signs(tmp_path):
    err = refused(write(tmp_path, "sum.yaml", f"blocks:\n  s: {{type: Sum, signs: '{'+' * 100_000}'}}\n"))
    assert "more than 10000 inputs (the limit of ports a block may have)" in err.reason
    err = refused(write(tmp_path, "sum2.yaml", "blocks:\n  s: {type: Sum, signs: '1000000000'}\n"))
    assert "more than 10000 inputs" in err.reason


def test_the_engine_bounds_ports_of_any_block():
    class Many(blocksim.Block):
        def setup(self):
            for i in range(10 ** 9):
                self.add_input(f"in{i}")
    with pytest.raises(blocksim.ParameterError, match="Many: more than 10000 inputs"):
        Many()


# ---- expressions -------------------------------------------------------------------------
@pytest.mark.parametrize("expression, message", [
    ("diag(ones(int(1e6)))", "diag() would make an array of 1000000000000 elements (at most 1000000)"),
    ("transpose([ones(1e6)]) * ones(1e6)",
     "the operation would make an array of 1000000000000 elements (at most 1000000)"),
    ("dot(transpose([ones(1e5)]), [ones(1e5)])",
     "dot() would make an array of 10000000000 elements (at most 1000000)"),
    ("det(inv(eye(4000)))", "eye() would make an array of 16000000 elements (at most 1000000)"),
    ("zeros([1e4, 1e4])", "zeros() would make an array of 100000000 elements (at most 1000000)"),
])
def test_arrays_in_expressions_are_sized_before_allocating(tmp_path, expression, message):
    err = refused(write(tmp_path, "arr.yaml", f"parameters:\n  p: {expression}\n" + CONSTANT))
    assert err.reason.endswith(message) and err.line == 2


def test_twenty_large_inversions_exhaust_the_work_budget(tmp_path):
    # inv and det of n×n cost n^3 = 1.25e8 operations each (eye n^2 = 2.5e5): one
    # parameter costs 2.5e8 + 2.5e5, so the 4th (line 2 + 3) passes 1e9
    text = "parameters:\n" + "".join(f"  p{i}: det(inv(eye(500)))\n" for i in range(20)) + CONSTANT
    err = refused(write(tmp_path, "inv.yaml", text))
    assert err.line == 2 + 3
    assert err.reason.endswith(f"the expressions need more than {limits.MAX_WORK:.3g} operations "
                               "in all; the limit bounds the work a file can ask for")


def test_documented_constructors_work_within_the_limits(tmp_path):
    text = ("parameters:\n  a: ones(3)\n  b: zeros(3)\n  c: eye(3)\n  d: zeros([2, 3])\n"
            "  g: eye(2, 3)\n  f: linspace(0, 1, 5)\n" + CONSTANT)
    p = blocksim.load(write(tmp_path, "ok.yaml", text)).parameters
    assert np.array_equal(p["a"], np.ones(3)) and np.array_equal(p["b"], np.zeros(3))
    assert np.array_equal(p["c"], np.eye(3)) and np.array_equal(p["d"], np.zeros((2, 3)))
    assert np.array_equal(p["g"], np.eye(2, 3)) and np.array_equal(p["f"], np.linspace(0, 1, 5))


@pytest.mark.parametrize("expression, message", [
    ("exp(1000)", "overflow encountered in exp"),
    ("log(0)", "divide by zero encountered in log"),
    ("[1.0] / 0", "divide by zero encountered in divide"),
    ("sqrt([-1.0])", "invalid value encountered in sqrt"),
])
def test_floating_point_warnings_are_clean_errors(tmp_path, expression, message):
    # p is read by the block (an unused p would be no error: test_lazy_parameters.py)
    err = refused(write(tmp_path, "fp.yaml", f"parameters:\n  p: '{expression}'\n"
                                             + CONSTANT.replace("1.0", "p")))
    assert err.reason.endswith(f"cannot evaluate {expression!r}: {message}")


@pytest.mark.parametrize("old, new, message", [
    ("currents: {type: Demux, split: 3}", "currents: {type: Demux, split: " + "9" * 301 + "}",
     "parameter 'split' more than 10000 parts (the limit of ports a block may have)"),
    ("torques: {type: Mux, inputs: 3}", "torques: {type: Mux, inputs: " + "9" * 301 + "}",
     "parameter 'inputs' must be <= 10000"),
])
def test_the_fuzz_hangs_of_hydraulics_yaml_are_bounded(tmp_path, old, new, message):
    # issue 16: four mutations of diagrams/hat/hydraulics.yaml still ran after 10 s. The
    # fuzz puts huge integers (10^300) into values; here the port counts: before the
    # port limit, Demux/Mux declared ports one by one, each checked against all before.
    import shutil
    hat = os.path.join(os.path.dirname(__file__), "..", "..", "diagrams", "hat")
    shutil.copytree(hat, tmp_path / "hat")
    text = (tmp_path / "hat" / "hydraulics.yaml").read_text()
    assert old in text
    (tmp_path / "hat" / "mutated.yaml").write_text(text.replace(old, new))
    err = refused(str(tmp_path / "hat" / "mutated.yaml"))
    assert message in err.reason
