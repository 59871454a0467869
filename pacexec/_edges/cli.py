"""The command line: ``python -m pacexec SCENARIO`` and its subcommands.

Exit status: 0 on success, 2 on a user's mistake (a bad file or value: one line on stderr that
names the field, no traceback), 1 otherwise (a mission that ended in a fault: the summary, and
one line on stderr with its cause; an output, such as ``--trace /dev/full``, that could not be
written: one line on stderr, the summary still printed; or a bug: a traceback), 130 when
interrupted with Ctrl-C (after stopping the robot and printing what was done so far).

Subcommands are looked up in :data:`SUBCOMMANDS` by the first argument; anything else is a
scenario to run. A new subcommand (``sweep``) is one more entry there.
"""

from __future__ import annotations

import argparse
import json
import logging
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Sequence
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any, NoReturn, TextIO

from .._errors import DataSetError, ScenarioError
from .._executive import CONSISTENCY_NAMES, STRATEGY_NAMES

__all__ = ["SUBCOMMANDS", "main"]

from .run_summary import human, table, tidy, versus_numbers, versus_sequential

PROG = "pacexec"

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


class UsageError(Exception):
    """A mistake of the user's: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a mistake raises UsageError (one line) instead of printing the usage."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{message} (see {self.prog} --help)")


# -- run ----------------------------------------------------------------------------------

_RUN_DESCRIPTION = """\
Run one simulated mission of SCENARIO (a YAML file, see `pacexec schema`) and print a summary.

other commands:
  pacexec help [COMMAND]      this help, or a command's
  pacexec schema              print the JSON Schema of scenario files
  pacexec optimal SCENARIO    the optimal plan's expected cost with zero planning time (JSON)
  pacexec learn --out FILE [SCENARIO ...]   learn the predictor's data set (maps: world2d:)
  pacexec sweep SCENARIO --samples N   every strategy over sampled worlds per p (Fig. 12)
