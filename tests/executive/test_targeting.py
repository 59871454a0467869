"""Consistency criteria that choose their own target: expected gain, clusters, stand (issue 19).

Hand-made reports on the corridor (points are floats) and on a shipped map; the commitment
criterion sees the criterion's target through Strategy.assess.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from pacexec import (
    Clusters,
    CycleView,
    ExpectedGain,
    Stand,
    Strategy,
    World,
    assess,
    paper_commitment,
    towards_target_min,
)
from pacexec._executive import STRATEGIES
from pacexec._executive.targeting import choice_weights, turns_round
from pacexec._planning.report import CycleReport
from tests.maps import shipped_world
from tests.planning.sliced_support import DEFAULT, sliced_cycle, whole_cycle

WORLD = World(v_max=0.5)


def report(**over: Any) -> CycleReport:
    base = CycleReport(
        episode=1, cycle=1, origin=0.0, fss=(2.0, 10.0), c_new=(71.0, 70.0), p_star=10.0,
        min_c_new=70.0, c_fp_star=72.0, fp_star_first=10.0, c_exp_next=20.0, cycle_time=1.0,
        exhausted=False,
    )  # fmt: skip
    return dataclasses.replace(base, **over)


def view(r: CycleReport, x: Any = 0.0, world: Any = WORLD) -> CycleView:
    return assess(r, x, world)


def just_past_p_star() -> CycleView:
    """The robot 7.5 cm past p* (6.0 m, C_new 70.0 s) on its way to FP* (6.5 m, 70.1 s)."""
    r = report(fss=(6.0, 6.5), c_new=(70.0, 70.05), p_star=6.0, fp_star_first=6.5,
               c_fp_star=70.1, c_exp_next=2.0)  # fmt: skip
    return assess(r, 6.075, WORLD, came_from=2.0)


class TestChoiceWeights:
    def test_are_a_softmax_of_c_new_at_half_the_gap_to_c_fp_star(self) -> None:
        points, w = choice_weights(view(report()))
        assert points == [2.0, 10.0, 10.0]  # the FSS, then FP*'s first point at C_FP*
        expected = np.exp(-np.array([1.0, 0.0, 2.0]) / 1.0)  # gap 2 s, spread 0.5
        assert w == pytest.approx(expected / expected.sum())

    def test_leave_out_the_members_not_scored_yet(self) -> None:
        points, w = choice_weights(view(report(c_new=(math.inf, 70.0), pending=1)))
        assert points == [10.0, 10.0]
        points, w = choice_weights(view(report(c_new=(math.inf, 70.0))), unscored=True)
        assert points == [2.0, 10.0, 10.0]
        assert w[0] == 0.0

    def test_with_a_refinement_cost_every_fss_member_costs_its_standing_too(self) -> None:
        seen = view(report())
        points, w = choice_weights(seen, refinement_cost=0.5)
        assert points == [2.0, 10.0, 10.0]
        # C 71.5, 70.5 and FP*'s 72.0: the gap to C_FP* is 1.5 s, the scale 0.75 s
        expected = np.exp(-np.array([1.0, 0.0, 1.5]) / 0.75)
        assert w == pytest.approx(expected / expected.sum())

    def test_without_c_new_weigh_p_star_and_fp_star(self) -> None:
        points, _ = choice_weights(view(report(c_new=())))
        assert points == [10.0, 10.0]


class TestStand:
    def test_holds_the_robot_and_the_commitment_sees_d_to_min_0(self) -> None:
        strategy = Strategy("stand", Stand(), paper_commitment)
        r = report(fss=(4.0, 10.0), c_exp_next=4.0)
        plain = assess(r, 0.0, WORLD)
        assert plain.d_to_min == 4.0
        seen = strategy.assess(r, 0.0, WORLD)
        assert (seen.target_min, seen.d_to_min, seen.penalty) == (0.0, 0.0, 4.0)
        assert strategy.consistency(seen) is None
        # case 1 held for the strict view (D_all 2 m <= D_to_min 4 m); standing, 2-b commits
        assert paper_commitment(plain).case == "1"
        assert paper_commitment(seen).case == "2-b"

    def test_a_plain_criterion_leaves_the_view_as_assess_gives_it(self) -> None:
        r = report()
        for strategy in (
            STRATEGIES["parallel"],
            Strategy("r", towards_target_min, paper_commitment, regret=1.0),
        ):
            assert strategy.assess(r, 0.0, WORLD) == assess(r, 0.0, WORLD, regret=strategy.regret)


class TestExpectedGain:
    def test_on_the_corridor_drives_on_while_every_point_is_ahead(self) -> None:
        # D_all = 10 m; everything ahead: driving to the nearest point costs nobody anything
        got = ExpectedGain()(view(report()))
        assert got is not None
        assert got >= 2.0

    def test_heads_for_the_likely_point_and_stops_at_its_reach(self) -> None:
        # p* far likelier (C_new 70 against 79.9, gap 10 s): drive D_all towards it
        r = report(fss=(2.0, 30.0), c_new=(79.9, 70.0), p_star=30.0, fp_star_first=30.0,
                   c_fp_star=80.0, c_exp_next=10.0)  # fmt: skip
        assert ExpectedGain()(view(r)) == pytest.approx(5.0)

    def test_stands_when_every_motion_loses(self) -> None:
        # equally likely points on both sides and FP* a look in place: a step either way
        # gains one of them what it costs the other two
        r = report(fss=(0.0, 10.0), c_new=(70.0, 70.0), p_star=0.0, fp_star_first=5.0,
                   c_fp_star=70.0)  # fmt: skip
        assert ExpectedGain()(view(r, 5.0)) is None

    def test_on_a_map_heads_round_the_corner_that_every_candidate_lies_behind(self) -> None:
        world = shipped_world("corner")
        r0 = world.start_point()
        a, b = (9.0, 12.0), (8.5, 13.0)
        r = report(origin=r0, fss=(a, b), c_new=(70.0, 70.5), p_star=a, fp_star_first=b,
                   c_exp_next=4.0)  # fmt: skip
        got = ExpectedGain()(view(r, r0, world))
        assert got is not None
        # at least D_all = 2 m of the way (the strict target, the corner, is farther and
        # costs neither anything), on a shortest path to both: no extra path for either
        assert world.distance(r0, got) >= 2.0
        for c in (a, b):
            extra = world.distance(r0, got) + world.distance(got, c) - world.distance(r0, c)
            assert extra == pytest.approx(0.0, abs=1e-6)

    def test_never_heads_off_along_the_hallway_fp_star(self) -> None:
        # FP* the hallway, no look scored yet: its member is all there is to weigh, but
        # driving off along it is the commitment's call, so the robot stands
        r = report(fss=(2.0, 10.0), c_new=(math.inf, math.inf), p_star=None,
                   min_c_new=math.inf, fp_star_hallway=True, fp_star_first=0.0,
                   c_fp_star=60.0)  # fmt: skip
        assert ExpectedGain()(view(r)) is None

    def test_a_short_hop_is_not_started_when_hop_is_set(self) -> None:
        # the likelier point 0.1 m ahead, the other far: the best motion is the 0.1 m hop
        # (the refinement unpriced, so that its standing does not outweigh the near point)
        r = report(fss=(0.1, 10.0), c_new=(70.0, 70.5), p_star=0.1, fp_star_first=10.0,
                   c_fp_star=71.0)  # fmt: skip
        assert ExpectedGain(refining=False)(view(r)) == pytest.approx(0.1)
        # hop 1: shorter than v_max x cycle_time = 0.5 m, so the robot stands
        assert ExpectedGain(hop=1.0, refining=False)(view(r)) is None
        # hop 0.1: 0.05 m is the shortest motion worth starting, and 0.1 m is longer
        assert ExpectedGain(hop=0.1, refining=False)(view(r)) == pytest.approx(0.1)

    @pytest.mark.parametrize("hop", [-1.0, math.inf, math.nan])
    def test_a_bad_hop_is_refused(self, hop: float) -> None:
        with pytest.raises(ValueError, match="hop must be a finite number >= 0"):
            ExpectedGain(hop=hop)

    def test_the_commitment_sees_the_distance_it_chose(self) -> None:
        strategy = Strategy("eg", ExpectedGain(), paper_commitment)
        r = report(fss=(2.0, 30.0), c_new=(79.9, 70.0), p_star=30.0, fp_star_first=30.0,
                   c_fp_star=80.0, c_exp_next=10.0)  # fmt: skip
        seen = strategy.assess(r, 0.0, WORLD)
        assert seen.d_to_min == pytest.approx(5.0)
        assert seen.target_min == pytest.approx(5.0)


class TestTurningRound:
    def test_a_step_back_towards_where_the_last_move_began_turns_round(self) -> None:
        seen = assess(report(), 5.0, WORLD, came_from=2.0)
        assert list(turns_round(seen, [4.0, 7.0, 5.0])) == [1.0, 0.0, 0.0]

    def test_distances_given_change_nothing(self) -> None:
        seen = assess(report(), 5.0, WORLD, came_from=2.0)
        targets = [4.0, 7.0, 5.0, 1.0]
        given = np.array([abs(t - 5.0) for t in targets])
        assert list(turns_round(seen, targets, given)) == list(turns_round(seen, targets))

    def test_before_the_robot_first_moved_nothing_turns_round(self) -> None:
        assert list(turns_round(view(report(), 5.0), [4.0, 7.0])) == [0.0, 0.0]

    def test_on_a_map_it_reads_the_map_s_path_distances(self) -> None:
        world: Any = shipped_world("office")
        ahead = (6.0, 4.5)
        r = report(origin=(1.5, 4.5), fss=(ahead,), c_new=(70.0,), p_star=ahead,
                   fp_star_first=ahead)  # fmt: skip
        here: Any = (3.0, 4.5)
        back: Any = (1.5, 4.5)
        seen = assess(r, here, world, came_from=back)
        assert list(turns_round(seen, [(2.0, 4.5), (5.0, 4.5)])) == [1.0, 0.0]

    def test_expected_gain_backs_up_for_a_few_centimetres_only_if_turning_is_free(
        self,
    ) -> None:
        # issue 19's office case: the robot drove 7.5 cm past 6.0 m towards FP*'s 6.5 m, and
        # p* is now 6.0 m behind it; backing up gains less than turning round costs
        seen = just_past_p_star()
        assert ExpectedGain(reversal=0.0, refining=False)(seen) == pytest.approx(6.0)
        assert ExpectedGain(refining=False)(seen) is None

    def test_a_refined_plan_dearer_than_fp_star_once_its_standing_counts_is_not_waited_for(
        self,
    ) -> None:
        # the same report: p* 6.0 m is predicted at 70.0 s, 0.1 s below FP*, but refining to it
        # costs the next step's standing (1 m of driving in the next 2 s, of which the strict
        # target, 6.5 m, allows 0.425 m: 1.15 s), so FP* at 6.5 m is the likely choice and the
        # robot drives on
        seen = just_past_p_star()
        assert seen.penalty == pytest.approx(1.15)
        assert ExpectedGain(refining=True)(seen) == pytest.approx(6.5)
        assert ExpectedGain(reversal=0.0, refining=True)(seen) == pytest.approx(6.5)
        assert ExpectedGain()(seen) is None  # off by default: it stands, as above

    def test_a_negative_reversal_cost_is_refused(self) -> None:
        with pytest.raises(ValueError, match="reversal"):
            ExpectedGain(reversal=-1.0)


class TestClusters:
    def test_on_the_corridor_a_gap_wider_than_the_link_splits_the_points(self) -> None:
        labels = Clusters().clusters(WORLD, [2.0, 2.5, 3.0, 10.0])
        assert labels[0] == labels[1] == labels[2] != labels[3]

    def test_heads_for_p_star_s_cluster_when_being_wrong_costs_less_than_standing(
        self,
    ) -> None:
        # p* at 10 (C_new 70), the other cluster at 2 (C_new 71.9): w(2) is small
        unlikely = report(c_new=(71.9, 70.0), c_exp_next=10.0)
        assert Clusters()(view(unlikely)) == 10.0
        # nearly as likely: driving past 2 would cost it 16 m; hold at 2's bounded regret
        likely = report(c_new=(70.05, 70.0), c_exp_next=10.0)
        assert Clusters()(view(likely)) == 2.25

    def test_one_cluster_is_bounded_regret_over_the_whole_fss(self) -> None:
        r = report(fss=(2.0, 2.5), c_new=(70.0, 71.0), p_star=2.0, fp_star_first=2.5)
        assert Clusters()(view(r)) == WORLD.consistent_target(0.0, [2.0, 2.5], 2.0, regret=0.5)

    def test_holds_its_cluster_until_the_other_is_clearly_likelier(self) -> None:
        world = shipped_world("corner")
        criterion = Clusters(regret=0.0)
        near, far = (9.0, 9.0), (9.0, 13.5)
        r0 = world.start_point()

        def at(cycle: int, c_near: float, c_far: float) -> Any:
            p_star = near if c_near < c_far else far
            r = report(cycle=cycle, origin=r0, fss=(near, far), c_new=(c_near, c_far),
                       p_star=p_star, fp_star_first=p_star, min_c_new=min(c_near, c_far),
                       c_fp_star=max(c_near, c_far) + 1.0)  # fmt: skip
            return criterion(view(r, r0, world))

        labels = criterion.clusters(world, [near, far])
        assert labels[0] != labels[1]
        first = at(1, 70.0, 71.0)  # near is p*: its cluster chosen
        assert first is not None
        # far becomes p* by a hair: the criterion keeps the target of near's cluster
        assert at(2, 70.05, 70.0) == first
        # far now clearly likelier: switch
        assert at(3, 72.0, 70.0) != first

    def test_forgets_its_cluster_in_a_new_episode(self) -> None:
        criterion = Clusters()
        criterion(view(report(c_new=(71.9, 70.0))))
        assert criterion._anchor == 10.0
        criterion(view(report(episode=2, c_new=(70.0, 71.9), p_star=2.0)))
        assert criterion._anchor == 2.0


class TestThePlannerGivesEachCNew:
    def test_for_every_fss_member_p_star_s_the_least(self) -> None:
        world = DEFAULT.world
        first, _, _, _ = whole_cycle(world, world.x0, world.prior)
        assert len(first.c_new) == len(first.fss)
        assert min(first.c_new) == first.min_c_new
        assert first.c_new[first.fss.index(first.p_star)] == first.min_c_new
        assert all(c < first.c_fp_star for c in first.c_new)

    def test_a_sliced_cycle_0_gives_inf_for_what_it_has_not_evaluated(self) -> None:
        world = DEFAULT.world
        slices, _, _, _, _ = sliced_cycle(world, world.x0, world.prior)
        partial = next(s for s in slices if s.pending > 0 and s.p_star is not None)
        assert sum(math.isinf(c) for c in partial.c_new) == partial.pending


class TestAskedOnceAReport:
    def test_the_commitment_s_view_and_the_executive_s_question_share_one_answer(self) -> None:
        class Counting(Stand):
            asked = 0

            def target(self, view: CycleView) -> Any | None:
                Counting.asked += 1
                return None

        criterion = Counting()
        strategy = Strategy("counting", criterion, paper_commitment)
        r = report()
        seen = strategy.assess(r, 0.0, WORLD)
        criterion(seen)
        assert Counting.asked == 1
        criterion(strategy.assess(dataclasses.replace(r), 0.0, WORLD))  # a new report
        assert Counting.asked == 2
