"""numba's machine code for blocksim's compiled functions, kept only in blocksim's checked
folder, whatever NUMBA_CACHE_DIR or NUMBA_CACHE_LOCATOR_CLASSES say.

numba's own disk cache (`cache=True`) picks its folder from a list of locators that the
environment overrides (NUMBA_CACHE_DIR: any folder, shared ones included; else beside
the source), and unpickles its index before checking anything: a file planted there
runs as the user. Here each compiled function gets a cache of its own
(`CheckedCache`, numba's `Cache` driver over our files), and numba's locators are never
asked:

* the folder is `$BLOCKSIM_CACHE/accelerated/numba` (blocksim/compiler/code_cache.py:
  ours, writable by no one else; its private temp fallback; else nothing is cached);
* there is no index: each signature's compiled code is one file,
  `<module>.<function>-<line>.py<XY>.<digest>.nbc`, the digest of its key (numba's key:
  the signature, the CPU, the bytecode; with numba's version and the source's sha256);
* a file is opened only if it is a regular file of ours, writable by no one else, in a
  folder of ours, and its first line — the sha256 of the rest, written with it in one
  atomic rename — matches. Only then is it unpickled;
* a file that fails any of this, or does not load, is a miss: one warning, the file
  deleted (a damaged one) or ignored (one not ours), the function compiled anew and the
  file written again. Concurrent writers of one entry each rename a whole file of their
  own over it: a reader sees one of them, never a mix.
"""

from __future__ import annotations

import hashlib
import inspect
import os
import pickle
import sys
import warnings
from pathlib import Path

import numba
from numba.core.caching import Cache, CompileResultCacheImpl, _CacheLocator
from numba.core.serialize import dumps

from ..compiler import code_cache
from ..errors import BlocksimWarning

HEADER = b"# blocksim numba cache sha256="
LIMIT = 1 << 28   # bytes a cache file may hold (the flagship's largest: a few MB)
SUBDIR = "accelerated"

_warned: set = set()          # the files (and folders) warned about in this process


def folder() -> Path | None:
    """The checked folder of numba's files (created), or None: compile in memory only,
    with one warning per cache root and process."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        base = code_cache.usable_folder(SUBDIR)
    for w in caught:
        warn_once(("folder", str(code_cache.cache_root()), str(base)), str(w.message))
    if base is None:
        return None
    try:
        code_cache._safe_dir(base / "numba", private=False)
    except OSError as exc:
        warn_once(("folder", str(base)), f"blocksim: cannot use {base / 'numba'} ({exc}); "
                   "compiled code is not cached")
        return None
    return base / "numba"


def attach(dispatcher, name: str, stamp: str, where: Path | None = None) -> bool:
    """Cache `dispatcher`'s compiled code in the checked folder (`where`, default
    folder()), its files named after `name` and keyed by `stamp` (a digest of the source
    the function comes from). False: no usable folder, it compiles in memory."""
    where = folder() if where is None else where
    if where is None:
        return False
    dispatcher._cache = CheckedCache(dispatcher.py_func, where, name, stamp)
    return True


def attach_package_function(dispatcher) -> bool:
    """attach() for a function of blocksim's own, keyed by its source file's sha256:
    never cached beside the package (which may be read-only, or shared)."""
    path = inspect.getsourcefile(dispatcher.py_func)
    try:
        with open(path, "rb") as fh:
            stamp = hashlib.sha256(fh.read()).hexdigest()
    except (OSError, TypeError):   # no source file (a frozen install): in memory only
        return False
    return attach(dispatcher, Path(path).stem, stamp)


def warn_once(key, message: str) -> None:
    if key not in _warned:
        _warned.add(key)
        warnings.warn(BlocksimWarning(message), stacklevel=4)


class _Locator(_CacheLocator):
    """numba's view of our folder (numba asks it for the folder and the source stamp)."""

    def __init__(self, py_func, where: Path, stamp: str):
        self._folder, self._stamp = where, stamp
        self._lineno = py_func.__code__.co_firstlineno
        self._py_file = getattr(py_func.__code__, "co_filename", "<blocksim>")

    def ensure_cache_path(self):
        code_cache._safe_dir(self._folder, private=False)

    def get_cache_path(self):
        return str(self._folder)

    def get_source_stamp(self):
        return self._stamp

    def get_disambiguator(self):
        return str(self._lineno)


class _Impl(CompileResultCacheImpl):
    """numba's serialisation of a compile result, with our locator and file names."""

    def __init__(self, py_func, where: Path, name: str, stamp: str):
        self._lineno = py_func.__code__.co_firstlineno
        self._locator = _Locator(py_func, where, stamp)
        qualname = getattr(py_func, "__qualname__", py_func.__name__)
        self._filename_base = self.get_filename_base(f"{name}.{qualname}",
                                                     getattr(sys, "abiflags", ""))


class CheckedCache(Cache):
    """numba's per-function cache driver (its key, its (de)serialisation) over checked
    files of our own, one per key."""

    def __init__(self, py_func, where: Path, name: str, stamp: str):
        self._name = repr(py_func)
        self._py_func = py_func
        self._impl = _Impl(py_func, where, name, stamp)
        self._cache_path = str(where)
        self._folder, self._stamp = where, stamp
        self.enable()

    def flush(self):
        for path in self._folder.glob(f"{self._impl.filename_base}.*.nbc"):
            path.unlink(missing_ok=True)

    def _path(self, key) -> tuple[Path, str]:
        text = repr((numba.__version__, self._stamp, key))
        digest = hashlib.sha256(text.encode()).hexdigest()[:24]
        return self._folder / f"{self._impl.filename_base}.{digest}.nbc", text

    def load_overload(self, sig, target_context):
        target_context.refresh()
        if not self._enabled:
            return None
        path, text = self._path(self._index_key(sig, target_context.codegen()))
        try:
            body = code_cache.read_stamped(path, HEADER, LIMIT)
        except code_cache.UnsafeCache as exc:
            warn_once(path, f"blocksim: the accelerated mode's cache file {path} is not "
                             f"trusted ({exc}): not loaded; compiled anew and replaced")
            return None
        except code_cache.DamagedEntry as exc:
            return self._damaged(path, str(exc), exc.inode)
        if body is None:
            return None
        try:
            version, stored, payload = pickle.loads(body)
            if (version, stored) != (numba.__version__, text):
                raise ValueError("it holds another function's or version's code")
            return self._impl.rebuild(target_context, payload)
        except Exception as exc:   # anything a file of ours that no longer loads raises
            return self._damaged(path, f"{type(exc).__name__}: {exc}", None)

    def _damaged(self, path: Path, reason: str, inode) -> None:
        try:
            if inode is None or os.stat(path).st_ino == inode:   # not a newer writer's
                path.unlink()
        except OSError:
            pass
        warn_once(path, f"blocksim: the accelerated mode's cache file {path} could not be "
                         f"loaded ({reason}): deleted, compiled anew")
        return None

    def save_overload(self, sig, data):
        if not self._enabled or not self._impl.check_cachable(data):
            return
        path, text = self._path(self._index_key(sig, data.codegen))
        body = dumps((numba.__version__, text, self._impl.reduce(data)))
        try:
            self._impl.locator.ensure_cache_path()
            code_cache.replace_atomic(path, HEADER + hashlib.sha256(body).hexdigest().encode()
                                      + b"\n" + body)
        except OSError as exc:   # a full disk, a removed folder: the run goes on uncached
            warn_once(("save", str(self._folder)),
                       f"blocksim: cannot write the accelerated mode's cache file {path} "
                       f"({exc}); compiled code is not cached")
