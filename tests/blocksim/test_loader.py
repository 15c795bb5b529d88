"""Diagram files: the loaded diagrams simulate what the equations and the Python API say."""

import math
import os
import textwrap

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import blocks
import blocksim
from blocksim import Diagram, simulate
from blocksim.files.loader import DiagramFile

HERE = os.path.dirname(__file__)
DIAGRAMS = os.path.normpath(os.path.join(HERE, "..", "..", "diagrams"))


def diagram_path(name):
    return os.path.join(DIAGRAMS, name)


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return str(path)


def msd_by_hand(m=1.0, c=0.5, k=4.0):
    """The mass-spring-damper of diagrams/msd.yaml built through the Python API."""
    d = Diagram("mass_spring_damper")
    d.add("u", blocks.Sine(amplitude=1.0, frequency=1.0))
    d.add("sum", blocks.Sum("+--"))
    d.add("acc", blocks.Gain(1 / m))
    d.add("v", blocks.Integrator(x0=0.0))
    d.add("x", blocks.Integrator(x0=0.0))
    d.add("c", blocks.Gain(c))
    d.add("k", blocks.Gain(k))
    for src, dst in [("u", "sum.in1"), ("c", "sum.in2"), ("k", "sum.in3"), ("sum", "acc"),
                     ("acc", "v"), ("v", "x"), ("v", "c"), ("x", "k")]:
        d.connect(src, dst)
    return d


def test_msd_file_equals_python_api_and_sets_diagram_fields():
    d = blocksim.load(diagram_path("msd.yaml"))
    assert d.name == "mass_spring_damper"
    assert d.parameters == {"m": 1.0, "c": 0.5, "k": 4.0, "wn": 2.0}   # wn = sqrt(4/1)
    assert d.simulation == {"t_final": 100.0, "solver": "rk45", "rtol": 1e-6}
    assert d.log == ["x.out", "v.out"]
    lines = open(diagram_path("msd.yaml")).read().splitlines()
    acc_line = 1 + next(i for i, s in enumerate(lines) if s.startswith("  acc:"))
    chain_line = 1 + next(i for i, s in enumerate(lines) if "sum -> acc" in s)
    assert d.origin["acc"].endswith(f"msd.yaml:{acc_line}")
    assert d.wires[3].origin.endswith(f"msd.yaml:{chain_line}")
    r_file = simulate(d)
    r_api = simulate(msd_by_hand(), t_final=100, solver="rk45", rtol=1e-6, log=["x.out", "v.out"])
    np.testing.assert_array_equal(r_file.t, r_api.t)      # the same model, step for step
    np.testing.assert_array_equal(r_file["x.out"], r_api["x.out"])


@pytest.mark.parametrize("k", [4.0, 8.0])
def test_msd_steady_amplitude_matches_the_frequency_response(k):
    # m x'' + c x' + k x = sin t: steady amplitude 1/sqrt((k - m)^2 + c^2) at w = 1 rad/s;
    # the transient decays as exp(-c t / 2m) = exp(-20) by t = 80 s
    d = blocksim.load(diagram_path("msd.yaml"), {"k": k})
    assert d.parameters["wn"] == math.sqrt(k)        # dependents are recomputed
    r = simulate(d, rtol=1e-9, atol=1e-12)
    late = r.t >= 80.0
    expected = 1.0 / math.sqrt((k - 1.0) ** 2 + 0.5 ** 2)
    assert np.max(np.abs(r["x.out"][late])) == pytest.approx(expected, rel=1e-3)


def test_block_parameter_override_and_expression_override():
    d = blocksim.load(diagram_path("msd.yaml"), {"acc.gain": "2 / m", "m": 4.0})
    assert float(d.blocks["acc"].gain) == 0.5       # 2 / m with m overridden to 4
    assert d.parameters["wn"] == 1.0                # sqrt(4 / 4)


def test_diagram_file_rebuilds_fresh_diagrams():
    f = DiagramFile(diagram_path("msd.yaml"))
    a, b = f.build({"c": 1.0}), f.build()
    assert float(a.blocks["c"].gain) == 1.0 and float(b.blocks["c"].gain) == 0.5
    assert a.blocks["x"] is not b.blocks["x"]


def test_two_lags_inline_subsystem_used_twice_matches_the_analytic_step_response():
    d = blocksim.load(diagram_path("two_lags.yaml"))
    assert float(d.blocks["lag1"].blocks["rate"].gain) == 2.0     # 1 / tau1
    assert float(d.blocks["lag2"].blocks["rate"].gain) == 0.5     # 1 / tau2
    assert d.blocks["lag2"].parameters == {"tau": 2.0}
    r = simulate(d, output_times=np.linspace(0, 12, 121))
    s = np.clip(r.t - 1.0, 0.0, None)          # time since the step at 1 s
    t1, t2 = 0.5, 2.0
    y1 = 1 - np.exp(-s / t1)
    # two lags in cascade: 1 - (t1 e^{-s/t1} - t2 e^{-s/t2}) / (t1 - t2)
    y2 = 1 - (t1 * np.exp(-s / t1) - t2 * np.exp(-s / t2)) / (t1 - t2)
    np.testing.assert_allclose(r["lag1.y"], y1, atol=1e-6)
    np.testing.assert_allclose(r["lag2.y"], y2, atol=1e-6)
    np.testing.assert_allclose(r["lag2/state.out"], y2, atol=1e-6)   # a path in `log`


