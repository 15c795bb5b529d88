"""Members in batches (issue 25 §2): Dask runs batches of members, and each member's row
and kept trace are those of a single accelerated run of it, bit for bit.

The expected values are independent runs: `simulate(load(file, overrides),
mode="accelerated")` in this process, its metric computed by numpy directly. The
clusters are real: a scheduler and two worker processes on 127.0.0.1.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import blocksim
from blocksim.study import StudyError
from blocksim.study.batches import MAX_BATCH, batch_size, batches
from study_cluster import client  # noqa: F401 - the module's two-worker cluster

HERE = os.path.dirname(os.path.abspath(__file__))
MSD = os.path.join(HERE, "..", "..", "diagrams", "msd.yaml")
HAT = os.path.join(HERE, "..", "..", "diagrams", "hat.yaml")
FIXED = {"t_final": 2.0, "solver": "rk4", "dt": 1e-3, "mode": "accelerated"}
THERMOSTAT = os.path.join(HERE, "..", "..", "diagrams", "thermostat.yaml")


def single(source, overrides, **options):
    return blocksim.simulate(blocksim.load(source, overrides), **options)


def check_members(study, source, names, options, checks, out=None, signals=()):
    """Each row's metrics equal a single accelerated run's (numpy on its arrays), and
    each kept trace equals that run's arrays, bit for bit."""
    assert list(study.table["status"]) == ["ok"] * len(study.table), list(study.table["error"])
    for _, row in study.table.iterrows():
        r = single(source, {k: row[k] for k in names}, **options)
        assert r.stats["mode"] == "accelerated"
        for metric, (signal, fn) in checks.items():
            assert row[metric] == fn(r[signal]), (metric, row[metric])
        if out is not None:
            kept = blocksim.Result.load(os.path.join(out, "traces", f"{row['member']}.npz"))
            assert np.array_equal(kept.t, r.t)
            for signal in signals:
                assert np.array_equal(kept[signal], r[signal])


def test_the_batch_size_from_members_and_workers():
    # 4 batches a worker, at most MAX_BATCH members, never 0; batch= overrides
    assert batch_size(10_000, 2) == MAX_BATCH
    assert batch_size(80, 2) == 10
    assert batch_size(3, 4) == 1
    assert batch_size(10_000, 2, given=7) == 7
    assert [len(b) for b in batches(list(range(10)), 4)] == [4, 4, 2]
    with pytest.raises(StudyError, match="batch must be a whole number of members >= 1"):
        blocksim.sweep(MSD, grid={"k": [1.0]}, metrics={"x": "max(x.out)"}, batch=0,
                       scheduler="synchronous")


def test_msd_grid_in_batches_equals_single_accelerated_runs(client, tmp_path):
    grid = {"k": [1.0, 4.0, 9.0], "c": [0.1, 0.5, 2.0]}
    out = tmp_path / "msd"
    study = blocksim.sweep(MSD, grid=grid, metrics={"x_max": "max(x.out)",
                                                    "v_end": "final(v.out)"},
                           scheduler=client, batch=4, out=out, keep_traces=True,
                           progress=False, **FIXED)
    checks = {"x_max": ("x.out", lambda a: float(np.max(a))),
              "v_end": ("v.out", lambda a: float(a[-1]))}
    check_members(study, MSD, grid, FIXED, checks, out, ("x.out", "v.out"))
    # resume: the members whose rows are gone run again (in a batch of their own), the
    # others are skipped, and the table is the same
    gone = list(study.table["member"][[2, 7]])
    for member in gone:
        os.remove(out / "members" / f"{member}.json")
    again = blocksim.sweep(MSD, grid=grid, metrics={"x_max": "max(x.out)",
                                                    "v_end": "final(v.out)"},
                           scheduler=client, batch=4, out=out, keep_traces=True,
                           progress=False, resume=True, **FIXED)
    assert again.skipped == 7
    columns = [c for c in study.table.columns if c != "wall_time"]
    assert again.table[columns].equals(study.table[columns])


def test_a_failing_member_of_a_batch_has_its_own_error_and_time(client):
    # k = 1e9 N/m: rk4 at 1 ms is unstable for it (ω·dt = 32 > 2.8, RK4's stability
    # limit on the imaginary axis), its states overflow, and it fails alone
    study = blocksim.sweep(MSD, grid={"k": [1.0, 1e9, 4.0]},
                           metrics={"x_max": "max(x.out)"}, scheduler=client, batch=3,
                           progress=False, **FIXED)
    assert list(study.table["status"]) == ["ok", "failed", "ok"]
    assert "the state became non-finite in the step from t = " in study.table["error"][1]
    assert study.table["wall_time"][1] > 0.0
    for i, k in ((0, 1.0), (2, 4.0)):
        assert study.table["x_max"][i] == float(np.max(single(MSD, {"k": k}, **FIXED)["x.out"]))


@pytest.mark.slow   # its own compile in each of three processes, cold
def test_thermostat_monte_carlo_in_batches_equals_single_runs(client):
    # modes (the relay) and zero crossings: each member its own switching times
    options = {"t_final": 12.0, "solver": "rk45", "mode": "accelerated"}
    study = blocksim.sweep(THERMOSTAT, samples={"loss.gain": "uniform(-0.6, -0.3)"}, n=6, seed=3,
                           metrics={"T_max": "max(T.out)", "T_end": "final(T.out)"},
                           scheduler=client, batch=4, progress=False, **options)
    checks = {"T_max": ("T.out", lambda a: float(np.max(a))),
              "T_end": ("T.out", lambda a: float(a[-1]))}
    check_members(study, THERMOSTAT, ["loss.gain"], options, checks)
    assert study.table["loss.gain"].nunique() == 6


@pytest.mark.slow
def test_a_short_flagship_study_in_batches_equals_single_runs(client):
    options = {"t_final": 2.0, "mode": "accelerated"}
    grid = {"heading": [0.0, np.pi], "seed": [1, 2]}
    study = blocksim.sweep(HAT, grid=grid, metrics={"z_span": "ptp(arm.tip[:, 2])"},
                           scheduler=client, batch=2, progress=False, **options)
    checks = {"z_span": ("arm.tip", lambda a: float(np.ptp(a[:, 2])))}
    check_members(study, HAT, grid, options, checks)


def test_blocksim_sweep_takes_batch(client, tmp_path, capsys):
    from blocksim.cli import main
    out = tmp_path / "cli"
    assert main(["sweep", MSD, "--grid", "k=1,4,9", "--metric", "x_max=max(x.out)",
                 "--t-final", "1", "--batch", "2", "--scheduler", client.scheduler.address,
                 "--out", str(out), "--quiet"]) == 0
    assert "3 members: 3 ok, 0 failed" in capsys.readouterr().out
    table = blocksim.Study.load(out).table
    for k, value in zip((1.0, 4.0, 9.0), table["x_max"]):
        assert value == float(np.max(single(MSD, {"k": k}, t_final=1.0)["x.out"]))
