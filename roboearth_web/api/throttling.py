"""Limits on guessing passwords and on write floods, each answered with 429 and ``Retry-After``.

- Logins (the login page, the admin, ``POST /api/auth/token/``) are watched by django-axes: after
  ``AXES_FAILURE_LIMIT`` wrong passwords for one username from one address that pair is locked out
  for ``AXES_COOLOFF_TIME``; :func:`lockout_response` is the answer (JSON under ``/api/``, a page
  elsewhere).
- The token endpoint is also rate limited per client address (``auth-token`` rate) and writes
  through the API per user (``writes`` rate), by DRF throttles; see ``REST_FRAMEWORK`` in settings.
"""

from __future__ import annotations

from django.conf import settings
from django.http import HttpRequest, HttpResponse, JsonResponse
from django.template.loader import render_to_string
from rest_framework.throttling import SimpleRateThrottle


def _cool_off_seconds() -> int:
    cool_off = getattr(settings, "AXES_COOLOFF_TIME", None)
    return int(cool_off.total_seconds()) if cool_off is not None else 24 * 3600


def lockout_response(request: HttpRequest, original_response=None, credentials=None) -> HttpResponse:
    """What a locked-out login gets (``AXES_LOCKOUT_CALLABLE``): 429, Retry-After, and when to retry."""
    seconds = _cool_off_seconds()
    minutes = max(1, round(seconds / 60))
    message = (
        f"too many failed logins for this account from your address; try again in {minutes} minute(s) "
        "or ask an administrator to unlock it"
    )
    if request.path.startswith("/api/"):
        response: HttpResponse = JsonResponse({"detail": message, "retry_after": seconds}, status=429)
    else:
        body = render_to_string("registration/locked_out.html", {"message": message}, request=request)
        response = HttpResponse(body, status=429)
    response["Retry-After"] = str(seconds)
    return response


class AuthTokenThrottle(SimpleRateThrottle):
    """Token requests per client address, whoever they claim to be (``auth-token`` rate)."""

    scope = "auth-token"

    def get_cache_key(self, request, view):
        return self.cache_format % {"scope": self.scope, "ident": self.get_ident(request)}


class WriteThrottle(SimpleRateThrottle):
    """Writes (POST, PUT, PATCH, DELETE) per user, or per address for anonymous ones (``writes`` rate)."""

    scope = "writes"

    def allow_request(self, request, view):
        if request.method in ("GET", "HEAD", "OPTIONS"):
            return True
        return super().allow_request(request, view)

    def get_cache_key(self, request, view):
        ident = request.user.pk if request.user and request.user.is_authenticated else self.get_ident(request)
        return self.cache_format % {"scope": self.scope, "ident": ident}
