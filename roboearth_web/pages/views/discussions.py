"""Discussion threads per document, optionally about one entity IRI; open or closed, with comments.

Anyone who may read a document may read its threads; taking part needs an account. Who may close a
thread is the knowledge base's rule (``thread_set_status``).
"""

from __future__ import annotations

from django.contrib import messages
from django.contrib.auth.views import redirect_to_login
from django.core.exceptions import ObjectDoesNotExist
from django.db.models import Count
from django.http import Http404
from django.shortcuts import redirect, render
from django.views.decorators.http import require_http_methods, require_POST

from roboearth_web.knowledge import exceptions, selectors, services
from roboearth_web.knowledge.models import DiscussionThread

from ..document_access import document_page
from ..forms import CommentForm, ThreadForm, ThreadStatusForm


@document_page(needs="view")
@require_http_methods(["GET", "POST"])
def thread_list(request, document):
    if request.method == "POST" and not request.user.is_authenticated:
        return redirect_to_login(request.get_full_path())
    entity_iri = request.GET.get("entity", "")
    form = ThreadForm(request.POST or None, initial={"entity_iri": entity_iri})
    status = 200
    if request.method == "POST":
        if form.is_valid():
            data = form.cleaned_data
            try:
                thread = services.thread_create(
                    document=document,
                    author=request.user,
                    title=data["title"],
                    body=data["body"],
                    entity_iri=data["entity_iri"].strip(),
                )
            except exceptions.InvalidInputError as error:
                form.add_error(error.field if error.field in form.fields else None, str(error))
            else:
                return redirect("pages:thread-detail", slug=document.slug, thread_id=thread.pk)
        status = 400
    threads = (
        selectors.document_threads(document=document, entity_iri=entity_iri or None)
        .annotate(comment_count=Count("comments"))
        .order_by("-status", "-created_at")
    )  # "open" sorts after "closed": open ones first
    return render(
        request,
        "pages/thread_list.html",
        {
            "document": document,
            "form": form,
            "entity_iri": entity_iri,
            "threads": threads,
            "entities": selectors.revision_summary(revision=document.current_revision).entities,
            "tab": "discussions",
        },
        status=status,
    )


@document_page(needs="view")
@require_http_methods(["GET", "POST"])
def thread_detail(request, document, thread_id: int):
    thread = _thread_or_404(document, thread_id)
    if request.method == "POST" and not request.user.is_authenticated:
        return redirect_to_login(request.get_full_path())
    form = CommentForm(request.POST or None)
    status = 200
    if request.method == "POST":
        if form.is_valid():
            try:
                services.comment_create(thread=thread, author=request.user, body=form.cleaned_data["body"])
            except exceptions.InvalidInputError as error:  # e.g. the thread was closed meanwhile
                form.add_error("body", str(error))
            else:
                return redirect("pages:thread-detail", slug=document.slug, thread_id=thread.pk)
        status = 400
    comments = thread.comments.select_related("author").order_by("created_at", "pk")
    return render(
        request,
        "pages/thread_detail.html",
        {
            "document": document,
            "thread": thread,
            "comments": comments,
            "form": form,
            "tab": "discussions",
        },
        status=status,
    )


@document_page(needs="view")
@require_POST
def thread_status(request, document, thread_id: int):
    thread = _thread_or_404(document, thread_id)
    if not request.user.is_authenticated:
        return redirect_to_login(request.get_full_path())
    form = ThreadStatusForm(request.POST)
    if form.is_valid():
        services.thread_set_status(thread=thread, user=request.user, status=form.cleaned_data["status"])
        messages.success(request, f"The discussion is now {form.cleaned_data['status']}.")
    return redirect("pages:thread-detail", slug=document.slug, thread_id=thread.pk)


def _thread_or_404(document, thread_id: int):
    # A plain primary-key read; the knowledge base has no selector for it (yet).
    try:
        return DiscussionThread.objects.select_related("author", "document").get(document=document, pk=thread_id)
    except ObjectDoesNotExist as error:
        raise Http404(f"The document {document.slug!r} has no discussion {thread_id}.") from error
