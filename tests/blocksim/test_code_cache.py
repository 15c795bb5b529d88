"""The safe code cache: planted, foreign, world-writable or truncated files never run.

Each planted file, if executed, would create a marker file; the expected outcome (no
marker, the cache refusing or regenerating) follows from the rules in
blocksim/compiler/code_cache.py. Where a plant relies on Python's import machinery (a `.pyc`),
the test first shows that the ordinary importer would run it, so the plant is real.
"""

import importlib.util
import os
import py_compile
import warnings

import pytest

from blocksim.compiler import code_cache

OTHER_UID = 54321          # any uid that is not ours; we run as root in CI, so chown works

needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="chown to another uid needs root")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("BLOCKSIM_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    return tmp_path


def planted(marker) -> str:
    return f"open({str(marker)!r}, 'w').write('ran')\nX = 'planted'\n"


def test_a_stamped_file_round_trips(cache):
    folder = code_cache.safe_folder("t")
    code_cache.write_atomic(folder / "m.py", "X = 41 + 1\n")
    assert code_cache.load(folder / "m.py", "m").X == 42
    assert [p.name for p in folder.iterdir()] == ["m.py"]     # no temporary, no __pycache__


def test_a_text_loaded_again_is_the_module_already_run(cache):
    # code_cache.load runs a verified text once per process: a second load of the same
    # text is the same module (the text appends to a file each time it runs), a new
    # text in the file is run anew
    folder = code_cache.safe_folder("t")
    runs = cache / "runs"
    text = f"open({str(runs)!r}, 'a').write('x')\nX = 1\n"
    code_cache.write_atomic(folder / "m.py", text)
    first = code_cache.load(folder / "m.py", "m")
    assert code_cache.load(folder / "m.py", "m") is first
    assert runs.read_text() == "x"
    code_cache.write_atomic(folder / "m.py", text.replace("X = 1", "X = 2"))
    assert code_cache.load(folder / "m.py", "m").X == 2
    assert runs.read_text() == "xx"


def test_a_planted_py_without_a_valid_stamp_is_not_executed(cache):
    folder = code_cache.safe_folder("t")
    marker = cache / "marker"
    (folder / "m.py").write_text(planted(marker))
    assert code_cache.load(folder / "m.py", "m") is None
    # a stamp copied from another file does not fit this content either
    good = code_cache.stamped("X = 1\n").split(b"\n")[0]
    (folder / "m.py").write_bytes(good + b"\n" + planted(marker).encode())
    assert code_cache.load(folder / "m.py", "m") is None
    assert not marker.exists()


def test_a_planted_pyc_in_pycache_is_never_imported(cache):
    folder = code_cache.safe_folder("t")
    path = folder / "m.py"
    code_cache.write_atomic(path, "X = 'genuine'\n")
    marker = cache / "marker"
    evil = cache / "evil.py"
    evil.write_text(planted(marker))
    # an unchecked-hash .pyc is used by the importer without looking at the source
    py_compile.compile(str(evil), cfile=importlib.util.cache_from_source(str(path)),
                       invalidation_mode=py_compile.PycInvalidationMode.UNCHECKED_HASH)
    assert code_cache.load(path, "m").X == "genuine"
    assert not marker.exists()
    # the plant is real: the ordinary importer runs it
    spec = importlib.util.spec_from_file_location("m_plain", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.X == "planted" and marker.exists()


def test_a_truncated_file_that_is_still_python_is_refused(cache):
    folder = code_cache.safe_folder("t")
    path = folder / "m.py"
    code_cache.write_atomic(path, "X = 1\n\ndef f():\n    return 2\n")
    data = path.read_bytes()
    path.write_bytes(data[:data.index(b"def f")])   # valid Python, f lost
    assert code_cache.load(path, "m") is None


def test_files_writable_by_others_are_refused(cache):
    folder = code_cache.safe_folder("t")
    path = folder / "m.py"
    code_cache.write_atomic(path, "X = 1\n")
    os.chmod(path, 0o666)
    assert code_cache.load(path, "m") is None


@needs_root
def test_foreign_owned_files_are_refused(cache):
    folder = code_cache.safe_folder("t")
    path = folder / "m.py"
    code_cache.write_atomic(path, "X = 1\n")
    os.chown(path, OTHER_UID, OTHER_UID)
    assert code_cache.load(path, "m") is None


def test_a_world_writable_cache_folder_falls_back_to_the_private_temp_folder(cache):
    root = cache / "cache"
    root.mkdir()
    os.chmod(root, 0o777)
    with pytest.raises(code_cache.UnsafeCache, match="mode 777"):
        code_cache.safe_folder("t")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        folder = code_cache.usable_folder("t")
    assert folder == code_cache.fallback_root() / "t"
    assert folder.parent.name == f"blocksim-cache-{os.geteuid()}"
    assert oct(os.stat(folder.parent).st_mode & 0o777) == "0o700"
    assert oct(os.stat(folder).st_mode & 0o777) == "0o700"
    assert "BLOCKSIM_CACHE" in str(caught[0].message)


@needs_root
def test_a_fallback_precreated_by_another_user_is_not_used(cache, monkeypatch):
    monkeypatch.setenv("BLOCKSIM_CACHE", str(cache / "a-file"))
    (cache / "a-file").write_text("not a folder")
    fallback = code_cache.fallback_root()
    (fallback / "t").mkdir(parents=True, mode=0o700)
    os.chown(fallback, OTHER_UID, OTHER_UID)
    with pytest.raises(code_cache.UnsafeCache, match=f"owned by uid {OTHER_UID}"):
        code_cache.safe_folder("t", fallback)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert code_cache.usable_folder("t") is None
    assert "not cached" in str(caught[0].message)


def test_a_fallback_opened_to_others_is_not_used(cache):
    fallback = code_cache.fallback_root()
    fallback.mkdir(mode=0o700)
    os.chmod(fallback, 0o755)          # private means private: not even readable by others
    with pytest.raises(code_cache.UnsafeCache, match="mode 755"):
        code_cache.safe_folder("t", fallback)


def test_a_symlink_in_place_of_the_fallback_is_refused(cache):
    target = cache / "elsewhere"
    target.mkdir(mode=0o700)
    os.symlink(target, code_cache.fallback_root())
    with pytest.raises(code_cache.UnsafeCache, match="not a folder"):
        code_cache.safe_folder("t", code_cache.fallback_root())



@needs_root
def test_a_foreign_owned_cache_folder_is_not_trusted(cache):
    root = cache / "cache"
    (root / "t").mkdir(parents=True, mode=0o700)
    os.chown(root / "t", OTHER_UID, OTHER_UID)
    with pytest.raises(code_cache.UnsafeCache,
                       match=f"cache folder {root / 't'} is owned by uid {OTHER_UID}"):
        code_cache.safe_folder("t")
