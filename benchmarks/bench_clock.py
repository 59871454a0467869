"""How fast the virtual clock runs timers, beside async-solipsism, looptime and asyncio's floor.

Run it as ``python benchmarks/bench_clock.py`` (``--help`` for the options). Two workloads:

- *sequential*: one task doing 100,000 ``asyncio.sleep(0.01)`` in a row; ends at 1000.0 s;
- *many tasks*: 1,000 tasks, each doing 100 sleeps of 1 to 20 ms drawn with
  ``numpy.random.default_rng(seed)``; ends at the largest per-task sum.

Each runs on pacexec's :class:`~pacexec._clock.VirtualEventLoop`, on ``async_solipsism``'s
``EventLoop`` and on a ``looptime`` loop (both with their defaults), and, as a floor, on
asyncio's default loop doing the same number of ``asyncio.sleep(0)``. An *event* is one sleep
completed; events per second are 100,000 over the real time of ``run_until_complete`` (the
loop made beforehand), best of ``--repeat`` runs, the loops taking turns so that noise on a
shared machine falls on all of them. looptime takes 15 to 30 real seconds for the sequential
workload on its defaults, so it runs once (``--looptime-repeat``; 0 leaves it out). Each run
is also timed in CPU seconds of the benchmark's thread (``time.thread_time``), which a shared
machine disturbs less than real time; both ratios are printed, the real-time one is the verdict.

Virtual loops must end at the exact final time; pacexec's is asserted to the nanosecond. The
script exits with status 1 if pacexec does not reach ``--target`` (2.5) times
async-solipsism's events per second (real time) on both workloads.
"""

from __future__ import annotations

import argparse
import asyncio
import gc
import importlib.metadata
import platform
import statistics
import sys
import time
from collections.abc import Callable, Coroutine, Sequence
from dataclasses import dataclass, field
from typing import Any

import async_solipsism
import looptime
import numpy as np

from pacexec._clock import VirtualEventLoop

EVENTS = 100_000


async def sequential(count: int = EVENTS, delay: float = 0.01) -> None:
    """One task, ``count`` sleeps of ``delay`` in a row."""
    for _ in range(count):
        await asyncio.sleep(delay)


async def many_tasks(delays: list[list[float]]) -> None:
    """One task per row of ``delays``, each sleeping through its row."""

    async def worker(row: list[float]) -> None:
        for delay in row:
            await asyncio.sleep(delay)

    await asyncio.gather(*(worker(row) for row in delays))


def draw_delays(seed: int, tasks: int = 1_000, sleeps: int = 100) -> list[list[float]]:
    """Whole milliseconds from 1 to 20, as seconds."""
    milliseconds = np.random.default_rng(seed).integers(1, 21, size=(tasks, sleeps))
    return (milliseconds / 1000).tolist()  # type: ignore[no-any-return]


@dataclass
class Workload:
    name: str
    make: Callable[[], Coroutine[Any, Any, None]]  # on a virtual loop
    floor: Callable[[], Coroutine[Any, Any, None]]  # the same shape with sleep(0)
    final: float  # the exact virtual time it must end at


@dataclass
class Contender:
    name: str
    new_loop: Callable[[], asyncio.AbstractEventLoop]
    repeat: int
    virtual: bool = True
    seconds: dict[str, list[float]] = field(default_factory=dict)
    cpu_seconds: dict[str, list[float]] = field(default_factory=dict)
    finals: dict[str, float] = field(default_factory=dict)

    def best(self, workload: str) -> float:
        return min(self.seconds[workload])

    def events_per_second(self, workload: str) -> float:
        return EVENTS / self.best(workload)

    def events_per_cpu_second(self, workload: str) -> float:
        return EVENTS / min(self.cpu_seconds[workload])


def workloads(seed: int) -> list[Workload]:
    delays = draw_delays(seed)
    longest_ms = max(round(sum(row) * 1000) for row in delays)
    shape = (len(delays), len(delays[0]))
    return [
        Workload(
            "sequential: 100,000 x sleep(0.01)",
            sequential,
            lambda: sequential(EVENTS, 0),
            1000.0,
        ),
        Workload(
            f"many tasks: 1,000 x 100 sleeps of 1-20 ms (seed {seed})",
            lambda: many_tasks(delays),
            lambda: many_tasks(np.zeros(shape).tolist()),
            longest_ms / 1000,
        ),
    ]


