"""A study's part of the page: the member table (failed members marked), each metric's
points or box-plot statistics per value of each swept parameter, and the traces of the
members whose results were kept (`sweep(..., keep_traces=True)`)."""

from __future__ import annotations

import math
import os

import numpy as np

from ...errors import BlocksimError

BOX_MIN = 5            # a group of at least this many members is drawn as a box plot
MAX_TRACES = 40        # kept traces embedded in one page


def load_study(study):
    """(Study, folder or None) from a Study or a study folder, read through Study.load."""
    from ...study import Study
    if isinstance(study, Study):
        return study, None
    folder = os.fspath(study)
    if not os.path.isdir(folder):
        raise BlocksimError(f"--study {folder}: not a study folder (blocksim sweep --out DIR)")
    return Study.load(folder), folder


def _cell(v):
    if isinstance(v, (float, np.floating)):
        return None if not math.isfinite(float(v)) else float(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (list, tuple, np.ndarray)):
        return str(list(np.asarray(v).tolist()))
    return v if isinstance(v, (int, str, bool)) or v is None else str(v)


def groups(table, parameter, metric) -> dict:
    """Per value of `parameter` (ok members): the points, and where the group has at
    least BOX_MIN members its quartiles, whiskers (1.5 IQR, numpy's linear percentiles)."""
    ok = table[table["status"] == "ok"]
    out = []
    for value, rows in ok.groupby(parameter, sort=True):
        y = np.asarray(rows[metric], dtype=float)
        y = y[np.isfinite(y)]
        entry = {"x": _cell(value), "points": y.tolist()}
        if len(y) >= BOX_MIN:
            q1, med, q3 = np.percentile(y, [25, 50, 75])
            iqr = q3 - q1
            inside = y[(y >= q1 - 1.5 * iqr) & (y <= q3 + 1.5 * iqr)]
            entry["box"] = [float(inside.min()), float(q1), float(med), float(q3),
                            float(inside.max())]
        out.append(entry)
    return out


def study_data(study, folder) -> dict:
    table = study.table
    columns = [str(c) for c in table.columns]
    rows = [[_cell(v) for v in r] for r in table.itertuples(index=False, name=None)]
    numeric = [p for p in study.parameters
               if np.issubdtype(np.asarray(table[p]).dtype, np.number)]
    charts = {m: {p: groups(table, p, m) for p in numeric} for m in study.metrics
              if m in table}
    traces = {}
    if folder is not None and "member" in table:
        from ...run.result import Result
        from .page_data import result_data
        for member in list(table["member"])[:MAX_TRACES]:
            path = os.path.join(folder, "traces", f"{member}.npz")
            if os.path.isfile(path):
                traces[str(member)] = result_data(Result.load(path))
    return {"columns": columns, "rows": rows, "parameters": list(study.parameters),
            "metrics": list(study.metrics), "charts": charts, "traces": traces,
            "failed": int((table["status"] != "ok").sum())}
