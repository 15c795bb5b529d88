"""The `blocksim` command: run, check, list blocks, plot results, draw diagrams.

    blocksim run FILE [--set NAME=VALUE ...] [--t-final T] [--t-start T] [--solver NAME]
                      [--dt H] [--rtol R] [--atol A] [--max-step H] [--first-step H]
                      [--output-step H] [--refine N] [--algebraic-loops error|solve]
                      [--zero-crossings on|off] [--max-consecutive-events N]
                      [--mode normal|accelerated]
                      [--out results.npz] [--plot traces.png] [--quiet]
    blocksim check FILE [--set ...]
    blocksim blocks [NAME]
    blocksim plot RESULTS [--signals a.out,b.out] [--preset NAME] [-o out.png]
    blocksim draw FILE [-o diagram.svg|png] [--depth N] [--set ...]
    blocksim view FILE [--result R.npz | --study DIR] [-o PAGE.html] [--open] [--set ...]
    blocksim view FILE --serve [--port N] [--open]
    blocksim linearize FILE (--input SIG --output SIG | --open-loop SIG) [--at steady|T]
                      [--set ...] [--json] [--bode PNG] [--margins] [--pade N]
                      [--sample-time TS]
    blocksim sweep STUDY|FILE [--grid NAME=a,b,c] [--sample NAME=uniform(a,b) --n N --seed S]
                   [--metric NAME=EXPR] [--set NAME=VALUE] [--t-final T] [--solver NAME]
                   [--dt H] [--rtol R] [--atol A] [--workers N | --scheduler ADDRESS]
                   [--out DIR [--fresh | --resume]]
    blocksim --version

Output names are checked before any work (blocksim.run.outputs). `--help`, `--version`,
`blocks` and usage errors import no heavy library: commands import what they use.

Exit codes: 0 success, 1 a diagram or simulation error (the message on stderr; the
traceback too with --debug), 2 a usage error. See docs/cli.md.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
import warnings

import numpy as np

from . import __version__
from .errors import BlocksimError, SimulationError
from .run.outputs import RESULT_FORMATS, check_output, image_formats

EXIT_OK, EXIT_ERROR, EXIT_USAGE = 0, 1, 2


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        with _concise_warnings(args.command):   # every command's, library ones included
            return args.func(args) or EXIT_OK
    except BlocksimError as exc:
        if getattr(args, "debug", False):
            raise
        print(f"blocksim {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except BrokenPipeError:     # `blocksim check f | head`: the reader left early
        sys.stdout = open(os.devnull, "w")
        return EXIT_OK
    except KeyboardInterrupt:
        print(f"blocksim {args.command}: interrupted", file=sys.stderr)
        return 130


class _Parser(argparse.ArgumentParser):
    """argparse, with a bad option value (`--dt 1ms`) told in one line, not the usage."""

    def error(self, message):
        if message.startswith("argument "):
            self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        super().error(message)


def _parser():
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show tracebacks of errors")
    parser = _Parser(prog="blocksim", parents=[common],
                     description="Simulink-like block-diagram simulation.")
    parser.add_argument("--version", action="version", version=f"blocksim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    def overrides(p):
        p.add_argument("--set", dest="overrides", action="append", default=[],
                       metavar="NAME=VALUE", help="change a parameter (k=8) or a block "
                       "parameter (valve.tau=0.003, arm/joint2/valve.tau=...); repeatable")
        p.add_argument("--allow-outside", action="store_true",
                       help="let the diagram name files outside its folder (absolute paths, ..)")

    run = sub.add_parser("run", parents=[common], help="simulate a diagram file",
                         description="Simulate a diagram file and print a summary.")
    run.add_argument("file", help="diagram file (.yaml)")
    overrides(run)
    _run_options(run)
    run.add_argument("--out", metavar="RESULTS", help="save the result (.npz or .csv)")
    run.add_argument("--plot", metavar="PNG", help="plot the logged signals to this file")
    run.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    run.set_defaults(func=cmd_run)

    check = sub.add_parser("check", parents=[common], help="load and compile only",
                           description="Load and compile a diagram file; print the schedule.")
    check.add_argument("file")
    overrides(check)
    check.set_defaults(func=cmd_check)

    blocks = sub.add_parser("blocks", parents=[common], help="the block library",
                            description="List block types, or describe one.")
    blocks.add_argument("name", nargs="?", help="a block type to describe")
    blocks.set_defaults(func=cmd_blocks)

    plot = sub.add_parser("plot", parents=[common], help="plot a saved result",
                          description="Plot the traces of a saved result against time.")
    plot.add_argument("results", help="a result file written by 'run --out' (.npz or .csv), "
                      "or a study folder written by 'sweep --out'")
    plot.add_argument("--signals", metavar="A,B", help="comma-separated signal names")
    plot.add_argument("--preset", metavar="NAME", help="a named plot layout")
    plot.add_argument("-o", "--output", metavar="PNG", help="image file (default: RESULTS.png)")
    plot.set_defaults(func=cmd_plot)

    draw = sub.add_parser("draw", parents=[common], help="draw a diagram file",
                          description="Draw a diagram: blocks, ports and wires.")
    draw.add_argument("file")
    draw.add_argument("-o", "--output", metavar="FILE", help="image (.svg, .png, .pdf; "
                      "default FILE.svg)")
    draw.add_argument("--depth", type=int, default=None, metavar="N",
                      help="open subsystems N levels deep (default: all; 0: one box each)")
    overrides(draw)
    draw.set_defaults(func=cmd_draw)
    _add_linearize(sub, common, overrides)
    from .study.command import add_parser as add_sweep
    add_sweep(sub, common, overrides)
    from .present.view.command import add_parser as add_view
    add_view(sub, common, overrides)
    return parser


def _run_options(run):
    """The simulation options of `blocksim run`, from RunOptions' fields, each checked as
    it is parsed."""
    from .options import add_arguments
    add_arguments(run)


# ---- commands ------------------------------------------------------------------------
def _load(args):
    from .files.loader import load, parse_overrides
    return load(args.file, parse_overrides(args.overrides),
                allow_outside=getattr(args, "allow_outside", False))


def _check_run_outputs(args):
    """Refuse --out and --plot names that cannot be written, before the run."""
    if args.out:
        check_output(args.out, RESULT_FORMATS, "--out")
    if args.plot:
        check_output(args.plot, image_formats(), "--plot")


def cmd_run(args):
    _check_run_outputs(args)
    from .present.plotting import plot_result, signal_metadata
    from .run.simulate import simulate

    with _concise_warnings(args.command):
        diagram = _load(args)
        options = run_options(args, diagram)
        model = diagram.compile(algebraic_loops=options.algebraic_loops,
                                zero_crossings=options.zero_crossings)
        if not args.quiet:
            print(_header(diagram, model, args), flush=True)
        start = time.perf_counter()
        try:
            result = simulate(model, options)
        except SimulationError as exc:
            if args.out and exc.result is not None:
                _annotate(exc.result, diagram, model, args.file, signal_metadata)
                raise SimulationError(f"{exc} ({_save_partial(exc.result, args.out)})",
                                      time=exc.time, block=exc.block, result=exc.result) from exc
            raise
    wall = time.perf_counter() - start
    _annotate(result, diagram, model, args.file, signal_metadata)
    if args.out:
        result.save(args.out)
    if args.plot:
        import matplotlib.pyplot as plt
        plt.close(plot_result(result, path=args.plot))
    if not args.quiet:
        print(_summary(diagram, model, result, wall, args))
    return EXIT_OK


def run_options(args, diagram):
    """The RunOptions of `blocksim run`: the file's `simulation:` settings with the
    command's options replacing them."""
    from .options import RunOptions, cli_changes
    progress = not args.quiet and sys.stderr.isatty()
    return RunOptions.from_mapping(diagram.simulation).replace(**cli_changes(args),
                                                                progress=progress)


