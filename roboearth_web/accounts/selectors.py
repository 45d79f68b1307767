"""Reads for accounts: recent changes (the site's and a document's), what changed in watched documents
since the user last looked, a user's profile, and sign-ups waiting for staff."""

from __future__ import annotations

from dataclasses import dataclass

from django.contrib.auth import get_user_model
from django.db.models import QuerySet

from roboearth_web.api import selectors as api_selectors
from roboearth_web.knowledge import selectors as knowledge_selectors
from roboearth_web.knowledge.models import Document, DocumentRole, Revision
from roboearth_web.knowledge.permissions import check_can_view

from .models import Watch

RECENT_LIMIT = 50
_REVISION_TEXT = ("source", "added_triples", "removed_triples")


def _revisions() -> QuerySet[Revision]:
    return Revision.objects.select_related("document", "author").defer(*_REVISION_TEXT)


def recent_changes(*, user, document: Document | None = None, limit: int = RECENT_LIMIT) -> list[Revision]:
    """The newest revisions ``user`` may read: of the whole site (archived documents left out), or of
    one document (archived or not: it is still readable by URL)."""
    if document is not None:
        check_can_view(user, document)
        revisions = _revisions().filter(document=document)
    else:
        visible = knowledge_selectors.document_list(user=user).order_by().values("pk")
        revisions = _revisions().filter(document__in=visible)
    return list(revisions.order_by("-created_at", "-id")[:limit])


@dataclass
class WatchedChanges:
    watch: Watch
    document: Document
    changes: list[Revision]  # newest first, after the revision last seen


def watched_changes(*, user, limit_per_document: int = RECENT_LIMIT) -> list[WatchedChanges]:
    """Per watched document the user may (still) read: the revisions since they last looked."""
    if not user.is_authenticated:
        return []
    watches = list(Watch.objects.filter(user=user).select_related("document", "document__owner"))
    readable = set(
        knowledge_selectors.document_list(user=user, include_archived=True).order_by().values_list("pk", flat=True)
    )
    result = []
    for watch in watches:
        if watch.document_id not in readable:
            continue
        changes = list(
            _revisions()
            .filter(document=watch.document, number__gt=watch.seen_number)
            .order_by("-number")[:limit_per_document]
        )
        result.append(WatchedChanges(watch=watch, document=watch.document, changes=changes))
    return result


def is_watching(*, user, document: Document) -> bool:
    return bool(user.is_authenticated and Watch.objects.filter(user=user, document=document).exists())


@dataclass
class Profile:
    owned: list[Document]  # archived ones too (they are only hidden from lists)
    shared: list[DocumentRole]
    tokens: list
    watches: list[WatchedChanges]


def profile(*, user) -> Profile:
    owned = list(
        Document.objects.filter(owner=user)
        .select_related("current_revision")
        .defer(*(f"current_revision__{f}" for f in _REVISION_TEXT))
        .order_by("archived_at", "title", "slug")
    )
    shared = list(DocumentRole.objects.filter(user=user).exclude(document__owner=user).select_related("document"))
    return Profile(
        owned=owned,
        shared=shared,
        tokens=list(api_selectors.robot_token_list(user=user)),
        watches=watched_changes(user=user),
    )


def pending_signups() -> QuerySet:
    """Accounts waiting for staff: inactive and never logged in."""
    return get_user_model().objects.filter(is_active=False, last_login__isnull=True).order_by("date_joined")
