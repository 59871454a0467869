"""Backing costs and predicted improvements up plan trees: the revision step of the rule.

Split out of :mod:`pacexec._planning.plans.forest`, whose docstring states the rule: after every
expansion step, bottom-up over depth, each alternative's q, each bin state's value and choice,
each expanded node's cost and dC are recomputed, and alternatives that fail the gain test die.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .kernel import Tables, informed_cost
from .rows import AltRows, NodeRows, StateRows

__all__ = ["backup_trees"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]


def backup_trees(
    nodes: NodeRows,
    states: StateRows,
    alts: AltRows,
    *,
    k_bins: int,
    chosen: BoolArray | None,
    gain_floor: float,
    bounds: Tables | None = None,
) -> None:
    """Back costs up the trees of the ``chosen`` candidates, revise choices and liveness.

    Bottom-up over depth: q(alt) = const + punk cost(child); value(state) = min of x* and
    the live alternatives' q (ties keep x*, then the nearest point); the chosen one stays
    live, another stays live while reach(state) x (value - (q - punk dC(child))) exceeds
    ``min_gain`` x F(root); cost(node) = sum_j w_j value_j (never above its previous
    cost); dC(node) = sum_j w_j (value_j - min(x*, q - punk dC(child) over live
    alternatives)). Then top-down: which nodes lie under live alternatives (refined next)
    and under chosen ones (the plans). Only nodes under live alternatives can change (a
    dead alternative never lives again), so only they are visited. With ``bounds`` (the
    world's tables; ``PlanForest(safe_kill=True)``) the test puts the child's
    :func:`~.kernel.informed_cost`, a lower bound, in place of q - punk dC(child).
    """
    dirty = (nodes.state0 >= 0) & nodes.active
    if chosen is not None:
        dirty &= chosen[nodes.cand]
    e_all = np.flatnonzero(dirty)
    if e_all.size:
        e_lvl = nodes.depth[e_all]
        st_all = (nodes.state0[e_all][:, None] + np.arange(k_bins)).ravel()
        st_lvl = np.repeat(e_lvl, k_bins)
        a_all = np.flatnonzero(dirty[states.node[alts.state]])
        a_lvl = nodes.depth[states.node[alts.state[a_all]]]
        e_order = np.argsort(e_lvl, kind="stable")
        s_order = np.lexsort((st_all, st_lvl))
        a_order = np.argsort(a_lvl, kind="stable")
        top = int(e_lvl.max())
        levels = np.arange(top + 2)
        e_cut = np.searchsorted(e_lvl[e_order], levels)
        s_cut = np.searchsorted(st_lvl[s_order], levels)
        a_cut = np.searchsorted(a_lvl[a_order], levels)
        e_sorted, s_sorted, a_sorted = e_all[e_order], st_all[s_order], a_all[a_order]
        for level in range(top, -1, -1):
            _backup_level(
                nodes,
                states,
                alts,
                a_sorted[a_cut[level] : a_cut[level + 1]],
                s_sorted[s_cut[level] : s_cut[level + 1]],
                e_sorted[e_cut[level] : e_cut[level + 1]],
                k_bins=k_bins,
                gain_floor=gain_floor,
                bounds=bounds,
            )
        for level in range(top + 1):  # top-down
            a = a_sorted[a_cut[level] : a_cut[level + 1]]
            parent = states.node[alts.state[a]]
            child = alts.child[a]
            nodes.active[child] = nodes.active[parent] & alts.live[a]
            nodes.in_sol[child] = nodes.in_sol[parent] & (states.choice[alts.state[a]] == a)


def _backup_level(  # noqa: PLR0917 (the level's rows, positionally as they are sliced)
    nodes: NodeRows,
    states: StateRows,
    alts: AltRows,
    a: IntArray,
    st: IntArray,
    e: IntArray,
    *,
    k_bins: int,
    gain_floor: float,
    bounds: Tables | None,
) -> None:
    child = alts.child[a]
    q = alts.const[a] + alts.punk[a] * nodes.cost[child]
    alts.q[a] = q
    live = alts.live[a]
    refined = q - alts.punk[a] * nodes.dcp[child]
    value = states.f_star[st].copy()
    pv = value.copy()
    choice = np.full(st.size, -1, dtype=np.intp)
    na = states.n_alt[st]
    has = na > 0
    if a.size:
        starts = (np.cumsum(na) - na)[has]
        lq = np.where(live, q, np.inf)
        seg_min = np.minimum.reduceat(lq, starts)
        where_min = np.where(
            lq == np.repeat(seg_min, na[has]), np.arange(a.size, dtype=np.intp), a.size
        )
        at = np.minimum.reduceat(where_min, starts)
        idx = np.flatnonzero(has)
        better = seg_min < value[idx]
        value[idx[better]] = seg_min[better]
        choice[idx[better]] = a[at[better]]
        live_refined = np.where(live, refined, np.inf)
        pv[idx] = np.minimum(pv[idx], np.minimum.reduceat(live_refined, starts))
        v_alt = np.repeat(value[idx], na[has])
        ch_alt = np.repeat(choice[idx], na[has])
        s_reach = np.repeat(nodes.reach[states.node[st[idx]]] * states.weight[st[idx]], na[has])
        # the kill test: what the alternative may still become, predicted, or bounded below
        # with the world's ``bounds`` (the safe rule: the child's cost with the truth known)
        may = (
            refined
            if bounds is None
            else alts.const[a]
            + alts.punk[a] * informed_cost(bounds, nodes.xi[child], nodes.p_bar[child])
        )
        gain = v_alt - may
        worth = (gain > 0.0) & (s_reach * gain > gain_floor)
        alts.live[a] = live & ((ch_alt == a) | worth)
    states.value[st] = value
    states.choice[st] = choice
    states.dcs[st] = np.maximum(value - pv, 0.0)
    if e.size:
        rows = nodes.state0[e][:, None] + np.arange(k_bins)
        w = states.weight[rows]
        nodes.cost[e] = np.minimum(nodes.cost[e], np.sum(w * states.value[rows], axis=1))
        nodes.dcp[e] = np.sum(w * states.dcs[rows], axis=1)
