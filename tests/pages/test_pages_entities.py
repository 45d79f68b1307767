"""Entity pages, the class tree, and editing one entity's statements (a new revision of its document)."""

from __future__ import annotations

import re
from html import unescape
from urllib.parse import quote

import pytest
import rdflib
from django.urls import reverse
from pages_sources import TEST_BOT_TTL

from roboearth_web.knowledge import services
from roboearth_web.knowledge.models import DiscussionThread, Revision

pytestmark = pytest.mark.django_db

BOT = "http://example.org/kb/test-bot.owl#"
TEST_BOT = BOT + "TestBot"
KNOWROB_NS = "http://ias.cs.tum.edu/kb/knowrob.owl#"


def entity_url(slug: str, iri: str, *, edit: bool = False) -> str:
    name = "pages:entity-edit" if edit else "pages:entity-detail"
    return f"{reverse(name, args=[slug])}?iri={quote(iri, safe='')}"


def textarea_text(html: str, name: str) -> str:
    match = re.search(rf'<textarea[^>]*name="{name}"[^>]*>\n?(.*?)</textarea>', html, re.S)
    assert match, f"no textarea {name!r} on the page"
    return unescape(match.group(1))


def edit_post(client, slug, iri, statements, base, message="Change it"):
    return client.post(
        entity_url(slug, iri, edit=True),
        {"iri": iri, "statements": statements, "message": message, "base_revision": base},
    )


@pytest.fixture
def knowrob(db, owner, knowrob_source):
    return services.document_create(
        owner=owner,
        kind="ontology",
        slug="knowrob",
        title="KnowRob",
        source=knowrob_source,
        format="xml",
        message="From KnowRob",
    )


class TestEntityPage:
    def test_statements_label_and_discussions(self, client, test_bot, owner):
        services.thread_create(
            document=test_bot, author=owner, title="Is it a robot?", body="It looks like one", entity_iri=TEST_BOT
        )
        services.thread_create(document=test_bot, author=owner, title="Unrelated", body="x")
        page = client.get(entity_url("test-bot", TEST_BOT))
        assert page.status_code == 200
        html = page.content.decode()
        assert "Test bot" in html  # its rdfs:label is its name
        assert "owl:someValuesFrom" in unescape(html)  # the restriction's blank node is part of its description
        assert "an anonymous Restriction" in html
        assert "Is it a robot?" in html and "Unrelated" not in html
        thread = DiscussionThread.objects.get(title="Is it a robot?")
        assert reverse("pages:thread-detail", args=["test-bot", thread.pk]) in html

    def test_document_page_links_its_entities(self, client, test_bot):
        html = client.get(reverse("pages:document-detail", args=["test-bot"])).content.decode()
        assert f'href="{entity_url("test-bot", TEST_BOT)}"' in html
        assert reverse("pages:class-tree", args=["test-bot"]) in html

    def test_an_iri_the_document_does_not_describe_is_404(self, client, test_bot):
        assert client.get(entity_url("test-bot", BOT + "Nothing")).status_code == 404
        assert client.get(reverse("pages:entity-detail", args=["test-bot"])).status_code == 404

    def test_used_in_other_documents_only_those_the_visitor_may_read(self, client, test_bot, owner, stranger):
        user_ttl = (
            "@prefix bot: <http://example.org/kb/test-bot.owl#> .\n"
            "@prefix ex: <http://example.org/kb/users.owl#> .\n"
            "ex:mine a bot:TestBot .\n"
        )
        services.document_create(
            owner=owner,
            kind="ontology",
            slug="uses-bot",
            title="Uses the bot",
            source=user_ttl,
            format="turtle",
            message="m",
        )
        secret = services.document_create(
            owner=owner,
            kind="ontology",
            slug="secret-bot",
            title="Secret user",
            source=user_ttl.replace("mine", "hers"),
            format="turtle",
            message="m",
            is_public=False,
        )
        client.force_login(stranger)
        html = client.get(entity_url("test-bot", TEST_BOT)).content.decode()
        assert "Uses the bot" in html and reverse("pages:document-detail", args=["uses-bot"]) in html
        assert "Secret user" not in html and secret.slug not in html
        client.force_login(owner)
        assert "Secret user" in client.get(entity_url("test-bot", TEST_BOT)).content.decode()

    def test_archived_documents_are_not_listed_as_users(self, client, test_bot, owner):
        user_ttl = (
            "@prefix bot: <http://example.org/kb/test-bot.owl#> .\n"
            "@prefix ex: <http://example.org/kb/users.owl#> .\n"
            "ex:old a bot:TestBot .\n"
        )
        old = services.document_create(
            owner=owner,
            kind="ontology",
            slug="old-bot-user",
            title="Old user",
            source=user_ttl,
            format="turtle",
            message="m",
        )
        client.force_login(owner)
        assert "Old user" in client.get(entity_url("test-bot", TEST_BOT)).content.decode()
        services.document_set_archived(document=old, archived=True, by=owner)
        assert "Old user" not in client.get(entity_url("test-bot", TEST_BOT)).content.decode()
        services.document_set_archived(document=old, archived=False, by=owner)
        assert "Old user" in client.get(entity_url("test-bot", TEST_BOT)).content.decode()

    def test_private_document_entities_stay_private(self, client, owner, stranger):
        services.document_create(
            owner=owner,
            kind="robot",
            slug="private-bot",
            title="Private bot",
            source=TEST_BOT_TTL,
            format="turtle",
            message="m",
            is_public=False,
        )
        anonymous = client.get(entity_url("private-bot", TEST_BOT))
        assert anonymous.status_code == 302 and "login" in anonymous["Location"]
        assert client.get(reverse("pages:class-tree", args=["private-bot"])).status_code == 302
        client.force_login(stranger)
        assert client.get(entity_url("private-bot", TEST_BOT)).status_code == 403
        assert client.get(reverse("pages:class-tree", args=["private-bot"])).status_code == 403
        assert edit_post(client, "private-bot", TEST_BOT, "bot:X a bot:Y .", 1).status_code == 403
        client.force_login(owner)
        assert client.get(entity_url("private-bot", TEST_BOT)).status_code == 200


