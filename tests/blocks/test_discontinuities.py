"""Discontinuities: outputs against closed forms, switching instants located under rk45."""

import math

import numpy as np
import pytest

import blocks
from blocksim import ParameterError

from stdlib_helpers import away_from, event_times, mode_times, run

TIGHT = dict(solver="rk45", rtol=1e-10, atol=1e-12)


def sine_into(block, t_final=2 * math.pi, amplitude=2.0, **options):
    """amplitude·sin(t) → block, with an Integrator of the output so the model has a state."""
    return run({"s": blocks.Sine(amplitude=amplitude), "b": block, "i": blocks.Integrator()},
               [("s", "b"), ("b", "i")], t_final, **(options or {"solver": "rk45"}))


def crossings_of(level, amplitude=2.0, t_final=2 * math.pi):
    """Times in (0, t_final) where amplitude·sin(t) = level: asin(level/A) + 2πk and
    π − asin(level/A) + 2πk."""
    a = math.asin(level / amplitude)
    ts = [base + 2 * math.pi * k for base in (a, math.pi - a) for k in range(-1, 3)]
    return sorted(t for t in ts if 0 < t < t_final)


def test_saturation_and_its_switching_instants():
    r = sine_into(blocks.Saturation(upper=1.0, lower=-0.5))
    np.testing.assert_allclose(r["b.out"], np.clip(2 * np.sin(r.t), -0.5, 1.0), atol=1e-15)
    expect = sorted(crossings_of(1.0) + crossings_of(-0.5))
    np.testing.assert_allclose(event_times(r), expect, atol=1e-8)
    # ∫ clip(2 sin t) over a period, in closed form, to the solver's tolerance
    t1, t2 = math.pi / 6, 5 * math.pi / 6                 # above 1
    t3, t4 = math.pi + math.asin(0.25), 2 * math.pi - math.asin(0.25)   # below −0.5
    exact = (2 * (1 - math.cos(t1)) + (t2 - t1) + 2 * (math.cos(t2) - math.cos(t3))
             - 0.5 * (t4 - t3) + 2 * (math.cos(t4) - 1))
    assert r["i.out"][-1] == pytest.approx(exact, abs=1e-5)


def test_saturation_of_a_state_is_located_once():
    # x' = 1 from 0: the state reaches the limit 1 at t = 1, a crossing driven by the state
    r = run({"one": blocks.Constant(1.0), "x": blocks.Integrator(),
             "sat": blocks.Saturation(1.0, -1.0), "z": blocks.Integrator()},
            [("one", "x"), ("x", "sat"), ("sat", "z")], 2.0, solver="rk45")
    np.testing.assert_allclose(event_times(r), [1.0], atol=1e-8)
    # z = t²/2 until 1, then 0.5 + (t − 1)
    assert r["z.out"][-1] == pytest.approx(1.5, abs=1e-9)


def test_saturation_vector_limits_and_bad_limits():
    r = run({"c": blocks.Constant([-3.0, 0.2, 3.0]), "b": blocks.Saturation([1.0, 1.0, 2.0], -1.0)},
            [("c", "b")], 1.0, solver="rk4", dt=0.5)
    np.testing.assert_array_equal(r["b.out"][-1], [-1.0, 0.2, 2.0])
    with pytest.raises(ParameterError, match=r"Saturation: parameter 'lower' must not exceed "
                                             r"'upper' \(\[0.0\]\)|Saturation: parameter 'lower' "
                                             r"must not exceed 'upper'"):
        blocks.Saturation(upper=0.0, lower=1.0)


def test_dead_zone():
    r = sine_into(blocks.DeadZone(-0.5, 1.0))
    u = 2 * np.sin(r.t)
    # the region (mode) is the one at each row's instant; at an event the left row keeps
    # the region held through the step, the right row has the new one
    region = 2 * np.sin(mode_times(r))
    np.testing.assert_allclose(r["b.out"], np.where(region > 1, u - 1,
                                                    np.where(region < -0.5, u + 0.5, 0.0)),
                               atol=1e-15)
    np.testing.assert_allclose(event_times(r), sorted(crossings_of(1.0) + crossings_of(-0.5)),
                               atol=1e-8)


@pytest.mark.parametrize("slope, limit, rate", [(5.0, 1.0, 2.0), (-5.0, -1.0, -0.5)])
def test_rate_limiter_ramps_at_the_limit(slope, limit, rate):
    # in = 5(t − 1) limited to ±1: faster than the limit, so the output ramps at `rate`
    # from t = 1 (a major step: the Ramp's edge) until it meets the input's plateau
    r = run({"u": blocks.Ramp(slope, 1.0), "sat": blocks.Saturation(max(limit, 0), min(limit, 0)),
             "rl": blocks.RateLimiter(2.0, -0.5), "i": blocks.Integrator()},
            [("u", "sat"), ("sat", "rl"), ("rl", "i")], 5.0, solver="rk45")
    t = r.t
    expect = np.where(t < 1.0, 0.0, rate * (t - 1.0))
    expect = np.minimum(expect, limit) if limit > 0 else np.maximum(expect, limit)
    np.testing.assert_allclose(r["rl.out"], expect, atol=1e-12)


