"""A variant of `hiding`'s commitment measured, not shipped: advancing means a whole slice.

Usage: ``python benchmarks/slice_move_variant.py [--scenario FILE] [--samples 200]
[--p 0.25,0.4,0.55,0.8]``

In a partial report of a sliced cycle 0, :func:`pacexec.hiding_commitment` never commits while
the robot can still advance (``slice-move``): while its target is not where it stands. A
criterion that offers hops of a few centimetres (expected gain on a line, late in cycle 0)
then keeps cycle 0 from committing while the robot stands in small pieces. The variant
counts the robot as advancing only while the criterion lets it drive through the next slice,
``D_to_min >= v_max x cycle_time`` (the next slice taken to last as long as this one), and
otherwise reads the slice's report as the shipped rule does for a blocked robot. It is run
with the strict criterion and with expected gain, beside both as shipped and beside
``ExpectedGain(hop=1)`` (the criterion's side of the same fix), in the sweep's worlds
(``task_world``, seed 0), paired with strict as shipped.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path
from typing import Any

from _common import machine, paired_cell, print_cost, sweep_worlds_paired

from pacexec import (
    STRATEGIES,
    CycleView,
    ExpectedGain,
    Strategy,
    Verdict,
    hiding_commitment,
    load_scenario,
)
from pacexec._edges.sweep import parse_p_range

ROOT = Path(__file__).resolve().parent.parent


def through_the_slice(view: CycleView[Any]) -> Verdict:
    """:func:`pacexec.hiding_commitment` with ``slice-move`` only while the criterion's motion
    lasts through the next slice; a shorter one is read as the robot blocked."""
    verdict = hiding_commitment(view)
    if verdict.case != "slice-move" or view.d_to_min >= view.v_max * view.report.cycle_time:
        return verdict
    return hiding_commitment(dataclasses.replace(view, target_min=view.position))


def strategies() -> list[tuple[str, Strategy]]:
    """The strategies compared, strict as shipped first (fresh criteria: one per mission)."""
    hiding = STRATEGIES["hiding"]
    return [
        ("strict", hiding),
        ("strict, variant", dataclasses.replace(hiding, commitment=through_the_slice)),
        ("expected-gain", dataclasses.replace(hiding, consistency=ExpectedGain())),
        (
            "expected-gain, variant",
            dataclasses.replace(hiding, consistency=ExpectedGain(), commitment=through_the_slice),
        ),
        ("expected-gain hop 1", dataclasses.replace(hiding, consistency=ExpectedGain(hop=1.0))),
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "default.yaml")
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--p", default="0.25,0.4,0.55,0.8")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    names = [name for name, _ in strategies()]
    began, cpu = time.perf_counter(), time.process_time()
    print(f"{args.scenario.name}: N = {args.samples} worlds per p, seed 0; {machine()}\n")
    print(
        "mean mission time [s]; paired difference from strict as shipped [s], * = beyond the CI\n"
    )
    print("| p | " + " | ".join(names) + " | " + " | ".join(f"{n} − strict" for n in names[1:])
          + " |")  # fmt: skip
    print("|---|" + "---|" * (2 * len(names) - 1))
    for p in parse_p_range(args.p):
        times, _idle, _passable = sweep_worlds_paired(
            scenario, p, args.samples, lambda: [s for _, s in strategies()]
        )
        means = [f"{times[:, k].mean():.2f}" for k in range(len(names))]
        diffs = [paired_cell(times[:, k] - times[:, 0]) for k in range(1, len(names))]
        print(f"| {p:g} | " + " | ".join(means + diffs) + " |", flush=True)
    print()
    print_cost(began, cpu)
    return 0


if __name__ == "__main__":
    sys.exit(main())
