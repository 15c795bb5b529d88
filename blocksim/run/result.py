"""Result: the time vector, named signal arrays, states, statistics — saved atomically.

`result["x.out"]` is an array of shape (n_times, *shape). At an event instant (a located
zero crossing, a scheduled time event) the result holds two rows at the same t: the
left value (before the event, modes held) and then the right value (after the event
actions and the new modes); `left_rows` marks the first, `interpolate(..., side=)`
respects them and `events` lists what happened there. Names are 'path.port',
subsystem port aliases, and the names Scope/ToWorkspace blocks log under (those may be
decimated: `result.time_of(name)` gives their times). `save` writes .npz (lossless,
self-describing: a JSON header travels with the arrays) or .csv (one table; a comment
line carries the header) through a temporary file and an atomic rename. A failed run's
result is marked partial (`result.partial`, `meta['error']`), in memory and in its files.
"""

from __future__ import annotations

import json
import os
import stat
import zipfile
import zlib
from collections.abc import Iterable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..atomic import write_atomic
from ..errors import BlocksimError, did_you_mean
from ..compiler.model import SimState
from .npzread import read_npz

if TYPE_CHECKING:
    import pandas

FORMAT = "blocksim-result-1"
VOLATILE = ("wall_time",)   # statistics left out of files, so equal runs give equal files


class ResultKeyError(BlocksimError, KeyError):
    def __str__(self) -> str:
        return self.args[0]


