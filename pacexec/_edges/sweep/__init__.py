"""Sweeps over the initial p_passable: every strategy, N sampled worlds, common random numbers.

``python -m pacexec sweep SCENARIO --p 0.05:0.95:0.05 --samples N`` reproduces the paper's
Fig. 12 (the time saved by the parallel method over the sequential one against p) and measures
every strategy against the optimal reference (docs/model.md, section 6).

A sweep is a grid of tasks ``(p, sample)``. One task runs every strategy on the same world, on
the virtual clock, whatever clock the scenario names. The true gate width and the measurement
noise come from generators seeded by ``(seed, sample)`` alone (common random numbers):

- every mission of the task gets the same mission seed (the first word of
  ``SeedSequence(seed, spawn_key=(sample,))``) and no true width, so it samples the width from
  the prior itself (:meth:`~pacexec.Scenario.random_streams`): ``mu0(p) + sigma0 * u`` with the
  same standard normal ``u`` for every p and every strategy;
- its ``SimulatedRobot`` draws observation noise from the seed's other stream: the i-th
  observation of every strategy uses the i-th standard normal of that generator, scaled by its
  own ``s(x)``.

That makes the paired differences (the time saved by ``parallel`` over ``sequential``) far less
noisy than the means. The scenario's own ``seed``, ``true_width``, ``clock`` and p are not used.

The reference at each p is the optimal plan's expected cost with zero planning time
(:func:`~pacexec.optimal_plan`), an expectation over the prior. A strategy's ratio to it is its
mean over the sampled worlds stratified by the gate's true passability (the strata's
probabilities are exactly p and 1 - p; most of a mission time's spread is gate versus detour),
divided by the reference: unbiased at every sample size, ``n/a`` when no sampled world fell in
a stratum, and its 95 % interval several times narrower than the plain mean's
(:meth:`MeanCI.stratified`). The table warns of a ratio below 1 beyond its interval.
The Gaussian prior allows a width ``<= 0`` (at p = 0.05 about 3 % of the worlds); such a gate
is simply impassable, and the worlds are kept so that the sample follows the prior that the
optimal reference integrates over (a sampled width is not validated as a given one would be).

Tasks are independent and deterministic, so they can run anywhere: in this process, on a local
process pool (the default, every core) or on a Dask distributed cluster (``--scheduler``). The
aggregate is computed from results sorted by ``(p, sample)``, so it is the same bit for bit
wherever and in whatever order they ran. With ``--out DIR`` each finished task is appended to
``DIR/results.jsonl`` as one whole line (flushed at once); a sweep started again with the same
folder skips the tasks found there (resume), and refuses a folder that holds a sweep of other
parameters (``DIR/sweep.json``: a digest of the scenario but its p, of the contents of its
``planner.data``, of the seed, the strategies, pacexec's version and its code; every line
carries it too, so a folder without ``sweep.json`` cannot adopt another sweep's rows). A last
line torn by a crash is dropped and its task run again; a line that is not a record refuses the
folder in one line (:mod:`.store`). More samples or other p values reuse what is there; a
changed planner (any file of the package) or data set is another sweep.

Modules, in the order a sweep uses them:

- :mod:`.spec` - the p values, the tasks and the fingerprint (:class:`SweepSpec`);
- :mod:`.tasks` - one task's world and missions (:func:`run_task`);
- :mod:`.results` - what a task yields (:class:`TaskResult`) and its line in the store;
- :mod:`.runners` - where tasks run: inline, a process pool, Dask;
- :mod:`.store` - ``results.jsonl`` and ``sweep.json`` (:class:`ResultStore`);
- :mod:`.progress` - the progress bar;
- :mod:`.run` - :func:`run_sweep`, the above together;
- :mod:`.confidence` - means and their 95 % intervals (:class:`MeanCI`);
- :mod:`.aggregation` - the per-p figures (:class:`SweepPoint`);
- :mod:`.tables` and :mod:`.figure` - the text tables, the CSV file and Fig. 12;
- :mod:`.command` - ``pacexec sweep``.
"""

from __future__ import annotations

from .aggregation import SweepPoint as SweepPoint
from .aggregation import aggregate as aggregate
from .aggregation import optimal_costs as optimal_costs
from .command import SWEEP_DESCRIPTION as SWEEP_DESCRIPTION
from .command import add_sweep_arguments as add_sweep_arguments
from .command import sweep_command as sweep_command
from .confidence import MeanCI as MeanCI
from .figure import plot_saving as plot_saving
from .progress import Progress as Progress
from .results import MissionRow as MissionRow
from .results import TaskResult as TaskResult
from .run import SweepRun as SweepRun
from .run import run_sweep as run_sweep
from .runners import TaskRunner as TaskRunner
from .runners import available_cores as available_cores
from .runners import dask_runner as dask_runner
from .runners import process_pool_runner as process_pool_runner
from .runners import run_inline as run_inline
from .spec import DEFAULT_P as DEFAULT_P
from .spec import PAPER_STRATEGIES as PAPER_STRATEGIES
from .spec import STRATEGY_NAMES as STRATEGY_NAMES
from .spec import SweepSpec as SweepSpec
from .spec import SweepTask as SweepTask
from .spec import parse_p_range as parse_p_range
from .store import ResultStore as ResultStore
from .tables import format_table as format_table
from .tables import write_csv as write_csv
from .tasks import run_task as run_task
from .tasks import task_world as task_world

__all__ = [
    "DEFAULT_P",
    "PAPER_STRATEGIES",
    "STRATEGY_NAMES",
    "SWEEP_DESCRIPTION",
    "MeanCI",
    "MissionRow",
    "Progress",
    "ResultStore",
    "SweepPoint",
    "SweepRun",
    "SweepSpec",
    "SweepTask",
    "TaskResult",
    "TaskRunner",
    "add_sweep_arguments",
    "aggregate",
    "available_cores",
    "dask_runner",
    "format_table",
    "optimal_costs",
    "parse_p_range",
    "plot_saving",
    "process_pool_runner",
    "run_inline",
    "run_sweep",
    "run_task",
    "sweep_command",
    "task_world",
    "write_csv",
]
