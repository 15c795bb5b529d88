"""A study's input is bounded and checked before anything runs (issue 27 item 6), and its
metrics are checked against the compiled diagram, Scope names included (issue 26 §2).

Each bad input is the attack itself; the expected message is the one the study gives,
and no member may run before it (a run_member that fails the test if called).
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import blocksim
from blocksim.cli import main
from blocksim.study import StudyError
from blocksim.study import runner as sweep_module

HERE = os.path.dirname(os.path.abspath(__file__))
MSD = os.path.join(HERE, "..", "..", "diagrams", "msd.yaml")
METRIC = {"x_max": "max(x.out)"}


@pytest.fixture
def nothing_runs(monkeypatch):
    def refuse(task):
        raise AssertionError(f"member {task.overrides} ran before the study was refused")
    monkeypatch.setattr(sweep_module, "run_member", refuse)


def refused(source=MSD, **kwargs) -> str:
    kwargs.setdefault("metrics", METRIC)
    with pytest.raises(StudyError) as err:
        blocksim.sweep(source, t_final=1.0, scheduler="synchronous", progress=False, **kwargs)
    return str(err.value)


def test_a_member_count_of_2_to_the_64_is_counted_not_wrapped(nothing_runs):
    # 64 parameters of two values: numpy's int64 product is 0, and the study then hung
    grid = {f"p{i}": [0, 1] for i in range(64)}
    assert refused(grid=grid) == ("a study of 18446744073709551616 members is too large "
                                  "(at most 1000000)")
    grid = {f"p{i}": [0, 1] for i in range(63)} | {"q": [0, 1, 2]}     # wraps negative
    assert refused(grid=grid).startswith("a study of 27670116110564327424 members")


def test_a_range_of_1e11_values_is_refused_before_it_is_made(nothing_runs):
    # np.linspace(1, 2, 1e11) asked for 745 GiB
    assert refused(grid={"k": "1:2:1e11"}) == (
        "grid 'k': 100000000000 values in '1:2:1e11' are too many (a study has at most "
        "1000000 members)")
    assert refused(samples={"c": "uniform(0, 1)"}, n=10 ** 12) == (
        "a study of 1000000000000 members is too large (at most 1000000)")


@pytest.mark.parametrize("text, message", [
    ("1:inf:3", "grid 'k': start and stop in '1:inf:3' must be finite numbers"),
    ("nan:2:3", "grid 'k': start and stop in 'nan:2:3' must be finite numbers"),
    ("1:2:nan", "grid 'k': the count in '1:2:nan' must be a whole number >= 1"),
    ("1:2:inf", "grid 'k': the count in '1:2:inf' must be a whole number >= 1"),
])
def test_infinite_and_nan_bounds_are_one_line(text, message, nothing_runs):
    assert refused(grid={"k": text}) == message


def test_a_negative_seed_is_one_line(nothing_runs, capsys):
    assert refused(samples={"c": "uniform(0, 1)"}, n=2, seed=-1) == (
        "seed must be a whole number >= 0, got -1")
    assert main(["sweep", MSD, "--sample", "c=uniform(0,1)", "--n", "2", "--seed", "-1",
                 "--metric", "x_max=max(x.out)", "--scheduler", "synchronous",
                 "--quiet"]) == 1
    assert capsys.readouterr().err == ("blocksim sweep: error: seed must be a whole number "
                                       ">= 0, got -1\n")


@pytest.mark.parametrize("name", ["status", "member", "error", "wall_time"])
def test_a_metric_named_like_a_column_of_the_table_is_refused(name, nothing_runs):
    assert refused(grid={"k": [1.0]}, metrics={name: "max(x.out)"}) == (
        f"metric '{name}': the name is one of the table's own columns (status, error, "
        f"wall_time, member); choose another")


def test_a_metric_named_like_a_parameter_is_refused(nothing_runs):
    assert refused(grid={"k": [1.0]}, metrics={"k": "max(x.out)"}) == (
        "metric 'k': the name is a parameter of the study's table; choose another")
    assert refused(samples={"c": "uniform(0, 1)"}, n=1, metrics={"c": "max(x.out)"}) == (
        "metric 'c': the name is a parameter of the study's table; choose another")


def test_units_and_overrides_are_checked(nothing_runs):
    assert refused(grid={"k": [1.0]}, units={"kk": "N/m"}) == (
        "units: 'kk' is no parameter or metric of the study. Did you mean 'k'?")
    assert refused(grid={"k": [1.0]}, units={"k": 5}) == (
        "units: the unit of 'k' must be text, got 5")
    assert refused(grid={"k": [1.0]}, overrides={"k": 2.0}) == (
        "['k'] both set for every member and varied by the study")


# ---- issue 26 §2: metrics checked before any member runs ------------------------------
def test_a_metric_typo_fails_before_any_member_runs(nothing_runs, tmp_path, capsys):
    assert main(["sweep", MSD, "--grid", "k=1,4,9", "--metric", "x_max=max(x.outt)",
                 "--out", str(tmp_path / "s"), "--quiet"]) == 1
    assert capsys.readouterr().err == (
        "blocksim sweep: error: metric 'x_max': no logged signal or Scope 'x.outt'. Did you "
        "mean 'x.out'? The logged signals and Scopes: x.out, v.out.\n")
    assert not (tmp_path / "s").exists()          # nothing was written, no cluster started


def test_an_unknown_name_lists_the_signals_not_the_constants(nothing_runs):
    message = refused(grid={"k": [1.0]}, metrics={"x_max": "max(xx) + pi"})
    assert message == ("metric 'x_max': no logged signal or Scope 'xx'. The logged signals "
                       "and Scopes: x.out, v.out.")


def test_a_signal_that_is_not_logged_is_named_as_such(nothing_runs):
    # msd.yaml logs x.out and v.out: u.out exists but no member's result holds it
    assert refused(grid={"k": [1.0]}, metrics={"u_max": "max(u.out)"}) == (
        "metric 'u_max': signal 'u.out' is not logged: add it to the diagram's log: (or "
        "give the run option log). The logged signals and Scopes: x.out, v.out.")


def test_a_metric_of_a_signal_logged_by_the_run_option():
    study = blocksim.sweep(MSD, grid={"k": [1.0]}, metrics={"u_max": "max(u.out)"},
                           log=["u.out"], t_final=1.0, scheduler="synchronous", progress=False)
    r = blocksim.simulate(blocksim.load(MSD, {"k": 1.0}), t_final=1.0, log=["u.out"])
    assert study.table["u_max"][0] == float(np.max(r["u.out"]))


def test_sweep_takes_set_solver_dt_rtol_and_atol_as_run_does(capsys, tmp_path):
    """Built from RunOptions' fields, as `blocksim run`'s: every member runs with them."""
    from blocksim.cli import _parser
    from blocksim.study.command import settings
    argv = ["sweep", MSD, "--grid", "k=1,4", "--metric", "x_end=final(x.out)", "--set",
            "c=0.1", "--solver", "rk4", "--dt", "0.01", "--t-final", "2"]
    spec = settings(_parser().parse_args(argv))
    assert spec["options"] == {"t_final": 2.0, "solver": "rk4", "dt": 0.01}
    assert spec["overrides"] == {"c": 0.1}
    out = tmp_path / "s"
    assert main(argv + ["--out", str(out), "--scheduler", "synchronous", "--quiet"]) == 0
    table = blocksim.Study.load(out).table
    for k, value in zip((1.0, 4.0), table["x_end"]):
        r = blocksim.simulate(blocksim.load(MSD, {"k": k, "c": 0.1}), t_final=2.0,
                              solver="rk4", dt=0.01)
        assert value == float(r["x.out"][-1])
    assert list(table.columns[:2]) == ["k", "x_end"]         # --set is no column
    assert main(["sweep", MSD, "--grid", "k=1", "--metric", "x_end=final(x.out)", "--rtol",
                 "1e-9", "--atol", "1e-9", "--t-final", "2", "--scheduler", "synchronous",
                 "--quiet"]) == 0
    capsys.readouterr()
    # msd.yaml's solver is rk45: a fixed step for it is refused before any member runs
    assert main(["sweep", MSD, "--grid", "k=1", "--metric", "x_end=final(x.out)", "--dt",
                 "0.01", "--scheduler", "synchronous", "--quiet"]) == 1
    assert capsys.readouterr().err == (
        "blocksim sweep: error: dt is for fixed-step solvers; 'rk45' is variable-step (use "
        "max_step to bound its step)\n")
    with pytest.raises(SystemExit):
        _parser().parse_args(["sweep", MSD, "--rtol", "nan"])
    assert "argument --rtol: rtol (a relative tolerance) must be between" in \
        capsys.readouterr().err


SCOPED = """\
parameters: {k: 4.0}
blocks:
  u:   {type: Sine, amplitude: 1.0, frequency: 1.0}
  g:   {type: Gain, gain: k}
  y:   {type: Scope, name: y}
  yd:  {type: Scope, name: y_every2, decimation: 2}
