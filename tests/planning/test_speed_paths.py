"""The planner's fast paths give exactly what the plain ones give: the predictor's bound (never
below a prediction, so the rows it drops are never kept), the bins-major K-bin split with reused
buffers, and a forest refined with the bound against one refined without it."""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
import pytest
from scipy.special import ndtr

from pacexec._model import World
from pacexec._planning import (
    DataSet,
    KnnPredictor,
    PlanForest,
    PlannerSettings,
    UpperBoundPredictor,
    default_predictor,
)
from pacexec._planning.plans import kernel as plan_kernel
from pacexec._planning.plans.kernel import Split, SplitWork, Tables, evaluate, split_bins
from pacexec._planning.predictor import BOUND_CELLS, BoundedPredictor, ImprovementPredictor

from .predictor_support import random_data

FloatArray = np.ndarray


class PlainPredictor:
    """The wrapped predictor's predictions without its bound (the forest's plain path)."""

    def __init__(self, inner: ImprovementPredictor) -> None:
        self.inner = inner

    def predict(self, dc_ub: FloatArray, sigma2: FloatArray, p: FloatArray) -> FloatArray:
        return self.inner.predict(dc_ub, sigma2, p)


class TestPredictionBound:
    @pytest.mark.parametrize("k", [1, 5, 10])
    def test_the_bound_is_never_below_the_prediction(self, k: int) -> None:
        rng = np.random.default_rng(7)
        data = random_data(rng, 4000)
        pred = KnnPredictor(data, k=k)
        # queries spread over and beyond the data, the data points themselves (exact ties)
        query = random_data(rng, 20000)
        dc = np.concatenate([query.dc_ub * rng.uniform(0.0, 1.5, query.dc_ub.size), data.dc_ub])
        s2 = np.concatenate([query.sigma2 * rng.uniform(0.0, 1.5, query.sigma2.size), data.sigma2])
        p = np.concatenate([query.p, data.p])
        got = pred.prediction_bound(dc, s2, p)
        want = pred.predict(dc, s2, p)
        assert np.all(got >= want)
        assert np.all(got >= 0.0)
        assert np.all(got <= np.maximum(dc, 0.0))
        # and it is a useful bound: well below dC_ub for most queries
        assert np.mean(got < 0.9 * dc) > 0.5

    def test_duplicated_nodes_empty_and_small_sets_are_bounded(self) -> None:
        rng = np.random.default_rng(3)
        base = random_data(rng, 300, p_range=(0.0, 0.3))
        tiny = random_data(rng, 3, p_range=(0.9, 1.0))
        data = DataSet.concat([base, base, tiny], {"source": "test"})  # every node twice
        pred = KnnPredictor(data)
        query = random_data(rng, 5000)
        dc, s2, p = query.dc_ub, query.sigma2, query.p
        assert np.all(pred.prediction_bound(dc, s2, p) >= pred.predict(dc, s2, p))
        # the centres and the borders of every cell of every set (and one cell off the grid)
        grid = pred._bound_grid()
        coords = (np.arange(-2, 2 * BOUND_CELLS + 3) / 2.0)[:, None]
        for s in sorted(set(pred.set_for_bin)):
            feats = (coords - grid.shift[s]) / grid.scale[s]  # cell coordinates -> features
            dcq = np.abs(np.repeat(feats[:, 0], coords.size)) + 1e-9
            s2q = np.tile(feats[:, 1], coords.size)
            pq = np.full(dcq.size, (s + 0.5) / 10.0)
            assert np.all(pred.prediction_bound(dcq, s2q, pq) >= pred.predict(dcq, s2q, pq))

    def test_non_finite_queries_are_bounded_by_the_sets_largest(self) -> None:
        rng = np.random.default_rng(5)
        pred = KnnPredictor(random_data(rng, 500))
        dc = np.array([np.inf, 1.0, 2.0])
        s2 = np.array([0.01, np.nan, np.inf])
        p = np.array([0.5, 0.5, 0.5])
        got = pred.prediction_bound(dc, s2, p)
        assert np.all(np.isfinite(got[1:]))
        assert np.all(got[1:] > 0.0)

    def test_the_upper_bound_predictor_bounds_by_its_prediction(self) -> None:
        dc = np.array([-1.0, 0.0, 2.0])
        for fraction in (0.0, 0.5, 1.0):
            pred = UpperBoundPredictor(fraction)
            assert isinstance(pred, BoundedPredictor)
            assert np.array_equal(pred.prediction_bound(dc, dc, dc), pred.predict(dc, dc, dc))

    def test_the_shipped_predictor_bounds_what_a_forest_asks(self) -> None:
        pred = default_predictor()
        assert isinstance(pred, BoundedPredictor)
        assert not isinstance(PlainPredictor(pred), BoundedPredictor)
        seen: list[tuple[FloatArray, FloatArray, FloatArray]] = []

        class Spy(PlainPredictor):
            def predict(self, dc_ub: FloatArray, sigma2: FloatArray, p: FloatArray) -> FloatArray:
                seen.append((dc_ub, sigma2, p))
                return super().predict(dc_ub, sigma2, p)

        world = World(p_passable=0.25)
        forest = PlanForest(world, world.x0, world.prior, archive=False, predictor=Spy(pred))
        for _ in range(3):
            forest.expand()
        dc, s2, p = (np.concatenate(c) for c in zip(*seen, strict=True))
        assert dc.size > 10_000
        assert np.all(pred.prediction_bound(dc, s2, p) >= pred.predict(dc, s2, p))


