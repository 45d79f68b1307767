"""The store follows the knowledge base: a new revision replaces the document's graph, a deleted document's
graph goes (pushed after the commit when this process has the store open), changes made elsewhere are
caught up before the next query, and ``manage.py sparql_rebuild`` rebuilds it from the current revisions."""

from __future__ import annotations

import io

import pytest
from django.core.management import call_command

from roboearth_web.knowledge.models import Document
from roboearth_web.knowledge.services import revision_create
from roboearth_web.sparql import services
from roboearth_web.sparql.store import MARKERS_QUERY, META_GRAPH, EmbeddedStore
from tests.factories import ROBOT_TTL, make_document

pytestmark = pytest.mark.django_db

LABEL = "<http://www.w3.org/2000/01/rdf-schema#label>"


def _labels_in_store(slug: str) -> set[str]:
    """What the store itself holds for the document, read past the endpoint (no reconciliation)."""
    store = services.get_store()
    result = store.query(
        f"SELECT ?l {{ GRAPH <{services.graph_iri(slug)}> {{ ?x {LABEL} ?l }} }}",
        default_graphs=[],
        named_graphs=[services.graph_iri(slug)],
        timeout=10,
    )
    return {row["l"].value for row in result}


def _labels_by_query() -> set[str]:
    answer = services.sparql_query(user=None, query=f"SELECT ?l {{ ?x {LABEL} ?l }}")
    return {row["l"].value for row in answer.rows}


def test_a_new_revision_replaces_the_graph_after_commit(backend, django_capture_on_commit_callbacks):
    with django_capture_on_commit_callbacks(execute=True):
        document = make_document(slug="tiago", source=ROBOT_TTL)
    _labels_by_query()  # the store is in use from here on: writes are pushed to it
    assert _labels_in_store("tiago") == {"TIAGo mobile manipulator", "tiago 1"}
    with django_capture_on_commit_callbacks(execute=True):
        revision_create(
            document=document,
            author=document.owner,
            source=ROBOT_TTL.replace('"tiago 1"', '"tiago one"'),
            message="rename",
            base_revision_number=1,
        )
    assert _labels_in_store("tiago") == {"TIAGo mobile manipulator", "tiago one"}
    with django_capture_on_commit_callbacks(execute=True):
        Document.objects.get(slug="tiago").revisions.all().delete()
        Document.objects.filter(slug="tiago").delete()
    assert _labels_in_store("tiago") == set()
    assert services.graph_iri("tiago") not in services.get_store().markers()


def test_a_rolled_back_write_pushes_nothing(backend, django_capture_on_commit_callbacks):
    _labels_by_query()
    with django_capture_on_commit_callbacks(execute=False) as callbacks:
        make_document(slug="tiago", source=ROBOT_TTL)
    assert callbacks  # they would run on commit; not executed, as after a rollback
    assert _labels_in_store("tiago") == set()


def test_changes_from_another_process_are_caught_up_before_a_query(backend):
    make_document(slug="tiago", source=ROBOT_TTL)  # never committed here, so never pushed
    assert _labels_in_store("tiago") == set()
    assert _labels_by_query() == {"TIAGo mobile manipulator", "tiago 1"}
    Document.objects.filter(slug="tiago").update(current_revision=None)  # as an admin repair would
    assert _labels_by_query() == set()


def test_sparql_rebuild_loads_every_current_revision(backend):
    make_document(slug="tiago", source=ROBOT_TTL)
    make_document(slug="tiago-copy", source=ROBOT_TTL.replace("tiago.owl", "tiago-copy.owl"))
    store = services.get_store()
    store.replace_graph(services.graph_iri("gone"), "<urn:a> <urn:b> <urn:c> .\n", "r1:turtle:0")
    out = io.StringIO()
    call_command("sparql_rebuild", stdout=out)
    assert "loaded 2 graph(s)" in out.getvalue()
    assert set(store.markers()) == {services.graph_iri("tiago"), services.graph_iri("tiago-copy")}
    out = io.StringIO()
    call_command("sparql_rebuild", "--sync", stdout=out)
    assert "loaded 0 graph(s), dropped 0" in out.getvalue()


def test_the_embedded_store_survives_a_restart(sparql_store_dir):
    make_document(slug="tiago", source=ROBOT_TTL)
    services.store_rebuild()
    services.get_store().close()
    reopened = EmbeddedStore(sparql_store_dir)
    rows = list(reopened.query(MARKERS_QUERY, default_graphs=[], named_graphs=[META_GRAPH], timeout=5))
    assert [row["g"].value for row in rows] == [services.graph_iri("tiago")]
    reopened.close()
