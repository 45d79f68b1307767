"""Who may read and write: anonymous read of public documents, editors write, owners manage roles."""

from __future__ import annotations

import pytest
from django.urls import reverse
from pages_sources import TEST_BOT_TTL

from roboearth_web.knowledge import services
from roboearth_web.knowledge.models import Revision

pytestmark = pytest.mark.django_db


@pytest.fixture
def private_bot(owner):
    return services.document_create(
        owner=owner,
        kind="robot",
        slug="secret-bot",
        title="Secret bot",
        source=TEST_BOT_TTL,
        format="turtle",
        is_public=False,
    )


ARM_TTL = TEST_BOT_TTL.replace("move_base", "move_arm")


def edit_post(client, slug, base=1, source=ARM_TTL):
    return client.post(
        reverse("pages:revision-edit", args=[slug]), {"source": source, "message": "m", "base_revision": base}
    )


def test_anonymous_reads_public_documents(client, test_bot):
    for name in ("pages:document-detail", "pages:revision-history", "pages:thread-list"):
        assert client.get(reverse(name, args=["test-bot"])).status_code == 200
    assert client.get(reverse("pages:revision-detail", args=["test-bot", 1])).status_code == 200


def test_anonymous_is_sent_to_login_for_private_documents_and_writes(client, test_bot, private_bot):
    for url in (
        reverse("pages:document-detail", args=["secret-bot"]),
        reverse("pages:revision-edit", args=["test-bot"]),
    ):
        response = client.get(url)
        assert response.status_code == 302
        assert response["Location"].startswith(reverse("login")) and "next=" in response["Location"]
    assert edit_post(client, "test-bot").status_code == 302
    assert Revision.objects.filter(document=test_bot).count() == 1


def test_signed_in_stranger_gets_a_friendly_403(client, stranger, test_bot, private_bot):
    client.force_login(stranger)
    response = client.get(reverse("pages:document-detail", args=["secret-bot"]))
    assert response.status_code == 403
    assert b"mallory" in response.content and b"owner" in response.content
    assert edit_post(client, "test-bot").status_code == 403
    assert client.post(reverse("pages:revision-revert", args=["test-bot", 1])).status_code == 403
    assert client.get(reverse("pages:document-roles", args=["test-bot"])).status_code == 403
    assert Revision.objects.filter(document=test_bot).count() == 1


def test_private_documents_are_not_listed_to_strangers(client, stranger, owner, private_bot):
    client.force_login(stranger)
    assert b"Secret bot" not in client.get(reverse("pages:document-list")).content
    client.force_login(owner)
    assert b"Secret bot" in client.get(reverse("pages:document-list")).content


def test_viewer_reads_a_private_document_but_cannot_edit(client, owner, stranger, private_bot):
    services.role_grant(document=private_bot, user=stranger, role="viewer", granted_by=owner)
    client.force_login(stranger)
    page = client.get(reverse("pages:document-detail", args=["secret-bot"]))
    assert page.status_code == 200
    assert b"Edit in the browser" not in page.content
    assert edit_post(client, "secret-bot").status_code == 403


def test_owner_grants_and_revokes_the_editor_role(client, owner, editor, test_bot):
    client.force_login(owner)
    response = client.post(reverse("pages:document-roles", args=["test-bot"]), {"username": "grace", "role": "editor"})
    assert response.status_code == 302
    roles_page = client.get(reverse("pages:document-roles", args=["test-bot"])).content.decode()
    assert "grace" in roles_page and "editor" in roles_page

    client.force_login(editor)
    assert edit_post(client, "test-bot").status_code == 302
    assert (
        client.get(reverse("pages:document-roles", args=["test-bot"])).status_code == 403
    )  # editors do not manage roles

    client.force_login(owner)
    client.post(reverse("pages:document-role-revoke", args=["test-bot"]), {"user_id": editor.pk})
    client.force_login(editor)
    assert edit_post(client, "test-bot", base=2).status_code == 403
    assert Revision.objects.filter(document=test_bot).count() == 2


def test_granting_to_an_unknown_account_names_it(client, owner, test_bot):
    client.force_login(owner)
    response = client.post(reverse("pages:document-roles", args=["test-bot"]), {"username": "nobody", "role": "editor"})
    assert response.status_code == 400
    assert b"no account named" in response.content


def test_unknown_document_is_a_friendly_404(client, db):
    response = client.get(reverse("pages:document-detail", args=["no-such-robot"]))
    assert response.status_code == 404
    assert b"no-such-robot" in response.content and b"search the knowledge base" in response.content


def test_owner_cannot_be_granted_a_lesser_role(client, owner, test_bot):
    client.force_login(owner)
    response = client.post(reverse("pages:document-roles", args=["test-bot"]), {"username": "ada", "role": "viewer"})
    assert response.status_code == 400
    assert b"owns this document" in response.content


def test_editor_renames_but_only_the_owner_changes_visibility(client, owner, editor, test_bot):
    services.role_grant(document=test_bot, user=editor, role="editor", granted_by=owner)
    url = reverse("pages:document-settings", args=["test-bot"])
    client.force_login(editor)
    response = client.post(url, {"title": "Test bot (SRDL)", "kind": "robot", "description": "A small robot."})
    assert response.status_code == 302
    test_bot.refresh_from_db()
    assert (test_bot.title, test_bot.description, test_bot.is_public) == ("Test bot (SRDL)", "A small robot.", True)

    client.force_login(owner)
    client.post(url, {"title": "Test bot (SRDL)", "kind": "robot", "description": ""})  # public unticked
    test_bot.refresh_from_db()
    assert test_bot.is_public is False
    client.logout()
    assert client.get(reverse("pages:document-detail", args=["test-bot"])).status_code == 302


def test_unknown_revision_and_discussion_are_404(client, test_bot):
    assert client.get(reverse("pages:revision-detail", args=["test-bot", 7])).status_code == 404
    assert client.get(reverse("pages:thread-detail", args=["test-bot", 999])).status_code == 404
    assert client.get(reverse("pages:revision-download", args=["test-bot", 7])).status_code == 404


def test_expired_form_explains_itself(db, owner, test_bot):
    from django.test import Client

    client = Client(enforce_csrf_checks=True)
    client.force_login(owner)
    response = edit_post(client, "test-bot")
    assert response.status_code == 403
    assert b"This form has expired" in response.content and b"Nothing was saved" in response.content
    assert Revision.objects.filter(document=test_bot).count() == 1


def test_server_error_page_renders_without_a_request_context(rf):
    from django.views.defaults import server_error

    response = server_error(rf.get("/"))
    assert response.status_code == 500
    assert b"Something broke on our side" in response.content


def test_oversized_post_gets_the_friendly_400(client, owner, test_bot, settings):
    settings.DATA_UPLOAD_MAX_MEMORY_SIZE = 2048
    client.force_login(owner)
    response = edit_post(client, "test-bot", source=TEST_BOT_TTL * 10)
    assert response.status_code == 400
    assert b"too large" in response.content and b"KB_MAX_UPLOAD_BYTES" in response.content
    assert Revision.objects.filter(document=test_bot).count() == 1
