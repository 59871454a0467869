"""CPython's own asyncio tests, run on a virtual-time loop: pacexec's beside its peers.

Run it as ``python benchmarks/cpython_asyncio.py`` (``--help`` for the options; about 5
minutes for the three loops on 2 cores). It needs the ``test`` package of the running CPython
(pyenv and python.org builds ship it; Debian's is ``libpython3.11-testsuite``).

For each loop and each module of :data:`MODULES` a fresh interpreter (``--worker``) loads
``test.test_asyncio.<module>`` with unittest and runs it with the loop installed the way a new
user would install it:

- as the event-loop policy's loop: a policy whose ``new_event_loop()`` makes the loop under
  test is set, and is also put in place of ``asyncio.DefaultEventLoopPolicy``, because every
  module's ``tearDownModule`` (and some tests) reset the policy to the default;
  ``asyncio.new_event_loop()``, ``asyncio.run()``, ``asyncio.Runner`` and
  ``unittest.IsolatedAsyncioTestCase`` then all run on it;
- as the loop of ``test_asyncio.utils.TestCase``: ``new_test_loop(gen)`` returns the loop under
  test (the ``gen`` that drives CPython's hand-stepped ``TestLoop`` is not consulted: a virtual
  loop jumps to the next timer on its own).

Each test gets ``--test-timeout`` real seconds (SIGALRM, repeated until the test ends): a test
that does not end by then is an error whose cause says it hung. Outcomes are unittest's: a
test *passed* if it succeeded (an expected failure counts as passed, an unexpected success as
failed); skipped tests are counted apart. Every test that did not pass on pacexec is listed with
its cause (the exception's last line and the innermost line of the test module), and the tests
that pass on a peer but not on pacexec are named. Tests that took more than ``--slow`` real
seconds are listed too: on a virtual clock a test should not wait in real time. Each worker
freezes what it has loaded (``gc.freeze()``) before the tests run, for every loop alike: some
tests call ``gc.collect()`` hundreds of times, and importing pacexec loads numpy and scipy.
The script exits with status 1 if pacexec passes fewer than ``--target`` tests or one hangs.
"""

from __future__ import annotations

import argparse
import asyncio
import collections
import contextlib
import gc
import importlib
import importlib.metadata
import json
import os
import platform
import signal
import subprocess
import sys
import tempfile
import time
import traceback
import unittest
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from types import FrameType, TracebackType
from typing import Any, TypeAlias

MODULES = (
    "test_locks",
    "test_queues",
    "test_timeouts",
    "test_taskgroups",
    "test_waitfor",
    "test_tasks",
    "test_futures",
    "test_pep492",
    "test_context",
    "test_runners",
)
LOOPS = ("pacexec", "async-solipsism", "looptime")
OUTCOMES = ("passed", "failed", "errors", "skipped")

ExcInfo: TypeAlias = tuple[type[BaseException], BaseException, TracebackType | None]


@dataclass
class Outcome:
    """One test's result in a worker."""

    test: str  # unittest's id, less the "test.test_asyncio." prefix
    outcome: str  # one of OUTCOMES
    cause: str  # "" if passed
    seconds: float  # real time


# -- the worker: one module on one loop, in a fresh interpreter ----------------------------------


def loop_factory(name: str) -> Callable[[], asyncio.AbstractEventLoop]:
    """How the loop ``name`` is made, each with its defaults."""
    if name == "pacexec":
        from pacexec._clock import VirtualEventLoop

        return VirtualEventLoop
    if name == "async-solipsism":
        import async_solipsism

        return async_solipsism.EventLoop  # type: ignore[no-any-return]
    if name == "looptime":
        import looptime

        # looptime.new_event_loop() asks the policy for the loop it patches: the policy is ours.
        return looptime.make_event_loop_class(asyncio.SelectorEventLoop)
    raise ValueError(f"unknown loop {name!r}; known: {', '.join(LOOPS)}")


def install(factory: Callable[[], asyncio.AbstractEventLoop]) -> None:
    """Make ``factory`` the loop of the policy and of ``test_asyncio.utils.TestCase``."""
    from test.test_asyncio import utils  # type: ignore[import-not-found]

    class Policy(asyncio.DefaultEventLoopPolicy):
        def new_event_loop(self) -> asyncio.AbstractEventLoop:
            return factory()

    asyncio.set_event_loop_policy(Policy())
    asyncio.DefaultEventLoopPolicy = Policy

    def new_test_loop(self: utils.TestCase, gen: object = None) -> asyncio.AbstractEventLoop:
        loop = factory()
        self.set_event_loop(loop)
        return loop

    utils.TestCase.new_test_loop = new_test_loop