def test_rate_limiter_passes_slow_signals():
    r = sine_into(blocks.RateLimiter(3.0, -3.0), amplitude=2.0)
    np.testing.assert_allclose(r["b.out"], 2 * np.sin(r.t), atol=1e-15)
    with pytest.raises(ParameterError, match=r"RateLimiter: parameter 'falling' must be < 0"):
        blocks.RateLimiter(1.0, 1.0)


@pytest.mark.parametrize("criterion, threshold", [("u2 >= threshold", 0.5),
                                                  ("u2 > threshold", 0.5), ("u2 ~= 0", 0.0)])
def test_switch_selects_and_locates(criterion, threshold):
    parts = {"a": blocks.Constant(1.0), "c": blocks.Sine(), "b": blocks.Constant(-1.0),
             "sw": blocks.Switch(threshold, criterion), "i": blocks.Integrator()}
    # refine=1: rows at the solver's steps, where the modes are decided (a row inside a
    # step shows the mode held over it, as an output_step row does)
    r = run(parts, [("a", "sw.in1"), ("c", "sw.in2"), ("b", "sw.in3"), ("sw", "i")], 6.0,
            solver="rk45", refine=1)
    c = np.sin(mode_times(r))   # the control at each row's mode instant (left rows: before)
    passes = {"u2 >= threshold": c >= 0.5, "u2 > threshold": c > 0.5, "u2 ~= 0": c != 0}[criterion]
    np.testing.assert_array_equal(r["sw.out"], np.where(passes, 1.0, -1.0))
    expect = [math.pi / 6, 5 * math.pi / 6] if threshold else [math.pi]
    np.testing.assert_allclose(event_times(r), expect, atol=1e-8)


def test_switch_at_exactly_the_threshold():
    for criterion, out in (("u2 >= threshold", 1.0), ("u2 > threshold", -1.0)):
        r = run({"a": blocks.Constant(1.0), "c": blocks.Constant(0.5), "b": blocks.Constant(-1.0),
                 "sw": blocks.Switch(0.5, criterion)},
                [("a", "sw.in1"), ("c", "sw.in2"), ("b", "sw.in3")], 1.0, solver="rk4", dt=0.5)
        assert r["sw.out"][-1] == out
    r = run({"a": blocks.Constant([1.0, 2.0]), "c": blocks.Constant([0.0, 3.0]),
             "b": blocks.Constant(-1.0), "sw": blocks.Switch(criterion="u2 ~= 0")},
            [("a", "sw.in1"), ("c", "sw.in2"), ("b", "sw.in3")], 1.0, solver="rk4", dt=0.5)
    np.testing.assert_array_equal(r["sw.out"][-1], [-1.0, 2.0])


def test_relay_hysteresis():
    r = sine_into(blocks.Relay(on_point=0.5, off_point=-1.0, on_value=3.0, off_value=-2.0))
    u = 2 * np.sin(r.t)
    on_at, off_at = crossings_of(0.5)[0], crossings_of(-1.0)[0]
    # off at the start (u = 0 < on_point), on from u >= 0.5, off again once u <= −1
    np.testing.assert_allclose(event_times(r), [on_at, off_at], atol=1e-8)
    keep = away_from(r.t, [on_at, off_at])
    on = (r.t >= on_at) & (r.t < off_at)
    np.testing.assert_array_equal(r["b.out"][keep], np.where(on, 3.0, -2.0)[keep])
    assert np.all(u[on & keep] > -1.0)


def test_relay_limit_cycle_in_a_loop():
    # x' = relay(−x): ±1 with switch points ±0.1 gives a triangle wave of period 0.4 s,
    # switching at t = 0.1 + 0.2·k
    r = run({"neg": blocks.Gain(-1.0), "rel": blocks.Relay(0.1, -0.1, 1.0, -1.0),
             "x": blocks.Integrator()}, [("x", "neg"), ("neg", "rel"), ("rel", "x")], 1.0,
            **TIGHT)
    np.testing.assert_allclose(event_times(r), 0.1 + 0.2 * np.arange(5), atol=1e-8)
    tri = np.where(np.mod(r.t - 0.1, 0.4) < 0.2, -0.1 + np.mod(r.t - 0.1, 0.4),
                   0.1 - (np.mod(r.t - 0.1, 0.4) - 0.2))
    late = r.t > 0.1
    np.testing.assert_allclose(r["x.out"][late], tri[late], atol=1e-8)


def test_relay_bad_points():
    with pytest.raises(ParameterError, match=r"Relay: parameter 'off_point' must not exceed "
                                             r"'on_point'"):
        blocks.Relay(on_point=0.0, off_point=1.0)


