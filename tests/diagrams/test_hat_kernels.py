"""Every kernel of the flagship's domain blocks (block contract point 11), compiled by numba
and called with the values the engine passes it in a normal-mode run of diagrams/hat.yaml,
gives the normal mode's value (the expected value: the same function run as Python).

The domain blocks (hydraulics, robotics, marine, human, control) must all be kernels
there: none is left to the accelerated mode's slow callback. A slow test: numba compiles
the HAT arm's generated dynamics and ResolvedRate's SVD (about 15 s of CPU)."""

import os

import pytest
from kernel_check import assert_compiled_equals_python, kernels_of

import blocksim
from blocksim.block import Unavailable

HAT = os.path.join(os.path.dirname(__file__), "..", "..", "diagrams", "hat.yaml")
DOMAINS = ("blocks.hydraulics", "blocks.robotics", "blocks.marine", "blocks.human",
           "blocks.control")


@pytest.mark.slow
def test_every_domain_kernel_of_the_flagship_compiles_and_agrees():
    diagram = blocksim.load(HAT)
    model = diagram.compile()
    domain = [cb.block for cb in model.blocks
              if type(cb.block).__module__.startswith(DOMAINS)]
    assert {type(b).__name__ for b in domain} >= {
        "ServoValve", "HydraulicCylinder", "RotaryActuator", "CylinderLinkage",
        "ManipulatorDynamics", "ResolvedRate", "SeaState", "HumanOperator", "Accommodation"}
    seen = {}          # (block, kernel name) -> the arguments of its first call
    for block in domain:
        for name, kernel in kernels_of(block).items():
            kernel.function = _recording(kernel.function, seen, (id(block), name))
    # compiled anew: the generated code binds each kernel's function when it is made
    blocksim.simulate(diagram.compile(), t_final=0.01, solver="rk4", dt=1e-3)
    for block in domain:
        kernels = kernels_of(block)
        # an input an output does not feed through from reaches it as a placeholder;
        # compiled, it is the signal's value: take it from a call that reads it
        calls = [args[1] for (b, _), args in seen.items() if b == id(block)]
        full = [next(u[k] for u in calls if not isinstance(u[k], Unavailable))
                for k in range(len(calls[0]))]
        for name, kernel in kernels.items():
            kernel.function = kernel.function.__wrapped__
            t, u, *rest = seen[(id(block), name)]          # every kernel ran
            u = tuple(f if isinstance(v, Unavailable) else v for v, f in zip(u, full))
            rest = rest[:len(rest) - len(kernel.params)]
            assert_compiled_equals_python(block, name, t, u, *rest)


def _recording(function, seen, key):
    def record(*args):
        seen.setdefault(key, args)
        return function(*args)
    record.__wrapped__ = function
    return record
