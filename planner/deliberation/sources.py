"""Knowledge documents as the pipeline receives them: (name, bytes, format) triples.

The site passes document revisions it holds in its database; the command line passes files. Both
become `Source` values, and each source is parsed at most once per content hash (parsing is the
slowest part of a cold run), so a second plan request on unchanged knowledge reuses the graphs.
"""

from __future__ import annotations

import hashlib
import threading
from dataclasses import dataclass, field
from pathlib import Path

from rdflib import Graph

from .errors import KnowledgeSourceError

RDF_SUFFIXES = (".owl", ".rdf", ".xml", ".ttl", ".n3", ".nt")


@dataclass(frozen=True)
class Source:
    """One knowledge document: a name for messages (file path or ``document@revision``), its bytes,
    and its RDF format (``"xml"``, ``"turtle"``, ...; ``None`` lets the reader sniff it)."""

    name: str
    data: bytes = field(repr=False)
    format: str | None = None

    @property
    def digest(self) -> str:
        return hashlib.sha256(self.data).hexdigest()


def sources_from_paths(paths) -> tuple[Source, ...]:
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


def sniff_format(source: Source) -> str:
    """RDF/XML when the document starts with markup, Turtle otherwise (KnowRob ships both)."""
    if source.format:
        return source.format
    suffix = Path(source.name).suffix.lower()
    if suffix in (".ttl", ".n3"):
        return "turtle"
    if suffix == ".nt":
        return "nt"
    head = source.data[:512].lstrip(b"\xef\xbb\xbf \t\r\n")
    return "xml" if head.startswith(b"<") else "turtle"


def parse_rdf_document(source: Source) -> Graph:
    """The one place that turns bytes into a graph. It uses the knowledge base's hardened reader
    (`planner.owl.parsing.parse_rdf`, which guards against entity expansion attacks) when present."""
    fmt = sniff_format(source)
    try:
        from planner.owl.parsing import OwlParseError, parse_rdf
    except ImportError:  # the hardened reader is not there yet: plain rdflib
        graph = Graph()
        try:
            graph.parse(data=source.data, format=fmt, publicID=None)
        except Exception as exc:  # rdflib raises many unrelated types; the message has line/column
            raise KnowledgeSourceError(f"{source.name}: cannot read as {fmt}: {exc}") from exc
        return graph
    try:
        return parse_rdf(source.data, format=fmt, source=source.name)
    except OwlParseError as exc:
        raise KnowledgeSourceError(str(exc)) from exc


class GraphCache:
    """Parsed graphs by content hash: unchanged documents are never parsed twice in a process."""

    def __init__(self, capacity: int = 256):
        self._graphs: dict[str, Graph] = {}
        self._capacity = capacity
        self._lock = threading.Lock()

    def graph(self, source: Source) -> Graph:
        key = source.digest
        with self._lock:
            cached = self._graphs.get(key)
        if cached is not None:
            return cached
        graph = parse_rdf_document(source)
        with self._lock:
            if len(self._graphs) >= self._capacity:
                self._graphs.pop(next(iter(self._graphs)))
            self._graphs[key] = graph
        return graph

    def clear(self) -> None:
        with self._lock:
            self._graphs.clear()
