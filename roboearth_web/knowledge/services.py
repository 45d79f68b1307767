"""Every write to the knowledge base. Views, API views, commands and tasks call these and nothing else.

All functions are keyword-only. A source is validated (safely parsed) before anything is stored,
so a parse error leaves the database untouched.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import PurePath

import rdflib
from django.conf import settings
from django.core.exceptions import PermissionDenied
from django.db import IntegrityError, transaction
from django.db.models import Q
from django.utils import timezone
from django.utils.text import slugify

from planner.owl.cache import parse_cached
from planner.owl.diff import graph_diff
from planner.owl.formats import format_named, guess_format
from planner.owl.imports import ImportTarget, normalize_iri, resolve_import
from planner.owl.imports import file_name as iri_file_name
from planner.owl.kinds import guess_kind
from planner.owl.parsing import OwlLimitError, OwlParseError, decode_text
from planner.owl.summary import OntologySummary, summarize

from .exceptions import (
    DocumentParseError,
    InvalidInputError,
    RevisionNotFoundError,
    SlugTakenError,
    StaleRevisionError,
    UnchangedSourceError,
)
from .models import (
    KINDS,
    ROLES,
    Comment,
    DefinedEntity,
    DiscussionThread,
    Document,
    DocumentRole,
    OntologyImport,
    Revision,
)

# re-exported: callers ask the knowledge base's services, the rules live in permissions.py
from .permissions import (  # noqa: F401
    can_admin,
    can_edit,
    can_view,
    check_can_admin,
    check_can_edit,
    check_can_view,
    role_of,
)

DEFAULT_BASE_IRI = "http://roboearth-deliberation.org/kb/documents/"


# --------------------------------------------------------------------------------------------
# parsing a source once, for validation and for everything derived from it


@dataclass(frozen=True)
class ParsedSource:
    text: str
    encoding: str
    format: str
    sha256: str
    graph: rdflib.Graph
    summary: OntologySummary


def _decode(source: bytes | str, name: str) -> tuple[str, str, bytes]:
    """The source as text, the encoding that gives the uploaded bytes back, and those bytes (a
    byte-order mark decides, else UTF-8, else the XML declaration's encoding)."""
    if isinstance(source, str):
        return source, "utf-8", source.encode("utf-8")
    raw = bytes(source)
    try:
        text, encoding = decode_text(raw, source=name)
    except OwlParseError as exc:
        raise DocumentParseError(exc) from None
    return text, encoding, raw


def document_base_iri(slug: str) -> str:
    """Where relative IRIs (``rdf:about=""``) of a document point."""
    return getattr(settings, "KB_DOCUMENT_BASE_IRI", DEFAULT_BASE_IRI) + slug


def source_parse(
    *, source: bytes | str, format: str | None = None, name: str = "<upload>", slug: str = "document"
) -> ParsedSource:
    """Validate ``source`` (raises DocumentParseError) and derive what a revision stores."""
    text, encoding, raw = _decode(source, name)
    if format:
        try:
            fmt = format_named(format).name
        except ValueError as exc:
            raise InvalidInputError(str(exc), field="format") from None
    else:
        fmt = guess_format(raw, name)
    max_bytes = getattr(settings, "KB_MAX_UPLOAD_BYTES", None)
    if max_bytes is not None and len(raw) > max_bytes:
        raise DocumentParseError(
            OwlParseError(
                f"the document is {len(raw):,} bytes; the upload limit is {max_bytes:,} bytes "
                "(KB_MAX_UPLOAD_BYTES). Split it into several documents linked by owl:imports.",
                source=name,
            )
        )
    max_triples = getattr(settings, "KB_MAX_TRIPLES", None)
    try:
        # the one cached parse: reading this revision later (pages, API, planning) reuses this graph;
        # a document past KB_MAX_TRIPLES stops while it is parsed (OwlLimitError), not after
        graph = parse_cached(
            raw, format=fmt, base_iri=document_base_iri(slug), source_name=name, max_triples=max_triples
        )
    except OwlLimitError as exc:
        if exc.limit != "max_triples":
            raise DocumentParseError(exc) from None
        raise DocumentParseError(
            OwlParseError(
                f"the document holds more than {max_triples:,} triples, the limit (KB_MAX_TRIPLES). "
                "Split it into several documents linked by owl:imports.",
                source=name,
            )
        ) from None
    except OwlParseError as exc:
        raise DocumentParseError(exc) from None
    return ParsedSource(
        text=text,
        encoding=encoding,
        format=fmt,
        sha256=hashlib.sha256(raw).hexdigest(),
        graph=graph,
        summary=summarize(graph),
    )


def revision_graph(revision: Revision, *, slug: str | None = None) -> rdflib.Graph:
    """A stored revision's graph, through the one cached parse (its source was validated when stored,
    and that parse is the one reused here). The graph is shared: callers must not modify it."""
    slug = slug or revision.document.slug
    return parse_cached(
        revision.source_bytes,
        format=revision.format,
        base_iri=document_base_iri(slug),
        source_name=f"{slug}@{revision.number}",
    )


# --------------------------------------------------------------------------------------------
# documents and revisions


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise InvalidInputError(f"unknown kind {kind!r}; use one of: {', '.join(KINDS)}", field="kind")


def document_create(
    *,
    owner,
    kind: str | None,
    slug: str,
    title: str,
    source: bytes | str,
    format: str | None = None,
    description: str = "",
    message: str = "Initial revision",
    is_public: bool = True,
    source_name: str | None = None,
) -> Document:
    """A new document with its first revision. ``kind=None`` guesses the kind from the content."""
    if owner is None or not owner.is_authenticated:
        raise InvalidInputError("log in to create documents", field="owner")
    slug = slug.strip()
    if not slug or slugify(slug) != slug.lower() or len(slug) > 120:
        raise InvalidInputError(
            f"{slug!r} is not a valid identifier: use letters, digits, '-' and '_' (at most 120)", field="slug"
        )
    if kind is not None:
        _check_kind(kind)
    if not title.strip():
        raise InvalidInputError("a document needs a title", field="title")
    if Document.objects.filter(slug=slug).exists():
        raise SlugTakenError(slug)
    parsed = source_parse(source=source, format=format, name=source_name or slug, slug=slug)
    return _document_store(
        owner=owner,
        kind=kind,
        slug=slug,
        title=title,
        parsed=parsed,
        description=description,
        message=message,
        is_public=is_public,
    )


def _document_store(
    *,
    owner,
    kind: str | None,
    slug: str,
    title: str,
    parsed: ParsedSource,
    description: str,
    message: str,
    is_public: bool,
) -> Document:
    try:
        with transaction.atomic():
            document = Document.objects.create(
                slug=slug,
                kind=kind or guess_kind(parsed.graph),
                title=title.strip(),
                description=description,
                owner=owner,
                is_public=is_public,
            )
            DocumentRole.objects.create(document=document, user=owner, role="owner", granted_by=owner)
            _revision_store(
                document=document, author=owner, parsed=parsed, message=message, parent=None, parent_graph=None
            )
    except IntegrityError:
        if Document.objects.filter(slug=slug).exists():  # someone took the slug meanwhile
            raise SlugTakenError(slug) from None
        raise
    return document


def revision_create(
    *,
    document: Document,
    author,
    source: bytes | str,
    format: str | None = None,
    message: str,
    base_revision_number: int | None,
) -> Revision:
    """A new current revision of ``document``.

    ``base_revision_number`` is the revision the author edited. If it is not the current one the
    edit would silently overwrite someone else's: StaleRevisionError, nothing stored. None means
    "whatever is current" (for robots and imports that replace a document wholesale).
    """
    check_can_edit(author, document)
    parsed = source_parse(source=source, format=format, name=document.slug, slug=document.slug)
    return _revision_create(
        document=document, author=author, parsed=parsed, message=message, base_revision_number=base_revision_number
    )


def _revision_create(
    *, document: Document, author, parsed: ParsedSource, message: str, base_revision_number: int | None
) -> Revision:
    with transaction.atomic():
        locked = Document.objects.select_for_update().get(pk=document.pk)
        current = locked.current_revision
        if base_revision_number is not None and (current is None or current.number != base_revision_number):
            raise StaleRevisionError(locked, base_revision_number, current)
        if current is not None and current.sha256 == parsed.sha256 and current.format == parsed.format:
            raise UnchangedSourceError(locked, current)
        revision = _revision_store(
            document=locked,
            author=author,
            parsed=parsed,
            message=message,
            parent=current,
            parent_graph=revision_graph(current, slug=locked.slug) if current else None,
        )
    document.refresh_from_db()
    return revision


def revision_revert(*, document: Document, author, to_number: int, message: str | None = None) -> Revision:
    """A new revision whose source is revision ``to_number``'s (history is never rewritten)."""
    check_can_edit(author, document)
    target = Revision.objects.filter(document=document, number=to_number).first()
    if target is None:
        raise RevisionNotFoundError(document, to_number)
    current_number = document.current_revision.number if document.current_revision_id else None
    return revision_create(
        document=document,
        author=author,
        source=target.source_bytes,
        format=target.format,
        message=message or f"Revert to revision {to_number}",
        base_revision_number=current_number,
    )


def document_update(
    *,
    document: Document,
    user,
    title: str | None = None,
    description: str | None = None,
    is_public: bool | None = None,
    kind: str | None = None,
) -> Document:
    """Change a document's metadata (not its content: that is a revision)."""
    check_can_edit(user, document)
    if kind is not None:
        _check_kind(kind)
        document.kind = kind
    if title is not None:
        if not title.strip():
            raise InvalidInputError("a document needs a title", field="title")
        document.title = title.strip()
    if description is not None:
        document.description = description
    if is_public is not None:
        check_can_admin(user, document)
        document.is_public = is_public
    kind_changed = kind is not None and Document.objects.filter(pk=document.pk).exclude(kind=kind).exists()
    document.save()
    if kind_changed:  # supporting ontologies are preferred when an import could mean several documents
        _reresolve_imports_for(document)
    return document


def _revision_store(
    *,
    document: Document,
    author,
    parsed: ParsedSource,
    message: str,
    parent: Revision | None,
    parent_graph: rdflib.Graph | None,
) -> Revision:
    diff = graph_diff(parent_graph, parsed.graph)
    revision = Revision.objects.create(
        document=document,
        number=(parent.number + 1) if parent else 1,
        parent=parent,
        author=author,
        message=message[:500],
        source=parsed.text,
        source_encoding=parsed.encoding,
        format=parsed.format,
        sha256=parsed.sha256,
        triple_count=len(parsed.graph),
        added_count=diff.added_count,
        removed_count=diff.removed_count,
        added_triples=diff.added_ntriples,
        removed_triples=diff.removed_ntriples,
    )
    DefinedEntity.objects.bulk_create(
        DefinedEntity(document=document, revision=revision, iri=e.iri, entity_kind=e.kind, label=e.label[:500])
        for e in parsed.summary.entities
    )
    document.current_revision = revision
    document.ontology_iri = parsed.summary.ontology_iri
    document.file_name = iri_file_name(parsed.summary.ontology_iri)[:255] if parsed.summary.ontology_iri else ""
    document.save(update_fields=["current_revision", "ontology_iri", "file_name", "updated_at"])
    targets = import_targets()
    OntologyImport.objects.bulk_create(
        _resolved_import(revision, iri, targets, exclude=document.pk) for iri in parsed.summary.imports
    )
    _reresolve_imports_for(document, targets)
    return revision


# --------------------------------------------------------------------------------------------
# imports


def import_targets() -> list[ImportTarget]:
    """Every document with an ontology IRI, in resolution preference order: supporting
    ontologies first, then the oldest (the first to claim an IRI keeps it)."""
    rows = Document.objects.exclude(ontology_iri="").order_by("id").values_list("id", "ontology_iri", "kind")
    ordered = sorted(rows, key=lambda r: (r[2] != "ontology", r[0]))
    return [ImportTarget(key=pk, ontology_iri=iri) for pk, iri, _ in ordered]


def _resolved_import(revision: Revision, iri: str, targets: list[ImportTarget], exclude: int) -> OntologyImport:
    target, how = resolve_import(iri, [t for t in targets if t.key != exclude])
    return OntologyImport(
        revision=revision, iri=iri[:2000], resolved_document_id=target.key if target else None, resolved_by=how
    )


def _reresolve_imports_for(document: Document, targets: list[ImportTarget] | None = None) -> None:
    """Keep the stored resolution of other documents' imports true after ``document`` arrived, changed
    its ontology IRI or its kind (the preference order), or went away: the imports that may mean it
    now, and those that meant it before, are resolved again. Reads never resolve; they trust this."""
    if targets is None:
        targets = import_targets()
    meant_it = Q(resolved_document_id=document.pk) if document.pk else Q(pk__in=[])
    may_mean_it = Q(pk__in=[])
    if document.ontology_iri:
        may_mean_it = Q(iri__startswith=normalize_iri(document.ontology_iri))
        if document.file_name:
            may_mean_it |= Q(iri__iendswith=document.file_name)
    candidates = OntologyImport.objects.filter(meant_it | may_mean_it).select_related("revision")
    for item in candidates:
        target, how = resolve_import(item.iri, [t for t in targets if t.key != item.revision.document_id])
        new_id = target.key if target else None
        if new_id != item.resolved_document_id or how != item.resolved_by:
            OntologyImport.objects.filter(pk=item.pk).update(resolved_document_id=new_id, resolved_by=how)


def imports_reresolve_after_delete(document: Document) -> None:
    """After ``document`` was deleted (the admin can): imports that meant it may now mean another."""
    _reresolve_imports_for(document)


# --------------------------------------------------------------------------------------------
# importing files (import_owl, load_demo)


@dataclass(frozen=True)
class ImportResult:
    document: Document
    revision: Revision
    created: bool  # a new document
    changed: bool  # a new revision was stored (False: the same source was already current)


def _title_for(summary: OntologySummary, graph: rdflib.Graph, fallback: str) -> str:
    if summary.ontology_iri:
        node = rdflib.URIRef(summary.ontology_iri)
        for predicate in (rdflib.RDFS.label, rdflib.DCTERMS.title, rdflib.DC.title):
            value = graph.value(node, predicate)
            if value is not None and str(value).strip():
                return str(value).strip()[:300]
    return fallback


def document_import(
    *,
    owner,
    source: bytes,
    file_name: str,
    kind: str | None = None,
    slug: str | None = None,
    message: str | None = None,
    is_public: bool = True,
) -> ImportResult:
    """Create a document from a file, or add a revision when the file changed; idempotent."""
    stem = PurePath(file_name).stem
    slug = slug or slugify(stem)[:120] or "document"
    parsed = source_parse(source=source, name=file_name, slug=slug)
    existing = Document.objects.filter(slug=slug).select_related("current_revision").first()
    if existing is None:
        if owner is None or not owner.is_authenticated:
            raise InvalidInputError("importing needs an owner", field="owner")
        if kind is not None:
            _check_kind(kind)
        document = _document_store(
            owner=owner,
            kind=kind,
            slug=slug,
            title=_title_for(parsed.summary, parsed.graph, stem),
            parsed=parsed,
            description="",
            message=message or f"Imported from {file_name}",
            is_public=is_public,
        )
        return ImportResult(document, document.current_revision, created=True, changed=True)
    current = existing.current_revision
    relabel = kind is not None and existing.kind != kind
    if relabel:
        _check_kind(kind)
    if current is not None and current.sha256 == parsed.sha256:
        if relabel:
            check_can_edit(owner, existing)
            existing.kind = kind
            existing.save(update_fields=["kind", "updated_at"])
            _reresolve_imports_for(existing)
        return ImportResult(existing, current, created=False, changed=False)
    check_can_edit(owner, existing)
    revision = _revision_create(
        document=existing,
        author=owner,
        parsed=parsed,
        message=message or f"Re-imported from {file_name}",
        base_revision_number=current.number if current else None,
    )
    existing.refresh_from_db()
    if relabel:  # the kind asked for holds for a changed file as for an unchanged one
        existing.kind = kind
        existing.save(update_fields=["kind", "updated_at"])
        _reresolve_imports_for(existing)
    return ImportResult(existing, revision, created=False, changed=True)


# --------------------------------------------------------------------------------------------
# roles


def role_grant(*, document: Document, user, role: str, granted_by) -> DocumentRole:
    check_can_admin(granted_by, document)
    if role not in ROLES:
        raise InvalidInputError(f"unknown role {role!r}; use one of: {', '.join(ROLES)}", field="role")
    grant, _ = DocumentRole.objects.update_or_create(
        document=document, user=user, defaults={"role": role, "granted_by": granted_by}
    )
    document._role_cache = {}
    return grant


def role_revoke(*, document: Document, user, revoked_by) -> None:
    check_can_admin(revoked_by, document)
    if user.pk == document.owner_id:
        raise InvalidInputError(f"{user} owns {document.slug!r}; the owner's role cannot be revoked", field="user")
    DocumentRole.objects.filter(document=document, user=user).delete()
    document._role_cache = {}


# --------------------------------------------------------------------------------------------
# ownership and archiving (owners only; no revision is ever deleted)


@transaction.atomic
def document_transfer(*, document: Document, new_owner, by) -> Document:
    """Make ``new_owner`` the document's owner; the previous owner keeps an editor role."""
    check_can_admin(by, document)
    if new_owner is None or not new_owner.is_active:
        raise InvalidInputError("choose an active user to own the document", field="new_owner")
    if new_owner.pk == document.owner_id:
        raise InvalidInputError(f"{new_owner} already owns {document.slug!r}", field="new_owner")
    previous = document.owner
    DocumentRole.objects.filter(document=document, user=new_owner).delete()
    Document.objects.filter(pk=document.pk).update(owner=new_owner, updated_at=timezone.now())  # new page-cache stamp
    document.owner = new_owner
    DocumentRole.objects.update_or_create(
        document=document, user=previous, defaults={"role": "editor", "granted_by": by}
    )
    document._role_cache = {}
    return document


def document_set_archived(*, document: Document, archived: bool, by) -> Document:
    """Archive (hide from lists and planning choices, keep every revision) or bring back a document."""
    check_can_admin(by, document)
    document.archived_at = timezone.now() if archived else None
    Document.objects.filter(pk=document.pk).update(archived_at=document.archived_at, updated_at=timezone.now())
    return document


# --------------------------------------------------------------------------------------------
# discussion


def thread_create(*, document: Document, author, title: str, body: str, entity_iri: str = "") -> DiscussionThread:
    """A discussion about the document (or one entity of it), opened with its first comment."""
    if author is None or not author.is_authenticated:
        raise InvalidInputError("log in to start a discussion", field="author")
    check_can_view(author, document)
    if not title.strip():
        raise InvalidInputError("a discussion needs a title", field="title")
    if not body.strip():
        raise InvalidInputError("say something in the first comment", field="body")
    with transaction.atomic():
        thread = DiscussionThread.objects.create(
            document=document, author=author, title=title.strip()[:300], entity_iri=entity_iri.strip()[:2000]
        )
        Comment.objects.create(thread=thread, author=author, body=body)
    return thread


def comment_create(*, thread: DiscussionThread, author, body: str) -> Comment:
    if author is None or not author.is_authenticated:
        raise InvalidInputError("log in to comment", field="author")
    check_can_view(author, thread.document)
    if thread.status == "closed":
        raise InvalidInputError("this discussion is closed; reopen it to comment", field="thread")
    if not body.strip():
        raise InvalidInputError("a comment cannot be empty", field="body")
    return Comment.objects.create(thread=thread, author=author, body=body)


def thread_set_status(*, thread: DiscussionThread, user, status: str) -> DiscussionThread:
    """Open or close a discussion: its author or anyone who may edit the document."""
    if status not in ("open", "closed"):
        raise InvalidInputError(f"unknown status {status!r}; use open or closed", field="status")
    if not (
        user is not None and user.is_authenticated and (user.pk == thread.author_id or can_edit(user, thread.document))
    ):
        raise PermissionDenied("only the discussion's author or the document's editors may open or close it")
    thread.status = status
    thread.save(update_fields=["status"])
    return thread
