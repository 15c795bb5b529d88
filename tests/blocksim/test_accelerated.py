"""The accelerated mode (issue 17): the same diagrams run in both modes on the same solver
give the same Result. The expected values are the normal mode's (the reference, every
other test checks it against analytic solutions); agreement is to 1e-10 relative for
fixed-step runs, as the issue asks. Diagrams are small: each structure compiles once
per machine (the disk cache), and the blocks' kernels once per process."""

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import blocks
from blocks.control import Accommodation
from blocksim import Block, BlocksimError, BlocksimWarning, Diagram, load, simulate

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))
from lag_chain import build as lag_chain  # noqa: E402
from msd_api import build as build_msd  # noqa: E402
from mode_check import assert_same, both  # noqa: E402


def test_mass_spring_damper_api_rk4():
    normal, accelerated = both(build_msd(), t_final=5.0, solver="rk4", dt=1e-3)
    assert_same(normal, accelerated)
    assert accelerated.stats["steps"] == normal.stats["steps"] == 5000


def test_mass_spring_damper_file_rk4():
    model = load(str(ROOT / "diagrams" / "msd.yaml")).compile()
    normal, accelerated = both(model, t_final=5.0, solver="rk4", dt=1e-3)
    assert_same(normal, accelerated)


def test_mass_spring_damper_variable_step_same_steps():
    # scipy's RK45 over the compiled RHS: the same steps, to rounding
    normal, accelerated = both(build_msd(), t_final=5.0, solver="rk45", rtol=1e-8)
    assert accelerated.stats["steps"] == normal.stats["steps"]
    assert_same(normal, accelerated, rtol=1e-9)


# slow: its own compile (~5 s of CPU cold); a compiled diagram equal to the normal one is
# test_mass_spring_damper_api_rk4's, a `log=` subset test_a_scope_records_the_same_points'
@pytest.mark.slow
def test_lag_chain_rk4():
    # 10 lags (21 blocks; each call site costs numba ~40 ms to compile: the benchmark
    # runs the 50-lag chain)
    normal, accelerated = both(lag_chain(10), t_final=1.0, solver="rk4", dt=1e-3,
                               log=["x0.out", "x9.out"])
    assert_same(normal, accelerated)
    # and the physics: the first lag is 1 − e^−t (rk4's error at dt = 1 ms is ~1e-14)
    assert accelerated["x0.out"][-1] == pytest.approx(1 - np.exp(-1.0), rel=1e-10)


# slow: its own compile (~9 s of CPU cold); in the fast tier Mux's and Demux's kernels
# are checked compiled against Python (tests/blocks/test_kernels_routing.py), that they
# leave nothing to Python (test_every_block_accelerated.py), and a sampled signal in the
# native segment (test_accelerated_grid.py::test_a_grid_with_a_sample_rate_block)
@pytest.mark.slow
def test_mux_and_demux_kernels_chosen_by_the_shapes_at_a_sample_rate(recwarn):
    # Sine → ZOH (50 ms) → Demux(3) → Mux(3) → Gain: every block compiled (no fallback
    # warning), the sampled vector through unchanged: out = 2·(sin t, 2 sin t, 3 sin t)
    d = Diagram("routes")
    d.add("s", blocks.Sine(amplitude=[1.0, 2.0, 3.0], frequency=1.0))
    d.add("zoh", blocks.ZeroOrderHold(sample_time=0.05))
    d.add("split", blocks.Demux(split=3))
    d.add("join", blocks.Mux(inputs=3))
    d.add("g", blocks.Gain(2.0))
    d.connect("s", "zoh")
    d.connect("zoh", "split")
    for i in (1, 2, 3):
        d.connect(f"split.out{i}", f"join.in{i}")
    d.connect("join", "g")
    d.add("i", blocks.Integrator(0.0))    # a continuous state, for the native steps
    d.connect("s", "i")
    normal, accelerated = both(d, t_final=1.0, solver="rk4", dt=1e-3)
    assert_same(normal, accelerated)
    assert not [w for w in recwarn if issubclass(w.category, BlocksimWarning)]
    t_hit = np.floor(accelerated.t[-1] / 0.05 + 1e-9) * 0.05
    np.testing.assert_allclose(accelerated["g.out"][-1], 2 * np.sin(t_hit) * np.array([1, 2, 3]),
                               rtol=1e-12)


