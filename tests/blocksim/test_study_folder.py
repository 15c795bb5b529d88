"""A study folder never replays stale results (issue 26 §1) and survives a tampered
folder (issue 27 item 8).

Expected values come from independent runs: `simulate(load(file, overrides))` with the
metric computed by numpy directly. Every command is the issue's own, run in-process
with `--scheduler synchronous` (the member's run is the same on Dask: test_study.py).
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import blocksim
from blocksim.cli import main
from blocksim.study import StudyError
from blocksim.study import runner as sweep_module

HERE = os.path.dirname(os.path.abspath(__file__))
MSD = os.path.join(HERE, "..", "..", "diagrams", "msd.yaml")
KS = (1.0, 4.0, 9.0)


def direct(k, t_final):
    """max(x) and max(v) of one member, without the study machinery."""
    r = blocksim.simulate(blocksim.load(MSD, {"k": k}), t_final=t_final)
    return float(np.max(r["x.out"])), float(np.max(r["v.out"]))


def sweep_cli(out, *extra, t_final="20"):
    """The issue's command: blocksim sweep diagrams/msd.yaml --grid k=1,4,9 --metric
    x_max='max(x.out)' --t-final T --out DIR (in-process, no progress bar)."""
    return main(["sweep", MSD, "--grid", "k=1,4,9", "--metric", "x_max=max(x.out)",
                 "--t-final", t_final, "--out", str(out), "--scheduler", "synchronous",
                 "--quiet", *extra])


@pytest.fixture
def count_runs(monkeypatch):
    """The members run in this test (their overrides), through the real run_member."""
    ran = []
    real = sweep_module.run_member

    def counted(task):
        ran.append(task.overrides)
        return real(task)
    monkeypatch.setattr(sweep_module, "run_member", counted)
    return ran


def test_a_rerun_with_another_t_final_is_refused_and_fresh_starts_over(tmp_path, capsys):
    out = tmp_path / "msd_study"
    assert sweep_cli(out, t_final="10") == 0
    at10 = blocksim.Study.load(out).table
    assert list(at10["x_max"]) == [direct(k, 10.0)[0] for k in KS]
    capsys.readouterr()
    # the case: the t = 10 rows were printed as this t = 20 run's, with exit 0
    assert sweep_cli(out) == 1
    err = capsys.readouterr().err
    assert err == (f"blocksim sweep: error: {out} holds a study with other settings "
                   f"(t_final: 10.0 there, 20.0 here): its members are not this study's. "
                   f"Start over there with --fresh (fresh=True), which deletes them, or "
                   f"choose another --out\n")
    assert blocksim.Study.load(out).table.equals(at10)         # the folder left as it was
    assert sweep_cli(out, "--resume") == 1
    assert "and --resume continues only the same study" in capsys.readouterr().err
    assert sweep_cli(out, "--fresh") == 0
    at20 = blocksim.Study.load(out).table
    assert list(at20["x_max"]) == [direct(k, 20.0)[0] for k in KS]
    assert len(os.listdir(out / "members")) == 3               # nothing of t = 10 kept
    assert not (out / "traces").exists()                       # no empty traces/
    assert sweep_cli(out, "--resume") == 0                     # the same study: continued
    assert "3 members: 3 ok, 0 failed; 3 not run, their results were in" \
        in capsys.readouterr().out


@pytest.mark.parametrize("first, second, named", [
    ({"rtol": 1e-6}, {"rtol": 1e-8}, "rtol: 1e-06 there, 1e-08 here"),
    ({}, {"atol": 1e-9}, "atol: 1e-06 there, 1e-09 here"),
    ({}, {"solver": "rk4", "dt": 0.01}, "dt: none there, 0.01 here; solver: \"rk45\" there, "
                                        "\"rk4\" here"),
    ({}, {"output_step": 0.5}, "output_step: none there, 0.5 here"),
    ({}, {"mode": "accelerated"}, "mode: \"normal\" there, \"accelerated\" here"),
    ({"seed": 1}, {"seed": 2}, "seed: 1 there, 2 here"),
])
def test_every_run_setting_and_the_seed_are_part_of_the_identity(tmp_path, first, second,
                                                                  named):
    out = tmp_path / "s"
    common = dict(grid={"k": [1.0]}, samples={"c": "uniform(0.1, 1)"}, n=1,
                  metrics={"x_max": "max(x.out)"}, t_final=1.0, scheduler="synchronous",
                  progress=False, out=out)
    first.setdefault("seed", 0)
    second.setdefault("seed", first["seed"])
    blocksim.sweep(MSD, **common, **first)
    with pytest.raises(StudyError) as err:
        blocksim.sweep(MSD, **common, **second)
    assert f"holds a study with other settings ({named}):" in str(err.value)


def test_a_changed_diagram_is_another_study(tmp_path):
    copy = tmp_path / "msd.yaml"
    copy.write_text(open(MSD).read())
    kwargs = dict(grid={"k": [1.0]}, metrics={"x_max": "max(x.out)"}, t_final=1.0,
                  scheduler="synchronous", progress=False, out=tmp_path / "s")
    blocksim.sweep(copy, **kwargs)
    copy.write_text(open(MSD).read().replace("c: 0.5 ", "c: 0.6 "))
    with pytest.raises(StudyError, match=r"\(the diagram's content \(its file or a file it "
                                         r"names changed\)\)"):
        blocksim.sweep(copy, **kwargs)
    study = blocksim.sweep(copy, **kwargs, fresh=True)
    assert study.skipped == 0


def test_a_setting_equal_to_the_files_own_is_the_same_study(tmp_path, count_runs):
    """msd.yaml says rtol 1e-6: giving it again changes no member's numbers."""
    kwargs = dict(grid={"k": [1.0]}, metrics={"x_max": "max(x.out)"}, t_final=1.0,
                  scheduler="synchronous", progress=False, out=tmp_path / "s")
    blocksim.sweep(MSD, **kwargs)
    again = blocksim.sweep(MSD, **kwargs, rtol=1e-6, solver="rk45")
    assert again.skipped == 1 and len(count_runs) == 1