class TestClassTree:
    def test_knowrob_tree_nests_subclasses_in_details(self, client, knowrob):
        response = client.get(reverse("pages:class-tree", args=["knowrob"]))
        assert response.status_code == 200
        html = response.content.decode()
        graph = rdflib.Graph().parse(data=knowrob.current_revision.source, format="xml")
        # a real subClassOf edge of knowrob.owl: the child is listed inside the parent's <details>
        child, parent = next(
            (str(s), str(o))
            for s, o in graph.subject_objects(rdflib.RDFS.subClassOf)
            if isinstance(o, rdflib.URIRef)
            and str(s).startswith(KNOWROB_NS)
            and str(o).startswith(KNOWROB_NS)
            and s != o
        )
        parent_at = html.index(f'title="{parent}"')
        details_open = html.rfind("<details", 0, parent_at)
        assert details_open != -1 and "<summary>" in html[details_open : parent_at + 200]
        assert f'title="{child}"' in html
        assert html.count("<details") == html.count("</details>") > 10
        assert entity_url("knowrob", parent).split("?iri=")[1] in html

    def test_tree_of_a_small_document(self, client, owner):
        ttl = (
            "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
            "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
            "@prefix ex: <http://example.org/kb/tree.owl#> .\n"
            "<http://example.org/kb/tree.owl> a owl:Ontology .\n"
            'ex:Thing a owl:Class ; rdfs:label "Anything" .\n'
            "ex:Robot a owl:Class ; rdfs:subClassOf ex:Thing .\n"
            "ex:Arm a owl:Class ; rdfs:subClassOf ex:Thing .\n"
            "ex:RobotArm a owl:Class ; rdfs:subClassOf ex:Robot, ex:Arm .\n"
        )
        services.document_create(
            owner=owner, kind="ontology", slug="tree", title="Tree", source=ttl, format="turtle", message="m"
        )
        html = client.get(reverse("pages:class-tree", args=["tree"])).content.decode()
        thing = html.index(">Anything</a>")
        assert thing < html.index(">Arm</a>") < html.index(">Robot</a>")
        # RobotArm under both parents, expanded once
        assert html.count('title="http://example.org/kb/tree.owl#RobotArm"') == 2
        assert "also here" in html