class HungTestError(Exception):
    """Raised into a test that outlived its real-time limit."""


class Recorder(unittest.TestResult):
    """Records each test's outcome, cause and real time, with a real-time limit per test."""

    def __init__(self, module: str, limit: float) -> None:
        super().__init__()
        self.module = module
        self.limit = limit
        self.outcomes: dict[str, Outcome] = {}
        self._began = 0.0

    def _id(self, test: unittest.TestCase) -> str:
        return test.id().removeprefix("test.test_asyncio.")

    def _set(self, test: unittest.TestCase, outcome: str, cause: str) -> None:
        name = self._id(test)
        previous = self.outcomes.get(name)
        if previous is not None and previous.outcome != "passed":
            return  # the first failure of a test is its cause (cleanups may fail after it)
        self.outcomes[name] = Outcome(name, outcome, cause, time.perf_counter() - self._began)

    def _cause(self, err: ExcInfo) -> str:
        kind, value, tb = err
        line = traceback.format_exception_only(kind, value)[-1].strip()
        where = ""
        for frame in traceback.extract_tb(tb):
            if frame.filename.endswith(f"{self.module}.py"):
                where = f" (at {self.module}.py:{frame.lineno})"
        return f"{line[:300]}{where}"

    def startTest(self, test: unittest.TestCase) -> None:  # noqa: N802  # unittest\'s name
        super().startTest(test)
        self._began = time.perf_counter()

        def hung(_signum: int, _frame: FrameType | None) -> None:
            raise HungTestError(f"no end after {self.limit:g} s of real time: hung")

        signal.signal(signal.SIGALRM, hung)
        # Repeated: a hung test's cleanups (closing a loop whose executor never ends) hang too.
        signal.setitimer(signal.ITIMER_REAL, self.limit, self.limit)

    def stopTest(self, test: unittest.TestCase) -> None:  # noqa: N802  # unittest\'s name
        signal.setitimer(signal.ITIMER_REAL, 0)
        self._set(test, "passed", "")
        super().stopTest(test)

    def addError(self, test: Any, err: Any) -> None:  # noqa: N802  # unittest\'s name
        super().addError(test, err)
        if isinstance(test, unittest.TestCase):
            self._set(test, "errors", self._cause(err))
        else:  # a module or class fixture
            self.outcomes[str(test)] = Outcome(str(test), "errors", self._cause(err), 0.0)

    def addFailure(self, test: unittest.TestCase, err: Any) -> None:  # noqa: N802  # unittest\'s name
        super().addFailure(test, err)
        self._set(test, "failed", self._cause(err))

    def addSubTest(self, test: unittest.TestCase, subtest: unittest.TestCase, err: Any) -> None:  # noqa: N802  # unittest\'s name
        super().addSubTest(test, subtest, err)
        if err is not None:
            failed = issubclass(err[0], test.failureException)
            self._set(test, "failed" if failed else "errors", self._cause(err))

    def addSkip(self, test: unittest.TestCase, reason: str) -> None:  # noqa: N802  # unittest\'s name
        super().addSkip(test, reason)
        self._set(test, "skipped", reason)

    def addUnexpectedSuccess(self, test: unittest.TestCase) -> None:  # noqa: N802  # unittest\'s name
        super().addUnexpectedSuccess(test)
        self._set(test, "failed", "unexpected success")


def worker(loop: str, module: str, limit: float, out: Path) -> None:
    """Run one module on one loop; write the outcomes to ``out`` as JSON."""
    install(loop_factory(loop))
    suite = unittest.defaultTestLoader.loadTestsFromName(f"test.test_asyncio.{module}")
    # What is loaded stays for the run; frozen, gc.collect() does not walk it again. Some tests
    # call gc.collect() hundreds of times, and pacexec's package pulls in numpy and scipy.
    gc.collect()
    gc.freeze()
    result = Recorder(module, limit)
    suite.run(result)
    out.write_text(json.dumps([asdict(o) for o in result.outcomes.values()]))
    sys.stdout.flush()
    sys.stderr.flush()
    # A hung test may leave a thread that never ends; the interpreter would join it at exit.
    os._exit(0)


# -- the driver --------------------------------------------------------------------------------


def run_module(loop: str, module: str, limit: float, deadline: float) -> list[Outcome]:
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder, "outcomes.json")
        command = [sys.executable, __file__, "--worker", loop, module, str(limit), str(out)]
        with contextlib.suppress(subprocess.TimeoutExpired):  # reported below, as a death
            subprocess.run(  # noqa: PLW1510  # a worker that dies is reported below
                command, timeout=deadline, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
            )
        if not out.exists():
            return [Outcome(module, "errors", f"the worker died or took over {deadline:g} s", 0.0)]
        return [Outcome(**o) for o in json.loads(out.read_text())]


