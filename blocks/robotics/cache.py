"""On-disk cache of generated dynamics modules, keyed by a hash of the arm's parameters.

Directory: $BLOCKSIM_CACHE if set, else ~/.cache/blocksim; files go to its
`robotics/` subdirectory as `arm_<hash>.py`. Files are written to a temporary name
and renamed into place (os.replace), so a concurrent reader sees either no file or
the whole file.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import tempfile
from pathlib import Path

# Bump when the generated code changes meaning or layout: it is part of the cache key.
CODEGEN_VERSION = 4


def cache_dir() -> Path:
    root = os.environ.get("BLOCKSIM_CACHE")
    base = Path(root) if root else Path.home() / ".cache" / "blocksim"
    return base / "robotics"


def key_of(parts: tuple) -> str:
    """sha256 hex digest of an exact, repr-able description."""
    return hashlib.sha256(repr(parts).encode()).hexdigest()


def path_for(key: str) -> Path:
    return cache_dir() / f"arm_{key[:24]}.py"


def temporary_path(key: str) -> Path:
    """Where a generated module goes when the cache directory cannot be written."""
    return Path(tempfile.gettempdir()) / "blocksim-cache" / "robotics" / f"arm_{key[:24]}.py"


def write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def load_module(path: Path, key: str):
    """The module at `path` if it loads and carries `KEY == key`, else None."""
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location(f"blocksim_arm_{key[:24]}", path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception:  # truncated or foreign file: regenerate
        return None
    return module if getattr(module, "KEY", None) == key else None
