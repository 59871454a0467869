"""Session set-up shared by every test."""

from __future__ import annotations

import signal
from collections.abc import Iterator

import pytest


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
