"""Names people read: an IRI shown by its ``rdfs:label`` (from the knowledge base's current revisions),
falling back to its local name; a document shown by its title, or, when the title is only the file's
stem (the corpus' ``knowrob_knowrob__mod_srdl_owl_PR2``), by the file's own name (``PR2``).

Presentation only: the pages' template tags (``templatetags/knowledge_display.py``) call these; what is
stored is never changed."""

from __future__ import annotations

import re
from collections.abc import Iterable

from django.db.models import F, Q
from django.utils.text import slugify

from planner.owl.names import local_name
from roboearth_web.knowledge.models import DefinedEntity, Document

# a corpus file's stem is REPOSITORY__PATH_WITH_UNDERSCORES: the file's own name follows the last
# "_owl_" (the folder the KnowRob/RoboEarth repositories keep OWL files in)
_CORPUS_STEM = re.compile(r"^[A-Za-z0-9-]+_[A-Za-z0-9-]+__(?:.*_)?owl_(?P<name>[^/]+)$")


def iri_labels(iris: Iterable[str], *, user=None) -> dict[str, str]:
    """``{iri: rdfs:label}`` for the IRIs some current revision labels, read from public documents (and
    those ``user`` owns): a private document's label is never shown to others. One query."""
    wanted = {str(i) for i in iris if i}
    if not wanted:
        return {}
    visible = Q(document__is_public=True)
    if user is not None and getattr(user, "is_authenticated", False):
        visible |= Q(document__owner=user)
    rows = (
        DefinedEntity.objects.filter(visible, iri__in=wanted, document__current_revision=F("revision"))
        .exclude(label="")
        .order_by("document__slug")
        .values_list("iri", "label")
    )
    labels: dict[str, str] = {}
    for iri, label in rows:
        labels.setdefault(iri, label)
    return labels


def iri_name(iri: str, labels: dict[str, str] | None = None) -> str:
    """The label ``labels`` has for ``iri``, else its local name."""
    iri = str(iri or "")
    label = (labels or {}).get(iri)
    return label or local_name(iri) or iri


def document_name(document: Document) -> str:
    """The name to show for a document: its title, unless the title is just the file's stem (then the
    corpus file's own name, ``PR2`` for ``knowrob_knowrob__mod_srdl_owl_PR2``)."""
    title = (document.title or "").strip()
    if title and slugify(title) != document.slug.lower() and title.lower() != document.slug.lower():
        return title
    match = _CORPUS_STEM.match(title or document.slug)
    if match:
        return match.group("name")
    return title or document.slug