# ---- engine paths, with blocks whose kernels are written here ---------------------------

def held_out(t, u, x, d):
    return d


def sampled_value(t, u, x, d):
    return u[0]


class Sampler(Block):
    """A unit delay at 0.05 s with a kernel for its output (its update runs in Python):
    the output is the input sampled at the hit before the last one."""

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape=(), feedthrough=False)
        self.add_discrete_state(0.0)
        self.set_sample_time(0.05)
        self.add_kernel("outputs", held_out)
        self.add_kernel("update", sampled_value)


def sampled_lag():
    """A lag following a sampled sine: discrete state, held outputs, sample hits."""
    d = Diagram("sampled")
    d.add("src", blocks.Sine(frequency=3.0))
    d.add("hold", Sampler())
    d.add("lag", blocks.Integrator())
    d.add("err", blocks.Sum("+-"))
    d.connect("src", "hold")
    d.connect("hold", "err.in1")
    d.connect("lag", "err.in2")
    d.connect("err", "lag")
    return d


def test_a_discrete_block_and_its_sample_hits():
    d = sampled_lag()
    normal, accelerated = both(d, t_final=1.0, solver="rk4", dt=1e-3)
    assert_same(normal, accelerated)
    # at t = 0.98 s the output is the sample the update took at the hit t = 0.90 s
    assert accelerated["hold.out"][980] == pytest.approx(np.sin(3 * 0.90), rel=1e-12)


def sign_modes(t, u, x, d, m):
    return 1.0 if u[0] >= 0 else -1.0


def sign_out(t, u, x, d, m):
    return m


def sign_crossing(t, u, x, d, m):
    return np.asarray(u[0], dtype=np.float64).ravel()


class Sign(Block):
    """sign(in) as a mode, its switch located by a zero crossing: all three kernels."""

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape=())
        self.add_modes(1.0)
        self.add_zero_crossings(1, "either")
        self.add_kernel("modes", sign_modes)
        self.add_kernel("outputs", sign_out)
        self.add_kernel("zero_crossings", sign_crossing)


def switching(sign=None):
    """y' = sign(1 − t): y = t, then 2 − t after the crossing at t = 1 s."""
    d = Diagram("switching")
    d.add("slope", blocks.Constant(-1.0))
    d.add("s", blocks.Integrator(x0=1.0))
    d.add("sign", sign or Sign())
    d.add("y", blocks.Integrator())
    d.connect("slope", "s")
    d.connect("s", "sign")
    d.connect("sign", "y")
    return d


def test_a_zero_crossing_and_a_mode():
    normal, accelerated = both(switching(), t_final=2.0, solver="rk4", dt=0.01)
    assert_same(normal, accelerated)
    assert accelerated.stats["event_times"] == normal.stats["event_times"]
    assert accelerated.stats["event_times"] == pytest.approx([1.0], abs=1e-9)
    assert accelerated["y.out"][-1] == pytest.approx(0.0, abs=1e-9)   # 2 − 2


def test_a_second_diagram_runs_natively_through_the_same_segment():
    """The stepping loop is one compiled function for every diagram; numba refuses a
    diagram whose passes' types differ from the last one's (variable_step.call_native)
    until it is compiled for them: the switching diagram after the MSD must still run its
    steps natively, not fall back to the Python loop."""
    simulate(build_msd(), t_final=0.1, solver="rk4", dt=1e-3, mode="accelerated")
    accelerated = simulate(switching(), t_final=2.0, solver="rk4", dt=0.01, mode="accelerated")
    assert accelerated.stats["native_steps"] > 0


