"""The robot token page: a user names a token per robot or device, sees it once, lists and revokes
them (the same services as ``/api/tokens/``)."""

from __future__ import annotations

from django.contrib.auth.decorators import login_required
from django.http import HttpRequest, HttpResponse
from django.shortcuts import redirect, render
from django.views.decorators.http import require_http_methods

from roboearth_web.api import selectors, services


def _expiry_days(text: str) -> int | None:
    text = text.strip()
    if not text:
        return None
    if not text.isdigit():
        raise services.TokenInputError("expiry: a whole number of days, or empty for none", field="expires_in_days")
    return int(text)


@login_required
@require_http_methods(["GET", "POST"])
def token_list(request: HttpRequest) -> HttpResponse:
    context: dict = {"error": "", "new_token": None, "name": ""}
    status = 200
    if request.method == "POST":
        if "revoke" in request.POST:
            services.robot_token_revoke(user=request.user, token_key=request.POST.get("revoke", ""))
            return redirect("token-list")
        context["name"] = request.POST.get("name", "")
        try:
            instance, token = services.robot_token_create(
                user=request.user,
                name=request.POST.get("name", ""),
                expires_in_days=_expiry_days(request.POST.get("expires_in_days", "")),
            )
            context["new_token"] = {"name": instance.name, "token": token}
        except services.TokenInputError as exc:
            context["error"] = str(exc)
            status = 400
    context["tokens"] = selectors.robot_token_list(user=request.user)
    response = render(request, "pages/token_list.html", context, status=status)
    response["Cache-Control"] = "no-store"  # a new token is on this page once
    return response
