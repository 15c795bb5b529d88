"""The flagship's sea-state study, short: 2 headings x 2 seeds of 10 s on a local cluster
that the call starts and closes. Each member must equal the same run made directly with
`simulate` (bit for bit), and the headings and seeds must matter."""

from __future__ import annotations

import os

import numpy as np

import blocksim
from blocksim.study.study_file import read_study

HERE = os.path.dirname(os.path.abspath(__file__))
STUDY = os.path.join(HERE, "..", "..", "studies", "hat_sea_states.yaml")


def test_short_flagship_study_equals_direct_runs():
    spec = read_study(STUDY)
    assert spec["grid"]["heading"] == list(np.linspace(0, np.pi, 5))
    assert spec["grid"]["seed"] == list(range(1, 51))
    grid = {"heading": [spec["grid"]["heading"][3], spec["grid"]["heading"][4]], "seed": [1, 2]}
    study = blocksim.sweep(spec["source"], grid=grid, metrics=spec["metrics"], t_final=10.0,
                           workers=2, progress=False)
    t = study.table
    assert list(t["status"]) == ["ok"] * 4, list(t["error"])
    for _, row in t.iterrows():
        r = blocksim.simulate(blocksim.load(spec["source"], {"heading": row["heading"],
                                                             "seed": row["seed"]}), t_final=10.0)
        tip, force = r["arm.tip"], r["human.force"]
        assert row["x_span"] == np.ptp(tip[:, 0]) and row["z_span"] == np.ptp(tip[:, 2])
        assert row["force_range"] == np.ptp(force[:, 2])
    assert len(set(t["force_range"])) == 4          # every heading and seed changes the run
