"""The cache of generated dynamics modules, keyed by a hash of the arm's parameters.

Files are `arm_<hash>.py` in the `robotics/` subfolder of the engine's safe code cache
(`blocksim.compiler.code_cache`: $BLOCKSIM_CACHE or ~/.cache/blocksim, else a private per-user
temp folder). A file runs only after its owner, mode and content hash are verified,
and only if it then carries `KEY == key`; anything else is regenerated.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from blocksim.compiler import code_cache

# Bump when the generated code changes meaning or layout: it is part of the cache key.
CODEGEN_VERSION = 7

SUBDIR = "robotics"


def key_of(parts: tuple) -> str:
    """sha256 hex digest of an exact, repr-able description."""
    return hashlib.sha256(repr(parts).encode()).hexdigest()


def file_name(key: str) -> str:
    return f"arm_{key[:24]}.py"


def module_name(key: str) -> str:
    return f"blocksim_arm_{key[:24]}"


def load_module(path: Path, key: str):
    """The module at `path` if it is verified, loads and carries `KEY == key`, else None."""
    module = code_cache.load(path, module_name(key))
    return module if getattr(module, "KEY", None) == key else None
