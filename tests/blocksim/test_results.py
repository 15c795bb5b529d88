"""Result access, output grids, logging choices, and atomic save/load."""


import numpy as np
import pytest

import blocks
from blocksim import BlocksimError, Result, simulate
from engine_helpers import first_order_lag_loop


def lag_with_scope():
    d = first_order_lag_loop()
    d.add("scope", blocks.Scope(name="response", decimation=3))
    d.connect("y", "scope")
    d.add("vec", blocks.Constant([[1.0, 2.0], [3.0, 4.0]]))
    return d


def test_signal_shapes_and_names():
    r = simulate(lag_with_scope(), t_final=1.0, solver="rk4", dt=0.1)
    assert r["y.out"].shape == (11,)
    assert r["vec.out"].shape == (11, 2, 2)
    assert np.array_equal(r["vec.out"][5], [[1.0, 2.0], [3.0, 4.0]])
    # Scope: every 3rd recorded point, under its chosen name
    assert np.array_equal(r.time_of("response"), r.t[::3])
    assert np.array_equal(r["response"], r["y.out"][::3])
    assert r.states.shape == (11, 1) and r.state_names == ["y"]
    with pytest.raises(KeyError) as err:
        r["y.outt"]
    assert "no signal 'y.outt' in this result. Did you mean 'y.out'?" in str(err.value)


def test_output_times_grid_interpolates_the_dense_output():
    # y = 1 - exp(-t) sampled on a grid the solver does not step on
    grid = np.linspace(0.0, 3.0, 31)
    r = simulate(first_order_lag_loop(), t_final=3.0, solver="rk45", rtol=1e-10, atol=1e-12,
                 output_times=grid)
    assert np.array_equal(r.t, grid)
    assert np.max(np.abs(r["y.out"] - (1 - np.exp(-grid)))) < 1e-8


def test_log_selects_signals():
    r = simulate(first_order_lag_loop(), t_final=1.0, solver="rk4", dt=0.1, log=["y.out"])
    assert r.names == ["y.out"]


@pytest.mark.parametrize("ext", [".npz", ".csv"])
def test_save_load_round_trip_is_lossless(tmp_path, ext):
    r = simulate(lag_with_scope(), t_final=1.0, solver="rk45")
    path = tmp_path / f"out{ext}"
    r.save(path)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]   # no temporary left behind
    back = Result.load(path)
    assert np.array_equal(back.t, r.t)
    for name in ("y.out", "vec.out", "response", "err.out"):
        assert np.array_equal(back[name], r[name]), name
    assert np.array_equal(back.time_of("response"), r.time_of("response"))
    assert np.array_equal(back.states, r.states)
    assert back.stats["steps"] == r.stats["steps"]
    if ext == ".npz":
        assert np.array_equal(back.final_state.x, r.final_state.x)


def test_save_is_atomic_when_writing_fails(tmp_path, monkeypatch):
    r = simulate(first_order_lag_loop(), t_final=1.0, solver="rk4", dt=0.5)
    path = tmp_path / "keep.npz"
    r.save(path)
    before = path.read_bytes()

    def broken(self, f):
        f.write(b"half a file")
        raise OSError("disk full")
    monkeypatch.setattr(Result, "_write_npz", broken)
    with pytest.raises(OSError):
        r.save(path)
    assert path.read_bytes() == before                      # the old file is intact
    assert [p.name for p in tmp_path.iterdir()] == ["keep.npz"]


def test_load_of_a_foreign_file_says_so(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("a,b\n1,2\n")
    with pytest.raises(BlocksimError) as err:
        Result.load(path)
    assert f"{path}: not a readable blocksim result" in str(err.value)


def test_same_diagram_same_numbers():
    a = simulate(lag_with_scope(), t_final=2.0, solver="rk45")
    b = simulate(lag_with_scope(), t_final=2.0, solver="rk45")
    assert np.array_equal(a.values, b.values) and np.array_equal(a.t, b.t)


def test_equal_runs_write_equal_files(tmp_path):
    # The same diagram gives the same numbers and so the same bytes (no time stamps,
    # no wall time in the file); a different one gives different bytes.
    for i in range(2):
        simulate(lag_with_scope(), t_final=2.0, solver="rk45").save(tmp_path / f"a{i}.npz")
    assert (tmp_path / "a0.npz").read_bytes() == (tmp_path / "a1.npz").read_bytes()
    simulate(lag_with_scope(), t_final=2.5, solver="rk45").save(tmp_path / "b.npz")
    assert (tmp_path / "a0.npz").read_bytes() != (tmp_path / "b.npz").read_bytes()
    assert "wall_time" not in Result.load(tmp_path / "a0.npz").stats


def test_to_dataframe_has_one_column_per_element():
    r = simulate(lag_with_scope(), t_final=1.0, solver="rk4", dt=0.5)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(BlocksimError) as err:
            r.to_dataframe()
        assert "needs pandas, which is not installed" in str(err.value)
        return
    df = r.to_dataframe()
    assert list(df.index) == list(r.t)
    assert np.array_equal(df["y.out"].to_numpy(), r["y.out"])
    assert np.array_equal(df["vec.out[1,0]"].to_numpy(), r["vec.out"][:, 1, 0])
