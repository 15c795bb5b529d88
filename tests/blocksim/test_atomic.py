"""Atomic writes: the umask's mode, never a torn file, and no temporaries left behind by
writers that were killed (real SIGKILLs on subprocesses)."""

import os
import signal
import stat
import subprocess
import sys
import textwrap

import pytest

import blocksim
from blocksim.atomic import PREFIX, remove_stale_temporaries, write_atomic

MSD = os.path.join(os.path.dirname(__file__), "..", "..", "diagrams", "msd.yaml")


@pytest.fixture
def umask():
    """Set a umask for one test, restoring the old one afterwards."""
    old = os.umask(0o022)
    yield os.umask
    os.umask(old)


def mode(path):
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.mark.parametrize("mask, expected", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600),
                                            (0o002, 0o664)], ids=lambda v: f"{v:04o}")
def test_written_files_follow_the_umask(mask, expected, umask, tmp_path):
    """A new file's mode is 0666 & ~umask (POSIX open(2) with mode 0666, as cp and
    numpy.save do), for results, dumped diagrams and figures alike."""
    umask(mask)
    result = blocksim.simulate(blocksim.load(MSD), t_final=1.0)
    result.save(tmp_path / "r.npz")
    result.save(tmp_path / "r.csv")
    blocksim.dump(blocksim.load(MSD), tmp_path / "d.yaml")
    from blocksim.present.drawing import draw
    import matplotlib.pyplot as plt
    plt.close(draw(blocksim.load(MSD), path=tmp_path / "d.png"))
    for name in ("r.npz", "r.csv", "d.yaml", "d.png"):
        assert mode(tmp_path / name) == expected, name


WRITER = textwrap.dedent("""
    import sys
    from blocksim.atomic import write_atomic
    path, n = sys.argv[1], int(sys.argv[2])

    def write(f, i):
        f.write(f"{i}\\n")
        for _ in range(n):
            f.write("x" * 1000 + "\\n")
        f.write("end\\n")
        if i < 0:                 # a writer that stops half way and waits to be killed
            f.flush()
            print("half", flush=True)
            sys.stdin.read()

    i = 0
    while True:
        write_atomic(path, lambda f: write(f, -1 if n < 0 else i))
        print("saved", i, flush=True)
        i += 1
""")


def complete(text, n):
    """A file the writer finished: its number, n lines of x, 'end'."""
    lines = text.split("\n")
    return (len(lines) == n + 3 and lines[0].lstrip("-").isdigit()
            and all(line == "x" * 1000 for line in lines[1:-2]) and lines[-2:] == ["end", ""])


def writer(path, n):
    return subprocess.Popen([sys.executable, "-c", WRITER, str(path), str(n)],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)


def temporaries(folder):
    return sorted(p for p in os.listdir(folder) if p.startswith(PREFIX))


def test_a_killed_writer_never_tears_the_file_and_the_next_write_cleans_up(tmp_path):
    """Kill writers that rewrite a 1-MB file in a loop at arbitrary points: the target is
    always a complete version, and each killed writer's temporary is removed by the next
    write to that folder."""
    target = tmp_path / "data.txt"
    n = 1000
    write_atomic(target, lambda f: f.write("0\n" + ("x" * 1000 + "\n") * n + "end\n"))
    for kill_after in (1, 2, 3, 5, 8):
        proc = writer(target, n)
        for _ in range(kill_after):
            assert proc.stdout.readline().startswith("saved")
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        assert complete(target.read_text(), n)
        left = temporaries(tmp_path)
        assert len(left) <= 1                      # at most the killed write's own
        assert all(f"-{proc.pid}-" in name for name in left)
    # one killed in the middle of a write for sure
    proc = writer(target, -1)
    assert proc.stdout.readline() == "half\n"
    assert len(temporaries(tmp_path)) >= 1
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert complete(target.read_text(), n)
    write_atomic(tmp_path / "other.txt", lambda f: f.write("next write"))
    assert temporaries(tmp_path) == []
    assert complete(target.read_text(), n)


def test_a_running_writers_temporary_is_left_alone(tmp_path):
    target = tmp_path / "data.txt"
    proc = writer(target, -1)
    try:
        assert proc.stdout.readline() == "half\n"
        mine = temporaries(tmp_path)
        assert len(mine) == 1 and f"-{proc.pid}-" in mine[0]
        assert remove_stale_temporaries(tmp_path) == []
        write_atomic(tmp_path / "other.txt", lambda f: f.write("x"))
        assert temporaries(tmp_path) == mine
    finally:
        proc.kill()
        proc.wait()
    assert remove_stale_temporaries(tmp_path) == mine
    assert not target.exists()


def test_other_files_are_not_temporaries(tmp_path):
    """Only names of our own pattern with a dead pid go: not a user's '.blocksim-notes'."""
    for name in (".blocksim-notes", ".blocksim-host-x-1.npz", "blocksim-host-1-a.npz"):
        (tmp_path / name).write_text("keep")
    write_atomic(tmp_path / "r.txt", lambda f: f.write("x"))
    assert sorted(os.listdir(tmp_path)) == sorted([".blocksim-notes", ".blocksim-host-x-1.npz",
                                                   "blocksim-host-1-a.npz", "r.txt"])
    assert all((tmp_path / n).read_text() == "keep" for n in os.listdir(tmp_path) if n != "r.txt")


@pytest.fixture(scope="module")
def result():
    return blocksim.simulate(blocksim.load(MSD), t_final=1.0)


def test_write_failures_name_the_file_and_keep_the_previous_one(tmp_path, result):
    """The Python API's errors: OutputError (a BlocksimError and an OSError), one line."""
    (tmp_path / "a_file").write_text("previous")
    (tmp_path / "a_folder.npz").mkdir()
    cases = [(tmp_path / "a_file" / "r.npz", "a part of its folder is a file, not a folder"),
             (tmp_path / "a_file" / "sub" / "r.npz", "a part of its folder is a file, not a folder"),
             (tmp_path / "a_folder.npz", "it is a folder")]
    for path, why in cases:
        with pytest.raises(blocksim.BlocksimError) as info:
            result.save(path)
        assert isinstance(info.value, OSError)
        assert str(info.value) == f"cannot write {path}: {why}"
    assert (tmp_path / "a_file").read_text() == "previous"
    assert sorted(os.listdir(tmp_path)) == ["a_file", "a_folder.npz"]
    assert os.listdir(tmp_path / "a_folder.npz") == []


def test_an_unwritable_folder_is_an_output_error(tmp_path, monkeypatch, result):
    import errno
    import tempfile
    if os.geteuid() == 0:      # root writes anywhere: answer as the OS answers other users
        def refuse(*args, **kwargs):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))
        monkeypatch.setattr(tempfile, "mkstemp", refuse)
    else:
        tmp_path.chmod(0o555)
    try:
        with pytest.raises(blocksim.BlocksimError) as info:
            result.save(tmp_path / "r.npz")
    finally:
        tmp_path.chmod(0o755)
    assert str(info.value) == f"cannot write {tmp_path / 'r.npz'}: Permission denied"
