"""``python -m knotshift``: the same as the ``knotshift`` command (see :mod:`knotshift.cli`)."""

from __future__ import annotations

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
