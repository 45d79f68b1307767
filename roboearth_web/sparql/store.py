"""Where the SPARQL graphs live: an embedded on-disk pyoxigraph store, or any SPARQL 1.1 store over the
protocol (Oxigraph server, Apache Jena Fuseki). No Django here (the benchmark imports it).

Both adapters do the same three things: replace one named graph atomically (one SPARQL Update request:
``DROP SILENT GRAPH``, then ``INSERT DATA`` of the graph and of its marker), read the markers (which
revision each graph holds, in the graph :data:`META_GRAPH`), and evaluate a query over an explicit
dataset -- the default graph and the named graphs the caller may read, passed beside the query
(pyoxigraph's ``default_graph``/``named_graphs``; the protocol's ``default-graph-uri``/``named-graph-uri``),
which override whatever ``FROM``/``FROM NAMED`` the query text says. The result of a query is lazy
(an iterator of solutions or triples) so that the caller can stop reading at a deadline or a row limit.
"""

from __future__ import annotations

import io
import threading
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import pyoxigraph as ox
import rdflib

META_GRAPH = "urn:roboearth:sparql:meta"
MARKER = "urn:roboearth:sparql:holds"
# The dataset when the caller may read nothing: a graph that never exists. (An empty list of graphs
# would mean "not given" to a protocol server, and then the server's own default would apply.)
NO_GRAPH = "urn:roboearth:sparql:no-graph"


class SparqlStoreError(RuntimeError):
    """The store cannot be reached or refused a request (not the caller's fault)."""


class SparqlStoreBusyError(SparqlStoreError):
    """The embedded store is held by another process."""


@dataclass
class RemoteSyntaxError(Exception):
    """The remote store refused the query (HTTP 400) with this message."""

    message: str


class SparqlStore(Protocol):
    name: str

    def replace_graph(self, graph: str, ntriples: str, marker: str) -> None: ...

    def drop_graph(self, graph: str) -> None: ...

    def clear(self) -> None: ...

    def markers(self) -> dict[str, str]: ...

    def query(
        self, text: str, *, default_graphs: list[str], named_graphs: list[str], timeout: float
    ) -> bool | ox.QuerySolutions | Iterator[ox.Triple] | RemoteSolutions: ...


# --------------------------------------------------------------------------------------------
# rdflib graph -> N-Triples that pyoxigraph (and every SPARQL store) accepts


def graph_ntriples(graph: rdflib.Graph) -> tuple[str, int]:
    """The graph as N-Triples written by pyoxigraph (so every term is valid for a SPARQL store), and how
    many triples were left out because a store cannot hold them (an IRI with spaces, a bad language tag:
    rdflib reads them, RDF forbids them). Blank nodes get labels fresh to this graph."""
    blanks: dict[rdflib.BNode, ox.BlankNode] = {}
    skipped = 0

    def term(node: rdflib.term.Node) -> ox.NamedNode | ox.BlankNode | ox.Literal:
        if isinstance(node, rdflib.URIRef):
            return ox.NamedNode(str(node))
        if isinstance(node, rdflib.BNode):
            if node not in blanks:
                blanks[node] = ox.BlankNode()
            return blanks[node]
        if isinstance(node, rdflib.Literal):
            if node.language:
                return ox.Literal(str(node), language=node.language)
            if node.datatype:
                return ox.Literal(str(node), datatype=ox.NamedNode(str(node.datatype)))
            return ox.Literal(str(node))
        raise ValueError(f"unsupported term {node!r}")

    triples: list[ox.Triple] = []
    for s, p, o in graph:
        try:
            triples.append(ox.Triple(term(s), term(p), term(o)))  # type: ignore[arg-type]
        except (ValueError, TypeError):
            skipped += 1
    data = ox.serialize(triples, format=ox.RdfFormat.N_TRIPLES)
    return (data or b"").decode("utf-8"), skipped


def _iri(value: str) -> str:
    if any(c in value for c in '<>"{}|^`\\ \n\r\t'):
        raise ValueError(f"{value!r} is not a valid graph IRI")
    return f"<{value}>"


def _literal(value: str) -> str:
    return '"' + value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\r", "\\r") + '"'