def test_resume_refuses_a_folder_without_a_study(tmp_path):
    with pytest.raises(StudyError, match="--resume: .* holds no study to resume"):
        blocksim.sweep(MSD, grid={"k": [1.0]}, metrics={"x_max": "max(x.out)"}, t_final=1.0,
                       scheduler="synchronous", progress=False, out=tmp_path / "typo",
                       resume=True)


def test_an_added_metric_reruns_exactly_the_members_that_lack_it(tmp_path, capsys,
                                                                 count_runs):
    out = tmp_path / "msd_study"
    assert sweep_cli(out) == 0
    assert len(count_runs) == 3
    capsys.readouterr()
    # the case: the added metric was NaN and the members still "3 ok"
    assert sweep_cli(out, "--metric", "v_max=max(v.out)") == 0
    printed = capsys.readouterr().out
    assert ("3 member(s) run again for metric(s) v_max: no kept trace holds what they need "
            "(keep traces with --keep-traces)") in printed
    assert printed.startswith("3 members: 3 ok, 0 failed\n")
    assert len(count_runs) == 6
    table = blocksim.Study.load(out).table
    assert list(table["v_max"]) == [direct(k, 20.0)[1] for k in KS]
    assert list(table["x_max"]) == [direct(k, 20.0)[0] for k in KS]
    assert sweep_cli(out, "--metric", "v_max=max(v.out)") == 0     # nothing left to do
    assert len(count_runs) == 6


def test_added_and_fixed_metrics_come_from_the_kept_traces(tmp_path, count_runs):
    kwargs = dict(grid={"k": list(KS)}, t_final=20.0, scheduler="synchronous",
                  progress=False, out=tmp_path / "s", keep_traces=True)
    first = blocksim.sweep(MSD, metrics={"x_max": "max(x.out)", "v_max": "v.out"}, **kwargs)
    # a metric that fails (an array, not a scalar) fails its member, its run being fine
    assert list(first.table["status"]) == ["failed"] * 3
    assert "metric 'v_max' (v.out) gave an array" in first.table["error"][0]
    assert len(count_runs) == 3
    fixed = blocksim.sweep(MSD, metrics={"x_max": "max(x.out)", "v_max": "max(v.out)",
                                         "x_end": "final(x.out)"}, **kwargs)
    assert len(count_runs) == 3                       # no member ran again
    assert fixed.skipped == 3
    assert fixed.notes == ["3 member(s) got new or changed metrics from their kept traces"]
    assert list(fixed.table["status"]) == ["ok"] * 3
    assert list(fixed.table["error"]) == [""] * 3     # the old expression is not quoted
    for k, (_, row) in zip(KS, fixed.table.iterrows()):
        r = blocksim.simulate(blocksim.load(MSD, {"k": k}), t_final=20.0)
        assert (row["x_max"], row["v_max"], row["x_end"]) == (
            float(np.max(r["x.out"])), float(np.max(r["v.out"])), float(r["x.out"][-1]))


def test_a_member_that_failed_on_a_metric_is_rerun_with_the_fixed_one(tmp_path, capsys,
                                                                      count_runs):
    out = tmp_path / "s"
    assert main(["sweep", MSD, "--grid", "k=1,4,9", "--metric", "x_end=x.out",
                 "--t-final", "20", "--out", str(out), "--scheduler", "synchronous",
                 "--quiet"]) == 1
    capsys.readouterr()
    assert main(["sweep", MSD, "--grid", "k=1,4,9", "--metric", "x_end=final(x.out)",
                 "--t-final", "20", "--out", str(out), "--scheduler", "synchronous",
                 "--quiet"]) == 0
    printed = capsys.readouterr()
    assert "x.out)" not in printed.err and "gave an array" not in printed.out
    assert len(count_runs) == 6
    table = blocksim.Study.load(out).table
    assert list(table["status"]) == ["ok"] * 3
    assert list(table["x_end"]) == [
        float(blocksim.simulate(blocksim.load(MSD, {"k": k}), t_final=20.0)["x.out"][-1])
        for k in KS]


