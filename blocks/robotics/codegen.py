"""Python source from a symbolic `Derivation`: straight-line float code, one cse per function.

The generated module has only `math.sin`/`math.cos` and float arithmetic on local
variables (fastest in CPython); arguments are sequences of floats, results tuples of
floats. The mass-matrix solve is an unrolled LDLᵀ factorization. The same code compiles
under numba (nopython): every function is `jitable` (blocks/_jit.py), every literal a
float, and the module ends with ManipulatorDynamics' kernels (block contract point 11),
which unpack the block's arrays with `as_floats` (Python floats in normal mode).
"""

from __future__ import annotations

import re

import sympy as sp
from sympy.printing.str import StrPrinter

from .cache import CODEGEN_VERSION


class _Printer(StrPrinter):
    """Plain Python float arithmetic: x*x for squares, exact float literals."""

    def _print_Float(self, expr):
        return repr(float(expr))

    def _print_Rational(self, expr):
        return repr(expr.p / expr.q)

    def _print_Integer(self, expr):     # a float, so that every value is one (numba)
        return repr(float(expr))

    def _print_Pow(self, expr, rational=False):
        b, e = expr.base, expr.exp
        if e.is_Integer and 1 < int(e) <= 4:
            base = self.parenthesize(b, 100)
            return "*".join([base] * int(e))
        if e.is_Integer and int(e) == -1:
            return "1.0/" + self.parenthesize(b, 100)
        return super()._print_Pow(expr, rational)


_printer = _Printer({"order": "none"})


def pystr(expr) -> str:
    return _printer.doprint(expr)


def _body(outputs, names: list[str], prefix: str) -> list[str]:
    """Assignment lines computing `outputs` into `names` after cse."""
    syms = sp.numbered_symbols(prefix)
    repl, reduced = sp.cse(outputs, symbols=syms, order="none")
    lines = [f"{s} = {pystr(e)}" for s, e in repl]
    lines += [f"{name} = {pystr(e)}" for name, e in zip(names, reduced)]
    return lines


def _ldl_solve(n: int, M: str, b: str, x: str) -> list[str]:
    """Unrolled solve of M x = b, M symmetric positive definite, names M{i}_{j}, b{i}."""
    lines = []
    for j in range(n):
        s = " - ".join([f"{M}{j}_{j}"] + [f"L{j}_{k}*L{j}_{k}*D{k}" for k in range(j)])
        lines.append(f"D{j} = {s}")
        lines.append(f"iD{j} = 1.0/D{j}")
        for i in range(j + 1, n):
            s = " - ".join([f"{M}{i}_{j}"] + [f"L{i}_{k}*L{j}_{k}*D{k}" for k in range(j)])
            lines.append(f"L{i}_{j} = ({s})*iD{j}")
    for i in range(n):
        s = " - ".join([f"{b}{i}"] + [f"L{i}_{k}*y{k}" for k in range(i)])
        lines.append(f"y{i} = {s}")
    for i in range(n - 1, -1, -1):
        s = " - ".join([f"y{i}*iD{i}"] + [f"L{k}_{i}*{x}{k}" for k in range(i + 1, n)])
        lines.append(f"{x}{i} = {s}")
    return lines


def _trig_lines(D, lines: list[str]) -> list[str]:
    """sin/cos assignments for the S/C symbols the code actually uses."""
    used = _tokens("\n".join(lines))
    out = []
    for S, C, angle in D.trig:
        arg = pystr(angle)
        for sym, fn in ((S, "sin"), (C, "cos")):
            if str(sym) in used:
                out.append(f"{sym} = {fn}({arg})")
    return out


def _tokens(text: str) -> set[str]:
    return set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", text))


def _function(D, name: str, args: list[str], doc: str, lines: list[str], ret: str) -> str:
    unpack = {"q": D.q, "qd": D.qd, "qdd": D.qdd, "tau": D.tau, "sea": D.sea, "f": D.fext}
    trig = _trig_lines(D, lines + [ret])
    used = _tokens("\n".join(trig + lines) + "\n" + ret)
    head = []
    for a in args:
        syms = [str(s) for s in unpack[a]]
        if any(s in used for s in syms):
            head.append(f"{', '.join(syms)}{',' if len(syms) == 1 else ''} = {a}")
    body = head + trig + lines + [f"return {ret}"]
    return (f"def {name}({', '.join(args)}):\n    \"\"\"{doc}\"\"\"\n"
            + "".join(f"    {ln}\n" for ln in body))


def _tuple(names: list[str]) -> str:
    return "(" + ", ".join(names) + ("," if len(names) == 1 else "") + ")"