def reference_split(tables: Tables, d: FloatArray, r: FloatArray) -> Split:
    """The K-bin split as first written (rows-major, fresh arrays): the fast one must match it
    bit for bit."""
    rc = r[:, None]
    dc = d[:, None]
    e = np.subtract(tables.y_edges[None, :], dc)
    e *= rc
    neg = d < 0.0
    sgn = np.where(neg, -1.0, 1.0)[:, None]
    g = np.multiply(e, sgn)
    ndtr(g, out=g)
    mass = np.subtract(g[:, 1:], g[:, :-1])
    mass *= sgn
    np.maximum(mass, 0.0, out=mass)
    g0 = g[:, 0]
    gk = g[:, -1]
    p_imp = np.where(neg, 1.0 - g0, g0)
    p_pass = np.where(neg, gk, 1.0 - gk)
    p_unknown = np.maximum((gk - g0) * sgn[:, 0], 0.0)
    m = np.add(e[:, :-1], e[:, 1:])
    m *= 0.5
    am = np.abs(m)
    lead = am - tables.half_dy * rc
    np.square(lead, out=lead)
    lead *= -0.5
    np.exp(lead, out=lead)
    am *= (-2.0 * tables.half_dy) * rc
    np.expm1(am, out=am)
    lead *= am
    lead *= -1.0 / math.sqrt(2.0 * math.pi)
    np.copysign(lead, m, out=lead)
    ok = mass > 1e-300
    den = np.multiply(mass, rc)
    den[~ok] = 1.0
    lead /= den
    lead += dc
    y_bar = np.where(ok, lead, tables.y_mid[None, :])
    np.maximum(y_bar, tables.y_edges[:-1], out=y_bar)
    np.minimum(y_bar, tables.y_edges[1:], out=y_bar)
    return Split(p_pass, p_imp, p_unknown, mass, y_bar)


def same(a: FloatArray, b: FloatArray) -> bool:
    return bool(
        a.shape == b.shape
        and np.array_equal(a, b, equal_nan=True)
        and np.array_equal(np.signbit(a), np.signbit(b))
    )


