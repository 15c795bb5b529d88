"""Joining the blocks' Jacobians through the wiring into one (A, B, C, D).

Every signal's value, flattened, is one entry of s; the value its readers see is
s_read = Q·s + E·u (u: the input perturbations; Q is the identity but at loop openings,
where readers see the perturbation alone). Each linearised block adds its rows:
state map = A_b·state + B_b·s_read, its outputs s = C_b·state + D_b·s_read. Signals of
held blocks (constants, discrete blocks in continuous time, sources) have no rows: they
stay at their values. Solving (I − D_s·Q)·s = C_s·x + D_s·E·u gives s and s_read;
a singular I − D_s·Q is an algebraic loop with no unique solution at the point.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from ..errors import LinearizationError


class Wiring:
    """The blocks' parts placed over the signal vector s (dense matrices)."""

    def __init__(self, model, n_x: int, n_d: int):
        self.model = model
        self.offsets, offset = [], 0
        for sig in model.signals:
            self.offsets.append(offset)
            offset += sig.size
        self.n_s = n_s = offset
        self.Ax, self.Bx = np.zeros((n_x, n_x)), np.zeros((n_x, n_s))
        self.Cx, self.Ds = np.zeros((n_s, n_x)), np.zeros((n_s, n_s))
        # discrete blocks at their hits (discrete-time linearisation only)
        self.Ud, self.Us = np.zeros((n_d, n_d)), np.zeros((n_d, n_s))
        self.Cd, self.Dd = np.zeros((n_s, n_d)), np.zeros((n_s, n_s))
        self.held_rows: list[int] = []      # outputs of discrete blocks, held between hits

    def spans(self, sids):
        return [(self.offsets[s], self.model.signals[s].size) for s in sids]

    def add(self, cb, J, states, discrete: bool):
        """Place block cb's J = [[A_b, B_b], [C_b, D_b]] (state indices `states`)."""
        ns = len(states)
        A_b, B_b, C_b, D_b = J[:ns, :ns], J[:ns, ns:], J[ns:, :ns], J[ns:, ns:]
        ins, outs = self.spans(cb.inputs), self.spans(cb.outputs)
        A, B, C, D = (self.Ud, self.Us, self.Cd, self.Dd) if discrete else \
            (self.Ax, self.Bx, self.Cx, self.Ds)
        idx = np.asarray(states, dtype=int)
        if ns:
            A[np.ix_(idx, idx)] += A_b
        row = 0
        for r0, rn in outs:
            if ns:
                C[r0:r0 + rn, idx] += C_b[row:row + rn]
            col = 0
            for c0, cn in ins:
                D[r0:r0 + rn, c0:c0 + cn] += D_b[row:row + rn, col:col + cn]
                col += cn
            if discrete:
                self.held_rows.extend(range(r0, r0 + rn))
            row += rn
        col = 0
        for c0, cn in ins:
            if ns:
                B[idx, c0:c0 + cn] += B_b[:, col:col + cn]
            col += cn

    def solve(self, D, rhs):
        """(I − D)⁻¹·rhs, or a LinearizationError naming the blocks of the loop."""
        M = np.eye(self.n_s) - D
        # scipy's own test (it warns below): the reciprocal 1-norm condition number
        if M.size == 0 or np.linalg.cond(M, 1) * np.finfo(float).eps < 1.0:
            return la.solve(M, rhs)
        _, sv, vt = np.linalg.svd(M)
        null = np.abs(vt[-1]) > 1e-6
        blocks = []
        for sig, off in zip(self.model.signals, self.offsets):
            if null[off:off + sig.size].any():
                path = self.model.blocks[sig.block].path
                if path not in blocks:
                    blocks.append(path)
        raise LinearizationError(
            "linearize: the algebraic loop through " + ", ".join(f"'{b}'" for b in blocks)
            + f" has no unique solution at the operating point (I − D is singular, smallest "
              f"singular value {sv[-1]:.3g}): its loop gain is 1 there")


class Points:
    """Where the model is probed: E adds the input perturbations to what readers see;
    `cut` (1 or 0 per signal element) opens loops: an opened element's readers see the
    perturbation alone; outputs measure s_read (M_read) or, at an opening, the value from
    the source (M_source)."""

    def __init__(self, E, cut, M_read, M_source):
        self.E, self.cut, self.M_read, self.M_source = E, cut, M_read, M_source

    def read(self, X):
        """Q·X: what readers see of signal values X (zero at openings)."""
        return self.cut[:, None] * X

    def measure(self, s_read, s):
        return self.M_read @ s_read + self.M_source @ s


def continuous(w: Wiring, pts: Points):
    """(A, B, C, D) of the continuous-time model: s = Cx x + Ds s_read, s_read = Q s + E u."""
    n_x, E = w.Ax.shape[0], pts.E
    K = w.solve(w.Ds * pts.cut[None, :], np.hstack([w.Cx, w.Ds @ E]))
    Sx, Su = K[:, :n_x], K[:, n_x:]
    Rx, Ru = pts.read(Sx), pts.read(Su) + E
    return w.Ax + w.Bx @ Rx, w.Bx @ Ru, pts.measure(Rx, Sx), pts.measure(Ru, Su)


def discrete(w: Wiring, pts: Points, Ts: float):
    """(A, B, C, D) at sample time Ts: states [x; d], the continuous part between hits
    with the discrete outputs h and u held (zero-order hold), the discrete blocks at the hits."""
    n_x, n_d, E = w.Ax.shape[0], w.Ud.shape[0], pts.E
    n_u = E.shape[1]
    P = np.zeros((w.n_s, len(w.held_rows)))
    P[w.held_rows, np.arange(len(w.held_rows))] = 1.0
    n_h = P.shape[1]
    # between hits: s = Cx x + Ds s_read + P h
    K = w.solve(w.Ds * pts.cut[None, :], np.hstack([w.Cx, P, w.Ds @ E]))
    QK = pts.read(K)
    Ac = w.Ax + w.Bx @ QK[:, :n_x]
    G = np.hstack([w.Bx @ QK[:, n_x:n_x + n_h], w.Bx @ (QK[:, n_x + n_h:] + E)])
    aug = np.zeros((n_x + n_h + n_u, n_x + n_h + n_u))
    aug[:n_x, :n_x], aug[:n_x, n_x:] = Ac, G
    F = la.expm(aug * Ts)
    Phi, Gh, Gu = F[:n_x, :n_x], F[:n_x, n_x:n_x + n_h], F[:n_x, n_x + n_h:]
    # at a hit: every block, the discrete ones too; the held h are their outputs then
    Dh = w.Ds + w.Dd
    S = w.solve(Dh * pts.cut[None, :], np.hstack([w.Cx, w.Cd, Dh @ E]))
    Sx, Sd, Su = S[:, :n_x], S[:, n_x:n_x + n_d], S[:, n_x + n_d:]
    Rx, Rd, Ru = pts.read(Sx), pts.read(Sd), pts.read(Su) + E
    A = np.block([[Phi + Gh @ P.T @ Sx, Gh @ P.T @ Sd],
                  [w.Us @ Rx, w.Ud + w.Us @ Rd]])
    B = np.vstack([Gh @ P.T @ Su + Gu, w.Us @ Ru])
    C = np.hstack([pts.measure(Rx, Sx), pts.measure(Rd, Sd)])
    return A, B, C, pts.measure(Ru, Su)