class TestEntityEdit:
    def test_form_shows_the_entitys_turtle(self, client, test_bot, owner):
        client.force_login(owner)
        html = client.get(entity_url("test-bot", TEST_BOT, edit=True)).content.decode()
        text = textarea_text(html, "statements")
        graph = rdflib.Graph().parse(data=text, format="turtle")
        assert (rdflib.URIRef(TEST_BOT), rdflib.RDFS.label, rdflib.Literal("Test bot", lang="en")) in graph
        assert all(s == rdflib.URIRef(TEST_BOT) or isinstance(s, rdflib.BNode) for s in graph.subjects())

    def test_saving_makes_a_revision_in_the_documents_format(self, client, test_bot, owner):
        client.force_login(owner)
        text = textarea_text(client.get(entity_url("test-bot", TEST_BOT, edit=True)).content.decode(), "statements")
        text = text.replace('"Test bot"@en', '"Test robot"@en')
        response = edit_post(client, "test-bot", TEST_BOT, text, 1, message="Rename")
        assert response.status_code == 302
        assert response["Location"] == entity_url("test-bot", TEST_BOT)
        revision = Revision.objects.get(document__slug="test-bot", number=2)
        assert revision.format == "turtle" and revision.message == "Rename"
        graph = rdflib.Graph().parse(data=revision.source, format="turtle")
        node = rdflib.URIRef(TEST_BOT)
        assert set(graph.objects(node, rdflib.RDFS.label)) == {rdflib.Literal("Test robot", lang="en")}
        # the rest of the document is kept: the individual, the imports, the restriction
        assert (rdflib.URIRef(BOT + "testbot1"), rdflib.RDFS.label, rdflib.Literal("test bot one")) in graph
        assert len(list(graph.objects(None, rdflib.OWL.imports))) == 2
        assert len(list(graph.objects(node, rdflib.RDFS.subClassOf))) == 1
        assert len(graph) == len(rdflib.Graph().parse(data=TEST_BOT_TTL, format="turtle"))
        assert revision.added_count == 1 and revision.removed_count == 1

    def test_editing_a_knowrob_class_keeps_rdfxml(self, client, knowrob, owner):
        client.force_login(owner)
        iri = KNOWROB_NS + "Drink"
        text = textarea_text(client.get(entity_url("knowrob", iri, edit=True)).content.decode(), "statements")
        text = text.rstrip().rstrip(".") + ' ;\n    rdfs:comment "Something to drink" .\n'
        if "@prefix rdfs:" not in text:
            text = "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n" + text
        response = edit_post(client, "knowrob", iri, text, 1)
        assert response.status_code == 302, response.content.decode()[:2000]
        revision = Revision.objects.get(document__slug="knowrob", number=2)
        assert revision.format == "xml"
        graph = rdflib.Graph().parse(data=revision.source, format="xml")
        assert (rdflib.URIRef(iri), rdflib.RDFS.comment, rdflib.Literal("Something to drink")) in graph
        assert len(graph) == knowrob.current_revision.triple_count + 1
        assert revision.added_count == 1 and revision.removed_count == 0

    def test_bad_turtle_gets_a_located_error_and_keeps_the_text(self, client, test_bot, owner):
        client.force_login(owner)
        broken = "@prefix bot: <http://example.org/kb/test-bot.owl#> .\n\nbot:TestBot bot:weight 12 kg .\n"
        response = edit_post(client, "test-bot", TEST_BOT, broken, 1)
        assert response.status_code == 400
        html = response.content.decode()
        assert 'id="parse-error"' in html and 'data-line="3"' in html
        assert textarea_text(html, "statements") == broken
        assert Revision.objects.filter(document__slug="test-bot").count() == 1

    def test_statements_about_another_subject_are_refused(self, client, test_bot, owner):
        client.force_login(owner)
        other = (
            "@prefix bot: <http://example.org/kb/test-bot.owl#> .\nbot:TestBot a bot:Robot .\nbot:Other a bot:Robot .\n"
        )
        response = edit_post(client, "test-bot", TEST_BOT, other, 1)
        assert response.status_code == 400
        html = unescape(response.content.decode())
        assert BOT + "Other" in html
        assert textarea_text(response.content.decode(), "statements") == other
        assert Revision.objects.filter(document__slug="test-bot").count() == 1

    def test_unchanged_statements_store_nothing(self, client, test_bot, owner):
        client.force_login(owner)
        text = textarea_text(client.get(entity_url("test-bot", TEST_BOT, edit=True)).content.decode(), "statements")
        response = edit_post(client, "test-bot", TEST_BOT, text, 1)
        assert response.status_code == 400
        assert "nothing to save" in response.content.decode()
        assert Revision.objects.filter(document__slug="test-bot").count() == 1

    def test_stale_base_is_a_conflict_that_keeps_the_text(self, client, test_bot, owner):
        client.force_login(owner)
        text = textarea_text(client.get(entity_url("test-bot", TEST_BOT, edit=True)).content.decode(), "statements")
        services.revision_create(
            document=test_bot,
            author=owner,
            source=TEST_BOT_TTL.replace('"test bot one"', '"bot one"'),
            format="turtle",
            message="someone else",
            base_revision_number=1,
        )
        mine = text.replace('"Test bot"@en', '"Mine"@en')
        response = edit_post(client, "test-bot", TEST_BOT, mine, 1)
        assert response.status_code == 409
        html = response.content.decode()
        assert 'id="conflict"' in html and 'name="base_revision" value="2"' in html
        assert textarea_text(html, "statements") == mine
        assert Revision.objects.filter(document__slug="test-bot").count() == 2
        assert edit_post(client, "test-bot", TEST_BOT, mine, 2).status_code == 302
        latest = Revision.objects.get(document__slug="test-bot", number=3)
        graph = rdflib.Graph().parse(data=latest.source, format="turtle")
        assert (rdflib.URIRef(BOT + "testbot1"), rdflib.RDFS.label, rdflib.Literal("bot one")) in graph  # theirs kept

    def test_viewers_may_not_edit(self, client, test_bot, stranger):
        client.force_login(stranger)
        assert client.get(entity_url("test-bot", TEST_BOT, edit=True)).status_code == 403
        assert edit_post(client, "test-bot", TEST_BOT, "x", 1).status_code == 403
        client.logout()
        assert client.get(entity_url("test-bot", TEST_BOT, edit=True)).status_code == 302


