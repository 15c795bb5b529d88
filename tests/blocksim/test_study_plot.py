"""Study plots and summaries that go in a report (issue 26 §4), and `blocksim plot DIR`
on a crafted study table (issue 27 item 12).

The plot is a function of the study's table: the expected points are the table's own
values, its medians and means computed here by numpy.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pandas as pd
import pytest

import blocksim
from blocksim.cli import main
from blocksim.study import Study

HERE = os.path.dirname(os.path.abspath(__file__))
MSD = os.path.join(HERE, "..", "..", "diagrams", "msd.yaml")


def study_of(rows, parameters, grid, units=None):
    """A Study from table rows {parameter..., 'x_max'}: all ok."""
    table = pd.DataFrame.from_records(rows)
    for column, value in (("status", "ok"), ("error", ""), ("wall_time", 0.0)):
        table[column] = value
    table["member"] = [f"m{i}" for i in range(len(table))]
    return Study(table, parameters, {"x_max": "max(x.out)"},
                 {"units": units or {}, "grid": grid})


def study_figure(study):
    from blocksim.present.study_plot import study_figure as figure
    return figure(study)


def points(ax):
    """The groups drawn as points, as (x, [y...])."""
    return [(float(line.get_xdata()[0]), list(line.get_ydata())) for line in ax.lines
            if line.get_gid() == "members"]


def centres(ax):
    """The lines through the groups' means or medians, by label."""
    return {line.get_label(): line for line in ax.lines if line.get_gid() == "centres"}


def test_a_second_grid_parameter_gives_labelled_series_of_points_and_lines():
    rows = [{"k": k, "c": c, "x_max": k * 10 + c} for k in (1.0, 4.0, 9.0) for c in (0.1, 0.5)]
    fig = study_figure(study_of(rows, ["k", "c"], ["k", "c"], {"k": "N/m", "x_max": "m"}))
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_title()) == ("k [N/m]", "x_max [m]",
                                                                 "max(x.out)")
    series = centres(ax)
    assert sorted(series) == ["c = 0.1", "c = 0.5"]
    for c in (0.1, 0.5):
        assert list(series[f"c = {c:g}"].get_xdata()) == [1.0, 4.0, 9.0]
        assert list(series[f"c = {c:g}"].get_ydata()) == [k * 10 + c for k in (1, 4, 9)]
    assert sorted(points(ax)) == sorted((k, [k * 10 + c]) for k in (1.0, 4.0, 9.0)
                                        for c in (0.1, 0.5))
    assert len(ax.lines) == 8                   # 6 point groups, 2 lines: no box
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["c = 0.1", "c = 0.5"]


def test_box_plots_only_where_a_group_has_five_members():
    rng = np.random.default_rng(1)
    values = {1.0: rng.normal(size=5), 4.0: rng.normal(size=4)}
    rows = [{"k": k, "c": float(i), "x_max": float(v)} for k, vs in values.items()
            for i, v in enumerate(vs)]
    ax = study_figure(study_of(rows, ["k", "c"], ["k"])).axes[0]
    # k = 4: four points; k = 1: a box (whiskers 2, caps 2, box, median, fliers: 7 lines)
    assert points(ax) == [(4.0, list(values[4.0]))]
    assert len(ax.lines) == 7 + 1 + 1
    (centre_line,) = centres(ax).values()
    assert list(centre_line.get_ydata()) == [np.median(values[1.0]), np.mean(values[4.0])]
    assert ax.get_legend() is None             # the sampled c is pooled, not a series


def test_a_second_parameter_of_many_values_is_pooled_into_boxes():
    rows = [{"k": k, "seed": s, "x_max": k + s / 100} for k in (1.0, 2.0) for s in range(10)]
    ax = study_figure(study_of(rows, ["k", "seed"], ["k", "seed"])).axes[0]
    assert points(ax) == [] and ax.get_legend() is None
    assert len(ax.lines) == 2 * 7 + 1
    (centre_line,) = centres(ax).values()
    assert list(centre_line.get_ydata()) == [1.045, 2.045]     # the medians