"""


def _run_parser() -> _Parser:
    parser = _Parser(
        prog=PROG,
        description=_RUN_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {_version()}")
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario file (YAML)")
    parser.add_argument(
        "--strategy",
        choices=[*STRATEGY_NAMES, "all"],
        help="scheduling strategy, or all of them in turn (default: the scenario's)",
    )
    parser.add_argument(
        "--clock", choices=["virtual", "wall"], help="virtual or wall time (default: scenario's)"
    )
    parser.add_argument("--seed", type=int, help="seed of the random numbers (default: scenario's)")
    parser.add_argument(
        "--true-width",
        type=float,
        metavar="W",
        help="true gate width [m] (default: the scenario's, or sampled from the prior)",
    )
    parser.add_argument(
        "--robot",
        choices=["ideal", "irsim"],
        default=None,
        help="on a map: the ideal robot, or IR-SIM's differential drive (needs pacexec[sim]) "
        "(default: the scenario's)",
    )
    parser.add_argument(
        "--consistency",
        choices=CONSISTENCY_NAMES,
        default=None,
        help="where the robot heads while it plans, in the strategies that head by the FSS "
        "(parallel, oracle, the hiding family) (default: the scenario's, else each "
        "strategy's own: expected-gain for the hiding family, strict for the others)",
    )
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--trace", metavar="FILE", help="write the trace (JSON lines) to FILE")
    parser.add_argument(
        "--plot",
        metavar="FILE",
        help="draw the Fig. 11 time-distance chart, or on a map the missions on it (needs "
        "pacexec[plot])",
    )
    parser.add_argument(
        "--animate",
        metavar="FILE.gif",
        help="on a world2d: map, play the missions as an animated GIF, a frame per report "
        "(needs pacexec[plot])",
    )
    parser.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        help="stream each decision to stderr as it happens, one line an event",
    )
    return parser


def _version() -> str:
    try:
        return version("pacexec")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "(not installed)"


def _run(argv: Sequence[str], out: TextIO) -> int:
    args = _run_parser().parse_args(argv)
    # Everything a user can get wrong is checked before the first mission starts.
    from .._executive import STRATEGIES, MissionResult  # noqa: PLC0415
    from .mission import Mission  # noqa: PLC0415
    from .scenario import load_scenario  # noqa: PLC0415

    scenario = load_scenario(args.scenario)
    scenario = scenario.with_overrides(
        seed=args.seed, true_width=args.true_width, consistency=args.consistency
    )
    names = list(STRATEGIES) if args.strategy == "all" else [args.strategy or scenario.strategy]
    clock = args.clock or scenario.clock
    for option, wanted in (("--plot", args.plot), ("--animate", args.animate)):
        if not wanted:
            continue
        from .plot import require_pyplot  # noqa: PLC0415

        try:
            require_pyplot()
        except ImportError as exc:
            raise UsageError(f"{option}: {exc}") from None
    if args.animate and scenario.map_world is None:
        raise UsageError(
            f"--animate: plays a mission on a world2d: map; {args.scenario} is a corridor "
            "(--plot draws its time-distance chart)"
        )
    asked = "--robot irsim" if args.robot is not None else f"{args.scenario}: robot: irsim"
    if args.robot is None:
        args.robot = scenario.robot  # validated: irsim only on a map
    if args.robot == "irsim":
        from .._robot.irsim_body import irsim_available  # noqa: PLC0415

        if scenario.world2d is None:
            raise UsageError("--robot irsim: IR-SIM's robot drives a map (world2d:) only")
        if not irsim_available():
            raise UsageError(f"{asked}: IR-SIM is not installed; pip install 'pacexec[sim]'")
    _check_outputs(args, scenario)
    sink = _open_trace(args.trace)
    failed = False  # an output that could not be written: exit status 1

    from .._clock import run  # noqa: PLC0415
    from .eventlog import LoggingSink, Tee  # noqa: PLC0415
    from .trace import Trace  # noqa: PLC0415

    log = _verbose_logger() if args.verbose else None
    results: list[MissionResult[Any]] = []  # the world's points: floats, or pairs on a map
    faults: dict[str, str] = {}  # strategy -> what its injected faults cost (the summary's line)
    interrupted = False
    try:
        for name in names:
            sinks: list[Any] = [] if sink is None else [Trace(sink, strategy=name)]
            if log is not None:
                sinks.append(LoggingSink(log, strategy=name))
            events = Tee(*sinks) if len(sinks) > 1 else sinks[0] if sinks else None
            mission = Mission(scenario, strategy=name, trace=events, robot=args.robot)
            try:
                results.append(run(mission.run(), clock=clock))
            except KeyboardInterrupt:
                results.append(mission.partial())
                interrupted = True
                break
            if len(names) == 1:
                faults.update(_fault_line(mission, results[-1]))
    finally:
        if sink is not None:
            sink.close()
            if sink.error is not None:
                failed = True
                print(f"{PROG}: --trace: {_failed_write(args.trace, sink.error)}", file=sys.stderr)
            else:
                _wrote("the trace", args.trace, f"{sink.lines} events")
        if log is not None:
            log.handlers.clear()
    if interrupted:  # the summary so far; the last line on stderr says why it ends here
        _report(results, args, scenario, out)
        print(f"{PROG}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    _report(results, args, scenario, out, faults)
    failed = _draw(results, args, scenario) or failed
    for r in results:
        if r.outcome != "normal":  # the summary has it too; stderr says it in one line
            print(f"{PROG}: {r.strategy} mission: {r.outcome}: {r.cause}", file=sys.stderr)
    normal = all(r.outcome == "normal" for r in results)
    return EXIT_OK if normal and not failed else EXIT_FAILURE


def _draw(results: list[Any], args: argparse.Namespace, scenario: Any) -> bool:
    """Write ``--plot``'s chart and ``--animate``'s GIF; True when one could not be written."""
    if not (args.plot or args.animate):
        return False
    from .plot import plot_missions  # noqa: PLC0415
    from .plot_map import cycle_zero_c_new, plot_map_missions  # noqa: PLC0415

    on_map = scenario.map_world
    p = scenario.world.p_passable if on_map is None else None
    title = f"{Path(args.scenario).name}" + (f" (p_passable {p:g})" if p is not None else "")
    missions = f"{len(results)} mission{'s' if len(results) != 1 else ''}"
    c_new = None if on_map is None else cycle_zero_c_new(scenario)
    failed = False
    if args.plot:
        try:
            chart = (
                plot_missions(results, scenario.world, args.plot, title=title)
                if on_map is None
                else plot_map_missions(results, on_map, args.plot, title=title, c_new=c_new)
            )
        except OSError as exc:
            failed = True
            print(f"{PROG}: --plot: {_failed_write(args.plot, exc)}", file=sys.stderr)
        else:
            _wrote("the chart", chart, missions)
    if args.animate and on_map is not None:
        from .animate_map import animate_map_missions  # noqa: PLC0415

        try:
            gif = animate_map_missions(results, on_map, args.animate, title=title, c_new=c_new)
        except OSError as exc:
            failed = True
            print(f"{PROG}: --animate: {_failed_write(args.animate, exc)}", file=sys.stderr)
        else:
            _wrote("the animation", gif, missions)
    return failed


def _check_outputs(args: argparse.Namespace, scenario: Any) -> None:
    """Every output path and format, before the first mission (a mistake: exit 2)."""
    from .outputs import PLOT_FORMATS, check_output  # noqa: PLC0415

    inputs = {"the scenario": args.scenario, "planner.data": scenario.planner.data}
    if args.trace:
        check_output("--trace", args.trace, inputs=inputs)
    inputs["the --trace file"] = args.trace
    if args.plot:
        check_output("--plot", args.plot, inputs=inputs, formats=PLOT_FORMATS)
        inputs["the --plot file"] = args.plot
    if args.animate:
        check_output("--animate", args.animate, inputs=inputs, formats=("gif",))


def _failed_write(path: str, exc: OSError) -> str:
    return f"cannot write {path}: {exc.strerror or exc}; the mission ran (its summary is printed)"


def _verbose_logger() -> logging.Logger:
    """``-v``: the executive's events as lines on stderr, through stdlib logging."""
    logger = logging.getLogger(f"{PROG}.cli")
    logger.handlers.clear()
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    logger.propagate = False
    return logger


