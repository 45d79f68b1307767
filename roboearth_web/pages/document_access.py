"""Loading what a page is about and applying the read rules of ``roboearth_web.knowledge.permissions``:
one decorator, ``access(subject, needs=...)``, for the document pages, the planning pages (plan runs,
simulations) and the job pages.

The decorator resolves the URL's identifier (``<slug>`` or ``<pk>``) with the subject's loader, asks
the subject's check for ``needs`` and calls the view with the object instead of the identifier.

- A document the visitor may not read (they named it by its slug): anonymous visitors go to the login
  page, signed-in users get a 403 page that says which role they miss.
- What is made from documents (a plan run, a simulation, a job): an unknown id and one the visitor may
  not see are the same 404, whose text names nothing private; whether it exists is not told.

``document_page(needs=...)`` is ``access(DOCUMENT, needs=...)``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from django.contrib.auth.views import redirect_to_login
from django.core.exceptions import ObjectDoesNotExist
from django.core.exceptions import PermissionDenied as DjangoPermissionDenied
from django.http import Http404

from roboearth_web.knowledge import selectors, services
from roboearth_web.knowledge.exceptions import RevisionNotFoundError

Need = Literal["view", "edit", "admin"]
Check = Callable[[Any, Any], None]  # (user, object) -> None, or PermissionDenied
_REFUSALS = (DjangoPermissionDenied,)  # what the knowledge base's checks raise


@dataclass(frozen=True)
class Subject:
    """What a page is about: how its URL names it, how to load it, the check per need, and whether a
    refusal may say that it exists (a document named by its slug) or must look like "not found"."""

    what: str  # "document", "plan run", ...: for the 404 text
    kwarg: str  # the URL keyword that names it
    load: Callable[[Any], Any]  # raises ObjectDoesNotExist when there is none
    checks: Mapping[str, Check]
    hide_refusals: bool = True

    def not_found(self, key, request) -> Http404:
        hint = "" if request.user.is_authenticated else " (log in if you have access to the knowledge it was made from)"
        return Http404(f"There is no {self.what} {key} that you may see{hint}.")


def document_or_404(slug: str):
    try:
        return selectors.document_get(slug=slug)
    except ObjectDoesNotExist as error:
        raise Http404(f"There is no document with the identifier {slug!r}.") from error


def _document(slug: str):
    return selectors.document_get(slug=slug)


DOCUMENT = Subject(
    what="document",
    kwarg="slug",
    load=_document,
    checks={"view": services.check_can_view, "edit": services.check_can_edit, "admin": services.check_can_admin},
    hide_refusals=False,
)


def access(subject: Subject, *, needs: Need = "view"):
    check = subject.checks[needs]

    def decorate(view):
        @functools.wraps(view)
        def wrapper(request, *args: Any, **kwargs: Any):
            if subject.kwarg in kwargs:
                key = kwargs.pop(subject.kwarg)
            else:
                key, *args = args
            try:
                obj = subject.load(key)
            except ObjectDoesNotExist as error:
                if subject.hide_refusals:
                    raise subject.not_found(key, request) from None
                raise Http404(f"There is no {subject.what} with the identifier {key!r}.") from error
            try:
                check(request.user, obj)
            except _REFUSALS as refusal:
                if subject.hide_refusals:
                    raise subject.not_found(key, request) from None
                if not request.user.is_authenticated:
                    return redirect_to_login(request.get_full_path())
                raise DjangoPermissionDenied(str(refusal) or _refusal_text(needs, obj)) from refusal
            return view(request, obj, *args, **kwargs)

        return wrapper

    return decorate


def document_page(*, needs: Need = "view"):
    return access(DOCUMENT, needs=needs)


def _refusal_text(needs: Need, document) -> str:
    action = {"view": "read", "edit": "change", "admin": "manage the roles of"}[needs]
    return f"You may not {action} the document {document.slug!r}."


def user_may(needs: Need, user, document) -> bool:
    """For showing or hiding buttons; the views themselves still go through ``document_page``."""
    try:
        DOCUMENT.checks[needs](user, document)
    except _REFUSALS:
        return False
    return True


def revision_or_404(document, number: int):
    try:
        return selectors.revision_get(document=document, number=number)
    except RevisionNotFoundError as error:
        raise Http404(f"The document {document.slug!r} has no revision {number}.") from error