def test_units_come_from_the_study_file_and_the_plot_is_written(tmp_path, capsys):
    study_file = tmp_path / "s.yaml"
    study_file.write_text(f"diagram: {MSD}\ngrid:\n  k: {{values: [1, 4], unit: N/m}}\n"
                          "metrics:\n  x_max: {expression: max(x.out), unit: m}\n"
                          "simulation: {t_final: 1}\n")
    out = tmp_path / "out"
    assert main(["sweep", str(study_file), "--out", str(out), "--scheduler", "synchronous",
                 "--quiet"]) == 0
    study = Study.load(out)
    assert study.units == {"k": "N/m", "x_max": "m"}
    ax = study_figure(study).axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("k [N/m]", "x_max [m]")
    assert main(["plot", str(out)]) == 0
    assert (out / "study.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_block_parameters_unit_is_its_declared_one():
    study = blocksim.sweep(MSD, grid={"k.gain": [1.0, 2.0]}, metrics={"x_max": "max(x.out)"},
                           t_final=1.0, scheduler="synchronous", progress=False)
    from blocks.math_operations import Gain
    assert study.units == {"k.gain": Gain.parameter_specs()["gain"].unit, "x_max": ""}


def test_the_summary_drops_min_and_max_of_one_member_groups():
    one = study_of([{"k": k, "x_max": k / 2} for k in (1.0, 4.0)], ["k"], ["k"])
    assert list(one.summary().columns) == ["x_max"]
    assert list(one.summary()["x_max"]) == [0.5, 2.0]
    mixed = study_of([{"k": 1.0, "x_max": 1.0}, {"k": 1.0, "x_max": 3.0},
                      {"k": 4.0, "x_max": 5.0}], ["k"], ["k"]).summary()
    assert list(mixed[("n", "")]) == [2, 1]
    assert list(mixed[("x_max", "mean")]) == [2.0, 5.0]
    assert list(mixed[("x_max", "min")])[0] == 1.0 and np.isnan(mixed[("x_max", "min")][4.0])
    assert np.isnan(mixed[("x_max", "max")][4.0])


# ---- issue 27 item 12: a crafted table is one line, never a traceback -----------------
def _parquet(path, frame, meta):
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = pa.Table.from_pandas(frame, preserve_index=False)
    if meta is not None:
        table = table.replace_schema_metadata({b"blocksim.study": meta})
    pq.write_table(table, path)


GOOD = pd.DataFrame({"k": [1.0], "x_max": [2.0], "status": ["ok"], "error": [""],
                     "wall_time": [0.1], "member": ["m"]})
META = {"parameters": ["k"], "metrics": {"x_max": "max(x.out)"}, "meta": {}}


@pytest.mark.parametrize("frame, meta", [
    (GOOD, b"[1]"),
    (GOOD, json.dumps({**META, "parameters": 5}).encode()),
    (GOOD, json.dumps({**META, "metrics": {"y": "max(y)"}}).encode()),
    (GOOD.assign(status=["maybe"]), json.dumps(META).encode()),
    (GOOD.assign(x_max=["high"]), json.dumps(META).encode()),
    (GOOD, json.dumps({**META, "meta": {"units": [1]}}).encode()),
    (GOOD, None),
    ("garbage", None),
    ("fifo", None),
], ids=["list", "parameters-a-number", "missing-column", "bad-status", "text-metric",
        "bad-units", "no-metadata", "not-parquet", "fifo"])
def test_plot_of_a_crafted_study_table_is_one_line(tmp_path, capsys, frame, meta):
    path = tmp_path / "table.parquet"
    if isinstance(frame, pd.DataFrame):
        _parquet(path, frame, meta)
    elif frame == "fifo":
        os.mkfifo(path)
    else:
        path.write_bytes(b"PAR1 not really")
    assert main(["plot", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"blocksim plot: error: {path}: not a blocksim study table (")
    assert err.count("\n") == 1 and "Traceback" not in err
