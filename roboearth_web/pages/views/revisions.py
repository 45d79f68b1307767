"""Revisions: history, one old revision, editing in the browser, diff between any two, revert.

Editing never overwrites: the form carries the revision the user started from, and the knowledge
base refuses the save when another revision was made since (``StaleRevisionError``). The user then
gets a conflict page with their text, the newer revision and what changed, and can resubmit on top
of the newer one. A parse error keeps the user's text and points at the line and column.
"""

from __future__ import annotations

from django.contrib import messages
from django.http import Http404
from django.shortcuts import redirect, render
from django.views.decorators.http import require_http_methods, require_POST

from planner.owl.diff import unified_text_diff
from roboearth_web.knowledge import exceptions, selectors, services

from ..document_access import document_page, revision_or_404, user_may
from ..download_formats import RDF_FORMATS
from ..forms import DiffForm, RevertForm, RevisionEditForm, newline_of
from ..source_highlighting import source_highlight


@document_page(needs="view")
def revision_history(request, document):
    return render(
        request,
        "pages/revision_history.html",
        {
            "document": document,
            "revisions": selectors.revision_list(document=document),
            "can_edit": user_may("edit", request.user, document),
            "tab": "history",
        },
    )


@document_page(needs="view")
def revision_detail(request, document, number: int):
    revision = revision_or_404(document, number)
    return render(
        request,
        "pages/revision_detail.html",
        {
            "document": document,
            "revision": revision,
            "source": source_highlight(revision.source, revision.format),
            "formats": RDF_FORMATS,
            "can_edit": user_may("edit", request.user, document),
            "tab": "history",
        },
    )


@document_page(needs="edit")
@require_http_methods(["GET", "POST"])
def revision_edit(request, document):
    current = document.current_revision
    if request.method == "GET":
        form = RevisionEditForm(
            initial={
                "source": current.source,
                "format": current.format,
                "base_revision": current.number,
            }
        )
        return render(request, "pages/revision_edit.html", {"document": document, "form": form, "tab": "edit"})

    form = RevisionEditForm(request.POST, newline=newline_of(current.source), current=current)
    if not form.is_valid():
        return render(
            request, "pages/revision_edit.html", {"document": document, "form": form, "tab": "edit"}, status=400
        )
    data = form.cleaned_data
    try:
        revision = services.revision_create(
            document=document,
            author=request.user,
            source=data["source"],
            format=data["format"],
            message=data["message"],
            base_revision_number=data["base_revision"],
        )
    except exceptions.DocumentParseError as error:
        return render(
            request,
            "pages/revision_edit.html",
            {"document": document, "form": form, "parse_error": error, "tab": "edit"},
            status=400,
        )
    except exceptions.StaleRevisionError as error:
        return _conflict(request, document, form, error)
    except exceptions.UnchangedSourceError as error:  # the form says so first; this is a save racing another
        form.add_error(None, str(error))
        return render(
            request, "pages/revision_edit.html", {"document": document, "form": form, "tab": "edit"}, status=400
        )
    messages.success(request, f"Saved revision {revision.number}.")
    return redirect("pages:document-detail", slug=document.slug)


def _conflict(request, document, form, error):
    """Someone saved a newer revision after the user opened the editor: show everything, store nothing."""
    newer = error.current
    base_number = form.cleaned_data["base_revision"]
    theirs = (
        selectors.revision_diff(document=document, from_number=base_number, to_number=newer.number)
        if base_number < newer.number
        else None
    )
    yours_vs_newer = unified_text_diff(
        newer.source,
        form.cleaned_data["source"],
        old_name=f"revision {newer.number} (saved by {newer.author})",
        new_name="your text (not saved)",
    )
    # Resubmitting from the conflict page means "my text, on top of the newer revision".
    retry = RevisionEditForm(
        initial={
            "source": form.cleaned_data["source"],
            "message": form.cleaned_data["message"],
            "format": form.cleaned_data["format"],
            "base_revision": newer.number,
        }
    )
    return render(
        request,
        "pages/revision_conflict.html",
        {
            "document": document,
            "base_number": base_number,
            "newer": newer,
            "newer_source": source_highlight(newer.source, newer.format),
            "diff": theirs,
            "yours_vs_newer": yours_vs_newer,
            "form": retry,
            "tab": "edit",
        },
        status=409,
    )


@document_page(needs="view")
def revision_diff(request, document):
    current = document.current_revision.number
    form = DiffForm(request.GET)
    if form.is_valid():
        from_number, to_number = form.cleaned_data["from_number"], form.cleaned_data["to_number"]
    elif not request.GET:
        from_number, to_number = max(current - 1, 1), current
        form = DiffForm({"from": from_number, "to": to_number})
        form.is_valid()
    else:
        return render(
            request,
            "pages/revision_diff.html",
            {
                "document": document,
                "form": form,
                "diff": None,
                "tab": "diff",
                "revisions": selectors.revision_list(document=document),
            },
            status=400,
        )
    try:
        diff = selectors.revision_diff(document=document, from_number=from_number, to_number=to_number)
    except exceptions.RevisionNotFoundError as error:
        raise Http404(str(error)) from error
    return render(
        request,
        "pages/revision_diff.html",
        {
            "document": document,
            "form": form,
            "diff": diff,
            "from_number": from_number,
            "to_number": to_number,
            "revisions": selectors.revision_list(document=document),
            "tab": "diff",
        },
    )


@document_page(needs="edit")
@require_POST
def revision_revert(request, document, number: int):
    form = RevertForm(request.POST)
    message = form.cleaned_data["message"] if form.is_valid() and form.cleaned_data["message"] else None
    try:
        revision = services.revision_revert(document=document, author=request.user, to_number=number, message=message)
    except exceptions.RevisionNotFoundError as error:
        raise Http404(str(error)) from error
    except exceptions.UnchangedSourceError:
        messages.info(request, f"Revision {number} has the same content as the current revision; nothing to revert.")
        return redirect("pages:document-detail", slug=document.slug)
    messages.success(request, f"Reverted to revision {number}: saved as revision {revision.number}.")
    return redirect("pages:document-detail", slug=document.slug)
