"""The start page: what the site is, the knowledge it holds, what changed, and the paper's experiment."""

from __future__ import annotations

from django.http import HttpResponsePermanentRedirect
from django.shortcuts import render
from django.urls import reverse

from ..start_page import kind_counts, recent_changes


def start(request):
    if request.GET.get("q") or request.GET.get("kind") or request.GET.get("page"):
        # the document list used to live at the site's root: its searches keep working
        return HttpResponsePermanentRedirect(f"{reverse('pages:document-list')}?{request.GET.urlencode()}")
    return render(
        request,
        "pages/start.html",
        {"kinds": kind_counts(user=request.user), "changes": recent_changes(user=request.user)},
    )
