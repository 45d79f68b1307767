"""SPARQL over the knowledge base: one named graph per document (its current revision), queried over
exactly the graphs the caller may read.

- **Privacy**: the dataset of every query is built here, from ``knowledge.selectors.document_list`` (the
  same rule as every page): the default graph is the union of the readable documents' graphs, the named
  graphs are those graphs. A query's own ``FROM``/``FROM NAMED`` (or the protocol's ``default-graph-uri``/
  ``named-graph-uri``) can only narrow that: graphs the caller may not read are dropped from them, as
  graphs that do not exist are. The store is given the dataset explicitly, which overrides the query's.
- **In step**: a document's graph is replaced when its current revision changes and dropped when the
  document goes (``signals.py``, after the transaction commits), and before every query the stored
  markers (which revision each graph holds) are compared with the database, so a change made by
  another process (``import_owl``, a worker) is in the store before a query reads it.
- **Bounded**: the query runs in a worker thread; the request stops reading at ``SPARQL_MAX_ROWS`` rows
  or at ``SPARQL_TIMEOUT`` seconds (what was read so far is answered and marked truncated; nothing read
  yet is a 503). A query that keeps computing after its request gave up holds one of the
  ``SPARQL_MAX_RUNNING`` slots until it ends; with every slot taken, queries get 503 and Retry-After.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import pyoxigraph as ox
from django.conf import settings

from roboearth_web.knowledge import selectors as knowledge_selectors
from roboearth_web.knowledge.models import Document, Revision
from roboearth_web.knowledge.services import revision_graph

from .querytext import SparqlInputError, check_query, query_dataset
from .store import (
    EmbeddedStore,
    RemoteSolutions,
    RemoteStore,
    RemoteSyntaxError,
    SparqlStore,
    SparqlStoreError,
    graph_ntriples,
)

logger = logging.getLogger(__name__)

MARKER_VERSION = "r1"  # bump when what a graph holds for a revision changes: every graph is reloaded
DEFAULT_GRAPH_PREFIX = "urn:roboearth:document:"


class SparqlTimeoutError(Exception):
    def __init__(self, seconds: float):
        super().__init__(
            f"the query did not produce a result within {seconds:g} s (SPARQL_TIMEOUT); narrow it "
            "(a LIMIT, fewer OPTIONALs, a more specific pattern) or name the graphs to read (FROM)"
        )
        self.seconds = seconds


class SparqlBusyError(Exception):
    def __init__(self, running: int, retry_after: float):
        super().__init__(
            f"{running} SPARQL queries are already running (SPARQL_MAX_RUNNING); retry in {retry_after:g} s"
        )
        self.retry_after = retry_after


class SparqlUnavailableError(Exception):
    """The store cannot be used (another process holds it, the server is down); the message says which."""


# --------------------------------------------------------------------------------------------
# the store and its graphs


def graph_iri(slug: str) -> str:
    return getattr(settings, "SPARQL_GRAPH_PREFIX", DEFAULT_GRAPH_PREFIX) + slug


def graph_slug(iri: str) -> str | None:
    prefix = getattr(settings, "SPARQL_GRAPH_PREFIX", DEFAULT_GRAPH_PREFIX)
    return iri[len(prefix) :] if iri.startswith(prefix) else None


_STORES: dict[tuple, SparqlStore] = {}
_STORES_LOCK = threading.Lock()
_RECONCILE_LOCK = threading.Lock()


def _store_key() -> tuple:
    endpoint = getattr(settings, "SPARQL_ENDPOINT", "") or ""
    if endpoint:
        return ("remote", endpoint, getattr(settings, "SPARQL_UPDATE_ENDPOINT", "") or None)
    return ("embedded", str(Path(settings.SPARQL_STORE_DIR).resolve()))


def get_store() -> SparqlStore:
    """The configured store: ``SPARQL_ENDPOINT`` (a SPARQL 1.1 protocol server) or, by default, the
    embedded pyoxigraph store in ``SPARQL_STORE_DIR``. One adapter per configuration and process."""
    key = _store_key()
    with _STORES_LOCK:
        store = _STORES.get(key)
        if store is None:
            store = RemoteStore(key[1], key[2]) if key[0] == "remote" else EmbeddedStore(key[1])
            _STORES[key] = store
    return store


def store_in_use() -> SparqlStore | None:
    """The store, when writes should be pushed to it from this process: a protocol server always; the
    embedded store only when this process has it open (it serves queries), so that a command line run
    beside the server does not fight it for RocksDB's lock (the server catches up on its next query)."""
    store = get_store()
    if isinstance(store, EmbeddedStore) and not store.is_open:
        return None
    return store


