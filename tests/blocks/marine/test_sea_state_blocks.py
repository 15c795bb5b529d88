"""The SeaState and SeaStateFromTable blocks."""
import math

import numpy as np
import pytest

from blocksim import Diagram, ParameterError, simulate
from blocksim.testing import BlockHarness
from blocks.marine import (SIGNALS, SeaState, SeaStateFromTable, ShipMotion, destroyer, knots,
                           sea_state, write_csv)


def run(block, t_final, dt, solver="euler"):
    d = Diagram("sea")
    d.add("sea", block)
    r = simulate(d.compile(), t_final=t_final, solver=solver, dt=dt)
    return r.t, r["sea.out"]


def test_output_is_the_ship_motion_of_the_same_parameters():
    # An independently built ShipMotion (docs/marine.md API) with the block's
    # defaults written out: SS5 (3.25 m, 9.7 s), ITTC, 20 kn, 135°, destroyer.
    t, y = run(SeaState(), 60.0, 0.25, solver="rk4")
    ref = ShipMotion(3.25, 9.7, spectrum="ITTC", speed=knots(20), heading=3 * math.pi / 4,
                     raos=destroyer(), n_components=100, seed=0)
    assert y.shape == (t.size, 18)
    np.testing.assert_allclose(y, ref.evaluate(t), rtol=0, atol=1e-14)
    assert np.abs(y[:, :6]).max(0).min() > 0    # every DOF moves in bow seas
    # other parameters go through too: JONSWAP, 15 kn, head seas, 40 components, seed 7
    block = SeaState(hs=2.0, t0=8.0, sea_state=None, spectrum="JONSWAP", gamma=2.0,
                     speed=knots(15), heading=math.pi, n_components=40, seed=7)
    t, y = run(block, 20.0, 0.5)
    ref = ShipMotion(2.0, 8.0, spectrum="JONSWAP", gamma=2.0, speed=knots(15), heading=math.pi,
                     raos=destroyer(), n_components=40, seed=7)
    np.testing.assert_allclose(y, ref.evaluate(t), rtol=0, atol=1e-14)


def test_seeds():
    t = np.arange(0.0, 50.0, 0.5)
    a, b, c = (SeaState(seed=s).motion.evaluate(t) for s in (3, 3, 4))
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 0.1 * np.abs(a).max()


def test_sea_state_code_sets_hs_and_t0():
    # The table of spectra.py (Bales 1983; HAT_MODEL.md for SS5: 3.25 m, 9.7 s).
    for code, hs, t0 in ((5, 3.25, 9.7), (4, 1.88, 8.8), (7, 7.5, 15.0)):
        s = SeaState(sea_state=code).motion.spectrum
        assert (s.hs, s.t0) == (hs, t0) == (sea_state(code).hs, sea_state(code).t0)
    # hs or t0 given override the code's value
    s = SeaState(sea_state=5, hs=3.0).motion.spectrum
    assert (s.hs, s.t0) == (3.0, 9.7)
    # codes 0-1 have no tabulated period: t0 must be given
    assert SeaState(sea_state=1, t0=4.0).motion.spectrum.hs == 0.05


def test_bare_wave_heave_is_the_wave_elevation():
    # rao="none": heave = η at the ship's origin, all else zero; Hs = 4σ(η)
    # (definition of Hs) over a 3-h record within 5 % (docs/marine.md).
    sea = SeaState(rao="none", heading=math.pi)
    t = np.arange(0.0, 3 * 3600.0, 0.5)
    y = sea.motion.evaluate(t)
    np.testing.assert_allclose(y[:, SIGNALS.index("heave")], sea.motion.wave_elevation(t),
                               atol=1e-12)
    assert np.all(np.delete(y, [3, 9, 15], axis=1) == 0.0)
    assert 4 * y[:, 3].std() == pytest.approx(3.25, rel=0.05)


# HAT_MODEL.md, "Sea state 5 and ship motion": significant single amplitudes
# (2σ) of a destroyer at 20 kn in SS5 (m, degrees).
HAT_TABLE = {180.0: {"heave": 0.4, "pitch": 1.2}, 90.0: {"heave": 2.0, "roll": 4.5}}


@pytest.mark.parametrize("heading_deg", [180.0, 90.0])
def test_destroyer_significant_amplitudes_through_the_block(heading_deg):
    # A 3-h simulated run sampled every 0.5 s, as the marine library's own
    # test does (head and beam records agree with the integral within 3 %).
    t, y = run(SeaState(heading=math.radians(heading_deg)), 3 * 3600.0, 0.5)
    two_sigma = dict(zip(SIGNALS[:6], 2 * y[:, :6].std(0)))
    for dof, expected in HAT_TABLE[heading_deg].items():
        got = math.degrees(two_sigma[dof]) if dof in ("roll", "pitch") else two_sigma[dof]
        assert got == pytest.approx(expected, rel=0.25), dof


