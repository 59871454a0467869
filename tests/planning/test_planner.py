"""Specification of the anytime refinement planner (model page, section 3)."""

from __future__ import annotations

import asyncio
import dataclasses
import itertools
import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pacexec
from pacexec._clock import run
from pacexec._model import Belief, World
from pacexec._planning import (
    AnytimeEpisode,
    AnytimePlanner,
    CycleReport,
    Planner,
    PlannerSettings,
    PlanningEpisode,
    Timing,
    UpperBoundPredictor,
    default_predictor,
    run_to_exhaustion,
)
from pacexec._planning.optimal import optimal_plan
from pacexec._planning.plans.reference import (
    reference_candidate_costs,
    reference_plan_cost,
    simulate_plan,
)

#: A predictor that keeps candidates (and, below the root, alternatives) generously: a fixed
#: fraction of dC_ub. dC = dC_ub itself would keep every alternative of every bin state (the
#: full expectimax tree), which only the root can afford.
GENEROUS = UpperBoundPredictor(0.2)


def reports_of(
    planner: AnytimePlanner,
    position: float = 0.0,
    belief: Belief | None = None,
    *,
    moves: list[float] | None = None,
) -> tuple[list[CycleReport], list[float], AnytimeEpisode]:
    """Every report of one episode, the loop time after each, and the episode.

    ``moves[i]`` (if given) is where the robot is reported after report i.
    """
    world = planner.world

    async def main() -> tuple[list[CycleReport], list[float], AnytimeEpisode]:
        loop = asyncio.get_running_loop()
        ep = planner.episode(position, world.prior if belief is None else belief)
        out: list[CycleReport] = []
        times: list[float] = []
        async for report in ep:
            out.append(report)
            times.append(loop.time())
            if moves is not None and len(out) <= len(moves):
                ep.robot_moved(moves[len(out) - 1])
        return out, times, ep

    return run(main())


class TestProtocol:
    def test_the_planner_and_its_episodes_implement_the_protocols(self) -> None:
        planner = AnytimePlanner(World())
        assert isinstance(planner, Planner)
        assert isinstance(planner.episode(0.0, World().prior), PlanningEpisode)

    def test_the_shipped_learned_predictor_is_the_default(self) -> None:
        assert AnytimePlanner(World()).predictor is default_predictor()

    @pytest.mark.parametrize(
        ("kwargs", "message"),
        [
            ({"timing": "sometimes"}, "timing\n  Input should be 'modelled', 'measured' or 'none'"),
            ({"factor": -1.0}, "factor\n  Input should be greater than 0"),
            ({"min_reach": 1.0}, "min_reach\n  Input should be less than 1"),
        ],
    )
    def test_bad_settings_are_refused(self, kwargs: dict[str, object], message: str) -> None:
        with pytest.raises(ValueError, match=message):
            AnytimePlanner(World(), settings=PlannerSettings(**kwargs))

    def test_the_planner_runs_with_its_settings(self) -> None:
        planner_settings = PlannerSettings(timing="none", n_grid=11)
        planner = AnytimePlanner(World(), settings=planner_settings)
        assert planner.settings is planner_settings
        assert planner.timing == "none"
        assert AnytimePlanner(World()).settings == PlannerSettings()

    def test_settings_that_cannot_plan_in_the_world_are_refused(self) -> None:
        world = World(vision_a=1e-8, vision_n=2.0)  # fine at x0, too exact next to x* on 10k points
        with pytest.raises(ValueError, match="one grid step before x_star"):
            AnytimePlanner(world, settings=PlannerSettings(n_grid=10_001))

    def test_a_position_off_the_corridor_is_refused(self) -> None:
        with pytest.raises(ValueError, match="position must lie on"):
            AnytimePlanner(World()).episode(11.0, World().prior)


