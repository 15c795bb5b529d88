"""Sample times: exact hits from integer counts, mixed rates, fixed-step rules."""

import numpy as np
import pytest

import blocks
from blocksim import Diagram, SampleTimeError, simulate
from engine_helpers import Counter, first_order_lag_loop


def mixed_rates():
    d = first_order_lag_loop()
    d.add("fast", Counter(sample_time=0.1))
    d.add("slow", Counter(sample_time=0.25))
    return d


@pytest.mark.parametrize("solver,opts", [("rk4", {}), ("rk45", {}), ("bdf", {})])
def test_discrete_blocks_update_at_every_hit_exactly(solver, opts):
    # A counter's output is held from its last hit, where it was computed before that
    # hit's update: on [k·Ts, (k+1)·Ts) it shows the k updates made at 0, ..., (k-1)·Ts,
    # so count(t) = floor(t / Ts) — computed here from integers, as the engine must.
    r = simulate(mixed_rates(), t_final=2.0, solver=solver, **opts)
    for name, ts in (("fast", 0.1), ("slow", 0.25)):
        expected = np.floor(np.round(r.t / ts, 9))
        assert np.array_equal(r[f"{name}.count"], expected), name
        # every hit time is a recorded time point (no hit skipped or blurred)
        hits = np.arange(0, 2.0 + 1e-12, ts)
        assert all(np.min(np.abs(r.t - h)) < 1e-12 for h in hits)
    # the continuous plant beside them is unaffected: y = 1 - exp(-t); under rk4 at the
    # fundamental step h = 0.05 exactly 1 - R(-h)^40, R the RK4 stability polynomial.
    if solver == "rk4":
        h = 0.05
        R = 1 - h + h**2 / 2 - h**3 / 6 + h**4 / 24
        assert abs(r["y.out"][-1] - (1 - R**40)) < 1e-13
    else:
        assert abs(r["y.out"][-1] - (1 - np.exp(-2.0))) < 1e-3


def test_fixed_step_defaults_to_the_fundamental_sample_time():
    # gcd(0.1, 0.25) = 0.05 s
    r = simulate(mixed_rates(), t_final=1.0, solver="rk4")
    assert r.stats["dt"] == pytest.approx(0.05)
    assert len(r.t) == 21


def test_sample_time_not_a_multiple_of_dt_is_refused():
    with pytest.raises(SampleTimeError) as err:
        simulate(mixed_rates(), t_final=1.0, solver="rk4", dt=0.03)
    assert "sample time 0.1 s is not an integer multiple of the fixed step 0.03 s" in str(err.value)


def test_offset_sample_time():
    # Ts = 0.2, offset 0.05: hits at 0.05, 0.25, 0.45, ...
    d = first_order_lag_loop()
    d.add("c", Counter(sample_time=[0.2, 0.05]))
    r = simulate(d, t_final=1.0, solver="rk45")
    i = np.flatnonzero(np.isclose(r.t, 0.45))
    assert len(i) and r["c.count"][i[0]] == 2   # updates at 0.05 and 0.25 show from 0.45
    assert np.min(np.abs(r.t - 0.85)) < 1e-12


def test_constant_blocks_are_computed_once():
    calls = []

    def out(t, u, x, d):
        calls.append(t)
        return 2.0
    d = first_order_lag_loop()
    d.add("k", blocks.SFunction(output=out, inports=0, sample_time=float("inf")))
    simulate(d, t_final=1.0, solver="rk4", dt=0.1)
    assert calls == [0.0]   # once, at initialisation, never again


# ---- event at sample hit (was test_found_event_at_sample_hit.py) ----
# Found by the block-library work: with a fixed-step solver, a zero-crossing event at a
# sample hit drops that hit.
#
# A Step at t = 0.3 s (an event located at the grid point) and a counter sampled every
# 0.1 s: after the event the loop continues with no hits, and the next stop is the next
# grid point, so the discrete blocks never run at t = 0.3 s — a DiscretePID or a
# DiscreteIntegrator then silently loses a sample. Variable-step solvers are not
# affected (the next stop is the pending hit itself).
# Fixed: after an event the loop takes any sample hit that falls on the event's instant.


def counter_and_step(step_time):
    d = Diagram("hits")
    d.add("s", blocks.Step(step_time))
    d.add("i", blocks.Integrator())
    d.add("n", blocks.SFunction(output=lambda t, u, x, d: float(d[0]),
                                update=lambda t, u, x, d: d + 1.0, inports=0, outports=1,
                                d0=[0.0], sample_time=0.1, feedthrough=False))
    d.connect("s", "i")
    return d


@pytest.mark.parametrize("solver, options", [("rk45", {}), ("rk4", {"dt": 0.1})])
def test_counter_off_the_event(solver, options):
    r = simulate(counter_and_step(0.35), t_final=1.0, solver=solver, **options)
    assert r["n.out1"][-1] == 10.0        # updates at 0, 0.1, ..., 0.9 before t = 1


def test_counter_with_an_event_at_a_hit_fixed_step():
    r = simulate(counter_and_step(0.3), t_final=1.0, solver="rk4", dt=0.1)
    assert r["n.out1"][-1] == 10.0


@pytest.mark.parametrize("period", [1e-320, 5e-324, 1e-10])
def test_a_period_below_the_smallest_is_refused_in_one_line(period):
    """Issue 27 item 12: `--sample-time 1e-320` was accepted. Hit times are fractions of
    denominator up to 1e9 (fundamental_step), so a period under 1e-9 s has no step; a
    subnormal one means nothing. Refused where the parameter is read, and by linearize."""
    from blocksim import BlocksimError, ParameterError, linearize
    message = f"period {period:g} s is below the smallest period, 1e-09 s"
    with pytest.raises(ParameterError) as info:
        blocks.ZeroOrderHold(sample_time=period)
    assert str(info.value) == f"ZeroOrderHold: parameter 'sample_time' {message}"
    d = Diagram("lag")
    d.add("u", blocks.Constant(value=1.0))
    d.add("g", blocks.Gain(gain=2.0))
    d.connect("u.out", "g.in")
    with pytest.raises(BlocksimError) as info:
        linearize(d, ["g.in"], ["g.out"], sample_time=period)
    assert str(info.value) == f"linearize: sample_time: {message}"
    assert "\n" not in str(info.value)


def test_the_smallest_period_is_accepted():
    assert blocks.ZeroOrderHold(sample_time=1e-9).sample_time.period == 1e-9
