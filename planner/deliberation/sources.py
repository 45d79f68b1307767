"""Knowledge documents as the pipeline receives them: (name, bytes, format) triples.

The site passes document revisions it holds in its database; the command line passes files. Both
become `Source` values, and each is parsed by the knowledge base's one safe parser through its one
cache (:func:`planner.owl.cache.parse_cached`): at most once per process for the same content, so a
second plan request on unchanged knowledge, or a page that already read the revision, reuses the graph.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path

from rdflib import Graph

from planner.owl.cache import clear_cache, parse_cached
from planner.owl.parsing import OwlParseError

from .errors import KnowledgeSourceError

RDF_SUFFIXES = (".owl", ".rdf", ".xml", ".ttl", ".n3", ".nt", ".jsonld")


@dataclass(frozen=True)
class Source:
    """One knowledge document: a name for messages (file path or ``document@revision``), its bytes,
    its RDF format (``"xml"``, ``"turtle"``, ...; ``None``: guessed from the name's extension and the
    content) and the base IRI its relative IRIs resolve against (the site passes the document's)."""

    name: str
    data: bytes = field(repr=False)
    format: str | None = None
    base_iri: str | None = None

    @property
    def digest(self) -> str:
        """What the source parses to, as a hash: its bytes, and its base IRI when it has one."""
        if self.base_iri is None:
            return hashlib.sha256(self.data).hexdigest()
        return hashlib.sha256(self.base_iri.encode("utf-8") + b"\0" + self.data).hexdigest()


def sources_from_paths(paths: Iterable[str | PathLike[str]]) -> tuple[Source, ...]:
    """Files and directories (searched recursively for RDF documents, in sorted order) as sources."""
    found: list[Path] = []
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            found.extend(p for p in sorted(path.rglob("*")) if p.suffix.lower() in RDF_SUFFIXES and p.is_file())
        elif path.is_file():
            found.append(path)
        else:
            raise KnowledgeSourceError(f"{path}: no such file or directory; pass OWL files or folders holding them")
    return tuple(Source(str(p), p.read_bytes(), None) for p in found)


def parse_rdf_document(source: Source) -> Graph:
    """The graph of ``source``, from the one cached safe parse (shared: do not modify it).

    Raises :class:`KnowledgeSourceError` naming the source, line and column for a document the
    parser refuses (malformed, hostile or too large).
    """
    try:
        return parse_cached(source.data, format=source.format, base_iri=source.base_iri, source_name=source.name)
    except OwlParseError as exc:
        raise KnowledgeSourceError(str(exc)) from exc


class GraphCache:
    """The pipeline's view of the process-wide parse cache (:func:`planner.owl.cache.parse_cached`).

    Kept so callers can say "the graphs of this pipeline"; the graphs themselves live in the one
    shared, bounded cache, so the site and the planner never parse the same revision twice.
    """

    def graph(self, source: Source) -> Graph:
        return parse_rdf_document(source)

    def clear(self) -> None:
        """Empty the shared cache (a cold start, e.g. for a benchmark); it is keyed by content, so a
        stale graph is never served without this."""
        clear_cache()