def replace_graph_update(graph: str, ntriples: str, marker: str) -> str:
    """One SPARQL Update request: the graph's new content and its marker, or nothing (it is atomic)."""
    g = _iri(graph)
    return (
        f"DROP SILENT GRAPH {g} ;\n"
        f"DELETE WHERE {{ GRAPH <{META_GRAPH}> {{ {g} <{MARKER}> ?old }} }} ;\n"
        f"INSERT DATA {{ GRAPH <{META_GRAPH}> {{ {g} <{MARKER}> {_literal(marker)} }}\n"
        f"GRAPH {g} {{\n{ntriples}}} }}"
    )


def drop_graph_update(graph: str) -> str:
    g = _iri(graph)
    return f"DROP SILENT GRAPH {g} ;\nDELETE WHERE {{ GRAPH <{META_GRAPH}> {{ {g} <{MARKER}> ?old }} }}"


MARKERS_QUERY = f"SELECT ?g ?m WHERE {{ GRAPH <{META_GRAPH}> {{ ?g <{MARKER}> ?m }} }}"


# --------------------------------------------------------------------------------------------
# embedded: pyoxigraph on disk


class EmbeddedStore:
    """A pyoxigraph (RocksDB) store in a directory, opened on first use by this process. RocksDB lets one
    process open it for writing: a second one (another web process, ``sparql_rebuild`` while the server
    runs) gets :class:`SparqlStoreBusyError` with what to do."""

    def __init__(self, directory: Path | str | None):
        self.directory = Path(directory) if directory is not None else None
        self.name = f"pyoxigraph at {self.directory}" if self.directory else "pyoxigraph in memory"
        self._store: ox.Store | None = None
        self._lock = threading.Lock()
        self._markers: dict[str, str] | None = None  # this process is the only writer: cached

    @property
    def is_open(self) -> bool:
        return self._store is not None

    def _open(self) -> ox.Store:
        if self._store is not None:
            return self._store
        with self._lock:
            if self._store is None:
                try:
                    if self.directory is not None:
                        self.directory.mkdir(parents=True, exist_ok=True)
                        self._store = ox.Store(str(self.directory))
                    else:
                        self._store = ox.Store()
                except OSError as exc:
                    if "lock" in str(exc).lower():
                        raise SparqlStoreBusyError(
                            f"the SPARQL store {self.directory} is open in another process (only one process "
                            "may use the embedded store: stop the other one, or run an Oxigraph server and set "
                            "SPARQL_ENDPOINT)"
                        ) from None
                    raise SparqlStoreError(f"cannot open the SPARQL store {self.directory}: {exc}") from None
        return self._store

    def close(self) -> None:
        with self._lock:
            self._store = None
            self._markers = None

    def _update(self, text: str) -> None:
        try:
            self._open().update(text)
        except (OSError, SyntaxError) as exc:
            raise SparqlStoreError(f"the SPARQL store refused an update: {exc}") from None

    def replace_graph(self, graph: str, ntriples: str, marker: str) -> None:
        self._update(replace_graph_update(graph, ntriples, marker))
        if self._markers is not None:
            self._markers[graph] = marker

    def drop_graph(self, graph: str) -> None:
        self._update(drop_graph_update(graph))
        if self._markers is not None:
            self._markers.pop(graph, None)

    def clear(self) -> None:
        self._open().clear()
        self._markers = {}

    def markers(self) -> dict[str, str]:
        if self._markers is None:
            self._markers = {str(row["g"].value): str(row["m"].value) for row in self._open().query(MARKERS_QUERY)}
        return dict(self._markers)

    def query(
        self, text: str, *, default_graphs: list[str], named_graphs: list[str], timeout: float
    ) -> bool | ox.QuerySolutions | Iterator[ox.Triple]:
        result = self._open().query(
            text,
            default_graph=[ox.NamedNode(g) for g in default_graphs or [NO_GRAPH]],
            named_graphs=[ox.NamedNode(g) for g in named_graphs or [NO_GRAPH]],
        )
        if isinstance(result, ox.QueryBoolean):
            return bool(result)
        return result


# --------------------------------------------------------------------------------------------
# at scale: any SPARQL 1.1 store over the protocol


@dataclass
class RemoteSolutions:
    """SELECT results read from a protocol server, lazily, as pyoxigraph parses them."""

    variables: list[ox.Variable]
    rows: Iterator[ox.QuerySolution]

    def __iter__(self) -> Iterator[ox.QuerySolution]:
        return self.rows


