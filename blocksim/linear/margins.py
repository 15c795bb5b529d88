"""Gain and phase margins of a SISO loop, located on a log grid and refined by root finding."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq


def stability_margins(lin, n=4000):
    """(gm, pm_deg, w_phase, w_gain) of the loop L = lin: gm = 1/|L| where L's phase is
    −180° (the one nearest 1 in log scale), pm = 180° + ∠L where |L| = 1 (the smallest
    in size). inf (gm) or nan (pm) and nan frequencies where there is no crossover."""
    def L(w):
        return lin.frequency_response([w])[0, 0, 0]

    w = lin.default_frequencies(n)
    H = lin.frequency_response(w)[0, 0]
    gain = np.abs(H) - 1.0
    gms, w_gms = [], []
    for k in _sign_changes(H.imag):
        wk = brentq(lambda v: L(v).imag, w[k], w[k + 1], xtol=1e-14 * w[k], rtol=1e-14)
        re = L(wk).real
        if re < 0:
            gms.append(-1.0 / re)
            w_gms.append(wk)
    pms, w_pms = [], []
    for k in _sign_changes(gain):
        wk = brentq(lambda v: abs(L(v)) - 1.0, w[k], w[k + 1], xtol=1e-14 * w[k], rtol=1e-14)
        pms.append(np.remainder(np.angle(L(wk), deg=True), 360.0) - 180.0)
        w_pms.append(wk)
    gm = w_gm = pm = w_pm = np.nan
    if gms:
        i = int(np.argmin(np.abs(np.log(gms))))
        gm, w_gm = gms[i], w_gms[i]
    else:
        gm = np.inf
    if pms:
        i = int(np.argmin(np.abs(pms)))
        pm, w_pm = pms[i], w_pms[i]
    return float(gm), float(pm), float(w_gm), float(w_pm)


def bandwidth(lin, drop_db=-3.0, n=4000):
    """The first frequency (rad/s) where |H| falls `drop_db` below its DC value (nan if none)."""
    w = lin.default_frequencies(n)
    mag = 20 * np.log10(np.abs(lin.frequency_response(w)[0, 0]))
    ref = 20 * np.log10(abs(lin.dcgain()[0, 0]))
    below = np.nonzero(mag < ref + drop_db)[0]
    if not below.size or below[0] == 0:
        return float("nan")
    k = below[0] - 1

    def f(v):
        return 20 * np.log10(abs(lin.frequency_response([v])[0, 0, 0])) - ref - drop_db
    return float(brentq(f, w[k], w[k + 1], xtol=1e-12 * w[k]))


def _sign_changes(values):
    s = np.sign(values)
    return np.nonzero(s[:-1] * s[1:] < 0)[0]
