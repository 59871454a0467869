"""A plain recursive evaluator of plan trees: the slow oracle for :mod:`.forest`.

Written independently of the vectorised code: Python floats, loops and :func:`math.erfc`, in
measurement units (z) rather than the vectorised code's standardised margins, one (bin, action)
at a time. It follows docs/model.md (section 2) and the choices listed in
:mod:`pacexec._planning.plans.forest` (ties keep x*, then the nearest point; bins that carry no
probability sit at their midpoint; reach below ``min_reach`` closes a node).

- :func:`reference_candidate_costs` builds the greedy plan tree of one candidate first
  observation point and returns its C_temp after 0, 1, ..., ``depth`` refinement steps.
- - :func:`reference_plan_cost` evaluates an exported :class:`~.forest.Plan` from its structure
  alone (observation points and bin order), recomputing every probability and belief.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..._model.classification import classify_arrays
from ..._model.world import World
from ..predictor import ImprovementPredictor, UpperBoundPredictor
from ..settings import PlannerSettings
from .forest import DEFAULT_MIN_GAIN, Plan, PlanHallway, PlanObservation

__all__ = ["reference_candidate_costs", "reference_plan_cost", "simulate_plan"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

_SQRT2 = math.sqrt(2.0)


def _cdf(x: float) -> float:
    return 0.5 * math.erfc(-x / _SQRT2)


def _pdf(x: float) -> float:
    return math.exp(-0.5 * x * x) / math.sqrt(2.0 * math.pi)


def _cdf_diff(a: float, b: float) -> float:
    """Phi(b) - Phi(a) for a <= b, taken on the side of the tail that keeps precision."""
    if a + b > 0.0:
        return max(_cdf(-a) - _cdf(-b), 0.0)
    return max(_cdf(b) - _cdf(a), 0.0)


@dataclass(frozen=True)
class _Observed:
    p_pass: float
    p_imp: float
    p_unknown: float
    s_post: float
    weights: list[float]
    means: list[float]  # posterior means at the bins' conditional means of z
    z_lo: float
    z_hi: float


class _Model:
    def __init__(self, world: World, settings: PlannerSettings | None) -> None:
        self.w = world
        self.settings = PlannerSettings() if settings is None else settings
        self.grid = [float(v) for v in self.settings.grid(world)]
        self.n = len(self.grid)

    def noise(self, x: float) -> float:
        dist = self.w.x_star - x
        return self.w.vision_a * dist**self.w.vision_n if dist > 0 else 0.0

    def pass_(self, x: float) -> float:
        return (self.w.x_gate - x + self.w.l_after) / self.w.v_max

    def detour(self, x: float) -> float:
        return (x - self.w.x0 + self.w.l_detour) / self.w.v_max

    def feasible(self, x: float, p: float) -> float:
        xs = self.w.x_star
        return (
            (xs - x) / self.w.v_max
            + self.w.t_obs
            + p * self.pass_(xs)
            + (1.0 - p) * self.detour(xs)
        )

    def takes_hallway(self, x: float, mu: float, sigma: float) -> bool:
        """Whether a state at x with belief N(mu, sigma^2) that makes no further noisy look
        takes the hallway rather than going on to x* (strictly cheaper, where allowed)."""
        return self.w.detour_now and self.detour(x) < self.feasible(x, self.p_of(mu, sigma))

    def p_of(self, mu: float, sigma: float) -> float:
        return _cdf((mu - self.w.robot_width) / sigma)

    def observe(self, x: float, mu: float, sigma: float) -> _Observed:
        """Observing at x < x* from N(mu, sigma^2): outcomes and the K bins of 'unknown'."""
        w, k, kb = self.w.robot_width, self.w.k, self.settings.n_bins
        s = self.noise(x)
        var_post = 1.0 / (1.0 / sigma**2 + 1.0 / s**2)
        s_post = math.sqrt(var_post)
        z_hi = s**2 * ((w + k * s_post) / var_post - mu / sigma**2)
        z_lo = s**2 * ((w - k * s_post) / var_post - mu / sigma**2)
        pred = math.sqrt(sigma**2 + s**2)
        lo, hi = (z_lo - mu) / pred, (z_hi - mu) / pred
        p_imp = _cdf(lo)
        p_pass = _cdf(-hi)
        masses: list[float] = []
        means: list[float] = []
        width = (z_hi - z_lo) / kb
        for j in range(kb):
            za, zb = z_lo + j * width, z_lo + (j + 1) * width
            a, b = (za - mu) / pred, (zb - mu) / pred
            mass = _cdf_diff(a, b)
            if mass > 1e-300:
                z_bar = mu + pred * (_pdf(a) - _pdf(b)) / mass
                z_bar = min(max(z_bar, za), zb)
            else:
                z_bar = 0.5 * (za + zb)
            masses.append(mass)
            means.append(var_post * (mu / sigma**2 + z_bar / s**2))
        p_unknown = sum(masses)
        weights = [m / p_unknown for m in masses] if p_unknown > 0 else [1.0 / kb] * kb
        return _Observed(p_pass, p_imp, p_unknown, s_post, weights, means, z_lo, z_hi)

    def open_cost(self, x: float, ob: _Observed) -> float:
        """F of the open node left by observation ``ob`` at x, through its K bins (each bin
        taking the hallway instead, where the world allows it and that is cheaper)."""
        if self.w.detour_now:
            costs = [
                self.detour(x)
                if self.takes_hallway(x, m, ob.s_post)
                else self.feasible(x, self.p_of(m, ob.s_post))
                for m in ob.means
            ]
            if ob.p_unknown <= 0.0:
                return sum(costs) / len(costs)
            return sum(wj * c for wj, c in zip(ob.weights, costs, strict=True))
        p_bar = sum(
            wj * self.p_of(m, ob.s_post) for wj, m in zip(ob.weights, ob.means, strict=True)
        )
        if ob.p_unknown <= 0.0:
            p_bar = 0.5
        return self.feasible(x, min(max(p_bar, 0.0), 1.0))

    def step_cost(self, x_from: float, x_to: float, ob: _Observed, unknown_cost: float) -> float:
        return (
            (x_to - x_from) / self.w.v_max
            + self.w.t_obs
            + ob.p_pass * self.pass_(x_to)
            + ob.p_imp * self.detour(x_to)
            + ob.p_unknown * unknown_cost
        )


class _RNode:
    """An unknown outcome: open, or expanded into K bin states."""

    def __init__(self, i: int, ob: _Observed, reach: float, f: float, pred: float) -> None:
        self.i = i
        self.ob = ob
        self.reach = reach
        self.cost = f
        self.dcp = pred
        self.states: list[_RState] | None = None


class _RAlt:
    """A kept next observation point of a bin state, with its subtree."""

    def __init__(self, a: int, ob: _Observed, child: _RNode) -> None:
        self.a = a
        self.ob = ob
        self.child = child
        self.live = True


class _RState:
    def __init__(self, weight: float, mean: float, f_star: float, alts: list[_RAlt]) -> None:
        self.weight = weight
        self.mean = mean
        self.f_star = f_star
        self.alts = alts  # ascending in x
        self.choice: _RAlt | None = None


def reference_candidate_costs(  # noqa: PLR0917 (a plain function, on purpose)
    world: World,
    origin: float,
    mu: float,
    sigma: float,
    first_index: int,
    depth: int,
    *,
    settings: PlannerSettings | None = None,
    predictor: ImprovementPredictor | None = None,
    min_gain: float = DEFAULT_MIN_GAIN,
) -> list[float]:
    """C_temp of candidate ``first_index`` after 0, 1, ..., ``depth`` refinement steps.

    The candidate observes first at grid point ``first_index`` from N(mu, sigma^2) with the
    robot at ``origin``. A step expands every open node reached with probability at least
    ``settings.min_reach`` that lies under live alternatives only; an expansion evaluates, per
    bin state, every next point from x itself (a look in place) to x* against the child's F and
    keeps the best and every other point whose reach x (best - (q - punk x prediction)) exceeds
    ``min_gain`` x F(root) (the forest's ``max_nodes`` guard is not modelled). After the
    step every cost is backed up and every state's choice and the liveness of its alternatives
    are revised (the rule of :mod:`pacexec._planning.plans.forest`).
    ``predictor`` defaults to the forest's default (dC = 0: greedy trees).
    """
    model = _Model(world, settings)
    min_reach = model.settings.min_reach
    pr = UpperBoundPredictor(0.0) if predictor is None else predictor
    x1 = model.grid[first_index]
    floor = min_gain * model.feasible(origin, model.p_of(mu, sigma))
    # the predictor is queried in the default world's seconds (its learning grid's unit)
    default = World()
    scale = ((world.x_star - world.x0) / world.v_max) / (
        (default.x_star - default.x0) / default.v_max
    )
    if first_index == model.n - 1:
        p = model.p_of(mu, sigma)
        c = (x1 - origin) / world.v_max + world.t_obs + p * model.pass_(x1)
        return [c + (1.0 - p) * model.detour(x1)] * (depth + 1)

    def p_bar(ob: _Observed) -> float:
        if ob.p_unknown <= 0.0:
            return 0.5
        pb = sum(wj * model.p_of(m, ob.s_post) for wj, m in zip(ob.weights, ob.means, strict=True))
        return min(max(pb, 0.0), 1.0)

    def predict(i: int, ob: _Observed, f: float, reach: float) -> float:
        if reach < min_reach:
            return 0.0
        pb = p_bar(ob)
        x = model.grid[i]
        ub = f - (pb * model.pass_(x) + (1.0 - pb) * model.detour(x))
        out = pr.predict(np.array([ub / scale]), np.array([ob.s_post**2]), np.array([pb]))
        return min(max(scale * float(out[0]), 0.0), max(ub, 0.0))

    def new_node(i: int, ob: _Observed, reach: float) -> _RNode:
        f = model.open_cost(model.grid[i], ob)
        return _RNode(i, ob, reach, f, predict(i, ob, f, reach))

    def expand(node: _RNode) -> None:
        x = model.grid[node.i]
        ob = node.ob
        states: list[_RState] = []
        for wj, m in zip(ob.weights, ob.means, strict=True):
            f_star = model.feasible(x, model.p_of(m, ob.s_post))
            if world.detour_now:  # or the hallway from where the state stands
                f_star = min(f_star, model.detour(x))
            evaluated = []
            best = f_star
            for a in range(node.i, model.n - 1):
                ob2 = model.observe(model.grid[a], m, ob.s_post)
                q = model.step_cost(x, model.grid[a], ob2, model.open_cost(model.grid[a], ob2))
                evaluated.append((a, ob2, q))
                best = min(best, q)
            chosen = next((a for a, _, q in evaluated if q == best and q < f_star), None)
            alts = []
            reach_s = node.reach * wj
            for a, ob2, q in evaluated:
                child = new_node(a, ob2, reach_s * ob2.p_unknown)
                gain = best - (q - ob2.p_unknown * child.dcp)
                if a == chosen or (gain > 0.0 and reach_s * gain > floor):
                    alts.append(_RAlt(a, ob2, child))
            states.append(_RState(wj, m, f_star, alts))
        node.states = states

    def step(node: _RNode) -> None:
        if node.states is None:
            if node.reach >= min_reach:
                expand(node)
            return
        for st in node.states:
            for alt in st.alts:
                if alt.live:
                    step(alt.child)

    def backup(node: _RNode) -> None:
        if node.states is None:
            return
        x = model.grid[node.i]
        cost = dcp = 0.0
        for st in node.states:
            value, choice = st.f_star, None
            refined_min = st.f_star
            qs = []
            for alt in st.alts:
                backup(alt.child)
                q = model.step_cost(x, model.grid[alt.a], alt.ob, alt.child.cost)
                refined = q - alt.ob.p_unknown * alt.child.dcp
                qs.append((q, refined))
                if alt.live:
                    if q < value:
                        value, choice = q, alt
                    refined_min = min(refined_min, refined)
            reach_s = node.reach * st.weight
            for alt, (_, refined) in zip(st.alts, qs, strict=True):
                gain = value - refined
                alt.live = alt.live and (alt is choice or (gain > 0.0 and reach_s * gain > floor))
            st.choice = choice
            cost += st.weight * value
            dcp += st.weight * max(value - refined_min, 0.0)
        node.cost = min(node.cost, cost)
        node.dcp = dcp

    ob = model.observe(x1, mu, sigma)
    root = new_node(first_index, ob, ob.p_unknown)
    out = [model.step_cost(origin, x1, ob, root.cost)]
    for _ in range(depth):
        step(root)
        backup(root)
        out.append(min(out[-1], model.step_cost(origin, x1, ob, root.cost)))
    return out


def reference_plan_cost(world: World, plan: Plan, settings: PlannerSettings | None = None) -> float:
    """Expected cost of ``plan`` recomputed from its structure (points and bin order) alone.

    Beliefs and probabilities stored in the plan are ignored: the root belief is the plan
    root's, and every later belief follows from the observation points by the model.
    """
    model = _Model(world, settings)

    def cost(node: PlanObservation | PlanHallway, x_from: float, mu: float, sigma: float) -> float:
        x = node.x
        if isinstance(node, PlanHallway):
            return (x - x_from) / world.v_max + model.detour(x)
        if node.unknown is None:  # x*: exact
            p = model.p_of(mu, sigma)
            return (
                (x - x_from) / world.v_max
                + world.t_obs
                + p * model.pass_(x)
                + (1.0 - p) * model.detour(x)
            )
        ob = model.observe(x, mu, sigma)
        if node.unknown.bins is None:
            unknown = model.open_cost(x, ob)
        else:
            unknown = sum(
                wj * cost(b.next, x, m, ob.s_post)
                for wj, m, b in zip(ob.weights, ob.means, node.unknown.bins, strict=True)
            )
        return model.step_cost(x_from, x, ob, unknown)

    return cost(plan.root, plan.origin, plan.root.belief.mu, plan.root.belief.sigma)


def simulate_plan(
    world: World,
    plan: Plan,
    rng: np.random.Generator,
    n_missions: int,
    *,
    truth_at_gate: bool = False,
    settings: PlannerSettings | None = None,
) -> FloatArray:
    """Costs [s] of ``n_missions`` seeded Monte Carlo missions that follow ``plan``.

    Semantics: the width w is drawn from the plan root's belief; a hallway leaf pays
    detour(x) from where it stands, with no look; an observation at x < x*
    returns z = w + e, e ~ N(0, s(x)^2), and the robot keeps the **true** posterior (exact
    Bayes over all its measurements) and classifies by it as the executive does
    (:func:`~pacexec._model.classification.classify_arrays`). Passable pays pass(x),
    impassable detour(x). Unknown: at an open node the robot goes to x* and measures exactly
    (pass(x*) if w > W, else detour(x*)), or, where the world allows it, takes the hallway
    from x when the plan's bin (of ``settings``' K) that z falls in says so;
    at an expanded node it follows the bin of the plan's unknown interval [z_lo, z_hi] that z
    falls in (clamped to the first or last bin when the true classification is unknown but z
    lies outside the plan's interval). At x* the measurement is exact.

    With ``truth_at_gate`` the true width decides at the gate: a robot that believed
    "passable" while w <= W finds out there and detours from the gate
    ((x_gate - x)/v + detour(x_gate)); a wrong "impassable" still detours.
    """
    model = _Model(world, settings)
    w_true = rng.normal(plan.root.belief.mu, plan.root.belief.sigma, n_missions)
    mu = np.full(n_missions, plan.root.belief.mu)
    var = np.full(n_missions, plan.root.belief.sigma**2)
    total = np.zeros(n_missions)
    v, width = world.v_max, world.robot_width
    pass_star = (world.x_gate - world.x_star + world.l_after) / v
    det_star = (world.x_star - world.x0 + world.l_detour) / v
    gate_detour = (world.x_gate - world.x0 + world.l_detour) / v

    def pay_pass(idx: IntArray, x: float) -> None:
        cost = np.full(idx.size, (world.x_gate - x + world.l_after) / v)
        if truth_at_gate:
            wrong = w_true[idx] <= width
            cost[wrong] = (world.x_gate - x) / v + gate_detour
        total[idx] += cost

    def exact(idx: IntArray) -> None:
        total[idx] += np.where(w_true[idx] > width, pass_star, det_star)

    def visit(node: PlanObservation | PlanHallway, idx: IntArray, x_from: float) -> None:
        if idx.size == 0:
            return
        x = node.x
        if isinstance(node, PlanHallway):  # no look: the hallway from x
            total[idx] += (x - x_from) / v + model.detour(x)
            return
        total[idx] += (x - x_from) / v + world.t_obs
        dist = world.x_star - x
        s = world.vision_a * dist**world.vision_n if dist > 0 else 0.0
        if s == 0.0 or node.unknown is None:
            exact(idx)
            return
        z = w_true[idx] + s * rng.standard_normal(idx.size)
        var1 = 1.0 / (1.0 / var[idx] + 1.0 / s**2)
        mu1 = var1 * (mu[idx] / var[idx] + z / s**2)
        mu[idx], var[idx] = mu1, var1
        passable, impassable = classify_arrays(world, mu1, np.sqrt(var1))
        pay_pass(idx[passable], x)
        total[idx[impassable]] += (x - world.x0 + world.l_detour) / v
        unknown = ~(passable | impassable)
        rest, z_rest = idx[unknown], z[unknown]
        un = node.unknown
        kb = len(un.bins) if un.bins is not None else model.settings.n_bins
        j = np.floor((z_rest - un.z_lo) / (un.z_hi - un.z_lo) * kb).astype(np.intp)
        np.clip(j, 0, kb - 1, out=j)
        if un.bins is None:  # open: each bin goes on to x*, or takes the hallway if cheaper
            ob = model.observe(x, node.belief.mu, node.belief.sigma)
            hallway = [model.takes_hallway(x, m, ob.s_post) for m in ob.means]
            turn = np.asarray(hallway, dtype=bool)[j]
            total[rest[turn]] += model.detour(x)
            on = rest[~turn]
            total[on] += (world.x_star - x) / v + world.t_obs
            exact(on)
            return
        for b, pb in enumerate(un.bins):
            visit(pb.next, rest[j == b], x)

    visit(plan.root, np.arange(n_missions), plan.origin)
    return total
