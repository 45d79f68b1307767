"""A query is bounded: at SPARQL_MAX_ROWS rows the answer stops and says it was truncated; a query that
produces nothing within SPARQL_TIMEOUT is a 503 while the worker answers at once; what a slow query read
before the deadline is answered, marked truncated; with every slot held by running queries, 503 with
Retry-After. The slow store below stands for a query that does not yield (deterministic: it waits on an
event the test sets), wrapped around the real store."""

from __future__ import annotations

import json
import threading

import pytest
from django.test import Client

from roboearth_web.sparql import services
from roboearth_web.sparql.store import RemoteSolutions
from tests.factories import ROBOT_TTL, make_document

pytestmark = pytest.mark.django_db
URL = "/api/sparql/"


@pytest.fixture
def tiago(backend):
    return make_document(slug="tiago", source=ROBOT_TTL)


def test_row_limit_truncates_and_says_so(client: Client, tiago, settings):
    settings.SPARQL_MAX_ROWS = 3
    response = client.get(URL, {"query": "SELECT * { ?s ?p ?o }"})
    data = json.loads(response.content)
    assert response.status_code == 200
    assert len(data["results"]["bindings"]) == 3
    assert "SPARQL_MAX_ROWS" in response["X-SPARQL-Truncated"] and "SPARQL_MAX_ROWS" in data["truncated"]
    construct = client.get(URL, {"query": "CONSTRUCT WHERE { ?s ?p ?o }"}, HTTP_ACCEPT="application/n-triples")
    assert construct.content.decode().count("\n") == 3 and "X-SPARQL-Truncated" in construct
    complete = client.get(URL, {"query": "SELECT * { ?s ?p ?o } LIMIT 3"})
    assert "X-SPARQL-Truncated" not in complete or len(json.loads(complete.content)["results"]["bindings"]) < 3


class _SlowStore:
    """The real store, but its results come only after ``release`` is set (after ``first`` rows)."""

    def __init__(self, real, first: int = 0):
        self.real, self.first, self.release, self.name = real, first, threading.Event(), "slow"

    def __getattr__(self, name):
        return getattr(self.real, name)

    def query(self, text, **kwargs):
        result = self.real.query(text, **kwargs)
        if isinstance(result, bool):
            self.release.wait(30)
            return result
        first, release = self.first, self.release

        def rows():
            for n, row in enumerate(result):
                if n == first:
                    release.wait(30)
                yield row

        return RemoteSolutions(variables=list(result.variables), rows=rows())


@pytest.fixture
def slow(tiago, settings, monkeypatch):
    settings.SPARQL_TIMEOUT = 0.2
    store = _SlowStore(services.get_store())
    monkeypatch.setattr(services, "get_store", lambda: store)
    yield store
    store.release.set()


def test_a_query_past_the_timeout_is_503(client: Client, slow):
    response = client.get(URL, {"query": "ASK { ?s ?p ?o }"})
    assert response.status_code == 503
    assert "SPARQL_TIMEOUT" in response.json()["detail"] and "0.2 s" in response.json()["detail"]


def test_rows_read_before_the_timeout_are_answered_as_truncated(client: Client, slow, settings):
    slow.first = 2
    response = client.get(URL, {"query": "SELECT * { ?s ?p ?o }"})
    assert response.status_code == 200
    assert len(json.loads(response.content)["results"]["bindings"]) == 2
    assert "SPARQL_TIMEOUT" in response["X-SPARQL-Truncated"]


def test_every_slot_busy_is_503_with_retry_after(client: Client, slow, settings):
    settings.SPARQL_MAX_RUNNING = 1
    services._SLOTS.pop(1, None)
    assert client.get(URL, {"query": "ASK { ?s ?p ?o }"}).status_code == 503  # still running in its thread
    busy = client.get(URL, {"query": "ASK { ?s ?p ?o }"})
    assert busy.status_code == 503 and busy["Retry-After"] and "SPARQL_MAX_RUNNING" in busy.json()["detail"]
    slow.release.set()
    for _ in range(100):  # the first query ends and gives its slot back
        if services._SLOTS[1].acquire(timeout=0.1):
            services._SLOTS[1].release()
            break
    assert client.get(URL, {"query": "ASK { ?s ?p ?o }"}).status_code == 200


def test_a_real_heavy_query_is_stopped_at_the_deadline(client: Client, tiago, settings):
    """A cross product no store finishes in 0.3 s on this knowledge: 503, not a hung request. (It ends in
    its thread later; SPARQL_MAX_RUNNING bounds how many such threads there can be.)"""
    settings.SPARQL_TIMEOUT = 0.3
    many = "\n".join(f'<urn:x{i}> <urn:p> "{i}" .' for i in range(150))
    make_document(slug="many", kind="ontology", title="Many", source=many, format="ntriples")
    query = "SELECT (COUNT(*) AS ?n) { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i . FILTER(?c != ?f) }"
    response = client.get(URL, {"query": query})
    assert response.status_code == 503, response.content
