"""Sources: outputs against their defining formulas; edges located by zero crossings."""

import math

import numpy as np
import pytest

import blocks
from blocksim import ParameterError

from stdlib_helpers import away_from, event_times, run


def integrate(src, t_final, **options):
    """Simulate src → Integrator; returns the result (signals 's.out', 'i.out')."""
    return run({"s": src, "i": blocks.Integrator()}, [("s", "i")], t_final,
               **(options or {"solver": "rk45"}))


def test_clock_is_time():
    r = run({"c": blocks.Clock()}, [], 2.0, solver="rk4", dt=0.1)
    np.testing.assert_array_equal(r["c.out"], r.t)


def test_constant_vector():
    r = run({"c": blocks.Constant([1.0, -2.0])}, [], 1.0, solver="rk4", dt=0.5)
    assert r["c.out"].shape == (len(r.t), 2)
    np.testing.assert_array_equal(r["c.out"][-1], [1.0, -2.0])


def test_step_is_exact_in_the_integral_and_located():
    r = integrate(blocks.Step(step_time=1.0, initial=0.5, final=2.0), 3.0)
    # ∫ step = 0.5·t before 1 s, 0.5 + 2·(t − 1) after: exact for a piecewise constant rate
    assert r["i.out"][-1] == pytest.approx(0.5 + 2.0 * 2.0, abs=1e-9)
    (te,) = event_times(r)
    assert abs(te - 1.0) < 1e-8
    # two rows at the step: before (initial) and after (final)
    at = np.flatnonzero(np.abs(r.t - te) < 1e-12)
    assert r["s.out"][at].tolist() == [0.5, 2.0]


def test_step_restarted_after_its_time_starts_at_final():
    r = run({"s": blocks.Step(1.0)}, [], 3.0, t_start=2.0, solver="rk45")
    assert np.all(r["s.out"] == 1.0)


def test_ramp():
    r = integrate(blocks.Ramp(slope=2.0, start_time=1.0, initial_output=0.5), 3.0)
    t = r.t
    np.testing.assert_allclose(r["s.out"], np.where(t >= 1.0, 0.5 + 2.0 * (t - 1.0), 0.5),
                               atol=1e-9)
    # ∫ = 0.5·t + (t − 1)² for t ≥ 1
    assert r["i.out"][-1] == pytest.approx(1.5 + 4.0, abs=1e-9)
    assert abs(event_times(r)[0] - 1.0) < 1e-8


def test_sine_broadcasts_parameters():
    sine = blocks.Sine(amplitude=[1.0, 2.0], frequency=3.0, phase=[0.0, 0.5], bias=1.0)
    r = run({"s": sine}, [], 2.0, solver="rk4", dt=0.01)
    t = r.t[:, None]
    np.testing.assert_allclose(r["s.out"], 1.0 + np.array([1.0, 2.0]) *
                               np.sin(3.0 * t + np.array([0.0, 0.5])), atol=1e-14)


def test_sine_rejects_shapes_that_do_not_broadcast():
    with pytest.raises(ParameterError, match=r"Sine: parameter 'amplitude'.*broadcast"):
        blocks.Sine(amplitude=[1.0, 2.0], phase=[0.0, 1.0, 2.0])


def test_pulse_generator_edges_and_values():
    P, width, delay = 0.8, 25.0, 0.3
    r = integrate(blocks.PulseGenerator(amplitude=2.0, period=P, pulse_width=width,
                                        phase_delay=delay), 3.0)
    # edges: delay + n·P (rise) and delay + n·P + 0.2 (fall)
    edges = np.sort(np.concatenate([delay + P * np.arange(4), delay + P * np.arange(4) + 0.2]))
    edges = edges[edges < 3.0]
    np.testing.assert_allclose(event_times(r), edges, atol=1e-8)
    t = r.t
    phase = np.mod(t - delay, P)
    expect = np.where((t >= delay) & (phase < 0.2), 2.0, 0.0)
    keep = away_from(t, edges)
    np.testing.assert_array_equal(r["s.out"][keep], expect[keep])
    # ∫ = amplitude × time on: pulses at 0.3, 1.1, 1.9, 2.7 (the last cut at 2.9)
    assert r["i.out"][-1] == pytest.approx(2.0 * 0.8, abs=1e-9)


