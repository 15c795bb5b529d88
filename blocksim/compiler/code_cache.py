"""A safe on-disk cache of generated Python modules.

Generated code is executed, so a cached file is trusted only when all of these hold:

* its folder is owned by this user and writable by no one else (the temp fallback,
  `<tmp>/blocksim-cache-<uid>`, is created 0700 and must stay private: owner and mode
  are checked every time);
* the file is a regular file (not a link), owned by this user, writable by no one else;
* its first line carries the sha256 of the rest (written with it in one atomic replace),
  so a truncated or edited file is regenerated, never run;
* it is compiled here from the bytes just verified: no `.pyc` is read or written, so
  nothing planted in a `__pycache__` can run.

Folder: $BLOCKSIM_CACHE if set, else ~/.cache/blocksim; each user of the cache takes a
subfolder (`robotics/`, ...). If that folder cannot be written or is not safe, the
private temp fallback is used, with a warning; if neither is safe, the module is built
in memory and not cached.
"""

from __future__ import annotations

import hashlib
import os
import stat
import tempfile
import types
import warnings
from pathlib import Path

HEADER = b"# blocksim code cache sha256="


class UnsafeCache(OSError):
    """A cache folder or file that must not be trusted (owner, mode, kind)."""


def cache_root() -> Path:
    root = os.environ.get("BLOCKSIM_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "blocksim"


def fallback_root() -> Path:
    """The per-user private folder in the system temp directory."""
    return Path(tempfile.gettempdir()) / f"blocksim-cache-{os.geteuid()}"


def _check(st: os.stat_result, what: str, path: Path, private: bool) -> None:
    if st.st_uid != os.geteuid():
        raise UnsafeCache(f"{what} {path} is owned by uid {st.st_uid}, not by this user")
    forbidden = 0o077 if private else 0o022
    if st.st_mode & forbidden:
        raise UnsafeCache(f"{what} {path} has mode {stat.S_IMODE(st.st_mode):o}; "
                          f"it must not be {'accessible' if private else 'writable'} by others")


def _safe_dir(path: Path, private: bool) -> None:
    """Create `path` (0700) if missing, then check it is a real folder of ours."""
    try:
        path.mkdir(mode=0o700, parents=not private)
    except FileExistsError:
        pass
    st = os.lstat(path)
    if not stat.S_ISDIR(st.st_mode):
        raise UnsafeCache(f"cache folder {path} is not a folder")
    _check(st, "cache folder", path, private)


def safe_folder(subdir: str, root: Path | None = None) -> Path:
    """`root/subdir`, created and checked (UnsafeCache, OSError). Writable by us."""
    if root is None:
        root = cache_root()
    private = root == fallback_root()
    _safe_dir(root, private)
    folder = root / subdir
    _safe_dir(folder, private)
    if not os.access(folder, os.W_OK):
        raise PermissionError(f"cache folder {folder} is not writable")
    return folder


def usable_folder(subdir: str) -> Path | None:
    """The cache folder, else the private temp fallback (with a warning), else None."""
    try:
        return safe_folder(subdir)
    except OSError as exc:
        first = exc
    try:
        folder = safe_folder(subdir, fallback_root())
    except OSError as exc:
        warnings.warn(f"blocksim: cannot use the code cache ({first}; {exc}); "
                      "generated code is not cached (set BLOCKSIM_CACHE to a private folder)",
                      stacklevel=3)
        return None
    warnings.warn(f"blocksim: cannot use the code cache ({first}); using {folder} "
                  "(set BLOCKSIM_CACHE to a writable folder)", stacklevel=3)
    return folder


def stamped(source: str) -> bytes:
    """The file's bytes: a header line with the sha256 of the source, then the source."""
    body = source.encode("utf-8")
    return HEADER + hashlib.sha256(body).hexdigest().encode() + b"\n" + body


def write_atomic(path: Path, source: str) -> None:
    """Write the stamped source to `path` through a temporary file and os.replace."""
    replace_atomic(path, stamped(source))


def replace_atomic(path: Path, data: bytes) -> None:
    """Write `data` to `path` (0600) so that a reader, or a concurrent writer of the same
    entry, sees one whole file or another, never a mix: a private temporary beside it
    (named as blocksim/atomic.py names them, so a killed writer's is removed by the next
    write there), then os.replace."""
    from ..atomic import temporary_prefix, remove_stale_temporaries
    remove_stale_temporaries(path.parent)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=temporary_prefix(), suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


class DamagedEntry(ValueError):
    """A cache file of ours whose content is not what was written (truncated, altered);
    `inode`: the file's, so that only that file is deleted, not a newer one in its place."""

    def __init__(self, message: str, inode: int | None = None):
        super().__init__(message)
        self.inode = inode


def read_stamped(path: Path, header: bytes = HEADER, limit: int = 1 << 30) -> bytes | None:
    """The body of the stamped file `path` (header + sha256 line, then the body): None if
    there is no such file; UnsafeCache if it is not a regular file of ours, private to
    write, in a folder of ours; DamagedEntry if its stamp is missing or does not match,
    or it is larger than `limit` bytes."""
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        return None
    except OSError as exc:   # ELOOP: a link in its place
        raise UnsafeCache(f"cache file {path} cannot be opened as a file ({exc.strerror})") from exc
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fh.fileno())
        if not stat.S_ISREG(st.st_mode):
            raise UnsafeCache(f"cache file {path} is not a regular file")
        _check(st, "cache file", path, private=False)
        _check(os.stat(path.parent), "cache folder", path.parent, private=False)
        if st.st_size > limit:
            raise DamagedEntry(f"{st.st_size} bytes, more than the {limit} a cache file may "
                               "hold", st.st_ino)
        data = fh.read(limit + 1)
    head, sep, body = data.partition(b"\n")
    if not sep or not head.startswith(header):
        raise DamagedEntry("its first line is not blocksim's sha256 stamp", st.st_ino)
    if head[len(header):] != hashlib.sha256(body).hexdigest().encode():
        raise DamagedEntry("its content does not match its sha256 stamp", st.st_ino)
    return body


def read_verified(path: Path) -> str | None:
    """The source in `path` if the file is ours, private to write and intact, else None."""
    try:
        body = read_stamped(path)
        return None if body is None else body.decode("utf-8")
    except (UnsafeCache, DamagedEntry, UnicodeDecodeError):
        return None


def module_from_source(source: str, name: str, filename: str) -> types.ModuleType:
    """Compile and run `source` as a fresh module (never through a .pyc)."""
    module = types.ModuleType(name)
    module.__file__ = filename
    exec(compile(source, filename, "exec", dont_inherit=True), module.__dict__)  # noqa: S102 - verified own code
    return module


_loaded: dict = {}   # (path, name, sha256 of the verified text) -> module, per process


def load(path: Path, name: str) -> types.ModuleType | None:
    """The module in the verified file `path`, or None (missing, unsafe, altered, broken).
    The same verified text loaded again in this process gives the same module (a study's
    members build the same arm: running its 50-kB text again was ~25 ms a flagship
    member)."""
    source = read_verified(path)
    if source is None:
        return None
    text = (str(path), name, hashlib.sha256(source.encode()).hexdigest())
    if text not in _loaded:
        try:
            _loaded[text] = module_from_source(source, name, str(path))
        except Exception:   # our own stamp on a file that no longer runs: regenerate
            return None
    return _loaded[text]
