"""An FMU file opened for blocksim: checked, unpacked into a private folder, described.

`open_fmu(path)` refuses in one line (FmuRefused, naming the file) a damaged zip, a
member whose path leaves the archive (`../`, an absolute path, a link), a model
description that is not valid XML, an FMI version other than 2.0 and 3.0, and an FMU
without a binary for this platform. The archive is unpacked into a fresh temporary
folder made 0700 (`tempfile.mkdtemp`), removed when the process exits; the same file
(same real path, size and modification time) opened again reuses it, so blocks that
differ only in parameters share one unpacked copy. The shared library in it is the one
piece of foreign code blocksim runs, and only because the user named the file.
"""

from __future__ import annotations

import atexit
import os
import shutil
import stat
import tempfile
import threading
import zipfile
from dataclasses import dataclass
from typing import Any

PLATFORM_FOLDERS = {"2.0": "linux64", "3.0": "x86_64-linux"}
_MAX_UNPACKED_BYTES = 2 * 1024 ** 3   # an archive unpacking to more is refused (a zip bomb)

_opened: dict[tuple, Archive] = {}
_lock = threading.Lock()


class FmuRefused(ValueError):
    """An FMU blocksim will not load; the message names the file and says why."""


@dataclass(frozen=True)
class Archive:
    """An unpacked FMU: its file, private folder, model description (FMPy's) and version."""
    path: str
    folder: str
    description: Any
    version: str          # "2.0" or "3.0"
    directional: bool     # model exchange provides directional derivatives

    def binary(self, identifier: str) -> str:
        return os.path.join(self.folder, "binaries", PLATFORM_FOLDERS[self.version],
                            identifier + ".so")


def open_fmu(path: str) -> Archive:
    """The checked, unpacked FMU at `path` (FmuRefused, OSError)."""
    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        raise FmuRefused(f"{path}: not a regular file")
    key = (os.path.realpath(path), st.st_size, st.st_mtime_ns)
    with _lock:
        archive = _opened.get(key)
        if archive is None:
            archive = _opened[key] = _unpack(path)
    return archive


def _unpack(path: str) -> Archive:
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError) as exc:
        raise FmuRefused(f"{path}: not an FMU (a damaged or non-zip file: {exc})") from None
    folder = tempfile.mkdtemp(prefix="blocksim-fmu-")   # mode 0700
    atexit.register(shutil.rmtree, folder, True)
    try:
        with zf:
            _extract(zf, folder, path)
    except BaseException:
        shutil.rmtree(folder, True)
        raise
    description, directional = _describe(path, folder)
    version = description.fmiVersion
    archive = Archive(path, folder, description, version, directional)
    identifiers = {i.modelIdentifier for i in (description.modelExchange,
                                              description.coSimulation) if i is not None}
    if not identifiers:
        raise FmuRefused(f"{path}: offers neither model exchange nor co-simulation")
    if not any(os.path.isfile(archive.binary(i)) for i in identifiers):
        shipped = sorted(os.listdir(os.path.join(folder, "binaries"))) \
            if os.path.isdir(os.path.join(folder, "binaries")) else []
        raise FmuRefused(f"{path}: no binary for this platform (binaries/"
                         f"{PLATFORM_FOLDERS[version]}/); it ships "
                         f"{', '.join(shipped) or 'no binaries'}")
    return archive


def _extract(zf: zipfile.ZipFile, folder: str, path: str) -> None:
    total = 0
    top = os.path.realpath(folder)
    for info in zf.infolist():
        name = info.filename
        parts = name.replace("\\", "/").split("/")
        target = os.path.realpath(os.path.join(top, name))
        if (os.path.isabs(name) or ".." in parts or "\\" in name
                or os.path.commonpath([top, target]) != top):
            raise FmuRefused(f"{path}: member '{name}' leads outside the archive; refused")
        if stat.S_ISLNK(info.external_attr >> 16):
            raise FmuRefused(f"{path}: member '{name}' is a symbolic link; refused")
        total += info.file_size
        if total > _MAX_UNPACKED_BYTES:
            raise FmuRefused(f"{path}: unpacks to more than {_MAX_UNPACKED_BYTES} bytes; refused")
    try:
        for info in zf.infolist():
            zf.extract(info, folder)
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as exc:
        raise FmuRefused(f"{path}: a damaged archive ({exc})") from None


def _describe(path: str, folder: str):
    from lxml import etree
    from fmpy.model_description import read_model_description
    xml = os.path.join(folder, "modelDescription.xml")
    if not os.path.isfile(xml):
        raise FmuRefused(f"{path}: no modelDescription.xml in the archive")
    parser = etree.XMLParser(resolve_entities=False, no_network=True)
    try:
        tree = etree.parse(xml, parser)
    except etree.XMLSyntaxError as exc:
        raise FmuRefused(f"{path}: modelDescription.xml is not valid XML ({exc})") from None
    if tree.docinfo.doctype:   # FMI needs none; FMPy's own parse must meet no entities
        raise FmuRefused(f"{path}: modelDescription.xml declares a DOCTYPE; refused")
    version = tree.getroot().get("fmiVersion")
    if version != "2.0" and not str(version).startswith("3."):
        raise FmuRefused(f"{path}: FMI version {version} is not supported (blocksim loads "
                         f"FMI 2.0 and 3.0)")
    try:
        description = read_model_description(xml, validate=False)
    except Exception as exc:   # FMPy's own refusals (bad attributes, undefined types)
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise FmuRefused(f"{path}: modelDescription.xml is refused by FMPy ({text})") from None
    description.fmiVersion = "2.0" if version == "2.0" else "3.0"
    me = tree.getroot().find("ModelExchange")
    flag = "providesDirectionalDerivative" + ("" if version == "2.0" else "s")
    return description, me is not None and me.get(flag) in ("true", "1")
