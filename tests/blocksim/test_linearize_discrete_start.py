"""A DiscreteIntegrator or DiscretePID is linearised on its running branch, the one it
takes after its first hit, at every operating point: at t = 0 its first hit gives
out[0] = x0 (Simulink's start-up), which linearised as a transfer identically 0.

Expected values: the integration methods' own transfers (the blocks' docstrings, as
Simulink's Discrete-Time Integrator documents them): forward Euler Ts/(z−1), backward
Euler Ts·z/(z−1), trapezoidal Ts/2·(z+1)/(z−1); and the PID loop's closed form
T = C·P/(1 + C·P), C(z) = Kp + Ki·I(z) + Kd·N/(1 + N·I(z)), written out below."""

import numpy as np
import pytest

import blocks
from blocksim import Diagram, linearize

TS = 0.1
W = np.array([0.3, 2.0, 11.0])          # rad/s, below the Nyquist frequency π/Ts
Z = np.exp(1j * W * TS)
AT = [None, "steady", 0.35]             # the initial point, a solved rest, a time


def _integrator(method):
    d = Diagram("di")
    d.add("u", blocks.Constant(0.0))
    d.add("i", blocks.DiscreteIntegrator(method=method, sample_time=TS, x0=0.5))
    d.connect("u", "i")
    return d.compile()


@pytest.mark.parametrize("at", AT)
@pytest.mark.parametrize("method, transfer", [
    ("forward_euler", TS / (Z - 1)),
    ("backward_euler", TS * Z / (Z - 1)),
    ("trapezoidal", TS / 2 * (Z + 1) / (Z - 1))])
def test_discrete_integrator_is_its_method_transfer(method, transfer, at):
    lin = linearize(_integrator(method), ["u.out"], ["i.out"], sample_time=TS, at=at)
    np.testing.assert_allclose(lin.frequency_response(W)[0, 0], transfer, rtol=1e-10)


def _pid_loop(method):
    """r → e = r − y → DiscretePID → plant P(z) = b/(z − a) → y."""
    d = Diagram("pid")
    d.add("r", blocks.Constant(0.0))
    d.add("e", blocks.Sum(signs="+-"))
    d.add("pid", blocks.DiscretePID(Kp=0.8, Ki=1.5, Kd=0.05, N=20.0, sample_time=TS,
                                    method=method))
    d.add("plant", blocks.DiscreteTransferFunction(num=[0.2], den=[1.0, -0.7], sample_time=TS))
    d.connect("r", "e.in1")
    d.connect("e", "pid")
    d.connect("pid", "plant")
    d.connect("plant", "e.in2")
    return d.compile()


@pytest.mark.parametrize("at", AT)
@pytest.mark.parametrize("method, integral", [
    ("forward_euler", TS / (Z - 1)),
    ("backward_euler", TS * Z / (Z - 1)),
    ("trapezoidal", TS / 2 * (Z + 1) / (Z - 1))])
def test_discrete_pid_loop_is_its_closed_form(method, integral, at):
    C = 0.8 + 1.5 * integral + 0.05 * 20.0 / (1 + 20.0 * integral)
    P = 0.2 / (Z - 0.7)
    lin = linearize(_pid_loop(method), ["r.out"], ["plant.out"], sample_time=TS, at=at)
    np.testing.assert_allclose(lin.frequency_response(W)[0, 0], C * P / (1 + C * P), rtol=1e-9)
    # the integral action: unit DC gain (the start-up model gave inf)
    np.testing.assert_allclose(lin.dcgain(), [[1.0]], rtol=1e-9)
    # and the controller alone, the loop cut at its input
    ctrl = linearize(_pid_loop(method), ["e.out"], ["pid.out"], sample_time=TS, at=at,
                     open_loops=["e.out"])
    np.testing.assert_allclose(ctrl.frequency_response(W)[0, 0], C, rtol=1e-9)
