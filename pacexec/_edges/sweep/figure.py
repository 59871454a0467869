"""The sweep's chart: the paper's Fig. 12 and each strategy's distance from the optimal plan."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..outputs import save_figure
from ..plot import require_matplotlib
from .aggregation import SweepPoint
from .confidence import MeanCI

__all__ = ["plot_saving"]


def plot_saving(points: Sequence[SweepPoint], path: Path, *, title: str | None = None) -> Path:
    """Fig. 12: the time saved by parallel over sequential against p, with the reference gap.

    Left: the paired saving (95% CI; hiding's too, when it ran) and ``sequential - optimal``
    (the controlled mean), about the most a scheduler could save over the sequential method.
    Right: each strategy's mean mission time over the optimal reference
    (:meth:`SweepPoint.ratio_to_optimal`). Drawn on a :class:`matplotlib.figure.Figure`
    (pyplot's state is left alone).
    """
    matplotlib = require_matplotlib()
    fig = matplotlib.figure.Figure(figsize=(10, 4), layout="constrained")
    ax_saved, ax_ratio = fig.subplots(1, 2)
    p = [pt.p for pt in points]
    strategies = list(points[0].mission_time)
    if all(pt.saved is not None for pt in points):
        saved = [pt.saved for pt in points if pt.saved is not None]
        _saving(ax_saved, p, saved, "o", "saved: sequential − parallel (95% CI)")
        if all("hiding" in pt.saved_vs_sequential for pt in points):
            hiding = [pt.saved_vs_sequential["hiding"] for pt in points]
            _saving(ax_saved, p, hiding, "s", "saved: sequential − hiding (95% CI)")
        gap = [pt.controlled["sequential"].mean - pt.optimal_cost for pt in points]
        ax_saved.plot(p, gap, "k--", lw=1, label="sequential − optimal (the most to save)")
        ax_saved.axhline(0.0, color="0.5", lw=0.6)
    ax_saved.set(xlabel="initial p_passable", ylabel="time [s]", title="Time saved (Fig. 12)")
    ax_saved.grid(alpha=0.3)
    ax_saved.legend(fontsize=8)
    styles = ("o-", "s--", "^-", "x:", "d-.")
    for i, strategy in enumerate(strategies):
        ratios = [pt.ratio_to_optimal(strategy) for pt in points]
        ax_ratio.errorbar(
            p,
            [r.mean for r in ratios],
            yerr=[r.half_width for r in ratios],
            fmt=styles[i % len(styles)],
            ms=3.5,
            lw=1.1,
            capsize=2,
            mfc="none",
            label=strategy,
        )
    ax_ratio.axhline(1.0, color="k", lw=0.8)
    ax_ratio.set(
        xlabel="initial p_passable",
        ylabel="mean mission time / optimal",
        title="Distance from the limit (1 = optimal plan)",
    )
    ax_ratio.grid(alpha=0.3)
    ax_ratio.legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)


def _saving(ax: Any, p: list[float], values: Sequence[MeanCI], marker: str, label: str) -> None:
    """One paired saving against p, with its 95% CI as error bars."""
    ax.errorbar(
        p,
        [v.mean for v in values],
        yerr=[v.half_width for v in values],
        marker=marker,
        ms=4,
        capsize=3,
        label=label,
    )
