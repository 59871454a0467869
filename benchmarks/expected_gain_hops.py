"""Expected gain with and without its short-hop rule, against strict, paired by world.

Usage: ``python benchmarks/expected_gain_hops.py [--scenario FILE] [--samples 500]
[--p 0.05:0.95:0.05] [--hop 1.0]``

For each p it meets the sweep's worlds (``task_world``, seed 0: the same worlds as ``pacexec
sweep`` with that N) and runs `hiding` three ways: with the strict criterion, with
``ExpectedGain()`` (the defaults) and with ``ExpectedGain(hop=HOP)``, which stands instead of
starting a motion shorter than HOP x v_max x the report's cycle time. It prints each one's
ratio to the optimum (the sweep's stratified mean over ``optimal_costs``: the same estimator
and reference as the sweep's tables), its idle time, and the paired differences from strict
and from plain expected gain, with 95 % t half-widths (n - 1 degrees of freedom).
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
from pacexec._edges.sweep import MeanCI, parse_p_range
from pacexec._edges.sweep.aggregation import optimal_costs

ROOT = Path(__file__).resolve().parent.parent


def variants(hop: float, before: bool = False) -> list[tuple[str, Strategy]]:
    """The three `hiding` strategies compared (fresh criteria: one per mission); with
    ``before``, with the commitment's rule for short motions as it was before this round
    (:func:`_common.commitment_before_the_rule`: how the recorded table was measured)."""
    hiding = with_consistency(STRATEGIES["hiding"], "strict")
    if before:
        hiding = dataclasses.replace(hiding, commitment=commitment_before_the_rule)
    return [
        ("strict", hiding),
        ("expected-gain", dataclasses.replace(hiding, consistency=ExpectedGain())),
        (f"hop {hop:g}", dataclasses.replace(hiding, consistency=ExpectedGain(hop=hop))),
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "default.yaml")
    parser.add_argument("--samples", type=int, default=500)
    parser.add_argument("--p", default="0.05:0.95:0.05")
    parser.add_argument("--hop", type=float, default=1.0)
    parser.add_argument(
        "--before",
        action="store_true",
        help="the commitment's rule for short motions as before this round (the recorded table)",
    )
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    p_values = parse_p_range(args.p)
    began, cpu = time.perf_counter(), time.process_time()
    optimum = optimal_costs(scenario, p_values)
    names = [name for name, _ in variants(args.hop, args.before)]
    print(f"{args.scenario.name}: N = {args.samples} worlds per p, seed 0; {machine()}\n")
    print("| p | " + " | ".join(f"{n} / opt | {n} idle [s]" for n in names) + " | expected-gain − "
          f"strict [s] | {names[2]} − strict [s] | {names[2]} − expected-gain [s] |")  # fmt: skip
    print("|---|" + "---|---|" * len(names) + "---|---|---|")
    for p in p_values:
        times, idle, passable = sweep_worlds_paired(
            scenario, p, args.samples, lambda: [s for _, s in variants(args.hop, args.before)]
        )
        ratios = [
            MeanCI.stratified(times[:, k].tolist(), passable, p).mean / optimum[p]
            for k in range(len(names))
        ]
        cells = [f"{ratios[k]:.4f} | {idle[:, k].mean():.2f}" for k in range(len(names))]
        diffs = [times[:, 1] - times[:, 0], times[:, 2] - times[:, 0], times[:, 2] - times[:, 1]]
        row = [*cells, *map(paired_cell, diffs)]
        print(f"| {p:g} | " + " | ".join(row) + " |", flush=True)
    print("\n(ratios: stratified means over the optimum; differences: paired, * = beyond the CI)")
    print_cost(began, cpu)
    return 0


if __name__ == "__main__":
    sys.exit(main())