def test_pulse_width_must_be_below_100_percent():
    with pytest.raises(ParameterError, match=r"PulseGenerator: parameter 'pulse_width' must be "
                                             r"< 100"):
        blocks.PulseGenerator(pulse_width=100.0)


def test_square_and_sawtooth_waves():
    w = 2 * math.pi / 1.6     # period 1.6 s
    sq = run({"s": blocks.SignalGenerator("square", 1.5, w)}, [], 4.0, solver="rk45")
    keep = away_from(sq.t, 0.8 * np.arange(6))
    expect = np.where(np.mod(sq.t, 1.6) < 0.8, 1.5, -1.5)
    np.testing.assert_array_equal(sq["s.out"][keep], expect[keep])
    np.testing.assert_allclose(event_times(sq), 0.8 * np.arange(1, 6), atol=1e-8)
    saw = run({"s": blocks.SignalGenerator("sawtooth", 1.5, w)}, [], 4.0, solver="rk45")
    keep = away_from(saw.t, 1.6 * np.arange(3))
    # rises from −A to A over each period
    np.testing.assert_allclose(saw["s.out"][keep],
                               (1.5 * (2 * np.mod(saw.t, 1.6) / 1.6 - 1))[keep], atol=1e-9)
    sine = run({"s": blocks.SignalGenerator("sine", 1.5, w)}, [], 1.0, solver="rk4", dt=0.1)
    np.testing.assert_allclose(sine["s.out"], 1.5 * np.sin(w * sine.t), atol=1e-14)


def test_chirp_phase():
    c = blocks.Chirp(amplitude=2.0, initial_frequency=1.0, target_frequency=5.0, target_time=4.0)
    r = run({"c": c}, [], 6.0, solver="rk4", dt=0.01)
    # instantaneous frequency 1 + t rad/s: phase t + t²/2
    np.testing.assert_allclose(r["c.out"], 2.0 * np.sin(r.t + r.t ** 2 / 2), atol=1e-12)


# ---- FromTable ---------------------------------------------------------------------------

T = [0.0, 1.0, 2.5, 4.0]
V = [0.0, 2.0, -1.0, 1.0]


def test_from_table_linear_matches_numpy_interp():
    r = run({"s": blocks.FromTable(T, V)}, [], 5.0, solver="rk45")
    expect = np.interp(r.t, T, V)           # holds the last value after 4 s
    np.testing.assert_allclose(r["s.out"], expect, atol=1e-12)
    np.testing.assert_allclose(event_times(r), T[1:], atol=1e-8)


def test_from_table_extrapolates_the_last_segment():
    r = run({"s": blocks.FromTable(T, V, after_end="extrapolate")}, [], 5.0, solver="rk45")
    late = r.t > 4.0
    # last segment: slope (1 − (−1))/1.5
    np.testing.assert_allclose(r["s.out"][late], 1.0 + (r.t[late] - 4.0) * 2.0 / 1.5, atol=1e-12)


def test_from_table_zero_order_jumps_are_exact():
    tab = blocks.FromTable(T, V, interpolation="zero_order")
    r = integrate(tab, 5.0)
    # ∫ of the held samples: 0·1 + 2·1.5 + (−1)·1.5 + 1·1
    assert r["i.out"][-1] == pytest.approx(3.0 - 1.5 + 1.0, abs=1e-9)
    np.testing.assert_allclose(event_times(r), T[1:], atol=1e-8)
    keep = away_from(r.t, T)
    idx = np.searchsorted(T, r.t, side="right") - 1
    np.testing.assert_array_equal(r["s.out"][keep], np.array(V)[idx][keep])


def test_from_table_without_zero_crossings_has_no_events():
    r = run({"s": blocks.FromTable(T, V, locate_breakpoints=False)}, [], 5.0, solver="rk45")
    assert r.stats["events"] == 0
    np.testing.assert_allclose(r["s.out"], np.interp(r.t, T, V), atol=1e-12)


def test_from_table_vector_values_from_csv(tmp_path):
    path = tmp_path / "signal.csv"
    path.write_text("# recorded\ntime,a,b\n0,0,10\n1,1,20\n2,4,40\n")
    r = run({"s": blocks.FromTable(file=str(path))}, [], 2.0, solver="rk4", dt=0.25)
    assert r["s.out"].shape == (len(r.t), 2)
    np.testing.assert_allclose(r["s.out"][:, 0], np.interp(r.t, [0, 1, 2], [0, 1, 4]))
    np.testing.assert_allclose(r["s.out"][:, 1], np.interp(r.t, [0, 1, 2], [10, 20, 40]))