def test_a_segment_refused_before_it_runs_leaves_the_normal_modes_result(monkeypatch):
    """If the compiled segment is refused at its call (before it sets its progress and
    modes buffers), the Python loop takes every step with the compiled passes: the modes
    must stay the run's own, so the result is the normal mode's (a regression: the modes
    were restored from the uninitialised buffer, and sign.out read 8e-117 at the event)."""
    from blocksim.accelerated import variable_step
    real = variable_step.call_native

    def refuse_segment(fn, *args):
        if fn.__name__ == "segment":
            raise TypeError("refused at dispatch")
        return real(fn, *args)

    monkeypatch.setattr(variable_step, "call_native", refuse_segment)
    normal, accelerated = both(switching(), t_final=2.0, solver="rk4", dt=0.01)
    assert accelerated.stats["native_steps"] == 0
    assert_same(normal, accelerated)


def pair_out(t, u, x, d):
    return 1.0 * x, 2.0 * x   # a vector output as a tuple (as a hydraulic chamber's cavities)


def pair_rates(t, u, x, d):
    return -x


class Pair(Block):
    """x' = −x with the output (x, 2x), its kernel returning a tuple."""

    def setup(self):
        self.add_output("out", shape=(2,), feedthrough=False)
        self.add_continuous_state(1.0)
        self.add_kernel("outputs", pair_out)
        self.add_kernel("derivatives", pair_rates)


def test_a_kernel_returning_its_vector_output_as_a_tuple_compiles():
    d = Diagram("pair")
    d.add("p", Pair())
    normal, accelerated = both(d, t_final=1.0, solver="rk4", dt=0.01)
    assert accelerated.stats["mode"] == "accelerated"   # the finiteness check sums a tuple
    assert_same(normal, accelerated)
    # x = e^(−t): rk4 at 0.01 s is within 1e-9 of it
    assert accelerated["p.out"][-1] == pytest.approx([np.exp(-1.0), 2 * np.exp(-1.0)], rel=1e-9)


class Doubler(Block):
    """A user's block without a kernel: its method runs in Python in both modes."""

    def setup(self):
        self.add_input("in")
        self.add_output("out")

    def outputs(self, t, u, x, d):
        return 2.0 * u[0]


def test_a_block_without_kernel_is_called_back_with_a_warning():
    d = Diagram("user")
    d.add("src", blocks.Sine())
    d.add("twice", Doubler())
    d.add("y", blocks.Integrator())
    d.connect("src", "twice")
    d.connect("twice", "y")
    normal = simulate(d, t_final=1.0, solver="rk4", dt=0.01)
    with pytest.warns(BlocksimWarning) as caught:
        accelerated = simulate(d, t_final=1.0, solver="rk4", dt=0.01, mode="accelerated")
    assert [str(w.message) for w in caught] == [
        "accelerated mode: block 'twice' (Doubler) output out has no kernel (block contract "
        "point 11): it runs in Python, called back from the compiled code at every "
        "evaluation, at the normal mode's cost plus about 5 µs a call"]
    assert_same(normal, accelerated)
    # ∫ 2 sin = 2 (1 − cos t)
    assert accelerated["y.out"][-1] == pytest.approx(2 * (1 - np.cos(1.0)), rel=1e-8)


def test_an_unknown_mode_is_refused():
    with pytest.raises(BlocksimError, match=r"^mode \(the execution mode\) must be 'normal' or "
                                            r"'accelerated', got 'fast'$"):
        simulate(build_msd(), t_final=1.0, mode="fast")


def test_the_generated_module_goes_through_the_safe_code_cache(tmp_path, monkeypatch):
    """The module is written stamped (sha256) into a private folder, and an altered file
    is written anew, never run (the rules of blocksim/compiler/code_cache.py)."""
    from blocksim.accelerated import program
    from blocksim.compiler import code_cache
    monkeypatch.setenv("BLOCKSIM_CACHE", str(tmp_path))
    monkeypatch.setattr(program, "_loaded", {})
    first = program.AcceleratedProgram(build_msd().compile())
    folder = tmp_path / "accelerated"
    [path] = folder.glob("m_*.py")
    assert oct(folder.stat().st_mode & 0o777) == "0o700"
    assert oct(path.stat().st_mode & 0o777) == "0o600"
    assert code_cache.read_verified(path).startswith("# blocksim accelerated model")
    assert first.module.minor._cache.cache_path == str(folder / "numba")   # checked too
    path.write_text(path.read_text() + "raise SystemExit('planted')\n")
    assert code_cache.read_verified(path) is None
    monkeypatch.setattr(program, "_loaded", {})
    with pytest.warns(BlocksimWarning, match=r"could not be used \(its content does not "
                                             r"match its sha256 stamp\): written anew"):
        program.AcceleratedProgram(build_msd().compile())   # does not run the planted line
    assert "planted" not in path.read_text()


