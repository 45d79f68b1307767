"""Template filters for showing RDF to people: short names for IRIs, coloured unified diffs."""

from __future__ import annotations

from django import template
from django.utils.html import escape, format_html
from django.utils.safestring import mark_safe

register = template.Library()


@register.filter
def local_name(iri: str) -> str:
    """``http://ias.cs.tum.edu/kb/knowrob.owl#Drink`` -> ``Drink``; the IRI itself when it has no local part."""
    iri = str(iri or "")
    _, hashed, fragment = iri.rpartition("#")
    if hashed and fragment:
        return fragment
    stripped = iri.rstrip("/#")
    for separator in ("/", ":"):
        _, found, tail = stripped.rpartition(separator)
        if found and tail:
            return tail
    return iri


@register.filter
def kind_badge(kind: str):
    return format_html('<span class="kind kind-{}">{}</span>', kind, kind)


@register.filter
def unified_diff_html(text: str):
    """Colour a unified diff line by line (added, removed, hunk headers); everything is escaped."""
    css = {"+++": "file", "---": "file", "@@": "hunk", "+": "add", "-": "del"}
    rows = []
    for line in str(text or "").splitlines():
        kind = next((name for prefix, name in css.items() if line.startswith(prefix)), "ctx")
        rows.append(f'<span class="{kind}">{escape(line) or " "}</span>')
    return mark_safe("".join(rows))


@register.simple_tag(takes_context=True)
def query_with(context, **changes) -> str:
    """The current query string with some parameters replaced (for kind filters and pagination)."""
    query = context["request"].GET.copy()
    for key, value in changes.items():
        if value in (None, ""):
            query.pop(key, None)
        else:
            query[key] = value
    encoded = query.urlencode()
    return f"?{encoded}" if encoded else "?"


@register.simple_tag(takes_context=True)
def user_may(context, needs: str, document) -> bool:
    """``{% user_may "edit" document as can_edit %}``: only for showing or hiding links and buttons;
    every view checks again through the knowledge base."""
    from roboearth_web.pages.document_access import user_may as check

    return check(needs, context["request"].user, document)
