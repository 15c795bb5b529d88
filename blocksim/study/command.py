"""`blocksim sweep`: a study from the command line, and `blocksim plot DIR` of one."""

from __future__ import annotations

import os
import sys

from ..errors import BlocksimError


def add_parser(sub, common, overrides):
    """Register `blocksim sweep` on the CLI's subparsers."""
    p = sub.add_parser("sweep", parents=[common], help="run a study: a grid or Monte Carlo",
                       description="Run a diagram once per member of a parameter grid "
                       "and/or Monte Carlo samples on Dask; print and save a table of metrics.")
    p.add_argument("file", help="a study file (studies/*.yaml) or a diagram file")
    overrides(p)        # --set NAME=VALUE (every member), --allow-outside
    p.add_argument("--grid", action="append", default=[], metavar="NAME=a,b,c",
                   help="grid values, or NAME=start:stop:count; repeatable")
    p.add_argument("--sample", action="append", default=[], metavar="NAME=LAW",
                   help="Monte Carlo: NAME=uniform(a,b), normal(m,s), lognormal(m,s), "
                   "loguniform(a,b) or choice([..]); repeatable")
    p.add_argument("--n", type=int, help="number of Monte Carlo draws")
    p.add_argument("--seed", type=int, help="seed of the draws")
    p.add_argument("--metric", action="append", default=[], metavar="NAME=EXPR",
                   help="a metric, e.g. z_span='ptp(arm.tip[:, 2])'; repeatable")
    from ..options import add_arguments
    add_arguments(p, ("t_final", "solver", "dt", "rtol", "atol", "mode"))   # of every member
    from ..options import cli_type
    p.add_argument("--member-timeout", type=cli_type("timeout"), metavar="S",
                   help="wall-clock limit of each member's run, s: past it the member fails, "
                   "its partial result kept (default: the study file's timeout, else none)")
    p.add_argument("--workers", type=int, metavar="N", help="local worker processes "
                   "(default: the cores)")
    p.add_argument("--batch", type=int, metavar="B", help="members per Dask task (default: "
                   "from the members and the workers)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler "
                   "(tcp://host:8786), or 'synchronous' (in-process)")
    p.add_argument("--out", metavar="DIR", help="the study's folder (table.parquet, member "
                   "rows); a rerun reuses what holds, and refuses a folder of other settings")
    p.add_argument("--fresh", action="store_true", help="start over in --out DIR, deleting "
                   "the study there")
    p.add_argument("--resume", action="store_true", help="continue the same study in --out "
                   "DIR (refused if DIR holds no study or another one)")
    p.add_argument("--keep-traces", action="store_true", help="save each member's result in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_sweep)


def _pairs(items, flag):
    out = {}
    for item in items:
        name, eq, value = item.partition("=")
        if not eq or not name.strip() or not value.strip():
            raise BlocksimError(f"{flag} expects NAME=VALUE, got {item!r}")
        out[name.strip()] = value.strip()
    return out


def _grid_value(text):
    from ..files.loader import parse_overrides
    if text.count(":") == 2:
        return text
    return [parse_overrides([f"v={v}"])["v"] for v in text.split(",")]


def settings(args) -> dict:
    """sweep() keyword arguments from a study or diagram file and the options."""
    from ..options import cli_changes
    from .study_file import is_study_file, read_study
    if is_study_file(args.file):
        spec = read_study(args.file)
    else:
        spec = {"source": args.file, "grid": {}, "samples": {}, "metrics": {}, "options": {},
                "units": {}}
    spec["grid"].update({k: _grid_value(v) for k, v in _pairs(args.grid, "--grid").items()})
    spec["samples"].update(_pairs(args.sample, "--sample"))
    spec["metrics"].update(_pairs(args.metric, "--metric"))
    for key in ("n", "seed"):
        if getattr(args, key) is not None:
            spec[key] = getattr(args, key)
    spec["options"].update(cli_changes(args))
    from ..files.loader import parse_overrides
    spec["overrides"] = parse_overrides(getattr(args, "overrides", None))
    if getattr(args, "member_timeout", None) is not None:
        spec["options"]["timeout"] = args.member_timeout
    if not spec["metrics"]:
        raise BlocksimError("a study needs at least one metric (--metric NAME=EXPR, or "
                            "metrics: in a study file)")
    return spec


def cmd_sweep(args):
    import pandas as pd

    from .runner import sweep
    spec = settings(args)
    options = spec.pop("options")
    study = sweep(spec.pop("source"), **spec, workers=args.workers, scheduler=args.scheduler,
                  batch=args.batch, out=args.out, keep_traces=args.keep_traces,
                  progress=not args.quiet, fresh=args.fresh, resume=args.resume,
                  allow_outside=args.allow_outside, **options)
    table = study.table
    ok = int((table["status"] == "ok").sum())
    print(f"{len(table)} members: {ok} ok, {len(table) - ok} failed"
          + (f"; {study.skipped} not run, their results were in {args.out}"
             if study.skipped else ""))
    if args.quiet:      # else sweep() said so on stderr before the work
        for note in study.notes:
            print(note)
    if ok:
        with pd.option_context("display.width", 120, "display.max_columns", 30):
            print(study.summary().to_string(
                float_format=lambda v: "" if v != v else f"{v:.6g}"))
    for _, row in study.failed.head(5).iterrows():
        print(f"failed {row['member']}: {row['error']}", file=sys.stderr)
    if args.out:
        print(f"wrote {os.path.join(args.out, 'table.parquet')}")
    return 0 if ok == len(table) else 1

