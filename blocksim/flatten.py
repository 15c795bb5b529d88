"""Flatten nested subsystems into one list of blocks and one list of wires.

Blocks get path names ('arm/joint2/valve'); a wire to or from a subsystem port is
replaced by the wires to or from the inner ports it stands for. Exported outputs
become aliases ('arm/joint2.torque' → 'arm/joint2/linkage.tau') that results accept.
From/Goto pairs become ordinary wires (tags.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .block import Block
from .diagram import Diagram, Subsystem, split_endpoint
from .errors import DiagramError, did_you_mean
from .tags import resolve_tags


@dataclass
class FlatWire:
    src: str          # block path
    src_port: str
    dst: str
    dst_port: str
    origin: str | None = None


@dataclass
class FlatDiagram:
    blocks: dict[str, Block] = field(default_factory=dict)
    wires: list[FlatWire] = field(default_factory=list)
    aliases: dict[str, str] = field(default_factory=dict)   # 'sub.port' -> 'path.port'
    origins: dict[str, str] = field(default_factory=dict)   # block path -> 'file:line'


def flatten(diagram: Diagram) -> FlatDiagram:
    flat = FlatDiagram()
    _flatten_into(diagram, "", flat)
    resolve_tags(flat)
    return flat


def _where(diagram: Diagram, prefix: str, origin: str | None) -> str:
    place = f"in subsystem '{prefix[:-1]}'" if prefix else f"in diagram '{diagram.name}'"
    return f"{origin}: {place}" if origin else place


def _flatten_into(diagram: Diagram, prefix: str, flat: FlatDiagram):
    for name, item in diagram.blocks.items():
        if name in diagram.origin:
            flat.origins[prefix + name] = diagram.origin[name]
        if isinstance(item, Subsystem):
            _flatten_into(item, prefix + name + "/", flat)
            for port, inner in item.exported_outputs.items():
                path, pname = _resolve_source(item, prefix + name + "/", inner, None)
                flat.aliases[f"{prefix}{name}.{port}"] = f"{path}.{pname}"
        else:
            flat.blocks[prefix + name] = item
    for wire in diagram.wires:
        where = _where(diagram, prefix, wire.origin)
        src = _resolve_source(diagram, prefix, wire.src if wire.src_port is None
                              else f"{wire.src}.{wire.src_port}", where)
        for dst in _resolve_destinations(diagram, prefix, wire.dst, wire.dst_port, where):
            flat.wires.append(FlatWire(src[0], src[1], dst[0], dst[1], wire.origin))


def _lookup(diagram: Diagram, prefix: str, name: str, where: str, role: str):
    blocks = diagram.blocks
    if name not in blocks:
        raise DiagramError(f"{where}: connection {role} unknown block '{prefix}{name}'."
                           + did_you_mean(name, blocks))
    return blocks[name]


def _descend(diagram: Diagram, prefix: str, name: str, where: str, role: str):
    """Follow 'a/b/c' into nested subsystems: (diagram holding c, its prefix, 'c')."""
    while "/" in name:
        head, name = name.split("/", 1)
        item = _lookup(diagram, prefix, head, where, role)
        if not isinstance(item, Subsystem):
            raise DiagramError(f"{where}: '{prefix}{head}' is a {_type(item)}, not a subsystem, "
                               f"so '{prefix}{head}/{name}' does not exist")
        diagram, prefix = item, prefix + head + "/"
    return diagram, prefix, name


def _resolve_source(diagram: Diagram, prefix: str, text: str, where: str | None):
    """The flat (block path, port) that output `text` ('b', 'b.port', 'sub/b.port') stands for."""
    where = where or _where(diagram, prefix, None)
    name, port = split_endpoint(text)
    diagram, prefix, name = _descend(diagram, prefix, name, where, "from")
    item = _lookup(diagram, prefix, name, where, "from")
    port = _port(item, port, item.output_names(), "output", f"{prefix}{name}", name, where)
    if isinstance(item, Subsystem):
        return _resolve_source(item, prefix + name + "/", item.exported_outputs[port], None)
    return prefix + name, port


def _resolve_destinations(diagram: Diagram, prefix: str, name: str, port: str | None, where: str):
    """The flat (block path, port) inputs that input `name.port` stands for."""
    diagram, prefix, name = _descend(diagram, prefix, name, where, "to")
    item = _lookup(diagram, prefix, name, where, "to")
    port = _port(item, port, item.input_names(), "input", f"{prefix}{name}", name, where)
    if not isinstance(item, Subsystem):
        return [(prefix + name, port)]
    inner_prefix = prefix + name + "/"
    result = []
    for inner in item.exported_inputs[port]:
        iname, iport = split_endpoint(inner)
        result += _resolve_destinations(item, inner_prefix, iname, iport,
                                        _where(item, inner_prefix, None))
    return result


def _port(item, port, names, kind, path, name, where) -> str:
    """The named port of `item`, or its only one when unnamed; else a DiagramError."""
    if port is None:
        if len(names) != 1:
            listed = f"no {kind}s" if not names else f"{kind}s " + ", ".join(names)
            raise DiagramError(f"{where}: block '{path}' has {listed}; "
                               f"name the port as '{name}.<port>'")
        return names[0]
    if port not in names:
        raise DiagramError(f"{where}: block '{path}' ({_type(item)}) has no {kind} '{port}'."
                           + did_you_mean(port, names))
    return port


def _type(item) -> str:
    return "Subsystem" if isinstance(item, Subsystem) else type(item).__name__
