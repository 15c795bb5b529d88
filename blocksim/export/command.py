"""`blocksim export-fmu`: registered on the CLI by blocksim/cli.py."""

from __future__ import annotations


def add_parser(sub, common, overrides):
    p = sub.add_parser("export-fmu", parents=[common], help="write a diagram file as an FMU",
                       description="Write a diagram file with exported inputs/outputs as a "
                       "co-simulation FMU (docs/fmu.md); it needs Python with blocksim where "
                       "it runs.")
    p.add_argument("file", help="diagram file (.yaml) with `inputs`/`outputs`")
    p.add_argument("-o", "--output", required=True, metavar="FMU", help="the .fmu to write")
    p.add_argument("--fmi", type=int, choices=(2, 3), default=3,
                   help="FMI version (default 3: pythonfmu3; 2: pythonfmu)")
    p.add_argument("--allow-outside", action="store_true",
                   help="let the diagram name files outside its folder (absolute paths, ..)")
    p.set_defaults(func=cmd_export_fmu)


def cmd_export_fmu(args):
    from ..run.outputs import check_output
    from .fmu import export_fmu
    check_output(args.output, (".fmu",), "-o")
    export_fmu(args.file, args.output, args.fmi, allow_outside=args.allow_outside)
    print(f"wrote {args.output} (FMI {args.fmi}.0 co-simulation)")
    return 0
