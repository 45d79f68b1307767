"""Private documents never reach a SPARQL answer of someone who may not read them: not through the default
graph, GRAPH ?g, GRAPH <iri>, FROM, FROM NAMED, the protocol's graph parameters or DESCRIBE; and a change of
visibility or role applies to the next query. The same on the embedded store and on an Oxigraph server."""

from __future__ import annotations

import json

import pytest
from django.test import Client

from roboearth_web.knowledge.services import document_update, role_grant
from roboearth_web.sparql.services import graph_iri
from roboearth_web.sparql.store import META_GRAPH
from tests.factories import UserFactory, make_document

pytestmark = pytest.mark.django_db

URL = "/api/sparql/"
PUBLIC_TTL = """@prefix ex: <http://example.org/public#> .
ex:thing ex:says "public words" ."""
SECRET_TTL = """@prefix ex: <http://example.org/secret#> .
ex:plan ex:says "secret words" ; ex:codename "nightingale" ."""
SECRET = graph_iri("secret")


@pytest.fixture
def people(backend):
    alice, bob = UserFactory(username="alice"), UserFactory(username="bob")
    make_document(owner=alice, slug="public", kind="ontology", title="Public", source=PUBLIC_TTL, format="turtle")
    secret = make_document(
        owner=bob, slug="secret", kind="ontology", title="Secret", source=SECRET_TTL, format="turtle", is_public=False
    )
    return alice, bob, secret


LEAKY_QUERIES = [
    "SELECT * { ?s ?p ?o }",
    "SELECT * { GRAPH ?g { ?s ?p ?o } }",
    f"SELECT * {{ GRAPH <{SECRET}> {{ ?s ?p ?o }} }}",
    f"SELECT * FROM <{SECRET}> {{ ?s ?p ?o }}",
    f"SELECT * FROM NAMED <{SECRET}> {{ GRAPH ?g {{ ?s ?p ?o }} }}",
    "PREFIX doc: <urn:roboearth:document:>\n"
    "SELECT * FROM doc:secret FROM NAMED doc:secret { { ?s ?p ?o } UNION { GRAPH ?g { ?s ?p ?o } } }",
    "SELECT ?g (COUNT(*) AS ?n) { GRAPH ?g { ?s ?p ?o } } GROUP BY ?g",
    f"SELECT * FROM NAMED <{META_GRAPH}> {{ GRAPH ?g {{ ?s ?p ?o }} }}",
    "CONSTRUCT WHERE { ?s ?p ?o }",
    "DESCRIBE <http://example.org/secret#plan>",
]


def _text(response) -> str:
    assert response.status_code == 200, response.content
    return response.content.decode()


def _sees_secret(client: Client, query: str, **params) -> bool:
    text = _text(
        client.get(URL, {"query": query, **params}, HTTP_ACCEPT="application/sparql-results+json, text/turtle")
    )
    return "secret" in text or "nightingale" in text


@pytest.mark.parametrize("query", LEAKY_QUERIES)
def test_private_document_is_invisible_to_others(client: Client, people, query):
    alice, bob, _ = people
    assert not _sees_secret(client, query)  # anonymous
    client.force_login(alice)
    assert not _sees_secret(client, query)
    client.force_login(bob)  # the owner reads it through every one of these (the store's own graph: nobody)
    assert _sees_secret(client, query) == (META_GRAPH not in query)


def test_protocol_graph_parameters_cannot_widen_the_dataset(client: Client, people):
    alice, bob, _ = people
    query = "SELECT * { { ?s ?p ?o } UNION { GRAPH ?g { ?s ?p ?o } } }"
    for user in (None, alice):
        if user:
            client.force_login(user)
        assert not _sees_secret(client, query, **{"default-graph-uri": SECRET, "named-graph-uri": SECRET})
    client.force_login(bob)
    assert _sees_secret(client, query, **{"default-graph-uri": SECRET})


def test_the_owner_sees_it_by_token_too(client: Client, people, token_for):
    _, bob, _ = people
    response = client.get(URL, {"query": "SELECT ?o { ?s ?p ?o }"}, HTTP_AUTHORIZATION=f"Token {token_for(bob)}")
    values = {b["o"]["value"] for b in json.loads(_text(response))["results"]["bindings"]}
    assert {"secret words", "nightingale", "public words"} <= values


def test_from_narrows_to_the_named_readable_graph(client: Client, people):
    _, bob, _ = people
    client.force_login(bob)
    response = client.get(URL, {"query": f"SELECT ?o FROM <{graph_iri('public')}> {{ ?s ?p ?o }}"})
    values = [b["o"]["value"] for b in json.loads(_text(response))["results"]["bindings"]]
    assert values == ["public words"]


def test_visibility_and_roles_apply_to_the_next_query(client: Client, people):
    alice, bob, secret = people
    query = "SELECT * { GRAPH ?g { ?s ?p ?o } }"
    client.force_login(alice)
    assert not _sees_secret(client, query)
    role_grant(document=secret, user=alice, role="viewer", granted_by=bob)
    assert _sees_secret(client, query)
    client.logout()
    assert not _sees_secret(client, query)
    document_update(document=secret, user=bob, is_public=True)
    assert _sees_secret(client, query)
    document_update(document=secret, user=bob, is_public=False)
    assert not _sees_secret(client, query)


def test_the_page_keeps_it_private_too(client: Client, people):
    alice, _, _ = people
    client.force_login(alice)
    response = client.get("/sparql/", {"query": "SELECT * { GRAPH ?g { ?s ?p ?o } }"})
    assert response.status_code == 200
    assert b"public words" in response.content
    assert b"secret" not in response.content and b"nightingale" not in response.content


def test_an_archived_document_leaves_the_answers_until_restored(client: Client, people):
    from roboearth_web.knowledge.services import document_set_archived

    _, bob, secret = people
    client.force_login(bob)
    query = "SELECT * { ?s ?p ?o }"
    assert _sees_secret(client, query)
    document_set_archived(document=secret, archived=True, by=bob)
    assert not _sees_secret(client, query)
    assert not _sees_secret(client, f"SELECT * FROM <{SECRET}> {{ ?s ?p ?o }}")
    document_set_archived(document=secret, archived=False, by=bob)
    assert _sees_secret(client, query)
