"""The driven mass-spring-damper m·x'' + c·x' + k·x = sin(t), wired through the Python API."""

import blocks
from blocksim import Diagram


def build(m=1.0, c=0.5, k=4.0):
    """m in kg, c in N·s/m, k in N/m; the force is sin(t) N."""
    d = Diagram("msd")
    d.add("u", blocks.Sine(amplitude=1.0, frequency=1.0))
    d.add("sum", blocks.Sum(signs="+--"))
    d.add("acc", blocks.Gain(1.0 / m))
    d.add("v", blocks.Integrator(x0=0.0))
    d.add("x", blocks.Integrator(x0=0.0))
    d.add("c", blocks.Gain(c))
    d.add("k", blocks.Gain(k))
    d.connect("u", "sum.in1")
    d.connect("c", "sum.in2")
    d.connect("k", "sum.in3")
    d.connect("sum", "acc")
    d.connect("acc", "v")
    d.connect("v", "x")
    d.connect("v", "c")
    d.connect("x", "k")
    return d


if __name__ == "__main__":
    from blocksim import simulate
    r = simulate(build(), t_final=20.0, solver="rk45")
    print(f"x(20) = {r['x.out'][-1]:.6f} m after {r.stats['steps']} steps")
