"""Where the deliberation tests' knowledge lives, and the IRIs of the paper's experiment
(fixtures/README.md). A plain module (not conftest) so that test files can import it by a unique name."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "fixtures"
DATA = Path(__file__).resolve().parent / "data"

PIONEER = "http://roboearth-deliberation.org/kb/pioneer.owl#pioneer-robot1"


def robot_files() -> list[Path]:
    real = FIXTURES / "robots"
    found = {p.name: p for p in sorted(real.glob("*.owl"))} if real.is_dir() else {}
    for p in sorted(DATA.glob("*.owl")):
        found.setdefault(p.name, p)
    return list(found.values())


def knowledge_paths() -> list[Path]:
    return [
        FIXTURES / "ontology",
        FIXTURES / "environment",
        FIXTURES / "recipes",
        FIXTURES / "annotations",
        *robot_files(),
    ]
