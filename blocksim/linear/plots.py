"""The Bode plot of a LinearModel."""

from __future__ import annotations

import numpy as np


def bode_figure(lin, path=None, w=None):
    """Magnitude (dB) and phase (deg, unwrapped) against ω (rad/s), one line per pair."""
    import matplotlib
    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    w = lin.default_frequencies() if w is None else np.asarray(w, dtype=float)
    H = lin.frequency_response(w)
    fig, (ax_mag, ax_ph) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for i, out in enumerate(lin.outputs):
        for j, inp in enumerate(lin.inputs):
            h = H[i, j]
            label = f"{inp} → {out}"
            with np.errstate(divide="ignore"):
                ax_mag.semilogx(w, 20 * np.log10(np.abs(h)), label=label)
            ax_ph.semilogx(w, np.degrees(np.unwrap(np.angle(h))), label=label)
    ax_mag.set_ylabel("magnitude (dB)")
    ax_ph.set_ylabel("phase (deg)")
    ax_ph.set_xlabel("frequency ω (rad/s)")
    for ax in (ax_mag, ax_ph):
        ax.grid(True, which="both", alpha=0.3)
    if H.shape[0] * H.shape[1] <= 9:
        ax_mag.legend(fontsize="small")
    fig.tight_layout()
    if path is not None:
        from ..atomic import write_atomic
        fmt = str(path).rsplit(".", 1)[-1] if "." in str(path) else "png"
        write_atomic(path, lambda f: fig.savefig(f, format=fmt, dpi=110), binary=True)
    return fig
