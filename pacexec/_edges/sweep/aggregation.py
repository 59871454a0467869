"""From task results to the per-p figures: mean times, the paired saving, ratios to optimal."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from ..scenario import Scenario
from .confidence import MeanCI
from .results import TaskResult
from .spec import SweepSpec

__all__ = ["SweepPoint", "aggregate", "optimal_costs"]


@dataclass(frozen=True, slots=True)
class SweepPoint:
    """The aggregate at one p: mean mission times, the paired saving, the optimal reference."""

    p: float
    mission_time: dict[str, MeanCI]
    """Plain sample means per strategy."""
    controlled: dict[str, MeanCI]
    """The same expectations stratified by the gate's true passability, whose probability is
    exactly p (:meth:`MeanCI.stratified`; the control-variate estimate with passability as the
    control, made unbiased at every sample size): most of a mission time's spread is detour
    versus gate, so these intervals are several times narrower. NaN when no sampled world fell
    in a stratum. Ratios to the optimal reference use these."""
    saved: MeanCI | None
    """sequential - parallel, paired by world (None unless both strategies ran)."""
    optimal_cost: float
    """The optimal plan's expected cost with zero planning time (:func:`~pacexec.optimal_plan`)
    of the world as configured: with its ``detour_now`` switch (the hallway without looking
    among the optimum's options when on)."""
    faults: int
    """Missions at this p that did not end normally (their times are still counted)."""
    idle: dict[str, MeanCI] = field(default_factory=dict)
    """Mean idle time per strategy (the robot standing while planning runs; plain means)."""
    saved_vs_sequential: dict[str, MeanCI] = field(default_factory=dict)
    """sequential - strategy, paired by world, for every strategy (when sequential ran)."""

    @property
    def n(self) -> int:
        return next(iter(self.mission_time.values())).n

    def ratio_to_optimal(self, strategy: str) -> MeanCI:
        """Mean mission time (stratified) over the optimal reference, with its 95% interval."""
        return self.controlled[strategy].scaled(1.0 / self.optimal_cost)

    def below_optimum(self, strategy: str) -> bool:
        """Whether the ratio to the optimum lies below 1 beyond its 95% interval.

        The optimum is the least expected mission time (free planning), so a strategy's mean
        can fall below it only by chance (for a 95% interval, about 1 in 40 per cell) or
        through a bug; the table warns of every such cell.
        """
        ratio = self.ratio_to_optimal(strategy)
        return ratio.mean + ratio.half_width < 1.0


def optimal_costs(scenario: Scenario, p_values: Iterable[float]) -> dict[float, float]:
    """The optimal reference at each p (0.1-0.3 s each on the corridor's grid; 5-25 s on a
    2-D map, docs/model.md section 8), under the world's ``detour_now`` (``with_p_passable``
    keeps every other world field); the forced look is not solved beside it (a sweep divides
    by the optimum alone)."""
    from ..optimal_summary import scenario_optimal_cost  # noqa: PLC0415

    return {p: scenario_optimal_cost(scenario.with_p_passable(p)) for p in p_values}


def aggregate(
    spec: SweepSpec,
    results: Iterable[TaskResult],
    optimal: dict[float, float] | None = None,
) -> list[SweepPoint]:
    """Per-p aggregates from task results in any order (sorted first: bit-identical sums).

    Results of tasks outside ``spec`` are ignored; ``optimal`` (default: computed) maps p to the
    optimal reference.
    """
    wanted = {(t.p, t.sample) for t in spec.tasks()}
    by_key = {r.key: r for r in results if r.key in wanted}
    ordered = [by_key[k] for k in sorted(by_key)]
    reference = optimal_costs(spec.scenario, spec.p_values) if optimal is None else optimal
    points = []
    for p in spec.p_values:
        at_p = [r for r in ordered if r.p == p]
        times = {s: MeanCI.of(r.mission(s).mission_time for r in at_p) for s in spec.strategies}
        width = spec.scenario.robot_width
        passable = [r.true_width > width for r in at_p]
        controlled = {
            s: MeanCI.stratified((r.mission(s).mission_time for r in at_p), passable, p)
            for s in spec.strategies
        }
        saved = None
        if {"parallel", "sequential"} <= set(spec.strategies):
            saved = MeanCI.of(
                r.mission("sequential").mission_time - r.mission("parallel").mission_time
                for r in at_p
            )
        faults = sum(m.outcome != "normal" for r in at_p for m in r.missions)
        idle = {s: MeanCI.of(r.mission(s).idle_time for r in at_p) for s in spec.strategies}
        versus: dict[str, MeanCI] = {}
        if "sequential" in spec.strategies:
            versus = {
                s: MeanCI.of(
                    r.mission("sequential").mission_time - r.mission(s).mission_time for r in at_p
                )
                for s in spec.strategies
                if s != "sequential"
            }
        points.append(SweepPoint(p, times, controlled, saved, reference[p], faults, idle, versus))
    return points