def _save_partial(result, out) -> str:
    """Save a failed run's result, never over a complete one; says where it went."""
    from .run.result import Result
    target = out
    if os.path.exists(out) and not Result.is_partial_file(out):
        stem, ext = os.path.splitext(out)
        target = f"{stem}.partial{ext}"
    result.save(target)
    upto = f" up to t = {result.t[-1]:g} s" if len(result.t) else ""
    text = f"the partial result{upto} is saved in {target}, marked partial"
    if target != out:
        text += f"; {out} holds a complete result and is left as it was"
    return text


@contextlib.contextmanager
def _concise_warnings(command):
    """Show warnings as one line each, 'blocksim run: warning: ...', without the source
    path and line Python adds (numpy's, scipy's, matplotlib's and Dask's too)."""
    def show(message, category, filename, lineno, file=None, line=None):
        text = " ".join(str(message).split())
        print(f"blocksim {command}: warning: {text}", file=sys.stderr)
    with warnings.catch_warnings():
        warnings.showwarning = show
        yield


def _annotate(result, diagram, model, file, signal_metadata):
    result.meta.update(file=os.fspath(file), description=diagram.description,
                       log=list(diagram.log), signals=signal_metadata(model))


def _header(diagram, model, args) -> str:
    return (f"{diagram.name} ({args.file}): {len(model.blocks)} blocks, "
            f"{model.n_states} continuous states, {model.n_discrete} discrete states")


