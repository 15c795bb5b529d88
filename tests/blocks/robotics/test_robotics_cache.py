"""The cache of generated code: keyed by the arm's parameters, atomic, fast to reload."""

import os
import subprocess
import sys

import numpy as np
import pytest

from blocks.robotics import Link, Payload, SerialArm, hat_arm
from blocks.robotics.generated import cache_key


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("BLOCKSIM_CACHE", str(tmp_path))
    return tmp_path


def test_second_construction_loads_from_cache(fresh_cache):
    first = hat_arm("symbolic")
    assert not first._impl.loaded_from_cache and first._impl.derive_seconds > 0
    assert first._impl.path.parent == fresh_cache / "robotics"
    second = hat_arm("symbolic")
    assert second._impl.loaded_from_cache     # no derivation: no wall time measured here
    q = np.array([0.1, 0.9, -1.3])
    assert second.mass_matrix(q) == pytest.approx(first.mass_matrix(q), rel=1e-15)
    # Atomic writes leave no temporary files behind.
    assert [p.suffix for p in (fresh_cache / "robotics").iterdir() if p.is_file()] == [".py"]


def test_key_changes_with_every_parameter():
    base = cache_key(hat_arm())
    assert cache_key(hat_arm()) == base
    variants = [hat_arm(payload=226.8), hat_arm(mount=False)]
    arm = hat_arm()
    for kw in ({"gravity": (0, 0, -9.80665)}, {"tool": np.diag([1.0, 1, 1, 1]) + np.eye(4, k=3) * 0.01},
               {"payload": Payload(226.7, np.eye(3))}):
        variants.append(SerialArm(arm.links, **{"gravity": arm.gravity, "mount": arm.mount,
                                                "payload": arm.payload, **kw}))
    for change in ({"mass": 61.0}, {"com": (-0.6, 0.0, 0.01)}, {"a": 1.2000001}, {"offset": 1e-9},
                   {"joint": "prismatic"}):
        links = list(arm.links)
        old = links[1]
        params = dict(a=old.a, alpha=old.alpha, d=old.d, offset=old.offset, joint=old.joint,
                      mass=old.mass, com=old.com, inertia=old.inertia)
        params.update(change)
        links[1] = Link(**params)
        variants.append(SerialArm(links, gravity=arm.gravity, mount=arm.mount, payload=arm.payload))
    keys = [cache_key(v) for v in variants]
    assert base not in keys and len(set(keys)) == len(keys)


def one_link(mass=2.0):
    return SerialArm([Link(a=0.5, alpha=0.0, d=0.0, mass=mass, com=(-0.25, 0, 0))],
                     payload=1.0, method="symbolic")


def test_corrupt_cache_file_is_regenerated(fresh_cache):
    arm = one_link()
    path = arm._impl.path
    path.write_text(path.read_text()[:200])  # truncated, as by a crash mid-write
    again = one_link()
    assert not again._impl.loaded_from_cache
    assert again.forward_dynamics([0.3], [0.0], [0.0]) == pytest.approx(
        one_link().forward_dynamics([0.3], [0.0], [0.0]))


def test_truncated_file_that_is_still_valid_python_is_regenerated(fresh_cache):
    # issue 16: such a file was used and failed later with AttributeError ... mass_matrix
    arm = one_link()
    path = arm._impl.path
    text = path.read_bytes()
    cut = text[:text.index(b"\ndef mass_matrix")]
    compile(cut.split(b"\n", 1)[1], "cut", "exec")          # still valid Python
    path.write_bytes(cut)
    again = one_link()
    assert not again._impl.loaded_from_cache
    # 1 link, point mass 2 kg at 0.25 m plus 1 kg payload at 0.5 m: M = 2·0.25² + 1·0.5²
    assert again.mass_matrix([0.3])[0, 0] == pytest.approx(2 * 0.25**2 + 1.0 * 0.5**2)


