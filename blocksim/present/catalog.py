"""The block catalogue: every registered block type, described from its declarations.

`catalog()` gives, per block type, its one-line description, its parameters (kind,
unit, default, doc) and its ports (names, shapes, feedthrough) — the ports from an
instance built with default parameters, or with the class attribute `example` (a dict
of parameters) when some are required. `example` may also be a function returning that
dict, for parameters that are objects (an arm, a table) built on demand.
`describe(name)` is the text of one block (for `blocksim blocks NAME`);
`markdown(library)` is the block reference:

    python -m blocksim.present.catalog --library blocks > docs/blocks.md
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import os
import math
import sys

import numpy as np

from .. import registry
from ..params import Array, Number, Rate


def _library_of(name: str, cls) -> str:
    source = registry._sources.get(name, "")
    if source.startswith("library '"):
        return source[len("library '"):-1]
    return cls.__module__.split(".")[0]


def _value(value):
    """A parameter value as plain data (lists, floats, strings)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_value(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _value(v) for k, v in value.items()}
    if callable(value):
        return getattr(value, "__qualname__", repr(value))
    if isinstance(value, str) and os.path.isabs(value):
        return os.path.basename(value)   # a file: its name, the same on every machine
    if not isinstance(value, (str, int, float, bool, type(None))):
        return f"<{type(value).__name__}>"   # a shared object (a SerialArm, ...)
    return value


def _shape_text(spec, inputs) -> str:
    if spec is None:
        return f"like {inputs[0]}" if inputs else "()"
    if isinstance(spec, str):
        return f"like {spec}"
    if callable(spec):
        return "from the inputs"
    return str(tuple(spec))


def _feedthrough(port, inputs) -> list:
    if port.feedthrough is True:
        return list(inputs)
    if not port.feedthrough:
        return []
    return list(port.feedthrough)


def _example(cls) -> dict:
    example = getattr(cls, "example", None) or {}
    return example() if callable(example) else dict(example)


def _instance(cls):
    return cls(**_example(cls))


def entry(name: str, cls) -> dict:
    """The catalogue entry of one block class."""
    doc = inspect.cleandoc(cls.__doc__ or "")
    params = []
    for pname, p in cls.parameter_specs().items():
        params.append({"name": pname, "kind": p.kind.describe(), "unit": p.unit,
                       "default": None if p.required else _value(p.default),
                       "required": p.required, "doc": p.doc, "text": p.describe(),
                       "physical": _is_physical(p)})
    out = {"name": name, "library": _library_of(name, cls), "module": cls.__module__,
           "description": cls.description(), "doc": doc, "parameters": params,
           "example": None, "error": None,
           "inputs": None, "outputs": None}
    try:
        out["example"] = _value(_example(cls)) or None
        block = _instance(cls)
    except Exception as exc:   # reported in the entry: give the class an `example`
        out["error"] = (f"cannot build an instance to list its ports ({type(exc).__name__}: "
                        f"{exc}); give the class an `example` dict of parameters")
        return out
    ins = block.input_names()
    out["inputs"] = [{"name": p.name, "doc": p.doc, "unit": p.unit,
                      "shape": "any" if p.shape is None else "checked by the block"
                      if callable(p.shape) else _shape_text(p.shape, ins)}
                     for p in block.input_ports]
    out["outputs"] = [{"name": p.name, "shape": _shape_text(p.shape, ins),
                       "feedthrough": _feedthrough(p, ins), "doc": p.doc, "unit": p.unit}
                      for p in block.output_ports]
    out.update(continuous_state=block.continuous_state is not None,
               work_state=block.discrete_state is not None,
               zero_crossings=block.zero_crossing is not None,
               sample_time="continuous" if block.declared_rate.is_inherited
               and not block.input_ports else str(block.declared_rate))
    return out


def _is_physical(param) -> bool:
    """Numeric parameters that are quantities (counts — integers — are not)."""
    kind = param.kind
    if isinstance(kind, Number):
        return not kind.integer
    return isinstance(kind, (Array, Rate))


def catalog(library: str | None = None) -> dict:
    """{block type name: entry} for every registered block (or one library's)."""
    out = {}
    for name, cls in registry.block_types().items():
        if library is None or _library_of(name, cls) == library:
            out[name] = entry(name, cls)
    return out


def describe(name: str) -> str:
    """The full text describing block type `name`."""
    cls = registry.get_block_type(name)
    e = entry(name, cls)
    lines = [f"{name} — {e['description']}", f"(library '{e['library']}', {e['module']})", ""]
    rest = e["doc"].split("\n", 1)[1].strip() if "\n" in e["doc"] else ""
    if rest:
        lines += [rest, ""]
    lines.append("Parameters:")
    lines += [f"  {p['text']}" for p in e["parameters"]] or ["  (none)"]
    if e["example"]:
        lines.append(f"  example: {e['example']}")
    if e["error"]:
        return "\n".join(lines + [f"Ports: unknown: {e['error']}"])
    lines.append("Inputs:")
    lines += [f"  {p['name']}: shape {p['shape']}" + (f" — {p['doc']}" if p["doc"] else "")
              for p in e["inputs"]] or ["  (none)"]
    lines.append("Outputs:")
    for p in e["outputs"]:
        ft = ", ".join(p["feedthrough"]) if p["feedthrough"] else "none"
        lines.append(f"  {p['name']}: shape {p['shape']}; direct feedthrough from: {ft}"
                     + (f" — {p['doc']}" if p["doc"] else ""))
    if not e["outputs"]:
        lines.append("  (none)")
    lines.append("Memory: " + _memory(e))
    return "\n".join(lines)


