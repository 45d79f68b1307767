"""Knowledge for the deliberation tests: the paper's experiment fixtures (fixtures/), the robots'
SRDL, and the real corpus (fixtures/corpus, located by the root conftest's ``corpus_dir``).

The robots' SRDL is the one ``python -m simulator urdf2srdl`` generated into fixtures/robots/; the
armless Pioneer-like robot is a test-only SRDL (tests/deliberation/data/) written to the same
fixtures/README.md contract.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from deliberation_data import knowledge_paths

from planner.deliberation.knowledge import Knowledge
from planner.deliberation.sources import GraphCache, Source, sources_from_paths

_GRAPHS = GraphCache()


@pytest.fixture(scope="session")
def paper_sources() -> tuple[Source, ...]:
    return sources_from_paths(knowledge_paths())


@pytest.fixture(scope="session")
def paper_kb(paper_sources) -> Knowledge:
    return Knowledge.merge([_GRAPHS.graph(s) for s in paper_sources], [s.name for s in paper_sources])


@pytest.fixture(scope="session")
def corpus_owl(corpus_dir) -> Path:
    return corpus_dir / "owl"


@pytest.fixture(scope="session")
def corpus_kb(corpus_owl) -> Knowledge:
    """The readable corpus files (the malformed upstream ones are left out here; their rejection is
    tested separately)."""
    sources = [
        s
        for s in sources_from_paths([corpus_owl])
        if "cabinet_model" not in s.name and "exploration-recipe" not in s.name
    ]
    return Knowledge.merge([_GRAPHS.graph(s) for s in sources], [s.name for s in sources])