def _summary(diagram, model, result, wall, args) -> str:
    """What the run did, printed after the header."""
    s = result.stats
    lines = []
    solver = str(s.get("solver", "?"))
    tol = (f" (rtol {s['rtol']:g}, atol {s['atol']:g})" if "rtol" in s
           else f" (dt {s['dt']:g} s)" if "dt" in s else "")
    t0, t1 = s.get("t_start", result.t[0] if len(result.t) else 0.0), s.get("t_end", 0.0)
    lines.append(f"solver {solver}{tol}, t = {t0:g} .. {t1:g} s"
                 + (f", stopped by {s['stopped_by']}" if s.get("stopped_by") else ""))
    rejected = s.get("rejected_steps")
    rejected = "" if rejected is None else f" ({rejected} rejected)"
    lines.append(f"{s.get('steps', 0)} steps{rejected}, "
                 f"{s.get('rhs_evaluations', 0)} RHS evaluations, {s.get('events', 0)} events, "
                 f"wall time {wall:.3f} s" + _compile_share(s))
    names = [n for n in (diagram.log or result.names) if n in result]
    if names:
        lines.append("final values:")
        width = min(max(len(n) for n in names), 40)
        for name in names[:20]:
            value = np.asarray(result[name][-1]) if len(result[name]) else np.array(np.nan)
            text = (f"{float(value):.6g}" if value.ndim == 0 else
                    np.array2string(value, precision=5, max_line_width=70, threshold=12))
            lines.append(f"  {name:<{width}}  {text}")
        if len(names) > 20:
            lines.append(f"  ... and {len(names) - 20} more")
    if args.out:
        lines.append(f"saved {args.out}")
    if args.plot:
        lines.append(f"plotted {args.plot}")
    return "\n".join(lines)


def _compile_share(stats) -> str:
    """The accelerated mode's compile time apart from the simulation's ('' if none)."""
    if not stats.get("compile_time"):
        return ""
    return (f" (compiling {stats['compile_time']:.3f} s, "
            f"simulating {stats['simulation_time']:.3f} s)")


def cmd_check(args):
    diagram = _load(args)
    model = diagram.compile()
    print(model.describe())
    print(f"{args.file}: OK")
    return EXIT_OK


def cmd_blocks(args):
    print(describe_block(args.name) if args.name else list_blocks())
    return EXIT_OK


def list_blocks() -> str:
    """Every registered block type, by library module, with its one-line description."""
    from .registry import block_types
    types = block_types()
    groups: dict[str, list] = {}
    for name, cls in types.items():
        groups.setdefault(cls.__module__, []).append((name, cls.description()))
    width = max((len(n) for n in types), default=0)
    lines = []
    for module in sorted(groups):
        lines.append(module)
        lines += [f"  {name:<{width}}  {text}" for name, text in groups[module]]
    lines.append(f"{len(types)} block types; 'blocksim blocks NAME' describes one.")
    return "\n".join(lines)


def describe_block(name: str) -> str:
    """One block type's parameters (with units), ports and documentation."""
    import inspect

    from .registry import get_block_type
    cls = get_block_type(name)
    try:
        from .present import catalog   # the block catalogue, where present, says it best
        text = catalog.describe(name)
        if isinstance(text, str):
            return text
    except (ImportError, AttributeError):
        pass
    lines = [f"{name} ({cls.__module__}): {cls.description()}", "parameters:"]
    lines += [f"  {p.describe()}" for p in cls.parameter_specs().values()] or ["  (none)"]
    try:
        block = cls()
    except BlocksimError:
        lines.append("ports: depend on the required parameters")
    else:
        for what, ports in (("inputs", block.input_ports), ("outputs", block.output_ports)):
            lines.append(f"{what} (with the default parameters):")
            lines += [f"  {p.name}" + (f" [{p.unit}]" if p.unit else "")
                      + (f" — {p.doc}" if p.doc else "") for p in ports] or ["  (none)"]
    rest = inspect.cleandoc(cls.__doc__ or "").partition("\n")[2].strip()
    if rest:
        lines += ["", rest]
    return "\n".join(lines)


def cmd_plot(args):
    import matplotlib.pyplot as plt

    from .present.plotting import plot_result
    from .run.result import Result
    if os.path.isdir(args.results):         # a study's folder (blocksim sweep --out DIR)
        from .present.study_plot import plot_study
        out = check_output(args.output or os.path.join(args.results, "study.png"),
                           image_formats(), "-o")
        print(f"plotted {plot_study(args.results, out)}")
        return EXIT_OK
    out = check_output(args.output or os.path.splitext(args.results)[0] + ".png",
                       image_formats(), "-o")
    result = Result.load(args.results)
    signals = [s.strip() for s in args.signals.split(",") if s.strip()] if args.signals else None
    plt.close(plot_result(result, signals=signals, preset=args.preset, path=out))
    print(f"plotted {out}")
    return EXIT_OK


