"""`sweep()`: run a study's members on Dask's distributed scheduler and tabulate them.

Dask does the scheduling (a LocalCluster of worker processes, an existing cluster by
address, or in-process for debugging); this module only builds the members, hands them
out, and writes each finished member's row at once, so an interrupted study loses none.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import pickle

from ..atomic import write_atomic
from .member import MemberTask, build, member_id, run_member
from .members import StudyError, members as make_members
from .metrics import metrics as make_metrics
from .study import COLUMNS_AFTER, Study


def sweep(source, grid=None, samples=None, n=None, seed=None, metrics=None, t_final=None,
          workers=None, scheduler=None, out=None, keep_traces=False, progress=True,
          **simulate_options) -> Study:
    """Run `source` (a diagram file, or a Diagram that pickles) once per member.

    grid: {name: [values]} (Cartesian product); samples: {name: 'uniform(a, b)'} with `n`
    draws from `numpy.random.SeedSequence(seed)`; names as `--set` takes them. metrics:
    {name: expression} (see `blocksim.study.metrics`). workers: processes of the local
    cluster (default: the cores). scheduler: None (a local cluster, started and closed
    here), 'synchronous' (in-process), an address 'tcp://host:port' or a
    `distributed.Client`. out: a folder for table.parquet (and with keep_traces one result
    file per member); running again with the same out skips finished members.
    simulate_options: passed to `simulate()` for every member.
    """
    _check_scheduler(scheduler)
    metric_list = make_metrics(metrics or {})
    options = _options(simulate_options, t_final)
    points = make_members(grid, samples, n, seed)
    parameters = list(grid or {}) + list(samples or {})
    digest = _digest(source, points[0] if points else {})
    folder = _prepare(out)
    tasks, seen, rows = [], set(), {}
    for point in points:
        mid = member_id(point, digest)
        if mid in seen:
            raise StudyError(f"member {point} appears twice in the study")
        seen.add(mid)
        trace = os.path.join(folder, "traces", f"{mid}.npz") if folder and keep_traces else None
        tasks.append(MemberTask(mid, source, point, {m.name: m.text for m in metric_list},
                                options, trace))
    done = _finished(folder, tasks)
    todo = [t for t in tasks if t.member not in done]
    rows.update(done)
    meta = {"source": os.fspath(source) if isinstance(source, (str, os.PathLike)) else repr(source),
            "options": {k: repr(v) for k, v in options.items()}}
    try:
        for row in _execute(todo, scheduler, workers, progress):
            rows[row["member"]] = row
            if folder:
                _write_json(os.path.join(folder, "members", f"{row['member']}.json"), row)
    finally:
        study = Study(_table(tasks, rows, parameters, metric_list), parameters,
                      {m.name: m.text for m in metric_list}, meta, skipped=len(done))
        if folder:
            study.save(os.path.join(folder, "table.parquet"))
    return study


def _check_scheduler(scheduler):
    """A scheduler address's form (and TLS credentials), before anything is built."""
    if isinstance(scheduler, str) and scheduler != "synchronous":
        from .cluster import check_address
        check_address(scheduler)
    elif scheduler is not None and not isinstance(scheduler, str) \
            and not hasattr(scheduler, "submit"):
        raise StudyError(f"scheduler must be None (a local cluster), 'synchronous', an "
                         f"address or a distributed.Client, got {type(scheduler).__name__}")


def _options(simulate_options, t_final):
    """The members' simulate() keyword arguments, checked once here (each member's file
    settings, which its parameters may change, are merged in by its own run)."""
    from ..options import OPTIONS, RunOptions
    valid = set(OPTIONS) - {"progress"} | {"initial_state"}
    unknown = sorted(set(simulate_options) - valid)
    if unknown:
        raise StudyError(f"unknown simulate option(s) {unknown}; valid: {', '.join(sorted(valid))}")
    options = dict(simulate_options)
    if t_final is not None:
        options["t_final"] = t_final
    RunOptions().replace(**{k: v for k, v in options.items() if k != "initial_state"})
    return options


