"""ServoValve: a four-way flow-control servo valve (Merritt ch. 5; Moog catalogue sizing)."""

from __future__ import annotations

import math

from blocksim import Block, Flag, Kernel, Number, Param, Text
from blocks._jit import jitable

from .orifice import signed_sqrt

LPM = 1e-3 / 60.0   # one litre per minute in m³/s


# ---- the kernels (block contract point 11) ---------------------------------------------
@jitable
def valve_flows(u, p1, p2, ps, pr, kv, c2, lap, cl):
    """(Q1, Q2, Qs, Qr) in m³/s at normalised spool position u (clipped to ±1), port
    pressures p1, p2, supply ps and return pr (Pa); flow gain kv (m³/(s·Pa^½)), p_cr²
    c2 (Pa²), underlap lap (1) and edge leakage cl (m³/(s·Pa))."""
    u = clip_unit(u)
    a = u + lap            # P→A and B→T openings
    b = lap - u            # P→B and A→T openings
    q_pa = q_bt = q_pb = q_at = 0.0
    if a > 0.0:
        q_pa = kv * a * signed_sqrt(ps - p1, c2)
        q_bt = kv * a * signed_sqrt(p2 - pr, c2)
    if b > 0.0:
        q_pb = kv * b * signed_sqrt(ps - p2, c2)
        q_at = kv * b * signed_sqrt(p1 - pr, c2)
    if cl != 0.0:
        q_pa += cl * (ps - p1)
        q_at += cl * (p1 - pr)
        q_pb += cl * (ps - p2)
        q_bt += cl * (p2 - pr)
    return q_pa - q_at, q_pb - q_bt, q_pa + q_pb, q_at + q_bt


@jitable
def clip_unit(u):
    """u clipped to [−1, 1]."""
    return -1.0 if u < -1.0 else (1.0 if u > 1.0 else u)


def flows_first(t, u, x, d, kv, c2, lap, cl, ps, pr):
    return valve_flows(x, u[1], u[2], ps, pr, kv, c2, lap, cl)


def flows_second(t, u, x, d, kv, c2, lap, cl, ps, pr):
    return valve_flows(float(x[0]), u[1], u[2], ps, pr, kv, c2, lap, cl)


def flows_first_inputs(t, u, x, d, kv, c2, lap, cl):
    return valve_flows(x, u[1], u[2], u[3], u[4], kv, c2, lap, cl)


def flows_second_inputs(t, u, x, d, kv, c2, lap, cl):
    return valve_flows(float(x[0]), u[1], u[2], u[3], u[4], kv, c2, lap, cl)


def spool_first(t, u, x, d):
    return clip_unit(x)


def spool_second(t, u, x, d):
    return clip_unit(float(x[0]))


def spool_rate_first(t, u, x, d, inv_ir, inv_tau):
    """τ·u̇ = c − u, c the saturated command i/i_rated."""
    return (clip_unit(u[0] * inv_ir) - x) * inv_tau


def spool_rate_second(t, u, x, d, inv_ir, wn2, two_zw):
    """ü = ωn²(c − u) − 2ζωn·u̇."""
    pos, vel = float(x[0]), float(x[1])
    return (vel, wn2 * (clip_unit(u[0] * inv_ir) - pos) - two_zw * vel)


def end_stop_crossings(t, u, x, d):
    """The spool reaching u = +1 (rising) or −1 (falling)."""
    pos = float(x[0])
    return pos - 1.0, pos + 1.0