def cmd_draw(args):
    import matplotlib.pyplot as plt

    from .present.drawing import draw
    # by default in the working folder, named after the diagram file
    out = check_output(args.output or os.path.splitext(os.path.basename(args.file))[0] + ".svg",
                       image_formats(), "-o")
    diagram = _load(args)
    plt.close(draw(diagram, path=out, depth=args.depth))
    print(f"drew {out}")
    return EXIT_OK



# ---- linearize -------------------------------------------------------------------------
def _add_linearize(sub, common, overrides):
    lin = sub.add_parser("linearize", parents=[common], help="linear model at an operating point",
                         description="Linearise a diagram file: poles, DC gain, transfer "
                                     "function and margins (see docs/linearize.md).")
    lin.add_argument("file", help="diagram file (.yaml)")
    lin.add_argument("--input", dest="inputs", action="append", default=[], metavar="SIG",
                     help="a signal where a perturbation is added (block.port, block.port[i]); "
                          "repeatable")
    lin.add_argument("--output", dest="outputs", action="append", default=[], metavar="SIG",
                     help="a signal measured; repeatable")
    lin.add_argument("--open-loop", dest="open_loops", action="append", default=[],
                     metavar="SIG", help="cut the loop open at this signal; alone: the loop "
                     "transfer L there (with --margins, the loop's margins); repeatable")
    lin.add_argument("--at", metavar="steady|T", help="operating point: 'steady' (solve the "
                     "steady state) or a time T in s of a run (default: the initial state)")
    lin.add_argument("--pade", type=int, metavar="N", help="replace transport delays by an "
                     "order-N Padé approximation")
    lin.add_argument("--sample-time", type=float, metavar="TS",
                     help="a discrete-time model at sample time TS, s")
    lin.add_argument("--json", action="store_true", help="print A, B, C, D, names and poles "
                     "as JSON")
    lin.add_argument("--bode", metavar="PNG", help="save a Bode plot to this file")
    lin.add_argument("--margins", action="store_true", help="gain and phase margins (SISO)")
    overrides(lin)
    lin.set_defaults(func=cmd_linearize)


def _operating_point(text):
    if text is None or text == "steady":
        return text
    try:
        return float(text)
    except ValueError:
        raise BlocksimError(f"--at must be 'steady' or a time in s, got {text!r}") from None


def cmd_linearize(args):
    import json
    import warnings

    from .linear import linearize
    from .linear.text import describe

    from .errors import LinearizationError

    loop = args.open_loops and not args.inputs and not args.outputs
    if not loop and not (args.inputs and args.outputs):
        print("blocksim linearize: error: give --input and --output, or --open-loop SIG "
              "alone for the loop transfer at SIG", file=sys.stderr)
        return EXIT_USAGE
    if loop and len(args.open_loops) > 1:
        print("blocksim linearize: error: the loop transfer is taken at one signal: give one "
              "--open-loop (or --input and --output with it)", file=sys.stderr)
        return EXIT_USAGE
    if args.bode:
        check_output(args.bode, image_formats(), "--bode")
    model = _load(args).compile()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            if loop:
                from .linear import loop_transfer
                lin = loop_transfer(model, args.open_loops[0], at=_operating_point(args.at),
                                    pade=args.pade, sample_time=args.sample_time)
            else:
                lin = linearize(model, args.inputs, args.outputs, at=_operating_point(args.at),
                                pade=args.pade, sample_time=args.sample_time,
                                open_loops=args.open_loops)
        except LinearizationError as exc:
            raise LinearizationError(str(exc).removeprefix("linearize: ")) from exc
    for w in caught:
        message = str(w.message).removeprefix("linearize: ")
        print(f"blocksim linearize: warning: {message}", file=sys.stderr)
    if args.margins and not lin.is_siso:
        raise BlocksimError("--margins needs one --input and one --output")
    if args.json:
        data = {k: v for k, v in lin.to_dict().items()
                if k in ("A", "B", "C", "D", "states", "inputs", "outputs", "poles")}
        if args.margins:
            gm, pm, w_gm, w_pm = lin.margins()
            data["margins"] = {"gain_margin": _finite(gm), "phase_margin_deg": _finite(pm),
                               "phase_crossover_rad_s": _finite(w_gm),
                               "gain_crossover_rad_s": _finite(w_pm)}
        print(json.dumps(data))
    else:
        print(describe(lin, margins=args.margins))
    if args.bode:
        import matplotlib.pyplot as plt
        plt.close(lin.bode(path=args.bode))
        print(f"wrote the Bode plot of {', '.join(lin.outputs)} from {', '.join(lin.inputs)} "
              f"to {args.bode}", file=sys.stderr if args.json else sys.stdout)
    return EXIT_OK


def _finite(value):
    """JSON has no inf or nan: None stands for 'no crossover'."""
    return float(value) if np.isfinite(value) else None


if __name__ == "__main__":
    sys.exit(main())
