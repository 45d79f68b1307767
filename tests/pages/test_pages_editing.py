"""Upload, edit (parse errors and stale bases), diff and revert through the browser pages."""

from __future__ import annotations

import re
from html import unescape

import pytest
import rdflib
from django.core.files.uploadedfile import SimpleUploadedFile
from django.urls import reverse
from pages_sources import AMIGO, SRDL2_CAP, TEST_BOT_TTL

from roboearth_web.knowledge.models import Document, Revision

pytestmark = pytest.mark.django_db

BROKEN_TTL = TEST_BOT_TTL.replace('rdfs:label "test bot one" .', 'rdfs:label "test bot one" ;\n    bot:weight 12 kg .')


def textarea_text(html: str, name: str = "source") -> str:
    match = re.search(rf'<textarea[^>]*name="{name}"[^>]*>\n?(.*?)</textarea>', html, re.S)
    assert match, f"no textarea {name!r} on the page"
    return unescape(match.group(1))


def revision_count(slug: str) -> int:
    return Revision.objects.filter(document__slug=slug).count()


class TestUpload:
    def test_upload_a_real_corpus_file(self, client, owner, corpus_path):
        path = corpus_path(SRDL2_CAP)
        client.force_login(owner)
        response = client.post(
            reverse("pages:document-upload"),
            {
                "kind": "ontology",
                "title": "SRDL capabilities",
                "slug": "srdl2-cap",
                "is_public": "on",
                "message": "From KnowRob",
                "file": SimpleUploadedFile(path.name, path.read_bytes()),
            },
        )
        assert response.status_code == 302
        assert response["Location"] == reverse("pages:document-detail", args=["srdl2-cap"])
        document = Document.objects.get(slug="srdl2-cap")
        assert document.current_revision.source == path.read_text(encoding="utf-8")
        assert document.current_revision.triple_count == len(rdflib.Graph().parse(path, format="xml"))

        page = client.get(response["Location"]).content.decode()
        assert "SRDL capabilities" in page
        assert "http://ias.cs.tum.edu/kb/srdl2-cap.owl" in page
        assert "GraspingCapability" in page  # a class the summary lists
        assert 'class="source"' in page  # highlighted source

    def test_kind_is_detected_when_left_open(self, client, owner, corpus_path):
        path = corpus_path(AMIGO)
        client.force_login(owner)
        response = client.post(
            reverse("pages:document-upload"),
            {
                "kind": "",
                "is_public": "on",
                "file": SimpleUploadedFile("amigo.owl", path.read_bytes()),
            },
        )
        assert response.status_code == 302
        document = Document.objects.get(slug="amigo")
        assert (document.kind, document.title) == ("robot", "amigo")

    def test_taken_identifier_is_named_and_nothing_changes(self, client, owner, test_bot):
        client.force_login(owner)
        response = client.post(
            reverse("pages:document-upload"),
            {
                "kind": "robot",
                "title": "Test bot",
                "source": TEST_BOT_TTL.replace("move_base", "move_arm"),
            },
        )
        assert response.status_code == 400
        assert b"already exists" in response.content
        assert revision_count("test-bot") == 1

    def test_upload_by_paste(self, client, owner):
        client.force_login(owner)
        response = client.post(
            reverse("pages:document-upload"),
            {
                "kind": "robot",
                "title": "Test bot",
                "source": TEST_BOT_TTL,
                "is_public": "on",
            },
        )
        assert response.status_code == 302
        document = Document.objects.get(slug="test-bot")
        assert document.kind == "robot"
        assert document.current_revision.number == 1
        assert document.current_revision.source == TEST_BOT_TTL

    def test_upload_with_a_parse_error_keeps_the_text_and_stores_nothing(self, client, owner):
        client.force_login(owner)
        response = client.post(
            reverse("pages:document-upload"),
            {
                "kind": "robot",
                "title": "Broken bot",
                "file": SimpleUploadedFile("broken-bot.ttl", BROKEN_TTL.encode()),
            },
        )
        assert response.status_code == 400
        page = response.content.decode()
        assert "nothing was saved" in page
        assert re.search(r"line \d+", page)
        assert textarea_text(page) == BROKEN_TTL  # the file's text moves into the paste box
        assert 'name="slug" value="broken-bot"' in page and 'name="title" value="Broken bot"' in page
        assert 'class="errorlist' not in page  # only the parse error, no complaint about the form
        assert not Document.objects.filter(slug="broken-bot").exists()

    def test_anonymous_upload_goes_to_login(self, client):
        response = client.get(reverse("pages:document-upload"))
        assert response.status_code == 302
        assert response["Location"].startswith(reverse("login"))


