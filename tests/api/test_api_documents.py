"""The REST API as a robot uses it: token auth, upload, revise (with stale detection), list,
download in any format, diff; errors carry line and column."""

from __future__ import annotations

import pytest
import rdflib
from rdflib.compare import isomorphic
from rest_framework.authtoken.models import Token
from rest_framework.test import APIClient

from planner.owl.parsing import parse_rdf
from tests.factories import ROBOT_TTL, UserFactory, make_document


@pytest.fixture
def robot_client(db):
    user = UserFactory(username="tiago-robot")
    token = Token.objects.create(user=user)
    client = APIClient()
    client.credentials(HTTP_AUTHORIZATION=f"Token {token.key}")
    client.user = user
    return client


def test_a_robot_obtains_its_token_with_its_password(db):
    UserFactory(username="cob3-4")
    response = APIClient().post(
        "/api/auth/token/", {"username": "cob3-4", "password": "correct horse battery"}, format="json"
    )
    assert response.status_code == 200
    client = APIClient()
    client.credentials(HTTP_AUTHORIZATION=f"Token {response.json()['token']}")
    created = client.post(
        "/api/documents/create/", {"slug": "tiago", "title": "TIAGo", "source": ROBOT_TTL}, format="json"
    )
    assert created.status_code == 201 and created.json()["owner"] == "cob3-4"
    assert (
        APIClient().post("/api/auth/token/", {"username": "cob3-4", "password": "wrong"}, format="json").status_code
        == 400
    )


def test_create_then_fetch_and_list(robot_client):
    response = robot_client.post(
        "/api/documents/create/", {"slug": "tiago", "title": "TIAGo", "source": ROBOT_TTL}, format="json"
    )
    assert response.status_code == 201, response.content
    assert response.json()["kind"] == "robot"  # guessed from the hasCapability restriction
    assert response.json()["current_revision"]["number"] == 1
    detail = APIClient().get("/api/documents/tiago/").json()  # anonymous read of a public document
    assert detail["ontology_iri"] == "http://example.org/kb/tiago.owl"
    assert detail["imports"] == [{"iri": "package://ias_knowledge_base/owl/knowrob.owl", "document": None}]
    listing = APIClient().get("/api/documents/", {"q": "TIAGo mobile"}).json()
    assert [d["slug"] for d in listing["results"]] == ["tiago"]
    assert APIClient().get("/api/documents/", {"kind": "recipe"}).json()["results"] == []


def test_upload_as_multipart_file(robot_client):
    from django.core.files.uploadedfile import SimpleUploadedFile

    upload = SimpleUploadedFile("tiago.ttl", ROBOT_TTL.encode(), content_type="text/turtle")
    response = robot_client.post(
        "/api/documents/create/", {"slug": "tiago", "title": "TIAGo", "file": upload}, format="multipart"
    )
    assert response.status_code == 201, response.content
    assert response.json()["current_revision"]["format"] == "turtle"


def test_bad_owl_is_a_400_with_line_and_column(robot_client):
    broken = ROBOT_TTL.replace('rdfs:label "tiago 1" .', 'rdfs:label "tiago 1"')
    response = robot_client.post(
        "/api/documents/create/", {"slug": "tiago", "title": "T", "source": broken}, format="json"
    )
    assert response.status_code == 400
    body = response.json()
    assert (body["line"], body["column"]) == (19, 1)  # where the missing "." was expected
    assert "expected" in body["detail"]
    assert robot_client.get("/api/documents/tiago/").status_code == 404  # nothing stored


def test_anonymous_cannot_write_and_strangers_cannot_revise(db):
    document = make_document()
    anonymous = APIClient()
    assert anonymous.post(
        "/api/documents/create/", {"slug": "x", "title": "x", "source": ROBOT_TTL}, format="json"
    ).status_code in (401, 403)
    stranger = APIClient()
    stranger.force_authenticate(UserFactory(username="stranger"))
    response = stranger.post(
        f"/api/documents/{document.slug}/revisions/create/",
        {"source": ROBOT_TTL, "message": "mine", "base_revision": 1},
        format="json",
    )
    assert response.status_code == 403
    assert "ask its owner for an editor role" in response.json()["detail"]