class TestSplitAndEvaluate:
    @pytest.mark.parametrize("k_bins", [1, 2, 8, 16])
    def test_the_split_matches_the_reference_bit_for_bit_with_and_without_buffers(
        self, k_bins: int
    ) -> None:
        rng = np.random.default_rng(k_bins)
        tables = Tables.of(World(), World().candidate_space(41).tables, k_bins)
        # margins of every size and sign, noise ratios from tiny to huge: empty far bins too
        d = np.concatenate([rng.normal(0, 3, 500), rng.normal(0, 60, 500), [0.0, -0.0, 1e-300]])
        r = np.concatenate([np.exp(rng.normal(0, 3, 1000)), [1.0, 1e-9, 1e9]])
        want = reference_split(tables, d, r)
        work = SplitWork(2000, k_bins)
        for got in (split_bins(tables, d, r), split_bins(tables, d, r, work)):
            for f in fields(Split):
                assert same(getattr(got, f.name), getattr(want, f.name)), f.name
            assert got.mass.flags.c_contiguous
            assert got.y_bar.flags.c_contiguous
        # a shorter chunk through the same buffers
        short = split_bins(tables, d[:7], r[:7], work)
        want = reference_split(tables, d[:7], r[:7])
        for f in fields(Split):
            assert same(getattr(short, f.name), getattr(want, f.name)), f.name

    def test_evaluations_do_not_depend_on_the_chunk_size(
        self, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        world = World(p_passable=0.25)
        tables = Tables.of(world, world.candidate_space(PlannerSettings().n_grid).tables, 8)
        rng = np.random.default_rng(0)
        xi = rng.integers(0, tables.n - 1, 40)
        s_post = rng.uniform(0.05, 0.2, 40)
        y = rng.normal(0, 1.5, (40, tables.k_bins))
        f_star = tables.feasible_at(xi[:, None], ndtr(y))
        want = evaluate(tables, xi, s_post, y, f_star)
        for chunk in (9, 100, 1 << 20):
            monkeypatch.setattr(plan_kernel, "CHUNK_ELEMENTS", chunk)
            got = evaluate(tables, xi, s_post, y, f_star)
            for f in fields(got):
                assert np.array_equal(getattr(got, f.name), getattr(want, f.name)), f.name


def rows_of(forest: PlanForest) -> dict[str, FloatArray]:
    out = {"c_temp": forest.c_temp, "dc": forest.predicted_improvement()}
    for table in ("_nodes", "_states", "_alts"):
        rows = getattr(forest, table)
        for f in fields(rows):
            out[f"{table}.{f.name}"] = getattr(rows, f.name)
    return out


class TestForestWithBound:
    @pytest.mark.parametrize(
        ("p", "k_bins", "max_nodes"),
        [(0.1, 8, 400_000), (0.4, 4, 400_000), (0.4, 16, 400_000), (0.25, 8, 3000)],
    )
    def test_a_forest_refined_with_the_bound_equals_one_refined_without(
        self, p: float, k_bins: int, max_nodes: int
    ) -> None:
        world = World(p_passable=p)
        settings = PlannerSettings(n_bins=k_bins)
        pred = default_predictor()
        forests = [
            PlanForest(
                world,
                world.x0,
                world.prior,
                settings=settings,
                archive=False,
                predictor=q,
                max_nodes=max_nodes,
            )
            for q in (pred, PlainPredictor(pred))
        ]
        for _ in range(3):
            recs = [f.expand() for f in forests]
            for fl in fields(recs[0]):
                assert np.array_equal(getattr(recs[0], fl.name), getattr(recs[1], fl.name))
        fast, plain = (rows_of(f) for f in forests)
        for name, col in plain.items():
            assert np.array_equal(fast[name], col), name

    def test_the_greedy_forest_with_the_bound_equals_one_without(self) -> None:
        world = World(p_passable=0.4)
        forests = [
            PlanForest(world, world.x0, world.prior, archive=False, predictor=q)
            for q in (UpperBoundPredictor(0.0), PlainPredictor(UpperBoundPredictor(0.0)))
        ]
        for _ in range(4):
            for f in forests:
                f.expand()
        fast, plain = (rows_of(f) for f in forests)
        for name, col in plain.items():
            assert np.array_equal(fast[name], col), name