class TestEdit:
    def edit(self, client, document, source, *, base, message="change"):
        return client.post(
            reverse("pages:revision-edit", args=[document.slug]),
            {"source": source, "message": message, "base_revision": base},
        )

    def test_edit_form_starts_from_the_current_revision(self, client, owner, test_bot):
        client.force_login(owner)
        page = client.get(reverse("pages:revision-edit", args=["test-bot"])).content.decode()
        assert textarea_text(page) == TEST_BOT_TTL
        assert 'name="base_revision" value="1"' in page

    def test_saving_makes_a_new_revision(self, client, owner, test_bot):
        client.force_login(owner)
        changed = TEST_BOT_TTL.replace("move_base", "move_arm")
        response = self.edit(client, test_bot, changed, base=1, message="arm instead of base")
        assert response.status_code == 302
        test_bot.refresh_from_db()
        assert test_bot.current_revision.number == 2
        assert test_bot.current_revision.source == changed
        assert test_bot.current_revision.message == "arm instead of base"

    def test_saving_unchanged_text_makes_no_revision(self, client, owner, test_bot):
        client.force_login(owner)
        response = self.edit(client, test_bot, TEST_BOT_TTL, base=1)
        assert response.status_code == 400
        assert b"identical to revision 1" in response.content
        assert revision_count("test-bot") == 1

    def test_old_revision_page_shows_its_source_and_offers_revert(self, client, owner, test_bot):
        client.force_login(owner)
        self.edit(client, test_bot, TEST_BOT_TTL.replace("move_base", "move_arm"), base=1)
        page = unescape(client.get(reverse("pages:revision-detail", args=["test-bot", 1])).content.decode())
        assert "move_base" in page and "move_arm" not in page
        assert reverse("pages:revision-revert", args=["test-bot", 1]) in page

    def test_browser_crlf_keeps_the_documents_line_endings(self, client, owner, test_bot):
        """Browsers send textarea lines ended by CRLF; a one-line edit must stay a one-line change."""
        client.force_login(owner)
        changed = TEST_BOT_TTL.replace("move_base", "move_arm")
        assert self.edit(client, test_bot, changed.replace("\n", "\r\n"), base=1).status_code == 302
        test_bot.refresh_from_db()
        assert test_bot.current_revision.source == changed
        diff = client.get(reverse("pages:revision-diff", args=["test-bot"]), {"from": 1, "to": 2}).content.decode()
        assert diff.count('<span class="del">') == 1 and diff.count('<span class="add">') == 1

    def test_crlf_documents_stay_crlf(self, client, owner):
        from roboearth_web.knowledge import services

        windows = TEST_BOT_TTL.replace("\n", "\r\n")
        document = services.document_create(
            owner=owner, kind="robot", slug="windows-bot", title="Windows bot", source=windows.encode(), format="turtle"
        )
        client.force_login(owner)
        changed = windows.replace("move_base", "move_arm")
        assert self.edit(client, document, changed, base=1).status_code == 302
        document.refresh_from_db()
        assert document.current_revision.source == changed

    def test_parse_error_shows_line_and_column_keeps_text_and_stores_nothing(self, client, owner, test_bot):
        client.force_login(owner)
        response = self.edit(client, test_bot, BROKEN_TTL, base=1)
        assert response.status_code == 400
        page = response.content.decode()
        error_line = BROKEN_TTL.splitlines().index("    bot:weight 12 kg .") + 1
        assert f"line {error_line}" in page
        assert re.search(r"line \d+, column \d+", page)
        assert textarea_text(page) == BROKEN_TTL
        assert 'name="base_revision" value="1"' in page
        assert revision_count("test-bot") == 1

    def test_stale_base_shows_the_conflict_and_never_overwrites(self, client, owner, editor, test_bot):
        from roboearth_web.knowledge import services

        services.role_grant(document=test_bot, user=editor, role="editor", granted_by=owner)
        theirs = TEST_BOT_TTL.replace('"Test bot"@en', '"Test robot"@en')
        mine = TEST_BOT_TTL.replace("move_base", "move_arm")
        client.force_login(editor)
        assert self.edit(client, test_bot, theirs, base=1, message="rename").status_code == 302

        client.force_login(owner)
        response = self.edit(client, test_bot, mine, base=1, message="arm")  # opened before the rename
        assert response.status_code == 409
        page = response.content.decode()
        assert "newer revision" in page and "revision 2" in page
        assert textarea_text(page) == mine  # the user's text, for merging
        assert 'name="base_revision" value="2"' in page  # resubmitting builds on the newer revision
        assert "Test robot" in page  # the newer revision's change is shown in the diff
        assert revision_count("test-bot") == 2
        test_bot.refresh_from_db()
        assert test_bot.current_revision.source == theirs

        resubmitted = self.edit(client, test_bot, mine.replace('"Test bot"@en', '"Test robot"@en'), base=2)
        assert resubmitted.status_code == 302
        assert revision_count("test-bot") == 3