def test_backlash_follows_from_either_side():
    h = 0.2                    # half the width 0.4
    r = sine_into(blocks.Backlash(width=0.4), amplitude=1.0, t_final=2 * math.pi,
                  solver="rk45", max_step=0.01, refine=1)   # rows at the major steps
    t, u, y = r.t, np.sin(r.t), r["b.out"]
    # engaged upward from u = 0.2 to the peak; holds 0.8 until u = 0.6; engaged downward to
    # the trough −1 + 0.2; holds −0.8 until u = −0.6
    a = math.asin(0.2)
    b = math.pi - math.asin(0.6)
    c = 2 * math.pi - math.asin(0.6)
    expect = np.select([t < a, t < math.pi / 2, t < b, t < 3 * math.pi / 2, t < c],
                       [0.0, u - h, 0.8, u + h, -0.8], u - h)
    # the held value is the output at the last major step: the peak is missed by at most
    # max_step²/8·max|u''|
    np.testing.assert_allclose(y, expect, atol=0.01 ** 2 / 8 + 1e-12)
    # engaging (from the band's either side) is located; releasing takes the next step,
    # so the held value (short of the peak by the bound above) moves b and c by at most
    # that over |u'| = cos(asin 0.6) = 0.8 there
    np.testing.assert_allclose(event_times(r), [a, b, c], atol=0.01 ** 2 / 8 / 0.8 + 1e-8)
    with pytest.raises(ParameterError, match=r"Backlash: parameter 'width' must be >= 0"):
        blocks.Backlash(width=-1.0)


def test_quantizer_rounds_half_away_from_zero():
    values = [-0.76, -0.25, -0.24, 0.0, 0.24, 0.25, 0.74, 1.3]
    r = run({"c": blocks.Constant(values), "q": blocks.Quantizer(0.5)}, [("c", "q")], 1.0,
            solver="rk4", dt=0.5)
    np.testing.assert_array_equal(r["q.out"][-1], [-1.0, -0.5, 0.0, 0.0, 0.0, 0.5, 0.5, 1.5])
    r = run({"c": blocks.Constant(-0.25), "q": blocks.Quantizer(0.5)}, [("c", "q")], 1.0,
            solver="rk4", dt=0.5)
    assert r["q.out"][-1] == -0.5


def test_coulomb_viscous_friction():
    # refine=1: rows at the major steps, where the sign mode is decided
    r = sine_into(blocks.CoulombViscousFriction(offset=0.3, gain=2.0), amplitude=1.0, refine=1)
    u = np.sin(r.t)
    keep = away_from(r.t, [math.pi])
    np.testing.assert_allclose(r["b.out"][keep], (np.sign(u) * (0.3 + 2.0 * np.abs(u)))[keep],
                               atol=1e-15)
    np.testing.assert_allclose(event_times(r), [math.pi], atol=1e-8)


@pytest.mark.parametrize("direction, at", [("rising", [math.pi / 6]),
                                           ("falling", [5 * math.pi / 6]),
                                           ("either", [math.pi / 6, 5 * math.pi / 6])])
def test_hit_crossing_marks_the_instant(direction, at):
    r = sine_into(blocks.HitCrossing(offset=1.0, direction=direction), t_final=4.0)
    np.testing.assert_allclose(event_times(r), at, atol=1e-8)
    ones = r.t[r["b.out"] == 1.0]
    np.testing.assert_allclose(ones, at, atol=1e-8)
    assert np.all(r["i.out"] == 0.0)      # a pulse of zero width


def test_hit_crossing_of_a_signal_that_jumps_at_a_sample_hit():
    # a held step crosses 0.5 at the hit t = 2 s: seen against the last major step
    r = run({"s": blocks.Step(1.2), "z": blocks.ZeroOrderHold(1.0),
             "h": blocks.HitCrossing(0.5, "rising"), "i": blocks.Integrator()},
            [("s", "z"), ("z", "h"), ("h", "i")], 3.0, solver="rk45")
    ones = r.t[r["h.out"] == 1.0]
    assert len(ones) == 1 and abs(ones[0] - 2.0) < 1e-9


def test_quantizer_jumps_at_the_half_way_points():
    # Quantizer(0.5) of t: level 0.5·k from t = 0.5·(k − 1/2) on, each jump located (0.25,
    # 0.75, ...); the staircase's integral over [0, 2]: 0.5·(0.5 + 1 + 1.5) + 0.25·2 = 2,
    # exact under rk4 only if the level is held through the steps that contain a jump
    r = run({"c": blocks.Clock(), "q": blocks.Quantizer(0.5), "i": blocks.Integrator()},
            [("c", "q"), ("q", "i")], 2.0, solver="rk4", dt=0.1)
    np.testing.assert_allclose(event_times(r), [0.25, 0.75, 1.25, 1.75], atol=1e-9)
    assert r.final("i.out") == pytest.approx(0.5 * (0.5 + 1.0 + 1.5) + 0.25 * 2.0, abs=1e-12)
    right = ~r.left_rows
    np.testing.assert_array_equal(r["q.out"][right],
                                  0.5 * np.floor(r.t[right] / 0.5 + 0.5 + 1e-9))