@pytest.mark.slow
def test_a_second_process_loads_the_compiled_code(tmp_path):
    """The disk cache: the first process compiles, the second finds the module (owner,
    mode and sha256 checked) and numba's machine code, and compiles nothing."""
    script = ("import sys; sys.path.insert(0, 'examples'); from msd_api import build; "
              "from blocksim import simulate; "
              "r = simulate(build(), t_final=0.01, solver='rk4', dt=1e-3, mode='accelerated', "
              "progress=True); "
              "print(r.stats['mode'], r.stats['compiled'])")
    env = dict(os.environ, BLOCKSIM_CACHE=str(tmp_path))
    runs = [subprocess.run([sys.executable, "-c", script], cwd=ROOT, env=env,
                           capture_output=True, text=True, check=True) for _ in range(2)]
    assert [r.stdout.strip() for r in runs] == ["accelerated True", "accelerated False"]
    # the first run says so on the progress line; the second has nothing to compile
    assert "blocksim: compiling 'msd' for the accelerated mode" in runs[0].stderr
    assert "compiling" not in runs[1].stderr
    folder = tmp_path / "accelerated"
    assert oct(folder.stat().st_mode & 0o777) == "0o700"
    assert any((folder / "numba").glob("*.nbc"))


def commanded_path():
    """A tip velocity commanded by the HAT's Accommodation (a library kernel whose
    fingerprint moved after its first compile), integrated."""
    d = Diagram("commanded")
    d.add("human", blocks.Constant(np.array([1.0, 2.0, 3.0])))
    d.add("load", blocks.Constant(np.array([0.0, 0.0, -200.0])))
    d.add("acc", Accommodation(amplification=100.0, admittance=1e-3))
    d.add("tip", blocks.Integrator(x0=np.zeros(3)))
    d.connect("human", "acc.human_force")
    d.connect("load", "acc.load_force")
    d.connect("acc", "tip")
    return d


def test_a_second_run_in_the_same_process_compiles_nothing(tmp_path, monkeypatch):
    """In a cold cache the first run compiles; a second run of the same diagram in the
    same process finds the same modules (same key) and compiles no new signature: the
    key (the kernels' fingerprints) does not depend on what the first run's compile
    left in memory (it did: marshal's bytes depend on reference counts, and numba's
    compile of the helper holds its constants)."""
    from blocksim.accelerated import program
    monkeypatch.setenv("BLOCKSIM_CACHE", str(tmp_path))
    monkeypatch.setattr(program, "_loaded", {})
    first = simulate(commanded_path(), t_final=0.05, solver="rk4", dt=1e-3, mode="accelerated")
    assert first.stats["compiled"] is True
    modules, signatures = dict(program._loaded), compiled_signatures()
    # the passes, their step end, the segment and no_updates (the last two: every diagram's)
    assert len(modules) == 4
    second = simulate(commanded_path(), t_final=0.05, solver="rk4", dt=1e-3, mode="accelerated")
    assert second.stats["compiled"] is False
    assert program._loaded == modules
    assert compiled_signatures() == signatures
    np.testing.assert_array_equal(second["tip.out"], first["tip.out"])
    # ẋ = K_a (α F_human + F_load) = 1e-3·(100·(1, 2, 3) + (0, 0, −200)) = (0.1, 0.2, 0.1) m/s
    np.testing.assert_allclose(first["tip.out"][-1], [0.005, 0.010, 0.005], rtol=1e-12)


def compiled_signatures() -> dict:
    """Every compiled function of this process's accelerated modules and kernels, with
    the signatures numba compiled it for."""
    from blocksim.accelerated import kernels, program
    found = {(id(f), f.__name__): list(f.signatures) for f in kernels._jitted.values() if f}
    for module in program._loaded.values():
        for name, value in vars(module).items():
            if hasattr(value, "signatures"):
                found[(module.__name__, name)] = list(value.signatures)
    return found


