"""Diagrams the FMU tests compare: each FMU beside the same model built from blocksim blocks."""

import blocks
from blocksim import Diagram


def msd_fmu(path, m=2.0, k=40.0, c=0.8, **fmu):
    """The MSD FMU (parameters m kg, k N/m, c N·s/m) driven by F = sin(3t) N."""
    d = Diagram("msd_fmu")
    d.add("force", blocks.Sine(amplitude=1.0, frequency=3.0))
    d.add("plant", blocks.FMU(path, parameters={"m": m, "k": k, "c": c}, **fmu))
    d.connect("force", "plant.F")
    return d


def msd_blocks(m=2.0, k=40.0, c=0.8, x0=1.0):
    """m x'' + c x' + k x = sin(3t) from integrators: x.out is the position (m), acc.out
    the acceleration (m/s²)."""
    d = Diagram("msd_blocks")
    d.add("force", blocks.Sine(amplitude=1.0, frequency=3.0))
    d.add("sum", blocks.Sum(signs="+--"))
    d.add("acc", blocks.Gain(1.0 / m))
    d.add("v", blocks.Integrator(x0=0.0))
    d.add("x", blocks.Integrator(x0=x0))
    d.add("c", blocks.Gain(c))
    d.add("k", blocks.Gain(k))
    d.connect("force", "sum.in1")
    d.connect("c", "sum.in2")
    d.connect("k", "sum.in3")
    d.connect("sum", "acc")
    d.connect("acc", "v")
    d.connect("v", "x")
    d.connect("v", "c")
    d.connect("x", "k")
    return d


def vanderpol_blocks(mu=1000.0):
    """x0' = x1, x1' = mu (1 − x0²) x1 − x0 from two integrators and an Fcn; x0(0) = 2."""
    d = Diagram("vdp_blocks")
    d.add("x0", blocks.Integrator(x0=2.0))
    d.add("x1", blocks.Integrator(x0=0.0))
    d.add("mux", blocks.Mux(inputs=2))
    d.add("rhs", blocks.Fcn("mu * (1 - u[0] ** 2) * u[1] - u[0]", parameters={"mu": mu}))
    d.connect("x1", "x0")
    d.connect("x0", "mux.in1")
    d.connect("x1", "mux.in2")
    d.connect("mux", "rhs")
    d.connect("rhs", "x1")
    return d


def pi_loop(plant, plant_output, reference=0.5, kp=20.0, ki=40.0):
    """A continuous PI controller (kp N/m, ki N/(m·s)) holding `plant`'s position
    (`plant_output`, m) at `reference` (m); the plant's input is its port F (N)."""
    d = Diagram("pi_loop")
    d.add("ref", blocks.Constant(reference))
    d.add("err", blocks.Sum(signs="+-"))
    d.add("p", blocks.Gain(kp))
    d.add("i", blocks.Integrator(x0=0.0))
    d.add("ki", blocks.Gain(ki))
    d.add("u", blocks.Sum(signs="++"))
    d.add("plant", plant)
    d.connect("ref", "err.in1")
    d.connect(f"plant.{plant_output}", "err.in2")
    d.connect("err", "p")
    d.connect("err", "i")
    d.connect("i", "ki")
    d.connect("p", "u.in1")
    d.connect("ki", "u.in2")
    d.connect("u", "plant.F" if plant_output == "y" else "plant.in")
    return d


def euler_msd_discrete(h, m=1.0, k=40.0, c=0.8, substeps=10):
    """The discrete plant the co-simulation MSD FMU is: `substeps` explicit Euler steps
    of m x'' + c x' + k x = F per communication step h (s), the force held."""
    import numpy as np
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    B = np.array([[0.0], [1.0 / m]])
    M = np.eye(2) + h / substeps * A
    Ad = np.linalg.matrix_power(M, substeps)
    Bd = sum(np.linalg.matrix_power(M, j) for j in range(substeps)) @ (h / substeps * B)
    return blocks.DiscreteStateSpace(A=Ad, B=Bd, C=[[1.0, 0.0]], D=0.0, x0=[1.0, 0.0],
                                     sample_time=h)
