"""A map's derived facts (shown on its page, ``pages/_map_derived.html``): save them into its overlay."""

from __future__ import annotations

from django.contrib import messages
from django.contrib.auth.decorators import login_required
from django.shortcuts import redirect
from django.urls import reverse
from django.views.decorators.http import require_POST

from roboearth_web.knowledge import exceptions, map_facts

from ..document_access import document_page


@login_required
@document_page(needs="view")
@require_POST
def map_facts_save(request, document):
    """One service call: who may change the overlay (or the map, before it has one) may save; a
    refusal (nothing to save, a map without geometry) is shown on the map's page."""
    try:
        revision = map_facts.map_facts_save(user=request.user, document=document)
    except exceptions.InvalidInputError as error:
        messages.error(request, str(error))
        return redirect(reverse("pages:document-detail", args=[document.slug]) + "#derived-facts")
    overlay = revision.document
    messages.success(
        request,
        f"The derived facts were saved as revision {revision.number} of {overlay.title}; correct them there.",
    )
    return redirect("pages:document-detail", slug=overlay.slug)
