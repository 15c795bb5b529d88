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


# ---- FromTable's file: the same checks as every file a diagram names (issue 27 item 11) ---
def _from_table(tree, ref):
    return top(tree, f"blocks:\n  s: {{type: FromTable, file: '{ref}'}}\n")


def test_from_table_reading_etc_passwd_is_refused_and_never_quoted(tree):
    # the attack: a diagram naming a system file; refused as outside the folder, and
    # with --allow-outside read as a table that is not one, its content unquoted
    (tree / "passwd").write_text(f"root:x:0:0:{SECRET}:/root:/bin/bash\n"
                                 f"{SECRET}:x:1:1::/usr/sbin:/usr/sbin/nologin\n")
    path = _from_table(tree, str(tree / "passwd"))
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(path)
    assert err.value.reason.startswith(f"'{tree / 'passwd'}' is an absolute path")
    with pytest.raises(DiagramFileError, match="leads outside the diagram's folder"):
        blocksim.load(_from_table(tree, "../passwd"))
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(path, allow_outside=True)
    assert SECRET not in str(err.value) and "/bin/bash" not in str(err.value)
    assert "line 2: column 1 is not a number" in str(err.value)


def test_from_table_on_a_fifo_or_a_device_does_not_wait_or_read(tree, capsys):
    # the attack: `check` on a FIFO used to wait for a writer for ever, on /dev/zero to
    # read until memory ran out; now neither is opened for reading as a table
    os.mkfifo(tree / "d" / "pipe.csv")
    assert main(["check", _from_table(tree, "pipe.csv")]) == 1
    assert "not a regular file" in capsys.readouterr().err
    assert main(["check", _from_table(tree, "/dev/zero"), "--allow-outside"]) == 1
    assert "not a regular file" in capsys.readouterr().err
    os.symlink("/dev/zero", tree / "d" / "zero.csv")   # a link inside leading to a device
    assert main(["check", _from_table(tree, "zero.csv"), "--allow-outside"]) == 1
    assert "not a regular file" in capsys.readouterr().err


def test_from_table_over_the_size_limit_is_not_read(tree):
    from blocksim.limits import MAX_FILE_BYTES
    with open(tree / "d" / "big.csv", "wb") as f:   # sparse: no disk or time spent
        f.truncate(MAX_FILE_BYTES + 1)
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(_from_table(tree, "big.csv"))
    assert f"the file has {MAX_FILE_BYTES + 1} bytes; at most {MAX_FILE_BYTES} are read" \
        in str(err.value)


def test_from_table_inside_the_folder_loads_relative_to_the_diagram(tree):
    (tree / "d" / "signal.csv").write_text("time,a\n0,0\n1,2\n")
    diagram = blocksim.load(_from_table(tree, "signal.csv"))
    assert diagram.blocks["s"].file == str(tree / "d" / "signal.csv")
    r = blocksim.simulate(diagram, t_final=1.0, solver="rk4", dt=0.5)
    assert list(r["s.out"]) == list(2.0 * r.t)    # the table's line from (0, 0) to (1, 2)