def _scaled(v):
    return 2.5 * v + 0.125


def test_a_kernel_fingerprint_does_not_depend_on_reference_counts():
    """marshal writes an object with one reference differently from a shared one, so
    its bytes for one code object change when something else holds its constants; the
    fingerprint (the cache key) must not."""
    import marshal

    from blocksim.accelerated.kernels import fingerprint
    code = _scaled.__code__
    before, key = marshal.dumps(code), fingerprint(_scaled)
    held = [code.co_code, code.co_consts, code.co_names, code.co_varnames, *code.co_consts]
    assert marshal.dumps(code) != before   # the cause: marshal's bytes moved
    assert fingerprint(_scaled) == key
    assert held


def halved_output(t, u, x, d):
    return 0.5 * u[0]


class Halved(Block):
    """0.5·u by a kernel no other test compiles (its compile happens here)."""

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape=())
        self.add_kernel("outputs", halved_output)


def test_a_source_of_the_time_alone_is_evaluated_once_per_time(monkeypatch):
    # source.py's time_only: a vector Sine feeding an integrator under radau (whose
    # finite-difference Jacobian and Newton iterations evaluate the derivatives many
    # times at one time) keeps its last times and values in H; the expected run is the
    # same diagram with the value computed at every evaluation: the same bits
    from blocksim.accelerated import program, source

    def forced():
        d = Diagram("forced")
        d.add("u", blocks.Sine(amplitude=[1.0, 2.0], frequency=[3.0, 0.5]))
        d.add("x", blocks.Integrator(x0=[0.0, 1.0]))
        d.add("k", blocks.Gain(gain=-40.0))
        d.add("s", blocks.Sum(signs="++"))
        d.connect("u", "s.in1")
        d.connect("x", "k")
        d.connect("k", "s.in2")
        d.connect("s", "x")
        d.add("v", blocks.Sine(amplitude=0.5, frequency=7.0))   # a scalar output too
        d.add("y", blocks.Integrator())
        d.connect("v", "y")
        return d
    options = dict(t_final=2.0, solver="radau", rtol=1e-8, atol=1e-10, mode="accelerated",
                   log=["x.out", "u.out", "y.out", "v.out"])
    model = forced().compile()
    cached = simulate(model, **options)
    assert sorted(program.AcceleratedProgram.of(model).program.time_slots) == \
        sorted([model.block("u").index, model.block("v").index])
    monkeypatch.setattr(source, "time_only", lambda model, task: False)
    every = simulate(forced(), **options)
    assert cached.stats["steps"] == every.stats["steps"]
    assert np.array_equal(cached.t, every.t)
    for name in ("x.out", "u.out", "y.out", "v.out"):
        assert np.array_equal(cached[name], every[name])


def test_a_compiled_slice_of_another_shape_raises_numbas_plain_value_error():
    # shape_errors.py: once the accelerated mode has compiled, numba's CPU error for a
    # slice assigned from an array of another shape is its generic target's (a fixed
    # message, cheap to compile) instead of the one that formats both shapes; numpy's
    # own message is the normal mode's, which a failing compiled pass falls back to
    from numba import njit

    from blocksim.accelerated import shape_errors
    simulate(build_msd(), t_final=0.01, solver="rk4", dt=1e-3, mode="accelerated")

    @njit
    def assign(a, b):
        a[:] = b
        return a
    np.testing.assert_array_equal(assign(np.zeros(2), np.ones(2)), [1.0, 1.0])
    with pytest.raises(ValueError) as err:
        assign(np.zeros(2), np.ones(3))
    assert str(err.value) == shape_errors.MESSAGE


