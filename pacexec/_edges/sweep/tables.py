"""The sweep's figures as text: the terminal's two tables and the per-p CSV file."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

from .aggregation import SweepPoint
from .confidence import CONTROL_MIN_SAMPLES

__all__ = ["format_table", "write_csv"]


def write_csv(points: Sequence[SweepPoint], strategies: Sequence[str], path: Path) -> None:
    """One row per p: per strategy the plain mean and its 95% CI half-width, the controlled
    mean (:attr:`SweepPoint.controlled`) and its half-width, and the ratio to the optimal
    reference with its half-width; then the paired saving (sequential - parallel) and faults."""
    header = ["p", "samples", "optimal_cost"]
    for s in strategies:
        header += [f"{s}_mean", f"{s}_ci95", f"{s}_cv_mean", f"{s}_cv_ci95"]
        header += [f"{s}_ratio", f"{s}_ratio_ci95"]
    header += ["saved_mean", "saved_ci95", "faults"]
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(header)
        for pt in points:
            row: list[object] = [f"{pt.p:g}", pt.n, f"{pt.optimal_cost:.6f}"]
            for s in strategies:
                m, c, r = pt.mission_time[s], pt.controlled[s], pt.ratio_to_optimal(s)
                row += [f"{m.mean:.6f}", f"{m.half_width:.6f}", f"{c.mean:.6f}"]
                row += [f"{c.half_width:.6f}", f"{r.mean:.6f}", f"{r.half_width:.6f}"]
            saved = pt.saved
            row += [f"{saved.mean:.6f}", f"{saved.half_width:.6f}"] if saved else ["", ""]
            row.append(pt.faults)
            writer.writerow(row)


def format_table(points: Sequence[SweepPoint], strategies: Sequence[str]) -> str:
    """Two blocks: mean mission times (95% CI) with the paired saving; ratios to optimal."""
    has_saved = all(pt.saved is not None for pt in points)
    head = f"{'p':>5} {'optimal':>8}" + "".join(f" {s:>15}" for s in strategies)
    lines = [
        "mean mission time [s] ± 95% CI",
        head + (f" {'saved seq-par':>15}" if has_saved else ""),
    ]
    for pt in points:
        line = f"{pt.p:>5g} {pt.optimal_cost:>8.2f}"
        for s in strategies:
            m = pt.mission_time[s]
            line += f" {m.mean:>8.2f} ±{m.half_width:>5.2f}"
        if pt.saved is not None:
            line += f" {pt.saved.mean:>8.2f} ±{pt.saved.half_width:>5.2f}"
        if pt.faults:
            line += f"  [{pt.faults} faults]"
        lines.append(line)
    lines += [
        "",
        "mean mission time / optimal reference ± 95% CI (passability as control variate from "
        f"{CONTROL_MIN_SAMPLES} worlds a p on)",
        f"{'p':>5}" + "".join(f" {s:>15}" for s in strategies),
    ]
    for pt in points:
        ratios = (pt.ratio_to_optimal(s) for s in strategies)
        lines.append(
            f"{pt.p:>5g}" + "".join(f" {r.mean:>8.4f} ±{r.half_width:>5.3f}" for r in ratios)
        )
    return "\n".join(lines)