class Result:
    """What a run computed; see the module docstring."""

    def __init__(self, t: Any, values: Any, layout: dict[str, tuple[int, tuple]],
                 states: Any = None, state_names: tuple | list = (),
                 final_state: SimState | None = None, stats: dict | None = None,
                 logs: dict | None = None, parameters: dict | None = None,
                 meta: dict | None = None, aliases: dict[str, str] | None = None) -> None:
        self.t = np.asarray(t, dtype=float)
        self.values = np.asarray(values, dtype=float).reshape(len(self.t), -1)
        self.layout = dict(layout)          # name -> (offset, shape)
        self.states = (np.zeros((len(self.t), 0)) if states is None
                       else np.asarray(states, dtype=float).reshape(len(self.t), -1))
        self.state_names = list(state_names)
        self.final_state = final_state
        self.stats = dict(stats or {})
        self.logs = dict(logs or {})        # name -> (times, values)
        self.parameters = dict(parameters or {})
        self.meta = dict(meta or {})
        self.aliases = {k: v for k, v in (aliases or {}).items() if v in self.layout}

    # ---- access ---------------------------------------------------------------------
    @property
    def names(self) -> list[str]:
        return list(self.layout) + [n for n in self.logs if n not in self.layout]

    def __contains__(self, name: object) -> bool:
        return name in self.layout or name in self.logs or name in self.aliases

    def __getitem__(self, name: str) -> np.ndarray:
        name = self.aliases.get(name, name)
        if name in self.layout:
            offset, shape = self.layout[name]
            size = int(np.prod(shape, dtype=int))
            return self.values[:, offset:offset + size].reshape((len(self.t),) + tuple(shape))
        if name in self.logs:
            return self.logs[name][1]
        raise ResultKeyError(f"no signal '{name}' in this result."
                             + did_you_mean(name, self.names + list(self.aliases)))

    def time_of(self, name: str) -> np.ndarray:
        """The times at which signal `name` was recorded (s)."""
        name = self.aliases.get(name, name)
        if name in self.logs and name not in self.layout:
            return self.logs[name][0]
        self[name]
        return self.t

    def state(self, name: str) -> np.ndarray:
        """A continuous state's trajectory by its name ('path' or 'path[i]')."""
        if name not in self.state_names:
            raise ResultKeyError(f"no state '{name}'." + did_you_mean(name, self.state_names))
        return self.states[:, self.state_names.index(name)]

    @property
    def partial(self) -> bool:
        """True if the run that made this result failed: it ends where the failure was
        (`meta['error']` says why), not at the run's final time."""
        return bool(self.meta.get("partial", False))

    def final(self, name: str) -> float | np.ndarray:
        """The last value of a signal."""
        return self[name][-1]

    @property
    def left_rows(self) -> np.ndarray:
        """Bool per row: True for the left side of an event instant (the next row has
        the same t and holds the right side)."""
        left = np.zeros(len(self.t), dtype=bool)
        left[:-1] = self.t[:-1] == self.t[1:]
        return left

    def interpolate(self, name: str, times: Any, side: str = "right") -> np.ndarray:
        """Signal `name` linearly interpolated at `times` (s), shape (len(times), *shape).

        Between recorded rows the interpolation is linear; at an event instant (two rows
        at one t) side='right' gives the value after the event, side='left' the value
        before it, and neither ever mixes the two sides. Outside the recorded times the
        end values are held."""
        if side not in ("left", "right"):
            raise BlocksimError(f"interpolate: side must be 'left' or 'right', got {side!r}")
        t, y = self.time_of(name), self[name]
        tau = np.atleast_1d(np.asarray(times, dtype=float))
        n = len(t)
        if n == 0:
            raise BlocksimError(f"interpolate: '{name}' has no recorded values")
        if side == "right":   # the segment [a, a+1] with t[a] <= tau < t[a+1], a the last such row
            a = np.clip(np.searchsorted(t, tau, side="right") - 1, 0, n - 1)
            b = np.minimum(a + 1, n - 1)
        else:                 # the segment [b-1, b] with t[b-1] < tau <= t[b], b the first such row
            b = np.clip(np.searchsorted(t, tau, side="left"), 0, n - 1)
            a = np.maximum(b - 1, 0)
        ta, tb = t[a], t[b]
        span = tb - ta
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.where(span > 0, (tau - ta) / np.where(span > 0, span, 1.0),
                         0.0 if side == "right" else 1.0)
        w = np.clip(w, 0.0, 1.0).reshape((-1,) + (1,) * (y.ndim - 1))
        return y[a] + w * (y[b] - y[a])

    @property
    def events(self) -> EventTable:
        """What happened at each event: time (s), block, crossing (the index of the block's
        zero-crossing signal, −1 for a scheduled time event), direction (+1 rising, −1
        falling, 0 for a time event); one row per signal that fired."""
        return EventTable(self.stats.get("event_log", []))

    def to_dataframe(self) -> pandas.DataFrame:
        """The main table as a pandas DataFrame (pandas must be installed)."""
        try:
            import pandas as pd
        except ImportError:
            raise BlocksimError("Result.to_dataframe() needs pandas, which is not installed; "
                                "result.t and result[name] give the same data as arrays") from None
        columns, data = _columns(self)
        return pd.DataFrame(data, columns=columns, index=pd.Index(self.t, name="t"))

    def __repr__(self) -> str:
        return (f"Result({len(self.t)} times from {self.t[0] if len(self.t) else 0:g} to "
                f"{self.t[-1] if len(self.t) else 0:g} s, {len(self.names)} signals)")

    # ---- files ---------------------------------------------------------------------
    def header(self) -> dict[str, Any]:
        fs = self.final_state
        return {
            "format": FORMAT,
            "layout": {k: [int(o), list(s)] for k, (o, s) in self.layout.items()},
            "state_names": self.state_names,
            # wall time varies run to run; the file holds only what the diagram determines
            "stats": _jsonable({k: v for k, v in self.stats.items() if k not in VOLATILE}),
            "parameters": _jsonable(self.parameters),
            "meta": _jsonable(self.meta),
            "logs": {k: list(np.shape(v[1])[1:]) for k, v in self.logs.items()},
            "aliases": self.aliases,
            "final_state": None if fs is None else {
                "t": fs.t, "held": {str(i): np.asarray(v).tolist()
                                    for i, v in enumerate(fs.held) if v is not None},
                "modes": None if fs.modes is None else np.asarray(fs.modes).tolist(),
                # JSON writes floats by repr, so the warm starts come back to the bit
                "loop_guesses": {str(k): np.asarray(v).tolist()
                                 for k, v in (fs.loop_guesses or {}).items()}},
        }

    def save(self, path: str | os.PathLike) -> str:
        """Write to `path` (.npz or .csv), atomically: a reader never sees half a file."""
        path = os.fspath(path)
        ext = os.path.splitext(path)[1].lower()
        if ext not in (".npz", ".csv"):
            raise BlocksimError(f"cannot save a result as '{path}': use a .npz or .csv file name")
        if ext == ".npz":
            return write_atomic(path, self._write_npz, binary=True)
        return write_atomic(path, lambda f: f.write(self._csv_text()))

    def _write_npz(self, f):
        arrays = {"t": self.t, "values": self.values, "states": self.states,
                  "header": np.array(json.dumps(self.header()))}
        for i, (times, vals) in enumerate(self.logs.values()):   # names are in the header
            arrays[f"log{i}_t"], arrays[f"log{i}_v"] = times, vals
        if self.final_state is not None:
            arrays["final_x"], arrays["final_d"] = self.final_state.x, self.final_state.d
        # np.savez stamps each member with the current time; a fixed stamp makes the
        # same result the same bytes
        with zipfile.ZipFile(f, "w", compression=zipfile.ZIP_DEFLATED) as z:
            for name, value in arrays.items():
                info = zipfile.ZipInfo(name + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                with z.open(info, "w", force_zip64=True) as member:
                    np.lib.format.write_array(member, np.asanyarray(value), allow_pickle=False)

    def _csv_text(self) -> str:
        columns, data = _columns(self)
        extra_cols, extra = [], []
        for name, (times, vals) in self.logs.items():
            if name in self.layout:
                continue
            flat = np.asarray(vals, dtype=float).reshape(len(times), -1)
            col = np.full((len(self.t), flat.shape[1]), np.nan)
            idx = np.searchsorted(self.t, times)
            col[np.clip(idx, 0, len(self.t) - 1)] = flat
            extra.append(col)
            extra_cols += _flat_names(name, np.shape(vals)[1:])
        table = (np.column_stack([self.t, data, self.states] + extra) if len(self.t)
                 else np.zeros((0, 1)))
        names = ["t"] + columns + [f"state:{n}" for n in self.state_names] + extra_cols
        lines = ["# " + json.dumps(self.header()), ",".join(names)]
        for row in table:
            lines.append(",".join("" if np.isnan(v) else repr(float(v)) for v in row))
        return "\n".join(lines) + "\n"

    @staticmethod
    def is_partial_file(path: str | os.PathLike) -> bool:
        """True if `path` holds a result marked partial (a failed run's); False if it
        holds a complete one, or anything else. Reads only the header."""
        path = os.fspath(path)
        try:
            if path.lower().endswith(".csv"):
                with open(path, encoding="utf-8") as f:
                    first = f.readline(1 << 20)
                head = json.loads(first[2:]) if first.startswith("# ") else {}
            else:
                with zipfile.ZipFile(path) as z, z.open("header.npy") as member:
                    head = json.loads(str(np.lib.format.read_array(member, allow_pickle=False)))
            return head.get("format") == FORMAT and bool(head.get("meta", {}).get("partial"))
        except Exception:   # unreadable: not known to be partial, so worth keeping
            return False

    @classmethod
    def load(cls, path: str | os.PathLike) -> Result:
        """Read a result written by `save`."""
        path = os.fspath(path)
        ext = os.path.splitext(path)[1].lower()
        try:
            if ext in (".npz", ".csv") and not stat.S_ISREG(os.stat(path).st_mode):
                raise BlocksimError(f"{path}: not a regular file")   # a FIFO would block
            if ext == ".npz":
                return cls._load_npz(path)
            if ext == ".csv":
                return cls._load_csv(path)
        except BlocksimError:
            raise
        except (OSError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
            raise BlocksimError(f"{path}: cannot read the result file, it is damaged or "
                                f"incomplete ({_brief(exc)})") from None
        except (ValueError, KeyError, TypeError, AttributeError, IndexError, OverflowError,
                RecursionError, MemoryError) as exc:   # a crafted or foreign header
            raise BlocksimError(f"{path}: not a readable blocksim result ({_brief(exc)})") from None
        raise BlocksimError(f"cannot load '{path}': use a .npz or .csv file")

    @classmethod
    def _from_header(cls, head, t, values, states, logs, final_x, final_d):
        if head.get("format") != FORMAT:
            raise ValueError(f"format {head.get('format')!r}, expected {FORMAT!r}")
        _check_layout(head, t, values, states)
        layout = {k: (o, tuple(s)) for k, (o, s) in head["layout"].items()}
        fs = None
        if head.get("final_state") is not None and final_x is not None:
            held_map = head["final_state"]["held"]
            n = max([int(k) for k in held_map] + [-1]) + 1
            held = [None] * n
            for k, v in held_map.items():
                held[int(k)] = np.array(v, dtype=float)
            modes = head["final_state"].get("modes")
            guesses = {int(k): np.array(v, dtype=float)
                       for k, v in head["final_state"].get("loop_guesses", {}).items()}
            fs = SimState(head["final_state"]["t"], np.asarray(final_x, dtype=float),
                          np.asarray(final_d, dtype=float), held,
                          None if modes is None else np.asarray(modes, dtype=float),
                          guesses or None)
        return cls(t, values, layout, states, head["state_names"], fs, head["stats"], logs,
                   head["parameters"], head["meta"], head.get("aliases"))

    @classmethod
    def _load_npz(cls, path):
        z = read_npz(path)
        head = json.loads(str(z["header"]))
        if not isinstance(head, dict):
            raise ValueError("the header is not a mapping")
        logs = {name: (z[f"log{i}_t"], z[f"log{i}_v"]) for i, name in enumerate(head["logs"])}
        return cls._from_header(head, z["t"], z["values"], z["states"], logs,
                                z.get("final_x"), z.get("final_d"))

    @classmethod
    def _load_csv(cls, path):
        with open(path, encoding="utf-8") as f:
            first = f.readline()
            if not first.startswith("# "):
                raise ValueError("missing the '# {header}' first line")
            head = json.loads(first[2:])
            f.readline()
            rows = [[float(v) if v else np.nan for v in line.rstrip("\n").split(",")]
                    for line in f if line.strip()]
        width = sum(int(np.prod(s, dtype=int)) for _, s in head["layout"].values())
        table = np.array(rows, dtype=float).reshape(len(rows), -1)
        t = table[:, 0]
        values = table[:, 1:1 + width]
        ns = len(head["state_names"])
        states = table[:, 1 + width:1 + width + ns]
        col = 1 + width + ns
        logs = {}
        for name, shape in head["logs"].items():
            if name in head["layout"]:
                continue
            size = int(np.prod(shape, dtype=int))
            block = table[:, col:col + size]
            keep = ~np.isnan(block).all(axis=1)
            logs[name] = (t[keep], block[keep].reshape((int(keep.sum()),) + tuple(shape)))
            col += size
        return cls._from_header(head, t, values, states, logs, None, None)


def _whole(n) -> bool:
    return isinstance(n, int) and not isinstance(n, bool) and n >= 0


def _check_layout(head, t, values, states):
    """The header's layout fits the arrays it describes (ValueError otherwise)."""
    width = np.shape(values)[1] if np.ndim(values) == 2 else -1
    for name, entry in head["layout"].items():
        offset, shape = entry
        if not (_whole(offset) and isinstance(shape, list) and all(_whole(n) for n in shape)
                and offset + int(np.prod(shape, dtype=np.int64)) <= width):
            raise ValueError(f"the layout of {str(name)[:40]!r} does not fit the values")
    names = head["state_names"]
    if not (isinstance(names, list) and np.ndim(states) == 2 and len(names) == np.shape(states)[1]):
        raise ValueError("the state names do not fit the states")
    if not np.shape(t)[0] == np.shape(values)[0] == np.shape(states)[0]:
        raise ValueError("times, values and states differ in length")


def _brief(exc) -> str:
    """The exception in one short line (a crafted file may make a long message)."""
    text = f"{type(exc).__name__}: {exc}".splitlines()[0] if str(exc) else type(exc).__name__
    return text if len(text) <= 120 else text[:117] + "..."


class EventTable:
    """The events of a run as columns: `time`, `block`, `crossing`, `direction`
    (`table["time"]` or `table.time`); `len(table)` rows, iterating gives row tuples."""

    columns = ("time", "block", "crossing", "direction")

    def __init__(self, rows: Iterable[Sequence[Any]]) -> None:
        rows = [tuple(r) for r in rows]
        self.time = np.array([float(r[0]) for r in rows], dtype=float)
        self.block = [str(r[1]) for r in rows]
        self.crossing = np.array([int(r[2]) for r in rows], dtype=int)
        self.direction = np.array([int(r[3]) for r in rows], dtype=int)

    def __len__(self) -> int:
        return len(self.time)

    def __getitem__(self, column: str) -> np.ndarray | list[str]:
        if column not in self.columns:
            raise ResultKeyError(f"no column '{column}' in the events table; columns: "
                                 f"{', '.join(self.columns)}")
        return getattr(self, column)

    def __iter__(self) -> Iterator[tuple[float, str, int, int]]:
        return iter(zip(self.time.tolist(), self.block, self.crossing.tolist(),
                        self.direction.tolist()))

    def of(self, block: str) -> EventTable:
        """The rows of one block."""
        return EventTable([r for r in self if r[1] == block])

    def to_dataframe(self) -> pandas.DataFrame:
        """The table as a pandas DataFrame (pandas must be installed)."""
        try:
            import pandas as pd
        except ImportError:
            raise BlocksimError("EventTable.to_dataframe() needs pandas, which is not "
                                "installed") from None
        return pd.DataFrame({c: self[c] for c in self.columns})

    def __repr__(self) -> str:
        return f"EventTable({len(self)} events)"


def _flat_names(name, shape):
    if tuple(shape) == ():
        return [name]
    return [f"{name}[{','.join(map(str, idx))}]" for idx in np.ndindex(*shape)]


def _columns(result):
    names = []
    for name, (_, shape) in result.layout.items():
        names += _flat_names(name, shape)
    return names, result.values


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return repr(obj)
