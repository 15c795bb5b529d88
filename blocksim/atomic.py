"""Writing a file so that a reader sees the old file or the new one, never half of one.

The new content goes to a temporary file beside the target, named
`.blocksim-<host>-<pid>-<random><ext>`, which is then renamed over the target. A
writer killed before the rename leaves its temporary behind; the next write to that
folder removes the temporaries of writers on this host that no longer run. The file
gets the mode the umask gives a new file (0644 under umask 022), as other tools do.
"""

from __future__ import annotations

import os
import re
import socket
import tempfile

from .errors import OutputError

PREFIX = ".blocksim-"
_TEMPORARY = re.compile(r"^\.blocksim-(?P<host>[A-Za-z0-9]*)-(?P<pid>[0-9]+)-")


def write_atomic(path, write, binary=False) -> str:
    """Call write(f) on a temporary file beside `path`, then rename it over `path`.

    Any failure to write (a missing or unwritable folder, a full disk, a folder in the
    way) raises OutputError naming `path`, and leaves a previous file intact."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(folder, exist_ok=True)
        remove_stale_temporaries(folder)
        fd, tmp = tempfile.mkstemp(prefix=temporary_prefix(),
                                   suffix=os.path.splitext(path)[1], dir=folder)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {_reason(exc)}") from exc
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        encoding = {} if binary else {"encoding": "utf-8"}
        with os.fdopen(fd, "wb" if binary else "w", **encoding) as f:
            write(f)
        os.replace(tmp, path)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise OutputError(f"cannot write {path}: {_reason(exc)}") from exc
        raise
    return path


def temporary_prefix() -> str:
    """The start of this process's temporaries' names (remove_stale_temporaries reads it)."""
    return f"{PREFIX}{_host()}-{os.getpid()}-"


def save_figure(fig, path, dpi) -> str:
    """fig.savefig(path) through write_atomic; the format follows the file's extension."""
    path = os.fspath(path)
    fmt = os.path.splitext(path)[1][1:].lower() or None
    return write_atomic(path, lambda f: fig.savefig(f, format=fmt, dpi=dpi), binary=True)


def remove_stale_temporaries(folder) -> list[str]:
    """Delete our temporaries in `folder` whose writer (a process on this host) is gone;
    returns their names. A temporary of a running writer, or of another host, stays."""
    removed = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        match = _TEMPORARY.match(name)
        if not match or match["host"] != _host() or _running(int(match["pid"])):
            continue
        try:
            os.unlink(os.path.join(folder, name))
            removed.append(name)
        except OSError:       # removed by another writer meanwhile, or not ours to remove
            pass
    return removed


def _running(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:    # alive, another user's
        return True
    return True


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9]", "", socket.gethostname())[:32]


def _umask() -> int:
    mask = os.umask(0o022)     # the only portable way to read it is to set it
    os.umask(mask)
    return mask


def _reason(exc: OSError) -> str:
    if isinstance(exc, (FileExistsError, NotADirectoryError)):
        return "a part of its folder is a file, not a folder"
    if isinstance(exc, IsADirectoryError):
        return "it is a folder"
    return exc.strerror or str(exc)
