"""The discontinuities' kernels (block contract point 11) compiled by numba give the
values of the same functions run as plain Python (the normal mode), branch by branch:
below, inside and above each band, both modes of a relay, held and unset modes.
Each expected value is the Python call; the spot values beside them are the blocks'
definitions (Simulink's Discontinuities library). Scalar signals in the fast tier; array
signals compile numpy's broadcasting np.where, seconds each, so they are in the slow tier."""

import numpy as np
import pytest

from blocks import (Backlash, CoulombViscousFriction, DeadZone, HitCrossing, Quantizer,
                    RateLimiter, Relay, Saturation, Switch)
from blocks._util import UNSET
from tests.kernel_check import assert_compiled_equals_python as check

A = np.array


def test_saturation_below_inside_above_and_held():
    sat = Saturation(upper=0.5, lower=-0.5)
    for v, level in ((-2.0, -1.0), (0.1, 0.0), (2.0, 1.0)):
        assert check(sat, "modes", 0.0, (v,), None, None, UNSET) == level
        assert check(sat, "outputs", 0.0, (v,), None, None, UNSET) == min(max(v, -0.5), 0.5)
    # a held mode wins over the input's region within a step
    assert check(sat, "outputs", 0.0, (0.7,), None, None, 0.0) == 0.7
    assert check(sat, "zero_crossings", 0.0, (0.7,), None, None, 1.0) == pytest.approx(
        (0.2, 1.2))


@pytest.mark.slow
def test_saturation_arrays():
    sat = Saturation(upper=0.5, lower=-0.5)
    # a vector input against scalar limits, one element unset
    v, m = A([-2.0, 0.1, 2.0]), A([-1.0, UNSET, 1.0])
    np.testing.assert_array_equal(check(sat, "outputs", 0.0, (v,), None, None, m),
                                  [-0.5, 0.1, 0.5])
    check(sat, "modes", 0.0, (v,), None, None, m)
    check(sat, "zero_crossings", 0.0, (v,), None, None, m)
    # a scalar input against vector limits (the modes have the limits' shape)
    vec = Saturation(upper=[0.5, 1.0], lower=[-0.5, 0.0])
    np.testing.assert_array_equal(
        check(vec, "outputs", 0.0, (0.7,), None, None, A([UNSET, UNSET])), [0.5, 0.7])
    check(vec, "zero_crossings", 0.0, (0.7,), None, None, A([1.0, 0.0]))


def test_dead_zone_below_inside_above():
    dz = DeadZone(start=-0.5, end=0.5)
    for v, out in ((-2.0, -1.5), (0.1, 0.0), (2.0, 1.5)):
        assert check(dz, "outputs", 0.0, (v,), None, None, UNSET) == out
        check(dz, "modes", 0.0, (v,), None, None, UNSET)
    check(dz, "zero_crossings", 0.0, (0.2,), None, None, 0.0)


@pytest.mark.slow
def test_dead_zone_arrays():
    dz = DeadZone(start=-0.5, end=0.5)
    v, m = A([-2.0, 0.1, 2.0]), A([UNSET, 0.0, 1.0])
    np.testing.assert_array_equal(check(dz, "outputs", 0.0, (v,), None, None, m),
                                  [-1.5, 0.0, 1.5])
    check(dz, "zero_crossings", 0.0, (v,), None, None, m)


def test_rate_limiter_first_output_then_both_limits():
    rl = RateLimiter(rising=1.0, falling=-2.0)
    fresh = A([0.0, 0.0, 0.0])
    assert check(rl, "outputs", 0.5, (3.0,), None, fresh) == 3.0     # the first is the input
    started = A([1.0, 0.0, 1.0])        # y = 1 at t = 0
    assert check(rl, "outputs", 0.5, (3.0,), None, started) == 1.5   # 1 + 1·0.5
    assert check(rl, "outputs", 0.5, (-3.0,), None, started) == 0.0  # 1 − 2·0.5
    np.testing.assert_array_equal(check(rl, "update", 0.5, (3.0,), None, started),
                                  [1.0, 0.5, 1.5])


@pytest.mark.slow
def test_rate_limiter_arrays():
    rl = RateLimiter(rising=1.0, falling=-2.0)
    vec = A([1.0, 0.0, 1.0, -1.0])
    np.testing.assert_array_equal(
        check(rl, "outputs", 0.5, (A([3.0, -0.8]),), None, vec), [1.5, -0.8])
    check(rl, "update", 0.5, (A([3.0, -0.8]),), None, vec)