@pytest.mark.browser
@pytest.mark.django_db(transaction=True)
@pytest.mark.usefixtures("vendored_js")
def test_entity_editor_numbers_lines_and_jumps_to_the_error(chromium, live_server, django_user_model):
    user = django_user_model.objects.create_user("ada", password="pw-ada-123")
    services.document_create(
        owner=user, kind="robot", slug="test-bot", title="Test bot", source=TEST_BOT_TTL, format="turtle", message="m"
    )
    context = chromium.new_context()
    page = context.new_page()
    errors: list[str] = []
    page.on("console", lambda message: errors.append(message.text) if message.type == "error" else None)
    numbers = ".cm-editor .cm-lineNumbers .cm-gutterElement:visible"  # CodeMirror (static/js/editor.js)
    try:
        page.goto(f"{live_server.url}/accounts/login/")
        page.fill("#id_username", "ada")
        page.fill("#id_password", "pw-ada-123")
        page.click("form.stacked button.primary")
        page.wait_for_load_state("load")
        page.goto(live_server.url + entity_url("test-bot", TEST_BOT, edit=True))
        page.wait_for_selector(".cm-editor .cm-content")
        text = page.input_value("#id_statements")
        shown = [n for n in page.locator(numbers).all_inner_texts() if n.strip()]
        assert shown == [str(i) for i in range(1, text.count("\n") + 2)]
        broken = text + "bot:TestBot bot:weight 12 kg .\n"
        page.click(".cm-editor .cm-content")
        page.keyboard.press("Control+End")
        page.keyboard.type("bot:TestBot bot:weight 12 kg .")  # typed key by key into CodeMirror
        page.keyboard.press("Enter")
        assert page.locator(numbers).all_inner_texts()[-1] == str(broken.count("\n") + 1)  # follows typing
        page.fill("#id_message", "weight")
        page.click("#entity-edit-form button.primary")
        page.wait_for_load_state("load")
        page.wait_for_selector(".cm-editor .cm-content")
        error_line = int(page.get_attribute("#parse-error", "data-line"))
        assert error_line == broken.splitlines().index("bot:TestBot bot:weight 12 kg .") + 1
        caret_line = page.evaluate("""() => {
            const editor = document.querySelector('.cm-editor');
            if (!editor.contains(document.activeElement)) return 0;
            return parseInt(editor.querySelector('.cm-activeLineGutter').textContent, 10);
        }""")
        assert caret_line == error_line
        page.goto(f"{live_server.url}/documents/test-bot/edit/")  # the document's own editor is numbered too
        page.wait_for_selector(".cm-editor .cm-content")
        last = [n for n in page.locator(numbers).all_inner_texts() if n.strip()][-1]
        assert last == str(page.input_value("#id_source").count("\n") + 1)
        # no CSP refusal, no script error (the 400 of the refused save itself is reported as a failed load)
        assert [e for e in errors if not e.startswith("Failed to load resource")] == []
    finally:
        context.close()