def test_malformed_corpus_file_upload_is_400_naming_line_and_column(robot_client, corpus_dir):
    from django.core.files.uploadedfile import SimpleUploadedFile

    path = corpus_dir / "owl" / "flavoi_roboearth__re_ontology_owl_cabinet_model.owl"
    upload = SimpleUploadedFile(path.name, path.read_bytes(), content_type="application/rdf+xml")
    response = robot_client.post(
        "/api/documents/create/", {"slug": "cabinet", "title": "Cabinet", "file": upload}, format="multipart"
    )
    assert response.status_code == 400
    body = response.json()
    assert (body["line"], body["column"]) == (38, 7)
    assert "expected </roboearth:roboearthObjID>" in body["detail"]


def test_revision_with_stale_base_is_409_with_the_current_number(robot_client):
    make_document(owner=robot_client.user)
    url = "/api/documents/tiago/revisions/create/"
    first = robot_client.post(
        url, {"source": ROBOT_TTL.replace("move_base", "move_arm"), "message": "arm", "base_revision": 1}, format="json"
    )
    assert first.status_code == 201 and first.json()["number"] == 2
    assert first.json()["added_count"] == 4 and first.json()["removed_count"] == 4
    stale = robot_client.post(url, {"source": ROBOT_TTL, "message": "late edit", "base_revision": 1}, format="json")
    assert stale.status_code == 409
    assert stale.json()["current_revision"] == 2 and stale.json()["base_revision"] == 1
    assert [r["number"] for r in robot_client.get("/api/documents/tiago/revisions/").json()] == [2, 1]


def test_source_download_by_accept_and_by_query(robot_client):
    make_document(owner=robot_client.user)
    original = robot_client.get("/api/documents/tiago/source/")
    assert original.status_code == 200
    assert original.content == ROBOT_TTL.encode() and original["Content-Type"].startswith("text/turtle")
    reference = parse_rdf(ROBOT_TTL, format="turtle")
    for accept, fmt in [
        ("application/rdf+xml", "xml"),
        ("application/n-triples", "nt"),
        ("application/ld+json;q=0.9, text/html;q=1.0", "json-ld"),
    ]:
        response = robot_client.get("/api/documents/tiago/revisions/1/source/", HTTP_ACCEPT=accept)
        assert response.status_code == 200, (accept, response.content)
        assert isomorphic(parse_rdf(response.content, format=fmt), reference), accept
    by_query = robot_client.get("/api/documents/tiago/source/?format=xml", HTTP_ACCEPT="text/turtle")
    assert by_query["Content-Type"].startswith("application/rdf+xml")
    assert isinstance(parse_rdf(by_query.content, format="xml"), rdflib.Graph)
    assert robot_client.get("/api/documents/tiago/source/?format=owl-functional").status_code == 400


def test_diff_and_revert(robot_client):
    make_document(owner=robot_client.user)
    robot_client.post(
        "/api/documents/tiago/revisions/create/",
        {"source": ROBOT_TTL.replace("move_base", "move_arm"), "message": "arm", "base_revision": 1},
        format="json",
    )
    diff = robot_client.get("/api/documents/tiago/diff/", {"from": 1, "to": 2}).json()
    assert diff["added"] == ["tiago:Tiago subClassOf (srdl2-cap:hasCapability some srdl2-cap:move_arm)"]
    assert diff["removed"] == ["tiago:Tiago subClassOf (srdl2-cap:hasCapability some srdl2-cap:move_base)"]
    assert "-        [ a owl:Restriction" in diff["text_diff"]
    reverted = robot_client.post("/api/documents/tiago/revert/", {"to_revision": 1}, format="json")
    assert reverted.status_code == 201 and reverted.json()["number"] == 3
    assert robot_client.get("/api/documents/tiago/source/").content == ROBOT_TTL.encode()
    assert robot_client.get("/api/documents/tiago/diff/", {"from": 1, "to": 9}).status_code == 404


def test_private_documents_are_hidden_from_others(db):
    owner = UserFactory(username="owner")
    make_document(owner=owner, is_public=False)
    assert APIClient().get("/api/documents/tiago/").status_code == 403
    assert APIClient().get("/api/documents/").json()["results"] == []
    client = APIClient()
    client.force_authenticate(owner)
    assert client.get("/api/documents/tiago/").status_code == 200


