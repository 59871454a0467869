"""The suite's own machinery: the order in which its tests are handed out."""

from __future__ import annotations

import pytest


def test_the_slow_tests_are_scheduled_first(request: pytest.FixtureRequest) -> None:
    """tests/conftest.py sorts the ``slow`` tests to the front of the collection, which is
    the order pytest-xdist hands them out in, so that no long test starts last."""
    slow = [item.get_closest_marker("slow") is not None for item in request.session.items]
    assert slow == sorted(slow, reverse=True)
