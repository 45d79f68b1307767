"""What machine a benchmark ran on, for the first line of every bench script's output."""

import os
import platform
from pathlib import Path


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown cpu"


def describe(*extra: str) -> str:
    """``Intel(R) Xeon(R) ..., 2 cores, Python 3.11.7, Linux 6.x`` plus any extra facts."""
    parts = [
        cpu_model(),
        f"{os.cpu_count()} cores",
        f"Python {platform.python_version()}",
        f"{platform.system()} {platform.release()}",
        *extra,
    ]
    return ", ".join(parts)
