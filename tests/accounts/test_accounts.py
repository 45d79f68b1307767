"""Accounts: sign-up (open / approval / closed), staff approval, profile, watches and "changes since",
recent changes pages and Atom feeds, ownership transfer and archiving (nothing deleted)."""

from __future__ import annotations

import pytest
from django.contrib.auth import get_user_model
from django.core.exceptions import PermissionDenied
from django.urls import reverse

from roboearth_web.accounts import selectors, services
from roboearth_web.accounts.models import Watch
from roboearth_web.knowledge import selectors as knowledge_selectors
from roboearth_web.knowledge import services as knowledge_services
from roboearth_web.knowledge.exceptions import InvalidInputError
from roboearth_web.knowledge.models import Document, DocumentRole, Revision
from roboearth_web.planning import selectors as planning_selectors
from tests.factories import ROBOT_TTL, UserFactory, make_document

pytestmark = pytest.mark.django_db

PASSWORD = "a-long-unusual-passphrase-42"
ARM_TTL = ROBOT_TTL.replace("move_base", "move_arm")


def _edit(document, author, source, message="edit"):
    document.refresh_from_db()
    return knowledge_services.revision_create(
        document=document,
        author=author,
        source=source,
        message=message,
        base_revision_number=document.current_revision.number,
    )


def _logs_in(client, username: str, password: str = PASSWORD) -> bool:
    """Through the real login page (axes needs the request): a redirect is a successful login."""
    response = client.post(reverse("login"), {"username": username, "password": password})
    return response.status_code == 302


def _signup(client, **fields):
    data = {"username": "grace", "email": "grace@example.org", "password": PASSWORD, "password_again": PASSWORD}
    data.update(fields)
    return client.post(reverse("accounts:signup"), data)


# --- sign-up -------------------------------------------------------------------------------------


def test_open_signup_makes_an_active_account_that_can_log_in(client, settings):
    settings.KB_SIGNUP = "open"
    response = _signup(client)
    assert response.status_code == 200 and b'id="signup-done"' in response.content
    user = get_user_model().objects.get(username="grace")
    assert user.is_active and user.email == "grace@example.org" and user.check_password(PASSWORD)
    assert _logs_in(client, "grace")


@pytest.mark.parametrize(
    ("fields", "field", "message"),
    [
        ({"username": ""}, "username", "choose a user name"),
        ({"username": "has space"}, "username", "Enter a valid username"),
        ({"password_again": "something else"}, "password", "the two passwords differ"),
        ({"password": "123", "password_again": "123"}, "password", "too short"),
        ({"email": "not-an-address"}, "email", "e-mail address"),
    ],
)
def test_bad_signup_input_gets_a_message_and_keeps_what_was_typed(client, fields, field, message):
    response = _signup(client, **fields)
    assert response.status_code == 400
    page = response.content.decode()
    assert message in page and 'aria-invalid="true"' in page
    if fields.get("username", "grace"):
        assert f'value="{fields.get("username", "grace")}"' in page
    assert f'value="{fields.get("email", "grace@example.org")}"' in page
    assert PASSWORD not in page  # passwords are never sent back
    assert not get_user_model().objects.filter(email__startswith="grace").exists()


def test_a_taken_user_name_is_refused_whatever_its_case(client):
    UserFactory(username="Grace")
    response = _signup(client)
    assert response.status_code == 400 and "is taken" in response.content.decode()
    assert get_user_model().objects.filter(username__iexact="grace").count() == 1


def test_approval_signup_waits_for_staff_then_logs_in(client, settings):
    settings.KB_SIGNUP = "approval"
    assert _signup(client).status_code == 200
    user = get_user_model().objects.get(username="grace")
    assert not user.is_active and not _logs_in(client, "grace")
    assert list(selectors.pending_signups()) == [user]
    # not staff: refused
    other = UserFactory()
    client.force_login(other)
    assert client.get(reverse("accounts:pending")).status_code == 403
    with pytest.raises(PermissionDenied):
        services.signup_approve(user=user, by=other)
    staff = UserFactory(is_staff=True)
    client.force_login(staff)
    page = client.get(reverse("accounts:pending"))
    assert page.status_code == 200 and "grace" in page.content.decode()
    response = client.post(reverse("accounts:pending"), {"approve": user.pk}, follow=True)
    assert "grace may now log in" in response.content.decode()
    user.refresh_from_db()
    assert user.is_active and not selectors.pending_signups().exists()
    client.logout()
    assert _logs_in(client, "grace")


