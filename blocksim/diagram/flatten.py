"""Flatten nested subsystems into one list of blocks and one list of wires.

Blocks get path names ('arm/joint2/valve'); a wire to or from a subsystem port is
replaced by the wires to or from the inner ports it stands for. Exported outputs
become aliases ('arm/joint2.torque' → 'arm/joint2/linkage.tau') that results accept.
From/Goto pairs become ordinary wires (tags.py). A conditional subsystem
(conditional.py) becomes a `SubsystemControl` block under its own path, fed by its
control ports, and each block records the conditional subsystems it sits in
(`FlatDiagram.chains`, outermost first).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..block import Block
from .builders import Diagram, Subsystem, split_endpoint
from .conditional import SubsystemControl
from ..errors import DiagramError, did_you_mean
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
    # conditional subsystems: path -> Conditions; block path -> the paths of those it sits
    # in, outermost first (blocks in none are not listed)
    conditions: dict = field(default_factory=dict)
    chains: dict[str, tuple] = field(default_factory=dict)


def flatten(diagram: Diagram) -> FlatDiagram:
    flat = FlatDiagram()
    _flatten_into(diagram, "", flat)
    # the control blocks last: their updates (a triggered run ending) follow their contents'
    for path, conditions in flat.conditions.items():
        flat.blocks[path] = SubsystemControl.of(conditions)
    _check_control_wires(flat)
    resolve_tags(flat)
    return flat


def _check_control_wires(flat: FlatDiagram) -> None:
    """Refuse a conditional subsystem whose control input is not connected (by name,
    before compile's general check would name the control block)."""
    wired = {(w.dst, w.dst_port) for w in flat.wires}
    for path, conditions in flat.conditions.items():
        for port in conditions.ports:
            if (path, port) not in wired:
                where = f"{flat.origins[path]}: " if path in flat.origins else ""
                setting = {"enable": "enable: true", "action": "action: true",
                           "trigger": f"trigger: {conditions.trigger}",
                           "reset": f"reset: {conditions.reset}"}[port]
                raise DiagramError(f"{where}subsystem '{path}' has {setting} but its input "
                                   f"'{port}' is not connected; connect the signal that "
                                   f"controls it to '{path}.{port}'")


def _where(diagram: Diagram, prefix: str, origin: str | None) -> str:
    place = f"in subsystem '{prefix[:-1]}'" if prefix else f"in diagram '{diagram.name}'"
    return f"{origin}: {place}" if origin else place


def _flatten_into(diagram: Diagram, prefix: str, flat: FlatDiagram, chain: tuple = ()):
    for name, item in diagram.blocks.items():
        if name in diagram.origin:
            flat.origins[prefix + name] = diagram.origin[name]
        if isinstance(item, Subsystem):
            inner_chain = chain
            if item.conditions is not None:
                flat.conditions[prefix + name] = item.conditions
                inner_chain = chain + (prefix + name,)
            _flatten_into(item, prefix + name + "/", flat, inner_chain)
            for port, inner in item.exported_outputs.items():
                path, pname = _resolve_source(item, prefix + name + "/", inner, None)
                flat.aliases[f"{prefix}{name}.{port}"] = f"{path}.{pname}"
        else:
            flat.blocks[prefix + name] = item
            if chain:
                flat.chains[prefix + name] = chain
    for wire in diagram.wires:
        where = _where(diagram, prefix, wire.origin)
        src = _resolve_source(diagram, prefix, wire.src if wire.src_port is None
                              else f"{wire.src}.{wire.src_port}", where)
        for dst in _resolve_destinations(diagram, prefix, wire.dst, wire.dst_port, where):
            flat.wires.append(FlatWire(src[0], src[1], dst[0], dst[1], wire.origin))


def find_endpoint(diagram: Diagram, text: str, role: str, prefix: str = ""):
    """What 'b', 'b.port' or 'sub/b.port' names in `diagram` as an output (role 'from') or
    an input ('to'): (the block or subsystem, its path, the port). The one resolver of
    names and ports: a DiagramError says what is wrong (the caller adds where)."""
    written, port = split_endpoint(text)
    diagram, prefix, name = _descend(diagram, prefix, written, role)
    item = _lookup(diagram, prefix, name, role)
    path = prefix + name
    if role == "from":
        names, kind = item.output_names(), "output"
    else:
        names, kind = item.input_names(), "input"
    if port is None:
        if len(names) != 1:
            listed = f"no {kind}s" if not names else f"{kind}s " + ", ".join(names)
            raise DiagramError(f"block '{path}' ({_type(item)}) has {listed}; "
                               f"name the port as '{written}.<port>'")
        return item, path, names[0]
    if port not in names:
        raise DiagramError(f"block '{path}' ({_type(item)}) has no {kind} '{port}'."
                           + (did_you_mean(port, names) if names else f" It has no {kind}s."))
    return item, path, port


def subsystem_at(diagram: Diagram, text: str, role: str):
    """The Subsystem that endpoint `text` names, or None (a block, or a name that
    find_endpoint will refuse)."""
    try:
        written, _ = split_endpoint(text)
        inner, prefix, name = _descend(diagram, "", written, role)
        item = _lookup(inner, prefix, name, role)
    except DiagramError:
        return None
    return item if isinstance(item, Subsystem) else None


def _lookup(diagram: Diagram, prefix: str, name: str, role: str):
    blocks = diagram.blocks
    if name not in blocks:
        raise DiagramError(f"connection {role} unknown block '{prefix}{name}'."
                           + did_you_mean(name, blocks))
    return blocks[name]


def _descend(diagram: Diagram, prefix: str, name: str, role: str):
    """Follow 'a/b/c' into nested subsystems: (diagram holding c, its prefix, 'c')."""
    while "/" in name:
        head, name = name.split("/", 1)
        item = _lookup(diagram, prefix, head, role)
        if not isinstance(item, Subsystem):
            raise DiagramError(f"'{prefix}{head}' is a {_type(item)}, not a subsystem, "
                               f"so '{prefix}{head}/{name}' does not exist")
        diagram, prefix = item, prefix + head + "/"
    return diagram, prefix, name


def _resolve(diagram: Diagram, prefix: str, text: str, role: str, where: str | None):
    try:
        return find_endpoint(diagram, text, role, prefix)
    except DiagramError as exc:
        raise DiagramError(f"{where or _where(diagram, prefix, None)}: {exc}") from None


def _resolve_source(diagram: Diagram, prefix: str, text: str, where: str | None):
    """The flat (block path, port) that output `text` ('b', 'b.port', 'sub/b.port') stands for."""
    item, path, port = _resolve(diagram, prefix, text, "from", where)
    if isinstance(item, Subsystem):
        return _resolve_source(item, path + "/", item.exported_outputs[port], None)
    return path, port


def _resolve_destinations(diagram: Diagram, prefix: str, name: str, port: str | None, where: str):
    """The flat (block path, port) inputs that input `name.port` stands for."""
    text = name if port is None else f"{name}.{port}"
    item, path, port = _resolve(diagram, prefix, text, "to", where)
    if not isinstance(item, Subsystem) or port in item.control_ports():
        return [(path, port)]   # a control port feeds the subsystem's control block
    result = []
    for inner in item.exported_inputs[port]:
        iname, iport = split_endpoint(inner)
        result += _resolve_destinations(item, path + "/", iname, iport,
                                        _where(item, path + "/", None))
    return result


def _type(item) -> str:
    return "Subsystem" if isinstance(item, Subsystem) else type(item).__name__
