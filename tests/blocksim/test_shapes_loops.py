"""Shape inference through loops: shapes the parameters fix come first, wrong guesses are redone.

Expected values: the closed loops are linear ODEs x' = M x, whose solution is
expm(M t) x0 (scipy.linalg.expm, an independent implementation).
"""

import textwrap

import numpy as np
import pytest
import scipy.linalg

import blocks
from blocksim import Diagram, ShapeError, load, simulate

A = np.array([[0.0, 1.0], [-2.0, -0.3]])
B = np.array([[0.0], [1.0]])
K = np.array([[3.0, 1.0]])
X0 = np.array([1.0, -0.5])
T = 2.0
TIGHT = dict(solver="rk45", rtol=1e-10, atol=1e-12)


def expm_solution(M, x0, t=T):
    return scipy.linalg.expm(M * t) @ x0


def state_feedback_diagram():
    """u = −K x around StateSpace(A, B, C = I, x0): no block but C and x0 fixes a shape."""
    d = Diagram("state_feedback")
    d.add("K", blocks.Gain(-K, multiplication="matrix"))       # declared first on purpose
    d.add("plant", blocks.StateSpace(A=A, B=B, C=np.eye(2), x0=X0))
    d.connect("plant", "K")
    d.connect("K", "plant")
    return d


def test_state_feedback_through_statespace_matches_expm():
    r = simulate(state_feedback_diagram(), t_final=T, **TIGHT)
    assert r["plant.out"].shape[1:] == (2,)
    np.testing.assert_allclose(r["plant.out"][-1], expm_solution(A - B @ K, X0), atol=1e-8)


def test_state_feedback_through_demux_and_mux_matches_expm():
    """Two inputs (B is 2×2), each fed back through its own scalar gain, demuxed and muxed:
    today's Mux saw one input and guessed (1,)."""
    B2 = np.eye(2)
    k1, k2 = 2.0, 0.7
    d = Diagram("mux_feedback")
    d.add("mux", blocks.Mux(2))
    d.add("g1", blocks.Gain(-k1))
    d.add("g2", blocks.Gain(-k2))
    d.add("split", blocks.Demux(2))
    d.add("plant", blocks.StateSpace(A=A, B=B2, C=np.eye(2), x0=X0))
    d.connect("plant", "split")
    d.connect("split.out1", "g1")
    d.connect("split.out2", "g2")
    d.connect("g1", "mux.in1")
    d.connect("g2", "mux.in2")
    d.connect("mux", "plant")
    r = simulate(d, t_final=T, **TIGHT)
    np.testing.assert_allclose(r["plant.out"][-1], expm_solution(A - np.diag([k1, k2]), X0),
                               atol=1e-8)


def oscillator_diagram(mux_first: bool):
    """x1' = x2, x2' = −x1 written as Fcn("u[1]"), Fcn("-u[0]") of Mux(x1, x2)."""
    d = Diagram("oscillator")
    names = ["mux", "x1", "x2"] if mux_first else ["x1", "mux", "x2"]
    make = {"mux": lambda: blocks.Mux(2), "x1": lambda: blocks.Integrator(1.0),
            "x2": lambda: blocks.Integrator(0.0)}
    for name in names:
        d.add(name, make[name]())
    d.add("f1", blocks.Fcn("u[1]"))
    d.add("f2", blocks.Fcn("-u[0]"))
    d.connect("x1", "mux.in1")
    d.connect("x2", "mux.in2")
    d.connect("mux", "f1", "f2")
    d.connect("f1", "x1")
    d.connect("f2", "x2")
    return d


@pytest.mark.parametrize("mux_first", [False, True])
def test_muxed_fcn_oscillator_matches_expm(mux_first):
    """With x1 first, the first guess is the Mux's (1,) from its one known input, which
    makes u[1] fail: it must be undone, not reported. With the Mux first its own default
    (0,) is tried first and fails the same way."""
    r = simulate(oscillator_diagram(mux_first), t_final=T, **TIGHT)
    assert r["mux.out"].shape[1:] == (2,)
    expected = expm_solution(np.array([[0.0, 1.0], [-1.0, 0.0]]), np.array([1.0, 0.0]))
    np.testing.assert_allclose(r["mux.out"][-1], expected, atol=1e-8)
    np.testing.assert_allclose(expected, [np.cos(T), -np.sin(T)], atol=1e-12)


def write(tmp_path, text):
    path = tmp_path / "loop.yaml"
    path.write_text(textwrap.dedent(text))
    return str(path)


