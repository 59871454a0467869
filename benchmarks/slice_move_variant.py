"""A variant of `hiding`'s commitment, measured before it shipped: advancing means a whole slice.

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

The variant has since become :func:`pacexec.hiding_commitment`'s rule, and expected gain
``hiding``'s criterion. The columns keep their names: "strict" and "expected-gain" run with
the rule as it was before (:func:`_common.commitment_before_the_rule`), ", variant" with the
shipped one, so the recorded table reproduces; "expected-gain, variant" is ``hiding`` now.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

from _common import (
    commitment_before_the_rule,
    machine,
    paired_cell,
    print_cost,
    sweep_worlds_paired,
)

from pacexec import STRATEGIES, ExpectedGain, Strategy, load_scenario, with_consistency
from pacexec._edges.sweep import parse_p_range

ROOT = Path(__file__).resolve().parent.parent


def strategies() -> list[tuple[str, Strategy]]:
    """The strategies compared, strict as it shipped first (fresh criteria: one per mission)."""
    strict = with_consistency(STRATEGIES["hiding"], "strict")  # with the shipped rule
    before = commitment_before_the_rule
    return [
        ("strict", dataclasses.replace(strict, commitment=before)),
        ("strict, variant", strict),
        (
            "expected-gain",
            dataclasses.replace(strict, consistency=ExpectedGain(), commitment=before),
        ),
        ("expected-gain, variant", dataclasses.replace(strict, consistency=ExpectedGain())),
        (
            "expected-gain hop 1",
            dataclasses.replace(strict, consistency=ExpectedGain(hop=1.0), commitment=before),
        ),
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
