"""The run's summary as a person reads it: the width line, each mission, the table, versus.

Split out of :mod:`.cli`, which parses, runs and exits; these only format a result.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

__all__ = [
    "dithering",
    "human",
    "position",
    "table",
    "tidy",
    "versus_numbers",
    "versus_sequential",
    "width_line",
]


def position(point: Any, unit: str = "") -> str:
    """A position for a person: ``4.50`` on the corridor, ``(1.50, 4.50)`` on a map."""
    if isinstance(point, tuple):
        return "(" + ", ".join(f"{v:.2f}" for v in point) + ")" + unit
    return f"{point:.2f}{unit}"


def width_line(result: Any, scenario: Any) -> str:
    how = "given" if scenario.true_width is not None else "sampled from the prior"
    width = scenario.robot_width
    truth = "passable" if result.true_width > width else "impassable"
    closed = ""
    if result.true_width <= 0.0:  # the Gaussian prior can draw one (docs/model.md)
        closed = ": a width <= 0 drawn from the prior is a closed gate"
    return (
        f"true gate width {result.true_width:.3f} m ({how}; {truth} for a "
        f"{width:g} m robot{closed})"
    )


def observed(result: Any) -> str:
    return ", ".join(
        f"{'' if isinstance(o.position, tuple) else 'x='}{position(o.position)}: "
        f"z={o.measurement:.3f} -> {o.classification}"
        for o in result.observations
    )


def route_text(result: Any) -> str:
    """The route, and "without looking" when the robot took the hallway unseen."""
    if result.route is None:
        return "-"
    if result.route_reason == "hallway-now":
        return f"{result.route} (the hallway taken without looking)"
    return str(result.route)


def dithering(result: Any) -> str:
    """The two measures of dithering: heading reversals, and the search path against the
    shortest path to the last look (:mod:`pacexec._executive.dithering`)."""
    turns = plural(result.heading_reversals, "heading reversal")
    if math.isnan(result.search_shortest):
        return f"{turns}; no look ({result.search_path:.2f} m driven)"
    return (
        f"{turns}; {result.search_path:.2f} m to the last look, shortest "
        f"{result.search_shortest:.2f} m (x{result.search_path_ratio:.3f})"
    )


def human(result: Any, name: str, scenario: Any, faults: dict[str, str]) -> str:
    lines = [
        f"{name}: strategy {result.strategy}{criterion(result.consistency)}, {result.clock} clock, "
        f"seed {result.seed}",
        f"  {width_line(result, scenario)}",
        f"  observed   {observed(result) or 'nothing'}",
        f"  route      {route_text(result)}; robot at {position(result.position, ' m')}",
        f"  mission    {result.mission_time:.2f} s = motion {result.motion_time:.2f} + "
        f"observation {result.observation_time:.2f} + idle {result.idle_time:.2f} + "
        f"waiting {result.waiting_time:.2f}",
        f"  planning   {result.planning_time:.2f} s in {plural(result.cycles, 'cycle')}, "
        f"{plural(result.episodes, 'episode')}; "
        f"distance {result.distance:.2f} m",
        f"  dithering  {dithering(result)}",
    ]
    if result.strategy in faults:
        lines.append(f"  faults     {faults[result.strategy]}")
    if result.outcome != "normal":
        lines.append(f"  outcome    {result.outcome}: {result.cause}")
    return "\n".join(lines)


def tidy(value: Any) -> Any:
    """A JSON document with its floats at 12 significant digits (0.95, not 0.9499999999999993)
    and a time that rounding left a hair below zero (waiting -1e-8 s) at zero."""
    if isinstance(value, dict):
        return {
            key: 0.0
            if key.endswith("_time") and isinstance(item, float) and -1e-6 < item < 0.0
            else tidy(item)
            for key, item in value.items()
        }
    if isinstance(value, list):
        return [tidy(item) for item in value]
    if isinstance(value, float) and math.isfinite(value):
        return float(f"{value:.12g}")
    return value


def versus_numbers(result: Any, scenario: Any, robot: str = "ideal") -> dict[str, float] | None:
    """The sequential mission's time on the same world (and ``robot``) and the time saved
    (JSON), or None."""
    if result.strategy == "sequential" or result.outcome != "normal":
        return None
    from .mission import run_mission_sync  # noqa: PLC0415

    # A sampled width is sampled again from the same seed (the same width and noise) rather
    # than given: the Gaussian prior can draw a width <= 0, a closed gate, which a given width
    # may not be.
    given = scenario.true_width
    baseline = run_mission_sync(
        scenario,
        strategy="sequential",
        clock="virtual",
        true_width=given,
        robot="irsim" if robot == "irsim" else "ideal",
    )
    if baseline.true_width != result.true_width:  # pragma: no cover - Mission's sampling changed
        raise AssertionError(f"sequential met width {baseline.true_width}, not {result.true_width}")
    saved = baseline.mission_time - result.mission_time
    return {"mission_time": baseline.mission_time, "saved": saved}


def versus_sequential(result: Any, scenario: Any, robot: str = "ideal") -> str:
    """One line: what the sequential method takes on the same world, and the time saved."""
    versus = versus_numbers(result, scenario, robot)
    if versus is None:
        return ""
    return (
        f"  versus     sequential takes {versus['mission_time']:.2f} s on the same world: "
        f"{result.strategy} saved {versus['saved']:.2f} s"
    )


def criterion(name: str | None) -> str:
    """The header's word on a consistency criterion, or '' for a strategy without one."""
    return "" if name is None else f", consistency {name}"


def criteria(results: Sequence[Any]) -> str:
    """Which strategies head by which consistency criterion, as one line (or '')."""
    by_name: dict[str, list[str]] = {}
    for r in results:
        if r.consistency is not None:
            by_name.setdefault(r.consistency, []).append(r.strategy)
    named = "; ".join(f"{name} ({', '.join(who)})" for name, who in by_name.items())
    return f"  consistency {named}" if named else ""


def plural(count: int, noun: str) -> str:
    return f"{count} {noun}{'' if count == 1 else 's'}"


def table(results: Sequence[Any], name: str, scenario: Any) -> str:
    first = results[0]
    lines = [
        f"{name}: {first.clock} clock, seed {first.seed}",
        f"  {width_line(first, scenario)}",
        *filter(None, [criteria(results)]),
        f"  {'strategy':<15}{'mission':>9}{'planning':>10}{'idle':>8}{'distance':>10}"
        f"{'cycles':>8}  {'route':<7}observed",
    ]
    for r in results:
        where = ", ".join(f"{position(o.position)} {o.classification}" for o in r.observations)
        outcome = "" if r.outcome == "normal" else f"  [{r.outcome}: {r.cause}]"
        lines.append(
            f"  {r.strategy:<15}{r.mission_time:>8.2f}s{r.planning_time:>9.2f}s"
            f"{r.idle_time:>7.2f}s{r.distance:>9.2f}m{r.cycles:>8}  {r.route or '-':<7}"
            f"{where}{outcome}"
        )
    return "\n".join(lines)
