"""Who may do what with a document.

Anonymous people read public documents; viewers also read private ones; editors and owners
write; owners (and the document's ``owner``) manage roles. Superusers may do everything, because
the admin site must be able to repair anything.
"""

from __future__ import annotations

from django.core.exceptions import PermissionDenied

from .models import Document, DocumentRole

_WRITE_ROLES = ("owner", "editor")


def role_of(user, document: Document) -> str | None:
    """The user's role on the document: "owner", "editor", "viewer" or None."""
    if user is None or not user.is_authenticated:
        return None
    if document.owner_id == user.pk:
        return "owner"
    cache = getattr(document, "_role_cache", None)
    if cache is None:
        cache = document._role_cache = {}
    if user.pk not in cache:
        cache[user.pk] = (
            DocumentRole.objects.filter(document=document, user=user).values_list("role", flat=True).first()
        )
    return cache[user.pk]


def can_view(user, document: Document) -> bool:
    if document.is_public:
        return True
    return bool(user is not None and user.is_authenticated and (user.is_superuser or role_of(user, document)))


def can_edit(user, document: Document) -> bool:
    if user is None or not user.is_authenticated:
        return False
    return user.is_superuser or role_of(user, document) in _WRITE_ROLES


def can_admin(user, document: Document) -> bool:
    if user is None or not user.is_authenticated:
        return False
    return user.is_superuser or role_of(user, document) == "owner"


def check_can_view(user, document: Document) -> None:
    if not can_view(user, document):
        raise PermissionDenied(f"document {document.slug!r} is private; ask its owner for a viewer role")


def check_can_edit(user, document: Document) -> None:
    if not can_edit(user, document):
        if user is None or not user.is_authenticated:
            raise PermissionDenied("log in to change documents")
        raise PermissionDenied(f"you may not change {document.slug!r}; ask its owner for an editor role")


def check_can_admin(user, document: Document) -> None:
    if not can_admin(user, document):
        raise PermissionDenied(f"only owners of {document.slug!r} may manage its roles")