def _marker(sha256: str, format: str) -> str:
    """What a graph holds, by content (never by row id: a database rebuilt from scratch reuses ids)."""
    return f"{MARKER_VERSION}:{format}:{sha256}"


def _load_revision(store: SparqlStore, slug: str, revision: Revision) -> int:
    ntriples, skipped = graph_ntriples(revision_graph(revision, slug=slug))
    if skipped:
        logger.warning(
            "sparql: %s@%s: %d triple(s) a SPARQL store cannot hold were left out", slug, revision.number, skipped
        )
    store.replace_graph(graph_iri(slug), ntriples, _marker(revision.sha256, revision.format))
    return skipped


def _call(fn, *args):
    try:
        return fn(*args)
    except SparqlStoreError as exc:
        raise SparqlUnavailableError(str(exc)) from None


@dataclass
class SyncReport:
    loaded: list[str] = field(default_factory=list)
    dropped: list[str] = field(default_factory=list)
    skipped_triples: int = 0


def store_reconcile(store: SparqlStore | None = None) -> SyncReport:
    """Make the store hold exactly every document's current revision: load the graphs whose marker
    differs from the database, drop the graphs of documents that are gone. Idempotent."""
    store = store or get_store()
    report = SyncReport()
    with _RECONCILE_LOCK:
        markers = _call(store.markers)
        rows = Document.objects.values_list(
            "slug", "current_revision_id", "current_revision__sha256", "current_revision__format"
        )
        current = {graph_iri(slug): (slug, rev, _marker(sha, fmt)) for slug, rev, sha, fmt in rows}
        stale = {g: v for g, v in current.items() if v[1] is not None and markers.get(g) != v[2]}
        if stale:
            revisions = Revision.objects.in_bulk([rev for _, rev, _ in stale.values()])
            for _graph, (slug, rev, _) in sorted(stale.items()):
                revision = revisions.get(rev)
                if revision is not None:
                    report.skipped_triples += _call(_load_revision, store, slug, revision)
                    report.loaded.append(slug)
        for g in sorted(markers):
            if g not in current or current[g][1] is None:
                _call(store.drop_graph, g)
                report.dropped.append(graph_slug(g) or g)
    return report


def store_rebuild(store: SparqlStore | None = None) -> SyncReport:
    """Empty the store and load every document's current revision (``manage.py sparql_rebuild``)."""
    store = store or get_store()
    with _RECONCILE_LOCK:
        _call(store.clear)
    return store_reconcile(store)


def document_sync(document_id: int, slug: str | None = None) -> None:
    """After a write committed: the document's graph holds its current revision, or is dropped when the
    document is gone (``slug`` names it then). Best effort: a store that cannot be written is logged,
    never an error for the write that already happened; the next query's reconciliation repairs it."""
    store = store_in_use()
    if store is None:
        return
    try:
        row = (
            Document.objects.filter(pk=document_id)
            .values_list("slug", "current_revision_id", "current_revision__sha256", "current_revision__format")
            .first()
        )
        with _RECONCILE_LOCK:
            if row is None or row[1] is None:
                if slug or row:
                    store.drop_graph(graph_iri(slug or row[0]))
                return
            if store.markers().get(graph_iri(row[0])) == _marker(row[2], row[3]):
                return
            revision = Revision.objects.get(pk=row[1])
            _load_revision(store, row[0], revision)
    except Exception:  # noqa: BLE001 (see the docstring: the write stands, reconciliation repairs)
        logger.warning("sparql: could not update the graph of document %s", document_id, exc_info=True)


# --------------------------------------------------------------------------------------------
# queries


@dataclass
class SparqlAnswer:
    form: str  # "select", "ask" or "graph" (CONSTRUCT, DESCRIBE)
    variables: list[str] = field(default_factory=list)
    rows: list[ox.QuerySolution] = field(default_factory=list)
    boolean: bool | None = None
    triples: list[ox.Triple] = field(default_factory=list)
    truncated: str | None = None  # why the answer is incomplete: the row limit or the timeout
    graphs: int = 0  # how many graphs the dataset had
    seconds: float = 0.0


def readable_graphs(user) -> dict[str, str]:
    """Graph IRI -> slug of every document ``user`` may read (the knowledge base's one read rule)."""
    slugs = knowledge_selectors.document_list(user=user).filter(current_revision__isnull=False)
    return {graph_iri(slug): slug for slug in slugs.values_list("slug", flat=True)}


