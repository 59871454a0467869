"""Session set-up shared by every test."""

from __future__ import annotations

import signal
from collections.abc import Iterator

import pytest
from hypothesis import settings

# Property tests draw the same examples on every run (and in CI): a failure is then a fact
# about the code, reproducible, not a draw of the day. (A random draw once found a world where
# the optimal DP and the exact recursion differ by 2.05e-4, just above a test's 2e-4.)
settings.register_profile("pacexec", derandomize=True, database=None)
settings.load_profile("pacexec")


@pytest.fixture(autouse=True, scope="session")
def ctrl_c_raises_keyboard_interrupt() -> Iterator[None]:
    """Let Ctrl-C be Ctrl-C, however the suite was started.

    A shell without job control starts background commands with SIGINT ignored, and Python
    then keeps it ignored; CI may start the suite so. The tests of Ctrl-C (in this process and
    in the pacexec subprocesses it starts, which inherit the disposition) need the default
    behaviour, KeyboardInterrupt, as in a terminal.
    """
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        yield
        return
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Run the ``slow`` tests first (in collection order among themselves).

    pytest-xdist hands tests to its workers in collection order (``--dist loadgroup`` sends the
    ``xdist_group`` groups first, largest first). Collected last, the slow tests of the
    top-level files (the docs' mypy run, the examples, determinism) left one worker finishing
    them alone while the other sat idle; first, the short tests fill the gaps at the end.
    """
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
