"""The API document list costs a fixed number of queries whatever the page size, and loads no source."""

from __future__ import annotations

import pytest
from django.db import connection
from django.test.utils import CaptureQueriesContext
from rest_framework.test import APIClient

from roboearth_web.knowledge import services
from tests.factories import ROBOT_TTL, UserFactory, make_document

pytestmark = pytest.mark.django_db


def _make(owner, first: int, last: int) -> None:
    for i in range(first, last):
        document = make_document(owner=owner, slug=f"robot{i:02d}", title=f"Robot {i}", is_public=i % 3 != 0)
        if i % 2:  # a second revision: the listed revision has a parent and an author
            services.revision_create(
                document=document,
                author=owner,
                source=ROBOT_TTL.replace("tiago 1", f"robot {i}"),
                message="renamed",
                base_revision_number=1,
            )


def _list(client) -> tuple[int, list[str], list[dict]]:
    with CaptureQueriesContext(connection) as queries:
        response = client.get("/api/documents/", {"limit": 100})
    assert response.status_code == 200
    return len(queries), [q["sql"] for q in queries.captured_queries], response.json()["results"]


@pytest.mark.parametrize("who", ["anonymous", "owner", "stranger"])
def test_5_and_50_documents_cost_the_same_queries_and_load_no_source(who):
    owner = UserFactory(username="owner")
    client = APIClient()
    if who != "anonymous":
        client.force_authenticate(owner if who == "owner" else UserFactory(username="stranger"))
    _make(owner, 0, 5)
    count5, _, listed5 = _list(client)
    _make(owner, 5, 50)
    count50, sql, listed50 = _list(client)
    assert count5 == count50 <= 3  # the count, the page (and a session or token lookup at most)
    assert len(listed50) == (50 if who == "owner" else 33) and len(listed5) == (5 if who == "owner" else 3)
    revised = {d["slug"]: d["current_revision"] for d in listed50}["robot01"]
    assert (revised["number"], revised["parent"], revised["author"]) == (2, 1, "owner")
    for statement in sql:
        assert '"source"' not in statement and '"added_triples"' not in statement, statement


def test_the_list_says_what_the_document_serializer_says():
    from roboearth_web.api.serializers import DocumentSerializer
    from roboearth_web.knowledge.models import Document

    owner = UserFactory(username="owner")
    _make(owner, 0, 4)
    Document.objects.filter(slug="robot02").update(current_revision=None)  # a document without revisions
    client = APIClient()
    client.force_authenticate(owner)
    listed = client.get("/api/documents/").json()["results"]
    expected = DocumentSerializer(Document.objects.order_by("title", "slug"), many=True).data
    assert listed == [dict(item) for item in expected]
    assert {d["slug"]: d["current_revision"] for d in listed}["robot02"] is None
