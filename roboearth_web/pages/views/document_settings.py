"""A document's title, kind, description and visibility (its content changes only by revisions)."""

from __future__ import annotations

from django.contrib import messages
from django.shortcuts import redirect, render
from django.views.decorators.http import require_http_methods

from roboearth_web.knowledge import exceptions, services

from ..document_access import document_page, user_may
from ..forms import DocumentSettingsForm


@document_page(needs="edit")
@require_http_methods(["GET", "POST"])
def document_settings(request, document):
    may_change_visibility = user_may("admin", request.user, document)
    initial = {
        "title": document.title,
        "kind": document.kind,
        "description": document.description,
        "is_public": document.is_public,
    }
    form = DocumentSettingsForm(request.POST or None, initial=initial, may_change_visibility=may_change_visibility)
    status = 200
    if request.method == "POST":
        if form.is_valid():
            data = form.cleaned_data
            try:
                services.document_update(
                    document=document,
                    user=request.user,
                    title=data["title"],
                    kind=data["kind"],
                    description=data["description"],
                    is_public=data["is_public"] if may_change_visibility else None,
                )
            except exceptions.InvalidInputError as error:
                form.add_error(error.field if error.field in form.fields else None, str(error))
            else:
                messages.success(request, "Saved the document's settings.")
                return redirect("pages:document-detail", slug=document.slug)
        status = 400
    return render(
        request, "pages/document_settings.html", {"document": document, "form": form, "tab": "settings"}, status=status
    )
