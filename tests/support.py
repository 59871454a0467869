"""Helpers shared by the tests of several layers: scripted reports and expected trace events."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from pacexec import CycleReport, World
from pacexec.testing import cycle_report

WORLD = World()
"""The default world (v_max 0.5 m/s, t_obs 2 s, x* 10, gate 10.5, l_after 5, l_detour 30)."""


def report(
    cycle: int,
    fss: Sequence[float],
    fp: float,
    *,
    c_exp: float = 0.0,
    cycle_time: float = 1.0,
    c_new: float = 50.0,
    c_fp: float = 60.0,
    p_star: float | None = None,
    exhausted: bool = False,
    episode: int = 1,
    origin: float = 0.0,
) -> CycleReport:
    """A report; p* defaults to the first FSS point, min C_new to inf for an empty FSS."""
    return cycle_report(
        cycle,
        fss,
        fp,
        c_exp_next=c_exp,
        cycle_time=cycle_time,
        min_c_new=c_new,
        c_fp_star=c_fp,
        p_star=p_star,
        exhausted=exhausted,
        episode=episode,
        origin=origin,
    )


def E(event: str, **fields: Any) -> dict[str, Any]:  # noqa: N802  (reads like a trace line)
    """One expected trace event."""
    return {"event": event, **fields}