def test_closed_signup_refuses_and_hides_the_nav_link(client, settings):
    settings.KB_SIGNUP = "closed"
    assert _signup(client).status_code == 403
    assert not get_user_model().objects.filter(username="grace").exists()
    with pytest.raises(PermissionDenied):
        services.signup(username="grace", email="", password=PASSWORD, password_again=PASSWORD)
    assert reverse("accounts:signup").encode() not in client.get("/").content
    settings.KB_SIGNUP = "open"
    assert reverse("accounts:signup").encode() in client.get("/").content


# --- watches and changes since --------------------------------------------------------------------


def test_watching_lists_the_changes_since_last_seen(client):
    owner, reader = UserFactory(), UserFactory()
    document = make_document(owner=owner)
    client.force_login(reader)
    client.post(reverse("accounts:watch", args=[document.slug]), {"action": "watch"})
    watch = Watch.objects.get(user=reader, document=document)
    assert watch.seen_number == 1
    [item] = selectors.watched_changes(user=reader)
    assert item.changes == []
    second = _edit(document, owner, ARM_TTL, "arm instead of base")
    third = _edit(document, owner, ROBOT_TTL, "base again")
    [item] = selectors.watched_changes(user=reader)
    assert [r.number for r in item.changes] == [third.number, second.number] == [3, 2]
    page = client.get(reverse("accounts:watching")).content.decode()
    assert "2 changes since revision 1" in page and "arm instead of base" in page
    client.post(reverse("accounts:watching"), {"seen": document.slug})
    [item] = selectors.watched_changes(user=reader)
    assert item.changes == [] and item.watch.seen_number == 3
    assert "Nothing new" in client.get(reverse("accounts:watching")).content.decode()
    client.post(reverse("accounts:watch", args=[document.slug]), {"action": "unwatch"})
    assert selectors.watched_changes(user=reader) == []


def test_a_private_document_can_not_be_watched_by_strangers(client):
    document = make_document(is_public=False)
    stranger = UserFactory()
    client.force_login(stranger)
    assert client.post(reverse("accounts:watch", args=[document.slug])).status_code == 404
    with pytest.raises(PermissionDenied):
        services.watch_add(user=stranger, document=document)
    assert not Watch.objects.exists()
    assert client.get(reverse("accounts:document-changes", args=[document.slug])).status_code == 404
    assert client.get(reverse("accounts:document-changes-feed", args=[document.slug])).status_code == 404


def test_watch_redirects_only_to_this_site(client):
    document = make_document()
    client.force_login(UserFactory())
    response = client.post(reverse("accounts:watch", args=[document.slug]), {"next": "https://evil.example/"})
    assert response.status_code == 302 and response["Location"] == reverse("accounts:document-changes", args=["tiago"])


# --- recent changes and feeds ---------------------------------------------------------------------


def test_recent_changes_show_only_readable_documents_and_the_feeds_are_atom(client):
    owner = UserFactory()
    public = make_document(owner=owner, slug="public-robot", title="Public robot")
    _edit(public, owner, ARM_TTL, "public arm")
    make_document(owner=owner, slug="secret-robot", title="Secret robot", is_public=False)
    page = client.get(reverse("accounts:changes")).content.decode()
    assert "Public robot" in page and "public arm" in page and "Secret robot" not in page
    feed = client.get(reverse("accounts:changes-feed"))
    assert feed["Content-Type"].startswith("application/atom+xml")
    body = feed.content.decode()
    assert body.count("<entry>") == 2 and "Secret robot" not in body and "public arm" in body
    assert reverse("pages:revision-detail", args=["public-robot", 2]) in body
    client.force_login(owner)
    assert "Secret robot" in client.get(reverse("accounts:changes")).content.decode()
    one = client.get(reverse("accounts:document-changes-feed", args=["public-robot"])).content.decode()
    assert one.count("<entry>") == 2 and "RoboEarth KB: changes of Public robot" in one
    doc_page = client.get(reverse("accounts:document-changes", args=["public-robot"])).content.decode()
    assert "Watch this document" in doc_page and "Transfer or archive" in doc_page


