"""Layout and conventions of the 18-number sea-state signal.

    [roll, pitch, yaw, heave, surge, sway,                   displacements
     roll_rate, ..., sway_rate,                              first derivatives
     roll_acc, ..., sway_acc]                                second derivatives

Angles in rad (Z-Y-X Euler angles: yaw ψ, then pitch θ, then roll φ; the
rates are Euler-angle rates φ̇, θ̇, ψ̇, not body rates), rates in rad/s,
accelerations in rad/s²; heave, surge, sway in m, m/s, m/s².
Frame: x forward (bow), y to port, z up; heave positive up. Surge, sway and
yaw are the oscillations about the mean course and the mean speed (the frame
moves with the ship's mean velocity), so a constant forward speed does not
appear in the signal. Roll positive lifts the port side, pitch positive puts
the bow down, yaw positive turns the bow to port (right-handed about x, y, z).
"""
DOFS = ("roll", "pitch", "yaw", "heave", "surge", "sway")
SIGNALS = (DOFS + tuple(d + "_rate" for d in DOFS) + tuple(d + "_acc" for d in DOFS))
N_SIGNALS = len(SIGNALS)   # 18


def index(name):
    """Position of a signal name (e.g. "heave_acc") in the 18-vector."""
    try:
        return SIGNALS.index(name)
    except ValueError:
        raise ValueError(f"unknown sea-state signal {name!r}; expected one of "
                         f"{', '.join(SIGNALS)}") from None
