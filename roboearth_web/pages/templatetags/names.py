"""Names people read, in templates: ``{% load names %}``.

- ``{% iri_label iri %}``: the IRI's ``rdfs:label`` (else its local name), the IRI on hover (``title``)
  and a button that copies it (``static/js/site.js``); ``copy=False`` leaves the button out.
- ``{% labels_for iris %}``: look the labels of many IRIs up in one query before showing them.
- ``{{ document|doc_name }}``: a document's readable name (``roboearth_web/pages/names.py``).
"""

from __future__ import annotations

from collections.abc import Iterable

from django import template
from django.utils.html import format_html

from roboearth_web.pages import names

register = template.Library()

_CACHE = "_iri_labels"


def _labels(context, iris: Iterable[str]) -> dict[str, str]:
    """The labels of ``iris``, remembered for the rest of the request (one query for the unseen ones)."""
    request = context.get("request")
    holder = request if request is not None else context.render_context
    cache: dict[str, str | None] = getattr(holder, _CACHE, None) if request is not None else holder.get(_CACHE)
    if cache is None:
        cache = {}
        if request is not None:
            setattr(request, _CACHE, cache)
        else:
            holder[_CACHE] = cache
    unseen = [str(i) for i in iris if i and str(i) not in cache]
    if unseen:
        found = names.iri_labels(unseen, user=getattr(request, "user", None))
        for iri in unseen:
            cache[iri] = found.get(iri)
    return {k: v for k, v in cache.items() if v}


@register.simple_tag(takes_context=True)
def labels_for(context, iris) -> str:
    if isinstance(iris, str):
        iris = [iris]
    _labels(context, iris or [])
    return ""


@register.simple_tag(takes_context=True)
def iri_label(context, iri, copy: bool = True):
    iri = str(iri or "")
    if not iri:
        return "—"
    name = names.iri_name(iri, _labels(context, [iri]))
    label = format_html('<span class="name" title="{}">{}</span>', iri, name)
    if not copy:
        return label
    return format_html(
        '{}<button type="button" class="copy-iri" data-copy="{}" title="Copy the IRI {}" '
        'aria-label="Copy the IRI of {}">copy</button>',
        label,
        iri,
        iri,
        name,
    )


@register.filter
def doc_name(document) -> str:
    return names.document_name(document)


@register.filter
def sentence(text) -> str:
    """An error message as a sentence people read: Python's quotes ('slug') become typographic ones
    (“slug”), and it ends with exactly one full stop."""
    import re

    text = re.sub(r"'([^'\n]*)'", "“\\1”", str(text or "").strip())
    text = text.rstrip(". ")
    return f"{text[:1].upper()}{text[1:]}." if text else ""


@register.filter
def statement_rows(diff) -> list[dict]:
    """A triple diff to read at a glance: removed and added statements merged and sorted by subject and
    property, so a changed value reads as its old line directly above its new one; each row split into
    subject, property and value (``same``: the subject is the row above's, shown dimmed)."""
    rows = []
    for kind, lines in (("removed", diff.removed), ("added", diff.added)):
        for line in lines:
            parts = str(line).split(" ", 2)
            if len(parts) == 3 and not parts[0].startswith(("(", "[", '"')):
                subject, predicate, value = parts
            else:
                subject, predicate, value = "", "", str(line)
            rows.append({"kind": kind, "subject": subject, "predicate": predicate, "value": value})
    rows.sort(key=lambda r: (r["subject"], r["predicate"], r["kind"] != "removed", r["value"]))
    previous = None
    for row in rows:
        row["same"] = bool(row["subject"]) and row["subject"] == previous
        previous = row["subject"]
    return rows