connections:
  - u -> g
  - g -> y
  - g -> yd
simulation: {t_final: 5.0, solver: rk45, rtol: 1.0e-8}
"""


def test_scope_names_work_in_metrics_as_in_a_result(tmp_path):
    path = tmp_path / "scoped.yaml"
    path.write_text(SCOPED)
    study = blocksim.sweep(path, grid={"k": [1.0, 3.0]}, scheduler="synchronous",
                           progress=False, metrics={"y_max": "max(y)",
                                                    "y2_at": "at(y_every2, 2.5)",
                                                    "y_end": "final(y) - final(g.out)"})
    assert list(study.table["status"]) == ["ok", "ok"]
    for k, (_, row) in zip((1.0, 3.0), study.table.iterrows()):
        r = blocksim.simulate(blocksim.load(path, {"k": k}))
        assert row["y_max"] == float(np.max(r["y"]))
        # the decimated Scope's own times: every second row of the run
        times = r.time_of("y_every2")
        assert len(times) == (len(r.t) + 1) // 2
        assert row["y2_at"] == float(np.interp(2.5, times, r["y_every2"]))
        assert row["y_end"] == 0.0
    message = refused(path, grid={"k": [1.0]}, metrics={"y_max": "max(yy)"})
    assert message.startswith("metric 'y_max': no logged signal or Scope 'yy'. Did you mean "
                              "'y'?")
