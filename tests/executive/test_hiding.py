"""Hiding planning behind acting (model page, section 7) in missions: the criteria, the
preparation hook of the executive, and the accounting."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import pytest

from pacexec import MemorySink, MissionResult, Trace, load_scenario, run_mission_sync
from pacexec._edges.scenario import Scenario
from pacexec._executive import (
    STRATEGIES,
    CycleView,
    Strategy,
    Verdict,
    assess,
    goodwin_commitment,
    hiding_commitment,
    with_consistency,
)
from pacexec._model.world import World
from pacexec._planning.hiding.slicing import SlicedEpisode
from pacexec._planning.report import CycleReport, Forecast

ROOT = Path(__file__).resolve().parent.parent.parent
# The paper's corridor with its forced look (scenarios/p040.yaml: detour_now false): the
# mechanics of slicing, preparing and hiding are about plans that look.
DEFAULT = load_scenario(ROOT / "scenarios" / "p040.yaml")
SETTINGS = DEFAULT.planner
EPS = 1e-9


def traced(
    scenario: Scenario, strategy: str | Strategy, seed: int
) -> tuple[list[dict[str, Any]], MissionResult]:
    sink = MemorySink()
    result = run_mission_sync(scenario, strategy=strategy, seed=seed, trace=Trace(sink))
    return list(sink.events), result


# p 0.4: the first episode runs a sliced refinement cycle (cycle 1) and commits in it
WORLDS = [(p, seed) for p in (0.05, 0.15, 0.3, 0.4, 0.45, 0.6, 0.9) for seed in range(6)]


class TestMissions:
    @pytest.mark.parametrize("strategy", ["hiding", "sliced", "prepared", "sliced-nearest"])
    def test_with_the_strict_criterion_the_robot_never_passes_a_candidate_that_may_be_chosen(
        self, strategy: str
    ) -> None:
        # the strict criterion's promise (their own, expected gain, trades it for progress)
        strict = with_consistency(STRATEGIES[strategy], "strict")
        for p, seed in WORLDS:
            events, _ = traced(DEFAULT.with_p_passable(p), strict, seed)
            allowed = math.inf
            for e in events:
                if e["event"] == "episode":
                    allowed = math.inf
                if e["event"] == "cycle":
                    x = float(e["x"])
                    assert x <= allowed + EPS, (p, seed, e)
                    fss = list(e["fss"])
                    allowed = min([*fss, float(e["fp_star_first"])])

    @pytest.mark.parametrize("strategy", ["hiding", "sliced", "prepared", "goodwin"])
    def test_every_second_of_planning_is_charged_and_accounted(self, strategy: str) -> None:
        for p, seed in WORLDS[::3]:
            events, result = traced(DEFAULT.with_p_passable(p), strategy, seed)
            r = result
            cycles = sum(float(e["cycle_time"]) for e in events if e["event"] == "cycle")
            prep = [e for e in events if e["event"] == "preparation"]
            prep_time = sum(float(e["ended"]) - float(e["began"]) for e in prep)
            assert math.isclose(r.planning_time, cycles + prep_time, abs_tol=1e-6)
            for e in prep:
                span = float(e["ended"]) - float(e["began"])
                # a preparation stops when the observation ends: charged up to then
                assert span <= float(e["charged"]) + SETTINGS.tau * 3 + 1e-9
            total = r.motion_time + r.observation_time + r.idle_time + r.waiting_time
            assert math.isclose(total, r.mission_time, abs_tol=1e-6)

    def test_preparing_changes_no_decision_only_when_it_comes(self) -> None:
        # hiding = sliced + prepared hints. Over these worlds (and 280 in benchmarks/RESULTS.md)
        # every episode commits to the same observation point; the prepared order makes the
        # commit come sooner or at the same time, and later by at most a slice when the hint
        # of z's bin is not z's incumbent (1 world in 280). With the strict criterion, which
        # holds the robot where it is in these worlds' cycles 0: expected gain drives on
        # while it plans, and a sooner commit then starts from another point.
        hiding, sliced = (with_consistency(STRATEGIES[n], "strict") for n in ("hiding", "sliced"))
        sooner = 0
        for p, seed in WORLDS:
            scenario = DEFAULT.with_p_passable(p)
            a, ra = traced(scenario, hiding, seed)
            b, rb = traced(scenario, sliced, seed)
            commits_a = [(e["episode"], e["fp_star_first"]) for e in a if e["event"] == "commit"]
            commits_b = [(e["episode"], e["fp_star_first"]) for e in b if e["event"] == "commit"]
            assert commits_a == commits_b, (p, seed)
            routes = (ra.route, rb.route)
            assert routes[0] == routes[1]
            slice_time = SETTINGS.tau * SETTINGS.n_bins
            time_a, time_b = ra.mission_time, rb.mission_time
            assert time_a <= time_b + slice_time + EPS
            sooner += time_a < time_b - EPS
        assert sooner > 0

    def test_a_provisional_commitment_observes_at_the_planners_fp_star_ahead(self) -> None:
        # Strategy.provisional: after the commit the planner refines on while the robot
        # drives, and the robot switches to the planner's FP* if that is still ahead.
        provisional = dataclasses.replace(
            STRATEGIES["hiding"], name="hiding-provisional", provisional=True
        )
        recommits = 0
        for p, seed in [(p, seed) for p in (0.1, 0.15) for seed in range(6)]:
            events, result = traced(DEFAULT.with_p_passable(p), provisional, seed)
            planned = sum(float(e["cycle_time"]) for e in events if e["event"] == "cycle")
            prep = sum(
                float(e["ended"]) - float(e["began"]) for e in events if e["event"] == "preparation"
            )
            # and the slice in flight when the robot arrives, charged until it is cut off
            cut_off, last_cycle, driving = 0.0, 0.0, False
            for e in events:
                if e["event"] == "cycle":
                    last_cycle = float(e["t"])
                elif e["event"] == "commit":  # provisional unless nothing is left to decide
                    driving = e["case"] not in ("commit-at-once", "exhausted")
                elif e["event"] == "arrival" and driving:
                    cut_off += float(e["t"]) - last_cycle
                    driving = False
                elif e["event"] == "observation":  # committed where it stood: no drive
                    driving = False
            assert math.isclose(result.planning_time, planned + prep + cut_off, abs_tol=1e-6)
            total = result.motion_time + result.observation_time + result.idle_time
            assert math.isclose(total + result.waiting_time, result.mission_time, abs_tol=1e-6)
            point = None
            for e in events:
                if e["event"] == "commit":
                    point = float(e["observe_at"])
                elif e["event"] == "cycle" and e["case"] == "provisional":
                    assert e["commit"]
                    target = float(e["target"])  # the point, or the FP* it switches to
                    assert target == point or target == e["fp_star_first"]
                elif e["event"] == "recommit":
                    recommits += 1
                    assert float(e["observe_at"]) > float(e["x"])  # still ahead of the robot
                    assert float(e["was"]) == point
                    assert float(e["observe_at"]) == target
                    point = float(e["observe_at"])
                elif e["event"] == "observation":
                    assert float(e["x"]) == pytest.approx(point)  # where it last committed
        assert recommits > 0

    def test_hiding_stands_far_less_than_the_paper_and_is_never_slower(self) -> None:
        for p, seed in WORLDS[1::2]:
            scenario = DEFAULT.with_p_passable(p)
            hiding = run_mission_sync(scenario, strategy="hiding", seed=seed)
            parallel = run_mission_sync(scenario, strategy="parallel", seed=seed)
            assert hiding.idle_time < parallel.idle_time
            assert hiding.outcome == "normal"


class TestCriteria:
    def report(self, **over: Any) -> CycleReport:
        base = CycleReport(
            episode=1, cycle=0, origin=0.0, fss=(0.0, 5.0), p_star=5.0, min_c_new=70.0,
            c_fp_star=72.0, fp_star_first=8.0, c_exp_next=4.0, cycle_time=0.4, exhausted=False,
            pending=3, fp_star_bracketed=False,
        )  # fmt: skip
        return dataclasses.replace(base, **over)

    def view(self, report: CycleReport, x: float = 0.0) -> CycleView:
        return assess(report, x, World(v_max=0.5))

    def test_hiding_never_commits_on_a_partial_report_before_fp_star_is_bracketed(self) -> None:
        assert hiding_commitment(self.view(self.report())).case == "slice-search"
        assert hiding_commitment(self.view(self.report(fss=(2.0, 5.0)))).case == "slice-move"
        bracketed = self.report(fp_star_bracketed=True, min_c_new=71.0)
        # standing 4 s for at best 1 s: the paper's 2-b, on the rest of cycle 0
        assert hiding_commitment(self.view(bracketed)).case == "slice-2-b"
        cheap = self.report(fp_star_bracketed=True, c_exp_next=0.4)
        assert hiding_commitment(self.view(cheap)).case == "slice-2-a"
        settled = self.report(fss=(8.0,))
        assert hiding_commitment(self.view(settled)).commit

    def test_a_motion_that_ends_within_the_next_slice_is_read_as_the_robot_blocked(self) -> None:
        # the slice took 0.4 s: at 0.5 m/s the robot advances if it may drive 0.2 m or more
        near = self.report(fss=(0.15, 5.0), fp_star_bracketed=True, min_c_new=71.0)
        view = self.view(near)
        assert view.d_to_min == pytest.approx(0.15)
        # standing 4 s for at best 1 s, as if it could not move at all: 2-b
        assert hiding_commitment(view) == Verdict(True, "slice-2-b")
        far_enough = self.view(dataclasses.replace(near, fss=(0.2, 5.0)))
        assert hiding_commitment(far_enough) == Verdict(False, "slice-move")
        # unbracketed, a short motion still waits for the bracket rather than commit
        assert hiding_commitment(self.view(self.report(fss=(0.15, 5.0)))).case == "slice-search"

    def test_a_partial_refinement_report_gets_the_papers_criterion_on_the_rest(self) -> None:
        # cycle >= 1, two candidates still to refine: the next step is the rest of the cycle
        partial = self.report(cycle=1, fp_star_bracketed=True, fss=(6.0, 7.0, 8.0))
        at_4 = self.view(dataclasses.replace(partial, c_exp_next=4.0), x=4.0)
        assert hiding_commitment(at_4).case == "refine-1"  # the robot drives 2 m meanwhile
        # 2 m to go, 4 m of driving: it would stand 4 s for a 2 s gain
        at_4_long = self.view(dataclasses.replace(partial, c_exp_next=8.0), x=4.0)
        assert hiding_commitment(at_4_long) == Verdict(True, "refine-2-b")
        # ... or 1 s for a 2 s gain
        at_5 = self.view(dataclasses.replace(partial, c_exp_next=5.0), x=4.0)
        assert hiding_commitment(at_5) == Verdict(False, "refine-2-a")
        assert hiding_commitment(self.view(dataclasses.replace(partial, fss=(8.0,)))).commit

    def test_a_complete_report_gets_the_papers_criterion(self) -> None:
        done = self.report(pending=0, fp_star_bracketed=True, fss=(2.0, 5.0), c_exp_next=20.0)
        assert hiding_commitment(self.view(done)).case == "2-b"

    def test_goodwin_drives_to_fp_star_and_commits_when_the_next_cycle_ends_too_late(
        self,
    ) -> None:
        r = self.report(pending=0, fp_star_bracketed=True, c_exp_next=4.0)
        v = self.view(r)
        assert goodwin_commitment(v).case == "goodwin-act"
        assert STRATEGIES["goodwin"].consistency(v) == 8.0
        slow = self.report(pending=0, c_exp_next=40.0)
        assert goodwin_commitment(self.view(slow)).case == "goodwin-commit"
        at_fp = self.view(self.report(pending=0, fss=(8.0, 9.0)), x=8.0)
        assert goodwin_commitment(at_fp).case == "goodwin-observe"
        # thinking pays more than a second a second and p* would be passed: stand and plan
        eager = self.report(pending=0, p_star=1.0, min_c_new=60.0, c_exp_next=4.0)
        assert goodwin_commitment(self.view(eager)).case == "goodwin-plan"
        assert STRATEGIES["goodwin"].consistency(self.view(eager)) is None


Told = list[tuple[int, float, Forecast[float]]]


def same_forecasts(told: Told, expected: Told) -> bool:
    """``told`` is ``expected`` (the trace's positions and targets are rounded)."""

    def close(a: float | None, b: float | None) -> bool:
        return a == b or (a is not None and b is not None and math.isclose(a, b, abs_tol=1e-6))

    return len(told) == len(expected) and all(
        n == m and close(x, y) and close(f.heading, g.heading) and f.speed == g.speed
        for (n, x, f), (m, y, g) in zip(told, expected, strict=True)
    )


def heading_for(target: float | None) -> Forecast[float]:
    """The forecast of a robot commanded towards ``target`` (None: to stand)."""
    return Forecast.standing() if target is None else Forecast(target, DEFAULT.world.v_max)


class TestTheForecast:
    """The executive tells the planner how the robot will move (``robot_heading``)."""

    def told(
        self, strategy: str | Strategy, p: float, seed: int, monkeypatch: pytest.MonkeyPatch
    ) -> tuple[Told, list[dict[str, Any]]]:
        """(episode, position, forecast) of every forecast, and the mission's events."""
        told: Told = []
        heading = SlicedEpisode.robot_heading

        def recorded(episode: SlicedEpisode[float], forecast: Forecast[float]) -> None:
            told.append((episode.number, episode.state.position, forecast))
            heading(episode, forecast)

        monkeypatch.setattr(SlicedEpisode, "robot_heading", recorded)
        events, _ = traced(DEFAULT.with_p_passable(p), strategy, seed)
        return told, events

    @pytest.mark.parametrize(("p", "seed"), [(0.1, 0), (0.4, 1), (0.4, 3), (0.9, 2)])
    def test_after_each_report_it_acts_on_the_forecast_is_its_motion_target_at_v_max(
        self, p: float, seed: int, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        told, events = self.told("hiding", p, seed, monkeypatch)
        steered = [
            (e["episode"], e["x"], heading_for(e["target"]))
            for e in events
            if e["event"] == "cycle" and not e["commit"]
        ]
        assert steered  # the robot was steered while planning
        assert same_forecasts(told, steered)

    def test_a_provisional_commitment_forecasts_the_drive_to_the_point_it_observes_at(
        self, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        provisional = dataclasses.replace(
            STRATEGIES["hiding"], name="hiding-provisional", provisional=True
        )
        told, events = self.told(provisional, 0.1, 0, monkeypatch)
        expected: Told = []
        for e in events:
            if e["event"] == "cycle" and (not e["commit"] or e["case"] == "provisional"):
                expected.append((e["episode"], e["x"], heading_for(e["target"])))
            elif e["event"] == "commit" and e["case"] not in ("commit-at-once", "exhausted"):
                expected.append((e["episode"], e["x"], heading_for(e["observe_at"])))
        assert any(e["event"] == "cycle" and e["case"] == "provisional" for e in events)
        assert same_forecasts(told, expected)
