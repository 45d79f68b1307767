"""Where the deliberation tests' knowledge lives, and the IRIs of the paper's experiment
(fixtures/README.md). A plain module (not conftest) so that test files can import it by a unique name."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "fixtures"
DATA = Path(__file__).resolve().parent / "data"

AMIGO = "http://roboearth-deliberation.org/kb/amigo.owl#amigo-robot1"
COB = "http://roboearth-deliberation.org/kb/cob3-4.owl#cob3-4-robot1"
PIONEER = "http://roboearth-deliberation.org/kb/pioneer.owl#pioneer-robot1"
TASK = "http://roboearth-deliberation.org/kb/transport-drink.owl#TransportADrink"
WORLD_MAP = "http://roboearth-deliberation.org/kb/paper-world.owl#paper-world-map"
PARAMS = {"knowrob:objectActedOn": "world:coke1", "knowrob:toLocation": "world:bed1-top"}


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
