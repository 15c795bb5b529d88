"""`blocksim view FILE [--result R.npz | --study DIR] [-o PAGE.html] [--open]` and
`blocksim view FILE --serve [--port N]` (docs/view.md)."""

from __future__ import annotations

import os


def add_parser(sub, common, overrides):
    p = sub.add_parser("view", parents=[common], help="the diagram and its results in a browser",
                       description="Write one self-contained HTML page (no network) of a "
                                   "diagram, its subsystems and a result's or a study's "
                                   "signals; or serve it live (--serve). See docs/view.md.")
    p.add_argument("file", help="diagram file (.yaml)")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--result", metavar="R.npz", help="a result saved by 'run --out'")
    what.add_argument("--study", metavar="DIR", help="a study folder written by 'sweep --out'")
    p.add_argument("-o", "--output", metavar="PAGE.html",
                   help="the page (default: the diagram's name with .html, here)")
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
    p.add_argument("--serve", action="store_true", help="a live page on 127.0.0.1: edit "
                   "parameters, Run, Stop (needs tornado)")
    p.add_argument("--port", type=int, default=0, metavar="N",
                   help="the live page's port (default: a free one)")
    overrides(p)
    p.set_defaults(func=cmd_view)


def cmd_view(args):
    from ...files.loader import parse_overrides
    from ...run.outputs import check_output
    from . import load_inputs
    from .page import page_data, write_page
    overrides = parse_overrides(args.overrides)
    if args.serve:
        from .live import serve
        return serve(args.file, overrides, port=args.port, open_browser=args.open,
                     allow_outside=args.allow_outside)
    if args.output:
        check_output(args.output, (".html", ".htm"), "-o")
    diagram, model, result, study = load_inputs(args.file, args.result, args.study, overrides,
                                                args.allow_outside)
    out = check_output(args.output or f"{diagram.name}.html", (".html", ".htm"), "-o")
    write_page(out, page_data(diagram, model, result, study))
    print(out)
    if args.open:
        import webbrowser
        webbrowser.open("file://" + os.path.abspath(out))
    return 0
