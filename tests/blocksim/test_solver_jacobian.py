"""The implicit solvers' joined Jacobian (blocksim/linear/solver_jacobian.py): a block that
asks for it and gets it wrong stops the run with a run's message, not linearize's."""

import numpy as np
import pytest

import blocksim
from blocksim import Block, Diagram, Number, Param


class Decay(Block):
    """x' = −x / tau; asks the solvers for the joined Jacobian, and returns a wrong one."""

    tau = Param(Number(min=0), 1.0, "time constant", unit="s")

    def setup(self):
        self.add_continuous_state([1.0])
        self.add_output("y", shape=(), feedthrough=False)

    def outputs(self, t, u, x, d):
        return float(x[0])

    def derivatives(self, t, u, x, d):
        return -x / self.tau

    def solver_jacobian(self):
        return True

    def jacobian(self, t, u, x, d):
        return np.zeros((2, 2)), np.zeros((2, 0)), np.zeros((1, 2)), np.zeros((1, 0))


def test_a_wrong_block_jacobian_stops_the_run_naming_the_solver_not_linearize():
    d = Diagram("decay")
    d.add("lag", Decay())
    with pytest.raises(blocksim.SimulationError) as err:
        blocksim.simulate(d, t_final=1.0, solver="radau")
    # the shape check's words (blocksim/linear/block_jacobian.py), behind the run's own
    assert str(err.value) == ("the implicit solver's Jacobian at t = 0 s: block 'lag' (Decay): "
                              "jacobian() returned A of shape (2, 2), expected (1, 1)")
