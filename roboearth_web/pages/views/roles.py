"""Per-document roles: the owner grants and revokes editor and viewer."""

from __future__ import annotations

from django.contrib import messages
from django.shortcuts import redirect, render
from django.views.decorators.http import require_http_methods, require_POST

from roboearth_web.knowledge import exceptions, selectors, services

from ..document_access import document_page
from ..forms import RoleGrantForm, RoleRevokeForm


@document_page(needs="admin")
@require_http_methods(["GET", "POST"])
def document_roles(request, document):
    form = RoleGrantForm(request.POST or None, document=document)
    status = 200
    if request.method == "POST":
        if form.is_valid():
            user, role = form.cleaned_data["user"], form.cleaned_data["role"]
            services.role_grant(document=document, user=user, role=role, granted_by=request.user)
            messages.success(request, f"{user.get_username()} is now {role} of {document.title}.")
            return redirect("pages:document-roles", slug=document.slug)
        status = 400
    return render(
        request,
        "pages/document_roles.html",
        {
            "document": document,
            "form": form,
            "roles": selectors.document_roles(document=document),
            "tab": "roles",
        },
        status=status,
    )


@document_page(needs="admin")
@require_POST
def document_role_revoke(request, document):
    form = RoleRevokeForm(request.POST)
    if form.is_valid():
        user = form.cleaned_data["user"]
        try:
            services.role_revoke(document=document, user=user, revoked_by=request.user)
        except exceptions.InvalidInputError as error:  # the owner's role cannot be revoked
            messages.error(request, str(error))
        else:
            messages.success(request, f"{user.get_username()} no longer has a role on {document.title}.")
    else:
        messages.error(request, " ".join(form.errors.get("user_id", ["Choose whose role to revoke."])))
    return redirect("pages:document-roles", slug=document.slug)
