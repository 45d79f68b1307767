"""Every read of the knowledge base that is more than ``Model.objects.get``."""

from __future__ import annotations

import functools

from django.db.models import Exists, OuterRef, Q, QuerySet

from planner.owl.diff import GraphDiff, graph_diff
from planner.owl.formats import RdfFormat, SerializationError, format_named, serialize_graph
from planner.owl.imports import resolve_import
from planner.owl.summary import OntologySummary, summarize

from .exceptions import InvalidInputError, RevisionNotFoundError
from .models import DefinedEntity, DiscussionThread, Document, DocumentRole, Revision
from .services import import_targets, revision_graph, source_parse


def document_list(*, user, kind: str | None = None, q: str | None = None) -> QuerySet[Document]:
    """Documents ``user`` may see, optionally of one kind and matching ``q``.

    ``q`` matches (case-insensitively, as a substring) the title, slug, description, ontology IRI,
    and the IRIs and rdfs:labels of the classes, individuals and properties the current revision
    defines.
    """
    documents = Document.objects.select_related("owner", "current_revision")
    if not (user is not None and user.is_authenticated and user.is_superuser):
        visible = Q(is_public=True)
        if user is not None and user.is_authenticated:
            visible |= Q(owner=user) | Q(Exists(DocumentRole.objects.filter(document=OuterRef("pk"), user=user)))
        documents = documents.filter(visible)
    if kind:
        documents = documents.filter(kind=kind)
    if q and q.strip():
        term = q.strip()
        defines = DefinedEntity.objects.filter(revision=OuterRef("current_revision")).filter(
            Q(iri__icontains=term) | Q(label__icontains=term)
        )
        documents = documents.filter(
            Q(title__icontains=term)
            | Q(slug__icontains=term)
            | Q(description__icontains=term)
            | Q(ontology_iri__icontains=term)
            | Q(Exists(defines))
        )
    return documents.order_by("title", "slug")


def document_get(*, slug: str) -> Document:
    """The document called ``slug`` (raises Document.DoesNotExist)."""
    return Document.objects.select_related("owner", "current_revision").get(slug=slug)


def revision_list(*, document: Document) -> QuerySet[Revision]:
    return (
        Revision.objects.filter(document=document)
        .select_related("author", "parent")
        .defer("source", "added_triples", "removed_triples")
        .order_by("-number")
    )


def revision_get(*, document: Document, number: int) -> Revision:
    revision = Revision.objects.filter(document=document, number=number).select_related("author", "parent").first()
    if revision is None:
        raise RevisionNotFoundError(document, number)
    return revision


def document_imports(*, revision: Revision) -> list[tuple[str, Document | None]]:
    """The revision's owl:imports, each with the document it resolves to now (None: not in the KB)."""
    targets = [t for t in import_targets() if t.key != revision.document_id]
    resolved = []
    for item in revision.imports.all():
        target, _ = resolve_import(item.iri, targets)
        resolved.append((item.iri, target.key if target else None))
    documents = Document.objects.in_bulk([pk for _, pk in resolved if pk is not None])
    return [(iri, documents.get(pk) if pk is not None else None) for iri, pk in resolved]


def document_imported_by(*, document: Document) -> QuerySet[Document]:
    """Documents whose current revision imports ``document``."""
    return Document.objects.filter(current_revision__imports__resolved_document=document).distinct()


def revision_summary(*, revision: Revision) -> OntologySummary:
    """Ontology IRI, imports, classes, individuals, properties and labels of a revision."""
    return _summary(revision.pk, revision.sha256)


@functools.lru_cache(maxsize=64)
def _summary(revision_pk: int, sha256: str) -> OntologySummary:  # sha256: part of the cache key
    return summarize(revision_graph(Revision.objects.select_related("document").get(pk=revision_pk)))


def revision_diff(*, document: Document, from_number: int, to_number: int) -> GraphDiff:
    """Triple-level (readable, blank-node aware) and text differences between two revisions."""
    old = revision_get(document=document, number=from_number)
    new = revision_get(document=document, number=to_number)
    return graph_diff(
        revision_graph(old),
        revision_graph(new),
        old_text=old.source,
        new_text=new.source,
        old_name=f"{document.slug}@{from_number}",
        new_name=f"{document.slug}@{to_number}",
    )


def revision_diff_with_source(*, revision: Revision, source: bytes | str, format: str | None = None) -> GraphDiff:
    """What an unsaved text changes against a stored revision (the conflict page: "your text vs
    the newer revision"). Raises DocumentParseError when the text does not parse."""
    parsed = source_parse(source=source, format=format, name="your edit", slug=revision.document.slug)
    return graph_diff(
        revision_graph(revision),
        parsed.graph,
        old_text=revision.source,
        new_text=parsed.text,
        old_name=f"{revision.document.slug}@{revision.number}",
        new_name="your edit",
    )


def revision_serialize(*, revision: Revision, format: str | RdfFormat) -> tuple[bytes, str]:
    """The revision in ``format``: its source exactly as uploaded when that is the format asked
    for, otherwise rdflib's serialisation of the same graph."""
    try:
        fmt = format if isinstance(format, RdfFormat) else format_named(format)
    except ValueError as exc:
        raise InvalidInputError(str(exc), field="format") from None
    if fmt.name == revision.format:
        data = revision.source_bytes
    else:
        try:
            data = serialize_graph(revision_graph(revision), fmt)
        except SerializationError as exc:
            raise InvalidInputError(str(exc), field="format") from None
    return data, fmt.content_type


def document_threads(
    *, document: Document, status: str | None = None, entity_iri: str | None = None
) -> QuerySet[DiscussionThread]:
    threads = DiscussionThread.objects.filter(document=document).select_related("author")
    if status:
        threads = threads.filter(status=status)
    if entity_iri:
        threads = threads.filter(entity_iri=entity_iri)
    return threads


def document_roles(*, document: Document) -> QuerySet[DocumentRole]:
    return DocumentRole.objects.filter(document=document).select_related("user").order_by("role", "user__username")