class RemoteStore:
    """A SPARQL 1.1 protocol server: queries go to ``query_url``, updates to ``update_url`` (Oxigraph:
    ``http://host:7878/query`` and ``/update``; Fuseki: ``http://host:3030/DATASET/query`` and ``/update``)."""

    def __init__(self, query_url: str, update_url: str | None = None, *, write_timeout: float = 120.0):
        if not query_url.startswith(("http://", "https://")):
            raise ValueError(f"SPARQL_ENDPOINT {query_url!r} is not an http(s) URL")
        parts = urllib.parse.urlsplit(query_url)
        if parts.path in ("", "/"):
            query_url = query_url.rstrip("/") + "/query"
        if update_url is None:
            base, _, last = query_url.rstrip("/").rpartition("/")
            update_url = f"{base}/update" if last in ("query", "sparql") else query_url
        self.query_url = query_url
        self.update_url = update_url
        self.write_timeout = write_timeout
        self.name = f"SPARQL server at {query_url}"

    def _post(self, url: str, fields: list[tuple[str, str]], accept: str, timeout: float):
        body = urllib.parse.urlencode(fields).encode("utf-8")
        request = urllib.request.Request(
            url,
            data=body,
            method="POST",
            headers={"Content-Type": "application/x-www-form-urlencoded", "Accept": accept},
        )
        try:
            return urllib.request.urlopen(request, timeout=timeout)  # noqa: S310 (configured http(s) URL)
        except urllib.error.HTTPError as exc:
            message = exc.read(4000).decode("utf-8", "replace").strip()
            if exc.code == 400:
                raise RemoteSyntaxError(message or "the SPARQL server refused the query") from None
            raise SparqlStoreError(f"{self.name} answered {exc.code}: {message[:300]}") from None
        except (urllib.error.URLError, OSError) as exc:
            reason = getattr(exc, "reason", exc)
            raise SparqlStoreError(f"{self.name} cannot be reached: {reason}") from None

    def _update(self, text: str) -> None:
        try:
            with self._post(self.update_url, [("update", text)], "*/*", self.write_timeout) as response:
                response.read()
        except RemoteSyntaxError as exc:
            raise SparqlStoreError(f"{self.name} refused an update: {exc.message[:300]}") from None

    def replace_graph(self, graph: str, ntriples: str, marker: str) -> None:
        self._update(replace_graph_update(graph, ntriples, marker))

    def drop_graph(self, graph: str) -> None:
        self._update(drop_graph_update(graph))

    def clear(self) -> None:
        self._update("CLEAR ALL")

    def markers(self) -> dict[str, str]:
        result = self.query(MARKERS_QUERY, default_graphs=[], named_graphs=[META_GRAPH], timeout=self.write_timeout)
        assert isinstance(result, RemoteSolutions)
        return {str(row["g"].value): str(row["m"].value) for row in result}

    def query(
        self, text: str, *, default_graphs: list[str], named_graphs: list[str], timeout: float
    ) -> bool | RemoteSolutions | Iterator[ox.Triple]:
        fields = [("query", text)]
        fields += [("default-graph-uri", g) for g in default_graphs or [NO_GRAPH]]
        fields += [("named-graph-uri", g) for g in named_graphs or [NO_GRAPH]]
        accept = "application/sparql-results+json, application/n-triples;q=0.9"
        response = self._post(self.query_url, fields, accept, timeout)
        content_type = response.headers.get_content_type()
        if content_type == "application/sparql-results+json":
            parsed = ox.parse_query_results(response, format=ox.QueryResultsFormat.JSON)
            if isinstance(parsed, ox.QueryBoolean):
                response.close()
                return bool(parsed)
            return RemoteSolutions(variables=list(parsed.variables), rows=_closing(parsed, response))
        if content_type in ("application/n-triples", "text/plain"):
            return (q.triple for q in _closing(ox.parse(response, format=ox.RdfFormat.N_TRIPLES), response))
        response.close()
        raise SparqlStoreError(f"{self.name} answered in {content_type}, not SPARQL JSON or N-Triples")


def _closing(items: Iterable, response: io.IOBase) -> Iterator:
    try:
        yield from items
    finally:
        response.close()