def generate(D, key: str, description: str) -> str:
    """Source text of the module with every function the `GeneratedDynamics` uses."""
    n = D.n
    still = D.still
    Mu = [(i, j) for i in range(n) for j in range(i, n)]
    Mnames = [f"M{i}_{j}" for i, j in Mu]
    Mlow = [f"M{j}_{i} = M{i}_{j}" for i, j in Mu if i != j]
    Jn = [f"J{r}_{c}" for r in range(6) for c in range(n)]       # tool Jacobian, W axes
    JWexpr = [D.JW[r, c] for r in range(6) for c in range(n)]
    Rn = [f"R{r}_{c}" for r in range(3) for c in range(3)]       # W axes in base axes
    Rexpr = [D.RW[r, c] for r in range(3) for c in range(3)]
    mp = float(D.arm.payload.mass)
    # The wrench in W axes: fW = R_Wᵀ f (force and moment).
    to_w = [f"g{r + 3 * h} = " + " + ".join(f"R{c}_{r}*f{c + 3 * h}" for c in range(3))
            for h in range(2) for r in range(3)]

    def Jtf(k):  # generalized external force on joint k: J_kᵀ f (Eq. 21.8)
        return " + ".join(f"J{r}_{k}*g{r}" for r in range(6))

    def tip_force(acc):  # wrist force in base axes from its W-axes value at q̈ = acc
        lines = [f"H{r} = F{r} - {mp!r}*("
                 + " + ".join(f"J{r}_{k}*{acc}{k}" for k in range(n)) + ")" for r in range(3)]
        return lines + [f"G{r} = " + " + ".join(f"R{r}_{c}*H{c}" for c in range(3))
                        for r in range(3)]

    def pick(exprs, sea_on):
        return list(exprs) if sea_on else [e.xreplace(still) for e in exprs]

    def forward(name, sea_on):
        outs = ([D.M[i, j] for i, j in Mu] + pick(D.nlt, sea_on) + JWexpr
                + pick(D.load0W, sea_on) + Rexpr)
        names = Mnames + [f"h{k}" for k in range(n)] + Jn + [f"F{r}" for r in range(3)] + Rn
        lines = _body(outs, names, "x") + Mlow + to_w
        lines += [f"b{k} = tau{k} - h{k} + {Jtf(k)}" for k in range(n)]
        lines += _ldl_solve(n, "M", "b", "a")
        lines += tip_force("a")
        args = ["q", "qd", "tau", "sea", "f"] if sea_on else ["q", "qd", "tau", "f"]
        doc = ("(q̈, wrist load force) for joint forces tau, tool wrench f (6, base axes)"
               + (" and an 18-number sea state." if sea_on else ", ship at rest."))
        return _function(D, name, args, doc, lines,
                         f"({_tuple([f'a{k}' for k in range(n)])}, (G0, G1, G2))")

    def inverse(name, sea_on):
        outs = [D.M[i, j] for i, j in Mu] + pick(D.nlt, sea_on) + JWexpr + Rexpr
        names = Mnames + [f"h{k}" for k in range(n)] + Jn + Rn
        lines = _body(outs, names, "x") + Mlow + to_w
        lines += [f"t{k} = h{k} + " + " + ".join(f"M{k}_{j}*qdd{j}" for j in range(n))
                  + f" - ({Jtf(k)})" for k in range(n)]
        args = ["q", "qd", "qdd", "sea", "f"] if sea_on else ["q", "qd", "qdd", "f"]
        doc = "Joint forces τ for q̈, tool wrench f" + (" and a sea state." if sea_on
                                                       else ", ship at rest.")
        return _function(D, name, args, doc, lines, _tuple([f"t{k}" for k in range(n)]))

    def load(name, sea_on):
        outs = pick(D.load0W, sea_on) + JWexpr[:3 * n] + Rexpr
        lines = _body(outs, [f"F{r}" for r in range(3)] + Jn[:3 * n] + Rn, "x") + tip_force("qdd")
        args = ["q", "qd", "qdd", "sea"] if sea_on else ["q", "qd", "qdd"]
        return _function(D, name, args, "Wrist load force m_p (g - a_p), base axes, N.",
                         lines, "(G0, G1, G2)")

    def simple(name, args, doc, exprs):
        names = [f"o{k}" for k in range(len(exprs))]
        return _function(D, name, args, doc, _body(exprs, names, "x"), _tuple(names))

    Rt, pt = D.pose
    pose = [Rt[0, 0], Rt[0, 1], Rt[0, 2], pt[0], Rt[1, 0], Rt[1, 1], Rt[1, 2], pt[1],
            Rt[2, 0], Rt[2, 1], Rt[2, 2], pt[2], 0, 0, 0, 1]
    parts = [
        f'"""Generated by blocks.robotics (codegen version {CODEGEN_VERSION}); do not edit.\n\n'
        f"{description}\n\nArguments are sequences of Python floats: q, qd, qdd, tau ({n} each),\n"
        "sea (18: [roll, pitch, yaw, heave, surge, sway], their rates, their accelerations),\n"
        'f (6: tool force then moment, base axes). Results are tuples, row-major.\n"""\n',
        "from math import sin, cos\n\nfrom numpy import array\n\n"
        "from blocks._jit import as_floats, jitable\n"
        "from blocks.robotics.damped_inverse import damped_solve\n"
        "from blocks.robotics.joint_stops import free_accelerations, locked_joints\n",
        f"KEY = {key!r}\nN = {n}\nCODEGEN_VERSION = {CODEGEN_VERSION}\nPAYLOAD_MASS = {mp!r}\n",
        forward("forward", True), forward("forward_still", False),
        inverse("inverse", True), inverse("inverse_still", False),
        load("load", True), load("load_still", False),
        simple("mass_matrix", ["q"], "Mass matrix M_rr, row-major.",
               [D.M[i, j] for i in range(n) for j in range(n)]),
        simple("bias", ["q", "qd", "sea"], "NLT_r + M_rs q̈_s incl. gravity (Eq. 21.14).", D.nlt),
        simple("coriolis", ["q", "qd"], "C(q, q̇) q̇, ship at rest.", D.coriolis),
        simple("gravity", ["q"], "g(q), ship at rest.", D.gravity),
        simple("jacobian", ["q"], "6×n tool Jacobian [v; ω], base axes, row-major.",
               [D.J[r, c] for r in range(6) for c in range(n)]),
        simple("fkine", ["q"], "4×4 tool pose in the base frame, row-major.", pose),
        simple("tip_velocity", ["q", "qd"], "Tool-point velocity relative to the base, base axes.",
               list(D.tipvel)),
        _KERNELS,
        "# every function the kernels call, made known to numba (blocks/_jit.py)\n"
        "for _helper in (" + ", ".join(_HELPERS) + "):\n    jitable(_helper)\n",
    ]
    return "\n\n".join(parts)