def _wrote(what: str, path: str | Path, detail: str) -> None:
    """Say on stderr what a run wrote (stdout stays the summary, or its JSON)."""
    print(f"{PROG}: wrote {what} to {path} ({detail})", file=sys.stderr)


def _open_trace(path: str | None) -> Any:
    if path is None:
        return None
    from .trace import FileSink  # noqa: PLC0415

    try:
        return FileSink(path)
    except OSError as exc:
        raise UsageError(f"--trace: cannot write {path}: {exc.strerror}") from None


def _fault_line(mission: Any, result: Any) -> dict[str, str]:
    from .fault_cost import describe_faults, fault_cost  # noqa: PLC0415

    cost = fault_cost(mission, result)
    return {} if cost is None else {result.strategy: describe_faults(cost)}


def _report(
    results: Sequence[Any],
    args: argparse.Namespace,
    scenario: Any,
    out: TextIO,
    faults: dict[str, str] | None = None,
) -> None:
    if args.json:
        summaries = [{"scenario": args.scenario, **r.summary()} for r in results]
        if len(results) == 1 and args.strategy != "all":
            # What the text summary says beyond the result, under keys of their own.
            if results[0].strategy in (faults or {}):
                summaries[0]["faults"] = (faults or {})[results[0].strategy]
            versus = versus_numbers(results[0], scenario, args.robot)
            if versus is not None:
                summaries[0]["versus_sequential"] = versus
        document: Any = summaries if args.strategy == "all" else summaries[0]
        print(json.dumps(tidy(document), indent=2), file=out)
        return
    if len(results) == 1 and args.strategy != "all":
        print(human(results[0], args.scenario, scenario, faults or {}), file=out)
        line = versus_sequential(results[0], scenario, args.robot)
        if line:
            print(line, file=out)
    else:
        print(table(results, args.scenario, scenario), file=out)


# -- subcommands ----------------------------------------------------------------------------


def _help(argv: Sequence[str], out: TextIO) -> int:
    """``pacexec help [COMMAND]``: the run's help (listing the commands), or COMMAND's."""
    if len(argv) > 1 or (argv and argv[0] not in SUBCOMMANDS):
        raise UsageError(f"help: expected one of {', '.join(SUBCOMMANDS)}, got {' '.join(argv)}")
    if argv and argv[0] not in ("run", "help"):
        return SUBCOMMANDS[argv[0]](["--help"], out)
    print(_run_parser().format_help(), end="", file=out)
    return EXIT_OK


def _schema(argv: Sequence[str], out: TextIO) -> int:
    _Parser(
        prog=f"{PROG} schema", description="Print the JSON Schema of scenario files."
    ).parse_args(argv)
    from .scenario import scenario_schema  # noqa: PLC0415

    print(json.dumps(scenario_schema(), indent=2, sort_keys=True), file=out)
    return EXIT_OK


