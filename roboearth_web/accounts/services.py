"""Accounts: sign-up (open, approved by staff, or closed: ``settings.KB_SIGNUP``), staff approval,
watching documents and marking them seen. Every write about accounts lives here."""

from __future__ import annotations

from django.conf import settings
from django.contrib.auth import get_user_model, password_validation
from django.core.exceptions import PermissionDenied, ValidationError
from django.db import IntegrityError, transaction
from django.utils import timezone

from roboearth_web.knowledge.exceptions import InvalidInputError
from roboearth_web.knowledge.models import Document
from roboearth_web.knowledge.permissions import check_can_view

from .models import Watch

SIGNUP_MODES = ("open", "approval", "closed")


def signup_mode() -> str:
    mode = getattr(settings, "KB_SIGNUP", "open")
    if mode not in SIGNUP_MODES:
        raise ValueError(f"KB_SIGNUP is {mode!r}; use one of: {', '.join(SIGNUP_MODES)}")
    return mode


@transaction.atomic
def signup(*, username: str, email: str, password: str, password_again: str):
    """A new account: active at once when sign-up is open, inactive until staff approve it under
    "approval". Raises InvalidInputError (with the field to fix) on bad input, PermissionDenied when
    sign-up is closed."""
    mode = signup_mode()
    if mode == "closed":
        raise PermissionDenied("sign-up is closed here; ask the site's staff for an account")
    user_model = get_user_model()
    username = (username or "").strip()
    email = (email or "").strip()
    if not username:
        raise InvalidInputError("choose a user name", field="username")
    try:
        user_model.username_validator(username)
    except ValidationError as exc:
        raise InvalidInputError(" ".join(exc.messages), field="username") from exc
    if len(username) > 150:
        raise InvalidInputError("a user name has at most 150 characters", field="username")
    if user_model.objects.filter(username__iexact=username).exists():
        raise InvalidInputError(f"the user name {username!r} is taken; choose another", field="username")
    if email and ("@" not in email or len(email) > 254):
        raise InvalidInputError("that does not look like an e-mail address (or leave it empty)", field="email")
    if password != password_again:
        raise InvalidInputError("the two passwords differ; type the same password twice", field="password")
    candidate = user_model(username=username, email=email)
    try:
        password_validation.validate_password(password, candidate)
    except ValidationError as exc:
        raise InvalidInputError(" ".join(exc.messages), field="password") from exc
    candidate.set_password(password)
    candidate.is_active = mode == "open"
    try:
        candidate.save()
    except IntegrityError as exc:  # two sign-ups with one name at once
        raise InvalidInputError(f"the user name {username!r} is taken; choose another", field="username") from exc
    return candidate


def signup_approve(*, user, by) -> None:
    """Staff let a waiting account in."""
    if not (by.is_authenticated and (by.is_staff or by.is_superuser)):
        raise PermissionDenied("only staff approve accounts")
    if user.last_login is not None:
        raise InvalidInputError(f"{user} is not a waiting sign-up (it was deactivated); use the admin", field="user")
    get_user_model().objects.filter(pk=user.pk).update(is_active=True)
    user.is_active = True


def watch_add(*, user, document: Document) -> Watch:
    """Watch a document from its current revision on."""
    if not user.is_authenticated:
        raise PermissionDenied("log in to watch documents")
    check_can_view(user, document)
    number = document.current_revision.number if document.current_revision_id else 0
    watch, _ = Watch.objects.get_or_create(user=user, document=document, defaults={"seen_number": number})
    return watch


def watch_remove(*, user, document: Document) -> None:
    Watch.objects.filter(user=user, document=document).delete()


def watch_mark_seen(*, user, document: Document) -> Watch | None:
    """The user has looked at the document as it is now: no changes since."""
    watch = Watch.objects.filter(user=user, document=document).first()
    if watch is None:
        return None
    number = Document.objects.filter(pk=document.pk).values_list("current_revision__number", flat=True).first()
    watch.seen_number = number or 0
    watch.seen_at = timezone.now()
    watch.save(update_fields=["seen_number", "seen_at"])
    return watch
