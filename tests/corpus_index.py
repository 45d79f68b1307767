"""The kinds that ``fixtures/corpus/README.md`` gives the corpus OWL files, as knowledge-base kinds."""

from __future__ import annotations

import re
from pathlib import Path

KIND_OF_INDEX = {"srdl": "robot", "map": "environment", "object-model": "ontology"}


def corpus_kinds(corpus_dir: Path) -> dict[str, str]:
    """File name -> kind, from the table rows ``| `owl/NAME.owl` | kind | ...``."""
    kinds = {}
    for line in (corpus_dir / "README.md").read_text().splitlines():
        match = re.match(r"\| `owl/(\S+\.owl)` \| (\S+) \|", line)
        if match:
            kinds[match.group(1)] = KIND_OF_INDEX.get(match.group(2), match.group(2))
    return kinds
