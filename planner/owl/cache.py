"""The one cached parse: a document's bytes become a graph at most once per process.

Every reader of stored knowledge (the site's pages and API, the planner's pipeline, the simulator)
calls :func:`parse_cached`, so one revision is parsed along one path, by the one safe parser
(:func:`planner.owl.parsing.parse_rdf`), and a second request for unchanged content reuses the graph.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict

import rdflib

from .formats import format_named, guess_format
from .parsing import DEFAULT_MAX_TRIPLES, OwlLimitError, OwlParseError, parse_rdf

__all__ = ["GraphLru", "parse_cached", "clear_cache", "DEFAULT_CACHE"]

# How much the process-wide cache keeps: at most this many graphs, and at most this many triples in
# all (KnowRob's knowrob.owl is about 30,000 triples; the parser refuses more than 500,000 per document).
CACHE_MAX_GRAPHS = 128
CACHE_MAX_TRIPLES = 2_000_000

_Key = tuple[str, str, str]


class GraphLru:
    """A thread-safe least-recently-used cache of parsed graphs, bounded by count and by triples.

    Concurrent requests for the same key parse once: the first caller parses, the others wait for it.
    A document that fails to parse is not cached (each caller gets the same :class:`OwlParseError`).
    """

    def __init__(self, *, max_graphs: int = CACHE_MAX_GRAPHS, max_triples: int = CACHE_MAX_TRIPLES) -> None:
        self.max_graphs = max_graphs
        self.max_triples = max_triples
        self._graphs: OrderedDict[_Key, rdflib.Graph] = OrderedDict()
        self._triples = 0
        self._lock = threading.Lock()
        self._in_flight: dict[_Key, threading.Lock] = {}
        self.hits = 0
        self.misses = 0

    def __len__(self) -> int:
        with self._lock:
            return len(self._graphs)

    def get(
        self,
        data: bytes,
        *,
        format: str | None = None,
        base_iri: str | None = None,
        source_name: str = "<upload>",
        max_triples: int | None = None,
    ) -> rdflib.Graph:
        """See :func:`parse_cached`."""
        limit = DEFAULT_MAX_TRIPLES if max_triples is None else max_triples
        graph = self._get(data, format, base_iri, source_name, limit)
        if len(graph) > limit:  # parsed earlier under a larger limit
            raise OwlLimitError(
                f"the document ({len(data):,} bytes) holds {len(graph):,} triples, more than the {limit:,} "
                "allowed here (max_triples); split it into several documents linked by owl:imports",
                limit="max_triples",
                input_bytes=len(data),
                source=source_name,
            )
        return graph

    def _get(self, data: bytes, format: str | None, base_iri: str | None, source_name: str, limit: int) -> rdflib.Graph:
        name = _format_name(data, format, source_name)
        key: _Key = (hashlib.sha256(data).hexdigest(), name, base_iri or "")
        while True:
            with self._lock:
                graph = self._graphs.get(key)
                if graph is not None:
                    self._graphs.move_to_end(key)
                    self.hits += 1
                    return graph
                waiting = self._in_flight.get(key)
                if waiting is None:
                    mine = self._in_flight[key] = threading.Lock()
                    mine.acquire()
                    break
            with waiting:  # another thread is parsing the same bytes: wait, then look again
                pass
        try:
            graph = parse_rdf(data, format=name, source=source_name, base_iri=base_iri, max_triples=limit)
            with self._lock:
                self.misses += 1
                self._store(key, graph)
            return graph
        finally:
            with self._lock:
                del self._in_flight[key]
            mine.release()

    def _store(self, key: _Key, graph: rdflib.Graph) -> None:
        size = len(graph)
        if size > self.max_triples:
            return  # bigger than the whole cache: serve it, keep nothing
        self._graphs[key] = graph
        self._triples += size
        while len(self._graphs) > self.max_graphs or self._triples > self.max_triples:
            _, evicted = self._graphs.popitem(last=False)
            self._triples -= len(evicted)

    def clear(self) -> None:
        with self._lock:
            self._graphs.clear()
            self._triples = 0


def _format_name(data: bytes, format: str | None, source_name: str) -> str:
    if format is None:
        return guess_format(data, source_name if not source_name.startswith("<") else None)
    try:
        return format_named(format).name
    except ValueError as exc:
        raise OwlParseError(str(exc), source=source_name) from None


DEFAULT_CACHE = GraphLru()


def parse_cached(
    data: bytes,
    *,
    format: str | None = None,
    base_iri: str | None = None,
    source_name: str = "<upload>",
    max_triples: int | None = None,
) -> rdflib.Graph:
    """The graph of ``data``, parsed once per process by the safe parser and then shared.

    ``format`` is a name, alias or media type from :data:`planner.owl.formats.FORMATS` (None: guessed
    from ``source_name`` as a file name and from the content). ``base_iri`` resolves relative IRIs
    (pass the document's ontology IRI or its URL). ``source_name`` is what error messages call the
    document (a file path, ``slug@r3``); it is not part of the cache key. ``max_triples`` (None:
    :data:`planner.owl.parsing.DEFAULT_MAX_TRIPLES`) refuses a larger document with
    :class:`planner.owl.parsing.OwlLimitError`.

    The cache is keyed by sha256 of the bytes + format + base IRI, thread-safe, and bounded
    (:data:`CACHE_MAX_GRAPHS` graphs, :data:`CACHE_MAX_TRIPLES` triples, least recently used first
    out). The returned graph is shared between callers: **do not modify it** (copy it first, e.g.
    ``g2 = rdflib.Graph(); g2 += g``). Raises :class:`planner.owl.parsing.OwlParseError` (or a
    subclass such as :class:`planner.owl.parsing.OwlLimitError`) for a document that cannot be
    accepted; failures are not cached.
    """
    return DEFAULT_CACHE.get(data, format=format, base_iri=base_iri, source_name=source_name, max_triples=max_triples)


def clear_cache() -> None:
    """Forget every cached graph (tests, or after a bulk change)."""
    DEFAULT_CACHE.clear()
