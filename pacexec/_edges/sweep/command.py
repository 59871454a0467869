"""``pacexec sweep``: its options, and the command that checks them, runs and prints."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TextIO

from ..._errors import ScenarioError
from ..plot import require_matplotlib
from ..scenario import load_scenario
from .figure import plot_saving
from .run import run_sweep
from .runners import dask_runner, process_pool_runner
from .spec import DEFAULT_P, STRATEGY_NAMES, SweepSpec, parse_p_range
from .store import ResultStore
from .tables import format_table, write_csv

__all__ = ["SWEEP_DESCRIPTION", "add_sweep_arguments", "sweep_command"]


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
        "--strategies",
        nargs="+",
        choices=STRATEGY_NAMES,
        default=list(STRATEGY_NAMES),
        metavar="NAME",
        help=f"strategies to run (default: {' '.join(STRATEGY_NAMES)})",
    )


def _writable(option: str, value: str | None) -> Path | None:
    if value is None:
        return None
    path = Path(value)
    if not path.parent.is_dir():
        raise ScenarioError(option, f"no such folder: {path.parent}")
    if path.is_dir():
        raise ScenarioError(option, f"{path} is a folder, expected a file")
    return path


def sweep_command(args: argparse.Namespace, out: TextIO) -> int:
    """Run ``pacexec sweep`` from parsed arguments; mistakes raise ScenarioError (exit 2)."""
    # Everything a user can get wrong is checked before the first task runs.
    scenario = load_scenario(args.scenario)
    spec = SweepSpec(
        scenario=scenario,
        p_values=parse_p_range(args.p),
        samples=args.samples,
        seed=args.seed,
        strategies=tuple(args.strategies),
    )
    if args.workers is not None and args.scheduler is not None:
        raise ScenarioError("--workers", "applies to the local pool; not with --scheduler")
    runner = (
        dask_runner(args.scheduler)
        if args.scheduler is not None
        else process_pool_runner(args.workers)
    )
    csv_path = _writable("--csv", args.csv)
    plot_path = _writable("--plot", args.plot)
    if plot_path is not None:
        try:
            require_matplotlib()
        except ImportError as exc:
            raise ScenarioError("--plot", str(exc)) from None
    folder = Path(args.out) if args.out is not None else None
    if folder is not None:
        ResultStore(folder, spec)  # refuses a folder of another sweep now, not after the run
    try:
        done = run_sweep(spec, out=folder, runner=runner)
    except KeyboardInterrupt:
        hint = " (finished tasks are kept: run the same command to resume)" if folder else ""
        print(f"pacexec sweep: interrupted{hint}", file=sys.stderr)
        raise
    strategies = list(spec.strategies)
    # The files first: a reader that closes the pipe early (`| head`) must not cost them.
    if csv_path is not None:
        write_csv(done.points, strategies, csv_path)
    if plot_path is not None:
        plot_saving(
            done.points,
            plot_path,
            title=f"{Path(args.scenario).name}: N = {spec.samples} worlds per p, seed {spec.seed}",
        )
    print(
        f"{args.scenario}: {len(spec.p_values)} p values x {spec.samples} worlds, seed "
        f"{spec.seed}, {len(spec.tasks())} tasks ({done.ran} run, {done.resumed} resumed)",
        file=out,
    )
    print(format_table(done.points, strategies), file=out)
    return 1 if any(pt.faults for pt in done.points) else 0
