"""Studies of a diagram with an FMU: members that differ only in the FMU's parameters
(a file parameter the FMU block's `parameters` reads) share one unpacked archive per
process, each member runs its own FMU instance, on Dask workers as in the process.

The expected values are independent runs: `simulate(load(file, overrides))` of each
member, as in tests/blocksim/test_study.py.
"""

import os
import shutil

import numpy as np
import pytest

import blocksim

K = [10.0, 20.0, 40.0, 80.0]   # N/m, the members' stiffness
DIAGRAM = """name: fmu_study
parameters: {k: 40.0}
blocks:
  force: {type: Constant, value: 1.0}
  plant: {type: FMU, path: msd.fmu, parameters: {k: k, m: 2.0}}
connections:
  - force -> plant.F
simulation: {t_final: 1.0, solver: rk4, dt: 1.0e-2}
"""
METRICS = {"y_end": "final(plant.y)", "y_max": "max(plant.y)"}


@pytest.fixture
def study_file(fmu, tmp_path):
    """The diagram above beside a fresh copy of the MSD FMU (a file no process opened)."""
    shutil.copy(fmu("msd", 3, ("me", "cs")), tmp_path / "msd.fmu")
    (tmp_path / "fmu_study.yaml").write_text(DIAGRAM)
    return str(tmp_path / "fmu_study.yaml")


def _check_members(study, path):
    assert list(study.table["k"]) == K and set(study.table["status"]) == {"ok"}
    for _, row in study.table.iterrows():
        r = blocksim.simulate(blocksim.load(path, {"k": row["k"]}))
        assert row["y_end"] == float(r["plant.y"][-1])           # bit for bit
        assert row["y_max"] == float(np.max(r["plant.y"]))
    assert len(set(study.table["y_end"])) == len(K)               # the parameter reached the FMU


def test_members_in_the_process_share_one_unpacked_archive(study_file, monkeypatch):
    from blocks.fmu import archive, instance
    unpacked, made = [], []
    real_unpack, real_new = archive._unpack, instance.new_instance
    monkeypatch.setattr(archive, "_unpack", lambda p: unpacked.append(p) or real_unpack(p))
    monkeypatch.setattr(instance, "new_instance",
                        lambda spec, t0: made.append(spec.start_values) or real_new(spec, t0))
    monkeypatch.setattr("blocks.fmu.block.new_instance", instance.new_instance)
    study = blocksim.sweep(study_file, grid={"k": K}, metrics=METRICS, scheduler="synchronous",
                           progress=False)
    # one unpacking of the file for the whole study; one initialised instance per member,
    # each with its own k (value reference 1) and the file's m (value reference 0)
    assert unpacked == [os.path.join(os.path.dirname(study_file), "msd.fmu")]
    assert sorted(made) == sorted([(1, k), (0, 2.0)] for k in K)
    _check_members(study, study_file)


@pytest.mark.slow   # a secured local cluster of two worker processes importing blocksim, FMPy
def test_members_on_dask_workers_each_load_their_own_instances(study_file):
    pytest.importorskip("distributed")
    from blocksim.study import cluster as cluster_module
    fmu_path = os.path.join(os.path.dirname(study_file), "msd.fmu")

    def probe():
        """In a worker: its pid, the folders it unpacked the file into, its live instances."""
        import blocks.fmu.archive as archive
        import blocks.fmu.instance as instance
        folders = [a.folder for key, a in archive._opened.items()
                   if key[0] == os.path.realpath(fmu_path)]
        return os.getpid(), folders, sum(1 for i in instance._live.values()
                                         if i.spec.path == fmu_path)

    with cluster_module.local_cluster(2) as client:
        study = blocksim.sweep(study_file, grid={"k": K}, metrics=METRICS, scheduler=client,
                               progress=False)
        seen = list(client.run(probe).values())
    _check_members(study, study_file)
    # every member ran in a worker process, each with its own initialised instance; a
    # worker unpacked the file once (its own private folder), whatever members it ran
    assert os.getpid() not in [pid for pid, _, _ in seen]
    assert sum(n for _, _, n in seen) == len(K)
    ran = [folders for _, folders, n in seen if n]
    assert all(len(folders) == 1 for folders in ran)
    assert len({folders[0] for folders in ran}) == len(ran)
