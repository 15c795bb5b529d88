"""`sweep()`: run a study's members on Dask's distributed scheduler and tabulate them.

Dask does the scheduling (a LocalCluster of worker processes, an existing cluster by
address, or in-process for debugging); this module only builds the members, hands them
out, and writes each finished member's row at once, so an interrupted study loses none.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import pickle
import sys

from . import rows as row_format
from .folder import (Unreadable, manifest, open_folder, read_json, read_trace, row_path,
                     trace_path, write_row)
from .identity import member_id, run_settings
from .member import MemberTask, build, run_member
from .members import StudyError, members as make_members
from .metrics import available_names, metrics as make_metrics
from .study import COLUMNS_AFTER, Study


def sweep(source, grid=None, samples=None, n=None, seed=None, metrics=None, t_final=None,
          workers=None, scheduler=None, out=None, keep_traces=False, progress=True,
          overrides=None, units=None, fresh=False, resume=False, allow_outside=False,
          batch=None, **simulate_options) -> Study:
    """Run `source` (a diagram file, or a Diagram that pickles) once per member.

    grid: {name: [values]} (Cartesian product); samples: {name: 'uniform(a, b)'} with `n`
    draws from `numpy.random.SeedSequence(seed)`; names as `--set` takes them. metrics:
    {name: expression or {expression:, unit:}} (see `blocksim.study.metrics`), checked
    against the compiled diagram before any member runs. overrides: {name: value} set in
    every member (`--set`). units: {parameter or metric: unit} for the plots. workers:
    processes of the local cluster (default: the cores). scheduler: None (a local
    cluster, started and closed here), 'synchronous' (in-process), an address
    'tcp://host:port' or a `distributed.Client`. out: the study's folder (folder.py):
    running again with the same out reuses what its members computed, and refuses a
    folder of other settings; fresh=True starts over there, resume=True requires a study
    there to continue. batch: members per Dask task (batches.py; default: from the
    members and the workers). simulate_options: passed to `simulate()` for every member.
    """
    _check_scheduler(scheduler)
    from .batches import batch_size
    batch_size(1, 1, batch)             # a bad batch= is refused before anything runs
    metric_list = make_metrics(metrics or {})
    options = _options(simulate_options, t_final)
    points = make_members(grid, samples, n, seed)
    parameters = list(grid or {}) + list(samples or {})
    fixed = _fixed(overrides, parameters)
    for m in metric_list:
        if m.name in parameters:
            raise StudyError(f"metric '{m.name}': the name is a parameter of the study's "
                             f"table; choose another")
    base = _base(source, {**fixed, **points[0]}, allow_outside)
    digest = _digest(source, base)
    settings = run_settings(base, options)
    _check_metrics(base, options, metric_list)
    source_name = (os.fspath(source) if isinstance(source, (str, os.PathLike))
                   else repr(source))
    folder = open_folder(out, manifest(source_name, digest, settings, seed, grid or {},
                                       {k: str(v) for k, v in (samples or {}).items()}, n),
                         fresh=fresh, resume=resume)
    tasks, seen = [], set()
    for point in points:
        mid = member_id({**fixed, **point}, digest, settings, seed)
        if mid in seen:
            raise StudyError(f"member {point} appears twice in the study")
        seen.add(mid)
        trace = trace_path(folder, mid) if folder and keep_traces else None
        tasks.append(MemberTask(mid, source, {**fixed, **point},
                                {m.name: m.text for m in metric_list}, options, trace,
                                allow_outside))
    rows, todo, notes = _plan(folder, tasks, metric_list, keep_traces)
    if progress:
        for note in notes:
            print(f"blocksim sweep: {note}", file=sys.stderr)
    if folder and keep_traces and todo:
        os.makedirs(os.path.join(folder, "traces"), exist_ok=True)
    meta = {"source": source_name, "options": {k: repr(v) for k, v in options.items()},
            "units": _units(base, parameters, metric_list, units), "grid": list(grid or {})}
    try:
        for row in _execute(todo, scheduler, workers, progress, batch):
            rows[row["member"]] = row
            if folder:
                write_row(folder, row)
    finally:
        study = Study(_table(tasks, rows, parameters, metric_list), parameters,
                      {m.name: m.text for m in metric_list}, meta,
                      skipped=len(tasks) - len(todo), notes=notes)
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


def _fixed(overrides, parameters):
    if overrides is not None and not isinstance(overrides, dict):
        raise StudyError(f"overrides: expected a mapping of name to value, got {overrides!r}")
    fixed = dict(overrides or {})
    both = sorted(set(fixed) & set(parameters))
    if both:
        raise StudyError(f"{both} both set for every member and varied by the study")
    return fixed


def _base(source, first_overrides, allow_outside):
    """The first member's Diagram, built here once to check the study."""
    from ..errors import BlocksimError
    try:
        return build(source, first_overrides, allow_outside)
    except BlocksimError as exc:
        raise StudyError(f"the study's diagram: {exc}") from None


def _check_metrics(diagram, options, metric_list):
    """Each metric's names against what a member's run records, before any member runs."""
    from ..errors import BlocksimError
    from ..options import RunOptions
    if not metric_list:
        return
    try:
        run = RunOptions.from_mapping(diagram.simulation).replace(
            **{k: v for k, v in options.items() if k != "initial_state"})
        model = diagram.compile(algebraic_loops=run.algebraic_loops,
                                zero_crossings=run.zero_crossings)
        available, unlogged = available_names(model, run.log)
    except BlocksimError as exc:
        raise StudyError(f"the study's diagram: {exc}") from None
    for metric in metric_list:
        metric.check(available, unlogged)


