"""``python -m planner.shop DOMAIN PROBLEM``: the same as ``python -m planner shop``."""

from __future__ import annotations

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
