"""The consistency criteria by name: what :func:`pacexec.with_consistency` replaces, or not,
the name a strategy's criterion goes by, and each mission's own copy of a criterion."""

from __future__ import annotations

import pytest

from pacexec import (
    CONSISTENCY_NAMES,
    STRATEGIES,
    Clusters,
    ExpectedGain,
    Stand,
    TargetCriterion,
    towards_target_min,
    with_consistency,
)
from pacexec._executive.strategies import consistency_name

HIDING_FAMILY = ["hiding", "sliced", "prepared", "sliced-nearest"]
STEERING = ["parallel", "oracle", *HIDING_FAMILY]
"""The built-in strategies that head by the FSS: their criterion may be replaced."""


def test_parallel_and_oracle_keep_the_strict_criterion_and_the_hiding_family_expected_gain() -> (
    None
):
    named = {name: consistency_name(s) for name, s in STRATEGIES.items()}
    assert named == {
        "parallel": "strict",
        "sequential": None,
        "oracle": "strict",
        "naive": None,
        "hiding": "expected-gain",
        "sliced": "expected-gain",
        "prepared": "expected-gain",
        "sliced-nearest": "expected-gain",
        "goodwin": None,
    }
    for name in HIDING_FAMILY:
        criterion = STRATEGIES[name].consistency
        assert isinstance(criterion, ExpectedGain)
        assert (criterion.spread, criterion.reversal, criterion.hop) == (0.5, 1.0, 0.0)


@pytest.mark.parametrize(
    ("name", "kind"), [("expected-gain", ExpectedGain), ("clusters", Clusters), ("stand", Stand)]
)
@pytest.mark.parametrize("strategy", STEERING)
def test_a_named_criterion_replaces_the_strategys_own_and_nothing_else(
    strategy: str, name: str, kind: type
) -> None:
    built_in = STRATEGIES[strategy]
    before = built_in.consistency
    changed = with_consistency(built_in, name)

    assert isinstance(changed.consistency, kind)
    assert changed.consistency is not before
    assert consistency_name(changed) == name
    assert (changed.name, changed.commitment, changed.slicing, changed.preparing) == (
        built_in.name,
        built_in.commitment,
        built_in.slicing,
        built_in.preparing,
    )
    assert built_in.consistency is before  # the registry's strategy is untouched


@pytest.mark.parametrize("strategy", STEERING)
def test_strict_gives_every_steering_strategy_the_papers_criterion(strategy: str) -> None:
    strict = with_consistency(STRATEGIES[strategy], "strict")
    assert strict.consistency is towards_target_min
    assert consistency_name(strict) == "strict"


@pytest.mark.parametrize("strategy", ["sequential", "naive", "goodwin"])
@pytest.mark.parametrize("name", CONSISTENCY_NAMES)
def test_a_strategy_that_heads_elsewhere_by_design_comes_back_as_it_is(
    strategy: str, name: str
) -> None:
    assert with_consistency(STRATEGIES[strategy], name) is STRATEGIES[strategy]


def test_each_call_builds_a_fresh_criterion() -> None:
    # Clusters remembers its cluster through an episode: two missions must not share one
    first = with_consistency(STRATEGIES["hiding"], "clusters").consistency
    second = with_consistency(STRATEGIES["hiding"], "clusters").consistency

    assert first is not second


def test_a_mission_runs_on_its_own_copy_of_a_criterion_that_remembers() -> None:
    shared = with_consistency(STRATEGIES["hiding"], "clusters")
    criterion = shared.consistency
    assert isinstance(criterion, Clusters)
    criterion._anchor = 4.0  # as if a mission had chosen a cluster
    criterion._asked = (object(), 0.0)

    own = shared.for_mission().consistency

    assert isinstance(own, Clusters)
    assert own is not criterion
    assert (own.link, own.regret, own.hysteresis, own.spread) == (
        criterion.link,
        criterion.regret,
        criterion.hysteresis,
        criterion.spread,
    )
    assert (own._anchor, own._episode, own._asked) == (None, None, None)
    assert criterion._anchor == 4.0  # the shared one is left as it was
    strict = STRATEGIES["parallel"]
    assert strict.for_mission() is strict  # nothing to copy
    assert isinstance(STRATEGIES["hiding"].for_mission().consistency, TargetCriterion)


def test_an_unknown_name_is_refused_with_the_choices() -> None:
    with pytest.raises(ValueError, match="unknown consistency criterion 'greedy'; expected one of "
                       "strict, expected-gain, clusters, stand"):  # fmt: skip
        with_consistency(STRATEGIES["hiding"], "greedy")
