"""``python -m pacexec``: the command line (see :mod:`pacexec._edges.cli`)."""

from __future__ import annotations

import sys

from ._edges.cli import main

if __name__ == "__main__":
    sys.exit(main())
