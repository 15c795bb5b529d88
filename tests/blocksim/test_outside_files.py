"""Files outside the diagram's folder (issue 16 item 5), and foreign files never quoted.

The rules are those of docs/diagram-format.md, "Files a diagram names": relative to
the naming file, inside the loaded diagram's folder unless allow_outside/--allow-outside.
"""

import os
import shutil

import pytest

import blocksim
from blocksim.cli import main
from blocksim.files.loader import DiagramFileError

SAMPLE = os.path.join(os.path.dirname(__import__("blocks.marine").marine.__file__), "sample_motion.csv")
CONSTANT = "blocks:\n  c: {type: Constant, value: 1.0}\n"
SECRET = "s3cr3t-t0ken"


@pytest.fixture
def tree(tmp_path):
    """tmp/outside.yaml, tmp/d/top.yaml (the diagram), tmp/d/sub/inner.yaml."""
    (tmp_path / "d" / "sub").mkdir(parents=True)
    (tmp_path / "outside.yaml").write_text(CONSTANT)
    (tmp_path / "d" / "sub" / "inner.yaml").write_text(CONSTANT)
    return tmp_path


def top(tree, body):
    path = tree / "d" / "top.yaml"
    path.write_text(body)
    return str(path)


def test_relative_includes_inside_the_folder_load(tree):
    (tree / "d" / "sub" / "up.yaml").write_text("blocks:\n  i: {include: ../sub/inner.yaml}\n")
    diagram = blocksim.load(top(tree, "blocks:\n  a: {include: sub/inner.yaml}\n"
                                      "  b: {include: sub/up.yaml}\n"))
    assert set(diagram.blocks) == {"a", "b"}


@pytest.mark.parametrize("ref", ["../outside.yaml", "sub/../../outside.yaml", "ABS"])
def test_includes_leaving_the_folder_are_refused_unless_allowed(tree, ref):
    ref = str(tree / "outside.yaml") if ref == "ABS" else ref
    path = top(tree, f"blocks:\n  o: {{include: {ref}}}\n")
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(path)
    why = "is an absolute path" if ref.startswith("/") else "leads outside the diagram's folder"
    assert err.value.reason.startswith(f"'{ref}' {why}") and err.value.line == 2
    assert "--allow-outside" in err.value.reason
    assert set(blocksim.load(path, allow_outside=True).blocks) == {"o"}


def test_a_link_leading_out_is_refused(tree):
    os.symlink(tree / "outside.yaml", tree / "d" / "link.yaml")
    with pytest.raises(DiagramFileError, match="leads outside the diagram's folder"):
        blocksim.load(top(tree, "blocks:\n  o: {include: link.yaml}\n"))


def test_the_cli_opts_in_with_allow_outside(tree, capsys):
    path = top(tree, "blocks:\n  o: {include: ../outside.yaml}\n")
    assert main(["check", path]) == 1
    assert "leads outside the diagram's folder" in capsys.readouterr().err
    assert main(["check", path, "--allow-outside"]) == 0


def test_a_table_file_outside_the_folder_is_refused_unless_allowed(tree):
    shutil.copy(SAMPLE, tree / "d" / "motion.csv")
    inside = top(tree, "blocks:\n  s: {type: SeaStateFromTable, file: motion.csv}\n")
    assert blocksim.load(inside).blocks["s"].file == str(tree / "d" / "motion.csv")
    outside = top(tree, f"blocks:\n  s: {{type: SeaStateFromTable, file: {SAMPLE}}}\n")
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(outside)
    assert err.value.reason.startswith(f"'{SAMPLE}' is an absolute path") and err.value.line == 2
    assert blocksim.load(outside, allow_outside=True).blocks["s"].file == SAMPLE


@pytest.mark.parametrize("content", [
    f"root:x:0:0:{SECRET}:/root:/bin/bash\ndaemon:x:1:1::/usr/sbin:/usr/sbin/nologin\n",
    f"password: {SECRET}\nuser: admin\n",
    f"- {SECRET}\n",
    f"{SECRET}: [unclosed\n",
    f"*{SECRET}\n",
])
def test_a_foreign_file_is_refused_without_quoting_it(tree, content):
    (tree / "d" / "passwd").write_text(content)
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(top(tree, "blocks:\n  p: {include: passwd}\n"))
    assert SECRET not in str(err.value)
    assert err.value.file == str(tree / "d" / "passwd")


def test_a_foreign_table_file_is_not_quoted_and_a_fifo_does_not_wait(tree):
    (tree / "d" / "passwd.csv").write_text(f"root:x:0:0:{SECRET}\n0,1,2,3,4,5,6\n"
                                           f"{SECRET}:x:1:1\n")
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(top(tree, "blocks:\n  s: {type: SeaStateFromTable, file: passwd.csv}\n"))
    assert SECRET not in str(err.value) and "line 1: header has 1 columns" in str(err.value)
    (tree / "d" / "passwd.csv").write_text(f"0,1,2,3,4,5,6\n{SECRET}:x:1:1\n")
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(top(tree, "blocks:\n  s: {type: SeaStateFromTable, file: passwd.csv}\n"))
    assert SECRET not in str(err.value) and "line 2: column 1 is not a number" in str(err.value)
    os.mkfifo(tree / "d" / "pipe.csv")
    with pytest.raises(DiagramFileError, match="not a regular file"):
        blocksim.load(top(tree, "blocks:\n  s: {type: SeaStateFromTable, file: pipe.csv}\n"))
