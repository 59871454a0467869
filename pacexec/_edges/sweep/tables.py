"""The sweep's figures as text: the terminal's two tables and the per-p CSV file."""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from pathlib import Path

from ..outputs import AtomicOutput
from .aggregation import SweepPoint
from .confidence import STRATA, MeanCI

__all__ = ["format_table", "write_csv"]


def write_csv(points: Sequence[SweepPoint], strategies: Sequence[str], path: Path) -> None:
    """One row per p (the README lists the columns): per strategy the stratified mean mission
    time (:attr:`SweepPoint.controlled`, what the tables print and the ratio divides) and its
    95% CI half-width, the plain mean and its half-width, and the ratio to the optimal
    reference with its half-width (``nan`` when a stratum has no world); then the paired saving
    (sequential - parallel), the faults and the worlds in each stratum; then per strategy the
    mean idle time and its half-width, and per strategy but sequential the paired saving over
    sequential and its half-width (when sequential ran)."""
    header = ["p", "samples", "optimal_cost"]
    for s in strategies:
        header += [f"{s}_stratified_mean", f"{s}_stratified_ci95"]
        header += [f"{s}_plain_mean", f"{s}_plain_ci95", f"{s}_ratio", f"{s}_ratio_ci95"]
    header += ["saved_mean", "saved_ci95", "faults", *(f"n_{name}" for name in STRATA)]
    for s in strategies:
        header += [f"{s}_idle", f"{s}_idle_ci95"]
    versus = _versus(points, strategies)
    for s in versus:
        header += [f"{s}_saved_vs_seq", f"{s}_saved_vs_seq_ci95"]
    with AtomicOutput(path, newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(header)
        for pt in points:
            row: list[object] = [f"{pt.p:g}", pt.n, f"{pt.optimal_cost:.6f}"]
            for s in strategies:
                m, c, r = pt.mission_time[s], pt.controlled[s], pt.ratio_to_optimal(s)
                row += [f"{c.mean:.6f}", f"{c.half_width:.6f}", f"{m.mean:.6f}"]
                row += [f"{m.half_width:.6f}", f"{r.mean:.6f}", f"{r.half_width:.6f}"]
            saved = pt.saved
            row += [f"{saved.mean:.6f}", f"{saved.half_width:.6f}"] if saved else ["", ""]
            row.append(pt.faults)
            row += list(_strata(pt))
            for s in strategies:
                i = pt.idle.get(s)
                row += [f"{i.mean:.6f}", f"{i.half_width:.6f}"] if i else ["", ""]
            for s in versus:
                v = pt.saved_vs_sequential[s]
                row += [f"{v.mean:.6f}", f"{v.half_width:.6f}"]
            writer.writerow(row)


def _versus(points: Sequence[SweepPoint], strategies: Sequence[str]) -> list[str]:
    """The strategies with a paired saving over sequential (all but sequential, if it ran)."""
    return [s for s in strategies if points and s in points[0].saved_vs_sequential]


def _strata(pt: SweepPoint) -> tuple[int, int]:
    strata = next(iter(pt.controlled.values())).strata
    return (0, 0) if strata is None else strata


def format_table(points: Sequence[SweepPoint], strategies: Sequence[str]) -> str:
    """Mean mission times (95% CI) with the paired saving; ratios to optimal; mean idle
    times; each strategy's paired saving over sequential (when it ran).

    Both give the stratified means (:attr:`SweepPoint.controlled`): ``n/a`` where a stratum has
    no world, ``!`` and a warning where a mean lies below the optimum beyond its interval, and
    a note in plain words for each stratum with fewer than two worlds.
    """
    has_saved = all(pt.saved is not None for pt in points)
    head = f"{'p':>5} {'optimal':>8}" + "".join(f" {s:>15}" for s in strategies)
    lines = [
        "mean mission time [s] ± 95% CI",
        head + (f" {'saved seq-par':>15}" if has_saved else ""),
    ]
    for pt in points:
        line = f"{pt.p:>5g} {pt.optimal_cost:>8.2f}"
        for s in strategies:
            m = pt.controlled[s]
            below = pt.below_optimum(s)
            cell = f"{m.mean:>8.2f} ±{m.half_width:>5.2f}" if not m.empty_strata else "n/a"
            line += f"{'!' if below else ' '}{cell:>15}"
        if pt.saved is not None:
            line += f" {pt.saved.mean:>8.2f} ±{pt.saved.half_width:>5.2f}"
        if pt.faults:
            line += f"  [{pt.faults} faults]"
        lines.append(line)
    lines += [
        "(means stratified by the gate's true passability, weights p and 1 - p; the saving is "
        "the paired sample mean)",
        "",
        "mean mission time / optimal reference ± 95% CI (the optimum: the least expected time, "
        "planning free);",
        "worlds: how many sampled were passable/impassable",
        f"{'p':>5}" + "".join(f" {s:>15}" for s in strategies) + f" {'worlds':>9}",
    ]
    notes: list[str] = []
    for pt in points:
        line = f"{pt.p:>5g}"
        for s in strategies:
            r = pt.ratio_to_optimal(s)
            if r.empty_strata:
                line += f" {'n/a':>15}"
                continue
            below = pt.below_optimum(s)
            line += f"{'!' if below else ' '}{r.mean:>8.4f} ±{r.half_width:>5.3f}"
            if below:
                notes.append(
                    f"WARNING: {s} at p {pt.p:g} is {r.mean:.4f} ± {r.half_width:.3f} of the "
                    "optimum, below 1 beyond its 95% CI: a sampling accident (about 1 in 40 "
                    "cells) or a bug"
                )
        n_pass, n_imp = _strata(pt)
        lines.append(line + f" {f'{n_pass}/{n_imp}':>9}")
        notes += _stratum_notes(pt)
    return "\n".join(lines + _idle_and_versus(points, strategies) + notes)


def _idle_and_versus(points: Sequence[SweepPoint], strategies: Sequence[str]) -> list[str]:
    """The mean idle times, and each strategy's paired saving over sequential (plain means)."""
    lines: list[str] = []
    if points and all(pt.idle for pt in points):
        title = "mean idle time [s] (robot standing while planning)"
        lines += _block(title, points, strategies, lambda pt, s: pt.idle[s])
    versus = _versus(points, strategies)
    if versus:
        title = "time saved over sequential [s], paired ± 95% CI"
        lines += _block(title, points, versus, lambda pt, s: pt.saved_vs_sequential[s])
    return lines


def _block(
    title: str,
    points: Sequence[SweepPoint],
    names: Sequence[str],
    cell: Callable[[SweepPoint, str], MeanCI],
) -> list[str]:
    """A titled table: one row a p, one ``mean ± half-width`` column a name."""
    lines = ["", title, f"{'p':>5}" + "".join(f" {s:>15}" for s in names)]
    for pt in points:
        values = (cell(pt, s) for s in names)
        lines.append(
            f"{pt.p:>5g}" + "".join(f" {v.mean:>8.2f} ±{v.half_width:>5.2f}" for v in values)
        )
    return lines


def _stratum_notes(pt: SweepPoint) -> list[str]:
    """Plain words for a stratum without a world, or with one only (no interval then)."""
    counts = dict(zip(STRATA, _strata(pt), strict=True))
    weight = {"passable": pt.p, "impassable": 1.0 - pt.p}
    notes = []
    for name, count in counts.items():
        if count == 0:
            notes.append(
                f"p {pt.p:g}: no {name} world among the {pt.n} sampled (each is {name} with "
                f"probability {weight[name]:.2f}): no unbiased ratio (n/a); sample more worlds"
            )
        elif count == 1:
            notes.append(
                f"p {pt.p:g}: one {name} world only: its spread, and so the interval, is "
                "unknown (± inf); sample more worlds"
            )
    return notes