def test_connection_from_a_signal_inside_a_subsystem():
    # `lag1/rate -> probe`: the Scope reads rate = (u - y1)/tau1 = e^{-s/t1}/t1 after the step
    d = blocksim.load(diagram_path("two_lags.yaml"))
    r = simulate(d)
    t, v = r.time_of("lag1_rate"), r["lag1_rate"]
    after = t > 1.0 + 1e-6      # the event time itself is recorded before and after the step
    np.testing.assert_allclose(v[after], np.exp(-(t[after] - 1.0) / 0.5) / 0.5, atol=1e-5)


def motor_pi_reference(J=0.01, b=0.1, K=0.01, R=1.0, L=0.5, Kp=100.0, Ki=200.0):
    """The PI-controlled DC motor of motor_pi.yaml written as one ODE for scipy."""
    def rhs(t, s, r):
        z, i, w = s
        e = r - w
        v = Kp * e + Ki * z
        return [e, (v - R * i - K * w) / L, (K * i - b * w) / J]
    # the set-point steps from 0 to 1 rad/s at 0.5 s; before it everything stays at rest
    sol = solve_ivp(rhs, (0.5, 3.0), [0.0, 0.0, 0.0], args=(1.0,), rtol=1e-10, atol=1e-12,
                    dense_output=True)
    return sol.sol


@pytest.mark.parametrize("J", [0.01, 0.02])
def test_included_motor_file_matches_scipy_with_passed_and_overridden_parameters(J):
    overrides = {} if J == 0.01 else {"motor.J": J}
    d = blocksim.load(diagram_path("motor_pi.yaml"), overrides)
    motor = d.blocks["motor"]
    assert motor.parameters["J"] == J and motor.parameters["b"] == 0.1
    assert float(motor.blocks["inv_J"].gain) == pytest.approx(1 / J)
    times = np.linspace(0.6, 3.0, 25)
    r = simulate(d, output_times=times)
    ref = motor_pi_reference(J=J)(times)
    np.testing.assert_allclose(r["motor.omega"], ref[2], atol=1e-6)
    np.testing.assert_allclose(r["motor.current"], ref[1], atol=1e-5)


def test_sampled_p_controller_follows_the_exact_discretisation():
    d = blocksim.load(diagram_path("sampled_p.yaml"))
    tau, K, Kp, Ts, ref = 1.0, 2.0, 1.5, 0.25, 1.0
    n = np.arange(21)
    r = simulate(d, output_times=n * Ts)
    a = math.exp(-Ts / tau)
    y = [0.0]
    for _ in n[1:]:       # plant driven by the held u = Kp (r - y[n]) over one period
        y.append(a * y[-1] + (1 - a) * K * Kp * (ref - y[-1]))
    np.testing.assert_allclose(r["y.out"], y, atol=1e-7)
    # the closed loop settles at K Kp / (1 + K Kp) = 0.75
    assert r["y.out"][-1] == pytest.approx(0.75, abs=1e-3)


def test_parameters_expressions_arrays_and_constants(tmp_path):
    path = write(tmp_path, "arr.yaml", """
        parameters:
          n: 3
          w: 2 * pi
          v: [1, 2, n]
          half: v / 2
        blocks:
          src: {type: Constant, value: "half * sqrt(4)"}
          g:   {type: Gain, gain: [[1, 0, 0], [0, "w", 0], [0, 0, 1]], multiplication: matrix}
          sink: {type: Terminator}
        connections:
          - src -> g -> sink
        """)
    d = blocksim.load(path)
    np.testing.assert_array_equal(d.parameters["v"], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(d.blocks["src"].value, [1.0, 2.0, 3.0])   # v/2 * 2
    assert d.blocks["g"].gain[1, 1] == pytest.approx(2 * math.pi)
    assert d.blocks["g"].multiplication == "matrix"        # Text: a literal, not evaluated
    r = simulate(d, t_final=1.0, solver="rk4", dt=0.5)
    np.testing.assert_allclose(r["g.out"][-1], [1.0, 4 * math.pi, 3.0])


def test_block_and_parameter_may_share_a_name_and_chains_fan_out(tmp_path):
    path = write(tmp_path, "fan.yaml", """
        parameters: {k: 3.0}
        blocks:
          one: {type: Constant, value: 1.0}
          k: {type: Gain, gain: k}
          a: {type: Terminator}
          b: {type: Terminator}
        connections:
          - one -> k -> a, b
          - {from: one, to: [b]}
        """)
    with pytest.raises(blocksim.BlocksimError):   # b is driven twice: the engine refuses
        blocksim.load(path).compile()
    text = open(path).read().replace("  - {from: one, to: [b]}\n", "")
    open(path, "w").write(text)
    d = blocksim.load(path)
    assert [(w.src, w.dst) for w in d.wires] == [("one", "k"), ("k", "a"), ("k", "b")]


def test_file_path_parameters_resolve_from_the_diagram_file(tmp_path):
    from blocksim import Block, FilePath, Param
    from blocksim.registry import register

    @register
    class LoaderTestFileReader(Block):
        """Outputs the length of a file's name (exercise the FilePath kind)."""
        file = Param(FilePath(), "", "a file")

        def setup(self):
            self.add_output("out", shape=())

        def outputs(self, t, u, x, d):
            return float(len(self.file))

    sub = tmp_path / "sub"
    sub.mkdir()
    path = write(sub, "f.yaml", """
        blocks:
          r: {type: LoaderTestFileReader, file: data/table.csv}
        """)
    d = blocksim.load(path)
    assert d.blocks["r"].file == str(sub / "data" / "table.csv")
    out = tmp_path / "copy.yaml"
    blocksim.dump(d, out)
    assert "file: sub/data/table.csv" in out.read_text()    # relative to the new file
    assert blocksim.load(out).blocks["r"].file == str(sub / "data" / "table.csv")
