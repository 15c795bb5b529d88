"""The accelerated mode's cache of numba's machine code (issue 27, items 1, 4 and 5;
issue 26 §3 F2 and §4): nothing planted under NUMBA_CACHE_DIR runs, a damaged entry is a
miss that heals, a read-only install compiles in memory, and `stats["compiled"]` and the
compiling line say what numba compiled in this process.

Each planted pickle would create a marker file when unpickled; the test first shows
that numba's own cache would unpickle it (so the plant is real), then that blocksim's
run never does. Expected numbers: a constant rate integrated by Euler's method is exact
(x = 1 + 2 t), and the mass-spring-damper's normal-mode run (the reference) for radau.
"""

import hashlib
import json
import os
import pickle
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import numpy as np
import pytest

import blocks
from blocksim import BlocksimWarning, Diagram, simulate
from blocksim.accelerated import compile_record, compile_watch, disk_cache, plain_lu, program
from blocksim.cli import _compile_share
from blocksim.compiler import code_cache

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))
NOBODY = 65534   # the owner of the planted files, where we may chown (as root)


class Plant:
    """A pickle whose unpickling writes `marker`."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (exec, (f"open({self.marker!r}, 'w').write('ran')",))


def rate(name="heal"):
    """x' = 2, x(0) = 1: x(t) = 1 + 2 t, which Euler's method gives exactly."""
    d = Diagram(name)
    d.add("c", blocks.Constant(2.0))
    d.add("x", blocks.Integrator(x0=1.0))
    d.connect("c", "x")
    return d


def run_rate(t_final, **named):
    return simulate(rate(), t_final=t_final, solver="euler", dt=0.01, mode="accelerated",
                    **named)


def shared_folder() -> Path:
    """A world-writable sticky folder, as /tmp: where NUMBA_CACHE_DIR often points."""
    folder = Path(tempfile.mkdtemp(prefix="blocksim-shared-numba-"))
    os.chmod(folder, 0o1777)
    return folder


def numba_paths(py_func, cache_dir) -> list[Path]:
    """The index and first data file numba's own cache reads for `py_func` under
    NUMBA_CACHE_DIR = cache_dir (numba's FunctionCache, asked)."""
    from numba.core import config
    from numba.core.caching import FunctionCache
    saved, config.CACHE_DIR = config.CACHE_DIR, str(cache_dir)
    try:
        files = FunctionCache(py_func)._cache_file
    finally:
        config.CACHE_DIR = saved
    return [Path(files._index_path), Path(files._data_path(files._data_name(1)))]


def test_a_planted_index_under_numba_cache_dir_is_never_executed(tmp_path):
    """Issue 27.1: numba's advice for read-only installs, NUMBA_CACHE_DIR, pointed at a
    shared folder in which another user planted index and data files for blocksim's
    functions (the model's passes, plain_lu's substitutions under radau): the run never
    opens them, and gives x = 1 + 2 t (radau is exact on a constant rate)."""
    shared, marker = shared_folder(), tmp_path / "marker"
    try:
        options = dict(t_final=0.5, solver="radau", rtol=1e-8, atol=1e-10)
        # compiled (or loaded) in the suite's cache here; the other process loads it
        simulate(rate(), mode="accelerated", **options)
        accelerated = program.AcceleratedProgram(rate().compile())
        functions = [plain_lu._substitute.py_func] + [
            getattr(accelerated.module, n).py_func for n in ("minor", "major", "minor_columns")]
        planted = [p for f in functions for p in numba_paths(f, shared)]
        for path in planted:
            path.parent.mkdir(exist_ok=True)
            path.write_bytes(pickle.dumps(Plant(marker)))
            if os.geteuid() == 0:
                os.chown(path, NOBODY, NOBODY)      # owned by another user
        script = ("import json, sys; sys.path.insert(0, 'tests/blocksim'); "
                  "from test_accelerated_disk_cache import rate; "
                  "from blocksim import simulate; "
                  f"r = simulate(rate(), mode='accelerated', **{options!r}); "
                  "print(json.dumps([r.t.tolist(), r['x.out'].tolist()]))")
        out = subprocess.run([sys.executable, "-c", script], cwd=ROOT, check=True, text=True,
                             capture_output=True,
                             env=dict(os.environ, NUMBA_CACHE_DIR=str(shared))).stdout
        assert not marker.exists()
        t, x = map(np.array, json.loads(out))
        assert len(t) > 2
        np.testing.assert_allclose(x, 1 + 2 * t, rtol=1e-14)
        assert all(p.exists() for p in planted)   # not even overwritten: never touched
        # the plant is real: numba's own cache unpickles the index as it opens it
        from numba.core import config
        from numba.core.caching import FunctionCache
        saved, config.CACHE_DIR = config.CACHE_DIR, str(shared)
        try:
            FunctionCache(plain_lu._substitute.py_func)._cache_file._load_index()
        except Exception:   # the plant is no real index; its side effect came first
            pass
        finally:
            config.CACHE_DIR = saved
        assert marker.read_text() == "ran"
    finally:
        shutil.rmtree(shared)


def add_half(x):
    return x + 0.5


def fresh(where):
    """A new dispatcher of add_half with the checked cache in `where` (a new process's)."""
    import numba
    dispatcher = numba.njit(add_half)
    assert disk_cache.attach(dispatcher, "t", "stamp", where)
    return dispatcher


def call(where):
    """(value, compiled in this call, BlocksimWarnings) of add_half(1.0) via fresh()."""
    import warnings
    with warnings.catch_warnings(record=True) as caught, compile_watch.watching() as watch:
        warnings.simplefilter("always")
        value = fresh(where)(1.0)
    return value, watch.compiled, [str(w.message) for w in caught
                                   if issubclass(w.category, BlocksimWarning)]


@pytest.mark.parametrize("damage", ["truncated", "bit-flipped", "emptied", "not stamped"])
def test_a_damaged_entry_is_a_miss_that_heals(tmp_path, damage, monkeypatch):
    """Issue 27.4: the next load warns once, deletes the file, compiles anew and gives
    the right value; the load after that is clean."""
    monkeypatch.setattr(disk_cache, "_warned", set())
    assert call(tmp_path) == (1.5, True, [])          # compiled, saved
    assert call(tmp_path) == (1.5, False, [])         # loaded
    [path] = tmp_path.glob("t.add_half-*.nbc")
    data = path.read_bytes()
    path.write_bytes({"truncated": data[:len(data) // 2],
                      "bit-flipped": data[:-100] + bytes([data[-100] ^ 0x10]) + data[-99:],
                      "emptied": b"",
                      "not stamped": data[data.index(b"\n") + 1:]}[damage])
    value, compiled, warned = call(tmp_path)
    reason = ("its first line is not blocksim's sha256 stamp"
              if damage in ("emptied", "not stamped")
              else "its content does not match its sha256 stamp")
    assert (value, compiled) == (1.5, True)
    assert warned == [f"blocksim: the accelerated mode's cache file {path} could not be "
                      f"loaded ({reason}): deleted, compiled anew"]
    assert call(tmp_path) == (1.5, False, [])         # healed: written anew, loaded


@pytest.mark.parametrize("foreign", ["writable by others", "owned by another user"])
def test_an_entry_that_is_not_ours_is_not_loaded(tmp_path, monkeypatch, foreign):
    """An entry writable by others, or owned by another user, is never unpickled, even
    with a valid stamp; it is replaced by the next save."""
    if foreign == "owned by another user" and os.geteuid() != 0:
        pytest.skip("chown to another user needs root")
    monkeypatch.setattr(disk_cache, "_warned", set())
    call(tmp_path)
    [path] = tmp_path.glob("t.add_half-*.nbc")
    marker = tmp_path / "marker"
    body = pickle.dumps(Plant(marker))
    path.write_bytes(disk_cache.HEADER + hashlib.sha256(body).hexdigest().encode() + b"\n"
                     + body)
    if foreign == "writable by others":
        os.chmod(path, 0o666)
        why = f"cache file {path} has mode 666; it must not be writable by others"
    else:
        os.chown(path, NOBODY, NOBODY)
        why = f"cache file {path} is owned by uid {NOBODY}, not by this user"
    value, compiled, warned = call(tmp_path)
    assert (value, compiled) == (1.5, True) and not marker.exists()
    assert warned == [f"blocksim: the accelerated mode's cache file {path} is not trusted "
                      f"({why}): not loaded; compiled anew and replaced"]
    assert oct(path.stat().st_mode & 0o777) == "0o600" and path.stat().st_uid == os.geteuid()
    assert call(tmp_path)[1:] == (False, [])


def test_concurrent_writers_of_one_entry_never_give_a_mix(tmp_path):
    """Two writers replace one entry over and over (as two test workers compiling the same
    function) while a reader reads it: every read is one writer's whole file."""
    path = tmp_path / "entry.nbc"
    payloads = [bytes([i]) * 300_000 for i in (1, 2)]

    def stamped(body):
        return disk_cache.HEADER + hashlib.sha256(body).hexdigest().encode() + b"\n" + body

    def write(body):
        for _ in range(40):
            code_cache.replace_atomic(path, stamped(body))

    code_cache.replace_atomic(path, stamped(payloads[0]))
    writers = [threading.Thread(target=write, args=(p,)) for p in payloads]
    for w in writers:
        w.start()
    seen = set()
    while any(w.is_alive() for w in writers):
        seen.add(code_cache.read_stamped(path, disk_cache.HEADER))
    assert seen <= set(payloads)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["entry.nbc"]   # no temporaries


def test_compiled_and_the_line_say_what_a_run_without_native_steps_compiled(
        tmp_path, monkeypatch, capfd):
    """Issue 26 F2: a fixed-step run that takes no native step compiles the passes, not
    the segment. `compiled` and the compiling line say what numba compiled: True (and
    the line, on stderr without progress for a first compile) in a cold cache, False
    (and no line, even with progress) when a later process (fresh dispatchers) loads the
    passes, though the segment was never compiled. The measured compile time is kept
    with the cache, and a later line expects it."""
    monkeypatch.setenv("BLOCKSIM_CACHE", str(tmp_path))
    monkeypatch.setattr(program, "_loaded", {})
    where = tmp_path / "accelerated"
    first = run_rate(0.02)                     # two steps: no native segment
    assert first.stats["native_steps"] == 0 and first.stats["compiled"] is True
    assert first["x.out"][-1] == pytest.approx(1.04, rel=1e-14)
    assert capfd.readouterr().err == (
        f"blocksim: compiling 'heal' for the accelerated mode (no compile recorded in this "
        f"cache yet: seconds to a minute; cached in {where} for later runs)\n")
    [record_path] = (where / "compile-times").glob("*.json")
    record = compile_record._read(record_path)
    assert record["model"] == "heal" and record["seconds"] == first.stats["compile_time"] > 0
    assert first.stats["simulation_time"] == pytest.approx(
        first.stats["wall_time"] - first.stats["compile_time"], abs=1e-12)
    assert _compile_share(first.stats) == (f" (compiling {first.stats['compile_time']:.3f} s, "
                                           f"simulating {first.stats['simulation_time']:.3f} s)")

    monkeypatch.setattr(program, "_loaded", {})   # a new process: new dispatchers
    loaded = run_rate(0.02, progress=True)
    assert loaded.stats["compiled"] is False and loaded.stats["compile_time"] == 0.0
    assert capfd.readouterr().err == "" and _compile_share(loaded.stats) == ""

    # the expected time: its own record, scaled by the size; another diagram's newest
    lines = record["lines"]
    compile_record.store(where, "heal", lines, 30.0)
    assert compile_record.compile_line("heal", where, 2 * lines, progress=False) == (
        f"blocksim: compiling 'heal' for the accelerated mode (about 60 s, from its last "
        f"compile; cached in {where} for later runs)\n")
    assert "(about 30 s, from the last compile in the cache, 'heal';" in \
        compile_record.compile_line("other", where, lines, progress=False)
    compile_record.store(where, "heal", lines, 1.5)   # short: a line only with progress
    assert compile_record.compile_line("heal", where, lines, progress=False) is None
    assert "(about 1.5 s, from its last compile;" in compile_record.compile_line(
        "heal", where, lines, progress=True)


@pytest.mark.slow   # ~10-20 s: the native segment compiles
def test_compiled_and_the_line_when_a_later_run_compiles_the_segment(tmp_path, monkeypatch,
                                                                    capfd):
    """Issue 26 F2, the other way: a run in the same process as one that took no native
    step compiles the segment: `compiled` is True and the line (expected time from the
    record, 30 s, so printed without progress) says so; the record then holds its time."""
    monkeypatch.setenv("BLOCKSIM_CACHE", str(tmp_path))
    monkeypatch.setattr(program, "_loaded", {})
    where = tmp_path / "accelerated"
    run_rate(0.02)
    capfd.readouterr()
    [record_path] = (where / "compile-times").glob("*.json")
    lines = compile_record._read(record_path)["lines"]
    compile_record.store(where, "heal", lines, 30.0)
    native = run_rate(1.0)
    assert native.stats["native_steps"] > 0 and native.stats["compiled"] is True
    assert native["x.out"][-1] == pytest.approx(3.0, rel=1e-13)
    record = compile_record._read(record_path)   # the program's size: passes and segment
    assert record["seconds"] == native.stats["compile_time"] and record["lines"] == lines
    assert capfd.readouterr().err == (
        f"blocksim: compiling 'heal' for the accelerated mode (about 30 s, from its last "
        f"compile; cached in {where} for later runs)\n")
    again = run_rate(1.0)
    assert again.stats["compiled"] is False and capfd.readouterr().err == ""


def test_a_damaged_generated_module_is_written_anew_with_one_warning(tmp_path, monkeypatch):
    """Issue 27.4 for blocksim's own cached module: truncated or bit-flipped, it is
    written anew with one warning; its machine code (keyed by the text's sha256, not the
    file) still loads."""
    monkeypatch.setenv("BLOCKSIM_CACHE", str(tmp_path))
    monkeypatch.setattr(program, "_loaded", {})
    monkeypatch.setattr(disk_cache, "_warned", set())
    run_rate(0.02)
    for damage in ("truncated", "bit-flipped"):
        [path] = [p for p in (tmp_path / "accelerated").glob("m_*.py")
                  if "def minor" in p.read_text()]
        data = path.read_bytes()
        path.write_bytes(data[:len(data) // 2] if damage == "truncated" else
                         data[:-10] + bytes([data[-10] ^ 1]) + data[-9:])
        monkeypatch.setattr(program, "_loaded", {})
        with pytest.warns(BlocksimWarning) as caught:
            again = run_rate(0.02)
        assert [str(w.message) for w in caught] == [
            f"blocksim: the accelerated mode's cache file {path} could not be used (its "
            f"content does not match its sha256 stamp): written anew"]
        assert again.stats["compiled"] is False and again["x.out"][-1] == pytest.approx(1.04)
        assert code_cache.read_verified(path) is not None
        monkeypatch.setattr(disk_cache, "_warned", set())


def test_a_damaged_pass_heals_in_a_run(tmp_path, monkeypatch):
    """Issue 27.4 end to end: a truncated pass's machine code made every later run fail
    with 'UnpicklingError at t = 0 s'; now the next run warns once, gives x = 1 + 2 t, and
    the run after loads everything."""
    monkeypatch.setenv("BLOCKSIM_CACHE", str(tmp_path))
    monkeypatch.setattr(program, "_loaded", {})
    monkeypatch.setattr(disk_cache, "_warned", set())
    run_rate(0.02)
    [path] = (tmp_path / "accelerated" / "numba").glob("m_*.major-*.nbc")
    path.write_bytes(path.read_bytes()[:1000])
    monkeypatch.setattr(program, "_loaded", {})
    with pytest.warns(BlocksimWarning) as caught:
        healed = run_rate(0.02)
    assert [str(w.message) for w in caught] == [
        f"during the run of 'heal' (first in the step from t = 0 s): BlocksimWarning: "
        f"blocksim: the accelerated mode's cache file {path} could not be loaded (its "
        f"content does not match its sha256 stamp): deleted, compiled anew"]
    assert healed.stats["compiled"] is True and healed["x.out"][-1] == pytest.approx(1.04)
    monkeypatch.setattr(program, "_loaded", {})
    clean = run_rate(0.02)
    assert clean.stats["compiled"] is False


READ_ONLY_RUN = """
import blocks
from blocksim import Diagram, simulate
d = Diagram("ro")
d.add("c", blocks.Constant(2.0))
d.add("x", blocks.Integrator(x0=1.0))
d.connect("c", "x")
r = simulate(d, t_final=0.02, solver="euler", dt=0.01, mode="accelerated")
print(r["x.out"][-1], r.stats["compiled"])
"""


def read_only(*folders) -> list[str]:
    """A command prefix that runs its command with `folders` mounted read-only (a private
    mount namespace: root can write anything else), or [] where that is not possible."""
    binds = "; ".join(f"mount --bind -o ro {shlex.quote(str(f))} {shlex.quote(str(f))} "
                      f"|| exit 97" for f in folders)
    prefix = ["unshare", "-m", "sh", "-c", binds + '; exec "$0" "$@"']
    if os.geteuid() != 0 or shutil.which("unshare") is None:
        return []
    probe = subprocess.run(prefix + ["true"], capture_output=True)
    return prefix if probe.returncode == 0 else []


def test_a_read_only_install_without_a_cache_folder_compiles_in_memory(tmp_path):
    """Issue 27.5: the package, the interpreter's packages, the home folder, the temp
    folders and BLOCKSIM_CACHE all read-only (no cache folder can be made): the run
    compiles in memory with one warning, and gives x = 1 + 2 t. Today's code failed with
    numba's RuntimeError from plain_lu.py's cache=True."""
    cache = tmp_path / "cache"
    cache.mkdir(mode=0o700)
    home = Path.home()
    prefix = read_only(ROOT, Path(sys.prefix), home, "/tmp", "/var/tmp", cache)
    if not prefix:
        pytest.skip("read-only mounts need root and unshare")
    env = {k: v for k, v in os.environ.items() if k not in ("HOME", "NUMBA_CACHE_DIR")}
    env.update(BLOCKSIM_CACHE=str(cache), PYTHONPATH=str(ROOT))
    run = subprocess.run(prefix + [sys.executable, "-c", READ_ONLY_RUN], cwd=ROOT, env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    value, compiled = run.stdout.split()
    assert float(value) == pytest.approx(1.04, rel=1e-14) and compiled == "True"
    warned = [line for line in run.stderr.splitlines() if "Warning:" in line]
    assert len(warned) == 1 and "generated code is not cached" in warned[0], run.stderr
    assert "not cached: no usable cache folder" in run.stderr   # the compiling line
    assert list(cache.iterdir()) == []


def test_no_package_function_is_cached_beside_the_package():
    """plain_lu's substitutions are cached in the checked folder, never in the package's
    __pycache__ (read-only, or shared with other users)."""
    folder = disk_cache.folder()
    plain_lu.solve_lu_compiled((np.eye(2), np.arange(2, dtype=np.int32)), np.ones(2))
    assert isinstance(plain_lu._substitute._cache, disk_cache.CheckedCache)
    assert Path(plain_lu._substitute._cache.cache_path) == folder
    assert list(folder.glob("plain_lu._substitute-*.nbc"))


def test_a_kernel_compiled_once_is_loaded_by_a_new_dispatcher(tmp_path, monkeypatch):
    """kernels.py caches each kernel's machine code in the checked folder: a dispatcher
    made anew for the same kernel (as in the next process that compiles a new diagram's
    passes) loads it instead of compiling — numba counts a cache hit, and the value is
    the Python kernel's (the expected value: the kernel run as plain Python)."""
    from blocksim.accelerated import kernels
    from kernel_check import kernels_of
    monkeypatch.setenv("BLOCKSIM_CACHE", str(tmp_path))
    kernel = kernels_of(blocks.Gain(gain=[2.0, -3.0]))["outputs"]
    args = (0.0, (np.array([1.5, 0.5]),), None, None, *kernel.params)
    monkeypatch.setattr(kernels, "_jitted", {})
    first = kernels.jitted(kernel.function)
    np.testing.assert_array_equal(first(*args), kernel(*args[:4]))
    assert isinstance(first._cache, disk_cache.CheckedCache)
    assert not first.stats.cache_hits and first.stats.cache_misses
    monkeypatch.setattr(kernels, "_jitted", {})
    again = kernels.jitted(kernel.function)
    assert again is not first
    np.testing.assert_array_equal(again(*args), kernel(*args[:4]))
    assert sum(again.stats.cache_hits.values()) == 1 and not again.stats.cache_misses


RATE_FILE = """\
name: rate
blocks:
  c: {type: Constant, value: 2.0}
  x: {type: Integrator, x0: 1.0}
connections:
  - c -> x
simulation: {t_final: 0.02, solver: euler, dt: 0.01, mode: accelerated}
log: [x.out]
"""


@pytest.mark.slow   # two fresh processes, one compiling cold (its share in the fast tier:
def test_the_command_says_it_compiles_even_when_piped_and_splits_the_time(tmp_path):  # F2's
    """Issue 26 §4: `blocksim run` (stderr a pipe, no terminal) prints the compiling line
    on a first compile, and its summary gives compile and simulation time apart; the
    second run loads the compiled code and says neither."""
    path = tmp_path / "rate.yaml"
    path.write_text(RATE_FILE)
    env = dict(os.environ, BLOCKSIM_CACHE=str(tmp_path / "cache"))
    runs = [subprocess.run([sys.executable, "-m", "blocksim.cli", "run", str(path)], cwd=ROOT,
                           env=env, capture_output=True, text=True) for _ in range(2)]
    assert [r.returncode for r in runs] == [0, 0], runs[0].stderr
    assert runs[0].stderr == (
        f"blocksim: compiling 'rate' for the accelerated mode (no compile recorded in this "
        f"cache yet: seconds to a minute; cached in {tmp_path / 'cache' / 'accelerated'} "
        f"for later runs)\n")
    assert re.search(r"wall time [0-9.]+ s \(compiling [0-9.]+ s, simulating [0-9.]+ s\)\n",
                     runs[0].stdout), runs[0].stdout
    assert runs[1].stderr == "" and "compiling" not in runs[1].stdout
    assert "x.out  1.04\n" in runs[1].stdout     # x = 1 + 2 t


def test_every_result_says_its_mode():
    assert simulate(rate(), t_final=0.02, solver="euler", dt=0.01).stats["mode"] == "normal"
