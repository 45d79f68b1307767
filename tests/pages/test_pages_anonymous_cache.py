"""Document pages are rendered once per state of the knowledge base for anonymous visitors, and always
for signed-in ones; any change to a document (this one or one it shows) renders them anew."""

from __future__ import annotations

import pytest

from roboearth_web.knowledge import services
from tests.factories import ROBOT_TTL, UserFactory, make_document

pytestmark = pytest.mark.django_db

IMPORTER_TTL = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
<http://example.org/kb/lab.owl> a owl:Ontology ; owl:imports <http://example.org/kb/tiago.owl> .
"""


def test_an_anonymous_visitor_gets_the_page_rendered_once(client):
    make_document()
    first = client.get("/documents/tiago/")
    again = client.get("/documents/tiago/")
    assert first.status_code == again.status_code == 200
    assert [t.name for t in first.templates][:1] == ["pages/document_detail.html"]
    assert again.templates == []  # served as kept, nothing rendered
    assert again.content == first.content


def test_any_change_to_the_knowledge_base_renders_it_anew(client):
    document = make_document()
    client.get("/documents/tiago/")
    services.document_create(
        owner=UserFactory(), kind="ontology", slug="lab", title="Lab ontology", source=IMPORTER_TTL, is_public=True
    )
    shown = client.get("/documents/tiago/")
    assert shown.templates and b"Lab ontology" in shown.content  # the new importer is listed
    services.revision_create(
        document=document,
        author=document.owner,
        source=ROBOT_TTL.replace("TIAGo", "TIAGo Steel"),
        message="rename",
        base_revision_number=1,
    )
    changed = client.get("/documents/tiago/")
    assert changed.templates and b"TIAGo Steel" in changed.content


def test_signed_in_visitors_and_visitors_with_cookies_are_always_rendered(client):
    document = make_document()
    client.force_login(document.owner)
    assert client.get("/documents/tiago/").templates and client.get("/documents/tiago/").templates
    client.logout()
    client.cookies["anything"] = "1"
    assert client.get("/documents/tiago/").templates and client.get("/documents/tiago/").templates


def test_a_private_document_is_never_served_from_the_anonymous_copy(client):
    document = make_document()
    assert client.get("/documents/tiago/").status_code == 200
    document.is_public = False
    document.save()
    refused = client.get("/documents/tiago/")
    assert refused.status_code in (302, 404) and b"TIAGo" not in refused.content
