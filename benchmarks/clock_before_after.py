"""A mission sweep and single missions, timed and compared on the clock of two commits.

Run it as ``python benchmarks/clock_before_after.py --before COMMIT`` from a git checkout
(``--help`` for the options). The ``pacexec`` package of ``COMMIT`` (``git archive``) and that
of the working tree run the same commands in fresh interpreters, taking turns (before, after,
before, ...) so that load on a shared machine falls on both:

- a sweep, ``python -m pacexec sweep SCENARIO --p 0.5 --samples 50 --strategies hiding
  parallel --workers 1`` by default (one worker process: the loop's speed, not the pool's);
- ``--missions``: single missions (``python -m pacexec SCENARIO --strategy S --seed K --json
  --trace FILE``) of every shipped scenario, strategy and seed given, whose traces and
  summaries must be byte for byte the same on both commits: the virtual clock's order of
  events and its instants did not change.

It prints the real seconds of each sweep run, the best of each side and their ratio, and
whether every output was the same. It exits with status 1 if an output differs, or if the
working tree's best sweep is slower than ``--slack`` (1.05) times the commit's.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SWEEP = "sweep {scenario} --p 0.5 --samples 50 --strategies hiding parallel --workers 1"
SCENARIOS = ("default", "faults", "tiny", "p010")
STRATEGIES = ("parallel", "hiding", "sliced", "sequential", "prepared")


def pacexec(package_root: Path, arguments: list[str], cwd: Path) -> tuple[float, str]:
    """Real seconds and stdout of ``python -m pacexec ARGUMENTS`` on the package in that root.

    The working directory is neutral (not the checkout), so that ``PYTHONPATH`` decides which
    ``pacexec`` is imported.
    """
    environment = {**os.environ, "PYTHONPATH": str(package_root)}
    began = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "pacexec", *arguments],
        cwd=cwd,
        env=environment,
        capture_output=True,
        text=True,
        check=False,
    )
    elapsed = time.perf_counter() - began
    return elapsed, f"exit {done.returncode}\n{done.stdout}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0])
    parser.add_argument("--before", required=True, help="the commit to compare with")
    parser.add_argument("--scenario", default="default", help="the sweep's scenario (shipped)")
    parser.add_argument("--repeat", type=int, default=3, help="sweep runs on each side")
    parser.add_argument("--missions", action="store_true", help="also compare mission traces")
    parser.add_argument("--seeds", type=int, default=3, help="seeds per mission (--missions)")
    parser.add_argument("--slack", type=float, default=1.05, help="after / before, at most")
    options = parser.parse_args(argv)

    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        before = work / "before"
        before.mkdir()
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", options.before, "pacexec"],
            capture_output=True,
            check=True,
        )
        subprocess.run(["tar", "-x", "-C", str(before)], input=archive.stdout, check=True)
        sides = {f"before ({options.before})": before, "after (working tree)": ROOT}
        print(f"{sys.executable}; each command in a fresh interpreter, the sides taking turns")

        scenario = ROOT / "scenarios" / f"{options.scenario}.yaml"
        sweep = SWEEP.format(scenario=scenario).split()
        print(f"\nsweep: python -m pacexec {' '.join(sweep)}")
        seconds: dict[str, list[float]] = {side: [] for side in sides}
        outputs: dict[str, set[str]] = {side: set() for side in sides}
        for turn in range(options.repeat):
            for side, root in sides.items():
                elapsed, output = pacexec(root, sweep, work)
                seconds[side].append(elapsed)
                outputs[side].add(output)
                print(f"  run {turn + 1} {side}: {elapsed:.2f} s", flush=True)
        best = {side: min(runs) for side, runs in seconds.items()}
        first, second = sides
        ratio = best[second] / best[first]
        same = len(outputs[first] | outputs[second]) == 1
        print(f"  best: {first} {best[first]:.2f} s, {second} {best[second]:.2f} s")
        print(f"  after / before = {ratio:.3f} (at most {options.slack}); same output: {same}")
        failures = [] if same else ["the sweep's output differs"]
        if ratio > options.slack:
            failures.append(f"the sweep is slower: {ratio:.3f}")

        if options.missions:
            differ = []
            count = 0
            for name in SCENARIOS:
                for strategy in STRATEGIES:
                    for seed in range(1, options.seeds + 1):
                        texts = []
                        for side, root in sides.items():
                            trace = work / f"{side[:5]}.jsonl"
                            arguments = [str(ROOT / "scenarios" / f"{name}.yaml"), "--strategy"]
                            arguments += [strategy, "--seed", str(seed), "--json"]
                            _, output = pacexec(root, [*arguments, "--trace", str(trace)], work)
                            output = output.replace(str(trace), "TRACE")
                            texts.append(output + trace.read_text(encoding="utf-8"))
                        count += 1
                        if texts[0] != texts[1]:
                            differ.append(f"{name} {strategy} seed {seed}")
            print(f"\nmissions: {count} (scenarios {', '.join(SCENARIOS)}; strategies")
            print(f"  {', '.join(STRATEGIES)}; seeds 1-{options.seeds}); summaries and traces")
            print(f"  differing between the commits: {len(differ)}")
            for mission in differ:
                print(f"    {mission}")
            if differ:
                failures.append(f"{len(differ)} missions differ")
    for failure in failures:
        print(f"FAILED: {failure}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
