"""Reading the knowledge base: search, the document summary with imports, downloads, discussions."""

from __future__ import annotations

import json

import pytest
import rdflib
from django.urls import reverse
from pages_sources import SRDL2_CAP, TEST_BOT_TTL

from roboearth_web.knowledge import services

pytestmark = pytest.mark.django_db

BOT = "http://example.org/kb/test-bot.owl#"


@pytest.fixture
def srdl_cap(owner, corpus_path):
    return services.document_create(
        owner=owner,
        kind="ontology",
        slug="srdl2-cap",
        title="SRDL capabilities",
        source=corpus_path(SRDL2_CAP).read_text(encoding="utf-8"),
        format="xml",
    )


class TestSearch:
    def test_search_by_label_by_iri_and_by_kind(self, client, test_bot, srdl_cap):
        listing = lambda **q: client.get(reverse("pages:document-list"), q).content.decode()  # noqa: E731
        assert "Test bot" in listing(q="test bot one")  # an rdfs:label of an individual
        assert "Test bot" in listing(q=f"{BOT}testbot1")  # a defined IRI
        assert "SRDL capabilities" not in listing(q="test bot one")
        assert "SRDL capabilities" in listing(kind="ontology") and "Test bot" not in listing(kind="ontology")
        assert "No document matches" in listing(q="PancakeFlipping")


class TestDocumentPage:
    def test_summary_lists_classes_individuals_labels_and_imports(self, client, test_bot, srdl_cap):
        page = client.get(reverse("pages:document-detail", args=["test-bot"])).content.decode()
        assert "http://example.org/kb/test-bot.owl" in page
        assert "TestBot" in page and "testbot1" in page and "test bot one" in page
        # One import resolves to the uploaded SRDL document, the other is named as missing.
        assert reverse("pages:document-detail", args=["srdl2-cap"]) in page
        assert "http://example.org/kb/not-uploaded.owl" in page
        assert "not in the knowledge base" in page
        imported = client.get(reverse("pages:document-detail", args=["srdl2-cap"])).content.decode()
        imported_by = imported[imported.index('id="imported-by"') :]
        assert reverse("pages:document-detail", args=["test-bot"]) in imported_by

    def test_private_imports_are_not_named_to_strangers(self, client, owner, stranger, corpus_path, test_bot):
        services.document_create(
            owner=owner,
            kind="ontology",
            slug="srdl2-cap",
            title="Secret capabilities",
            source=corpus_path(SRDL2_CAP).read_bytes(),
            format="xml",
            is_public=False,
        )
        client.force_login(stranger)
        page = client.get(reverse("pages:document-detail", args=["test-bot"])).content.decode()
        assert "Secret capabilities" not in page and "a private document you cannot read" in page
        client.force_login(owner)
        assert "Secret capabilities" in client.get(reverse("pages:document-detail", args=["test-bot"])).content.decode()

    def test_large_real_file_renders(self, client, owner, knowrob_source):
        services.document_create(
            owner=owner, kind="ontology", slug="knowrob", title="KnowRob", source=knowrob_source, format="xml"
        )
        response = client.get(reverse("pages:document-detail", args=["knowrob"]))
        assert response.status_code == 200
        assert b"http://ias.cs.tum.edu/kb/knowrob.owl" in response.content
        assert b"Drink" in response.content