_HELPERS = ("forward", "forward_still", "inverse", "inverse_still", "load", "load_still",
            "mass_matrix", "bias", "coriolis", "gravity", "jacobian", "fkine", "tip_velocity",
            "_dynamics", "_at_stops")


# ManipulatorDynamics' kernels, the same for every arm: x = [q; q̇], u = (τ, sea, f_ext);
# then ResolvedRate's: x = q_des, u = (ẋ_cmd,)
_KERNELS = '''def manipulator_outputs(t, u, x, d):
    """Outputs q, q̇, tip (the tool position, m) and tip velocity (m/s), base frame."""
    v = as_floats(x)
    q, qd = v[:N], v[N:]
    T = fkine(q)
    return x[:N], x[N:], array((T[3], T[7], T[11])), array(tip_velocity(q, qd))


def manipulator_dynamics_3(t, u, x, d):
    """The cache entry (q̈, wrist load force) for a tool force f_ext of 3 (N)."""
    f0, f1, f2 = as_floats(u[2])
    return _dynamics(x, as_floats(u[0]), as_floats(u[1]), (f0, f1, f2, 0.0, 0.0, 0.0))


def manipulator_dynamics_6(t, u, x, d):
    """The cache entry (q̈, wrist load force) for a tool wrench f_ext of 6 (N, N·m)."""
    f0, f1, f2, f3, f4, f5 = as_floats(u[2])
    return _dynamics(x, as_floats(u[0]), as_floats(u[1]), (f0, f1, f2, f3, f4, f5))


def manipulator_dynamics_3_stops(t, u, x, d, lo, hi):
    """manipulator_dynamics_3 with joint stops at lo, hi (rad or m)."""
    f0, f1, f2 = as_floats(u[2])
    sea = as_floats(u[1])
    qdd, force = _dynamics(x, as_floats(u[0]), sea, (f0, f1, f2, 0.0, 0.0, 0.0))
    return _at_stops(x, qdd, force, sea, lo, hi)


def manipulator_dynamics_6_stops(t, u, x, d, lo, hi):
    """manipulator_dynamics_6 with joint stops at lo, hi (rad or m)."""
    f0, f1, f2, f3, f4, f5 = as_floats(u[2])
    sea = as_floats(u[1])
    qdd, force = _dynamics(x, as_floats(u[0]), sea, (f0, f1, f2, f3, f4, f5))
    return _at_stops(x, qdd, force, sea, lo, hi)


def _dynamics(x, tau, sea, f):
    v = as_floats(x)
    a, g = forward(v[:N], v[N:], tau, sea, f)
    return array(a), array(g)


def _at_stops(x, qdd, force, sea, lo, hi):
    locked = locked_joints(x[:N], x[N:], qdd, lo, hi)
    if locked.any():
        v = as_floats(x)
        q, qd = v[:N], v[N:]
        qdd = free_accelerations(array(mass_matrix(q)).reshape(N, N), qdd, locked)
        force = array(load(q, qd, as_floats(qdd), sea))
    return qdd, force


def resolved_rate_outputs(t, u, x, d):
    """Outputs q_des and the tool position fkine(q_des) (m, base frame)."""
    T = fkine(as_floats(x))
    return x, array((T[3], T[7], T[11]))


def resolved_rate_derivatives(t, u, x, d, threshold, damping):
    """q̇_des = J_v(q_des)⁺_λ·ẋ_cmd (blocks/control/resolved_rate.py)."""
    J = array(jacobian(as_floats(x))).reshape(6, N)
    return damped_solve(J[:3], u[0], threshold, damping)
'''
