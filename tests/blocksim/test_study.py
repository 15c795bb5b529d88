"""Studies (blocksim.sweep) on Dask: members equal plain runs to the last bit, resume,
failures kept apart, reproducible draws, a real scheduler and workers on 127.0.0.1.

The expected values are independent runs: `simulate(load(file, overrides))` with the
metric computed by numpy directly, or numpy's own generator for the draws.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
import pytest

import blocksim
from blocksim.study import StudyError
from blocksim.study import runner as sweep_module
from study_cluster import client  # noqa: F401 - the module's two-worker cluster

HERE = os.path.dirname(os.path.abspath(__file__))
MSD = os.path.join(HERE, "..", "..", "diagrams", "msd.yaml")
METRICS = {"x_max": "max(x.out)", "v_end": "final(v.out)", "x_at3": "at(x.out, 3)"}


def direct(overrides, t_final=5.0):
    """The metrics of one member computed without the study machinery."""
    r = blocksim.simulate(blocksim.load(MSD, overrides), t_final=t_final)
    x, v = r["x.out"], r["v.out"]
    return {"x_max": float(np.max(x)), "v_end": float(v[-1]),
            "x_at3": float(np.interp(3.0, r.t, x))}


def check_equal_to_direct(study, grid_names):
    assert list(study.table["status"]) == ["ok"] * len(study.table)
    for _, row in study.table.iterrows():
        expected = direct({k: row[k] for k in grid_names})
        for name, value in expected.items():
            assert row[name] == value, (name, row[name], value)   # bit for bit


def test_grid_on_workers_equals_members_run_one_by_one(client):
    grid = {"k": [1.0, 4.0, 9.0], "c": [0.1, 0.5]}
    study = blocksim.sweep(MSD, grid=grid, metrics=METRICS, t_final=5.0, scheduler=client,
                           progress=False)
    assert len(study.table) == 6
    # the grid's Cartesian product, first parameter slowest, in the study's order
    assert list(zip(study.table["k"], study.table["c"])) == [
        (1.0, 0.1), (1.0, 0.5), (4.0, 0.1), (4.0, 0.5), (9.0, 0.1), (9.0, 0.5)]
    check_equal_to_direct(study, grid)


def test_synchronous_scheduler_gives_the_same_table(client):
    grid = {"k": [1.0, 4.0], "c": [0.5]}
    a = blocksim.sweep(MSD, grid=grid, metrics=METRICS, t_final=5.0, scheduler="synchronous",
                       progress=False)
    b = blocksim.sweep(MSD, grid=grid, metrics=METRICS, t_final=5.0, scheduler=client,
                       progress=False)
    columns = [c for c in a.table.columns if c != "wall_time"]
    assert a.table[columns].equals(b.table[columns])
    check_equal_to_direct(a, grid)


def test_a_failing_member_is_kept_apart_with_its_error():
    # m = 0 makes acc's gain 1 / m divide by zero: that member fails at load (wn =
    # sqrt(k / m), which no block reads, is no error: test_lazy_parameters.py)
    study = blocksim.sweep(MSD, grid={"m": [1.0, 0.0, 2.0]}, metrics=METRICS, t_final=2.0,
                           scheduler="synchronous", progress=False)
    assert list(study.table["status"]) == ["ok", "failed", "ok"]
    error = study.table["error"][1]
    assert "block 'acc' (Gain) parameter 'gain': cannot evaluate '1 / m': ZeroDivisionError" \
        in error
    assert list(study.table["error"][[0, 2]]) == ["", ""]
    assert np.isnan(study.table["x_max"][1])
    assert study.table["x_max"][2] == direct({"m": 2.0}, t_final=2.0)["x_max"]


def test_resume_skips_finished_members_and_an_interruption_loses_none(tmp_path, monkeypatch):
    out = tmp_path / "study"
    grid = {"k": [1.0, 2.0, 3.0, 4.0]}
    calls = []
    real = sweep_module.run_member

    def interrupted_after_two(task):
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(task.member)
        return real(task)
    monkeypatch.setattr(sweep_module, "run_member", interrupted_after_two)
    with pytest.raises(KeyboardInterrupt):
        blocksim.sweep(MSD, grid=grid, metrics=METRICS, t_final=2.0, scheduler="synchronous",
                       out=out, progress=False)
    saved = blocksim.Study.load(out)
    assert list(saved.table["k"]) == [1.0, 2.0]               # both finished members kept
    assert len(os.listdir(out / "members")) == 2
    monkeypatch.setattr(sweep_module, "run_member", real)
    study = blocksim.sweep(MSD, grid=grid, metrics=METRICS, t_final=2.0,
                           scheduler="synchronous", out=out, progress=False)
    assert study.skipped == 2
    assert list(study.table["k"]) == [1.0, 2.0, 3.0, 4.0]
    again = blocksim.sweep(MSD, grid=grid, metrics=METRICS, t_final=2.0,
                           scheduler="synchronous", out=out, progress=False)
    assert again.skipped == 4
    columns = [c for c in study.table.columns if c != "wall_time"]
    assert again.table[columns].equals(study.table[columns])
    assert blocksim.Study.load(out / "table.parquet").table[columns].equals(study.table[columns])


def test_a_changed_diagram_changes_the_member_ids(tmp_path):
    copy = tmp_path / "msd.yaml"
    copy.write_text(open(MSD).read())
    a = blocksim.sweep(copy, grid={"k": [1.0]}, metrics=METRICS, t_final=1.0,
                       scheduler="synchronous", progress=False)
    copy.write_text(open(MSD).read().replace("c: 0.5 ", "c: 0.6 "))
    b = blocksim.sweep(copy, grid={"k": [1.0]}, metrics=METRICS, t_final=1.0,
                       scheduler="synchronous", progress=False)
    assert a.table["member"][0] != b.table["member"][0]


def test_samples_are_numpys_draws_from_the_seed_sequence():
    study = blocksim.sweep(MSD, grid={"k": [1.0, 4.0]},
                           samples={"c": "uniform(0.1, 1.0)", "m": "loguniform(0.5, 2.0)"},
                           n=3, seed=42, metrics={"x_max": "max(x.out)"}, t_final=1.0,
                           scheduler="synchronous", progress=False)
    # the documented contract: one child of SeedSequence(seed) per sampled parameter
    rng_c, rng_m = (np.random.default_rng(s) for s in np.random.SeedSequence(42).spawn(2))
    c = rng_c.uniform(0.1, 1.0, 3)
    m = np.exp(rng_m.uniform(np.log(0.5), np.log(2.0), 3))
    assert list(study.table["c"]) == list(c) * 2         # each grid point, the same draws
    assert list(study.table["m"]) == list(m) * 2
    same = blocksim.sweep(MSD, samples={"c": "uniform(0.1, 1.0)"}, n=4, seed=7,
                          metrics={"x_max": "max(x.out)"}, t_final=1.0,
                          scheduler="synchronous", progress=False)
    again = blocksim.sweep(MSD, samples={"c": "uniform(0.1, 1.0)"}, n=4, seed=7,
                           metrics={"x_max": "max(x.out)"}, t_final=1.0,
                           scheduler="synchronous", progress=False)
    assert list(same.table["c"]) == list(again.table["c"])
    assert len(set(same.table["c"])) == 4


@pytest.mark.parametrize("kwargs, message", [
    (dict(grid={"k": []}), "grid 'k': the list of values is empty"),
    (dict(grid={"k": "1:2"}), "grid 'k': expected a list of values, got '1:2'"),
    (dict(samples={"c": "uniform(2, 1)"}, n=2), "sample 'c': uniform(low, high) needs high > low"),
    (dict(samples={"c": "gamma(2, 1)"}, n=2), "sample 'c': unknown function 'gamma'"),
    (dict(samples={"c": "uniform(0, 1)"}), "samples need n, the number of draws"),
    (dict(grid={"k": [1, 1]}), "appears twice in the study"),
    (dict(grid={"k": [1]}, metrics={"bad": "max(x.out"}), "metric 'bad': invalid expression"),
    (dict(grid={"k": [1]}, colour="red"), "unknown simulate option(s) ['colour']"),
    (dict(grid={"kk": [1]}), "the study's diagram: "),
])
def test_bad_studies_are_refused_before_any_member_runs(kwargs, message):
    kwargs.setdefault("metrics", {"x_max": "max(x.out)"})
    with pytest.raises(StudyError) as err:
        blocksim.sweep(MSD, t_final=1.0, scheduler="synchronous", progress=False, **kwargs)
    assert message in str(err.value)


def test_metric_errors_name_the_metric_and_the_signal():
    with pytest.raises(StudyError) as err:     # before any member runs
        blocksim.sweep(MSD, grid={"k": [1.0]}, t_final=1.0, scheduler="synchronous",
                       progress=False, metrics={"a": "max(x.outt)", "b": "x.out"})
    assert str(err.value).startswith(
        "metric 'a': no logged signal or Scope 'x.outt'. Did you mean 'x.out'?")
    study = blocksim.sweep(MSD, grid={"k": [1.0]}, t_final=1.0, scheduler="synchronous",
                           progress=False, metrics={"b": "x.out"})
    assert "only scalars go in the table" in study.table["error"][0]


def test_study_file_errors_name_the_file_and_line(tmp_path):
    from blocksim.files.loader import DiagramFileError
    from blocksim.study.study_file import read_study
    path = tmp_path / "s.yaml"
    path.write_text(f"diagram: {MSD}\ngrid:\n  k: [1, 2]\nsamples:\n  c: normal(0, -1)\nn: 3\n"
                    "metrics: {x: max(x.out)}\n")
    with pytest.raises(DiagramFileError) as err:
        read_study(path)
    assert str(err.value) == f"{path}:5: sample 'c': normal(mean, std) needs std >= 0"
    path.write_text(f"diagram: {MSD}\ngrids: {{k: [1]}}\n")
    with pytest.raises(DiagramFileError) as err:
        read_study(path)
    assert str(err.value).startswith(f"{path}:2: unknown key 'grids' in the study file")


def test_blocksim_sweep_command_prints_the_summary_and_writes_the_table(tmp_path):
    out = tmp_path / "s"
    proc = subprocess.run([sys.executable, "-m", "blocksim.cli", "sweep", MSD, "--grid", "k=1,4",
                           "--grid", "c=0.1:0.5:2", "--metric", "x_max=max(x.out)",
                           "--t-final", "2", "--scheduler", "synchronous", "--out", str(out),
                           "--quiet"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("4 members: 4 ok, 0 failed\n")
    table = blocksim.Study.load(out).table
    for k in (1.0, 4.0):       # the summary's n, mean/min/max over the first grid parameter
        values = table.loc[table["k"] == k, "x_max"]
        line = next(ln for ln in proc.stdout.splitlines()[1:] if ln.split()[:1] == [f"{k:g}"])
        assert [float(v) for v in line.split()[1:]] == pytest.approx(
            [2, values.mean(), values.min(), values.max()], rel=1e-5)
    proc = subprocess.run([sys.executable, "-m", "blocksim.cli", "plot", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert (out / "study.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_scheduler_by_address(client):
    """The short version of the next test: the shared cluster's scheduler named by its
    address, so `sweep` connects its own client (and closes only that one)."""
    address = client.scheduler.address
    assert address.startswith("tcp://127.0.0.1:")
    grid = {"k": [1.0, 4.0, 9.0]}
    study = blocksim.sweep(MSD, grid=grid, metrics=METRICS, t_final=5.0, scheduler=address,
                           progress=False)
    check_equal_to_direct(study, grid)
    assert len(client.scheduler_info()["workers"]) == 2     # the caller's cluster still up


@pytest.mark.slow   # three new processes importing dask: ~15 s on a loaded machine
def test_a_real_scheduler_and_two_workers_by_address(tmp_path):
    """`dask scheduler` and two `dask worker`s as processes on 127.0.0.1, then stopped."""
    distributed = pytest.importorskip("distributed")
    file = tmp_path / "scheduler.json"
    dask = [sys.executable, "-m", "dask"]
    procs = [subprocess.Popen(dask + ["scheduler", "--host", "127.0.0.1", "--port", "0",
                                      "--no-dashboard", "--scheduler-file", str(file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(600):                        # wait for the scheduler's file
            if file.exists() and file.stat().st_size:
                break
            time.sleep(0.1)
        procs += [subprocess.Popen(dask + ["worker", "--scheduler-file", str(file),
                                           "--nthreads", "1", "--no-dashboard",
                                           "--host", "127.0.0.1"],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                  for _ in range(2)]
        with distributed.Client(scheduler_file=str(file), timeout="60s") as c:
            c.wait_for_workers(2, timeout=120)
            address = c.scheduler.address
            assert address.startswith("tcp://127.0.0.1:")
            assert len(c.scheduler_info()["workers"]) == 2
        grid = {"k": [1.0, 4.0, 9.0]}
        study = blocksim.sweep(MSD, grid=grid, metrics=METRICS, t_final=5.0, scheduler=address,
                               progress=False)
        check_equal_to_direct(study, grid)
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=60)
            except subprocess.TimeoutExpired:
                p.kill()
    assert all(p.returncode is not None for p in procs)


def test_blocksim_sweep_takes_the_run_options_t_final_and_mode(capsys):
    """`--t-final` and `--mode` are RunOptions' own options: the same checks and help
    as `blocksim run`'s, passed to every member."""
    from blocksim.cli import _parser, main
    from blocksim.study.command import settings
    args = _parser().parse_args(["sweep", MSD, "--metric", "x_max=max(x.out)",
                                 "--t-final", "2", "--mode", "accelerated"])
    assert settings(args)["options"] == {"t_final": 2.0, "mode": "accelerated"}
    with pytest.raises(SystemExit) as exit_:
        main(["sweep", MSD, "--metric", "x_max=max(x.out)", "--mode", "fast"])
    assert exit_.value.code == 2
    assert ("argument --mode: invalid choice: 'fast' (choose from 'normal', 'accelerated')"
            in capsys.readouterr().err)
