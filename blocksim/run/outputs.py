"""Checking an output file name before any work is spent on what goes into it."""

from __future__ import annotations

import os

from ..errors import OutputError

RESULT_FORMATS = (".npz", ".csv")


def image_formats() -> tuple[str, ...]:
    """The extensions matplotlib can save a figure as (.png, .svg, .pdf, ...)."""
    from matplotlib.backend_bases import FigureCanvasBase
    return tuple(sorted("." + ext for ext in FigureCanvasBase.get_supported_filetypes()))


def check_output(path, formats, option: str) -> str:
    """Raise OutputError, one line naming `option` and `path`, unless `path` can be
    written: an extension in `formats`, not a folder, in a folder that exists and that
    this process may write to. Returns `path`."""
    path = os.fspath(path)
    where = f"{option} {path}" if option else path
    if os.path.isdir(path):
        raise OutputError(f"{where}: it is a folder; give a file name")
    ext = os.path.splitext(path)[1].lower()
    if ext not in formats:
        found = f"'{ext}' is not a known format" if ext else "no file extension"
        raise OutputError(f"{where}: {found}; use {', '.join(formats)}")
    folder = os.path.dirname(path) or "."
    if not os.path.exists(folder):
        raise OutputError(f"{where}: the folder {folder} does not exist")
    if not os.path.isdir(folder):
        raise OutputError(f"{where}: {folder} is a file, not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{where}: the folder {folder} is not writable")
    return path