def test_a_nan_metric_is_never_ok():
    # Python's float arithmetic: inf - inf is NaN without an exception
    study = blocksim.sweep(MSD, grid={"k": [1.0]}, metrics={"x_max": "max(x.out)",
                                                            "q": "inf - inf"},
                           t_final=1.0, scheduler="synchronous", progress=False)
    assert list(study.table["status"]) == ["failed"]
    assert study.table["error"][0] == "metric 'q' (inf - inf) is NaN"
    assert np.isnan(study.table["q"][0])


# ---- issue 27 item 8: a tampered resume folder ----------------------------------------
def _tamper_fifo(path, original):
    os.mkfifo(path)


def _tamper_dev_zero(path, original):
    os.symlink("/dev/zero", path)


def _tamper_text(text):
    def tamper(path, original):
        path.write_text(text)
    return tamper


def _tamper_types(path, original):
    row = json.loads(original)
    row["wall_time"], row["metrics"]["x_max"]["value"] = "fast", "1.5"
    path.write_text(json.dumps(row))


@pytest.mark.parametrize("tamper", [
    _tamper_text("[1, 2]"), _tamper_text("null"), _tamper_types, _tamper_fifo,
    _tamper_dev_zero, _tamper_text(" " * (1024 * 1024 + 1) + "{}"),
    _tamper_text('{"format": 2}'),
], ids=["list", "null", "wrong-types", "fifo", "link-to-dev-zero", "over-the-cap",
        "missing-keys"])
def test_a_tampered_member_row_is_run_again(tmp_path, tamper, count_runs):
    out = tmp_path / "s"
    kwargs = dict(grid={"k": list(KS)}, metrics={"x_max": "max(x.out)"}, t_final=2.0,
                  scheduler="synchronous", progress=False, out=out)
    first = blocksim.sweep(MSD, **kwargs)
    target = out / "members" / f"{first.table['member'][1]}.json"
    original = target.read_text()
    target.unlink()
    tamper(target, original)
    study = blocksim.sweep(MSD, **kwargs)
    assert count_runs[3:] == [{"k": 4.0}]          # that member alone ran again
    assert study.notes == [f"1 member row(s) in {out}/members could not be read back as "
                           f"rows: those members run again"]
    assert list(study.table["x_max"]) == [direct(k, 2.0)[0] for k in KS]
    assert json.loads(target.read_text())["metrics"]["x_max"]["value"] == direct(4.0, 2.0)[0]


def test_a_failed_run_is_kept_unless_it_failed_outside_the_member(tmp_path, count_runs):
    """m = 0 fails at load (a blocksim error: deterministic, kept); a row marked retry (a
    lost worker, a timeout) runs again."""
    out = tmp_path / "s"
    kwargs = dict(grid={"m": [1.0, 0.0]}, metrics={"x_max": "max(x.out)"}, t_final=1.0,
                  scheduler="synchronous", progress=False, out=out)
    first = blocksim.sweep(MSD, **kwargs)
    assert list(first.table["status"]) == ["ok", "failed"]
    again = blocksim.sweep(MSD, **kwargs)
    assert again.skipped == 2 and len(count_runs) == 2
    path = out / "members" / f"{first.table['member'][1]}.json"
    row = json.loads(path.read_text())
    path.write_text(json.dumps({**row, "retry": True}))
    blocksim.sweep(MSD, **kwargs)
    assert count_runs[2:] == [{"m": 0.0}]


def test_a_tampered_manifest_is_refused_in_one_line(tmp_path):
    out = tmp_path / "s"
    kwargs = dict(grid={"k": [1.0]}, metrics={"x_max": "max(x.out)"}, t_final=1.0,
                  scheduler="synchronous", progress=False, out=out)
    blocksim.sweep(MSD, **kwargs)
    (out / "study.json").unlink()
    os.mkfifo(out / "study.json")
    with pytest.raises(StudyError) as err:
        blocksim.sweep(MSD, **kwargs)
    assert str(err.value) == (f"{out}/study.json is not a study manifest (not a regular "
                              f"file). Start over there with --fresh (fresh=True), or choose "
                              f"another --out")
    assert blocksim.sweep(MSD, **kwargs, fresh=True).skipped == 0


def test_an_out_that_cannot_be_made_is_one_line(tmp_path, capsys):
    (tmp_path / "file").write_text("")
    out = tmp_path / "file" / "study"
    assert sweep_cli(out) == 1
    assert capsys.readouterr().err == (f"blocksim sweep: error: cannot make the study folder "
                                       f"'{out}': Not a directory\n")