def test_openapi_schema_builds_without_warnings(db):
    from drf_spectacular.drainage import GENERATOR_STATS
    from drf_spectacular.generators import SchemaGenerator

    GENERATOR_STATS.reset()
    schema = SchemaGenerator().get_schema(request=None, public=True)
    assert "/api/documents/{slug}/revisions/create/" in schema["paths"]
    assert not GENERATOR_STATS._warn_cache and not GENERATOR_STATS._error_cache, (
        GENERATOR_STATS._warn_cache,
        GENERATOR_STATS._error_cache,
    )
    assert APIClient().get("/api/schema/").status_code == 200


def test_hostile_nesting_is_a_400_and_a_long_list_is_stored(robot_client):
    deep = (
        "@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .\nk:a k:p " + "[ k:p " * 5000 + "k:b" + " ]" * 5000 + " ."
    )
    response = robot_client.post(
        "/api/documents/create/", {"slug": "deep", "title": "Deep", "source": deep}, format="json"
    )
    assert response.status_code == 400 and "too deeply" in response.json()["detail"]
    waypoints = " ".join(f"k:waypoint{i}" for i in range(2000))
    listed = (
        "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .\n"
        f"k:Waypoint owl:equivalentClass [ owl:oneOf ( {waypoints} ) ] .\n"
    )
    created = robot_client.post(
        "/api/documents/create/", {"slug": "route", "title": "Route", "source": listed}, format="json"
    )
    assert created.status_code == 201, created.content
    assert created.json()["current_revision"]["triple_count"] == 4002
    revised = robot_client.post(
        "/api/documents/route/revisions/create/",
        {"source": listed.replace("k:waypoint7 ", "k:waypoint7b "), "message": "moved", "base_revision": 1},
        format="json",
    )
    assert revised.status_code == 201, revised.content
    diff = robot_client.get("/api/documents/route/diff/", {"from": 1, "to": 2}).json()
    assert len(diff["added"]) == len(diff["removed"]) == 1


def test_oversized_bodies_and_uploads_get_a_json_answer_naming_the_limit(robot_client, settings, monkeypatch):
    from django.core.files.uploadedfile import SimpleUploadedFile, TemporaryUploadedFile

    settings.KB_MAX_UPLOAD_BYTES = 2000
    settings.DATA_UPLOAD_MAX_MEMORY_SIZE = 3000
    settings.FILE_UPLOAD_MAX_MEMORY_SIZE = 1000
    padded = ROBOT_TTL + "#" * 4000 + "\n"
    too_big = robot_client.post(
        "/api/documents/create/", {"slug": "tiago", "title": "TIAGo", "source": padded}, format="json"
    )
    assert too_big.status_code == 413  # was Django's HTML "Bad request" page
    assert "2,000 bytes (KB_MAX_UPLOAD_BYTES)" in too_big.json()["detail"]

    # a big file upload is refused by its size, before it is read into memory
    def no_reading(self, *args):
        raise AssertionError("an oversized upload was read into memory")

    monkeypatch.setattr(TemporaryUploadedFile, "read", no_reading)
    upload = SimpleUploadedFile("tiago.ttl", padded.encode(), content_type="text/turtle")
    response = robot_client.post(
        "/api/documents/create/", {"slug": "tiago", "title": "TIAGo", "file": upload}, format="multipart"
    )
    assert response.status_code == 400
    assert "the upload limit is 2,000 bytes" in response.json()["detail"]
    assert robot_client.get("/api/documents/tiago/").status_code == 404


def test_absurd_pagination_values_are_clamped_not_a_500(robot_client):
    make_document(owner=robot_client.user)
    huge = "9" * 25
    listing = robot_client.get("/api/documents/", {"limit": huge})
    assert listing.status_code == 200 and [d["slug"] for d in listing.json()["results"]] == ["tiago"]
    assert robot_client.get("/api/documents/", {"offset": huge}).json()["results"] == []


def test_imports_never_name_a_private_document_to_those_who_may_not_read_it(db):
    owner = UserFactory(username="owner")
    knowrob = ROBOT_TTL.replace(
        "<http://example.org/kb/tiago.owl> a owl:Ontology ;\n"
        "    owl:imports <package://ias_knowledge_base/owl/knowrob.owl> .",
        "<http://ias.cs.tum.edu/kb/knowrob.owl> a owl:Ontology .",
    )
    make_document(
        owner=owner, slug="secret-knowrob-draft", kind="ontology", title="draft", source=knowrob, is_public=False
    )
    make_document(owner=owner)  # public; imports package://.../knowrob.owl
    anonymous = APIClient().get("/api/documents/tiago/").json()
    assert anonymous["imports"] == [{"iri": "package://ias_knowledge_base/owl/knowrob.owl", "document": None}]
    client = APIClient()
    client.force_authenticate(owner)
    assert client.get("/api/documents/tiago/").json()["imports"][0]["document"] == "secret-knowrob-draft"


