"""Replay of recorded ship motion: a ``[time, sea_state]`` table from a CSV file.

Columns: time (s, strictly increasing), then either the 6 displacements
[roll, pitch, yaw, heave, surge, sway] (rad, m) — rates and accelerations are
then the first and second derivatives of a cubic spline through them
(``scipy.interpolate.CubicSpline``, not-a-knot ends) — or all 18 signals of
:mod:`.signals`, each interpolated by its own cubic spline. A first line of
column names is allowed, as are blank lines and ``#`` comment lines.
"""
from __future__ import annotations

import math
import os

import numpy as np

from blocksim.files.file_refs import read_text
from blocks._jit import jitable

from . import _checks
from .signals import DOFS, N_SIGNALS, SIGNALS

_WIDTHS = (1 + len(DOFS), 1 + N_SIGNALS)      # 7 or 19 columns
_EXPECTED = "7 (time + 6 displacements) or 19 (time + 18 signals)"
OUT_OF_RANGE = ("error", "hold")


def _parse(path):
    """Rows of floats from a CSV file, with errors naming file and line."""
    rows, first, header_ok = [], None, True
    # a regular file of bounded size only (not a FIFO or a device)
    for lineno, line in enumerate(read_text(path).splitlines(), 1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        fields = [s.strip() for s in text.split(",")]
        try:
            values = [float(s) for s in fields]
        except ValueError:
            if header_ok and any(c.isalpha() for c in text):
                header_ok = False
                if len(fields) not in _WIDTHS:
                    raise ValueError(f"{path}, line {lineno}: header has {len(fields)} "
                                     f"columns, expected {_EXPECTED}") from None
                continue
            bad = next(i for i, s in enumerate(fields) if not _is_float(s))
            # the field is not quoted: the file may be any file the diagram names
            raise ValueError(f"{path}, line {lineno}: column {bad + 1} is not a number") from None
        header_ok = False
        if first is None:
            if len(values) not in _WIDTHS:
                raise ValueError(f"{path}, line {lineno}: expected {_EXPECTED} "
                                 f"comma-separated values, found {len(values)}")
            first = (lineno, len(values))
        elif len(values) != first[1]:
            raise ValueError(f"{path}, line {lineno}: found {len(values)} values, but "
                             f"the first data row (line {first[0]}) has {first[1]}")
        bad = [i for i, v in enumerate(values) if not math.isfinite(v)]
        if bad:
            raise ValueError(f"{path}, line {lineno}: column {bad[0] + 1} is "
                             f"{fields[bad[0]]!r}; values must be finite")
        if rows and values[0] <= rows[-1][1][0]:
            raise ValueError(f"{path}, line {lineno}: time {values[0]:g} s is not greater "
                             f"than {rows[-1][1][0]:g} s on line {rows[-1][0]}")
        rows.append((lineno, values))
    if not rows:
        raise ValueError(f"{path}: no data rows (expected {_EXPECTED} comma-separated "
                         f"values a line)")
    return np.array([v for _, v in rows])


def _is_float(s):
    try:
        float(s)
        return True
    except ValueError:
        return False


@jitable
def table_value(t, knots, coef, slack, hold, first, last):
    """(signal (18,), inside): the spline at t (s) over `knots` (s) with coefficients
    `coef` (n-1, 4, 18); outside [knots[0], knots[-1]] ± slack, `first` or `last` (the
    held ends) if `hold`, and inside False. A kernel helper (block contract point 11)."""
    if not (knots[0] - slack <= t <= knots[-1] + slack):
        if hold:
            return (first if t < knots[0] else last).copy(), True
        return first.copy(), False
    i = min(max(np.searchsorted(knots, t, side="right") - 1, 0), knots.size - 2)
    c = coef[i]
    dt = t - knots[i]
    return ((c[0] * dt + c[1]) * dt + c[2]) * dt + c[3], True


class ShipMotionTable:
    """Ship motion replayed from a table: ``evaluate(t)`` → (18,) or (n_t, 18).

    time: (n,) s, strictly increasing, n >= 4; values: (n, 6) displacements
    or (n, 18) signals (layout of :mod:`.signals`). out_of_range: "error"
    (default) raises for t outside [time[0], time[-1]]; "hold" keeps the
    displacements at the end values with zero rates and accelerations.
    """

    def __init__(self, time, values, out_of_range="error", source="table"):
        from scipy.interpolate import CubicSpline

        owner = f"ShipMotionTable({source})"
        self.source = source
        self.time = _checks.array(owner, "time", time, min_len=4, increasing=True)
        values = _checks.array(owner, "values", values, ndim=2, min_len=6)
        if values.shape[0] != self.time.size or values.shape[1] not in (6, N_SIGNALS):
            raise ValueError(f"{owner}: values must have shape ({self.time.size}, 6) or "
                             f"({self.time.size}, {N_SIGNALS}), got {values.shape}")
        self.out_of_range = _checks.choice(owner, "out_of_range", out_of_range,
                                           OUT_OF_RANGE)
        spline = CubicSpline(self.time, values, axis=0)
        if values.shape[1] == N_SIGNALS:
            coef = spline.c
        else:
            def pad(c):   # a derivative's lower-degree coefficients, padded to 4 rows
                return np.concatenate([np.zeros((4 - c.shape[0],) + c.shape[1:]), c])

            coef = np.concatenate([spline.c, pad(spline.derivative(1).c),
                                   pad(spline.derivative(2).c)], axis=2)
        self._coef = np.ascontiguousarray(coef.transpose(1, 0, 2))   # (n-1, 4, 18)
        self._slack = 1e-9 * (self.time[-1] - self.time[0])
        first = self._point(0, 0.0)[:6]
        last = self._point(-1, self.time[-1] - self.time[-2])[:6]
        self._held = (np.r_[first, np.zeros(12)], np.r_[last, np.zeros(12)])

    @classmethod
    def from_csv(cls, path, out_of_range="error"):
        """Read ``time, 6 or 18 signals`` rows from a CSV file (see module doc)."""
        data = _parse(path)
        if data.shape[0] < 4:
            raise ValueError(f"{path}: needs at least 4 data rows for cubic-spline "
                             f"interpolation, found {data.shape[0]}")
        return cls(data[:, 0], data[:, 1:], out_of_range, source=os.fspath(path))

    @property
    def t_start(self):
        return float(self.time[0])

    @property
    def t_end(self):
        return float(self.time[-1])

    def _point(self, i, dt):
        c = self._coef[i]
        return ((c[0] * dt + c[1]) * dt + c[2]) * dt + c[3]

    def kernel_params(self) -> tuple:
        """The table as `table_value`'s arrays and numbers (after t)."""
        return (self.time, self._coef, self._slack, self.out_of_range == "hold", *self._held)

    def _scalar(self, t):
        t = float(t)
        value, inside = table_value(t, *self.kernel_params())
        if not inside:
            raise ValueError(f"ShipMotionTable({self.source}): t = {t:g} s is outside the "
                             f"recorded time [{self.t_start:g}, {self.t_end:g}] s")
        return value

    def evaluate(self, t):
        """Sea-state signal at t (s): (18,) for a scalar, (n_t, 18) for an array."""
        if type(t) is float or np.ndim(t) == 0:
            return self._scalar(t)
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        lo, hi = self.time[0] - self._slack, self.time[-1] + self._slack
        outside = (flat < lo) | (flat > hi)
        if np.any(outside) and self.out_of_range == "error":
            bad = flat[outside][0]
            raise ValueError(f"ShipMotionTable({self.source}): t = {bad:g} s is outside the "
                             f"recorded time [{self.time[0]:g}, {self.time[-1]:g}] s")
        i = np.clip(np.searchsorted(self.time, flat, side="right") - 1, 0, self.time.size - 2)
        dt = (flat - self.time[i])[:, None]
        c = self._coef[i]
        out = ((c[:, 0] * dt + c[:, 1]) * dt + c[:, 2]) * dt + c[:, 3]
        out[outside & (flat < lo)] = self._held[0]
        out[outside & (flat > hi)] = self._held[1]
        return out.reshape(t.shape + (N_SIGNALS,))

    __call__ = evaluate


def write_csv(path, time, values):
    """Write ``time`` (n,) and ``values`` (n, 6) or (n, 18) as a CSV file with a
    header line, at full double precision."""
    time = np.asarray(time, dtype=float)
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or values.shape[0] != time.size or values.shape[1] not in (6, 18):
        raise ValueError(f"write_csv: values must have shape ({time.size}, 6) or "
                         f"({time.size}, 18), got {values.shape}")
    names = ("time",) + SIGNALS[:values.shape[1]]
    np.savetxt(path, np.column_stack([time, values]), delimiter=",", fmt="%.17g",
               header=",".join(names), comments="")