class TestDownload:
    def url(self, **query):
        base = reverse("pages:document-download", args=["test-bot"])
        return base + ("?" + "&".join(f"{k}={v}" for k, v in query.items()) if query else "")

    def test_without_a_format_the_source_comes_back_as_uploaded(self, client, test_bot):
        response = client.get(self.url())
        assert response["Content-Type"].startswith("text/turtle")
        assert response.content.decode() == TEST_BOT_TTL

    @pytest.mark.parametrize(
        "query, content_type, parser",
        [
            ("xml", "application/rdf+xml", "xml"),
            ("nt", "application/n-triples", "nt"),
            ("json-ld", "application/ld+json", "json-ld"),
            ("turtle", "text/turtle", "turtle"),
        ],
    )
    def test_query_format(self, client, test_bot, query, content_type, parser):
        response = client.get(self.url(format=query))
        assert response.status_code == 200
        assert response["Content-Type"].startswith(content_type)
        graph = rdflib.Graph().parse(data=response.content, format=parser)
        assert len(graph) == len(rdflib.Graph().parse(data=TEST_BOT_TTL, format="turtle"))

    def test_accept_header(self, client, test_bot):
        response = client.get(self.url(), HTTP_ACCEPT="application/ld+json, text/turtle;q=0.5")
        assert response["Content-Type"].startswith("application/ld+json")
        assert "Accept" in [v.strip() for v in response["Vary"].split(",")]
        assert isinstance(json.loads(response.content), (list, dict))

    def test_rdf_clients_asking_the_page_are_sent_to_the_download(self, client, test_bot):
        page = reverse("pages:document-detail", args=["test-bot"])
        response = client.get(page, HTTP_ACCEPT="text/turtle")
        assert response.status_code == 303
        assert response["Location"] == self.url(format="turtle")
        browser = "text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8"
        assert client.get(page, HTTP_ACCEPT=browser).status_code == 200

    def test_unservable_accept_is_406_with_the_offer(self, client, test_bot):
        response = client.get(self.url(), HTTP_ACCEPT="image/png")
        assert response.status_code == 406
        assert b"text/turtle" in response.content

    def test_old_revision_download(self, client, owner, test_bot):
        services.revision_create(
            document=test_bot,
            author=owner,
            source=TEST_BOT_TTL.replace("move_base", "move_arm"),
            format="turtle",
            message="arm",
            base_revision_number=1,
        )
        old = client.get(reverse("pages:revision-download", args=["test-bot", 1]))
        assert old.content.decode() == TEST_BOT_TTL
        assert "test-bot-r1.ttl" in old["Content-Disposition"]


class TestDiscussions:
    def test_thread_about_an_entity_with_comments_closed_and_reopened(self, client, owner, stranger, test_bot):
        client.force_login(stranger)
        response = client.post(
            reverse("pages:thread-list", args=["test-bot"]),
            {
                "title": "Is move_base right?",
                "entity_iri": f"{BOT}TestBot",
                "body": "The test bot has no wheels in the URDF.",
            },
        )
        assert response.status_code == 302
        thread_url = response["Location"]
        page = client.get(thread_url).content.decode()
        assert "Is move_base right?" in page and "no wheels" in page and f"{BOT}TestBot" in page

        client.force_login(owner)
        client.post(thread_url, {"body": "It has a holonomic base; see revision 1."})
        client.post(thread_url + "status/", {"status": "closed"})
        page = client.get(thread_url).content.decode()
        assert "holonomic base" in page
        assert '<span class="thread-status closed" id="thread-status">closed</span>' in page

        listing = client.get(
            reverse("pages:thread-list", args=["test-bot"]), {"entity": f"{BOT}TestBot"}
        ).content.decode()
        assert "Is move_base right?" in listing
        assert "closed" in listing

    def test_open_discussions_are_listed_before_closed_ones(self, client, owner, test_bot):
        settled = services.thread_create(document=test_bot, author=owner, title="Units", body="Metres?")
        services.thread_set_status(thread=settled, user=owner, status="closed")
        services.thread_create(document=test_bot, author=owner, title="Gripper force", body="How much?")
        page = client.get(reverse("pages:thread-list", args=["test-bot"])).content.decode()
        assert page.index("Gripper force") < page.index("Units")

    def test_anonymous_reads_threads_but_must_log_in_to_post(self, client, owner, test_bot):
        services.thread_create(document=test_bot, author=owner, title="Units", body="Metres everywhere.")
        assert b"Units" in client.get(reverse("pages:thread-list", args=["test-bot"])).content
        response = client.post(reverse("pages:thread-list", args=["test-bot"]), {"title": "x", "body": "y"})
        assert response.status_code == 302 and response["Location"].startswith(reverse("login"))


def test_only_the_author_or_editors_may_close_a_discussion(client, owner, editor, stranger, test_bot):
    thread = services.thread_create(document=test_bot, author=editor, title="Wheel radius", body="0.1 m?")
    url = reverse("pages:thread-detail", args=["test-bot", thread.pk])
    client.force_login(stranger)
    assert b"Close the discussion" not in client.get(url).content
    assert client.post(url + "status/", {"status": "closed"}).status_code == 403
    thread.refresh_from_db()
    assert thread.status == "open"
    client.force_login(owner)  # an editor of the document (its owner), not the thread's author
    assert b"Close the discussion" in client.get(url).content
    client.post(url + "status/", {"status": "closed"})
    thread.refresh_from_db()
    assert thread.status == "closed"
