"""Which files a diagram may read, and reading them within bounds.

Resolution (docs/diagram-format.md, "Files"): a file named in a diagram (an `include`,
a `FilePath` parameter such as SeaStateFromTable's `file`) is relative to the file that
names it, and must stay inside the folder of the diagram being loaded: absolute paths
and `..` (or links) leading out of it are refused unless the user opts in
(`allow_outside=True`, `--allow-outside`). Only regular files up to MAX_FILE_BYTES are
read: not devices (`/dev/zero`), FIFOs or folders, which are checked before reading.
"""

from __future__ import annotations

import os
import stat

from ..limits import MAX_FILE_BYTES


class FileRefused(ValueError):
    """A file a diagram may not name or that is not read; the message says why."""


def resolve(ref: str, including_file: str, root: str, allow_outside: bool) -> str:
    """The path `ref` names, written in `including_file`, for a diagram in folder `root`."""
    if "\0" in ref:
        raise FileRefused(f"the file name {ref!r} contains a NUL character")
    if os.path.isabs(ref) and not allow_outside:
        raise FileRefused(f"'{ref}' is an absolute path; a diagram names its files relative "
                          "to itself (allow others with --allow-outside / allow_outside=True)")
    target = os.path.normpath(os.path.join(os.path.dirname(including_file), ref))
    if not allow_outside:
        top = os.path.realpath(root)
        real = os.path.realpath(target)
        if os.path.commonpath([top, real]) != top:
            raise FileRefused(f"'{ref}' leads outside the diagram's folder {root} (allow it "
                              "with --allow-outside / allow_outside=True)")
    return target


def read_text(path: str) -> str:
    """The text of the regular file `path` (FileNotFoundError, FileRefused, OSError,
    UnicodeDecodeError). Checked on the open descriptor, so it cannot change between."""
    path = os.fspath(path)
    if "\0" in path:
        raise FileRefused("the file name contains a NUL character")
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))   # a FIFO must not block
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise FileRefused("not a regular file (a diagram is read only from a regular file)")
        if st.st_size > MAX_FILE_BYTES:
            raise FileRefused(f"the file has {st.st_size} bytes; at most {MAX_FILE_BYTES} are read")
    except BaseException:
        os.close(fd)
        raise
    with os.fdopen(fd, "rb") as f:
        data = f.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise FileRefused(f"the file has more than {MAX_FILE_BYTES} bytes")
    return data.decode("utf-8")
