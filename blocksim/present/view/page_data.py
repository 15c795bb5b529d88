"""The page's data: every level of the diagram as an ELK graph with what each block shows
(graph.py), its parameters with units and docstring's first line, its sample-time colour;
a result's signals as exact float64 arrays (base64), its events and run summary; a
study's table and kept traces (study_data.py).
"""

from __future__ import annotations

import base64

import numpy as np

from ...diagram.builders import Subsystem
from ...diagram.flatten import find_endpoint
from ...errors import BlocksimError
from .glyphs import number
from .graph import LevelGraph

# Simulink's sample-time colours: the fastest discrete rate red, then green, blue, ...
RATE_COLOURS = ["#d62728", "#2ca02c", "#1f77b4", "#17becf", "#006400", "#8c564b"]
CONSTANT_COLOUR, HYBRID_COLOUR = "#c000c0", "#d4a000"


def levels(diagram) -> dict:
    """{subsystem path ('' the top): {'elk': graph, 'info': {...}, 'edges': {...}, ...}}."""
    out = {}

    def visit(d, prefix):
        g = LevelGraph(d, prefix)
        crumbs = prefix.rstrip("/")
        out[crumbs] = {"elk": g.elk, "info": g.info, "edges": g.edge_info,
                       "title": d.name, "description": d.description,
                       "file": getattr(d, "source", "") or ""}
        for name, item in d.blocks.items():
            if isinstance(item, Subsystem):
                visit(item, prefix + name + "/")
    visit(diagram, "")
    return out


def block_details(diagram, model) -> dict:
    """{block path: {'type', 'doc', 'params': [[name, value, unit]], 'colour', 'rate'}}."""
    rates = list(model.rates) if model is not None else []
    by_path = {cb.path: cb for cb in model.blocks} if model is not None else {}
    out = {}

    def visit(d, prefix):
        for name, item in d.blocks.items():
            path = prefix + name
            if isinstance(item, Subsystem):
                out[path] = {"type": "Subsystem", "doc": item.description, "params": [
                    [k, number(v) if _numeric(v) else str(v), ""]
                    for k, v in list(item.parameters.items())[:20]]}
                visit(item, path + "/")
                continue
            specs = type(item).parameter_specs()
            params = [[k, number(v) if _numeric(v) else _short(v),
                       getattr(specs.get(k), "unit", "")]
                      for k, v in item.params().items()]
            entry = {"type": type(item).__name__, "doc": type(item).description(),
                     "params": params}
            cb = by_path.get(path)
            if cb is not None:
                entry.update(_rate(cb.rate, rates))
            out[path] = entry
    visit(diagram, "")
    return out


def _numeric(v) -> bool:
    try:
        return np.asarray(v).dtype.kind in "biuf"
    except (TypeError, ValueError):
        return False


def _short(v) -> str:
    text = getattr(v, "__name__", None) or str(v)
    return text if len(text) <= 60 else text[:57] + "..."


def _rate(rate, rates) -> dict:
    if rate.is_constant:
        return {"colour": CONSTANT_COLOUR, "rate": "constant"}
    if rate.is_discrete:
        i = rates.index(rate)
        offset = f", offset {rate.offset:g} s" if rate.offset else ""
        return {"colour": RATE_COLOURS[i % len(RATE_COLOURS)],
                "rate": f"discrete {rate.period:g} s{offset}"}
    return {"rate": "continuous"}


def legend(details) -> list:
    """[[colour, text]] of the sample times present, fastest first."""
    seen = {}
    for d in details.values():
        if "colour" in d:
            seen.setdefault(d["rate"], d["colour"])
    return [[c, r] for r, c in seen.items()]


def resolve_signals(diagram, level_map) -> None:
    """Give every edge its `data`: the flat 'path.port' that computes its signal (through
    subsystems' exported outputs down to the block; an exported input's pill carries what
    drives the subsystem's port one level up)."""
    def leaf(text):
        item, path, port = find_endpoint(diagram, text, "from")
        while isinstance(item, Subsystem):
            item, path, port = find_endpoint(item, item.exported_outputs[port], "from",
                                             prefix=path + "/")
        return f"{path}.{port}"

    into = {}       # 'sub:in:port' -> the signal driving it
    for level in level_map.values():
        for e in level["edges"].values():
            into[e["target"]] = e["signal"]
    for path in sorted(level_map, key=lambda p: p.count("/") + (p != "")):
        for e in level_map[path]["edges"].values():
            name = e["signal"]
            if e["source"].split(":")[0].rsplit("/", 1)[-1].startswith(">"):
                name = into.get(f"{path}:in:{e['source'].rsplit(':', 1)[1]}", name)
                e["signal"] = name
                into[e["target"]] = name
            try:
                e["data"] = leaf(name)
            except BlocksimError:
                e["data"] = name


def _b64(a) -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype="<f8").tobytes()).decode("ascii")


def result_data(result, units=None) -> dict:
    """Signals (exact float64, base64), events, the run's summary."""
    units = units or {}
    meta_sig = result.meta.get("signals", {}) if isinstance(result.meta, dict) else {}
    times = {"t": _b64(result.t)}
    signals = {}
    for name in result.names:
        y = np.asarray(result[name], dtype=float)
        t_key = "t"
        if name in result.logs and name not in result.layout:
            t_key = f"t:{name}"
            times[t_key] = _b64(result.time_of(name))
        shape = list(y.shape[1:])
        flat = y.reshape(len(y), -1)
        unit = units.get(name) or meta_sig.get(name, {}).get("unit", "")
        signals[name] = {"shape": shape, "time": t_key, "unit": unit,
                         "y": [_b64(flat[:, i]) for i in range(flat.shape[1])]}
    s = result.stats
    summary = {"solver": s.get("solver", "?"), "steps": s.get("steps"),
               "rhs_evaluations": s.get("rhs_evaluations"), "events": s.get("events"),
               "t_start": s.get("t_start"), "t_end": s.get("t_end"),
               "wall_time": s.get("wall_time"),
               "warnings": list(result.meta.get("warnings", [])) if isinstance(
                   result.meta, dict) else [],
               "partial": bool(result.partial),
               "error": result.meta.get("error", "") if isinstance(result.meta, dict) else ""}
    events = [[float(t), b] for t, b, _c, _d in result.events]
    return {"times": times, "signals": signals, "aliases": dict(result.aliases),
            "events": events, "summary": summary}
