"""A study's plot (`blocksim plot DIR`): each metric against the swept parameter.

One axis per metric, the first parameter along x (in its own values where they are
numbers, with its unit), the metric's name and unit on y and its expression as the
title. Each group of members at one x is drawn as its points, or as a box plot where
it has at least BOX_MIN members, with a line through the groups' means (medians for
boxes). A second parameter of up to MAX_SERIES values gives one labelled series per
value; with more values (seeds, say) its members are pooled into the groups, as are
Monte Carlo draws. A study of draws alone is drawn as points against the first sampled
parameter, without lines.
"""

from __future__ import annotations

import os

import numpy as np

from ..errors import BlocksimError

BOX_MIN = 5          # members of a group drawn as a box plot, not as points
MAX_SERIES = 8       # values of the second parameter drawn as separate series


def label(name: str, unit: str) -> str:
    """'k [N/m]', or 'k' where no unit is known."""
    return f"{name} [{unit}]" if unit else name


def plot_study(folder, output=None):
    """Draw the study saved in `folder` (its table.parquet) to `output` (default
    folder/study.png); returns the path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..atomic import save_figure
    from ..study.study import Study
    study = Study.load(folder)
    if not (study.table["status"] == "ok").any() or not study.metrics:
        raise BlocksimError(f"{folder}: no finished member to plot")
    fig = study_figure(study)
    out = save_figure(fig, output or os.path.join(folder, "study.png"), dpi=110)
    plt.close(fig)
    return out


def study_figure(study):
    """The figure of a Study: one axis per metric (see the module docstring)."""
    import matplotlib.pyplot as plt
    table = study.table[study.table["status"] == "ok"]
    names = list(study.metrics)
    units = study.units
    grid = study.meta.get("grid")
    grid = list(grid) if isinstance(grid, list) else study.parameters
    first = study.parameters[0] if study.parameters else None
    second = study.parameters[1] if len(study.parameters) > 1 else None
    if second is not None and (second not in grid or table[second].nunique() > MAX_SERIES):
        second = None
    lines = first is None or first in grid
    fig, axes = plt.subplots(len(names), 1, figsize=(7, 2.8 * len(names)), squeeze=False,
                             layout="constrained")
    for ax, name in zip(axes[:, 0], names):
        _metric_axis(ax, table, name, first, second, lines)
        if first:
            ax.set_xlabel(label(first, units.get(first, "")))
        ax.set_ylabel(label(name, units.get(name, "")))
        ax.set_title(study.metrics[name], fontsize=9)
        ax.grid(True, alpha=0.3)
    return fig


def _metric_axis(ax, table, name, first, second, lines):
    xs = sorted(table[first].unique()) if first else ["all"]
    numeric = first is not None and all(_is_number(x) for x in xs)
    position = ({x: float(x) for x in xs} if numeric else {x: float(i) for i, x in enumerate(xs)})
    spacing = np.min(np.diff(sorted(position.values()))) if len(xs) > 1 else 1.0
    series = sorted(table[second].unique()) if second else [None]
    width = 0.4 * spacing / len(series)
    for i, value in enumerate(series):
        rows = table if value is None else table[table[second] == value]
        colour = f"C{i}"
        shift = (i - (len(series) - 1) / 2) * width
        centres, at = [], []
        for x in xs:
            values = (rows[rows[first] == x] if first else rows)[name].to_numpy(float)
            if not len(values):
                continue
            p = position[x] + (shift if any(len(_group(rows, first, y, name)) >= BOX_MIN
                                            for y in xs) else 0.0)
            if len(values) >= BOX_MIN:
                ax.boxplot(values, positions=[p], widths=width, manage_ticks=False,
                           boxprops={"color": colour}, whiskerprops={"color": colour},
                           capprops={"color": colour}, medianprops={"color": colour},
                           flierprops={"markeredgecolor": colour, "markersize": 4})
                centres.append(float(np.median(values)))
            else:
                ax.plot(np.full(len(values), p), values, "o", color=colour, markersize=4,
                        gid="members")
                centres.append(float(np.mean(values)))
            at.append(p)
        tag = None if value is None else f"{second} = {_shown(value)}"
        if lines:
            ax.plot(at, centres, "-", color=colour, linewidth=1.2, label=tag, gid="centres")
    if second:
        ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
    if not numeric:
        ax.set_xticks([position[x] for x in xs], [_shown(x) for x in xs])


def _group(rows, first, x, name):
    return (rows[rows[first] == x] if first else rows)[name]


def _is_number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def _shown(value) -> str:
    return f"{value:g}" if isinstance(value, (float, np.floating)) else str(value)
