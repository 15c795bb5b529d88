"""The turbulent-orifice law with a laminar transition near zero pressure drop.

A sharp-edged orifice passes q = K·sign(Δp)·√|Δp|, whose slope is infinite at Δp = 0.
Below a transition pressure p_cr the flow in a real valve becomes laminar; the
regularisation used here (as in Simscape's orifice blocks)

    sg(Δp) = Δp / (Δp² + p_cr²)^¼

tends to sign(Δp)·√|Δp| for |Δp| ≫ p_cr, is smooth, odd, has Δp·sg(Δp) ≥ 0 (an
orifice always dissipates) and slope 1/√p_cr at Δp = 0.
"""

from __future__ import annotations

import math

from blocks._jit import jitable


@jitable
def signed_sqrt(dp: float, p_cr2: float) -> float:
    """sg(Δp) in Pa^½: sign(Δp)·√|Δp| regularised with p_cr² = `p_cr2` (Pa²)."""
    return dp / math.sqrt(math.sqrt(dp * dp + p_cr2))


@jitable
def signed_sqrt_slope(dp: float, p_cr2: float) -> float:
    """d sg/dΔp in Pa^-½ (finite everywhere; 1/√p_cr at Δp = 0)."""
    s = dp * dp + p_cr2
    return (0.5 * dp * dp + p_cr2) / (s * math.sqrt(math.sqrt(s)))
