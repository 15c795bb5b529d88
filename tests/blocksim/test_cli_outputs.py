"""Output files: a name that cannot be written is refused in one line before any work,
and a write that fails on the way (full disk, file size limit) names the file and
keeps the previous one intact."""

import errno
import os
import resource
import signal
import subprocess
import sys

import pytest

import blocksim.files.loader
from blocksim.cli import main
from blocksim.run.result import Result

DIAGRAMS = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "diagrams"))
MSD = os.path.join(DIAGRAMS, "msd.yaml")
IMAGE_FORMATS = (".avif, .eps, .gif, .jpeg, .jpg, .pdf, .pgf, .png, .ps, .raw, .rgba, .svg, "
                 ".svgz, .tif, .tiff, .webp")


@pytest.fixture
def no_loading(monkeypatch):
    """Fail the test if the CLI gets as far as reading the diagram."""
    def load(*args, **kwargs):
        raise AssertionError("the diagram was loaded before the output name was checked")
    monkeypatch.setattr(blocksim.files.loader, "load", load)


def run_cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# Expected messages: each names the option, the path and why, as the CLI's other errors do.
BAD_NAMES = [
    (["run", MSD, "--out", "x.foo"],
     "blocksim run: error: --out x.foo: '.foo' is not a known format; use .npz, .csv"),
    (["run", MSD, "--plot", "x.foo"],
     f"blocksim run: error: --plot x.foo: '.foo' is not a known format; use {IMAGE_FORMATS}"),
    (["draw", MSD, "-o", "x.jpgx"],
     f"blocksim draw: error: -o x.jpgx: '.jpgx' is not a known format; use {IMAGE_FORMATS}"),
    (["draw", MSD, "-o", "missing_dir/x.png"],
     "blocksim draw: error: -o missing_dir/x.png: the folder missing_dir does not exist"),
    (["run", MSD, "--out", "results"],
     "blocksim run: error: --out results: no file extension; use .npz, .csv"),
    (["run", MSD, "--out", "a_file/x.npz"],
     "blocksim run: error: --out a_file/x.npz: a_file is a file, not a folder"),
    (["run", MSD, "--out", "a_folder.npz"],
     "blocksim run: error: --out a_folder.npz: it is a folder; give a file name"),
]


@pytest.mark.parametrize("argv, message", BAD_NAMES)
def test_bad_output_names_are_refused_before_loading(argv, message, tmp_path, monkeypatch,
                                                     capsys, no_loading):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a_file").write_text("not a folder")
    (tmp_path / "a_folder.npz").mkdir()
    code, out, err = run_cli(capsys, *argv)
    assert (code, out, err) == (1, "", message + "\n")


def test_plot_checks_its_image_name_before_reading_the_result(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(Result, "load", classmethod(lambda cls, path: pytest.fail("read")))
    code, out, err = run_cli(capsys, "plot", "r.npz", "-o", "r.bmpx")
    assert code == 1 and err == (f"blocksim plot: error: -o r.bmpx: '.bmpx' is not a known "
                                 f"format; use {IMAGE_FORMATS}\n")


def test_unwritable_folder_is_refused_before_loading(tmp_path, monkeypatch, capsys, no_loading):
    folder = tmp_path / "locked"
    folder.mkdir()
    if os.geteuid() == 0:
        # root writes anywhere; make the OS say what it says to other users
        real = os.access
        monkeypatch.setattr(os, "access", lambda p, mode: False if os.fspath(p) == str(folder)
                            else real(p, mode))
    else:
        folder.chmod(0o555)
    code, out, err = run_cli(capsys, "run", MSD, "--out", folder / "r.npz")
    folder.chmod(0o755)
    assert code == 1
    assert err == f"blocksim run: error: --out {folder}/r.npz: the folder {folder} is not writable\n"


def test_draw_writes_to_the_working_folder(tmp_path, monkeypatch, capsys):
    """Not next to the diagram, which may be in a folder the user cannot write."""
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(capsys, "draw", MSD)
    assert (code, out, err) == (0, "drew msd.svg\n", "")
    assert (tmp_path / "msd.svg").read_bytes().startswith(b"<?xml")
    assert not os.path.exists(os.path.join(DIAGRAMS, "msd.svg"))


def test_full_disk_is_one_line_and_keeps_the_previous_file(tmp_path, monkeypatch, capsys):
    """ENOSPC in the middle of writing the result (as /dev/full or a full disk gives it)."""
    out = tmp_path / "msd.npz"
    out.write_bytes(b"previous result")
    real = Result._write_npz

    def write_then_fill_the_disk(self, f):
        f.write(b"PK\x03\x04 part of a zip")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    monkeypatch.setattr(Result, "_write_npz", write_then_fill_the_disk)
    code, stdout, err = run_cli(capsys, "run", MSD, "--quiet", "--out", out)
    assert code == 1
    assert err == f"blocksim run: error: cannot write {out}: No space left on device\n"
    assert out.read_bytes() == b"previous result"
    assert os.listdir(tmp_path) == ["msd.npz"]      # no temporary left
    monkeypatch.setattr(Result, "_write_npz", real)


def _limit_file_size():
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)   # write() then fails with EFBIG


def test_file_size_limit_is_one_line_and_keeps_the_previous_file(tmp_path):
    """A real failed write: the kernel refuses to grow a file beyond RLIMIT_FSIZE (EFBIG,
    'File too large'), in a subprocess. The result of msd.yaml is ~20 kB."""
    out = tmp_path / "msd.npz"
    out.write_bytes(b"previous result")
    proc = subprocess.run([sys.executable, "-m", "blocksim.cli", "run", MSD, "--quiet",
                           "--out", str(out)], capture_output=True, text=True, timeout=300,
                          preexec_fn=_limit_file_size)
    assert proc.returncode == 1
    assert proc.stderr == f"blocksim run: error: cannot write {out}: File too large\n"
    assert out.read_bytes() == b"previous result"
    assert os.listdir(tmp_path) == ["msd.npz"]
