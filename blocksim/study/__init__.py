"""Studies: parameter grids and Monte Carlo of a diagram, run on Dask.

    study = blocksim.sweep("diagrams/hat.yaml", grid={"heading": [0, 3.14]},
                           metrics={"z_span": "ptp(arm.tip[:, 2])"}, t_final=30)
    study.table          # pandas DataFrame, one row per member
"""

from .members import StudyError
from .study import Study
from .runner import sweep

__all__ = ["sweep", "Study", "StudyError"]
