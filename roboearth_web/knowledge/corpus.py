"""Where the real material lives: the KnowRob/RoboEarth OWL corpus, the robots' URDFs and SHOP3's
benchmark problems. They ship in the repository under ``fixtures/corpus/`` (origins and licences in
``fixtures/corpus/README.md``). ``ROBOEARTH_SHARED`` optionally points at another copy laid out as
``corpus/owl``, ``corpus/robots`` and ``benchmarks/shop``.

No Django here: the benchmark scripts and the planner's tests import it without settings.
"""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
BUNDLED = REPO_ROOT / "fixtures" / "corpus"


class CorpusNotFound(FileNotFoundError):
    """The override names a folder that does not hold the expected material."""


def _override() -> Path | None:
    env = os.environ.get("ROBOEARTH_SHARED")
    return Path(env) if env else None


def _existing(path: Path, what: str) -> Path:
    if not path.is_dir():
        hint = " (ROBOEARTH_SHARED is set; unset it to use the copy in fixtures/corpus/)" if _override() else ""
        raise CorpusNotFound(f"{what} not found at {path}{hint}")
    return path


def corpus_dir() -> Path:
    """The folder holding ``owl/`` (the OWL corpus) and ``robots/`` (URDFs with their meshes)."""
    base = _override()
    return _existing(base / "corpus" if base else BUNDLED, "the real corpus")


def corpus_owl_dir() -> Path:
    return _existing(corpus_dir() / "owl", "the OWL corpus")


def robots_dir() -> Path:
    return _existing(corpus_dir() / "robots", "the real robot descriptions")


def shop_benchmarks_dir() -> Path:
    """SHOP3's own domains, problems and results (``blocks/``, ``logistic/``, ``toy/``, ``features/``,
    ``expected/``)."""
    base = _override()
    return _existing(base / "benchmarks" / "shop" if base else BUNDLED / "shop", "SHOP3's benchmark problems")


# The paper's experiment: the project's own knowledge under fixtures/, one folder per kind.
FIXTURE_KINDS = {
    "ontology": "ontology",
    "environment": "environment",
    "robots": "robot",
    "recipes": "recipe",
    "annotations": "annotation",
}


def fixture_files(root: Path | None = None) -> list[Path]:
    """The project's own OWL files (``fixtures/<kind folder>/*.owl|.ttl``), not the bundled corpus."""
    fixtures = (root or REPO_ROOT) / "fixtures"
    return sorted(
        p for folder in FIXTURE_KINDS for p in (fixtures / folder).glob("*") if p.suffix.lower() in (".owl", ".ttl")
    )


def fixture_kind(path: Path) -> str | None:
    """The knowledge-base kind of a fixture file, from its folder."""
    return FIXTURE_KINDS.get(path.parent.name)