def test_llvm_optimises_less_only_while_the_passes_compile(tmp_path, monkeypatch):
    """The generated passes, and the kernels compiled on their way, are compiled at LLVM
    level program.LLVM_OPT; numba's setting is restored after (what it was before)."""
    from numba.core import config, event

    from blocksim.accelerated import program
    monkeypatch.setenv("BLOCKSIM_CACHE", str(tmp_path))
    monkeypatch.setattr(program, "_loaded", {})
    seen = []

    class Spy(event.Listener):
        def on_start(self, ev):
            if ev.data["dispatcher"].py_func.__name__ == "halved_output":
                seen.append(int(config.OPT))

        def on_end(self, ev):
            pass

    before = int(config.OPT)
    d = Diagram("halved")
    d.add("src", blocks.Constant(3.0))
    d.add("half", Halved())
    d.add("y", blocks.Integrator())
    d.connect("src", "half")
    d.connect("half", "y")
    with event.install_listener("numba:compile", Spy()):
        result = simulate(d, t_final=1.0, solver="rk4", dt=0.1, mode="accelerated")
    assert seen == [program.LLVM_OPT] and program.LLVM_OPT < before
    assert int(config.OPT) == before
    assert result["y.out"][-1] == pytest.approx(1.5, rel=1e-12)   # ∫ 0.5·3 dt over 1 s

# slow: its own compile (~8 s of CPU cold); in the fast tier a mode with its located
# crossing in the native segment is test_a_zero_crossing_and_a_mode's, the limited
# Integrator's kernels compiled against Python test_kernels_general.py's
@pytest.mark.slow
def test_a_limited_integrator():
    """x' = 2 up to the limit x = 1 at t = 0.5 s (a located crossing, a mode), then x
    rests there."""
    d = Diagram("limited")
    d.add("rate", blocks.Constant(2.0))
    d.add("x", blocks.Integrator(upper=1.0))
    d.connect("rate", "x")
    normal, accelerated = both(d, t_final=1.0, solver="rk4", dt=0.01)
    assert_same(normal, accelerated)
    assert accelerated.stats["event_times"] == pytest.approx([0.5], abs=1e-9)
    assert accelerated["x.out"][-1] == 1.0


class PythonSign(Block):
    """Sign with its callbacks as Python methods and no kernels."""

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape=())
        self.add_modes(1.0)
        self.add_zero_crossings(1, "either")

    def modes(self, t, u, x, d, m):
        return 1.0 if u[0] >= 0 else -1.0

    def outputs(self, t, u, x, d, m):
        return m

    def zero_crossings(self, t, u, x, d, m):
        return np.array([u[0]])


def test_modes_and_crossings_through_the_fallback():
    d = switching(PythonSign())
    normal = simulate(d, t_final=2.0, solver="rk4", dt=0.01)
    with pytest.warns(BlocksimWarning, match=r"^accelerated mode: block 'sign' \(PythonSign\) "
                                             r"output out; block 'sign' \(PythonSign\) modes; "
                                             r"block 'sign' \(PythonSign\) zero crossings "
                                             r"have no kernel"):
        accelerated = simulate(d, t_final=2.0, solver="rk4", dt=0.01, mode="accelerated")
    assert_same(normal, accelerated)
    assert accelerated.stats["event_times"] == pytest.approx([1.0], abs=1e-9)


def test_a_run_continues_from_an_accelerated_final_state():
    """Discrete state, held outputs and the continuous state carry over: two halves
    equal one run."""
    model = sampled_lag().compile()
    whole = simulate(model, t_final=1.0, solver="rk4", dt=1e-3)
    first = simulate(model, t_final=0.5, solver="rk4", dt=1e-3, mode="accelerated")
    second = simulate(model, t_final=1.0, solver="rk4", dt=1e-3, mode="accelerated",
                      initial_state=first.final_state)
    assert second["lag.out"][-1] == pytest.approx(whole["lag.out"][-1], rel=1e-10)
    assert second.final_state.d == pytest.approx(whole.final_state.d, rel=1e-12)


def test_members_that_differ_in_values_share_the_compiled_code():
    """A study's members: the generated module holds positions of parameters, not their
    values, so another stiffness reuses the same compiled functions — and still gives
    its own answer (the normal mode's for that stiffness)."""
    from blocksim.accelerated.program import AcceleratedProgram
    soft, stiff = build_msd(k=4.0).compile(), build_msd(k=9.0).compile()
    assert AcceleratedProgram(soft).module is AcceleratedProgram(stiff).module
    normal, accelerated = both(stiff, t_final=2.0, solver="rk4", dt=1e-3)
    assert_same(normal, accelerated)
    assert accelerated["x.out"][-1] != simulate(soft, t_final=2.0, solver="rk4", dt=1e-3,
                                                mode="accelerated")["x.out"][-1]


