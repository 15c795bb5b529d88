"""Result.load on damaged, crafted and inflating files (issue 16 items 3 and 6).

Each file below is built by hand from a genuine result; the expected outcome is a
BlocksimError naming the file (never BadZipFile, EOFError, TypeError, AttributeError or
MemoryError), and for the zip bomb, the refusal comes from the zip directory's sizes
(blocksim/run/npzread.py) before anything is inflated.
"""

import io
import json
import zipfile

import numpy as np
import pytest

from blocksim import BlocksimError, Result, simulate
from blocksim.cli import main
from engine_helpers import first_order_lag_loop


@pytest.fixture(scope="module")
def genuine(tmp_path_factory):
    path = tmp_path_factory.mktemp("res") / "lag.npz"
    simulate(first_order_lag_loop(), t_final=1.0, solver="rk4", dt=0.1).save(path)
    return path.read_bytes()


def refused(path) -> str:
    with pytest.raises(BlocksimError) as err:
        Result.load(path)
    assert str(path) in str(err.value)
    return str(err.value)


def test_the_genuine_file_loads(genuine, tmp_path):
    (tmp_path / "ok.npz").write_bytes(genuine)
    r = Result.load(tmp_path / "ok.npz")
    assert np.allclose(r["y.out"], 1 - np.exp(-r.t), atol=1e-5)   # rk4, h = 0.1: lag's response


@pytest.mark.parametrize("damage", ["empty", "truncated", "half", "bitflip", "text"])
def test_damaged_npz_is_a_blocksim_error_naming_the_file(genuine, tmp_path, damage):
    data = {"empty": b"", "truncated": genuine[:len(genuine) - 30], "half": genuine[:len(genuine) // 2],
            "text": b"hello, not a zip\n"}.get(damage)
    if damage == "bitflip":      # inside the first member's compressed data: its CRC fails
        data = bytearray(genuine)
        data[60] ^= 0xFF
        data = bytes(data)
    path = tmp_path / f"{damage}.npz"
    path.write_bytes(data)
    message = refused(path)
    assert "Traceback" not in message and "\n" not in message


def _npz(members: dict) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for name, raw in members.items():
            z.writestr(name + ".npy", raw)
    return buf.getvalue()


def _npy(array) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.asanyarray(array), allow_pickle=False)
    return buf.getvalue()


def _members(genuine) -> dict:
    with zipfile.ZipFile(io.BytesIO(genuine)) as z:
        return {i.filename[:-4]: z.read(i) for i in z.infolist()}


@pytest.mark.parametrize("header", [
    [1, 2, 3],                                   # not a mapping: was AttributeError
    {"format": "blocksim-result-1", "layout": 5, "logs": {}},   # was TypeError
    {"format": "blocksim-result-1", "layout": {"y.out": [0, "x"]}, "logs": {},
     "state_names": [], "stats": {}, "parameters": {}, "meta": {}},
    {"format": "blocksim-result-1", "logs": {"a": 1}},       # a log without its arrays
    "just text",
])
def test_crafted_headers_are_blocksim_errors(genuine, tmp_path, header):
    members = _members(genuine)
    members["header"] = _npy(np.array(json.dumps(header)))
    path = tmp_path / "crafted.npz"
    path.write_bytes(_npz(members))
    assert "not a readable blocksim result" in refused(path)


def test_an_array_header_larger_than_its_data_is_refused_before_allocating(genuine, tmp_path):
    # a 'values' member whose header claims 10^12 float64 (8 TB): was MemoryError
    members = _members(genuine)
    # a well-formed header for the big shape, with 3 floats of data behind it
    head = io.BytesIO()
    np.lib.format.write_array_header_1_0(head, {"descr": "<f8", "fortran_order": False,
                                                "shape": (10 ** 12,)})
    members["values"] = head.getvalue() + np.zeros(3).tobytes()
    path = tmp_path / "big_header.npz"
    path.write_bytes(_npz(members))
    assert "claims 8000000000000 bytes in" in refused(path)


def test_a_zip_bomb_is_refused_from_the_directory(tmp_path):
    # 128 MiB of zeros deflates to about 130 kB: the directory says 128 MiB, more than the
    # 64 MiB a small file may always inflate to (200 × 130 kB is less)
    path = tmp_path / "bomb.npz"
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as z:
        with z.open("values.npy", "w", force_zip64=True) as member:
            head = io.BytesIO()
            np.lib.format.write_array_header_1_0(head, {"descr": "<f8", "fortran_order": False,
                                                        "shape": (2 ** 24,)})
            member.write(head.getvalue())
            chunk = bytes(2 ** 24)
            for _ in range(8):
                member.write(chunk)
    size = path.stat().st_size
    assert 200 * size < 64 * 2 ** 20
    total = 2 ** 27 + len(head.getvalue())
    assert refused(path) == (f"{path}: its arrays would inflate to {total} bytes, more than "
                             f"the {64 * 2 ** 20} allowed for a {size}-byte file")


def test_blocksim_plot_prints_one_line(genuine, tmp_path, capsys):
    path = tmp_path / "cut.npz"
    path.write_bytes(genuine[:100])
    assert main(["plot", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"blocksim plot: error: {path}")


def test_a_fifo_or_a_folder_is_refused_without_waiting(tmp_path):
    import os
    os.mkfifo(tmp_path / "pipe.csv")
    (tmp_path / "dir.npz").mkdir()
    for name in ("pipe.csv", "dir.npz"):
        assert refused(tmp_path / name) == f"{tmp_path / name}: not a regular file"
