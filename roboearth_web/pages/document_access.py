"""Loading the document a page is about and applying the knowledge base's permission checks.

``document_page(needs=...)`` wraps a view: it resolves ``<slug>`` to a Document (404 when unknown),
asks ``check_can_view/edit/admin`` (the knowledge base's rules, not ours), and turns a refusal into a
login redirect for anonymous visitors or a 403 page for signed-in users without the role. The view
then receives the document instead of the slug.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Literal

from django.contrib.auth.views import redirect_to_login
from django.core.exceptions import ObjectDoesNotExist
from django.core.exceptions import PermissionDenied as DjangoPermissionDenied
from django.http import Http404

from roboearth_web.knowledge import selectors, services
from roboearth_web.knowledge.exceptions import RevisionNotFoundError

Need = Literal["view", "edit", "admin"]

_CHECKS: dict[str, Callable] = {
    "view": services.check_can_view,
    "edit": services.check_can_edit,
    "admin": services.check_can_admin,
}
_REFUSALS = (DjangoPermissionDenied,)  # what the knowledge base's checks raise


def document_or_404(slug: str):
    try:
        return selectors.document_get(slug=slug)
    except ObjectDoesNotExist as error:
        raise Http404(f"There is no document with the identifier {slug!r}.") from error


def document_page(*, needs: Need = "view"):
    check = _CHECKS[needs]

    def decorate(view):
        @functools.wraps(view)
        def wrapper(request, slug: str, *args, **kwargs):
            document = document_or_404(slug)
            try:
                check(request.user, document)
            except _REFUSALS as refusal:
                if not request.user.is_authenticated:
                    return redirect_to_login(request.get_full_path())
                raise DjangoPermissionDenied(str(refusal) or _refusal_text(needs, document)) from refusal
            return view(request, document, *args, **kwargs)

        return wrapper

    return decorate


def _refusal_text(needs: Need, document) -> str:
    action = {"view": "read", "edit": "change", "admin": "manage the roles of"}[needs]
    return f"You may not {action} the document {document.slug!r}."


def user_may(needs: Need, user, document) -> bool:
    """For showing or hiding buttons; the views themselves still go through ``document_page``."""
    try:
        _CHECKS[needs](user, document)
    except _REFUSALS:
        return False
    return True


def revision_or_404(document, number: int):
    try:
        return selectors.revision_get(document=document, number=number)
    except RevisionNotFoundError as error:
        raise Http404(f"The document {document.slug!r} has no revision {number}.") from error