def test_a_scope_records_the_same_points():
    """Scope logs (every 3rd point) through the native steps and the loop's own."""
    d = Diagram("scoped")
    d.add("src", blocks.Sine(frequency=2.0))
    d.add("y", blocks.Integrator())
    d.add("scope", blocks.Scope(name="seen", decimation=3))
    d.connect("src", "y")
    d.connect("y", "scope")
    normal, accelerated = both(d, t_final=0.5, solver="rk4", dt=0.01, log=["y.out"])
    times, values = accelerated.logs["seen"]
    np.testing.assert_array_equal(times, normal.logs["seen"][0])
    np.testing.assert_allclose(values, normal.logs["seen"][1], rtol=1e-10)
    np.testing.assert_allclose(times, np.arange(0, 51, 3) * 0.01, rtol=1e-12)  # every 3rd step
    # ∫ sin 2t = (1 − cos 2t)/2
    np.testing.assert_allclose(values, (1 - np.cos(2 * times)) / 2, rtol=0, atol=1e-9)


def _plus_one(v):
    return v + 1.0


def _offset(v):
    return v + 2.0 + 0.0 * (object() is None)   # object(): numba cannot compile this body


def _offset_compiled(v):
    return v + 2.0


def with_helpers(t, u, x, d):
    return _plus_one(u[0]) + _offset(u[0])


def test_kernel_helpers_compiled_with_it_or_left_to_numba():
    """A plain helper is compiled with the kernel; one numba already knows (a user's
    `overload` or `register_jitable`) keeps numba's implementation (here the only one
    numba can compile)."""
    from numba.extending import overload

    from blocksim.accelerated.kernels import jitted

    @overload(_offset)
    def _implementation(v):
        return _offset_compiled

    assert jitted(with_helpers)(0.0, (1.5,), None, None) == (1.5 + 1.0) + (1.5 + 2.0)


def test_a_kernel_from_a_module_made_from_source_is_importable_by_name():
    """numba's disk cache names each callee's module; the robotics code cache makes its
    modules from source, outside sys.modules: such a kernel's module is registered."""
    import types as pytypes

    from blocksim.accelerated.kernels import jitted
    from blocksim.compiler.code_cache import module_from_source
    made = module_from_source("def half(t, u, x, d):\n    return 0.5 * u[0]\n",
                              "blocksim_test_made_from_source", "<test>")
    assert "blocksim_test_made_from_source" not in sys.modules
    assert jitted(made.half)(0.0, (3.0,), None, None) == 1.5
    assert isinstance(sys.modules["blocksim_test_made_from_source"], pytypes.ModuleType)
    assert sys.modules["blocksim_test_made_from_source"].half is made.half


def labelled(t, u, x, d):
    return u[0] + 0.0 * (object() is None)   # object(): numba cannot compile this kernel


class Labelled(Block):
    """A kernel numba refuses: the accelerated run falls back to the normal mode."""

    def setup(self):
        self.add_input("in")
        self.add_output("out")
        self.add_kernel("outputs", labelled)


def test_a_kernel_numba_cannot_compile_runs_the_normal_mode_instead():
    d = Diagram("refused")
    d.add("src", blocks.Sine())
    d.add("same", Labelled())
    d.add("y", blocks.Integrator())
    d.connect("src", "same")
    d.connect("same", "y")
    normal = simulate(d, t_final=1.0, solver="rk4", dt=0.01)
    with pytest.warns(BlocksimWarning, match=r"^accelerated mode: numba could not compile "
                                             r"'refused' \(.+\); it runs in the normal mode$"):
        accelerated = simulate(d, t_final=1.0, solver="rk4", dt=0.01, mode="accelerated")
    assert_same(normal, accelerated)
    assert accelerated["y.out"][-1] == pytest.approx(1 - np.cos(1.0), rel=1e-8)   # ∫ sin
    # a second run of the same code (a study's next member) skips numba's attempt: the
    # failure is remembered for its module, and it warns alike
    from blocksim.accelerated import run as accelerated_run
    assert any(key[0].startswith("blocksim_accelerated_") and message.startswith(
        "accelerated mode: numba could not compile 'refused'")
        for key, message in accelerated_run._not_compiled.items())
    with pytest.warns(BlocksimWarning, match=r"^accelerated mode: numba could not compile "
                                             r"'refused' \(.+\); it runs in the normal mode$"):
        again = simulate(d, t_final=1.0, solver="rk4", dt=0.01, mode="accelerated")
    assert again.stats["mode"] == "normal"
    assert_same(normal, again)