@pytest.mark.parametrize("criterion", ["u2 >= threshold", "u2 > threshold", "u2 ~= 0"])
def test_switch_each_criterion_at_and_off_the_threshold(criterion):
    sw = Switch(threshold=1.0, criterion=criterion)
    for c in (1.0, 2.0, 0.0):
        passes = {"u2 >= threshold": c >= 1.0, "u2 > threshold": c > 1.0,
                  "u2 ~= 0": c != 0.0}[criterion]
        assert check(sw, "modes", 0.0, (5.0, c, 7.0), None, None, UNSET) == float(passes)
        assert check(sw, "outputs", 0.0, (5.0, c, 7.0), None, None, UNSET) == (
            5.0 if passes else 7.0)
    check(sw, "zero_crossings", 0.0, (5.0, 2.0, 7.0), None, None, 1.0)


def test_switch_held_mode():
    sw = Switch(threshold=0.0)
    assert check(sw, "outputs", 0.0, (5.0, -1.0, 7.0), None, None, 1.0) == 5.0   # held on


@pytest.mark.slow
def test_switch_arrays():
    sw = Switch(threshold=0.0)
    c = A([-1.0, 1.0])
    np.testing.assert_array_equal(
        check(sw, "outputs", 0.0, (A([1.0, 2.0]), c, A([3.0, 4.0])), None, None,
              A([UNSET, 0.0])), [3.0, 4.0])
    check(sw, "modes", 0.0, (A([1.0, 2.0]), c, A([3.0, 4.0])), None, None, A([0.0, 0.0]))
    check(sw, "zero_crossings", 0.0, (A([1.0, 2.0]), c, A([3.0, 4.0])), None, None,
          A([0.0, 0.0]))
    # a vector data input with a scalar control: the output has the data's shape
    np.testing.assert_array_equal(
        check(sw, "outputs", 0.0, (A([1.0, 2.0]), 1.0, 9.0), None, None, 1.0), [1.0, 2.0])


def test_relay_switches_on_and_off_with_hysteresis():
    relay = Relay(on_point=0.5, off_point=-0.5, on_value=2.0, off_value=-1.0)
    # unset: on iff in >= on_point; off stays off inside the band, on stays on
    assert check(relay, "modes", 0.0, (0.6,), None, None, UNSET) == 1.0
    assert check(relay, "modes", 0.0, (0.0,), None, None, 0.0) == 0.0
    assert check(relay, "modes", 0.0, (0.0,), None, None, 1.0) == 1.0
    assert check(relay, "modes", 0.0, (-0.6,), None, None, 1.0) == 0.0
    assert check(relay, "outputs", 0.0, (0.0,), None, None, 1.0) == 2.0
    assert check(relay, "outputs", 0.0, (0.0,), None, None, UNSET) == -1.0
    assert check(relay, "zero_crossings", 0.0, (0.2,), None, None, 1.0) == (-0.7,)
    assert check(relay, "zero_crossings", 0.0, (0.2,), None, None, 0.0) == (-0.3,)


@pytest.mark.slow
def test_relay_arrays():
    relay = Relay(on_point=0.5, off_point=-0.5, on_value=2.0, off_value=-1.0)
    v, m = A([0.6, 0.0, -0.6]), A([UNSET, 1.0, 1.0])
    np.testing.assert_array_equal(check(relay, "modes", 0.0, (v,), None, None, m),
                                  [1.0, 1.0, 0.0])
    np.testing.assert_array_equal(check(relay, "outputs", 0.0, (v,), None, None, m),
                                  [2.0, 2.0, -1.0])   # one unset: all decided afresh
    check(relay, "outputs", 0.0, (v,), None, None, A([0.0, 1.0, 0.0]))
    check(relay, "zero_crossings", 0.0, (v,), None, None, A([0.0, 1.0, 0.0]))