class TestReports:
    @pytest.mark.parametrize("p", [0.1, 0.25, 0.4, 0.8])
    def test_reports_are_numbered_consistent_and_end_exhausted(self, p: float) -> None:
        world = World(p_passable=p)
        reports, _, _ = reports_of(AnytimePlanner(world))
        assert [r.cycle for r in reports] == list(range(len(reports)))
        assert [r.exhausted for r in reports] == [False] * (len(reports) - 1) + [True]
        for r in reports:
            assert r.episode == 1
            assert r.origin == 0.0
            assert list(r.fss) == sorted(r.fss)
            if r.fss:
                assert r.p_star in r.fss
                assert r.min_c_new < r.c_fp_star
            else:
                assert r.p_star is None
                assert r.min_c_new == math.inf
            assert r.c_fp_star <= reports[0].c_fp_star
        assert reports[-1].c_exp_next == 0.0

    def test_after_the_exhausted_report_iteration_stops(self) -> None:
        async def main() -> None:
            ep = AnytimePlanner(World(p_passable=0.8)).episode(0.0, World(p_passable=0.8).prior)
            while not (await ep.__anext__()).exhausted:
                pass
            with pytest.raises(StopAsyncIteration):
                await ep.__anext__()

        run(main())

    def test_aclose_abandons_the_episode(self) -> None:
        async def main() -> list[int]:
            ep = AnytimePlanner(World()).episode(0.0, World().prior)
            first = await ep.__anext__()
            await ep.aclose()
            return [first.cycle] + [r.cycle async for r in ep]

        assert run(main()) == [0]

    def test_the_episode_number_is_reported(self) -> None:
        async def main() -> CycleReport:
            return await AnytimePlanner(World()).episode(0.0, World().prior, number=3).__anext__()

        assert run(main()).episode == 3

    def test_the_incumbent_starts_as_the_best_candidate_or_the_roots_feasible_plan(self) -> None:
        world = World(p_passable=0.4)
        reports, _, ep = reports_of(AnytimePlanner(world))
        forest = ep.forest
        assert forest is not None
        assert reports[0].c_fp_star <= forest.f_root
        plan = ep.incumbent()
        assert plan.cost == reports[-1].c_fp_star
        assert plan.root.x == reports[-1].fp_star_first

    def test_an_incumbent_cannot_be_asked_for_before_cycle_zero(self) -> None:
        ep = AnytimePlanner(World()).episode(0.0, World().prior)
        with pytest.raises(RuntimeError, match="first cycle"):
            ep.incumbent()


class TestTiming:
    def test_modelled_cycles_charge_tau_per_evaluation(self) -> None:
        world = World(p_passable=0.25)
        reports, times, _ = reports_of(AnytimePlanner(world, settings=PlannerSettings(tau=0.002)))
        assert reports[0].cycle_time == pytest.approx(0.002 * 8 * 21)
        for before, after in itertools.pairwise(reports):
            assert after.cycle_time == pytest.approx(before.c_exp_next, rel=1e-12)
        assert times == pytest.approx(np.cumsum([r.cycle_time for r in reports]), abs=1e-8)

    def test_no_timing_makes_the_same_decisions_in_no_time(self) -> None:
        world = World(p_passable=0.25)
        modelled, _, _ = reports_of(AnytimePlanner(world))
        oracle, times, _ = reports_of(
            AnytimePlanner(world, settings=PlannerSettings(timing="none"))
        )
        assert times == [0.0] * len(oracle)
        assert [dataclasses.replace(r, cycle_time=0.0) for r in modelled] == oracle

    @pytest.mark.parametrize("timing", ["measured", "modelled"])
    def test_cycle_time_is_what_the_clock_was_charged(self, timing: Timing) -> None:
        world = World(p_passable=0.4)
        planner_settings = PlannerSettings(tau=0.001, timing=timing, factor=50.0)
        reports, times, _ = reports_of(AnytimePlanner(world, settings=planner_settings))
        steps = np.diff([0.0, *times])
        assert [r.cycle_time for r in reports] == pytest.approx(steps.tolist(), abs=1e-8)
        assert all(r.cycle_time > 0 for r in reports)

    def test_the_wall_clock_gives_the_virtual_clocks_decisions(self) -> None:
        world = World(p_passable=0.4)
        planner = AnytimePlanner(world, settings=PlannerSettings(tau=1e-5))

        async def main() -> list[CycleReport]:
            return [r async for r in planner.episode(0.0, world.prior)]

        assert run(main(), clock="wall") == run(main())

    def test_the_library_reads_no_wall_clock(self) -> None:
        root = Path(pacexec.__file__).parent / "_planning"
        files = sorted(root.rglob("*.py"))
        names = {path.name for path in files}
        assert {"forest.py", "reference.py", "predictor.py", "learn.py", "planner.py"} <= names
        for path in files:
            text = path.read_text()
            assert not re.search(r"time\.(time|monotonic|perf_counter)|datetime\.now", text), path


