"""Replay of recorded ship motion from CSV."""
import math

import numpy as np
import pytest

from blocks.marine import ShipMotionTable, destroyer_motion, write_csv


@pytest.fixture(scope="module")
def recording():
    m = destroyer_motion(math.radians(135))
    t = np.arange(0.0, 600.0 + 1e-9, 0.1)
    return m, t, m.evaluate(t)


def _hall_meyer_bounds(m, h, column_powers):
    # Cubic-spline error bounds (Hall & Meyer 1976, J. Approx. Theory 16):
    # |f − s| ≤ 5/384·h⁴·M4, |f' − s'| ≤ 1/24·h³·M4, |f'' − s''| ≤ 3/8·h²·M4,
    # M4 = max|f⁗| ≤ Σ|c_k|·|ω_e,k|⁴ for a sum of sinusoids (raised by the
    # column's own derivative order when rates/accelerations are tabulated).
    c, w = np.abs(m.coefficients), np.abs(m.omega_e)
    return [(c * w ** (4 + p)).sum(1) for p in column_powers]


def test_replay_of_displacements(recording, tmp_path):
    # 6 displacement columns: rates and accelerations from the spline. The
    # bounds hold for the clamped spline; with not-a-knot ends we compare
    # 10 s away from the ends, where the end effect has died out, at the
    # mid-points between samples (where interpolation error is largest).
    m, t, y = recording
    path = tmp_path / "motion.csv"
    write_csv(path, t, y[:, :6])
    table = ShipMotionTable.from_csv(path)
    tm = np.arange(10.0, 590.0, 0.1) + 0.05
    err = np.abs(table.evaluate(tm) - m.evaluate(tm)).max(0)
    h = 0.1
    (m4,) = _hall_meyer_bounds(m, h, [0])
    for sl, factor in ((slice(0, 6), 5 / 384 * h**4), (slice(6, 12), h**3 / 24),
                       (slice(12, 18), 3 / 8 * h**2)):
        assert np.all(err[sl] <= factor * m4 + 1e-12)
    # scalar calls agree with the vectorised path
    np.testing.assert_allclose(table.evaluate(float(tm[7])), table.evaluate(tm)[7], atol=1e-15)
    # at the samples the displacements are reproduced to the file's precision
    np.testing.assert_allclose(table.evaluate(t)[:, :6], y[:, :6], rtol=0, atol=1e-15)


def test_replay_of_all_18_signals(recording, tmp_path):
    # 18 columns: each interpolated by its own spline, error ≤ 5/384·h⁴·M4 of
    # that column (whose 4th derivative carries ω_e⁴, ω_e⁵, ω_e⁶).
    m, t, y = recording
    path = tmp_path / "motion18.csv"
    write_csv(path, t, y)
    table = ShipMotionTable.from_csv(path)
    tm = np.arange(10.0, 590.0, 0.1) + 0.05
    err = np.abs(table.evaluate(tm) - m.evaluate(tm)).max(0)
    bounds = np.concatenate(_hall_meyer_bounds(m, 0.1, [0, 1, 2])) * 5 / 384 * 0.1**4
    assert np.all(err <= bounds + 1e-12)


def test_out_of_range(recording):
    m, t, y = recording
    table = ShipMotionTable(t[:50], y[:50, :6])
    with pytest.raises(ValueError, match=r"t = 10 s is outside the recorded time \[0, 4.9\] s"):
        table.evaluate(10.0)
    held = ShipMotionTable(t[:50], y[:50, :6], out_of_range="hold")
    np.testing.assert_allclose(held.evaluate(10.0), np.r_[y[49, :6], np.zeros(12)], atol=1e-15)
    np.testing.assert_allclose(held.evaluate(np.array([-1.0]))[0], np.r_[y[0, :6], np.zeros(12)],
                               atol=1e-15)


def _write(tmp_path, text):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    return path


ROW = lambda t: f"{t}," + ",".join(["0.1"] * 6) + "\n"


@pytest.mark.parametrize("text, message", [
    ("", r"bad.csv: no data rows"),
    ("time,roll\n" + ROW(0), r"bad.csv, line 1: header has 2 columns, expected 7"),
    ("0,1,2,3\n", r"bad.csv, line 1: expected 7 \(time \+ 6 displacements\) or 19 .* found 4"),
    (ROW(0) + "1,0.1,0.1\n", r"bad.csv, line 2: found 3 values, but the first data row "
                             r"\(line 1\) has 7"),
    ("# recorded\n" + ROW(0) + "1,0.1,abc,0,0,0,0\n", r"bad.csv, line 3: column 3 is not a number"),
    (ROW(0) + "1,nan,0,0,0,0,0\n", r"bad.csv, line 2: column 2 is 'nan'; values must be finite"),
    (ROW(0) + ROW(1) + ROW(1), r"bad.csv, line 3: time 1 s is not greater than 1 s on line 2"),
    (ROW(0) + ROW(1) + ROW(2), r"bad.csv: needs at least 4 data rows .* found 3"),
])
def test_malformed_files(tmp_path, text, message):
    with pytest.raises(ValueError, match=message):
        ShipMotionTable.from_csv(_write(tmp_path, text))


def test_header_comments_and_blank_lines_are_accepted(tmp_path):
    text = "# ship motion\ntime,roll,pitch,yaw,heave,surge,sway\n\n" + "".join(
        ROW(i) for i in range(5))
    table = ShipMotionTable.from_csv(_write(tmp_path, text))
    np.testing.assert_allclose(table.evaluate(2.5)[:6], 0.1)
    np.testing.assert_allclose(table.evaluate(2.5)[6:], 0.0, atol=1e-14)