@pytest.mark.parametrize("columns", [6, 18])
def test_table_replays_a_recording_of_the_block(tmp_path, columns):
    # Record SeaState at h = 0.1 s, replay through SeaStateFromTable at the
    # mid-points. Error bounds of the cubic spline (Hall & Meyer 1976):
    # |f − s| ≤ 5/384·h⁴·M4, |f' − s'| ≤ h³/24·M4, |f'' − s''| ≤ 3/8·h²·M4,
    # M4 = max|f⁗| ≤ Σ|c_k|·|ω_e,k|⁴ (times |ω_e|^p for a tabulated p-th
    # derivative). Compared 10 s away from the not-a-knot ends.
    sea = SeaState()
    h = 0.1
    t, y = run(sea, 120.0, h)
    path = tmp_path / "recorded.csv"
    write_csv(path, t, y[:, :columns])
    d = Diagram("replay")
    d.add("table", SeaStateFromTable(file=str(path)))
    tm = np.arange(10.0, 110.0, h) + h / 2
    r = simulate(d.compile(), t_final=120.0, solver="rk4", dt=h / 2, output_times=tm)
    assert np.allclose(r.t, tm)
    err = np.abs(r["table.out"] - sea.motion.evaluate(tm)).max(0)
    c, w = np.abs(sea.motion.coefficients), np.abs(sea.motion.omega_e)
    m4 = lambda p: (c * w ** (4 + p)).sum(1)
    if columns == 6:
        bound = np.concatenate([5 / 384 * h**4 * m4(0), h**3 / 24 * m4(0), 3 / 8 * h**2 * m4(0)])
    else:
        bound = 5 / 384 * h**4 * np.concatenate([m4(0), m4(1), m4(2)])
    assert np.all(err <= bound + 1e-12)
    assert err[3] > 0     # a real interpolation, not the recording itself


def test_table_out_of_range_hold(tmp_path):
    t = np.arange(0.0, 2.0, 0.1)
    y = SeaState().motion.evaluate(t)
    path = tmp_path / "short.csv"
    write_csv(path, t, y[:, :6])
    block = SeaStateFromTable(str(path), out_of_range="hold")
    np.testing.assert_allclose(BlockHarness(block).output("out", t=5.0),
                               np.r_[y[-1, :6], np.zeros(12)], atol=1e-15)


@pytest.mark.parametrize("kwargs, message", [
    (dict(sea_state=None, t0=9.7), r"SeaState: parameter 'hs' is required when 'sea_state' is "
                                   r"None \(give a sea-state code, or both hs and t0\)"),
    (dict(sea_state=None, hs=3.0), r"SeaState: parameter 't0' is required when 'sea_state'"),
    (dict(sea_state=1), r"SeaState: parameter 't0' is required for sea state 1 \(calm "
                        r"\(rippled\)\): the table gives no modal period for it"),
    (dict(sea_state=10), r"SeaState: parameter 'sea_state' must be <= 9, got 10"),
    (dict(sea_state=4.5), r"SeaState: parameter 'sea_state' expected an integer, got 4.5"),
    (dict(hs=-1.0), r"SeaState: parameter 'hs' must be >= 0, got -1.0"),
    (dict(t0=0.0), r"SeaState: parameter 't0' must be > 0, got 0.0"),
    (dict(spectrum="PM"), r"SeaState: parameter 'spectrum' expected one of 'ITTC', 'JONSWAP', "
                          r"got 'PM'"),
    (dict(rao="frigate"), r"SeaState: parameter 'rao' expected one of 'destroyer', 'none'"),
    (dict(n_components=0), r"SeaState: parameter 'n_components' must be >= 1, got 0"),
    (dict(gamma=0.5), r"SeaState: parameter 'gamma' must be >= 1, got 0.5"),
])
def test_bad_parameters(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        SeaState(**kwargs)


def test_bad_table_files(tmp_path):
    missing = tmp_path / "missing.csv"
    with pytest.raises(ParameterError, match=r"SeaStateFromTable: parameter 'file' could not be "
                                             r"read: No such file or directory: '.*missing.csv'"):
        SeaStateFromTable(str(missing))
    bad = tmp_path / "bad.csv"
    bad.write_text("0,1,2,3\n")
    with pytest.raises(ParameterError, match=r"SeaStateFromTable: parameter 'file' is not a valid "
                                             r"ship-motion table: .*bad.csv, line 1: expected 7"):
        SeaStateFromTable(str(bad))


def test_ramp_in_is_exactly_differentiated():
    # With a ramp the output is r(t)·η(t); its rate and acceleration entries must be the
    # time derivatives of its displacement entries (central differences, O(h²)), and at
    # and after the ramp time it equals the unramped signal.
    import numpy as np
    from blocks.marine import SeaState as _SeaState
    ramped, plain = _SeaState(seed=3, ramp_time=8.0), _SeaState(seed=3)
    harness = BlockHarness(ramped)

    def f(t):
        return harness.output("out", t)
    assert np.array_equal(f(0.0), np.zeros(18))
    assert np.array_equal(f(8.0), BlockHarness(plain).output("out", 8.0))
    h = 1e-4
    for t in (0.5, 3.0, 6.7):
        fd_rate = (f(t + h)[:6] - f(t - h)[:6]) / (2 * h)
        fd_acc = (f(t + h)[6:12] - f(t - h)[6:12]) / (2 * h)
        assert np.allclose(f(t)[6:12], fd_rate, rtol=1e-6, atol=1e-9)
        assert np.allclose(f(t)[12:], fd_acc, rtol=1e-6, atol=1e-9)
