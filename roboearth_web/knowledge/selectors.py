"""Every read of the knowledge base that is more than ``Model.objects.get``."""

from __future__ import annotations

from django.db.models import Exists, OuterRef, Q, QuerySet

from planner.owl.diff import GraphDiff, graph_diff
from planner.owl.formats import RdfFormat, SerializationError, format_named, serialize_graph
from planner.owl.summary import OntologySummary, summarize

from . import derived
from .exceptions import InvalidInputError, RevisionNotFoundError
from .models import DefinedEntity, DiscussionThread, Document, DocumentRole, OntologyImport, Revision
from .services import revision_graph, source_parse

# What a list shows of a revision: never its source or its stored diff (they can be megabytes each).
_REVISION_TEXT = ("source", "added_triples", "removed_triples")


def document_list(
    *, user, kind: str | None = None, q: str | None = None, include_archived: bool = False
) -> QuerySet[Document]:
    """Documents ``user`` may see, optionally of one kind and matching ``q``; archived ones only with
    ``include_archived``.

    ``q`` matches (case-insensitively, as a substring) the title, slug, description, ontology IRI,
    and the IRIs and rdfs:labels of the classes, individuals and properties the current revision
    defines. A fixed number of queries whatever the page size; no source is loaded.
    """
    if q and "\x00" in q:
        raise InvalidInputError("the search text contains a NUL character (%00); remove it", field="q")
    documents = Document.objects.select_related(
        "owner", "current_revision", "current_revision__author", "current_revision__parent"
    ).defer(
        *(f"current_revision__{field}" for field in _REVISION_TEXT),
        *(f"current_revision__parent__{field}" for field in _REVISION_TEXT),
    )
    if not (user is not None and user.is_authenticated and user.is_superuser):
        visible = Q(is_public=True)
        if user is not None and user.is_authenticated:
            visible |= Q(owner=user) | Q(Exists(DocumentRole.objects.filter(document=OuterRef("pk"), user=user)))
        documents = documents.filter(visible)
    if not include_archived:
        documents = documents.filter(archived_at__isnull=True)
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
    document = Document.objects.select_related("owner", "current_revision").get(slug=slug)
    if document.current_revision is not None:
        document.current_revision.document = document  # its slug without another query
    return document


def revision_list(*, document: Document) -> QuerySet[Revision]:
    return (
        Revision.objects.filter(document=document)
        .select_related("author", "parent")
        .defer("source", "added_triples", "removed_triples")
        .order_by("-number")
    )


def revision_get(*, document: Document, number: int) -> Revision:
    if not 0 < number < 2**31:  # no such revision; and a database integer could not even hold it
        raise RevisionNotFoundError(document, number)
    revision = Revision.objects.filter(document=document, number=number).select_related("author", "parent").first()
    if revision is None:
        raise RevisionNotFoundError(document, number)
    revision.document = document
    return revision


def document_imports(*, revision: Revision) -> list[tuple[str, Document | None]]:
    """The revision's owl:imports, each with the document it resolves to (None: not in the KB).

    The resolution is the one stored on write (and kept true by the services when an imported
    document arrives, changes or goes); reading never resolves again. One query.
    """
    items = revision.imports.select_related("resolved_document").order_by("iri", "pk")
    return [(item.iri, item.resolved_document) for item in items]


def import_closure(documents: list[Document], *, with_source: bool = True) -> list[Revision]:
    """Current revisions of ``documents`` and of everything they import, transitively, in a stable
    order: the given documents first, then their imports breadth first (each import list in
    ``document_imports`` order). One query for the given documents' revisions and one per level of
    imports, whatever the number of documents; every revision has its ``document`` set.
    ``with_source=False`` leaves the sources unread (loaded on first use, one query each): for callers
    that look at revisions' numbers and digests and derive from the sources only on a cache miss."""
    text = () if with_source else _REVISION_TEXT
    revisions: dict[int, Revision] = {}  # by document id, in closure order
    level: list[Revision] = []
    wanted = [d for d in dict.fromkeys(documents) if d.current_revision_id]
    loaded = Revision.objects.defer(*text).in_bulk([d.current_revision_id for d in wanted])
    for document in wanted:
        revision = loaded.get(document.current_revision_id)
        if revision is not None and document.pk not in revisions:
            revision.document = document
            revisions[document.pk] = revision
            level.append(revision)
    while level:
        by_revision: dict[int, list[Document]] = {}
        imports = (
            OntologyImport.objects.filter(revision_id__in=[r.pk for r in level], resolved_document__isnull=False)
            .select_related("resolved_document__current_revision")
            .defer(*(f"resolved_document__current_revision__{field}" for field in text))
            .order_by("revision_id", "iri", "pk")
        )
        for item in imports:
            by_revision.setdefault(item.revision_id, []).append(item.resolved_document)
        next_level = []
        for revision in level:
            for target in by_revision.get(revision.pk, []):
                if target.pk in revisions or target.current_revision is None:
                    continue
                target.current_revision.document = target
                revisions[target.pk] = target.current_revision
                next_level.append(target.current_revision)
        level = next_level
    return list(revisions.values())


def document_imported_by(*, document: Document) -> QuerySet[Document]:
    """Documents whose current revision imports ``document``."""
    return Document.objects.filter(current_revision__imports__resolved_document=document).distinct()


def revision_summary(*, revision: Revision) -> OntologySummary:
    """Ontology IRI, imports, classes, individuals, properties and labels of a revision (computed once
    per revision content, see ``derived``)."""
    slug = revision.document.slug
    return derived.cached(
        "summary", derived.revision_key(revision, slug=slug), lambda: summarize(revision_graph(revision, slug=slug))
    )


def revision_diff(*, document: Document, from_number: int, to_number: int) -> GraphDiff:
    """Triple-level (readable, blank-node aware) and text differences between two revisions."""
    old = revision_get(document=document, number=from_number)
    new = revision_get(document=document, number=to_number)
    return graph_diff(
        revision_graph(old, slug=document.slug),
        revision_graph(new, slug=document.slug),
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
        return revision.source_bytes, fmt.content_type
    try:
        data = derived.cached(
            f"serialized:{fmt.name}",
            derived.revision_key(revision),
            lambda: serialize_graph(revision_graph(revision), fmt),
        )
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


def knowledge_base_stamp() -> str:
    """Changes whenever any document is created, changed (a new revision, its title, kind or visibility,
    an import resolved anew) or deleted: what a page showing several documents' state depends on."""
    from django.db.models import Count, Max

    stamp = Document.objects.aggregate(changed=Max("updated_at"), count=Count("id"))
    changed = stamp["changed"].isoformat() if stamp["changed"] else "-"
    return f"{changed}:{stamp['count']}"