class TestRobotMoved:
    def test_candidates_behind_the_robot_leave_the_fss_for_good(self) -> None:
        world = World(p_passable=0.1, detour_now=False)  # the hallway would empty the FSS
        planner = AnytimePlanner(world, UpperBoundPredictor(0.5))  # the FSS starts wide
        reports, _, ep = reports_of(planner, moves=[3.0, 3.2, 3.2, 4.6, 4.6, 4.6])
        assert min(reports[0].fss) < 3.0
        assert all(x >= 3.0 for r in reports[1:] for x in r.fss)
        assert all(x >= 4.6 - 1e-9 for r in reports[4:] for x in r.fss)
        states = {c.x: c for c in ep.candidates()}
        assert not states[2.5].in_fss

    def test_costs_keep_counting_from_the_origin(self) -> None:
        # the candidates' costs; the hallway's, from where the robot stands, rises as it moves
        world = World(p_passable=0.4, detour_now=False)
        still, _, _ = reports_of(AnytimePlanner(world, GENEROUS))
        moved, _, _ = reports_of(AnytimePlanner(world, GENEROUS), moves=[1.0])
        assert moved[0] == still[0]
        assert all(r.origin == 0.0 for r in moved)
        assert moved[-1].c_fp_star == pytest.approx(still[-1].c_fp_star)


class TestInvariants:
    @settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(
        p=st.floats(0.05, 0.95),
        sigma0=st.floats(0.05, 0.4),
        vision_a=st.floats(0.003, 0.04),
        n_grid=st.integers(5, 31),
        n_bins=st.integers(2, 12),
        bound=st.booleans(),
        moves=st.lists(st.floats(0.0, 1.0), max_size=8),
    )
    def test_costs_never_rise_and_dropped_candidates_never_return(  # noqa: PLR0917
        self,
        p: float,
        sigma0: float,
        vision_a: float,
        n_grid: int,
        n_bins: int,
        bound: bool,
        moves: list[float],
    ) -> None:
        world = World(p_passable=p, sigma0=sigma0, vision_a=vision_a)
        planner = AnytimePlanner(
            world,
            GENEROUS if bound else None,
            settings=PlannerSettings(n_grid=n_grid, n_bins=n_bins),
        )
        # the robot creeps forward, never past the nearest FSS point (as the executive does)
        positions = list(np.cumsum(moves) * 0.3)

        async def main() -> None:
            ep = planner.episode(0.0, world.prior)
            previous_c_temp: list[float] | None = None
            previous_fp = math.inf
            ever_dropped: set[float] = set()
            fss_before: set[float] | None = None
            position = 0.0
            async for r in ep:
                c_temp = [c.c_temp for c in ep.candidates()]
                if previous_c_temp is not None:
                    assert all(a <= b for a, b in zip(c_temp, previous_c_temp, strict=True))
                assert r.c_fp_star <= previous_fp
                assert r.c_fp_star == min(c_temp) or r.fp_star_first >= position
                fss = set(r.fss)
                assert not fss & ever_dropped
                if fss_before is not None:
                    ever_dropped |= fss_before - fss
                    assert fss <= fss_before
                fss_before, previous_c_temp, previous_fp = fss, c_temp, r.c_fp_star
                if positions and r.fss:
                    position = min(positions.pop(0), *r.fss, r.fp_star_first)
                    ep.robot_moved(max(position, 0.0))

        run(main())


