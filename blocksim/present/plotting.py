"""Plots of a Result: traces against time, one axis per signal group.

`plot_result(result, signals=None, preset=None, path=None)` groups the signals by
block ('x.out' and 'x.err' share an axis; each exported port of a subsystem,
'motor.omega', is a quantity of its own), gives a vector signal an axis of its own
with its components labelled, and puts names and units (from the result's metadata,
written by `blocksim run` from the ports' declared units) on the axes. Units that only
relate to another signal ('in/s', '∫in·dt') are left off. A preset is plain data
naming the panels:

    PRESETS["msd"] = {"title": "...", "panels": [
        {"signals": ["x.out"], "title": "position", "ylabel": "x", "unit": "m",
         "labels": ["x"]}, ...]}

The panel rule: traces share a panel only if each one's own range (max − min) is at
least a tenth of the range they span together (SHARE_RATIO); otherwise a small wiggle
next to a large offset would be drawn flat, and each component (or signal) gets a
panel of its own. Constant traces never force a split. Legends sit to the right of
their panel, outside the data, in as many columns as the panel's height needs.

A result file may carry its own presets in `result.meta["plot_presets"]`; those are
found by name too. matplotlib is used without a display (the Agg backend).
"""

from __future__ import annotations

import numpy as np

from ..atomic import save_figure
from ..errors import BlocksimError, did_you_mean
from ..files.plot_presets import check_preset

MAX_AXES = 12   # a plot of everything shows at most this many panels
SHARE_RATIO = 10.0   # traces share a panel if each range is >= 1/SHARE_RATIO of their span
PANEL_HEIGHT = 1.9   # inches per panel
LEGEND_FONT = 8

PRESETS: dict[str, dict] = {
    "msd": {
        "title": "mass-spring-damper",
        "panels": [
            {"signals": ["x.out"], "title": "position", "ylabel": "x", "unit": "m",
             "labels": ["x"]},
            {"signals": ["v.out"], "title": "velocity", "ylabel": "v", "unit": "m/s",
             "labels": ["v"]},
        ],
    },
}


def register_preset(name: str, spec: dict) -> dict:
    """Add (or replace) a preset: {'title': ..., 'panels': [{'signals': [...], ...}]}."""
    check_preset(name, spec)
    PRESETS[name] = spec
    return spec


def presets_for(result) -> dict:
    """The built-in presets and those stored in `result.meta['plot_presets']`."""
    found = dict(PRESETS)
    found.update((result.meta or {}).get("plot_presets") or {})
    return found


def signal_groups(result, signals=None) -> list[dict]:
    """Panels (as preset panels) for `signals` (default: every signal of the result)."""
    names = list(signals) if signals else _default_signals(result)
    for name in names:
        if name not in result:
            raise BlocksimError(f"no signal '{name}' in the result."
                                + did_you_mean(name, result.names + list(result.aliases)))
    panels, by_block = [], {}
    for name in names:
        shape = np.shape(result[name])[1:]
        unit = _axis_unit(_info(result, name).get("unit", ""))
        if shape != ():
            labels = _component_labels(name, shape)
            values = np.asarray(result[name], dtype=float)
            if share_panel(values.reshape(len(values), -1)):
                panels.append({"signals": [name], "title": name, "unit": unit,
                               "labels": labels})
            else:
                panels += [{"signals": [c], "title": c, "unit": unit, "labels": [c]}
                           for c in labels]
            continue
        # one block's outputs share an axis; a subsystem's ports are separate quantities
        block = name if name in result.aliases else (name.rpartition(".")[0] or name)
        key = (block, unit)
        if key not in by_block:
            by_block[key] = {"signals": [], "title": block, "unit": unit, "labels": []}
            panels.append(by_block[key])
        by_block[key]["signals"].append(name)
        by_block[key]["labels"].append(name)
    out = []
    groups = {id(panel) for panel in by_block.values() if len(panel["signals"]) > 1}
    for panel in panels:    # one block's scalar outputs of different scales: split too
        columns = [np.asarray(result[n], dtype=float) for n in panel["signals"]] \
            if id(panel) in groups else []
        if len({len(c) for c in columns}) == 1 and not share_panel(np.column_stack(columns)):
            out += [{**panel, "signals": [n], "title": n, "labels": [n]}
                    for n in panel["signals"]]
        else:
            out.append(panel)
    return out


def share_panel(y) -> bool:
    """The panel rule (module docstring) for traces `y` of shape (n_times, n_traces)."""
    y = np.asarray(y, dtype=float)
    if y.ndim != 2 or y.shape[1] < 2 or y.shape[0] == 0:
        return True
    finite = np.where(np.isfinite(y), y, np.nan)
    if np.all(np.isnan(finite)):
        return True
    with np.errstate(all="ignore"):
        lo, hi = np.nanmin(finite, axis=0), np.nanmax(finite, axis=0)
    ranges = np.nan_to_num(hi - lo)
    span = np.nanmax(hi) - np.nanmin(lo)
    scale = max(float(np.nanmax(np.abs(finite))), 1e-300)
    moving = ranges > 1e-12 * scale        # constant traces (or rounding noise) never split
    return bool(np.all(ranges[moving] * SHARE_RATIO >= span))