def _digest(source, first_overrides) -> str:
    """The diagram's content (its files, or its pickle), checked by building it once."""
    from ..errors import BlocksimError
    try:
        diagram = build(source, first_overrides)
    except BlocksimError as exc:
        raise StudyError(f"the study's diagram: {exc}") from None
    h = hashlib.sha256()
    if isinstance(source, (str, os.PathLike)):
        for path in [os.fspath(source), *_files(diagram)]:
            with open(path, "rb") as f:
                h.update(f.read())
    else:
        h.update(pickle.dumps(source))
    return h.hexdigest()


def _files(diagram):
    """Included subsystem files and file parameters of a built diagram, in order."""
    from ..params import FilePath
    for block in diagram.blocks.values():
        if hasattr(block, "graph"):
            if getattr(block, "source", None):
                yield block.source
            yield from _files(block)
            continue
        for name, param in block.parameter_specs().items():
            value = getattr(block, name, None)
            if isinstance(param.kind, FilePath) and isinstance(value, str) \
                    and os.path.isfile(value):
                yield value


def _prepare(out):
    if out is None:
        return None
    folder = os.fspath(out)
    if os.path.exists(folder) and not os.path.isdir(folder):
        raise StudyError(f"out '{folder}' is a file; a study writes a folder")
    for sub in ("members", "traces"):
        os.makedirs(os.path.join(folder, sub), exist_ok=True)
    return folder


def _finished(folder, tasks) -> dict:
    """Rows of members an earlier run of this study already finished."""
    if not folder:
        return {}
    rows = {}
    for task in tasks:
        path = os.path.join(folder, "members", f"{task.member}.json")
        if os.path.exists(path):
            try:
                with open(path, encoding="utf-8") as f:
                    rows[task.member] = json.load(f)
            except (OSError, ValueError):
                continue        # unreadable: run the member again
            if task.trace_path and not os.path.exists(task.trace_path):
                del rows[task.member]
    return rows


def _write_json(path, row):
    write_atomic(path, lambda f: json.dump(row, f, sort_keys=True))


def _execute(tasks, scheduler, workers, progress):
    """Yield each task's row as it finishes, in whatever order Dask finishes them."""
    from tqdm import tqdm
    bar = tqdm(total=len(tasks), desc="members", unit="member", disable=not progress or not tasks)
    try:
        if scheduler == "synchronous":
            for task in tasks:
                yield run_member(task)
                bar.update()
            return
        if not tasks:
            return
        yield from _on_dask(tasks, scheduler, workers, bar)
    finally:
        bar.close()


def _on_dask(tasks, scheduler, workers, bar):
    from distributed import as_completed

    from .cluster import connect, local_cluster
    with contextlib.ExitStack() as stack:
        if scheduler is None:
            client = stack.enter_context(local_cluster(workers))
        elif isinstance(scheduler, str):
            client = connect(scheduler)
            stack.callback(client.close)
        else:
            client = scheduler          # a distributed.Client the caller owns
        futures = [client.submit(run_member, task, key=f"member-{task.member}", pure=False)
                   for task in tasks]
        by_key = {f.key: t for f, t in zip(futures, tasks)}
        for future in as_completed(futures):
            try:
                row = future.result()
            except Exception as exc:  # noqa: BLE001 - a worker lost, a task not unpickled
                row = {"member": by_key[future.key].member, "status": "failed",
                       "error": f"{type(exc).__name__}: {exc}", "wall_time": float("nan")}
            future.release()
            bar.update()
            yield row


def _table(tasks, rows, parameters, metric_list):
    import pandas as pd
    records = []
    for task in tasks:
        row = rows.get(task.member)
        if row is None:
            continue                    # not run (an interrupted study)
        record = {p: task.overrides.get(p) for p in parameters}
        for m in metric_list:
            record[m.name] = row.get(m.name, float("nan"))
        record.update({k: row.get(k) for k in COLUMNS_AFTER})
        records.append(record)
    columns = parameters + [m.name for m in metric_list] + list(COLUMNS_AFTER)
    return pd.DataFrame.from_records(records, columns=columns)