def test_state_feedback_from_a_file_matches_expm(tmp_path):
    path = write(tmp_path, """
        blocks:
          K: {type: Gain, gain: [[-3.0, -1.0]], multiplication: matrix}
          plant: {type: StateSpace, A: [[0.0, 1.0], [-2.0, -0.3]], B: [[0.0], [1.0]],
                  C: [[1.0, 0.0], [0.0, 1.0]], x0: [1.0, -0.5]}
        connections:
          - plant -> K
          - K -> plant
        """)
    r = simulate(load(path), t_final=T, **TIGHT)
    np.testing.assert_allclose(r["plant.out"][-1], expm_solution(A - B @ K, X0), atol=1e-8)


def test_muxed_fcn_oscillator_from_a_file_matches_expm(tmp_path):
    path = write(tmp_path, """
        blocks:
          mux: {type: Mux, inputs: 2}
          x1: {type: Integrator, x0: 1.0}
          x2: {type: Integrator, x0: 0.0}
          f1: {type: Fcn, expression: "u[1]"}
          f2: {type: Fcn, expression: "-u[0]"}
        connections:
          - x1 -> mux.in1
          - x2 -> mux.in2
          - mux -> f1, f2
          - f1 -> x1
          - f2 -> x2
        """)
    r = simulate(load(path), t_final=T, **TIGHT)
    np.testing.assert_allclose(r["mux.out"][-1], [np.cos(T), -np.sin(T)], atol=1e-8)


def test_loop_entered_by_a_vector_takes_its_shape():
    """x' = u − x with u a 3-vector and a scalar x0: the Sum's known input decides (3,)."""
    d = Diagram("vector_lag")
    d.add("u", blocks.Constant([1.0, 2.0, 3.0]))
    d.add("e", blocks.Sum("+-"))
    d.add("x", blocks.Integrator(0.0))
    d.connect("u", "e.in1")
    d.connect("x", "e.in2")
    d.connect("e", "x")
    r = simulate(d, t_final=1.0, **TIGHT)
    np.testing.assert_allclose(r["x.out"][-1], np.array([1.0, 2.0, 3.0]) * (1 - np.exp(-1.0)),
                               atol=1e-9)


def test_loop_with_no_consistent_shape_is_reported_once_every_guess_failed():
    d = Diagram("bad")
    d.add("x", blocks.Integrator(0.0))
    d.add("f", blocks.Fcn("u[2]"))
    d.connect("x", "f")
    d.connect("f", "x")
    with pytest.raises(ShapeError) as err:
        d.compile()
    text = str(err.value)
    assert text.startswith("cannot infer the shapes in the loop through 'x', 'f': no guess "
                           "fits; taking 'x.out' as () leads to: block 'f' (Fcn): Fcn: cannot "
                           "evaluate 'u[2]' for an input of shape ()")
    assert text.endswith("Give one block in the loop an explicit shape (e.g. an initial "
                         "condition of the right size)")


def test_loop_of_shape_copying_blocks_defaults_to_scalars():
    """x' = −x with nothing giving a shape: the Integrator's scalar x0 decides ()."""
    d = Diagram("lag")
    d.add("g", blocks.Gain(-1.0))
    d.add("x", blocks.Integrator(2.0))
    d.connect("x", "g")
    d.connect("g", "x")
    r = simulate(d, t_final=1.0, **TIGHT)
    assert r["x.out"].shape == (len(r.t),)
    assert r["x.out"][-1] == pytest.approx(2.0 * np.exp(-1.0), abs=1e-9)


def test_matrix_gain_fixes_the_shape_of_an_integrator_loop():
    """x' = M x with a scalar x0 (broadcast): the matrix gain's rows fix (2,), no guess."""
    M = np.array([[-1.0, 2.0], [-2.0, -1.0]])
    d = Diagram("matrix_loop")
    d.add("x", blocks.Integrator(1.0))
    d.add("M", blocks.Gain(M, multiplication="matrix"))
    d.connect("x", "M")
    d.connect("M", "x")
    r = simulate(d, t_final=T, **TIGHT)
    np.testing.assert_allclose(r["x.out"][-1], expm_solution(M, np.ones(2)), atol=1e-8)


def test_a_loop_takes_the_shape_an_input_it_feeds_declares():
    """x' = −x with a scalar x0 feeding a TransportDelay whose input is declared (3,):
    the declared shape is the first guess, so x is a 3-vector, each e^−t."""
    d = Diagram("demanded")
    d.add("x", blocks.Integrator(1.0))
    d.add("g", blocks.Gain(-1.0))
    d.add("delay", blocks.TransportDelay(delay=0.1, initial_output=[0.0, 0.0, 0.0]))
    d.add("t", blocks.Terminator())
    d.connect("x", "g", "delay")
    d.connect("g", "x")
    d.connect("delay", "t")
    r = simulate(d, t_final=1.0, **TIGHT)
    np.testing.assert_allclose(r["x.out"][-1], np.full(3, np.exp(-1.0)), atol=1e-9)
