"""A study's outcome: one table row per member, saved as Parquet."""

from __future__ import annotations

import json
import os

from ..atomic import write_atomic
from ..errors import BlocksimError

COLUMNS_AFTER = ("status", "error", "wall_time", "member")


class Study:
    """`table`: a pandas DataFrame, one row per member in the study's order.

    Columns: every grid and sample parameter, every metric, then `status` ('ok' or
    'failed'), `error` (the message, '' when ok), `wall_time` (s) and `member` (a stable
    id). `parameters` and `metrics` name the columns of each kind; `skipped` counts the
    members a resumed study found already finished.
    """

    def __init__(self, table, parameters, metrics, meta=None, skipped=0):
        self.table, self.parameters, self.metrics = table, list(parameters), dict(metrics)
        self.meta, self.skipped = dict(meta or {}), skipped

    @property
    def failed(self):
        """The failed members' rows."""
        return self.table[self.table["status"] != "ok"]

    def summary(self):
        """Each metric's mean/min/max over the first parameter (a DataFrame)."""
        ok = self.table[self.table["status"] == "ok"]
        names = [m for m in self.metrics if m in ok]
        if not self.parameters or not names:
            return ok[names].agg(["mean", "min", "max"]).T
        return ok.groupby(self.parameters[0])[names].agg(["mean", "min", "max"])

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
        import pyarrow.parquet as pq
        path = os.fspath(path)
        if os.path.isdir(path):
            path = os.path.join(path, "table.parquet")
        try:
            table = pq.read_table(path)
            meta = json.loads(table.schema.metadata[b"blocksim.study"])
        except (OSError, KeyError, TypeError, ValueError) as exc:
            raise BlocksimError(f"{path}: not a blocksim study table ({exc})") from None
        return cls(table.to_pandas(), meta["parameters"], meta["metrics"], meta.get("meta"))

    def __repr__(self):
        ok = int((self.table["status"] == "ok").sum()) if len(self.table) else 0
        return f"Study({len(self.table)} members, {ok} ok, metrics {list(self.metrics)})"