class TestAgainstTheReference:
    @pytest.mark.parametrize(
        ("world", "planner_settings", "position", "belief"),
        [
            pytest.param(
                World(p_passable=0.25, detour_now=False),
                PlannerSettings(n_grid=11, n_bins=4),
                0.0,
                None,
                id="p0.25",
            ),
            pytest.param(
                World(p_passable=0.1, detour_now=False),
                PlannerSettings(n_grid=13, n_bins=5),
                0.0,
                None,
                id="p0.1",
            ),
            pytest.param(  # the hallway in the states' trees (and FP* for a while)
                World(p_passable=0.6, x0=4.0),
                PlannerSettings(n_grid=11, n_bins=4),
                4.0,
                None,
                id="hallway",
            ),
            pytest.param(
                World(p_passable=0.5),
                PlannerSettings(n_grid=11, n_bins=6),
                2.0,
                Belief(0.72, 0.12),
                id="later",
            ),
        ],
    )
    def test_c_temp_of_every_candidate_matches_the_reference_for_four_steps(
        self,
        world: World,
        planner_settings: PlannerSettings,
        position: float,
        belief: Belief | None,
    ) -> None:
        b = world.prior if belief is None else belief
        grid = planner_settings.grid(world)
        planner = AnytimePlanner(world, GENEROUS, settings=planner_settings)

        async def main() -> int:
            ep = planner.episode(position, b)
            checked = 0
            async for r in ep:
                for c, state in enumerate(ep.candidates()):
                    index = int(np.searchsorted(grid, state.x - 1e-9))
                    ref = reference_candidate_costs(
                        world,
                        position,
                        b.mu,
                        b.sigma,
                        index,
                        state.depth,
                        settings=planner_settings,
                        predictor=GENEROUS,
                    )[state.depth]
                    assert state.c_temp == pytest.approx(ref, rel=1e-9, abs=0.0), c
                checked += 1
                if r.cycle == 4:
                    break
            return checked

        assert run(main()) >= 3

    @pytest.mark.parametrize("p", [0.1, 0.25, 0.4, 0.8])
    def test_the_exhausted_incumbent_costs_what_it_claims(self, p: float) -> None:
        world = World(p_passable=p)
        reports, episode = run_to_exhaustion(AnytimePlanner(world), world.x0, world.prior)
        plan = episode.incumbent()
        assert plan.cost == reports[-1].c_fp_star
        assert reference_plan_cost(world, plan) == pytest.approx(plan.cost, rel=1e-9)
        costs = simulate_plan(world, plan, np.random.default_rng(17), 100_000)
        assert float(costs.mean()) == pytest.approx(plan.cost, rel=0.01)


#: How far a K-bin claim may dip below the exact optimum (see the test below).
K_BIN_ERROR = 1e-4


class TestAgainstTheOptimum:
    @pytest.mark.parametrize(
        ("world", "n_grid"),
        [
            pytest.param(World(p_passable=0.1), 21, id="p0.1"),
            pytest.param(World(p_passable=0.4), 21, id="p0.4"),
            pytest.param(World(p_passable=0.8), 21, id="p0.8"),
            pytest.param(World(p_passable=0.3, sigma0=0.1), 11, id="sigma0.1"),
            pytest.param(World(p_passable=0.25, vision_a=0.02, t_obs=1.0), 11, id="noisy"),
            pytest.param(World(p_passable=0.5, v_max=1.0, l_detour=50.0), 11, id="fast"),
        ],
    )
    def test_an_exhausted_plan_is_never_below_the_optimum(self, world: World, n_grid: int) -> None:
        """The K-bin claim is an approximation, not a bound; it must still not beat the exact
        optimum (continuous beliefs) by more than the optimum's own error estimate."""
        s = PlannerSettings(timing="none", n_grid=n_grid)
        reports, _ = run_to_exhaustion(AnytimePlanner(world, settings=s), 0.0, world.prior)
        opt = optimal_plan(world, settings=s)
        assert opt.error_estimate is not None
        # With the hallway a bin state chooses it or x* at its conditional mean, so the K-bin
        # claim may dip below the optimum by the bins' own error: at p 0.8, 46.0487 s against
        # 46.0501 s (-0.003 %), while 400,000 missions of that plan average 46.065 +- 0.040 s.
        floor = opt.optimal_cost * (1.0 - max(abs(opt.error_estimate), K_BIN_ERROR))
        assert reports[-1].c_fp_star >= floor
        assert reports[-1].c_fp_star <= opt.optimal_cost * 1.01


class TestScale:
    def test_a_world_scaled_in_time_is_planned_alike(self) -> None:
        """The default world with every time divided by 20 (the shipped tiny scenario's
        world): the same plan, costs / 20 (the predictor is queried in the default units)."""
        base = World(p_passable=0.4)
        tiny = World(
            p_passable=0.4,
            x_star=1.0,
            x_gate=1.05,
            l_after=0.5,
            l_detour=3.0,
            v_max=1.0,
            t_obs=0.1,
            vision_a=1.0,
        )
        s = PlannerSettings(timing="none")
        a, ep_a = run_to_exhaustion(AnytimePlanner(base, settings=s), 0.0, base.prior)
        b, ep_b = run_to_exhaustion(AnytimePlanner(tiny, settings=s), 0.0, tiny.prior)
        assert len(a) == len(b)
        assert 20 * b[-1].c_fp_star == pytest.approx(a[-1].c_fp_star, rel=1e-9)
        assert 10 * b[-1].fp_star_first == pytest.approx(a[-1].fp_star_first)
        assert ep_a.forest is not None
        assert ep_b.forest is not None
        assert ep_a.forest.open_counts().sum() == ep_b.forest.open_counts().sum()
