"""``python -m pacexec``: the command line (see :mod:`pacexec._edges.cli`)."""

from __future__ import annotations

import signal
import sys

from ._edges.cli import main

if __name__ == "__main__":
    status = main()
    # The status is decided: a late Ctrl-C must not turn it into a death by signal at exit.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.exit(status)
