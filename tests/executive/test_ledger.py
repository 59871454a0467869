"""The mission's books: every second of a mission is in exactly one term."""

from __future__ import annotations

from pathlib import Path

import pytest

from pacexec._edges.mission import run_mission_sync
from pacexec._edges.scenario import load_scenario
from pacexec._executive import STRATEGY_NAMES
from pacexec._executive.ledger import Ledger, Move
from pacexec._model.world import World

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))
LINE = World()


class TestMove:
    def test_it_is_where_constant_speed_takes_it(self) -> None:
        move = Move(t_start=2.0, x_start=1.0, eta=6.0, target=3.0)

        assert [move.position_at(t, LINE) for t in (0.0, 2.0, 4.0, 6.0, 9.0)] == [
            1.0,
            1.0,
            2.0,
            3.0,
            3.0,
        ]

    def test_without_a_target_it_stays_where_it_began(self) -> None:
        assert Move(0.0, 1.0, 5.0).position_at(3.0, LINE) == 1.0


class TestLedger:
    def test_a_command_answered_late_leaves_the_old_move_running_meanwhile(self) -> None:
        books = Ledger(world=LINE, position=0.0)
        books.start(0.0)
        books.move = Move(0.0, 0.0, 10.0, target=5.0)  # 0.5 m/s towards 5 m

        start = books.redirect(2.0, t_read=4.0, now=4.5)  # read 2 m at 4 s, answered at 4.5 s

        assert start == pytest.approx(2.25)
        assert books.moves == [(0.0, 4.5)]
        assert books.distance == pytest.approx(2.25)

    def test_a_command_answered_at_once_closes_the_move_where_it_was_read(self) -> None:
        books = Ledger(world=LINE, position=0.0)
        books.start(0.0)
        books.move = Move(0.0, 0.0, 10.0, target=5.0)

        assert books.redirect(2.0, t_read=4.0, now=4.0) == 2.0
        assert books.moves == [(0.0, 4.0)]

    def test_standing_that_is_neither_planning_nor_observing_is_waiting(self) -> None:
        books = Ledger(world=LINE, position=0.0)
        books.start(0.0)
        books.planning.append((0.0, 2.0))
        books.moves.append((3.0, 5.0))
        books.observation_time = 1.0

        result = books.result(
            strategy="s", clock="virtual", seed=None, true_width=None, outcome="normal",
            cause=None, now=7.0,
        )  # fmt: skip

        assert (result.idle_time, result.motion_time, result.waiting_time) == (2.0, 2.0, 2.0)

    def test_planning_while_the_robot_moves_or_observes_is_not_idle(self) -> None:
        # a preparation (model page, section 7) runs from the commit through the drive and
        # the observation: only the part where the robot stands doing neither is idle
        books = Ledger(world=LINE, position=0.0)
        books.start(0.0)
        books.planning += [(0.0, 1.0), (1.0, 6.0)]  # an episode, then a preparation
        books.moves.append((1.0, 3.0))
        books.observed(4.0, 6.0)

        result = books.result(
            strategy="s", clock="virtual", seed=None, true_width=None, outcome="normal",
            cause=None, now=6.0,
        )  # fmt: skip

        assert (result.planning_time, result.idle_time) == (6.0, 2.0)  # 0-1 and 3-4 s
        assert (result.observation_time, result.waiting_time) == (2.0, 0.0)
        assert books.looks == [(4.0, 6.0)]


class TestEveryMission:
    @pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
    @pytest.mark.parametrize("strategy", STRATEGY_NAMES)
    def test_the_terms_add_up_to_the_mission_time(self, path: Path, strategy: str) -> None:
        r = run_mission_sync(load_scenario(path), strategy=strategy)

        terms = r.motion_time + r.observation_time + r.idle_time + r.waiting_time
        assert terms == pytest.approx(r.mission_time, abs=1e-9)
        assert min(r.motion_time, r.observation_time, r.idle_time, r.waiting_time) >= 0.0

    def test_without_faults_no_mission_waits(self) -> None:
        for path in SCENARIOS:
            scenario = load_scenario(path)
            if not scenario.faults.rules:
                assert run_mission_sync(scenario).waiting_time == 0.0, path.name