def _optimal(argv: Sequence[str], out: TextIO) -> int:
    parser = _Parser(
        prog=f"{PROG} optimal",
        description="The expected cost of the optimal plan with zero planning time (dynamic "
        "programming over position x belief), as JSON: the limit no scheduler can beat.",
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario file (YAML)")
    args = parser.parse_args(argv)
    from .scenario import load_scenario  # noqa: PLC0415

    scenario = load_scenario(args.scenario)
    from .optimal_summary import check_scenario_optimal, scenario_optimal_summary  # noqa: PLC0415

    check_scenario_optimal(scenario, source=args.scenario)
    print(json.dumps(scenario_optimal_summary(scenario), indent=2), file=out)
    return EXIT_OK


def _learn(argv: Sequence[str], out: TextIO) -> int:
    parser = _Parser(
        prog=f"{PROG} learn",
        description="Learn the improvement predictor's data set (docs/model.md §4) by solving "
        "planning problems, and save it to FILE: over a grid of corridor scenarios, or, given "
        "world2d: SCENARIOs, over a seeded family of variations of their maps (§11).",
    )
    parser.add_argument("--out", metavar="FILE", required=True, help="where to write the data set")
    parser.add_argument(
        "scenarios",
        metavar="SCENARIO",
        nargs="*",
        help="world2d: scenarios whose maps the family varies (none: the corridor's grid)",
    )
    parser.add_argument("--quick", action="store_true", help="a small grid (for trying it out)")
    parser.add_argument("--maps", type=int, metavar="N", help="maps to draw (with SCENARIOs)")
    parser.add_argument("--seed", type=int, metavar="S", help="the maps' seed (with SCENARIOs)")
    parser.add_argument(
        "--workers", type=int, metavar="N", help="processes to use (default: every core)"
    )
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: must be at least 1, got {args.workers}")
    for option in ("maps", "seed"):
        if getattr(args, option) is not None and not args.scenarios:
            raise UsageError(f"--{option}: only with world2d: SCENARIO files (maps to learn on)")
    if args.maps is not None and args.maps < 1:
        raise UsageError(f"--maps: must be at least 1, got {args.maps}")
    from .._planning.predictor import shipped_dataset_path  # noqa: PLC0415
    from .outputs import check_output  # noqa: PLC0415

    # Before the work (a full run takes long): a folder, a missing folder, a read-only place;
    # and a data set's name (.npz), so that a typo cannot replace a scenario or anything else.
    inputs = {"the shipped data set": shipped_dataset_path()}
    inputs.update({f"the scenario {path}": Path(path) for path in args.scenarios})
    check_output("--out", args.out, inputs=inputs, formats=("npz",))
    family = None
    if args.scenarios:
        from .learn_maps import map_family  # noqa: PLC0415

        family = map_family(args.scenarios, maps=args.maps, seed=args.seed, quick=args.quick)
    from .._planning.learning.learn import learn_main  # noqa: PLC0415

    return learn_main(Path(args.out), quick=args.quick, workers=args.workers, family=family)


def _sweep(argv: Sequence[str], out: TextIO) -> int:
    from .sweep import SWEEP_DESCRIPTION, add_sweep_arguments, sweep_command  # noqa: PLC0415

    parser = _Parser(
        prog=f"{PROG} sweep",
        description=SWEEP_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_sweep_arguments(parser)
    return sweep_command(parser.parse_args(argv), out)


SUBCOMMANDS: dict[str, Callable[[Sequence[str], TextIO], int]] = {
    "run": _run,
    "help": _help,
    "schema": _schema,
    "optimal": _optimal,
    "learn": _learn,
    "sweep": _sweep,
}
"""Subcommand name -> handler(argv after the name, stdout) -> exit status."""


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default: ``sys.argv[1:]``); return the exit status."""
    args = list(sys.argv[1:] if argv is None else argv)
    out = sys.stdout
    # A strict encoding (PYTHONIOENCODING=ascii, a C locale) must not turn a non-ASCII file
    # name into a traceback after the mission ran: what cannot be encoded is escaped.
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            reconfigure(errors="backslashreplace")
    handler = SUBCOMMANDS.get(args[0]) if args else None
    sigint = signal.getsignal(signal.SIGINT)
    try:
        return _dispatch(handler, args, out)
    finally:
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, sigint)  # an interrupt ignored it (see _dispatch)


def _dispatch(
    handler: Callable[[Sequence[str], TextIO], int] | None, args: list[str], out: TextIO
) -> int:
    try:
        if handler is not None:
            return handler(args[1:], out)
        return _run(args, out)
    except SystemExit as exc:  # --help and --version exit through argparse
        return exc.code if isinstance(exc.code, int) else EXIT_OK
    except (UsageError, ScenarioError, DataSetError) as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        # Stopping is under way: a second Ctrl-C (a terminal sends one per key press) must not
        # cut short what is said and turn exit status 130 into a traceback or a death by signal.
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        print(f"{PROG}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # `pacexec ... | head`
        return EXIT_FAILURE
    except Exception:
        traceback.print_exc()
        print(f"{PROG}: internal error (the traceback above)", file=sys.stderr)
        return EXIT_FAILURE
