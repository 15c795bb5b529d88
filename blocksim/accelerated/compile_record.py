"""The accelerated mode's measured compile times, kept in its cache folder, and what a
compile is expected to take from them.

Each diagram (by name) has one record, `compile-times/<digest of the name>.json`: the
seconds its last compile took and the size of the code compiled (lines of generated
source). A compile is expected to take its own diagram's last time, scaled by the
size; else the newest record's, scaled; else nothing is known. The records are written
and read through the code cache's checks (blocksim/compiler/code_cache.py), and are
plain JSON: nothing in them is executed.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ..compiler import code_cache

FOLDER = "compile-times"


def _path(where: Path, model: str) -> Path:
    return where / FOLDER / f"{hashlib.sha256(model.encode()).hexdigest()[:16]}.json"


def store(where: Path | None, model: str, lines: int, seconds: float) -> None:
    """Record that compiling `model`'s `lines` lines of generated code took `seconds`."""
    if where is None or seconds <= 0:
        return
    try:
        code_cache._safe_dir(where / FOLDER, private=False)
        code_cache.write_atomic(_path(where, model), json.dumps(
            {"model": model, "lines": int(lines), "seconds": float(seconds)}) + "\n")
    except OSError:   # an estimate only: never fail a run for it
        pass


def _read(path: Path) -> dict | None:
    text = code_cache.read_verified(path)
    try:
        record = json.loads(text) if text is not None else None
    except ValueError:
        return None
    if not (isinstance(record, dict) and isinstance(record.get("model"), str)
            and type(record.get("lines")) is int and record["lines"] > 0
            and type(record.get("seconds")) is float and record["seconds"] > 0):
        return None
    return record


def expected(where: Path | None, model: str, lines: int) -> tuple[float, str] | None:
    """(seconds, whose record) a compile of `model`'s `lines` lines is expected to take,
    or None where the cache holds no record."""
    if where is None:
        return None
    record = _read(_path(where, model))
    if record is None:
        try:
            paths = sorted((where / FOLDER).glob("*.json"), key=lambda p: p.stat().st_mtime)
        except OSError:
            return None
        for path in reversed(paths[-20:]):
            record = _read(path)
            if record is not None:
                break
    if record is None:
        return None
    seconds = record["seconds"] * lines / record["lines"]
    whose = ("its last compile" if record["model"] == model
             else f"the last compile in the cache, '{record['model']}'")
    return seconds, whose


LINE_AFTER = 2.0   # s: a compile expected to take longer is announced without progress


def compile_line(model: str, where: Path | None, lines: int, progress: bool) -> str | None:
    """The line a compile of `model` prints on stderr as it starts (None: expected to be
    short, and no progress asked): what it compiles, what it is expected to take, where
    it is cached."""
    guess = expected(where, model, lines)
    if guess is not None and guess[0] < LINE_AFTER and not progress:
        return None
    expect = (f"about {_seconds(guess[0])}, from {guess[1]}" if guess is not None else
              "no compile recorded in this cache yet: seconds to a minute")
    kept = (f"cached in {where} for later runs" if where is not None else
            "not cached: no usable cache folder")
    return f"blocksim: compiling '{model}' for the accelerated mode ({expect}; {kept})\n"


def _seconds(s: float) -> str:
    return f"{s:.0f} s" if s >= 10 else f"{s:.1f} s"
