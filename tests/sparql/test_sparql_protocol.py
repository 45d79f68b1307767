"""The SPARQL 1.1 protocol at /api/sparql/: GET and both POST forms, the result formats by Accept and
?format=, and the refusals (updates, SERVICE, malformed queries, sizes, media types), on the embedded store
and on a real Oxigraph server."""

from __future__ import annotations

import csv
import io
import json
from urllib.parse import urlencode

import pyoxigraph as ox
import pytest
from django.test import Client

from roboearth_web.knowledge.services import revision_graph
from roboearth_web.sparql import services
from tests.factories import ROBOT_TTL, make_document

pytestmark = pytest.mark.django_db

TIAGO = "http://example.org/kb/tiago.owl#"
LABELS = "SELECT ?label WHERE { ?x <http://www.w3.org/2000/01/rdf-schema#label> ?label } ORDER BY ?label"
URL = "/api/sparql/"


@pytest.fixture
def tiago(backend):
    return make_document(slug="tiago", source=ROBOT_TTL)


def _labels_json(response) -> list[str]:
    assert response.status_code == 200, response.content
    assert response["Content-Type"].startswith("application/sparql-results+json")
    data = json.loads(response.content)
    assert data["head"]["vars"] == ["label"]
    return [b["label"]["value"] for b in data["results"]["bindings"]]


def test_get_post_form_and_post_query_give_the_same_answer(client: Client, tiago):
    expected = ["TIAGo mobile manipulator", "tiago 1"]
    assert _labels_json(client.get(URL, {"query": LABELS})) == expected
    assert _labels_json(client.post(URL, {"query": LABELS})) == expected
    assert _labels_json(client.post(URL, LABELS, content_type="application/sparql-query")) == expected


@pytest.mark.parametrize(
    ("accept", "media_type"),
    [
        ("application/sparql-results+xml", "application/sparql-results+xml"),
        ("text/csv", "text/csv"),
        ("text/tab-separated-values", "text/tab-separated-values"),
        ("application/sparql-results+json", "application/sparql-results+json"),
        ("text/html;q=0.9, text/csv;q=0.5, application/sparql-results+xml;q=0.8", "application/sparql-results+xml"),
        ("*/*", "application/sparql-results+json"),
    ],
)
def test_select_results_in_the_format_accept_asks_for(client: Client, tiago, accept, media_type):
    response = client.get(URL, {"query": LABELS}, HTTP_ACCEPT=accept)
    assert response.status_code == 200, response.content
    assert response["Content-Type"].split(";")[0] == media_type
    if media_type == "text/csv":
        rows = list(csv.reader(io.StringIO(response.content.decode())))
        assert rows == [["label"], ["TIAGo mobile manipulator"], ["tiago 1"]]
        return
    fmt = ox.QueryResultsFormat.from_media_type(media_type)
    parsed = ox.parse_query_results(io.BytesIO(response.content), format=fmt)
    assert [str(row["label"].value) for row in parsed] == ["TIAGo mobile manipulator", "tiago 1"]


def test_format_parameter_wins_over_accept(client: Client, tiago):
    response = client.get(URL, {"query": LABELS, "format": "csv"}, HTTP_ACCEPT="application/sparql-results+xml")
    assert response["Content-Type"].startswith("text/csv")


def test_ask(client: Client, tiago):
    yes = client.get(URL, {"query": f"ASK {{ <{TIAGO}tiago-robot1> a <{TIAGO}Tiago> }}"})
    no = client.get(URL, {"query": f"ASK {{ <{TIAGO}tiago-robot1> a <{TIAGO}Nothing> }}"})
    assert json.loads(yes.content)["boolean"] is True
    assert json.loads(no.content)["boolean"] is False


@pytest.mark.parametrize(
    ("accept", "fmt"), [(None, ox.RdfFormat.TURTLE), ("application/n-triples", ox.RdfFormat.N_TRIPLES)]
)
def test_construct_gives_the_document_graph(client: Client, tiago, accept, fmt):
    headers = {"HTTP_ACCEPT": accept} if accept else {}
    response = client.get(URL, {"query": "CONSTRUCT WHERE { ?s ?p ?o }"}, **headers)
    assert response.status_code == 200, response.content
    assert response["Content-Type"].split(";")[0] == fmt.media_type
    triples = list(ox.parse(response.content, format=fmt))
    assert len(triples) == len(revision_graph(tiago.current_revision))
    assert any(t.subject == ox.NamedNode(f"{TIAGO}tiago-robot1") for t in triples)


