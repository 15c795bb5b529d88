"""Shared-object types for a diagram file's `objects:` section (a SerialArm, a table).

Libraries list them like blocks: a module named by a `blocksim.blocks` entry point
may hold `__objects__`, a list of classes, registered under their class names.
A class is built from its file entry by `cls.from_config(data, evaluate)` when it has
that classmethod (`data`: the entry without `type`, as plain dicts/lists/strings;
`evaluate(value)`: a number, expression or list of them → float/array in the
diagram's parameters), else by `cls(**{key: evaluate(value)})`. A class with a
`to_config()` method (returning such data) can also be written back by `dump`.
"""

from __future__ import annotations

import inspect
from importlib.metadata import entry_points

from ..errors import BlocksimError, did_you_mean

_objects: dict[str, type] = {}
_loaded = False


def register_object_type(cls: type) -> type:
    """Register a class under its name for `objects:` entries (usable as a decorator)."""
    if not inspect.isclass(cls):
        raise BlocksimError(f"only classes can be registered as object types, got {cls!r}")
    name = cls.__name__
    if name in _objects and _objects[name] is not cls:
        raise BlocksimError(f"object type '{name}' is registered twice "
                            f"({_objects[name].__module__} and {cls.__module__})")
    _objects[name] = cls
    return cls


def _load_entry_points():
    global _loaded
    if _loaded:
        return
    _loaded = True
    for ep in entry_points(group="blocksim.blocks"):
        try:
            obj = ep.load()
        except Exception as exc:
            raise BlocksimError(f"block library '{ep.name}' ({ep.value}) failed to import: "
                                f"{type(exc).__name__}: {exc}") from exc
        for cls in getattr(obj, "__objects__", None) or ():
            register_object_type(cls)


def object_types() -> dict[str, type]:
    """All registered object classes by name."""
    _load_entry_points()
    return dict(sorted(_objects.items()))


def get_object_type(name: str) -> type:
    """The object class called `name`; an unknown name lists the nearest ones."""
    types = object_types()
    if name not in types:
        raise BlocksimError(f"unknown object type '{name}'." + did_you_mean(name, types))
    return types[name]
