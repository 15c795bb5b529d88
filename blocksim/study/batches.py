"""Members in batches: Dask is sent a batch of members, not one member, per task.

A member's own run costs milliseconds in the accelerated mode (the MSD's 10 s at 1 ms:
about 15 ms); Dask's cost per task (scheduling, pickling the task and its row, TLS) is of
the same order, so member by member a study of small members is mostly overhead. A batch
runs its members one after another in one worker process (`run_batch`), each exactly as
`run_member` runs it alone, so each member's row and kept trace are those of a single
run of it, and one member's failure is its own row (its error and time) while the rest
of the batch completes.
"""

from __future__ import annotations

import math

from .member import run_member
from .members import StudyError

BATCHES_PER_WORKER = 4   # a worker's share in this many batches: balance, and progress
MAX_BATCH = 256          # members: a lost worker costs at most this many to run again


def batch_size(members: int, workers: int, given=None) -> int:
    """The members per batch: `given` (sweep(batch=), --batch), else the members spread
    over BATCHES_PER_WORKER batches a worker, at most MAX_BATCH."""
    if given is not None:
        if isinstance(given, bool) or not isinstance(given, int) or given < 1:
            raise StudyError(f"batch must be a whole number of members >= 1, got {given!r}")
        return given
    return max(1, min(MAX_BATCH, math.ceil(members / (max(workers, 1) * BATCHES_PER_WORKER))))


def batches(tasks: list, size: int) -> list[list]:
    """`tasks` cut into consecutive batches of `size` (the last one shorter)."""
    return [tasks[i:i + size] for i in range(0, len(tasks), size)]


def run_batch(tasks) -> list[dict]:
    """Each member's row (`run_member`: never raises for a member's own failure)."""
    return [run_member(task) for task in tasks]
