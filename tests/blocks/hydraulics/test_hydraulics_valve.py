"""ServoValve: orifice flows, sizing conventions, spool dynamics, feedthrough, parameter errors."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from hyd_parts import KV, LPM, PR, PS, hat_cylinder, hat_valve, wire_actuator

import blocks
from blocks.hydraulics import ServoValve, signed_sqrt_slope
from blocksim import Diagram, ParameterError, simulate
from blocksim.testing import BlockHarness

PCR = 2e4


def sg(dp, pcr=PCR):
    # regularised signed root of HAT_MODEL.md: Δp/(Δp² + p_cr²)^¼
    return dp / (dp * dp + pcr * pcr) ** 0.25


def outputs(valve, u, p1, p2):
    """(Q1, Q2, Qs, Qr) in m³/s at spool position u (the state) and port pressures (Pa)."""
    out = BlockHarness(valve, {"p1": p1, "p2": p2}).outputs(x=u)
    return out["Q1"], out["Q2"], out["Qs"], out["Qr"]


# (spool u, p1, p2) — both directions, loaded and unloaded chambers
POINTS = [(0.5, 5e6, 3e6), (1.0, 12.8e6, 8.1e6), (0.05, 1e6, 19e6),
          (-0.5, 5e6, 3e6), (-1.0, 12.8e6, 8.1e6), (-0.2, 20e6, 0.3e6)]


@pytest.mark.parametrize("u, p1, p2", POINTS)
def test_flows_follow_the_four_way_orifice_equations(u, p1, p2):
    # HAT_MODEL.md: u ≥ 0: Q1 = K_v·u·sg(Ps − p1), Q2 = −K_v·u·sg(p2 − Pr);
    #               u < 0: Q1 = −K_v·|u|·sg(p1 − Pr), Q2 = K_v·|u|·sg(Ps − p2)
    q1, q2, qs, qr = outputs(hat_valve(), u, p1, p2)
    if u >= 0:
        e1, e2 = KV * u * sg(PS - p1), -KV * u * sg(p2 - PR)
        es, er = e1, -e2
    else:
        e1, e2 = -KV * -u * sg(p1 - PR), KV * -u * sg(PS - p2)
        es, er = e2, -e1
    assert (q1, q2, qs, qr) == pytest.approx((e1, e2, es, er), rel=1e-12)
    # far from Δp = 0 the regularisation is invisible: plain √ to 1e-5
    plain = KV * u * math.sqrt(PS - p1) if u >= 0 else -KV * -u * math.sqrt(p1 - PR)
    assert q1 == pytest.approx(plain, rel=1e-5)


def test_rated_flow_at_rated_drop_and_datasheet_convention():
    # K_v = Q_N/√(Δp_N/2) ≈ 3.4e-7 m³/(s·Pa^½) for 38 L/min at 70 bar (HAT_MODEL.md)
    valve = hat_valve()
    assert valve.flow_gain == pytest.approx(3.385e-7, rel=1e-3)
    # fully open, no load, Ps − Pr = 70 bar: each edge drops 35 bar and passes Q_N, less
    # the regularisation's factor (1 + (p_cr/Δp)²)^(−¼) ≈ 1 − 8e-6
    v = ServoValve(supply_pressure=7e6, return_pressure=0.0)
    q1, q2, _, _ = outputs(v, 1.0, 3.5e6, 3.5e6)
    expected = 38 * LPM * (1 + (PCR / 3.5e6) ** 2) ** -0.25
    assert q1 == pytest.approx(expected, rel=1e-12) and q2 == pytest.approx(-expected, rel=1e-12)
    assert q1 == pytest.approx(38 * LPM, rel=1e-5)


def test_orifice_sizing_matches_cd_w_xmax():
    # K_v = Cd·w·x_max·√(2/ρ)  (Merritt's orifice equation)
    v = ServoValve(sizing="orifice", discharge_coefficient=0.61, area_gradient=0.02,
                   max_opening=5e-4, density=850.0)
    assert v.flow_gain == pytest.approx(0.61 * 0.02 * 5e-4 * math.sqrt(2 / 850), rel=1e-12)


def test_zero_flow_at_null_without_leakage_and_leak_flow_with_it():
    q = outputs(hat_valve(), 0.0, 12e6, 3e6)
    assert q == (0.0, 0.0, 0.0, 0.0)
    # laminar edge leakage C·Δp on all four edges at null
    c = 1e-12
    q1, q2, qs, qr = outputs(hat_valve(leakage=c), 0.0, 12e6, 3e6)
    assert q1 == pytest.approx(c * ((PS - 12e6) - (12e6 - PR)), rel=1e-12)
    assert q2 == pytest.approx(c * ((PS - 3e6) - (3e6 - PR)), rel=1e-12)
    assert qs == pytest.approx(c * ((PS - 12e6) + (PS - 3e6)), rel=1e-12)


def test_underlap_opens_both_edges_at_null():
    # underlap λ: at u = 0 the P→A and A→T edges are both open by λ
    lam = 0.02
    q1, _, qs, _ = outputs(hat_valve(underlap=lam), 0.0, 5e6, 5e6)
    assert q1 == pytest.approx(KV * lam * (sg(PS - 5e6) - sg(5e6 - PR)), rel=1e-12)
    assert qs == pytest.approx(2 * KV * lam * sg(PS - 5e6), rel=1e-12)
    # an overlapped spool passes nothing inside its dead band
    assert outputs(hat_valve(underlap=-0.05), 0.04, 5e6, 5e6)[:2] == (0.0, 0.0)


def test_flow_is_continuous_with_a_finite_slope_at_zero_pressure_drop():
    valve = hat_valve()
    u = 0.3
    h = 1.0   # Pa
    below = outputs(valve, u, PS + h, 5e6)[0]
    at = outputs(valve, u, PS, 5e6)[0]
    above = outputs(valve, u, PS - h, 5e6)[0]
    assert at == 0.0 and below < 0.0 < above
    # central difference against the analytic slope of sg: 1/√p_cr at Δp = 0
    slope = (above - below) / (2 * h)
    assert slope == pytest.approx(KV * u / math.sqrt(PCR), rel=1e-6)
    assert signed_sqrt_slope(0.0, PCR ** 2) == pytest.approx(1 / math.sqrt(PCR), rel=1e-15)
    # d sg/dΔp from the closed form against a finite difference off zero
    for dp in (-3e4, 5e3, 2e5):
        fd = (sg(dp + 1.0) - sg(dp - 1.0)) / 2.0
        assert signed_sqrt_slope(dp, PCR ** 2) == pytest.approx(fd, rel=1e-6)


def _spool_run(valve, current, t_final=0.02):
    d = Diagram("spool")
    d.add("i", blocks.Constant(current))
    d.add("p", blocks.Constant(5e6))
    d.add("valve", valve)
    d.connect("i", "valve.i")
    d.connect("p", "valve.p1", "valve.p2")
    return simulate(d, t_final=t_final, solver="rk45", rtol=1e-9, atol=1e-12,
                    output_times=np.linspace(0, t_final, 41))


def test_first_order_spool_step_response_and_saturation():
    # τ·u̇ = i/i_rated − u from 0: u = (i/i_rated)·(1 − e^(−t/τ))
    r = _spool_run(hat_valve(), 0.006)
    assert r["valve.spool"] == pytest.approx(0.4 * (1 - np.exp(-r.t / 3e-3)), abs=1e-8)
    # 30 mA is twice rated: the command saturates at 1
    r = _spool_run(hat_valve(), 0.030)
    assert r["valve.spool"] == pytest.approx(1 - np.exp(-r.t / 3e-3), abs=1e-8)


def test_second_order_spool_step_response():
    # ü = ωn²(c − u) − 2ζωn·u̇, underdamped step response:
    # u = c·(1 − e^(−ζωn·t)·(cos ωd·t + ζ/√(1−ζ²)·sin ωd·t)), ωd = ωn√(1−ζ²)
    wn, z, c = 2 * math.pi * 120, 0.3, 0.5
    valve = hat_valve(spool_dynamics="second_order", natural_frequency=wn, damping=z)
    r = _spool_run(valve, c * 0.015, t_final=0.01)
    wd = wn * math.sqrt(1 - z * z)
    expected = c * (1 - np.exp(-z * wn * r.t) * (np.cos(wd * r.t) + z / math.sqrt(1 - z * z)
                                                  * np.sin(wd * r.t)))
    # the overshoot (1 + e^(−πζ/√(1−ζ²)))·c stays below 1, so the clip never acts
    assert r["valve.spool"] == pytest.approx(expected, abs=1e-7)


@pytest.mark.parametrize("c", [1.0, 0.9])
def test_second_order_spool_stops_at_its_end_stop(c):
    # The free step response above reaches u = 1 first at ωd·t1 = π − acos ζ when the
    # command is saturated (c = 1; with c = 0.9 at the root of u(t) = 1). There the spool
    # stops (inelastic: u̇ = 0). With c = 1 it then stays at exactly 1 (ü = ωn²(c − u) = 0);
    # with c = 0.9 the command pulls it back inside. The state never passes the stop.
    wn, z = 2 * math.pi * 120, 0.3
    wd = wn * math.sqrt(1 - z * z)
    valve = hat_valve(spool_dynamics="second_order", natural_frequency=wn, damping=z)
    r = _spool_run(valve, c * 0.015, t_final=0.01)
    pos, vel = r.state("valve[0]"), r.state("valve[1]")
    assert pos.max() <= 1.0
    free = lambda t: c * (1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z)
                                                      * np.sin(wd * t)))
    if c == 1.0:
        t1 = (math.pi - math.acos(z)) / wd
    else:
        t1 = brentq(lambda t: free(t) - 1.0, 1e-4, math.pi / wd)   # before the peak
    assert r.stats["events"] == 1
    assert r.stats["event_times"][0] == pytest.approx(t1, rel=1e-9)
    before, after = r.t < t1, r.t > t1
    assert pos[before] == pytest.approx(free(r.t[before]), abs=1e-7)
    if c == 1.0:
        assert np.all(pos[after] == 1.0) and np.all(vel[after] == 0.0)
    else:
        assert pos[-1] < 1.0 and vel[after][0] < 0.0


def test_feedthrough_flags_make_no_false_algebraic_loop():
    # pressure feedback controller: i = k·(p1 − p2) reads the cylinder's states, the
    # valve reads i only through its spool state: a loop with state, no algebraic loop
    from hyd_parts import mass
    d = Diagram("pressure_feedback")
    d.add("valve", hat_valve())
    d.add("cyl", hat_cylinder(p1_0=5e6, p2_0=5e6))
    d.add("load", mass(50.0, x0=0.1))
    d.add("dp", blocks.Sum("+-"))
    d.add("k", blocks.Gain(-1e-9))
    wire_actuator(d)
    d.connect("cyl.p1", "dp.in1")
    d.connect("cyl.p2", "dp.in2")
    d.connect("dp", "k")
    d.connect("k", "valve.i")
    model = d.compile()     # raises AlgebraicLoopError if a flag were wrong
    ports = {p.name: p.feedthrough for p in model.blocks[0].block.output_ports}
    assert ports == {"Q1": ["p1", "p2"], "Q2": ["p1", "p2"], "Qs": ["p1", "p2"],
                     "Qr": ["p1", "p2"], "spool": False}


def test_pressure_inputs_take_the_supply_from_a_pressure_source():
    from blocks.hydraulics import PressureSource
    d = Diagram("supply")
    d.add("ps", PressureSource(14e6))
    d.add("pr", PressureSource(0.0))
    d.add("i", blocks.Constant(0.015))
    d.add("p", blocks.Constant(4e6))
    d.add("valve", hat_valve(pressure_inputs=True, spool_0=1.0))
    d.connect("ps", "valve.ps")
    d.connect("pr", "valve.pr")
    d.connect("i", "valve.i")
    d.connect("p", "valve.p1", "valve.p2")
    r = simulate(d, t_final=1e-3, solver="rk4", dt=1e-4)
    assert r["valve.Q1"][-1] == pytest.approx(KV * sg(14e6 - 4e6), rel=1e-12)
    assert r["valve.Q2"][-1] == pytest.approx(-KV * sg(4e6 - 0.0), rel=1e-12)


def test_bad_parameters_name_the_block_and_parameter():
    with pytest.raises(ParameterError, match=r"^ServoValve: parameter 'area_gradient' must be > 0 "
                                             r"with sizing 'orifice', got 0.0$"):
        ServoValve(sizing="orifice", max_opening=1e-3)
    with pytest.raises(ParameterError, match=r"^ServoValve: parameter 'supply_pressure' must "
                                             r"exceed return_pressure \(2e\+06 Pa\), got 1e\+06 Pa$"):
        ServoValve(supply_pressure=1e6, return_pressure=2e6)
    with pytest.raises(ParameterError, match=r"^ServoValve: parameter 'rated_current' must be > 0"):
        ServoValve(rated_current=0.0)
    with pytest.raises(ParameterError, match=r"ServoValve: parameter 'spool_dynamics' expected one "
                                             r"of 'first_order', 'second_order', got 'third'"):
        ServoValve(spool_dynamics="third")