def time_one(contender: Contender, workload: Workload) -> None:
    loop = contender.new_loop()
    main = workload.make() if contender.virtual else workload.floor()
    gc.collect()
    began, began_cpu = time.perf_counter(), time.thread_time()
    loop.run_until_complete(main)
    elapsed, cpu = time.perf_counter() - began, time.thread_time() - began_cpu
    final = loop.time()
    loop.close()
    contender.seconds.setdefault(workload.name, []).append(elapsed)
    contender.cpu_seconds.setdefault(workload.name, []).append(cpu)
    if contender.virtual:
        contender.finals[workload.name] = final


def version(distribution: str) -> str:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return "?"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0])
    parser.add_argument("--repeat", type=int, default=7, help="runs per loop (best is kept)")
    parser.add_argument(
        "--looptime-repeat", type=int, default=1, help="runs for looptime (0: none)"
    )
    parser.add_argument("--seed", type=int, default=20240601, help="seed of the many-task delays")
    parser.add_argument("--target", type=float, default=2.5, help="pacexec / solipsism, at least")
    options = parser.parse_args(argv)

    contenders = [
        Contender("pacexec", VirtualEventLoop, options.repeat),
        Contender("async-solipsism", async_solipsism.EventLoop, options.repeat),
        Contender("looptime", lambda: looptime.new_event_loop(start=0.0), options.looptime_repeat),
        Contender("asyncio sleep(0)", asyncio.new_event_loop, options.repeat, virtual=False),
    ]
    contenders = [contender for contender in contenders if contender.repeat > 0]
    print(f"{sys.executable} {platform.python_version()} on {platform.machine()}")
    print(
        f"async-solipsism {version('async-solipsism')}, looptime {version('looptime')},"
        f" numpy {np.__version__}"
    )
    print(
        f"events = sleeps completed ({EVENTS:,} per workload); events/s = {EVENTS:,} / real"
        f" seconds of run_until_complete, best of {options.repeat} runs taken in turn"
        f" (looptime: {options.looptime_repeat}, it is slow)"
    )
    failures = []
    for workload in workloads(options.seed):
        for turn in range(options.repeat):
            for contender in contenders:
                if turn < contender.repeat:
                    time_one(contender, workload)
        print(f"\n{workload.name}; must end at t = {workload.final!r} s")
        print(
            f"  {'loop':<18}{'best s':>9}{'median s':>10}{'events/s':>12}  ratio"
            f"{'best CPU s':>12}  CPU ratio  final t"
        )
        pacexec_rate = contenders[0].events_per_second(workload.name)
        pacexec_cpu_rate = contenders[0].events_per_cpu_second(workload.name)
        for contender in contenders:
            runs = contender.seconds[workload.name]
            rate = contender.events_per_second(workload.name)
            cpu_rate = contender.events_per_cpu_second(workload.name)
            final = contender.finals.get(workload.name)
            if final is None:
                verdict = "(not virtual)"
            else:
                verdict = f"{final!r}" + (" exact" if final == workload.final else " INEXACT")
                if abs(final - workload.final) > 1e-6:
                    failures.append(f"{contender.name} ended at {final!r} on {workload.name}")
            print(
                f"  {contender.name:<18}{min(runs):>9.3f}{statistics.median(runs):>10.3f}"
                f"{rate:>12,.0f}  {pacexec_rate / rate:>5.2f}"
                f"{min(contender.cpu_seconds[workload.name]):>12.3f}"
                f"  {pacexec_cpu_rate / cpu_rate:>9.2f}  {verdict}"
            )
        assert contenders[0].finals[workload.name] == workload.final, "pacexec must be exact"
        ratio = pacexec_rate / contenders[1].events_per_second(workload.name)
        cpu_ratio = pacexec_cpu_rate / contenders[1].events_per_cpu_second(workload.name)
        mark = "ok" if ratio >= options.target else "MISSED"
        print(
            f"  pacexec / async-solipsism = {ratio:.2f} real, {cpu_ratio:.2f} CPU"
            f" (target {options.target}, real): {mark}"
        )
        if ratio < options.target:
            failures.append(f"{ratio:.2f} < {options.target} on {workload.name}")
    print("\n'ratio' is pacexec's events/s over that loop's; 'CPU ratio' the same in CPU time.")
    for failure in failures:
        print(f"FAILED: {failure}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
