"""CylinderLinkage ("theta to L"): a linear cylinder pinned across a revolute joint."""

from __future__ import annotations

import math

from blocksim import Block, Kernel, Number, Param


# ---- the kernels (block contract point 11) ---------------------------------------------
def linkage_motion(t, u, x, d, aa_bb, two_ab, ab, p0, lr):
    """(L, x, v): pin-to-pin length and extension (m), extension rate (m/s); aa_bb = a² + b²,
    two_ab = 2ab, ab (m²), p0 = φ0 (rad), lr the retracted length (m)."""
    phi = u[0] + p0
    length = math.sqrt(aa_bb - two_ab * math.cos(phi))
    return length, length - lr, ab * math.sin(phi) / length * u[1]


def linkage_torque(t, u, x, d, aa_bb, two_ab, ab, p0, lr):
    """τ = F·dL/dθ (N·m)."""
    phi = u[0] + p0
    return u[2] * ab * math.sin(phi) / math.sqrt(aa_bb - two_ab * math.cos(phi))


class CylinderLinkage(Block):
    """Joint angle and rate to cylinder length, extension and speed; cylinder force to torque.

    The cylinder's pins sit at distances a and b from the joint axis; the angle between
    the two pin radii is φ = θ + φ0. By the law of cosines and virtual work:

        L = √(a² + b² − 2ab·cos φ)     dL/dθ = ab·sin φ / L
        x = L − L_retracted            v = (dL/dθ)·θ̇          τ = F·dL/dθ

    so F·L̇ = τ·θ̇. Construction fails if a toggle point (sin φ = 0, where dL/dθ = 0 and
    the cylinder cannot move the joint) or an extension outside [0, stroke] lies within
    [theta_min, theta_max]. Feedthrough: length and x read theta; v reads theta and
    theta_dot; torque reads theta and force.
    """

    # the HAT joint-2 linkage (HAT_MODEL.md), for the block reference
    example = {"pin_radius_a": 0.2, "pin_radius_b": 0.6, "phi_offset": 0.495,
               "retracted_length": 0.455, "stroke": 0.32, "theta_min": 0.5, "theta_max": 1.65}

    pin_radius_a = Param(Number(min=0, min_exclusive=True), doc="distance a of one cylinder pin "
                         "from the joint axis", unit="m")
    pin_radius_b = Param(Number(min=0, min_exclusive=True), doc="distance b of the other pin "
                         "from the joint axis", unit="m")
    phi_offset = Param(Number(), doc="φ0: angle between the pin radii at θ = 0", unit="rad")
    retracted_length = Param(Number(min=0, min_exclusive=True),
                             doc="pin-to-pin length of the fully retracted cylinder", unit="m")
    stroke = Param(Number(min=0, min_exclusive=True), doc="cylinder stroke", unit="m")
    theta_min = Param(Number(), doc="lowest joint angle the linkage must reach", unit="rad")
    theta_max = Param(Number(), doc="highest joint angle the linkage must reach", unit="rad")

    def check(self):
        lo, hi = self.theta_min, self.theta_max
        if hi <= lo:
            self.fail("theta_max", f"must exceed theta_min ({lo:g} rad), got {hi:g} rad")
        p0 = self.phi_offset
        k = math.ceil((lo + p0) / math.pi)
        if k * math.pi <= hi + p0:
            toggle = k * math.pi - p0
            name = "theta_max" if toggle >= 0.5 * (lo + hi) else "theta_min"
            self.fail(name, f"puts a toggle point (sin φ = 0, φ = θ + phi_offset = "
                            f"{math.degrees(k * math.pi):g}°) at θ = {toggle:.6g} rad inside "
                            f"[theta_min, theta_max] = [{lo:.6g}, {hi:.6g}] rad, where dL/dθ = 0 "
                            f"and the cylinder cannot drive the joint")
        for name, theta in (("theta_min", lo), ("theta_max", hi)):
            x = self.length(theta) - self.retracted_length
            if not 0.0 <= x <= self.stroke:
                self.fail(name, f"= {theta:.6g} rad needs a cylinder extension of {x:.6g} m, "
                                f"outside [0, stroke] = [0, {self.stroke:g}] m")

    def setup(self):
        a, b = self.pin_radius_a, self.pin_radius_b
        self._aa_bb, self._2ab, self._ab = a * a + b * b, 2.0 * a * b, a * b
        self._p0, self._lr = self.phi_offset, self.retracted_length
        geometry = (self._aa_bb, self._2ab, self._ab, self._p0, self._lr)
        self._torque = Kernel(linkage_torque, *geometry)
        self.add_kernel("outputs", linkage_motion, *geometry)
        self.add_input("theta", (), doc="joint angle", unit="rad")
        self.add_input("theta_dot", (), doc="joint rate", unit="rad/s")
        self.add_input("force", (), doc="cylinder force, positive extending", unit="N")
        self.add_output("length", (), feedthrough=["theta"], doc="pin-to-pin length", unit="m")
        self.add_output("x", (), feedthrough=["theta"], doc="extension from retracted", unit="m")
        self.add_output("v", (), feedthrough=["theta", "theta_dot"], doc="extension rate",
                        unit="m/s")
        self.add_output("torque", (), feedthrough=["theta", "force"], calc=self._torque,
                        doc="joint torque from the cylinder force", unit="N·m")

    def length(self, theta: float) -> float:
        """L in m at joint angle theta in rad."""
        a, b = self.pin_radius_a, self.pin_radius_b
        return math.sqrt(a * a + b * b - 2.0 * a * b * math.cos(theta + self.phi_offset))

    def arm(self, theta: float) -> float:
        """dL/dθ in m/rad (the torque arm) at joint angle theta in rad."""
        phi = theta + self.phi_offset
        a, b = self.pin_radius_a, self.pin_radius_b
        return a * b * math.sin(phi) / self.length(theta)
