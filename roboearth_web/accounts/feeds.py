"""Atom feeds of recent changes: the site's, and one document's (django.contrib.syndication)."""

from __future__ import annotations

from django.contrib.syndication.views import Feed
from django.core.exceptions import PermissionDenied
from django.http import Http404
from django.urls import reverse
from django.utils.feedgenerator import Atom1Feed

from roboearth_web.knowledge import selectors as knowledge_selectors
from roboearth_web.knowledge.models import Document

from . import selectors


def _title(revision) -> str:
    message = f": {revision.message}" if revision.message else ""
    return f"{revision.document.title} revision {revision.number}{message}"


class _ChangesFeed(Feed):
    feed_type = Atom1Feed

    def item_title(self, item):
        return _title(item)

    def item_description(self, item):
        who = item.author.get_username() if item.author else "someone"
        return f"{who}: +{item.added_count} / -{item.removed_count} triples ({item.triple_count} in all)"

    def item_link(self, item):
        return reverse("pages:revision-detail", args=[item.document.slug, item.number])

    def item_pubdate(self, item):
        return item.created_at

    def item_author_name(self, item):
        return item.author.get_username() if item.author else None


class SiteChangesFeed(_ChangesFeed):
    title = "RoboEarth KB: recent changes"
    description = "New revisions of the documents in the knowledge base"

    def get_object(self, request):
        self.request = request
        return None

    def link(self):
        return reverse("accounts:changes")

    def items(self):
        return selectors.recent_changes(user=self.request.user)


class DocumentChangesFeed(_ChangesFeed):
    def get_object(self, request, slug):
        try:
            document = knowledge_selectors.document_get(slug=slug)
        except Document.DoesNotExist as exc:
            raise Http404("no such document") from exc
        self.request = request
        try:
            self._items = selectors.recent_changes(user=request.user, document=document)
        except PermissionDenied as exc:
            raise Http404("no such document") from exc
        return document

    def title(self, obj):
        return f"RoboEarth KB: changes of {obj.title}"

    def description(self, obj):
        return f"New revisions of {obj.slug}"

    def link(self, obj):
        return reverse("accounts:document-changes", args=[obj.slug])

    def items(self, obj):
        return self._items