def test_planted_module_in_the_cache_folder_is_not_executed(fresh_cache):
    # issue 16: a foreign arm_<key>.py ran before its KEY was checked
    arm = one_link()
    path = arm._impl.path
    marker = fresh_cache / "marker"
    path.write_text(f"open({str(marker)!r}, 'w').write('ran')\nKEY = {arm._impl.key!r}\n")
    again = one_link()
    assert not again._impl.loaded_from_cache and not marker.exists()


def test_concurrent_processes_share_the_cache(fresh_cache):
    code = ("from blocks.robotics import Link, SerialArm\n"
            "a = SerialArm([Link(a=0.7, alpha=0.3, d=0.1, mass=3.0, com=(-0.3, 0, 0))],"
            " payload=2.0, method='symbolic')\n"
            "print(repr(float(a.forward_dynamics([0.2], [0.1], [1.0])[0])))\n")
    procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate(timeout=120)[0] for p in procs]
    assert all(p.returncode == 0 for p in procs)
    assert outs[0] == outs[1]
    assert len(list((fresh_cache / "robotics").glob("*.py"))) == 1
    assert not list((fresh_cache / "robotics").glob("*.tmp"))


def test_export_source(tmp_path, hat_pair):
    text = hat_pair[0].export_source(tmp_path / "hat_dynamics.py")
    assert (tmp_path / "hat_dynamics.py").read_text() == text
    assert "def forward(q, qd, tau, sea, f):" in text
    compile(text, "hat_dynamics.py", "exec")


def test_unwritable_cache_falls_back_to_a_temporary_folder(monkeypatch, tmp_path):
    # a read-only or missing cache root must not stop a run: the module goes to the temp
    # folder with a warning that names the folder and the way out
    import warnings

    from blocks.robotics import hat_arm
    blocked = tmp_path / "file"
    blocked.write_text("a file where the cache folder should be")
    monkeypatch.setenv("BLOCKSIM_CACHE", str(blocked))
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        arm = hat_arm(method="symbolic", payload=12.5)   # a new key: not cached anywhere
    assert any("cannot use the code cache" in str(w.message) and "BLOCKSIM_CACHE"
               in str(w.message) for w in caught)
    assert arm._impl.path.parent == tmp_path / "tmp" / f"blocksim-cache-{os.geteuid()}" / "robotics"
    reference = hat_arm(method="numeric", payload=12.5)
    import numpy as np
    q = np.array([0.1, 1.0, -1.2])
    assert np.allclose(arm.gravity_load(q), reference.gravity_load(q), rtol=1e-10)


def test_a_module_planted_in_a_world_writable_cache_is_not_run(tmp_path, monkeypatch):
    # issue 16: a shared folder anyone can write to; the arm must neither run the plant
    # nor use the folder (the private per-user temp folder takes over)
    import warnings
    shared = tmp_path / "shared"
    (shared / "robotics").mkdir(parents=True)
    os.chmod(shared, 0o777)
    os.chmod(shared / "robotics", 0o777)
    monkeypatch.setenv("BLOCKSIM_CACHE", str(shared))
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    marker = tmp_path / "marker"
    arm = SerialArm([Link(a=0.4, alpha=0.0, d=0.0, mass=1.5, com=(-0.2, 0, 0))], payload=0.5)
    key = cache_key(arm)
    (shared / "robotics" / f"arm_{key[:24]}.py").write_text(
        f"open({str(marker)!r}, 'w').write('ran')\nKEY = {key!r}\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        planted_at = SerialArm(arm.links, payload=0.5, method="symbolic")
    assert planted_at._impl.key == key          # the plant sat where this arm looks
    assert not marker.exists() and not planted_at._impl.loaded_from_cache
    assert planted_at._impl.path.parent == tmp_path / "tmp" / f"blocksim-cache-{os.geteuid()}" / "robotics"
    # m = 1.5 kg at 0.2 m plus 0.5 kg at 0.4 m: M = 1.5·0.2² + 0.5·0.4²
    assert planted_at.mass_matrix([0.0])[0, 0] == pytest.approx(1.5 * 0.2**2 + 0.5 * 0.4**2)
