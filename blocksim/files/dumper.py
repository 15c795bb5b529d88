"""Diagram → diagram file: `dump(diagram, path)` writes what `load` reads back.

Blocks are written from `block.params()` (only the values that differ from the
defaults), arrays as lists, sample times as `period` or `[period, offset]`, the wiring
as 'src.port -> dst.port' lines, subsystems inline (an included file becomes inline).
A parameter (of the diagram, a subsystem or a block) or a top-level object that a file
wrote with expressions is written as that text while it still has the value it was
loaded with, so
`--set` on the dumped file changes what it changed in the original; other values are
written evaluated.
A parameter holding a Python callable cannot be written (DumpError), nor a shared
object whose class has no `to_config()`.
"""

from __future__ import annotations

import os

import numpy as np
import yaml

from ..atomic import write_atomic
from ..diagram.builders import Diagram, Subsystem
from ..errors import BlocksimError
from .expressions import Unevaluated
from .loader import same_value
from .values import plain
from ..params import DiagramParameters, FilePath, Function, Ref
from ..registry import block_types
from ..sample_time import SampleTime

__all__ = ["dump", "dumps", "DumpError"]


class DumpError(BlocksimError):
    """A diagram holds something a diagram file cannot: code, an unregistered type."""


def dump(diagram: Diagram, path) -> str:
    """Write `diagram` to the YAML file `path` (atomically); returns the path.

    File-path parameters are written relative to the new file's folder."""
    path = os.fspath(path)
    text = dumps(diagram, base=os.path.dirname(os.path.abspath(path)))
    return write_atomic(path, lambda f: f.write(text))


def dumps(diagram: Diagram, base=None) -> str:
    """The diagram file text of `diagram`; file paths relative to folder `base` if given
    (else absolute)."""
    objects = _Objects()
    objects.base = base
    doc = {"name": diagram.name}
    if diagram.description:
        doc["description"] = diagram.description
    if diagram.parameters:
        doc["parameters"] = _parameters(diagram, "")
    body = _body(diagram, "", objects)
    if objects.entries:
        doc["objects"] = objects.entries
    doc.update(body)
    if isinstance(diagram, Subsystem):    # a subsystem file: its exported ports too
        doc.update(_exports(diagram))
    if diagram.simulation:
        texts = getattr(diagram, "simulation_expressions", {})
        doc["simulation"] = {k: _text_or_data(v, texts.get(k), f"simulation '{k}'")
                             for k, v in diagram.simulation.items()}
    if diagram.log:
        doc["log"] = list(diagram.log)
    if getattr(diagram, "plots", None):
        doc["plots"] = diagram.plots
    return yaml.dump(doc, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=100,
                     allow_unicode=True)


def _body(diagram: Diagram, prefix: str, objects) -> dict:
    objects.scope(getattr(diagram, "objects", {}))
    blocks = {}
    for name, item in diagram.blocks.items():
        path = prefix + name
        if isinstance(item, Subsystem):
            entry = {"type": "Subsystem"}
            if item.description:
                entry["description"] = item.description
            if item.parameters:
                entry["parameters"] = _parameters(item, f" of '{path}'")
            if item.conditions is not None:   # a conditional subsystem's keys
                entry.update(_data(item.conditions.settings(), f"subsystem '{path}'"))
            entry.update(_body(item, path + "/", objects))
            entry.update(_exports(item))
        else:
            entry = _Flow(_block(path, item, objects))
        blocks[name] = entry
    body = {"blocks": blocks}
    wires = [_end(w.src, w.src_port) + " -> " + _end(w.dst, w.dst_port) for w in diagram.wires]
    if wires:
        body["connections"] = _Lines(wires)
    return body


def _parameters(diagram: Diagram, where: str) -> dict:
    texts = getattr(diagram, "expressions", {})
    return {k: _text_or_data(v, texts.get(k), f"parameter '{k}'{where}")
            for k, v in diagram.parameters.items()}


def _text_or_data(value, loaded, what):
    """The file's expression text while `value` is still what it gave, else the value."""
    if type(value) is Unevaluated:   # a parameter nothing read: its text, as it was
        return plain(value.text)
    if loaded is not None and same_value(value, loaded[1]):
        return loaded[0]
    return _data(value, what)


def _exports(sub: Subsystem) -> dict:
    out = {}
    if sub.exported_inputs:
        out["inputs"] = {k: list(v) for k, v in sub.exported_inputs.items()}
    if sub.exported_outputs:
        out["outputs"] = dict(sub.exported_outputs)
    return out


