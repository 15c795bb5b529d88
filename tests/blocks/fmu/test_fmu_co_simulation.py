"""Co-simulation FMUs: a discrete block at the communication step calling doStep."""

import numpy as np
import pytest

import blocks
import blocksim
from blocksim import Diagram
from blocksim.errors import SimulationError

from tests.blocks.fmu.diagrams import euler_msd_discrete, pi_loop

H = 0.01   # communication step (s)


@pytest.mark.parametrize("fmi", [2, 3])
def test_cs_msd_in_a_pi_loop_equals_the_loop_with_its_discrete_plant(fmu, fmi):
    # independent implementation: the FMU integrates with 10 explicit Euler steps per
    # communication step with the force held, which is the DiscreteStateSpace
    # (Ad, Bd) = ((I + hA/10)^10, Σ (I + hA/10)^j hB/10) built in diagrams.py
    plant = blocks.FMU(fmu("msd", fmi, ("cs",)), step=H)
    a = blocksim.simulate(pi_loop(plant, "y"), t_final=1.0, solver="rk4", dt=H)
    b = blocksim.simulate(pi_loop(euler_msd_discrete(H), "out"), t_final=1.0, solver="rk4",
                          dt=H)
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_allclose(a["plant.y"], b["plant.out"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(a["u.out"], b["u.out"], rtol=0, atol=1e-10)


def test_cs_fmu_has_no_direct_feedthrough_and_runs_at_its_step(fmu):
    block = blocks.FMU(fmu("msd", 3, ("cs",)), step=H)
    assert [p.feedthrough for p in block.output_ports] == [False, False]
    assert block.declared_rate.period == H


def test_interface_auto_takes_model_exchange_when_offered(fmu):
    assert blocks.FMU(fmu("msd", 3, ("me", "cs"))).spec.interface == "model-exchange"
    assert blocks.FMU(fmu("msd", 3, ("cs",))).spec.interface == "co-simulation"
    cs = blocks.FMU(fmu("msd", 3, ("me", "cs")), interface="co-simulation")
    assert cs.spec.interface == "co-simulation" and cs.spec.step == 1e-3   # the FMU's default


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_discarded_step_stops_the_run_with_the_fmus_message(fmu, fmi):
    # the FMU discards a step whose force exceeds its parameter F_max (msd.c)
    path = fmu("msd", fmi, ("cs",))
    d = Diagram("overload")
    d.add("f", blocks.Constant(5.0))
    d.add("plant", blocks.FMU(path, parameters={"F_max": 1.0}, step=H))
    d.connect("f", "plant.F")
    with pytest.raises(SimulationError) as info:
        blocksim.simulate(d, t_final=1.0)
    assert str(info.value) == (
        f"block 'plant' (FMU) update failed at t = 0 s with input F = 5: the FMU {path} "
        f"failed its step: fmi{fmi}DoStep returned fmiDiscard: the force F exceeds F_max")


def test_a_saved_state_continues_once_then_is_refused(fmu):
    # the reference: one run straight through; the FMU's state is inside its instance,
    # so a second continuation from the same saved state is refused, not wrong
    path = fmu("msd", 3, ("cs",))
    model = pi_loop(blocks.FMU(path, step=H), "y").compile()
    whole = blocksim.simulate(model, t_final=0.4, solver="rk4", dt=H)
    half = blocksim.simulate(model, t_final=0.2, solver="rk4", dt=H)
    rest = blocksim.simulate(model, t_final=0.4, solver="rk4", dt=H,
                             initial_state=half.final_state)
    assert rest["plant.y"][-1] == pytest.approx(whole["plant.y"][-1], abs=1e-12)
    with pytest.raises(SimulationError) as info:
        blocksim.simulate(model, t_final=0.4, solver="rk4", dt=H, initial_state=half.final_state)
    assert str(info.value).endswith(
        f"the FMU {path}'s co-simulation instance is at t = 0.4 s, not at the run's time: a "
        f"saved state is continued once, from the end of the run that made it")
