"""Documents: the searchable list, one document's page, upload, and download in any RDF format."""

from __future__ import annotations

from django.conf import settings
from django.contrib import messages
from django.contrib.auth.decorators import login_required
from django.core.paginator import Paginator
from django.http import HttpResponse, HttpResponseRedirect
from django.shortcuts import redirect, render
from django.urls import reverse
from django.utils.functional import SimpleLazyObject
from django.views.decorators.http import require_http_methods

from planner.owl.formats import FORMATS as RDF_FORMATS
from planner.owl.formats import UnknownFormatError, format_from_accept, format_named, requested_format
from roboearth_web.knowledge import derived, exceptions, map_facts, selectors, services

from ..document_access import document_page, revision_or_404, user_may
from ..forms import DocumentUploadForm, SearchForm, max_upload_bytes
from ..page_cache import anonymous_page
from ..source_highlighting import highlight_max_bytes, source_highlight

PAGE_SIZE = 50


def document_list(request):
    form = SearchForm(request.GET or None)
    kind = q = None
    if form.is_valid():
        kind = form.cleaned_data["kind"] or None
        q = form.cleaned_data["q"].strip() or None
    documents = selectors.document_list(user=request.user, kind=kind, q=q)
    page = Paginator(documents, PAGE_SIZE).get_page(request.GET.get("page"))
    return render(
        request,
        "pages/document_list.html",
        {
            "form": form,
            "page": page,
            "documents": page.object_list,
            "kind": kind,
            "q": q,
            "kinds": form.fields["kind"].choices[1:],
        },
    )


@document_page(needs="view")
def document_detail(request, document):
    rdf_wanted = _rdf_asked_for(request)
    if rdf_wanted:
        # A robot or an RDF client asking the document's page for RDF gets the download (linked-data style).
        download = reverse("pages:document-download", args=[document.slug])
        response = HttpResponseRedirect(f"{download}?format={rdf_wanted}", status=303)
        response["Vary"] = "Accept"
        return response
    revision = document.current_revision
    return anonymous_page(
        request,
        "document-detail",
        f"{document.slug}:{revision.sha256}:{highlight_max_bytes()}",
        lambda: _document_detail(request, document, revision),
    )


def _document_detail(request, document, revision):
    # Private documents on either side of an import are named only to those who may read them.
    imports = [
        (iri, target, target is not None and user_may("view", request.user, target))
        for iri, target in selectors.document_imports(revision=revision)
    ]
    imported_by = [
        other
        for other in selectors.document_imported_by(document=document).order_by("title")
        if user_may("view", request.user, other)
    ]
    return render(
        request,
        "pages/document_detail.html",
        {
            "document": document,
            "revision": revision,
            # the labels, entity lists and source are rendered once per revision content ({% cache %}
            # keyed by content_key); these two are computed only when that rendering is not cached
            "content_key": f"{derived.revision_key(revision, slug=document.slug)}:{highlight_max_bytes()}",
            "cache_seconds": settings.KB_DERIVED_CACHE_SECONDS,
            "summary": SimpleLazyObject(lambda: selectors.revision_summary(revision=revision)),
            "source": SimpleLazyObject(lambda: source_highlight(revision.source, revision.format)),
            "imports": imports,
            "imported_by": imported_by,
            "formats": RDF_FORMATS,
            "can_edit": user_may("edit", request.user, document),
            "tab": "document",
            # a semantic map: the facts derived from its geometry (None for other documents)
            "map_facts": map_facts.map_facts_page(document=document, user=request.user)
            if document.kind == "environment"
            else None,
        },
    )


@login_required
@require_http_methods(["GET", "POST"])
def document_upload(request):
    form = DocumentUploadForm(request.POST or None, request.FILES or None)
    parse_error = None
    status = 200
    if request.method == "POST" and form.is_valid():
        data = form.cleaned_data
        try:
            document = services.document_create(
                owner=request.user,
                kind=data["kind"],
                slug=data["slug"],
                title=data["title"],
                source=data["source_data"],
                format=data["format"],
                description=data["description"],
                message=data["message"],
                is_public=data["is_public"],
                source_name=data["source_name"],
            )
        except exceptions.DocumentParseError as error:
            parse_error = error
            status = 400
            # The file input cannot be refilled, so the file's text moves into the paste box.
            form = _form_keeping_text(form, data)
        except exceptions.InvalidInputError as error:  # slug taken or invalid, unknown kind or format
            if data.get("source_name") is not None:  # a file: keep its text, as after a parse error
                form = _form_keeping_text(form, data)
            form.add_error(error.field if error.field in form.fields else None, str(error))
            status = 400
        else:
            messages.success(request, f"Created {document.title} (revision {document.current_revision.number}).")
            return redirect("pages:document-detail", slug=document.slug)
    elif request.method == "POST":
        status = 400
    return render(
        request,
        "pages/document_upload.html",
        {"form": form, "parse_error": parse_error, "max_upload_bytes": max_upload_bytes()},
        status=status,
    )


@document_page(needs="view")
def document_download(request, document, number: int | None = None):
    """``?format=`` or ``Accept`` choose the serialisation; without either, the source as uploaded."""
    revision = document.current_revision if number is None else revision_or_404(document, number)
    try:
        wanted = requested_format(query_value=request.GET.get("format"), accept=request.headers.get("Accept"))
    except UnknownFormatError as error:
        response = HttpResponse(str(error), status=406, content_type="text/plain; charset=utf-8")
        response["Vary"] = "Accept"
        return response
    fmt = format_named(wanted or revision.format)
    body, content_type = selectors.revision_serialize(revision=revision, format=fmt)  # as uploaded when it is
    response = HttpResponse(body, content_type=_with_charset(content_type))
    response["Content-Disposition"] = f'inline; filename="{document.slug}-r{revision.number}{fmt.extension}"'
    response["Vary"] = "Accept"
    return response


def _rdf_asked_for(request) -> str | None:
    try:
        return format_from_accept(request.headers.get("Accept", ""))
    except UnknownFormatError:
        return None  # nothing RDF in it: the page is the best answer


def _with_charset(content_type: str) -> str:
    return content_type if "charset=" in content_type else f"{content_type}; charset=utf-8"


def _form_keeping_text(form: DocumentUploadForm, cleaned: dict) -> DocumentUploadForm:
    """The same form with the file's text in the paste box (a file input cannot be refilled), and the
    title, identifier and format that were taken from the file name."""
    data = form.data.copy()
    data["source"] = cleaned["source_text"]
    for field in ("title", "slug", "format"):
        data[field] = cleaned[field] or ""
    kept = DocumentUploadForm(data)
    kept.is_valid()
    return kept