def _memory(e) -> str:
    parts = []
    if e["continuous_state"]:
        parts.append("continuous state")
    if e["work_state"]:
        parts.append("discrete/work state")
    if e["zero_crossings"]:
        parts.append("zero crossings")
    text = ", ".join(parts) or "none"
    return text + f"; sample time {e['sample_time']}"


# ---- markdown -----------------------------------------------------------------------------

def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _default_text(p) -> str:
    if p["required"]:
        return "required"
    v = p["default"]
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return f"`{v!r}`" if not isinstance(v, str) else (f"`{v!r}`")


def _groups(entries: dict):
    """Entries grouped by module, in the order of each library package's __all__."""
    order = {}
    for e in entries.values():
        package = importlib.import_module(e["module"].rpartition(".")[0] or e["module"])
        names = list(getattr(package, "__all__", [])) if package else []
        order[e["name"]] = names.index(e["name"]) if e["name"] in names else len(names)
    groups: dict[str, list] = {}
    def key(e):   # the standard library first, then each library in turn, in __all__ order
        return (e["library"] != "blocks", e["library"] or "", order[e["name"]], e["name"])
    for e in sorted(entries.values(), key=key):
        groups.setdefault(e["module"], []).append(e)
    return groups


def _heading(module: str) -> str:
    doc = (sys.modules[module].__doc__ or module).strip().splitlines()[0]
    for sep in (":", " ("):
        doc = doc.split(sep)[0]
    return doc.strip().rstrip(".")


def markdown(library: str | None = None) -> str:
    """The block reference as markdown: one library, or every library registered through
    an entry point (docs/blocks.md; blocks registered at run time are left out)."""
    entries = {name: e for name, e in catalog(library).items()
               if registry._sources.get(name, "").startswith("library '")}
    title = f"library `{library}`" if library else "all libraries"
    cmd = "python -m blocksim.present.catalog" + (f" --library {library}" if library else "")
    out = [f"# Block reference ({title})", "",
           f"Generated from the blocks' declarations by `{cmd}`; do not edit by hand.",
           "Units: SI; `in`/`out` stand for the unit of the block's input/output signal, "
           "`any` for a unit of your choosing, `1` for dimensionless.", ""]
    groups = _groups(entries)
    for module, items in groups.items():
        out.append(f"- [{_heading(module)}](#{_anchor(_heading(module))}): "
                   + ", ".join(f"[{e['name']}](#{e['name'].lower()})" for e in items))
    out.append("")
    for module, items in groups.items():
        out += [f"## {_heading(module)}", ""]
        for e in items:
            out += _block_markdown(e)
    return "\n".join(out).rstrip() + "\n"


def _anchor(text: str) -> str:
    return "".join(c for c in text.lower().replace(" ", "-") if c.isalnum() or c == "-")


def _block_markdown(e) -> list:
    out = [f"### {e['name']}", "", e["description"], ""]
    rest = e["doc"].split("\n", 1)[1].strip() if "\n" in e["doc"] else ""
    if rest:
        out += [rest, ""]
    if e["parameters"]:
        out += ["| parameter | kind | unit | default | description |", "|---|---|---|---|---|"]
        for p in e["parameters"]:
            out.append(f"| `{p['name']}` | {_cell(p['kind'])} | {_cell(p['unit'])} | "
                       f"{_cell(_default_text(p))} | {_cell(p['doc'])} |")
        out.append("")
    if e["example"]:
        out += [f"Example parameters: `{e['example']}`", ""]
    if e["error"]:
        return out + [f"Ports: unknown: {e['error']}", ""]
    ports = []
    for p in e["inputs"]:
        ports.append(f"- input `{p['name']}`: shape {p['shape']}"
                     + (f" — {p['doc']}" if p["doc"] else ""))
    for p in e["outputs"]:
        ft = ", ".join(f"`{n}`" for n in p["feedthrough"]) or "none"
        ports.append(f"- output `{p['name']}`: shape {p['shape']}; direct feedthrough from: {ft}"
                     + (f" — {p['doc']}" if p["doc"] else ""))
    ports.append(f"- memory: {_memory(e)}")
    return out + ports + [""]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m blocksim.present.catalog",
                                     description="Print the block reference (markdown), or "
                                                 "one block's description.")
    parser.add_argument("--library", help="only this library (entry-point name, e.g. blocks)")
    parser.add_argument("block", nargs="?", help="describe this block type")
    args = parser.parse_args(argv)
    text = describe(args.block) if args.block else markdown(args.library)
    sys.stdout.write(text if text.endswith("\n") else text + "\n")


if __name__ == "__main__":
    main()
