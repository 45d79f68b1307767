"""Where the read-only shared material (the real OWL corpus) lives: ``ROBOEARTH_SHARED`` if set,
else ``../shared`` beside the repository (how CI lays it out)."""
from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]


def shared_dir() -> Path | None:
    env = os.environ.get("ROBOEARTH_SHARED")
    for candidate in ([Path(env)] if env else []) + [REPO_ROOT.parent / "shared"]:
        if (candidate / "corpus").is_dir():
            return candidate
    return None


def corpus_owl_dir() -> Path | None:
    base = shared_dir()
    path = base / "corpus" / "owl" if base else None
    return path if path and path.is_dir() else None