class ServoValve(Block):
    """Four-way servo valve: coil current and port pressures in, port flows out.

    Spool: u = x_v/x_max follows the saturated command c = clip(i/i_rated, −1, 1) with
    first-order (τ·u̇ = c − u, which never leaves [−1, 1]) or second-order
    (ü = ωn²(c − u) − 2ζωn·u̇) dynamics; a second-order spool that overshoots onto
    its end stop u = ±1 stops there (a zero crossing, an inelastic impact: u̇ = 0)
    and leaves it when the command pulls it back. Four metering edges P→A, A→T, P→B,
    B→T with normalised openings max(0, ±u + underlap) pass q = K_v·a·sg(Δp) + C_leak·Δp
    each, sg the regularised √ (orifice.py). Q1 = q_PA − q_AT and Q2 = q_PB − q_BT flow into
    actuator ports A and B; Qs = q_PA + q_PB is drawn from supply, Qr = q_AT + q_BT
    returned. For a critically centred valve (underlap 0, no leakage) and u ≥ 0:
    Q1 = K_v·u·sg(Ps − p1), Q2 = −K_v·u·sg(p2 − Pr).

    Sizing: 'rated' takes a datasheet's rated flow Q_N at the rated valve pressure drop
    Δp_N (split over two metering edges, Moog's convention): K_v = Q_N/√(Δp_N/2), so a
    fully open valve passes Q_N when each edge drops Δp_N/2. 'orifice' takes
    K_v = Cd·w·x_max·√(2/ρ). Either way the coil's rated current i_rated opens it fully.

    Feedthrough: Q1, Q2, Qs, Qr read p1, p2 (and ps, pr) at the same instant; the coil
    current only moves the spool state, so no output reads `i` directly.
    """

    sizing = Param(Text(("rated", "orifice")), "rated",
                   "how K_v is given: 'rated' (rated_flow at rated_pressure_drop) or "
                   "'orifice' (discharge_coefficient, area_gradient, max_opening, density)")
    rated_flow = Param(Number(min=0, min_exclusive=True), 38 * LPM,
                       "rated flow at rated_pressure_drop, fully open (sizing 'rated')",
                       unit="m³/s")
    rated_pressure_drop = Param(Number(min=0, min_exclusive=True), 7e6,
                                "valve pressure drop at rated flow, both edges together "
                                "(sizing 'rated')", unit="Pa")
    discharge_coefficient = Param(Number(min=0, min_exclusive=True), 0.62,
                                  "orifice discharge coefficient Cd (sizing 'orifice')", unit="1")
    area_gradient = Param(Number(min=0), 0.0,
                          "metering-edge width w (area per spool travel, sizing 'orifice')",
                          unit="m")
    max_opening = Param(Number(min=0), 0.0, "spool travel at full opening x_max "
                        "(sizing 'orifice')", unit="m")
    density = Param(Number(min=0, min_exclusive=True), 850.0, "fluid density (sizing 'orifice')",
                    unit="kg/m³")
    rated_current = Param(Number(min=0, min_exclusive=True), 0.015,
                          "coil current that opens the valve fully", unit="A")
    supply_pressure = Param(Number(), 20.7e6, "supply pressure Ps (unless pressure_inputs)",
                            unit="Pa")
    return_pressure = Param(Number(), 0.2e6, "return pressure Pr (unless pressure_inputs)",
                            unit="Pa")
    pressure_inputs = Param(Flag(), False, "take Ps and Pr from inputs 'ps' and 'pr' instead")
    spool_dynamics = Param(Text(("first_order", "second_order")), "first_order",
                           "spool response to the coil current")
    time_constant = Param(Number(min=0, min_exclusive=True), 3e-3,
                          "spool time constant τ (first_order)", unit="s")
    natural_frequency = Param(Number(min=0, min_exclusive=True), 2 * math.pi * 120,
                              "spool natural frequency ωn (second_order)", unit="rad/s")
    damping = Param(Number(min=0), 0.7, "spool damping ratio ζ (second_order)", unit="1")
    underlap = Param(Number(min=-0.5, max=0.5), 0.0,
                     "underlap as a fraction of max opening (negative: overlap)", unit="1")
    leakage = Param(Number(min=0), 0.0, "laminar leakage conductance of each metering edge",
                    unit="m³/(s·Pa)")
    transition_pressure = Param(Number(min=0, min_exclusive=True), 2e4,
                                "laminar-turbulent transition pressure p_cr of sg()", unit="Pa")
    spool_0 = Param(Number(min=-1, max=1), 0.0, "initial normalised spool position", unit="1")

    def check(self):
        if self.sizing == "orifice":
            for name in ("area_gradient", "max_opening"):
                if getattr(self, name) <= 0:
                    self.fail(name, f"must be > 0 with sizing 'orifice', got {getattr(self, name)}")
        if not self.pressure_inputs and self.supply_pressure <= self.return_pressure:
            self.fail("supply_pressure", f"must exceed return_pressure ({self.return_pressure:g} "
                                         f"Pa), got {self.supply_pressure:g} Pa")

    @property
    def flow_gain(self) -> float:
        """K_v in m³/(s·Pa^½): flow of a fully open edge per √Pa of its pressure drop."""
        if self.sizing == "orifice":
            return (self.discharge_coefficient * self.area_gradient * self.max_opening
                    * math.sqrt(2.0 / self.density))
        return self.rated_flow / math.sqrt(self.rated_pressure_drop / 2.0)

    def setup(self):
        self._kv = self.flow_gain
        self._pcr2 = self.transition_pressure ** 2
        self._lap = self.underlap
        self._cl = self.leakage
        self._ps, self._pr = self.supply_pressure, self.return_pressure
        self._inv_ir = 1.0 / self.rated_current
        self._second = self.spool_dynamics == "second_order"
        self._inv_tau = 1.0 / self.time_constant
        self._wn2 = self.natural_frequency ** 2
        self._2zw = 2.0 * self.damping * self.natural_frequency
        self.add_input("i", (), doc="coil current", unit="A")
        self.add_input("p1", (), doc="pressure at port A (actuator chamber 1)", unit="Pa")
        self.add_input("p2", (), doc="pressure at port B (actuator chamber 2)", unit="Pa")
        reads = ["p1", "p2"]
        if self.pressure_inputs:
            self.add_input("ps", (), doc="supply pressure", unit="Pa")
            self.add_input("pr", (), doc="return pressure", unit="Pa")
            reads += ["ps", "pr"]
        for name, doc in (("Q1", "flow into port A"), ("Q2", "flow into port B"),
                          ("Qs", "flow drawn from supply"), ("Qr", "flow returned to tank")):
            self.add_output(name, (), feedthrough=reads, doc=doc, unit="m³/s")
        spool = spool_second if self._second else spool_first
        self.add_output("spool", (), feedthrough=False, calc=Kernel(spool),
                        doc="normalised spool position, saturated at ±1", unit="1")
        orifices = (self._kv, self._pcr2, self._lap, self._cl)
        if self.pressure_inputs:
            flows = flows_second_inputs if self._second else flows_first_inputs
            self.add_kernel("outputs", flows, *orifices)
        else:
            flows = flows_second if self._second else flows_first
            self.add_kernel("outputs", flows, *orifices, self._ps, self._pr)
        if self._second:
            self.add_continuous_state([self.spool_0, 0.0], shape=(2,))
            self.add_zero_crossings(2, ["rising", "falling"])   # the end stops u = ±1
            self.add_kernel("zero_crossings", end_stop_crossings)
            self.add_kernel("derivatives", spool_rate_second, self._inv_ir, self._wn2,
                            self._2zw)
        else:
            self.add_continuous_state(self.spool_0)
            self.add_kernel("derivatives", spool_rate_first, self._inv_ir, self._inv_tau)

    # ---- the orifice equations (also used by hydraulic_equilibrium) ------------------
    def port_flows(self, u, p1, p2, ps=None, pr=None):
        """(Q1, Q2, Qs, Qr) in m³/s at normalised spool position u and pressures in Pa."""
        ps = self._ps if ps is None else ps
        pr = self._pr if pr is None else pr
        return valve_flows(u, p1, p2, ps, pr, self._kv, self._pcr2, self._lap, self._cl)

    def rest_conditions(self, t, u, x, d):
        """For the steady-state solve (blocksim/run/trim.py): which rest state is physical.

        Without edge leakage and underlap a valve at null passes nothing at any port
        pressures, so its rest states are not determined by the flows alone: with a
        cross-port bleed the pair p1 = p2 that balances the load at exact null is one
        (joint 3 of the HAT: 14.58 MPa), the spool slightly open feeding the bleed is
        another. The physical one is the limit of a vanishing edge leak C: at rest the
        leak's net flow 2C·(Ps + Pr − p1 − p2) must vanish with the valve's, so
        p1 + p2 = Ps + Pr (as the orifice flows give whenever the spool is open). A
        valve with leakage or underlap needs no condition: its flows fix it already.
        """
        if self._cl > 0.0 or self._lap > 0.0:
            return ()
        ps, pr = (u[3], u[4]) if self.pressure_inputs else (self._ps, self._pr)
        return ((ps + pr - u[1] - u[2]) / (ps - pr),)

    def event(self, t, u, x, d, fired):
        """The spool hit an end stop: it stops there. It stays while the command is
        saturated that way (then ü = ωn²(c − u) = 0 at rest on the stop, exactly) and
        leaves as soon as |c| < 1 pulls it back, with no further event."""
        return (1.0 if fired[0] else -1.0, 0.0), None
