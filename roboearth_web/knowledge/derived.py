"""What the site derives from stored revisions, computed once and kept in Django's cache.

A revision is immutable, so anything computed from it alone (its summary, its source in another RDF
format, the rendered parts of its page) is keyed by what it depends on and never goes stale: the
document's slug (relative IRIs resolve against it), the revision's format and sha256, and the name of
what was derived. The cache is Django's ``default`` cache (local memory per process unless
``DJANGO_CACHE_URL`` names a shared one); entries live ``KB_DERIVED_CACHE_SECONDS`` (default one day)
and the cache's own size bound evicts the least used first.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Iterable
from typing import TypeVar

from django.conf import settings
from django.core.cache import cache

T = TypeVar("T")

DEFAULT_TIMEOUT = 24 * 3600
_MISSING = object()


def revision_key(revision, *, slug: str | None = None) -> str:
    """What a value derived from ``revision`` alone depends on (pass ``slug`` to save a query)."""
    return f"{slug or revision.document.slug}:{revision.format}:{revision.sha256}"


def revisions_key(revisions: Iterable) -> str:
    """What a value derived from several revisions together depends on, in their given order."""
    return "|".join(f"{r.document_id}:{r.format}:{r.sha256}" for r in revisions)


def cached(what: str, key: str, compute: Callable[[], T]) -> T:
    """``compute()`` once per ``(what, key)``; later calls return the stored value."""
    full_key = "kb-derived:" + hashlib.sha256(f"{what}\n{key}".encode()).hexdigest()
    value = cache.get(full_key, _MISSING)
    if value is _MISSING:
        value = compute()
        cache.set(full_key, value, getattr(settings, "KB_DERIVED_CACHE_SECONDS", DEFAULT_TIMEOUT))
    return value
