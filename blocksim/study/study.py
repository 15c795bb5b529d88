"""A study's outcome: one table row per member, saved as Parquet."""

from __future__ import annotations

import json
import os
import stat

from ..atomic import write_atomic
from ..errors import BlocksimError

COLUMNS_AFTER = ("status", "error", "wall_time", "member")


class Study:
    """`table`: a pandas DataFrame, one row per member in the study's order.

    Columns: every grid and sample parameter, every metric, then `status` ('ok' or
    'failed'), `error` (the message, '' when ok), `wall_time` (s) and `member` (a stable
    id). `parameters` and `metrics` name the columns of each kind; `units` gives each
    one's unit ('' where none is known); `skipped` counts the members not run because
    the study's folder held their results; `notes` says what was reused or run again.
    """

    def __init__(self, table, parameters, metrics, meta=None, skipped=0, notes=()):
        self.table, self.parameters, self.metrics = table, list(parameters), dict(metrics)
        self.meta, self.skipped, self.notes = dict(meta or {}), skipped, list(notes)

    @property
    def units(self) -> dict:
        """{parameter or metric: unit}, from the study file, sweep(units=) or a block
        parameter's declaration."""
        return dict(self.meta.get("units") or {})

    @property
    def failed(self):
        """The failed members' rows."""
        return self.table[self.table["status"] != "ok"]

    def summary(self):
        """Each metric's mean/min/max over the first grid parameter (a DataFrame; over
        all members without a grid); where every group has one member, only its value,
        and min and max of a one-member group are left empty (NaN)."""
        ok = self.table[self.table["status"] == "ok"]
        names = [m for m in self.metrics if m in ok]
        grid = self.meta.get("grid")
        first = (grid[0] if grid else None) if isinstance(grid, list) else \
            (self.parameters[0] if self.parameters else None)
        if first is None or not names:
            if len(ok) == 1:
                return ok[names].T.set_axis(["value"], axis=1)
            return ok[names].agg(["mean", "min", "max"]).T
        groups = ok.groupby(first)
        sizes = groups.size()
        if (sizes == 1).all():
            return groups[names].first()
        table = groups[names].agg(["mean", "min", "max"])
        for name in names:
            for what in ("min", "max"):
                table.loc[sizes == 1, (name, what)] = float("nan")
        table.insert(0, ("n", ""), sizes)
        return table

    def save(self, path):
        """Write the table to `path` (.parquet), atomically."""
        import pyarrow as pa
        import pyarrow.parquet as pq
        path = os.fspath(path)
        if not path.endswith(".parquet"):
            raise BlocksimError(f"cannot save a study as '{path}': use a .parquet file name")
        table = pa.Table.from_pandas(self.table, preserve_index=False)
        meta = {"parameters": self.parameters, "metrics": self.metrics, "meta": self.meta}
        table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                               b"blocksim.study": json.dumps(meta).encode()})
        return write_atomic(path, lambda f: pq.write_table(table, f), binary=True)

    @classmethod
    def load(cls, path) -> Study:
        """Read a study saved by `save` (or a study folder's table.parquet)."""
        import pyarrow as pa
        import pyarrow.parquet as pq
        path = os.fspath(path)
        if os.path.isdir(path):
            path = os.path.join(path, "table.parquet")
        try:
            if not stat.S_ISREG(os.stat(path).st_mode):
                raise ValueError("not a regular file")      # a FIFO would block the reader
            table = pq.read_table(path)
            meta = json.loads((table.schema.metadata or {})[b"blocksim.study"])
            frame = table.to_pandas()
            study = cls(frame, meta["parameters"], meta["metrics"], meta.get("meta"))
            _check(study, meta)
        except (OSError, KeyError, TypeError, ValueError, AttributeError, IndexError,
                RecursionError, pa.ArrowException) as exc:
            raise BlocksimError(f"{path}: not a blocksim study table "
                                f"({type(exc).__name__}: {str(exc)[:200]})") from None
        return study

    def __repr__(self):
        ok = int((self.table["status"] == "ok").sum()) if len(self.table) else 0
        return f"Study({len(self.table)} members, {ok} ok, metrics {list(self.metrics)})"


def _check(study, meta):
    """Refuse a table whose metadata or columns are not a study's (a crafted file)."""
    if not (isinstance(meta, dict) and isinstance(meta.get("parameters"), list)
            and all(isinstance(p, str) for p in meta["parameters"])
            and isinstance(meta.get("metrics"), dict)
            and all(isinstance(k, str) and isinstance(v, str) for k, v in meta["metrics"].items())
            and isinstance(meta.get("meta") or {}, dict)
            and isinstance(study.units, dict)
            and all(isinstance(k, str) and isinstance(v, str) for k, v in study.units.items())):
        raise ValueError("its metadata is not a study's")
    columns = study.parameters + list(study.metrics) + list(COLUMNS_AFTER)
    missing = [c for c in columns if c not in study.table.columns]
    if missing or len(set(columns)) != len(columns):
        raise ValueError(f"columns {missing or 'named twice'} in its metadata")
    t = study.table
    if not t["status"].isin(["ok", "failed"]).all():
        raise ValueError("a status other than 'ok' or 'failed'")
    for name in study.metrics:
        if not (t[name].dtype.kind == "f" or (len(t) == 0)):
            raise ValueError(f"metric column '{name}' is not numbers")