def _block(path, block, objects) -> dict:
    cls = type(block)
    if block_types().get(cls.__name__) is not cls:
        raise DumpError(f"block '{path}' is a {cls.__module__}.{cls.__name__}, which is not a "
                        f"registered block type: a diagram file cannot name it")
    entry = {"type": cls.__name__}
    texts = getattr(block, "_expressions", {})
    for name, param in cls.parameter_specs().items():
        value = getattr(block, name)
        if name in texts and same_value(value, texts[name][1]):
            entry[name] = texts[name][0]     # even if it gives the default today
            continue
        if isinstance(param.kind, Function):
            if value is not None:
                raise DumpError(f"block '{path}' ({cls.__name__}): parameter '{name}' holds a "
                                f"Python callable, which a diagram file cannot hold")
            continue
        if isinstance(param.kind, DiagramParameters):   # the file's parameters: refilled on load
            continue
        if not param.required and _same(value, param, cls):
            continue
        if isinstance(param.kind, Ref):
            entry[name] = None if value is None else objects.name_of(value, f"'{path}.{name}'")
        elif isinstance(param.kind, FilePath) and isinstance(value, str) and value:
            entry[name] = (os.path.relpath(os.path.abspath(value), objects.base)
                           if objects.base else os.path.abspath(value))
        else:
            entry[name] = _data(value, f"block '{path}' parameter '{name}'")
    if not block.zero_crossings_enabled:
        entry["zero_crossings"] = False
    units = getattr(block, "output_units", None)
    if units:
        one = len(block.output_names()) == 1
        entry["unit"] = next(iter(units.values())) if one else dict(units)
    return entry


def _same(value, param, cls) -> bool:
    try:
        default = param.convert(param.default, cls.__name__)
    except BlocksimError:
        return False
    if isinstance(value, np.ndarray) or isinstance(default, np.ndarray):
        return np.shape(value) == np.shape(default) and bool(np.array_equal(value, default))
    try:
        return bool(value == default) and type(value) is type(default)
    except (TypeError, ValueError):
        return False


def _end(block, port):
    return block if port is None else f"{block}.{port}"


def _data(value, what):
    """A value as YAML-safe plain data."""
    if isinstance(value, SampleTime):
        return value.period if value.offset == 0.0 else [value.period, value.offset]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (bool, int, float, str)) or value is None:
        return value
    if isinstance(value, dict):
        return {_data(k, what): _data(v, what) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_data(v, what) for v in value]
    raise DumpError(f"{what}: a {type(value).__name__} cannot be written to a diagram file")


class _Lines(list):
    """A list written one item per line (the connections)."""


class _Flow(dict):
    """A mapping written on one line (a block entry)."""


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(_Flow, lambda dumper, data: dumper.represent_mapping(
    "tag:yaml.org,2002:map", dict(data), flow_style=True))


_Dumper.add_representer(_Lines, lambda dumper, data: dumper.represent_sequence(
    "tag:yaml.org,2002:seq", list(data), flow_style=False))


class _Objects:
    """Shared objects met while dumping, written once each under their file names."""

    def __init__(self):
        self.base = None                 # folder file paths are written relative to
        self.entries: dict = {}
        self._names: dict[int, str] = {}
        self._known: dict[int, str] = {}

    def scope(self, objects: dict):
        for name, obj in (objects or {}).items():
            self._known.setdefault(id(obj), name)

    def name_of(self, obj, where) -> str:
        key = id(obj)
        if key in self._names:
            return self._names[key]
        if not hasattr(obj, "to_config"):
            raise DumpError(f"{where}: the {type(obj).__name__} object it refers to has no "
                            f"to_config(), so it cannot be written to a diagram file")
        name = base = self._known.get(key, type(obj).__name__.lower())
        n = 2
        while name in self.entries:
            name, n = f"{base}{n}", n + 1
        config = {k: _data(v, f"object '{name}'") for k, v in obj.to_config().items()}
        loaded = getattr(obj, "_file_config", None)     # the file's text, while it still holds
        if loaded is not None and config == {k: _data(v, f"object '{name}'")
                                             for k, v in loaded[1].items()}:
            config = loaded[0]
        self.entries[name] = {"type": type(obj).__name__, **config}
        self._names[key] = name
        return name
