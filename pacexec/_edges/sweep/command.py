"""``pacexec sweep``: its options, and the command that checks them, runs and prints."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from ..._errors import ScenarioError
from ..._executive import CONSISTENCY_NAMES
from ..optimal_summary import check_scenario_optimal
from ..outputs import PLOT_FORMATS, check_output
from ..plot import require_matplotlib
from ..scenario import Scenario, load_scenario
from .figure import plot_saving
from .run import run_sweep
from .runners import dask_runner, process_pool_runner
from .spec import DEFAULT_P, STRATEGY_NAMES, SweepSpec, parse_p_range
from .store import ResultStore, StoreWriteError
from .tables import format_table, write_csv

__all__ = ["SWEEP_DEFAULT", "SWEEP_DESCRIPTION", "add_sweep_arguments", "sweep_command"]

#: The strategies ``pacexec sweep`` runs by default: every built-in one but ``oracle``, whose
#: missions plan to exhaustion before they move and so take most of a sweep's time; it runs
#: when named.
SWEEP_DEFAULT: tuple[str, ...] = tuple(s for s in STRATEGY_NAMES if s != "oracle")


SWEEP_DESCRIPTION = """\
Run every strategy on N sampled worlds at each initial p_passable (common random numbers: the
same true widths and measurement noise for every strategy) and print, per p, the mean mission
time of each strategy with its 95% confidence interval, the time saved by parallel over
sequential (paired) and each strategy's ratio to the optimal reference. Missions run on the
virtual clock; tasks run on a local process pool (every core) or on a Dask cluster. With --out
the finished tasks are kept on disk and the same command resumes an interrupted sweep.
"""


def add_sweep_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``pacexec sweep``."""
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario file (YAML)")
    parser.add_argument(
        "--p",
        default=DEFAULT_P,
        metavar="RANGE",
        help=f"start:stop:step (stop included) or a comma-separated list (default {DEFAULT_P})",
    )
    parser.add_argument(
        "--samples", type=int, required=True, metavar="N", help="worlds sampled at each p"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the sampled worlds")
    parser.add_argument(
        "--out", metavar="DIR", help="keep finished tasks in DIR; the same command resumes"
    )
    parser.add_argument(
        "--workers", type=int, metavar="N", help="local processes (default: every core)"
    )
    parser.add_argument(
        "--scheduler", metavar="ADDRESS", help="run on a Dask distributed scheduler instead"
    )
    parser.add_argument("--csv", metavar="FILE", help="write the per-p table as CSV")
    parser.add_argument(
        "--plot", metavar="FILE", help="draw Fig. 12 as a PNG (needs pacexec[plot])"
    )
    parser.add_argument(
        "--consistency",
        choices=CONSISTENCY_NAMES,
        default=None,
        help="the consistency criterion of the strategies that head by the FSS (default: "
        "the scenario's, else each strategy's own)",
    )
    parser.add_argument(
        "--strategies",
        nargs="+",
        choices=STRATEGY_NAMES,
        default=list(SWEEP_DEFAULT),
        metavar="NAME",
        help=f"strategies to run, of {' '.join(STRATEGY_NAMES)} (default: all but oracle, "
        "whose missions plan to exhaustion and take most of a sweep's time)",
    )


def sweep_command(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``pacexec sweep`` from parsed arguments; mistakes raise ScenarioError (exit 2)."""
    # Everything a user can get wrong is checked before the first task runs.
    scenario = load_scenario(args.scenario).with_overrides(consistency=args.consistency)
    spec = SweepSpec(
        scenario=scenario,
        p_values=parse_p_range(args.p),
        samples=args.samples,
        seed=args.seed,
        strategies=tuple(args.strategies),
    )
    check_scenario_optimal(
        scenario, source=args.scenario
    )  # the reference at every p, after the tasks
    if args.workers is not None and args.scheduler is not None:
        raise ScenarioError("--workers", "applies to the local pool; not with --scheduler")
    runner = (
        dask_runner(args.scheduler)
        if args.scheduler is not None
        else process_pool_runner(args.workers)
    )
    folder = Path(args.out) if args.out is not None else None
    csv_path, plot_path = _check_outputs(args, scenario, folder)
    if plot_path is not None:
        try:
            require_matplotlib()
        except ImportError as exc:
            raise ScenarioError("--plot", str(exc)) from None
    if folder is not None:
        ResultStore(folder, spec)  # refuses a folder of another sweep now, not after the run
    try:
        done = run_sweep(spec, out=folder, runner=runner)
    except KeyboardInterrupt:
        hint = " (finished tasks are kept: run the same command to resume)" if folder else ""
        print(f"pacexec sweep: interrupted{hint}", file=sys.stderr)
        raise
    except StoreWriteError as exc:  # a full disk: the store holds whole records; say so, exit 1
        print(
            f"pacexec sweep: {exc}; the store keeps {exc.kept} finished "
            f"task{'' if exc.kept == 1 else 's'}: make room and run the same command to resume",
            file=sys.stderr,
        )
        return 1
    strategies = list(spec.strategies)
    # The files first: a reader that closes the pipe early (`| head`) must not cost them.
    failed = False  # an output that could not be written (a full disk): exit status 1
    title = f"{Path(args.scenario).name}: N = {spec.samples} worlds per p, seed {spec.seed}"
    if scenario.consistency is not None:
        title += f", consistency {scenario.consistency}"

    def write_table(path: Path) -> None:
        write_csv(done.points, strategies, path)

    def draw(path: Path) -> None:
        plot_saving(done.points, path, title=title)

    writes: list[tuple[Path | None, Callable[[Path], None]]] = [
        (csv_path, write_table),
        (plot_path, draw),
    ]
    for path, write in writes:
        if path is None:
            continue
        try:
            write(path)
        except OSError as exc:  # a write error has no filename of its own: say the path
            failed = True
            print(f"pacexec sweep: cannot write {path}: {exc.strerror or exc}; the table is "
                  "printed", file=sys.stderr)  # fmt: skip
        else:
            what = "the table (CSV)" if path == csv_path else "the chart"
            print(f"pacexec sweep: wrote {what} to {path}", file=sys.stderr)
    if folder is not None:
        print(
            f"pacexec sweep: {folder / 'results.jsonl'} holds the {len(done.results)} finished "
            "tasks (the same command resumes)",
            file=sys.stderr,
        )
    print(
        f"{args.scenario}: {len(spec.p_values)} p values x {spec.samples} worlds, seed "
        f"{spec.seed}, {len(spec.tasks())} tasks ({done.ran} run, {done.resumed} resumed)",
        file=out,
    )
    print(format_table(done.points, strategies), file=out)
    return 1 if failed or any(pt.faults for pt in done.points) else 0


def _check_outputs(
    args: argparse.Namespace, scenario: Scenario, folder: Path | None
) -> tuple[Path | None, Path | None]:
    """The --csv and --plot paths, checked before the first task (a mistake: exit 2)."""
    inputs: dict[str, str | Path | None] = {
        "the scenario": args.scenario,
        "planner.data": scenario.planner.data,
        "the store's results": None if folder is None else folder / "results.jsonl",
        "the store's fingerprint": None if folder is None else folder / "sweep.json",
        "the store's optimal references": None if folder is None else folder / "optimal.json",
    }
    csv_path = None if args.csv is None else check_output("--csv", args.csv, inputs=inputs)
    inputs["the --csv file"] = csv_path
    plot_path = (
        None
        if args.plot is None
        else check_output("--plot", args.plot, inputs=inputs, formats=PLOT_FORMATS)
    )
    return csv_path, plot_path