def test_unclosed_string_in_turtle_is_a_400_with_line_and_column(robot_client):
    broken = ROBOT_TTL.rstrip() + '\ntiago:tiago-arm rdfs:label "arm .'  # the file ends inside the string
    response = robot_client.post(
        "/api/documents/create/", {"slug": "tiago", "title": "T", "source": broken}, format="json"
    )
    assert response.status_code == 400, response.content
    assert response.json()["line"] == 20 and "closing quote" in response.json()["detail"]


def test_a_nul_in_the_search_is_a_400_not_a_server_error(robot_client):
    """PostgreSQL refuses NUL characters in a query (a 500 there before); every database answers 400."""
    make_document(owner=robot_client.user)
    response = robot_client.get("/api/documents/?q=%00")
    assert response.status_code == 400
    assert response.json() == {"detail": "the search text contains a NUL character (%00); remove it", "field": "q"}
    assert robot_client.get("/api/documents/?q=tia%00go").status_code == 400
    assert [d["slug"] for d in robot_client.get("/api/documents/?q=tiago").json()["results"]] == ["tiago"]


def test_an_identical_resubmission_is_refused_like_the_form_refuses_it(robot_client):
    make_document(owner=robot_client.user)
    url = "/api/documents/tiago/revisions/create/"
    again = robot_client.post(url, {"source": ROBOT_TTL, "message": "again", "base_revision": 1}, format="json")
    assert again.status_code == 400
    assert again.json() == {
        "detail": "the source is identical to revision 1 of 'tiago', the current one; there is nothing to save",
        "field": "source",
    }
    blind = robot_client.post(url, {"source": ROBOT_TTL, "message": "again", "base_revision": None}, format="json")
    assert blind.status_code == 400
    assert [r["number"] for r in robot_client.get("/api/documents/tiago/revisions/").json()] == [1]
    changed = robot_client.post(
        url, {"source": ROBOT_TTL.replace("tiago 1", "tiago one"), "message": "m", "base_revision": 1}, format="json"
    )
    assert changed.status_code == 201
    back = robot_client.post("/api/documents/tiago/revert/", {"to_revision": 2}, format="json")
    assert back.status_code == 400 and "identical to revision 2" in back.json()["detail"]


def test_an_upload_over_the_triple_limit_is_a_400_naming_the_limit(robot_client, settings):
    settings.KB_MAX_TRIPLES = 10
    response = robot_client.post(
        "/api/documents/create/", {"slug": "tiago", "title": "TIAGo", "source": ROBOT_TTL}, format="json"
    )
    assert response.status_code == 400
    body = response.json()
    assert body["detail"] == (
        "tiago: the document holds more than 10 triples, the limit (KB_MAX_TRIPLES). "
        "Split it into several documents linked by owl:imports."
    )
    assert robot_client.get("/api/documents/tiago/").status_code == 404
    from django.core.files.uploadedfile import SimpleUploadedFile

    upload = SimpleUploadedFile("tiago.ttl", ROBOT_TTL.encode(), content_type="text/turtle")
    as_file = robot_client.post(
        "/api/documents/create/", {"slug": "tiago", "title": "TIAGo", "file": upload}, format="multipart"
    )
    assert as_file.status_code == 400 and "more than 10 triples, the limit (KB_MAX_TRIPLES)" in as_file.json()["detail"]


def test_a_source_over_the_size_limit_is_a_400_naming_the_limit(robot_client, settings):
    settings.KB_MAX_UPLOAD_BYTES = 500  # the body itself stays under DATA_UPLOAD_MAX_MEMORY_SIZE
    response = robot_client.post(
        "/api/documents/create/", {"slug": "tiago", "title": "TIAGo", "source": ROBOT_TTL}, format="json"
    )
    assert response.status_code == 400
    assert (
        f"the document is {len(ROBOT_TTL.encode()):,} bytes; the upload limit is 500 bytes"
        in (response.json()["detail"])
    )
    assert robot_client.get("/api/documents/tiago/").status_code == 404
