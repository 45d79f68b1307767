"""Whole pages kept for anonymous visitors: every visitor without a session, cookie or credentials sees
the same page, so it is rendered once per state of the knowledge base and served from Django's cache.

The key names what the page depends on (the document's current revision and the knowledge base's stamp,
which changes with any document), and entries also expire after ``KB_ANONYMOUS_PAGE_SECONDS`` (default
300) so that what no stamp covers (a renamed user) is never shown stale for long. Signed-in users,
requests with cookies (a session, pending messages, a CSRF token) and requests with a query string are
always rendered.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable

from django.conf import settings
from django.core.cache import cache
from django.http import HttpRequest, HttpResponse

from roboearth_web.knowledge import selectors

DEFAULT_SECONDS = 300


def _shared_view(request: HttpRequest) -> bool:
    return not (request.user.is_authenticated or request.COOKIES or request.GET or "HTTP_AUTHORIZATION" in request.META)


def anonymous_page(
    request: HttpRequest, what: str, depends_on: str, render: Callable[[], HttpResponse]
) -> HttpResponse:
    """``render()``'s response, kept for anonymous visitors by ``(what, depends_on, stamp)``."""
    if request.method != "GET" or not _shared_view(request):
        return render()
    raw = f"{what}\n{depends_on}\n{selectors.knowledge_base_stamp()}"
    key = "page-anonymous:" + hashlib.sha256(raw.encode()).hexdigest()
    kept = cache.get(key)
    if kept is not None:
        content, content_type = kept
        return HttpResponse(content, content_type=content_type)
    response = render()
    if response.status_code == 200 and not response.cookies and not response.streaming:
        seconds = getattr(settings, "KB_ANONYMOUS_PAGE_SECONDS", DEFAULT_SECONDS)
        cache.set(key, (response.content, response["Content-Type"]), seconds)
    return response