def _digest(source, diagram) -> str:
    """The diagram's content (its files, or its pickle)."""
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


def _units(diagram, parameters, metric_list, given):
    """Each parameter's and metric's unit: given, a metric's own, else a block
    parameter's declared unit ('' where none is known)."""
    from ..errors import did_you_mean
    if given is not None and not isinstance(given, dict):
        raise StudyError(f"units: expected a mapping of name to unit, got {given!r}")
    given = dict(given or {})
    names = parameters + [m.name for m in metric_list]
    for name, unit in given.items():
        if name not in names:
            raise StudyError(f"units: '{name}' is no parameter or metric of the study."
                             + did_you_mean(name, names))
        if not isinstance(unit, str):
            raise StudyError(f"units: the unit of '{name}' must be text, got {unit!r}")
    units = {m.name: given.get(m.name, m.unit) for m in metric_list}
    for name in parameters:
        units[name] = given[name] if name in given else _parameter_unit(diagram, name)
    return units


def _parameter_unit(diagram, name) -> str:
    path, dot, pname = name.rpartition(".")
    if not dot:
        return ""
    container = diagram
    *subs, block_name = path.split("/")
    for sub in subs:
        container = getattr(container, "blocks", {}).get(sub)
    block = getattr(container, "blocks", {}).get(block_name)
    spec = block.parameter_specs().get(pname) if hasattr(block, "parameter_specs") else None
    return getattr(spec, "unit", "") or ""


def _plan(folder, tasks, metric_list, keep_traces):
    """What an earlier run in `folder` left that holds for this study: {member: row} of
    the members not to run, the tasks to run, and notes on what was reused or redone."""
    done, todo = {}, []
    damaged, from_traces, again, names = 0, 0, 0, {}
    for task in tasks:
        row = _read_row(folder, task.member) if folder else None
        if row == "damaged":
            damaged += 1
        if not isinstance(row, dict) or row["retry"]:
            todo.append(task)
            continue
        if keep_traces and row["run"] == "ok" and read_trace(task.trace_path) is None:
            todo.append(task)
            continue
        need = [m for m in metric_list if m.name in row_format.missing(row, metric_list)]
        if need:
            result = read_trace(trace_path(folder, task.member))
            if result is None or not all(s in result for m in need for s in m.signals):
                names.update(dict.fromkeys(m.name for m in need))
                again += 1
                todo.append(task)
                continue
            row_format.evaluate(row, need, result)
            write_row(folder, row)
            from_traces += 1
        done[task.member] = row
    notes = []
    if damaged:
        notes.append(f"{damaged} member row(s) in {folder}/members could not be read back "
                     f"as rows: those members run again")
    if from_traces:
        notes.append(f"{from_traces} member(s) got new or changed metrics from their kept "
                     f"traces")
    if again:
        notes.append(f"{again} member(s) run again for metric(s) {', '.join(names)}: no "
                     f"kept trace holds what they need (keep traces with --keep-traces)")
    return done, todo, notes


def _read_row(folder, member):
    """The member's row in `folder`, None if there is none, 'damaged' if it is no row."""
    path = row_path(folder, member)
    if not os.path.lexists(path):
        return None
    try:
        row = read_json(path)
    except Unreadable:
        return "damaged"
    return "damaged" if row_format.problem(row, member) else row


def _execute(tasks, scheduler, workers, progress, batch=None):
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
        yield from _on_dask(tasks, scheduler, workers, bar, batch)
    finally:
        bar.close()


def _on_dask(tasks, scheduler, workers, bar, batch):
    """Dask runs batches of members (batches.py); each batch's rows come back together."""
    from distributed import as_completed

    from .batches import batch_size, batches, run_batch
    from .cluster import connect, local_cluster
    with contextlib.ExitStack() as stack:
        if scheduler is None:
            client = stack.enter_context(local_cluster(workers))
        elif isinstance(scheduler, str):
            client = connect(scheduler)
            stack.callback(client.close)
        else:
            client = scheduler          # a distributed.Client the caller owns
        known = (workers or os.cpu_count() or 1) if scheduler is None else \
            len(client.scheduler_info().get("workers", {}))   # those connected by now
        size = batch_size(len(tasks), known, batch)
        groups = batches(tasks, size)
        futures = [client.submit(run_batch, group, key=f"batch-{group[0].member}", pure=False)
                   for group in groups]
        by_key = {f.key: g for f, g in zip(futures, groups)}
        for future in as_completed(futures):
            try:
                rows = future.result()
            except Exception as exc:  # noqa: BLE001 - a worker lost, a task not unpickled
                rows = [row_format.failed_row(task.member, f"{type(exc).__name__}: {exc}",
                                              retry=True) for task in by_key[future.key]]
            future.release()
            for row in rows:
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
        record.update(row_format.table_fields(row, metric_list))
        records.append(record)
    columns = parameters + [m.name for m in metric_list] + list(COLUMNS_AFTER)
    return pd.DataFrame.from_records(records, columns=columns)
