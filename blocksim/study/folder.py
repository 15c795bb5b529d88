"""A study's folder (`out=`, `--out DIR`): its manifest, member rows and kept traces.

    DIR/study.json          the manifest: the diagram's sha256, every run setting, the seed
    DIR/members/<id>.json   one finished member's row, written as soon as it finishes
    DIR/traces/<id>.npz     its Result, with keep_traces
    DIR/table.parquet       the table, at the end

A rerun into a folder whose manifest differs from the study's (another t_final, solver,
seed, a changed diagram) is refused, naming the differences: its rows are not this
study's. `fresh=True` deletes what a study wrote there and starts over. Everything read
back is untrusted: only regular files (no links, FIFOs or devices) under a size cap are
opened, and a row whose keys or types are not a row's is run again.
"""

from __future__ import annotations

import json
import os
import stat

from ..atomic import PREFIX, write_atomic
from .members import StudyError

MANIFEST, TABLE, PLOT = "study.json", "table.parquet", "study.png"
MAX_ROW_BYTES = 1024 * 1024        # one member's row (metrics are scalars: ~100 B each)
FORMAT = 1


class Unreadable(Exception):
    """A file of the folder that is not read back; the message says why."""


def read_json(path: str, cap: int = MAX_ROW_BYTES):
    """The JSON value of the regular file `path`, read within `cap` bytes. Links, FIFOs
    and devices are refused on the open descriptor without being read."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOFOLLOW", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise Unreadable("a link" if os.path.islink(path) else exc.strerror) from None
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise Unreadable("not a regular file")
        if st.st_size > cap:
            raise Unreadable(f"{st.st_size} bytes, more than the {cap} a row may have")
        data = f.read(cap + 1)
    if len(data) > cap:
        raise Unreadable(f"more than the {cap} bytes a row may have")
    try:
        return json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise Unreadable(f"not JSON ({type(exc).__name__})") from None


def manifest(source_name, diagram_sha256, settings, seed, grid, samples, n) -> dict:
    return {"format": FORMAT, "diagram": {"source": source_name, "sha256": diagram_sha256},
            "run": settings, "seed": seed, "grid": grid, "samples": samples, "n": n}


def open_folder(out, study: dict, fresh=False, resume=False) -> str | None:
    """Make or check the study folder `out` for the study whose manifest is `study`;
    refuse one that holds another study. Returns the folder (None without `out`)."""
    from .identity import differences
    if out is None:
        if fresh or resume:
            raise StudyError("fresh and resume are about a study folder: give out=DIR (--out)")
        return None
    if fresh and resume:
        raise StudyError("give fresh (start over) or resume (continue), not both")
    folder = os.fspath(out)
    if os.path.exists(folder) and not os.path.isdir(folder):
        raise StudyError(f"out '{folder}' is a file; a study writes a folder")
    if fresh:
        clear(folder)
    there = _manifest_there(folder)
    if there is None:
        if os.path.isdir(os.path.join(folder, "members")) and _rows_in(folder):
            raise StudyError(f"{folder} holds member rows but no manifest ({MANIFEST}): their "
                             f"settings are unknown. Start over there with --fresh "
                             f"(fresh=True), or choose another --out")
        if resume:
            raise StudyError(f"--resume: {folder} holds no study to resume")
    else:
        changed = differences(there, study)
        if changed:
            raise StudyError(
                f"{folder} holds a study with other settings ({'; '.join(changed)}): its "
                f"members are not this study's" + (" and --resume continues only the same "
                                                   "study" if resume else "")
                + ". Start over there with --fresh (fresh=True), which deletes them, or "
                "choose another --out")
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as exc:
        raise StudyError(f"cannot make the study folder '{folder}': "
                         f"{exc.strerror or exc}") from None
    write_atomic(os.path.join(folder, MANIFEST),
                 lambda f: json.dump(study, f, sort_keys=True, indent=1, default=repr))
    return folder


def _manifest_there(folder):
    path = os.path.join(folder, MANIFEST)
    if not os.path.lexists(path):
        return None
    try:
        data = read_json(path)
    except Unreadable as exc:
        data = exc
    if not (isinstance(data, dict) and data.get("format") == FORMAT
            and isinstance(data.get("diagram"), dict) and isinstance(data.get("run"), dict)):
        raise StudyError(f"{path} is not a study manifest"
                         + (f" ({data})" if isinstance(data, Unreadable) else "")
                         + ". Start over there with --fresh (fresh=True), or choose another --out")
    return data


def _rows_in(folder):
    return [n for n in os.listdir(os.path.join(folder, "members")) if n.endswith(".json")]


def clear(folder):
    """Delete what a study wrote in `folder` (rows, traces, table, manifest, plot); other
    files stay."""
    if not os.path.isdir(folder):
        return
    for sub, ext in (("members", ".json"), ("traces", ".npz")):
        path = os.path.join(folder, sub)
        if os.path.isdir(path) and not os.path.islink(path):
            for name in os.listdir(path):
                if name.endswith(ext) or name.startswith(PREFIX):
                    _remove(os.path.join(path, name))
            try:
                os.rmdir(path)
            except OSError:
                pass                # something else is in it: left alone
    for name in (MANIFEST, TABLE, PLOT):
        _remove(os.path.join(folder, name))


def _remove(path):
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass
    except OSError as exc:
        raise StudyError(f"--fresh: cannot delete {path}: {exc.strerror or exc}") from None


def row_path(folder, member):
    return os.path.join(folder, "members", f"{member}.json")


def trace_path(folder, member):
    return os.path.join(folder, "traces", f"{member}.npz")


def write_row(folder, row):
    write_atomic(row_path(folder, row["member"]), lambda f: json.dump(row, f, sort_keys=True))


def read_trace(path):
    """A kept trace's Result, or None where it is missing or not a regular result file."""
    from ..errors import BlocksimError
    from ..run.result import Result
    try:
        st = os.lstat(path)
    except OSError:
        return None
    if not stat.S_ISREG(st.st_mode):
        return None
    try:
        return Result.load(path)
    except (BlocksimError, OSError, ValueError):
        return None
