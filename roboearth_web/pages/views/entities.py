"""Entity pages: one class, individual or property of a document (its statements, where the knowledge
base uses it, its discussions), editing its statements as Turtle (a new revision of its document), and
the class tree of a document. Reads and writes go through ``roboearth_web.knowledge.entities``."""

from __future__ import annotations

from django import forms
from django.conf import settings
from django.contrib import messages
from django.http import Http404
from django.shortcuts import redirect, render
from django.urls import reverse
from django.views.decorators.http import require_http_methods

from roboearth_web.knowledge import derived, entities, exceptions, selectors

from ..document_access import document_page, user_may
from ..forms import with_newlines
from ..names import iri_name


class EntityEditForm(forms.Form):
    iri = forms.CharField(widget=forms.HiddenInput, max_length=2000)
    statements = forms.CharField(
        strip=False,
        widget=forms.Textarea(attrs={"class": "source-editor", "rows": 18, "spellcheck": "false", "wrap": "off"}),
        label="Statements (Turtle)",
    )
    message = forms.CharField(max_length=500, label="What changed and why")
    base_revision = forms.IntegerField(widget=forms.HiddenInput, min_value=1)

    def clean_statements(self):
        return with_newlines(self.cleaned_data["statements"], "\n")


def _iri(request) -> str:
    iri = (request.GET.get("iri") or request.POST.get("iri") or "").strip()
    if not iri:
        raise Http404("Name the entity with ?iri=")
    return iri


def _view_or_404(revision, iri):
    try:
        return entities.entity_view(revision=revision, iri=iri)
    except entities.EntityNotFoundError as error:
        raise Http404(str(error)) from error


@document_page(needs="view")
def entity_detail(request, document):
    iri = _iri(request)
    revision = document.current_revision
    view = _view_or_404(revision, iri)
    return render(
        request,
        "pages/entity_detail.html",
        {
            "document": document,
            "revision": revision,
            "entity": view,
            "name": view.label or iri_name(iri),
            "usage": entities.entity_usage(iri=iri, user=request.user, exclude=document),
            "threads": selectors.document_threads(document=document, entity_iri=iri).order_by("-status", "-created_at"),
            "label_iris": _iris_shown(view),
            "defined": {e.iri for e in selectors.revision_summary(revision=revision).entities},
            "can_edit": user_may("edit", request.user, document),
            "tab": "document",
        },
    )


@document_page(needs="edit")
@require_http_methods(["GET", "POST"])
def entity_edit(request, document):
    iri = _iri(request)
    current = document.current_revision
    view = _view_or_404(current, iri)
    context = {"document": document, "entity": view, "name": view.label or iri_name(iri), "tab": "edit"}
    if request.method == "GET":
        form = EntityEditForm(initial={"iri": iri, "statements": view.turtle, "base_revision": current.number})
        return render(request, "pages/entity_edit.html", {**context, "form": form})
    form = EntityEditForm(request.POST)
    if not form.is_valid():
        return render(request, "pages/entity_edit.html", {**context, "form": form}, status=400)
    data = form.cleaned_data
    try:
        revision = entities.entity_update(
            document=document,
            author=request.user,
            iri=iri,
            turtle=data["statements"],
            message=data["message"],
            base_revision_number=data["base_revision"],
        )
    except exceptions.DocumentParseError as error:
        return render(request, "pages/entity_edit.html", {**context, "form": form, "parse_error": error}, status=400)
    except exceptions.StaleRevisionError as error:
        # someone saved since: show the newer statements, keep the user's text, resubmit on top of the newer one
        newer = error.current
        retry = EntityEditForm(
            initial={
                "iri": iri,
                "statements": data["statements"],
                "message": data["message"],
                "base_revision": newer.number,
            }
        )
        newer.document = document
        try:
            newer_view = entities.entity_view(revision=newer, iri=iri)
        except entities.EntityNotFoundError:
            newer_view = None
        return render(
            request,
            "pages/entity_edit.html",
            {**context, "form": retry, "conflict": error, "newer": newer, "newer_entity": newer_view},
            status=409,
        )
    except exceptions.InvalidInputError as error:  # statements about another subject, or nothing changed
        form.add_error(None, str(error))
        return render(request, "pages/entity_edit.html", {**context, "form": form}, status=400)
    messages.success(request, f"Saved revision {revision.number}.")
    return redirect(f"{reverse('pages:entity-detail', args=[document.slug])}?iri={_quote(iri)}")


def _iris_shown(view) -> list[str]:
    """Every IRI the entity page names, to look their labels up in one query."""
    shown = [view.iri, *view.types, *view.superclasses, *view.subclasses]
    for predicate, value, kind in view.statements:
        shown.append(predicate)
        if kind == "iri":
            shown.append(value)
    return shown


def _quote(iri: str) -> str:
    from urllib.parse import quote

    return quote(iri, safe="")


@document_page(needs="view")
def class_tree(request, document):
    revision = document.current_revision
    return render(
        request,
        "pages/class_tree.html",
        {
            "document": document,
            "revision": revision,
            "steps": entities.class_tree(revision=revision),
            "content_key": derived.revision_key(revision, slug=document.slug),
            "cache_seconds": settings.KB_DERIVED_CACHE_SECONDS,
            "tab": "document",
        },
    )