@pytest.mark.parametrize("kwargs, message", [
    (dict(time=[0.0, 1.0], values=[1.0, 2.0, 3.0]),
     r"FromTable: parameter 'values' must have one row per time \(2\), got shape \(3,\)"),
    (dict(time=[0.0, 2.0, 1.0], values=[1.0, 2.0, 3.0]),
     r"FromTable: parameter 'time' must be strictly increasing"),
    (dict(file="/nonexistent/x.csv"), r"FromTable: parameter 'file' cannot be read"),
    (dict(), r"FromTable: parameter 'time' needs at least one sample time"),
])
def test_from_table_bad_parameters(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        blocks.FromTable(**kwargs)


# ---- WhiteNoise --------------------------------------------------------------------------

def noise_run(seed, t_final=2.0, **options):
    return run({"n": blocks.WhiteNoise(power=0.02, sample_time=0.01, seed=seed)}, [], t_final,
               **options)


def test_white_noise_is_reproducible_and_seeded():
    a, b, c = noise_run(1), noise_run(1), noise_run(2)
    np.testing.assert_array_equal(a["n.out"], b["n.out"])
    assert not np.allclose(a["n.out"], c["n.out"])
    # held between hits: one new value per 0.01 s
    hits = np.isclose(np.mod(a.t + 1e-12, 0.01), 0.0, atol=1e-9)
    assert len(np.unique(a["n.out"])) == int(round(2.0 / 0.01)) + 1 == hits.sum()


def test_white_noise_continues_a_run_with_the_same_samples():
    whole = noise_run(5, t_final=2.0)
    first = noise_run(5, t_final=1.0)
    rest = run({"n": blocks.WhiteNoise(power=0.02, sample_time=0.01, seed=5)}, [], 2.0,
               initial_state=first.final_state)
    tail = whole.t > 1.0 + 1e-9
    np.testing.assert_array_equal(rest["n.out"][rest.t > 1.0 + 1e-9], whole["n.out"][tail])


def test_white_noise_variance_is_power_over_sample_time():
    noise = blocks.WhiteNoise(power=0.02, sample_time=0.01, seed=3)
    x = np.array([noise.sample(n) for n in range(100_000)])
    # Simulink's Band-Limited White Noise: variance = power / Ts = 2
    assert x.var() == pytest.approx(2.0, rel=0.05)
    assert abs(x.mean()) < 5 * math.sqrt(2.0 / x.size)
    # successive samples are uncorrelated (|ρ| within 5 standard errors of 0)
    rho = np.corrcoef(x[:-1], x[1:])[0, 1]
    assert abs(rho) < 5 / math.sqrt(x.size)


def test_white_noise_vector_and_the_simulated_samples_are_the_sequence():
    noise = blocks.WhiteNoise(power=[0.01, 0.04], sample_time=0.5, seed=9)
    r = run({"n": noise}, [], 2.0, solver="rk4", dt=0.5)
    expect = np.array([noise.sample(n) for n in range(5)])
    np.testing.assert_array_equal(r["n.out"], expect)


def test_white_noise_needs_a_discrete_sample_time():
    with pytest.raises(ParameterError, match=r"WhiteNoise: parameter 'sample_time' must be a "
                                             r"discrete period > 0 s"):
        blocks.WhiteNoise(sample_time=0.0)
    with pytest.raises(ParameterError, match=r"WhiteNoise: parameter 'sample_time' must be > 0 "
                                             r"\(discrete\).*got period -0.1"):
        blocks.WhiteNoise(sample_time=-0.1)


def test_white_noise_with_an_offset_starts_with_the_hit_index_of_the_start():
    """Before the first hit the output is sample round((t0 − offset)/Ts) (here −1: t0 is
    0.8 periods before the first hit), from hit k at k·Ts + offset on sample k: the
    sequence's definition, drawn into the work state at the start and at each hit."""
    noise = blocks.WhiteNoise(power=0.02, sample_time=[0.05, 0.04], seed=3)
    r = run({"n": noise}, [], 0.2, solver="rk4", dt=0.01)
    expect = [noise.sample(-1 if t < 0.04 - 1e-9 else int(np.floor((t - 0.04) / 0.05 + 1e-9)))
              for t in r.t]
    np.testing.assert_array_equal(r["n.out"], expect)