class TestDiffAndRevert:
    @pytest.fixture
    def edited_bot(self, test_bot, owner):
        from roboearth_web.knowledge import services

        services.revision_create(
            document=test_bot,
            author=owner,
            source=TEST_BOT_TTL.replace("move_base", "move_arm").replace('"test bot one"', '"test bot number one"'),
            format="turtle",
            message="arm, relabel",
            base_revision_number=1,
        )
        return test_bot

    def test_diff_shows_added_and_removed_triples_and_text(self, client, edited_bot):
        response = client.get(reverse("pages:revision-diff", args=["test-bot"]), {"from": 1, "to": 2})
        assert response.status_code == 200
        page = unescape(response.content.decode())
        removed = re.findall(r'<li class="removed">(.*?)</li>', page, re.S)
        added = re.findall(r'<li class="added">(.*?)</li>', page, re.S)
        assert any("test bot one" in line for line in removed)
        assert any("test bot number one" in line for line in added)
        # The restriction is a blank node: it must read as the restriction, not as _:b123.
        assert any("move_base" in line for line in removed) and any("move_arm" in line for line in added)
        assert not any(re.search(r"_:[A-Za-z0-9]{6,}", line) for line in removed + added)
        text_diff = re.search(r'<pre class="text-diff" id="text-diff">(.*?)</pre>', page, re.S).group(1)
        assert '<span class="del">-    rdfs:label "test bot one" .</span>' in text_diff
        assert '<span class="add">+    rdfs:label "test bot number one" .</span>' in text_diff

    def test_diff_defaults_to_the_last_change(self, client, edited_bot):
        page = client.get(reverse("pages:revision-diff", args=["test-bot"])).content.decode()
        assert "Revision 1 → 2" in page

    def test_diff_of_unknown_revision_is_404(self, client, edited_bot):
        response = client.get(reverse("pages:revision-diff", args=["test-bot"]), {"from": 1, "to": 9})
        assert response.status_code == 404

    def test_revert_creates_a_new_revision_with_the_old_content(self, client, owner, edited_bot):
        client.force_login(owner)
        response = client.post(reverse("pages:revision-revert", args=["test-bot", 1]), {"message": "back to base"})
        assert response.status_code == 302
        edited_bot.refresh_from_db()
        current = edited_bot.current_revision
        assert current.number == 3
        assert current.source == TEST_BOT_TTL
        assert revision_count("test-bot") == 3
        history = client.get(reverse("pages:revision-history", args=["test-bot"])).content.decode()
        assert "arm, relabel" in history and "back to base" in history

    def test_revert_needs_post(self, client, owner, edited_bot):
        client.force_login(owner)
        response = client.get(reverse("pages:revision-revert", args=["test-bot", 1]))
        assert response.status_code == 405
        assert revision_count("test-bot") == 2