def test_describe(client: Client, tiago):
    response = client.get(URL, {"query": f"DESCRIBE <{TIAGO}tiago-robot1>"}, HTTP_ACCEPT="application/n-triples")
    triples = list(ox.parse(response.content, format=ox.RdfFormat.N_TRIPLES))
    assert triples and {t.subject for t in triples} == {ox.NamedNode(f"{TIAGO}tiago-robot1")}


def _triple_count() -> int:
    answer = services.sparql_query(user=None, query="SELECT (COUNT(*) AS ?n) { ?s ?p ?o }")
    return int(answer.rows[0]["n"].value)


@pytest.mark.parametrize(
    "send",
    [
        lambda c: c.post(URL, {"update": "INSERT DATA { <urn:a> <urn:b> <urn:c> }"}),
        lambda c: c.post(URL, "INSERT DATA { <urn:a> <urn:b> <urn:c> }", content_type="application/sparql-update"),
        lambda c: c.post(URL, "CLEAR ALL", content_type="application/sparql-query"),
        lambda c: c.get(URL, {"query": "PREFIX x: <urn:x#>\nDELETE WHERE { ?s ?p ?o }"}),
        lambda c: c.get(URL, {"update": "DROP ALL"}),
    ],
)
def test_updates_are_refused_and_change_nothing(client: Client, tiago, send):
    before = _triple_count()
    response = send(client)
    assert response.status_code == 400
    assert "read-only" in response.json()["detail"]
    assert _triple_count() == before


def test_other_methods_are_not_allowed(client: Client, tiago):
    assert client.put(URL, "CLEAR ALL", content_type="application/sparql-update").status_code == 405
    assert client.delete(URL).status_code == 405


def test_malformed_query_names_line_and_column(client: Client, tiago):
    response = client.get(URL, {"query": "SELECT ?s WHERE {\n  ?s ?p\n}"})
    assert response.status_code == 400
    body = response.json()
    # the position pyoxigraph reports (its column counts one past the offending "}")
    assert (body["line"], body["column"]) == (3, 2)
    assert "does not parse" in body["detail"] and "error at 3:2" in body["detail"]


@pytest.mark.parametrize(
    "query",
    [
        "SELECT * { SERVICE <http://127.0.0.1:7878/query> { ?s ?p ?o } }",
        "SELECT * { service   silent <http://example.org/sparql> { ?s ?p ?o } }",
    ],
)
def test_federated_queries_are_refused(client: Client, tiago, query):
    response = client.get(URL, {"query": query})
    assert response.status_code == 400
    assert "SERVICE" in response.json()["detail"]


def test_service_in_a_string_or_iri_is_not_a_service_call(client: Client, tiago):
    query = 'SELECT ?x { BIND("SERVICE <http://x/>" AS ?x) FILTER(?x != <urn:service>) } # SERVICE'
    response = client.get(URL, {"query": query})
    assert response.status_code == 200, response.content


def test_empty_oversized_and_unreadable_requests(client: Client, tiago, settings):
    assert client.get(URL).status_code == 400
    settings.SPARQL_MAX_QUERY_BYTES = 100
    big = client.get(URL, {"query": "SELECT * { ?s ?p ?o } #" + "x" * 200})
    assert big.status_code == 413 and "SPARQL_MAX_QUERY_BYTES" in big.json()["detail"]
    assert client.post(URL, b"\xff\xfe", content_type="application/sparql-query").status_code == 400
    assert client.post(URL, "SELECT * {}", content_type="text/plain").status_code == 415


def test_no_acceptable_format_is_406(client: Client, tiago):
    response = client.get(URL, {"query": LABELS}, HTTP_ACCEPT="image/png")
    assert response.status_code == 406
    assert "application/sparql-results+json" in response.json()["detail"]
    bad = client.get(URL + "?" + urlencode({"query": LABELS, "format": "turtle"}))
    assert bad.status_code == 400 and "cannot be written as turtle" in bad.json()["detail"]
