"""Expanding open nodes of plan trees: new bin states, kept alternatives and open nodes.

Split out of :mod:`pacexec._planning.plans.forest`: one chunk of an expansion step, the part of the
rule that decides, at expansion, which next points of each bin state are kept (the best one and
those whose predicted gain passes the ``min_gain`` test, within the ``max_nodes`` guard).

When the predictor also bounds its predictions (:class:`~.predictor.BoundedPredictor`), the
next points whose gain fails the test even with that bound are dropped before the (costly)
predictions: they would not be kept, so what is kept is the same, only found faster.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from ..predictor import BoundedPredictor, ImprovementPredictor
from .kernel import (
    Tables,
    candidate_rows,
    dc_upper_bound,
    evaluate,
    observe_from,
    safe_ratio,
    split_bins,
)
from .rows import AltRows, NodeRows, StateRows, extend_rows

__all__ = ["Predict", "expand_chunk", "prediction_bound"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: Predicted one-step improvement of new open nodes from (xi, F, p_bar, s_post, reach).
Predict = Callable[[IntArray, FloatArray, FloatArray, FloatArray, FloatArray], FloatArray]


def prediction_bound(
    t: Tables, predictor: ImprovementPredictor, time_scale: float, min_reach: float
) -> Predict | None:
    """An upper bound of the forest's predictions (``PlanForest._predict``, same arguments),
    or None when ``predictor`` gives no bound: the predictor's bound through the same time
    scale and clip (each step is monotone in the prediction); NaN counts as no bound."""
    if not isinstance(predictor, BoundedPredictor):
        return None
    bounded: BoundedPredictor = predictor

    def bound(
        xi: IntArray, f: FloatArray, p_bar: FloatArray, s_post: FloatArray, reach: FloatArray
    ) -> FloatArray:
        out = np.zeros(xi.size)
        ok = np.flatnonzero(reach >= min_reach)
        if ok.size:
            dc_ub = dc_upper_bound(t, xi[ok], f[ok], p_bar[ok])
            raw = np.asarray(
                bounded.prediction_bound(dc_ub / time_scale, s_post[ok] ** 2, p_bar[ok]),
                dtype=np.float64,
            )
            ub = np.clip(time_scale * raw, 0.0, np.maximum(dc_ub, 0.0))
            out[ok] = np.where(np.isnan(ub), np.inf, ub)
        return out

    return bound


def expand_chunk(
    t: Tables,
    nodes: NodeRows,
    states: StateRows,
    alts: AltRows,
    sel: IntArray,
    *,
    predict: Predict,
    bound: Predict | None = None,
    safe_kill: bool = False,
    min_reach: float,
    gain_floor: float,
    max_nodes: int,
) -> FloatArray:
    """Expand the open nodes ``sel``: their states, kept alternatives and new open nodes;
    returns each node's one-step improvement."""
    k_bins = t.k_bins
    n_nodes = sel.size
    xi = nodes.xi[sel]
    s_post = nodes.s_post[sel]
    split = split_bins(t, nodes.d[sel], nodes.r[sel])
    weight = split.mass / np.where(split.p_unknown > 0.0, split.p_unknown, 1.0)[:, None]
    weight[split.p_unknown <= 0.0] = 1.0 / k_bins
    y = split.y_bar  # (N, K) states' standardised margins
    f_look = t.feasible_at(xi[:, None], ndtr(y))  # cost of going to x*
    # a state's fallback: F, or the hallway where it stands (docs/model.md section 10); the
    # node's F is their weighted sum (kernel.open_feasible), so expansion never makes it worse
    f_star = t.without_looking(xi[:, None], f_look)
    ev = evaluate(t, xi, s_post, y, f_star)
    best = ev.best.reshape(n_nodes, k_bins)
    improvement = np.sum(weight * np.maximum(f_star - best, 0.0), axis=1)

    # the alternatives kept: the chosen one, and those whose predicted refined cost can
    # still beat the state's best (C_new < C_best, as the root's FSS)
    pair_reach = (nodes.reach[sel][:, None] * weight).ravel()
    is_choice = np.zeros(ev.cost.size, dtype=bool)
    is_choice[ev.first[ev.first >= 0]] = True
    rows = candidate_rows(t, ev, pair_reach, is_choice, min_reach=min_reach, gain_floor=gain_floor)
    pair = ev.pair_of[rows]
    act = ev.action[rows]
    cost_r, punk_r = ev.cost[rows], ev.punk[rows]
    reach_r = pair_reach[pair] * punk_r
    p_bar_r = safe_ratio(ev.spb[rows], punk_r)
    f_r = ev.f_child[rows]
    parent_s = s_post[pair // k_bins]
    y_c = y.ravel()[pair]
    d_c, r_c, s2 = observe_from(t, y_c, parent_s, act)
    if bound is not None:  # drop the other points whose gain fails even with the bound
        alt = np.flatnonzero(~is_choice[rows])
        ub = bound(act[alt], f_r[alt], p_bar_r[alt], s2[alt], reach_r[alt])
        gain_ub = ev.best[pair[alt]] - cost_r[alt] + punk_r[alt] * ub
        may = np.ones(rows.size, dtype=bool)
        may[alt] = (gain_ub > 0.0) & (pair_reach[pair[alt]] * gain_ub > gain_floor)
        rows, pair, act, cost_r, punk_r, reach_r = (
            rows[may],
            pair[may],
            act[may],
            cost_r[may],
            punk_r[may],
            reach_r[may],
        )
        p_bar_r, f_r, parent_s, y_c, d_c, r_c, s2 = (
            p_bar_r[may],
            f_r[may],
            parent_s[may],
            y_c[may],
            d_c[may],
            r_c[may],
            s2[may],
        )
    pred = predict(act, f_r, p_bar_r, s2, reach_r)
    may_gain = np.maximum(dc_upper_bound(t, act, f_r, p_bar_r), 0.0) if safe_kill else pred
    gain = ev.best[pair] - cost_r + punk_r * may_gain
    score = pair_reach[pair] * gain
    worth = ~is_choice[rows] & (gain > 0.0) & (score > gain_floor)
    budget = max_nodes - nodes.cand.size - int(np.count_nonzero(is_choice[rows]))
    if np.count_nonzero(worth) > max(budget, 0):  # the guard: the best alternatives only
        idx = np.flatnonzero(worth)
        best_first = idx[np.lexsort((idx, -score[idx]))]
        worth[best_first[max(budget, 0) :]] = False
    keep = is_choice[rows] | worth
    rows, pair, act = rows[keep], pair[keep], act[keep]
    cost_r, punk_r, reach_r, p_bar_r, f_r = (
        cost_r[keep],
        punk_r[keep],
        reach_r[keep],
        p_bar_r[keep],
        f_r[keep],
    )
    parent_s, y_c, d_c, r_c, s2, pred = (
        parent_s[keep],
        y_c[keep],
        d_c[keep],
        r_c[keep],
        s2[keep],
        pred[keep],
    )
    n_kept = rows.size

    base_n = nodes.cand.size
    base_s = states.node.size
    base_a = alts.state.size
    n_alt = np.bincount(pair, minlength=n_nodes * k_bins).astype(np.intp)
    extend_rows(
        states,
        StateRows(
            node=np.repeat(sel, k_bins),
            weight=weight.ravel(),
            y=y.ravel().copy(),
            f_star=f_star.ravel(),
            value=ev.best.copy(),
            choice=np.full(n_nodes * k_bins, -1, dtype=np.intp),
            dcs=np.zeros(n_nodes * k_bins),
            alt0=base_a + np.cumsum(n_alt) - n_alt,
            n_alt=n_alt,
        ),
    )
    extend_rows(
        alts,
        AltRows(
            state=base_s + pair,
            action=act,
            const=cost_r - punk_r * f_r,
            punk=punk_r,
            child=base_n + np.arange(n_kept, dtype=np.intp),
            q=cost_r,
            live=np.ones(n_kept, dtype=bool),
        ),
    )
    parent = sel[pair // k_bins]
    extend_rows(
        nodes,
        NodeRows(
            cand=nodes.cand[parent],
            xi=act,
            mu=t.width + parent_s * y_c,
            sigma=parent_s,
            s_post=s2,
            d=d_c,
            r=r_c,
            reach=reach_r,
            f=f_r,
            p_bar=p_bar_r,
            depth=nodes.depth[parent] + 1,
            pred=pred,
            state0=np.full(n_kept, -1, dtype=np.intp),
            cost=f_r.copy(),
            dcp=pred.copy(),
            active=np.ones(n_kept, dtype=bool),
            in_sol=np.zeros(n_kept, dtype=bool),
        ),
    )
    nodes.state0[sel] = base_s + k_bins * np.arange(n_nodes, dtype=np.intp)
    return np.asarray(improvement, dtype=np.float64)