def _dataset(
    text: str, readable: dict[str, str], default_uris: list[str], named_uris: list[str]
) -> tuple[list[str], list[str]]:
    """The default and named graphs a query reads: what it (or the protocol request) names, narrowed to
    the readable graphs; every readable graph when it names none."""
    if default_uris or named_uris:  # the protocol's graphs take precedence over the query's (SPARQL 1.1 protocol)
        default, named = default_uris, named_uris
    else:
        own = query_dataset(text)
        if not own.given:
            everything = sorted(readable)
            return everything, everything
        default, named = own.default or [], own.named or []
    return [g for g in dict.fromkeys(default) if g in readable], [g for g in dict.fromkeys(named) if g in readable]


_SLOTS: dict[int, threading.BoundedSemaphore] = {}


def _slots() -> tuple[threading.BoundedSemaphore, int]:
    n = max(1, int(getattr(settings, "SPARQL_MAX_RUNNING", 2)))
    with _STORES_LOCK:
        if n not in _SLOTS:
            _SLOTS[n] = threading.BoundedSemaphore(n)
    return _SLOTS[n], n


class _Run:
    """One query's evaluation in a worker thread, read into lists the request thread can take at any time."""

    def __init__(self, max_rows: int):
        self.max_rows = max_rows
        self.form: str | None = None
        self.variables: list[str] = []
        self.items: list = []
        self.boolean: bool | None = None
        self.truncated: str | None = None
        self.error: BaseException | None = None
        self.done = threading.Event()
        self.cancel = threading.Event()

    def evaluate(self, store: SparqlStore, text: str, default: list[str], named: list[str], timeout: float, slot):
        try:
            result = store.query(text, default_graphs=default, named_graphs=named, timeout=timeout)
            if isinstance(result, bool):
                self.boolean, self.form = result, "ask"
                return
            if isinstance(result, ox.QuerySolutions | RemoteSolutions):
                self.variables = [v.value for v in result.variables]
                self.form = "select"
            else:
                self.form = "graph"
            for item in result:
                if self.cancel.is_set():
                    break
                if len(self.items) >= self.max_rows:
                    self.truncated = f"the first {self.max_rows:,} results (SPARQL_MAX_ROWS)"
                    break
                self.items.append(item)
        except BaseException as exc:  # noqa: BLE001 (handed to the request thread)
            self.error = exc
        finally:
            self.done.set()
            slot.release()


def sparql_query(
    *, user, query: str, default_graph_uris: list[str] | None = None, named_graph_uris: list[str] | None = None
) -> SparqlAnswer:
    """Run a read-only query over the graphs ``user`` may read. Raises SparqlInputError (400: it does not
    parse, is an update, calls SERVICE, is too long), SparqlTimeoutError, SparqlBusyError and
    SparqlUnavailableError (503)."""
    started = time.monotonic()
    check_query(query, max_bytes=int(getattr(settings, "SPARQL_MAX_QUERY_BYTES", 64 * 1024)))
    readable = readable_graphs(user)
    default, named = _dataset(query, readable, list(default_graph_uris or []), list(named_graph_uris or []))
    store = get_store()
    store_reconcile(store)
    timeout = float(getattr(settings, "SPARQL_TIMEOUT", 10.0))
    slot, capacity = _slots()
    if not slot.acquire(blocking=False):
        raise SparqlBusyError(capacity, retry_after=timeout)
    run = _Run(max_rows=int(getattr(settings, "SPARQL_MAX_ROWS", 10_000)))
    worker = threading.Thread(
        target=run.evaluate, args=(store, query, default, named, timeout, slot), name="sparql-query", daemon=True
    )
    worker.start()
    if not run.done.wait(timeout):
        run.cancel.set()
        items = list(run.items)
        if not items or run.form not in ("select", "graph"):
            raise SparqlTimeoutError(timeout)
        run.truncated = f"the results read within {timeout:g} s (SPARQL_TIMEOUT)"
    else:
        items = run.items
    if run.error is not None:
        error = run.error
        if isinstance(error, RemoteSyntaxError):
            raise SparqlInputError(f"the SPARQL server refused the query: {error.message[:500]}")
        if isinstance(error, SyntaxError | ValueError):
            raise SparqlInputError(f"the query cannot be run: {error}")
        if isinstance(error, SparqlStoreError | OSError):
            raise SparqlUnavailableError(str(error))
        raise error
    answer = SparqlAnswer(
        form=run.form or "select",
        variables=run.variables,
        boolean=run.boolean,
        truncated=run.truncated,
        graphs=len(default),
        seconds=time.monotonic() - started,
    )
    if answer.form == "select":
        answer.rows = items
    elif answer.form == "graph":
        answer.triples = items
    return answer
