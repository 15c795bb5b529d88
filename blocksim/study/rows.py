"""A member's row: how its run went, and each metric with the expression that gave it.

    {"format": 2, "member": "3f0c...", "run": "ok" | "failed", "error": "", "retry": false,
     "wall_time": 0.12, "metrics": {"x_max": {"expression": "max(x.out)", "value": 1.83,
                                              "error": ""}}}

Metrics are not part of the run: a metric whose expression changed, or that is new, is
evaluated again (from the kept trace, or by running the member again); a run that
failed is kept unless it failed for a reason outside the member (`retry`: a lost worker,
an exception that is no blocksim error). A metric that failed or gave NaN fails its
member in the table.
"""

from __future__ import annotations

import math

FORMAT = 2


def new_row(member: str) -> dict:
    return {"format": FORMAT, "member": member, "run": "ok", "error": "", "retry": False,
            "wall_time": 0.0, "metrics": {}}


def failed_row(member: str, error: str, retry: bool, wall_time=float("nan")) -> dict:
    return {**new_row(member), "run": "failed", "error": error, "retry": retry,
            "wall_time": wall_time}


def evaluate(row: dict, metric_list, result) -> None:
    """Put each metric of `metric_list` over `result` into `row`."""
    from ..errors import BlocksimError
    for metric in metric_list:
        entry = {"expression": metric.text, "value": None, "error": ""}
        try:
            value = metric(result)
        except BlocksimError as exc:
            entry["error"] = str(exc)
        except Exception as exc:  # noqa: BLE001 - a metric's bug must not end the study
            entry["error"] = f"metric '{metric.name}': {type(exc).__name__}: {exc}"
        else:
            if math.isnan(value):
                entry["error"] = f"metric '{metric.name}' ({metric.text}) is NaN"
            else:
                entry["value"] = value
        row["metrics"][metric.name] = entry


def problem(row, member: str) -> str | None:
    """Why `row` (read back from a file) is not a member row of `member`; None if it is."""
    if not isinstance(row, dict):
        return f"a {type(row).__name__}, not a row"
    want = {"format": int, "member": str, "run": str, "error": str, "retry": bool,
            "wall_time": (int, float), "metrics": dict}
    if set(row) != set(want):
        return f"keys {sorted(map(str, row))}, expected {sorted(want)}"
    for key, kind in want.items():
        if not isinstance(row[key], kind) or (kind is int and isinstance(row[key], bool)):
            return f"'{key}' is a {type(row[key]).__name__}"
    if row["format"] != FORMAT or row["member"] != member or row["run"] not in ("ok", "failed"):
        return "another format, member or run status"
    for name, entry in row["metrics"].items():
        if not (isinstance(entry, dict) and set(entry) == {"expression", "value", "error"}
                and isinstance(entry["expression"], str) and isinstance(entry["error"], str)
                and (entry["value"] is None or (isinstance(entry["value"], (int, float))
                                                and not isinstance(entry["value"], bool)
                                                and not math.isnan(entry["value"])))
                and (entry["value"] is None) == bool(entry["error"])):
            return f"metric '{name}' is not a metric entry"
    return None


def missing(row: dict, metric_list) -> list[str]:
    """The metrics of `metric_list` that `row` lacks or holds for another expression."""
    if row["run"] != "ok":
        return []
    return [m.name for m in metric_list
            if row["metrics"].get(m.name, {}).get("expression") != m.text]


def reusable(row: dict) -> bool:
    """Whether a row read back stands for this run (a failure outside the member does not)."""
    return not row["retry"]


def table_fields(row: dict, metric_list) -> dict:
    """The row's columns in the study's table: each metric, status, error, wall_time."""
    out = {m.name: float("nan") for m in metric_list}
    errors = [row["error"]] if row["run"] != "ok" else []
    if row["run"] == "ok":
        for m in metric_list:
            entry = row["metrics"][m.name]
            if entry["error"]:
                errors.append(entry["error"])
            else:
                out[m.name] = float(entry["value"])
    out.update(status="failed" if errors else "ok", error="; ".join(errors),
               wall_time=float(row["wall_time"]), member=row["member"])
    return out
