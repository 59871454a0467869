"""The consistency criteria by name: what :func:`pacexec.with_consistency` replaces, or not."""

from __future__ import annotations

import pytest

from pacexec import (
    CONSISTENCY_NAMES,
    STRATEGIES,
    Clusters,
    ExpectedGain,
    Stand,
    towards_target_min,
    with_consistency,
)

STRICT_ONES = [name for name, s in STRATEGIES.items() if s.consistency is towards_target_min]


def test_the_strict_criterion_is_the_one_of_parallel_oracle_and_the_hiding_family() -> None:
    assert STRICT_ONES == ["parallel", "oracle", "hiding", "sliced", "prepared", "sliced-nearest"]


@pytest.mark.parametrize(
    ("name", "kind"), [("expected-gain", ExpectedGain), ("clusters", Clusters), ("stand", Stand)]
)
@pytest.mark.parametrize("strategy", STRICT_ONES)
def test_a_named_criterion_replaces_the_strict_one_and_nothing_else(
    strategy: str, name: str, kind: type
) -> None:
    built_in = STRATEGIES[strategy]
    changed = with_consistency(built_in, name)

    assert isinstance(changed.consistency, kind)
    assert (changed.name, changed.commitment, changed.slicing, changed.preparing) == (
        built_in.name,
        built_in.commitment,
        built_in.slicing,
        built_in.preparing,
    )
    assert built_in.consistency is towards_target_min  # the registry's strategy is untouched


@pytest.mark.parametrize("strategy", ["sequential", "naive", "goodwin"])
@pytest.mark.parametrize("name", CONSISTENCY_NAMES)
def test_a_strategy_that_heads_elsewhere_by_design_comes_back_as_it_is(
    strategy: str, name: str
) -> None:
    assert with_consistency(STRATEGIES[strategy], name) is STRATEGIES[strategy]


def test_strict_changes_nothing() -> None:
    assert with_consistency(STRATEGIES["hiding"], "strict") is STRATEGIES["hiding"]


def test_each_call_builds_a_fresh_criterion() -> None:
    # Clusters remembers its cluster through an episode: two missions must not share one
    first = with_consistency(STRATEGIES["hiding"], "clusters").consistency
    second = with_consistency(STRATEGIES["hiding"], "clusters").consistency

    assert first is not second


def test_an_unknown_name_is_refused_with_the_choices() -> None:
    with pytest.raises(ValueError, match="unknown consistency criterion 'greedy'; expected one of "
                       "strict, expected-gain, clusters, stand"):  # fmt: skip
        with_consistency(STRATEGIES["hiding"], "greedy")
