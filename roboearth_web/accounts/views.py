"""Account pages: sign-up, staff approval, profile, watched documents, recent changes, and an owner's
transfer / archive page. Thin: the work is in services.py and selectors.py."""

from __future__ import annotations

from django.contrib import messages
from django.contrib.auth import get_user_model
from django.contrib.auth.decorators import login_required
from django.core.exceptions import PermissionDenied
from django.http import Http404, HttpRequest, HttpResponse
from django.shortcuts import redirect, render
from django.utils.http import url_has_allowed_host_and_scheme
from django.views.decorators.http import require_http_methods, require_POST

from roboearth_web.knowledge import selectors as knowledge_selectors
from roboearth_web.knowledge import services as knowledge_services
from roboearth_web.knowledge.exceptions import InvalidInputError
from roboearth_web.knowledge.models import Document
from roboearth_web.knowledge.permissions import can_admin, can_view

from . import selectors, services


def _readable_document(request: HttpRequest, slug: str) -> Document:
    """The document, or 404 (also when private to others: whether it exists is not told)."""
    try:
        document = knowledge_selectors.document_get(slug=slug)
    except Document.DoesNotExist as exc:
        raise Http404("no such document") from exc
    if not can_view(request.user, document):
        raise Http404("no such document")
    return document


@require_http_methods(["GET", "POST"])
def signup(request: HttpRequest) -> HttpResponse:
    mode = services.signup_mode()
    context = {"mode": mode, "error": "", "field": "", "username": "", "email": "", "done": None}
    status = 200
    if request.method == "POST" and mode != "closed":
        context["username"] = request.POST.get("username", "")
        context["email"] = request.POST.get("email", "")
        try:
            user = services.signup(
                username=context["username"],
                email=context["email"],
                password=request.POST.get("password", ""),
                password_again=request.POST.get("password_again", ""),
            )
        except InvalidInputError as exc:
            context["error"], context["field"] = str(exc), exc.field
            status = 400
        else:
            context["done"] = user
    elif mode == "closed":
        status = 403 if request.method == "POST" else 200
    return render(request, "accounts/signup.html", context, status=status)


@login_required
@require_http_methods(["GET", "POST"])
def pending(request: HttpRequest) -> HttpResponse:
    if not (request.user.is_staff or request.user.is_superuser):
        raise PermissionDenied("only staff approve accounts")
    if request.method == "POST":
        user = get_user_model().objects.filter(pk=request.POST.get("approve") or 0).first()
        if user is None:
            messages.error(request, "That account no longer exists.")
        else:
            try:
                services.signup_approve(user=user, by=request.user)
                messages.success(request, f"{user.get_username()} may now log in.")
            except InvalidInputError as exc:
                messages.error(request, str(exc))
        return redirect("accounts:pending")
    return render(request, "accounts/pending.html", {"waiting": selectors.pending_signups()})


@login_required
def profile(request: HttpRequest) -> HttpResponse:
    response = render(request, "accounts/profile.html", {"profile": selectors.profile(user=request.user)})
    response["Cache-Control"] = "no-store"
    return response


@login_required
@require_http_methods(["GET", "POST"])
def watching(request: HttpRequest) -> HttpResponse:
    if request.method == "POST":
        document = _readable_document(request, request.POST.get("seen", ""))
        services.watch_mark_seen(user=request.user, document=document)
        return redirect("accounts:watching")
    return render(request, "accounts/watching.html", {"watched": selectors.watched_changes(user=request.user)})


@login_required
@require_POST
def watch(request: HttpRequest, slug: str) -> HttpResponse:
    document = _readable_document(request, slug)
    if request.POST.get("action") == "unwatch":
        services.watch_remove(user=request.user, document=document)
        messages.success(request, f"You no longer watch {document.title}.")
    else:
        services.watch_add(user=request.user, document=document)
        messages.success(request, f"You watch {document.title}: its changes are listed under Watching.")
    target = request.POST.get("next", "")
    if not url_has_allowed_host_and_scheme(target, allowed_hosts={request.get_host()}):
        target = ""
    return redirect(target or "accounts:document-changes", *([] if target else [document.slug]))


def changes(request: HttpRequest) -> HttpResponse:
    return render(request, "accounts/changes.html", {"revisions": selectors.recent_changes(user=request.user)})


def document_changes(request: HttpRequest, slug: str) -> HttpResponse:
    document = _readable_document(request, slug)
    context = {
        "document": document,
        "revisions": selectors.recent_changes(user=request.user, document=document),
        "watching": selectors.is_watching(user=request.user, document=document),
        "may_manage": can_admin(request.user, document),
    }
    return render(request, "accounts/changes.html", context)


@login_required
@require_http_methods(["GET", "POST"])
def document_manage(request: HttpRequest, slug: str) -> HttpResponse:
    document = _readable_document(request, slug)
    if not can_admin(request.user, document):
        raise PermissionDenied(f"only owners of {document.slug!r} may transfer or archive it")
    context = {"document": document, "error": "", "new_owner": ""}
    status = 200
    if request.method == "POST":
        action = request.POST.get("action", "")
        if action in ("archive", "unarchive"):
            knowledge_services.document_set_archived(document=document, archived=action == "archive", by=request.user)
            messages.success(
                request,
                f"{document.title} is archived: hidden from lists, every revision kept."
                if action == "archive"
                else f"{document.title} is listed again.",
            )
            return redirect("accounts:document-manage", document.slug)
        context["new_owner"] = request.POST.get("new_owner", "")
        name = context["new_owner"].strip()
        new_owner = get_user_model().objects.filter(username=name).first() if name else None
        try:
            if new_owner is None:
                raise InvalidInputError(
                    f"no user is called {name!r}" if name else "type the user name of the new owner", field="new_owner"
                )
            knowledge_services.document_transfer(document=document, new_owner=new_owner, by=request.user)
        except InvalidInputError as exc:
            context["error"] = str(exc)
            status = 400
        else:
            messages.success(request, f"{new_owner.get_username()} owns {document.title} now; you are an editor.")
            return redirect(document.get_absolute_url())
    return render(request, "accounts/document_manage.html", context, status=status)
