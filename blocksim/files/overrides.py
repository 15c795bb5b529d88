"""`--set NAME=VALUE` overrides: the command-line items read, and their keys split.

'k' names a diagram parameter, 'valve.tau' a block parameter, 'arm/valve.tau' one of a
block inside subsystems; `loader.load(path, overrides)` applies them.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import yaml

from ..diagram.builders import NAME_PATTERN
from ..errors import DiagramFileError
from .values import plain
from .yamlread import DuplicateKey, read_yaml


def parse_overrides(items: Iterable[str] | None) -> dict[str, Any]:
    """['k=8', 'valve.tau=0.003'] → {'k': 8, 'valve.tau': 0.003}; each value is read as a
    YAML scalar or flow list, so `x0=[1, 2]` and `signs=+-` work as in a file."""
    result = {}
    for item in items or ():
        name, eq, text = str(item).partition("=")
        if not eq or not name.strip():
            raise DiagramFileError(f"--set expects NAME=VALUE, got {item!r}")
        try:
            value = read_yaml(text) if text.strip() else ""
        except (yaml.YAMLError, DuplicateKey, ValueError, RecursionError):
            value = text
        result[name.strip()] = plain(value)
    return result


def split_override(key: str, file: str | None) -> tuple[tuple[str, ...], str]:
    """'k' → ((), 'k'); 'valve.tau' → (('valve',), 'tau'); 'a/b/c.tau' → (('a','b','c'), 'tau')."""
    text = str(key).strip()
    path, dot, pname = text.rpartition(".")
    if not dot:
        path, pname = "", text
    parts = tuple(path.split("/")) if path else ()
    if (dot and not path) or not NAME_PATTERN.match(pname) \
            or not all(NAME_PATTERN.match(p) for p in parts):
        raise DiagramFileError(f"--set {text}: expected NAME, BLOCK.PARAM or "
                               f"SUB/BLOCK.PARAM", file, None)
    return parts, pname