def test_backlash_engaged_both_ways_and_released():
    bl = Backlash(width=1.0)
    for v, out in ((2.0, 1.5), (0.2, 0.0), (-2.0, -1.5)):     # held output 0, half-width 0.5
        assert check(bl, "outputs", 0.0, (v,), None, 0.0, UNSET) == out
        assert check(bl, "update", 0.0, (v,), None, 0.0, UNSET) == out
        check(bl, "modes", 0.0, (v,), None, 0.0, UNSET)
    check(bl, "zero_crossings", 0.0, (0.2,), None, 0.0, 0.0)


@pytest.mark.slow
def test_backlash_arrays():
    vec = Backlash(width=1.0, initial_output=[0.0, 0.0])
    v, d, m = A([2.0, 0.2]), A([0.0, 0.0]), A([UNSET, 0.0])
    np.testing.assert_array_equal(check(vec, "outputs", 0.0, (v,), None, d, m), [1.5, 0.0])
    check(vec, "modes", 0.0, (v,), None, d, m)
    check(vec, "zero_crossings", 0.0, (0.2,), None, d, m)   # a scalar input, vector state


def test_quantizer_rounds_half_away_from_zero():
    q = Quantizer(interval=0.5)
    for v, level in ((0.26, 1.0), (-0.25, -1.0), (0.1, 0.0)):
        assert check(q, "modes", 0.0, (v,), None, None, UNSET) == level
        assert check(q, "outputs", 0.0, (v,), None, None, UNSET) == 0.5 * level
    check(q, "zero_crossings", 0.0, (0.3,), None, None, 1.0)


@pytest.mark.slow
def test_quantizer_arrays():
    q = Quantizer(interval=0.5)
    v, m = A([0.26, -0.25, 0.1]), A([UNSET, -1.0, 0.0])
    np.testing.assert_array_equal(check(q, "outputs", 0.0, (v,), None, None, m),
                                  [0.5, -0.5, 0.0])
    check(q, "modes", 0.0, (v,), None, None, m)
    check(q, "zero_crossings", 0.0, (v,), None, None, m)


def test_coulomb_viscous_friction_each_sign():
    f = CoulombViscousFriction(offset=1.0, gain=2.0)
    for v, out in ((3.0, 7.0), (0.0, 0.0), (-3.0, -7.0)):
        assert check(f, "outputs", 0.0, (v,), None, None, UNSET) == out
        check(f, "modes", 0.0, (v,), None, None, UNSET)
    check(f, "zero_crossings", 0.0, (-3.0,), None, None, -1.0)


@pytest.mark.slow
def test_coulomb_viscous_friction_arrays():
    f = CoulombViscousFriction(offset=1.0, gain=2.0)
    v, m = A([3.0, -3.0]), A([UNSET, -1.0])
    np.testing.assert_array_equal(check(f, "outputs", 0.0, (v,), None, None, m), [7.0, -7.0])
    check(f, "modes", 0.0, (v,), None, None, m)
    check(f, "zero_crossings", 0.0, (v,), None, None, m)
    # vector coefficients with a scalar velocity
    vec = CoulombViscousFriction(offset=[1.0, 2.0], gain=[0.0, 1.0])
    np.testing.assert_array_equal(check(vec, "outputs", 0.0, (1.0,), None, None, UNSET),
                                  [1.0, 3.0])


@pytest.mark.parametrize("direction", ["rising", "falling", "either"])
def test_hit_crossing_update_sees_a_jump_in_its_direction(direction):
    hit = HitCrossing(offset=1.0, direction=direction)
    d = A([0.0, -0.5, UNSET])        # flag, last input − offset, pending
    new = check(hit, "update", 2.0, (3.0,), None, d)
    assert new[2] == (2.0 if direction != "falling" else UNSET)   # rose from −0.5 to +2
    assert check(hit, "outputs", 2.0, (3.0,), None, A([1.0, 0.0, UNSET])) == 1.0
    check(hit, "zero_crossings", 2.0, (3.0,), None, A([0.0, 0.5, 1.0]))


@pytest.mark.slow
def test_hit_crossing_arrays():
    hit = HitCrossing(offset=1.0, direction="rising")
    d2 = A([[0.0, 0.5, UNSET], [1.0, -0.5, UNSET]])
    check(hit, "update", 2.0, (A([0.0, 3.0]),), None, d2)
    check(hit, "outputs", 2.0, (A([0.0, 3.0]),), None, d2)
    check(hit, "zero_crossings", 2.0, (A([0.0, 3.0]),), None, d2)