# --- profile --------------------------------------------------------------------------------------


def test_profile_lists_documents_tokens_and_watches(client):
    from roboearth_web.api import services as api_services

    user = UserFactory()
    mine = make_document(owner=user, slug="mine", title="My robot")
    shared = make_document(slug="theirs", title="Their robot")
    DocumentRole.objects.create(document=shared, user=user, role="editor")
    api_services.robot_token_create(user=user, name="cob3-4 in the lab", expires_in_days=None)
    services.watch_add(user=user, document=shared)
    client.force_login(user)
    page = client.get(reverse("accounts:profile")).content.decode()
    assert "My robot" in page and "Their robot" in page and "cob3-4 in the lab" in page
    assert reverse("token-list") in page and reverse("accounts:document-manage", args=[mine.slug]) in page
    assert "0 changes since you looked" in page
    assert client.get(reverse("accounts:profile")).get("Cache-Control") == "no-store"
    client.logout()
    assert client.get(reverse("accounts:profile")).status_code == 302


# --- transfer and archive -------------------------------------------------------------------------


def test_owner_transfers_and_stays_an_editor(client):
    owner, heir = UserFactory(), UserFactory(username="heir")
    document = make_document(owner=owner)
    client.force_login(owner)
    url = reverse("accounts:document-manage", args=[document.slug])
    response = client.post(url, {"action": "transfer", "new_owner": "nobody-called-so"})
    assert response.status_code == 400
    page = response.content.decode()
    assert "no user is called" in page and 'value="nobody-called-so"' in page
    response = client.post(url, {"action": "transfer", "new_owner": "heir"})
    assert response.status_code == 302
    document.refresh_from_db()
    assert document.owner == heir
    assert DocumentRole.objects.get(document=document, user=owner).role == "editor"
    # the former owner may no longer manage it
    assert client.get(url).status_code == 403
    with pytest.raises(PermissionDenied):
        knowledge_services.document_transfer(document=document, new_owner=owner, by=owner)
    with pytest.raises(InvalidInputError):
        knowledge_services.document_transfer(document=document, new_owner=heir, by=heir)


def test_archived_documents_are_hidden_but_kept_and_readable(client):
    owner = UserFactory()
    document = make_document(owner=owner)
    _edit(document, owner, ARM_TTL)
    assert any("tiago" in r for r in planning_selectors.plan_form_choices(user=owner)["robot_choices"])
    client.force_login(UserFactory())
    assert (
        client.post(reverse("accounts:document-manage", args=[document.slug]), {"action": "archive"}).status_code == 403
    )
    client.force_login(owner)
    listed = f'href="{document.get_absolute_url()}"'
    assert listed in client.get(reverse("pages:document-list")).content.decode()
    client.post(reverse("accounts:document-manage", args=[document.slug]), {"action": "archive"})
    document.refresh_from_db()
    assert document.archived_at is not None
    assert Revision.objects.filter(document=document).count() == 2  # nothing deleted
    assert not knowledge_selectors.document_list(user=owner).filter(pk=document.pk).exists()
    assert knowledge_selectors.document_list(user=owner, include_archived=True).filter(pk=document.pk).exists()
    assert listed not in client.get(reverse("pages:document-list")).content.decode()
    assert not any("tiago" in r for r in planning_selectors.plan_form_choices(user=owner)["robot_choices"])
    assert all(r.document_id != document.pk for r in selectors.recent_changes(user=owner))
    # still readable by URL, with its history
    assert client.get(document.get_absolute_url()).status_code == 200
    assert client.get(reverse("pages:revision-detail", args=[document.slug, 1])).status_code == 200
    assert len(selectors.recent_changes(user=owner, document=document)) == 2
    assert "(archived)" in client.get(reverse("accounts:profile")).content.decode()
    client.post(reverse("accounts:document-manage", args=[document.slug]), {"action": "unarchive"})
    assert Document.objects.get(pk=document.pk).archived_at is None
    assert knowledge_selectors.document_list(user=owner).filter(pk=document.pk).exists()
