"""The block-type registry, filled from the `blocksim.blocks` entry-point group.

A library registers like our own `blocks` does, in its pyproject.toml:

    [project.entry-points."blocksim.blocks"]
    mylib = "mylib"          # a module: its public Block subclasses are registered

An entry point may also name a callable returning an iterable of Block classes. A
module may list, in `__objects__`, the classes a diagram file's `objects:` section may
build (a SerialArm, a table): `cls.from_config(data, evaluate)` when the class has that
classmethod (`data`: the entry without `type`, as plain dicts, lists and strings;
`evaluate(value)`: a number, expression or list of them → float or array in the
diagram's parameters), else `cls(**{key: evaluate(value)})`; `to_config()` lets `dump`
write one back.
"""

from __future__ import annotations

import inspect
from importlib.metadata import entry_points

from .block import Block
from .errors import BlocksimError, did_you_mean

_registry: dict[str, type[Block]] = {}
_sources: dict[str, str] = {}
_objects: dict[str, type] = {}
_loaded = False


def register(cls: type[Block], source: str = "user") -> type[Block]:
    """Register a Block class under its class name (usable as a decorator)."""
    if not (inspect.isclass(cls) and issubclass(cls, Block)):
        raise BlocksimError(f"only Block subclasses can be registered, got {cls!r}")
    name = cls.__name__
    if name in _registry and _registry[name] is not cls:
        raise BlocksimError(f"block type '{name}' from {source} clashes with the one from "
                            f"{_sources[name]}")
    _registry[name] = cls
    _sources[name] = source
    return cls


def _classes_of(obj):
    if inspect.ismodule(obj):
        names = getattr(obj, "__all__", None) or [n for n in dir(obj) if not n.startswith("_")]
        for n in names:
            value = getattr(obj, n, None)
            if inspect.isclass(value) and issubclass(value, Block) and value is not Block \
                    and not inspect.isabstract(value) and not value.__name__.startswith("_"):
                yield value
    elif callable(obj):
        yield from obj()


def load_entry_points():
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
        for cls in _classes_of(obj):
            register(cls, f"library '{ep.name}'")
        for cls in getattr(obj, "__objects__", None) or ():
            register_object_type(cls)


def block_types() -> dict[str, type[Block]]:
    """All registered block classes by name."""
    load_entry_points()
    return dict(sorted(_registry.items()))


def get_block_type(name: str) -> type[Block]:
    """The registered class called `name`; an unknown name lists the nearest ones."""
    types = block_types()
    if name not in types:
        raise BlocksimError(f"unknown block type '{name}'." + did_you_mean(name, types))
    return types[name]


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


def object_types() -> dict[str, type]:
    """All registered object classes by name."""
    load_entry_points()
    return dict(sorted(_objects.items()))


def get_object_type(name: str) -> type:
    """The object class called `name`; an unknown name lists the nearest ones."""
    types = object_types()
    if name not in types:
        raise BlocksimError(f"unknown object type '{name}'." + did_you_mean(name, types))
    return types[name]