@pytest.mark.slow
def test_the_flagship_runs_compiled_with_no_callback(recwarn):
    # diagrams/hat.yaml on rk4: every block has kernels (no fallback warning) and the
    # compiled run equals the normal one to 1e-10 (the rule for fixed steps)
    model = load(str(ROOT / "diagrams" / "hat.yaml")).compile()
    normal, accelerated = both(model, t_final=0.2, solver="rk4", dt=1e-3)
    assert not [w for w in recwarn if issubclass(w.category, BlocksimWarning)]
    assert_same(normal, accelerated)


@pytest.mark.slow
def test_the_flagship_with_a_numeric_arm_runs_compiled(recwarn, tmp_path):
    # diagrams/hat.yaml with its arm's method numeric (Newton–Euler over the arm's arrays,
    # blocks/robotics/numeric.py): ManipulatorDynamics, ResolvedRate and InverseKinematics
    # compile too (no fallback warning), equal to the normal mode to 1e-10
    text = (ROOT / "diagrams" / "hat.yaml").read_text()
    assert text.count("method: symbolic") == 1
    shutil.copytree(ROOT / "diagrams" / "hat", tmp_path / "hat")   # its included files
    path = tmp_path / "hat_numeric.yaml"
    path.write_text(text.replace("method: symbolic", "method: numeric"))
    model = load(str(path)).compile()
    normal, accelerated = both(model, t_final=0.2, solver="rk4", dt=1e-3)
    assert not [w for w in recwarn if issubclass(w.category, BlocksimWarning)]
    assert accelerated.stats["mode"] == "accelerated"
    # the signals to 1e-10; the states too, but for three that are zero save for rounding
    # (~1e-26: Newton–Euler's cancellations, unlike the symbolic arm's pruned terms),
    # which the two modes round differently: an absolute 1e-20 there
    np.testing.assert_array_equal(accelerated.t, normal.t)
    for name in normal.names:
        np.testing.assert_allclose(accelerated[name], normal[name], rtol=1e-10, atol=1e-300,
                                   err_msg=name)
    np.testing.assert_allclose(accelerated.states, normal.states, rtol=1e-10, atol=1e-20)


@pytest.mark.parametrize("output_step", [0.01, 0.0015])
def test_an_output_grid_keeps_the_native_loop(output_step):
    # a grid whose times are step ends (10 ms on 1 ms steps) and one between steps
    # (1.5 ms): both give the normal mode's rows, the native loop taking every step but
    # the last (onto t_final; more in tests/blocksim/test_accelerated_grid.py)
    normal, accelerated = both(build_msd(), t_final=1.0, solver="rk4", dt=1e-3,
                               output_step=output_step)
    assert_same(normal, accelerated)
    # 0, h, 2h, … and t_final itself where h does not divide 1 s
    assert len(accelerated.t) == math.floor(1.0 / output_step + 1e-9) + 1 + (output_step == 0.0015)
    assert accelerated.stats["native_steps"] == 999


def test_a_function_without_a_module_compiles_beside_the_lower_optimisation():
    # the listener that lowers LLVM's level while our passes compile sees every numba
    # compile in the process, also of functions whose __module__ is None (made by exec
    # without a __name__, as some libraries do): it must let them compile
    import numba

    from blocksim.accelerated.program import _install_optimise_less
    _install_optimise_less()
    namespace = {}
    exec("def twice(x):\n    return 2.0 * x\n", namespace)  # noqa: S102 - test source
    twice = namespace["twice"]
    assert twice.__module__ is None
    assert numba.njit(twice)(1.5) == 3.0