def tally(outcomes: Sequence[Outcome]) -> dict[str, int]:
    counts = collections.Counter(o.outcome for o in outcomes)
    return {kind: counts[kind] for kind in OUTCOMES}


def version(distribution: str) -> str:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return "?"


@contextlib.contextmanager
def timed(label: str) -> Iterator[None]:
    began = time.perf_counter()
    yield
    print(f"  ({label}: {time.perf_counter() - began:.0f} s real)", flush=True)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0])
    parser.add_argument(
        "--loops", default=",".join(LOOPS), help="comma-separated, of " + str(LOOPS)
    )
    parser.add_argument("--modules", default=",".join(MODULES), help="comma-separated")
    parser.add_argument("--test-timeout", type=float, default=10.0, help="real s per test")
    parser.add_argument("--module-timeout", type=float, default=900.0, help="real s per module")
    parser.add_argument("--slow", type=float, default=1.0, help="list tests slower than this [s]")
    parser.add_argument("--target", type=int, default=1224, help="pacexec passes at least")
    parser.add_argument("--worker", nargs=4, help=argparse.SUPPRESS)
    options = parser.parse_args(argv)
    if options.worker:
        loop, module, limit, out = options.worker
        worker(loop, module, float(limit), Path(out))
    try:
        importlib.import_module("test.test_asyncio")
    except ImportError:
        print(f"{sys.executable} has no test.test_asyncio (CPython's test package); see --help")
        return 2

    loops = options.loops.split(",")
    modules = options.modules.split(",")
    print(f"{sys.executable} {platform.python_version()} on {platform.machine()}")
    print(
        f"pacexec {version('pacexec')}, async-solipsism {version('async-solipsism')},"
        f" looptime {version('looptime')}; each test at most {options.test_timeout:g} real s"
    )
    results: dict[str, dict[str, list[Outcome]]] = {}
    for loop in loops:
        print(f"\n{loop}", flush=True)
        print(f"  {'module':<17}" + "".join(f"{kind:>9}" for kind in OUTCOMES) + f"{'real s':>9}")
        results[loop] = {}
        with timed(f"all of {loop}"):
            for module in modules:
                began = time.perf_counter()
                outcomes = run_module(loop, module, options.test_timeout, options.module_timeout)
                results[loop][module] = outcomes
                counts = tally(outcomes)
                print(
                    f"  {module:<17}"
                    + "".join(f"{counts[kind]:>9}" for kind in OUTCOMES)
                    + f"{time.perf_counter() - began:>9.1f}",
                    flush=True,
                )
        every = [o for module in modules for o in results[loop][module]]
        counts = tally(every)
        print(
            f"  {'total':<17}"
            + "".join(f"{counts[kind]:>9}" for kind in OUTCOMES)
            + f"   of {len(every)}"
        )

    print(
        "\nTotal passed: "
        + ", ".join(
            f"{loop} {tally([o for m in modules for o in results[loop][m]])['passed']}"
            for loop in loops
        )
    )
    status = 0
    if "pacexec" in results:
        ours = {o.test: o for m in modules for o in results["pacexec"][m]}
        bad = sorted(
            (o for o in ours.values() if o.outcome in ("failed", "errors")), key=lambda o: o.test
        )
        print(f"\nNot passing on pacexec ({len(bad)}):")
        for o in bad:
            print(
                f"  {o.outcome[:-1] if o.outcome == 'errors' else 'failure'}: {o.test}: {o.cause}"
            )
        for peer in (loop for loop in loops if loop != "pacexec"):
            theirs = {o.test: o for m in modules for o in results[peer][m]}
            better = [o.test for o in bad if theirs.get(o.test, o).outcome == "passed"]
            print(f"\nPassing on {peer} but not on pacexec ({len(better)}):")
            for name in better:
                print(f"  {name}")
        slow = sorted(
            (o for o in ours.values() if o.seconds > options.slow), key=lambda o: -o.seconds
        )
        print(f"\nTests taking more than {options.slow:g} real s on pacexec ({len(slow)}):")
        for o in slow:
            print(f"  {o.seconds:6.1f} s  {o.test} ({o.outcome})")
        passed = sum(o.outcome == "passed" for o in ours.values())
        hung = sum(o.cause.startswith(HungTestError.__name__) for o in ours.values())
        mark = "ok" if passed >= options.target and not hung else "MISSED"
        print(
            f"\npacexec passes {passed} of {len(ours)} (target {options.target}), {hung} hung:"
            f" {mark}"
        )
        status = 0 if mark == "ok" else 1
    return status


if __name__ == "__main__":
    sys.exit(main())