def plot_result(result, signals=None, preset=None, path=None, title=None):
    """Draw the traces of `result` (see the module docstring); save to `path` if given.

    Returns the matplotlib Figure."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    if preset is not None:
        spec = _preset(result, preset)
        panels, title = spec["panels"], title or spec.get("title")
        if signals:
            wanted = set(signals)
            panels = [p for p in panels if wanted & set(p["signals"])]
    else:
        panels = signal_groups(result, signals)
    if not panels:
        raise BlocksimError("nothing to plot: the result holds no signals")
    dropped = len(panels) - MAX_AXES
    panels = panels[:MAX_AXES]
    fig, axes = plt.subplots(len(panels), 1, sharex=True, squeeze=False, layout="constrained",
                             figsize=(8.0, 1.2 + PANEL_HEIGHT * len(panels)))
    unknown = [panel.get("title") or ", ".join(panel["signals"]) for ax, panel
               in zip(axes[:, 0], panels) if not _draw_panel(ax, result, panel)]
    # a missing unit is said once for the figure, not as '[any]' on each axis
    note = (f"\nno unit known for {', '.join(unknown)} (a block's `unit:` in the file gives one)"
            if unknown else "")
    axes[-1, 0].set_xlabel("time [s]" + note)
    heading = title or (result.meta or {}).get("model") or ""
    if dropped > 0:
        heading += f" (first {MAX_AXES} panels of {MAX_AXES + dropped}; choose with --signals)"
    if heading:
        fig.suptitle(heading)
    if path is not None:
        save_figure(fig, path, dpi=120)
    return fig


def _draw_panel(ax, result, panel):
    labels = list(panel.get("labels") or [])
    k = 0
    for name in panel["signals"]:
        name, component = _component(name)
        if name not in result:
            raise BlocksimError(f"preset signal '{name}' is not in the result."
                                + did_you_mean(name, result.names + list(result.aliases)))
        t, y = result.time_of(name), np.asarray(result[name], dtype=float)
        if component is not None:
            y = y[(slice(None),) + component]
        y = y.reshape(len(y), -1)
        # a discrete block's output is held between its sample hits: draw it as steps
        held = _info(result, name).get("discrete", False)
        for j in range(y.shape[1]):
            label = labels[k] if k < len(labels) else (name if y.shape[1] == 1 else f"{name}[{j}]")
            ax.plot(t, y[:, j], label=label, lw=1.4,
                    drawstyle="steps-post" if held else "default")
            k += 1
    unit = panel.get("unit") or _axis_unit(_info(result, _component(panel["signals"][0])[0])
                                           .get("unit", ""))
    ylabel = panel.get("ylabel") or ""
    if unit:
        ylabel = f"{ylabel} [{unit}]" if ylabel else f"[{unit}]"
    ax.set_ylabel(ylabel)
    if panel.get("title"):
        ax.set_title(panel["title"], loc="left", fontsize=10)
    ax.grid(True, alpha=0.3)
    if k > 1:
        outside_legend(ax, k)
    return bool(unit)


def outside_legend(ax, entries, height=PANEL_HEIGHT):
    """A legend to the right of `ax`, outside the data, in as many columns as a panel
    `height` inches tall needs for `entries` lines (constrained layout makes room)."""
    rows = max(1, int(height * 72 / (LEGEND_FONT * 1.7)))
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
              fontsize=LEGEND_FONT, ncols=-(-entries // rows), frameon=False)


def _component(name):
    """'arm.tip[2]' → ('arm.tip', (2,)): one component of a vector signal."""
    base, bracket, rest = name.partition("[")
    if not bracket or not rest.endswith("]"):
        return name, None
    try:
        return base, tuple(int(i) for i in rest[:-1].split(","))
    except ValueError:
        return name, None


def _axis_unit(unit) -> str:
    """A declared unit fit for an axis: SI text, not one relative to another signal."""
    from .units import is_absolute
    return unit if is_absolute(unit) else ""


def _info(result, name) -> dict:
    """What `blocksim run` stored about a signal: unit, block type, discrete or not."""
    info = (result.meta or {}).get("signals") or {}
    return info.get(result.aliases.get(name, name)) or info.get(name) or {}


def _default_signals(result) -> list[str]:
    logged = (result.meta or {}).get("log") or []
    names = [n for n in logged if n in result]
    return names or list(result.names)


def _component_labels(name, shape):
    return [f"{name}[{','.join(map(str, idx))}]" for idx in np.ndindex(*shape)]


def _preset(result, name):
    found = presets_for(result)
    if name not in found:
        raise BlocksimError(f"unknown plot preset '{name}'." + did_you_mean(name, found))
    return check_preset(name, found[name])


def signal_metadata(model) -> dict:
    """{signal name: {'unit', 'type', 'discrete'}} of a compiled model, for result.meta."""
    from .units import signal_units
    units = signal_units(model)
    info = {}
    for sig in model.signals:
        cb = model.blocks[sig.block]
        info[sig.name] = {"unit": units[sig.name], "type": cb.type_name,
                          "discrete": bool(cb.rate.is_discrete or cb.rate.is_constant)}
    return info
